/*
 * model.c -- stage 2: the YAML tree of a model file (and of its includes)
 * to a vtm_model: media, tables, inputs, component definitions, outputs and
 * simulation settings. Component parameters stay as YAML nodes here; the
 * build stage reads them through each type's descriptor.
 *
 * Includes are merged in order, then the including file: a later definition
 * of a component replaces an earlier one; a later definition without `type`
 * patches the earlier one key by key (a parameter set).
 */
#include <errno.h>
#include <libgen.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "internal.h"
#include "units.h"

/* Bounds on what one model may make vtm read (each file is at most
 * VTM__MAX_FILE_BYTES, 256 MiB): */
#define MAX_INCLUDE_DEPTH 16                  /* includes inside includes */
#define MAX_INCLUDES 1000                     /* include files read, repeats counted */
#define MAX_MODEL_BYTES ((size_t)1 << 30)     /* all files together: 1 GiB */

static vtm_status fail_at(vtm_model *m, const vtm__ynode *n, const char *fmt, ...) VTM__FMT(3, 4);
static vtm_status fail_at(vtm_model *m, const vtm__ynode *n, const char *fmt, ...)
{
    char buf[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    return vtm__fail(m->ctx, VTM_EMODEL, n ? &n->mark : NULL, "%s", buf);
}

static char *path_join(const char *dir, const char *path)
{
    if (!dir || !*dir || path[0] == '/')
        return vtm__strdup(path);
    return vtm__strfmt("%s/%s", dir, path);
}

static char *dir_of(const char *path)
{
    char *tmp = vtm__strdup(path);
    if (!tmp)
        return NULL;
    char *d = vtm__strdup(dirname(tmp));
    free(tmp);
    return d;
}

/* A file of the model, with the per-file and the per-model caps. NULL with
 * errno (EFBIG: too big). */
static char *read_file(vtm_model *m, const char *path, size_t *len)
{
    size_t left = m->bytes_read < MAX_MODEL_BYTES ? MAX_MODEL_BYTES - m->bytes_read : 0;
    char *text = vtm__read_capped(path, left < VTM__MAX_FILE_BYTES ? left : VTM__MAX_FILE_BYTES,
                                  len);
    if (text)
        m->bytes_read += *len;
    return text;
}

/* Why a file could not be read, for messages. */
static const char *read_error(int err)
{
    return err == EFBIG ? "larger than 256 MiB, the limit of a file vtm reads (or of all the "
                          "model's files together, 1 GiB)"
                        : strerror(err);
}

/* A table or input file, counted against the model's budget. */
static int csv_read(vtm_model *m, const char *path, vtm__csv *csv, char *msg, size_t msgsize)
{
    size_t left = m->bytes_read < MAX_MODEL_BYTES ? MAX_MODEL_BYTES - m->bytes_read : 0;
    int rc = vtm__csv_read_capped(path, left, csv, msg, msgsize);
    if (rc == 0)
        m->bytes_read += csv->bytes;
    return rc;
}

static const char *intern_file(vtm_model *m, const char *path)
{
    for (int i = 0; i < m->nfiles; i++)
        if (strcmp(m->files[i], path) == 0)
            return m->files[i];
    char **f = vtm__grow(m->files, &m->cap_files, m->nfiles + 1, sizeof *f);
    if (!f)
        return NULL;
    m->files = f;
    char *copy = vtm__strdup(path);
    if (copy)
        m->files[m->nfiles++] = copy;
    return copy;
}

static int keep_tree(vtm_model *m, vtm__ynode *t)
{
    vtm__ynode **tr = vtm__grow(m->trees, &m->cap_trees, m->ntrees + 1, sizeof *tr);
    if (!tr)
        return -1;
    m->trees = tr;
    m->trees[m->ntrees++] = t;
    return 0;
}

int vtm__model_comp(const vtm_model *m, const char *name)
{
    return vtm__index_get(&m->comp_ix, name);
}
int vtm__model_input(const vtm_model *m, const char *name)
{
    return vtm__index_get(&m->input_ix, name);
}
int vtm__model_table(const vtm_model *m, const char *name)
{
    return vtm__index_get(&m->table_ix, name);
}
int vtm__model_medium(const vtm_model *m, const char *name)
{
    return vtm__index_get(&m->medium_ix, name);
}

/* A quantity in a fixed SI unit from a scalar node. */
static vtm_status node_quantity(vtm_model *m, const vtm__ynode *n, const char *what,
                                const char *unit, double *v)
{
    char msg[512];
    if (!n || n->kind != VTM__YSCALAR)
        return fail_at(m, n, "%s must be a quantity", what);
    if (vtm__quantity(m->ctx, n->str, unit, v, NULL, 0, msg, sizeof msg) != 0)
        return fail_at(m, n, "%s: %s", what, msg);
    return VTM_OK;
}

vtm_status vtm__check_keys(vtm_ctx *ctx, const vtm__ynode *map, const char *what,
                           const char *const *allowed)
{
    int na = 0;
    while (allowed[na])
        na++;
    for (int i = 0; i < map->n; i++) {
        const vtm__ynode *k = map->keys[i];
        int ok = 0;
        for (int j = 0; j < na; j++)
            ok |= k->kind == VTM__YSCALAR && strcmp(k->str, allowed[j]) == 0;
        if (!ok) {
            const char *near = k->kind == VTM__YSCALAR ? vtm__nearest(k->str, allowed, na) : NULL;
            return vtm__fail(ctx, VTM_EMODEL, &k->mark, "unknown key '%s' in %s%s%s%s",
                             k->kind == VTM__YSCALAR ? k->str : "?", what,
                             near ? " (did you mean '" : "", near ? near : "", near ? "'?)" : "");
        }
    }
    return VTM_OK;
}

/* ---- media ---------------------------------------------------------------- */

/* The property table of a `library:` or `table:` medium into med (kind,
 * name and T_ref set): a library medium's compiled-in CSV, or a user's file
 * relative to the model file. */
static vtm_status read_medium_table(vtm_model *m, vtm_medium *med, const vtm__ynode *lib,
                                    const vtm__ynode *file, const vtm__ynode *molar_mass)
{
    char msg[1024];
    vtm__csv csv = {0};
    const char *pf;
    if (lib) {
        const vtm__media_lib *L = lib->kind == VTM__YSCALAR ? vtm__media_library(lib->str) : NULL;
        if (!L) {
            int nn;
            const char *const *names = vtm__media_library_names(&nn);
            const char *near = lib->kind == VTM__YSCALAR ? vtm__nearest(lib->str, names, nn) : NULL;
            char list[512] = "";
            for (int i = 0; i < nn; i++)
                snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", i ? ", " : "",
                         names[i]);
            return fail_at(m, lib, "medium %s: no library medium '%s'%s%s%s (the library has %s)",
                           med->name, lib->kind == VTM__YSCALAR ? lib->str : "?",
                           near ? " (did you mean '" : "", near ? near : "", near ? "'?)" : "",
                           list);
        }
        if (L->kind != med->kind)
            return fail_at(m, lib, "medium %s: library medium %s is %s, not %s", med->name,
                           L->name, L->kind == VTM_LIQUID ? "a liquid" : "an ideal gas",
                           med->kind == VTM_LIQUID ? "a liquid" : "an ideal gas");
        if (molar_mass)
            return fail_at(m, molar_mass, "medium %s: molar_mass comes from library medium %s; "
                                          "remove it", med->name, L->name);
        if (med->kind == VTM_IDEAL_GAS) {
            med->molar_mass = L->molar_mass;
            med->R = 8.314462618 / med->molar_mass;
        }
        if (vtm__csv_parse(L->file, L->text, strlen(L->text), &csv, msg, sizeof msg) != 0)
            return fail_at(m, lib, "medium %s: library medium %s: %s", med->name, L->name, msg);
        pf = L->file;
    } else {
        if (file->kind != VTM__YSCALAR)
            return fail_at(m, file, "medium %s: table must be a file name", med->name);
        char *path = path_join(m->read_dir ? m->read_dir : m->dir, file->str);
        if (!path)
            return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        if (csv_read(m, path, &csv, msg, sizeof msg) != 0) {
            free(path);
            return fail_at(m, file, "medium %s: %s", med->name, msg);
        }
        pf = intern_file(m, path);
        free(path);
        if (!pf) {
            vtm__csv_free(&csv);
            return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        }
    }
    vtm_status st = vtm__medium_read_csv(m->ctx, med, &csv, pf);
    vtm__csv_free(&csv);
    return st;
}

