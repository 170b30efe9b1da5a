/*
 * test_fixed -- the fixed-step solver (fixed.c) against exact answers:
 * implicit Euler's discrete solution of a first-order system, BDF2's second
 * order, both orders on a pumped pair of volumes (a DAE: flows and pressures
 * algebraic) against its exact solution, the energy balance of a pumped loop,
 * a switch acting at the first step end after its threshold, the Newton bound
 * (accept and fail), a mode change that moves the solution far, no allocation
 * per step, the embedding loop with a held input.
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

#include "fixture.h"
#include "internal.h"

/* C dT/dt = -G (T - Ta), tau = C/G = 1250 s. */
#define DECAY(sim)                                                                             \
    "vtm: 1\nname: decay\ncomponents:\n"                                                       \
    "  block: {type: thermal_mass, C: \"50 kJ/K\", T0: \"80 degC\"}\n"                          \
    "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"                                        \
    "  skin: {type: conductor, a: block, b: amb, G: \"40 W/K\"}\n"                              \
    "simulation: " sim "\n"

/* cmocka's assert_float_equal compares floats: doubles here */
#define assert_close(a, b, tol)                                                                \
    do {                                                                                       \
        double a_ = (a), b_ = (b);                                                             \
        if (!(fabs(a_ - b_) <= (tol)))                                                         \
            fail_msg("%.17g != %.17g (tolerance %g)", a_, b_, (double)(tol));                  \
    } while (0)

static double balance(fixture *f, double *largest)
{
    double res = NAN, big = 0;
    for (int i = 0; i < vtm_sim_energy_count(f->sim); i++) {
        const char *c, *k;
        double j;
        vtm_sim_energy_row(f->sim, i, &c, &k, &j);
        if (!strcmp(c, "balance"))
            res = j;
        else
            big = fmax(big, fabs(j));
    }
    *largest = big;
    return res;
}

/* Implicit Euler: T_n - Ta = (T0 - Ta) / (1 + h/tau)^n, to rounding. */
static void test_euler_exact_discrete(void **state)
{
    fixture f;
    start(&f, DECAY("{stop: 1000, solver: fixed, step: \"10 s\"}"));
    double tau = 1250, h = 10;
    for (int n = 1; n <= 100; n++) {
        assert_int_equal(vtm_sim_step(f.sim, 1000), VTM_OK);
        double exact = 60.0 / pow(1 + h / tau, n);
        assert_close(vtm_sim_time(f.sim), n * h, 1e-9);
        assert_close(var(&f, "block.T") - 293.15, exact, 1e-12 * 60);
    }
    /* the stored energy and the conductor's heat out agree (the same formula) */
    double big, res = balance(&f, &big);
    assert_true(big > 1e6);
    assert_true(fabs(res) <= 1e-9 * big);
    finish(&f);
}

/* A stop off the grid: the run ends there with one shorter Euler step. */
static void test_stop_off_grid(void **state)
{
    fixture f;
    start(&f, DECAY("{stop: 25, solver: fixed, step: \"10 s\"}"));
    run_to(&f, 25);
    double tau = 1250, exact = 60.0 / (pow(1 + 10 / tau, 2) * (1 + 5 / tau));
    assert_close(var(&f, "block.T") - 293.15, exact, 1e-12 * 60);
    finish(&f);
}

/* The error at t = 500 s against exp(-t/tau), steps h and h/2. */
static double error_at_500(const char *method, double h)
{
    char text[1024], sim[256];
    snprintf(sim, sizeof sim, "{stop: 500, solver: fixed, step: %g, method: %s, rtol: 1e-10, "
             "atol: 1e-10}", h, method);
    snprintf(text, sizeof text, DECAY("%s"), sim);
    fixture f;
    start(&f, text);
    run_to(&f, 500);
    double e = var(&f, "block.T") - (293.15 + 60 * exp(-500.0 / 1250));
    finish(&f);
    return e;
}

static void test_bdf2_second_order(void **state)
{
    double e1 = error_at_500("bdf2", 20), e2 = error_at_500("bdf2", 10), e3 = error_at_500("bdf2", 5);
    printf("bdf2 errors %.3g %.3g %.3g K, ratios %.3f %.3f\n", e1, e2, e3, e1 / e2, e2 / e3);
    assert_true(e1 / e2 > 3.6 && e1 / e2 < 4.4);
    assert_true(e2 / e3 > 3.8 && e2 / e3 < 4.2);
    double u1 = error_at_500("euler", 20), u2 = error_at_500("euler", 10);
    printf("euler errors %.3g %.3g K, ratio %.3f\n", u1, u2, u1 / u2);
    assert_true(u1 / u2 > 1.9 && u1 / u2 < 2.1);
    assert_true(fabs(e2) < 0.05 * fabs(u2));
}

