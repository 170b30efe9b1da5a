/*
 * study.h -- the study layer: experiments (experiment.c), one run of a model
 * against an experiment (run.c), comparison (compare.c), and whatever sits on
 * top of them (calibration, diagnosis: their sections follow at the end).
 *
 * The layer sits above the stages (read -> build -> solve -> output) and calls
 * down into them only; nothing in the stages includes this header.
 *
 * An experiment (EXPERIMENT.md) holds data rows t_i [s] with, per measured
 * variable, values y_i in SI (NaN: a missing sample, an empty cell), the
 * standard uncertainty sigma [SI, as a difference]; the drive columns (SI)
 * that replace a model input's data; the parameters set from the data at the
 * window start (linear interpolation between rows); and the window
 * [start, stop] [s] (default: first and last time of the data).
 */
#ifndef VTM_STUDY_H
#define VTM_STUDY_H

#include "internal.h"

/* ---- Experiments (experiment.c) -------------------------------------------- */

typedef struct vtm_experiment vtm__experiment; /* opaque outside experiment.c */

/* Read an experiment file (and its data CSV; data_override, when not NULL,
 * replaces data.file and is relative to the current directory). Errors are
 * VTM_EMODEL with "FILE:LINE:COLUMN: error: ..." (the experiment file, or the
 * CSV's line and field), VTM_EIO when a file cannot be read, VTM_ENOMEM.
 * On success *out owns the experiment (vtm__experiment_free). */
vtm_status vtm__experiment_load(vtm_ctx *ctx, const char *path, const char *data_override,
                                vtm__experiment **out);
/* Check the experiment against a model: every drive input and its columns,
 * every measured variable and initial parameter exists and each column's unit
 * fits (VTM_EMODEL at the name or the unit in the experiment file, reported in
 * the model's context). Builds the model once, and records the measured
 * variables' SI units (vtm__experiment_measured_si). vtm__run checks the same
 * by itself on every call (without the extra build) and only reads the
 * experiment: one experiment may serve runs of different models (each with
 * its own context) in different threads. */
vtm_status vtm__experiment_bind(vtm__experiment *e, vtm_model *m);
/* The two halves of that check. bind_inputs: drive and initial against the
 * model; input[i] receives drive i's model input index and, when in is not
 * NULL, in[i] a new input (the caller frees it) holding the experiment's data
 * in the model's column order with its interpolation. check_vars: the
 * measured variables against a built system; vars[k] (NULL: not wanted) the
 * index of measured variable k. */
vtm_status vtm__experiment_bind_inputs(const vtm__experiment *e, vtm_model *m, int *input,
                                       vtm__input **in);
vtm_status vtm__experiment_check_vars(const vtm__experiment *e, vtm_sim *s, int *vars);
void vtm__experiment_free(vtm__experiment *e);

const char *vtm__experiment_name(const vtm__experiment *e);
const char *vtm__experiment_path(const vtm__experiment *e);
const char *vtm__experiment_data_path(const vtm__experiment *e);
double vtm__experiment_start(const vtm__experiment *e);   /* window [s] */
double vtm__experiment_stop(const vtm__experiment *e);
/* The data rows inside the window: count and times [s] (ascending). */
int vtm__experiment_nrows(const vtm__experiment *e);
const double *vtm__experiment_times(const vtm__experiment *e);
/* The CSV line of row i (for messages). */
int vtm__experiment_row_line(const vtm__experiment *e, int i);
/* Measured variables: count; per variable its model name ("block.T"), its
 * values at the window's rows in SI (NaN: missing), sigma (SI difference),
 * the unit the experiment wrote for the column ("degC"; "" for a bare number)
 * and that unit's conversion to SI: si = written * a + b. */
