/*
 * names.c -- what the readers share: a hash index from names to numbers, so
 * that looking a name up costs O(1) however many components a model has, and
 * reading a whole file with a size cap, so that a model naming /dev/zero or a
 * runaway file is refused instead of eating the memory.
 *
 * Index: open addressing with linear probing on a power-of-two table kept at
 * most half full; FNV-1a hashes. The keys are borrowed: the caller keeps
 * each key alive while it is in the index (vtm__index_put with an existing
 * key replaces both the key pointer and the value).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "internal.h"

static size_t hash(const char *s)
{
    size_t h = (size_t)1469598103934665603ULL;
    for (; *s; s++) {
        h ^= (unsigned char)*s;
        h *= (size_t)1099511628211ULL;
    }
    return h;
}

static size_t slot(const vtm__index *ix, const char *key)
{
    size_t mask = ix->cap - 1, i = hash(key) & mask;
    while (ix->keys[i] && strcmp(ix->keys[i], key) != 0)
        i = (i + 1) & mask;
    return i;
}

int vtm__index_get(const vtm__index *ix, const char *key)
{
    if (!ix || !ix->cap || !key)
        return -1;
    size_t i = slot(ix, key);
    return ix->keys[i] ? ix->vals[i] : -1;
}

int vtm__index_put(vtm__index *ix, const char *key, int val)
{
    if (2 * (ix->n + 1) > ix->cap) {
        size_t nc = ix->cap ? ix->cap * 2 : 64;
        vtm__index big = {vtm__alloc(sizeof *big.keys * nc), vtm__alloc(sizeof *big.vals * nc),
                          nc, 0};
        if (!big.keys || !big.vals) {
            free(big.keys);
            free(big.vals);
            return -1;
        }
        for (size_t i = 0; i < ix->cap; i++)
            if (ix->keys[i]) {
                size_t j = slot(&big, ix->keys[i]);
                big.keys[j] = ix->keys[i];
                big.vals[j] = ix->vals[i];
                big.n++;
            }
        free(ix->keys);
        free(ix->vals);
        *ix = big;
    }
    size_t i = slot(ix, key);
    if (!ix->keys[i])
        ix->n++;
    ix->keys[i] = key;
    ix->vals[i] = val;
    return 0;
}

void vtm__index_free(vtm__index *ix)
{
    if (!ix)
        return;
    free(ix->keys);
    free(ix->vals);
    memset(ix, 0, sizeof *ix);
}

char *vtm__read_capped(const char *path, size_t max, size_t *len)
{
    struct stat sb;
    /* O_NONBLOCK: opening a FIFO that has no writer must not wait for one
     * (it then reads as empty); reads block again as usual */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return NULL;
    int bad = fstat(fd, &sb) != 0 ? errno : S_ISDIR(sb.st_mode) ? EISDIR : 0;
    if (!bad && fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK) != 0)
        bad = errno;
    if (bad) {
        int e = bad;
        close(fd);
        errno = e;
        return NULL;
    }
    FILE *f = fdopen(fd, "rb");
    if (!f) {
        int e = errno;
        close(fd);
        errno = e;
        return NULL;
    }
    size_t cap = 1 << 16, n = 0;
    char *buf = vtm__malloc(cap);
    int err = 0;
    while (buf) {
        n += fread(buf + n, 1, cap - n - 1, f);
        if (ferror(f)) {
            err = errno ? errno : EIO;
            break;
        }
        if (feof(f))
            break;
        if (n > max) { /* read with the cap: /dev/zero, a FIFO or a growing file stop here */
            err = EFBIG;
            break;
        }
        if (n + 1 >= cap) { /* grow to at most max + 2: room to see one byte too many */
            size_t nc = cap < max / 2 ? cap * 2 : max + 2;
            char *nb = nc > cap ? vtm__realloc(buf, nc) : NULL;
            if (!nb) {
                err = nc > cap ? ENOMEM : EFBIG;
                break;
            }
            buf = nb;
            cap = nc;
        }
    }
    fclose(f);
    if (!buf)
        err = ENOMEM;
    if (!err && n > max)
        err = EFBIG;
    if (err) {
        free(buf);
        errno = err;
        return NULL;
    }
    buf[n] = 0;
    *len = n;
    return buf;
}
