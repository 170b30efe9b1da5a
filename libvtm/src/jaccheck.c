/*
 * jaccheck.c -- a component's analytic Jacobian against finite differences.
 *
 *   fd(i, j)  = (F_i(y + h e_j) - F_i(y - h e_j)) / 2h,   h = 1e-6 max(|y_j|, 1e-2)
 *   fd'(i, j) = the same in y',                          h = 1e-6 max(|y'_j|, 1e-3)
 *   an(i, j)  = dF_i/dy_j from the Jacobian at cj = 0; dF_i/dy'_j from cj = 1 minus that
 *
 * An entry that disagrees with fd is compared with the one-sided differences
 * (F(y + h e_j) - F(y)) / h and (F(y) - F(y - h e_j)) / h and passes if it
 * matches either: the state is then within a step of a switch that the
 * residual takes on purpose (the upwind node of every flow at m = 0, where
 * the carried enthalpy m h_up has a kink; a machine's shaft power at dp q = 0,
 * C1 over a zone narrower than a step), where a central difference averages
 * two slopes and the analytic Jacobian is the slope of one side. A wrong entry
 * matches neither side and is still reported (with the central difference).
 *
 * Used by the test suite (tests/jaccheck.h) and by `vtm check --jacobian`
 * (vtm_model_check_jacobian), which checks every component at the start, at
 * the consistent initial state and at perturbed states with every flow in
 * both directions.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

static void keep_worst(vtm__jacbad *worst, int nworst, int *nw, const vtm__jacbad *b)
{
    if (nworst <= 0)
        return;
    int k = *nw < nworst ? (*nw)++ : nworst - 1;
    if (k == nworst - 1 && *nw == nworst && worst[k].relerr >= b->relerr)
        return;
    worst[k] = *b;
    while (k > 0 && worst[k - 1].relerr < worst[k].relerr) {
        vtm__jacbad t = worst[k - 1];
        worst[k - 1] = worst[k];
        worst[k] = t;
        k--;
    }
}

int vtm__jaccheck(vtm_sim *s, int comp, double t, const double *y0, const double *yp0, double rtol,
                  vtm__jacbad *worst, int nworst, long *nchecked)
{
    int n = s->n, bad = 0, nw = 0;
    size_t nn = (size_t)n * (size_t)n;
    double *y = vtm__malloc(sizeof(double) * (size_t)(n + 1)),
           *yp = vtm__malloc(sizeof(double) * (size_t)(n + 1)),
           *Fp = vtm__malloc(sizeof(double) * (size_t)(s->neq + 1)),
           *Fm = vtm__malloc(sizeof(double) * (size_t)(s->neq + 1)),
           *F0 = vtm__malloc(sizeof(double) * (size_t)(s->neq + 1)),
           *J0 = vtm__malloc(sizeof(double) * (size_t)(s->nnz + 1)),
           *J1 = vtm__malloc(sizeof(double) * (size_t)(s->nnz + 1)),
           *dy = vtm__alloc(sizeof(double) * (nn + 1)), *dyp = vtm__alloc(sizeof(double) * (nn + 1)),
           *scale = vtm__alloc(sizeof(double) * (size_t)(n + 1));
    if (nchecked)
        *nchecked = 0;
    if (!y || !yp || !Fp || !Fm || !F0 || !J0 || !J1 || !dy || !dyp || !scale) {
        vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory for a %d x %d Jacobian check", n, n);
        bad = -1;
        goto out;
    }
    memcpy(y, y0, sizeof(double) * (size_t)n);
    memcpy(yp, yp0, sizeof(double) * (size_t)n);
    if (vtm__jacobian_of(s, comp, t, y, yp, 0.0, J0) || vtm__jacobian_of(s, comp, t, y, yp, 1.0, J1)) {
        bad = -1;
        goto out;
    }
    if (vtm__residual_of(s, comp, t, y, yp, F0) < 0) {
        bad = -1;
        goto out;
    }
    for (int c = 0; c < n; c++)
        for (long k = s->colptr[c]; k < s->colptr[c + 1]; k++) {
            size_t at = (size_t)s->rowind[k] * (size_t)n + (size_t)c;
            dy[at] = J0[k];
            dyp[at] = J1[k] - J0[k];
        }
    for (int i = 0; i < n; i++)
        for (int k = 0; k < n; k++)
            scale[i] = fmax(scale[i], fabs(dy[(size_t)i * n + k]) + fabs(dyp[(size_t)i * n + k]));
    for (int pass = 0; pass < 2; pass++) {
        double *v = pass ? yp : y, *dense = pass ? dyp : dy;
        for (int j = 0; j < n; j++) {
            double save = v[j], h = 1e-6 * fmax(fabs(save), pass ? 1e-3 : 1e-2);
            v[j] = save + h;
            int r1 = vtm__residual_of(s, comp, t, y, yp, Fp);
            v[j] = save - h;
            int r2 = vtm__residual_of(s, comp, t, y, yp, Fm);
            v[j] = save;
            if (r1 < 0 || r2 < 0) {
                bad = -1;
                goto out;
            }
            for (int i = 0; i < n; i++) {
                double fd = (Fp[i] - Fm[i]) / (2 * h), an = dense[(size_t)i * n + j];
                double big = fmax(fabs(an), fabs(fd)) + 5e-3 * scale[i];
                double tol = rtol * big + 1e-12, err = fabs(fd - an);
                if (an == 0 && fd == 0)
                    continue;
                if (nchecked)
                    (*nchecked)++;
                if (!(err <= tol)) { /* a switch within the step: either side's slope */
                    double fwd = (Fp[i] - F0[i]) / h, bwd = (F0[i] - Fm[i]) / h;
                    double bf = fmax(fabs(an), fabs(fwd)) + 5e-3 * scale[i];
                    double bb = fmax(fabs(an), fabs(bwd)) + 5e-3 * scale[i];
                    if (fabs(fwd - an) <= rtol * bf + 1e-12 || fabs(bwd - an) <= rtol * bb + 1e-12)
                        continue;
                }
                if (!(err <= tol)) {
                    vtm__jacbad b = {comp, i, j, pass, an, fd,
                                     isfinite(err) ? err / (big + 1e-12 / rtol) : INFINITY};
                    keep_worst(worst, nworst, &nw, &b);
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
    free(F0);
    free(J0);
    free(J1);
    free(dy);
    free(dyp);
    free(scale);
    return bad;
}

