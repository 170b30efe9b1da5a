/*
 * output.c -- stage 5: traces and energy balance as CSV, and `vtm run`.
 *
 * Traces: header "time [s],NAME [UNIT],...", one row per output instant,
 * values interpolated from the integrator's dense output, converted from SI
 * to the unit asked for. Rows are flushed as they are written so a failing
 * or interrupted run keeps them. Energy: "component,kind,energy [J],energy
 * [kWh]" and a last row "balance,residual"; a run that did not reach its
 * stop time is marked "# partial" with the time reached.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "internal.h"

typedef struct trace_col {
    int var;
    double a, b; /* out = si * a + b */
    char *head;
} trace_col;

vtm_status vtm__resolve_outputs(vtm_sim *s)
{
    vtm_model *m = s->model;
    char msg[512];
    for (int i = 0; i < m->ntrace_vars; i++) {
        vtm__trace_var *tv = &m->trace_vars[i];
        int vi = vtm__var_find(s, tv->name);
        if (vi < 0) {
            const char *dot = strchr(tv->name, '.');
            char head[256] = "";
            if (dot && (size_t)(dot - tv->name) < sizeof head) {
                memcpy(head, tv->name, (size_t)(dot - tv->name));
                head[dot - tv->name] = 0;
            }
            int ci = vtm__model_comp(m, head);
            if (ci < 0) {
                const char **names = vtm__alloc(sizeof *names * (size_t)(m->ncomps + 1));
                for (int k = 0; names && k < m->ncomps; k++)
                    names[k] = m->comps[k].name;
                const char *near = names ? vtm__nearest(head, names, m->ncomps) : NULL;
                vtm_status st = vtm__fail(s->ctx, VTM_EMODEL, &tv->mark,
                                          "trace variable %s: no component '%s'%s%s%s", tv->name,
                                          head, near ? " (did you mean '" : "", near ? near : "",
                                          near ? "'?)" : "");
                free(names);
                return st;
            }
            const vtm_comp *c = &s->comps[ci];
            const char *vn[128];
            int nv = 0;
            for (int k = 0; c->type->vars[k].name && nv < 128; k++)
                vn[nv++] = c->type->vars[k].name;
            const char *near = vtm__nearest(dot ? dot + 1 : "", vn, nv);
            return vtm__fail(s->ctx, VTM_EMODEL, &tv->mark,
                             "trace variable %s: %s (%s) has no variable '%s'%s%s%s", tv->name,
                             head, c->type->name, dot ? dot + 1 : "", near ? " (did you mean '" : "",
                             near ? near : "", near ? "'?)" : "");
        }
        if (tv->unit) {
            double a, b;
            if (vtm__unit_converter(s->ctx, s->vars[vi].unit, tv->unit, &a, &b, msg, sizeof msg))
                return vtm__fail(s->ctx, VTM_EMODEL, &tv->mark, "trace variable %s [%s]: %s",
                                 tv->name, s->vars[vi].unit, msg);
        }
    }
    return VTM_OK;
}

typedef struct writer {
    FILE *f;
    trace_col *cols;
    int ncols;
    vtm_sim *sim;
    /* progress */
    int progress;
    double wall0, last_shown, t0, t1;
    double last_t;     /* time of the last row written */
    double last_flush; /* wall time of the last flush */
} writer;

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void show_progress(writer *w, double t, int final)
{
    if (!w->progress)
        return;
    double wall = now_seconds() - w->wall0;
    if (!final && (wall < 1.0 || wall - w->last_shown < 0.2))
        return;
    w->last_shown = wall;
    double frac = w->t1 > w->t0 ? (t - w->t0) / (w->t1 - w->t0) : 1;
    fprintf(stderr, "\r  t = %.6g of %.6g s (%3.0f%%), %.3g x real time   %s", t, w->t1,
            100 * frac, wall > 0 ? (t - w->t0) / wall : 0, final ? "\n" : "");
    fflush(stderr);
}

static int write_row(void *user, double t, const double *v, int n)
{
    writer *w = user;
    w->last_t = t;
    if (w->f) {
        fprintf(w->f, "%.10g", t);
        for (int i = 0; i < n; i++)
            fprintf(w->f, ",%.10g", v[i] * w->cols[i].a + w->cols[i].b);
        fputc('\n', w->f);
        /* a failure or SIGINT closes the file properly; flushing now and then
         * also keeps the rows if the process is killed outright */
        double now = now_seconds();
        if (now - w->last_flush > 0.5) {
            fflush(w->f);
            w->last_flush = now;
        }
    }
    show_progress(w, t, 0);
    return 0;
}

vtm_status vtm__write_energy(vtm_sim *s, const char *path, int partial)
{
    const char **comp, **kind;
    double *j;
    int n = vtm__energy_rows(s, &comp, &kind, &j);
    if (n < 0)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    FILE *f = fopen(path, "w");
    if (!f) {
        free(comp);
        free(kind);
        free(j);
        return vtm__fail(s->ctx, VTM_EIO, NULL, "%s: cannot write the energy balance", path);
    }
    if (partial)
        fprintf(f, "# partial: the run stopped at t = %.10g s before its stop time %.10g s\n",
                s->t, s->model->stop);
    fprintf(f, "component,kind,energy [J],energy [kWh]\n");
    for (int i = 0; i < n; i++)
        fprintf(f, "%s,%s,%.10g,%.10g\n", comp[i], kind[i], j[i], j[i] / 3.6e6);
    int bad = fclose(f) != 0;
    free(comp);
    free(kind);
    free(j);
    return bad ? vtm__fail(s->ctx, VTM_EIO, NULL, "%s: write failed", path) : VTM_OK;
}

