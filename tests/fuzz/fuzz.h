/*
 * fuzz.h -- what the four libFuzzer harnesses (tests/fuzz/fuzz_*.c) share.
 *
 * Each harness defines LLVMFuzzerTestOneInput. Built with clang and
 * -fsanitize=fuzzer (cmake -DVTM_FUZZ=ON, `make fuzz`) it is a fuzzer; built
 * with any compiler and tests/fuzz/replay.c it replays a corpus (ctest).
 *
 * Global state stays bounded: one vtm_ctx per process, made on the first
 * input and kept (its unit system is read once; its error buffer is fixed),
 * reachable from a static pointer, so LeakSanitizer does not count it. Every
 * model, tree and CSV of an input is freed before the input returns.
 *
 * Model text can name files (include, tables, inputs, plugins). The fuzzer
 * must not open /dev/zero or /dev/stdin, nor dlopen whatever it spells:
 * fuzz_model_text_safe() walks the text's scalars with libyaml's event
 * parser (independent of yaml.c, which is what is being tested) and refuses
 * inputs naming absolute paths, "..", /dev, /proc, /sys, or plugins other
 * than by a bare name (which finds only the shipped plugins). Relative
 * paths resolve in tests/fuzz/data/ (read-only seeds: tables, inputs,
 * includes) or in the harness's own temporary folder.
 *
 * Properties checked beyond "no crash, no leak, no hang": a failed load
 * leaves a message; a loaded model's tables and inputs evaluate at every
 * grid point, between them and outside them to values inside the range of
 * their data (tables unless extrapolated linearly) and to NaN for NaN.
 */
#ifndef VTM_FUZZ_H
#define VTM_FUZZ_H

#define _GNU_SOURCE /* memmem, mkdtemp */

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <yaml.h>

#include "internal.h"
#include "units.h"

#ifndef VTM_FUZZ_DATA_DIR
#define VTM_FUZZ_DATA_DIR "tests/fuzz/data"
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Helpers: each harness uses some of them. */
#define FUZZ_FN static __attribute__((unused))

