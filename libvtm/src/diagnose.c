/*
 * diagnose.c -- `vtm diagnose`: look for an effect the model lacks
 * (EXPERIMENT.md), fit it, and accept it only when the data support it.
 *
 * Data. Over every experiment e, measured variable v and counted row i the
 * weighted residual is  w_i = (sim_i - meas_i) / sigma_v,  S = sum w_i^2 over
 * the n samples, and the pooled RMSE (SI, K for temperatures) is
 *     rmse = sqrt(S / sum 1/sigma_i^2)
 * (the plain RMSE when one sigma holds for all samples).
 *
 * Candidates (effects.c): every kind on every target, each with one
 * parameter theta, fitted by least squares on top of the model and of the
 * effects accepted so far: 1-D Gauss-Newton on the runs' residuals, with the
 * derivative from a finite difference of whole runs (its step adapted to the
 * response) or, on request, from IDAS sensitivities through vtm__run, in
 * log(theta) for time constants, within the kind's bounds, from the best of
 * several starts for lags (time constants spread over the data's time scales,
 * and one that is about no lag). A fit stops when a step promises or makes
 * less than 0.01 of evidence (below): a decrease of S under 0.01 S / n_eff.
 * (Not vtm__calibrate: a one-parameter fit needs these starts, the zero start
 * of additive parameters and the adaptive step, which a general fitter lacks.)
 *
 * Acceptance. With the noise level unknown, the likelihood-ratio statistic of
 * a candidate against the model without it is  LR = n ln(S0 / S1).  Real
 * residuals are autocorrelated, so n is replaced by the effective sample size
 * of the residual after the fit, series by series, the smaller of an AR(1)
 * estimate and Bartlett's (which also sees a slow drift under white noise):
 *     n_eff = sum_s min(n_s (1 - rho_1) / (1 + rho_1), n_s / tau_s),
 *     tau_s = 1 + 2 sum_{k=1..K} (1 - k/(K+1)) rho_k,  K = min(n/4, max(10, 2 sqrt n)),
 *     rho_k = sum w_i w_{i+k} / sum w_i^2   (rho_1 clamped to [0, 0.999]; no
 *                                            mean is removed, so a bias counts
 *                                            as correlation)
 * A candidate is accepted when
 *     LR_eff = n_eff ln(S0 / S1) > max(p ln(n_eff), chi2_p^-1(1 - alpha / K))
 * (p = 1 parameter; K candidates in the round; alpha = 0.01): it must beat
 * both BIC's price of a parameter and a test at level alpha corrected for
 * trying K candidates. On white noise an extra parameter buys LR ~ chi2_1;
 * on correlated noise the residual after the fit stays correlated, n_eff
 * shrinks and so does LR_eff. After the right effect the residual is white,
 * n_eff ~ n, and LR_eff is large.
 *
 * Greedy: the candidate with the largest LR_eff - threshold is accepted; the
 * others are fitted again on top of it (the 8 best of the round, to keep the
 * cost down), and so on while one still earns its place (at most 4 rounds).
 *
 * Signatures (of the residual of the model as it is, per experiment and
 * measured variable, for the engineer): the autocorrelation at a few lags,
 * and the correlation of the residual with each input column, with its
 * derivative, and with the column delayed by L (the L with the largest
 * |correlation| on a grid of delays), against the white-noise band
 * +-1.96/sqrt(n).
 *
 * Parallel: candidate fits are independent; a round runs them on a pool of
 * threads, each with its own context, experiments and candidate models (the
 * study layer and the stages keep no global state; units.c serialises
 * UDUNITS-2, which is not thread-safe).
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "effects.h"
#include "study.h"

#define MAX_ROUNDS 4
#define REFIT_BEST 8
#define NLAGS 12

/* ---- the data, pooled ------------------------------------------------------- */

typedef struct series {
    int exp, var;              /* experiment index, its measured variable */
    const char *name;          /* "block.T" */
    int n;                     /* rows in the window */
    const double *t, *meas;    /* [n] s, SI (NaN: missing) */
    double sigma;              /* SI */
    int off;                   /* into the pooled residual vector */
} series;

typedef struct problem {
    vtm_model *model;          /* the user's model (main thread) */
    vtm__experiment *const *exps;
    int nexp;
    series *ser;
    int nser;
    int n;                     /* pooled rows (missing ones included) */
    int ncount;                /* samples counted */
    double sumw;               /* sum 1/sigma^2 over counted samples */
    double span, dt;           /* longest window, smallest spacing [s] */
    int sens;                  /* derivatives from sensitivities where they exist */
} problem;

/* ---- results ------------------------------------------------------------------ */

typedef struct cand {
    vtm__effect fx;
    int round;                 /* of its last fit */
    int accepted;
    int ok;                    /* fitted (else why[] says why not) */
    char why[256];
    double value, stderr_;     /* SI */
    double S0, S1, rmse0, rmse1;
    double n_eff, lr, thr;
    int runs;
    int sens;                  /* its slope came from sensitivities */
} cand;

struct vtm_diagnosis {
    vtm_ctx *ctx;
    char *model_path;
    double rmse_before, rmse_after;
    int n;                     /* samples counted */
    cand *c;                   /* best first, accepted first */
    int nc, nacc;
    vtm__effect *acc;          /* accepted, in order */
    double *accv;
    vtm_diag_signature *sig;
    int nsig;
    vtm_diag_autocorr *ac;
    int nac;
    double band;               /* 1.96 / sqrt(n) of the first series */
    int threads;
    long runs;
};

/* ---- statistics --------------------------------------------------------------- */

/* S and rho per series of weighted residuals w (NaN: missing); n_eff. */
/* The effective sample size of one series x [n] (NaN: missing): the smaller of
 * the AR(1) and the Bartlett-window estimates (see the header). */