/* The DAE with its algebraic unknowns (flows, pressures): two 1 L volumes of
 * water-like liquid (4000 J/K each) in a loop, 0.05 kg/s forced from a to b
 * and back through a resistance, 2 kW into a, 20 W/K from b to the ambient:
 * with k = m cp / C = 0.05 1/s, g = G / C = 0.005 1/s, x = T - Ta,
 *   x' = M x + (Q/C, 0),  M = [[-k, k], [k, -k-g]]  (symmetric)
 * solved exactly by M's eigenvalues. The pump and resistance heat (dp q, dp
 * of 2.5e-3 Pa) is 1e-7 W: left out. The error of a at t = 100 s, halving h. */
#define PAIR(sim)                                                                              \
    "vtm: 1\nname: pair\nmedia:\n  water: {kind: liquid, rho: 1000, cp: 4000}\n"                 \
    "components:\n"                                                                            \
    "  a: {type: volume, medium: water, V: \"1 L\", T0: \"20 degC\", heat: \"2 kW\", reference: true}\n" \
    "  b: {type: volume, medium: water, V: \"1 L\", T0: \"20 degC\"}\n"                         \
    "  pump: {type: flow_source, from: a, to: b, m_flow: \"0.05 kg/s\"}\n"                     \
    "  back: {type: resistance, from: b, to: a, c2: 1.0e6}\n"                                  \
    "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"                                       \
    "  skin: {type: conductor, a: b, b: amb, G: \"20 W/K\"}\n"                                 \
    "simulation: " sim "\n"

static double pair_exact(double t)
{
    double k = 0.05, g = 0.005, q = 2000.0 / 4000.0;
    /* x* = -M^-1 (q, 0): b's balance k xa = (k + g) xb, a's: k (xb - xa) + q = 0 */
    double xb = q / g, xa = xb * (k + g) / k;
    /* x0 - x* = (-xa, -xb) in M's eigenvectors */
    double tr = -2 * k - g, det = k * (k + g) - k * k;
    double l1 = 0.5 * (tr + sqrt(tr * tr - 4 * det)), l2 = 0.5 * (tr - sqrt(tr * tr - 4 * det));
    /* eigenvector of l: (k, l + k) (first row: -k v1 + k v2 = l v1) */
    double v1[2] = {k, l1 + k}, v2[2] = {k, l2 + k};
    /* -x* = c1 v1 + c2 v2 */
    double d = v1[0] * v2[1] - v2[0] * v1[1];
    double c1 = (-xa * v2[1] + xb * v2[0]) / d, c2 = (-xb * v1[0] + xa * v1[1]) / d;
    return xa + c1 * v1[0] * exp(l1 * t) + c2 * v2[0] * exp(l2 * t);
}

static double pair_error(const char *method, double h)
{
    char text[2048], sim[256];
    snprintf(sim, sizeof sim, "{stop: 100, solver: fixed, step: %g, method: %s, rtol: 1e-11, "
             "atol: 1e-11, newton: 10}", h, method);
    snprintf(text, sizeof text, PAIR("%s"), sim);
    fixture f;
    start(&f, text);
    run_to(&f, 100);
    double e = var(&f, "a.T") - 293.15 - pair_exact(100);
    assert_close(var(&f, "pump.m_flow"), 0.05, 1e-12);
    assert_close(var(&f, "back.m_flow"), 0.05, 1e-9);
    finish(&f);
    return e;
}

static void test_dae_orders(void **state)
{
    /* the adaptive solver agrees with the exact answer (the formula's check) */
    fixture f;
    start(&f, PAIR("{stop: 100, rtol: 1e-10, atol: 1e-10}"));
    run_to(&f, 100);
    printf("pair: a.T - Ta exact %.9f K, IDAS %.9f K\n", pair_exact(100), var(&f, "a.T") - 293.15);
    assert_close(var(&f, "a.T") - 293.15, pair_exact(100), 1e-6);
    finish(&f);
    double u1 = pair_error("euler", 2), u2 = pair_error("euler", 1), u3 = pair_error("euler", 0.5);
    double e1 = pair_error("bdf2", 2), e2 = pair_error("bdf2", 1), e3 = pair_error("bdf2", 0.5);
    printf("pair euler errors %.3g %.3g %.3g K, ratios %.3f %.3f\n", u1, u2, u3, u1 / u2, u2 / u3);
    printf("pair bdf2 errors %.3g %.3g %.3g K, ratios %.3f %.3f\n", e1, e2, e3, e1 / e2, e2 / e3);
    assert_true(u1 / u2 > 1.9 && u1 / u2 < 2.1 && u2 / u3 > 1.95 && u2 / u3 < 2.05);
    assert_true(e1 / e2 > 3.6 && e1 / e2 < 4.4 && e2 / e3 > 3.8 && e2 / e3 < 4.2);
}

/* A pumped loop with a radiator, a PI and a switch at 1 ms (bdf2 at 10 ms):
 * the balance closes to the Newton tolerance. */
