/*
 * test_tables.c -- vtm__table_eval: 1-D linear and 2-D bilinear lookups,
 * their derivatives, and the three extrapolation modes.
 *
 * The 2-D grid is the tractor fuel cooler of the contract
 * (fuel_cooler_heat_per_etd.csv: heat rejection per entrance temperature
 * difference [kW/K] over outer (air) x inner (fuel) mass flow [kg/s]); the
 * expected values were worked out by hand with exact fractions, the formula
 * beside each. The 1-D table is target_toptank of 04_tables.yaml.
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

#define assert_near(got, want, tol)                                                         \
    do {                                                                                    \
        double g_ = (got), w_ = (want), t_ = (tol);                                         \
        if (!(fabs(g_ - w_) <= t_))                                                         \
            fail_msg("%s = %.17g, want %.17g +- %.3g", #got, g_, w_, t_);                   \
    } while (0)

/* ---- Fixtures ------------------------------------------------------------- */

static double fc_x[] = {0, 1.291, 1.454, 1.600, 1.760};   /* outer flow [kg/s] */
static double fc_y[] = {0, 0.827, 1.034, 1.240, 1.447};   /* inner flow [kg/s] */
static double fc_z[] = {                                    /* [kW/K] */
    0, 0,     0,     0,     0,
    0, 0.559, 0.585, 0.607, 0.628,
    0, 0.593, 0.622, 0.646, 0.670,
    0, 0.622, 0.652, 0.676, 0.700,
    0, 0.654, 0.685, 0.711, 0.737,
};

static vtm_table fuel_cooler(vtm__extrap extrap)
{
    vtm_table t = {0};
    t.dims = 2;
    t.nx = 5;
    t.ny = 5;
    t.x = fc_x;
    t.y = fc_y;
    t.z = fc_z;
    t.extrap = extrap;
    return t;
}

static double tt_x[] = {1000, 1400, 2000, 2100, 2200}; /* engine speed [rpm] */
static double tt_y[] = {98, 104, 99, 98, 97};          /* top tank target [degC] */

static vtm_table toptank(vtm__extrap extrap)
{
    vtm_table t = {0};
    t.dims = 1;
    t.nx = 5;
    t.x = tt_x;
    t.z = tt_y;
    t.extrap = extrap;
    return t;
}

/* Central differences of t at (x, y), steps hx and hy. */
static void fd(const vtm_table *t, double x, double y, double hx, double hy, double *dx,
               double *dy)
{
    *dx = (vtm__table_eval(t, x + hx, y, NULL, NULL) - vtm__table_eval(t, x - hx, y, NULL, NULL)) /
          (2 * hx);
    *dy = (vtm__table_eval(t, x, y + hy, NULL, NULL) - vtm__table_eval(t, x, y - hy, NULL, NULL)) /
          (2 * hy);
}

/* ---- 1-D ---------------------------------------------------------------- */

static void test_1d_inside(void **state)
{
    (void)state;
    vtm_table t = toptank(VTM__EXTRAP_HOLD);
    double d;
    /* 98 + (1200-1000)/400*6 */
    assert_near(vtm__table_eval(&t, 1200, 0, &d, NULL), 101.0, 1e-12);
    assert_near(d, 6.0 / 400, 1e-15);
    /* 104 + (1700-1400)/600*(-5) */
    assert_near(vtm__table_eval(&t, 1700, 0, &d, NULL), 101.5, 1e-12);
    assert_near(d, -5.0 / 600, 1e-15);
    /* the points themselves, exactly */
    for (int i = 0; i < 5; i++)
        assert_true(vtm__table_eval(&t, tt_x[i], 0, NULL, NULL) == tt_y[i]);
    /* on a point the slope is the interval to the right's, the last one's at x_max */
    vtm__table_eval(&t, 1400, 0, &d, NULL);
    assert_near(d, -5.0 / 600, 1e-15);
    vtm__table_eval(&t, 1000, 0, &d, NULL);
    assert_near(d, 6.0 / 400, 1e-15);
    vtm__table_eval(&t, 2200, 0, &d, NULL);
    assert_near(d, -1.0 / 100, 1e-15);
}

