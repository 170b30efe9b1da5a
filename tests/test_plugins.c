/*
 * test_plugins -- loading plugins: the ram_air example (its Jacobian against
 * finite differences and a closed-form steady flow), the search path, and
 * fixtures that misbehave on purpose: a wrong ABI, no ABI, a half-bad
 * registration that must be undone, a failing entry point, a registration
 * after the entry point returned.
 */
#include <dlfcn.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "jaccheck.h"

static char *fixture(const char *name)
{
    static char path[1024];
    const char *dir = getenv("VTM_FIXTURE_DIR");
    assert_non_null(dir);
    snprintf(path, sizeof path, "%s/%s.so", dir, name);
    return path;
}

static int has_type(vtm_ctx *ctx, const char *name)
{
    for (int i = 0; i < vtm_type_count(ctx); i++)
        if (!strcmp(vtm_type_name(ctx, i), name))
            return 1;
    return 0;
}

static const char *ram_model =
    "vtm: 1\nname: ram\nplugins: [ram_air]\n"
    "media:\n  air: {kind: ideal_gas, molar_mass: \"28.97 g/mol\", cp: \"1006 J/(kg*K)\"}\n"
    "components:\n"
    "  amb: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
    "  grille: {type: volume, medium: air, V: \"0.1 m^3\", p0: \"101325 Pa\", T0: \"25 degC\"}\n"
    "  out: {type: boundary, medium: air, p: \"101325 Pa\", T: \"25 degC\"}\n"
    "  intake: {type: ram_air, from: amb, to: grille, speed: \"90 km/h\", CD: 0.6, c: 100, e: 2}\n"
    "  duct: {type: resistance, from: grille, to: out, c: 200, e: 2}\n"
    "simulation: {stop: 20, rtol: 1e-8, atol: 1e-8}\n";

/* The plugin is found by name on VTM_PLUGIN_PATH; the steady flow follows
 * from CD rho/2 v^2 = (c_in + c_out) m^2. */
static void test_ram_air_steady(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    int n0 = vtm_type_count(ctx);
    vtm_status st = vtm_model_load_string(ctx, ram_model, "ram.yaml", ".", &m);
    if (st)
        print_error("%s\n", vtm_errmsg(ctx));
    assert_int_equal(st, VTM_OK);
    assert_int_equal(vtm_type_count(ctx), n0 + 1);
    assert_true(has_type(ctx, "ram_air"));
    assert_int_equal(vtm_sim_new(m, &s), VTM_OK);
    assert_int_equal(vtm_sim_run(s, 20), VTM_OK);
    double R = 8.314462618 / 0.02897, rho = 101325 / (R * 298.15);
    double ram = 0.6 * rho / 2 * 25 * 25, mflow = sqrt(ram / 300);
    assert_float_equal(vtm_sim_var_value(s, vtm_sim_var_index(s, "intake.ram")), ram, 1e-6 * ram);
    assert_float_equal(vtm_sim_var_value(s, vtm_sim_var_index(s, "intake.m_flow")), mflow,
                       1e-5 * mflow);
    assert_float_equal(vtm_sim_var_value(s, vtm_sim_var_index(s, "duct.m_flow")), mflow,
                       1e-5 * mflow);
    /* Jacobian of the plugin's type at the reached and a reversed state */
    int n = s->n;
    double *y = malloc(sizeof(double) * n), *yp = malloc(sizeof(double) * n);
    memcpy(y, vtm__sim_y(s), sizeof(double) * n);
    memcpy(yp, vtm__sim_yp(s), sizeof(double) * n);
    assert_int_equal(jaccheck(s, 20, y, yp, "ram_air"), 0);
    for (int i = 0; i < n; i++)
        if (strstr(s->uname[i], "m_flow"))
            y[i] = -0.3;
    assert_int_equal(jaccheck(s, 20, y, yp, "ram_air reversed"), 0);
    free(y);
    free(yp);
    /* loading again is a no-op */
    assert_int_equal(vtm_plugin_load(ctx, "ram_air"), VTM_OK);
    assert_int_equal(vtm_type_count(ctx), n0 + 1);
    vtm_sim_free(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

static void expect_refused(const char *name, const char *words)
{
    vtm_ctx *ctx = vtm_ctx_new();
    int n0 = vtm_type_count(ctx);
    vtm_status st = vtm_plugin_load(ctx, fixture(name));
    if (st != VTM_EPLUGIN || !strstr(vtm_errmsg(ctx), words))
        fail_msg("%s: status %d: %s", name, st, vtm_errmsg(ctx));
    assert_int_equal(vtm_type_count(ctx), n0);
    /* the built-ins still work after a refused plugin */
    assert_true(has_type(ctx, "volume"));
    vtm_ctx_free(ctx);
}

static void test_bad_abi(void **state) { expect_refused("bad_abi", "ABI"); }
static void test_no_abi(void **state) { expect_refused("no_abi", "does not declare its ABI"); }
static void test_init_fails(void **state) { expect_refused("init_fails", "entry point failed"); }

static void test_half_bad_is_undone(void **state)
{
    expect_refused("half_bad", "fixture_bad");
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_plugin_load(ctx, fixture("half_bad"));
    assert_false(has_type(ctx, "fixture_good"));
    vtm_ctx_free(ctx);
}

static void test_late_registration(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    assert_int_equal(vtm_plugin_load(ctx, fixture("late")), VTM_OK);
    void *h = dlopen(fixture("late"), RTLD_NOW | RTLD_NOLOAD);
    assert_non_null(h);
    int (*late)(void);
    *(void **)&late = dlsym(h, "fixture_register_late");
    assert_non_null(late);
    assert_int_equal(late(), VTM_EINVAL);
    assert_non_null(strstr(vtm_errmsg(ctx), "outside a plugin's entry point"));
    assert_false(has_type(ctx, "fixture_late"));
    dlclose(h);
    vtm_ctx_free(ctx);
}

static void test_not_found(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_status st = vtm_model_load_string(ctx, "vtm: 1\nname: x\nplugins: [no_such_plugin]\n"
                                               "components:\n  b: {type: thermal_mass, C: 1, T0: 300}\n",
                                          "x.yaml", ".", &m);
    assert_int_equal(st, VTM_EPLUGIN);
    const char *file;
    int line, col;
    vtm_errpos(ctx, &file, &line, &col);
    assert_int_equal(line, 3);
    assert_non_null(strstr(vtm_errmsg(ctx), "VTM_PLUGIN_PATH"));
    vtm_ctx_free(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ram_air_steady),   cmocka_unit_test(test_bad_abi),
        cmocka_unit_test(test_no_abi),           cmocka_unit_test(test_init_fails),
        cmocka_unit_test(test_half_bad_is_undone), cmocka_unit_test(test_late_registration),
        cmocka_unit_test(test_not_found),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
