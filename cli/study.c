/*
 * study.c -- the command line and session every study command (compare, calibrate,
 * diagnose) shares; see study.h. Messages: "vtm: --X needs a value", "vtm: too many --X",
 * "vtm: --X is not an option of vtm COMMAND" (each followed by the usage text where the
 * commands always printed it), "vtm: COMMAND needs a model and at least one experiment",
 * "vtm: --format takes json or text, not X", "vtm: --set takes NAME=VALUE ..." (exit 1);
 * a library error as its message (exit vtm_cli_exit_of).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "study.h"

int vtm_cli_exit_of(vtm_status st)
{
    switch (st) {
    case VTM_OK: return 0;
    case VTM_ESOLVER: case VTM_EINTERRUPTED: return 3;
    case VTM_ENOMEM: case VTM_EINTERNAL: return 4;
    default: return 2;
    }
}

void vtm_cli_jnum_digits(FILE *f, double v, int digits)
{
    if (isfinite(v))
        fprintf(f, "%.*g", digits, v);
    else
        fputs("null", f);
}

void vtm_cli_jnum(FILE *f, double v) { vtm_cli_jnum_digits(f, v, 17); }

void vtm_cli_jstr(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)(s ? s : ""); *p; p++) {
        if (*p == '"' || *p == '\\')
            fprintf(f, "\\%c", *p);
        else if (*p < 0x20)
            fprintf(f, "\\u%04x", *p);
        else
            fputc(*p, f);
    }
    fputc('"', f);
}

static const vtm_cli_option *find_option(const vtm_cli_option *opts, int n, const char *a)
{
    for (int k = 0; k < n; k++)
        if (!strcmp(a, opts[k].name) || (opts[k].alias && !strcmp(a, opts[k].alias)))
            return &opts[k];
    return NULL;
}

int vtm_cli_study_args(vtm_cli_study *s, const char *command, const char *help, int argc,
                       char **argv, const vtm_cli_option *opts, int nopts, int *rc)
{
    memset(s, 0, sizeof *s);
    s->command = command;
    s->help = help;
    const vtm_cli_option shared[] = {
        {"--data", NULL, 1, 0, &s->data, NULL},
        {"--format", NULL, 1, 0, &s->format, NULL},
        {"--set", NULL, 1, VTM_CLI_MAX_SETS, s->sets, &s->nsets},
        {"--plugin", NULL, 1, VTM_CLI_MAX_PLUGINS, s->plugins, &s->nplugins},
    };
    *rc = 1;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            printf("%s", help);
            *rc = 0;
            return 1;
        }
        const vtm_cli_option *o = find_option(shared, (int)(sizeof shared / sizeof *shared), a);
        if (!o)
            o = find_option(opts, nopts, a);
        if (o && !o->takes_value) {
            *o->value = o->name;
        } else if (o) {
            if (!v) {
                fprintf(stderr, "vtm: %s needs a value\n%s", a, help);
                return 1;
            }
            i++;
            if (o->max && *o->count >= o->max) {
                fprintf(stderr, "vtm: too many %s\n", a);
                return 1;
            }
            if (o->max)
                o->value[(*o->count)++] = v;
            else
                *o->value = v;
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "vtm: %s is not an option of vtm %s\n%s", a, command, help);
            return 1;
        } else if (s->nfiles >= VTM_CLI_MAX_FILES) {
            fprintf(stderr, "vtm: too many experiments (at most %d)\n", VTM_CLI_MAX_FILES - 1);
            return 1;
        } else {
            s->files[s->nfiles++] = a;
        }
    }
    if (s->nfiles < 2) {
        fprintf(stderr, "vtm: %s needs a model and at least one experiment\n%s", command, help);
        return 1;
    }
    if (s->format && strcmp(s->format, "json") && strcmp(s->format, "text")) {
        fprintf(stderr, "vtm: --format takes json or text, not %s\n", s->format);
        return 1;
    }
    s->json = s->format && !strcmp(s->format, "json");
    *rc = 0;
    return 0;
}

int vtm_cli_study_fail(vtm_cli_study *s, vtm_status st)
{
    const char *msg = s->ctx ? vtm_errmsg(s->ctx) : NULL;
    if (!msg || !*msg)
        fprintf(stderr, "vtm: %s\n", vtm_status_message(st));
    else
        fprintf(stderr, "%s%s\n",
                strstr(msg, ": error: ") || !strncmp(msg, "vtm: ", 5) ? "" : "vtm: ", msg);
    return vtm_cli_exit_of(st);
}

/* The --set values, NAME=VALUE each, then the model checked once: 0 or an exit status. */
static int apply_sets(vtm_cli_study *s)
{
    for (int i = 0; i < s->nsets; i++) {
        const char *set = s->sets[i], *eq = strchr(set, '=');
        char name[256];
        if (!eq || (size_t)(eq - set) >= sizeof name) {
            fprintf(stderr, "vtm: --set takes NAME=VALUE (COMP.PARAM=VALUE), not %s\n", set);
            return 1;
        }
        memcpy(name, set, (size_t)(eq - set));
        name[eq - set] = 0;
        vtm_status st = vtm_model_set_param_text(s->model, name, eq + 1);
        if (st) {
            fprintf(stderr, "vtm: --set %s: %s\n", set, vtm_errmsg(s->ctx));
            return vtm_cli_exit_of(st);
        }
    }
    vtm_status st = s->nsets ? vtm_model_check(s->model) : VTM_OK;
    return st ? vtm_cli_study_fail(s, st) : 0;
}

