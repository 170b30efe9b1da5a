/*
 * solve.c -- stage 4: IDAS with the KLU sparse direct solver.
 *
 * F(t, y, y') = 0 is assembled by the components (build.c). The Jacobian
 * dF/dy + cj dF/dy' goes into a CSC matrix whose pattern was fixed at build
 * time, so SUNLinSol_KLU analyses it once and only refactors numerically.
 * Energy accounts are IDAS quadratures (not in the Newton system, in the
 * error test at tolerances scaled to each account: quad_tolerances):
 * integrated by the same BDF formula as the states, so the balance closes to
 * the nonlinear solver's tolerance.
 *
 * Discontinuities (switches, clamps, hysteresis, saturation) are root
 * functions: IDAS locates the crossing, the component changes its mode, the
 * integrator restarts from consistent initial conditions (IDACalcIC); so it
 * does where a held input jumps. Where a piecewise-linear input's slope
 * changes (a kink) steps end and the history goes on, the algebraic unknowns
 * out of the error test while it reaches back before the kink (advance()).
 * Outputs come from IDASolve in normal mode at each output instant, i.e. by
 * interpolating the integrator's dense output, never by forcing steps.
 */
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include <idas/idas.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "internal.h"

/* The array of an N_Vector; NULL for a model without unknowns (no vectors). */
#define NV(v) ((v) ? N_VGetArrayPointer((N_Vector)(v)) : (double *)NULL)
#define VTM__MAX_STEPS_PER_CALL 50000
/* Restarts after a corrector failure at one instant before giving up, and the
 * Newton iterations per step allowed from the second on (IDAS default: 4). */
#define VTM__RESCUES 2
#define VTM__RESCUE_MAXCOR 10
#define VTM__RESCUE_MAXNCF 30 /* corrector failures per step after a second rescue */
/* An event storm: more than VTM__STORM_EVENTS (+ one per root function, for
 * cascades through many components at one instant) root returns within
 * VTM__STORM_SPAN of the run. A thermal model's switches act over seconds; a
 * rate that would make 10^8 events over the run is a switch chattering
 * (fed back from its own output), never a result. */
#define VTM__STORM_EVENTS 100
#define VTM__STORM_SPAN 1e-6
#define VTM__STORM_COMPS 4
/* The accounts' rtol in the kink window's step, relative to the run's. */
#define VTM__KINK_QUAD_RTOL 1e-2
/* Account rates kept for a failure's diagnosis: the points of a BDF history
 * (order <= 5: its error estimate spans 7). */
#define VTM__QHIST 7

/* IDAGetReturnFlagName allocates its answer: copy it into a static buffer. */
static const char *flag_name(int flag)
{
    static _Thread_local char buf[64];
    char *name = IDAGetReturnFlagName(flag);
    snprintf(buf, sizeof buf, "%s", name ? name : "?");
    free(name);
    return buf;
}

/* ---- callbacks ------------------------------------------------------------- */

/* The integrator's vectors are the reduced ones when a reduction is active
 * (reduce.c): the full state, expanded, is what components and outputs read. */
static int RED(const vtm_sim *s) { return s->red && s->red->active; }
/* The full (y, y') of the integrator's current state. */
static const double *FY(vtm_sim *s)
{
    if (!RED(s))
        return NV(s->yy);
    if (!vtm__fixed_full_current(s)) { /* fixed.c: once per step */
        vtm__reduce_full(s, s->t, NV(s->yy), NV(s->yyp), s->red->yv, s->red->ypv);
        vtm__fixed_full_done(s);
    }
    return s->red->yv;
}
static const double *FYP(vtm_sim *s) { return RED(s) ? s->red->ypv : NV(s->yyp); }
/* The integrator's sizes: unknowns, equations, Jacobian entries. */
static int NU(const vtm_sim *s) { return RED(s) ? s->red->n : s->n; }
/* The full unknown an integrator's unknown is. */
static int FULL_U(const vtm_sim *s, int i) { return RED(s) ? s->red->rep[i] : i; }

/* Is (t, y, y') the state of IDACalcIC's last residual? IDACalcIC evaluates
 * each pass's first residual at the state its last pass ended on, where the
 * line search just evaluated it (the same t, reg_scale and modes): that one
 * is answered from the copy. */
static int ic_repeat(const vtm_sim *s, double t, const double *y, const double *yp, int n)
{
    return s->ic_memo == 2 && t == s->ic_t && !memcmp(y, s->ic_key, sizeof(double) * (size_t)n) &&
           !memcmp(yp, s->ic_key + n, sizeof(double) * (size_t)n);
}

static int res_fn(sunrealtype t, N_Vector yy, N_Vector yp, N_Vector rr, void *user)
{
    vtm_sim *s = user;
    double *F = NV(rr);
    int neq = RED(s) ? s->red->neq : s->neq;
    s->calls_res++;
    if (s->ic_memo && ic_repeat(s, t, NV(yy), NV(yp), neq)) {
        memcpy(F, s->ic_F, sizeof(double) * (size_t)neq);
        return s->ic_rc;
    }
    int rc = RED(s) ? vtm__reduce_residual(s, t, NV(yy), NV(yp), F)
                    : vtm__residual(s, t, NV(yy), NV(yp), F);
    if (rc == 0) {
        /* one non-finite term makes the sum non-finite: a single branch-free pass,
         * four sums (any order of adding zeros and NaN gives the same verdict) */
        double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
        int i = 0;
        for (; i + 4 <= neq; i += 4) {
            s0 += F[i] * 0.0;
            s1 += F[i + 1] * 0.0;
            s2 += F[i + 2] * 0.0;
            s3 += F[i + 3] * 0.0;
        }
        for (; i < neq; i++)
            s0 += F[i] * 0.0;
        rc = isfinite(s0 + s1 + s2 + s3) ? 0 : 1; /* 1: recoverable, IDAS retries with a smaller step */
    }
    /* else -1 unrecoverable; 1: a state outside a component's domain */
    if (s->ic_memo && rc >= 0) {
        memcpy(s->ic_key, N_VGetArrayPointer(yy), sizeof(double) * (size_t)neq);
        memcpy(s->ic_key + neq, N_VGetArrayPointer(yp), sizeof(double) * (size_t)neq);
        memcpy(s->ic_F, F, sizeof(double) * (size_t)neq);
        s->ic_t = t;
        s->ic_rc = rc;
        s->ic_memo = 2;
    }
    return rc;
}

/* The Jacobian's SUNMatZero: nothing. IDAS zeroes the matrix before each
 * jac_fn, values, pattern and all, and jac_fn writes them all (the reduced
 * and the full Jacobian set every value). */
static int mat_zero_none(SUNMatrix A)
{
    (void)A;
    return 0;
}

/* The linear solver's setup: SUNLinSolSetup_KLU, but where it would analyse
 * the pattern again (the first factorisation after SUNLinSolInitialize,
 * which every IDAReInit brings: five times in the start's IDACalcIC tries)
 * the analysis it has is kept: the pattern is the matrix's for good (jac_fn
 * writes it once), and klu_analyze of the same pattern with the same
 * settings gives the same ordering, so the fresh factorisation is the one it
 * would make. Where that factorisation fails, SUNLinSolSetup_KLU's own path
 * (analysis and all) says what went wrong. */
static int ls_setup(SUNLinearSolver S, SUNMatrix A)
{
    SUNLinearSolverContent_KLU k = (SUNLinearSolverContent_KLU)S->content;
    if (k->first_factorize && k->symbolic) {
        if (k->numeric)
            sun_klu_free_numeric(&k->numeric, &k->common);
        k->numeric = sun_klu_factor(SUNSparseMatrix_IndexPointers(A), SUNSparseMatrix_IndexValues(A),
                                    SUNSparseMatrix_Data(A), k->symbolic, &k->common);
        if (k->numeric) {
            k->first_factorize = 0;
            k->last_flag = SUNLS_SUCCESS;
            return SUNLS_SUCCESS;
        }
    }
    return SUNLinSolSetup_KLU(S, A);
}

static int jac_fn(sunrealtype t, sunrealtype cj, N_Vector yy, N_Vector yp, N_Vector rr,
                  SUNMatrix J, void *user, N_Vector t1, N_Vector t2, N_Vector t3)
{
    vtm_sim *s = user;
    s->calls_jac++;
    sunindextype *cp = SUNSparseMatrix_IndexPointers(J), *ri = SUNSparseMatrix_IndexValues(J);
    /* the fixed pattern, once (KLU's symbolic analysis is kept regardless):
     * IDAS would zero it before each call but for mat_zero_none */
    const long *colptr = RED(s) ? s->red->colptr : s->colptr;
    const long *rowind = RED(s) ? s->red->rowind : s->rowind;
    long n = NU(s), nnz = RED(s) ? s->red->nnz : s->nnz;
    if (s->A_pattern && J == (SUNMatrix)s->A) {
        ;
    } else if (sizeof(sunindextype) == sizeof(long)) {
        memcpy(cp, colptr, sizeof(long) * (size_t)(n + 1));
        memcpy(ri, rowind, sizeof(long) * (size_t)nnz);
    } else {
        for (long c = 0; c <= n; c++)
            cp[c] = (sunindextype)colptr[c];
        for (long k = 0; k < nnz; k++)
            ri[k] = (sunindextype)rowind[k];
    }
    s->A_pattern = J == (SUNMatrix)s->A;
    if ((RED(s) ? vtm__reduce_jacobian(s, t, NV(yy), NV(yp), cj, SUNSparseMatrix_Data(J))
                : vtm__jacobian(s, t, NV(yy), NV(yp), cj, SUNSparseMatrix_Data(J))) != 0)
        return -1;
    return 0;
}

