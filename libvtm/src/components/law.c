/*
 * law.c -- pressure-drop laws shared by resistance, valve and the sides of a
 * heat exchanger (seed 000 eq. 3-4, FORMAT.md `resistance`).
 *
 *   quadratic: dp = c2 |q| q + c1 q,  q = m / rho_up   [Pa], q [m^3/s]
 *   power:     dp = c sign(m) |m|^e                     [Pa], m [kg/s]
 *   volume-mass (seed 000 eq. 3, dp = c |q| m^e):
 *              dp = c_q q |m|^e = c_q sign(m) |m|^(e+1) / rho_up
 *
 * dp is the drop p_from - p_to; the momentum equation of a branch is
 *   F = p_a - p_b - dp(m, rho_up) = 0.
 * rho_up is the density of the node the fluid leaves (for a liquid its
 * constant, or rho(T) of a table medium; for a gas p/(R T) of that node). The zero-flow regularisation
 * width is d (comp.h) times `flow_scale` when a law sets it (a valve).
 */
#include "comp.h"

double vtm__reg(double x, double e, double d, double *dfdx)
{
    return vtm__reg_at(x, e, d, dfdx);
}

/* The volume-mass law is |m|^(e+1) near zero: regularised at the power law's
 * width d = 1 g/s its slope there (c d^e / rho, ~4e-6 c for e = 1.8) is so
 * flat that the solver's pressure noise at rtol makes kg/s of flow noise, and
 * a start at rest stalls. 30 d (30 g/s of air) gives the slope of the power
 * law at e = 1.8; above 1 kg/s dp differs from c_q q |m|^e by less than 0.1 %
 * ((1 + (d/m)^2)^(e/2) - 1), above 3 kg/s by less than 0.01 %. */
#define VQ_WIDTH 30.0

int vtm__law_read(vtm_comp *c, int p0, vtm__law *law)
{
    int has_c2 = api->given(c, p0), has_c = api->given(c, p0 + 2), has_e = api->given(c, p0 + 3);
    int has_cq = api->given(c, p0 + 4);
    memset(law, 0, sizeof *law);
    if (has_cq && (has_c2 || has_c))
        return api->error(c, p0 + 4, "give one law: c_q (with e), c (with e) or c2 (and c1)");
    if (has_cq) {
        if (!has_e)
            return api->error(c, p0 + 4, "the volume-mass law c_q needs its exponent e");
        law->power = law->vq = 1;
        law->flow_scale = VQ_WIDTH;
        law->c = api->quantity(c, p0 + 4);
        law->e = api->quantity(c, p0 + 3);
        return 0;
    }
    if (has_c2 && (has_c || has_e))
        return api->error(c, p0 + 2, "give either c2 (and c1) or c and e, not both");
    if (has_c2) {
        law->c2 = api->quantity(c, p0);
        law->c1 = api->quantity(c, p0 + 1);
        return 0;
    }
    if (has_c && has_e) {
        law->power = 1;
        law->c = api->quantity(c, p0 + 2);
        law->e = api->quantity(c, p0 + 3);
        return 0;
    }
    if (has_c || has_e)
        return api->error(c, has_c ? p0 + 2 : p0 + 3, "the power law needs both c and e");
    return api->error(c, -1, "needs a resistance law: c2 (with optional c1), c and e, or c_q and e");
}

/* vtm__law_dp, inline here: the residual's copy, without partials, drops
 * their branches (the same operations, so the same bits). */
static inline double law_dp(const vtm__law *law, double m, double rho, double reg,
                            double *ddp_dm, double *ddp_drho)
{
    if (law->flow_scale > 0)
        reg *= law->flow_scale;
    int partials = ddp_dm != NULL;
    if (law->vq) { /* c_q sign(m)|m|^(e+1) / rho, regularised as the power law */
        double d;
        double dp = law->c * vtm__reg_at(m, law->e + 1, VTM_M_SMALL * reg, partials ? &d : NULL) / rho;
        if (partials) {
            *ddp_dm = law->c * d / rho;
            *ddp_drho = -dp / rho;
        }
        return dp;
    }
    if (law->power) {
        double d;
        double dp = law->c * vtm__reg_at(m, law->e, VTM_M_SMALL * reg, partials ? &d : NULL);
        if (partials) {
            *ddp_dm = law->c * d;
            *ddp_drho = 0;
        }
        return dp;
    }
    double q = m / rho, d;
    double dp = vtm__law_quadratic(law, q, reg, partials ? &d : NULL);
    if (!partials)
        return dp;
    double ddq = law->c2 * d + law->c1;
    *ddp_dm = ddq / rho;
    *ddp_drho = -ddq * q / rho;
    return dp;
}

double vtm__law_dp(const vtm__law *law, double m, double rho, double reg, double *ddp_dm,
                   double *ddp_drho)
{
    return law_dp(law, m, rho, reg, ddp_dm, ddp_drho);
}