int vtm__experiment_nmeasured(const vtm__experiment *e);
const char *vtm__experiment_measured_name(const vtm__experiment *e, int k);
const double *vtm__experiment_measured_values(const vtm__experiment *e, int k);
double vtm__experiment_measured_sigma(const vtm__experiment *e, int k);
const char *vtm__experiment_measured_unit(const vtm__experiment *e, int k, double *a, double *b);
/* The SI unit of measured variable k in the model bound last ("K"; "" before). */
const char *vtm__experiment_measured_si(const vtm__experiment *e, int k);
/* Samples of measured variable k that are missing (empty cells) in the window. */
int vtm__experiment_measured_missing(const vtm__experiment *e, int k);
/* mask: (experiment.c's header): the masked rows in the window, and whether
 * window row i is one. A masked row's measured values are NaN (missing, and
 * counted in vtm__experiment_measured_missing); its drive values are bridged. */
int vtm__experiment_masked_rows(const vtm__experiment *e);
int vtm__experiment_masked(const vtm__experiment *e, int i);

/* For run.c: the number of drive inputs, and the initial parameters: name
 * and value at the window start (0, or -1 when the column has no value
 * around it; *row: the row of the window start). */
int vtm__experiment_ndrive(const vtm__experiment *e);
int vtm__experiment_ninitial(const vtm__experiment *e);
const char *vtm__experiment_initial_name(const vtm__experiment *e, int i);
int vtm__experiment_initial_value(const vtm__experiment *e, int i, double *v, int *row);
/* steady: true? (*settle: the longest run to a steady state [s]). A steady
 * experiment's rows are operating points: its "times" are the points'
 * numbers 1..n, and vtm__run solves each point requested to steady state. */
int vtm__experiment_steady(const vtm__experiment *e, double *settle);
/* Initial parameter i's column at data row `row` (SI; NaN: empty). */
double vtm__experiment_initial_at(const vtm__experiment *e, int i, int row);

/* ---- Running a model (run.c) ------------------------------------------------ */

/* The one layer compare, calibrate and diagnose use: run MODEL with the
 * experiment's drive inputs, initial values and window, plus parameter values
 * by name, and return the named variables at the given times (interpolated
 * from IDAS's dense output; the integrator does not stop at each sample).
 *
 * The model is changed for the run only: its inputs, parameter overrides and
 * start/stop are as before when vtm__run returns, whatever happened. The
 * system is built from the in-memory model on every call (no file is read).
 * With exp NULL the model's own inputs and simulation.start/stop are used.
 * Tolerances are always the model's.
 *
 * values[v * ntimes + k] is variable v at times[k] (SI); NaN where the run did
 * not reach (after a solver failure, whose status is returned with the
 * context's message naming the time and component). times must ascend and
 * lie in [start, stop]. nsens > 0: also dvalues[(p * nvars + v) * ntimes + k]
 * = d values / d pvalues[p] for p < nsens (IDAS forward sensitivities,
 * sens.c: VTM_EINVAL naming the parameter when one has no exact dF/dp, and
 * callers fall back to finite differences of whole runs). For a steady
 * experiment, the sensitivities at each point's steady state. */
typedef struct vtm__runreq {
    const vtm__experiment *exp;          /* NULL: the model's own inputs and simulation */
    int nparams;
    const char *const *pnames;           /* "comp.param", SI values, on top of exp */
    const double *pvalues;
    int nsens;                           /* sensitivities for params[0..nsens-1] */
    int nvars;
    const char *const *vars;             /* "comp.var" */
    int ntimes;
    const double *times;                 /* ascending, inside the window [s] */
    double *values;                      /* [nvars][ntimes] */
    double *dvalues;                     /* [nsens][nvars][ntimes] or NULL */
} vtm__runreq;

vtm_status vtm__run(vtm_model *m, vtm__runreq *rq, vtm_stats *stats);

/* ---- Comparison (compare.c) --------------------------------------------------- */

