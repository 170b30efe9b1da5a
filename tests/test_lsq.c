/*
 * test_lsq.c -- vtm__lsq_solve (lsq.c): weighted nonlinear least squares with bounds.
 *
 * The model of most cases is exponential decay, y(t) = A exp(-k t), at t = 0..19:
 *   - noise-free data: the fit returns A = 5, k = 0.3 exactly (to 1e-9);
 *   - data with a fixed pseudo-noise: the estimate solves the normal equations
 *     J^T r = 0 (checked here, independently of GSL), and the standard errors and the
 *     correlation are those of the 2x2 (J^T J)^-1 worked out here by hand;
 *   - a bound that excludes the answer is active: k sits on it, A is the best A for
 *     that k (closed form), k's standard error is NaN;
 *   - a callback that gives no value (or NaN) at some trial points still converges.
 * Collinear parameters: y = (a + b) t + c, with a and b named as the combination the
 * data cannot separate (and c not); two nearly equal exponentials, |corr| > 0.99; a
 * parameter seen at 1e-9 of the other, named as one the residuals do not depend on.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "internal.h"
#include "lsq.h"

#define assert_near(got, want, tol)                                                         \
    do {                                                                                    \
        double g_ = (got), w_ = (want), t_ = (tol);                                         \
        if (!(fabs(g_ - w_) <= t_))                                                         \
            fail_msg("%s = %.17g, want %.17g +- %.3g", #got, g_, w_, t_);                   \
    } while (0)

#define NT 20

typedef struct decay {
    double y[NT], sigma;
    int calls, fail_every, nan_every, fail_above_k, abort_at, jac_fail;
    double k_max;
} decay;

static void decay_data(decay *d, double A, double k, double noise)
{
    memset(d, 0, sizeof *d);
    d->sigma = 0.01;
    for (int i = 0; i < NT; i++)
        d->y[i] = A * exp(-k * i) + noise * sin(1.7 * i + 0.3);
}

/* r_i = (A e^{-k t} - y_i) / sigma */
static int decay_fn(void *user, const double *p, double *r, double *J)
{
    decay *d = user;
    d->calls++;
    if (d->abort_at && d->calls == d->abort_at)
        return -VTM_EINTERRUPTED;
    if (!J && d->fail_every && d->calls % d->fail_every == 0)
        return 1;
    if (J && d->jac_fail)
        return 1;
    if (d->fail_above_k && p[1] > d->k_max)
        return 1;
    for (int i = 0; i < NT; i++) {
        double e = exp(-p[1] * i);
        r[i] = (p[0] * e - d->y[i]) / d->sigma;
        if (J) {
            J[i * 2 + 0] = e / d->sigma;
            J[i * 2 + 1] = -p[0] * i * e / d->sigma;
        }
    }
    if (!J && d->nan_every && d->calls % d->nan_every == 0)
        r[3] = NAN;
    return 0;
}

static const char *decay_names[] = {"A", "k"};

static void test_decay_exact(void **state)
{
    decay d;
    decay_data(&d, 5.0, 0.3, 0.0);
    double p0[2] = {1.0, 1.0}, lo[2] = {0, 0}, hi[2] = {INFINITY, INFINITY};
    vtm__lsq_opts o = {.names = decay_names};
    vtm__lsq_result res;
    assert_int_equal(vtm__lsq_solve(decay_fn, &d, NT, 2, p0, lo, hi, &o, &res), VTM_OK);
    assert_true(res.converged);
    assert_near(res.p[0], 5.0, 1e-9);
    assert_near(res.p[1], 0.3, 1e-9);
    assert_true(res.cost < 1e-12);
    assert_true(res.cost0 > 1e3);
    assert_true(res.iterations > 0 && res.iterations < 100);
    assert_int_equal(res.at_bound[0], 0);
    assert_int_equal(res.nweak, 0);
    assert_int_equal(res.nfail, 0);
    vtm__lsq_result_free(&res);
}

