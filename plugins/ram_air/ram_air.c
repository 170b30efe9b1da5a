/*
 * ram_air -- a libvtm plugin: the air intake of a moving vehicle, where the
 * wind builds up pressure at the grille (seed 000 eq. 7) and the intake
 * resists the flow (seed 000 eq. 3).
 *
 *   p_to - p_from = CD rho_in/2 |v| v - c sign(m) |m|^e            [Pa]
 *
 * v [m/s] is the vehicle (or wind) speed, usually a reference to a drive
 * cycle input; rho_in the density of the upwind node (the ambient boundary
 * in forward flow), blended between the two nodes within |m| < d (a cubic
 * step in m) so that the rise stays continuous when the flow reverses: the
 * ram term does not vanish at m = 0 and the upwind node swaps there; m [kg/s] the mass flow from `from` (ambient) to `to`
 * (the first air volume behind the grille). |m|^e sign(m) is regularised as
 * m (m^2 + d^2)^((e-1)/2) with d = 1e-3 kg/s so the slope at zero flow stays
 * finite. The ram pressure does no shaft work: for an ideal gas h = cp T, so
 * the intake is isenthalpic and the energy balance needs nothing more.
 *
 * This file is the worked example of a plugin: it sees libvtm only through
 * the host table passed to vtm_plugin_init (vtm/vtm_plugin.h) and registers
 * its type the same way the built-ins do. Steps for a new type:
 *   1. list the parameters and variables (the descriptor drives the parser,
 *      `vtm check`, `vtm types` and the docs);
 *   2. setup: read parameters, declare unknowns, equations (here through
 *      branch_setup, which owns the mass flow and the momentum equation);
 *   3. pattern: reserve every Jacobian entry you will touch;
 *   4. residual and jacobian: add terms and partial derivatives;
 *   5. derive: any variable that is not an unknown;
 *   6. export vtm_plugin_init and register the type.
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "vtm/vtm_plugin.h"

static const vtm_api *api;

VTM_PLUGIN_DECLARE_ABI;

#define M_SMALL 1e-3 /* [kg/s] regularisation of |m|^e near zero flow */

enum { P_FROM, P_TO, P_SPEED, P_CD, P_C, P_E, P_CQ };
enum { V_M_FLOW, V_DP, V_RAM };

static const vtm_param_desc params[] = {
    {"from", VTM_PARAM_NODE, NULL, NULL, "ambient node (a gas boundary)", NULL},
    {"to", VTM_PARAM_NODE, NULL, NULL, "the air volume behind the grille", NULL},
    {"speed", VTM_PARAM_SIGNAL, "m/s", NULL, "vehicle speed through the air", NULL},
    {"CD", VTM_PARAM_QUANTITY, "1", NULL, "pressure build-up coefficient", NULL},
    {"c", VTM_PARAM_QUANTITY, "1", "0", "intake loss coefficient: c sign(m) |m|^e [Pa, kg/s]", NULL},
    {"e", VTM_PARAM_QUANTITY, "1", "2", "intake loss exponent", NULL},
    {"c_q", VTM_PARAM_QUANTITY, "1", "",
     "intake loss as seed 000 eq. 3, c_q q |m|^e with q = m/rho_in [Pa, m^3/s, kg/s] (instead "
     "of c: the loss follows the air's density)", NULL},
    {0},
};

static const vtm_var_desc vars[] = {
    {"m_flow", "kg/s", "mass flow into the vehicle"},
    {"dp", "Pa", "pressure rise p_to - p_from"},
    {"ram", "Pa", "ram pressure CD rho/2 |v| v"},
    {0},
};

typedef struct ram_air {
    vtm_branch br;
    double CD, c, e;
    int vq; /* the loss is c q |m|^e (c_q), not c sign(m)|m|^e */
    const vtm_signal *speed;
} ram_air;

/* The volume-mass loss is |m|^(e+1) near zero: regularised 30 times wider
 * than the power law (as libvtm's resistance, law.c), below 0.1 % off above
 * 1 kg/s, so its slope at zero is not so flat that a start at rest stalls. */
