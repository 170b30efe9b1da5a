/*
 * chiller -- a plate heat exchanger between a coolant loop and the
 * air-conditioning refrigerant (seed 003 section 3.3: "the chiller utilizes
 * the air conditioning refrigeration power to assist the radiators in
 * cooling batteries and powertrain. The compressor's electrical power ...
 * affects the range calculation as well").
 *
 *   Q  = max(the cooling asked for, 0), taken from `node`         [W]
 *   W  = Q / COP                     compressor power             [W]
 *   Q_out = Q + W                    rejected with the refrigerant [W]
 *
 * The refrigerant circuit is not modelled: its effect is the COP (a
 * quantity, reference or lookup, e.g. of the ambient and coolant
 * temperatures; seed 003 Figure 35 gives COP HVAC 1.3 for the fast charge).
 * `Q` is what a controller asks for (a pi on the coolant temperature, a
 * clamp at the chiller's 3 kW: seed 003 section 5); a chiller cannot heat:
 * a demand below zero is no cooling (an exact mode, switched at the root
 * demand = 0, so a controller resting at its lower limit may undershoot it).
 *
 * Energy: W is `work_in` (the compressor's electrical power; the battery
 * books it in its `work_out` when it feeds the compressor), Q + W leaves the
 * model as `heat_out` (the condenser's heat to the ambient air).
 */
#include "ev.h"

enum { P_NODE, P_Q, P_COP };
enum { V_Q, V_W, V_Q_OUT, V_COP };

static const vtm_param_desc params[] = {
    {"node", VTM_PARAM_NODE, NULL, NULL, "the coolant node the heat is taken from", NULL},
    {"Q", VTM_PARAM_SIGNAL, "W", NULL, "cooling power asked for (below 0: none)", NULL},
    {"COP", VTM_PARAM_SIGNAL, "1", NULL,
     "coefficient of performance Q / W (a quantity, reference or lookup)", "> 0"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"Q", "W", "heat taken from the coolant"},
    {"W", "W", "compressor power Q / COP"},
    {"Q_out", "W", "heat rejected by the refrigerant Q + W"},
    {"COP", "1", "coefficient of performance"},
    {0},
};

typedef struct chiller {
    vtm_node *node;
    const vtm_signal *Q, *cop;
    vtm_index acc_w, acc_out;
    int on; /* mode: 1 while the demand is above 0 */
} chiller;

static int setup(vtm_comp *c)
{
    chiller *h = api->data(c);
    if (!(h->node = api->node(c, P_NODE)))
        return -1;
    h->Q = api->signal(c, P_Q);
    h->cop = api->signal(c, P_COP);
    h->acc_w = api->account(c, VTM_WORK_IN, NULL);
    h->acc_out = api->account(c, VTM_HEAT_OUT, NULL);
    api->roots(c, 1);
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    chiller *h = api->data(c);
    h->on = api->value(ev, h->Q) > 0;
    return 0;
}

/* The cooling: the demand while on, 0 while off, with its gradient. */
static void cooling(chiller *h, vtm_eval *ev, vtm_dual *Q)
{
    if (h->on)
        api->grad(ev, h->Q, Q);
    else
        vtm_dual_const(Q, 0);
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    chiller *h = api->data(c);
    g[0] = api->value(ev, h->Q);
    if (g[0] == 0)
        g[0] = h->on ? 1e-30 : -1e-30;
}

static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    chiller *h = api->data(c);
    int on = dir[0] ? dir[0] > 0 : api->value(ev, h->Q) > 0 ? 1 : api->value(ev, h->Q) < 0 ? 0 : h->on;
    if (on == h->on)
        return 0;
    h->on = on;
    return 1;
}

static int pattern(vtm_comp *c)
{
    chiller *h = api->data(c);
    api->reserve_signal(c, api->node_info(h->node)->energy_eq, h->Q);
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    chiller *h = api->data(c);
    double Q = h->on ? api->value(ev, h->Q) : 0, cop = api->value(ev, h->cop);
    api->node_heat(ev, h->node, -Q);
    api->account_add(ev, h->acc_w, Q / cop);
    api->account_add(ev, h->acc_out, Q + Q / cop);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    chiller *h = api->data(c);
    vtm_dual Q;
    cooling(h, ev, &Q);
    ev_dual_scale(&Q, -1.0, &Q);
    api->node_heat_jac(ev, h->node, &Q);
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    chiller *h = api->data(c);
    vtm_dual Q, cop;
    cooling(h, ev, &Q);
    api->grad(ev, h->cop, &cop);
    switch (var) {
    case V_Q: *out = Q; break;
    case V_COP: *out = cop; break;
    case V_W: vtm_dual_chain2(out, Q.v / cop.v, 1 / cop.v, &Q, -Q.v / (cop.v * cop.v), &cop); break;
    default: /* V_Q_OUT */
        vtm_dual_chain2(out, Q.v * (1 + 1 / cop.v), 1 + 1 / cop.v, &Q, -Q.v / (cop.v * cop.v), &cop);
    }
}

const vtm_type ev_type_chiller = {
    EV_TYPE_HEAD("chiller"),
    .doc = "chiller: heat taken from a coolant node by the A/C refrigerant, compressor power "
           "from a COP (plugin ev)",
    .equations = "Q = max(demand, 0) from node; W = Q / COP (work_in); Q + W leaves as heat_out",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(chiller),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
    .roots = roots,
    .event = event,
};
