/*
 * fixture.h -- a model run from a string for the cmocka tests: load it (marks
 * name "test.yaml"), make a simulation, run it to a time, read variables by
 * name; every failure prints the library's message and fails the test.
 * Include after <cmocka.h>.
 */
#ifndef VTM_TEST_FIXTURE_H
#define VTM_TEST_FIXTURE_H

#include <stdio.h>
#include <stdlib.h>

#include "vtm/vtm.h"

typedef struct fixture {
    vtm_ctx *ctx;
    vtm_model *model;
    vtm_sim *sim;
} fixture;

/* Paths in the model text are relative to dir. */
static inline void start_in(fixture *f, const char *text, const char *dir)
{
    f->ctx = vtm_ctx_new();
    assert_non_null(f->ctx);
    vtm_status st = vtm_model_load_string(f->ctx, text, "test.yaml", dir, &f->model);
    if (st)
        print_error("%s\n", vtm_errmsg(f->ctx));
    assert_int_equal(st, VTM_OK);
    st = vtm_sim_new(f->model, &f->sim);
    if (st)
        print_error("%s\n", vtm_errmsg(f->ctx));
    assert_int_equal(st, VTM_OK);
}

static inline void start(fixture *f, const char *text) { start_in(f, text, "."); }

static inline void finish(fixture *f)
{
    vtm_sim_free(f->sim);
    vtm_model_free(f->model);
    vtm_ctx_free(f->ctx);
}

/* Run to t [s]: it must succeed and end there. */
static inline void run_to(fixture *f, double t)
{
    vtm_status st = vtm_sim_run(f->sim, t);
    if (st)
        print_error("%s\n", vtm_errmsg(f->ctx));
    assert_int_equal(st, VTM_OK);
    assert_float_equal(vtm_sim_time(f->sim), t, 1e-9 * fabs(t));
}

static inline int index_of(fixture *f, const char *name)
{
    int i = vtm_sim_var_index(f->sim, name);
    if (i < 0)
        print_error("%s\n", vtm_errmsg(f->ctx));
    assert_true(i >= 0);
    return i;
}

/* The value of variable `name` ("jacket.T", SI) at the simulation's time. */
static inline double var(fixture *f, const char *name)
{
    return vtm_sim_var_value(f->sim, index_of(f, name));
}

/* The energy row (comp, kind) over the run so far [J]; a missing row fails. */
static inline double energy(fixture *f, const char *comp, const char *kind)
{
    int n = vtm_sim_energy_count(f->sim);
    for (int i = 0; i < n; i++) {
        const char *c, *k;
        double j;
        vtm_sim_energy_row(f->sim, i, &c, &k, &j);
        if (!strcmp(c, comp) && !strcmp(k, kind))
            return j;
    }
    fail_msg("no energy row %s,%s", comp, kind);
    return NAN;
}

/* Load and build `text`; the status, with the message in `msg`. */
static inline vtm_status build_status(const char *text, char *msg, size_t size)
{
    vtm_ctx *ctx = vtm_ctx_new();
    vtm_model *m = NULL;
    vtm_status st = vtm_model_load_string(ctx, text, "test.yaml", ".", &m);
    if (st == VTM_OK) {
        vtm_sim *s = NULL;
        st = vtm_sim_new(m, &s);
        vtm_sim_free(s);
    }
    snprintf(msg, size, "%s", vtm_errmsg(ctx));
    vtm_model_free(m);
    vtm_ctx_free(ctx);
    return st;
}

/* A fresh scratch directory /tmp/vtm_TAG_XXXXXX, its path into dir. */
static inline void scratch_dir(char *dir, size_t size, const char *tag)
{
    snprintf(dir, size, "/tmp/vtm_%s_XXXXXX", tag);
    assert_non_null(mkdtemp(dir));
}

/* Remove a scratch directory and what is in it: 0 on success (a cmocka teardown's value). */
static inline int scratch_remove(const char *dir)
{
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : -1;
}

#endif /* VTM_TEST_FIXTURE_H */
