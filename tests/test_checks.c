/*
 * test_checks.c -- the semantic checks of issue 5 where a number matters:
 * parameter domains (parsing, bounds, run-time checks of references), the
 * run-time range error of a table with `extrapolation: error` (also when only
 * outputs read the lookup) and its message in the table's own units.
 *
 * The model errors themselves (exit 2 at FILE:LINE:COLUMN) are cases of the
 * bad-input corpus (tests/bad/domain_*, unit_*, loop_*, extrapolation_*).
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

#include "internal.h"

#define assert_near(got, want, tol)                                                         \
    do {                                                                                    \
        double g_ = (got), w_ = (want), t_ = (tol);                                         \
        if (!(fabs(g_ - w_) <= t_))                                                         \
            fail_msg("%s = %.17g, want %.17g +- %.3g", #got, g_, w_, t_);                   \
    } while (0)

/* ---- domains ---------------------------------------------------------------- */

static const vtm_param_desc two_params[] = {
    {"T_open", VTM_PARAM_QUANTITY, "K", NULL, NULL, "> 0"},
    {"T_full", VTM_PARAM_QUANTITY, "K", NULL, NULL, "> T_open"},
    {"mode", VTM_PARAM_CHOICE, NULL, "a", NULL, "a|b"},
    {0},
};
static const vtm_var_desc no_vars[] = {{0}};
static int noop_setup(vtm_comp *c) { return 0; }
static void noop_residual(vtm_comp *c, vtm_eval *ev) {}
static const vtm_type two_type = {
    .abi_version = VTM_ABI_VERSION, .struct_size = sizeof(vtm_type), .name = "two",
    .params = two_params, .vars = no_vars, .setup = noop_setup, .residual = noop_residual,
};

static void test_domain_parse_and_bounds(void **state)
{
    char msg[256];
    vtm__domain d;
    assert_int_equal(vtm__domain_parse(NULL, "> 0", &d, msg, sizeof msg), 0);
    assert_false(vtm__domain_holds(&d, 0.0));
    assert_true(vtm__domain_holds(&d, 1e-300));
    assert_false(vtm__domain_holds(&d, -1e-300));
    assert_false(vtm__domain_holds(&d, INFINITY));
    assert_false(vtm__domain_holds(&d, NAN));
    assert_int_equal(vtm__domain_parse(NULL, ">= 0", &d, msg, sizeof msg), 0);
    assert_true(vtm__domain_holds(&d, 0.0));
    assert_false(vtm__domain_holds(&d, -1e-300));
    assert_int_equal(vtm__domain_parse(NULL, "(0, 1]", &d, msg, sizeof msg), 0);
    assert_false(vtm__domain_holds(&d, 0.0));
    assert_true(vtm__domain_holds(&d, 1.0));
    assert_false(vtm__domain_holds(&d, 1.0 + 1e-15));
    assert_int_equal(vtm__domain_parse(NULL, "[-1.5,2.5)", &d, msg, sizeof msg), 0);
    assert_true(vtm__domain_holds(&d, -1.5));
    assert_false(vtm__domain_holds(&d, 2.5));
    assert_true(vtm__domain_holds(&d, 2.4999));
    assert_int_equal(vtm__domain_parse(NULL, "<= 1e3", &d, msg, sizeof msg), 0);
    assert_true(vtm__domain_holds(&d, 1000.0));
    assert_true(vtm__domain_holds(&d, -1e300));
    assert_false(vtm__domain_holds(&d, 1000.0001));
    /* NULL: any finite value */
    assert_int_equal(vtm__domain_parse(NULL, NULL, &d, msg, sizeof msg), 0);
    assert_true(vtm__domain_holds(&d, -1e308));
    assert_false(vtm__domain_holds(&d, -INFINITY));
    /* a parameter-named bound */
    assert_int_equal(vtm__domain_parse(&two_type, "> T_open", &d, msg, sizeof msg), 0);
    assert_int_equal(d.lo_param, 0);
    char text[128];
    d.lo = 363.15;
    vtm__domain_text(&two_type, &d, "K", text, sizeof text);
    assert_string_equal(text, "> T_open (363.15 K)");
    /* malformed domains */
    assert_int_equal(vtm__domain_parse(&two_type, "=> 0", &d, msg, sizeof msg), -1);
    assert_int_equal(vtm__domain_parse(&two_type, "> T_shut", &d, msg, sizeof msg), -1);
    assert_non_null(strstr(msg, "T_shut"));
    assert_int_equal(vtm__domain_parse(&two_type, "> mode", &d, msg, sizeof msg), -1);
    assert_int_equal(vtm__domain_parse(&two_type, "(1, 0)", &d, msg, sizeof msg), -1);
    assert_int_equal(vtm__domain_parse(&two_type, "(0, 1", &d, msg, sizeof msg), -1);
    assert_int_equal(vtm__domain_parse(&two_type, "> 0 K", &d, msg, sizeof msg), -1);
}

