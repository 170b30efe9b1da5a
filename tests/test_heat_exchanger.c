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
#include "fixture.h"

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

/* The balance residual against the largest heat or work term (not the
 * advected enthalpy, which would make any residual look small). */
static void assert_balance(fixture *f, double rel)
{
    int n = vtm_sim_energy_count(f->sim);
    double big = 0, res = NAN;
    for (int i = 0; i < n; i++) {
        const char *c, *k;
        double j;
        vtm_sim_energy_row(f->sim, i, &c, &k, &j);
        if (!strcmp(c, "balance"))
            res = j;
        else if (!strcmp(k, "heat_in") || !strcmp(k, "heat_out") || !strcmp(k, "work_in") ||
                 !strcmp(k, "transfer"))
            big = fmax(big, fabs(j));
    }
    if (!(fabs(res) <= rel * big))
        print_error("energy residual %g J against %g J\n", res, big);
    assert_true(big > 0);
    assert_true(fabs(res) <= rel * big);
}

/* One side without flow: the air side between two boundaries at the same
 * pressure, or a pump at zero speed. Before, Q = Gc dT = 72 kW went into a
 * node with no flow: the run failed at t = 0 (IDA_CONV_FAIL), or at 37 s
 * with a NaN plenum pressure. */
static void test_constant_gc_no_flow_runs(void **state)
{
    static const char *const cases[][2] = {{"300 rad/s", "101325 Pa"}, {"0 rad/s", "101625 Pa"}};
    for (int k = 0; k < 2; k++) {
        char text[2048];
        snprintf(text, sizeof text,
                 "vtm: 1\nname: hx_still\n" MEDIA "components:\n" LOOP("%s")
                 "  air_in: {type: boundary, medium: air, p: \"%s\", T: \"25 degC\"}\n"
                 "  plenum: {type: volume, medium: air, V: \"0.05 m^3\", p0: \"101325 Pa\", T0: \"25 degC\"}\n"
                 "  air_out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
                 "  radiator: {type: heat_exchanger, hot: {from: radtop, to: tank, c2: 5.0e9},\n"
                 "             cold: {from: air_in, to: plenum, c: 75, e: 2}, Gc: \"1.2 kW/K\"}\n"
                 "  outlet: {type: resistance, from: plenum, to: air_out, c: 20, e: 2}\n"
                 "simulation: {stop: 100, rtol: 1e-8, atol: 1e-8}\n",
                 cases[k][0], cases[k][1]);
        fixture f;
        start(&f, text);
        run_to(&f, 100);
        /* one side still, so no heat: the jacket's 10 kW heats the loop only */
        double still = var(&f, k == 0 ? "radiator.cold.m_flow" : "radiator.hot.m_flow");
        double other = var(&f, k == 0 ? "radiator.hot.m_flow" : "radiator.cold.m_flow");
        assert_true(fabs(still) < 1e-9 && fabs(other) > 1);
        assert_true(fabs(var(&f, "radiator.Q")) < 1e-6);
        assert_float_equal(var(&f, "plenum.T"), 298.15, 1e-6);
        assert_balance(&f, 1e-6);
        finish(&f);
    }
}

/* The air is driven forward, backward, held at zero, and swung by +-2 Pa
 * through zero. Before, the run stalled at 30 s where the flow first
 * crossed zero (IDA_TOO_MUCH_WORK, 50000 steps). */
