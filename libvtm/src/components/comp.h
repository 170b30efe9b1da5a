/*
 * comp.h -- what the built-in component types share.
 *
 * Built-ins are written exactly like plugins: they see the core only through
 * the host function table `api` (vtm/vtm_plugin.h), which the registration
 * entry point stores. Shared pieces of physics (the resistance laws) live in
 * law.c.
 */
#ifndef VTM_COMP_H
#define VTM_COMP_H

#include <math.h>
#include <string.h>

#include "vtm/vtm_plugin.h"

/* The host table, set when the built-ins are registered. */
extern const vtm_api *vtm__api;
#define api vtm__api

/* Descriptor shorthands */
#define VTM_TYPE_HEAD(nm) .abi_version = VTM_ABI_VERSION, .struct_size = sizeof(vtm_type), .name = nm

/* ---- resistance laws (law.c) ------------------------------------------------
 *
 *   quadratic: dp = c2 |q| q + c1 q        q = m / rho_upwind  [m^3/s]
 *   power:     dp = c sign(m) |m|^e        m mass flow          [kg/s]
 *
 * |x|^(e-1) x is regularised as x (x^2 + d^2)^((e-1)/2) so that the slope at
 * zero flow is finite and non-zero: d = 1e-5 m^3/s (quadratic) or 1e-3 kg/s
 * (power, fans); relative error below (d/x)^2 / 2 away from zero. Smaller d
 * makes flows near zero so sensitive to dp that Newton needs many steps.
 *
 * A law whose coefficient varies (a valve: c2 / a^2 at opening a) scales d
 * with the flow it passes, `flow_scale` (a for a valve: the flow at a given dp
 * is a times the full-open flow), so that the regularised region stays the
 * same fraction of its flow at every setting: dp = c2 f(q / a) with f the
 * full-open law. A fixed d would leave a nearly closed valve on the linear
 * part of the law (a valve closed to leakage 1e-4 passed 28 times less than
 * its leakage area gives at 1 bar with c2 = 8e9: tests/test_machines.c).
 */
#include "law.h" /* VTM_Q_SMALL, VTM_M_SMALL, vtm__law (the host reads it too) */

/* Descriptor rows for a law under a prefix ("" or "hot."). */
#define VTM__LAW_PARAMS(P)                                                                   \
    {P "c2", VTM_PARAM_QUANTITY, "Pa*s^2/m^6", "", "quadratic coefficient: dp = c2 |q| q + c1 q", ">= 0"}, \
    {P "c1", VTM_PARAM_QUANTITY, "Pa*s/m^3", "0", "linear coefficient of the quadratic law", ">= 0"},      \
    {P "c", VTM_PARAM_QUANTITY, "1", "", "power-law coefficient: dp = c sign(m) |m|^e, m in kg/s, dp in Pa", ">= 0"}, \
    {P "e", VTM_PARAM_QUANTITY, "1", "", "power-law exponent (of |m|, with c or c_q)", "> 0"}, \
    {P "c_q", VTM_PARAM_QUANTITY, "1", "", "volume-mass law (seed 000 eq. 3): dp = c_q q |m|^e, "   \
     "q = m/rho_upwind in m^3/s, m in kg/s, dp in Pa (with e; instead of c)", ">= 0"}

/* How a machine's efficiency turns its hydraulic power x = dp q into shaft
 * power P, all of which goes into the fluid (pump, fan, flow_source):
 *   shaft      P = x / efficiency: the heat beyond x is (1/efficiency - 1) x
 *   hydraulic  the heat is (1 - efficiency) x (seed 002 eq. 5-7, Q_Pump =
 *              (1 - eta_Vol) P q_Vol), so P = (2 - efficiency) x */
#define VTM__LOSS_PARAM                                                                      \
    {"loss", VTM_PARAM_CHOICE, NULL, "shaft",                                                \
     "shaft: power = dp q / efficiency; hydraulic: the heat is (1 - efficiency) dp q "      \
     "(seed 002 eq. 7), power = (2 - efficiency) dp q", "shaft|hydraulic"}

/* Read the law whose first row (c2) is param index p0; errors name the component. */
int vtm__law_read(vtm_comp *c, int p0, vtm__law *law);
double vtm__reg(double x, double e, double d, double *dfdx); /* the same, a function */
/* Pressure drop of the law at mass flow m and density rho; partials (both
 * NULL: the value alone, as a residual needs). `reg` widens the
 * regularisation (api->regularization(ev)). */
double vtm__law_dp(const vtm__law *law, double m, double rho, double reg, double *ddp_dm,
                   double *ddp_drho);
/* Momentum equation  F = p_a - p_b - dp(m)  of a branch with this law, and its
 * transport (api->branch_law_residual: one host call). */
