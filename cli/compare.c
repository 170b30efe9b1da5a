/*
 * compare.c -- `vtm compare MODEL EXPERIMENT... [--data CSV] [--format json|text]
 *              [--out FILE.csv] [--plot FILE.svg|FILE.png] [--set NAME=VALUE]...
 *              [--plugin P]...`
 *
 * Runs the model once per experiment through the library (vtm_compare) and
 * prints the residual statistics per experiment and pooled: a table (text,
 * the default) or one JSON object (--format json). --out writes the series
 * (time, simulated, measured, residual), --plot draws them with gnuplot: one
 * panel per measured variable, simulated and measured against time, the
 * residual in a panel below. Exit status as `vtm run` (0, 1 usage, 2 model or
 * experiment, 3 solver, 4 internal); 1 also when gnuplot is missing for --plot
 * (after the statistics are printed).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "study.h"

const char vtm_cli_compare_help[] =
    "usage: vtm compare MODEL EXPERIMENT... [--data CSV] [--format json|text] [--out F.csv]\n"
    "                   [--plot F.svg|F.png] [--set NAME=VALUE]... [--plugin P]...\n"
    "  Run the model with each experiment (drive, initial, window) and compare every\n"
    "  measured variable: rmse, max_abs, mean (bias) in SI, pct_of_mean; per experiment\n"
    "  and pooled.\n"
    "  --data CSV           read the experiments' data from CSV instead of data.file\n"
    "  --format json|text   one JSON object on stdout, or a table (default)\n"
    "  --out F.csv          experiment, time, and per variable simulated, measured, residual\n"
    "  --plot F.svg|F.png   simulated and measured against time, residual below (gnuplot)\n"
    "  --set NAME=VALUE     a parameter for the runs, as for vtm run\n";

static void json_vars(FILE *f, const vtm_compare_result *r, int e)
{
    fputc('[', f);
    for (int v = 0; v < vtm_compare_var_count(r, e); v++) {
        vtm_compare_stats s;
        vtm_compare_stats_of(r, e, v, &s);
        fprintf(f, "%s{\"name\": ", v ? ", " : "");
        vtm_cli_jstr(f, vtm_compare_var_name(r, e, v));
        fputs(", \"unit\": ", f);
        vtm_cli_jstr(f, vtm_compare_var_unit(r, e, v));
        fputs(", \"data_unit\": ", f);
        vtm_cli_jstr(f, vtm_compare_var_data_unit(r, e, v));
        fprintf(f, ", \"n\": %ld, \"n_missing\": %ld, \"n_masked\": %ld, \"rmse\": ", s.n,
                s.n_missing, vtm_compare_var_masked(r, e, v));
        vtm_cli_jnum(f, s.rmse);
        fputs(", \"max_abs\": ", f);
        vtm_cli_jnum(f, s.max_abs);
        fputs(", \"mean\": ", f);
        vtm_cli_jnum(f, s.mean);
        fputs(", \"pct_of_mean\": ", f);
        vtm_cli_jnum(f, s.pct_of_mean);
        fputc('}', f);
    }
    fputc(']', f);
}

static void write_json(FILE *f, const vtm_compare_result *r)
{
    fputs("{\"experiments\": [", f);
    for (int e = 0; e < vtm_compare_experiment_count(r); e++) {
        fprintf(f, "%s{\"name\": ", e ? ",\n                 " : "");
        vtm_cli_jstr(f, vtm_compare_experiment_name(r, e));
        fputs(", \"variables\": ", f);
        json_vars(f, r, e);
        fputc('}', f);
    }
    fputs("],\n \"variables\": ", f);
    json_vars(f, r, -1);
    fputs("}\n", f);
}

/* The unit a difference is shown in and its scale (shown = SI / scale): the
 * written unit when it has no offset ("kW": / 1000), else the SI unit (degC
 * and degF columns: K). */
static const char *diff_unit(const vtm_compare_result *r, int e, int v, double *scale)
{
    const char *du = vtm_compare_var_data_unit(r, e, v), *si = vtm_compare_var_unit(r, e, v);
    double a = 1, b = 0;
    vtm_compare_var_data_conversion(r, e, v, &a, &b);
    *scale = 1;
    if (!du || !*du || b != 0)
        return si;
    *scale = a;
    return du;
}

static void table_rows(FILE *f, const vtm_compare_result *r, int e, const char *ename, int wn, int wv)
{
    for (int v = 0; v < vtm_compare_var_count(r, e); v++) {
        vtm_compare_stats s;
        double k;
        vtm_compare_stats_of(r, e, v, &s);
        const char *u = diff_unit(r, e, v, &k);
        fprintf(f, "%-*s  %-*s  %-6s %7ld %7ld %11.4g %11.4g %11.4g %11.4g\n", wn, ename, wv,
                vtm_compare_var_name(r, e, v), u, s.n, s.n_missing, s.rmse / k, s.max_abs / k,
                s.mean / k, s.pct_of_mean);
    }
}

