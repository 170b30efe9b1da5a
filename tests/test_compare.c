/*
 * test_compare -- experiments, vtm__run and vtm_compare against closed forms.
 *
 * The model: a thermal mass C = 50 kJ/K heated by Q from input load.Q and
 * losing G = 40 W/K to 20 degC. With Q constant from t0, T(t0) = T0:
 *     T(t) = Tinf + (T0 - Tinf) exp(-(t - t0) / tau),  Tinf = 20 degC + Q/G,  tau = C/G.
 * The "measured" data are that curve plus a known pattern d_i, so every
 * statistic of r = sim - meas has an exact value: rmse = sqrt(mean d^2) etc.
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

#include "study.h"

static char dir[256];

static const char model_text[] =
    "vtm: 1\nname: heatup\n"
    "inputs:\n  load: {file: load.csv, time: {column: time, unit: s}, columns: {Q: {column: Q_W, unit: W}}}\n"
    "components:\n"
    "  block:   {type: thermal_mass, C: \"50 kJ/K\", T0: \"20 degC\"}\n"
    "  ambient: {type: fixed_temperature, T: \"20 degC\"}\n"
    "  heater:  {type: heat_source, node: block, Q: load.Q}\n"
    "  skin:    {type: conductor, a: block, b: ambient, G: \"40 W/K\"}\n"
    "simulation: {start: 0, stop: \"5000 s\", rtol: 1e-10, atol: 1e-10}\n";

static const double C = 50e3, G = 40;

static double closed(double q, double t0, double T0, double t)
{
    double tinf = 20 + q / G;
    return tinf + (T0 - tinf) * exp(-(t - t0) / (C / G));
}

/* the pattern added to the curve at row i (K) */
static double dev(int i) { return 0.3 * sin(0.7 * i) + 0.05; }

static void write_file(const char *name, const char *text)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

/* data: t = 0, 10, ... 5000 s; Q; T_C = closed form from T(0) = Tstart + dev;
 * rows with i % missing_every == 3 have an empty T cell (missing_every 0: none) */
static void write_data(const char *name, double q, double Tstart, int missing_every)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "t_s,heater_W,T_C\n");
    for (int i = 0; i <= 500; i++) {
        double t = 10.0 * i;
        if (missing_every && i % missing_every == 3)
            fprintf(f, "%.17g,%.17g,\n", t, q);
        else
            fprintf(f, "%.17g,%.17g,%.17g\n", t, q, closed(q, 0, Tstart, t) + dev(i));
    }
    fclose(f);
}

static const char exp_text[] =
    "vtm-experiment: 1\nname: %s\n"
    "data: {file: %s, time: {column: t_s, unit: s}}\n"
    "drive:\n  load: {Q: {column: heater_W, unit: W}}\n"
    "measure:\n  block.T: {column: T_C, unit: degC, sigma: \"0.2 K\"}\n"
    "initial:\n  block.T0: {column: T_C, unit: degC}\n"
    "window: {start: \"1000 s\", stop: \"4000 s\"}\n";

static void write_exp(const char *file, const char *name, const char *data)
{
    char text[2048];
    snprintf(text, sizeof text, exp_text, name, data);
    write_file(file, text);
}

/* The statistics the closed form gives for data (q, Tstart, missing_every)
 * over the window 1000..4000 s, T0 = the measured value at 1000 s (row 100). */
static void expected(double q, double Tstart, int missing_every, vtm__acc *acc)
{
    double T0 = closed(q, 0, Tstart, 1000) + dev(100);
    for (int i = 100; i <= 400; i++) {
        double t = 10.0 * i, meas = closed(q, 0, Tstart, t) + dev(i) + 273.15;
        double sim = closed(q, 1000, T0, t) + 273.15;
        if (missing_every && i % missing_every == 3)
            meas = NAN;
        vtm__acc_add(acc, &sim, &meas, 1, 1.0, 273.15);
    }
}

static void check_stats(const vtm_compare_stats *got, const vtm_compare_stats *want)
{
    print_message("n %ld missing %ld rmse %.9g (want %.9g) max %.9g (%.9g) mean %.9g (%.9g) "
                  "pct %.9g (%.9g)\n", got->n, got->n_missing, got->rmse, want->rmse, got->max_abs,
                  want->max_abs, got->mean, want->mean, got->pct_of_mean, want->pct_of_mean);
    assert_int_equal(got->n, want->n);
    assert_int_equal(got->n_missing, want->n_missing);
    assert_true(fabs(got->rmse - want->rmse) < 1e-6);
    assert_true(fabs(got->max_abs - want->max_abs) < 1e-6);
    assert_true(fabs(got->mean - want->mean) < 1e-6);
    assert_true(fabs(got->pct_of_mean - want->pct_of_mean) < 1e-6);
}

