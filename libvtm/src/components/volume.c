/*
 * volume -- a control volume of liquid or ideal gas (seed 000 eq. 1-2).
 *
 * Liquid (incompressible, constant rho and cp):
 *   energy  (rho V cp + C_wall) dT/dt = sum(H_in) - sum(H_out) + Q       [W]
 *   mass    0 = sum(m_in) - sum(m_out), or p = p0 on the loop's reference
 * with H = m h_upwind, h = cp T + p/rho. Unknowns T (differential), p
 * (algebraic).
 *
 * Ideal gas (p = rho R T, R = 8.314462618/M, u = cv T = (cp - R) T):
 *   mass    V (dp/dt / (R T) - p dT/dt / (R T^2)) = sum(m_in) - sum(m_out)
 *   energy  V (cp/R - 1) dp/dt + C_wall dT/dt = sum(H_in) - sum(H_out) + Q
 * since the stored energy is m cv T = p V (cp/R - 1). h = cp T. Unknowns p
 * and T (both differential).
 *
 * Q is `heat` (W into the fluid, may be a reference) plus whatever heat
 * exchangers and conductors give the node.
 *
 * A medium with property tables of T (docs/guide.md, Media) replaces cp T by
 * e(T), the exact integral of its piecewise-linear cp(T) from 0 K:
 *   liquid  (rho V cp(T) + C_wall) dT/dt = ...,   stored rho V e(T) + C_wall T,
 *           with rho the medium's reference density rho(T_ref): the mass of a
 *           volume is constant and mass balances exactly; rho(T) is the
 *           density of volume flows (resistance laws, pumps, flow sources);
 *   gas     E = m u(T), m = p V/(R T), u = e(T) - R T:
 *           dE/dt = u dm/dt + m cv(T) dT/dt, cv = cp(T) - R,
 *           written  a(T) dp/dt + b(T, p) dT/dt + C_wall dT/dt
 *           with a = V u/(R T), b = p V (cv T - u)/(R T^2).
 * h = e(T) + p/rho (liquid), e(T) (gas) at the node, so what one node's
 * energy equation loses another gains and the stored energy changes by
 * exactly the integrated equation: the balance closes to solver tolerance.
 */
#include "comp.h"

enum { P_MEDIUM, P_V, P_T0, P_REFERENCE, P_P0, P_C_WALL, P_HEAT };
enum { V_T, V_P, V_M, V_HEAT };

static const vtm_param_desc params[] = {
    {"medium", VTM_PARAM_MEDIUM, NULL, NULL, "the fluid (a name in media:)", NULL},
    {"V", VTM_PARAM_QUANTITY, "m^3", NULL, "volume", "> 0"},
    {"T0", VTM_PARAM_QUANTITY, "K", NULL, "initial temperature", "> 0"},
    {"reference", VTM_PARAM_BOOL, NULL, "false",
     "liquid: this node fixes its closed loop's pressure at p0", NULL},
    {"p0", VTM_PARAM_QUANTITY, "Pa", "101325", "initial (gas) or reference (liquid) pressure (absolute)", "> 0"},
    {"C_wall", VTM_PARAM_QUANTITY, "J/K", "0", "heat capacity of the wall, lumped with the fluid", ">= 0"},
    {"heat", VTM_PARAM_SIGNAL, "W", "0", "heat into the fluid", NULL},
    {0},
};

static const vtm_var_desc vars[] = {
    {"T", "K", "temperature"},
    {"p", "Pa", "pressure"},
    {"m", "kg", "mass of fluid"},
    {"heat", "W", "the `heat` input"},
    {0},
};

typedef struct volume {
    const vtm_medium *md;
    double V, T0, p0, C_wall; /* [m^3], [K], [Pa], [J/K] */
    int gas, reference;
    vtm_index T, p, e_energy, e_mass, acc_heat;
    const vtm_signal *heat;
    const double *heat_c; /* where `heat` keeps its value when it is a constant, else NULL */
    int plain;            /* a liquid of constant properties: energy C dT/dt - Q, */
    double C;             /* C = rho V cp + C_wall [J/K] */
    int leaf;             /* plain, heat_c, no reference, no account: residual_frame's case */
    vtm__cap cap;         /* plain, heat_c, no reference: jacobian's one entry (law.h) */
    vtm__leaf lf;         /* the leaf case for the host's pass (vtm__energy_leaf) */
} volume;