#define LOOP(sim)                                                                              \
    "vtm: 1\nname: loop\n"                                                                     \
    "media:\n  coolant: {kind: liquid, rho: 1040, cp: 3600}\n"                                  \
    "  air: {kind: ideal_gas, molar_mass: 0.029, cp: 1006}\n"                                  \
    "tables:\n  gc: {x: {unit: kg/s, values: [0, 1, 4]}, y: {unit: W/K, values: [0, 800, 2000]}}\n" \
    "components:\n"                                                                            \
    "  tank: {type: volume, medium: coolant, V: \"2 L\", T0: \"85 degC\", reference: true, p0: \"1.5 bar\"}\n" \
    "  jacket: {type: volume, medium: coolant, V: \"8 L\", T0: \"85 degC\", heat: \"40 kW\"}\n" \
    "  pump: {type: pump, from: tank, to: jacket, speed: \"300 rad/s\", R1: 2.0, R3: 2.0e9}\n"  \
    "  air_in: {type: boundary, medium: air, p: 101325, T: \"25 degC\"}\n"                     \
    "  air_out: {type: boundary, medium: air, p: 101000, T: \"25 degC\"}\n"                    \
    "  radiator: {type: heat_exchanger, hot: {from: jacket, to: tank, c2: 5.0e9},\n"           \
    "             cold: {from: air_in, to: air_out, c: 75, e: 2}, Gc: {lookup: gc, x: radiator.cold.m_flow}}\n" \
    "  ctl: {type: pi, measured: jacket.T, setpoint: \"90 degC\", kp: 2, ki: 0.1, limits: [0, 1]}\n" \
    "simulation: " sim "\n"

static void test_loop_balance(void **state)
{
    const char *sims[] = {"{stop: 100, solver: fixed, step: \"1 ms\"}",
                          "{stop: 100, solver: fixed, step: \"10 ms\", method: bdf2}"};
    for (int i = 0; i < 2; i++) {
        char text[4096];
        snprintf(text, sizeof text, LOOP("%s"), sims[i]);
        fixture f;
        start(&f, text);
        run_to(&f, 100);
        double big, res = balance(&f, &big);
        vtm_stats st;
        vtm_sim_stats(f.sim, &st);
        printf("%s: residual %.3g J of %.4g J, %ld steps, %ld iterations, %ld refactorizations\n",
               sims[i], res, big, st.steps, st.nonlinear_iterations, st.jacobians);
        assert_true(big > 1e6);
        assert_true(fabs(res) <= 1e-9 * big);
        assert_int_equal(st.steps, i == 0 ? 100000 : 10000);
        assert_int_equal(st.unconverged, 0);
        /* the adaptive solver's answer within the fixed step's error */
        fixture a;
        snprintf(text, sizeof text, LOOP("%s"), "{stop: 100, rtol: 1e-8, atol: 1e-8}");
        start(&a, text);
        run_to(&a, 100);
        double dT = var(&f, "jacket.T") - var(&a, "jacket.T");
        printf("  jacket.T %.6f K, adaptive %.6f K\n", var(&f, "jacket.T"), var(&a, "jacket.T"));
        assert_true(fabs(dT) < 1e-3);
        finish(&a);
        finish(&f);
    }
}

/* A heater switched off above 60 degC: the switch acts at the end of the first
 * step whose state is past the threshold (the discrete Euler sequence), never
 * inside a step, so at most one step after the exact crossing. */
static void test_event_at_step_end(void **state)
{
    fixture f;
    start(&f, "vtm: 1\nname: hysteresis\ncomponents:\n"
              "  block: {type: thermal_mass, C: \"10 kJ/K\", T0: \"30 degC\"}\n"
              "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
              "  loss: {type: conductor, a: block, b: amb, G: \"10 W/K\"}\n"
              "  sw: {type: switch, input: block.T, on_above: \"60 degC\", off_below: \"40 degC\", "
              "on: 0, off: 1000}\n"
              "  heater: {type: heat_source, node: block, Q: sw.y}\n"
              "simulation: {stop: 2000, solver: fixed, step: \"2 s\"}\n");
    double h = 2, C = 1e4, G = 10, Ta = 293.15, T = 303.15;
    int n = 0;
    /* T_{n+1} (1 + hG/C) = T_n + h (Q + G Ta)/C with Q = 1000 W until past 60 degC */
    while (T <= 333.15) {
        T = (T + h * (1000 + G * Ta) / C) / (1 + h * G / C);
        n++;
    }
    for (int k = 1; k < n; k++)
        assert_int_equal(vtm_sim_step(f.sim, 2000), VTM_OK);
    assert_close(var(&f, "sw.y"), 1000, 0);
    assert_true(var(&f, "block.T") <= 333.15);
    assert_int_equal(vtm_sim_step(f.sim, 2000), VTM_OK);
    assert_close(var(&f, "block.T"), T, 1e-9 * T);
    assert_close(var(&f, "sw.y"), 0, 0); /* switched at t_n */
    double tau = 1000, t1 = -tau * log((333.15 - Ta - 100) / (303.15 - Ta - 100));
    printf("switched at %g s, exact crossing %.4f s\n", vtm_sim_time(f.sim), t1);
    assert_true(vtm_sim_time(f.sim) >= t1 - 2 * h && vtm_sim_time(f.sim) <= t1 + 2 * h);
    /* the next step runs without the heater: T decays by Euler's factor */
    assert_int_equal(vtm_sim_step(f.sim, 2000), VTM_OK);
    assert_close(var(&f, "block.T"), Ta + (T - Ta) / (1 + h * G / C), 1e-9 * T);
    vtm_stats st;
    vtm_sim_stats(f.sim, &st);
    assert_int_equal(st.events, 1);
    finish(&f);
}