/* Against the normal equations and the hand-inverted 2x2 (J^T J). */
static void test_decay_noisy_statistics(void **state)
{
    decay d;
    decay_data(&d, 5.0, 0.3, 0.02);
    double p0[2] = {2.0, 0.1};
    vtm__lsq_result res;
    assert_int_equal(vtm__lsq_solve(decay_fn, &d, NT, 2, p0, NULL, NULL, NULL, &res), VTM_OK);
    assert_true(res.converged);
    double A = res.p[0], k = res.p[1];
    assert_near(A, 5.0, 0.05);
    assert_near(k, 0.3, 0.01);
    /* J^T r = 0 and (J^T J) from the model directly */
    double g0 = 0, g1 = 0, a = 0, b = 0, c = 0, cost = 0;
    for (int i = 0; i < NT; i++) {
        double e = exp(-k * i), r = (A * e - d.y[i]) / d.sigma;
        double j0 = e / d.sigma, j1 = -A * i * e / d.sigma;
        g0 += j0 * r;
        g1 += j1 * r;
        a += j0 * j0;
        b += j0 * j1;
        c += j1 * j1;
        cost += r * r;
    }
    assert_true(fabs(g0) <= 1e-6 * sqrt(a * cost) && fabs(g1) <= 1e-6 * sqrt(c * cost));
    assert_near(res.cost, cost, 1e-9 * cost);
    double det = a * c - b * b;
    double C00 = c / det, C11 = a / det, C01 = -b / det;
    double s2 = cost / (NT - 2);
    assert_near(res.s2, s2, 1e-9 * s2);
    assert_near(res.stderr_sigma[0], sqrt(C00), 1e-6 * sqrt(C00));
    assert_near(res.stderr_sigma[1], sqrt(C11), 1e-6 * sqrt(C11));
    assert_near(res.stderr_s[0], sqrt(s2 * C00), 1e-6 * sqrt(s2 * C00));
    assert_near(res.stderr_s[1], sqrt(s2 * C11), 1e-6 * sqrt(s2 * C11));
    double corr = C01 / sqrt(C00 * C11);
    assert_near(res.corr[1], corr, 1e-6);
    assert_near(res.corr[2], corr, 1e-6);
    assert_near(res.corr[0], 1.0, 1e-12);
    /* the condition number of the unit-column J: sqrt((1 + |cos|) / (1 - |cos|)) */
    double cs = fabs(b) / sqrt(a * c);
    assert_near(res.cond, sqrt((1 + cs) / (1 - cs)), 1e-6 * res.cond);
    assert_true(res.r && res.J);
    assert_near(res.J[1], 0.0, 1e-12);              /* t = 0: dr/dk = 0 */
    vtm__lsq_result_free(&res);
}

/* k in [0, 0.2]: the answer 0.3 is outside; k ends on 0.2, A = sum(y e) / sum(e^2). */
static void test_active_bound(void **state)
{
    decay d;
    decay_data(&d, 5.0, 0.3, 0.0);
    double p0[2] = {1.0, 0.1}, lo[2] = {-INFINITY, 0.0}, hi[2] = {INFINITY, 0.2};
    vtm__lsq_opts o = {.names = decay_names};
    vtm__lsq_result res;
    assert_int_equal(vtm__lsq_solve(decay_fn, &d, NT, 2, p0, lo, hi, &o, &res), VTM_OK);
    assert_true(res.converged);
    assert_near(res.p[1], 0.2, 1e-8);
    assert_int_equal(res.at_bound[1], 1);
    assert_int_equal(res.at_bound[0], 0);
    double ye = 0, ee = 0;
    for (int i = 0; i < NT; i++) {
        double e = exp(-0.2 * i);
        ye += d.y[i] * e;
        ee += e * e;
    }
    assert_near(res.p[0], ye / ee, 1e-6);
    assert_true(isnan(res.stderr_s[1]));
    assert_true(isfinite(res.stderr_s[0]) && res.stderr_s[0] > 0);
    assert_int_equal(res.nfree, 1);
    vtm__lsq_result_free(&res);
}

/* y = a + b t with b > 0 while the data fall (b = -1): b goes to its lower bound 0 (the
 * log map reaches it only in the limit), a to mean(y). */
typedef struct line {
    double y[NT];
} line;
static int line_fn(void *user, const double *p, double *r, double *J)
{
    line *l = user;
    for (int i = 0; i < NT; i++) {
        r[i] = p[0] + p[1] * i - l->y[i];
        if (J) {
            J[i * 2] = 1;
            J[i * 2 + 1] = i;
        }
    }
    return 0;
}
static void test_active_lower_log(void **state)
{
    line l;
    double mean = 0;
    for (int i = 0; i < NT; i++) {
        l.y[i] = 10.0 - i;
        mean += l.y[i] / NT;
    }
    double p0[2] = {0, 1}, lo[2] = {-INFINITY, 0}, hi[2] = {INFINITY, INFINITY};
    vtm__lsq_result res;
    assert_int_equal(vtm__lsq_solve(line_fn, &l, NT, 2, p0, lo, hi, NULL, &res), VTM_OK);
    assert_true(res.converged);
    assert_true(res.p[1] >= 0 && res.p[1] < 1e-6);
    assert_int_equal(res.at_bound[1], -1);
    assert_near(res.p[0], mean, 1e-4);
    vtm__lsq_result_free(&res);
}