/* A liquid's cp(T) and dcp/dT (the constant and 0 for a constant medium). */
static double liquid_cp(const volume *v, double T, double *dcp)
{
    if (!v->md->table) {
        if (dcp)
            *dcp = 0;
        return v->md->cp;
    }
    return api->medium_prop(v->md, VTM_PROP_CP, T, 0, dcp);
}

/* A table gas's energy equation dE/dt = a dp/dt + b dT/dt and the partials of
 * a and b (see the top of the file). */
typedef struct gas_coef {
    double a, b, da_dT, db_dT, db_dp;
} gas_coef;

static void gas_energy(const volume *v, double T, double p, gas_coef *g)
{
    double R = v->md->R, V = v->V, cp, dcp;
    double e = api->medium_prop(v->md, VTM_PROP_H, T, 0, &cp);
    api->medium_prop(v->md, VTM_PROP_CP, T, 0, &dcp);
    double u = e - R * T, cv = cp - R, w = cv * T - u; /* w = T^2 d(u/T)/dT */
    g->a = V * u / (R * T);
    g->da_dT = V * w / (R * T * T);
    g->b = p * V * w / (R * T * T);
    g->db_dp = V * w / (R * T * T);
    /* dw/dT = dcp T */
    g->db_dT = p * V / R * (dcp / T - 2 * w / (T * T * T));
}

static int setup(vtm_comp *c)
{
    volume *v = api->data(c);
    v->md = api->medium(c, P_MEDIUM);
    v->V = api->quantity(c, P_V);
    v->T0 = api->quantity(c, P_T0);
    v->p0 = api->quantity(c, P_P0);
    v->C_wall = api->quantity(c, P_C_WALL);
    v->reference = api->flag(c, P_REFERENCE);
    v->gas = v->md->kind == VTM_IDEAL_GAS;
    v->heat = api->signal(c, P_HEAT);
    v->heat_c = api->signal_constant(v->heat);
    v->plain = !v->gas && !v->md->table;
    v->C = v->md->rho * v->V * v->md->cp + v->C_wall; /* the residual's sum, bit for bit */
    if (v->gas && v->reference)
        return api->error(c, P_REFERENCE, "a gas volume has its own pressure state; "
                                          "reference is for liquids");
    v->T = api->unknown(c, "T", 1);
    v->p = api->unknown(c, "p", v->gas);
    v->e_energy = api->equation(c, "energy");
    v->e_mass = api->equation(c, v->reference ? "reference_pressure" : "mass");
    api->var_unknown(c, V_T, v->T);
    api->var_unknown(c, V_P, v->p);
    vtm_node_def nd = {.kind = VTM_NODE_FLUID, .medium = v->md, .T = v->T, .p = v->p,
                       .energy_eq = v->e_energy, .mass_eq = v->e_mass, .reference = v->reference};
    if (!api->node_define(c, &nd))
        return -1;
    v->acc_heat = -1;
    if (api->given(c, P_HEAT))
        v->acc_heat = api->account(c, VTM_HEAT_IN, NULL);
    v->leaf = v->plain && v->heat_c && !v->reference && v->acc_heat < 0;
    if (v->plain && v->heat_c && !v->reference) { /* jacobian adds the one entry then */
        v->cap = (vtm__cap){.eq = v->e_energy, .u = v->T, .rho = &v->md->rho, .cp = &v->md->cp,
                            .V = &v->V, .C_wall = &v->C_wall};
        vtm__capacity_element(c, &v->cap);
    }
    if (v->leaf) { /* residual_frame's case, which the host may add itself */
        v->lf = (vtm__leaf){.T = v->T, .eq = v->e_energy, .C = v->C, .heat = v->heat_c};
        vtm__energy_leaf(c, &v->lf);
    }
    return 0;
}

static int pattern(vtm_comp *c)
{
    volume *v = api->data(c);
    api->reserve(c, v->e_energy, v->T);
    api->reserve_signal(c, v->e_energy, v->heat);
    if (v->gas) {
        api->reserve(c, v->e_energy, v->p);
        api->reserve(c, v->e_mass, v->p);
        api->reserve(c, v->e_mass, v->T);
    } else if (v->reference) {
        api->reserve(c, v->e_mass, v->p);
    }
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    volume *v = api->data(c);
    y[v->T] = v->T0;
    y[v->p] = v->p0;
    return 0;
}

