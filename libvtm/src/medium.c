/*
 * medium.c -- media whose properties are tables of temperature.
 *
 * A table medium (`library: NAME` or `table: FILE.csv` in a model's media:)
 * has cp(T), for a liquid rho(T), and optionally mu(T), read from a CSV file
 * with a header row naming each column and its unit:
 *
 *     T [degC],cp [J/(kg*K)],rho [kg/m^3],mu [mPa*s]
 *
 * Between the rows cp and rho are linear in T and ln(mu) is linear in T
 * (viscosity falls roughly exponentially with T, and stays positive); outside
 * the table each holds its end value. The enthalpy is the exact integral of
 * that cp: e(T) = int_0^T cp dT' (cp held at cp[0] below the table), a
 * piecewise quadratic with de/dT = cp(T) everywhere, so a volume's stored
 * energy rho_ref V e(T) changes by exactly what its energy equation
 * rho_ref V cp(T) dT/dt integrates, and the energy balance stays closed.
 *
 * The library media are the CSV files of data/media, compiled into the
 * library at build time (cmake/VtmMedia.cmake writes them into a generated C
 * file as text), so an installed or moved libvtm needs no data folder; they
 * are parsed by the same code as a user's table.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "units.h"

/* The generated table of the data/media CSV files (media_data.c, from cmake). */
typedef struct vtm__media_text {
    const char *name, *text;
} vtm__media_text;
extern const vtm__media_text vtm__media_texts[];

/* What each library medium is; its numbers are in its CSV file. */
static const vtm__media_lib libs[] = {
    {"water_glycol_50", VTM_LIQUID, 0, "data/media/water_glycol_50.csv", NULL},
    {"engine_oil", VTM_LIQUID, 0, "data/media/engine_oil.csv", NULL},
    {"transmission_oil", VTM_LIQUID, 0, "data/media/transmission_oil.csv", NULL},
    {"diesel", VTM_LIQUID, 0, "data/media/diesel.csv", NULL},
    /* dry air: M = 28.9586 g/mol (Lemmon et al. 2000, J. Phys. Chem. Ref. Data 29, 331) */
    {"air", VTM_IDEAL_GAS, 28.9586e-3, "data/media/air.csv", NULL},
};
#define NLIBS ((int)(sizeof libs / sizeof libs[0]))

const vtm__media_lib *vtm__media_library(const char *name)
{
    static vtm__media_lib found;
    for (int i = 0; i < NLIBS; i++)
        if (strcmp(libs[i].name, name) == 0)
            for (const vtm__media_text *t = vtm__media_texts; t->name; t++)
                if (strcmp(t->name, name) == 0) {
                    found = libs[i];
                    found.text = t->text;
                    return &found;
                }
    return NULL;
}

const char *const *vtm__media_library_names(int *n)
{
    static const char *names[NLIBS + 1];
    for (int i = 0; i < NLIBS; i++)
        names[i] = libs[i].name;
    names[NLIBS] = NULL;
    if (n)
        *n = NLIBS;
    return names;
}

void vtm__medium_table_free(struct vtm_medium_table *t)
{
    if (!t)
        return;
    free(t->T);
    free(t->cp);
    free(t->rho);
    free(t->lnmu);
    free(t->e);
    free(t);
}

/* ---- Evaluation -------------------------------------------------------------- */

/* The interval i with T[i] <= x < T[i+1], for T[0] < x < T[n-1] (callers
 * hold the ends): guessed from the mean spacing and walked to. The rows are
 * mostly evenly spaced, so it is the guess or a step from it, where a binary
 * search took log2(n) steps; either finds the same (only) interval. */
static int interval(const struct vtm_medium_table *t, double x)
{
    int last = t->n - 2, i = (int)((x - t->T[0]) * t->per_K);
    if (i < 0)
        i = 0;
    else if (i > last)
        i = last;
    while (i > 0 && t->T[i] > x)
        i--;
    while (i < last && t->T[i + 1] <= x)
        i++;
    return i;
}

