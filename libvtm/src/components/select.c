/*
 * select -- one of two signals picked by a condition (the fan speed of one
 * map or another by the A/C state, a set point by the operating mode).
 *
 *   y = a   when c > threshold        y = b   otherwise
 *   dy = da or db, by the same choice
 *
 * a and b are in one unit, y in it; threshold is in c's unit (a plain number
 * is taken in c's SI unit; default 0, so a 0/1 flag selects a at 1). No
 * unknowns, no equations. The choice is a mode: the root g = c - threshold
 * stops IDAS where c crosses the threshold and the mode is switched there, so
 * no step straddles the jump. At t0 and at each event the mode is taken from
 * the values; c exactly at the threshold selects b. Without `hysteresis` a c
 * that dithers about the threshold switches at every crossing; with
 * hysteresis h > 0 (in c's unit: "2 K" for a temperature, not "2 degC") the
 * choice is a with memory: a once c rises above threshold, b again only when
 * c falls below threshold - h (the root g = c - threshold while b is taken,
 * g = c - threshold + h while a is), like a `switch`; at t0 inside the band
 * it takes b.
 * The threshold has no param_sens: y depends on it only through the switching
 * time, which forward sensitivities do not follow (calibration falls back to
 * finite differences of whole runs).
 */
#include "comp.h"

enum { P_COND, P_THRESHOLD, P_A, P_B, P_HYST };
enum { V_Y };

static const vtm_param_desc params[] = {
    {"condition", VTM_PARAM_SIGNAL, "*", NULL, "the signal c that selects", NULL},
    {"threshold", VTM_PARAM_QUANTITY, "*", "0", "a is taken while c is above it, in c's unit",
     NULL},
    {"a", VTM_PARAM_SIGNAL, "*", NULL, "the output while c > threshold", NULL},
    {"b", VTM_PARAM_SIGNAL, "*", NULL, "the output while c <= threshold (in a's unit)", NULL},
    {"hysteresis", VTM_PARAM_QUANTITY, "*", "0",
     "once a is taken, b again only below threshold - hysteresis (in c's unit)", ">= 0"},
    {0},
};
static const vtm_var_desc vars[] = {
    {"y", "*", "a while the condition is above the threshold, else b"},
    {0},
};

typedef struct select {
    const vtm_signal *c, *a, *b;
    double threshold, hyst;
    int on; /* 1: y = a */
} select_;

static int setup(vtm_comp *c)
{
    select_ *s = api->data(c);
    s->c = api->signal(c, P_COND);
    s->a = api->signal(c, P_A);
    s->b = api->signal(c, P_B);
    s->threshold = api->quantity(c, P_THRESHOLD);
    s->hyst = api->quantity(c, P_HYST);
    api->roots(c, 1);
    return 0;
}

static int plain(const char *un) { return !un || !*un || !strcmp(un, "1") || !strcmp(un, "*"); }

static int pattern(vtm_comp *c)
{
    select_ *s = api->data(c);
    const char *tu = api->quantity_unit(c, P_THRESHOLD);
    if (!plain(tu))
        api->require_unit(c, s->c, tu, NULL, "condition of a select (in its threshold's unit)");
    const char *hu = api->quantity_unit(c, P_HYST);
    if (s->hyst > 0 && !plain(hu))
        api->require_unit(c, s->c, hu, NULL, "condition of a select (in its hysteresis' unit)");
    const char *ua = api->signal_unit(s->a), *ub = api->signal_unit(s->b);
    if (!plain(ua))
        api->require_unit(c, s->b, ua, NULL, "b of a select (in a's unit)");
    else if (!plain(ub))
        api->require_unit(c, s->a, ub, NULL, "a of a select (in b's unit)");
    api->var_unit(c, V_Y, !plain(ua) ? ua : !plain(ub) ? ub : "1");
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    select_ *s = api->data(c);
    s->on = api->value(ev, s->c) > s->threshold;
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev) {}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    select_ *s = api->data(c);
    api->grad(ev, s->on ? s->a : s->b, out);
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    select_ *s = api->data(c);
    double u = api->value(ev, s->c);
    g[0] = s->on ? vtm__tie(u - s->threshold + s->hyst, 1) : vtm__tie(u - s->threshold, -1);
}

static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    select_ *s = api->data(c);
    double u = api->value(ev, s->c);
    if (!(s->hyst > 0))
        return vtm__set_mode(&s->on, u > s->threshold);
    int on = s->on;
    if (dir[0] > 0)
        on = 1; /* only crosses up while b is taken */
    else if (dir[0] < 0)
        on = 0; /* only crosses down while a is */
    else if (!on && u > s->threshold)
        on = 1;
    else if (on && u < s->threshold - s->hyst)
        on = 0;
    return vtm__set_mode(&s->on, on);
}

const vtm_type vtm__type_select = {
    VTM_TYPE_HEAD("select"),
    .doc = "one of two signals, a while a condition signal is above a threshold, else b",
    .equations = "y = a (c > threshold); y = b (c <= threshold); with hysteresis h: a from c "
                 "rising above threshold until c falls below threshold - h",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(select_),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .derive = derive,
    .roots = roots,
    .event = event,
};
