/*
 * input.c -- CSV files, and time series read from them.
 *
 * CSV (RFC 4180 with the liberties engineers' files take): fields separated
 * by commas; a field may be quoted with double quotes ("" inside is one
 * quote, and commas and line breaks inside are kept); spaces and tabs around
 * a field are trimmed (inside quotes they are kept); blank lines and lines
 * whose first non-blank character is '#' are skipped; LF, CRLF and lone CR
 * all end a line; a UTF-8 byte-order mark at the start is skipped. Rows keep
 * the number of fields they were written with (nfields[r]); ncols is the
 * header's. line[r] is the 1-based file line on which row r starts.
 *
 * Storage: the row arrays are one allocation each; cell[r] is one block
 * holding the row's field pointers followed by the field text, so a file
 * costs one allocation per row and vtm__csv_free is all it takes.
 *
 * A time series (vtm__input) is built by model.c from such a file; here it
 * is evaluated: linear interpolation in time, or the previous sample (zero-
 * order hold, right-continuous: at a sample time the new value applies),
 * and the first / last value held before / after the samples. The caller's
 * hint remembers the interval of the last lookup, so a solver marching
 * forwards (or stepping back a little after a failed step) finds the next
 * one in O(1); a jump elsewhere costs a binary search.
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

/* ---- Reading a file ---------------------------------------------------------- */

static int say(char *msg, size_t msgsize, const char *fmt, ...) VTM__FMT(3, 4);

static int say(char *msg, size_t msgsize, const char *fmt, ...)
{
    if (msg && msgsize) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(msg, msgsize, fmt, ap);
        va_end(ap);
    }
    return -1;
}

/* The fields of the row being read: text with NULs between fields. */
typedef struct row_scratch {
    char *text;
    size_t len, cap;
    size_t *start;     /* offset of each field in text */
    int n, cap_fields;
} row_scratch;

static int scratch_char(row_scratch *s, char c)
{
    if (s->len + 1 >= s->cap) {
        size_t nc = s->cap ? s->cap * 2 : 256;
        char *t = vtm__realloc(s->text, nc);
        if (!t)
            return -1;
        s->text = t;
        s->cap = nc;
    }
    s->text[s->len++] = c;
    return 0;
}

/* Room for n more characters. */
static int scratch_reserve(row_scratch *s, size_t n)
{
    if (s->len + n < s->cap)
        return 0;
    size_t nc = s->cap ? s->cap : 256;
    while (s->len + n >= nc)
        nc *= 2;
    char *t = vtm__realloc(s->text, nc);
    if (!t)
        return -1;
    s->text = t;
    s->cap = nc;
    return 0;
}

static int scratch_field(row_scratch *s)
{
    if (s->n >= s->cap_fields) {
        int nc = s->cap_fields ? s->cap_fields * 2 : 16;
        size_t *t = vtm__realloc(s->start, sizeof *t * (size_t)nc);
        if (!t)
            return -1;
        s->start = t;
        s->cap_fields = nc;
    }
    s->start[s->n++] = s->len;
    return 0;
}

/* Append the scratch row to csv as row number csv->nrows. */
static int csv_push(vtm__csv *csv, int *cap, const row_scratch *s, int line)
{
    if (csv->nrows >= *cap) {
        int nc = *cap ? *cap * 2 : 64;
        char ***c = vtm__realloc(csv->cell, sizeof *c * (size_t)nc);
        if (!c)
            return -1;
        csv->cell = c;
        int *l = vtm__realloc(csv->line, sizeof *l * (size_t)nc);
        if (!l)
            return -1;
        csv->line = l;
        int *f = vtm__realloc(csv->nfields, sizeof *f * (size_t)nc);
        if (!f)
            return -1;
        csv->nfields = f;
        *cap = nc;
    }
    size_t ptrs = sizeof(char *) * (size_t)s->n;
    char **row = vtm__malloc(ptrs + s->len);
    if (!row)
        return -1;
    char *text = (char *)row + ptrs;
    memcpy(text, s->text, s->len);
    for (int k = 0; k < s->n; k++)
        row[k] = text + s->start[k];
    csv->cell[csv->nrows] = row;
    csv->line[csv->nrows] = line;
    csv->nfields[csv->nrows] = s->n;
    csv->nrows++;
    return 0;
}

static int is_blank(char c) { return c == ' ' || c == '\t'; }

/* Length of the line end at p (LF, CRLF, CR), or 0. */
static int eol_len(const char *p, const char *end)
{
    if (p < end && *p == '\n')
        return 1;
    if (p < end && *p == '\r')
        return p + 1 < end && p[1] == '\n' ? 2 : 1;
    return 0;
}

