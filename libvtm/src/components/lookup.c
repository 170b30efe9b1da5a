/*
 * lookup -- a named table evaluated at signals (FORMAT.md `lookup`).
 *
 *   y = z(x)        1-D table (linear inside the range, then its extrapolation)
 *   y = z(x, y)     2-D table (bilinear inside the grid)
 *
 * x and y are quantities, references or lookups in the table's axis units
 * (SI); the output is in the table's z (1-D: y) unit. The same as writing
 * {lookup: TABLE, x: .., y: ..} inline, but with a name, so it can be traced
 * and referenced by several components. No unknowns, no equations; the
 * gradient is the chain rule through the table's partial derivatives.
 */
#include "comp.h"

enum { P_TABLE, P_X, P_Y };
enum { V_Y };

static const vtm_param_desc params[] = {
    {"table", VTM_PARAM_TABLE, NULL, NULL, "the table (a name in tables:)", NULL},
    {"x", VTM_PARAM_SIGNAL, "*", NULL, "first argument, in the table's x unit", NULL},
    {"y", VTM_PARAM_SIGNAL, "*", "", "second argument (2-D tables only), in the table's y unit",
     NULL},
    {0},
};

static const vtm_var_desc vars[] = {
    {"y", "*", "the table's value, in its z (1-D: y) unit"},
    {0},
};

typedef struct lookup {
    const vtm_table *table;
    const vtm_signal *x, *y; /* y NULL for a 1-D table */
} lookup;

static int setup(vtm_comp *c)
{
    lookup *l = api->data(c);
    l->table = api->table(c, P_TABLE);
    l->x = api->signal(c, P_X);
    l->y = NULL;
    int dims = api->table_dims(l->table);
    if (dims == 2) {
        if (!api->given(c, P_Y))
            return api->error(c, P_TABLE, "the table is 2-D: give y as well as x");
        l->y = api->signal(c, P_Y);
    } else if (api->given(c, P_Y)) {
        return api->error(c, P_Y, "the table is 1-D: it takes x only");
    }
    api->var_unit(c, V_Y, api->table_unit(l->table));
    /* x (and y) measure what the table's axes measure */
    api->require_unit(c, l->x, api->table_axis_unit(l->table, 0), NULL, "x (the table's x axis)");
    if (l->y)
        api->require_unit(c, l->y, api->table_axis_unit(l->table, 1), NULL,
                          "y (the table's y axis)");
    return 0;
}

/* No equation; a table with `extrapolation: error` is checked at every
 * residual, so a run that takes x out of its range fails even when only
 * outputs read y. */
static void residual(vtm_comp *c, vtm_eval *ev)
{
    lookup *l = api->data(c);
    double x = api->value(ev, l->x), y = l->y ? api->value(ev, l->y) : 0;
    api->table_check(ev, l->table, x, y);
}

static void derive(vtm_comp *c, int var, vtm_eval *ev, vtm_dual *out)
{
    lookup *l = api->data(c);
    vtm_dual x, y;
    double zx, zy;
    api->grad(ev, l->x, &x);
    if (l->y)
        api->grad(ev, l->y, &y);
    else
        vtm_dual_const(&y, 0);
    api->table_check(ev, l->table, x.v, y.v);
    double z = api->table_eval(l->table, x.v, y.v, &zx, &zy);
    vtm_dual_chain2(out, z, zx, &x, l->y ? zy : 0.0, &y);
}

const vtm_type vtm__type_lookup = {
    VTM_TYPE_HEAD("lookup"),
    .doc = "a 1-D or 2-D table evaluated at signals (a named lookup)",
    .equations = "y = z(x) (1-D) or y = z(x, y) (2-D)",
    .params = params,
    .vars = vars,
    .instance_size = sizeof(lookup),
    .setup = setup,
    .residual = residual,
    .derive = derive,
};
