/*
 * test_aux -- the auxiliary parts of issue 7 against closed forms: the
 * thermostat with hysteresis (heated into its band and cooled back out: the
 * opening against the lag of the heating curve, the value it is held at, and
 * the lag of the cooling curve); the viscous fan clutch (fan speed, slip lag,
 * slip heat P s / (1 - s) and the energy it books); the relief valve in a
 * fuel circuit (seed 002 section 3: the rail pressure it holds, the flow it
 * returns, a closed one's leakage) with the supply pump's heat on either
 * reading of its efficiency (seed 002 eq. 7); the model fragments of
 * docs/guide.md in tests/fragments/ (fan control as the max of PI controllers
 * and the A/C demand, seed 002 Tables 5-6; the grill recirculation of Table
 * 12; recirculation as a mass flow; the oil pumps of Table 7) and a heat input
 * from a table of a signal.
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

/* |a - b| <= tol in double precision (cmocka's assert_float_equal rounds to
 * float: 313.2185 K is then only known to 3e-5 K). */
#define assert_close(a, b, tol) assert_close_((a), (b), (tol), #a, __FILE__, __LINE__)
static void assert_close_(double a, double b, double tol, const char *what, const char *file,
                          int line)
{
    if (!(fabs(a - b) <= tol)) {
        print_error("%s:%d: %s = %.12g, want %.12g (+- %g)\n", file, line, what, a, b, tol);
        fail();
    }
}

static void start_fragment(fixture *f, const char *name, const char *const *sets);

/* ---- thermostat with hysteresis ------------------------------------------------ */

/* The sensed temperature rises at 0.1 K/s from 70 degC to 86 degC (t = 160 s)
 * and falls back at 0.1 K/s; T_open 80 degC, T_full 90 degC (D = 10 K),
 * H = 4 K, tau = 2 s. A lag of a target r0 + b (t - t1) from x1 at t1 is
 * x = r - b tau + (x1 - r0 + b tau) exp(-(t - t1)/tau). Heating (t > 100 s):
 * x = 0.01 (u - tau (1 - exp(-u/tau))), u = t - 100. After the reversal the
 * target s_h = 0.6 - 0.01 (t - 160) comes down to meet x where x' = 0, at
 * t = 160 + tau ln 2: x is held at 0.6 - 0.01 tau ln 2 = 0.58614 until the
 * cooling curve s_c = 1 - 0.01 (t - 160) (T + H) falls to it, at
 * t_c = 160 + 100 (1 - x_hold), then x = s_c + 0.01 tau (1 - exp(-(t - t_c)/tau))
 * to 260 s (s_c = 0: T = 76 degC = T_open - H), then it decays to 0. The element
 * without hysteresis beside it: the same opening while heating, and never held. */
static const char *hyst_model =
    "vtm: 1\nname: th\n"
    "tables:\n"
    "  ramp: {x: {unit: s, values: [0, 160, 320]}, y: {unit: degC, values: [70, 86, 70]}}\n"
    "components:\n"
    "  sensed: {type: fixed_temperature, T: {lookup: ramp, x: time}}\n"
    "  th: {type: thermostat, sensor: sensed, T_open: \"80 degC\", T_full: \"90 degC\", "
    "tau: \"2 s\", hysteresis: \"4 K\"}\n"
    "  plain: {type: thermostat, sensor: sensed, T_open: \"80 degC\", T_full: \"90 degC\", "
    "tau: \"2 s\"}\n"
    "simulation: {start: 0, stop: 320, rtol: 1e-10, atol: 1e-10}\n";