/* The pumped loop with its pump speed held from an input and jumped by half
 * between steps (300 <-> 200 rad/s): on the quadratic pump and resistance laws
 * Newton from the last step's flow needs more than the 1 + 1 iterations that
 * newton: 1 allows (one before, one after the renewal of the factors), so
 * those steps are accepted and counted (the default), or fail the run naming
 * the time and a component (nonconverged: fail); the bound holds: at most
 * 2 newton iterations and 2 refactorizations (the event's or cj's, the
 * renewal's) per step. */
static void speed_loop(fixture *f, const char *sim, char *dir, const char *rows,
                       const char *interpolation)
{
    char path[64], text[4096];
    snprintf(path, sizeof path, "%s/w.csv", dir);
    FILE *csv = fopen(path, "w");
    assert_non_null(csv);
    fprintf(csv, "t,w\n%s", rows);
    fclose(csv);
    /* the LOOP text from its media on, the pump's speed from the input, sim for %s */
    char *media = strstr(LOOP("%s"), "media:");
    snprintf(text, sizeof text,
             "vtm: 1\nname: loop\ninputs:\n  drive: {file: w.csv, time: {column: t, unit: s}, "
             "columns: {w: {column: w, unit: rad/s}}, interpolation: %s}\n%s", interpolation,
             media);
    char *speed = strstr(text, "speed: \"300 rad/s\"");
    assert_non_null(speed);
    memmove(speed + strlen("speed: drive.w"), speed + strlen("speed: \"300 rad/s\""),
            strlen(speed + strlen("speed: \"300 rad/s\"")) + 1);
    memcpy(speed, "speed: drive.w", strlen("speed: drive.w"));
    char *pct = strstr(text, "%s");
    assert_non_null(pct);
    char tail[4096];
    snprintf(tail, sizeof tail, "%s%s", sim, pct + 2);
    strcpy(pct, tail);
    start_in(f, text, dir);
    remove(path);
}

static void newton_loop(fixture *f, const char *sim, char *dir)
{
    speed_loop(f, sim, dir, "0,300\n1000,300\n", "previous");
}

static void test_newton_bound(void **state)
{
    char dir[] = "/tmp/vtm_fixed_XXXXXX";
    assert_non_null(mkdtemp(dir));
    fixture f;
    newton_loop(&f, "{stop: 200, solver: fixed, step: \"0.1 s\", newton: 1}", dir);
    vtm_stats st0, st;
    vtm_sim_stats(f.sim, &st0);
    for (int k = 0; k < 100; k++) {
        vtm_status r = vtm_sim_set_input(f.sim, "drive.w", k % 2 ? 300 : 200);
        if (r)
            print_error("%s\n", vtm_errmsg(f.ctx));
        assert_int_equal(r, VTM_OK);
        r = vtm_sim_step(f.sim, 200);
        if (r)
            print_error("step %d: %s\n", k, vtm_errmsg(f.ctx));
        assert_int_equal(r, VTM_OK);
    }
    vtm_sim_stats(f.sim, &st);
    printf("newton 1, 0.1 s, speed jumps: %ld of %ld steps not converged, %ld iterations, "
           "%ld refactorizations\n", st.unconverged, st.steps, st.nonlinear_iterations,
           st.jacobians - st0.jacobians);
    assert_true(st.unconverged > 0);
    assert_true(st.nonlinear_iterations - st0.nonlinear_iterations <= 2 * st.steps);
    assert_true(st.jacobians - st0.jacobians <= 2 * st.steps);
    finish(&f);

    newton_loop(&f, "{stop: 200, solver: fixed, step: \"0.1 s\", newton: 1, nonconverged: fail}",
                dir);
    vtm_status s = VTM_OK;
    for (int k = 0; k < 100 && !s; k++) {
        assert_int_equal(vtm_sim_set_input(f.sim, "drive.w", k % 2 ? 300 : 200), VTM_OK);
        s = vtm_sim_step(f.sim, 200);
    }
    assert_int_equal(s, VTM_ESOLVER);
    const char *msg = vtm_errmsg(f.ctx);
    printf("%s\n", msg);
    assert_non_null(strstr(msg, "fixed step failed at t = "));
    assert_non_null(strstr(msg, "in component "));
    assert_non_null(strstr(msg, "Newton did not converge"));
    finish(&f);
    rmdir(dir);
}

