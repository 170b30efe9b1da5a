/*
 * effects.h -- the effects `vtm diagnose` tries (effects.c): what each kind of
 * EXPERIMENT.md is, which parts of a built model it can act on, and how it is
 * written as ordinary model text (an `include` of the model plus added and
 * patched components of existing types).
 *
 * Every kind has exactly one fitted parameter, a constant QUANTITY of a
 * component the effect adds, so a candidate is fitted by name like any other
 * model parameter (vtm_model_set_param / the run layer's parameters).
 */
#ifndef VTM_EFFECTS_H
#define VTM_EFFECTS_H

#include "internal.h"

typedef enum vtm__fxkind {
    VTM__FX_INPUT_LAG = 0,
    VTM__FX_SENSOR_LAG,
    VTM__FX_HEAT_LOSS,
    VTM__FX_HEAT_GAIN,
    VTM__FX_GC_SCALE,
    VTM__FX_INLET_OFFSET,
    VTM__FX_THERMOSTAT_SHIFT,
    VTM__FX_NKINDS
} vtm__fxkind;

/* One candidate: a kind on a target. */
typedef struct vtm__effect {
    vtm__fxkind kind;
    char target[160];   /* "heater.Q", "block.T", "block", "radiator", "air_in" */
    char via[160];      /* heat_gain: the signal ("load.Q"); heat_loss: the ambient node */
    char param[400];    /* the fitted parameter, "heater_Q_lag.tau" */
    double start;       /* its value when the effect is first added [SI] */
    double lo, hi;      /* bounds [SI]; lo == hi: none */
    double starts[4];   /* multi-start values for a fit [SI] */
    int nstarts;
    int logscale;       /* positive parameter best searched in log (a time constant, a G) */
} vtm__effect;

/* The kind's name ("input_lag"), its parameter's name ("tau") and SI unit ("s"). */
const char *vtm__fx_kind_name(vtm__fxkind k);
const char *vtm__fx_param_name(vtm__fxkind k);
const char *vtm__fx_param_unit(vtm__fxkind k);

/* Every candidate of every kind for model m (built here once, with its
 * current patches): `measured` names the variables the experiments measure
 * (sensor_lag targets), `span` [s] the longest experiment window and `dt` [s]
 * the smallest sample spacing (the time scales lags are started on).
 * `skip_prefix` (NULL: none): components whose name starts with it were added
 * by earlier effects and are not targets. *out (free) receives *n candidates. */
vtm_status vtm__effects_enumerate(vtm_model *m, const char *const *measured, int nmeasured,
                                  double span, double dt, vtm__effect **out, int *n);

/* Model text that includes `model_path` and adds effects fx[0..n-1] with
 * their parameters at values[0..n-1] (SI), patches of one component merged.
 * `m` is the model loaded from model_path (to read the values effects wrap); the
 * values set on it (vtm_model_set_param, --set) are written as patches too.
 * `header` (NULL: none) is a comment written at the top. NULL when out of
 * memory or when an effect's target is gone (the context says why). The
 * caller frees the text. */
char *vtm__effects_text(vtm_model *m, const char *model_path, const char *name,
                        const char *header, const vtm__effect *fx, const double *values, int n);

#endif /* VTM_EFFECTS_H */
