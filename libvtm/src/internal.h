/*
 * internal.h -- what the stages of libvtm share. Not installed.
 *
 * Pipeline: yaml.c (text -> node tree with marks) -> model.c (tree -> model:
 * media, tables, inputs, component definitions, outputs, simulation) ->
 * build.c (model -> system: components set up, signals resolved, unknowns,
 * equations, Jacobian pattern) -> solve.c (IDAS + KLU) -> output.c (CSV).
 * The stages call only the ones before them; run.c, above them, runs them in
 * order (loading and checking a model, vtm_sim_new, vtm_model_run, vtm__run).
 */
#ifndef VTM_INTERNAL_H
#define VTM_INTERNAL_H

#include <signal.h>
#include <stddef.h>
#include <stdio.h>

#include "vtm/vtm.h"
#include "vtm/vtm_plugin.h"

#define VTM__FMT(a, b) __attribute__((format(printf, a, b)))
/* A rare path kept out of its caller, so the caller's common path needs no
 * stack frame (the host table's evaluation functions). */
#define VTM__COLD __attribute__((noinline, cold))

/* ---- Marks and errors --------------------------------------------------- */

/* A place in a model file. line and col are 1-based; file NULL: nowhere. */
typedef struct vtm__mark {
    const char *file;
    int line, col;
} vtm__mark;

typedef struct vtm__plugin {
    void *handle;
    char *path;
} vtm__plugin;

struct vtm_registry {
    vtm_ctx *ctx;
    const vtm_type **types;
    const char **origin;   /* per type: the plugin's path, NULL for a built-in */
    int ntypes, cap, cap_origin;
    const char *loading;   /* the plugin whose entry point runs (NULL: built-ins) */
    int open;          /* registration allowed (inside an entry point) */
    int failed;        /* a registration in this batch failed */
};

struct vtm_ctx {
    char msg[4096];
    vtm_status code;
    vtm__mark mark;
    char mark_file[1024];
    vtm_registry reg;
    vtm__plugin *plugins;
    int nplugins;
    struct ut_system *units;
    int units_cache; /* units.c: the cache of udunits' answers 1 valid, -1 not, 0 unchecked */
};

/* Record an error. With a mark the message reads "FILE:LINE:COL: error: ...". */
vtm_status vtm__fail(vtm_ctx *ctx, vtm_status code, const vtm__mark *mark, const char *fmt, ...)
    VTM__FMT(4, 5);
void vtm__clear_error(vtm_ctx *ctx);

void *vtm__alloc(size_t n);            /* zeroed; NULL on failure */
void *vtm__malloc(size_t n);           /* malloc, through the fault injection */
void *vtm__realloc(void *p, size_t n); /* realloc, through the fault injection */
/* Tests: the allocation after this many more fails, and all later ones (-1: off). */
extern long vtm__fault_countdown;
void *vtm__grow(void *p, int *cap, int need, size_t elem); /* NULL on failure */
char *vtm__strdup(const char *s);
/* printf("%.*g", prec, x) into buf (size >= 40 for the fast path), with `point` the
 * decimal point of LC_NUMERIC (localeconv): the same characters, at a tenth of the
 * cost (numfmt.c). Returns the length, as snprintf. */
int vtm__format_g(char *buf, size_t size, double x, int prec, const char *point);
/* A run from start to stop can be stepped in double precision (finite, resolvable). */
int vtm__span_resolvable(double start, double stop);
char *vtm__strfmt(const char *fmt, ...) VTM__FMT(1, 2);
/* vtm__strfmt("%s%c%s", a, sep, b) without the format (names "comp.var", built per unknown,
 * equation and variable): strlen and memcpy. */
char *vtm__strjoin(const char *a, char sep, const char *b);
/* snprintf(dst, size, "%s", src) without the format: the first size - 1 bytes and a NUL. */
void vtm__strcpy_n(char *dst, size_t size, const char *src);

/* A hash index from names to numbers (names.c). Keys are borrowed. */
typedef struct vtm__index {
    const char **keys;
    int *vals;
    size_t cap, n;
} vtm__index;
int vtm__index_get(const vtm__index *ix, const char *key); /* value or -1 */
int vtm__index_put(vtm__index *ix, const char *key, int val); /* 0, -1: out of memory */
void vtm__index_free(vtm__index *ix);

/* Every file vtm reads (model, include, table, input CSV) is at most this big. */
#define VTM__MAX_FILE_BYTES ((size_t)256 << 20)
/* A whole file, NUL-terminated (*len excludes the NUL; the file may hold NULs),
 * read with the cap `max`: NULL with errno set (EFBIG: larger than max,
 * EISDIR: a folder, ENOMEM, or fopen's/fread's errno). */
char *vtm__read_capped(const char *path, size_t max, size_t *len);

/* A name of the format: a letter, then letters, digits or _. */
int vtm__is_identifier(const char *s);

/* Edit distance, for "did you mean". */
int vtm__edit_distance(const char *a, const char *b);

/* ---- YAML tree (yaml.c) ------------------------------------------------ */

typedef enum { VTM__YSCALAR = 1, VTM__YSEQ, VTM__YMAP } vtm__ykind;

typedef struct vtm__ynode {
    vtm__ykind kind;
    char *str;                /* scalar text */
    int plain;                /* scalar written without quotes */
    vtm__mark mark;
    int n;                    /* items (seq) or pairs (map) */
    struct vtm__ynode **items;/* seq items, or map values */
    struct vtm__ynode **keys; /* map keys (scalars) */
} vtm__ynode;

/* Parse a file or string into a tree. `file` names it in marks (the string
 * must outlive the tree). Returns VTM_OK or a VTM_EMODEL/VTM_EIO error. */
vtm_status vtm__yaml_load(vtm_ctx *ctx, const char *file, const char *text, size_t len,
                          vtm__ynode **out);
void vtm__yaml_free(vtm__ynode *n);
vtm__ynode *vtm__ymap_get(const vtm__ynode *map, const char *key);
const vtm__ynode *vtm__ymap_key(const vtm__ynode *map, const char *key);
/* The value under key and, into *keynode (when not NULL), its key node: one scan. */
vtm__ynode *vtm__ymap_get_key(const vtm__ynode *map, const char *key, const vtm__ynode **keynode);

/* ---- Units (units.c) ------------------------------------------------------ */

/* Parse "8 L", "25 degC", a plain number (SI) into the SI value of `unit`
 * ("m^3", "K", "*" for any unit's SI base). On success *si_unit (if not NULL)
 * receives a static-or-owned string naming the SI unit (only for "*").
 * Returns 0, or -1 with an explanation in msg. */
int vtm__quantity(vtm_ctx *ctx, const char *text, const char *unit, double *value,
                  char *si_unit, size_t si_size, char *msg, size_t msgsize);
/* Is `text` a number ("1e-4", "-3")? */
int vtm__is_number(const char *text, double *value);
/* Convert a value in SI unit `si` into `unit` (for outputs): v_out = v*a + b. */
int vtm__unit_converter(vtm_ctx *ctx, const char *si, const char *unit, double *a, double *b,
                        char *msg, size_t msgsize);
/* Does `unit` parse, and what is its SI base? */
int vtm__unit_si(vtm_ctx *ctx, const char *unit, char *si, size_t si_size, double *a, double *b,
                 char *msg, size_t msgsize);

/* ---- Parameter domains (domain.c) ----------------------------------------- */

/* The values a parameter allows, parsed from vtm_param_desc.domain. A bound
 * named by a parameter (lo_param/hi_param >= 0) takes that one's value. */
typedef struct vtm__domain {
    int has_lo, has_hi, lo_open, hi_open;
    double lo, hi;             /* SI */
    int lo_param, hi_param;    /* -1: a number */
} vtm__domain;

