/*
 * test_vehicle -- the types of plugins/vehicle against closed forms, with
 * their analytic Jacobians checked against finite differences:
 * vehicle: a coast-down with aero and rolling resistance only (v(t) and the
 * stopping distance in closed form), a braked vehicle held on an 8 % grade for
 * an hour (no creep) and the same with too little brake (rolls back at the
 * closed-form rate), a frictionless climb up a road table (turns round at v0^2/2g
 * and comes back), headwind; driver: the UDDS cycle of models/vehicle_udds
 * (tracking error, energy balance, the distance of the cycle, the gearbox's
 * P_in = P_out + Q at every second); gearbox: the tractor's power shift
 * transmission of seed 002 (appendix B1 ratios and efficiencies, B2 windage) in
 * 9th gear at 2200 rpm, driving and braking, a reverse gear with windage on the
 * input shaft; final_drive with seed 002 Table 13's rear values;
 * shift_schedule: a speed ramp up and down (the shifts at the up and down
 * speeds, the hysteresis between them); retarder: a demand over its cap, the
 * fade at low speed, and braking a truck downhill with the energy closed.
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

#define G0 9.80665

/* |a - b| <= tol in double precision (cmocka's assert_float_equal compares floats) */
#define assert_near(a, b, tol)                                                              \
    do {                                                                                   \
        double a_ = (a), b_ = (b), t_ = (tol);                                             \
        if (!(fabs(a_ - b_) <= t_))                                                        \
            fail_msg("%s = %.12g, want %.12g within %.3g", #a, a_, b_, t_);                \
    } while (0)

/* The model's analytic Jacobian against finite differences at its state. */
static void check_jacobian(fixture *f, const char *what)
{
    vtm_sim *s = f->sim;
    int n = s->n;
    double *y = malloc(sizeof(double) * n), *yp = malloc(sizeof(double) * n);
    memcpy(y, vtm__sim_y(s), sizeof(double) * n);
    memcpy(yp, vtm__sim_yp(s), sizeof(double) * n);
    assert_int_equal(jaccheck(s, vtm_sim_time(s), y, yp, what), 0);
    free(y);
    free(yp);
}

/* heat_in + work_in - heat_out - stored over the run, and the largest term. */
static double balance(fixture *f, double *largest)
{
    int n = vtm_sim_energy_count(f->sim);
    double sum = 0;
    *largest = 0;
    for (int i = 0; i < n; i++) {
        const char *c, *k;
        double j;
        vtm_sim_energy_row(f->sim, i, &c, &k, &j);
        double sg = !strcmp(k, "heat_in") || !strcmp(k, "work_in") || !strcmp(k, "fuel") ? 1
                    : !strcmp(k, "transfer")                                          ? 0
                                                                                       : -1;
        sum += sg * j;
        if (sg && strcmp(k, "stored") && fabs(j) > *largest)
            *largest = fabs(j);
    }
    return sum;
}

/* m dv/dt = -(Crr m g + k v^2), k = rho CdA / 2: with a = Crr g, b = k/m,
 * v = sqrt(a/b) tan(th0 - sqrt(ab) t), th0 = atan(v0 sqrt(b/a)); it stops at
 * t_s = th0/sqrt(ab) after x_s = -ln(cos th0)/b. */
static void test_coast_down(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: coast\nplugins: [vehicle]\ncomponents:\n"
              "  car: {type: vehicle, mass: \"1500 kg\", Crr: 0.01, CdA: \"0.7 m^2\", v0: \"30 m/s\"}\n"
              "simulation: {stop: 400, rtol: 1e-9, atol: 1e-9}\n");
    double a = 0.01 * G0, b = 0.5 * 1.2 * 0.7 / 1500, th0 = atan(30 * sqrt(b / a));
    double ts = th0 / sqrt(a * b), xs = -log(cos(th0)) / b;
    run_to(&f, 100);
    double th = th0 - sqrt(a * b) * 100;
    assert_near(var(&f, "car.v"), sqrt(a / b) * tan(th), 1e-6);
    assert_near(var(&f, "car.x"), (log(cos(th)) - log(cos(th0))) / b, 1e-5);
    assert_near(var(&f, "car.F_roll"), 0.01 * 1500 * G0, 1e-9);
    check_jacobian(&f, "coasting");
    run_to(&f, 400);
    assert_true(ts > 190 && ts < 195);
    assert_near(var(&f, "car.x"), xs, 1e-4);
    assert_near(var(&f, "car.moving"), 0, 0);
    assert_true(fabs(var(&f, "car.v")) < 1e-12);
    check_jacobian(&f, "stopped");
    double big, res = balance(&f, &big);
    assert_near(energy(&f, "car", "stored"), -0.5 * 1500 * 900, 1e-3);
    assert_true(fabs(res) < 1e-6 * big);
    finish(&f);
}

/* 8 % grade, sin a = 0.08/sqrt(1.0064); 2 kN of brake hold the car (the
 * grade pulls 1173 N, rolling resistance holds another 147 N): after an hour
 * it has not moved. With 1 kN it rolls back at
 * a = (m g sin a - F_b - Crr m g cos a)/m. */
