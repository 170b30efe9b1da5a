/*
 * run.c -- the layer above the stages: it runs them one way,
 *     read (yaml.c, model.c) -> build (build.c) -> solve (solve.c) -> output (output.c),
 * for every public entry that needs more than one stage (loading a model and
 * checking it by building it, vtm_model_check, vtm_sim_new/free, vtm_model_run),
 * and for the study layer's one way to run a model: vtm__run (study.h).
 * Nothing in the stages calls back up here.
 *
 * For an experiment, the model is changed for the run only:
 *   inputs:     each driven input's data is replaced by the experiment's
 *               columns (same column names, the model's interpolation);
 *   parameters: initial values p = column(t_start) (linear interpolation),
 *               then the request's pnames = pvalues (SI), as overrides;
 *   times:      simulation.start/stop = the window (tolerances stay).
 * Then build (read nothing again) -> solve -> sample the variables at the
 * requested times from IDAS's dense output, and put the model back.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "study.h"

/* ---- the stages in order ------------------------------------------------------ */

/* The solver's part of a simulation, then the built system. */
void vtm__sim_free(vtm_sim *s)
{
    if (!s)
        return;
    vtm__solver_free(s);
    vtm__sim_destroy(s);
}

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Build and check the model's outputs section against the built system. */
static vtm_status build_checked(vtm_model *m, vtm_sim **s)
{
    vtm_status st = vtm__build(m, s);
    if (!st)
        st = vtm__model_check_sensors(m, *s);
    return st ? st : vtm__resolve_outputs(*s);
}

/* ---- the kept build ------------------------------------------------------------ *
 * Loading checks a model by building it, and so does vtm_model_check. That
 * build is kept on the model (m->built) for the next vtm_model_run, which
 * takes it instead of building again: `vtm run` builds once. It is the build
 * of the model as it is, or none: every public function that takes a model it
 * may change frees it first (vtm__model_unbuild), and so does vtm__run (the
 * study layer changes the model for its runs) and vtm_sim_set_input (a hold
 * is the model's). Those that only read the model keep it: the getters, and
 * vtm_model_set_timing, whose stream the simulation reads from the model when
 * it runs (the build does not look at it). vtm_model_run takes it once; it
 * sets on it what the run decides (the trace interval, an interrupt), as on a
 * build of its own. */
void vtm__model_unbuild(vtm_model *m)
{
    if (!m || !m->built)
        return;
    vtm__sim_free(m->built);
    m->built = NULL;
}

/* Build the model (checked) and keep the build on it. */
static vtm_status build_kept(vtm_model *m)
{
    vtm__model_unbuild(m);
    vtm_sim *s = NULL;
    double t0 = now_seconds();
    vtm_status st = build_checked(m, &s);
    if (st) {
        vtm__sim_free(s);
        return st;
    }
    m->built = s;
    m->built_seconds = now_seconds() - t0;
    return VTM_OK;
}

/* A model is checked at load by building it once; the build is kept. */
static vtm_status load_checked(vtm_status st, vtm_model **out)
{
    if (st)
        return st;
    if ((st = build_kept(*out))) {
        vtm_model_free(*out);
        *out = NULL;
    }
    return st;
}

vtm_status vtm_model_load_file(vtm_ctx *ctx, const char *path, vtm_model **out)
{
    return load_checked(vtm__model_read_file(ctx, path, out), out);
}

vtm_status vtm_model_load_string(vtm_ctx *ctx, const char *text, const char *name,
                                 const char *base_dir, vtm_model **out)
{
    return load_checked(vtm__model_read_string(ctx, text, name, base_dir, out), out);
}

vtm_status vtm_model_check(vtm_model *m)
{
    if (!m)
        return VTM_EINVAL;
    vtm__clear_error(m->ctx);
    /* a kept build is the model as it is, checked when it was made: only the rows
     * are left to check (`vtm check` built the model twice) */
    vtm_status st = m->built ? VTM_OK : build_kept(m);
    if (!st && (st = vtm__check_rows(m)))
        vtm__model_unbuild(m);
    return st;
}

vtm_status vtm_model_write_reduction(vtm_model *m, FILE *f)
{
    if (!m || !f)
        return VTM_EINVAL;
    vtm__model_unbuild(m);
    vtm__clear_error(m->ctx);
    vtm_sim *s = NULL;
    vtm_status st = vtm__build(m, &s);
    if (!st)
        vtm__reduce_write(s, f, 8);
    vtm__sim_free(s);
    return st;
}