/* Parse `text` (NULL: no bounds); t resolves parameter names. 0 or -1 + msg. */
int vtm__domain_parse(const vtm_type *t, const char *text, vtm__domain *d, char *msg, size_t msz);
/* v finite and within the bounds? */
int vtm__domain_holds(const vtm__domain *d, double v);
/* The domain in words with its unit: "> 0 K", "in (0, 1]". */
void vtm__domain_text(const vtm_type *t, const vtm__domain *d, const char *unit, char *buf,
                      size_t n);
/* Does the descriptor row declare a domain? */
int vtm__param_has_domain(const vtm_param_desc *pd);

/* ---- Tables and inputs (table.c, input.c) --------------------------------- */

typedef enum { VTM__EXTRAP_HOLD = 0, VTM__EXTRAP_LINEAR, VTM__EXTRAP_ERROR } vtm__extrap;

struct vtm_table {
    char *name;
    int dims;          /* 1 or 2 */
    int nx, ny;
    double *x, *y, *z; /* z[i*ny + j] = z(x_i, y_j); 1-D: z[i] = y(x_i) */
    vtm__extrap extrap;
    char unit[64];     /* SI unit of the values */
    char xunit[64], yunit[64];
    vtm__mark mark;
    /* the units as written ("degC"; "" for SI numbers), for messages: a
     * written value is (SI - b) / a */
    char xtext[64], ytext[64], ztext[64];
    double xa, xb, ya, yb, za, zb;
};

/* "130 degC": an SI value on axis 0 (x), 1 (y) or 2 (values) in the unit the
 * table was written in, to 6 digits (axis + 3: to 17, every digit). */
void vtm__table_value_text(const vtm_table *t, int axis, double si, char *buf, size_t n);

/* Look up; derivatives optional. Out of range: hold, linear, or (error) hold
 * and count an out-of-range evaluation. */
double vtm__table_eval(const vtm_table *t, double x, double y, double *dz_dx, double *dz_dy);
void vtm__table_free(vtm_table *t);

typedef enum { VTM__INTERP_LINEAR = 0, VTM__INTERP_PREVIOUS } vtm__interp;
/* What changes at an input breakpoint (solve.c): a held value, a linear slope. */
enum { VTM__BRK_JUMP = 1, VTM__BRK_KINK = 2 };

typedef struct vtm__input {
    char *name;
    int nt, ncol;
    double *t;          /* [s] */
    double **col;       /* col[k][i] in SI */
    char **colname;     /* model-side names */
    char (*unit)[64];   /* SI unit per column */
    vtm__interp interp;
    vtm__mark mark;
    double *live;       /* per column: a value held by vtm_sim_set_input (NAN: the data) */
} vtm__input;

/* Value of column k at time t; *hint caches the last interval. */
double vtm__input_eval(const vtm__input *in, int k, double t, int *hint);
/* The same; left: a held input's value at a sample (within 1e-9 max(1, |t|)
 * s of t) is the one before it (its left limit) instead of the new one. */
double vtm__input_eval_side(const vtm__input *in, int k, double t, int *hint, int left);
void vtm__input_free(vtm__input *in);

/* Read a CSV file into rows of fields (comments '#' skipped). The caller owns
 * the result (vtm__csv_free). Returns 0 or -1 with msg. */
typedef struct vtm__csv {
    int nrows, ncols;      /* ncols: of the header */
    char ***cell;          /* cell[r][c]; row 0 is the header */
    int *line;             /* file line of each row */
    int *nfields;
    size_t bytes;          /* the size of the file read */
} vtm__csv;
/* The file may be at most VTM__MAX_FILE_BYTES; a NUL byte in it is refused
 * ("PATH:LINE:COL: a NUL byte ..."). */
int vtm__csv_read(const char *path, vtm__csv *csv, char *msg, size_t msgsize);
/* The same with a smaller cap (bytes; a file bigger is refused). */
int vtm__csv_read_capped(const char *path, size_t max, vtm__csv *csv, char *msg, size_t msgsize);
void vtm__csv_free(vtm__csv *csv);
/* The index of the header field `name` (row 0), or -1. */
int vtm__csv_column(const vtm__csv *csv, const char *name);
/* Parse CSV text already in memory (`path` names it in messages). */
int vtm__csv_parse(const char *path, const char *text, size_t len, vtm__csv *csv, char *msg,
                   size_t msgsize);

/* ---- Media with property tables of T (medium.c) --------------------------- */

/* Tables of cp, rho (liquids) and mu against T, linear in T (ln mu linear in
 * T), held outside [T[0], T[n-1]]. e[i] is the exact integral of the
 * piecewise-linear cp from 0 K to T[i] (cp held at cp[0] below T[0]), so the
 * enthalpy e(T) is piecewise quadratic and de/dT = cp(T) everywhere. */
struct vtm_medium_table {
    int n;
    double *T, *cp, *rho, *lnmu, *e; /* rho NULL: gas; lnmu NULL: no viscosity */
    double per_K;              /* [1/K] (n - 1)/(T[n-1] - T[0]): rows per kelvin on average */
};
/* cp(T) [J/(kg*K)] with dcp/dT (NULL allowed); constants for md->table NULL. */
double vtm__medium_cp(const vtm_medium *md, double T, double *dcp);
/* e(T) = integral of cp from 0 K [J/kg] (cp T for a constant medium); de/dT = cp. */
double vtm__medium_e(const vtm_medium *md, double T, double *de);
/* A liquid's rho(T) [kg/m^3] (md->rho for a constant medium) with drho/dT. */
double vtm__medium_rho(const vtm_medium *md, double T, double *drho);
/* mu(T) [Pa*s] with dmu/dT, or NaN when the medium has no viscosity. */
double vtm__medium_mu(const vtm_medium *md, double T, double *dmu);
/* The public api->medium_prop. */
double vtm__medium_prop(const vtm_medium *md, vtm_medium_prop prop, double T, double p,
                        double *d_dT);
/* Read a property table for medium `mname` (kind in med->kind) from a parsed
 * CSV (`file` for marks: an interned path or a library name) into med->table,
 * and set med->rho, med->cp at med->T_ref. Errors at FILE:LINE:COL. */
vtm_status vtm__medium_read_csv(vtm_ctx *ctx, vtm_medium *med, const vtm__csv *csv,
                                const char *file);
/* A built-in library medium by name: its CSV text (data/media/NAME.csv,
 * compiled in), kind, molar mass (gas), or NULL. */
typedef struct vtm__media_lib {
    const char *name;
    vtm_medium_kind kind;
    double molar_mass; /* [kg/mol], gas */
    const char *file;  /* "data/media/NAME.csv" for marks */
    const char *text;
} vtm__media_lib;
const vtm__media_lib *vtm__media_library(const char *name);
/* The library names (NULL-terminated), for did-you-mean. */
const char *const *vtm__media_library_names(int *n);
void vtm__medium_table_free(struct vtm_medium_table *t);

/* ---- The model (model.c) -------------------------------------------------- */

#define VTM__MAX_PATCHES 8
typedef struct vtm__compdef {
    char *name;
    const vtm_type *type;
    vtm__ynode *def;     /* the mapping (owned by a tree of the model) */
    vtm__ynode *patches[VTM__MAX_PATCHES]; /* later definitions without type */
    int npatches;
    vtm__mark mark;      /* of the name */
    vtm__mark type_mark;
} vtm__compdef;

typedef struct vtm__trace_var {
    char *name;          /* "radiator.Q" */
    char *unit;          /* requested unit or NULL */
    vtm__mark mark;
} vtm__trace_var;

