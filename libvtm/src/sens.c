/*
 * sens.c -- forward parameter sensitivities of the DAE through IDAS.
 *
 * For F(t, y, y', p) = 0 the sensitivity s_k = dy/dp_k of parameter p_k solves
 *
 *   J_y s_k + J_y' s_k' + dF/dp_k = 0,     s_k(t0) = dy0/dp_k,
 *
 * J_y = dF/dy, J_y' = dF/dy' (the components' analytic Jacobian, formed apart
 * rather than as J_y + cj J_y'). IDAS integrates it with the states (staggered
 * corrector, the same Newton matrix) and includes the differential
 * components in the error test (rtol, atol / min(|p_k|, 1); the algebraic
 * ones follow from them: sens_tolerances), so a gradient is as accurate as
 * the run; the energy quadratures have no sensitivities.
 *
 * dF/dp_k, exactly:
 *   a SIGNAL parameter written as a constant (conductor G, heat_source Q, a
 *     fixed temperature): while dF/dp is formed the constant's gradient is a
 *     unit entry on the pseudo-unknown n + k (build.c, sig_grad), so each
 *     component's jacobian (api->grad, jac_add_dual, node states, derived
 *     variables' gradients) produces dF/dp_k with no change; jac_add routes
 *     entries on pseudo-unknowns into the dense dF/dp buffer, not the CSC
 *     matrix (no pattern entry needed). Each signal parameter has its own
 *     constant (parse_signal), nothing folds constants at build time, and a
 *     reference to a variable that reads a constant (fixed_temperature T) goes
 *     through that variable's derive, so the chain rule holds there too;
 *     dy0/dp_k by central differences of the components' init with the
 *     constant moved (exact for an init that copies a signal, y0 = u(0));
 *   a QUANTITY parameter (copied by setup into the component's data): through
 *     the type's param_sens callback (vtm_plugin.h), which adds dF/dp of its
 *     terms, d(derived variable)/dp, and dy0/dp of the unknowns its own init
 *     sets; dy0/dp of the others by central differences of every init with
 *     those unknowns held at y0 + h dy0/dp and the owner's derived variables
 *     read as v + h dv/dp (vtm__sens_init_shift), so an init that reads the
 *     parameter through a signal chain (a flow_source forced by a gain's y,
 *     a lag of a product) follows it.
 * Initial values: s_k(t0) from the above; the algebraic parts and s_k' are
 * made consistent by one direct solve at the consistent states
 * (vtm__sens_consistent), at the start and at every restart.
 *
 * Events: at a located root g(t, y, p) = 0 the switching time t_s moves with
 * p, dt_s/dp = -(g_y s + g_y' s' + g_p) / (dg/dt) (central differences of
 * the root function along s and p, and along y'), and the differential
 * sensitivities jump by -(y'+ - y'-) dt_s/dp, y'+ the derivative after the
 * restart (Galan, Feehery and Barton 1999); the algebraic ones are made
 * consistent for the new mode. Left out: a QUANTITY's explicit part g_p (the
 * built-ins' roots that read one, the thermostat's T_open and T_full, have a
 * continuous y', so no jump); a second mode change found at the same instant
 * (consistent_start's re-check) jumps with the first root's dt_s/dp only.
 * Restarts without a root (a held input's step, a corrector rescue) keep s.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <idas/idas.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "internal.h"

#define NV(v) N_VGetArrayPointer((N_Vector)(v))

/* The integrator works on the reduced vector when a reduction is active
 * (reduce.c): the sensitivities are integrated on it too. Its map to the full
 * vector, y[k] = sign[k] y_r[col[k]] (aliases: vtm__reduce_sens_linear), is
 * linear and free of the parameters, so it expands a sensitivity as it does a
 * state, s[k] = sign[k] s_r[col[k]]; the reduced sensitivity residual is the
 * full one at the expanded s, s' with the dropped rows left out (they are
 * m_2 -/+ m_1, identically zero on the aliases and free of p); the consistent
 * solve's matrix is folded as the integrator's Jacobian is. Components, dF/dp
 * and the gradients of outputs (vtm__sens_var) see the full vectors. */
static const vtm__reduce *RED(const vtm_sim *s) { return s->red && s->red->active ? s->red : NULL; }
/* The integrator's number of unknowns. */
static int NU(const vtm_sim *s) { return RED(s) ? s->red->n : s->n; }
/* The full unknown an integrator's unknown is. */
static int FULL_U(const vtm_sim *s, int i) { return RED(s) ? s->red->rep[i] : i; }
/* The full vector of an integrator's (a state or a sensitivity): v itself
 * when not reduced, else its expansion into buf [n]. */
static const double *full(const vtm_sim *s, const double *v, double *buf)
{
    const vtm__reduce *r = RED(s);
    if (!r)
        return v;
    for (int k = 0, n = s->n; k < n; k++)
        buf[k] = r->sign[k] * v[r->col[k]];
    return buf;
}
/* The integrator's rows of a full residual: the kept ones. */
static void kept_rows(const vtm_sim *s, const double *F, double *out)
{
    const vtm__reduce *r = RED(s);
    for (int i = 0; i < r->neq; i++)
        out[i] = F[r->eq[i]];
}

