/*
 * feed.c - a change set evaluated while it is still being found (see feed.h).
 *
 * The producer publishes the item count with release order after writing the items;
 * a claim reads it with acquire order under the feed's mutex, so a claimed block's
 * items are complete.  Claims are a few per thousand samples: a mutex is cheap here
 * and keeps the block list simple.  Each block's "done" flag is released by its
 * worker after writing its results and acquired by the digesting thread.
 */
#include "encoder/feed.h"

#include <pthread.h>
#include <stdatomic.h>
#include <string.h>

#include "common/alloc.h"
#include "common/annotate.h"

struct block {
    size_t begin, end;
    atomic_int done;
};

struct vt__feed {
    struct vt_allocator al;
    uint32_t *items;
    size_t cap, block;
    uint32_t w;
    atomic_size_t count;   /* items published */
    atomic_int closed;     /* the producer appends no more */
    pthread_mutex_t mu;    /* guards next, cancelled and the block list's growth */
    size_t next;           /* the first item no block holds */
    atomic_size_t claimed; /* = next, for the lock-free test */
    int cancelled;
    struct block *blocks; /* [cap / block + 2]: all blocks but the last hold >= block items */
    atomic_size_t nb;
};

int vt__feed_create(const struct vt_allocator *al, size_t cap, uint32_t w, size_t block,
                    struct vt__feed **out)
{
    struct vt__feed *f;
    struct vt_allocator a;
    size_t i, nbmax = cap / (block ? block : 1) + 2;
    *out = NULL;
    vt__allocator_init(&a, al);
    if (!(f = vt__alloc(&a, sizeof *f)))
        return VT_E_NOMEM;
    memset(f, 0, sizeof *f);
    f->al = a, f->cap = cap, f->block = block ? block : 1, f->w = w ? w : 1;
    f->items = vt__alloc(&a, (cap + 1) * sizeof *f->items);
    f->blocks = vt__alloc(&a, nbmax * sizeof *f->blocks);
    if (!f->items || !f->blocks) {
        vt__free(&a, f->items);
        vt__free(&a, f->blocks);
        vt__free(&a, f);
        return VT_E_NOMEM;
    }
    for (i = 0; i < nbmax; i++) {
        atomic_init(&f->blocks[i].done, 0);
        VT__ATOMIC_VARIABLE(&f->blocks[i].done, sizeof f->blocks[i].done);
    }
    atomic_init(&f->count, 0);
    atomic_init(&f->closed, 0);
    atomic_init(&f->nb, 0);
    atomic_init(&f->claimed, 0);
    VT__ATOMIC_VARIABLE(&f->claimed, sizeof f->claimed);
    VT__ATOMIC_VARIABLE(&f->count, sizeof f->count);
    VT__ATOMIC_VARIABLE(&f->closed, sizeof f->closed);
    VT__ATOMIC_VARIABLE(&f->nb, sizeof f->nb);
    pthread_mutex_init(&f->mu, NULL);
    *out = f;
    return VT_OK;
}

void vt__feed_destroy(struct vt__feed *f)
{
    struct vt_allocator a;
    if (!f)
        return;
    a = f->al;
    pthread_mutex_destroy(&f->mu);
    vt__free(&a, f->items);
    vt__free(&a, f->blocks);
    vt__free(&a, f);
}

void vt__feed_reset(struct vt__feed *f)
{
    size_t i, nb = atomic_load_explicit(&f->nb, memory_order_relaxed);
    for (i = 0; i < nb; i++)
        atomic_store_explicit(&f->blocks[i].done, 0, memory_order_relaxed);
    atomic_store_explicit(&f->nb, 0, memory_order_relaxed);
    atomic_store_explicit(&f->count, 0, memory_order_relaxed);
    atomic_store_explicit(&f->closed, 0, memory_order_relaxed);
    f->next = 0, f->cancelled = 0;
    atomic_store_explicit(&f->claimed, 0, memory_order_relaxed);
}