/* ---- vtm check --jacobian ------------------------------------------------------ */

#define NWORST 10

typedef struct state {
    const char *what;
    double *y, *yp;
} state;

/* Flows as given, or 0.01 kg/s where a flow is (nearly) zero; sign +1 or -1. */
static void set_flows(vtm_sim *s, double *y, double sign)
{
    for (int b = 0; b < s->nbranches; b++) {
        int m = s->branches[b]->m;
        double a = fabs(y[m]);
        y[m] = sign * (a >= 1e-4 ? a : 1e-2);
    }
}

static int is_flow(const vtm_sim *s, int u)
{
    for (int b = 0; b < s->nbranches; b++)
        if (s->branches[b]->m == u)
            return 1;
    return 0;
}

vtm_status vtm_model_check_jacobian(vtm_model *m, double rtol, FILE *f, int *mismatches)
{
    if (!m || !(rtol > 0))
        return m ? vtm__fail(m->ctx, VTM_EINVAL, NULL, "vtm_model_check_jacobian: rtol must be positive")
                 : VTM_EINVAL;
    vtm_sim *s = NULL;
    vtm_status st = vtm_sim_new(m, &s);
    int consistent = st == VTM_OK;
    if (!consistent) {
        /* no consistent start: check the built system at its initial values */
        if (f)
            fprintf(f, "jacobian: no consistent initial state (%s); checking the initial values "
                       "only\n", vtm_errmsg(m->ctx));
        vtm__clear_error(m->ctx);
        if ((st = vtm__build(m, &s))) {
            vtm__sim_destroy(s);
            return st;
        }
    }
    int n = s->n, bad_total = 0;
    state sts[6];
    int ns = 0;
    double *buf = vtm__alloc(sizeof(double) * (size_t)(n + 1) * 12);
    vtm__jacbad *worst = vtm__alloc(sizeof *worst * NWORST * (size_t)(s->ncomps + 1));
    int *nbad = vtm__alloc(sizeof(int) * (size_t)(s->ncomps + 1));
    if (!buf || !worst || !nbad) {
        st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        goto out;
    }
    const double *by = consistent ? vtm__sim_y(s) : s->y0, *byp = consistent ? vtm__sim_yp(s) : s->yp0;
    static const char *const names[] = {"the initial values", "the consistent start",
                                        "forward flows", "reversed flows",
                                        "perturbed, forward flows", "perturbed, reversed flows"};
    for (int k = 0; k < 6; k++) {
        sts[k].what = names[k];
        sts[k].y = buf + (size_t)(n + 1) * (2 * k);
        sts[k].yp = buf + (size_t)(n + 1) * (2 * k + 1);
        const double *fy = k == 0 ? s->y0 : by, *fyp = k == 0 ? s->yp0 : byp;
        if (n) {
            memcpy(sts[k].y, fy, sizeof(double) * (size_t)n);
            memcpy(sts[k].yp, fyp, sizeof(double) * (size_t)n);
        }
        if (k >= 4)
            for (int i = 0; i < n; i++)
                if (!is_flow(s, i)) {
                    sts[k].y[i] *= 1 + 0.02 * sin(1.7 * i + 1);
                    sts[k].yp[i] = sts[k].yp[i] * (1 + 0.05 * cos(2.3 * i)) + 1e-3 * sin(0.9 * i);
                }
        if (k >= 2)
            set_flows(s, sts[k].y, k % 2 ? -1.0 : 1.0);
        ns = k + 1;
    }
    double t = consistent ? vtm_sim_time(s) : m->start;
    if (f)
        fprintf(f, "jacobian: %d components, %d unknowns; analytic against central differences, "
                   "relative tolerance %g\n", s->ncomps, n, rtol);
    long checked_total = 0;
    for (int k = 0; k < ns; k++) {
        if (k == 1 && !consistent)
            continue;
        double *F = s->scratchF;
        int rc = n ? vtm__residual(s, t, sts[k].y, sts[k].yp, F) : 0;
        if (rc < 0) {
            st = s->ctx->code;
            goto out;
        }
        if (rc > 0) {
            if (f)
                fprintf(f, "  at %s: skipped (%s)\n", sts[k].what,
                        s->invalid_msg[0] ? s->invalid_msg : "a state outside a component's domain");
            continue;
        }
        int bad_here = 0;
        for (int c = 0; c < s->ncomps; c++) {
            long checked = 0;
            int nb = vtm__jaccheck(s, c, t, sts[k].y, sts[k].yp, rtol, worst + (size_t)c * NWORST,
                                   NWORST, &checked);
            if (nb < 0) {
                st = s->ctx->code ? s->ctx->code : VTM_EINTERNAL;
                goto out;
            }
            checked_total += checked;
            if (nb == 0)
                continue;
            bad_here += nb;
            if (f) {
                vtm_comp *cp = &s->comps[c];
                fprintf(f, "  at %s: %s (%s): %d entries disagree; worst:\n", sts[k].what,
                        cp->def->name, vtm__type_origin(s->ctx, cp->type), nb);
                for (int w = 0; w < (nb < NWORST ? nb : NWORST); w++) {
                    const vtm__jacbad *b = &worst[(size_t)c * NWORST + w];
                    fprintf(f, "    d(%s)/d%s(%s): analytic %.10g, finite difference %.10g, "
                               "relative error %.3g\n",
                            s->ename[b->eq], b->prime ? "'" : "", s->uname[b->unknown],
                            b->analytic, b->fd, b->relerr);
                }
            }
        }
        if (f && !bad_here)
            fprintf(f, "  at %s: every component agrees\n", sts[k].what);
        bad_total += bad_here;
    }
    if (f)
        fprintf(f, "jacobian: %ld entries compared, %d disagree\n", checked_total, bad_total);
    if (mismatches)
        *mismatches = bad_total;
    st = VTM_OK;
out:
    free(buf);
    free(worst);
    free(nbad);
    vtm_sim_free(s);
    return st;
}
