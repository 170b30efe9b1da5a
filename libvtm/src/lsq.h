/*
 * lsq.h -- weighted nonlinear least squares with bounds (lsq.c). Not installed.
 *
 * Minimises  cost(p) = sum_i r_i(p)^2  over n parameters p within per-parameter bounds,
 * where the caller's callback returns the residuals r [m] already weighted (for data,
 * r_i = (sim_i - meas_i) / sigma_i) and, when asked, their Jacobian dr/dp [m][n] (row-major)
 * in the same, original parameters. The trust region (GSL gsl_multifit_nlinear) works on
 * transformed parameters that keep every trial point inside the bounds; the callback never
 * sees them.
 */
#ifndef VTM_LSQ_H
#define VTM_LSQ_H

#include "vtm/vtm.h"

/* The residuals (and, when J is not NULL, the Jacobian) at p. Returns
 *    0   done: r (and J) filled;
 *    > 0 no value here (the model cannot be solved at p): a rejected trial step, the
 *        trust region shrinks; at the start values or for a Jacobian it ends the fit;
 *    < 0 stop the fit now (-VTM_EINTERRUPTED, -VTM_ENOMEM ...): vtm__lsq_solve returns
 *        that status with the best point found so far in the result.
 * A non-finite r_i counts as "no value here"; a non-finite J entry ends the fit. */
typedef int (*vtm__lsq_fn)(void *user, const double *p, double *r, double *J);

typedef enum {
    VTM__LSQ_LM_ACCEL = 0, /* Levenberg-Marquardt with geodesic acceleration (default) */
    VTM__LSQ_LM,           /* plain Levenberg-Marquardt */
    VTM__LSQ_DOGLEG        /* Powell's dogleg */
} vtm__lsq_method;

typedef struct vtm__lsq_opts {
    vtm__lsq_method method;
    int max_iter;              /* 0: 100 */
    double xtol, gtol;         /* GSL's tests on the (transformed) step and gradient;
                                  0: 1e-10 and 1e-10 */
    const char *const *names;  /* [n] parameter names for the texts, or NULL ("p1", ...) */
    /* Called after each accepted step (may be NULL); non-zero stops the fit
     * (VTM_EINTERRUPTED). */
    int (*progress)(void *user, int iter, const double *p, double cost);
    void *progress_user;
} vtm__lsq_opts;

/* A combination of parameters the data cannot separate: moving along `dir`
 * changes the cost (almost) not at all. dir[j] is the relative change of p_j
 * (change / |p_j|; the absolute change when p_j == 0), scaled so that its
 * largest entry is +1; entries below 0.05 are set to 0. */
typedef struct vtm__lsq_weak {
    double sv;                 /* its singular value of the column-scaled Jacobian; for a
                                  pair found through the correlation: NaN */
    double corr;               /* the pair's correlation (NaN: a singular direction) */
    double *dir;               /* [n] */
    char text[512];            /* "skin.G +1, block.C -0.98 (relative changes)" */
} vtm__lsq_weak;

typedef struct vtm__lsq_result {
    int m, n;
    double *p;                 /* [n] the estimates */
    /* Standard errors of p: stderr = sqrt(s2 * C_jj) with C = (J^T J)^-1 at p and
     * s2 = cost / (m - nfree) (the residual variance per degree of freedom), and
     * stderr_sigma = sqrt(C_jj): the standard error when r_i = (y_i - f_i) / sigma_i
     * with sigma_i the true measurement uncertainty (then s2 is about 1 when the model
     * fits; s2 >> 1 says the model or the sigmas are wrong). NaN for a parameter at an
     * active bound (held fixed there); +inf for one the data do not determine at all
     * (zero column or in a null direction of J). stderr is NaN when m == nfree. */
    double *stderr_s, *stderr_sigma;  /* [n] */
    double *corr;              /* [n][n] correlation of the estimates (NaN rows: at a bound
                                  or undetermined) */
    int *at_bound;             /* [n] -1 at its lower bound, +1 at its upper, 0 inside */
    int *weakly;               /* [n] 1: in one of the weak combinations below */
    double cost0, cost;        /* sum r^2 at the start values and at p */
    double s2;                 /* cost / (m - nfree); NaN when m == nfree */
    int nfree;                 /* parameters not at an active bound */
    /* SVD of the Jacobian of the free parameters with its columns scaled to unit norm:
     * singular values, largest first ([nfree]; 0 for a zero column), and their ratio
     * (condition number; inf when singular). A singular value below 0.1 is a combination
     * the data cannot separate: for two parameters it is |correlation| > 0.99. */
    double *sv;
    double cond;
    vtm__lsq_weak *weak;
    int nweak;
    double gn_decrease;        /* what a full Gauss-Newton step from p would take off the
                                  cost (first-order optimality: ~0 at a minimum) */
    int iterations;            /* accepted steps */
    int nfev, njev;            /* callback calls without and with the Jacobian */
    int nfail;                 /* trial points where the callback gave no value */
    int converged;             /* 1: a convergence test held, or GSL made no progress where
                                  a Gauss-Newton step would lower the cost by < max(1e-6,
                                  1e-9 cost) or by < s2/4 (within half a standard error) */
    const char *reason;        /* "small step", "small gradient", "zero residual",
                                  "no progress: at the minimum", "no progress: within half
                                  a standard error ...", "no progress", "iteration limit",
                                  "callback failed", "stopped" (static strings) */
    double *r;                 /* [m] residuals at p */
    double *J;                 /* [m][n] Jacobian at p */
    char msg[512];             /* why vtm__lsq_solve failed */
} vtm__lsq_result;

/* Fit from p0 [n] within lo [n] and hi [n] (NULL: none; -inf/+inf per entry: none on
 * that side). A start on a bound is moved inside by 1e-3 of the range (two bounds) or
 * to lo + 1e-3 |lo| (one; 1e-6 when lo == 0). The transforms: one bound: p = lo + e^t
 * or hi - e^t; two: p = lo + (hi - lo) (1 + sin t) / 2; none: p = t.
 * Returns VTM_OK with res filled (also when the fit did not converge: see
 * res->converged and res->reason); VTM_EINVAL (m < n, n < 1, p0 outside its bounds,
 * lo >= hi, the callback gives no value at p0): res->msg says why; VTM_ENOMEM; or the
 * status a callback asked for (< 0), with res filled at the best point so far.
 * Free res with vtm__lsq_result_free (also after a failure). */
vtm_status vtm__lsq_solve(vtm__lsq_fn fn, void *user, int m, int n, const double *p0,
                          const double *lo, const double *hi, const vtm__lsq_opts *opts,
                          vtm__lsq_result *res);
void vtm__lsq_result_free(vtm__lsq_result *res);

#endif /* VTM_LSQ_H */
