/*
 * test_calibrate.c -- vtm__calibrate (calibrate.c) and the public vtm_calibrate.
 *
 * The model is a lumped block heated through an input, C dT/dt = Q - G (T - Ta); its
 * "measured" data are the closed form
 *     T(t) = Ta + Q/G + (T0 - Ta - Q/G) exp(-G t / C),  G = 40 W/K, C = 50 kJ/K,
 * written to 9 digits, for two experiments (2 kW from 20 degC; 800 W from 45 degC) and a
 * holdout (3 kW from 30 degC), with missing cells. The model starts from G = 30 W/K and
 * C = 60 kJ/K. Asserted: the fit recovers G and C to 1e-5; the residual rows the result
 * keeps (for diagnose) are sim - meas and (sim - meas) / sigma with NaN where a sample is
 * missing, their count is the fit's residual count, and the rmse values follow from them;
 * the start-value rows equal a direct vtm__run; the holdout is not fitted; the bounds
 * syntax; the error paths; the public API and vtm_calibrate_apply; with sensitivities, the
 * same fit as finite differences, and "mixed" when one parameter (an old-layout type) has
 * none; G, C and Q fitted to one heat-up named as the combination the data cannot separate.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "study.h"

#define assert_near(got, want, tol)                                                         \
    do {                                                                                    \
        double g_ = (got), w_ = (want), t_ = (tol);                                         \
        if (!(fabs(g_ - w_) <= t_))                                                         \
            fail_msg("%s = %.17g, want %.17g +- %.3g", #got, g_, w_, t_);                   \
    } while (0)

static char dir[256];

static const char model_text[] =
    "vtm: 1\n"
    "name: calib_block\n"
    "inputs:\n"
    "  load: {file: load.csv, time: {column: time, unit: s}, columns: {Q: {column: Q_W, unit: W}}}\n"
    "components:\n"
    "  block:   {type: thermal_mass, C: \"60 kJ/K\", T0: \"20 degC\"}\n"
    "  ambient: {type: fixed_temperature, T: \"20 degC\"}\n"
    "  heater:  {type: heat_source, node: block, Q: load.Q}\n"
    "  skin:    {type: conductor, a: block, b: ambient, G: \"30 W/K\"}\n"
    "simulation: {start: 0, stop: \"3000 s\", rtol: 1e-9, atol: 1e-9}\n";

static void write_file(const char *name, const char *text)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

/* experiment NAME: heater Q [W] from T0 [degC], 201 rows every 15 s; rows in `missing`
 * (terminated by -1) have no measured value */
static void write_experiment(const char *name, double Q, double T0, const int *missing)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s.csv", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "t_s,heater_W,T_C,T0_C\n");
    for (int i = 0; i <= 200; i++) {
        double t = 15.0 * i, Tinf = 20.0 + Q / 40.0;
        double T = Tinf + (T0 - Tinf) * exp(-40.0 * t / 50e3);
        int miss = 0;
        for (int k = 0; missing && missing[k] >= 0; k++)
            miss |= missing[k] == i;
        if (miss)
            fprintf(f, "%g,%g,,%g\n", t, Q, T0);
        else
            fprintf(f, "%g,%g,%.9f,%g\n", t, Q, T, T0);
    }
    fclose(f);
    char text[1024];
    snprintf(text, sizeof text,
             "vtm-experiment: 1\nname: %s\ndata: {file: %s.csv, time: {column: t_s, unit: s}}\n"
             "drive:\n  load: {Q: {column: heater_W, unit: W}}\n"
             "measure:\n  block.T: {column: T_C, unit: degC, sigma: \"0.1 K\"}\n"
             "initial:\n  block.T0: {column: T0_C, unit: degC}\n", name, name);
    char yname[300];
    snprintf(yname, sizeof yname, "%s.yaml", name);
    write_file(yname, text);
}

