/*
 * diagnose.c -- `vtm diagnose MODEL EXPERIMENT... [--data CSV] [--format json|text]
 *               [--apply OUT.yaml] [--threads N] [--gradient fd|sens] [--set NAME=VALUE]...
 *               [--plugin P]...`
 *
 * Looks for an effect the model lacks through the library (vtm_diagnose):
 * every effect kind of EXPERIMENT.md on every plausible target, fitted and
 * accepted only when the data support it. Prints the candidates best first
 * (accepted ones first) with the residual signatures of the model as it is:
 * a report (text, the default) or one JSON object (--format json). --apply
 * writes a model that includes MODEL and adds the accepted effects. Exit
 * status as `vtm run`; a diagnosis that accepts nothing is a success (0).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "study.h"

const char vtm_cli_diagnose_help[] =
    "usage: vtm diagnose MODEL EXPERIMENT... [--data CSV] [--format json|text]\n"
    "                    [--apply OUT.yaml] [--threads N] [--gradient fd|sens]\n"
    "                    [--set NAME=VALUE]... [--plugin P]...\n"
    "  Look for an effect the model lacks: every effect kind (input_lag, sensor_lag,\n"
    "  heat_loss, heat_gain, gc_scale, inlet_offset, thermostat_shift) on every plausible\n"
    "  target, its parameter fitted; accepted only when the data support it. Candidates\n"
    "  best first, with the residual's signatures.\n"
    "  --data CSV           read the experiments' data from CSV instead of data.file\n"
    "  --format json|text   one JSON object on stdout, or a report (default)\n"
    "  --apply OUT.yaml     write a model that includes MODEL and adds the accepted effects\n"
    "  --threads N          candidate fits in parallel (default: one per core)\n"
    "  --gradient fd|sens   a fit's slopes by finite differences of whole runs (default)\n"
    "                       or IDAS sensitivities where the parameter has them\n"
    "  --set NAME=VALUE     a parameter for the runs, as for vtm run (--apply writes it too)\n";

/* diagnose's numbers: 10 significant digits (fitted effects and correlations) */
static void jnum(FILE *f, double v) { vtm_cli_jnum_digits(f, v, 10); }

static void write_json(FILE *f, const vtm_diagnosis *d)
{
    fputs("{\"rmse_before\": ", f);
    jnum(f, vtm_diagnosis_rmse_before(d));
    fputs(", \"rmse_after\": ", f);
    jnum(f, vtm_diagnosis_rmse_after(d));
    fprintf(f, ", \"samples\": %d, \"threads\": %d, \"runs\": %ld,\n \"effects\": [",
            vtm_diagnosis_samples(d), vtm_diagnosis_threads(d), vtm_diagnosis_runs(d));
    for (int i = 0; i < vtm_diagnosis_count(d); i++) {
        vtm_diag_effect e;
        vtm_diagnosis_effect(d, i, &e);
        fprintf(f, "%s{\"kind\": ", i ? ",\n             " : "");
        vtm_cli_jstr(f, e.kind);
        fputs(", \"target\": ", f);
        vtm_cli_jstr(f, e.target);
        fputs(", \"params\": {", f);
        vtm_cli_jstr(f, e.param);
        fputs(": ", f);
        jnum(f, e.value);
        if (e.signal) {
            fputs(", \"signal\": ", f);
            vtm_cli_jstr(f, e.signal);
        }
        fputs("}, \"rmse_before\": ", f);
        jnum(f, e.rmse_before);
        fputs(", \"rmse_after\": ", f);
        jnum(f, e.rmse_after);
        fprintf(f, ", \"accepted\": %s", e.accepted ? "true" : "false");
        if (e.ambient) {
            fputs(", \"ambient\": ", f);
            vtm_cli_jstr(f, e.ambient);
        }
        fputs(", \"stderr\": {", f);
        vtm_cli_jstr(f, e.param);
        fputs(": ", f);
        jnum(f, e.stderr_value);
        fputs("}, \"evidence\": ", f);
        jnum(f, e.evidence);
        fputs(", \"threshold\": ", f);
        jnum(f, e.threshold);
        fputs(", \"n_eff\": ", f);
        jnum(f, e.n_eff);
        fprintf(f, ", \"round\": %d, \"runs\": %d, \"gradient\": \"%s\", \"model_param\": ",
                e.round, e.runs, e.sensitivities ? "sensitivity" : "finite_difference");
        vtm_cli_jstr(f, e.model_param);
        if (!e.fitted) {
            fputs(", \"error\": ", f);
            vtm_cli_jstr(f, e.why);
        }
        fputc('}', f);
    }
    fputs("],\n \"signatures\": [", f);
    for (int i = 0; i < vtm_diagnosis_signature_count(d); i++) {
        const vtm_diag_signature *g = vtm_diagnosis_signature(d, i);
        fprintf(f, "%s{\"experiment\": ", i ? ",\n                " : "");
        vtm_cli_jstr(f, g->experiment);
        fputs(", \"variable\": ", f);
        vtm_cli_jstr(f, g->variable);
        fputs(", \"signal\": ", f);
        vtm_cli_jstr(f, g->signal);
        fputs(", \"corr\": ", f);
        jnum(f, g->corr);
        fputs(", \"corr_derivative\": ", f);
        jnum(f, g->corr_deriv);
        fputs(", \"corr_delayed\": ", f);
        jnum(f, g->corr_lag);
        fputs(", \"delay\": ", f);
        jnum(f, g->best_lag);
        fputc('}', f);
    }
    fputs("],\n \"autocorrelation\": [", f);
    for (int i = 0; i < vtm_diagnosis_autocorr_count(d); i++) {
        const vtm_diag_autocorr *a = vtm_diagnosis_autocorr(d, i);
        fprintf(f, "%s{\"experiment\": ", i ? ", " : "");
        vtm_cli_jstr(f, a->experiment);
        fputs(", \"variable\": ", f);
        vtm_cli_jstr(f, a->variable);
        fputs(", \"lag\": ", f);
        jnum(f, a->lag);
        fputs(", \"value\": ", f);
        jnum(f, a->value);
        fputc('}', f);
    }
    fputs("],\n \"white_band\": ", f);
    jnum(f, vtm_diagnosis_white_band(d));
    fputs("}\n", f);
}