/* y = (a + b) t + c: a and b cannot be told apart, c can. */
typedef struct coll {
    double y[NT];
    double k2;   /* 0: (a + b) t + c; else a e^{-t/10} + b e^{-t/k2} + c */
} coll;
static int coll_fn(void *user, const double *p, double *r, double *J)
{
    coll *c = user;
    for (int i = 0; i < NT; i++) {
        double f1 = c->k2 ? exp(-i / 10.0) : i, f2 = c->k2 ? exp(-i / c->k2) : i;
        r[i] = p[0] * f1 + p[1] * f2 + p[2] - c->y[i];
        if (J) {
            J[i * 3] = f1;
            J[i * 3 + 1] = f2;
            J[i * 3 + 2] = 1;
        }
    }
    return 0;
}
static const char *coll_names[] = {"a", "b", "c"};

static void test_collinear(void **state)
{
    coll c = {.k2 = 0};
    for (int i = 0; i < NT; i++)
        c.y[i] = 3.0 * i + 2.0 + 0.01 * sin(2.1 * i);
    double p0[3] = {1, 1, 0};
    vtm__lsq_opts o = {.names = coll_names};
    vtm__lsq_result res;
    assert_int_equal(vtm__lsq_solve(coll_fn, &c, NT, 3, p0, NULL, NULL, &o, &res), VTM_OK);
    assert_near(res.p[0] + res.p[1], 3.0, 1e-3);
    assert_true(res.nweak >= 1);
    assert_true(res.weakly[0] && res.weakly[1] && !res.weakly[2]);
    assert_true(res.weak[0].sv < 1e-10);
    /* the direction: a and b change oppositely by the same amount */
    double da = res.weak[0].dir[0] * fabs(res.p[0]), db = res.weak[0].dir[1] * fabs(res.p[1]);
    assert_near(da + db, 0.0, 1e-6 * fabs(da));
    assert_true(res.weak[0].dir[2] == 0);
    assert_non_null(strstr(res.weak[0].text, "a "));
    assert_non_null(strstr(res.weak[0].text, "b "));
    assert_null(strstr(res.weak[0].text, "c "));
    assert_true(isinf(res.stderr_s[0]) && isinf(res.stderr_s[1]));
    assert_true(isfinite(res.stderr_s[2]));
    assert_true(isinf(res.cond) || res.cond > 1e10);
    vtm__lsq_result_free(&res);
}

/* Two exponentials with time constants 10 s and 10.5 s: determined, but |corr| > 0.99. */
static void test_nearly_collinear(void **state)
{
    coll c = {.k2 = 10.5};
    for (int i = 0; i < NT; i++)
        c.y[i] = 2.0 * exp(-i / 10.0) + 1.0 * exp(-i / 10.5) + 0.5;
    double p0[3] = {1, 1, 0};
    vtm__lsq_opts o = {.names = coll_names};
    vtm__lsq_result res;
    assert_int_equal(vtm__lsq_solve(coll_fn, &c, NT, 3, p0, NULL, NULL, &o, &res), VTM_OK);
    assert_near(res.p[0], 2.0, 1e-6);
    assert_near(res.p[1], 1.0, 1e-6);
    assert_true(fabs(res.corr[0 * 3 + 1]) > 0.99);
    assert_true(res.nweak >= 1);
    assert_true(res.weakly[0] && res.weakly[1]);
    assert_true(isfinite(res.stderr_sigma[0]));
    vtm__lsq_result_free(&res);
}

/* r = a t + 1e-9 b t^2 - y: b is seen at 1e-9 of a (relative): named, stderr inf. */
static int unseen_fn(void *user, const double *p, double *r, double *J)
{
    const double *y = user;
    for (int i = 0; i < NT; i++) {
        r[i] = p[0] * i + 1e-9 * p[1] * i * i - y[i];
        if (J) {
            J[i * 2] = i;
            J[i * 2 + 1] = 1e-9 * i * i;
        }
    }
    return 0;
}
static void test_unseen_parameter(void **state)
{
    double y[NT];
    for (int i = 0; i < NT; i++)
        y[i] = 2.0 * i + 0.01 * sin(1.3 * i);
    double p0[2] = {1, 1};
    const char *names[] = {"a", "b"};
    vtm__lsq_opts o = {.names = names};
    vtm__lsq_result res;
    assert_int_equal(vtm__lsq_solve(unseen_fn, y, NT, 2, p0, NULL, NULL, &o, &res), VTM_OK);
    assert_near(res.p[0], 2.0, 1e-3);
    assert_true(res.weakly[1] && !res.weakly[0]);
    assert_true(isinf(res.stderr_s[1]) && isfinite(res.stderr_s[0]));
    assert_true(res.nweak >= 1);
    assert_string_equal(res.weak[0].text, "b: the residuals do not depend on it");
    vtm__lsq_result_free(&res);
}