static void test_1d_extrapolation(void **state)
{
    (void)state;
    double d;
    vtm_table hold = toptank(VTM__EXTRAP_HOLD);
    assert_true(vtm__table_eval(&hold, 500, 0, &d, NULL) == 98.0);
    assert_true(d == 0.0);
    assert_true(vtm__table_eval(&hold, 2500, 0, &d, NULL) == 97.0);
    assert_true(d == 0.0);

    vtm_table lin = toptank(VTM__EXTRAP_LINEAR);
    /* 98 + (500-1000)*6/400 */
    assert_near(vtm__table_eval(&lin, 500, 0, &d, NULL), 90.5, 1e-12);
    assert_near(d, 6.0 / 400, 1e-15);
    /* 97 + (2500-2200)*(-1/100) */
    assert_near(vtm__table_eval(&lin, 2500, 0, &d, NULL), 94.0, 1e-12);
    assert_near(d, -0.01, 1e-15);

    vtm_table err = toptank(VTM__EXTRAP_ERROR); /* as hold: the caller reports */
    assert_true(vtm__table_eval(&err, -1e9, 0, &d, NULL) == 98.0);
    assert_true(d == 0.0);
    assert_true(vtm__table_eval(&err, 1e9, 0, &d, NULL) == 97.0);
    assert_true(d == 0.0);
}

static void test_1d_single_point(void **state)
{
    (void)state;
    double x = 3.0, y = 42.0, d = -1;
    vtm_table t = {0};
    t.dims = 1;
    t.nx = 1;
    t.x = &x;
    t.z = &y;
    for (int e = VTM__EXTRAP_HOLD; e <= VTM__EXTRAP_ERROR; e++) {
        t.extrap = (vtm__extrap)e;
        assert_true(vtm__table_eval(&t, -10, 0, &d, NULL) == 42.0);
        assert_true(d == 0.0);
        assert_true(vtm__table_eval(&t, 3, 0, &d, NULL) == 42.0);
        assert_true(vtm__table_eval(&t, 10, 0, NULL, NULL) == 42.0);
    }
}

static void test_1d_two_points_and_nan(void **state)
{
    (void)state;
    double x[] = {0, 2}, y[] = {1, 5}, d;
    vtm_table t = {0};
    t.dims = 1;
    t.nx = 2;
    t.x = x;
    t.z = y;
    assert_near(vtm__table_eval(&t, 0.5, 0, &d, NULL), 2.0, 1e-15);
    assert_near(d, 2.0, 1e-15);
    assert_true(isnan(vtm__table_eval(&t, NAN, 0, &d, NULL)));
    assert_true(isnan(d));
}

static void test_1d_derivative_fd(void **state)
{
    (void)state;
    /* away from the points the analytic slope is the central difference */
    const double xs[] = {400, 1111, 1399, 1401, 1999.5, 2050, 2150, 2199, 2400};
    for (int e = VTM__EXTRAP_HOLD; e <= VTM__EXTRAP_LINEAR; e++) {
        vtm_table t = toptank((vtm__extrap)e);
        for (size_t k = 0; k < sizeof xs / sizeof xs[0]; k++) {
            double d, dx, dy;
            vtm__table_eval(&t, xs[k], 0, &d, NULL);
            fd(&t, xs[k], 0, 1e-3, 1e-3, &dx, &dy);
            assert_near(d, dx, 1e-9);
        }
    }
}

/* A long table: the binary search against a linear scan. */
static void test_1d_many_points(void **state)
{
    (void)state;
    enum { N = 1001 };
    static double x[N], y[N];
    for (int i = 0; i < N; i++) {
        x[i] = i * 0.5 + (i % 3) * 0.01; /* uneven spacing */
        y[i] = sin(0.01 * i);
    }
    vtm_table t = {0};
    t.dims = 1;
    t.nx = N;
    t.x = x;
    t.z = y;
    unsigned seed = 12345;
    for (int k = 0; k < 5000; k++) {
        seed = seed * 1103515245u + 12345u;
        double v = x[0] + (x[N - 1] - x[0]) * ((seed >> 8) & 0xffff) / 65535.0;
        int i = 0;
        while (i < N - 2 && x[i + 1] <= v)
            i++;
        double want = y[i] + (v - x[i]) / (x[i + 1] - x[i]) * (y[i + 1] - y[i]);
        double d;
        assert_near(vtm__table_eval(&t, v, 0, &d, NULL), want, 1e-12);
        assert_near(d, (y[i + 1] - y[i]) / (x[i + 1] - x[i]), 1e-12);
    }
}

/* ---- 2-D ------------------------------------------------------------------ */

