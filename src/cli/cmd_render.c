/*
 * cmd_render.c - `voroterra render`: a hillshaded PNG preview of a stream's level or of
 * an original raster, optionally with a hypsometric colour ramp and the level's Voronoi
 * tiles and sites overlaid.
 *
 * Shading.  The gradient comes from Horn's 3x3 operator (B. K. P. Horn, "Hill shading
 * and the reflectance map", Proc. IEEE 69(1), 1981): the east-west difference of each
 * of the three rows, weighted 1-2-1, and likewise for north-south.  At the raster's
 * edges and next to no-data a row's difference becomes one-sided (divided by the
 * spacing it spans) and a row without any difference is left out, so a plane has the
 * same gradient at every pixel and shades uniformly right up to the edges and holes.
 * The shade is Lambert's law, max(0, n . l), for the unit normal n of the surface
 * z * zfactor and a light from azimuth 315 degrees (north-west, clockwise from north)
 * at altitude 45 degrees: flat ground gets sin(45 degrees) = 0.71 (grey 180).
 *
 * Vertical exaggeration.  Grids often come in grid units (dx = 1) with heights in
 * metres, so zfactor = 1 is rarely right.  The default makes the relief ratio - the
 * amplitude over the geometric mean of the extent's sides - 0.1 (for example 1000 m
 * of relief over 10 km, a mountain landscape shaded at true scale):
 *     zfactor = 0.1 * sqrt(extent_x * extent_y) / amplitude.
 * It depends only on the extent and the amplitude - the stream header's, or the
 * original's, which are the same numbers - so an original and every level of its
 * stream are shaded alike whatever the raster.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "voroterra/decoder.h"
#include "voroterra/delaunay.h"
#include "voroterra/io.h"

static const char *cmd = "render";

#define RENDER_SIDE_MAX 16384ul
#define RENDER_PIXELS_MAX ((uint64_t)1 << 26)
#define DEFAULT_LONG_MAX 2048.0 /* scattered streams: default raster long side, at most */
#define DEFAULT_LONG_MIN 256.0  /* ... and at least */
#define RELIEF_RATIO 0.1

/* Overlay colours (--tiles). */
static const uint8_t tile_rgb[3] = { 230, 40, 30 };
static const uint8_t site_rgb[3] = { 20, 50, 210 };

static void render_usage(FILE *f)
{
    fprintf(f,
            "usage: voroterra render IN -o OUT.png [--level K] [--size WxH] [--tiles] [--color]\n"
            "                        [--zfactor Z] [--azimuth DEG] [--altitude DEG]\n"
            "                        [--nodata transparent|RRGGBB] [--channel NAME] [--quiet]\n"
            "\n"
            "Write a hillshaded PNG preview of a height field: a level of the progressive\n"
            "stream IN.vtz ('-' = stdin), or an original raster - IN.f32 (with IN.json, or\n"
            "--size WxH), IN.exr or IN.asc, read as compress reads it - so that originals\n"
            "and levels render alike.\n"
            "\n"
            "  --level K       the stream level to render, 0-based as in 'decode --level'\n"
            "                  (default: the last level); not for an original\n"
            "  --size WxH      streams: the raster to evaluate the level on (W, H >= 2),\n"
            "                  spanning the data's extent, row 0 = north.  Grid streams default\n"
            "                  to their own grid; scattered streams to about one pixel per\n"
            "                  sample, %g to %g pixels on the long side, in the bounding box's\n"
            "                  proportions.  Originals: the size of a bare .f32\n"
            "  --tiles         overlay the level's Voronoi tiles (pixels whose nearest site\n"
            "                  differs from the right or lower neighbour's, red) and its\n"
            "                  sites (3x3 dots, blue); streams only\n"
            "  --color         blend the shading with a hypsometric colour ramp over the\n"
            "                  height range (green, tan, brown, grey, white); default grey\n"
            "  --zfactor Z     vertical exaggeration (default: relief ratio %g, i.e.\n"
            "                  Z = %g sqrt(extent_x extent_y) / amplitude; printed on stderr)\n"
            "  --azimuth DEG   light direction, clockwise from north (default 315)\n"
            "  --altitude DEG  light elevation above the horizon, 0..90 (default 45)\n"
            "  --channel NAME  the channel of an .exr original (default: Z, else Y, else the\n"
            "                  only channel)\n"
            "  --nodata C      colour of no-data pixels (grid no-data, outside the sites'\n"
            "                  hull): 'transparent' (default; the PNG is RGBA when such\n"
            "                  pixels exist, else RGB) or a hex colour RRGGBB (RGB)\n"
            "  -o OUT.png      the image ('-' = stdout), written atomically\n"
            "  --quiet         no summary line on stderr\n"
            "\n"
            "Shading: Horn's gradient and Lambert's law (docs/IO.md).  The same input and\n"
            "options always give the same bytes.  Exit status: 0 ok, 1 usage, 2 data or I/O\n"
            "error; on failure no file is written.\n",
            DEFAULT_LONG_MIN, DEFAULT_LONG_MAX, RELIEF_RATIO, RELIEF_RATIO);
}