/* Statistics (vtm_compare_stats, vtm.h) of sim - meas over n samples (NaN in
 * meas: missing, counted); a, b: the written unit (si = written * a + b) for
 * pct_of_mean. Accumulate with _add, finish with _end. */
typedef struct vtm__acc {
    long n, missing;
    double s1, s2, smax, smeas;
} vtm__acc;
void vtm__acc_add(vtm__acc *acc, const double *sim, const double *meas, int n, double a, double b);
void vtm__acc_end(const vtm__acc *acc, double a, vtm_compare_stats *out);


/* ---- Calibration (calibrate.c) -------------------------------------------------
 * Weighted nonlinear least squares over all experiments at once (lsq.c on GSL):
 *     minimise  sum_e sum_k sum_i ((sim_eki - meas_eki) / sigma_ek)^2
 * over the named parameters, from the model's values, within bounds (the
 * parameter's domain, narrowed by the caller's lo/hi). Rows with a missing
 * measured sample are skipped. Gradients: IDAS forward sensitivities through
 * vtm__run's nsens/dvalues for the parameters that have them, else central
 * finite differences of whole runs (relative step cbrt(rtol) in [1e-6, 1e-2]).
 * The weighted-pooled rmse of a set of rows is sqrt(sum r^2/sigma^2 / sum 1/sigma^2)
 * [SI] (EXPERIMENT.md's rmse_before/after). The model is left as it was. */

#include "lsq.h"

typedef enum {
    VTM__GRAD_AUTO = 0,        /* sensitivities where the parameter has them, else FD */
    VTM__GRAD_FD,              /* finite differences of whole runs for every parameter */
    VTM__GRAD_SENS             /* sensitivities for every parameter (error if one has none) */
} vtm__gradient;

typedef struct vtm__calopts {
    const double *lo, *hi;     /* [np] bounds in SI, NaN (or NULL): the parameter's domain */
    const char *const *bounds; /* [np] or NULL: bounds as text "LO..HI [UNIT]" (see
                                  vtm__calib_bounds), NULL entries: none */
    vtm__experiment *const *holdout; /* experiments not fitted: rmse before/after only */
    int nholdout;
    vtm__gradient gradient;
    int max_iter;              /* 0: 100 */
    double fd_step;            /* relative finite-difference step; 0: cbrt(rtol) */
    /* after each accepted step (may be NULL): iteration, parameters, weighted-pooled
     * rmse of the fitted rows; non-zero stops the fit (VTM_EINTERRUPTED) */
    int (*progress)(void *user, int iter, const double *p, double rmse);
    void *progress_user;
} vtm__calopts;

/* One measured variable of one experiment, after the fit. */
typedef struct vtm__calseries {
    const char *name;          /* "block.T" (borrowed from the experiment) */
    const char *unit;          /* its SI unit ("K") */
    int n;                     /* rows in the window */
    const double *t;           /* [n] times [s] (borrowed) */
    const double *meas;        /* [n] measured, SI, NaN: missing (borrowed) */
    double sigma;              /* SI */
    long count;                /* rows with a measured value */
    double *sim0;              /* [n] simulated with the start values */
    double *sim;               /* [n] simulated with the fitted values */
    double *r;                 /* [n] sim - meas [SI], NaN where missing */
    double *w;                 /* [n] (sim - meas) / sigma [1], NaN where missing */
    double rmse_before, rmse_after; /* [SI] */
} vtm__calseries;

typedef struct vtm__calexp {
    const vtm__experiment *exp;
    const char *name;          /* borrowed */
    int holdout;               /* 1: not fitted */
    long count;                /* rows with measured values, all variables */
    double rmse_before, rmse_after; /* weighted-pooled over its variables [SI] */
    vtm__calseries *series;
    int nseries;
} vtm__calexp;

