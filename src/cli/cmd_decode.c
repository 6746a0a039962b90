/*
 * cmd_decode.c - `voroterra decode`: decode a progressive stream up to a chosen level
 * and write the reconstruction (float32 grid + json sidecar, or x y z text), and
 * optionally the level's sites.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "voroterra/decoder.h"
#include "voroterra/io.h"

/* --grid limits: both sides >= 2 (the raster spans the extent corner to corner) and at
 * most 2^28 nodes, as vt-datagen. */
#define GRID_SIDE_MAX 1048576ul
#define GRID_NODES_MAX ((uint64_t)1 << 28)

static void decode_usage(FILE *f)
{
    fprintf(f,
            "usage: voroterra decode IN.vtz [--level K | --tiles N]\n"
            "                        -o OUT.f32|OUT.exr|OUT.asc|OUT.xyz|-\n"
            "                        [--grid WxH | --at POINTS.xyz] [--sites SITES.xyz]\n"
            "                        [--error-channel --against ORIGINAL [--channel NAME]]\n"
            "                        [--tile-channel] [--to lonlat] [--quiet]\n"
            "\n"
            "Decode the progressive stream IN.vtz ('-' = stdin) up to one level and write the\n"
            "Sibson reconstruction of that level.\n"
            "\n"
            "  --level K          the level to decode: K is the 0-based index into the stream's\n"
            "                     level table ('voroterra info IN.vtz' lists it)\n"
            "  --tiles N          the last level with at most N tiles\n"
            "                     (default: the last level of the stream)\n"
            "  -o OUT             OUT.f32: little-endian float32 raster (NaN = no data) and its\n"
            "                     sidecar OUT.json (the ../shared/data layout, with the decoded\n"
            "                     \"level\" and \"tiles\"), written together;\n"
            "                     OUT.xyz or '-' (stdout): 'x y z' text in input coordinates;\n"
            "                     OUT.exr: OpenEXR, FLOAT channel Z, ZIP, the stream's level,\n"
            "                     tiles, errors, value step, x0/y0/dx/dy and georeference as\n"
            "                     voroterra.* header attributes (docs/IO.md);\n"
            "                     OUT.asc: ESRI ASCII grid (NaN as NODATA_value)\n"
            "  --grid WxH         evaluate on a W x H raster (W, H >= 2) spanning the data's\n"
            "                     extent (grids: corner samples; scattered: the bounding box),\n"
            "                     row 0 = north; nodes outside the sites' hull are NaN\n"
            "  --error-channel    .exr: add channel 'error' = reconstruction - original, which\n"
            "                     needs --against ORIGINAL (.f32, .exr or .asc, read as compress\n"
            "                     reads it, with the raster's size)\n"
            "  --against ORIGINAL the original for --error-channel\n"
            "  --channel NAME     the channel of an .exr ORIGINAL (default: Z, else Y, else the\n"
            "                     only channel)\n"
            "  --tile-channel     .exr: add channel 'tile' = the tile of each node: the stream\n"
            "                     index (0-based, the --sites line - 1) of its nearest site\n"
            "  --at POINTS.xyz    evaluate at the x y of each line of POINTS.xyz (its z is\n"
            "                     ignored); points outside the hull get z = nan (counted)\n"
            "                     Grid streams default to their own samples (.xyz: the valid\n"
            "                     ones); scattered streams hold no sample positions and need\n"
            "                     --grid or --at.\n"
            "  --sites FILE.xyz   write the level's sites as 'x y z' (input coordinates, the\n"
            "                     quantised height each carries)\n"
            "  --to lonlat        streams compressed with --crs from lon/lat points: write\n"
            "                     the .xyz outputs (-o, --sites) as 'lon lat z' (inverse\n"
            "                     projection, WGS84; sites with the input's decimals) instead\n"
            "                     of the stream's plane x y in metres.  On such streams --at\n"
            "                     always reads lon/lat.  Lon/lat grids are lon/lat already.\n"
            "  --quiet            no summary line on stderr\n"
            "\n"
            "A truncated or damaged stream still decodes to its last complete level: with no\n"
            "--level/--tiles that level is written with a warning (exit 0); a requested level\n"
            "that is not complete is an error (exit 2).  Exit status: 0 ok, 1 usage, 2 data or\n"
            "I/O error; on failure no output file is written.\n");
}