/* A property failed: say which and abort, so that the fuzzer keeps the input. */
#define FUZZ_CHECK(cond, ...)                                                               \
    do {                                                                                    \
        if (!(cond)) {                                                                      \
            fprintf(stderr, "fuzz: %s:%d: check failed: %s: ", __FILE__, __LINE__, #cond);  \
            fprintf(stderr, __VA_ARGS__);                                                   \
            fputc('\n', stderr);                                                            \
            abort();                                                                        \
        }                                                                                   \
    } while (0)

static vtm_ctx *fuzz_the_ctx;

/* The process's one context (built-in types, no plugins). */
FUZZ_FN vtm_ctx *fuzz_ctx(void)
{
    if (!fuzz_the_ctx) {
        fuzz_the_ctx = vtm_ctx_new();
        if (!fuzz_the_ctx) {
            fprintf(stderr, "fuzz: vtm_ctx_new failed\n");
            abort();
        }
    }
    return fuzz_the_ctx;
}

/* The input as a NUL-terminated string (caller frees); NULL when it holds a
 * NUL byte (model text goes through strlen) or on no memory. */
FUZZ_FN char *fuzz_cstring(const uint8_t *data, size_t size)
{
    if (memchr(data, 0, size))
        return NULL;
    char *s = malloc(size + 1);
    if (!s)
        return NULL;
    memcpy(s, data, size);
    s[size] = 0;
    return s;
}

/* Paths the fuzzer must not open: absolute ones, ones that climb out of the model's folder
 * (a type name is tried as NAME.so there), and device, process and sysfs files. */
FUZZ_FN int fuzz_scalar_ok(const char *s, size_t n)
{
    static const char *const banned[] = {"..", "/dev", "/proc", "/sys", NULL};
    if (n && s[0] == '/')
        return 0;
    for (int i = 0; banned[i]; i++)
        if (memmem(s, n, banned[i], strlen(banned[i])))
            return 0;
    return 1;
}

/* A plugin named as the shipped ones are: found only in the plugin folders. */
FUZZ_FN int fuzz_plugin_name_ok(const char *s, size_t n)
{
    if (!n)
        return 0;
    for (size_t i = 0; i < n; i++)
        if (!(s[i] == '_' || (s[i] >= 'a' && s[i] <= 'z') || (s[i] >= 'A' && s[i] <= 'Z') ||
              (s[i] >= '0' && s[i] <= '9')))
            return 0;
    return 1;
}

/* May the model text `text` (len bytes) be loaded? 0: it names an absolute path, "..", a
 * device / process / sysfs file, or a plugin other than by a bare name (a bare name loads
 * only what VTM_PLUGIN_PATH and the installed folder hold: the shipped plugins). The word
 * plugins may appear only as a key of the top-level mapping, its value a name or a list
 * of names, without aliases. */
FUZZ_FN int fuzz_model_text_safe(const char *text, size_t len)
{
    yaml_parser_t p;
    yaml_event_t ev;
    int ok = 1, depth = 0, top_map = 0, top_key = 0;
    int plugins = 0; /* 1: the next node is the plugins value; 2: inside its list */
    if (!yaml_parser_initialize(&p))
        return 0;
    yaml_parser_set_input_string(&p, (const unsigned char *)text, len);
    for (int done = 0; ok && !done;) {
        if (!yaml_parser_parse(&p, &ev))
            break; /* a YAML error: yaml.c stops there too */
        /* a node at depth 1 in the top-level mapping: a key or a value in turn */
        int at_top = top_map && depth == 1 &&
                     (ev.type == YAML_SCALAR_EVENT || ev.type == YAML_ALIAS_EVENT ||
                      ev.type == YAML_SEQUENCE_START_EVENT || ev.type == YAML_MAPPING_START_EVENT);
        int is_key = at_top && top_key;
        if (at_top)
            top_key = !top_key;
        switch (ev.type) {
        case YAML_SCALAR_EVENT: {
            const char *v = (const char *)ev.data.scalar.value;
            size_t n = ev.data.scalar.length;
            /* "plugins" anywhere else (a merge key?) or a shared object: refused */
            int names_plugins = (n == 7 && memcmp(v, "plugins", 7) == 0) || memmem(v, n, ".so", 3);
            if (plugins) {
                ok = fuzz_plugin_name_ok(v, n);
                if (plugins == 1)
                    plugins = 0;
            } else if (is_key && n == 7 && memcmp(v, "plugins", 7) == 0) {
                plugins = 1;
            } else {
                ok = fuzz_scalar_ok(v, n) && !names_plugins;
            }
            break;
        }
        case YAML_ALIAS_EVENT:
            ok = !plugins;
            break;
        case YAML_SEQUENCE_START_EVENT:
        case YAML_MAPPING_START_EVENT:
            if (plugins == 1 && ev.type == YAML_SEQUENCE_START_EVENT)
                plugins = 2;
            else if (plugins)
                ok = 0;
            if (depth == 0 && ev.type == YAML_MAPPING_START_EVENT) {
                top_map = 1;
                top_key = 1;
            }
            depth++;
            break;
        case YAML_SEQUENCE_END_EVENT:
        case YAML_MAPPING_END_EVENT:
            depth--;
            if (plugins == 2 && depth == 1)
                plugins = 0;
            break;
        case YAML_DOCUMENT_START_EVENT:
            depth = 0;
            top_map = 0;
            plugins = 0;
            break;
        default:
            break;
        }
        done = ev.type == YAML_STREAM_END_EVENT;
        yaml_event_delete(&ev);
    }
    yaml_parser_delete(&p);
    return ok;
}

/* A private temporary folder for the harness's files, removed at exit. */
static char fuzz_tmp[64];
static char fuzz_tmp_files[4][96];

FUZZ_FN void fuzz_tmp_cleanup(void)
{
    for (int i = 0; i < 4; i++)
        if (fuzz_tmp_files[i][0])
            unlink(fuzz_tmp_files[i]);
    if (fuzz_tmp[0])
        rmdir(fuzz_tmp);
}

FUZZ_FN const char *fuzz_tmpdir(void)
{
    if (!fuzz_tmp[0]) {
        const char *base = getenv("TMPDIR");
        snprintf(fuzz_tmp, sizeof fuzz_tmp, "%s/vtm-fuzz.XXXXXX",
                 base && *base && strlen(base) < 40 ? base : "/tmp");
        if (!mkdtemp(fuzz_tmp)) {
            perror("fuzz: mkdtemp");
            abort();
        }
        atexit(fuzz_tmp_cleanup);
    }
    return fuzz_tmp;
}

/* Write data into file `name` (slot 0..3) of the temporary folder; returns its path. */
FUZZ_FN const char *fuzz_write_tmp(int slot, const char *name, const void *data,
                                   size_t size)
{
    char *path = fuzz_tmp_files[slot];
    snprintf(path, sizeof fuzz_tmp_files[slot], "%s/%s", fuzz_tmpdir(), name);
    FILE *f = fopen(path, "wb");
    if (!f || (size && fwrite(data, 1, size, f) != size) || fclose(f) != 0) {
        perror("fuzz: writing a temporary file");
        abort();
    }
    return path;
}

/* ---- Properties of a loaded model --------------------------------------------- */

FUZZ_FN void fuzz_range(const double *v, size_t n, double *lo, double *hi)
{
    *lo = INFINITY;
    *hi = -INFINITY;
    for (size_t i = 0; i < n; i++) {
        if (v[i] < *lo)
            *lo = v[i];
        if (v[i] > *hi)
            *hi = v[i];
    }
}

/* Up to 9 probes along an axis: outside both ends, the ends, and points between. */
FUZZ_FN int fuzz_axis_probes(const double *p, int n, double *out)
{
    int k = 0;
    if (n < 1)
        return 0;
    double span = n > 1 ? p[n - 1] - p[0] : 1.0;
    if (!isfinite(span) || span <= 0)
        span = 1.0;
    out[k++] = p[0] - span;
    out[k++] = p[n - 1] + span;
    int step = n > 4 ? n / 4 : 1;
    for (int i = 0; i < n && k < 9; i += step) {
        out[k++] = p[i];
        if (i + 1 < n && k < 9)
            out[k++] = p[i] + 0.5 * (p[i + 1] - p[i]);
    }
    if (k < 9)
        out[k++] = p[n - 1];
    return k;
}

FUZZ_FN void fuzz_check_table(const vtm_table *t)
{
    double px[9], py[9] = {0}, lo, hi, dx, dy;
    FUZZ_CHECK(t->dims == 1 || t->dims == 2, "table %s: dims %d", t->name, t->dims);
    FUZZ_CHECK(t->nx >= 1 && (t->dims == 1 || t->ny >= 1), "table %s: %d x %d", t->name, t->nx,
               t->ny);
    for (int i = 1; i < t->nx; i++)
        FUZZ_CHECK(t->x[i] > t->x[i - 1], "table %s: x not increasing at %d", t->name, i);
    for (int j = 1; t->dims == 2 && j < t->ny; j++)
        FUZZ_CHECK(t->y[j] > t->y[j - 1], "table %s: y not increasing at %d", t->name, j);
    size_t nz = (size_t)t->nx * (size_t)(t->dims == 2 ? t->ny : 1);
    fuzz_range(t->z, nz, &lo, &hi);
    int finite = isfinite(hi - lo) && isfinite(t->x[t->nx - 1] - t->x[0]);
    int nxp = fuzz_axis_probes(t->x, t->nx, px);
    int nyp = t->dims == 2 ? fuzz_axis_probes(t->y, t->ny, py) : 1;
    for (int a = 0; a < nxp; a++)
        for (int b = 0; b < nyp; b++) {
            double z = vtm__table_eval(t, px[a], py[b], &dx, &dy);
            if (!finite || t->extrap == VTM__EXTRAP_LINEAR || !isfinite(px[a]) ||
                !isfinite(py[b]))
                continue;
            /* held (hold, error), a (bi)linear interpolant stays inside its data */
            double tol = 1e-9 * (fabs(lo) + fabs(hi)) + 1e-300;
            FUZZ_CHECK(z >= lo - tol && z <= hi + tol,
                       "table %s (%s) at (%.17g, %.17g) gives %.17g outside [%.17g, %.17g]",
                       t->name, t->dims == 2 ? "2-D" : "1-D", px[a], py[b], z, lo, hi);
        }
    FUZZ_CHECK(isnan(vtm__table_eval(t, NAN, py[0], &dx, &dy)), "table %s: NaN in, not NaN out",
               t->name);
}

FUZZ_FN void fuzz_check_input(const vtm__input *in)
{
    FUZZ_CHECK(in->nt >= 1 && in->ncol >= 1, "input %s: %d samples, %d columns", in->name,
               in->nt, in->ncol);
    for (int i = 1; i < in->nt; i++)
        FUZZ_CHECK(in->t[i] > in->t[i - 1], "input %s: time not increasing at %d", in->name, i);
    double pt[9];
    int np = fuzz_axis_probes(in->t, in->nt, pt);
    for (int k = 0; k < in->ncol; k++) {
        double lo, hi;
        int hint = 0;
        fuzz_range(in->col[k], (size_t)in->nt, &lo, &hi);
        for (int a = 0; a < np; a++) {
            double v = vtm__input_eval(in, k, pt[a], &hint);
            FUZZ_CHECK(hint >= 0 && hint <= (in->nt > 1 ? in->nt - 2 : 0), "input %s: hint %d",
                       in->name, hint);
            if (isfinite(hi - lo) && isfinite(pt[a])) {
                double tol = 1e-9 * (fabs(lo) + fabs(hi)) + 1e-300;
                FUZZ_CHECK(v >= lo - tol && v <= hi + tol,
                           "input %s column %d at t = %.17g gives %.17g outside [%.17g, %.17g]",
                           in->name, k, pt[a], v, lo, hi);
            }
        }
        FUZZ_CHECK(isnan(vtm__input_eval(in, k, NAN, &hint)), "input %s: NaN time", in->name);
    }
}

/* Load model text through the whole model stage (read, check, build once),
 * then probe what it read. Returns the load's status. */
FUZZ_FN vtm_status fuzz_load_model(const char *text, const char *dir)
{
    vtm_ctx *ctx = fuzz_ctx();
    vtm_model *m = NULL;
    if (!fuzz_model_text_safe(text, strlen(text))) {
        if (getenv("VTM_FUZZ_VERBOSE"))
            fprintf(stderr, "fuzz: not loaded (a plugin path, an absolute path, .. or /dev)\n");
        return VTM_EINVAL;
    }
    vtm_status st = vtm_model_load_string(ctx, text, "fuzz.yaml", dir, &m);
    if (getenv("VTM_FUZZ_VERBOSE")) /* what a seed reaches: VTM_FUZZ_VERBOSE=1 */
        fprintf(stderr, "fuzz: model load: %s%s%s\n", vtm_status_name(st), st ? ": " : "",
                st ? vtm_errmsg(ctx) : "");
    if (st != VTM_OK) {
        FUZZ_CHECK(m == NULL, "failed load returned a model");
        FUZZ_CHECK(vtm_errmsg(ctx)[0] != 0, "status %s without a message", vtm_status_name(st));
        FUZZ_CHECK(st != VTM_EINTERNAL, "internal error: %s", vtm_errmsg(ctx));
        return st;
    }
    FUZZ_CHECK(m != NULL, "load succeeded without a model");
    for (int i = 0; i < m->ntables; i++)
        fuzz_check_table(m->tables[i]);
    for (int i = 0; i < m->ninputs; i++)
        fuzz_check_input(m->inputs[i]);
    vtm_model_free(m);
    return st;
}

#endif /* VTM_FUZZ_H */