typedef struct vtm__override {
    int comp, param;
    double value;
} vtm__override;

struct vtm_model {
    vtm_ctx *ctx;
    char *path, *dir;          /* dir: folder for relative paths */
    char *name, *description;
    vtm__ynode **trees;        /* every parsed file */
    char **files;              /* file names used in marks */
    int ntrees, nfiles, cap_trees, cap_files;

    vtm_medium *media;
    vtm__mark *media_marks;
    int nmedia;
    vtm_table **tables;
    int ntables;
    vtm__input **inputs;
    int ninputs;
    vtm__compdef *comps;
    int ncomps;

    char *trace_file;
    vtm__mark trace_file_mark; /* of the traces file key's value (file NULL: none) */
    double trace_interval;     /* [s], 0: no traces */
    vtm__mark interval_mark;   /* of interval (or of the traces section) */
    double max_rows;           /* most trace rows a run may write; 0: VTM__MAX_ROWS */
    vtm__trace_var *trace_vars;
    int ntrace_vars;
    int trace_all;
    vtm__mark traces_mark;
    char *energy_file;
    vtm__mark energy_file_mark;

    double start, stop, rtol, atol, max_step;
    int has_stop;
    /* the fixed-step solver (fixed.c): fixed_step > 0 selects it */
    double fixed_step;         /* [s] */
    double fixed_newton;       /* Newton iterations per step (a whole number >= 1) */
    double fixed_refactor;     /* refactor the frozen Jacobian every this many steps; 0: never */
    int fixed_method;          /* VTM__FIXED_EULER or VTM__FIXED_BDF2 */
    int fixed_fail;            /* 1: a step whose Newton does not converge fails the run */
    FILE *timing_out;          /* vtm_model_run prints the per-step timing report here */
    int reduce;                /* simulation: reduce (default 1): alias series flows (reduce.c) */
    double t_reached;          /* where the last vtm_model_run stopped [s] */
    /* fuel burnt in the last vtm_model_run: one entry per `fuel` account */
    struct vtm__fuel { char *comp; double joules, kg; } *fuel;
    int nfuel;
    /* the build of the model as it is now (run.c: made by loading and by
     * vtm_model_check), for the next vtm_model_run to take instead of building
     * again; NULL when none. Every call that may change the model drops it
     * first (vtm__model_unbuild). */
    vtm_sim *built;
    double built_seconds;      /* the wall time that build took [s] (vtm run --timing) */

    vtm__override *overrides;
    int noverrides, cap_overrides;

    /* reading (model.c) */
    vtm__index comp_ix, table_ix, input_ix, medium_ix; /* name -> index */
    int cap_comps;
    struct vtm__incl {
        unsigned long long dev, ino; /* the file (0, 0: a string) */
        const char *file;
    } chain[17];                     /* the files being read, outermost first (the
                                        top file and 16 levels of includes) */
    int nchain;
    int nincludes;                   /* include files read so far */
    size_t bytes_read;               /* by all the model's files */
    const char *read_dir;            /* the folder of the file being read (its tables and
                                        inputs are relative to it), NULL after reading */

    /* sensors: (model.c): an experiment that measures `var` reads `reads`
     * instead (a sensor's own dynamics, e.g. a lag added by diagnose).
     * Strings are the YAML tree's; a later file's entry for a var wins. */
    struct vtm__sensor {
        const char *var, *reads;
        vtm__mark mark;              /* of the entry's value */
    } *sensors;
    int nsensors, cap_sensors;
};

/* Default limit on the rows of a traces file (max_rows:, --max-rows). */
#define VTM__MAX_ROWS 1e7

/* Read a model file or text (and its includes, tables, inputs) into *out,
 * without building it (run.c's vtm_model_load_file/_string check it by
 * building it once). On failure *out is NULL. */
vtm_status vtm__model_read_file(vtm_ctx *ctx, const char *path, vtm_model **out);
vtm_status vtm__model_read_string(vtm_ctx *ctx, const char *text, const char *name,
                                  const char *base_dir, vtm_model **out);

/* Find a component / input / table / medium by name, or -1. */
int vtm__model_comp(const vtm_model *m, const char *name);
int vtm__model_input(const vtm_model *m, const char *name);
int vtm__model_table(const vtm_model *m, const char *name);
int vtm__model_medium(const vtm_model *m, const char *name);
/* What an experiment measuring variable `var` ("block.T") reads: the model's
 * `sensors:` entry for it ("block_T_sensor.y"), or `var` itself. */
const char *vtm__model_sensor(const vtm_model *m, const char *var);
/* Both sides of every sensors: entry are variables of the built system s
 * (VTM_EMODEL at the entry otherwise; part of checking a loaded model). */
vtm_status vtm__model_check_sensors(vtm_model *m, vtm_sim *s);
/* "did you mean": nearest of n names within distance 3, or NULL. */
const char *vtm__nearest(const char *name, const char *const *names, int n);
/* Every key of `map` is one of allowed[] (NULL-terminated), else VTM_EMODEL at the key:
 * "unknown key 'K' in WHAT (did you mean 'X'?)" (model.c; experiment.c reads with it too). */
vtm_status vtm__check_keys(vtm_ctx *ctx, const vtm__ynode *map, const char *what,
                           const char *const *allowed);

/* ---- The built system (build.c) ------------------------------------------- */

typedef struct vtm__pvalue {
    int given;
    double q;                  /* QUANTITY */
    vtm_signal *sig;           /* SIGNAL */
    vtm_node *node;            /* NODE */
    const vtm_medium *medium;  /* MEDIUM */
    const vtm_table *table;    /* TABLE */
    int flag;                  /* BOOL / CHOICE */
    const vtm_signal **sigs;   /* SIGNALS */
    int nsigs;
    double lo, hi;             /* LIMITS */
    char unit[64];             /* QUANTITY, LIMITS: SI unit as written ("*" params) */
    vtm__mark mark;            /* of the value (or of the component) */
} vtm__pvalue;

typedef struct vtm__var {
    vtm_comp *comp;            /* NULL: a column of a model input (input, col) */
    int var;                   /* index into type->vars */
    char *name;                /* "comp.var" or "input.column" */
    char unit[64];
    vtm_index unknown;         /* or -1: derived */
    const vtm__input *input;   /* comp == NULL: its input and column, */
    int col, hint;             /* and the last interval (vtm__input_eval) */
    /* derived evaluation cache */
    unsigned stamp;
    int busy;
    vtm_dual val;
    /* a variable its type says the inputs of (var_inputs): its own dependencies */
    int *deps, ndeps;
    int deps_state;            /* as vtm_comp's */
} vtm__var;

typedef void (*vtm__res_fn)(vtm_comp *c, vtm_eval *ev, void *data, const vtm_frame *fr);

