/*
 * test_diagnose -- the parts of `vtm diagnose` below the statistics: the
 * candidates a model offers (effects.c), the model text of an effect and of
 * several merged, that each transformation means what its kind says (the
 * loop with an effect at a value runs like a truth written another way), the
 * sensors: extension, and the chi-square quantile of the acceptance test.
 * Runs in tests/ (the nominal models of tests/diagnose/).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include <unistd.h>

#include "effects.h"
#include "study.h"

#define LOOP "diagnose/loop.yaml"
#define TWO "diagnose/two_mass.yaml"

static vtm_model *load(vtm_ctx *ctx, const char *path)
{
    vtm_model *m = NULL;
    vtm_status st = vtm_model_load_file(ctx, path, &m);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    return m;
}

static vtm_model *load_text(vtm_ctx *ctx, const char *text)
{
    vtm_model *m = NULL;
    vtm_status st = vtm_model_load_string(ctx, text, "effect.yaml", ".", &m);
    if (st)
        print_error("%s\n%s\n", vtm_errmsg(ctx), text);
    assert_int_equal(st, VTM_OK);
    return m;
}

static int has(const vtm__effect *fx, int n, vtm__fxkind k, const char *target, const char *via)
{
    int count = 0;
    for (int i = 0; i < n; i++)
        count += fx[i].kind == k && !strcmp(fx[i].target, target) && (!via || !strcmp(fx[i].via, via));
    return count;
}

static int count_kind(const vtm__effect *fx, int n, vtm__fxkind k)
{
    int count = 0;
    for (int i = 0; i < n; i++)
        count += fx[i].kind == k;
    return count;
}

/* The two-mass model: lags of its two driven parameters, a sensor lag of what
 * is measured, losses of both masses to the one fixed temperature, gains of
 * both times the heater column (the ambient column is a temperature: no signal). */
