/*
 * ice -- a libvtm plugin: `engine`, an internal-combustion engine from maps,
 * as a source of brake work and of heat into the cooling circuits.
 *
 * Operating point (w the speed [rad/s], a SIGNAL):
 *
 *   T_full = full_load(w)                          full-load torque [N*m]
 *   d      = min(d_c(T_coolant), d_o(T_oil))       allowed fraction [1] (derate,
 *            or d_c d_o with derate_combine: product; 1 without tables)
 *   T_max  = d T_full                              derated full load [N*m]
 *   torque = min(T_req, T_max)   (torque input)    or  throttle d T_full
 *   P      = torque w                              brake power [W]
 *   load   = torque / T_full                       (= throttle d)  [1]
 *
 * Maps are bilinear tables over speed (x) and a load axis (y): the y axis is
 * torque when the table gives it in a torque unit, load (the fraction of the
 * full-load torque at that speed) when it is dimensionless. So a
 * manufacturer's heat-rejection map over throttle and speed (seed 001 sec.
 * 3.2, Fig. 8) is used as it is given.
 *
 *   m_fuel = fuel_rate(w, y)  or  bsfc(w, y) P     [kg/s]
 *   P_fuel = LHV m_fuel                            [W], LHV 42.55 MJ/kg (seed 002 eq. 2)
 *   Q_k    = heat_k(w, y)  or  fraction_k P_fuel   [W], k = coolant, oil, charge_air
 *   Q_exh  = P_fuel - P - Q_coolant - Q_oil - Q_charge_air            (seed 002 eq. 2)
 *
 * Energy (exact, whatever the maps): fuel power is booked `fuel`, brake power
 * `work_out`, the exhaust `heat_out`, and each Q_k goes into its node. A
 * negative exhaust (maps that give more brake power and heat than the fuel
 * holds) makes the state invalid, naming the engine.
 *
 * Lag (seed 001 sec. 4: the heat rejection of a bench map measured in steady
 * state reaches the coolant late in a transient; a first-order filter is the
 * proposed fix): with `tau` each heat path has a state
 *
 *   tau dQ_k/dt = Q_k,map - Q_k,        Q_k(t0) = Q_k,map(t0)
 *
 * and the node receives the lagged Q_k. The difference is held by the engine
 * structure: its stored energy is tau sum_k Q_k (since d/dt (tau Q_k) =
 * Q_k,map - Q_k), so the exhaust stays Q_exh from the maps and the balance
 * still closes exactly.
 *
 * Derating (seed 001 sec. 3, Fig. 5: the ICE power curve is cut by coolant
 * and oil temperature): derate_coolant and derate_oil are 1-D tables of the
 * allowed power fraction against temperature, linear between their points.
 * Each is a separate protection limit, so the default takes the more
 * restrictive one (`min`, how an engine controller applies independent
 * limits); `product` multiplies them (for maps measured as independent
 * factors). The min is exact: a root at d_c = d_o switches the mode, as the
 * torque limit has a root at T_req = T_max, so the integrator never steps
 * over a corner.
 *
 * Motoring (with `friction`, a table of the motoring torque T_f(w) >= 0, or
 * `fmep` and `displacement`: T_f = fmep V_d / (4 pi), a four-stroke): a
 * request below 0 motors the engine (coasting, engine braking):
 *
 *   torque = max(T_req, -T_f)    (torque input)   or  throttle T_f (throttle < 0)
 *   m_fuel = 0 (fuel cut),  P = torque w < 0
 *   Q_coolant = s_c (-P),  Q_oil = s_o (-P),  Q_exh = (1 - s_c - s_o)(-P)
 *     s_c = friction_coolant (0.5), s_o = friction_oil (1 - s_c with an oil
 *     node, else 0): the rest goes out with the air the motored engine pumps
 *
 * The work the engine receives goes as heat into its fluids; `work_out` stays
 * signed (negative while motored), as the vehicle's `work_in` is, so engine
 * work_out = vehicle work_in holds both ways and 0 = P + sum Q + Q_exh exactly.
 * The switch at a zero request and the floor at -T_f are roots (modes).
 *
 * Idle (`idle_fuel`, kg/s against speed): fired, m_fuel = max(map, idle_fuel),
 * so a bsfc map (0 fuel at 0 torque) fuels the heat its maps give at no load;
 * the max is a root too.
 *
 * fuel_used [kg] is a state: d(fuel_used)/dt = m_fuel, from 0.
 * Units: SI inside (rad/s, N*m, W, kg/s, kg/J, K).
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "vtm/vtm_plugin.h"

static const vtm_api *api;

VTM_PLUGIN_DECLARE_ABI;

enum {
    P_SPEED, P_TORQUE, P_THROTTLE, P_FULL_LOAD, P_FUEL_RATE, P_BSFC, P_LHV,
    P_COOLANT, P_COOLANT_HEAT, P_COOLANT_FRACTION,
    P_OIL, P_OIL_HEAT, P_OIL_FRACTION,
    P_CHARGE_AIR, P_CHARGE_AIR_HEAT, P_CHARGE_AIR_FRACTION,
    P_DERATE_COOLANT, P_DERATE_OIL, P_DERATE_COMBINE, P_TAU,
    P_FRICTION, P_FMEP, P_DISPLACEMENT, P_FRICTION_COOLANT, P_IDLE_FUEL, P_FRICTION_OIL
};
enum {
    V_SPEED, V_TORQUE, V_TORQUE_MAX, V_POWER, V_POWER_LOST, V_LOAD, V_FUEL_RATE, V_FUEL_POWER,
    V_Q_COOLANT, V_Q_OIL, V_Q_CHARGE_AIR, V_Q_EXHAUST, V_DERATE, V_DERATE_COOLANT,
    V_DERATE_OIL, V_FUEL_USED, V_FRICTION_TORQUE, V_MOTORED
};

#define NPATH 3 /* heat paths: coolant, oil, charge air */
static const char *const path_name[NPATH] = {"coolant", "oil", "charge_air"};

