/*
 * voroterra/stream.h - the progressive level stream (docs/FORMAT.md is normative).
 *
 * A stream is a file magic, a checksummed header chunk, an optional no-data mask
 * chunk, one chunk per level and an end chunk.  Level k's chunk holds the positions
 * of the sites new in level k (a subset of the grid, or of the scattered input's
 * lattice, coded without ordering cost) and their quantised heights as residuals
 * from the Sibson prediction of the sites decoded before them.  Any prefix of
 * complete chunks decodes (voroterra/decoder.h).
 *
 * Closed loop: the encoder writes the values of a hierarchy built with
 * quant_step = q, whose sites carry z^ = q * round(z / q); the decoder rebuilds the
 * same canonical triangulation and evaluates the same Sibson interpolant, so its
 * reconstruction equals the encoder's approximation bit for bit and the hierarchy's
 * error table is the truth about the decoded output.
 */
#ifndef VOROTERRA_STREAM_H
#define VOROTERRA_STREAM_H

#include <stddef.h>
#include <stdint.h>

#include "voroterra/hierarchy.h"
#include "voroterra/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define VT_STREAM_VERSION_MAJOR 1
#define VT_STREAM_VERSION_MINOR 0

enum vt_stream_kind { VT_STREAM_GRID = 0, VT_STREAM_POINTS = 1 };

/* Where the lattice of a hierarchy lies in the user's coordinates. */
struct vt_stream_geometry {
    /* grids: sample (row r, column c) at x = x0 + c*dx, y = y0 - r*dy (the
     * ../shared/data convention; lattice point (c, r)).
     * scattered: lattice point (X, Y) at x = x0 + X*step, y = y0 + Y*step; dx = dy =
     * step.  decimals: step = 10^-decimals when >= 0 (lets writers print positions
     * with the input's digits), else -100. */
    double x0, y0, dx, dy;
    int decimals;
    char name[64];      /* data set name, NUL-terminated ("" if none) */
    const char *georef; /* georeference record (the I/O layer's "key=value" lines), or
                           NULL; borrowed by vt_stream_encode, copied into the header */
};

/* Everything the header records, as the decoder reads it back. */
struct vt_stream_info {
    unsigned version_major, version_minor;
    int kind;                  /* enum vt_stream_kind */
    uint32_t width, height;    /* grids: the raster; scattered: 0 */
    uint32_t grid_sx, grid_sy; /* grids: column c, row r lie at lattice point (c*sx, r*sy)
                                  (anisotropic spacing in true proportions); else 1 */
    int32_t bbox[4];           /* lattice bounding box xmin, ymin, xmax, ymax of the samples */
    struct vt_stream_geometry geo;
    uint64_t samples; /* valid samples the encoder measured */
    uint64_t nodata;  /* skipped no-data samples (grids: the mask chunk) */
    double zmin, zmax, amplitude;
    double quant; /* value step q: heights are integers k with z^ = k * q */
    int select;   /* enum vt_select of the encoder */
    uint64_t max_tiles;
    double max_rms_pct, max_err_pct; /* the encoder's stop options (0 = off) */
    size_t georef_len;               /* bytes of the georeference record (0 until the I/O issue) */
    size_t nlevels;
    size_t header_bytes; /* magic + header chunk + mask chunk */
};

/* A level as the header's level table records it. */
struct vt_stream_level {
    size_t tiles;            /* sites in this level (cumulative) */
    double linf, rms;        /* the encoder's errors at this level in data units (stored
                                 as float32: informative; `report --against` recomputes) */
    double linf_pct, l2_pct; /* the same in percent of the amplitude */
    uint64_t chunk_bytes;    /* bytes of this level's chunk */
    uint64_t end_offset;     /* stream bytes up to the end of this level's chunk: the
                                 prefix needed to decode it */
};

/* Per-level coding statistics of the encoder (information content of the coded
 * decisions; their sum is the chunk's range-coded body to within a few bytes). */
struct vt_stream_level_stats {
    size_t new_sites;
    double position_bits, value_bits;
    uint64_t chunk_bytes; /* the level's chunk, framing included */
    uint64_t end_offset;  /* stream bytes needed to decode the level (header, mask and
                             chunks 0..k) */
};

/*
 * Encode a hierarchy that has run (vt_hierarchy_run) with params.quant_step > 0.
 *   geo   IN  coordinates of the lattice (copied into the header)
 *   out   OUT *out = malloc'd-by-alloc stream (free with alloc, or free() when alloc is
 *             NULL), *len its size
 *   stats OUT [vt_hierarchy_level_count(h)] or NULL
 * The emission runs the decoder's own level code (same triangulation, same arithmetic),
 * and checks that every site's decoded height equals the hierarchy's.
 * @return VT_OK, VT_E_INVALID (not run, quant_step 0, a level below L0), VT_E_RANGE
 *         (a height 2^30 or more steps from 0), VT_E_NOMEM, VT_E_CHECK.
 */
VT_API int vt_stream_encode(const vt_hierarchy *h, const struct vt_stream_geometry *geo,
                            const struct vt_allocator *alloc, uint8_t **out, size_t *len,
                            struct vt_stream_level_stats *stats);

/*
 * The default value step for heights zf (float, or zd double; NaN = no data) of
 * amplitude A: the data's own step s when every value is a multiple of a power of ten
 * s >= A/1000 (then quantisation is lossless), else the largest 1-2-5 number
 * <= A/1000, so quantisation adds at most 0.05 % of the amplitude.  A flat field
 * (A = 0) gets its own power-of-ten step if it has one >= 1, else 2^-20 max(1, |z|).
 * 0 when no value is finite.
 */
VT_API double vt_stream_default_quant(const float *zf, const double *zd, size_t n);

#ifdef __cplusplus
}
#endif
#endif /* VOROTERRA_STREAM_H */
