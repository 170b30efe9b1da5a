/*
 * study.h -- what the CLI's study commands (compare, calibrate, diagnose) share: the
 * command line (MODEL EXPERIMENT..., --data, --format json|text, --set NAME=VALUE,
 * --plugin P, and each command's own options from a table), the session (context,
 * plugins, model with the --set values, experiments, the inputs an output must not
 * overwrite), the exit status of a library status and the JSON writers. One place, so
 * that every command validates and reports the same way. (The library's own study layer
 * is libvtm/src/study.h; this is only the command line's front.)
 */
#ifndef VTM_CLI_STUDY_H
#define VTM_CLI_STUDY_H

#include <stdio.h>

#include "vtm/vtm.h"

/* The commands, each in its own file of cli/, and their usage texts. */
int vtm_cli_compare(int argc, char **argv);
int vtm_cli_calibrate(int argc, char **argv);
int vtm_cli_diagnose(int argc, char **argv);
extern const char vtm_cli_compare_help[];
extern const char vtm_cli_calibrate_help[];
extern const char vtm_cli_diagnose_help[];

/* The exit status of a library status: 0 ok; 2 model, experiment or value error;
 * 3 the solver failed or was interrupted; 4 out of memory or internal. */
int vtm_cli_exit_of(vtm_status st);

/* JSON: a number with `digits` significant digits (17: the double exactly), NaN and
 * infinities as null (JSON has none); a string, quoted and escaped (NULL: ""). */
void vtm_cli_jnum_digits(FILE *f, double v, int digits);
void vtm_cli_jnum(FILE *f, double v); /* 17 digits */
void vtm_cli_jstr(FILE *f, const char *s);

enum { VTM_CLI_MAX_FILES = 256, VTM_CLI_MAX_SETS = 256, VTM_CLI_MAX_PLUGINS = 64 };

/* One of a command's own options. A flag (takes_value 0) sets *value to its name. An
 * option taking a value keeps the last one given (max 0), or each one into value[] up to
 * max of them ("vtm: too many --param"), counted in *count. */
typedef struct vtm_cli_option {
    const char *name, *alias; /* "--quiet", "-q" (alias or NULL) */
    int takes_value;
    int max;
    const char **value; /* the value, or [max] values */
    int *count;         /* repeatable: how many were given */
} vtm_cli_option;

/* A study command's command line and session. */
typedef struct vtm_cli_study {
    const char *command, *help; /* "compare", its usage text */
    /* the command line */
    const char *files[VTM_CLI_MAX_FILES]; /* MODEL EXPERIMENT... */
    int nfiles;
    const char *data, *format; /* --data CSV, --format json|text */
    const char *sets[VTM_CLI_MAX_SETS];
    int nsets;
    const char *plugins[VTM_CLI_MAX_PLUGINS];
    int nplugins;
    int json; /* --format json */
    /* the session (vtm_cli_study_open) */
    vtm_ctx *ctx;
    vtm_model *model;
    vtm_experiment **exps; /* files[1..] (with --data), then the extra ones (without) */
    int nexp, nextra;
    const char **inputs; /* each experiment's file and data file: no output may overwrite them */
    int ninputs;
} vtm_cli_study;

/* Read argv[2..] of `vtm COMMAND`: the shared options, the command's own (opts[nopts]) and
 * the files (MODEL and at least one EXPERIMENT), then check --format. Returns 1 when the
 * command is done (--help printed, or a usage error reported) with its exit status in *rc;
 * else 0. */
int vtm_cli_study_args(vtm_cli_study *s, const char *command, const char *help, int argc,
                       char **argv, const vtm_cli_option *opts, int nopts, int *rc);

/* Open the session: context, plugins, the model, the --set values (then the model is
 * checked), the experiments files[1..] with --data and the nextra files of extra[] with
 * their own data, and the list of inputs. 0, or the exit status after the error was
 * reported. vtm_cli_study_close frees what it opened (also after a failure). */
int vtm_cli_study_open(vtm_cli_study *s, const char *const *extra, int nextra);
void vtm_cli_study_close(vtm_cli_study *s);

/* An output named by `option` that would overwrite an input is refused before the work:
 * 0, or the exit status after the error was reported. */
int vtm_cli_study_output_check(vtm_cli_study *s, const char *path, const char *option);

/* Report the session's library error (st != VTM_OK) on stderr, "vtm: " before a message
 * without a FILE:LINE:COLUMN mark, and return its exit status. */
int vtm_cli_study_fail(vtm_cli_study *s, vtm_status st);

#endif