struct opts {
    const char *input, *out, *sites, *at;
    const char *against, *channel; /* --against ORIGINAL, --channel NAME */
    int out_raster;                /* -o OUT.exr or OUT.asc */
    int error_channel, tile_channel;
    long long level; /* -1: none */
    unsigned long long tiles;
    int have_tiles;
    unsigned long gw, gh; /* --grid, 0 = none */
    int quiet;
    int out_f32;
    int to_lonlat; /* --to lonlat */
};

struct ctx {
    const struct opts *o;
    int checked, stop;
    size_t target;  /* the level to stop at */
    size_t nlevels; /* of the level table */
    int code;       /* non-zero: the request does not fit the stream (message printed) */
};

static const char *cmd = "decode";

/* Validate the request against the header: level range, kind-dependent options. */
static int check_request(struct ctx *c, const vt_decoder *d)
{
    const struct opts *o = c->o;
    struct vt_stream_info info;
    size_t k;
    c->checked = 1;
    if (vt_decoder_info(d, &info) != VT_OK)
        return 0; /* no header: the caller reports the stream's problem */
    c->nlevels = info.nlevels;
    if (info.nlevels == 0)
        return c->code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: the stream lists no levels", o->input);
    if (o->level >= 0) {
        if ((unsigned long long)o->level >= info.nlevels)
            return c->code = vt_cli_fail(VT_EXIT_USAGE, cmd,
                                         "--level %lld is out of range: %s has %zu levels, 0..%zu",
                                         o->level, o->input, info.nlevels, info.nlevels - 1);
        c->target = (size_t)o->level;
    } else if (o->have_tiles) {
        struct vt_stream_level l0;
        size_t best = SIZE_MAX;
        for (k = 0; k < info.nlevels; k++) {
            struct vt_stream_level l;
            if (vt_decoder_level_info(d, k, &l) == VT_OK && l.tiles <= o->tiles)
                best = k;
        }
        if (best == SIZE_MAX) {
            vt_decoder_level_info(d, 0, &l0);
            return c->code = vt_cli_fail(
                       VT_EXIT_USAGE, cmd,
                       "--tiles %llu: no level of %s has so few tiles (level 0 has %zu)", o->tiles,
                       o->input, l0.tiles);
        }
        c->target = best;
    } else {
        c->target = info.nlevels - 1;
    }
    if (info.kind == VT_STREAM_POINTS && !o->at && !o->gw)
        return c->code = vt_cli_fail(VT_EXIT_USAGE, cmd,
                                     "%s is a scattered stream, which holds no sample positions: "
                                     "give --at POINTS.xyz or --grid WxH",
                                     o->input);
    return 0;
}

static int on_level(void *opaque, vt_decoder *d, size_t level)
{
    struct ctx *c = opaque;
    if (!c->checked && check_request(c, d))
        return c->stop = 1;
    /* the last level is decoded through the end chunk, so that a damaged or truncated
     * tail is noticed (and warned about) even though every level is complete */
    if (level >= c->target && c->target + 1 < c->nlevels)
        c->stop = 1;
    return c->stop;
}

static void put_le_f32(uint8_t *p, double v)
{
    float f = (float)v;
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    p[0] = (uint8_t)u, p[1] = (uint8_t)(u >> 8), p[2] = (uint8_t)(u >> 16),
    p[3] = (uint8_t)(u >> 24);
}

/* The sidecar path of OUT.f32: OUT.json. */
static char *sidecar_path(const char *out)
{
    size_t n = strlen(out);
    char *p = malloc(n + 6);
    if (!p)
        return NULL;
    memcpy(p, out, n + 1);
    if (vt_cli_ends_with(p, ".f32"))
        p[n - 4] = 0;
    strcat(p, ".json");
    return p;
}

static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

