/*
 * test_sweep -- every shipped model (the YAML files in models/) and every runnable model of
 * the format contract runs at every tolerance from rtol = atol = 1e-3 to 1e-9
 * and converges as the tolerance tightens.
 *
 * For each model and tolerance the run goes to the model's stop time; the
 * final value of every variable and every energy row is compared with the
 * run at 1e-9. Errors are scaled: a variable's by the largest magnitude it
 * took during the reference run (sampled at the model's trace interval, or
 * at 200 instants), an energy row's by the largest energy row. Asserted:
 *   - every run ends at its stop time with status VTM_OK;
 *   - error(tol) <= SWEEP_GAIN * tol for the final values, SWEEP_GAIN_E * tol
 *     for the energy rows (the global error stays within a stated multiple of
 *     the local tolerance);
 *   - roughly monotone: error(tol) <= SWEEP_SLACK * error(looser tol) + the
 *     same bound.
 * VTM_SWEEP_VERBOSE=1 prints the table (tolerance, steps, Jacobians, errors).
 *
 * The contract's folder is VTM_CONTRACT_DIR (default /work/shared/contract);
 * when it does not exist only the shipped models are swept.
 */
#include <dirent.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <cmocka.h>

#include "internal.h"

#define NTOL 7
#define SWEEP_GAIN 100.0  /* final values: error <= GAIN * tol */
/* energy rows: error <= GAIN_E * tol. Looser: car_udds's largest rows are the
 * air's advected enthalpy, integrals of air flows that the error test sees
 * only through the air volumes' absolute pressures (rtol * 1e5 Pa against
 * pressure differences of a few Pa); measured up to 88 tol (at 1e-8). */
#define SWEEP_GAIN_E 300.0
#define SWEEP_SLACK 2.0   /* error(tol/10) <= SLACK * error(tol) + GAIN * tol/10 */
#define SAMPLES 200

typedef struct result {
    int nvars, nrows;
    double *v;       /* final values */
    double *vmax;    /* largest |value| over the run */
    double *e;       /* energy rows [J] */
    double emax;
    vtm_stats stats;
    long rescues;    /* restarts after corrector failures */
    char **names;    /* of the variables */
    char **rows;     /* of the energy rows: "component kind" */
} result;

static int verbose;

static int sample(void *user, double t, const double *v, int n)
{
    result *r = user;
    (void)t;
    for (int i = 0; i < n; i++)
        if (isfinite(v[i]))
            r->vmax[i] = fmax(r->vmax[i], fabs(v[i]));
    return 0;
}

