/*
 * test_model -- includes (parameter sets and variants), parameters by name
 * changed between runs without reading the file again, variables by name.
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

static char dir[] = "/tmp/vtm_model_XXXXXX";

static void put(const char *name, const char *text)
{
    char path[256];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static int setup_files(void **state)
{
    if (!mkdtemp(dir))
        return -1;
    put("base.yaml", "vtm: 1\nname: base\n"
                     "components:\n"
                     "  block: {type: thermal_mass, C: \"10 kJ/K\", T0: \"20 degC\"}\n"
                     "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
                     "  heater: {type: heat_source, node: block, Q: \"1 kW\"}\n"
                     "  skin: {type: conductor, a: block, b: amb, G: \"10 W/K\"}\n"
                     "simulation: {stop: 100000}\n");
    put("variant.yaml", "vtm: 1\nname: variant\ninclude: [base.yaml]\n"
                        "components:\n"
                        "  heater: {Q: \"2 kW\"}\n"                       /* a patch */
                        "  skin: {type: conductor, a: block, b: amb, G: \"20 W/K\"}\n" /* a replacement */
                        "simulation: {stop: 100000}\n");
    /* a heat input looked up from a table of an input column, and a variant that
     * replaces both the table and the input (they are named by their old keys
     * until the index holds the new ones: replacing freed them first) */
    put("one.csv", "t,x\n0,1\n100000,1\n");
    put("two.csv", "t,x\n0,2\n100000,2\n");
    put("looked_up.yaml", "vtm: 1\nname: looked_up\ninclude: [base.yaml]\n"
                          "tables:\n"
                          "  f: {x: {unit: \"1\", values: [1, 2]}, y: {unit: W, values: [1000, 3000]}}\n"
                          "inputs:\n"
                          "  drive: {file: one.csv, time: {column: t, unit: s},\n"
                          "          columns: {x: {column: x, unit: \"1\"}}}\n"
                          "components:\n"
                          "  heater: {Q: {lookup: f, x: drive.x}}\n");
    put("replaced.yaml", "vtm: 1\nname: replaced\ninclude: [looked_up.yaml]\n"
                         "tables:\n"
                         "  f: {x: {unit: \"1\", values: [1, 2]}, y: {unit: W, values: [500, 1500]}}\n"
                         "inputs:\n"
                         "  drive: {file: two.csv, time: {column: t, unit: s},\n"
                         "          columns: {x: {column: x, unit: \"1\"}}}\n");
    return 0;
}

static int remove_files(void **state)
{
    const char *const files[] = {"base.yaml", "variant.yaml", "one.csv", "two.csv",
                                 "looked_up.yaml", "replaced.yaml"};
    char path[256];
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        snprintf(path, sizeof path, "%s/%s", dir, files[i]);
        remove(path);
    }
    rmdir(dir);
    return 0;
}

static double steady_T(vtm_model *m)
{
    vtm_sim *s = NULL;
    assert_int_equal(vtm_sim_new(m, &s), VTM_OK);
    assert_int_equal(vtm_sim_run(s, vtm_model_stop(m)), VTM_OK);
    double T = vtm_sim_var_value(s, vtm_sim_var_index(s, "block.T"));
    vtm_sim_free(s);
    return T;
}

/* block.T settles at 20 degC + Q / (10 W/K): Q = f(1) = 1000 W in looked_up.yaml,
 * f'(2) = 1500 W with replaced.yaml's table and input */
static void test_include_replaces_table_and_input(void **state)
{
    (void)state;
    const char *const names[] = {"looked_up.yaml", "replaced.yaml"};
    const double want[] = {293.15 + 100, 293.15 + 150};
    for (int i = 0; i < 2; i++) {
        char path[256];
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        vtm_ctx *ctx = vtm_ctx_new();
        vtm_model *m = NULL;
        vtm_status st = vtm_model_load_file(ctx, path, &m);
        if (st)
            print_error("%s\n", vtm_errmsg(ctx));
        assert_int_equal(st, VTM_OK);
        double T = steady_T(m);
        if (fabs(T - want[i]) > 1e-6)
            fail_msg("%s: block.T %.9g K, want %.9g K", names[i], T, want[i]);
        vtm_model_free(m);
        vtm_ctx_free(ctx);
    }
}