static void test_hill_hold(void **state)
{
    const char *fmt = "vtm: 1\nname: hill\nplugins: [vehicle]\ncomponents:\n"
                      "  car: {type: vehicle, mass: \"1500 kg\", Crr: 0.01, CdA: \"0.7 m^2\", "
                      "grade: 0.08, brake_force: \"%s\"}\n"
                      "simulation: {stop: 3600, rtol: 1e-8, atol: 1e-8}\n";
    char text[1024];
    double sa = 0.08 / sqrt(1.0064), ca = 1 / sqrt(1.0064);
    fixture f;
    snprintf(text, sizeof text, fmt, "2 kN");
    start(&f, text);
    run_to(&f, 3600);
    assert_true(fabs(var(&f, "car.x")) < 1e-12);
    assert_true(fabs(var(&f, "car.v")) < 1e-12);
    assert_near(var(&f, "car.moving"), 0, 0);
    /* the static friction takes the grade force */
    assert_near(var(&f, "car.F_brake"), -1500 * G0 * sa, 1e-6);
    assert_near(var(&f, "car.grade"), 0.08, 1e-12);
    check_jacobian(&f, "held on a hill");
    finish(&f);

    snprintf(text, sizeof text, fmt, "1 kN");
    start(&f, text);
    run_to(&f, 4);
    double a = (1500 * G0 * sa - 1000 - 0.01 * 1500 * G0 * ca) / 1500;
    assert_near(var(&f, "car.moving"), -1, 0);
    /* aero drag is 0.42 v^2: at 0.07 m/s a 1e-6 m/s^2 effect */
    assert_near(var(&f, "car.v"), -a * 4, 1e-5);
    assert_near(var(&f, "car.elevation"), -0.5 * a * 16 * sa, 1e-5);
    check_jacobian(&f, "rolling back");
    double big, res = balance(&f, &big);
    assert_true(fabs(res) < 1e-6 * big);
    finish(&f);
}

/* A frictionless car (Crr = 0, CdA = 0) runs up a 5 % road table at 20 m/s:
 * it climbs to z = v0^2/(2g) and rolls back to x = 0 at -20 m/s, after
 * 2 v0/(g sin a); the window smooths only the kinks of the table (none
 * within the climb). Then a table with a kink: the energy still closes. */
static void test_road_table(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: climb\nplugins: [vehicle]\n"
              "tables:\n  hill: {x: {unit: m, values: [-1000, 0, 1000]}, "
              "y: {unit: m, values: [-50, 0, 50]}, extrapolation: linear}\n"
              "components:\n"
              "  car: {type: vehicle, mass: \"1000 kg\", Crr: 0, CdA: \"0 m^2\", road: hill, "
              "v0: \"20 m/s\"}\n"
              "simulation: {stop: 100, rtol: 1e-10, atol: 1e-10}\n");
    double sa = 0.05, tu = 20 / (G0 * sa);
    run_to(&f, tu / 2);
    check_jacobian(&f, "on a road table");
    run_to(&f, tu);
    assert_true(fabs(var(&f, "car.v")) < 1e-6);
    assert_near(var(&f, "car.elevation"), 400 / (2 * G0), 1e-6);
    assert_near(var(&f, "car.x"), 400 / (2 * G0 * sa), 1e-4);
    run_to(&f, 2 * tu);
    assert_near(var(&f, "car.moving"), -1, 0);
    assert_near(var(&f, "car.v"), -20, 1e-6);
    assert_true(fabs(var(&f, "car.x")) < 1e-4);
    finish(&f);

    /* flat, then 6 % up from 100 m: window 10 m; brakes at first, a headwind */
    start(&f, "vtm: 1\nname: kink\nplugins: [vehicle]\n"
              "tables:\n  road: {x: {unit: m, values: [0, 100, 2000]}, "
              "y: {unit: m, values: [0, 0, 114]}}\n"
              "components:\n"
              "  push: {type: sum, inputs: [\"800 N\"]}\n"
              "  car: {type: vehicle, mass: \"1200 kg\", Crr: 0.01, CdA: \"0.6 m^2\", road: road, "
              "force: push.y, wind: \"5 m/s\", v0: \"10 m/s\"}\n"
              "simulation: {stop: 60, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 8);
    /* within the window around the kink the slope rises linearly over 10 m */
    double x = var(&f, "car.x");
    assert_true(x > 95 && x < 105);
    double s = 0.06 * (x + 5 - 100) / 10;
    assert_near(var(&f, "car.grade"), s / sqrt(1 - s * s), 1e-9);
    check_jacobian(&f, "a push and a headwind");
    run_to(&f, 60);
    double big, res = balance(&f, &big);
    assert_true(var(&f, "car.x") > 200);
    /* the road is 6 % beyond the window: the climb is the table's */
    assert_near(var(&f, "car.elevation"), 0.06 * (var(&f, "car.x") - 100), 1e-3);
    assert_true(fabs(res) < 1e-6 * big);
    finish(&f);
}

/* The PI driver on UDDS (models/vehicle_udds): within 2 km/h of the cycle
 * at every second, the cycle's 11.99 km (EPA: 7.45 mi), the energy balance
 * closed; Jacobians at instants of every pedal mode. */
