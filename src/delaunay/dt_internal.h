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

/* 24 bytes: half-edge ids are still 4t+i (shifts, not divisions by 3) without the
 * 4th slot being stored.  Caches of per-triangle data (the circumcircles of src/interp)
 * validate an entry by the slot's three vertices: the data is a function of those. */
struct vt__tri {
    uint32_t v[3]; /* CCW vertex ids (VT__INF for the infinite vertex) */
    int32_t n[3];  /* twin half-edge of half-edge 4t+i */
};

/* One frame of the depth-first cavity search: triangle t, entered through local
 * edge `base` (the root has base 2 and visits all three edges), k of nk visited. */
struct vt__frame {
    int32_t t;
    uint8_t base, k, nk;
};

/* Scratch of a cavity search (see vt__cavity below). */
struct vt__cavity {
    uint32_t *tri;           /* [ntri] the cavity, root first */
    struct vt__frame *stack; /* [cap] */
    int32_t *bnd;            /* [nb] boundary half-edges (inside the cavity), CCW */
    size_t ntri, nb, cap, cap_bnd;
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
    struct vt__cavity cv; /* cavity search scratch; cv.tri also holds the two new slots */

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

/*
 * Remembering stochastic visibility walk (Devillers, Pion, Teillaud 2002) from
 * triangle t (finite): cross any edge that has the target strictly on its right,
 * never back through the edge just crossed, trying the edges in a pseudo-random
 * order.  `side(dt, a, b, q)` is the exact orientation of the target against the edge
 * a -> b.  Returns a finite triangle containing the target (closed) or the infinite
 * triangle of a hull edge that sees it strictly; -1 after a safety bound that only a
 * broken mesh can reach (the walk is acyclic in a Delaunay triangulation:
 * Edelsbrunner 1990).  static inline so that each caller's predicate is inlined.
 */
typedef int (*vt__side_fn)(const struct vt_delaunay *dt, uint32_t a, uint32_t b, const void *q);

static inline int32_t vt__walk(const struct vt_delaunay *dt, int32_t t, vt__side_fn side,
                               const void *q)
{
    int32_t came = -1;
    size_t steps = 0, limit = 4 * dt->ntri + 64;
    uint32_t rnd = 0x9E3779B9u;
    for (;;) {
        const uint32_t *v = dt->tri[t].v;
        int32_t next = -1;
        int k, j0;
        rnd = rnd * 1664525u + 1013904223u;
        j0 = (int)(rnd >> 30) % 3;
        for (k = 0; k < 3; k++) {
            int j = (j0 + k) % 3;
            int32_t e = 4 * t + j;
            if (e == came)
                continue;
            if (side(dt, v[j], v[(j + 1) % 3], q) < 0) {
                next = vt__twin(dt, e);
                break;
            }
        }
        if (next < 0)
            return t;
        t = vt__tri_of(next);
        came = next;
        if (vt__tri_is_inf(dt, t))
            return t;
        if (++steps > limit)
            return -1;
    }
}

/*
 * A box that contains tile(v) - the Voronoi cell of site v within the hull of the
 * sites - in lattice units, rounded outward: box = { xmin, ymin, xmax, ymax }, each
 * within [INT32_MIN, INT32_MAX] (clamped).  O(degree of v), no allocation.  For
 * scans of the samples a site owns (voronoi.c says why it is a superset).  v must be
 * in the 2-D triangulation.
 */
void vt__tile_box(const struct vt_delaunay *dt, uint32_t v, int64_t box[4]);

/* Grow the cavity scratch to hold `n` triangles and n + 2 boundary edges. */
int vt__cavity_reserve(const struct vt_allocator *al, struct vt__cavity *cv, size_t n);
void vt__cavity_free(const struct vt_allocator *al, struct vt__cavity *cv);

/*
 * The cavity of a target: the triangles in conflict with it, grown depth first from
 * triangle t0 (which must be in conflict), visiting each triangle's edges CCW from
 * the edge it was entered by.  With exact predicates the cavity is a topological
 * disk without interior vertices - its dual graph is a tree - so no visited marks are
 * needed, each triangle is entered once, and the boundary half-edges come out in CCW
 * order, each starting where the previous one ends (a non-conflict neighbour along
 * two edges is just tested twice).  The neighbours of each cavity triangle are
 * prefetched together: in error-order insertion they are random memory.
 * @return VT_OK, VT_E_NOMEM, VT_E_CHECK (a cavity larger than the mesh or whose
 *         boundary is not ntri + 2 edges: a broken mesh).
 */
typedef int (*vt__conflict_fn)(const struct vt_delaunay *dt, int32_t t, const void *q);

static inline int vt__cavity(const struct vt_delaunay *dt, const struct vt_allocator *al,
                             int32_t t0, vt__conflict_fn conflict, const void *q,
                             struct vt__cavity *cv)
{
    size_t sp = 0;
    int r;
    if (cv->cap < 64 && (r = vt__cavity_reserve(al, cv, 64)) != VT_OK)
        return r;
    cv->ntri = cv->nb = 0;
    cv->tri[cv->ntri++] = (uint32_t)t0;
#if defined(__GNUC__)
    __builtin_prefetch(&dt->tri[dt->tri[t0].n[0] >> 2]);
    __builtin_prefetch(&dt->tri[dt->tri[t0].n[1] >> 2]);
    __builtin_prefetch(&dt->tri[dt->tri[t0].n[2] >> 2]);
#endif
    cv->stack[0].t = t0, cv->stack[0].base = 2, cv->stack[0].k = 0, cv->stack[0].nk = 3;
    sp = 1;
    while (sp) {
        struct vt__frame *f = &cv->stack[sp - 1];
        int32_t e, te, u;
        if (f->k == f->nk) {
            sp--;
            continue;
        }
        e = 4 * f->t + (f->base + 1 + f->k) % 3;
        f->k++;
        te = vt__twin(dt, e);
        u = vt__tri_of(te);
        if (cv->ntri + 3 > cv->cap || cv->nb + 1 > cv->cap_bnd) {
            if ((r = vt__cavity_reserve(al, cv, 2 * cv->cap)) != VT_OK)
                return r;
        }
        if (conflict(dt, u, q)) {
            if (cv->ntri >= dt->ntri)
                return VT_E_CHECK;
            cv->tri[cv->ntri++] = (uint32_t)u;
#if defined(__GNUC__)
            {
                const int32_t *n = dt->tri[u].n;
                __builtin_prefetch(&dt->tri[n[0] >> 2]);
                __builtin_prefetch(&dt->tri[n[1] >> 2]);
                __builtin_prefetch(&dt->tri[n[2] >> 2]);
            }
#endif
            cv->stack[sp].t = u, cv->stack[sp].base = (uint8_t)(te & 3);
            cv->stack[sp].k = 0, cv->stack[sp].nk = 2;
            sp++;
            continue;
        }
        cv->bnd[cv->nb++] = e;
    }
    return cv->nb == cv->ntri + 2 ? VT_OK : VT_E_CHECK;
}

/* vt__walk to the double-precision point (qx, qy) (already normalised with
 * vt__query_coord) from triangle `start` (-1 or infinite: the last inserted
 * triangle); -1 if degenerate or broken. */
int32_t vt__locate_q(const struct vt_delaunay *dt, double qx, double qy, int32_t start);

/* Canonical owner (nearest site, ties to the smallest (x, y)) of the normalised
 * query q, by descent from site v (which must be in the 2-D mesh). */
uint32_t vt__nearest_from(const struct vt_delaunay *dt, double qx, double qy, uint32_t v);

/* A live finite triangle incident to site v (or any live finite triangle if v is
 * VT_NO_SITE or pending); -1 if not 2-D. */
int32_t vt__start_tri(const struct vt_delaunay *dt, uint32_t v);

#endif