/* The full vectors of (yy, yp) from the integrator (expanded when reduced). */
static void full_of(vtm_sim *s, double t, N_Vector yy, N_Vector yp, const double **y,
                    const double **ydot, int acc)
{
    if (!RED(s)) {
        *y = NV(yy);
        *ydot = NV(yp);
        return;
    }
    if (acc) /* only the torn pressures the accounts read */
        vtm__reduce_full_acc(s, t, NV(yy), NV(yp), s->red->y, s->red->yp);
    else
        vtm__reduce_full(s, t, NV(yy), NV(yp), s->red->y, s->red->yp);
    s->red->key_ok = 0; /* s->red->y no longer the last residual's */
    *y = s->red->y;
    *ydot = s->red->yp;
}

static int root_fn(sunrealtype t, N_Vector yy, N_Vector yp, sunrealtype *g, void *user)
{
    const double *y, *ydot;
    full_of(user, t, yy, yp, &y, &ydot, 0);
    return vtm__roots(user, t, y, ydot, g) != 0 ? -1 : 0;
}

/* Keep the account rates IDAS asks for at t: the history of the accepted
 * steps, with the newest attempt on top. An attempt at t means every kept
 * point at or after t was a failed one (IDAS retries a step from where the
 * failed one started, with a smaller step), so they go; the oldest goes when
 * VTM__QHIST are kept. */
static void quad_keep(vtm_sim *s, double t, const double *rates)
{
    if (!s->qh_t)
        return;
    size_t n = (size_t)s->nacc;
    while (s->qh_n > 0 && s->qh_t[s->qh_n - 1] >= t)
        s->qh_n--;
    if (s->qh_n == VTM__QHIST) {
        memmove(s->qh_t, s->qh_t + 1, sizeof(double) * (VTM__QHIST - 1));
        memmove(s->qh_r, s->qh_r + n, sizeof(double) * n * (VTM__QHIST - 1));
        s->qh_n--;
    }
    s->qh_t[s->qh_n] = t;
    memcpy(s->qh_r + (size_t)s->qh_n * n, rates, sizeof(double) * n);
    s->qh_n++;
}

static int quad_follow(vtm_sim *s, double t, const double *r);

static int quad_fn(sunrealtype t, N_Vector yy, N_Vector yp, N_Vector rq, void *user)
{
    const double *y, *ydot;
    ((vtm_sim *)user)->calls_quad++;
    full_of(user, t, yy, yp, &y, &ydot, 1);
    if (vtm__accounts(user, t, y, ydot, NV(rq)) != 0)
        return -1;
    quad_keep(user, t, NV(rq)); /* once per step attempt: for solver_failure */
    return quad_follow(user, t, NV(rq)) < 0 ? -1 : 0;
}

static void err_fn(int code, const char *module, const char *function, char *msg, void *user)
{
    vtm_sim *s = user;
    /* keep a message a component gave first: it says more */
    if (code < 0 && s->ctx->code == VTM_OK)
        vtm__fail(s->ctx, VTM_ESOLVER, NULL, "%s: %s", function, msg);
}

/* ---- start ------------------------------------------------------------------ */

#define CHECK(call, what)                                                                      \
    do {                                                                                       \
        int rc_ = (call);                                                                      \
        if (rc_ < 0)                                                                           \
            return vtm__fail(s->ctx, VTM_ESOLVER, NULL, "%s failed (%d)", what, rc_);          \
    } while (0)

/* The accounts' absolute tolerances [J], one per account: VTM__QUAD_FRACTION
 * of rtol times the size S the account is heading for, within
 * [VTM__QUAD_ATOL_MIN, VTM__QUAD_ATOL_MAX]. One 1 J for all (as before) was
 * far above rtol |E| on accounts of kilojoules, whose local errors then added
 * up over the steps (tests/test_quad.c: a ramped pump's work_in 1.0e-3 off
 * at rtol 1e-6, a table's heat 9.9e-5). S = |rate| (stop - t): set at the
 * consistent start, then followed (quad_follow, at every step IDAS tries)
 * where it has grown VTM__QUAD_GROWTH times, never back. Rates that grow (a
 * vehicle from rest, a pump speeding up, a heat input towards a pole) so
 * loosen it as they grow; from the start's rates alone (rtol |rate(t0)| x
 * the run) a truck at rest on a hill (1e-38 W at t = 0) stalled at t = 6e-8 s,
 * test_quotient_zero stalled short of its pole (u2 = 0 at t = 5 s), and
 * car_udds took 16926 steps (now 14584; 14748 with 1 J). Followed at every
 * change, a periodic rate's S swings 2x and the sine of test_quad came 50
 * rtol off at 1e-8. The fraction: at 1 that sine was 33 rtol off at 1e-8; at
 * 1/4 and 1/10 the sensitivities of test_sens's lumped model drifted to 1.4e-6
 * and 3.3e-6 of their analytic values (2.1e-7 at 1/2, as with 1 J): the
 * accounts' error estimates take part in IDAS's order and step choice. The
 * floor: an account whose rate stays ~0 from the start (the truck's) would
 * hold the step to its noise. An account whose rate is 0 at the start is
 * sized at VTM__QUAD_IDLE of the largest account (1 J where all are 0): at
 * the floor, test_oom's model (its pump and air accounts 0 at the consistent
 * start, 1e5 W a step later) failed the error test at h = 1e-10 s, IDAS
 * taking new tolerances only from its next accepted step on; at 1 J until
 * its rate showed, the pump of test_pump_regimes (test_machines.c, 0 W until
 * it turns on at t = 28.6 s) came 6.1e-5 off its integral instead of 8.9e-7
 * (the step across its turn-on held to 1 J). */
#define VTM__QUAD_FRACTION 0.5
#define VTM__QUAD_GROWTH 4.0
#define VTM__QUAD_ATOL_MIN 1e-6
#define VTM__QUAD_ATOL_MAX 1.0
#define VTM__QUAD_IDLE 1e-3

/* Hand the accounts' tolerances to IDAS at relative tolerance rtol. */
static int quad_set(vtm_sim *s, double rtol)
{
    return IDAQuadSVtolerances(s->ida, rtol, (N_Vector)s->yq_atol);
}

/* Follow each account's size: S = |rate| (stop - t) at the rates of a step
 * IDAS tries at t; its tolerance loosens where S has grown VTM__QUAD_GROWTH
 * times since it was set (at the start: set). Called from quad_fn, once per
 * step attempt: IDAS takes the new tolerances from its next step on, so the
 * steps do not depend on when IDASolve returns (outputs, chunks). */
static int quad_follow(vtm_sim *s, double t, const double *r)
{
    vtm_model *m = s->model;
    double *size = s->yq_scale, *atol = NV(s->yq_atol), rest = m->stop - t;
    int changed = !s->started;
    double big = 0;
    if (!s->started) /* an account 0 at the start: VTM__QUAD_IDLE of the largest */
        for (int j = 0; j < s->nacc; j++)
            if (isfinite(r[j]))
                big = fmax(big, fabs(r[j]) * rest);
    for (int j = 0; j < s->nacc; j++) {
        double e = fabs(r[j]) * rest;
        if (!isfinite(e) || (s->started && !(e >= VTM__QUAD_GROWTH * size[j] && size[j] > 0)))
            continue;
        if (!s->started && !(e > 0))
            e = VTM__QUAD_IDLE * big;
        size[j] = e;
        atol[j] = e > 0 ? fmin(VTM__QUAD_ATOL_MAX,
                               fmax(VTM__QUAD_ATOL_MIN, VTM__QUAD_FRACTION * m->rtol * e))
                        : VTM__QUAD_ATOL_MAX; /* no rate at all yet: no size */
        changed = 1;
    }
    if (!changed)
        return 0;
    return quad_set(s, s->kink_nst >= 0 ? VTM__KINK_QUAD_RTOL * m->rtol : m->rtol);
}

/* At a consistent start (the run's or a restart's): the accounts' rates
 * there begin a new history for solver_failure and set or follow the sizes. */
static int quad_tolerances(vtm_sim *s)
{
    if (!s->yq)
        return 0;
    const double *y, *ydot;
    double *r = NV(s->yq_dky);
    full_of(s, s->t, (N_Vector)s->yy, (N_Vector)s->yyp, &y, &ydot, 0);
    if (vtm__accounts(s, s->t, y, ydot, r) != 0)
        return 0; /* the sizes stay; the run reports the failure itself */
    s->qh_n = 0;
    quad_keep(s, s->t, r);
    return quad_follow(s, s->t, r);
}

