/*
 * switch -- a two-state switch with hysteresis (FORMAT.md `switch`): a fan
 * clutch, an electric fan relay, a pressure switch.
 *
 *   off -> on   when u rises above on_above
 *   on  -> off  when u falls below off_below      (off_below < on_above)
 *   y = on (default 1) or off (default 0); state = 1 or 0
 *
 * The band must have a width: with off_below = on_above a switch whose
 * output moves its own input back across the threshold (a heater switched on
 * its mass's temperature) toggles at every step the solver takes there, an
 * event storm (2.3 million events in 10 s, simulated time frozen), and with
 * off_below > on_above both conditions hold inside the band, so the switch
 * has no defined state there. Both are refused at off_below. (A switch
 * without feedback would run with a zero band, but nothing tells the two
 * apart before the run; a comparator is a switch with a small band.)
 *
 * u, on_above and off_below share one unit (a threshold written with a unit
 * must measure what u measures: checked when the model is built); on and
 * off are in the output's unit. At t0 the switch is on if u > on_above, else off (also inside the
 * band off_below < u <= on_above: it starts off). No unknowns, no equations;
 * the switching is exact: the root is g = u - on_above while off and
 * g = u - off_below while on, acted on only when it crosses the right way
 * (up while off, down while on).
 */
#include "comp.h"

enum { P_INPUT, P_ON_ABOVE, P_OFF_BELOW, P_ON, P_OFF };
enum { V_Y, V_STATE };

static const vtm_param_desc params[] = {
    {"input", VTM_PARAM_SIGNAL, "*", NULL, "the signal u compared with the thresholds", NULL},
    {"on_above", VTM_PARAM_QUANTITY, "*", NULL, "switches on when u rises above this", NULL},
    {"off_below", VTM_PARAM_QUANTITY, "*", NULL,
     "switches off when u falls below this (< on_above)", NULL},
    {"on", VTM_PARAM_QUANTITY, "*", "1", "output while on", NULL},
    {"off", VTM_PARAM_QUANTITY, "*", "0", "output while off", NULL},
    {0},
};

static const vtm_var_desc vars[] = {
    {"y", "*", "the output: on or off"},
    {"state", "1", "1 while on, 0 while off"},
    {0},
};

typedef struct sw {
    const vtm_signal *u;
    double on_above, off_below, on, off;
    int state;
} sw;


static int setup(vtm_comp *c)
{
    sw *s = api->data(c);
    s->u = api->signal(c, P_INPUT);
    s->on_above = api->quantity(c, P_ON_ABOVE);
    s->off_below = api->quantity(c, P_OFF_BELOW);
    s->on = api->quantity(c, P_ON);
    s->off = api->quantity(c, P_OFF);
    if (!(s->off_below < s->on_above))
        return api->error(c, P_OFF_BELOW,
                          "off_below must be below on_above (a hysteresis band of width "
                          "zero or less toggles without end at the threshold)");
    api->roots(c, 1);
    /* the output's unit as its values were written ("250 rad/s") */
    const char *u = api->quantity_unit(c, P_ON);
    api->var_unit(c, V_Y, strcmp(u, "1") ? u : api->quantity_unit(c, P_OFF));
    return 0;
}

static int plain(const char *un) { return !un || !*un || !strcmp(un, "1") || !strcmp(un, "*"); }

/* The thresholds are in the input's unit. */
static int pattern(vtm_comp *c)
{
    sw *s = api->data(c);
    const int ps[2] = {P_ON_ABOVE, P_OFF_BELOW};
    for (int i = 0; i < 2; i++) {
        const char *tu = api->quantity_unit(c, ps[i]);
        if (!plain(tu)) {
            api->require_unit(c, s->u, tu, NULL, "input of a switch (in its thresholds' unit)");
            break;
        }
    }
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    sw *s = api->data(c);
    s->state = api->value(ev, s->u) > s->on_above;
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev) {}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    sw *s = api->data(c);
    if (var == V_STATE)
        vtm_dual_const(out, s->state);
    else
        vtm_dual_const(out, s->state ? s->on : s->off);
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    sw *s = api->data(c);
    double u = api->value(ev, s->u);
    g[0] = s->state ? vtm__tie(u - s->off_below, 1) : vtm__tie(u - s->on_above, -1);
}

static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    sw *s = api->data(c);
    int on = s->state;
    if (dir[0] > 0)
        on = 1; /* only crosses up while off */
    else if (dir[0] < 0)
        on = 0; /* only crosses down while on */
    else {
        /* no crossing: a check of the state against the values (after the
         * algebraic unknowns were made consistent) */
        double u = api->value(ev, s->u);
        if (!on && u > s->on_above)
            on = 1;
        else if (on && u < s->off_below)
            on = 0;
    }
    if (on == s->state)
        return 0;
    s->state = on;
    return 1;
}

const vtm_type vtm__type_switch = {
    VTM_TYPE_HEAD("switch"),
    .doc = "two-state switch with hysteresis (fan clutch, relay, pressure switch)",
    .equations = "off -> on when u rises above on_above, on -> off when u falls below off_below; "
                 "y = on or off",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(sw),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .derive = derive,
    .roots = roots,
    .event = event,
};
