/* alloc.c - allocator plumbing.  The library never calls malloc directly so that
 * callers (and the tests that fail the Nth allocation) control every byte. */
#define _DEFAULT_SOURCE /* madvise */
#include "common/alloc.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif
#if defined(__GLIBC__)
#include <malloc.h>
#endif

static void *default_alloc(void *opaque, size_t size)
{
    (void)opaque;
    return malloc(size);
}

/* glibc raises its mmap threshold to the size of every large mmapped block that is
 * freed (mallopt(3), M_MMAP_THRESHOLD); arrays that grow past their size afterwards
 * are copied within its heap instead of remapped, and every old copy stays a resident
 * hole: Crater Lake refined to zero error peaked at 35-36.5 MB instead of 30.8 after
 * the hierarchy freed a 0.6 MB temporary of its creation and, later, the feed's 1.2 MB.
 * So a large block is first shrunk to nothing (glibc remaps it to one page): the chunk
 * then freed is small and leaves the threshold alone. */
void vt__free_block(void *ptr)
{
#if defined(__GLIBC__)
    if (ptr && malloc_usable_size(ptr) >= ((size_t)128 << 10)) {
        void *small = realloc(ptr, 1);
        if (small)
            ptr = small;
    }
#endif
    free(ptr);
}

static void default_free(void *opaque, void *ptr)
{
    (void)opaque;
    vt__free_block(ptr);
}

static void *default_realloc(void *opaque, void *ptr, size_t size)
{
    (void)opaque;
    return realloc(ptr, size);
}

void vt__allocator_init(struct vt_allocator *dst, const struct vt_allocator *src)
{
    if (src && src->alloc && src->free) {
        *dst = *src;
    } else {
        dst->alloc = default_alloc;
        dst->free = default_free;
        dst->realloc = default_realloc;
        dst->opaque = NULL;
    }
}

void *vt__alloc(const struct vt_allocator *al, size_t size)
{
    return al->alloc(al->opaque, size ? size : 1);
}

void vt__free(const struct vt_allocator *al, void *ptr)
{
    if (ptr)
        al->free(al->opaque, ptr);
}

int vt__mul_ok(size_t n, size_t elem, size_t *out)
{
    if (elem && n > SIZE_MAX / elem) {
        *out = SIZE_MAX;
        return 0;
    }
    *out = n * elem;
    return 1;
}

int vt__grow(const struct vt_allocator *al, void **ptr, size_t *cap, size_t need, size_t elem)
{
    size_t ncap, bytes, old_bytes;
    void *p;

    if (need <= *cap)
        return VT_OK;
    ncap = *cap + *cap / 2;
    if (ncap < need)
        ncap = need;
    if (ncap < 16)
        ncap = 16;
    if (!vt__mul_ok(ncap, elem, &bytes))
        return VT_E_NOMEM;
    if (al->realloc && *ptr) {
        p = al->realloc(al->opaque, *ptr, bytes);
        if (!p)
            return VT_E_NOMEM;
        *ptr = p;
        *cap = ncap;
        return VT_OK;
    }
    p = vt__alloc(al, bytes);
    if (!p)
        return VT_E_NOMEM;
    if (*ptr) {
        vt__mul_ok(*cap, elem, &old_bytes);
        memcpy(p, *ptr, old_bytes);
        vt__free(al, *ptr);
    }
    *ptr = p;
    *cap = ncap;
    return VT_OK;
}

#if defined(__linux__) &&                                                                          \
    (defined(MADV_POPULATE_WRITE) || defined(MADV_HUGEPAGE) || defined(MADV_DONTNEED))
/* madvise(advice) over the whole units of a block of at least min bytes that came from
 * the default allocator (a caller's allocator is left alone); advice only, a failure
 * (an older kernel) changes nothing. */
static void advise(const struct vt_allocator *al, void *ptr, size_t bytes, size_t min,
                   uintptr_t unit, int advice)
{
    uintptr_t a, b;
    if (!ptr || al->alloc != default_alloc || bytes < min)
        return;
    a = ((uintptr_t)ptr + unit - 1) & ~(unit - 1);
    b = ((uintptr_t)ptr + bytes) & ~(unit - 1);
    if (b > a)
        (void)madvise((void *)a, b - a, advice);
}
#endif

void vt__prefault(const struct vt_allocator *al, void *ptr, size_t bytes)
{
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
    advise(al, ptr, bytes, (size_t)256 << 10, 4096, MADV_POPULATE_WRITE);
#else
    (void)al, (void)ptr, (void)bytes;
#endif
}

void vt__release(const struct vt_allocator *al, void *ptr, size_t keep, size_t bytes)
{
#if defined(__linux__) && defined(MADV_DONTNEED)
    if (ptr && keep < bytes)
        advise(al, (char *)ptr + keep, bytes - keep, (size_t)64 << 10, 4096, MADV_DONTNEED);
#else
    (void)al, (void)ptr, (void)keep, (void)bytes;
#endif
}

void vt__release_heap(const struct vt_allocator *al)
{
#if defined(__GLIBC__)
    if (al->alloc == default_alloc)
        (void)malloc_trim(0);
#else
    (void)al;
#endif
}

void vt__advise_huge(const struct vt_allocator *al, void *ptr, size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    advise(al, ptr, bytes, (size_t)64 << 20, (uintptr_t)2 << 20, MADV_HUGEPAGE);
#else
    (void)al, (void)ptr, (void)bytes;
#endif
}