struct vtm__sens {
    int np;
    int *comp, *param, *kind; /* kind 1: signal constant, 2: quantity */
    vtm_signal **sig;         /* kind 1 */
    double *pbar;             /* |p| (1 where p = 0): the scale of difference steps and of
                               * the error test's atol (sens_tolerances) */
    double *Jy, *Jyp, *dFdp;  /* [nnz], [nnz], [np][neq] */
    double *dy0;              /* [np][n] */
    N_Vector *yS, *ypS;       /* the integrator's (live) sensitivities */
    N_Vector *saveS, *savepS; /* calc_ic's copy between its passes */
    N_Vector *dkyS;           /* vtm__sens_var's */
    N_Vector *atolS;          /* the error test's absolute tolerances (sens_tolerances) */
    N_Vector ytmp, yptmp;
    /* through the reduction (RED): full-size expansions of the integrator's
     * vectors, a full residual, the consistent solve's full matrix values */
    double *fy, *fyp, *fs, *fsp, *fr, *fm; /* [n] x 4, [neq], [nnz] */
    SUNMatrix M;              /* consistent initial sensitivities: dF/dy of the */
    SUNLinearSolver LS;       /* algebraic, dF/dy' of the differential columns */
    N_Vector rhs;
    /* jump conditions at an event (vtm__sens_event): s_d+ = s_d- - (y'+ - y'-)_d dt_s/dp */
    int jump;
    double *tau;              /* [np] dt_s/dp of the root that fired */
    double *sminus, *ypminus; /* [np][n] s before the event, [n] y' before */
    double *wy, *wyp, *g1, *g2; /* scratch: [n], [n], [nroots], [nroots] */
    int no_errcon;            /* sensitivities out of the error test (vtm__sens_errcon) */
    /* vtm__sens_y0 of a QUANTITY: while the inits run, derived variables of its
     * owner read as v + shift_h dv/dp (explicit part), shift_k the parameter */
    int shift_k;
    double shift_h;
    int active;               /* IDASensInit done */
};

vtm_status vtm__sens_errcon(vtm_sim *s, int on)
{
    if (!s || !s->sens)
        return s ? vtm__fail(s->ctx, VTM_EINVAL, NULL, "vtm__sens_errcon: no sensitivities") : VTM_EINVAL;
    s->sens->no_errcon = !on;
    if (s->sens->active && IDASetSensErrCon(s->ida, on ? SUNTRUE : SUNFALSE) < 0)
        return vtm__fail(s->ctx, VTM_ESOLVER, NULL, "IDASetSensErrCon failed");
    return VTM_OK;
}

int vtm__sens_count(const vtm_sim *s) { return s && s->sens ? s->sens->np : 0; }

int vtm__sens_param(const vtm_sim *s, int k, int *comp, int *param)
{
    if (!s || !s->sens || k < 0 || k >= s->sens->np)
        return 0;
    if (comp)
        *comp = s->sens->comp[k];
    if (param)
        *param = s->sens->param[k];
    return s->sens->kind[k];
}

static void free_vecs(N_Vector **v, int n)
{
    if (*v)
        N_VDestroyVectorArray(*v, n);
    *v = NULL;
}

void vtm__sens_solver_free(vtm_sim *s)
{
    vtm__sens *z = s ? s->sens : NULL;
    if (!z)
        return;
    free_vecs(&z->yS, z->np);
    free_vecs(&z->ypS, z->np);
    free_vecs(&z->saveS, z->np);
    free_vecs(&z->savepS, z->np);
    free_vecs(&z->dkyS, z->np);
    free_vecs(&z->atolS, z->np);
    if (z->ytmp)
        N_VDestroy(z->ytmp);
    if (z->yptmp)
        N_VDestroy(z->yptmp);
    z->ytmp = z->yptmp = NULL;
    if (z->LS)
        SUNLinSolFree(z->LS);
    if (z->M)
        SUNMatDestroy(z->M);
    if (z->rhs)
        N_VDestroy(z->rhs);
    z->LS = NULL;
    z->M = NULL;
    z->rhs = NULL;
    free(z->tau);
    free(z->sminus);
    free(z->ypminus);
    free(z->wy);
    free(z->fy);
    z->fy = z->fyp = z->fs = z->fsp = z->fr = z->fm = NULL;
    z->tau = z->sminus = z->ypminus = z->wy = z->wyp = z->g1 = z->g2 = NULL;
    z->jump = 0;
    z->active = 0;
}

void vtm__sens_free(vtm_sim *s)
{
    vtm__sens *z = s ? s->sens : NULL;
    if (!z)
        return;
    for (int k = 0; k < z->np; k++)
        if (z->sig && z->sig[k])
            z->sig[k]->sens_k = 0;
    vtm__sens_solver_free(s);
    free(z->comp);
    free(z->param);
    free(z->kind);
    free(z->sig);
    free(z->pbar);
    free(z->Jy);
    free(z->Jyp);
    free(z->dFdp);
    free(z->dy0);
    free(z);
    s->sens = NULL;
}

/* The type's param_sens, if its struct has one. */
static int (*type_sens(const vtm_type *t))(vtm_comp *, vtm_eval *, const vtm_sens_req *)
{
    return VTM_TYPE_HAS(t, param_sens) ? t->param_sens : NULL;
}

