/*
 * fan_clutch -- a viscous fan clutch (seed 000 section 4: the fan "connected
 * to the shaft via a viscous clutch enabling a passive speed control"; Table
 * 1 "Fan clutch - slip characteristics"): the fan turns slower than its drive
 * by a slip that the clutch's bimetal sets from a sensed temperature, and the
 * slip loss heats the clutch's surroundings.
 *
 *   speed    = w_in (1 - s)                       [rad/s] the fan's speed
 *   Q        = P s / (1 - s)                      [W] slip heat into `node`
 *   power_in = P / (1 - s) = P + Q                [W] the drive's shaft power
 *
 * w_in [rad/s] is the input (drive) speed, s [1] the slip, 0 <= s < 1 (0
 * locked, towards 1 free-wheeling), usually a lookup of a temperature that
 * falls as it gets hot (engaged when hot). P [W] is the fan's shaft power,
 * `load_power: fan.power`: the fan's torque is P / w_fan, the slip speed
 * w_in - w_fan = w_in s, so the slip loss torque x slip speed is P s / (1 - s),
 * whatever w_in (no division by a speed that may be zero).
 *
 * Optional lag of engagement: with `tau` the slip is a state,
 *   tau ds/dt = s_set - s,   s(t0) = s_set(t0),
 * otherwise s = s_set.
 *
 * Unknowns: the fan speed (algebraic: F = speed - w_in (1 - s)), so that the
 * fan can read clutch.speed while the clutch reads fan.power without an
 * algebraic loop among derived variables; with tau also s (differential).
 *
 * Energy: the fan books its own shaft power P as work_in (pump.c); the clutch
 * books only Q, the rest of its input work, as work_in, and gives Q to `node`
 * (on a fixed temperature or boundary the core books it there as heat_out).
 * So the drive's work P + Q = power_in is counted once. (An engine model
 * that books its brake power as work_out and drives the fan through the
 * clutch should count power_in among its loads, not beside them.)
 */
#include "comp.h"

enum { P_SPEED_IN, P_SLIP, P_LOAD, P_NODE, P_TAU };
enum { V_SPEED, V_SLIP, V_Q, V_POWER_IN };

static const vtm_param_desc params[] = {
    {"speed_in", VTM_PARAM_SIGNAL, "rad/s", NULL, "input (drive) shaft speed w_in", NULL},
    {"slip", VTM_PARAM_SIGNAL, "1", NULL,
     "slip s = 1 - w_fan/w_in, usually a lookup of a sensed temperature (small when hot)",
     "[0, 1)"},
    {"load_power", VTM_PARAM_SIGNAL, "W", NULL,
     "the fan's shaft power P (fan.power); its torque is P / w_fan", ">= 0"},
    {"node", VTM_PARAM_NODE, NULL, NULL, "node the slip heat goes into", NULL},
    {"tau", VTM_PARAM_QUANTITY, "s", "",
     "time constant of engagement: tau ds/dt = slip - s (default: none, s = slip)", "> 0"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"speed", "rad/s", "fan speed w_in (1 - s)"},
    {"slip", "1", "slip s (the lagged one with tau)"},
    {"Q", "W", "slip heat P s / (1 - s) into the node"},
    {"power_in", "W", "input shaft power P / (1 - s) = fan power + slip heat"},
    {0},
};

typedef struct fan_clutch {
    const vtm_signal *w_in, *slip, *P;
    vtm_node *node;
    double tau;     /* [s]; 0: no lag */
    vtm_index w, weq; /* fan speed unknown and its equation */
    vtm_index s, eq;  /* lag: slip unknown and its equation */
    vtm_index acc;
} fan_clutch;

static int setup(vtm_comp *c)
{
    fan_clutch *f = api->data(c);
    f->w_in = api->signal(c, P_SPEED_IN);
    f->slip = api->signal(c, P_SLIP);
    f->P = api->signal(c, P_LOAD);
    f->node = api->node(c, P_NODE);
    if (!f->node)
        return -1;
    f->tau = api->given(c, P_TAU) ? api->quantity(c, P_TAU) : 0;
    f->w = api->unknown(c, "speed", 0);
    f->weq = api->equation(c, "speed");
    api->var_unknown(c, V_SPEED, f->w);
    f->s = f->eq = -1;
    if (f->tau > 0) {
        f->s = api->unknown(c, "slip", 1);
        f->eq = api->equation(c, "slip");
        api->var_unknown(c, V_SLIP, f->s);
    }
    f->acc = api->account(c, VTM_WORK_IN, NULL);
    return 0;
}

