/*
 * effects.c -- the effect kinds of `vtm diagnose` as model transformations.
 *
 * An effect is written as an ordinary model that includes the user's model
 * and adds or patches components of existing types (FORMAT.md: a later
 * definition of a component without `type` patches it key by key). Each kind
 * is one row of `kinds` below: its name, its fitted parameter with unit and
 * bounds, how it finds its targets in a built model, and what it writes:
 *
 *   input_lag  comp.param (a SIGNAL given by a reference, an input column or
 *              a lookup, not a constant) reads a first-order lag of what it
 *              read:   X_P_lag: {type: lag, input: <old>, tau: TAU}
 *                      X: {P: X_P_lag.y}                       tau dy/dt = u - y
 *   sensor_lag a measured variable V = c.v is read through a lag:
 *                      c_v_sensor: {type: lag, input: c.v, tau: TAU}
 *                      sensors: {c.v: c_v_sensor.y}
 *              (the `sensors:` map of model.c: an experiment measuring c.v
 *              reads c_v_sensor.y).
 *   heat_loss  node N (a thermal mass or a liquid volume) loses heat to an
 *              ambient A:  N_loss_A: {type: conductor, a: N, b: A, G: G}
 *              Q = G (T_N - T_A). The ambient: every fixed_temperature of the
 *              model is a candidate; a model without one offers each gas
 *              boundary that supplies fluid, through a fixed_temperature
 *              that follows its T.
 *   heat_gain  node N gets Q = k s for a signal s (each input column that is
 *              not a temperature, and each heat_source's Q that is not one):
 *                      N_gain_S: {type: heat_source, node: N, Q: N_gain_S_k.y}
 *                      N_gain_S_k: {type: gain, input: s, k: K}
 *              k is dimensionless when s is a power; otherwise s first goes
 *              through an identity table from its SI unit to W
 *              (`diag_W_per_<unit>`, linear extrapolation), so k is in W per
 *              SI unit of s and the units of the model still check.
 *   gc_scale   heat exchanger X: Gc -> scale Gc:
 *                      X_Gc_scale: {type: gain, input: <old Gc>, k: SCALE}
 *                      X: {Gc: X_Gc_scale.y}
 *              (a lookup inside the gain keeps the flow magnitude rule).
 *   inlet_offset boundary B that supplies fluid (the `from` of a flow
 *              element): T -> T + dT:
 *                      B_dT: {type: gain, input: 1, k: DT}
 *                      B_T_offset: {type: sum, inputs: [<old T>, B_dT.y]}
 *                      B: {T: B_T_offset.y}
 *   thermostat_shift thermostat H sensing node S: T_open, T_full -> + dT,
 *              written as the element sensing T_S - dT (the same opening):
 *                      H_shift: {type: gain, input: -1, k: DT}
 *                      H_sensed_T: {type: sum, inputs: [S.T, H_shift.y]}
 *                      H_sensed: {type: fixed_temperature, T: H_sensed_T.y}
 *                      H: {sensor: H_sensed}
 *              (no heat flows into H_sensed: only the thermostat reads it).
 *
 * Several effects on one model merge: patches of one component become one
 * patch, and an effect on a parameter another effect already patched wraps
 * that effect's value (a lag of the scaled Gc, say).
 */
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "effects.h"

/* ---- text ------------------------------------------------------------------- */

typedef struct buf {
    char *s;
    size_t n, cap;
    int oom;
} buf;

static void put(buf *b, const char *fmt, ...) VTM__FMT(2, 3);
static void put(buf *b, const char *fmt, ...)
{
    if (b->oom)
        return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        size_t room = b->cap - b->n;
        int k = vsnprintf(b->s ? b->s + b->n : NULL, b->s ? room : 0, fmt, ap);
        va_end(ap);
        if (k < 0) {
            b->oom = 1;
            return;
        }
        if (b->s && (size_t)k < room) {
            b->n += (size_t)k;
            return;
        }
        size_t cap = b->cap ? b->cap : 256;
        while (cap - b->n <= (size_t)k)
            cap *= 2;
        char *ns = vtm__realloc(b->s, cap);
        if (!ns) {
            b->oom = 1;
            return;
        }
        b->s = ns;
        b->cap = cap;
    }
}

