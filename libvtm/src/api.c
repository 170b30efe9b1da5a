/*
 * api.c -- parameters by name: "component.parameter" (dotted for groups,
 * "radiator.hot.c2"). A value set on a model is applied when a simulation is
 * built, without reading any file again. The run's settings have names of
 * the same shape: "simulation.stop", "outputs.traces.max_rows".
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"


/* ---- settings: simulation.* and outputs.traces.max_rows -------------------- */

typedef struct setting {
    const char *name, *unit;
    size_t off;
} setting;

static const setting settings[] = {
    {"simulation.start", "s", offsetof(vtm_model, start)},
    {"simulation.stop", "s", offsetof(vtm_model, stop)},
    {"simulation.rtol", "1", offsetof(vtm_model, rtol)},
    {"simulation.atol", "1", offsetof(vtm_model, atol)},
    {"simulation.max_step", "s", offsetof(vtm_model, max_step)},
    {"simulation.step", "s", offsetof(vtm_model, fixed_step)}, /* > 0: the fixed-step solver */
    {"simulation.newton", "1", offsetof(vtm_model, fixed_newton)},
    {"outputs.traces.max_rows", "1", offsetof(vtm_model, max_rows)},
};
#define NSETTINGS ((int)(sizeof settings / sizeof *settings))

/* The setting called `name` (when no component takes the name's head), or
 * NULL with no error set when the name is not a setting's. */
static const setting *find_setting(vtm_model *m, const char *name, vtm_status *st)
{
    const char *dot = name ? strchr(name, '.') : NULL;
    *st = VTM_OK;
    if (!dot)
        return NULL;
    size_t nh = (size_t)(dot - name);
    int sim = nh == 10 && !strncmp(name, "simulation", nh), out = nh == 7 && !strncmp(name, "outputs", nh);
    if (!sim && !out)
        return NULL;
    char head[16];
    memcpy(head, name, nh);
    head[nh] = 0;
    if (vtm__model_comp(m, head) >= 0)
        return NULL;
    const char *names[NSETTINGS];
    int n = 0;
    for (int i = 0; i < NSETTINGS; i++) {
        if (!strcmp(settings[i].name, name))
            return &settings[i];
        if (!strncmp(settings[i].name, name, nh + 1))
            names[n++] = settings[i].name + nh + 1;
    }
    const char *near = vtm__nearest(dot + 1, names, n);
    char list[256] = "";
    for (int i = 0; i < n; i++)
        snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", i ? ", " : "", names[i]);
    *st = vtm__fail(m->ctx, VTM_ENOTFOUND, NULL, "%s has no setting '%s'%s%s%s (it has %s)", head,
                    dot + 1, near ? " (did you mean '" : "", near ? near : "", near ? "'?)" : "",
                    list);
    return NULL;
}

static vtm_status set_setting(vtm_model *m, const setting *g, double v)
{
    double *p = (double *)((char *)m + g->off);
    if (!isfinite(v))
        return vtm__fail(m->ctx, VTM_EINVAL, NULL, "%s: value is not finite", g->name);
    if (p == &m->rtol || p == &m->atol) {
        if (!(v > 0))
            return vtm__fail(m->ctx, VTM_EINVAL, NULL, "%s must be positive", g->name);
        if (p == &m->rtol && !(v < 1))
            return vtm__fail(m->ctx, VTM_EINVAL, NULL, "%s must be below 1, not %g", g->name, v);
    } else if (p == &m->max_step) {
        if (v < 0)
            return vtm__fail(m->ctx, VTM_EINVAL, NULL, "%s must be positive (or 0: no limit)",
                             g->name);
    } else if (p == &m->fixed_step) {
        if (v < 0)
            return vtm__fail(m->ctx, VTM_EINVAL, NULL,
                             "%s must be positive (the fixed-step solver) or 0 (the adaptive one)",
                             g->name);
    } else if (p == &m->fixed_newton) {
        if (!(v >= 1 && v <= 100) || v != floor(v))
            return vtm__fail(m->ctx, VTM_EINVAL, NULL,
                             "%s must be a whole number of iterations from 1 to 100", g->name);
    } else if (p == &m->max_rows) {
        if (!(v >= 1) || v != floor(v))
            return vtm__fail(m->ctx, VTM_EINVAL, NULL, "%s must be a whole number of rows, at least 1",
                             g->name);
    } else if (p == &m->start ? !(m->stop > v) : !(v > m->start)) {
        return vtm__fail(m->ctx, VTM_EINVAL, NULL,
                         "%s = %g s: the stop time must come after the start time (%g s to %g s)",
                         g->name, v, p == &m->start ? v : m->start, p == &m->stop ? v : m->stop);
    }
    if ((p == &m->start || p == &m->stop) &&
        !vtm__span_resolvable(p == &m->start ? v : m->start, p == &m->stop ? v : m->stop))
        return vtm__fail(m->ctx, VTM_EINVAL, NULL,
                         "%s = %g s: the run from %g s to %g s cannot be solved in double "
                         "precision: its length must be finite and above 1e-9 of its times",
                         g->name, v, p == &m->start ? v : m->start, p == &m->stop ? v : m->stop);
    *p = v;
    if (p == &m->stop)
        m->has_stop = 1;
    return VTM_OK;
}