/* Consistent initial conditions from (s->yy, s->yyp), two ways:
 *   direct        IDACalcIC;
 *   continuation  for a state far from consistent (flows at zero, where the
 *                 regularised |q| q is nearly flat): solve with the zero-flow
 *                 regularisation widened 10^4 times, where the laws are nearly
 *                 linear, then narrow it by 10 at a time back to 1, each solve
 *                 starting from the last.
 * At the start (every flow zero) the continuation goes first: it costs far
 * fewer residuals than a failing direct solve (03_fan_pi: 1100 instead of
 * 5573); after an event, where the state is nearly consistent, the direct
 * solve goes first. Either falls back to the other, from the same guess. */
static void read_counters(vtm_sim *s, vtm_stats *o);

static void harvest(vtm_sim *s);
static vtm_status breakpoints_build(vtm_sim *s);

static int calc_ic_direct(vtm_sim *s, double t, double dt, N_Vector y, N_Vector yp)
{
    harvest(s);
    int rc = IDAReInit(s->ida, t, y, yp), sens = vtm__sens_count(s) > 0;
    /* the states first, without the sensitivities: IDACalcIC's line search
     * over both failed where a flow starts from rest (a pump's dm/dR1 is huge
     * on the flat part of the regularised law while the states still move) */
    if (rc >= 0 && sens)
        rc = IDASensToggleOff(s->ida);
    if (rc >= 0) {
        s->calls_ic++;
        s->ic_memo = s->ic_key != NULL; /* res_fn keeps its last residual (ic_repeat) */
        rc = IDACalcIC(s->ida, IDA_YA_YDP_INIT, t + dt);
        s->ic_memo = 0;
        s->lin_stale = 0; /* IDACalcIC set up the linear solver: its counters restarted */
    }
    if (rc >= 0)
        rc = IDAGetConsistentIC(s->ida, y, yp);
    if (rc >= 0 && sens) {
        /* then the sensitivities at the consistent states: a linear system
         * solved directly (sens.c), and the integrator restarted with both */
        harvest(s);
        rc = vtm__sens_consistent(s, t, NV(y), NV(yp));
        if (rc >= 0)
            rc = IDAReInit(s->ida, t, y, yp);
        if (rc >= 0)
            rc = vtm__sens_reinit(s);
    }
    return rc;
}

static int calc_ic_continuation(vtm_sim *s, double t, double dt, N_Vector y, N_Vector yp)
{
    int rc = 0;
    for (double scale = 1e4; scale >= 1 && rc >= 0; scale /= 10) {
        s->reg_scale = scale;
        rc = calc_ic_direct(s, t, dt, y, yp);
    }
    s->reg_scale = 1;
    return rc;
}

static int calc_ic(vtm_sim *s, double t, double dt)
{
    int rc = -1;
    N_Vector y = N_VClone((N_Vector)s->yy), yp = N_VClone((N_Vector)s->yyp);
    if (!y || !yp)
        goto out;
    vtm__sens_copy(s, 1); /* each pass starts from the same sensitivities */
    /* dt is IDACalcIC's time scale: its Newton iteration for y' of a state
     * with a time constant far below dt (a lag of 1 ns after an event, dt =
     * 1e-6 s) takes steps too short for the line search; a shorter scale
     * fixes that (the passes with the scale asked for come first, so a start
     * that works is unchanged) */
    for (int pass = 0; pass < 6 && rc < 0; pass++) {
        N_VScale(1.0, (N_Vector)s->yy, y);
        N_VScale(1.0, (N_Vector)s->yyp, yp);
        vtm__sens_copy(s, 0);
        int continuation = s->started ? pass % 2 == 1 : pass % 2 == 0;
        double scale = pass < 2 ? 1 : pass < 4 ? 1e-4 : 1e-8;
        rc = continuation ? calc_ic_continuation(s, t, dt * scale, y, yp)
                          : calc_ic_direct(s, t, dt * scale, y, yp);
    }
    if (rc >= 0) {
        N_VScale(1.0, y, (N_Vector)s->yy);
        N_VScale(1.0, yp, (N_Vector)s->yyp);
    }
out:
    if (y)
        N_VDestroy(y);
    if (yp)
        N_VDestroy(yp);
    return rc;
}

/* After a failed factorisation: the unknown whose column KLU found dependent
 * on the others (a zero pivot), or -1. */
static int singular_unknown(vtm_sim *s)
{
    sun_klu_common *kc = s->LS ? SUNLinSol_KLUGetCommon((SUNLinearSolver)s->LS) : NULL;
    if (!kc || kc->status != KLU_SINGULAR || kc->singular_col < 0 || kc->singular_col >= NU(s))
        return -1;
    return FULL_U(s, (int)kc->singular_col); /* a reduced column: its representative */
}

static vtm_status consistent_start(vtm_sim *s, double t, double tnext)
{
    double dt = tnext - t;
    if (!(dt > 0))
        dt = 1e-3;
    s->ctx->code = VTM_OK;
    s->ctx->msg[0] = 0;
    int rc = calc_ic(s, t, dt);
    if (rc < 0) {
        char why[sizeof s->ctx->msg];
        snprintf(why, sizeof why, "%s", s->ctx->msg);
        int u = rc == IDA_LSETUP_FAIL ? singular_unknown(s) : -1;
        if (u >= 0)
            return vtm__fail(s->ctx, VTM_ESOLVER, NULL,
                             "no consistent initial conditions at t = %g s: the Jacobian is "
                             "singular, nothing determines %s of %s apart from the other "
                             "unknowns (e.g. two branches in parallel whose laws do not depend "
                             "on their flow: fans or pumps with R2 = R3 = 0)",
                             t, s->uname[u], s->comps[s->uowner[u]].def->name);
        /* name the equation that is furthest from zero */
        double *F = s->scratchF, worst = -1;
        int wi = -1;
        const double *fy = FY(s);
        if (vtm__residual(s, t, fy, FYP(s), F) > 0)
            return vtm__fail(s->ctx, VTM_ESOLVER, NULL,
                             "no consistent initial conditions at t = %g s: %s", t, s->invalid_msg);
        for (int i = 0; i < s->neq; i++)
            if (fabs(F[i]) > worst) {
                worst = fabs(F[i]);
                wi = i;
            }
        return vtm__fail(s->ctx, VTM_ESOLVER, NULL,
                         "no consistent initial conditions at t = %g s (%s)%s%s%s%s%s%s",
                         t, flag_name(rc), wi >= 0 ? "; largest residual in " : "",
                         wi >= 0 ? s->ename[wi] : "", wi >= 0 ? " of " : "",
                         wi >= 0 ? s->comps[s->eowner[wi]].def->name : "", why[0] ? ": " : "", why);
    }
    CHECK(IDAGetConsistentIC(s->ida, (N_Vector)s->yy, (N_Vector)s->yyp), "IDAGetConsistentIC");
    /* modes chosen from the guess may disagree with the consistent values:
     * let every component re-check, and solve again until they agree */
    for (int k = 0; k < 10 && s->nroots > 0; k++) {
        const double *fy = FY(s);
        if (!vtm__events(s, t, fy, FYP(s), NULL))
            return VTM_OK;
        N_VConst(0.0, (N_Vector)s->yyp);
        harvest(s);
        CHECK(IDAReInit(s->ida, t, (N_Vector)s->yy, (N_Vector)s->yyp), "IDAReInit");
        CHECK(vtm__sens_reinit(s), "IDASensReInit");
        if ((rc = calc_ic(s, t, dt)) < 0)
            return vtm__fail(s->ctx, VTM_ESOLVER, NULL,
                             "no consistent initial conditions at t = %g s after the modes "
                             "changed (%s)", t, flag_name(rc));
        CHECK(IDAGetConsistentIC(s->ida, (N_Vector)s->yy, (N_Vector)s->yyp), "IDAGetConsistentIC");
    }
    return VTM_OK;
}

