/*
 * test_errors -- every kind of model error is caught before solving, with
 * status VTM_EMODEL, the line it points at and words that name the problem.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "vtm/vtm.h"

#define HEAD "vtm: 1\nname: bad\n"
#define MEDIA "media:\n  coolant: {kind: liquid, rho: 1000, cp: 4000}\n"
/* lines 1-4 are HEAD + MEDIA */
#define LOOP                                                                           \
    "components:\n"                                                                    \
    "  tank: {type: volume, medium: coolant, V: \"2 L\", T0: 300, reference: true}\n" \
    "  jacket: {type: volume, medium: coolant, V: \"8 L\", T0: 300}\n"                \
    "  pump: {type: pump, from: tank, to: jacket, speed: 300, R1: 2, R3: 2e9}\n"      \
    "  back: {type: resistance, from: jacket, to: tank, c2: 8e9}\n"

typedef struct bad_case {
    const char *name, *text;
    int line;            /* expected line of the error */
    const char *words[3];/* must all appear in the message */
} bad_case;

static const bad_case cases[] = {
    {"unknown type", HEAD "components:\n  b: {type: thermal_mas, C: 1000, T0: 300}\n", 4,
     {"thermal_mas", "did you mean 'thermal_mass'"}},
    {"dangling node", HEAD MEDIA LOOP "  h: {type: heat_source, node: jakcet, Q: 100}\n", 10,
     {"jakcet", "did you mean 'jacket'"}},
    {"dangling reference", HEAD MEDIA LOOP "  h: {type: heat_source, node: jacket, Q: heatr.Q}\n", 10,
     {"heatr", "no component or input"}},
    {"unknown variable", HEAD MEDIA LOOP "  h: {type: heat_source, node: jacket, Q: pump.powr}\n", 10,
     {"powr", "did you mean 'power'"}},
    {"wrong unit", HEAD MEDIA "components:\n  tank: {type: volume, medium: coolant, V: \"2 kg\", T0: 300, reference: true}\n", 6,
     {"kg", "volume"}},
    {"unit of a reference", HEAD MEDIA LOOP "  h: {type: heat_source, node: jacket, Q: jacket.T}\n", 10,
     {"takes W", "K"}},
    {"unknown unit", HEAD "components:\n  b: {type: thermal_mass, C: \"1 kJ/furlong\", T0: 300}\n", 4,
     {"furlong"}},
    {"non-monotonic table", HEAD "tables:\n  t1: {x: {values: [1, 3, 2]}, y: {values: [0, 1, 2]}}\n"
                            "components:\n  b: {type: thermal_mass, C: 1000, T0: 300}\n", 4,
     {"t1", "increase"}},
    {"unknown table", HEAD "components:\n  b: {type: thermal_mass, C: 1000, T0: 300}\n"
                      "  l: {type: lookup, table: tabel, x: b.T}\n", 5,
     {"tabel"}},
    {"missing parameter", HEAD "components:\n  b: {type: thermal_mass, T0: 300}\n", 4, {"needs parameter 'C'"}},
    {"unknown key", HEAD "components:\n  b: {type: thermal_mass, C: 1000, TO: 300}\n", 4,
     {"'TO'", "did you mean 'T0'"}},
    {"unconnected volume", HEAD MEDIA LOOP "  lone: {type: volume, medium: coolant, V: 1, T0: 300}\n", 10,
     {"lone", "no flow element"}},
    {"no reference", HEAD MEDIA "components:\n"
                     "  tank: {type: volume, medium: coolant, V: \"2 L\", T0: 300}\n"
                     "  jacket: {type: volume, medium: coolant, V: \"8 L\", T0: 300}\n"
                     "  pump: {type: pump, from: tank, to: jacket, speed: 300, R1: 2, R3: 2e9}\n"
                     "  back: {type: resistance, from: jacket, to: tank, c2: 8e9}\n", 6,
     {"no pressure reference", "tank", "jacket"}},
    {"two references", HEAD MEDIA "components:\n"
                       "  tank: {type: volume, medium: coolant, V: \"2 L\", T0: 300, reference: true}\n"
                       "  jacket: {type: volume, medium: coolant, V: \"8 L\", T0: 300, reference: true}\n"
                       "  pump: {type: pump, from: tank, to: jacket, speed: 300, R1: 2, R3: 2e9}\n"
                       "  back: {type: resistance, from: jacket, to: tank, c2: 8e9}\n", 6,
     {"2 pressure references", "tank, jacket"}},
    {"bad yaml", HEAD "components:\n  b: {type: thermal_mass, C: 1000\n  c: 2\n", 5, {"YAML"}},
    {"format version", "vtm: 2\nname: x\ncomponents:\n  b: {type: thermal_mass, C: 1, T0: 1}\n", 1,
     {"version"}},
    {"not a node", HEAD "components:\n  b: {type: thermal_mass, C: 1000, T0: 300}\n"
                   "  h: {type: heat_source, node: h2, Q: 1}\n  h2: {type: heat_source, node: b, Q: 1}\n", 5,
     {"h2 is a heat_source, not a node"}},
    {"trace variable", HEAD "components:\n  b: {type: thermal_mass, C: 1000, T0: 300}\n"
                       "outputs:\n  traces: {file: x.csv, variables: [b.T, b.Temp]}\n", 6,
     {"b.Temp", "did you mean 'T'"}},
    {"trace unit", HEAD "components:\n  b: {type: thermal_mass, C: 1000, T0: 300}\n"
                   "outputs:\n  traces: {file: x.csv, variables: [{var: b.T, unit: kW}]}\n", 6,
     {"b.T", "kW"}},
    {"missing table file", HEAD "tables:\n  t: {file: no_such_file.csv}\n"
                           "components:\n  b: {type: thermal_mass, C: 1000, T0: 300}\n", 4,
     {"no_such_file.csv"}},
    {"missing CSV column", HEAD "inputs:\n  cyc: {file: data/input_ok.csv, time: {column: time, unit: s},"
                           " columns: {v: {column: sped, unit: km/h}}}\n"
                           "components:\n  b: {type: thermal_mass, C: 1000, T0: 300}\n", 4,
     {"sped", "did you mean 'speed'"}},
    {"medium kind", HEAD "media:\n  m: {kind: plasma, cp: 1}\ncomponents:\n  b: {type: thermal_mass, C: 1, T0: 1}\n", 4,
     {"plasma"}},
    {"algebraic loop", HEAD "components:\n  g1: {type: gain, input: g2.y}\n  g2: {type: gain, input: g1.y}\n"
                       "  b: {type: thermal_mass, C: 5, T0: 300, heat: g1.y}\n", 4,
     {"algebraic loop", "g1.y -> g2.y -> g1.y"}},
    {"self reference", HEAD "components:\n  b: {type: thermal_mass, C: 5, T0: 300, heat: b.heat}\n", 4,
     {"algebraic loop"}},
    {"mixed media", HEAD "media:\n  w: {kind: liquid, rho: 1000, cp: 4000}\n  a: {kind: ideal_gas, molar_mass: 0.029, cp: 1000}\n"
                    "components:\n  v: {type: volume, medium: w, V: 0.001, T0: 300, reference: true}\n"
                    "  g: {type: volume, medium: a, V: 0.001, T0: 300}\n  r: {type: resistance, from: v, to: g, c2: 1e9}\n", 9,
     {"one medium"}},
    {"bad tau", HEAD "components:\n  b: {type: thermal_mass, C: 1000, T0: 300}\n"
                "  l: {type: lag, input: b.T, tau: -1}\n", 5, {"tau"}},
};

