/*
 * voroterra/io.h - reading and writing the file formats of the command-line tool.
 * The only module besides src/cli that touches files.  Errors come back as a status
 * plus a one-line message naming the file and the problem.
 */
#ifndef VOROTERRA_IO_H
#define VOROTERRA_IO_H

#include <stddef.h>
#include <stdint.h>

#include "voroterra/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A height grid: z[r*w + c], row 0 = north; sample (r, c) lies at
 * x = x0 + c*dx, y = y0 - r*dy (the ../shared/data convention).  NaN = no data. */
struct vt_grid {
    float *z;
    uint32_t w, h;
    double x0, y0, dx, dy;
    size_t nodata;
    char name[64];
};

/*
 * Read a little-endian float32 grid.  With w = h = 0 the size (and georeference)
 * come from the sidecar PATH-without-.f32 + ".json" (fields width, height, dx, dy,
 * x0, y0, name); with w, h given (--size) any sidecar is ignored and x0 = y0 = 0,
 * dx = dy = 1.  The file size must be exactly 4*w*h bytes.
 * @return VT_OK, VT_E_IO (cannot open/read), VT_E_CORRUPT (size mismatch, bad json),
 *         VT_E_INVALID (no size known), VT_E_NOMEM.  err[errcap] receives a message.
 */
VT_API int vt_io_read_f32(const char *path, uint32_t w, uint32_t h, struct vt_grid *out, char *err,
                          size_t errcap);
VT_API void vt_io_grid_free(struct vt_grid *g);

/* Scattered points, as read from text. */
struct vt_points {
    double *x, *y, *z;
    size_t n;
    size_t skipped_lines; /* blank lines and '#' comments */
    double *v;            /* vt_io_read_xyzv: the value column; NULL otherwise */
};

/*
 * Read `x y z` text (blank- or comma-separated, '#' comments); every other line is an
 * error naming its line number.  "-" reads stdin.
 * @return VT_OK, VT_E_IO, VT_E_CORRUPT, VT_E_NONFINITE (NaN/inf coordinate), VT_E_NOMEM.
 */
VT_API int vt_io_read_xyz(const char *path, struct vt_points *out, char *err, size_t errcap);
/*
 * Read `x y z value` text (3-D points with a value each, e.g. for voroterra tetra --at),
 * the same syntax; x, y and z must be finite, the value may be anything strtod reads.
 * @return as vt_io_read_xyz.
 */
VT_API int vt_io_read_xyzv(const char *path, struct vt_points *out, char *err, size_t errcap);
/* Free the arrays of a vt_points (any reader); accepts NULL. */
VT_API void vt_io_points_free(struct vt_points *p);

/*
 * Quantise scattered points onto the site lattice: X = round((x - x0) / step).  The
 * step is the largest power of ten (10^-9 .. 10^6) on which every coordinate lies
 * within 1e-6 of a step, the step is not wider than the extent (unless all points
 * coincide) and the extent fits in 2^30 - 1 steps; otherwise
 * extent / (2^30 - 1).  Points falling on the same lattice point are merged (the
 * first one is kept); their count is returned.
 *   xy OUT [2*n] lattice coordinates (caller-allocated), keep OUT [n] 1 = kept.
 * @return VT_OK, VT_E_RANGE (extent not finite), VT_E_INVALID.
 */
struct vt_lattice {
    double x0, y0, step;
    int decimals; /* step = 10^-decimals (decimals may be <= 0), or -100 for a non-decimal
                     step: lets writers print positions with exactly the input's digits */
};
VT_API int vt_io_quantise(const struct vt_points *p, struct vt_lattice *lat, int32_t *xy,
                          uint8_t *keep, size_t *merged);

/*
 * Write `len` bytes to `path` atomically: into a temporary file in the same folder,
 * then rename, so a failure never leaves a half-written file.  "-" writes stdout.
 * @return VT_OK, VT_E_IO.
 */
VT_API int vt_io_write_atomic(const char *path, const void *data, size_t len, char *err,
                              size_t errcap);

/*
 * The same for several files that belong together: every file is first written to its
 * temporary, and only when all of them are complete are they renamed into place (a
 * failure leaves every earlier output untouched and no temporary behind).  Paths "-"
 * are written to stdout after the renames.
 * @return VT_OK, VT_E_IO, VT_E_NOMEM.
 */
VT_API int vt_io_write_atomic_n(size_t n, const char *const *paths, const void *const *data,
                                const size_t *lens, char *err, size_t errcap);