static void test_thermostat_hysteresis(void **state)
{
    fixture f;
    start(&f, hyst_model);
    const double tau = 2, xh = 0.6 - 0.01 * tau * log(2.0), tc = 160 + 100 * (1 - xh);
    run_to(&f, 99);
    assert_close(var(&f, "th.opening"), 0.0, 1e-12);
    run_to(&f, 150);
    double u = 50, heat = 0.01 * (u - tau * (1 - exp(-u / tau)));
    assert_close(var(&f, "th.opening"), heat, 1e-6);
    assert_close(var(&f, "plain.opening"), heat, 1e-6);
    run_to(&f, 190); /* held; the plain one closes along the heating curve */
    assert_close(var(&f, "th.opening"), xh, 1e-6);
    assert_close(var(&f, "th.closing"), 1 - xh, 1e-6);
    assert_true(var(&f, "plain.opening") < xh - 0.25);
    run_to(&f, 200);
    assert_close(var(&f, "th.opening"), xh, 1e-6);
    const double ts[] = {210, 230, 255};
    for (int i = 0; i < 3; i++) {
        run_to(&f, ts[i]);
        double sc = 1 - 0.01 * (ts[i] - 160);
        double x = sc + 0.01 * tau * (1 - exp(-(ts[i] - tc) / tau));
        assert_close(var(&f, "th.opening"), x, 1e-6);
    }
    run_to(&f, 270);
    double x260 = 0.01 * tau * (1 - exp(-(260 - tc) / tau));
    assert_close(var(&f, "th.opening"), x260 * exp(-10 / tau), 1e-6);
    finish(&f);
}

/* A coolant loop settling inside the band (tests/fragments/thermostat_loop.yaml):
 * from cold the element opens past the opening it then holds, the jacket
 * settles between the curves (T_open - H < T < T_open + D x), and from there
 * to 20000 s nothing switches: no events at the steady state. */
static void test_thermostat_loop(void **state)
{
    fixture f;
    start_fragment(&f, "thermostat_loop", NULL);
    run_to(&f, 5000);
    vtm_stats a, b;
    vtm_sim_stats(f.sim, &a);
    double x = var(&f, "thermo.opening"), T = var(&f, "jacket.T");
    assert_true(x > 0.05 && x < 0.95);
    assert_true(T > 353.15 - 3 && T < 353.15 + 15 * x);
    run_to(&f, 20000);
    vtm_sim_stats(f.sim, &b);
    assert_int_equal(b.events, a.events);
    assert_true(a.events <= 10);
    assert_close(var(&f, "thermo.opening"), x, 1e-9);
    finish(&f);
}

/* The hysteresis is a temperature difference, below 100 K: "4 degC" is an
 * absolute temperature (277.15 K) and refused. */
static void test_thermostat_hysteresis_domain(void **state)
{
    char msg[512];
    vtm_status st = build_status(
        "vtm: 1\nname: bad\ncomponents:\n"
        "  blk: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
        "  th: {type: thermostat, sensor: blk, T_open: \"80 degC\", T_full: \"90 degC\", "
        "tau: \"2 s\", hysteresis: \"4 degC\"}\n",
        msg, sizeof msg);
    assert_int_equal(st, VTM_EMODEL);
    assert_non_null(strstr(msg, "hysteresis"));
}

/* ---- fan_clutch --------------------------------------------------------------- */

/* A fan driven through a clutch at 2000 rpm, blowing into a box vented to the
 * ambient; the slip steps from 0.8 to 0.1 at t = 10 s, lagged with tau = 2 s:
 * s = 0.1 + 0.7 exp(-(t - 10)/tau). The slip heat goes into a 5 kJ/K body. */
static const char *clutch_model =
    "vtm: 1\nname: fc\n"
    "media:\n"
    "  air: {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1006 J/(kg*K)\"}\n"
    "components:\n"
    "  air_in: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
    "  box: {type: volume, medium: air, V: \"0.05 m^3\", p0: \"101325 Pa\", T0: \"25 degC\"}\n"
    "  air_out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
    "  fan: {type: fan, from: air_in, to: box, speed: clutch.speed, R1: 0.005, R2: 0, R3: 20, "
    "efficiency: 0.5}\n"
    "  vent: {type: resistance, from: box, to: air_out, c: 75, e: 2}\n"
    "  step: {type: select, condition: time, threshold: \"10 s\", a: 0.1, b: 0.8}\n"
    "  clutch: {type: fan_clutch, speed_in: \"2000 rpm\", slip: step.y, load_power: fan.power, "
    "node: body, tau: \"2 s\"}\n"
    "  body: {type: thermal_mass, C: \"5 kJ/K\", T0: \"25 degC\"}\n"
    "simulation: {start: 0, stop: 30, rtol: 1e-9, atol: 1e-9}\n";

