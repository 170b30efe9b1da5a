/*
 * test_machines -- machines and the physics at zero and reversed flow, with
 * closed-form answers (FORMAT.md version 1.1 "Machines", `flow_source`):
 *
 *   - a fan at zero speed with ram air through it does no work and leaves the
 *     air isenthalpic; a stopped pump is a resistance whose friction heats
 *     the liquid;
 *   - a pump swept from past free delivery, through pumping, to reversed flow
 *     does work only while dp q > 0, and its work_in is the integral of that;
 *   - flow_source: forced volume and mass flows in liquid and gas, its power
 *     closing the energy balance, a zero and a negative setting, and a
 *     pressure drop across it dissipated into the fluid;
 *   - a closed valve passes the leakage flow of its formula;
 *   - a closed gas vessel joined only by heat has its analytic solution.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "vtm/vtm.h"
#include "fixture.h"

#define COOLANT "  coolant: {kind: liquid, rho: \"1040 kg/m^3\", cp: \"3600 J/(kg*K)\"}\n"
#define AIR "  air: {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1006 J/(kg*K)\"}\n"
#define HEAD "vtm: 1\nname: machines\nmedia:\n" COOLANT AIR

static const double rho_l = 1040, cp_l = 3600;          /* coolant */
static const double cp_a = 1006, R_a = 8.314462618 / 0.02897; /* air */


/* c2 |q| q as the resistance law has it: regularised with d = 1e-5 m^3/s
 * (docs/guide.md "Zero flow and reversal"; relative 5e-5 at 1 L/s). */
static double quad_dp(double c2, double q) { return c2 * q * sqrt(q * q + 1e-10); }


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

/* |got - want| <= tol |want| */
static void assert_rel(double got, double want, double tol, const char *what)
{
    if (!(fabs(got - want) <= tol * fabs(want)))
        print_error("%s: %.12g, want %.12g (relative %.3g, allowed %.3g)\n", what, got, want,
                    fabs(got - want) / fabs(want), tol);
    assert_true(fabs(got - want) <= tol * fabs(want));
}

/* Ram air through a fan at zero speed: the fan is a resistance on its own law
 * (dp = -R3 |q| m), does no work, and the gas stays at its inlet temperature
 * (a gas resistance is isenthalpic). Before 1.1 the power was dp q < 0 and
 * cooled the air downstream (by P / (m cp) = 0.08 K here). */
