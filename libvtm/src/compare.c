/*
 * compare.c -- a model against experiments: residual statistics per measured
 * variable, per experiment and pooled over all experiments (EXPERIMENT.md).
 *
 * For the n samples counted (missing ones skipped: empty cells and the rows
 * the experiment's mask: takes out, which are also counted apart as masked),
 * r_i = sim_i - meas_i:
 *     rmse = sqrt(sum r_i^2 / n),  max_abs = max |r_i|,  mean = sum r_i / n   [SI]
 *     pct_of_mean = 100 (mean / a) / mean_i((meas_i - b) / a)
 * with si = written * a + b the unit the experiment wrote for the column, so
 * that the percentage is of the value as written (degC, not K).
 * Pooled statistics accumulate the sums over every experiment's samples of a
 * variable of that name (the written unit of its first experiment).
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "study.h"

typedef struct cvar {
    char *name;
    char unit[64], data_unit[64];
    double a, b;
    vtm_compare_stats st;
    double *sim;               /* [nrows] (per experiment only) */
    double *meas;              /* [nrows] (per experiment only) */
    vtm__acc acc;              /* pooled only */
    long masked;               /* missing samples that the mask took out */
} cvar;

typedef struct cexp {
    char *name;
    int steady;                /* rows are operating points 1..n, not times */
    int nrows;
    double *t;                 /* [nrows] */
    cvar *vars;
    int nvars;
} cexp;

struct vtm_compare_result {
    cexp *exps;
    int nexps;
    cvar *pool;
    int npool;
};

void vtm__acc_add(vtm__acc *acc, const double *sim, const double *meas, int n, double a, double b)
{
    for (int i = 0; i < n; i++) {
        if (isnan(meas[i])) {
            acc->missing++;
            continue;
        }
        double r = sim[i] - meas[i];
        acc->n++;
        acc->s1 += r;
        acc->s2 += r * r;
        if (!(fabs(r) <= acc->smax)) /* NaN simulated values propagate */
            acc->smax = fabs(r);
        acc->smeas += (meas[i] - b) / a;
    }
}

void vtm__acc_end(const vtm__acc *acc, double a, vtm_compare_stats *out)
{
    out->n = acc->n;
    out->n_missing = acc->missing;
    if (acc->n == 0) {
        out->rmse = out->max_abs = out->mean = out->pct_of_mean = NAN;
        return;
    }
    double n = (double)acc->n;
    out->rmse = sqrt(acc->s2 / n);
    out->max_abs = acc->smax;
    out->mean = acc->s1 / n;
    out->pct_of_mean = 100.0 * (out->mean / a) / (acc->smeas / n);
}

void vtm_compare_free(vtm_compare_result *r)
{
    if (!r)
        return;
    for (int e = 0; e < r->nexps; e++) {
        for (int v = 0; v < r->exps[e].nvars; v++) {
            free(r->exps[e].vars[v].name);
            free(r->exps[e].vars[v].sim);
            free(r->exps[e].vars[v].meas);
        }
        free(r->exps[e].t);
        free(r->exps[e].vars);
        free(r->exps[e].name);
    }
    free(r->exps);
    for (int v = 0; v < r->npool; v++)
        free(r->pool[v].name);
    free(r->pool);
    free(r);
}

