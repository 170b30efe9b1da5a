/*
 * diagnose.c -- looking for an effect a model lacks through <vtm/vtm.h> alone.
 *
 * Loads a model (from a file: the effects include it) and one or more
 * experiment files, runs vtm_diagnose, and prints every candidate effect with
 * its fitted parameter, the pooled RMSE without and with it, and whether the
 * data support it; then the residual's strongest correlation with an input
 * (the signature an engineer would look at first). With OUT.yaml it writes
 * the model with the accepted effects, as `vtm diagnose --apply` does.
 *
 *   usage: diagnose MODEL EXPERIMENT... [--apply OUT.yaml]
 * Exit status 0 on success (also when nothing is accepted), 1 on any libvtm
 * error (printed).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <vtm/vtm.h>

int main(int argc, char **argv)
{
    const char *apply = NULL;
    if (argc >= 5 && !strcmp(argv[argc - 2], "--apply")) {
        apply = argv[argc - 1];
        argc -= 2;
    }
    if (argc < 3) {
        fprintf(stderr, "usage: diagnose MODEL EXPERIMENT... [--apply OUT.yaml]\n");
        return 1;
    }
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_experiment **exps = calloc((size_t)argc, sizeof *exps);
    vtm_diagnosis *d = NULL;
    int nexp = 0, rc = 1;
    if (!ctx || !exps)
        goto done;
    if (vtm_model_load_file(ctx, argv[1], &m) != VTM_OK)
        goto fail;
    for (int i = 2; i < argc; i++, nexp++)
        if (vtm_experiment_load_file(ctx, argv[i], NULL, &exps[nexp]) != VTM_OK)
            goto fail;
    vtm_diagnose_opts opts = {0}; /* one thread per core, alpha 0.01 */
    if (vtm_diagnose(m, exps, nexp, &opts, &d) != VTM_OK)
        goto fail;
    printf("rmse of the model as it is: %.4g\n", vtm_diagnosis_rmse_before(d));
    for (int i = 0; i < vtm_diagnosis_count(d); i++) {
        vtm_diag_effect e;
        vtm_diagnosis_effect(d, i, &e);
        if (!e.fitted)
            continue;
        printf("%-9s %-16s %-14s %s = %-10.4g rmse %.4g -> %.4g\n",
               e.accepted ? "accepted" : "rejected", e.kind, e.target, e.param, e.value,
               e.rmse_before, e.rmse_after);
    }
    /* the input the residual tracks best (a delayed copy points at a lag) */
    const vtm_diag_signature *best = NULL;
    for (int i = 0; i < vtm_diagnosis_signature_count(d); i++) {
        const vtm_diag_signature *g = vtm_diagnosis_signature(d, i);
        if (!best || fabs(g->corr_lag) > fabs(best->corr_lag))
            best = g;
    }
    if (best)
        printf("residual of %s tracks %s delayed by %.4g s (correlation %.3f; white noise: "
               "within %.3f)\n", best->variable, best->signal, best->best_lag, best->corr_lag,
               vtm_diagnosis_white_band(d));
    printf("rmse with the %d accepted effect(s): %.4g\n", vtm_diagnosis_accepted(d),
           vtm_diagnosis_rmse_after(d));
    if (apply && vtm_diagnosis_write_model(d, m, apply, NULL, 0) != VTM_OK)
        goto fail;
    rc = 0;
    goto done;
fail:
    fprintf(stderr, "diagnose: %s\n", vtm_errmsg(ctx));
done:
    vtm_diagnosis_free(d);
    for (int i = 0; i < nexp; i++)
        vtm_experiment_free(exps[i]);
    free(exps);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
    return rc;
}