static void test_fan_clutch(void **state)
{
    fixture f;
    start(&f, clutch_model);
    const double w_in = 2000 * M_PI / 30, ts[] = {5, 11, 12, 16, 30};
    for (int i = 0; i < 5; i++) {
        run_to(&f, ts[i]);
        double s = ts[i] < 10 ? 0.8 : 0.1 + 0.7 * exp(-(ts[i] - 10) / 2.0);
        double P = var(&f, "fan.power");
        assert_true(P > 1);
        assert_close(var(&f, "clutch.slip"), s, 1e-6);
        assert_close(var(&f, "clutch.speed"), w_in * (1 - s), 1e-6 * w_in);
        assert_close(var(&f, "fan.speed"), var(&f, "clutch.speed"), 1e-12);
        /* torque P / w_fan times slip speed w_in s */
        double Q = P / (w_in * (1 - var(&f, "clutch.slip"))) * w_in * var(&f, "clutch.slip");
        assert_close(var(&f, "clutch.Q"), Q, 1e-9 * Q);
        assert_close(var(&f, "clutch.power_in"), P + Q, 1e-9 * (P + Q));
    }
    /* the clutch's work is its slip heat, all of it in the body */
    double W = energy(&f, "clutch", "work_in");
    assert_true(W > 1000);
    assert_close(energy(&f, "body", "stored"), W, 1e-6 * W);
    assert_close(var(&f, "body.T"), 298.15 + W / 5000.0, 1e-9);
    assert_true(fabs(energy(&f, "balance", "residual")) < 1e-6 * energy(&f, "fan", "work_in"));
    finish(&f);
}

/* A slip of 1 passes no torque: outside the slip's domain [0, 1). */
static void test_fan_clutch_slip_one(void **state)
{
    char msg[512];
    vtm_status st = build_status(
        "vtm: 1\nname: bad\ncomponents:\n"
        "  body: {type: thermal_mass, C: \"1 kJ/K\", T0: \"300 K\"}\n"
        "  clutch: {type: fan_clutch, speed_in: \"2000 rpm\", slip: 1, load_power: \"100 W\", "
        "node: body}\n",
        msg, sizeof msg);
    assert_int_equal(st, VTM_EMODEL);
    assert_non_null(strstr(msg, "slip"));
}

/* ---- relief_valve and pump heat (seed 002 fuel circuit, eq. 7) --------------- */

/* A supply pump forcing 4 L/min from the tank (1 bar, 40 degC) into a rail;
 * the injectors take 0.01 kg/s to the engine, the rest returns through a
 * relief valve (p_set 4 bar, k 1e9 Pa s/m^3, leakage 1e-4) to the tank:
 * q_r = 4 L/min - 0.01 / 830 m^3/s = 5.4618e-5 m^3/s, dp = p_set (1 - L) + k q_r
 * = 454578 Pa. The pump's heat stays in the rail's fuel (the relief valve
 * throttles it isenthalpically back to the tank): rho q cp (T_rail - T_tank) =
 * P - dp q, so T_rail - T_tank = dp (1/eta - 1) / (rho cp) (loss: shaft) or
 * dp (1 - eta) / (rho cp) (loss: hydraulic, seed 002 eq. 7). */