static void test_driver_udds(void **state)
{
    fixture f;
    FILE *fp = fopen("../models/vehicle_udds/model.yaml", "rb");
    assert_non_null(fp);
    static char text[1 << 16];
    size_t len = fread(text, 1, sizeof text - 1, fp);
    fclose(fp);
    text[len] = 0;
    start_in(&f, text, "../models/vehicle_udds");
    double worst = 0, sq = 0;
    int seen[5] = {0}, n = 0;
    for (int t = 1; t <= 1369; t++) {
        run_to(&f, t);
        double e = fabs(var(&f, "driver.e")) * 3.6;
        worst = fmax(worst, e);
        sq += e * e;
        n++;
        /* the gearbox from its shafts: engine torque x input speed = output torque x
         * output speed + heat */
        double P_in = var(&f, "engine.y") * var(&f, "gearbox.speed_in");
        double P_out = var(&f, "gearbox.torque_out") * var(&f, "final.speed_in");
        /* the shaft speeds are unknowns, solved to the tolerance */
        assert_near(P_in, P_out + var(&f, "gearbox.Q"), 1e-6 * fabs(P_in) + 1e-3);
        assert_true(var(&f, "gearbox.Q") >= -1e-6 && var(&f, "final.Q") >= -1e-6);
        double u = var(&f, "driver.u"), acc = var(&f, "driver.accel"), brk = var(&f, "driver.brake");
        assert_true(acc >= 0 && acc <= 1 && brk >= 0 && brk <= 1 && acc * brk == 0);
        int k = u > 1 ? 4 : u > 0.01 ? 3 : u >= -0.01 ? 2 : u >= -1 ? 1 : 0;
        if (!seen[k] || t % 200 == 0) {
            seen[k] = 1;
            char what[64];
            snprintf(what, sizeof what, "UDDS at %d s (pedal mode %d)", t, k);
            check_jacobian(&f, what);
        }
    }
    print_message("driver on UDDS: worst %.3f km/h, rms %.3f km/h\n", worst, sqrt(sq / n));
    assert_true(worst < 2.0);
    assert_true(sqrt(sq / n) < 0.5);
    assert_true(seen[1] && seen[2] && seen[3]);
    assert_near(var(&f, "car.x"), 11990, 15);
    double big, res = balance(&f, &big);
    assert_true(fabs(res) < 1e-5 * big);
    finish(&f);
}


/* A tailwind of 10 m/s behind a car at 5 m/s pushes it (u = v + w < 0): the
 * aero row is negative, the balance closes, the Jacobian holds there. */
static void test_tailwind(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: tail\nplugins: [vehicle]\ncomponents:\n"
              "  car: {type: vehicle, mass: \"1000 kg\", Crr: 0.001, CdA: \"1 m^2\", "
              "wind: \"-10 m/s\", v0: \"5 m/s\"}\n"
              "simulation: {stop: 20, rtol: 1e-9, atol: 1e-9}\n");
    /* a = (0.6 (10 - v)^2 - 9.80665) / 1000 > 0 at 5 m/s */
    assert_near(var(&f, "car.a"), (0.6 * 25 - 9.80665) / 1000, 1e-12);
    check_jacobian(&f, "tailwind");
    run_to(&f, 20);
    assert_true(var(&f, "car.v") > 5);
    assert_true(energy(&f, "car.aero", "heat_out") < 0);
    double big, res = balance(&f, &big);
    assert_true(fabs(res) < 1e-7 * big);
    finish(&f);
}

/* The driver's feed-forward: at 20 m/s on the flat the road load is
 * Crr m g + rho/2 CdA v^2 = 132.4 + 156 N; with 5 kN per pedal and a dead band
 * of 0.01 the command that holds it is u = 0.01 + 0.99 F / 5000. Given as the
 * feed-forward, the speed stays at 20 m/s and the integral at 0. */
static void test_driver_feedforward(void **state)
{
    double F = 0.009 * 1500 * G0 + 0.6 * 0.65 * 400, u = 0.01 + 0.99 * F / 5000;
    char text[2048];
    snprintf(text, sizeof text,
             "vtm: 1\nname: ff\nplugins: [vehicle]\ncomponents:\n"
             "  driver: {type: driver, target: \"20 m/s\", measured: car.v, kp: \"1 s/m\", "
             "ki: \"0.5 1/m\", feedforward: %.17g}\n"
             "  traction: {type: gain, input: driver.accel, k: \"5000 N\"}\n"
             "  car: {type: vehicle, mass: \"1500 kg\", Crr: 0.009, CdA: \"0.65 m^2\", "
             "force: traction.y, v0: \"20 m/s\"}\n"
             "simulation: {stop: 100, rtol: 1e-9, atol: 1e-9}\n",
             u);
    fixture f;
    start(&f, text);
    run_to(&f, 100);
    assert_near(var(&f, "car.v"), 20, 1e-7);
    assert_near(var(&f, "driver.I"), 0, 1e-7);
    assert_near(var(&f, "car.P_traction"), F * 20, 1e-4);
    check_jacobian(&f, "driver with feed-forward");
    finish(&f);
}

/* Anti-windup: a target of 30 m/s that a car with 500 N reaches only slowly holds
 * the accelerator at 1 for a minute; the tracking term keeps the command
 * within Tt (ki e + kp de/dt) = 0.01 s x 3/s of the limit (|u - 1| < 0.05
 * while saturated, where a free integrator would have wound up to ki e t ~
 * 100), so when the target drops to 10 m/s the brake comes on at once. */
