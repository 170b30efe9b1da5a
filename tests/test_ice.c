/*
 * test_ice -- the `engine` type of plugins/ice against hand-computed numbers:
 * a constant operating point (fuel, brake power, heats and exhaust from
 * bilinear maps, fuel used, the energy rows and their balance); a BSFC map
 * in g/kWh with a throttle load; derating at a temperature between table
 * points (linear interpolation), its torque limit, min and product of the
 * coolant and oil limits, and the switch of the limit during a run; the
 * heat-rejection lag against the analytic first-order step response with the
 * held-back heat as the engine's stored energy; the analytic Jacobian
 * against finite differences in every mode; the errors of its setup.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "fixture.h"
#include "jaccheck.h"

#define PI 3.14159265358979323846
#define RPM (2 * PI / 60)
#define LHV 42.55e6 /* [J/kg] the default (seed 002 eq. 2) */

/* Maps shared by the cases: full load 200 N*m at 1000 rpm to 400 N*m at
 * 9000 rpm; fuel bilinear over speed x torque; heat to coolant bilinear over
 * speed x load (dimensionless axis); derating by coolant 1 -> 0.5 over
 * 100..110 degC and by oil 1 -> 0.6 over 120..130 degC. */
#define TABLES                                                                          \
    "tables:\n"                                                                         \
    "  full: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: N*m, values: [200, 400]}}\n" \
    "  fuel:\n"                                                                         \
    "    x: {unit: rpm, values: [1000, 9000]}\n"                                        \
    "    y: {unit: N*m, values: [0, 400]}\n"                                            \
    "    z: {unit: kg/s, values: [[0.001, 0.005], [0.003, 0.015]]}\n"                   \
    "  qc:\n"                                                                           \
    "    x: {unit: rpm, values: [1000, 9000]}\n"                                        \
    "    y: {unit: \"1\", values: [0, 1]}\n"                                            \
    "    z: {unit: kW, values: [[5, 25], [15, 75]]}\n"                                  \
    "  bsfc:\n"                                                                         \
    "    x: {unit: rpm, values: [1000, 9000]}\n"                                        \
    "    y: {unit: N*m, values: [0, 400]}\n"                                            \
    "    z: {unit: g/kWh, values: [[250, 250], [250, 250]]}\n"                          \
    "  dc: {x: {unit: degC, values: [100, 110]}, y: {unit: \"1\", values: [1, 0.5]}}\n"  \
    "  do: {x: {unit: degC, values: [120, 130]}, y: {unit: \"1\", values: [1, 0.6]}}\n" \
    "  fric: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: N*m, values: [20, 100]}}\n" \
    "  idle: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: kg/h, values: [1.8, 7.2]}}\n"

/* z of a bilinear table on the unit square at (u, v) */
static double bilin(double z00, double z01, double z10, double z11, double u, double v)
{
    return (1 - u) * (1 - v) * z00 + (1 - u) * v * z01 + u * (1 - v) * z10 + u * v * z11;
}

static double energy_sum(fixture *f, double *largest)
{
    int n = vtm_sim_energy_count(f->sim);
    double res = NAN;
    *largest = 0;
    for (int i = 0; i < n; i++) {
        const char *c, *k;
        double j;
        vtm_sim_energy_row(f->sim, i, &c, &k, &j);
        if (!strcmp(c, "balance"))
            res = j;
        else if (strcmp(k, "transfer") && fabs(j) > *largest)
            *largest = fabs(j);
    }
    return res;
}

/* 5000 rpm, 200 N*m requested (below the full load of 300 N*m, no derating
 * at 90 degC): every number from the maps by hand. */
