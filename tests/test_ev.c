/*
 * test_ev -- the types of plugins/ev against closed forms: a battery at
 * constant power (SOC, cell temperature, chemical energy and the plate heat
 * worked out by hand from I = 2P/(OCV + sqrt(OCV^2 - 4RP))), charging, a
 * demand beyond the maximum power reported as an invalid state; a motor at an
 * efficiency-map point motoring and generating (electrical power, winding
 * temperature against its first-order solution), derating from peak to
 * continuous power; the chiller's compressor power from its COP; the 4-way
 * valve's straight and crossed flows; the configuration controller's
 * hysteresis; the energy balance of a battery driving a motor; and every
 * type's analytic Jacobian against finite differences in both directions.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "jaccheck.h"
#include "fixture.h"

/* A pack of 100 x 2 cells at constant OCV 3.7 V and R 2 mOhm per cell:
 * OCV 370 V, R 0.1 ohm, capacity 2 x 50 A*h. */
#define PACK                                                                                \
    "vtm: 1\nname: pack\nplugins: [ev]\n"                                                   \
    "tables:\n"                                                                             \
    "  ocv: {x: {unit: \"1\", values: [0, 1]}, y: {unit: V, values: [3.7, 3.7]}}\n"         \
    "  r: {x: {unit: \"1\", values: [0, 1]}, y: {unit: mOhm, values: [2, 2]}}\n"           \
    "components:\n"

static double pack_current(double P)
{
    double ocv = 370, R = 0.1;
    return 2 * P / (ocv + sqrt(ocv * ocv - 4 * R * P));
}

/* 20 kW for 1800 s with the cells on a plate held at 25 degC through 50 W/K:
 * SOC = 0.9 - I t / Q, E = OCV I t, and the cell temperature
 * T = Tp + (T0 - Tp) e^(-t/tau) + (R I^2 / G)(1 - e^(-t/tau)), tau = C/G. */