static void test_driver_windup(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: windup\nplugins: [vehicle]\n"
              "tables:\n  tgt: {x: {unit: s, values: [0, 60, 60.001, 200]}, "
              "y: {unit: m/s, values: [30, 30, 10, 10]}}\n"
              "components:\n"
              "  target: {type: lookup, table: tgt, x: time}\n"
              "  driver: {type: driver, target: target.y, measured: car.v, kp: \"0.2 s/m\", "
              "ki: \"0.1 1/m\"}\n"
              "  traction: {type: gain, input: driver.accel, k: \"500 N\"}\n"
              "  brakes: {type: gain, input: driver.brake, k: \"8000 N\"}\n"
              "  car: {type: vehicle, mass: \"1500 kg\", Crr: 0.009, CdA: \"0.65 m^2\", "
              "force: traction.y, brake_force: brakes.y}\n"
              "simulation: {stop: 200, rtol: 1e-8, atol: 1e-8}\n");
    for (int t = 5; t <= 60; t += 5) {
        run_to(&f, t);
        assert_near(var(&f, "driver.accel"), 1, 0);
        assert_true(fabs(var(&f, "driver.u") - 1) < 0.05);
    }
    check_jacobian(&f, "accelerator held at its limit");
    double v60 = var(&f, "car.v");
    assert_true(v60 > 12 && v60 < 20);
    run_to(&f, 61);
    assert_true(var(&f, "driver.brake") > 0);
    run_to(&f, 200);
    assert_near(var(&f, "car.v"), 10, 0.01);
    finish(&f);
}

/* A gear signal that is not a step (a ramp from 1 to 3 in 10 s): the ratio
 * changes at the instants it passes 1.5 and 2.5, and only there. */
static void test_gear_from_ramp(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: ramp\nplugins: [vehicle]\n"
              "tables:\n  g: {x: {unit: s, values: [0, 10]}, y: {unit: 1, values: [1, 3]}}\n"
              "components:\n"
              "  gear: {type: lookup, table: g, x: time}\n"
              "  gb: {type: gearbox, gear: gear.y, ratios: [3, 2, 1], torque: \"10 N*m\", "
              "speed: \"10 rad/s\"}\n"
              "simulation: {stop: 10}\n");
    const double at[] = {0, 2.4999, 2.5001, 7.4999, 7.5001, 10}, r[] = {3, 3, 2, 2, 1, 1};
    for (int i = 0; i < 6; i++) {
        if (at[i] > 0)
            run_to(&f, at[i]);
        assert_near(var(&f, "gb.ratio"), r[i], 0);
        assert_near(var(&f, "gb.speed_in"), 10 * r[i], 1e-6);
        assert_near(var(&f, "gb.gear"), r[i] == 3 ? 1 : r[i] == 2 ? 2 : 3, 0);
    }
    finish(&f);
}

/* A real trip with grade (FASTSim's TSDC 42648: speed and grade against
 * time, the grade an input column): the car climbs what the recording
 * climbs, the trapezoidal integral of v g / sqrt(1 + g^2) of its samples
 * (28.85 m over 300 s), within 0.5 m; the driver within 3 km/h of a trip
 * with harder accelerations than UDDS's; the balance closed. */
static void test_trip_with_grade(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: tsdc\nplugins: [vehicle]\n"
              "inputs:\n  cycle: {file: ../data/cycles/fastsim_TSDC_tripno_42648_cycle.csv, "
              "time: {column: time_s, unit: s}, columns: {speed: {column: speed_mps, unit: m/s}, "
              "grade: {column: grade, unit: 1}}}\n"
              "components:\n"
              "  driver: {type: driver, target: cycle.speed, measured: car.v, kp: \"1 s/m\", "
              "ki: \"0.5 1/m\"}\n"
              "  traction: {type: gain, input: driver.accel, k: \"5000 N\"}\n"
              "  brakes: {type: gain, input: driver.brake, k: \"12000 N\"}\n"
              "  car: {type: vehicle, mass: \"1500 kg\", Crr: 0.009, CdA: \"0.65 m^2\", "
              "grade: cycle.grade, force: traction.y, brake_force: brakes.y}\n"
              "simulation: {stop: 300, rtol: 1e-7, atol: 1e-7}\n");
    FILE *fp = fopen("../data/cycles/fastsim_TSDC_tripno_42648_cycle.csv", "r");
    assert_non_null(fp);
    char line[256];
    double t0 = 0, f0 = 0, z = 0, worst = 0;
    int first = 1;
    assert_non_null(fgets(line, sizeof line, fp)); /* header */
    while (fgets(line, sizeof line, fp)) {
        double t, v, g, kmh;
        if (sscanf(line, "%lf,%lf,%lf,%lf", &t, &v, &g, &kmh) != 4 || t > 300)
            break;
        double fz = v * g / sqrt(1 + g * g);
        if (!first)
            z += 0.5 * (fz + f0) * (t - t0);
        first = 0;
        t0 = t;
        f0 = fz;
    }
    fclose(fp);
    for (int t = 1; t <= 300; t++) {
        run_to(&f, t);
        worst = fmax(worst, fabs(var(&f, "driver.e")) * 3.6);
    }
    assert_near(z, 28.85, 0.01);
    assert_near(var(&f, "car.elevation"), z, 0.5);
    assert_true(worst < 3.0);
    check_jacobian(&f, "a trip with grade");
    double big, res = balance(&f, &big);
    assert_true(fabs(res) < 1e-6 * big);
    finish(&f);
}

/* Seed 002 appendix B1: the PST's forward gears, output over input speed, and
 * their efficiencies. */
#define PST_RATIOS "[0.0863, 0.1156, 0.1538, 0.2061, 0.2311, 0.2664, 0.3095, 0.3569, 0.4121, " \
                   "0.4751, 0.5519, 0.6364, 0.75, 1.0045, 1.3374, 1.7913]"
#define PST_EFF "[0.951, 0.951, 0.951, 0.951, 0.97, 0.97, 0.97, 0.97, 0.97, 0.97, 0.97, 0.97, " \
                "0.97, 0.97, 0.97, 0.97]"

