/*
 * registry.c -- component types and plugins.
 *
 * Built-in types and plugin types are registered the same way: an entry
 * point receives the registry and the host's function table and calls
 * api->register_type for each type (after SQLite's loadable extensions).
 * Registration is only open while an entry point runs; if it fails, every
 * type it registered is withdrawn and the plugin is closed again.
 */
#include <dlfcn.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "internal.h"
#include "units.h"

#ifndef VTM_PLUGIN_INSTALL_DIR
#define VTM_PLUGIN_INSTALL_DIR "/usr/local/lib/vtm/plugins"
#endif

static int check_type(vtm_registry *reg, const vtm_type *t)
{
    vtm_ctx *ctx = reg->ctx;
    if (!t || t->abi_version != VTM_ABI_VERSION)
        return vtm__fail(ctx, VTM_EPLUGIN, NULL,
                         "component type %s was built for ABI version %d; this vtm has %d",
                         t && t->name ? t->name : "?", t ? t->abi_version : -1, VTM_ABI_VERSION);
    if (t->struct_size < sizeof(vtm_type))
        return vtm__fail(ctx, VTM_EPLUGIN, NULL, "component type %s: struct_size %zu is too small",
                         t->name ? t->name : "?", t->struct_size);
    if (!t->name || !t->params || !t->vars || !t->setup || !t->residual)
        return vtm__fail(ctx, VTM_EPLUGIN, NULL,
                         "component type %s lacks a name, tables, setup or residual",
                         t->name ? t->name : "?");
    for (int i = 0; i < reg->ntypes; i++)
        if (strcmp(reg->types[i]->name, t->name) == 0)
            return vtm__fail(ctx, VTM_EPLUGIN, NULL, "component type %s is registered twice",
                             t->name);
    return VTM_OK;
}

