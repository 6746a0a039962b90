/*
 * poly3.h - convex polyhedra by half-space clipping (internal): the Voronoi cells of
 * voronoi3.c and the Sibson cells of src/interp/sibson3.c.
 *
 * A polyhedron is a vertex array and a list of faces, each a cycle of vertex indices,
 * counter-clockwise seen from outside, with the plane n . x <= k that made it and a tag
 * (the neighbour site of a bisector face, VT_NO_SITE3 for hull and box faces).
 * Coordinates are doubles in a frame chosen by the caller (centred on the cell's site,
 * so that the bisector planes are exact).  Clipping classifies vertices by the sign of
 * n . x - k as computed, values within 2^-46 of their terms counting as zero; a
 * vertex on the plane stays and no intersection is made there, so that vertices where
 * more than three planes meet are not split by rounding, and on lattices (where every
 * value is exact) cells come out with their exact combinatorics.  This is
 * construction, not a predicate: the topology of the Delaunay structure is decided
 * exactly elsewhere.
 */
#ifndef VT_DELAUNAY3_POLY3_H
#define VT_DELAUNAY3_POLY3_H

#include <stddef.h>
#include <stdint.h>

#include "common/alloc.h"

struct vt3__poly {
    double *v; /* [3*nv] */
    size_t nv, cap_v;
    uint32_t *fv; /* face cycles, concatenated */
    size_t nfv, cap_fv;
    uint32_t *fs; /* [nf+1] starts into fv */
    uint32_t *tag;
    double *pl; /* [4*nf] n, k */
    size_t nf, cap_f;

    /* scratch of one clip (the next polyhedron is built here, then swapped in) */
    double *v2;
    size_t cap_v2;
    uint32_t *fv2, *fs2, *tag2;
    double *pl2;
    size_t cap_fv2, cap_f2;
    double *d;     /* [nv] signed distances */
    uint32_t *map; /* [nv] old -> new vertex */
    size_t cap_d;
    uint64_t *ek; /* edge memo: key, value in ev */
    uint32_t *ev;
    size_t cap_e;
    uint32_t *cap_list; /* the new vertices on the plane */
    size_t cap_cl;
    void *ang; /* [cap_ang] angle sort scratch */
    size_t cap_ang;
};

/* Zero-initialise the struct before the first use; free with vt3__poly_free. */
void vt3__poly_free(const struct vt_allocator *al, struct vt3__poly *p);

/* The box lo <= x <= hi (6 faces, tag `tag`).  @return VT_OK, VT_E_NOMEM. */
int vt3__poly_box(const struct vt_allocator *al, struct vt3__poly *p, const double lo[3],
                  const double hi[3], uint32_t tag);

/* Copy src into dst.  @return VT_OK, VT_E_NOMEM. */
int vt3__poly_copy(const struct vt_allocator *al, struct vt3__poly *dst,
                   const struct vt3__poly *src);

/* Keep the part n . x <= k; the new face gets `tag`.  An empty result has nf = 0.
 * @return VT_OK, VT_E_NOMEM. */
int vt3__poly_clip(const struct vt_allocator *al, struct vt3__poly *p, const double n[3], double k,
                   uint32_t tag);

/* Volume (divergence theorem over fans from each face's first vertex). */
double vt3__poly_volume(const struct vt3__poly *p);

/* Axis-aligned bounding box of the referenced vertices; 0 if empty. */
int vt3__poly_bbox(const struct vt3__poly *p, double lo[3], double hi[3]);

#endif
