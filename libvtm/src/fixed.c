/*
 * fixed.c -- the fixed-step real-time solver (simulation: {solver: fixed}).
 *
 * Seed 001 (section 3.3) runs a cooling model with a fixed-step Euler method
 * at 1 kHz and a turnaround of about 0.1 ms per step. Here the DAE
 * F(t, y, y') = 0 as the components write it (algebraic equations included)
 * is discretised on the grid t_k = start + k h:
 *   euler  y'_k = (y_k - y_{k-1}) / h                       cj = 1/h
 *   bdf2   y'_k = (3 y_k - 4 y_{k-1} + y_{k-2}) / (2h)      cj = 3/(2h)
 *          (started, and restarted after a mode change, by one Euler step)
 * i.e. y'_k = cj y_k + c with c from the history, and F(t_k, y_k, cj y_k + c)
 * = 0 is solved by at most `newton` Newton iterations with the matrix
 * dF/dy + cj dF/dy' (the components' analytic Jacobian, the build's CSC
 * pattern) factored by KLU and frozen across steps. The numeric factors are
 * renewed (klu_l_refactor: the symbolic analysis and the pivot order kept, no
 * allocation) only
 *   - when Newton has not converged within its bound, or its rate of
 *     convergence says it will not in the iterations left: once per step, at
 *     the current iterate, then up to `newton` more iterations; also when the
 *     step began with fresh factors, which were taken at the predictor (the
 *     step after a mode change, whose solution may lie far from it: ev_thermal
 *     at 10 ms, a valve4 switching its paths, 668 -> 7.99 -> 3.7 with the
 *     predictor's factors, accepted unconverged twice, then a radiator volume
 *     at -14179 K; with the renewal 2 steps unconverged by 3e-5 kg/s in a
 *     near-zero flow, and the run ends);
 *   - after an event that changed a mode (the Jacobian changes there), and
 *     when bdf2 changes cj after its Euler start;
 *   so a step costs at most 2 newton residuals and solves + 2 Jacobians and
 *   refactorizations (one only after a mode change or cj change), and a step
 *   that has not converged one residual and solve more (the guard below);
 *   - every refactor_every steps when that is set (0, the default: never by
 *     schedule; a thermal model's Jacobian drifts slowly, and a scheduled
 *     refactorization makes every K-th step the slow one).
 * Newton converges when the weighted RMS norm of its update, weights
 * 1/(rtol |y_i| + atol) from the model's tolerances, is at most
 * VTM__FIXED_CONV. A step that still has not converged is accepted and
 * counted (nonconverged: accept, the default: a real-time loop must go on)
 * or fails the run (nonconverged: fail) naming the time and the component of
 * the largest residual.
 *
 * The divergence guard: a step keeps its best iterate (the smallest update
 * norm among those whose residual was valid; the predictor is rebuilt, not
 * copied, so a step converging at once copies nothing). Where the first
 * Newton leaves a component's domain (or a residual is not finite) the
 * factors are renewed at the best iterate and Newton goes on from it; where
 * the second leaves the domain, or its last iterate (its norm taken with one
 * more residual and solve) is no better than the best, the step accepts the
 * best (nonconverged: accept) and counts it as guarded. A bounded Newton from
 * a far start (a tenfold pump speed jump at 50 ms: the chord on the old
 * flow's factors overshoots, the renewal at the overshot iterate leaves the
 * domain) so lags for some steps instead of failing the run with a
 * temperature below 0 K (tests/test_fixed.c guard_speed_jump). Only a step
 * with no valid iterate at all (its predictor outside a domain) fails.
 *
 * Energy accounts are integrated by the same formula as the states
 * (q_k = q_{k-1} + h r_k; bdf2: (4 q_{k-1} - q_{k-2} + 2h r_k)/3), so the
 * balance closes to the Newton tolerance, exactly for a linear capacity.
 *
 * Events are looked for at step ends only: after a step the root functions
 * are evaluated, and where one changed sign the component's event is called
 * at t_k and the next step starts in the new mode. No step is split (a
 * real-time loop cannot): a switch acts up to one step (h) late. Held inputs
 * are read at t_k, so their jumps land on the first grid instant at or after
 * them, also within one step.
 *
 * A run whose stop is off the grid ends with one shorter Euler step there.
 *
 * The reduced system. Where the build found a structural reduction
 * (reduce.c: series flows aliased, pressures along chains torn) and the
 * adaptive solver would use it (solve.c: not turned off, no sensitivities
 * declared), all of the above runs on the reduced vector as IDAS does: s->yy,
 * s->yyp, the history, the predictor, the KLU factors (the reduced Jacobian,
 * its pattern red->colptr/rowind) and the norms (IDAS's weights on the
 * reduced vector: each unknown Newton solves for counts once, solve.c). The
 * components evaluate at the full (y, y') reduce.c expands; the accounts, the
 * roots and events, the stored energies, the failure messages and the timing
 * samples read the full state (full_of), outputs and vtm_sim_var_value too
 * (solve.c's FY: expanded once per step, vtm__fixed_full_current).
 *
 * Start: the algebraic unknowns of the initial values are a guess. One
 * implicit Euler step of VTM__FIXED_INIT_H s, with a fresh Jacobian at every
 * iteration (up to VTM__FIXED_INIT_ITERS) and the zero-flow regularisation
 * widened then narrowed back (as solve.c's continuation), makes them
 * consistent while the states move by ~1e-9 of their rates: the one
 * expensive step, seed 001's "initialization spike".
 *
 * Every work array is allocated at the start; a step allocates nothing
 * (tests/test_fixed.c counts through the library's allocator) and costs at
 * most the bound above.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <klu.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include "internal.h"

#define NV(v) ((v) ? N_VGetArrayPointer((N_Vector)(v)) : (double *)NULL)
#define VTM__FIXED_CONV 0.1       /* Newton: converged at wrms(update) <= this */
#define VTM__FIXED_INIT_H 1e-9    /* [s] the start's consistency step */
#define VTM__FIXED_INIT_ITERS 60
#define VTM__FIXED_BINS 24        /* timing histogram: bin b holds [2^b, 2^(b+1)) x 64 ns */
#define VTM__FIXED_SAMPLE 1024    /* per-component timing on one step in this many */

