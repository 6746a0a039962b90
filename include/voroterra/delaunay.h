/*
 * voroterra/delaunay.h - exact, dynamic, canonical 2-D Delaunay triangulation.
 *
 * Sites live on an integer lattice: x, y in [0, VT_COORD_MAX].  Callers map their
 * own coordinates onto it (grid input: grid indices; scattered input: quantised to a
 * lattice whose origin and step they record).  Every geometric decision uses exact
 * predicates; cocircular ties are broken by a symbolic perturbation keyed on the
 * lattice position only, so a given point set always yields the same triangulation
 * whatever the insertion order (the encoder inserts sites in error order, the
 * decoder in stream order, and both must hold identical meshes).
 *
 * Sites are numbered 0, 1, 2, ... in insertion order (batch insertion: in the
 * batch's internal spatial order, reported through its `ids` output).  Until three non-collinear sites exist the sites are
 * kept aside ("pending") and geometric queries return VT_E_DEGENERATE.
 *
 * Thread-safety: a handle may be read (queries, iteration, check) from several
 * threads at once; any insertion needs exclusive access.
 */
#ifndef VOROTERRA_DELAUNAY_H
#define VOROTERRA_DELAUNAY_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "voroterra/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Accepted lattice coordinates: 0 <= x, y <= VT_COORD_MAX (30 bits; see
 * src/delaunay/predicates.h for the bit bounds that make 128-bit arithmetic exact). */
#define VT_COORD_MAX 1073741823
/* "No hint" for the hint arguments below. */
#define VT_NO_SITE UINT32_MAX

typedef struct vt_delaunay vt_delaunay;

/* Where a located point lies (vt_delaunay_locate). */
enum vt_location {
    VT_LOC_INSIDE = 0, /* strictly inside a triangle */
    VT_LOC_EDGE = 1,   /* on an edge (interior or hull), not at a vertex */
    VT_LOC_VERTEX = 2, /* exactly at a site */
    VT_LOC_OUTSIDE = 3 /* outside the convex hull */
};

/*
 * Create an empty triangulation.
 *   expected_sites IN  capacity hint (0 = none); it only avoids reallocations.
 *   alloc          IN  optional allocator (copied; NULL = malloc/free).
 *   out            OUT the new handle; destroy with vt_delaunay_destroy().
 * @return VT_OK, VT_E_INVALID (out is NULL), VT_E_NOMEM.
 */
VT_API int vt_delaunay_create(size_t expected_sites, const struct vt_allocator *alloc,
                              vt_delaunay **out);

/* Free a triangulation; accepts NULL. */
VT_API void vt_delaunay_destroy(vt_delaunay *dt);

/*
 * Insert one site.
 *   x, y  IN  lattice coordinates in [0, VT_COORD_MAX].
 *   hint  IN  a site near (x, y) where the point-location walk starts, or VT_NO_SITE
 *             (start from the last inserted site).  The encoder passes the current
 *             nearest site, which makes location O(1).
 *   id    OUT (may be NULL) the new site's id; for VT_E_DUPLICATE, the id of the
 *             existing site at (x, y).
 * @return VT_OK, VT_E_RANGE, VT_E_DUPLICATE (nothing changed), VT_E_NOMEM (nothing
 *         changed), VT_E_INVALID (dt NULL or hint not a site).
 */
VT_API int vt_delaunay_insert(vt_delaunay *dt, int32_t x, int32_t y, uint32_t hint, uint32_t *id);

/*
 * Insert many sites in a locality-preserving order (BRIO rounds, Hilbert order
 * inside each round; the order depends on positions only).
 *   n      IN  number of points.
 *   xy     IN  [2*n] borrowed: x0, y0, x1, y1, ...
 *   ids    OUT [n] (may be NULL): for each input point the id of its site.  The new
 *              distinct sites get the consecutive ids count..count+k-1 in insertion
 *              order, which is a function of the positions only (so identical input
 *              sets get identical numberings).  Input points equal to an already
 *              inserted point or existing site are merged: they get that site's id and
 *              are counted in *nduplicates.
 *   nduplicates OUT (may be NULL) number of merged input points.
 * @return VT_OK, VT_E_RANGE (nothing inserted; see vt_delaunay_errmsg for the
 *         offending index), VT_E_NOMEM or VT_E_CHECK (the sites inserted so far stay,
 *         with their ids set; the others get VT_NO_SITE), VT_E_INVALID.
 */