static void test_constant_point(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: e\nplugins: [ice]\n" TABLES
              "components:\n"
              "  cool: {type: fixed_temperature, T: \"90 degC\"}\n"
              "  oil: {type: thermal_mass, C: \"100 kJ/K\", T0: \"90 degC\"}\n"
              "  eng: {type: engine, speed: \"5000 rpm\", torque: \"200 N*m\", full_load: full,\n"
              "        fuel_rate: fuel, coolant: cool, coolant_heat: qc, oil: oil,\n"
              "        oil_fraction: 0.05, derate_coolant: dc}\n"
              "simulation: {stop: 10, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 10);
    double w = 5000 * RPM, P = 200 * w;
    double mf = bilin(0.001, 0.005, 0.003, 0.015, 0.5, 0.5); /* 0.006 kg/s */
    double Pf = mf * LHV;
    double Qc = 1e3 * bilin(5, 25, 15, 75, 0.5, 200.0 / 300.0); /* load 2/3 */
    double Qo = 0.05 * Pf, Qex = Pf - P - Qc - Qo;
    assert_float_equal(var(&f, "eng.torque"), 200, 1e-9);
    assert_float_equal(var(&f, "eng.torque_max"), 300, 1e-9);
    assert_float_equal(var(&f, "eng.load"), 2.0 / 3.0, 1e-12);
    assert_float_equal(var(&f, "eng.power"), P, 1e-6);
    assert_float_equal(var(&f, "eng.fuel_rate"), 0.006, 1e-12);
    assert_float_equal(var(&f, "eng.fuel_power"), Pf, 1e-5);
    assert_float_equal(var(&f, "eng.Q_coolant"), Qc, 1e-6);
    assert_float_equal(var(&f, "eng.Q_oil"), Qo, 1e-6);
    assert_float_equal(var(&f, "eng.Q_charge_air"), 0, 0);
    assert_float_equal(var(&f, "eng.Q_exhaust"), Qex, 1e-5);
    assert_float_equal(var(&f, "eng.derate"), 1, 0);
    assert_float_equal(var(&f, "eng.power_lost"), 0, 1e-9);
    assert_float_equal(var(&f, "eng.fuel_used"), 0.06, 1e-9);
    assert_float_equal(var(&f, "oil.T"), 363.15 + Qo * 10 / 1e5, 1e-6);
    /* the energy rows: fuel = work_out + exhaust + heat to the coolant (out
     * through the fixed temperature) + heat stored in the oil */
    assert_float_equal(energy(&f, "eng", "fuel"), Pf * 10, 1e-4);
    assert_float_equal(energy(&f, "eng", "work_out"), P * 10, 1e-4);
    assert_float_equal(energy(&f, "eng", "heat_out"), Qex * 10, 1e-4);
    assert_float_equal(energy(&f, "cool", "heat_out"), Qc * 10, 1e-4);
    assert_float_equal(energy(&f, "oil", "stored"), Qo * 10, 1e-3);
    double big, res = energy_sum(&f, &big);
    assert_float_equal(big, Pf * 10, 1e-4);
    assert_true(fabs(res) < 1e-9 * big);
    finish(&f);
}

/* A BSFC map in g/kWh with a throttle: 0.5 of 300 N*m at 5000 rpm, fuel =
 * 250 g/kWh x P, heat to coolant 30 % of the fuel power. */
static void test_bsfc_throttle(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: e\nplugins: [ice]\n" TABLES
              "components:\n"
              "  cool: {type: fixed_temperature, T: \"90 degC\"}\n"
              "  eng: {type: engine, speed: \"5000 rpm\", throttle: 0.5, full_load: full,\n"
              "        bsfc: bsfc, coolant: cool, coolant_fraction: 0.3, LHV: \"43 MJ/kg\"}\n"
              "simulation: {stop: 100, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 100);
    double P = 150 * 5000 * RPM, mf = 250e-3 / 3.6e6 * P, Pf = 43e6 * mf;
    assert_float_equal(var(&f, "eng.torque"), 150, 1e-9);
    assert_float_equal(var(&f, "eng.load"), 0.5, 1e-12);
    assert_float_equal(var(&f, "eng.fuel_rate"), mf, 1e-12);
    assert_float_equal(var(&f, "eng.Q_coolant"), 0.3 * Pf, 1e-6);
    assert_float_equal(var(&f, "eng.Q_exhaust"), 0.7 * Pf - P, 1e-6);
    assert_float_equal(var(&f, "eng.fuel_used"), 100 * mf, 1e-9);
    /* 250 g/kWh at P is exactly 0.25 kg per kWh of brake work */
    assert_float_equal(var(&f, "eng.fuel_used"), 0.25 * energy(&f, "eng", "work_out") / 3.6e6,
                       1e-7);
    finish(&f);
}