static void residual_general(volume *v, vtm_eval *ev) __attribute__((noinline));

/* The common case, a liquid of constant properties with a constant heat (a
 * number, read where it is kept), no account and no reference, as a leaf
 * function: no host call, its term added straight into F when it is finite.
 * Anything else, before it adds a term, goes to residual_general, which adds
 * the same sums through the host table (and reports what is wrong). */
static void residual_frame(vtm_comp *c, vtm_eval *ev, void *data, const vtm_frame *fr)
{
    (void)c;
    volume *v = data;
    if (v->leaf && fr->F) {
        double T = fr->y[v->T];
        double e = v->C * fr->yp[v->T] - *v->heat_c;
        if (T > 0 && e - e == 0) {
            fr->F[v->e_energy] += e;
            return;
        }
    }
    residual_general(v, ev);
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    residual_frame(c, ev, api->data(c), api->frame(ev));
}

static void residual_general(volume *v, vtm_eval *ev)
{
    const vtm_frame *fr = api->frame(ev);
    const double *y = fr->y, *yp = fr->yp;
    double Q = v->heat_c ? *v->heat_c : api->value(ev, v->heat);
    double T = y[v->T], p = y[v->p];
    if (!(T > 0))
        api->invalid(ev, "temperature %g K is not above absolute zero", T);
    if (v->plain) {
        vtm_frame_add(api, fr, ev, v->e_energy, v->C * yp[v->T] - Q);
        if (v->reference)
            vtm_frame_add(api, fr, ev, v->e_mass, p - v->p0);
        if (v->acc_heat >= 0)
            api->account_add(ev, v->acc_heat, Q);
        return;
    }
    if (v->gas && !(p > 0))
        api->invalid(ev, "gas pressure %g Pa is not positive", p);
    if (v->gas) {
        double R = v->md->R;
        if (v->md->table) {
            gas_coef gc;
            gas_energy(v, T, p, &gc);
            api->res_add(ev, v->e_energy, gc.a * yp[v->p] + (gc.b + v->C_wall) * yp[v->T] - Q);
        } else {
            api->res_add(ev, v->e_energy, v->V * (v->md->cp / R - 1) * yp[v->p] + v->C_wall * yp[v->T] - Q);
        }
        api->res_add(ev, v->e_mass, v->V * (yp[v->p] / (R * T) - p * yp[v->T] / (R * T * T)));
    } else {
        double cp = liquid_cp(v, T, NULL);
        api->res_add(ev, v->e_energy, (v->md->rho * v->V * cp + v->C_wall) * yp[v->T] - Q);
        if (v->reference)
            api->res_add(ev, v->e_mass, p - v->p0);
    }
    if (v->acc_heat >= 0)
        api->account_add(ev, v->acc_heat, Q);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    volume *v = api->data(c);
    const double *y = api->y(ev), *yp = api->yp(ev);
    vtm_dual dQ;
    api->grad(ev, v->heat, &dQ);
    api->jac_add_dual(ev, v->e_energy, &dQ, -1.0);
    if (v->gas) {
        double R = v->md->R, T = y[v->T], p = y[v->p];
        if (v->md->table) {
            gas_coef gc;
            gas_energy(v, T, p, &gc);
            api->jac_add(ev, v->e_energy, v->p, gc.db_dp * yp[v->T], gc.a);
            api->jac_add(ev, v->e_energy, v->T, gc.da_dT * yp[v->p] + gc.db_dT * yp[v->T],
                         gc.b + v->C_wall);
        } else {
            api->jac_add(ev, v->e_energy, v->p, 0, v->V * (v->md->cp / R - 1));
            api->jac_add(ev, v->e_energy, v->T, 0, v->C_wall);
        }
        api->jac_add(ev, v->e_mass, v->p, -v->V * yp[v->T] / (R * T * T), v->V / (R * T));
        api->jac_add(ev, v->e_mass, v->T,
                     v->V * (-yp[v->p] / (R * T * T) + 2 * p * yp[v->T] / (R * T * T * T)),
                     -v->V * p / (R * T * T));
    } else {
        double dcp, cp = liquid_cp(v, y[v->T], &dcp);
        api->jac_add(ev, v->e_energy, v->T, v->md->rho * v->V * dcp * yp[v->T],
                     v->md->rho * v->V * cp + v->C_wall);
        if (v->reference)
            api->jac_add(ev, v->e_mass, v->p, 1.0, 0);
    }
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    volume *v = api->data(c);
    const double *y = api->y(ev);
    if (var == V_HEAT) {
        api->grad(ev, v->heat, out);
        return;
    }
    /* V_M */
    if (!v->gas) {
        vtm_dual_const(out, v->md->rho * v->V);
        return;
    }
    double R = v->md->R, T = y[v->T], p = y[v->p], m = p * v->V / (R * T);
    vtm_dual dp, dT;
    vtm_dual_var(&dp, p, v->p);
    vtm_dual_var(&dT, T, v->T);
    vtm_dual_chain2(out, m, m / p, &dp, -m / T, &dT);
}