struct raster {
    uint32_t w, h;
    double x0, y0, dx, dy; /* node (r, c) at x0 + c*dx, y0 - r*dy */
};

static int json_num(struct vt_cli_buf *b, const char *key, double v, int last)
{
    char s[64];
    vt_cli_format_double(s, sizeof s, v, -1);
    return vt_cli_buf_printf(b, "  \"%s\": %s%s\n", key, s, last ? "" : ",");
}

static int make_sidecar(struct vt_cli_buf *b, const struct vt_stream_info *info,
                        const struct raster *ra, const double *z, const char *out,
                        const char *input, size_t level, size_t tiles)
{
    size_t i, n = (size_t)ra->w * ra->h, nodata = 0;
    double lo = INFINITY, hi = -INFINITY;
    char name[64];
    int r = 0;
    for (i = 0; i < n; i++) {
        if (isnan(z[i])) {
            nodata++;
            continue;
        }
        lo = z[i] < lo ? z[i] : lo;
        hi = z[i] > hi ? z[i] : hi;
    }
    if (info->geo.name[0]) {
        snprintf(name, sizeof name, "%s", info->geo.name);
    } else {
        snprintf(name, sizeof name, "%s", base_name(out));
        if (vt_cli_ends_with(name, ".f32"))
            name[strlen(name) - 4] = 0;
    }
    r |= vt_cli_buf_printf(b, "{\n  \"name\": ");
    r |= vt_cli_buf_json_string(b, name);
    r |= vt_cli_buf_printf(b, ",\n  \"width\": %u,\n  \"height\": %u,\n  \"samples\": %zu,\n",
                           ra->w, ra->h, n);
    r |= json_num(b, "dx", ra->dx, 0);
    r |= json_num(b, "dy", ra->dy, 0);
    r |= json_num(b, "x0", ra->x0, 0);
    r |= json_num(b, "y0", ra->y0, 0);
    if (nodata < n) {
        r |= json_num(b, "min", lo, 0);
        r |= json_num(b, "max", hi, 0);
    }
    r |= vt_cli_buf_printf(
        b, "  \"nodata_count\": %zu,\n  \"nodata\": \"NaN\",\n  \"file\": ", nodata);
    r |= vt_cli_buf_json_string(b, base_name(out));
    r |= vt_cli_buf_printf(b, ",\n  \"format\": \"little-endian float32, row-major, width*height "
                              "values; row 0 = north/top, col 0 = west/left; x = x0 + col*dx, "
                              "y = y0 - row*dy\",\n  \"source\": ");
    {
        char src[1024];
        snprintf(src, sizeof src, "voroterra decode of %s, level %zu (%zu tiles)",
                 strcmp(input, "-") ? base_name(input) : "stdin", level, tiles);
        r |= vt_cli_buf_json_string(b, src);
    }
    r |= vt_cli_buf_printf(b, ",\n  \"kind\": \"%s\",\n  \"level\": %zu,\n  \"tiles\": %zu\n}\n",
                           info->kind == VT_STREAM_GRID ? "grid" : "points", level, tiles);
    return r ? -1 : 0;
}