/* A mode change that moves the solution far: the pumped loop's pump speed from
 * a switch on jacket.T, 300 rad/s while above 84 degC, 30 rad/s once below
 * 80 degC (at 6.95 s). The step after the switch begins with fresh factors,
 * but taken at the predictor, the old flow ten times the new one. Before
 * fixed.c renewed such fresh factors at the iterate when Newton stalled, that
 * step was accepted after 3 iterations far off and the run failed there
 * (t = 6.96 s, jacket at -5.4e8 K; ev_thermal at 10 ms the same way, a valve4
 * switching its paths). Now the renewal brings the flow to the new one within
 * three steps (3 not converged, accepted), and the run goes on to the steady
 * flow of the low speed. */
static void test_mode_change_renews_at_iterate(void **state)
{
    char text[4096];
    snprintf(text, sizeof text, LOOP("%s"), "{stop: 200, solver: fixed, step: \"10 ms\"}");
    char *speed = strstr(text, "speed: \"300 rad/s\"");
    assert_non_null(speed);
    const char *by = "speed: sw.y       ";
    assert_int_equal(strlen(by), strlen("speed: \"300 rad/s\""));
    memcpy(speed, by, strlen(by));
    char *comps = strstr(text, "components:\n");
    assert_non_null(comps);
    comps += strlen("components:\n");
    char rest[4096];
    snprintf(rest, sizeof rest, "  sw: {type: switch, input: jacket.T, on_above: \"84 degC\", "
             "off_below: \"80 degC\", on: \"300 rad/s\", off: \"30 rad/s\"}\n%s", comps);
    strcpy(comps, rest);
    fixture f;
    start(&f, text);
    assert_close(var(&f, "sw.y"), 300, 0);
    double m_on = var(&f, "pump.m_flow");
    run_to(&f, 200);
    vtm_stats st;
    vtm_sim_stats(f.sim, &st);
    double m_off = var(&f, "pump.m_flow");
    printf("switch at 10 ms: flow %.4g -> %.4g kg/s, %ld events, %ld of %ld steps not converged, "
           "%ld iterations, %ld refactorizations\n", m_on, m_off, st.events, st.unconverged,
           st.steps, st.nonlinear_iterations, st.jacobians);
    assert_close(var(&f, "sw.y"), 30, 0);
    /* the pump's flow ~ its speed: a tenth */
    assert_true(m_off < 0.11 * m_on && m_off > 0.09 * m_on);
    assert_true(st.unconverged <= 3);
    finish(&f);
}

/* The divergence guard. The pumped loop's pump speed jumps tenfold, 30 ->
 * 300 rad/s (a ramp over 10 ms: the adaptive solver's reference resolves it),
 * stepped at 50 ms with newton: 2. The frozen factors are the old flow's
 * (0.53 kg/s; the new one is 5.27): on the quadratic pump and resistance
 * laws the chord overshoots, the renewal at the overshot iterate leaves the
 * domain, and before the guard the run failed at t = 5.05 s (tank at
 * -97.6 K). Now such a step is accepted at its best iterate (the smallest
 * update norm of those with a valid residual): the flow lags the speed by
 * about 0.5 s (one step at -58 kg/s on the way, the temperatures up to 34 K
 * off IDAS then), they stay within 309.7..364.0 K (a liquid loop: asserted
 * within 0..100 degC), and once the flow has settled they return to the
 * adaptive solution: from t = 8 s within 0.1 K (measured 0.032 K), at 20 s
 * within 0.05 K (measured 0.023 K; the same step with newton: 1, which
 * renews at every step and converges better here, 0.020 K: Euler's own
 * error at 50 ms, the tolerance's scale).
 * The cost stays bounded: at most 2 newton + 1 residuals (the last iterate's
 * norm) and 2 refactorizations per step. */