static vtm_status find_param(vtm_model *m, const char *name, int *ci, int *pi)
{
    const char *dot = name ? strchr(name, '.') : NULL;
    char head[256];
    if (!dot || (size_t)(dot - name) >= sizeof head)
        return vtm__fail(m->ctx, VTM_EINVAL, NULL, "'%s' is not COMPONENT.PARAMETER",
                         name ? name : "(null)");
    memcpy(head, name, (size_t)(dot - name));
    head[dot - name] = 0;
    *ci = vtm__model_comp(m, head);
    if (*ci < 0)
        return vtm__fail(m->ctx, VTM_ENOTFOUND, NULL, "no component '%s'", head);
    const vtm_type *t = m->comps[*ci].type;
    for (int i = 0; t->params[i].name; i++)
        if (strcmp(t->params[i].name, dot + 1) == 0) {
            if (t->params[i].kind != VTM_PARAM_QUANTITY && t->params[i].kind != VTM_PARAM_SIGNAL)
                return vtm__fail(m->ctx, VTM_EINVAL, NULL, "%s is not a numeric parameter", name);
            *pi = i;
            return VTM_OK;
        }
    return vtm__fail(m->ctx, VTM_ENOTFOUND, NULL, "%s (%s) has no parameter '%s'", head, t->name,
                     dot + 1);
}

/* The value as written (or default), in SI; references are not numbers.
 * any: a SIGNAL parameter written as a reference or a lookup passes (*v
 * untouched): --set makes it a constant for the run. */
static vtm_status written_value_of(vtm_model *m, int ci, int pi, double *v, int any)
{
    const vtm__compdef *d = &m->comps[ci];
    const vtm_param_desc *pd = &d->type->params[pi];
    const vtm__ynode *n = NULL;
    char msg[256], head[128];
    const char *dot = strchr(pd->name, '.');
    for (int layer = d->npatches; layer >= 0 && !n; layer--) {
        const vtm__ynode *map = layer ? d->patches[layer - 1] : d->def;
        if (!dot) {
            n = vtm__ymap_get(map, pd->name);
        } else if ((size_t)(dot - pd->name) < sizeof head) {
            memcpy(head, pd->name, (size_t)(dot - pd->name));
            head[dot - pd->name] = 0;
            n = vtm__ymap_get(vtm__ymap_get(map, head), dot + 1);
        }
    }
    const char *text = n && n->kind == VTM__YSCALAR ? n->str : (!n ? pd->def : NULL);
    if (any && pd->kind == VTM_PARAM_SIGNAL && n && (n->kind == VTM__YMAP || !n->plain ||
                                                     vtm__quantity(m->ctx, n->str, pd->unit, v,
                                                                   NULL, 0, msg, sizeof msg)))
        return VTM_OK;
    if (!text || !*text)
        return vtm__fail(m->ctx, VTM_EINVAL, NULL, "%s.%s has no numeric value", d->name, pd->name);
    if (vtm__quantity(m->ctx, text, pd->unit, v, NULL, 0, msg, sizeof msg) != 0)
        return vtm__fail(m->ctx, VTM_EINVAL, NULL, "%s.%s is '%s', not a constant quantity",
                         d->name, pd->name, text);
    return VTM_OK;
}

static vtm_status written_value(vtm_model *m, int ci, int pi, double *v)
{
    return written_value_of(m, ci, pi, v, 0);
}

vtm_status vtm_model_set_param(vtm_model *m, const char *name, double value)
{
    int ci, pi;
    double old;
    if (!m)
        return VTM_EINVAL;
    vtm__model_unbuild(m);
    vtm_status st;
    const setting *g = find_setting(m, name, &st);
    if (g || st)
        return g ? set_setting(m, g, value) : st;
    st = find_param(m, name, &ci, &pi);
    if (st)
        return st;
    if (!isfinite(value))
        return vtm__fail(m->ctx, VTM_EINVAL, NULL, "%s: value is not finite", name);
    if ((st = written_value_of(m, ci, pi, &old, 1)))
        return st;
    for (int i = 0; i < m->noverrides; i++)
        if (m->overrides[i].comp == ci && m->overrides[i].param == pi) {
            m->overrides[i].value = value;
            return VTM_OK;
        }
    vtm__override *o = vtm__grow(m->overrides, &m->cap_overrides, m->noverrides + 1, sizeof *o);
    if (!o)
        return vtm__fail(m->ctx, VTM_ENOMEM, NULL, "out of memory");
    m->overrides = o;
    m->overrides[m->noverrides].comp = ci;
    m->overrides[m->noverrides].param = pi;
    m->overrides[m->noverrides].value = value;
    m->noverrides++;
    return VTM_OK;
}

