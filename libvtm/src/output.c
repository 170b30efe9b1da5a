/*
 * output.c -- stage 5: traces and energy balance as CSV (the files of `vtm run`;
 * vtm_model_run in run.c drives them).
 *
 * Traces: header "time [s],NAME [UNIT],...", one row per output instant,
 * values interpolated from the integrator's dense output, converted from SI
 * to the unit asked for. Rows are flushed as they are written so a failing
 * or interrupted run keeps them. Energy: "component,kind,energy [J],energy
 * [kWh]" and a last row "balance,residual"; a run that did not reach its
 * stop time is marked "# partial" with the time reached.
 *
 * Outputs never destroy anything: before solving, a file named as an output
 * that is the model, an include, a table, an input CSV or a plugin (by
 * identity: device and inode, so links and other spellings are caught), or
 * one file named for both outputs, is refused and nothing is written. Then
 * both files are opened and truncated at once, and the energy file holds
 * "# partial: the run has not finished" until the run ends, so a run that
 * fails early or is killed never leaves the previous run's files looking
 * current. A write error stops the run when it happens (VTM_EIO).
 */
#include <errno.h>
#include <fcntl.h>
#include <locale.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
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
            int ii = vtm__model_input(m, head);
            if (ii >= 0) { /* an input's columns are variables too (build.c) */
                const vtm__input *in = m->inputs[ii];
                const char *near = vtm__nearest(dot ? dot + 1 : "",
                                                (const char *const *)in->colname, in->ncol);
                return vtm__fail(s->ctx, VTM_EMODEL, &tv->mark,
                                 "trace variable %s: input %s has no column '%s'%s%s%s", tv->name,
                                 head, dot ? dot + 1 : "", near ? " (did you mean '" : "",
                                 near ? near : "", near ? "'?)" : "");
            }
            int ci = vtm__model_comp(m, head);
            if (ci < 0) {
                const char **names =
                    vtm__alloc(sizeof *names * (size_t)(m->ncomps + m->ninputs + 1));
                int nn = 0;
                for (int k = 0; names && k < m->ncomps; k++)
                    names[nn++] = m->comps[k].name;
                for (int k = 0; names && k < m->ninputs; k++)
                    names[nn++] = m->inputs[k]->name;
                const char *near = names ? vtm__nearest(head, names, nn) : NULL;
                vtm_status st = vtm__fail(s->ctx, VTM_EMODEL, &tv->mark,
                                          "trace variable %s: no component '%s'%s%s%s",
                                          tv->name,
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
    int werr;          /* errno of a failed write, 0 when none */
    double werr_t;     /* time of the row that failed */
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

/* 1 and w->werr set when a write failed (disk full, file size limit): the
 * run stops there instead of computing rows it cannot keep. */
static int write_row(void *user, double t, const double *v, int n)
{
    writer *w = user;
    w->last_t = t;
    if (w->f) {
        /* the row as fprintf's "%.10g" and "," would write it, made in a buffer
         * (vtm__format_g: the same characters, a tenth of the cost) */
        char line[4096];
        const char *point = localeconv()->decimal_point;
        size_t o = 0;
        int bad = 0;
        for (int i = -1; i < n && !bad; i++) {
            if (o + 48 > sizeof line) {
                bad = fwrite(line, 1, o, w->f) != o;
                o = 0;
            }
            if (i >= 0)
                line[o++] = ',';
            double x = i < 0 ? t : v[i] * w->cols[i].a + w->cols[i].b;
            int len = vtm__format_g(line + o, sizeof line - o, x, 10, point);
            bad = bad || len < 0 || (size_t)len >= sizeof line - o;
            o += bad ? 0 : (size_t)len;
        }
        line[o++] = '\n';
        bad = bad || fwrite(line, 1, o, w->f) != o;
        /* a failure or SIGINT closes the file properly; flushing now and then
         * also keeps the rows if the process is killed outright */
        double now = now_seconds();
        if (!bad && now - w->last_flush > 0.5) {
            bad = fflush(w->f) != 0;
            w->last_flush = now;
        }
        if (bad || ferror(w->f)) {
            w->werr = errno ? errno : EIO;
            w->werr_t = t;
            return 1;
        }
    }
    show_progress(w, t, 0);
    return 0;
}

/* The energy CSV into f (rewritten from its start when it is a regular file). */
static vtm_status write_energy_file(vtm_sim *s, FILE *f, const char *path, int partial)
{
    const char **comp = NULL, **kind = NULL;
    double *j = NULL;
    int n = s->started ? vtm__energy_rows(s, &comp, &kind, &j) : 0; /* no rows before t0 */
    if (n < 0)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    double t = s->started ? s->t : s->model->start;
    struct stat sb;
    int bad = 0;
    errno = 0;
    if (fstat(fileno(f), &sb) == 0 && S_ISREG(sb.st_mode))
        bad = fflush(f) != 0 || fseek(f, 0, SEEK_SET) != 0 || ftruncate(fileno(f), 0) != 0;
    if (!bad && partial)
        bad = fprintf(f, "# partial: the run stopped at t = %.10g s before its stop time %.10g s\n",
                      t, s->model->stop) < 0;
    if (!bad)
        bad = fprintf(f, "component,kind,energy [J],energy [kWh]\n") < 0;
    for (int i = 0; i < n && !bad; i++)
        bad = fprintf(f, "%s,%s,%.10g,%.10g\n", comp[i], kind[i], j[i], j[i] / 3.6e6) < 0;
    bad = bad || fflush(f) != 0;
    int err = errno ? errno : EIO;
    free(comp);
    free(kind);
    free(j);
    return bad ? vtm__fail(s->ctx, VTM_EIO, NULL, "%s: writing the energy balance failed: %s", path,
                           strerror(err))
               : VTM_OK;
}

/* The energy residual and the largest heat or work term, for the summary:
 * heat_in, heat_out, work_in, work_out, fuel, stored. Advected enthalpy (absolute, so
 * large for any air path) and transfers would make a residual look small. */
void vtm__balance_numbers(vtm_sim *s, double *res, double *big)
{
    static const char *const kinds[] = {"heat_in", "heat_out", "work_in", "work_out", "fuel",
                                        "stored"};
    const char **comp, **kind;
    double *j;
    int n = vtm__energy_rows(s, &comp, &kind, &j);
    *res = NAN;
    *big = 0;
    if (n < 0)
        return;
    for (int i = 0; i < n - 1; i++)
        for (size_t k = 0; k < sizeof kinds / sizeof *kinds; k++)
            if (strcmp(kind[i], kinds[k]) == 0 && fabs(j[i]) > *big)
                *big = fabs(j[i]);
    *res = j[n - 1];
    free(comp);
    free(kind);
    free(j);
}


vtm_status vtm__check_rows(vtm_model *m)
{
    if (!(m->trace_interval > 0))
        return VTM_OK;
    double limit = m->max_rows >= 1 ? m->max_rows : VTM__MAX_ROWS;
    double q = (m->stop - m->start) / m->trace_interval, k = floor(q * (1 + 1e-12));
    double rows = k + 1 + (q - k > 1e-9 * fmax(1.0, q)); /* + a row at a stop time off the grid */
    if (!(rows <= limit))
        return vtm__fail(m->ctx, VTM_EMODEL, m->interval_mark.file ? &m->interval_mark : NULL,
                         "traces every %g s from %g s to %g s would write %.4g rows, more than "
                         "the limit of %.0f: choose a longer interval, or raise the limit "
                         "(max_rows: N in traces, or vtm run --max-rows N)",
                         m->trace_interval, m->start, m->stop, rows, limit);
    return VTM_OK;
}

/* ---- opening outputs without destroying inputs ------------------------------ */

typedef struct out_file {
    const char *path, *what; /* "traces", "energy balance" */
    const char *option;      /* how `vtm run` names it when it overrides the model */
    const vtm__mark *mark;   /* of the file name in the model, NULL: given to the run */
    int fd, created, regular;
    dev_t dev;
    ino_t ino;
} out_file;

static int same_file(const struct stat *a, dev_t dev, ino_t ino)
{
    return a->st_dev == dev && a->st_ino == ino;
}

static vtm_status refuse(vtm_model *m, const out_file *o, const char *fmt, const char *a,
                         const char *b)
{
    char why[2048];
    snprintf(why, sizeof why, fmt, a, b);
    return vtm__fail(m->ctx, VTM_EMODEL, o->mark, "%s file %s%s%s%s: %s; refusing to overwrite it",
                     o->what, o->path, o->mark ? "" : " (", o->mark ? "" : o->option,
                     o->mark ? "" : ")", why);
}

/* Is the existing file `sb` one this run reads? */
static vtm_status check_not_input(vtm_model *m, const out_file *o, const struct stat *sb)
{
    struct stat in;
    for (int i = 0; i < m->nfiles; i++)
        if (stat(m->files[i], &in) == 0 && same_file(sb, in.st_dev, in.st_ino))
            return refuse(m, o, i == 0 ? "it is the model file %s%s" : "it is %s, read by the model%s",
                          m->files[i], "");
    for (int i = 0; i < m->ctx->nplugins; i++)
        if (m->ctx->plugins[i].path && stat(m->ctx->plugins[i].path, &in) == 0 &&
            same_file(sb, in.st_dev, in.st_ino))
            return refuse(m, o, "it is the plugin %s%s", m->ctx->plugins[i].path, "");
    return VTM_OK;
}

/* Open (not yet truncate) an output; refuse inputs. */
static vtm_status open_output(vtm_model *m, out_file *o)
{
    struct stat sb;
    vtm_status st;
    o->fd = -1;
    if (!o->path[0])
        return vtm__fail(m->ctx, VTM_EMODEL, o->mark, "%s file%s%s%s: the file name is empty",
                         o->what, o->mark ? "" : " (", o->mark ? "" : o->option,
                         o->mark ? "" : ")");
    if (stat(o->path, &sb) == 0 && (st = check_not_input(m, o, &sb)))
        return st;
    o->fd = open(o->path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    o->created = o->fd >= 0;
    if (o->fd < 0 && errno == EEXIST)
        o->fd = open(o->path, O_WRONLY | O_CLOEXEC);
    if (o->fd < 0) {
        int e = errno;
        /* a path the user wrote wrong (no such folder, a folder, no permission) is an
         * error of the model or the command, at its place and before solving; a full
         * disk or too many open files stays an output failure */
        if (e == ENOENT || e == ENOTDIR || e == EISDIR || e == EACCES || e == EPERM ||
            e == ENAMETOOLONG || e == ELOOP || e == EROFS || e == ENXIO)
            return vtm__fail(m->ctx, VTM_EMODEL, o->mark, "%s file %s%s%s%s: cannot be written: %s",
                             o->what, o->path, o->mark ? "" : " (", o->mark ? "" : o->option,
                             o->mark ? "" : ")", strerror(e));
        return vtm__fail(m->ctx, VTM_EIO, NULL, "%s: cannot write the %s: %s", o->path, o->what,
                         strerror(e));
    }
    if (fstat(o->fd, &sb) != 0)
        return vtm__fail(m->ctx, VTM_EIO, NULL, "%s: %s", o->path, strerror(errno));
    o->regular = S_ISREG(sb.st_mode);
    o->dev = sb.st_dev;
    o->ino = sb.st_ino;
    return o->regular ? check_not_input(m, o, &sb) : VTM_OK;
}

/* A refused or failed start leaves no file behind that it created. */
static void close_output(out_file *o, int failed)
{
    if (o->fd >= 0)
        close(o->fd);
    if (failed && o->created)
        unlink(o->path);
    o->fd = -1;
}

/* Open both outputs, refuse clashes, then truncate them and mark the energy
 * file unfinished. On success *tf and *ef (either may be NULL) own the files. */
static vtm_status open_outputs(vtm_model *m, const char *tpath, const vtm__mark *tmark,
                               const char *epath, const vtm__mark *emark, FILE **tf, FILE **ef)
{
    out_file o[2] = {{tpath, "traces", "--out", tmark, -1, 0, 0, 0, 0},
                     {epath, "energy balance", "--energy", emark, -1, 0, 0, 0, 0}};
    vtm_status st = VTM_OK;
    *tf = *ef = NULL;
    for (int i = 0; i < 2 && !st; i++)
        if (o[i].path)
            st = open_output(m, &o[i]);
    if (!st && o[0].fd >= 0 && o[1].fd >= 0 && o[0].regular && o[0].dev == o[1].dev &&
        o[0].ino == o[1].ino)
        st = refuse(m, &o[1], "the traces would go to the same file (%s)%s", o[0].path, "");
    for (int i = 0; i < 2 && !st; i++)
        if (o[i].fd >= 0 && o[i].regular && ftruncate(o[i].fd, 0) != 0)
            st = vtm__fail(m->ctx, VTM_EIO, NULL, "%s: cannot write the %s: %s", o[i].path,
                           o[i].what, strerror(errno));
    for (int i = 0; i < 2 && !st; i++) {
        if (o[i].fd < 0)
            continue;
        FILE *f = fdopen(o[i].fd, "w");
        if (!f) {
            st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
            break;
        }
        o[i].fd = -1;
        *(i ? ef : tf) = f;
    }
    /* (a pipe or device cannot be rewritten at the end: nothing ahead there) */
    if (!st && *ef && o[1].regular &&
        (fprintf(*ef, "# partial: the run has not finished\n") < 0 || fflush(*ef)))
        st = vtm__fail(m->ctx, VTM_EIO, NULL, "%s: cannot write the energy balance: %s", epath,
                       strerror(errno));
    if (st) {
        if (*tf)
            fclose(*tf);
        if (*ef)
            fclose(*ef);
        *tf = *ef = NULL;
    }
    for (int i = 0; i < 2; i++) /* (fd -1 now for those fdopen took) */
        close_output(&o[i], st != VTM_OK);
    return st;
}

/* After a failed write (file size limit, disk full) the file may end inside
 * a row: cut it after its last newline so that every row left is whole. */
static void cut_torn_row(const char *path)
{
    char buf[65536];
    struct stat sb;
    int fd = open(path, O_RDWR | O_CLOEXEC);
    if (fd < 0)
        return;
    if (fstat(fd, &sb) == 0 && S_ISREG(sb.st_mode)) {
        off_t end = sb.st_size;
        while (end > 0) {
            off_t from = end > (off_t)sizeof buf ? end - (off_t)sizeof buf : 0;
            ssize_t n = pread(fd, buf, (size_t)(end - from), from);
            if (n <= 0)
                break;
            while (n > 0 && buf[n - 1] != '\n')
                n--;
            if (n > 0) {
                if (from + n < sb.st_size && ftruncate(fd, from + n) != 0)
                    break;
                break;
            }
            end = from;
        }
    }
    close(fd);
}

/* ---- the traces and energy files of a run (driven by vtm_model_run, run.c) ---- */

struct vtm__traces {
    writer w;
    FILE *ef;
    int *vars;
    const char *trace_path, *energy_path;
    vtm_sim *sim;
};

vtm_status vtm__traces_open(vtm_model *m, vtm_sim *s, const char *out, const char *energy,
                            int progress, double wall0, vtm__traces **trp)
{
    vtm_ctx *ctx = m->ctx;
    vtm_status st;
    vtm__traces *tr = vtm__alloc(sizeof *tr);
    *trp = tr;
    if (!tr)
        return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
    writer *w = &tr->w;
    tr->sim = s;
    tr->trace_path = out ? out : m->trace_file;
    tr->energy_path = energy ? energy : m->energy_file;
    /* columns; --out without a traces section traces every variable */
    int all = m->trace_all || m->trace_interval <= 0;
    int nc = all ? s->nvars : m->ntrace_vars;
    w->cols = vtm__alloc(sizeof *w->cols * (size_t)(nc ? nc : 1));
    tr->vars = vtm__alloc(sizeof(int) * (size_t)(nc ? nc : 1));
    if (!w->cols || !tr->vars)
        return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
    w->ncols = nc;
    for (int i = 0; i < nc; i++) {
        trace_col *c = &w->cols[i];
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
        if (!(c->head = vtm__strfmt("%s [%s]", s->vars[c->var].name, unit)))
            return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
        tr->vars[i] = c->var;
    }
    if (!(tr->trace_path && (m->trace_interval > 0 || out)))
        tr->trace_path = NULL;
    if ((st = open_outputs(m, tr->trace_path,
                           !out && m->trace_file_mark.file ? &m->trace_file_mark : NULL,
                           tr->energy_path,
                           !energy && m->energy_file_mark.file ? &m->energy_file_mark : NULL,
                           &w->f, &tr->ef)))
        return st;
    if (w->f) {
        int bad = fprintf(w->f, "time [s]") < 0;
        for (int i = 0; i < nc && !bad; i++)
            bad = fprintf(w->f, ",%s", w->cols[i].head) < 0;
        if (bad || fputc('\n', w->f) == EOF || fflush(w->f) != 0)
            return vtm__fail(ctx, VTM_EIO, NULL, "%s: writing the traces failed: %s",
                             tr->trace_path, strerror(errno));
    }
    w->sim = s;
    w->progress = progress;
    w->wall0 = wall0;
    w->t0 = m->start;
    w->t1 = m->stop;
    w->last_t = -INFINITY;
    w->last_flush = wall0;
    return VTM_OK;
}

const int *vtm__traces_vars(const vtm__traces *tr, int *n)
{
    *n = tr->w.ncols;
    return tr->vars;
}

int vtm__traces_row(void *user, double t, const double *v, int n)
{
    return write_row(&((vtm__traces *)user)->w, t, v, n);
}

vtm_status vtm__traces_end_run(vtm__traces *tr, vtm_status st)
{
    writer *w = &tr->w;
    vtm_sim *s = tr->sim;
    vtm_model *m = s->model;
    int nc = w->ncols;
    /* a stop time off the output grid still gets its row */
    if (st == VTM_OK && w->f && m->stop - w->last_t > 1e-9 * fmax(1.0, fabs(m->stop))) {
        double *v = vtm__alloc(sizeof(double) * (size_t)(nc ? nc : 1));
        if (!v) {
            st = vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        } else {
            for (int i = 0; i < nc; i++)
                v[i] = vtm_sim_var_value(s, tr->vars[i]);
            write_row(w, s->t, v, nc);
            free(v);
        }
    }
    if (w->werr)
        st = vtm__fail(s->ctx, VTM_EIO, NULL, "%s: writing the traces failed at t = %.10g s: %s",
                       tr->trace_path, w->werr_t, strerror(w->werr));
    show_progress(w, s->t, w->progress && now_seconds() - w->wall0 >= 1.0);
    return st;
}

vtm_status vtm__traces_close(vtm__traces *tr, vtm_status st)
{
    if (!tr)
        return st;
    writer *w = &tr->w;
    vtm_sim *s = tr->sim;
    vtm_ctx *ctx = s->ctx;
    if (w->f) {
        int bad = fclose(w->f) != 0;
        if (bad && st == VTM_OK)
            st = vtm__fail(ctx, VTM_EIO, NULL, "%s: writing the traces failed: %s", tr->trace_path,
                           strerror(errno));
        if (bad || w->werr)
            cut_torn_row(tr->trace_path);
    }
    if (tr->ef) {
        /* the energy file says how far the run got, whatever stopped it */
        char keep[sizeof ctx->msg];
        vtm_status keep_code = ctx->code;
        vtm__mark keep_mark = ctx->mark;
        snprintf(keep, sizeof keep, "%s", ctx->msg);
        vtm_status est = write_energy_file(s, tr->ef, tr->energy_path, st != VTM_OK);
        if (fclose(tr->ef) != 0 && est == VTM_OK)
            est = vtm__fail(ctx, VTM_EIO, NULL, "%s: writing the energy balance failed: %s",
                            tr->energy_path, strerror(errno));
        if (st == VTM_OK)
            st = est;
        else {
            snprintf(ctx->msg, sizeof ctx->msg, "%s", keep);
            ctx->code = keep_code;
            ctx->mark = keep_mark;
        }
    }
    for (int i = 0; w->cols && i < w->ncols; i++)
        free(w->cols[i].head);
    free(w->cols);
    free(tr->vars);
    free(tr);
    return st;
}

double vtm_model_reached(const vtm_model *m) { return m ? m->t_reached : 0; }

/* ---- other outputs (the study layer's CSVs) ----------------------------------- */

vtm_status vtm__refuse_input(vtm_model *m, const char *path, const char *what,
                             const char *option, const char *const *extra, int nextra)
{
    out_file o = {path, what, option, NULL, -1, 0, 0, 0, 0};
    struct stat sb, in;
    if (!path[0])
        return vtm__fail(m->ctx, VTM_EMODEL, NULL, "%s file (%s): the file name is empty", what,
                         option);
    if (stat(path, &sb) != 0)
        return VTM_OK;
    for (int i = 0; i < nextra; i++)
        if (extra[i] && stat(extra[i], &in) == 0 && same_file(&sb, in.st_dev, in.st_ino))
            return refuse(m, &o, "it is %s, an input of the run%s", extra[i], "");
    return check_not_input(m, &o, &sb);
}

vtm_status vtm__open_output_file(vtm_model *m, const char *path, const char *what,
                                 const char *option, const char *const *extra, int nextra,
                                 FILE **f)
{
    out_file o = {path, what, option, NULL, -1, 0, 0, 0, 0};
    *f = NULL;
    vtm_status st = vtm__refuse_input(m, path, what, option, extra, nextra);
    if (st)
        return st;
    st = open_output(m, &o);
    if (!st && o.regular && ftruncate(o.fd, 0) != 0)
        st = vtm__fail(m->ctx, VTM_EIO, NULL, "%s: cannot write the %s: %s", path, what,
                       strerror(errno));
    if (!st && !(*f = fdopen(o.fd, "w")))
        st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    if (!st)
        o.fd = -1;
    close_output(&o, st != VTM_OK);
    return st;
}
