/*
 * voroterra/voronoi.h - Voronoi tiles of a Delaunay triangulation.
 *
 * A tile is a site's Voronoi cell clipped to the convex hull of all sites (the
 * domain D of "Terrain Modeling using Voronoi Hierarchies"), so that hull tiles are
 * finite and the tiles partition the hull.  Tiles are the clusters of the hierarchy.
 *
 * Topology (which sites are neighbours, which site owns a point) is exact.  Tile
 * polygons are constructed in double precision: their vertices are bisector/hull
 * intersections, computed relative to the tile's site to keep rounding local.
 */
#ifndef VOROTERRA_VORONOI_H
#define VOROTERRA_VORONOI_H

#include <stddef.h>
#include <stdint.h>

#include "voroterra/delaunay.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct vt_voronoi vt_voronoi;

/*
 * Prepare tile extraction for a triangulation (hull polygon, hull edge buckets).
 *   dt    IN  retained: must outlive the handle and must not be modified while it
 *             exists (create a new handle after insertions).
 *   alloc IN  optional allocator (copied).
 *   out   OUT the handle; destroy with vt_voronoi_destroy().
 * @return VT_OK, VT_E_INVALID, VT_E_DEGENERATE (not 2-D yet), VT_E_NOMEM.
 */
VT_API int vt_voronoi_create(const vt_delaunay *dt, const struct vt_allocator *alloc,
                             vt_voronoi **out);

/* Free the handle; accepts NULL. */
VT_API void vt_voronoi_destroy(vt_voronoi *vor);

/*
 * The tile of a site: its Voronoi cell clipped to the convex hull, as a CCW polygon in
 * lattice coordinates.
 *   xy     OUT [2*cap] x0, y0, x1, y1, ... (may be NULL when cap is 0).
 *   nverts OUT number of polygon vertices (always set; 0 only for an empty tile).
 *   area   OUT (may be NULL) the tile's area in lattice units squared.
 * @return VT_OK, VT_E_DST_TOO_SMALL (area and nverts still set), VT_E_NOT_FOUND,
 *         VT_E_NOMEM.  Not thread-safe per handle (it uses the handle's scratch).
 */
VT_API int vt_voronoi_cell(vt_voronoi *vor, uint32_t site, double *xy, size_t cap, size_t *nverts,
                           double *area);

/* Area of the convex hull of the sites (exact, then rounded to double). */
VT_API double vt_voronoi_hull_area(const vt_voronoi *vor);

/*
 * The tile that owns a point: its nearest site, ties to the lexicographically smallest
 * (x, y).  The point may lie anywhere (outside the hull it is still owned by the
 * nearest site).  Same as vt_delaunay_nearest().
 * @return VT_OK, VT_E_NONFINITE, VT_E_RANGE, VT_E_DEGENERATE, VT_E_INVALID.
 */
VT_API int vt_voronoi_owner(const vt_delaunay *dt, double x, double y, uint32_t hint,
                            uint32_t *site);

#ifdef __cplusplus
}
#endif
#endif /* VOROTERRA_VORONOI_H */
