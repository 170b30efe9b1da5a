/*
 * compare.c -- comparing a model with measurements through <vtm/vtm.h> alone.
 *
 * Loads a model and one or more experiment files (vtm-experiment: 1), runs
 * the model once per experiment (its drive columns, initial values and
 * window) and prints, per measured variable, the residual statistics of
 * r = simulated - measured: n, missing samples, rmse, max |r|, mean r (SI)
 * and the mean residual in percent of the mean measured value; per experiment
 * and pooled over all of them. Then it sets one parameter on the model and
 * compares again, as a calibration loop would (the model is not read again).
 *
 *   usage: compare MODEL EXPERIMENT... [--set COMP.PARAM=SI_VALUE]
 * Exit status 0 on success, 1 on any libvtm error (printed).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <vtm/vtm.h>

static void print_result(const vtm_compare_result *r)
{
    for (int e = -1; e < vtm_compare_experiment_count(r); e++) {
        if (e < 0 && vtm_compare_experiment_count(r) < 2)
            continue;
        for (int v = 0; v < vtm_compare_var_count(r, e); v++) {
            vtm_compare_stats s;
            vtm_compare_stats_of(r, e, v, &s);
            printf("%-16s %-16s n %5ld missing %3ld  rmse %9.4g %s  max %9.4g  mean %+9.4g  "
                   "(%+.3g %% of mean)\n",
                   e < 0 ? "(all)" : vtm_compare_experiment_name(r, e),
                   vtm_compare_var_name(r, e, v), s.n, s.n_missing, s.rmse,
                   vtm_compare_var_unit(r, e, v), s.max_abs, s.mean, s.pct_of_mean);
        }
    }
}

int main(int argc, char **argv)
{
    const char *set = NULL;
    int nexp = 0;
    if (argc >= 2 && argc >= 5 && !strcmp(argv[argc - 2], "--set")) {
        set = argv[argc - 1];
        argc -= 2;
    }
    if (argc < 3) {
        fprintf(stderr, "usage: compare MODEL EXPERIMENT... [--set COMP.PARAM=SI_VALUE]\n");
        return 1;
    }
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_experiment **exps = calloc((size_t)argc, sizeof *exps);
    vtm_compare_result *res = NULL;
    int rc = 1;
    if (!ctx || !exps)
        goto done;
    if (vtm_model_load_file(ctx, argv[1], &m) != VTM_OK)
        goto fail;
    for (int i = 2; i < argc; i++, nexp++)
        if (vtm_experiment_load_file(ctx, argv[i], NULL, &exps[nexp]) != VTM_OK)
            goto fail;
    if (vtm_compare(m, exps, nexp, &res) != VTM_OK)
        goto fail;
    print_result(res);
    if (set) {
        char name[256];
        const char *eq = strchr(set, '=');
        if (!eq || (size_t)(eq - set) >= sizeof name) {
            fprintf(stderr, "--set takes COMP.PARAM=VALUE\n");
            goto done;
        }
        memcpy(name, set, (size_t)(eq - set));
        name[eq - set] = 0;
        vtm_compare_free(res);
        res = NULL;
        if (vtm_model_set_param(m, name, atof(eq + 1)) != VTM_OK ||
            vtm_compare(m, exps, nexp, &res) != VTM_OK)
            goto fail;
        printf("with %s:\n", set);
        print_result(res);
    }
    rc = 0;
    goto done;
fail:
    fprintf(stderr, "%s\n", vtm_errmsg(ctx));
done:
    vtm_compare_free(res);
    for (int i = 0; exps && i < nexp; i++)
        vtm_experiment_free(exps[i]);
    free(exps);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
    return rc;
}