struct vtm__fixed {
    /* the system Newton works on: the reduced one where the build found a
     * reduction (reduce.c: nu unknowns, its pattern and error-weight factors;
     * components still see the full (y, y'), expanded), else the full one */
    vtm__reduce *red;
    int nu;
    long nnz;
    long *colptr, *rowind;  /* the pattern KLU factors */
    double h, cj;
    int method, newton, fail;
    long refactor_every, since_refactor;
    long k;                 /* steps taken: t = start + k h */
    int history;            /* steps of history available for bdf2 (0, 1, 2) */
    int need_refactor;
    klu_l_common common;
    klu_l_symbolic *sym;
    klu_l_numeric *num;
    double *J, *F, *c, *w, *y1, *y2, *ysave, *ypsave, *g, *gnew, *q1, *q2, *rates, *y0r;
    int *found;
    /* the divergence guard: the step's best iterate so far (smallest update
     * norm), best_at 0 none, 1 the predictor (rebuilt from y1, y2: no copy in
     * a step that converges at once), 2 ybest; ycand the iterate being tried */
    double *ybest, *ycand, best_nrm;
    int best_at, tried, predicted;
    int full_ok;            /* s->red->yv, ypv hold the current state's expansion (FY) */
    /* counts */
    long iterations, refactors, unconverged, guarded;
    /* timing (vtm_sim_timing_report) */
    long hist[VTM__FIXED_BINS];
    double sum_s, worst_s, worst_t, first_s;
    long timed;
    double *comp_res_s, *comp_jac_s; /* per component, summed over the samples */
    long samples;
    double *Fs, *Js;                 /* the samples' scratch */
};

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void vtm__fixed_free(vtm_sim *s)
{
    struct vtm__fixed *f = s->fixed;
    if (!f)
        return;
    if (f->num)
        klu_l_free_numeric(&f->num, &f->common);
    if (f->sym)
        klu_l_free_symbolic(&f->sym, &f->common);
    double *arrays[] = {f->J,  f->F,  f->c,      f->w,      f->y1,   f->y2,
                        f->ysave, f->ypsave, f->g,  f->gnew, f->q1,   f->q2,
                        f->rates, f->comp_res_s, f->comp_jac_s, f->Fs, f->Js, f->ybest,
                        f->ycand, f->y0r};
    for (size_t i = 0; i < sizeof arrays / sizeof *arrays; i++)
        free(arrays[i]);
    free(f->found);
    free(f);
    s->fixed = NULL;
}

int vtm__fixed_full_current(const vtm_sim *s) { return s->fixed && s->fixed->full_ok; }
void vtm__fixed_full_done(vtm_sim *s)
{
    if (s->fixed)
        s->fixed->full_ok = 1;
}

/* yp = cj y + c. The per-step loops read their scalars and arrays into
 * restrict-qualified locals: otherwise every store may alias f or s->model and
 * each element reloads them (the loops then also vectorize). */
static void set_yp(const struct vtm__fixed *f, int n, const double *restrict y,
                   double *restrict yp)
{
    const double cj = f->cj, *restrict c = f->c;
    for (int i = 0; i < n; i++)
        yp[i] = cj * y[i] + c[i];
}

/* The residual and the Jacobian of the system Newton works on (f->red: the
 * reduced one, its rows and columns; reduce.c evaluates the components on
 * the expanded vectors). */
static int sys_residual(vtm_sim *s, double t, const double *y, const double *yp, double *F)
{
    return s->fixed->red ? vtm__reduce_residual(s, t, y, yp, F) : vtm__residual(s, t, y, yp, F);
}

static int sys_jacobian(vtm_sim *s, double t, const double *y, const double *yp, double cj,
                        double *J)
{
    return s->fixed->red ? vtm__reduce_jacobian(s, t, y, yp, cj, J)
                         : vtm__jacobian(s, t, y, yp, cj, J);
}

/* The full (y, y') of Newton's: without a reduction themselves, with one
 * expanded into its scratch (acc: only the torn pressures the energy
 * accounts read computed, as solve.c's quad_fn). 0, 1 a state outside a
 * domain, -1 failed. */
static int full_of(vtm_sim *s, double t, const double *y, const double *yp, const double **fy,
                   const double **fyp, int acc)
{
    vtm__reduce *r = s->fixed->red;
    if (!r) {
        *fy = y;
        *fyp = yp;
        return 0;
    }
    int rc = acc ? vtm__reduce_full_acc(s, t, y, yp, r->y, r->yp)
                 : vtm__reduce_full(s, t, y, yp, r->y, r->yp);
    r->key_ok = 0; /* r->y no longer the last residual's */
    *fy = r->y;
    *fyp = r->yp;
    return rc;
}