void vtm__law_residual(vtm_eval *ev, const vtm_branch *br, const vtm__law *law);
/* The same inline for the quadratic law in a constant liquid (the common
 * case: a resistance's residual, one function), else vtm__law_residual. */
static inline void vtm__law_residual_inline(vtm_eval *ev, const vtm_branch *br, const vtm__law *law)
{
    const vtm_medium *md = br->medium;
    if (law->power || md->kind != VTM_LIQUID || md->table) {
        vtm__law_residual(ev, br, law);
        return;
    }
    double m = api->y(ev)[br->m], reg = api->regularization(ev);
    if (law->flow_scale > 0)
        reg *= law->flow_scale;
    api->branch_law_residual(ev, br, vtm__law_quadratic(law, m / md->rho, reg, NULL), 0);
}
void vtm__law_jacobian(vtm_eval *ev, const vtm_branch *br, const vtm__law *law);
/* The host's law_jacobian for br with this law: where the law is quadratic
 * in a constant liquid between internal nodes, the entries law.c's
 * law_jacobian_plain adds, by the same operations in the same order, added
 * without the host calls: 1; else 0, nothing added. */
int vtm__law_jacobian_host(vtm_eval *ev, const vtm_branch *br, const vtm__law *law);
/* Declare in setup that c's residual is exactly vtm__law_residual_inline(ev,
 * br, law) for as long as the component lives (br and law its data, the law's
 * numbers fixed from then: reduce.c copies them once per build): the host's
 * chain pass may then evaluate it where it solves for a torn pressure
 * (reduce.c), the same operations in the same order. */
void vtm__law_element(vtm_comp *c, const vtm_branch *br, const vtm__law *law);
/* Declare in setup that c's jacobian is exactly the entry *cap describes
 * (law.h) in a Jacobian without sensitivities, for as long as the component
 * lives (cap its data): vtm__jacobian_of may then add it itself. */
void vtm__capacity_element(vtm_comp *c, const vtm__cap *cap);
/* Declare in setup that c's residual in a residual pass is exactly lf's term
 * (law.h) for as long as the component lives (lf its data, fixed from then):
 * the host's pass may add it itself, reading only lf (reduce.c). */
void vtm__energy_leaf(vtm_comp *c, const vtm__leaf *lf);
/* Reserve the branch's transport entries and its momentum entries. */
void vtm__law_pattern(vtm_comp *c, const vtm_branch *br);
/* The C1 step s(z) = z^2 (3 - 2 z) on 0 < z < 1, 0 below, 1 above; *ds = s'(z). */
double vtm__smooth_step(double z, double *ds);
/* Shaft power [W] of a machine from its hydraulic power x = dp q [W]: x for
 * x >= eps, x s(x/eps) with s(z) = z^2 (3 - 2 z) for 0 < x < eps, 0 for
 * x <= 0 or eps <= 0 (C1, never negative); partials in x and eps. */
double vtm__shaft_power(double x, double eps, double *dx, double *deps);
/* The upwind node for flow m. */
static inline const vtm_node *vtm__upwind(const vtm_branch *br, double m)
{
    return m >= 0 ? br->a : br->b;
}
/* vtm__branch_rho of a table liquid or a gas (law.c). */
double vtm__branch_rho_at(vtm_eval *ev, const vtm_branch *br, const vtm_node *n);
/* Density of the branch's fluid in node n [kg/m^3]: rho for a liquid (rho(T)
 * of a table medium), p/(R T) for an ideal gas. A constant liquid's, the
 * common case of every flow element's residual, without a call. */
static inline double vtm__branch_rho(vtm_eval *ev, const vtm_branch *br, const vtm_node *n)
{
    const vtm_medium *md = br->medium;
    if (md->kind == VTM_LIQUID && !md->table)
        return md->rho;
    return vtm__branch_rho_at(ev, br, n);
}

/* A root function exactly at zero, reported on the side of the current mode:
 * IDAS ignores a function that is zero where it (re)starts, so a tie at t0
 * (two equal inputs of a max, a switch input exactly at its threshold) would
 * otherwise never be seen leaving zero. */
static inline double vtm__tie(double g, int side) { return g != 0 ? g : side * 1e-30; }

/* Store a mode chosen at an event; 1 if it changed (what `event` returns). */
static inline int vtm__set_mode(int *mode, int m)
{
    if (*mode == m)
        return 0;
    *mode = m;
    return 1;
}

/* A temperature-dependent result: value with gradient of a signal. */
static inline void vtm__sig(vtm_eval *ev, const vtm_signal *s, vtm_dual *d)
{
    api->grad(ev, s, d);
}

#endif