/* The energy residual and the largest term, for the summary. */
static void balance_numbers(vtm_sim *s, double *res, double *big)
{
    const char **comp, **kind;
    double *j;
    int n = vtm__energy_rows(s, &comp, &kind, &j);
    *res = NAN;
    *big = 0;
    if (n < 0)
        return;
    for (int i = 0; i < n - 1; i++)
        if (fabs(j[i]) > *big)
            *big = fabs(j[i]);
    *res = j[n - 1];
    free(comp);
    free(kind);
    free(j);
}

static vtm_sim *volatile running_sim;

void vtm__interrupt_running(void)
{
    vtm_sim *s = running_sim;
    if (s)
        s->interrupt = 1;
}

vtm_status vtm_model_run(vtm_model *m, const char *out, const char *energy, int progress,
                         vtm_stats *stats, double *wall_seconds, double *energy_residual,
                         double *energy_largest)
{
    if (!m)
        return VTM_EINVAL;
    vtm_ctx *ctx = m->ctx;
    vtm__clear_error(ctx);
    double wall0 = now_seconds();
    vtm_sim *s = NULL;
    writer w = {0};
    vtm_status st = vtm__build(m, &s);
    if (st) {
        vtm__sim_destroy(s);
        return st;
    }
    const char *trace_path = out ? out : m->trace_file;
    const char *energy_path = energy ? energy : m->energy_file;
    /* columns; --out without a traces section traces every variable */
    int all = m->trace_all || m->trace_interval <= 0;
    int nc = all ? s->nvars : m->ntrace_vars;
    w.cols = vtm__alloc(sizeof *w.cols * (size_t)(nc ? nc : 1));
    int *vars = vtm__alloc(sizeof(int) * (size_t)(nc ? nc : 1));
    if (!w.cols || !vars) {
        st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
        goto done;
    }
    w.ncols = nc;
    for (int i = 0; i < nc; i++) {
        trace_col *c = &w.cols[i];
        const vtm__trace_var *tv = all ? NULL : &m->trace_vars[i];
        c->var = tv ? vtm__var_find(s, tv->name) : i;
        c->a = 1;
        c->b = 0;
        const char *unit = s->vars[c->var].unit;
        char msg[256];
        if (tv && tv->unit) {
            vtm__unit_converter(ctx, unit, tv->unit, &c->a, &c->b, msg, sizeof msg);
            unit = tv->unit;
        }
        c->head = vtm__strfmt("%s [%s]", s->vars[c->var].name, unit);
        vars[i] = c->var;
    }
    if (trace_path && (m->trace_interval > 0 || out)) {
        w.f = fopen(trace_path, "w");
        if (!w.f) {
            st = vtm__fail(ctx, VTM_EIO, NULL, "%s: cannot write the traces", trace_path);
            goto done;
        }
        fprintf(w.f, "time [s]");
        for (int i = 0; i < nc; i++)
            fprintf(w.f, ",%s", w.cols[i].head);
        fputc('\n', w.f);
    }
    w.sim = s;
    w.progress = progress;
    w.wall0 = wall0;
    w.t0 = m->start;
    w.t1 = m->stop;
    w.last_t = -INFINITY;
    double interval = m->trace_interval > 0 ? m->trace_interval : (m->stop - m->start) / 1000;
    s->out_interval = interval; /* used for the first step size guess */
    if ((st = vtm__solver_start(s)))
        goto done;
    if ((st = vtm_sim_set_output(s, interval, vars, nc, write_row, &w)))
        goto done;
    running_sim = s;
    st = vtm_sim_run(s, m->stop);
    running_sim = NULL;
    /* a stop time off the output grid still gets its row */
    if (st == VTM_OK && w.f && m->stop - w.last_t > 1e-9 * fmax(1.0, fabs(m->stop))) {
        double *v = vtm__alloc(sizeof(double) * (size_t)(nc ? nc : 1));
        if (v) {
            for (int i = 0; i < nc; i++)
                v[i] = vtm_sim_var_value(s, vars[i]);
            write_row(&w, s->t, v, nc);
            free(v);
        }
    }
    show_progress(&w, s->t, w.progress && now_seconds() - wall0 >= 1.0);
    if (energy_path) {
        char keep[sizeof ctx->msg];
        vtm_status keep_code = ctx->code;
        vtm__mark keep_mark = ctx->mark;
        snprintf(keep, sizeof keep, "%s", ctx->msg);
        vtm_status est = vtm__write_energy(s, energy_path, st != VTM_OK);
        if (st == VTM_OK)
            st = est;
        else {
            snprintf(ctx->msg, sizeof ctx->msg, "%s", keep);
            ctx->code = keep_code;
            ctx->mark = keep_mark;
        }
    }
    if (stats)
        vtm_sim_stats(s, stats);
    if (energy_residual || energy_largest) {
        double r, b;
        balance_numbers(s, &r, &b);
        if (energy_residual)
            *energy_residual = r;
        if (energy_largest)
            *energy_largest = b;
    }
done:
    running_sim = NULL;
    if (w.f && fclose(w.f) != 0 && st == VTM_OK)
        st = vtm__fail(ctx, VTM_EIO, NULL, "%s: write failed", trace_path);
    for (int i = 0; w.cols && i < w.ncols; i++)
        free(w.cols[i].head);
    free(w.cols);
    free(vars);
    if (wall_seconds)
        *wall_seconds = now_seconds() - wall0;
    vtm__sim_destroy(s);
    return st;
}