/* Evaluate the Jacobian at (t, y, yp) and factor it: klu_l_factor the first
 * time (full), klu_l_refactor after (same pivots, no allocation). Returns 0. */
static int refactor(vtm_sim *s, double t, const double *y, const double *yp, int full)
{
    struct vtm__fixed *f = s->fixed;
    if (sys_jacobian(s, t, y, yp, f->cj, f->J) != 0)
        return -1;
    s->stats.jacobians++;
    f->refactors++;
    f->since_refactor = 0;
    f->need_refactor = 0;
    for (long i = 0; i < f->nnz; i++)
        if (!isfinite(f->J[i]))
            return -1;
    if (full || !f->num) {
        if (f->num)
            klu_l_free_numeric(&f->num, &f->common);
        f->num = klu_l_factor(f->colptr, f->rowind, f->J, f->sym, &f->common);
        return f->num ? 0 : -1;
    }
    /* a pivot that became zero (klu_l_refactor fails with KLU_SINGULAR: KLU
     * halts there by default) or tiny under the kept order: factor afresh, new
     * pivots (allocates, so only where the frozen order has failed: tractor_cem
     * at 77.21 s, where a pivot of the order chosen at the start vanishes) */
    int ok = klu_l_refactor(f->colptr, f->rowind, f->J, f->sym, f->num, &f->common);
    if (!ok && f->common.status != KLU_SINGULAR)
        return -1;
    if (!ok || f->common.status == KLU_SINGULAR ||
        (klu_l_rcond(f->sym, f->num, &f->common) && f->common.rcond < 1e-14)) {
        klu_l_free_numeric(&f->num, &f->common);
        f->num = klu_l_factor(f->colptr, f->rowind, f->J, f->sym, &f->common);
        return f->num ? 0 : -1;
    }
    return 0;
}

/* Up to `iters` Newton iterations on F(t, y, cj y + c) = 0 from y (in place);
 * fresh: a new Jacobian at every iteration; give_up: return as soon as the
 * rate of convergence says the remaining iterations will not do (the caller
 * then renews the factors at the iterate and goes on). Returns 1 converged,
 * 0 not, -1 an evaluation failed (invalid state, non-finite residual or
 * factorization). */
static int newton(vtm_sim *s, double t, double *y, double *yp, int iters, int fresh, int give_up,
                  int guard)
{
    struct vtm__fixed *f = s->fixed;
    int n = f->nu;
    double prev = 0;
    for (int it = 0; it < iters; it++) {
        /* the iterate, kept should its update norm be the step's best (the
         * step's first iterate, the predictor, is rebuilt instead) */
        if (guard && f->tried > 0)
            memcpy(f->ycand, y, sizeof(double) * (size_t)n);
        if (fresh && refactor(s, t, y, yp, 1) != 0)
            return -1;
        int rc = sys_residual(s, t, y, yp, f->F);
        s->stats.residuals++;
        if (rc != 0)
            return -1;
        const double *restrict dy = f->F, *restrict w = f->w;
        double sum = 0;
        for (int i = 0; i < n; i++)
            sum += dy[i] * 0.0;
        if (!isfinite(sum))
            return -1;
        if (!klu_l_solve(f->sym, f->num, n, 1, f->F, &f->common))
            return -1;
        const double cj = f->cj, *restrict c = f->c;
        double nrm = 0;
        for (int i = 0; i < n; i++) { /* the update, yp = cj y + c, the norm */
            y[i] -= dy[i];
            yp[i] = cj * y[i] + c[i];
            double e = dy[i] * w[i];
            nrm += e * e;
        }
        f->iterations++;
        s->stats.nonlinear_iterations++;
        nrm = sqrt(nrm / (n > 0 ? n : 1));
        if (!isfinite(nrm))
            return -1;
        if (nrm <= VTM__FIXED_CONV)
            return 1;
        if (guard) {
            if (nrm < f->best_nrm) {
                f->best_nrm = nrm;
                if (f->tried > 0) {
                    double *b = f->ybest;
                    f->ybest = f->ycand;
                    f->ycand = b;
                }
                f->best_at = f->tried > 0 ? 2 : 1;
            }
            f->tried++;
        }
        /* linear convergence at rate r (frozen factors) reaches the tolerance
         * in the iterations left only if nrm r^left <= CONV */
        if (give_up && it > 0) {
            double r = nrm / prev;
            if (r >= 0.9 || nrm * pow(r, iters - 1 - it) > VTM__FIXED_CONV)
                return 0;
        }
        prev = nrm;
    }
    return 0;
}

/* The divergence guard. The update norm of an iterate (the weighted RMS of
 * J^-1 F at it, the quantity the convergence test reads, in the unknowns'
 * units and weights; a residual norm would mix W, kg/s and Pa without a
 * scale) measures its distance from the step's solution, so the step's best
 * iterate is the one of the smallest update norm whose residual was valid.
 * last_norm: that norm at the last iterate, which Newton's bound left
 * unevaluated (one more residual and solve, in an unconverged step only);
 * returns -1 where it is outside a component's domain or not finite. */
