/*
 * experiment.c -- reading experiment files (EXPERIMENT.md) and checking them
 * against a model.
 *
 *     vtm-experiment: 1
 *     name: NAME                      (default: the file's stem)
 *     data: {file: F.csv, time: {column: C, unit: s}}
 *     drive:   {INPUT: {COL: {column: C, unit: U}, ...}}
 *     measure: {COMP.VAR: {column: C, unit: U, sigma: "0.2 K"}}
 *     initial: {COMP.PARAM: {column: C, unit: U}}
 *     window:  {start: "1000 s", stop: "4000 s"}
 *     mask:    {frozen: "60 s", columns: [C, ...], exclude: [[T0, T1], ...]}
 *
 * mask: rows that hold no measurement. A logging freeze is a run of rows
 * i..j in which every column but the time (or every listed column) has the
 * same text as in row i, with t_j - t_i >= frozen: row i is the last real
 * sample, rows i+1..j are stale copies and are masked. exclude masks the rows
 * with T0 <= t <= T1. A masked row's measured and initial cells count as
 * empty (missing samples); a drive column is bridged across each masked run
 * a..b linearly in time from row a-1 to row b+1,
 *     v(t) = v_{a-1} + (v_{b+1} - v_{a-1}) (t - t_{a-1}) / (t_{b+1} - t_{a-1}),
 * and held at the one neighbour there is when the run starts or ends the data.
 * The YAML is read by yaml.c (marks, duplicate keys refused), the data by
 * input.c's CSV reader. A cell's SI value is written * a + b (units.c). sigma
 * is a difference: "0.2 degC" and "0.2 K" are both 0.2 K; a bare number is in
 * the column's unit. `initial` takes the column's value at the window start,
 * linearly interpolated between the neighbouring rows that hold a value.
 * Errors point at the experiment file (line, column of the key or value) or
 * at the CSV (line, field of the cell).
 */
#include <errno.h>
#include <libgen.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "study.h"
#include "units.h"

typedef struct xcol {
    const vtm__ynode *key;      /* the name (target) in the experiment file */
    const vtm__ynode *colnode;  /* column: */
    const vtm__ynode *unitnode; /* unit: (or NULL) */
    int field;                  /* in the CSV */
    char unit[64];              /* as written ("" none) */
    char si[64];                /* its SI ("" none: the target's own) */
    double a, b;                /* si = written * a + b */
    double *v;                  /* [nt] SI; NaN: empty cell */
    char what[320];             /* "measure block.T", "drive load Q" for messages */
} xcol;

typedef struct xdrive {
    const vtm__ynode *key;
    xcol *cols;
    int ncols;
} xdrive;

typedef struct xmeas {
    xcol c;
    double sigma;               /* SI difference */
    int missing;                /* empty cells in the window */
    char var_si[64];            /* the model variable's SI unit (bind) */
} xmeas;

struct vtm_experiment {
    vtm_ctx *ctx;
    char *path, *name, *data_path;
    char *text;
    vtm__ynode *tree;
    int nt;
    double *t;                  /* [s] */
    int *line;                  /* CSV line per row */
    int r0, r1;                 /* rows in the window: [r0, r1) */
    double start, stop;
    xmeas *meas;
    int nmeas;
    xdrive *drv;
    int ndrv;
    xcol *ini;
    int nini;
    unsigned char *masked;      /* [nt] 1: the row is masked (mask:), NULL: none */
    int nmasked;                /* masked rows in the window */
    int steady;                 /* steady: true: rows are operating points, t = 1..n */
    double settle;              /* steady: the longest run to a steady state [s] */
};

static vtm_status fail_at(vtm__experiment *e, const vtm__ynode *n, const char *fmt, ...)
    VTM__FMT(3, 4);