static vtm_ctx *ctx;
static vtm_model *model;

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/vtm_test_compare_XXXXXX");
    assert_non_null(mkdtemp(dir));
    write_file("load.csv", "time,Q_W\n0,2000\n10000,2000\n");
    write_data("a.csv", 3000, 30, 0);
    write_data("b.csv", 2500, 25, 0);
    write_data("gaps.csv", 3000, 30, 7);
    write_exp("a.yaml", "run_a", "a.csv");
    write_exp("b.yaml", "run_b", "b.csv");
    write_exp("gaps.yaml", "run_gaps", "gaps.csv");
    ctx = vtm_ctx_new();
    assert_non_null(ctx);
    char mpath[512];
    snprintf(mpath, sizeof mpath, "%s/model.yaml", dir);
    write_file("model.yaml", model_text);
    if (vtm_model_load_file(ctx, mpath, &model))
        fail_msg("%s", vtm_errmsg(ctx));
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    vtm_model_free(model);
    vtm_ctx_free(ctx);
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : -1;
}

static vtm_experiment *load(const char *file, const char *data)
{
    char path[512], dpath[512];
    vtm_experiment *e = NULL;
    snprintf(path, sizeof path, "%s/%s", dir, file);
    if (data)
        snprintf(dpath, sizeof dpath, "%s/%s", dir, data);
    if (vtm_experiment_load_file(ctx, path, data ? dpath : NULL, &e))
        fail_msg("%s", vtm_errmsg(ctx));
    return e;
}

static long masked_of_last; /* compare_one: vtm_compare_var_masked of its result */

static void compare_one(vtm_experiment *e, vtm_compare_stats *out)
{
    vtm_compare_result *r = NULL;
    if (vtm_compare(model, &e, 1, &r))
        fail_msg("%s", vtm_errmsg(ctx));
    assert_int_equal(vtm_compare_experiment_count(r), 1);
    assert_int_equal(vtm_compare_var_count(r, 0), 1);
    assert_string_equal(vtm_compare_var_name(r, 0, 0), "block.T");
    assert_string_equal(vtm_compare_var_unit(r, 0, 0), "K");
    assert_string_equal(vtm_compare_var_data_unit(r, 0, 0), "degC");
    assert_int_equal(vtm_compare_stats_of(r, 0, 0, out), VTM_OK);
    masked_of_last = vtm_compare_var_masked(r, 0, 0);
    assert_int_equal(vtm_compare_var_masked(r, -1, 0), masked_of_last); /* pooled: the same one */
    vtm_compare_free(r);
}

/* drive (3000 W instead of the model's 2000 W), initial (T0 from the data at
 * 1000 s) and window (1000..4000 s: 301 rows) against the closed form */
static void test_closed_form(void **state)
{
    (void)state;
    vtm_experiment *e = load("a.yaml", NULL);
    assert_string_equal(vtm_experiment_name(e), "run_a");
    vtm_compare_stats got, want;
    vtm__acc acc = {0};
    compare_one(e, &got);
    expected(3000, 30, 0, &acc);
    vtm__acc_end(&acc, 1.0, &want);
    assert_int_equal(want.n, 301);
    check_stats(&got, &want);
    /* the residual is the pattern: rmse well away from 0 */
    assert_true(got.rmse > 0.1);
    vtm_experiment_free(e);
}

/* empty measured cells: skipped and counted */
static void test_missing_samples(void **state)
{
    (void)state;
    vtm_experiment *e = load("gaps.yaml", NULL);
    vtm_compare_stats got, want;
    vtm__acc acc = {0};
    compare_one(e, &got);
    expected(3000, 30, 7, &acc);
    vtm__acc_end(&acc, 1.0, &want);
    assert_int_equal(want.n_missing, 43); /* i in 100..400 with i % 7 == 3 */
    assert_int_equal(want.n + want.n_missing, 301);
    check_stats(&got, &want);
    assert_int_equal(masked_of_last, 0); /* empty cells: missing, not masked */
    vtm_experiment_free(e);
}