vtm_status vtm__solver_start(vtm_sim *s)
{
    SUNContext sun;
    vtm_model *m = s->model;
    if (m->fixed_step > 0 && s->n > 0)
        return vtm__fixed_start(s); /* fixed.c */
    if (s->n == 0) {
        /* only tables, inputs and controllers without state: nothing to
         * integrate, outputs are evaluated at their times */
        s->t = m->start;
        s->started = 1;
        s->next_out = m->start;
        return VTM_OK;
    }
    if (SUNContext_Create(NULL, &sun) != 0)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "SUNContext_Create failed");
    s->sunctx = sun;
    /* the reduced system (reduce.c) unless turned off; sensitivities go
     * through it where its map is linear (sens.c), else they and a simulation
     * declared for them with none (the baseline runs a sensitivity study
     * compares with) work on the full one */
    if (s->red && (s->sens || s->sens_declared))
        vtm__reduce_for_sens(s); /* without torn pressures: a linear map */
    if (s->red)
        s->red->active = vtm__reduce_wanted(s) &&
                         (vtm__reduce_sens_linear(s) || (!s->sens && !s->sens_declared));
    int nu = NU(s);
    N_Vector yy = N_VNew_Serial(nu, sun), yp = N_VNew_Serial(nu, sun),
             id = N_VNew_Serial(nu, sun);
    s->yy = yy;
    s->yyp = yp;
    s->id = id;
    if (!yy || !yp || !id)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    if (RED(s)) {
        vtm__reduce_compress(s, s->y0, NV(yy));
        vtm__reduce_compress(s, s->yp0, NV(yp));
    } else {
        memcpy(N_VGetArrayPointer(yy), s->y0, sizeof(double) * (size_t)s->n);
        memcpy(N_VGetArrayPointer(yp), s->yp0, sizeof(double) * (size_t)s->n);
    }
    for (int i = 0; i < nu; i++)
        NV(id)[i] = s->udiff[FULL_U(s, i)] ? 1.0 : 0.0;
    s->ida = IDACreate(sun);
    if (!s->ida)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "IDACreate failed");
    CHECK(IDASetErrHandlerFn(s->ida, err_fn, s), "IDASetErrHandlerFn");
    CHECK(IDAInit(s->ida, res_fn, m->start, yy, yp), "IDAInit");
    /* IDAS's own weights 1/(rtol |y_i| + atol), on the reduced vector where
     * the reduction is active: every unknown the integrator solves for counts
     * once in the error and Newton tests, as in a hand-written program of the
     * reduced equations (bench/floor_ring1.c) or a Modelica tool's. The
     * aliased flows and torn pressures carry no error of their own (they are
     * a class's flow, or computed from it), so weighting the reduced vector
     * as its 3N expansion diluted the states' errors: the ring's test was
     * sqrt(3) looser than its N + 1 floor's at the same rtol. */
    CHECK(IDASStolerances(s->ida, m->rtol, m->atol), "IDASStolerances");
    CHECK(IDASetUserData(s->ida, s), "IDASetUserData");
    CHECK(IDASetId(s->ida, id), "IDASetId");
    /* a stall detector: advance() asks for at most a thousandth of the run
     * per call, and a call may take this many steps */
    CHECK(IDASetMaxNumSteps(s->ida, VTM__MAX_STEPS_PER_CALL), "IDASetMaxNumSteps");
    /* a flow that starts at zero needs many Newton steps: the regularised
     * |q| q is nearly flat there, so allow IDACalcIC more iterations */
    CHECK(IDASetMaxNumItersIC(s->ida, 60), "IDASetMaxNumItersIC");
    CHECK(IDASetMaxNumJacsIC(s->ida, 20), "IDASetMaxNumJacsIC");
    CHECK(IDASetMaxNumStepsIC(s->ida, 10), "IDASetMaxNumStepsIC");
    if (m->max_step > 0)
        CHECK(IDASetMaxStep(s->ida, m->max_step), "IDASetMaxStep");
    s->A = SUNSparseMatrix(nu, nu, RED(s) ? s->red->nnz : s->nnz, CSC_MAT, sun);
    if (!s->A)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory for the Jacobian");
    ((SUNMatrix)s->A)->ops->zero = mat_zero_none; /* jac_fn writes every value */
    s->A_pattern = 0;
    s->LS = SUNLinSol_KLU(yy, (SUNMatrix)s->A, sun);
    if (!s->LS)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "SUNLinSol_KLU failed");
    ((SUNLinearSolver)s->LS)->ops->setup = ls_setup; /* one analysis of the pattern */
    CHECK(IDASetLinearSolver(s->ida, (SUNLinearSolver)s->LS, (SUNMatrix)s->A),
          "IDASetLinearSolver");
    s->ic_key = vtm__alloc(sizeof(double) * 2 * (size_t)nu);
    s->ic_F = vtm__alloc(sizeof(double) * (size_t)nu);
    if (!s->ic_key || !s->ic_F)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    CHECK(IDASetJacFn(s->ida, jac_fn), "IDASetJacFn");
    if (s->nroots > 0)
        CHECK(IDARootInit(s->ida, s->nroots, root_fn), "IDARootInit");
    if (s->nacc > 0) {
        N_Vector q = N_VNew_Serial(s->nacc, sun);
        if (!q)
            return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        s->yq = q;
        N_VConst(0.0, q);
        s->yq_atol = N_VNew_Serial(s->nacc, sun);
        s->yq_dky = N_VNew_Serial(s->nacc, sun);
        s->yq_scale = vtm__alloc(sizeof(double) * (size_t)s->nacc);
        s->qh_t = vtm__alloc(sizeof(double) * VTM__QHIST);
        s->qh_r = vtm__alloc(sizeof(double) * VTM__QHIST * (size_t)s->nacc);
        if (!s->yq_atol || !s->yq_dky || !s->yq_scale || !s->qh_t || !s->qh_r)
            return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        N_VConst(VTM__QUAD_ATOL_MAX, (N_Vector)s->yq_atol); /* until quad_tolerances */
        memset(s->yq_scale, 0, sizeof(double) * (size_t)s->nacc);
        CHECK(IDAQuadInit(s->ida, quad_fn, q), "IDAQuadInit");
        /* the accounts [J] in the error test, at the run's rtol and an atol
         * per account (quad_tolerances, once the start is consistent; 1 J
         * until then): without it nothing limits the step where a machine's
         * power turns on steeply (a pump between boundaries: work_in 1.4e-4
         * high, 9e-7 with it). One floor of 1e-6 J for all the accounts
         * stopped a run at t = 0 (test_pump_at_zero_speed: its boundaries'
         * enthalpy flows of 2e5 W start from rest) */
        CHECK(IDAQuadSStolerances(s->ida, m->rtol, 1.0), "IDAQuadSStolerances");
        CHECK(IDASetQuadErrCon(s->ida, SUNTRUE), "IDASetQuadErrCon");
    }
    /* sensitivities (vtm__sens_setup), not of the quadratures */
    if (s->sens && vtm__sens_solver_init(s))
        return s->ctx->code ? s->ctx->code : VTM_ESOLVER;
    s->t = m->start;
    s->rescue_t = -INFINITY;
    /* the kink window (advance()): VTM_KINK_WINDOW=0 turns it off, to measure
     * the run without it */
    const char *kw = getenv("VTM_KINK_WINDOW");
    s->kink_window = !(kw && !strcmp(kw, "0"));
    s->kink_nst = -1;
    vtm_status bst = breakpoints_build(s);
    if (bst)
        return bst;
    double t1 = s->out_interval > 0 ? s->out_interval : (m->stop - m->start) * 1e-3;
    if (t1 > (m->stop - m->start) * 1e-2 || !(t1 > 0))
        t1 = (m->stop - m->start) * 1e-2;
    unsigned fpu = vtm__fpu_enter();
    vtm_status st = consistent_start(s, s->t, s->t + t1);
    vtm__fpu_leave(fpu);
    if (st)
        return st;
    if (quad_tolerances(s) < 0)
        return vtm__fail(s->ctx, VTM_ESOLVER, NULL, "the accounts' tolerances failed");
    const double *fy = FY(s), *fyp = FYP(s);
    for (int i = 0; i < s->ncomps; i++)
        s->stored0[i] = vtm__stored(s, i, s->t, fy, fyp);
    s->started = 1;
    s->next_out = m->start;
    return VTM_OK;
}

void vtm__solver_free(vtm_sim *s)
{
    vtm__fixed_free(s);
    vtm__sens_solver_free(s);
    if (s->ida)
        IDAFree(&s->ida);
    if (s->LS)
        SUNLinSolFree((SUNLinearSolver)s->LS);
    if (s->A)
        SUNMatDestroy((SUNMatrix)s->A);
    if (s->yy)
        N_VDestroy((N_Vector)s->yy);
    if (s->yyp)
        N_VDestroy((N_Vector)s->yyp);
    if (s->id)
        N_VDestroy((N_Vector)s->id);
    if (s->yq)
        N_VDestroy((N_Vector)s->yq);
    if (s->yq_atol)
        N_VDestroy((N_Vector)s->yq_atol);
    if (s->yq_dky)
        N_VDestroy((N_Vector)s->yq_dky);
    s->yq_dky = NULL;
    free(s->yq_scale);
    free(s->ic_key);
    free(s->ic_F);
    s->ic_key = s->ic_F = NULL;
    s->ic_memo = 0;
    free(s->qh_t);
    free(s->qh_r);
    s->qh_t = s->qh_r = NULL;
    s->qh_n = 0;
    s->yq_scale = NULL;
    s->yq_atol = NULL;
    free(s->brk_t);
    free(s->brk_kind);
    s->brk_t = NULL;
    s->brk_kind = NULL;
    s->nbrk = 0;
    free(s->storm_t);
    free(s->storm_comp);
    s->storm_t = NULL;
    s->storm_comp = NULL;
    s->storm_cap = s->storm_n = s->storm_head = 0;
    if (s->sunctx) {
        SUNContext sun = s->sunctx;
        SUNContext_Free(&sun);
    }
    s->ida = s->LS = s->A = s->yy = s->yyp = s->id = s->yq = s->sunctx = NULL;
}

/* ---- counters ---------------------------------------------------------------- */

/* The counts so far: the finished segments' (s->stats) plus what IDAS counted
 * in the current one. IDAReInit zeroes the integrator's counters (steps,
 * residuals, iterations, failures) at once, but the linear solver's
 * (Jacobians) only when IDACalcIC or IDASolve next sets up: until then they
 * still hold the previous segment's, already harvested (s->lin_stale). */
