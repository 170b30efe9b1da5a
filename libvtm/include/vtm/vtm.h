/*
 * vtm.h -- embedding libvtm, the vehicle thermal management simulator.
 *
 * A program embeds libvtm through this header and nothing else:
 *
 *     vtm_ctx *ctx = vtm_ctx_new();
 *     vtm_model *model = NULL;
 *     if (vtm_model_load_file(ctx, "loop.yaml", &model) != VTM_OK)
 *         fprintf(stderr, "%s\n", vtm_errmsg(ctx));
 *     vtm_model_set_param(model, "pump.speed", 250.0);      // SI: rad/s
 *     vtm_sim *sim = NULL;
 *     vtm_sim_new(model, &sim);
 *     vtm_sim_run(sim, 600.0);                              // to t = 600 s
 *     int i = vtm_sim_var_index(sim, "jacket.T");
 *     double T = vtm_sim_var_value(sim, i);                 // K
 *     vtm_sim_free(sim); vtm_model_free(model); vtm_ctx_free(ctx);
 *
 * Lifetimes: a context owns the plugins and the last error; models and
 * simulations must be freed before their context. A simulation holds its own
 * copy of the model's parameter values: changing a parameter on the model
 * affects simulations created after the change. Every _free accepts NULL.
 * Strings returned by the library are borrowed: valid until the next call on
 * the same context (errors) or until the owning object is freed (names).
 *
 * All values are SI (K, Pa, kg/s, W, J, s). Functions return a vtm_status;
 * on failure the context holds a message and, for model errors, the file,
 * line and column the error points at.
 */
#ifndef VTM_H
#define VTM_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(VTM_BUILDING)
#define VTM_API __attribute__((visibility("default")))
#else
#define VTM_API
#endif

#define VTM_VERSION_MAJOR 0
#define VTM_VERSION_MINOR 1
#define VTM_VERSION_PATCH 0

/* Status codes: one table gives the enum, the names and the messages. */
#define VTM_STATUS_MAP(X)                                               \
    X(OK, 0, "success")                                                 \
    X(EMODEL, 1, "the model cannot be built")                           \
    X(ESOLVER, 2, "the solver failed")                                  \
    X(EIO, 3, "a file could not be read or written")                    \
    X(ENOMEM, 4, "out of memory")                                       \
    X(EINVAL, 5, "invalid argument")                                    \
    X(ENOTFOUND, 6, "no such name")                                     \
    X(EPLUGIN, 7, "a plugin could not be loaded")                       \
    X(EINTERRUPTED, 8, "interrupted")                                   \
    X(EINTERNAL, 9, "internal error")

typedef enum vtm_status {
#define VTM__STATUS_ENUM(name, code, msg) VTM_##name = code,
    VTM_STATUS_MAP(VTM__STATUS_ENUM)
#undef VTM__STATUS_ENUM
} vtm_status;

/* The status's name ("VTM_EMODEL") and its generic message. */
VTM_API const char *vtm_status_name(vtm_status s);
VTM_API const char *vtm_status_message(vtm_status s);
/* "0.1.0" */
VTM_API const char *vtm_version(void);

/* ---- Context ---------------------------------------------------------------- */

typedef struct vtm_ctx vtm_ctx;
typedef struct vtm_model vtm_model;
typedef struct vtm_sim vtm_sim;

/* A new context with the built-in component types; NULL when out of memory. */
VTM_API vtm_ctx *vtm_ctx_new(void);
VTM_API void vtm_ctx_free(vtm_ctx *ctx);

/* The last error on this context: message (never NULL, "" when none), its
 * status, and where in a model file it points (file NULL and line 0 when it
 * points nowhere). The message already starts with "FILE:LINE:COLUMN: error: "
 * when it has a place. */
VTM_API const char *vtm_errmsg(const vtm_ctx *ctx);
VTM_API vtm_status vtm_errcode(const vtm_ctx *ctx);
VTM_API void vtm_errpos(const vtm_ctx *ctx, const char **file, int *line, int *column);

/* Load a plugin by path, or by name (NAME or NAME.so) searched in the
 * model's folder (when loading from a model), VTM_PLUGIN_PATH
 * (':'-separated), the installed plugin folder, and beside the running
 * program (../plugins, ../lib/vtm/plugins). */
VTM_API vtm_status vtm_plugin_load(vtm_ctx *ctx, const char *name_or_path);

