/*
 * test_solver -- whole runs with closed-form answers: lumped heat-up, a loop's
 * steady state, a PI controller holding its setpoint, flow reversal, parallel
 * branches splitting the flow, hysteresis switching times, thermostat
 * opening; and the energy balance closing in each.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "vtm/vtm.h"
#include "fixture.h"

#define COOLANT "  coolant: {kind: liquid, rho: \"1040 kg/m^3\", cp: \"3600 J/(kg*K)\"}\n"
#define AIR "  air: {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1006 J/(kg*K)\"}\n"


/* The balance residual must be small against the largest term. */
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
        else
            big = fmax(big, fabs(j));
    }
    if (!(fabs(res) <= rel * big))
        print_error("energy residual %g J against %g J\n", res, big);
    assert_true(fabs(res) <= rel * big);
}

/* C dT/dt = Q - G (T - Ta): T = Ta + Q/G (1 - exp(-t G/C)). */
static void test_lumped_heatup(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: heatup\ncomponents:\n"
              "  block: {type: thermal_mass, C: \"50 kJ/K\", T0: \"20 degC\"}\n"
              "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
              "  heater: {type: heat_source, node: block, Q: \"2 kW\"}\n"
              "  skin: {type: conductor, a: block, b: amb, G: \"40 W/K\"}\n"
              "simulation: {stop: 5000, rtol: 1e-9, atol: 1e-9}\n");
    double tau = 50e3 / 40, dT = 2000.0 / 40;
    for (double t = 500; t <= 5000; t += 500) {
        run_to(&f, t);
        assert_float_equal(var(&f, "block.T"), 293.15 + dT * (1 - exp(-t / tau)), 1e-4);
    }
    assert_float_equal(var(&f, "skin.Q"), 40 * dT * (1 - exp(-5000 / tau)), 1e-3);
    assert_float_equal(var(&f, "amb.Q"), 40 * dT * (1 - exp(-5000 / tau)), 1e-3);
    assert_float_equal(energy(&f, "heater", "heat_in"), 1e7, 1e-3);
    /* stored = C (T - T0); heat out = integral of G (T - Ta) */
    double T = var(&f, "block.T");
    assert_float_equal(energy(&f, "block", "stored"), 50e3 * (T - 293.15), 1e-2);
    assert_balance(&f, 1e-8);
    finish(&f);
}

/* One loop: pump, jacket with heat, hose, radiator to an air stream. */
static void test_loop_steady_state(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: loop\nmedia:\n" COOLANT AIR "components:\n"
              "  tank: {type: volume, medium: coolant, V: \"2 L\", T0: \"25 degC\", reference: true, p0: \"1.5 bar\"}\n"
              "  jacket: {type: volume, medium: coolant, V: \"8 L\", T0: \"25 degC\", heat: \"40 kW\"}\n"
              "  radtop: {type: volume, medium: coolant, V: \"3 L\", T0: \"25 degC\"}\n"
              "  pump: {type: pump, from: tank, to: jacket, speed: \"300 rad/s\", R1: 2.0, R2: 0, R3: 2.0e9, efficiency: 0.5}\n"
              "  hose: {type: resistance, from: jacket, to: radtop, c2: 3.0e9}\n"
              "  air_in: {type: boundary, medium: air, p: \"101625 Pa\", T: \"25 degC\"}\n"
              "  air_out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
              "  radiator: {type: heat_exchanger, hot: {from: radtop, to: tank, c2: 5.0e9},\n"
              "             cold: {from: air_in, to: air_out, c: 75, e: 2}, Gc: \"1000 W/K\"}\n"
              "simulation: {stop: 2000, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 2000);
    double rho = 1040, cp = 3600, q = sqrt(2.0 * 300 * 300 / (2e9 + 3e9 + 5e9));
    double rise = 2.0 * 300 * 300 - 2e9 * q * q, P = rise * q / 0.5;
    double C = rho * q * cp;
    /* all shaft power ends in the coolant: radiator rejects heat + power */
    double Qrad = 40e3 + P, Tr = 298.15 + Qrad / 1000;
    double Tj = Tr - 3e9 * q * q * q / C; /* friction heat of the hose */
    assert_float_equal(var(&f, "pump.m_flow"), rho * q, 1e-5 * rho * q);
    assert_float_equal(var(&f, "pump.power"), P, 1e-4 * P);
    assert_float_equal(var(&f, "radiator.Q"), Qrad, 1e-3);
    assert_float_equal(var(&f, "radtop.T"), Tr, 1e-5);
    assert_float_equal(var(&f, "jacket.T"), Tj, 1e-5);
    assert_float_equal(var(&f, "jacket.p"), 1.5e5 + rise, 1e-3 * rise);
    assert_float_equal(var(&f, "radiator.cold.m_flow"), 2.0, 1e-5);
    assert_float_equal(energy(&f, "pump", "work_in"), P * 2000, 2e-3 * P * 2000);
    assert_balance(&f, 1e-7);
    finish(&f);
}