static void read_counters(vtm_sim *s, vtm_stats *o)
{
    long v;
    *o = s->stats;
    if (!s->ida)
        return;
    if (IDAGetNumSteps(s->ida, &v) == 0)
        o->steps += v;
    if (IDAGetNumResEvals(s->ida, &v) == 0)
        o->residuals += v;
    if (!s->lin_stale && IDAGetNumJacEvals(s->ida, &v) == 0)
        o->jacobians += v;
    if (IDAGetNumNonlinSolvIters(s->ida, &v) == 0)
        o->nonlinear_iterations += v;
    if (IDAGetNumErrTestFails(s->ida, &v) == 0)
        o->error_test_failures += v;
    /* not zeroed by IDAReInit: what it counted since the last harvest */
    if (s->yq && IDAGetQuadNumErrTestFails(s->ida, &v) == 0)
        o->quad_error_test_failures += v - s->quad_etf_base;
}

/* Keep what IDAS counted so far: call right before every IDAReInit. */
static void harvest(vtm_sim *s)
{
    vtm_stats now;
    read_counters(s, &now);
    long v;
    if (s->ida && s->yq && IDAGetQuadNumErrTestFails(s->ida, &v) == 0)
        s->quad_etf_base = v;
    s->stats = now;
    s->lin_stale = 1;
}

void vtm_sim_stats(const vtm_sim *s, vtm_stats *out)
{
    if (!s || !out)
        return;
    read_counters((vtm_sim *)s, out);
}

/* ---- failure diagnosis -------------------------------------------------------- */

static const char *kind_name(vtm_energy_kind k);

/* The accounts' estimated local errors in the last step IDAS tried, times
 * their error weights (IDAS keeps its own estimate, the correction of the
 * quadratures, to itself: IDAGetQuadErrWeights but no IDAGetQuadEstLocalErrors
 * in SUNDIALS 6.4.1). BDF of order k puts y_n on the polynomial through the
 * k + 1 points before it, so its error estimate y_n - P(t_n) is the
 * interpolation error of the next point: y^(k+1) / (k+1)! prod_{j=1..k+1}
 * (t_n - t_{n-j}); for an account y' is its rate, and k! times the divided
 * difference of the rates at t_n..t_{n-k} stands for y^(k+1). The rates are
 * those quad_fn kept (quad_keep).
 * Fills e[nacc] and returns their RMS (IDAS's norm), or -1 where the history
 * is too short (after a start or a restart: fewer than k + 2 points). */
static double quad_errors(vtm_sim *s, int k, double *e)
{
    int n = s->nacc, idx[8], m = 0;
    if (!s->qh_t || s->qh_n == 0 || k < 1)
        return -1;
    k = k > 5 ? 5 : k;
    for (int i = s->qh_n - 1; i >= 0 && m < k + 2; i--)
        idx[m++] = i; /* newest first */
    if (m < 2)
        return -1;
    /* the first step from a start: its history is the start's value and rate
     * (IDAS's phi[1] = h y'), the estimate (r_1 - r_0) h / 2 */
    int first = m == 2;
    if (first)
        k = 1;
    else if (m < k + 2)
        k = m - 2;
    double prod = 1, dd[8];
    N_Vector w = N_VClone((N_Vector)s->yq);
    if (!w || IDAGetQuadErrWeights(s->ida, w) < 0) {
        if (w)
            N_VDestroy(w);
        return -1;
    }
    for (int j = 1; j <= k + 1; j++)
        prod *= s->qh_t[idx[0]] - s->qh_t[idx[first ? 1 : j]];
    double sum = 0;
    for (int a = 0; a < n; a++) {
        for (int j = 0; j <= k; j++)
            dd[j] = s->qh_r[(size_t)idx[j] * (size_t)n + (size_t)a];
        for (int o = 1; o <= k; o++) /* divided differences, newest first */
            for (int j = 0; j + o <= k; j++)
                dd[j] = (dd[j] - dd[j + 1]) / (s->qh_t[idx[j]] - s->qh_t[idx[j + o]]);
        e[a] = fabs(dd[0] * prod / (k + 1) * NV(w)[a]);
        sum += isfinite(e[a]) ? e[a] * e[a] : 0;
    }
    N_VDestroy(w);
    return sqrt(sum / n);
}

static vtm_status solver_failure(vtm_sim *s, int flag, double t)
{
    char why[sizeof s->ctx->msg];
    snprintf(why, sizeof why, "%s", s->ctx->code == VTM_ESOLVER ? s->ctx->msg : "");
    N_Vector ewt = N_VClone((N_Vector)s->yy), ele = N_VClone((N_Vector)s->yy);
    int worst = -1, worst_acc = -1;
    double norm = -1;
    if (ewt && ele && IDAGetErrWeights(s->ida, ewt) == 0 && IDAGetEstLocalErrors(s->ida, ele) == 0) {
        double big = -1, sum = 0;
        for (int i = 0; i < NU(s); i++) {
            double e = fabs(NV(ele)[i] * NV(ewt)[i]);
            if (isfinite(e) && e > big) {
                big = e;
                worst = FULL_U(s, i);
            }
            sum += isfinite(e) ? e * e : 0;
        }
        norm = sqrt(sum / NU(s));
    }
    if (ewt)
        N_VDestroy(ewt);
    if (ele)
        N_VDestroy(ele);
    /* the accounts take part in the error test (IDASetQuadErrCon): where they
     * limit the step, name the one that does (a stall of the step size or
     * error-test failures; not a corrector failure, which they take no part in) */
    double *eq = s->yq && flag != IDA_CONV_FAIL ? vtm__alloc(sizeof(double) * (size_t)s->nacc)
                                                 : NULL;
    if (eq) {
        int k = 0;
        if (flag == IDA_ERR_FAIL)
            IDAGetCurrentOrder(s->ida, &k);
        else
            IDAGetLastOrder(s->ida, &k);
        double nq = quad_errors(s, k, eq);
        if (nq > norm) {
            double big = -1;
            for (int a = 0; a < s->nacc; a++)
                if (isfinite(eq[a]) && eq[a] > big) {
                    big = eq[a];
                    worst_acc = a;
                }
        }
        free(eq);
    }
    /* a non-finite residual points straight at its equation */
    int bad_eq = -1;
    const double *fy = FY(s);
    if (vtm__residual(s, t, fy, FYP(s), s->scratchF) >= 0)
        for (int i = 0; i < s->neq && bad_eq < 0; i++)
            if (!isfinite(s->scratchF[i]))
                bad_eq = i;
    const char *comp = "?", *what = "";
    char acc_what[256];
    /* a component that reported its state invalid during the failed attempt
     * (at a finite state first: the retries may end on NaN terms) */
    double recent = t - 1e-9 * fmax(1.0, fabs(t));
    const char *inv = s->domain_msg[0] && s->domain_t >= recent   ? s->domain_msg
                      : s->invalid_msg[0] && s->invalid_t >= recent ? s->invalid_msg
                                                                   : NULL;
    if (inv) {
        s->t_last_fail = t;
        return vtm__fail(s->ctx, VTM_ESOLVER, NULL, "solver failed at t = %.6g s in component %s (%s)",
                         t, inv, flag_name(flag));
    }
    if (bad_eq >= 0) {
        comp = s->comps[s->eowner[bad_eq]].def->name;
        what = s->ename[bad_eq];
    } else if (worst_acc >= 0) {
        comp = s->acc[worst_acc].comp->def->name;
        snprintf(acc_what, sizeof acc_what, "account %s,%s", s->acc[worst_acc].row,
                 kind_name(s->acc[worst_acc].kind));
        what = acc_what;
    } else if (worst >= 0) {
        comp = s->comps[s->uowner[worst]].def->name;
        what = s->uname[worst];
    }
    s->t_last_fail = t;
    if (flag == IDA_CONV_FAIL && s->rescues > 0 && s->rescue_t == t) {
        size_t l = strlen(why);
        snprintf(why + l, sizeof why - l, "%s(after %d restarts from consistent values there)",
                 l ? " " : "", s->rescues);
    }
    if (flag == IDA_TOO_MUCH_WORK)
        snprintf(why, sizeof why, "%d steps within a thousandth of the run: the solution is "
                 "stalled near a singular state", VTM__MAX_STEPS_PER_CALL);
    return vtm__fail(s->ctx, VTM_ESOLVER, NULL,
                     "solver failed at t = %.6g s in component %s (%s %s): %s%s%s",
                     t, comp, bad_eq >= 0 ? "non-finite residual of" : "largest error in", what,
                     flag_name(flag), why[0] ? ": " : "", why);
}

/* ---- event storms -------------------------------------------------------------- */

/* Record a root return at t (found: IDAGetRootInfo's array); fail when the
 * ring of the last storm_cap returns spans less than VTM__STORM_SPAN of the
 * run, naming the components whose roots fired in most of them. */
