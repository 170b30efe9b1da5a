/*
 * yaml.c -- stage 1: text to a tree of scalars, sequences and mappings, each
 * node carrying the mark (file, line, column) it starts at, so every later
 * error can point into the file.
 *
 * libyaml scans and parses; the tree is built here from its events
 * (yaml_parser_parse), not by its document loader, so that every limit stops
 * the reading where it is crossed, with that place:
 *
 *   - nesting: a collection deeper than MAX_DEPTH is refused at its mark,
 *     after reading only the text up to it (a million-deep file costs no more
 *     than a 65-deep one);
 *   - size: at most MAX_NODES nodes in all, counting every node an alias
 *     copies; at most MAX_ALIAS_NODES nodes and MAX_COPY_BYTES of text copied
 *     by aliases (an alias bomb stops at the budget, at the alias's mark);
 *   - one document per file: a second one is refused at its start;
 *   - a key twice in one mapping is refused at the second, naming the first
 *     ("duplicate key 'block' (first at 5:3)"): YAML forbids it, and a
 *     silent "last one wins" replaced whole components;
 *   - a mapping key is a scalar; a scalar holds no NUL ("\0" escape).
 *
 * Aliases copy the anchored node (the copy's top node takes the alias's mark,
 * the nodes inside keep the anchor's). The merge key `<<` (YAML 1.1,
 * https://yaml.org/type/merge.html) is supported: `<<: *base` or
 * `<<: [*a, *b]` adds each key of the merged mappings that the mapping does
 * not write itself; of several merged mappings the earlier wins. Merged keys
 * keep their marks (at the anchor). Only a plain `<<` merges; '<<' quoted is
 * an ordinary key. Reader errors (invalid UTF-8, control characters) are
 * placed from libyaml's byte offset.
 */
#include <stdlib.h>
#include <string.h>
#include <yaml.h>

#include "internal.h"

#define MAX_DEPTH 64
#define MAX_NODES 2000000 /* aliases can expand a small file exponentially */
#define MAX_COPY_BYTES ((size_t)64 << 20) /* text copied by aliases, in all */
/* Nodes copied by aliases, in all: parameter sets shared by aliases are far
 * smaller, and a few hundred bytes of nested aliases cannot cost more than
 * about 0.1 s and 25 MB of tree (2e6 nodes took 0.7 s, 244 MB; 7 s under the
 * fuzzer's instrumentation). */
#define MAX_ALIAS_NODES 200000

typedef struct anchor {
    char *name;
    vtm__ynode *node; /* in the tree being built */
} anchor;

typedef struct builder {
    vtm_ctx *ctx;
    const char *file, *text;
    size_t len;
    yaml_parser_t parser;
    anchor *anchors;
    int nanchors, cap_anchors;
    long budget;
    size_t copied;       /* bytes of scalar text copied by aliases */
    long copies;         /* nodes copied by aliases */
    vtm_status st;       /* the first error */
    vtm__ynode **dead;   /* merge pairs taken out of their mappings, freed at the end */
    int ndead, cap_dead;
    const vtm__mark *alias; /* while copying: the alias's mark, for errors */
} builder;

static vtm__mark mark_of(const builder *b, yaml_mark_t ym)
{
    vtm__mark m = {b->file, (int)ym.line + 1, (int)ym.column + 1};
    return m;
}

static vtm_status nomem(builder *b)
{
    if (!b->st)
        b->st = vtm__fail(b->ctx, VTM_ENOMEM, NULL, "out of memory reading %s", b->file);
    return b->st;
}

/* The line and column (in characters, as libyaml counts) of a byte offset. */
static vtm__mark offset_mark(const builder *b, size_t off)
{
    vtm__mark m = {b->file, 1, 1};
    if (off > b->len)
        off = b->len;
    for (size_t i = 0; i < off; i++) {
        unsigned char c = (unsigned char)b->text[i];
        if (c == '\n' || (c == '\r' && (i + 1 >= b->len || b->text[i + 1] != '\n'))) {
            m.line++;
            m.col = 1;
        } else if ((c & 0xC0) != 0x80 && c != '\r') {
            m.col++;
        }
    }
    return m;
}

