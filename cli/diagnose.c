/*
 * diagnose.c -- `vtm diagnose MODEL EXPERIMENT... [--data CSV] [--format json|text]
 *               [--apply OUT.yaml] [--threads N] [--plugin P]...`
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

#include "vtm/vtm.h"

const char vtm_cli_diagnose_help[] =
    "usage: vtm diagnose MODEL EXPERIMENT... [--data CSV] [--format json|text]\n"
    "                    [--apply OUT.yaml] [--threads N] [--gradient fd|sens] [--plugin P]...\n"
    "  Look for an effect the model lacks: every effect kind (input_lag, sensor_lag,\n"
    "  heat_loss, heat_gain, gc_scale, inlet_offset, thermostat_shift) on every plausible\n"
    "  target, its parameter fitted; accepted only when the data support it. Candidates\n"
    "  best first, with the residual's signatures.\n"
    "  --data CSV           read the experiments' data from CSV instead of data.file\n"
    "  --format json|text   one JSON object on stdout, or a report (default)\n"
    "  --apply OUT.yaml     write a model that includes MODEL and adds the accepted effects\n"
    "  --threads N          candidate fits in parallel (default: one per core)\n"
    "  --gradient fd|sens   a fit's slopes by finite differences of whole runs (default)\n"
    "                       or IDAS sensitivities where the parameter has them\n";

static int exit_of(vtm_status st)
{
    switch (st) {
    case VTM_OK: return 0;
    case VTM_ESOLVER: case VTM_EINTERRUPTED: return 3;
    case VTM_ENOMEM: case VTM_EINTERNAL: return 4;
    case VTM_EINVAL: return 1;
    default: return 2;
    }
}

static void jnum(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, "%.10g", v);
    else
        fputs("null", f);
}

static void jstr(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)(s ? s : ""); *p; p++) {
        if (*p == '"' || *p == '\\')
            fprintf(f, "\\%c", *p);
        else if (*p < 0x20)
            fprintf(f, "\\u%04x", *p);
        else
            fputc(*p, f);
    }
    fputc('"', f);
}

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
        jstr(f, e.kind);
        fputs(", \"target\": ", f);
        jstr(f, e.target);
        fputs(", \"params\": {", f);
        jstr(f, e.param);
        fputs(": ", f);
        jnum(f, e.value);
        if (e.signal) {
            fputs(", \"signal\": ", f);
            jstr(f, e.signal);
        }
        fputs("}, \"rmse_before\": ", f);
        jnum(f, e.rmse_before);
        fputs(", \"rmse_after\": ", f);
        jnum(f, e.rmse_after);
        fprintf(f, ", \"accepted\": %s", e.accepted ? "true" : "false");
        if (e.ambient) {
            fputs(", \"ambient\": ", f);
            jstr(f, e.ambient);
        }
        fputs(", \"stderr\": {", f);
        jstr(f, e.param);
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
        jstr(f, e.model_param);
        if (!e.fitted) {
            fputs(", \"error\": ", f);
            jstr(f, e.why);
        }
        fputc('}', f);
    }
    fputs("],\n \"signatures\": [", f);
    for (int i = 0; i < vtm_diagnosis_signature_count(d); i++) {
        const vtm_diag_signature *g = vtm_diagnosis_signature(d, i);
        fprintf(f, "%s{\"experiment\": ", i ? ",\n                " : "");
        jstr(f, g->experiment);
        fputs(", \"variable\": ", f);
        jstr(f, g->variable);
        fputs(", \"signal\": ", f);
        jstr(f, g->signal);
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
        jstr(f, a->experiment);
        fputs(", \"variable\": ", f);
        jstr(f, a->variable);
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

int vtm_cli_diagnose(int argc, char **argv);
int vtm_cli_diagnose(int argc, char **argv)
{
    const char *files[256], *plugins[64];
    const char *data = NULL, *format = NULL, *apply = NULL, *threads = NULL, *gradient = NULL;
    int nfiles = 0, nplugins = 0;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            printf("%s", vtm_cli_diagnose_help);
            return 0;
        }
        int takes = !strcmp(a, "--data") || !strcmp(a, "--format") || !strcmp(a, "--apply") ||
                    !strcmp(a, "--threads") || !strcmp(a, "--plugin") || !strcmp(a, "--gradient");
        if (takes) {
            if (!v) {
                fprintf(stderr, "vtm: %s needs a value\n%s", a, vtm_cli_diagnose_help);
                return 1;
            }
            i++;
            if (!strcmp(a, "--plugin") && nplugins >= 64) {
                fprintf(stderr, "vtm: too many %s\n", a);
                return 1;
            }
            if (!strcmp(a, "--data"))
                data = v;
            else if (!strcmp(a, "--format"))
                format = v;
            else if (!strcmp(a, "--apply"))
                apply = v;
            else if (!strcmp(a, "--threads"))
                threads = v;
            else if (!strcmp(a, "--gradient"))
                gradient = v;
            else
                plugins[nplugins++] = v;
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "vtm: %s is not an option of vtm diagnose\n%s", a,
                    vtm_cli_diagnose_help);
            return 1;
        } else if (nfiles >= 256) {
            fprintf(stderr, "vtm: too many experiments (at most 255)\n");
            return 1;
        } else {
            files[nfiles++] = a;
        }
    }
    if (nfiles < 2) {
        fprintf(stderr, "vtm: diagnose needs a model and at least one experiment\n%s",
                vtm_cli_diagnose_help);
        return 1;
    }
    if (format && strcmp(format, "json") && strcmp(format, "text")) {
        fprintf(stderr, "vtm: --format takes json or text, not %s\n", format);
        return 1;
    }
    int json = format && !strcmp(format, "json");
    vtm_diagnose_opts opts = {0};
    if (gradient && strcmp(gradient, "fd") && strcmp(gradient, "sens")) {
        fprintf(stderr, "vtm: --gradient takes fd or sens, not %s\n", gradient);
        return 1;
    }
    opts.sensitivities = gradient && !strcmp(gradient, "sens");
    if (threads) {
        char *end;
        long t = strtol(threads, &end, 10);
        if (*end || end == threads || t < 1 || t > 64) {
            fprintf(stderr, "vtm: --threads takes a number from 1 to 64, not %s\n", threads);
            return 1;
        }
        opts.threads = (int)t;
    }
    if (apply) {
        size_t l = strlen(apply);
        if (l < 5 || (strcmp(apply + l - 5, ".yaml") && (l < 4 || strcmp(apply + l - 4, ".yml")))) {
            fprintf(stderr, "vtm: --apply %s: the model file must end in .yaml or .yml\n", apply);
            return 1;
        }
    }
    vtm_ctx *ctx = vtm_ctx_new();
    if (!ctx) {
        fprintf(stderr, "vtm: out of memory\n");
        return 4;
    }
    vtm_model *m = NULL;
    vtm_experiment **exps = calloc((size_t)nfiles, sizeof *exps);
    vtm_diagnosis *d = NULL;
    vtm_status st = exps ? VTM_OK : VTM_ENOMEM;
    int rc = 0;
    for (int i = 0; !st && i < nplugins; i++)
        st = vtm_plugin_load(ctx, plugins[i]);
    if (!st)
        st = vtm_model_load_file(ctx, files[0], &m);
    for (int i = 1; !st && i < nfiles; i++)
        st = vtm_experiment_load_file(ctx, files[i], data, &exps[i - 1]);
    /* --apply must not overwrite an input: refused before the work */
    const char *inputs[514];
    int nin = 0;
    for (int i = 1; !st && i < nfiles; i++) {
        inputs[nin++] = files[i];
        inputs[nin++] = vtm_experiment_data_file(exps[i - 1]);
    }
    if (!st)
        st = vtm_diagnose(m, exps, nfiles - 1, &opts, &d);
    if (st) {
        fprintf(stderr, "%s\n", st == VTM_ENOMEM && !exps ? "vtm: out of memory" : vtm_errmsg(ctx));
        rc = exit_of(st);
        goto done;
    }
    if (apply && (st = vtm_diagnosis_write_model(d, m, apply, inputs, nin))) {
        fprintf(stderr, "%s\n", vtm_errmsg(ctx));
        rc = exit_of(st);
        goto done;
    }
    if (json)
        write_json(stdout, d);
    else
        write_text(stdout, d, files[0], nfiles - 1, apply);
    fflush(stdout);
done:
    vtm_diagnosis_free(d);
    for (int i = 0; exps && i < nfiles - 1; i++)
        vtm_experiment_free(exps[i]);
    free(exps);
    vtm_model_free(m);
    vtm_ctx_free(ctx);
    return rc;
}
