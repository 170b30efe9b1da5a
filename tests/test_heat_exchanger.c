/*
 * test_heat_exchanger -- the ETD heat exchanger at zero, tiny and reversed
 * flow (issue 5): a constant Gc with no or swinging air flow runs to the end;
 * |Q| <= C_min |T_hot,in - T_cold,in| at any flow, continuous through zero;
 * reversed sides take their inlet and give/take heat at their real
 * downstream node with the energy balance closed; Gc tables are looked up by
 * flow magnitude, inline or through a lookup component.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "internal.h"
#include "vtm/vtm.h"

#define CP_COOLANT 3600.0 /* [J/(kg*K)] */
#define CP_AIR 1006.0     /* [J/(kg*K)] */
#define MEDIA                                                                                \
    "media:\n"                                                                               \
    "  coolant: {kind: liquid, rho: \"1040 kg/m^3\", cp: \"3600 J/(kg*K)\"}\n"               \
    "  air: {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1006 J/(kg*K)\"}\n"
/* A coolant loop through the hot side; `speed` is the pump's. */
#define LOOP(speed)                                                                          \
    "  tank: {type: volume, medium: coolant, V: \"2 L\", T0: \"85 degC\", reference: true, "  \
    "p0: \"1.5 bar\"}\n"                                                                     \
    "  jacket: {type: volume, medium: coolant, V: \"8 L\", T0: \"85 degC\", heat: \"10 kW\"}\n" \
    "  radtop: {type: volume, medium: coolant, V: \"3 L\", T0: \"85 degC\"}\n"                \
    "  pump: {type: pump, from: tank, to: jacket, speed: \"" speed "\", R1: 2.0, R2: 0, "     \
    "R3: 2.0e9}\n"                                                                           \
    "  hose: {type: resistance, from: jacket, to: radtop, c2: 3.0e9}\n"

typedef struct fixture {
    vtm_ctx *ctx;
    vtm_model *model;
    vtm_sim *sim;
} fixture;

static void start(fixture *f, const char *text)
{
    f->ctx = vtm_ctx_new();
    assert_non_null(f->ctx);
    vtm_status st = vtm_model_load_string(f->ctx, text, "test.yaml", ".", &f->model);
    if (st)
        print_error("%s\n", vtm_errmsg(f->ctx));
    assert_int_equal(st, VTM_OK);
    st = vtm_sim_new(f->model, &f->sim);
    if (st)
        print_error("%s\n", vtm_errmsg(f->ctx));
    assert_int_equal(st, VTM_OK);
}

static void finish(fixture *f)
{
    vtm_sim_free(f->sim);
    vtm_model_free(f->model);
    vtm_ctx_free(f->ctx);
}

static void run_to(fixture *f, double t)
{
    vtm_status st = vtm_sim_run(f->sim, t);
    if (st)
        print_error("%s\n", vtm_errmsg(f->ctx));
    assert_int_equal(st, VTM_OK);
    assert_float_equal(vtm_sim_time(f->sim), t, 1e-9 * t);
}

static int index_of(fixture *f, const char *name)
{
    int i = vtm_sim_var_index(f->sim, name);
    if (i < 0)
        print_error("%s\n", vtm_errmsg(f->ctx));
    assert_true(i >= 0);
    return i;
}

/* A variable at a state of our choosing (y' as the integrator has it). */
static double var_at(fixture *f, const char *name, const double *y, vtm_dual *grad)
{
    return vtm__var_value(f->sim, index_of(f, name), vtm_sim_time(f->sim), y,
                          vtm__sim_yp(f->sim), grad);
}

static int unknown_of(fixture *f, const char *name)
{
    for (int i = 0; i < f->sim->n; i++)
        if (!strcmp(f->sim->uname[i], name))
            return i;
    fail_msg("no unknown %s", name);
    return -1;
}

/* Tables with a kg/s (or m^3/s) axis from zero are looked up at |m|: the
 * heat exchanger's inline Gc lookup, a lookup component with its axes the
 * other way round and linear extrapolation, and a volume-flow table. An axis
 * reaching below zero stays signed. Before, the hold table gave 0 and the
 * linear one a negative Gc for reversed flows. */