/* Number of registered component types and their names. */
VTM_API int vtm_type_count(const vtm_ctx *ctx);
VTM_API const char *vtm_type_name(const vtm_ctx *ctx, int i);

/* Describe component types (all when n == 0, else the named ones): their
 * parameters with units and defaults, variables and equations, as text or
 * as Markdown (the generated docs). */
VTM_API vtm_status vtm_types_write(vtm_ctx *ctx, FILE *f, int markdown, const char *const *names,
                                   int n);

/* ---- Models --------------------------------------------------------------- */

/* Read and check a model file (and its includes, tables and inputs).
 * On success *out owns the model. Checking builds the model; the model keeps
 * that build for the next vtm_model_run, which then does not build again,
 * until a call that may change the model (any function here taking a
 * vtm_model * but the getters, vtm_model_set_timing, vtm_model_run and
 * vtm_model_free; and vtm_sim_set_input) frees it. A model loaded and never
 * run so holds one build: on bench/ring_model.py's ring of 10000 volumes about
 * 150 MB (heap in use, mallinfo2) besides the model's own 30 MB. */
VTM_API vtm_status vtm_model_load_file(vtm_ctx *ctx, const char *path, vtm_model **out);
/* The same from text; `name` is used in error messages, relative paths are
 * taken from `base_dir` (NULL: the current directory). */
VTM_API vtm_status vtm_model_load_string(vtm_ctx *ctx, const char *text, const char *name,
                                         const char *base_dir, vtm_model **out);
VTM_API void vtm_model_free(vtm_model *model);

/* A numeric parameter by name, "component.parameter" ("pump.speed",
 * "radiator.hot.c2"), in SI. Setting works on constant quantities; the next
 * vtm_sim_new uses the new value without reading the file again. The same
 * names reach the run's settings when no component is called "simulation" or
 * "outputs": simulation.start, .stop, .rtol, .atol, .max_step (0: no limit)
 * and outputs.traces.max_rows (see vtm_model_check). */
VTM_API vtm_status vtm_model_set_param(vtm_model *model, const char *name, double value);
VTM_API vtm_status vtm_model_get_param(vtm_model *model, const char *name, double *value);

/* The same with a value as a model would write it: "250 rpm", "1.5 bar", or
 * a plain SI number. */
VTM_API vtm_status vtm_model_set_param_text(vtm_model *model, const char *name,
                                            const char *value);

/* The SI unit of a named parameter or setting ("K", "m^3/s", "1"; "*" when
 * the unit follows the value), or NULL (and the context says why). */
VTM_API const char *vtm_model_param_unit(vtm_model *model, const char *name);

/* Build the model again with its current parameter values and settings, as a
 * run would, without solving: VTM_EMODEL when a value set since loading makes
 * it invalid, or when its traces would write more rows than their limit
 * (outputs.traces.max_rows, default 10 million). Loading checks the rest. The
 * build is kept for the next vtm_model_run, as loading's is; while the model
 * holds one (nothing changed it since), that build is the check, and only the
 * rows are counted. */
VTM_API vtm_status vtm_model_check(vtm_model *model);

/* What the build's structural reduction does to the model (vtm check -v):
 * "reduced: K flow unknowns aliased to C (D mass equations dropped); N -> R
 * unknowns" and its classes, written to f. Series flows share one unknown
 * unless the model says `simulation: {reduce: false}` or the environment
 * VTM_REDUCE=0. */
VTM_API vtm_status vtm_model_write_reduction(vtm_model *model, FILE *f);

/* Model start and stop times from its `simulation` section [s]. */
VTM_API double vtm_model_start(const vtm_model *model);
VTM_API double vtm_model_stop(const vtm_model *model);
/* 1 if the stop time was written (simulation.stop in a file, or set), 0 if
 * it is the default of 1 s. */
VTM_API int vtm_model_stop_given(const vtm_model *model);
/* Where the last vtm_model_run stopped [s]: its stop time when it succeeded. */
VTM_API double vtm_model_reached(const vtm_model *model);

/* ---- Simulations ------------------------------------------------------------ */

/* Build the equations of a model and set consistent initial conditions. */
VTM_API vtm_status vtm_sim_new(vtm_model *model, vtm_sim **out);
VTM_API void vtm_sim_free(vtm_sim *sim);

