/*
 * registry.c -- component types and plugins.
 *
 * Built-in types and plugin types are registered the same way: an entry
 * point receives the registry and the host's function table and calls
 * api->register_type for each type (after SQLite's loadable extensions).
 * Registration is only open while an entry point runs; if it fails, every
 * type it registered is withdrawn and the plugin is closed again.
 */
#define _GNU_SOURCE /* dladdr */
#include <dirent.h>
#include <dlfcn.h>
#include <elf.h>
#include <errno.h>
#include <fcntl.h>
#include <link.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "internal.h"
#include "units.h"

/* The plugin folder of the configured prefix: the last place searched. */
#ifndef VTM_PLUGIN_INSTALL_DIR
#define VTM_PLUGIN_INSTALL_DIR "/usr/local/lib/vtm/plugins"
#endif
/* The installed plugin folder relative to the installed library's folder
 * (LIBDIR/vtm/plugins from LIBDIR) and to the program's (from BINDIR). */
#ifndef VTM_PLUGIN_REL_LIBDIR
#define VTM_PLUGIN_REL_LIBDIR "vtm/plugins"
#endif
#ifndef VTM_PLUGIN_REL_BINDIR
#define VTM_PLUGIN_REL_BINDIR "../lib/vtm/plugins"
#endif

static int check_type(vtm_registry *reg, const vtm_type *t)
{
    vtm_ctx *ctx = reg->ctx;
    if (!t || t->abi_version != VTM_ABI_VERSION)
        return vtm__fail(ctx, VTM_EPLUGIN, NULL,
                         "component type %s was built for ABI version %d; this vtm has %d",
                         t && t->name ? t->name : "?", t ? t->abi_version : -1, VTM_ABI_VERSION);
    if (t->struct_size < VTM_TYPE_SIZE_V1)
        return vtm__fail(ctx, VTM_EPLUGIN, NULL, "component type %s: struct_size %zu is too small",
                         t->name ? t->name : "?", t->struct_size);
    if (!t->name || !t->params || !t->vars || !t->setup || !t->residual)
        return vtm__fail(ctx, VTM_EPLUGIN, NULL,
                         "component type %s lacks a name, tables, setup or residual",
                         t->name ? t->name : "?");
    for (int i = 0; t->params[i].name; i++) {
        char msg[256];
        vtm__domain d;
        if (vtm__param_has_domain(&t->params[i]) &&
            vtm__domain_parse(t, t->params[i].choices, &d, msg, sizeof msg))
            return vtm__fail(ctx, VTM_EPLUGIN, NULL, "component type %s, parameter %s: %s",
                             t->name, t->params[i].name, msg);
    }
    for (int k = 0; VTM_TYPE_HAS(t, var_inputs) && t->var_inputs && t->vars[k].name; k++) {
        const char *w = t->var_inputs[k];
        while (w && *w) {
            size_t len = strcspn(w, " ");
            int found = 0;
            for (int i = 0; len && t->params[i].name && !found; i++)
                found = strlen(t->params[i].name) == len && !strncmp(t->params[i].name, w, len);
            if (len && !found)
                return vtm__fail(ctx, VTM_EPLUGIN, NULL,
                                 "component type %s, variable %s: var_inputs names '%.*s', "
                                 "not one of its parameters",
                                 t->name, t->vars[k].name, (int)len, w);
            w += len + (w[len] == ' ');
        }
    }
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
    if (nt)
        reg->types = nt;
    const char **no = nt ? vtm__grow(reg->origin, &reg->cap_origin, reg->ntypes + 1, sizeof *no)
                         : NULL;
    if (!no) {
        reg->failed = 1;
        return vtm__fail(reg->ctx, VTM_ENOMEM, NULL, "out of memory");
    }
    reg->origin = no;
    reg->origin[reg->ntypes] = reg->loading;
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
    free(ctx->reg.origin);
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

const char *vtm__type_origin(const vtm_ctx *ctx, const vtm_type *t)
{
    static _Thread_local char buf[1200];
    for (int i = 0; ctx && i < ctx->reg.ntypes; i++)
        if (ctx->reg.types[i] == t && ctx->reg.origin && ctx->reg.origin[i]) {
            snprintf(buf, sizeof buf, "%s from plugin %s", t->name, ctx->reg.origin[i]);
            return buf;
        }
    return t ? t->name : "?";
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

/* The folder of a file, resolved ("/x/lib/libvtm.so.0" -> "/x/lib"), or NULL. */
static char *folder_of(const char *file)
{
    char *real = file ? realpath(file, NULL) : NULL;
    char *slash = real ? strrchr(real, '/') : NULL;
    if (!slash) {
        free(real);
        return NULL;
    }
    *slash = 0;
    return real;
}

static int add_dir(char ***dirs, int *n, int *cap, char *d)
{
    if (!d)
        return -1;
    for (int i = 0; i < *n; i++)
        if (strcmp((*dirs)[i], d) == 0) {
            free(d);
            return 0;
        }
    char **nd = vtm__grow(*dirs, cap, *n + 1, sizeof *nd);
    if (!nd) {
        free(d);
        return -1;
    }
    *dirs = nd;
    (*dirs)[(*n)++] = d;
    return 0;
}

/* The folders searched for a plugin named without a slash, in order:
 *   1. the model's folder (when loading from a model file);
 *   2. each folder of VTM_PLUGIN_PATH (':'-separated);
 *   3. beside the library: LIBDIR/vtm/plugins from the folder libvtm.so was
 *      loaded from (found with dladdr, so an install moved elsewhere or made
 *      with `cmake --install --prefix` finds its own plugins), and ../plugins
 *      (a build tree: build/lib -> build/plugins);
 *   4. beside the running program: ../plugins, ../lib/vtm/plugins (and
 *      BINDIR -> LIBDIR/vtm/plugins);
 *   5. the configured install folder, VTM_PLUGIN_INSTALL_DIR.
 * Returns the count (-1: out of memory); the caller frees each and the list. */
static int plugin_dirs(const char *model_dir, char ***out)
{
    char **dirs = NULL;
    int n = 0, cap = 0, bad = 0;
    if (model_dir)
        bad |= add_dir(&dirs, &n, &cap, vtm__strdup(model_dir));
    const char *env = getenv("VTM_PLUGIN_PATH");
    if (env) {
        char *copy = vtm__strdup(env), *save = NULL;
        bad |= !copy;
        for (char *d = copy ? strtok_r(copy, ":", &save) : NULL; d; d = strtok_r(NULL, ":", &save))
            if (*d)
                bad |= add_dir(&dirs, &n, &cap, vtm__strdup(d));
        free(copy);
    }
    Dl_info info;
    char *lib = dladdr((void *)&vtm_ctx_new, &info) && info.dli_fname ? folder_of(info.dli_fname)
                                                                       : NULL;
    if (lib) {
        bad |= add_dir(&dirs, &n, &cap, vtm__strfmt("%s/%s", lib, VTM_PLUGIN_REL_LIBDIR));
        bad |= add_dir(&dirs, &n, &cap, vtm__strfmt("%s/../plugins", lib));
        free(lib);
    }
    char *exe = folder_of("/proc/self/exe");
    if (exe) {
        static const char *const rel[] = {"../plugins", "../lib/vtm/plugins", VTM_PLUGIN_REL_BINDIR};
        for (size_t i = 0; i < sizeof rel / sizeof rel[0]; i++)
            bad |= add_dir(&dirs, &n, &cap, vtm__strfmt("%s/%s", exe, rel[i]));
        free(exe);
    }
    bad |= add_dir(&dirs, &n, &cap, vtm__strdup(VTM_PLUGIN_INSTALL_DIR));
    if (bad) {
        for (int i = 0; i < n; i++)
            free(dirs[i]);
        free(dirs);
        return -1;
    }
    *out = dirs;
    return n;
}

static void free_dirs(char **dirs, int n)
{
    for (int i = 0; i < n; i++)
        free(dirs[i]);
    free(dirs);
}

static char *find_plugin(const char *name, const char *model_dir)
{
    if (strchr(name, '/'))
        return is_file(name) ? vtm__strdup(name) : NULL;
    char **dirs, *p = NULL;
    int n = plugin_dirs(model_dir, &dirs);
    for (int i = 0; i < n && !p; i++)
        p = search_in(dirs[i], name);
    if (n >= 0)
        free_dirs(dirs, n);
    return p;
}

static int has_type_in(const char *path, const char *type)
{
    vtm_ctx *scratch = vtm_ctx_new();
    int found = scratch && vtm__plugin_load(scratch, path, NULL, NULL) == VTM_OK &&
                vtm__find_type(scratch, type) != NULL;
    vtm_ctx_free(scratch);
    return found;
}

char *vtm__plugin_with_type(const char *name, const char *model_dir)
{
    char **dirs, *found = NULL;
    /* A type name is an identifier; anything else ("../../lib/x") would name a
     * path, and loading it runs its initialisers. */
    if (!vtm__is_identifier(name))
        return NULL;
    int n = plugin_dirs(model_dir, &dirs);
    for (int i = 0; i < n && !found; i++) {
        char *p = search_in(dirs[i], name);
        if (p && has_type_in(p, name))
            found = p;
        else
            free(p);
    }
    /* every plugin of the standard folders; in the model's folder only NAME.so */
    for (int i = model_dir ? 1 : 0; i < n && !found; i++) {
        DIR *d = opendir(dirs[i]);
        struct dirent *e;
        while (d && !found && (e = readdir(d))) {
            size_t len = strlen(e->d_name);
            if (len < 4 || strcmp(e->d_name + len - 3, ".so") != 0)
                continue;
            char *p = vtm__strfmt("%s/%s", dirs[i], e->d_name);
            if (p && is_file(p) && has_type_in(p, name))
                found = p;
            else
                free(p);
        }
        if (d)
            closedir(d);
    }
    if (n >= 0)
        free_dirs(dirs, n);
    char *real = found ? realpath(found, NULL) : NULL;
    if (real) {
        free(found);
        found = real;
    }
    return found;
}

/* A file dlopen can map without reading past its end: a regular ELF file of
 * this machine's class whose program headers' segments and section headers
 * lie inside it. A truncated copy passes dlopen's own checks and then faults
 * (SIGBUS) when the loader touches a page past the end. Returns 0, or -1 with
 * why. */
#if __SIZEOF_POINTER__ == 8
#define ELF_CLASS_NATIVE ELFCLASS64
typedef Elf64_Ehdr vtm__ehdr;
typedef Elf64_Phdr vtm__phdr;
typedef Elf64_Shdr vtm__shdr;
#else
#define ELF_CLASS_NATIVE ELFCLASS32
typedef Elf32_Ehdr vtm__ehdr;
typedef Elf32_Phdr vtm__phdr;
typedef Elf32_Shdr vtm__shdr;
#endif

static int check_elf(const char *path, char *why, size_t whysize)
{
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        snprintf(why, whysize, "cannot open: %s", strerror(errno));
        return -1;
    }
    struct stat st;
    vtm__ehdr eh;
    int rc = -1;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        snprintf(why, whysize, "not a regular file");
        goto out;
    }
    unsigned long long size = (unsigned long long)st.st_size;
    if (size < sizeof eh || pread(fd, &eh, sizeof eh, 0) != (ssize_t)sizeof eh ||
        memcmp(eh.e_ident, ELFMAG, SELFMAG) != 0) {
        snprintf(why, whysize, "not an ELF shared object (%llu bytes)", size);
        goto out;
    }
    if (eh.e_ident[EI_CLASS] != ELF_CLASS_NATIVE || eh.e_type != ET_DYN) {
        snprintf(why, whysize, "not a %d-bit ELF shared object", (int)(8 * sizeof(void *)));
        goto out;
    }
    if (eh.e_phnum == 0 || eh.e_phentsize != sizeof(vtm__phdr) ||
        (unsigned long long)eh.e_phoff + (unsigned long long)eh.e_phnum * sizeof(vtm__phdr) > size) {
        snprintf(why, whysize, "its program headers do not fit in its %llu bytes (truncated?)",
                 size);
        goto out;
    }
    for (int i = 0; i < eh.e_phnum; i++) {
        vtm__phdr ph;
        if (pread(fd, &ph, sizeof ph, (off_t)(eh.e_phoff + (unsigned long long)i * sizeof ph)) !=
            (ssize_t)sizeof ph) {
            snprintf(why, whysize, "cannot read program header %d", i);
            goto out;
        }
        if ((unsigned long long)ph.p_offset + ph.p_filesz > size) {
            snprintf(why, whysize,
                     "segment %d ends at byte %llu but the file has %llu bytes (truncated?)", i,
                     (unsigned long long)ph.p_offset + ph.p_filesz, size);
            goto out;
        }
    }
    if (eh.e_shoff != 0) {
        if (eh.e_shentsize != sizeof(vtm__shdr) ||
            (unsigned long long)eh.e_shoff + (unsigned long long)eh.e_shnum * sizeof(vtm__shdr) >
                size) {
            snprintf(why, whysize,
                     "its section headers end past its %llu bytes (truncated?)", size);
            goto out;
        }
        for (int i = 0; i < eh.e_shnum; i++) {
            vtm__shdr sh;
            if (pread(fd, &sh, sizeof sh, (off_t)(eh.e_shoff + (unsigned long long)i * sizeof sh)) !=
                (ssize_t)sizeof sh) {
                snprintf(why, whysize, "cannot read section header %d", i);
                goto out;
            }
            if (sh.sh_type != SHT_NOBITS && (unsigned long long)sh.sh_offset + sh.sh_size > size) {
                snprintf(why, whysize,
                         "section %d ends at byte %llu but the file has %llu bytes (truncated?)", i,
                         (unsigned long long)sh.sh_offset + sh.sh_size, size);
                goto out;
            }
        }
    }
    rc = 0;
out:
    close(fd);
    return rc;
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
                         "beside the library, beside the program and %s)",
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
    char why[512];
    if (check_elf(path, why, sizeof why) != 0) {
        vtm_status st = vtm__fail(ctx, VTM_EPLUGIN, mark, "plugin %s: %s", path, why);
        free(path);
        return st;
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
    /* a type built against the header before the appended fields is smaller */
    if (abi->abi_version != VTM_ABI_VERSION || abi->type_size < VTM_TYPE_SIZE_V1 ||
        abi->type_size > sizeof(vtm_type) ||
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
    ctx->reg.loading = path;
    vtm_status st = run_entry(ctx, fn, path);
    ctx->reg.loading = NULL;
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