static void test_guard_speed_jump(void **state)
{
    char dir[] = "/tmp/vtm_fixed_XXXXXX";
    assert_non_null(mkdtemp(dir));
    const char *rows = "0,30\n5,30\n5.01,300\n200,300\n";
    fixture f, a, e;
    speed_loop(&f, "{stop: 20, solver: fixed, step: \"50 ms\", newton: 2}", dir, rows, "linear");
    speed_loop(&a, "{stop: 20, rtol: 1e-8, atol: 1e-8}", dir, rows, "linear");
    speed_loop(&e, "{stop: 20, solver: fixed, step: \"50 ms\", newton: 1}", dir, rows, "linear");
    rmdir(dir);
    run_to(&e, 20); /* Euler's own error at 50 ms: newton 1 renews at every step */
    int T[2] = {index_of(&f, "jacket.T"), index_of(&f, "tank.T")};
    vtm_stats st0, st;
    vtm_sim_stats(f.sim, &st0);
    int flow = index_of(&f, "pump.m_flow");
    double lo = INFINITY, hi = -INFINITY, late = 0, worst = 0, worst_t = 0, mlo = INFINITY;
    for (int k = 1; k <= 400; k++) {
        vtm_status r = vtm_sim_step(f.sim, 20);
        if (r)
            print_error("step %d: %s\n", k, vtm_errmsg(f.ctx));
        assert_int_equal(r, VTM_OK);
        for (int i = 0; i < 2; i++) {
            lo = fmin(lo, vtm_sim_var_value(f.sim, T[i]));
            hi = fmax(hi, vtm_sim_var_value(f.sim, T[i]));
        }
        mlo = fmin(mlo, vtm_sim_var_value(f.sim, flow));
        run_to(&a, vtm_sim_time(f.sim));
        for (int i = 0; i < 2; i++) {
            double d = fabs(vtm_sim_var_value(f.sim, T[i]) - vtm_sim_var_value(a.sim, T[i]));
            if (d > worst) {
                worst = d;
                worst_t = vtm_sim_time(f.sim);
            }
            if (k >= 160) /* from t = 8 s */
                late = fmax(late, d);
        }
    }
    vtm_sim_stats(f.sim, &st);
    long steps = st.steps - st0.steps;
    printf("guard, speed x10 at 50 ms, newton 2: %ld of %ld steps not converged, %ld guarded; "
           "T %.2f..%.2f K, flow down to %.3g kg/s, off IDAS by up to %.3g K (t = %g s), from 8 s "
           "within %.3g K, at 20 s jacket %.3g tank %.3g K (newton 1: %.3g, %.3g K); %ld residuals, "
           "%ld refactorizations\n",
           st.unconverged, steps, st.guarded, lo, hi, mlo, worst, worst_t, late, var(&f, "jacket.T") - var(&a, "jacket.T"), var(&f, "tank.T") - var(&a, "tank.T"),
           var(&e, "jacket.T") - var(&a, "jacket.T"), var(&e, "tank.T") - var(&a, "tank.T"),
           st.residuals - st0.residuals, st.jacobians - st0.jacobians);
    assert_close(vtm_sim_time(f.sim), 20, 1e-9);
    assert_true(st.guarded > 0 && st.guarded <= st.unconverged);
    assert_true(lo > 273.15 && hi < 373.15);
    assert_true(late < 0.1);
    assert_close(var(&f, "jacket.T"), var(&a, "jacket.T"), 0.05);
    assert_close(var(&f, "tank.T"), var(&a, "tank.T"), 0.05);
    assert_close(var(&e, "jacket.T"), var(&a, "jacket.T"), 0.05);
    assert_true(st.residuals - st0.residuals <= (2 * 2 + 1) * steps);
    assert_true(st.jacobians - st0.jacobians <= 2 * steps);
    finish(&e);
    finish(&a);
    finish(&f);
}

/* A ring of four volumes (bench/ring_model.py 4): one pump, three resistances
 * in series; reduced 12 -> 6 unknowns, v1.p and v2.p torn along the chain
 * through the resistances' quadratic law (so the reduced Newton is not the
 * full one with linear constraints eliminated, as the loop's is). */
#define RING4(sim)                                                                             \
    "vtm: 1\nname: ring_4\nmedia:\n  coolant: {kind: liquid, rho: 1040, cp: 3600}\n"           \
    "components:\n"                                                                            \
    "  v0: {type: volume, medium: coolant, V: 0.0025, T0: \"25 degC\", reference: true, p0: \"1.5 bar\"}\n" \
    "  v1: {type: volume, medium: coolant, V: 0.0025, T0: \"25 degC\"}\n"                     \
    "  v2: {type: volume, medium: coolant, V: 0.0025, T0: \"25 degC\"}\n"                     \
    "  v3: {type: volume, medium: coolant, V: 0.0025, T0: \"25 degC\"}\n"                     \
    "  pump: {type: pump, from: v3, to: v0, speed: \"300 rad/s\", R1: 2.0, R2: 0, R3: 2.0e+9, efficiency: 1}\n" \
    "  r0: {type: resistance, from: v0, to: v1, c2: 2666666666.6666665}\n"                    \
    "  r1: {type: resistance, from: v1, to: v2, c2: 2666666666.6666665}\n"                    \
    "  r2: {type: resistance, from: v2, to: v3, c2: 2666666666.6666665}\n"                    \
    "  heater: {type: heat_source, node: v1, Q: \"40 kW\"}\n"                                  \
    "  ambient: {type: fixed_temperature, T: \"25 degC\"}\n"                                   \
    "  radiator: {type: conductor, a: v2, b: ambient, G: \"2000 W/K\"}\n"                      \
    "simulation: " sim "\n"