/* Advance to time t (s); output callbacks fire at every output instant on
 * the way. Returns VTM_ESOLVER when the integrator fails (the message names
 * the time and the component) and VTM_EINTERRUPTED when vtm_sim_interrupt
 * was called; the state is then the last one reached. */
VTM_API vtm_status vtm_sim_run(vtm_sim *sim, double t);
/* One internal integrator step (at most to t_max). With the fixed-step
 * solver (simulation: {solver: fixed, step: H}) one call is one step of H
 * to the next grid instant start + k H, provided it is at or before t_max
 * (else nothing happens); it allocates nothing and costs at most
 * 2 * simulation.newton residuals, one Jacobian and one KLU refactorization
 * (two in the step after a mode change: the new mode's, and one at the
 * iterate if Newton needs it), and in a step Newton has not converged one
 * residual and solve more (the divergence guard's measure of its last
 * iterate; such a step is accepted at its best iterate where Newton
 * diverged or left a component's domain: stats.guarded).
 * A real-time loop sets its inputs between calls with vtm_sim_set_input
 * (read from the next step on):
 *     for (;;) { vtm_sim_set_input(sim, "drive.speed", v_now);
 *                if (vtm_sim_step(sim, vtm_sim_time(sim) + H)) break; } */
VTM_API vtm_status vtm_sim_step(vtm_sim *sim, double t_max);
/* Hold an input column ("input.column", or the column's name alone: a
 * column of the model's `inputs`) at value (SI) from now on, instead of its
 * data; NAN returns to the data. The hold is the model's: it lasts past this
 * simulation until set to NAN. The first hold on an input allocates. */
VTM_API vtm_status vtm_sim_set_input(vtm_sim *sim, const char *name, double value);
/* The fixed-step solver's per-step timing: a histogram of the wall time per
 * step (CLOCK_MONOTONIC, outputs not included), the mean, the worst step and
 * its time, the Newton counts and, when the model's timing was switched on
 * (vtm_model_set_timing) before the run, the ten components whose residual +
 * Jacobian cost most, timed one by one on one step in 1024. */
VTM_API void vtm_sim_timing_report(vtm_sim *sim, FILE *out);
/* vtm_model_run prints to out (NULL: off) at its end the model's build time
 * (the kept build's, or its own's), its phases' (outputs opened, consistent
 * start, solve) and vtm_sim_timing_report. */
VTM_API void vtm_model_set_timing(vtm_model *model, FILE *out);
/* Ask a running vtm_sim_run to stop soon (async-signal-safe). */
VTM_API void vtm_sim_interrupt(vtm_sim *sim);
VTM_API double vtm_sim_time(const vtm_sim *sim);

/* Variables: every variable of every component ("jacket.T"). */
VTM_API int vtm_sim_var_count(const vtm_sim *sim);
/* Index of a variable, or -1 (and the context's message says why). */
VTM_API int vtm_sim_var_index(vtm_sim *sim, const char *name);
VTM_API const char *vtm_sim_var_name(const vtm_sim *sim, int i);
VTM_API const char *vtm_sim_var_unit(const vtm_sim *sim, int i);
/* Value at the current time (SI). */
VTM_API double vtm_sim_var_value(vtm_sim *sim, int i);

/* Output: called at every multiple of `interval` from the start time, with the
 * values of `vars` (indices) interpolated from the integrator's dense output.
 * Return non-zero from the callback to stop the run (VTM_EINTERRUPTED). */
typedef int (*vtm_output_fn)(void *user, double t, const double *values, int n);
VTM_API vtm_status vtm_sim_set_output(vtm_sim *sim, double interval, const int *vars, int n,
                                      vtm_output_fn fn, void *user);

/* Solver counters so far. */
/* With the fixed-step solver (simulation.solver: fixed) jacobians counts
 * the refactorizations of the frozen Newton matrix, nonlinear_iterations the
 * Newton iterations, unconverged the steps accepted although Newton had not
 * converged within simulation.newton iterations (twice that with the one
 * refactorization a step may make); fixed_step is its step [s] (0: the
 * adaptive solver); guarded the steps whose Newton diverged or left a
 * component's domain and went back to its best iterate (to go on from it
 * with renewed factors, or to accept it: docs/fixed_step.md).
 * error_test_failures counts the step attempts the states' error test
 * rejected; quad_error_test_failures those whose states passed it but whose
 * energy accounts (IDAS quadratures, in the error test: docs/guide.md) did
 * not (0 with the fixed-step solver): the two are apart, and both make IDAS
 * retry the step with a smaller h. (quad_error_test_failures is the last
 * field: a program built against an older vtm.h gets the fields before it.) */