static vtm_status storm_check(vtm_sim *s, double t, const int *found)
{
    int cap = s->storm_cap;
    if (!s->storm_t) {
        cap = VTM__STORM_EVENTS + s->nroots;
        s->storm_t = vtm__alloc(sizeof(double) * (size_t)cap);
        s->storm_comp = vtm__alloc(sizeof(int) * (size_t)cap * VTM__STORM_COMPS);
        if (!s->storm_t || !s->storm_comp)
            return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        s->storm_cap = cap;
    }
    int slot = s->storm_head, *comps = s->storm_comp + (size_t)slot * VTM__STORM_COMPS, nc = 0;
    for (int k = 0; k < VTM__STORM_COMPS; k++)
        comps[k] = -1;
    for (int i = 0; i < s->ncomps && nc < VTM__STORM_COMPS; i++) {
        const vtm_comp *c = &s->comps[i];
        for (int k = 0; k < c->nroots; k++)
            if (found[c->first_root + k]) {
                comps[nc++] = i;
                break;
            }
    }
    s->storm_t[slot] = t;
    s->storm_head = (slot + 1) % cap;
    if (s->storm_n < cap)
        s->storm_n++;
    if (s->storm_n < cap)
        return VTM_OK;
    double oldest = s->storm_t[s->storm_head]; /* the entry written cap returns ago */
    double span = VTM__STORM_SPAN * (s->model->stop - s->model->start);
    if (!(t - oldest <= span))
        return VTM_OK;
    /* name the components by how many of the returns their roots fired in */
    char names[768] = "";
    size_t len = 0;
    int *count = vtm__alloc(sizeof(int) * (size_t)(s->ncomps ? s->ncomps : 1));
    if (count) {
        for (int e = 0; e < cap * VTM__STORM_COMPS; e++)
            if (s->storm_comp[e] >= 0)
                count[s->storm_comp[e]]++;
        for (int shown = 0; shown < 4; shown++) {
            int best = -1;
            for (int i = 0; i < s->ncomps; i++)
                if (count[i] > 0 && (best < 0 || count[i] > count[best]))
                    best = i;
            if (best < 0 || (shown > 0 && count[best] * 10 < cap))
                break;
            int w = snprintf(names + len, sizeof names - len, "%s%s in %d", shown ? ", " : "",
                             s->comps[best].def->name, count[best]);
            if (w < 0 || (size_t)w >= sizeof names - len)
                break;
            len += (size_t)w;
            count[best] = 0;
        }
        free(count);
    }
    s->t_last_fail = t;
    return vtm__fail(s->ctx, VTM_ESOLVER, NULL,
                     "event storm at t = %.9g s: %d events within %.3g s, roots firing in %s "
                     "of them (a switch whose output drives its own input back across its "
                     "threshold at once toggles without end)",
                     t, cap, t - oldest, names[0] ? names : "?");
}

/* ---- stepping ---------------------------------------------------------------- */

static void kink_window_close(vtm_sim *s);

/* Restart the integrator at t, on the way to t_end. */
static vtm_status restart_after_event(vtm_sim *s, double t, double t_end)
{
    double tnext = fmin(t_end, t + fmax(1e-6, (t_end - t) * 1e-3)); /* IDACalcIC's step scale */
    kink_window_close(s);
    harvest(s);
    s->stats.restarts++;
    if (s->yq) {
        double tq;
        if (IDAGetQuad(s->ida, &tq, (N_Vector)s->yq) < 0)
            return vtm__fail(s->ctx, VTM_ESOLVER, NULL, "IDAGetQuad failed at t = %g s", t);
    }
    /* the sensitivities as they stand at t (their jump at an event: sens.c) */
    if (vtm__sens_save(s, t) < 0)
        return vtm__fail(s->ctx, VTM_ESOLVER, NULL, "IDAGetSensDky failed at t = %g s", t);
    CHECK(IDAReInit(s->ida, t, (N_Vector)s->yy, (N_Vector)s->yyp), "IDAReInit");
    CHECK(vtm__sens_reinit(s), "IDASensReInit");
    if (s->yq) {
        CHECK(IDAQuadReInit(s->ida, (N_Vector)s->yq), "IDAQuadReInit");
        s->quad_etf_base = 0; /* IDAQuadReInit zeroed IDAS's count */
    }
    vtm_status st = consistent_start(s, t, tnext);
    if (!st && quad_tolerances(s) < 0)
        return vtm__fail(s->ctx, VTM_ESOLVER, NULL, "the accounts' tolerances failed");
    return st;
}

/* Outputs are on (a grid or a list of times). */
static int outputs_on(const vtm_sim *s)
{
    return s->out_fn && (s->out_interval > 0 || s->out_times);
}
int vtm__outputs_on(const vtm_sim *s) { return outputs_on(s); }

/* The output instant after the one just written. */
static void step_output(vtm_sim *s)
{
    if (s->out_times) {
        s->out_ti++;
        s->next_out = s->out_ti < s->nout_times ? s->out_times[s->out_ti] : INFINITY;
        return;
    }
    long k = (long)floor((s->next_out - s->model->start) / s->out_interval + 0.5) + 1;
    s->next_out = s->model->start + (double)k * s->out_interval;
}

static vtm_status emit_output(vtm_sim *s, double t);
vtm_status vtm__emit_output(vtm_sim *s, double t) { return emit_output(s, t); }
void vtm__step_output(vtm_sim *s) { step_output(s); }

static vtm_status emit_output(vtm_sim *s, double t)
{
    if (!s->out_fn)
        return VTM_OK;
    double vals[256] = {0}, *v = s->nout <= 256 ? vals : vtm__malloc(sizeof(double) * (size_t)s->nout);
    if (!v)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    const double *fy = FY(s), *fyp = FYP(s);
    for (int i = 0; i < s->nout; i++)
        v[i] = vtm__var_value(s, s->out_vars[i], t, fy, fyp, NULL);
    int stop = s->out_fn(s->out_user, t, v, s->nout);
    if (v != vals)
        free(v);
    s->out_count++;
    if (stop)
        return vtm__fail(s->ctx, VTM_EINTERRUPTED, NULL, "stopped by the output callback at t = %g s", t);
    return VTM_OK;
}

/* The input samples where something changes, merged over the inputs in
 * time order (s->brk_t), each with what changes there (s->brk_kind): a held
 * (zero-order-hold) input's value (VTM__BRK_JUMP: every sample after the
 * first), a piecewise-linear one's slope (VTM__BRK_KINK; before its first and
 * after its last sample an input is constant). A linear input's sample where
 * the slope stays is no breakpoint: the integrator steps across it. Built at
 * the start, from the data. */
static int brk_cmp(const void *a, const void *b)
{
    double x = ((const double *)a)[0], y = ((const double *)b)[0];
    return x < y ? -1 : x > y;
}

static vtm_status breakpoints_build(vtm_sim *s)
{
    long n = 0;
    for (int i = 0; i < s->model->ninputs; i++)
        n += s->model->inputs[i]->nt;
    double *pair = vtm__alloc(sizeof(double) * 2 * (size_t)(n ? n : 1)); /* (t, kind) */
    if (!pair)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    long m = 0;
    for (int i = 0; i < s->model->ninputs; i++) {
        const vtm__input *in = s->model->inputs[i];
        for (int j = 0; j < in->nt; j++) {
            int kind = 0;
            for (int k = 0; k < in->ncol && !kind; k++) {
                const double *c = in->col[k], *t = in->t;
                if (in->interp == VTM__INTERP_PREVIOUS) {
                    /* every sample of a held input restarts, its value
                     * changed or not (as before: a logger's unchanged
                     * samples restarting or not moves vtm diagnose's
                     * noise-level fits in docs/worked_example.md) */
                    kind = j > 0 ? VTM__BRK_JUMP : 0;
                } else {
                    double left = j > 0 ? (c[j] - c[j - 1]) / (t[j] - t[j - 1]) : 0;
                    double right = j + 1 < in->nt ? (c[j + 1] - c[j]) / (t[j + 1] - t[j]) : 0;
                    kind = left != right ? VTM__BRK_KINK : 0;
                }
            }
            if (kind) {
                pair[2 * m] = in->t[j];
                pair[2 * m + 1] = kind;
                m++;
            }
        }
    }
    qsort(pair, (size_t)m, 2 * sizeof(double), brk_cmp);
    s->brk_t = vtm__alloc(sizeof(double) * (size_t)(m ? m : 1));
    s->brk_kind = vtm__alloc(sizeof(int) * (size_t)(m ? m : 1));
    if (!s->brk_t || !s->brk_kind) {
        free(pair);
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    /* samples of several inputs within the step-end tolerance are one */
    int nb = 0;
    for (long j = 0; j < m; j++) {
        double t = pair[2 * j];
        if (nb > 0 && t - s->brk_t[nb - 1] <= 1e-9 * fmax(1.0, fabs(t)))
            s->brk_kind[nb - 1] |= (int)pair[2 * j + 1];
        else {
            s->brk_t[nb] = t;
            s->brk_kind[nb++] = (int)pair[2 * j + 1];
        }
    }
    s->nbrk = nb;
    free(pair);
    return VTM_OK;
}

/* The first breakpoint after t + eps (or +inf), and *kind what changes there. */
static double next_breakpoint(vtm_sim *s, double t, double eps, int *kind)
{
    int lo = 0, hi = s->nbrk;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (s->brk_t[mid] <= t + eps)
            lo = mid + 1;
        else
            hi = mid;
    }
    *kind = lo < s->nbrk ? s->brk_kind[lo] : 0;
    return lo < s->nbrk ? s->brk_t[lo] : INFINITY;
}

