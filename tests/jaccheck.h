/*
 * jaccheck.h -- compare a system's analytic Jacobian with central finite
 * differences of its residual, entry by entry, dense. Used by the component
 * tests (built-ins and plugins). Header-only so each test can include it.
 */
#ifndef VTM_TEST_JACCHECK_H
#define VTM_TEST_JACCHECK_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

/* Returns the number of mismatching entries (printing each). */
static int jaccheck(vtm_sim *s, double t, const double *y0, const double *yp0, const char *what)
{
    int n = s->n, bad = 0;
    double *y = malloc(sizeof(double) * n), *yp = malloc(sizeof(double) * n);
    double *Fp = malloc(sizeof(double) * n), *Fm = malloc(sizeof(double) * n);
    double *J0 = malloc(sizeof(double) * (s->nnz + 1)), *J1 = malloc(sizeof(double) * (s->nnz + 1));
    double *dense_y = calloc((size_t)n * n, sizeof(double)), *dense_yp = calloc((size_t)n * n, sizeof(double));
    memcpy(y, y0, sizeof(double) * n);
    memcpy(yp, yp0, sizeof(double) * n);
    /* analytic: cj = 0 gives dF/dy; cj = 1 minus that gives dF/dy' */
    if (vtm__jacobian(s, t, y, yp, 0.0, J0) || vtm__jacobian(s, t, y, yp, 1.0, J1)) {
        printf("%s: jacobian evaluation failed: %s\n", what, vtm_errmsg(s->ctx));
        bad = 1;
        goto out;
    }
    for (int c = 0; c < n; c++)
        for (long k = s->colptr[c]; k < s->colptr[c + 1]; k++) {
            dense_y[(size_t)s->rowind[k] * n + c] = J0[k];
            dense_yp[(size_t)s->rowind[k] * n + c] = J1[k] - J0[k];
        }
    for (int pass = 0; pass < 2; pass++) {
        double *v = pass ? yp : y, *dense = pass ? dense_yp : dense_y;
        for (int j = 0; j < n; j++) {
            double save = v[j], h = 1e-6 * fmax(fabs(save), pass ? 1e-3 : 1e-2);
            v[j] = save + h;
            vtm__residual(s, t, y, yp, Fp);
            v[j] = save - h;
            vtm__residual(s, t, y, yp, Fm);
            v[j] = save;
            for (int i = 0; i < n; i++) {
                double fd = (Fp[i] - Fm[i]) / (2 * h), an = dense[(size_t)i * n + j];
                /* scale: the largest analytic entry of the row */
                double scale = 0;
                for (int k = 0; k < n; k++)
                    scale = fmax(scale, fabs(dense_y[(size_t)i * n + k]) +
                                            fabs(dense_yp[(size_t)i * n + k]));
                double tol = 2e-5 * fmax(fabs(an), fabs(fd)) + 1e-7 * scale + 1e-12;
                if (!(fabs(fd - an) <= tol)) {
                    printf("%s: d(%s)/d%s(%s): analytic %.10g, finite difference %.10g\n", what,
                           s->ename[i], pass ? "'" : "", s->uname[j], an, fd);
                    bad++;
                }
            }
        }
    }
out:
    free(y);
    free(yp);
    free(Fp);
    free(Fm);
    free(J0);
    free(J1);
    free(dense_y);
    free(dense_yp);
    return bad;
}

#endif