static const vtm_param_desc params[] = {
    {"speed", VTM_PARAM_SIGNAL, "rad/s", NULL, "engine speed", ">= 0"},
    {"torque", VTM_PARAM_SIGNAL, "N*m", "",
     "requested brake torque, limited by the derated full load (give torque or throttle); "
     "below 0 (with friction) the engine is motored, down to -friction(speed)", NULL},
    {"throttle", VTM_PARAM_SIGNAL, "1", "",
     "load as a fraction of the derated full load (give torque or throttle); below 0 (with "
     "friction) a fraction of the motoring torque", "[-1, 1]"},
    {"full_load", VTM_PARAM_TABLE, NULL, NULL, "full-load brake torque [N*m] against speed", NULL},
    {"fuel_rate", VTM_PARAM_TABLE, NULL, "",
     "fuel mass flow [kg/s] over speed x torque (or x load); give fuel_rate or bsfc", NULL},
    {"bsfc", VTM_PARAM_TABLE, NULL, "",
     "brake specific fuel consumption [g/kWh, kg/J] over speed x torque (or x load)", NULL},
    {"LHV", VTM_PARAM_QUANTITY, "J/kg", "42.55 MJ/kg",
     "lower heating value of the fuel (No. 2 diesel, seed 002 eq. 2)", "> 0"},
    {"coolant", VTM_PARAM_NODE, NULL, NULL, "node receiving the heat to coolant", NULL},
    {"coolant_heat", VTM_PARAM_TABLE, NULL, "",
     "heat to coolant [W] over speed x torque (or x load); or coolant_fraction", NULL},
    {"coolant_fraction", VTM_PARAM_QUANTITY, "1", "", "heat to coolant as a fraction of fuel power",
     "[0, 1]"},
    {"oil", VTM_PARAM_NODE, NULL, "", "node receiving the heat to oil (optional)", NULL},
    {"oil_heat", VTM_PARAM_TABLE, NULL, "", "heat to oil [W] over speed x torque (or x load)", NULL},
    {"oil_fraction", VTM_PARAM_QUANTITY, "1", "", "heat to oil as a fraction of fuel power",
     "[0, 1]"},
    {"charge_air", VTM_PARAM_NODE, NULL, "", "node receiving the charge-air heat (optional)", NULL},
    {"charge_air_heat", VTM_PARAM_TABLE, NULL, "",
     "heat to the charge air [W] over speed x torque (or x load)", NULL},
    {"charge_air_fraction", VTM_PARAM_QUANTITY, "1", "",
     "heat to the charge air as a fraction of fuel power", "[0, 1]"},
    {"derate_coolant", VTM_PARAM_TABLE, NULL, "",
     "allowed power fraction [1] against coolant temperature (seed 001 Fig. 5)", NULL},
    {"derate_oil", VTM_PARAM_TABLE, NULL, "",
     "allowed power fraction [1] against oil temperature (needs oil)", NULL},
    {"derate_combine", VTM_PARAM_CHOICE, NULL, "min",
     "min: the more restrictive limit applies; product: the fractions multiply", "min|product"},
    {"tau", VTM_PARAM_QUANTITY, "s", "",
     "first-order lag of every heat path (seed 001 sec. 4); none when not given", "> 0"},
    {"friction", VTM_PARAM_TABLE, NULL, "",
     "motoring (friction) torque [N*m, >= 0] against speed: a request below 0 is allowed down "
     "to -friction, fuel cut, the absorbed work as heat (give friction or fmep)", NULL},
    {"fmep", VTM_PARAM_QUANTITY, "Pa", "",
     "friction mean effective pressure: friction torque fmep displacement / (4 pi), a "
     "four-stroke (needs displacement)", ">= 0"},
    {"displacement", VTM_PARAM_QUANTITY, "m^3", "", "swept volume of all cylinders (for fmep)",
     "> 0"},
    {"friction_coolant", VTM_PARAM_QUANTITY, "1", "0.5",
     "share of the friction heat (motored) into the coolant", "[0, 1]"},
    {"idle_fuel", VTM_PARAM_TABLE, NULL, "",
     "fuel mass flow [kg/s] against speed at least burnt when fired: m_fuel = max(map, "
     "idle_fuel) (a bsfc map gives 0 at 0 torque)", NULL},
    {"friction_oil", VTM_PARAM_QUANTITY, "1", "",
     "share of the friction heat (motored) into the oil (default: the rest, 1 - "
     "friction_coolant, with an oil node; 0 without); what is left goes out with the air the "
     "motored engine pumps (exhaust, heat_out)", "[0, 1]"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"speed", "rad/s", "engine speed"},
    {"torque", "N*m", "brake torque"},
    {"torque_max", "N*m", "derated full-load torque derate x full_load(speed)"},
    {"power", "W", "brake power torque x speed (booked work_out)"},
    {"power_lost", "W", "brake power asked for but cut by derating (throttle x (1 - derate) x full load power, "
                        "or (requested - delivered torque) x speed)"},
    {"load", "1", "torque / full_load(speed): the y axis of a dimensionless map"},
    {"fuel_rate", "kg/s", "fuel mass flow"},
    {"fuel_power", "W", "fuel_rate x LHV (booked fuel)"},
    {"Q_coolant", "W", "heat into the coolant node (lagged with tau)"},
    {"Q_oil", "W", "heat into the oil node (lagged with tau)"},
    {"Q_charge_air", "W", "heat into the charge-air node (lagged with tau)"},
    {"Q_exhaust", "W", "fuel power - brake power - the mapped heats (booked heat_out)"},
    {"derate", "1", "allowed fraction of the full-load torque"},
    {"derate_coolant", "1", "allowed fraction by coolant temperature (1 without its table)"},
    {"derate_oil", "1", "allowed fraction by oil temperature (1 without its table)"},
    {"fuel_used", "kg", "fuel burnt since the start"},
    {"friction_torque", "N*m", "motoring torque friction(speed) (0 without friction)"},
    {"motored", "1", "1 while motored (request below 0: fuel cut, brake power -friction work)"},
    {0},
};

