/*
 * calibrate.c -- fit model parameters to experiments (vtm__calibrate, study.h), and
 * write the fitted values as an includable parameter set (vtm__calib_write).
 *
 * Residuals over every fitted experiment e, measured variable k and data row i in the
 * window with a measured value (missing samples skipped):
 *     r_eki(p) = (sim_ek(t_i; p) - meas_eki) / sigma_ek                       [1]
 * minimised as sum r^2 by lsq.c (GSL trust region, plain Levenberg-Marquardt: the
 * geodesic acceleration's second difference of f along the step amplifies the ODE
 * solution's own error, about rtol, until every small step is rejected) within bounds: the parameter's
 * domain (vtm_param_desc.choices, domain.c; an open bound is moved in by 1e-12 of the
 * range or of the bound), narrowed by the caller's bounds.
 *
 * Jacobian dr/dp_j = (d sim / d p_j) / sigma:
 *   - sensitivities: one run with vtm__run's nsens/dvalues (IDAS forward sensitivities)
 *     gives r and the columns of every parameter that has exact dF/dp;
 *   - finite differences of whole runs for the others: central,
 *         (r(p + h e_j) - r(p - h e_j)) / (2 h),  h = eps max(|p_j|, floor_j),
 *     eps = cbrt(rtol) clipped to [1e-6, 1e-2] (the optimum of a central difference on
 *     a function known to about rtol), one-sided where a bound or a failed run leaves
 *     only one side.
 * Which one each parameter got is probed once at the start values.
 *
 * Weighted-pooled rmse of a set of rows (EXPERIMENT.md's rmse_before/after):
 *     rmse = sqrt( sum_i (r_i / sigma_i)^2 / sum_i 1/sigma_i^2 )               [SI]
 * (the plain rmse when all sigmas are equal).
 */
#include <errno.h>
#include <libgen.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "study.h"

#define NEAR(near) (near) ? " (did you mean '" : "", (near) ? (near) : "", (near) ? "'?)" : ""

/* ---- parameters ------------------------------------------------------------- */

vtm_status vtm__calib_param(vtm_model *m, const char *name, int *comp, int *param,
                            double *value, char unit[64])
{
    vtm_ctx *ctx = m->ctx;
    const char *dot = name ? strchr(name, '.') : NULL;
    char head[256];
    if (!dot || dot == name || !dot[1] || (size_t)(dot - name) >= sizeof head)
        return vtm__fail(ctx, VTM_EINVAL, NULL, "parameter '%s' is not COMPONENT.PARAMETER",
                         name ? name : "(null)");
    memcpy(head, name, (size_t)(dot - name));
    head[dot - name] = 0;
    int ci = vtm__model_comp(m, head);
    if (ci < 0) {
        const char **names = vtm__alloc(sizeof *names * (size_t)(m->ncomps + 1));
        if (!names)
            return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
        for (int k = 0; k < m->ncomps; k++)
            names[k] = m->comps[k].name;
        const char *near = vtm__nearest(head, names, m->ncomps);
        vtm_status st = vtm__fail(ctx, VTM_ENOTFOUND, NULL,
                                  "parameter %s: the model has no component '%s'%s%s%s", name,
                                  head, NEAR(near));
        free(names);
        return st;
    }
    const vtm_type *t = m->comps[ci].type;
    int pi = -1, np = 0;
    for (int k = 0; t->params[k].name; k++, np++)
        if (!strcmp(t->params[k].name, dot + 1))
            pi = k;
    if (pi < 0) {
        const char **names = vtm__alloc(sizeof *names * (size_t)(np + 1));
        if (!names)
            return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
        int nn = 0;
        for (int k = 0; k < np; k++)
            if (t->params[k].kind == VTM_PARAM_QUANTITY || t->params[k].kind == VTM_PARAM_SIGNAL)
                names[nn++] = t->params[k].name;
        const char *near = vtm__nearest(dot + 1, names, nn);
        char list[1024] = "";
        for (int k = 0; k < nn; k++)
            snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", k ? ", " : "",
                     names[k]);
        vtm_status st = vtm__fail(ctx, VTM_ENOTFOUND, NULL,
                                  "parameter %s: %s (%s) has no parameter '%s'%s%s%s (its numeric "
                                  "parameters: %s)", name, head, t->name, dot + 1, NEAR(near),
                                  nn ? list : "none");
        free(names);
        return st;
    }
    const vtm_param_desc *pd = &t->params[pi];
    if (pd->kind != VTM_PARAM_QUANTITY && pd->kind != VTM_PARAM_SIGNAL)
        return vtm__fail(ctx, VTM_EINVAL, NULL,
                         "parameter %s is not a number (it names a %s): only numeric parameters "
                         "can be calibrated", name,
                         pd->kind == VTM_PARAM_NODE ? "node" : pd->kind == VTM_PARAM_MEDIUM ? "medium"
                         : pd->kind == VTM_PARAM_TABLE ? "table" : pd->kind == VTM_PARAM_BOOL ? "true/false value"
                         : pd->kind == VTM_PARAM_CHOICE ? "choice" : "list");
    double v;
    if (vtm_model_get_param(m, name, &v) != VTM_OK)
        return vtm__fail(ctx, VTM_EINVAL, NULL,
                         "parameter %s is not a constant number in the model (a reference, an "
                         "input or a lookup, or no value): calibrate the constant it comes from",
                         name);
    const char *u = pd->unit ? pd->unit : "1";
    if (!strcmp(u, "*")) {
        /* the unit follows the value as written: the built model knows it */
        vtm_sim *s = NULL;
        vtm_status st = vtm__build(m, &s);
        if (st) {
            vtm__sim_destroy(s);
            return st;
        }
        snprintf(unit, 64, "%s", s->comps[ci].pv[pi].unit[0] ? s->comps[ci].pv[pi].unit : "1");
        vtm__sim_destroy(s);
    } else {
        snprintf(unit, 64, "%s", u);
    }
    *comp = ci;
    *param = pi;
    *value = v;
    return VTM_OK;
}