/* --data: the same experiment file on other data */
static void test_data_override(void **state)
{
    (void)state;
    vtm_experiment *e = load("a.yaml", "b.csv");
    vtm_compare_stats got, want;
    vtm__acc acc = {0};
    compare_one(e, &got);
    expected(2500, 25, 0, &acc);
    vtm__acc_end(&acc, 1.0, &want);
    check_stats(&got, &want);
    vtm_experiment_free(e);
}

/* pooled over two experiments: the statistics of all rows together */
static void test_pooled(void **state)
{
    (void)state;
    vtm_experiment *e[2] = {load("a.yaml", NULL), load("b.yaml", NULL)};
    vtm_compare_result *r = NULL;
    if (vtm_compare(model, e, 2, &r))
        fail_msg("%s", vtm_errmsg(ctx));
    assert_int_equal(vtm_compare_experiment_count(r), 2);
    assert_string_equal(vtm_compare_experiment_name(r, 1), "run_b");
    assert_int_equal(vtm_compare_var_count(r, -1), 1);
    vtm_compare_stats got, want, ga, gb;
    vtm__acc acc = {0}, aa = {0}, ab = {0};
    expected(3000, 30, 0, &acc);
    expected(2500, 25, 0, &acc);
    expected(3000, 30, 0, &aa);
    expected(2500, 25, 0, &ab);
    vtm__acc_end(&acc, 1.0, &want);
    vtm_compare_stats wa, wb;
    vtm__acc_end(&aa, 1.0, &wa);
    vtm__acc_end(&ab, 1.0, &wb);
    assert_int_equal(vtm_compare_stats_of(r, -1, 0, &got), VTM_OK);
    assert_int_equal(got.n, 602);
    check_stats(&got, &want);
    vtm_compare_stats_of(r, 0, 0, &ga);
    vtm_compare_stats_of(r, 1, 0, &gb);
    check_stats(&ga, &wa);
    check_stats(&gb, &wb);
    /* pooled rmse^2 is the mean of the two (equal n) */
    assert_true(fabs(got.rmse * got.rmse - 0.5 * (ga.rmse * ga.rmse + gb.rmse * gb.rmse)) < 1e-9);
    /* the series: 301 rows from 1000 s, simulated = the closed form */
    const double *t, *sim, *meas;
    assert_int_equal(vtm_compare_series(r, 0, 0, &t, &sim, &meas), 301);
    double T0 = closed(3000, 0, 30, 1000) + dev(100);
    assert_true(fabs(t[0] - 1000) < 1e-12 && fabs(t[300] - 4000) < 1e-12);
    assert_true(fabs(sim[150] - (closed(3000, 1000, T0, t[150]) + 273.15)) < 1e-6);
    vtm_compare_free(r);
    vtm_experiment_free(e[0]);
    vtm_experiment_free(e[1]);
}

/* vtm__run at irregular times (repeats included) equals a run to each time,
 * and the closed form of the model's own input (2000 W from 20 degC) */
static void test_run_irregular_times(void **state)
{
    (void)state;
    static const double times[] = {0, 0.37, 7, 7, 100.5, 1234.5678, 1234.6, 4999.9, 5000};
    enum { N = sizeof times / sizeof *times };
    const char *vars[] = {"block.T", "skin.Q"};
    double values[2 * N], dv[N];
    vtm__runreq rq = {0};
    rq.nvars = 2;
    rq.vars = vars;
    rq.ntimes = N;
    rq.times = times;
    rq.values = values;
    if (vtm__run(model, &rq, NULL))
        fail_msg("%s", vtm_errmsg(ctx));
    for (int k = 0; k < N; k++) {
        vtm_sim *s = NULL;
        if (vtm_sim_new(model, &s) || vtm_sim_run(s, times[k]))
            fail_msg("%s", vtm_errmsg(ctx));
        dv[k] = vtm_sim_var_value(s, vtm_sim_var_index(s, "block.T"));
        vtm_sim_free(s);
        double want = closed(2000, 0, 20, times[k]) + 273.15;
        print_message("t %.6g: sampled %.12g, run to it %.12g, closed form %.12g\n", times[k],
                      values[k], dv[k], want);
        assert_true(fabs(values[k] - dv[k]) < 1e-6);
        assert_true(fabs(values[k] - want) < 1e-6);
        /* skin.Q = G (T - 20 degC) */
        assert_true(fabs(values[N + k] - G * (values[k] - 293.15)) < 1e-6);
    }
}