/* Run `path` at rtol = atol = tol; 0 on success. */
static int run_at(const char *path, double tol, result *r)
{
    vtm_ctx *ctx = vtm_ctx_new();
    assert_non_null(ctx);
    vtm_model *m = NULL;
    vtm_sim *s = NULL;
    int rc = -1;
    memset(r, 0, sizeof *r);
    if (vtm_model_load_file(ctx, path, &m) != VTM_OK) {
        print_error("%s: %s\n", path, vtm_errmsg(ctx));
        goto out;
    }
    m->rtol = m->atol = tol;
    if (vtm_sim_new(m, &s) != VTM_OK) {
        print_error("%s at %g: %s\n", path, tol, vtm_errmsg(ctx));
        goto out;
    }
    r->nvars = vtm_sim_var_count(s);
    r->v = calloc((size_t)r->nvars + 1, sizeof(double));
    r->vmax = calloc((size_t)r->nvars + 1, sizeof(double));
    int *idx = calloc((size_t)r->nvars + 1, sizeof(int));
    assert_true(r->v && r->vmax && idx);
    for (int i = 0; i < r->nvars; i++)
        idx[i] = i;
    double stop = m->stop;
    /* outputs at the model's own trace interval: the integrator then stops
     * where `vtm run` makes it stop */
    double interval = m->trace_interval > 0 ? m->trace_interval : (stop - m->start) / SAMPLES;
    assert_int_equal(vtm_sim_set_output(s, interval, idx, r->nvars, sample, r), VTM_OK);
    free(idx);
    if (vtm_sim_run(s, stop) != VTM_OK) {
        print_error("%s at rtol = atol = %g: %s\n", path, tol, vtm_errmsg(ctx));
        goto out;
    }
    assert_true(fabs(vtm_sim_time(s) - stop) <= 1e-9 * fmax(1, fabs(stop)));
    for (int i = 0; i < r->nvars; i++) {
        r->v[i] = vtm_sim_var_value(s, i);
        r->vmax[i] = fmax(r->vmax[i], fabs(r->v[i]));
    }
    r->nrows = vtm_sim_energy_count(s);
    r->e = calloc((size_t)r->nrows + 1, sizeof(double));
    r->rows = calloc((size_t)r->nrows + 1, sizeof(char *));
    assert_true(r->e && r->rows);
    for (int i = 0; i < r->nrows; i++) {
        const char *c, *k;
        vtm_sim_energy_row(s, i, &c, &k, &r->e[i]);
        r->rows[i] = vtm__strfmt("%s %s", c, k);
        if (strcmp(c, "balance") != 0)
            r->emax = fmax(r->emax, fabs(r->e[i]));
    }
    vtm_sim_stats(s, &r->stats);
    r->rescues = s->rescue_count;
    r->names = calloc((size_t)r->nvars + 1, sizeof(char *));
    assert_non_null(r->names);
    for (int i = 0; i < r->nvars; i++)
        r->names[i] = vtm__strdup(vtm_sim_var_name(s, i));
    rc = 0;
out:
    vtm_sim_free(s);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
    return rc;
}

static void result_free(result *r)
{
    free(r->v);
    free(r->vmax);
    free(r->e);
    for (int i = 0; r->names && i < r->nvars; i++)
        free(r->names[i]);
    free(r->names);
    for (int i = 0; r->rows && i < r->nrows; i++)
        free(r->rows[i]);
    free(r->rows);
}

/* Scaled errors of r against the reference. */
static void errors(const result *r, const result *ref, double *ev, double *ee, int *worst,
                   int *worst_row)
{
    *ev = *ee = 0;
    *worst = *worst_row = -1;
    assert_int_equal(r->nvars, ref->nvars);
    assert_int_equal(r->nrows, ref->nrows);
    for (int i = 0; i < r->nvars; i++) {
        double scale = ref->vmax[i] > 0 ? ref->vmax[i] : 1;
        double e = fabs(r->v[i] - ref->v[i]) / scale;
        if (!(e <= *ev)) {
            *ev = e;
            *worst = i;
        }
    }
    for (int i = 0; i < r->nrows; i++) {
        double e = fabs(r->e[i] - ref->e[i]) / (ref->emax > 0 ? ref->emax : 1);
        if (!(e <= *ee)) {
            *ee = e;
            *worst_row = i;
        }
    }
}