/* The PST in 9th gear (the axle test's, seed 002) with the engine at
 * 2200 rpm: output 0.4121 x 2200 = 906.62 rpm; 500 N*m in. Gear heat
 * (1 - eta) P_in (eq. 3), windage T_w w (eq. 4) with T_w interpolated in B2
 * between 500 and 1000 rpm; all of it into the oil: T rises by Q t / C. */
static void test_gearbox_pst(void **state)
{
    const char *fmt = "vtm: 1\nname: pst\nplugins: [vehicle]\n"
                      "tables:\n  wd3: {file: ../data/tables/pst_windage.csv, x_unit: rpm, "
                      "y_unit: N*m}\n"
                      "components:\n"
                      "  oil: {type: thermal_mass, C: \"20 kJ/K\", T0: \"300 K\"}\n"
                      "  pst: {type: gearbox, gear: 9, ratios: " PST_RATIOS ", ratio_of: out_in, "
                      "efficiency: " PST_EFF ", windage: wd3, torque: \"%s\", "
                      "speed: \"906.62 rpm\", oil: oil}\n"
                      "simulation: {stop: 100, rtol: 1e-9, atol: 1e-9}\n";
    char text[2048];
    double rpm = M_PI / 30, w_in = 2200 * rpm, w_out = 906.62 * rpm, r = 1 / 0.4121, eta = 0.97;
    double Tw = 4.78 + (9.56 - 4.78) * (906.62 - 500) / 500, Pw = Tw * w_out;
    for (int braking = 0; braking < 2; braking++) {
        double T = braking ? -500 : 500, P_in = T * w_in;
        double T_out = (braking ? r * T / eta : r * T * eta) - Tw;
        double Q = (braking ? (1 / eta - 1) * -P_in : (1 - eta) * P_in) + Pw;
        snprintf(text, sizeof text, fmt, braking ? "-500 N*m" : "500 N*m");
        fixture f;
        start(&f, text);
        run_to(&f, 100);
        assert_near(var(&f, "pst.gear"), 9, 0);
        assert_near(var(&f, "pst.speed_in"), w_in, 1e-9 * w_in);
        assert_near(var(&f, "pst.Q_windage"), Pw, 1e-9 * Pw);
        assert_near(var(&f, "pst.torque_out"), T_out, 1e-9 * fabs(T_out));
        assert_near(var(&f, "pst.Q"), Q, 1e-9 * Q);
        assert_near(var(&f, "pst.P_in") - var(&f, "pst.P_out"), Q, 1e-9 * Q);
        assert_near(var(&f, "oil.T"), 300 + Q * 100 / 20000, 1e-6);
        assert_near(energy(&f, "pst", "work_in"), Q * 100, 1e-6 * Q * 100);
        check_jacobian(&f, braking ? "PST braking" : "PST driving");
        finish(&f);
    }
    /* driving, 9th gear: 3456 W of gear heat and 823 W of windage (seed 002 eq. 3, 4) */
    assert_near((1 - eta) * 500 * w_in, 3455.7, 0.1);
    assert_near(Pw, 822.9, 0.1);
}

/* A reverse gear (ratio -3) backing up at 50 rad/s of the output, windage on
 * the input shaft (150 rad/s): T_w at the output = T_wi(150) |r| sign(w_out);
 * no oil node: the heat leaves (heat_out = work_in). The final drive of seed
 * 002 Table 13 (rear: 6.4286, 0.975) in front of it. */
static void test_reverse_and_final_drive(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: rev\nplugins: [vehicle]\n"
              "tables:\n  wd: {x: {unit: rad/s, values: [0, 100, 200]}, "
              "y: {unit: N*m, values: [0, 2, 6]}}\n"
              "components:\n"
              "  gb: {type: gearbox, gear: 1, ratios: [-3, 2], efficiency: [0.95], windage: wd, "
              "windage_shaft: input, torque: \"100 N*m\", speed: fd.speed_in}\n"
              "  fd: {type: final_drive, ratio: 6.4286, efficiency: 0.975, torque: gb.torque_out, "
              "speed: \"-7.777746 rad/s\"}\n"
              "simulation: {stop: 10}\n");
    run_to(&f, 10);
    double w_out = -7.777746 * 6.4286, w_in = -3 * w_out, Twi = 2 + 4 * (w_in - 100) / 100;
    double T_out = -3 * 0.95 * 100 - Twi * 3 * -1;
    assert_near(var(&f, "gb.speed_in"), w_in, 1e-9 * w_in);
    assert_near(var(&f, "gb.torque_out"), T_out, 1e-9 * fabs(T_out));
    assert_near(var(&f, "gb.Q"), 0.05 * 100 * w_in + Twi * w_in, 1e-8 * 100 * w_in);
    /* the final drive: the gearbox's torque, opposing its speed? T_out < 0 with
     * w < 0 drives: 6.4286 x 0.975 x T */
    assert_near(var(&f, "fd.torque_out"), 6.4286 * 0.975 * T_out, 1e-9 * fabs(T_out) * 7);
    double Qf = 0.025 * T_out * w_out;
    assert_near(var(&f, "fd.Q"), Qf, 1e-8 * fabs(Qf));
    assert_near(energy(&f, "fd", "heat_out"), energy(&f, "fd", "work_in"), 1e-9);
    assert_near(energy(&f, "gb", "heat_out"), 10 * var(&f, "gb.Q"), 1e-6 * var(&f, "gb.Q"));
    check_jacobian(&f, "reverse gear, windage on the input shaft");
    finish(&f);
}