static vtm_status parser_error(builder *b)
{
    yaml_parser_t *p = &b->parser;
    vtm__mark m;
    if (b->st)
        return b->st;
    if (p->error == YAML_MEMORY_ERROR)
        return nomem(b);
    if (p->error == YAML_READER_ERROR) {
        m = offset_mark(b, p->problem_offset);
        if (p->problem_value >= 0)
            return b->st = vtm__fail(b->ctx, VTM_EMODEL, &m, "YAML: %s (byte 0x%02X)",
                                     p->problem ? p->problem : "cannot read",
                                     (unsigned)p->problem_value & 0xFFu);
        return b->st = vtm__fail(b->ctx, VTM_EMODEL, &m, "YAML: %s",
                                 p->problem ? p->problem : "cannot read");
    }
    m = mark_of(b, p->problem_mark);
    if (p->context)
        return b->st = vtm__fail(b->ctx, VTM_EMODEL, &m, "YAML: %s %s (line %d)", p->problem,
                                 p->context, (int)p->context_mark.line + 1);
    return b->st = vtm__fail(b->ctx, VTM_EMODEL, &m, "YAML: %s",
                             p->problem ? p->problem : "cannot parse");
}

static int next_event(builder *b, yaml_event_t *ev)
{
    if (!yaml_parser_parse(&b->parser, ev)) {
        parser_error(b);
        return -1;
    }
    return 0;
}

static vtm__ynode *new_node(builder *b, vtm__ykind kind, vtm__mark mk)
{
    if (--b->budget < 0) {
        if (!b->st)
            b->st = vtm__fail(b->ctx, VTM_EMODEL, b->alias ? b->alias : &mk,
                              "YAML expands to more than %d nodes (through aliases?)", MAX_NODES);
        return NULL;
    }
    vtm__ynode *n = vtm__alloc(sizeof *n);
    if (!n) {
        nomem(b);
        return NULL;
    }
    n->kind = kind;
    n->mark = mk;
    return n;
}

/* Room for one more item (and key) in a collection being built. */
static int push_item(builder *b, vtm__ynode *n, int *cap, vtm__ynode *key, vtm__ynode *item)
{
    if (n->n >= *cap) {
        int nc = *cap ? *cap * 2 : 4;
        vtm__ynode **it = vtm__realloc(n->items, sizeof *it * (size_t)nc);
        if (it)
            n->items = it;
        if (n->kind == VTM__YMAP) {
            vtm__ynode **k = it ? vtm__realloc(n->keys, sizeof *k * (size_t)nc) : NULL;
            if (k)
                n->keys = k;
            it = k ? it : NULL;
        }
        if (!it) {
            nomem(b);
            return -1;
        }
        *cap = nc;
    }
    if (n->kind == VTM__YMAP)
        n->keys[n->n] = key;
    n->items[n->n++] = item;
    return 0;
}

/* A copy of src for an alias at depth `depth`: the copy counts against the
 * node budget and the depth cap like text written there. */
static vtm__ynode *copy_node(builder *b, const vtm__ynode *src, vtm__mark mk, int depth)
{
    if (src->kind != VTM__YSCALAR && depth >= MAX_DEPTH) {
        if (!b->st)
            b->st = vtm__fail(b->ctx, VTM_EMODEL, b->alias ? b->alias : &mk,
                              "YAML nested deeper than %d levels (through an alias)", MAX_DEPTH);
        return NULL;
    }
    if (++b->copies > MAX_ALIAS_NODES) {
        if (!b->st)
            b->st = vtm__fail(b->ctx, VTM_EMODEL, b->alias ? b->alias : &mk,
                              "YAML aliases copy more than %d nodes (an alias bomb?)",
                              MAX_ALIAS_NODES);
        return NULL;
    }
    vtm__ynode *n = new_node(b, src->kind, mk);
    if (!n)
        return NULL;
    n->plain = src->plain;
    if (src->kind == VTM__YSCALAR) {
        size_t sl = strlen(src->str);
        if (sl > MAX_COPY_BYTES - b->copied) {
            if (!b->st)
                b->st = vtm__fail(b->ctx, VTM_EMODEL, b->alias ? b->alias : &mk,
                                  "YAML expands to more than %d MiB of text (through aliases?)",
                                  (int)(MAX_COPY_BYTES >> 20));
            free(n);
            return NULL;
        }
        b->copied += sl;
        if (!(n->str = vtm__strdup(src->str))) {
            nomem(b);
            free(n);
            return NULL;
        }
        return n;
    }
    int cap = 0;
    for (int i = 0; i < src->n; i++) {
        vtm__ynode *k = NULL, *v;
        if (src->kind == VTM__YMAP &&
            !(k = copy_node(b, src->keys[i], src->keys[i]->mark, depth + 1)))
            goto fail;
        if (!(v = copy_node(b, src->items[i], src->items[i]->mark, depth + 1)) ||
            push_item(b, n, &cap, k, v)) {
            vtm__yaml_free(k);
            vtm__yaml_free(v);
            goto fail;
        }
    }
    return n;
fail:
    vtm__yaml_free(n);
    return NULL;
}

