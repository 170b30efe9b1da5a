/*
 * vtm -- the command-line front of libvtm.
 *
 *   vtm run FILE [--out F] [--energy F] [--plugin P]... [--set C.P=VALUE]... [--quiet]
 *   vtm check FILE [--plugin P]... [--jacobian[=RTOL]]
 *   vtm types [--markdown] [TYPE...] [--plugin P]...
 *
 * Exit status: 0 success; 2 the model cannot be built (FILE:LINE:COLUMN:
 * error: ... on stderr); 3 the solver failed or the run was interrupted
 * (the message names the time and the component; rows already computed are
 * kept and the energy file is marked partial); 1 bad command line; 6 `vtm
 * check --jacobian` found analytic Jacobian entries that disagree with
 * finite differences.
 */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "vtm/vtm.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: vtm run FILE [--out F] [--energy F] [--plugin P]... [--set COMP.PARAM=VALUE]... "
            "[--quiet]\n"
            "       vtm check FILE [--plugin P]... [--jacobian[=RTOL]]\n"
            "       vtm types [--markdown] [TYPE...] [--plugin P]...\n"
            "       vtm --version\n"
            "Values given with --set are SI numbers or quantities with a unit (\"250 rpm\").\n");
}

static int exit_code(vtm_status st)
{
    switch (st) {
    case VTM_OK: return 0;
    case VTM_ESOLVER: case VTM_EINTERRUPTED: return 3;
    case VTM_ENOMEM: case VTM_EINTERNAL: return 4;
    default: return 2;
    }
}

static void on_sigint(int sig)
{
    (void)sig;
    vtm_interrupt();
}

typedef struct options {
    const char *file, *out, *energy;
    const char *plugins[64];
    int nplugins;
    const char *sets[256];
    int nsets;
    int quiet, markdown;
    const char *types[64];
    int ntypes;
    const char *jacobian; /* --jacobian[=RTOL]: "" or the tolerance */
} options;

static int parse_args(int argc, char **argv, int first, options *o, int want_file)
{
    for (int i = first; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--out") || !strcmp(a, "--energy") || !strcmp(a, "--plugin") ||
            !strcmp(a, "--set")) {
            if (!v) {
                fprintf(stderr, "vtm: %s needs a value\n", a);
                return -1;
            }
            i++;
            if (!strcmp(a, "--out"))
                o->out = v;
            else if (!strcmp(a, "--energy"))
                o->energy = v;
            else if (!strcmp(a, "--plugin") && o->nplugins < 64)
                o->plugins[o->nplugins++] = v;
            else if (!strcmp(a, "--set") && o->nsets < 256)
                o->sets[o->nsets++] = v;
        } else if (!strcmp(a, "--quiet") || !strcmp(a, "-q")) {
            o->quiet = 1;
        } else if (!strcmp(a, "--markdown")) {
            o->markdown = 1;
        } else if (!strncmp(a, "--jacobian", 10) && (!a[10] || a[10] == '=')) {
            o->jacobian = a[10] ? a + 11 : "";
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "vtm: unknown option %s\n", a);
            return -1;
        } else if (want_file && !o->file) {
            o->file = a;
        } else if (!want_file && o->ntypes < 64) {
            o->types[o->ntypes++] = a;
        } else {
            fprintf(stderr, "vtm: unexpected argument %s\n", a);
            return -1;
        }
    }
    if (want_file && !o->file) {
        fprintf(stderr, "vtm: no model file given\n");
        return -1;
    }
    return 0;
}

static int load_plugins(vtm_ctx *ctx, const options *o)
{
    for (int i = 0; i < o->nplugins; i++)
        if (vtm_plugin_load(ctx, o->plugins[i]) != VTM_OK) {
            fprintf(stderr, "%s\n", vtm_errmsg(ctx));
            return 2;
        }
    return 0;
}

static int load_model(vtm_ctx *ctx, const options *o, vtm_model **m)
{
    vtm_status st = vtm_model_load_file(ctx, o->file, m);
    if (st) {
        fprintf(stderr, "%s\n", vtm_errmsg(ctx));
        return exit_code(st);
    }
    for (int i = 0; i < o->nsets; i++) {
        char name[256];
        const char *eq = strchr(o->sets[i], '=');
        if (!eq || (size_t)(eq - o->sets[i]) >= sizeof name) {
            fprintf(stderr, "vtm: --set takes COMP.PARAM=VALUE, not %s\n", o->sets[i]);
            return 1;
        }
        memcpy(name, o->sets[i], (size_t)(eq - o->sets[i]));
        name[eq - o->sets[i]] = 0;
        if (vtm_model_set_param_text(*m, name, eq + 1) != VTM_OK) {
            fprintf(stderr, "vtm: --set %s: %s\n", o->sets[i], vtm_errmsg(ctx));
            return 2;
        }
    }
    return 0;
}