static void test_candidates_two_mass(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = load(ctx, TWO);
    const char *meas[] = {"block.T"};
    vtm__effect *fx = NULL;
    int n = 0;
    assert_int_equal(vtm__effects_enumerate(m, meas, 1, 6000, 5, &fx, &n), VTM_OK);
    assert_int_equal(n, 7);
    assert_int_equal(has(fx, n, VTM__FX_INPUT_LAG, "heater.Q", NULL), 1);
    assert_int_equal(has(fx, n, VTM__FX_INPUT_LAG, "ambient.T", NULL), 1);
    assert_int_equal(has(fx, n, VTM__FX_SENSOR_LAG, "block.T", NULL), 1);
    assert_int_equal(has(fx, n, VTM__FX_HEAT_LOSS, "block", "ambient"), 1);
    assert_int_equal(has(fx, n, VTM__FX_HEAT_LOSS, "shell", "ambient"), 1);
    assert_int_equal(has(fx, n, VTM__FX_HEAT_GAIN, "block", "load.Q"), 1);
    assert_int_equal(has(fx, n, VTM__FX_HEAT_GAIN, "shell", "load.Q"), 1);
    /* lags start spread over 3 dt .. window/3, in log, and at dt/3 */
    for (int i = 0; i < n; i++)
        if (fx[i].kind == VTM__FX_INPUT_LAG) {
            assert_int_equal(fx[i].nstarts, 4);
            assert_true(fx[i].starts[0] > 15 && fx[i].starts[2] < 2000);
            assert_float_equal(fx[i].starts[3], 5.0 / 3, 1e-12); /* about no lag */
            assert_true(fx[i].logscale);
        }
    free(fx);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

/* The loop: one of each of gc_scale, thermostat_shift; an inlet offset on the
 * air boundary that supplies fluid (air_in) and not on the one that receives
 * it; with no fixed temperature, heat losses go to air_in; no gas volume is a
 * node of a loss or gain; every kind has a target. */
static void test_candidates_loop(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = load(ctx, LOOP);
    const char *meas[] = {"jacket.T", "tank.T"};
    vtm__effect *fx = NULL;
    int n = 0;
    assert_int_equal(vtm__effects_enumerate(m, meas, 2, 3600, 10, &fx, &n), VTM_OK);
    assert_int_equal(has(fx, n, VTM__FX_GC_SCALE, "radiator", NULL), 1);
    assert_int_equal(has(fx, n, VTM__FX_THERMOSTAT_SHIFT, "thermostat", NULL), 1);
    assert_int_equal(has(fx, n, VTM__FX_INLET_OFFSET, "air_in", NULL), 1);
    assert_int_equal(has(fx, n, VTM__FX_INLET_OFFSET, "air_out", NULL), 0);
    assert_int_equal(count_kind(fx, n, VTM__FX_HEAT_LOSS), 4); /* tank, jacket, radtop, block */
    assert_int_equal(has(fx, n, VTM__FX_HEAT_LOSS, "block", "air_in"), 1);
    assert_int_equal(has(fx, n, VTM__FX_HEAT_LOSS, "air_box", NULL), 0);
    assert_int_equal(count_kind(fx, n, VTM__FX_HEAT_GAIN), 8); /* 4 nodes x {load.Q, load.air} */
    assert_int_equal(has(fx, n, VTM__FX_HEAT_GAIN, "jacket", "load.ambient"), 0);
    assert_int_equal(count_kind(fx, n, VTM__FX_SENSOR_LAG), 2);
    /* engine.Q, air_in.T, fan.m_flow, main.opening, bypass.opening, radiator.Gc */
    assert_int_equal(count_kind(fx, n, VTM__FX_INPUT_LAG), 6);
    assert_int_equal(has(fx, n, VTM__FX_INPUT_LAG, "radiator.Gc", NULL), 1);
    assert_int_equal(has(fx, n, VTM__FX_INPUT_LAG, "pump.V_flow", NULL), 0); /* a constant */
    for (int k = 0; k < VTM__FX_NKINDS; k++)
        assert_true(count_kind(fx, n, (vtm__fxkind)k) > 0);
    free(fx);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

static const vtm__effect *find(const vtm__effect *fx, int n, vtm__fxkind k, const char *target)
{
    for (int i = 0; i < n; i++)
        if (fx[i].kind == k && !strcmp(fx[i].target, target))
            return &fx[i];
    fail_msg("no candidate %s on %s", vtm__fx_kind_name(k), target);
    return NULL;
}

/* jacket.T at the end of a run of model text. */
static double final_jacket(vtm_ctx *ctx, const char *text, double t)
{
    vtm_model *m = load_text(ctx, text);
    vtm_sim *s = NULL;
    assert_int_equal(vtm_sim_new(m, &s), VTM_OK);
    vtm_status st = vtm_sim_run(s, t);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    double T = vtm_sim_var_value(s, vtm_sim_var_index(s, "jacket.T"));
    vtm_sim_free(s);
    vtm_model_free(m);
    return T;
}

/* Each transformation at a value runs like the effect written another way:
 * thermostat_shift dT = T_open and T_full + dT; inlet_offset dT = an air
 * inlet dT warmer (through a table); gc_scale s = the Gc table times s; an
 * input lag = a lag written by hand. At 3000 s the loop is regulating (the
 * thermostat part-open) after a saturated phase, so every effect shows. */
static void test_transformations_mean_their_kind(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = load(ctx, LOOP);
    const char *meas[] = {"jacket.T"};
    vtm__effect *fx = NULL;
    int n = 0;
    assert_int_equal(vtm__effects_enumerate(m, meas, 1, 3600, 10, &fx, &n), VTM_OK);
    struct {
        vtm__fxkind k;
        const char *target;
        double value;
        const char *truth;
    } cases[] = {
        {VTM__FX_THERMOSTAT_SHIFT, "thermostat", 4.0,
         "components:\n  thermostat: {T_open: \"84 degC\", T_full: \"94 degC\"}\n"},
        {VTM__FX_INLET_OFFSET, "air_in", 6.0,
         "tables:\n  plus6: {x: {unit: K, values: [200, 400]}, y: {unit: K, values: [206, 406]}}\n"
         "components:\n  air_in: {T: {lookup: plus6, x: load.ambient}}\n"},
        {VTM__FX_GC_SCALE, "radiator", 0.7,
         "tables:\n  gc7: {x: {unit: kg/s, values: [0, 0.5, 1, 2]}, y: {unit: W/K, values: "
         "[0, 245, 385, 560]}}\ncomponents:\n  radiator: {Gc: {lookup: gc7, x: radiator.cold.m_flow}}\n"},
        {VTM__FX_INPUT_LAG, "engine.Q", 120.0,
         "components:\n  slow: {type: lag, input: load.Q, tau: 120}\n  engine: {Q: slow.y}\n"},
    };
    double nominal = final_jacket(ctx, "vtm: 1\nname: n\ninclude: [" LOOP "]\n", 3000);
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const vtm__effect *f = find(fx, n, cases[i].k, cases[i].target);
        char *text = vtm__effects_text(m, LOOP, "x", NULL, f, &cases[i].value, 1);
        assert_non_null(text);
        double got = final_jacket(ctx, text, 3000);
        char truth[2048];
        snprintf(truth, sizeof truth, "vtm: 1\nname: t\ninclude: [" LOOP "]\n%s", cases[i].truth);
        double want = final_jacket(ctx, truth, 3000);
        print_message("%s: nominal %.4f K, effect %.6f K, truth %.6f K\n",
                      vtm__fx_kind_name(cases[i].k), nominal, got, want);
        assert_true(fabs(want - nominal) > 0.3); /* the effect shows */
        assert_float_equal(got, want, 2e-3);
        free(text);
    }
    free(fx);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

/* Two effects on one component merge into one patch; the lag of Gc wraps the
 * scaled Gc; a heat gain on a kg/s signal goes through the unit table; the
 * text of every candidate together loads. */
static void test_merged_text(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = load(ctx, LOOP);
    const char *meas[] = {"jacket.T", "tank.T"};
    vtm__effect *fx = NULL;
    int n = 0;
    assert_int_equal(vtm__effects_enumerate(m, meas, 2, 3600, 10, &fx, &n), VTM_OK);
    vtm__effect two[2] = {*find(fx, n, VTM__FX_GC_SCALE, "radiator"),
                          *find(fx, n, VTM__FX_INPUT_LAG, "radiator.Gc")};
    double v[2] = {0.8, 30};
    char *text = vtm__effects_text(m, LOOP, "x", "# header\n", two, v, 2);
    assert_non_null(text);
    assert_true(!strncmp(text, "# header\nvtm: 1\n", 16));
    assert_non_null(strstr(text, "radiator_Gc_scale: {type: gain, input: {lookup: radiator_gc, x: "
                                 "radiator.cold.m_flow}, k: 0.80000000000000004}"));
    assert_non_null(strstr(text, "radiator_Gc_lag: {type: lag, input: radiator_Gc_scale.y, tau: 30}"));
    assert_non_null(strstr(text, "  radiator: {Gc: radiator_Gc_lag.y}\n"));
    assert_null(strstr(strstr(text, "  radiator: {") + 1, "  radiator: {"));
    vtm_model_free(load_text(ctx, text));
    free(text);
    /* k of a heat gain on the air flow: per kg/s, through the identity table */
    for (int i = 0; i < n; i++)
        if (fx[i].kind == VTM__FX_HEAT_GAIN && !strcmp(fx[i].via, "load.air")) {
            double k = 100;
            text = vtm__effects_text(m, LOOP, "x", NULL, &fx[i], &k, 1);
            assert_non_null(strstr(text, "diag_W_per_kg_s:"));
            vtm_model_free(load_text(ctx, text));
            free(text);
            break;
        }
    assert_true(n > 0 && n < 1000);
    double *all = calloc((size_t)n, sizeof *all);
    for (int i = 0; i < n; i++)
        all[i] = fx[i].start;
    text = vtm__effects_text(m, LOOP, "all", NULL, fx, all, n);
    assert_non_null(text);
    vtm_model_free(load_text(ctx, text));
    free(text);
    free(all);
    free(fx);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

/* An effect whose component name the model uses already is refused (its
 * definition would replace the model's component), naming it. */
static void test_name_clash(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    char dir[] = "/tmp/vtm_diagnose_XXXXXX", path[512];
    char *two = realpath(TWO, NULL);
    assert_non_null(mkdtemp(dir));
    assert_non_null(two);
    snprintf(path, sizeof path, "%s/clash.yaml", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "vtm: 1\nname: clash\ninclude: [\"%s\"]\ncomponents:\n"
               "  heater_Q_lag: {type: thermal_mass, C: 1000, T0: 300}\n", two);
    fclose(f);
    free(two);
    vtm_model *m = load(ctx, path);
    const char *meas[] = {"block.T"};
    vtm__effect *fx = NULL;
    int n = 0;
    assert_int_equal(vtm__effects_enumerate(m, meas, 1, 6000, 5, &fx, &n), VTM_OK);
    const vtm__effect *lag = find(fx, n, VTM__FX_INPUT_LAG, "heater.Q");
    double tau = 100;
    assert_null(vtm__effects_text(m, path, "x", NULL, lag, &tau, 1));
    print_message("%s\n", vtm_errmsg(ctx));
    assert_non_null(strstr(vtm_errmsg(ctx), "has a component heater_Q_lag already"));
    free(fx);
    vtm_model_free(m);
    remove(path);
    rmdir(dir);
    vtm_ctx_free(ctx);
}

/* sensors: both sides must be variables, errors at the entry; the lookup. */
static void test_sensors(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = load_text(ctx, "vtm: 1\nname: s\ninclude: [" TWO "]\n"
                                  "components:\n  probe: {type: lag, input: block.T, tau: 30}\n"
                                  "sensors: {block.T: probe.y}\n");
    assert_string_equal(vtm__model_sensor(m, "block.T"), "probe.y");
    assert_string_equal(vtm__model_sensor(m, "shell.T"), "shell.T");
    vtm_model_free(m);
    static const char *bad[] = {
        "sensors: {block.T: probe.z}\n",  /* no such variable */
        "sensors: {blok.T: probe.y}\n",   /* no such component */
        "sensors: [block.T]\n",           /* not a mapping */
        "sensors: {block: probe.y}\n",    /* not COMP.VAR */
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char text[1024];
        snprintf(text, sizeof text, "vtm: 1\nname: s\ninclude: [" TWO "]\ncomponents:\n"
                 "  probe: {type: lag, input: block.T, tau: 30}\n%s", bad[i]);
        m = NULL;
        assert_int_equal(vtm_model_load_string(ctx, text, "s.yaml", ".", &m), VTM_EMODEL);
        const char *file;
        int line, col;
        vtm_errpos(ctx, &file, &line, &col);
        print_message("%s\n", vtm_errmsg(ctx));
        assert_int_equal(line, 6);
        assert_null(m);
    }
    vtm_ctx_free(ctx);
}

/* The quantiles of the test: chi-square(1) exactly through the normal. */
static void test_chi2_quantile(void **state)
{
    assert_float_equal(vtm__chi2_upper(1, 0.05), 3.841459, 1e-5);
    assert_float_equal(vtm__chi2_upper(1, 0.01), 6.634897, 1e-5);
    assert_float_equal(vtm__chi2_upper(1, 0.002), 9.549536, 1e-4);
    assert_float_equal(vtm__chi2_upper(1, 1e-4), 15.136705, 1e-3);
    assert_float_equal(vtm__chi2_upper(3, 0.05), 7.814728, 0.05); /* Wilson-Hilferty */
}

/* Effective sample size: about n for white noise, about n (1 - rho)/(1 + rho)
 * for AR(1), small for white noise on a slow drift and for a bias. */
static double gauss(unsigned *seed)
{
    double u = 0;
    for (int i = 0; i < 12; i++) { /* Irwin-Hall: sum of 12 uniforms - 6 */
        *seed = *seed * 1103515245u + 12345u;
        u += ((*seed >> 8) & 0xffffff) / 16777216.0;
    }
    return u - 6;
}

static void test_effective_sample_size(void **state)
{
    enum { N = 4000 };
    static double x[N];
    unsigned seed = 7;
    for (int i = 0; i < N; i++)
        x[i] = gauss(&seed);
    double ne = vtm__neff_series(x, N);
    print_message("white: n_eff %.0f of %d\n", ne, N);
    assert_true(ne > 0.75 * N && ne <= N);
    double e = 0;
    for (int i = 0; i < N; i++) {
        e = 0.9 * e + sqrt(1 - 0.81) * gauss(&seed);
        x[i] = e;
    }
    ne = vtm__neff_series(x, N);
    print_message("AR(1) 0.9: n_eff %.0f, (1 - rho)/(1 + rho) n = %.0f\n", ne, N * 0.1 / 1.9);
    assert_true(ne > 0.5 * N * 0.1 / 1.9 && ne < 1.5 * N * 0.1 / 1.9);
    for (int i = 0; i < N; i++)
        x[i] = 0.3 * gauss(&seed) + sin(2 * M_PI * i / 500.0);
    ne = vtm__neff_series(x, N);
    print_message("white on a drift: n_eff %.0f\n", ne);
    assert_true(ne < 0.05 * N);
    for (int i = 0; i < N; i++)
        x[i] = 1.0 + 0.1 * gauss(&seed); /* a bias counts as correlation */
    ne = vtm__neff_series(x, N);
    print_message("bias: n_eff %.0f\n", ne);
    assert_true(ne < 0.02 * N);
    x[5] = NAN; /* missing samples are skipped */
    assert_true(isfinite(vtm__neff_series(x, N)));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_candidates_two_mass),
        cmocka_unit_test(test_candidates_loop),
        cmocka_unit_test(test_transformations_mean_their_kind),
        cmocka_unit_test(test_merged_text),
        cmocka_unit_test(test_sensors),
        cmocka_unit_test(test_name_clash),
        cmocka_unit_test(test_chi2_quantile),
        cmocka_unit_test(test_effective_sample_size),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
