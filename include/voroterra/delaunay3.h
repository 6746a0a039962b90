/*
 * voroterra/delaunay3.h - exact, dynamic, canonical 3-D Delaunay tetrahedralisation.
 *
 * The 3-D counterpart of voroterra/delaunay.h.  Sites live on an integer lattice:
 * x, y, z in [0, VT_COORD3_MAX] = [0, 2^20 - 1].  With every coordinate difference
 * below 2^20 in magnitude (docs/DELAUNAY3.md, src/delaunay3/predicates3.h):
 *   orient3d : 2x2 minors < 2^41, three products < 2^61 each, sum < 2^63  -> int64
 *   insphere : 3x3 minors < 2^63 (int64), lifts < 2^42, four products
 *              < 2^105 each, sum < 2^107                                 -> __int128
 *   the coplanar in-circle test of hull facets                          < 2^127
 * so the exact fallbacks can never overflow for accepted coordinates.  insphere is
 * first evaluated in double precision with a proven error bound.
 *
 * Ties (five cospherical sites - every cube of a lattice) are broken by a symbolic
 * perturbation of the lift keyed on the lattice position only (Edelsbrunner & Mücke's
 * Simulation of Simplicity, in the form of Devillers & Teillaud 2011), so a given
 * point set always yields the same tetrahedralisation whatever the insertion order.
 *
 * Sites are numbered 0, 1, 2, ... in insertion order (batch insertion: in the batch's
 * internal spatial order, reported through its `ids` output).  Until four
 * non-coplanar sites exist the sites are kept aside ("pending") and geometric queries
 * return VT_E_DEGENERATE.
 *
 * Orientation: orient3d(a, b, c, d) = det[b - a; c - a; d - a], positive for a
 * right-handed tetrahedron (a = 0, b = e1, c = e2, d = e3).  Every reported
 * tetrahedron is positively oriented; every reported hull triangle (a, b, c) has its
 * outward normal along (b - a) x (c - a).
 *
 * Limits: at most 2^30 tetrahedra (about 1.5e8 sites).
 *
 * Thread-safety: a handle may be read (queries, iteration, check) from several
 * threads at once; any insertion needs exclusive access.
 */
#ifndef VOROTERRA_DELAUNAY3_H
#define VOROTERRA_DELAUNAY3_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "voroterra/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Accepted lattice coordinates: 0 <= x, y, z <= VT_COORD3_MAX (20 bits). */
#define VT_COORD3_BITS 20
#define VT_COORD3_MAX 1048575
/* "No hint" / "no site" (the same value as VT_NO_SITE of delaunay.h). */
#define VT_NO_SITE3 UINT32_MAX

typedef struct vt_delaunay3 vt_delaunay3;

/* Where a located point lies (vt_delaunay3_locate). */
enum vt_location3 {
    VT_LOC3_INSIDE = 0, /* strictly inside a tetrahedron */
    VT_LOC3_FACE = 1,   /* in the relative interior of a triangle (inner or hull) */
    VT_LOC3_EDGE = 2,   /* in the relative interior of an edge */
    VT_LOC3_VERTEX = 3, /* exactly at a site */
    VT_LOC3_OUTSIDE = 4 /* outside the convex hull */
};

/*
 * Create an empty tetrahedralisation.
 *   expected_sites IN  capacity hint (0 = none); it only avoids reallocations.
 *   alloc          IN  optional allocator (copied; NULL = malloc/realloc/free).
 *   out            OUT the new handle; destroy with vt_delaunay3_destroy().
 * @return VT_OK, VT_E_INVALID (out is NULL), VT_E_NOMEM.
 */
VT_API int vt_delaunay3_create(size_t expected_sites, const struct vt_allocator *alloc,
                               vt_delaunay3 **out);

/* Free a tetrahedralisation; accepts NULL. */
VT_API void vt_delaunay3_destroy(vt_delaunay3 *dt);

/*
 * Insert one site.
 *   x, y, z IN  lattice coordinates in [0, VT_COORD3_MAX].
 *   hint    IN  a site near the point where the point-location walk starts, or
 *               VT_NO_SITE3 (start from the last created tetrahedron).
 *   id      OUT (may be NULL) the new site's id; for VT_E_DUPLICATE, the id of the
 *               existing site at (x, y, z).
 * @return VT_OK, VT_E_RANGE, VT_E_DUPLICATE (nothing changed), VT_E_NOMEM (nothing
 *         changed), VT_E_INVALID (dt NULL or hint not a site), VT_E_CHECK (a broken
 *         mesh was detected; nothing changed).
 */
VT_API int vt_delaunay3_insert(vt_delaunay3 *dt, int32_t x, int32_t y, int32_t z, uint32_t hint,
                               uint32_t *id);

/*
 * Insert many sites in a locality-preserving order (BRIO rounds, Hilbert order
 * inside each round; the order depends on positions only).
 *   n      IN  number of points.
 *   xyz    IN  [3*n] borrowed: x0, y0, z0, x1, y1, z1, ...
 *   ids    OUT [n] (may be NULL): for each input point the id of its site.  The new
 *              distinct sites get consecutive ids count..count+k-1 in insertion order,
 *              a function of the positions only.  Input points equal to an earlier
 *              input point or an existing site are merged: they get that site's id
 *              and are counted in *nduplicates.
 *   nduplicates OUT (may be NULL) number of merged input points.
 * @return VT_OK, VT_E_RANGE (nothing inserted; vt_delaunay3_errmsg names the point),
 *         VT_E_NOMEM or VT_E_CHECK (the sites inserted so far stay, with their ids
 *         set; the others get VT_NO_SITE3), VT_E_INVALID.
 */