static const char *fuel_fmt =
    "vtm: 1\nname: fuel\n"
    "media:\n"
    "  diesel: {kind: liquid, rho: \"830 kg/m^3\", cp: \"2000 J/(kg*K)\"}\n"
    "components:\n"
    "  tank: {type: boundary, medium: diesel, p: \"1 bar\", T: \"40 degC\"}\n"
    "  supply: {type: flow_source, from: tank, to: rail, V_flow: \"4 L/min\", efficiency: 0.8%s}\n"
    "  rail: {type: volume, medium: diesel, V: \"0.1 L\", T0: \"40 degC\"}\n"
    "  injectors: {type: flow_source, from: rail, to: engine, m_flow: \"0.01 kg/s\"}\n"
    "  engine: {type: boundary, medium: diesel, p: \"1 bar\", T: \"40 degC\"}\n"
    "  relief: {type: relief_valve, from: rail, to: tank, p_set: \"4 bar\", k: \"1e9 Pa*s/m^3\"}\n"
    "simulation: {start: 0, stop: 100, rtol: 1e-9, atol: 1e-9}\n";

static void fuel_run(const char *loss, double heat_factor)
{
    char text[2048];
    snprintf(text, sizeof text, fuel_fmt, loss);
    fixture f;
    start(&f, text);
    run_to(&f, 100);
    const double q = 4e-3 / 60, qr = q - 0.01 / 830, dp = 4e5 * (1 - 1e-4) + 1e9 * qr;
    assert_close(var(&f, "relief.open"), 1, 0);
    assert_close(var(&f, "relief.V_flow"), qr, 1e-9 * qr);
    assert_close(var(&f, "relief.dp"), dp, 1e-6 * dp);
    assert_close(var(&f, "supply.dp"), dp, 1e-6 * dp);
    double x = dp * q; /* hydraulic power */
    assert_close(var(&f, "supply.power"), x * (1 + heat_factor), 1e-6 * x);
    assert_close(var(&f, "rail.T") - 313.15, dp * heat_factor / (830 * 2000.0), 1e-7);
    assert_close(energy(&f, "supply", "work_in"), 100 * x * (1 + heat_factor), 1e-5 * x);
    finish(&f);
}

static void test_fuel_circuit_shaft(void **state) { fuel_run("", 1 / 0.8 - 1); }
static void test_fuel_circuit_eq7(void **state) { fuel_run(", loss: hydraulic", 1 - 0.8); }

/* Below its set pressure the valve leaks: a rail fed from 1.5 bar through a
 * pipe (c2 1e10) relieving to 1 bar with p_set 1 bar passes q = L dp / k with
 * dp the rest of 0.5 bar after the pipe: 5e4 = 1e10 q^2 + (k / L) q. */
static void test_relief_closed(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: shut\n"
              "media:\n"
              "  diesel: {kind: liquid, rho: \"830 kg/m^3\", cp: \"2000 J/(kg*K)\"}\n"
              "components:\n"
              "  low: {type: boundary, medium: diesel, p: \"1.5 bar\", T: \"40 degC\"}\n"
              "  pipe: {type: resistance, from: low, to: rail, c2: 1e10}\n"
              "  rail: {type: volume, medium: diesel, V: \"0.1 L\", T0: \"40 degC\"}\n"
              "  shut: {type: relief_valve, from: rail, to: tank, p_set: \"1 bar\", "
              "k: \"1e9 Pa*s/m^3\"}\n"
              "  tank: {type: boundary, medium: diesel, p: \"1 bar\", T: \"40 degC\"}\n"
              "simulation: {start: 0, stop: 10, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 10);
    double b = 1e9 / 1e-4, q = (-b + sqrt(b * b + 4 * 1e10 * 5e4)) / (2 * 1e10);
    assert_close(var(&f, "shut.open"), 0, 0);
    assert_close(var(&f, "shut.V_flow"), q, 1e-6 * q);
    assert_close(var(&f, "shut.dp"), b * q, 1e-6 * b * q);
    finish(&f);
}

/* ---- model fragments (tests/fragments, docs/guide.md) ---------------------------- */

/* Load tests/fragments/NAME.yaml (the tests run in tests/) with parameters set
 * as a model would write them ({name, value} pairs, NULL-terminated). */
