/*
 * retarder -- a hydrodynamic retarder: braking power that becomes heat in the
 * coolant (plugin `vehicle`; seed 000: "the heat emitted to the cooling
 * system from the retarder is directly proportional to the braking power").
 *
 *   P = min(demand, max_power) s(|v| / fade_speed)            [W]
 *   Q = P into `node` (the coolant)
 *   force = P / v   (opposing the motion; 0 at v = 0)         [N, or N*m for rad/s]
 *
 * `demand` is the braking power asked of it (>= 0; a negative value counts as
 * 0), `max_power` what it can absorb. A retarder's torque falls to nothing as
 * its rotor stops: with `speed` (the vehicle's speed, or the shaft's) the
 * power fades below `fade_speed` as s(z) = z^2 (3 - 2 z), so its force P / v
 * = min(demand, max_power) z (3 - 2 z) / (v_f sign(v)) goes smoothly to 0 at
 * standstill. Without `speed` there is no fade and no force: the heat alone.
 * The cap is an exact mode (root at demand = max_power).
 *
 * Energy: P is booked as work_in (row NAME), the mechanical braking work that
 * the retarder turns into coolant heat. Subtract `force` from the vehicle's
 * traction (`force: {..}` of a sum of the traction and -retarder.force), so
 * that the vehicle's work_in falls by the same P and the balance closes with
 * the heat in the coolant; fed into the vehicle's brake_force instead, the
 * vehicle would book it as brake heat leaving the model as well.
 */
#include <math.h>
#include <string.h>

#include "vehicle.h"

enum { P_DEMAND, P_MAX, P_NODE, P_SPEED, P_FADE };
enum { V_P, V_Q, V_FORCE, V_LIMITED };
enum { M_PASS, M_LIMIT };

static const vtm_param_desc params[] = {
    {"demand", VTM_PARAM_SIGNAL, "W", NULL, "braking power asked of the retarder (>= 0)", NULL},
    {"max_power", VTM_PARAM_QUANTITY, "W", NULL, "the most it can absorb", "> 0"},
    {"node", VTM_PARAM_NODE, NULL, NULL, "node taking the heat (the coolant)", NULL},
    {"speed", VTM_PARAM_SIGNAL, "*", "", "vehicle (m/s) or rotor (rad/s) speed, for the fade and the force",
     NULL},
    {"fade_speed", VTM_PARAM_QUANTITY, "*", "", "speed below which the power fades (with speed)",
     "> 0"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"P", "W", "braking power absorbed"},
    {"Q", "W", "heat into the node (= P)"},
    {"force", "*", "braking force P / v (N for a speed in m/s, N*m for rad/s)"},
    {"limited", "1", "1 while the demand exceeds max_power"},
    {0},
};

typedef struct retarder {
    const vtm_signal *demand, *speed;
    double Pmax, vf;
    vtm_node *node;
    vtm_index acc;
    int mode;
} retarder;

/* P with its gradient. */
static void power(retarder *r, vtm_eval *ev, vtm_dual *P)
{
    vtm_dual d, v;
    if (r->mode == M_LIMIT)
        vtm_dual_const(&d, r->Pmax);
    else {
        api->grad(ev, r->demand, &d);
        if (d.v < 0)
            vtm_dual_const(&d, 0);
    }
    if (!r->speed) {
        *P = d;
        return;
    }
    api->grad(ev, r->speed, &v);
    double z = fabs(v.v) / r->vf, s = 1, ds = 0;
    if (z < 1) {
        s = z * z * (3 - 2 * z);
        ds = 6 * z * (1 - z) / r->vf * (v.v >= 0 ? 1 : -1);
    }
    vtm_dual_chain2(P, d.v * s, s, &d, d.v * ds, &v);
}