static int last_norm(vtm_sim *s, double t, const double *y, const double *yp, double *out)
{
    struct vtm__fixed *f = s->fixed;
    int n = f->nu;
    int rc = sys_residual(s, t, y, yp, f->F);
    s->stats.residuals++;
    if (rc != 0)
        return -1;
    for (int i = 0; i < n; i++)
        if (!isfinite(f->F[i]))
            return -1;
    if (!klu_l_solve(f->sym, f->num, n, 1, f->F, &f->common))
        return -1;
    double nrm = 0;
    for (int i = 0; i < n; i++) {
        double e = f->F[i] * f->w[i];
        nrm += e * e;
    }
    *out = sqrt(nrm / (n > 0 ? n : 1));
    return isfinite(*out) ? 0 : -1;
}

/* Back to the step's best iterate (best_at > 0): the predictor as the step
 * made it, or the copy. */
static void to_best(vtm_sim *s, double *y, double *yp)
{
    struct vtm__fixed *f = s->fixed;
    int n = f->nu;
    const double *restrict y1 = f->y1, *restrict y2 = f->y2;
    if (f->best_at == 2)
        memcpy(y, f->ybest, sizeof(double) * (size_t)n);
    else
        for (int i = 0; i < n; i++)
            y[i] = f->predicted ? 2.0 * y1[i] - y2[i] : y1[i];
    set_yp(f, n, y, yp);
}

/* Weights from the last accepted state, 1/(rtol |y_i| + atol) on the vector
 * Newton works on (the reduced one with a reduction: as IDAS's, solve.c). */
static void set_weights(vtm_sim *s, const double *y)
{
    const double rtol = s->model->rtol, atol = s->model->atol;
    double *restrict w = s->fixed->w;
    for (int i = 0, n = s->fixed->nu; i < n; i++)
        w[i] = 1.0 / (rtol * fabs(y[i]) + atol);
}

/* The failure of a step at t: the component with the largest residual. */
static vtm_status step_failure(vtm_sim *s, double t, const char *what)
{
    const double *y = NV(s->yy), *yp = NV(s->yyp);
    double worst = -1;
    int wi = -1;
    /* the full residual (the reduced one leaves it in red->F) */
    struct vtm__fixed *f = s->fixed;
    const double *F = f->red ? f->red->F : s->scratchF;
    int rc = f->red ? vtm__reduce_residual(s, t, y, yp, f->F)
                    : vtm__residual(s, t, y, yp, s->scratchF);
    if (rc > 0 && s->invalid_msg[0])
        return vtm__fail(s->ctx, VTM_ESOLVER, NULL,
                         "fixed step failed at t = %.6g s in component %s (%s)", t, s->invalid_msg,
                         what);
    for (int i = 0; i < s->neq; i++) {
        double v = fabs(F[i]);
        if (!isfinite(v) || v > worst) {
            worst = isfinite(v) ? v : INFINITY;
            wi = i;
            if (!isfinite(v))
                break;
        }
    }
    s->t_last_fail = t;
    if (wi < 0)
        return vtm__fail(s->ctx, VTM_ESOLVER, NULL, "fixed step failed at t = %.6g s (%s)", t,
                         what);
    return vtm__fail(s->ctx, VTM_ESOLVER, NULL,
                     "fixed step failed at t = %.6g s in component %s (%s; largest residual "
                     "%.3g in %s)", t, s->comps[s->eowner[wi]].def->name, what, worst,
                     s->ename[wi]);
}

