/*
 * plot.h - line-and-marker charts for the command-line tool (src/cli only): series on
 * linear or logarithmic axes with ticks, labels, a title and a legend.  A chart is laid
 * out once into a list of drawing primitives; the same list is then written as SVG text
 * or rasterised into an RGB image (anti-aliased lines and markers, text in the built-in
 * bitmap font of plot_font.c), so the two outputs show the same picture.  Output is a
 * pure function of the chart: no time stamps, fixed number formats.
 */
#ifndef VT_CLI_PLOT_H
#define VT_CLI_PLOT_H

#include <stddef.h>
#include <stdint.h>

#include "cli/cli.h"
#include "voroterra/status.h"

/* One series: points (x[i], y[i]) joined in the given order.  Points with a non-finite
 * coordinate, or a coordinate <= 0 on a logarithmic axis, are skipped (counted). */
struct vt_cli_series {
    const char *name; /* legend text, UTF-8 */
    size_t n;
    const double *x, *y; /* [n], borrowed */
};

struct vt_cli_chart {
    const char *title, *xlabel, *ylabel; /* UTF-8, or NULL / "" for none */
    int logx, logy;                      /* 1 = logarithmic axis (decade ticks) */
    uint32_t width, height;              /* canvas in pixels; 0 = 800 x 500 */
    size_t nseries;
    const struct vt_cli_series *series; /* [nseries], borrowed */
};

/* Canvas limits (the layout needs room for labels and legend). */
#define VT_CLI_CHART_MIN_W 480u
#define VT_CLI_CHART_MIN_H 300u
#define VT_CLI_CHART_MAX_SIDE 4096u

/* Results of vt_cli_chart_svg / vt_cli_chart_rgb. */
enum {
    VT_CLI_CHART_OK = 0,
    VT_CLI_CHART_NOMEM = -1,
    VT_CLI_CHART_EMPTY = -2,
    VT_CLI_CHART_SIZE = -3
};

/*
 * Append the chart as a standalone SVG document to *out.  Each series is a
 * <g class="series" data-name="NAME"> holding one <polyline class="line"> (when it has
 * two or more points) and one element of class "point" per drawn point, which carries
 * data-x and data-y (the values, shortest round-trip text) and a <title> tooltip.
 *   skipped OUT (may be NULL) points not drawn (non-finite, or <= 0 on a log axis)
 * @return VT_CLI_CHART_OK, _NOMEM, _EMPTY (no drawable point at all), _SIZE (canvas).
 */
int vt_cli_chart_svg(const struct vt_cli_chart *c, struct vt_cli_buf *out, size_t *skipped);

/*
 * Rasterise the chart: *rgb = malloc'd w*h*3 bytes (row 0 = top; free()), *w, *h its size.
 * @return as vt_cli_chart_svg.
 */
int vt_cli_chart_rgb(const struct vt_cli_chart *c, uint8_t **rgb, uint32_t *w, uint32_t *h,
                     size_t *skipped);

/* 1 when path names a chart file this module writes: ends with .svg or .png. */
int vt_cli_chart_path_ok(const char *path);

/*
 * The chart as the bytes of the file `path` asks for (.svg: SVG text; .png: the raster
 * as a PNG), ready to be written (e.g. with vt_io_write_atomic_n next to other files).
 *   out     OUT *out = malloc'd bytes (free()), *len their count
 *   skipped OUT (may be NULL) as vt_cli_chart_svg
 *   err     OUT a one-line message naming path on failure
 * @return VT_OK, VT_E_INVALID (not .svg/.png, nothing to draw, canvas size),
 *         VT_E_UNSUPPORTED (.png without libpng), VT_E_NOMEM.
 */
int vt_cli_chart_encode(const struct vt_cli_chart *c, const char *path, uint8_t **out, size_t *len,
                        size_t *skipped, char *err, size_t errcap);

/* ---- plot_font.c ------------------------------------------------------------------ */

#define VT_CLI_FONT_W 5 /* glyph columns */
#define VT_CLI_FONT_H 9 /* glyph rows: 0..6 above the baseline, 7..8 descenders */

/* The glyph of code point cp: rows[r] bit 4 = leftmost column.  @return 1, or 0 when
 * the font has no such glyph (rows untouched; draw U+FFFD, a box, instead). */
int vt_cli_font_glyph(uint32_t cp, uint8_t rows[VT_CLI_FONT_H]);

/* The code point at *s, advancing *s; malformed UTF-8 yields U+FFFD and skips a byte. */
uint32_t vt_cli_utf8_next(const char **s);

#endif
