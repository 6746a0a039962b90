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
};

/*
 * Read `x y z` text (blank- or comma-separated, '#' comments); every other line is an
 * error naming its line number.  "-" reads stdin.
 * @return VT_OK, VT_E_IO, VT_E_CORRUPT, VT_E_NONFINITE (NaN/inf coordinate), VT_E_NOMEM.
 */
VT_API int vt_io_read_xyz(const char *path, struct vt_points *out, char *err, size_t errcap);
VT_API void vt_io_points_free(struct vt_points *p);

/*
 * Quantise scattered points onto the site lattice: X = round((x - x0) / step).  The
 * step is the largest power of ten (10^-9 .. 10^6) on which every coordinate lies
 * within 1e-6 of a step and the extent fits in 2^30 - 1 steps; otherwise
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

/* The optional formats this build has, space-separated ("exr geographiclib vtk", or
 * a subset, or ""). */
VT_API const char *vt_io_features(void);

#ifdef __cplusplus
}
#endif
#endif /* VOROTERRA_IO_H */
