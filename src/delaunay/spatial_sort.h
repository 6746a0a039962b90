/* spatial_sort.h - locality-preserving insertion order for batch insertion (internal). */
#ifndef VT_DELAUNAY_SPATIAL_SORT_H
#define VT_DELAUNAY_SPATIAL_SORT_H

#include <stddef.h>
#include <stdint.h>

#include "common/alloc.h"
#include "delaunay/predicates.h"

/*
 * BRIO order (Amenta, Choi, Rote 2003, "Incremental constructions con BRIO"): points
 * are split into rounds of geometrically growing size - a point goes to round
 * ctz(hash(x, y)), capped - and each round is sorted along a Hilbert curve.  Inserting
 * round by round keeps the expected cavity sizes of randomised insertion while the
 * Hilbert order keeps point location walks short and memory access local.  Both the
 * rounds and the curve depend on positions only, so the order is deterministic.
 *   xy    IN  [2*n] borrowed lattice coordinates x0, y0, x1, y1, ...
 *   order OUT [n] a permutation of 0..n-1.
 * @return VT_OK, VT_E_NOMEM.
 */
int vt__spatial_sort(const struct vt_allocator *al, const int32_t *xy, size_t n, uint32_t *order);

/* Hilbert index of (x, y) on a 2^bits x 2^bits grid (x, y < 2^bits, bits <= 16). */
uint32_t vt__hilbert_key(uint32_t x, uint32_t y, int bits);

#endif
