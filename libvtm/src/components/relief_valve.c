/*
 * relief_valve -- a pressure relief (or pressure-regulating) valve: closed
 * to its leakage below a set pressure difference, opening in proportion
 * above it (seed 002 section 3, fuel circuit: "the excessive fuel returns to
 * the fuel tank after depressurized through a relief valve (RF)").
 *
 *   dp = (k / L) q                      dp <= p_set   (closed: leakage)
 *   dp = p_set (1 - L) + k q            dp >  p_set   (open)
 *
 * dp = p_from - p_to [Pa], q = m / rho_upwind [m^3/s]; p_set > 0 [Pa] the
 * cracking pressure difference, k > 0 [Pa*s/m^3] the override (the rise of
 * dp per volume flow once open: dp = p_set + k (q - q_set)), L the leakage
 * (0 < L < 1, default 1e-4): closed, the valve passes L times the flow it
 * would pass open at the same dp above p_set. The law is continuous (both
 * give p_set at q_set = L p_set / k) and monotone; reversed flow (dp < 0)
 * finds it closed, a check valve passing only its leakage. The fluid keeps
 * its enthalpy (h = cp T + p/rho for a liquid), so the throttling heats it by
 * dp / (rho cp), as for every resistance.
 *
 * Unknown: m_flow [kg/s], positive from `from` to `to`. Modes: closed and
 * open, switched exactly at the root g = dp - p_set.
 */
#include "comp.h"

enum { P_FROM, P_TO, P_SET, P_K, P_LEAK };
enum { V_M_FLOW, V_DP, V_V_FLOW, V_OPEN };

static const vtm_param_desc params[] = {
    {"from", VTM_PARAM_NODE, NULL, NULL, "upstream node (the pressure it relieves)", NULL},
    {"to", VTM_PARAM_NODE, NULL, NULL, "downstream node (the return)", NULL},
    {"p_set", VTM_PARAM_QUANTITY, "Pa", NULL,
     "cracking pressure difference p_from - p_to at which it opens", "> 0"},
    {"k", VTM_PARAM_QUANTITY, "Pa*s/m^3", NULL,
     "override while open: dp = p_set + k (q - q_set)", "> 0"},
    {"leakage", VTM_PARAM_QUANTITY, "1", "1e-4",
     "closed, it passes this fraction of the flow of its open law's slope: dp = (k / L) q",
     "(0, 1)"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"m_flow", "kg/s", "mass flow, positive from `from` to `to`"},
    {"dp", "Pa", "pressure drop p_from - p_to"},
    {"V_flow", "m^3/s", "volume flow at the upwind density"},
    {"open", "1", "1 while open (dp > p_set), else 0"},
    {0},
};

typedef struct relief_valve {
    vtm_branch br;
    double p_set, k, L; /* [Pa], [Pa*s/m^3], [1] */
    int open;
} relief_valve;

static int setup(vtm_comp *c)
{
    relief_valve *v = api->data(c);
    v->p_set = api->quantity(c, P_SET);
    v->k = api->quantity(c, P_K);
    v->L = api->quantity(c, P_LEAK);
    int st = api->branch_setup(c, &v->br, P_FROM, P_TO, NULL, 0);
    if (st)
        return st;
    api->var_unknown(c, V_M_FLOW, v->br.m);
    api->roots(c, 1);
    return 0;
}

static int pattern(vtm_comp *c)
{
    vtm__law_pattern(c, &((relief_valve *)api->data(c))->br);
    return 0;
}

/* The law's pressure drop at volume flow q, and its slope d(dp)/dq. */
static double law(const relief_valve *v, double q, double *slope)
{
    if (v->open) {
        *slope = v->k;
        return v->p_set * (1 - v->L) + v->k * q;
    }
    *slope = v->k / v->L;
    return *slope * q;
}

