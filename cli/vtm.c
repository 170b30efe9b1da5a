/*
 * vtm -- the command-line front of libvtm.
 *
 *   vtm run FILE [--out F] [--energy F] [--plugin P]... [--set C.P=VALUE]...
 *           [--max-rows N] [--quiet] [--timing]
 *   vtm check FILE [--plugin P]... [--set C.P=VALUE]... [--jacobian[=RTOL]]
 *   vtm types [--markdown] [TYPE...] [--plugin P]...
 *   vtm compare MODEL EXPERIMENT... [--data CSV] [--format json|text] [--out F.csv]
 *               [--plot F.svg|F.png] [--set NAME=VALUE]... [--plugin P]...   (cli/compare.c)
 *   vtm calibrate MODEL EXPERIMENT... --param COMP.PARAM[=LO..HI]... ...    (cli/calibrate.c)
 *   vtm diagnose MODEL EXPERIMENT... [--apply OUT.yaml] [--set NAME=VALUE]... (cli/diagnose.c)
 *     (the study commands' shared options and session: cli/study.c)
 *   vtm help [COMMAND]
 *
 * Exit status: 0 success; 1 bad command line; 2 the model cannot be built
 * (FILE:LINE:COLUMN: error: ... on stderr) or an option's value is wrong
 * (vtm: --set X=Y: ...), or an output would overwrite an input; 3 the solver
 * failed or the run was interrupted (SIGINT, SIGTERM, SIGHUP; the message
 * names the time and the component; rows already computed are kept and the
 * energy file is marked partial); 4 out of memory or internal error; 5 an
 * output could not be written (disk full, file size limit), reported when
 * it happens; 6 `vtm check --jacobian` found analytic Jacobian entries that
 * disagree with finite differences.
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "study.h"
#include "vtm/vtm.h"

static const char run_help[] =
    "usage: vtm run FILE [--out F] [--energy F] [--plugin P]... [--set NAME=VALUE]...\n"
    "               [--max-rows N] [--quiet] [--timing]\n"
    "  Solve the model and write the traces and energy CSVs of its outputs section.\n"
    "  --out F, --energy F  write the traces / energy balance to F instead; an output\n"
    "                       that is an input of the run, or one file for both, is refused\n"
    "  --plugin P           load a plugin (a path, or a name searched as for plugins:)\n"
    "  --set NAME=VALUE     a parameter (COMP.PARAM) or setting (simulation.start, stop,\n"
    "                       rtol, atol, max_step, step, newton) for this run; VALUE is an SI number or a\n"
    "                       quantity with a unit (\"250 rpm\", \"85 degC\", \"10 min\");\n"
    "                       simulation.method=euler|bdf2 (the fixed-step method)\n"
    "  --max-rows N         allow traces of up to N rows (default 10000000)\n"
    "  --quiet, -q          no progress and no summary line; errors and warnings are printed\n"
    "  --timing             the build's wall time (made when loading checks the model,\n"
    "                       outside the summary's) and the run's: outputs opened,\n"
    "                       consistent start, solve; the fixed-step solver's wall time\n"
    "                       per step: histogram, mean, worst step, the components whose\n"
    "                       equations cost most\n";
static const char check_help[] =
    "usage: vtm check FILE [--plugin P]... [--set NAME=VALUE]... [--max-rows N]\n"
    "                 [--jacobian[=RTOL]] [--verbose|-v]\n"
    "  Read and build the model (with the --set values), without solving.\n"
    "  --verbose, -v        say what the structural reduction did (series flows aliased)\n"
    "  --jacobian[=RTOL]    compare every component's analytic Jacobian with finite\n"
    "                       differences (default RTOL 1e-4); exit 6 when entries disagree\n";
static const char types_help[] =
    "usage: vtm types [--markdown] [TYPE...] [--plugin P]...\n"
    "  Describe component types: parameters, units, defaults, variables, equations.\n";
static const char status_help[] =
    "exit status: 0 ok; 1 bad command line; 2 the model or an option's value is wrong\n"
    "  (FILE:LINE:COLUMN: error: ...), or an output would overwrite an input; 3 the solver\n"
    "  failed or the run was interrupted (rows kept, energy file marked # partial); 4 out of\n"
    "  memory; 5 an output could not be written (disk full, file size limit); 6 vtm check\n"
    "  --jacobian found analytic Jacobian entries that disagree with finite differences.\n";

/* The study commands, each in its own file of cli/, are declared in study.h. */