VT_API int vt_delaunay_insert_batch(vt_delaunay *dt, size_t n, const int32_t *xy, uint32_t *ids,
                                    size_t *nduplicates);

/* Number of sites (including pending ones). */
VT_API size_t vt_delaunay_site_count(const vt_delaunay *dt);
/* Number of finite triangles (0 while degenerate). */
VT_API size_t vt_delaunay_triangle_count(const vt_delaunay *dt);
/* True once three non-collinear sites exist. */
VT_API bool vt_delaunay_is_2d(const vt_delaunay *dt);

/* Lattice position of a site.  @return VT_OK, VT_E_NOT_FOUND. */
VT_API int vt_delaunay_site(const vt_delaunay *dt, uint32_t id, int32_t *x, int32_t *y);

/*
 * Copy the finite triangles as CCW site-id triples.
 *   tri OUT [3*cap].  *count OUT number of triangles (always set).
 * @return VT_OK, VT_E_DST_TOO_SMALL (cap < count; nothing written).
 */
VT_API int vt_delaunay_triangles(const vt_delaunay *dt, uint32_t *tri, size_t cap, size_t *count);

/*
 * Delaunay neighbours of a site (its star: the sites whose Voronoi tiles touch
 * its tile along an edge or, for cocircular ties, at the point chosen by the
 * canonical triangulation), in CCW order.
 *   out OUT [cap]; *count OUT the number of neighbours (always set).
 * @return VT_OK, VT_E_DST_TOO_SMALL, VT_E_NOT_FOUND, VT_E_DEGENERATE.
 */
VT_API int vt_delaunay_neighbors(const vt_delaunay *dt, uint32_t id, uint32_t *out, size_t cap,
                                 size_t *count);

/* Convex hull as CCW site ids, collinear boundary sites included.
 * @return VT_OK, VT_E_DST_TOO_SMALL, VT_E_DEGENERATE. */
VT_API int vt_delaunay_hull(const vt_delaunay *dt, uint32_t *out, size_t cap, size_t *count);

/*
 * Locate a point (any finite double coordinates, in lattice units) by walking
 * from `hint` (a site, or VT_NO_SITE).
 *   tri OUT [3] the CCW triangle containing the point; for VT_LOC_OUTSIDE,
 *           tri[0], tri[1] is a hull edge that sees the point and tri[2] = VT_NO_SITE.
 *   where OUT an enum vt_location.
 * @return VT_OK, VT_E_NONFINITE, VT_E_DEGENERATE, VT_E_INVALID.
 */
VT_API int vt_delaunay_locate(const vt_delaunay *dt, double x, double y, uint32_t hint,
                              uint32_t tri[3], int *where);

/*
 * Nearest site of a query point (exact).  Ties - several sites at exactly the same
 * distance - go to the site with the lexicographically smallest (x, y), so the
 * answer depends only on geometry.
 * @return VT_OK, VT_E_NONFINITE, VT_E_DEGENERATE, VT_E_INVALID.
 */
VT_API int vt_delaunay_nearest(const vt_delaunay *dt, double x, double y, uint32_t hint,
                               uint32_t *site);

/*
 * Self-check: twin symmetry, CCW orientation of every finite triangle, vertex
 * references, hull convexity, Euler's relation, and the (perturbed) empty-circle
 * property of every edge with the exact predicate.  Local Delaunayhood of all
 * edges implies the global empty-circle property.
 * @return VT_OK or VT_E_CHECK (details in vt_delaunay_errmsg).
 */
VT_API int vt_delaunay_check(vt_delaunay *dt);

/* Bytes currently held by the triangulation. */
VT_API size_t vt_delaunay_memory(const vt_delaunay *dt);

/* Detail message of the last failure on this handle ("" if none); valid until the
 * next call on the handle. */
VT_API const char *vt_delaunay_errmsg(const vt_delaunay *dt);

#ifdef __cplusplus
}
#endif
#endif /* VOROTERRA_DELAUNAY_H */
