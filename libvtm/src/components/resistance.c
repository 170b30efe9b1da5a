/*
 * resistance -- a flow resistance between two fluid nodes (seed 000 eq. 3-4).
 *
 *   p_from - p_to = dp(m),  dp = c2 |q| q + c1 q  (q = m / rho_upwind)
 *                      or   dp = c sign(m) |m|^e
 *
 * Unknown: m_flow [kg/s], positive from `from` to `to`. The flow carries the
 * upwind node's enthalpy; in a liquid, h = cp T + p/rho, so the friction loss
 * dp*q appears as heat in the downstream node; in an ideal gas h = cp T and
 * the resistance is isenthalpic.
 */
#include "comp.h"

enum { P_FROM, P_TO, P_C2 };
enum { V_M_FLOW, V_V_FLOW, V_DP };

static const vtm_param_desc params[] = {
    {"from", VTM_PARAM_NODE, NULL, NULL, "upstream node (positive flow leaves it)", NULL},
    {"to", VTM_PARAM_NODE, NULL, NULL, "downstream node", NULL},
    VTM__LAW_PARAMS(""),
    {0},
};

static const vtm_var_desc vars[] = {
    {"m_flow", "kg/s", "mass flow, positive from `from` to `to`"},
    {"V_flow", "m^3/s", "volume flow at the upwind density"},
    {"dp", "Pa", "pressure drop p_from - p_to"},
    {0},
};

typedef struct resistance {
    vtm_branch br;
    vtm__law law;
} resistance;

static int setup(vtm_comp *c)
{
    resistance *r = api->data(c);
    int st = vtm__law_read(c, P_C2, &r->law);
    if (st)
        return st;
    if ((st = api->branch_setup(c, &r->br, P_FROM, P_TO, NULL, 0)))
        return st;
    api->var_unknown(c, V_M_FLOW, r->br.m);
    return 0;
}

static int pattern(vtm_comp *c)
{
    resistance *r = api->data(c);
    vtm__law_pattern(c, &r->br);
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    resistance *r = api->data(c);
    y[r->br.m] = 0;
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    resistance *r = api->data(c);
    vtm__law_residual(ev, &r->br, &r->law);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    resistance *r = api->data(c);
    vtm__law_jacobian(ev, &r->br, &r->law);
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    resistance *r = api->data(c);
    vtm_node_state sa, sb;
    double m = api->branch_m(ev, &r->br);
    api->node_state(ev, r->br.a, &sa);
    api->node_state(ev, r->br.b, &sb);
    if (var == V_DP) {
        vtm_dual_lin2(out, 1.0, &sa.p, -1.0, &sb.p);
    } else { /* V_flow = m / rho_up */
        const vtm_dual *rho = m >= 0 ? &sa.rho : &sb.rho;
        vtm_dual dm;
        vtm_dual_var(&dm, m, r->br.m);
        vtm_dual_chain2(out, m / rho->v, 1.0 / rho->v, &dm, -m / (rho->v * rho->v), rho);
    }
}

/* F = p_a - p_b - dp(m) with dp linear in c2 and c1 (quadratic law) or in c
 * (power law): dF/dpar = -dp(m) of the law with that coefficient 1, the others 0. */
static int sens(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    resistance *r = api->data(c);
    int k = rq->param;
    int ok = r->law.power ? k == P_C2 + 2 : (k == P_C2 || k == P_C2 + 1);
    if (!ok)
        return -1;
    if (rq->what != VTM_SENS_RESIDUAL)
        return 0;
    vtm__law unit = r->law;
    unit.c2 = k == P_C2;
    unit.c1 = k == P_C2 + 1;
    unit.c = 1;
    double m = api->branch_m(ev, &r->br), dm, dr;
    double rho = vtm__branch_rho(ev, &r->br, vtm__upwind(&r->br, m));
    api->jac_add(ev, r->br.eq, rq->col, -vtm__law_dp(&unit, m, rho, api->regularization(ev), &dm, &dr), 0);
    return 0;
}

const vtm_type vtm__type_resistance = {
    VTM_TYPE_HEAD("resistance"),
    .doc = "flow resistance between two fluid nodes (quadratic or power law)",
    .equations = "p_from - p_to = c2 |q| q + c1 q  (q = m/rho_upwind), or = c sign(m) |m|^e",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(resistance),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
    .param_sens = sens,
};