/* force = P / v = cap z (3 - 2 z) sign(v) / v_f within the fade, P / v above. */
static void force(retarder *r, vtm_eval *ev, vtm_dual *F)
{
    vtm_dual d, v;
    if (!r->speed) {
        vtm_dual_const(F, 0);
        return;
    }
    if (r->mode == M_LIMIT)
        vtm_dual_const(&d, r->Pmax);
    else {
        api->grad(ev, r->demand, &d);
        if (d.v < 0)
            vtm_dual_const(&d, 0);
    }
    api->grad(ev, r->speed, &v);
    double z = fabs(v.v) / r->vf, sg = v.v >= 0 ? 1 : -1, g, dg;
    if (z < 1) {
        /* g = z (3 - 2 z) sign(v) / v_f = (3 v - 2 v |v| / v_f) / v_f^2 */
        g = z * (3 - 2 * z) * sg / r->vf;
        dg = (3 - 4 * z) / (r->vf * r->vf);
    } else {
        g = 1.0 / v.v;
        dg = -1.0 / (v.v * v.v);
    }
    vtm_dual_chain2(F, d.v * g, g, &d, d.v * dg, &v);
}

static int setup(vtm_comp *c)
{
    retarder *r = api->data(c);
    r->demand = api->signal(c, P_DEMAND);
    r->Pmax = api->quantity(c, P_MAX);
    r->node = api->node(c, P_NODE);
    if (!r->node)
        return -1;
    r->speed = api->given(c, P_SPEED) ? api->signal(c, P_SPEED) : NULL;
    if (r->speed && !api->given(c, P_FADE))
        return api->error(c, P_SPEED, "a retarder with a speed needs fade_speed (its force P/v "
                                      "must vanish at standstill)");
    if (!r->speed && api->given(c, P_FADE))
        return api->error(c, P_FADE, "fade_speed needs speed");
    r->vf = r->speed ? api->quantity(c, P_FADE) : 0;
    r->acc = api->account(c, VTM_WORK_IN, NULL);
    api->roots(c, 1);
    return 0;
}

static int pattern(vtm_comp *c)
{
    retarder *r = api->data(c);
    vtm_index eq = api->node_info(r->node)->energy_eq;
    if (eq >= 0) {
        api->reserve_signal(c, eq, r->demand);
        if (r->speed)
            api->reserve_signal(c, eq, r->speed);
    }
    /* the speed measures what fade_speed was written in */
    const char *u = r->speed ? api->quantity_unit(c, P_FADE) : "m/s";
    if (r->speed)
        api->require_unit(c, r->speed, u, NULL, "speed (in the unit of fade_speed)");
    api->var_unit(c, V_FORCE, !strcmp(u, "rad/s") ? "N*m" : "N");
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    retarder *r = api->data(c);
    r->mode = api->value(ev, r->demand) > r->Pmax ? M_LIMIT : M_PASS;
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    retarder *r = api->data(c);
    vtm_dual P;
    power(r, ev, &P);
    api->node_heat(ev, r->node, P.v);
    api->account_add(ev, r->acc, P.v);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    retarder *r = api->data(c);
    vtm_dual P;
    power(r, ev, &P);
    api->node_heat_jac(ev, r->node, &P);
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    retarder *r = api->data(c);
    if (var == V_FORCE)
        force(r, ev, out);
    else if (var == V_LIMITED)
        vtm_dual_const(out, r->mode == M_LIMIT);
    else
        power(r, ev, out);
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    retarder *r = api->data(c);
    g[0] = vtm_veh_tie(api->value(ev, r->demand) - r->Pmax, r->mode == M_LIMIT ? 1 : -1);
}

static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    retarder *r = api->data(c);
    double d = api->value(ev, r->demand) - r->Pmax;
    int m = dir[0] > 0 ? M_LIMIT : dir[0] < 0 ? M_PASS : d > 0 ? M_LIMIT : d < 0 ? M_PASS : r->mode;
    return vtm_veh_set_mode(&r->mode, m);
}

const vtm_type vtm_veh_type_retarder = {
    .abi_version = VTM_ABI_VERSION,
    .struct_size = sizeof(vtm_type),
    .name = "retarder",
    .doc = "hydrodynamic retarder: braking power, capped and faded at low speed, into the "
           "coolant as heat (seed 000) (plugin)",
    .equations = "P = min(demand, max_power) s(|v|/v_f), s(z) = z^2 (3 - 2 z) for z < 1; "
                 "Q = P into node; force = P / v",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(retarder),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
    .roots = roots,
    .event = event,
};