vtm_status vtm_sim_new(vtm_model *m, vtm_sim **out)
{
    if (!m || !out)
        return VTM_EINVAL;
    *out = NULL;
    vtm__model_unbuild(m);
    vtm__clear_error(m->ctx);
    vtm_sim *s = NULL;
    vtm_status st = vtm__build(m, &s);
    if (!st)
        st = vtm__solver_start(s);
    if (st) {
        vtm__sim_free(s);
        return st;
    }
    *out = s;
    return VTM_OK;
}

void vtm_sim_free(vtm_sim *s) { vtm__sim_free(s); }

/* ---- vtm_model_run: `vtm run` ----------------------------------------------------- */

static vtm_sim *volatile running_sim;
/* vtm_interrupt() while no simulation is running: the next run stops at its start */
static volatile sig_atomic_t interrupt_pending;

void vtm_interrupt(void)
{
    vtm_sim *s = running_sim;
    interrupt_pending = 1;
    if (s)
        s->interrupt = 1;
}

int vtm__interrupt_requested(int clear)
{
    int r = interrupt_pending;
    if (clear)
        interrupt_pending = 0;
    return r;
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
    /* the build loading or vtm_model_check made of the model as it is, taken
     * (used once), else one of its own */
    vtm_sim *s = m->built;
    int kept = s != NULL;
    double build_seconds = m->built_seconds;
    m->built = NULL;
    vtm__traces *tr = NULL;
    m->t_reached = m->start;
    /* traces asked for with nowhere to go were silently dropped (exit 0, no file) */
    if (!(out ? out : m->trace_file) && m->traces_mark.file) {
        vtm__sim_free(s);
        return vtm__fail(ctx, VTM_EMODEL, &m->traces_mark,
                         "traces need file: PATH (or vtm run --out F)");
    }
    vtm_status st = VTM_OK;
    if (!kept) {
        st = build_checked(m, &s);
        build_seconds = now_seconds() - wall0;
    }
    if (!st)
        st = vtm__check_rows(m);
    if (st) {
        vtm__sim_free(s);
        return st;
    }
    running_sim = s;
    if (interrupt_pending) {
        st = vtm__fail(ctx, VTM_EINTERRUPTED, NULL, "interrupted before the run started");
        goto done;
    }
    double t_open = now_seconds(); /* the phases, for m->timing_out */
    if ((st = vtm__traces_open(m, s, out, energy, progress, wall0, &tr)))
        goto done;
    double interval = m->trace_interval > 0 ? m->trace_interval : (m->stop - m->start) / 1000;
    s->out_interval = interval; /* used for the first step size guess */
    double t_start = now_seconds();
    if ((st = vtm__solver_start(s)))
        goto done;
    double t_solve = now_seconds();
    int nc;
    const int *vars = vtm__traces_vars(tr, &nc);
    if ((st = vtm_sim_set_output(s, interval, vars, nc, vtm__traces_row, tr)))
        goto done;
    if (interrupt_pending)
        s->interrupt = 1;
    st = vtm__traces_end_run(tr, vtm_sim_run(s, m->stop));
    if (m->timing_out) {
        fprintf(m->timing_out,
                "vtm: timing: the model's build %.3g ms (%s); in the run's time: outputs opened "
                "%.3g ms, consistent start %.3g ms, solve %.3g ms (the traces written as it goes)\n",
                1e3 * build_seconds,
                kept ? "made when it was loaded or checked, not in the run's time"
                     : "in the run's time",
                1e3 * (t_start - t_open), 1e3 * (t_solve - t_start), 1e3 * (now_seconds() - t_solve));
        vtm_sim_timing_report(s, m->timing_out);
    }
done:
    running_sim = NULL;
    interrupt_pending = 0;
    m->t_reached = s->started ? s->t : m->start;
    st = vtm__traces_close(tr, st);
    if (stats)
        vtm_sim_stats(s, stats);
    if ((energy_residual || energy_largest) && s->started) {
        double r, b;
        vtm__balance_numbers(s, &r, &b);
        if (energy_residual)
            *energy_residual = r;
        if (energy_largest)
            *energy_largest = b;
    }
    if (wall_seconds)
        *wall_seconds = now_seconds() - wall0;
    vtm__fuel_clear(m);
    if (s->started) {
        vtm_status fs = vtm__fuel_take(m, s);
        if (!st)
            st = fs;
    }
    vtm__sim_free(s);
    return st;
}