struct opts {
    const char *input, *out, *channel;
    long long level; /* -1: the last */
    unsigned long w, h;
    int tiles, color, quiet;
    int have_zf;
    double zf, azimuth, altitude;
    int nodata_rgb; /* 0: transparent */
    uint8_t nodata[3];
};

/* The raster to shade: z[r*w + c] (NaN = no data), spacing dx, dy in input units. */
struct field {
    double *z;
    uint32_t w, h;
    double dx, dy;
    double zmin, zmax;   /* colour ramp and amplitude */
    double ext_x, ext_y; /* extent, input units */
};

static int parse_double(const char *s, double lo, double hi, double *out)
{
    char *end;
    double v;
    if (!s || !*s)
        return -1;
    v = strtod(s, &end);
    if (*end || !isfinite(v) || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

static int parse_hex_rgb(const char *s, uint8_t rgb[3])
{
    int i;
    unsigned long v;
    char *end;
    if (*s == '#')
        s++;
    for (i = 0; i < 6; i++)
        if (!((s[i] >= '0' && s[i] <= '9') || (s[i] >= 'a' && s[i] <= 'f') ||
              (s[i] >= 'A' && s[i] <= 'F')))
            return -1;
    if (s[6])
        return -1;
    v = strtoul(s, &end, 16);
    rgb[0] = (uint8_t)(v >> 16), rgb[1] = (uint8_t)(v >> 8), rgb[2] = (uint8_t)v;
    return 0;
}

/* An original raster (else a stream). */
static int is_raster(const char *path)
{
    return vt_cli_ends_with(path, ".f32") || vt_cli_ends_with(path, ".exr") ||
           vt_cli_ends_with(path, ".asc");
}

static int parse_args(int argc, char **argv, struct opts *o, int *done)
{
    int a;
    memset(o, 0, sizeof *o);
    o->level = -1, o->azimuth = 315, o->altitude = 45;
    *done = 0;
    for (a = 1; a < argc; a++) {
        const char *s = argv[a], *v = a + 1 < argc ? argv[a + 1] : NULL;
        if (!strcmp(s, "--help") || !strcmp(s, "-h")) {
            render_usage(stdout);
            *done = 1;
            return VT_EXIT_OK;
        } else if (!strcmp(s, "--level")) {
            unsigned long long k;
            if (vt_cli_parse_size(v, 0, UINT32_MAX, &k))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--level needs a level index (0-based)");
            o->level = (long long)k;
            a++;
        } else if (!strcmp(s, "-o") || !strcmp(s, "--output")) {
            if (!v || !*v)
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "-o needs OUT.png or -");
            o->out = v;
            a++;
        } else if (!strcmp(s, "--size")) {
            if (vt_cli_parse_wxh(v, RENDER_SIDE_MAX, &o->w, &o->h) ||
                (uint64_t)o->w * o->h > RENDER_PIXELS_MAX)
                return vt_cli_fail(VT_EXIT_USAGE, cmd,
                                   "--size needs WxH with W, H <= %lu and W*H <= 2^26, e.g. "
                                   "1024x768",
                                   RENDER_SIDE_MAX);
            a++;
        } else if (!strcmp(s, "--zfactor")) {
            if (parse_double(v, 1e-12, 1e12, &o->zf) || !(o->zf > 0))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--zfactor needs a number in [1e-12, 1e12]");
            o->have_zf = 1;
            a++;
        } else if (!strcmp(s, "--azimuth")) {
            if (parse_double(v, -360, 360, &o->azimuth))
                return vt_cli_fail(VT_EXIT_USAGE, cmd,
                                   "--azimuth needs degrees in [-360, 360], e.g. 315");
            a++;
        } else if (!strcmp(s, "--altitude")) {
            if (parse_double(v, 0, 90, &o->altitude))
                return vt_cli_fail(VT_EXIT_USAGE, cmd,
                                   "--altitude needs degrees in [0, 90], e.g. 45");
            a++;
        } else if (!strcmp(s, "--nodata")) {
            if (v && !strcmp(v, "transparent")) {
                o->nodata_rgb = 0;
            } else if (v && !parse_hex_rgb(v, o->nodata)) {
                o->nodata_rgb = 1;
            } else {
                return vt_cli_fail(VT_EXIT_USAGE, cmd,
                                   "--nodata needs 'transparent' or a colour RRGGBB, e.g. 808080");
            }
            a++;
        } else if (!strcmp(s, "--channel")) {
            if (!v || !*v)
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--channel needs an .exr channel name");
            o->channel = v;
            a++;
        } else if (!strcmp(s, "--tiles")) {
            o->tiles = 1;
        } else if (!strcmp(s, "--color") || !strcmp(s, "--colour")) {
            o->color = 1;
        } else if (!strcmp(s, "--quiet") || !strcmp(s, "-q")) {
            o->quiet = 1;
        } else if (s[0] == '-' && s[1]) {
            vt_cli_fail(VT_EXIT_USAGE, cmd, "unknown option '%s'", s);
            render_usage(stderr);
            return VT_EXIT_USAGE;
        } else if (!o->input) {
            o->input = s;
        } else {
            return vt_cli_fail(VT_EXIT_USAGE, cmd, "more than one input ('%s', '%s')", o->input, s);
        }
    }
    if (!o->input) {
        vt_cli_fail(VT_EXIT_USAGE, cmd, "no input");
        render_usage(stderr);
        return VT_EXIT_USAGE;
    }
    if (!o->out)
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "no output: give -o OUT.png");
    if (strcmp(o->out, "-") && !vt_cli_ends_with(o->out, ".png"))
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "%s: unknown output format (want .png)", o->out);
    if (vt_cli_ends_with(o->input, ".xyz"))
        return vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "%s: scattered points have no raster to shade: compress them and "
                           "render the stream",
                           o->input);
    if (is_raster(o->input)) {
        if (o->level >= 0)
            return vt_cli_fail(VT_EXIT_USAGE, cmd,
                               "--level needs a stream: %s is an original raster", o->input);
        if (o->tiles)
            return vt_cli_fail(VT_EXIT_USAGE, cmd,
                               "--tiles needs a stream: %s is an original raster, it has no tiles",
                               o->input);
    }
    return VT_EXIT_OK;
}

