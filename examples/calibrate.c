/*
 * calibrate.c -- fit model parameters to measured data through <vtm/vtm.h> alone.
 *
 * It loads a model and an experiment (what was measured, with its uncertainty), fits
 * the named parameters by weighted least squares (start: the model's values), prints
 * each estimate with its standard error, the rmse before and after and what the data
 * cannot separate, then sets the fitted values on the model and runs it once more to
 * show the fitted temperature at the end.
 *
 *   usage: calibrate MODEL.yaml EXPERIMENT.yaml COMP.PARAM...
 *   e.g.   calibrate examples/calibrate/model.yaml examples/calibrate/experiment.yaml \
 *                    skin.G block.C
 * Exit status 0 on success, 1 on any libvtm error (printed).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <vtm/vtm.h>

static int fail(vtm_ctx *ctx, const char *what)
{
    fprintf(stderr, "%s: %s\n", what, vtm_errmsg(ctx));
    return 1;
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: calibrate MODEL.yaml EXPERIMENT.yaml COMP.PARAM...\n");
        return 1;
    }
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *model = NULL;
    vtm_experiment *exp = NULL;
    vtm_calibrate_result *fit = NULL;
    vtm_sim *sim = NULL;
    int rc = 1;
    if (!ctx)
        return 1;
    if (vtm_model_load_file(ctx, argv[1], &model) != VTM_OK) {
        rc = fail(ctx, "model");
        goto done;
    }
    if (vtm_experiment_load_file(ctx, argv[2], NULL, &exp) != VTM_OK) {
        rc = fail(ctx, "experiment");
        goto done;
    }

    /* The fit: every parameter within its own domain (G > 0, C > 0); the options could
     * add bounds ("10..100 W/K"), held-out experiments, or force finite differences. */
    vtm_calibrate_options opts = {0};
    const char *const *params = (const char *const *)(argv + 3);
    if (vtm_calibrate(model, &exp, 1, params, argc - 3, &opts, &fit) != VTM_OK) {
        rc = fail(ctx, "calibrate");
        goto done;
    }
    vtm_calibrate_summary s;
    vtm_calibrate_summary_of(fit, &s);
    printf("%d iterations, %d runs, %s (%s); gradient: %s\n", s.iterations, s.runs,
           s.converged ? "converged" : "not converged", s.reason, s.gradient);
    for (int i = 0; i < vtm_calibrate_param_count(fit); i++) {
        vtm_calibrate_param p;
        vtm_calibrate_param_of(fit, i, &p);
        printf("%s,%.10g,%.4g,%s\n", p.name, p.value, p.std_error, p.unit);
    }
    printf("rmse before %.4g, after %.4g (s2 = %.3g)\n", s.rmse_before, s.rmse_after, s.s2);
    for (int k = 0; k < vtm_calibrate_weak_count(fit); k++)
        printf("cannot separate: %s\n", vtm_calibrate_weak_text(fit, k));

    /* The model with the fitted values, run on its own. */
    if (vtm_calibrate_apply(model, fit) != VTM_OK || vtm_sim_new(model, &sim) != VTM_OK ||
        vtm_sim_run(sim, vtm_model_stop(model)) != VTM_OK) {
        rc = fail(ctx, "fitted run");
        goto done;
    }
    int iT = vtm_sim_var_index(sim, "block.T");
    if (iT >= 0)
        printf("block.T at %g s: %.4f K\n", vtm_sim_time(sim), vtm_sim_var_value(sim, iT));
    rc = 0;
done:
    vtm_sim_free(sim);
    vtm_calibrate_free(fit);
    vtm_experiment_free(exp);
    vtm_model_free(model);
    vtm_ctx_free(ctx);
    return rc;
}