void vtm__fuel_clear(vtm_model *m)
{
    for (int i = 0; i < m->nfuel; i++)
        free(m->fuel[i].comp);
    free(m->fuel);
    m->fuel = NULL;
    m->nfuel = 0;
}

/* One entry per fuel account: its energy so far, and the mass from the
 * component's fuel_used variable when it has one. */
vtm_status vtm__fuel_take(vtm_model *m, vtm_sim *s)
{
    const char **comp, **kind;
    double *j;
    int n = vtm__energy_rows(s, &comp, &kind, &j), nf = 0;
    if (n < 0)
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    for (int i = 0; i < n; i++)
        nf += !strcmp(kind[i], "fuel");
    if (nf > 0 && !(m->fuel = vtm__alloc(sizeof *m->fuel * (size_t)nf))) {
        free(comp);
        free(kind);
        free(j);
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    vtm_status st = VTM_OK;
    for (int i = 0; i < n && !st; i++) {
        if (strcmp(kind[i], "fuel"))
            continue;
        struct vtm__fuel *f = &m->fuel[m->nfuel];
        char var[512];
        snprintf(var, sizeof var, "%s.fuel_used", comp[i]);
        /* vtm_sim_var_index sets the error on a miss: look the name up quietly */
        int k = -1;
        for (int v = 0; v < vtm_sim_var_count(s) && k < 0; v++)
            if (!strcmp(vtm_sim_var_name(s, v), var))
                k = v;
        f->joules = j[i];
        f->kg = k >= 0 ? vtm_sim_var_value(s, k) : NAN;
        if (!(f->comp = vtm__strdup(comp[i])))
            st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        else
            m->nfuel++;
    }
    free(comp);
    free(kind);
    free(j);
    return st;
}

void vtm_model_set_timing(vtm_model *m, FILE *out)
{
    if (m)
        m->timing_out = out;
}

int vtm_model_fuel_count(const vtm_model *m) { return m ? m->nfuel : 0; }

void vtm_model_fuel(const vtm_model *m, int i, const char **component, double *joules, double *kg)
{
    int ok = m && i >= 0 && i < m->nfuel;
    if (component)
        *component = ok ? m->fuel[i].comp : NULL;
    if (joules)
        *joules = ok ? m->fuel[i].joules : NAN;
    if (kg)
        *kg = ok ? m->fuel[i].kg : NAN;
}

/* ---- vtm__run: the study layer's run ------------------------------------------------ */

typedef struct sampler {
    vtm__runreq *rq;
    vtm_sim *sim;
    const int *vars;
    int k;                     /* the next sample */
    double *d;                 /* [nsens] scratch */
    vtm_status st;             /* a sensitivity that could not be read, and why */
    char msg[sizeof ((vtm_ctx *)0)->msg];
} sampler;

/* d values / d p at sample k into rq->dvalues (d: [nsens] scratch), from
 * sens.c's IDAS forward sensitivities */
static vtm_status take_sens(vtm_sim *s, vtm__runreq *rq, const int *vars, double t, int k,
                            double *d)
{
    for (int v = 0; v < rq->nvars; v++) {
        vtm_status st = vtm__sens_var(s, t, vars[v], d);
        if (st)
            return st;
        for (int p = 0; p < rq->nsens; p++)
            rq->dvalues[((size_t)p * (size_t)rq->nvars + (size_t)v) * (size_t)rq->ntimes +
                        (size_t)k] = d[p];
    }
    return VTM_OK;
}

static int take_sample(void *user, double t, const double *values, int n)
{
    sampler *sp = user;
    vtm__runreq *rq = sp->rq;
    if (sp->k >= rq->ntimes)
        return 0;
    for (int v = 0; v < n; v++)
        rq->values[(size_t)v * (size_t)rq->ntimes + (size_t)sp->k] = values[v];
    if (rq->nsens > 0 && (sp->st = take_sens(sp->sim, rq, sp->vars, t, sp->k, sp->d))) {
        snprintf(sp->msg, sizeof sp->msg, "%s", sp->sim->ctx->msg);
        return 1;
    }
    sp->k++;
    return 0;
}

/* Declare pnames[0..nsens-1] as the run's sensitivity parameters. */
static vtm_status sens_params(vtm_sim *s, const vtm__runreq *rq)
{
    return vtm__sens_setup_names(s, rq->nsens, rq->pnames);
}

/* What vtm__run changes on the model, to put back. */
typedef struct saved {
    double start, stop;
    int has_stop;
    vtm__override *ov;
    int nov;
    vtm__input **inputs;       /* copy of m->inputs */
} saved;

static vtm_status save(vtm_model *m, saved *sv)
{
    sv->start = m->start;
    sv->stop = m->stop;
    sv->has_stop = m->has_stop;
    sv->nov = m->noverrides;
    sv->ov = vtm__alloc(sizeof *sv->ov * (size_t)(m->noverrides + 1));
    sv->inputs = vtm__alloc(sizeof *sv->inputs * (size_t)(m->ninputs + 1));
    if (!sv->ov || !sv->inputs) {
        free(sv->ov);
        free(sv->inputs);
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    if (m->noverrides)
        memcpy(sv->ov, m->overrides, sizeof *sv->ov * (size_t)m->noverrides);
    if (m->ninputs)
        memcpy(sv->inputs, m->inputs, sizeof *sv->inputs * (size_t)m->ninputs);
    return VTM_OK;
}

static void restore(vtm_model *m, saved *sv)
{
    m->start = sv->start;
    m->stop = sv->stop;
    m->has_stop = sv->has_stop;
    m->noverrides = sv->nov;
    if (sv->nov)
        memcpy(m->overrides, sv->ov, sizeof *sv->ov * (size_t)sv->nov);
    if (m->ninputs)
        memcpy(m->inputs, sv->inputs, sizeof *sv->inputs * (size_t)m->ninputs);
    free(sv->ov);
    free(sv->inputs);
}

/* Apply the experiment and the request's parameters to the model; the drive
 * inputs made go to drv[] (freed by the caller after the model is restored). */
static vtm_status apply(vtm_model *m, vtm__runreq *rq, vtm__input **drv, int *input)
{
    vtm_status st;
    const vtm__experiment *e = rq->exp;
    double settle;
    if (e) {
        int nd = vtm__experiment_ndrive(e);
        st = vtm__experiment_bind_inputs(e, m, input, drv);
        for (int i = 0; !st && i < nd; i++)
            m->inputs[input[i]] = drv[i];
        if (st)
            return st;
        if (vtm__experiment_steady(e, &settle)) { /* each point sets its own */
            m->start = 0;
            m->stop = settle;
            m->has_stop = 1;
            goto params;
        }
        for (int i = 0; i < vtm__experiment_ninitial(e); i++) {
            double v;
            int row;
            const char *name = vtm__experiment_initial_name(e, i);
            if (vtm__experiment_initial_value(e, i, &v, &row) != 0)
                return vtm__fail(m->ctx, VTM_EMODEL, NULL, "experiment %s: initial %s has no value",
                                 vtm__experiment_name(e), name);
            if ((st = vtm_model_set_param(m, name, v)))
                return st;
        }
        m->start = vtm__experiment_start(e);
        m->stop = vtm__experiment_stop(e);
        m->has_stop = 1;
    }
params:
    for (int i = 0; i < rq->nparams; i++)
        if ((st = vtm_model_set_param(m, rq->pnames[i], rq->pvalues[i])))
            return st;
    return VTM_OK;
}

/* ---- steady operating points ------------------------------------------------------ *
 * A steady experiment's point r (data row r - 1) holds every drive input at
 * the row's values and every initial parameter at the row's value, and runs
 * the model from its initial state at t = 0 until it is steady: at
 * t = 1, 2, 4, ... s (at most `settle`) every differential unknown satisfies
 *     |dy/dt| t <= rtol |y| + atol,
 * i.e. what is left to change, at the rate it changes now over the time run
 * so far, is below the tolerance (for a decay exp(-t/tau) this holds once
 * t >> tau). The measured variables are then read at that state. A model
 * that oscillates or drifts (no loss to ambient) has no steady state: an
 * error naming the point, its time and the unknown furthest from settled. */

/* The differential unknowns that are integrals nothing reads back (an
 * engine's fuel used, an energy counter): no residual depends on their value
 * (dF/dy's column is zero at the state reached) and no measured variable reads
 * them. They grow at a steady point for ever, so settled() leaves them out.
 * skip[i] = 1 for those; returns -1 when an evaluation failed. */
static int pure_integrals(vtm_sim *s, double t, const int *vars, int nvars, char *skip)
{
    const double *y = vtm__sim_y(s), *yp = vtm__sim_yp(s);
    double *J = vtm__alloc(sizeof(double) * (size_t)(s->nnz + 1));
    vtm_dual *g = vtm__alloc(sizeof *g);
    int rc = 0;
    if (!J || !g || !y) {
        rc = -1;
        goto out;
    }
    if (vtm__jacobian(s, t, y, yp, 0.0, J)) { /* cj = 0: dF/dy alone */
        rc = -1;
        goto out;
    }
    for (int i = 0; i < s->n; i++) {
        skip[i] = (char)s->udiff[i];
        for (long k = s->colptr[i]; skip[i] && k < s->colptr[i + 1]; k++)
            if (J[k] != 0)
                skip[i] = 0;
    }
    for (int v = 0; v < nvars; v++) {
        vtm__var_value(s, vars[v], t, y, yp, g);
        for (int k = 0; k < g->n; k++)
            if (g->idx[k] >= 0 && g->idx[k] < s->n && g->d[k] != 0)
                skip[g->idx[k]] = 0;
    }
out:
    free(J);
    free(g);
    return rc;
}

static int settled(vtm_sim *s, double t, const char *skip, int *worst, double *ratio)
{
    const double *y = vtm__sim_y(s), *yp = vtm__sim_yp(s);
    vtm_model *m = s->model;
    *worst = -1;
    *ratio = 0;
    for (int i = 0; y && i < s->n; i++) {
        if (!s->udiff[i] || (skip && skip[i]))
            continue;
        double q = fabs(yp[i]) * t / (m->rtol * fabs(y[i]) + m->atol);
        if (!(q <= *ratio)) {
            *ratio = q;
            *worst = i;
        }
    }
    return *ratio <= 1;
}

static vtm_status run_steady(vtm_model *m, vtm__runreq *rq, vtm__input **drv, const int *input,
                             vtm_stats *stats)
{
    const vtm__experiment *e = rq->exp;
    int nd = vtm__experiment_ndrive(e), nini = vtm__experiment_ninitial(e);
    int npts = vtm__experiment_nrows(e);
    vtm_status st = VTM_OK;
    vtm__input **pt = vtm__alloc(sizeof *pt * (size_t)(nd + 1)); /* the point's held inputs */
    int *vars = vtm__alloc(sizeof(int) * (size_t)(rq->nvars + 1));
    double *dsc = vtm__alloc(sizeof(double) * (size_t)(rq->nsens + 1));
    if (!pt || !vars || !dsc)
        st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    for (int i = 0; !st && i < nd; i++) {
        const vtm__input *d = drv[i];
        vtm__input *c = pt[i] = vtm__alloc(sizeof *c);
        if (!c || !(c->name = vtm__strdup(d->name)) ||
            !(c->t = vtm__alloc(2 * sizeof(double))) ||
            !(c->col = vtm__alloc(sizeof(double *) * (size_t)d->ncol)) ||
            !(c->colname = vtm__alloc(sizeof(char *) * (size_t)d->ncol)) ||
            !(c->unit = vtm__alloc(sizeof *c->unit * (size_t)d->ncol))) {
            st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
            break;
        }
        c->nt = 2;
        c->t[0] = -1;
        c->t[1] = 2 * m->stop + 1;
        c->ncol = d->ncol;
        c->interp = d->interp;
        c->mark = d->mark;
        for (int k = 0; !st && k < d->ncol; k++) {
            memcpy(c->unit[k], d->unit[k], sizeof c->unit[k]);
            if (!(c->colname[k] = vtm__strdup(d->colname[k])) ||
                !(c->col[k] = vtm__alloc(2 * sizeof(double))))
                st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        }
        m->inputs[input[i]] = c;
    }
    for (int k = 0; !st && k < rq->ntimes; k++) {
        double pk = rq->times[k];
        int r = (int)lround(pk) - 1;
        if (!(fabs(pk - (r + 1)) < 1e-9) || r < 0 || r >= npts) {
            st = vtm__fail(m->ctx, VTM_EINVAL, NULL,
                           "vtm__run: %.17g is not an operating point of %s (1 to %d)", pk,
                           vtm__experiment_name(e), npts);
            break;
        }
        for (int i = 0; i < nd; i++)
            for (int c = 0; c < pt[i]->ncol; c++)
                pt[i]->col[c][0] = pt[i]->col[c][1] = drv[i]->col[c][r];
        for (int i = 0; !st && i < nini; i++) {
            double v = vtm__experiment_initial_at(e, i, r);
            if (isnan(v))
                st = vtm__fail(m->ctx, VTM_EMODEL, NULL,
                               "%s:%d: initial %s is empty at operating point %d",
                               vtm__experiment_data_path(e), vtm__experiment_row_line(e, r),
                               vtm__experiment_initial_name(e, i), r + 1);
            else
                st = vtm_model_set_param(m, vtm__experiment_initial_name(e, i), v);
        }
        /* user parameters last: they win over initial ones of the same name */
        for (int i = 0; !st && i < rq->nparams; i++)
            st = vtm_model_set_param(m, rq->pnames[i], rq->pvalues[i]);
        vtm_sim *s = NULL;
        if (!st && !(st = vtm__build(m, &s)) && !(k == 0 && (st = vtm__experiment_check_vars(e, s, NULL))))
            for (int v = 0; !st && v < rq->nvars; v++)
                if ((vars[v] = vtm__var_find(s, vtm__model_sensor(m, rq->vars[v]))) < 0)
                    st = vtm__fail(m->ctx, VTM_ENOTFOUND, NULL, "no variable '%s'", rq->vars[v]);
        if (!st && rq->nsens > 0)
            st = sens_params(s, rq);
        if (!st)
            st = vtm__solver_start(s);
        double t = fmin(1.0, m->stop);
        int worst = -1;
        double ratio = 0;
        char *skip = NULL;
        while (!st) {
            if ((st = vtm_sim_run(s, t)))
                break;
            if (!skip) {
                if (!(skip = vtm__alloc((size_t)s->n + 1))) {
                    st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
                    break;
                }
                if (pure_integrals(s, t, vars, rq->nvars, skip) < 0)
                    memset(skip, 0, (size_t)s->n + 1); /* then every state must settle */
            }
            if (settled(s, t, skip, &worst, &ratio))
                break;
            if (t >= m->stop) {
                st = vtm__fail(m->ctx, VTM_ESOLVER, NULL,
                               "operating point %d (%s line %d) is not steady after %g s: %s "
                               "still changes by %.3g of its tolerance over the run (settle: "
                               "allows longer)",
                               r + 1, vtm__experiment_data_path(e), vtm__experiment_row_line(e, r), t,
                               worst >= 0 ? s->uname[worst] : "?", ratio);
                break;
            }
            t = fmin(2 * t, m->stop);
        }
        free(skip);
        if (!st)
            for (int v = 0; v < rq->nvars; v++)
                rq->values[(size_t)v * (size_t)rq->ntimes + (size_t)k] = vtm_sim_var_value(s, vars[v]);
        if (!st && rq->nsens > 0) /* d(steady value)/dp: the sensitivities there */
            st = take_sens(s, rq, vars, s->t, k, dsc);
        if (s && stats) {
            vtm_stats one;
            vtm_sim_stats(s, &one);
            stats->steps += one.steps;
            stats->residuals += one.residuals;
            stats->jacobians += one.jacobians;
            stats->nonlinear_iterations += one.nonlinear_iterations;
            stats->error_test_failures += one.error_test_failures;
            stats->quad_error_test_failures += one.quad_error_test_failures;
            stats->events += one.events;
            stats->restarts += one.restarts;
        }
        vtm__sim_free(s);
    }
    for (int i = 0; pt && i < nd; i++)
        vtm__input_free(pt[i]);
    free(pt);
    free(vars);
    free(dsc);
    return st;
}

vtm_status vtm__run(vtm_model *m, vtm__runreq *rq, vtm_stats *stats)
{
    vtm__model_unbuild(m); /* the run changes the model (and builds its own) */
    if (!m || !rq || rq->nvars < 0 || rq->ntimes < 0 || (rq->nvars && !rq->vars) ||
        (rq->ntimes && !rq->times) || (rq->nvars && rq->ntimes && !rq->values) ||
        rq->nparams < 0 || (rq->nparams && (!rq->pnames || !rq->pvalues)) || rq->nsens < 0 ||
        rq->nsens > rq->nparams)
        return m ? vtm__fail(m->ctx, VTM_EINVAL, NULL, "vtm__run: bad request") : VTM_EINVAL;
    vtm__clear_error(m->ctx);
    if (stats)
        memset(stats, 0, sizeof *stats);
    for (size_t i = 0; i < (size_t)rq->nvars * (size_t)rq->ntimes; i++)
        rq->values[i] = NAN;
    if (rq->nsens > 0 && !rq->dvalues)
        return vtm__fail(m->ctx, VTM_EINVAL, NULL, "vtm__run: nsens %d but no dvalues", rq->nsens);
    for (size_t i = 0; rq->dvalues && i < (size_t)rq->nsens * (size_t)rq->nvars * (size_t)rq->ntimes;
         i++)
        rq->dvalues[i] = NAN;
    vtm_status st;
    int nd = rq->exp ? vtm__experiment_ndrive(rq->exp) : 0;
    vtm__input **drv = vtm__alloc(sizeof *drv * (size_t)(nd + 1));
    int *input = vtm__alloc(sizeof(int) * (size_t)(nd + 1));
    if (!drv || !input) {
        free(drv);
        free(input);
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    saved sv;
    if ((st = save(m, &sv))) {
        free(drv);
        free(input);
        return st;
    }
    vtm_sim *s = NULL;
    int *vars = NULL;
    if ((st = apply(m, rq, drv, input)))
        goto done;
    if (rq->exp && vtm__experiment_steady(rq->exp, NULL)) {
        st = run_steady(m, rq, drv, input, stats);
        stats = NULL; /* summed there */
        goto done;
    }
    double eps = 1e-9 * fmax(1.0, fmax(fabs(m->start), fabs(m->stop)));
    for (int k = 0; k < rq->ntimes; k++)
        if (!(rq->times[k] >= m->start - eps && rq->times[k] <= m->stop + eps) ||
            (k > 0 && !(rq->times[k] >= rq->times[k - 1]))) {
            st = vtm__fail(m->ctx, VTM_EINVAL, NULL,
                           "vtm__run: sample time %.17g s is out of order or outside %g s to %g s",
                           rq->times[k], m->start, m->stop);
            goto done;
        }
    if ((st = vtm__build(m, &s)) || (rq->exp && (st = vtm__experiment_check_vars(rq->exp, s, NULL))))
        goto done;
    vars = vtm__alloc(sizeof(int) * (size_t)(rq->nvars + 1));
    if (!vars) {
        st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        goto done;
    }
    for (int v = 0; v < rq->nvars; v++)
        /* a measured variable the model's sensors: map redirects (model.c) */
        if ((vars[v] = vtm__var_find(s, vtm__model_sensor(m, rq->vars[v]))) < 0) {
            st = vtm__fail(m->ctx, VTM_ENOTFOUND, NULL, "no variable '%s'", rq->vars[v]);
            goto done;
        }
    /* the first step's scale: the sample spacing (as a trace interval would) */
    if (rq->ntimes > 1)
        s->out_interval = (rq->times[rq->ntimes - 1] - rq->times[0]) / (rq->ntimes - 1);
    if ((rq->nsens > 0 && (st = sens_params(s, rq))) || (st = vtm__solver_start(s)))
        goto done;
    sampler *sp = vtm__alloc(sizeof *sp);
    if (!sp) {
        st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        goto done;
    }
    sp->rq = rq;
    sp->sim = s;
    sp->vars = vars;
    if (rq->nsens > 0 && !(sp->d = vtm__alloc(sizeof(double) * (size_t)rq->nsens))) {
        free(sp);
        st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        goto done;
    }
    if ((st = vtm__sim_set_output_times(s, rq->times, rq->ntimes, vars, rq->nvars, take_sample, sp))) {
        free(sp->d);
        free(sp);
        goto done;
    }
    double t_end = rq->ntimes ? fmax(rq->times[rq->ntimes - 1], m->start) : m->stop;
    if (t_end > m->start + eps)
        st = vtm_sim_run(s, t_end);
    else
        st = vtm_sim_run(s, m->start); /* samples at the start only */
    if (sp->st) /* the callback stopped the run: say why */
        st = vtm__fail(m->ctx, sp->st, NULL, "%s", sp->msg);
    free(sp->d);
    free(sp);
done:
    if (stats && s)
        vtm_sim_stats(s, stats);
    free(vars);
    vtm__sim_free(s);
    restore(m, &sv);
    for (int i = 0; i < nd; i++)
        vtm__input_free(drv[i]);
    free(drv);
    free(input);
    return st;
}