/* Derating at 104 degC coolant, between the table's points 100 and 110 degC:
 * 1 - 0.5 x 0.4 = 0.8 (linear); the request of 280 N*m is cut to 0.8 x 300;
 * with oil at 127.5 degC (0.7) the min is 0.7, the product 0.56. */
static void derate_case(const char *oil, const char *combine, double want_d, double want_T)
{
    char text[4096];
    snprintf(text, sizeof text,
             "vtm: 1\nname: e\nplugins: [ice]\n" TABLES
             "components:\n"
             "  cool: {type: fixed_temperature, T: \"104 degC\"}\n"
             "  oil: {type: fixed_temperature, T: \"%s\"}\n"
             "  eng: {type: engine, speed: \"5000 rpm\", torque: \"280 N*m\", full_load: full,\n"
             "        fuel_rate: fuel, coolant: cool, coolant_heat: qc, oil: oil,\n"
             "        oil_fraction: 0.05, derate_coolant: dc, derate_oil: do,\n"
             "        derate_combine: %s}\n"
             "simulation: {stop: 1}\n",
             oil, combine);
    fixture f;
    start(&f, text);
    run_to(&f, 1);
    assert_float_equal(var(&f, "eng.derate_coolant"), 0.8, 1e-12);
    assert_float_equal(var(&f, "eng.derate"), want_d, 1e-12);
    assert_float_equal(var(&f, "eng.torque"), want_T, 1e-9);
    assert_float_equal(var(&f, "eng.power_lost"), (280 - want_T) * 5000 * RPM, 1e-6);
    finish(&f);
}

static void test_derate_between_points(void **state)
{
    derate_case("90 degC", "min", 0.8, 240);       /* oil cold: coolant rules */
    derate_case("127.5 degC", "min", 0.7, 210);    /* oil's limit is lower */
    derate_case("127.5 degC", "product", 0.56, 168);
}

/* The limit engages during a run: the coolant temperature is driven as
 * 98 degC + 1 K/s t (a fixed temperature), the request is 250 N*m; the limit
 * 300 (1 - 0.05 (t - 2)) takes over where it reaches 250, at t = 2 + 10/3 s
 * (a root, so the step does not straddle the corner). */
static void test_derate_engages(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: e\nplugins: [ice]\n" TABLES
              "components:\n"
              "  ramp: {type: sum, inputs: [time, \"-2 s\"]}\n"
              "  Tc: {type: product, inputs: [ramp.y], k: \"1 K/s\"}\n"
              "  Tabs: {type: sum, inputs: [Tc.y, \"373.15 K\"]}\n"
              "  cool: {type: fixed_temperature, T: Tabs.y}\n"
              "  eng: {type: engine, speed: \"5000 rpm\", torque: \"250 N*m\", full_load: full,\n"
              "        fuel_rate: fuel, coolant: cool, coolant_fraction: 0.3, derate_coolant: dc}\n"
              "simulation: {stop: 10, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 5);
    /* t = 5: 3 K above 100 degC, limit 300 x 0.85 = 255 > 250 */
    assert_float_equal(var(&f, "eng.torque"), 250, 1e-9);
    run_to(&f, 10);
    /* t = 10: 8 K, limit 300 x 0.6 = 180 */
    assert_float_equal(var(&f, "eng.derate"), 0.6, 1e-9);
    assert_float_equal(var(&f, "eng.torque"), 180, 1e-7);
    /* brake work: 250 w until t = 2 + 10/3, then 300 (1 - 0.05 (t - 2)) w */
    double w = 5000 * RPM, t1 = 2 + 10.0 / 3.0;
    double work = 250 * w * t1 + w * (300 * (10 - t1) - 7.5 * (64 - (t1 - 2) * (t1 - 2)));
    assert_float_equal(energy(&f, "eng", "work_out"), work, 1e-6 * work);
    vtm_stats st;
    vtm_sim_stats(f.sim, &st);
    assert_true(st.events >= 1);
    finish(&f);
}