static int setup(void **state)
{
    snprintf(dir, sizeof dir, "/tmp/vtm_test_calibrate_XXXXXX");
    if (!mkdtemp(dir))
        return -1;
    write_file("load.csv", "time,Q_W\n0,2000\n3000,2000\n");
    write_file("model.yaml", model_text);
    static const int miss_a[] = {3, 77, -1};
    write_experiment("run_a", 2000, 20, miss_a);
    write_experiment("run_b", 800, 45, NULL);
    write_experiment("run_c", 3000, 30, NULL);
    return 0;
}

static int teardown(void **state)
{
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : -1;
}

typedef struct fixture {
    vtm_ctx *ctx;
    vtm_model *m;
    vtm__experiment *e[3];
} fixture;

static void open_fixture(fixture *fx)
{
    char path[512];
    fx->ctx = vtm_ctx_new();
    assert_non_null(fx->ctx);
    snprintf(path, sizeof path, "%s/model.yaml", dir);
    assert_int_equal(vtm_model_load_file(fx->ctx, path, &fx->m), VTM_OK);
    const char *names[3] = {"run_a", "run_b", "run_c"};
    for (int i = 0; i < 3; i++) {
        snprintf(path, sizeof path, "%s/%s.yaml", dir, names[i]);
        if (vtm__experiment_load(fx->ctx, path, NULL, &fx->e[i]) != VTM_OK)
            fail_msg("%s", vtm_errmsg(fx->ctx));
    }
}

static void close_fixture(fixture *fx)
{
    for (int i = 0; i < 3; i++)
        vtm__experiment_free(fx->e[i]);
    vtm_model_free(fx->m);
    vtm_ctx_free(fx->ctx);
}

static const char *params[] = {"skin.G", "block.C"};