/* A type whose descriptor has a malformed domain is refused at registration. */
static const vtm_param_desc bad_params[] = {
    {"G", VTM_PARAM_QUANTITY, "W/K", NULL, NULL, "=> 0"},
    {0},
};
static const vtm_type bad_type = {
    .abi_version = VTM_ABI_VERSION, .struct_size = sizeof(vtm_type), .name = "bad_domain",
    .params = bad_params, .vars = no_vars, .setup = noop_setup, .residual = noop_residual,
};

static void test_domain_registration(void **state)
{
    vtm_ctx *ctx = vtm_ctx_new();
    assert_non_null(ctx);
    ctx->reg.open = 1; /* as inside an entry point */
    assert_int_equal(vtm__host_api.register_type(&ctx->reg, &bad_type), VTM_EPLUGIN);
    assert_non_null(strstr(vtm_errmsg(ctx), "parameter G"));
    assert_int_equal(vtm__host_api.register_type(&ctx->reg, &two_type), VTM_OK);
    ctx->reg.open = 0;
    vtm_ctx_free(ctx);
}

/* Run `text` to t_end; the status and the message. */
static vtm_status run_text(const char *text, double t_end, char *msg, size_t n)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    vtm_status st = vtm_model_load_string(ctx, text, "t.yaml", ".", &m);
    if (!st)
        st = vtm_sim_new(m, &s);
    if (!st)
        st = vtm_sim_run(s, t_end);
    snprintf(msg, n, "%s", vtm_errmsg(ctx));
    vtm_sim_free(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
    return st;
}

/* G from a table of time extrapolated linearly, 40 W/K at 0 falling to 0 at
 * 50 s (its points are within G >= 0, so the build accepts it): the run stops
 * just after 50 s, naming the conductor and G = 40 (1 - t/50) W/K < 0. */
static void test_domain_reference_at_run_time(void **state)
{
    const char *text =
        "vtm: 1\nname: g\n"
        "tables:\n  gfall: {x: {unit: s, values: [0, 50]}, y: {unit: W/K, values: [40, 0]},"
        " extrapolation: linear}\n"
        "components:\n"
        "  block: {type: thermal_mass, C: \"50 kJ/K\", T0: \"20 degC\", heat: \"100 W\"}\n"
        "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
        "  skin: {type: conductor, a: block, b: amb, G: {lookup: gfall, x: time}}\n";
    char msg[1024];
    assert_int_equal(run_text(text, 100.0, msg, sizeof msg), VTM_ESOLVER);
    double t = NAN, G = NAN;
    const char *pt = strstr(msg, "at t = "), *pg = strstr(msg, "G = ");
    assert_non_null(pt);
    assert_non_null(pg);
    assert_non_null(strstr(msg, "skin (conductor)"));
    assert_non_null(strstr(msg, "must be >= 0 W/K"));
    assert_int_equal(sscanf(pt, "at t = %lf", &t), 1);
    assert_int_equal(sscanf(pg, "G = %lf", &G), 1);
    assert_true(t >= 50.0 && t < 51.0);
    assert_true(G < 0 && G > -0.8);
    /* t is printed to 6 digits: 50 +- 5e-5 s, so G to 0.8 W/K/s * 5e-5 s */
    assert_near(G, -0.8 * (t - 50.0), 4e-5 + 1e-6 * fabs(G));
}