/* The lag: torque 100 -> 200 N*m at t = 5 s (select on time), tau = 2 s.
 * Q_c(t) = Q1 + (Q0 - Q1) exp(-(t - 5)/tau); the held-back heat is the
 * engine's stored energy tau (Q_c(t) - Q_c(0)), and the balance closes. */
static void test_lag_step(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: e\nplugins: [ice]\n" TABLES
              "components:\n"
              "  req: {type: select, condition: time, threshold: \"5 s\", a: \"200 N*m\", b: \"100 N*m\"}\n"
              "  cool: {type: thermal_mass, C: \"50 kJ/K\", T0: \"80 degC\"}\n"
              "  eng: {type: engine, speed: \"5000 rpm\", torque: req.y, full_load: full,\n"
              "        fuel_rate: fuel, coolant: cool, coolant_heat: qc, tau: \"2 s\"}\n"
              "simulation: {stop: 15, rtol: 1e-9, atol: 1e-9}\n");
    double Q0 = 1e3 * bilin(5, 25, 15, 75, 0.5, 100.0 / 300.0);
    double Q1 = 1e3 * bilin(5, 25, 15, 75, 0.5, 200.0 / 300.0);
    run_to(&f, 4.9);
    assert_float_equal(var(&f, "eng.Q_coolant"), Q0, 1e-6);
    double ts[] = {6, 7, 9, 15};
    for (int i = 0; i < 4; i++) {
        run_to(&f, ts[i]);
        double want = Q1 + (Q0 - Q1) * exp(-(ts[i] - 5) / 2);
        assert_float_equal(var(&f, "eng.Q_coolant"), want, 1e-5 * Q1);
    }
    double Qc = var(&f, "eng.Q_coolant");
    assert_float_equal(energy(&f, "eng", "stored"), 2 * (Qc - Q0), 1e-6 * Q1);
    /* heat into the coolant mass: Q0 5 s + the step response's integral */
    double into = Q0 * 5 + Q1 * 10 + (Q0 - Q1) * 2 * (1 - exp(-5.0));
    assert_float_equal(energy(&f, "cool", "stored"), into, 1e-5 * into);
    double big, res = energy_sum(&f, &big);
    assert_true(fabs(res) < 1e-7 * big);
    finish(&f);
}

/* Motored (friction 20 N*m at 1000 rpm to 100 N*m at 9000 rpm: 60 N*m at
 * 5000 rpm): a request of -50 N*m is delivered, -200 N*m is floored at -60,
 * throttle -0.5 is half the motoring torque. Fuel is cut, the absorbed work
 * -P is heat, friction_coolant into the coolant and the rest into the oil;
 * no exhaust; work_out is signed (negative: the engine receives work). */
static void motored_case(const char *load, const char *split, double want_T, double share,
                         double share_oil)
{
    char text[2048];
    snprintf(text, sizeof text,
             "vtm: 1\nname: e\nplugins: [ice]\n" TABLES
             "components:\n"
             "  cool: {type: fixed_temperature, T: \"90 degC\"}\n"
             "  oil: {type: thermal_mass, C: \"100 kJ/K\", T0: \"90 degC\"}\n"
             "  eng: {type: engine, speed: \"5000 rpm\", %s, full_load: full,\n"
             "        fuel_rate: fuel, coolant: cool, coolant_heat: qc, oil: oil,\n"
             "        oil_fraction: 0.05, friction: fric%s}\n"
             "simulation: {stop: 10, rtol: 1e-9, atol: 1e-9}\n",
             load, split);
    fixture f;
    start(&f, text);
    run_to(&f, 10);
    double w = 5000 * RPM, P = want_T * w, Q = -P;
    assert_float_equal(var(&f, "eng.friction_torque"), 60, 1e-9);
    assert_float_equal(var(&f, "eng.motored"), 1, 0);
    assert_float_equal(var(&f, "eng.torque"), want_T, 1e-9);
    assert_float_equal(var(&f, "eng.power"), P, 1e-6);
    assert_float_equal(var(&f, "eng.fuel_rate"), 0, 0);
    assert_float_equal(var(&f, "eng.fuel_used"), 0, 1e-12);
    assert_float_equal(var(&f, "eng.Q_coolant"), share * Q, 1e-6);
    assert_float_equal(var(&f, "eng.Q_oil"), share_oil * Q, 1e-6);
    assert_float_equal(var(&f, "eng.Q_exhaust"), (1 - share - share_oil) * Q, 1e-6);
    assert_float_equal(energy(&f, "eng", "heat_out"), (1 - share - share_oil) * Q * 10, 1e-4);
    assert_float_equal(energy(&f, "eng", "work_out"), P * 10, 1e-4);
    assert_float_equal(energy(&f, "eng", "fuel"), 0, 0);
    assert_float_equal(energy(&f, "cool", "heat_out"), share * Q * 10, 1e-4);
    assert_float_equal(energy(&f, "oil", "stored"), share_oil * Q * 10, 1e-3);
    double big, res = energy_sum(&f, &big);
    assert_true(big > 0.9 * fabs(P) * 10);
    assert_true(fabs(res) < 1e-9 * big);
    finish(&f);
}

