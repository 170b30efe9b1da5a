/*
 * shift_schedule -- the gear of an automatic or automated gearbox from the
 * vehicle speed, with hysteresis (plugin `vehicle`).
 *
 *   in gear k (1..n): up to k + 1   when speed rises above up[k]
 *                     down to k - 1 when speed falls below down[k - 1]
 *
 * `up` and `down` are lists of the n - 1 thresholds between neighbouring
 * gears, in the unit of `speed` (a vehicle speed in km/h, or a shaft speed);
 * down[k] < up[k] is the hysteresis that keeps a shift from being undone at
 * once. The thresholds are signals: a lookup of the accelerator pedal against
 * a table makes the schedule load-dependent (a kick-down), and are checked at
 * every event (a down threshold at or above its up threshold fails the run;
 * constant ones are refused at the start). The output `gear` is an integer
 * that changes only at events (roots g0 = speed - up[k], g1 = speed -
 * down[k - 1]); a speed that jumps past several thresholds shifts through all
 * of them at one instant. It starts in `gear0`, or without it in the lowest
 * gear whose up threshold lies above the initial speed.
 */
#include <math.h>
#include <string.h>

#include "vehicle.h"

enum { P_SPEED, P_UP, P_DOWN, P_GEAR0 };
enum { V_GEAR };
enum { MAX_GEARS = 64 };

static const vtm_param_desc params[] = {
    {"speed", VTM_PARAM_SIGNAL, "*", NULL, "the speed the schedule follows (a vehicle's v)", NULL},
    {"up", VTM_PARAM_SIGNALS, "*", NULL,
     "speeds above which gear k shifts up to k + 1: a list of n - 1, rising", NULL},
    {"down", VTM_PARAM_SIGNALS, "*", NULL,
     "speeds below which gear k + 1 shifts down to k: n - 1, each below its up speed", NULL},
    {"gear0", VTM_PARAM_QUANTITY, "1", "",
     "initial gear (default: the lowest whose up speed is above the initial speed)", ">= 1"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"gear", "1", "gear engaged, 1..n"},
    {0},
};

typedef struct schedule {
    const vtm_signal *speed;
    const vtm_signal *const *up, *const *down;
    int n;    /* gears */
    int k;    /* mode: the gear, 1..n */
    int gear0;
} schedule;

static int setup(vtm_comp *c)
{
    schedule *s = api->data(c);
    s->speed = api->signal(c, P_SPEED);
    int nu = api->signals(c, P_UP, &s->up), nd = api->signals(c, P_DOWN, &s->down);
    if (nu < 1)
        return api->error(c, P_UP, "give at least one up speed (two gears)");
    if (nu >= MAX_GEARS)
        return api->error(c, P_UP, "%d gears are more than %d", nu + 1, MAX_GEARS);
    if (nd != nu)
        return api->error(c, P_DOWN, "give as many down speeds as up speeds (%d), not %d", nu, nd);
    s->n = nu + 1;
    s->gear0 = 0;
    if (api->given(c, P_GEAR0)) {
        double g = api->quantity(c, P_GEAR0);
        if (g != floor(g) || g > s->n)
            return api->error(c, P_GEAR0, "gear0 must be one of the gears 1..%d, not %g", s->n, g);
        s->gear0 = (int)g;
    }
    api->roots(c, 2);
    return 0;
}

static int pattern(vtm_comp *c)
{
    schedule *s = api->data(c);
    for (int i = 0; i < s->n - 1; i++) {
        api->require_unit(c, s->up[i], NULL, s->speed, "an up speed (in the unit of speed)");
        api->require_unit(c, s->down[i], NULL, s->speed, "a down speed (in the unit of speed)");
    }
    return 0;
}

/* The gear for speed v from gear k: through every threshold it is past. */
static int settle(schedule *s, vtm_eval *ev, double v, int k)
{
    while (k < s->n && v > api->value(ev, s->up[k - 1]))
        k++;
    while (k > 1 && v < api->value(ev, s->down[k - 2]))
        k--;
    return k;
}

/* A down speed at or above its up speed: the name of the first such pair. */
static int bad_band(schedule *s, vtm_eval *ev, double *up, double *down)
{
    for (int i = 0; i < s->n - 1; i++) {
        *up = api->value(ev, s->up[i]);
        *down = api->value(ev, s->down[i]);
        if (!(*down < *up))
            return i + 1;
    }
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    schedule *s = api->data(c);
    double up, down;
    int i = bad_band(s, ev, &up, &down);
    if (i)
        return api->error(c, P_DOWN,
                          "down speed %d (%g) is not below up speed %d (%g): a shift would be "
                          "undone at once",
                          i, down, i, up);
    s->k = s->gear0 ? s->gear0 : settle(s, ev, api->value(ev, s->speed), 1);
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    schedule *s = api->data(c);
    double up, down;
    int i = bad_band(s, ev, &up, &down);
    if (i)
        api->invalid(ev, "down speed %d (%g) is not below up speed %d (%g)", i, down, i, up);
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    schedule *s = api->data(c);
    vtm_dual_const(out, s->k);
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    schedule *s = api->data(c);
    double v = api->value(ev, s->speed);
    g[0] = s->k < s->n ? vtm_veh_tie(v - api->value(ev, s->up[s->k - 1]), -1) : -1.0;
    g[1] = s->k > 1 ? vtm_veh_tie(v - api->value(ev, s->down[s->k - 2]), 1) : 1.0;
}

/* Up when g0 crossed upwards, down when g1 crossed downwards; then on through
 * any further threshold the speed is already past. With no root crossed (a
 * consistent start) only the values decide, and a speed exactly at a
 * threshold keeps the gear. */
static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    schedule *s = api->data(c);
    int k = s->k;
    if (dir[0] > 0 && k < s->n)
        k++;
    else if (dir[1] < 0 && k > 1)
        k--;
    k = settle(s, ev, api->value(ev, s->speed), k);
    return vtm_veh_set_mode(&s->k, k);
}

const vtm_type vtm_veh_type_shift_schedule = {
    .abi_version = VTM_ABI_VERSION,
    .struct_size = sizeof(vtm_type),
    .name = "shift_schedule",
    .doc = "gear from a speed with up and down thresholds per gear (hysteresis), changing at "
           "events (plugin)",
    .equations = "gear k -> k + 1 when speed > up[k]; k + 1 -> k when speed < down[k]; "
                 "down[k] < up[k]",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(schedule),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .derive = derive,
    .roots = roots,
    .event = event,
};
