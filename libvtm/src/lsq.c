/*
 * lsq.c -- weighted nonlinear least squares with bounds, on GSL's trust region
 * (gsl_multifit_nlinear: Levenberg-Marquardt with geodesic acceleration by default).
 *
 *   minimise  cost(p) = sum_i r_i(p)^2,   r_i = (sim_i - meas_i) / sigma_i
 *
 * Bounds by a smooth change of variables t -> p, so that every trial point is inside:
 *   no bound            p = t                             dp/dt = 1
 *   lower lo            p = lo + e^t                      dp/dt = p - lo
 *   upper hi            p = hi - e^t                      dp/dt = hi - p
 *   both                p = lo + (hi - lo) (1 + sin t)/2  dp/dt = (hi - lo) cos(t) / 2
 * The trust region sees r(p(t)) and dr/dt = dr/dp dp/dt; the log keeps a positive
 * quantity positive and makes its steps relative; the sine reaches a bound at finite t
 * (t = +-pi/2), where dp/dt = 0, so a fit that wants to leave the range stops on the
 * bound (an active bound).
 *
 * Statistics at the estimate p, in the original parameters, from J = dr/dp of the free
 * parameters (those not at an active bound, which are held there):
 *   C = (J^T J)^-1,  s2 = cost / (m - nfree),  stderr_j = sqrt(s2 C_jj),
 *   corr_jk = C_jk / sqrt(C_jj C_kk).
 * With r weighted by the true 1/sigma, C itself is the covariance (stderr_sigma) and
 * s2 ~ 1 checks the fit; s2 C is the covariance when the sigmas are only relative.
 * C comes from the SVD of J D^-1 (D = the column norms): J D^-1 = U S V^T,
 * C = D^-1 V S^-2 V^T D^-1, the singular directions (s_k < 1e-12 s_max) left out (their
 * parameters get stderr = inf). A singular value s_k < 0.1 of the unit-column matrix is a
 * combination of parameters the data cannot separate: moving along D^-1 v_k changes the
 * cost by only s_k^2 of what a unit change of one parameter alone would; for two
 * parameters it is exactly |corr| > 0.99 (s_min^2 = 1 - |cos|, corr = -cos).
 *
 * A trial point where the callback gives no value (a solver failure, NaN) is returned
 * to GSL as residuals of 1e100: ||f(trial)|| >= ||f(x)||, so GSL's trust region rejects
 * the step and shrinks its radius (GSL's own error path would end the fit). GSL's error
 * handler is switched off once (it aborts by default): its status codes are checked
 * instead.
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include "internal.h"
#include "lsq.h"

#define REJECT_VALUE 1e100   /* residual of a trial point without a value */
#define WEAK_SV 0.1          /* singular value of the unit-column J: cannot separate */
#define WEAK_CORR 0.99       /* |correlation| of a pair: cannot separate */
#define NULL_SV 1e-12        /* s_k / s_max below this: singular direction */

typedef enum { TR_NONE = 0, TR_LO, TR_HI, TR_BOTH } tr_kind;

typedef struct lsq_state {
    vtm__lsq_fn fn;
    void *user;
    int m, n;
    const tr_kind *kind;
    const double *lo, *hi;
    double *p;            /* [n] scratch: p of the point being evaluated */
    double *tf, *tj;      /* [n] scratch: t of f's and df's point */
    double *Jp;           /* [m*n] J in p of the last Jacobian evaluation */
    double *rJ;           /* [m] its residuals */
    double *pJ;           /* [n] its point */
    int have_J;
    int started;          /* the start point was evaluated */
    int abort_status;     /* a callback's < 0: the status to return */
    int jac_failed;
    int nfev, njev, nfail;
} lsq_state;

static pthread_once_t gsl_once = PTHREAD_ONCE_INIT;
static void gsl_quiet(void)
{
    gsl_set_error_handler_off();
}

static double to_p(tr_kind k, double lo, double hi, double t)
{
    switch (k) {
    case TR_LO:
        return lo + exp(t);
    case TR_HI:
        return hi - exp(t);
    case TR_BOTH: {
        double p = lo + (hi - lo) * 0.5 * (1.0 + sin(t));
        return p < lo ? lo : p > hi ? hi : p;
    }
    default:
        return t;
    }
}