static void test_motored(void **state)
{
    motored_case("torque: \"-50 N*m\"", "", -50, 0.5, 0.5);
    motored_case("torque: \"-200 N*m\"", ", friction_coolant: 0.7", -60, 0.7, 0.3);
    motored_case("throttle: -0.5", ", friction_coolant: 0.2", -30, 0.2, 0.8);
    motored_case("torque: \"-50 N*m\"", ", friction_coolant: 0.5, friction_oil: 0.3", -50, 0.5, 0.3);
}

/* fmep 2 bar x 13 L / (4 pi) = 206.9 N*m at any speed; without an oil
 * node the default half of the friction heat goes into the coolant, the
 * other half out with the pumped air (Q_exhaust, heat_out). */
static void test_fmep(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: e\nplugins: [ice]\n" TABLES
              "components:\n"
              "  cool: {type: fixed_temperature, T: \"90 degC\"}\n"
              "  eng: {type: engine, speed: \"1500 rpm\", torque: \"-1000 N*m\", full_load: full,\n"
              "        fuel_rate: fuel, coolant: cool, coolant_fraction: 0.3,\n"
              "        fmep: \"2 bar\", displacement: \"13 L\"}\n"
              "simulation: {stop: 5, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 5);
    double Tf = 2e5 * 0.013 / (4 * PI), P = -Tf * 1500 * RPM;
    assert_float_equal(var(&f, "eng.friction_torque"), Tf, 1e-9);
    assert_float_equal(var(&f, "eng.torque"), -Tf, 1e-9);
    assert_float_equal(var(&f, "eng.Q_coolant"), -0.5 * P, 1e-6);
    assert_float_equal(var(&f, "eng.Q_exhaust"), -0.5 * P, 1e-6);
    assert_float_equal(energy(&f, "cool", "heat_out"), -0.5 * P * 5, 1e-4);
    assert_float_equal(energy(&f, "eng", "heat_out"), -0.5 * P * 5, 1e-4);
    double big, res = energy_sum(&f, &big);
    assert_true(fabs(res) < 1e-9 * big);
    finish(&f);
}

/* A bsfc map gives no fuel at zero torque; idle_fuel 1.8 kg/h at 1000 rpm to
 * 7.2 kg/h at 9000 rpm (4.5 kg/h = 1.25 g/s at 5000 rpm) fuels the heat of
 * the map there. The request ramps 20 -> -40 N*m (t = 0..10 s): the bsfc
 * map (250 g/kWh) would give 4.5 kg/h at 34.4 N*m, so from 20 N*m the engine
 * idles on idle_fuel until the request crosses 0 at t = 10/3 s, then is
 * motored (the request delivered: the friction's 60 N*m is not reached). */
