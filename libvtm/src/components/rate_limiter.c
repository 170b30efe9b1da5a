/*
 * rate_limiter -- a signal that follows its input no faster than a rate (an
 * actuator's slew rate, a fan speed request ramped up and down).
 *
 *   dy/dt = r tanh((u - y) / (r tau)),   y(t0) = y0, or u(t0) when y0 is not given
 *
 * the smooth form of dy/dt = clamp((u - y)/tau, -r, r): |dy/dt| < r always;
 * for |u - y| << r tau it is the lag tau dy/dt = u - y; for |u - y| >> r tau
 * y ramps at +-r. With e = u - y and u constant it has the closed form
 * sinh(e / (r tau)) = sinh(e0 / (r tau)) exp(-t / tau).
 * u is a quantity, reference or lookup; y is in its unit; rate r > 0 in u's
 * unit per second: a rate written with a unit ("10 W/s") must measure what u
 * measures per second, checked when the model is built; a plain number is
 * taken in u's SI unit per second. tau > 0 [s], small against the times of
 * interest (default 0.1 s).
 * Unknown: y (differential). Written as F = y' - r tanh(z) = 0, z = (u - y)/(r tau):
 *   dF/dy = sech^2(z) / tau    dF/du = -sech^2(z) / tau    dF/dy' = 1
 *   dF/dr = z sech^2(z) - tanh(z)    dF/dtau = r z sech^2(z) / tau
 */
#include "comp.h"

#include <stdio.h>

enum { P_INPUT, P_RATE, P_TAU, P_Y0 };
enum { V_Y };

static const vtm_param_desc params[] = {
    {"input", VTM_PARAM_SIGNAL, "*", NULL, "the signal u", NULL},
    {"rate", VTM_PARAM_QUANTITY, "*", NULL, "largest |dy/dt|, in the input's SI unit per second",
     "> 0"},
    {"tau", VTM_PARAM_QUANTITY, "s", "0.1 s", "time constant of the approach for small errors",
     "> 0"},
    {"y0", VTM_PARAM_QUANTITY, "*", "", "initial output (default: the input at the start)", NULL},
    {0},
};

static const vtm_var_desc vars[] = {
    {"y", "*", "the rate-limited signal, in the input's unit"},
    {0},
};

typedef struct rate_limiter {
    const vtm_signal *u;
    double r, tau, y0;
    int has_y0;
    vtm_index y, eq;
} rate_limiter;

static int setup(vtm_comp *c)
{
    rate_limiter *l = api->data(c);
    l->u = api->signal(c, P_INPUT);
    l->r = api->quantity(c, P_RATE);
    l->tau = api->quantity(c, P_TAU);
    l->has_y0 = api->given(c, P_Y0);
    l->y0 = l->has_y0 ? api->quantity(c, P_Y0) : 0;
    l->y = api->unknown(c, "y", 1);
    l->eq = api->equation(c, "rate_limiter");
    api->var_unknown(c, V_Y, l->y);
    return 0;
}

static int pattern(vtm_comp *c)
{
    rate_limiter *l = api->data(c);
    api->reserve(c, l->eq, l->y);
    api->reserve_signal(c, l->eq, l->u);
    api->var_unit(c, V_Y, api->signal_unit(l->u));
    /* the rate measures the input per second: the input must measure rate * s */
    const char *ru = api->quantity_unit(c, P_RATE);
    if (strcmp(ru, "1") && strcmp(ru, "*")) {
        char want[128], what[192];
        snprintf(want, sizeof want, "(%s)*s", ru);
        snprintf(what, sizeof what, "input (its rate is in %s, so the input in that times s)", ru);
        api->require_unit(c, l->u, want, NULL, what);
    }
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    rate_limiter *l = api->data(c);
    y[l->y] = l->has_y0 ? l->y0 : api->value(ev, l->u);
    return 0;
}

/* z = (u - y) / (r tau) at ev, with tanh(z) and sech^2(z). */
static double zeta(rate_limiter *l, vtm_eval *ev, double *th, double *s2)
{
    double z = (api->value(ev, l->u) - api->y(ev)[l->y]) / (l->r * l->tau);
    *th = tanh(z);
    *s2 = 1.0 - *th * *th;
    return z;
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    rate_limiter *l = api->data(c);
    double th, s2;
    zeta(l, ev, &th, &s2);
    api->res_add(ev, l->eq, api->yp(ev)[l->y] - l->r * th);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    rate_limiter *l = api->data(c);
    double th, s2;
    zeta(l, ev, &th, &s2);
    vtm_dual u;
    api->grad(ev, l->u, &u);
    api->jac_add(ev, l->eq, l->y, s2 / l->tau, 1.0);
    api->jac_add_dual(ev, l->eq, &u, -s2 / l->tau);
}

/* dF/dr, dF/dtau; y(0) = y0 when given. */
static int sens(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    rate_limiter *l = api->data(c);
    if (rq->param != P_RATE && rq->param != P_TAU && rq->param != P_Y0)
        return -1;
    if (rq->what == VTM_SENS_RESIDUAL && rq->param != P_Y0) {
        double th, s2, z = zeta(l, ev, &th, &s2);
        double d = rq->param == P_RATE ? z * s2 - th : l->r * z * s2 / l->tau;
        api->jac_add(ev, l->eq, rq->col, d, 0);
    } else if (rq->what == VTM_SENS_INIT && rq->param == P_Y0 && l->has_y0) {
        rq->dy0[l->y] = 1.0;
    }
    return 0;
}

const vtm_type vtm__type_rate_limiter = {
    VTM_TYPE_HEAD("rate_limiter"),
    .doc = "a signal following its input with |dy/dt| below a rate (slew-rate limit)",
    .equations = "dy/dt = r tanh((u - y) / (r tau)), y(0) = y0 or u(0)",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(rate_limiter),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .param_sens = sens,
};
