/*
 * test_plugins -- loading plugins: the ram_air example (its Jacobian against
 * finite differences and a closed-form steady flow), the search path, and
 * fixtures that misbehave on purpose: a wrong ABI, no ABI, a half-bad
 * registration that must be undone, a failing entry point, a registration
 * after the entry point returned; a plugin that misuses the host table
 * (tests/fixtures/misbehave.c: out-of-range indices, a NaN term, an
 * unreserved or wrong Jacobian entry), caught at load (`vtm check`) or named
 * when a run meets it; a truncated copy of a real plugin.
 */
#include <dlfcn.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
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
    /* through zero flow with the grille warmer than the ambient: rho_in swaps
     * there, and the ram term (not zero at m = 0) must not jump with it
     * (CD/2 v^2 (rho_amb - rho_grille) = 14 Pa at 40 degC); the Jacobian holds
     * inside the blend too */
    int intake = -1, eq = -1, mi = -1, Tg = -1;
    for (int c = 0; c < s->ncomps; c++)
        if (!strcmp(s->comps[c].def->name, "intake"))
            intake = c;
    for (int i = 0; i < s->neq; i++)
        if (s->eowner[i] == intake && strstr(s->ename[i], "momentum"))
            eq = i;
    for (int i = 0; i < n; i++) {
        if (!strcmp(s->uname[i], "intake.m_flow"))
            mi = i;
        if (!strcmp(s->uname[i], "grille.T"))
            Tg = i;
    }
    assert_true(intake >= 0 && eq >= 0 && mi >= 0 && Tg >= 0);
    y[Tg] = 313.15;
    double *Fp = malloc(sizeof(double) * s->neq), *Fm = malloc(sizeof(double) * s->neq);
    y[mi] = 1e-12;
    assert_int_equal(vtm__residual_of(s, intake, 20, y, yp, Fp), 0);
    y[mi] = -1e-12;
    assert_int_equal(vtm__residual_of(s, intake, 20, y, yp, Fm), 0);
    double jump = 0.3 * 625 * (rho - 101325 / (R * 313.15));
    assert_true(jump > 10);
    assert_true(fabs(Fp[eq] - Fm[eq]) < 1e-6 * jump);
    y[mi] = 4e-4;
    assert_int_equal(jaccheck(s, 20, y, yp, "ram_air in the zero-flow blend"), 0);
    free(Fp);
    free(Fm);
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


/* A model with the misbehaving heater on node a (and b), in `mode` from `after` s on. */
static vtm_status load_misbehave(vtm_ctx *ctx, const char *mode, double after, int conductor,
                                 vtm_model **m)
{
    char text[2048];
    snprintf(text, sizeof text,
             "vtm: 1\nname: mis\nplugins: [\"%s\"]\ncomponents:\n"
             "  a: {type: thermal_mass, C: \"1000 J/K\", T0: \"350 K\"}\n"
             "  b: {type: thermal_mass, C: \"1000 J/K\", T0: \"320 K\"}\n"
             "%s"
             "  hot: {type: fixture_heater, at: a, other: b, mode: %s, after: %g}\n"
             "simulation: {stop: 10}\n",
             fixture("misbehave"), conductor ? "  ab: {type: conductor, a: a, b: b, G: 5}\n" : "",
             mode, after);
    return vtm_model_load_string(ctx, text, "mis.yaml", ".", m);
}

static void expect_words(vtm_ctx *ctx, const char *w1, const char *w2)
{
    const char *msg = vtm_errmsg(ctx);
    if (!strstr(msg, w1) || !strstr(msg, w2))
        fail_msg("expected '%s' and '%s' in: %s", w1, w2, msg);
}

/* From the start: loading (vtm check) refuses the model at the heater's line,
 * naming it, its type and plugin, and the host call. */