static void test_idle_and_ramp(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: e\nplugins: [ice]\n" TABLES
              "components:\n"
              "  tt: {type: product, inputs: [time], k: \"-6 N*m/s\"}\n"
              "  Treq: {type: sum, inputs: [tt.y, \"20 N*m\"]}\n"
              "  cool: {type: fixed_temperature, T: \"90 degC\"}\n"
              "  eng: {type: engine, speed: \"5000 rpm\", torque: Treq.y, full_load: full,\n"
              "        bsfc: bsfc, coolant: cool, coolant_heat: qc, friction: fric,\n"
              "        idle_fuel: idle}\n"
              "simulation: {stop: 10, rtol: 1e-9, atol: 1e-9}\n");
    double w = 5000 * RPM, mi = 4.5 / 3600;
    run_to(&f, 1); /* T = 14 N*m: bsfc x P = 250/3.6e9 x 14 w = 0.51 g/s < idle */
    assert_float_equal(var(&f, "eng.torque"), 14, 1e-9);
    assert_float_equal(var(&f, "eng.fuel_rate"), mi, 1e-12);
    assert_float_equal(var(&f, "eng.motored"), 0, 0);
    /* load 14/300: Q_c at 5000 rpm = 10 + 40 load kW */
    assert_float_equal(var(&f, "eng.Q_coolant"), 1e3 * (10 + 40 * 14.0 / 300), 1e-6);
    run_to(&f, 10); /* T = -40 N*m */
    assert_float_equal(var(&f, "eng.torque"), -40, 1e-9);
    assert_float_equal(var(&f, "eng.motored"), 1, 0);
    assert_float_equal(var(&f, "eng.Q_coolant"), 0.5 * 40 * w, 1e-6); /* no oil: half */
    assert_float_equal(var(&f, "eng.Q_exhaust"), 0.5 * 40 * w, 1e-6);
    /* fuel: idle until t = 10/3 s, cut after */
    assert_float_equal(var(&f, "eng.fuel_used"), mi * 10.0 / 3.0, 1e-9);
    /* work: T = 20 - 6t from 0 to 10, -100 w J. Not asserted tighter than
     * 1 %: the accounts' quadrature evaluates only the account components
     * (build.c vtm__accounts), so a signal fed by blocks of time (here the
     * ramp) lags by about a step there (-0.49 % at this run's steps). */
    assert_float_equal(energy(&f, "eng", "work_out"), w * (200 - 300), 1e-2 * 100 * w);
    double big, res = energy_sum(&f, &big);
    assert_true(fabs(res) < 1e-7 * big);
    vtm_stats st;
    vtm_sim_stats(f.sim, &st);
    assert_true(st.events >= 1);
    finish(&f);
}

/* The Jacobian (and derived gradients, through the core's checker) against
 * finite differences: torque below and at the limit, the throttle load,
 * min with either limit ruling, the product, lagged heats, volumes and
 * thermal masses as nodes. */