/* The kink window: the steps after a kink of a piecewise-linear input (a
 * sample where its slope changes) whose BDF history still reaches back before
 * it. Their predictor extrapolates the algebraic unknowns the input drives
 * along the old slope, so their predictor-corrector difference measures the
 * kink (h times the jump of their slope), not a local error: in those steps
 * the algebraic unknowns are left out of the error test (IDASetSuppressAlg;
 * they are still solved to the Newton tolerance, and follow the differential
 * ones, which stay in the test), and the energy accounts, integrals of those
 * unknowns (flows times enthalpies, powers), stand in for them at rtol/100
 * (VTM__KINK_QUAD_RTOL). The step size, the order and the history go on. The
 * window closes once the history is all after the kink: j steps past it with
 * j > k, the order (the error estimate's k + 2 points).
 * Measured (car_udds steps, Jacobians; racecar_cooling's energy residual of
 * 6.7e8 J, bound 1e-6 of it; the forward truck's of 3.39e9 J, bound 5e-5):
 * no window 19940, 11096; 30 J; 1.1e5 J (3.2e-5). This window 14753, 5577;
 * -6 J; 8.9e4 J. With the accounts at rtol: 13741, 5206, but 900 J (one step
 * of window) and 1.9e5 J (5.5e-5): bigger steps let the accounts' error near
 * their tolerance. A window of one step, accounts at rtol/100: 17522, 8045.
 * Closing at j >= k (the predictor's points all after the kink) left the
 * error estimate's point before it, and the next steps failed the test. */
static void kink_window_close(vtm_sim *s)
{
    if (s->kink_nst < 0)
        return;
    s->kink_nst = -1;
    if (!s->ida)
        return;
    IDASetSuppressAlg(s->ida, SUNFALSE);
    if (s->yq)
        quad_set(s, s->model->rtol); /* as vtm__solver_start set them */
}

static void kink_window_open(vtm_sim *s)
{
    long nst = 0;
    if (IDAGetNumSteps(s->ida, &nst) < 0 || IDASetSuppressAlg(s->ida, SUNTRUE) < 0)
        return;
    if (s->yq)
        quad_set(s, VTM__KINK_QUAD_RTOL * s->model->rtol);
    s->kink_nst = nst;
    s->kinks++;
}

/* After a single step of the window: close it once the history is all after
 * the kink. */
static void kink_window_step(vtm_sim *s)
{
    long nst = 0;
    IDAGetNumSteps(s->ida, &nst);
    int k = 0;
    IDAGetCurrentOrder(s->ida, &k);
    if (nst - s->kink_nst > k)
        kink_window_close(s);
}

/* Advance to t_end (one_step: a single internal step at most). */
static vtm_status advance(vtm_sim *s, double t_end, int one_step)
{
    vtm_model *m = s->model;
    if (s->fixed)
        return vtm__fixed_advance(s, t_end, one_step); /* fixed.c */
    if (!s->started)
        return vtm__fail(s->ctx, VTM_EINVAL, NULL, "the simulation was not started");
    unsigned fpu = vtm__fpu_enter();
    vtm_status st = VTM_OK;
    double eps = 1e-9 * fmax(1.0, fabs(t_end));
    if (!s->ida) { /* no unknowns: step from output to output */
        while (s->t < t_end - eps || (outputs_on(s) && s->next_out <= t_end + eps)) {
            if (outputs_on(s) && s->next_out <= t_end + eps) {
                s->t = fmax(s->t, s->next_out);
                if ((st = emit_output(s, s->t)))
                    break;
                step_output(s);
            } else {
                s->t = t_end;
            }
            if (one_step)
                break;
        }
        vtm__fpu_leave(fpu);
        return st;
    }
    IDASetStopTime(s->ida, t_end);
    /* the output at the start time */
    while (outputs_on(s) && (s->out_count == 0 || s->out_times) && s->next_out <= s->t + eps) {
        if ((st = emit_output(s, s->t)))
            goto out;
        step_output(s);
    }
    while (s->t < t_end - eps) {
        if (s->interrupt) {
            s->interrupt = 0;
            st = vtm__fail(s->ctx, VTM_EINTERRUPTED, NULL, "interrupted at t = %g s", s->t);
            goto out;
        }
        double tout = t_end, chunk = 1e-3 * (m->stop - m->start);
        /* end steps where an input changes: where a held input jumps (a
         * restart from consistent values follows) and where a piecewise-
         * linear one's slope changes (a kink: the kink window follows).
         * Stepping across a kink instead costs error-test failures and new
         * Jacobians (car_udds: 23561 steps against 19940). A breakpoint at
         * t_end counts: the next call starts after it. */
        int kind;
        double bp = next_breakpoint(s, s->t, eps, &kind);
        int at_bp = bp <= t_end + eps;
        /* inside a kink window: single steps, ending on the outputs (IDAS's
         * interpolating polynomial of an algebraic unknown there runs through
         * the points before the kink, and the error test does not bound it:
         * 14 Pa of 10^4 in tests/test_kinks.c at rtol 1e-8 with outputs
         * interpolated in the window's steps) */
        int win = s->kink_nst >= 0;
        double tstop = at_bp ? fmin(bp, t_end) : t_end;
        if (win && outputs_on(s) && s->next_out > s->t + eps && s->next_out < tstop)
            tstop = s->next_out;
        IDASetStopTime(s->ida, tstop);
        if (at_bp && bp < tout)
            tout = bp;
        if (outputs_on(s) && s->next_out < tout)
            tout = s->next_out;
        if (chunk > 0 && s->t + chunk < tout)
            tout = s->t + chunk;
        /* a tout within eps before the breakpoint (chunks of 1e-3 of the run
         * add up to 9 - 2e-15) would end the call there and the next one
         * would skip the sample, and its restart, as already passed */
        if (at_bp && tout < bp && bp - tout <= eps)
            tout = bp;
        double tret = s->t;
        s->ctx->code = VTM_OK;
        /* a step that ends on a held sample integrates the interval before
         * it: the held inputs read there as their left limit, the value after
         * the jump only from the restart on (restart_after_event). Read on
         * the right, the step's end held the jump: car_udds-like flows failed
         * the error test ~19 times a jump, and with no outputs (no smaller
         * tout) IDAS gave up at h = 1e-11 (tests/test_held.c). */
        s->held_left = at_bp && (kind & VTM__BRK_JUMP) && tstop == bp;
        s->held_left_t = bp;
        int flag = IDASolve(s->ida, tout, &tret, (N_Vector)s->yy, (N_Vector)s->yyp,
                            one_step || win ? IDA_ONE_STEP : IDA_NORMAL);
        s->held_left = 0;
        if (win && flag >= 0)
            kink_window_step(s);
        s->lin_stale = 0;
        if (flag == IDA_CONV_FAIL) {
            /* The corrector failed at every step size down to hmin: its
             * Newton iteration cannot start from the predicted state. Seen
             * where a flow passes zero (car_udds at vehicle stops): the
             * predictor puts it on the flat part of a regularised |q| q, the
             * Jacobian taken there sends the modified Newton far off, and a
             * smaller step does not move the starting point. IDACalcIC's
             * damped Newton (line search, fresh Jacobians) solves the same
             * equations from the last accepted state (IDAS returns it):
             * restart there with a new BDF history. A second failure at the
             * same instant also allows more iterations per step (a fast
             * transient from the start: 03_fan_pi at 1e-4) and more corrector
             * failures per step: IDAS's ten shrink h by 4^10 only, and a flow
             * that starts from rest on the flat part of its law (a gas loop
             * driven by a flow source at 1e-3) converges only a little
             * below that (tests/test_machines.c, test_gas_loop_from_rest). */
            double tf = tret > s->t ? tret : s->t;
            if (tf > s->rescue_t) {
                s->rescue_t = tf;
                s->rescues = 0;
            }
            if (s->rescues < VTM__RESCUES) {
                if (++s->rescues == 2 &&
                    (IDASetMaxNonlinIters(s->ida, VTM__RESCUE_MAXCOR) < 0 ||
                     IDASetMaxConvFails(s->ida, VTM__RESCUE_MAXNCF) < 0)) {
                    st = vtm__fail(s->ctx, VTM_ESOLVER, NULL, "IDASetMaxNonlinIters failed");
                    goto out;
                }
                /* the failure as it stands, in case the restart fails too */
                char first[sizeof s->ctx->msg];
                solver_failure(s, flag, tf);
                snprintf(first, sizeof first, "%s", s->ctx->msg);
                s->t = tf;
                s->rescue_count++;
                if ((st = restart_after_event(s, tf, t_end))) {
                    char why[sizeof s->ctx->msg];
                    snprintf(why, sizeof why, "%s", s->ctx->msg);
                    st = vtm__fail(s->ctx, VTM_ESOLVER, NULL,
                                   "%s; a restart from consistent values failed too: %s", first,
                                   why);
                    goto out;
                }
                continue;
            }
        }
        if (flag < 0) {
            st = solver_failure(s, flag, tret > s->t ? tret : s->t);
            goto out;
        }
        s->t = tret;
        int on_bp = at_bp && fabs(tret - bp) <= eps && flag != IDA_ROOT_RETURN;
        if (on_bp && (kind & VTM__BRK_JUMP)) {
            /* a held input steps here: start again from consistent values */
            if ((st = restart_after_event(s, tret, t_end)))
                goto out;
        } else if (on_bp && s->kink_window && !s->sens && !s->sens_declared) {
            kink_window_open(s); /* a piecewise-linear input's slope changes here */
        }
        if (flag == IDA_ROOT_RETURN) {
            int *found = vtm__alloc(sizeof(int) * (size_t)s->nroots);
            if (!found) {
                st = vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
                goto out;
            }
            IDAGetRootInfo(s->ida, found);
            vtm__sens_event(s, tret, NV(s->yy), NV(s->yyp), found); /* before the modes change */
            const double *fy = FY(s);
            int changed = vtm__events(s, tret, fy, FYP(s), found);
            s->stats.events++;
            st = storm_check(s, tret, found);
            free(found);
            if (st)
                goto out;
            st = changed ? restart_after_event(s, tret, t_end) : VTM_OK;
            vtm__sens_event_done(s);
            if (st)
                goto out;
        }
        while (outputs_on(s) && s->t >= s->next_out - eps) {
            if ((st = emit_output(s, s->next_out)))
                goto out;
            step_output(s);
            if (!s->out_times)
                break; /* one grid instant per return, as before */
        }
        if (one_step)
            break;
    }
out:
    vtm__fpu_leave(fpu);
    return st;
}