/* A PI controller drives a heater to hold a mass at its setpoint against a
 * loss: at steady state T = setpoint and Q = G (Ts - Ta) exactly. */
static void test_pi_holds_setpoint(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: pi\ncomponents:\n"
              "  block: {type: thermal_mass, C: \"20 kJ/K\", T0: \"20 degC\"}\n"
              "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
              "  loss: {type: conductor, a: block, b: amb, G: \"25 W/K\"}\n"
              "  ctl: {type: pi, measured: block.T, setpoint: \"60 degC\", kp: 200, ki: 2, limits: [0, 5000], action: direct}\n"
              "  heater: {type: heat_source, node: block, Q: ctl.y}\n"
              "simulation: {stop: 4000, rtol: 1e-8, atol: 1e-8}\n");
    run_to(&f, 4000);
    assert_float_equal(var(&f, "block.T"), 333.15, 1e-4);
    assert_float_equal(var(&f, "ctl.y"), 25 * 40, 1e-2);
    assert_balance(&f, 1e-7);
    finish(&f);
}

/* Anti-windup: the limit is too low to reach the setpoint; the output sits
 * at the limit and the temperature at the limit's steady state. */
static void test_pi_saturates(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: pi_sat\ncomponents:\n"
              "  block: {type: thermal_mass, C: \"20 kJ/K\", T0: \"20 degC\"}\n"
              "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
              "  loss: {type: conductor, a: block, b: amb, G: \"25 W/K\"}\n"
              "  ctl: {type: pi, measured: block.T, setpoint: \"60 degC\", kp: 200, ki: 2, limits: [0, 500]}\n"
              "  heater: {type: heat_source, node: block, Q: ctl.y}\n"
              "simulation: {stop: 8000, rtol: 1e-8, atol: 1e-8}\n");
    run_to(&f, 8000);
    assert_float_equal(var(&f, "ctl.y"), 500, 1e-9);
    assert_float_equal(var(&f, "block.T"), 293.15 + 500.0 / 25, 1e-3);
    /* the default tracking time Tt = kp/ki holds the integral part at the limit:
     * ki e + (y - u)/Tt = 0 with u = kp e + I gives I = y (e = 20 K); u stands the
     * proportional part kp e = 4000 beyond it (a margin no solver noise crosses) */
    assert_float_equal(var(&f, "ctl.e"), 20, 1e-3);
    assert_float_equal(var(&f, "ctl.I"), 500, 1e-3);
    finish(&f);
    /* a short Tt given: I = y - kp e + Tt ki e, u beyond the limit by Tt ki e = 0.4 */
    start(&f, "vtm: 1\nname: pi_sat\ncomponents:\n"
              "  block: {type: thermal_mass, C: \"20 kJ/K\", T0: \"20 degC\"}\n"
              "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
              "  loss: {type: conductor, a: block, b: amb, G: \"25 W/K\"}\n"
              "  ctl: {type: pi, measured: block.T, setpoint: \"60 degC\", kp: 200, ki: 2, limits: [0, 500], Tt: \"0.01 s\"}\n"
              "  heater: {type: heat_source, node: block, Q: ctl.y}\n"
              "simulation: {stop: 8000, rtol: 1e-8, atol: 1e-8}\n");
    run_to(&f, 8000);
    assert_float_equal(var(&f, "ctl.y"), 500, 1e-9);
    double e = var(&f, "ctl.e");
    assert_float_equal(e, 20, 1e-3);
    assert_float_equal(var(&f, "ctl.I"), 500 - 200 * e + 0.01 * 2 * e, 1e-6);
    finish(&f);
}