static void start_fragment(fixture *f, const char *name, const char *const *sets)
{
    char path[256];
    snprintf(path, sizeof path, "fragments/%s.yaml", name);
    f->ctx = vtm_ctx_new();
    assert_non_null(f->ctx);
    vtm_status st = vtm_model_load_file(f->ctx, path, &f->model);
    for (; st == VTM_OK && sets && sets[0]; sets += 2)
        st = vtm_model_set_param_text(f->model, sets[0], sets[1]);
    if (st == VTM_OK)
        st = vtm_sim_new(f->model, &f->sim);
    if (st)
        print_error("%s\n", vtm_errmsg(f->ctx));
    assert_int_equal(st, VTM_OK);
}

static double rpm(double w) { return w * 30 / M_PI; }

/* Seed 002 Tables 5-6 with KP 120, KI 2: the top tank takes 60 kW and is cooled
 * to 25 degC through G = 4 W s/(K rad) x fan speed. At steady state the top-tank
 * PI holds its set point (Table 6 at 1400 rpm: 95 degC; Table 5 with the PTO:
 * 104 degC) and the fan turns at w = Q / (g (T_set - T_amb)) = 2046.28 rpm
 * (1813.16 rpm with the PTO), above the A/C's 1200 rpm; the manifold and oil PIs,
 * below their set points, sit at their lower limit. With 20 kW and the A/C on,
 * the A/C's 1200 rpm is the largest demand and the tank settles below its set
 * point at T_amb + Q / (g w) = 64.79 degC. */
static void test_fan_control(void **state)
{
    static const struct {
        const char *pto, *heat;
        double T_set, fan;
    } cases[] = {
        {"0", "60 kW", 95, 60000 / (4 * 70.0)},
        {"1", "60 kW", 104, 60000 / (4 * 79.0)},
        {"0", "20 kW", -1, 1200 * M_PI / 30},
    };
    for (int i = 0; i < 3; i++) {
        const char *const sets[] = {"pto.input", cases[i].pto, "toptank.heat", cases[i].heat, NULL};
        fixture f;
        start_fragment(&f, "fan_control", sets);
        run_to(&f, 3000);
        assert_close(var(&f, "fan_speed.y"), cases[i].fan, 1e-6 * cases[i].fan);
        if (cases[i].T_set > 0) {
            assert_close(var(&f, "toptank.T"), 273.15 + cases[i].T_set, 1e-6);
            assert_close(var(&f, "fan_speed.y"), var(&f, "pi_toptank.y"), 1e-9);
        } else {
            assert_close(var(&f, "toptank.T"), 298.15 + 20000 / (4 * cases[i].fan), 1e-6);
            assert_close(var(&f, "pi_toptank.y"), 0, 1e-6);
        }
        assert_close(var(&f, "pi_manifold.y"), 0, 1e-6);
        assert_close(var(&f, "pi_oil.y"), 0, 1e-6);
        finish(&f);
    }
    assert_close(rpm(cases[0].fan), 2046.2778, 1e-4);
}

/* Seed 002 Table 12 at wind speeds between and on its points: the grill is at
 * 25 degC + dT(v), linear between the points (-4 km/h: 7.7 K; 2 km/h: 0.6 (3.5
 * - 2)/2.1 = 0.4286 K; 0: 2.3 K; 5 km/h: 0); the core behind it 10 kW and the
 * flow source's shaft power above it at 1 kg/s. */
static void test_grill_recirculation(void **state)
{
    static const struct {
        const char *wind;
        double dT;
    } cases[] = {{"-4 km/h", 7.7}, {"2 km/h", 0.6 * 1.5 / 2.1}, {"0 km/h", 2.3}, {"5 km/h", 0},
                 {"-11 km/h", 11.9}};
    for (int i = 0; i < 5; i++) {
        const char *const sets[] = {"wind.input", cases[i].wind, NULL};
        fixture f;
        start_fragment(&f, "grill_recirculation", sets);
        run_to(&f, 100);
        assert_close(var(&f, "grill_T.y"), 298.15 + cases[i].dT, 1e-9);
        double Q = 10000 + var(&f, "fan.power");
        assert_close(var(&f, "core.T"), 298.15 + cases[i].dT + Q / 1006, 1e-6);
        finish(&f);
    }
}