static vtm_status read_media(vtm_model *m, const vtm__ynode *media)
{
    static const char *const keys[] = {"kind", "rho", "cp", "molar_mass", "library", "table",
                                       "T_ref", NULL};
    if (media->kind != VTM__YMAP)
        return fail_at(m, media, "media must be a mapping of names to media");
    for (int i = 0; i < media->n; i++) {
        const vtm__ynode *k = media->keys[i], *d = media->items[i];
        vtm_status st;
        if (!vtm__is_identifier(k->str))
            return fail_at(m, k, "'%s' is not a valid medium name", k->str);
        if (d->kind != VTM__YMAP)
            return fail_at(m, d, "medium %s must be a mapping", k->str);
        if ((st = vtm__check_keys(m->ctx, d, "a medium", keys)))
            return st;
        vtm_medium med = {0};
        med.name = k->str; /* owned by the tree */
        const vtm__ynode *kind = vtm__ymap_get(d, "kind");
        const vtm__ynode *lib = vtm__ymap_get(d, "library"), *file = vtm__ymap_get(d, "table");
        const vtm__ynode *tref = vtm__ymap_get(d, "T_ref");
        if (!kind || kind->kind != VTM__YSCALAR)
            return fail_at(m, d, "medium %s needs kind: liquid or ideal_gas", k->str);
        if (strcmp(kind->str, "liquid") == 0)
            med.kind = VTM_LIQUID;
        else if (strcmp(kind->str, "ideal_gas") == 0)
            med.kind = VTM_IDEAL_GAS;
        else
            return fail_at(m, kind, "unknown medium kind '%s' (liquid or ideal_gas)", kind->str);
        if (lib && file)
            return fail_at(m, file, "medium %s: give library or table, not both", k->str);
        if (lib || file) {
            /* properties from a table of T; rho and cp at T_ref are its constant fields */
            static const char *const own[] = {"rho", "cp"};
            for (int j = 0; j < 2; j++)
                if (vtm__ymap_get(d, own[j]))
                    return fail_at(m, vtm__ymap_get(d, own[j]), "medium %s: %s comes from its %s; "
                                   "remove it", k->str, own[j], lib ? "library table" : "table");
            med.T_ref = 293.15;
            if (tref) {
                if ((st = node_quantity(m, tref, "T_ref", "K", &med.T_ref)))
                    return st;
                if (!(med.T_ref > 0))
                    return fail_at(m, tref, "T_ref must be above absolute zero");
            }
            const vtm__ynode *mm = vtm__ymap_get(d, "molar_mass");
            if (med.kind == VTM_IDEAL_GAS && !lib) {
                if ((st = node_quantity(m, mm ? mm : d, "molar_mass", "kg/mol", &med.molar_mass)))
                    return st;
                if (!(med.molar_mass > 0))
                    return fail_at(m, mm, "molar_mass must be positive");
                med.R = 8.314462618 / med.molar_mass;
            } else if (med.kind == VTM_LIQUID && mm) {
                return fail_at(m, mm, "medium %s: molar_mass is for an ideal gas", k->str);
            }
            if ((st = read_medium_table(m, &med, lib, file, med.kind == VTM_IDEAL_GAS ? mm : NULL)))
                return st;
        } else {
            if (tref)
                return fail_at(m, tref, "medium %s: T_ref is where a table medium's constant "
                               "properties hold; this medium has constant properties", k->str);
            if (med.kind == VTM_LIQUID) {
                if ((st = node_quantity(m, vtm__ymap_get(d, "rho") ? vtm__ymap_get(d, "rho") : d,
                                        "rho", "kg/m^3", &med.rho)))
                    return st;
                if (!(med.rho > 0))
                    return fail_at(m, vtm__ymap_get(d, "rho"), "rho must be positive");
            } else {
                if ((st = node_quantity(m, vtm__ymap_get(d, "molar_mass") ? vtm__ymap_get(d, "molar_mass") : d,
                                        "molar_mass", "kg/mol", &med.molar_mass)))
                    return st;
                if (!(med.molar_mass > 0))
                    return fail_at(m, vtm__ymap_get(d, "molar_mass"), "molar_mass must be positive");
                med.R = 8.314462618 / med.molar_mass;
            }
            if ((st = node_quantity(m, vtm__ymap_get(d, "cp") ? vtm__ymap_get(d, "cp") : d, "cp",
                                    "J/(kg*K)", &med.cp)))
                return st;
            if (!(med.cp > 0))
                return fail_at(m, vtm__ymap_get(d, "cp"), "cp must be positive");
        }
        int j = vtm__model_medium(m, k->str);
        if (j < 0) {
            vtm_medium *nm = vtm__realloc(m->media, sizeof *nm * (size_t)(m->nmedia + 1));
            vtm__mark *mk = vtm__realloc(m->media_marks, sizeof *mk * (size_t)(m->nmedia + 1));
            if (nm)
                m->media = nm;
            if (mk)
                m->media_marks = mk;
            if (!nm || !mk) {
                vtm__medium_table_free((struct vtm_medium_table *)med.table);
                return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
            }
            j = m->nmedia++;
        } else {
            vtm__medium_table_free((struct vtm_medium_table *)m->media[j].table);
        }
        m->media[j] = med;
        m->media_marks[j] = k->mark;
        if (vtm__index_put(&m->medium_ix, med.name, j))
            return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    return VTM_OK;
}

/* ---- tables ----------------------------------------------------------------- */

/* values: [..] in `unit` (a unit string or NULL for SI numbers) into out[]. */
static vtm_status read_axis(vtm_model *m, const char *tname, const char *axis,
                            const vtm__ynode *spec, double **out, int *n, char *si, size_t sisz)
{
    char msg[512];
    double a = 1, b = 0;
    if (!spec || spec->kind != VTM__YMAP)
        return fail_at(m, spec, "table %s: %s must be {unit: ..., values: [...]}", tname, axis);
    const vtm__ynode *u = vtm__ymap_get(spec, "unit"), *vals = vtm__ymap_get(spec, "values");
    snprintf(si, sisz, "1");
    if (u) {
        if (u->kind != VTM__YSCALAR ||
            vtm__unit_si(m->ctx, u->str, si, sisz, &a, &b, msg, sizeof msg) != 0)
            return fail_at(m, u, "table %s: %s unit: %s", tname, axis, u->kind == VTM__YSCALAR ? msg : "not a unit");
    }
    if (!vals || vals->kind != VTM__YSEQ || vals->n == 0)
        return fail_at(m, vals ? vals : spec, "table %s: %s needs a non-empty list of values",
                       tname, axis);
    if (vals->n < 2)
        return fail_at(m, vals, "table %s: %s has one value; a table needs at least two points "
                                "per axis (for a constant, write the value itself)", tname, axis);
    *n = vals->n;
    *out = vtm__alloc(sizeof **out * (size_t)vals->n);
    if (!*out)
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    for (int i = 0; i < vals->n; i++) {
        double v;
        if (vals->items[i]->kind != VTM__YSCALAR || !vtm__is_number(vals->items[i]->str, &v))
            return fail_at(m, vals->items[i], "table %s: %s value is not a number", tname, axis);
        (*out)[i] = v * a + b;
    }
    return VTM_OK;
}

static vtm_status check_increasing(vtm_model *m, const char *tname, const char *axis,
                                   const double *v, int n, const vtm__ynode *vals,
                                   const vtm__mark *mk)
{
    for (int i = 1; i < n; i++)
        if (!(v[i] > v[i - 1])) {
            if (vals && vals->kind == VTM__YSEQ && i < vals->n)
                return fail_at(m, vals->items[i],
                               "table %s: %s values must increase strictly (value %d, %s, does "
                               "not exceed the one before)",
                               tname, axis, i + 1, vals->items[i]->str);
            return vtm__fail(m->ctx, VTM_EMODEL, mk,
                             "table %s: %s values must increase strictly (row %d)", tname, axis,
                             i + 1);
        }
    return VTM_OK;
}

static vtm_status unit_factor(vtm_model *m, const vtm__ynode *u, const char *tname, double *a,
                              double *b, char *si, size_t sisz)
{
    char msg[512];
    *a = 1;
    *b = 0;
    snprintf(si, sisz, "1");
    if (!u)
        return VTM_OK;
    if (u->kind != VTM__YSCALAR || vtm__unit_si(m->ctx, u->str, si, sisz, a, b, msg, sizeof msg))
        return fail_at(m, u, "table %s: %s", tname, u->kind == VTM__YSCALAR ? msg : "not a unit");
    return VTM_OK;
}

static vtm_status read_table_file(vtm_model *m, vtm_table *t, const vtm__ynode *d,
                                  const vtm__ynode *file)
{
    char msg[1024];
    vtm_status st;
    double ax, bx, ay, by, az, bz;
    const vtm__ynode *zu = vtm__ymap_get(d, "z_unit");
    if ((st = unit_factor(m, vtm__ymap_get(d, "x_unit"), t->name, &ax, &bx, t->xunit, sizeof t->xunit)))
        return st;
    if ((st = unit_factor(m, vtm__ymap_get(d, "y_unit"), t->name, &ay, &by, t->yunit, sizeof t->yunit)))
        return st;
    if ((st = unit_factor(m, zu, t->name, &az, &bz, t->unit, sizeof t->unit)))
        return st;
    char *path = path_join(m->read_dir ? m->read_dir : m->dir, file->str);
    vtm__csv csv = {0};
    if (!path)
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    if (csv_read(m, path, &csv, msg, sizeof msg) != 0) {
        free(path);
        return fail_at(m, file, "table %s: %s", t->name, msg);
    }
    const char *pf = intern_file(m, path);
    free(path);
    st = VTM_OK;
    if (!pf) {
        vtm__csv_free(&csv);
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    t->dims = zu ? 2 : 1;
    if (csv.nrows < 2) {
        st = fail_at(m, file, "table %s: file %s has no data rows", t->name, file->str);
        goto done;
    }
    int ny = t->dims == 2 ? csv.nfields[0] - 1 : 1;
    int nx = csv.nrows - 1;
    if (ny < 1) {
        st = fail_at(m, file, "table %s: the first row of %s must hold a label and the y values",
                     t->name, file->str);
        goto done;
    }
    if (nx < 2 || (t->dims == 2 && ny < 2)) {
        vtm__mark mk = {pf, csv.line[nx < 2 ? 1 : 0], nx < 2 ? 1 : 2};
        st = vtm__fail(m->ctx, VTM_EMODEL, &mk,
                       "table %s: one %s value in %s; a table needs at least two points per axis",
                       t->name, nx < 2 ? "x" : "y", file->str);
        goto done;
    }
    t->nx = nx;
    t->ny = t->dims == 2 ? ny : 0;
    t->x = vtm__alloc(sizeof(double) * (size_t)nx);
    t->y = vtm__alloc(sizeof(double) * (size_t)ny);
    t->z = vtm__alloc(sizeof(double) * (size_t)nx * (size_t)ny);
    if (!t->x || !t->y || !t->z) {
        st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        goto done;
    }
    if (t->dims == 2)
        for (int j = 0; j < ny; j++) {
            double v;
            if (!vtm__is_number(csv.cell[0][j + 1], &v)) {
                vtm__mark mk = {pf, csv.line[0], j + 2};
                st = vtm__fail(m->ctx, VTM_EMODEL, &mk, "table %s: y value '%s' is not a number",
                               t->name, csv.cell[0][j + 1]);
                goto done;
            }
            t->y[j] = v * ay + by;
        }
    for (int i = 0; i < nx; i++) {
        int r = i + 1;
        int want = t->dims == 2 ? ny + 1 : 2;
        vtm__mark mk = {pf, csv.line[r], 1};
        if (csv.nfields[r] != want) {
            st = vtm__fail(m->ctx, VTM_EMODEL, &mk, "table %s: row has %d fields, expected %d",
                           t->name, csv.nfields[r], want);
            goto done;
        }
        double v;
        for (int c = 0; c < want; c++) {
            if (!vtm__is_number(csv.cell[r][c], &v)) {
                mk.col = c + 1;
                st = vtm__fail(m->ctx, VTM_EMODEL, &mk, "table %s: '%s' is not a number", t->name,
                               csv.cell[r][c]);
                goto done;
            }
            if (c == 0)
                t->x[i] = v * ax + bx;
            else
                t->z[(size_t)i * (size_t)ny + (size_t)(c - 1)] = v * (t->dims == 2 ? az : ay) +
                                                                 (t->dims == 2 ? bz : by);
        }
        if (i > 0 && !(t->x[i] > t->x[i - 1])) {
            st = vtm__fail(m->ctx, VTM_EMODEL, &mk, "table %s: x values must increase strictly",
                           t->name);
            goto done;
        }
    }
    if (t->dims == 1)
        snprintf(t->unit, sizeof t->unit, "%s", t->yunit);
    if (t->dims == 2)
        for (int j = 1; j < ny; j++)
            if (!(t->y[j] > t->y[j - 1])) {
                vtm__mark mk = {pf, csv.line[0], j + 2};
                st = vtm__fail(m->ctx, VTM_EMODEL, &mk,
                               "table %s: y values must increase strictly", t->name);
                goto done;
            }
done:
    vtm__csv_free(&csv);
    return st;
}

/* Keep the units a table was written in, for messages in those units. */
static void keep_written_units(vtm_model *m, vtm_table *t, const vtm__ynode *d, int file)
{
    const vtm__ynode *u[3];
    char *text[3] = {t->xtext, t->ytext, t->ztext};
    double *a[3] = {&t->xa, &t->ya, &t->za}, *b[3] = {&t->xb, &t->yb, &t->zb};
    for (int k = 0; k < 3; k++) {
        static const char *const fkey[3] = {"x_unit", "y_unit", "z_unit"};
        static const char *const akey[3] = {"x", "y", "z"};
        const vtm__ynode *axis = file ? NULL : vtm__ymap_get(d, akey[k]);
        u[k] = file ? vtm__ymap_get(d, fkey[k]) : axis && axis->kind == VTM__YMAP ? vtm__ymap_get(axis, "unit") : NULL;
    }
    if (t->dims == 1) { /* 1-D: y holds the values */
        u[2] = u[1];
        u[1] = NULL;
    }
    for (int k = 0; k < 3; k++) {
        char si[64], msg[128];
        *a[k] = 1;
        *b[k] = 0;
        text[k][0] = 0;
        if (u[k] && u[k]->kind == VTM__YSCALAR &&
            vtm__unit_si(m->ctx, u[k]->str, si, sizeof si, a[k], b[k], msg, sizeof msg) == 0)
            snprintf(text[k], 64, "%s", u[k]->str);
    }
}

static vtm_status read_tables(vtm_model *m, const vtm__ynode *tabs)
{
    static const char *const keys[] = {"x", "y", "z", "file", "x_unit", "y_unit", "z_unit",
                                       "extrapolation", "description", NULL};
    if (tabs->kind != VTM__YMAP)
        return fail_at(m, tabs, "tables must be a mapping of names to tables");
    for (int i = 0; i < tabs->n; i++) {
        const vtm__ynode *k = tabs->keys[i], *d = tabs->items[i];
        vtm_status st;
        if (!vtm__is_identifier(k->str))
            return fail_at(m, k, "'%s' is not a valid table name", k->str);
        if (d->kind != VTM__YMAP)
            return fail_at(m, d, "table %s must be a mapping", k->str);
        if ((st = vtm__check_keys(m->ctx, d, "a table", keys)))
            return st;
        vtm_table *t = vtm__alloc(sizeof *t);
        if (!t)
            return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        t->name = vtm__strdup(k->str);
        t->mark = k->mark;
        if (!t->name) {
            vtm__table_free(t);
            return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        }
        /* replace an earlier table of the same name, else append */
        int j = vtm__model_table(m, k->str);
        vtm_table *old = NULL; /* freed once the index holds the new name */
        if (j >= 0) {
            old = m->tables[j];
        } else {
            vtm_table **nt = vtm__realloc(m->tables, sizeof *nt * (size_t)(m->ntables + 1));
            if (!nt) {
                vtm__table_free(t);
                return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
            }
            m->tables = nt;
            j = m->ntables++;
        }
        m->tables[j] = t;
        int full = vtm__index_put(&m->table_ix, t->name, j);
        vtm__table_free(old);
        if (full)
            return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        const vtm__ynode *ex = vtm__ymap_get(d, "extrapolation");
        if (ex) {
            if (ex->kind == VTM__YSCALAR && strcmp(ex->str, "hold") == 0)
                t->extrap = VTM__EXTRAP_HOLD;
            else if (ex->kind == VTM__YSCALAR && strcmp(ex->str, "linear") == 0)
                t->extrap = VTM__EXTRAP_LINEAR;
            else if (ex->kind == VTM__YSCALAR && strcmp(ex->str, "error") == 0)
                t->extrap = VTM__EXTRAP_ERROR;
            else
                return fail_at(m, ex, "table %s: extrapolation must be hold, linear or error",
                               k->str);
        }
        const vtm__ynode *file = vtm__ymap_get(d, "file");
        /* a table is read from a file or written out, not both (the values were ignored);
         * the units of a written table go with its axes */
        static const char *const only_inline[] = {"x", "y", "z", NULL},
                                 *const only_file[] = {"x_unit", "y_unit", "z_unit", NULL};
        for (const char *const *w = file ? only_inline : only_file; *w; w++) {
            const vtm__ynode *c = vtm__ymap_get(d, *w);
            if (c)
                return fail_at(m, c, file ? "table %s: %s is given with file: a table comes "
                                            "from a file or from its values, not both"
                                          : "table %s: %s belongs to a table file; a table "
                                            "written out gives its unit as {unit: ..., values: ...}",
                               k->str, *w);
        }
        if (file) {
            if (file->kind != VTM__YSCALAR)
                return fail_at(m, file, "table %s: file must be a path", k->str);
            if ((st = read_table_file(m, t, d, file)))
                return st;
            keep_written_units(m, t, d, 1);
            continue;
        }
        const vtm__ynode *x = vtm__ymap_get(d, "x"), *y = vtm__ymap_get(d, "y"),
                         *z = vtm__ymap_get(d, "z");
        if (!x || !y)
            return fail_at(m, d, "table %s needs x and y (and z for a 2-D table), or a file",
                           k->str);
        int nx, ny;
        if ((st = read_axis(m, k->str, "x", x, &t->x, &nx, t->xunit, sizeof t->xunit)))
            return st;
        if ((st = check_increasing(m, k->str, "x", t->x, nx, vtm__ymap_get(x, "values"), &x->mark)))
            return st;
        t->nx = nx;
        if (!z) {
            t->dims = 1;
            if ((st = read_axis(m, k->str, "y", y, &t->z, &ny, t->unit, sizeof t->unit)))
                return st;
            if (ny != nx)
                return fail_at(m, vtm__ymap_get(y, "values"),
                               "table %s: %d y values for %d x values", k->str, ny, nx);
            keep_written_units(m, t, d, 0);
            continue;
        }
        t->dims = 2;
        if ((st = read_axis(m, k->str, "y", y, &t->y, &ny, t->yunit, sizeof t->yunit)))
            return st;
        if ((st = check_increasing(m, k->str, "y", t->y, ny, vtm__ymap_get(y, "values"), &y->mark)))
            return st;
        t->ny = ny;
        /* z: rows are x, columns y */
        const vtm__ynode *zu = vtm__ymap_get(z, "unit"), *zv = vtm__ymap_get(z, "values");
        double a, b;
        if ((st = unit_factor(m, zu, k->str, &a, &b, t->unit, sizeof t->unit)))
            return st;
        if (!zv || zv->kind != VTM__YSEQ || zv->n != nx)
            return fail_at(m, zv ? zv : z, "table %s: z must have %d rows (one per x value)",
                           k->str, nx);
        t->z = vtm__alloc(sizeof(double) * (size_t)nx * (size_t)ny);
        if (!t->z)
            return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        for (int r = 0; r < nx; r++) {
            const vtm__ynode *row = zv->items[r];
            if (row->kind != VTM__YSEQ || row->n != ny)
                return fail_at(m, row, "table %s: z row %d must have %d values (one per y value)",
                               k->str, r + 1, ny);
            for (int c = 0; c < ny; c++) {
                double v;
                if (row->items[c]->kind != VTM__YSCALAR || !vtm__is_number(row->items[c]->str, &v))
                    return fail_at(m, row->items[c], "table %s: z value is not a number", k->str);
                t->z[(size_t)r * (size_t)ny + (size_t)c] = v * a + b;
            }
        }
        keep_written_units(m, t, d, 0);
    }
    return VTM_OK;
}

/* ---- inputs --------------------------------------------------------------- */

static vtm_status input_column_spec(vtm_model *m, const char *iname, const vtm__ynode *spec,
                                    const vtm__csv *csv, const char *file, int *col, double *a,
                                    double *b, char *si, size_t sisz)
{
    char msg[512];
    const vtm__ynode *cn = spec, *u = NULL;
    if (spec->kind == VTM__YMAP) {
        cn = vtm__ymap_get(spec, "column");
        u = vtm__ymap_get(spec, "unit");
    }
    if (!cn || cn->kind != VTM__YSCALAR)
        return fail_at(m, spec, "input %s: a column is {column: NAME, unit: UNIT}", iname);
    *col = vtm__csv_column(csv, cn->str);
    if (*col < 0) {
        const char *near = vtm__nearest(cn->str, (const char *const *)csv->cell[0], csv->nfields[0]);
        return fail_at(m, cn, "input %s: no column '%s' in %s%s%s%s", iname, cn->str, file,
                       near ? " (did you mean '" : "", near ? near : "", near ? "'?)" : "");
    }
    *a = 1;
    *b = 0;
    snprintf(si, sisz, "1");
    if (u && (u->kind != VTM__YSCALAR || vtm__unit_si(m->ctx, u->str, si, sisz, a, b, msg, sizeof msg)))
        return fail_at(m, u, "input %s: %s", iname, u->kind == VTM__YSCALAR ? msg : "not a unit");
    return VTM_OK;
}

static vtm_status read_input(vtm_model *m, const vtm__ynode *k, const vtm__ynode *d)
{
    static const char *const keys[] = {"file", "time", "columns", "interpolation", "description", NULL};
    char msg[1024];
    vtm_status st;
    if (!vtm__is_identifier(k->str))
        return fail_at(m, k, "'%s' is not a valid input name", k->str);
    if (d->kind != VTM__YMAP)
        return fail_at(m, d, "input %s must be a mapping", k->str);
    if ((st = vtm__check_keys(m->ctx, d, "an input", keys)))
        return st;
    const vtm__ynode *file = vtm__ymap_get(d, "file"), *time = vtm__ymap_get(d, "time"),
                     *cols = vtm__ymap_get(d, "columns"), *ip = vtm__ymap_get(d, "interpolation");
    if (!file || file->kind != VTM__YSCALAR)
        return fail_at(m, d, "input %s needs file: PATH", k->str);
    if (!cols || cols->kind != VTM__YMAP || cols->n == 0)
        return fail_at(m, cols ? cols : d, "input %s needs columns: {NAME: {column: ..., unit: ...}}",
                       k->str);
    vtm__input *in = vtm__alloc(sizeof *in);
    if (!in)
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    int j = vtm__model_input(m, k->str);
    vtm__input *old = NULL; /* freed once the index holds the new name */
    if (j >= 0) {
        old = m->inputs[j];
    } else {
        vtm__input **ni = vtm__realloc(m->inputs, sizeof *ni * (size_t)(m->ninputs + 1));
        if (!ni) {
            free(in);
            return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        }
        m->inputs = ni;
        j = m->ninputs++;
    }
    m->inputs[j] = in;
    in->name = vtm__strdup(k->str);
    int full = !in->name || vtm__index_put(&m->input_ix, in->name, j);
    vtm__input_free(old);
    if (full)
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    in->mark = k->mark;
    if (ip) {
        if (ip->kind == VTM__YSCALAR && strcmp(ip->str, "linear") == 0)
            in->interp = VTM__INTERP_LINEAR;
        else if (ip->kind == VTM__YSCALAR && (strcmp(ip->str, "previous") == 0 ||
                                              strcmp(ip->str, "hold") == 0))
            in->interp = VTM__INTERP_PREVIOUS;
        else
            return fail_at(m, ip, "input %s: interpolation must be linear or previous", k->str);
    }
    char *path = path_join(m->read_dir ? m->read_dir : m->dir, file->str);
    if (!path)
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    vtm__csv csv = {0};
    if (csv_read(m, path, &csv, msg, sizeof msg) != 0) {
        free(path);
        return fail_at(m, file, "input %s: %s", k->str, msg);
    }
    const char *pf = intern_file(m, path);
    free(path);
    st = VTM_OK;
    if (!pf) {
        st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        goto done;
    }
    if (csv.nrows < 2) {
        st = fail_at(m, file, "input %s: %s has no data rows", k->str, file->str);
        goto done;
    }
    {   /* a column name twice in the header: which one would a model mean? */
        vtm__index hx = {0};
        for (int c = 0; c < csv.nfields[0] && !st; c++) {
            int first = vtm__index_get(&hx, csv.cell[0][c]);
            vtm__mark mk = {pf, csv.line[0], c + 1};
            if (first >= 0)
                st = vtm__fail(m->ctx, VTM_EMODEL, &mk,
                               "input %s: column '%s' is in the header twice (fields %d and %d)",
                               k->str, csv.cell[0][c], first + 1, c + 1);
            else if (vtm__index_put(&hx, csv.cell[0][c], c))
                st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        }
        vtm__index_free(&hx);
        if (st)
            goto done;
    }
    int tcol = -1;
    double ta = 1, tb = 0;
    char tsi[64];
    if (time) {
        if ((st = input_column_spec(m, k->str, time, &csv, file->str, &tcol, &ta, &tb, tsi, sizeof tsi)))
            goto done;
        if (strcmp(tsi, "s") != 0 && strcmp(tsi, "1") != 0) {
            st = fail_at(m, time, "input %s: the time column's unit must be a time, not %s", k->str,
                         tsi);
            goto done;
        }
    } else if ((tcol = vtm__csv_column(&csv, "time")) < 0) {
        st = fail_at(m, d, "input %s: no time: {column: ..., unit: s} and no column 'time'", k->str);
        goto done;
    }
    in->ncol = cols->n;
    in->nt = csv.nrows - 1;
    in->t = vtm__alloc(sizeof(double) * (size_t)in->nt);
    in->col = vtm__alloc(sizeof(double *) * (size_t)in->ncol);
    in->colname = vtm__alloc(sizeof(char *) * (size_t)in->ncol);
    in->unit = vtm__alloc(sizeof *in->unit * (size_t)in->ncol);
    int *cidx = vtm__alloc(sizeof(int) * (size_t)in->ncol);
    double *ca = vtm__alloc(sizeof(double) * (size_t)in->ncol),
           *cb = vtm__alloc(sizeof(double) * (size_t)in->ncol);
    if (!in->t || !in->col || !in->colname || !in->unit || !cidx || !ca || !cb) {
        st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        goto done2;
    }
    for (int c = 0; c < in->ncol; c++) {
        if (!vtm__is_identifier(cols->keys[c]->str)) {
            st = fail_at(m, cols->keys[c], "'%s' is not a valid column name", cols->keys[c]->str);
            goto done2;
        }
        in->colname[c] = vtm__strdup(cols->keys[c]->str);
        in->col[c] = vtm__alloc(sizeof(double) * (size_t)in->nt);
        if (!in->colname[c] || !in->col[c]) {
            st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
            goto done2;
        }
        if ((st = input_column_spec(m, k->str, cols->items[c], &csv, file->str, &cidx[c], &ca[c],
                                    &cb[c], in->unit[c], sizeof in->unit[c])))
            goto done2;
    }
    for (int r = 1; r < csv.nrows; r++) {
        int i = r - 1;
        vtm__mark mk = {pf, csv.line[r], 1};
        double v;
        /* a row longer or shorter than the header: its fields no longer line up with
         * the names (a stray comma shifts every column after it) */
        if (csv.nfields[r] != csv.nfields[0]) {
            mk.col = (csv.nfields[r] < csv.nfields[0] ? csv.nfields[r] : csv.nfields[0]) + 1;
            st = vtm__fail(m->ctx, VTM_EMODEL, &mk,
                           "input %s: row %d has %d fields, the header %d", k->str, r,
                           csv.nfields[r], csv.nfields[0]);
            goto done2;
        }
        if (tcol >= csv.nfields[r] || !vtm__is_number(csv.cell[r][tcol], &v) || isnan(v)) {
            mk.col = tcol + 1;
            st = vtm__fail(m->ctx, VTM_EMODEL, &mk, "input %s: time '%s' in row %d is not a number",
                           k->str, tcol < csv.nfields[r] ? csv.cell[r][tcol] : "", r);
            goto done2;
        }
        in->t[i] = v * ta + tb;
        if (i > 0 && !(in->t[i] > in->t[i - 1])) {
            mk.col = tcol + 1;
            st = vtm__fail(m->ctx, VTM_EMODEL, &mk,
                           "input %s: time %g in row %d does not increase (previous %g)", k->str,
                           in->t[i], r, in->t[i - 1]);
            goto done2;
        }
        for (int c = 0; c < in->ncol; c++) {
            int f = cidx[c];
            if (f >= csv.nfields[r] || !vtm__is_number(csv.cell[r][f], &v) || isnan(v)) {
                mk.col = f + 1;
                st = vtm__fail(m->ctx, VTM_EMODEL, &mk,
                               "input %s: column %s in row %d is '%s', not a number", k->str,
                               csv.cell[0][f], r, f < csv.nfields[r] ? csv.cell[r][f] : "");
                goto done2;
            }
            in->col[c][i] = v * ca[c] + cb[c];
        }
    }
done2:
    free(cidx);
    free(ca);
    free(cb);
done:
    vtm__csv_free(&csv);
    return st;
}

/* ---- components ----------------------------------------------------------- */

static vtm_status read_components(vtm_model *m, const vtm__ynode *comps)
{
    if (comps->kind != VTM__YMAP)
        return fail_at(m, comps, "components must be a mapping of names to components");
    for (int i = 0; i < comps->n; i++) {
        const vtm__ynode *k = comps->keys[i], *d = comps->items[i];
        if (k->kind != VTM__YSCALAR || !vtm__is_identifier(k->str))
            return fail_at(m, k, "'%s' is not a valid component name (a letter, then letters, "
                                 "digits or _)",
                           k->kind == VTM__YSCALAR ? k->str : "?");
        if (!strcmp(k->str, "time"))
            return fail_at(m, k, "'time' is not a valid component name: a reference 'time' "
                                 "means the simulation time");
        if (d->kind != VTM__YMAP)
            return fail_at(m, d, "component %s must be a mapping with a type", k->str);
        if (vtm__model_input(m, k->str) >= 0)
            return fail_at(m, k, "component %s has the name of an input", k->str);
        const vtm__ynode *type = vtm__ymap_get(d, "type");
        int j = vtm__model_comp(m, k->str);
        if (!type && j >= 0) {
            /* a patch: its keys override the earlier definition's */
            vtm__compdef *c = &m->comps[j];
            if (c->npatches >= VTM__MAX_PATCHES)
                return fail_at(m, k, "component %s is patched more than %d times", k->str,
                               VTM__MAX_PATCHES);
            c->patches[c->npatches++] = (vtm__ynode *)d;
            continue;
        }
        if (!type || type->kind != VTM__YSCALAR)
            return fail_at(m, d, "component %s needs a type", k->str);
        const vtm_type *t = vtm__find_type(m->ctx, type->str);
        char *plugin = t ? NULL : vtm__plugin_with_type(type->str, m->dir);
        if (plugin) {
            /* a model names its plugins: say which one has the type */
            const char *base = strrchr(plugin, '/') ? strrchr(plugin, '/') + 1 : plugin;
            size_t len = strlen(base);
            vtm_status st = fail_at(m, type, "component type '%s' of %s is in plugin %.*s (%s): "
                                    "add `plugins: [%.*s]` to the model", type->str, k->str,
                                    (int)(len > 3 ? len - 3 : len), base, plugin,
                                    (int)(len > 3 ? len - 3 : len), base);
            free(plugin);
            return st;
        }
        if (!t) {
            const char **names = vtm__alloc(sizeof *names * (size_t)(m->ctx->reg.ntypes + 1));
            for (int q = 0; names && q < m->ctx->reg.ntypes; q++)
                names[q] = m->ctx->reg.types[q]->name;
            const char *near = names ? vtm__nearest(type->str, names, m->ctx->reg.ntypes) : NULL;
            vtm_status st = fail_at(m, type, "unknown component type '%s' of %s%s%s%s", type->str,
                                    k->str, near ? " (did you mean '" : "", near ? near : "",
                                    near ? "'?)" : "; `vtm types` lists them");
            free(names);
            return st;
        }
        if (j < 0) {
            vtm__compdef *nc = vtm__grow(m->comps, &m->cap_comps, m->ncomps + 1, sizeof *nc);
            if (!nc)
                return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
            m->comps = nc;
            m->comps[m->ncomps].name = vtm__strdup(k->str);
            if (!m->comps[m->ncomps].name)
                return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
            j = m->ncomps++;
            if (vtm__index_put(&m->comp_ix, m->comps[j].name, j))
                return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        }
        m->comps[j].type = t;
        m->comps[j].def = (vtm__ynode *)d;
        m->comps[j].npatches = 0;
        m->comps[j].mark = k->mark;
        m->comps[j].type_mark = type->mark;
    }
    return VTM_OK;
}

/* ---- outputs and simulation ----------------------------------------------- */

static vtm_status read_outputs(vtm_model *m, const vtm__ynode *o)
{
    static const char *const okeys[] = {"traces", "energy", NULL};
    static const char *const tkeys[] = {"file", "interval", "variables", "max_rows", NULL};
    static const char *const ekeys[] = {"file", NULL};
    vtm_status st;
    if (o->kind != VTM__YMAP)
        return fail_at(m, o, "outputs must be a mapping");
    if ((st = vtm__check_keys(m->ctx, o, "outputs", okeys)))
        return st;
    const vtm__ynode *tr = vtm__ymap_get(o, "traces"), *en = vtm__ymap_get(o, "energy");
    if (tr) {
        if (tr->kind != VTM__YMAP)
            return fail_at(m, tr, "traces must be a mapping");
        if ((st = vtm__check_keys(m->ctx, tr, "traces", tkeys)))
            return st;
        const vtm__ynode *f = vtm__ymap_get(tr, "file"), *iv = vtm__ymap_get(tr, "interval"),
                         *vars = vtm__ymap_get(tr, "variables");
        m->traces_mark = tr->mark;
        if (f) {
            if (f->kind != VTM__YSCALAR)
                return fail_at(m, f, "traces file must be a path");
            free(m->trace_file);
            if (!(m->trace_file = vtm__strdup(f->str)))
                return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
            m->trace_file_mark = f->mark;
        }
        m->trace_interval = 1.0;
        if (iv && (st = node_quantity(m, iv, "interval", "s", &m->trace_interval)))
            return st;
        if (!(m->trace_interval > 0))
            return fail_at(m, iv, "interval must be positive");
        m->interval_mark = iv ? iv->mark : tr->mark;
        const vtm__ynode *mr = vtm__ymap_get(tr, "max_rows");
        if (mr && ((st = node_quantity(m, mr, "max_rows", "1", &m->max_rows)) ||
                   !(m->max_rows >= 1) || m->max_rows != floor(m->max_rows)))
            return st ? st : fail_at(m, mr, "max_rows must be a whole number of rows, at least 1");
        for (int i = 0; i < m->ntrace_vars; i++) {
            free(m->trace_vars[i].name);
            free(m->trace_vars[i].unit);
        }
        free(m->trace_vars);
        m->trace_vars = NULL;
        m->ntrace_vars = 0;
        m->trace_all = 0;
        if (!vars || (vars->kind == VTM__YSCALAR && strcmp(vars->str, "all") == 0)) {
            m->trace_all = 1;
        } else if (vars->kind == VTM__YSEQ) {
            m->trace_vars = vtm__alloc(sizeof *m->trace_vars * (size_t)(vars->n + 1));
            if (!m->trace_vars)
                return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
            for (int i = 0; i < vars->n; i++) {
                const vtm__ynode *v = vars->items[i], *name = v, *unit = NULL;
                if (v->kind == VTM__YMAP) {
                    static const char *const vkeys[] = {"var", "unit", NULL};
                    if ((st = vtm__check_keys(m->ctx, v, "a trace variable", vkeys)))
                        return st;
                    name = vtm__ymap_get(v, "var");
                    unit = vtm__ymap_get(v, "unit");
                }
                if (!name || name->kind != VTM__YSCALAR)
                    return fail_at(m, v, "a trace variable is NAME or {var: NAME, unit: UNIT}");
                vtm__trace_var *tv = &m->trace_vars[m->ntrace_vars++];
                tv->name = vtm__strdup(name->str);
                tv->unit = unit && unit->kind == VTM__YSCALAR ? vtm__strdup(unit->str) : NULL;
                if (!tv->name || (unit && unit->kind == VTM__YSCALAR && !tv->unit))
                    return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
                tv->mark = name->mark;
            }
        } else {
            return fail_at(m, vars, "variables must be a list or 'all'");
        }
    }
    if (en) {
        if (en->kind != VTM__YMAP)
            return fail_at(m, en, "energy must be a mapping {file: PATH}");
        if ((st = vtm__check_keys(m->ctx, en, "energy", ekeys)))
            return st;
        const vtm__ynode *f = vtm__ymap_get(en, "file");
        if (!f || f->kind != VTM__YSCALAR)
            return fail_at(m, en, "energy needs file: PATH");
        free(m->energy_file);
        if (!(m->energy_file = vtm__strdup(f->str)))
            return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        m->energy_file_mark = f->mark;
    }
    return VTM_OK;
}

/* A scalar that is one of `names` (index), or an error at the node. */
static int node_choice(vtm_model *m, const vtm__ynode *n, const char *what,
                       const char *const *names, int *out)
{
    if (n->kind == VTM__YSCALAR)
        for (int i = 0; names[i]; i++)
            if (!strcmp(n->str, names[i])) {
                *out = i;
                return 0;
            }
    char list[128] = "";
    for (int i = 0; names[i]; i++)
        snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", i ? " or " : "",
                 names[i]);
    fail_at(m, n, "unknown %s '%s' (%s)", what, n->kind == VTM__YSCALAR ? n->str : "?", list);
    return -1;
}

/* The fixed-step solver's keys (fixed.c): solver: fixed with step (> 0),
 * method (euler, bdf2), newton (iterations per step), refactor_every (steps;
 * 0: only when Newton does not converge or after an event), nonconverged
 * (accept, the real-time default, or fail). */
static vtm_status read_fixed(vtm_model *m, const vtm__ynode *s)
{
    static const char *const solvers[] = {"adaptive", "fixed", NULL};
    static const char *const methods[] = {"euler", "bdf2", NULL};
    static const char *const onfail[] = {"accept", "fail", NULL};
    static const char *const only[] = {"step", "method", "newton", "refactor_every",
                                       "nonconverged", NULL};
    const vtm__ynode *n;
    vtm_status st;
    int solver = 0;
    if ((n = vtm__ymap_get(s, "solver")) && node_choice(m, n, "solver", solvers, &solver))
        return VTM_EMODEL;
    if (!solver) {
        for (int i = 0; only[i]; i++)
            if ((n = vtm__ymap_get(s, only[i])))
                return fail_at(m, n, "%s is a setting of the fixed-step solver: add solver: fixed",
                               only[i]);
        return VTM_OK;
    }
    if (!(n = vtm__ymap_get(s, "step")))
        return fail_at(m, vtm__ymap_get(s, "solver"), "solver: fixed needs a step (e.g. step: \"1 ms\")");
    if ((st = node_quantity(m, n, "step", "s", &m->fixed_step)))
        return st;
    if (!(m->fixed_step > 0) || !isfinite(m->fixed_step))
        return fail_at(m, n, "step must be positive, not %g s", m->fixed_step);
    if ((n = vtm__ymap_get(s, "method")) && node_choice(m, n, "method", methods, &m->fixed_method))
        return VTM_EMODEL;
    if ((n = vtm__ymap_get(s, "nonconverged")) &&
        node_choice(m, n, "nonconverged", onfail, &m->fixed_fail))
        return VTM_EMODEL;
    if ((n = vtm__ymap_get(s, "newton"))) {
        if ((st = node_quantity(m, n, "newton", "1", &m->fixed_newton)))
            return st;
        if (!(m->fixed_newton >= 1 && m->fixed_newton <= 100) ||
            m->fixed_newton != floor(m->fixed_newton))
            return fail_at(m, n, "newton must be a whole number of iterations from 1 to 100, not %g",
                           m->fixed_newton);
    }
    if ((n = vtm__ymap_get(s, "refactor_every"))) {
        if ((st = node_quantity(m, n, "refactor_every", "1", &m->fixed_refactor)))
            return st;
        if (!(m->fixed_refactor >= 0) || m->fixed_refactor != floor(m->fixed_refactor))
            return fail_at(m, n, "refactor_every must be a whole number of steps (0: never), not %g",
                           m->fixed_refactor);
    }
    return VTM_OK;
}

static vtm_status read_simulation(vtm_model *m, const vtm__ynode *s)
{
    static const char *const keys[] = {"start",  "stop",   "rtol",           "atol",
                                       "max_step", "solver", "step",          "method",
                                       "newton", "refactor_every", "nonconverged", "reduce", NULL};
    vtm_status st;
    if (s->kind != VTM__YMAP)
        return fail_at(m, s, "simulation must be a mapping");
    if ((st = vtm__check_keys(m->ctx, s, "simulation", keys)))
        return st;
    const vtm__ynode *n;
    if ((n = vtm__ymap_get(s, "start")) && (st = node_quantity(m, n, "start", "s", &m->start)))
        return st;
    if ((n = vtm__ymap_get(s, "stop"))) {
        if ((st = node_quantity(m, n, "stop", "s", &m->stop)))
            return st;
        m->has_stop = 1;
    }
    /* each value is refused at its own place: rtol is a fraction (1 would accept any
     * answer), atol positive, max_step positive or 0 (no limit; IDAS takes a negative
     * one as an error only when it is set, so it must not pass silently) */
    if ((n = vtm__ymap_get(s, "rtol"))) {
        if ((st = node_quantity(m, n, "rtol", "1", &m->rtol)))
            return st;
        if (!(m->rtol > 0 && m->rtol < 1))
            return fail_at(m, n, "rtol must be above 0 and below 1, not %g", m->rtol);
    }
    if ((n = vtm__ymap_get(s, "atol"))) {
        if ((st = node_quantity(m, n, "atol", "1", &m->atol)))
            return st;
        if (!(m->atol > 0))
            return fail_at(m, n, "atol must be positive, not %g", m->atol);
    }
    if ((n = vtm__ymap_get(s, "max_step"))) {
        if ((st = node_quantity(m, n, "max_step", "s", &m->max_step)))
            return st;
        if (!(m->max_step >= 0))
            return fail_at(m, n, "max_step must be positive (or 0: no limit), not %g s",
                           m->max_step);
    }
    if ((n = vtm__ymap_get(s, "reduce"))) {
        /* structural reduction (reduce.c) on or off, for comparison */
        const char *v = n->kind == VTM__YSCALAR ? n->str : "";
        if (!strcmp(v, "true") || !strcmp(v, "yes") || !strcmp(v, "on"))
            m->reduce = 1;
        else if (!strcmp(v, "false") || !strcmp(v, "no") || !strcmp(v, "off"))
            m->reduce = 0;
        else
            return fail_at(m, n, "reduce must be true or false, not '%s'", v);
    }
    if ((st = read_fixed(m, s)))
        return st;
    if (!(m->rtol > 0) || !(m->atol > 0))
        return fail_at(m, s, "rtol and atol must be positive");
    if (!(m->stop > m->start)) {
        const vtm__ynode *at = vtm__ymap_get(s, "stop");
        if (!at)
            at = vtm__ymap_get(s, "start");
        return fail_at(m, at ? at : s, "stop (%g s) must come after start (%g s)", m->stop,
                       m->start);
    }
    if (!vtm__span_resolvable(m->start, m->stop)) {
        const vtm__ynode *at = vtm__ymap_get(s, "stop");
        return fail_at(m, at ? at : s, "the run from %g s to %g s cannot be solved in double "
                       "precision: its length must be finite and above 1e-9 of its times",
                       m->start, m->stop);
    }
    return VTM_OK;
}

/* ---- sensors ---------------------------------------------------------------- */

/* sensors: {block.T: block_T_sensor.y}: an experiment measuring block.T reads
 * block_T_sensor.y (the model's picture of the sensor). Checked after the
 * build: both sides must be variables of the model. */
static vtm_status read_sensors(vtm_model *m, const vtm__ynode *n)
{
    if (n->kind != VTM__YMAP)
        return fail_at(m, n, "sensors must be a mapping {measured.variable: what.it.reads}");
    for (int i = 0; i < n->n; i++) {
        const vtm__ynode *k = n->keys[i], *v = n->items[i];
        if (k->kind != VTM__YSCALAR || !strchr(k->str, '.'))
            return fail_at(m, k, "a sensors key is a variable COMPONENT.VARIABLE");
        if (v->kind != VTM__YSCALAR || !strchr(v->str, '.'))
            return fail_at(m, v, "sensor %s: what it reads is a variable COMPONENT.VARIABLE",
                           k->kind == VTM__YSCALAR ? k->str : "?");
        int j = 0;
        while (j < m->nsensors && strcmp(m->sensors[j].var, k->str) != 0)
            j++;
        if (j == m->nsensors) {
            struct vtm__sensor *ns =
                vtm__grow(m->sensors, &m->cap_sensors, m->nsensors + 1, sizeof *ns);
            if (!ns)
                return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
            m->sensors = ns;
            m->nsensors++;
        }
        m->sensors[j].var = k->str;
        m->sensors[j].reads = v->str;
        m->sensors[j].mark = v->mark;
    }
    return VTM_OK;
}

const char *vtm__model_sensor(const vtm_model *m, const char *var)
{
    for (int i = 0; m && var && i < m->nsensors; i++)
        if (strcmp(m->sensors[i].var, var) == 0)
            return m->sensors[i].reads;
    return var;
}

vtm_status vtm__model_check_sensors(vtm_model *m, vtm_sim *s)
{
    for (int i = 0; i < m->nsensors; i++) {
        const struct vtm__sensor *e = &m->sensors[i];
        if (vtm__var_find(s, e->var) < 0)
            return vtm__fail(m->ctx, VTM_EMODEL, &e->mark,
                             "sensors: %s is no variable of the model", e->var);
        if (vtm__var_find(s, e->reads) < 0)
            return vtm__fail(m->ctx, VTM_EMODEL, &e->mark,
                             "sensor %s reads %s, which is no variable of the model", e->var,
                             e->reads);
    }
    return VTM_OK;
}

/* ---- files ------------------------------------------------------------------ */

static vtm_status read_tree(vtm_model *m, const char *file, const char *text, size_t len,
                            const char *dir, int depth, int top);

static vtm_status read_include(vtm_model *m, const vtm__ynode *inc, const char *dir, int depth)
{
    size_t len;
    struct stat sb;
    memset(&sb, 0, sizeof sb);
    if (inc->kind != VTM__YSCALAR)
        return fail_at(m, inc, "include takes paths");
    if (depth >= MAX_INCLUDE_DEPTH)
        return fail_at(m, inc, "includes nested deeper than %d", MAX_INCLUDE_DEPTH);
    if (m->nincludes >= MAX_INCLUDES)
        return fail_at(m, inc, "more than %d includes read for one model (a file included "
                               "many times over?)", MAX_INCLUDES);
    char *path = path_join(dir, inc->str);
    if (!path)
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    /* a file that is being read already, further out: a cycle */
    if (stat(path, &sb) == 0)
        for (int i = 0; i < m->nchain; i++)
            if (m->chain[i].dev == (unsigned long long)sb.st_dev &&
                m->chain[i].ino == (unsigned long long)sb.st_ino) {
                char chain[2048] = "";
                size_t at = 0;
                for (int j = i; j < m->nchain && at < sizeof chain; j++)
                    at += (size_t)snprintf(chain + at, sizeof chain - at, "%s -> ",
                                           m->chain[j].file);
                vtm_status st = fail_at(m, inc, "include cycle: %s%s", at < sizeof chain ? chain : "",
                                        path);
                free(path);
                return st;
            }
    m->nincludes++;
    char *text = read_file(m, path, &len);
    if (!text) {
        vtm_status st = fail_at(m, inc, "cannot read include %s: %s", path, read_error(errno));
        free(path);
        return st;
    }
    const char *pf = intern_file(m, path);
    char *idir = dir_of(path);
    free(path);
    if (!pf || !idir) {
        free(idir);
        free(text);
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    m->chain[m->nchain].dev = (unsigned long long)sb.st_dev;
    m->chain[m->nchain].ino = (unsigned long long)sb.st_ino;
    m->chain[m->nchain++].file = pf;
    vtm_status st = read_tree(m, pf, text, len, idir, depth + 1, 0);
    m->nchain--;
    free(idir);
    free(text);
    return st;
}

static vtm_status read_tree_in(vtm_model *m, const char *file, const char *text, size_t len,
                               const char *dir, int depth, int top);

/* Tables and inputs of a file are read relative to that file's folder (an included file's
 * own, not the including one's): m->read_dir while the file is read. */
static vtm_status read_tree(vtm_model *m, const char *file, const char *text, size_t len,
                            const char *dir, int depth, int top)
{
    const char *saved = m->read_dir;
    m->read_dir = dir;
    vtm_status st = read_tree_in(m, file, text, len, dir, depth, top);
    m->read_dir = saved;
    return st;
}

static vtm_status read_tree_in(vtm_model *m, const char *file, const char *text, size_t len,
                               const char *dir, int depth, int top)
{
    static const char *const keys[] = {"vtm", "name", "description", "include", "plugins",
                                       "media", "tables", "inputs", "components", "outputs",
                                       "simulation", "sensors", NULL};
    vtm__ynode *root;
    vtm_status st = vtm__yaml_load(m->ctx, file, text, len, &root);
    if (st)
        return st;
    if (keep_tree(m, root)) {
        vtm__yaml_free(root);
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    if (root->kind != VTM__YMAP)
        return fail_at(m, root, "a model file is a mapping with vtm, name and components");
    if ((st = vtm__check_keys(m->ctx, root, "a model file", keys)))
        return st;
    const vtm__ynode *v = vtm__ymap_get(root, "vtm");
    double ver;
    if (!v)
        return fail_at(m, root, "missing 'vtm: 1' (the format version)");
    /* the integer 1, written as one: "1" (a string), 1.0 or 1e0 is not the version */
    if (v->kind != VTM__YSCALAR || !v->plain || strcmp(v->str, "1") != 0 ||
        !vtm__is_number(v->str, &ver) || ver != 1)
        return fail_at(m, v, "unsupported format version %s%s%s (this vtm reads version 1, written vtm: 1)",
                       v->kind != VTM__YSCALAR ? "" : v->plain ? "'" : "\"",
                       v->kind == VTM__YSCALAR ? v->str : v->kind == VTM__YSEQ ? "(a list)" : "(a mapping)",
                       v->kind != VTM__YSCALAR ? "" : v->plain ? "'" : "\"");
    const vtm__ynode *n = vtm__ymap_get(root, "name");
    if (top) {
        if (!n)
            return fail_at(m, root, "missing 'name:'");
        /* a name is text: a list, a mapping, an empty value or null (~) is not one */
        if (n->kind != VTM__YSCALAR || !n->str[0] ||
            (n->plain && (!strcmp(n->str, "~") || !strcmp(n->str, "null") ||
                          !strcmp(n->str, "Null") || !strcmp(n->str, "NULL"))))
            return fail_at(m, n, "name must be text (the model's name), not %s",
                           n->kind == VTM__YSEQ   ? "a list"
                           : n->kind == VTM__YMAP ? "a mapping"
                                                  : "empty");
        m->name = vtm__strdup(n->str);
        if ((n = vtm__ymap_get(root, "description")) && n->kind != VTM__YSCALAR)
            return fail_at(m, n, "description must be text, not %s",
                           n->kind == VTM__YSEQ ? "a list" : "a mapping");
        if (n)
            m->description = vtm__strdup(n->str);
        if (!m->name || (n && n->kind == VTM__YSCALAR && !m->description))
            return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    const vtm__ynode *inc = vtm__ymap_get(root, "include");
    if (inc) {
        if (inc->kind == VTM__YSCALAR) {
            if ((st = read_include(m, inc, dir, depth)))
                return st;
        } else if (inc->kind == VTM__YSEQ) {
            for (int i = 0; i < inc->n; i++)
                if ((st = read_include(m, inc->items[i], dir, depth)))
                    return st;
        } else {
            return fail_at(m, inc, "include takes a list of paths");
        }
    }
    const vtm__ynode *pl = vtm__ymap_get(root, "plugins");
    if (pl) {
        if (pl->kind != VTM__YSEQ)
            return fail_at(m, pl, "plugins takes a list of names or paths");
        for (int i = 0; i < pl->n; i++) {
            if (pl->items[i]->kind != VTM__YSCALAR)
                return fail_at(m, pl->items[i], "a plugin is a name or a path");
            if ((st = vtm__plugin_load(m->ctx, pl->items[i]->str, dir, &pl->items[i]->mark)))
                return st;
        }
    }
    if ((n = vtm__ymap_get(root, "media")) && (st = read_media(m, n)))
        return st;
    if ((n = vtm__ymap_get(root, "tables")) && (st = read_tables(m, n)))
        return st;
    if ((n = vtm__ymap_get(root, "inputs"))) {
        if (n->kind != VTM__YMAP)
            return fail_at(m, n, "inputs must be a mapping of names to inputs");
        for (int i = 0; i < n->n; i++)
            if ((st = read_input(m, n->keys[i], n->items[i])))
                return st;
    }
    n = vtm__ymap_get(root, "components");
    if (!n && top && m->ncomps == 0)
        return fail_at(m, root, "missing 'components:'");
    if (n && (st = read_components(m, n)))
        return st;
    if ((n = vtm__ymap_get(root, "outputs")) && (st = read_outputs(m, n)))
        return st;
    if ((n = vtm__ymap_get(root, "simulation")) && (st = read_simulation(m, n)))
        return st;
    if ((n = vtm__ymap_get(root, "sensors")) && (st = read_sensors(m, n)))
        return st;
    return VTM_OK;
}

static vtm_status model_new(vtm_ctx *ctx, vtm_model **out)
{
    vtm_status st = vtm__units_prepare(ctx);
    if (st)
        return st;
    vtm_model *m = vtm__alloc(sizeof *m);
    if (!m)
        return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
    m->ctx = ctx;
    m->stop = 1.0;
    m->rtol = 1e-6;
    m->fixed_newton = VTM__FIXED_NEWTON;
    m->atol = 1e-6;
    m->reduce = 1;
    *out = m;
    return VTM_OK;
}

/* Read a model (run.c checks it by building it once). */
static vtm_status model_finish(vtm_model *m, const char *file, const char *text, size_t len)
{
    vtm_status st = read_tree(m, file, text, len, m->dir, 0, 1);
    if (st)
        return st;
    if (m->ncomps == 0)
        return vtm__fail(m->ctx, VTM_EMODEL, NULL, "%s: the model has no components", file);
    return VTM_OK;
}

vtm_status vtm__model_read_file(vtm_ctx *ctx, const char *path, vtm_model **out)
{
    size_t len;
    vtm_model *m = NULL;
    if (!ctx || !path || !out)
        return vtm__fail(ctx, VTM_EINVAL, NULL, "vtm_model_load_file: NULL argument");
    *out = NULL;
    vtm__clear_error(ctx);
    vtm_status st = model_new(ctx, &m);
    if (st)
        return st;
    char *text = read_file(m, path, &len);
    if (!text) {
        st = vtm__fail(ctx, errno == EFBIG ? VTM_EMODEL : VTM_EIO, NULL, "%s: cannot read: %s",
                       path, read_error(errno));
        vtm_model_free(m);
        return st;
    }
    m->path = vtm__strdup(path);
    m->dir = dir_of(path);
    const char *pf = m->path && m->dir ? intern_file(m, path) : NULL;
    if (!pf) {
        free(text);
        vtm_model_free(m);
        return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    struct stat sb;
    if (stat(path, &sb) == 0) {
        m->chain[0].dev = (unsigned long long)sb.st_dev;
        m->chain[0].ino = (unsigned long long)sb.st_ino;
    }
    m->chain[0].file = pf;
    m->nchain = 1;
    st = model_finish(m, pf, text, len);
    free(text);
    if (st) {
        vtm_model_free(m);
        return st;
    }
    *out = m;
    return VTM_OK;
}

vtm_status vtm__model_read_string(vtm_ctx *ctx, const char *text, const char *name,
                                  const char *base_dir, vtm_model **out)
{
    vtm_model *m = NULL;
    if (!ctx || !text || !out)
        return vtm__fail(ctx, VTM_EINVAL, NULL, "vtm_model_load_string: NULL argument");
    *out = NULL;
    vtm__clear_error(ctx);
    vtm_status st = model_new(ctx, &m);
    if (st)
        return st;
    m->path = vtm__strdup(name ? name : "<string>");
    m->dir = vtm__strdup(base_dir ? base_dir : ".");
    const char *pf = m->path && m->dir ? intern_file(m, m->path) : NULL;
    if (!pf) {
        vtm_model_free(m);
        return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    m->chain[0].file = pf; /* dev, ino 0: not a file */
    m->nchain = 1;
    st = model_finish(m, pf, text, strlen(text));
    if (st) {
        vtm_model_free(m);
        return st;
    }
    *out = m;
    return VTM_OK;
}

void vtm_model_free(vtm_model *m)
{
    if (!m)
        return;
    vtm__model_unbuild(m); /* the kept build refers to the model */
    for (int i = 0; i < m->ntrees; i++)
        vtm__yaml_free(m->trees[i]);
    free(m->trees);
    for (int i = 0; i < m->nfiles; i++)
        free(m->files[i]);
    free(m->files);
    for (int i = 0; i < m->nmedia; i++)
        vtm__medium_table_free((struct vtm_medium_table *)m->media[i].table);
    free(m->media);
    free(m->media_marks);
    for (int i = 0; i < m->ntables; i++)
        vtm__table_free(m->tables[i]);
    free(m->tables);
    for (int i = 0; i < m->ninputs; i++)
        vtm__input_free(m->inputs[i]);
    free(m->inputs);
    for (int i = 0; i < m->ncomps; i++)
        free(m->comps[i].name);
    free(m->comps);
    for (int i = 0; i < m->ntrace_vars; i++) {
        free(m->trace_vars[i].name);
        free(m->trace_vars[i].unit);
    }
    free(m->trace_vars);
    free(m->trace_file);
    free(m->energy_file);
    free(m->overrides);
    vtm__fuel_clear(m);
    free(m->sensors);
    vtm__index_free(&m->comp_ix);
    vtm__index_free(&m->table_ix);
    vtm__index_free(&m->input_ix);
    vtm__index_free(&m->medium_ix);
    free(m->path);
    free(m->dir);
    free(m->name);
    free(m->description);
    free(m);
}

double vtm_model_start(const vtm_model *m) { return m ? m->start : 0; }
double vtm_model_stop(const vtm_model *m) { return m ? m->stop : 0; }
int vtm_model_stop_given(const vtm_model *m) { return m ? m->has_stop : 0; }