static void usage(FILE *f)
{
    fprintf(f, "%s%s%s%s%s%s       vtm help [COMMAND], vtm --version\n%s", run_help, check_help,
            types_help, vtm_cli_compare_help, vtm_cli_calibrate_help, vtm_cli_diagnose_help,
            status_help);
}

/* `vtm help [COMMAND]`, `vtm COMMAND --help`: 0, or 1 for an unknown command. */
static int help(const char *cmd)
{
    if (!cmd)
        usage(stdout);
    else if (!strcmp(cmd, "run"))
        printf("%s%s", run_help, status_help);
    else if (!strcmp(cmd, "check"))
        printf("%s%s", check_help, status_help);
    else if (!strcmp(cmd, "types"))
        printf("%s", types_help);
    else if (!strcmp(cmd, "compare"))
        printf("%s%s", vtm_cli_compare_help, status_help);
    else if (!strcmp(cmd, "calibrate"))
        printf("%s%s", vtm_cli_calibrate_help, status_help);
    else if (!strcmp(cmd, "diagnose"))
        printf("%s%s", vtm_cli_diagnose_help, status_help);
    else {
        fprintf(stderr, "vtm: no command '%s' (run, check, types, compare, calibrate, diagnose)\n", cmd);
        return 1;
    }
    return 0;
}

/* Signals: while loading nothing has been written, so SIGINT, SIGTERM and
 * SIGHUP end the process at once; during a run they stop it like a failure
 * (whole rows, energy marked partial, exit 3). */
static volatile sig_atomic_t loading = 1;

static void on_signal(int sig)
{
    (void)sig;
    if (loading) {
        static const char msg[] = "vtm: interrupted while loading the model\n";
        ssize_t r = write(STDERR_FILENO, msg, sizeof msg - 1);
        (void)r;
        _exit(3);
    }
    vtm_interrupt();
}

static void catch_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
    /* a parent may have blocked them: they must reach us (a pending one now) */
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    sigprocmask(SIG_UNBLOCK, &set, NULL);
    /* a broken stderr pipe must not cost the exit status; a file over the
     * size limit fails its write (EFBIG) and is reported instead of killing */
    signal(SIGPIPE, SIG_IGN);
    signal(SIGXFSZ, SIG_IGN);
}

typedef struct options {
    const char *file, *out, *energy;
    const char *plugins[64];
    int nplugins;
    const char *sets[256];
    int nsets;
    const char *max_rows;
    int quiet, markdown, help, timing, verbose;
    const char *types[64];
    int ntypes;
    const char *jacobian; /* --jacobian[=RTOL]: "" or the tolerance */
} options;

/* Does command `cmd` take option `a` ("--jacobian=1e-5" counts as --jacobian)?
 * The lists match the usage texts above. */
static int takes_option(const char *cmd, const char *a)
{
    static const struct {
        const char *cmd, *options;
    } table[] = {
        {"run", " --out --energy --plugin --set --max-rows --quiet -q --timing "},
        {"check", " --plugin --set --max-rows --jacobian --verbose -v "},
        {"types", " --plugin --markdown "},
    };
    char name[32];
    size_t n = strcspn(a, "=");
    if (n + 3 > sizeof name)
        return 0;
    snprintf(name, sizeof name, " %.*s ", (int)n, a);
    for (size_t i = 0; i < sizeof table / sizeof *table; i++)
        if (!strcmp(table[i].cmd, cmd))
            return strstr(table[i].options, name) != NULL;
    return 0;
}