/* ---- shading ---------------------------------------------------------------------- */

/* East-west slope of row rr at column c: a central difference, one-sided next to an
 * edge or no-data, or none (returns 0). */
static int row_slope(const struct field *f, long rr, long c, double *out)
{
    const double *row = f->z + (size_t)rr * f->w;
    int l = c > 0 && !isnan(row[c - 1]), r = c + 1 < (long)f->w && !isnan(row[c + 1]);
    int m = !isnan(row[c]);
    if (l && r)
        *out = (row[c + 1] - row[c - 1]) / (2 * f->dx);
    else if (m && r)
        *out = (row[c + 1] - row[c]) / f->dx;
    else if (m && l)
        *out = (row[c] - row[c - 1]) / f->dx;
    else
        return 0;
    return 1;
}

/* North-going slope of column cc at row r (rows run south). */
static int col_slope(const struct field *f, long r, long cc, double *out)
{
    size_t w = f->w;
    const double *z = f->z;
    int n = r > 0 && !isnan(z[(size_t)(r - 1) * w + cc]);
    int s = r + 1 < (long)f->h && !isnan(z[(size_t)(r + 1) * w + cc]);
    int m = !isnan(z[(size_t)r * w + cc]);
    if (n && s)
        *out = (z[(size_t)(r - 1) * w + cc] - z[(size_t)(r + 1) * w + cc]) / (2 * f->dy);
    else if (m && n)
        *out = (z[(size_t)(r - 1) * w + cc] - z[(size_t)r * w + cc]) / f->dy;
    else if (m && s)
        *out = (z[(size_t)r * w + cc] - z[(size_t)(r + 1) * w + cc]) / f->dy;
    else
        return 0;
    return 1;
}