static double stored(vtm_comp *c, vtm_eval *ev)
{
    volume *v = api->data(c);
    const double *y = api->y(ev);
    double T = y[v->T];
    if (v->md->table) { /* m e(T) (liquid), m (e(T) - R T) (gas): the integral of cp(T) */
        double e = api->medium_prop(v->md, VTM_PROP_H, T, 0, NULL);
        if (v->gas)
            return y[v->p] * v->V / (v->md->R * T) * (e - v->md->R * T) + v->C_wall * T;
        return v->md->rho * v->V * e + v->C_wall * T;
    }
    if (v->gas)
        return y[v->p] * v->V * (v->md->cp / v->md->R - 1) + v->C_wall * T;
    return (v->md->rho * v->V * v->md->cp + v->C_wall) * T;
}

/* dF/dV, dF/dC_wall from the accumulation terms; p = p0 of a reference;
 * T(0) = T0, p(0) = p0; the derived mass m = rho V (liquid), p V/(R T) (gas). */
static int sens(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    volume *v = api->data(c);
    int p = rq->param;
    if (p != P_V && p != P_T0 && p != P_P0 && p != P_C_WALL)
        return -1;
    if (rq->what == VTM_SENS_INIT) {
        if (p == P_T0)
            rq->dy0[v->T] = 1.0;
        else if (p == P_P0)
            rq->dy0[v->p] = 1.0;
        return 0;
    }
    if (rq->what == VTM_SENS_QUERY)
        return 0;
    const double *y = api->y(ev), *yp = api->yp(ev);
    double R = v->md->R, T = y[v->T], pr = y[v->p];
    if (rq->what == VTM_SENS_DERIVED) {
        if (rq->var == V_M && p == P_V)
            vtm_dual_add(rq->out, rq->col, v->gas ? pr / (R * T) : v->md->rho);
        return 0;
    }
    if (p == P_C_WALL)
        api->jac_add(ev, v->e_energy, rq->col, yp[v->T], 0);
    else if (p == P_V && v->gas) {
        if (v->md->table) { /* a and b are proportional to V */
            gas_coef gc;
            gas_energy(v, T, pr, &gc);
            api->jac_add(ev, v->e_energy, rq->col, (gc.a * yp[v->p] + gc.b * yp[v->T]) / v->V, 0);
        } else {
            api->jac_add(ev, v->e_energy, rq->col, (v->md->cp / R - 1) * yp[v->p], 0);
        }
        api->jac_add(ev, v->e_mass, rq->col, yp[v->p] / (R * T) - pr * yp[v->T] / (R * T * T), 0);
    } else if (p == P_V)
        api->jac_add(ev, v->e_energy, rq->col, v->md->rho * liquid_cp(v, T, NULL) * yp[v->T], 0);
    else if (p == P_P0 && v->reference)
        api->jac_add(ev, v->e_mass, rq->col, -1.0, 0);
    return 0;
}

const vtm_type vtm__type_volume = {
    VTM_TYPE_HEAD("volume"),
    .doc = "control volume of liquid (T state, algebraic p) or ideal gas (p and T states)",
    .equations = "liquid: (rho V cp + C_wall) dT/dt = sum H_in - sum H_out + Q, sum m = 0 (or p = p0); "
                 "gas: V (cp/R - 1) dp/dt + C_wall dT/dt = sum H_in - sum H_out + Q, "
                 "V d(p/(R T))/dt = sum m",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(volume),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
    .stored = stored,
    .param_sens = sens,
    .residual_frame = residual_frame,
};