static double drop(vtm_eval *ev, const relief_valve *v)
{
    return api->node_p(ev, v->br.a) - api->node_p(ev, v->br.b);
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    relief_valve *v = api->data(c);
    y[v->br.m] = 0;
    v->open = drop(ev, v) > v->p_set;
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    relief_valve *v = api->data(c);
    double m = api->branch_m(ev, &v->br), sl;
    double rho = vtm__branch_rho(ev, &v->br, vtm__upwind(&v->br, m));
    api->res_add(ev, v->br.eq, drop(ev, v) - law(v, m / rho, &sl));
    api->branch_residual(ev, &v->br, 0);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    relief_valve *v = api->data(c);
    double m = api->branch_m(ev, &v->br), sl;
    vtm_node_state sa, sb;
    api->node_state(ev, v->br.a, &sa);
    api->node_state(ev, v->br.b, &sb);
    const vtm_dual *rho = m >= 0 ? &sa.rho : &sb.rho;
    double q = m / rho->v;
    law(v, q, &sl);
    api->jac_add_dual(ev, v->br.eq, &sa.p, 1.0);
    api->jac_add_dual(ev, v->br.eq, &sb.p, -1.0);
    api->jac_add(ev, v->br.eq, v->br.m, -sl / rho->v, 0);
    if (rho->n) /* d(dp)/d(rho) = -sl q / rho */
        api->jac_add_dual(ev, v->br.eq, rho, sl * q / rho->v);
    api->branch_jacobian(ev, &v->br, NULL);
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    relief_valve *v = api->data(c);
    vtm_node_state sa, sb;
    api->node_state(ev, v->br.a, &sa);
    api->node_state(ev, v->br.b, &sb);
    if (var == V_DP) {
        vtm_dual_lin2(out, 1.0, &sa.p, -1.0, &sb.p);
    } else if (var == V_OPEN) {
        vtm_dual_const(out, v->open);
    } else { /* V_V_FLOW */
        double m = api->branch_m(ev, &v->br);
        const vtm_dual *rho = m >= 0 ? &sa.rho : &sb.rho;
        vtm_dual dm;
        vtm_dual_var(&dm, m, v->br.m);
        vtm_dual_chain2(out, m / rho->v, 1.0 / rho->v, &dm, -m / (rho->v * rho->v), rho);
    }
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    relief_valve *v = api->data(c);
    g[0] = vtm__tie(drop(ev, v) - v->p_set, v->open ? 1 : -1);
}

static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    relief_valve *v = api->data(c);
    double g = drop(ev, v) - v->p_set;
    int open = dir[0] ? dir[0] > 0 : g > 0 ? 1 : g < 0 ? 0 : v->open;
    return vtm__set_mode(&v->open, open);
}

/* F = dp - law(q): closed dF/dk = -q / L, dF/dL = k q / L^2; open dF/dp_set =
 * -(1 - L), dF/dk = -q, dF/dL = p_set. */
static int sens(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    relief_valve *v = api->data(c);
    int p = rq->param;
    if (p != P_SET && p != P_K && p != P_LEAK)
        return -1;
    if (rq->what != VTM_SENS_RESIDUAL)
        return 0;
    double m = api->branch_m(ev, &v->br);
    double q = m / vtm__branch_rho(ev, &v->br, vtm__upwind(&v->br, m)), d;
    if (v->open)
        d = p == P_SET ? -(1 - v->L) : p == P_K ? -q : v->p_set;
    else
        d = p == P_SET ? 0 : p == P_K ? -q / v->L : v->k * q / (v->L * v->L);
    api->jac_add(ev, v->br.eq, rq->col, d, 0);
    return 0;
}

const vtm_type vtm__type_relief_valve = {
    VTM_TYPE_HEAD("relief_valve"),
    .doc = "relief valve: leakage below a set pressure difference, opening in proportion above",
    .equations = "dp = (k / L) q while dp <= p_set (closed, and for reversed flow); "
                 "dp = p_set (1 - L) + k q above (open); dp = p_from - p_to, q = m/rho_upwind",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(relief_valve),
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