vtm_status vtm__fixed_start(vtm_sim *s)
{
    vtm_model *m = s->model;
    if (s->neq != s->n)
        return vtm__fail(s->ctx, VTM_EINTERNAL, NULL, "%d equations for %d unknowns", s->neq,
                         s->n);
    SUNContext sun;
    if (SUNContext_Create(NULL, &sun) != 0)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "SUNContext_Create failed");
    s->sunctx = sun;
    struct vtm__fixed *f = s->fixed = vtm__alloc(sizeof *f);
    if (!f)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    /* the reduced system where the build found one and it is not turned off
     * (as solve.c decides; the fixed step integrates no sensitivities, and a
     * study that declares them runs the full system as the adaptive baseline
     * does): s->yy, s->yyp are then the reduced vectors, and vtm__sim_y and
     * the outputs expand them */
    if (s->red)
        s->red->active = vtm__reduce_wanted(s) && !s->sens && !s->sens_declared;
    f->red = s->red && s->red->active ? s->red : NULL;
    if (f->red && f->red->neq != f->red->n)
        return vtm__fail(s->ctx, VTM_EINTERNAL, NULL, "%d reduced equations for %d unknowns",
                         f->red->neq, f->red->n);
    int n = f->nu = f->red ? f->red->n : s->n;
    f->nnz = f->red ? f->red->nnz : s->nnz;
    f->colptr = f->red ? f->red->colptr : s->colptr;
    f->rowind = f->red ? f->red->rowind : s->rowind;
    s->yy = N_VNew_Serial(n, sun);
    s->yyp = N_VNew_Serial(n, sun);
    if (s->nacc > 0)
        s->yq = N_VNew_Serial(s->nacc, sun);
    size_t dn = sizeof(double) * (size_t)(n ? n : 1), dr = sizeof(double) * (size_t)(s->nroots + 1),
           da = sizeof(double) * (size_t)(s->nacc + 1), dc = sizeof(double) * (size_t)(s->ncomps + 1),
           dz = sizeof(double) * (size_t)(f->nnz + 1),
           dfn = sizeof(double) * (size_t)(s->n + 1), dfz = sizeof(double) * (size_t)(s->nnz + 1);
    f->J = vtm__alloc(dz);
    f->Js = vtm__alloc(dfz); /* the samples: one component's full rows and entries */
    f->F = vtm__alloc(dn);
    f->Fs = vtm__alloc(dfn);
    f->y0r = vtm__alloc(dn);
    f->c = vtm__alloc(dn);
    f->w = vtm__alloc(dn);
    f->y1 = vtm__alloc(dn);
    f->y2 = vtm__alloc(dn);
    f->ysave = vtm__alloc(dn);
    f->ypsave = vtm__alloc(dn);
    f->ybest = vtm__alloc(dn);
    f->ycand = vtm__alloc(dn);
    f->g = vtm__alloc(dr);
    f->gnew = vtm__alloc(dr);
    f->found = vtm__alloc(sizeof(int) * (size_t)(s->nroots + 1));
    f->q1 = vtm__alloc(da);
    f->q2 = vtm__alloc(da);
    f->rates = vtm__alloc(da);
    f->comp_res_s = vtm__alloc(dc);
    f->comp_jac_s = vtm__alloc(dc);
    if (!s->yy || !s->yyp || (s->nacc > 0 && !s->yq) || !f->J || !f->Js || !f->F || !f->Fs ||
        !f->c || !f->w || !f->y1 || !f->y2 || !f->ysave || !f->ypsave ||
        !f->ybest || !f->ycand || !f->g || !f->gnew ||
        !f->found || !f->q1 || !f->q2 || !f->rates || !f->comp_res_s || !f->comp_jac_s ||
        !f->y0r)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    if (s->yq)
        N_VConst(0.0, (N_Vector)s->yq);
    f->h = m->fixed_step;
    f->method = m->fixed_method;
    f->newton = (int)m->fixed_newton;
    f->fail = m->fixed_fail;
    f->refactor_every = (long)m->fixed_refactor;
    f->worst_t = m->start;
    s->stats.fixed_step = f->h;
    double *y = NV(s->yy), *yp = NV(s->yyp);
    if (f->red) {
        vtm__reduce_compress(s, s->y0, f->y0r);
        vtm__reduce_compress(s, s->yp0, yp);
    } else {
        memcpy(f->y0r, s->y0, dn);
        memcpy(yp, s->yp0, dn);
    }
    memcpy(y, f->y0r, dn);
    klu_l_defaults(&f->common);
    f->sym = klu_l_analyze(n, f->colptr, f->rowind, &f->common);
    if (!f->sym)
        return vtm__fail(s->ctx, VTM_ESOLVER, NULL, "KLU could not analyse the Jacobian's pattern");
    s->t = m->start;
    unsigned fpu = vtm__fpu_enter();
    /* the start's consistency step: y'= (y - y0)/hi, fresh Jacobians, the
     * zero-flow regularisation widened 10^4 times then narrowed by 10 */
    double hi = VTM__FIXED_INIT_H;
    f->cj = 1.0 / hi;
    for (int i = 0; i < n; i++)
        f->c[i] = -f->y0r[i] / hi;
    set_weights(s, y);
    set_yp(f, n, y, yp);
    int rc = 1;
    for (double scale = 1e4; scale >= 1 && rc >= 0; scale /= 10) {
        s->reg_scale = scale;
        rc = newton(s, m->start, y, yp, VTM__FIXED_INIT_ITERS, 1, 0, 0);
    }
    s->reg_scale = 1;
    if (rc <= 0) {
        /* straight from the guess at the run's regularisation */
        memcpy(y, f->y0r, dn);
        set_yp(f, n, y, yp);
        rc = newton(s, m->start, y, yp, VTM__FIXED_INIT_ITERS, 1, 0, 0);
    }
    vtm_status st = VTM_OK;
    if (rc <= 0)
        st = step_failure(s, m->start, "no consistent initial values within the start's "
                                       "Newton iterations");
    /* modes from the consistent values */
    const double *fy, *fyp;
    if (!st && s->nroots > 0 && full_of(s, m->start, y, yp, &fy, &fyp, 0) >= 0 &&
        vtm__events(s, m->start, fy, fyp, NULL)) {
        rc = newton(s, m->start, y, yp, VTM__FIXED_INIT_ITERS, 1, 0, 0);
        if (rc <= 0)
            st = step_failure(s, m->start, "no consistent initial values after the modes changed");
    }
    if (!st && s->nroots > 0 &&
        (full_of(s, m->start, y, yp, &fy, &fyp, 0) < 0 || vtm__roots(s, m->start, fy, fyp, f->g) != 0))
        st = step_failure(s, m->start, "root functions");
    if (!st && full_of(s, m->start, y, yp, &fy, &fyp, 0) < 0)
        st = step_failure(s, m->start, "the torn pressures");
    vtm__fpu_leave(fpu);
    if (st)
        return st;
    for (int i = 0; i < s->ncomps; i++)
        s->stored0[i] = vtm__stored(s, i, s->t, fy, fyp);
    f->need_refactor = 1; /* the run's cj */
    f->history = 0;
    s->started = 1;
    s->next_out = m->start;
    return VTM_OK;
}

