/*
 * util.c -- errors with marks, allocation, strings, status names.
 *
 * An error is owned by its context (after sqlite3_errmsg): the message is
 * valid until the next failing call. A model error carries the mark of the
 * YAML node it is about and reads "FILE:LINE:COLUMN: error: ...".
 */
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

static const struct {
    const char *name, *msg;
} status_table[] = {
#define VTM__STATUS_ROW(name, code, msg) [code] = {"VTM_" #name, msg},
    VTM_STATUS_MAP(VTM__STATUS_ROW)
#undef VTM__STATUS_ROW
};

#define NSTATUS ((int)(sizeof status_table / sizeof status_table[0]))

const char *vtm_status_name(vtm_status s)
{
    return (int)s >= 0 && (int)s < NSTATUS ? status_table[s].name : "VTM_UNKNOWN";
}

const char *vtm_status_message(vtm_status s)
{
    return (int)s >= 0 && (int)s < NSTATUS ? status_table[s].msg : "unknown status";
}

const char *vtm_version(void) { return "0.1.0"; }

vtm_status vtm__fail(vtm_ctx *ctx, vtm_status code, const vtm__mark *mark, const char *fmt, ...)
{
    if (!ctx)
        return code;
    va_list ap;
    size_t off = 0;
    ctx->code = code;
    ctx->mark.file = NULL;
    ctx->mark.line = ctx->mark.col = 0;
    if (mark && mark->file) {
        snprintf(ctx->mark_file, sizeof ctx->mark_file, "%s", mark->file);
        ctx->mark.file = ctx->mark_file;
        ctx->mark.line = mark->line;
        ctx->mark.col = mark->col;
        off = (size_t)snprintf(ctx->msg, sizeof ctx->msg, "%s:%d:%d: error: ", mark->file,
                               mark->line, mark->col);
        if (off >= sizeof ctx->msg)
            off = sizeof ctx->msg - 1;
    }
    va_start(ap, fmt);
    vsnprintf(ctx->msg + off, sizeof ctx->msg - off, fmt, ap);
    va_end(ap);
    return code;
}

void vtm__clear_error(vtm_ctx *ctx)
{
    ctx->code = VTM_OK;
    ctx->msg[0] = 0;
    ctx->mark.file = NULL;
    ctx->mark.line = ctx->mark.col = 0;
}

const char *vtm_errmsg(const vtm_ctx *ctx) { return ctx ? ctx->msg : "no context"; }
vtm_status vtm_errcode(const vtm_ctx *ctx) { return ctx ? ctx->code : VTM_EINVAL; }

void vtm_errpos(const vtm_ctx *ctx, const char **file, int *line, int *column)
{
    if (file)
        *file = ctx ? ctx->mark.file : NULL;
    if (line)
        *line = ctx ? ctx->mark.line : 0;
    if (column)
        *column = ctx ? ctx->mark.col : 0;
}

/* Fault injection for the tests (after SQLite's and Lua's failing
 * allocators): when vtm__fault_countdown reaches zero, that allocation and
 * every later one fail, until it is set negative again. All of libvtm's own
 * allocations go through here; libyaml's, UDUNITS-2's and SUNDIALS' do not. */
long vtm__fault_countdown = -1;

static int fault(void)
{
    if (vtm__fault_countdown < 0)
        return 0;
    if (vtm__fault_countdown == 0)
        return 1;
    vtm__fault_countdown--;
    return 0;
}

void *vtm__malloc(size_t n) { return fault() ? NULL : malloc(n ? n : 1); }
void *vtm__realloc(void *p, size_t n) { return fault() ? NULL : realloc(p, n ? n : 1); }
void *vtm__alloc(size_t n) { return fault() ? NULL : calloc(1, n ? n : 1); }

void *vtm__grow(void *p, int *cap, int need, size_t elem)
{
    if (need <= *cap)
        return p;
    int c = *cap ? *cap : 8;
    while (c < need)
        c *= 2;
    void *q = vtm__realloc(p, (size_t)c * elem);
    if (!q)
        return NULL;
    memset((char *)q + (size_t)*cap * elem, 0, (size_t)(c - *cap) * elem);
    *cap = c;
    return q;
}

char *vtm__strdup(const char *s)
{
    if (!s)
        return NULL;
    size_t n = strlen(s) + 1;
    char *r = vtm__malloc(n);
    if (r)
        memcpy(r, s, n);
    return r;
}

char *vtm__strfmt(const char *fmt, ...)
{
    va_list ap, aq;
    va_start(ap, fmt);
    va_copy(aq, ap);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    char *r = n >= 0 ? vtm__malloc((size_t)n + 1) : NULL;
    if (r)
        vsnprintf(r, (size_t)n + 1, fmt, aq);
    va_end(aq);
    return r;
}

char *vtm__strjoin(const char *a, char sep, const char *b)
{
    a = a ? a : "(null)"; /* as glibc's printf writes a NULL %s */
    b = b ? b : "(null)";
    size_t la = strlen(a), lb = strlen(b);
    char *r = vtm__malloc(la + lb + 2);
    if (r) {
        memcpy(r, a, la);
        r[la] = sep;
        memcpy(r + la + 1, b, lb + 1);
    }
    return r;
}