static void write_table(FILE *f, const vtm_compare_result *r)
{
    int wn = (int)strlen("experiment"), wv = (int)strlen("variable");
    int ne = vtm_compare_experiment_count(r);
    for (int e = 0; e < ne; e++) {
        int l = (int)strlen(vtm_compare_experiment_name(r, e));
        wn = l > wn ? l : wn;
        for (int v = 0; v < vtm_compare_var_count(r, e); v++) {
            l = (int)strlen(vtm_compare_var_name(r, e, v));
            wv = l > wv ? l : wv;
        }
    }
    fprintf(f, "%-*s  %-*s  %-6s %7s %7s %11s %11s %11s %11s\n", wn, "experiment", wv, "variable",
            "unit", "n", "missing", "rmse", "max_abs", "mean", "% of mean");
    for (int e = 0; e < ne; e++)
        table_rows(f, r, e, vtm_compare_experiment_name(r, e), wn, wv);
    if (ne > 1)
        table_rows(f, r, -1, "(all)", wn, wv);
}

/* ---- plot through gnuplot ------------------------------------------------------- */

static int have_program(const char *name)
{
    const char *path = getenv("PATH");
    char buf[4096];
    if (!path)
        path = "/usr/bin:/bin";
    while (*path) {
        size_t n = strcspn(path, ":");
        snprintf(buf, sizeof buf, "%.*s/%s", (int)n, path, name);
        if (n && access(buf, X_OK) == 0)
            return 1;
        path += n + (path[n] == ':');
    }
    return 0;
}

/* gnuplot's single-quoted string: ' doubled */
static void gq(FILE *f, const char *s)
{
    fputc('\'', f);
    for (; *s; s++) {
        if (*s == '\'')
            fputc('\'', f);
        fputc(*s, f);
    }
    fputc('\'', f);
}