/* Time each component's residual and Jacobian at the current state. */
static void sample_components(vtm_sim *s, double t, const double *yr, const double *ypr)
{
    struct vtm__fixed *f = s->fixed;
    const double *y, *yp;
    if (full_of(s, t, yr, ypr, &y, &yp, 0) < 0)
        return;
    for (int i = 0; i < s->ncomps; i++) {
        double t0 = now_s();
        vtm__residual_of(s, i, t, y, yp, f->Fs);
        double t1 = now_s();
        vtm__jacobian_of(s, i, t, y, yp, f->cj, f->Js);
        double t2 = now_s();
        f->comp_res_s[i] += t1 - t0;
        f->comp_jac_s[i] += t2 - t1;
    }
    f->samples++;
}

/* One step from s->t to start + (k+1) h, or (t_to > s->t: the run's stop
 * off the grid) one shorter Euler step to t_to. */
static vtm_status one_fixed_step(vtm_sim *s, double t_to)
{
    struct vtm__fixed *f = s->fixed;
    vtm_model *m = s->model;
    int n = f->nu, partial = t_to > s->t;
    f->full_ok = 0; /* the state moves */
    double *y = NV(s->yy), *yp = NV(s->yyp);
    double t = partial ? t_to : m->start + (double)(f->k + 1) * f->h;
    double h = partial ? t - s->t : f->h;
    int bdf2 = !partial && f->method == VTM__FIXED_BDF2 && f->history >= 1;
    double cj = bdf2 ? 1.5 / h : 1.0 / h;
    if (cj != f->cj)
        f->need_refactor = 1;
    f->cj = cj;
    /* history: y1 = y_k, y2 = y_{k-1}; the two buffers rotate (the old y1
     * becomes y2 without a copy) and y is copied into y1 in the pass below */
    if (f->history >= 1) {
        double *b = f->y2;
        f->y2 = f->y1;
        f->y1 = b;
    }
    /* in one pass over the unknowns: the history, c of the method, the
     * predictor (linear extrapolation once two steps follow the start or the
     * last mode change: the first step after one may jump, and extrapolating
     * that jump sent a gas volume below 0 K, truck_cooling at 1 ms), yp = cj y
     * + c and the weights from the last accepted state (as set_yp and
     * set_weights); one loop per case, so that each is branch-free */
    double *restrict y1 = f->y1, *restrict yy = y, *restrict yyp = yp;
    const double *restrict y2 = f->y2;
    double *restrict c = f->c, *restrict w = f->w;
    const double rtol = m->rtol, atol = m->atol, h2 = 2.0 * h;
    int predict = f->history >= 2;
    if (bdf2 && predict) {
        for (int i = 0; i < n; i++) {
            double a = yy[i], b = y2[i], ci = (-4.0 * a + b) / h2, yi = 2.0 * a - b;
            y1[i] = a;
            c[i] = ci;
            yy[i] = yi;
            yyp[i] = cj * yi + ci;
            w[i] = 1.0 / (rtol * fabs(a) + atol);
        }
    } else if (bdf2) {
        for (int i = 0; i < n; i++) {
            double a = yy[i], ci = (-4.0 * a + y2[i]) / h2;
            y1[i] = a;
            c[i] = ci;
            yyp[i] = cj * a + ci;
            w[i] = 1.0 / (rtol * fabs(a) + atol);
        }
    } else if (predict) {
        for (int i = 0; i < n; i++) {
            double a = yy[i], ci = -a / h, yi = 2.0 * a - y2[i];
            y1[i] = a;
            c[i] = ci;
            yy[i] = yi;
            yyp[i] = cj * yi + ci;
            w[i] = 1.0 / (rtol * fabs(a) + atol);
        }
    } else {
        for (int i = 0; i < n; i++) {
            double a = yy[i], ci = -a / h;
            y1[i] = a;
            c[i] = ci;
            yyp[i] = cj * a + ci;
            w[i] = 1.0 / (rtol * fabs(a) + atol);
        }
    }
    if (f->refactor_every > 0 && f->since_refactor >= f->refactor_every)
        f->need_refactor = 1;
    if (f->need_refactor && refactor(s, t, y, yp, 0) != 0)
        return step_failure(s, t, "Jacobian evaluation or factorization failed");
    f->best_nrm = INFINITY;
    f->best_at = f->tried = 0;
    f->predicted = predict;
    int rc = newton(s, t, y, yp, f->newton, 0, 1, 1), guarded = 0;
    if (rc < 0 && f->best_at) {
        /* the guard: Newton left a component's domain (or a residual was not
         * finite); renew the factors at the best iterate and go on from it */
        to_best(s, y, yp);
        guarded = 1;
        rc = 0;
    }
    if (rc == 0) {
        /* the factors did not do (frozen from an earlier step, or fresh but at
         * the predictor, far from this step's solution: the first step after a
         * mode change): renew them at this iterate, once (at the best where
         * the Jacobian cannot be had at the last: a state outside a domain) */
        if (refactor(s, t, y, yp, 0) != 0) {
            if (!f->best_at || guarded)
                return step_failure(s, t, "Jacobian evaluation or factorization failed");
            to_best(s, y, yp);
            guarded = 1;
            if (refactor(s, t, y, yp, 0) != 0)
                return step_failure(s, t, "Jacobian evaluation or factorization failed");
        }
        rc = newton(s, t, y, yp, f->newton, 0, 0, 1);
        double nrm = INFINITY;
        if (!f->fail && f->best_at &&
            (rc < 0 || (rc == 0 && (last_norm(s, t, y, yp, &nrm) != 0 || !(nrm < f->best_nrm))))) {
            /* the guard (nonconverged: accept; fail fails the step anyway,
             * naming the domain): Newton left the domain, or its last iterate
             * is no better than its best (it diverged): accept the best */
            to_best(s, y, yp);
            guarded = 1;
            rc = 0;
        }
    }
    if (rc < 0) {
        s->t = t;
        return step_failure(s, t, "a residual was not finite or a state left its domain");
    }
    if (guarded) {
        f->guarded++;
        s->stats.guarded++;
    }
    if (rc == 0) {
        f->unconverged++;
        s->stats.unconverged++;
        if (f->fail) {
            s->t = t;
            return step_failure(s, t, "Newton did not converge within its bound "
                                      "(simulation.nonconverged: fail)");
        }
    }
    f->since_refactor++;
    f->k++;
    s->t = t;
    s->stats.steps++;
    /* accounts by the same formula */
    const double *fy, *fyp;
    if (s->nacc > 0) {
        double *q = NV(s->yq);
        if (full_of(s, t, y, yp, &fy, &fyp, 1) < 0 || vtm__accounts(s, t, fy, fyp, f->rates) != 0)
            return step_failure(s, t, "energy accounts");
        for (int a = 0; a < s->nacc; a++) {
            double qn = bdf2 ? (4.0 * q[a] - f->q2[a] + 2.0 * h * f->rates[a]) / 3.0
                             : q[a] + h * f->rates[a];
            f->q2[a] = q[a];
            q[a] = qn;
        }
    }
    if (f->history < 2)
        f->history++;
    /* events at the step's end */
    if (s->nroots > 0) {
        if (full_of(s, t, y, yp, &fy, &fyp, 0) < 0 || vtm__roots(s, t, fy, fyp, f->gnew) != 0)
            return step_failure(s, t, "root functions");
        int any = 0;
        for (int r = 0; r < s->nroots; r++) {
            int was = f->g[r] > 0 ? 1 : f->g[r] < 0 ? -1 : 0,
                is = f->gnew[r] > 0 ? 1 : f->gnew[r] < 0 ? -1 : 0;
            f->found[r] = was != is && is != 0 ? is : 0;
            any |= f->found[r] != 0;
        }
        if (any) {
            s->stats.events++;
            if (vtm__events(s, t, fy, fyp, f->found)) {
                /* a new mode: a new Jacobian, and bdf2 starts again by Euler; the
                 * other components re-check their modes against it (a cascade at
                 * one instant, as solve.c's restart does: a root of another
                 * component that the jump crossed would otherwise be lost, its
                 * sign taken afresh below) */
                f->need_refactor = 1;
                f->history = 0;
                for (int k = 0; k < 10 && vtm__events(s, t, fy, fyp, NULL); k++)
                    ;
                /* a mode may move the torn pressures */
                if (full_of(s, t, y, yp, &fy, &fyp, 0) < 0)
                    return step_failure(s, t, "the torn pressures after an event");
            }
            if (vtm__roots(s, t, fy, fyp, f->gnew) != 0)
                return step_failure(s, t, "root functions");
        }
        memcpy(f->g, f->gnew, sizeof(double) * (size_t)s->nroots);
    }
    return VTM_OK;
}