/* A tenth of the fan's flow back from the outlet to the inlet: the inlet mixes
 * T_in = 0.9 T_amb + 0.1 T_out at steady state, and the balance closes. */
static void test_recirculation_flow(void **state)
{
    fixture f;
    start_fragment(&f, "recirculation_flow", NULL);
    run_to(&f, 200);
    double To = var(&f, "outlet.T"), m = var(&f, "fan.m_flow");
    assert_true(m > 0.5 && To > 298.15 + 20);
    assert_close(var(&f, "recirculation.m_flow"), 0.1 * m, 1e-12);
    assert_close(var(&f, "inlet.T"), 0.9 * 298.15 + 0.1 * To, 1e-6);
    assert_true(fabs(energy(&f, "balance", "residual")) < 1e-6 * 30000 * 200);
    finish(&f);
}

/* Seed 002 Table 7 at rated speed (2200 rpm) and at half of it; the return
 * carries the sum of the four. */
static void test_oil_pumps(void **state)
{
    static const char *const names[] = {"scavenge", "charge", "steering", "implement"};
    static const double table7[] = {1.3, 1.7, 1.3, 0.1}; /* L/s at 2200 rpm */
    static const char *const speeds[] = {"2200 rpm", "1100 rpm"};
    for (int k = 0; k < 2; k++) {
        const char *const sets[] = {"engine_speed.input", speeds[k], NULL};
        fixture f;
        start_fragment(&f, "oil_pumps", sets);
        run_to(&f, 10);
        double sum = 0, scale = k ? 0.5 : 1;
        for (int i = 0; i < 4; i++) {
            char v[64];
            snprintf(v, sizeof v, "%s_pump.V_flow", names[i]);
            assert_close(var(&f, v), 1e-3 * table7[i] * scale, 1e-12);
            sum += 1e-3 * table7[i] * scale;
        }
        assert_close(var(&f, "return.m_flow"), 850 * sum, 1e-9);
        finish(&f);
    }
}

/* A heat input from a table of a signal: Q = table(speed), speed = 10 rpm/s t,
 * table 0 W at 0 rpm, 1000 W at 1000 rpm, 500 W at 2000 rpm: to 200 s the mass
 * (10 kJ/K) takes 50 kJ + 75 kJ = 125 kJ. */
static void test_heat_from_table(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: ht\n"
              "tables:\n"
              "  qt: {x: {unit: rpm, values: [0, 1000, 2000]}, y: {unit: W, values: [0, 1000, 500]}}\n"
              "components:\n"
              "  speed: {type: product, inputs: [time], k: \"10 rpm/s\"}\n"
              "  blk: {type: thermal_mass, C: \"10 kJ/K\", T0: \"300 K\"}\n"
              "  h: {type: heat_source, node: blk, Q: {lookup: qt, x: speed.y}}\n"
              "simulation: {start: 0, stop: 200, rtol: 1e-10, atol: 1e-10}\n");
    run_to(&f, 50);
    assert_close(var(&f, "h.Q"), 500, 1e-9);
    assert_close(var(&f, "blk.T"), 300 + 12500 / 1e4, 1e-6);
    run_to(&f, 200);
    assert_close(var(&f, "h.Q"), 500, 1e-9);
    assert_close(var(&f, "blk.T"), 312.5, 1e-6);
    assert_close(energy(&f, "h", "heat_in"), 125000, 1e-3);
    finish(&f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_thermostat_hysteresis),
        cmocka_unit_test(test_thermostat_hysteresis_domain),
        cmocka_unit_test(test_thermostat_loop),
        cmocka_unit_test(test_fan_clutch),
        cmocka_unit_test(test_fan_clutch_slip_one),
        cmocka_unit_test(test_fuel_circuit_shaft),
        cmocka_unit_test(test_fuel_circuit_eq7),
        cmocka_unit_test(test_relief_closed),
        cmocka_unit_test(test_fan_control),
        cmocka_unit_test(test_grill_recirculation),
        cmocka_unit_test(test_recirculation_flow),
        cmocka_unit_test(test_oil_pumps),
        cmocka_unit_test(test_heat_from_table),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