static void test_fit_and_rows(void **state)
{
    fixture fx;
    open_fixture(&fx);
    vtm__calopts o = {.holdout = &fx.e[2], .nholdout = 1, .gradient = VTM__GRAD_FD};
    vtm__calresult res;
    vtm_status st = vtm__calibrate(fx.m, fx.e, 2, params, 2, &o, &res);
    if (st)
        fail_msg("%s", vtm_errmsg(fx.ctx));
    if (!res.lsq.converged)
        fail_msg("not converged: %s, gn %g, cost %g, s2 %g, it %d, G %.10g C %.10g", res.lsq.reason,
                 res.lsq.gn_decrease, res.lsq.cost, res.lsq.s2, res.lsq.iterations, res.value[0],
                 res.value[1]);
    assert_near(res.value[0], 40.0, 4e-4);
    assert_near(res.value[1], 50e3, 0.5);
    assert_near(res.start[0], 30.0, 0);
    assert_near(res.start[1], 60e3, 0);
    assert_string_equal(res.unit[0], "W/K");
    assert_string_equal(res.gradient, "finite_difference");
    assert_int_equal(res.m, 2 * 201 - 2);
    assert_int_equal(res.lsq.m, res.m);
    assert_true(res.nruns > 10);
    /* the model is as it was */
    double v;
    assert_int_equal(vtm_model_get_param(fx.m, "skin.G", &v), VTM_OK);
    assert_near(v, 30.0, 0);

    /* rows: fitted experiments first, then the holdout */
    assert_int_equal(res.nexp, 3);
    assert_false(res.exps[0].holdout);
    assert_false(res.exps[1].holdout);
    assert_true(res.exps[2].holdout);
    assert_string_equal(res.exps[2].name, "run_c");
    double num = 0, den = 0, num0 = 0;
    long count = 0;
    for (int x = 0; x < 3; x++) {
        const vtm__calexp *e = &res.exps[x];
        assert_int_equal(e->nseries, 1);
        const vtm__calseries *s = &e->series[0];
        assert_string_equal(s->name, "block.T");
        assert_string_equal(s->unit, "K");
        assert_int_equal(s->n, 201);
        assert_near(s->sigma, 0.1, 1e-15);
        assert_int_equal(s->count, x == 0 ? 199 : 201);
        double sx = 0;
        for (int i = 0; i < s->n; i++) {
            if (isnan(s->meas[i])) {
                assert_true(isnan(s->r[i]) && isnan(s->w[i]));
                assert_true(x == 0 && (i == 3 || i == 77));
                continue;
            }
            assert_near(s->r[i], s->sim[i] - s->meas[i], 0);
            assert_near(s->w[i], s->r[i] / s->sigma, 1e-15);
            assert_true(fabs(s->r[i]) < 1e-4);       /* the fit is exact to the data's 1e-9 */
            sx += s->r[i] * s->r[i];
            if (x < 2) {
                num += s->w[i] * s->w[i];
                den += 1 / (s->sigma * s->sigma);
                num0 += pow((s->sim0[i] - s->meas[i]) / s->sigma, 2);
                count++;
            }
        }
        assert_near(s->rmse_after, sqrt(sx / s->count), 1e-12);
        assert_near(e->rmse_after, s->rmse_after, 1e-12);   /* one variable: the same */
    }
    assert_int_equal(count, res.m);
    assert_near(res.lsq.cost, num, 1e-9 * num + 1e-20);
    /* (the fit's own first point is p(t(p0)), an ulp from p0: a run 1e-7 apart) */
    assert_near(res.lsq.cost0, num0, 1e-6 * num0);
    assert_near(res.rmse_after, sqrt(num / den), 1e-12);
    assert_near(res.rmse_before, sqrt(num0 / den), 1e-9);
    assert_true(res.rmse_before > 1.0);
    assert_true(res.exps[2].rmse_before > 1.0 && res.exps[2].rmse_after < 1e-4);

    /* the start rows are a plain vtm__run with the model's values */
    const vtm__calseries *s = &res.exps[1].series[0];
    double *vals = malloc(sizeof *vals * 201);
    const char *vars[] = {"block.T"};
    vtm__runreq rq = {.exp = fx.e[1], .nvars = 1, .vars = vars, .ntimes = 201,
                      .times = vtm__experiment_times(fx.e[1]), .values = vals};
    assert_int_equal(vtm__run(fx.m, &rq, NULL), VTM_OK);
    for (int i = 0; i < 201; i++)
        assert_near(s->sim0[i], vals[i], 0);
    free(vals);
    vtm__calresult_free(&res);
    close_fixture(&fx);
}

