/*
 * build.c -- stage 3: a model to a system of equations.
 *
 * For every component definition the core reads the parameters its type's
 * descriptor declares (converting quantities to SI, resolving nodes, media,
 * tables and signals), then calls the type's setup, which declares unknowns,
 * equations, variables and nodes. Setup is run on demand: a component that
 * asks for a node or a variable of another one gets that one set up first,
 * so no ordering is imposed on the model file. Then signals are resolved to
 * unknowns or derived variables, fluid networks are checked (one pressure
 * reference per closed liquid loop), every component reserves its Jacobian
 * entries and the core builds the CSC pattern once.
 */
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include <btf.h>

#include "internal.h"
#include "units.h"
#include "components/law.h"

static vtm_status comp_setup(vtm_sim *s, vtm_comp *c);
static double sig_value(vtm_eval *ev, const vtm_signal *g);

/* ---- YAML access through the descriptor ---------------------------------- */

/* The YAML value of a (possibly dotted) parameter name, searching patches
 * from the last. *key receives the key node (for marks). */
static const vtm__ynode *def_get(const vtm__compdef *d, const char *name, const vtm__ynode **key)
{
    char head[128];
    const char *dot = strchr(name, '.');
    for (int layer = d->npatches; layer >= 0; layer--) {
        const vtm__ynode *map = layer ? d->patches[layer - 1] : d->def;
        if (!dot) {
            const vtm__ynode *v = vtm__ymap_get_key(map, name, key);
            if (v)
                return v;
            continue;
        }
        size_t hl = (size_t)(dot - name);
        if (hl >= sizeof head)
            return NULL;
        memcpy(head, name, hl);
        head[hl] = 0;
        const vtm__ynode *sub = vtm__ymap_get(map, head);
        if (sub && sub->kind == VTM__YMAP) {
            const vtm__ynode *v = vtm__ymap_get_key(sub, dot + 1, key);
            if (v)
                return v;
            /* a group written in a later layer replaces the earlier group */
            return NULL;
        }
    }
    return NULL;
}

static vtm_status fail_node(vtm_sim *s, const vtm__ynode *n, const vtm__mark *fallback,
                            const char *fmt, ...) VTM__FMT(4, 5);
static vtm_status fail_node(vtm_sim *s, const vtm__ynode *n, const vtm__mark *fallback,
                            const char *fmt, ...)
{
    char buf[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    return vtm__fail(s->ctx, VTM_EMODEL, n ? &n->mark : fallback, "%s", buf);
}

/* Every key the component wrote must be a parameter of its type. */
static vtm_status check_comp_keys(vtm_sim *s, vtm_comp *c)
{
    const vtm_type *t = c->type;
    const vtm__compdef *d = c->def;
    const char *names[256];
    int nn = 0;
    for (int i = 0; t->params[i].name && nn < 255; i++)
        names[nn++] = t->params[i].name;
    names[nn++] = "type";
    for (int layer = 0; layer <= d->npatches; layer++) {
        const vtm__ynode *map = layer ? d->patches[layer - 1] : d->def;
        for (int k = 0; k < map->n; k++) {
            const char *key = map->keys[k]->str;
            int ok = 0, group = 0;
            size_t kl = strlen(key);
            for (int i = 0; i < nn && !ok; i++) {
                ok = strcmp(names[i], key) == 0;
                if (!ok && strncmp(names[i], key, kl) == 0 && names[i][kl] == '.')
                    group = 1;
            }
            if (ok)
                continue;
            if (group && map->items[k]->kind == VTM__YMAP) {
                const vtm__ynode *sub = map->items[k];
                for (int q = 0; q < sub->n; q++) {
                    char full[256];
                    snprintf(full, sizeof full, "%s.%s", key, sub->keys[q]->str);
                    int found = 0;
                    const char *sn[64];
                    int ns = 0;
                    for (int i = 0; i < nn; i++) {
                        if (strcmp(names[i], full) == 0)
                            found = 1;
                        if (strncmp(names[i], key, kl) == 0 && names[i][kl] == '.' && ns < 64)
                            sn[ns++] = names[i] + kl + 1;
                    }
                    if (!found) {
                        const char *near = vtm__nearest(sub->keys[q]->str, sn, ns);
                        return fail_node(s, sub->keys[q], NULL,
                                         "%s (%s) has no parameter '%s'%s%s%s", c->def->name,
                                         t->name, full, near ? " (did you mean '" : "",
                                         near ? near : "", near ? "'?)" : "");
                    }
                }
                continue;
            }
            if (group)
                return fail_node(s, map->items[k], NULL, "%s (%s): %s must be a mapping",
                                 c->def->name, t->name, key);
            const char *near = vtm__nearest(key, names, nn);
            return fail_node(s, map->keys[k], NULL, "%s (%s) has no parameter '%s'%s%s%s",
                             c->def->name, t->name, key, near ? " (did you mean '" : "",
                             near ? near : "", near ? "'?)" : "; `vtm types` lists them");
        }
    }
    return VTM_OK;
}

/* ---- pools ----------------------------------------------------------------- */

/* What every residual reads of every component (its instance data, its
 * nodes, its parameters' signals), allocated in build order from chunks, one
 * pool per kind: a component's objects follow the previous component's at a
 * fixed stride instead of lying between the build's other allocations (a
 * volume's 7 parameter values, 1.2 kB, sat between two volumes' instance
 * data). On a ring of N = 3000 the residual layer missed a 512 kB cache
 * about 12 lines per node and call (valgrind --tool=cachegrind); the time per
 * step grew faster than N, the N+1 floor's did not. Freed with the
 * simulation (vtm__sim_destroy). Under AddressSanitizer every object keeps its
 * own allocation, so an overflow is still caught at its end. */
#if defined(__SANITIZE_ADDRESS__)
#define VTM__POOLED 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VTM__POOLED 0
#endif
#endif
#ifndef VTM__POOLED
#define VTM__POOLED 1
#endif
#define VTM__POOL_CHUNK 65536

typedef struct vtm__pool {
    struct vtm__pool *prev; /* the previous chunk */
    size_t used, cap;
    _Alignas(16) unsigned char mem[];
} vtm__pool;

/* n bytes, zeroed, 16-aligned, from *pool; NULL when out of memory. */
static void *pool_alloc(vtm__pool **pool, size_t n)
{
    if (!VTM__POOLED)
        return vtm__alloc(n);
    n = (n ? n + 15 : 16) & ~(size_t)15;
    vtm__pool *p = *pool;
    if (!p || p->cap - p->used < n) {
        size_t cap = n > VTM__POOL_CHUNK ? n : VTM__POOL_CHUNK;
        vtm__pool *q = vtm__alloc(sizeof *q + cap);
        if (!q)
            return NULL;
        q->prev = p;
        q->cap = cap;
        *pool = p = q;
    }
    void *r = p->mem + p->used;
    p->used += n;
    return r;
}

/* An object of pool_alloc given back: only without pools (the chunks go at
 * the end, pool_free). */
static void pool_release(void *obj)
{
    if (!VTM__POOLED)
        free(obj);
}

static void pool_free(vtm__pool **pool)
{
    while (*pool) {
        vtm__pool *p = *pool;
        *pool = p->prev;
        free(p);
    }
}

/* ---- signals --------------------------------------------------------------- */

static vtm_signal *signal_new(vtm_sim *s)
{
    vtm_signal *g = pool_alloc(&s->pool_sig, sizeof *g);
    if (!g)
        return NULL;
    g->var = -1;
    g->next_owned = s->owned_signals;
    s->owned_signals = g;
    return g;
}

/* "no table 'X'", with the nearest table name. */
static vtm_status fail_no_table(vtm_sim *s, const vtm__ynode *n)
{
    const char *names[512];
    int nt = 0;
    for (int i = 0; i < s->model->ntables && nt < 512; i++)
        names[nt++] = s->model->tables[i]->name;
    const char *name = n->kind == VTM__YSCALAR ? n->str : "?";
    const char *near = n->kind == VTM__YSCALAR ? vtm__nearest(name, names, nt) : NULL;
    return fail_node(s, n, NULL, "no table '%s'%s%s%s", name, near ? " (did you mean '" : "",
                     near ? near : "", near ? "'?)" : "");
}

/* A reference is written "name.var..." with identifier characters and dots. */
static int looks_like_reference(const char *str)
{
    if (!((*str >= 'a' && *str <= 'z') || (*str >= 'A' && *str <= 'Z')))
        return 0;
    int dots = 0;
    for (const char *p = str; *p; p++) {
        if (*p == '.')
            dots++;
        else if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') ||
                   (*p >= '0' && *p <= '9') || *p == '_'))
            return 0;
    }
    return dots > 0 || strcmp(str, "time") == 0;
}

static vtm_status resolve_reference(vtm_sim *s, vtm_signal *g, const char *ref,
                                    const vtm__ynode *n);

static vtm_status parse_signal(vtm_sim *s, vtm_comp *c, const vtm_param_desc *pd,
                               const vtm__ynode *n, vtm_signal **out)
{
    char msg[512];
    vtm_signal *g = signal_new(s);
    if (!g)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    g->mark = n->mark;
    *out = g;
    if (n->kind == VTM__YMAP) {
        const vtm__ynode *tn = vtm__ymap_get(n, "lookup"), *xn = vtm__ymap_get(n, "x"),
                         *yn = vtm__ymap_get(n, "y");
        for (int k = 0; k < n->n; k++) {
            const char *key = n->keys[k]->str;
            if (strcmp(key, "lookup") && strcmp(key, "x") && strcmp(key, "y"))
                return fail_node(s, n->keys[k], NULL, "a lookup has keys lookup, x and y, not '%s'",
                                 key);
        }
        if (!tn || tn->kind != VTM__YSCALAR || !xn)
            return fail_node(s, n, NULL, "%s: a lookup is {lookup: TABLE, x: ..., y: ...}",
                             pd->name);
        int ti = vtm__model_table(s->model, tn->str);
        if (ti < 0)
            return fail_no_table(s, tn);
        g->kind = VTM__SIG_LOOKUP;
        g->table = s->model->tables[ti];
        vtm__strcpy_n(g->unit, sizeof g->unit, g->table->unit);
        static const vtm_param_desc any = {"x", VTM_PARAM_SIGNAL, "*", NULL, NULL, NULL};
        vtm_status st = parse_signal(s, c, &any, xn, &g->x);
        if (st)
            return st;
        if (g->table->dims == 2) {
            if (!yn)
                return fail_node(s, n, NULL, "table %s is 2-D: the lookup needs y", tn->str);
            if ((st = parse_signal(s, c, &any, yn, &g->y)))
                return st;
        } else if (yn) {
            return fail_node(s, yn, NULL, "table %s is 1-D: the lookup takes no y", tn->str);
        }
        return VTM_OK;
    }
    if (n->kind != VTM__YSCALAR)
        return fail_node(s, n, NULL, "%s must be a quantity, a reference or a lookup", pd->name);
    double v;
    if (!n->plain || !looks_like_reference(n->str) || vtm__is_number(n->str, &v)) {
        if (looks_like_reference(n->str) && !vtm__is_number(n->str, &v)) {
            /* a quoted reference ("jacket.T") */
        } else {
            g->kind = VTM__SIG_CONST;
            if (vtm__quantity(s->ctx, n->str, pd->unit, &g->v, g->unit, sizeof g->unit, msg,
                              sizeof msg) != 0)
                return fail_node(s, n, NULL, "%s: %s", pd->name, msg);
            if (strcmp(pd->unit, "*") != 0)
                vtm__strcpy_n(g->unit, sizeof g->unit, pd->unit);
            return VTM_OK;
        }
    }
    /* a reference: kept by name until every component is set up */
    g->kind = 0;
    g->input = (const vtm__input *)n; /* the YAML node, until resolved */
    return VTM_OK;
}

static const char *api_signal_unit(const vtm_signal *g);

/* A reference or lookup must measure what the parameter measures. Units "1"
 * (dimensionless, or not known: a controller's output) and "*" pass. The
 * check waits until every pattern has set the units of its variables (a
 * lag's output measures what its input measures): it is recorded here and
 * made by check_units. */
static vtm_status require_unit(vtm_sim *s, const vtm_signal *g, const char *want,
                               const vtm_signal *like, const char *what)
{
    if (!g || (!like && (!want || !strcmp(want, "*") || !strcmp(want, "1"))))
        return VTM_OK;
    vtm__unit_req *r = vtm__grow(s->unit_reqs, &s->cap_unit_reqs, s->nunit_reqs + 1, sizeof *r);
    if (!r)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    s->unit_reqs = r;
    r = &s->unit_reqs[s->nunit_reqs++];
    r->sig = g;
    r->like = like;
    vtm__strcpy_n(r->unit, sizeof r->unit, want && !like ? want : "");
    vtm__strcpy_n(r->what, sizeof r->what, what ? what : "the value");
    return VTM_OK;
}

static vtm_status check_unit(vtm_sim *s, const vtm_signal *g, const char *want, const char *what)
{
    return require_unit(s, g, want, NULL, what);
}

static vtm_status check_units(vtm_sim *s)
{
    char msg[256];
    for (int i = 0; i < s->nunit_reqs; i++) {
        const vtm__unit_req *r = &s->unit_reqs[i];
        const char *have = api_signal_unit(r->sig);
        const char *want = r->like ? api_signal_unit(r->like) : r->unit;
        if (!want[0] || !strcmp(want, "*") || !strcmp(want, "1") || !have[0] ||
            !strcmp(have, "1") || !strcmp(have, "*") || !strcmp(want, have))
            continue;
        if (vtm__unit_compatible(s->ctx, have, want, msg, sizeof msg) == 1)
            continue;
        return vtm__fail(s->ctx, VTM_EMODEL, &r->sig->mark, "%s takes %s, but this gives %s",
                         r->what, want, have);
    }
    return VTM_OK;
}

/* Resolve every pending reference of a component. */
static vtm_status resolve_signal(vtm_sim *s, vtm_signal *g, const vtm_param_desc *pd)
{
    vtm_status st;
    if (!g)
        return VTM_OK;
    if (g->kind == VTM__SIG_LOOKUP) {
        if ((st = resolve_signal(s, g->x, NULL)) || (st = resolve_signal(s, g->y, NULL)))
            return st;
        if ((st = check_unit(s, g->x, g->table->xunit, "the table's x")))
            return st;
        if (g->y && (st = check_unit(s, g->y, g->table->yunit, "the table's y")))
            return st;
        return pd ? check_unit(s, g, pd->unit, pd->name) : VTM_OK;
    }
    if (g->kind != 0)
        return VTM_OK;
    const vtm__ynode *n = (const vtm__ynode *)g->input;
    g->input = NULL;
    if ((st = resolve_reference(s, g, n->str, n)))
        return st;
    return pd ? check_unit(s, g, pd->unit, pd->name) : VTM_OK;
}

static vtm_status resolve_reference(vtm_sim *s, vtm_signal *g, const char *ref,
                                    const vtm__ynode *n)
{
    vtm_model *m = s->model;
    if (strcmp(ref, "time") == 0) {
        g->kind = VTM__SIG_TIME;
        snprintf(g->unit, sizeof g->unit, "s");
        return VTM_OK;
    }
    const char *dot = strchr(ref, '.');
    char head[256];
    size_t hl = (size_t)(dot - ref);
    if (hl >= sizeof head)
        return fail_node(s, n, NULL, "reference '%s' is too long", ref);
    memcpy(head, ref, hl);
    head[hl] = 0;
    const char *var = dot + 1;
    int ii = vtm__model_input(m, head);
    if (ii >= 0) {
        const vtm__input *in = m->inputs[ii];
        for (int k = 0; k < in->ncol; k++)
            if (strcmp(in->colname[k], var) == 0) {
                g->kind = VTM__SIG_INPUT;
                g->input = in;
                g->idx = k;
                vtm__strcpy_n(g->unit, sizeof g->unit, in->unit[k]);
                return VTM_OK;
            }
        const char *near = vtm__nearest(var, (const char *const *)in->colname, in->ncol);
        return fail_node(s, n, NULL, "input %s has no column '%s'%s%s%s", head, var,
                         near ? " (did you mean '" : "", near ? near : "", near ? "'?)" : "");
    }
    int ci = vtm__model_comp(m, head);
    if (ci < 0) {
        const char **names = vtm__alloc(sizeof *names * (size_t)(m->ncomps + m->ninputs + 1));
        int nn = 0;
        for (int i = 0; names && i < m->ncomps; i++)
            names[nn++] = m->comps[i].name;
        for (int i = 0; names && i < m->ninputs; i++)
            names[nn++] = m->inputs[i]->name;
        const char *near = names ? vtm__nearest(head, names, nn) : NULL;
        vtm_status st = fail_node(s, n, NULL,
                                  "'%s' refers to '%s', which is no component or input%s%s%s",
                                  ref, head, near ? " (did you mean '" : "", near ? near : "",
                                  near ? "'?)" : "");
        free(names);
        return st;
    }
    vtm_comp *tc = &s->comps[ci];
    vtm_status st = comp_setup(s, tc);
    if (st)
        return st;
    const char *vn[128];
    int nv = 0;
    for (int k = 0; k < tc->nvars; k++) {
        vtm__var *v = &s->vars[tc->first_var + k];
        if (nv < 128)
            vn[nv++] = tc->type->vars[v->var].name;
        if (strcmp(tc->type->vars[v->var].name, var) == 0) {
            if (v->unknown >= 0) {
                g->kind = VTM__SIG_UNKNOWN;
                g->idx = v->unknown;
            } else {
                g->kind = VTM__SIG_DERIVED;
                g->idx = tc->first_var + k;
            }
            g->var = tc->first_var + k;
            g->sim = s;
            vtm__strcpy_n(g->unit, sizeof g->unit, v->unit);
            return VTM_OK;
        }
    }
    const char *near = vtm__nearest(var, vn, nv);
    return fail_node(s, n, NULL, "%s (%s) has no variable '%s'%s%s%s", head, tc->type->name, var,
                     near ? " (did you mean '" : "", near ? near : "",
                     near ? "'?)" : "");
}

/* ---- parameters ------------------------------------------------------------ */

static vtm_status node_ref(vtm_sim *s, const vtm__ynode *n, vtm_node **out)
{
    vtm_model *m = s->model;
    if (n->kind != VTM__YSCALAR)
        return fail_node(s, n, NULL, "a node is named by a component name");
    int ci = vtm__model_comp(m, n->str);
    if (ci < 0) {
        const char **names = vtm__alloc(sizeof *names * (size_t)(m->ncomps + 1));
        for (int i = 0; names && i < m->ncomps; i++)
            names[i] = m->comps[i].name;
        const char *near = names ? vtm__nearest(n->str, names, m->ncomps) : NULL;
        vtm_status st = fail_node(s, n, NULL, "no component '%s'%s%s%s", n->str,
                                  near ? " (did you mean '" : "", near ? near : "",
                                  near ? "'?)" : "");
        free(names);
        return st;
    }
    vtm_comp *tc = &s->comps[ci];
    vtm_status st = comp_setup(s, tc);
    if (st)
        return st;
    if (tc->node) {
        *out = tc->node;
        return VTM_OK;
    }
    return fail_node(s, n, NULL, "%s is a %s, not a node (a volume, boundary, thermal_mass or "
                                 "fixed_temperature)",
                     n->str, tc->type->name);
}

/* vtm__quantity, answered once per text and unit in a build: the instances of a type repeat
 * their defaults and, often, their written values (the ring's volumes). Refusals are not
 * remembered: each is asked again, for its message. */
static int quantity_memo(vtm_sim *s, const char *text, const char *unit, double *q, char *si,
                         size_t si_size, char *msg, size_t msgsize)
{
    if (!text || si_size != sizeof s->qmemo->si)
        return vtm__quantity(s->ctx, text, unit, q, si, si_size, msg, msgsize);
    int head = vtm__index_get(&s->qmemo_ix, text);
    for (int k = head; k >= 0; k = s->qmemo[k].next)
        if (s->qmemo[k].unit == unit) {
            *q = s->qmemo[k].q;
            memcpy(si, s->qmemo[k].si, si_size);
            return 0;
        }
    int rc = vtm__quantity(s->ctx, text, unit, q, si, si_size, msg, msgsize);
    if (rc != 0)
        return rc;
    struct vtm__qmemo *e = vtm__grow(s->qmemo, &s->cap_qmemo, s->nqmemo + 1, sizeof *e);
    if (!e)
        return 0; /* not remembered: asked again next time */
    s->qmemo = e;
    e = &s->qmemo[s->nqmemo];
    e->unit = unit;
    e->q = *q;
    memcpy(e->si, si, si_size);
    e->next = head;
    if (vtm__index_put(&s->qmemo_ix, text, s->nqmemo) == 0)
        s->nqmemo++;
    return 0;
}