/* The parameter's domain as bounds (SI), and whether each is open (excluded). */
static vtm_status domain_bounds(vtm_model *m, int ci, int pi, double *lo, double *hi,
                                int *lo_open, int *hi_open)
{
    const vtm_type *t = m->comps[ci].type;
    const vtm_param_desc *pd = &t->params[pi];
    *lo = -INFINITY;
    *hi = INFINITY;
    *lo_open = *hi_open = 0;
    if (!vtm__param_has_domain(pd))
        return VTM_OK;
    vtm__domain d;
    char msg[256];
    if (vtm__domain_parse(t, pd->choices, &d, msg, sizeof msg))
        return vtm__fail(m->ctx, VTM_EINTERNAL, NULL, "%s.%s: %s", m->comps[ci].name, pd->name, msg);
    for (int side = 0; side < 2; side++) {
        int has = side ? d.has_hi : d.has_lo, bp = side ? d.hi_param : d.lo_param;
        if (!has)
            continue;
        double b = side ? d.hi : d.lo;
        if (bp >= 0) {
            char *nm = vtm__strfmt("%s.%s", m->comps[ci].name, t->params[bp].name);
            if (!nm)
                return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
            vtm_status st = vtm_model_get_param(m, nm, &b);
            free(nm);
            if (st) {
                vtm__clear_error(m->ctx);
                continue;   /* a bound that is not a constant: no bound */
            }
        }
        if (side) {
            *hi = b;
            *hi_open = d.hi_open;
        } else {
            *lo = b;
            *lo_open = d.lo_open;
        }
    }
    return VTM_OK;
}

static const char *trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n && (s[n - 1] == ' ' || s[n - 1] == '\t'))
        s[--n] = 0;
    return s;
}

int vtm__calib_bounds(vtm_ctx *ctx, const char *text, const char *unit, double *lo, double *hi,
                      char *msg, size_t msz)
{
    *lo = -INFINITY;
    *hi = INFINITY;
    const char *dd = strstr(text, "..");
    if (!dd) {
        snprintf(msg, msz, "bounds '%s' are not LO..HI (e.g. 10..100 W/K, 0.5.., ..2 kW)", text);
        return -1;
    }
    char left[256], right[256], tail[128] = "";
    if ((size_t)(dd - text) >= sizeof left || strlen(dd + 2) >= sizeof right) {
        snprintf(msg, msz, "bounds '%s' are too long", text);
        return -1;
    }
    memcpy(left, text, (size_t)(dd - text));
    left[dd - text] = 0;
    snprintf(right, sizeof right, "%s", dd + 2);
    const char *l = trim(left), *r = trim(right);
    if (!*l && !*r) {
        snprintf(msg, msz, "bounds '%s' give neither LO nor HI", text);
        return -1;
    }
    /* the unit written after HI */
    if (*r) {
        char *end;
        strtod(r, &end);
        if (end != r)
            snprintf(tail, sizeof tail, "%s", end);
    }
    const char *u = trim(tail);
    for (int side = 0; side < 2; side++) {
        const char *t = side ? r : l;
        if (!*t)
            continue;
        char buf[512], qmsg[256];
        char *end;
        strtod(t, &end);
        if (!side && end != t && !*end && *u)
            snprintf(buf, sizeof buf, "%s %s", t, u);   /* a bare LO takes HI's unit */
        else
            snprintf(buf, sizeof buf, "%s", t);
        double v;
        if (vtm__quantity(ctx, buf, unit, &v, NULL, 0, qmsg, sizeof qmsg) != 0) {
            snprintf(msg, msz, "bound '%s': %s", buf, qmsg);
            return -1;
        }
        if (side)
            *hi = v;
        else
            *lo = v;
    }
    if (!(*lo < *hi)) {
        snprintf(msg, msz, "bounds '%s' leave no range (LO must be below HI)", text);
        return -1;
    }
    return 0;
}

/* ---- the residual callback ---------------------------------------------------- */

typedef struct calrun {         /* one experiment's buffers */
    const vtm__experiment *e;
    int nvars, ntimes;
    const char **vars;
    double *values;             /* [nvars][ntimes] */
    double *dvalues;            /* [nsens][nvars][ntimes] */
} calrun;

typedef struct cal {
    vtm_model *m;
    int np, nsens;
    int *order;                 /* [np] request position -> parameter (sens ones first) */
    const char **rnames;        /* [np] names in request order */
    double *rvalues;            /* [np] */
    double *lo, *hi;            /* [np] the solver's bounds (open ones moved inside) */
    calrun *runs;               /* fitted experiments */
    int nruns_exp;
    long m_res;
    double h_rel;
    double *floor_;             /* [np] the finite-difference step's floor */
    double *rp, *rm, *pp;       /* scratch: r at p+h, p-h [m]; p [np] */
    double *last_p, *last_r;    /* the last point evaluated without J [np] and its r [m] */
    int have_last;
    int nruns;                  /* whole runs */
    vtm_status last_st;         /* of the last failed run */
    char last_msg[1024];
    const vtm__calopts *o;
    double wsum;                /* sum 1/sigma^2 of the fitted rows */
} cal;

static int interrupted(void)
{
    return vtm__interrupt_requested(0);
}

/* Run experiment run->e at p (np values in parameter order); nsens > 0: with
 * sensitivities for the first nsens of the request order. */
static vtm_status run_at(cal *c, calrun *run, const double *p, int nsens)
{
    for (int a = 0; a < c->np; a++)
        c->rvalues[a] = p[c->order[a]];
    vtm__runreq rq = {.exp = run->e, .nparams = c->np, .pnames = c->rnames,
                      .pvalues = c->rvalues, .nsens = nsens, .nvars = run->nvars,
                      .vars = run->vars, .ntimes = run->ntimes,
                      .times = vtm__experiment_times(run->e), .values = run->values,
                      .dvalues = nsens ? run->dvalues : NULL};
    c->nruns++;
    vtm_status st = vtm__run(c->m, &rq, NULL);
    if (st) {
        c->last_st = st;
        snprintf(c->last_msg, sizeof c->last_msg, "%s", vtm_errmsg(c->m->ctx));
    }
    return st;
}

/* A run's status as a callback's answer: 0, 1 (no value here) or -status (stop). */
static int verdict(vtm_status st)
{
    if (st == VTM_OK)
        return interrupted() ? -VTM_EINTERRUPTED : 0;
    if (st == VTM_EINTERRUPTED || st == VTM_ENOMEM || st == VTM_EINTERNAL)
        return -(int)st;
    if (interrupted())
        return -VTM_EINTERRUPTED;
    return 1;   /* ESOLVER, EMODEL (a value the model refuses), EINVAL: no value here */
}

