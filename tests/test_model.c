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
    return 0;
}

static int remove_files(void **state)
{
    char path[256];
    snprintf(path, sizeof path, "%s/base.yaml", dir);
    remove(path);
    snprintf(path, sizeof path, "%s/variant.yaml", dir);
    remove(path);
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_include_patch_and_replace),
        cmocka_unit_test(test_set_param_between_runs),
        cmocka_unit_test(test_variables_by_name),
    };
    return cmocka_run_group_tests(tests, setup_files, remove_files);
}