/* Linear in T inside, held outside; *d the slope (0 outside). */
static double lin(const struct vtm_medium_table *t, const double *v, double x, double *d)
{
    int n = t->n;
    if (!(x > t->T[0]) || x >= t->T[n - 1]) {
        if (d)
            *d = 0;
        return x >= t->T[n - 1] ? v[n - 1] : v[0];
    }
    int i = interval(t, x);
    double s = (v[i + 1] - v[i]) / (t->T[i + 1] - t->T[i]);
    if (d)
        *d = s;
    return v[i] + s * (x - t->T[i]);
}

double vtm__medium_cp(const vtm_medium *md, double T, double *dcp)
{
    if (!md->table) {
        if (dcp)
            *dcp = 0;
        return md->cp;
    }
    return lin(md->table, md->table->cp, T, dcp);
}

double vtm__medium_e(const vtm_medium *md, double T, double *de)
{
    const struct vtm_medium_table *t = md->table;
    if (!t) {
        if (de)
            *de = md->cp;
        return md->cp * T;
    }
    int n = t->n;
    if (!(T > t->T[0])) { /* cp held at cp[0] from 0 K */
        if (de)
            *de = t->cp[0];
        return t->cp[0] * T;
    }
    if (T >= t->T[n - 1]) {
        if (de)
            *de = t->cp[n - 1];
        return t->e[n - 1] + t->cp[n - 1] * (T - t->T[n - 1]);
    }
    int i = interval(t, T);
    double x = T - t->T[i], s = (t->cp[i + 1] - t->cp[i]) / (t->T[i + 1] - t->T[i]);
    if (de)
        *de = t->cp[i] + s * x;
    return t->e[i] + x * (t->cp[i] + 0.5 * s * x);
}

double vtm__medium_rho(const vtm_medium *md, double T, double *drho)
{
    if (!md->table || !md->table->rho) {
        if (drho)
            *drho = 0;
        return md->rho;
    }
    return lin(md->table, md->table->rho, T, drho);
}

double vtm__medium_mu(const vtm_medium *md, double T, double *dmu)
{
    if (!md->table || !md->table->lnmu) {
        if (dmu)
            *dmu = NAN;
        return NAN;
    }
    double s, mu = exp(lin(md->table, md->table->lnmu, T, &s));
    if (dmu)
        *dmu = mu * s;
    return mu;
}

double vtm__medium_prop(const vtm_medium *md, vtm_medium_prop prop, double T, double p,
                        double *d_dT)
{
    double d = 0, v = NAN;
    if (md) {
        switch (prop) {
        case VTM_PROP_CP:
            v = vtm__medium_cp(md, T, &d);
            break;
        case VTM_PROP_RHO:
            if (md->kind == VTM_IDEAL_GAS) {
                v = p / (md->R * T);
                d = -v / T;
            } else {
                v = vtm__medium_rho(md, T, &d);
            }
            break;
        case VTM_PROP_MU:
            v = vtm__medium_mu(md, T, &d);
            break;
        case VTM_PROP_H:
            v = vtm__medium_e(md, T, &d) + (md->kind == VTM_LIQUID ? p / md->rho : 0);
            break;
        default:
            d = NAN;
        }
    } else {
        d = NAN;
    }
    if (d_dT)
        *d_dT = d;
    return v;
}

/* ---- Reading ------------------------------------------------------------------ */

enum { C_T, C_CP, C_RHO, C_MU, NCOLS };
static const char *const colname[NCOLS] = {"T", "cp", "rho", "mu"};
static const char *const colunit[NCOLS] = {"K", "J/(kg*K)", "kg/m^3", "Pa*s"};