static int add_anchor(builder *b, const yaml_char_t *name, vtm__ynode *n)
{
    if (!name)
        return 0;
    for (int i = b->nanchors - 1; i >= 0; i--)
        if (strcmp(b->anchors[i].name, (const char *)name) == 0) {
            b->anchors[i].node = n; /* a redefined anchor: later aliases mean the new node */
            return 0;
        }
    anchor *a = vtm__grow(b->anchors, &b->cap_anchors, b->nanchors + 1, sizeof *a);
    if (!a) {
        nomem(b);
        return -1;
    }
    b->anchors = a;
    if (!(a[b->nanchors].name = vtm__strdup((const char *)name))) {
        nomem(b);
        return -1;
    }
    a[b->nanchors++].node = n;
    return 0;
}

static int keep_dead(builder *b, vtm__ynode *n)
{
    vtm__ynode **d = vtm__grow(b->dead, &b->cap_dead, b->ndead + 1, sizeof *d);
    if (!d) {
        nomem(b);
        return -1;
    }
    b->dead = d;
    d[b->ndead++] = n;
    return 0;
}

static int is_merge_key(const vtm__ynode *k)
{
    return k->kind == VTM__YSCALAR && k->plain && strcmp(k->str, "<<") == 0;
}

/* Is key i of map written before, among keys 0..i-1? (first: its index) */
static int find_key(const vtm__ynode *map, int upto, const char *key, vtm__index *ix)
{
    if (ix)
        return vtm__index_get(ix, key);
    for (int j = 0; j < upto; j++)
        if (strcmp(map->keys[j]->str, key) == 0)
            return j;
    return -1;
}