/* A pump whose speed ramps from +w to -w: the flow reverses, passes zero
 * and settles at minus the forward flow; upwind enthalpy follows. */
static void test_flow_reversal(void **state)
{
    char dir[] = "/tmp/vtm_test_XXXXXX", path[64];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/reversal_speed.csv", dir);
    FILE *csv = fopen(path, "w");
    assert_non_null(csv);
    fprintf(csv, "time,w\n0,300\n100,300\n200,-300\n1000,-300\n");
    fclose(csv);
    fixture f;
    start_in(&f, "vtm: 1\nname: reversal\nmedia:\n" COOLANT "inputs:\n"
              "  drive: {file: reversal_speed.csv, time: {column: time, unit: s}, columns: {w: {column: w, unit: rad/s}}}\n"
              "components:\n"
              "  a: {type: volume, medium: coolant, V: \"2 L\", T0: \"20 degC\", reference: true, p0: \"1.5 bar\"}\n"
              "  b: {type: volume, medium: coolant, V: \"2 L\", T0: \"80 degC\"}\n"
              "  c: {type: volume, medium: coolant, V: \"2 L\", T0: \"50 degC\"}\n"
              "  pump: {type: pump, from: a, to: b, speed: drive.w, R1: 2.0, R2: 0, R3: 2.0e9}\n"
              "  r1: {type: resistance, from: b, to: c, c2: 4.0e9}\n"
              "  r2: {type: resistance, from: c, to: a, c2: 4.0e9}\n"
              "simulation: {stop: 1000, rtol: 1e-8, atol: 1e-8}\n", dir);
    remove(path);
    rmdir(dir);
    double q = sqrt(2.0 * 300 * 300 / (2e9 + 8e9));
    run_to(&f, 100);
    assert_float_equal(var(&f, "r1.m_flow"), 1040 * q, 1e-4 * 1040 * q);
    run_to(&f, 1000);
    assert_float_equal(var(&f, "r1.m_flow"), -1040 * q, 1e-4 * 1040 * q);
    assert_float_equal(var(&f, "pump.m_flow"), -1040 * q, 1e-4 * 1040 * q);
    /* the loop has mixed to one temperature plus the pump work */
    double Ta = var(&f, "a.T"), Tb = var(&f, "b.T");
    assert_true(fabs(Ta - Tb) < 0.05);
    assert_true(Ta > 323.15);
    assert_balance(&f, 1e-6);
    finish(&f);
}

/* Two resistances in parallel take flows in the ratio sqrt(c2b / c2a). */
static void test_parallel_branches(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: parallel\nmedia:\n" COOLANT "components:\n"
              "  inlet: {type: volume, medium: coolant, V: \"1 L\", T0: \"20 degC\", reference: true, p0: \"1 bar\"}\n"
              "  split: {type: volume, medium: coolant, V: \"1 L\", T0: \"20 degC\"}\n"
              "  join: {type: volume, medium: coolant, V: \"1 L\", T0: \"20 degC\"}\n"
              "  pump: {type: pump, from: inlet, to: split, speed: \"250 rad/s\", R1: 2.0, R2: 0, R3: 1.0e9}\n"
              "  a: {type: resistance, from: split, to: join, c2: 4.0e9}\n"
              "  b: {type: resistance, from: split, to: join, c2: 16.0e9}\n"
              "  back: {type: resistance, from: join, to: inlet, c2: 1.0e9}\n"
              "simulation: {stop: 50, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 50);
    /* parallel: q = qa + qb, dp = ca qa^2 = cb qb^2 -> qa = 2 qb, c_eq = ca/(1+1/2)^2 */
    double ceq = 4.0e9 / 2.25, q = sqrt(2.0 * 250 * 250 / (1e9 + ceq + 1e9));
    double ma = var(&f, "a.m_flow"), mb = var(&f, "b.m_flow");
    /* within the zero-flow regularisation's error, (d/q)^2/2 = 1.4e-5 for
     * branch b (d = 1e-5 m^3/s, q = 1.9e-3 m^3/s) */
    assert_float_equal(ma / mb, 2.0, 2 * 2e-5);
    assert_float_equal(ma + mb, 1040 * q, 1e-5 * 1040 * q);
    assert_float_equal(var(&f, "pump.m_flow"), 1040 * q, 1e-5 * 1040 * q);
    finish(&f);
}