double vtm__smooth_step(double z, double *ds)
{
    if (!(z > 0)) {
        *ds = 0;
        return 0;
    }
    if (z >= 1) {
        *ds = 0;
        return 1;
    }
    *ds = 6 * z * (1 - z);
    return z * z * (3 - 2 * z);
}

double vtm__shaft_power(double x, double eps, double *dx, double *deps)
{
    *dx = *deps = 0;
    if (!(x > 0) || !(eps > 0))
        return 0;
    if (x >= eps) {
        *dx = 1;
        return x;
    }
    double z = x / eps, ds, s = vtm__smooth_step(z, &ds);
    *dx = s + z * ds;
    *deps = -z * z * ds;
    return x * s;
}

double vtm__branch_rho_at(vtm_eval *ev, const vtm_branch *br, const vtm_node *n)
{
    if (br->medium->kind == VTM_LIQUID) /* rho(T) of a table medium, else its constant */
        return br->medium->table
                   ? api->medium_prop(br->medium, VTM_PROP_RHO, api->node_T(ev, n), 0, NULL)
                   : br->medium->rho;
    return api->node_p(ev, n) / (br->medium->R * api->node_T(ev, n));
}

/* The momentum equation and the transport in one host call (which also
 * solves the equation for a torn pressure, reduce.c). */
void vtm__law_residual(vtm_eval *ev, const vtm_branch *br, const vtm__law *law)
{
    const vtm_medium *md = br->medium;
    double m = api->y(ev)[br->m]; /* branch_setup set br->m */
    double rho = md->kind == VTM_LIQUID && !md->table ? md->rho /* vtm__branch_rho, no upwind */
                                                      : vtm__branch_rho_at(ev, br, vtm__upwind(br, m));
    api->branch_law_residual(ev, br, law_dp(law, m, rho, api->regularization(ev), NULL, NULL), 0);
}

/* The momentum row between two internal nodes of a constant liquid: each
 * pressure's gradient is its unknown alone and rho's is empty, so the entries
 * go in by jac_add (the same sums as jac_add_dual's) without the nodes' states. */
static int law_jacobian_plain(vtm_eval *ev, const vtm_branch *br, const vtm__law *law)
{
    if (vtm__law_jacobian_host(ev, br, law)) /* the quadratic law between internal nodes */
        return 1;
    const vtm_medium *md = br->medium;
    if (md->kind != VTM_LIQUID || md->table)
        return 0;
    const vtm_node_def *da = api->node_info(br->a), *db = api->node_info(br->b);
    if (da->external || db->external)
        return 0;
    double m = api->y(ev)[br->m], dm, dr;
    vtm__law_dp(law, m, md->rho, api->regularization(ev), &dm, &dr);
    api->jac_add(ev, br->eq, da->p, 1.0, 0);
    api->jac_add(ev, br->eq, db->p, -1.0, 0);
    api->jac_add(ev, br->eq, br->m, -dm, 0);
    api->branch_jacobian(ev, br, NULL);
    return 1;
}

void vtm__law_jacobian(vtm_eval *ev, const vtm_branch *br, const vtm__law *law)
{
    if (law_jacobian_plain(ev, br, law))
        return;
    double m = api->branch_m(ev, br), dm, dr;
    vtm_node_state sa, sb, *su;
    api->node_state(ev, br->a, &sa);
    api->node_state(ev, br->b, &sb);
    su = m >= 0 ? &sa : &sb;
    vtm__law_dp(law, m, su->rho.v, api->regularization(ev), &dm, &dr);
    api->jac_add_dual(ev, br->eq, &sa.p, 1.0);
    api->jac_add_dual(ev, br->eq, &sb.p, -1.0);
    api->jac_add(ev, br->eq, br->m, -dm, 0);
    if (dr != 0)
        api->jac_add_dual(ev, br->eq, &su->rho, -dr);
    api->branch_jacobian(ev, br, NULL);
}

/* The momentum equation reads both nodes' pressures, and their temperatures
 * only through rho_up: a table liquid's rho(T), a gas's p/(R T). A constant
 * liquid's has no temperature entries: entries that stay zero still cost
 * fill in the factors. */
static void reserve_pressure(vtm_comp *c, vtm_index eq, const vtm_node *n)
{
    const vtm_node_def *d = api->node_info(n);
    if (d->external) {
        if (d->p_signal)
            api->reserve_signal(c, eq, d->p_signal);
    } else
        api->reserve(c, eq, d->p);
}

void vtm__law_pattern(vtm_comp *c, const vtm_branch *br)
{
    api->branch_pattern(c, br);
    if (br->medium->kind == VTM_LIQUID && !br->medium->table) {
        reserve_pressure(c, br->eq, br->a);
        reserve_pressure(c, br->eq, br->b);
        return;
    }
    api->reserve_node(c, br->eq, br->a);
    api->reserve_node(c, br->eq, br->b);
}