static void test_misuse_at_load(void **state)
{
    static const char *const cases[][2] = {
        {"res_index", "res_add: equation index 1000000 is out of range"},
        {"jac_index", "jac_add: unknown index 1000000 is out of range"},
        {"reserve_index", "reserve: unknown index 999999 is out of range"},
        {"param_index", "quantity: parameter index 99 is out of range"},
        {"var_index", "var_unknown: variable index 7 is out of range"},
        {"nan", "its term of equation a.energy is not finite"},
        {"unreserved", "d(a.energy)/d(b.T) is not in the Jacobian pattern"},
        {"late_unknown", "unknown: only in setup"},
        {"late_reserve", "reserve: only in pattern"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        vtm_ctx *ctx = vtm_ctx_new();
        vtm_model *m = NULL;
        vtm_status st = load_misbehave(ctx, cases[k][0], 0, 0, &m);
        if (st != VTM_EPLUGIN && st != VTM_EMODEL)
            fail_msg("%s: status %d: %s", cases[k][0], st, vtm_errmsg(ctx));
        expect_words(ctx, "hot (fixture_heater from plugin ", cases[k][1]);
        expect_words(ctx, "misbehave.so", "mis.yaml:7:3: error:");
        assert_null(m);
        vtm_ctx_free(ctx);
    }
}

/* From t = 2 s: the run stops there with a solver failure naming the heater,
 * not whichever component had the largest error. */
static void test_misuse_at_run(void **state)
{
    static const char *const cases[][2] = {
        {"res_index", "res_add: equation index 1000000 is out of range"},
        {"jac_index", "jac_add: unknown index 1000000 is out of range"},
        {"nan", "its term of equation a.energy is nan"},
        {"unreserved", "d(a.energy)/d(b.T) is not in the Jacobian pattern"},
        {"late_unknown", "unknown: only in setup"},
        {"late_reserve", "reserve: only in pattern"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        vtm_ctx *ctx = vtm_ctx_new();
        vtm_model *m = NULL;
        vtm_sim *s = NULL;
        assert_int_equal(load_misbehave(ctx, cases[k][0], 2, 0, &m), VTM_OK);
        assert_int_equal(vtm_sim_new(m, &s), VTM_OK);
        vtm_status st = vtm_sim_run(s, 10);
        if (st != VTM_ESOLVER)
            fail_msg("%s: status %d: %s", cases[k][0], st, vtm_errmsg(ctx));
        expect_words(ctx, "in component hot (fixture_heater from plugin ", cases[k][1]);
        /* it stopped where the misuse began */
        assert_true(vtm_sim_time(s) <= 2.0 + 1e-9);
        assert_true(vtm_sim_time(s) > 0.5);
        vtm_sim_free(s);
        vtm_model_free(m);
        vtm_ctx_free(ctx);
    }
}

/* The Jacobian check names the heater's wrong entry (analytic 2 G = 20 W/K
 * against 10 W/K) at every state, and passes the correct heater and the
 * conductor beside it. */
static void test_check_jacobian(void **state)
{
    for (int wrong = 0; wrong < 2; wrong++) {
        vtm_ctx *ctx = vtm_ctx_new();
        vtm_model *m = NULL;
        assert_int_equal(load_misbehave(ctx, wrong ? "wrong_jac" : "ok", 0, 1, &m), VTM_OK);
        char *buf = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&buf, &len);
        int bad = -1;
        assert_int_equal(vtm_model_check_jacobian(m, 1e-4, f, &bad), VTM_OK);
        fclose(f);
        if (wrong) {
            assert_int_equal(bad, 6); /* one entry at each of the six states */
            assert_non_null(strstr(buf, "hot (fixture_heater from plugin "));
            assert_non_null(strstr(buf, "d(a.energy)/d(a.T): analytic 20, finite difference 10"));
            assert_null(strstr(buf, "ab (conductor)"));
        } else {
            if (bad != 0)
                fail_msg("%s", buf);
        }
        free(buf);
        vtm_model_free(m);
        vtm_ctx_free(ctx);
    }
}

/* A truncated copy of a real plugin (dlopen would map past its end and
 * fault) is refused before dlopen; so is a file that is not ELF. */
static void test_truncated(void **state)
{
    const char *dir = getenv("VTM_PLUGIN_PATH");
    assert_non_null(dir);
    char src[1024], cmd[4096];
    snprintf(src, sizeof src, "%s/ram_air.so", dir);
    char tmpl[] = "/tmp/vtm-trunc-XXXXXX";
    assert_non_null(mkdtemp(tmpl));
    static const char *const sizes[] = {"64", "1000", "4096", "-c 9000"};
    for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
        char dst[1200];
        snprintf(dst, sizeof dst, "%s/cut%zu.so", tmpl, k);
        /* the last one: all but the last 9000 bytes */
        if (k == 3)
            snprintf(cmd, sizeof cmd, "head -c -9000 '%s' > '%s'", src, dst);
        else
            snprintf(cmd, sizeof cmd, "head -c %s '%s' > '%s'", sizes[k], src, dst);
        assert_int_equal(system(cmd), 0);
        vtm_ctx *ctx = vtm_ctx_new();
        vtm_status st = vtm_plugin_load(ctx, dst);
        if (st != VTM_EPLUGIN || !strstr(vtm_errmsg(ctx), "truncated"))
            fail_msg("%s: status %d: %s", dst, st, vtm_errmsg(ctx));
        vtm_ctx_free(ctx);
        unlink(dst);
    }
    char txt[1200];
    snprintf(txt, sizeof txt, "%s/text.so", tmpl);
    FILE *f = fopen(txt, "w");
    assert_non_null(f);
    fputs("not a shared object\n", f);
    fclose(f);
    vtm_ctx *ctx = vtm_ctx_new();
    assert_int_equal(vtm_plugin_load(ctx, txt), VTM_EPLUGIN);
    assert_non_null(strstr(vtm_errmsg(ctx), "not an ELF shared object"));
    vtm_ctx_free(ctx);
    unlink(txt);
    rmdir(tmpl);
}