/* The step solves the reduced system where the build found one (reduce.c:
 * series flows one unknown, pressures along the chain torn: the loop 8 -> 6
 * unknowns, the ring 12 -> 6), and its answer is the full system's to the
 * Newton tolerance: converged iterates of the two agree within the
 * convergence test's weighted bound (update norm <= 0.1 in weights
 * 1/(rtol |y| + atol)); here within one weight unit rtol |y| + atol on every
 * unknown read, temperatures, flows and pressures (torn or not), over 20000
 * steps of 1 ms with euler and 2000 of 10 ms with bdf2. The balance closes in
 * both. (The loop's reduction is linear, an alias and a reference pressure:
 * at 1 ms its iterates are the full system's to the bit. Newton's weights
 * count each unknown of the system it solves once, so the reduced and the
 * full norms differ, and where a step's first update sits near the bound the
 * two take different iterations: the loop at 10 ms bdf2, 4021 reduced
 * against 2154, both converged.) */
static void test_reduced_as_full(void **state)
{
    const char *sims[][2] = {
        {"{stop: 20, solver: fixed, step: \"1 ms\"}",
         "{stop: 20, solver: fixed, step: \"1 ms\", reduce: false}"},
        {"{stop: 20, solver: fixed, step: \"10 ms\", method: bdf2}",
         "{stop: 20, solver: fixed, step: \"10 ms\", method: bdf2, reduce: false}"}};
    const char *loop_vars[] = {"jacket.T", "tank.T", "pump.m_flow", "radiator.hot.m_flow",
                               "jacket.p", "tank.p", "ctl.y", NULL};
    const char *ring_vars[] = {"v0.T", "v1.T", "v2.T", "v3.T", "pump.m_flow", "r1.m_flow",
                               "v0.p", "v1.p", "v2.p", "v3.p", NULL};
    for (int model = 0; model < 2; model++) {
        const char **vars = model ? ring_vars : loop_vars;
        for (int i = 0; i < 2; i++) {
            char text[4096];
            fixture r, f;
            if (model)
                snprintf(text, sizeof text, RING4("%s"), sims[i][0]);
            else
                snprintf(text, sizeof text, LOOP("%s"), sims[i][0]);
            start(&r, text);
            if (model)
                snprintf(text, sizeof text, RING4("%s"), sims[i][1]);
            else
                snprintf(text, sizeof text, LOOP("%s"), sims[i][1]);
            start(&f, text);
            assert_int_equal(vtm__reduce_active(r.sim), 1);
            assert_int_equal(vtm__reduce_active(f.sim), 0);
            double worst = 0;
            for (int k = 1; k <= 4; k++) {
                run_to(&r, 5.0 * k);
                run_to(&f, 5.0 * k);
                for (int v = 0; vars[v]; v++) {
                    double a = var(&r, vars[v]), b = var(&f, vars[v]);
                    double unit = 1e-6 * fabs(b) + 1e-6; /* rtol |y| + atol, the defaults */
                    worst = fmax(worst, fabs(a - b) / unit);
                    if (!(fabs(a - b) <= unit))
                        fail_msg("%s at %g s: reduced %.12g, full %.12g", vars[v], 5.0 * k, a, b);
                }
            }
            vtm_stats sr, sf;
            vtm_sim_stats(r.sim, &sr);
            vtm_sim_stats(f.sim, &sf);
            double big, res = balance(&r, &big), bigf, resf = balance(&f, &bigf);
            printf("%s %s: reduced within %.3g weight units of the full system; iterations "
                   "%ld / %ld, balance %.3g / %.3g J of %.4g J\n", model ? "ring" : "loop",
                   sims[i][0], worst, sr.nonlinear_iterations, sf.nonlinear_iterations, res, resf,
                   big);
            assert_int_equal(sr.steps, sf.steps);
            assert_int_equal(sr.unconverged, 0);
            assert_true(fabs(res) <= 1e-9 * big && fabs(resf) <= 1e-9 * bigf);
            finish(&r);
            finish(&f);
        }
    }
}

/* A pivot that vanishes under the order KLU chose at the start: in
 * models/tractor_cem at 10 ms the thermostat's opening column was pivoted on
 * the bypass valve's momentum row, whose entry is exactly 0 once the bypass
 * flow is (t = 77.21 s). klu_l_refactor stops there (KLU_SINGULAR); the step
 * must factor afresh with new pivots and go on (before: the run failed,
 * "Jacobian evaluation or factorization failed" in sump). Past it, the run
 * stays within the fixed step's error of IDAS (the model's rtol 1e-5). */