/* samples come from the dense output: 5001 sample times cost no more steps
 * than 2 (the integrator is not stopped at each) */
static void test_samples_cost_no_steps(void **state)
{
    (void)state;
    enum { N = 5001 };
    double *t = calloc(N, sizeof(double)), *v = calloc(N, sizeof(double));
    assert_true(t && v);
    for (int k = 0; k < N; k++)
        t[k] = k;
    const char *vars[] = {"block.T"};
    vtm__runreq rq = {0};
    rq.nvars = 1;
    rq.vars = vars;
    rq.ntimes = N;
    rq.times = t;
    rq.values = v;
    vtm_stats many, few;
    if (vtm__run(model, &rq, &many))
        fail_msg("%s", vtm_errmsg(ctx));
    double t2[] = {0, 5000}, v2[2];
    rq.ntimes = 2;
    rq.times = t2;
    rq.values = v2;
    if (vtm__run(model, &rq, &few))
        fail_msg("%s", vtm_errmsg(ctx));
    print_message("steps with %d samples %ld, with 2 %ld\n", N, many.steps, few.steps);
    assert_true(many.steps > 10);
    assert_int_equal(many.steps, few.steps);
    print_message("T(5000 s): %.17g and %.17g\n", v[N - 1], v2[1]);
    assert_true(fabs(v2[1] - v[N - 1]) < 1e-9 * v2[1]);
    free(t);
    free(v);
}

/* the model is unchanged by vtm__run: parameters, start/stop, inputs; two
 * runs with other values give the same numbers as before */
static void test_model_unchanged(void **state)
{
    (void)state;
    vtm_experiment *e = load("a.yaml", NULL);
    const double *tt = vtm__experiment_times(e);
    int nt = vtm__experiment_nrows(e);
    const char *vars[] = {"block.T"};
    const char *pn[] = {"skin.G"};
    double pv[] = {55.0};
    double *v1 = calloc((size_t)nt, sizeof(double)), *v2 = calloc((size_t)nt, sizeof(double)),
           *v3 = calloc((size_t)nt, sizeof(double));
    assert_true(v1 && v2 && v3);
    double G0, T00;
    assert_int_equal(vtm_model_get_param(model, "skin.G", &G0), VTM_OK);
    assert_int_equal(vtm_model_get_param(model, "block.T0", &T00), VTM_OK);
    vtm__runreq rq = {0};
    rq.exp = e;
    rq.nparams = 1;
    rq.pnames = pn;
    rq.pvalues = pv;
    rq.nvars = 1;
    rq.vars = vars;
    rq.ntimes = nt;
    rq.times = tt;
    rq.values = v1;
    if (vtm__run(model, &rq, NULL))
        fail_msg("%s", vtm_errmsg(ctx));
    rq.nparams = 0; /* the model's G */
    rq.values = v3;
    if (vtm__run(model, &rq, NULL))
        fail_msg("%s", vtm_errmsg(ctx));
    rq.nparams = 1;
    rq.values = v2;
    if (vtm__run(model, &rq, NULL))
        fail_msg("%s", vtm_errmsg(ctx));
    for (int k = 0; k < nt; k++)
        assert_true(v1[k] == v2[k]);
    /* G = 55 W/K is not the model's 40 W/K */
    assert_true(fabs(v1[nt - 1] - v3[nt - 1]) > 1);
    double G1, T01;
    assert_int_equal(vtm_model_get_param(model, "skin.G", &G1), VTM_OK);
    assert_int_equal(vtm_model_get_param(model, "block.T0", &T01), VTM_OK);
    assert_true(G1 == G0 && T01 == T00);
    assert_true(vtm_model_start(model) == 0 && vtm_model_stop(model) == 5000);
    /* the model's own input again (2000 W), not the experiment's */
    vtm_sim *s = NULL;
    if (vtm_sim_new(model, &s) || vtm_sim_run(s, 5000))
        fail_msg("%s", vtm_errmsg(ctx));
    assert_true(fabs(vtm_sim_var_value(s, vtm_sim_var_index(s, "block.T")) -
                     (closed(2000, 0, 20, 5000) + 273.15)) < 1e-6);
    vtm_sim_free(s);
    /* sensitivities are not there yet: refused, model untouched */
    rq.nsens = 1;
    assert_int_equal(vtm__run(model, &rq, NULL), VTM_EINVAL);
    free(v1);
    free(v2);
    free(v3);
    vtm_experiment_free(e);
}