/* Horn's gradient at (r, c): dz/d(east), dz/d(north). */
static void horn(const struct field *f, long r, long c, double *gx, double *gy)
{
    static const double wt[3] = { 1, 2, 1 };
    double sx = 0, wx = 0, sy = 0, wy = 0, v;
    int k;
    for (k = -1; k <= 1; k++) {
        long rr = r + k, cc = c + k;
        if (rr >= 0 && rr < (long)f->h && row_slope(f, rr, c, &v))
            sx += wt[k + 1] * v, wx += wt[k + 1];
        if (cc >= 0 && cc < (long)f->w && col_slope(f, r, cc, &v))
            sy += wt[k + 1] * v, wy += wt[k + 1];
    }
    *gx = wx > 0 ? sx / wx : 0;
    *gy = wy > 0 ? sy / wy : 0;
}

/* The hypsometric ramp at t in [0, 1] (stops chosen for terrain: lowland green, tan,
 * brown, rock grey, snow). */
static void ramp(double t, double rgb[3])
{
    static const double stop[][4] = { { 0.00, 62, 120, 72 },   { 0.20, 118, 160, 86 },
                                      { 0.45, 208, 196, 128 }, { 0.70, 166, 120, 80 },
                                      { 0.88, 196, 186, 176 }, { 1.00, 250, 250, 250 } };
    size_t k = 1, n = sizeof stop / sizeof stop[0];
    double u;
    int i;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    while (k + 1 < n && t > stop[k][0])
        k++;
    u = (t - stop[k - 1][0]) / (stop[k][0] - stop[k - 1][0]);
    for (i = 0; i < 3; i++)
        rgb[i] = stop[k - 1][i + 1] + u * (stop[k][i + 1] - stop[k - 1][i + 1]);
}

static uint8_t to8(double v)
{
    return (uint8_t)lrint(v < 0 ? 0 : v > 255 ? 255 : v);
}