static void test_vanishing_pivot(void **state)
{
    char path[1024];
    const char *src = getenv("VTM_SOURCE_DIR");
    snprintf(path, sizeof path, "%s/models/tractor_cem/model.yaml", src ? src : "..");
    fixture f[2];
    for (int k = 0; k < 2; k++) {
        f[k].ctx = vtm_ctx_new();
        assert_int_equal(vtm_model_load_file(f[k].ctx, path, &f[k].model), VTM_OK);
        if (k == 0)
            assert_int_equal(vtm_model_set_param_text(f[k].model, "simulation.step", "10 ms"),
                             VTM_OK);
        assert_int_equal(vtm_sim_new(f[k].model, &f[k].sim), VTM_OK);
        run_to(&f[k], 90);
    }
    vtm_stats st;
    vtm_sim_stats(f[0].sim, &st);
    double dT = var(&f[0], "jacket.T") - var(&f[1], "jacket.T");
    printf("tractor_cem at 10 ms past t = 77.21 s: %ld steps, %ld refactorizations, %ld not "
           "converged; jacket.T %.6f K, IDAS %.6f K\n", st.steps, st.jacobians, st.unconverged,
           var(&f[0], "jacket.T"), var(&f[1], "jacket.T"));
    assert_int_equal(st.steps, 9000);
    assert_int_equal(st.unconverged, 0);
    assert_true(fabs(dT) < 1e-3);
    finish(&f[0]);
    finish(&f[1]);
}

/* Steps allocate nothing: every allocation of the library goes through
 * vtm__malloc/vtm__alloc's fault countdown, which a step must not move. */
static void test_no_allocation_per_step(void **state)
{
    char text[4096];
    snprintf(text, sizeof text, LOOP("%s"), "{stop: 10, solver: fixed, step: \"1 ms\"}");
    fixture f;
    start(&f, text);
    assert_int_equal(vtm_sim_step(f.sim, 10), VTM_OK); /* the first step after the start */
    vtm__fault_countdown = 1000000;
    for (int k = 0; k < 2000; k++)
        assert_int_equal(vtm_sim_step(f.sim, 10), VTM_OK);
    long left = vtm__fault_countdown;
    vtm__fault_countdown = -1;
    assert_int_equal(left, 1000000);
    finish(&f);
}

/* The embedding loop: a held input set between steps is read from the next
 * step on. Q held at 2 kW on a 50 kJ/K mass without losses: T rises by
 * h Q / C per step, exactly. */
static void test_set_input_between_steps(void **state)
{
    char dir[] = "/tmp/vtm_fixed_XXXXXX", path[64];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/q.csv", dir);
    FILE *csv = fopen(path, "w");
    assert_non_null(csv);
    fprintf(csv, "t,Q\n0,0\n100,0\n");
    fclose(csv);
    fixture f;
    start_in(&f, "vtm: 1\nname: held\n"
                 "inputs:\n  drive: {file: q.csv, time: {column: t, unit: s}, columns: {q: {column: Q, "
                 "unit: W}}, interpolation: previous}\n"
                 "components:\n"
                 "  block: {type: thermal_mass, C: \"50 kJ/K\", T0: \"20 degC\", heat: drive.q}\n"
                 "simulation: {stop: 100, solver: fixed, step: \"1 s\"}\n", dir);
    remove(path);
    rmdir(dir);
    assert_int_equal(vtm_sim_step(f.sim, 100), VTM_OK);
    assert_close(var(&f, "block.T"), 293.15, 1e-12);
    assert_int_equal(vtm_sim_set_input(f.sim, "drive.q", 2000), VTM_OK);
    vtm__fault_countdown = 1000000;
    for (int k = 0; k < 10; k++) {
        assert_int_equal(vtm_sim_set_input(f.sim, "q", 2000), VTM_OK);
        assert_int_equal(vtm_sim_step(f.sim, 100), VTM_OK);
    }
    long left = vtm__fault_countdown;
    vtm__fault_countdown = -1;
    assert_int_equal(left, 1000000);
    assert_close(var(&f, "block.T"), 293.15 + 10 * 2000.0 / 5e4, 1e-9);
    assert_int_equal(vtm_sim_set_input(f.sim, "drive.q", NAN), VTM_OK);
    assert_int_equal(vtm_sim_step(f.sim, 100), VTM_OK);
    assert_close(var(&f, "block.T"), 293.15 + 10 * 2000.0 / 5e4, 1e-9);
    assert_int_equal(vtm_sim_set_input(f.sim, "drive.nothing", 1), VTM_ENOTFOUND);
    finish(&f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_euler_exact_discrete),
        cmocka_unit_test(test_stop_off_grid),
        cmocka_unit_test(test_bdf2_second_order),
        cmocka_unit_test(test_dae_orders),
        cmocka_unit_test(test_loop_balance),
        cmocka_unit_test(test_event_at_step_end),
        cmocka_unit_test(test_newton_bound),
        cmocka_unit_test(test_mode_change_renews_at_iterate),
        cmocka_unit_test(test_guard_speed_jump),
        cmocka_unit_test(test_reduced_as_full),
        cmocka_unit_test(test_vanishing_pivot),
        cmocka_unit_test(test_no_allocation_per_step),
        cmocka_unit_test(test_set_input_between_steps),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