static double dp_dt(tr_kind k, double lo, double hi, double t)
{
    switch (k) {
    case TR_LO:
    case TR_HI:
        return exp(t);
    case TR_BOTH:
        return (hi - lo) * 0.5 * cos(t);
    default:
        return 1.0;
    }
}

static double to_t(tr_kind k, double lo, double hi, double p)
{
    switch (k) {
    case TR_LO:
        return log(p - lo);
    case TR_HI:
        return log(hi - p);
    case TR_BOTH: {
        double s = 2.0 * (p - lo) / (hi - lo) - 1.0;
        return asin(s < -1 ? -1 : s > 1 ? 1 : s);
    }
    default:
        return p;
    }
}

static void point(const lsq_state *st, const double *t, double *p)
{
    for (int j = 0; j < st->n; j++)
        p[j] = to_p(st->kind[j], st->lo[j], st->hi[j], t[j]);
}

static int finite_all(const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* GSL's f: r(p(t)). */
static int gsl_f(const gsl_vector *x, void *params, gsl_vector *f)
{
    lsq_state *st = params;
    if (st->abort_status) {
        gsl_vector_set_all(f, REJECT_VALUE);
        return GSL_SUCCESS;
    }
    double *t = st->tf;
    for (int j = 0; j < st->n; j++)
        t[j] = gsl_vector_get(x, (size_t)j);
    point(st, t, st->p);
    st->nfev++;
    int rc = st->fn(st->user, st->p, f->data, NULL);
    if (rc < 0) {
        st->abort_status = -rc;
        gsl_vector_set_all(f, REJECT_VALUE);
        return GSL_SUCCESS;   /* rejected; the loop sees abort_status and stops */
    }
    if (rc > 0 || !finite_all(f->data, (size_t)st->m)) {
        st->nfail++;
        if (!st->started)
            return GSL_EBADFUNC;
        gsl_vector_set_all(f, REJECT_VALUE);
    }
    return GSL_SUCCESS;
}

/* GSL's df: dr/dt = dr/dp dp/dt; keeps dr/dp and r at that point for the statistics. */
static int gsl_df(const gsl_vector *x, void *params, gsl_matrix *J)
{
    lsq_state *st = params;
    if (st->abort_status)
        return GSL_EBADFUNC;
    double *t = st->tj;
    for (int j = 0; j < st->n; j++)
        t[j] = gsl_vector_get(x, (size_t)j);
    point(st, t, st->pJ);
    st->njev++;
    st->have_J = 0;
    int rc = st->fn(st->user, st->pJ, st->rJ, st->Jp);
    if (rc < 0) {
        st->abort_status = -rc;
        return GSL_EBADFUNC;
    }
    size_t mn = (size_t)st->m * (size_t)st->n;
    if (rc > 0 || !finite_all(st->rJ, (size_t)st->m) || !finite_all(st->Jp, mn)) {
        st->jac_failed = 1;
        return GSL_EBADFUNC;
    }
    st->have_J = 1;
    for (int j = 0; j < st->n; j++) {
        double d = dp_dt(st->kind[j], st->lo[j], st->hi[j], t[j]);
        for (int i = 0; i < st->m; i++)
            gsl_matrix_set(J, (size_t)i, (size_t)j, st->Jp[(size_t)i * st->n + j] * d);
    }
    return GSL_SUCCESS;
}

static double sumsq(const double *r, int m)
{
    double s = 0;
    for (int i = 0; i < m; i++)
        s += r[i] * r[i];
    return s;
}

void vtm__lsq_result_free(vtm__lsq_result *res)
{
    if (!res)
        return;
    free(res->p);
    free(res->stderr_s);
    free(res->stderr_sigma);
    free(res->corr);
    free(res->at_bound);
    free(res->weakly);
    free(res->sv);
    for (int k = 0; k < res->nweak; k++)
        free(res->weak[k].dir);
    free(res->weak);
    free(res->r);
    free(res->J);
    char msg[sizeof res->msg];
    memcpy(msg, res->msg, sizeof msg);
    memset(res, 0, sizeof *res);
    memcpy(res->msg, msg, sizeof msg);
}

static const char *pname(const vtm__lsq_opts *o, int j, char *buf, size_t n)
{
    if (o && o->names && o->names[j])
        return o->names[j];
    snprintf(buf, n, "p%d", j + 1);
    return buf;
}

/* Append a weak combination with direction dabs (absolute changes of p). */
static int add_weak(vtm__lsq_result *res, const vtm__lsq_opts *o, const double *dabs, double sv,
                    double corr)
{
    int n = res->n;
    vtm__lsq_weak *w = realloc(res->weak, sizeof *w * (size_t)(res->nweak + 1));
    if (!w)
        return -1;
    res->weak = w;
    w = &res->weak[res->nweak];
    memset(w, 0, sizeof *w);
    w->dir = calloc((size_t)n, sizeof *w->dir);
    if (!w->dir)
        return -1;
    res->nweak++;
    w->sv = sv;
    w->corr = corr;
    double big = 0;
    int jbig = 0;
    for (int j = 0; j < n; j++) {
        double rel = res->p[j] != 0 ? dabs[j] / fabs(res->p[j]) : dabs[j];
        w->dir[j] = rel;
        if (fabs(rel) > big) {
            big = fabs(rel);
            jbig = j;
        }
    }
    double sgn = w->dir[jbig] < 0 ? -1 : 1;
    size_t len = 0;
    for (int j = 0; j < n; j++) {
        w->dir[j] = big > 0 ? sgn * w->dir[j] / big : 0;
        if (fabs(w->dir[j]) < 0.05) {
            w->dir[j] = 0;
            continue;
        }
        res->weakly[j] = 1;
        char nb[32];
        int k = snprintf(w->text + len, sizeof w->text - len, "%s%s %+.2g", len ? ", " : "",
                         pname(o, j, nb, sizeof nb), w->dir[j]);
        if (k > 0 && (size_t)k < sizeof w->text - len)
            len += (size_t)k;
    }
    int involved = 0;
    for (int j = 0; j < n; j++)
        involved += w->dir[j] != 0;
    if (involved == 1) {
        char nb[32];
        snprintf(w->text, sizeof w->text, "%s: the residuals do not depend on it",
                 pname(o, jbig, nb, sizeof nb));
    } else {
        snprintf(w->text + len, sizeof w->text - len, " (relative changes that leave the fit %s)",
                 isnan(sv) ? "nearly unchanged" : sv < NULL_SV ? "unchanged" : "nearly unchanged");
    }
    return 0;
}

/* Statistics at res->p from res->r, res->J (see the head of the file). */
static int statistics(vtm__lsq_result *res, const vtm__lsq_opts *o, const double *p0)
{
    int m = res->m, n = res->n;
    int nf = 0;
    /* scratch: fidx, cidx, undet, unseen [n] ints; d, dir [n] and C [n*n] doubles */
    int *ib = calloc((size_t)n * 4, sizeof *ib);
    double *db = calloc((size_t)n * (2 + (size_t)n), sizeof *db);
    if (!ib || !db) {
        free(ib);
        free(db);
        return -1;
    }
    int *fidx = ib, *cidx = ib + n, *undet = ib + 2 * n, *unseen = ib + 3 * n;
    double *d = db, *dir = db + n, *C = db + 2 * n;
    gsl_matrix *A = NULL, *V = NULL;
    gsl_vector *S = NULL, *work = NULL;
    int rc = -1;
    for (int j = 0; j < n; j++)
        if (!res->at_bound[j])
            fidx[nf++] = j;
    res->nfree = nf;
    res->s2 = m > nf ? res->cost / (m - nf) : NAN;
    for (int j = 0; j < n; j++) {
        res->stderr_s[j] = res->stderr_sigma[j] = NAN;
        for (int k = 0; k < n; k++)
            res->corr[j * n + k] = NAN;
    }
    res->cond = NAN;
    int nc = 0;

    /* a parameter the residuals (nearly) do not depend on: its relative sensitivity
     * |dr/dp_j| |p0_j| (|p_j| when p0_j = 0: the scale the caller gave) is below 1e-6 of
     * the largest (a zero column, or one
     * left by round-off or the solver's noise; such a parameter also drifts, often to a
     * bound) */
    double maxrel = 0;
    for (int j = 0; j < n; j++) {
        double s = 0;
        for (int i = 0; i < m; i++)
            s += res->J[(size_t)i * n + j] * res->J[(size_t)i * n + j];
        double sc = p0[j] != 0 ? fabs(p0[j]) : fabs(res->p[j]);
        d[j] = sqrt(s) * (sc > 0 ? sc : 1);
        maxrel = fmax(maxrel, d[j]);
    }
    for (int j = 0; j < n; j++) {
        unseen[j] = !(d[j] > 1e-6 * maxrel);
        if (unseen[j] && res->at_bound[j]) {
            memset(dir, 0, sizeof *dir * (size_t)n);
            dir[j] = 1;
            if (add_weak(res, o, dir, 0.0, NAN))
                goto done;
        }
    }
    if (nf == 0) {
        rc = 0;
        goto done;
    }

    /* columns with a non-zero norm; a zero column: the parameter changes nothing */
    for (int a = 0; a < nf; a++) {
        int j = fidx[a];
        double s = 0;
        for (int i = 0; i < m; i++)
            s += res->J[(size_t)i * n + j] * res->J[(size_t)i * n + j];
        d[j] = sqrt(s);
        if (d[j] > 0 && !unseen[j])
            cidx[nc++] = j;
        else {
            res->stderr_s[j] = res->stderr_sigma[j] = INFINITY;
            memset(dir, 0, sizeof *dir * (size_t)n);
            dir[j] = 1;
            if (add_weak(res, o, dir, 0.0, NAN))
                goto done;
        }
    }
    for (int a = 0; a < nf; a++)
        res->sv[a] = 0;
    if (nc == 0) {
        res->cond = INFINITY;
        rc = 0;
        goto done;
    }
    A = gsl_matrix_alloc((size_t)m, (size_t)nc);
    V = gsl_matrix_alloc((size_t)nc, (size_t)nc);
    S = gsl_vector_alloc((size_t)nc);
    work = gsl_vector_alloc((size_t)nc);
    if (!A || !V || !S || !work)
        goto done;
    for (int i = 0; i < m; i++)
        for (int a = 0; a < nc; a++)
            gsl_matrix_set(A, (size_t)i, (size_t)a, res->J[(size_t)i * n + cidx[a]] / d[cidx[a]]);
    if (gsl_linalg_SV_decomp(A, V, S, work) != GSL_SUCCESS)
        goto done;
    double smax = gsl_vector_get(S, 0);
    for (int a = 0; a < nc; a++)
        res->sv[a] = gsl_vector_get(S, (size_t)a);
    double smin = gsl_vector_get(S, (size_t)nc - 1);
    res->cond = nc < nf ? INFINITY : smin > 0 ? smax / smin : INFINITY;
    /* what a full Gauss-Newton step would take off the cost: ||U^T r||^2 (A is U now) */
    res->gn_decrease = 0;
    for (int k = 0; k < nc; k++) {
        if (gsl_vector_get(S, (size_t)k) < NULL_SV * smax)
            continue;
        double u = 0;
        for (int i = 0; i < m; i++)
            u += gsl_matrix_get(A, (size_t)i, (size_t)k) * res->r[i];
        res->gn_decrease += u * u;
    }

    /* C = D^-1 V S^-2 V^T D^-1 over the non-singular directions */
    for (int k = 0; k < nc; k++) {
        double s = gsl_vector_get(S, (size_t)k);
        if (s >= NULL_SV * smax)
            continue;
        for (int a = 0; a < nc; a++)
            if (fabs(gsl_matrix_get(V, (size_t)a, (size_t)k)) > 1e-3)
                undet[cidx[a]] = 1;
    }
    for (int a = 0; a < nc; a++)
        for (int b = 0; b < nc; b++) {
            double s = 0;
            for (int k = 0; k < nc; k++) {
                double sk = gsl_vector_get(S, (size_t)k);
                if (sk < NULL_SV * smax)
                    continue;
                s += gsl_matrix_get(V, (size_t)a, (size_t)k) * gsl_matrix_get(V, (size_t)b, (size_t)k) /
                     (sk * sk);
            }
            C[a * nc + b] = s / (d[cidx[a]] * d[cidx[b]]);
        }
    for (int a = 0; a < nc; a++) {
        int j = cidx[a];
        if (undet[j]) {
            res->stderr_s[j] = res->stderr_sigma[j] = INFINITY;
            continue;
        }
        res->stderr_sigma[j] = sqrt(C[a * nc + a]);
        res->stderr_s[j] = isnan(res->s2) ? NAN : sqrt(res->s2 * C[a * nc + a]);
    }
    for (int a = 0; a < nc; a++)
        for (int b = 0; b < nc; b++) {
            int j = cidx[a], k = cidx[b];
            if (undet[j] || undet[k])
                continue;
            res->corr[j * n + k] = j == k ? 1.0 : C[a * nc + b] / sqrt(C[a * nc + a] * C[b * nc + b]);
        }

    /* weak directions: singular values below WEAK_SV, smallest first */
    for (int k = nc - 1; k >= 0; k--) {
        double s = gsl_vector_get(S, (size_t)k);
        if (s >= WEAK_SV)
            break;
        memset(dir, 0, sizeof *dir * (size_t)n);
        for (int a = 0; a < nc; a++)
            dir[cidx[a]] = gsl_matrix_get(V, (size_t)a, (size_t)k) / d[cidx[a]];
        if (add_weak(res, o, dir, s, NAN))
            goto done;
    }
    /* pairs with |corr| > WEAK_CORR not already named together */
    for (int a = 0; a < nc; a++)
        for (int b = a + 1; b < nc; b++) {
            int j = cidx[a], k = cidx[b];
            double c = res->corr[j * n + k];
            if (!(fabs(c) > WEAK_CORR))
                continue;
            int named = 0;
            for (int w = 0; w < res->nweak && !named; w++)
                named = res->weak[w].dir[j] != 0 && res->weak[w].dir[k] != 0;
            if (named)
                continue;
            memset(dir, 0, sizeof *dir * (size_t)n);
            /* along the pair's long axis: dp_k/dp_j = corr * se_k / se_j */
            dir[j] = res->stderr_sigma[j];
            dir[k] = (c > 0 ? 1 : -1) * res->stderr_sigma[k];
            if (add_weak(res, o, dir, NAN, c))
                goto done;
        }
    rc = 0;
done:
    if (A)
        gsl_matrix_free(A);
    if (V)
        gsl_matrix_free(V);
    if (S)
        gsl_vector_free(S);
    if (work)
        gsl_vector_free(work);
    free(ib);
    free(db);
    return rc;
}

vtm_status vtm__lsq_solve(vtm__lsq_fn fn, void *user, int m, int n, const double *p0,
                          const double *lo, const double *hi, const vtm__lsq_opts *opts,
                          vtm__lsq_result *res)
{
    vtm__lsq_opts defaults = {0};
    const vtm__lsq_opts *o = opts ? opts : &defaults;
    memset(res, 0, sizeof *res);
    res->m = m;
    res->n = n;
    if (n < 1 || m < n) {
        snprintf(res->msg, sizeof res->msg,
                 "%d residuals cannot determine %d parameters (need at least as many residuals "
                 "as parameters)", m, n);
        return VTM_EINVAL;
    }
    pthread_once(&gsl_once, gsl_quiet);

    size_t mn = (size_t)m * (size_t)n;
    res->p = calloc((size_t)n, sizeof *res->p);
    res->stderr_s = calloc((size_t)n, sizeof *res->stderr_s);
    res->stderr_sigma = calloc((size_t)n, sizeof *res->stderr_sigma);
    res->corr = calloc((size_t)n * (size_t)n, sizeof *res->corr);
    res->at_bound = calloc((size_t)n, sizeof *res->at_bound);
    res->weakly = calloc((size_t)n, sizeof *res->weakly);
    res->sv = calloc((size_t)n, sizeof *res->sv);
    res->r = calloc((size_t)m, sizeof *res->r);
    res->J = calloc(mn, sizeof *res->J);
    tr_kind *kind = calloc((size_t)n, sizeof *kind);
    double *blo = calloc((size_t)n * 4, sizeof *blo);
    double *bhi = blo ? blo + n : NULL, *t0 = blo ? blo + 2 * n : NULL;
    double *t = blo ? blo + 3 * n : NULL;   /* scratch: a point in t */
    lsq_state st = {.fn = fn, .user = user, .m = m, .n = n, .kind = kind, .lo = blo, .hi = bhi};
    st.p = calloc((size_t)n * 3, sizeof *st.p);
    st.tf = st.p ? st.p + n : NULL;
    st.tj = st.p ? st.p + 2 * n : NULL;
    st.pJ = calloc((size_t)n, sizeof *st.pJ);
    st.rJ = calloc((size_t)m, sizeof *st.rJ);
    st.Jp = calloc(mn, sizeof *st.Jp);
    gsl_multifit_nlinear_workspace *w = NULL;
    vtm_status status = VTM_ENOMEM;
    if (!res->p || !res->stderr_s || !res->stderr_sigma || !res->corr || !res->at_bound ||
        !res->weakly || !res->sv || !res->r || !res->J || !st.p || !st.pJ || !st.rJ || !st.Jp ||
        !kind || !blo) {
        snprintf(res->msg, sizeof res->msg, "out of memory");
        goto out;
    }

    /* bounds and the start in t */
    status = VTM_EINVAL;
    for (int j = 0; j < n; j++) {
        char nb[32];
        const char *nm = pname(o, j, nb, sizeof nb);
        double l = lo && !isnan(lo[j]) ? lo[j] : -INFINITY;
        double h = hi && !isnan(hi[j]) ? hi[j] : INFINITY;
        double p = p0[j];
        blo[j] = l;
        bhi[j] = h;
        if (!isfinite(p)) {
            snprintf(res->msg, sizeof res->msg, "the start value of %s is not finite", nm);
            goto out;
        }
        if (!(l < h) || l == INFINITY || h == -INFINITY) {
            snprintf(res->msg, sizeof res->msg, "the bounds of %s (%g .. %g) leave no range", nm,
                     l, h);
            goto out;
        }
        if (p < l || p > h) {
            snprintf(res->msg, sizeof res->msg, "the start value %g of %s is outside its bounds "
                     "%g .. %g", p, nm, l, h);
            goto out;
        }
        kind[j] = isfinite(l) ? (isfinite(h) ? TR_BOTH : TR_LO) : (isfinite(h) ? TR_HI : TR_NONE);
        double e = kind[j] == TR_BOTH ? 1e-3 * (h - l)
                   : kind[j] == TR_LO ? (l != 0 ? 1e-3 * fabs(l) : 1e-6)
                   : kind[j] == TR_HI ? (h != 0 ? 1e-3 * fabs(h) : 1e-6) : 0;
        if ((kind[j] == TR_BOTH || kind[j] == TR_LO) && p < l + e)
            p = l + e;
        if ((kind[j] == TR_BOTH || kind[j] == TR_HI) && p > h - e)
            p = h - e;
        t0[j] = to_t(kind[j], l, h, p);
        res->p[j] = p;
    }

    gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
    fp.trs = o->method == VTM__LSQ_LM ? gsl_multifit_nlinear_trs_lm
             : o->method == VTM__LSQ_DOGLEG ? gsl_multifit_nlinear_trs_dogleg
             : gsl_multifit_nlinear_trs_lmaccel;
    fp.solver = gsl_multifit_nlinear_solver_qr;   /* robust when J^T J is near singular */
    fp.scale = gsl_multifit_nlinear_scale_more;
    w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, (size_t)m, (size_t)n);
    if (!w) {
        status = VTM_ENOMEM;
        snprintf(res->msg, sizeof res->msg, "out of memory");
        goto out;
    }
    gsl_multifit_nlinear_fdf fdf = {.f = gsl_f, .df = gsl_df, .fvv = NULL, .n = (size_t)m,
                                    .p = (size_t)n, .params = &st};
    gsl_vector_view x0 = gsl_vector_view_array(t0, (size_t)n);
    int gs = gsl_multifit_nlinear_winit(&x0.vector, NULL, &fdf, w);
    if (st.abort_status) {
        status = (vtm_status)st.abort_status;
        snprintf(res->msg, sizeof res->msg, "stopped at the start values");
        res->reason = "stopped";
        goto out;
    }
    if (gs != GSL_SUCCESS) {
        snprintf(res->msg, sizeof res->msg, "%s at the start values",
                 st.jac_failed ? "the Jacobian cannot be computed"
                               : "the residuals cannot be computed");
        res->reason = "callback failed";
        goto out;
    }
    st.started = 1;
    res->cost0 = sumsq(gsl_multifit_nlinear_residual(w)->data, m);

    int max_iter = o->max_iter > 0 ? o->max_iter : 100;
    double xtol = o->xtol > 0 ? o->xtol : 1e-10, gtol = o->gtol > 0 ? o->gtol : 1e-10;
    res->reason = "iteration limit";
    status = VTM_OK;
    double cost = res->cost0;
    if (cost == 0) {
        res->reason = "zero residual";
        res->converged = 1;
    }
    while (!res->converged && res->iterations < max_iter) {
        gs = gsl_multifit_nlinear_iterate(w);
        if (st.abort_status) {
            status = (vtm_status)st.abort_status;
            res->reason = "stopped";
            break;
        }
        if (gs == GSL_ENOPROG) {
            res->reason = "no progress";
            break;
        }
        if (gs != GSL_SUCCESS) {
            res->reason = "callback failed";
            snprintf(res->msg, sizeof res->msg, "%s",
                     st.jac_failed ? "the Jacobian could not be computed at an accepted point"
                                   : gsl_strerror(gs));
            break;
        }
        res->iterations++;
        double c = sumsq(gsl_multifit_nlinear_residual(w)->data, m);
        if (o->progress) {
            for (int j = 0; j < n; j++)
                t[j] = gsl_vector_get(gsl_multifit_nlinear_position(w), (size_t)j);
            point(&st, t, st.p);
            if (o->progress(o->progress_user, res->iterations, st.p, c)) {
                status = VTM_EINTERRUPTED;
                res->reason = "stopped";
                break;
            }
        }
        int info = 0;
        if (c <= 1e-28 * res->cost0) {
            res->reason = "zero residual";
            res->converged = 1;
        } else if (gsl_multifit_nlinear_test(xtol, gtol, 0.0, &info, w) == GSL_SUCCESS) {
            res->reason = info == 1 ? "small step" : "small gradient";
            res->converged = 1;
        }
        cost = c;
    }
    (void)cost;

    /* the estimate and its r, J */
    const gsl_vector *xs = gsl_multifit_nlinear_position(w);
    for (int j = 0; j < n; j++)
        t[j] = gsl_vector_get(xs, (size_t)j);
    point(&st, t, res->p);
    int same = st.have_J;
    for (int j = 0; same && j < n; j++)
        same = st.pJ[j] == res->p[j];
    if (!same && status == VTM_OK) {
        st.njev++;
        int rc = fn(user, res->p, st.rJ, st.Jp);
        if (rc < 0)
            status = (vtm_status)-rc;
        same = rc == 0 && finite_all(st.rJ, (size_t)m) && finite_all(st.Jp, mn);
    }
    if (same) {
        memcpy(res->r, st.rJ, sizeof *res->r * (size_t)m);
        memcpy(res->J, st.Jp, sizeof *res->J * mn);
    } else {
        memcpy(res->r, gsl_multifit_nlinear_residual(w)->data, sizeof *res->r * (size_t)m);
        for (int i = 0; i < m; i++)
            for (int j = 0; j < n; j++)
                res->J[(size_t)i * n + j] = NAN;
    }
    res->cost = sumsq(res->r, m);

    /* active bounds: on the bound (within 1e-9 of the range or scale), or near it
     * (1e-6) with the cost's gradient pointing out of the range (the log map reaches
     * a bound only in the limit) */
    for (int j = 0; j < n; j++) {
        double p = res->p[j], l = blo[j], h = bhi[j];
        double scale = kind[j] == TR_BOTH ? h - l
                       : kind[j] == TR_LO ? fmax(fabs(l), fabs(p0[j] - l))
                       : kind[j] == TR_HI ? fmax(fabs(h), fabs(h - p0[j])) : 1.0;
        if (!(scale > 0))
            scale = 1;
        double g = 0;   /* d cost / d p_j */
        for (int i = 0; same && i < m; i++)
            g += 2.0 * res->r[i] * res->J[(size_t)i * n + j];
        int pushed_lo = same && g > 0 && g * scale > 1e-6 * res->cost;
        int pushed_hi = same && g < 0 && -g * scale > 1e-6 * res->cost;
        if (isfinite(l) && (p - l <= 1e-9 * scale || (p - l <= 1e-6 * scale && pushed_lo)))
            res->at_bound[j] = -1;
        else if (isfinite(h) && (h - p <= 1e-9 * scale || (h - p <= 1e-6 * scale && pushed_hi)))
            res->at_bound[j] = 1;
    }
    /* a parameter found at its bound is put on it exactly (the sine map gets there only
     * to the accuracy of the gradient, the log map only in the limit), when the cost
     * there is no higher */
    int snap = 0;
    for (int j = 0; j < n; j++)
        snap |= res->at_bound[j] && res->p[j] != (res->at_bound[j] < 0 ? blo[j] : bhi[j]);
    if (snap && same && status == VTM_OK) {
        for (int j = 0; j < n; j++)
            st.p[j] = res->at_bound[j] ? (res->at_bound[j] < 0 ? blo[j] : bhi[j]) : res->p[j];
        st.njev++;
        int rc = fn(user, st.p, st.rJ, st.Jp);
        if (rc < 0)
            status = (vtm_status)-rc;
        else if (rc == 0 && finite_all(st.rJ, (size_t)m) && finite_all(st.Jp, mn)) {
            double c = sumsq(st.rJ, m);
            if (c <= res->cost * (1 + 1e-6) + 1e-300) {
                memcpy(res->p, st.p, sizeof *res->p * (size_t)n);
                memcpy(res->r, st.rJ, sizeof *res->r * (size_t)m);
                memcpy(res->J, st.Jp, sizeof *res->J * mn);
                res->cost = c;
            }
        }
    }
    if (same) {
        if (statistics(res, o, p0)) {
            status = VTM_ENOMEM;
            snprintf(res->msg, sizeof res->msg, "out of memory");
        }
        /* GSL gives up after 15 rejected steps. At a minimum (often on a bound, or with
         * residuals or a Jacobian of limited accuracy, such as those of an ODE solution)
         * that is convergence: a full Gauss-Newton step would lower the cost by less than
         * 1e-6 (statistically nothing when r is weighted by 1/sigma) or 1e-9 of it; or by
         * less than s2/4, that is, the estimate is within half a standard error of the
         * minimum, as close as the residuals' own accuracy lets the step tell */
        if (!res->converged && !strcmp(res->reason, "no progress")) {
            if (res->gn_decrease <= fmax(1e-6, 1e-9 * res->cost)) {
                res->converged = 1;
                res->reason = "no progress: at the minimum";
            } else if (res->gn_decrease <= 0.25 * res->s2) {
                res->converged = 1;
                res->reason = "no progress: within half a standard error of the minimum "
                              "(the accuracy of the residuals)";
            }
        }
    } else {
        for (int j = 0; j < n; j++) {
            res->stderr_s[j] = res->stderr_sigma[j] = NAN;
            for (int k = 0; k < n; k++)
                res->corr[j * n + k] = NAN;
        }
        res->s2 = res->cond = res->gn_decrease = NAN;
    }
out:
    res->nfev = st.nfev;
    res->njev = st.njev;
    res->nfail = st.nfail;
    if (w)
        gsl_multifit_nlinear_free(w);
    free(kind);
    free(blo);
    free(st.p);
    free(st.pJ);
    free(st.rJ);
    free(st.Jp);
    return status;
}