vtm_status vtm__sens_setup(vtm_sim *s, int np, const int *comp, const int *param)
{
    if (!s)
        return VTM_EINVAL;
    if (s->ida)
        return vtm__fail(s->ctx, VTM_EINVAL, NULL,
                         "sensitivities must be declared before the integrator starts");
    vtm__sens_free(s);
    s->sens_declared = 1; /* the system of a sensitivity run, even for none (solve.c) */
    if (np <= 0)
        return VTM_OK;
    if (!comp || !param)
        return vtm__fail(s->ctx, VTM_EINVAL, NULL, "vtm__sens_setup: no parameters");
    vtm__sens *z = vtm__alloc(sizeof *z);
    if (!z)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    s->sens = z;
    z->np = np;
    size_t un = (size_t)np;
    z->comp = vtm__alloc(sizeof(int) * un);
    z->param = vtm__alloc(sizeof(int) * un);
    z->kind = vtm__alloc(sizeof(int) * un);
    z->sig = vtm__alloc(sizeof *z->sig * un);
    z->pbar = vtm__alloc(sizeof(double) * un);
    z->Jy = vtm__alloc(sizeof(double) * (size_t)(s->nnz + 1));
    z->Jyp = vtm__alloc(sizeof(double) * (size_t)(s->nnz + 1));
    z->dFdp = vtm__alloc(sizeof(double) * ((size_t)s->neq * un + 1));
    z->dy0 = vtm__alloc(sizeof(double) * ((size_t)s->n * un + 1));
    if (!z->comp || !z->param || !z->kind || !z->sig || !z->pbar || !z->Jy || !z->Jyp ||
        !z->dFdp || !z->dy0) {
        vtm__sens_free(s);
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    vtm_status st = VTM_OK;
    for (int k = 0; k < np && !st; k++) {
        int ci = comp[k], pi = param[k];
        if (ci < 0 || ci >= s->ncomps || pi < 0 || pi >= s->comps[ci].nparams) {
            st = vtm__fail(s->ctx, VTM_EINVAL, NULL,
                           "sensitivity parameter %d: no component %d parameter %d", k, ci, pi);
            break;
        }
        for (int j = 0; j < k; j++)
            if (z->comp[j] == ci && z->param[j] == pi)
                st = vtm__fail(s->ctx, VTM_EINVAL, NULL, "sensitivity parameter %s.%s is given twice",
                               s->comps[ci].def->name, s->comps[ci].type->params[pi].name);
        if (st)
            break;
        vtm_comp *c = &s->comps[ci];
        const vtm_param_desc *pd = &c->type->params[pi];
        z->comp[k] = ci;
        z->param[k] = pi;
        double p = 0;
        if (pd->kind == VTM_PARAM_SIGNAL) {
            vtm_signal *g = c->pv[pi].sig;
            if (!g || g->kind != VTM__SIG_CONST) {
                st = vtm__fail(s->ctx, VTM_EINVAL, NULL,
                               "%s.%s is %s, not a constant: no parameter to differentiate",
                               c->def->name, pd->name, g ? "a reference or lookup" : "not given");
                break;
            }
            z->kind[k] = 1;
            z->sig[k] = g;
            g->sens_k = k + 1;
            p = g->v;
        } else if (pd->kind == VTM_PARAM_QUANTITY) {
            vtm_sens_req rq = {.what = VTM_SENS_QUERY, .param = pi, .col = -1, .var = -1};
            int (*fn)(vtm_comp *, vtm_eval *, const vtm_sens_req *) = type_sens(c->type);
            if (!fn || fn(c, NULL, &rq) != 0) {
                st = vtm__fail(s->ctx, VTM_EINVAL, NULL,
                               "%s.%s (%s): no exact dF/dp for this parameter (use finite "
                               "differences of whole runs)",
                               c->def->name, pd->name, vtm__type_origin(s->ctx, c->type));
                break;
            }
            z->kind[k] = 2;
            p = c->pv[pi].q;
        } else {
            st = vtm__fail(s->ctx, VTM_EINVAL, NULL,
                           "%s.%s is no quantity: sensitivities are for numeric parameters",
                           c->def->name, pd->name);
            break;
        }
        z->pbar[k] = p != 0 && isfinite(p) ? fabs(p) : 1.0;
    }
    if (!st)
        st = vtm__sens_y0(s, z->dy0);
    if (st)
        vtm__sens_free(s);
    return st;
}

vtm_status vtm__sens_setup_names(vtm_sim *s, int np, const char *const *names)
{
    if (!s || np < 0 || (np > 0 && !names))
        return s ? vtm__fail(s->ctx, VTM_EINVAL, NULL, "vtm__sens_setup_names: bad arguments")
                 : VTM_EINVAL;
    int *ci = vtm__alloc(sizeof(int) * (size_t)(2 * np + 1)), *pi = ci ? ci + np : NULL;
    if (!ci)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    vtm_status st = VTM_OK;
    for (int k = 0; k < np && !st; k++) {
        const char *dot = names[k] ? strchr(names[k], '.') : NULL;
        char head[256];
        size_t hl = dot ? (size_t)(dot - names[k]) : 0;
        ci[k] = pi[k] = -1;
        if (dot && hl < sizeof head) {
            memcpy(head, names[k], hl);
            head[hl] = 0;
            ci[k] = vtm__model_comp(s->model, head);
        }
        if (ci[k] >= 0)
            for (int p = 0; s->comps[ci[k]].type->params[p].name; p++)
                if (!strcmp(s->comps[ci[k]].type->params[p].name, dot + 1))
                    pi[k] = p;
        if (pi[k] < 0)
            st = vtm__fail(s->ctx, VTM_ENOTFOUND, NULL, "sensitivity parameter '%s': no such "
                           "component parameter", names[k] ? names[k] : "(null)");
    }
    if (!st)
        st = vtm__sens_setup(s, np, ci, pi);
    free(ci);
    return st;
}

/* ---- dF/dp through the components ------------------------------------------- */

static void ask(vtm_eval *ev, vtm_comp *c, int k, vtm_sens_req *rq)
{
    vtm__sens *z = ev->sim->sens;
    rq->param = z->param[k];
    rq->col = ev->sim->n + k;
    int (*fn)(vtm_comp *, vtm_eval *, const vtm_sens_req *) = type_sens(c->type);
    if (fn)
        fn(c, ev, rq);
}

void vtm__sens_residual(vtm_eval *ev, vtm_comp *c)
{
    vtm__sens *z = ev->sim->sens;
    for (int k = ev->sens_lo; z && k < z->np && k < ev->sens; k++)
        if (z->kind[k] == 2 && z->comp[k] == c->index) {
            vtm_sens_req rq = {.what = VTM_SENS_RESIDUAL, .var = -1};
            ask(ev, c, k, &rq);
        }
}

void vtm__sens_derived(vtm_eval *ev, vtm_comp *c, int var, vtm_dual *out)
{
    vtm__sens *z = ev->sim->sens;
    for (int k = ev->sens_lo; z && k < z->np && k < ev->sens; k++)
        if (z->kind[k] == 2 && z->comp[k] == c->index) {
            vtm_sens_req rq = {.what = VTM_SENS_DERIVED, .var = var, .out = out};
            vtm_comp *save = ev->comp;
            ev->comp = c;
            ask(ev, c, k, &rq);
            ev->comp = save;
        }
}

/* While vtm__sens_y0 differences the inits along a QUANTITY p_k (z->shift_h
 * != 0): a derived variable of p_k's owner reads as v + h dv/dp_k, dv/dp_k its
 * explicit part (param_sens VTM_SENS_DERIVED), so what an init reads of it,
 * directly or through other derived variables (a flow_source's m_flow = a
 * product's y, a lag of a gain), moves with p_k as in a system built with
 * p_k + h. The dependence through the unknowns comes from init_held. */
void vtm__sens_init_shift(vtm_eval *ev, vtm_comp *c, int var, vtm_dual *out)
{
    vtm__sens *z = ev->sim->sens;
    if (!z || z->shift_h == 0 || z->comp[z->shift_k] != c->index || z->kind[z->shift_k] != 2)
        return;
    int k = z->shift_k, col = ev->sim->n + k;
    vtm_dual d;
    vtm_dual_const(&d, out->v);
    vtm_sens_req rq = {.what = VTM_SENS_DERIVED, .var = var, .out = &d};
    vtm_comp *save = ev->comp;
    ev->comp = c;
    ask(ev, c, k, &rq);
    ev->comp = save;
    double dv = 0;
    for (int i = 0; i < d.n; i++)
        if (d.idx[i] == col)
            dv += d.d[i];
    if (isfinite(dv))
        out->v += z->shift_h * dv;
}

/* vtm__init_values_held (the unknowns where dir != 0 held at base + h dir after
 * each component's init) with the derived variables of p_k's owner shifted by h
 * too (vtm__sens_init_shift). */
static vtm_status init_held(vtm_sim *s, int k, double *y, double *yp, const double *base,
                            const double *dir, double h)
{
    vtm__sens *z = s->sens;
    z->shift_k = k;
    z->shift_h = h;
    vtm_status st = vtm__init_values_held(s, y, yp, base, dir, h);
    z->shift_h = 0;
    return st;
}

vtm_status vtm__sens_y0(vtm_sim *s, double *dy0)
{
    vtm__sens *z = s->sens;
    int n = s->n;
    vtm_status st = VTM_OK;
    memset(dy0, 0, sizeof(double) * (size_t)n * (size_t)z->np);
    double *yp = vtm__alloc(sizeof(double) * (size_t)(4 * n + 1)), *ya = yp + n, *yb = ya + n,
           *yc = yb + n;
    if (!yp)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    for (int k = 0; k < z->np && !st; k++) {
        double *row = dy0 + (size_t)k * n;
        if (z->kind[k] == 1) {
            /* init with the constant moved either way; then as it was, so
             * that modes set by init are those of the nominal value */
            vtm_signal *g = z->sig[k];
            double v = g->v, h = 1e-6 * fmax(fabs(v), 1.0);
            memcpy(ya, s->y0, sizeof(double) * (size_t)n);
            memcpy(yb, s->y0, sizeof(double) * (size_t)n);
            memcpy(yp, s->yp0, sizeof(double) * (size_t)n);
            g->v = v + h;
            s->const_gen++; /* reduce.c keeps copies of some constants */
            st = vtm__init_values(s, ya, yp);
            g->v = v - h;
            s->const_gen++;
            if (!st) {
                memcpy(yp, s->yp0, sizeof(double) * (size_t)n);
                st = vtm__init_values(s, yb, yp);
            }
            g->v = v;
            s->const_gen++;
            memcpy(yp, s->yp0, sizeof(double) * (size_t)n);
            memcpy(yc, s->y0, sizeof(double) * (size_t)n);
            vtm_status st2 = vtm__init_values(s, yc, yp);
            if (!st)
                st = st2;
            for (int i = 0; i < n && !st; i++)
                row[i] = (ya[i] - yb[i]) / (2 * h);
        } else {
            /* the owner's own dy0/dp (param_sens), then what the others' init
             * make of it: central differences along it, exact for an init
             * linear in what it reads */
            vtm_comp *c = &s->comps[z->comp[k]];
            vtm_eval ev;
            vtm__eval_begin(s, &ev, VTM__EV_INIT, s->model->start, s->y0, s->yp0);
            ev.comp = c;
            vtm_sens_req rq = {.what = VTM_SENS_INIT, .param = z->param[k], .col = n + k,
                               .var = -1, .dy0 = row};
            int (*fn)(vtm_comp *, vtm_eval *, const vtm_sens_req *) = type_sens(c->type);
            if (fn)
                fn(c, &ev, &rq);
            /* h: a relative change of 1e-6 in the states the owner sets, or in
             * p_k itself when it sets none (a gain's k: only what the others'
             * init read of its derived variables moves) */
            int any = 0;
            double big = 0;
            for (int i = 0; i < n; i++) {
                any |= row[i] != 0;
                big = fmax(big, fabs(row[i]) / fmax(fabs(s->y0[i]), 1e-3));
            }
            double h = any ? 1e-6 / big : 1e-6 * z->pbar[k];
            memcpy(ya, s->y0, sizeof(double) * (size_t)n);
            memcpy(yb, s->y0, sizeof(double) * (size_t)n);
            memcpy(yp, s->yp0, sizeof(double) * (size_t)n);
            st = init_held(s, k, ya, yp, s->y0, row, h);
            if (!st) {
                memcpy(yp, s->yp0, sizeof(double) * (size_t)n);
                st = init_held(s, k, yb, yp, s->y0, row, -h);
            }
            memcpy(yp, s->yp0, sizeof(double) * (size_t)n);
            memcpy(yc, s->y0, sizeof(double) * (size_t)n);
            vtm_status st2 = vtm__init_values(s, yc, yp); /* the nominal modes again */
            if (!st)
                st = st2;
            for (int i = 0; i < n && !st; i++)
                row[i] = (ya[i] - yb[i]) / (2 * h);
        }
    }
    free(yp);
    return st;
}

/* ---- the integrator ------------------------------------------------------------ */

/* resS: r_k = J_y s_k + J_y' s_k' + dF/dp_k. */
static int res_sens(int ns, sunrealtype t, N_Vector yy, N_Vector yp, N_Vector rr, N_Vector *yS,
                    N_Vector *ypS, N_Vector *rrS, void *user, N_Vector t1, N_Vector t2, N_Vector t3)
{
    (void)rr;
    (void)t1;
    (void)t2;
    (void)t3;
    vtm_sim *s = user;
    vtm__sens *z = s->sens;
    const double *y = full(s, NV(yy), z->fy), *ydot = full(s, NV(yp), z->fyp);
    if (vtm__sens_eval(s, -1, t, y, ydot, z->Jy, z->Jyp, z->dFdp) != 0)
        return -1;
    double sum = 0;
    for (int k = 0; k < ns; k++) {
        double *r = RED(s) ? z->fr : NV(rrS[k]);
        const double *sk = full(s, NV(yS[k]), z->fs), *spk = full(s, NV(ypS[k]), z->fsp);
        memcpy(r, z->dFdp + (size_t)k * s->neq, sizeof(double) * (size_t)s->neq);
        for (int c = 0; c < s->n; c++)
            for (long q = s->colptr[c]; q < s->colptr[c + 1]; q++)
                r[s->rowind[q]] += z->Jy[q] * sk[c] + z->Jyp[q] * spk[c];
        for (int i = 0; i < s->neq; i++)
            sum += r[i] * 0.0;
        if (RED(s))
            kept_rows(s, r, NV(rrS[k]));
    }
    return isfinite(sum) ? 0 : 1;
}

/* The sensitivities' error test: the differential components with weights
 * 1 / (rtol |s_i| + atol / min(pbar_k, 1)) (on the reduced vector where the
 * reduction is active: each unknown once, as the states' test, solve.c), the
 * algebraic ones (id = 0) out of it (an absolute tolerance
 * of 1e300: weight 1e-300, nothing counts). An algebraic unknown's
 * sensitivity jumps where the Jacobian does, e.g. drho/dT of a medium's
 * property table at each of its rows (the slope changes there): inside the
 * error test each jump failed steps until IDAS gave up (IDA_TOO_MUCH_WORK,
 * calibrate's stall with library media). The algebraic sensitivities follow
 * from the differential ones at every step (the corrector solves the
 * linearised algebraic equations for them), so they are as accurate as those
 * and the corrector. IDASetSuppressAlg would take the states' algebraic
 * unknowns out of their error test too, which must stay (solve.c).
 * The absolute part: IDASensEEtolerances's atol / pbar_k bounds the error of
 * s_k per relative change of p_k, but IDASensReInit resets pbar to 1 (IDAS
 * 6.4.1, idas.c) and every start and restart reinitialises, so in effect it
 * was atol per unit of p_k, SI units: per m^3 for a volume of 8 L, which at
 * atol 1e-12 stalled test_sens's loops in their first ms. atol / pbar_k
 * itself, for the T0 = 345 K of a temperature, asks 3e-15 K/K of
 * sensitivities that start at 0 and stalled at atol 1e-12 too; so per
 * relative change where |p_k| < 1, per unit of p_k above. */
static int sens_tolerances(vtm_sim *s)
{
    vtm__sens *z = s->sens;
    const double *id = NV(s->id);
    int nu = (int)N_VGetLength(z->yS[0]);
    for (int k = 0; k < z->np; k++) {
        double *a = NV(z->atolS[k]);
        for (int i = 0; i < nu; i++)
            a[i] = id[i] != 0 ? s->model->atol / fmin(z->pbar[k], 1.0) : 1e300;
    }
    return IDASensSVtolerances(s->ida, s->model->rtol, z->atolS);
}

int vtm__sens_solver_init(vtm_sim *s)
{
    vtm__sens *z = s->sens;
    if (!z || !s->ida)
        return 0;
    N_Vector y = s->yy;
    z->yS = N_VCloneVectorArray(z->np, y);
    z->ypS = N_VCloneVectorArray(z->np, y);
    z->saveS = N_VCloneVectorArray(z->np, y);
    z->savepS = N_VCloneVectorArray(z->np, y);
    z->dkyS = N_VCloneVectorArray(z->np, y);
    z->atolS = N_VCloneVectorArray(z->np, y);
    z->ytmp = N_VClone(y);
    z->yptmp = N_VClone(y);
    z->rhs = N_VClone(y);
    int nu = NU(s);
    z->M = SUNSparseMatrix(nu, nu, RED(s) ? s->red->nnz : s->nnz, CSC_MAT, (SUNContext)s->sunctx);
    if (z->M && z->rhs)
        z->LS = SUNLinSol_KLU(z->rhs, z->M, (SUNContext)s->sunctx);
    z->tau = vtm__alloc(sizeof(double) * (size_t)z->np);
    z->sminus = vtm__alloc(sizeof(double) * ((size_t)z->np * (size_t)nu + 1));
    z->ypminus = vtm__alloc(sizeof(double) * (size_t)(nu + 1));
    z->wy = vtm__alloc(sizeof(double) * (size_t)(2 * nu + 2 * s->nroots + 1));
    if (z->wy) {
        z->wyp = z->wy + nu;
        z->g1 = z->wyp + nu;
        z->g2 = z->g1 + s->nroots;
    }
    size_t fn = (size_t)s->n;
    z->fy = vtm__alloc(sizeof(double) * (4 * fn + (size_t)s->neq + (size_t)s->nnz + 1));
    if (z->fy) {
        z->fyp = z->fy + fn;
        z->fs = z->fyp + fn;
        z->fsp = z->fs + fn;
        z->fr = z->fsp + fn;
        z->fm = z->fr + s->neq;
    }
    if (!z->yS || !z->ypS || !z->saveS || !z->savepS || !z->dkyS || !z->atolS || !z->ytmp ||
        !z->yptmp || !z->LS || !z->tau || !z->sminus || !z->ypminus || !z->wy || !z->fy)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory for sensitivities");
    for (int k = 0; k < z->np; k++) {
        if (RED(s))
            vtm__reduce_compress(s, z->dy0 + (size_t)k * s->n, NV(z->yS[k]));
        else
            memcpy(NV(z->yS[k]), z->dy0 + (size_t)k * s->n, sizeof(double) * (size_t)s->n);
        N_VConst(0.0, z->ypS[k]);
    }
    int rc = IDASensInit(s->ida, z->np, IDA_STAGGERED, res_sens, z->yS, z->ypS);
    if (rc >= 0)
        rc = sens_tolerances(s);
    if (rc >= 0)
        rc = IDASetSensErrCon(s->ida, z->no_errcon ? SUNFALSE : SUNTRUE);
    if (rc < 0)
        return vtm__fail(s->ctx, VTM_ESOLVER, NULL, "IDASensInit failed (%d)", rc);
    z->active = 1;
    return 0;
}

/* Consistent initial sensitivities at consistent (y, y'): with s_d (the
 * differential parts) given, F_y,a s_a + F_y',d s'_d = -(dF/dp + F_y,d s_d),
 * one sparse solve (KLU, its own matrix: algebraic columns of dF/dy,
 * differential columns of dF/dy') for every parameter. IDACalcIC's Newton on
 * the sensitivities with the states' stale Jacobian and line search failed
 * where a flow starts from rest (a pump's dm/dR1); the system is linear. */
int vtm__sens_consistent(vtm_sim *s, double t, const double *y, const double *yp)
{
    vtm__sens *z = s->sens;
    if (!z || !z->active)
        return 0;
    const vtm__reduce *red = RED(s);
    int nu = NU(s);
    if (vtm__sens_eval(s, -1, t, full(s, y, z->fy), full(s, yp, z->fyp), z->Jy, z->Jyp,
                       z->dFdp) != 0)
        return -1;
    sunindextype *cp = SUNSparseMatrix_IndexPointers(z->M), *ri = SUNSparseMatrix_IndexValues(z->M);
    double *v = SUNSparseMatrix_Data(z->M);
    const long *colptr = red ? red->colptr : s->colptr, *rowind = red ? red->rowind : s->rowind;
    long nnz = red ? red->nnz : s->nnz;
    for (int c = 0; c <= nu; c++)
        cp[c] = (sunindextype)colptr[c];
    for (long q = 0; q < nnz; q++) {
        ri[q] = (sunindextype)rowind[q];
        v[q] = 0;
    }
    /* a class of aliases is algebraic throughout (reduce.c joins algebraic
     * flows only), so a full column's kind is its reduced column's */
    double *fv = red ? z->fm : v;
    for (int c = 0; c < s->n; c++)
        for (long q = s->colptr[c]; q < s->colptr[c + 1]; q++)
            fv[q] = s->udiff[c] ? z->Jyp[q] : z->Jy[q];
    if (red)
        for (int c = 0; c < s->n; c++)
            for (long q = s->colptr[c]; q < s->colptr[c + 1]; q++)
                if (red->pos[q] >= 0)
                    v[red->pos[q]] += red->sign[c] * fv[q];
    if (SUNLinSolSetup(z->LS, z->M) != 0)
        return -1;
    double *r = NV(z->rhs), *fr = red ? z->fr : r;
    for (int k = 0; k < z->np; k++) {
        double *sk = NV(z->yS[k]), *spk = NV(z->ypS[k]);
        if (z->jump) /* the differential parts jump at an event (vtm__sens_event) */
            for (int c = 0; c < nu; c++)
                if (s->udiff[FULL_U(s, c)])
                    sk[c] = z->sminus[(size_t)k * nu + c] - (yp[c] - z->ypminus[c]) * z->tau[k];
        const double *fsk = full(s, sk, z->fs);
        memcpy(fr, z->dFdp + (size_t)k * s->neq, sizeof(double) * (size_t)s->neq);
        for (int c = 0; c < s->n; c++)
            if (s->udiff[c])
                for (long q = s->colptr[c]; q < s->colptr[c + 1]; q++)
                    fr[s->rowind[q]] += z->Jy[q] * fsk[c];
        if (red)
            kept_rows(s, fr, r);
        for (int i = 0; i < nu; i++)
            r[i] = -r[i];
        if (SUNLinSolSolve(z->LS, z->M, z->ytmp, z->rhs, 0.0) != 0)
            return -1;
        const double *x = NV(z->ytmp);
        for (int c = 0; c < nu; c++) {
            if (!isfinite(x[c]))
                return -1;
            if (s->udiff[FULL_U(s, c)])
                spk[c] = x[c];
            else {
                sk[c] = x[c];
                spk[c] = 0;
            }
        }
    }
    return 0;
}

/* Root function j at (t, y + e a, yp + e b), the sensitivity constant k (if
 * k >= 0 is a signal constant) moved by e. */
static double root_at(vtm_sim *s, int j, double t, const double *y, const double *yp,
                      const double *a, const double *b, double e, int k)
{
    vtm__sens *z = s->sens;
    for (int i = 0, nu = NU(s); i < nu; i++) {
        z->wy[i] = y[i] + e * (a ? a[i] : 0);
        z->wyp[i] = yp[i] + e * (b ? b[i] : 0);
    }
    double save = 0;
    if (k >= 0 && z->kind[k] == 1) {
        save = z->sig[k]->v;
        z->sig[k]->v = save + e;
        s->const_gen++; /* reduce.c keeps copies of some constants */
    }
    int rc = vtm__roots(s, t, full(s, z->wy, z->fs), full(s, z->wyp, z->fsp), z->g1);
    if (k >= 0 && z->kind[k] == 1) {
        z->sig[k]->v = save;
        s->const_gen++;
    }
    return rc ? NAN : z->g1[j];
}

/* At a located root (found: IDAGetRootInfo's array), before the modes change:
 * the switching time t_s moves with p, dt_s/dp = -(g_y s + g_p) / (dg/dt), so the
 * differential sensitivities jump by -(y'+ - y'-) dt_s/dp, y'+ the derivative
 * after the restart (Galan, Feehery and Barton 1999). The derivatives of g by
 * central differences of the root function along s (and p, for a signal
 * constant; a QUANTITY's explicit part of g is left out) and along y'.
 * vtm__sens_consistent applies it at the restart; vtm__sens_event_done ends it. */
void vtm__sens_event(vtm_sim *s, double t, const double *y, const double *yp, const int *found)
{
    vtm__sens *z = s->sens;
    if (!z || !z->active)
        return;
    z->jump = 0;
    int j = -1;
    for (int i = 0; i < s->nroots && j < 0; i++)
        if (found[i])
            j = i;
    if (j < 0 || vtm__sens_save(s, t) != 0)
        return;
    int nu = NU(s); /* y, yp, the sensitivities: the integrator's vectors */
    double ymax = 1e-3, ypmax = 0;
    for (int i = 0; i < nu; i++) {
        ymax = fmax(ymax, fabs(y[i]));
        ypmax = fmax(ypmax, fabs(yp[i]));
    }
    /* dg/dt along the trajectory, over a time step small against the time
     * scale of the states (max|y| / max|y'|) and against t itself: where every
     * y' vanishes at the root (a thermostat's opening held as its sensor comes
     * back, the only state) the first alone was 9e4 s and dg/dt garbage */
    double et = 1e-7 * fmax(1e-3, fmin(ypmax > 0 ? ymax / ypmax : 1.0, fmax(1.0, fabs(t))));
    double gp = root_at(s, j, t + et, y, yp, yp, NULL, et, -1);
    double gm = root_at(s, j, t - et, y, yp, yp, NULL, -et, -1);
    double dgdt = (gp - gm) / (2 * et);
    if (!isfinite(dgdt) || dgdt == 0)
        return;
    for (int k = 0; k < z->np; k++) {
        const double *sk = NV(z->yS[k]), *spk = NV(z->ypS[k]);
        double smax = 0;
        for (int i = 0; i < nu; i++)
            smax = fmax(smax, fabs(sk[i]));
        double pk = z->pbar[k];
        double e = 1e-7 * fmin(pk, smax > 0 ? ymax / smax : pk);
        double a = root_at(s, j, t, y, yp, sk, spk, e, k);
        double b = root_at(s, j, t, y, yp, sk, spk, -e, k);
        double dg = (a - b) / (2 * e);
        z->tau[k] = isfinite(dg) ? -dg / dgdt : 0;
        memcpy(z->sminus + (size_t)k * nu, sk, sizeof(double) * (size_t)nu);
    }
    memcpy(z->ypminus, yp, sizeof(double) * (size_t)nu);
    z->jump = 1;
}

void vtm__sens_event_done(vtm_sim *s)
{
    if (s->sens)
        s->sens->jump = 0;
}

int vtm__sens_reinit(vtm_sim *s)
{
    vtm__sens *z = s->sens;
    if (!z || !z->active)
        return 0;
    int rc = IDASensReInit(s->ida, IDA_STAGGERED, z->yS, z->ypS);
    /* the tolerances and the error control again (cheap; IDASensToggleOff
     * in calc_ic may leave them as it found them, or not) */
    if (rc >= 0)
        rc = sens_tolerances(s);
    if (rc >= 0)
        rc = IDASetSensErrCon(s->ida, z->no_errcon ? SUNFALSE : SUNTRUE);
    return rc;
}

int vtm__sens_get_ic(vtm_sim *s)
{
    vtm__sens *z = s->sens;
    if (!z || !z->active)
        return 0;
    return IDAGetSensConsistentIC(s->ida, z->yS, z->ypS);
}

int vtm__sens_save(vtm_sim *s, double t)
{
    vtm__sens *z = s->sens;
    if (!z || !z->active)
        return 0;
    /* at t within the last step; where the dense output has no interval there
     * (a restart before any step since the last one) the values of the last
     * restart stay, and 1 says so: the consistent solve that follows
     * recomputes all but the differential parts, which had no step to move */
    for (int k = 0; k < z->np; k++)
        if (IDAGetSensDky1(s->ida, t, 0, k, z->yS[k]) < 0 ||
            IDAGetSensDky1(s->ida, t, 1, k, z->ypS[k]) < 0)
            return 1;
    return 0;
}

void vtm__sens_copy(vtm_sim *s, int to_scratch)
{
    vtm__sens *z = s->sens;
    if (!z || !z->active)
        return;
    for (int k = 0; k < z->np; k++)
        if (to_scratch) {
            N_VScale(1.0, z->yS[k], z->saveS[k]);
            N_VScale(1.0, z->ypS[k], z->savepS[k]);
        } else {
            N_VScale(1.0, z->saveS[k], z->yS[k]);
            N_VScale(1.0, z->savepS[k], z->ypS[k]);
        }
}

/* ---- results -------------------------------------------------------------------- */

vtm_status vtm__sens_var(vtm_sim *s, double t, int var, double *dvar_dp)
{
    if (!s || !dvar_dp || var < 0 || var >= s->nvars)
        return s ? vtm__fail(s->ctx, VTM_EINVAL, NULL, "vtm__sens_var: bad arguments") : VTM_EINVAL;
    vtm__sens *z = s->sens;
    if (!z)
        return vtm__fail(s->ctx, VTM_EINVAL, NULL, "vtm__sens_var: no sensitivities were set up");
    int n = s->n, np = z->np, live = 1;
    double none[1] = {0};
    const double *y = none, *yp = none;
    if (s->ida) {
        long steps = 0;
        if (!z->active)
            return vtm__fail(s->ctx, VTM_EINVAL, NULL,
                             "vtm__sens_var: the integrator started without sensitivities");
        if (IDAGetNumSteps(s->ida, &steps) == 0 && steps > 0) {
            /* the integrator's dense output at t */
            if (IDAGetDky(s->ida, t, 0, z->ytmp) < 0 || IDAGetDky(s->ida, t, 1, z->yptmp) < 0 ||
                IDAGetSensDky(s->ida, t, 0, z->dkyS) < 0)
                return vtm__fail(s->ctx, VTM_EINVAL, NULL,
                                 "vtm__sens_var: t = %g s is not within the last step", t);
            live = 0;
            y = NV(z->ytmp);
            yp = NV(z->yptmp);
        } else { /* at the (consistent) start */
            y = NV(s->yy);
            yp = NV(s->yyp);
        }
        y = full(s, y, z->fy);
        yp = full(s, yp, z->fyp);
    }
    const vtm__reduce *red = s->ida ? RED(s) : NULL;
    vtm_dual g;
    for (int k = 0; k < np; k++) {
        if (k % VTM__SENS_GROUP == 0) { /* a group of parameters at a time */
            int hi = k + VTM__SENS_GROUP < np ? k + VTM__SENS_GROUP : np;
            double v = vtm__var_value_sens(s, var, k, hi, t, y, yp, &g);
            if (!isfinite(v) && s->ctx->code)
                return s->ctx->code;
        }
        const double *sk = n && s->ida ? NV(live ? z->yS[k] : z->dkyS[k]) : NULL;
        double d = 0;
        for (int i = 0; i < g.n; i++) {
            int u = g.idx[i];
            if (u < n)
                d += g.d[i] * (!sk ? 0 : red ? red->sign[u] * sk[red->col[u]] : sk[u]);
            else if (u == n + k)
                d += g.d[i];
        }
        dvar_dp[k] = d;
    }
    return VTM_OK;
}
