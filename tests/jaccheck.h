/*
 * jaccheck.h -- compare a system's analytic Jacobian with central finite
 * differences of its residual, entry by entry, dense: the library's checker
 * (libvtm/src/jaccheck.c, the same one `vtm check --jacobian` uses) over the
 * whole system at relative tolerance 2e-5, printing each disagreeing entry.
 */
#ifndef VTM_TEST_JACCHECK_H
#define VTM_TEST_JACCHECK_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

/* Returns the number of mismatching entries (printing up to 64 of them). */
static int jaccheck(vtm_sim *s, double t, const double *y0, const double *yp0, const char *what)
{
    vtm__jacbad worst[64];
    int bad = vtm__jaccheck(s, -1, t, y0, yp0, 2e-5, worst, 64, NULL);
    if (bad < 0) {
        printf("%s: jacobian evaluation failed: %s\n", what, vtm_errmsg(s->ctx));
        return 1;
    }
    for (int k = 0; k < bad && k < 64; k++)
        printf("%s: d(%s)/d%s(%s): analytic %.10g, finite difference %.10g\n", what,
               s->ename[worst[k].eq], worst[k].prime ? "'" : "", s->uname[worst[k].unknown],
               worst[k].analytic, worst[k].fd);
    return bad;
}

#endif