static void jac_case(const char *engine_keys, double t_stop)
{
    char text[4096];
    snprintf(text, sizeof text,
             "vtm: 1\nname: e\nplugins: [ice]\n" TABLES
             "media:\n  coolant: {kind: liquid, rho: \"1040 kg/m^3\", cp: \"3600 J/(kg*K)\"}\n"
             "components:\n"
             "  cool: {type: volume, medium: coolant, V: \"5 L\", T0: \"104 degC\", reference: true}\n"
             "  oil: {type: thermal_mass, C: \"20 kJ/K\", T0: \"127 degC\"}\n"
             "  air: {type: thermal_mass, C: \"5 kJ/K\", T0: \"40 degC\"}\n"
             "  eng: {type: engine, speed: \"6000 rpm\", full_load: full,\n"
             "        coolant: cool, oil: oil, oil_fraction: 0.05,\n"
             "        charge_air: air, charge_air_fraction: 0.02, derate_coolant: dc,\n"
             "        derate_oil: do, %s}\n"
             /* consumers of every derived variable, so their gradients are checked */
             /* (weights, so no derivative cancels to a finite-difference noise) */
             "  gx: {type: gain, input: eng.Q_exhaust, k: 0.5}\n"
             "  go: {type: gain, input: eng.Q_oil, k: 2}\n"
             "  s1: {type: sum, inputs: [eng.power, eng.power_lost, gx.y, eng.fuel_power,\n"
             "       eng.Q_coolant, go.y, eng.Q_charge_air]}\n"
             "  g1: {type: gain, input: s1.y, k: 1e-3}\n"
             "  p1: {type: product, inputs: [eng.derate, eng.load, eng.derate_coolant, eng.derate_oil],\n"
             "       k: \"100 W\"}\n"
             "  p2: {type: product, inputs: [eng.torque, eng.torque_max], k: \"1e-3 W/(N*m)^2\"}\n"
             "  p3: {type: product, inputs: [eng.fuel_rate, eng.speed], k: \"1 kJ/kg*s/rad\"}\n"
             "  s2: {type: sum, inputs: [g1.y, p1.y, p2.y, p3.y]}\n"
             "  h1: {type: heat_source, node: air, Q: s2.y}\n"
             "simulation: {stop: %g}\n",
             engine_keys, t_stop);
    fixture f;
    start(&f, text);
    run_to(&f, t_stop);
    vtm_sim *s = f.sim;
    int n = s->n;
    double *y = malloc(sizeof(double) * n), *yp = malloc(sizeof(double) * n);
    memcpy(y, vtm__sim_y(s), sizeof(double) * n);
    memcpy(yp, vtm__sim_yp(s), sizeof(double) * n);
    assert_int_equal(jaccheck(s, t_stop, y, yp, engine_keys), 0);
    /* a perturbed state: temperatures moved inside the derating bands */
    for (int i = 0; i < n; i++)
        if (strstr(s->uname[i], ".T"))
            y[i] += 0.7;
        else if (strstr(s->uname[i], "Q_"))
            y[i] *= 1.1;
    assert_int_equal(jaccheck(s, t_stop, y, yp, engine_keys), 0);
    free(y);
    free(yp);
    /* the library's check (as vtm check --jacobian): Jacobian in both flow
     * directions and the parameter sensitivities of tau, LHV and the
     * fractions (dF/dp, d(derived)/dp, dy0/dp) against finite differences.
     * rtol 1e-3, not 1e-4: its y' step is 1e-6 |y'| (1e-9 near steady state),
     * so a lag row tau Q' - (Q_map - Q) holding 1e5 W differences by 2e-9
     * and rounds to 2e-4 of tau (a wrong entry is off by O(1)) */
    int mismatches = -1;
    assert_int_equal(vtm_model_check_jacobian(f.model, 1e-3, stdout, &mismatches), VTM_OK);
    assert_int_equal(mismatches, 0);
    finish(&f);
}

static void test_jacobian(void **state)
{
    jac_case("coolant_heat: qc, fuel_rate: fuel, torque: \"100 N*m\"", 1); /* below the limit */
    jac_case("coolant_heat: qc, fuel_rate: fuel, torque: \"290 N*m\"", 1); /* limited, oil rules */
    jac_case("coolant_heat: qc, fuel_rate: fuel, throttle: 0.8", 1);
    jac_case("coolant_heat: qc, fuel_rate: fuel, throttle: 0.8, derate_combine: product", 1);
    jac_case("coolant_heat: qc, fuel_rate: fuel, torque: \"290 N*m\", tau: \"3 s\"", 2);
    jac_case("coolant_heat: qc, bsfc: bsfc, throttle: 0.6, tau: \"1 s\"", 1);
    jac_case("coolant_fraction: 0.2, fuel_rate: fuel, throttle: 0.7", 1);
    jac_case("coolant_fraction: 0.2, bsfc: bsfc, torque: \"150 N*m\", tau: \"2 s\"", 1);
    /* motored: the request, floored at -friction, the throttle share; idle fuel */
    jac_case("coolant_heat: qc, fuel_rate: fuel, torque: \"-40 N*m\", friction: fric", 1);
    jac_case("coolant_heat: qc, fuel_rate: fuel, torque: \"-400 N*m\", friction: fric,"
             " friction_coolant: 0.3, tau: \"2 s\"", 1);
    jac_case("coolant_fraction: 0.2, bsfc: bsfc, throttle: -0.4, fmep: \"1.5 bar\","
             " displacement: \"2 L\"", 1);
    jac_case("coolant_heat: qc, bsfc: bsfc, torque: \"5 N*m\", friction: fric, idle_fuel: idle", 1);
}