static void test_constant_gc_flow_through_zero(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: hx_swing\n" MEDIA "tables:\n"
              "  drive: {x: {unit: s, values: [0, 20, 40, 60, 80, 100, 120, 140, 160]},\n"
              "          y: {unit: Pa, values: [101625, 101625, 101025, 101025, 101325, 101325, "
              "101327, 101323, 101625]}}\n"
              "components:\n" LOOP("300 rad/s")
              "  air_in: {type: boundary, medium: air, p: {lookup: drive, x: time}, T: \"25 degC\"}\n"
              "  plenum: {type: volume, medium: air, V: \"0.05 m^3\", p0: \"101325 Pa\", T0: \"25 degC\"}\n"
              "  air_out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
              "  radiator: {type: heat_exchanger, hot: {from: radtop, to: tank, c2: 5.0e9},\n"
              "             cold: {from: air_in, to: plenum, c: 75, e: 2}, Gc: \"1.2 kW/K\"}\n"
              "  outlet: {type: resistance, from: plenum, to: air_out, c: 20, e: 2}\n"
              "simulation: {stop: 160, rtol: 1e-8, atol: 1e-8}\n");
    int crossed = 0;
    double last = 1;
    for (int t = 1; t <= 160; t++) {
        run_to(&f, t);
        double mc = var(&f, "radiator.cold.m_flow"), Q = var(&f, "radiator.Q");
        double dT = fabs(var(&f, "radtop.T") - var(&f, mc >= 0 ? "air_in.T" : "plenum.T"));
        assert_true(fabs(Q) <= CP_AIR * fabs(mc) * dT * (1 + 1e-12) + 1e-9);
        crossed += (mc < 0) != (last < 0);
        last = mc;
    }
    assert_true(crossed >= 3);
    assert_balance(&f, 1e-6);
    finish(&f);
}

/* |Q| <= C_min |dT_in| at tiny flows on either side, Q -> 0 as either flow
 * -> 0 from both sides, and G = Gc exactly where Gc is well below C_min.
 * Before, Q was Gc dT = 3978 W with a hot flow of -7e-11 kg/s. */
static void test_q_bounded_by_c_min(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: hx_bound\n" MEDIA "components:\n" LOOP("300 rad/s")
              "  air_in: {type: boundary, medium: air, p: \"101625 Pa\", T: \"25 degC\"}\n"
              "  air_out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
              "  radiator: {type: heat_exchanger, hot: {from: radtop, to: tank, c2: 5.0e9},\n"
              "             cold: {from: air_in, to: air_out, c: 75, e: 2}, Gc: \"1.2 kW/K\"}\n"
              "simulation: {stop: 10}\n");
    run_to(&f, 1);
    int n = f.sim->n, ih = unknown_of(&f, "radiator.hot.m_flow"),
        ic = unknown_of(&f, "radiator.cold.m_flow");
    double *y = malloc(sizeof(double) * n);
    assert_non_null(y);
    memcpy(y, vtm__sim_y(f.sim), sizeof(double) * n);
    const double mh0 = y[ih], mc0 = y[ic];
    assert_true(mh0 > 1 && mc0 > 1);
    static const double tiny[] = {7e-11, 1e-12, 1e-9, 1e-7, 1e-5, 1e-4, 5e-4, 1e-3, 3e-3, 1e-2, 0.1};
    for (int side = 0; side < 3; side++)
        for (size_t k = 0; k < sizeof tiny / sizeof tiny[0]; k++)
            for (int sg = -1; sg <= 1; sg += 2) {
                double mh = side != 1 ? sg * tiny[k] : mh0, mc = side != 0 ? sg * tiny[k] : mc0;
                y[ih] = mh;
                y[ic] = mc;
                double Q = var_at(&f, "radiator.Q", y, NULL);
                double Th = var_at(&f, mh >= 0 ? "radtop.T" : "tank.T", y, NULL);
                double Tc = var_at(&f, mc >= 0 ? "air_in.T" : "air_out.T", y, NULL);
                double Cmin = fmin(CP_COOLANT * fabs(mh), CP_AIR * fabs(mc));
                if (!(fabs(Q) <= Cmin * fabs(Th - Tc) * (1 + 1e-12)))
                    print_error("hot %g cold %g kg/s: Q %g W, C_min dT %g W\n", mh, mc, Q,
                                Cmin * fabs(Th - Tc));
                assert_true(fabs(Q) <= Cmin * fabs(Th - Tc) * (1 + 1e-12));
                assert_true(Q > 0);
            }
    /* -> 0 as either flow -> 0, like m^2: C1 through zero flow */
    for (int side = 0; side < 2; side++)
        for (int sg = -1; sg <= 1; sg += 2) {
            y[ih] = side == 0 ? sg * 1e-6 : mh0;
            y[ic] = side == 1 ? sg * 1e-6 : mc0;
            double Q6 = var_at(&f, "radiator.Q", y, NULL);
            y[side == 0 ? ih : ic] = sg * 1e-7;
            double Q7 = var_at(&f, "radiator.Q", y, NULL);
            assert_true(Q6 < 1e-3);
            assert_float_equal(Q7 / Q6, 1e-2, 1e-4);
        }
    /* Gc = 1.2 kW/K is used as given where the air side carries twice that */
    y[ih] = mh0;
    y[ic] = 2 * 1200 / CP_AIR;
    assert_float_equal(var_at(&f, "radiator.G", y, NULL), 1200, 1e-9);
    /* and never above it or C_min */
    for (double mc = 0.05; mc < 3; mc += 0.05) {
        y[ic] = mc;
        double G = var_at(&f, "radiator.G", y, NULL);
        assert_true(G <= fmin(1200, CP_AIR * mc) * (1 + 1e-12) && G > 0.97 * fmin(1200, CP_AIR * mc));
    }
    /* a NaN flow gives a NaN Q (not a silent 0 or C_min): the core then names
     * the equation that went non-finite */
    for (int side = 0; side < 2; side++) {
        y[ih] = side == 0 ? NAN : mh0;
        y[ic] = side == 1 ? NAN : mc0;
        assert_true(isnan(var_at(&f, "radiator.Q", y, NULL)));
        assert_true(isnan(var_at(&f, "radiator.G", y, NULL)));
    }
    free(y);
    finish(&f);
}