/* r at p; with J (and nsens > 0) the sensitivity columns too. */
static int residuals(cal *c, const double *p, double *r, double *J, int nsens)
{
    long idx = 0;
    for (int x = 0; x < c->nruns_exp; x++) {
        calrun *run = &c->runs[x];
        int v = verdict(run_at(c, run, p, nsens));
        if (v)
            return v;
        for (int k = 0; k < run->nvars; k++) {
            const double *meas = vtm__experiment_measured_values(run->e, k);
            double sigma = vtm__experiment_measured_sigma(run->e, k);
            for (int i = 0; i < run->ntimes; i++) {
                if (isnan(meas[i]))
                    continue;
                double sim = run->values[(size_t)k * run->ntimes + i];
                if (!isfinite(sim))
                    return 1;
                r[idx] = (sim - meas[i]) / sigma;
                for (int a = 0; J && a < nsens; a++)
                    J[(size_t)idx * c->np + c->order[a]] =
                        run->dvalues[((size_t)a * run->nvars + k) * run->ntimes + i] / sigma;
                idx++;
            }
        }
    }
    return 0;
}

static int cal_fn(void *user, const double *p, double *r, double *J)
{
    cal *c = user;
    if (interrupted())
        return -VTM_EINTERRUPTED;
    int nsens = J ? c->nsens : 0;
    long m = c->m_res;
    int v;
    if (J && nsens == 0 && c->have_last && !memcmp(p, c->last_p, sizeof *p * (size_t)c->np)) {
        /* GSL asks for the Jacobian at the point it just evaluated and accepted */
        memcpy(r, c->last_r, sizeof *r * (size_t)m);
        v = 0;
    } else {
        v = residuals(c, p, r, J, nsens);
    }
    if (!J) {
        c->have_last = v == 0;
        if (v == 0) {
            memcpy(c->last_p, p, sizeof *p * (size_t)c->np);
            memcpy(c->last_r, r, sizeof *r * (size_t)m);
        }
    }
    if (v || !J)
        return v;
    /* finite differences for the parameters in request order nsens.. */
    for (int a = nsens; a < c->np; a++) {
        int j = c->order[a];
        double h = c->h_rel * fmax(fabs(p[j]), c->floor_[j]);
        memcpy(c->pp, p, sizeof *c->pp * (size_t)c->np);
        int up = p[j] + h <= c->hi[j], down = p[j] - h >= c->lo[j];
        int ok_up = 0, ok_down = 0;
        if (up) {
            c->pp[j] = p[j] + h;
            int w = residuals(c, c->pp, c->rp, NULL, 0);
            if (w < 0)
                return w;
            ok_up = w == 0;
        }
        if (down) {
            c->pp[j] = p[j] - h;
            int w = residuals(c, c->pp, c->rm, NULL, 0);
            if (w < 0)
                return w;
            ok_down = w == 0;
        }
        for (long i = 0; i < m; i++) {
            double d;
            if (ok_up && ok_down)
                d = (c->rp[i] - c->rm[i]) / (2 * h);
            else if (ok_up)
                d = (c->rp[i] - r[i]) / h;
            else if (ok_down)
                d = (r[i] - c->rm[i]) / h;
            else
                return 1;
            J[(size_t)i * c->np + j] = d;
        }
    }
    return 0;
}

static int cal_progress(void *user, int iter, const double *p, double cost)
{
    cal *c = user;
    if (interrupted())
        return 1;
    if (!c->o || !c->o->progress)
        return 0;
    return c->o->progress(c->o->progress_user, iter, p, c->wsum > 0 ? sqrt(cost / c->wsum) : NAN);
}

/* ---- results -------------------------------------------------------------------- */

void vtm__calresult_free(vtm__calresult *res)
{
    if (!res)
        return;
    for (int i = 0; res->names && i < res->np; i++)
        free(res->names[i]);
    free(res->names);
    free(res->unit);
    free(res->start);
    free(res->value);
    free(res->lo);
    free(res->hi);
    free(res->sens);
    vtm__lsq_result_free(&res->lsq);
    for (int e = 0; res->exps && e < res->nexp; e++) {
        for (int k = 0; k < res->exps[e].nseries; k++) {
            vtm__calseries *s = &res->exps[e].series[k];
            free(s->sim0);
            free(s->sim);
            free(s->r);
            free(s->w);
        }
        free(res->exps[e].series);
    }
    free(res->exps);
    memset(res, 0, sizeof *res);
}

/* Fill the series' sim0 (which = 0) or sim (1) of experiment x from a run at p; then
 * (which = 1) the residual rows and the rmse. */
static vtm_status series_at(cal *c, vtm__calexp *x, calrun *run, const double *p, int which)
{
    vtm_status st = run_at(c, run, p, 0);
    if (st)
        return st;
    double num = 0, den = 0;
    for (int k = 0; k < x->nseries; k++) {
        vtm__calseries *s = &x->series[k];
        double *dst = which ? s->sim : s->sim0;
        memcpy(dst, run->values + (size_t)k * run->ntimes, sizeof *dst * (size_t)s->n);
        double sn = 0;
        long cnt = 0;
        for (int i = 0; i < s->n; i++) {
            if (isnan(s->meas[i])) {
                if (which)
                    s->r[i] = s->w[i] = NAN;
                continue;
            }
            double r = dst[i] - s->meas[i];
            if (which) {
                s->r[i] = r;
                s->w[i] = r / s->sigma;
            }
            sn += r * r;
            cnt++;
            num += r * r / (s->sigma * s->sigma);
            den += 1 / (s->sigma * s->sigma);
        }
        double rm = cnt ? sqrt(sn / cnt) : NAN;
        if (which)
            s->rmse_after = rm;
        else
            s->rmse_before = rm;
    }
    double rm = den > 0 ? sqrt(num / den) : NAN;
    if (which)
        x->rmse_after = rm;
    else
        x->rmse_before = rm;
    return VTM_OK;
}