static void test_bounds_text(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    char path[512], msg[512];
    snprintf(path, sizeof path, "%s/model.yaml", dir);
    assert_int_equal(vtm_model_load_file(ctx, path, &m), VTM_OK);   /* units ready */
    double lo, hi;
    assert_int_equal(vtm__calib_bounds(ctx, "10..100 W/K", "W/K", &lo, &hi, msg, sizeof msg), 0);
    assert_near(lo, 10, 0);
    assert_near(hi, 100, 0);
    assert_int_equal(vtm__calib_bounds(ctx, "10..100 kW/K", "W/K", &lo, &hi, msg, sizeof msg), 0);
    assert_near(lo, 1e4, 1e-9);   /* a bare LO takes HI's unit */
    assert_near(hi, 1e5, 1e-9);
    assert_int_equal(vtm__calib_bounds(ctx, "10 degC..30 degC", "K", &lo, &hi, msg, sizeof msg), 0);
    assert_near(lo, 283.15, 1e-9);
    assert_near(hi, 303.15, 1e-9);
    assert_int_equal(vtm__calib_bounds(ctx, "0.5..", "1", &lo, &hi, msg, sizeof msg), 0);
    assert_near(lo, 0.5, 0);
    assert_true(isinf(hi) && hi > 0);
    assert_int_equal(vtm__calib_bounds(ctx, " .. 2 kW", "W", &lo, &hi, msg, sizeof msg), 0);
    assert_true(isinf(lo) && lo < 0);
    assert_near(hi, 2000, 1e-9);
    assert_int_equal(vtm__calib_bounds(ctx, "10", "W", &lo, &hi, msg, sizeof msg), -1);
    assert_non_null(strstr(msg, "LO..HI"));
    assert_int_equal(vtm__calib_bounds(ctx, "100..10", "W", &lo, &hi, msg, sizeof msg), -1);
    assert_non_null(strstr(msg, "no range"));
    assert_int_equal(vtm__calib_bounds(ctx, "..", "W", &lo, &hi, msg, sizeof msg), -1);
    assert_int_equal(vtm__calib_bounds(ctx, "a..b", "W", &lo, &hi, msg, sizeof msg), -1);
    assert_int_equal(vtm__calib_bounds(ctx, "1 kg..2 kg", "W", &lo, &hi, msg, sizeof msg), -1);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

static void test_errors(void **state)
{
    fixture fx;
    open_fixture(&fx);
    vtm__calresult res;
    const char *bad[] = {"skin.GG"};
    assert_int_equal(vtm__calibrate(fx.m, fx.e, 1, bad, 1, NULL, &res), VTM_ENOTFOUND);
    assert_non_null(strstr(vtm_errmsg(fx.ctx), "did you mean 'G'"));
    vtm__calresult_free(&res);
    const char *node[] = {"heater.node"};
    assert_int_equal(vtm__calibrate(fx.m, fx.e, 1, node, 1, NULL, &res), VTM_EINVAL);
    vtm__calresult_free(&res);
    const char *twice[] = {"skin.G", "skin.G"};
    assert_int_equal(vtm__calibrate(fx.m, fx.e, 1, twice, 2, NULL, &res), VTM_EINVAL);
    vtm__calresult_free(&res);
    /* bounds that exclude the start; bounds outside the domain (G > 0) */
    double lo[2] = {35, NAN}, hi[2] = {100, NAN};
    vtm__calopts o = {.lo = lo, .hi = hi};
    assert_int_equal(vtm__calibrate(fx.m, fx.e, 1, params, 2, &o, &res), VTM_EINVAL);
    assert_non_null(strstr(vtm_errmsg(fx.ctx), "outside the bounds"));
    vtm__calresult_free(&res);
    double lo2[2] = {-10, NAN}, hi2[2] = {-1, NAN};
    o.lo = lo2;
    o.hi = hi2;
    assert_int_equal(vtm__calibrate(fx.m, fx.e, 1, params, 2, &o, &res), VTM_EINVAL);
    assert_non_null(strstr(vtm_errmsg(fx.ctx), "nothing of its domain"));
    vtm__calresult_free(&res);
    /* sensitivities demanded for a parameter that has none (until the sens part: all) */
    vtm__calopts os = {.gradient = VTM__GRAD_SENS};
    vtm_status st = vtm__calibrate(fx.m, fx.e, 1, params, 2, &os, &res);
    assert_true(st == VTM_OK || st == VTM_EINVAL);
    if (st == VTM_OK)
        assert_string_equal(res.gradient, "sensitivity");
    vtm__calresult_free(&res);
    close_fixture(&fx);
}

/* With sensitivities (once the sens part is linked): the same fit and standard errors
 * as with finite differences of whole runs, in fewer runs. */
static void test_gradient_kinds(void **state)
{
    fixture fx;
    open_fixture(&fx);
    vtm__calopts ofd = {.gradient = VTM__GRAD_FD}, oauto = {.gradient = VTM__GRAD_AUTO};
    vtm__calresult fd, au;
    assert_int_equal(vtm__calibrate(fx.m, fx.e, 2, params, 2, &ofd, &fd), VTM_OK);
    assert_int_equal(vtm__calibrate(fx.m, fx.e, 2, params, 2, &oauto, &au), VTM_OK);
    assert_string_equal(fd.gradient, "finite_difference");
    if (strcmp(au.gradient, "sensitivity")) {
        print_message("no sensitivities in this build (%s): finite differences only\n",
                      au.gradient);
        assert_string_equal(au.gradient, "finite_difference");
    } else {
        assert_true(au.sens[0] && au.sens[1]);
        for (int j = 0; j < 2; j++) {
            assert_near(au.value[j], fd.value[j], 1e-6 * fd.value[j]);
            assert_near(au.lsq.stderr_sigma[j], fd.lsq.stderr_sigma[j], 1e-4 * fd.lsq.stderr_sigma[j]);
        }
        assert_true(au.nruns < fd.nruns);
    }
    vtm__calresult_free(&fd);
    vtm__calresult_free(&au);
    close_fixture(&fx);
}

/* A parameter without exact dF/dp (a type of the old layout, before param_sens) next to
 * one with it: finite differences for that one, sensitivities for the other ("mixed"),
 * whatever their order; the same fit as with finite differences for both. */
extern const vtm_type vtm__type_thermal_mass;
static void test_mixed_gradient(void **state)
{
    static vtm_type old;
    old = vtm__type_thermal_mass;
    old.name = "old_mass";
    old.struct_size = VTM_TYPE_SIZE_V1;
    fixture fx;
    open_fixture(&fx);
    fx.ctx->reg.open = 1;
    assert_int_equal(vtm__host_api.register_type(&fx.ctx->reg, &old), VTM_OK);
    fx.ctx->reg.open = 0;
    char *text = vtm__strdup(model_text);
    char *t = strstr(text, "type: thermal_mass");
    assert_non_null(t);
    memcpy(t + 6, "old_mass    ", 12);   /* "type: old_mass    ," */
    vtm_model *m2 = NULL;
    if (vtm_model_load_string(fx.ctx, text, "old.yaml", dir, &m2) != VTM_OK)
        fail_msg("%s", vtm_errmsg(fx.ctx));
    free(text);
    static const char *const order[] = {"block.C", "skin.G"};
    vtm__calopts oauto = {.gradient = VTM__GRAD_AUTO}, ofd = {.gradient = VTM__GRAD_FD};
    vtm__calresult au, fd;
    if (vtm__calibrate(m2, fx.e, 2, order, 2, &oauto, &au) != VTM_OK)
        fail_msg("%s", vtm_errmsg(fx.ctx));
    assert_int_equal(vtm__calibrate(m2, fx.e, 2, order, 2, &ofd, &fd), VTM_OK);
    if (!strcmp(au.gradient, "finite_difference")) {
        print_message("no sensitivities in this build: finite differences only\n");
    } else {
        assert_string_equal(au.gradient, "mixed");
        assert_int_equal(au.sens[0], 0);   /* block.C of old_mass */
        assert_int_equal(au.sens[1], 1);   /* skin.G */
        for (int j = 0; j < 2; j++) {
            assert_near(au.value[j], fd.value[j], 1e-6 * fd.value[j]);
            assert_near(au.lsq.stderr_sigma[j], fd.lsq.stderr_sigma[j], 1e-4 * fd.lsq.stderr_sigma[j]);
        }
    }
    assert_near(au.value[0], 50e3, 0.5);
    assert_near(au.value[1], 40.0, 4e-4);
    vtm__calresult_free(&au);
    vtm__calresult_free(&fd);
    vtm_model_free(m2);
    close_fixture(&fx);
}

/* Fitting Q, G and C together from a heat-up alone: T - Ta = Q/G (1 - exp(-G t / C))
 * does not change when all three scale together, and that combination is named. */
static void test_scaling_combination(void **state)
{
    fixture fx;
    open_fixture(&fx);
    char *text = vtm__strdup(model_text);
    char *t = strstr(text, "Q: load.Q");
    assert_non_null(t);
    memcpy(t, "Q: 2000  ", 9);
    vtm_model *m2 = NULL;
    if (vtm_model_load_string(fx.ctx, text, "q.yaml", dir, &m2) != VTM_OK)
        fail_msg("%s", vtm_errmsg(fx.ctx));
    free(text);
    static const char *const three[] = {"skin.G", "block.C", "heater.Q"};
    vtm__calresult res;
    if (vtm__calibrate(m2, fx.e, 1, three, 3, NULL, &res) != VTM_OK)
        fail_msg("%s", vtm_errmsg(fx.ctx));
    assert_true(res.lsq.nweak >= 1);
    const vtm__lsq_weak *w = &res.lsq.weak[0];
    for (int j = 0; j < 3; j++) {
        assert_near(w->dir[j], 1.0, 1e-3);
        assert_true(res.lsq.weakly[j]);
    }
    assert_true(res.rmse_after < 1e-4);
    vtm__calresult_free(&res);
    vtm_model_free(m2);
    close_fixture(&fx);
}

static void test_public_api(void **state)
{
    fixture fx;
    open_fixture(&fx);
    vtm_calibrate_result *r = NULL;
    const char *bounds[2] = {"1..1000 W/K", NULL};
    vtm_calibrate_options o = {.bounds = bounds, .holdout = &fx.e[2], .nholdout = 1,
                               .gradient = VTM_GRADIENT_FD};
    if (vtm_calibrate(fx.m, fx.e, 2, params, 2, &o, &r) != VTM_OK)
        fail_msg("%s", vtm_errmsg(fx.ctx));
    assert_int_equal(vtm_calibrate_param_count(r), 2);
    vtm_calibrate_param p;
    assert_int_equal(vtm_calibrate_param_of(r, 0, &p), VTM_OK);
    assert_string_equal(p.name, "skin.G");
    assert_near(p.value, 40.0, 4e-4);
    assert_near(p.lower, 1, 0);
    assert_near(p.upper, 1000, 0);
    assert_int_equal(p.at_bound, 0);
    assert_true(p.identifiable);
    assert_true(p.std_error >= 0 && p.std_error_sigma > 0);
    assert_int_equal(vtm_calibrate_param_of(r, 2, &p), VTM_EINVAL);
    assert_near(vtm_calibrate_correlation(r, 0, 0), 1.0, 1e-12);
    assert_near(vtm_calibrate_correlation(r, 0, 1), vtm_calibrate_correlation(r, 1, 0), 1e-15);
    vtm_calibrate_summary s;
    vtm_calibrate_summary_of(r, &s);
    assert_true(s.converged);
    assert_int_equal(s.n_residuals, 400);
    assert_true(s.rmse_before > 1 && s.rmse_after < 1e-4);
    assert_int_equal(vtm_calibrate_experiment_count(r), 3);
    assert_true(vtm_calibrate_experiment_holdout(r, 2));
    double b, a;
    vtm_calibrate_experiment_rmse(r, 2, &b, &a);
    assert_true(b > 1 && a < 1e-4);
    assert_int_equal(vtm_calibrate_weak_count(r), 0);
    /* apply: the model then holds the fitted values */
    assert_int_equal(vtm_calibrate_apply(fx.m, r), VTM_OK);
    double v;
    assert_int_equal(vtm_model_get_param(fx.m, "block.C", &v), VTM_OK);
    assert_int_equal(vtm_calibrate_param_of(r, 1, &p), VTM_OK);
    assert_near(v, p.value, 0);
    vtm_calibrate_free(r);
    vtm_calibrate_free(NULL);
    close_fixture(&fx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fit_and_rows),
        cmocka_unit_test(test_bounds_text),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_gradient_kinds),
        cmocka_unit_test(test_mixed_gradient),
        cmocka_unit_test(test_scaling_combination),
        cmocka_unit_test(test_public_api),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
