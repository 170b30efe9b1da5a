/*
 * heat_source, conductor -- heat flows between nodes.
 *
 * heat_source   Q [W] into `node` (a volume's fluid, a thermal mass; on a
 *               fixed temperature or boundary it leaves the model again).
 *               Counted as heat_in.
 * conductor     Q = G (T_a - T_b) [W] from a to b, G [W/K] (may be a
 *               reference or lookup). Shown as a transfer.
 */
#include "comp.h"

/* ---- heat_source ------------------------------------------------------------- */

static const vtm_param_desc source_params[] = {
    {"node", VTM_PARAM_NODE, NULL, NULL, "node receiving the heat", NULL},
    {"Q", VTM_PARAM_SIGNAL, "W", NULL, "heat flow into the node", NULL},
    {0},
};
static const vtm_var_desc source_vars[] = {
    {"Q", "W", "heat flow into the node"},
    {0},
};

typedef struct heat_source {
    vtm_node *node;
    const vtm_signal *Q;
    vtm_index acc;
} heat_source;

static int source_setup(vtm_comp *c)
{
    heat_source *h = api->data(c);
    h->node = api->node(c, 0);
    if (!h->node)
        return -1;
    h->Q = api->signal(c, 1);
    h->acc = api->account(c, VTM_HEAT_IN, NULL);
    return 0;
}

static int source_pattern(vtm_comp *c)
{
    heat_source *h = api->data(c);
    api->reserve_signal(c, api->node_info(h->node)->energy_eq, h->Q);
    return 0;
}

static void source_residual(vtm_comp *c, vtm_eval *ev)
{
    heat_source *h = api->data(c);
    double Q = api->value(ev, h->Q);
    api->node_heat(ev, h->node, Q);
    api->account_add(ev, h->acc, Q);
}

static void source_jacobian(vtm_comp *c, vtm_eval *ev)
{
    heat_source *h = api->data(c);
    vtm_dual dQ;
    api->grad(ev, h->Q, &dQ);
    api->node_heat_jac(ev, h->node, &dQ);
}

static void source_derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    heat_source *h = api->data(c);
    api->grad(ev, h->Q, out);
}

const vtm_type vtm__type_heat_source = {
    VTM_TYPE_HEAD("heat_source"),
    .doc = "heat flow into a node (engine heat rejection, retarder, battery losses)",
    .equations = "Q into node",
    .params = source_params,
    .vars = source_vars,
    .instance_size = sizeof(heat_source),
    .setup = source_setup,
    .pattern = source_pattern,
    .residual = source_residual,
    .jacobian = source_jacobian,
    .derive = source_derive,
};

/* ---- conductor ---------------------------------------------------------------- */

static const vtm_param_desc cond_params[] = {
    {"a", VTM_PARAM_NODE, NULL, NULL, "first node", NULL},
    {"b", VTM_PARAM_NODE, NULL, NULL, "second node", NULL},
    {"G", VTM_PARAM_SIGNAL, "W/K", NULL, "thermal conductance", ">= 0"},
    {0},
};
static const vtm_var_desc cond_vars[] = {
    {"Q", "W", "heat flow from a to b"},
    {0},
};

typedef struct conductor {
    vtm_node *a, *b;
    const vtm_signal *G;
    vtm_index acc;
    const double *G_c;       /* where G keeps its value when it is a constant, else NULL */
    vtm_index Ta, Tb, ea, eb; /* an internal node's T unknown and energy equation, else -1 */
} conductor;

static int cond_setup(vtm_comp *c)
{
    conductor *k = api->data(c);
    k->a = api->node(c, 0);
    if (!k->a)
        return -1;
    k->b = api->node(c, 1);
    if (!k->b)
        return -1;
    if (k->a == k->b)
        return api->error(c, 1, "a and b are the same node");
    k->G = api->signal(c, 2);
    k->acc = api->account(c, VTM_TRANSFER, NULL);
    k->G_c = api->signal_constant(k->G);
    const vtm_node_def *da = api->node_info(k->a), *db = api->node_info(k->b);
    k->Ta = da->external ? -1 : da->T;
    k->ea = da->external ? -1 : da->energy_eq;
    k->Tb = db->external ? -1 : db->T;
    k->eb = db->external ? -1 : db->energy_eq;
    return 0;
}

static int cond_pattern(vtm_comp *c)
{
    conductor *k = api->data(c);
    const vtm_node *nd[2] = {k->a, k->b};
    for (int i = 0; i < 2; i++) {
        vtm_index eq = api->node_info(nd[i])->energy_eq;
        api->reserve_node(c, eq, k->a);
        api->reserve_node(c, eq, k->b);
        api->reserve_signal(c, eq, k->G);
    }
    return 0;
}

/* An internal node's T and a finite heat through the frame (F[energy] -= Q
 * as node_heat does it); an external node's, or a heat that is not finite,
 * through the host, which routes it to the accounts or names it. */
static void cond_residual(vtm_comp *c, vtm_eval *ev)
{
    conductor *k = api->data(c);
    const vtm_frame *fr = api->frame(ev);
    double G = k->G_c ? *k->G_c : api->value(ev, k->G);
    double Ta = k->Ta >= 0 ? fr->y[k->Ta] : api->node_T(ev, k->a);
    double Tb = k->Tb >= 0 ? fr->y[k->Tb] : api->node_T(ev, k->b);
    double Q = G * (Ta - Tb);
    if (k->ea >= 0 && fr->F && Q - Q == 0) /* finite: else node_heat names it */
        fr->F[k->ea] += Q;                /* F -= -Q */
    else
        api->node_heat(ev, k->a, -Q);
    if (k->eb >= 0 && fr->F && Q - Q == 0)
        fr->F[k->eb] -= Q;
    else
        api->node_heat(ev, k->b, Q);
    api->account_add(ev, k->acc, Q);
}

static void cond_Q(conductor *k, vtm_eval *ev, vtm_dual *Q)
{
    vtm_node_state sa, sb;
    vtm_dual G, dT;
    api->node_state(ev, k->a, &sa);
    api->node_state(ev, k->b, &sb);
    api->grad(ev, k->G, &G);
    vtm_dual_lin2(&dT, 1.0, &sa.T, -1.0, &sb.T);
    vtm_dual_mul(Q, &G, &dT);
}

static void cond_jacobian(vtm_comp *c, vtm_eval *ev)
{
    conductor *k = api->data(c);
    vtm_dual Q, mQ;
    cond_Q(k, ev, &Q);
    mQ = Q;
    for (int i = 0; i < mQ.n; i++)
        mQ.d[i] = -mQ.d[i];
    api->node_heat_jac(ev, k->a, &mQ);
    api->node_heat_jac(ev, k->b, &Q);
}

static void cond_derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    cond_Q(api->data(c), ev, out);
}

const vtm_type vtm__type_conductor = {
    VTM_TYPE_HEAD("conductor"),
    .doc = "thermal conductance between two nodes",
    .equations = "Q = G (T_a - T_b) from a to b",
    .params = cond_params,
    .vars = cond_vars,
    .instance_size = sizeof(conductor),
    .setup = cond_setup,
    .pattern = cond_pattern,
    .residual = cond_residual,
    .jacobian = cond_jacobian,
    .derive = cond_derive,
};