/* At zero flow on both sides (every run's initial state) G is 0 and flat:
 * a Gc table of one flow has a slope there (here 1100 W/K per kg/s), but
 * the capacities vanish like m^2, so dG/dm = dQ/dm = 0. Before, the smooth
 * minimum of two zeros took Gc's slope and `vtm check --jacobian` found
 * contract 03's d(tank.energy)/d(radiator.cold.m_flow) = 48000 against a
 * finite difference of 0. */
static void test_flat_at_zero_flow(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: hx_flat\n" MEDIA "tables:\n"
              "  gc1: {x: {unit: kg/s, values: [0, 1, 3]}, y: {unit: W/K, values: [0, 1100, 1800]}}\n"
              "components:\n" LOOP("300 rad/s")
              "  air_in: {type: boundary, medium: air, p: \"101625 Pa\", T: \"25 degC\"}\n"
              "  air_out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
              "  radiator: {type: heat_exchanger, hot: {from: radtop, to: tank, c2: 5.0e9},\n"
              "             cold: {from: air_in, to: air_out, c: 75, e: 2},\n"
              "             Gc: {lookup: gc1, x: radiator.cold.m_flow}}\n"
              "simulation: {stop: 10}\n");
    run_to(&f, 1);
    int n = f.sim->n, ih = unknown_of(&f, "radiator.hot.m_flow"),
        ic = unknown_of(&f, "radiator.cold.m_flow");
    double *y = malloc(sizeof(double) * n);
    assert_non_null(y);
    memcpy(y, vtm__sim_y(f.sim), sizeof(double) * n);
    y[ih] = y[ic] = 0;
    vtm_dual gc, g, q;
    var_at(&f, "radiator.Gc", y, &gc);
    assert_float_equal(var_at(&f, "radiator.G", y, &g), 0, 0);
    assert_float_equal(var_at(&f, "radiator.Q", y, &q), 0, 0);
    int slope = 0;
    for (int k = 0; k < gc.n; k++)
        slope += gc.idx[k] == ic && gc.d[k] == 1100;
    assert_int_equal(slope, 1); /* the table does have a slope at zero */
    for (int k = 0; k < g.n; k++)
        assert_float_equal(g.d[k], 0, 0);
    for (int k = 0; k < q.n; k++)
        assert_float_equal(q.d[k], 0, 0);
    free(y);
    /* what `vtm check --jacobian` runs: initial values (all flows 0), the
     * consistent start, forward, reversed and perturbed states */
    int bad = -1;
    assert_int_equal(vtm_model_check_jacobian(f.model, 1e-4, stdout, &bad), VTM_OK);
    assert_int_equal(bad, 0);
    finish(&f);
}

/* Both sides reversed: the hot side's inlet is hot.to (tank) and it gives
 * heat up at hot.from (radtop); the air comes in at cold.to (25 degC) and
 * leaves at cold.from (a boundary at 60 degC, which must receive Q). */