static int parse_args(int argc, char **argv, int first, options *o, int want_file)
{
    const char *cmd = argv[1];
    for (int i = first; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            o->help = 1;
            return 0;
        }
        if (a[0] == '-' && a[1] && !takes_option(cmd, a)) {
            int known = takes_option("run", a) || takes_option("check", a) ||
                        takes_option("types", a);
            if (known)
                fprintf(stderr, "vtm: %s is not an option of vtm %s\n", a, cmd);
            else
                fprintf(stderr, "vtm: unknown option %s\n", a);
            return -1;
        }
        if ((!strcmp(a, "--plugin") && o->nplugins >= 64) || (!strcmp(a, "--set") && o->nsets >= 256) ||
            (a[0] != '-' && !want_file && o->ntypes >= 64)) {
            fprintf(stderr, "vtm: too many %s (at most %d)\n",
                    a[0] != '-' ? "type names" : a, !strcmp(a, "--set") ? 256 : 64);
            return -1;
        }
        if (!strcmp(a, "--out") || !strcmp(a, "--energy") || !strcmp(a, "--plugin") ||
            !strcmp(a, "--set") || !strcmp(a, "--max-rows")) {
            if (!v) {
                fprintf(stderr, "vtm: %s needs a value\n", a);
                return -1;
            }
            i++;
            if (!strcmp(a, "--out"))
                o->out = v;
            else if (!strcmp(a, "--energy"))
                o->energy = v;
            else if (!strcmp(a, "--plugin"))
                o->plugins[o->nplugins++] = v;
            else if (!strcmp(a, "--set"))
                o->sets[o->nsets++] = v;
            else if (!strcmp(a, "--max-rows"))
                o->max_rows = v;
        } else if (!strcmp(a, "--quiet") || !strcmp(a, "-q")) {
            o->quiet = 1;
        } else if (!strcmp(a, "--timing")) {
            o->timing = 1;
        } else if (!strcmp(a, "--verbose") || !strcmp(a, "-v")) {
            o->verbose = 1;
        } else if (!strcmp(a, "--markdown")) {
            o->markdown = 1;
        } else if (!strncmp(a, "--jacobian", 10) && (!a[10] || a[10] == '=')) {
            o->jacobian = a[10] ? a + 11 : "";
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "vtm: unknown option %s\n", a);
            return -1;
        } else if (want_file && !o->file) {
            o->file = a;
        } else if (!want_file) {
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

/* An error found with a --set value in place: "vtm: --set X=Y: why" without
 * the file mark, which points at the value the option replaced. */
static void set_error(vtm_ctx *ctx, const char *opt, const char *arg)
{
    const char *msg = vtm_errmsg(ctx), *file, *e;
    int line, col;
    vtm_errpos(ctx, &file, &line, &col);
    if (file && (e = strstr(msg, ": error: ")))
        msg = e + 9;
    fprintf(stderr, "vtm: %s %s: %s\n", opt, arg, msg);
}

/* A bare number for a temperature is kelvin: say so when it looks like degC. */
static void warn_bare_temperature(vtm_model *m, const char *set, const char *name,
                                  const char *value)
{
    const char *unit = vtm_model_param_unit(m, name);
    char *end;
    double v = strtod(value, &end);
    while (*end == ' ' || *end == '\t')
        end++;
    if (unit && !strcmp(unit, "K") && end != value && !*end && v < 150)
        fprintf(stderr,
                "vtm: warning: --set %s: a bare number is SI, so this is %g K (%g degC); "
                "write \"%g degC\" if you meant degrees Celsius\n",
                set, v, v - 273.15, v);
}

/* "COMP.PARAM=VALUE": the name into name[256], and the value, or NULL. */
static const char *split_set(const char *set, char *name)
{
    const char *eq = strchr(set, '=');
    if (!eq || (size_t)(eq - set) >= 256)
        return NULL;
    memcpy(name, set, (size_t)(eq - set));
    name[eq - set] = 0;
    return eq + 1;
}

/* Apply --max-rows and then the --set options to a loaded model: 0 or an exit
 * status. With check_each, the model is built after each --set, so that the
 * first value that makes it unbuildable is named with its option, and each
 * value that passes is checked for a bare temperature. */
static int apply_options(vtm_ctx *ctx, const options *o, vtm_model *m, int check_each)
{
    vtm_status st;
    if (o->max_rows) {
        char *end;
        errno = 0;
        double n = strtod(o->max_rows, &end);
        if (end == o->max_rows || *end || errno) {
            fprintf(stderr, "vtm: --max-rows takes a number of rows, not %s\n", o->max_rows);
            return 1;
        }
        if ((st = vtm_model_set_param(m, "outputs.traces.max_rows", n))) {
            set_error(ctx, "--max-rows", o->max_rows);
            return vtm_cli_exit_of(st);
        }
    }
    for (int i = 0; i < o->nsets; i++) {
        char name[256];
        const char *value = split_set(o->sets[i], name);
        if (!value) {
            fprintf(stderr, "vtm: --set takes NAME=VALUE (COMP.PARAM=VALUE), not %s\n", o->sets[i]);
            return 1;
        }
        if ((st = vtm_model_set_param_text(m, name, value)) ||
            (check_each && (st = vtm_model_check(m)))) {
            set_error(ctx, "--set", o->sets[i]);
            return st == VTM_ENOMEM || st == VTM_EINTERNAL ? 4 : 2;
        }
        if (check_each)
            warn_bare_temperature(m, o->sets[i], name, value);
    }
    return 0;
}

/* Load, apply --max-rows and --set, and build again: 0 or an exit status.
 * The options are applied together and the model built once. Only when that
 * build fails is the model loaded afresh and built after each --set, to name
 * the option whose value broke it (building after every option on every run
 * cost a build per --set: seconds for a large model). */
static int load_model(vtm_ctx *ctx, const options *o, vtm_model **m, int running)
{
    vtm_status st = vtm_model_load_file(ctx, o->file, m);
    if (st) {
        fprintf(stderr, "%s\n", vtm_errmsg(ctx));
        return vtm_cli_exit_of(st);
    }
    int rc = apply_options(ctx, o, *m, 0);
    if (rc)
        return rc;
    /* loading built the model and kept the build: unchanged, the run takes it (and
     * checks the rows itself); changed, vtm_model_check builds it again and keeps that */
    if (running && o->nsets == 0 && !o->max_rows)
        return 0;
    if (!(st = vtm_model_check(*m))) {
        for (int i = 0; i < o->nsets; i++) {
            char name[256];
            const char *value = split_set(o->sets[i], name);
            warn_bare_temperature(*m, o->sets[i], name, value);
        }
        return 0;
    }
    if (o->nsets > 0 && st != VTM_ENOMEM && st != VTM_EINTERNAL) {
        /* which --set broke it: the same model, built after each option */
        vtm_model_free(*m);
        *m = NULL;
        if (!(st = vtm_model_load_file(ctx, o->file, m))) {
            if ((rc = apply_options(ctx, o, *m, 1)))
                return rc;
            st = vtm_model_check(*m);
        }
    }
    if (st)
        fprintf(stderr, "%s\n", vtm_errmsg(ctx));
    return vtm_cli_exit_of(st);
}

/* One line per engine (a component with a fuel account) after the summary:
 * the fuel burnt in kg and its energy at the engine's LHV. */
static void print_fuel(const vtm_model *m)
{
    for (int i = 0; i < vtm_model_fuel_count(m); i++) {
        const char *name;
        double J, kg;
        vtm_model_fuel(m, i, &name, &J, &kg);
        if (isnan(kg))
            fprintf(stderr, "vtm: fuel used by %s: %.6g MJ\n", name, J * 1e-6);
        else
            fprintf(stderr, "vtm: fuel used by %s: %.6g kg, %.6g MJ at its LHV\n", name, kg,
                    J * 1e-6);
    }
}

static int cmd_run(vtm_ctx *ctx, const options *o)
{
    vtm_model *m = NULL;
    int rc = load_plugins(ctx, o);
    if (!rc)
        rc = load_model(ctx, o, &m, 1);
    if (rc) {
        vtm_model_free(m);
        return rc;
    }
    if (!vtm_model_stop_given(m))
        fprintf(stderr, "vtm: warning: %s gives no simulation stop: running to %g s (the "
                "default); set `simulation: {stop: ...}` or --set simulation.stop=...\n",
                o->file, vtm_model_stop(m));
    vtm_stats stats = {0};
    double wall = 0, res = NAN, big = 0;
    int progress = !o->quiet && isatty(STDERR_FILENO);
    if (o->timing)
        vtm_model_set_timing(m, stderr);
    loading = 0; /* from here a signal stops the run instead of the process */
    vtm_status st = vtm_model_run(m, o->out, o->energy, progress, &stats, &wall, &res, &big);
    if (st)
        fprintf(stderr, "%s\n", vtm_errmsg(ctx));
    double t0 = vtm_model_start(m), t1 = vtm_model_stop(m), t = vtm_model_reached(m);
    char stopped[128] = "";
    if (st)
        snprintf(stopped, sizeof stopped, " of %.6g s (stopped at t = %.6g s)", t1 - t0, t);
    char energy[128] = "";
    if (!isnan(res))
        snprintf(energy, sizeof energy,
                 ", energy residual %.3g J of largest heat or work term %.4g J%s", res, big,
                 st ? " (partial)" : "");
    char guarded[64] = "";
    if (stats.guarded > 0) /* the fixed step's divergence guard (docs/fixed_step.md) */
        snprintf(guarded, sizeof guarded, " (%ld guarded)", stats.guarded);
    /* the steps the energy accounts' error test rejected, apart: the states'
     * count stays the first "N error-test failures" (bench/run reads it) */
    char quad_etf[64] = "";
    if (stats.quad_error_test_failures > 0)
        snprintf(quad_etf, sizeof quad_etf, " (+ %ld by the energy accounts)",
                 stats.quad_error_test_failures);
    if (!o->quiet && stats.fixed_step > 0 &&
        (st == VTM_OK || st == VTM_ESOLVER || st == VTM_EINTERRUPTED || st == VTM_EIO))
        fprintf(stderr,
                "vtm: %.6g s%s simulated in %.3g s (%.4gx real time), %ld fixed steps of %g s, "
                "%ld Newton iterations, %ld refactorizations, %ld steps not converged%s, "
                "%ld events%s\n",
                t - t0, stopped, wall, wall > 0 ? (t - t0) / wall : INFINITY, stats.steps,
                stats.fixed_step, stats.nonlinear_iterations, stats.jacobians, stats.unconverged,
                guarded, stats.events, energy);
    else if (!o->quiet && (st == VTM_OK || st == VTM_ESOLVER || st == VTM_EINTERRUPTED || st == VTM_EIO))
        fprintf(stderr,
                "vtm: %.6g s%s simulated in %.3g s (%.4gx real time), %ld steps, %ld Jacobians, "
                "%ld residuals, %ld events, %ld error-test failures%s%s\n",
                t - t0, stopped, wall, wall > 0 ? (t - t0) / wall : INFINITY, stats.steps,
                stats.jacobians, stats.residuals, stats.events, stats.error_test_failures,
                quad_etf, energy);
    if (!o->quiet)
        print_fuel(m);
    vtm_model_free(m);
    return st == VTM_EIO ? 5 : vtm_cli_exit_of(st);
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
        return vtm_cli_exit_of(st);
    }
    return bad ? 6 : 0;
}