vtm_status vtm_model_get_param(vtm_model *m, const char *name, double *value)
{
    int ci, pi;
    if (!m || !value)
        return VTM_EINVAL;
    vtm_status st;
    const setting *g = find_setting(m, name, &st);
    if (g || st) {
        if (g)
            *value = *(const double *)((const char *)m + g->off);
        return st;
    }
    st = find_param(m, name, &ci, &pi);
    if (st)
        return st;
    for (int i = 0; i < m->noverrides; i++)
        if (m->overrides[i].comp == ci && m->overrides[i].param == pi) {
            *value = m->overrides[i].value;
            return VTM_OK;
        }
    return written_value(m, ci, pi, value);
}

vtm_status vtm_model_set_param_text(vtm_model *m, const char *name, const char *text)
{
    char msg[512];
    double v;
    if (!m || !text)
        return VTM_EINVAL;
    vtm__model_unbuild(m);
    /* the fixed-step method, the one setting that is a word (scripts/fixed_accuracy
     * runs a model written for one method with the other) */
    if (name && !strcmp(name, "simulation.method") && vtm__model_comp(m, "simulation") < 0) {
        if (strcmp(text, "euler") && strcmp(text, "bdf2"))
            return vtm__fail(m->ctx, VTM_EINVAL, NULL,
                             "simulation.method: '%s' is not a method (euler or bdf2)", text);
        m->fixed_method = !strcmp(text, "bdf2") ? VTM__FIXED_BDF2 : VTM__FIXED_EULER;
        return VTM_OK;
    }
    const char *unit = vtm_model_param_unit(m, name);
    if (!unit)
        return vtm_errcode(m->ctx);
    if (vtm__quantity(m->ctx, text, unit, &v, NULL, 0, msg, sizeof msg) != 0)
        return vtm__fail(m->ctx, VTM_EINVAL, NULL, "%s: %s", name, msg);
    return vtm_model_set_param(m, name, v);
}

const char *vtm_model_param_unit(vtm_model *m, const char *name)
{
    int ci, pi;
    vtm_status st;
    if (!m)
        return NULL;
    const setting *g = find_setting(m, name, &st);
    if (g || st)
        return g ? g->unit : NULL;
    if (find_param(m, name, &ci, &pi))
        return NULL;
    const char *u = m->comps[ci].type->params[pi].unit;
    return u ? u : "1";
}


/* ---- describing types ------------------------------------------------------ */

static const char *kind_word(vtm_param_kind k)
{
    switch (k) {
    case VTM_PARAM_QUANTITY: return "quantity";
    case VTM_PARAM_SIGNAL: return "quantity, reference or lookup";
    case VTM_PARAM_NODE: return "node";
    case VTM_PARAM_MEDIUM: return "medium";
    case VTM_PARAM_TABLE: return "table";
    case VTM_PARAM_BOOL: return "true/false";
    case VTM_PARAM_CHOICE: return "choice";
    case VTM_PARAM_SIGNALS: return "list of signals";
    case VTM_PARAM_LIMITS: return "[lo, hi]";
    }
    return "?";
}

static const char *unit_word(const char *u)
{
    if (!u)
        return "";
    if (!strcmp(u, "*"))
        return "any";
    return u;
}

/* The values a parameter allows, for the docs: its domain; any finite value
 * for a quantity without one. */
static const char *domain_word(const vtm_param_desc *p)
{
    if (vtm__param_has_domain(p))
        return p->choices;
    switch (p->kind) {
    case VTM_PARAM_QUANTITY:
    case VTM_PARAM_SIGNAL:
    case VTM_PARAM_SIGNALS:
    case VTM_PARAM_LIMITS:
        return "finite";
    default:
        return "";
    }
}

/* A Markdown table cell: '|' written as "\\|" so that a choice ("min|product")
 * or a doc with |m| stays in its cell. */
static void md_cell3(FILE *f, const char *a, const char *b, const char *c)
{
    const char *part[3] = {a, b, c};
    fputs("| ", f);
    for (int k = 0; k < 3; k++)
        for (const char *s = part[k]; s && *s; s++) {
            if (*s == '|')
                fputc('\\', f);
            fputc(*s, f);
        }
    fputc(' ', f);
}

