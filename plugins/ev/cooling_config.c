/*
 * cooling_config -- the control logic that picks the thermal system's loop
 * configuration from the battery and powertrain coolant temperatures (seed
 * 003 section 4, Figure 17, Figure 24):
 *
 *   config 0  all components in series, one loop (low heat rejection of
 *             both battery and powertrain);
 *   config 1  separate loops, favouring the battery (high battery, medium
 *             powertrain heat rejection);
 *   config 2  separate loops, favouring the powertrain (medium battery,
 *             high powertrain heat rejection).
 *
 * Two flags with hysteresis (as `switch`): the battery is hot once its
 * coolant rises above battery_on until it falls below battery_off, the
 * powertrain likewise. Neither hot: config 0; only the battery: 1; only the
 * powertrain: 2; both: the one whose temperature is further above its `on`
 * threshold (its margin), with a hysteresis of `band`: config 1 moves to 2
 * once the powertrain's margin exceeds the battery's by more than band, and
 * back once the battery's exceeds the powertrain's by more than band; from
 * config 0 the larger margin wins (the battery on a tie). The seed keeps its thresholds
 * confidential ("the specifics of the variable system configuration are
 * confidential"); a model states the ones it uses.
 *
 * No unknowns and no equations: the output changes only at the located roots
 * of the two flags (exact switching, as `switch`). The valves that realise a
 * configuration are the model's plumbing: a lookup from `config` to each
 * valve's position (see models/ev_thermal).
 */
#include "ev.h"

enum { P_BATTERY, P_POWERTRAIN, P_BON, P_BOFF, P_PON, P_POFF, P_BAND };
enum { V_CONFIG, V_BHOT, V_PHOT };

static const vtm_param_desc params[] = {
    {"battery", VTM_PARAM_SIGNAL, "K", NULL, "battery coolant temperature", NULL},
    {"powertrain", VTM_PARAM_SIGNAL, "K", NULL, "powertrain (motor) coolant temperature", NULL},
    {"battery_on", VTM_PARAM_QUANTITY, "K", NULL, "the battery is hot above this", "> 0"},
    {"battery_off", VTM_PARAM_QUANTITY, "K", NULL, "... until it falls below this", "< battery_on"},
    {"powertrain_on", VTM_PARAM_QUANTITY, "K", NULL, "the powertrain is hot above this", "> 0"},
    {"powertrain_off", VTM_PARAM_QUANTITY, "K", NULL, "... until it falls below this",
     "< powertrain_on"},
    {"band", VTM_PARAM_QUANTITY, "K", "2 K",
     "with both hot: how far one margin must exceed the other to switch (a difference, in K)", "> 0"},
    {0},
};

static const vtm_var_desc vars[] = {
    {"config", "1", "configuration 0 (series), 1 (battery first) or 2 (powertrain first)"},
    {"battery_hot", "1", "1 while the battery flag is set"},
    {"powertrain_hot", "1", "1 while the powertrain flag is set"},
    {0},
};

typedef struct config {
    const vtm_signal *Tb, *Tp;
    double bon, boff, pon, poff; /* [K] thresholds */
    double band;                 /* [K] a difference of margins */
    int bhot, phot, config;
} config;

static int setup(vtm_comp *c)
{
    config *k = api->data(c);
    k->Tb = api->signal(c, P_BATTERY);
    k->Tp = api->signal(c, P_POWERTRAIN);
    k->bon = api->quantity(c, P_BON);
    k->boff = api->quantity(c, P_BOFF);
    k->pon = api->quantity(c, P_PON);
    k->poff = api->quantity(c, P_POFF);
    k->band = api->quantity(c, P_BAND);
    api->require_unit(c, k->Tb, "K", NULL, "battery");
    api->require_unit(c, k->Tp, "K", NULL, "powertrain");
    api->roots(c, 3);
    return 0;
}