struct vtm_comp {
    const vtm_type *type;
    const vtm__compdef *def;
    vtm_sim *sim;
    int index;
    void *data;
    vtm__res_fn res;           /* the residual pass's call: type->residual_frame or
                                * vtm__res_plain (type->residual); vtm__comp_residual */
    vtm__pvalue *pv;           /* one per type->params */
    int nparams;
    int first_var, nvars;      /* into sim->vars */
    int first_root, nroots;
    int *root_dir;             /* scratch for event */
    int in_setup;
    int accounts;              /* it adds to energy accounts or flows into external nodes */
    vtm_node *node;            /* the first node it defined, or NULL */
    int nbranches;             /* branches it set up (branch_setup) */
    int *deps, ndeps;          /* unknowns its derived variables can depend on (build.c) */
    int deps_state;            /* 0 not found yet, 1 being found, 2 found, 3 too many */
    struct vtm__slot *slots;   /* where its k-th jac_add of a Jacobian went (build.c csc_pos) */
    int nslots;
    /* vtm__law_element: its type's residual is exactly vtm__law_residual_inline
     * (br, law) and its jacobian vtm__law_jacobian's (a built-in flow element's
     * promise; reduce.c's chain pass and vtm__jacobian_of may evaluate them
     * themselves while c->type is law_type), else NULL */
    const struct vtm_branch *law_br;
    const struct vtm__law *law;
    const vtm_type *law_type;  /* the type that declared it (its residual and jacobian) */
    /* vtm__capacity_element: its jacobian is the one entry cap describes while
     * c->type is cap_type (volume.c's promise), else NULL */
    const struct vtm__cap *cap;
    const vtm_type *cap_type;
    /* where a law or capacity element's entries sit in the CSC values,
     * resolved once per build (build.c jac_records), or NULL */
    const struct vtm__jrec *jrec;
    /* vtm__energy_leaf: its residual is exactly this term (reduce.c's pass adds
     * it while c->type is leaf_type), else NULL */
    const struct vtm__leaf *leaf;
    const vtm_type *leaf_type;
};

/* The CSC position of a Jacobian entry (eq, u) as a component last added it. */
typedef struct vtm__slot {
    int eq, u;
    long pos;                  /* into the values, or -1: not in the pattern */
} vtm__slot;

typedef enum {
    VTM__SIG_CONST = 1,
    VTM__SIG_UNKNOWN,
    VTM__SIG_DERIVED,
    VTM__SIG_INPUT,
    VTM__SIG_LOOKUP,
    VTM__SIG_TIME
} vtm__sigkind;

struct vtm_signal {
    vtm__sigkind kind;
    double v;                  /* CONST (changed after the build: bump sim->const_gen) */
    int idx;                   /* UNKNOWN: unknown; DERIVED: var; INPUT: column */
    const vtm__input *input;
    int hint;
    const vtm_table *table;    /* LOOKUP */
    vtm_signal *x, *y;
    char unit[64];
    int var;                   /* UNKNOWN, DERIVED: the variable, else -1 */
    vtm_sim *sim;
    vtm__mark mark;
    struct vtm_signal *next_owned;
    /* a parameter's value checked when evaluated (has_dom): the domain of
     * parameter `pidx` of component `owner` */
    int has_dom, pidx;
    vtm__domain dom;
    struct vtm_comp *owner;
    int sens_k;                /* CONST: 1 + the sensitivity parameter it is (0: none) */
};

struct vtm_node {
    vtm_node_def def;
    vtm_comp *owner;
    int index;
    int nbranches;
    vtm_index flow_mass_eq;    /* mass eq that flows add to (-1 for references) */
    int plain;                 /* internal fluid node of a constant medium (branch_law_residual) */
    vtm_index acc_heat_in, acc_heat_out, acc_adv;  /* external nodes */
};

typedef struct vtm__account {
    vtm_comp *comp;
    vtm_energy_kind kind;
    char *row;                 /* component name for the CSV */
} vtm__account;

typedef enum { VTM__EV_RESIDUAL = 0, VTM__EV_JACOBIAN, VTM__EV_ACCOUNT, VTM__EV_INIT } vtm__evmode;

#define VTM__DEFER 4
typedef struct vtm__deferred {
    const vtm_branch *br;
    double P;
} vtm__deferred;

struct vtm_eval {
    union {                    /* api->frame returns &fr: the same fields */
        vtm_frame fr;
        struct {
            double t;
            const double *y, *yp;
            double *F;         /* residual (RESIDUAL, ACCOUNT: scratch) */
        };
    };
    vtm_sim *sim;
    double cj;
    double *J;                 /* CSC values (JACOBIAN) */
    double *acc;               /* account rates (ACCOUNT) */
    vtm__evmode mode;
    unsigned stamp;
    vtm_comp *comp;            /* the component being evaluated */
    int bad;                   /* a misuse of the host table happened */
    vtm_comp *bad_comp;        /* the component that misused it */
    int invalid;               /* a component found the state outside its domain */
    vtm_comp *nf_comp;         /* the first component that added a non-finite value */
    int nf_eq;                 /* to this equation (-1: none) */
    double nf_value;
    /* sensitivities (sens.c): sens > 0 makes the constants and QUANTITY
     * parameters of the sensitivity parameters pseudo-unknowns n .. n+sens-1;
     * jac_add routes entries on them into dFdp[k*neq + eq] (when not NULL) */
    int sens, sens_lo;         /* the pseudo-unknowns of parameters sens_lo .. sens-1 */
    double *dFdp;
    double *Jp;                /* not NULL: dF/dy into J, dF/dy' into Jp (no cj) */
    vtm_comp *slot_comp;       /* the component whose jac_add calls slot_k counts */
    int slot_k;
    /* reduce.c's chain pass: branch_residual is kept in defer[] (applied once
     * the pressures are known), branch_jacobian adds nothing; branch_law_residual
     * on the pair's equation tear_eq solves it for its pressure tear_y[tear_u]
     * (coefficient tear_coef) and adds the transport at once when tear_terms */
    int torn, ndefer;
    vtm__deferred defer[VTM__DEFER];
    int tear_eq, tear_u, tear_terms;
    int cached;                /* a derived variable was cached at this stamp */
    double tear_coef;
    double *tear_y;
    /* last: vtm__eval_begin zeroes the fields above, only the first byte here */
    char bad_msg[512];         /* the misuse (bad), written once */
};

/* A component's residual in a residual pass: its residual_frame with its data
 * and the frame, when its type has one (no host call for either), else its
 * residual (vtm__res_plain). */
void vtm__res_plain(vtm_comp *c, vtm_eval *ev, void *data, const vtm_frame *fr);
static inline void vtm__comp_residual(vtm_comp *c, vtm_eval *ev)
{
    ev->comp = c;
    c->res(c, ev, c->data, &ev->fr);
}

typedef struct vtm__pair {
    int col, row;
} vtm__pair;
/* Sort pairs by column, then row, as qsort with that comparator would (the pairs have no
 * other fields): two stable counting passes, O(n + largest index) (util.c). */
void vtm__pairs_sort(vtm__pair *p, long n);
/* Index u into the set of *n indices (at most cap): 0, also for u < 0 (none) and
 * for one already in it; -1 when it is new and the set is full (util.c). */
int vtm__index_add(int *set, int *n, int cap, int u);

/* A unit a signal must measure, checked once every pattern set its units. */
typedef struct vtm__unit_req {
    const vtm_signal *sig;
    char unit[64];             /* or "" with `like` */
    const vtm_signal *like;
    char what[96];
} vtm__unit_req;

enum { VTM__FIXED_EULER = 0, VTM__FIXED_BDF2 = 1 };
#define VTM__FIXED_NEWTON 3

struct vtm_sim {
    vtm_model *model;
    vtm_ctx *ctx;
    vtm_comp *comps;
    int ncomps;
    int *acc_comps, nacc_comps; /* the components that can reach an account */
    vtm_node **nodes;
    int nnodes, cap_nodes;
    const vtm_branch **branches;
    vtm_comp **branch_owner;
    int nbranches, cap_branches;

    /* unknowns and equations */
    int n, neq, cap_n, cap_eq;
    char **uname;              /* "jacket.T" */
    int *udiff;                /* 1: differential */
    int *uowner, *eowner;      /* component index */
    char **ename;

