/*
 * ev.h -- what the types of the ev plugin share: the host table and small
 * helpers. Each type lives in its own file and is registered by ev.c.
 */
#ifndef EV_H
#define EV_H

#include <math.h>
#include <string.h>

#include "vtm/vtm_plugin.h"

/* The host table, stored by vtm_plugin_init (ev.c). */
extern const vtm_api *ev_api;
#define api ev_api

#define EV_TYPE_HEAD(nm) .abi_version = VTM_ABI_VERSION, .struct_size = sizeof(vtm_type), .name = nm

extern const vtm_type ev_type_battery, ev_type_motor, ev_type_chiller, ev_type_valve4,
    ev_type_cooling_config;

/* The C1 step s(z) = z^2 (3 - 2 z) on 0 < z < 1, 0 below, 1 above; *ds = s'(z). */
static inline double ev_smooth_step(double z, double *ds)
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

/* A table's value at (x, y) as a dual, given x and y as duals (y NULL for a
 * 1-D table or when y does not matter). */
static inline void ev_table_dual(const vtm_table *t, const vtm_dual *x, const vtm_dual *y,
                                 vtm_dual *out)
{
    double zx = 0, zy = 0;
    int two = api->table_dims(t) == 2;
    double z = api->table_eval(t, x->v, two && y ? y->v : 0, &zx, two ? &zy : NULL);
    vtm_dual_chain2(out, z, zx, x, two ? zy : 0, two ? y : NULL);
}

/* r = s * x (value and gradient). */
static inline void ev_dual_scale(vtm_dual *r, double s, const vtm_dual *x)
{
    r->v = s * x->v;
    r->n = x->n;
    for (int i = 0; i < x->n && i < VTM_DUAL_MAX; i++) {
        r->idx[i] = x->idx[i];
        r->d[i] = s * x->d[i];
    }
}

/* Q = G (T - T_node) [W], the heat a lumped mass at T gives through conductance G
 * to `node` (none: Q = 0); with grad the gradients of G, T and the node's T. */
static inline void ev_conductance_heat(vtm_eval *ev, const vtm_signal *G_signal,
                                       const vtm_node *node, const vtm_dual *T, int grad,
                                       vtm_dual *Q)
{
    vtm_dual_const(Q, 0);
    if (!node)
        return;
    vtm_dual G, Tn, dT;
    if (grad) {
        vtm_node_state ns;
        api->grad(ev, G_signal, &G);
        api->node_state(ev, node, &ns);
        Tn = ns.T;
    } else {
        vtm_dual_const(&G, api->value(ev, G_signal));
        vtm_dual_const(&Tn, api->node_T(ev, node));
    }
    vtm_dual_lin2(&dT, 1.0, T, -1.0, &Tn);
    vtm_dual_mul(Q, &G, &dT);
}

#endif