static vtm_status compare_one(vtm_model *m, const vtm__experiment *x, cexp *ce)
{
    vtm_ctx *ctx = m->ctx;
    int nv = vtm__experiment_nmeasured(x), nr = vtm__experiment_nrows(x);
    ce->name = vtm__strdup(vtm__experiment_name(x));
    ce->vars = vtm__alloc(sizeof *ce->vars * (size_t)nv);
    const char **names = vtm__alloc(sizeof *names * (size_t)nv);
    double *vals = vtm__alloc(sizeof(double) * (size_t)nv * (size_t)(nr ? nr : 1));
    if (!ce->name || !ce->vars || !names || !vals) {
        free(names);
        free(vals);
        return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    ce->nrows = nr;
    ce->steady = vtm__experiment_steady(x, NULL);
    if (!(ce->t = vtm__alloc(sizeof(double) * (size_t)(nr ? nr : 1)))) {
        free(names);
        free(vals);
        return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    memcpy(ce->t, vtm__experiment_times(x), sizeof(double) * (size_t)nr);
    for (int v = 0; v < nv; v++)
        names[v] = vtm__experiment_measured_name(x, v);
    /* the names and units against the model, at their places in the file (and
     * the variables' SI units for the result) */
    vtm_status st = vtm__experiment_bind((vtm__experiment *)x, m);
    if (st) {
        free(names);
        free(vals);
        return st;
    }
    vtm__runreq rq = {0};
    rq.exp = x;
    rq.nvars = nv;
    rq.vars = names;
    rq.ntimes = nr;
    rq.times = ce->t;
    rq.values = vals;
    st = vtm__run(m, &rq, NULL);
    if (st == VTM_ESOLVER || st == VTM_EINTERRUPTED) {
        char why[sizeof ctx->msg];
        snprintf(why, sizeof why, "%s", ctx->msg);
        vtm__fail(ctx, st, NULL, "experiment %s: %s", ce->name, why);
    }
    for (int v = 0; !st && v < nv; v++, ce->nvars++) {
        cvar *cv = &ce->vars[v];
        const char *du = vtm__experiment_measured_unit(x, v, &cv->a, &cv->b);
        cv->name = vtm__strdup(names[v]);
        cv->sim = vtm__alloc(sizeof(double) * (size_t)(nr ? nr : 1));
        cv->meas = vtm__alloc(sizeof(double) * (size_t)(nr ? nr : 1));
        if (!cv->name || !cv->sim || !cv->meas) {
            free(cv->name);
            free(cv->sim);
            free(cv->meas);
            st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
            break;
        }
        memcpy(cv->sim, vals + (size_t)v * (size_t)nr, sizeof(double) * (size_t)nr);
        memcpy(cv->meas, vtm__experiment_measured_values(x, v), sizeof(double) * (size_t)nr);
        snprintf(cv->unit, sizeof cv->unit, "%s", vtm__experiment_measured_si(x, v));
        snprintf(cv->data_unit, sizeof cv->data_unit, "%s", du);
        vtm__acc acc = {0};
        vtm__acc_add(&acc, cv->sim, cv->meas, nr, cv->a, cv->b);
        vtm__acc_end(&acc, cv->a, &cv->st);
        for (int i = 0; i < nr; i++)
            cv->masked += vtm__experiment_masked(x, i);
    }
    free(names);
    free(vals);
    return st;
}

vtm_status vtm_compare(vtm_model *m, vtm_experiment *const *exps, int n, vtm_compare_result **out)
{
    vtm__model_unbuild(m); /* run.c: the kept build goes first */
    if (!m || !out || n < 0 || (n && !exps))
        return m ? vtm__fail(m->ctx, VTM_EINVAL, NULL, "vtm_compare: bad arguments") : VTM_EINVAL;
    *out = NULL;
    vtm__clear_error(m->ctx);
    vtm_compare_result *r = vtm__alloc(sizeof *r);
    if (!r || !(r->exps = vtm__alloc(sizeof *r->exps * (size_t)(n ? n : 1)))) {
        free(r);
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    vtm_status st = VTM_OK;
    int total = 0;
    for (int e = 0; e < n && !st; e++) {
        if (!exps[e]) {
            st = vtm__fail(m->ctx, VTM_EINVAL, NULL, "vtm_compare: experiment %d is NULL", e);
            break;
        }
        st = compare_one(m, exps[e], &r->exps[e]);
        r->nexps++;
        total += r->exps[e].nvars;
    }
    if (!st && !(r->pool = vtm__alloc(sizeof *r->pool * (size_t)(total ? total : 1))))
        st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    for (int e = 0; !st && e < r->nexps; e++)
        for (int v = 0; !st && v < r->exps[e].nvars; v++) {
            const cvar *cv = &r->exps[e].vars[v];
            int p = 0;
            while (p < r->npool && strcmp(r->pool[p].name, cv->name) != 0)
                p++;
            if (p == r->npool) {
                cvar *pv = &r->pool[r->npool];
                if (!(pv->name = vtm__strdup(cv->name))) {
                    st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
                    break;
                }
                r->npool++;
                memcpy(pv->unit, cv->unit, sizeof pv->unit);
                memcpy(pv->data_unit, cv->data_unit, sizeof pv->data_unit);
                pv->a = cv->a;
                pv->b = cv->b;
            }
            vtm__acc_add(&r->pool[p].acc, cv->sim, cv->meas, r->exps[e].nrows, r->pool[p].a,
                         r->pool[p].b);
            r->pool[p].masked += cv->masked;
        }
    for (int p = 0; !st && p < r->npool; p++)
        vtm__acc_end(&r->pool[p].acc, r->pool[p].a, &r->pool[p].st);
    if (st) {
        vtm_compare_free(r);
        return st;
    }
    *out = r;
    return VTM_OK;
}

/* ---- accessors ------------------------------------------------------------------ */

static const cvar *var_of(const vtm_compare_result *r, int e, int v)
{
    if (!r || e < -1 || e >= r->nexps)
        return NULL;
    if (e < 0)
        return v >= 0 && v < r->npool ? &r->pool[v] : NULL;
    return v >= 0 && v < r->exps[e].nvars ? &r->exps[e].vars[v] : NULL;
}

int vtm_compare_experiment_count(const vtm_compare_result *r) { return r ? r->nexps : 0; }
int vtm_compare_experiment_steady(const vtm_compare_result *r, int e)
{
    return r && e >= 0 && e < r->nexps ? r->exps[e].steady : 0;
}
const char *vtm_compare_experiment_name(const vtm_compare_result *r, int e)
{
    return r && e >= 0 && e < r->nexps ? r->exps[e].name : NULL;
}
int vtm_compare_var_count(const vtm_compare_result *r, int e)
{
    if (!r || e < -1 || e >= r->nexps)
        return 0;
    return e < 0 ? r->npool : r->exps[e].nvars;
}
const char *vtm_compare_var_name(const vtm_compare_result *r, int e, int v)
{
    const cvar *c = var_of(r, e, v);
    return c ? c->name : NULL;
}
const char *vtm_compare_var_unit(const vtm_compare_result *r, int e, int v)
{
    const cvar *c = var_of(r, e, v);
    return c ? c->unit : NULL;
}
const char *vtm_compare_var_data_unit(const vtm_compare_result *r, int e, int v)
{
    const cvar *c = var_of(r, e, v);
    return c ? c->data_unit : NULL;
}
vtm_status vtm_compare_var_data_conversion(const vtm_compare_result *r, int e, int v, double *a,
                                           double *b)
{
    const cvar *c = var_of(r, e, v);
    if (!c)
        return VTM_EINVAL;
    if (a)
        *a = c->a;
    if (b)
        *b = c->b;
    return VTM_OK;
}
vtm_status vtm_compare_stats_of(const vtm_compare_result *r, int e, int v, vtm_compare_stats *out)
{
    const cvar *c = var_of(r, e, v);
    if (!c || !out)
        return VTM_EINVAL;
    *out = c->st;
    return VTM_OK;
}
long vtm_compare_var_masked(const vtm_compare_result *r, int e, int v)
{
    const cvar *c = var_of(r, e, v);
    return c ? c->masked : -1;
}
int vtm_compare_series(const vtm_compare_result *r, int e, int v, const double **time,
                       const double **simulated, const double **measured)
{
    const cvar *c = e >= 0 ? var_of(r, e, v) : NULL;
    if (!c)
        return -1;
    if (time)
        *time = r->exps[e].t;
    if (simulated)
        *simulated = c->sim;
    if (measured)
        *measured = c->meas;
    return r->exps[e].nrows;
}

/* ---- experiments, public ---------------------------------------------------------- */

vtm_status vtm_experiment_load_file(vtm_ctx *ctx, const char *path, const char *data_override,
                                    vtm_experiment **out)
{
    if (ctx)
        vtm__clear_error(ctx);
    return vtm__experiment_load(ctx, path, data_override, out);
}
void vtm_experiment_free(vtm_experiment *e) { vtm__experiment_free(e); }
const char *vtm_experiment_name(const vtm_experiment *e) { return e ? vtm__experiment_name(e) : NULL; }
const char *vtm_experiment_data_file(const vtm_experiment *e)
{
    return e ? vtm__experiment_data_path(e) : NULL;
}

/* ---- the series as CSV ---------------------------------------------------------- */

/* experiment, time [s], then per variable (pooled order) simulated and measured
 * in the unit the data were written in, and the residual in SI; cells of a
 * variable an experiment does not measure, and missing samples, are empty. */
vtm_status vtm_compare_write_csv(vtm_model *m, const vtm_compare_result *r, const char *path,
                                 const char *const *inputs, int ninputs)
{
    vtm__model_unbuild(m); /* run.c: the kept build goes first */
    FILE *f;
    if (!m || !r || !path)
        return m ? vtm__fail(m->ctx, VTM_EINVAL, NULL, "vtm_compare_write_csv: NULL argument")
                 : VTM_EINVAL;
    vtm_status st = vtm__open_output_file(m, path, "comparison CSV", "--out", inputs, ninputs, &f);
    if (st)
        return st;
    int steady = r->nexps > 0;
    for (int e = 0; e < r->nexps; e++)
        steady &= r->exps[e].steady;
    int bad = fprintf(f, "experiment,%s", steady ? "point" : "time [s]") < 0;
    for (int p = 0; p < r->npool && !bad; p++) {
        const cvar *c = &r->pool[p];
        const char *u = c->data_unit[0] ? c->data_unit : c->unit;
        bad = fprintf(f, ",%s simulated [%s],%s measured [%s],%s residual [%s]", c->name, u,
                      c->name, u, c->name, c->unit) < 0;
    }
    bad |= fputc('\n', f) == EOF;
    for (int e = 0; e < r->nexps && !bad; e++) {
        const cexp *x = &r->exps[e];
        for (int i = 0; i < x->nrows && !bad; i++) {
            bad = fprintf(f, "%s,%.10g", x->name, x->t[i]) < 0;
            for (int p = 0; p < r->npool && !bad; p++) {
                const cvar *c = NULL;
                for (int v = 0; v < x->nvars && !c; v++)
                    if (!strcmp(x->vars[v].name, r->pool[p].name))
                        c = &x->vars[v];
                if (!c) {
                    bad = fputs(",,,", f) == EOF;
                    continue;
                }
                double a = r->pool[p].a, b = r->pool[p].b, s = c->sim[i], y = c->meas[i];
                bad = fprintf(f, ",%.10g", (s - b) / a) < 0;
                if (!bad && isnan(y))
                    bad = fputs(",,", f) == EOF;
                else if (!bad)
                    bad = fprintf(f, ",%.10g,%.10g", (y - b) / a, s - y) < 0;
            }
            bad |= fputc('\n', f) == EOF;
        }
    }
    if (fclose(f) != 0)
        bad = 1;
    if (bad)
        return vtm__fail(m->ctx, VTM_EIO, NULL, "%s: writing the comparison failed: %s", path,
                         strerror(errno));
    return VTM_OK;
}

vtm_status vtm_output_check(vtm_model *m, const char *path, const char *option,
                            const char *const *inputs, int ninputs)
{
    vtm__model_unbuild(m); /* run.c: the kept build goes first */
    if (!m || !path)
        return m ? vtm__fail(m->ctx, VTM_EINVAL, NULL, "vtm_output_check: NULL argument")
                 : VTM_EINVAL;
    return vtm__refuse_input(m, path, "output", option ? option : "output", inputs, ninputs);
}