/* ---- ESRI ASCII grid (.asc; always built) -------------------------------------------
 *
 *     ncols 4            header keys in any order, case-insensitive:
 *     nrows 3            ncols, nrows; xllcorner or xllcenter; yllcorner or yllcenter;
 *     xllcorner 100.0    cellsize, or dx and dy; NODATA_value (optional)
 *     yllcorner 200.0
 *     cellsize 10
 *     NODATA_value -9999
 *     1 2 3 4            then nrows x ncols numbers, row 0 = north, separated by any
 *     ...                white space (rows may wrap across lines)
 *
 * A corner georeference names the outer corner of the lower-left cell, a centre one
 * that cell's centre; the grid's sample (r, c) is the centre of cell (r, c), so
 *     x0 = xllcorner + dx/2   (= xllcenter)
 *     y0 = yllcorner + (nrows - 1/2) dy   (= yllcenter + (nrows - 1) dy).
 */

/*
 * Read an ESRI ASCII grid.  Values equal to NODATA_value (also after rounding both to
 * float) and non-finite values become NaN, counted in out->nodata; out->name is the
 * file's base name without .asc.  Every error names the file and, where it has one,
 * the line ("dem.asc:7: expected a number, got 'x'").
 *   path IN  the file ("-" = stdin), borrowed
 *   out  OUT the grid (free with vt_io_grid_free; zeroed on failure)
 * @return VT_OK, VT_E_IO (cannot open/read), VT_E_CORRUPT (malformed header, a bad
 *         value, too few or too many values), VT_E_INVALID (grid too large: more than
 *         2^31 samples or a side above VT_COORD_MAX), VT_E_NOMEM.
 * Thread-safe (no shared state).
 */
VT_API int vt_io_read_asc(const char *path, struct vt_grid *out, char *err, size_t errcap);

/*
 * Format a grid as ESRI ASCII text: xllcorner/yllcorner (or, when only the centre form
 * reproduces g's x0 and y0 exactly on reading, xllcenter/yllcenter), cellsize (dx and dy
 * when they differ), NODATA_value (-9999, or the first of -99999, -999999, ... that no
 * sample equals), then one line per row, each value the shortest text that reads back
 * to the same float.
 *   g   IN  the grid, borrowed (w, h >= 1, dx, dy > 0 and finite)
 *   out OUT *out = malloc'd text (free()), *len its length (without the final NUL)
 * @return VT_OK, VT_E_INVALID (empty grid, bad spacing), VT_E_NOMEM.
 */
VT_API int vt_io_format_asc(const struct vt_grid *g, char **out, size_t *len, char *err,
                            size_t errcap);

/* vt_io_format_asc written with vt_io_write_atomic ("-" = stdout).
 * @return VT_OK, VT_E_INVALID, VT_E_NOMEM, VT_E_IO. */
VT_API int vt_io_write_asc(const char *path, const struct vt_grid *g, char *err, size_t errcap);

/* ---- OpenEXR (when vt_io_features() lists "exr"; the OpenEXRCore C API) --------------
 *
 * Without OpenEXR in the build every function below returns VT_E_UNSUPPORTED with the
 * message "PATH: this build has no OpenEXR support (libopenexr-dev)".
 */

/*
 * Read one channel of an OpenEXR file as a height grid.  The first part of the file is
 * read, scanline or tiled (tiled: the full-resolution level of mip/rip maps); FLOAT,
 * HALF and UINT channels are converted to float (UINT above 2^24 rounds).  The grid is
 * the data window: w = max.x - min.x + 1, h = max.y - min.y + 1, row 0 = min.y (the top
 * of the image, north).  Its geometry is the pixel coordinates, x0 = min.x,
 * y0 = -min.y, dx = dy = 1 (x = pixel x, y = -pixel y), unless the file carries the
 * double attributes voroterra.x0, voroterra.y0, voroterra.dx and voroterra.dy (as
 * vt_io_write_exr writes them; dx, dy > 0), which then place the data window's first
 * sample.  A string attribute voroterra.name becomes out->name (else the file's base
 * name without .exr).  NaN and infinite samples become NaN (no data), counted in
 * out->nodata.
 *   path    IN  the file ("-" = stdin), borrowed; read whole into memory
 *   channel IN  the channel's exact name, or NULL for the default: "Z", else "Y",
 *               else the only channel
 *   out     OUT the grid (free with vt_io_grid_free; zeroed on failure)
 * @return VT_OK, VT_E_IO (cannot open/read), VT_E_CORRUPT (not an OpenEXR file, a
 *         damaged header or chunk, truncated data), VT_E_NOT_FOUND (no such channel, or
 *         no default: the message lists the channels), VT_E_UNSUPPORTED (deep data, a
 *         subsampled channel, no OpenEXR in this build), VT_E_INVALID (more than 2^31
 *         samples or a side above VT_COORD_MAX), VT_E_NOMEM.
 * Thread-safe (each call has its own OpenEXR context; no output on stderr).
 */