typedef struct vtm_stats {
    long steps, residuals, jacobians, nonlinear_iterations, error_test_failures,
        events, restarts;
    long unconverged;
    double fixed_step;
    long guarded;
    long quad_error_test_failures;
} vtm_stats;
VTM_API void vtm_sim_stats(const vtm_sim *sim, vtm_stats *out);

/* Energy balance so far: rows (component, kind, energy [J]); the last row is
 * ("balance", "residual", ...). Kinds: heat_in, heat_out, work_in, fuel,
 * advected_out, stored, transfer, work_out. */
VTM_API int vtm_sim_energy_count(vtm_sim *sim);
VTM_API void vtm_sim_energy_row(vtm_sim *sim, int i, const char **component,
                                const char **kind, double *joules);

/* Ask the vtm_model_run in progress to stop at its next output or step
 * (async-signal-safe: call it from a SIGINT handler). Called while no run is
 * in progress, it stops the next vtm_model_run before that opens its files. */
VTM_API void vtm_interrupt(void);

/* Run a model as `vtm run` does, writing the traces and energy CSVs of its
 * `outputs` section (out/energy override the file names; NULL keeps them).
 * progress: 1 shows progress on stderr. Returns the run's status; on a
 * solver failure the rows already computed are written and the energy file
 * is marked partial. Before solving it refuses (VTM_EMODEL) an output file
 * that is one of the run's inputs (model, include, table, input CSV, plugin;
 * compared by identity, so links are caught) or one file for both outputs,
 * and refuses traces over their row limit; then it truncates both files and
 * marks the energy file "# partial" until the end. VTM_EIO: an output could
 * not be opened or written (disk full, file size limit), reported at the row
 * that failed, which ends the run. energy_largest: the largest heat or work
 * term (heat_in, heat_out, work_in, work_out, fuel, stored) to judge the residual by.
 * It takes the build loading or vtm_model_check kept (once: the next run builds
 * its own) and builds the model itself when there is none; *wall_seconds is
 * the wall time of the call, so a kept build's time is not in it. */
VTM_API vtm_status vtm_model_run(vtm_model *model, const char *out, const char *energy,
                                 int progress, vtm_stats *stats, double *wall_seconds,
                                 double *energy_residual, double *energy_largest);

/* Fuel burnt in the last vtm_model_run (what `vtm run` prints after its
 * summary): one entry per component with a `fuel` energy account (an engine),
 * in the order of the energy CSV. *component is borrowed until the next run
 * or vtm_model_free; *joules the fuel energy [J] (the energy CSV's row); *kg
 * the fuel mass [kg] from the component's `fuel_used` variable, NaN when it
 * has none. Count 0 before a run; an index out of range gives NULL and NaN. */
VTM_API int vtm_model_fuel_count(const vtm_model *model);
VTM_API void vtm_model_fuel(const vtm_model *model, int i, const char **component,
                            double *joules, double *kg);

/* For plugin authors (`vtm check --jacobian`): compare every component's
 * analytic Jacobian with central finite differences of its residual terms,
 * at the initial values, at the consistent start, and at that state and a
 * perturbed one with every flow forward and then reversed. An entry agrees
 * when |analytic - fd| <= rtol (max(|analytic|, |fd|) + 5e-3 S) + 1e-12, S the
 * largest analytic entry of its equation's row. Writes a report to `report`
 * (NULL: none) naming the worst entries of each component that disagrees;
 * *mismatches receives the number of entries that disagree. Returns VTM_OK
 * when the check ran (whatever it found). */
VTM_API vtm_status vtm_model_check_jacobian(vtm_model *model, double rtol, FILE *report,
                                            int *mismatches);


/* ---- Experiments and comparison ---------------------------------------------
 * An experiment file (vtm-experiment: 1) says what was measured, which data
 * drive the model's inputs, which parameters start from the data, and the
 * time window (see docs/guide.md and EXPERIMENT.md). */
typedef struct vtm_experiment vtm_experiment;
typedef struct vtm_compare_result vtm_compare_result;

/* Read an experiment file and its data CSV; data_override (NULL: none)
 * replaces data.file, relative to the current directory. Errors: VTM_EMODEL
 * with "FILE:LINE:COLUMN: error: ..." (the experiment file, or the CSV's line
 * and field), VTM_EIO, VTM_ENOMEM. On success *out owns the experiment. An
 * experiment may be used with several models; it must be freed before its
 * context. */