/* An input column is bounded by its samples: one outside refuses the build. */
static void test_domain_input_column(void **state)
{
    FILE *f = fopen("/tmp/vtm_test_checks_g.csv", "w");
    assert_non_null(f);
    fprintf(f, "t,G\n0,40\n50,0\n100,-40\n");
    fclose(f);
    const char *text =
        "vtm: 1\nname: g\n"
        "inputs:\n  g: {file: /tmp/vtm_test_checks_g.csv, time: {column: t, unit: s},"
        " columns: {G: {column: G, unit: W/K}}}\n"
        "components:\n"
        "  block: {type: thermal_mass, C: \"50 kJ/K\", T0: \"20 degC\"}\n"
        "  amb: {type: fixed_temperature, T: \"20 degC\"}\n"
        "  skin: {type: conductor, a: block, b: amb, G: g.G}\n";
    char msg[1024];
    assert_int_equal(run_text(text, 100.0, msg, sizeof msg), VTM_EMODEL);
    unlink("/tmp/vtm_test_checks_g.csv");
    assert_non_null(strstr(msg, "t.yaml:8:48: error: skin (conductor): G must be >= 0 W/K, not "
                                "-40 W/K: input g column G has it at t = 100 s"));
}

/* ---- tables: range errors in the table's units ---------------------------------- */

/* A lookup component that nothing reads: x = time against a table in
 * minutes over [0, 1] with `extrapolation: error`. The run to 120 s stops
 * just after 60 s, and the message gives x in min: x = t / 60. */
static void test_range_error_lookup_only_outputs(void **state)
{
    const char *text =
        "vtm: 1\nname: r\n"
        "tables:\n  t: {x: {unit: min, values: [0, 1]}, y: {unit: W, values: [0, 10]},"
        " extrapolation: error}\n"
        "components:\n"
        "  block: {type: thermal_mass, C: \"50 kJ/K\", T0: \"20 degC\"}\n"
        "  l: {type: lookup, table: t, x: time}\n";
    char msg[1024];
    assert_int_equal(run_text(text, 120.0, msg, sizeof msg), VTM_ESOLVER);
    double t = NAN, x = NAN;
    const char *pt = strstr(msg, "at t = "), *px = strstr(msg, "x = ");
    assert_non_null(pt);
    assert_non_null(px);
    assert_non_null(strstr(msg, "l (lookup)"));
    assert_non_null(strstr(msg, "outside its range 0 min to 1 min"));
    assert_int_equal(sscanf(pt, "at t = %lf", &t), 1);
    assert_int_equal(sscanf(px, "x = %lf min", &x), 1);
    assert_true(t >= 60.0 && t < 61.0);
    assert_true(x > 1.0);
    assert_near(x, t / 60.0, 1e-5); /* t is printed to 6 digits */
}

/* The same inside a `sum` read only by outputs: an inline lookup. */
static void test_range_error_inline(void **state)
{
    const char *text =
        "vtm: 1\nname: r\n"
        "tables:\n  t: {x: {unit: min, values: [0, 1]}, y: {unit: W, values: [0, 10]},"
        " extrapolation: error}\n"
        "components:\n"
        "  block: {type: thermal_mass, C: \"50 kJ/K\", T0: \"20 degC\"}\n"
        "  s: {type: sum, inputs: [{lookup: t, x: time}, \"1 W\"]}\n";
    char msg[1024];
    assert_int_equal(run_text(text, 120.0, msg, sizeof msg), VTM_ESOLVER);
    assert_non_null(strstr(msg, "s (sum)"));
    double x = NAN;
    const char *px = strstr(msg, "x = ");
    assert_non_null(px);
    assert_int_equal(sscanf(px, "x = %lf min", &x), 1);
    assert_true(x > 1.0 && x < 61.0 / 60.0);
}

