/*
 * clutch -- a friction clutch between an engine and its gearbox that keeps
 * the engine at or above its idle speed (plugin `vehicle`).
 *
 *   w_engine = max(w_in, w_idle)                     [rad/s] (an algebraic unknown)
 *   T_out    = T                                     [N*m] (a friction clutch passes its torque)
 *   Q        = T (w_engine - w_in)                   [W] slip heat
 *
 * `speed` is the gearbox input speed w_in, `torque` the engine's torque T
 * (>= 0: the engine drives). While the gearbox turns slower than idle (at a
 * stop, pulling away, rolling back) the clutch slips: the engine runs at idle
 * and the slip power becomes heat in `node`, or leaves (heat_out) without one.
 * Engaged (w_in > w_idle) it is a rigid shaft. The two are exact modes
 * switched at the root w_in = w_idle.
 *
 * Energy: the engine's brake power T w_engine is its work_out; the gearbox
 * takes T w_in (its P_in) and the clutch books the difference Q as work_in,
 * so engine -> clutch -> gearbox -> final drive -> vehicle closes exactly.
 * w_engine is an unknown rather than a derived variable so that the engine
 * may read it while the clutch reads the engine's torque (no algebraic loop).
 */
#include <math.h>

#include "vehicle.h"

enum { P_SPEED, P_TORQUE, P_IDLE, P_NODE };
enum { V_WE, V_TOUT, V_Q, V_SLIP };
enum { M_ENGAGED, M_SLIP };

static const vtm_param_desc params[] = {
    {"speed", VTM_PARAM_SIGNAL, "rad/s", NULL, "gearbox input speed (a gearbox's speed_in)", NULL},
    {"torque", VTM_PARAM_SIGNAL, "N*m", NULL, "engine torque (>= 0)", NULL},
    {"idle", VTM_PARAM_QUANTITY, "rad/s", NULL, "engine idle speed", "> 0"},
    {"node", VTM_PARAM_NODE, NULL, "", "node taking the slip heat (without: it leaves)", NULL},
    {0},
};

static const vtm_var_desc vars[] = {
    {"speed_engine", "rad/s", "engine speed max(speed, idle)"},
    {"torque_out", "N*m", "torque passed to the gearbox (= torque)"},
    {"Q", "W", "slip heat torque (speed_engine - speed)"},
    {"slipping", "1", "1 while the clutch slips"},
    {0},
};

typedef struct clutch {
    const vtm_signal *speed, *torque;
    double idle;
    vtm_node *node;
    vtm_index we, eq, acc_work, acc_out;
    int mode;
} clutch;

static int setup(vtm_comp *c)
{
    clutch *k = api->data(c);
    k->speed = api->signal(c, P_SPEED);
    k->torque = api->signal(c, P_TORQUE);
    k->idle = api->quantity(c, P_IDLE);
    k->node = NULL;
    if (api->given(c, P_NODE) && !(k->node = api->node(c, P_NODE)))
        return -1;
    k->we = api->unknown(c, "speed_engine", 0);
    k->eq = api->equation(c, "speed_engine");
    api->var_unknown(c, V_WE, k->we);
    k->acc_work = api->account(c, VTM_WORK_IN, NULL);
    k->acc_out = k->node ? -1 : api->account(c, VTM_HEAT_OUT, NULL);
    api->roots(c, 1);
    return 0;
}

static int pattern(vtm_comp *c)
{
    clutch *k = api->data(c);
    api->reserve(c, k->eq, k->we);
    api->reserve_signal(c, k->eq, k->speed);
    if (k->node) {
        vtm_index eq = api->node_info(k->node)->energy_eq;
        api->reserve_signal(c, eq, k->speed);
        api->reserve_signal(c, eq, k->torque);
    }
    return 0;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    clutch *k = api->data(c);
    double w = api->value(ev, k->speed);
    k->mode = w > k->idle ? M_ENGAGED : M_SLIP;
    y[k->we] = fmax(w, k->idle);
    return 0;
}

/* Q = T (w_e - w) with w_e = idle slipping, w engaged (Q = 0). */
static void slip_heat(clutch *k, vtm_eval *ev, vtm_dual *Q)
{
    if (k->mode == M_ENGAGED) {
        vtm_dual_const(Q, 0);
        return;
    }
    vtm_dual T, w;
    api->grad(ev, k->torque, &T);
    api->grad(ev, k->speed, &w);
    vtm_dual_chain2(Q, T.v * (k->idle - w.v), k->idle - w.v, &T, -T.v, &w);
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    clutch *k = api->data(c);
    double w = api->value(ev, k->speed);
    api->res_add(ev, k->eq, api->y(ev)[k->we] - (k->mode == M_SLIP ? k->idle : w));
    vtm_dual Q;
    slip_heat(k, ev, &Q);
    if (k->node)
        api->node_heat(ev, k->node, Q.v);
    else
        api->account_add(ev, k->acc_out, Q.v);
    api->account_add(ev, k->acc_work, Q.v);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    clutch *k = api->data(c);
    api->jac_add(ev, k->eq, k->we, 1.0, 0);
    if (k->mode == M_ENGAGED) {
        vtm_dual w;
        api->grad(ev, k->speed, &w);
        api->jac_add_dual(ev, k->eq, &w, -1.0);
    }
    if (k->node) {
        vtm_dual Q;
        slip_heat(k, ev, &Q);
        api->node_heat_jac(ev, k->node, &Q);
    }
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    clutch *k = api->data(c);
    if (var == V_TOUT)
        api->grad(ev, k->torque, out);
    else if (var == V_Q)
        slip_heat(k, ev, out);
    else
        vtm_dual_const(out, k->mode == M_SLIP);
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    clutch *k = api->data(c);
    g[0] = vtm_veh_tie(api->value(ev, k->speed) - k->idle, k->mode == M_ENGAGED ? 1 : -1);
}

static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    clutch *k = api->data(c);
    double g = api->value(ev, k->speed) - k->idle;
    int m = dir[0] > 0 ? M_ENGAGED : dir[0] < 0 ? M_SLIP : g > 0 ? M_ENGAGED : g < 0 ? M_SLIP : k->mode;
    return vtm_veh_set_mode(&k->mode, m);
}

const vtm_type vtm_veh_type_clutch = {
    .abi_version = VTM_ABI_VERSION,
    .struct_size = sizeof(vtm_type),
    .name = "clutch",
    .doc = "friction clutch keeping an engine at idle below it: slips (slip heat) while the "
           "gearbox turns slower than idle, rigid above (plugin)",
    .equations = "w_engine = max(w_in, w_idle); T_out = T; Q = T (w_engine - w_in)",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(clutch),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
    .roots = roots,
    .event = event,
};