static vtm_status setup_exp(vtm_model *m, vtm__calexp *x, calrun *run, const vtm__experiment *e,
                            int holdout)
{
    x->exp = e;
    x->name = vtm__experiment_name(e);
    x->holdout = holdout;
    run->e = e;
    run->nvars = vtm__experiment_nmeasured(e);
    run->ntimes = vtm__experiment_nrows(e);
    size_t nv = (size_t)run->nvars, nt = (size_t)run->ntimes;
    run->vars = vtm__alloc(sizeof *run->vars * (nv + 1));
    run->values = vtm__alloc(sizeof *run->values * (nv * nt + 1));
    x->series = vtm__alloc(sizeof *x->series * (nv + 1));
    if (!run->vars || !run->values || !x->series)
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    x->nseries = run->nvars;
    for (int k = 0; k < run->nvars; k++) {
        vtm__calseries *s = &x->series[k];
        run->vars[k] = vtm__experiment_measured_name(e, k);
        s->name = run->vars[k];
        s->unit = vtm__experiment_measured_si(e, k);
        s->n = run->ntimes;
        s->t = vtm__experiment_times(e);
        s->meas = vtm__experiment_measured_values(e, k);
        s->sigma = vtm__experiment_measured_sigma(e, k);
        s->sim0 = vtm__alloc(sizeof *s->sim0 * (nt + 1));
        s->sim = vtm__alloc(sizeof *s->sim * (nt + 1));
        s->r = vtm__alloc(sizeof *s->r * (nt + 1));
        s->w = vtm__alloc(sizeof *s->w * (nt + 1));
        if (!s->sim0 || !s->sim || !s->r || !s->w)
            return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        if (!(s->sigma > 0) || !isfinite(s->sigma))
            return vtm__fail(m->ctx, VTM_EINVAL, NULL, "experiment %s: %s has sigma %g, not > 0",
                             x->name, s->name, s->sigma);
        for (int i = 0; i < s->n; i++)
            s->count += !isnan(s->meas[i]);
        x->count += s->count;
    }
    return VTM_OK;
}

/* ---- vtm__calibrate ------------------------------------------------------------- */