/* Outputs in (t_prev, s->t]: at the step's end as it is, inside it the
 * states interpolated linearly (the Euler step's own dense output). */
static vtm_status step_outputs(vtm_sim *s, double t_prev, double eps)
{
    struct vtm__fixed *f = s->fixed;
    vtm_status st = VTM_OK;
    int n = f->nu;
    double *y = NV(s->yy), *yp = NV(s->yyp);
    while (vtm__outputs_on(s) && s->next_out <= s->t + eps) {
        double to = s->next_out;
        if (to < s->t - eps && to > t_prev) {
            /* with a reduction the outputs expand the interpolated state at
             * s->t: at `to` for the while (the torn pressures follow from it) */
            double th = (to - t_prev) / (s->t - t_prev), t_step = s->t;
            memcpy(f->ysave, y, sizeof(double) * (size_t)n);
            for (int i = 0; i < n; i++)
                y[i] = f->y1[i] + th * (f->ysave[i] - f->y1[i]);
            s->t = to;
            f->full_ok = 0;
            st = vtm__emit_output(s, to);
            s->t = t_step;
            f->full_ok = 0;
            memcpy(y, f->ysave, sizeof(double) * (size_t)n);
            (void)yp;
        } else {
            st = vtm__emit_output(s, fmax(to, t_prev));
        }
        if (st)
            return st;
        vtm__step_output(s);
    }
    return st;
}