/* Shade f into px[w*h*nc] (nc = 3 or 4). */
static void shade(const struct field *f, const struct opts *o, double zf, uint8_t *px, int nc)
{
    const double pi = 3.14159265358979323846;
    double az = o->azimuth * pi / 180, alt = o->altitude * pi / 180;
    double lx = sin(az) * cos(alt), ly = cos(az) * cos(alt), lz = sin(alt);
    double amp = f->zmax - f->zmin;
    long r, c;
    for (r = 0; r < (long)f->h; r++)
        for (c = 0; c < (long)f->w; c++) {
            size_t i = (size_t)r * f->w + (size_t)c;
            uint8_t *p = px + i * (size_t)nc;
            double gx, gy, nx, ny, len, s;
            if (isnan(f->z[i])) {
                if (o->nodata_rgb)
                    p[0] = o->nodata[0], p[1] = o->nodata[1], p[2] = o->nodata[2];
                else
                    p[0] = p[1] = p[2] = 0;
                if (nc == 4)
                    p[3] = o->nodata_rgb ? 255 : 0;
                continue;
            }
            horn(f, r, c, &gx, &gy);
            nx = -zf * gx, ny = -zf * gy;
            len = sqrt(nx * nx + ny * ny + 1);
            s = (nx * lx + ny * ly + lz) / len;
            s = s > 0 ? s : 0;
            if (o->color) {
                double col[3];
                ramp(amp > 0 ? (f->z[i] - f->zmin) / amp : 0.5, col);
                /* the ramp lit by the shade; flat ground keeps about 0.78 of its colour */
                p[0] = to8(col[0] * (0.25 + 0.75 * s));
                p[1] = to8(col[1] * (0.25 + 0.75 * s));
                p[2] = to8(col[2] * (0.25 + 0.75 * s));
            } else {
                p[0] = p[1] = p[2] = to8(255 * s);
            }
            if (nc == 4)
                p[3] = 255;
        }
}

/* ---- the tile overlay ----------------------------------------------------------- */

/* Lattice position of pixel (c, r), and pixel position of a lattice point. */
struct pixmap {
    double x0, y0, sx, sy; /* pixel (c, r) lies at lattice point (x0 + c*sx, y0 + r*sy) */
    double mx, my;         /* a site's lattice point = (mx*lx, my*ly) of vt_decoder_site
                              (grids: column and row times the lattice spacing) */
};

static int overlay_tiles(vt_decoder *d, const struct pixmap *pm, const struct field *f, uint8_t *px,
                         int nc, char *err, size_t errcap)
{
    const vt_delaunay *dt = vt_decoder_triangulation(d);
    uint32_t *own, hint = VT_NO_SITE;
    size_t i, n = (size_t)f->w * f->h, ns = vt_decoder_site_count(d);
    long r, c;
    int st;
    if (!dt) {
        snprintf(err, errcap, "the level has no triangulation");
        return VT_E_INVALID;
    }
    own = malloc(n * sizeof *own);
    if (!own) {
        snprintf(err, errcap, "out of memory");
        return VT_E_NOMEM;
    }
    /* owner of every pixel: its nearest site (exact, ties to the smallest lattice
     * position); a row is walked left to right from the previous answer */
    for (r = 0; r < (long)f->h; r++) {
        for (c = 0; c < (long)f->w; c++) {
            double x = pm->x0 + (double)c * pm->sx, y = pm->y0 + (double)r * pm->sy;
            st = vt_delaunay_nearest(dt, x, y, hint, &own[(size_t)r * f->w + (size_t)c]);
            if (st != VT_OK) {
                snprintf(err, errcap, "nearest site of pixel (%ld, %ld): %s", c, r,
                         vt_strerror(st));
                free(own);
                return st;
            }
            hint = own[(size_t)r * f->w + (size_t)c];
        }
        hint = own[(size_t)r * f->w];
    }
    for (r = 0; r < (long)f->h; r++)
        for (c = 0; c < (long)f->w; c++) {
            size_t k = (size_t)r * f->w + (size_t)c;
            int edge = (c + 1 < (long)f->w && own[k + 1] != own[k]) ||
                       (r + 1 < (long)f->h && own[k + f->w] != own[k]);
            if (edge && !isnan(f->z[k]))
                memcpy(px + k * (size_t)nc, tile_rgb, 3);
        }
    /* the sites: 3x3 dots around the nearest pixel (on pixels with data) */
    for (i = 0; i < ns; i++) {
        int32_t lx, ly;
        double sx, sy, sz, pc, pr;
        long dc, dr;
        if (vt_decoder_site(d, i, &lx, &ly, &sx, &sy, &sz) != VT_OK)
            continue;
        pc = nearbyint((pm->mx * lx - pm->x0) / pm->sx);
        pr = nearbyint((pm->my * ly - pm->y0) / pm->sy);
        for (dr = -1; dr <= 1; dr++)
            for (dc = -1; dc <= 1; dc++) {
                double cc = pc + (double)dc, rr = pr + (double)dr;
                size_t k;
                if (cc < 0 || rr < 0 || cc >= f->w || rr >= f->h)
                    continue;
                k = (size_t)rr * f->w + (size_t)cc;
                if (!isnan(f->z[k])) /* no-data stays no-data */
                    memcpy(px + k * (size_t)nc, site_rgb, 3);
            }
    }
    free(own);
    return VT_OK;
}