static vtm_status read_param(vtm_sim *s, vtm_comp *c, int pi)
{
    const vtm_param_desc *pd = &c->type->params[pi];
    vtm__pvalue *pv = &c->pv[pi];
    const vtm__ynode *key = NULL, *n = def_get(c->def, pd->name, &key);
    char msg[512];
    vtm__ynode tmp = {0};
    pv->mark = c->def->mark;
    if (!n) {
        if (!pd->def) {
            const char *unit = pd->unit && strcmp(pd->unit, "1") && strcmp(pd->unit, "*") ? pd->unit : NULL;
            return vtm__fail(s->ctx, VTM_EMODEL, &c->def->mark,
                             "%s (%s) needs parameter '%s'%s%s%s%s%s", c->def->name,
                             c->type->name, pd->name, pd->doc ? ": " : "", pd->doc ? pd->doc : "",
                             unit ? " [" : "", unit ? unit : "", unit ? "]" : "");
        }
        if (!*pd->def)
            return VTM_OK; /* optional, not given */
        tmp.kind = VTM__YSCALAR;
        tmp.str = (char *)pd->def;
        tmp.plain = 1;
        tmp.mark = c->def->mark;
        n = &tmp;
    } else {
        pv->given = 1;
        pv->mark = n->mark;
    }
    vtm_status st = VTM_OK;
    switch (pd->kind) {
    case VTM_PARAM_QUANTITY:
        if (n->kind != VTM__YSCALAR)
            return fail_node(s, n, NULL, "%s must be a quantity", pd->name);
        if (quantity_memo(s, n->str, pd->unit, &pv->q, pv->unit, sizeof pv->unit, msg,
                          sizeof msg) != 0)
            return fail_node(s, n, NULL, "%s: %s", pd->name, msg);
        for (int i = 0; i < s->model->noverrides; i++)
            if (s->model->overrides[i].comp == c->index && s->model->overrides[i].param == pi) {
                pv->q = s->model->overrides[i].value;
                pv->given = 1;
            }
        if (!pv->given && n == &tmp)
            pv->given = 0;
        break;
    case VTM_PARAM_SIGNAL: {
        const vtm__override *ov = NULL;
        for (int i = 0; i < s->model->noverrides; i++)
            if (s->model->overrides[i].comp == c->index && s->model->overrides[i].param == pi)
                ov = &s->model->overrides[i];
        st = parse_signal(s, c, pd, n, &pv->sig);
        if (!st && ov && pv->sig->kind != VTM__SIG_CONST) {
            /* --set of a reference or a lookup: a constant for this run, at
             * the written value's place */
            char num[40];
            snprintf(num, sizeof num, "%.17g", ov->value);
            vtm__ynode cn = {.kind = VTM__YSCALAR, .str = num, .plain = 1, .mark = n->mark};
            st = parse_signal(s, c, pd, &cn, &pv->sig);
        }
        if (!st && ov && pv->sig->kind == VTM__SIG_CONST)
            pv->sig->v = ov->value;
        break;
    }
    case VTM_PARAM_NODE:
        /* resolved when the component asks for it (setup order on demand) */
        if (n->kind != VTM__YSCALAR)
            return fail_node(s, n, NULL, "%s must name a node", pd->name);
        break;
    case VTM_PARAM_MEDIUM: {
        int mi = n->kind == VTM__YSCALAR ? vtm__model_medium(s->model, n->str) : -1;
        if (mi < 0) {
            const char *names[256];
            int nm = 0;
            for (int i = 0; i < s->model->nmedia && nm < 256; i++)
                names[nm++] = s->model->media[i].name;
            const char *near = n->kind == VTM__YSCALAR ? vtm__nearest(n->str, names, nm) : NULL;
            return fail_node(s, n, NULL, "no medium '%s'%s%s%s (media: section)",
                             n->kind == VTM__YSCALAR ? n->str : "?", near ? " (did you mean '" : "",
                             near ? near : "", near ? "'?)" : "");
        }
        pv->medium = &s->model->media[mi];
        break;
    }
    case VTM_PARAM_TABLE: {
        int ti = n->kind == VTM__YSCALAR ? vtm__model_table(s->model, n->str) : -1;
        if (ti < 0)
            return fail_no_table(s, n);
        pv->table = s->model->tables[ti];
        break;
    }
    case VTM_PARAM_BOOL:
        if (n->kind == VTM__YSCALAR && (!strcmp(n->str, "true") || !strcmp(n->str, "yes") ||
                                        !strcmp(n->str, "on") || !strcmp(n->str, "1")))
            pv->flag = 1;
        else if (n->kind == VTM__YSCALAR && (!strcmp(n->str, "false") || !strcmp(n->str, "no") ||
                                             !strcmp(n->str, "off") || !strcmp(n->str, "0")))
            pv->flag = 0;
        else
            return fail_node(s, n, NULL, "%s must be true or false", pd->name);
        break;
    case VTM_PARAM_CHOICE: {
        const char *p = pd->choices;
        int k = 0;
        pv->flag = -1;
        while (p && *p && n->kind == VTM__YSCALAR) {
            size_t l = strcspn(p, "|");
            if (strlen(n->str) == l && strncmp(p, n->str, l) == 0) {
                pv->flag = k;
                break;
            }
            p += l + (p[l] == '|');
            k++;
        }
        if (pv->flag < 0)
            return fail_node(s, n, NULL, "%s must be one of %s", pd->name, pd->choices);
        break;
    }
    case VTM_PARAM_SIGNALS:
        if (n->kind != VTM__YSEQ || n->n == 0)
            return fail_node(s, n, NULL, "%s must be a non-empty list", pd->name);
        pv->sigs = vtm__alloc(sizeof *pv->sigs * (size_t)n->n);
        if (!pv->sigs)
            return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        for (int i = 0; i < n->n; i++) {
            vtm_signal *g;
            if ((st = parse_signal(s, c, pd, n->items[i], &g)))
                return st;
            pv->sigs[pv->nsigs++] = g;
        }
        break;
    case VTM_PARAM_LIMITS:
        if (n->kind != VTM__YSEQ || n->n != 2)
            return fail_node(s, n, NULL, "%s must be a list [lo, hi]", pd->name);
        for (int i = 0; i < 2; i++) {
            double *v = i ? &pv->hi : &pv->lo;
            char unit[64] = "1";
            if (n->items[i]->kind != VTM__YSCALAR ||
                vtm__quantity(s->ctx, n->items[i]->str, pd->unit, v, unit, sizeof unit, msg,
                              sizeof msg))
                return fail_node(s, n->items[i], NULL, "%s: %s", pd->name,
                                 n->items[i]->kind == VTM__YSCALAR ? msg : "not a quantity");
            if (i == 0 || !strcmp(pv->unit, "1") || !pv->unit[0])
                vtm__strcpy_n(pv->unit, sizeof pv->unit, unit);
        }
        if (!(pv->hi >= pv->lo))
            return fail_node(s, n, NULL, "%s: lo must not exceed hi", pd->name);
        break;
    }
    return st;
}

/* ---- parameter domains --------------------------------------------------------- */

/* The domain of parameter pi with its parameter-named bounds filled in; 0 if
 * a bound's parameter has no value (optional, not given: nothing to compare). */
/* The type's parameter domains, parsed once per build; NULL: parse each time (a domain
 * refused, or no memory). */
static const vtm__domain *type_domains(vtm_sim *s, const vtm_comp *c)
{
    for (int i = s->ndomc - 1; i >= 0; i--)
        if (s->domc[i].type == c->type)
            return s->domc[i].d;
    struct vtm__domcache *dc = vtm__grow(s->domc, &s->cap_domc, s->ndomc + 1, sizeof *dc);
    if (!dc)
        return NULL;
    s->domc = dc;
    vtm__domain *d = vtm__alloc(sizeof *d * (size_t)(c->nparams ? c->nparams : 1));
    if (!d)
        return NULL;
    char msg[256];
    for (int pi = 0; pi < c->nparams; pi++) {
        const vtm_param_desc *pd = &c->type->params[pi];
        if (vtm__domain_parse(c->type, vtm__param_has_domain(pd) ? pd->choices : NULL, &d[pi],
                              msg, sizeof msg)) {
            free(d);
            return NULL;
        }
    }
    dc[s->ndomc].type = c->type;
    dc[s->ndomc++].d = d;
    return d;
}

static int param_domain(const vtm_comp *c, int pi, vtm__domain *d)
{
    char msg[256];
    const vtm_param_desc *pd = &c->type->params[pi];
    const vtm__domain *known = type_domains(c->sim, c);
    if (known)
        *d = known[pi];
    else if (vtm__domain_parse(c->type, vtm__param_has_domain(pd) ? pd->choices : NULL, d, msg,
                               sizeof msg))
        return 0; /* refused at registration; not reached */
    if (d->lo_param >= 0) {
        const vtm_param_desc *bp = &c->type->params[d->lo_param];
        if (!c->pv[d->lo_param].given && !(bp->def && *bp->def))
            d->has_lo = 0;
        d->lo = c->pv[d->lo_param].q;
    }
    if (d->hi_param >= 0) {
        const vtm_param_desc *bp = &c->type->params[d->hi_param];
        if (!c->pv[d->hi_param].given && !(bp->def && *bp->def))
            d->has_hi = 0;
        d->hi = c->pv[d->hi_param].q;
    }
    return 1;
}

static vtm_status domain_fail(vtm_sim *s, vtm_comp *c, int pi, const vtm__domain *d,
                              const vtm__mark *mk, const vtm__ynode *n, double v,
                              const char *unit, const char *extra)
{
    const vtm_param_desc *pd = &c->type->params[pi];
    char dt[256];
    const char *u = unit && *unit && strcmp(unit, "1") && strcmp(unit, "*") ? unit : "";
    vtm__domain_text(c->type, d, u, dt, sizeof dt);
    /* the value as written, and in SI if that reads differently */
    char si[96], val[320];
    snprintf(si, sizeof si, "%.6g%s%s", v, *u ? " " : "", u);
    double bare; /* a bare number is SI already: "-5 = -5 J/K" says nothing */
    if (n && n->kind == VTM__YSCALAR && n->str && strcmp(n->str, si) &&
        !vtm__is_number(n->str, &bare))
        snprintf(val, sizeof val, "%.200s = %s", n->str, si);
    else
        snprintf(val, sizeof val, "%s", si);
    return vtm__fail(s->ctx, VTM_EMODEL, mk, "%s (%s): %s must be %s, not %s%s", c->def->name,
                     c->type->name, pd->name, dt, val, extra ? extra : "");
}

/* The YAML node of a constant's value, for quoting it (NULL for a default). */
static const vtm__ynode *value_node(const vtm_comp *c, int pi)
{
    const vtm_model *m = c->sim->model;
    for (int i = 0; i < m->noverrides; i++)
        if (m->overrides[i].comp == c->index && m->overrides[i].param == pi)
            return NULL; /* set from outside: the file's text is not the value */
    return c->pv[pi].given ? def_get(c->def, c->type->params[pi].name, NULL) : NULL;
}

/* A lookup's table must stay in the domain at its points (between them it is
 * linear, so held or error extrapolation stays there too; linear
 * extrapolation is also checked when evaluated). */
static vtm_status domain_table(vtm_sim *s, vtm_comp *c, int pi, const vtm__domain *d,
                               const vtm_signal *g, const char *unit)
{
    const vtm_table *t = g->table;
    int nz = t->dims == 2 ? t->nx * t->ny : t->nx;
    for (int k = 0; k < nz; k++)
        if (!vtm__domain_holds(d, t->z[k])) {
            char extra[256];
            int i = t->dims == 2 ? k / t->ny : k, j = t->dims == 2 ? k % t->ny : 0;
            if (t->dims == 2)
                snprintf(extra, sizeof extra, ": table %s has it at x = %.6g %s, y = %.6g %s",
                         t->name, t->x[i], t->xunit, t->y[j], t->yunit);
            else
                snprintf(extra, sizeof extra, ": table %s has it at x = %.6g %s", t->name, t->x[i],
                         t->xunit);
            return domain_fail(s, c, pi, d, &g->mark, NULL, t->z[k], unit, extra);
        }
    return VTM_OK;
}

/* One signal value of parameter pi: a constant is checked now, a table at
 * its points, anything else when it is evaluated. */
static vtm_status domain_signal(vtm_sim *s, vtm_comp *c, int pi, const vtm__domain *d,
                                vtm_signal *g, const vtm__ynode *n)
{
    const vtm_param_desc *pd = &c->type->params[pi];
    if (!g)
        return VTM_OK;
    if (g->kind == VTM__SIG_CONST) {
        if (!vtm__domain_holds(d, g->v))
            return domain_fail(s, c, pi, d, &g->mark, n, g->v, pd->unit, NULL);
        return VTM_OK;
    }
    if (g->kind == VTM__SIG_LOOKUP) {
        vtm_status st = domain_table(s, c, pi, d, g, pd->unit);
        if (st)
            return st;
    }
    if (!vtm__param_has_domain(pd))
        return VTM_OK; /* only constants must be finite */
    g->has_dom = 1;
    g->dom = *d;
    g->owner = c;
    g->pidx = pi;
    return VTM_OK;
}

/* An input, once references are resolved: interpolated between its samples
 * and held outside, so its samples bound it. */
static vtm_status domain_input(vtm_sim *s, const vtm_signal *g)
{
    if (!g || !g->has_dom || g->kind != VTM__SIG_INPUT)
        return VTM_OK;
    const vtm__input *in = g->input;
    const vtm_param_desc *pd = &g->owner->type->params[g->pidx];
    for (int i = 0; i < in->nt; i++)
        if (!vtm__domain_holds(&g->dom, in->col[g->idx][i])) {
            char extra[256];
            snprintf(extra, sizeof extra, ": input %s column %s has it at t = %.6g s", in->name,
                     in->colname[g->idx], in->t[i]);
            return domain_fail(s, g->owner, g->pidx, &g->dom, &g->mark, NULL, in->col[g->idx][i],
                               pd->unit, extra);
        }
    return VTM_OK;
}

/* Every value of c against its descriptor's domains (after --set overrides). */
static vtm_status check_domains(vtm_sim *s, vtm_comp *c)
{
    vtm_status st;
    for (int pi = 0; pi < c->nparams; pi++) {
        const vtm_param_desc *pd = &c->type->params[pi];
        vtm__pvalue *pv = &c->pv[pi];
        vtm__domain d;
        if (!param_domain(c, pi, &d))
            continue;
        switch (pd->kind) {
        case VTM_PARAM_QUANTITY:
            if (!pv->given && !(pd->def && *pd->def))
                break;
            if (!vtm__domain_holds(&d, pv->q))
                return domain_fail(s, c, pi, &d, &pv->mark, value_node(c, pi), pv->q,
                                   strcmp(pd->unit, "*") ? pd->unit : pv->unit, NULL);
            break;
        case VTM_PARAM_SIGNAL:
            if ((st = domain_signal(s, c, pi, &d, pv->sig, value_node(c, pi))))
                return st;
            break;
        case VTM_PARAM_SIGNALS: {
            const vtm__ynode *n = value_node(c, pi);
            for (int k = 0; k < pv->nsigs; k++)
                if ((st = domain_signal(s, c, pi, &d, (vtm_signal *)pv->sigs[k],
                                        n && n->kind == VTM__YSEQ && k < n->n ? n->items[k]
                                                                              : NULL)))
                    return st;
            break;
        }
        case VTM_PARAM_LIMITS: {
            const vtm__ynode *n = value_node(c, pi);
            for (int k = 0; pv->given && k < 2; k++) {
                double v = k ? pv->hi : pv->lo;
                const vtm__ynode *item = n && n->kind == VTM__YSEQ && n->n == 2 ? n->items[k] : NULL;
                if (!vtm__domain_holds(&d, v))
                    return domain_fail(s, c, pi, &d, item ? &item->mark : &pv->mark, item, v,
                                       strcmp(pd->unit, "*") ? pd->unit : pv->unit, NULL);
            }
            break;
        }
        default:
            break;
        }
    }
    return VTM_OK;
}

/* ---- setup ------------------------------------------------------------------ */

static vtm_status comp_setup(vtm_sim *s, vtm_comp *c)
{
    if (c->in_setup == 2)
        return VTM_OK;
    if (c->in_setup == 1)
        return vtm__fail(s->ctx, VTM_EMODEL, &c->def->mark,
                         "%s depends on itself through its nodes or references", c->def->name);
    c->in_setup = 1;
    vtm_status st = check_comp_keys(s, c);
    for (int i = 0; !st && i < c->nparams; i++)
        st = read_param(s, c, i);
    if (!st)
        st = check_domains(s, c);
    if (st)
        return st;
    c->first_var = s->nvars;
    c->first_root = s->nroots;
    /* variables: every declared one; unknowns bind them in setup */
    for (int k = 0; c->type->vars[k].name; k++) {
        vtm__var *nv = vtm__grow(s->vars, &s->cap_vars, s->nvars + 1, sizeof *nv);
        if (!nv)
            return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        s->vars = nv;
        vtm__var *v = &s->vars[s->nvars++];
        v->comp = c;
        v->var = k;
        v->unknown = -1;
        v->name = vtm__strjoin(c->def->name, '.', c->type->vars[k].name);
        if (!v->name)
            return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        vtm__strcpy_n(v->unit, sizeof v->unit,
                      strcmp(c->type->vars[k].unit, "*") ? c->type->vars[k].unit : "1");
        c->nvars++;
    }
    s->ctx->code = VTM_OK;
    int rc = c->type->setup(c);
    if (rc == VTM_OK && s->ctx->code != VTM_OK)
        return s->ctx->code; /* an allocation inside a host call failed */
    if (rc != VTM_OK) {
        if (s->ctx->code == VTM_OK)
            vtm__fail(s->ctx, VTM_EMODEL, &c->def->mark, "%s (%s): setup failed", c->def->name,
                      c->type->name);
        return s->ctx->code;
    }
    c->in_setup = 2;
    return VTM_OK;
}

/* ---- structural dependencies of signals -------------------------------------- */

static int comp_deps(vtm_sim *s, vtm_comp *c, int *deps, int *n, int cap, int depth);

/* The parameters a derived variable reads, as its type says (var_inputs):
 * var_reads is 1 when variable `var` of c reads parameter p (every parameter
 * when the type does not say). */
static const char *var_inputs_of(const vtm_comp *c, int var)
{
    const vtm_type *t = c->type;
    return VTM_TYPE_HAS(t, var_inputs) && t->var_inputs ? t->var_inputs[var] : NULL;
}

static int var_declared(const vtm__var *v)
{
    return v->comp && v->unknown < 0 && var_inputs_of(v->comp, v->var);
}

static int var_reads(const vtm_comp *c, int var, int p)
{
    const char *w = var < 0 ? NULL : var_inputs_of(c, var), *name = c->type->params[p].name;
    if (!w)
        return 1;
    size_t ln = strlen(name);
    while (*w) {
        size_t len = strcspn(w, " ");
        if (len == ln && !strncmp(w, name, len))
            return 1;
        w += len + (w[len] == ' ');
    }
    return 0;
}

static int var_deps(vtm_sim *s, vtm__var *v, int *deps, int *n, int cap, int depth);

/* How deep references may nest through derived variables (a guard for the
 * stack: cycles are refused before, and the dependencies of each component
 * are kept once found, so a long chain costs one level per new component). */
#define VTM__DEPS_DEPTH 2000

static int signal_deps(vtm_sim *s, const vtm_signal *g, int *deps, int *n, int cap, int depth)
{
    if (!g || depth > VTM__DEPS_DEPTH)
        return depth > VTM__DEPS_DEPTH ? -2 : 0;
    switch (g->kind) {
    case VTM__SIG_UNKNOWN:
        return vtm__index_add(deps, n, cap, g->idx);
    case VTM__SIG_DERIVED:
        if (var_declared(&s->vars[g->idx]))
            return var_deps(s, &s->vars[g->idx], deps, n, cap, depth + 1);
        return comp_deps(s, s->vars[g->idx].comp, deps, n, cap, depth + 1);
    case VTM__SIG_LOOKUP: {
        int r = signal_deps(s, g->x, deps, n, cap, depth + 1);
        return r ? r : signal_deps(s, g->y, deps, n, cap, depth + 1);
    }
    default:
        return 0;
    }
}

static int node_deps(vtm_sim *s, const vtm_node *nd, int *deps, int *n, int cap, int depth)
{
    if (!nd)
        return 0;
    if (!nd->def.external) {
        int r = vtm__index_add(deps, n, cap, nd->def.T);
        return r ? r : vtm__index_add(deps, n, cap, nd->def.p);
    }
    int r = signal_deps(s, nd->def.T_signal, deps, n, cap, depth + 1);
    return r ? r : signal_deps(s, nd->def.p_signal, deps, n, cap, depth + 1);
}