/* experiment errors point at the file and place */
static void test_errors(void **state)
{
    (void)state;
    vtm_experiment *e = NULL;
    char path[512];
    write_file("bad1.yaml", "vtm-experiment: 1\ndata: {file: a.csv, time: {column: t_s, unit: s}}\n"
                            "measure:\n  block.T: {column: T_C, unit: degC, sigm: 1}\n");
    snprintf(path, sizeof path, "%s/bad1.yaml", dir);
    assert_int_equal(vtm_experiment_load_file(ctx, path, NULL, &e), VTM_EMODEL);
    assert_non_null(strstr(vtm_errmsg(ctx), "bad1.yaml:4:"));
    assert_non_null(strstr(vtm_errmsg(ctx), "did you mean 'sigma'"));
    write_file("bad2.yaml", "vtm-experiment: 1\ndata: {file: a.csv, time: {column: t_s, unit: s}}\n"
                            "measure:\n  block.TT: {column: T_C, unit: degC}\n");
    snprintf(path, sizeof path, "%s/bad2.yaml", dir);
    assert_int_equal(vtm_experiment_load_file(ctx, path, NULL, &e), VTM_OK);
    vtm_compare_result *r = NULL;
    assert_int_equal(vtm_compare(model, &e, 1, &r), VTM_EMODEL);
    assert_null(r);
    assert_non_null(strstr(vtm_errmsg(ctx), "bad2.yaml:4:3: error:"));
    assert_non_null(strstr(vtm_errmsg(ctx), "did you mean 'block.T'"));
    vtm_experiment_free(e);
}

/* ---- mask: logging freezes and excluded intervals ---------------------------- */

/* data like write_data(q = 3000, Tstart = 30) whose rows 201..260 (2010..2600 s)
 * repeat row 200's text: a logger frozen for 600 s (the heater column is
 * constant over the whole log, the temperature is not) */
static void write_frozen(const char *name)
{
    char path[512], row[200] = "";
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "t_s,heater_W,T_C\n");
    for (int i = 0; i <= 500; i++) {
        if (i <= 200 || i > 260)
            snprintf(row, sizeof row, "%.17g,%.17g", 3000.0, closed(3000, 0, 30, 10.0 * i) + dev(i));
        fprintf(f, "%.17g,%s\n", 10.0 * i, row);
    }
    fclose(f);
}

static void write_mask_exp(const char *file, const char *data, const char *mask)
{
    char text[2048];
    snprintf(text, sizeof text, exp_text, file, data);
    snprintf(text + strlen(text), sizeof text - strlen(text), "mask: %s\n", mask);
    write_file(file, text);
}

/* the statistics of the window 1000..4000 s with the frozen rows' measured
 * values: masked (NaN) or, unmasked, the stale copy of row 200 */
static void expected_frozen(int masked, vtm__acc *acc)
{
    double T0 = closed(3000, 0, 30, 1000) + dev(100);
    for (int i = 100; i <= 400; i++) {
        int k = i > 200 && i <= 260 ? 200 : i;
        double meas = closed(3000, 0, 30, 10.0 * k) + dev(k) + 273.15;
        double sim = closed(3000, 1000, T0, 10.0 * i) + 273.15;
        if (masked && k != i)
            meas = NAN;
        vtm__acc_add(acc, &sim, &meas, 1, 1.0, 273.15);
    }
}

/* frozen: "300 s": the 60 stale rows are missing samples (n 241, n_missing 60)
 * and every statistic is that of the other rows; "700 s" (longer than the
 * 600 s freeze) masks nothing and the stale rows count; columns: [heater_W]
 * (constant all along) would call the whole log a freeze: every window row
 * masked, an error. So a column that is legitimately constant is no freeze
 * while another column changes, which is why every column is the default. */