    vtm__var *vars;
    int nvars, cap_vars;
    vtm__index var_ix;         /* vars[].name -> index (vtm__var_find) */
    int nvars_indexed;
    /* vtm__quantity's answers in this build (read_param): text -> the latest entry for it,
     * entries for other units of the same text chained by next */
    vtm__index qmemo_ix;
    struct vtm__qmemo {
        const char *unit;      /* the parameter's unit, compared as a pointer */
        double q;
        char si[64];
        int next;              /* -1: none */
    } *qmemo;
    int nqmemo, cap_qmemo;
    /* each type's parameter domains, parsed once per build (param_domain) */
    struct vtm__domcache {
        const vtm_type *type;
        vtm__domain *d;        /* one per parameter, as vtm__domain_parse gave it */
    } *domc;
    int ndomc, cap_domc;
    vtm__account *acc;
    int nacc, cap_acc;
    int nroots;
    vtm_signal *owned_signals;
    struct vtm__pool *pool_data, *pool_node, *pool_sig; /* build.c pool_alloc */
    const vtm_signal **range_sigs; /* inline lookups of `extrapolation: error` tables, */
    int *range_owner, nrange, cap_range; /* checked at every residual (their owners) */
    int *uown_first, *uown_list; /* unknowns by owner component (CSR) */
    vtm__unit_req *unit_reqs;  /* api->require_unit and references' units */
    int nunit_reqs, cap_unit_reqs;

    /* Jacobian pattern: CSC, column = unknown */
    vtm__pair *pairs;
    int npairs, cap_pairs;
    long nnz;
    long *colptr;
    long *rowind;
    vtm__slot *slots;          /* every component's jac_add positions (vtm_comp.slots) */
    struct vtm__jrec *jrecs;   /* the law and capacity elements' records (vtm_comp.jrec) */
    int jrec_state;            /* 0 not resolved yet, 1 resolved */

    /* evaluation */
    unsigned stamp;
    unsigned const_gen;        /* bumped where a constant signal's value changes after the
                                * build (sens.c, jaccheck.c: perturbations); reduce.c's pass
                                * keeps copies of some (r->o_leaf) */
    double *y0, *yp0;          /* initial values */
    double *scratchF;
    double *stored0;           /* stored energy per component at start */
    double *acc_scratch;       /* account rates for node_inflow */

    /* solver (solve.c) */
    void *sunctx;
    void *ida;
    void *yy, *yyp, *id, *yq, *A, *LS;
    int A_pattern;             /* jac_fn wrote the pattern into A (nothing else writes it) */
    void *yq_atol, *yq_dky;    /* the accounts' absolute tolerances [J] (solve.c,
                                * quad_tolerances) and a vector for their rates */
    double *yq_scale;          /* per account: the size [J] its tolerance was set from */
    double *qh_t, *qh_r;       /* the account rates of the last steps (quad_fn, quad_keep): */
    int qh_n;                  /* times and nacc rates each, oldest first (solver_failure) */
    double t;
    int started;
    double reg_scale;          /* zero-flow regularisation factor, 1 when solving */
    char invalid_msg[512];     /* the last `invalid` report, for failures */
    char domain_msg[512];      /* the last `invalid` report at a finite state: a
                                * failure names it rather than the NaN terms after */
    double domain_t;
    int nf_comp, nf_eq;        /* the last residual's first non-finite term (-1: none) */
    vtm_comp *late_comp;       /* a setup or pattern call made after the pattern was built */
    char late_msg[512];
    double invalid_t;
    volatile sig_atomic_t interrupt;
    vtm_stats stats;           /* IDAS's counts of the segments before the current one */
    int lin_stale;             /* after IDAReInit: the linear solver's counters still hold
                                * the last segment's until IDACalcIC or IDASolve sets up */
    long calls_res, calls_jac; /* residual and Jacobian callbacks IDAS made (for tests) */
    long calls_quad, calls_ic; /* the accounts' rate callbacks IDAS made, IDACalcIC calls
                                * (for tests) */
    long quad_etf_base;        /* IDAS's quadrature error-test failures already in stats
                                * (IDAReInit keeps that counter, IDAQuadReInit zeroes it:
                                * idas.c) */
    /* IDACalcIC's last residual (solve.c res_fn, calc_ic_direct): its second pass
     * starts where its first ended, with the residual there */
    double *ic_key, *ic_F;     /* [2 nu]: (y, y'); [nu]: F */
    double ic_t;
    int ic_rc, ic_memo;        /* ic_memo: 1 in IDACalcIC, 2 with a residual kept */
    double rescue_t;           /* where the corrector last failed at every step size */
    int rescues;               /* restarts tried there */
    long rescue_count;         /* such restarts in the whole run */
    long kinks;                /* kink windows opened (advance(): samples of piecewise-linear inputs) */
    int kink_window;           /* open them (1; VTM_KINK_WINDOW=0: 0) */
    long kink_nst;             /* IDAS's step count at the open kink window's kink (-1: none open) */
    double *brk_t;             /* input breakpoints (solve.c): times, ascending */
    int *brk_kind, nbrk;       /* VTM__BRK_JUMP | VTM__BRK_KINK there */
    int held_left;             /* 1 while IDAS steps onto a held sample at held_left_t: */
    double held_left_t;        /* held inputs read there take the value before it (advance()) */
    double *storm_t;           /* event storms: times of the last root returns (a ring) */
    int *storm_comp;           /* per entry, VTM__STORM_COMPS components whose roots fired */
    int storm_cap, storm_n, storm_head;
    double t_last_fail;

    /* the fixed-step solver's state (fixed.c; NULL: the adaptive solver) */
    struct vtm__fixed *fixed;

    /* forward sensitivities (sens.c; NULL: none) */
    struct vtm__sens *sens;

    /* structural reduction (reduce.c; NULL: none found) */
    struct vtm__reduce *red;
    int *ewriter;              /* [neq] the component that reserved entries in each equation
                                * (-1 none, -2 more than one) */
    int pattern_comp;          /* the component whose pattern is being set */
    int sens_declared;         /* vtm__sens_setup was called (with any number of parameters):
                                * the integrator solves the system sens.c would (solve.c) */

    /* outputs */
    double out_interval;
    int *out_vars, nout;
    vtm_output_fn out_fn;
    void *out_user;
    double next_out;
    long out_count;
    const double *out_times;   /* an explicit output schedule (borrowed, ascending) used */
    int nout_times, out_ti;    /* instead of the interval grid; out_ti: the next one */
};

/* ---- the fixed-step solver (fixed.c) ----------------------------------------
 * Started by vtm__solver_start and stepped by advance() (solve.c) when the
 * model's simulation.solver is fixed; the N_Vectors s->yy, s->yyp, s->yq are
 * shared with solve.c (outputs, energy rows, variable values), s->ida stays NULL. */
vtm_status vtm__fixed_start(vtm_sim *s);
vtm_status vtm__fixed_advance(vtm_sim *s, double t_end, int one_step);
void vtm__fixed_free(vtm_sim *s);
/* With a reduction, the full state solve.c's FY expands from s->yy: 1 where
 * s->red->yv, ypv already hold that of the fixed step's current state (so it
 * is expanded once per step however often outputs and vtm_sim_var_value read
 * it); _done: they now do. Always 0 for the adaptive solver. */
int vtm__fixed_full_current(const vtm_sim *s);
void vtm__fixed_full_done(vtm_sim *s);
/* solve.c's output path, for fixed.c */
int vtm__outputs_on(const vtm_sim *s);
vtm_status vtm__emit_output(vtm_sim *s, double t);
void vtm__step_output(vtm_sim *s);

/* Build a system from a model (all stages up to the pattern). The outputs
 * section is not looked at (vtm__resolve_outputs checks it). */
vtm_status vtm__build(vtm_model *m, vtm_sim **out);
/* Free the built system (not the solver's part: vtm__sim_free in run.c frees
 * both, vtm__solver_free that part alone). */