static int plot(const vtm_compare_result *r, const char *path)
{
    const char *dot = strrchr(path, '.');
    int png = dot && !strcmp(dot, ".png");
    if (!dot || (!png && strcmp(dot, ".svg"))) {
        fprintf(stderr, "vtm: --plot %s: the file must end in .svg or .png\n", path);
        return 1;
    }
    if (!have_program("gnuplot")) {
        fprintf(stderr, "vtm: --plot needs gnuplot, which is not installed (Debian: apt-get "
                        "install gnuplot-nox)\n");
        return 1;
    }
    int panels = 0, ne = vtm_compare_experiment_count(r);
    for (int e = 0; e < ne; e++)
        panels += vtm_compare_var_count(r, e);
    if (panels == 0)
        return 0;
    FILE *g = popen("gnuplot", "w");
    if (!g) {
        fprintf(stderr, "vtm: --plot: cannot start gnuplot: %s\n", strerror(errno));
        return 4;
    }
    int w = 900, h = 600 * panels; /* per variable: the values (2/3) and the residual */
    if (png)
        fprintf(g, "set terminal png noenhanced size %d,%d\n", w, h);
    else
        fprintf(g, "set terminal svg noenhanced size %d,%d dynamic background rgb 'white'\n", w, h);
    fputs("set output ", g);
    gq(g, path);
    fputs("\nset multiplot\nset grid\nset lmargin 12\n", g);
    for (int e = 0; e < ne; e++)
        for (int v = 0; v < vtm_compare_var_count(r, e); v++) {
            const double *t, *sim, *meas;
            int n = vtm_compare_series(r, e, v, &t, &sim, &meas);
            vtm_compare_stats s;
            vtm_compare_stats_of(r, e, v, &s);
            const char *name = vtm_compare_var_name(r, e, v), *si = vtm_compare_var_unit(r, e, v);
            const char *du = vtm_compare_var_data_unit(r, e, v);
            double a = 1, b = 0, dk;
            vtm_compare_var_data_conversion(r, e, v, &a, &b);
            const char *ru = diff_unit(r, e, v, &dk); /* residuals in ru: r / dk */
            const char *vu = du && *du ? du : si;     /* values as written: (si - b) / a */
            if (!(du && *du))
                a = 1, b = 0;
            char title[512];
            int k = 0; /* this panel's index */
            for (int e2 = 0; e2 < e; e2++)
                k += vtm_compare_var_count(r, e2);
            k += v;
            double hp = 1.0 / panels; /* a panel: values on top (2/3), residual below */
            fprintf(g, "set origin 0,%g\nset size 1,%g\n", 1.0 - (k + 2.0 / 3.0) * hp,
                    2.0 / 3.0 * hp);
            snprintf(title, sizeof title, "%s: %s, rmse %.4g %s", vtm_compare_experiment_name(r, e),
                     name, s.rmse / dk, ru);
            fputs("set key top left\nset title ", g);
            gq(g, title);
            fputs("\nset xlabel ''\nset ylabel ", g);
            snprintf(title, sizeof title, "%s [%s]", name, vu);
            gq(g, title);
            if (vtm_compare_experiment_steady(r, e))
                fputs("\nset offsets 0.5, 0.5, 0, 0\nset xtics 1", g);
            else
                fputs("\nset offsets 0, 0, 0, 0\nset xtics autofreq", g);
            if (vtm_compare_experiment_steady(r, e)) /* points, not a line through time */
                fputs("\nplot '-' using 1:2 with points pt 6 ps 1 title 'simulated', '-' using "
                      "1:2 with points pt 7 ps 0.6 title 'measured'\n", g);
            else
                fputs("\nplot '-' using 1:2 with lines lw 2 title 'simulated', '-' using 1:2 "
                      "with points pt 7 ps 0.3 title 'measured'\n", g);
            for (int i = 0; i < n; i++)
                fprintf(g, "%.10g %.10g\n", t[i], (sim[i] - b) / a);
            fputs("e\n", g);
            for (int i = 0; i < n; i++)
                if (!isnan(meas[i]))
                    fprintf(g, "%.10g %.10g\n", t[i], (meas[i] - b) / a);
            fprintf(g, "e\nset origin 0,%g\nset size 1,%g\n", 1.0 - (k + 1.0) * hp, hp / 3.0);
            fprintf(g, "set title ''\nset key top right\nset xlabel '%s'\nset ylabel ",
                    vtm_compare_experiment_steady(r, e) ? "operating point" : "time [s]");
            snprintf(title, sizeof title, "residual [%s]", ru);
            gq(g, title);
            fprintf(g, "\nplot '-' using 1:2 with %s title 'simulated - measured'\n",
                    vtm_compare_experiment_steady(r, e) ? "impulses lw 2" : "lines");
            for (int i = 0; i < n; i++)
                if (!isnan(meas[i]))
                    fprintf(g, "%.10g %.10g\n", t[i], (sim[i] - meas[i]) / dk);
            fputs("e\n", g);
        }
    fputs("unset multiplot\nset output\n", g);
    int rc = pclose(g);
    if (rc != 0) {
        fprintf(stderr, "vtm: --plot %s: gnuplot failed (status %d)\n", path, rc);
        return 4;
    }
    return 0;
}

int vtm_cli_compare(int argc, char **argv)
{
    const char *out = NULL, *plot_path = NULL;
    const vtm_cli_option opts[] = {
        {"--out", NULL, 1, 0, &out, NULL},
        {"--plot", NULL, 1, 0, &plot_path, NULL},
    };
    vtm_cli_study s;
    int rc;
    if (vtm_cli_study_args(&s, "compare", vtm_cli_compare_help, argc, argv, opts,
                           (int)(sizeof opts / sizeof *opts), &rc))
        return rc;
    if (plot_path) {
        const char *dot = strrchr(plot_path, '.');
        if (!dot || (strcmp(dot, ".svg") && strcmp(dot, ".png"))) {
            fprintf(stderr, "vtm: --plot %s: the file must end in .svg or .png\n", plot_path);
            return 1;
        }
    }
    vtm_compare_result *res = NULL;
    vtm_status st;
    /* outputs that would overwrite an input are refused before any run */
    if ((rc = vtm_cli_study_open(&s, NULL, 0)) ||
        (out && (rc = vtm_cli_study_output_check(&s, out, "--out"))) ||
        (plot_path && (rc = vtm_cli_study_output_check(&s, plot_path, "--plot"))))
        goto done;
    if ((st = vtm_compare(s.model, s.exps, s.nexp, &res))) {
        rc = vtm_cli_study_fail(&s, st);
        goto done;
    }
    if (s.json)
        write_json(stdout, res);
    else
        write_table(stdout, res);
    fflush(stdout);
    if (out && (st = vtm_compare_write_csv(s.model, res, out, s.inputs, s.ninputs))) {
        rc = vtm_cli_study_fail(&s, st);
        goto done;
    }
    if (plot_path)
        rc = plot(res, plot_path);
done:
    vtm_compare_free(res);
    vtm_cli_study_close(&s);
    return rc;
}