/* A heater switched with hysteresis: on below 40 degC, off above 60 degC.
 * Heating: T = Ta + Q/G + (T0 - Ta - Q/G) exp(-t/tau); cooling: exponential
 * decay to Ta. The switching times follow in closed form. */
static void test_hysteresis_times(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: hysteresis\ncomponents:\n"
              "  block: {type: thermal_mass, C: \"10 kJ/K\", T0: \"30 degC\"}\n"
              "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
              "  loss: {type: conductor, a: block, b: amb, G: \"10 W/K\"}\n"
              "  sw: {type: switch, input: block.T, on_above: \"60 degC\", off_below: \"40 degC\", on: 0, off: 1000}\n"
              "  heater: {type: heat_source, node: block, Q: sw.y}\n"
              "simulation: {stop: 5000, rtol: 1e-10, atol: 1e-10}\n");
    double tau = 1000, Ta = 293.15, Tinf = Ta + 100;
    /* heating from 30 degC until 60 degC */
    double t1 = -tau * log((333.15 - Tinf) / (303.15 - Tinf));
    /* cooling from 60 to 40 degC */
    double t2 = t1 + tau * log((333.15 - Ta) / (313.15 - Ta));
    /* heating again from 40 to 60 */
    double t3 = t2 - tau * log((333.15 - Tinf) / (313.15 - Tinf));
    run_to(&f, t1 + 100);
    assert_float_equal(var(&f, "sw.y"), 0, 0);
    assert_float_equal(var(&f, "block.T"), Ta + 40 * exp(-100 / tau), 2e-5);
    run_to(&f, t2 + 50);
    assert_float_equal(var(&f, "sw.y"), 1000, 0);
    assert_float_equal(var(&f, "block.T"), Tinf + (313.15 - Tinf) * exp(-50 / tau), 2e-5);
    run_to(&f, t3 + 10);
    assert_float_equal(var(&f, "sw.y"), 0, 0);
    assert_float_equal(var(&f, "block.T"), Ta + 40 * exp(-10 / tau), 2e-5);
    assert_balance(&f, 1e-7);
    finish(&f);
}

/* A thermostat on a mass heated at a constant rate: x follows a first-order
 * lag of the clamped ramp; before T_open it stays closed. */
static void test_thermostat_opening(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: thermostat\ncomponents:\n"
              "  block: {type: thermal_mass, C: \"10 kJ/K\", T0: \"60 degC\"}\n"
              "  heater: {type: heat_source, node: block, Q: \"100 W\"}\n"
              "  th: {type: thermostat, sensor: block, T_open: \"80 degC\", T_full: \"90 degC\", tau: \"10 s\"}\n"
              "simulation: {stop: 3000, rtol: 1e-10, atol: 1e-10}\n");
    /* T = 333.15 + 0.01 t; s = (T - 353.15)/10 opens at t = 2000 s and is
     * full at 3000 s. For t > 2000: tau x' = r (t - 2000) - x, r = 0.001/s:
     * x = r (u - tau (1 - exp(-u/tau))), u = t - 2000. */
    run_to(&f, 1999);
    assert_float_equal(var(&f, "th.opening"), 0, 1e-9);
    run_to(&f, 2500);
    double u = 500, r = 0.001;
    assert_float_equal(var(&f, "th.opening"), r * (u - 10 * (1 - exp(-u / 10))), 1e-6);
    assert_float_equal(var(&f, "th.closing"), 1 - r * (u - 10 * (1 - exp(-u / 10))), 1e-6);
    finish(&f);
}

