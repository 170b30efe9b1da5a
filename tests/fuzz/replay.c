/*
 * replay.c -- run a libFuzzer harness's LLVMFuzzerTestOneInput on files, for
 * builds without libFuzzer (gcc, the default build, `make asan`): ctest
 * replays each corpus with it.
 *
 *   fuzz_NAME [--timeout S] [--known LIST] PATH...
 *
 * Each PATH is a file or a folder (its files, in name order; not recursive).
 * Inputs run in this process, one after another, except those named in LIST
 * (one file name a line, '#' comments): the known failures the fuzzers found
 * and that are not fixed yet. Each of those runs in a child process; if it
 * still fails it is reported as KNOWN and does not fail the replay; if it
 * now passes the replay says so (remove it from LIST) and passes too.
 * An input that runs longer than S seconds (default 10, the fuzzers'
 * -timeout) is a hang: the replay names it and aborts (a known one is
 * reported like a known crash). Exit status 0 when every input ran (a crash
 * of an unlisted input is the crash itself, with the sanitizer's report when
 * there is one).
 */
#define _GNU_SOURCE
#include <dirent.h>
#include <errno.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv) __attribute__((weak));

static char **known;
static int nknown;
static unsigned timeout_s = 10;
static char current[4096]; /* the input being run, for the hang message */

static void on_alarm(int sig)
{
    static const char head[] = "replay: HANG: more than the time limit on ";
    (void)sig;
    if (write(2, head, sizeof head - 1) < 0 || write(2, current, strlen(current)) < 0 ||
        write(2, "\n", 1) < 0) {
        /* nothing more to say */
    }
    abort();
}

static void read_known(const char *path)
{
    FILE *f = fopen(path, "r");
    char line[512];
    if (!f) {
        fprintf(stderr, "replay: cannot read %s: %s\n", path, strerror(errno));
        exit(2);
    }
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "#\r\n")] = 0;
        char *s = line, *e = line + strlen(line);
        while (*s == ' ' || *s == '\t')
            s++;
        while (e > s && (e[-1] == ' ' || e[-1] == '\t'))
            *--e = 0;
        if (!*s)
            continue;
        char **k = realloc(known, sizeof *k * (size_t)(nknown + 1));
        if (!k || !(k[nknown] = strdup(s))) {
            fprintf(stderr, "replay: out of memory\n");
            exit(2);
        }
        known = k;
        nknown++;
    }
    fclose(f);
}

static int is_known(const char *path)
{
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    for (int i = 0; i < nknown; i++)
        if (strcmp(known[i], base) == 0)
            return 1;
    return 0;
}

static uint8_t *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 4096, n = 0;
    uint8_t *buf = malloc(cap);
    while (buf) {
        n += fread(buf + n, 1, cap - n, f);
        if (ferror(f) || feof(f))
            break;
        uint8_t *nb = realloc(buf, cap * 2);
        if (!nb) {
            free(buf);
            buf = NULL;
            break;
        }
        buf = nb;
        cap *= 2;
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        free(buf);
        return NULL;
    }
    *len = n;
    return buf;
}

static int nrun, nknown_failed, nknown_fixed;

static int run_one(const char *path)
{
    size_t len = 0;
    uint8_t *data = slurp(path, &len);
    if (!data) {
        fprintf(stderr, "replay: cannot read %s: %s\n", path, strerror(errno));
        return -1;
    }
    snprintf(current, sizeof current, "%s", path);
    if (!is_known(path)) {
        fprintf(stderr, "replay: %s (%zu bytes)\n", path, len);
        alarm(timeout_s);
        LLVMFuzzerTestOneInput(data, len);
        alarm(0);
        free(data);
        nrun++;
        return 0;
    }
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) {
        perror("replay: fork");
        free(data);
        return -1;
    }
    if (pid == 0) {
        /* quiet: the failure is known; exit() so that LeakSanitizer checks */
        if (!freopen("/dev/null", "w", stderr))
            _exit(3);
        alarm(timeout_s);
        LLVMFuzzerTestOneInput(data, len);
        free(data);
        exit(0);
    }
    int status;
    free(data);
    if (waitpid(pid, &status, 0) < 0) {
        perror("replay: waitpid");
        return -1;
    }
    nrun++;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        nknown_fixed++;
        fprintf(stderr, "replay: %s: known failure did not fail in this build (before removing "
                        "it from the list, run it in the fuzz build too)\n", path);
    } else {
        nknown_failed++;
        fprintf(stderr, "replay: %s: KNOWN failure (%s %d%s), not fixed yet\n", path,
                WIFSIGNALED(status) ? "signal" : "exit",
                WIFSIGNALED(status) ? WTERMSIG(status) : WEXITSTATUS(status),
                WIFSIGNALED(status) && WTERMSIG(status) == SIGABRT ? ": crash or hang" : "");
    }
    return 0;
}

static int cmp(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static int run_path(const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        fprintf(stderr, "replay: %s: %s\n", path, strerror(errno));
        return -1;
    }
    if (!S_ISDIR(st.st_mode))
        return run_one(path);
    DIR *d = opendir(path);
    if (!d) {
        fprintf(stderr, "replay: %s: %s\n", path, strerror(errno));
        return -1;
    }
    char **names = NULL;
    int n = 0, rc = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        char full[4096];
        if (e->d_name[0] == '.')
            continue;
        snprintf(full, sizeof full, "%s/%s", path, e->d_name);
        if (stat(full, &st) != 0 || !S_ISREG(st.st_mode))
            continue;
        char **nn = realloc(names, sizeof *nn * (size_t)(n + 1));
        if (!nn || !(nn[n] = strdup(full))) {
            fprintf(stderr, "replay: out of memory\n");
            exit(2);
        }
        names = nn;
        n++;
    }
    closedir(d);
    qsort(names, (size_t)n, sizeof *names, cmp);
    for (int i = 0; i < n; i++) {
        if (run_one(names[i]) != 0)
            rc = -1;
        free(names[i]);
    }
    free(names);
    return rc;
}

int main(int argc, char **argv)
{
    int rc = 0, first = 1;
    for (;;) {
        if (first + 1 < argc && strcmp(argv[first], "--known") == 0) {
            read_known(argv[first + 1]);
            first += 2;
        } else if (first + 1 < argc && strcmp(argv[first], "--timeout") == 0) {
            timeout_s = (unsigned)strtoul(argv[first + 1], NULL, 10);
            first += 2;
        } else {
            break;
        }
    }
    if (first >= argc) {
        fprintf(stderr, "usage: %s [--timeout S] [--known LIST] FILE-OR-FOLDER...\n", argv[0]);
        return 1;
    }
    signal(SIGALRM, on_alarm);
    if (LLVMFuzzerInitialize)
        LLVMFuzzerInitialize(&argc, &argv);
    for (int i = first; i < argc; i++)
        if (run_path(argv[i]) != 0)
            rc = 1;
    printf("replay: %d inputs run, %d known failures still failing, %d known did not fail\n",
           nrun, nknown_failed, nknown_fixed);
    for (int i = 0; i < nknown; i++)
        free(known[i]);
    free(known);
    return rc;
}