/* A mapping read: refuse duplicate keys, then apply its merge key if any. */
static int finish_map(builder *b, vtm__ynode *map, int *cap, int depth)
{
    vtm__index ix = {0};
    int big = map->n > 16, merge = -1, rc = -1;
    for (int i = 0; i < map->n; i++) {
        const vtm__ynode *k = map->keys[i];
        int j = find_key(map, i, k->str, big ? &ix : NULL);
        if (j >= 0) {
            const vtm__ynode *f = map->keys[j];
            b->st = vtm__fail(b->ctx, VTM_EMODEL, &k->mark,
                              "duplicate key '%s' (first at %d:%d); a key is written once in a "
                              "mapping", k->str, f->mark.line, f->mark.col);
            goto out;
        }
        if (big && vtm__index_put(&ix, k->str, i)) {
            nomem(b);
            goto out;
        }
        if (is_merge_key(k))
            merge = i;
    }
    if (merge >= 0) {
        vtm__ynode *mk = map->keys[merge], *mv = map->items[merge];
        int nsrc = mv->kind == VTM__YMAP ? 1 : mv->kind == VTM__YSEQ ? mv->n : 0;
        for (int s = 0; s < nsrc; s++)
            if ((mv->kind == VTM__YSEQ ? mv->items[s] : mv)->kind != VTM__YMAP)
                nsrc = -1;
        if (nsrc < 0 || mv->kind == VTM__YSCALAR) {
            b->st = vtm__fail(b->ctx, VTM_EMODEL, &mv->mark,
                              "the merge key '<<' takes a mapping or a list of mappings "
                              "(such as *base or [*a, *b])");
            goto out;
        }
        /* take the merge pair out (kept until the end: anchors may point into it),
         * then add copies of the merged keys not written here */
        /* merged keys are looked up in an index, however small the mapping was
         * (merging a big mapping must not cost its size squared) */
        for (int i = 0; !big && i < map->n; i++)
            if (vtm__index_put(&ix, map->keys[i]->str, i)) {
                nomem(b);
                goto out;
            }
        big = 1;
        if (keep_dead(b, mk))
            goto out;
        if (keep_dead(b, mv)) {
            b->ndead--; /* mk stays in the mapping, freed with it */
            goto out;
        }
        map->n--;
        memmove(map->keys + merge, map->keys + merge + 1,
                sizeof *map->keys * (size_t)(map->n - merge));
        memmove(map->items + merge, map->items + merge + 1,
                sizeof *map->items * (size_t)(map->n - merge));
        b->alias = &mk->mark;
        for (int s = 0; s < nsrc && !b->st; s++) {
            const vtm__ynode *src = mv->kind == VTM__YSEQ ? mv->items[s] : mv;
            for (int i = 0; i < src->n; i++) {
                if (find_key(map, map->n, src->keys[i]->str, big ? &ix : NULL) >= 0)
                    continue;
                vtm__ynode *k = copy_node(b, src->keys[i], src->keys[i]->mark, depth + 1),
                           *v = k ? copy_node(b, src->items[i], src->items[i]->mark, depth + 1)
                                  : NULL;
                if (!v || push_item(b, map, cap, k, v)) {
                    vtm__yaml_free(k);
                    vtm__yaml_free(v);
                    b->alias = NULL;
                    goto out;
                }
                if (big && vtm__index_put(&ix, k->str, map->n - 1)) {
                    nomem(b);
                    b->alias = NULL;
                    goto out;
                }
            }
        }
        b->alias = NULL;
    }
    rc = 0;
out:
    vtm__index_free(&ix);
    return rc;
}

/* The node that starts with event ev (consumed by the caller). */
static vtm__ynode *read_node(builder *b, yaml_event_t *ev, int depth)
{
    vtm__mark mk = mark_of(b, ev->start_mark);
    vtm__ynode *n = NULL;
    const yaml_char_t *anchor_name = NULL;
    switch (ev->type) {
    case YAML_ALIAS_EVENT: {
        const char *name = (const char *)ev->data.alias.anchor;
        for (int i = b->nanchors - 1; i >= 0; i--)
            if (strcmp(b->anchors[i].name, name) == 0) {
                b->alias = &mk;
                n = copy_node(b, b->anchors[i].node, mk, depth);
                b->alias = NULL;
                return n;
            }
        b->st = vtm__fail(b->ctx, VTM_EMODEL, &mk, "alias *%s names no anchor (&%s) before it",
                          name, name);
        return NULL;
    }
    case YAML_SCALAR_EVENT:
        if (memchr(ev->data.scalar.value, 0, ev->data.scalar.length)) {
            /* "\0" in a quoted scalar: the text would end there, silently */
            b->st = vtm__fail(b->ctx, VTM_EMODEL, &mk, "a NUL character (\\0) in a scalar");
            return NULL;
        }
        if (!(n = new_node(b, VTM__YSCALAR, mk)))
            return NULL;
        if (!(n->str = vtm__malloc(ev->data.scalar.length + 1))) {
            nomem(b);
            free(n);
            return NULL;
        }
        memcpy(n->str, ev->data.scalar.value, ev->data.scalar.length);
        n->str[ev->data.scalar.length] = 0;
        n->plain = ev->data.scalar.style == YAML_PLAIN_SCALAR_STYLE;
        anchor_name = ev->data.scalar.anchor;
        break;
    case YAML_SEQUENCE_START_EVENT:
    case YAML_MAPPING_START_EVENT: {
        int is_map = ev->type == YAML_MAPPING_START_EVENT, cap = 0;
        yaml_event_type_t end = is_map ? YAML_MAPPING_END_EVENT : YAML_SEQUENCE_END_EVENT;
        anchor_name = is_map ? ev->data.mapping_start.anchor : ev->data.sequence_start.anchor;
        if (depth >= MAX_DEPTH) {
            b->st = vtm__fail(b->ctx, VTM_EMODEL, &mk, "YAML nested deeper than %d levels",
                              MAX_DEPTH);
            return NULL;
        }
        if (!(n = new_node(b, is_map ? VTM__YMAP : VTM__YSEQ, mk)))
            return NULL;
        for (;;) {
            yaml_event_t e;
            vtm__ynode *key = NULL, *item;
            if (next_event(b, &e))
                goto fail;
            if (e.type == end) {
                yaml_event_delete(&e);
                break;
            }
            if (is_map) {
                key = read_node(b, &e, depth + 1);
                yaml_event_delete(&e);
                if (!key)
                    goto fail;
                if (key->kind != VTM__YSCALAR) {
                    b->st = vtm__fail(b->ctx, VTM_EMODEL, &key->mark,
                                      "a mapping key must be a scalar (a name), not a %s",
                                      key->kind == VTM__YMAP ? "mapping" : "list");
                    vtm__yaml_free(key);
                    goto fail;
                }
                if (next_event(b, &e)) {
                    vtm__yaml_free(key);
                    goto fail;
                }
            }
            item = read_node(b, &e, depth + 1);
            yaml_event_delete(&e);
            if (!item || push_item(b, n, &cap, key, item)) {
                vtm__yaml_free(key);
                vtm__yaml_free(item);
                goto fail;
            }
        }
        if (is_map && finish_map(b, n, &cap, depth))
            goto fail;
        break;
    }
    default:
        b->st = vtm__fail(b->ctx, VTM_EMODEL, &mk, "YAML: unexpected event %d", (int)ev->type);
        return NULL;
    }
    if (add_anchor(b, anchor_name, n))
        goto fail;
    return n;
fail:
    vtm__yaml_free(n);
    return NULL;
}

