/*
 * band.c -- two signal blocks that split an input at the edges of a band
 * [lo, hi] (LIMITS, lo <= hi), with the same modes and roots:
 *
 * clamp: a signal held within limits (an opening kept in [0, 1], a fan
 * speed request kept below its maximum).
 *
 *   y = min(max(u, lo), hi)
 *   dy = du between the limits, 0 at either one
 *
 * dead_band: a signal with a band of no response (a controller error
 * ignored within +-1 K, a demand that starts above a threshold).
 *
 *   y = u - hi   for u > hi
 *   y = 0        for lo <= u <= hi
 *   y = u - lo   for u < lo
 *   dy = du outside the band, 0 within it
 *
 * y is in u's unit; limits written with a unit must be in it (plain numbers
 * are taken in u's SI unit, as pi's limits). No unknowns, no equations. The
 * selection is exact: the mode is -1 (below lo), 0 (within) or +1 (above
 * hi); roots g_0 = u - lo and g_1 = u - hi stop IDAS at every crossing, so
 * it never steps over a corner. At t0 and at each event the mode is taken
 * from the values (a tie keeps the current side). The two types differ only
 * in their descriptors and in `derive`.
 */
#include "comp.h"

enum { P_INPUT, P_LIMITS };
enum { V_Y };

static const vtm_param_desc clamp_params[] = {
    {"input", VTM_PARAM_SIGNAL, "*", NULL, "the signal to hold within the limits", NULL},
    {"limits", VTM_PARAM_LIMITS, "*", NULL, "[lo, hi], in the input's unit", NULL},
    {0},
};
static const vtm_var_desc clamp_vars[] = {
    {"y", "*", "the input held within [lo, hi], in its unit"},
    {0},
};

static const vtm_param_desc dead_band_params[] = {
    {"input", VTM_PARAM_SIGNAL, "*", NULL, "the signal", NULL},
    {"limits", VTM_PARAM_LIMITS, "*", NULL, "the band [lo, hi], in the input's unit", NULL},
    {0},
};
static const vtm_var_desc dead_band_vars[] = {
    {"y", "*", "0 within [lo, hi], else the distance of the input beyond the band, in its unit"},
    {0},
};

typedef struct band {
    const vtm_signal *u;
    double lo, hi;
    int mode; /* -1 below lo, 0 within, +1 above hi */
} band;

static int setup(vtm_comp *c)
{
    band *k = api->data(c);
    k->u = api->signal(c, P_INPUT);
    api->limits(c, P_LIMITS, &k->lo, &k->hi); /* finite, lo <= hi: checked by the core */
    api->roots(c, 2);
    return 0;
}

/* The units: the input must be in the limits' unit (`what` names it in the
 * message); y is in the input's. */
static int pattern_units(vtm_comp *c, const char *what)
{
    band *k = api->data(c);
    const char *lu = api->quantity_unit(c, P_LIMITS);
    if (lu && strcmp(lu, "1") != 0)
        api->require_unit(c, k->u, lu, NULL, what);
    const char *uu = api->signal_unit(k->u);
    api->var_unit(c, V_Y, uu && *uu && strcmp(uu, "1") ? uu : (lu ? lu : "1"));
    return 0;
}

static int clamp_pattern(vtm_comp *c)
{
    return pattern_units(c, "input of a clamp (in the unit of its limits)");
}

static int dead_band_pattern(vtm_comp *c)
{
    return pattern_units(c, "input of a dead_band (in the unit of its limits)");
}

/* The mode the values ask for, keeping `keep` on a tie. */
static int pick(const band *k, double u, int keep)
{
    if (u < k->lo || (u == k->lo && keep < 0))
        return -1;
    if (u > k->hi || (u == k->hi && keep > 0))
        return 1;
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    band *k = api->data(c);
    k->mode = pick(k, api->value(ev, k->u), 0);
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev) {}

static void clamp_derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    band *k = api->data(c);
    if (k->mode < 0)
        vtm_dual_const(out, k->lo);
    else if (k->mode > 0)
        vtm_dual_const(out, k->hi);
    else
        api->grad(ev, k->u, out);
}

static void dead_band_derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    band *k = api->data(c);
    if (k->mode == 0) {
        vtm_dual_const(out, 0);
        return;
    }
    api->grad(ev, k->u, out);
    out->v -= k->mode < 0 ? k->lo : k->hi;
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    band *k = api->data(c);
    double u = api->value(ev, k->u);
    g[0] = vtm__tie(u - k->lo, k->mode < 0 ? -1 : 1);
    g[1] = vtm__tie(u - k->hi, k->mode > 0 ? 1 : -1);
}

static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    band *k = api->data(c);
    return vtm__set_mode(&k->mode, pick(k, api->value(ev, k->u), k->mode));
}

const vtm_type vtm__type_clamp = {
    VTM_TYPE_HEAD("clamp"),
    .doc = "a signal held within limits [lo, hi]",
    .equations = "y = min(max(u, lo), hi)",
    .params = clamp_params,
    .vars = clamp_vars,
    .instance_size = sizeof(band),
    .setup = setup,
    .pattern = clamp_pattern,
    .init = init,
    .residual = residual,
    .derive = clamp_derive,
    .roots = roots,
    .event = event,
};

const vtm_type vtm__type_dead_band = {
    VTM_TYPE_HEAD("dead_band"),
    .doc = "zero within a band [lo, hi], the input's distance beyond it outside",
    .equations = "y = u - hi (u > hi); 0 (lo <= u <= hi); u - lo (u < lo)",
    .params = dead_band_params,
    .vars = dead_band_vars,
    .instance_size = sizeof(band),
    .setup = setup,
    .pattern = dead_band_pattern,
    .init = init,
    .residual = residual,
    .derive = dead_band_derive,
    .roots = roots,
    .event = event,
};