static int parse(const char *path, const char *buf, size_t len, vtm__csv *csv, char *msg,
                 size_t msgsize)
{
    const char *p = buf, *end = buf + len;
    int line = 1, cap = 0, rc = 0;
    row_scratch s = {0};
    if (len >= 3 && memcmp(p, "\xEF\xBB\xBF", 3) == 0)
        p += 3;
    while (p < end) {
        /* skip blank lines and comments */
        const char *q = p;
        while (q < end && is_blank(*q))
            q++;
        int el = eol_len(q, end);
        if (q == end || el) {
            p = q + el;
            line += el > 0;
            continue;
        }
        if (*q == '#') {
            while (q < end && !eol_len(q, end))
                q++;
            el = eol_len(q, end);
            p = q + el;
            line += el > 0;
            continue;
        }
        /* a record: fields up to an unquoted line end */
        int row_line = line;
        s.len = 0;
        s.n = 0;
        for (;;) {
            while (p < end && is_blank(*p))
                p++;
            if (scratch_field(&s))
                goto nomem;
            if (p < end && *p == '"') {
                int open_line = line;
                p++;
                for (;;) {
                    if (p >= end) {
                        rc = say(msg, msgsize, "%s:%d: unterminated quoted field: the quote "
                                 "opened on this line is never closed", path, open_line);
                        goto out;
                    }
                    if (*p == '"') {
                        if (p + 1 < end && p[1] == '"') {
                            if (scratch_char(&s, '"'))
                                goto nomem;
                            p += 2;
                            continue;
                        }
                        p++;
                        break;
                    }
                    el = eol_len(p, end);
                    if (el) { /* a line break inside quotes: kept as '\n' */
                        if (scratch_char(&s, '\n'))
                            goto nomem;
                        p += el;
                        line++;
                        continue;
                    }
                    if (scratch_char(&s, *p++))
                        goto nomem;
                }
                while (p < end && is_blank(*p))
                    p++;
                if (p < end && *p != ',' && !eol_len(p, end)) {
                    rc = say(msg, msgsize, "%s:%d: text after the closing quote of a field",
                             path, line);
                    goto out;
                }
            } else {
                size_t first = s.len;
                const char *q = p; /* the field's end: a comma or a line end */
                while (q < end && *q != ',' && *q != '\n' && *q != '\r')
                    q++;
                if (scratch_reserve(&s, (size_t)(q - p)))
                    goto nomem;
                memcpy(s.text + s.len, p, (size_t)(q - p));
                s.len += (size_t)(q - p);
                p = q;
                while (s.len > first && is_blank(s.text[s.len - 1]))
                    s.len--;
            }
            if (scratch_char(&s, 0))
                goto nomem;
            if (p < end && *p == ',') {
                p++;
                continue;
            }
            break; /* line end or end of file */
        }
        el = eol_len(p, end);
        p += el;
        line += el > 0;
        if (csv_push(csv, &cap, &s, row_line))
            goto nomem;
    }
    csv->ncols = csv->nrows ? csv->nfields[0] : 0;
    goto out;
nomem:
    rc = say(msg, msgsize, "%s: out of memory", path);
out:
    free(s.text);
    free(s.start);
    return rc;
}

int vtm__csv_read(const char *path, vtm__csv *csv, char *msg, size_t msgsize)
{
    return vtm__csv_read_capped(path, VTM__MAX_FILE_BYTES, csv, msg, msgsize);
}

int vtm__csv_read_capped(const char *path, size_t max, vtm__csv *csv, char *msg, size_t msgsize)
{
    size_t len = 0;
    memset(csv, 0, sizeof *csv);
    if (!path)
        return say(msg, msgsize, "no file name");
    if (max > VTM__MAX_FILE_BYTES)
        max = VTM__MAX_FILE_BYTES;
    char *buf = vtm__read_capped(path, max, &len);
    if (!buf)
        return say(msg, msgsize, "cannot read %s: %s", path,
                   errno != EFBIG ? strerror(errno)
                   : max == VTM__MAX_FILE_BYTES
                       ? "larger than 256 MiB, the limit of a file vtm reads"
                       : "larger than what is left of 1 GiB, the limit of all the files of a "
                         "model together");
    /* a NUL or another control character (not tab, CR, LF): a binary file, or a text
     * file damaged; refused at its place, since it would otherwise be echoed raw into
     * messages (an ESC there drives the terminal) */
    const char *nul = NULL;
    for (size_t i = 0; i < len && !nul; i++) {
        unsigned char c = (unsigned char)buf[i];
        if ((c < 0x20 && c != '\t' && c != '\r' && c != '\n') || c == 0x7f)
            nul = buf + i;
    }
    if (nul) {
        int line = 1, col = 1;
        for (const char *p = buf; p < nul; p++) {
            int el = eol_len(p, nul);
            if (el) {
                line++;
                col = 1;
                p += el - 1;
            } else {
                col++;
            }
        }
        unsigned char c = (unsigned char)*nul;
        free(buf);
        if (!c)
            return say(msg, msgsize, "%s:%d:%d: a NUL byte: a CSV file holds text", path, line,
                       col);
        return say(msg, msgsize, "%s:%d:%d: a control character (byte 0x%02x): a CSV file holds "
                   "text", path, line, col, c);
    }
    int rc = parse(path, buf, len, csv, msg, msgsize);
    free(buf);
    csv->bytes = len;
    if (rc)
        vtm__csv_free(csv);
    return rc;
}