static void md_cell(FILE *f, const char *a, const char *b) { md_cell3(f, a, b, NULL); }

static void write_type(FILE *f, const vtm_type *t, int md)
{
    if (md) {
        fprintf(f, "## `%s`\n\n%s.\n\n", t->name, t->doc ? t->doc : "");
        if (t->equations)
            fprintf(f, "Equations: `%s`\n\n", t->equations);
        fprintf(f, "| parameter | kind | unit | values | default | meaning |\n"
                   "|---|---|---|---|---|---|\n");
        for (int i = 0; t->params[i].name; i++) {
            const vtm_param_desc *p = &t->params[i];
            const char *ch = p->kind == VTM_PARAM_CHOICE ? p->choices : NULL;
            fprintf(f, "| `%s` ", p->name);
            md_cell3(f, kind_word(p->kind), ch ? ": " : "", ch);
            md_cell(f, unit_word(p->unit), NULL);
            md_cell(f, domain_word(p), NULL);
            md_cell(f, !p->def ? "required" : !*p->def ? "optional" : p->def, NULL);
            md_cell(f, p->doc, NULL);
            fputs("|\n", f);
        }
        fprintf(f, "\n| variable | unit | meaning |\n|---|---|---|\n");
        for (int i = 0; t->vars[i].name; i++) {
            fprintf(f, "| `%s` ", t->vars[i].name);
            md_cell(f, unit_word(t->vars[i].unit), NULL);
            md_cell(f, t->vars[i].doc, NULL);
            fputs("|\n", f);
        }
        fprintf(f, "\n");
        return;
    }
    fprintf(f, "%s: %s\n", t->name, t->doc ? t->doc : "");
    if (t->equations)
        fprintf(f, "  equations: %s\n", t->equations);
    fprintf(f, "  parameters:\n");
    for (int i = 0; t->params[i].name; i++) {
        const vtm_param_desc *p = &t->params[i];
        char unit[80] = "";
        const char *ch = p->kind == VTM_PARAM_CHOICE ? p->choices : NULL;
        if (p->unit && strcmp(p->unit, "1"))
            snprintf(unit, sizeof unit, " [%s]", unit_word(p->unit));
        if (vtm__param_has_domain(p))
            snprintf(unit + strlen(unit), sizeof unit - strlen(unit), " %s", p->choices);
        fprintf(f, "    %-14s %s%s%s%s, %s%s%s\n", p->name, kind_word(p->kind), unit,
                ch ? " " : "", ch ? ch : "",
                !p->def ? "required" : !*p->def ? "optional" : "default ",
                p->def && *p->def ? p->def : "", p->doc ? "" : "");
        if (p->doc)
            fprintf(f, "                   %s\n", p->doc);
    }
    fprintf(f, "  variables:\n");
    for (int i = 0; t->vars[i].name; i++)
        fprintf(f, "    %-14s [%s] %s\n", t->vars[i].name, unit_word(t->vars[i].unit),
                t->vars[i].doc ? t->vars[i].doc : "");
    fprintf(f, "\n");
}

vtm_status vtm_types_write(vtm_ctx *ctx, FILE *f, int md, const char *const *names, int n)
{
    if (!ctx || !f)
        return VTM_EINVAL;
    if (md && n == 0)
        fprintf(f, "# Component types\n\nGenerated by `vtm types --markdown` from the type "
                   "descriptors; do not edit.\n\n");
    if (n == 0) {
        for (int i = 0; i < ctx->reg.ntypes; i++)
            write_type(f, ctx->reg.types[i], md);
        return VTM_OK;
    }
    for (int k = 0; k < n; k++) {
        const vtm_type *t = vtm__find_type(ctx, names[k]);
        if (!t) {
            /* not built in and not loaded: the plugin folders may have it */
            char *plugin = vtm__plugin_with_type(names[k], NULL);
            if (plugin && vtm__plugin_load(ctx, plugin, NULL, NULL) == VTM_OK)
                t = vtm__find_type(ctx, names[k]);
            free(plugin);
            vtm__clear_error(ctx);
        }
        if (!t) {
            const char *all[256];
            int na = 0;
            for (int i = 0; i < ctx->reg.ntypes && na < 256; i++)
                all[na++] = ctx->reg.types[i]->name;
            const char *near = vtm__nearest(names[k], all, na);
            return vtm__fail(ctx, VTM_ENOTFOUND, NULL, "no component type '%s'%s%s%s", names[k],
                             near ? " (did you mean '" : "", near ? near : "", near ? "'?)" : "");
        }
        write_type(f, t, md);
    }
    return VTM_OK;
}