/* Speed 0 -> 100 km/h in 100 s and back: up at 15, 30, 50, 70 km/h, down at
 * 60, 40, 22, 10 km/h (t = 200 - v). At 25 km/h the gear is 2 rising and 3
 * falling. */
static void test_shift_hysteresis(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: shift\nplugins: [vehicle]\n"
              "tables:\n  tri: {x: {unit: s, values: [0, 100, 200]}, "
              "y: {unit: km/h, values: [0, 100, 0]}}\n"
              "components:\n"
              "  v: {type: lookup, table: tri, x: time}\n"
              "  shift: {type: shift_schedule, speed: v.y, up: [\"15 km/h\", \"30 km/h\", "
              "\"50 km/h\", \"70 km/h\"], down: [\"10 km/h\", \"22 km/h\", \"40 km/h\", "
              "\"60 km/h\"]}\n"
              "  blk: {type: thermal_mass, C: 1, T0: 300}\n"
              "simulation: {stop: 200}\n");
    const double up[] = {15, 30, 50, 70}, down[] = {10, 22, 40, 60};
    assert_near(var(&f, "shift.gear"), 1, 0);
    for (int k = 0; k < 4; k++) {
        run_to(&f, up[k] - 1e-3);
        assert_near(var(&f, "shift.gear"), k + 1, 0);
        run_to(&f, up[k] + 1e-3);
        assert_near(var(&f, "shift.gear"), k + 2, 0);
    }
    run_to(&f, 100);
    assert_near(var(&f, "shift.gear"), 5, 0);
    for (int k = 3; k >= 0; k--) {
        run_to(&f, 200 - down[k] - 1e-3);
        assert_near(var(&f, "shift.gear"), k + 2, 0);
        run_to(&f, 200 - down[k] + 1e-3);
        assert_near(var(&f, "shift.gear"), k + 1, 0);
    }
    finish(&f);
    /* between the thresholds: the way it came decides */
    start(&f, "vtm: 1\nname: shift\nplugins: [vehicle]\n"
              "tables:\n  tri: {x: {unit: s, values: [0, 100, 200]}, "
              "y: {unit: km/h, values: [0, 100, 0]}}\n"
              "components:\n"
              "  v: {type: lookup, table: tri, x: time}\n"
              "  shift: {type: shift_schedule, speed: v.y, up: [\"15 km/h\", \"30 km/h\"], "
              "down: [\"10 km/h\", \"22 km/h\"]}\n"
              "  blk: {type: thermal_mass, C: 1, T0: 300}\n"
              "simulation: {stop: 200}\n");
    run_to(&f, 25);
    assert_near(var(&f, "shift.gear"), 2, 0);
    run_to(&f, 175);
    assert_near(var(&f, "shift.gear"), 3, 0);
    finish(&f);
}

/* Thresholds that are signals: the 1-2 up speed a lookup of the pedal
 * (15 km/h released, 25 km/h at full pedal: a kick-down schedule). The
 * pedal is 1 from 0 to 40 s, then 0; speed rises 1 km/h per second. At full
 * pedal it shifts at 25 km/h (t = 25 s), not at 15. */
static void test_shift_kickdown(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: kick\nplugins: [vehicle]\n"
              "tables:\n"
              "  ramp: {x: {unit: s, values: [0, 100]}, y: {unit: km/h, values: [0, 100]}}\n"
              "  pedal_t: {x: {unit: s, values: [0, 40, 40.001, 100]}, y: {unit: 1, values: [1, 1, 0, 0]}}\n"
              "  up12: {x: {unit: 1, values: [0, 1]}, y: {unit: km/h, values: [15, 25]}}\n"
              "components:\n"
              "  v: {type: lookup, table: ramp, x: time}\n"
              "  pedal: {type: lookup, table: pedal_t, x: time}\n"
              "  shift: {type: shift_schedule, speed: v.y, up: [{lookup: up12, x: pedal.y}, "
              "\"60 km/h\"], down: [\"10 km/h\", \"40 km/h\"]}\n"
              "  blk: {type: thermal_mass, C: 1, T0: 300}\n"
              "simulation: {stop: 100}\n");
    run_to(&f, 24.999);
    assert_near(var(&f, "shift.gear"), 1, 0);
    run_to(&f, 25.001);
    assert_near(var(&f, "shift.gear"), 2, 0);
    run_to(&f, 59.999);
    assert_near(var(&f, "shift.gear"), 2, 0);
    run_to(&f, 60.001);
    assert_near(var(&f, "shift.gear"), 3, 0);
    finish(&f);
}

/* Demand 4 kW/s x t against a 250 kW cap: the coolant gets
 * 250k^2/(2 x 4k) + 250k (100 - 62.5) = 17.1875 MJ in 100 s; at 2.5 m/s with a
 * fade speed of 5 m/s it gets s(0.5) = 1/2 of that, and the force is P / v. */
