/*
 * nn_raster.h - Sibson values of many grid samples at once, by summing local terms
 * of triangles and edges over the samples their circumcircles cover (internal; the
 * encoder's change sets).  See nn_raster.c for the decomposition.
 */
#ifndef VT_INTERP_NN_RASTER_H
#define VT_INTERP_NN_RASTER_H

#include <stddef.h>
#include <stdint.h>

#include "interp/values.h"
#include "voroterra/delaunay.h"
#include "voroterra/status.h"

struct vt__nnr;

#define VT__NNR_MAX_WORKERS 16

/* An evaluator with scratch for nworkers concurrent vt__nnr_eval calls (1..16). */
int vt__nnr_create(const struct vt_allocator *al, unsigned nworkers, struct vt__nnr **out);
void vt__nnr_destroy(struct vt__nnr *r);

/*
 * Prepare for the change set of site s, just inserted: collect the triangles whose
 * circumcircles can contain its samples.  dt and the site values (values.h: the
 * struct is copied, what it points to is retained) are used until the last
 * vt__nnr_eval of this change set and must not change meanwhile.
 *   w       IN  columns of the grid: sample k is (k % w, k / w) ...
 *   sx, sy  IN  ... at lattice point (c sx, r sy).
 *   ch      IN  [nch] retained like dt: the whole change set (samples of any class),
 *               which narrows the search; or NULL: the triangles whose circles meet
 *               the star's circles on the grid (more of them, found without waiting
 *               for the change set).  The values are the same bits either way.
 * @return VT_OK, VT_E_NOMEM, VT_E_UNSUPPORTED (the insertion grew the hull: its change
 *         set reaches outside the old hull, use the canonical evaluator).
 */
int vt__nnr_begin(struct vt__nnr *r, const vt_delaunay *dt, const struct vt__values *values,
                  uint32_t s, uint32_t w, uint32_t sx, uint32_t sy, const uint32_t *ch, size_t nch);

/*
 * Prepare for a whole-grid evaluation: every finite triangle is collected (terms
 * weighted relative to values[0]).  The samples of vt__nnr_eval may then be any
 * samples strictly inside the hull and not at a site.  Meant for few triangles (the
 * encoder's first level): each row visits every triangle.
 * @return VT_OK, VT_E_NOMEM, VT_E_UNSUPPORTED (no 2-D triangulation).
 */
int vt__nnr_begin_all(struct vt__nnr *r, const vt_delaunay *dt, const struct vt__values *values,
                      uint32_t w, uint32_t sx, uint32_t sy);

/*
 * out[i] = Sibson value at grid sample ks[i] over values[site], i < n.
 *   ks  IN  [n] ascending; every sample strictly inside the hull and not at a site;
 *           after vt__nnr_begin also strictly inside the circumcircle of a finite
 *           triangle incident to s (the interior part of an insertion's change set,
 *           see vt_samples_update).  In any number of calls.  Violations give wrong
 *           values, not crashes.
 *   out OUT [n]
 *   worker  IN  < nworkers: calls with different workers may run concurrently (they
 *               share the collected triangles read-only, each has its own scratch).
 * Deterministic for a given triangulation, s and sample - whatever the split into
 * calls; equal to the canonical evaluation of sibson.c up to rounding (the same areas,
 * grouped differently).  dt is only read.
 * @return VT_OK, VT_E_NOMEM.
 */
int vt__nnr_eval(struct vt__nnr *r, unsigned worker, const uint32_t *ks, size_t n, double *out);

#endif