double vtm__neff_series(const double *x, int n)
{
    double ss = 0;
    int cnt = 0;
    for (int i = 0; i < n; i++)
        if (!isnan(x[i])) {
            ss += x[i] * x[i];
            cnt++;
        }
    if (cnt == 0 || !(ss > 0))
        return cnt;
    /* rho_k = sum x_i x_{i+k} / sum x_i^2 (no mean removed), k = 1 .. K */
    int K = (int)fmin(n / 4.0, fmax(10.0, 2 * sqrt((double)n)));
    double rho1 = 0, tau = 1;
    for (int k = 1; k <= K; k++) {
        double sp = 0;
        for (int i = 0; i + k < n; i++)
            if (!isnan(x[i]) && !isnan(x[i + k]))
                sp += x[i] * x[i + k];
        double rk = sp / ss;
        if (k == 1)
            rho1 = rk;
        tau += 2 * (1 - (double)k / (K + 1)) * rk; /* Bartlett window */
    }
    rho1 = rho1 < 0 ? 0 : rho1 > 0.999 ? 0.999 : rho1;
    return fmin(cnt * (1 - rho1) / (1 + rho1), cnt / fmax(tau, 1.0));
}

/* S = sum w^2 over every series of weighted residuals w (NaN: missing), and
 * (n_eff not NULL) the pooled effective sample size. */
static double cost_of(const problem *P, const double *w, double *n_eff)
{
    double S = 0, ne = 0;
    for (int s = 0; s < P->nser; s++) {
        const double *x = w + P->ser[s].off;
        for (int i = 0; i < P->ser[s].n; i++)
            if (!isnan(x[i]))
                S += x[i] * x[i];
        if (n_eff)
            ne += vtm__neff_series(x, P->ser[s].n);
    }
    if (n_eff)
        *n_eff = ne;
    return S;
}

/* Inverse of the standard normal CDF (Acklam's rational approximation, relative
 * error below 1.2e-9). */