VT_API int vt_io_read_exr(const char *path, const char *channel, struct vt_grid *out, char *err,
                          size_t errcap);

/*
 * The channel names of an OpenEXR file's first part, in the file's (alphabetical) order,
 * as "A, B, Z" in names[cap] (truncated to fit, always NUL-terminated when cap > 0).
 *   count OUT (may be NULL) the number of channels
 * @return VT_OK, VT_E_IO, VT_E_CORRUPT, VT_E_UNSUPPORTED, VT_E_NOMEM.
 */
VT_API int vt_io_exr_channels(const char *path, char *names, size_t cap, size_t *count, char *err,
                              size_t errcap);

/* A header attribute for vt_io_write_exr. */
enum vt_exr_attr_type { VT_EXR_ATTR_INT = 0, VT_EXR_ATTR_DOUBLE = 1, VT_EXR_ATTR_STRING = 2 };
struct vt_exr_attr {
    const char *name; /* 1..31 bytes, not a name OpenEXR reserves (channels, dataWindow...) */
    int type;         /* enum vt_exr_attr_type */
    int32_t i;        /* VT_EXR_ATTR_INT */
    double d;         /* VT_EXR_ATTR_DOUBLE */
    const char *s;    /* VT_EXR_ATTR_STRING (NUL-terminated) */
};

/* What vt_io_write_exr writes: a single-part scanline image, FLOAT channels, ZIP. */
struct vt_exr_image {
    uint32_t w, h;                /* data window size, 1..VT_COORD_MAX each */
    int32_t x_min, y_min;         /* data window origin (= display window); usually 0, 0 */
    size_t nchannels;             /* 1..64 */
    const char *const *names;     /* [nchannels] distinct channel names (1..255 bytes) */
    const float *const *channels; /* [nchannels] each [w*h], row-major, row 0 = y_min */
    size_t nattrs;
    const struct vt_exr_attr *attrs; /* [nattrs], may be NULL when nattrs = 0 */
};

/*
 * Encode an image as an OpenEXR file in memory (nothing touches the disk).
 *   img IN  borrowed
 *   out OUT *out = malloc'd bytes (free()), *len their count
 * @return VT_OK, VT_E_INVALID (sizes, names, an attribute OpenEXR refuses),
 *         VT_E_NOMEM, VT_E_UNSUPPORTED (no OpenEXR in this build).
 */
VT_API int vt_io_encode_exr(const struct vt_exr_image *img, uint8_t **out, size_t *len, char *err,
                            size_t errcap);

/* vt_io_encode_exr written with vt_io_write_atomic ("-" = stdout): never a half-written
 * file.  @return those of vt_io_encode_exr, VT_E_IO. */
VT_API int vt_io_write_exr(const char *path, const struct vt_exr_image *img, char *err,
                           size_t errcap);

/* The optional formats this build has, space-separated ("exr geographiclib vtk png", or
 * a subset, or ""). */
VT_API const char *vt_io_features(void);

/* ---- PNG images (when vt_io_features() lists "png"; libpng's simplified API) --------
 *
 * Previews and plots only: 8-bit RGB or RGBA, no metadata chunks (no time stamp), so
 * identical pixels give identical bytes.  Without libpng in the build both functions
 * return VT_E_UNSUPPORTED with the message "PATH: this build has no PNG support
 * (libpng-dev)" ("png: ..." from vt_io_encode_png).
 */

/* Largest accepted image side. */
#define VT_PNG_SIDE_MAX 65535u

/*
 * Encode an image as PNG in memory (nothing touches the disk).
 *   w, h     IN  1..VT_PNG_SIDE_MAX
 *   channels IN  3 (RGB) or 4 (RGBA, straight alpha)
 *   pixels   IN  borrowed; row r starts at pixels + r*stride, row 0 = top
 *   stride   IN  bytes per row, >= w*channels
 *   out      OUT *out = malloc'd bytes (free()), *len their count
 * @return VT_OK, VT_E_INVALID (sizes, channels), VT_E_NOMEM, VT_E_UNSUPPORTED (no libpng
 *         in this build).  Thread-safe.
 */
VT_API int vt_io_encode_png(uint32_t w, uint32_t h, unsigned channels, const uint8_t *pixels,
                            size_t stride, uint8_t **out, size_t *len, char *err, size_t errcap);

/* vt_io_encode_png written with vt_io_write_atomic ("-" = stdout): never a half-written
 * file; messages name the path.  @return those of vt_io_encode_png, VT_E_IO. */
VT_API int vt_io_write_png(const char *path, uint32_t w, uint32_t h, unsigned channels,
                           const uint8_t *pixels, size_t stride, char *err, size_t errcap);

#ifdef __cplusplus
}
#endif
#endif /* VOROTERRA_IO_H */