/* ---- public simulation API ---------------------------------------------------- */


vtm_status vtm_sim_run(vtm_sim *s, double t)
{
    if (!s)
        return VTM_EINVAL;
    return advance(s, t, 0);
}

vtm_status vtm_sim_step(vtm_sim *s, double t_max)
{
    if (!s)
        return VTM_EINVAL;
    return advance(s, t_max, 1);
}

void vtm_sim_interrupt(vtm_sim *s)
{
    if (s)
        s->interrupt = 1;
}

double vtm_sim_time(const vtm_sim *s) { return s ? s->t : 0; }
int vtm_sim_var_count(const vtm_sim *s) { return s ? s->nvars : 0; }

int vtm_sim_var_index(vtm_sim *s, const char *name)
{
    if (!s || !name)
        return -1;
    int i = vtm__var_find(s, name);
    if (i < 0)
        vtm__fail(s->ctx, VTM_ENOTFOUND, NULL, "no variable '%s'", name);
    return i;
}

const char *vtm_sim_var_name(const vtm_sim *s, int i)
{
    return s && i >= 0 && i < s->nvars ? s->vars[i].name : NULL;
}

const char *vtm_sim_var_unit(const vtm_sim *s, int i)
{
    return s && i >= 0 && i < s->nvars ? s->vars[i].unit : NULL;
}

double vtm_sim_var_value(vtm_sim *s, int i)
{
    if (!s || i < 0 || i >= s->nvars)
        return NAN;
    const double *fy = FY(s);
    return vtm__var_value(s, i, s->t, fy, FYP(s), NULL);
}

vtm_status vtm_sim_set_output(vtm_sim *s, double interval, const int *vars, int n,
                              vtm_output_fn fn, void *user)
{
    if (!s || n < 0 || (n > 0 && !vars) || !(interval > 0))
        return s ? vtm__fail(s->ctx, VTM_EINVAL, NULL, "vtm_sim_set_output: bad arguments")
                 : VTM_EINVAL;
    for (int i = 0; i < n; i++)
        if (vars[i] < 0 || vars[i] >= s->nvars)
            return vtm__fail(s->ctx, VTM_EINVAL, NULL, "vtm_sim_set_output: no variable %d", vars[i]);
    int *v = vtm__alloc(sizeof(int) * (size_t)(n ? n : 1));
    if (!v)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    memcpy(v, vars, sizeof(int) * (size_t)n);
    free(s->out_vars);
    s->out_vars = v;
    s->nout = n;
    s->out_fn = fn;
    s->out_user = user;
    s->out_interval = interval;
    s->out_times = NULL;
    s->out_count = 0;
    /* the next instant at or after now on the grid start + k*interval */
    double k = ceil((s->t - s->model->start) / interval - 1e-9);
    s->next_out = s->model->start + k * interval;
    return VTM_OK;
}

vtm_status vtm__sim_set_output_times(vtm_sim *s, const double *times, int n, const int *vars,
                                     int nvars, vtm_output_fn fn, void *user)
{
    if (!s || n < 0 || (n > 0 && !times))
        return s ? vtm__fail(s->ctx, VTM_EINVAL, NULL, "output times: bad arguments") : VTM_EINVAL;
    for (int i = 1; i < n; i++)
        if (!(times[i] >= times[i - 1]))
            return vtm__fail(s->ctx, VTM_EINVAL, NULL,
                             "output times must ascend (%.17g after %.17g)", times[i], times[i - 1]);
    /* the variables and callback as for a grid; the interval is only a placeholder */
    vtm_status st = vtm_sim_set_output(s, 1.0, vars, nvars, fn, user);
    if (st)
        return st;
    s->out_interval = 0;
    s->out_times = times;
    s->nout_times = n;
    double eps = 1e-9 * fmax(1.0, fabs(s->t));
    s->out_ti = 0;
    while (s->out_ti < n && times[s->out_ti] < s->t - eps)
        s->out_ti++;
    s->next_out = s->out_ti < n ? times[s->out_ti] : INFINITY;
    return VTM_OK;
}

/* ---- energy ------------------------------------------------------------------ */

static const char *kind_name(vtm_energy_kind k)
{
    switch (k) {
    case VTM_HEAT_IN: return "heat_in";
    case VTM_HEAT_OUT: return "heat_out";
    case VTM_WORK_IN: return "work_in";
    case VTM_FUEL: return "fuel";
    case VTM_ADVECTED_OUT: return "advected_out";
    case VTM_STORED: return "stored";
    case VTM_TRANSFER: return "transfer";
    case VTM_WORK_OUT: return "work_out";
    }
    return "?";
}

/* Rows: accounts, stored per component, balance. Arrays owned by the caller. */
/* Accounts, one stored row per component that stores energy, the balance. */
static int energy_row_count(const vtm_sim *s)
{
    int n = s->nacc + 1;
    for (int i = 0; i < s->ncomps; i++)
        n += s->comps[i].type->stored != NULL;
    return n;
}

int vtm__energy_rows(vtm_sim *s, const char ***comp, const char ***kind, double **joules)
{
    int n = energy_row_count(s);
    *comp = vtm__alloc(sizeof **comp * (size_t)n);
    *kind = vtm__alloc(sizeof **kind * (size_t)n);
    *joules = vtm__alloc(sizeof **joules * (size_t)n);
    if (!*comp || !*kind || !*joules) {
        free(*comp);
        free(*kind);
        free(*joules);
        return -1;
    }
    double *q = s->fixed && s->yq ? NV(s->yq) : NULL; /* fixed.c integrates them in place */
    if (s->yq && s->ida) {
        double tq;
        N_Vector tmp = N_VClone((N_Vector)s->yq);
        if (tmp && IDAGetQuad(s->ida, &tq, tmp) >= 0)
            memcpy(N_VGetArrayPointer((N_Vector)s->yq), N_VGetArrayPointer(tmp),
                   sizeof(double) * (size_t)s->nacc);
        if (tmp)
            N_VDestroy(tmp);
        q = NV(s->yq);
    }
    int r = 0;
    double bal = 0;
    for (int i = 0; i < s->nacc; i++, r++) {
        (*comp)[r] = s->acc[i].row;
        (*kind)[r] = kind_name(s->acc[i].kind);
        double e = q ? q[i] : 0;
        (*joules)[r] = e;
        switch (s->acc[i].kind) {
        case VTM_HEAT_IN: case VTM_WORK_IN: case VTM_FUEL: bal += e; break;
        case VTM_HEAT_OUT: case VTM_ADVECTED_OUT: case VTM_WORK_OUT: bal -= e; break;
        default: break;
        }
    }
    /* the full state once (with torn pressures it is a pass over the chains) */
    const double *fy = s->yy ? FY(s) : NULL, *fyp = s->yy ? FYP(s) : NULL;
    for (int i = 0; i < s->ncomps; i++) {
        if (!s->comps[i].type->stored)
            continue;
        double e = fy ? vtm__stored(s, i, s->t, fy, fyp) - s->stored0[i] : 0;
        (*comp)[r] = s->comps[i].def->name;
        (*kind)[r] = "stored";
        (*joules)[r++] = e;
        bal -= e;
    }
    (*comp)[r] = "balance";
    (*kind)[r] = "residual";
    (*joules)[r++] = bal;
    return r;
}

int vtm_sim_energy_count(vtm_sim *s) { return s ? energy_row_count(s) : 0; }

void vtm_sim_energy_row(vtm_sim *s, int i, const char **comp, const char **kind, double *joules)
{
    const char **c, **k;
    double *j;
    int n = s ? vtm__energy_rows(s, &c, &k, &j) : -1;
    if (n < 0 || i < 0 || i >= n) {
        if (comp) *comp = NULL;
        if (kind) *kind = NULL;
        if (joules) *joules = NAN;
        if (n >= 0) { free(c); free(k); free(j); }
        return;
    }
    if (comp) *comp = c[i];
    if (kind) *kind = k[i];
    if (joules) *joules = j[i];
    free(c);
    free(k);
    free(j);
}

/* The full vectors (expanded from the reduced ones: read only, valid until the
 * integrator moves). */
double *vtm__sim_y(vtm_sim *s) { return s && s->yy ? (double *)FY(s) : NULL; }
double *vtm__sim_yp(vtm_sim *s)
{
    if (!s || !s->yyp)
        return NULL;
    if (RED(s))
        FY(s);
    return (double *)FYP(s);
}