/* "cp [J/(kg*K)]" -> name "cp" (in name[]) and unit "J/(kg*K)" (in unit[]), or -1. */
static int split_header(const char *cell, char *name, size_t nsz, char *unit, size_t usz)
{
    const char *lb = strchr(cell, '['), *rb = lb ? strrchr(lb, ']') : NULL;
    const char *end = lb ? lb : cell + strlen(cell);
    while (end > cell && (end[-1] == ' ' || end[-1] == '\t'))
        end--;
    snprintf(name, nsz, "%.*s", (int)(end - cell), cell);
    if (!lb || !rb || rb[1] != '\0')
        return -1;
    const char *u = lb + 1, *ue = rb;
    while (u < ue && (*u == ' ' || *u == '\t'))
        u++;
    while (ue > u && (ue[-1] == ' ' || ue[-1] == '\t'))
        ue--;
    snprintf(unit, usz, "%.*s", (int)(ue - u), u);
    return ue > u ? 0 : -1;
}

vtm_status vtm__medium_read_csv(vtm_ctx *ctx, vtm_medium *med, const vtm__csv *csv,
                                const char *file)
{
    int gas = med->kind == VTM_IDEAL_GAS;
    int col[NCOLS] = {-1, -1, -1, -1};
    double a[NCOLS] = {1, 1, 1, 1}, b[NCOLS] = {0, 0, 0, 0};
    char msg[512];
    vtm__mark hm = {file, csv->nrows > 0 ? csv->line[0] : 1, 1};
    if (csv->nrows < 1)
        return vtm__fail(ctx, VTM_EMODEL, &hm, "medium %s: %s is empty; it needs a header row "
                         "'T [degC],cp [J/(kg*K)]%s' and data rows", med->name, file,
                         gas ? "" : ",rho [kg/m^3]");
    for (int c = 0; c < csv->nfields[0]; c++) {
        char name[64], unit[128];
        hm.col = c + 1;
        int bad = split_header(csv->cell[0][c], name, sizeof name, unit, sizeof unit);
        int k = -1;
        for (int j = 0; j < NCOLS; j++)
            if (strcmp(name, colname[j]) == 0)
                k = j;
        if (k < 0) {
            const char *near = vtm__nearest(name, colname, NCOLS);
            return vtm__fail(ctx, VTM_EMODEL, &hm,
                             "medium %s: unknown column '%s' (columns: T, cp%s, optional mu)%s%s%s",
                             med->name, name, gas ? "" : ", rho", near ? " (did you mean '" : "",
                             near ? near : "", near ? "'?)" : "");
        }
        if (col[k] >= 0)
            return vtm__fail(ctx, VTM_EMODEL, &hm, "medium %s: column %s given twice", med->name,
                             name);
        if (k == C_RHO && gas)
            return vtm__fail(ctx, VTM_EMODEL, &hm, "medium %s: an ideal gas's density is "
                             "p/(R T); remove the rho column", med->name);
        if (bad)
            return vtm__fail(ctx, VTM_EMODEL, &hm, "medium %s: column %s needs its unit in "
                             "brackets: '%s [%s]'", med->name, name, name,
                             k == C_T ? "degC" : colunit[k]);
        char si[64];
        int ok = vtm__unit_si(ctx, unit, si, sizeof si, &a[k], &b[k], msg, sizeof msg) == 0;
        if (ok) {
            int cmp = vtm__unit_compatible(ctx, si, colunit[k], msg, sizeof msg);
            if (cmp == 0)
                snprintf(msg, sizeof msg, "'%s' does not measure %s (%s)", unit,
                         k == C_T ? "a temperature" : k == C_CP ? "a specific heat"
                         : k == C_RHO ? "a density" : "a dynamic viscosity", colunit[k]);
            ok = cmp == 1;
        }
        if (!ok)
            return vtm__fail(ctx, VTM_EMODEL, &hm, "medium %s: column %s: %s", med->name, name, msg);
        col[k] = c;
    }
    hm.col = 1;
    for (int k = 0; k < NCOLS; k++)
        if (col[k] < 0 && (k == C_T || k == C_CP || (k == C_RHO && !gas)))
            return vtm__fail(ctx, VTM_EMODEL, &hm, "medium %s: %s has no %s column (a %s table "
                             "needs T, cp%s; mu is optional)", med->name, file, colname[k],
                             gas ? "gas" : "liquid", gas ? "" : ", rho");
    int n = csv->nrows - 1;
    if (n < 2) {
        vtm__mark mk = {file, csv->line[csv->nrows - 1], 1};
        return vtm__fail(ctx, VTM_EMODEL, &mk, "medium %s: %s has %d data row%s; a property "
                         "table needs at least two temperatures", med->name, file, n,
                         n == 1 ? "" : "s");
    }
    struct vtm_medium_table *t = vtm__alloc(sizeof *t);
    if (!t)
        return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
    t->n = n;
    t->T = vtm__alloc(sizeof(double) * (size_t)n);
    t->cp = vtm__alloc(sizeof(double) * (size_t)n);
    t->e = vtm__alloc(sizeof(double) * (size_t)n);
    if (!gas)
        t->rho = vtm__alloc(sizeof(double) * (size_t)n);
    if (col[C_MU] >= 0)
        t->lnmu = vtm__alloc(sizeof(double) * (size_t)n);
    if (!t->T || !t->cp || !t->e || (!gas && !t->rho) || (col[C_MU] >= 0 && !t->lnmu)) {
        vtm__medium_table_free(t);
        return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    double *dst[NCOLS] = {t->T, t->cp, t->rho, t->lnmu};
    for (int i = 0; i < n; i++) {
        int r = i + 1;
        vtm__mark mk = {file, csv->line[r], 1};
        if (csv->nfields[r] != csv->nfields[0]) {
            vtm__medium_table_free(t);
            return vtm__fail(ctx, VTM_EMODEL, &mk, "medium %s: row has %d fields, the header %d",
                             med->name, csv->nfields[r], csv->nfields[0]);
        }
        for (int k = 0; k < NCOLS; k++) {
            if (col[k] < 0 || !dst[k])
                continue;
            double v;
            mk.col = col[k] + 1;
            if (!vtm__is_number(csv->cell[r][col[k]], &v) || !isfinite(v)) {
                vtm__medium_table_free(t);
                return vtm__fail(ctx, VTM_EMODEL, &mk, "medium %s: %s '%s' is not a number",
                                 med->name, colname[k], csv->cell[r][col[k]]);
            }
            v = v * a[k] + b[k];
            if (!(v > 0)) {
                vtm__medium_table_free(t);
                return vtm__fail(ctx, VTM_EMODEL, &mk, "medium %s: %s must be positive%s",
                                 med->name, colname[k], k == C_T ? " (above absolute zero)" : "");
            }
            if (k == C_T && i > 0 && !(v > t->T[i - 1])) {
                vtm__medium_table_free(t);
                return vtm__fail(ctx, VTM_EMODEL, &mk, "medium %s: T values must increase "
                                 "strictly (%s after %s)", med->name, csv->cell[r][col[k]],
                                 csv->cell[r - 1][col[k]]);
            }
            dst[k][i] = k == C_MU ? log(v) : v;
        }
    }
    t->e[0] = t->cp[0] * t->T[0];
    for (int i = 1; i < n; i++)
        t->e[i] = t->e[i - 1] + 0.5 * (t->cp[i - 1] + t->cp[i]) * (t->T[i] - t->T[i - 1]);
    t->per_K = n > 1 ? (n - 1) / (t->T[n - 1] - t->T[0]) : 0;
    med->table = t;
    med->cp = vtm__medium_cp(med, med->T_ref, NULL);
    if (!gas)
        med->rho = vtm__medium_rho(med, med->T_ref, NULL);
    return VTM_OK;
}