#define VQ_WIDTH 30.0

static double reg(double x, double e, double scale, double *dfdx)
{
    double d = M_SMALL * scale, s = x * x + d * d, base = pow(s, 0.5 * (e - 3));
    *dfdx = base * (e * x * x + d * d);
    return x * base * s;
}

static int setup(vtm_comp *c)
{
    ram_air *r = api->data(c);
    r->CD = api->quantity(c, P_CD);
    r->vq = api->given(c, P_CQ);
    if (r->vq && api->given(c, P_C))
        return api->error(c, P_CQ, "give the intake loss as c or as c_q, not both");
    r->c = api->quantity(c, r->vq ? P_CQ : P_C);
    r->e = api->quantity(c, P_E);
    r->speed = api->signal(c, P_SPEED);
    if (r->CD < 0)
        return api->error(c, P_CD, "CD must not be negative");
    if (!(r->e > 0))
        return api->error(c, P_E, "e must be positive");
    if (!(r->c > 0))
        return api->error(c, r->vq ? P_CQ : P_C, "%s must be positive: the intake needs a loss to "
                          "fix its flow", r->vq ? "c_q" : "c");
    int st = api->branch_setup(c, &r->br, P_FROM, P_TO, NULL, 0);
    if (st)
        return st;
    if (r->br.medium->kind != VTM_IDEAL_GAS)
        return api->error(c, P_FROM, "ram air is for a gas, not %s", r->br.medium->name);
    api->var_unknown(c, V_M_FLOW, r->br.m);
    return 0;
}

static int pattern(vtm_comp *c)
{
    ram_air *r = api->data(c);
    api->branch_pattern(c, &r->br);
    api->reserve_node(c, r->br.eq, r->br.a);
    api->reserve_node(c, r->br.eq, r->br.b);
    api->reserve_signal(c, r->br.eq, r->speed);
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    ram_air *r = api->data(c);
    y[r->br.m] = 0;
    return 0;
}

/* The weight of `from` in rho_in: 1 for m >= d, 0 for m <= -d, a cubic step
 * between (d the zero-flow width); *ds its slope in m. */
static double upwind_weight(double m, double d, double *ds)
{
    *ds = 0;
    if (m >= d)
        return 1;
    if (m <= -d)
        return 0;
    double z = (m + d) / (2 * d);
    *ds = 6 * z * (1 - z) / (2 * d);
    return z * z * (3 - 2 * z);
}

/* rho_in, the upwind density blended smoothly through zero flow. */
static void rho_in(ram_air *r, vtm_eval *ev, vtm_dual *rho)
{
    double m = api->branch_m(ev, &r->br), ds;
    double s = upwind_weight(m, M_SMALL * api->regularization(ev), &ds);
    vtm_node_state sa, sb;
    vtm_dual blend, dm;
    api->node_state(ev, r->br.a, &sa);
    api->node_state(ev, r->br.b, &sb);
    vtm_dual_lin2(&blend, s, &sa.rho, 1 - s, &sb.rho);
    vtm_dual_var(&dm, m, r->br.m);
    vtm_dual_chain2(rho, blend.v, 1.0, &blend, (sa.rho.v - sb.rho.v) * ds, &dm);
}

/* The intake loss with its gradient: c sign(m)|m|^e, or c_q q |m|^e. */
static void loss(ram_air *r, vtm_eval *ev, vtm_dual *out)
{
    double m = api->branch_m(ev, &r->br), d;
    vtm_dual dm;
    vtm_dual_var(&dm, m, r->br.m);
    if (!r->vq) {
        double f = reg(m, r->e, api->regularization(ev), &d);
        vtm_dual_chain2(out, r->c * f, r->c * d, &dm, 0, NULL);
        return;
    }
    vtm_dual rho;
    rho_in(r, ev, &rho);
    double f = reg(m, r->e + 1, VQ_WIDTH * api->regularization(ev), &d), L = r->c * f / rho.v;
    vtm_dual_chain2(out, L, r->c * d / rho.v, &dm, -L / rho.v, &rho);
}