static void test_2d_inside(void **state)
{
    (void)state;
    vtm_table t = fuel_cooler(VTM__EXTRAP_HOLD);
    double dx, dy;

    /* (1.30, 0.90), cell x 1.291..1.454, y 0.827..1.034:
     * u = 0.009/0.163, v = 0.073/0.207,
     * z = (1-u)(1-v) 0.559 + u(1-v) 0.593 + (1-u)v 0.585 + uv 0.622 */
    assert_near(vtm__table_eval(&t, 1.30, 0.90, &dx, &dy), 0.5701047983165881, 1e-12);
    assert_near(dx, 0.21507957677602915, 1e-10); /* ((1-v) 0.034 + v 0.037)/0.163 */
    assert_near(dy, 0.1264040781245369, 1e-10);  /* ((1-u) 0.026 + u 0.029)/0.207 */

    /* (1.75, 1.40), cell x 1.600..1.760, y 1.240..1.447: u = 0.9375, v = 0.16/0.207 */
    assert_near(vtm__table_eval(&t, 1.75, 1.40, &dx, &dy), 0.7288125, 1e-12);
    assert_near(dx, 0.22841183574879226, 1e-10);
    assert_near(dy, 0.125, 1e-10); /* ((1-u) 0.024 + u 0.026)/0.207 = 0.025875/0.207 */

    /* every grid point gives its value exactly */
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < 5; j++)
            assert_true(vtm__table_eval(&t, fc_x[i], fc_y[j], NULL, NULL) == fc_z[i * 5 + j]);
}

static void test_2d_grid_lines(void **state)
{
    (void)state;
    vtm_table t = fuel_cooler(VTM__EXTRAP_HOLD);
    double dx, dy;
    /* on the node (1.454, 1.034): the cell to the right and above */
    assert_near(vtm__table_eval(&t, 1.454, 1.034, &dx, &dy), 0.622, 1e-15);
    assert_near(dx, (0.652 - 0.622) / (1.600 - 1.454), 1e-12);
    assert_near(dy, (0.646 - 0.622) / (1.240 - 1.034), 1e-12);
    /* at (x_max, y_max): the last cell */
    assert_near(vtm__table_eval(&t, 1.760, 1.447, &dx, &dy), 0.737, 1e-15);
    assert_near(dx, (0.737 - 0.700) / 0.160, 1e-12);
    assert_near(dy, (0.737 - 0.711) / 0.207, 1e-12);
    /* at the origin: the first cell */
    assert_near(vtm__table_eval(&t, 0, 0, &dx, &dy), 0.0, 0);
    assert_near(dx, 0.0, 0);
    assert_near(dy, 0.0, 0);
    vtm__table_eval(&t, 1.291, 0, &dx, &dy);
    assert_near(dy, 0.559 / 0.827, 1e-12); /* u = 0 in the cell x 1.291..1.454 */
}

static void test_2d_hold(void **state)
{
    (void)state;
    vtm_table t = fuel_cooler(VTM__EXTRAP_HOLD);
    double dx, dy;
    /* x beyond 1.76 held there; y = 0.5 inside: z = 0.5/0.827 * 0.654 */
    assert_near(vtm__table_eval(&t, 2.0, 0.5, &dx, &dy), 0.3954050785973398, 1e-12);
    assert_true(dx == 0.0);
    assert_near(dy, 0.654 / 0.827, 1e-12);
    /* both beyond: the corner */
    assert_true(vtm__table_eval(&t, 5, 5, &dx, &dy) == 0.737);
    assert_true(dx == 0.0 && dy == 0.0);
    assert_true(vtm__table_eval(&t, -1, -1, &dx, &dy) == 0.0);
    assert_true(dx == 0.0 && dy == 0.0);
    assert_true(vtm__table_eval(&t, -1, 5, &dx, &dy) == 0.0);
    assert_true(vtm__table_eval(&t, 5, -1, &dx, &dy) == 0.0);
    /* y below 0 at x = 1.30: held at y = 0, where z is 0 along x */
    assert_true(vtm__table_eval(&t, 1.30, -0.5, &dx, &dy) == 0.0);
    assert_true(dy == 0.0);
    /* error mode evaluates as hold */
    vtm_table e = fuel_cooler(VTM__EXTRAP_ERROR);
    double ex, ey;
    const double pts[][2] = {{2.0, 0.5}, {5, 5}, {-1, 0.9}, {1.3, 9}};
    for (size_t k = 0; k < sizeof pts / sizeof pts[0]; k++) {
        double zh = vtm__table_eval(&t, pts[k][0], pts[k][1], &dx, &dy);
        double ze = vtm__table_eval(&e, pts[k][0], pts[k][1], &ex, &ey);
        assert_true(zh == ze && dx == ex && dy == ey);
    }
}

