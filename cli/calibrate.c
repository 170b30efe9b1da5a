/*
 * calibrate.c -- `vtm calibrate MODEL EXPERIMENT... --param COMP.PARAM[=LO..HI [UNIT]]...
 *                [--holdout EXPERIMENT]... [--format json|text] [--write FILE.yaml]
 *                [--data CSV] [--set NAME=VALUE]... [--plugin P]...
 *                [--gradient auto|sensitivity|fd] [--max-iter N] [--fd-step REL] [--quiet]`
 *
 * Fits the parameters through the library (vtm_calibrate) by weighted nonlinear least
 * squares over all the experiments at once and prints the estimates, standard errors,
 * correlations, the combinations the data cannot separate and the rmse before and after:
 * a table (default) or one JSON object (--format json, EXPERIMENT.md plus extras).
 * --holdout experiments are not fitted; their rmse before and after is reported.
 * --write FILE.yaml writes an includable parameter set. Exit status as `vtm run`: 0, 1
 * usage, 2 model, experiment or parameter error (an unknown parameter, one that is not a
 * number, bad bounds), 3 the solver failed at the start values or interrupted, 4 internal.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "study.h"

const char vtm_cli_calibrate_help[] =
    "usage: vtm calibrate MODEL EXPERIMENT... --param COMP.PARAM[=LO..HI [UNIT]]...\n"
    "                     [--holdout EXPERIMENT]... [--format json|text] [--write F.yaml]\n"
    "                     [--data CSV] [--set NAME=VALUE]... [--plugin P]...\n"
    "                     [--gradient auto|sensitivity|fd] [--max-iter N] [--fd-step REL]\n"
    "  Fit the named parameters (start: the model's values) by weighted least squares\n"
    "  over all experiments' measured rows, residual (simulated - measured) / sigma.\n"
    "  --param C.P[=LO..HI]  a parameter to fit, optionally within bounds (SI numbers or\n"
    "                       quantities: skin.G=10..100 W/K, block.T0=10..30 degC, k=0.1..);\n"
    "                       always within the parameter's own domain (G > 0 ...)\n"
    "  --holdout EXPERIMENT not fitted: its rmse before and after is reported\n"
    "  --format json|text   one JSON object on stdout, or a table (default)\n"
    "  --write F.yaml       a parameter set: a model that includes MODEL and sets the\n"
    "                       fitted values (vtm run F.yaml runs the fitted model)\n"
    "  --data CSV           read the (fitted) experiments' data from CSV instead\n"
    "  --set NAME=VALUE     a parameter for the runs (a start value), as for vtm run\n"
    "  --gradient G         auto (sensitivities where available, else finite differences\n"
    "                       of whole runs), sensitivity, or fd\n"
    "  --max-iter N         at most N iterations (default 100)\n"
    "  --fd-step REL        relative finite-difference step (default cbrt(rtol))\n"
    "  --quiet, -q          no progress lines on stderr\n";

static void write_json(FILE *f, const vtm_calibrate_result *r)
{
    vtm_calibrate_summary s;
    vtm_calibrate_summary_of(r, &s);
    int np = vtm_calibrate_param_count(r), ne = vtm_calibrate_experiment_count(r);
    fputs("{\"params\": [", f);
    for (int i = 0; i < np; i++) {
        vtm_calibrate_param p;
        vtm_calibrate_param_of(r, i, &p);
        fprintf(f, "%s{\"name\": ", i ? ",\n            " : "");
        vtm_cli_jstr(f, p.name);
        fputs(", \"value\": ", f);
        vtm_cli_jnum(f, p.value);
        fputs(", \"stderr\": ", f);
        vtm_cli_jnum(f, p.std_error);
        fputs(", \"unit\": ", f);
        vtm_cli_jstr(f, p.unit);
        fputs(", \"start\": ", f);
        vtm_cli_jnum(f, p.start);
        fputs(", \"stderr_sigma\": ", f);
        vtm_cli_jnum(f, p.std_error_sigma);
        fputs(", \"lower\": ", f);
        vtm_cli_jnum(f, p.lower);
        fputs(", \"upper\": ", f);
        vtm_cli_jnum(f, p.upper);
        fprintf(f, ", \"at_bound\": %s, \"identifiable\": %s, \"gradient\": \"%s\"}",
                p.at_bound < 0 ? "\"lower\"" : p.at_bound > 0 ? "\"upper\"" : "null",
                p.identifiable ? "true" : "false",
                p.sensitivity ? "sensitivity" : "finite_difference");
    }
    fputs("],\n \"rmse_before\": ", f);
    vtm_cli_jnum(f, s.rmse_before);
    fputs(", \"rmse_after\": ", f);
    vtm_cli_jnum(f, s.rmse_after);
    fputs(",\n \"holdout\": [", f);
    int first = 1;
    for (int e = 0; e < ne; e++) {
        if (!vtm_calibrate_experiment_holdout(r, e))
            continue;
        double b, a;
        vtm_calibrate_experiment_rmse(r, e, &b, &a);
        fprintf(f, "%s{\"name\": ", first ? "" : ", ");
        vtm_cli_jstr(f, vtm_calibrate_experiment_name(r, e));
        fputs(", \"rmse_before\": ", f);
        vtm_cli_jnum(f, b);
        fputs(", \"rmse_after\": ", f);
        vtm_cli_jnum(f, a);
        fputc('}', f);
        first = 0;
    }
    fputs("],\n \"experiments\": [", f);
    for (int e = 0; e < ne; e++) {
        double b, a;
        vtm_calibrate_experiment_rmse(r, e, &b, &a);
        fprintf(f, "%s{\"name\": ", e ? ", " : "");
        vtm_cli_jstr(f, vtm_calibrate_experiment_name(r, e));
        fprintf(f, ", \"holdout\": %s, \"rmse_before\": ",
                vtm_calibrate_experiment_holdout(r, e) ? "true" : "false");
        vtm_cli_jnum(f, b);
        fputs(", \"rmse_after\": ", f);
        vtm_cli_jnum(f, a);
        fputc('}', f);
    }
    fputs("],\n \"correlation\": [", f);
    for (int i = 0; i < np; i++) {
        fputs(i ? ", [" : "[", f);
        for (int j = 0; j < np; j++) {
            if (j)
                fputs(", ", f);
            vtm_cli_jnum(f, vtm_calibrate_correlation(r, i, j));
        }
        fputc(']', f);
    }
    fputs("],\n \"unidentifiable\": [", f);
    for (int k = 0; k < vtm_calibrate_weak_count(r); k++) {
        fprintf(f, "%s{\"params\": [", k ? ", " : "");
        int n = 0;
        for (int i = 0; i < np; i++)
            if (vtm_calibrate_weak_coef(r, k, i) != 0) {
                vtm_calibrate_param p;
                vtm_calibrate_param_of(r, i, &p);
                fputs(n++ ? ", " : "", f);
                vtm_cli_jstr(f, p.name);
            }
        fputs("], \"direction\": {", f);
        n = 0;
        for (int i = 0; i < np; i++) {
            double c = vtm_calibrate_weak_coef(r, k, i);
            if (c == 0)
                continue;
            vtm_calibrate_param p;
            vtm_calibrate_param_of(r, i, &p);
            fputs(n++ ? ", " : "", f);
            vtm_cli_jstr(f, p.name);
            fputs(": ", f);
            vtm_cli_jnum(f, c);
        }
        fputs("}, \"text\": ", f);
        vtm_cli_jstr(f, vtm_calibrate_weak_text(r, k));
        fputc('}', f);
    }
    fprintf(f, "],\n \"iterations\": %d, \"runs\": %d, \"converged\": %s, \"reason\": ",
            s.iterations, s.runs, s.converged ? "true" : "false");
    vtm_cli_jstr(f, s.reason);
    fputs(", \"gradient\": ", f);
    vtm_cli_jstr(f, s.gradient);
    fputs(", \"fd_step\": ", f);
    vtm_cli_jnum(f, s.fd_step);
    fprintf(f, ",\n \"n_residuals\": %ld, \"cost_before\": ", s.n_residuals);
    vtm_cli_jnum(f, s.cost_before);
    fputs(", \"cost_after\": ", f);
    vtm_cli_jnum(f, s.cost_after);
    fputs(", \"s2\": ", f);
    vtm_cli_jnum(f, s.s2);
    fputs(", \"condition\": ", f);
    vtm_cli_jnum(f, s.condition);
    fputs("}\n", f);
}

static void num(FILE *f, int w, double v)
{
    if (isnan(v))
        fprintf(f, " %*s", w, "-");
    else
        fprintf(f, " %*.*g", w, w > 12 ? 10 : 6, v);
}

static void write_table(FILE *f, const vtm_calibrate_result *r)
{
    vtm_calibrate_summary s;
    vtm_calibrate_summary_of(r, &s);
    int np = vtm_calibrate_param_count(r), ne = vtm_calibrate_experiment_count(r);
    int nfit = 0;
    for (int e = 0; e < ne; e++)
        nfit += !vtm_calibrate_experiment_holdout(r, e);
    fprintf(f, "fitted %d parameter%s to %ld samples of %d experiment%s: %s after %d "
               "iteration%s, %d runs; gradient: %s\n",
            np, np == 1 ? "" : "s", s.n_residuals, nfit, nfit == 1 ? "" : "s",
            s.converged ? "converged" : "NOT converged", s.iterations,
            s.iterations == 1 ? "" : "s", s.runs,
            !strcmp(s.gradient, "sensitivity") ? "IDAS sensitivities"
            : !strcmp(s.gradient, "mixed") ? "sensitivities and finite differences"
                                           : "finite differences of whole runs");
    fprintf(f, "  (%s)\n\n", s.reason);
    int wn = (int)strlen("parameter");
    for (int i = 0; i < np; i++) {
        vtm_calibrate_param p;
        vtm_calibrate_param_of(r, i, &p);
        int l = (int)strlen(p.name);
        wn = l > wn ? l : wn;
    }
    fprintf(f, "%-*s %14s %18s %12s %8s  %s\n", wn, "parameter", "start", "fitted", "std. error",
            "rel.", "unit");
    for (int i = 0; i < np; i++) {
        vtm_calibrate_param p;
        vtm_calibrate_param_of(r, i, &p);
        fprintf(f, "%-*s", wn, p.name);
        num(f, 14, p.start);
        num(f, 18, p.value);
        if (isinf(p.std_error))
            fprintf(f, " %12s", "undetermined");
        else if (p.at_bound)
            fprintf(f, " %12s", "at bound");
        else
            num(f, 12, p.std_error);
        if (isfinite(p.std_error) && p.value != 0)
            fprintf(f, " %7.2g%%", 100 * p.std_error / fabs(p.value));
        else
            fprintf(f, " %8s", "");
        fprintf(f, "  %s%s\n", strcmp(p.unit, "1") ? p.unit : "", p.at_bound < 0 ? "  (on its lower bound)"
                : p.at_bound > 0 ? "  (on its upper bound)" : "");
    }
    if (np > 1) {
        fprintf(f, "\ncorrelation of the estimates\n%-*s", wn, "");
        for (int j = 0; j < np; j++)
            fprintf(f, " %7d", j + 1);
        fputc('\n', f);
        for (int i = 0; i < np; i++) {
            vtm_calibrate_param p;
            vtm_calibrate_param_of(r, i, &p);
            fprintf(f, "%-*s", wn, p.name);
            for (int j = 0; j <= i; j++) {
                double c = vtm_calibrate_correlation(r, i, j);
                if (isnan(c))
                    fprintf(f, " %7s", "-");
                else
                    fprintf(f, " %7.3f", c);
            }
            fprintf(f, "   (%d)\n", i + 1);
        }
    }
    fprintf(f, "\n%-20s %9s %14s %14s\n", "experiment", "role", "rmse before", "rmse after");
    for (int e = 0; e < ne; e++) {
        double b, a;
        vtm_calibrate_experiment_rmse(r, e, &b, &a);
        fprintf(f, "%-20s %9s", vtm_calibrate_experiment_name(r, e),
                vtm_calibrate_experiment_holdout(r, e) ? "holdout" : "fitted");
        num(f, 14, b);
        num(f, 14, a);
        fputc('\n', f);
    }
    fprintf(f, "%-20s %9s", "(all fitted)", "");
    num(f, 14, s.rmse_before);
    num(f, 14, s.rmse_after);
    fprintf(f, "\n  rmse: weighted by 1/sigma^2, pooled over the measured variables, in SI (K for "
               "temperatures)\n");
    fprintf(f, "  s^2 = %.4g (sum of squared weighted residuals per degree of freedom: about 1 "
               "when the model fits within the sigmas);\n  std. error = sqrt(s^2 (J^T J)^-1); "
               "condition of the scaled Jacobian %.3g\n", s.s2, s.condition);
    int nw = vtm_calibrate_weak_count(r);
    if (nw) {
        fprintf(f, "\nthe data cannot separate:\n");
        for (int k = 0; k < nw; k++)
            fprintf(f, "  %s\n", vtm_calibrate_weak_text(r, k));
    }
}

typedef struct progress_state {
    int on;
} progress_state;

static int progress(void *user, int iter, const double *values, double rmse)
{
    progress_state *ps = user;
    (void)values;
    if (ps->on)
        fprintf(stderr, "vtm calibrate: iteration %d, rmse %.6g\n", iter, rmse);
    return 0;
}

int vtm_cli_calibrate(int argc, char **argv)
{
    enum { MAXP = 256 };
    const char *params[MAXP], *holds[MAXP], *bounds[MAXP];
    char *pnames[MAXP];
    const char *write = NULL, *gradient = NULL, *max_iter = NULL, *fd_step = NULL, *quiet = NULL;
    int nparams = 0, nholds = 0;
    const vtm_cli_option opts[] = {
        {"--param", NULL, 1, MAXP, params, &nparams},
        {"--holdout", NULL, 1, MAXP, holds, &nholds},
        {"--write", NULL, 1, 0, &write, NULL},
        {"--gradient", NULL, 1, 0, &gradient, NULL},
        {"--max-iter", NULL, 1, 0, &max_iter, NULL},
        {"--fd-step", NULL, 1, 0, &fd_step, NULL},
        {"--quiet", "-q", 0, 0, &quiet, NULL},
    };
    vtm_cli_study s;
    int rc;
    if (vtm_cli_study_args(&s, "calibrate", vtm_cli_calibrate_help, argc, argv, opts,
                           (int)(sizeof opts / sizeof *opts), &rc))
        return rc;
    if (nparams < 1) {
        fprintf(stderr, "vtm: calibrate needs at least one --param COMP.PARAM to fit\n%s",
                vtm_cli_calibrate_help);
        return 1;
    }
    vtm_calibrate_options copts = {0};
    if (gradient) {
        if (!strcmp(gradient, "auto"))
            copts.gradient = VTM_GRADIENT_AUTO;
        else if (!strcmp(gradient, "sensitivity") || !strcmp(gradient, "sens"))
            copts.gradient = VTM_GRADIENT_SENS;
        else if (!strcmp(gradient, "fd") || !strcmp(gradient, "finite_difference"))
            copts.gradient = VTM_GRADIENT_FD;
        else {
            fprintf(stderr, "vtm: --gradient takes auto, sensitivity or fd, not %s\n", gradient);
            return 1;
        }
    }
    if (max_iter) {
        char *end;
        long n = strtol(max_iter, &end, 10);
        if (*end || end == max_iter || n < 1 || n > 100000) {
            fprintf(stderr, "vtm: --max-iter takes a whole number from 1 to 100000, not %s\n",
                    max_iter);
            return 1;
        }
        copts.max_iterations = (int)n;
    }
    if (fd_step) {
        char *end;
        double h = strtod(fd_step, &end);
        if (*end || end == fd_step || !(h > 0 && h < 0.5)) {
            fprintf(stderr, "vtm: --fd-step takes a relative step in (0, 0.5), not %s\n", fd_step);
            return 1;
        }
        copts.fd_step = h;
    }
    for (int i = 0; i < nparams; i++) {
        const char *eq = strchr(params[i], '=');
        size_t n = eq ? (size_t)(eq - params[i]) : strlen(params[i]);
        pnames[i] = malloc(n + 1);
        if (!pnames[i]) {
            for (int k = 0; k < i; k++)
                free(pnames[k]);
            fprintf(stderr, "vtm: out of memory\n");
            return 4;
        }
        memcpy(pnames[i], params[i], n);
        pnames[i][n] = 0;
        bounds[i] = eq ? eq + 1 : NULL;
    }

    vtm_calibrate_result *res = NULL;
    vtm_status st;
    /* --write onto an input is refused before the fit, not after it */
    if ((rc = vtm_cli_study_open(&s, holds, nholds)) ||
        (write && (rc = vtm_cli_study_output_check(&s, write, "--write"))))
        goto done;
    progress_state ps = {!quiet && !s.json && isatty(STDERR_FILENO)};
    copts.bounds = bounds;
    copts.holdout = s.exps + s.nexp;
    copts.nholdout = nholds;
    copts.progress = progress;
    copts.progress_user = &ps;
    if ((st = vtm_calibrate(s.model, s.exps, s.nexp, (const char *const *)pnames, nparams, &copts,
                            &res))) {
        rc = vtm_cli_study_fail(&s, st);
        goto done;
    }
    if (s.json)
        write_json(stdout, res);
    else
        write_table(stdout, res);
    fflush(stdout);
    if (write) {
        if ((st = vtm_calibrate_write(s.model, res, write, s.inputs, s.ninputs))) {
            rc = vtm_cli_study_fail(&s, st);
            goto done;
        }
        if (!quiet && !s.json)
            printf("\nwrote %s (vtm run %s runs the fitted model)\n", write, write);
    }
    {
        vtm_calibrate_summary sum;
        vtm_calibrate_summary_of(res, &sum);
        if (!sum.converged)
            fprintf(stderr, "vtm: warning: the fit did not converge (%s)\n", sum.reason);
    }
done:
    vtm_calibrate_free(res);
    vtm_cli_study_close(&s);
    for (int k = 0; k < nparams; k++)
        free(pnames[k]);
    return rc;
}