/* What a map's y axis is. */
enum { AXIS_TORQUE, AXIS_LOAD };

typedef struct map {
    const vtm_table *t; /* NULL: not given */
    int yaxis;          /* AXIS_TORQUE or AXIS_LOAD (2-D maps) */
} map;

typedef struct engine {
    const vtm_signal *speed, *torque, *throttle;
    map full_load, fuel, heat[NPATH];
    const vtm_table *derate[2];       /* coolant, oil */
    int bsfc;                         /* fuel is bsfc [kg/J], not fuel_rate [kg/s] */
    double LHV;                       /* [J/kg] */
    double fraction[NPATH];           /* [1] of fuel power, when heat[k].t is NULL */
    vtm_node *node[NPATH];            /* NULL: path absent */
    int product;                      /* derate_combine: product */
    double tau;                       /* [s], 0: no lag */
    vtm_index fuel_used, fuel_eq;
    vtm_index Ql[NPATH], lag_eq[NPATH]; /* lagged heats (tau > 0) */
    vtm_index acc_fuel, acc_work, acc_exhaust;
    int limited;                      /* torque input: 1 when T_req > T_max */
    int oil_rules;                    /* min combine with both tables: 1 when d_o < d_c */
    int friction;                     /* 1: friction table or fmep given */
    map fric;                         /* friction torque vs speed (NULL: fmep) */
    double Tf_const;                  /* [N*m] fmep displacement / (4 pi) */
    double split, split_oil;          /* [1] friction heat shares into coolant and oil */
    map idle;                         /* idle fuel [kg/s] vs speed (t NULL: none) */
    int motored;                      /* 1: request < 0 (fuel cut) */
    int floored;                      /* torque input, motored: T_req < -T_f */
    int idling;                       /* fired with idle_fuel: map < idle_fuel(w) */
} engine;

/* The operating point with gradients. */
typedef struct point {
    vtm_dual w, Tfull, dc, dor, d, Tmax, Treq, torque, P, load, mf, Pf;
    vtm_dual Q[NPATH]; /* from the maps */
    vtm_dual Qex, lost;
    vtm_dual Tf, req, mfmap, mfidle; /* friction torque; the request; fuel from map and idle */
} point;

/* ---- setup -------------------------------------------------------------------- */

/* SI spellings of the units a map may be in (units.c makes one per dimension). */
#define SI_TORQUE "J"
#define SI_BSFC "s^2/m^2"

static int read_map(vtm_comp *c, int p, int dims, const char *zunit, const char *zwhat, map *m)
{
    m->t = api->given(c, p) ? api->table(c, p) : NULL;
    if (!m->t)
        return 0;
    int n = api->table_dims(m->t);
    if (n != dims)
        return api->error(c, p, "%s must be a %d-D table (%s), not %d-D", params[p].name, dims,
                          dims == 1 ? "over speed" : "over speed x torque or load", n);
    const char *x = api->table_axis_unit(m->t, 0), *z = api->table_axis_unit(m->t, 2);
    if (strcmp(x, "rad/s"))
        return api->error(c, p, "%s: its x axis must be engine speed (rad/s, rpm), not %s",
                          params[p].name, x);
    if (strcmp(z, zunit))
        return api->error(c, p, "%s: its values must be %s, not %s", params[p].name, zwhat, z);
    if (dims == 2) {
        const char *y = api->table_axis_unit(m->t, 1);
        if (!strcmp(y, SI_TORQUE))
            m->yaxis = AXIS_TORQUE;
        else if (!strcmp(y, "1"))
            m->yaxis = AXIS_LOAD;
        else
            return api->error(c, p,
                              "%s: its y axis must be torque (N*m) or load (dimensionless, a "
                              "fraction of full load), not %s",
                              params[p].name, y);
    }
    return 0;
}

static int read_derate(vtm_comp *c, int p, const vtm_table **t)
{
    *t = api->given(c, p) ? api->table(c, p) : NULL;
    if (!*t)
        return 0;
    if (api->table_dims(*t) != 1)
        return api->error(c, p, "%s must be a 1-D table of the allowed fraction against temperature",
                          params[p].name);
    const char *x = api->table_axis_unit(*t, 0), *z = api->table_axis_unit(*t, 2);
    if (strcmp(x, "K"))
        return api->error(c, p, "%s: its x axis must be a temperature (K, degC), not %s",
                          params[p].name, x);
    if (strcmp(z, "1"))
        return api->error(c, p, "%s: its values must be a dimensionless fraction of full power, "
                                "not %s", params[p].name, z);
    return 0;
}

