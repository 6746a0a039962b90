/*
 * voroterra/sibson.h - Sibson's natural-neighbour interpolant over a Delaunay
 * triangulation, and exact change sets for the encoder.
 *
 * The natural-neighbour (Sibson 1981) coordinates of a query q are
 *     lambda_i = area(q's cell taken from site i's cell) / area(q's cell)
 * in the Voronoi diagram of the sites plus q.  For q strictly inside the convex hull
 * q's cell is bounded and we use the standard, unclipped definition (it keeps linear
 * precision and is what CGAL's natural_neighbor_coordinates_2 computes).  The tiles of
 * voronoi.h are clipped to the hull; that clipping is for tiles and reports only.
 *   - q equal to a site: weight 1 on that site;
 *   - q on the hull boundary: the 1-D limit, linear interpolation along the hull edge;
 *   - q outside the hull: VT_E_OUTSIDE, never an extrapolated guess.
 *
 * Evaluation is canonical: the result depends only on the site set and q, bit for bit
 * - not on insertion history, memory layout or the previous query - so an encoder and
 * a decoder that hold the same sites compute identical values.  On cocircular input
 * (grids) the value does not depend on which diagonal the triangulation chose.
 */
#ifndef VOROTERRA_SIBSON_H
#define VOROTERRA_SIBSON_H

#include <stddef.h>
#include <stdint.h>

#include "voroterra/delaunay.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct vt_sibson vt_sibson;

/*
 * Create an evaluator (scratch space and the walk position of the last query).
 *   dt    IN  retained; may receive insertions between calls, but not during one.
 *   alloc IN  optional allocator (copied).
 * @return VT_OK, VT_E_INVALID, VT_E_NOMEM.  One handle per thread.
 */
VT_API int vt_sibson_create(const vt_delaunay *dt, const struct vt_allocator *alloc,
                            vt_sibson **out);
VT_API void vt_sibson_destroy(vt_sibson *s);

/*
 * Natural-neighbour coordinates of (x, y) (lattice units).  The point-location walk
 * starts from the previous query, so coherent query orders are fast.
 *   ids OUT [cap] natural neighbours (canonical order);  w OUT [cap] their weights
 *   (sum 1); *n OUT their number (always set when the status is VT_OK or
 *   VT_E_DST_TOO_SMALL).
 * @return VT_OK, VT_E_OUTSIDE, VT_E_DEGENERATE (fewer than 3 non-collinear sites),
 *         VT_E_NONFINITE, VT_E_RANGE (|x| or |y| > 2^40), VT_E_DST_TOO_SMALL,
 *         VT_E_NOMEM.
 */
VT_API int vt_sibson_coords(vt_sibson *s, double x, double y, uint32_t *ids, double *w, size_t cap,
                            size_t *n);

/*
 * Interpolate t-component values at (x, y): out[k] = sum_i lambda_i values[t*id_i + k].
 *   values IN [t * site_count] borrowed;  out OUT [t].
 * @return as vt_sibson_coords (without VT_E_DST_TOO_SMALL).
 */
VT_API int vt_sibson_value(vt_sibson *s, const double *values, size_t t, double x, double y,
                           double *out);

/*
 * Interpolate at many points xy[2*nq] (best in a spatially coherent order).
 * Points outside the hull get NaN in all t components and are counted in *noutside
 * (may be NULL).  out OUT [t*nq].
 * @return VT_OK, VT_E_DEGENERATE, VT_E_NONFINITE or VT_E_RANGE (first bad point; the
 *         outputs before it are valid), VT_E_NOMEM, VT_E_INVALID.
 */
VT_API int vt_sibson_batch(vt_sibson *s, const double *values, size_t t, size_t nq,
                           const double *xy, double *out, size_t *noutside);