/* Every third trial point and every k > 0.45 give no value; every fourth a NaN. */
static void test_failing_callback(void **state)
{
    decay d;
    decay_data(&d, 5.0, 0.3, 0.0);
    d.fail_every = 3;
    d.fail_above_k = 1;
    d.k_max = 0.45;
    double p0[2] = {1.0, 0.05};
    vtm__lsq_result res;
    assert_int_equal(vtm__lsq_solve(decay_fn, &d, NT, 2, p0, NULL, NULL, NULL, &res), VTM_OK);
    assert_true(res.converged);
    assert_true(res.nfail > 0);
    assert_near(res.p[0], 5.0, 1e-8);
    assert_near(res.p[1], 0.3, 1e-8);
    vtm__lsq_result_free(&res);

    decay_data(&d, 5.0, 0.3, 0.0);
    d.nan_every = 4;
    assert_int_equal(vtm__lsq_solve(decay_fn, &d, NT, 2, p0, NULL, NULL, NULL, &res), VTM_OK);
    assert_true(res.converged);
    assert_true(res.nfail > 0);
    assert_near(res.p[1], 0.3, 1e-8);
    vtm__lsq_result_free(&res);
}

static void test_errors(void **state)
{
    decay d;
    decay_data(&d, 5.0, 0.3, 0.0);
    double p0[2] = {1.0, 0.05};
    vtm__lsq_result res;
    /* fewer residuals than parameters */
    assert_int_equal(vtm__lsq_solve(decay_fn, &d, 1, 2, p0, NULL, NULL, NULL, &res), VTM_EINVAL);
    assert_non_null(strstr(res.msg, "1 residuals"));
    vtm__lsq_result_free(&res);
    /* no value at the start */
    d.fail_above_k = 1;
    d.k_max = 0.01;
    assert_int_equal(vtm__lsq_solve(decay_fn, &d, NT, 2, p0, NULL, NULL, NULL, &res), VTM_EINVAL);
    assert_non_null(strstr(res.msg, "start values"));
    vtm__lsq_result_free(&res);
    /* a start outside the bounds, an empty range */
    double lo[2] = {2, 0}, hi[2] = {3, 1};
    assert_int_equal(vtm__lsq_solve(decay_fn, &d, NT, 2, p0, lo, hi, NULL, &res), VTM_EINVAL);
    assert_non_null(strstr(res.msg, "outside its bounds"));
    vtm__lsq_result_free(&res);
    double lo2[2] = {1, 0.05}, hi2[2] = {1, 1};
    assert_int_equal(vtm__lsq_solve(decay_fn, &d, NT, 2, p0, lo2, hi2, NULL, &res), VTM_EINVAL);
    assert_non_null(strstr(res.msg, "no range"));
    vtm__lsq_result_free(&res);
    /* the callback stops the fit */
    decay_data(&d, 5.0, 0.3, 0.0);
    d.abort_at = 5;
    assert_int_equal(vtm__lsq_solve(decay_fn, &d, NT, 2, p0, NULL, NULL, NULL, &res),
                     VTM_EINTERRUPTED);
    assert_string_equal(res.reason, "stopped");
    vtm__lsq_result_free(&res);
    /* the Jacobian fails after the start: the fit ends at the start, no statistics */
    decay_data(&d, 5.0, 0.3, 0.0);
    d.jac_fail = 1;
    assert_int_equal(vtm__lsq_solve(decay_fn, &d, NT, 2, p0, NULL, NULL, NULL, &res), VTM_EINVAL);
    assert_non_null(strstr(res.msg, "Jacobian"));
    vtm__lsq_result_free(&res);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_decay_exact),
        cmocka_unit_test(test_decay_noisy_statistics),
        cmocka_unit_test(test_active_bound),
        cmocka_unit_test(test_active_lower_log),
        cmocka_unit_test(test_collinear),
        cmocka_unit_test(test_nearly_collinear),
        cmocka_unit_test(test_unseen_parameter),
        cmocka_unit_test(test_failing_callback),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