static int parse_args(int argc, char **argv, struct opts *o, int *done)
{
    int a;
    memset(o, 0, sizeof *o);
    o->level = -1;
    *done = 0;
    for (a = 1; a < argc; a++) {
        const char *s = argv[a], *v = a + 1 < argc ? argv[a + 1] : NULL;
        if (!strcmp(s, "--help") || !strcmp(s, "-h")) {
            decode_usage(stdout);
            *done = 1;
            return VT_EXIT_OK;
        } else if (!strcmp(s, "--level")) {
            unsigned long long k;
            if (vt_cli_parse_size(v, 0, UINT32_MAX, &k))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--level needs a level index (0-based)");
            o->level = (long long)k;
            a++;
        } else if (!strcmp(s, "--tiles")) {
            if (vt_cli_parse_size(v, 1, UINT64_MAX, &o->tiles))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--tiles needs a tile count >= 1");
            o->have_tiles = 1;
            a++;
        } else if (!strcmp(s, "--error-channel")) {
            o->error_channel = 1;
        } else if (!strcmp(s, "--tile-channel")) {
            o->tile_channel = 1;
        } else if (!strcmp(s, "--against")) {
            if (!v || !*v)
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--against needs the original raster");
            o->against = v;
            a++;
        } else if (!strcmp(s, "--channel")) {
            if (!v || !*v)
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--channel needs an .exr channel name");
            o->channel = v;
            a++;
        } else if (!strcmp(s, "-o") || !strcmp(s, "--output")) {
            if (!v || !*v)
                return vt_cli_fail(VT_EXIT_USAGE, cmd,
                                   "-o needs OUT.f32, OUT.exr, OUT.asc, OUT.xyz or -");
            o->out = v;
            a++;
        } else if (!strcmp(s, "--grid")) {
            if (vt_cli_parse_wxh(v, GRID_SIDE_MAX, &o->gw, &o->gh) || o->gw < 2 || o->gh < 2 ||
                (uint64_t)o->gw * o->gh > GRID_NODES_MAX)
                return vt_cli_fail(VT_EXIT_USAGE, cmd,
                                   "--grid needs WxH with W, H >= 2 and W*H <= 2^28, e.g. 512x512");
            a++;
        } else if (!strcmp(s, "--at")) {
            if (!v || !*v)
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--at needs a POINTS.xyz file");
            o->at = v;
            a++;
        } else if (!strcmp(s, "--sites")) {
            if (!v || !*v)
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--sites needs a file name");
            o->sites = v;
            a++;
        } else if (!strcmp(s, "--to")) {
            if (!v || strcmp(v, "lonlat"))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--to needs lonlat");
            o->to_lonlat = 1;
            a++;
        } else if (!strcmp(s, "--quiet") || !strcmp(s, "-q")) {
            o->quiet = 1;
        } else if (s[0] == '-' && s[1]) {
            vt_cli_fail(VT_EXIT_USAGE, cmd, "unknown option '%s'", s);
            decode_usage(stderr);
            return VT_EXIT_USAGE;
        } else if (!o->input) {
            o->input = s;
        } else {
            return vt_cli_fail(VT_EXIT_USAGE, cmd, "more than one input ('%s', '%s')", o->input, s);
        }
    }
    if (!o->input) {
        vt_cli_fail(VT_EXIT_USAGE, cmd, "no input stream");
        decode_usage(stderr);
        return VT_EXIT_USAGE;
    }
    if (!o->out)
        return vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "no output: give -o OUT.f32, OUT.exr, OUT.asc, OUT.xyz or -");
    o->out_raster = vt_cli_ends_with(o->out, ".exr") || vt_cli_ends_with(o->out, ".asc");
    if (strcmp(o->out, "-") && !vt_cli_ends_with(o->out, ".xyz") &&
        !vt_cli_ends_with(o->out, ".f32") && !o->out_raster)
        return vt_cli_fail(
            VT_EXIT_USAGE, cmd,
            "%s: unknown output format (want .f32, .xyz or -) and not a raster (.exr, .asc)",
            o->out);
    o->out_f32 = vt_cli_ends_with(o->out, ".f32");
    if ((o->error_channel || o->tile_channel) && !vt_cli_ends_with(o->out, ".exr"))
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "--%s-channel needs -o OUT.exr, not %s",
                           o->error_channel ? "error" : "tile", o->out);
    if (o->error_channel && !o->against)
        return vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "--error-channel needs the original: add --against ORIGINAL");
    if (o->against && !o->error_channel)
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "--against is only used with --error-channel");
    if (o->against && !vt_cli_is_raster(o->against))
        return vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "%s: --against needs a raster original (.f32, .exr or .asc)",
                           o->against);
    if (o->channel && !(o->against && vt_cli_ends_with(o->against, ".exr")))
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "--channel applies to an .exr --against original");
    if (o->out_raster && o->at)
        return vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "--at writes 'x y z' text: use -o OUT.xyz or -o -, not %s", o->out);
    if (o->out_raster && o->to_lonlat && !o->sites)
        return vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "--to lonlat converts .xyz outputs; the raster %s stays on the "
                           "stream's grid",
                           o->out);
    if (vt_cli_ends_with(o->out, ".exr") && !strstr(vt_io_features(), "exr"))
        return vt_cli_fail(VT_EXIT_DATA, cmd,
                           "%s: this build has no OpenEXR support (libopenexr-dev)", o->out);
    if (o->level >= 0 && o->have_tiles)
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "give at most one of --level and --tiles");
    if (o->at && o->gw)
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "give at most one of --grid and --at");
    if (o->at && o->out_f32)
        return vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "--at writes 'x y z' text: use -o OUT.xyz or -o -, not %s", o->out);
    if (o->sites && !strcmp(o->sites, "-") && !strcmp(o->out, "-"))
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "only one of -o and --sites can be '-' (stdout)");
    if (o->sites && !strcmp(o->sites, o->out))
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "-o and --sites name the same file");
    return VT_EXIT_OK;
}