static void test_retarder(void **state)
{
    const char *fmt = "vtm: 1\nname: ret\nplugins: [vehicle]\n"
                      "tables:\n  ramp: {x: {unit: s, values: [0, 100]}, "
                      "y: {unit: kW, values: [0, 400]}}\n"
                      "components:\n"
                      "  coolant: {type: thermal_mass, C: \"100 kJ/K\", T0: \"300 K\"}\n"
                      "  demand: {type: lookup, table: ramp, x: time}\n"
                      "  ret: {type: retarder, demand: demand.y, max_power: \"250 kW\", "
                      "node: coolant%s}\n"
                      "simulation: {stop: 100, rtol: 1e-9, atol: 1e-9}\n";
    char text[2048];
    for (int fade = 0; fade < 2; fade++) {
        snprintf(text, sizeof text, fmt, fade ? ", speed: \"2.5 m/s\", fade_speed: \"5 m/s\"" : "");
        fixture f;
        start(&f, text);
        run_to(&f, 50);
        double s = fade ? 0.5 : 1;
        assert_near(var(&f, "ret.P"), 200e3 * s, 1e-6);
        assert_near(var(&f, "ret.limited"), 0, 0);
        check_jacobian(&f, "retarder below its cap");
        run_to(&f, 100);
        double E = (250e3 * 250e3 / 8e3 + 250e3 * 37.5) * s;
        assert_near(var(&f, "ret.Q"), 250e3 * s, 1e-6);
        assert_near(var(&f, "ret.limited"), 1, 0);
        assert_near(var(&f, "coolant.T"), 300 + E / 1e5, 1e-5);
        assert_near(energy(&f, "ret", "work_in"), E, 1e-6 * E);
        if (fade)
            assert_near(var(&f, "ret.force"), 250e3 * s / 2.5, 1e-6);
        check_jacobian(&f, "retarder at its cap");
        finish(&f);
    }
}

/* A 20 t truck rolls down a 6 % grade from 15 m/s; the retarder's demand is
 * the grade's pull at its speed (m g sin a v), capped at 150 kW, its force
 * taken off the traction. At 15 m/s the pull is 176 kW: the cap holds and
 * the truck gathers speed; the retarder's heat is the coolant's, the
 * vehicle's work_in is minus the same, and the balance closes. */
static void test_retarder_downhill(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: downhill\nplugins: [vehicle]\n"
              "components:\n"
              "  coolant: {type: thermal_mass, C: \"200 kJ/K\", T0: \"350 K\"}\n"
              "  pull: {type: product, inputs: [truck.v, \"11754 N\"]}\n"
              "  ret: {type: retarder, demand: pull.y, max_power: \"150 kW\", node: coolant, "
              "speed: truck.v, fade_speed: \"3 m/s\"}\n"
              "  back: {type: gain, input: ret.force, k: -1}\n"
              "  truck: {type: vehicle, mass: \"20000 kg\", Crr: 0.006, CdA: \"6 m^2\", "
              "grade: -0.06, force: back.y, v0: \"15 m/s\"}\n"
              "simulation: {stop: 60, rtol: 1e-9, atol: 1e-9}\n");
    run_to(&f, 30);
    assert_near(var(&f, "ret.limited"), 1, 0);
    assert_near(var(&f, "ret.force"), 150e3 / var(&f, "truck.v"), 1e-6);
    check_jacobian(&f, "retarder holding a truck downhill");
    run_to(&f, 60);
    double Er = energy(&f, "ret", "work_in");
    assert_near(Er, 150e3 * 60, 1e-3);
    assert_near(energy(&f, "truck", "work_in"), -Er, 1e-6 * Er);
    assert_near(energy(&f, "coolant", "stored"), Er, 1e-6 * Er);
    double big, res = balance(&f, &big);
    assert_true(fabs(res) < 1e-6 * big);
    finish(&f);
}

/* A 40 t truck at rest on a 6 % grade, its engine pulling through a gear
 * (14.9 x 3.08, 0.5 m wheels: 91.8 N per N*m at rest) against 23.5 kN of
 * grade and 2.35 kN of rolling resistance. With 240 N*m (22.0 kN) it stays;
 * with 229 N*m (21.0 kN) it rolls back, the gears' factor rising from 1
 * towards 1/eta as they turn backwards, until the traction balances at a
 * creep within the blend (|v| < 1 cm/s): no stick-slip chatter, no events. */
static void test_truck_pulling_on_hill(void **state)
{
    const char *fmt = "vtm: 1\nname: hillpull\nplugins: [vehicle]\ncomponents:\n"
                      "  gearbox: {type: gearbox, gear: 1, ratios: [14.9], efficiency: [0.97], "
                      "torque: \"%d N*m\", speed: final.speed_in}\n"
                      "  final: {type: final_drive, ratio: 3.08, efficiency: 0.975, "
                      "torque: gearbox.torque_out, speed: truck.wheel_speed}\n"
                      "  truck: {type: vehicle, mass: \"40000 kg\", Crr: 0.006, CdA: \"5.5 m^2\", "
                      "grade: 0.06, torque: final.torque_out, wheel_radius: \"0.5 m\"}\n"
                      "simulation: {stop: 60, rtol: 1e-8, atol: 1e-8}\n";
    char text[1024];
    fixture f;
    snprintf(text, sizeof text, fmt, 240);
    start(&f, text);
    run_to(&f, 60);
    assert_near(var(&f, "truck.moving"), 0, 0);
    assert_near(var(&f, "truck.F_traction"), 240 * 14.9 * 3.08 / 0.5, 1e-6);
    assert_true(fabs(var(&f, "truck.x")) < 1e-9);
    finish(&f);

    snprintf(text, sizeof text, fmt, 229);
    start(&f, text);
    run_to(&f, 30);
    check_jacobian(&f, "truck creeping back within the blend");
    run_to(&f, 60);
    vtm_stats st;
    vtm_sim_stats(f.sim, &st);
    assert_true(st.events <= 2);
    assert_near(var(&f, "truck.moving"), -1, 0);
    double v = var(&f, "truck.v");
    assert_true(v < 0 && v > -0.01);
    /* steady: traction and rolling resistance (uphill while it rolls back)
     * balance the grade (the drag at 4 mm/s is below 0.1 N) */
    assert_near(var(&f, "truck.F_traction") + 0.006 * 40000 * G0 / sqrt(1.0036),
                var(&f, "truck.F_grade"), 0.1);
    assert_true(var(&f, "gearbox.Q") >= 0 && var(&f, "final.Q") >= 0);
    double big, res = balance(&f, &big);
    assert_true(fabs(res) < 1e-6 * big);
    finish(&f);
}

