/*
 * yaml.c -- stage 1: text to a tree of scalars, sequences and mappings, each
 * node carrying the mark (file, line, column) it starts at, so every later
 * error can point into the file. libyaml does the parsing; its errors keep
 * their problem mark.
 */
#include <stdlib.h>
#include <string.h>
#include <yaml.h>

#include "internal.h"

#define MAX_DEPTH 64
#define MAX_NODES 2000000 /* aliases can expand a small file exponentially */

static vtm__ynode *convert(yaml_document_t *doc, yaml_node_t *yn, const char *file, int depth,
                           long *budget)
{
    if (!yn || depth > MAX_DEPTH || --*budget < 0)
        return NULL;
    vtm__ynode *n = vtm__alloc(sizeof *n);
    if (!n)
        return NULL;
    n->mark.file = file;
    n->mark.line = (int)yn->start_mark.line + 1;
    n->mark.col = (int)yn->start_mark.column + 1;
    switch (yn->type) {
    case YAML_SCALAR_NODE:
        n->kind = VTM__YSCALAR;
        n->str = vtm__malloc(yn->data.scalar.length + 1);
        if (!n->str)
            goto fail;
        memcpy(n->str, yn->data.scalar.value, yn->data.scalar.length);
        n->str[yn->data.scalar.length] = 0;
        n->plain = yn->data.scalar.style == YAML_PLAIN_SCALAR_STYLE;
        return n;
    case YAML_SEQUENCE_NODE: {
        n->kind = VTM__YSEQ;
        int cnt = (int)(yn->data.sequence.items.top - yn->data.sequence.items.start);
        n->items = vtm__alloc(sizeof *n->items * (size_t)(cnt ? cnt : 1));
        if (!n->items)
            goto fail;
        for (int i = 0; i < cnt; i++) {
            n->items[i] =
                convert(doc, yaml_document_get_node(doc, yn->data.sequence.items.start[i]), file,
                        depth + 1, budget);
            if (!n->items[i])
                goto fail;
            n->n++;
        }
        return n;
    }
    case YAML_MAPPING_NODE: {
        n->kind = VTM__YMAP;
        int cnt = (int)(yn->data.mapping.pairs.top - yn->data.mapping.pairs.start);
        n->items = vtm__alloc(sizeof *n->items * (size_t)(cnt ? cnt : 1));
        n->keys = vtm__alloc(sizeof *n->keys * (size_t)(cnt ? cnt : 1));
        if (!n->items || !n->keys)
            goto fail;
        for (int i = 0; i < cnt; i++) {
            yaml_node_pair_t *p = &yn->data.mapping.pairs.start[i];
            n->keys[i] = convert(doc, yaml_document_get_node(doc, p->key), file, depth + 1, budget);
            n->items[i] = convert(doc, yaml_document_get_node(doc, p->value), file, depth + 1, budget);
            n->n++;
            if (!n->keys[i] || !n->items[i])
                goto fail;
        }
        return n;
    }
    default:
        break;
    }
fail:
    vtm__yaml_free(n);
    return NULL;
}

vtm_status vtm__yaml_load(vtm_ctx *ctx, const char *file, const char *text, size_t len,
                          vtm__ynode **out)
{
    yaml_parser_t parser;
    yaml_document_t doc;
    vtm_status st = VTM_OK;
    *out = NULL;
    if (!yaml_parser_initialize(&parser))
        return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory starting the YAML parser");
    yaml_parser_set_input_string(&parser, (const unsigned char *)text, len);
    if (!yaml_parser_load(&parser, &doc)) {
        vtm__mark m = {file, (int)parser.problem_mark.line + 1,
                       (int)parser.problem_mark.column + 1};
        if (parser.context)
            st = vtm__fail(ctx, VTM_EMODEL, &m, "YAML: %s %s (line %d)", parser.problem,
                           parser.context, (int)parser.context_mark.line + 1);
        else
            st = vtm__fail(ctx, VTM_EMODEL, &m, "YAML: %s",
                           parser.problem ? parser.problem : "cannot parse");
        yaml_parser_delete(&parser);
        return st;
    }
    yaml_node_t *root = yaml_document_get_root_node(&doc);
    if (!root) {
        vtm__mark m = {file, 1, 1};
        st = vtm__fail(ctx, VTM_EMODEL, &m, "the file holds no YAML document");
    } else {
        long budget = MAX_NODES;
        *out = convert(&doc, root, file, 0, &budget);
        if (!*out) {
            vtm__mark m = {file, (int)root->start_mark.line + 1, 1};
            st = vtm__fail(ctx, VTM_EMODEL, &m,
                           budget < 0 ? "YAML expands to more than %d nodes (through aliases?)"
                                      : "YAML nested deeper than %d levels, or out of memory",
                           budget < 0 ? MAX_NODES : MAX_DEPTH);
        }
    }
    yaml_document_delete(&doc);
    yaml_parser_delete(&parser);
    return st;
}

void vtm__yaml_free(vtm__ynode *n)
{
    if (!n)
        return;
    for (int i = 0; i < n->n; i++) {
        if (n->items)
            vtm__yaml_free(n->items[i]);
        if (n->keys)
            vtm__yaml_free(n->keys[i]);
    }
    free(n->items);
    free(n->keys);
    free(n->str);
    free(n);
}

static int map_find(const vtm__ynode *map, const char *key)
{
    if (!map || map->kind != VTM__YMAP)
        return -1;
    /* a later duplicate key wins, as in most YAML loaders */
    for (int i = map->n - 1; i >= 0; i--)
        if (map->keys[i]->kind == VTM__YSCALAR && strcmp(map->keys[i]->str, key) == 0)
            return i;
    return -1;
}

vtm__ynode *vtm__ymap_get(const vtm__ynode *map, const char *key)
{
    int i = map_find(map, key);
    return i < 0 ? NULL : map->items[i];
}

const vtm__ynode *vtm__ymap_key(const vtm__ynode *map, const char *key)
{
    int i = map_find(map, key);
    return i < 0 ? NULL : map->keys[i];
}