vtm_status vtm__yaml_load(vtm_ctx *ctx, const char *file, const char *text, size_t len,
                          vtm__ynode **out)
{
    builder b = {.ctx = ctx, .file = file, .text = text, .len = len, .budget = MAX_NODES, .st = VTM_OK};
    yaml_event_t ev;
    vtm__ynode *root = NULL;
    int stage = 0; /* 0: before the document, 1: its node, 2: after it */
    *out = NULL;
    if (!yaml_parser_initialize(&b.parser))
        return vtm__fail(ctx, VTM_ENOMEM, NULL, "out of memory starting the YAML parser");
    yaml_parser_set_input_string(&b.parser, (const unsigned char *)text, len);
    while (!b.st) {
        if (next_event(&b, &ev))
            break;
        vtm__mark mk = mark_of(&b, ev.start_mark);
        yaml_event_type_t type = ev.type;
        if (type == YAML_STREAM_END_EVENT) {
            yaml_event_delete(&ev);
            if (!root)
                b.st = vtm__fail(ctx, VTM_EMODEL, &mk, "the file holds no YAML document");
            break;
        }
        if (type == YAML_DOCUMENT_START_EVENT && root)
            b.st = vtm__fail(ctx, VTM_EMODEL, &mk,
                             "a second YAML document ('---'): a model file holds one");
        else if (type == YAML_DOCUMENT_START_EVENT)
            stage = 1;
        else if (stage == 1 && type != YAML_DOCUMENT_END_EVENT && !root)
            root = read_node(&b, &ev, 0);
        yaml_event_delete(&ev);
    }
    for (int i = 0; i < b.nanchors; i++)
        free(b.anchors[i].name);
    free(b.anchors);
    for (int i = 0; i < b.ndead; i++)
        vtm__yaml_free(b.dead[i]);
    free(b.dead);
    yaml_parser_delete(&b.parser);
    if (b.st) {
        vtm__yaml_free(root);
        return b.st;
    }
    *out = root;
    return VTM_OK;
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
    for (int i = 0; i < map->n; i++) /* keys are unique (refused above) */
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

vtm__ynode *vtm__ymap_get_key(const vtm__ynode *map, const char *key, const vtm__ynode **keynode)
{
    int i = map_find(map, key);
    if (i >= 0 && map->items[i] && keynode)
        *keynode = map->keys[i];
    return i < 0 ? NULL : map->items[i];
}
