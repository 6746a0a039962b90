/* cli.h - shared pieces of the voroterra command-line tool (src/cli only). */
#ifndef VT_CLI_H
#define VT_CLI_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "voroterra/decoder.h"
#include "voroterra/geo.h"
#include "voroterra/hierarchy.h"
#include "voroterra/io.h"

/* Exit codes of every command. */
enum { VT_EXIT_OK = 0, VT_EXIT_USAGE = 1, VT_EXIT_DATA = 2 };

/* Print "voroterra CMD: message" to stderr (one line) and return `code`. */
int vt_cli_fail(int code, const char *cmd, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Parse an unsigned decimal integer in [lo, hi]; returns 0 on success. */
int vt_cli_parse_size(const char *s, unsigned long long lo, unsigned long long hi,
                      unsigned long long *out);
/* Parse "WxH" with both in [1, hi]; returns 0 on success. */
int vt_cli_parse_wxh(const char *s, unsigned long hi, unsigned long *w, unsigned long *h);

/* ---- cli_util.c ---------------------------------------------------------------- */

/* 1 when s ends with suf. */
int vt_cli_ends_with(const char *s, const char *suf);

/* A growing text/byte buffer.  Start from { NULL, 0, 0 }; p is NUL-terminated whenever
 * it is non-NULL; free with vt_cli_buf_free. */
struct vt_cli_buf {
    char *p;
    size_t len, cap;
};
/* Append printf-formatted text / raw bytes.  @return 0, or -1 when out of memory (the
 * buffer keeps what it had). */
int vt_cli_buf_printf(struct vt_cli_buf *b, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
int vt_cli_buf_append(struct vt_cli_buf *b, const void *data, size_t len);
void vt_cli_buf_free(struct vt_cli_buf *b);

/*
 * Read a whole file ("-" = stdin) into *data (malloc'd, NUL-terminated, free()), *len
 * its size.  @return VT_OK, VT_E_IO or VT_E_NOMEM, with "PATH: problem" in err[errcap].
 */
int vt_cli_read_file(const char *path, uint8_t **data, size_t *len, char *err, size_t errcap);

/* v as the shortest of %.15g, %.16g, %.17g that reads back to the same double; with
 * decimals in [0, 12], exactly that many digits after the point (positions on a
 * decimal lattice); non-finite values print as nan, inf, -inf.  buf[cap >= 32]. */
void vt_cli_format_double(char *buf, size_t cap, double v, int decimals);

/* Append "x y z\n": x and y with vt_cli_format_double(decimals), z with the shortest
 * round trip.  @return 0 or -1 (out of memory). */
int vt_cli_buf_xyz(struct vt_cli_buf *b, double x, double y, double z, int decimals);

/* Append s as a JSON string literal (quoted, escaped).  @return 0 or -1. */
int vt_cli_buf_json_string(struct vt_cli_buf *b, const char *s);

/*
 * One row of the per-level table that `compress` and `report` print.  From it:
 *   bits/sample = 8 * bytes / samples   (3 decimals; "-" / null when samples = 0)
 *   ratio       = 2 * samples / bytes   (1 decimal; against a 16-bit raw DEM, as in the
 *                                        paper; "-" / null when bytes = 0)
 * bytes is the stream prefix needed to decode the level (its end offset).
 */
struct vt_cli_level_row {
    size_t tiles;
    double linf_pct, l2_pct; /* percent of the amplitude, printed with 4 decimals */
    uint64_t bytes;
    uint64_t samples;
};

/*
 * Append the table of rows[n] to *out:
 *   VT_REPORT_MD    | tiles | E∞ % | E₂ % | bytes | bits/sample | ratio |  (+ alignment row)
 *   VT_REPORT_CSV   tiles,linf_pct,l2_pct,bytes,bits_per_sample,ratio
 *   VT_REPORT_JSON  {"levels":[{"tiles":..,"linf_pct":..,"l2_pct":..,"bytes":..,
 *                   "bits_per_sample":..,"ratio":..},...]}
 * Every format ends with a newline.  Percentages always use %.4f, so two tables of the
 * same stream compare equal as text.
 * @return 0, or -1 (out of memory, or an unknown fmt).
 */
int vt_cli_level_table(enum vt_report_format fmt, size_t n, const struct vt_cli_level_row *rows,
                       struct vt_cli_buf *out);

/* The report format a path asks for: .csv, .json, else (.md or "-") Markdown. */
enum vt_report_format vt_cli_report_format(const char *path);

/* 1 when path is "-" or ends with .md, .csv or .json. */
int vt_cli_report_path_ok(const char *path);

/* Bytes per vt_decoder_feed call: the stream reaches the decoder in pieces, as it would
 * from a pipe, which keeps the incremental path exercised. */
#define VT_CLI_FEED_CHUNK ((size_t)65536)

/*
 * Feed data[len] to d in VT_CLI_FEED_CHUNK pieces (stopping early at the first failure
 * or once *stop becomes non-zero; stop may be NULL), then vt_decoder_finish.
 * @return the first failing feed status, else vt_decoder_finish's status.
 */
int vt_cli_decode_bytes(vt_decoder *d, const uint8_t *data, size_t len, const int *stop);

/* The decoder's one-line description of its state, or vt_strerror(status) if empty. */
const char *vt_cli_decoder_problem(const vt_decoder *d, int status);

/* "levels 0..4 of 0..8 are complete" and the like, for `done` of `total` levels. */
void vt_cli_levels_text(char *buf, size_t cap, size_t done, size_t total);

/* ---- originals: the input a stream was made from (report/export --against) ---- */

struct vt_cli_original {
    const char *path;
    int grid;         /* 1: a grid (.f32), 0: points (.xyz or "-") */
    struct vt_grid g; /* grids: the samples (NaN = no data) */
    double *xy, *z;   /* points with a finite z, [2n] and [n]; after vt_cli_original_match
                         moved onto the stream's lattice, later duplicates dropped */
    double *lxy;      /* after vt_cli_original_match: [2n] their lattice positions */
    size_t n;
    size_t nonfinite; /* points skipped for a non-finite z (no-data) */
    size_t merged;    /* after match: points dropped for sharing a lattice position with an
                         earlier point (as the encoder did) */
};

/*
 * Read ORIGINAL: NAME.f32 with NAME.json, or a bare .f32 of w x h samples when w, h > 0
 * (--size), NAME.exr (the default channel), NAME.asc; NAME.xyz or "-" (points).  On
 * failure prints "voroterra CMD: problem" and returns the exit code (VT_EXIT_USAGE for an
 * unknown format or a grid of unknown size, VT_EXIT_DATA otherwise); VT_EXIT_OK on
 * success.  Free with vt_cli_original_free.
 */
int vt_cli_original_read(const char *cmd, const char *path, unsigned long w, unsigned long h,
                         struct vt_cli_original *o);
/* The same with the raster options of cli_raster.c (--size, --channel): grids may be
 * .f32, .exr or .asc, read as compress reads its input. */
struct vt_cli_raster_opts;
int vt_cli_original_read_raster(const char *cmd, const char *path,
                                const struct vt_cli_raster_opts *ro, struct vt_cli_original *o);

/*
 * Check that ORIGINAL belongs to the stream d has read the header of (input = the
 * stream's name in messages): the same kind; grids: the same size and the same no-data
 * samples as the stream's mask; points: moved where the encoder measured them - onto
 * the stream's lattice, X = round((x - x0) / step) evaluated at x0 + X*step - and those
 * sharing a lattice position with an earlier point dropped.  Prints the problem and
 * returns the exit code (VT_EXIT_USAGE for a kind mismatch, VT_EXIT_DATA otherwise).
 */
int vt_cli_original_match(const char *cmd, struct vt_cli_original *o, const char *input,
                          const vt_decoder *d);

void vt_cli_original_free(struct vt_cli_original *o);

/* ---- cli_geo.c: geographic coordinates (voroterra/geo.h, docs/IO.md) ----------- */

/* A --crs request: lonlat (choose the projection from the data), utm:ZONE[n|s],
 * ups:n|s, tm (centred on the data) or tm:LON0. */
struct vt_cli_crs {
    int given;               /* --crs was given */
    int forced;              /* a projection was named */
    struct vt_geo_proj proj; /* forced: it (north -1 = from the data, TM lon0 NaN = centred) */
    const char *spec;        /* the option's text */
};

/* Parse --crs SPEC (also: fail when this build has no GeographicLib).  @return 0, or the
 * exit code after printing the error. */
int vt_cli_parse_crs(const char *cmd, const char *spec, struct vt_cli_crs *out);

/* The geographic side of one command: the record, and for projected scattered input the
 * plane origin of the rounded positions (x = ox + lattice offset). */
struct vt_cli_geo {
    struct vt_georef ref;
    int project; /* coordinates are a projection of lon/lat input */
    double ox, oy;
    char text[1024]; /* the record's text ("" = none) */
};

/*
 * compress, scattered input with --crs: p holds lon lat; project it in place (choose the
 * projection, round to the metric step of vt_geo_lattice_step), leaving offsets from
 * (g->ox, g->oy) for vt_io_quantise, and make the record.  A note on stderr unless quiet.
 * @return 0 or the exit code after printing the error.
 */
int vt_cli_geo_points(const char *cmd, const char *input, const struct vt_cli_crs *crs,
                      struct vt_points *p, struct vt_cli_geo *g, int quiet);

/* compress, a grid with --crs lonlat: ground spacing at its centre, prm->grid_sx/sy, the
 * record, a note unless quiet.  @return 0 or the exit code. */
int vt_cli_geo_grid(const char *cmd, const char *input, const struct vt_cli_crs *crs,
                    const struct vt_grid *gr, struct vt_hierarchy_params *prm, struct vt_cli_geo *g,
                    int quiet);

/* compress: the plane origin and the record into the stream geometry (g is retained:
 * geo->georef points into it). */
void vt_cli_geo_geometry(const struct vt_cli_geo *g, struct vt_stream_geometry *geo);

/* decode, report: parse a stream's record (text from vt_decoder_georef).  A record this
 * version cannot use is an error when need is set or it says input=lonlat, else ignored
 * (plain coordinates).  @return 0 or the exit code. */
int vt_cli_geo_stream(const char *cmd, const char *input, const char *text, int need,
                      struct vt_cli_geo *g);

/* lon/lat xy[2n] to the stream's plane, in place, rounded to the record's step on the
 * stream's lattice as compress placed its points (no-op unless g->project).  what names
 * the points' file.  @return 0 or the exit code. */
int vt_cli_geo_to_plane(const char *cmd, const char *what, const struct vt_cli_geo *g,
                        const struct vt_stream_geometry *geo, size_t n, double *xy);

/* Plane x[n], y[n] to lon, lat in place (no-op unless g->project).  @return 0 or the
 * exit code. */
int vt_cli_geo_to_lonlat(const char *cmd, const char *what, const struct vt_cli_geo *g, size_t n,
                         double *x, double *y);

/* ---- cli_raster.c: height rasters (.f32, .exr, .asc) in and out ---------------- */

/* 1 when path names a raster format: .f32, .exr or .asc. */
int vt_cli_is_raster(const char *path);

/* How a raster input is read: --size (a bare .f32), --channel (.exr). */
struct vt_cli_raster_opts {
    unsigned long w, h;  /* --size WxH, 0 = none (the .json sidecar) */
    const char *channel; /* --channel NAME, NULL = the default (Z, else Y, else the only) */
};

/* Usage check: --channel only for .exr, --size not for .exr/.asc.  @return VT_EXIT_OK,
 * or VT_EXIT_USAGE after printing the problem. */
int vt_cli_raster_opts_check(const char *cmd, const char *path, const struct vt_cli_raster_opts *o);

/*
 * Read a raster the same way for every command: NAME.f32 (+ .json, or o->w x o->h),
 * NAME.exr (o->channel), NAME.asc.  NaN = no data (g->nodata counts it).  On failure
 * prints "voroterra CMD: problem" and returns the exit code: VT_EXIT_USAGE for option
 * problems, an .f32 of unknown size and an .exr channel that is not there or not
 * unique; VT_EXIT_DATA otherwise (unreadable, damaged, truncated, no OpenEXR in this
 * build).  g: free with vt_io_grid_free.
 */
int vt_cli_read_raster(const char *cmd, const char *path, const struct vt_cli_raster_opts *o,
                       struct vt_grid *g);

/* A raster output of decode (-o OUT.exr | OUT.asc): node (r, c) at x0 + c*dx, y0 - r*dy. */
struct vt_cli_raster_out {
    const char *path;    /* OUT.exr or OUT.asc */
    const char *stream;  /* the stream's file (messages, the source attribute; "-" = stdin) */
    int error_channel;   /* .exr: add "error" = reconstruction - original (needs against) */
    int tile_channel;    /* .exr: add "tile" = stream index of the nearest site */
    const char *against; /* the original raster (.f32 of this size, .exr, .asc) */
    const char *channel; /* --channel of an .exr original, or NULL */
    uint32_t w, h;
    double x0, y0, dx, dy;
    int resampled; /* --grid WxH (else the stream's own samples) */
};

/*
 * Encode the reconstruction z[w*h] (decoder d at level `level`) as ro->path asks:
 * OpenEXR (FLOAT channels Z [, error] [, tile], ZIP, the voroterra.* attributes of
 * docs/IO.md) or ESRI ASCII, into *bytes (a fresh buffer; free with vt_cli_buf_free).
 * Prints the problem and returns the exit code (VT_EXIT_DATA) on failure.
 */
int vt_cli_raster_encode(const char *cmd, const struct vt_cli_raster_out *ro, const vt_decoder *d,
                         size_t level, const double *z, struct vt_cli_buf *bytes);

int vt_cmd_triangulate(int argc, char **argv);
int vt_cmd_demo(int argc, char **argv);
int vt_cmd_compress(int argc, char **argv);
int vt_cmd_decode(int argc, char **argv);
int vt_cmd_info(int argc, char **argv);
int vt_cmd_report(int argc, char **argv);
int vt_cmd_render(int argc, char **argv);
int vt_cmd_plot(int argc, char **argv);
int vt_cmd_export(int argc, char **argv);
int vt_cmd_tetra(int argc, char **argv);

#endif
