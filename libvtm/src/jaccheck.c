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
            double save = v[j], h = 1e-6 * fmax(fabs(save), 1e-2);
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
    vtm__model_unbuild(m); /* run.c: the kept build goes first */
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
    {
        /* dF/dp, d(derived)/dp and dy0/dp of every parameter with exact sensitivities */
        const char *what[6];
        double *ys[6], *yps[6];
        int nk = 0;
        for (int k = 0; k < ns; k++) {
            if (k == 1 && !consistent)
                continue;
            what[nk] = sts[k].what;
            ys[nk] = sts[k].y;
            yps[nk++] = sts[k].yp;
        }
        long sc = 0;
        int sb = vtm__senscheck(m, nk, what, ys, yps, t, rtol, f, &sc);
        if (sb < 0) {
            st = m->ctx->code ? m->ctx->code : VTM_EINTERNAL;
            goto out;
        }
        bad_total += sb;
    }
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

/* ---- parameter sensitivities: dF/dp, d(derived)/dp, dy0/dp ---------------------
 *
 *   fd_k(i) = (F_i(p_k + h) - F_i(p_k - h)) / 2h,   h = 1e-6 |p_k| (1e-3 for p_k = 0)
 *
 * at the same (t, y, y'), against dF/dp from vtm__sens_eval (pseudo-unknown
 * columns and param_sens), with the acceptance rule of the Jacobian; S, the
 * row's scale, is the equation's largest term per unit of p:
 * max(|dF_i/dp|, |J_ij y_j| / |p|, |J'_ij y'_j| / |p|) (|p| = 1 for p = 0). A signal constant is moved in place; a
 * QUANTITY (copied by setup) by building the system again with an override,
 * which also gives dy0/dp. Where p - h leaves the parameter's domain the
 * difference is one-sided; an entry that disagrees with the central
 * difference passes when it matches a one-sided one (a kink within the step,
 * as in the Jacobian check: a machine's shaft power at dp q = 0 and speed 0). Derived variables' explicit d/dp (the gradient's
 * pseudo-unknown entry) against differences of their values. */

typedef struct pbuild {
    vtm_sim *s;
    int ok;
} pbuild;

/* A system built with parameter (ci, pi) = v (0: the build failed). */
static int build_with(vtm_model *m, int ci, int pi, double v, vtm_sim **out)
{
    int at = -1, n0 = m->noverrides;
    double old = 0;
    for (int i = 0; i < m->noverrides; i++)
        if (m->overrides[i].comp == ci && m->overrides[i].param == pi)
            at = i;
    if (at >= 0) {
        old = m->overrides[at].value;
    } else {
        vtm__override *o = vtm__grow(m->overrides, &m->cap_overrides, n0 + 1, sizeof *o);
        if (!o)
            return 0;
        m->overrides = o;
        at = m->noverrides++;
        o[at].comp = ci;
        o[at].param = pi;
    }
    m->overrides[at].value = v;
    vtm_status st = vtm__build(m, out);
    if (at < n0)
        m->overrides[at].value = old;
    m->noverrides = n0;
    if (st) {
        vtm__sim_destroy(*out);
        *out = NULL;
        vtm__clear_error(m->ctx);
        return 0;
    }
    return 1;
}

static int agree(double an, double fd, double S, double rtol, double *relerr)
{
    double big = fmax(fabs(an), fabs(fd)) + 5e-3 * S, err = fabs(an - fd);
    *relerr = isfinite(err) ? err / (big + 1e-12 / rtol) : INFINITY;
    return err <= rtol * big + 1e-12;
}