static void test_reversed_sides(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: hx_reversed\n" MEDIA "components:\n" LOOP("-300 rad/s")
              "  warm: {type: boundary, medium: air, p: \"101325 Pa\", T: \"60 degC\"}\n"
              "  cool: {type: boundary, medium: air, p: \"101625 Pa\", T: \"25 degC\"}\n"
              "  radiator: {type: heat_exchanger, hot: {from: radtop, to: tank, c2: 5.0e9},\n"
              "             cold: {from: warm, to: cool, c: 75, e: 2}, Gc: \"1000 W/K\"}\n"
              "simulation: {stop: 1500, rtol: 1e-8, atol: 1e-8}\n");
    run_to(&f, 1500);
    double mh = var(&f, "radiator.hot.m_flow"), mc = var(&f, "radiator.cold.m_flow");
    assert_true(mh < -1 && mc < -1);
    double Q = var(&f, "radiator.Q"), Ttank = var(&f, "tank.T"), Tradtop = var(&f, "radtop.T");
    /* inlets: tank and cool (the C_min limit is far: C_air = 2012 W/K) */
    assert_float_equal(var(&f, "radiator.G"), 1000, 1e-9);
    assert_float_equal(Q, 1000 * (Ttank - 298.15), 1e-9 * Q);
    /* steady: the radiator rejects the jacket's heat plus the pump's work */
    assert_float_equal(Q, 10e3 + var(&f, "pump.power"), 1e-5 * Q);
    /* radtop, the hot side's downstream node, gives up Q (less the friction
     * of the hot side, dp q, which heats it): |m| cp (T_tank - T_radtop) = Q - dp q */
    double q = mh / 1040, friction = var(&f, "radiator.hot.dp") * q;
    assert_true(friction > 0);
    assert_float_equal(fabs(mh) * CP_COOLANT * (Ttank - Tradtop), Q - friction, 1e-5 * Q);
    /* the air's downstream node is `warm`: Q leaves the model there */
    double transfer = energy(&f, "radiator", "transfer");
    assert_true(transfer > 1e6);
    assert_float_equal(energy(&f, "warm", "heat_out"), transfer, 1e-9 * transfer);
    assert_float_equal(energy(&f, "cool", "heat_out"), 0, 1e-9 * transfer);
    assert_balance(&f, 1e-6);
    finish(&f);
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
              "  strict: {x: {unit: kg/s, values: [0, 10]}, y: {unit: W, values: [0, 1]}, extrapolation: error}\n"
              "components:\n" LOOP("300 rad/s")
              "  air_in: {type: boundary, medium: air, p: \"101625 Pa\", T: \"25 degC\"}\n"
              "  air_out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
              "  radiator: {type: heat_exchanger, hot: {from: radtop, to: tank, c2: 5.0e9},\n"
              "             cold: {from: air_in, to: air_out, c: 75, e: 2},\n"
              "             Gc: {lookup: gc, x: radiator.cold.m_flow, y: radiator.hot.m_flow}}\n"
              "  named: {type: lookup, table: gc_t, x: radiator.hot.m_flow, y: \"radiator.cold.m_flow\"}\n"
              "  vol: {type: lookup, table: by_volume, x: hose.V_flow}\n"
              "  sgn: {type: lookup, table: signed, x: radiator.hot.m_flow}\n"
              "  hs: {type: heat_source, node: jacket, Q: {lookup: strict, x: radiator.hot.m_flow}}\n"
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
    /* `extrapolation: error` checks |m| against the grid: a reversed flow
     * inside it passes, one beyond it makes the state invalid */
    double *F = malloc(sizeof(double) * n);
    assert_non_null(F);
    const double *yp = vtm__sim_yp(f.sim);
    assert_int_equal(vtm__residual(f.sim, vtm_sim_time(f.sim), y, yp, F), 0);
    y[ih] = -12;
    assert_int_equal(vtm__residual(f.sim, vtm_sim_time(f.sim), y, yp, F), 1);
    y[ih] = 12;
    assert_int_equal(vtm__residual(f.sim, vtm_sim_time(f.sim), y, yp, F), 1);
    free(F);
    free(y);
    finish(&f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_constant_gc_no_flow_runs),
        cmocka_unit_test(test_constant_gc_flow_through_zero),
        cmocka_unit_test(test_q_bounded_by_c_min),
        cmocka_unit_test(test_flat_at_zero_flow),
        cmocka_unit_test(test_reversed_sides),
        cmocka_unit_test(test_table_by_flow_magnitude),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
