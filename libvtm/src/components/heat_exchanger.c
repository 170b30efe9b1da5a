/*
 * heat_exchanger -- two flow paths exchanging heat by the entrance
 * temperature difference method (seed 001; seed 002 eq. 10).
 *
 *   Q = Gc (T_hot,in - T_cold,in)                                       [W]
 *
 * T_hot,in and T_cold,in are the temperatures of the nodes each side's fluid
 * comes from (upwind); Q is taken from the hot side's downstream node and
 * given to the cold side's downstream node. Gc [W/K] is a quantity, a
 * reference or (usually) a lookup of the two mass flows `hot.m_flow` and
 * `cold.m_flow`. Each side is a flow path with its own resistance law
 * (quadratic c2/c1 or power c/e), so a heat exchanger is two resistances
 * plus the heat flow between them.
 */
#include "comp.h"

enum { P_HOT_FROM, P_HOT_TO, P_HOT_C2, P_HOT_C1, P_HOT_C, P_HOT_E,
       P_COLD_FROM, P_COLD_TO, P_COLD_C2, P_COLD_C1, P_COLD_C, P_COLD_E, P_GC };
enum { V_Q, V_HOT_M, V_COLD_M, V_HOT_DP, V_COLD_DP, V_GC };

static const vtm_param_desc params[] = {
    {"hot.from", VTM_PARAM_NODE, NULL, NULL, "hot side inlet node", NULL},
    {"hot.to", VTM_PARAM_NODE, NULL, NULL, "hot side outlet node", NULL},
    VTM__LAW_PARAMS("hot."),
    {"cold.from", VTM_PARAM_NODE, NULL, NULL, "cold side inlet node", NULL},
    {"cold.to", VTM_PARAM_NODE, NULL, NULL, "cold side outlet node", NULL},
    VTM__LAW_PARAMS("cold."),
    {"Gc", VTM_PARAM_SIGNAL, "W/K", NULL,
     "heat per entrance temperature difference (usually a lookup of hot.m_flow, cold.m_flow)", ">= 0"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"Q", "W", "heat from the hot to the cold side"},
    {"hot.m_flow", "kg/s", "hot side mass flow"},
    {"cold.m_flow", "kg/s", "cold side mass flow"},
    {"hot.dp", "Pa", "hot side pressure drop"},
    {"cold.dp", "Pa", "cold side pressure drop"},
    {"Gc", "W/K", "heat per entrance temperature difference"},
    {0},
};

typedef struct heat_exchanger {
    vtm_branch hot, cold;
    vtm__law hot_law, cold_law;
    const vtm_signal *Gc;
    vtm_index acc;
} heat_exchanger;

static int setup(vtm_comp *c)
{
    heat_exchanger *x = api->data(c);
    int st;
    if ((st = vtm__law_read(c, P_HOT_C2, &x->hot_law)))
        return st;
    if ((st = vtm__law_read(c, P_COLD_C2, &x->cold_law)))
        return st;
    if ((st = api->branch_setup(c, &x->hot, P_HOT_FROM, P_HOT_TO, "hot", 0)))
        return st;
    if ((st = api->branch_setup(c, &x->cold, P_COLD_FROM, P_COLD_TO, "cold", 0)))
        return st;
    api->var_unknown(c, V_HOT_M, x->hot.m);
    api->var_unknown(c, V_COLD_M, x->cold.m);
    x->Gc = api->signal(c, P_GC);
    x->acc = api->account(c, VTM_TRANSFER, NULL);
    return 0;
}

static int pattern(vtm_comp *c)
{
    heat_exchanger *x = api->data(c);
    vtm__law_pattern(c, &x->hot);
    vtm__law_pattern(c, &x->cold);
    const vtm_node *nd[4] = {x->hot.a, x->hot.b, x->cold.a, x->cold.b};
    for (int i = 0; i < 4; i++) {
        vtm_index eq = api->node_info(nd[i])->energy_eq;
        api->reserve_signal(c, eq, x->Gc);
        for (int j = 0; j < 4; j++)
            api->reserve_node(c, eq, nd[j]);
    }
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    heat_exchanger *x = api->data(c);
    y[x->hot.m] = 0;
    y[x->cold.m] = 0;
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    heat_exchanger *x = api->data(c);
    vtm__law_residual(ev, &x->hot, &x->hot_law);
    vtm__law_residual(ev, &x->cold, &x->cold_law);
    double mh = api->branch_m(ev, &x->hot), mc = api->branch_m(ev, &x->cold);
    double Th = api->node_T(ev, vtm__upwind(&x->hot, mh));
    double Tc = api->node_T(ev, vtm__upwind(&x->cold, mc));
    double Q = api->value(ev, x->Gc) * (Th - Tc);
    api->node_heat(ev, mh >= 0 ? x->hot.b : x->hot.a, -Q);
    api->node_heat(ev, mc >= 0 ? x->cold.b : x->cold.a, Q);
    api->account_add(ev, x->acc, Q);
}

static void heat(heat_exchanger *x, vtm_eval *ev, vtm_dual *Q)
{
    double mh = api->branch_m(ev, &x->hot), mc = api->branch_m(ev, &x->cold);
    vtm_node_state sh, sc;
    vtm_dual G, dT;
    api->node_state(ev, vtm__upwind(&x->hot, mh), &sh);
    api->node_state(ev, vtm__upwind(&x->cold, mc), &sc);
    api->grad(ev, x->Gc, &G);
    vtm_dual_lin2(&dT, 1.0, &sh.T, -1.0, &sc.T);
    vtm_dual_mul(Q, &G, &dT);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    heat_exchanger *x = api->data(c);
    vtm__law_jacobian(ev, &x->hot, &x->hot_law);
    vtm__law_jacobian(ev, &x->cold, &x->cold_law);
    double mh = api->branch_m(ev, &x->hot), mc = api->branch_m(ev, &x->cold);
    vtm_dual Q, mQ;
    heat(x, ev, &Q);
    mQ = Q;
    for (int i = 0; i < mQ.n; i++)
        mQ.d[i] = -mQ.d[i];
    api->node_heat_jac(ev, mh >= 0 ? x->hot.b : x->hot.a, &mQ);
    api->node_heat_jac(ev, mc >= 0 ? x->cold.b : x->cold.a, &Q);
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    heat_exchanger *x = api->data(c);
    if (var == V_Q) {
        heat(x, ev, out);
        return;
    }
    if (var == V_GC) {
        api->grad(ev, x->Gc, out);
        return;
    }
    const vtm_branch *br = var == V_HOT_DP ? &x->hot : &x->cold;
    vtm_node_state sa, sb;
    api->node_state(ev, br->a, &sa);
    api->node_state(ev, br->b, &sb);
    vtm_dual_lin2(out, 1.0, &sa.p, -1.0, &sb.p);
}

const vtm_type vtm__type_heat_exchanger = {
    VTM_TYPE_HEAD("heat_exchanger"),
    .doc = "two flow paths exchanging heat by the entrance temperature difference (ETD) method",
    .equations = "Q = Gc (T_hot,in - T_cold,in), from the hot side's downstream node to the cold "
                 "side's; each side: p_from - p_to = resistance law",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(heat_exchanger),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
};