/*
 * Interpolate on a raster: point (r, c) is at (x0 + c*dx, y0 + r*dy), r < h, c < w,
 * written row by row to out[t*(r*w + c) + k], visiting rows in a serpentine order so
 * that every walk is one step.  Outside points: NaN, counted in *noutside.
 * @return as vt_sibson_batch.
 */
VT_API int vt_sibson_raster(vt_sibson *s, const double *values, size_t t, double x0, double y0,
                            double dx, double dy, size_t w, size_t h, double *out,
                            size_t *noutside);

/* ---- change sets ------------------------------------------------------------------

 * A sample set registers the points where the encoder measures its error, and keeps
 * each sample's owner (nearest site, ties to the smallest (x, y): its tile).  After
 * each insertion it reports exactly the samples whose Sibson value can have changed -
 * those strictly inside the circumcircle of a triangle destroyed or created by the
 * insertion - and those whose owner became the new site.
 *
 * Bookkeeping: samples are bucketed on a uniform grid (grid samples are their own
 * buckets), and the circles are scanned through their bounding boxes with the exact
 * incircle test, so an update costs O(k + b): k samples tested (those in the circles'
 * boxes, about 4/pi times the affected ones) and b buckets visited, with b = O(k) at
 * the chosen density of about two samples per bucket.
 */
typedef struct vt_samples vt_samples;

/*
 * Scattered samples at xy[2n] (lattice units, copied); valid (may be NULL) [n]: 0
 * marks a no-data sample, which gets no owner and is never reported (read during the
 * call only: the set keeps it as the sample's class).  dt must be
 * 2-D; every valid sample gets its owner now.
 * @return VT_OK, VT_E_INVALID, VT_E_DEGENERATE, VT_E_NONFINITE, VT_E_RANGE, VT_E_NOMEM.
 */
VT_API int vt_samples_create(const vt_delaunay *dt, size_t n, const double *xy,
                             const uint8_t *valid, const struct vt_allocator *alloc,
                             vt_samples **out);

/*
 * Grid samples: sample r*w + c at lattice point (c, r).  valid (may be NULL) [w*h]:
 * 0 marks a no-data sample, which is never reported (read during the call only).
 */
VT_API int vt_samples_create_grid(const vt_delaunay *dt, uint32_t w, uint32_t h,
                                  const uint8_t *valid, const struct vt_allocator *alloc,
                                  vt_samples **out);
/* The same with sample r*w + c at lattice point (c*sx, r*sy), sx, sy >= 1: anisotropic
 * grids (e.g. geographic spacing) with true ground proportions. */
VT_API int vt_samples_create_grid_scaled(const vt_delaunay *dt, uint32_t w, uint32_t h, uint32_t sx,
                                         uint32_t sy, const uint8_t *valid,
                                         const struct vt_allocator *alloc, vt_samples **out);
VT_API void vt_samples_destroy(vt_samples *S);

/* Number of samples and a sample's owner site. */
VT_API size_t vt_samples_count(const vt_samples *S);
VT_API uint32_t vt_samples_owner(const vt_samples *S, size_t i);
/* Position of sample i (lattice units). */
VT_API void vt_samples_position(const vt_samples *S, size_t i, double *x, double *y);

/*
 * Call right after vt_delaunay_insert() put `site` into dt (the set reads the cavity
 * record of that insertion).
 *   changed   OUT borrowed [*nchanged] sample indices whose value can have changed
 *                 (ascending), valid until the next update;
 *   moved     OUT borrowed [*nmoved] sample indices whose owner became `site`, and
 *   prev      OUT borrowed [*nmoved] their previous owners.  Any OUT may be NULL.
 * @return VT_OK, VT_E_INVALID, VT_E_NOMEM.
 */
VT_API int vt_samples_update(vt_samples *S, const vt_delaunay *dt, uint32_t site,
                             const uint32_t **changed, size_t *nchanged, const uint32_t **moved,
                             const uint32_t **prev, size_t *nmoved);

#ifdef __cplusplus
}
#endif
#endif /* VOROTERRA_SIBSON_H */