static int setup(vtm_comp *c)
{
    engine *e = api->data(c);
    int st;
    e->speed = api->signal(c, P_SPEED);
    int ht = api->given(c, P_TORQUE), hth = api->given(c, P_THROTTLE);
    if (ht == hth)
        return api->error(c, ht ? P_THROTTLE : -1,
                          ht ? "give the load as torque or as throttle, not both"
                             : "no load: give torque (N*m) or throttle (fraction of full load)");
    e->torque = ht ? api->signal(c, P_TORQUE) : NULL;
    e->throttle = hth ? api->signal(c, P_THROTTLE) : NULL;
    if ((st = read_map(c, P_FULL_LOAD, 1, SI_TORQUE, "a torque (N*m)", &e->full_load)))
        return st;
    int hf = api->given(c, P_FUEL_RATE), hb = api->given(c, P_BSFC);
    if (hf == hb)
        return api->error(c, hf ? P_BSFC : -1,
                          hf ? "give fuel as fuel_rate or as bsfc, not both"
                             : "no fuel map: give fuel_rate (kg/s) or bsfc (g/kWh)");
    e->bsfc = hb;
    if ((st = hb ? read_map(c, P_BSFC, 2, SI_BSFC, "a specific consumption (g/kWh, kg/J)", &e->fuel)
                 : read_map(c, P_FUEL_RATE, 2, "kg/s", "a mass flow (kg/s, g/s, kg/h)", &e->fuel)))
        return st;
    e->LHV = api->quantity(c, P_LHV);
    static const int pnode[NPATH] = {P_COOLANT, P_OIL, P_CHARGE_AIR};
    for (int k = 0; k < NPATH; k++) {
        int pn = pnode[k], ph = pn + 1, pf = pn + 2;
        e->node[k] = api->given(c, pn) ? api->node(c, pn) : NULL;
        if (api->given(c, pn) && !e->node[k])
            return -1;
        int gh = api->given(c, ph), gf = api->given(c, pf);
        if (!e->node[k] && (gh || gf))
            return api->error(c, gh ? ph : pf, "%s needs the node %s receives (%s: NODE)",
                              params[gh ? ph : pf].name, path_name[k], path_name[k]);
        if (e->node[k] && gh == gf)
            return api->error(c, gh ? pf : pn,
                              gh ? "give the heat to %s as a table or as a fraction, not both"
                                 : "no heat to %s: give %s_heat (a table in W) or %s_fraction",
                              path_name[k], path_name[k], path_name[k]);
        if ((st = read_map(c, ph, 2, "W", "a heat flow (W, kW)", &e->heat[k])))
            return st;
        e->fraction[k] = gf ? api->quantity(c, pf) : 0;
    }
    if ((st = read_derate(c, P_DERATE_COOLANT, &e->derate[0])) ||
        (st = read_derate(c, P_DERATE_OIL, &e->derate[1])))
        return st;
    if (e->derate[1] && !e->node[1])
        return api->error(c, P_DERATE_OIL, "derate_oil needs the oil node (oil: NODE)");
    e->product = api->flag(c, P_DERATE_COMBINE) == 1;
    e->tau = api->given(c, P_TAU) ? api->quantity(c, P_TAU) : 0;
    int gfr = api->given(c, P_FRICTION), gfm = api->given(c, P_FMEP);
    if (gfr && gfm)
        return api->error(c, P_FMEP, "give the friction as a table or as fmep, not both");
    if (gfm != api->given(c, P_DISPLACEMENT))
        return api->error(c, gfm ? P_FMEP : P_DISPLACEMENT,
                          "fmep and displacement go together (friction torque fmep "
                          "displacement / (4 pi))");
    if (api->given(c, P_FRICTION_COOLANT) && !gfr && !gfm)
        return api->error(c, P_FRICTION_COOLANT, "friction_coolant needs friction or fmep");
    e->friction = gfr || gfm;
    if ((st = read_map(c, P_FRICTION, 1, SI_TORQUE, "a torque (N*m)", &e->fric)))
        return st;
    e->Tf_const = gfm ? api->quantity(c, P_FMEP) * api->quantity(c, P_DISPLACEMENT) / (4 * 3.14159265358979323846)
                      : 0;
    e->split = api->quantity(c, P_FRICTION_COOLANT);
    if (api->given(c, P_FRICTION_OIL) && !e->node[1])
        return api->error(c, P_FRICTION_OIL, "friction_oil needs the oil node (oil: NODE)");
    if (api->given(c, P_FRICTION_OIL) && !e->friction)
        return api->error(c, P_FRICTION_OIL, "friction_oil needs friction or fmep");
    e->split_oil = api->given(c, P_FRICTION_OIL) ? api->quantity(c, P_FRICTION_OIL)
                   : e->node[1]                  ? 1.0 - e->split
                                                 : 0.0;
    if (e->split + e->split_oil > 1 + 1e-12)
        return api->error(c, P_FRICTION_OIL, "friction_coolant + friction_oil = %g: the shares "
                          "of the friction heat must not add up to more than 1",
                          e->split + e->split_oil);
    if ((st = read_map(c, P_IDLE_FUEL, 1, "kg/s", "a mass flow (kg/s, g/s, kg/h)", &e->idle)))
        return st;

    e->fuel_used = api->unknown(c, "fuel_used", 1);
    e->fuel_eq = api->equation(c, "fuel_used");
    api->var_unknown(c, V_FUEL_USED, e->fuel_used);
    static const int qvar[NPATH] = {V_Q_COOLANT, V_Q_OIL, V_Q_CHARGE_AIR};
    for (int k = 0; k < NPATH; k++) {
        e->Ql[k] = e->lag_eq[k] = -1;
        if (!e->node[k] || e->tau <= 0)
            continue;
        char name[32];
        snprintf(name, sizeof name, "Q_%s", path_name[k]);
        e->Ql[k] = api->unknown(c, name, 1);
        e->lag_eq[k] = api->equation(c, name);
        api->var_unknown(c, qvar[k], e->Ql[k]);
    }
    api->roots(c, 5);
    e->acc_fuel = api->account(c, VTM_FUEL, NULL);
    e->acc_work = api->account(c, VTM_WORK_OUT, NULL);
    e->acc_exhaust = api->account(c, VTM_HEAT_OUT, NULL);
    return 0;
}