static void test_fan_at_zero_speed(void **state)
{
    fixture f;
    start(&f, HEAD "components:\n"
              "  ram: {type: boundary, medium: air, p: \"101625 Pa\", T: \"20 degC\"}\n"
              "  grille: {type: resistance, from: ram, to: plenum, c: 75, e: 2}\n"
              "  plenum: {type: volume, medium: air, V: \"0.05 m^3\", p0: \"101325 Pa\", T0: \"20 degC\"}\n"
              "  fan: {type: fan, from: plenum, to: under, speed: 0, R1: 0.004, R2: 0, R3: 15, efficiency: 0.4}\n"
              "  under: {type: volume, medium: air, V: \"0.05 m^3\", p0: \"101325 Pa\", T0: \"20 degC\"}\n"
              "  exit: {type: resistance, from: under, to: out, c: 75, e: 2}\n"
              "  out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"20 degC\"}\n"
              "simulation: {stop: 100, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 100);
    double m = var(&f, "fan.m_flow"), rho = var(&f, "plenum.p") / (R_a * var(&f, "plenum.T"));
    assert_true(m > 0.5);
    /* the law of a stopped fan: dp = -R3 |q| m with q at the inlet */
    assert_rel(var(&f, "fan.dp"), -15 * m * m / rho, 1e-6, "fan.dp");
    assert_true(var(&f, "fan.power") == 0.0);
    assert_true(energy(&f, "fan", "work_in") == 0.0);
    assert_true(fabs(var(&f, "under.T") - 293.15) < 1e-6);
    assert_true(fabs(var(&f, "plenum.T") - 293.15) < 1e-6);
    assert_balance(&f, 1e-7);
    finish(&f);
}

/* A stopped pump between two pressures is a resistance (dp = -R3 |q| q) whose
 * friction heats the liquid: the chain is isenthalpic, cp T + p/rho the same at
 * both ends of each element, so the volume after it is warmer than the inlet by
 * (p_in - p_vol) / (rho cp). (With P = dp q < 0 it stayed at the inlet's T.) */
static void test_pump_at_zero_speed(void **state)
{
    fixture f;
    start(&f, HEAD "components:\n"
              "  hi: {type: boundary, medium: coolant, p: \"2 bar\", T: 300}\n"
              "  pump: {type: pump, from: hi, to: vol, speed: 0, R1: 2, R2: 1000, R3: 2.0e9, efficiency: 0.5}\n"
              "  vol: {type: volume, medium: coolant, V: \"1 L\", T0: 300}\n"
              "  pipe: {type: resistance, from: vol, to: lo, c2: 2.0e9}\n"
              "  lo: {type: boundary, medium: coolant, p: \"1 bar\", T: 300}\n"
              "simulation: {stop: 20, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 20);
    /* 1e5 Pa = (2e9 + 2e9) q^2 */
    double q = sqrt(1e5 / 4e9);
    assert_rel(var(&f, "pump.V_flow"), q, 1e-6, "pump.V_flow");
    assert_rel(var(&f, "vol.p"), 1.5e5, 1e-6, "vol.p");
    assert_true(var(&f, "pump.power") == 0.0);
    assert_true(energy(&f, "pump", "work_in") == 0.0);
    assert_rel(var(&f, "vol.T") - 300, 0.5e5 / (rho_l * cp_l), 1e-5, "vol.T rise by friction");
    assert_balance(&f, 1e-7);
    finish(&f);
}

/* A pump at a fixed speed between a fixed inlet pressure and an outlet
 * pressure rising linearly in time: first pushed past its free delivery
 * (dp < 0, q > 0), then pumping (dp q > 0), then driven backwards (dp above
 * the shut-off head R1 w^2, q < 0). P = max(dp q, 0) / efficiency, switched at
 * located roots, and work_in is its integral. */
static double sweep_rise(double t) { return -0.5e5 + 3.5e5 * t / 200; } /* [Pa] */
static double sweep_q(double t)                                          /* [m^3/s] */
{
    double head = 2.0 * 300 * 300 - sweep_rise(t); /* R3 |q| q */
    return copysign(sqrt(fabs(head) / 2.0e9), head);
}

static void test_pump_regimes(void **state)
{
    fixture f;
    start(&f, HEAD "tables:\n"
              "  p_out: {x: {unit: K, values: [300, 302]}, y: {unit: Pa, values: [50000, 400000]}}\n"
              "components:\n"
              "  clock: {type: thermal_mass, C: \"1 kJ/K\", T0: 300, heat: \"10 W\"}\n"
              "  in: {type: boundary, medium: coolant, p: \"1 bar\", T: 300}\n"
              "  pump: {type: pump, from: in, to: out, speed: \"300 rad/s\", R1: 2, R2: 0, R3: 2.0e9, efficiency: 0.8}\n"
              "  out: {type: boundary, medium: coolant, p: {lookup: p_out, x: clock.T}, T: 300}\n"
              "simulation: {stop: 200, rtol: 1e-9, atol: 1e-9}\n");
    const double ts[] = {10, 25, 40, 80, 125, 140, 170, 200};
    for (size_t i = 0; i < sizeof ts / sizeof ts[0]; i++) {
        double t = ts[i], q = sweep_q(t), rise = sweep_rise(t);
        run_to(&f, t);
        assert_rel(var(&f, "pump.dp"), rise, 1e-7, "pump.dp");
        assert_rel(var(&f, "pump.V_flow"), q, 1e-4, "pump.V_flow");
        double P = var(&f, "pump.power");
        if (rise * q > 0)
            assert_rel(P, rise * var(&f, "pump.V_flow") / 0.8, 1e-9, "pump.power pumping");
        else
            assert_true(P == 0.0);
    }
    /* through dp = 0 (t = 28.6 s) and q = 0 (t = 131.4 s) without a mode switch */
    vtm_stats st;
    vtm_sim_stats(f.sim, &st);
    assert_int_equal(st.events, 0);
    /* work_in = integral of max(dp q, 0) / efficiency (Simpson, 20000 panels) */
    double W = 0, n = 20000, h = 200 / n;
    for (int k = 0; k <= n; k++) {
        double t = k * h, P = fmax(sweep_rise(t) * sweep_q(t), 0) / 0.8;
        W += P * (k == 0 || k == n ? 1 : k % 2 ? 4 : 2);
    }
    W *= h / 3;
    /* 8.9e-7 measured (-0.052 J of 58547 J): the accounts are in IDAS's error
     * test (solve.c); without it, with both ends boundaries no state limited
     * the step where P turns on at t = 28.6 s and work_in came out 1.4e-4 high */
    assert_rel(energy(&f, "pump", "work_in"), W, 3e-6, "pump work_in");
    assert_balance(&f, 1e-7);
    finish(&f);
}

/* Machines that sit where their power switches: a fan between two equal
 * pressures runs at its free delivery (dp = 0, m = rho w sqrt(R1 / R3)), a
 * pump dead-ended into a liquid volume at its shut-off head (q = 0, dp =
 * R1 w^2). Their power is 0 to within eps (~1 W) and never negative, and the
 * run is quiet: a mode switched at the roots of dp q followed the Newton noise
 * here (1.09 million events in 100 s). */
static void test_machine_on_its_switch(void **state)
{
    fixture f;
    start(&f, HEAD "components:\n"
              "  a: {type: boundary, medium: air, p: \"101325 Pa\", T: \"20 degC\"}\n"
              "  b: {type: boundary, medium: air, p: \"101325 Pa\", T: \"20 degC\"}\n"
              "  fan: {type: fan, from: a, to: b, speed: \"100 rad/s\", R1: 0.004, R2: 0, R3: 15}\n"
              "  la: {type: boundary, medium: coolant, p: \"1 bar\", T: 300}\n"
              "  pump: {type: pump, from: la, to: dead, speed: \"100 rad/s\", R1: 2, R2: 0, R3: 2.0e9}\n"
              "  dead: {type: volume, medium: coolant, V: \"1 L\", T0: 300}\n"
              "simulation: {stop: 100}\n");
    run_to(&f, 100);
    double rho = 101325 / (R_a * 293.15);
    assert_rel(var(&f, "fan.m_flow"), rho * 100 * sqrt(0.004 / 15), 1e-6, "fan at free delivery");
    assert_true(fabs(var(&f, "pump.m_flow")) < 1e-9);
    assert_rel(var(&f, "dead.p"), 1e5 + 2 * 100 * 100, 1e-9, "pump at shut-off");
    double Pf = var(&f, "fan.power"), Pp = var(&f, "pump.power");
    assert_true(Pf >= 0 && Pf < 0.01 && Pp >= 0 && Pp < 0.01);
    vtm_stats st;
    vtm_sim_stats(f.sim, &st);
    assert_int_equal(st.events, 0);
    assert_true(st.steps < 1000);
    finish(&f);
}

/* The C1 switch (law.c vtm__shaft_power): a pump's outlet pressure climbs
 * slowly through its shut-off head R1 w^2 = 1.2 bar, so the hydraulic power
 * x = dp q passes down through eps = R1 w^2 q_d = 0.2 W to 0 and below. P is
 * exactly x above eps, between 0 and x inside, exactly 0 at and below zero. */
static void test_shaft_power_switch(void **state)
{
    fixture f;
    start(&f, HEAD "tables:\n"
              "  ramp: {x: {unit: K, values: [300, 301]}, y: {unit: Pa, values: [119999, 120001]}}\n"
              "components:\n"
              "  clock: {type: thermal_mass, C: \"1 kJ/K\", T0: 300, heat: \"1 W\"}\n"
              "  hi: {type: boundary, medium: coolant, p: \"1 bar\", T: 300}\n"
              "  lo: {type: boundary, medium: coolant, p: {lookup: ramp, x: clock.T}, T: 300}\n"
              "  pump: {type: pump, from: hi, to: lo, speed: \"100 rad/s\", R1: 2, R2: 0, R3: 2.0e9}\n"
              "simulation: {stop: 1000, rtol: 1e-10, atol: 1e-12}\n");
    const double eps = 2.0 * 100 * 100 * 1e-5;
    int above = 0, inside = 0, below = 0;
    for (double t = 5; t <= 1000; t += 5) {
        run_to(&f, t);
        double x = var(&f, "pump.dp") * var(&f, "pump.V_flow"), P = var(&f, "pump.power");
        if (x >= eps) {
            assert_rel(P, x, 1e-12, "pump.power above eps");
            above++;
        } else if (x > 0) {
            assert_true(P > 0 && P < x);
            inside++;
        } else {
            assert_true(P == 0.0);
            below++;
        }
    }
    assert_true(above > 0 && inside > 0 && below > 0);
    finish(&f);
}

/* flow_source V_flow in a closed liquid loop with a resistance: m = rho V,
 * dp = c2 V^2, P = dp V / efficiency; the loop is adiabatic, so everything
 * the source puts in is stored. A negative setting reverses the flow and the
 * source still pumps; a zero setting moves nothing and does no work. */
static const char *loop_model(const char *setting)
{
    static char text[2048];
    snprintf(text, sizeof text,
             HEAD "components:\n"
             "  tank: {type: volume, medium: coolant, V: \"2 L\", T0: 300, reference: true, p0: \"1.5 bar\"}\n"
             "  src: {type: flow_source, from: tank, to: jacket, %s, efficiency: 0.5}\n"
             "  jacket: {type: volume, medium: coolant, V: \"8 L\", T0: 300}\n"
             "  hose: {type: resistance, from: jacket, to: tank, c2: 3.0e9}\n"
             "simulation: {stop: 100, rtol: 1e-9, atol: 1e-9}\n",
             setting);
    return text;
}

static void check_loop(const char *setting, double V)
{
    fixture f;
    start(&f, loop_model(setting));
    run_to(&f, 100);
    double dp = quad_dp(3.0e9, V), P = dp * V / 0.5;
    if (V == 0) {
        assert_true(var(&f, "src.m_flow") == 0.0);
        assert_true(fabs(var(&f, "src.dp")) < 1e-6);
    } else {
        assert_rel(var(&f, "src.m_flow"), rho_l * V, 1e-9, "src.m_flow");
        assert_rel(var(&f, "src.V_flow"), V, 1e-9, "src.V_flow");
        assert_rel(var(&f, "src.dp"), dp, 1e-6, "src.dp");
        assert_rel(var(&f, "src.power"), P, 1e-6, "src.power");
        assert_rel(energy(&f, "src", "work_in"), P * 100, 1e-6, "src work_in");
        /* all of it heats the loop: stored = rho V_total cp dT */
        assert_rel(energy(&f, "tank", "stored") + energy(&f, "jacket", "stored"), P * 100, 1e-5,
                   "stored");
        double T_mean = (2 * var(&f, "tank.T") + 8 * var(&f, "jacket.T")) / 10;
        assert_rel(T_mean - 300, P * 100 / (rho_l * 10e-3 * cp_l), 1e-5, "loop warming");
    }
    if (V == 0) {
        assert_true(var(&f, "src.power") == 0.0);
        assert_true(energy(&f, "src", "work_in") == 0.0);
    }
    assert_balance(&f, 1e-7);
    finish(&f);
}

static void test_flow_source_loop(void **state) { check_loop("V_flow: \"1 L/s\"", 1e-3); }
static void test_flow_source_reversed(void **state) { check_loop("V_flow: \"-1 L/s\"", -1e-3); }
static void test_flow_source_zero(void **state) { check_loop("V_flow: 0", 0); }
static void test_flow_source_mass(void **state) { check_loop("m_flow: \"1.04 kg/s\"", 1e-3); }

/* A flow_source the network pushes through (p_to < p_from): no work, and the
 * pressure drop heats the liquid downstream: T = T_in + (p_in - p_vol)/(rho cp). */
static void test_flow_source_driven(void **state)
{
    fixture f;
    start(&f, HEAD "components:\n"
              "  hi: {type: boundary, medium: coolant, p: \"2 bar\", T: 300}\n"
              "  src: {type: flow_source, from: hi, to: vol, m_flow: \"1.04 kg/s\"}\n"
              "  vol: {type: volume, medium: coolant, V: \"1 L\", T0: 300}\n"
              "  pipe: {type: resistance, from: vol, to: lo, c2: 1.0e10}\n"
              "  lo: {type: boundary, medium: coolant, p: \"1 bar\", T: 300}\n"
              "simulation: {stop: 20, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 20);
    double p_vol = 1e5 + quad_dp(1.0e10, 1e-3);
    assert_rel(var(&f, "vol.p"), p_vol, 1e-7, "vol.p");
    assert_rel(var(&f, "src.dp"), p_vol - 2e5, 1e-7, "src.dp");
    assert_true(var(&f, "src.power") == 0.0);
    assert_true(energy(&f, "src", "work_in") == 0.0);
    assert_rel(var(&f, "vol.T") - 300, (2e5 - p_vol) / (rho_l * cp_l), 1e-5, "vol.T rise by the drop");
    assert_balance(&f, 1e-7);
    finish(&f);
}

/* A gas flow_source blowing into a box vented by a resistance: m = rho_in V at
 * the inlet's density, P = dp V / efficiency, and the box (the vent is
 * isenthalpic) is warmer than the inlet by P / (m cp). */
static void test_flow_source_gas(void **state)
{
    fixture f;
    start(&f, HEAD "components:\n"
              "  amb: {type: boundary, medium: air, p: \"101325 Pa\", T: \"20 degC\"}\n"
              "  src: {type: flow_source, from: amb, to: box, V_flow: \"0.1 m^3/s\", efficiency: 0.5}\n"
              "  box: {type: volume, medium: air, V: \"0.02 m^3\", p0: \"101325 Pa\", T0: \"20 degC\"}\n"
              "  vent: {type: resistance, from: box, to: out, c2: 1.0e4}\n"
              "  out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"20 degC\"}\n"
              "simulation: {stop: 30, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 30);
    double rho_in = 101325 / (R_a * 293.15), m = rho_in * 0.1;
    double rho_box = var(&f, "box.p") / (R_a * var(&f, "box.T"));
    assert_rel(var(&f, "src.m_flow"), m, 1e-9, "src.m_flow");
    assert_rel(var(&f, "src.V_flow"), 0.1, 1e-9, "src.V_flow");
    assert_rel(var(&f, "src.dp"), 1.0e4 * pow(m / rho_box, 2), 1e-6, "src.dp");
    double P = var(&f, "src.dp") * 0.1 / 0.5;
    assert_true(P > 10);
    assert_rel(var(&f, "src.power"), P, 1e-9, "src.power");
    assert_rel(var(&f, "box.T") - 293.15, P / (m * cp_a), 1e-5, "box.T");
    assert_rel(energy(&f, "src", "work_in"), P * 30, 1e-3, "src work_in");
    assert_balance(&f, 1e-7);
    finish(&f);
}

/* A gas flow_source whose mass-flow setting passes through zero (a table of
 * time: 1 kg/s, 0, -1 kg/s, 1e-7 kg/s, 0, 2 kg/s) round a closed loop of two
 * volumes and a resistance, at rtol = atol 1e-3 .. 1e-9. With the shaft power
 * switched as a mode at the roots of dp times the setting, the root sat within
 * the Newton noise where the setting neared zero: IDA_CONV_FAIL at 35 s
 * (1e-3), an error-test failure there (1e-5), an event storm at 45 s (1e-7).
 * The run must finish, keep the loop's mass (a closed gas system), close the
 * energy balance, and never report negative shaft power. */
static void test_flow_source_through_zero(void **state)
{
    static const char *tols[] = {"1e-5", "1e-7", "1e-3", "1e-4", "1e-9"};
    for (size_t k = 0; k < sizeof tols / sizeof tols[0]; k++) {
        char text[2048];
        snprintf(text, sizeof text,
                 HEAD "tables:\n"
                 "  mc: {x: {unit: s, values: [0, 15, 25, 35, 45, 50]},\n"
                 "       y: {unit: kg/s, values: [1, 0, -1, 1e-7, 0, 2]}}\n"
                 "components:\n"
                 "  pa: {type: volume, medium: air, V: \"0.01 m^3\", T0: \"20 degC\", p0: \"1 bar\"}\n"
                 "  pb: {type: volume, medium: air, V: \"0.01 m^3\", T0: \"40 degC\", p0: \"1 bar\"}\n"
                 "  fc: {type: flow_source, from: pb, to: pa, m_flow: {lookup: mc, x: time}}\n"
                 "  r: {type: resistance, from: pa, to: pb, c: 75, e: 2}\n"
                 "simulation: {stop: 50, rtol: %s, atol: %s}\n",
                 tols[k], tols[k]);
        fixture f;
        start(&f, text);
        double m0 = var(&f, "pa.m") + var(&f, "pb.m");
        for (double t = 0.5; t <= 50; t += 0.5) {
            vtm_status st = vtm_sim_run(f.sim, t);
            if (st)
                print_error("rtol %s: %s\n", tols[k], vtm_errmsg(f.ctx));
            assert_int_equal(st, VTM_OK);
            assert_true(var(&f, "fc.power") >= 0);
        }
        double rtol = atof(tols[k]);
        assert_rel(var(&f, "pa.m") + var(&f, "pb.m"), m0, 10 * rtol, "loop mass");
        assert_true(energy(&f, "fc", "work_in") > 0);
        assert_balance(&f, fmax(10 * rtol, 1e-7)); /* the accounts: absolute 1 J */
        finish(&f);
    }
}

/* A flow_source that forces 1 kg/s round a closed gas loop from rest (equal
 * pressures, so the resistance's flow starts at 0 on the flat part of its
 * regularised law and its pressure drop builds up in ~1e-5 s). At rtol = atol
 * 1e-3 the corrector failed at every step size IDAS tries by default (ten
 * failures, h down to 2.5e-11 s from ~2.5e-5 s), just short of the steps that
 * converge: the restart at the same instant also allows 30 failures. At the
 * steady state the resistance carries the forced flow and the loop keeps its
 * mass. */
static void test_gas_loop_from_rest(void **state)
{
    static const char *tols[] = {"1e-3", "1e-6", "1e-9"};
    for (size_t k = 0; k < sizeof tols / sizeof tols[0]; k++) {
        char text[2048];
        snprintf(text, sizeof text,
                 HEAD "components:\n"
                 "  pa: {type: volume, medium: air, V: \"0.01 m^3\", T0: \"20 degC\", p0: \"1 bar\"}\n"
                 "  pb: {type: volume, medium: air, V: \"0.01 m^3\", T0: \"40 degC\", p0: \"1 bar\"}\n"
                 "  fc: {type: flow_source, from: pb, to: pa, m_flow: 1}\n"
                 "  r: {type: resistance, from: pa, to: pb, c: 75, e: 2}\n"
                 "simulation: {stop: 10, rtol: %s, atol: %s}\n",
                 tols[k], tols[k]);
        fixture f;
        start(&f, text);
        double m0 = var(&f, "pa.m") + var(&f, "pb.m"), rtol = atof(tols[k]);
        vtm_status st = vtm_sim_run(f.sim, 10);
        if (st)
            print_error("rtol %s: %s\n", tols[k], vtm_errmsg(f.ctx));
        assert_int_equal(st, VTM_OK);
        /* the loop warms (the source's work), so the pressures still drift */
        assert_rel(var(&f, "r.m_flow"), 1, fmax(10 * rtol, 1e-6), "resistance carries the forced flow");
        assert_rel(var(&f, "pa.m") + var(&f, "pb.m"), m0, 10 * rtol, "loop mass");
        assert_balance(&f, fmax(10 * rtol, 1e-7));
        finish(&f);
    }
}

/* A closed valve between two fixed pressures passes the flow its formula
 * gives: dp = c2 q^2 / a^2 with a = leakage, q = a sqrt(dp / c2). With the
 * zero-flow regularisation width fixed at 1e-5 m^3/s it passed 28 times less
 * here. Open valves obey the same formula with a = opening. */
static void test_valve_leakage(void **state)
{
    fixture f;
    start(&f, HEAD "components:\n"
              "  hi: {type: boundary, medium: coolant, p: \"2 bar\", T: 300}\n"
              "  lo: {type: boundary, medium: coolant, p: \"1 bar\", T: 300}\n"
              "  shut: {type: valve, from: hi, to: lo, c2: 8.0e9, opening: 0}\n"
              "  shut3: {type: valve, from: hi, to: lo, c2: 8.0e9, opening: 0, leakage: 1e-3}\n"
              "  back: {type: valve, from: lo, to: hi, c2: 8.0e9, opening: 0}\n"
              "  part: {type: valve, from: hi, to: lo, c2: 8.0e9, opening: 0.003}\n"
              "  half: {type: valve, from: hi, to: lo, c2: 8.0e9, opening: 0.5}\n"
              "simulation: {stop: 1, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 1);
    double full = sqrt(1e5 / 8.0e9); /* [m^3/s] at a = 1 */
    assert_rel(var(&f, "shut.m_flow"), rho_l * 1e-4 * full, 1e-4, "closed valve leakage");
    assert_rel(var(&f, "shut3.m_flow"), rho_l * 1e-3 * full, 1e-4, "closed valve, leakage 1e-3");
    assert_rel(var(&f, "back.m_flow"), -rho_l * 1e-4 * full, 1e-4, "closed valve, reversed");
    assert_rel(var(&f, "part.m_flow"), rho_l * 0.003 * full, 1e-4, "valve at 0.3 %");
    assert_rel(var(&f, "half.m_flow"), rho_l * 0.5 * full, 1e-4, "valve half open");
    finish(&f);
}

/* A closed gas vessel, joined to a thermal mass only by a conductor: constant
 * volume and mass, so p/T stays constant, and the two temperatures relax to
 * (Cg T0 + C Tb0)/(Cg + C) with time constant 1/(G (1/Cg + 1/C)), Cg = m cv,
 * cv = cp - R/M. */
static void test_closed_gas_vessel(void **state)
{
    fixture f;
    start(&f, HEAD "components:\n"
              "  vessel: {type: volume, medium: air, V: \"10 L\", p0: \"2 bar\", T0: 400}\n"
              "  block: {type: thermal_mass, C: \"2 kJ/K\", T0: 300}\n"
              "  link: {type: conductor, a: vessel, b: block, G: \"0.5 W/K\"}\n"
              "simulation: {stop: 60, rtol: 1e-10, atol: 1e-10}\n");
    double m0 = 2e5 * 0.01 / (R_a * 400), Cg = m0 * (cp_a - R_a), C = 2000;
    double Tf = (Cg * 400 + C * 300) / (Cg + C), tau = 1 / (0.5 * (1 / Cg + 1 / C));
    for (double t = 10; t <= 60; t += 10) {
        run_to(&f, t);
        double Tg = Tf + (400 - Tf) * exp(-t / tau), Tb = Tf + (300 - Tf) * exp(-t / tau);
        assert_true(fabs(var(&f, "vessel.T") - Tg) < 1e-5);
        assert_true(fabs(var(&f, "block.T") - Tb) < 1e-5);
        assert_rel(var(&f, "vessel.p") / var(&f, "vessel.T"), 2e5 / 400, 1e-8, "p/T");
        assert_rel(var(&f, "vessel.m"), m0, 1e-8, "vessel.m");
    }
    /* closed: what the gas lost the block stored */
    assert_rel(energy(&f, "vessel", "stored"), -energy(&f, "block", "stored"), 1e-6, "stored");
    assert_rel(energy(&f, "vessel", "stored"), Cg * (var(&f, "vessel.T") - 400), 1e-6,
               "vessel stored = m cv dT");
    assert_balance(&f, 1e-7);
    finish(&f);
}

/* A closed liquid vessel with its pressure reference is accepted the same way. */
static void test_closed_liquid_vessel(void **state)
{
    fixture f;
    start(&f, HEAD "components:\n"
              "  pot: {type: volume, medium: coolant, V: \"1 L\", T0: 300, reference: true, p0: \"1 bar\"}\n"
              "  stove: {type: heat_source, node: pot, Q: \"1040 W\"}\n"
              "simulation: {stop: 36, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 36);
    assert_rel(var(&f, "pot.T") - 300, 1040.0 * 36 / (rho_l * 1e-3 * cp_l), 1e-7, "pot.T");
    assert_rel(var(&f, "pot.p"), 1e5, 1e-12, "pot.p");
    assert_balance(&f, 1e-7);
    finish(&f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fan_at_zero_speed),
        cmocka_unit_test(test_pump_at_zero_speed),
        cmocka_unit_test(test_pump_regimes),
        cmocka_unit_test(test_machine_on_its_switch),
        cmocka_unit_test(test_shaft_power_switch),
        cmocka_unit_test(test_flow_source_loop),
        cmocka_unit_test(test_flow_source_reversed),
        cmocka_unit_test(test_flow_source_zero),
        cmocka_unit_test(test_flow_source_mass),
        cmocka_unit_test(test_flow_source_driven),
        cmocka_unit_test(test_flow_source_gas),
        cmocka_unit_test(test_flow_source_through_zero),
        cmocka_unit_test(test_gas_loop_from_rest),
        cmocka_unit_test(test_valve_leakage),
        cmocka_unit_test(test_closed_gas_vessel),
        cmocka_unit_test(test_closed_liquid_vessel),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