vtm_status vtm__calibrate(vtm_model *m, vtm__experiment *const *exps, int nexp,
                          const char *const *params, int np, const vtm__calopts *o,
                          vtm__calresult *res)
{
    memset(res, 0, sizeof *res);
    if (!m)
        return VTM_EINVAL;
    vtm_ctx *ctx = m->ctx;
    vtm__clear_error(ctx);
    vtm__calopts defaults = {0};
    if (!o)
        o = &defaults;
    if (np < 1 || !params)
        return vtm__fail(ctx, VTM_EINVAL, NULL, "calibrate: no parameters to fit");
    if (nexp < 1 || !exps)
        return vtm__fail(ctx, VTM_EINVAL, NULL, "calibrate: no experiments to fit");
    int nhold = o->holdout ? o->nholdout : 0;
    vtm_status st = VTM_ENOMEM;
    cal c = {.m = m, .np = np, .o = o, .last_st = VTM_OK};
    double *p0 = NULL;

    res->np = np;
    res->names = vtm__alloc(sizeof *res->names * (size_t)np);
    res->unit = vtm__alloc(sizeof *res->unit * (size_t)np);
    res->start = vtm__alloc(sizeof *res->start * (size_t)np);
    res->value = vtm__alloc(sizeof *res->value * (size_t)np);
    res->lo = vtm__alloc(sizeof *res->lo * (size_t)np);
    res->hi = vtm__alloc(sizeof *res->hi * (size_t)np);
    res->sens = vtm__alloc(sizeof *res->sens * (size_t)np);
    res->exps = vtm__alloc(sizeof *res->exps * (size_t)(nexp + nhold));
    c.order = vtm__alloc(sizeof *c.order * (size_t)np);
    c.rnames = vtm__alloc(sizeof *c.rnames * (size_t)np);
    c.rvalues = vtm__alloc(sizeof *c.rvalues * (size_t)np);
    c.floor_ = vtm__alloc(sizeof *c.floor_ * (size_t)np);
    c.pp = vtm__alloc(sizeof *c.pp * (size_t)np);
    c.lo = vtm__alloc(sizeof *c.lo * (size_t)np);
    c.hi = vtm__alloc(sizeof *c.hi * (size_t)np);
    c.runs = vtm__alloc(sizeof *c.runs * (size_t)(nexp + nhold));
    p0 = vtm__alloc(sizeof *p0 * (size_t)np);
    if (!res->names || !res->unit || !res->start || !res->value || !res->lo || !res->hi ||
        !res->sens || !res->exps || !c.order || !c.rnames || !c.rvalues || !c.floor_ || !c.pp ||
        !c.lo || !c.hi ||
        !c.runs || !p0) {
        st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
        goto out;
    }

    /* the parameters, their start values and bounds */
    for (int j = 0; j < np; j++) {
        int ci, pi;
        if ((st = vtm__calib_param(m, params[j], &ci, &pi, &res->start[j], res->unit[j])))
            goto out;
        for (int k = 0; k < j; k++)
            if (!strcmp(params[k], params[j])) {
                st = vtm__fail(ctx, VTM_EINVAL, NULL, "parameter %s is named twice", params[j]);
                goto out;
            }
        if (!(res->names[j] = vtm__strdup(params[j]))) {
            st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
            goto out;
        }
        int lo_open, hi_open;
        if ((st = domain_bounds(m, ci, pi, &res->lo[j], &res->hi[j], &lo_open, &hi_open)))
            goto out;
        double ul = o->lo && !isnan(o->lo[j]) ? o->lo[j] : -INFINITY;
        double uh = o->hi && !isnan(o->hi[j]) ? o->hi[j] : INFINITY;
        if (o->bounds && o->bounds[j]) {
            double bl, bh;
            char msg[512];
            if (vtm__calib_bounds(ctx, o->bounds[j], res->unit[j], &bl, &bh, msg, sizeof msg)) {
                st = vtm__fail(ctx, VTM_EINVAL, NULL, "parameter %s: %s", params[j], msg);
                goto out;
            }
            ul = fmax(ul, bl);
            uh = fmin(uh, bh);
        }
        if (!(ul < uh)) {
            st = vtm__fail(ctx, VTM_EINVAL, NULL, "parameter %s: the bounds %g .. %g %s leave no "
                           "range", params[j], ul, uh, res->unit[j]);
            goto out;
        }
        if (ul >= res->lo[j]) {
            res->lo[j] = ul;
            lo_open = 0;
        }
        if (uh <= res->hi[j]) {
            res->hi[j] = uh;
            hi_open = 0;
        }
        if (!(res->lo[j] < res->hi[j])) {
            st = vtm__fail(ctx, VTM_EINVAL, NULL, "parameter %s: the bounds given leave nothing of "
                           "its domain", params[j]);
            goto out;
        }
        if (!(res->start[j] >= res->lo[j] && res->start[j] <= res->hi[j])) {
            st = vtm__fail(ctx, VTM_EINVAL, NULL,
                           "parameter %s: the start value %.6g %s is outside the bounds %.6g .. "
                           "%.6g %s (set a start inside with --set %s=VALUE)", params[j],
                           res->start[j], res->unit[j], res->lo[j], res->hi[j], res->unit[j],
                           params[j]);
            goto out;
        }
        p0[j] = res->start[j];
        /* the solver's bounds: an open one moved inside by 1e-12 of the range (or of
         * the bound), so that no trial value is the excluded one */
        double rg = isfinite(res->lo[j]) && isfinite(res->hi[j]) ? res->hi[j] - res->lo[j] : 0;
        c.lo[j] = res->lo[j];
        c.hi[j] = res->hi[j];
        if (lo_open && isfinite(c.lo[j]))
            c.lo[j] += 1e-12 * (rg > 0 ? rg : fmax(fabs(c.lo[j]), 1e-300));
        if (hi_open && isfinite(c.hi[j]))
            c.hi[j] -= 1e-12 * (rg > 0 ? rg : fmax(fabs(c.hi[j]), 1e-300));
        /* the step's floor where p_j is near 0: a thousandth of its scale */
        double range = res->hi[j] - res->lo[j];
        c.floor_[j] = res->start[j] != 0 ? 1e-3 * fabs(res->start[j])
                      : isfinite(range) ? 1e-3 * range : 1e-3;
    }

    /* the experiments: bound to m, buffers, the residual count */
    for (int x = 0; x < nexp + nhold; x++) {
        vtm__experiment *e = x < nexp ? exps[x] : o->holdout[x - nexp];
        if (!e) {
            st = vtm__fail(ctx, VTM_EINVAL, NULL, "calibrate: experiment %d is NULL", x);
            goto out;
        }
        if ((st = vtm__experiment_bind(e, m)))
            goto out;
        res->nexp = x + 1;
        if ((st = setup_exp(m, &res->exps[x], &c.runs[x], e, x >= nexp)))
            goto out;
        if (x < nexp) {
            c.m_res += res->exps[x].count;
            for (int k = 0; k < res->exps[x].nseries; k++)
                c.wsum += (double)res->exps[x].series[k].count /
                          (res->exps[x].series[k].sigma * res->exps[x].series[k].sigma);
        }
    }
    c.nruns_exp = nexp;
    res->m = c.m_res;
    if (c.m_res < np) {
        st = vtm__fail(ctx, VTM_EINVAL, NULL,
                       "calibrate: %ld measured samples cannot determine %d parameters", c.m_res,
                       np);
        goto out;
    }
    c.rp = vtm__alloc(sizeof *c.rp * (size_t)c.m_res);
    c.rm = vtm__alloc(sizeof *c.rm * (size_t)c.m_res);
    c.last_r = vtm__alloc(sizeof *c.last_r * (size_t)c.m_res);
    c.last_p = vtm__alloc(sizeof *c.last_p * (size_t)np);
    if (!c.rp || !c.rm || !c.last_r || !c.last_p) {
        st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
        goto out;
    }
    double rtol = m->rtol > 0 ? m->rtol : 1e-6;
    c.h_rel = o->fd_step > 0 ? o->fd_step : fmin(1e-2, fmax(1e-6, cbrt(rtol)));
    res->fd_step = c.h_rel;

    for (int j = 0; j < np; j++) {
        c.order[j] = j;
        c.rnames[j] = params[j];
    }
    /* the values with the start values (also: does the model solve there?) */
    for (int x = 0; x < nexp + nhold; x++) {
        if ((st = series_at(&c, &res->exps[x], &c.runs[x], p0, 0))) {
            if (st == VTM_ESOLVER)
                st = vtm__fail(ctx, st, NULL, "calibrate: experiment %s with the start values: %s",
                               res->exps[x].name, c.last_msg);
            goto out;
        }
    }

    /* which parameters have sensitivities: all at once, else one by one */
    if (o->gradient != VTM__GRAD_FD) {
        for (int x = 0; x < nexp; x++) {
            size_t nvt = (size_t)c.runs[x].nvars * (size_t)c.runs[x].ntimes;
            if (!(c.runs[x].dvalues = vtm__alloc(sizeof(double) * (nvt * (size_t)np + 1)))) {
                st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
                goto out;
            }
        }
        int all = 1;
        for (int x = 0; x < nexp && all; x++) {
            vtm_status s2 = run_at(&c, &c.runs[x], p0, np);
            if (s2 == VTM_EINTERRUPTED || s2 == VTM_ENOMEM) {
                st = s2;
                goto out;
            }
            all = s2 == VTM_OK;
        }
        if (all) {
            for (int j = 0; j < np; j++)
                res->sens[j] = 1;
        } else if (np > 1) {
            for (int j = 0; j < np; j++) {
                /* parameter j first in the request, alone with a sensitivity */
                c.order[0] = j;
                for (int a = 1, k = 0; a < np; a++, k++) {
                    if (k == j)
                        k++;
                    c.order[a] = k;
                }
                for (int a = 0; a < np; a++)
                    c.rnames[a] = params[c.order[a]];
                vtm_status s2 = run_at(&c, &c.runs[0], p0, 1);
                if (s2 == VTM_EINTERRUPTED || s2 == VTM_ENOMEM) {
                    st = s2;
                    goto out;
                }
                res->sens[j] = s2 == VTM_OK;
            }
        }
        int ns = 0;
        for (int j = 0; j < np; j++)
            ns += res->sens[j];
        if (o->gradient == VTM__GRAD_SENS && ns < np) {
            int j = 0;
            while (res->sens[j])
                j++;
            st = vtm__fail(ctx, VTM_EINVAL, NULL,
                           "calibrate: parameter %s has no sensitivities (%s); use finite "
                           "differences", params[j], c.last_msg[0] ? c.last_msg : "not available");
            goto out;
        }
        c.nsens = ns;
    }
    /* request order: sensitivity parameters first */
    {
        int a = 0;
        for (int j = 0; j < np; j++)
            if (res->sens[j])
                c.order[a++] = j;
        for (int j = 0; j < np; j++)
            if (!res->sens[j])
                c.order[a++] = j;
        for (int k = 0; k < np; k++)
            c.rnames[k] = params[c.order[k]];
    }
    res->gradient = c.nsens == np ? "sensitivity" : c.nsens == 0 ? "finite_difference" : "mixed";
    vtm__clear_error(ctx);
    c.last_st = VTM_OK;
    c.last_msg[0] = 0;

    /* the fit */
    vtm__lsq_opts lo = {.method = VTM__LSQ_LM, .max_iter = o->max_iter, .names = params,
                        .progress = cal_progress, .progress_user = &c};
    st = vtm__lsq_solve(cal_fn, &c, (int)c.m_res, np, p0, c.lo, c.hi, &lo, &res->lsq);
    if (st == VTM_EINVAL && !res->lsq.p) {
        st = vtm__fail(ctx, VTM_EINVAL, NULL, "calibrate: %s", res->lsq.msg);
        goto out;
    }
    if (st == VTM_EINVAL || (st == VTM_OK && res->lsq.reason && !strcmp(res->lsq.reason, "callback failed") &&
                             res->lsq.iterations == 0)) {
        /* no value at the start (or no Jacobian there): say what the model said */
        vtm_status why = c.last_st ? c.last_st : VTM_EINVAL;
        st = vtm__fail(ctx, why == VTM_ESOLVER ? VTM_ESOLVER : VTM_EINVAL, NULL,
                       "calibrate: %s%s%s", res->lsq.msg[0] ? res->lsq.msg : "the fit failed",
                       c.last_msg[0] ? ": " : "", c.last_msg);
        goto out;
    }
    if (st) {
        if (st == VTM_EINTERRUPTED)
            vtm__fail(ctx, st, NULL, "calibrate: interrupted after %d iterations",
                      res->lsq.iterations);
        else if (!vtm_errmsg(ctx)[0])
            vtm__fail(ctx, st, NULL, "calibrate: %s", res->lsq.msg);
        goto out;
    }
    memcpy(res->value, res->lsq.p, sizeof *res->value * (size_t)np);

    /* the rows after the fit, fitted and held out */
    for (int x = 0; x < nexp + nhold; x++)
        if ((st = series_at(&c, &res->exps[x], &c.runs[x], res->value, 1))) {
            st = vtm__fail(ctx, st, NULL, "calibrate: experiment %s with the fitted values: %s",
                           res->exps[x].name, c.last_msg);
            goto out;
        }
    {
        double nb = 0, na = 0;
        for (int x = 0; x < nexp; x++)
            for (int k = 0; k < res->exps[x].nseries; k++) {
                const vtm__calseries *s = &res->exps[x].series[k];
                for (int i = 0; i < s->n; i++) {
                    if (isnan(s->meas[i]))
                        continue;
                    double w = 1 / (s->sigma * s->sigma), r0 = s->sim0[i] - s->meas[i];
                    nb += w * r0 * r0;
                    na += w * s->r[i] * s->r[i];
                }
            }
        res->rmse_before = c.wsum > 0 ? sqrt(nb / c.wsum) : NAN;
        res->rmse_after = c.wsum > 0 ? sqrt(na / c.wsum) : NAN;
    }
    st = VTM_OK;
out:
    res->nruns = c.nruns;
    for (int x = 0; c.runs && x < nexp + nhold; x++) {
        free(c.runs[x].vars);
        free(c.runs[x].values);
        free(c.runs[x].dvalues);
    }
    free(c.runs);
    free(c.order);
    free(c.rnames);
    free(c.rvalues);
    free(c.floor_);
    free(c.pp);
    free(c.lo);
    free(c.hi);
    free(c.rp);
    free(c.rm);
    free(c.last_p);
    free(c.last_r);
    free(p0);
    /* the interrupt flag stays set (other fits in other threads must see it too) */
    return st;
}

