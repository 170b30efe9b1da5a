/*
 * test_vehicle -- the types of plugins/vehicle against closed forms, with
 * their analytic Jacobians checked against finite differences:
 * vehicle: a coast-down with aero and rolling resistance only (v(t) and the
 * stopping distance in closed form), a braked vehicle held on an 8 % grade for
 * an hour (no creep) and the same with too little brake (rolls back at the
 * closed-form rate), a frictionless climb up a road table (turns round at v0^2/2g
 * and comes back), headwind; driver: the UDDS cycle of models/vehicle_udds
 * (tracking error, energy balance, the distance of the cycle).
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
    assert_float_equal(var(&f, "car.v"), sqrt(a / b) * tan(th), 1e-6);
    assert_float_equal(var(&f, "car.x"), (log(cos(th)) - log(cos(th0))) / b, 1e-5);
    assert_float_equal(var(&f, "car.F_roll"), 0.01 * 1500 * G0, 1e-9);
    check_jacobian(&f, "coasting");
    run_to(&f, 400);
    assert_true(ts > 190 && ts < 195);
    assert_float_equal(var(&f, "car.x"), xs, 1e-4);
    assert_float_equal(var(&f, "car.moving"), 0, 0);
    assert_true(fabs(var(&f, "car.v")) < 1e-12);
    check_jacobian(&f, "stopped");
    double big, res = balance(&f, &big);
    assert_float_equal(energy(&f, "car", "stored"), -0.5 * 1500 * 900, 1e-3);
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
    assert_float_equal(var(&f, "car.moving"), 0, 0);
    /* the static friction takes the grade force */
    assert_float_equal(var(&f, "car.F_brake"), -1500 * G0 * sa, 1e-6);
    assert_float_equal(var(&f, "car.grade"), 0.08, 1e-12);
    check_jacobian(&f, "held on a hill");
    finish(&f);

    snprintf(text, sizeof text, fmt, "1 kN");
    start(&f, text);
    run_to(&f, 4);
    double a = (1500 * G0 * sa - 1000 - 0.01 * 1500 * G0 * ca) / 1500;
    assert_float_equal(var(&f, "car.moving"), -1, 0);
    /* aero drag is 0.42 v^2: at 0.07 m/s a 1e-6 m/s^2 effect */
    assert_float_equal(var(&f, "car.v"), -a * 4, 1e-5);
    assert_float_equal(var(&f, "car.elevation"), -0.5 * a * 16 * sa, 1e-5);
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
    assert_float_equal(var(&f, "car.elevation"), 400 / (2 * G0), 1e-6);
    assert_float_equal(var(&f, "car.x"), 400 / (2 * G0 * sa), 1e-4);
    run_to(&f, 2 * tu);
    assert_float_equal(var(&f, "car.moving"), -1, 0);
    assert_float_equal(var(&f, "car.v"), -20, 1e-6);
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
    assert_float_equal(var(&f, "car.grade"), s / sqrt(1 - s * s), 1e-9);
    check_jacobian(&f, "a push and a headwind");
    run_to(&f, 60);
    double big, res = balance(&f, &big);
    assert_true(var(&f, "car.x") > 200);
    /* the road is 6 % beyond the window: the climb is the table's */
    assert_float_equal(var(&f, "car.elevation"), 0.06 * (var(&f, "car.x") - 100), 1e-3);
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
    assert_float_equal(var(&f, "car.x"), 11990, 15);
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
        cmocka_unit_test(test_driver_udds),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