static void test_table_by_flow_magnitude(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: hx_tables\n" MEDIA "tables:\n"
              "  gc: {x: {unit: kg/s, values: [0, 1, 3]}, y: {unit: kg/s, values: [0, 2, 6]},\n"
              "       z: {unit: W/K, values: [[0, 0, 0], [0, 500, 700], [0, 900, 1500]]}}\n"
              "  gc_t: {x: {unit: kg/s, values: [0, 2, 6]}, y: {unit: kg/s, values: [0, 1, 3]},\n"
              "         z: {unit: W/K, values: [[0, 0, 0], [0, 500, 900], [0, 700, 1500]]},\n"
              "         extrapolation: linear}\n"
              "  by_volume: {x: {unit: L/min, values: [0, 100, 400]}, y: {unit: W/K, values: [0, 10, 20]}}\n"
              "  signed: {x: {unit: kg/s, values: [-10, 0, 10]}, y: {unit: W/K, values: [1, 2, 4]}}\n"
              "components:\n" LOOP("300 rad/s")
              "  air_in: {type: boundary, medium: air, p: \"101625 Pa\", T: \"25 degC\"}\n"
              "  air_out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
              "  radiator: {type: heat_exchanger, hot: {from: radtop, to: tank, c2: 5.0e9},\n"
              "             cold: {from: air_in, to: air_out, c: 75, e: 2},\n"
              "             Gc: {lookup: gc, x: radiator.cold.m_flow, y: radiator.hot.m_flow}}\n"
              "  named: {type: lookup, table: gc_t, x: radiator.hot.m_flow, y: \"radiator.cold.m_flow\"}\n"
              "  vol: {type: lookup, table: by_volume, x: hose.V_flow}\n"
              "  sgn: {type: lookup, table: signed, x: radiator.hot.m_flow}\n"
              "simulation: {stop: 10}\n");
    run_to(&f, 1);
    int n = f.sim->n, ih = unknown_of(&f, "radiator.hot.m_flow"),
        ic = unknown_of(&f, "radiator.cold.m_flow"), ihose = unknown_of(&f, "hose.m_flow");
    double *y = malloc(sizeof(double) * n);
    assert_non_null(y);
    memcpy(y, vtm__sim_y(f.sim), sizeof(double) * n);
    const double mh = y[ih], mc = y[ic], mhose = y[ihose];
    assert_true(mh > 1 && mc > 1 && mhose > 1);
    vtm_dual g0, n0, v0, g, nm, v;
    double Gc0 = var_at(&f, "radiator.Gc", y, &g0), N0 = var_at(&f, "named.y", y, &n0);
    double V0 = var_at(&f, "vol.y", y, &v0);
    assert_true(Gc0 > 100 && N0 > 100 && V0 > 1);
    assert_float_equal(Gc0, N0, 1e-9 * Gc0); /* the same table, transposed */
    for (int sh = -1; sh <= 1; sh += 2)
        for (int sc = -1; sc <= 1; sc += 2) {
            y[ih] = sh * mh;
            y[ic] = sc * mc;
            y[ihose] = sh * mhose;
            assert_float_equal(var_at(&f, "radiator.Gc", y, &g), Gc0, 1e-12 * Gc0);
            assert_float_equal(var_at(&f, "named.y", y, &nm), N0, 1e-12 * N0);
            assert_float_equal(var_at(&f, "vol.y", y, &v), V0, 1e-12 * V0);
            /* the gradient is that of z(|m|): its sign follows the flow's */
            for (int k = 0; k < g.n; k++)
                for (int j = 0; j < g0.n; j++)
                    if (g.idx[k] == g0.idx[j] && (g.idx[k] == ih || g.idx[k] == ic))
                        assert_float_equal(g.d[k], (g.idx[k] == ih ? sh : sc) * g0.d[j],
                                           1e-12 * fabs(g0.d[j]));
            assert_int_equal(v.n, v0.n);
            for (int k = 0; k < v.n; k++)
                assert_float_equal(v.d[k], sh * v0.d[k], 1e-12 * fabs(v0.d[k]));
        }
    /* an axis that covers negative flows is looked up as written */
    y[ih] = mh;
    double up = var_at(&f, "sgn.y", y, NULL);
    y[ih] = -mh;
    double down = var_at(&f, "sgn.y", y, NULL);
    assert_float_equal(up, 2 + 2 * mh / 10, 1e-12);
    assert_float_equal(down, 2 - mh / 10, 1e-12);
    free(y);
    finish(&f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_table_by_flow_magnitude),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
