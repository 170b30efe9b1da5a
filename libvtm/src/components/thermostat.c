/*
 * thermostat -- a wax-element thermostat: its opening follows the sensed
 * temperature with a first-order lag (FORMAT.md `thermostat`).
 *
 *   tau dx/dt = clamp(s, 0, 1) - x,   s = (T - T_open) / (T_full - T_open)
 *   x(t0) = clamp(s(T(t0)), 0, 1)
 *
 * T [K] is the temperature of the `sensor` node (a volume, thermal mass,
 * boundary or fixed temperature), T_open < T_full [K], tau > 0 [s]. x [1] is
 * the opening (0 closed, 1 fully open), usually the `opening` of a valve;
 * closing = 1 - x is the opening of a bypass. Unknown: x (differential).
 *
 * The clamp is exact: mode 0 (s < 0, target 0), 1 (target s), 2 (s > 1,
 * target 1), switched at the roots g0 = s and g1 = s - 1.
 */
#include "comp.h"

enum { P_SENSOR, P_T_OPEN, P_T_FULL, P_TAU };
enum { V_OPENING, V_CLOSING };
enum { M_CLOSED, M_LINEAR, M_FULL };

static const vtm_param_desc params[] = {
    {"sensor", VTM_PARAM_NODE, NULL, NULL, "node whose temperature the element senses", NULL},
    {"T_open", VTM_PARAM_QUANTITY, "K", NULL, "temperature at which it starts to open", "> 0"},
    {"T_full", VTM_PARAM_QUANTITY, "K", NULL, "temperature at which it is fully open",
     "> T_open"},
    {"tau", VTM_PARAM_QUANTITY, "s", NULL, "time constant of the element", "> 0"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"opening", "1", "opening x, 0 closed .. 1 fully open"},
    {"closing", "1", "1 - x (the opening of a bypass)"},
    {0},
};

typedef struct thermostat {
    vtm_node *sensor;
    double T_open, T_full, tau; /* [K], [K], [s] */
    vtm_index x, eq;
    int mode;
} thermostat;


static double scaled(const thermostat *h, double T) { return (T - h->T_open) / (h->T_full - h->T_open); }

static int classify(const thermostat *h, double s, const int *dir)
{
    double g[2] = {s, s - 1.0};
    int m = 0;
    for (int j = 0; j < 2; j++) {
        int sg = dir && dir[j] ? dir[j] : g[j] > 0 ? 1 : g[j] < 0 ? -1 : (h->mode > j ? 1 : -1);
        m += sg > 0;
    }
    return m;
}

static int setup(vtm_comp *c)
{
    thermostat *h = api->data(c);
    h->sensor = api->node(c, P_SENSOR);
    if (!h->sensor)
        return -1;
    h->T_open = api->quantity(c, P_T_OPEN);
    h->T_full = api->quantity(c, P_T_FULL);
    h->tau = api->quantity(c, P_TAU);
    h->x = api->unknown(c, "opening", 1);
    h->eq = api->equation(c, "opening");
    api->var_unknown(c, V_OPENING, h->x);
    api->roots(c, 2);
    return 0;
}

static int pattern(vtm_comp *c)
{
    thermostat *h = api->data(c);
    api->reserve(c, h->eq, h->x);
    api->reserve_node(c, h->eq, h->sensor);
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    thermostat *h = api->data(c);
    double s = scaled(h, api->node_T(ev, h->sensor));
    h->mode = M_CLOSED;
    h->mode = classify(h, s, NULL);
    y[h->x] = h->mode == M_CLOSED ? 0.0 : h->mode == M_FULL ? 1.0 : s;
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    thermostat *h = api->data(c);
    double x = api->y(ev)[h->x], xp = api->yp(ev)[h->x];
    double target = h->mode == M_CLOSED ? 0.0
                    : h->mode == M_FULL ? 1.0
                                        : scaled(h, api->node_T(ev, h->sensor));
    api->res_add(ev, h->eq, h->tau * xp - (target - x));
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    thermostat *h = api->data(c);
    api->jac_add(ev, h->eq, h->x, 1.0, h->tau);
    if (h->mode == M_LINEAR) {
        vtm_node_state st;
        api->node_state(ev, h->sensor, &st);
        api->jac_add_dual(ev, h->eq, &st.T, -1.0 / (h->T_full - h->T_open));
    }
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    thermostat *h = api->data(c);
    /* V_CLOSING */
    vtm_dual x;
    vtm_dual_var(&x, api->y(ev)[h->x], h->x);
    vtm_dual_chain2(out, 1.0 - x.v, -1.0, &x, 0, NULL);
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    thermostat *h = api->data(c);
    double s = scaled(h, api->node_T(ev, h->sensor));
    g[0] = vtm__tie(s, h->mode > 0 ? 1 : -1);
    g[1] = vtm__tie(s - 1.0, h->mode > 1 ? 1 : -1);
}

/* At a located root, and also with no root crossed (every dir[k] = 0): then
 * the mode is checked against the values (ties keep the current side). */
static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    thermostat *h = api->data(c);
    int m = classify(h, scaled(h, api->node_T(ev, h->sensor)), dir);
    return vtm__set_mode(&h->mode, m);
}

/* F = tau x' - (s - x) with s = (T - T_open)/(T_full - T_open) while opening:
 * dF/dtau = x', dF/dT_open = -(T - T_full)/D^2, dF/dT_full = (T - T_open)/D^2,
 * D = T_full - T_open; x(0) = s(T(0)) likewise. The switching times move with
 * T_open and T_full too, but the target is continuous where it switches, so
 * x' and the sensitivities do not jump there (sens.c, events). */
static int sens(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    thermostat *h = api->data(c);
    int p = rq->param;
    if (p != P_T_OPEN && p != P_T_FULL && p != P_TAU)
        return -1;
    if (rq->what == VTM_SENS_QUERY || rq->what == VTM_SENS_DERIVED)
        return 0;
    if (rq->what == VTM_SENS_RESIDUAL && p == P_TAU) {
        api->jac_add(ev, h->eq, rq->col, api->yp(ev)[h->x], 0);
        return 0;
    }
    if (h->mode != M_LINEAR || p == P_TAU)
        return 0;
    double T = api->node_T(ev, h->sensor), D = h->T_full - h->T_open;
    double ds = p == P_T_OPEN ? (T - h->T_full) / (D * D) : -(T - h->T_open) / (D * D);
    if (rq->what == VTM_SENS_RESIDUAL)
        api->jac_add(ev, h->eq, rq->col, -ds, 0);
    else if (rq->what == VTM_SENS_INIT)
        rq->dy0[h->x] = ds;
    return 0;
}

const vtm_type vtm__type_thermostat = {
    VTM_TYPE_HEAD("thermostat"),
    .doc = "wax thermostat: opening follows the sensed temperature with a first-order lag",
    .equations = "tau dx/dt = clamp((T - T_open)/(T_full - T_open), 0, 1) - x, "
                 "x(0) = clamp(s(T(0))); closing = 1 - x",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(thermostat),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
    .roots = roots,
    .event = event,
    .param_sens = sens,
};