void vtm__sim_destroy(vtm_sim *s);
void vtm__sim_free(vtm_sim *s);
/* Free the model's kept build (m->built), if any (run.c): first thing in every
 * public function that takes a model it may change, and in vtm__run. */
void vtm__model_unbuild(vtm_model *m);
/* Evaluate the whole residual / Jacobian / accounts at (t, y, yp). The
 * residual returns 1 when a component reported the state invalid. */
int vtm__residual(vtm_sim *s, double t, const double *y, const double *yp, double *F);
int vtm__jacobian(vtm_sim *s, double t, const double *y, const double *yp, double cj,
                  double *J);
int vtm__accounts(vtm_sim *s, double t, const double *y, const double *yp, double *rates);
/* The same with one component's terms only (only = -1: all). */
int vtm__residual_of(vtm_sim *s, int only, double t, const double *y, const double *yp, double *F);
/* The end of an evaluation a caller ran itself (reduce.c's chain pass), as
 * vtm__residual's: -1 a misuse (reported), 1 a state out of a domain or a
 * non-finite term, 0 fine. */
int vtm__eval_finish(vtm_sim *s, vtm_eval *ev);
/* The range checks of inline lookups that end vtm__residual. */
void vtm__eval_ranges(vtm_eval *ev);
/* The Jacobian of the components with which[i] set, with torn their
 * branches' energy and mass terms left out (reduce.c's probes). */
int vtm__jacobian_own(vtm_sim *s, const char *which, int torn, double t, const double *y,
                      const double *yp, double cj, double *J);
int vtm__jacobian_of(vtm_sim *s, int only, double t, const double *y, const double *yp, double cj,
                     double *J);

/* ---- Jacobian check (jaccheck.c) ---------------------------------------------
 * The analytic Jacobian of one component (comp >= 0) or of the whole system
 * (comp = -1) against central finite differences of the same residual terms,
 * entry by entry, dense, for dF/dy and dF/dy'. An entry agrees when
 *   |an - fd| <= rtol (max(|an|, |fd|) + 5e-3 S) + 1e-12,
 * S the largest analytic entry of its equation's row; its relative error is
 * |an - fd| / (max(|an|, |fd|) + 5e-3 S + 1e-12 / rtol), so it agrees when that is
 * at most rtol. Returns the number of entries that disagree (-1: an evaluation
 * failed, the context says why); the worst `nworst` (largest relative error
 * first) go to worst[] and *nchecked counts the entries compared. */
typedef struct vtm__jacbad {
    int comp, eq, unknown, prime; /* prime: dF/dy' */
    double analytic, fd, relerr;
} vtm__jacbad;
int vtm__jaccheck(vtm_sim *s, int comp, double t, const double *y, const double *yp, double rtol,
                  vtm__jacbad *worst, int nworst, long *nchecked);
/* The same for parameter sensitivities: dF/dp, derived variables' explicit
 * d/dp and dy0/dp of every parameter with exact sensitivities, against
 * central differences in the parameter, at the given states (jaccheck.c).
 * Returns the entries that disagree (printed to f), -1 on an error. */
int vtm__senscheck(vtm_model *m, int nstates, const char *const *what, double *const *ys,
                   double *const *yps, double t, double rtol, FILE *f, long *nchecked);
int vtm__roots(vtm_sim *s, double t, const double *y, const double *yp, double *g);
/* Value of variable i at (t, y, yp); gradient optional. */
double vtm__var_value(vtm_sim *s, int i, double t, const double *y, const double *yp,
                      vtm_dual *grad);
/* The same in a sensitivity evaluation (sens > 0: the gradient has entries on
 * the pseudo-unknowns n .. n+sens-1 of the sensitivity parameters). */
double vtm__var_value_sens(vtm_sim *s, int i, int sens_lo, int sens, double t, const double *y,
                           const double *yp, vtm_dual *grad);
/* Every component's init into y (twice, so one may read what another wrote). */
vtm_status vtm__init_values(vtm_sim *s, double *y, double *yp);
/* The same with the unknowns where dir != 0 held at base + h dir after each
 * component (dir NULL: none): what other components' init reads of them (a pi's
 * I(0) from its measured T(0), a lag's y(0) from its input) follows them. */
vtm_status vtm__init_values_held(vtm_sim *s, double *y, double *yp, const double *base,
                                 const double *dir, double h);
/* Find "comp.var" */
int vtm__var_find(const vtm_sim *s, const char *name);
double vtm__stored(vtm_sim *s, int comp, double t, const double *y, const double *yp);
/* Events at a located root (found: IDAGetRootInfo's array; NULL: every
 * component re-checks its mode): returns 1 if a mode changed. */
int vtm__events(vtm_sim *s, double t, const double *y, const double *yp, const int *rootsfound);
/* Evaluate residual, Jacobian and accounts once at (t, y, yp), as a check
 * that every component uses the host table within its bounds and gives
 * finite values (part of building, so `vtm check` reports it). */
vtm_status vtm__trial_eval(vtm_sim *s, double t, const double *y, const double *yp);
/* Set up evaluation. */
void vtm__eval_begin(vtm_sim *s, vtm_eval *ev, vtm__evmode mode, double t, const double *y,
                     const double *yp);

/* ---- Sensitivities (sens.c) ------------------------------------------------
 *
 * Forward sensitivities of the DAE F(t, y, y', p) = 0 to parameters p_k:
 *   s_k = dy/dp_k solves  J_y s_k + J_y' s_k' + dF/dp_k = 0  (IDAS, resS),
 *   s_k(0) = dy0/dp_k, made consistent by IDACalcIC with the states.
 * A parameter is (component index, index into its type->params):
 *   SIGNAL written as a constant: its gradient is an entry on pseudo-unknown
 *     n + k while dF/dp is formed, so every component's jacobian/derive code
 *     (api->grad, jac_add_dual, derived variables) yields dF/dp_k unchanged;
 *     dy0/dp_k by central differences of the components' init (exact for an
 *     init that copies signals);
 *   QUANTITY: through the type's param_sens callback (vtm_plugin.h).
 * At an event the differential sensitivities jump by -(y'+ - y'-) dt_s/dp
 * (the switching time t_s moves with p; sens.c says what is left out). A
 * gradient holds at most VTM_DUAL_MAX entries, unknowns and pseudo-unknowns
 * together: a derived variable that depends on many unknowns and many
 * parameters at once is refused during the run ("depends on more than 32"). */
typedef struct vtm__sens vtm__sens;
/* Declare sensitivity parameters, after vtm__build and before
 * vtm__solver_start (which then integrates them). VTM_EINVAL with a message
 * naming the parameter when one has no exact dF/dp (the caller falls back to
 * finite differences of whole runs); a second call replaces the first. */
vtm_status vtm__sens_setup(vtm_sim *s, int np, const int *comp, const int *param);
/* The same by names "comp.param" (VTM_ENOTFOUND for a name that is none). */
vtm_status vtm__sens_setup_names(vtm_sim *s, int np, const char *const *names);
/* Sensitivities in the error test (on, the default: the step size also keeps
 * them to rtol/atol) or not (off: the states' steps only, about 3x cheaper
 * than on for car_udds with 6 parameters, gradients within ~1e-4 of on).
 * After vtm__sens_setup, before or after the start. */
vtm_status vtm__sens_errcon(vtm_sim *s, int on);
/* d(variable var)/dp_k, k < np, at t within the integrator's last step (from
 * an output callback): unknowns from IDAGetSensDky, derived variables by the
 * chain rule through their gradient plus their explicit dependence on p. */
