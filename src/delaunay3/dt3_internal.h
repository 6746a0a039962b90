/*
 * dt3_internal.h - the tetrahedralisation's data layout, shared by the delaunay3
 * module and the modules built on it (voronoi3, sibson3).  Not a public header.
 *
 * Flat tetrahedron array closed by a vertex at infinity (VT3__INF): every hull triangle
 * (a, b, c) has an infinite tetrahedron (a, b, c, INF) on its outer side, so every face
 * has a neighbour and the complex is a triangulated 3-sphere: V - E + F - T = 0 with
 * V = sites + 1 and F = 2T.  Insertion outside the hull is then the same operation as
 * inside.
 *
 *   tetrahedron t = { v[4], n[4] } (32 bytes, half a cache line):
 *
 *              v3                 v[i]  vertex ids; the finite ones positively oriented,
 *             /|\                       orient3d(v0, v1, v2, v3) > 0.  An infinite
 *            / | \                      tetrahedron keeps INF in v[3], its finite face
 *           /  |  \                     (v0, v1, v2) seen from outside CCW: the outer
 *         v0---|---v2                   side is orient3d(v0, v1, v2, .) > 0.
 *           \  |  /                 n[i]  the neighbour across face i (the face opposite
 *            \ | /                        v[i]) as 4 u + j, where face j of u is the same
 *             \|/                         triangle: tet[u].n[j] == 4 t + i.
 *              v1
 *
 * Replacing v[i] of a positively oriented tetrahedron by a point on the same side of
 * face i keeps the orientation; the insertion builds every new tetrahedron that way,
 * which also keeps INF in slot 3.
 *
 * Slots: a cavity's slots are reused by the tetrahedra that replace it; surplus slots go
 * to a stack of free slots (v[0] = VT3__FREE) - an array rather than a list threaded
 * through the slots, so taking one is not a chain of cache misses.  During one insertion the top
 * bit of v[0] marks "in the cavity" and the top bit of v[1] "tested, not in conflict"
 * (cleared before the insertion returns), and vtet[] of the cavity's boundary vertices
 * holds VT3__LFLAG | a local id (rewritten before it returns); that is why site ids stay
 * below 2^31 - 2 and there are at most 2^30 tetrahedra.
 * vtet[s] is a live tetrahedron incident to site s (VT3__NONE while s is pending).
 */
#ifndef VT_DELAUNAY3_DT3_INTERNAL_H
#define VT_DELAUNAY3_DT3_INTERNAL_H

#include <stdint.h>

#include "common/alloc.h"
#include "delaunay3/predicates3.h"
#include "voroterra/delaunay3.h"

#define VT3__INF 0x7FFFFFFFu
#define VT3__FREE 0x7FFFFFFEu
#define VT3__MARK 0x80000000u
#define VT3__NONE UINT32_MAX
#define VT3__MAX_SITES 0x7FFFFFF0u
#define VT3__MAX_TETS ((size_t)1 << 30)
#define VT3__LFLAG 0x80000000u /* vtet[v] during an insertion: local boundary vertex id */

struct vt3__tet {
    uint32_t v[4];
    uint32_t n[4];
};

/* One boundary face of a cavity: the new tetrahedron's vertices (the cavity
 * tetrahedron u's with v[f] replaced by the new site), its face f, the neighbour outside
 * and, once matched, its neighbours among the new tetrahedra (4 * index + face). */
struct vt3__bface {
    uint32_t v[4];
    uint32_t out;
    uint32_t f;
    uint32_t link[4];
    uint32_t lid[3]; /* local ids of the boundary triangle's vertices, in cyclic order */
};

struct vt_delaunay3 {
    struct vt_allocator al;
    struct vt3__pt *pts; /* [npts] site positions by id */
    uint32_t *vtet;      /* [npts] an incident tetrahedron or VT3__NONE */
    size_t npts, cap_pts, cap_vtet;

    struct vt3__tet *tet; /* [ntet] slots (live or free) */
    size_t ntet, cap_tet; /* slots in use */
    uint32_t *freel;      /* [nfree] free slots, a stack */
    size_t nfree, cap_free;
    size_t nfinite, ninf; /* live finite / infinite tetrahedra */
    uint32_t last_tet;    /* a live finite tetrahedron: default start of walks */

    int is3d;
    uint32_t *pending; /* ids of sites waiting for a non-coplanar quadruple */
    size_t npending, cap_pending;
    uint32_t *phash;  /* open-addressing set of pending ids keyed by position */
    size_t cap_phash; /* 0 or a power of two */
    size_t pc;        /* index in pending of a site not collinear with the first two,
                         or SIZE_MAX */

    /* scratch of one insertion */
    uint32_t *cav; /* cavity tetrahedra */
    size_t cap_cav;
    uint32_t *outl; /* tested, not in conflict */
    size_t cap_outl;
    struct vt3__bface *bnd;
    size_t cap_bnd;
    uint32_t *slot; /* [nb] the slot of each new tetrahedron */
    size_t cap_slot;
    uint32_t *lvert, *lold; /* local boundary vertex ids: vertex, its vtet before */
    size_t cap_lv;
    uint32_t *ltab; /* [cap_ltab] directed boundary edges by local ids, all 0 between
                       insertions */
    size_t cap_ltab;

    char errmsg[160];
};

static inline int vt3__is_inf(const struct vt_delaunay3 *dt, uint32_t t)
{
    return dt->tet[t].v[3] == VT3__INF;
}

/* A live finite tetrahedron incident to site v (or any live finite one for VT3__NONE or
 * a pending site); VT3__NONE if not 3-D. */
uint32_t vt3__start_tet(const struct vt_delaunay3 *dt, uint32_t v);

/* Visibility walk towards the query q from tetrahedron `start` (VT3__NONE: the last
 * one); returns a finite tetrahedron containing q (closed) or an infinite one whose
 * hull triangle sees q strictly, or VT3__NONE after a safety bound only a broken mesh
 * can reach.  q normalised by vt3__query_check. */
uint32_t vt3__locate_q(const struct vt_delaunay3 *dt, struct vt3__q q, uint32_t start);

/*
 * The star of a site: every tetrahedron incident to it, found by crossing the faces that
 * contain the site, from vtet[v].  Scratch owned by the caller (zero-initialise; free
 * with vt3__star_free).  @return VT_OK, VT_E_NOMEM, VT_E_CHECK (runaway: broken mesh).
 */
struct vt3__star {
    uint32_t *tets;
    size_t n, cap;
    uint64_t *set; /* open addressing: stamp << 32 | tet */
    size_t cap_set;
    uint32_t stamp;
};
int vt3__star(const struct vt_delaunay3 *dt, const struct vt_allocator *al, uint32_t v,
              struct vt3__star *s);
void vt3__star_free(const struct vt_allocator *al, struct vt3__star *s);

/* Canonical owner of the normalised query q (nearest site, ties to the smallest
 * (x, y, z)), by greedy descent from site v.  @return VT_OK, VT_E_NOMEM, VT_E_CHECK. */
int vt3__nearest_from(const struct vt_delaunay3 *dt, const struct vt_allocator *al,
                      struct vt3__star *s, struct vt3__q q, uint32_t v, uint32_t *out);

#endif