/* A scalar as YAML flow text: plain when it is made of safe characters. */
static void put_scalar(buf *b, const char *s)
{
    int safe = *s != 0;
    for (const char *p = s; *p && safe; p++)
        safe = (*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') ||
               *p == '_' || *p == '.' || *p == '+' || *p == '/' || (*p == '-' && p != s) ||
               (*p == '-' && p == s && p[1] >= '0' && p[1] <= '9');
    if (safe) {
        put(b, "%s", s);
        return;
    }
    put(b, "\"");
    for (const char *p = s; *p; p++) {
        if (*p == '"' || *p == '\\')
            put(b, "\\%c", *p);
        else if ((unsigned char)*p < 0x20)
            put(b, "\\x%02x", (unsigned char)*p);
        else
            put(b, "%c", *p);
    }
    put(b, "\"");
}

/* A YAML node in flow style. */
static void put_node(buf *b, const vtm__ynode *n)
{
    if (!n) {
        put(b, "~");
    } else if (n->kind == VTM__YSCALAR) {
        put_scalar(b, n->str);
    } else if (n->kind == VTM__YSEQ) {
        put(b, "[");
        for (int i = 0; i < n->n; i++) {
            put(b, "%s", i ? ", " : "");
            put_node(b, n->items[i]);
        }
        put(b, "]");
    } else {
        put(b, "{");
        for (int i = 0; i < n->n; i++) {
            put(b, "%s", i ? ", " : "");
            put_scalar(b, n->keys[i]->str);
            put(b, ": ");
            put_node(b, n->items[i]);
        }
        put(b, "}");
    }
}

static char *node_text(const vtm__ynode *n)
{
    buf b = {0};
    put_node(&b, n);
    if (b.oom) {
        free(b.s);
        return NULL;
    }
    return b.s ? b.s : vtm__strdup("~");
}

/* An identifier from a name: every character that is not one becomes '_'. */
static void ident(char *out, size_t size, const char *s)
{
    size_t k = 0;
    for (; *s && k + 1 < size; s++)
        out[k++] = ((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') ||
                    (*s >= '0' && *s <= '9') || *s == '_')
                       ? *s
                       : '_';
    out[k] = 0;
}

/* ---- the model's written values ---------------------------------------------- */

/* The YAML value of an undotted key of component definition d, searching its
 * patches from the last (as build.c does). */
static const vtm__ynode *written(const vtm__compdef *d, const char *key)
{
    for (int layer = d->npatches; layer >= 0; layer--) {
        const vtm__ynode *map = layer ? d->patches[layer - 1] : d->def;
        const vtm__ynode *v = vtm__ymap_get(map, key);
        if (v)
            return v;
    }
    return NULL;
}

/* ---- kinds ---------------------------------------------------------------------- */

static const struct kind {
    const char *name, *pname, *unit;
} kinds[VTM__FX_NKINDS] = {
    [VTM__FX_INPUT_LAG] = {"input_lag", "tau", "s"},
    [VTM__FX_SENSOR_LAG] = {"sensor_lag", "tau", "s"},
    [VTM__FX_HEAT_LOSS] = {"heat_loss", "G", "W/K"},
    [VTM__FX_HEAT_GAIN] = {"heat_gain", "k", "*"},
    [VTM__FX_GC_SCALE] = {"gc_scale", "scale", "1"},
    [VTM__FX_INLET_OFFSET] = {"inlet_offset", "dT", "K"},
    [VTM__FX_THERMOSTAT_SHIFT] = {"thermostat_shift", "dT", "K"},
};

const char *vtm__fx_kind_name(vtm__fxkind k) { return k < VTM__FX_NKINDS ? kinds[k].name : "?"; }
const char *vtm__fx_param_name(vtm__fxkind k) { return k < VTM__FX_NKINDS ? kinds[k].pname : "?"; }
const char *vtm__fx_param_unit(vtm__fxkind k) { return k < VTM__FX_NKINDS ? kinds[k].unit : "?"; }

/* ---- candidates ------------------------------------------------------------------- */

typedef struct list {
    vtm__effect *fx;
    int n, cap;
    int oom;
} list;

static vtm__effect *add(list *l, vtm__fxkind k, const char *target, const char *via)
{
    if (l->oom)
        return NULL;
    vtm__effect *nf = vtm__grow(l->fx, &l->cap, l->n + 1, sizeof *nf);
    if (!nf) {
        l->oom = 1;
        return NULL;
    }
    l->fx = nf;
    vtm__effect *e = &l->fx[l->n++];
    memset(e, 0, sizeof *e);
    e->kind = k;
    snprintf(e->target, sizeof e->target, "%s", target);
    snprintf(e->via, sizeof e->via, "%s", via ? via : "");
    return e;
}

/* Lags start at time scales spread over the data, 3 dt .. span/3, and at dt/3
 * (as good as no lag: a fit is never worse than the model without it). */
static void lag_starts(vtm__effect *e, double span, double dt)
{
    double lo = fmax(3 * dt, span * 1e-3), hi = fmax(span / 3, 2 * lo);
    e->nstarts = 4;
    for (int i = 0; i < 3; i++)
        e->starts[i] = lo * pow(hi / lo, (i + 0.5) / 3.0);
    e->start = e->starts[1];
    e->lo = fmax(dt * 1e-2, 1e-6);
    e->hi = 10 * span;
    e->starts[3] = fmax(dt / 3, e->lo);
    e->logscale = 1;
}

static int is_type(const vtm_comp *c, const char *name) { return !strcmp(c->type->name, name); }

/* A node heat can be lost from or added to: a thermal mass or a liquid volume
 * (a gas volume's heat capacity is too small to show it). */
static int heat_node(const vtm_comp *c)
{
    const vtm_node *nd = c->node;
    if (!nd || nd->def.external)
        return 0;
    if (nd->def.kind == VTM_NODE_THERMAL)
        return 1;
    return nd->def.medium && nd->def.medium->kind == VTM_LIQUID;
}

/* A boundary that supplies fluid: the `from` of some flow element. */
static int supplies(const vtm_sim *s, const vtm_comp *c)
{
    for (int i = 0; i < s->nbranches; i++)
        if (s->branches[i]->a && s->branches[i]->a->owner == c)
            return 1;
    return 0;
}

vtm_status vtm__effects_enumerate(vtm_model *m, const char *const *measured, int nmeasured,
                                  double span, double dt, vtm__effect **out, int *nout)
{
    vtm_sim *s = NULL;
    *out = NULL;
    *nout = 0;
    vtm_status st = vtm__build(m, &s);
    if (st) {
        vtm__sim_destroy(s);
        return st;
    }
    if (!(span > 0))
        span = m->stop - m->start;
    if (!(dt > 0))
        dt = span / 1000;
    list l = {0};
    vtm__effect *e;

    /* input_lag: SIGNAL parameters given by a reference, input column or lookup */
    for (int i = 0; i < s->ncomps; i++) {
        const vtm_comp *c = &s->comps[i];
        for (int p = 0; c->type->params[p].name; p++) {
            const vtm_param_desc *pd = &c->type->params[p];
            if (pd->kind != VTM_PARAM_SIGNAL || strchr(pd->name, '.') || !c->pv[p].given)
                continue;
            const vtm_signal *g = c->pv[p].sig;
            if (!g || g->kind == VTM__SIG_CONST || g->kind == VTM__SIG_TIME)
                continue;
            char tg[160];
            snprintf(tg, sizeof tg, "%s.%s", c->def->name, pd->name);
            if ((e = add(&l, VTM__FX_INPUT_LAG, tg, NULL)))
                lag_starts(e, span, dt);
        }
    }
    /* sensor_lag: every measured variable */
    for (int i = 0; i < nmeasured; i++)
        if (vtm__var_find(s, measured[i]) >= 0 && (e = add(&l, VTM__FX_SENSOR_LAG, measured[i], NULL)))
            lag_starts(e, span, dt);

    /* ambients: fixed temperatures, else gas boundaries that supply fluid */
    const char *amb[64];
    int namb = 0;
    for (int i = 0; i < s->ncomps && namb < 64; i++)
        if (is_type(&s->comps[i], "fixed_temperature"))
            amb[namb++] = s->comps[i].def->name;
    for (int i = 0; i < s->ncomps && namb == 0; i++) {
        const vtm_comp *c = &s->comps[i];
        if (is_type(c, "boundary") && c->node && c->node->def.medium &&
            c->node->def.medium->kind == VTM_IDEAL_GAS && supplies(s, c))
            amb[namb++] = c->def->name;
    }
    /* heat_gain signals: input columns that are not temperatures, heat sources' Q */
    const char *sig[64];
    char sigbuf[64][160];
    int nsig = 0;
    for (int i = 0; i < m->ninputs; i++)
        for (int k = 0; k < m->inputs[i]->ncol && nsig < 64; k++) {
            if (!strcmp(m->inputs[i]->unit[k], "K"))
                continue;
            snprintf(sigbuf[nsig], sizeof sigbuf[nsig], "%s.%s", m->inputs[i]->name,
                     m->inputs[i]->colname[k]);
            sig[nsig] = sigbuf[nsig];
            nsig++;
        }
    for (int i = 0; i < s->ncomps && nsig < 64; i++) {
        const vtm_comp *c = &s->comps[i];
        if (!is_type(c, "heat_source") || !c->pv[1].sig || c->pv[1].sig->kind == VTM__SIG_INPUT ||
            c->pv[1].sig->kind == VTM__SIG_CONST)
            continue;
        snprintf(sigbuf[nsig], sizeof sigbuf[nsig], "%s.Q", c->def->name);
        sig[nsig] = sigbuf[nsig];
        nsig++;
    }

    for (int i = 0; i < s->ncomps; i++) {
        const vtm_comp *c = &s->comps[i];
        const char *name = c->def->name;
        if (heat_node(c)) {
            for (int a = 0; a < namb; a++)
                if ((e = add(&l, VTM__FX_HEAT_LOSS, name, amb[a]))) {
                    /* G from 0 up; started at a conductance that moves the node by a
                     * fraction of its heat capacity over the window */
                    e->lo = 0;
                    e->hi = 1e9;
                    e->start = 0;
                    e->nstarts = 1;
                    e->starts[0] = 0;
                }
            for (int k = 0; k < nsig; k++)
                if ((e = add(&l, VTM__FX_HEAT_GAIN, name, sig[k]))) {
                    e->lo = e->hi = 0;
                    e->nstarts = 1;
                }
        }
        if (is_type(c, "heat_exchanger") && (e = add(&l, VTM__FX_GC_SCALE, name, NULL))) {
            e->start = e->starts[0] = 1;
            e->nstarts = 1;
            e->lo = 0;
            e->hi = 20;
        }
        if (is_type(c, "boundary") && supplies(s, c) && (e = add(&l, VTM__FX_INLET_OFFSET, name, NULL))) {
            e->nstarts = 1;
            e->lo = -100;
            e->hi = 100;
        }
        if (is_type(c, "thermostat") && (e = add(&l, VTM__FX_THERMOSTAT_SHIFT, name, NULL))) {
            e->nstarts = 1;
            e->lo = -50;
            e->hi = 50;
        }
    }
    vtm__sim_destroy(s);
    if (l.oom) {
        free(l.fx);
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    /* the fitted parameter's name, as the text below writes it */
    for (int i = 0; i < l.n; i++) {
        vtm__effect *f = &l.fx[i];
        char t[160], v[160];
        ident(t, sizeof t, f->target);
        ident(v, sizeof v, f->via);
        switch (f->kind) {
        case VTM__FX_INPUT_LAG: snprintf(f->param, sizeof f->param, "%s_lag.tau", t); break;
        case VTM__FX_SENSOR_LAG: snprintf(f->param, sizeof f->param, "%s_sensor.tau", t); break;
        case VTM__FX_HEAT_LOSS: snprintf(f->param, sizeof f->param, "%s_loss_%s.G", t, v); break;
        case VTM__FX_HEAT_GAIN: snprintf(f->param, sizeof f->param, "%s_gain_%s_k.k", t, v); break;
        case VTM__FX_GC_SCALE: snprintf(f->param, sizeof f->param, "%s_Gc_scale.k", t); break;
        case VTM__FX_INLET_OFFSET: snprintf(f->param, sizeof f->param, "%s_dT.k", t); break;
        case VTM__FX_THERMOSTAT_SHIFT: snprintf(f->param, sizeof f->param, "%s_shift.k", t); break;
        default: break;
        }
    }
    *out = l.fx;
    *nout = l.n;
    return VTM_OK;
}

/* ---- writing effects -------------------------------------------------------------- */

/* Patches being collected: (component, key) -> value text. */
typedef struct patch {
    char comp[128], key[64];
    char *value;
} patch;

typedef struct edits {
    buf comps, tables, sensors;
    patch *p;
    int np, cap;
    char tabnames[16][64];
    int ntab;
    int oom;
    int bad; /* a target is gone */
    char why[512];
} edits;

/* The value (comp, key) has now: a patch made here, else as the model writes it.
 * The caller frees it. */
static char *current(edits *ed, vtm_model *m, const char *comp, const char *key)
{
    for (int i = ed->np - 1; i >= 0; i--)
        if (!strcmp(ed->p[i].comp, comp) && !strcmp(ed->p[i].key, key))
            return vtm__strdup(ed->p[i].value);
    int ci = vtm__model_comp(m, comp);
    if (ci < 0) {
        ed->bad = 1;
        snprintf(ed->why, sizeof ed->why, "the model has no component %s", comp);
        return NULL;
    }
    const vtm__ynode *n = written(&m->comps[ci], key);
    if (!n) {
        ed->bad = 1;
        snprintf(ed->why, sizeof ed->why, "%s.%s is not written in the model", comp, key);
        return NULL;
    }
    return node_text(n);
}

static void set_patch(edits *ed, const char *comp, const char *key, char *value /* owned */)
{
    if (!value) {
        ed->oom = 1;
        return;
    }
    for (int i = 0; i < ed->np; i++)
        if (!strcmp(ed->p[i].comp, comp) && !strcmp(ed->p[i].key, key)) {
            free(ed->p[i].value);
            ed->p[i].value = value;
            return;
        }
    patch *np = vtm__grow(ed->p, &ed->cap, ed->np + 1, sizeof *np);
    if (!np) {
        free(value);
        ed->oom = 1;
        return;
    }
    ed->p = np;
    snprintf(ed->p[ed->np].comp, sizeof ed->p[ed->np].comp, "%s", comp);
    snprintf(ed->p[ed->np].key, sizeof ed->p[ed->np].key, "%s", key);
    ed->p[ed->np++].value = value;
}

/* Split "comp.var" into its component and the rest. */
static int split(const char *ref, char *comp, size_t cs, const char **rest)
{
    const char *dot = strchr(ref, '.');
    if (!dot || (size_t)(dot - ref) >= cs)
        return -1;
    memcpy(comp, ref, (size_t)(dot - ref));
    comp[dot - ref] = 0;
    *rest = dot + 1;
    return 0;
}

/* The identity table from SI unit `unit` to W (heat_gain on a signal that is
 * not a power); its name. */
static const char *unit_table(edits *ed, const char *unit)
{
    char id[48], name[64];
    ident(id, sizeof id, unit);
    snprintf(name, sizeof name, "diag_W_per_%s", id);
    for (int i = 0; i < ed->ntab; i++)
        if (!strcmp(ed->tabnames[i], name))
            return ed->tabnames[i];
    if (ed->ntab >= 16)
        return NULL;
    snprintf(ed->tabnames[ed->ntab], sizeof ed->tabnames[0], "%s", name);
    put(&ed->tables, "  %s:   # the signal in %s, read as W (k is then in W per %s)\n", name,
        unit, unit);
    put(&ed->tables, "    x: {unit: ");
    put_scalar(&ed->tables, unit);
    put(&ed->tables, ", values: [-1, 1]}\n    y: {unit: W, values: [-1, 1]}\n"
                     "    extrapolation: linear\n");
    return ed->tabnames[ed->ntab++];
}

/* The SI unit of signal `ref` in model m ("" when it cannot be found). */
static void signal_unit(vtm_model *m, const char *ref, char *unit, size_t size)
{
    char head[128];
    const char *rest;
    unit[0] = 0;
    if (split(ref, head, sizeof head, &rest))
        return;
    int ii = vtm__model_input(m, head);
    if (ii >= 0) {
        const vtm__input *in = m->inputs[ii];
        for (int k = 0; k < in->ncol; k++)
            if (!strcmp(in->colname[k], rest))
                snprintf(unit, size, "%s", in->unit[k]);
        return;
    }
    int ci = vtm__model_comp(m, head);
    if (ci < 0)
        return;
    for (int v = 0; m->comps[ci].type->vars[v].name; v++)
        if (!strcmp(m->comps[ci].type->vars[v].name, rest))
            snprintf(unit, size, "%s", m->comps[ci].type->vars[v].unit);
}

/* The components an effect adds must be new: a definition with a type would
 * replace the model's own component of that name. 1: a clash (ed says it). */
static int clashes(edits *ed, vtm_model *m, const vtm__effect *f, const char *t, const char *v)
{
    static const char *const fmt[VTM__FX_NKINDS][3] = {
        [VTM__FX_INPUT_LAG] = {"%s_lag"},
        [VTM__FX_SENSOR_LAG] = {"%s_sensor"},
        [VTM__FX_HEAT_LOSS] = {"%s_loss_%s", "%s_loss_%s_T"},
        [VTM__FX_HEAT_GAIN] = {"%s_gain_%s", "%s_gain_%s_k"},
        [VTM__FX_GC_SCALE] = {"%s_Gc_scale"},
        [VTM__FX_INLET_OFFSET] = {"%s_dT", "%s_T_offset"},
        [VTM__FX_THERMOSTAT_SHIFT] = {"%s_shift", "%s_sensed_T", "%s_sensed"},
    };
    for (int i = 0; i < 3 && fmt[f->kind][i]; i++) {
        char name[400];
        snprintf(name, sizeof name, fmt[f->kind][i], t, v);
        if (vtm__model_comp(m, name) >= 0) {
            ed->bad = 1;
            snprintf(ed->why, sizeof ed->why, "the model has a component %.100s already (%s on "
                     "%.100s would replace it)", name, kinds[f->kind].name, f->target);
            return 1;
        }
    }
    return 0;
}

static void add_effect(edits *ed, vtm_model *m, const vtm__effect *f, double value)
{
    char t[160], v[160], comp[128], num[64];
    const char *rest = "";
    ident(t, sizeof t, f->target);
    ident(v, sizeof v, f->via);
    snprintf(num, sizeof num, "%.17g", value);
    if (clashes(ed, m, f, t, v))
        return;
    buf *c = &ed->comps;
    put(c, "  # %s on %s%s%s\n", kinds[f->kind].name, f->target, f->via[0] ? " via " : "",
        f->via);
    switch (f->kind) {
    case VTM__FX_INPUT_LAG: {
        if (split(f->target, comp, sizeof comp, &rest)) {
            ed->bad = 1;
            return;
        }
        char *old = current(ed, m, comp, rest);
        if (!old)
            return;
        put(c, "  %s_lag: {type: lag, input: %s, tau: %s}\n", t, old, num);
        free(old);
        set_patch(ed, comp, rest, vtm__strfmt("%s_lag.y", t));
        break;
    }
    case VTM__FX_SENSOR_LAG:
        put(c, "  %s_sensor: {type: lag, input: %s, tau: %s}\n", t, f->target, num);
        put(&ed->sensors, "  %s: %s_sensor.y\n", f->target, t);
        break;
    case VTM__FX_HEAT_LOSS:
        if (vtm__model_comp(m, f->via) >= 0 &&
            strcmp(m->comps[vtm__model_comp(m, f->via)].type->name, "boundary") == 0) {
            /* a gas boundary as the ambient: a thermal node that follows its T */
            put(c, "  %s_loss_%s_T: {type: fixed_temperature, T: %s.T}\n", t, v, f->via);
            put(c, "  %s_loss_%s: {type: conductor, a: %s, b: %s_loss_%s_T, G: %s}\n", t, v,
                f->target, t, v, num);
        } else {
            put(c, "  %s_loss_%s: {type: conductor, a: %s, b: %s, G: %s}\n", t, v, f->target,
                f->via, num);
        }
        break;
    case VTM__FX_HEAT_GAIN: {
        char unit[64];
        signal_unit(m, f->via, unit, sizeof unit);
        put(c, "  %s_gain_%s: {type: heat_source, node: %s, Q: %s_gain_%s_k.y}\n", t, v,
            f->target, t, v);
        if (!unit[0] || !strcmp(unit, "W") || !strcmp(unit, "1")) {
            put(c, "  %s_gain_%s_k: {type: gain, input: %s, k: %s}\n", t, v, f->via, num);
        } else {
            const char *tab = unit_table(ed, unit);
            if (!tab) {
                ed->bad = 1;
                snprintf(ed->why, sizeof ed->why, "too many signal units");
                return;
            }
            put(c, "  %s_gain_%s_k: {type: gain, input: {lookup: %s, x: %s}, k: %s}\n", t, v,
                tab, f->via, num);
        }
        break;
    }
    case VTM__FX_GC_SCALE: {
        char *old = current(ed, m, f->target, "Gc");
        if (!old)
            return;
        put(c, "  %s_Gc_scale: {type: gain, input: %s, k: %s}\n", t, old, num);
        free(old);
        set_patch(ed, f->target, "Gc", vtm__strfmt("%s_Gc_scale.y", t));
        break;
    }
    case VTM__FX_INLET_OFFSET: {
        char *old = current(ed, m, f->target, "T");
        if (!old)
            return;
        put(c, "  %s_dT: {type: gain, input: 1, k: %s}\n", t, num);
        put(c, "  %s_T_offset: {type: sum, inputs: [%s, %s_dT.y]}\n", t, old, t);
        free(old);
        set_patch(ed, f->target, "T", vtm__strfmt("%s_T_offset.y", t));
        break;
    }
    case VTM__FX_THERMOSTAT_SHIFT: {
        char *old = current(ed, m, f->target, "sensor");
        if (!old)
            return;
        put(c, "  %s_shift: {type: gain, input: -1, k: %s}\n", t, num);
        put(c, "  %s_sensed_T: {type: sum, inputs: [%s.T, %s_shift.y]}\n", t, old, t);
        put(c, "  %s_sensed: {type: fixed_temperature, T: %s_sensed_T.y}\n", t, t);
        free(old);
        set_patch(ed, f->target, "sensor", vtm__strfmt("%s_sensed", t));
        break;
    }
    default:
        ed->bad = 1;
    }
}

char *vtm__effects_text(vtm_model *m, const char *model_path, const char *name,
                        const char *header, const vtm__effect *fx, const double *values, int n)
{
    edits ed = {0};
    /* the values set on the model (vtm_model_set_param, --set) first, as patches: the
     * written model runs with them and the effects apply to them */
    for (int i = 0; i < m->noverrides; i++) {
        const vtm__override *ov = &m->overrides[i];
        set_patch(&ed, m->comps[ov->comp].name, m->comps[ov->comp].type->params[ov->param].name,
                  vtm__strfmt("%.17g", ov->value));
    }
    for (int i = 0; i < n && !ed.bad; i++)
        add_effect(&ed, m, &fx[i], values[i]);
    buf out = {0};
    if (header)
        put(&out, "%s", header);
    put(&out, "vtm: 1\nname: ");
    put_scalar(&out, name ? name : "diagnosed");
    put(&out, "\ninclude: [");
    put_scalar(&out, model_path);
    put(&out, "]\n");
    if (ed.tables.n)
        put(&out, "tables:\n%s", ed.tables.s);
    put(&out, "components:\n%s", ed.comps.s ? ed.comps.s : "");
    /* one patch per component, keys in the order they were patched */
    for (int i = 0; i < ed.np; i++) {
        int first = 1;
        for (int j = 0; j < i; j++)
            first &= strcmp(ed.p[j].comp, ed.p[i].comp) != 0;
        if (!first)
            continue;
        put(&out, "  %s: {", ed.p[i].comp);
        for (int j = i, k = 0; j < ed.np; j++)
            if (!strcmp(ed.p[j].comp, ed.p[i].comp))
                put(&out, "%s%s: %s", k++ ? ", " : "", ed.p[j].key, ed.p[j].value);
        put(&out, "}\n");
    }
    if (ed.sensors.n)
        put(&out, "sensors:\n%s", ed.sensors.s);
    int oom = ed.oom || out.oom || ed.comps.oom || ed.tables.oom || ed.sensors.oom;
    for (int i = 0; i < ed.np; i++)
        free(ed.p[i].value);
    free(ed.p);
    free(ed.comps.s);
    free(ed.tables.s);
    free(ed.sensors.s);
    if (ed.bad || oom) {
        if (ed.bad)
            vtm__fail(m->ctx, VTM_EINVAL, NULL, "diagnose: cannot write the effect: %s",
                      ed.why[0] ? ed.why : "its target is not in the model");
        else
            vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
        free(out.s);
        return NULL;
    }
    return out.s;
}