vtm_status vtm__sens_var(vtm_sim *s, double t, int var, double *dvar_dp);
int vtm__sens_count(const vtm_sim *s);
void vtm__sens_free(vtm_sim *s);
void vtm__sens_solver_free(vtm_sim *s); /* its vectors (vtm__solver_free) */
/* dF/dy, dF/dy' (CSC values, pattern s->colptr/rowind) and dF/dp (dense,
 * [np][neq]) of one component (only >= 0) or all at (t, y, yp), the
 * parameters VTM__SENS_GROUP at a time (a gradient holds at most VTM_DUAL_MAX
 * entries, pseudo-unknowns included). Used by resS and the check. Returns 0,
 * -1 (the context says why). */
#define VTM__SENS_GROUP 8
int vtm__sens_eval(vtm_sim *s, int only, double t, const double *y, const double *yp, double *Jy,
                   double *Jyp, double *dFdp);
/* The derived variable's explicit d/dp (QUANTITY parameters of its owner),
 * added to out (build.c calls it from derived() when ev->sens). */
void vtm__sens_derived(vtm_eval *ev, vtm_comp *c, int var, vtm_dual *out);
/* In vtm__sens_y0's differences along a QUANTITY (init, derive of its owner):
 * out->v += h * (explicit d(var)/dp); nothing otherwise. */
void vtm__sens_init_shift(vtm_eval *ev, vtm_comp *c, int var, vtm_dual *out);
/* Component c's QUANTITY sensitivity parameters' dF/dp (param_sens RESIDUAL). */
void vtm__sens_residual(vtm_eval *ev, vtm_comp *c);
/* dy0/dp_k of every sensitivity parameter into dy0 [np][n]. */
vtm_status vtm__sens_y0(vtm_sim *s, double *dy0);
/* Solver hooks (solve.c): init after IDAInit, re-init after every IDAReInit,
 * read back the consistent values after IDACalcIC. */
int vtm__sens_solver_init(vtm_sim *s);
int vtm__sens_reinit(vtm_sim *s);
int vtm__sens_get_ic(vtm_sim *s);
/* Consistent initial sensitivities at consistent (y, y') (a direct solve). */
int vtm__sens_consistent(vtm_sim *s, double t, const double *y, const double *yp);
int vtm__sens_save(vtm_sim *s, double t); /* yS, ypS at t from the integrator */
void vtm__sens_copy(vtm_sim *s, int to_scratch); /* yS <-> a scratch copy (calc_ic passes) */
/* At a located root before the modes change: the jump conditions of the
 * differential sensitivities, applied at the restart (vtm__sens_consistent);
 * vtm__sens_event_done after it. */
void vtm__sens_event(vtm_sim *s, double t, const double *y, const double *yp, const int *found);
void vtm__sens_event_done(vtm_sim *s);
/* The sensitivity parameters (for the check): kind 1 signal constant, 2 quantity. */
int vtm__sens_param(const vtm_sim *s, int k, int *comp, int *param);

/* ---- Structural reduction (reduce.c) ----------------------------------------
 * Alias elimination of series flows: reduce.c's header says how. The full
 * system (s->n unknowns, s->colptr/rowind) stays what every component and
 * check sees; the integrator works on the reduced one when `active`. */
typedef struct vtm__reduce {
    int n, neq;                /* reduced unknowns and equations */
    int *col;                  /* [s->n] the reduced unknown of each unknown (0 for a torn one) */
    signed char *sign;         /* [s->n] y[k] = sign[k] y_r[col[k]] (0: torn, computed) */
    int *rep;                  /* [n] the unknown each reduced one is (its class's smallest) */
    int *row;                  /* [s->neq] the reduced equation of each, -1: dropped */
    int *eq;                   /* [neq] the equation each reduced one is */
    long nnz, *colptr, *rowind;/* the reduced pattern (CSC) */
    long *pos;                 /* [s->nnz] each full entry's reduced entry, -1: none */
    double *y, *yp, *F, *J;    /* full-size storage for the expanded vectors (callbacks); only
                                * expand() writes y and yp (yp: 0 at torn pressures); F: the
                                * last vtm__reduce_residual's full residual */
    double *yv, *ypv;          /* the integrator's current state expanded (vtm__sim_y); as y,
                                * yp only expand() writes them */
    int ndropped, naliased;    /* equations dropped, unknowns aliased away */
    int active;                /* the integrator works on the reduced system */
    /* torn pressures (stage B): nt pairs, in chain order; reduce.c's header */
    int nt, dmax;              /* torn pairs; entries of each one's dependency list */
    int *t_eq, *t_u;           /* [nt] the momentum (or reference) equation, its pressure */
    double *t_coef, *t_val;    /* [nt] dF/dp (constant), the last value (trial) */
    int *t_of_u;               /* [s->n] torn index of an unknown, -1 */
    int *t_comp;               /* [nt] the component that writes the equation */
    struct vtm__tlaw *t_law;   /* [nt] a law element's pair resolved once (reduce.c), or NULL */
    struct vtm__tlawc *t_cls;  /* [nt_cls] their constants (reduce.c) */
    int *t_mass;               /* [2 nt] their nodes' mass rows a law pair adds to, or -1 */
    int nt_cls;
    double t_reg;              /* the regularisation t_cls's d^2 are at */
    int *others, nothers;      /* the components that own no torn equation, in model order */
    struct vtm__oleaf *o_leaf; /* [nothers] each one's declared leaf term, T -1: none (reduce.c) */
    const double **o_heat;     /* [nothers] where its heat is kept (copied at o_gen) */
    int *o_run;                /* [nothers + 1] the leaves from each on, in a row */
    unsigned o_gen;            /* the sim's const_gen o_leaf's heats are copies at */
    int *acc_t, nacc_t;        /* the pairs whose pressures the accounts read (quadratures) */
    int *dn, *dcol;            /* [nt], [nt*dmax]: the reduced unknowns each depends on */
    double *sv;                /* [nt*dmax] dp/dy_r on them (Jacobian) */
    long nB, *B_e, *B_pos;     /* entries (kept row, torn column): full entry, positions
                                * [nB*dmax] of its fill (-1 past dn) */
    int *B_t;
    long nC, *C_e;             /* entries (torn row, kept column in its list) */
    int *C_k, *C_j;
    signed char *C_g;          /* the column's alias sign */
    long *tt_ptr, *TT_e;       /* [nt+1], entries (torn row k, earlier torn column l) */
    int *TT_l, *TT_map;        /* l, and [nTT*dmax] where l's list sits in k's */
    long *t_diag;              /* [nt] the full entry dF/dp of each pair */
    long nign, *ign_e;         /* entries of torn rows taken as zero (zero at every probe) */
    long ign_nonzero;          /* ... found nonzero in a Jacobian since, or a dF/dp not the
                                * constant (0 for built-ins; test_reduce) */
    /* vtm__reduce_jacobian's loops as flat lists (fold_lists, at its first
     * call): the fold's entries (full entry, reduced entry, alias sign) in its
     * order, the first nfl_set of them each the first into its reduced entry;
     * the reduced entries none sets; the same for C into sv (nt*dmax) */
    int fl_state;              /* 0 not built, 1 built, -1 out of memory (the loops) */
    int *fl_k, *fl_p, *fl_zero;
    double *fl_g;
    long nfl, nfl_set, nfl_zero;
    int *cl_k, *cl_p, *cl_zero;
    double *cl_g;
    long ncl, ncl_set, ncl_zero;
    int *tl_ptr, *tl_dst, *tl_e, *tl_src; /* the substitution's terms sv[dst] += J[e] sv[src],
                                * pair k's from tl_ptr[k]; the fill's Jr[dst] += J[e] sv[src] */
    int *bl_dst, *bl_e, *bl_src;
    long nbl;
    double *Fs;                /* [s->neq] scratch of the chain pass */
    double *key, key_t;        /* [2n] the reduced (y, y') r->y/yp hold the expansion of */
    int key_ok;
    int *xk, *xc, nx, nxpos;   /* expand(): aliases y[xk] = +-y_r[xc], the first nxpos +,
                                * by column within each sign */
    int *xrun, nxrun;          /* [2 nxrun] (first, count): their runs of one column */
    int *reprun, nreprun;      /* [3 nreprun] (first, count, stride): rep's runs of one stride */
    int *eqrun, neqrun;        /* the same of eq (vtm__reduce_residual's Fr) */
    int *zrow, nzrow;          /* the full rows nothing reads nor zeroes (dropped) */
    int *zrange, nzrange;      /* [2 nzrange] (first, count): runs of rows covering the kept
                                * and zrow ones (and torn ones, which are 0 between passes) */
    int fzero;                 /* 0: F holds what the search left: vtm__reduce_residual zeroes
                                * all of it once, then only the kept rows and zrow */
    struct vtm__reduce *alias; /* with torn pairs: the aliases alone (vtm__reduce_for_sens) */
} vtm__reduce;
/* Find the aliases and the torn pressures (end of vtm__build; nothing found:
 * s->red stays NULL). */