VTM_API vtm_status vtm_experiment_load_file(vtm_ctx *ctx, const char *path,
                                            const char *data_override, vtm_experiment **out);
VTM_API void vtm_experiment_free(vtm_experiment *exp);
/* Its name (name:, or the file's stem) and the data file read. */
VTM_API const char *vtm_experiment_name(const vtm_experiment *exp);
VTM_API const char *vtm_experiment_data_file(const vtm_experiment *exp);

/* Residual statistics of one measured variable over n samples (missing ones,
 * empty cells, skipped and counted in n_missing), r = simulated - measured:
 * rmse = sqrt(mean r^2), max_abs = max |r|, mean = mean r, all SI (a
 * temperature difference in K); pct_of_mean = 100 mean(r) / mean(measured)
 * with both in the unit the experiment wrote for the column (degC). NaN when
 * n is 0. */
typedef struct vtm_compare_stats {
    long n, n_missing;
    double rmse, max_abs, mean, pct_of_mean;
} vtm_compare_stats;

/* Run the model once per experiment (its drive inputs, initial values and
 * window; the model's tolerances) and compare every measured variable at the
 * data's rows. The model is left as it was. VTM_EMODEL when an experiment
 * does not fit the model (a name it lacks, a unit that does not fit: the
 * message points into the experiment file); VTM_ESOLVER when a run fails
 * (the message names the experiment, time and component). On success *out
 * owns the result. */
VTM_API vtm_status vtm_compare(vtm_model *model, vtm_experiment *const *exps, int n,
                               vtm_compare_result **out);
VTM_API void vtm_compare_free(vtm_compare_result *res);
/* Experiments compared and their names. */
VTM_API int vtm_compare_experiment_count(const vtm_compare_result *res);
VTM_API const char *vtm_compare_experiment_name(const vtm_compare_result *res, int e);
/* 1 when experiment e is steady (steady: true): its series' "times" are the
 * operating points' numbers 1..n. */
VTM_API int vtm_compare_experiment_steady(const vtm_compare_result *res, int e);
/* The measured variables of experiment e, or (e = -1) of all experiments
 * pooled (by name, in order of first appearance): count, name ("block.T"),
 * SI unit of the residuals ("K"), the unit the data were written in ("degC",
 * "" for bare numbers), and the statistics. */
VTM_API int vtm_compare_var_count(const vtm_compare_result *res, int e);
VTM_API const char *vtm_compare_var_name(const vtm_compare_result *res, int e, int v);
VTM_API const char *vtm_compare_var_unit(const vtm_compare_result *res, int e, int v);
VTM_API const char *vtm_compare_var_data_unit(const vtm_compare_result *res, int e, int v);
/* The data unit's conversion: si = written * a + b (degC: a = 1, b = 273.15). */
VTM_API vtm_status vtm_compare_var_data_conversion(const vtm_compare_result *res, int e, int v,
                                                   double *a, double *b);
VTM_API vtm_status vtm_compare_stats_of(const vtm_compare_result *res, int e, int v,
                                        vtm_compare_stats *out);
/* Of the n_missing samples, those the experiment's mask: took out (a logging
 * freeze, an excluded interval) rather than empty cells; -1 for a bad index. */
VTM_API long vtm_compare_var_masked(const vtm_compare_result *res, int e, int v);
/* The series of variable v of experiment e (e >= 0): the number of data rows
 * in the window, and (each may be NULL) their times [s], simulated and
 * measured values (SI; measured NaN where missing). Borrowed from res. */
VTM_API int vtm_compare_series(const vtm_compare_result *res, int e, int v, const double **time,
                               const double **simulated, const double **measured);
/* Write the series as CSV: columns experiment, "time [s]", and per variable
 * "NAME simulated [U]", "NAME measured [U]" (U: the data's unit) and
 * "NAME residual [SI]"; a missing sample leaves its cells empty. Refuses
 * (VTM_EMODEL) a path that is one of the model's inputs or of the ninputs
 * files given (the experiment files and data, compared by identity). */
/* Would writing `path` destroy an input? VTM_EMODEL when it is one of the
 * model's files, a plugin, or one of the ninputs files given (by identity);
 * VTM_OK otherwise (also when it does not exist). Nothing is opened. option
 * names the output in the message ("--plot"; NULL: "output"). */
