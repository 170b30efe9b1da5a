/*
 * resistance -- a flow resistance between two fluid nodes (seed 000 eq. 3-4).
 *
 *   p_from - p_to = dp(m),  dp = c2 |q| q + c1 q  (q = m / rho_upwind)
 *                      or   dp = c sign(m) |m|^e
 *                      or   dp = c_q q |m|^e      (seed 000 eq. 3, c |q| m^e:
 *                                                  the air side's density kept)
 *
 * Unknown: m_flow [kg/s], positive from `from` to `to`. The flow carries the
 * upwind node's enthalpy; in a liquid, h = cp T + p/rho, so the friction loss
 * dp*q appears as heat in the downstream node; in an ideal gas h = cp T and
 * the resistance is isenthalpic.
 *
 * Viscosity correction (optional, quadratic law, a medium with a mu table):
 * c1 and c2 hold at T_visc; at the upwind temperature T
 *   dp = c2 r^n |q| q + c1 r q,   r = mu(T) / mu(T_visc)
 * the linear (laminar) part in proportion to viscosity as in Hagen-Poiseuille
 * flow, the quadratic part with the exponent n (0, the default: form losses
 * that do not depend on viscosity; 0.25 for Blasius' turbulent friction).
 */
#include "comp.h"

enum { P_FROM, P_TO, P_C2, P_C1, P_C, P_E, P_CQ, P_T_VISC, P_N_VISC };
enum { V_M_FLOW, V_V_FLOW, V_DP };

static const vtm_param_desc params[] = {
    {"from", VTM_PARAM_NODE, NULL, NULL, "upstream node (positive flow leaves it)", NULL},
    {"to", VTM_PARAM_NODE, NULL, NULL, "downstream node", NULL},
    VTM__LAW_PARAMS(""),
    {"T_visc", VTM_PARAM_QUANTITY, "K", "",
     "viscosity correction: the temperature at which c1 and c2 hold (quadratic law, a medium "
     "with a mu table); c1 scales with mu(T_upwind)/mu(T_visc), c2 with its n_visc power", "> 0"},
    {"n_visc", VTM_PARAM_QUANTITY, "1", "0",
     "exponent of the viscosity ratio on c2 (0: form losses; 0.25: Blasius friction)", ">= 0"},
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
    int visc;              /* 1: viscosity correction */
    double mu_ref, n_visc; /* [Pa*s] mu(T_visc), [1] */
} resistance;

/* The law at the upwind temperature: c1 r, c2 r^n with r = mu(T)/mu_ref
 * (written into *buf); without the correction the law as read. *dr_dT the
 * derivative of r (0 without the correction). */
static const vtm__law *law_at(const resistance *r, vtm_eval *ev, double m, vtm__law *buf,
                              double *r_out, double *dr_dT)
{
    *r_out = 1;
    *dr_dT = 0;
    if (!r->visc)
        return &r->law;
    double dmu, mu = api->medium_prop(r->br.medium, VTM_PROP_MU,
                                      api->node_T(ev, vtm__upwind(&r->br, m)), 0, &dmu);
    double ratio = mu / r->mu_ref;
    *r_out = ratio;
    *dr_dT = dmu / r->mu_ref;
    *buf = r->law;
    buf->c1 *= ratio;
    buf->c2 *= pow(ratio, r->n_visc);
    return buf;
}

