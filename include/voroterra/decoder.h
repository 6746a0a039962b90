/*
 * voroterra/decoder.h - incremental decoder of the progressive level stream.
 *
 * Feed bytes as they arrive (any split, one byte at a time if need be); every level
 * is decoded as soon as its chunk is complete - the triangulation grows by that
 * level's sites - and an optional callback sees the decoder in that level's state,
 * where the reconstruction can be evaluated at the original samples, on any raster
 * or at given points.  Decoding can stop at a chosen level (later bytes are then
 * ignored).
 *
 * Failures are sticky and leave every level decoded before them usable:
 *   VT_E_CORRUPT      bad magic, a checksum mismatch, an impossible field;
 *   VT_E_UNSUPPORTED  a newer format version;
 *   VT_E_TRUNCATED    (from vt_decoder_finish) the input ended inside a chunk.
 * vt_decoder_errmsg says which chunk and byte offset.
 */
#ifndef VOROTERRA_DECODER_H
#define VOROTERRA_DECODER_H

#include <stddef.h>
#include <stdint.h>

#include "voroterra/delaunay.h"
#include "voroterra/status.h"
#include "voroterra/stream.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct vt_decoder vt_decoder;

/* Called after each level is decoded (level = its index, 0-based); return non-zero to
 * stop decoding there (vt_decoder_feed then returns VT_OK and ignores the rest). */
typedef int (*vt_level_fn)(void *opaque, vt_decoder *d, size_t level);

/* @return VT_OK, VT_E_INVALID, VT_E_NOMEM. */
VT_API int vt_decoder_create(const struct vt_allocator *alloc, vt_decoder **out);
VT_API void vt_decoder_destroy(vt_decoder *d);

/* Decode levels 0..max_level only (default: all).  Set before feeding. */
VT_API int vt_decoder_set_max_level(vt_decoder *d, size_t max_level);
VT_API int vt_decoder_set_callback(vt_decoder *d, vt_level_fn fn, void *opaque);

/*
 * Consume len bytes.  @return VT_OK (all consumed; more may follow), or the sticky
 * failure: VT_E_CORRUPT, VT_E_UNSUPPORTED, VT_E_NOMEM.
 */
VT_API int vt_decoder_feed(vt_decoder *d, const void *data, size_t len);

/*
 * End of input.  @return VT_OK when the stream was complete (its end chunk was read)
 * or decoding stopped at the chosen level; VT_E_TRUNCATED when it ended inside the
 * header or a chunk, or before the end chunk (the complete levels stay usable); the
 * sticky failure otherwise.
 */
VT_API int vt_decoder_finish(vt_decoder *d);

/* The sticky status (VT_OK while healthy) and a one-line description of it. */
VT_API int vt_decoder_status(const vt_decoder *d);
VT_API const char *vt_decoder_errmsg(const vt_decoder *d);

/* The header, once read.  @return VT_OK, VT_E_NOT_FOUND (not read yet). */
VT_API int vt_decoder_info(const vt_decoder *d, struct vt_stream_info *out);
VT_API int vt_decoder_level_info(const vt_decoder *d, size_t k, struct vt_stream_level *out);

/* The header's georeference record as NUL-terminated text ("" when empty or before
 * the header); owned by the decoder. */
VT_API const char *vt_decoder_georef(const vt_decoder *d);

/* Levels decoded so far (the current state is level vt_decoder_levels_done - 1). */
VT_API size_t vt_decoder_levels_done(const vt_decoder *d);

/* Sites of the current state, in stream order (level by level): position (grids:
 * column and row; scattered: lattice point) and quantised height, and the same
 * position in input coordinates. */
VT_API size_t vt_decoder_site_count(const vt_decoder *d);
VT_API int vt_decoder_site(const vt_decoder *d, size_t j, int32_t *lx, int32_t *ly, double *x,
                           double *y, double *z);

/* The decoder's triangulation of the current sites (borrowed; valid until the next
 * feed or destroy). */
VT_API const vt_delaunay *vt_decoder_triangulation(const vt_decoder *d);

/*
 * Reconstruction at the current level, evaluated with Sibson's interpolant:
 *  - eval_samples (grids): out[r*w + c] at every grid sample, NaN at no-data samples -
 *    bit-identical to the encoder's approximation at this level;
 *  - eval_raster: a w x h raster spanning the same extent (grids: the grid's corners;
 *    scattered: the lattice bounding box), row 0 = north; points outside the sites'
 *    hull get NaN (counted in *noutside, may be NULL);
 *  - eval_points: at xy[2n] in input coordinates; outside points NaN, counted (also
 *    those too far out for the lattice's coordinate range).  A
 *    point within 10^-6 lattice steps of a lattice point is evaluated at it (that is
 *    where the encoder measured a sample given in decimal coordinates).
 * @return VT_OK, VT_E_NOT_FOUND (no level decoded), VT_E_INVALID (eval_samples on a
 *         scattered stream, sizes), VT_E_CORRUPT (a level failed half way: the state is
 *         no level's), VT_E_NOMEM, VT_E_NONFINITE (a point with a NaN or infinite
 *         coordinate).
 */
VT_API int vt_decoder_eval_samples(vt_decoder *d, double *out);
VT_API int vt_decoder_eval_raster(vt_decoder *d, uint32_t w, uint32_t h, double *out,
                                  size_t *noutside);
VT_API int vt_decoder_eval_points(vt_decoder *d, size_t n, const double *xy, double *out,
                                  size_t *noutside);

/* Grids with no-data: 1 where sample r*w + c holds data (the mask chunk).  NULL for
 * scattered streams or before the header is read. */
VT_API const uint8_t *vt_decoder_valid_mask(const vt_decoder *d);

#ifdef __cplusplus
}
#endif
#endif /* VOROTERRA_DECODER_H */
