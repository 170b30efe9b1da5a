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

#endif /* VTM_STUDY_H */
