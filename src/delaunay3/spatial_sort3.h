/* spatial_sort3.h - locality-preserving insertion order for 3-D batch insertion
 * (internal). */
#ifndef VT_DELAUNAY3_SPATIAL_SORT3_H
#define VT_DELAUNAY3_SPATIAL_SORT3_H

#include <stddef.h>
#include <stdint.h>

#include "common/alloc.h"

/*
 * BRIO order (Amenta, Choi, Rote 2003, "Incremental constructions con BRIO"): a point
 * joins round ctz(hash(x, y, z)) / 3 - rounds of ratio 1/8, capped so that the first
 * round still holds >= 64 points - rounds are inserted smallest first, and each round is
 * sorted along a 3-D
 * Hilbert curve (10 bits per axis over the points' bounding cube).  The rounds keep the
 * expected cavity sizes of a randomised insertion, the curve keeps walks short and
 * memory access local.  Both depend on positions only, so the order is deterministic.
 *   xyz   IN  [3*n] borrowed lattice coordinates.
 *   order OUT [n] a permutation of 0..n-1.
 * @return VT_OK, VT_E_NOMEM.
 */
int vt3__spatial_sort(const struct vt_allocator *al, const int32_t *xyz, size_t n, uint32_t *order);

/* Hilbert index of (x, y, z) on a 2^bits cube (coordinates < 2^bits, bits <= 10), by
 * Skilling's transpose method ("Programming the Hilbert curve", AIP Conf. Proc. 707,
 * 2004). */
uint32_t vt3__hilbert_key(uint32_t x, uint32_t y, uint32_t z, int bits);

#endif