/* The unknowns of each component (CSR over s->uowner), built once. */
static int owned_unknowns(vtm_sim *s)
{
    if (s->uown_first)
        return 0;
    int nc = s->ncomps;
    s->uown_first = vtm__alloc(sizeof(int) * (size_t)(nc + 1));
    s->uown_list = vtm__alloc(sizeof(int) * (size_t)(s->n + 1));
    int *fill = vtm__alloc(sizeof(int) * (size_t)(nc + 1));
    if (!s->uown_first || !s->uown_list || !fill) {
        free(fill);
        return -1;
    }
    for (int u = 0; u < s->n; u++)
        s->uown_first[s->uowner[u] + 1]++;
    for (int i = 0; i < nc; i++)
        s->uown_first[i + 1] += s->uown_first[i];
    for (int u = 0; u < s->n; u++)
        s->uown_list[s->uown_first[s->uowner[u]] + fill[s->uowner[u]]++] = u;
    free(fill);
    return 0;
}

/* Everything a derived variable of c can depend on: c's unknowns, its
 * signals, the nodes it names. A superset over all modes. Found once per
 * component and kept (c->deps); -1 when more than `cap` (or memory). */
static int collect_deps(vtm_sim *s, vtm_comp *c, int var, int *buf, int *nbp, int depth)
{
    int nb = *nbp, r = 0;
    for (int k = s->uown_first[c->index]; k < s->uown_first[c->index + 1] && !r; k++)
        r = vtm__index_add(buf, &nb, 256, s->uown_list[k]);
    for (int i = 0; i < c->nparams && !r; i++) {
        const vtm__pvalue *pv = &c->pv[i];
        if (!var_reads(c, var, i))
            continue;
        switch (c->type->params[i].kind) {
        case VTM_PARAM_SIGNAL:
            r = signal_deps(s, pv->sig, buf, &nb, 256, depth + 1);
            break;
        case VTM_PARAM_SIGNALS:
            for (int k = 0; k < pv->nsigs && !r; k++)
                r = signal_deps(s, pv->sigs[k], buf, &nb, 256, depth + 1);
            break;
        case VTM_PARAM_NODE:
            r = node_deps(s, pv->node, buf, &nb, 256, depth + 1);
            break;
        default:
            break;
        }
    }
    *nbp = nb;
    return r;
}

/* The unknowns component c's variable var (-1: all of c's) can depend on,
 * found once and kept in (*list, *nlist); *state: 0 not found yet, 1 being
 * found, 2 found, 3 more than 256. Added to deps; -1 too many or out of
 * memory, -2 a cycle or too deep. */
static int kept_deps(vtm_sim *s, vtm_comp *c, int var, int **list, int *nlist, int *state,
                     int *deps, int *n, int cap, int depth)
{
    if (depth > VTM__DEPS_DEPTH || *state == 1)
        return -2;
    if (*state == 0) {
        int buf[256], nb = 0, r;
        *state = 1;
        if (owned_unknowns(s)) {
            *state = 0;
            return -1;
        }
        r = collect_deps(s, c, var, buf, &nb, depth);
        if (r == -2) {
            *state = 0;
            return -2;
        }
        *list = r ? NULL : vtm__alloc(sizeof(int) * (size_t)(nb ? nb : 1));
        if (!r && !*list) {
            *state = 0;
            return -1;
        }
        if (*list)
            memcpy(*list, buf, sizeof(int) * (size_t)nb);
        *nlist = nb;
        *state = r ? 3 : 2;
    }
    if (*state == 3)
        return -1;
    for (int k = 0; k < *nlist; k++)
        if (vtm__index_add(deps, n, cap, (*list)[k]))
            return -1;
    return 0;
}

/* A declared variable's dependencies (var_inputs). */
static int var_deps(vtm_sim *s, vtm__var *v, int *deps, int *n, int cap, int depth)
{
    return kept_deps(s, v->comp, v->var, &v->deps, &v->ndeps, &v->deps_state, deps, n, cap,
                     depth);
}

static int comp_deps(vtm_sim *s, vtm_comp *c, int *deps, int *n, int cap, int depth)
{
    return kept_deps(s, c, -1, &c->deps, &c->ndeps, &c->deps_state, deps, n, cap, depth);
}

/* ---- algebraic loops among derived variables ------------------------------------ */

/* A derived variable depends on the signals and nodes its type's var_inputs
 * lists, or on every one of its component's when the type does not say (the
 * same superset the pattern reserves). Component c "reads" derived variable
 * w of component d when one of c's signals (through lookups, and the signals
 * of the external nodes it names) is w: an edge c -> d labelled w; variable
 * v of c reads w when that signal is one v depends on (variable_graph). A
 * cycle among variables is an algebraic loop: no order evaluates it, whether
 * or not an equation uses it (outputs alone read it too). Found by an
 * iterative depth-first search, linear in the edges. */
typedef struct loop_edge {
    int from, to, var;
} loop_edge;

typedef struct loop_graph {
    loop_edge *e;
    int n, cap;
} loop_graph;

/* all: also references to unknowns (for the order of patterns) */
static int loop_add_signal(vtm_sim *s, loop_graph *g, int from, const vtm_signal *sg, int all)
{
    while (sg) {
        if (sg->kind == VTM__SIG_DERIVED || (all && sg->kind == VTM__SIG_UNKNOWN && sg->var >= 0)) {
            loop_edge *ne = vtm__grow(g->e, &g->cap, g->n + 1, sizeof *ne);
            if (!ne)
                return -1;
            g->e = ne;
            g->e[g->n].from = from;
            g->e[g->n].to = s->vars[sg->var].comp->index;
            g->e[g->n].var = sg->var;
            g->n++;
            return 0;
        }
        if (sg->kind != VTM__SIG_LOOKUP)
            return 0;
        if (loop_add_signal(s, g, from, sg->y, all))
            return -1;
        sg = sg->x;
    }
    return 0;
}

/* Edges of every component's signals and external nodes. 0 or -1 (memory). */
static int reference_graph(vtm_sim *s, loop_graph *g, int all)
{
    for (int ci = 0; ci < s->ncomps; ci++) {
        const vtm_comp *c = &s->comps[ci];
        for (int p = 0; p < c->nparams; p++) {
            const vtm__pvalue *pv = &c->pv[p];
            int r = 0;
            switch (c->type->params[p].kind) {
            case VTM_PARAM_SIGNAL:
                r = loop_add_signal(s, g, ci, pv->sig, all);
                break;
            case VTM_PARAM_SIGNALS:
                for (int k = 0; k < pv->nsigs && !r; k++)
                    r = loop_add_signal(s, g, ci, pv->sigs[k], all);
                break;
            case VTM_PARAM_NODE:
                if (pv->node && pv->node->def.external && pv->node->owner != c) {
                    r = loop_add_signal(s, g, ci, pv->node->def.T_signal, all);
                    if (!r)
                        r = loop_add_signal(s, g, ci, pv->node->def.p_signal, all);
                }
                break;
            default:
                break;
            }
            if (r)
                return -1;
        }
    }
    return 0;
}

/* The same edges between derived variables: variable v of c reads w when one
 * of the parameters v reads (var_inputs; all of them when its type does not
 * say) references w. A cycle here is an algebraic loop; one among components
 * only (a parameter that no variable on the way reads) is none. 0 or -1. */
static int variable_graph(vtm_sim *s, loop_graph *g)
{
    loop_graph pg = {0};
    for (int ci = 0; ci < s->ncomps; ci++) {
        const vtm_comp *c = &s->comps[ci];
        for (int p = 0; p < c->nparams; p++) {
            const vtm__pvalue *pv = &c->pv[p];
            int r = 0;
            pg.n = 0;
            switch (c->type->params[p].kind) {
            case VTM_PARAM_SIGNAL:
                r = loop_add_signal(s, &pg, ci, pv->sig, 0);
                break;
            case VTM_PARAM_SIGNALS:
                for (int k = 0; k < pv->nsigs && !r; k++)
                    r = loop_add_signal(s, &pg, ci, pv->sigs[k], 0);
                break;
            case VTM_PARAM_NODE:
                if (pv->node && pv->node->def.external && pv->node->owner != c) {
                    r = loop_add_signal(s, &pg, ci, pv->node->def.T_signal, 0);
                    if (!r)
                        r = loop_add_signal(s, &pg, ci, pv->node->def.p_signal, 0);
                }
                break;
            default:
                break;
            }
            for (int k = 0; k < c->nvars && !r; k++) {
                int vi = c->first_var + k;
                if (s->vars[vi].unknown >= 0 || !var_reads(c, k, p))
                    continue;
                for (int e = 0; e < pg.n && !r; e++) {
                    loop_edge *ne = vtm__grow(g->e, &g->cap, g->n + 1, sizeof *ne);
                    if (!ne) {
                        r = -1;
                        break;
                    }
                    g->e = ne;
                    g->e[g->n].from = vi;
                    g->e[g->n].to = pg.e[e].var;
                    g->e[g->n].var = pg.e[e].var;
                    g->n++;
                }
            }
            if (r) {
                free(pg.e);
                return -1;
            }
        }
    }
    free(pg.e);
    return 0;
}

/* Depth-first search over the graph. With `order` (ncomps entries) it lists
 * the components so that each comes after those it references (postorder;
 * a cycle is cut anywhere) and reports nothing; without, the first cycle is
 * an algebraic loop. by_var: the graph's nodes are variables (variable_graph). */
static vtm_status graph_search(vtm_sim *s, loop_graph g, int *order, int by_var)
{
    int nc = by_var ? s->nvars : s->ncomps, nord = 0;
    vtm_status st = VTM_OK;
    /* CSR by source component */
    int *first = vtm__alloc(sizeof(int) * (size_t)(nc + 1));
    int *adj = vtm__alloc(sizeof(int) * (size_t)g.n);
    int *color = vtm__alloc(sizeof(int) * (size_t)nc);   /* 0 new, 1 on the path, 2 done */
    int *stack = vtm__alloc(sizeof(int) * (size_t)nc);   /* components on the path */
    int *pos = vtm__alloc(sizeof(int) * (size_t)nc);     /* next edge to follow */
    int *via = vtm__alloc(sizeof(int) * (size_t)nc);     /* edge that reached the entry */
    if (!first || !adj || !color || !stack || !pos || !via) {
        st = vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        goto done;
    }
    for (int k = 0; k < g.n; k++)
        first[g.e[k].from + 1]++;
    for (int i = 0; i < nc; i++)
        first[i + 1] += first[i];
    for (int k = 0; k < g.n; k++)
        adj[first[g.e[k].from] + pos[g.e[k].from]++] = k;
    for (int root = 0; root < nc && !st; root++) {
        if (color[root])
            continue;
        if (first[root] == first[root + 1]) { /* references nothing */
            color[root] = 2;
            if (order)
                order[nord++] = root;
            continue;
        }
        int depth = 0;
        stack[depth] = root;
        pos[root] = first[root];
        via[0] = -1;
        color[root] = 1;
        while (depth >= 0 && !st) {
            int c = stack[depth];
            if (pos[c] == first[c + 1]) {
                color[c] = 2;
                if (order)
                    order[nord++] = c;
                depth--;
                continue;
            }
            int k = adj[pos[c]++], d = g.e[k].to;
            if (color[d] == 2 || (order && color[d] == 1))
                continue;
            if (color[d] == 0) {
                depth++;
                stack[depth] = d;
                via[depth] = k;
                pos[d] = first[d];
                color[d] = 1;
                continue;
            }
            /* d is on the path: the loop is stack[j..depth] and back to d by k */
            int j = depth;
            while (stack[j] != d)
                j--;
            int len = depth - j + 1, start = 0;
            for (int q = 1; q < len; q++)
                if (stack[j + q] < stack[j + start])
                    start = q;
            /* the edge into member q is via[j+q] (q > 0) or k (q == 0) */
            char text[1024] = "";
            size_t tl = 0;
            for (int q = 0; q <= len; q++) {
                int m = (start + q) % len;
                int e = m == 0 ? k : via[j + m];
                tl += (size_t)snprintf(text + tl, tl < sizeof text ? sizeof text - tl : 0, "%s%s",
                                       q ? " -> " : "", s->vars[g.e[e].var].name);
                if (tl >= sizeof text - 8) {
                    snprintf(text + sizeof text - 8, 8, " ...");
                    break;
                }
            }
            const vtm_comp *fc = by_var ? s->vars[stack[j + start]].comp : &s->comps[stack[j + start]];
            st = vtm__fail(s->ctx, VTM_EMODEL, &fc->def->mark,
                           "algebraic loop: %s (each depends on the next through references; "
                           "break it with a state, e.g. a lag)",
                           text);
        }
    }
done:
    free(first);
    free(adj);
    free(color);
    free(stack);
    free(pos);
    free(via);
    return st;
}

/* Inline lookups of tables with `extrapolation: error`, with their owners. */
static int collect_range(vtm_sim *s, int owner, const vtm_signal *g)
{
    for (; g && g->kind == VTM__SIG_LOOKUP; g = g->x) {
        if (g->table->extrap == VTM__EXTRAP_ERROR) {
            int cap = s->cap_range;
            const vtm_signal **ns = vtm__grow(s->range_sigs, &cap, s->nrange + 1, sizeof *ns);
            if (ns)
                s->range_sigs = ns;
            cap = s->cap_range;
            int *no = ns ? vtm__grow(s->range_owner, &cap, s->nrange + 1, sizeof *no) : NULL;
            if (!no)
                return -1;
            s->range_owner = no;
            s->cap_range = cap;
            s->range_sigs[s->nrange] = g;
            s->range_owner[s->nrange++] = owner;
        }
        if (collect_range(s, owner, g->y))
            return -1;
    }
    return 0;
}

static vtm_status collect_range_checks(vtm_sim *s)
{
    for (int ci = 0; ci < s->ncomps; ci++) {
        const vtm_comp *c = &s->comps[ci];
        for (int p = 0; p < c->nparams; p++) {
            const vtm__pvalue *pv = &c->pv[p];
            int r = 0;
            if (c->type->params[p].kind == VTM_PARAM_SIGNAL)
                r = collect_range(s, ci, pv->sig);
            else if (c->type->params[p].kind == VTM_PARAM_SIGNALS)
                for (int k = 0; k < pv->nsigs && !r; k++)
                    r = collect_range(s, ci, pv->sigs[k]);
            if (r)
                return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        }
    }
    return VTM_OK;
}

/* Derived variables are evaluated by recursion (each reads the next when it
 * is read): a chain longer than this would overflow the stack. */
#define VTM__DERIVED_CHAIN 1000

/* With no cycle: the longest chain of derived variables must fit the stack. */
static vtm_status check_chain_depth(vtm_sim *s, loop_graph g)
{
    int nc = s->ncomps;
    int *order = vtm__alloc(sizeof(int) * (size_t)(nc + 1));
    int *depth = vtm__alloc(sizeof(int) * (size_t)(nc + 1));
    int *next = vtm__alloc(sizeof(int) * (size_t)(nc + 1));
    int *first = vtm__alloc(sizeof(int) * (size_t)(nc + 2));
    int *adj = vtm__alloc(sizeof(int) * (size_t)(g.n + 1));
    vtm_status st = VTM_OK;
    if (!order || !depth || !next || !first || !adj || (st = graph_search(s, g, order, 0))) {
        if (!st)
            st = vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        goto done;
    }
    for (int k = 0; k < g.n; k++)
        first[g.e[k].from + 1]++;
    for (int i = 0; i < nc; i++)
        first[i + 1] += first[i];
    for (int i = 0; i < nc; i++)
        next[i] = first[i];
    for (int k = 0; k < g.n; k++)
        adj[next[g.e[k].from]++] = k;
    /* postorder: every component comes after those it reads */
    int worst = -1;
    for (int i = 0; i < nc; i++) {
        int c = order[i];
        depth[c] = 1;
        next[c] = -1;
        for (int q = first[c]; q < first[c + 1]; q++) {
            int d = g.e[adj[q]].to;
            if (depth[d] + 1 > depth[c]) {
                depth[c] = depth[d] + 1;
                next[c] = d;
            }
        }
        if (worst < 0 || depth[c] > depth[worst])
            worst = c;
    }
    if (worst >= 0 && depth[worst] > VTM__DERIVED_CHAIN) {
        int last = worst;
        while (next[last] >= 0)
            last = next[last];
        st = vtm__fail(s->ctx, VTM_EMODEL, &s->comps[worst].def->mark,
                       "%s reads derived variables through a chain of %d components (down "
                       "to %s), more than %d: break it with a state, e.g. a lag",
                       s->comps[worst].def->name, depth[worst], s->comps[last].def->name,
                       VTM__DERIVED_CHAIN);
    }
done:
    free(order);
    free(depth);
    free(next);
    free(first);
    free(adj);
    return st;
}

static vtm_status check_signal_loops(vtm_sim *s)
{
    loop_graph g = {0}, vg = {0};
    vtm_status st = variable_graph(s, &vg) ? vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory")
                    : vg.n ? graph_search(s, vg, NULL, 1) : VTM_OK;
    free(vg.e);
    if (!st && reference_graph(s, &g, 0))
        st = vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    if (!st && g.n)
        st = check_chain_depth(s, g);
    free(g.e);
    return st;
}

/* The order in which to run the patterns: a component after the ones it
 * references, so that a unit a pattern sets (a lag's output measures its
 * input's unit) is there when the next reads it. */
static vtm_status pattern_order(vtm_sim *s, int *order)
{
    loop_graph g = {0};
    vtm_status st = VTM_OK;
    if (reference_graph(s, &g, 1))
        st = vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    else if (g.n)
        st = graph_search(s, g, order, 0);
    else
        for (int i = 0; i < s->ncomps; i++)
            order[i] = i;
    free(g.e);
    return st;
}

/* ---- pattern ---------------------------------------------------------------- */

/* Each component's jac_add positions (csc_pos): twice the entries it reserved
 * (a gradient may add to one entry twice) and a few more, laid out in one
 * block. c->nslots holds the number of pairs its pattern reserved. */
static vtm_status jac_slots(vtm_sim *s)
{
    size_t total = 0;
    for (int i = 0; i < s->ncomps; i++)
        total += 2 * (size_t)s->comps[i].nslots + 4;
    s->slots = vtm__alloc(sizeof *s->slots * (total ? total : 1));
    if (!s->slots)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    vtm__slot *next = s->slots;
    for (int i = 0; i < s->ncomps; i++) {
        vtm_comp *c = &s->comps[i];
        c->nslots = 2 * c->nslots + 4;
        c->slots = next;
        for (int k = 0; k < c->nslots; k++)
            c->slots[k] = (vtm__slot){.eq = -1, .u = -1, .pos = -1};
        next += c->nslots;
    }
    return VTM_OK;
}

static void reserve(vtm_sim *s, vtm_index eq, vtm_index u)
{
    if (eq < 0 || u < 0)
        return;
    if (s->ewriter && eq < s->neq) /* -2: more than one component */
        s->ewriter[eq] = s->ewriter[eq] == -1 || s->ewriter[eq] == s->pattern_comp
                             ? s->pattern_comp
                             : -2;
    vtm__pair *p = vtm__grow(s->pairs, &s->cap_pairs, s->npairs + 1, sizeof *p);
    if (!p) {
        s->ctx->code = VTM_ENOMEM;
        return;
    }
    s->pairs = p;
    s->pairs[s->npairs].col = u;
    s->pairs[s->npairs].row = eq;
    s->npairs++;
}

/* Names of up to `most` items of a set, "a, b, c and 4 more", into buf. */
static void list_names(char *buf, size_t size, char **names, const long *items, long n, int most)
{
    size_t len = 0;
    buf[0] = 0;
    for (long i = 0; i < n && i < most && len < size; i++)
        len += (size_t)snprintf(buf + len, size - len, "%s%s", i ? ", " : "", names[items[i]]);
    if (n > most && len < size)
        snprintf(buf + len, size - len, " and %ld more", n - most);
}

/* A structurally singular system -- one whose equations cannot be matched one
 * to one with its unknowns, whatever the values -- has no solution to start
 * from: refuse it when the model is built, naming the over-determined
 * equations and the unknowns left with too few (two liquid flow sources in
 * series fix one flow twice and leave the pressure between them free). A maximum
 * transversal of the CSC pattern (SuiteSparse BTF, as KLU uses it) finds the
 * structural rank; the sets are the Dulmage-Mendelsohn blocks around the
 * unmatched rows and columns, found by alternating paths. */