/* Every equation depends on the whole operating point: the speed, the load
 * and (through the derating) the coolant and oil temperatures. */
static void reserve_point(vtm_comp *c, engine *e, vtm_index eq)
{
    api->reserve_signal(c, eq, e->speed);
    api->reserve_signal(c, eq, e->torque ? e->torque : e->throttle);
    for (int k = 0; k < 2; k++)
        if (e->derate[k])
            api->reserve_node(c, eq, e->node[k]);
}

static int pattern(vtm_comp *c)
{
    engine *e = api->data(c);
    api->reserve(c, e->fuel_eq, e->fuel_used);
    reserve_point(c, e, e->fuel_eq);
    for (int k = 0; k < NPATH; k++) {
        if (!e->node[k])
            continue;
        vtm_index eq = api->node_info(e->node[k])->energy_eq;
        if (e->Ql[k] >= 0) {
            api->reserve(c, e->lag_eq[k], e->Ql[k]);
            reserve_point(c, e, e->lag_eq[k]);
            api->reserve(c, eq, e->Ql[k]);
        } else {
            reserve_point(c, e, eq);
        }
    }
    return 0;
}

/* ---- the operating point ------------------------------------------------------- */

static void dual_scale(vtm_dual *r, double k, const vtm_dual *x)
{
    r->v = k * x->v;
    r->n = 0;
    vtm_dual_axpy_grad(r, k, x);
}

/* A map at (w, its y axis) with gradient; 1-D maps ignore y. */
static void map_eval(const map *m, const point *pt, vtm_dual *out)
{
    double fx = 0, fy = 0;
    const vtm_dual *y = m->yaxis == AXIS_TORQUE ? &pt->torque : &pt->load;
    if (api->table_dims(m->t) == 1) {
        double z = api->table_eval(m->t, pt->w.v, 0, &fx, NULL);
        vtm_dual_chain2(out, z, fx, &pt->w, 0, NULL);
        return;
    }
    double z = api->table_eval(m->t, pt->w.v, y->v, &fx, &fy);
    vtm_dual_chain2(out, z, fx, &pt->w, fy, y);
}

static void derate_eval(engine *e, vtm_eval *ev, int k, int check, vtm_dual *out)
{
    if (!e->derate[k]) {
        vtm_dual_const(out, 1.0);
        return;
    }
    vtm_node_state ns;
    double dz = 0;
    api->node_state(ev, e->node[k], &ns);
    double z = api->table_eval(e->derate[k], ns.T.v, 0, &dz, NULL);
    if (check)
        api->table_check(ev, e->derate[k], ns.T.v, 0);
    vtm_dual_chain2(out, z, dz, &ns.T, 0, NULL);
}