static void test_battery_constant_power(void **state)
{
    fixture f;
    start(&f, PACK
              "  plate: {type: fixed_temperature, T: \"25 degC\"}\n"
              "  cell: {type: battery, power: \"20 kW\", ocv: ocv, R: r, capacity: \"50 A*h\",\n"
              "         series: 100, parallel: 2, C: \"100 kJ/K\", plate: plate, G: \"50 W/K\",\n"
              "         SOC0: 0.9, T0: \"35 degC\"}\n"
              "simulation: {stop: 1800, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 1800);
    double I = pack_current(20000), t = 1800, Q = 2 * 50 * 3600.0;
    double tau = 100e3 / 50, e = exp(-t / tau), heat = 0.1 * I * I;
    assert_float_equal(I, 54.8677, 1e-4); /* by hand: 40000 / (370 + sqrt(128900)) */
    assert_float_equal(var(&f, "cell.I"), I, 1e-9 * I);
    assert_float_equal(var(&f, "cell.U"), 370 - 0.1 * I, 1e-9);
    assert_float_equal(var(&f, "cell.U") * var(&f, "cell.I"), 20000, 1e-6);
    assert_float_equal(var(&f, "cell.SOC"), 0.9 - I * t / Q, 1e-8);
    double T = 298.15 + 10 * e + heat / 50 * (1 - e);
    assert_float_equal(var(&f, "cell.T"), T, 1e-6);
    assert_float_equal(var(&f, "cell.Q_loss"), heat, 1e-9 * heat);
    assert_float_equal(var(&f, "cell.E"), 370 * I * t, 1e-6 * 370 * I * t);
    assert_float_equal(var(&f, "cell.P_max"), 370.0 * 370 / 0.4, 1e-6);
    /* energy: the terminal work out, the heat to the plate, the balance */
    assert_float_equal(energy(&f, "cell", "work_out"), 20000 * t, 1e-6 * 20000 * t);
    double Qp = 50 * ((10 - heat / 50) * tau * (1 - e) + heat / 50 * t); /* integral of G (T - Tp) */
    assert_float_equal(energy(&f, "plate", "heat_out"), Qp, 1e-5 * Qp);
    assert_true(fabs(energy(&f, "balance", "residual")) < 1e-6 * 20000 * t);
    finish(&f);
}

/* Charging at 30 kW: I = 2P/(OCV + sqrt(OCV^2 - 4RP)) < 0 with |U| above OCV;
 * SOC rises. */
static void test_battery_charging(void **state)
{
    fixture f;
    start(&f, PACK
              "  cell: {type: battery, power: \"-30 kW\", ocv: ocv, R: r, capacity: \"50 A*h\",\n"
              "         series: 100, parallel: 2, C: \"100 kJ/K\", SOC0: 0.2, T0: \"25 degC\"}\n"
              "simulation: {stop: 600, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 600);
    double I = pack_current(-30000);
    assert_float_equal(I, -79.3781, 1e-4); /* by hand: -60000 / (370 + sqrt(148900)), below P/OCV = -81.1 A in magnitude */
    assert_float_equal(var(&f, "cell.U"), 370 - 0.1 * I, 1e-9);
    assert_float_equal(var(&f, "cell.SOC"), 0.2 - I * 600 / (2 * 50 * 3600.0), 1e-8);
    assert_float_equal(var(&f, "cell.T"), 298.15 + 0.1 * I * I * 600 / 100e3, 1e-6);
    finish(&f);
}

/* The maximum power is OCV^2 / (4 R) = 342.25 kW: a demand ramping through it
 * makes the state invalid; the run fails there, naming the battery. */
static void test_battery_beyond_max(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    vtm_status st = vtm_model_load_string(
        ctx,
        PACK "  ramp: {type: product, inputs: [time], k: \"10 kW/s\"}\n"
             "  cell: {type: battery, power: ramp.y, ocv: ocv, R: r, capacity: \"50 A*h\",\n"
             "         series: 100, parallel: 2, C: \"100 kJ/K\", SOC0: 0.9, T0: \"25 degC\"}\n"
             "simulation: {stop: 60}\n",
        "max.yaml", ".", &m);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    assert_int_equal(vtm_sim_new(m, &s), VTM_OK);
    st = vtm_sim_run(s, 60);
    assert_int_not_equal(st, VTM_OK);
    const char *msg = vtm_errmsg(ctx);
    assert_non_null(strstr(msg, "cell"));
    assert_non_null(strstr(msg, "beyond the battery's maximum"));
    /* it got close to the limit, at 34.2 s */
    assert_true(vtm_sim_time(s) > 30 && vtm_sim_time(s) < 34.3);
    vtm_sim_free(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

/* Efficiency map (motor and inverter) over speed x torque. */
#define MAP                                                                                  \
    "  eff:\n"                                                                               \
    "    x: {unit: rpm, values: [0, 5000, 15000]}\n"                                         \
    "    y: {unit: N*m, values: [0, 100, 300]}\n"                                            \
    "    z: {unit: \"1\", values: [[0.70, 0.85, 0.80], [0.80, 0.95, 0.90], [0.75, 0.92, "   \
    "0.90]]}\n"

#define W5000 (5000 * 2 * M_PI / 60)

/* At 5000 rpm the 150 kW peak limits the torque to 150 kW / w = 286.5 N*m;
 * command 100 / 286.5 gives 100 N*m, the map point of efficiency 0.95. The
 * winding (10 kJ/K, 50 W/K to coolant at 60 degC) follows
 * T = Tc + (loss/G)(1 - e^(-t/tau)) + (T0 - Tc) e^(-t/tau). */
static void test_motor_map_point(void **state)
{
    char text[2048];
    double tlim = 150e3 / W5000;
    snprintf(text, sizeof text,
             "vtm: 1\nname: mot\nplugins: [ev]\ntables:\n" MAP "components:\n"
             "  cool: {type: fixed_temperature, T: \"60 degC\"}\n"
             "  mot: {type: motor, speed: \"5000 rpm\", command: %.17g, efficiency: eff,\n"
             "        max_torque: \"300 N*m\", peak_power: \"150 kW\", continuous_power: \"80 kW\",\n"
             "        C: \"10 kJ/K\", coolant: cool, G: \"50 W/K\", T0: \"40 degC\"}\n"
             "simulation: {stop: 500, rtol: 1e-9, atol: 1e-9}\n",
             100 / tlim);
    fixture f;
    start(&f, text);
    run_to(&f, 500);
    double P = 100 * W5000, loss = P / 0.95 - P, e = exp(-500 / 200.0);
    assert_float_equal(var(&f, "mot.torque_max"), tlim, 1e-9 * tlim);
    assert_float_equal(var(&f, "mot.torque"), 100, 1e-9);
    assert_float_equal(var(&f, "mot.efficiency"), 0.95, 1e-12);
    assert_float_equal(var(&f, "mot.power"), P, 1e-9 * P);
    assert_float_equal(var(&f, "mot.P_elec"), P / 0.95, 1e-9 * P);
    assert_float_equal(var(&f, "mot.T"), 333.15 + loss / 50 * (1 - e) - 20 * e, 1e-6);
    assert_float_equal(energy(&f, "mot", "work_in"), 500 * P / 0.95, 1e-6 * 500 * P);
    assert_float_equal(energy(&f, "mot", "work_out"), 500 * P, 1e-6 * 500 * P);
    assert_true(fabs(energy(&f, "balance", "residual")) < 1e-7 * 500 * P);
    finish(&f);
}

/* Braking at command -0.5 with regen_share 0.1: torque -0.05 x 286.5 N*m;
 * the electrical power is the shaft power times the efficiency, bilinear
 * between 0.80 (0 N*m) and 0.95 (100 N*m) at 5000 rpm; the same shaft turned
 * backwards against a positive torque generates too; below 1000 rpm the
 * 300 N*m torque limit holds instead. */
static void test_motor_generating(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: gen\nplugins: [ev]\ntables:\n" MAP "components:\n"
              "  mot: {type: motor, speed: \"5000 rpm\", command: -0.5, efficiency: eff,\n"
              "        max_torque: \"300 N*m\", peak_power: \"150 kW\", continuous_power: \"80 kW\",\n"
              "        regen_share: 0.1, C: \"10 kJ/K\", T0: \"40 degC\"}\n"
              "  back: {type: motor, speed: \"-5000 rpm\", command: 0.5, efficiency: eff,\n"
              "        max_torque: \"300 N*m\", peak_power: \"150 kW\", continuous_power: \"80 kW\",\n"
              "        C: \"10 kJ/K\", T0: \"40 degC\"}\n"
              "  slow: {type: motor, speed: \"500 rpm\", command: 0.5, efficiency: eff,\n"
              "        max_torque: \"300 N*m\", peak_power: \"150 kW\", continuous_power: \"80 kW\",\n"
              "        C: \"10 kJ/K\", T0: \"40 degC\"}\n"
              "simulation: {stop: 10, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 10);
    double T = -0.05 * 150e3 / W5000, eta = 0.80 + 0.15 * (-T / 100), P = T * W5000;
    assert_float_equal(var(&f, "mot.torque"), T, 1e-9);
    assert_float_equal(var(&f, "mot.efficiency"), eta, 1e-12);
    assert_float_equal(var(&f, "mot.P_elec"), P * eta, 1e-6);
    assert_float_equal(var(&f, "mot.Q"), -P * (1 - eta), 1e-6);
    /* the loss heats the winding: 10 s x Q / C */
    assert_float_equal(var(&f, "mot.T"), 313.15 + 10 * (-P * (1 - eta)) / 10e3, 1e-6);
    /* rolling backwards against a positive torque: generating, P_elec = P eta with the
     * map read at |w|, |torque| (between 100 and 300 N*m at 5000 rpm) */
    double Tb = 0.5 * 150e3 / W5000, etab = 0.95 - 0.05 * (Tb - 100) / 200, Pb = -Tb * W5000;
    assert_float_equal(var(&f, "back.torque"), Tb, 1e-9);
    assert_float_equal(var(&f, "back.power"), Pb, 1e-6);
    assert_float_equal(var(&f, "back.efficiency"), etab, 1e-12);
    assert_float_equal(var(&f, "back.P_elec"), Pb * etab, 1e-6);
    assert_float_equal(var(&f, "slow.torque_max"), 300, 1e-12);
    assert_float_equal(var(&f, "slow.torque"), 150, 1e-12);
    finish(&f);
}

/* Every unknown's Jacobian column against central differences at the
 * simulation's current state. */
static void check_jacobian_at(fixture *f, const char *what, double t)
{
    vtm_sim *s = f->sim;
    int n = s->n;
    double *y = malloc(sizeof(double) * n), *yp = malloc(sizeof(double) * n);
    memcpy(y, vtm__sim_y(s), sizeof(double) * n);
    memcpy(yp, vtm__sim_yp(s), sizeof(double) * n);
    assert_int_equal(jaccheck(s, t, y, yp, what), 0);
    free(y);
    free(yp);
}

/* A torque request ramping from -200 to +400 N*m over 600 s at 5000 rpm: held
 * at the braking limit -0.1 x 286.5 N*m until the request passes it, as
 * asked in between, at T_lim = 150 kW / w above; the shaft work is w times
 * the integral of that clamped ramp. The Jacobian agrees in all three modes. */
static void test_motor_torque_request(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: req\nplugins: [ev]\ntables:\n" MAP "components:\n"
              "  ramp: {type: product, inputs: [time], k: \"1 N*m/s\"}\n"
              "  req: {type: sum, inputs: [ramp.y, \"-200 N*m\"]}\n"
              "  cool: {type: fixed_temperature, T: \"60 degC\"}\n"
              "  mot: {type: motor, speed: \"5000 rpm\", torque: req.y, efficiency: eff,\n"
              "        max_torque: \"300 N*m\", peak_power: \"150 kW\", continuous_power: \"80 kW\",\n"
              "        regen_share: 0.1, C: \"10 kJ/K\", coolant: cool, G: \"50 W/K\", T0: \"60 degC\"}\n"
              "simulation: {stop: 600, rtol: 1e-9, atol: 1e-9}\n");
    double tlim = 150e3 / W5000, lo = -0.1 * tlim, t1 = 200 + lo, t2 = 200 + tlim;
    const double at[3] = {100, 300, 550}, want[3] = {lo, 100, tlim};
    for (int i = 0; i < 3; i++) {
        run_to(&f, at[i]);
        assert_float_equal(var(&f, "mot.torque"), want[i], 1e-9);
        check_jacobian_at(&f, "torque request", at[i]);
    }
    run_to(&f, 600);
    double W = W5000 * (lo * t1 + (0.5 * (t2 * t2 - t1 * t1) - 200 * (t2 - t1)) + tlim * (600 - t2));
    assert_float_equal(energy(&f, "mot", "work_out"), W, 1e-6 * fabs(W));
    assert_true(fabs(energy(&f, "balance", "residual")) < 1e-6 * fabs(W));
    finish(&f);
}

/* Derating: a winding held (C huge) at the middle of T_derate..T_max has
 * P_avail = (peak + continuous) / 2 (s(1/2) = 1/2); above T_max only the
 * continuous power is left; full command then gives P_avail at 5000 rpm. */
static void test_motor_derating(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: der\nplugins: [ev]\ntables:\n" MAP "components:\n"
              "  mid: {type: motor, speed: \"5000 rpm\", command: 1, efficiency: eff,\n"
              "        max_torque: \"300 N*m\", peak_power: \"150 kW\", continuous_power: \"80 kW\",\n"
              "        C: \"1e15 J/K\", T0: \"150 degC\", T_derate: \"140 degC\", T_max: \"160 degC\"}\n"
              "  hot: {type: motor, speed: \"5000 rpm\", command: 1, efficiency: eff,\n"
              "        max_torque: \"300 N*m\", peak_power: \"150 kW\", continuous_power: \"80 kW\",\n"
              "        C: \"1e15 J/K\", T0: \"170 degC\", T_derate: \"140 degC\", T_max: \"160 degC\"}\n"
              "  cold: {type: motor, speed: \"5000 rpm\", command: 1, efficiency: eff,\n"
              "        max_torque: \"300 N*m\", peak_power: \"150 kW\", continuous_power: \"80 kW\",\n"
              "        C: \"1e15 J/K\", T0: \"100 degC\", T_derate: \"140 degC\", T_max: \"160 degC\"}\n"
              "simulation: {stop: 1}\n");
    run_to(&f, 1);
    assert_float_equal(var(&f, "mid.P_avail"), 115e3, 1e-3);
    assert_float_equal(var(&f, "mid.power"), 115e3, 1e-3);
    assert_float_equal(var(&f, "hot.power"), 80e3, 1e-3);
    assert_float_equal(var(&f, "cold.power"), 150e3, 1e-3);
    finish(&f);
}

/* A battery driving a motor (its electrical power plus a 2 kW auxiliary
 * load), cells and winding on one coolant volume: the energy CSV closes, the
 * battery's work out is the motor's work in plus the auxiliary's 2 kW. */
#define DRIVE                                                                                \
    "vtm: 1\nname: drive\nplugins: [ev]\n"                                                   \
    "media:\n  coolant: {kind: liquid, rho: \"1040 kg/m^3\", cp: \"3600 J/(kg*K)\"}\n"      \
    "tables:\n" MAP                                                                          \
    "  ocv:\n    x: {unit: \"1\", values: [0, 0.5, 1]}\n    y: {unit: degC, values: [0, 40]}\n" \
    "    z: {unit: V, values: [[3.0, 3.05], [3.6, 3.65], [4.1, 4.2]]}\n"                    \
    "  r:\n    x: {unit: \"1\", values: [0, 1]}\n    y: {unit: degC, values: [0, 40]}\n"      \
    "    z: {unit: mOhm, values: [[3, 1.5], [2, 1]]}\n"                                      \
    "components:\n"                                                                          \
    "  plate: {type: volume, medium: coolant, V: \"2 L\", T0: \"30 degC\", reference: true}\n" \
    "  amb: {type: fixed_temperature, T: \"25 degC\"}\n"                                     \
    "  pc: {type: conductor, a: plate, b: amb, G: \"20 W/K\"}\n"                             \
    "  spd: {type: product, inputs: [time], k: \"10 rpm/s\"}\n"                                    \
    "  load: {type: sum, inputs: [mot.P_elec, \"2 kW\"]}\n"                                  \
    "  cell: {type: battery, power: load.y, ocv: ocv, R: r, capacity: \"60 A*h\", series: 96,\n" \
    "         parallel: 2, C: \"200 kJ/K\", plate: plate, G: \"100 W/K\", SOC0: 0.9, T0: \"30 degC\"}\n" \
    "  mot: {type: motor, speed: spd.y, command: %s, efficiency: eff, max_torque: \"300 N*m\",\n" \
    "        peak_power: \"150 kW\", continuous_power: \"80 kW\", regen_share: 0.1, C: \"10 kJ/K\",\n" \
    "        coolant: plate, G: \"50 W/K\", T0: \"30 degC\", T_derate: \"60 degC\", T_max: \"90 degC\"}\n" \
    "simulation: {stop: 600, rtol: 1e-8, atol: 1e-8}\n"

static void test_drive_energy(void **state)
{
    char text[4096];
    snprintf(text, sizeof text, DRIVE, "0.6");
    fixture f;
    start(&f, text);
    run_to(&f, 600);
    double out = energy(&f, "cell", "work_out"), in = energy(&f, "mot", "work_in");
    assert_float_equal(out, in + 2000 * 600, 1e-6 * out);
    double big = fmax(out, fabs(energy(&f, "cell", "stored")));
    assert_true(fabs(energy(&f, "balance", "residual")) < 1e-7 * big);
    /* the motor crossed from the torque to the power limit (at 150 kW / 300 N*m
     * = 4775 rpm, t = 477 s) and derated as the winding warmed past 60 degC */
    assert_true(var(&f, "mot.T") > 333.15);
    assert_true(var(&f, "mot.P_avail") < 150e3);
    assert_float_equal(var(&f, "mot.torque"), 0.6 * var(&f, "mot.P_avail") / (6000 * M_PI / 30),
                       1e-6);
    finish(&f);
}


/* The drive's Jacobian at three points of three runs: motoring, generating,
 * and turning backwards (command and speed both negative). */
static void test_jacobians(void **state)
{
    const char *cmds[] = {"0.6", "-0.7", "spd2.y"};
    for (int k = 0; k < 3; k++) {
        char text[4096];
        snprintf(text, sizeof text, DRIVE, cmds[k]);
        /* the third: command and speed both negative (reversing, motoring), then
         * speed negative and command positive (braking while rolling back) */
        if (k == 2) {
            char *p = strstr(text, "  spd:");
            const char *rep = "  spd: {type: product, inputs: [time], k: \"-10 rpm/s\"}\n"
                              "  spd2: {type: product, inputs: [time], k: \"-0.001 1/s\"}\n";
            char tail[4096];
            snprintf(tail, sizeof tail, "%s", strchr(p, '\n') + 1);
            snprintf(p, sizeof text - (size_t)(p - text), "%s%s", rep, tail);
        }
        fixture f;
        start(&f, text);
        for (double t = 100; t <= 600; t += 250) {
            run_to(&f, t);
            char what[64];
            snprintf(what, sizeof what, "command %s at %g s", cmds[k], t);
            check_jacobian_at(&f, what, t);
        }
        finish(&f);
    }
}

/* 50 L of coolant (rho 1040, cp 3600: 187.2 kJ/K) chilled at 3 kW for 600 s
 * with the COP a lookup of the coolant temperature (1.5 at 40 degC to 1.1 at
 * 20 degC): T falls at 3000 / 187200 K/s; the compressor power is Q / COP(T);
 * the heat rejected Q + W; the balance closes. (The energy accounts are
 * integrated to an absolute tolerance of 1 J, libvtm/src/solve.c: an account
 * that does not feed back into the states is off by ~150 J over this run,
 * 1.2e-4 of its 1.28 MJ; 3e-4 is the tolerance.) */
static void test_chiller_cop(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: chill\nplugins: [ev]\n"
              "media:\n  coolant: {kind: liquid, rho: \"1040 kg/m^3\", cp: \"3600 J/(kg*K)\"}\n"
              "tables:\n  cop: {x: {unit: degC, values: [20, 40]}, y: {unit: \"1\", values: [1.1, 1.5]}}\n"
              "components:\n"
              "  loop: {type: volume, medium: coolant, V: \"50 L\", T0: \"40 degC\", reference: true}\n"
              "  ch: {type: chiller, node: loop, Q: \"3 kW\", COP: {lookup: cop, x: loop.T}}\n"
              "simulation: {stop: 600, rtol: 1e-10, atol: 1e-10}\n");
    run_to(&f, 600);
    double C = 50e-3 * 1040 * 3600, rate = 3000 / C, T = 313.15 - rate * 600;
    assert_float_equal(var(&f, "loop.T"), T, 1e-6);
    double cop = 1.1 + 0.4 * (T - 293.15) / 20;
    assert_float_equal(var(&f, "ch.COP"), cop, 1e-7);
    assert_float_equal(var(&f, "ch.W"), 3000 / cop, 1e-4);
    assert_float_equal(var(&f, "ch.Q_out"), 3000 + 3000 / cop, 1e-4);
    /* W = Q / COP(T(t)) with COP linear in t: the integral is 3000 ln(cop0/cop1) / (dCOP/dt) */
    double dcop = -0.4 / 20 * rate, W = 3000 * log(cop / 1.5) / dcop;
    assert_float_equal(energy(&f, "ch", "work_in"), W, 3e-4 * W);
    assert_float_equal(energy(&f, "ch", "heat_out"), 3000 * 600 + W, 3e-4 * W);
    assert_true(fabs(energy(&f, "balance", "residual")) < 1e-6 * W);
    finish(&f);
}

/* A 4-way valve between four pressure boundaries: each path passes the flow
 * of its opening o (l + (1 - l) s, s = x^2 (3 - 2 x) crossed, of 1 - x
 * straight) at its pressure drop, q = o z with z sqrt(z^2 + d^2) =
 * dp / c2 (d = 1e-5 m^3/s, solved exactly): a at 2 bar, b 1 bar, c 2 bar,
 * d 2.5 bar, so a -> d and c -> d run backwards. At position 0.3 every path
 * is partly open; at 0 and 1 the closed paths pass their leakage. */
static double path_flow(double dp, double c2, double o)
{
    double a = fabs(dp) / c2, d = 1e-5;
    double z = sqrt((-d * d + sqrt(d * d * d * d + 4 * a * a)) / 2);
    return copysign(o * z * 1000, dp); /* kg/s at 1000 kg/m^3 */
}

static void test_valve4_paths(void **state)
{
    const double xs[3] = {0.3, 0.0, 1.0};
    for (int k = 0; k < 3; k++) {
        char text[2048];
        snprintf(text, sizeof text,
                 "vtm: 1\nname: v4\nplugins: [ev]\n"
                 "media:\n  water: {kind: liquid, rho: \"1000 kg/m^3\", cp: \"4180 J/(kg*K)\"}\n"
                 "components:\n"
                 "  a: {type: boundary, medium: water, p: \"2 bar\", T: \"40 degC\"}\n"
                 "  b: {type: boundary, medium: water, p: \"1 bar\", T: \"30 degC\"}\n"
                 "  c: {type: boundary, medium: water, p: \"2 bar\", T: \"50 degC\"}\n"
                 "  d: {type: boundary, medium: water, p: \"2.5 bar\", T: \"60 degC\"}\n"
                 "  v: {type: valve4, a: a, b: b, c: c, d: d, c2: 1e10, position: %g}\n"
                 "simulation: {stop: 1, rtol: 1e-10, atol: 1e-12}\n",
                 xs[k]);
        fixture f;
        start(&f, text);
        run_to(&f, 1);
        double l = 1e-4, z = 1 - xs[k], os = l + (1 - l) * z * z * (3 - 2 * z);
        double oc = l + (1 - l) * xs[k] * xs[k] * (3 - 2 * xs[k]);
        double want[4] = {path_flow(1e5, 1e10, os), path_flow(-0.5e5, 1e10, os),
                          path_flow(-0.5e5, 1e10, oc), path_flow(1e5, 1e10, oc)};
        const char *vn[4] = {"v.ab.m_flow", "v.cd.m_flow", "v.ad.m_flow", "v.cb.m_flow"};
        for (int i = 0; i < 4; i++)
            assert_float_equal(var(&f, vn[i]), want[i], 1e-7 * fabs(want[0]) + 1e-6 * fabs(want[i]));
        /* heat carried upwind: a -> b at 40 degC, d -> c at 60 degC ...: the balance */
        assert_true(fabs(energy(&f, "balance", "residual")) < 1e-6 * fabs(energy(&f, "b", "advected_out")));
        char what[64];
        snprintf(what, sizeof what, "valve4 at %g", xs[k]);
        check_jacobian_at(&f, what, 1);
        finish(&f);
    }
}

/* Battery coolant 300 -> 320 -> 300 K over 0..100..200 s (hot above 310 K,
 * clear below 305 K: from 50 s to 175 s), powertrain 325 -> 345 -> 325 K over
 * 0..60..120 s (hot above 330 K, clear below 328 K: from 15 s to 111 s):
 * config 0, then 2 (powertrain alone) from 15 s; both hot from 50 s, the
 * battery's margin 0.2 t - 10 K passes the powertrain's 15 - (t - 60)/3 K by
 * the 2 K band at t = 47 / (0.2 + 1/3) = 88.125 s: config 1, kept after the
 * powertrain clears at 111 s; 0 from 175 s. Both hot at the start: the
 * larger margin picks (battery 10 K over powertrain 5 K: config 1). */
static void test_cooling_config(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: cfg\nplugins: [ev]\n"
              "tables:\n"
              "  tb: {x: {unit: s, values: [0, 100, 200]}, y: {unit: K, values: [300, 320, 300]}}\n"
              "  tp: {x: {unit: s, values: [0, 60, 120, 200]}, y: {unit: K, values: [325, 345, 325, 325]}}\n"
              "components:\n"
              "  m: {type: thermal_mass, C: 1, T0: 300}\n"
              "  k: {type: cooling_config, battery: {lookup: tb, x: time}, powertrain: {lookup: tp, x: time},\n"
              "      battery_on: \"310 K\", battery_off: \"305 K\", powertrain_on: \"330 K\", powertrain_off: \"328 K\"}\n"
              "  k2: {type: cooling_config, battery: \"320 K\", powertrain: \"335 K\",\n"
              "       battery_on: \"310 K\", battery_off: \"305 K\", powertrain_on: \"330 K\", powertrain_off: \"328 K\"}\n"
              "simulation: {stop: 200}\n");
    const double t[] = {10, 14.9, 15.1, 49.9, 50.1, 88.0, 88.25, 110.9, 111.1, 174.9, 175.1, 200};
    const int want[] = {0, 0, 2, 2, 2, 2, 1, 1, 1, 1, 0, 0};
    const int bh[] = {0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 0, 0};
    for (int i = 0; i < 12; i++) {
        run_to(&f, t[i]);
        if ((int)var(&f, "k.config") != want[i] || (int)var(&f, "k.battery_hot") != bh[i])
            fail_msg("at %g s: config %g (want %d), battery_hot %g (want %d)", t[i],
                     var(&f, "k.config"), want[i], var(&f, "k.battery_hot"), bh[i]);
        assert_int_equal((int)var(&f, "k2.config"), 1);
    }
    finish(&f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_battery_constant_power),
        cmocka_unit_test(test_battery_charging),
        cmocka_unit_test(test_battery_beyond_max),
        cmocka_unit_test(test_motor_map_point),
        cmocka_unit_test(test_motor_generating),
        cmocka_unit_test(test_motor_torque_request),
        cmocka_unit_test(test_motor_derating),
        cmocka_unit_test(test_drive_energy),
        cmocka_unit_test(test_jacobians),
        cmocka_unit_test(test_chiller_cop),
        cmocka_unit_test(test_valve4_paths),
        cmocka_unit_test(test_cooling_config),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
