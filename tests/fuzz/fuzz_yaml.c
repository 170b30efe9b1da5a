/*
 * fuzz_yaml.c -- the YAML reader and the model stage behind it.
 *
 * Input: model text, any bytes. Stage 1 gives the bytes (NULs included) to
 * vtm__yaml_load (yaml.c) and walks the tree it returns: kinds, strings and
 * marks must be well formed. Stage 2, for inputs without a NUL byte (model
 * text is a C string), loads the text as a whole model with
 * vtm_model_load_string: model.c reads media, tables, inputs, components,
 * outputs and simulation, build.c builds the system once; relative paths
 * (include, tables and inputs files) resolve in tests/fuzz/data/. A loaded
 * model's tables and inputs are then probed (fuzz.h). Inputs that name
 * plugins, absolute paths or device files are not loaded (fuzz.h says why).
 */
#include "fuzz.h"

static void check_tree(const vtm__ynode *n, int depth)
{
    FUZZ_CHECK(n != NULL, "NULL node at depth %d", depth);
    FUZZ_CHECK(n->mark.line >= 1 && n->mark.col >= 1, "node mark %d:%d", n->mark.line,
               n->mark.col);
    switch (n->kind) {
    case VTM__YSCALAR:
        FUZZ_CHECK(n->str != NULL, "scalar without text at %d:%d", n->mark.line, n->mark.col);
        break;
    case VTM__YSEQ:
        FUZZ_CHECK(n->n >= 0 && (n->n == 0 || n->items), "sequence of %d", n->n);
        for (int i = 0; i < n->n; i++)
            check_tree(n->items[i], depth + 1);
        break;
    case VTM__YMAP:
        FUZZ_CHECK(n->n >= 0 && (n->n == 0 || (n->items && n->keys)), "mapping of %d", n->n);
        for (int i = 0; i < n->n; i++) {
            check_tree(n->keys[i], depth + 1);
            check_tree(n->items[i], depth + 1);
        }
        break;
    default:
        FUZZ_CHECK(0, "node kind %d at %d:%d", (int)n->kind, n->mark.line, n->mark.col);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    vtm_ctx *ctx = fuzz_ctx();
    vtm__ynode *tree = NULL;
    vtm_status st = vtm__yaml_load(ctx, "fuzz.yaml", (const char *)data, size, &tree);
    if (st == VTM_OK) {
        check_tree(tree, 0);
    } else {
        FUZZ_CHECK(tree == NULL, "failed parse returned a tree");
        FUZZ_CHECK(vtm_errmsg(ctx)[0] != 0, "status %s without a message", vtm_status_name(st));
    }
    vtm__yaml_free(tree);

    char *text = fuzz_cstring(data, size);
    if (text) {
        fuzz_load_model(text, VTM_FUZZ_DATA_DIR);
        free(text);
    }
    return 0;
}