int vtm_cli_study_open(vtm_cli_study *s, const char *const *extra, int nextra)
{
    if (!(s->ctx = vtm_ctx_new())) {
        fprintf(stderr, "vtm: out of memory\n");
        return 4;
    }
    s->nexp = s->nfiles - 1;
    s->nextra = nextra;
    int n = s->nexp + nextra;
    s->exps = calloc((size_t)n, sizeof *s->exps);
    s->inputs = calloc((size_t)(2 * n), sizeof *s->inputs);
    vtm_status st = s->exps && s->inputs ? VTM_OK : VTM_ENOMEM;
    for (int i = 0; !st && i < s->nplugins; i++)
        st = vtm_plugin_load(s->ctx, s->plugins[i]);
    if (!st)
        st = vtm_model_load_file(s->ctx, s->files[0], &s->model);
    if (st)
        return vtm_cli_study_fail(s, st);
    int rc = apply_sets(s);
    if (rc)
        return rc;
    for (int i = 0; !st && i < n; i++) {
        const char *file = i < s->nexp ? s->files[i + 1] : extra[i - s->nexp];
        st = vtm_experiment_load_file(s->ctx, file, i < s->nexp ? s->data : NULL, &s->exps[i]);
        if (!st) {
            s->inputs[s->ninputs++] = file;
            s->inputs[s->ninputs++] = vtm_experiment_data_file(s->exps[i]);
        }
    }
    return st ? vtm_cli_study_fail(s, st) : 0;
}

int vtm_cli_study_output_check(vtm_cli_study *s, const char *path, const char *option)
{
    vtm_status st = vtm_output_check(s->model, path, option, s->inputs, s->ninputs);
    return st ? vtm_cli_study_fail(s, st) : 0;
}

void vtm_cli_study_close(vtm_cli_study *s)
{
    for (int i = 0; s->exps && i < s->nexp + s->nextra; i++)
        vtm_experiment_free(s->exps[i]);
    free(s->exps);
    free(s->inputs);
    vtm_model_free(s->model);
    vtm_ctx_free(s->ctx);
    s->exps = NULL;
    s->inputs = NULL;
    s->model = NULL;
    s->ctx = NULL;
}
