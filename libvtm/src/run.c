/*
 * run.c -- the study layer's one way to run a model: vtm__run (study.h).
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

#include "study.h"

typedef struct sampler {
    vtm__runreq *rq;
    int k;                     /* the next sample */
} sampler;

static int take_sample(void *user, double t, const double *values, int n)
{
    sampler *sp = user;
    vtm__runreq *rq = sp->rq;
    (void)t;
    if (sp->k >= rq->ntimes)
        return 0;
    for (int v = 0; v < n; v++)
        rq->values[(size_t)v * (size_t)rq->ntimes + (size_t)sp->k] = values[v];
    sp->k++;
    return 0;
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

/* Apply the experiment and the request's parameters to the model. */
static vtm_status apply(vtm_model *m, vtm__runreq *rq)
{
    vtm_status st;
    const vtm__experiment *e = rq->exp;
    if (e) {
        for (int i = 0; i < vtm__experiment_ndrive(e); i++) {
            int j;
            vtm__input *in = vtm__experiment_drive(e, i, &j);
            if (j < 0 || j >= m->ninputs || !in)
                return vtm__fail(m->ctx, VTM_EINTERNAL, NULL, "experiment %s is not bound",
                                 vtm__experiment_name(e));
            m->inputs[j] = in;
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
    for (int i = 0; i < rq->nparams; i++)
        if ((st = vtm_model_set_param(m, rq->pnames[i], rq->pvalues[i])))
            return st;
    return VTM_OK;
}

vtm_status vtm__run(vtm_model *m, vtm__runreq *rq, vtm_stats *stats)
{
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
    if (rq->nsens > 0) {
        /* the hook for sensitivities: vtm__sens_setup(s, ...) before the
         * solver starts, vtm__sens_var(s, t, var, d) in take_sample */
        return vtm__fail(m->ctx, VTM_EINVAL, NULL,
                         "vtm__run: sensitivities are not available (use finite differences)");
    }
    vtm_status st;
    if (rq->exp && vtm__experiment_bound(rq->exp) != m &&
        (st = vtm__experiment_bind((vtm__experiment *)rq->exp, m)))
        return st;
    saved sv;
    if ((st = save(m, &sv)))
        return st;
    vtm_sim *s = NULL;
    int *vars = NULL;
    if ((st = apply(m, rq)))
        goto done;
    double eps = 1e-9 * fmax(1.0, fmax(fabs(m->start), fabs(m->stop)));
    for (int k = 0; k < rq->ntimes; k++)
        if (!(rq->times[k] >= m->start - eps && rq->times[k] <= m->stop + eps) ||
            (k > 0 && !(rq->times[k] >= rq->times[k - 1]))) {
            st = vtm__fail(m->ctx, VTM_EINVAL, NULL,
                           "vtm__run: sample time %.17g s is out of order or outside %g s to %g s",
                           rq->times[k], m->start, m->stop);
            goto done;
        }
    if ((st = vtm__build(m, &s)))
        goto done;
    vars = vtm__alloc(sizeof(int) * (size_t)(rq->nvars + 1));
    if (!vars) {
        st = vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        goto done;
    }
    for (int v = 0; v < rq->nvars; v++)
        if ((vars[v] = vtm__var_find(s, rq->vars[v])) < 0) {
            st = vtm__fail(m->ctx, VTM_ENOTFOUND, NULL, "no variable '%s'", rq->vars[v]);
            goto done;
        }
    /* the first step's scale: the sample spacing (as a trace interval would) */
    if (rq->ntimes > 1)
        s->out_interval = (rq->times[rq->ntimes - 1] - rq->times[0]) / (rq->ntimes - 1);
    if ((st = vtm__solver_start(s)))
        goto done;
    sampler sp = {rq, 0};
    if ((st = vtm__sim_set_output_times(s, rq->times, rq->ntimes, vars, rq->nvars, take_sample, &sp)))
        goto done;
    double t_end = rq->ntimes ? fmax(rq->times[rq->ntimes - 1], m->start) : m->stop;
    if (t_end > m->start + eps)
        st = vtm_sim_run(s, t_end);
    else
        st = vtm_sim_run(s, m->start); /* samples at the start only */
done:
    if (stats && s)
        vtm_sim_stats(s, stats);
    free(vars);
    vtm__sim_destroy(s);
    restore(m, &sv);
    return st;
}