static vtm_status check_structure(vtm_sim *s)
{
    long n = s->n, nnz = s->colptr[n];
    if (n == 0)
        return VTM_OK;
    long *match = vtm__alloc(sizeof(long) * (size_t)n);         /* row -> column */
    long *work = vtm__alloc(sizeof(long) * (size_t)(5 * n));
    long *colrow = vtm__alloc(sizeof(long) * (size_t)n);        /* column -> row */
    long *rowptr = vtm__alloc(sizeof(long) * (size_t)(n + 1)), *colind = NULL;
    long *queue = vtm__alloc(sizeof(long) * (size_t)n), *cols = NULL;
    char *seen = vtm__alloc((size_t)n);
    vtm_status st = VTM_OK;
    if (!match || !work || !colrow || !rowptr || !queue || !seen) {
        st = vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        goto out;
    }
    double flops = 0;
    long rank = btf_l_maxtrans(n, n, s->colptr, s->rowind, 0.0, &flops, match, work);
    if (rank == n)
        goto out;
    /* rows by column (CSR) to walk from an equation to its unknowns */
    colind = vtm__alloc(sizeof(long) * (size_t)(nnz ? nnz : 1));
    cols = vtm__alloc(sizeof(long) * (size_t)n);
    if (!colind || !cols) {
        st = vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        goto out;
    }
    for (long j = 0; j < n; j++)
        colrow[j] = -1;
    for (long i = 0; i < n; i++)
        if (match[i] >= 0)
            colrow[match[i]] = i;
    for (long k = 0; k < nnz; k++)
        rowptr[s->rowind[k] + 1]++;
    for (long i = 0; i < n; i++)
        rowptr[i + 1] += rowptr[i];
    memcpy(work, rowptr, sizeof(long) * (size_t)n);
    for (long j = 0; j < n; j++)
        for (long k = s->colptr[j]; k < s->colptr[j + 1]; k++)
            colind[work[s->rowind[k]]++] = j;
    /* over-determined: equations reachable from an unmatched one through
     * unknown -> the equation matched to it */
    long nq = 0, ncols = 0;
    for (long i = 0; i < n; i++)
        if (match[i] < 0) {
            queue[nq++] = i;
            seen[i] = 1;
        }
    long first_row = queue[0];
    for (long h = 0; h < nq; h++)
        for (long k = rowptr[queue[h]]; k < rowptr[queue[h] + 1]; k++) {
            long j = colind[k], r = colrow[j];
            if (r >= 0 && !seen[r]) {
                seen[r] = 1;
                queue[nq++] = r;
                cols[ncols++] = j;
            }
        }
    char eqs[512], unk[512], free_unk[512];
    list_names(eqs, sizeof eqs, s->ename, queue, nq, 6);
    list_names(unk, sizeof unk, s->uname, cols, ncols, 6);
    /* under-determined: unknowns reachable from an unmatched one through
     * equation -> the unknown matched to it */
    memset(seen, 0, (size_t)n);
    nq = 0;
    for (long j = 0; j < n; j++)
        if (colrow[j] < 0) {
            queue[nq++] = j;
            seen[j] = 1;
        }
    for (long h = 0; h < nq; h++)
        for (long k = s->colptr[queue[h]]; k < s->colptr[queue[h] + 1]; k++) {
            long j = match[s->rowind[k]];
            if (j >= 0 && !seen[j]) {
                seen[j] = 1;
                queue[nq++] = j;
            }
        }
    list_names(free_unk, sizeof free_unk, s->uname, queue, nq, 6);
    vtm_comp *oc = &s->comps[s->eowner[first_row]];
    st = vtm__fail(s->ctx, VTM_EMODEL, &oc->def->mark,
                   "the equations cannot determine the unknowns, whatever the values "
                   "(structurally singular: %ld of %ld can be matched): %s over-determine%s %s%s; "
                   "%s %s left with too few equations",
                   rank, n, eqs, ncols == 1 ? "s" : "", ncols ? "" : "no unknown",
                   ncols ? unk : "", free_unk, nq == 1 ? "is" : "are");
out:
    free(match);
    free(work);
    free(colrow);
    free(rowptr);
    free(colind);
    free(queue);
    free(cols);
    free(seen);
    return st;
}

static vtm_status build_csc(vtm_sim *s)
{
    if (s->npairs > 0)
        vtm__pairs_sort(s->pairs, s->npairs);
    int w = 0;
    for (int i = 0; i < s->npairs; i++)
        if (w == 0 || s->pairs[i].col != s->pairs[w - 1].col || s->pairs[i].row != s->pairs[w - 1].row)
            s->pairs[w++] = s->pairs[i];
    s->npairs = w;
    s->nnz = w;
    s->colptr = vtm__alloc(sizeof(long) * (size_t)(s->n + 1));
    s->rowind = vtm__alloc(sizeof(long) * (size_t)(w ? w : 1));
    if (!s->colptr || !s->rowind)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    int k = 0;
    for (int c = 0; c < s->n; c++) {
        s->colptr[c] = k;
        while (k < w && s->pairs[k].col == c) {
            s->rowind[k] = s->pairs[k].row;
            k++;
        }
    }
    s->colptr[s->n] = k;
    /* a structurally empty row or column means a singular system */
    char *rowseen = vtm__alloc((size_t)s->neq + 1);
    if (!rowseen)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    for (int i = 0; i < w; i++)
        rowseen[s->pairs[i].row] = 1;
    for (int c = 0; c < s->n; c++)
        if (s->colptr[c] == s->colptr[c + 1]) {
            free(rowseen);
            vtm_comp *oc = &s->comps[s->uowner[c]];
            return vtm__fail(s->ctx, VTM_EMODEL, &oc->def->mark,
                             "%s: unknown %s appears in no equation", oc->def->name, s->uname[c]);
        }
    for (int r = 0; r < s->neq; r++)
        if (!rowseen[r]) {
            free(rowseen);
            vtm_comp *oc = &s->comps[s->eowner[r]];
            return vtm__fail(s->ctx, VTM_EMODEL, &oc->def->mark,
                             "%s: equation %s depends on no unknown", oc->def->name, s->ename[r]);
        }
    free(rowseen);
    return check_structure(s);
}

/* ---- fluid network checks ---------------------------------------------------- */

static int uf_find(int *parent, int i)
{
    while (parent[i] != i)
        i = parent[i] = parent[parent[i]];
    return i;
}

static vtm_status check_networks(vtm_sim *s)
{
    int nn = s->nnodes;
    if (nn == 0)
        return VTM_OK;
    int *parent = vtm__alloc(sizeof(int) * (size_t)nn);
    if (!parent)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    for (int i = 0; i < nn; i++)
        parent[i] = i;
    for (int b = 0; b < s->nbranches; b++) {
        int x = uf_find(parent, s->branches[b]->a->index), y = uf_find(parent, s->branches[b]->b->index);
        if (x != y)
            parent[x] = y;
    }
    vtm_status st = VTM_OK;
    for (int i = 0; i < nn && !st; i++) {
        vtm_node *nd = s->nodes[i];
        if (nd->def.kind != VTM_NODE_FLUID || nd->def.external)
            continue;
        /* a closed gas vessel (joined only by heat) has its own mass and
         * pressure; a liquid one would have no pressure but its reference */
        if (nd->nbranches == 0 && nd->def.medium->kind == VTM_IDEAL_GAS)
            continue;
        if (nd->nbranches == 0 && !nd->def.reference) {
            st = vtm__fail(s->ctx, VTM_EMODEL, &nd->owner->def->mark,
                           "volume %s is connected to no flow element (a closed liquid vessel "
                           "needs `reference: true` and p0 for its pressure)",
                           nd->owner->def->name);
            break;
        }
        if (nd->def.medium->kind != VTM_LIQUID || uf_find(parent, i) != i)
            continue;
        /* i is the root of a liquid network: count references and boundaries */
        char refs[512] = "", bnds[512] = "";
        int nref = 0, nbnd = 0;
        const vtm_node *first = NULL;
        for (int j = 0; j < nn; j++) {
            vtm_node *o = s->nodes[j];
            if (o->def.kind != VTM_NODE_FLUID || uf_find(parent, j) != i)
                continue;
            if (!o->def.external && !first)
                first = o;
            if (o->def.reference) {
                nref++;
                if (strlen(refs) < 400)
                    snprintf(refs + strlen(refs), sizeof refs - strlen(refs), "%s%s",
                             nref > 1 ? ", " : "", o->owner->def->name);
            } else if (o->def.external) {
                nbnd++;
                if (strlen(bnds) < 400)
                    snprintf(bnds + strlen(bnds), sizeof bnds - strlen(bnds), "%s%s",
                             nbnd > 1 ? ", " : "", o->owner->def->name);
            }
        }
        if (!first)
            continue;
        char members[512] = "";
        int nm = 0;
        for (int j = 0; j < nn; j++) {
            vtm_node *o = s->nodes[j];
            if (o->def.kind == VTM_NODE_FLUID && !o->def.external && uf_find(parent, j) == i &&
                strlen(members) < 400)
                snprintf(members + strlen(members), sizeof members - strlen(members), "%s%s",
                         nm++ ? ", " : "", o->owner->def->name);
        }
        if (nbnd == 0 && nref == 0)
            st = vtm__fail(s->ctx, VTM_EMODEL, &first->owner->def->mark,
                           "the closed liquid loop of %s has no pressure reference: give one of "
                           "its volumes `reference: true` and p0",
                           members);
        else if (nbnd == 0 && nref > 1)
            st = vtm__fail(s->ctx, VTM_EMODEL, &first->owner->def->mark,
                           "the liquid loop of %s has %d pressure references (%s): keep one",
                           members, nref, refs);
        else if (nbnd > 0 && nref > 0)
            st = vtm__fail(s->ctx, VTM_EMODEL, &first->owner->def->mark,
                           "the liquid network of %s has its pressure fixed by boundaries (%s) "
                           "and by references (%s): drop the references",
                           members, bnds, refs);
    }
    free(parent);
    return st;
}

/* ---- build -------------------------------------------------------------------- */

/* Every column of every model input is a variable `INPUT.COLUMN` in the
 * column's SI unit, after the components' own (traces, the API, measure).
 * It reads the input the model holds at build time: an experiment's drive
 * data when the experiment replaced it. The model refuses a component named
 * like an input, so the names cannot clash. */
static vtm_status add_input_vars(vtm_sim *s)
{
    const vtm_model *m = s->model;
    for (int i = 0; i < m->ninputs; i++) {
        const vtm__input *in = m->inputs[i];
        for (int k = 0; k < in->ncol; k++) {
            vtm__var *nv = vtm__grow(s->vars, &s->cap_vars, s->nvars + 1, sizeof *nv);
            if (!nv)
                return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
            s->vars = nv;
            vtm__var *v = &s->vars[s->nvars];
            memset(v, 0, sizeof *v);
            v->unknown = -1;
            v->input = in;
            v->col = k;
            if (!(v->name = vtm__strjoin(in->name, '.', in->colname[k])))
                return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
            vtm__strcpy_n(v->unit, sizeof v->unit, in->unit[k]);
            s->nvars++;
        }
    }
    return VTM_OK;
}