/* Values on each axis are printed in the unit the table was written in. */
static void test_table_value_text(void **state)
{
    const char *text =
        "vtm: 1\nname: u\n"
        "tables:\n"
        "  a: {x: {unit: degC, values: [0, 100]}, y: {unit: kW/K, values: [1, 2]}}\n"
        "  b: {x: {unit: rpm, values: [0, 3000]}, y: {unit: degF, values: [32, 212]},"
        " z: {unit: kW, values: [[0, 1], [2, 3]]}}\n"
        "  c: {x: {values: [0, 1]}, y: {values: [0, 1]}}\n"
        "components:\n  block: {type: thermal_mass, C: 5, T0: 300}\n";
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    assert_int_equal(vtm_model_load_string(ctx, text, "u.yaml", ".", &m), VTM_OK);
    char buf[96], lo[96];
    const vtm_table *a = m->tables[vtm__model_table(m, "a")];
    const vtm_table *b = m->tables[vtm__model_table(m, "b")];
    const vtm_table *c = m->tables[vtm__model_table(m, "c")];
    vtm__table_value_text(a, 0, 403.15, buf, sizeof buf);
    assert_string_equal(buf, "130 degC");
    vtm__table_value_text(a, 2, 2500.0, buf, sizeof buf);
    assert_string_equal(buf, "2.5 kW/K");
    vtm__table_value_text(b, 0, 100.0 * M_PI, buf, sizeof buf); /* 3000 rpm */
    assert_string_equal(buf, "3000 rpm");
    vtm__table_value_text(b, 1, 373.15, buf, sizeof buf);       /* 212 degF */
    assert_string_equal(buf, "212 degF");
    vtm__table_value_text(b, 2, 1500.0, buf, sizeof buf);
    assert_string_equal(buf, "1.5 kW");
    vtm__table_value_text(c, 0, 0.25, buf, sizeof buf);
    assert_string_equal(buf, "0.25");
    /* axis + 3: every digit, so a value just outside the range is not
     * printed as its end: the text reads back as the same double */
    vtm__table_value_text(a, 3, 373.15 + 1e-9, buf, sizeof buf);
    vtm__table_value_text(a, 0, 373.15, lo, sizeof lo);
    assert_string_equal(lo, "100 degC");
    assert_non_null(strstr(buf, " degC"));
    assert_true(strtod(buf, NULL) == (373.15 + 1e-9) - 273.15);
    assert_true(strtod(buf, NULL) > 100.0);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
}

/* ---- chains of derived variables ------------------------------------------------ */

/* block's heat through a chain of n gains of "1 W" (block and the gains:
 * n + 1 components). */
static char *chain_model(int n)
{
    size_t cap = 200 + (size_t)n * 64, len = 0;
    char *t = malloc(cap);
    assert_non_null(t);
    len += (size_t)snprintf(t + len, cap - len,
                            "vtm: 1\nname: chain\ncomponents:\n"
                            "  block: {type: thermal_mass, C: \"50 kJ/K\", T0: 300, heat: g%d.y}\n"
                            "  g0: {type: gain, input: \"1 W\"}\n",
                            n - 1);
    for (int i = 1; i < n; i++)
        len += (size_t)snprintf(t + len, cap - len, "  g%d: {type: gain, input: g%d.y}\n", i,
                                i - 1);
    return t;
}

/* The longest chain that is evaluated (1000 components: block and 999 gains)
 * runs and gives the heat it carries: T = 300 K + 1 W * 10 s / 50 kJ/K. One
 * more is refused before it could overflow the stack (the pattern walked it
 * 64 levels deep before and called that an algebraic loop). */
static void test_chain_depth(void **state)
{
    char *text = chain_model(999);
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    assert_int_equal(vtm_model_load_string(ctx, text, "c.yaml", ".", &m), VTM_OK);
    assert_int_equal(vtm_sim_new(m, &s), VTM_OK);
    assert_int_equal(vtm_sim_run(s, 10.0), VTM_OK);
    assert_near(vtm_sim_var_value(s, vtm_sim_var_index(s, "block.T")), 300.0 + 10.0 / 50e3, 1e-9);
    assert_near(vtm_sim_var_value(s, vtm_sim_var_index(s, "block.heat")), 1.0, 1e-12);
    vtm_sim_free(s);
    vtm_model_free(m);
    free(text);
    text = chain_model(1000);
    assert_int_equal(vtm_model_load_string(ctx, text, "c.yaml", ".", &m), VTM_EMODEL);
    assert_non_null(strstr(vtm_errmsg(ctx), "c.yaml:4:3: error: block reads derived variables "
                                            "through a chain of 1001 components (down to g0)"));
    free(text);
    vtm_ctx_free(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_domain_parse_and_bounds),
        cmocka_unit_test(test_domain_registration),
        cmocka_unit_test(test_domain_reference_at_run_time),
        cmocka_unit_test(test_domain_input_column),
        cmocka_unit_test(test_range_error_lookup_only_outputs),
        cmocka_unit_test(test_range_error_inline),
        cmocka_unit_test(test_table_value_text),
        cmocka_unit_test(test_chain_depth),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