/* Aliases that expand exponentially ("billion laughs") are refused. */
static void test_alias_bomb(void **state)
{
    char text[4096] = "vtm: 1\nname: x\na0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n";
    for (int i = 1; i < 12; i++) {
        char line[256];
        snprintf(line, sizeof line, "a%d: &a%d [*a%d, *a%d, *a%d, *a%d, *a%d, *a%d, *a%d, *a%d, *a%d, *a%d]\n",
                 i, i, i - 1, i - 1, i - 1, i - 1, i - 1, i - 1, i - 1, i - 1, i - 1, i - 1);
        strcat(text, line);
    }
    strcat(text, "components:\n  b: {type: thermal_mass, C: 5, T0: 300}\n");
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    assert_int_equal(vtm_model_load_string(ctx, text, "bomb.yaml", ".", &m), VTM_EMODEL);
    assert_non_null(strstr(vtm_errmsg(ctx), "aliases"));
    vtm_ctx_free(ctx);
}

static void test_cases(void **state)
{
    int failures = 0;
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        const bad_case *c = &cases[k];
        vtm_ctx *ctx = vtm_ctx_new();
        vtm_model *m = NULL;
        vtm_status st = vtm_model_load_string(ctx, c->text, "bad.yaml", ".", &m);
        const char *file;
        int line, col;
        vtm_errpos(ctx, &file, &line, &col);
        const char *msg = vtm_errmsg(ctx);
        int ok = st == VTM_EMODEL && m == NULL && line == c->line && file &&
                 strstr(msg, "bad.yaml:") == msg && strstr(msg, ": error: ");
        for (int w = 0; w < 3 && c->words[w]; w++)
            ok = ok && strstr(msg, c->words[w]) != NULL;
        if (!ok) {
            print_error("%s: status %d, line %d (want %d): %s\n", c->name, st, line, c->line, msg);
            failures++;
        }
        vtm_model_free(m);
        vtm_ctx_free(ctx);
    }
    assert_int_equal(failures, 0);
}

/* Bad input files: the error points at the CSV file's own line. */
static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static void expect_csv_error(const char *csv, int line, const char *word)
{
    char dir[] = "/tmp/vtm_test_XXXXXX", path[64];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/bad_input.csv", dir);
    write_file(path, csv);
    const char *text = HEAD "inputs:\n  cyc: {file: bad_input.csv, time: {column: time, unit: s},"
                            " columns: {v: {column: speed, unit: km/h}}}\n"
                            "components:\n  b: {type: thermal_mass, C: 1000, T0: 300, heat: cyc.v}\n";
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_status st = vtm_model_load_string(ctx, text, "bad.yaml", dir, &m);
    const char *file;
    int l, col;
    vtm_errpos(ctx, &file, &l, &col);
    if (st != VTM_EMODEL || !file || !strstr(file, "bad_input.csv") || l != line ||
        !strstr(vtm_errmsg(ctx), word))
        fail_msg("status %d at %s:%d: %s", st, file ? file : "?", l, vtm_errmsg(ctx));
    vtm_model_free(m);
    vtm_ctx_free(ctx);
    remove(path);
    rmdir(dir);
}

static void test_input_nan(void **state)
{
    expect_csv_error("time,speed\n0,10\n1,nan\n2,30\n", 3, "not a number");
}

static void test_input_time_not_increasing(void **state)
{
    expect_csv_error("# a comment\ntime,speed\n0,10\n1,20\n1,30\n", 5, "does not increase");
}

static void test_input_bad_number(void **state)
{
    expect_csv_error("time,speed\n0,10\n1,fast\n", 3, "fast");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cases),
        cmocka_unit_test(test_alias_bomb),
        cmocka_unit_test(test_input_nan),
        cmocka_unit_test(test_input_time_not_increasing),
        cmocka_unit_test(test_input_bad_number),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