static void sweep(const char *path)
{
    static const double tols[NTOL] = {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9};
    result r[NTOL];
    int ok[NTOL];
    for (int k = NTOL - 1; k >= 0; k--) /* the reference first */
        ok[k] = run_at(path, tols[k], &r[k]) == 0;
    const result *ref = &r[NTOL - 1];
    int failed = !ok[NTOL - 1];
    double prev_v = INFINITY, prev_e = INFINITY;
    if (verbose)
        printf("%s\n  %-6s %7s %6s %6s %8s %10s %10s  worst variable, energy row\n", path, "tol", "steps", "jacs",
               "events", "rescues", "err(var)", "err(energy)");
    for (int k = 0; k < NTOL && ok[NTOL - 1]; k++) {
        if (!ok[k]) {
            print_error("%s: the run at %g failed\n", path, tols[k]);
            failed = 1;
            continue;
        }
        double ev, ee;
        int w, wr;
        errors(&r[k], ref, &ev, &ee, &w, &wr);
        if (verbose)
            printf("  %-6.0e %7ld %6ld %6ld %8ld %10.2e %10.2e  %s, %s\n", tols[k],
                   r[k].stats.steps, r[k].stats.jacobians, r[k].stats.events, r[k].rescues, ev,
                   ee, w >= 0 && k < NTOL - 1 ? r[k].names[w] : "",
                   wr >= 0 && k < NTOL - 1 ? r[k].rows[wr] : "");
        double bound = SWEEP_GAIN * tols[k], bound_e = SWEEP_GAIN_E * tols[k];
        if (!(ev <= bound && ee <= bound_e)) {
            print_error("%s at %g: error %.3g (variables, limit %g), %.3g (energy, limit %g)\n",
                        path, tols[k], ev, bound, ee, bound_e);
            failed = 1;
        }
        if (!(ev <= SWEEP_SLACK * prev_v + bound && ee <= SWEEP_SLACK * prev_e + bound_e)) {
            print_error("%s at %g: error %.3g / %.3g grew from %.3g / %.3g at the looser "
                        "tolerance\n", path, tols[k], ev, ee, prev_v, prev_e);
            failed = 1;
        }
        prev_v = ev;
        prev_e = ee;
    }
    for (int k = 0; k < NTOL; k++)
        result_free(&r[k]);
    assert_false(failed);
}

/* ---- the models ------------------------------------------------------------ */

static int has_components(const char *path)
{
    FILE *f = fopen(path, "r");
    char line[512];
    int yes = 0;
    if (!f)
        return 0;
    while (!yes && fgets(line, sizeof line, f))
        yes = strncmp(line, "components:", 11) == 0;
    fclose(f);
    return yes;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The YAML files of `dir` that define components, sorted; `skip_prefix`: names
 * starting with it are left out (the contract's bad models, 05_*). */
static int list_models(const char *dir, const char *skip_prefix, char **out, int max)
{
    DIR *d = opendir(dir);
    int n = 0;
    if (!d)
        return 0;
    struct dirent *e;
    while ((e = readdir(d)) && n < max) {
        size_t len = strlen(e->d_name);
        if (len < 6 || strcmp(e->d_name + len - 5, ".yaml") != 0)
            continue;
        if (skip_prefix && strncmp(e->d_name, skip_prefix, strlen(skip_prefix)) == 0)
            continue;
        char *p = vtm__strfmt("%s/%s", dir, e->d_name);
        assert_non_null(p);
        if (has_components(p))
            out[n++] = p;
        else
            free(p);
    }
    closedir(d);
    qsort(out, (size_t)n, sizeof *out, cmp_str);
    return n;
}

static void test_shipped_models(void **state)
{
    (void)state;
    const char *src = getenv("VTM_SOURCE_DIR");
    char *dir = vtm__strfmt("%s/models", src ? src : "..");
    char *models[64];
    int n = list_models(dir, NULL, models, 64);
    assert_true(n >= 1); /* car_udds at least */
    for (int i = 0; i < n; i++) {
        sweep(models[i]);
        free(models[i]);
    }
    free(dir);
}

static void test_contract_models(void **state)
{
    (void)state;
    const char *dir = getenv("VTM_CONTRACT_DIR");
    struct stat st;
    if (!dir)
        dir = "/work/shared/contract";
    if (stat(dir, &st) != 0) {
        printf("no contract folder %s: skipped\n", dir);
        skip();
    }
    char *models[64];
    int n = list_models(dir, "05_", models, 64);
    assert_true(n >= 5);
    for (int i = 0; i < n; i++) {
        sweep(models[i]);
        free(models[i]);
    }
}

int main(void)
{
    verbose = getenv("VTM_SWEEP_VERBOSE") && atoi(getenv("VTM_SWEEP_VERBOSE"));
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shipped_models),
        cmocka_unit_test(test_contract_models),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