static void test_mask_frozen(void **state)
{
    (void)state;
    write_frozen("frozen.csv");
    vtm_compare_stats got, want;
    double rmse[2];
    for (int pass = 0; pass < 2; pass++) {
        write_mask_exp("frozen.yaml", "frozen.csv", pass ? "{frozen: \"700 s\"}" : "{frozen: \"5 min\"}");
        vtm_experiment *e = load("frozen.yaml", NULL);
        assert_int_equal(vtm__experiment_masked_rows(e), pass ? 0 : 60);
        assert_int_equal(vtm__experiment_measured_missing(e, 0), pass ? 0 : 60);
        /* window row k is data row 100 + k */
        assert_int_equal(vtm__experiment_masked(e, 101), !pass); /* row 201: the first copy */
        assert_int_equal(vtm__experiment_masked(e, 100), 0);     /* row 200: the last real one */
        assert_int_equal(vtm__experiment_masked(e, 160), !pass); /* row 260: the last copy */
        assert_int_equal(vtm__experiment_masked(e, 161), 0);
        vtm__acc acc = {0};
        compare_one(e, &got);
        expected_frozen(!pass, &acc);
        vtm__acc_end(&acc, 1.0, &want);
        assert_int_equal(want.n, pass ? 301 : 241);
        assert_int_equal(masked_of_last, pass ? 0 : 60);
        check_stats(&got, &want);
        rmse[pass] = got.rmse;
        vtm_experiment_free(e);
    }
    /* the stale rows are what the mask takes out: 0.23 K against 1.30 K */
    assert_true(rmse[0] < 0.25 && rmse[1] > 1.2);
    write_mask_exp("frozen.yaml", "frozen.csv", "{frozen: \"60 s\", columns: [heater_W]}");
    char path[512];
    vtm_experiment *e = NULL;
    snprintf(path, sizeof path, "%s/frozen.yaml", dir);
    assert_int_equal(vtm_experiment_load_file(ctx, path, NULL, &e), VTM_EMODEL);
    assert_non_null(strstr(vtm_errmsg(ctx), "frozen.yaml:11:7: error: mask masks every row"));
}

/* the bridge: Q_i = 1000 + 2 i W and T_i = 30 + 0.01 i degC at t_i = 10 i s;
 * rows 201..260 repeat row 200 (a freeze inside), rows 461..500 repeat row
 * 460 (a 400 s freeze at the end), exclude [0 s, 50 s] masks rows 0..5 (the start).
 * The drive is then linear from row 200 to row 261, which for a ramp is the
 * ramp itself, 1000 + 2 i; held at row 460 (1920 W) at the end and at row 6
 * (1012 W) at the start; measured values are NaN on the 106 masked rows; the
 * initial value at the masked start is row 6's, 30.06 degC. */
static void test_mask_bridge(void **state)
{
    (void)state;
    char path[512];
    snprintf(path, sizeof path, "%s/ramp.csv", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "t_s,heater_W,T_C\n");
    for (int i = 0; i <= 500; i++) {
        int k = i > 200 && i <= 260 ? 200 : i > 460 ? 460 : i;
        fprintf(f, "%d,%d,%.2f\n", 10 * i, 1000 + 2 * k, 30 + 0.01 * k);
    }
    fclose(f);
    write_file("ramp.yaml", "vtm-experiment: 1\n"
                            "data: {file: ramp.csv, time: {column: t_s, unit: s}}\n"
                            "drive:\n  load: {Q: {column: heater_W, unit: W}}\n"
                            "measure:\n  block.T: {column: T_C, unit: degC}\n"
                            "initial:\n  block.T0: {column: T_C, unit: degC}\n"
                            "mask: {frozen: \"300 s\", exclude: [[\"0 s\", \"50 s\"]]}\n");
    vtm_experiment *e = load("ramp.yaml", NULL);
    assert_int_equal(vtm__experiment_nrows(e), 501);
    assert_int_equal(vtm__experiment_masked_rows(e), 106);
    int input;
    vtm__input *in = NULL;
    if (vtm__experiment_bind_inputs(e, model, &input, &in))
        fail_msg("%s", vtm_errmsg(ctx));
    assert_int_equal(in->nt, 501);
    const double *meas = vtm__experiment_measured_values(e, 0);
    for (int i = 0; i <= 500; i++) {
        double want = i <= 5 ? 1012 : i > 460 ? 1920 : 1000 + 2 * i;
        int masked = i <= 5 || (i > 200 && i <= 260) || i > 460;
        if (fabs(in->col[0][i] - want) > 1e-9 * want)
            fail_msg("row %d: drive %.17g W, want %.17g W", i, in->col[0][i], want);
        assert_int_equal(vtm__experiment_masked(e, i), masked);
        assert_int_equal(isnan(meas[i]), masked);
        if (!masked)
            assert_true(fabs(meas[i] - (303.15 + 0.01 * i)) < 1e-9);
    }
    vtm__input_free(in);
    double v;
    int row;
    assert_int_equal(vtm__experiment_initial_value(e, 0, &v, &row), 0);
    assert_true(fabs(v - 303.21) < 1e-9);
    vtm_compare_stats got;
    compare_one(e, &got);
    assert_int_equal(got.n, 395);
    assert_int_equal(got.n_missing, 106);
    assert_int_equal(masked_of_last, 106);
    vtm_experiment_free(e);
}