static int cmd_check(vtm_ctx *ctx, const options *o)
{
    vtm_model *m = NULL;
    int rc = load_plugins(ctx, o);
    if (!rc)
        rc = load_model(ctx, o, &m, 0);
    if (!rc && o->jacobian)
        rc = check_jacobian(ctx, m, o->jacobian);
    if (!rc && o->verbose) {
        vtm_status st = vtm_model_write_reduction(m, stdout);
        if (st) {
            fprintf(stderr, "%s\n", vtm_errmsg(ctx));
            rc = vtm_cli_exit_of(st);
        }
    }
    if (!rc)
        printf("%s: ok\n", o->file);
    vtm_model_free(m);
    return rc;
}

/* Closed standard descriptors would be reused by the first files opened (a
 * trace file as fd 2 would receive the messages): point them at /dev/null. */
static void keep_std_fds(void)
{
    for (int fd = 0; fd <= 2; fd++)
        if (fcntl(fd, F_GETFD) == -1 && errno == EBADF) {
            int n = open("/dev/null", fd ? O_WRONLY : O_RDONLY);
            if (n >= 0 && n != fd)
                close(n); /* should not happen: open takes the lowest free fd */
        }
}

/* stdout (check, types, help) that could not be written is an error too,
 * except a reader that stopped early (`vtm types | head`: EPIPE, as quiet as
 * the SIGPIPE it replaces). */