/* CD rho_in/2 |v| v with its gradient. */
static void ram(ram_air *r, vtm_eval *ev, vtm_dual *out)
{
    double m = api->branch_m(ev, &r->br), ds;
    double s = upwind_weight(m, M_SMALL * api->regularization(ev), &ds);
    vtm_node_state sa, sb;
    vtm_dual v, blend, rho, dm;
    api->node_state(ev, r->br.a, &sa);
    api->node_state(ev, r->br.b, &sb);
    api->grad(ev, r->speed, &v);
    vtm_dual_lin2(&blend, s, &sa.rho, 1 - s, &sb.rho);
    vtm_dual_var(&dm, m, r->br.m);
    vtm_dual_chain2(&rho, blend.v, 1.0, &blend, (sa.rho.v - sb.rho.v) * ds, &dm);
    double k = 0.5 * r->CD * fabs(v.v) * v.v;
    /* d/drho = CD/2 |v| v, d/dv = CD rho |v| */
    vtm_dual_chain2(out, k * rho.v, k, &rho, r->CD * rho.v * fabs(v.v), &v);
}

static double node_rho(const ram_air *r, vtm_eval *ev, const vtm_node *n)
{
    return api->node_p(ev, n) / (r->br.medium->R * api->node_T(ev, n));
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    ram_air *r = api->data(c);
    double m = api->branch_m(ev, &r->br), d, ds;
    double s = upwind_weight(m, M_SMALL * api->regularization(ev), &ds);
    double rho = s * node_rho(r, ev, r->br.a) + (1 - s) * node_rho(r, ev, r->br.b);
    double v = api->value(ev, r->speed);
    double rise = api->node_p(ev, r->br.b) - api->node_p(ev, r->br.a);
    double L = r->vq ? r->c * reg(m, r->e + 1, VQ_WIDTH * api->regularization(ev), &d) / rho
                     : r->c * reg(m, r->e, api->regularization(ev), &d);
    api->res_add(ev, r->br.eq, rise - 0.5 * r->CD * rho * fabs(v) * v + L);
    api->branch_residual(ev, &r->br, 0);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    ram_air *r = api->data(c);
    vtm_node_state sa, sb;
    vtm_dual k, L;
    api->node_state(ev, r->br.a, &sa);
    api->node_state(ev, r->br.b, &sb);
    ram(r, ev, &k);
    loss(r, ev, &L);
    api->jac_add_dual(ev, r->br.eq, &sb.p, 1.0);
    api->jac_add_dual(ev, r->br.eq, &sa.p, -1.0);
    api->jac_add_dual(ev, r->br.eq, &k, -1.0);
    api->jac_add_dual(ev, r->br.eq, &L, 1.0);
    api->branch_jacobian(ev, &r->br, NULL);
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    ram_air *r = api->data(c);
    if (var == V_RAM) {
        ram(r, ev, out);
        return;
    }
    vtm_node_state sa, sb;
    api->node_state(ev, r->br.a, &sa);
    api->node_state(ev, r->br.b, &sb);
    vtm_dual_lin2(out, 1.0, &sb.p, -1.0, &sa.p);
}

static const vtm_type ram_air_type = {
    .abi_version = VTM_ABI_VERSION,
    .struct_size = sizeof(vtm_type),
    .name = "ram_air",
    .doc = "air intake of a moving vehicle: ram pressure build-up minus intake loss (plugin)",
    .equations = "p_to - p_from = CD rho_in/2 |v| v - c sign(m) |m|^e (or - c_q q |m|^e, q = m/rho_in)",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(ram_air),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
};

VTM_PLUGIN_EXPORT int vtm_plugin_init(vtm_registry *reg, const vtm_api *host, size_t host_size)
{
    /* a host older than this plugin lacks functions we call */
    if (host->abi_version != VTM_ABI_VERSION || !VTM_API_HAS(host, host_size, regularization))
        return 7; /* VTM_EPLUGIN */
    api = host;
    return api->register_type(reg, &ram_air_type);
}