static int register_type(vtm_registry *reg, const vtm_type *t)
{
    if (!reg)
        return VTM_EINVAL;
    if (!reg->open) {
        return vtm__fail(reg->ctx, VTM_EINVAL, NULL,
                         "component type %s registered outside a plugin's entry point",
                         t && t->name ? t->name : "?");
    }
    int st = check_type(reg, t);
    if (st) {
        reg->failed = 1;
        return st;
    }
    const vtm_type **nt = vtm__grow(reg->types, &reg->cap, reg->ntypes + 1, sizeof *nt);
    if (!nt) {
        reg->failed = 1;
        return vtm__fail(reg->ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    reg->types = nt;
    reg->types[reg->ntypes++] = t;
    return VTM_OK;
}

/* Exposed through the host table (api_host.c fills the rest). */
int vtm__register_type(vtm_registry *reg, const vtm_type *t) { return register_type(reg, t); }

/* Run an entry point with registration open; undo on failure. */
static vtm_status run_entry(vtm_ctx *ctx, vtm_plugin_init_fn fn, const char *what)
{
    vtm_registry *reg = &ctx->reg;
    int before = reg->ntypes;
    reg->open = 1;
    reg->failed = 0;
    vtm__clear_error(ctx);
    int rc = fn(reg, &vtm__host_api, sizeof vtm__host_api);
    reg->open = 0;
    if (rc != VTM_OK || reg->failed) {
        reg->ntypes = before;
        if (ctx->code == VTM_OK)
            vtm__fail(ctx, VTM_EPLUGIN, NULL, "%s: its entry point failed (status %d)", what, rc);
        return VTM_EPLUGIN;
    }
    return VTM_OK;
}

vtm_ctx *vtm_ctx_new(void)
{
    vtm_ctx *ctx = vtm__alloc(sizeof *ctx);
    if (!ctx)
        return NULL;
    ctx->reg.ctx = ctx;
    if (run_entry(ctx, vtm__register_builtins, "built-in types") != VTM_OK) {
        vtm_ctx_free(ctx);
        return NULL;
    }
    return ctx;
}

void vtm_ctx_free(vtm_ctx *ctx)
{
    if (!ctx)
        return;
    free(ctx->reg.types);
    for (int i = 0; i < ctx->nplugins; i++) {
        dlclose(ctx->plugins[i].handle);
        free(ctx->plugins[i].path);
    }
    free(ctx->plugins);
    vtm__units_free(ctx);
    free(ctx);
}

const vtm_type *vtm__find_type(const vtm_ctx *ctx, const char *name)
{
    for (int i = 0; i < ctx->reg.ntypes; i++)
        if (strcmp(ctx->reg.types[i]->name, name) == 0)
            return ctx->reg.types[i];
    return NULL;
}

int vtm_type_count(const vtm_ctx *ctx) { return ctx ? ctx->reg.ntypes : 0; }

const char *vtm_type_name(const vtm_ctx *ctx, int i)
{
    return ctx && i >= 0 && i < ctx->reg.ntypes ? ctx->reg.types[i]->name : NULL;
}

static int is_file(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 && S_ISREG(st.st_mode);
}

/* Where a plugin named NAME (no slash) may be: DIR/NAME, DIR/NAME.so. */
static char *search_in(const char *dir, const char *name)
{
    char *p = vtm__strfmt("%s/%s", dir, name);
    if (p && is_file(p))
        return p;
    free(p);
    p = vtm__strfmt("%s/%s.so", dir, name);
    if (p && is_file(p))
        return p;
    free(p);
    return NULL;
}

static char *find_plugin(const char *name, const char *model_dir)
{
    if (strchr(name, '/'))
        return is_file(name) ? vtm__strdup(name) : NULL;
    char *p;
    if (model_dir && (p = search_in(model_dir, name)))
        return p;
    const char *env = getenv("VTM_PLUGIN_PATH");
    if (env) {
        char *copy = vtm__strdup(env), *save = NULL;
        for (char *d = copy ? strtok_r(copy, ":", &save) : NULL; d; d = strtok_r(NULL, ":", &save))
            if (*d && (p = search_in(d, name))) {
                free(copy);
                return p;
            }
        free(copy);
    }
    if ((p = search_in(VTM_PLUGIN_INSTALL_DIR, name)))
        return p;
    /* beside the running program: a build tree (build/cli/vtm -> build/plugins)
     * or an install moved elsewhere (bin/vtm -> lib/vtm/plugins) */
    char exe[4096];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n > 0) {
        exe[n] = 0;
        char *slash = strrchr(exe, '/');
        if (slash) {
            *slash = 0;
            static const char *const rel[] = {"../plugins", "../lib/vtm/plugins"};
            for (size_t i = 0; i < sizeof rel / sizeof rel[0]; i++) {
                char *d = vtm__strfmt("%s/%s", exe, rel[i]);
                p = d ? search_in(d, name) : NULL;
                free(d);
                if (p)
                    return p;
            }
        }
    }
    return NULL;
}

vtm_status vtm__plugin_load(vtm_ctx *ctx, const char *name, const char *model_dir,
                            const vtm__mark *mark)
{
    char *path = NULL;
    if (strchr(name, '/') && model_dir && name[0] != '/') {
        char *rel = vtm__strfmt("%s/%s", model_dir, name);
        if (rel && is_file(rel))
            path = rel;
        else
            free(rel);
    }
    if (!path)
        path = find_plugin(name, model_dir);
    if (!path)
        return vtm__fail(ctx, VTM_EPLUGIN, mark,
                         "plugin '%s' not found (searched the model's folder, VTM_PLUGIN_PATH, "
                         "%s and beside the program)",
                         name, VTM_PLUGIN_INSTALL_DIR);
    char *real = realpath(path, NULL);
    if (real) {
        free(path);
        path = real;
    }
    for (int i = 0; i < ctx->nplugins; i++)
        if (strcmp(ctx->plugins[i].path, path) == 0) {
            free(path);
            return VTM_OK; /* already loaded */
        }
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        vtm_status st = vtm__fail(ctx, VTM_EPLUGIN, mark, "plugin %s: %s", path, dlerror());
        free(path);
        return st;
    }
    const vtm_plugin_abi *abi = dlsym(h, VTM_PLUGIN_ABI_SYMBOL);
    if (!abi) {
        vtm_status st = vtm__fail(ctx, VTM_EPLUGIN, mark,
                                  "plugin %s does not declare its ABI (VTM_PLUGIN_DECLARE_ABI)",
                                  path);
        dlclose(h);
        free(path);
        return st;
    }
    if (abi->abi_version != VTM_ABI_VERSION || abi->type_size != sizeof(vtm_type) ||
        abi->dual_size != sizeof(vtm_dual) || abi->branch_size != sizeof(vtm_branch) ||
        abi->node_state_size != sizeof(vtm_node_state) ||
        abi->node_def_size != sizeof(vtm_node_def)) {
        vtm_status st = vtm__fail(ctx, VTM_EPLUGIN, mark,
                                  "plugin %s was built for component ABI %d (type %zu bytes); "
                                  "this vtm has ABI %d (type %zu bytes): rebuild the plugin",
                                  path, abi->abi_version, abi->type_size, VTM_ABI_VERSION,
                                  sizeof(vtm_type));
        dlclose(h);
        free(path);
        return st;
    }
    vtm_plugin_init_fn fn;
    *(void **)&fn = dlsym(h, VTM_PLUGIN_ENTRY);
    if (!fn) {
        vtm_status st = vtm__fail(ctx, VTM_EPLUGIN, mark, "plugin %s has no entry point %s",
                                  path, VTM_PLUGIN_ENTRY);
        dlclose(h);
        free(path);
        return st;
    }
    vtm__plugin *np = vtm__realloc(ctx->plugins, sizeof *np * (size_t)(ctx->nplugins + 1));
    if (!np) {
        dlclose(h);
        free(path);
        return vtm__fail(ctx, VTM_ENOMEM, mark, "out of memory");
    }
    ctx->plugins = np;
    vtm_status st = run_entry(ctx, fn, path);
    if (st) {
        /* keep the entry point's message, add where it came from */
        char msg[sizeof ctx->msg];
        snprintf(msg, sizeof msg, "%s", ctx->msg);
        vtm__fail(ctx, VTM_EPLUGIN, mark, "plugin %s: %s", path, msg);
        dlclose(h);
        free(path);
        return VTM_EPLUGIN;
    }
    ctx->plugins[ctx->nplugins].handle = h;
    ctx->plugins[ctx->nplugins].path = path;
    ctx->nplugins++;
    return VTM_OK;
}

vtm_status vtm_plugin_load(vtm_ctx *ctx, const char *name_or_path)
{
    if (!ctx || !name_or_path)
        return vtm__fail(ctx, VTM_EINVAL, NULL, "vtm_plugin_load: NULL argument");
    return vtm__plugin_load(ctx, name_or_path, NULL, NULL);
}
