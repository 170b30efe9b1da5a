/*
 * dead_band -- a signal with a band of no response (a controller error
 * ignored within +-1 K, a demand that starts above a threshold).
 *
 *   y = u - hi   for u > hi
 *   y = 0        for lo <= u <= hi        (lo <= hi, LIMITS [lo, hi])
 *   y = u - lo   for u < lo
 *   dy = du outside the band, 0 within it
 *
 * y is in u's unit; limits written with a unit must be in it (plain numbers
 * are taken in u's SI unit, as pi's limits). No unknowns, no equations. The
 * selection is exact: the mode is -1 (below lo), 0 (within the band) or +1
 * (above hi); roots g_0 = u - lo and g_1 = u - hi stop IDAS at every crossing, so
 * it never steps over a corner. At t0 and at each event the mode is taken
 * from the values (a tie keeps the current side).
 */
#include "comp.h"

enum { P_INPUT, P_LIMITS };
enum { V_Y };

static const vtm_param_desc params[] = {
    {"input", VTM_PARAM_SIGNAL, "*", NULL, "the signal", NULL},
    {"limits", VTM_PARAM_LIMITS, "*", NULL, "the band [lo, hi], in the input's unit", NULL},
    {0},
};
static const vtm_var_desc vars[] = {
    {"y", "*", "0 within [lo, hi], else the distance of the input beyond the band, in its unit"},
    {0},
};

typedef struct dead_band {
    const vtm_signal *u;
    double lo, hi;
    int mode; /* -1 below lo, 0 within, +1 above hi */
} dead_band;

static int setup(vtm_comp *c)
{
    dead_band *k = api->data(c);
    k->u = api->signal(c, P_INPUT);
    api->limits(c, P_LIMITS, &k->lo, &k->hi); /* finite, lo <= hi: checked by the core */
    api->roots(c, 2);
    return 0;
}

static int pattern(vtm_comp *c)
{
    dead_band *k = api->data(c);
    const char *lu = api->quantity_unit(c, P_LIMITS);
    if (lu && strcmp(lu, "1") != 0)
        api->require_unit(c, k->u, lu, NULL, "input of a dead_band (in the unit of its limits)");
    const char *uu = api->signal_unit(k->u);
    api->var_unit(c, V_Y, uu && *uu && strcmp(uu, "1") ? uu : (lu ? lu : "1"));
    return 0;
}

/* The mode the values ask for, keeping `keep` on a tie. */
static int pick(const dead_band *k, double u, int keep)
{
    if (u < k->lo || (u == k->lo && keep < 0))
        return -1;
    if (u > k->hi || (u == k->hi && keep > 0))
        return 1;
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    dead_band *k = api->data(c);
    k->mode = pick(k, api->value(ev, k->u), 0);
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev) {}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    dead_band *k = api->data(c);
    if (k->mode == 0) {
        vtm_dual_const(out, 0);
        return;
    }
    api->grad(ev, k->u, out);
    out->v -= k->mode < 0 ? k->lo : k->hi;
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    dead_band *k = api->data(c);
    double u = api->value(ev, k->u);
    g[0] = vtm__tie(u - k->lo, k->mode < 0 ? -1 : 1);
    g[1] = vtm__tie(u - k->hi, k->mode > 0 ? 1 : -1);
}

static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    dead_band *k = api->data(c);
    return vtm__set_mode(&k->mode, pick(k, api->value(ev, k->u), k->mode));
}

const vtm_type vtm__type_dead_band = {
    VTM_TYPE_HEAD("dead_band"),
    .doc = "zero within a band [lo, hi], the input's distance beyond it outside",
    .equations = "y = u - hi (u > hi); 0 (lo <= u <= hi); u - lo (u < lo)",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(dead_band),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .derive = derive,
    .roots = roots,
    .event = event,
};