/* ---- the parameter set ------------------------------------------------------------ */

/* path of `to` relative to folder `from` (both absolute, canonical). */
static char *relative_path(const char *from, const char *to)
{
    size_t i = 0, common = 0;
    while (from[i] && to[i] && from[i] == to[i]) {
        if (from[i] == '/')
            common = i + 1;
        i++;
    }
    int below = !from[i] && to[i] == '/';   /* `to` is inside `from` (or below it) */
    if (below)
        common = i + 1;
    else if (!from[i] && !to[i])
        common = i;
    /* the folders of `from` under the common one: none when `to` is below `from` (from +
       common would then point past from's terminating NUL) */
    const char *rest = below ? "" : from + common;
    int ups = 0;
    for (const char *q = rest; *q; q++)
        if (*q == '/' && q[1])
            ups++;
    if (rest[0] && rest[0] != '/')
        ups++;
    size_t len = (size_t)ups * 3 + strlen(to + common) + 1;
    char *s = vtm__alloc(len);
    if (!s)
        return NULL;
    for (int k = 0; k < ups; k++)
        strcat(s, "../");
    strcat(s, to + common);
    return s;
}

/* A YAML double-quoted scalar. */
static void yq(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"' || *s == '\\')
            fputc('\\', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

typedef struct wval {
    int comp;                  /* component index */
    const char *key;           /* parameter name in the type ("hot.c2") */
    double v;                  /* SI */
    char unit[64];
    double se;                 /* NaN: none */
    const char *note;
} wval;

static void write_value(FILE *f, const wval *w)
{
    char num[40], buf[128];
    /* the shortest of 15..17 digits that reads back as the same double */
    for (int digits = 15; digits <= 17; digits++) {
        snprintf(num, sizeof num, "%.*g", digits, w->v);
        if (strtod(num, NULL) == w->v)
            break;
    }
    if (!strcmp(w->unit, "1") || !w->unit[0])
        snprintf(buf, sizeof buf, "%s", num);
    else
        snprintf(buf, sizeof buf, "%s %s", num, w->unit);
    yq(f, buf);
    if (isfinite(w->se))
        fprintf(f, "    # +- %.3g%s%s", w->se, strcmp(w->unit, "1") ? " " : "",
                strcmp(w->unit, "1") ? w->unit : "");
    else if (w->note)
        fprintf(f, "    # %s", w->note);
    fputc('\n', f);
}

vtm_status vtm__calib_write(vtm_model *m, const vtm__calresult *res, const char *path,
                            const char *const *extra, int nextra)
{
    vtm_ctx *ctx = m->ctx;
    if (!m->path)
        return vtm__fail(ctx, VTM_EINVAL, NULL,
                         "--write: the model was not read from a file, so no parameter set can "
                         "include it");
    /* the values: fitted ones, then the model's other overrides (--set) */
    int nw = 0;
    wval *w = vtm__alloc(sizeof *w * (size_t)(res->np + m->noverrides + 1));
    char *absmodel = realpath(m->path, NULL), *dir = NULL, *absdir = NULL, *rel = NULL;
    FILE *f = NULL;
    vtm_status st = VTM_OK;
    if (!w) {
        st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
        goto done;
    }
    for (int j = 0; j < res->np; j++) {
        int ci, pi;
        double v;
        char unit[64];
        if ((st = vtm__calib_param(m, res->names[j], &ci, &pi, &v, unit)))
            goto done;
        w[nw++] = (wval){ci, m->comps[ci].type->params[pi].name, res->value[j], "", 
                         res->lsq.stderr_s ? res->lsq.stderr_s[j] : NAN,
                         res->lsq.at_bound && res->lsq.at_bound[j] ? "at its bound" : NULL};
        snprintf(w[nw - 1].unit, sizeof w[nw - 1].unit, "%s", res->unit[j]);
    }
    for (int i = 0; i < m->noverrides; i++) {
        const vtm__override *ov = &m->overrides[i];
        int dup = 0;
        for (int k = 0; k < nw && !dup; k++)
            dup = w[k].comp == ov->comp && !strcmp(w[k].key, m->comps[ov->comp].type->params[ov->param].name);
        if (dup)
            continue;
        const vtm_param_desc *pd = &m->comps[ov->comp].type->params[ov->param];
        char *nm = vtm__strfmt("%s.%s", m->comps[ov->comp].name, pd->name);
        int ci, pi;
        double v;
        char unit[64];
        if (!nm) {
            st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
            goto done;
        }
        st = vtm__calib_param(m, nm, &ci, &pi, &v, unit);
        free(nm);
        if (st)
            goto done;
        w[nw] = (wval){ov->comp, pd->name, ov->value, "", NAN, "set on the command line"};
        snprintf(w[nw].unit, sizeof w[nw].unit, "%s", unit);
        nw++;
    }
    /* the include path, relative to the file's folder */
    char *tmp = vtm__strdup(path);
    if (!tmp || !absmodel) {
        free(tmp);
        st = absmodel ? vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory")
                      : vtm__fail(ctx, VTM_EIO, NULL, "--write: %s: %s", m->path, strerror(errno));
        goto done;
    }
    dir = vtm__strdup(dirname(tmp));
    free(tmp);
    absdir = dir ? realpath(dir, NULL) : NULL;
    if (!absdir) {
        st = vtm__fail(ctx, dir ? VTM_EIO : VTM_ENOMEM, NULL, "--write %s: its folder %s: %s", path,
                       dir ? dir : "", strerror(errno));
        goto done;
    }
    if (!(rel = relative_path(absdir, absmodel))) {
        st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
        goto done;
    }
    if ((st = vtm__open_output_file(m, path, "parameter set", "--write", extra, nextra, &f)))
        goto done;

    fprintf(f, "# Parameter set written by vtm calibrate: %s with %d parameter%s fitted to",
            m->name ? m->name : m->path, res->np, res->np == 1 ? "" : "s");
    for (int x = 0; x < res->nexp; x++)
        if (!res->exps[x].holdout)
            fprintf(f, " %s", res->exps[x].name);
    fprintf(f, ".\n# Weighted-pooled rmse: %.6g before, %.6g after (SI).", res->rmse_before,
            res->rmse_after);
    fprintf(f, " Comments give the standard errors.\n# `vtm run` on this file runs the fitted "
               "model; another model can include it.\n");
    fprintf(f, "vtm: 1\nname: ");
    {
        char *nm = vtm__strfmt("%s (calibrated)", m->name ? m->name : "model");
        yq(f, nm ? nm : "calibrated");
        free(nm);
    }
    fprintf(f, "\ninclude: [");
    yq(f, rel);
    fprintf(f, "]\ncomponents:\n");
    /* grouped by component, then by the first part of a dotted key */
    int *done_ = vtm__alloc(sizeof *done_ * (size_t)(nw + 1));
    if (!done_) {
        st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
        goto done;
    }
    for (int a = 0; a < nw; a++) {
        if (done_[a])
            continue;
        int ci = w[a].comp;
        fprintf(f, "  %s:\n", m->comps[ci].name);
        for (int b = a; b < nw; b++)
            if (!done_[b] && w[b].comp == ci && !strchr(w[b].key, '.')) {
                fprintf(f, "    %s: ", w[b].key);
                write_value(f, &w[b]);
                done_[b] = 1;
            }
        for (int b = a; b < nw; b++) {
            if (done_[b] || w[b].comp != ci)
                continue;
            const char *dot = strchr(w[b].key, '.');
            int hl = (int)(dot - w[b].key);
            fprintf(f, "    %.*s:\n", hl, w[b].key);
            for (int c2 = b; c2 < nw; c2++)
                if (!done_[c2] && w[c2].comp == ci && !strncmp(w[c2].key, w[b].key, (size_t)hl + 1)) {
                    fprintf(f, "      %s: ", w[c2].key + hl + 1);
                    write_value(f, &w[c2]);
                    done_[c2] = 1;
                }
        }
    }
    free(done_);
    if (fflush(f) != 0 || ferror(f))
        st = vtm__fail(ctx, VTM_EIO, NULL, "--write %s: %s", path, strerror(errno));
done:
    if (f && fclose(f) != 0 && !st)
        st = vtm__fail(ctx, VTM_EIO, NULL, "--write %s: %s", path, strerror(errno));
    free(w);
    free(absmodel);
    free(dir);
    free(absdir);
    free(rel);
    return st;
}

/* ---- the public API (vtm.h) --------------------------------------------------------- */

struct vtm_calibrate_result {
    vtm__calresult r;
};

vtm_status vtm_calibrate(vtm_model *model, vtm_experiment *const *exps, int nexp,
                         const char *const *params, int nparams,
                         const vtm_calibrate_options *opts, vtm_calibrate_result **out)
{
    vtm__model_unbuild(model); /* run.c: the kept build goes first */
    if (!out)
        return model ? vtm__fail(model->ctx, VTM_EINVAL, NULL, "vtm_calibrate: out is NULL")
                     : VTM_EINVAL;
    *out = NULL;
    if (!model)
        return VTM_EINVAL;
    vtm_calibrate_result *res = vtm__alloc(sizeof *res);
    if (!res)
        return vtm__fail(model->ctx, VTM_ENOMEM, NULL, "out of memory");
    vtm__calopts o = {0};
    if (opts) {
        o.lo = opts->lower;
        o.hi = opts->upper;
        o.bounds = opts->bounds;
        o.holdout = opts->holdout;
        o.nholdout = opts->nholdout;
        o.gradient = opts->gradient == VTM_GRADIENT_FD     ? VTM__GRAD_FD
                     : opts->gradient == VTM_GRADIENT_SENS ? VTM__GRAD_SENS
                                                           : VTM__GRAD_AUTO;
        o.max_iter = opts->max_iterations;
        o.fd_step = opts->fd_step;
        o.progress = opts->progress;
        o.progress_user = opts->progress_user;
    }
    vtm_status st = vtm__calibrate(model, exps, nexp, params, nparams, &o, &res->r);
    if (st) {
        vtm__calresult_free(&res->r);
        free(res);
        return st;
    }
    *out = res;
    return VTM_OK;
}

void vtm_calibrate_free(vtm_calibrate_result *res)
{
    if (!res)
        return;
    vtm__calresult_free(&res->r);
    free(res);
}

void vtm_calibrate_summary_of(const vtm_calibrate_result *res, vtm_calibrate_summary *out)
{
    memset(out, 0, sizeof *out);
    if (!res)
        return;
    const vtm__calresult *r = &res->r;
    out->rmse_before = r->rmse_before;
    out->rmse_after = r->rmse_after;
    out->cost_before = r->lsq.cost0;
    out->cost_after = r->lsq.cost;
    out->s2 = r->lsq.s2;
    out->condition = r->lsq.cond;
    out->n_residuals = r->m;
    out->iterations = r->lsq.iterations;
    out->runs = r->nruns;
    out->converged = r->lsq.converged;
    out->reason = r->lsq.reason;
    out->gradient = r->gradient;
    out->fd_step = r->fd_step;
}

int vtm_calibrate_param_count(const vtm_calibrate_result *res) { return res ? res->r.np : 0; }

vtm_status vtm_calibrate_param_of(const vtm_calibrate_result *res, int i, vtm_calibrate_param *out)
{
    if (!res || !out || i < 0 || i >= res->r.np)
        return VTM_EINVAL;
    const vtm__calresult *r = &res->r;
    out->name = r->names[i];
    out->unit = r->unit[i];
    out->start = r->start[i];
    out->value = r->value[i];
    out->std_error = r->lsq.stderr_s[i];
    out->std_error_sigma = r->lsq.stderr_sigma[i];
    out->lower = r->lo[i];
    out->upper = r->hi[i];
    out->at_bound = r->lsq.at_bound[i];
    out->identifiable = !r->lsq.weakly[i];
    out->sensitivity = r->sens[i];
    return VTM_OK;
}

double vtm_calibrate_correlation(const vtm_calibrate_result *res, int i, int j)
{
    if (!res || i < 0 || j < 0 || i >= res->r.np || j >= res->r.np)
        return NAN;
    return res->r.lsq.corr[i * res->r.np + j];
}

int vtm_calibrate_weak_count(const vtm_calibrate_result *res) { return res ? res->r.lsq.nweak : 0; }

const char *vtm_calibrate_weak_text(const vtm_calibrate_result *res, int k)
{
    return res && k >= 0 && k < res->r.lsq.nweak ? res->r.lsq.weak[k].text : NULL;
}

double vtm_calibrate_weak_coef(const vtm_calibrate_result *res, int k, int i)
{
    if (!res || k < 0 || k >= res->r.lsq.nweak || i < 0 || i >= res->r.np)
        return NAN;
    return res->r.lsq.weak[k].dir[i];
}

int vtm_calibrate_experiment_count(const vtm_calibrate_result *res) { return res ? res->r.nexp : 0; }

const char *vtm_calibrate_experiment_name(const vtm_calibrate_result *res, int e)
{
    return res && e >= 0 && e < res->r.nexp ? res->r.exps[e].name : NULL;
}

int vtm_calibrate_experiment_holdout(const vtm_calibrate_result *res, int e)
{
    return res && e >= 0 && e < res->r.nexp ? res->r.exps[e].holdout : 0;
}

void vtm_calibrate_experiment_rmse(const vtm_calibrate_result *res, int e, double *before,
                                   double *after)
{
    int ok = res && e >= 0 && e < res->r.nexp;
    if (before)
        *before = ok ? res->r.exps[e].rmse_before : NAN;
    if (after)
        *after = ok ? res->r.exps[e].rmse_after : NAN;
}

vtm_status vtm_calibrate_apply(vtm_model *model, const vtm_calibrate_result *res)
{
    vtm__model_unbuild(model); /* run.c: the kept build goes first */
    if (!model || !res)
        return VTM_EINVAL;
    for (int j = 0; j < res->r.np; j++) {
        vtm_status st = vtm_model_set_param(model, res->r.names[j], res->r.value[j]);
        if (st)
            return st;
    }
    return VTM_OK;
}

vtm_status vtm_calibrate_write(vtm_model *model, const vtm_calibrate_result *res, const char *path,
                               const char *const *inputs, int ninputs)
{
    vtm__model_unbuild(model); /* run.c: the kept build goes first */
    if (!model || !res || !path)
        return model ? vtm__fail(model->ctx, VTM_EINVAL, NULL, "vtm_calibrate_write: NULL argument")
                     : VTM_EINVAL;
    return vtm__calib_write(model, &res->r, path, inputs, ninputs);
}