VTM_API vtm_status vtm_output_check(vtm_model *model, const char *path, const char *option,
                                    const char *const *inputs, int ninputs);
VTM_API vtm_status vtm_compare_write_csv(vtm_model *model, const vtm_compare_result *res,
                                         const char *path, const char *const *inputs,
                                         int ninputs);
/* ---- Calibration --------------------------------------------------------------
 * Weighted nonlinear least squares over all experiments at once: the named
 * parameters (start: the model's values) minimise
 *     sum over experiments, measured variables and data rows of
 *     ((simulated - measured) / sigma)^2
 * within bounds (each parameter's domain, narrowed by the options), with GSL's
 * trust region. Standard errors are sqrt(s2 (J^T J)^-1), s2 = cost / (rows -
 * free parameters); with the true sigmas, sqrt((J^T J)^-1) alone (std_error_sigma)
 * is the standard error and s2 ~ 1 says the model fits within the noise. */
typedef struct vtm_calibrate_result vtm_calibrate_result;

typedef enum {
    VTM_GRADIENT_AUTO = 0,  /* IDAS sensitivities where a parameter has them, else FD */
    VTM_GRADIENT_FD,        /* central finite differences of whole runs */
    VTM_GRADIENT_SENS       /* sensitivities for every parameter, else VTM_EINVAL */
} vtm_gradient;

typedef struct vtm_calibrate_options {
    const double *lower, *upper;     /* [nparams] bounds (SI); NULL or NaN entries: the
                                        parameter's domain only */
    const char *const *bounds;       /* [nparams] bounds as text, "LO..HI UNIT" ("10..100
                                        W/K", "0.2..", "..5 kW", "10 degC..30 degC"; a
                                        unit after HI also applies to a bare LO); NULL or
                                        NULL entries: none. Narrowed with lower/upper. */
    vtm_experiment *const *holdout;  /* experiments not fitted, only compared */
    int nholdout;
    vtm_gradient gradient;
    int max_iterations;              /* 0: 100 */
    double fd_step;                  /* relative finite-difference step; 0: cbrt(rtol) */
    /* called after each accepted step (NULL: none); non-zero stops the fit */
    int (*progress)(void *user, int iteration, const double *values, double rmse);
    void *progress_user;
} vtm_calibrate_options;

/* Fit `params` ("comp.param", constant numeric parameters) of the model to the
 * experiments; opts may be NULL. The model is left as it was (vtm_calibrate_apply
 * sets the fitted values). Errors: VTM_ENOTFOUND (no such parameter; the message
 * suggests the nearest name), VTM_EINVAL (not a constant number, named twice, start
 * outside the bounds, fewer samples than parameters), VTM_EMODEL (an experiment does
 * not fit the model), VTM_ESOLVER (no solution at the start values),
 * VTM_EINTERRUPTED (vtm_interrupt), VTM_ENOMEM. A fit that did not converge is
 * VTM_OK: see vtm_calibrate_summary.converged. On success *out owns the result. */
VTM_API vtm_status vtm_calibrate(vtm_model *model, vtm_experiment *const *exps, int nexp,
                                 const char *const *params, int nparams,
                                 const vtm_calibrate_options *opts, vtm_calibrate_result **out);
VTM_API void vtm_calibrate_free(vtm_calibrate_result *res);

typedef struct vtm_calibrate_summary {
    double rmse_before, rmse_after;  /* weighted-pooled rmse of the fitted rows [SI]:
                                        sqrt(sum (r/sigma)^2 / sum 1/sigma^2) */
    double cost_before, cost_after;  /* sum ((sim - meas) / sigma)^2 */
    double s2;                       /* cost_after / (n_residuals - free parameters) */
    double condition;                /* of the Jacobian with unit columns (inf: singular) */
    long n_residuals;
    int iterations, runs, converged;
    const char *reason;              /* "small step", "small gradient", "zero residual",
                                        "no progress", "iteration limit", ... */
    const char *gradient;            /* "sensitivity", "finite_difference", "mixed" */
    double fd_step;                  /* relative finite-difference step used */
} vtm_calibrate_summary;
VTM_API void vtm_calibrate_summary_of(const vtm_calibrate_result *res, vtm_calibrate_summary *out);