typedef struct vtm__calresult {
    int np;
    char **names;              /* [np] "comp.param" */
    char (*unit)[64];          /* [np] SI unit of the values ("W/K"; "1") */
    double *start, *value;     /* [np] SI */
    double *lo, *hi;           /* [np] the bounds used (-inf/+inf: none) */
    int *sens;                 /* [np] 1: gradient from sensitivities, 0: finite differences */
    const char *gradient;      /* "sensitivity", "finite_difference" or "mixed" */
    double fd_step;            /* the relative step used */
    long m;                    /* residuals fitted */
    int nruns;                 /* whole runs of the model (all experiments) */
    double rmse_before, rmse_after; /* weighted-pooled over the fitted rows [SI] */
    vtm__lsq_result lsq;       /* stderr (s2 (J^T J)^-1), corr, weak combinations,
                                  iterations, convergence, r and J at the fit */
    vtm__calexp *exps;         /* [nexp]: the fitted experiments, then the holdouts */
    int nexp;
} vtm__calresult;

/* Fit params [np] ("comp.param", constant QUANTITY or SIGNAL parameters) of m to the
 * experiments [nexp] (o may be NULL). Errors: VTM_ENOTFOUND (no such component or
 * parameter, with the nearest name), VTM_EINVAL (not a constant number, twice, a start
 * outside the bounds, fewer samples than parameters, no sensitivities with
 * VTM__GRAD_SENS), VTM_EMODEL (an experiment does not fit the model), VTM_ESOLVER (the
 * model cannot be solved at the start values), VTM_EINTERRUPTED, VTM_ENOMEM; the
 * context says why. A fit that does not converge is VTM_OK with res->lsq.converged = 0.
 * res is filled whenever the fit ran; free it with vtm__calresult_free (always). */
vtm_status vtm__calibrate(vtm_model *m, vtm__experiment *const *exps, int nexp,
                          const char *const *params, int np, const vtm__calopts *o,
                          vtm__calresult *res);
void vtm__calresult_free(vtm__calresult *res);

/* Resolve "comp.param" to a constant numeric parameter of m: component, parameter
 * index, its value (SI) and unit. VTM_ENOTFOUND / VTM_EINVAL with a did-you-mean. */
vtm_status vtm__calib_param(vtm_model *m, const char *name, int *comp, int *param,
                            double *value, char unit[64]);

/* Parse "LO..HI [UNIT]" for parameter `name` (unit: its SI unit, "*": any): either
 * side may be empty (no bound: -inf / +inf); each side may carry its own unit, and a
 * unit written only after HI applies to a bare LO too ("10..100 W/K"). 0, or -1 with
 * the reason in msg. */
int vtm__calib_bounds(vtm_ctx *ctx, const char *text, const char *unit, double *lo, double *hi,
                      char *msg, size_t msz);

/* Write a model file that includes m's file (by a path relative to `path`'s folder) and
 * sets the fitted values (and m's other overrides, e.g. from --set) with their units:
 * `vtm run path` then reproduces the fitted model. Refuses (VTM_EMODEL) a path that is
 * one of m's inputs or of the extra files (experiments, data). */
vtm_status vtm__calib_write(vtm_model *m, const vtm__calresult *res, const char *path,
                            const char *const *extra, int nextra);

/* ---- Diagnosis (diagnose.c, effects.c) ----------------------------------------
 * vtm_diagnose (vtm.h): the effect kinds as model text are in effects.h; the
 * statistics of acceptance, exposed for the tests: */

/* The chi-square quantile with k degrees of freedom at probability 1 - a (k = 1
 * through the normal quantile, to 1e-9; k > 1 Wilson-Hilferty). */
double vtm__chi2_upper(int k, double a);
/* The effective sample size of one residual series x [n] (NaN: missing): the
 * smaller of the AR(1) estimate n (1 - rho_1)/(1 + rho_1) and Bartlett's
 * n / (1 + 2 sum_k (1 - k/(K+1)) rho_k), no mean removed. */
double vtm__neff_series(const double *x, int n);

#endif /* VTM_STUDY_H */