vtm_status vtm__fixed_advance(vtm_sim *s, double t_end, int one_step)
{
    struct vtm__fixed *f = s->fixed;
    if (!s->started)
        return vtm__fail(s->ctx, VTM_EINVAL, NULL, "the simulation was not started");
    unsigned fpu = vtm__fpu_enter();
    vtm_status st = VTM_OK;
    double eps = 1e-9 * fmax(1.0, fabs(t_end)), eps_h = 1e-6 * f->h;
    /* the output at the start time */
    while (vtm__outputs_on(s) && s->out_count == 0 && s->next_out <= s->t + eps) {
        if ((st = vtm__emit_output(s, s->t)))
            goto out;
        vtm__step_output(s);
    }
    /* steps while the next grid instant is at or before t_end */
    while (s->model->start + (double)(f->k + 1) * f->h <= t_end + eps_h) {
        if (s->interrupt) {
            s->interrupt = 0;
            st = vtm__fail(s->ctx, VTM_EINTERRUPTED, NULL, "interrupted at t = %g s", s->t);
            goto out;
        }
        double t_prev = s->t, t0 = now_s();
        st = one_fixed_step(s, -INFINITY);
        double dt = now_s() - t0;
        if (st)
            goto out;
        /* the timing: a histogram of 64 ns * 2^b bins, the worst, the sum */
        long ns64 = (long)(dt * 1e9 / 64);
        int b = 0;
        while (ns64 > 1 && b < VTM__FIXED_BINS - 1) {
            ns64 >>= 1;
            b++;
        }
        f->hist[b]++;
        if (f->timed == 0)
            f->first_s = dt;
        f->timed++;
        f->sum_s += dt;
        if (dt > f->worst_s) {
            f->worst_s = dt;
            f->worst_t = s->t;
        }
        if (s->model->timing_out && (f->k % VTM__FIXED_SAMPLE) == 1)
            sample_components(s, s->t, NV(s->yy), NV(s->yyp));
        if ((st = step_outputs(s, t_prev, eps)))
            goto out;
        if (one_step)
            break;
    }
    /* the run's stop off the grid: one shorter Euler step ends there (not
     * counted in the timing; the run ends after it) */
    if (!one_step && t_end >= s->model->stop - eps && s->t < t_end - eps_h) {
        double t_prev = s->t;
        if ((st = one_fixed_step(s, t_end)))
            goto out;
        if ((st = step_outputs(s, t_prev, eps)))
            goto out;
    }
out:
    vtm__fpu_leave(fpu);
    return st;
}

/* ---- the report ---------------------------------------------------------------- */

void vtm_sim_timing_report(vtm_sim *s, FILE *out)
{
    if (!s || !out)
        return;
    struct vtm__fixed *f = s->fixed;
    if (!f) {
        fprintf(out, "vtm: timing: only the fixed-step solver (simulation.solver: fixed) "
                     "times its steps\n");
        return;
    }
    if (f->timed == 0) {
        fprintf(out, "vtm: timing: no step taken\n");
        return;
    }
    fprintf(out, "vtm: timing of %ld fixed steps of %g s (wall time per step, CLOCK_MONOTONIC; "
                 "outputs not included):\n", f->timed, f->h);
    long most = 0;
    for (int b = 0; b < VTM__FIXED_BINS; b++)
        if (f->hist[b] > most)
            most = f->hist[b];
    for (int b = 0; b < VTM__FIXED_BINS; b++) {
        if (!f->hist[b])
            continue;
        double lo = b == 0 ? 0 : 64e-3 * (double)(1L << b), hi = 64e-3 * (double)(1L << (b + 1));
        char bar[41];
        int w = (int)(40.0 * (double)f->hist[b] / (double)most + 0.5);
        memset(bar, '#', (size_t)w);
        bar[w] = 0;
        fprintf(out, "  %9.3f - %9.3f us  %9ld  %s\n", lo, hi, f->hist[b], bar);
    }
    fprintf(out, "  mean %.3f us, worst %.3f us at t = %.6g s, first %.3f us; %.4g%% of the "
                 "%g s step on average\n",
            1e6 * f->sum_s / (double)f->timed, 1e6 * f->worst_s, f->worst_t, 1e6 * f->first_s,
            100.0 * f->sum_s / (double)f->timed / f->h, f->h);
    fprintf(out, "  Newton iterations %ld (%.3g per step), refactorizations %ld, steps not "
                 "converged within %d iterations %ld, guarded %ld\n",
            f->iterations, (double)f->iterations / (double)f->timed, f->refactors, f->newton,
            f->unconverged, f->guarded);
    if (f->red)
        fprintf(out, "  Newton on %d unknowns, the reduced system of %d (vtm check -v)\n", f->nu,
                s->n);
    else
        fprintf(out, "  Newton on %d unknowns\n", f->nu);
    if (f->samples == 0)
        return;
    fprintf(out, "  components by cost of their equations (residual + Jacobian, %ld sampled "
                 "steps, one in %d):\n", f->samples, VTM__FIXED_SAMPLE);
    double total = 0;
    for (int i = 0; i < s->ncomps; i++)
        total += f->comp_res_s[i] + f->comp_jac_s[i];
    /* the ten largest, by selection (the report runs once) */
    int shown[10], ns = 0;
    for (; ns < 10 && ns < s->ncomps; ns++) {
        int best = -1;
        for (int i = 0; i < s->ncomps; i++) {
            int used = 0;
            for (int j = 0; j < ns; j++)
                used |= shown[j] == i;
            if (!used && (best < 0 || f->comp_res_s[i] + f->comp_jac_s[i] >
                                          f->comp_res_s[best] + f->comp_jac_s[best]))
                best = i;
        }
        shown[ns] = best;
        double r = f->comp_res_s[best] / (double)f->samples,
               j = f->comp_jac_s[best] / (double)f->samples;
        fprintf(out, "    %-24s %-16s residual %8.3f us  Jacobian %8.3f us  %5.1f%%\n",
                s->comps[best].def->name, s->comps[best].type->name, 1e6 * r, 1e6 * j,
                total > 0 ? 100.0 * (r + j) * (double)f->samples / total : 0.0);
    }
}