typedef struct vtm_calibrate_param {
    const char *name, *unit;         /* "skin.G", its SI unit "W/K" */
    double start, value;             /* SI */
    double std_error;                /* sqrt(s2 C_ii); NaN at an active bound, inf when
                                        the data do not determine it */
    double std_error_sigma;          /* sqrt(C_ii): the standard error if the sigmas are true */
    double lower, upper;             /* the bounds used (-inf, inf: none) */
    int at_bound;                    /* -1 on its lower bound, +1 upper, 0 inside */
    int identifiable;                /* 0: in a combination the data cannot separate */
    int sensitivity;                 /* 1: gradient from sensitivities, 0: finite differences */
} vtm_calibrate_param;
VTM_API int vtm_calibrate_param_count(const vtm_calibrate_result *res);
VTM_API vtm_status vtm_calibrate_param_of(const vtm_calibrate_result *res, int i,
                                          vtm_calibrate_param *out);
/* Correlation of the estimates i and j (NaN: at a bound or undetermined). */
VTM_API double vtm_calibrate_correlation(const vtm_calibrate_result *res, int i, int j);

/* Combinations of parameters the data cannot separate (a singular value of the
 * unit-column Jacobian below 0.1, or |correlation| > 0.99): a text ("skin.G +1,
 * block.C -0.98 (relative changes that leave the fit nearly unchanged)") and the
 * relative change of parameter i along it (largest +1; 0: not involved). */
VTM_API int vtm_calibrate_weak_count(const vtm_calibrate_result *res);
VTM_API const char *vtm_calibrate_weak_text(const vtm_calibrate_result *res, int k);
VTM_API double vtm_calibrate_weak_coef(const vtm_calibrate_result *res, int k, int i);

/* The experiments, fitted ones first, then the held-out ones: name, whether held
 * out, and the weighted-pooled rmse [SI] with the start and the fitted values. */
VTM_API int vtm_calibrate_experiment_count(const vtm_calibrate_result *res);
VTM_API const char *vtm_calibrate_experiment_name(const vtm_calibrate_result *res, int e);
VTM_API int vtm_calibrate_experiment_holdout(const vtm_calibrate_result *res, int e);
VTM_API void vtm_calibrate_experiment_rmse(const vtm_calibrate_result *res, int e,
                                           double *before, double *after);

/* Set the fitted values on the model (vtm_model_set_param). */
VTM_API vtm_status vtm_calibrate_apply(vtm_model *model, const vtm_calibrate_result *res);
/* Write a parameter set: a model file that includes the model's file (relative to
 * path's folder) and sets the fitted values (and the model's other set values) with
 * their units, so that running it runs the fitted model and other models can include
 * it. Refuses (VTM_EMODEL) a path that is an input of the model or one of the ninputs
 * files given (experiments, data), compared by identity. */
VTM_API vtm_status vtm_calibrate_write(vtm_model *model, const vtm_calibrate_result *res,
                                       const char *path, const char *const *inputs, int ninputs);

/* ---- Diagnosis ---------------------------------------------------------------
 * Look for an effect the model lacks (EXPERIMENT.md, docs/guide.md): every
 * effect kind on every plausible target, each with its one parameter fitted
 * to the experiments on top of the model; a candidate is accepted only when
 * its drop in residual beats what an extra parameter buys on noise alone
 * (likelihood ratio on the effective sample size of the autocorrelated
 * residual, against BIC and a test at level alpha corrected for the number
 * of candidates), greedily: the best, then the next best on top of it. */
typedef struct vtm_diagnosis vtm_diagnosis;

typedef struct vtm_diagnose_opts {
    int threads;      /* candidate fits in parallel (0: one per core) */
    int max_accept;   /* most effects accepted (0: 4) */
    double alpha;     /* significance level of the test (0: 0.01) */
    int sensitivities; /* 1: slopes from IDAS forward sensitivities where the parameter has
                          them (fewer runs, each dearer: on tests/diagnose/loop.yaml 2.4 x
                          the time); 0 (default): finite differences of whole runs */
} vtm_diagnose_opts;