static int pattern(vtm_comp *c)
{
    fan_clutch *f = api->data(c);
    vtm_index eq = api->node_info(f->node)->energy_eq;
    api->reserve_signal(c, eq, f->P);
    api->reserve(c, f->weq, f->w);
    api->reserve_signal(c, f->weq, f->w_in);
    if (f->tau > 0) {
        api->reserve(c, f->weq, f->s);
        api->reserve(c, eq, f->s);
        api->reserve(c, f->eq, f->s);
        api->reserve_signal(c, f->eq, f->slip);
    } else {
        api->reserve_signal(c, eq, f->slip);
        api->reserve_signal(c, f->weq, f->slip);
    }
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    fan_clutch *f = api->data(c);
    double s = api->value(ev, f->slip);
    if (f->tau > 0)
        y[f->s] = s;
    y[f->w] = api->value(ev, f->w_in) * (1.0 - s);
    return 0;
}

/* The slip in use with its gradient. */
static void slip(fan_clutch *f, vtm_eval *ev, vtm_dual *s)
{
    if (f->tau > 0)
        vtm_dual_var(s, api->y(ev)[f->s], f->s);
    else
        api->grad(ev, f->slip, s);
}

static double slip_value(fan_clutch *f, vtm_eval *ev)
{
    return f->tau > 0 ? api->y(ev)[f->s] : api->value(ev, f->slip);
}

/* Q = P s / (1 - s) (heat) or P / (1 - s) (input power), with gradient. A
 * lagged slip has no domain check of its own: at s >= 1 the state is invalid. */
static int loss(fan_clutch *f, vtm_eval *ev, int input, vtm_dual *out)
{
    vtm_dual P, s;
    api->grad(ev, f->P, &P);
    slip(f, ev, &s);
    if (!(s.v < 1)) {
        api->invalid(ev, "slip %g: the clutch passes no torque at slip 1 or more", s.v);
        vtm_dual_const(out, 0);
        return -1;
    }
    double r = 1.0 / (1.0 - s.v);
    double k = input ? r : s.v * r, dk = r * r; /* d(s/(1-s))/ds = d(1/(1-s))/ds = r^2 */
    vtm_dual_chain2(out, P.v * k, k, &P, P.v * dk, &s);
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    fan_clutch *f = api->data(c);
    if (f->tau > 0)
        api->res_add(ev, f->eq,
                     f->tau * api->yp(ev)[f->s] - (api->value(ev, f->slip) - api->y(ev)[f->s]));
    double s = slip_value(f, ev), P = api->value(ev, f->P);
    api->res_add(ev, f->weq, api->y(ev)[f->w] - api->value(ev, f->w_in) * (1.0 - s));
    if (!(s < 1)) {
        api->invalid(ev, "slip %g: the clutch passes no torque at slip 1 or more", s);
        return;
    }
    double Q = P * s / (1.0 - s);
    api->node_heat(ev, f->node, Q);
    api->account_add(ev, f->acc, Q);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    fan_clutch *f = api->data(c);
    if (f->tau > 0) {
        vtm_dual u;
        api->grad(ev, f->slip, &u);
        api->jac_add(ev, f->eq, f->s, 1.0, f->tau);
        api->jac_add_dual(ev, f->eq, &u, -1.0);
    }
    vtm_dual s, w;
    slip(f, ev, &s);
    api->grad(ev, f->w_in, &w);
    api->jac_add(ev, f->weq, f->w, 1.0, 0);
    api->jac_add_dual(ev, f->weq, &w, -(1.0 - s.v));
    api->jac_add_dual(ev, f->weq, &s, w.v);
    vtm_dual Q;
    if (loss(f, ev, 0, &Q) == 0)
        api->node_heat_jac(ev, f->node, &Q);
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    fan_clutch *f = api->data(c);
    switch (var) {
    case V_SLIP: /* without a lag (with one it is the unknown) */
        slip(f, ev, out);
        return;
    case V_Q:
        loss(f, ev, 0, out);
        return;
    default: /* V_POWER_IN */
        loss(f, ev, 1, out);
    }
}

/* dF/dtau = ds/dt of the lag. */
static int sens(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    fan_clutch *f = api->data(c);
    if (rq->param != P_TAU || !(f->tau > 0))
        return -1;
    if (rq->what == VTM_SENS_RESIDUAL)
        api->jac_add(ev, f->eq, rq->col, api->yp(ev)[f->s], 0);
    return 0;
}

const vtm_type vtm__type_fan_clutch = {
    VTM_TYPE_HEAD("fan_clutch"),
    .doc = "viscous fan clutch: fan speed = input speed x (1 - slip), the slip loss as heat",
    .equations = "speed = w_in (1 - s); Q = P s / (1 - s) into node (P the fan's shaft "
                 "power: torque P / speed times slip speed w_in s); power_in = P / (1 - s); "
                 "s = slip, or tau ds/dt = slip - s with tau",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(fan_clutch),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
    .param_sens = sens,
};
