/*
 * dt_internal.h - the triangulation's data layout, shared by the delaunay module
 * and the modules built on it (voronoi, interp).  Not a public header.
 *
 * Flat half-edge mesh closed by a vertex at infinity (VT__INF): every hull edge a->b
 * has an infinite triangle (b, a, INF) on its outer side, so every half-edge has a
 * twin and the mesh is a triangulated sphere: with n sites there are 2n - 2 triangles
 * in all, 2n - 2 - h of them finite (h = sites on the hull boundary).
 *
 *   triangle t owns half-edges 4t, 4t+1, 4t+2 (4t+3 is unused):
 *
 *             v[2]
 *             /  ^
 *     he 4t+2/    \ he 4t+1        half-edge e = 4t+i goes from v[i] to v[(i+1)%3],
 *           v      \               with the triangle on its left (CCW); n[i] is its
 *        v[0] ----> v[1]           twin, the opposite half-edge in the neighbour.
 *             he 4t
 *
 * Vertices and twins of a triangle share one 32-byte record (half a cache line):
 * the encoder inserts sites in error order, i.e. at random places, and a separate
 * twin array would cost a second cache miss per visited triangle.  The 4-slot
 * numbering makes next/prev/tri_of shifts and masks instead of divisions by 3.
 *
 * Every slot in [0, ntri) is a live triangle: an insertion rewrites its cavity's
 * slots in place and appends two.  vedge[v] is an outgoing half-edge of site v, or -1
 * while v is pending (not yet in the 2-D triangulation).
 */
#ifndef VT_DELAUNAY_DT_INTERNAL_H
#define VT_DELAUNAY_DT_INTERNAL_H

#include <stdint.h>

#include "common/alloc.h"
#include "delaunay/predicates.h"
#include "voroterra/delaunay.h"

#define VT__INF UINT32_MAX

struct vt__tri {
    uint32_t v[4]; /* CCW vertex ids (VT__INF for the infinite vertex); v[3] unused */
    int32_t n[4];  /* twin half-edge of half-edge 4t+i; n[3] unused */
};

struct vt__boundary {
    uint32_t org, dst; /* boundary edge org -> dst, cavity on its left */
    int32_t out;       /* the twin half-edge outside the cavity */
};

struct vt_delaunay {
    struct vt_allocator al;
    struct vt__pt *pts; /* [npts] site positions by id */
    int32_t *vedge;     /* [npts] outgoing half-edge or -1 */
    size_t npts, cap_pts, cap_vedge;

    struct vt__tri *tri;  /* [ntri] */
    size_t ntri, cap_tri; /* ntri = slots in use */
    size_t nfinite;       /* live finite triangles */
    int32_t last_tri;     /* a live finite triangle: default start of walks */

    int is2d;
    uint32_t *pending; /* ids of sites waiting for a non-collinear triple */
    size_t npending, cap_pending;
    uint32_t *phash;  /* open-addressing set of pending ids keyed by position */
    size_t cap_phash; /* 0 or a power of two */
    int32_t hull_tri; /* an infinite triangle (start of hull traversals) */

    /* scratch of one insertion */
    struct vt__boundary *bnd;
    size_t cap_bnd;
    uint32_t *cav; /* cavity triangles (and the two new slots) */
    size_t cap_cav;
    struct vt__frame *stack;
    size_t cap_stack;

    /* Where the last successful insertion landed: 0 strictly inside the hull,
     * 1 on a hull edge (the hull keeps its shape), 2 outside (the hull grew).  The
     * sample sets of src/interp use it to decide what to rescan. */
    int last_kind;

    char errmsg[160];
};

static inline int32_t vt__he_next(int32_t e)
{
    return ((e & 3) == 2) ? e - 2 : e + 1;
}
static inline int32_t vt__he_prev(int32_t e)
{
    return ((e & 3) == 0) ? e + 2 : e - 1;
}
static inline int32_t vt__tri_of(int32_t e)
{
    return e >> 2;
}
/* Origin vertex and twin of half-edge e. */
static inline uint32_t vt__org(const struct vt_delaunay *dt, int32_t e)
{
    return dt->tri[e >> 2].v[e & 3];
}
static inline int32_t vt__twin(const struct vt_delaunay *dt, int32_t e)
{
    return dt->tri[e >> 2].n[e & 3];
}

static inline int vt__tri_is_inf(const struct vt_delaunay *dt, int32_t t)
{
    const uint32_t *v = dt->tri[t].v;
    return v[0] == VT__INF || v[1] == VT__INF || v[2] == VT__INF;
}

/* Next outgoing half-edge around the origin of e, counter-clockwise. */
static inline int32_t vt__he_rot_ccw(const struct vt_delaunay *dt, int32_t e)
{
    return vt__twin(dt, vt__he_prev(e));
}

/* Walk to the triangle containing the double-precision point (qx, qy) (already
 * normalised with vt__query_coord), starting at triangle `start` (or -1).  Returns a
 * finite triangle containing the point (closed), or an infinite triangle whose hull
 * edge has the point strictly on its outer side.  Returns -1 if degenerate. */
int32_t vt__locate_q(const struct vt_delaunay *dt, double qx, double qy, int32_t start);

/* Canonical owner (nearest site, ties to the smallest (x, y)) of the normalised
 * query q, by descent from site v (which must be in the 2-D mesh). */
uint32_t vt__nearest_from(const struct vt_delaunay *dt, double qx, double qy, uint32_t v);

/* A live finite triangle incident to site v (or any live finite triangle if v is
 * VT_NO_SITE or pending); -1 if not 2-D. */
int32_t vt__start_tri(const struct vt_delaunay *dt, uint32_t v);

#endif