/* One candidate. Strings are borrowed from the diagnosis. */
typedef struct vtm_diag_effect {
    const char *kind;         /* "input_lag", "sensor_lag", "heat_loss", "heat_gain",
                                 "gc_scale", "inlet_offset", "thermostat_shift" */
    const char *target;       /* "heater.Q", "block.T", "block", "radiator", ... */
    const char *param;        /* its parameter: "tau", "G", "k", "scale", "dT" */
    const char *param_unit;   /* SI unit of it ("s"; "*" for heat_gain's k: W per SI
                                 unit of the signal) */
    const char *model_param;  /* the parameter in the written model ("heater_Q_lag.tau") */
    const char *signal;       /* heat_gain: what the heat is proportional to, else NULL */
    const char *ambient;      /* heat_loss: the node the heat goes to, else NULL */
    int fitted;               /* 0: no fit (why says why), the numbers are NaN */
    const char *why;
    double value, stderr_value;      /* SI */
    double rmse_before, rmse_after;  /* pooled RMSE (SI) without and with it */
    double evidence, threshold;      /* n_eff ln(S0/S1) and what it must exceed */
    double n_eff;                    /* effective sample size of the residual after it */
    int accepted;
    int round;                /* greedy round of its last fit (1: on the model as it is) */
    int runs;                 /* model runs its fit took */
    int sensitivities;        /* 1: its slopes came from sensitivities, 0: finite differences */
} vtm_diag_effect;

/* Correlation of the residual of the model as it is (simulated - measured)
 * with an input column, its derivative and its best delayed copy u(t - lag). */
typedef struct vtm_diag_signature {
    char experiment[128], variable[128], signal[160];
    double corr, corr_deriv, corr_lag, best_lag; /* best_lag [s] */
} vtm_diag_signature;
/* The residual's autocorrelation at a lag. */
typedef struct vtm_diag_autocorr {
    char experiment[128], variable[128];
    double lag;               /* [s] */
    int lag_samples;
    double value;
} vtm_diag_autocorr;

/* Diagnose `model` (loaded from a file: the effects include it) on n
 * experiments; opts NULL: defaults. VTM_EMODEL when an experiment does not fit
 * the model, VTM_ESOLVER when the model itself does not run on them. A
 * diagnosis that accepts nothing is a success. *out owns the result. */
VTM_API vtm_status vtm_diagnose(vtm_model *model, vtm_experiment *const *exps, int n,
                                const vtm_diagnose_opts *opts, vtm_diagnosis **out);
VTM_API void vtm_diagnosis_free(vtm_diagnosis *d);
/* Pooled RMSE (SI) of the model as it is, and with every accepted effect. */
VTM_API double vtm_diagnosis_rmse_before(const vtm_diagnosis *d);
VTM_API double vtm_diagnosis_rmse_after(const vtm_diagnosis *d);
/* Candidates, best first, the accepted ones (in the order accepted) first. */
VTM_API int vtm_diagnosis_count(const vtm_diagnosis *d);
VTM_API int vtm_diagnosis_accepted(const vtm_diagnosis *d);
VTM_API vtm_status vtm_diagnosis_effect(const vtm_diagnosis *d, int i, vtm_diag_effect *out);
/* Samples counted, worker threads used, model runs made. */
VTM_API int vtm_diagnosis_samples(const vtm_diagnosis *d);
VTM_API int vtm_diagnosis_threads(const vtm_diagnosis *d);
VTM_API long vtm_diagnosis_runs(const vtm_diagnosis *d);
/* Residual signatures (borrowed until the diagnosis is freed) and the
 * white-noise 95 % band of a correlation, 1.96/sqrt(n). */
VTM_API int vtm_diagnosis_signature_count(const vtm_diagnosis *d);
VTM_API const vtm_diag_signature *vtm_diagnosis_signature(const vtm_diagnosis *d, int i);
VTM_API int vtm_diagnosis_autocorr_count(const vtm_diagnosis *d);
VTM_API const vtm_diag_autocorr *vtm_diagnosis_autocorr(const vtm_diagnosis *d, int i);
VTM_API double vtm_diagnosis_white_band(const vtm_diagnosis *d);
/* Write a model file that includes `model` (the one diagnosed, by its path
 * relative to the new file's folder; absolute when they share only the root) and adds the
 * accepted effects at their fitted values (`vtm diagnose --apply`); with none
 * accepted it only includes the model. Refuses (VTM_EMODEL) a path that is
 * one of the model's input files or of the ninputs files given (experiment
 * files and data, compared by identity). */
VTM_API vtm_status vtm_diagnosis_write_model(const vtm_diagnosis *d, vtm_model *model,
                                             const char *path, const char *const *inputs,
                                             int ninputs);

#ifdef __cplusplus
}
#endif
#endif /* VTM_H */
