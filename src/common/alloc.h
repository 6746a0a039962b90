/* alloc.h - allocation through the caller's vt_allocator (internal). */
#ifndef VT_COMMON_ALLOC_H
#define VT_COMMON_ALLOC_H

#include <stddef.h>
#include "voroterra/status.h"

/* Resolve a possibly NULL user allocator into a usable one (malloc/free). */
void vt__allocator_init(struct vt_allocator *dst, const struct vt_allocator *src);
void *vt__alloc(const struct vt_allocator *al, size_t size);
void vt__free(const struct vt_allocator *al, void *ptr);
/* free() of a malloc'ed block that leaves glibc's mmap threshold alone (see
 * default_free in alloc.c): for the io module's arrays, which the caller frees. */
void vt__free_block(void *ptr);
/* Grow an array to hold at least `need` elements of `elem` bytes.  *cap is updated;
 * the contents are preserved.  Returns VT_OK or VT_E_NOMEM (the old block stays valid).
 * Growth is by 1.5x so repeated single insertions stay amortised O(1) without the
 * 2x slack of doubling (the Delaunay memory target is per site). */
int vt__grow(const struct vt_allocator *al, void **ptr, size_t *cap, size_t need, size_t elem);
/* Ask for transparent huge pages over a large block (>= 64 MB) that came from the
 * default allocator (Linux madvise(MADV_HUGEPAGE) on its 2 MB-aligned interior; a
 * caller's allocator is left alone).  For arrays touched at random, such as the 3-D
 * tetrahedra: one fault per 2 MB instead of per 4 kB, and far fewer TLB misses.  Pure
 * advice - nothing changes if the kernel declines. */
void vt__advise_huge(const struct vt_allocator *al, void *ptr, size_t bytes);
/* Fault in the pages of a block (>= 256 kB, from the default allocator) in one call
 * (Linux madvise(MADV_POPULATE_WRITE)) instead of one trap per 4 kB page at first
 * touch - a trap costs microseconds in a VM.  For arrays the caller fills right away
 * (the per-sample arrays of a hierarchy).  Pure advice, like vt__advise_huge. */
void vt__prefault(const struct vt_allocator *al, void *ptr, size_t bytes);
/* The bytes of a block (from the default allocator) past its first `keep` of `bytes`
 * hold nothing that is needed: give their whole pages back to the system (Linux
 * madvise(MADV_DONTNEED); they read as zeros if touched again).  For scratch arrays
 * whose high-water mark is long past: the block and its capacity stay as they are, so
 * nothing can fail.  Advice only, for tails of at least 64 kB. */
void vt__release(const struct vt_allocator *al, void *ptr, size_t keep, size_t bytes);

/* The default allocator's free heap pages go back to the system (glibc: malloc_trim,
 * which also gives back whole free pages inside its heap, not just its top): the
 * small arrays that outgrew the heap leave holes there.  A caller's allocator is left
 * alone; advice only. */
void vt__release_heap(const struct vt_allocator *al);
/* n * elem without overflow; returns 0 (and sets *out to SIZE_MAX) on overflow. */
int vt__mul_ok(size_t n, size_t elem, size_t *out);

#endif