vtm_status vtm__reduce_find(vtm_sim *s);
void vtm__reduce_free(vtm_sim *s);
int vtm__reduce_wanted(const vtm_sim *s);
int vtm__reduce_active(const vtm_sim *s);
/* The reduction maps the reduced vector to the full one linearly, by aliases
 * alone, no pressure torn (sens.c's sensitivities may then go through it). */
int vtm__reduce_sens_linear(const vtm_sim *s);
/* Sensitivities: the integrator's reduction becomes the aliases alone. */
void vtm__reduce_for_sens(vtm_sim *s);
void vtm__reduce_compress(const vtm_sim *s, const double *y, double *yr);
/* The full (y, y') of a reduced one: aliases by their sign, torn pressures
 * computed along their chains (0 fine, 1 a state out of a domain, -1 failed). */
int vtm__reduce_full(vtm_sim *s, double t, const double *yr, const double *ypr, double *y,
                     double *yp);
/* The same with only the torn pressures the accounts read computed (the
 * others hold their last values): for vtm__accounts. */
int vtm__reduce_full_acc(vtm_sim *s, double t, const double *yr, const double *ypr, double *y,
                         double *yp);
/* The reduced residual / Jacobian (CSC values on red->colptr/rowind) at the
 * reduced (y, y'): the full ones at the expanded vectors, rows dropped, columns
 * folded, the torn pairs eliminated (Schur complement). */
int vtm__reduce_residual(vtm_sim *s, double t, const double *yr, const double *ypr, double *Fr);
int vtm__reduce_jacobian(vtm_sim *s, double t, const double *yr, const double *ypr, double cj,
                         double *Jr);
/* "reduced: ..." and up to `most` classes (vtm check -v). */
void vtm__reduce_write(vtm_sim *s, FILE *f, int most);

/* ---- Solving (solve.c) ----------------------------------------------------- */

vtm_status vtm__solver_start(vtm_sim *s);
/* Outputs at the n ascending times (borrowed until the run ends) instead of
 * every interval, interpolated like those: the integrator does not stop at
 * them. Times before the current one are skipped. */
vtm_status vtm__sim_set_output_times(vtm_sim *s, const double *times, int n, const int *vars,
                                     int nvars, vtm_output_fn fn, void *user);
/* The integrator's current y and y' (NULL before the start). */
double *vtm__sim_y(vtm_sim *s);
double *vtm__sim_yp(vtm_sim *s);
void vtm__solver_free(vtm_sim *s);
/* Energy rows for the CSV. */
int vtm__energy_rows(vtm_sim *s, const char ***comp, const char ***kind, double **joules);

/* ---- The host table and registry (registry.c, api_host.c) ------------------ */

extern const vtm_api vtm__host_api;
/* A branch's transport (branch_residual) outside a chain pass, in general:
 * any node, medium or value (a non-finite term named). */
void vtm__transport_general(vtm_eval *ev, const vtm_branch *br, double P);
/* Register the built-in types (components/builtin.c). */
int vtm__register_builtins(vtm_registry *reg, const vtm_api *api, size_t api_size);
const vtm_type *vtm__find_type(const vtm_ctx *ctx, const char *name);
/* "resistance" for a built-in, "ram_air from plugin /p/ram_air.so" for a plugin's type. */
const char *vtm__type_origin(const vtm_ctx *ctx, const vtm_type *t);
/* The plugin file (in the folders a plugin name is searched in, model_dir
 * first when not NULL) that registers a type `name`, or NULL; the caller
 * frees it. NAME.so is tried in each folder first, then every *.so of each
 * folder but the model's, each loaded into a scratch context. */
char *vtm__plugin_with_type(const char *name, const char *model_dir);
vtm_status vtm__plugin_load(vtm_ctx *ctx, const char *name, const char *model_dir,
                            const vtm__mark *mark);

/* ---- Output (output.c) ---------------------------------------------------- */

/* Refuse, before solving, traces that would write more than max_rows rows. */
vtm_status vtm__check_rows(vtm_model *m);
/* Check the model's trace variables and units against a built system. */
vtm_status vtm__resolve_outputs(vtm_sim *s);
/* The traces and energy files of one run (vtm_model_run): open them (columns,
 * refusals, header) before solving; vtm__traces_row is the output callback
 * (user: the traces) for the columns' variables; vtm__traces_end_run after
 * the solver returned st (the row at an off-grid stop, write errors,
 * progress); vtm__traces_close at the end, whatever happened (NULL ok): the
 * energy file, closing; returns the run's status. */
typedef struct vtm__traces vtm__traces;
vtm_status vtm__traces_open(vtm_model *m, vtm_sim *s, const char *out, const char *energy,
                            int progress, double wall0, vtm__traces **tr);
const int *vtm__traces_vars(const vtm__traces *tr, int *n);
int vtm__traces_row(void *tr, double t, const double *v, int n);
vtm_status vtm__traces_end_run(vtm__traces *tr, vtm_status st);
vtm_status vtm__traces_close(vtm__traces *tr, vtm_status st);
/* The energy residual and the largest heat or work term so far (summary). */
void vtm__balance_numbers(vtm_sim *s, double *res, double *big);
/* The model's fuel entries (vtm_model_fuel) from a run's accounts; free them. */
vtm_status vtm__fuel_take(vtm_model *m, vtm_sim *s);
void vtm__fuel_clear(vtm_model *m);

/* Open `path` for writing (truncated) like vtm_model_run's outputs: refused
 * (VTM_EMODEL) when it is one of the model's input files, a plugin, or one of
 * the nextra other inputs (compared by identity). `what` names it in
 * messages ("comparison CSV"), `option` the command-line option. */
vtm_status vtm__open_output_file(vtm_model *m, const char *path, const char *what,
                                 const char *option, const char *const *extra, int nextra,
                                 FILE **f);

/* The same refusal without opening anything (0 when path does not exist). */
vtm_status vtm__refuse_input(vtm_model *m, const char *path, const char *what,
                             const char *option, const char *const *extra, int nextra);

/* Was vtm_interrupt() called (since the last clear)? clear: reset it (run.c). For loops of
 * runs (calibrate) that check between runs. */
int vtm__interrupt_requested(int clear);

/* Flush denormals during solving (x86: MXCSR FTZ|DAZ). Returns old state. */
unsigned vtm__fpu_enter(void);
void vtm__fpu_leave(unsigned old);

#endif /* VTM_INTERNAL_H */