static void test_2d_linear(void **state)
{
    (void)state;
    vtm_table t = fuel_cooler(VTM__EXTRAP_LINEAR);
    double dx, dy;
    /* (2.0, 0.5): last x cell extended, u = 2.5; v = 0.5/0.827 */
    assert_near(vtm__table_eval(&t, 2.0, 0.5, &dx, &dy), 0.4244256348246675, 1e-12);
    assert_near(dx, 0.12091898428053205, 1e-10);
    assert_near(dy, 0.848851269649335, 1e-10);
    /* (1.5, 2.0): y beyond 1.447, last y cell extended */
    assert_near(vtm__table_eval(&t, 1.5, 2.0, &dx, &dy), 0.743567996823506, 1e-12);
    assert_near(dx, 0.2054794520547945, 1e-10);
    assert_near(dy, 0.11594202898550725, 1e-10);
    /* (-0.2, -0.1): both below, first cell extended */
    assert_near(vtm__table_eval(&t, -0.2, -0.1, &dx, &dy), 0.010471527840870243, 1e-12);
    assert_near(dx, -0.05235763920435121, 1e-10);
    assert_near(dy, -0.10471527840870241, 1e-10);
}

static void test_2d_derivative_fd(void **state)
{
    (void)state;
    /* inside cells and outside, never on a grid line */
    const double pts[][2] = {{0.5, 0.4},  {1.3, 0.9},   {1.5, 1.1},   {1.7, 1.3},
                             {1.75, 1.4}, {2.2, 0.9},   {1.4, 2.5},   {-0.3, 1.2},
                             {1.2, -0.2}, {2.5, 2.5},   {-1, -1},     {1.62, 0.05}};
    for (int e = VTM__EXTRAP_HOLD; e <= VTM__EXTRAP_LINEAR; e++) {
        vtm_table t = fuel_cooler((vtm__extrap)e);
        for (size_t k = 0; k < sizeof pts / sizeof pts[0]; k++) {
            double dx, dy, fx, fy;
            vtm__table_eval(&t, pts[k][0], pts[k][1], &dx, &dy);
            fd(&t, pts[k][0], pts[k][1], 1e-6, 1e-6, &fx, &fy);
            assert_near(dx, fx, 1e-7);
            assert_near(dy, fy, 1e-7);
        }
    }
}

static void test_2d_single_row_and_column(void **state)
{
    (void)state;
    /* one x, three y: linear in y only */
    double x1[] = {1.0}, y3[] = {0, 1, 3}, z13[] = {10, 20, 40};
    vtm_table t = {0};
    t.dims = 2;
    t.nx = 1;
    t.ny = 3;
    t.x = x1;
    t.y = y3;
    t.z = z13;
    double dx, dy;
    assert_near(vtm__table_eval(&t, 7.0, 2.0, &dx, &dy), 30.0, 1e-12);
    assert_true(dx == 0.0);
    assert_near(dy, 10.0, 1e-12);
    /* three x, one y */
    double x3[] = {0, 1, 3}, y1[] = {5.0}, z31[] = {10, 20, 40};
    t.nx = 3;
    t.ny = 1;
    t.x = x3;
    t.y = y1;
    t.z = z31;
    assert_near(vtm__table_eval(&t, 0.5, -3.0, &dx, &dy), 15.0, 1e-12);
    assert_near(dx, 10.0, 1e-12);
    assert_true(dy == 0.0);
    /* one point: constant */
    t.nx = 1;
    t.z = z13;
    t.y = y1;
    assert_true(vtm__table_eval(&t, -4, 9, &dx, &dy) == 10.0);
    assert_true(dx == 0.0 && dy == 0.0);
    /* NaN in */
    assert_true(isnan(vtm__table_eval(&t, 0, NAN, &dx, &dy)));
}

static void test_table_free(void **state)
{
    (void)state;
    vtm__table_free(NULL);
    vtm_table *t = calloc(1, sizeof *t);
    assert_non_null(t);
    t->name = malloc(8);
    t->x = malloc(sizeof(double) * 3);
    t->z = malloc(sizeof(double) * 3);
    vtm__table_free(t); /* y NULL: fine; valgrind checks the rest */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_1d_inside),
        cmocka_unit_test(test_1d_extrapolation),
        cmocka_unit_test(test_1d_single_point),
        cmocka_unit_test(test_1d_two_points_and_nan),
        cmocka_unit_test(test_1d_derivative_fd),
        cmocka_unit_test(test_1d_many_points),
        cmocka_unit_test(test_2d_inside),
        cmocka_unit_test(test_2d_grid_lines),
        cmocka_unit_test(test_2d_hold),
        cmocka_unit_test(test_2d_linear),
        cmocka_unit_test(test_2d_derivative_fd),
        cmocka_unit_test(test_2d_single_row_and_column),
        cmocka_unit_test(test_table_free),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
