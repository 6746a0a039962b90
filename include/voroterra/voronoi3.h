/*
 * voroterra/voronoi3.h - the 3-D Voronoi diagram of a Delaunay tetrahedralisation.
 *
 * Voronoi vertices are the circumcentres of the tetrahedra.  A site's cell is a convex
 * polyhedron; by default it is clipped to the convex hull of the sites (so hull cells
 * are finite and the cells partition the hull, as the 2-D tiles of voronoi.h do), or
 * taken unclipped for sites strictly inside the hull.
 *
 * Topology (which sites are neighbours) is exact; the polyhedra are constructed in
 * double precision in a frame centred on the cell's site, where every bisector plane is
 * exact, so cells of lattice points come out with their exact combinatorics.
 */
#ifndef VOROTERRA_VORONOI3_H
#define VOROTERRA_VORONOI3_H

#include <stddef.h>
#include <stdint.h>

#include "voroterra/delaunay3.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct vt_voronoi3 vt_voronoi3;

/* Cell clipping (vt_voronoi3_cell). */
enum vt_cell3_clip {
    VT_CELL3_HULL = 0,     /* the cell clipped to the convex hull of the sites */
    VT_CELL3_UNCLIPPED = 1 /* the true cell; only for sites strictly inside the hull */
};

/*
 * A cell, as returned by vt_voronoi3_cell.  Every array is borrowed from the handle and
 * valid until its next call.
 */
struct vt_cell3 {
    size_t nverts;
    const double *xyz; /* [3*nverts] vertices in lattice coordinates */
    size_t nfaces;
    const uint32_t *face_start; /* [nfaces+1] offsets into face_verts */
    const uint32_t *face_verts; /* face polygons, counter-clockwise seen from outside */
    const uint32_t *face_site;  /* [nfaces] the site across each face; VT_NO_SITE3 for a
                                   face on the hull */
    double volume;              /* lattice units cubed */
};

/*
 * Prepare cell extraction (hull planes, hull-triangle buckets).
 *   dt    IN  retained: must outlive the handle and must not be modified while it exists.
 *   alloc IN  optional allocator (copied).
 *   out   OUT the handle; destroy with vt_voronoi3_destroy().
 * @return VT_OK, VT_E_INVALID, VT_E_DEGENERATE (not 3-D), VT_E_NOMEM.
 */
VT_API int vt_voronoi3_create(const vt_delaunay3 *dt, const struct vt_allocator *alloc,
                              vt_voronoi3 **out);

/* Free the handle; accepts NULL. */
VT_API void vt_voronoi3_destroy(vt_voronoi3 *vor);

/*
 * The cell of a site.
 *   clip IN  an enum vt_cell3_clip.
 *   cell OUT the polyhedron (arrays borrowed, see struct vt_cell3).
 * @return VT_OK, VT_E_NOT_FOUND, VT_E_INVALID, VT_E_OUTSIDE (VT_CELL3_UNCLIPPED for a
 *         site on the hull: its cell is unbounded), VT_E_NOMEM, VT_E_CHECK.  Not
 *         thread-safe per handle (it uses the handle's scratch).
 */
VT_API int vt_voronoi3_cell(vt_voronoi3 *vor, uint32_t site, int clip, struct vt_cell3 *cell);

/* Volume of the convex hull of the sites: exact (a 128-bit sum of the tetrahedra's
 * determinants), then rounded to double. */
VT_API double vt_voronoi3_hull_volume(const vt_voronoi3 *vor);

/*
 * The Voronoi vertices: the circumcentre of every finite tetrahedron, in the order of
 * vt_delaunay3_tets() (computed from exact integer numerators and denominator, one
 * rounding per coordinate).
 *   xyz OUT [3*cap];  *count OUT the number of tetrahedra (always set).
 * @return VT_OK, VT_E_INVALID, VT_E_DST_TOO_SMALL (nothing written).
 */
VT_API int vt_voronoi3_vertices(const vt_delaunay3 *dt, double *xyz, size_t cap, size_t *count);

#ifdef __cplusplus
}
#endif
#endif /* VOROTERRA_VORONOI3_H */