int vtm__senscheck(vtm_model *m, int nstates, const char *const *what, double *const *ys,
                   double *const *yps, double t, double rtol, FILE *f, long *nchecked)
{
    vtm_sim *s = NULL;
    int bad = 0, np = 0;
    long checked = 0;
    if (vtm__build(m, &s)) {
        vtm__sim_destroy(s);
        return -1;
    }
    int cap = 0;
    for (int c = 0; c < s->ncomps; c++)
        cap += s->comps[c].nparams;
    int *pc = vtm__alloc(sizeof(int) * (size_t)(cap + 1)), *pp = vtm__alloc(sizeof(int) * (size_t)(cap + 1));
    if (!pc || !pp)
        goto oom;
    for (int c = 0; c < s->ncomps; c++) {
        vtm_comp *cp = &s->comps[c];
        for (int p = 0; p < cp->nparams; p++) {
            const vtm_param_desc *pd = &cp->type->params[p];
            int ok = 0;
            if (pd->kind == VTM_PARAM_SIGNAL)
                ok = cp->pv[p].sig && cp->pv[p].sig->kind == VTM__SIG_CONST;
            else if (pd->kind == VTM_PARAM_QUANTITY && VTM_TYPE_HAS(cp->type, param_sens) &&
                     cp->type->param_sens) {
                vtm_sens_req rq = {.what = VTM_SENS_QUERY, .param = p, .col = -1, .var = -1};
                ok = cp->type->param_sens(cp, NULL, &rq) == 0;
            }
            if (ok) {
                pc[np] = c;
                pp[np++] = p;
            }
        }
    }
    if (np == 0) {
        if (f)
            fprintf(f, "sensitivities: no parameter with exact dF/dp\n");
        goto out;
    }
    int n = s->n, neq = s->neq, nv = s->nvars;
    size_t dn = (size_t)neq * (size_t)np;
    double *Jy = vtm__malloc(sizeof(double) * (size_t)(s->nnz + 1)),
           *Jyp = vtm__malloc(sizeof(double) * (size_t)(s->nnz + 1)),
           *dF = vtm__malloc(sizeof(double) * (dn + 1)),
           *dy0 = vtm__malloc(sizeof(double) * ((size_t)n * (size_t)np + 1)),
           *Fp = vtm__malloc(sizeof(double) * (size_t)(neq + 1)),
           *Fm = vtm__malloc(sizeof(double) * (size_t)(neq + 1)),
           *S = vtm__malloc(sizeof(double) * (size_t)(neq + 1)),
           *dv = vtm__malloc(sizeof(double) * ((size_t)nv * (size_t)np + 1)),
           *vp = vtm__malloc(sizeof(double) * (size_t)(nv + 1)),
           *vm = vtm__malloc(sizeof(double) * (size_t)(nv + 1));
    char *vgrad = vtm__alloc((size_t)nv + 1);
    double *F0 = vtm__malloc(sizeof(double) * (size_t)(neq + 1)),
           *v0 = vtm__malloc(sizeof(double) * (size_t)(nv + 1));
    if (!F0 || !v0 || !vgrad || !Jy || !Jyp || !dF || !dy0 || !Fp || !Fm || !S || !dv || !vp || !vm) {
        free(Jy); free(Jyp); free(dF); free(dy0); free(Fp); free(Fm); free(S); free(dv); free(vp); free(vm);
        free(vgrad);
        free(F0);
        free(v0);
        goto oom;
    }
    /* one parameter at a time: a gradient holds at most VTM_DUAL_MAX entries,
     * pseudo-unknowns included */
    for (int k = 0; k < np && bad >= 0; k++) {
        vtm_comp *cp = &s->comps[pc[k]];
        const char *pname = cp->type->params[pp[k]].name;
        if (vtm__sens_setup(s, 1, &pc[k], &pp[k]) || vtm__sens_y0(s, dy0)) {
            bad = -1;
            break;
        }
        int kind = vtm__sens_param(s, 0, NULL, NULL);
        vtm_signal *g = kind == 1 ? cp->pv[pp[k]].sig : NULL;
        double p0 = kind == 1 ? g->v : cp->pv[pp[k]].q, h = p0 != 0 ? 1e-6 * fabs(p0) : 1e-3;
        vtm_sim *sp = NULL, *sm = NULL;
        double hp = h, hm = h; /* the steps either way (0: that side is p itself) */
        if (kind == 2) {
            if (!build_with(m, pc[k], pp[k], p0 + h, &sp)) {
                sp = NULL;
                hp = 0;
            }
            if (!build_with(m, pc[k], pp[k], p0 - h, &sm)) {
                sm = NULL;
                hm = 0;
            }
            if (hp == 0 && hm == 0)
                continue;
            /* dy0/dp of the states */
            for (int i = 0; i < n; i++) {
                double a = sp ? sp->y0[i] : s->y0[i], b = sm ? sm->y0[i] : s->y0[i];
                double fd = (a - b) / (hp + hm), an = dy0[i], re;
                if (an == 0 && fd == 0)
                    continue;
                checked++;
                if (!agree(an, fd, 0, rtol, &re)) {
                    bad++;
                    if (f)
                        fprintf(f, "  d(%s)(0)/d(%s.%s): analytic %.10g, finite difference %.10g, "
                                   "relative error %.3g\n", s->uname[i], cp->def->name, pname, an, fd, re);
                }
            }
        }
        for (int st = 0; st < nstates; st++) {
            const double *y = ys[st], *yp = yps[st];
            if (vtm__residual(s, t, y, yp, F0) != 0)
                continue; /* outside a domain: skipped like the Jacobian check */
            for (int i = 0; i < nv; i++)
                v0[i] = vtm__var_value(s, i, t, y, yp, NULL);
            if (vtm__sens_eval(s, -1, t, y, yp, Jy, Jyp, dF)) {
                bad = -1;
                break;
            }
            for (int i = 0; i < nv; i++) {
                vtm_dual gr;
                vtm__var_value_sens(s, i, 0, 1, t, y, yp, &gr);
                dv[i] = 0;
                vgrad[i] = gr.n > 0;
                for (int e = 0; e < gr.n; e++)
                    if (gr.idx[e] == n)
                        dv[i] += gr.d[e];
            }
            /* S: the equation's largest term per unit of p, |J_ij y_j|, |J'_ij y'_j| / |p| */
            for (int i = 0; i < neq; i++)
                S[i] = fabs(dF[i]);
            for (int c = 0; c < n; c++)
                for (long q = s->colptr[c]; q < s->colptr[c + 1]; q++) {
                    double term = fmax(fabs(Jy[q] * y[c]), fabs(Jyp[q] * yp[c]));
                    S[s->rowind[q]] = fmax(S[s->rowind[q]], term / (p0 != 0 ? fabs(p0) : 1.0));
                }
            int r1, r2;
            vtm_sim *a = kind == 1 ? s : (sp ? sp : s), *b = kind == 1 ? s : (sm ? sm : s);
            if (kind == 1) {
                g->v = p0 + h;
                s->const_gen++; /* reduce.c keeps copies of some constants */
            }
            r1 = vtm__residual(a, t, y, yp, Fp);
            for (int i = 0; i < nv && r1 == 0; i++)
                vp[i] = vtm__var_value(a, i, t, y, yp, NULL);
            if (kind == 1) {
                g->v = p0 - h;
                s->const_gen++;
            }
            r2 = vtm__residual(b, t, y, yp, Fm);
            for (int i = 0; i < nv && r2 == 0; i++)
                vm[i] = vtm__var_value(b, i, t, y, yp, NULL);
            if (kind == 1) {
                g->v = p0;
                s->const_gen++;
            }
            if (r1 != 0 || r2 != 0)
                continue;
            for (int i = 0; i < neq; i++) {
                double fd = (Fp[i] - Fm[i]) / (hp + hm), an = dF[i], re;
                if (an == 0 && fd == 0)
                    continue;
                checked++;
                if (!agree(an, fd, S[i], rtol, &re) &&
                    !(hp > 0 && agree(an, (Fp[i] - F0[i]) / hp, S[i], rtol, &(double){0})) &&
                    !(hm > 0 && agree(an, (F0[i] - Fm[i]) / hm, S[i], rtol, &(double){0}))) {
                    bad++;
                    if (f)
                        fprintf(f, "  at %s: d(%s)/d(%s.%s): analytic %.10g, finite difference "
                                   "%.10g, relative error %.3g\n", what[st], s->ename[i],
                                cp->def->name, pname, an, fd, re);
                }
            }
            for (int i = 0; i < nv; i++) {
                /* a variable without a gradient (fixed_temperature.Q, from an
                 * accounting pass) has none in p either */
                if (s->vars[i].unknown >= 0 || !vgrad[i])
                    continue;
                double fd = (vp[i] - vm[i]) / (hp + hm), an = dv[i], re;
                if ((an == 0 && fd == 0) || !isfinite(vp[i] + vm[i]))
                    continue;
                checked++;
                if (!agree(an, fd, 0, rtol, &re) &&
                    !(hp > 0 && agree(an, (vp[i] - v0[i]) / hp, 0, rtol, &(double){0})) &&
                    !(hm > 0 && agree(an, (v0[i] - vm[i]) / hm, 0, rtol, &(double){0}))) {
                    bad++;
                    if (f)
                        fprintf(f, "  at %s: d(%s)/d(%s.%s) (explicit): analytic %.10g, finite "
                                   "difference %.10g, relative error %.3g\n", what[st],
                                s->vars[i].name, cp->def->name, pname, an, fd, re);
                }
            }
        }
        vtm__sim_destroy(sp);
        vtm__sim_destroy(sm);
    }
    if (f && bad >= 0)
        fprintf(f, "sensitivities: %d parameters, %ld entries of dF/dp, d(derived)/dp and "
                   "dy0/dp compared, %d disagree\n", np, checked, bad);
    free(vgrad);
    free(F0);
    free(v0);
    free(Jy); free(Jyp); free(dF); free(dy0); free(Fp); free(Fm); free(S); free(dv); free(vp); free(vm);
out:
    free(pc);
    free(pp);
    vtm__sim_destroy(s);
    if (nchecked)
        *nchecked = checked;
    return bad;
oom:
    vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    bad = -1;
    goto out;
}