/* check: tables with `extrapolation: error` are checked (residual passes). */
static void operating_point(engine *e, vtm_eval *ev, point *pt, int check)
{
    api->grad(ev, e->speed, &pt->w);
    map_eval(&e->full_load, pt, &pt->Tfull);
    if (check)
        api->table_check(ev, e->full_load.t, pt->w.v, 0);
    derate_eval(e, ev, 0, check, &pt->dc);
    derate_eval(e, ev, 1, check, &pt->dor);
    if (e->product)
        vtm_dual_mul(&pt->d, &pt->dc, &pt->dor);
    else if (e->derate[0] && e->derate[1])
        pt->d = e->oil_rules ? pt->dor : pt->dc;
    else
        pt->d = e->derate[0] ? pt->dc : pt->dor;
    vtm_dual_mul(&pt->Tmax, &pt->d, &pt->Tfull);
    if (e->fric.t)
        map_eval(&e->fric, pt, &pt->Tf);
    else
        vtm_dual_const(&pt->Tf, e->Tf_const);
    if (check && e->fric.t)
        api->table_check(ev, e->fric.t, pt->w.v, 0);
    api->grad(ev, e->torque ? e->torque : e->throttle, &pt->req);
    double Tf = pt->Tfull.v;
    if (e->motored) {
        /* fuel cut: the engine absorbs its friction work, all of it heat */
        if (e->torque) {
            pt->Treq = pt->req;
            if (e->floored)
                dual_scale(&pt->torque, -1.0, &pt->Tf);
            else
                pt->torque = pt->req;
        } else {
            pt->Treq = pt->req;
            vtm_dual_mul(&pt->torque, &pt->req, &pt->Tf);
        }
        vtm_dual_chain2(&pt->load, Tf > 0 ? pt->torque.v / Tf : 0, Tf > 0 ? 1 / Tf : 0,
                        &pt->torque, Tf > 0 ? -pt->torque.v / (Tf * Tf) : 0, &pt->Tfull);
        vtm_dual_const(&pt->lost, 0);
        vtm_dual_mul(&pt->P, &pt->torque, &pt->w);
        vtm_dual_const(&pt->mf, 0);
        vtm_dual_const(&pt->mfmap, 0);
        vtm_dual_const(&pt->mfidle, 0);
        vtm_dual_const(&pt->Pf, 0);
        vtm_dual heat; /* -P >= 0 */
        dual_scale(&heat, -1.0, &pt->P);
        for (int k = 0; k < NPATH; k++)
            vtm_dual_const(&pt->Q[k], 0);
        dual_scale(&pt->Q[0], e->split, &heat);
        if (e->node[1])
            dual_scale(&pt->Q[1], e->split_oil, &heat);
        /* the rest leaves with the pumped air: -P - Q_coolant - Q_oil */
        vtm_dual r1, r2;
        vtm_dual_lin2(&r1, 1.0, &heat, -1.0, &pt->Q[0]);
        vtm_dual_lin2(&r2, 1.0, &r1, -1.0, &pt->Q[1]);
        pt->Qex = r2;
        if (fabs(pt->Qex.v) < 1e-12 * fabs(heat.v)) /* the shares add up to 1 */
            vtm_dual_const(&pt->Qex, 0);
        return;
    }
    if (e->torque) {
        api->grad(ev, e->torque, &pt->Treq);
        pt->torque = e->limited ? pt->Tmax : pt->Treq;
        /* load = torque / T_full */
        vtm_dual_chain2(&pt->load, Tf > 0 ? pt->torque.v / Tf : 0, Tf > 0 ? 1 / Tf : 0,
                        &pt->torque, Tf > 0 ? -pt->torque.v / (Tf * Tf) : 0, &pt->Tfull);
        vtm_dual diff;
        vtm_dual_lin2(&diff, 1.0, &pt->Treq, -1.0, &pt->torque);
        vtm_dual_mul(&pt->lost, &diff, &pt->w);
    } else {
        vtm_dual thr, cut, full;
        api->grad(ev, e->throttle, &thr);
        pt->Treq = thr; /* unused */
        vtm_dual_mul(&pt->torque, &thr, &pt->Tmax);
        vtm_dual_mul(&pt->load, &thr, &pt->d);
        /* lost = throttle (1 - d) T_full w */
        vtm_dual one_minus;
        dual_scale(&one_minus, -1.0, &pt->d);
        one_minus.v += 1.0;
        vtm_dual_mul(&cut, &thr, &one_minus);
        vtm_dual_mul(&full, &pt->Tfull, &pt->w);
        vtm_dual_mul(&pt->lost, &cut, &full);
    }
    vtm_dual_mul(&pt->P, &pt->torque, &pt->w);
    vtm_dual z;
    map_eval(&e->fuel, pt, &z);
    if (check)
        api->table_check(ev, e->fuel.t, pt->w.v,
                         e->fuel.yaxis == AXIS_TORQUE ? pt->torque.v : pt->load.v);
    if (e->bsfc)
        vtm_dual_mul(&pt->mfmap, &z, &pt->P);
    else
        pt->mfmap = z;
    if (e->idle.t) {
        map_eval(&e->idle, pt, &pt->mfidle);
        if (check)
            api->table_check(ev, e->idle.t, pt->w.v, 0);
    } else {
        vtm_dual_const(&pt->mfidle, 0);
    }
    pt->mf = e->idling ? pt->mfidle : pt->mfmap;
    dual_scale(&pt->Pf, e->LHV, &pt->mf);
    vtm_dual rest;
    vtm_dual_lin2(&rest, 1.0, &pt->Pf, -1.0, &pt->P);
    for (int k = 0; k < NPATH; k++) {
        if (!e->node[k]) {
            vtm_dual_const(&pt->Q[k], 0);
            continue;
        }
        if (e->heat[k].t) {
            map_eval(&e->heat[k], pt, &pt->Q[k]);
            if (check)
                api->table_check(ev, e->heat[k].t, pt->w.v,
                                 e->heat[k].yaxis == AXIS_TORQUE ? pt->torque.v : pt->load.v);
        } else {
            dual_scale(&pt->Q[k], e->fraction[k], &pt->Pf);
        }
        vtm_dual r2;
        vtm_dual_lin2(&r2, 1.0, &rest, -1.0, &pt->Q[k]);
        rest = r2;
    }
    pt->Qex = rest;
}

/* The heat into path k's node: lagged state or the map. */
static void heat_into(const engine *e, vtm_eval *ev, const point *pt, int k, vtm_dual *out)
{
    if (e->Ql[k] >= 0)
        vtm_dual_var(out, api->y(ev)[e->Ql[k]], e->Ql[k]);
    else
        *out = pt->Q[k];
}

/* ---- init, residual, jacobian, derive ------------------------------------------- */

static void pick_modes(engine *e, vtm_eval *ev)
{
    point pt;
    e->limited = 0;
    e->oil_rules = 0;
    e->motored = e->floored = e->idling = 0;
    operating_point(e, ev, &pt, 0);
    e->oil_rules = pt.dor.v < pt.dc.v;
    operating_point(e, ev, &pt, 0);
    if (e->torque)
        e->limited = pt.Treq.v > pt.Tmax.v;
    e->motored = e->friction && pt.req.v < 0;
    e->floored = e->motored && e->torque && pt.req.v < -pt.Tf.v;
    operating_point(e, ev, &pt, 0);
    e->idling = !e->motored && e->idle.t && pt.mfmap.v < pt.mfidle.v;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    engine *e = api->data(c);
    pick_modes(e, ev);
    point pt;
    operating_point(e, ev, &pt, 0);
    y[e->fuel_used] = 0;
    for (int k = 0; k < NPATH; k++)
        if (e->Ql[k] >= 0)
            y[e->Ql[k]] = pt.Q[k].v;
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev)
{
    engine *e = api->data(c);
    point pt;
    operating_point(e, ev, &pt, 1);
    if (!(pt.Tfull.v > 0))
        api->invalid(ev, "full_load gives %g N*m at %g rad/s: the full-load torque must be positive",
                     pt.Tfull.v, pt.w.v);
    if (e->friction && pt.Tf.v < 0)
        api->invalid(ev, "friction gives %g N*m at %g rad/s: the motoring torque must be >= 0",
                     pt.Tf.v, pt.w.v);
    double scale = fabs(pt.Pf.v) + fabs(pt.P.v);
    /* motored, the exhaust is a share of -P by construction: slightly negative only
     * while the request overshoots 0 before its root is located */
    if (!e->motored && pt.Qex.v < -1e-9 * scale - 1e-9)
        api->invalid(ev,
                     "the exhaust would take %g W: brake power %g W and the heats exceed the fuel "
                     "power %g W at %g rad/s, %g N*m (check the maps against each other)",
                     pt.Qex.v, pt.P.v, pt.Pf.v, pt.w.v, pt.torque.v);
    const double *yp = api->yp(ev), *y = api->y(ev);
    api->res_add(ev, e->fuel_eq, yp[e->fuel_used] - pt.mf.v);
    for (int k = 0; k < NPATH; k++) {
        if (!e->node[k])
            continue;
        double Q = pt.Q[k].v;
        if (e->Ql[k] >= 0) {
            api->res_add(ev, e->lag_eq[k], e->tau * yp[e->Ql[k]] - (Q - y[e->Ql[k]]));
            Q = y[e->Ql[k]];
        }
        api->node_heat(ev, e->node[k], Q);
    }
    api->account_add(ev, e->acc_fuel, pt.Pf.v);
    api->account_add(ev, e->acc_work, pt.P.v);
    api->account_add(ev, e->acc_exhaust, pt.Qex.v);
}