static void write_text(FILE *f, const vtm_diagnosis *d, const char *model, int nexp,
                       const char *apply)
{
    double band = vtm_diagnosis_white_band(d);
    fprintf(f, "vtm diagnose %s: %d experiment%s, %d samples; %d candidates fitted on %d "
               "thread%s (%ld runs)\n",
            model, nexp, nexp == 1 ? "" : "s", vtm_diagnosis_samples(d), vtm_diagnosis_count(d),
            vtm_diagnosis_threads(d), vtm_diagnosis_threads(d) == 1 ? "" : "s",
            vtm_diagnosis_runs(d));
    fprintf(f, "rmse of the model as it is: %.4g (SI)\n\n", vtm_diagnosis_rmse_before(d));
    fprintf(f, "Residual (simulated - measured) of the model as it is; white noise stays within "
               "+-%.3f:\n", band);
    int nac = vtm_diagnosis_autocorr_count(d);
    for (int i = 0; i < nac; i++) {
        const vtm_diag_autocorr *a = vtm_diagnosis_autocorr(d, i);
        const vtm_diag_autocorr *p = i ? vtm_diagnosis_autocorr(d, i - 1) : NULL;
        const vtm_diag_autocorr *q = i + 1 < nac ? vtm_diagnosis_autocorr(d, i + 1) : NULL;
        if (!p || strcmp(p->experiment, a->experiment) || strcmp(p->variable, a->variable))
            fprintf(f, "  %s %s autocorrelation at lag:", a->experiment, a->variable);
        fprintf(f, "  %g s %.3f", a->lag, a->value);
        if (!q || strcmp(q->experiment, a->experiment) || strcmp(q->variable, a->variable))
            fputc('\n', f);
    }
    if (vtm_diagnosis_signature_count(d)) {
        fprintf(f, "\n  %-24s %-14s %10s %10s %10s %10s\n", "series", "input", "corr", "d/dt",
                "delayed", "delay [s]");
        for (int i = 0; i < vtm_diagnosis_signature_count(d); i++) {
            const vtm_diag_signature *g = vtm_diagnosis_signature(d, i);
            char key[300];
            snprintf(key, sizeof key, "%s %s", g->experiment, g->variable);
            fprintf(f, "  %-24s %-14s %10.3f %10.3f %10.3f %10.4g%s\n", key, g->signal, g->corr,
                    g->corr_deriv, g->corr_lag, g->best_lag,
                    fabs(g->corr_lag) > band || fabs(g->corr) > band || fabs(g->corr_deriv) > band
                        ? "  *"
                        : "");
        }
        fputs("  (* beyond the white-noise band)\n", f);
    }
    fputs("\nCandidates, best first (accepted when the evidence n_eff ln(S0/S1) exceeds the "
          "threshold):\n", f);
    fprintf(f, "  %-3s %-8s %-16s %-22s %-34s %10s %10s %10s %9s %8s\n", "#", "accepted", "kind",
            "target", "parameter", "rmse", "after", "evidence", "threshold", "n_eff");
    for (int i = 0; i < vtm_diagnosis_count(d); i++) {
        vtm_diag_effect e;
        vtm_diagnosis_effect(d, i, &e);
        char tg[256], par[256];
        snprintf(tg, sizeof tg, "%s%s%s", e.target, e.signal ? " x " : e.ambient ? " -> " : "",
                 e.signal ? e.signal : e.ambient ? e.ambient : "");
        if (!e.fitted) {
            fprintf(f, "  %-3d %-8s %-16s %-22s not fitted: %s\n", i + 1, "no", e.kind, tg,
                    e.why ? e.why : "");
            continue;
        }
        snprintf(par, sizeof par, "%s = %.4g +- %.2g %s", e.param, e.value, e.stderr_value,
                 strcmp(e.param_unit, "*") ? e.param_unit : "");
        fprintf(f, "  %-3d %-8s %-16s %-22s %-34s %10.4g %10.4g %10.4g %9.3g %8.0f\n", i + 1,
                e.accepted ? "yes" : "no", e.kind, tg, par, e.rmse_before, e.rmse_after,
                e.evidence, e.threshold, e.n_eff);
    }
    int na = vtm_diagnosis_accepted(d);
    if (na)
        fprintf(f, "\nrmse with the %d accepted effect%s: %.4g (SI)%s%s%s\n", na, na == 1 ? "" : "s",
                vtm_diagnosis_rmse_after(d), apply ? "; written to " : "", apply ? apply : "",
                apply ? " (vtm compare it to see the error after)" : "");
    else
        fputs("\nNo effect is supported by the data: the residual is what noise and the "
              "model's other errors explain.\n", f);
}