int vt_cmd_decode(int argc, char **argv)
{
    struct opts o;
    struct ctx c;
    struct vt_stream_info info;
    struct vt_stream_level lv;
    struct vt_points at;
    struct vt_cli_buf out = { NULL, 0, 0 }, side = { NULL, 0, 0 }, sites = { NULL, 0, 0 };
    vt_decoder *d = NULL;
    uint8_t *data = NULL;
    size_t len = 0, done, use, i, n = 0, noutside = 0;
    double *z = NULL, *xy = NULL;
    char err[1024], *json_path = NULL;
    int code, st, finished;
    struct raster ra;
    struct vt_cli_geo cg;

    memset(&at, 0, sizeof at);
    memset(&cg, 0, sizeof cg);
    code = parse_args(argc, argv, &o, &finished);
    if (code != VT_EXIT_OK || finished)
        return code;
    memset(&c, 0, sizeof c);
    c.o = &o, c.target = SIZE_MAX;

    if (o.at && (st = vt_io_read_xyz(o.at, &at, err, sizeof err)) != VT_OK)
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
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
    vt_decoder_set_callback(d, on_level, &c);
    st = vt_cli_decode_bytes(d, data, len, &c.stop);
    if (!c.checked && check_request(&c, d)) {
        code = c.code;
        goto out;
    }
    if (c.code) {
        code = c.code;
        goto out;
    }
    if (vt_decoder_info(d, &info) != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %s", o.input, vt_cli_decoder_problem(d, st));
        goto out;
    }
    if ((code = vt_cli_geo_stream(cmd, o.input, vt_decoder_georef(d), o.to_lonlat, &cg)))
        goto out;
    if (o.to_lonlat && cg.ref.crs == VT_GEO_NONE) {
        code = vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "%s has no georeference: --to lonlat needs a stream compressed with "
                           "--crs",
                           o.input);
        goto out;
    }
    if (o.to_lonlat && cg.project && o.out_f32 && !o.sites) {
        code = vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "--to lonlat converts .xyz outputs; the raster %s stays on the "
                           "stream's projected grid",
                           o.out);
        goto out;
    }
    /* The decoder's state is its last complete level: the requested one when decoding
     * stopped there, else (truncated or damaged stream) an earlier one. */
    done = vt_decoder_levels_done(d);
    if (done == 0 || ((o.level >= 0 || o.have_tiles) && done <= c.target)) {
        char lt[128];
        vt_cli_levels_text(lt, sizeof lt, done, info.nlevels);
        if (done > 0)
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: level %zu is not available (%s): %s",
                               o.input, c.target, vt_cli_decoder_problem(d, st), lt);
        else
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: no level decodes (%s): %s", o.input,
                               vt_cli_decoder_problem(d, st), lt);
        goto out;
    }
    use = done - 1;
    memset(&lv, 0, sizeof lv);
    vt_decoder_level_info(d, use, &lv);
    if (st != VT_OK)
        vt_cli_fail(0, cmd,
                    "warning: %s: using level %zu (%zu tiles) of 0..%zu, the last complete one: %s",
                    o.input, use, lv.tiles, info.nlevels - 1, vt_cli_decoder_problem(d, st));

    /* the reconstruction */
    if (o.at) {
        n = at.n;
        xy = malloc(2 * n * sizeof *xy + 1);
        z = malloc(n * sizeof *z + 1);
        if (!xy || !z) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: out of memory", o.at);
            goto out;
        }
        for (i = 0; i < n; i++)
            xy[2 * i] = at.x[i], xy[2 * i + 1] = at.y[i];
        /* on a stream of lon/lat points, POINTS are lon/lat too */
        if ((code = vt_cli_geo_to_plane(cmd, o.at, &cg, &info.geo, n, xy)))
            goto out;
        st = n ? vt_decoder_eval_points(d, n, xy, z, &noutside) : VT_OK;
        if (st != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: cannot evaluate at these points: %s", o.at,
                               vt_strerror(st));
            goto out;
        }
        for (i = 0; i < n && code == VT_EXIT_OK; i++) {
            int plane = cg.project && !o.to_lonlat; /* else the points as given */
            if (vt_cli_buf_xyz(&out, plane ? xy[2 * i] : at.x[i], plane ? xy[2 * i + 1] : at.y[i],
                               z[i], -1))
                code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
        }
        if (code != VT_EXIT_OK)
            goto out;
        if (noutside)
            vt_cli_fail(0, cmd, "note: %s: %zu of %zu points lie outside the sites' hull (z = nan)",
                        o.at, noutside, n);
    } else {
        if (o.gw) {
            ra.w = (uint32_t)o.gw, ra.h = (uint32_t)o.gh;
            if (info.kind == VT_STREAM_GRID) {
                ra.x0 = info.geo.x0, ra.y0 = info.geo.y0;
                ra.dx = info.geo.dx * (double)(info.width - 1) / (double)(ra.w - 1);
                ra.dy = info.geo.dy * (double)(info.height - 1) / (double)(ra.h - 1);
            } else {
                double xmin = info.geo.x0 + (double)info.bbox[0] * info.geo.dx;
                double xmax = info.geo.x0 + (double)info.bbox[2] * info.geo.dx;
                double ymin = info.geo.y0 + (double)info.bbox[1] * info.geo.dy;
                double ymax = info.geo.y0 + (double)info.bbox[3] * info.geo.dy;
                ra.x0 = xmin, ra.y0 = ymax;
                ra.dx = (xmax - xmin) / (double)(ra.w - 1);
                ra.dy = (ymax - ymin) / (double)(ra.h - 1);
            }
        } else {
            ra.w = info.width, ra.h = info.height;
            ra.x0 = info.geo.x0, ra.y0 = info.geo.y0, ra.dx = info.geo.dx, ra.dy = info.geo.dy;
        }
        n = (size_t)ra.w * ra.h;
        if (n > SIZE_MAX / 8 || !(z = malloc(n * sizeof *z + 1))) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: out of memory for %ux%u values", o.input,
                               ra.w, ra.h);
            goto out;
        }
        st = o.gw ? vt_decoder_eval_raster(d, ra.w, ra.h, z, &noutside)
                  : vt_decoder_eval_samples(d, z);
        if (st != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: cannot evaluate level %zu: %s", o.input, use,
                               vt_cli_decoder_problem(d, st));
            goto out;
        }
        if (o.out_raster) { /* .exr (with its extra channels) or .asc */
            struct vt_cli_raster_out ro;
            memset(&ro, 0, sizeof ro);
            ro.path = o.out, ro.stream = o.input;
            ro.error_channel = o.error_channel, ro.tile_channel = o.tile_channel;
            ro.against = o.against, ro.channel = o.channel;
            ro.w = ra.w, ro.h = ra.h, ro.x0 = ra.x0, ro.y0 = ra.y0, ro.dx = ra.dx, ro.dy = ra.dy;
            ro.resampled = o.gw != 0;
            if ((code = vt_cli_raster_encode(cmd, &ro, d, use, z, &out)) != VT_EXIT_OK)
                goto out;
        } else if (o.out_f32) {
            uint8_t *p = n <= (SIZE_MAX - 1) / 4 ? malloc(4 * n + 1) : NULL;
            if (!p) {
                code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
                goto out;
            }
            for (i = 0; i < n; i++)
                put_le_f32(p + 4 * i, z[i]);
            out.p = (char *)p, out.len = 4 * n, out.cap = 4 * n + 1;
            if (!(json_path = sidecar_path(o.out)) ||
                make_sidecar(&side, &info, &ra, z, o.out, o.input, use, lv.tiles)) {
                code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
                goto out;
            }
        } else {
            uint32_t r, col;
            for (r = 0; r < ra.h && code == VT_EXIT_OK; r++)
                for (col = 0; col < ra.w; col++) {
                    double v = z[(size_t)r * ra.w + col], px, py;
                    if (isnan(v))
                        continue; /* no-data samples and nodes outside the hull */
                    px = ra.x0 + (double)col * ra.dx, py = ra.y0 - (double)r * ra.dy;
                    if (o.to_lonlat &&
                        (code = vt_cli_geo_to_lonlat(cmd, o.out, &cg, 1, &px, &py)) != VT_EXIT_OK)
                        break;
                    if (vt_cli_buf_xyz(&out, px, py, v, -1)) {
                        code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
                        break;
                    }
                }
            if (code != VT_EXIT_OK)
                goto out;
        }
        if (noutside)
            vt_cli_fail(0, cmd, "note: %zu of %zu raster nodes lie outside the sites' hull (%s)",
                        noutside, n, o.out_f32 || o.out_raster ? "NaN" : "not written");
    }

    if (o.sites) {
        size_t ns = vt_decoder_site_count(d), j;
        int dec = info.kind == VT_STREAM_POINTS && info.geo.decimals >= 0 ? info.geo.decimals : -1;
        if (cg.project && o.to_lonlat)
            dec = cg.ref.decimals;
        for (j = 0; j < ns; j++) {
            int32_t lx, ly;
            double x, y, zz;
            if ((st = vt_decoder_site(d, j, &lx, &ly, &x, &y, &zz)) != VT_OK) {
                code =
                    vt_cli_fail(VT_EXIT_DATA, cmd, "%s: site %zu: %s", o.input, j, vt_strerror(st));
                goto out;
            }
            if (o.to_lonlat && (code = vt_cli_geo_to_lonlat(cmd, o.sites, &cg, 1, &x, &y)))
                goto out;
            if (vt_cli_buf_xyz(&sites, x, y, zz, dec)) {
                code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
                goto out;
            }
        }
    }

    /* every output complete in memory: write them together */
    {
        const char *paths[3];
        const void *bufs[3];
        size_t lens[3], k = 0;
        paths[k] = o.out, bufs[k] = out.p ? out.p : "", lens[k++] = out.len;
        if (json_path)
            paths[k] = json_path, bufs[k] = side.p, lens[k++] = side.len;
        if (o.sites)
            paths[k] = o.sites, bufs[k] = sites.p ? sites.p : "", lens[k++] = sites.len;
        if ((st = vt_io_write_atomic_n(k, paths, bufs, lens, err, sizeof err)) != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
            goto out;
        }
    }
    if (!o.quiet)
        fprintf(stderr,
                "voroterra decode: %s: level %zu of 0..%zu, %zu tiles (encoder: E∞ %.4f %%, "
                "E₂ %.4f %%), %zu bytes read; %s%s%s%s%s\n",
                strcmp(o.input, "-") ? o.input : "stdin", use, info.nlevels - 1, lv.tiles,
                lv.linf_pct, lv.l2_pct, len, strcmp(o.out, "-") ? o.out : "stdout",
                json_path ? " + " : "", json_path ? json_path : "", o.sites ? " + sites " : "",
                o.sites ? o.sites : "");
out:
    vt_decoder_destroy(d);
    vt_io_points_free(&at);
    vt_cli_buf_free(&out), vt_cli_buf_free(&side), vt_cli_buf_free(&sites);
    free(data), free(z), free(xy), free(json_path);
    return code;
}