VT_API int vt_delaunay3_insert_batch(vt_delaunay3 *dt, size_t n, const int32_t *xyz, uint32_t *ids,
                                     size_t *nduplicates);

/* Number of sites (including pending ones). */
VT_API size_t vt_delaunay3_site_count(const vt_delaunay3 *dt);
/* Number of finite tetrahedra (0 while degenerate). */
VT_API size_t vt_delaunay3_tet_count(const vt_delaunay3 *dt);
/* Number of hull triangles (0 while degenerate). */
VT_API size_t vt_delaunay3_hull_count(const vt_delaunay3 *dt);
/* True once four non-coplanar sites exist. */
VT_API bool vt_delaunay3_is_3d(const vt_delaunay3 *dt);

/* Lattice position of a site: xyz OUT [3].  @return VT_OK, VT_E_NOT_FOUND. */
VT_API int vt_delaunay3_site(const vt_delaunay3 *dt, uint32_t id, int32_t xyz[3]);

/*
 * Copy the finite tetrahedra as positively oriented site-id quadruples.
 *   tet OUT [4*cap].  *count OUT number of tetrahedra (always set).
 * @return VT_OK, VT_E_INVALID, VT_E_DST_TOO_SMALL (cap < count; nothing written).
 */
VT_API int vt_delaunay3_tets(const vt_delaunay3 *dt, uint32_t *tet, size_t cap, size_t *count);

/*
 * Copy the hull triangles (a, b, c), outward normal along (b - a) x (c - a).  Coplanar
 * hull sites are vertices of the hull triangulation.
 *   tri OUT [3*cap].  *count OUT number of triangles (always set).
 * @return VT_OK, VT_E_INVALID, VT_E_DST_TOO_SMALL (nothing written).
 */
VT_API int vt_delaunay3_hull(const vt_delaunay3 *dt, uint32_t *tri, size_t cap, size_t *count);

/*
 * Delaunay neighbours of a site (the sites it shares an edge with), ascending ids.
 *   out OUT [cap]; *count OUT the number of neighbours (always set).
 * @return VT_OK, VT_E_DST_TOO_SMALL, VT_E_NOT_FOUND, VT_E_DEGENERATE, VT_E_NOMEM.
 */
VT_API int vt_delaunay3_neighbors(const vt_delaunay3 *dt, uint32_t id, uint32_t *out, size_t cap,
                                  size_t *count);

/*
 * Locate a point (any finite doubles with |x|, |y|, |z| <= 2^40, lattice units) by
 * walking from `hint` (a site, or VT_NO_SITE3).
 *   tet   OUT [4] a positively oriented tetrahedron containing the point (closed);
 *             for VT_LOC3_OUTSIDE, tet[0..2] is a hull triangle that sees the point
 *             (the point lies strictly on its outer side) and tet[3] = VT_NO_SITE3.
 *   where OUT an enum vt_location3.
 * @return VT_OK, VT_E_NONFINITE, VT_E_RANGE, VT_E_DEGENERATE, VT_E_INVALID.
 */
VT_API int vt_delaunay3_locate(const vt_delaunay3 *dt, double x, double y, double z, uint32_t hint,
                               uint32_t tet[4], int *where);

/*
 * Nearest site of a query point (exact).  Ties - several sites at exactly the same
 * distance - go to the site with the lexicographically smallest (x, y, z), so the
 * answer depends only on geometry.  Points outside the hull are fine.
 * @return VT_OK, VT_E_NONFINITE, VT_E_RANGE, VT_E_DEGENERATE, VT_E_INVALID, VT_E_NOMEM.
 */
VT_API int vt_delaunay3_nearest(const vt_delaunay3 *dt, double x, double y, double z, uint32_t hint,
                                uint32_t *site);

/*
 * Self-check: adjacency symmetry and shared-face agreement, positive orientation of
 * every finite tetrahedron, vertex references and incident-tetrahedron links, the
 * link of every site is a 2-sphere (manifold), Euler's relation of the closed
 * complex (V - E + F - T = 0 with the vertex at infinity), hull convexity, and the
 * (perturbed) local Delaunay property of every triangle with the exact predicate,
 * which implies the global empty-sphere property; up to 256 sites also the
 * unperturbed empty-sphere property of every tetrahedron against every site.
 * Needs scratch memory (through the handle's allocator).
 * @return VT_OK, VT_E_CHECK (details in vt_delaunay3_errmsg), VT_E_NOMEM,
 *         VT_E_INVALID.
 */
VT_API int vt_delaunay3_check(vt_delaunay3 *dt);

/* Bytes currently held by the tetrahedralisation (capacities included). */
VT_API size_t vt_delaunay3_memory(const vt_delaunay3 *dt);

/* Detail message of the last failure on this handle ("" if none); valid until the
 * next call on the handle. */
VT_API const char *vt_delaunay3_errmsg(const vt_delaunay3 *dt);

#ifdef __cplusplus
}
#endif
#endif /* VOROTERRA_DELAUNAY3_H */