/* ---- inputs --------------------------------------------------------------------- */

static int load_original(const struct opts *o, struct field *f)
{
    struct vt_grid g;
    struct vt_cli_raster_opts ro;
    size_t i, n;
    int code;
    memset(&g, 0, sizeof g);
    ro.w = o->w, ro.h = o->h, ro.channel = o->channel;
    if ((code = vt_cli_read_raster(cmd, o->input, &ro, &g)) != VT_EXIT_OK)
        return code;
    if (g.w > VT_PNG_SIDE_MAX || g.h > VT_PNG_SIDE_MAX) {
        vt_io_grid_free(&g);
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %ux%u is too large for a PNG (sides <= %u)",
                           o->input, g.w, g.h, VT_PNG_SIDE_MAX);
    }
    n = (size_t)g.w * g.h;
    f->z = malloc(n * sizeof *f->z + 1);
    if (!f->z) {
        vt_io_grid_free(&g);
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s: out of memory", o->input);
    }
    f->w = g.w, f->h = g.h, f->dx = g.dx, f->dy = g.dy;
    f->zmin = INFINITY, f->zmax = -INFINITY;
    for (i = 0; i < n; i++) {
        f->z[i] = isfinite(g.z[i]) ? (double)g.z[i] : NAN;
        if (!isnan(f->z[i]))
            f->zmin = fmin(f->zmin, f->z[i]), f->zmax = fmax(f->zmax, f->z[i]);
    }
    f->ext_x = (double)(g.w - 1) * g.dx, f->ext_y = (double)(g.h - 1) * g.dy;
    vt_io_grid_free(&g);
    return VT_EXIT_OK;
}

/* The default raster of a scattered stream: about one pixel per sample. */
static void default_size(const struct vt_stream_info *in, uint32_t *w, uint32_t *h)
{
    double ex = (double)(in->bbox[2] - in->bbox[0]), ey = (double)(in->bbox[3] - in->bbox[1]);
    double n = (double)(in->samples ? in->samples : 1), a, W, H, lng;
    a = ex > 0 && ey > 0 ? ex / ey : 1;
    a = a < 1.0 / 64 ? 1.0 / 64 : a > 64 ? 64 : a;
    W = sqrt(n * a), H = sqrt(n / a);
    lng = fmax(W, H);
    if (lng > DEFAULT_LONG_MAX)
        W *= DEFAULT_LONG_MAX / lng, H *= DEFAULT_LONG_MAX / lng;
    else if (lng < DEFAULT_LONG_MIN)
        W *= DEFAULT_LONG_MIN / lng, H *= DEFAULT_LONG_MIN / lng;
    *w = (uint32_t)fmax(2, nearbyint(W));
    *h = (uint32_t)fmax(2, nearbyint(H));
}

