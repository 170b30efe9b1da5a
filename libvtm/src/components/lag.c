/*
 * lag -- a first-order lag (FORMAT.md `lag`): a sensor's time constant, a
 * filtered signal, a slow actuator.
 *
 *   tau dy/dt = u - y,    y(t0) = y0, or u(t0) when y0 is not given
 *
 * u is a quantity, reference or lookup; y is in its unit; tau > 0 [s].
 * Unknown: y (differential). Written as F = tau y' - (u - y) = 0.
 */
#include "comp.h"

enum { P_INPUT, P_TAU, P_Y0 };
enum { V_Y };

static const vtm_param_desc params[] = {
    {"input", VTM_PARAM_SIGNAL, "*", NULL, "the signal u", NULL},
    {"tau", VTM_PARAM_QUANTITY, "s", NULL, "time constant", "> 0"},
    {"y0", VTM_PARAM_QUANTITY, "*", "", "initial output (default: the input at the start)", NULL},
    {0},
};

static const vtm_var_desc vars[] = {
    {"y", "*", "the lagged signal, in the input's unit"},
    {0},
};

typedef struct lag {
    const vtm_signal *u;
    double tau, y0;
    int has_y0;
    vtm_index y, eq;
} lag;

static int setup(vtm_comp *c)
{
    lag *l = api->data(c);
    l->u = api->signal(c, P_INPUT);
    l->tau = api->quantity(c, P_TAU);
    l->has_y0 = api->given(c, P_Y0);
    l->y0 = l->has_y0 ? api->quantity(c, P_Y0) : 0;
    l->y = api->unknown(c, "y", 1);
    l->eq = api->equation(c, "lag");
    api->var_unknown(c, V_Y, l->y);
    return 0;
}

static int pattern(vtm_comp *c)
{
    lag *l = api->data(c);
    api->reserve(c, l->eq, l->y);
    api->reserve_signal(c, l->eq, l->u);
    api->var_unit(c, V_Y, api->signal_unit(l->u));
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    lag *l = api->data(c);
    y[l->y] = l->has_y0 ? l->y0 : api->value(ev, l->u);
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    lag *l = api->data(c);
    double y = api->y(ev)[l->y], yp = api->yp(ev)[l->y];
    api->res_add(ev, l->eq, l->tau * yp - (api->value(ev, l->u) - y));
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    lag *l = api->data(c);
    vtm_dual u;
    api->grad(ev, l->u, &u);
    api->jac_add(ev, l->eq, l->y, 1.0, l->tau);
    api->jac_add_dual(ev, l->eq, &u, -1.0);
}

/* dF/dtau = dy/dt; y(0) = y0 when given. */
static int sens(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    lag *l = api->data(c);
    if (rq->param != P_TAU && rq->param != P_Y0)
        return -1;
    if (rq->what == VTM_SENS_RESIDUAL && rq->param == P_TAU)
        api->jac_add(ev, l->eq, rq->col, api->yp(ev)[l->y], 0);
    else if (rq->what == VTM_SENS_INIT && rq->param == P_Y0 && l->has_y0)
        rq->dy0[l->y] = 1.0;
    return 0;
}

const vtm_type vtm__type_lag = {
    VTM_TYPE_HEAD("lag"),
    .doc = "first-order lag of a signal (sensor time constant, filter, slow actuator)",
    .equations = "tau dy/dt = u - y, y(0) = y0 or u(0)",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(lag),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .param_sens = sens,
};