/* A type that is not built in is found in the plugin folders. */
static void test_type_search(void **state)
{
    char *p = vtm__plugin_with_type("ram_air", NULL);
    assert_non_null(p);
    assert_non_null(strstr(p, "ram_air.so"));
    free(p);
    assert_null(vtm__plugin_with_type("no_such_type", NULL));
    /* `vtm types ram_air` without --plugin */
    vtm_ctx *ctx = vtm_ctx_new();
    const char *names[] = {"ram_air"};
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    assert_int_equal(vtm_types_write(ctx, f, 0, names, 1), VTM_OK);
    fclose(f);
    assert_non_null(strstr(buf, "ram_air: air intake"));
    free(buf);
    vtm_ctx_free(ctx);
    /* a model that uses the type without naming the plugin is told which */
    ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    const char *noplug = strstr(ram_model, "media:");
    char text[2048];
    snprintf(text, sizeof text, "vtm: 1\nname: ram\n%s", noplug);
    assert_int_equal(vtm_model_load_string(ctx, text, "ram.yaml", ".", &m), VTM_EMODEL);
    expect_words(ctx, "ram.yaml:9:18: error:", "component type 'ram_air' of intake is in plugin ram_air (");
    expect_words(ctx, "ram_air.so)", "add `plugins: [ram_air]`");
    vtm_ctx_free(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ram_air_steady),   cmocka_unit_test(test_bad_abi),
        cmocka_unit_test(test_no_abi),           cmocka_unit_test(test_init_fails),
        cmocka_unit_test(test_half_bad_is_undone), cmocka_unit_test(test_late_registration),
        cmocka_unit_test(test_not_found),        cmocka_unit_test(test_misuse_at_load),
        cmocka_unit_test(test_misuse_at_run),    cmocka_unit_test(test_check_jacobian),
        cmocka_unit_test(test_truncated),        cmocka_unit_test(test_type_search),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
