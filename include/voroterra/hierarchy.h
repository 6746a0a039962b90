/*
 * voroterra/hierarchy.h - the Voronoi hierarchy: adaptive clustering of height
 * samples ("Terrain Modeling using Voronoi Hierarchies", sections 4.3-4.6).
 *
 * Level L0 is the Voronoi diagram of the convex hull's vertices (collinear hull
 * points are samples, not sites).  Each refinement step takes the tile with the
 * largest residual, inserts its sample with the largest |error| as a new site, and
 * updates exactly what changed: the Sibson values of the samples whose natural
 * neighbours changed, the tiles of the samples whose nearest site changed, the
 * affected tiles' residuals and the priority queues.  Every stored value equals a
 * from-scratch Sibson evaluation over the current sites: bit for bit for scattered
 * samples; for grids, whose change sets are evaluated row by row from per-triangle
 * and per-edge terms (the same areas grouped differently, several times faster),
 * to rounding - within 2^-36 of (max |f| + amplitude + quant_step), observed a few
 * ulps.
 *
 * Tiles and ties: tile T_j = the samples whose nearest site is j, ties to the site
 * with the lexicographically smallest lattice position.  In a tile, the sample with
 * the largest |error| wins, ties to the smallest sample index; among tiles, the
 * largest residual wins, ties to the smallest site id.
 *
 * Residuals (the paper's norm (1)): p = 2 -> mean squared error over the tile's
 * samples, kept squared; p = infinity -> max |error|.  (VT_SELECT_L2SUM ranks tiles
 * by the un-normalised sum instead.)  Global errors (norm (2)):
 * E2 = sqrt(mean over all samples of error^2) and Einf = max |error|, both in percent
 * of the amplitude (max f - min f).  Squared errors are accumulated in 128-bit fixed
 * point (scale 2^s with amplitude^2 * 2^s < 2^62), so the incremental sums equal a
 * recomputation exactly.
 */
#ifndef VOROTERRA_HIERARCHY_H
#define VOROTERRA_HIERARCHY_H

#include <stddef.h>
#include <stdint.h>

#include "voroterra/status.h"