int vt_cmd_render(int argc, char **argv)
{
    struct opts o;
    struct field f;
    struct vt_stream_info info;
    struct vt_stream_level lv;
    struct pixmap pm = { 0, 0, 1, 1, 1, 1 };
    vt_decoder *d = NULL;
    uint8_t *data = NULL, *px = NULL;
    size_t len = 0, done = 0, use = 0, i, n, nodata = 0;
    double zf, amp, ext;
    char err[1024], what[256];
    int code, st = VT_OK, finished, is_stream, nc;

    memset(&f, 0, sizeof f);
    memset(&lv, 0, sizeof lv);
    memset(&info, 0, sizeof info);
    code = parse_args(argc, argv, &o, &finished);
    if (code != VT_EXIT_OK || finished)
        return code;
    is_stream = !is_raster(o.input);
    if (is_stream && o.channel) {
        code = vt_cli_fail(VT_EXIT_USAGE, cmd, "--channel applies to an .exr original, not %s",
                           o.input);
        goto out;
    }
    {
        /* without libpng fail before any work */
        static const uint8_t one[3] = { 0, 0, 0 };
        uint8_t *probe = NULL;
        size_t plen;
        if (vt_io_encode_png(1, 1, 3, one, 3, &probe, &plen, err, sizeof err) == VT_E_UNSUPPORTED)
            return vt_cli_fail(VT_EXIT_DATA, cmd,
                               "%s: this build has no PNG support (rebuild with libpng-dev)",
                               o.out);
        free(probe);
    }

    if (!is_stream) {
        if ((code = load_original(&o, &f)) != VT_EXIT_OK)
            goto out;
        snprintf(what, sizeof what, "%s", o.input);
    } else {
        if ((st = vt_cli_read_file(o.input, &data, &len, err, sizeof err)) != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
            goto out;
        }
        if ((st = vt_decoder_create(NULL, &d)) != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", vt_strerror(st));
            goto out;
        }
        if (o.level >= 0)
            vt_decoder_set_max_level(d, (size_t)o.level);
        st = vt_cli_decode_bytes(d, data, len, NULL);
        if (vt_decoder_info(d, &info) != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %s", o.input, vt_cli_decoder_problem(d, st));
            goto out;
        }
        done = vt_decoder_levels_done(d);
        if (o.level >= 0 && (size_t)o.level >= info.nlevels) {
            code = vt_cli_fail(VT_EXIT_USAGE, cmd,
                               "--level %lld is out of range: %s has %zu levels, 0..%zu", o.level,
                               o.input, info.nlevels, info.nlevels ? info.nlevels - 1 : 0);
            goto out;
        }
        if (done == 0 || (o.level >= 0 && done <= (size_t)o.level)) {
            char lt[128];
            vt_cli_levels_text(lt, sizeof lt, done, info.nlevels);
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: level %lld is not available (%s): %s",
                               o.input, o.level >= 0 ? o.level : (long long)info.nlevels - 1,
                               vt_cli_decoder_problem(d, st), lt);
            goto out;
        }
        use = done - 1;
        vt_decoder_level_info(d, use, &lv);
        if (st != VT_OK && o.level < 0)
            vt_cli_fail(0, cmd,
                        "warning: %s: rendering level %zu (%zu tiles) of 0..%zu, the last complete "
                        "one: %s",
                        o.input, use, lv.tiles, info.nlevels - 1, vt_cli_decoder_problem(d, st));
        snprintf(what, sizeof what, "%s level %zu (%zu tiles)",
                 strcmp(o.input, "-") ? o.input : "stdin", use, lv.tiles);

        /* the raster and where its pixels lie on the lattice */
        if (info.kind == VT_STREAM_GRID && !o.w) {
            f.w = info.width, f.h = info.height;
            f.dx = info.geo.dx, f.dy = info.geo.dy;
            pm.x0 = 0, pm.y0 = 0, pm.sx = info.grid_sx, pm.sy = info.grid_sy;
            pm.mx = info.grid_sx, pm.my = info.grid_sy;
        } else {
            double bw = (double)(info.bbox[2] - info.bbox[0]);
            double bh = (double)(info.bbox[3] - info.bbox[1]);
            if (o.w) {
                if (o.w < 2 || o.h < 2) {
                    code = vt_cli_fail(VT_EXIT_USAGE, cmd, "--size needs W, H >= 2 for a stream");
                    goto out;
                }
                f.w = (uint32_t)o.w, f.h = (uint32_t)o.h;
            } else {
                default_size(&info, &f.w, &f.h);
            }
            if (info.kind == VT_STREAM_GRID) {
                pm.x0 = 0, pm.y0 = 0, pm.mx = info.grid_sx, pm.my = info.grid_sy;
                pm.sx = bw / (double)(f.w - 1) * info.grid_sx;
                pm.sy = bh / (double)(f.h - 1) * info.grid_sy;
                f.dx = info.geo.dx * bw / (double)(f.w - 1);
                f.dy = info.geo.dy * bh / (double)(f.h - 1);
            } else {
                pm.x0 = info.bbox[0], pm.y0 = info.bbox[3], pm.mx = pm.my = 1;
                pm.sx = bw / (double)(f.w - 1), pm.sy = -bh / (double)(f.h - 1);
                f.dx = info.geo.dx * bw / (double)(f.w - 1);
                f.dy = info.geo.dx * bh / (double)(f.h - 1);
            }
        }
        if (f.w > VT_PNG_SIDE_MAX || f.h > VT_PNG_SIDE_MAX) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd,
                               "%s: a %ux%u grid is too large for a PNG (sides <= %u): give --size",
                               o.input, f.w, f.h, VT_PNG_SIDE_MAX);
            goto out;
        }
        if (!(f.dx > 0) || !(f.dy > 0)) /* a degenerate extent (collinear points) */
            f.dx = f.dx > 0 ? f.dx : 1, f.dy = f.dy > 0 ? f.dy : 1;
        n = (size_t)f.w * f.h;
        f.z = malloc(n * sizeof *f.z + 1);
        if (!f.z) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: out of memory", o.input);
            goto out;
        }
        if (info.kind == VT_STREAM_GRID && !o.w)
            st = vt_decoder_eval_samples(d, f.z);
        else
            st = vt_decoder_eval_raster(d, f.w, f.h, f.z, NULL);
        if (st != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: cannot evaluate level %zu: %s", o.input, use,
                               vt_cli_decoder_problem(d, st));
            goto out;
        }
        f.zmin = info.zmin, f.zmax = info.zmax;
        if (info.kind == VT_STREAM_GRID) {
            f.ext_x = (double)(info.width - 1) * info.geo.dx;
            f.ext_y = (double)(info.height - 1) * info.geo.dy;
        } else {
            f.ext_x = (double)(info.bbox[2] - info.bbox[0]) * info.geo.dx;
            f.ext_y = (double)(info.bbox[3] - info.bbox[1]) * info.geo.dx;
        }
    }

    /* vertical exaggeration */
    amp = f.zmax - f.zmin;
    ext = f.ext_x > 0 && f.ext_y > 0 ? sqrt(f.ext_x * f.ext_y) : fmax(f.ext_x, f.ext_y);
    zf = o.have_zf ? o.zf : amp > 0 && ext > 0 && isfinite(amp) ? RELIEF_RATIO * ext / amp : 1.0;

    n = (size_t)f.w * f.h;
    for (i = 0; i < n; i++)
        nodata += isnan(f.z[i]) != 0;
    nc = nodata && !o.nodata_rgb ? 4 : 3;
    px = malloc(n * (size_t)nc);
    if (!px) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: out of memory", o.input);
        goto out;
    }
    shade(&f, &o, zf, px, nc);
    if (o.tiles && (st = overlay_tiles(d, &pm, &f, px, nc, err, sizeof err)) != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: cannot draw the tiles of level %zu: %s", o.input,
                           use, err);
        goto out;
    }
    st = vt_io_write_png(o.out, f.w, f.h, (unsigned)nc, px, (size_t)f.w * (size_t)nc, err,
                         sizeof err);
    if (st != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
        goto out;
    }
    if (!o.quiet)
        fprintf(stderr,
                "voroterra render: %s -> %s: %ux%u %s, z-factor %.4g, %zu no-data pixel%s\n", what,
                strcmp(o.out, "-") ? o.out : "stdout", f.w, f.h, nc == 4 ? "RGBA" : "RGB", zf,
                nodata, nodata == 1 ? "" : "s");
out:
    vt_decoder_destroy(d);
    free(data), free(f.z), free(px);
    return code;
}