void vtm__strcpy_n(char *dst, size_t size, const char *src)
{
    if (!size)
        return;
    src = src ? src : "(null)";
    size_t n = strnlen(src, size - 1);
    memcpy(dst, src, n);
    dst[n] = 0;
}

int vtm__index_add(int *set, int *n, int cap, int u)
{
    if (u < 0)
        return 0;
    for (int i = 0; i < *n; i++)
        if (set[i] == u)
            return 0;
    if (*n >= cap)
        return -1;
    set[(*n)++] = u;
    return 0;
}

static int pair_cmp(const void *a, const void *b)
{
    const vtm__pair *x = a, *y = b;
    if (x->col != y->col)
        return x->col < y->col ? -1 : 1;
    return x->row < y->row ? -1 : x->row > y->row;
}

void vtm__pairs_sort(vtm__pair *p, long n)
{
    if (n < 2)
        return;
    int maxc = 0, maxr = 0, neg = 0;
    for (long i = 0; i < n; i++) {
        neg |= p[i].col < 0 || p[i].row < 0;
        maxc = p[i].col > maxc ? p[i].col : maxc;
        maxr = p[i].row > maxr ? p[i].row : maxr;
    }
    int m = maxc > maxr ? maxc : maxr;
    long *cnt = neg ? NULL : vtm__malloc(sizeof(long) * ((size_t)m + 2));
    vtm__pair *t = cnt ? vtm__malloc(sizeof *t * (size_t)n) : NULL;
    if (!t) { /* a negative index or no memory: the comparison sort */
        free(cnt);
        qsort(p, (size_t)n, sizeof *p, pair_cmp);
        return;
    }
    /* by row into t, then stably by column back into p */
    memset(cnt, 0, sizeof(long) * ((size_t)maxr + 2));
    for (long i = 0; i < n; i++)
        cnt[p[i].row + 1]++;
    for (int k = 0; k <= maxr; k++)
        cnt[k + 1] += cnt[k];
    for (long i = 0; i < n; i++)
        t[cnt[p[i].row]++] = p[i];
    memset(cnt, 0, sizeof(long) * ((size_t)maxc + 2));
    for (long i = 0; i < n; i++)
        cnt[t[i].col + 1]++;
    for (int k = 0; k <= maxc; k++)
        cnt[k + 1] += cnt[k];
    for (long i = 0; i < n; i++)
        p[cnt[t[i].col]++] = t[i];
    free(t);
    free(cnt);
}

int vtm__is_identifier(const char *s)
{
    if (!s || !((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z')))
        return 0;
    for (s++; *s; s++)
        if (!((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9') ||
              *s == '_'))
            return 0;
    return 1;
}

int vtm__edit_distance(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    if (la > 64 || lb > 64)
        return 99;
    int d[65][65];
    for (size_t i = 0; i <= la; i++)
        d[i][0] = (int)i;
    for (size_t j = 0; j <= lb; j++)
        d[0][j] = (int)j;
    for (size_t i = 1; i <= la; i++)
        for (size_t j = 1; j <= lb; j++) {
            int c = d[i - 1][j - 1] + (a[i - 1] != b[j - 1]);
            if (d[i - 1][j] + 1 < c)
                c = d[i - 1][j] + 1;
            if (d[i][j - 1] + 1 < c)
                c = d[i][j - 1] + 1;
            /* a transposition counts as one edit */
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] &&
                d[i - 2][j - 2] + 1 < c)
                c = d[i - 2][j - 2] + 1;
            d[i][j] = c;
        }
    return d[la][lb];
}

const char *vtm__nearest(const char *name, const char *const *names, int n)
{
    const char *best = NULL;
    int bd = 4;
    for (int i = 0; i < n; i++) {
        int d = vtm__edit_distance(name, names[i]);
        if (d < bd) {
            bd = d;
            best = names[i];
        }
    }
    return best;
}

#if defined(__x86_64__) || defined(__i386__)
#include <xmmintrin.h>
unsigned vtm__fpu_enter(void)
{
    unsigned old = _mm_getcsr();
    _mm_setcsr(old | 0x8040); /* FTZ | DAZ: denormals ahead of heat fronts are slow */
    return old;
}
void vtm__fpu_leave(unsigned old) { _mm_setcsr(old); }
#else
unsigned vtm__fpu_enter(void) { return 0; }
void vtm__fpu_leave(unsigned old) { (void)old; }
#endif

/* Can a run from start to stop (stop > start) be stepped in doubles? Its length must
 * be finite (-1.7e308 to 1.7e308 is not) and not lost in the times' rounding (1e20 s to
 * 1e20 s + 16384 s is one ulp: IDAS could not take a step). 1e-9 of the larger time
 * leaves room for a million steps of a thousand ulps each. */
int vtm__span_resolvable(double start, double stop)
{
    double span = stop - start, big = fmax(fabs(start), fabs(stop));
    return isfinite(span) && span >= 1e-9 * big;
}