int vtm__csv_parse(const char *path, const char *text, size_t len, vtm__csv *csv, char *msg,
                   size_t msgsize)
{
    memset(csv, 0, sizeof *csv);
    int rc = parse(path, text, len, csv, msg, msgsize);
    csv->bytes = len;
    if (rc)
        vtm__csv_free(csv);
    return rc;
}

int vtm__csv_column(const vtm__csv *csv, const char *name)
{
    for (int c = 0; c < csv->nfields[0]; c++)
        if (strcmp(csv->cell[0][c], name) == 0)
            return c;
    return -1;
}

void vtm__csv_free(vtm__csv *csv)
{
    if (!csv)
        return;
    if (csv->cell)
        for (int r = 0; r < csv->nrows; r++)
            free(csv->cell[r]);
    free(csv->cell);
    free(csv->line);
    free(csv->nfields);
    memset(csv, 0, sizeof *csv);
}

/* ---- Time series ---------------------------------------------------------- */

/* The interval i of t[] with t[i] <= x < t[i+1], for t[0] <= x < t[n-1]
 * (n >= 2), starting from the guess i0. */
static int find_interval(const double *t, int n, double x, int i0)
{
    int lo, hi;
    if (i0 < 0 || i0 > n - 2)
        i0 = 0;
    if (t[i0] <= x) {
        /* forward: the guess, or one of the next two, else search beyond */
        for (int k = 0; k < 3 && i0 + k <= n - 2; k++)
            if (x < t[i0 + k + 1])
                return i0 + k;
        lo = i0 + 3 < n - 1 ? i0 + 3 : n - 2;
        hi = n - 1;
    } else {
        /* backward: one of the previous two, else search before */
        for (int k = 1; k <= 2 && i0 - k >= 0; k++)
            if (t[i0 - k] <= x)
                return i0 - k;
        lo = 0;
        hi = i0 - 2 > 0 ? i0 - 2 : 1;
    }
    /* t[lo] <= x < t[hi] */
    while (hi - lo > 1) {
        int mid = lo + (hi - lo) / 2;
        if (t[mid] <= x)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

double vtm__input_eval(const vtm__input *in, int k, double t, int *hint)
{
    return vtm__input_eval_side(in, k, t, hint, 0);
}

double vtm__input_eval_side(const vtm__input *in, int k, double t, int *hint, int left)
{
    if (!in || k < 0 || k >= in->ncol || in->nt < 1 || isnan(t))
        return NAN;
    if (in->live && !isnan(in->live[k]))
        return in->live[k];
    const double *ts = in->t, *c = in->col[k];
    int n = in->nt;
    if (n == 1 || t <= ts[0]) {
        if (hint)
            *hint = 0;
        return c[0];
    }
    /* the left limit at a held sample: the step that ends there (solve.c)
     * integrates the interval before it, not the jump */
    left = left && in->interp == VTM__INTERP_PREVIOUS;
    double tol = 1e-9 * fmax(1.0, fabs(t)); /* solve.c's step-end tolerance */
    if (t >= ts[n - 1]) {
        if (hint)
            *hint = n - 2;
        return left && t - ts[n - 1] <= tol ? c[n - 2] : c[n - 1];
    }
    int i = find_interval(ts, n, t, hint ? *hint : 0);
    if (hint)
        *hint = i;
    if (in->interp == VTM__INTERP_PREVIOUS)
        return left && i > 0 && t - ts[i] <= tol ? c[i - 1] : c[i];
    double u = (t - ts[i]) / (ts[i + 1] - ts[i]);
    return c[i] + u * (c[i + 1] - c[i]);
}

void vtm__input_free(vtm__input *in)
{
    if (!in)
        return;
    free(in->name);
    free(in->t);
    for (int k = 0; k < in->ncol; k++) {
        if (in->col)
            free(in->col[k]);
        if (in->colname)
            free(in->colname[k]);
    }
    free(in->col);
    free(in->colname);
    free(in->unit);
    free(in->live);
    free(in);
}

/* Hold column `name` ("input.column" or the column alone) of the model's
 * inputs at value (SI) from now on, NAN: back to the data. The first hold on
 * an input allocates its per-column slots; every later one allocates nothing. */
vtm_status vtm_sim_set_input(vtm_sim *s, const char *name, double value)
{
    if (!s || !name)
        return VTM_EINVAL;
    vtm_model *m = s->model;
    vtm__model_unbuild(m); /* the hold is the model's: a kept build predates it */
    for (int i = 0; i < m->ninputs; i++) {
        vtm__input *in = m->inputs[i];
        size_t ln = strlen(in->name);
        const char *col = !strncmp(name, in->name, ln) && name[ln] == '.' ? name + ln + 1 : name;
        for (int k = 0; k < in->ncol; k++) {
            if (strcmp(in->colname[k], col))
                continue;
            if (!in->live) {
                if (!(in->live = vtm__malloc(sizeof(double) * (size_t)in->ncol)))
                    return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
                for (int j = 0; j < in->ncol; j++)
                    in->live[j] = NAN;
            }
            in->live[k] = value;
            return VTM_OK;
        }
    }
    return vtm__fail(s->ctx, VTM_ENOTFOUND, NULL, "no input column '%s'", name);
}