static int cmd_run(vtm_ctx *ctx, const options *o)
{
    vtm_model *m = NULL;
    int rc = load_plugins(ctx, o);
    if (!rc)
        rc = load_model(ctx, o, &m);
    if (rc) {
        vtm_model_free(m);
        return rc;
    }
    signal(SIGINT, on_sigint);
    vtm_stats stats = {0};
    double wall = 0, res = NAN, big = 0;
    int progress = !o->quiet && isatty(STDERR_FILENO);
    vtm_status st = vtm_model_run(m, o->out, o->energy, progress, &stats, &wall, &res, &big);
    signal(SIGINT, SIG_DFL);
    if (st)
        fprintf(stderr, "%s\n", vtm_errmsg(ctx));
    double span = vtm_model_stop(m) - vtm_model_start(m);
    if (st == VTM_OK || st == VTM_ESOLVER || st == VTM_EINTERRUPTED)
        fprintf(stderr,
                "vtm: %.6g s simulated in %.3g s (%.4gx real time), %ld steps, %ld Jacobians, "
                "%ld residuals, %ld events, energy residual %.3g J of %.4g J%s\n",
                span, wall, wall > 0 ? span / wall : INFINITY, stats.steps, stats.jacobians,
                stats.residuals, stats.events, res, big, st ? " (partial)" : "");
    vtm_model_free(m);
    return exit_code(st);
}

/* vtm check --jacobian[=RTOL]: every component's analytic Jacobian against
 * finite differences (vtm_model_check_jacobian); exit 6 when entries disagree. */
#define VTM_JACOBIAN_RTOL 1e-4
static int check_jacobian(vtm_ctx *ctx, vtm_model *m, const char *arg)
{
    char *end = NULL;
    double rtol = *arg ? strtod(arg, &end) : VTM_JACOBIAN_RTOL;
    if (*arg && (*end || !(rtol > 0) || !(rtol < 1))) {
        fprintf(stderr, "vtm: --jacobian=RTOL takes a tolerance between 0 and 1, not %s\n", arg);
        return 1;
    }
    int bad = 0;
    vtm_status st = vtm_model_check_jacobian(m, rtol, stdout, &bad);
    if (st) {
        fprintf(stderr, "%s\n", vtm_errmsg(ctx));
        return exit_code(st);
    }
    return bad ? 6 : 0;
}

static int cmd_check(vtm_ctx *ctx, const options *o)
{
    vtm_model *m = NULL;
    int rc = load_plugins(ctx, o);
    if (!rc)
        rc = load_model(ctx, o, &m);
    if (!rc && o->jacobian)
        rc = check_jacobian(ctx, m, o->jacobian);
    if (!rc)
        printf("%s: ok\n", o->file);
    vtm_model_free(m);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return 1;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--version") || !strcmp(cmd, "version")) {
        printf("vtm %s\n", vtm_version());
        return 0;
    }
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
        usage(stdout);
        return 0;
    }
    options o = {0};
    int is_types = !strcmp(cmd, "types");
    if (strcmp(cmd, "run") && strcmp(cmd, "check") && !is_types) {
        fprintf(stderr, "vtm: unknown command '%s'\n", cmd);
        usage(stderr);
        return 1;
    }
    if (parse_args(argc, argv, 2, &o, !is_types) != 0) {
        usage(stderr);
        return 1;
    }
    vtm_ctx *ctx = vtm_ctx_new();
    if (!ctx) {
        fprintf(stderr, "vtm: out of memory\n");
        return 4;
    }
    int rc;
    if (!strcmp(cmd, "run"))
        rc = cmd_run(ctx, &o);
    else if (!strcmp(cmd, "check"))
        rc = cmd_check(ctx, &o);
    else {
        rc = load_plugins(ctx, &o);
        if (!rc)
            rc = exit_code(vtm_types_write(ctx, stdout, o.markdown, o.types, o.ntypes));
        if (rc)
            fprintf(stderr, "%s\n", vtm_errmsg(ctx));
    }
    vtm_ctx_free(ctx);
    return rc;
}