/* The ice plugin's engine drives the car of models/vehicle_udds through a
 * clutch that slips below 800 rpm idle: the engine's work_out is exactly what
 * the clutch, the gearbox, the final drive and the car take (their work_in),
 * the fuel is bsfc x work (250 g/kWh), and the balance closes. */
static void test_engine_chain(void **state)
{
    fixture f;
    start_in(&f, "vtm: 1\nname: chain\nplugins: [vehicle, ice]\n"
              "tables:\n"
              "  wot: {x: {unit: rpm, values: [0, 6000]}, y: {unit: N*m, values: [250, 250]}}\n"
              "  bsfc: {x: {unit: rpm, values: [0, 6000]}, y: {unit: N*m, values: [0, 300]},\n"
              "         z: {unit: g/kWh, values: [[250, 250], [250, 250]]}}\n"
              "inputs:\n  cycle: {file: ../data/cycles/fastsim_udds.csv, time: {column: time_s, "
              "unit: s}, columns: {speed: {column: speed_mps, unit: m/s}}}\n"
              "components:\n"
              "  driver: {type: driver, target: cycle.speed, measured: car.v, kp: \"1 s/m\", "
              "ki: \"0.5 1/m\"}\n"
              "  engine: {type: engine, speed: clutch.speed_engine, throttle: driver.accel, "
              "full_load: wot, bsfc: bsfc, coolant: block, coolant_fraction: 0.3}\n"
              "  block: {type: thermal_mass, C: \"50 kJ/K\", T0: \"25 degC\"}\n"
              "  clutch: {type: clutch, speed: gearbox.speed_in, torque: engine.torque, "
              "idle: \"800 rpm\", node: block}\n"
              "  brakes: {type: gain, input: driver.brake, k: \"12000 N\"}\n"
              "  shift: {type: shift_schedule, speed: car.v, up: [\"15 km/h\", \"30 km/h\", "
              "\"50 km/h\", \"70 km/h\"], down: [\"10 km/h\", \"22 km/h\", \"40 km/h\", "
              "\"60 km/h\"]}\n"
              "  gearbox: {type: gearbox, gear: shift.gear, ratios: [3.6, 2.1, 1.4, 1.0, 0.8], "
              "efficiency: [0.97], torque: clutch.torque_out, speed: final.speed_in, oil: oil}\n"
              "  final: {type: final_drive, ratio: 3.9, efficiency: 0.975, torque: "
              "gearbox.torque_out, speed: car.wheel_speed, oil: oil}\n"
              "  car: {type: vehicle, mass: \"1500 kg\", Crr: 0.009, CdA: \"0.65 m^2\", "
              "torque: final.torque_out, brake_force: brakes.y, wheel_radius: \"0.31 m\"}\n"
              "  oil: {type: thermal_mass, C: \"5.4 kJ/K\", T0: \"25 degC\"}\n"
              "simulation: {stop: 1369, rtol: 1e-7, atol: 1e-7}\n",
              ".");
    int slipped = 0;
    for (int t = 10; t <= 1369; t += 10) {
        run_to(&f, t > 1369 ? 1369 : t);
        assert_true(var(&f, "engine.speed") >= 800 * M_PI / 30 * (1 - 1e-9));
        if (var(&f, "clutch.slipping") && var(&f, "clutch.Q") > 100 && !slipped++)
            check_jacobian(&f, "clutch slipping");
        if (t == 300)
            check_jacobian(&f, "engine, clutch, gearbox, final drive, car");
    }
    run_to(&f, 1369);
    assert_true(slipped);
    double W = energy(&f, "engine", "work_out");
    double taken = energy(&f, "clutch", "work_in") + energy(&f, "gearbox", "work_in") +
                   energy(&f, "final", "work_in") + energy(&f, "car", "work_in");
    assert_near(taken, W, 1e-6 * W);
    assert_true(energy(&f, "clutch", "work_in") > 0);
    assert_near(var(&f, "engine.fuel_used"), 250e-3 / 3.6e6 * W, 1e-6 * var(&f, "engine.fuel_used"));
    assert_near(var(&f, "car.x"), 11990, 15);
    double big, res = balance(&f, &big);
    assert_true(fabs(res) < 1e-5 * big);
    finish(&f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_coast_down),
        cmocka_unit_test(test_hill_hold),
        cmocka_unit_test(test_road_table),
        cmocka_unit_test(test_tailwind),
        cmocka_unit_test(test_driver_feedforward),
        cmocka_unit_test(test_driver_windup),
        cmocka_unit_test(test_gear_from_ramp),
        cmocka_unit_test(test_driver_udds),
        cmocka_unit_test(test_trip_with_grade),
        cmocka_unit_test(test_gearbox_pst),
        cmocka_unit_test(test_reverse_and_final_drive),
        cmocka_unit_test(test_shift_hysteresis),
        cmocka_unit_test(test_shift_kickdown),
        cmocka_unit_test(test_retarder),
        cmocka_unit_test(test_retarder_downhill),
        cmocka_unit_test(test_truck_pulling_on_hill),
        cmocka_unit_test(test_engine_chain),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