void vt__feed_append(struct vt__feed *f, const uint32_t *ks, size_t n)
{
    size_t c = atomic_load_explicit(&f->count, memory_order_relaxed);
    if (n > f->cap - c)
        n = f->cap - c; /* cannot happen: the feed holds every sample */
    memcpy(f->items + c, ks, n * sizeof *ks);
    VT__HAPPENS_BEFORE(&f->count);
    atomic_store_explicit(&f->count, c + n, memory_order_release);
}

void vt__feed_close(struct vt__feed *f)
{
    VT__HAPPENS_BEFORE(&f->count);
    atomic_store_explicit(&f->closed, 1, memory_order_release);
}

void vt__feed_cancel(struct vt__feed *f)
{
    pthread_mutex_lock(&f->mu);
    f->cancelled = 1;
    pthread_mutex_unlock(&f->mu);
}

size_t vt__rows_cut(const uint32_t *ks, size_t start, size_t n, uint32_t w, size_t block)
{
    size_t j, row_end;
    if (n - start < block)
        return n;
    j = start + block - 1, row_end = ((size_t)ks[j] / w + 1) * w;
    for (j++; j < n && ks[j] < row_end; j++)
        ;
    return j;
}

int vt__feed_claim(struct vt__feed *f, size_t *b)
{
    size_t start, avail, end, nb;
    int closed, r = 1;
    /* nothing to take yet (a full block not published, the producer not done): say so
     * without the lock - waiting claimers must not slow the producer's core */
    if (!atomic_load_explicit(&f->closed, memory_order_acquire) &&
        atomic_load_explicit(&f->count, memory_order_acquire) <
            atomic_load_explicit(&f->claimed, memory_order_relaxed) + f->block)
        return 0;
    pthread_mutex_lock(&f->mu);
    /* closed first: once it reads 1, the count read after it is final */
    closed = atomic_load_explicit(&f->closed, memory_order_acquire);
    avail = atomic_load_explicit(&f->count, memory_order_acquire);
    VT__HAPPENS_AFTER(&f->count);
    start = f->next;
    if (f->cancelled) {
        r = -1;
    } else if (avail - start >= f->block || (closed && avail > start)) {
        end = vt__rows_cut(f->items, start, avail, f->w, f->block); /* published rows are whole */
    } else {
        r = closed ? -1 : 0;
    }
    if (r == 1) {
        nb = atomic_load_explicit(&f->nb, memory_order_relaxed);
        f->blocks[nb].begin = start, f->blocks[nb].end = end;
        f->next = end;
        atomic_store_explicit(&f->claimed, end, memory_order_relaxed);
        *b = nb;
        VT__HAPPENS_BEFORE(&f->nb);
        atomic_store_explicit(&f->nb, nb + 1, memory_order_release);
    }
    pthread_mutex_unlock(&f->mu);
    return r;
}

void vt__feed_range(const struct vt__feed *f, size_t b, size_t *begin, size_t *end)
{
    *begin = f->blocks[b].begin, *end = f->blocks[b].end;
}

const uint32_t *vt__feed_items(const struct vt__feed *f)
{
    return f->items;
}

size_t vt__feed_blocks(struct vt__feed *f)
{
    /* acquire: the entries below it were written before its release */
    size_t nb = atomic_load_explicit(&f->nb, memory_order_acquire);
    VT__HAPPENS_AFTER(&f->nb);
    return nb;
}

size_t vt__feed_count(struct vt__feed *f)
{
    return atomic_load_explicit(&f->count, memory_order_acquire);
}

void vt__feed_done(struct vt__feed *f, size_t b)
{
    VT__HAPPENS_BEFORE(&f->blocks[b].done);
    atomic_store_explicit(&f->blocks[b].done, 1, memory_order_release);
}

int vt__feed_is_done(const struct vt__feed *f, size_t b)
{
    if (!atomic_load_explicit(&f->blocks[b].done, memory_order_acquire))
        return 0;
    VT__HAPPENS_AFTER(&f->blocks[b].done);
    return 1;
}