static vtm_status build_msg(const char *keys, char *msg, size_t size)
{
    char text[4096];
    snprintf(text, sizeof text,
             "vtm: 1\nname: e\nplugins: [ice]\n" TABLES
             "  watts: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: kW, values: [200, 400]}}\n"
             "components:\n"
             "  cool: {type: fixed_temperature, T: \"90 degC\"}\n"
             "  eng: {type: engine, speed: \"5000 rpm\", coolant: cool, %s}\n"
             "simulation: {stop: 1}\n",
             keys);
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_status st = vtm_model_load_string(ctx, text, "test.yaml", ".", &m);
    if (!st) {
        vtm_sim *s = NULL;
        st = vtm_sim_new(m, &s);
        vtm_sim_free(s);
    }
    snprintf(msg, size, "%s", vtm_errmsg(ctx));
    vtm_model_free(m);
    vtm_ctx_free(ctx);
    return st;
}

static void expect_error(const char *keys, const char *words)
{
    char msg[1024];
    assert_int_equal(build_msg(keys, msg, sizeof msg), VTM_EMODEL);
    if (!strstr(msg, words))
        print_error("message: %s\n", msg);
    assert_non_null(strstr(msg, words));
    assert_non_null(strstr(msg, "test.yaml:"));
}

static void test_errors(void **state)
{
    expect_error("full_load: full, fuel_rate: fuel, coolant_fraction: 0.3", "no load");
    expect_error("torque: 100, throttle: 0.5, full_load: full, fuel_rate: fuel, coolant_fraction: 0.3",
                 "not both");
    expect_error("torque: 100, full_load: watts, fuel_rate: fuel, coolant_fraction: 0.3",
                 "full_load: its values must be a torque");
    expect_error("torque: 100, full_load: full, fuel_rate: qc, coolant_fraction: 0.3",
                 "fuel_rate: its values must be a mass flow");
    expect_error("torque: 100, full_load: full, coolant_fraction: 0.3", "no fuel map");
    expect_error("torque: 100, full_load: full, fuel_rate: fuel, bsfc: bsfc, coolant_fraction: 0.3",
                 "fuel_rate or as bsfc, not both");
    expect_error("torque: 100, full_load: full, fuel_rate: fuel", "no heat to coolant");
    expect_error("torque: 100, full_load: full, fuel_rate: fuel, coolant_fraction: 0.3, oil_fraction: 0.1",
                 "oil_fraction needs the node");
    expect_error("torque: 100, full_load: full, fuel_rate: fuel, coolant_fraction: 0.3, "
                 "derate_coolant: full", "derate_coolant: its x axis must be a temperature");
    expect_error("throttle: 1.5, full_load: full, fuel_rate: fuel, coolant_fraction: 0.3", "throttle");
    expect_error("torque: 100, full_load: full, fuel_rate: fuel, coolant_fraction: 0.3, "
                 "friction: fric, fmep: \"1 bar\", displacement: \"1 L\"", "not both");
    expect_error("torque: 100, full_load: full, fuel_rate: fuel, coolant_fraction: 0.3, "
                 "fmep: \"1 bar\"", "fmep and displacement go together");
    expect_error("torque: 100, full_load: full, fuel_rate: fuel, coolant_fraction: 0.3, "
                 "friction_coolant: 0.5", "friction_coolant needs friction");
    expect_error("torque: 100, full_load: full, fuel_rate: fuel, coolant_fraction: 0.3, "
                 "idle_fuel: qc", "idle_fuel must be a 1-D table");
    expect_error("torque: 100, full_load: full, fuel_rate: fuel, coolant_fraction: 0.3, "
                 "friction: fric, friction_oil: 0.2", "friction_oil needs the oil node");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_constant_point),  cmocka_unit_test(test_bsfc_throttle),
        cmocka_unit_test(test_derate_between_points), cmocka_unit_test(test_derate_engages),
        cmocka_unit_test(test_lag_step),        cmocka_unit_test(test_jacobian),
        cmocka_unit_test(test_errors),          cmocka_unit_test(test_motored),
        cmocka_unit_test(test_fmep),            cmocka_unit_test(test_idle_and_ramp),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