static void jacobian(vtm_comp *c, vtm_eval *ev)
{
    engine *e = api->data(c);
    point pt;
    operating_point(e, ev, &pt, 0);
    api->jac_add(ev, e->fuel_eq, e->fuel_used, 0, 1.0);
    api->jac_add_dual(ev, e->fuel_eq, &pt.mf, -1.0);
    for (int k = 0; k < NPATH; k++) {
        if (!e->node[k])
            continue;
        if (e->Ql[k] >= 0) {
            api->jac_add(ev, e->lag_eq[k], e->Ql[k], 1.0, e->tau);
            api->jac_add_dual(ev, e->lag_eq[k], &pt.Q[k], -1.0);
        }
        vtm_dual Q;
        heat_into(e, ev, &pt, k, &Q);
        api->node_heat_jac(ev, e->node[k], &Q);
    }
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    engine *e = api->data(c);
    point pt;
    operating_point(e, ev, &pt, 0);
    switch (var) {
    case V_SPEED: *out = pt.w; break;
    case V_TORQUE: *out = pt.torque; break;
    case V_TORQUE_MAX: *out = pt.Tmax; break;
    case V_POWER: *out = pt.P; break;
    case V_POWER_LOST: *out = pt.lost; break;
    case V_LOAD: *out = pt.load; break;
    case V_FUEL_RATE: *out = pt.mf; break;
    case V_FUEL_POWER: *out = pt.Pf; break;
    case V_Q_COOLANT: heat_into(e, ev, &pt, 0, out); break;
    case V_Q_OIL: heat_into(e, ev, &pt, 1, out); break;
    case V_Q_CHARGE_AIR: heat_into(e, ev, &pt, 2, out); break;
    case V_Q_EXHAUST: *out = pt.Qex; break;
    case V_DERATE: *out = pt.d; break;
    case V_DERATE_COOLANT: *out = pt.dc; break;
    case V_DERATE_OIL: *out = pt.dor; break;
    case V_FRICTION_TORQUE: *out = pt.Tf; break;
    case V_MOTORED: vtm_dual_const(out, e->motored); break;
    default: vtm_dual_const(out, 0); break;
    }
}

/* ---- modes: the torque limit and the min of the two derating limits ------------- */

static double tie(double g, int side) { return g != 0 ? g : side * 1e-30; }

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    engine *e = api->data(c);
    point pt;
    operating_point(e, ev, &pt, 0);
    g[0] = e->torque ? tie(pt.Treq.v - pt.Tmax.v, e->limited ? 1 : -1) : 1.0;
    g[1] = !e->product && e->derate[0] && e->derate[1]
               ? tie(pt.dc.v - pt.dor.v, e->oil_rules ? 1 : -1)
               : 1.0;
    /* motored below a zero request; floored below -T_f; idling while the map
     * gives less than idle_fuel (fired only) */
    g[2] = e->friction ? tie(-pt.req.v, e->motored ? 1 : -1) : 1.0;
    g[3] = e->friction && e->torque ? tie(-pt.Tf.v - pt.req.v, e->floored ? 1 : -1) : 1.0;
    g[4] = e->idle.t && !e->motored ? tie(pt.mfidle.v - pt.mfmap.v, e->idling ? 1 : -1) : 1.0;
}

/* At a located root the crossing's direction sets the mode; at any other call
 * (dir all 0: after consistent initial conditions, or another root of this
 * engine) the values do, a tie keeping the current mode. */
static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    engine *e = api->data(c);
    int oil0 = e->oil_rules, lim0 = e->limited;
    int mot0 = e->motored, flo0 = e->floored, idl0 = e->idling;
    point pt;
    operating_point(e, ev, &pt, 0);
    if (dir[1])
        e->oil_rules = dir[1] > 0;
    else if (pt.dc.v != pt.dor.v)
        e->oil_rules = pt.dor.v < pt.dc.v;
    operating_point(e, ev, &pt, 0); /* T_max under that limit */
    if (e->torque) {
        if (dir[0])
            e->limited = dir[0] > 0;
        else if (pt.Treq.v != pt.Tmax.v)
            e->limited = pt.Treq.v > pt.Tmax.v;
    }
    if (e->friction) {
        if (dir[2])
            e->motored = dir[2] > 0;
        else if (pt.req.v != 0)
            e->motored = pt.req.v < 0;
        if (e->torque) {
            if (dir[3])
                e->floored = dir[3] > 0;
            else if (pt.req.v != -pt.Tf.v)
                e->floored = pt.req.v < -pt.Tf.v;
        }
    }
    operating_point(e, ev, &pt, 0); /* the fired point for the idle root */
    if (e->idle.t && !e->motored) {
        if (dir[4])
            e->idling = dir[4] > 0;
        else if (pt.mfmap.v != pt.mfidle.v)
            e->idling = pt.mfmap.v < pt.mfidle.v;
    }
    return e->oil_rules != oil0 || e->limited != lim0 || e->motored != mot0 ||
           e->floored != flo0 || e->idling != idl0;
}