/* An input held between samples (interpolation: previous) steps exactly at
 * its sample times: T rises piecewise linearly with the held heat. */
static void test_held_input(void **state)
{
    char dir[] = "/tmp/vtm_test_XXXXXX", path[64];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/q.csv", dir);
    FILE *csv = fopen(path, "w");
    assert_non_null(csv);
    fprintf(csv, "t,Q\n0,100\n10,500\n20,0\n30,300\n");
    fclose(csv);
    fixture f;
    start_in(&f, "vtm: 1\nname: held\n"
                 "inputs:\n  q: {file: q.csv, time: {column: t, unit: s}, columns: {Q: {column: Q, unit: W}}, interpolation: previous}\n"
                 "components:\n  b: {type: thermal_mass, C: \"1 kJ/K\", T0: \"20 degC\", heat: q.Q}\n"
                 "simulation: {stop: 40, rtol: 1e-9, atol: 1e-9}\n", dir);
    remove(path);
    rmdir(dir);
    const double t[] = {5, 10, 15, 20, 25, 30, 35, 40};
    const double T[] = {293.65, 294.15, 296.65, 299.15, 299.15, 299.15, 300.65, 302.15};
    for (int i = 0; i < 8; i++) {
        run_to(&f, t[i]);
        assert_float_equal(var(&f, "b.T"), T[i], 1e-6);
    }
    assert_balance(&f, 1e-7);
    finish(&f);
}

/* A model without unknowns (tables and inputs only) runs: outputs are
 * evaluated at their times. */
static void test_no_state(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: stateless\n"
              "tables:\n  q: {x: {unit: s, values: [0, 10]}, y: {unit: W, values: [100, 200]}}\n"
              "components:\n  l: {type: lookup, table: q, x: time}\n  g: {type: gain, input: l.y, k: 2}\n"
              "simulation: {stop: 10}\n");
    double seen[3] = {0};
    int idx = vtm_sim_var_index(f.sim, "g.y");
    assert_true(idx >= 0);
    run_to(&f, 5);
    assert_float_equal(vtm_sim_time(f.sim), 5, 1e-12);
    seen[0] = vtm_sim_var_value(f.sim, idx);
    assert_float_equal(seen[0], 300, 1e-9);
    run_to(&f, 10);
    assert_float_equal(vtm_sim_var_value(f.sim, idx), 400, 1e-9);
    assert_balance(&f, 1e-12);
    finish(&f);
}

/* A table with `extrapolation: error` fails the run where it is left. */
static void test_extrapolation_error(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: extrap\n"
              "tables:\n  q: {x: {unit: s, values: [0, 50]}, y: {unit: W, values: [100, 200]}, extrapolation: error}\n"
              "components:\n"
              "  block: {type: thermal_mass, C: \"10 kJ/K\", T0: \"20 degC\"}\n"
              "  h: {type: heat_source, node: block, Q: {lookup: q, x: time}}\n"
              "simulation: {stop: 100}\n");
    vtm_status st = vtm_sim_run(f.sim, 100);
    assert_int_equal(st, VTM_ESOLVER);
    assert_non_null(strstr(vtm_errmsg(f.ctx), "table q looked up at x = "));
    assert_non_null(strstr(vtm_errmsg(f.ctx), "component h"));
    double t = vtm_sim_time(f.sim);
    assert_true(t > 49.9 && t <= 50.0 + 1e-9);
    finish(&f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lumped_heatup),     cmocka_unit_test(test_loop_steady_state),
        cmocka_unit_test(test_pi_holds_setpoint), cmocka_unit_test(test_pi_saturates),
        cmocka_unit_test(test_flow_reversal),     cmocka_unit_test(test_parallel_branches),
        cmocka_unit_test(test_hysteresis_times),  cmocka_unit_test(test_thermostat_opening),
        cmocka_unit_test(test_extrapolation_error), cmocka_unit_test(test_held_input),
        cmocka_unit_test(test_no_state),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
