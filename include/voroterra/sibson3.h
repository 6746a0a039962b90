/*
 * voroterra/sibson3.h - Sibson's natural-neighbour interpolant over a 3-D Delaunay
 * tetrahedralisation (volumetric scattered data: seismic velocities, ore grades, ...).
 *
 * The natural-neighbour (Sibson 1981) coordinates of a query q are
 *     lambda_i = vol(q's cell taken from site i's cell) / vol(q's cell)
 * in the Voronoi diagram of the sites plus q - the "volume stolen".  q's cell is
 * bounded for q strictly inside the convex hull, and the coordinates are then the
 * standard, unclipped ones (partition of unity, linear precision, lambda_i(site j) =
 * delta_ij).
 *   - q equal to a site: weight 1 on that site;
 *   - q elsewhere on the hull boundary (exactly in a hull plane): the limit of the
 *     coordinates from inside, so the interpolant is continuous up to the boundary - on
 *     an edge of the hull polytope linear interpolation between the edge's two sites
 *     around q, inside a planar face weights on the face's natural neighbours of q only
 *     (partition of unity and linear precision hold there too);
 *   - q outside the hull: VT_E_OUTSIDE, never an extrapolated guess.
 *
 * The natural neighbours are found exactly (the sites of the tetrahedra whose
 * circumsphere strictly contains q, by the exact double-query insphere); the volumes
 * are computed in double precision by clipping q's cell, in a frame centred on the
 * lattice point nearest q, with the bisectors of the natural neighbours.  Evaluation is
 * canonical: the neighbours are processed in lattice order, so the result depends only
 * on the site set and q, bit for bit - not on insertion history, on which of several
 * cospherical tetrahedralisations was chosen, or on the previous query.
 */
#ifndef VOROTERRA_SIBSON3_H
#define VOROTERRA_SIBSON3_H

#include <stddef.h>
#include <stdint.h>

#include "voroterra/delaunay3.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct vt_sibson3 vt_sibson3;

/*
 * Create an evaluator (scratch space and the walk position of the last query).
 *   dt    IN  retained; may receive insertions between calls, but not during one.
 *   alloc IN  optional allocator (copied).
 *   out   OUT the handle; destroy with vt_sibson3_destroy().
 * @return VT_OK, VT_E_INVALID, VT_E_NOMEM.  One handle per thread.
 */
VT_API int vt_sibson3_create(const vt_delaunay3 *dt, const struct vt_allocator *alloc,
                             vt_sibson3 **out);

/* Free the evaluator; accepts NULL. */
VT_API void vt_sibson3_destroy(vt_sibson3 *s);

/*
 * Natural-neighbour coordinates of (x, y, z) (lattice units).
 *   ids OUT [cap] natural neighbours, in lattice (x, y, z) order;  w OUT [cap] their
 *   weights (sum 1); *n OUT their number (always set when the status is VT_OK or
 *   VT_E_DST_TOO_SMALL).
 * Accuracy: double-precision volumes.  On the boundary itself the closed-form limit
 * is used.  A query strictly inside the hull but within 2^-20 of a hull facet (relative
 * to its size), whose own needle-shaped cell reproduces it worse than 2^-40, gets that
 * limit at its projection instead if it reproduces the query better
 * (docs/DELAUNAY3.md).
 * @return VT_OK, VT_E_OUTSIDE, VT_E_DEGENERATE (fewer than 4 non-coplanar sites),
 *         VT_E_NONFINITE, VT_E_RANGE (a coordinate beyond 2^40), VT_E_DST_TOO_SMALL,
 *         VT_E_NOMEM, VT_E_INVALID, VT_E_CHECK.
 */
VT_API int vt_sibson3_coords(vt_sibson3 *s, double x, double y, double z, uint32_t *ids, double *w,
                             size_t cap, size_t *n);

/*
 * Interpolate t-component values at (x, y, z): out[k] = sum_i lambda_i values[t*id_i + k].
 *   values IN [t * site_count] borrowed;  out OUT [t].
 * @return as vt_sibson3_coords (without VT_E_DST_TOO_SMALL).
 */
VT_API int vt_sibson3_value(vt_sibson3 *s, const double *values, size_t t, double x, double y,
                            double z, double *out);

#ifdef __cplusplus
}
#endif
#endif /* VOROTERRA_SIBSON3_H */