static int setup(vtm_comp *c)
{
    resistance *r = api->data(c);
    int st = vtm__law_read(c, P_C2, &r->law);
    if (st)
        return st;
    if ((st = api->branch_setup(c, &r->br, P_FROM, P_TO, NULL, 0)))
        return st;
    api->var_unknown(c, V_M_FLOW, r->br.m);
    r->n_visc = api->quantity(c, P_N_VISC);
    r->visc = api->given(c, P_T_VISC);
    if (!r->visc && api->given(c, P_N_VISC))
        return api->error(c, P_N_VISC, "n_visc is the exponent of the viscosity correction; "
                                       "give T_visc, where c1 and c2 hold");
    if (r->visc) {
        if (r->law.power)
            return api->error(c, P_T_VISC, "the viscosity correction is for the quadratic law "
                                           "(c2, c1)");
        double mu = api->medium_prop(r->br.medium, VTM_PROP_MU, api->quantity(c, P_T_VISC), 0,
                                     NULL);
        if (!(mu > 0))
            return api->error(c, P_T_VISC, "medium %s has no viscosity (a mu column in its "
                                           "table) for the viscosity correction", r->br.medium->name);
        r->mu_ref = mu;
    } else { /* residual(): vtm__law_residual_inline with the law as read */
        vtm__law_element(c, &r->br, &r->law);
    }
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

/* The residual with the viscosity correction: the law at the upwind temperature. */
static __attribute__((noinline)) void residual_visc(resistance *r, vtm_eval *ev)
{
    double ratio, dr;
    vtm__law buf;
    vtm__law_residual(ev, &r->br, law_at(r, ev, api->branch_m(ev, &r->br), &buf, &ratio, &dr));
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    resistance *r = api->data(c);
    if (r->visc)
        residual_visc(r, ev);
    else /* the law as read: no flow to look at first */
        vtm__law_residual_inline(ev, &r->br, &r->law);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    resistance *r = api->data(c);
    double m = api->branch_m(ev, &r->br), ratio, dr;
    vtm__law buf;
    const vtm__law *law = law_at(r, ev, m, &buf, &ratio, &dr);
    vtm__law_jacobian(ev, &r->br, law);
    if (r->visc) { /* dF/dT_up = -(q c1 + f(q) c2 n r^(n-1)) dr/dT */
        vtm_node_state su;
        api->node_state(ev, vtm__upwind(&r->br, m), &su);
        vtm__law u1 = *law, u2 = *law;
        u1.c1 = 1, u1.c2 = 0;
        u2.c1 = 0, u2.c2 = 1;
        double d1, d2, reg = api->regularization(ev);
        double dp1 = vtm__law_dp(&u1, m, su.rho.v, reg, &d1, &d2);
        double dp2 = vtm__law_dp(&u2, m, su.rho.v, reg, &d1, &d2);
        double ddp = (r->law.c1 * dp1 +
                      (r->n_visc > 0 ? r->law.c2 * dp2 * r->n_visc * pow(ratio, r->n_visc - 1) : 0)) * dr;
        api->jac_add_dual(ev, r->br.eq, &su.T, -ddp);
    }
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
    int ok = r->law.vq ? k == P_CQ : r->law.power ? k == P_C : (k == P_C2 || k == P_C1);
    if (!ok)
        return -1;
    if (rq->what != VTM_SENS_RESIDUAL)
        return 0;
    double m = api->branch_m(ev, &r->br), dm, dr, ratio, drt;
    vtm__law buf;
    law_at(r, ev, m, &buf, &ratio, &drt);
    vtm__law unit = r->law;
    unit.c2 = k == P_C2 ? pow(ratio, r->n_visc) : 0; /* dp is linear in c2 r^n and c1 r */
    unit.c1 = k == P_C2 + 1 ? ratio : 0;
    unit.c = 1;
    double rho = vtm__branch_rho(ev, &r->br, vtm__upwind(&r->br, m));
    api->jac_add(ev, r->br.eq, rq->col, -vtm__law_dp(&unit, m, rho, api->regularization(ev), &dm, &dr), 0);
    return 0;
}

const vtm_type vtm__type_resistance = {
    VTM_TYPE_HEAD("resistance"),
    .doc = "flow resistance between two fluid nodes (quadratic, power or volume-mass law)",
    .equations = "p_from - p_to = c2 |q| q + c1 q  (q = m/rho_upwind), or = c sign(m) |m|^e, "
                 "or = c_q q |m|^e (seed 000 eq. 3); "
                 "with T_visc: c2 r^n_visc |q| q + c1 r q, r = mu(T_upwind)/mu(T_visc)",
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