/* steady: true: each row's Q held, solved to steady state T = 20 degC + Q/G;
 * the statistics are those of the added pattern; parameters by name apply to
 * every point; a model with no steady state is an error naming the point */
static void test_steady(void **state)
{
    (void)state;
    static const double q[] = {500, 1000, 2500, 4000, 6000};
    char text[1024] = "Q_W,T_C\n";
    for (int i = 0; i < 5; i++)
        snprintf(text + strlen(text), sizeof text - strlen(text), "%g,%.17g\n", q[i],
                 i == 2 ? NAN : 20 + q[i] / G + dev(i));
    /* the row of 2500 W has no measured value: an empty cell */
    char *nan = strstr(text, "2500,");
    assert_non_null(nan);
    memmove(nan + 5, strchr(nan, '\n'), strlen(strchr(nan, '\n')) + 1);
    write_file("points.csv", text);
    write_file("steady.yaml", "vtm-experiment: 1\nsteady: true\ndata: {file: points.csv}\n"
                              "drive:\n  load: {Q: {column: Q_W, unit: W}}\n"
                              "measure:\n  block.T: {column: T_C, unit: degC}\n");
    vtm_experiment *e = load("steady.yaml", NULL);
    vtm_compare_stats got, want;
    vtm__acc acc = {0};
    compare_one(e, &got);
    for (int i = 0; i < 5; i++) {
        double sim = 293.15 + q[i] / G, meas = i == 2 ? NAN : sim + dev(i);
        vtm__acc_add(&acc, &sim, &meas, 1, 1.0, 273.15);
    }
    vtm__acc_end(&acc, 1.0, &want);
    assert_int_equal(want.n, 4);
    check_stats(&got, &want);
    /* vtm__run at points 5 and 2 with G = 50 W/K: T = 20 degC + Q/50 */
    const double pts[] = {2, 5};
    const char *vars[] = {"block.T"}, *pn[] = {"skin.G"};
    double pv[] = {50}, vals[2];
    vtm__runreq rq = {0};
    rq.exp = e;
    rq.nparams = 1;
    rq.pnames = pn;
    rq.pvalues = pv;
    rq.nvars = 1;
    rq.vars = vars;
    rq.ntimes = 2;
    rq.times = pts;
    rq.values = vals;
    if (vtm__run(model, &rq, NULL))
        fail_msg("%s", vtm_errmsg(ctx));
    assert_true(fabs(vals[0] - (293.15 + 1000 / 50.0)) < 1e-6);
    assert_true(fabs(vals[1] - (293.15 + 6000 / 50.0)) < 1e-6);
    /* no steady state: a block heated without loss drifts */
    vtm_model *drift = NULL;
    char dpath[512];
    snprintf(dpath, sizeof dpath, "%s/drift.yaml", dir);
    write_file("drift.yaml",
               "vtm: 1\nname: drift\ninputs:\n  load: {file: load.csv, time: {column: time, unit: s}, "
               "columns: {Q: {column: Q_W, unit: W}}}\ncomponents:\n"
               "  block: {type: thermal_mass, C: \"50 kJ/K\", T0: \"20 degC\"}\n"
               "  heater: {type: heat_source, node: block, Q: load.Q}\n"
               "simulation: {stop: 10}\n");
    if (vtm_model_load_file(ctx, dpath, &drift))
        fail_msg("%s", vtm_errmsg(ctx));
    vtm_compare_result *r = NULL;
    assert_int_equal(vtm_compare(drift, &e, 1, &r), VTM_ESOLVER);
    print_message("%s\n", vtm_errmsg(ctx));
    assert_non_null(strstr(vtm_errmsg(ctx), "operating point 1 ("));
    assert_non_null(strstr(vtm_errmsg(ctx), "points.csv line 2) is not steady after 1e+08 s"));
    assert_non_null(strstr(vtm_errmsg(ctx), "block.T"));
    vtm_model_free(drift);
    vtm_experiment_free(e);
}