/* ---- parameter sensitivities (calibration): tau, LHV and the heat fractions -------- */

/* d(Q_k,map)/dp for a fraction path k: p = fraction_k: P_fuel; p = LHV: fraction_k m_fuel */
static double dQmap(const engine *e, const point *pt, int k, int param)
{
    static const int pfrac[NPATH] = {P_COOLANT_FRACTION, P_OIL_FRACTION, P_CHARGE_AIR_FRACTION};
    if (!e->node[k] || e->heat[k].t)
        return 0;
    if (param == pfrac[k])
        return pt->Pf.v;
    if (param == P_LHV)
        return e->fraction[k] * pt->mf.v;
    return 0;
}

static int sens(vtm_comp *c, vtm_eval *ev, const vtm_sens_req *rq)
{
    engine *e = api->data(c);
    int p = rq->param;
    if (p == P_TAU) {
        if (!(e->tau > 0))
            return -1;
        if (rq->what == VTM_SENS_RESIDUAL)
            for (int k = 0; k < NPATH; k++)
                if (e->Ql[k] >= 0)
                    api->jac_add(ev, e->lag_eq[k], rq->col, api->yp(ev)[e->Ql[k]], 0);
        return 0;
    }
    int fraction = p == P_COOLANT_FRACTION || p == P_OIL_FRACTION || p == P_CHARGE_AIR_FRACTION;
    if (!fraction && p != P_LHV)
        return -1;
    if (fraction && !api->given(c, p))
        return -1;
    if (rq->what == VTM_SENS_QUERY)
        return 0;
    point pt;
    operating_point(e, ev, &pt, 0);
    static const int qvar[NPATH] = {V_Q_COOLANT, V_Q_OIL, V_Q_CHARGE_AIR};
    double dsum = 0;
    for (int k = 0; k < NPATH; k++) {
        double d = dQmap(e, &pt, k, p);
        dsum += d;
        if (d == 0)
            continue;
        if (rq->what == VTM_SENS_RESIDUAL) {
            if (e->Ql[k] >= 0) {
                api->jac_add(ev, e->lag_eq[k], rq->col, -d, 0);
            } else {
                vtm_dual g;
                vtm_dual_var(&g, 0, rq->col);
                g.d[0] = d;
                api->node_heat_jac(ev, e->node[k], &g);
            }
        } else if (rq->what == VTM_SENS_DERIVED && rq->var == qvar[k] && e->Ql[k] < 0) {
            vtm_dual_add(rq->out, rq->col, d);
        } else if (rq->what == VTM_SENS_INIT && e->Ql[k] >= 0) {
            rq->dy0[e->Ql[k]] = d;
        }
    }
    if (rq->what == VTM_SENS_DERIVED) {
        double dPf = p == P_LHV ? pt.mf.v : 0;
        if (rq->var == V_FUEL_POWER)
            vtm_dual_add(rq->out, rq->col, dPf);
        else if (rq->var == V_Q_EXHAUST)
            vtm_dual_add(rq->out, rq->col, dPf - dsum);
    }
    return 0;
}

/* The engine structure's heat held back by the lag: tau sum_k Q_k [J]. */
static double stored(vtm_comp *c, vtm_eval *ev)
{
    engine *e = api->data(c);
    double E = 0;
    for (int k = 0; k < NPATH; k++)
        if (e->Ql[k] >= 0)
            E += e->tau * api->y(ev)[e->Ql[k]];
    return E;
}

static const vtm_type engine_type = {
    .abi_version = VTM_ABI_VERSION,
    .struct_size = sizeof(vtm_type),
    .name = "engine",
    .doc = "internal-combustion engine from maps: brake work, fuel, heat to coolant, oil and "
           "charge air, derating by temperature (plugin ice)",
    .equations = "torque = min(T_req, d T_full(w)) or throttle d T_full(w), d = min(d_c(T_coolant), "
                 "d_o(T_oil)); P = torque w; m_fuel = fuel_rate(w, y) or bsfc(w, y) P; "
                 "P_fuel = LHV m_fuel; Q_k = heat_k(w, y) or fraction_k P_fuel; "
                 "Q_exhaust = P_fuel - P - sum Q_k; tau dQ_k,lag/dt = Q_k - Q_k,lag; "
                 "d fuel_used/dt = m_fuel (y: torque, or load = torque/T_full for a dimensionless axis); "
                 "with friction, request < 0: torque = max(T_req, -T_f(w)) or throttle T_f, "
                 "m_fuel = 0, Q_coolant = s_c (-P), Q_oil = s_o (-P), Q_exhaust = (1 - s_c - s_o)(-P); "
                 "with idle_fuel: m_fuel = max(map, idle_fuel(w)) when fired",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(engine),
    .setup = setup,
    .pattern = pattern,
    .init = init,
    .residual = residual,
    .jacobian = jacobian,
    .derive = derive,
    .roots = roots,
    .event = event,
    .stored = stored,
    .param_sens = sens,
};

VTM_PLUGIN_EXPORT int vtm_plugin_init(vtm_registry *reg, const vtm_api *host, size_t host_size)
{
    /* a host older than this plugin lacks functions we call (or the work_out kind) */
    if (host->abi_version != VTM_ABI_VERSION || !VTM_API_HAS(host, host_size, table_axis_unit))
        return 7; /* VTM_EPLUGIN */
    api = host;
    return api->register_type(reg, &engine_type);
}