static vtm_status fail_at(vtm__experiment *e, const vtm__ynode *n, const char *fmt, ...)
{
    char buf[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    return vtm__fail(e->ctx, VTM_EMODEL, n ? &n->mark : NULL, "%s", buf);
}

static vtm_status oom(vtm__experiment *e) { return vtm__fail(e->ctx, VTM_ENOMEM, NULL, "out of memory"); }

#define NEAR(near) (near) ? " (did you mean '" : "", (near) ? (near) : "", (near) ? "'?)" : ""

static char *stem_of(const char *path)
{
    char *tmp = vtm__strdup(path);
    if (!tmp)
        return NULL;
    char *b = basename(tmp), *dot = strrchr(b, '.');
    if (dot && dot != b)
        *dot = 0;
    char *s = vtm__strdup(b);
    free(tmp);
    return s;
}

static char *path_join_dir(const char *file, const char *rel)
{
    if (rel[0] == '/')
        return vtm__strdup(rel);
    char *tmp = vtm__strdup(file);
    if (!tmp)
        return NULL;
    char *d = dirname(tmp);
    char *p = strcmp(d, ".") == 0 ? vtm__strdup(rel) : vtm__strfmt("%s/%s", d, rel);
    free(tmp);
    return p;
}

/* ---- columns ------------------------------------------------------------------- */

/* {column: NAME, unit: UNIT[, sigma: S]} of target `key` */
static vtm_status column_spec(vtm__experiment *e, const char *role, const vtm__ynode *key,
                              const vtm__ynode *spec, const vtm__csv *csv, int sigma_ok, xcol *c)
{
    static const char *const k_plain[] = {"column", "unit", NULL};
    static const char *const k_sigma[] = {"column", "unit", "sigma", NULL};
    char msg[512], what[300];
    vtm_status st;
    snprintf(what, sizeof what, "%s%s%s", role, *role ? " " : "", key->str);
    snprintf(c->what, sizeof c->what, "%s", what);
    if (spec->kind != VTM__YMAP)
        return fail_at(e, spec, "%s: a column is {column: NAME, unit: UNIT}", what);
    if ((st = vtm__check_keys(e->ctx, spec, what, sigma_ok ? k_sigma : k_plain)))
        return st;
    c->key = key;
    c->colnode = vtm__ymap_get(spec, "column");
    c->unitnode = vtm__ymap_get(spec, "unit");
    if (!c->colnode || c->colnode->kind != VTM__YSCALAR)
        return fail_at(e, c->colnode ? c->colnode : spec, "%s needs column: NAME", what);
    c->field = vtm__csv_column(csv, c->colnode->str);
    if (c->field < 0) {
        const char *near =
            vtm__nearest(c->colnode->str, (const char *const *)csv->cell[0], csv->nfields[0]);
        return fail_at(e, c->colnode, "%s: no column '%s' in %s%s%s%s", what, c->colnode->str,
                       e->data_path, NEAR(near));
    }
    c->a = 1;
    c->b = 0;
    if (c->unitnode) {
        if (c->unitnode->kind != VTM__YSCALAR)
            return fail_at(e, c->unitnode, "%s: unit must be a unit (\"degC\", \"W\")", what);
        snprintf(c->unit, sizeof c->unit, "%s", c->unitnode->str);
        if (vtm__unit_si(e->ctx, c->unit, c->si, sizeof c->si, &c->a, &c->b, msg, sizeof msg))
            return fail_at(e, c->unitnode, "%s: %s", what, msg);
    }
    return VTM_OK;
}

/* The cells of a column. empty: 0 an error, 1 NaN. */
static vtm_status column_values(vtm__experiment *e, const vtm__csv *csv, const char *pf, xcol *c,
                                int empty_ok, const char *role)
{
    c->v = vtm__alloc(sizeof(double) * (size_t)(e->nt ? e->nt : 1));
    if (!c->v)
        return oom(e);
    for (int i = 0; i < e->nt; i++) {
        int r = i + 1;
        const char *cell = csv->cell[r][c->field];
        vtm__mark mk = {pf, csv->line[r], c->field + 1};
        double v;
        const char *p = cell;
        while (*p == ' ' || *p == '\t')
            p++;
        if (!*p) {
            if (!empty_ok)
                return vtm__fail(e->ctx, VTM_EMODEL, &mk,
                                 "%s %s: column %s is empty in row %d (a %s column needs a value "
                                 "in every row)",
                                 role, c->key->str, csv->cell[0][c->field], r, role);
            c->v[i] = NAN;
            continue;
        }
        char *end;
        double sv = strtod(p, &end);
        while (*end == ' ' || *end == '\t')
            end++;
        int nonfinite = end != p && !*end && !isfinite(sv); /* nan, inf */
        if (!nonfinite && !vtm__is_number(cell, &v))
            return vtm__fail(e->ctx, VTM_EMODEL, &mk, "%s %s: column %s in row %d is '%s', not a number",
                             role, c->key->str, csv->cell[0][c->field], r, cell);
        if (nonfinite || !isfinite(v))
            return vtm__fail(e->ctx, VTM_EMODEL, &mk,
                             "%s %s: column %s in row %d is '%s', not a finite number", role,
                             c->key->str, csv->cell[0][c->field], r, cell);
        c->v[i] = v * c->a + c->b;
    }
    if (e->masked && empty_ok) /* measured, initial: a masked row holds no sample */
        for (int i = 0; i < e->nt; i++)
            if (e->masked[i])
                c->v[i] = NAN;
    return VTM_OK;
}

/* A drive column across the masked runs: linear between the rows around each
 * run, held at the one neighbour at the data's ends (the header's equation). */
static void bridge(const vtm__experiment *e, double *v)
{
    for (int a = 0; e->masked && a < e->nt; a++) {
        if (!e->masked[a])
            continue;
        int b = a;
        while (b + 1 < e->nt && e->masked[b + 1])
            b++;
        int lo = a - 1, hi = b + 1 < e->nt ? b + 1 : -1;
        for (int i = a; i <= b; i++) {
            if (lo >= 0 && hi >= 0)
                v[i] = v[lo] + (v[hi] - v[lo]) * (e->t[i] - e->t[lo]) / (e->t[hi] - e->t[lo]);
            else if (lo >= 0 || hi >= 0)
                v[i] = v[lo >= 0 ? lo : hi];
        }
        a = b;
    }
}

/* mask: {frozen: DURATION, columns: [NAME, ...], exclude: [[T0, T1], ...]} -> e->masked */
static vtm_status read_mask(vtm__experiment *e, const vtm__ynode *mk, const vtm__csv *csv, int tf)
{
    static const char *const keys[] = {"frozen", "columns", "exclude", NULL};
    static const char form[] = "mask is {frozen: DURATION, columns: [NAME, ...], exclude: [[T0, T1], "
                               "...]}";
    char msg[512];
    vtm_status st;
    if (!mk)
        return VTM_OK;
    if (e->steady)
        return fail_at(e, mk, "a steady experiment has no mask: its rows are operating points, "
                       "not a log in time");
    if (mk->kind != VTM__YMAP)
        return fail_at(e, mk, "%s", form);
    if ((st = vtm__check_keys(e->ctx, mk, "mask", keys)))
        return st;
    const vtm__ynode *fz = vtm__ymap_get(mk, "frozen"), *cols = vtm__ymap_get(mk, "columns"),
                     *ex = vtm__ymap_get(mk, "exclude");
    int nf = csv->nfields[0];
    if (!(e->masked = vtm__alloc((size_t)e->nt + 1)))
        return oom(e);
    double dur = 0;
    if (fz && (fz->kind != VTM__YSCALAR ||
               vtm__quantity(e->ctx, fz->str, "s", &dur, NULL, 0, msg, sizeof msg) != 0 ||
               !(dur > 0) || !isfinite(dur)))
        return fail_at(e, fz, "mask frozen must be a positive time (\"60 s\"), not '%s'",
                       fz->kind == VTM__YSCALAR ? fz->str : "a list or map");
    if (cols && !fz)
        return fail_at(e, vtm__ymap_key(mk, "columns"),
                       "mask columns: says which columns a freeze is seen in; it needs frozen: "
                       "DURATION");
    unsigned char *use = vtm__alloc((size_t)nf + 1); /* the columns a freeze is seen in */
    if (!use)
        return oom(e);
    for (int c = 0; c < nf; c++)
        use[c] = !cols && c != tf;
    if (cols && (cols->kind != VTM__YSEQ || cols->n == 0)) {
        free(use);
        return fail_at(e, cols, "mask columns is a list of the data's columns ([maf_gps, rpm])");
    }
    for (int k = 0; cols && k < cols->n; k++) {
        const vtm__ynode *n = cols->items[k];
        int c = n->kind == VTM__YSCALAR ? vtm__csv_column(csv, n->str) : -1;
        if (c < 0 || c == tf) {
            const char *near = n->kind == VTM__YSCALAR
                ? vtm__nearest(n->str, (const char *const *)csv->cell[0], nf) : NULL;
            free(use);
            if (c == tf && c >= 0)
                return fail_at(e, n, "mask columns: '%s' is the time column, which never repeats",
                               n->str);
            return fail_at(e, n, "mask columns: no column '%s' in %s%s%s%s",
                           n->kind == VTM__YSCALAR ? n->str : "?", e->data_path, NEAR(near));
        }
        use[c] = 1;
    }
    for (int i = 0; fz && i < e->nt;) { /* runs i..j of the same text in every used column */
        int j = i;
        for (int same = 1; same && j + 1 < e->nt;) {
            for (int c = 0; same && c < nf; c++)
                same = !use[c] || strcmp(csv->cell[j + 2][c], csv->cell[i + 1][c]) == 0;
            j += same;
        }
        if (j > i && e->t[j] - e->t[i] >= dur * (1 - 1e-12))
            for (int r = i + 1; r <= j; r++)
                e->masked[r] = 1;
        i = j + 1;
    }
    free(use);
    if (ex && ex->kind != VTM__YSEQ)
        return fail_at(e, ex, "mask exclude is a list of time intervals: [[\"538 s\", \"1141 s\"], ...]");
    for (int k = 0; ex && k < ex->n; k++) {
        const vtm__ynode *iv = ex->items[k];
        double tt[2];
        if (iv->kind != VTM__YSEQ || iv->n != 2)
            return fail_at(e, iv, "mask exclude: an interval is [T0, T1] ([\"538 s\", \"1141 s\"])");
        for (int q = 0; q < 2; q++) {
            const vtm__ynode *n = iv->items[q];
            if (n->kind != VTM__YSCALAR ||
                vtm__quantity(e->ctx, n->str, "s", &tt[q], NULL, 0, msg, sizeof msg) != 0 ||
                !isfinite(tt[q]))
                return fail_at(e, n, "mask exclude: %s", n->kind == VTM__YSCALAR ? msg : "not a time");
        }
        if (tt[1] < tt[0])
            return fail_at(e, iv, "mask exclude: the interval ends (%g s) before it starts (%g s)",
                           tt[1], tt[0]);
        double eps = 1e-9 * fmax(1.0, fmax(fabs(tt[0]), fabs(tt[1])));
        for (int r = 0; r < e->nt; r++)
            if (e->t[r] >= tt[0] - eps && e->t[r] <= tt[1] + eps)
                e->masked[r] = 1;
    }
    int all = e->r1 > e->r0; /* a window between two rows has none to mask */
    for (int r = e->r0; r < e->r1; r++) {
        e->nmasked += e->masked[r];
        all &= e->masked[r];
    }
    if (all)
        return fail_at(e, mk, "mask masks every row of the window (%g s to %g s) of %s", e->start,
                       e->stop, e->data_path);
    return VTM_OK;
}

/* sigma: "0.2 K", "0.2 degC" (a difference), or a bare number in the column's unit */
static vtm_status read_sigma(vtm__experiment *e, const vtm__ynode *n, xmeas *m)
{
    char msg[512], si[64];
    m->sigma = m->c.a; /* 1 in the column's unit, as a difference */
    if (!n)
        return VTM_OK;
    if (n->kind != VTM__YSCALAR)
        return fail_at(e, n, "%s: sigma must be a quantity (\"0.2 K\")", m->c.what);
    char *end;
    errno = 0;
    double v = strtod(n->str, &end);
    if (end == n->str || errno)
        return fail_at(e, n, "%s: sigma '%s' is not a quantity", m->c.what, n->str);
    while (*end == ' ')
        end++;
    if (!*end) {
        m->sigma = v * m->c.a;
    } else {
        double a, b;
        if (vtm__unit_si(e->ctx, end, si, sizeof si, &a, &b, msg, sizeof msg))
            return fail_at(e, n, "%s: sigma: %s", m->c.what, msg);
        if (m->c.si[0] && vtm__unit_compatible(e->ctx, si, m->c.si, msg, sizeof msg) != 1)
            return fail_at(e, n, "%s: sigma is in %s, the column in %s", m->c.what, end,
                           m->c.unit);
        m->sigma = v * a;
    }
    if (!(m->sigma > 0) || !isfinite(m->sigma))
        return fail_at(e, n, "%s: sigma must be positive, not '%s'", m->c.what, n->str);
    return VTM_OK;
}

/* ---- loading ------------------------------------------------------------------- */

static vtm_status read_window(vtm__experiment *e, const vtm__ynode *w)
{
    static const char *const keys[] = {"start", "stop", NULL};
    char msg[512];
    vtm_status st;
    e->start = e->t[0];
    e->stop = e->t[e->nt - 1];
    if (!w)
        goto rows;
    if (w->kind != VTM__YMAP)
        return fail_at(e, w, "window is {start: TIME, stop: TIME}");
    if ((st = vtm__check_keys(e->ctx, w, "window", keys)))
        return st;
    for (int i = 0; i < 2; i++) {
        const vtm__ynode *n = vtm__ymap_get(w, i ? "stop" : "start");
        if (!n)
            continue;
        double v;
        if (n->kind != VTM__YSCALAR ||
            vtm__quantity(e->ctx, n->str, "s", &v, NULL, 0, msg, sizeof msg) != 0)
            return fail_at(e, n, "window %s: %s", i ? "stop" : "start",
                           n->kind == VTM__YSCALAR ? msg : "not a time");
        double eps = 1e-9 * fmax(1.0, fabs(v));
        if (v < e->t[0] - eps || v > e->t[e->nt - 1] + eps)
            return fail_at(e, n, "window %s = %g s is outside the data (%g s to %g s in %s)",
                           i ? "stop" : "start", v, e->t[0], e->t[e->nt - 1], e->data_path);
        *(i ? &e->stop : &e->start) = v;
    }
    if (!(e->start < e->stop))
        return fail_at(e, w, "window: start %g s must come before stop %g s", e->start, e->stop);
rows:;
    double eps = 1e-9 * fmax(1.0, fmax(fabs(e->start), fabs(e->stop)));
    e->r0 = 0;
    while (e->r0 < e->nt && e->t[e->r0] < e->start - eps)
        e->r0++;
    e->r1 = e->r0;
    while (e->r1 < e->nt && e->t[e->r1] <= e->stop + eps)
        e->r1++;
    return VTM_OK;
}

static vtm_status read_data(vtm__experiment *e, const vtm__ynode *data, const char *override,
                            vtm__csv *csv, const char **pf, int *tfield, double *ta, double *tb)
{
    static const char *const keys[] = {"file", "time", NULL};
    char msg[1024];
    vtm_status st;
    if (!data || data->kind != VTM__YMAP)
        return fail_at(e, data ? data : e->tree,
                       "an experiment needs data: {file: F.csv, time: {column: NAME, unit: s}}");
    if ((st = vtm__check_keys(e->ctx, data, "data", keys)))
        return st;
    const vtm__ynode *file = vtm__ymap_get(data, "file"), *time = vtm__ymap_get(data, "time");
    if (!override && (!file || file->kind != VTM__YSCALAR))
        return fail_at(e, file ? file : data, "data needs file: PATH");
    e->data_path = override ? vtm__strdup(override) : path_join_dir(e->path, file->str);
    if (!e->data_path)
        return oom(e);
    if (vtm__csv_read(e->data_path, csv, msg, sizeof msg) != 0) {
        if (override)
            return vtm__fail(e->ctx, VTM_EMODEL, NULL, "%s", msg);
        return fail_at(e, file, "data: %s", msg);
    }
    *pf = e->data_path;
    vtm__mark top = {e->data_path, csv->nrows ? csv->line[0] : 1, 1};
    if (csv->nrows < 2)
        return vtm__fail(e->ctx, VTM_EMODEL, &top, "%s has no data rows", e->data_path);
    for (int c = 0; c < csv->nfields[0]; c++)
        for (int c2 = 0; c2 < c; c2++)
            if (!strcmp(csv->cell[0][c], csv->cell[0][c2])) {
                vtm__mark mk = {e->data_path, csv->line[0], c + 1};
                return vtm__fail(e->ctx, VTM_EMODEL, &mk,
                                 "column '%s' is in the header twice (fields %d and %d)",
                                 csv->cell[0][c], c2 + 1, c + 1);
            }
    for (int r = 1; r < csv->nrows; r++)
        if (csv->nfields[r] != csv->nfields[0]) {
            vtm__mark mk = {e->data_path, csv->line[r],
                            (csv->nfields[r] < csv->nfields[0] ? csv->nfields[r] : csv->nfields[0]) + 1};
            return vtm__fail(e->ctx, VTM_EMODEL, &mk, "row %d has %d fields, the header %d", r,
                             csv->nfields[r], csv->nfields[0]);
        }
    /* time */
    xcol tc = {0};
    if (e->steady) {
        if (time)
            return fail_at(e, time, "a steady experiment has no time: each row is an operating "
                           "point");
        *tfield = -1;
        return VTM_OK;
    }
    if (!time)
        return fail_at(e, data, "data needs time: {column: NAME, unit: s}");
    vtm__ynode time_key = {0};
    time_key.kind = VTM__YSCALAR;
    time_key.str = (char *)"data time";
    time_key.mark = time->mark;
    if ((st = column_spec(e, "", &time_key, time, csv, 0, &tc)))
        return st;
    if (tc.si[0] && strcmp(tc.si, "s") != 0)
        return fail_at(e, tc.unitnode, "data time: the unit must be a time, not %s", tc.unit);
    *tfield = tc.field;
    *ta = tc.a;
    *tb = tc.b;
    return VTM_OK;
}

static vtm_status read_times(vtm__experiment *e, const vtm__csv *csv, const char *pf, int tf,
                             double ta, double tb)
{
    e->nt = csv->nrows - 1;
    e->t = vtm__alloc(sizeof(double) * (size_t)e->nt);
    e->line = vtm__alloc(sizeof(int) * (size_t)e->nt);
    if (!e->t || !e->line)
        return oom(e);
    for (int i = 0; i < e->nt; i++) {
        int r = i + 1;
        double v;
        vtm__mark mk = {pf, csv->line[r], tf + 1};
        e->line[i] = csv->line[r];
        if (tf < 0) { /* steady: the operating point's number */
            e->t[i] = i + 1;
            continue;
        }
        if (!vtm__is_number(csv->cell[r][tf], &v) || !isfinite(v))
            return vtm__fail(e->ctx, VTM_EMODEL, &mk, "time '%s' in row %d is not a finite number",
                             csv->cell[r][tf], r);
        e->t[i] = v * ta + tb;
        if (i > 0 && !(e->t[i] > e->t[i - 1]))
            return vtm__fail(e->ctx, VTM_EMODEL, &mk,
                             "time %g s in row %d does not increase (previous %g s)", e->t[i], r,
                             e->t[i - 1]);
    }
    return VTM_OK;
}

static vtm_status load(vtm__experiment *e, const char *override)
{
    static const char *const keys[] = {"vtm-experiment", "name", "description", "data", "drive",
                                       "measure", "initial", "window", "steady", "settle",
                                       "mask", NULL};
    vtm__csv csv = {0};
    const char *pf = NULL;
    int tf = 0;
    double ta = 1, tb = 0;
    vtm_status st;
    vtm__ynode *root = e->tree;
    if (root->kind != VTM__YMAP)
        return fail_at(e, root, "an experiment file is a mapping that starts with vtm-experiment: 1");
    const vtm__ynode *ver = vtm__ymap_get(root, "vtm-experiment");
    if (!ver)
        return fail_at(e, root, "not an experiment file: it needs vtm-experiment: 1 %s",
                       vtm__ymap_get(root, "vtm") ? "(this is a model file: vtm: 1)" : "");
    if (ver->kind != VTM__YSCALAR || strcmp(ver->str, "1") != 0)
        return fail_at(e, ver, "vtm-experiment: %s is not a version this vtm reads (1)",
                       ver->kind == VTM__YSCALAR ? ver->str : "?");
    if ((st = vtm__check_keys(e->ctx, root, "an experiment", keys)))
        return st;
    const vtm__ynode *name = vtm__ymap_get(root, "name");
    if (name && name->kind != VTM__YSCALAR)
        return fail_at(e, name, "name must be text");
    e->name = name ? vtm__strdup(name->str) : stem_of(e->path);
    if (!e->name)
        return oom(e);
    const vtm__ynode *steady = vtm__ymap_get(root, "steady"), *settle = vtm__ymap_get(root, "settle");
    if (steady && (steady->kind != VTM__YSCALAR ||
                   (strcmp(steady->str, "true") && strcmp(steady->str, "false"))))
        return fail_at(e, steady, "steady must be true or false");
    e->steady = steady && !strcmp(steady->str, "true");
    e->settle = 1e8;
    if (settle) {
        char msg[512];
        if (!e->steady)
            return fail_at(e, settle, "settle is for steady: true experiments");
        if (settle->kind != VTM__YSCALAR ||
            vtm__quantity(e->ctx, settle->str, "s", &e->settle, NULL, 0, msg, sizeof msg) != 0 ||
            !(e->settle > 0) || !isfinite(e->settle))
            return fail_at(e, settle, "settle must be a positive time (\"1e6 s\")%s%s",
                           settle->kind == VTM__YSCALAR ? ": " : "",
                           settle->kind == VTM__YSCALAR ? settle->str : "");
    }
    if (e->steady && vtm__ymap_get(root, "window"))
        return fail_at(e, vtm__ymap_key(root, "window"),
                       "a steady experiment has no window: every row is an operating point");
    const vtm__ynode *desc = vtm__ymap_get(root, "description");
    if (desc && desc->kind != VTM__YSCALAR)
        return fail_at(e, desc, "description must be text");
    if ((st = read_data(e, vtm__ymap_get(root, "data"), override, &csv, &pf, &tf, &ta, &tb)) ||
        (st = read_times(e, &csv, pf, tf, ta, tb)) ||
        (st = read_window(e, vtm__ymap_get(root, "window"))) ||
        (st = read_mask(e, vtm__ymap_get(root, "mask"), &csv, tf)))
        goto done;
    const vtm__ynode *meas = vtm__ymap_get(root, "measure"), *drv = vtm__ymap_get(root, "drive"),
                     *ini = vtm__ymap_get(root, "initial");
    if (!meas || meas->kind != VTM__YMAP || meas->n == 0) {
        st = fail_at(e, meas ? meas : root,
                     "an experiment needs measure: {COMP.VAR: {column: NAME, unit: UNIT}}");
        goto done;
    }
    e->meas = vtm__alloc(sizeof *e->meas * (size_t)meas->n);
    if (!e->meas) {
        st = oom(e);
        goto done;
    }
    e->nmeas = meas->n; /* zeroed: freeing a part-read one is safe */
    for (int i = 0; i < meas->n; i++) {
        xmeas *m = &e->meas[i];
        if ((st = column_spec(e, "measure", meas->keys[i], meas->items[i], &csv, 1, &m->c)) ||
            (st = read_sigma(e, vtm__ymap_get(meas->items[i], "sigma"), m)) ||
            (st = column_values(e, &csv, pf, &m->c, 1, "measured")))
            goto done;
        for (int r = e->r0; r < e->r1; r++)
            m->missing += isnan(m->c.v[r]);
    }
    if (drv && (drv->kind != VTM__YMAP)) {
        st = fail_at(e, drv, "drive is {INPUT: {COLUMN: {column: NAME, unit: UNIT}}}");
        goto done;
    }
    if (drv && drv->n) {
        e->drv = vtm__alloc(sizeof *e->drv * (size_t)drv->n);
        if (!e->drv) {
            st = oom(e);
            goto done;
        }
        e->ndrv = drv->n;
        for (int i = 0; i < drv->n; i++) {
            xdrive *d = &e->drv[i];
            const vtm__ynode *cols = drv->items[i];
            d->key = drv->keys[i];
            if (cols->kind != VTM__YMAP || cols->n == 0) {
                st = fail_at(e, cols, "drive %s: give each column of the input: {COLUMN: {column: "
                             "NAME, unit: UNIT}}", d->key->str);
                goto done;
            }
            d->cols = vtm__alloc(sizeof *d->cols * (size_t)cols->n);
            if (!d->cols) {
                st = oom(e);
                goto done;
            }
            char role[200];
            snprintf(role, sizeof role, "drive %s", d->key->str);
            d->ncols = cols->n;
            for (int k = 0; k < cols->n; k++)
                if ((st = column_spec(e, role, cols->keys[k], cols->items[k], &csv, 0, &d->cols[k])) ||
                    (st = column_values(e, &csv, pf, &d->cols[k], 0, "drive")))
                    goto done;
                else
                    bridge(e, d->cols[k].v);
        }
    }
    if (ini && ini->kind != VTM__YMAP) {
        st = fail_at(e, ini, "initial is {COMP.PARAM: {column: NAME, unit: UNIT}}");
        goto done;
    }
    if (ini && ini->n) {
        e->ini = vtm__alloc(sizeof *e->ini * (size_t)ini->n);
        if (!e->ini) {
            st = oom(e);
            goto done;
        }
        e->nini = ini->n;
        for (int i = 0; i < ini->n; i++) {
            xcol *c = &e->ini[i];
            if ((st = column_spec(e, "initial", ini->keys[i], ini->items[i], &csv, 0, c)) ||
                (st = column_values(e, &csv, pf, c, 1, "initial")))
                goto done;
            double v;
            int r;
            if (!e->steady && vtm__experiment_initial_value(e, i, &v, &r) != 0) {
                vtm__mark mk = {pf, e->line[r < e->nt ? r : e->nt - 1], c->field + 1};
                st = vtm__fail(e->ctx, VTM_EMODEL, &mk,
                               "initial %s: column %s has no value at or around the window start "
                               "%g s", c->key->str, csv.cell[0][c->field], e->start);
                goto done;
            }
        }
    }
done:
    vtm__csv_free(&csv);
    return st;
}

vtm_status vtm__experiment_load(vtm_ctx *ctx, const char *path, const char *data_override,
                                vtm__experiment **out)
{
    if (!ctx || !path || !out)
        return ctx ? vtm__fail(ctx, VTM_EINVAL, NULL, "vtm_experiment_load_file: NULL argument")
                   : VTM_EINVAL;
    *out = NULL;
    vtm_status st = vtm__units_prepare(ctx);
    if (st)
        return st;
    vtm__experiment *e = vtm__alloc(sizeof *e);
    if (!e)
        return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
    e->ctx = ctx;
    e->path = vtm__strdup(path);
    if (!e->path) {
        free(e);
        return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    size_t len;
    e->text = vtm__read_capped(path, VTM__MAX_FILE_BYTES, &len);
    if (!e->text) {
        st = vtm__fail(ctx, errno == EFBIG ? VTM_EMODEL : VTM_EIO, NULL, "%s: cannot read: %s",
                       path, strerror(errno));
        vtm__experiment_free(e);
        return st;
    }
    if ((st = vtm__yaml_load(ctx, e->path, e->text, len, &e->tree)) || (st = load(e, data_override))) {
        vtm__experiment_free(e);
        return st;
    }
    *out = e;
    return VTM_OK;
}

void vtm__experiment_free(vtm__experiment *e)
{
    if (!e)
        return;
    for (int i = 0; i < e->nmeas; i++)
        free(e->meas[i].c.v);
    free(e->meas);
    for (int i = 0; i < e->ndrv; i++) {
        for (int k = 0; k < e->drv[i].ncols; k++)
            free(e->drv[i].cols[k].v);
        free(e->drv[i].cols);
    }
    free(e->drv);
    for (int i = 0; i < e->nini; i++)
        free(e->ini[i].v);
    free(e->ini);
    free(e->t);
    free(e->line);
    free(e->masked);
    vtm__yaml_free(e->tree);
    free(e->text);
    free(e->name);
    free(e->data_path);
    free(e->path);
    free(e);
}

/* ---- binding to a model --------------------------------------------------------- */

/* Binding only reads the experiment and reports into the model's context, so
 * one experiment can serve runs of different models in different threads. */
static vtm_status fail_in(vtm_ctx *ctx, const vtm__ynode *n, const char *fmt, ...) VTM__FMT(3, 4);
static vtm_status fail_in(vtm_ctx *ctx, const vtm__ynode *n, const char *fmt, ...)
{
    char buf[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    return vtm__fail(ctx, VTM_EMODEL, n ? &n->mark : NULL, "%s", buf);
}

/* Does the column's unit measure what the target measures (SI unit `si`)? */
static vtm_status unit_fits(vtm_ctx *ctx, const xcol *c, const char *si, const char *what)
{
    char msg[512];
    if (!c->si[0] || !si || !strcmp(si, "*"))
        return VTM_OK;
    int ok = vtm__unit_compatible(ctx, c->si, si, msg, sizeof msg);
    if (ok == 1)
        return VTM_OK;
    return fail_in(ctx, c->unitnode, "%s: unit %s does not fit %s, which is in %s", c->what,
                   c->unit, what, si);
}

/* The data that replace the model's input for drive d: *out (NULL when only
 * checking), in the model's column order, with its interpolation. */
static vtm_status bind_drive(const vtm__experiment *e, vtm_model *m, const xdrive *d, int *input,
                             vtm__input **out)
{
    vtm_ctx *ctx = m->ctx;
    int j = vtm__model_input(m, d->key->str);
    if (j < 0) {
        const char **names = vtm__alloc(sizeof *names * (size_t)(m->ninputs + 1));
        if (!names)
            return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
        for (int i = 0; i < m->ninputs; i++)
            names[i] = m->inputs[i]->name;
        const char *near = vtm__nearest(d->key->str, names, m->ninputs);
        vtm_status st = fail_in(ctx, d->key, "drive: the model has no input '%s'%s%s%s%s",
                                d->key->str, NEAR(near), m->ninputs ? "" : " (it has no inputs:)");
        free(names);
        return st;
    }
    const vtm__input *mi = m->inputs[j];
    int *src = vtm__alloc(sizeof(int) * (size_t)mi->ncol);
    if (!src)
        return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
    for (int k = 0; k < mi->ncol; k++)
        src[k] = -1;
    vtm_status st = VTM_OK;
    for (int c = 0; c < d->ncols && !st; c++) {
        int k = 0;
        while (k < mi->ncol && strcmp(mi->colname[k], d->cols[c].key->str) != 0)
            k++;
        if (k == mi->ncol) {
            const char *near =
                vtm__nearest(d->cols[c].key->str, (const char *const *)mi->colname, mi->ncol);
            st = fail_in(ctx, d->cols[c].key, "drive %s: the model's input has no column '%s'%s%s%s",
                         d->key->str, d->cols[c].key->str, NEAR(near));
            break;
        }
        char what[300];
        snprintf(what, sizeof what, "input %s column %s", mi->name, mi->colname[k]);
        st = unit_fits(ctx, &d->cols[c], mi->unit[k], what);
        src[k] = c;
    }
    for (int k = 0; k < mi->ncol && !st; k++)
        if (src[k] < 0)
            st = fail_in(ctx, d->key, "drive %s: column %s of the model's input is not given (give "
                         "every column of the input)", d->key->str, mi->colname[k]);
    *input = j;
    vtm__input *in = NULL;
    if (!st && out && !(in = vtm__alloc(sizeof *in)))
        st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
    if (!st && in) {
        in->name = vtm__strdup(mi->name);
        in->nt = e->nt;
        in->ncol = mi->ncol;
        in->t = vtm__alloc(sizeof(double) * (size_t)e->nt);
        in->col = vtm__alloc(sizeof(double *) * (size_t)mi->ncol);
        in->colname = vtm__alloc(sizeof(char *) * (size_t)mi->ncol);
        in->unit = vtm__alloc(sizeof *in->unit * (size_t)mi->ncol);
        in->interp = mi->interp;
        in->mark = d->key->mark;
        if (!in->name || !in->t || !in->col || !in->colname || !in->unit)
            st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
        for (int k = 0; !st && k < mi->ncol; k++) {
            in->colname[k] = vtm__strdup(mi->colname[k]);
            in->col[k] = vtm__alloc(sizeof(double) * (size_t)e->nt);
            if (!in->colname[k] || !in->col[k]) {
                st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
                break;
            }
            memcpy(in->col[k], d->cols[src[k]].v, sizeof(double) * (size_t)e->nt);
            memcpy(in->unit[k], mi->unit[k], sizeof in->unit[k]);
        }
        if (!st)
            memcpy(in->t, e->t, sizeof(double) * (size_t)e->nt);
    }
    free(src);
    if (st) {
        vtm__input_free(in);
        return st;
    }
    if (out)
        *out = in;
    return VTM_OK;
}

vtm_status vtm__experiment_bind_inputs(const vtm__experiment *e, vtm_model *m, int *input,
                                       vtm__input **in)
{
    vtm_status st;
    for (int i = 0; i < e->ndrv; i++) {
        if (in)
            in[i] = NULL;
        if ((st = bind_drive(e, m, &e->drv[i], &input[i], in ? &in[i] : NULL)))
            return st;
    }
    for (int i = 0; i < e->nini; i++) {
        const xcol *c = &e->ini[i];
        double v;
        const char *unit = vtm_model_param_unit(m, c->key->str);
        if (!unit || vtm_model_get_param(m, c->key->str, &v) != VTM_OK) {
            char why[1024];
            snprintf(why, sizeof why, "%s", vtm_errmsg(m->ctx));
            return fail_in(m->ctx, c->key, "initial %s: %s", c->key->str, why);
        }
        if ((st = unit_fits(m->ctx, c, unit, "the parameter")))
            return st;
    }
    return VTM_OK;
}

vtm_status vtm__experiment_check_vars(const vtm__experiment *e, vtm_sim *s, int *vars)
{
    vtm_ctx *ctx = s->ctx;
    vtm_status st = VTM_OK;
    for (int i = 0; !st && i < e->nmeas; i++) {
        const xmeas *x = &e->meas[i];
        /* through the model's sensors: map (model.c), if it has one for the variable */
        int vi = vtm__var_find(s, vtm__model_sensor(s->model, x->c.key->str));
        if (vi < 0) {
            const char **names = vtm__alloc(sizeof *names * (size_t)(s->nvars + 1));
            if (!names)
                return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
            for (int k = 0; k < s->nvars; k++)
                names[k] = s->vars[k].name;
            const char *near = vtm__nearest(x->c.key->str, names, s->nvars);
            st = fail_in(ctx, x->c.key, "measure: the model has no variable '%s'%s%s%s",
                         x->c.key->str, NEAR(near));
            free(names);
            break;
        }
        st = unit_fits(ctx, &x->c, s->vars[vi].unit, "the variable");
        if (vars)
            vars[i] = vi;
    }
    return st;
}

vtm_status vtm__experiment_bind(vtm__experiment *e, vtm_model *m)
{
    if (!e || !m)
        return VTM_EINVAL;
    int *input = vtm__alloc(sizeof(int) * (size_t)(e->ndrv + 1)),
        *vars = vtm__alloc(sizeof(int) * (size_t)(e->nmeas + 1));
    vtm_status st = input && vars ? VTM_OK : vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    vtm_sim *s = NULL;
    if (!st)
        st = vtm__experiment_bind_inputs(e, m, input, NULL);
    if (!st)
        st = vtm__build(m, &s);
    if (!st)
        st = vtm__experiment_check_vars(e, s, vars);
    for (int i = 0; !st && i < e->nmeas; i++)
        snprintf(e->meas[i].var_si, sizeof e->meas[i].var_si, "%s", s->vars[vars[i]].unit);
    vtm__sim_free(s);
    free(input);
    free(vars);
    return st;
}

/* ---- accessors ------------------------------------------------------------------ */

const char *vtm__experiment_name(const vtm__experiment *e) { return e->name; }
const char *vtm__experiment_path(const vtm__experiment *e) { return e->path; }
const char *vtm__experiment_data_path(const vtm__experiment *e) { return e->data_path; }
double vtm__experiment_start(const vtm__experiment *e) { return e->start; }
double vtm__experiment_stop(const vtm__experiment *e) { return e->stop; }
int vtm__experiment_nrows(const vtm__experiment *e) { return e->r1 - e->r0; }
const double *vtm__experiment_times(const vtm__experiment *e) { return e->t + e->r0; }
int vtm__experiment_row_line(const vtm__experiment *e, int i) { return e->line[e->r0 + i]; }
int vtm__experiment_nmeasured(const vtm__experiment *e) { return e->nmeas; }
const char *vtm__experiment_measured_name(const vtm__experiment *e, int k)
{
    return e->meas[k].c.key->str;
}
const double *vtm__experiment_measured_values(const vtm__experiment *e, int k)
{
    return e->meas[k].c.v + e->r0;
}
double vtm__experiment_measured_sigma(const vtm__experiment *e, int k) { return e->meas[k].sigma; }
const char *vtm__experiment_measured_unit(const vtm__experiment *e, int k, double *a, double *b)
{
    if (a)
        *a = e->meas[k].c.a;
    if (b)
        *b = e->meas[k].c.b;
    return e->meas[k].c.unit;
}
const char *vtm__experiment_measured_si(const vtm__experiment *e, int k)
{
    return e->meas[k].var_si;
}
int vtm__experiment_measured_missing(const vtm__experiment *e, int k) { return e->meas[k].missing; }

int vtm__experiment_masked_rows(const vtm__experiment *e) { return e->nmasked; }
int vtm__experiment_masked(const vtm__experiment *e, int i)
{
    return e->masked && e->masked[e->r0 + i];
}

int vtm__experiment_ndrive(const vtm__experiment *e) { return e->ndrv; }
int vtm__experiment_ninitial(const vtm__experiment *e) { return e->nini; }
const char *vtm__experiment_initial_name(const vtm__experiment *e, int i)
{
    return e->ini[i].key->str;
}
int vtm__experiment_steady(const vtm__experiment *e, double *settle)
{
    if (settle)
        *settle = e->settle;
    return e->steady;
}
double vtm__experiment_initial_at(const vtm__experiment *e, int i, int row)
{
    return row >= 0 && row < e->nt ? e->ini[i].v[row] : NAN;
}
int vtm__experiment_initial_value(const vtm__experiment *e, int i, double *v, int *row)
{
    const double *y = e->ini[i].v;
    double t = e->start;
    int lo = -1, hi = -1;
    for (int r = 0; r < e->nt; r++) {
        if (isnan(y[r]))
            continue;
        if (e->t[r] <= t)
            lo = r;
        if (e->t[r] >= t) {
            hi = r;
            break;
        }
    }
    *row = e->r0;
    /* a masked stretch at the data's start or end: hold the one neighbour, as drives do */
    int held = e->masked && e->r0 < e->nt && e->masked[e->r0];
    if (held && lo < 0 && hi >= 0)
        lo = hi;
    if (held && hi < 0 && lo >= 0)
        hi = lo;
    if (lo < 0 || hi < 0)
        return -1;
    *v = hi == lo ? y[lo] : y[lo] + (y[hi] - y[lo]) * (t - e->t[lo]) / (e->t[hi] - e->t[lo]);
    return 0;
}