/* The configuration for the flags, given the one before and the margins. */
static void choose(config *k, double Tb, double Tp)
{
    if (!k->bhot && !k->phot)
        k->config = 0;
    else if (k->bhot && !k->phot)
        k->config = 1;
    else if (!k->bhot && k->phot)
        k->config = 2;
    else {
        double mb = Tb - k->bon, mp = Tp - k->pon;
        if (k->config == 0)
            k->config = mb >= mp ? 1 : 2;
        else if (k->config == 1 && mp > mb + k->band)
            k->config = 2;
        else if (k->config == 2 && mb > mp + k->band)
            k->config = 1;
    }
}

/* The margin root: with both hot, how far the other side's margin is past
 * the band (crossing up switches); otherwise 1 (no root). */
static double margin_root(const config *k, double Tb, double Tp)
{
    double mb = Tb - k->bon, mp = Tp - k->pon;
    if (!(k->bhot && k->phot))
        return 1;
    return k->config == 1 ? mp - mb - k->band : k->config == 2 ? mb - mp - k->band : 1;
}

static int init(vtm_comp *c, vtm_eval *ev, double *y)
{
    config *k = api->data(c);
    double Tb = api->value(ev, k->Tb), Tp = api->value(ev, k->Tp);
    k->bhot = Tb > k->bon;
    k->phot = Tp > k->pon;
    k->config = 0;
    choose(k, Tb, Tp);
    return 0;
}

static void residual(vtm_comp *c, vtm_eval *ev) {}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    config *k = api->data(c);
    vtm_dual_const(out, var == V_CONFIG ? k->config : var == V_BHOT ? k->bhot : k->phot);
}

static void roots(vtm_comp *c, vtm_eval *ev, double *g)
{
    config *k = api->data(c);
    double Tb = api->value(ev, k->Tb), Tp = api->value(ev, k->Tp);
    g[0] = k->bhot ? Tb - k->boff : Tb - k->bon;
    g[1] = k->phot ? Tp - k->poff : Tp - k->pon;
    /* a tie sits on the side of the current flag (IDAS ignores a zero at a restart) */
    if (g[0] == 0)
        g[0] = k->bhot ? 1e-30 : -1e-30;
    if (g[1] == 0)
        g[1] = k->phot ? 1e-30 : -1e-30;
    g[2] = margin_root(k, Tb, Tp);
    if (g[2] == 0)
        g[2] = -1e-30;
}

static int event(vtm_comp *c, vtm_eval *ev, const int *dir)
{
    config *k = api->data(c);
    double Tb = api->value(ev, k->Tb), Tp = api->value(ev, k->Tp);
    int before = k->config, bb = k->bhot, pb = k->phot;
    /* a flag is set crossing up while clear and cleared crossing down while set;
     * with no crossing, the flags are checked against the values */
    if (dir[0] > 0 || (!dir[0] && !k->bhot && Tb > k->bon))
        k->bhot = 1;
    else if (dir[0] < 0 || (!dir[0] && k->bhot && Tb < k->boff))
        k->bhot = 0;
    if (dir[1] > 0 || (!dir[1] && !k->phot && Tp > k->pon))
        k->phot = 1;
    else if (dir[1] < 0 || (!dir[1] && k->phot && Tp < k->poff))
        k->phot = 0;
    /* the margin root crossed up (at equality, which choose's strict test misses) */
    if (dir[2] > 0 && k->bhot && k->phot && bb && pb && (k->config == 1 || k->config == 2))
        k->config = 3 - k->config;
    choose(k, Tb, Tp);
    return k->config != before || k->bhot != bb || k->phot != pb;
}

const vtm_type ev_type_cooling_config = {
    EV_TYPE_HEAD("cooling_config"),
    .doc = "EV cooling loop configuration 0/1/2 from battery and powertrain coolant "
           "temperatures with hysteresis (plugin ev)",
    .equations = "battery/powertrain hot flags with hysteresis; config = 0 neither, 1 battery, "
                 "2 powertrain; both: the larger margin T - T_on, switching when it leads by band",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(config),
    .setup = setup,
    .init = init,
    .residual = residual,
    .derive = derive,
    .roots = roots,
    .event = event,
};