static void test_include_patch_and_replace(void **state)
{
    char path[256];
    snprintf(path, sizeof path, "%s/variant.yaml", dir);
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_status st = vtm_model_load_file(ctx, path, &m);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    double v;
    assert_int_equal(vtm_model_get_param(m, "heater.Q", &v), VTM_OK);
    assert_float_equal(v, 2000, 1e-9);
    assert_int_equal(vtm_model_get_param(m, "skin.G", &v), VTM_OK);
    assert_float_equal(v, 20, 1e-9);
    assert_int_equal(vtm_model_get_param(m, "block.C", &v), VTM_OK);
    assert_float_equal(v, 10e3, 1e-9);
    /* steady state Ta + Q/G */
    assert_float_equal(steady_T(m), 293.15 + 2000.0 / 20, 1e-4);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

static void test_set_param_between_runs(void **state)
{
    char path[256];
    snprintf(path, sizeof path, "%s/base.yaml", dir);
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    assert_int_equal(vtm_model_load_file(ctx, path, &m), VTM_OK);
    assert_float_equal(steady_T(m), 293.15 + 100, 1e-4);
    /* the file is gone: setting parameters must not read it again */
    char moved[300];
    snprintf(moved, sizeof moved, "%s.moved", path);
    assert_int_equal(rename(path, moved), 0);
    assert_int_equal(vtm_model_set_param(m, "skin.G", 40), VTM_OK);
    assert_float_equal(steady_T(m), 293.15 + 25, 1e-4);
    assert_int_equal(vtm_model_set_param_text(m, "heater.Q", "0.5 kW"), VTM_OK);
    assert_float_equal(steady_T(m), 293.15 + 12.5, 1e-4);
    double v;
    assert_int_equal(vtm_model_get_param(m, "heater.Q", &v), VTM_OK);
    assert_float_equal(v, 500, 1e-9);
    /* misuse */
    assert_int_equal(vtm_model_set_param(m, "nosuch.G", 1), VTM_ENOTFOUND);
    assert_int_equal(vtm_model_set_param(m, "skin.H", 1), VTM_ENOTFOUND);
    assert_non_null(strstr(vtm_errmsg(ctx), "no parameter 'H'"));
    assert_int_equal(vtm_model_set_param(m, "skin.a", 1), VTM_EINVAL);
    assert_int_equal(vtm_model_set_param(m, "skin.G", NAN), VTM_EINVAL);
    assert_int_equal(vtm_model_set_param_text(m, "skin.G", "3 kg"), VTM_EINVAL);
    assert_int_equal(rename(moved, path), 0);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

static void test_variables_by_name(void **state)
{
    char path[256];
    snprintf(path, sizeof path, "%s/base.yaml", dir);
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    assert_int_equal(vtm_model_load_file(ctx, path, &m), VTM_OK);
    assert_int_equal(vtm_sim_new(m, &s), VTM_OK);
    int n = vtm_sim_var_count(s), found = 0;
    for (int i = 0; i < n; i++)
        if (!strcmp(vtm_sim_var_name(s, i), "skin.Q")) {
            assert_string_equal(vtm_sim_var_unit(s, i), "W");
            found = 1;
        }
    assert_true(found);
    assert_int_equal(vtm_sim_var_index(s, "skin.Qx"), -1);
    assert_non_null(strstr(vtm_errmsg(ctx), "skin.Qx"));
    assert_float_equal(vtm_sim_var_value(s, vtm_sim_var_index(s, "block.T")), 293.15, 1e-12);
    /* single steps advance time */
    assert_int_equal(vtm_sim_step(s, 1000), VTM_OK);
    double t1 = vtm_sim_time(s);
    assert_true(t1 > 0 && t1 <= 1000);
    vtm_sim_free(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}


/* YAML 1.1 merge keys: the mapping's own keys win, then the merged mappings in order. */
static void test_merge_keys(void **state)
{
    static const char text[] =
        "vtm: 1\nname: merge\n"
        "components:\n"
        "  block: &b {type: thermal_mass, C: \"10 kJ/K\", T0: \"20 degC\"}\n"
        "  block2: {<<: *b, T0: \"30 degC\"}\n"
        "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
        "  skin: {<<: [{G: \"1 W/K\"}, {a: block, b: amb, G: \"2 W/K\"}], type: conductor}\n"
        "  skin2: {type: conductor, a: block2, b: amb, G: \"3 W/K\"}\n";
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_status st = vtm_model_load_string(ctx, text, "merge.yaml", dir, &m);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    double v;
    assert_int_equal(vtm_model_get_param(m, "block2.T0", &v), VTM_OK);
    assert_float_equal(v, 303.15, 1e-12);
    assert_int_equal(vtm_model_get_param(m, "block2.C", &v), VTM_OK);
    assert_float_equal(v, 10e3, 1e-9);
    assert_int_equal(vtm_model_get_param(m, "block.T0", &v), VTM_OK);
    assert_float_equal(v, 293.15, 1e-12);
    assert_int_equal(vtm_model_get_param(m, "skin.G", &v), VTM_OK);
    assert_float_equal(v, 1, 1e-12); /* the first merged mapping wins */
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

/* A file included along two paths (a diamond) is not a cycle; its definitions
 * are read twice and the including file still overrides them. */
static void test_include_diamond(void **state)
{
    put("d_common.yaml", "vtm: 1\nname: c\ncomponents:\n"
                         "  block: {type: thermal_mass, C: \"10 kJ/K\", T0: \"20 degC\"}\n"
                         "  amb: {type: fixed_temperature, T: \"20 degC\"}\n");
    put("d_left.yaml", "vtm: 1\nname: l\ninclude: [d_common.yaml]\ncomponents:\n"
                       "  skin: {type: conductor, a: block, b: amb, G: \"10 W/K\"}\n");
    put("d_right.yaml", "vtm: 1\nname: r\ninclude: [d_common.yaml]\n");
    put("d_top.yaml", "vtm: 1\nname: top\ninclude: [d_left.yaml, d_right.yaml]\ncomponents:\n"
                      "  block: {C: \"20 kJ/K\"}\n");
    char path[256];
    snprintf(path, sizeof path, "%s/d_top.yaml", dir);
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_status st = vtm_model_load_file(ctx, path, &m);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    double v;
    assert_int_equal(vtm_model_get_param(m, "block.C", &v), VTM_OK);
    assert_float_equal(v, 20e3, 1e-9);
    assert_int_equal(vtm_model_get_param(m, "skin.G", &v), VTM_OK);
    assert_float_equal(v, 10, 1e-12);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
    const char *names[] = {"d_common.yaml", "d_left.yaml", "d_right.yaml", "d_top.yaml"};
    for (int i = 0; i < 4; i++) {
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        remove(path);
    }
}

/* Many names: every one found through the hash index, references forwards and
 * backwards, a missing one still reported. (bench/many_components.py makes the
 * big models that time `vtm check`; nothing here is timed.) */
static void test_many_components(void **state)
{
    enum { K = 5000 }; /* masses; 2K + 1 components */
    size_t cap = 200 * K + 1000, n = 0;
    char *text = malloc(cap);
    assert_non_null(text);
    n += (size_t)snprintf(text + n, cap - n, "vtm: 1\nname: many\ncomponents:\n"
                                             "  g0: {type: conductor, a: amb, b: m%d, G: \"1 W/K\"}\n"
                                             "  amb: {type: fixed_temperature, T: \"20 degC\"}\n",
                          K - 1);
    for (int i = 0; i < K; i++) {
        n += (size_t)snprintf(text + n, cap - n,
                              "  m%d: {type: thermal_mass, C: \"1 kJ/K\", T0: \"%d K\"}\n", i,
                              300 + i);
        if (i > 0)
            n += (size_t)snprintf(text + n, cap - n,
                                  "  g%d: {type: conductor, a: m%d, b: m%d, G: \"%d W/K\"}\n", i,
                                  i - 1, i, i);
    }
    assert_true(n < cap);
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_status st = vtm_model_load_string(ctx, text, "many.yaml", dir, &m);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    char name[64];
    double v;
    for (int i = 0; i < K; i += 97) {
        snprintf(name, sizeof name, "m%d.T0", i);
        assert_int_equal(vtm_model_get_param(m, name, &v), VTM_OK);
        assert_float_equal(v, 300 + i, 1e-12);
        snprintf(name, sizeof name, "g%d.G", i);
        assert_int_equal(vtm_model_get_param(m, name, &v), VTM_OK);
        assert_float_equal(v, i ? i : 1, 1e-12);
    }
    vtm_sim *s = NULL;
    assert_int_equal(vtm_sim_new(m, &s), VTM_OK);
    for (int i = 0; i < K; i += 101) {
        snprintf(name, sizeof name, "m%d.T", i);
        int vi = vtm_sim_var_index(s, name);
        assert_true(vi >= 0);
        assert_string_equal(vtm_sim_var_name(s, vi), name);
        assert_float_equal(vtm_sim_var_value(s, vi), 300 + i, 1e-12);
    }
    assert_int_equal(vtm_sim_var_index(s, "m5000.T"), -1);
    vtm_sim_free(s);
    vtm_model_free(m);
    /* a dangling name among many */
    char *bad = strstr(text, "b: m4999,");
    assert_non_null(bad);
    memcpy(bad, "b: q4999,", 9);
    assert_int_equal(vtm_model_load_string(ctx, text, "many.yaml", dir, &m), VTM_EMODEL);
    assert_non_null(strstr(vtm_errmsg(ctx), "many.yaml:4:36: error: no component 'q4999'"));
    free(text);
    vtm_ctx_free(ctx);
}

/* Two model columns may read one CSV column (a decision: the defect is a CSV header
 * naming a column twice, refused in tests/bad/dup_input_header.yaml). */
static void test_two_names_one_column(void **state)
{
    put("two_names.csv", "time,Q\n0,100\n10,300\n");
    static const char text[] =
        "vtm: 1\nname: two\n"
        "inputs:\n"
        "  load: {file: two_names.csv, columns: {Q1: {column: Q, unit: W}, Q2: {column: Q, unit: kW}}}\n"
        "components:\n"
        "  block: {type: thermal_mass, C: \"10 kJ/K\", T0: \"20 degC\"}\n"
        "  heater: {type: heat_source, node: block, Q: load.Q1}\n"
        "simulation: {stop: 10}\n";
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_status st = vtm_model_load_string(ctx, text, "two.yaml", dir, &m);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    vtm_sim *s = NULL;
    assert_int_equal(vtm_sim_new(m, &s), VTM_OK);
    assert_int_equal(vtm_sim_run(s, 10), VTM_OK);
    /* Q rises 100 -> 300 W over 10 s: 2 kJ into 10 kJ/K */
    assert_float_equal(vtm_sim_var_value(s, vtm_sim_var_index(s, "block.T")), 293.15 + 0.2, 1e-6);
    vtm_sim_free(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
    char path[256];
    snprintf(path, sizeof path, "%s/two_names.csv", dir);
    remove(path);
}

/* An input's columns are variables (build.c): in the traces with a unit
 * conversion, in "all", and through the API. The CSV is in km/h, so the
 * variable is m/s and the trace in km/h gives the CSV's numbers back, linear
 * and previous (step) interpolated at output times that hit no knot but 0. */
static const double cyc_t[] = {0, 7, 20, 31}, cyc_v[] = {0, 35, 50, 10}; /* s, km/h */

static double cyc_linear(double t)
{
    int i = 0;
    while (i < 2 && t > cyc_t[i + 1])
        i++;
    return cyc_v[i] + (cyc_v[i + 1] - cyc_v[i]) * (t - cyc_t[i]) / (cyc_t[i + 1] - cyc_t[i]);
}

static double cyc_previous(double t)
{
    int i = 0;
    while (i < 3 && t >= cyc_t[i + 1])
        i++;
    return cyc_v[i];
}

static const char cyc_model[] =
    "vtm: 1\nname: traced\n"
    "inputs:\n"
    "  cycle: {file: cyc.csv, columns: {speed: {column: v, unit: km/h}}}\n"
    "  steps: {file: cyc.csv, columns: {speed: {column: v, unit: km/h}}, interpolation: previous}\n"
    "components:\n"
    "  block: {type: thermal_mass, C: \"10 kJ/K\", T0: \"20 degC\"}\n"
    "outputs:\n"
    "  traces: {file: cyc_out.csv, interval: \"3 s\",\n"
    "           variables: [{var: cycle.speed, unit: km/h}, {var: steps.speed, unit: km/h}, "
    "cycle.speed]}\n"
    "simulation: {stop: \"30 s\"}\n";

static void test_input_traced(void **state)
{
    (void)state;
    put("cyc.csv", "time,v\n0,0\n7,35\n20,50\n31,10\n");
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_status st = vtm_model_load_string(ctx, cyc_model, "traced.yaml", dir, &m);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    char out[256], energy[256];
    snprintf(out, sizeof out, "%s/cyc_out.csv", dir);
    snprintf(energy, sizeof energy, "%s/cyc_energy.csv", dir);
    st = vtm_model_run(m, out, energy, 0, NULL, NULL, NULL, NULL);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    FILE *f = fopen(out, "r");
    assert_non_null(f);
    char line[512];
    assert_non_null(fgets(line, sizeof line, f));
    assert_string_equal(line,
                        "time [s],cycle.speed [km/h],steps.speed [km/h],cycle.speed [m/s]\n");
    int rows = 0;
    double t, a, b, c;
    while (fgets(line, sizeof line, f) && sscanf(line, "%lf,%lf,%lf,%lf", &t, &a, &b, &c) == 4) {
        assert_float_equal(t, 3.0 * rows, 1e-9);
        assert_float_equal(a, cyc_linear(t), 1e-6);
        assert_float_equal(b, cyc_previous(t), 1e-6);
        assert_float_equal(c, cyc_linear(t) / 3.6, 1e-6);
        rows++;
    }
    fclose(f);
    assert_int_equal(rows, 11); /* 0, 3, ..., 30 s */
    remove(out);
    remove(energy);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

static void test_input_api(void **state)
{
    (void)state;
    put("cyc.csv", "time,v\n0,0\n7,35\n20,50\n31,10\n");
    fixture f;
    start_in(&f, cyc_model, dir);
    int i = index_of(&f, "cycle.speed"), j = index_of(&f, "steps.speed");
    assert_string_equal(vtm_sim_var_unit(f.sim, i), "m/s");
    assert_string_equal(vtm_sim_var_name(f.sim, j), "steps.speed");
    assert_true(vtm_sim_var_index(f.sim, "cycle.sped") < 0);
    /* listed among all variables, after the component's */
    int n = vtm_sim_var_count(f.sim), found = 0;
    for (int k = 0; k < n; k++)
        found += !strcmp(vtm_sim_var_name(f.sim, k), "cycle.speed");
    assert_int_equal(found, 1);
    assert_float_equal(vtm_sim_var_value(f.sim, i), 0, 1e-12);
    run_to(&f, 13.5);
    assert_float_equal(vtm_sim_var_value(f.sim, i), cyc_linear(13.5) / 3.6, 1e-9);
    assert_float_equal(vtm_sim_var_value(f.sim, j), 35 / 3.6, 1e-9);
    finish(&f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_include_patch_and_replace),
        cmocka_unit_test(test_include_replaces_table_and_input),
        cmocka_unit_test(test_set_param_between_runs),
        cmocka_unit_test(test_variables_by_name),
        cmocka_unit_test(test_merge_keys),
        cmocka_unit_test(test_include_diamond),
        cmocka_unit_test(test_many_components),
        cmocka_unit_test(test_two_names_one_column),
        cmocka_unit_test(test_input_traced),
        cmocka_unit_test(test_input_api),
    };
    return cmocka_run_group_tests(tests, setup_files, remove_files);
}