/* d block.T / d skin.G from vtm__run's sensitivities against the closed form
 * of the model's own run (Q = 2000 W, T0 = Ta): T = Ta + Q/G (1 - e),
 * e = exp(-G t / C), so  dT/dG = -Q/G^2 (1 - e) + Q/G (t/C) e;
 * and at steady operating points T = Ta + Q/G: dT/dG = -Q/G^2. */
static void test_sensitivities(void **state)
{
    (void)state;
    static const double times[] = {0, 100, 1250, 3000, 5000};
    const char *vars[] = {"block.T"}, *pn[] = {"skin.G"};
    double pv[] = {40}, vals[5], dv[5];
    vtm__runreq rq = {0};
    rq.nparams = 1;
    rq.pnames = pn;
    rq.pvalues = pv;
    rq.nsens = 1;
    rq.nvars = 1;
    rq.vars = vars;
    rq.ntimes = 5;
    rq.times = times;
    rq.values = vals;
    rq.dvalues = dv;
    if (vtm__run(model, &rq, NULL))
        fail_msg("%s", vtm_errmsg(ctx));
    for (int k = 0; k < 5; k++) {
        double t = times[k], e = exp(-G * t / C), q = 2000;
        double want = -q / (G * G) * (1 - e) + q / G * (t / C) * e;
        print_message("t %g: dT/dG %.9g, closed form %.9g\n", t, dv[k], want);
        assert_true(fabs(dv[k] - want) < 1e-5 * fabs(want) + 1e-9);
    }
    /* steady points (test_steady wrote the experiment): 1000 and 6000 W */
    vtm_experiment *e = load("steady.yaml", NULL);
    const double pts[] = {2, 5};
    rq.exp = e;
    rq.ntimes = 2;
    rq.times = pts;
    if (vtm__run(model, &rq, NULL))
        fail_msg("%s", vtm_errmsg(ctx));
    for (int k = 0; k < 2; k++) {
        double q = k ? 6000 : 1000, want = -q / (G * G);
        print_message("point %g: dT/dG %.9g, closed form %.9g\n", pts[k], dv[k], want);
        assert_true(fabs(dv[k] - want) < 1e-5 * fabs(want));
    }
    vtm_experiment_free(e);
    /* no dvalues: refused */
    rq.dvalues = NULL;
    assert_int_equal(vtm__run(model, &rq, NULL), VTM_EINVAL);
}

/* A model input's column is a variable (build.c): measured, it shows the
 * experiment's drive data (3000 W), not the model's own input (2000 W); a
 * harmless check of the data against itself. */
static void test_measure_driven_input(void **state)
{
    (void)state;
    write_file("q.yaml", "vtm-experiment: 1\nname: run_q\n"
                         "data: {file: a.csv, time: {column: t_s, unit: s}}\n"
                         "drive:\n  load: {Q: {column: heater_W, unit: W}}\n"
                         "measure:\n  load.Q: {column: heater_W, unit: W}\n");
    vtm_experiment *e = load("q.yaml", NULL);
    vtm_compare_result *r = NULL;
    if (vtm_compare(model, &e, 1, &r))
        fail_msg("%s", vtm_errmsg(ctx));
    assert_string_equal(vtm_compare_var_name(r, 0, 0), "load.Q");
    assert_string_equal(vtm_compare_var_unit(r, 0, 0), "W");
    vtm_compare_stats st;
    assert_int_equal(vtm_compare_stats_of(r, 0, 0, &st), VTM_OK);
    /* every row, and no residual (the model's 2000 W would leave 1000 W) */
    assert_int_equal(st.n, 501);
    assert_int_equal(st.n_missing, 0);
    assert_true(st.max_abs < 1e-9);
    vtm_compare_free(r);
    vtm_experiment_free(e);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_closed_form),
        cmocka_unit_test(test_measure_driven_input),
        cmocka_unit_test(test_missing_samples),
        cmocka_unit_test(test_data_override),
        cmocka_unit_test(test_pooled),
        cmocka_unit_test(test_run_irregular_times),
        cmocka_unit_test(test_samples_cost_no_steps),
        cmocka_unit_test(test_model_unchanged),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_mask_frozen),
        cmocka_unit_test(test_mask_bridge),
        cmocka_unit_test(test_steady),
        cmocka_unit_test(test_sensitivities),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