#ifdef __cplusplus
extern "C" {
#endif

enum vt_select {
    VT_SELECT_L2 = 0,   /* the paper's rule: tile with the largest mean squared error */
    VT_SELECT_LINF = 1, /* global largest error (Garland-Heckbert greedy insertion) */
    VT_SELECT_L2SUM = 2 /* tile with the largest sum of squared errors: greedy on the
                           global E2, which weighs a tile by its size (lower E2 per tile
                           count than the paper's rule on terrain; see docs/RESULTS.md) */
};

/* Encoder options.  Every field has a documented range; vt_hierarchy_params_default()
 * fills the defaults. */
struct vt_hierarchy_params {
    int select;           /* enum vt_select; default VT_SELECT_L2 */
    size_t max_tiles;     /* stop at this many tiles; 0 = no limit (default) */
    double max_rms_pct;   /* stop when E2 <= this percentage, in [0, 100]; 0 = off */
    double max_err_pct;   /* stop when Einf <= this percentage, in [0, 100]; 0 = off */
    const size_t *levels; /* borrowed: ascending tile counts of the recorded levels, or
                             NULL for 100, 200, 300, 400, 500, 1000, 2000, 4000, ... */
    size_t nlevels;
    unsigned threads;          /* Sibson re-evaluation threads, in [0, 16]: 0 = one per online
                            CPU (default), 1 = none.  Results are identical for any value. */
    uint32_t grid_sx, grid_sy; /* grids: sample (c, r) lies at lattice point (c*sx, r*sy),
                                  for anisotropic spacing (e.g. geographic grids in true
                                  ground proportions); 0 or 1 = 1 (default) */
    double quant_step;         /* >= 0: sites carry their height rounded to a multiple of this step
                          (round half to even), as a decoder of the quantised stream would
                          reconstruct them; errors stay measured against the original samples,
                          so the report is the truth about that reconstruction.  0 = exact
                          heights (default). */
};

VT_API void vt_hierarchy_params_default(struct vt_hierarchy_params *p);

typedef struct vt_hierarchy vt_hierarchy;

/*
 * A grid input: z[r*w + c] is the sample at lattice point (c, r); NaN or infinite
 * values are no-data (skipped, counted: vt_hierarchy_info).  z is copied.
 * @return VT_OK, VT_E_INVALID (sizes, params), VT_E_DEGENERATE (fewer than 3
 *         non-collinear valid samples), VT_E_NOMEM.
 */
VT_API int vt_hierarchy_create_grid(const float *z, uint32_t w, uint32_t h,
                                    const struct vt_hierarchy_params *params,
                                    const struct vt_allocator *alloc, vt_hierarchy **out);

/*
 * Scattered input: sample i at lattice point (xy[2i], xy[2i+1]) with value z[i].
 * Positions must be distinct and inside the lattice; non-finite z are no-data.
 * Copied.  bad OUT (may be NULL): for VT_E_DUPLICATE / VT_E_RANGE, the index of the
 * offending sample.
 * @return as vt_hierarchy_create_grid, plus VT_E_RANGE, VT_E_DUPLICATE.
 */
VT_API int vt_hierarchy_create_points(size_t n, const int32_t *xy, const double *z,
                                      const struct vt_hierarchy_params *params,
                                      const struct vt_allocator *alloc, vt_hierarchy **out,
                                      size_t *bad);

VT_API void vt_hierarchy_destroy(vt_hierarchy *h);

/* Progress callback: called every few thousand insertions with the tile count and
 * the current E2 in percent; return non-zero to stop early (the run then ends like a
 * stop condition, with a final level). */
typedef int (*vt_progress_fn)(void *opaque, size_t tiles, double l2_pct);

/*
 * Refine until a stop condition holds: max_tiles reached, E2 or Einf bound met, every
 * error zero, or no sample left to insert.  May be called once.
 * @return VT_OK, VT_E_NOMEM, VT_E_INVALID (called twice, or trimmed), VT_E_CHECK.
 */
VT_API int vt_hierarchy_run(vt_hierarchy *h, vt_progress_fn progress, void *opaque);

/*
 * One refinement step (for tests and interactive use): inserts one site.
 * @return VT_OK, VT_E_NOT_FOUND (nothing left: every error is zero), VT_E_NOMEM,
 *         VT_E_INVALID (trimmed).
 */
VT_API int vt_hierarchy_step(vt_hierarchy *h);

/*
 * Free what only further refinement needs - the triangulation, the sample set, the
 * tiles with their queues, the evaluator and its threads: most of the memory of a long
 * run (about 150 bytes per site), given back before the stream is encoded, whose own
 * decoder-side state would otherwise come on top of it.  Everything the results are
 * read from stays: info, levels and report, sites and their heights, samples, errors
 * and approximations, parameters, vt_stream_encode.  Afterwards run, step and verify
 * return VT_E_INVALID (errmsg says why), and so does vt_hierarchy_tiles.  Idempotent.
 * @return VT_OK, VT_E_INVALID (h NULL), VT_E_NOMEM (a grid's list of its sites'
 *         samples, 4 bytes per site, could not be made: nothing was freed, the
 *         handle is as before).
 */
VT_API int vt_hierarchy_trim(vt_hierarchy *h);

struct vt_hierarchy_info {
    size_t samples;    /* valid samples */
    size_t nodata;     /* skipped no-data samples */
    size_t hull_sites; /* sites of L0 */
    size_t tiles;      /* current number of sites */
    double zmin, zmax, amplitude;
    double l2_pct, linf_pct; /* current global errors */
    double rms, linf;        /* the same in data units */
};
VT_API void vt_hierarchy_info(const vt_hierarchy *h, struct vt_hierarchy_info *out);

/* A recorded level (k < vt_hierarchy_level_count). */
struct vt_level {
    size_t tiles;
    double linf_pct, l2_pct; /* Error (p = inf), Error (p = 2) in percent of amplitude */
    double linf, rms;        /* in data units */
};
VT_API size_t vt_hierarchy_level_count(const vt_hierarchy *h);
VT_API int vt_hierarchy_level(const vt_hierarchy *h, size_t k, struct vt_level *out);

/*
 * The insertion sequence - the importance ranking of sites: site j (0-based, in
 * insertion order; the first hull_sites are L0) is sample sample_of_site[j].
 *   out OUT [cap]; *n OUT number of sites.
 * @return VT_OK, VT_E_DST_TOO_SMALL.
 */
VT_API int vt_hierarchy_sites(const vt_hierarchy *h, uint32_t *out, size_t cap, size_t *n);

/* The height site j carries (its sample's value, quantised when quant_step > 0). */
VT_API double vt_hierarchy_site_value(const vt_hierarchy *h, size_t j);

/* Position (lattice) and value of sample k; for grids k = r*w + c. */
VT_API void vt_hierarchy_sample(const vt_hierarchy *h, size_t k, int32_t *x, int32_t *y, double *z);

/* The options the hierarchy was created with (levels points to its own copy). */
VT_API void vt_hierarchy_params_get(const vt_hierarchy *h, struct vt_hierarchy_params *out);

/* Grid inputs: *w, *h the raster size and 1 returned; scattered inputs: 0, *w = *h = 0.
 * Sample count (slots, no-data included): vt_hierarchy_sample_count. */
VT_API int vt_hierarchy_grid_size(const vt_hierarchy *h, uint32_t *w, uint32_t *hh);
VT_API size_t vt_hierarchy_sample_count(const vt_hierarchy *h);

/* Current error of sample k: f_k - (Sibson interpolant at sample k), exactly as
 * measured (a decoder of the stream computes the same double); NaN for no-data. */
VT_API double vt_hierarchy_error(const vt_hierarchy *h, size_t k);

/* Current approximation of sample k, f_k - error_k (NaN for no-data): within one
 * rounding of the interpolated value; compare errors for bit-exact checks. */
VT_API double vt_hierarchy_approx(const vt_hierarchy *h, size_t k);

/* The current tiles: per site its sample count, residual (RMS over its samples) and
 * max |error| - the cluster hierarchy.  out OUT [cap]. */
struct vt_tile {
    uint32_t site;
    uint32_t samples;
    double rms, linf;
};
VT_API int vt_hierarchy_tiles(const vt_hierarchy *h, struct vt_tile *out, size_t cap, size_t *n);

/* Debug/test aid: recompute every value (canonical Sibson, sibson.h), owner and sum
 * from scratch and compare with the incremental state - values to the tolerance
 * above (0 for scattered samples), everything else exactly.
 * @return VT_OK or VT_E_CHECK (see vt_hierarchy_errmsg). */
VT_API int vt_hierarchy_verify(vt_hierarchy *h);

VT_API const char *vt_hierarchy_errmsg(const vt_hierarchy *h);

/* ---- reports ------------------------------------------------------------------- */

enum vt_report_format { VT_REPORT_MD = 0, VT_REPORT_CSV = 1, VT_REPORT_JSON = 2 };

/*
 * The Crater Lake table of the paper for the recorded levels:
 *   Voronoi tiles | Error (p=inf) [%] | Error (p=2) [%]
 * as Markdown, CSV or JSON, written to dst[cap] (NUL-terminated); *len OUT the length
 * needed without the NUL (always set).
 * @return VT_OK, VT_E_DST_TOO_SMALL, VT_E_INVALID.
 */
VT_API int vt_hierarchy_report(const vt_hierarchy *h, enum vt_report_format fmt, char *dst,
                               size_t cap, size_t *len);

#ifdef __cplusplus
}
#endif
#endif /* VOROTERRA_HIERARCHY_H */