int vtm_cli_diagnose(int argc, char **argv)
{
    const char *apply = NULL, *threads = NULL, *gradient = NULL;
    const vtm_cli_option opts[] = {
        {"--apply", NULL, 1, 0, &apply, NULL},
        {"--threads", NULL, 1, 0, &threads, NULL},
        {"--gradient", NULL, 1, 0, &gradient, NULL},
    };
    vtm_cli_study s;
    int rc;
    if (vtm_cli_study_args(&s, "diagnose", vtm_cli_diagnose_help, argc, argv, opts,
                           (int)(sizeof opts / sizeof *opts), &rc))
        return rc;
    vtm_diagnose_opts dopts = {0};
    if (gradient && strcmp(gradient, "fd") && strcmp(gradient, "sens")) {
        fprintf(stderr, "vtm: --gradient takes fd or sens, not %s\n", gradient);
        return 1;
    }
    dopts.sensitivities = gradient && !strcmp(gradient, "sens");
    if (threads) {
        char *end;
        long t = strtol(threads, &end, 10);
        if (*end || end == threads || t < 1 || t > 64) {
            fprintf(stderr, "vtm: --threads takes a number from 1 to 64, not %s\n", threads);
            return 1;
        }
        dopts.threads = (int)t;
    }
    if (apply) {
        size_t l = strlen(apply);
        if (l < 5 || (strcmp(apply + l - 5, ".yaml") && (l < 4 || strcmp(apply + l - 4, ".yml")))) {
            fprintf(stderr, "vtm: --apply %s: the model file must end in .yaml or .yml\n", apply);
            return 1;
        }
    }
    vtm_diagnosis *d = NULL;
    vtm_status st;
    /* --apply must not overwrite an input: refused before the work */
    if ((rc = vtm_cli_study_open(&s, NULL, 0)) ||
        (apply && (rc = vtm_cli_study_output_check(&s, apply, "--apply"))))
        goto done;
    if ((st = vtm_diagnose(s.model, s.exps, s.nexp, &dopts, &d)) ||
        (apply && (st = vtm_diagnosis_write_model(d, s.model, apply, s.inputs, s.ninputs)))) {
        rc = vtm_cli_study_fail(&s, st);
        goto done;
    }
    if (s.json)
        write_json(stdout, d);
    else
        write_text(stdout, d, s.files[0], s.nexp, apply);
    fflush(stdout);
done:
    vtm_diagnosis_free(d);
    vtm_cli_study_close(&s);
    return rc;
}