static int finish_stdout(int rc)
{
    errno = 0;
    if (fflush(stdout) != 0 || ferror(stdout)) {
        if (errno == EPIPE)
            return rc;
        fprintf(stderr, "vtm: standard output: %s\n", strerror(errno ? errno : EIO));
        return rc ? rc : 5;
    }
    return rc;
}

int main(int argc, char **argv)
{
    keep_std_fds();
    catch_signals();
    if (argc < 2) {
        usage(stderr);
        return 1;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--version") || !strcmp(cmd, "version")) {
        printf("vtm %s\n", vtm_version());
        return finish_stdout(0);
    }
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help"))
        return finish_stdout(help(argc > 2 && strcmp(cmd, "help") == 0 ? argv[2] : NULL));
    if (!strcmp(cmd, "compare")) {
        loading = 0; /* a signal stops a run as for vtm run */
        return finish_stdout(vtm_cli_compare(argc, argv));
    }
    if (!strcmp(cmd, "calibrate")) {
        loading = 0; /* a signal stops the fit between runs (exit 3) */
        return finish_stdout(vtm_cli_calibrate(argc, argv));
    }
    if (!strcmp(cmd, "diagnose")) {
        loading = 0;
        return finish_stdout(vtm_cli_diagnose(argc, argv));
    }
    options o = {0};
    int is_types = !strcmp(cmd, "types");
    if (strcmp(cmd, "run") && strcmp(cmd, "check") && !is_types) {
        fprintf(stderr, "vtm: unknown command '%s'\n", cmd);
        usage(stderr);
        return 1;
    }
    if (parse_args(argc, argv, 2, &o, !is_types) != 0) {
        fprintf(stderr, "%s", is_types ? types_help : !strcmp(cmd, "run") ? run_help : check_help);
        return 1;
    }
    if (o.help)
        return finish_stdout(help(cmd));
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
        vtm_status st = VTM_OK;
        if (!rc && (st = vtm_types_write(ctx, stdout, o.markdown, o.types, o.ntypes))) {
            fprintf(stderr, "%s\n", vtm_errmsg(ctx));
            rc = vtm_cli_exit_of(st);
        }
    }
    vtm_ctx_free(ctx);
    return finish_stdout(rc);
}