static double norm_inv(double p)
{
    static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                               -2.759285104469687e+02, 1.383577518672690e+02,
                               -3.066479806614716e+01, 2.506628277459239e+00};
    static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                               -1.556989798598866e+02, 6.680131188771972e+01,
                               -1.328068155288572e+01};
    static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                               -2.400758277161838e+00, -2.549732539343734e+00,
                               4.374664141464968e+00, 2.938163982698783e+00};
    static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                               2.445134137142996e+00, 3.754408661907416e+00};
    double q, r;
    if (p <= 0)
        return -INFINITY;
    if (p >= 1)
        return INFINITY;
    if (p < 0.02425) {
        q = sqrt(-2 * log(p));
        return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
               ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    }
    if (p > 1 - 0.02425) {
        q = sqrt(-2 * log(1 - p));
        return -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
               ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    }
    q = p - 0.5;
    r = q * q;
    return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
           (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

/* The chi-square quantile with k degrees of freedom at probability 1 - a
 * (k = 1 exactly through the normal; else Wilson-Hilferty). */
double vtm__chi2_upper(int k, double a)
{
    if (k <= 1) {
        double z = norm_inv(1 - a / 2);
        return z * z;
    }
    double z = norm_inv(1 - a), h = 2.0 / (9.0 * k);
    double c = 1 - h + z * sqrt(h);
    return k * c * c * c;
}

/* The acceptance threshold for one parameter, K candidates, alpha. */
static double threshold(double n_eff, int K, double alpha)
{
    double bic = log(n_eff > 1 ? n_eff : 1);
    double lrt = vtm__chi2_upper(1, alpha / (K > 1 ? K : 1));
    return bic > lrt ? bic : lrt;
}

/* ---- runs -------------------------------------------------------------------------- */

/* A worker's copy of the experiments (its own context). */
typedef struct worker {
    const problem *P;
    vtm_ctx *ctx;
    vtm__experiment **exps;
    int nexp;
    long runs;
    char msg[512];
} worker;

/* Weighted residuals w [P->n] of model m with parameter `pname` = v (pname NULL:
 * none), on the worker's experiments. */
static vtm_status residuals(worker *wk, vtm_model *m, const char *pname, double v, double *w,
                            double *Jw)
{
    const problem *P = wk->P;
    vtm_status st = VTM_OK;
    for (int e = 0; e < P->nexp && !st; e++) {
        const vtm__experiment *x = wk->exps[e];
        int nv = 0, nt = vtm__experiment_nrows(x);
        const char *names[64];
        int sidx[64];
        for (int s = 0; s < P->nser; s++)
            if (P->ser[s].exp == e && nv < 64) {
                names[nv] = P->ser[s].name;
                sidx[nv++] = s;
            }
        int sens = Jw && pname;
        double *vals = vtm__alloc(sizeof(double) * (size_t)(nv * nt * (sens ? 2 : 1) + 1));
        if (!vals)
            return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        vtm__runreq rq = {0};
        rq.exp = x;
        rq.nparams = pname ? 1 : 0;
        rq.pnames = &pname;
        rq.pvalues = &v;
        rq.nvars = nv;
        rq.vars = names;
        rq.ntimes = nt;
        rq.times = vtm__experiment_times(x);
        rq.values = vals;
        if (sens) { /* d values / d v from IDAS's forward sensitivities */
            rq.nsens = 1;
            rq.dvalues = vals + (size_t)nv * (size_t)nt;
        }
        st = vtm__run(m, &rq, NULL);
        wk->runs++;
        for (int k = 0; k < nv && !st; k++) {
            const series *sr = &P->ser[sidx[k]];
            for (int i = 0; i < sr->n; i++) {
                size_t at = (size_t)k * (size_t)nt + (size_t)i;
                double sim = vals[at];
                w[sr->off + i] = isnan(sr->meas[i]) ? NAN : (sim - sr->meas[i]) / sr->sigma;
                if (!isnan(sr->meas[i]) && !isfinite(sim))
                    st = VTM_ESOLVER;
                if (sens) {
                    double d = rq.dvalues[at];
                    Jw[sr->off + i] = isnan(sr->meas[i]) ? NAN : d / sr->sigma;
                    if (!isnan(sr->meas[i]) && !isfinite(d))
                        st = VTM_ESOLVER;
                }
            }
        }
        free(vals);
    }
    return st;
}

/* ---- fitting one candidate ----------------------------------------------------------- */

typedef struct fitpt {
    double p, S;
} fitpt;

/* Cost at p, remembering the best point; w receives the residuals. */
static vtm_status eval_at(worker *wk, vtm_model *m, const cand *c, double p, double *w, double *S,
                          fitpt *best, double *wbest, double *Jw)
{
    if (vtm__interrupt_requested(0)) { /* vtm_interrupt (a signal): stop between runs */
        *S = INFINITY;
        return VTM_EINTERRUPTED;
    }
    vtm_status st = residuals(wk, m, c->fx.param, p, w, Jw);
    if (st) {
        *S = INFINITY;
        return st;
    }
    *S = cost_of(wk->P, w, NULL);
    if (*S < best->S) {
        best->S = *S;
        best->p = p;
        memcpy(wbest, w, sizeof(double) * (size_t)wk->P->n);
    }
    return VTM_OK;
}

static double clampd(double x, double lo, double hi, int bounded)
{
    if (!bounded)
        return x;
    return x < lo ? lo : x > hi ? hi : x;
}

/* Fit c's parameter on model m (the candidate's text loaded). 1-D Gauss-Newton
 * on u = log p (logscale) or u = p, projected onto the bounds. */
static void fit(worker *wk, vtm_model *m, cand *c, double S0)
{
    const problem *P = wk->P;
    const vtm__effect *f = &c->fx;
    int n = P->n, bounded = f->hi > f->lo;
    double *w = vtm__alloc(sizeof(double) * (size_t)n * 5 + 1);
    if (!w) {
        snprintf(c->why, sizeof c->why, "out of memory");
        return;
    }
    double *w2 = w + n, *wb = w + 2 * n, *Jw = w + 3 * n, *Jw2 = w + 4 * n;
    fitpt best = {NAN, INFINITY};
    double S;
    long runs0 = wk->runs;
    /* starts */
    for (int i = 0; i < (f->nstarts > 0 ? f->nstarts : 1); i++)
        eval_at(wk, m, c, f->nstarts > 0 ? f->starts[i] : f->start, w, &S, &best, wb, NULL);
    if (!isfinite(best.S)) {
        snprintf(c->why, sizeof c->why, "no run succeeded: %s", vtm_errmsg(m->ctx));
        free(w);
        return;
    }
    int lg = f->logscale;
    double p = best.p, Sp = best.S, Jtj = 0;
    memcpy(w, wb, sizeof(double) * (size_t)n);
    /* the derivative from sensitivities where the parameter has them (one run for
     * value and slope), else from finite differences of whole runs */
    int sens = P->sens;
    if (sens) {
        double Ss;
        vtm_status ss = eval_at(wk, m, c, p, w, &Ss, &best, wb, Jw);
        if (ss) {
            sens = 0;
            memcpy(w, wb, sizeof(double) * (size_t)n);
        }
    }
    c->sens = sens;
    /* A change dS of S changes the evidence n_eff ln(S0/S) by n_eff dS / S: a fit
     * stops when a step promises or makes less than 0.01 of evidence, that is
     * dS < tol = 0.01 S / n_eff of the current residual (0.01 on white noise) */
    double ne0, tol;
    cost_of(P, w, &ne0);
    tol = 1e-2 * fmax(1.0, Sp / fmax(ne0, 1.0));
    /* the finite-difference step: in log(p) for a time constant, absolute else;
     * adapted so that the change it makes (RMS over the samples, in sigma) stands
     * well above the solver's noise and stays in the linear range: 1e-2 .. 3 */
    double h = lg ? 1e-2 : fmax(1e-3 * fabs(p), f->kind == VTM__FX_HEAT_LOSS ? 1e-2 : 1e-3);
    for (int it = 0; it < 12; it++) {
        double jr = 0, jj = 0;
        int got = 0;
        if (sens) {
            for (int i = 0; i < n; i++)
                if (!isnan(w[i]) && !isnan(Jw[i])) {
                    double J = lg ? Jw[i] * p : Jw[i]; /* d w / d log p */
                    jr += J * w[i];
                    jj += J * J;
                }
            got = 1;
        }
        for (int tries = 0; tries < 10 && !got; tries++) {
            double ph = lg ? p * exp(h) : p + h, Sh;
            if (bounded && ph > f->hi)
                ph = lg ? p * exp(-h) : p - h;
            double du = lg ? log(ph / p) : ph - p;
            if (!(du != 0) || eval_at(wk, m, c, ph, w2, &Sh, &best, wb, NULL)) {
                h *= 0.1;
                continue;
            }
            double dd = 0;
            int cnt = 0;
            jr = jj = 0;
            for (int i = 0; i < n; i++)
                if (!isnan(w[i]) && !isnan(w2[i])) {
                    double J = (w2[i] - w[i]) / du;
                    jr += J * w[i];
                    jj += J * J;
                    dd += (w2[i] - w[i]) * (w2[i] - w[i]);
                    cnt++;
                }
            dd = cnt ? sqrt(dd / cnt) : 0;
            if (dd < 1e-2 && (lg ? h < 0.5 : h < 1e12))
                h = lg ? fmin(10 * h, 0.5) : 10 * h;
            else if (dd > 3 && h > (lg ? 1e-6 : 1e-12))
                h *= 0.1;
            else
                got = 1;
        }
        /* the decrease a Gauss-Newton step promises, S - S_min = (J.r)^2 / J.J */
        if (!(jj > 0) || jr * jr / jj < tol) {
            Jtj = jj > 0 ? jj : Jtj;
            break;
        }
        Jtj = jj;
        double step = -jr / jj, u = lg ? log(p) : p;
        /* a lag's time constant moves at most a factor 10 per step */
        if (lg && fabs(step) > 2.3)
            step = step > 0 ? 2.3 : -2.3;
        int improved = 0;
        for (int half = 0; half < 6 && !improved; half++, step *= 0.5) {
            double pn = lg ? exp(u + step) : u + step;
            pn = clampd(pn, f->lo, f->hi, bounded);
            if (lg && pn <= 0)
                pn = f->lo > 0 ? f->lo : p * 1e-3;
            if (pn == p)
                break;
            double Sn;
            if (eval_at(wk, m, c, pn, w2, &Sn, &best, wb, sens ? Jw2 : NULL) == VTM_OK &&
                Sn < Sp) {
                double gain = Sp - Sn; /* below tol: done */
                double moved = lg ? fabs(log(pn / p)) : fabs(pn - p) / fmax(fabs(pn), 1e-12);
                p = pn;
                Sp = Sn;
                memcpy(w, w2, sizeof(double) * (size_t)n);
                if (sens)
                    memcpy(Jw, Jw2, sizeof(double) * (size_t)n);
                improved = 1;
                double ne;
                cost_of(P, w, &ne);
                tol = 1e-2 * fmax(1.0, Sp / fmax(ne, 1.0));
                if (gain < tol || moved < 1e-6)
                    it = 1000;
            }
        }
        if (!improved)
            break;
    }
    c->value = best.p;
    c->S1 = best.S;
    c->S0 = S0;
    c->ok = 1;
    double ne;
    cost_of(P, wb, &ne);
    c->n_eff = ne;
    c->rmse0 = sqrt(S0 / P->sumw);
    c->rmse1 = sqrt(best.S / P->sumw);
    /* standard error of the estimate, with the noise level from the fit and
     * the information shrunk by n/n_eff for the correlation */
    double s2 = best.S / (P->ncount > 1 ? P->ncount - 1 : 1) * (ne > 0 ? P->ncount / ne : 1);
    double se = Jtj > 0 ? sqrt(s2 / Jtj) : INFINITY;
    c->stderr_ = lg ? se * best.p : se;
    c->runs = (int)(wk->runs - runs0);
    free(w);
}

/* ---- the pool ----------------------------------------------------------------------- */

typedef struct pool {
    const problem *P;
    const vtm__effect *acc;    /* accepted so far */
    const double *accv;
    int nacc;
    cand *c;
    int *todo;                 /* candidate indices to fit this round */
    int ntodo, next;
    int round;
    double S0;                 /* cost of the model with the accepted effects */
    pthread_mutex_t lock;
    vtm_status fatal;          /* out of memory: stop */
    char fatal_msg[512];
} pool;

static vtm_status worker_open(worker *wk, const problem *P, vtm_ctx *main_ctx)
{
    memset(wk, 0, sizeof *wk);
    wk->P = P;
    wk->ctx = vtm_ctx_new();
    if (!wk->ctx)
        return VTM_ENOMEM;
    for (int i = 0; i < main_ctx->nplugins; i++)
        if (vtm_plugin_load(wk->ctx, main_ctx->plugins[i].path))
            return VTM_EPLUGIN;
    wk->exps = vtm__alloc(sizeof *wk->exps * (size_t)(P->nexp + 1));
    if (!wk->exps)
        return VTM_ENOMEM;
    for (int e = 0; e < P->nexp; e++) {
        vtm_status st = vtm__experiment_load(wk->ctx, vtm__experiment_path(P->exps[e]),
                                             vtm__experiment_data_path(P->exps[e]), &wk->exps[e]);
        if (st)
            return st;
        wk->nexp++;
    }
    return VTM_OK;
}

static void worker_close(worker *wk)
{
    for (int e = 0; e < wk->nexp; e++)
        vtm__experiment_free(wk->exps[e]);
    free(wk->exps);
    vtm_ctx_free(wk->ctx);
}

/* Fit one candidate in a worker: its model text, loaded, fitted, freed. */
static void fit_one(worker *wk, pool *pl, cand *c)
{
    const problem *P = pl->P;
    int nfx = pl->nacc + 1;
    vtm__effect *fx = vtm__alloc(sizeof *fx * (size_t)nfx);
    double *v = vtm__alloc(sizeof *v * (size_t)nfx);
    char *text = NULL;
    vtm_model *m = NULL;
    if (!fx || !v) {
        snprintf(c->why, sizeof c->why, "out of memory");
        goto done;
    }
    for (int i = 0; i < pl->nacc; i++) {
        fx[i] = pl->acc[i];
        v[i] = pl->accv[i];
    }
    fx[pl->nacc] = c->fx;
    v[pl->nacc] = c->fx.start;
    pthread_mutex_lock(&pl->lock); /* the user's model is read, not changed */
    text = vtm__effects_text(P->model, P->model->path, "candidate", NULL, fx, v, nfx);
    if (!text)
        snprintf(c->why, sizeof c->why, "%s", vtm_errmsg(P->model->ctx));
    pthread_mutex_unlock(&pl->lock);
    if (!text)
        goto done;
    if (vtm_model_load_string(wk->ctx, text, "<diagnose candidate>", NULL, &m)) {
        snprintf(c->why, sizeof c->why, "%s", vtm_errmsg(wk->ctx));
        goto done;
    }
    fit(wk, m, c, pl->S0);
done:
    c->round = pl->round;
    vtm_model_free(m);
    free(text);
    free(fx);
    free(v);
}

static void *pool_main(void *arg)
{
    void **a = arg;
    pool *pl = a[0];
    worker *wk = a[1];
    for (;;) {
        pthread_mutex_lock(&pl->lock);
        int k = pl->next < pl->ntodo && !pl->fatal && !vtm__interrupt_requested(0)
                    ? pl->todo[pl->next++]
                    : -1;
        pthread_mutex_unlock(&pl->lock);
        if (k < 0)
            break;
        fit_one(wk, pl, &pl->c[k]);
    }
    return NULL;
}

/* Fit the candidates of pl->todo on nw workers (threads when nw > 1). */
static void pool_run(pool *pl, worker *wk, int nw)
{
    pl->next = 0;
    if (nw <= 1) {
        void *a[2] = {pl, &wk[0]};
        pool_main(a);
        return;
    }
    pthread_t th[64];
    void *args[64][2];
    int started = 0;
    for (int i = 0; i < nw && i < 64; i++) {
        args[i][0] = pl;
        args[i][1] = &wk[i];
        if (pthread_create(&th[i], NULL, pool_main, args[i]) == 0)
            started++;
        else
            break;
    }
    if (started == 0) {
        void *a[2] = {pl, &wk[0]};
        pool_main(a);
    }
    for (int i = 0; i < started; i++)
        pthread_join(th[i], NULL);
}

/* ---- signatures ------------------------------------------------------------------------ */

/* Pearson correlation of x and y over entries where both are finite. */
static double corr(const double *x, const double *y, int n)
{
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    int k = 0;
    for (int i = 0; i < n; i++)
        if (isfinite(x[i]) && isfinite(y[i])) {
            sx += x[i];
            sy += y[i];
            k++;
        }
    if (k < 3)
        return NAN;
    double mx = sx / k, my = sy / k;
    for (int i = 0; i < n; i++)
        if (isfinite(x[i]) && isfinite(y[i])) {
            sxx += (x[i] - mx) * (x[i] - mx);
            syy += (y[i] - my) * (y[i] - my);
            sxy += (x[i] - mx) * (y[i] - my);
        }
    return sxx > 0 && syy > 0 ? sxy / sqrt(sxx * syy) : NAN;
}

static vtm_status signatures(vtm_diagnosis *d, const problem *P, const double *w)
{
    for (int s = 0; s < P->nser; s++) {
        const series *sr = &P->ser[s];
        const vtm__experiment *x = P->exps[sr->exp];
        vtm_model *m = P->model;
        int n = sr->n;
        double *r = vtm__alloc(sizeof(double) * (size_t)n * 3 + 1);
        if (!r)
            return vtm__fail(d->ctx, VTM_ENOMEM, NULL, "out of memory");
        double *u = r + n, *ul = r + 2 * n;
        for (int i = 0; i < n; i++)
            r[i] = w[sr->off + i] * sr->sigma; /* SI */
        /* autocorrelation at lags spread over the window (no mean removed) */
        static const int lags[] = {1, 2, 5, 10, 20, 50, 100, 200, 500, 1000};
        for (int li = 0; li < (int)(sizeof lags / sizeof lags[0]); li++) {
            int L = lags[li];
            if (L >= n / 2)
                break;
            double num = 0, den = 0;
            for (int i = 0; i < n; i++)
                if (isfinite(r[i])) {
                    den += r[i] * r[i];
                    if (i + L < n && isfinite(r[i + L]))
                        num += r[i] * r[i + L];
                }
            vtm_diag_autocorr *na = vtm__realloc(d->ac, sizeof *na * (size_t)(d->nac + 1));
            if (!na) {
                free(r);
                return vtm__fail(d->ctx, VTM_ENOMEM, NULL, "out of memory");
            }
            d->ac = na;
            vtm_diag_autocorr *a = &d->ac[d->nac++];
            snprintf(a->experiment, sizeof a->experiment, "%s", vtm__experiment_name(x));
            snprintf(a->variable, sizeof a->variable, "%s", sr->name);
            a->lag = sr->t[L < n ? L : 0] - sr->t[0];
            a->lag_samples = L;
            a->value = den > 0 ? num / den : NAN;
        }
        /* each input column, as the experiment drives it */
        int nd = vtm__experiment_ndrive(x);
        int *dix = vtm__alloc(sizeof(int) * (size_t)(nd + 1));
        vtm__input **din = vtm__alloc(sizeof *din * (size_t)(nd + 1));
        vtm_status bs = dix && din ? vtm__experiment_bind_inputs(x, m, dix, din) : VTM_ENOMEM;
        if (bs) {
            for (int q = 0; din && q < nd; q++)
                vtm__input_free(din[q]);
            free(dix);
            free(din);
            free(r);
            return bs == VTM_ENOMEM ? vtm__fail(d->ctx, VTM_ENOMEM, NULL, "out of memory") : bs;
        }
        for (int j = 0; j < m->ninputs; j++) {
            const vtm__input *in = m->inputs[j];
            for (int dd = 0; dd < nd; dd++)
                if (dix[dd] == j && din[dd])
                    in = din[dd];
            for (int k = 0; k < in->ncol; k++) {
                int hint = 0;
                for (int i = 0; i < n; i++)
                    u[i] = vtm__input_eval(in, k, sr->t[i], &hint);
                vtm_diag_signature g = {0};
                snprintf(g.experiment, sizeof g.experiment, "%s", vtm__experiment_name(x));
                snprintf(g.variable, sizeof g.variable, "%s", sr->name);
                snprintf(g.signal, sizeof g.signal, "%s.%s", in->name, in->colname[k]);
                g.corr = corr(r, u, n);
                /* derivative (central differences on the rows) */
                for (int i = 0; i < n; i++) {
                    int a = i > 0 ? i - 1 : 0, b = i + 1 < n ? i + 1 : n - 1;
                    ul[i] = b > a && sr->t[b] > sr->t[a] ? (u[b] - u[a]) / (sr->t[b] - sr->t[a]) : NAN;
                }
                g.corr_deriv = corr(r, ul, n);
                /* delayed copies: u(t - L) on a grid of L */
                g.best_lag = 0;
                g.corr_lag = g.corr;
                double span = sr->t[n - 1] - sr->t[0];
                for (int q = 1; q <= NLAGS && span > 0; q++) {
                    double L = span / 3 * pow(1e-3, (double)(NLAGS - q) / (NLAGS - 1));
                    hint = 0;
                    for (int i = 0; i < n; i++)
                        ul[i] = sr->t[i] - L >= sr->t[0] ? vtm__input_eval(in, k, sr->t[i] - L, &hint) : NAN;
                    double cl = corr(r, ul, n);
                    if (isfinite(cl) && (!isfinite(g.corr_lag) || fabs(cl) > fabs(g.corr_lag))) {
                        g.corr_lag = cl;
                        g.best_lag = L;
                    }
                }
                vtm_diag_signature *ns = vtm__realloc(d->sig, sizeof *ns * (size_t)(d->nsig + 1));
                if (!ns) {
                    for (int q = 0; q < nd; q++)
                        vtm__input_free(din[q]);
                    free(dix);
                    free(din);
                    free(r);
                    return vtm__fail(d->ctx, VTM_ENOMEM, NULL, "out of memory");
                }
                d->sig = ns;
                d->sig[d->nsig++] = g;
            }
        }
        for (int q = 0; q < nd; q++)
            vtm__input_free(din[q]);
        free(dix);
        free(din);
        if (s == 0) {
            int cnt = 0;
            for (int i = 0; i < n; i++)
                cnt += isfinite(r[i]);
            d->band = cnt > 0 ? 1.96 / sqrt(cnt) : NAN;
        }
        free(r);
    }
    return VTM_OK;
}

/* ---- the diagnosis ----------------------------------------------------------------------- */

static int by_score(const void *a, const void *b)
{
    const cand *x = a, *y = b;
    if (x->accepted != y->accepted)
        return x->accepted ? -1 : 1;
    if (x->accepted)
        return x->round - y->round;
    if (x->ok != y->ok)
        return x->ok ? -1 : 1;
    double sx = x->ok ? x->lr - x->thr : 0, sy = y->ok ? y->lr - y->thr : 0;
    return sx > sy ? -1 : sx < sy ? 1 : 0;
}

static int cores(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > 64 ? 64 : (int)n;
}

vtm_status vtm_diagnose(vtm_model *m, vtm_experiment *const *exps, int nexp,
                        const vtm_diagnose_opts *opts, vtm_diagnosis **out)
{
    vtm__model_unbuild(m); /* run.c: the kept build goes first */
    if (!m || !out || nexp < 1 || !exps)
        return m ? vtm__fail(m->ctx, VTM_EINVAL, NULL, "vtm_diagnose: NULL argument or no experiment")
                 : VTM_EINVAL;
    *out = NULL;
    vtm_ctx *ctx = m->ctx;
    vtm__clear_error(ctx);
    if (!m->path || !m->dir || m->chain[0].ino == 0)
        return vtm__fail(ctx, VTM_EINVAL, NULL,
                         "vtm_diagnose: the model must be loaded from a file (the effects include it)");
    double alpha = opts && opts->alpha > 0 ? opts->alpha : 0.01;
    int max_accept = opts && opts->max_accept > 0 ? opts->max_accept : MAX_ROUNDS;
    int nthreads = opts && opts->threads > 0 ? opts->threads : cores();

    vtm_status st = VTM_OK;
    problem P = {0};
    P.model = m;
    P.exps = exps;
    P.nexp = nexp;
    P.dt = INFINITY;
    P.sens = opts && opts->sensitivities;
    vtm_diagnosis *d = vtm__alloc(sizeof *d);
    worker wk[64];
    int nw = 0;
    cand *c = NULL;
    int nc = 0;
    double *w0 = NULL;
    vtm__effect *fx = NULL;
    const char **meas = NULL;
    int nmeas = 0;
    pool pl;
    memset(&pl, 0, sizeof pl);
    pthread_mutex_init(&pl.lock, NULL);
    if (!d) {
        st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
        goto fail;
    }
    d->ctx = ctx;
    if (!(d->model_path = vtm__strdup(m->path))) {
        st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
        goto fail;
    }

    /* the data */
    for (int e = 0; e < nexp; e++) {
        if ((st = vtm__experiment_bind(exps[e], m)))
            goto fail;
        int nt = vtm__experiment_nrows(exps[e]);
        const double *t = vtm__experiment_times(exps[e]);
        if (nt > 1) {
            P.span = fmax(P.span, t[nt - 1] - t[0]);
            for (int i = 1; i < nt; i++)
                P.dt = fmin(P.dt, t[i] - t[i - 1]);
        }
        for (int k = 0; k < vtm__experiment_nmeasured(exps[e]); k++) {
            series *ns = vtm__realloc(P.ser, sizeof *ns * (size_t)(P.nser + 1));
            const char **nm = vtm__realloc(meas, sizeof *nm * (size_t)(nmeas + 1));
            if (ns)
                P.ser = ns;
            if (nm)
                meas = nm;
            if (!ns || !nm) {
                st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
                goto fail;
            }
            series *sr = &P.ser[P.nser++];
            sr->exp = e;
            sr->var = k;
            sr->name = vtm__experiment_measured_name(exps[e], k);
            sr->n = nt;
            sr->t = t;
            sr->meas = vtm__experiment_measured_values(exps[e], k);
            sr->sigma = vtm__experiment_measured_sigma(exps[e], k);
            sr->off = P.n;
            P.n += nt;
            for (int i = 0; i < nt; i++)
                if (!isnan(sr->meas[i])) {
                    P.ncount++;
                    P.sumw += 1 / (sr->sigma * sr->sigma);
                }
            int seen = 0;
            for (int q = 0; q < nmeas; q++)
                seen |= !strcmp(meas[q], sr->name);
            if (!seen)
                meas[nmeas++] = sr->name;
        }
    }
    if (P.ncount < 3) {
        st = vtm__fail(ctx, VTM_EMODEL, NULL, "diagnose: the experiments hold %d measured samples; "
                       "a diagnosis needs more", P.ncount);
        goto fail;
    }
    if (!isfinite(P.dt))
        P.dt = P.span / 100;
    d->n = P.ncount;

    /* the candidates */
    if ((st = vtm__effects_enumerate(m, meas, nmeas, P.span, P.dt, &fx, &nc)))
        goto fail;
    c = vtm__alloc(sizeof *c * (size_t)(nc + 1));
    pl.todo = vtm__alloc(sizeof(int) * (size_t)(nc + 1));
    w0 = vtm__alloc(sizeof(double) * (size_t)(P.n + 1));
    d->acc = vtm__alloc(sizeof *d->acc * (size_t)(max_accept + 1));
    d->accv = vtm__alloc(sizeof *d->accv * (size_t)(max_accept + 1));
    if (!c || !pl.todo || !w0 || !d->acc || !d->accv) {
        st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
        goto fail;
    }
    for (int i = 0; i < nc; i++)
        c[i].fx = fx[i];

    /* workers: contexts with their own experiments */
    nw = nthreads < nc ? nthreads : nc;
    if (nw < 1)
        nw = 1;
    if (nw > 64)
        nw = 64;
    for (int i = 0; i < nw; i++) {
        vtm_status ws = worker_open(&wk[i], &P, ctx);
        if (ws) {
            st = vtm__fail(ctx, ws, NULL, "diagnose: a worker could not start: %s",
                           wk[i].ctx ? vtm_errmsg(wk[i].ctx) : "out of memory");
            nw = i + 1;
            goto fail;
        }
    }
    d->threads = nw;

    /* the model as it is */
    if ((st = residuals(&wk[0], m, NULL, 0, w0, NULL))) {
        if (!vtm_errmsg(ctx)[0])
            vtm__fail(ctx, st, NULL, "diagnose: the model does not run on the experiments");
        goto fail;
    }
    double S0 = cost_of(&P, w0, NULL);
    d->rmse_before = sqrt(S0 / P.sumw);
    if ((st = signatures(d, &P, w0)))
        goto fail;

    /* greedy rounds */
    pl.P = &P;
    pl.c = c;
    pl.acc = d->acc;
    pl.accv = d->accv;
    for (int i = 0; i < nc; i++)
        pl.todo[pl.ntodo++] = i;
    for (int round = 1; round <= max_accept && pl.ntodo > 0; round++) {
        pl.round = round;
        pl.S0 = S0;
        pl.nacc = d->nacc;
        pool_run(&pl, wk, nw < pl.ntodo ? nw : pl.ntodo);
        if (vtm__interrupt_requested(1)) {
            st = vtm__fail(ctx, VTM_EINTERRUPTED, NULL, "diagnose: interrupted in round %d", round);
            goto fail;
        }
        int K = pl.ntodo, best = -1;
        double bscore = 0;
        for (int q = 0; q < pl.ntodo; q++) {
            cand *x = &c[pl.todo[q]];
            if (!x->ok)
                continue;
            x->lr = x->S1 < x->S0 && x->S1 > 0 ? x->n_eff * log(x->S0 / x->S1)
                    : x->S1 <= 0 && x->S0 > 0 ? INFINITY : 0;
            x->thr = threshold(x->n_eff, K, alpha);
            if (x->lr > x->thr && x->lr - x->thr > bscore) {
                bscore = x->lr - x->thr;
                best = pl.todo[q];
            }
        }
        if (best < 0)
            break;
        c[best].accepted = 1;
        d->acc[d->nacc] = c[best].fx;
        d->accv[d->nacc++] = c[best].value;
        S0 = c[best].S1;
        /* next round: the best few of this one, on top of the accepted */
        int *order = vtm__alloc(sizeof(int) * (size_t)(pl.ntodo + 1));
        if (!order) {
            st = vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory");
            goto fail;
        }
        int no = 0;
        for (int q = 0; q < pl.ntodo; q++) {
            cand *x = &c[pl.todo[q]];
            int same = 0;
            for (int a = 0; a < d->nacc; a++)
                same |= x->fx.kind == d->acc[a].kind && !strcmp(x->fx.target, d->acc[a].target) &&
                        !strcmp(x->fx.via, d->acc[a].via);
            if (!same && x->ok)
                order[no++] = pl.todo[q];
        }
        /* by this round's score, best first */
        for (int i = 1; i < no; i++)
            for (int j = i; j > 0; j--) {
                cand *x = &c[order[j]], *y = &c[order[j - 1]];
                if (x->lr - x->thr > y->lr - y->thr) {
                    int t = order[j];
                    order[j] = order[j - 1];
                    order[j - 1] = t;
                }
            }
        pl.ntodo = no < REFIT_BEST ? no : REFIT_BEST;
        memcpy(pl.todo, order, sizeof(int) * (size_t)pl.ntodo);
        free(order);
    }
    d->rmse_after = sqrt(S0 / P.sumw);
    for (int i = 0; i < nw; i++)
        d->runs += wk[i].runs;
    qsort(c, (size_t)nc, sizeof *c, by_score);
    d->c = c;
    d->nc = nc;
    c = NULL;
    for (int i = 0; i < nw; i++)
        worker_close(&wk[i]);
    free(fx);
    free(w0);
    free(meas);
    free(P.ser);
    free(pl.todo);
    pthread_mutex_destroy(&pl.lock);
    *out = d;
    return VTM_OK;

fail:
    for (int i = 0; i < nw; i++)
        worker_close(&wk[i]);
    free(fx);
    free(c);
    free(w0);
    free(meas);
    free(P.ser);
    free(pl.todo);
    pthread_mutex_destroy(&pl.lock);
    vtm_diagnosis_free(d);
    return st;
}

void vtm_diagnosis_free(vtm_diagnosis *d)
{
    if (!d)
        return;
    free(d->model_path);
    free(d->c);
    free(d->acc);
    free(d->accv);
    free(d->sig);
    free(d->ac);
    free(d);
}

/* ---- results ------------------------------------------------------------------------------ */

double vtm_diagnosis_rmse_before(const vtm_diagnosis *d) { return d ? d->rmse_before : NAN; }
double vtm_diagnosis_rmse_after(const vtm_diagnosis *d) { return d ? d->rmse_after : NAN; }
int vtm_diagnosis_count(const vtm_diagnosis *d) { return d ? d->nc : 0; }
int vtm_diagnosis_accepted(const vtm_diagnosis *d) { return d ? d->nacc : 0; }
int vtm_diagnosis_samples(const vtm_diagnosis *d) { return d ? d->n : 0; }
int vtm_diagnosis_threads(const vtm_diagnosis *d) { return d ? d->threads : 0; }
long vtm_diagnosis_runs(const vtm_diagnosis *d) { return d ? d->runs : 0; }

vtm_status vtm_diagnosis_effect(const vtm_diagnosis *d, int i, vtm_diag_effect *out)
{
    if (!d || !out || i < 0 || i >= d->nc)
        return VTM_EINVAL;
    const cand *c = &d->c[i];
    memset(out, 0, sizeof *out);
    out->kind = vtm__fx_kind_name(c->fx.kind);
    out->target = c->fx.target;
    out->param = vtm__fx_param_name(c->fx.kind);
    out->param_unit = vtm__fx_param_unit(c->fx.kind);
    out->model_param = c->fx.param;
    out->signal = c->fx.kind == VTM__FX_HEAT_GAIN ? c->fx.via : NULL;
    out->ambient = c->fx.kind == VTM__FX_HEAT_LOSS ? c->fx.via : NULL;
    out->fitted = c->ok;
    out->why = c->ok ? NULL : c->why;
    out->value = c->ok ? c->value : NAN;
    out->stderr_value = c->ok ? c->stderr_ : NAN;
    out->rmse_before = c->ok ? c->rmse0 : NAN;
    out->rmse_after = c->ok ? c->rmse1 : NAN;
    out->evidence = c->ok ? c->lr : NAN;
    out->threshold = c->ok ? c->thr : NAN;
    out->n_eff = c->ok ? c->n_eff : NAN;
    out->accepted = c->accepted;
    out->round = c->round;
    out->runs = c->runs;
    out->sensitivities = c->ok && c->sens;
    return VTM_OK;
}

int vtm_diagnosis_signature_count(const vtm_diagnosis *d) { return d ? d->nsig : 0; }
const vtm_diag_signature *vtm_diagnosis_signature(const vtm_diagnosis *d, int i)
{
    return d && i >= 0 && i < d->nsig ? &d->sig[i] : NULL;
}
int vtm_diagnosis_autocorr_count(const vtm_diagnosis *d) { return d ? d->nac : 0; }
const vtm_diag_autocorr *vtm_diagnosis_autocorr(const vtm_diagnosis *d, int i)
{
    return d && i >= 0 && i < d->nac ? &d->ac[i] : NULL;
}
double vtm_diagnosis_white_band(const vtm_diagnosis *d) { return d ? d->band : NAN; }

/* Absolute path `to` as seen from absolute folder `from` ("../models/x.yaml"); NULL
 * when they share only the root (the absolute path reads better then). */
static char *relative_path(const char *to, const char *from)
{
    size_t common = 0, i = 0;
    for (; to[i] && from[i] && to[i] == from[i]; i++)
        if (to[i] == '/')
            common = i;
    if (!from[i] && to[i] == '/')
        common = i; /* `from` is a folder above `to` */
    if (common == 0)
        return NULL;
    int ups = 0;
    for (const char *p = from + common; *p; p++)
        ups += *p == '/';
    size_t len = strlen(to + common + 1) + 3 * (size_t)ups + 1;
    char *r = vtm__alloc(len);
    if (!r)
        return NULL;
    for (int k = 0; k < ups; k++)
        strcat(r, "../");
    strcat(r, to + common + 1);
    return r;
}

vtm_status vtm_diagnosis_write_model(const vtm_diagnosis *d, vtm_model *m, const char *path,
                                     const char *const *inputs, int ninputs)
{
    vtm__model_unbuild(m); /* run.c: the kept build goes first */
    if (!d || !m || !path)
        return VTM_EINVAL;
    /* the include: the model's path as seen from the output's folder */
    char *mabs = realpath(d->model_path, NULL);
    char *tmp = vtm__strdup(path);
    if (!mabs || !tmp) {
        free(mabs);
        free(tmp);
        return vtm__fail(m->ctx, VTM_EIO, NULL, "%s: cannot resolve the model's path", d->model_path);
    }
    char *slash = strrchr(tmp, '/');
    char *odir = slash ? (slash[1] = 0, realpath(tmp, NULL)) : realpath(".", NULL);
    char *inc = odir ? relative_path(mabs, odir) : NULL;
    if (!inc)
        inc = vtm__strdup(mabs);
    free(odir);
    free(tmp);
    char header[1024];
    snprintf(header, sizeof header,
             "# Written by `vtm diagnose --apply`: the model %s with the effect%s the data\n"
             "# support (fitted values in SI). Compare it: vtm compare %s EXPERIMENT...\n",
             d->model_path, d->nacc == 1 ? "" : "s", path);
    char name[256];
    snprintf(name, sizeof name, "%s_diagnosed", m->name ? m->name : "model");
    char *text = inc ? vtm__effects_text(m, inc, name, header, d->acc, d->accv, d->nacc) : NULL;
    free(mabs);
    free(inc);
    if (!text)
        return vtm_errcode(m->ctx) ? vtm_errcode(m->ctx) : VTM_ENOMEM;
    FILE *f = NULL;
    vtm_status st = vtm__open_output_file(m, path, "diagnosed model", "--apply", inputs, ninputs,
                                           &f);
    if (st) {
        free(text);
        return st;
    }
    size_t len = strlen(text);
    int bad = fwrite(text, 1, len, f) != len;
    bad |= fclose(f) != 0;
    free(text);
    if (bad)
        return vtm__fail(m->ctx, VTM_EIO, NULL, "%s: cannot write the diagnosed model", path);
    return VTM_OK;
}