vtm_status vtm__build(vtm_model *m, vtm_sim **out)
{
    vtm_status st;
    vtm_sim *s = vtm__alloc(sizeof *s);
    *out = s;
    if (!s)
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    s->model = m;
    s->ctx = m->ctx;
    s->ncomps = m->ncomps;
    s->comps = vtm__alloc(sizeof *s->comps * (size_t)m->ncomps);
    if (!s->comps)
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    int nvars = 0;
    for (int i = 0; i < m->ncomps; i++) {
        vtm_comp *c = &s->comps[i];
        c->type = m->comps[i].type;
        c->def = &m->comps[i];
        c->sim = s;
        c->index = i;
        int np = 0;
        while (c->type->params[np].name)
            np++;
        c->nparams = np;
        for (int k = 0; c->type->vars[k].name; k++)
            nvars++;
        c->pv = vtm__alloc(sizeof *c->pv * (size_t)(np ? np : 1));
        c->data = pool_alloc(&s->pool_data, c->type->instance_size);
        c->res = VTM_TYPE_HAS(c->type, residual_frame) && c->type->residual_frame
                     ? c->type->residual_frame
                     : vtm__res_plain;
        if (!c->pv || !c->data)
            return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    /* every variable's room at once (comp_setup and add_input_vars would grow it by doubling,
     * each time clearing and copying the whole table) */
    for (int i = 0; i < m->ninputs; i++)
        nvars += m->inputs[i]->ncol;
    vtm__var *vs = vtm__grow(s->vars, &s->cap_vars, nvars, sizeof *vs);
    if (!vs)
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    s->vars = vs;
    for (int i = 0; i < s->ncomps; i++)
        if ((st = comp_setup(s, &s->comps[i])))
            return st;
    if ((st = add_input_vars(s)))
        return st;
    /* references to variables, now that every component declared its own */
    for (int i = 0; i < s->ncomps; i++) {
        vtm_comp *c = &s->comps[i];
        for (int p = 0; p < c->nparams; p++) {
            const vtm_param_desc *pd = &c->type->params[p];
            if (pd->kind == VTM_PARAM_SIGNAL && (st = resolve_signal(s, c->pv[p].sig, pd)))
                return st;
            if (pd->kind == VTM_PARAM_SIGNALS)
                for (int k = 0; k < c->pv[p].nsigs; k++)
                    if ((st = resolve_signal(s, (vtm_signal *)c->pv[p].sigs[k], pd)))
                        return st;
        }
    }
    /* external nodes given by signals */
    for (int i = 0; i < s->nnodes; i++) {
        vtm_node *nd = s->nodes[i];
        if (nd->def.T_signal && (st = resolve_signal(s, (vtm_signal *)nd->def.T_signal, NULL)))
            return st;
        if (nd->def.p_signal && (st = resolve_signal(s, (vtm_signal *)nd->def.p_signal, NULL)))
            return st;
    }
    if ((st = check_signal_loops(s)) || (st = collect_range_checks(s)))
        return st;
    for (int i = 0; i < s->ncomps; i++) {
        const vtm_comp *c = &s->comps[i];
        for (int p = 0; p < c->nparams; p++) {
            if (c->type->params[p].kind == VTM_PARAM_SIGNAL && (st = domain_input(s, c->pv[p].sig)))
                return st;
            for (int k = 0; c->type->params[p].kind == VTM_PARAM_SIGNALS && k < c->pv[p].nsigs; k++)
                if ((st = domain_input(s, c->pv[p].sigs[k])))
                    return st;
        }
    }
    if ((st = check_networks(s)))
        return st;
    if (s->n != s->neq) {
        return vtm__fail(s->ctx, VTM_EINTERNAL, NULL,
                         "the system has %d unknowns but %d equations (a component type declares "
                         "them unevenly)",
                         s->n, s->neq);
    }
    int *order = vtm__alloc(sizeof(int) * (size_t)(s->ncomps + 1));
    if (!order)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    if ((st = pattern_order(s, order))) {
        free(order);
        return st;
    }
    /* the dependencies of derived variables, found in reference order so that
     * each component's builds on those already found (a long chain of gains
     * costs one step per gain, not a walk down the chain for each) */
    for (int i = 0; i < s->ncomps; i++) {
        vtm_comp *c = &s->comps[order[i]];
        int derived_var = 0, tmp[256], nt = 0;
        for (int k = 0; k < c->nvars && !derived_var; k++)
            derived_var = s->vars[c->first_var + k].unknown < 0;
        if (derived_var)
            comp_deps(s, c, tmp, &nt, 256, 0);
    }
    /* which component reserves entries in each equation (reduce.c tears only
     * rows one component writes) */
    s->ewriter = vtm__alloc(sizeof(int) * (size_t)(s->neq ? s->neq : 1));
    if (!s->ewriter) {
        free(order);
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    for (int i = 0; i < s->neq; i++)
        s->ewriter[i] = -1;
    for (int i = 0; i < s->ncomps; i++) {
        vtm_comp *c = &s->comps[order[i]];
        s->ctx->code = VTM_OK;
        int npairs0 = s->npairs;
        s->pattern_comp = c->index;
        if (c->type->pattern && c->type->pattern(c) != VTM_OK)
            st = s->ctx->code ? s->ctx->code
                              : vtm__fail(s->ctx, VTM_EMODEL, &c->def->mark, "%s: pattern failed",
                                          c->def->name);
        else
            st = s->ctx->code;
        if (st) {
            free(order);
            return st;
        }
        c->nslots = s->npairs - npairs0;
    }
    free(order);
    if ((st = jac_slots(s)))
        return st;
    if ((st = check_units(s)))
        return st;
    if ((st = build_csc(s)))
        return st;
    s->y0 = vtm__alloc(sizeof(double) * (size_t)s->n);
    s->yp0 = vtm__alloc(sizeof(double) * (size_t)s->n);
    s->scratchF = vtm__alloc(sizeof(double) * (size_t)s->n);
    s->stored0 = vtm__alloc(sizeof(double) * (size_t)s->ncomps);
    s->acc_scratch = vtm__alloc(sizeof(double) * (size_t)(s->nacc + 1));
    s->acc_comps = vtm__alloc(sizeof(int) * (size_t)s->ncomps);
    if (!s->acc_comps)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    for (int i = 0; i < s->ncomps; i++)
        if (s->comps[i].accounts)
            s->acc_comps[s->nacc_comps++] = i;
    if (!s->y0 || !s->yp0 || !s->scratchF || !s->stored0 || !s->acc_scratch)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    if ((st = vtm__init_values(s, s->y0, s->yp0)))
        return st;
    /* an algebraic loop among derived variables, a misuse of the host table
     * or a non-finite term shows on a trial evaluation */
    if ((st = vtm__trial_eval(s, m->start, s->y0, s->yp0)))
        return st;
    /* series flows aliased (reduce.c): the integrator's system */
    return vtm__reduce_find(s);
}

void vtm__sim_destroy(vtm_sim *s)
{
    if (!s)
        return;
    vtm__sens_free(s); /* its parameters' marks on the built signals (sens.c) */
    vtm__reduce_free(s);
    for (int i = 0; s->comps && i < s->ncomps; i++) {
        vtm_comp *c = &s->comps[i];
        if (c->in_setup == 2 && c->type->cleanup)
            c->type->cleanup(c);
        for (int p = 0; c->pv && p < c->nparams; p++)
            free(c->pv[p].sigs);
        free(c->pv);
        free(c->deps);
        pool_release(c->data);
        free(c->root_dir);
    }
    free(s->comps);
    free(s->slots);
    free(s->jrecs);
    for (int i = 0; i < s->nnodes; i++)
        pool_release(s->nodes[i]);
    free(s->nodes);
    free(s->branches);
    free(s->branch_owner);
    for (int i = 0; i < s->n; i++)
        free(s->uname[i]);
    for (int i = 0; i < s->neq; i++)
        free(s->ename[i]);
    free(s->uname);
    free(s->ename);
    free(s->udiff);
    free(s->uowner);
    free(s->eowner);
    free(s->ewriter);
    for (int i = 0; i < s->nvars; i++) {
        free(s->vars[i].name);
        free(s->vars[i].deps);
    }
    free(s->vars);
    vtm__index_free(&s->var_ix);
    vtm__index_free(&s->qmemo_ix);
    free(s->qmemo);
    for (int i = 0; i < s->ndomc; i++)
        free(s->domc[i].d);
    free(s->domc);
    for (int i = 0; i < s->nacc; i++)
        free(s->acc[i].row);
    free(s->acc);
    while (s->owned_signals) {
        vtm_signal *g = s->owned_signals;
        s->owned_signals = g->next_owned;
        pool_release(g);
    }
    pool_free(&s->pool_data);
    pool_free(&s->pool_node);
    pool_free(&s->pool_sig);
    free(s->unit_reqs);
    free(s->uown_first);
    free(s->uown_list);
    free(s->range_sigs);
    free(s->range_owner);
    free(s->pairs);
    free(s->colptr);
    free(s->rowind);
    free(s->y0);
    free(s->yp0);
    free(s->scratchF);
    free(s->stored0);
    free(s->acc_scratch);
    free(s->acc_comps);
    free(s->out_vars);
    free(s);
}

/* ---- evaluation ------------------------------------------------------------- */

void vtm__eval_begin(vtm_sim *s, vtm_eval *ev, vtm__evmode mode, double t, const double *y,
                     const double *yp)
{
    memset(ev, 0, offsetof(vtm_eval, bad_msg)); /* 512 bytes fewer per evaluation */
    ev->bad_msg[0] = 0;
    ev->sim = s;
    ev->mode = mode;
    ev->t = t;
    ev->y = y;
    ev->yp = yp;
    ev->nf_eq = -1;
    ev->stamp = ++s->stamp;
    if (s->stamp == 0)
        ev->stamp = ++s->stamp;
}

/* A misuse found during an evaluation names the component that made it. While
 * building (vtm check) it is a model error at the component; during a run the
 * run fails (the solver's failure message quotes it, with the time). */
static int eval_end(vtm_sim *s, vtm_eval *ev)
{
    if (!ev->bad && s->late_comp) {
        ev->bad = 1;
        ev->bad_comp = s->late_comp;
        snprintf(ev->bad_msg, sizeof ev->bad_msg, "%s", s->late_msg);
        s->late_comp = NULL;
    }
    if (!ev->bad)
        return 0;
    vtm_comp *c = ev->bad_comp;
    if (s->ida) {
        snprintf(s->invalid_msg, sizeof s->invalid_msg, "%s (%s): %.300s", c ? c->def->name : "?",
                 c ? vtm__type_origin(s->ctx, c->type) : "?", ev->bad_msg);
        s->invalid_t = ev->t;
        vtm__fail(s->ctx, VTM_ESOLVER, NULL, "at t = %.6g s: %s", ev->t, s->invalid_msg);
    } else if (c) {
        vtm__fail(s->ctx, VTM_EMODEL, &c->def->mark, "%s (%s): %s", c->def->name,
                  vtm__type_origin(s->ctx, c->type), ev->bad_msg);
    } else {
        vtm__fail(s->ctx, VTM_EMODEL, NULL, "%s", ev->bad_msg);
    }
    return -1;
}

/* The residual's first non-finite term, named by the component that added it
 * (not the equation's owner: a heat flow lands in a node's equation). */
static int residual_end(vtm_sim *s, vtm_eval *ev)
{
    s->nf_comp = ev->nf_comp ? ev->nf_comp->index : -1;
    s->nf_eq = ev->nf_eq;
    if (!ev->nf_comp)
        return 0;
    if (ev->invalid) /* a component said why: its message, not the NaN it made */
        return 1;
    snprintf(s->invalid_msg, sizeof s->invalid_msg, "%s (%s): its term of equation %s is %g",
             ev->nf_comp->def->name, vtm__type_origin(s->ctx, ev->nf_comp->type),
             ev->nf_eq >= 0 ? s->ename[ev->nf_eq] : "?", ev->nf_value);
    s->invalid_t = ev->t;
    return 1;
}

int vtm__residual(vtm_sim *s, double t, const double *y, const double *yp, double *F)
{
    return vtm__residual_of(s, -1, t, y, yp, F);
}

int vtm__residual_of(vtm_sim *s, int only, double t, const double *y, const double *yp, double *F)
{
    vtm_eval ev;
    vtm__eval_begin(s, &ev, VTM__EV_RESIDUAL, t, y, yp);
    ev.F = F;
    memset(F, 0, sizeof(double) * (size_t)s->neq);
    vtm_comp *c = s->comps + (only < 0 ? 0 : only), *end = only < 0 ? s->comps + s->ncomps : c + 1;
    for (; c < end; c++)
        vtm__comp_residual(c, &ev);
    /* inline lookups with `extrapolation: error`, also where only outputs read them */
    for (int k = 0; k < s->nrange && !ev.invalid; k++) {
        ev.comp = &s->comps[s->range_owner[k]];
        sig_value(&ev, s->range_sigs[k]);
    }
    if (eval_end(s, &ev))
        return -1;
    if (residual_end(s, &ev))
        return 1;
    return ev.invalid ? 1 : 0;
}

int vtm__eval_finish(vtm_sim *s, vtm_eval *ev)
{
    if (eval_end(s, ev))
        return -1;
    if (residual_end(s, ev))
        return 1;
    return ev->invalid ? 1 : 0;
}

int vtm__jacobian_own(vtm_sim *s, const char *which, int torn, double t, const double *y,
                      const double *yp, double cj, double *J)
{
    vtm_eval ev;
    vtm__eval_begin(s, &ev, VTM__EV_JACOBIAN, t, y, yp);
    ev.J = J;
    ev.cj = cj;
    ev.torn = torn;
    ev.tear_eq = -1; /* no equation to solve (branch_law_residual) */
    memset(J, 0, sizeof(double) * (size_t)s->nnz);
    for (int i = 0; i < s->ncomps; i++)
        if (which[i] && s->comps[i].type->jacobian) {
            ev.comp = &s->comps[i];
            ev.comp->type->jacobian(ev.comp, &ev);
        }
    return eval_end(s, &ev);
}

void vtm__eval_ranges(vtm_eval *ev)
{
    vtm_sim *s = ev->sim;
    for (int k = 0; k < s->nrange && !ev->invalid; k++) {
        ev->comp = &s->comps[s->range_owner[k]];
        sig_value(ev, s->range_sigs[k]);
    }
}

int vtm__jacobian(vtm_sim *s, double t, const double *y, const double *yp, double cj, double *J)
{
    return vtm__jacobian_of(s, -1, t, y, yp, cj, J);
}

static void api_jac_add(vtm_eval *ev, vtm_index eq, vtm_index u, double dfdy, double dfdyp);
static void api_branch_jacobian(vtm_eval *ev, const vtm_branch *br, const vtm_dual *P);

/* api_jac_add's first test, in two parts. slot_comp: the component whose
 * slots (csc_pos) the entries go by, where the Jacobian is plain (no
 * sensitivities, no split dF/dy', a J), else NULL; it holds for all of a
 * component's entries, so a caller with several may ask once. slot_add: the
 * entry c's next slot holds, in the pattern, finite values: added there, 1;
 * else 0, nothing done (api_jac_add's general path finds the slot where this
 * left it). */
static inline __attribute__((always_inline)) const vtm_comp *slot_comp(const vtm_eval *ev)
{
    const vtm_comp *c = ev->comp;
    return c && c == ev->slot_comp && c->slots && !ev->sens && !ev->Jp && ev->J ? c : NULL;
}

static inline __attribute__((always_inline)) int slot_add(vtm_eval *ev, const vtm_comp *c,
                                                          vtm_index eq, vtm_index u, double dfdy,
                                                          double dfdyp)
{
    if (ev->slot_k >= c->nslots)
        return 0;
    const vtm__slot *sl = &c->slots[ev->slot_k];
    if (sl->eq != eq || sl->u != u || sl->pos < 0 || !isfinite(dfdy) || !isfinite(dfdyp))
        return 0;
    ev->slot_k++;
    ev->J[sl->pos] += dfdy + ev->cj * dfdyp;
    return 1;
}

/* api_jac_add for a caller that asked slot_comp once (c, or NULL). */
static inline __attribute__((always_inline)) void jac_add_by(vtm_eval *ev, const vtm_comp *c,
                                                             vtm_index eq, vtm_index u,
                                                             double dfdy)
{
    if (!c || !slot_add(ev, c, eq, u, dfdy, 0))
        api_jac_add(ev, eq, u, dfdy, 0);
}


/* d(dp)/dm of the quadratic law in a constant liquid at flow m: law.c's law_dp
 * with its partial, the regularisation api->regularization's (law_jacobian_of
 * and the records' law_jacobian_rec, the same operations in the same order). */
static inline double law_dpm(const vtm_sim *s, const vtm__law *law, const vtm_medium *md,
                             double m)
{
    double reg = s->reg_scale > 1 ? s->reg_scale : 1.0;
    if (law->flow_scale > 0)
        reg *= law->flow_scale;
    double d;
    (void)vtm__law_quadratic(law, m / md->rho, reg, &d);
    return (law->c2 * d + law->c1) / md->rho;
}

/* A law element's Jacobian (vtm__law_element) without its component, where
 * law.c's law_jacobian_plain holds: the quadratic law in a constant liquid
 * between internal nodes. The same entries by the same operations in the
 * same order as resistance.c's jacobian then (so the same bits): the
 * momentum row, then api_branch_jacobian for the transport. 0: not that
 * case, nothing added. The caller checks that c->type is still the type
 * that declared the law. */
static int law_jacobian_of(vtm_eval *ev, const vtm_branch *br, const vtm__law *law)
{
    const vtm_node *a = br->a, *b = br->b;
    const vtm_medium *md = br->medium;
    const vtm_sim *s = ev->sim;
    if (law->power || law->vq || md->kind != VTM_LIQUID || md->table || !a || !b ||
        !(a->plain & b->plain) || (unsigned)br->m >= (unsigned)s->n)
        return 0;
    double dpm = law_dpm(s, law, md, ev->y[br->m]);
    const vtm_comp *sc = slot_comp(ev);
    jac_add_by(ev, sc, br->eq, a->def.p, 1.0);
    jac_add_by(ev, sc, br->eq, b->def.p, -1.0);
    jac_add_by(ev, sc, br->eq, br->m, -dpm);
    api_branch_jacobian(ev, br, NULL); /* its plain case: both nodes internal */
    return 1;
}

static int law_jacobian(vtm_eval *ev, const vtm_comp *c)
{
    return law_jacobian_of(ev, c->law_br, c->law);
}

/* law.c's law_jacobian_plain for any law (a valve's at its opening, a heat
 * exchanger's sides): law_jacobian's case, the same entries as its API
 * calls make, without them; 0: not that case, nothing added. */
int vtm__law_jacobian_host(vtm_eval *ev, const vtm_branch *br, const vtm__law *law)
{
    return br && br->medium && law_jacobian_of(ev, br, law);
}

/* ---- law and capacity elements' entries, resolved once per build ---------- */

enum { JREC_LAW = 1, JREC_CAP };

/* Where a law element's entries (law_jacobian's case) or a capacity
 * element's one entry (vtm__capacity_element) sit among the CSC values. A
 * law element's pos in the order law_jacobian adds them: the momentum row
 * (p_a, p_b, m), the mass rows (a, b; -1 for a node without one, a
 * reference: jac_add skips the index -1), then for m >= 0 and for m < 0 the
 * energy rows of a and of b (m, T_up, p_up each). */
struct vtm__jrec {
    int kind;
    long pos[17];
};

void vtm__capacity_element(vtm_comp *c, const vtm__cap *cap)
{
    c->cap = cap;
    c->cap_type = c->type;
}

/* (eq, u)'s position among the CSC values, -1 if the pattern lacks it. */
static long csc_find(const vtm_sim *s, vtm_index eq, vtm_index u)
{
    if ((unsigned)eq >= (unsigned)s->neq || (unsigned)u >= (unsigned)s->n)
        return -1;
    long lo = s->colptr[u], hi = s->colptr[u + 1], end = hi;
    while (lo < hi) {
        long mid = (lo + hi) / 2;
        if (s->rowind[mid] < eq)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < end && s->rowind[lo] == eq ? lo : -1;
}

/* c's record where law_jacobian's case holds for either flow direction at
 * every state (what it and api_branch_jacobian's plain case test, but the
 * law's kind and c's type, tested at each call) and every entry is in the
 * pattern: 1, else 0. */
static int jrec_law(const vtm_sim *s, const vtm_comp *c, struct vtm__jrec *q)
{
    const vtm_branch *br = c->law_br;
    const vtm_node *a = br ? br->a : NULL, *b = br ? br->b : NULL;
    if (!a || !b || !(a->plain & b->plain) || br->medium->kind != VTM_LIQUID ||
        br->medium->table || (unsigned)br->m >= (unsigned)s->n)
        return 0;
    for (int r = 0; r < 2; r++) {
        const vtm_node *up = r ? b : a;
        vtm_index iT = up->def.T, ip = up->def.p;
        if (up->def.medium->kind != VTM_LIQUID || iT == ip || br->m == iT || br->m == ip)
            return 0;
    }
    q->kind = JREC_LAW;
    q->pos[0] = csc_find(s, br->eq, a->def.p);
    q->pos[1] = csc_find(s, br->eq, b->def.p);
    q->pos[2] = csc_find(s, br->eq, br->m);
    q->pos[3] = csc_find(s, a->flow_mass_eq, br->m);
    q->pos[4] = csc_find(s, b->flow_mass_eq, br->m);
    for (int r = 0; r < 2; r++) {
        const vtm_node *up = r ? b : a;
        for (int side = 0; side < 2; side++) {
            vtm_index e = (side ? b : a)->def.energy_eq;
            long *p = &q->pos[5 + 6 * r + 3 * side];
            p[0] = csc_find(s, e, br->m);
            p[1] = csc_find(s, e, up->def.T);
            p[2] = csc_find(s, e, up->def.p);
        }
    }
    for (int k = 0; k < 17; k++)
        if (q->pos[k] < 0 && !((k == 3 && a->flow_mass_eq < 0) || (k == 4 && b->flow_mass_eq < 0)))
            return 0;
    return 1;
}

/* The records of every law and capacity element (c->jrec), once per build;
 * without memory, none (the components' own jacobians add the same). */
static void jac_records(vtm_sim *s)
{
    s->jrec_state = 1;
    int n = 0;
    for (int i = 0; i < s->ncomps; i++)
        n += s->comps[i].law || s->comps[i].cap;
    free(s->jrecs);
    s->jrecs = n ? vtm__alloc(sizeof *s->jrecs * (size_t)n) : NULL;
    if (!s->jrecs)
        return;
    struct vtm__jrec *q = s->jrecs;
    for (int i = 0; i < s->ncomps; i++) {
        vtm_comp *c = &s->comps[i];
        c->jrec = NULL;
        if (c->law && jrec_law(s, c, q)) {
            c->jrec = q++;
        } else if (c->cap) {
            q->kind = JREC_CAP;
            q->pos[0] = csc_find(s, c->cap->eq, c->cap->u);
            if (q->pos[0] >= 0)
                c->jrec = q++;
        }
    }
}

/* law_jacobian from c's record: the same entries by the same operations in
 * the same order (each J[pos] += v + cj 0, as jac_add adds dF/dy = v), or 0
 * and nothing added where a value is not finite or the law not quadratic
 * (law_jacobian then adds them, or names what is wrong). */
static int law_jacobian_rec(vtm_eval *ev, const vtm_comp *c, const struct vtm__jrec *q)
{
    const vtm__law *law = c->law;
    const vtm_branch *br = c->law_br;
    const vtm_medium *md = br->medium;
    const vtm_sim *s = ev->sim;
    const double *y = ev->y;
    if (law->power || law->vq)
        return 0;
    double m = y[br->m], dpm = law_dpm(s, law, md, m);
    int r = !(m >= 0);
    const vtm_node *up = r ? br->b : br->a;
    const vtm_medium *mu = up->def.medium;
    double b = 1.0 / mu->rho, h = mu->cp * y[up->def.T] + b * y[up->def.p];
    double dm = 0.0 + h * 1.0, dT = 0.0 + m * mu->cp, dp = 0.0 + m * b;
    if (!isfinite(dpm) || !isfinite(dm) || !isfinite(dT) || !isfinite(dp))
        return 0;
    double *J = ev->J, z = ev->cj * 0;
    const long *p = q->pos, *e = q->pos + 5 + 6 * r;
    J[p[0]] += 1.0 + z;
    J[p[1]] += -1.0 + z;
    J[p[2]] += -dpm + z;
    if (p[3] >= 0)
        J[p[3]] += 1.0 + z;
    if (p[4] >= 0)
        J[p[4]] += -1.0 + z;
    J[e[0]] += 1.0 * dm + z;
    J[e[1]] += 1.0 * dT + z;
    J[e[2]] += 1.0 * dp + z;
    J[e[3]] += -1.0 * dm + z;
    J[e[4]] += -1.0 * dT + z;
    J[e[5]] += -1.0 * dp + z;
    return 1;
}

/* volume.c's jacobian from c's record (law.h vtm__cap): 0 and nothing added
 * where a value is not finite (its jacobian names it). */
static int cap_jacobian_rec(vtm_eval *ev, const vtm_comp *c, const struct vtm__jrec *q)
{
    const vtm__cap *k = c->cap;
    double dfdy = *k->rho * *k->V * 0.0 * ev->yp[k->u], dfdyp = *k->rho * *k->V * *k->cp + *k->C_wall;
    if (!isfinite(dfdy) || !isfinite(dfdyp))
        return 0;
    ev->J[q->pos[0]] += dfdy + ev->cj * dfdyp;
    return 1;
}

int vtm__jacobian_of(vtm_sim *s, int only, double t, const double *y, const double *yp, double cj,
                     double *J)
{
    vtm_eval ev;
    vtm__eval_begin(s, &ev, VTM__EV_JACOBIAN, t, y, yp);
    ev.J = J;
    ev.cj = cj;
    if (!s->jrec_state)
        jac_records(s);
    memset(J, 0, sizeof(double) * (size_t)s->nnz);
    for (int i = only < 0 ? 0 : only; i < (only < 0 ? s->ncomps : only + 1); i++) {
        vtm_comp *c = &s->comps[i];
        ev.comp = c;
        const struct vtm__jrec *q = c->jrec;
        if (q && J) { /* a plain Jacobian: no sensitivities, no split dF/dy' */
            if (q->kind == JREC_LAW ? c->type == c->law_type && law_jacobian_rec(&ev, c, q)
                                    : c->type == c->cap_type && cap_jacobian_rec(&ev, c, q))
                continue;
        }
        ev.slot_comp = c; /* csc_pos's reset at its first entry, done here: */
        ev.slot_k = 0;    /* api_jac_add's first test holds from it on */
        if (c->law && c->type == c->law_type && law_jacobian(&ev, c))
            continue;
        if (c->type->jacobian)
            c->type->jacobian(c, &ev);
    }
    return eval_end(s, &ev);
}

int vtm__sens_eval(vtm_sim *s, int only, double t, const double *y, const double *yp, double *Jy,
                   double *Jyp, double *dFdp)
{
    int np = vtm__sens_count(s);
    memset(Jy, 0, sizeof(double) * (size_t)s->nnz);
    memset(Jyp, 0, sizeof(double) * (size_t)s->nnz);
    memset(dFdp, 0, sizeof(double) * (size_t)s->neq * (size_t)np);
    /* the first group also gives dF/dy and dF/dy' */
    for (int lo = 0; lo < (np > 0 ? np : 1); lo += VTM__SENS_GROUP) {
        vtm_eval ev;
        vtm__eval_begin(s, &ev, VTM__EV_JACOBIAN, t, y, yp);
        ev.J = lo == 0 ? Jy : NULL;
        ev.Jp = lo == 0 ? Jyp : NULL;
        ev.dFdp = dFdp;
        ev.sens_lo = lo;
        ev.sens = lo + VTM__SENS_GROUP < np ? lo + VTM__SENS_GROUP : np;
        for (int i = only < 0 ? 0 : only; i < (only < 0 ? s->ncomps : only + 1); i++) {
            ev.comp = &s->comps[i];
            if (ev.comp->type->jacobian)
                ev.comp->type->jacobian(ev.comp, &ev);
            vtm__sens_residual(&ev, ev.comp);
        }
        if (eval_end(s, &ev))
            return -1;
    }
    return 0;
}

vtm_status vtm__init_values_held(vtm_sim *s, double *y, double *yp, const double *base,
                                 const double *dir, double h)
{
    /* twice, so a component may read what another wrote */
    for (int pass = 0; pass < 2; pass++)
        for (int i = 0; i < s->ncomps; i++) {
            vtm_comp *c = &s->comps[i];
            if (c->type->init) {
                vtm_eval ev;
                vtm__eval_begin(s, &ev, VTM__EV_INIT, s->model->start, y, yp);
                ev.comp = c;
                s->ctx->code = VTM_OK;
                if (c->type->init(c, &ev, y) != VTM_OK)
                    return s->ctx->code ? s->ctx->code
                                        : vtm__fail(s->ctx, VTM_EMODEL, &c->def->mark,
                                                    "%s: cannot set initial values", c->def->name);
            }
            for (int u = 0; dir && u < s->n; u++)
                if (dir[u] != 0)
                    y[u] = base[u] + h * dir[u];
        }
    return VTM_OK;
}

vtm_status vtm__init_values(vtm_sim *s, double *y, double *yp)
{
    return vtm__init_values_held(s, y, yp, NULL, NULL, 0);
}

vtm_status vtm__trial_eval(vtm_sim *s, double t, const double *y, const double *yp)
{
    if (vtm__residual(s, t, y, yp, s->scratchF) < 0)
        return s->ctx->code;
    if (s->nf_comp >= 0) {
        vtm_comp *c = &s->comps[s->nf_comp];
        return vtm__fail(s->ctx, VTM_EMODEL, &c->def->mark,
                         "%s (%s): at the initial values its term of equation %s is not finite",
                         c->def->name, vtm__type_origin(s->ctx, c->type),
                         s->nf_eq >= 0 ? s->ename[s->nf_eq] : "?");
    }
    double *J = vtm__malloc(sizeof(double) * (size_t)(s->nnz + 1));
    if (!J)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    int rc = vtm__jacobian(s, t, y, yp, 1.0, J);
    free(J);
    if (rc)
        return s->ctx->code;
    if (s->nacc > 0 && vtm__accounts(s, t, y, yp, s->acc_scratch))
        return s->ctx->code;
    return VTM_OK;
}

int vtm__accounts(vtm_sim *s, double t, const double *y, const double *yp, double *rates)
{
    vtm_eval ev;
    vtm__eval_begin(s, &ev, VTM__EV_ACCOUNT, t, y, yp);
    ev.F = s->scratchF;
    ev.acc = rates;
    memset(rates, 0, sizeof(double) * (size_t)s->nacc);
    /* only the components that can reach an account: in a large loop that is
     * the pumps, sources and the elements at the boundaries */
    for (int k = 0; k < s->nacc_comps; k++) {
        ev.comp = &s->comps[s->acc_comps[k]];
        ev.comp->type->residual(ev.comp, &ev);
    }
    return eval_end(s, &ev);
}

int vtm__roots(vtm_sim *s, double t, const double *y, const double *yp, double *g)
{
    vtm_eval ev;
    vtm__eval_begin(s, &ev, VTM__EV_RESIDUAL, t, y, yp);
    for (int i = 0; i < s->ncomps; i++) {
        vtm_comp *c = &s->comps[i];
        if (c->nroots && c->type->roots) {
            ev.comp = c;
            c->type->roots(c, &ev, g + c->first_root);
        }
    }
    return eval_end(s, &ev);
}

int vtm__events(vtm_sim *s, double t, const double *y, const double *yp, const int *found)
{
    /* found == NULL: every component re-checks its mode against the values
     * (after consistent initial conditions, whose algebraic values may put a
     * mode on the other side of its switching point than the guess did) */
    vtm_eval ev;
    int changed = 0;
    if (s->red) /* a mode may move the torn pressures (reduce.c) */
        s->red->key_ok = 0;
    vtm__eval_begin(s, &ev, VTM__EV_RESIDUAL, t, y, yp);
    for (int i = 0; i < s->ncomps; i++) {
        vtm_comp *c = &s->comps[i];
        if (!c->nroots || !c->type->event)
            continue;
        int any = found == NULL;
        for (int k = 0; k < c->nroots; k++) {
            c->root_dir[k] = found ? found[c->first_root + k] : 0;
            any |= c->root_dir[k] != 0;
        }
        if (any) {
            ev.comp = c;
            changed |= c->type->event(c, &ev, c->root_dir) != 0;
            /* a mode change invalidates derived values of this evaluation */
            ev.stamp = ++s->stamp;
        }
    }
    return changed;
}

double vtm__stored(vtm_sim *s, int ci, double t, const double *y, const double *yp)
{
    vtm_comp *c = &s->comps[ci];
    if (!c->type->stored)
        return 0;
    vtm_eval ev;
    vtm__eval_begin(s, &ev, VTM__EV_RESIDUAL, t, y, yp);
    ev.comp = c;
    return c->type->stored(c, &ev);
}

int vtm__var_find(const vtm_sim *s, const char *name)
{
    /* a hash index, brought up to date with the variables added since */
    vtm_sim *w = (vtm_sim *)s;
    while (w->nvars_indexed < s->nvars &&
           vtm__index_put(&w->var_ix, s->vars[w->nvars_indexed].name, w->nvars_indexed) == 0)
        w->nvars_indexed++;
    if (w->nvars_indexed == s->nvars)
        return vtm__index_get(&s->var_ix, name);
    for (int i = 0; i < s->nvars; i++) /* out of memory for the index */
        if (strcmp(s->vars[i].name, name) == 0)
            return i;
    return -1;
}

/* A misuse of the host table during an evaluation: the first one is kept,
 * with the component that made it, and the evaluation fails (eval_end). */
static void ev_misuse(vtm_eval *ev, vtm_comp *c, const char *fmt, ...) VTM__FMT(3, 4);
static void ev_misuse(vtm_eval *ev, vtm_comp *c, const char *fmt, ...)
{
    if (ev->bad)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(ev->bad_msg, sizeof ev->bad_msg, fmt, ap);
    va_end(ap);
    ev->bad = 1;
    ev->bad_comp = c;
}

/* Held inputs are read as their left limit at a held sample while IDAS steps
 * onto it (solve.c, advance()): that step integrates the interval before. */
static int held_left(const vtm_eval *ev)
{
    const vtm_sim *s = ev->sim;
    return s && s->held_left && fabs(ev->t - s->held_left_t) <= 1e-9 * fmax(1.0, fabs(ev->t));
}

/* Derived variables are evaluated once per evaluation point and cached. */
static const vtm_dual *derived(vtm_eval *ev, int vi)
{
    vtm_sim *s = ev->sim;
    vtm__var *v = &s->vars[vi];
    if (v->stamp == ev->stamp)
        return &v->val;
    if (v->busy) {
        /* the build refuses every loop it can see; one that a component's
         * derive makes anyway is an error, never a value */
        ev_misuse(ev, v->comp, "internal: algebraic loop: %s depends on itself during evaluation",
                  v->name);
        static vtm_dual nan_dual = {.v = NAN};
        return &nan_dual;
    }
    ev->cached = 1;
    if (!v->comp) { /* an input's column: a value of time alone */
        vtm_dual_const(&v->val, vtm__input_eval_side(v->input, v->col, ev->t, &v->hint, held_left(ev)));
        v->stamp = ev->stamp;
        return &v->val;
    }
    v->busy = 1;
    vtm_comp *save = ev->comp;
    ev->comp = v->comp;
    if (v->comp->type->derive)
        v->comp->type->derive(v->comp, v->var, ev, &v->val);
    else
        vtm_dual_const(&v->val, 0);
    if (ev->sens)
        vtm__sens_derived(ev, v->comp, v->var, &v->val);
    else if (ev->mode == VTM__EV_INIT && s->sens)
        vtm__sens_init_shift(ev, v->comp, v->var, &v->val); /* vtm__sens_y0's differences */
    if (v->val.n > VTM_DUAL_MAX) {
        ev_misuse(ev, v->comp, "%s depends on more than %d unknowns; split it with a lag or gain",
                  v->name, VTM_DUAL_MAX);
        v->val.n = VTM_DUAL_MAX;
    } else if (v->val.n < 0) {
        ev_misuse(ev, v->comp, "derive of %s gave a gradient with %d entries", v->name, v->val.n);
        v->val.n = 0;
    }
    ev->comp = save;
    v->busy = 0;
    v->stamp = ev->stamp;
    return &v->val;
}

double vtm__var_value(vtm_sim *s, int i, double t, const double *y, const double *yp,
                      vtm_dual *grad)
{
    return vtm__var_value_sens(s, i, 0, 0, t, y, yp, grad);
}

double vtm__var_value_sens(vtm_sim *s, int i, int sens_lo, int sens, double t, const double *y,
                           const double *yp, vtm_dual *grad)
{
    vtm__var *v = &s->vars[i];
    if (v->unknown >= 0) {
        if (grad)
            vtm_dual_var(grad, y[v->unknown], v->unknown);
        return y[v->unknown];
    }
    vtm_eval ev;
    vtm__eval_begin(s, &ev, VTM__EV_RESIDUAL, t, y, yp);
    ev.sens = sens;
    ev.sens_lo = sens_lo;
    const vtm_dual *d = derived(&ev, i);
    if (ev.bad) {
        eval_end(s, &ev); /* reports it, naming the component */
        if (grad)
            vtm_dual_const(grad, NAN);
        return NAN;
    }
    if (grad)
        *grad = *d;
    return d->v;
}

/* ---- the host table: what components call ----------------------------------- */

int vtm__register_type(vtm_registry *reg, const vtm_type *t);

/* Every entry that takes an index from a component checks it. Outside an
 * evaluation (setup, pattern) a misuse is a model error at the component,
 * naming it and its type (and plugin); the setup or pattern then fails. In an
 * evaluation it fails the evaluation (ev_misuse). An index of -1 means "none"
 * where the table says so (an equation or unknown a node does not have). */
static void misuse(const vtm_comp *cc, const char *fmt, ...) VTM__FMT(2, 3);
static void misuse(const vtm_comp *cc, const char *fmt, ...)
{
    vtm_comp *c = (vtm_comp *)cc;
    if (!c || (!c->sim->colptr && c->sim->ctx->code != VTM_OK))
        return;
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    vtm_sim *s = c->sim;
    if (s->colptr) {
        /* from an evaluation (a setup call made too late): it fails that evaluation */
        if (!s->late_comp) {
            s->late_comp = c;
            snprintf(s->late_msg, sizeof s->late_msg, "%s", buf);
        }
        return;
    }
    vtm__fail(s->ctx, VTM_EPLUGIN, &c->def->mark, "%s (%s): %s", c->def->name,
              vtm__type_origin(s->ctx, c->type), buf);
}

/* A parameter index of the component's type. */
static int param_ok(const vtm_comp *c, int p, const char *fn)
{
    if (p >= 0 && p < c->nparams)
        return 1;
    misuse(c, "%s: parameter index %d is out of range (the type has %d)", fn, p, c->nparams);
    return 0;
}

/* Structure (unknowns, equations, nodes, roots, accounts, branches) is declared
 * in setup only: later the system's vectors already have their sizes. */
static int in_setup(const vtm_comp *c, const char *fn)
{
    if (c && c->in_setup == 1)
        return 1;
    misuse(c, "%s: only in setup", fn);
    return 0;
}

/* Is index i (an equation's or an unknown's, of n) usable? -1 means "none"
 * and is skipped quietly; anything else outside 0..n-1 is a misuse. */
static int index_ok(vtm_eval *ev, int i, int n, const char *what, const char *fn)
{
    if (i >= -1 && i < n)
        return i >= 0;
    ev_misuse(ev, ev->comp, "%s: %s index %d is out of range (the model has %d)", fn, what, i, n);
    return 0;
}

static int eq_ok(vtm_eval *ev, vtm_index eq, const char *fn)
{
    return index_ok(ev, eq, ev->sim->neq, "equation", fn);
}

static int unknown_ok(vtm_eval *ev, vtm_index u, const char *fn)
{
    return index_ok(ev, u, ev->sim->n, "unknown", fn);
}

static int dual_ok(vtm_eval *ev, const vtm_dual *g, const char *fn)
{
    if (!g) {
        ev_misuse(ev, ev->comp, "%s: no gradient (NULL)", fn);
        return 0;
    }
    if (g->n < 0 || g->n > VTM_DUAL_MAX) {
        ev_misuse(ev, ev->comp, "%s: a gradient with %d entries (0 to %d)", fn, g->n, VTM_DUAL_MAX);
        return 0;
    }
    return 1;
}

static int node_ok(vtm_eval *ev, const vtm_node *n, const char *fn)
{
    if (n)
        return 1;
    ev_misuse(ev, ev->comp, "%s: no node (NULL)", fn);
    return 0;
}

/* A non-finite term of the residual: the first one, with who added it. */
static void nonfinite(vtm_eval *ev, vtm_index eq, double v)
{
    if (!ev->nf_comp && ev->mode == VTM__EV_RESIDUAL) {
        ev->nf_comp = ev->comp;
        ev->nf_eq = eq;
        ev->nf_value = v;
    }
}

static const char *api_name(const vtm_comp *c) { return c->def->name; }
static void *api_data(vtm_comp *c) { return c->data; }
static int api_given(const vtm_comp *c, int p) { return param_ok(c, p, "given") && c->pv[p].given; }
static double api_quantity(const vtm_comp *c, int p)
{
    return param_ok(c, p, "quantity") ? c->pv[p].q : 0;
}
static const vtm_signal *api_signal(const vtm_comp *c, int p)
{
    return param_ok(c, p, "signal") ? c->pv[p].sig : NULL;
}

static vtm_node *api_node(const vtm_comp *cc, int p)
{
    vtm_comp *c = (vtm_comp *)cc;
    vtm_sim *s = c->sim;
    if (!param_ok(c, p, "node"))
        return NULL;
    if (c->pv[p].node)
        return c->pv[p].node;
    const vtm__ynode *n = def_get(c->def, c->type->params[p].name, NULL);
    if (!n)
        return NULL;
    vtm_node *nd = NULL;
    if (node_ref(s, n, &nd) != VTM_OK)
        return NULL;
    c->pv[p].node = nd;
    if (nd->def.external)
        c->accounts = 1; /* heat or flow reaching it leaves the model */
    return nd;
}

static const vtm_medium *api_medium(const vtm_comp *c, int p)
{
    return param_ok(c, p, "medium") ? c->pv[p].medium : NULL;
}
static const vtm_table *api_table(const vtm_comp *c, int p)
{
    return param_ok(c, p, "table") ? c->pv[p].table : NULL;
}
static int api_flag(const vtm_comp *c, int p) { return param_ok(c, p, "flag") ? c->pv[p].flag : 0; }

static int api_signals(const vtm_comp *c, int p, const vtm_signal *const **list)
{
    if (!param_ok(c, p, "signals")) {
        *list = NULL;
        return 0;
    }
    *list = c->pv[p].sigs;
    return c->pv[p].nsigs;
}

static void api_limits(const vtm_comp *c, int p, double *lo, double *hi)
{
    int ok = param_ok(c, p, "limits");
    *lo = ok ? c->pv[p].lo : 0;
    *hi = ok ? c->pv[p].hi : 0;
}

static int api_error(vtm_comp *c, int p, const char *fmt, ...)
{
    char buf[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    const vtm__mark *mk = p >= 0 && p < c->nparams ? &c->pv[p].mark : &c->def->mark;
    if (p >= 0 && p < c->nparams && !c->pv[p].given)
        mk = &c->def->mark;
    return vtm__fail(c->sim->ctx, VTM_EMODEL, mk, "%s (%s): %s", c->def->name, c->type->name, buf);
}

static vtm_index api_unknown(vtm_comp *c, const char *name, int differential)
{
    if (!in_setup(c, "unknown"))
        return -1;
    vtm_sim *s = c->sim;
    int cap = s->cap_n;
    char **un = vtm__grow(s->uname, &cap, s->n + 1, sizeof *un);
    if (un)
        s->uname = un;
    cap = s->cap_n;
    int *ud = vtm__grow(s->udiff, &cap, s->n + 1, sizeof *ud);
    if (ud)
        s->udiff = ud;
    cap = s->cap_n;
    int *uo = vtm__grow(s->uowner, &cap, s->n + 1, sizeof *uo);
    if (uo)
        s->uowner = uo;
    if (!un || !ud || !uo) {
        vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        return -1;
    }
    s->cap_n = cap;
    s->uname[s->n] = vtm__strjoin(c->def->name, '.', name);
    if (!s->uname[s->n]) {
        vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        return -1;
    }
    s->udiff[s->n] = differential != 0;
    s->uowner[s->n] = c->index;
    return s->n++;
}

static vtm_index api_equation(vtm_comp *c, const char *name)
{
    if (!in_setup(c, "equation"))
        return -1;
    vtm_sim *s = c->sim;
    int cap = s->cap_eq;
    char **en = vtm__grow(s->ename, &cap, s->neq + 1, sizeof *en);
    if (en)
        s->ename = en;
    cap = s->cap_eq;
    int *eo = vtm__grow(s->eowner, &cap, s->neq + 1, sizeof *eo);
    if (eo)
        s->eowner = eo;
    if (!en || !eo) {
        vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        return -1;
    }
    s->cap_eq = cap;
    s->ename[s->neq] = vtm__strjoin(c->def->name, '.', name);
    if (!s->ename[s->neq]) {
        vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        return -1;
    }
    s->eowner[s->neq] = c->index;
    return s->neq++;
}

static void api_var_unknown(vtm_comp *c, int var, vtm_index u)
{
    if (var < 0 || var >= c->nvars)
        misuse(c, "var_unknown: variable index %d is out of range (the type has %d)", var, c->nvars);
    else if (u < -1 || u >= c->sim->n)
        misuse(c, "var_unknown: unknown index %d is out of range (%d declared so far)", u,
               c->sim->n);
    else
        c->sim->vars[c->first_var + var].unknown = u;
}

static void api_var_unit(vtm_comp *c, int var, const char *unit)
{
    if (var < 0 || var >= c->nvars)
        misuse(c, "var_unit: variable index %d is out of range (the type has %d)", var, c->nvars);
    else if (unit)
        vtm__strcpy_n(c->sim->vars[c->first_var + var].unit, sizeof c->sim->vars[0].unit, unit);
}

static vtm_index add_account(vtm_comp *c, vtm_energy_kind kind, const char *row);

static vtm_node *api_node_define(vtm_comp *c, const vtm_node_def *def)
{
    vtm_sim *s = c->sim;
    if (!in_setup(c, "node_define"))
        return NULL;
    if (!def) {
        misuse(c, "node_define: no definition (NULL)");
        return NULL;
    }
    int bad_index = def->external ? 0
                    : def->T < 0 || def->T >= s->n || def->energy_eq < 0 || def->energy_eq >= s->neq ||
                        (def->kind == VTM_NODE_FLUID &&
                         (def->p < 0 || def->p >= s->n || def->mass_eq < 0 || def->mass_eq >= s->neq));
    if (bad_index || (def->external && !def->T_signal) ||
        (def->kind != VTM_NODE_FLUID && def->kind != VTM_NODE_THERMAL) ||
        (def->kind == VTM_NODE_FLUID && !def->medium)) {
        misuse(c, "node_define: the node's %s", bad_index ? "unknowns or equations are out of range"
                                                          : "kind, medium or signals are missing");
        return NULL;
    }
    vtm_node **nn = vtm__grow(s->nodes, &s->cap_nodes, s->nnodes + 1, sizeof *nn);
    if (nn)
        s->nodes = nn;
    vtm_node *nd = nn ? pool_alloc(&s->pool_node, sizeof *nd) : NULL;
    if (!nd) {
        vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        return NULL;
    }
    nd->def = *def;
    nd->owner = c;
    nd->index = s->nnodes;
    if (!c->node)
        c->node = nd;
    nd->flow_mass_eq = def->reference ? -1 : def->mass_eq;
    nd->plain = !def->external && def->kind == VTM_NODE_FLUID && !def->medium->table;
    nd->acc_heat_in = nd->acc_heat_out = nd->acc_adv = -1;
    s->nodes[s->nnodes++] = nd;
    if (def->external) {
        /* heat given to or taken from outside the model */
        nd->acc_heat_in = add_account(c, VTM_HEAT_IN, NULL);
        nd->acc_heat_out = add_account(c, VTM_HEAT_OUT, NULL);
    }
    return nd;
}

static void api_roots(vtm_comp *c, int nroots)
{
    if (!in_setup(c, "roots"))
        return;
    if (nroots < 0 || nroots > 1000000) {
        misuse(c, "roots: %d root functions", nroots);
        return;
    }
    c->first_root = c->sim->nroots;
    c->nroots = nroots;
    c->sim->nroots += nroots;
    free(c->root_dir);
    c->root_dir = vtm__alloc(sizeof(int) * (size_t)(nroots ? nroots : 1));
}

static vtm_index api_account(vtm_comp *c, vtm_energy_kind kind, const char *row)
{
    if (!in_setup(c, "account"))
        return -1;
    if (kind < VTM_HEAT_IN || kind > VTM_WORK_OUT) {
        misuse(c, "account: kind %d is not an energy kind", (int)kind);
        return -1;
    }
    return add_account(c, kind, row);
}

static vtm_index add_account(vtm_comp *c, vtm_energy_kind kind, const char *row)
{
    vtm_sim *s = c->sim;
    vtm__account *a = vtm__grow(s->acc, &s->cap_acc, s->nacc + 1, sizeof *a);
    if (!a) {
        vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        return -1;
    }
    s->acc = a;
    c->accounts = 1;
    s->acc[s->nacc].comp = c;
    s->acc[s->nacc].kind = kind;
    s->acc[s->nacc].row = vtm__strdup(row ? row : c->def->name);
    if (!s->acc[s->nacc].row) {
        vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
        return -1;
    }
    return s->nacc++;
}

static int api_branch_setup(vtm_comp *c, vtm_branch *br, int from_param, int to_param,
                            const char *prefix, int shaft)
{
    vtm_sim *s = c->sim;
    char name[128];
    if (!in_setup(c, "branch_setup"))
        return VTM_EPLUGIN;
    if (!br) {
        misuse(c, "branch_setup: no branch (NULL)");
        return VTM_EPLUGIN;
    }
    memset(br, 0, sizeof *br);
    if (!param_ok(c, from_param, "branch_setup") || !param_ok(c, to_param, "branch_setup"))
        return VTM_EPLUGIN;
    br->a = api_node(c, from_param);
    if (!br->a)
        return s->ctx->code ? s->ctx->code : VTM_EMODEL;
    br->b = api_node(c, to_param);
    if (!br->b)
        return s->ctx->code ? s->ctx->code : VTM_EMODEL;
    const vtm_param_desc *pf = &c->type->params[from_param], *pt = &c->type->params[to_param];
    if (br->a->def.kind != VTM_NODE_FLUID)
        return api_error(c, from_param, "%s: %s is a thermal node; flow needs a volume or boundary",
                         pf->name, br->a->owner->def->name);
    if (br->b->def.kind != VTM_NODE_FLUID)
        return api_error(c, to_param, "%s: %s is a thermal node; flow needs a volume or boundary",
                         pt->name, br->b->owner->def->name);
    if (br->a == br->b)
        return api_error(c, to_param, "%s and %s are the same node", pf->name, pt->name);
    if (br->a->def.medium != br->b->def.medium)
        return api_error(c, to_param, "%s holds %s but %s holds %s: a flow element joins one medium",
                         br->a->owner->def->name, br->a->def.medium->name, br->b->owner->def->name,
                         br->b->def.medium->name);
    br->medium = br->a->def.medium;
    br->shaft = shaft;
    if (prefix)
        snprintf(name, sizeof name, "%s.m_flow", prefix);
    br->m = api_unknown(c, prefix ? name : "m_flow", 0);
    if (prefix)
        snprintf(name, sizeof name, "%s.momentum", prefix);
    br->eq = api_equation(c, prefix ? name : "momentum");
    const vtm_branch **nb = vtm__grow(s->branches, &s->cap_branches, s->nbranches + 1, sizeof *nb);
    if (!nb)
        return vtm__fail(s->ctx, VTM_ENOMEM, NULL, "out of memory");
    s->branches = nb;
    s->branches[s->nbranches++] = br;
    br->a->nbranches++;
    br->b->nbranches++;
    c->nbranches++;
    /* boundaries take flows into their accounts */
    for (int k = 0; k < 2; k++) {
        vtm_node *nd = k ? br->b : br->a;
        if (nd->def.external && nd->acc_adv < 0)
            nd->acc_adv = add_account(nd->owner, VTM_ADVECTED_OUT, NULL);
    }
    return br->m < 0 || br->eq < 0 ? VTM_ENOMEM : VTM_OK;
}

static const char *api_signal_unit(const vtm_signal *g)
{
    if (!g)
        return "1";
    /* a variable's unit may be set after the reference was resolved */
    if ((g->kind == VTM__SIG_UNKNOWN || g->kind == VTM__SIG_DERIVED) && g->var >= 0 && g->sim)
        return g->sim->vars[g->var].unit;
    return g->unit;
}
static const vtm_node_def *api_node_info(const vtm_node *n) { return &n->def; }
static const char *api_node_name(const vtm_node *n) { return n->owner->def->name; }

static int reserve_ok(vtm_comp *c, vtm_index eq, vtm_index u, const char *fn)
{
    if (c->sim->colptr)
        misuse(c, "%s: only in pattern (the Jacobian pattern is fixed)", fn);
    else if (eq < -1 || eq >= c->sim->neq)
        misuse(c, "%s: equation index %d is out of range (the model has %d)", fn, eq, c->sim->neq);
    else if (u < -1 || u >= c->sim->n)
        misuse(c, "%s: unknown index %d is out of range (the model has %d)", fn, u, c->sim->n);
    else
        return 1;
    return 0;
}

static void api_reserve(vtm_comp *c, vtm_index eq, vtm_index u)
{
    if (reserve_ok(c, eq, u, "reserve"))
        reserve(c->sim, eq, u);
}

static void api_reserve_signal(vtm_comp *c, vtm_index eq, const vtm_signal *g)
{
    int deps[256], n = 0;
    if (!reserve_ok(c, eq, -1, "reserve_signal"))
        return;
    if (!g) {
        misuse(c, "reserve_signal: no signal (NULL)");
        return;
    }
    if (signal_deps(c->sim, g, deps, &n, 256, 0) == -2)
        vtm__fail(c->sim->ctx, VTM_EMODEL, &g->mark,
                  "this reference goes through more than %d derived variables in a row",
                  VTM__DEPS_DEPTH);
    for (int i = 0; i < n; i++)
        reserve(c->sim, eq, deps[i]);
}

static void api_reserve_node(vtm_comp *c, vtm_index eq, const vtm_node *nd)
{
    int deps[256], n = 0;
    if (!reserve_ok(c, eq, -1, "reserve_node"))
        return;
    if (!nd) {
        misuse(c, "reserve_node: no node (NULL)");
        return;
    }
    node_deps(c->sim, nd, deps, &n, 256, 0);
    for (int i = 0; i < n; i++)
        reserve(c->sim, eq, deps[i]);
}

static void api_reserve_dual(vtm_comp *c, vtm_index eq, const vtm_dual *g)
{
    if (!g || g->n < 0 || g->n > VTM_DUAL_MAX) {
        misuse(c, "reserve_dual: a gradient with %d entries (0 to %d)", g ? g->n : -1, VTM_DUAL_MAX);
        return;
    }
    for (int i = 0; i < g->n; i++)
        if (reserve_ok(c, eq, g->idx[i], "reserve_dual"))
            reserve(c->sim, eq, g->idx[i]);
}

static void api_branch_pattern(vtm_comp *c, const vtm_branch *br)
{
    if (!br || !br->a || !br->b) {
        misuse(c, "branch_pattern: a branch that branch_setup did not set up");
        return;
    }
    vtm_node *nd[2] = {br->a, br->b};
    for (int k = 0; k < 2; k++) {
        reserve(c->sim, nd[k]->flow_mass_eq, br->m);
        if (nd[k]->def.external)
            continue;
        reserve(c->sim, nd[k]->def.energy_eq, br->m);
        api_reserve_node(c, nd[k]->def.energy_eq, br->a);
        api_reserve_node(c, nd[k]->def.energy_eq, br->b);
    }
    reserve(c->sim, br->eq, br->m);
}

static double api_time(const vtm_eval *ev) { return ev->t; }
static const double *api_y(const vtm_eval *ev) { return ev->y; }
static const double *api_yp(const vtm_eval *ev) { return ev->yp; }

static void api_invalid(vtm_eval *ev, const char *fmt, ...);

/* Flow magnitude rule: a table axis in a flow unit (kg/s, m^3/s) whose grid
 * starts at zero or above describes flow in either direction by its size (a
 * heat exchanger's Gc, a conductance against a pump's flow), so it is looked
 * up at |v|; sign is d|v|/dv. An axis reaching below zero is taken as signed. */
static double flow_axis(const char *unit, const double *grid, double v, double *sign)
{
    *sign = 1.0;
    if (v < 0 && grid[0] >= 0 && (!strcmp(unit, "kg/s") || !strcmp(unit, "m^3/s"))) {
        *sign = -1.0;
        return -v;
    }
    return v;
}

/* A table lookup with the flow magnitude rule; derivatives optional. */
static double table_lookup(const vtm_table *t, double x, double y, double *zx, double *zy)
{
    double sx, sy = 1.0;
    x = flow_axis(t->xunit, t->x, x, &sx);
    if (t->dims == 2)
        y = flow_axis(t->yunit, t->y, y, &sy);
    double z = vtm__table_eval(t, x, y, zx, zy);
    if (zx)
        *zx *= sx;
    if (zy)
        *zy *= sy;
    return z;
}

/* A table with `extrapolation: error` looked up outside its grid makes the
 * state invalid: the step is retried, and the run fails if it cannot avoid it. */
static void check_range(vtm_eval *ev, const vtm_table *t, double x, double y)
{
    if (t->extrap != VTM__EXTRAP_ERROR)
        return;
    double sign;
    x = flow_axis(t->xunit, t->x, x, &sign);
    if (t->dims == 2)
        y = flow_axis(t->yunit, t->y, y, &sign);
    /* in the units the table was written in */
    char v[96], lo[96], hi[96];
    int axis = -1;
    if (!(x >= t->x[0] && x <= t->x[t->nx - 1]))
        axis = 0;
    else if (t->dims == 2 && !(y >= t->y[0] && y <= t->y[t->ny - 1]))
        axis = 1;
    if (axis < 0)
        return;
    const double *p = axis ? t->y : t->x;
    int np = axis ? t->ny : t->nx;
    vtm__table_value_text(t, axis, axis ? y : x, v, sizeof v);
    vtm__table_value_text(t, axis, p[0], lo, sizeof lo);
    vtm__table_value_text(t, axis, p[np - 1], hi, sizeof hi);
    if (!strcmp(v, lo) || !strcmp(v, hi)) /* just outside: the digits that show it */
        vtm__table_value_text(t, axis + 3, axis ? y : x, v, sizeof v);
    api_invalid(ev, "table %s looked up at %s = %s, outside its range %s to %s "
                    "(extrapolation: error)",
                t->name, axis ? "y" : "x", v, lo, hi);
}

/* A parameter's reference or lookup left the parameter's domain: the state is
 * invalid, reported against the component whose parameter it is. */
static void out_of_domain(vtm_eval *ev, const vtm_signal *g, double v)
{
    const vtm_comp *c = g->owner;
    const vtm_param_desc *pd = &c->type->params[g->pidx];
    char dt[256];
    vtm__domain_text(c->type, &g->dom, pd->unit, dt, sizeof dt);
    vtm_comp *save = ev->comp;
    ev->comp = (vtm_comp *)c;
    api_invalid(ev, "%s = %.6g %s is outside its domain: it must be %s", pd->name, v,
                strcmp(pd->unit, "*") && strcmp(pd->unit, "1") ? pd->unit : "", dt);
    ev->comp = save;
}

static double sig_value_raw(vtm_eval *ev, const vtm_signal *g);

static double sig_value(vtm_eval *ev, const vtm_signal *g)
{
    if (g->kind == VTM__SIG_CONST && !g->has_dom) /* most parameters: no call, no check */
        return g->v;
    double v = sig_value_raw(ev, g);
    if (g->has_dom && !vtm__domain_holds(&g->dom, v))
        out_of_domain(ev, g, v);
    return v;
}

static double sig_value_raw(vtm_eval *ev, const vtm_signal *g)
{
    switch (g->kind) {
    case VTM__SIG_CONST:
        return g->v;
    case VTM__SIG_UNKNOWN:
        return ev->y[g->idx];
    case VTM__SIG_DERIVED:
        return derived(ev, g->idx)->v;
    case VTM__SIG_INPUT:
        return vtm__input_eval_side(g->input, g->idx, ev->t, &((vtm_signal *)g)->hint, held_left(ev));
    case VTM__SIG_LOOKUP: {
        double x = sig_value(ev, g->x), y = g->y ? sig_value(ev, g->y) : 0;
        check_range(ev, g->table, x, y);
        return table_lookup(g->table, x, y, NULL, NULL);
    }
    case VTM__SIG_TIME:
        return ev->t;
    }
    return 0;
}

static void sig_grad_raw(vtm_eval *ev, const vtm_signal *g, vtm_dual *out);

/* *r = *g, its value and n entries (a whole vtm_dual is 392 bytes). */
static inline void dual_copy(vtm_dual *r, const vtm_dual *g)
{
    int n = g->n < 0 ? 0 : g->n > VTM_DUAL_MAX ? VTM_DUAL_MAX : g->n;
    r->v = g->v;
    r->n = g->n;
    memcpy(r->idx, g->idx, sizeof *r->idx * (size_t)n);
    memcpy(r->d, g->d, sizeof *r->d * (size_t)n);
}

static void sig_grad(vtm_eval *ev, const vtm_signal *g, vtm_dual *out)
{
    sig_grad_raw(ev, g, out);
    if (g->has_dom && !vtm__domain_holds(&g->dom, out->v))
        out_of_domain(ev, g, out->v);
}

static void sig_grad_raw(vtm_eval *ev, const vtm_signal *g, vtm_dual *out)
{
    switch (g->kind) {
    case VTM__SIG_UNKNOWN:
        vtm_dual_var(out, ev->y[g->idx], g->idx);
        return;
    case VTM__SIG_DERIVED:
        dual_copy(out, derived(ev, g->idx));
        return;
    case VTM__SIG_LOOKUP: {
        vtm_dual x, y;
        double zx, zy;
        sig_grad(ev, g->x, &x);
        if (g->y)
            sig_grad(ev, g->y, &y);
        else
            vtm_dual_const(&y, 0);
        double z = table_lookup(g->table, x.v, y.v, &zx, &zy);
        vtm_dual_chain2(out, z, zx, &x, zy, &y);
        if (out->n > VTM_DUAL_MAX)
            ev_misuse(ev, ev->comp, "a lookup depends on too many unknowns");
        return;
    }
    case VTM__SIG_CONST:
        /* a sensitivity parameter: an entry on its pseudo-unknown (sens.c) */
        if (ev->sens && g->sens_k > ev->sens_lo && g->sens_k <= ev->sens)
            vtm_dual_var(out, g->v, ev->sim->n + g->sens_k - 1);
        else
            vtm_dual_const(out, g->v);
        return;
    default:
        vtm_dual_const(out, sig_value_raw(ev, g));
        return;
    }
}

static double api_value(vtm_eval *ev, const vtm_signal *g)
{
    if (g && g->kind == VTM__SIG_CONST && !g->has_dom) /* sig_value's first case, no call */
        return g->v;
    if (g)
        return sig_value(ev, g);
    ev_misuse(ev, ev->comp, "value: no signal (NULL)");
    return 0;
}

static const vtm_frame *api_frame(vtm_eval *ev) { return &ev->fr; }

void vtm__res_plain(vtm_comp *c, vtm_eval *ev, void *data, const vtm_frame *fr)
{
    (void)data, (void)fr;
    c->type->residual(c, ev);
}

/* sig_value's constant case: g->v is what value returns for it */
static const double *api_signal_constant(const vtm_signal *g)
{
    return g && g->kind == VTM__SIG_CONST && !g->has_dom ? &g->v : NULL;
}

static void api_grad(vtm_eval *ev, const vtm_signal *g, vtm_dual *out)
{
    if (g && out) {
        sig_grad(ev, g, out);
        return;
    }
    ev_misuse(ev, ev->comp, "grad: no signal or no result (NULL)");
    if (out)
        vtm_dual_const(out, 0);
}

/* A node's T and p at the evaluation point (n not NULL): the unknowns of an
 * internal node, the signals of an external one; p is 0 on a thermal node. */
static inline double node_T_at(vtm_eval *ev, const vtm_node *n)
{
    return n->def.external ? sig_value(ev, n->def.T_signal) : ev->y[n->def.T];
}

static inline double node_p_at(vtm_eval *ev, const vtm_node *n)
{
    if (n->def.kind != VTM_NODE_FLUID)
        return 0;
    return n->def.external ? sig_value(ev, n->def.p_signal) : ev->y[n->def.p];
}

static double api_node_T(vtm_eval *ev, const vtm_node *n)
{
    return node_ok(ev, n, "node_T") ? node_T_at(ev, n) : 0;
}

static double api_node_p(vtm_eval *ev, const vtm_node *n)
{
    return node_ok(ev, n, "node_p") ? node_p_at(ev, n) : 0;
}

/* api_node_state of an internal fluid node with constant properties, its
 * gradients written out: what the general code below computes, the same bits
 * (a sum that starts from 0.0 adds exactly), without searching the gradients. */
static void node_state_constant(vtm_eval *ev, const vtm_node *n, vtm_node_state *o)
{
    const vtm_medium *md = n->def.medium;
    vtm_index iT = n->def.T, ip = n->def.p;
    double T = ev->y[iT], p = ev->y[ip];
    vtm_dual_var(&o->T, T, iT);
    vtm_dual_var(&o->p, p, ip);
    if (md->kind == VTM_LIQUID) { /* h = cp T + p/rho, rho constant */
        double b = 1.0 / md->rho;
        o->h.v = md->cp * T + b * p;
        o->h.n = 2;
        o->h.idx[0] = iT, o->h.d[0] = md->cp;
        o->h.idx[1] = ip, o->h.d[1] = b;
        vtm_dual_const(&o->rho, md->rho);
        return;
    }
    /* gas: h = cp T, rho = p/(R T) */
    o->h.v = md->cp * T + 0.0 * 0.0;
    o->h.n = 1;
    o->h.idx[0] = iT, o->h.d[0] = md->cp;
    double rho = p / (md->R * T);
    o->rho.v = rho;
    o->rho.n = 2;
    o->rho.idx[0] = ip, o->rho.d[0] = 1.0 / (md->R * T);
    o->rho.idx[1] = iT, o->rho.d[1] = -rho / T;
}

static void api_node_state(vtm_eval *ev, const vtm_node *n, vtm_node_state *o)
{
    if (!node_ok(ev, n, "node_state") || !o) {
        if (o) {
            vtm_dual_const(&o->T, 0);
            vtm_dual_const(&o->p, 0);
            vtm_dual_const(&o->h, 0);
            vtm_dual_const(&o->rho, 0);
        }
        return;
    }
    const vtm_medium *cm = n->def.medium;
    if (!n->def.external && n->def.kind == VTM_NODE_FLUID && cm && !cm->table &&
        n->def.T >= 0 && n->def.p >= 0 && n->def.T != n->def.p) {
        node_state_constant(ev, n, o);
        return;
    }
    if (n->def.external) {
        sig_grad(ev, n->def.T_signal, &o->T);
        if (n->def.p_signal)
            sig_grad(ev, n->def.p_signal, &o->p);
        else
            vtm_dual_const(&o->p, 0);
    } else {
        vtm_dual_var(&o->T, ev->y[n->def.T], n->def.T);
        if (n->def.kind == VTM_NODE_FLUID)
            vtm_dual_var(&o->p, ev->y[n->def.p], n->def.p);
        else
            vtm_dual_const(&o->p, 0);
    }
    const vtm_medium *md = n->def.medium;
    if (!md) {
        vtm_dual_const(&o->h, 0);
        vtm_dual_const(&o->rho, 0);
        return;
    }
    if (md->table) {
        /* h = e(T) (+ p/rho_ref for a liquid), e the exact integral of cp(T):
         * dh/dT = cp(T); a liquid's rho(T) is its table's, a gas's p/(R T) */
        double cp, e = vtm__medium_e(md, o->T.v, &cp);
        if (md->kind == VTM_LIQUID) {
            double drho, rho = vtm__medium_rho(md, o->T.v, &drho);
            vtm_dual_chain2(&o->h, e + o->p.v / md->rho, cp, &o->T, 1.0 / md->rho, &o->p);
            vtm_dual_chain2(&o->rho, rho, drho, &o->T, 0, NULL);
        } else {
            double T = o->T.v, p = o->p.v, rho = p / (md->R * T);
            vtm_dual_chain2(&o->h, e, cp, &o->T, 0, NULL);
            vtm_dual_chain2(&o->rho, rho, 1.0 / (md->R * T), &o->p, -rho / T, &o->T);
        }
        return;
    }
    if (md->kind == VTM_LIQUID) {
        vtm_dual_lin2(&o->h, md->cp, &o->T, 1.0 / md->rho, &o->p);
        vtm_dual_const(&o->rho, md->rho);
    } else {
        vtm_dual zero;
        vtm_dual_const(&zero, 0);
        vtm_dual_lin2(&o->h, md->cp, &o->T, 0, &zero);
        double T = o->T.v, p = o->p.v, rho = p / (md->R * T);
        vtm_dual_chain2(&o->rho, rho, 1.0 / (md->R * T), &o->p, -rho / T, &o->T);
    }
}

static void api_res_add(vtm_eval *ev, vtm_index eq, double v)
{
    /* one unsigned compare in the common case; -1 or a misuse in eq_ok */
    if ((unsigned)eq >= (unsigned)ev->sim->neq) {
        eq_ok(ev, eq, "res_add");
        return;
    }
    if (!ev->F)
        return;
    if (!isfinite(v))
        nonfinite(ev, eq, v);
    ev->F[eq] += v;
}

/* Where entry (eq, u) is among the CSC values, or -1 if the pattern lacks it.
 * A component makes its jac_add calls in the same order at every Jacobian
 * (as long as its flow keeps its direction), so the position of its k-th call
 * is kept (c->slots[k], checked against eq and u: any order stays correct);
 * the column's binary search runs when the order changes. */
static inline long csc_pos(vtm_eval *ev, vtm_index eq, vtm_index u)
{
    const vtm_sim *s = ev->sim;
    vtm_comp *c = ev->comp;
    vtm__slot *slot = NULL;
    if (c && c->slots) {
        if (ev->slot_comp != c) {
            ev->slot_comp = c;
            ev->slot_k = 0;
        }
        if (ev->slot_k < c->nslots) {
            slot = &c->slots[ev->slot_k++];
            if (slot->eq == eq && slot->u == u)
                return slot->pos;
        }
    }
    long pos = csc_find(s, eq, u);
    if (slot)
        *slot = (vtm__slot){.eq = eq, .u = u, .pos = pos};
    return pos;
}

/* jac_add's general case: sensitivity columns, dF/dy and dF/dy' apart, the
 * index -1 and every misuse. pos: the entry's position if the caller looked
 * it up already (-1: not in the pattern), -2 if not. */
static void jac_add_general(vtm_eval *ev, vtm_index eq, vtm_index u, double dfdy, double dfdyp,
                            long pos)
{
    vtm_sim *s = ev->sim;
    if (ev->sens && u >= s->n + ev->sens_lo && u < s->n + ev->sens) {
        /* dF/dp on a sensitivity parameter's pseudo-unknown: dense, no pattern */
        if (!eq_ok(ev, eq, "jac_add"))
            return;
        if (!isfinite(dfdy))
            ev_misuse(ev, ev->comp, "jac_add: d(%s)/dp is %g", s->ename[eq], dfdy);
        else if (ev->dFdp)
            ev->dFdp[(size_t)(u - s->n) * (size_t)s->neq + (size_t)eq] += dfdy;
        return;
    }
    if ((unsigned)eq >= (unsigned)s->neq || (unsigned)u >= (unsigned)s->n) {
        if (eq_ok(ev, eq, "jac_add"))
            unknown_ok(ev, u, "jac_add");
        return;
    }
    if (!ev->J)
        return;
    if (!isfinite(dfdy) || !isfinite(dfdyp)) {
        ev_misuse(ev, ev->comp, "jac_add: d(%s)/d%s(%s) is %g", s->ename[eq],
                  isfinite(dfdy) ? "'" : "", s->uname[u], isfinite(dfdy) ? dfdyp : dfdy);
        return;
    }
    if (pos == -2)
        pos = csc_pos(ev, eq, u);
    if (pos >= 0) {
        if (ev->Jp) { /* dF/dy and dF/dy' apart (sensitivities) */
            ev->J[pos] += dfdy;
            ev->Jp[pos] += dfdyp;
        } else {
            ev->J[pos] += dfdy + ev->cj * dfdyp;
        }
        return;
    }
    if (dfdy == 0 && dfdyp == 0)
        return;
    ev_misuse(ev, ev->comp,
              "jac_add: d(%s)/d(%s) is not in the Jacobian pattern (reserve it in pattern)",
              s->ename[eq], s->uname[u]);
}

/* api_jac_add past its first test. */
static __attribute__((noinline)) void jac_add_plain(vtm_eval *ev, vtm_index eq, vtm_index u,
                                                    double dfdy, double dfdyp)
{
    const vtm_sim *s = ev->sim;
    /* the common case without a stack frame: an entry of the pattern, finite,
     * in a Jacobian with cj applied */
    if (!ev->sens && !ev->Jp && ev->J && (unsigned)eq < (unsigned)s->neq &&
        (unsigned)u < (unsigned)s->n && isfinite(dfdy) && isfinite(dfdyp)) {
        long pos = csc_pos(ev, eq, u);
        if (pos >= 0) {
            ev->J[pos] += dfdy + ev->cj * dfdyp;
            return;
        }
        jac_add_general(ev, eq, u, dfdy, dfdyp, pos);
        return;
    }
    jac_add_general(ev, eq, u, dfdy, dfdyp, -2);
}

/* The common case first, without a stack frame: the entry the component's
 * next slot holds (csc_pos), in the pattern (so eq and u in range), a plain
 * Jacobian, finite values: what csc_pos and jac_add_plain would do then. */
static void api_jac_add(vtm_eval *ev, vtm_index eq, vtm_index u, double dfdy, double dfdyp)
{
    const vtm_comp *c = slot_comp(ev);
    if (c && slot_add(ev, c, eq, u, dfdy, dfdyp))
        return;
    jac_add_plain(ev, eq, u, dfdy, dfdyp);
}

static void api_jac_add_dual(vtm_eval *ev, vtm_index eq, const vtm_dual *g, double coef)
{
    if (!eq_ok(ev, eq, "jac_add_dual") || !dual_ok(ev, g, "jac_add_dual"))
        return;
    const vtm_sim *s = ev->sim;
    if (ev->sens || ev->Jp || !ev->J) { /* the general case, entry by entry */
        for (int i = 0; i < g->n; i++)
            jac_add_general(ev, eq, g->idx[i], coef * g->d[i], 0, -2);
        return;
    }
    /* a plain Jacobian: what api_jac_add checks per entry, here once per row */
    for (int i = 0; i < g->n; i++) {
        vtm_index u = g->idx[i];
        double v = coef * g->d[i];
        long pos = (unsigned)u < (unsigned)s->n && isfinite(v) ? csc_pos(ev, eq, u) : -2;
        if (pos >= 0)
            ev->J[pos] += v + ev->cj * 0; /* api_jac_add's sum with dF/dy' = 0, bit for bit */
        else
            jac_add_general(ev, eq, u, v, 0, pos);
    }
}

static void node_account(vtm_eval *ev, const vtm_node *cn, double Q)
{
    vtm_node *n = (vtm_node *)cn;
    if (ev->mode != VTM__EV_ACCOUNT)
        return;
    if (Q >= 0) {
        if (n->acc_heat_out >= 0)
            ev->acc[n->acc_heat_out] += Q;
    } else if (n->acc_heat_in >= 0) {
        ev->acc[n->acc_heat_in] -= Q;
    }
}

static void api_node_heat(vtm_eval *ev, const vtm_node *n, double Q)
{
    if (!node_ok(ev, n, "node_heat"))
        return;
    if (!isfinite(Q))
        nonfinite(ev, n->def.external ? -1 : n->def.energy_eq, Q);
    if (n->def.external)
        node_account(ev, n, Q);
    else if (ev->F)
        ev->F[n->def.energy_eq] -= Q;
}

static void api_node_heat_jac(vtm_eval *ev, const vtm_node *n, const vtm_dual *dQ)
{
    if (node_ok(ev, n, "node_heat_jac") && !n->def.external)
        api_jac_add_dual(ev, n->def.energy_eq, dQ, -1.0);
}

static void api_account_add(vtm_eval *ev, vtm_index a, double rate)
{
    if (a < -1 || a >= ev->sim->nacc) {
        ev_misuse(ev, ev->comp, "account_add: account index %d is out of range (the model has %d)",
                  a, ev->sim->nacc);
        return;
    }
    if (ev->mode == VTM__EV_ACCOUNT && a >= 0)
        ev->acc[a] += rate;
}

static double node_h(vtm_eval *ev, const vtm_node *n)
{
    const vtm_medium *md = n->def.medium;
    double T = node_T_at(ev, n);
    if (md->table)
        return vtm__medium_e(md, T, NULL) +
               (md->kind == VTM_LIQUID ? node_p_at(ev, n) / md->rho : 0);
    return md->kind == VTM_LIQUID ? md->cp * T + node_p_at(ev, n) / md->rho : md->cp * T;
}

static int branch_ok(vtm_eval *ev, const vtm_branch *br, const char *fn)
{
    if (br && br->a && br->b && (unsigned)br->m < (unsigned)ev->sim->n)
        return 1;
    ev_misuse(ev, ev->comp, "%s: a branch that branch_setup did not set up", fn);
    return 0;
}

/* reduce.c's chain pass: a branch's transport kept, applied once the
 * pressures are known. */
static VTM__COLD void branch_defer(vtm_eval *ev, const vtm_branch *br, double P)
{
    if (ev->ndefer < VTM__DEFER)
        ev->defer[ev->ndefer++] = (vtm__deferred){br, P};
    else
        ev_misuse(ev, ev->comp, "branch_residual: more than %d branches", VTM__DEFER);
}

/* branch_residual in general: external nodes (their accounts), table media,
 * non-finite terms, misuse, reduce.c's chain pass (kept in ev->defer). */
static VTM__COLD void branch_residual_general(vtm_eval *ev, const vtm_branch *br, double P)
{
    if (ev->torn) {
        branch_defer(ev, br, P);
        return;
    }
    if (!branch_ok(ev, br, "branch_residual") || !ev->F)
        return;
    double m = ev->y[br->m];
    const vtm_node *a = br->a, *b = br->b;
    const vtm_node *up = m >= 0 ? a : b, *down = m >= 0 ? b : a;
    double H = m * node_h(ev, up); /* [W] enthalpy flow a -> b */
    double *F = ev->F;
    if (!isfinite(H) || !isfinite(P)) {
        const vtm_node *at = isfinite(H) ? down : b;
        nonfinite(ev, at->def.external ? -1 : at->def.energy_eq, isfinite(H) ? P : H);
    }
    if (a->flow_mass_eq >= 0)
        F[a->flow_mass_eq] += m;
    if (b->flow_mass_eq >= 0)
        F[b->flow_mass_eq] -= m;
    if (!a->def.external)
        F[a->def.energy_eq] += H;
    else if (ev->mode == VTM__EV_ACCOUNT)
        ev->acc[a->acc_adv] -= H;
    if (!b->def.external)
        F[b->def.energy_eq] -= H;
    else if (ev->mode == VTM__EV_ACCOUNT)
        ev->acc[b->acc_adv] += H;
    if (br->shaft) {
        if (!down->def.external)
            F[down->def.energy_eq] -= P;
        else if (ev->mode == VTM__EV_ACCOUNT)
            ev->acc[down->acc_adv] += P;
    }
}

/* A branch's transport into the residual: mass m and enthalpy flow H = m h_up
 * from a to b, the shaft power P into the downstream node (the sums of
 * branch_residual_general's common case, in its order). */
static inline __attribute__((always_inline)) void transport_sums(double *F, const vtm_node *a,
                                                                const vtm_node *b, double m,
                                                                double H, int shaft, double P)
{
    if (a->flow_mass_eq >= 0)
        F[a->flow_mass_eq] += m;
    if (b->flow_mass_eq >= 0)
        F[b->flow_mass_eq] -= m;
    F[a->def.energy_eq] += H;
    F[b->def.energy_eq] -= H;
    if (shaft)
        F[(m >= 0 ? b : a)->def.energy_eq] -= P;
}

/* The transport of branch_residual outside a chain pass. The common case
 * without a call (so without a stack frame): a set-up branch between two
 * internal nodes, the upwind one of constant properties, finite terms; the
 * same sums as branch_residual_general. */
static inline void branch_transport(vtm_eval *ev, const vtm_branch *br, double P)
{
    const vtm_node *a = br ? br->a : NULL, *b = br ? br->b : NULL;
    if (a && b && (unsigned)br->m < (unsigned)ev->sim->n && ev->F && !ev->torn &&
        !a->def.external && !b->def.external) {
        double m = ev->y[br->m];
        const vtm_node *up = m >= 0 ? a : b;
        const vtm_medium *md = up->def.medium;
        if (!md->table) {
            double T = ev->y[up->def.T];
            double h = md->kind == VTM_LIQUID ? md->cp * T + ev->y[up->def.p] / md->rho : md->cp * T;
            double H = m * h;
            if (isfinite(H) && isfinite(P)) {
                transport_sums(ev->F, a, b, m, H, br->shaft, P);
                return;
            }
        }
    }
    branch_residual_general(ev, br, P);
}

static void api_branch_residual(vtm_eval *ev, const vtm_branch *br, double P)
{
    /* reduce.c's chain pass: kept, applied once the pressures are known (the
     * first test, as branch_residual_general's; no call either) */
    if (ev->torn && ev->ndefer < VTM__DEFER) {
        ev->defer[ev->ndefer++] = (vtm__deferred){br, P};
        return;
    }
    branch_transport(ev, br, P);
}

/* branch_residual_general outside a chain pass (whatever ev->torn says);
 * reduce.c's law pairs call it for a non-finite transport. */
VTM__COLD void vtm__transport_general(vtm_eval *ev, const vtm_branch *br, double P)
{
    int torn = ev->torn;
    ev->torn = 0;
    branch_residual_general(ev, br, P);
    ev->torn = torn;
}

/* branch_law_residual in general: external nodes, table media, non-finite
 * values, misuse, a branch of a component with several in a chain pass. */
static VTM__COLD void branch_law_general(vtm_eval *ev, const vtm_branch *br, double dp, double P)
{
    if (!branch_ok(ev, br, "branch_law_residual"))
        return;
    double F = node_p_at(ev, br->a) - node_p_at(ev, br->b) - dp;
    if (!ev->torn) {
        api_res_add(ev, br->eq, F);
        branch_transport(ev, br, P);
        return;
    }
    if (br->eq != ev->tear_eq || !ev->tear_y) { /* not the pair's equation */
        api_res_add(ev, br->eq, F);
        branch_defer(ev, br, P);
        return;
    }
    if (!isfinite(F))
        nonfinite(ev, br->eq, F);
    ev->tear_y[ev->tear_u] -= F / ev->tear_coef;
    if (ev->tear_terms) {
        ev->torn = 0;
        branch_transport(ev, br, P);
        ev->torn = 1;
    }
}

/* The momentum equation F = p_a - p_b - dp and the transport in one call.
 * In reduce.c's chain pass, on the pair's own equation (ev->tear_eq), F is
 * affine in the torn pressure with the coefficient the tearing checked, so
 * p = p_trial - F / coef solves it exactly: what chain() would do with F in
 * the equation (it finds the equation 0 then and keeps p). The transport
 * then follows at once, at the pressure found, where chain() would replay it
 * right after the component. chain() gives no equation (-1) for a component
 * with several branches: each keeps its terms in ev->defer as with res_add
 * and branch_residual, so each node's sums are added in the same order.
 * The common case inline: a set-up branch between two internal nodes of a
 * constant medium, finite terms; the same operations as branch_law_general
 * and branch_transport (so the same bits). */
static void api_branch_law_residual(vtm_eval *ev, const vtm_branch *br, double dp, double P)
{
    const vtm_node *a = br ? br->a : NULL, *b = br ? br->b : NULL;
    double *F = ev->F;
    if (!a || !b || !(a->plain & b->plain) || !F || (unsigned)br->m >= (unsigned)ev->sim->n)
        goto general;
    const double *y = ev->y;
    double Fm = y[a->def.p] - y[b->def.p] - dp;
    if (!isfinite(Fm + P)) /* either not finite (or their sum overflows): in general */
        goto general;
    if (ev->torn) {
        if (br->eq != ev->tear_eq)
            goto general;
        ev->tear_y[ev->tear_u] -= Fm / ev->tear_coef; /* the storage y reads */
        if (!ev->tear_terms)
            return;
    } else {
        F[br->eq] += Fm;
    }
    double m = y[br->m];
    const vtm_node *up = m >= 0 ? a : b;
    const vtm_medium *md = br->medium;
    double T = y[up->def.T];
    double h = md->kind == VTM_LIQUID ? md->cp * T + y[up->def.p] / md->rho : md->cp * T;
    double H = m * h;
    if (!isfinite(H)) { /* the momentum term is in: the transport in general */
        vtm__transport_general(ev, br, P);
        return;
    }
    transport_sums(F, a, b, m, H, br->shaft, P);
    return;
general:
    branch_law_general(ev, br, dp, P);
}

static void api_branch_jacobian(vtm_eval *ev, const vtm_branch *br, const vtm_dual *P)
{
    if (ev->torn || !branch_ok(ev, br, "branch_jacobian") || (P && !dual_ok(ev, P, "branch_jacobian")))
        return;
    double m = ev->y[br->m];
    const vtm_node *up = m >= 0 ? br->a : br->b, *down = m >= 0 ? br->b : br->a;
    const vtm_medium *md = up->def.medium;
    vtm_index iT = up->def.T, ip = up->def.p;
    if (up->plain && md->kind == VTM_LIQUID && iT != ip && br->m != iT && br->m != ip) {
        /* the upwind node's h = cp T + p / rho as node_state_constant gives it,
         * H = m h as vtm_dual_mul makes it (entries m, T, p in that order, each
         * summed from 0), added entry by entry as jac_add_dual would: the same
         * sums without the node state and the dual */
        double b = 1.0 / md->rho, h = md->cp * ev->y[iT] + b * ev->y[ip];
        double dm = 0.0 + h * 1.0, dT = 0.0 + m * md->cp, dp = 0.0 + m * b;
        const vtm_comp *sc = slot_comp(ev);
        jac_add_by(ev, sc, br->a->flow_mass_eq, br->m, 1.0);
        jac_add_by(ev, sc, br->b->flow_mass_eq, br->m, -1.0);
        for (int side = 0; side < 2; side++) {
            const vtm_node *n = side ? br->b : br->a;
            double k = side ? -1.0 : 1.0;
            if (n->def.external)
                continue;
            jac_add_by(ev, sc, n->def.energy_eq, br->m, k * dm);
            jac_add_by(ev, sc, n->def.energy_eq, iT, k * dT);
            jac_add_by(ev, sc, n->def.energy_eq, ip, k * dp);
        }
        if (br->shaft && P && !down->def.external)
            api_jac_add_dual(ev, down->def.energy_eq, P, -1.0);
        return;
    }
    vtm_node_state st;
    api_node_state(ev, up, &st);
    vtm_dual dm, H;
    vtm_dual_var(&dm, m, br->m);
    vtm_dual_mul(&H, &dm, &st.h);
    api_jac_add(ev, br->a->flow_mass_eq, br->m, 1.0, 0);
    api_jac_add(ev, br->b->flow_mass_eq, br->m, -1.0, 0);
    if (!br->a->def.external)
        api_jac_add_dual(ev, br->a->def.energy_eq, &H, 1.0);
    if (!br->b->def.external)
        api_jac_add_dual(ev, br->b->def.energy_eq, &H, -1.0);
    if (br->shaft && P && !down->def.external)
        api_jac_add_dual(ev, down->def.energy_eq, P, -1.0);
}

static double api_branch_m(vtm_eval *ev, const vtm_branch *br)
{
    return branch_ok(ev, br, "branch_m") ? ev->y[br->m] : 0;
}

static double api_table_eval(const vtm_table *t, double x, double y, double *zx, double *zy)
{
    return table_lookup(t, x, y, zx, zy);
}
static int api_table_dims(const vtm_table *t) { return t->dims; }
static const char *api_table_unit(const vtm_table *t) { return t->unit; }

static double api_node_inflow(vtm_eval *ev, const vtm_node *n)
{
    vtm_sim *s = ev->sim;
    if (!n->def.external || !s->acc_scratch)
        return 0;
    if (vtm__accounts(s, ev->t, ev->y, ev->yp, s->acc_scratch) != 0)
        return NAN;
    double Q = 0;
    if (n->acc_heat_out >= 0)
        Q += s->acc_scratch[n->acc_heat_out];
    if (n->acc_heat_in >= 0)
        Q -= s->acc_scratch[n->acc_heat_in];
    return Q;
}

static void api_invalid(vtm_eval *ev, const char *fmt, ...)
{
    vtm_sim *s = ev->sim;
    char buf[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    ev->invalid = 1;
    snprintf(s->invalid_msg, sizeof s->invalid_msg, "%s (%s): %s",
             ev->comp ? ev->comp->def->name : "?", ev->comp ? ev->comp->type->name : "?", buf);
    s->invalid_t = ev->t;
    /* the retries after a state left a domain can end on non-finite states,
     * whose reports say less than the one that left it: keep that */
    int finite = 1;
    for (int i = 0; i < s->n && finite; i++)
        finite = isfinite(ev->y[i]);
    if (finite || !s->domain_msg[0]) {
        memcpy(s->domain_msg, s->invalid_msg, sizeof s->domain_msg);
        s->domain_t = ev->t;
    }
}

static double api_regularization(const vtm_eval *ev)
{
    return ev->sim->reg_scale > 1 ? ev->sim->reg_scale : 1.0;
}

static const char *api_table_axis_unit(const vtm_table *t, int axis)
{
    return axis == 0 ? t->xunit : axis == 1 ? t->yunit : t->unit;
}

static void api_require_unit(vtm_comp *c, const vtm_signal *g, const char *unit,
                             const vtm_signal *like, const char *what)
{
    char w[96];
    snprintf(w, sizeof w, "%s (%s): %s", c->def->name, c->type->name, what ? what : "a value");
    require_unit(c->sim, g, unit, like, w);
}

static const char *api_quantity_unit(const vtm_comp *c, int p)
{
    return param_ok(c, p, "quantity_unit") && c->pv[p].unit[0] ? c->pv[p].unit : "1";
}

const vtm_api vtm__host_api = {
    .abi_version = VTM_ABI_VERSION,
    .api_size = sizeof(vtm_api),
    .register_type = vtm__register_type,
    .name = api_name,
    .data = api_data,
    .given = api_given,
    .quantity = api_quantity,
    .signal = api_signal,
    .node = api_node,
    .medium = api_medium,
    .table = api_table,
    .flag = api_flag,
    .signals = api_signals,
    .limits = api_limits,
    .error = api_error,
    .unknown = api_unknown,
    .equation = api_equation,
    .var_unknown = api_var_unknown,
    .var_unit = api_var_unit,
    .node_define = api_node_define,
    .roots = api_roots,
    .account = api_account,
    .branch_setup = api_branch_setup,
    .signal_unit = api_signal_unit,
    .node_info = api_node_info,
    .node_name = api_node_name,
    .reserve = api_reserve,
    .reserve_signal = api_reserve_signal,
    .reserve_node = api_reserve_node,
    .reserve_dual = api_reserve_dual,
    .branch_pattern = api_branch_pattern,
    .time = api_time,
    .y = api_y,
    .yp = api_yp,
    .value = api_value,
    .grad = api_grad,
    .node_T = api_node_T,
    .node_p = api_node_p,
    .node_state = api_node_state,
    .res_add = api_res_add,
    .jac_add = api_jac_add,
    .jac_add_dual = api_jac_add_dual,
    .node_heat = api_node_heat,
    .node_heat_jac = api_node_heat_jac,
    .account_add = api_account_add,
    .branch_residual = api_branch_residual,
    .branch_jacobian = api_branch_jacobian,
    .branch_m = api_branch_m,
    .table_eval = api_table_eval,
    .table_dims = api_table_dims,
    .table_unit = api_table_unit,
    .node_inflow = api_node_inflow,
    .regularization = api_regularization,
    .invalid = api_invalid,
    .table_check = check_range,
    .quantity_unit = api_quantity_unit,
    .table_axis_unit = api_table_axis_unit,
    .require_unit = api_require_unit,
    .medium_prop = vtm__medium_prop,
    .branch_law_residual = api_branch_law_residual,
    .frame = api_frame,
    .signal_constant = api_signal_constant,
};
