/*
 * cli_raster.c - height rasters in and out of the commands: reading .f32, .exr and .asc
 * grids the same way everywhere (compress INPUT, decode/report --against), and decode's
 * raster outputs - OpenEXR with the reconstruction, optional error and tile channels
 * and the stream's facts as header attributes, or ESRI ASCII.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "voroterra/decoder.h"
#include "voroterra/io.h"

int vt_cli_is_raster(const char *path)
{
    return vt_cli_ends_with(path, ".f32") || vt_cli_ends_with(path, ".exr") ||
           vt_cli_ends_with(path, ".asc");
}

int vt_cli_raster_opts_check(const char *cmd, const char *path, const struct vt_cli_raster_opts *o)
{
    if (o->channel && !vt_cli_ends_with(path, ".exr"))
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "--channel applies to .exr input, not %s", path);
    if (o->w && (vt_cli_ends_with(path, ".exr") || vt_cli_ends_with(path, ".asc")))
        return vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "--size applies to a bare .f32, not %s (its header has the size)", path);
    return VT_EXIT_OK;
}

int vt_cli_read_raster(const char *cmd, const char *path, const struct vt_cli_raster_opts *o,
                       struct vt_grid *g)
{
    char err[1024];
    int st, code;
    if ((code = vt_cli_raster_opts_check(cmd, path, o)) != VT_EXIT_OK)
        return code;
    if (vt_cli_ends_with(path, ".exr")) {
        st = vt_io_read_exr(path, o->channel, g, err, sizeof err);
        /* the channel choice is the caller's to fix with --channel */
        code = st == VT_E_NOT_FOUND ? VT_EXIT_USAGE : VT_EXIT_DATA;
    } else if (vt_cli_ends_with(path, ".asc")) {
        st = vt_io_read_asc(path, g, err, sizeof err);
        code = VT_EXIT_DATA;
    } else if (vt_cli_ends_with(path, ".f32")) {
        st = vt_io_read_f32(path, (uint32_t)o->w, (uint32_t)o->h, g, err, sizeof err);
        code = st == VT_E_INVALID ? VT_EXIT_USAGE : VT_EXIT_DATA; /* no size known */
    } else {
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "%s: not a raster (want .f32, .exr or .asc)", path);
    }
    if (st != VT_OK)
        return vt_cli_fail(code, cmd, "%s", err);
    return VT_EXIT_OK;
}

/* ---- decode: raster outputs --------------------------------------------------------- */

/* The tile of every raster node: the stream index of its nearest site (the triangulation's
 * ids are the stream order), NaN where the reconstruction is NaN (no data, or outside the
 * sites' hull).  Nodes map to lattice points as vt_decoder_eval_samples (the stream's own
 * samples) and vt_decoder_eval_raster (--grid) place them. */
static int tile_ids(const char *cmd, const struct vt_cli_raster_out *ro, const vt_decoder *d,
                    const double *z, float *tile)
{
    const vt_delaunay *dt = vt_decoder_triangulation(d);
    struct vt_stream_info in;
    double lx0, ly0, sx, sy;
    uint32_t r, c, hint = VT_NO_SITE;
    if (!dt || vt_decoder_info(d, &in) != VT_OK)
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s: no triangulation to find tiles in", ro->stream);
    if (!ro->resampled) {
        lx0 = ly0 = 0, sx = in.grid_sx, sy = in.grid_sy;
    } else {
        sx = ro->w > 1 ? (double)(in.bbox[2] - in.bbox[0]) / (double)(ro->w - 1) : 0.0;
        sy = ro->h > 1 ? (double)(in.bbox[3] - in.bbox[1]) / (double)(ro->h - 1) : 0.0;
        lx0 = ro->w > 1 ? in.bbox[0] : 0.5 * (in.bbox[0] + in.bbox[2]);
        if (in.kind == VT_STREAM_GRID)
            ly0 = ro->h > 1 ? in.bbox[1] : 0.5 * (in.bbox[1] + in.bbox[3]);
        else /* scattered lattices point north: row 0 is the box's top */
            ly0 = ro->h > 1 ? in.bbox[3] : 0.5 * (in.bbox[1] + in.bbox[3]), sy = -sy;
        lx0 *= in.grid_sx, sx *= in.grid_sx, ly0 *= in.grid_sy, sy *= in.grid_sy;
    }
    for (r = 0; r < ro->h; r++)
        for (c = 0; c < ro->w; c++) {
            size_t k = (size_t)r * ro->w + c;
            uint32_t site;
            int st;
            if (isnan(z[k])) {
                tile[k] = NAN;
                continue;
            }
            st = vt_delaunay_nearest(dt, lx0 + (double)c * sx, ly0 + (double)r * sy, hint, &site);
            if (st != VT_OK)
                return vt_cli_fail(VT_EXIT_DATA, cmd,
                                   "%s: cannot find the tile of node (%u, %u): %s", ro->stream, r,
                                   c, vt_strerror(st));
            tile[k] = (float)site; /* exact: at most 2^24 sites */
            hint = site;
        }
    return VT_EXIT_OK;
}

/* reconstruction - original, NaN where either is. */
static int error_values(const char *cmd, const struct vt_cli_raster_out *ro, const double *z,
                        float *e)
{
    struct vt_cli_raster_opts ao;
    struct vt_grid g;
    size_t i, n = (size_t)ro->w * ro->h;
    int code;
    memset(&ao, 0, sizeof ao);
    ao.channel = ro->channel;
    if (vt_cli_ends_with(ro->against, ".f32")) /* a bare .f32 has the raster's size */
        ao.w = ro->w, ao.h = ro->h;
    memset(&g, 0, sizeof g);
    if ((code = vt_cli_read_raster(cmd, ro->against, &ao, &g)) != VT_EXIT_OK)
        return code;
    if (g.w != ro->w || g.h != ro->h) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd,
                           "%s: %ux%u samples, but the decoded raster is %ux%u: --error-channel "
                           "needs the original of this raster",
                           ro->against, g.w, g.h, ro->w, ro->h);
        vt_io_grid_free(&g);
        return code;
    }
    for (i = 0; i < n; i++)
        e[i] = isnan(z[i]) || isnan(g.z[i]) ? NAN : (float)(z[i] - (double)g.z[i]);
    vt_io_grid_free(&g);
    return VT_EXIT_OK;
}

static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* The attribute list of an .exr output (a[] has room for 24). */
static size_t exr_attrs(const struct vt_cli_raster_out *ro, const vt_decoder *d, size_t level,
                        const struct vt_stream_info *in, const struct vt_stream_level *lv,
                        char *source, size_t cap, struct vt_exr_attr *a)
{
    size_t n = 0;
    const char *georef = vt_decoder_georef(d);
#define ATTR_I(nm, v) (a[n].name = (nm), a[n].type = VT_EXR_ATTR_INT, a[n].i = (int32_t)(v), n++)
#define ATTR_D(nm, v) (a[n].name = (nm), a[n].type = VT_EXR_ATTR_DOUBLE, a[n].d = (v), n++)
#define ATTR_S(nm, v) (a[n].name = (nm), a[n].type = VT_EXR_ATTR_STRING, a[n].s = (v), n++)
    memset(a, 0, 24 * sizeof *a);
    snprintf(source, cap, "voroterra decode of %s, level %zu (%zu tiles)",
             strcmp(ro->stream, "-") ? base_name(ro->stream) : "stdin", level, lv->tiles);
    ATTR_S("voroterra.source", source);
    if (in->geo.name[0])
        ATTR_S("voroterra.name", in->geo.name);
    ATTR_S("voroterra.kind", in->kind == VT_STREAM_GRID ? "grid" : "points");
    ATTR_I("voroterra.level", level);
    ATTR_I("voroterra.levels", in->nlevels);
    ATTR_I("voroterra.tiles", lv->tiles);
    ATTR_D("voroterra.linf", lv->linf);
    ATTR_D("voroterra.rms", lv->rms);
    ATTR_D("voroterra.linfPct", lv->linf_pct);
    ATTR_D("voroterra.l2Pct", lv->l2_pct);
    ATTR_D("voroterra.amplitude", in->amplitude);
    ATTR_D("voroterra.quant", in->quant);
    ATTR_D("voroterra.x0", ro->x0);
    ATTR_D("voroterra.y0", ro->y0);
    ATTR_D("voroterra.dx", ro->dx);
    ATTR_D("voroterra.dy", ro->dy);
    if (georef && georef[0])
        ATTR_S("voroterra.georef", georef);
#undef ATTR_I
#undef ATTR_D
#undef ATTR_S
    return n;
}

int vt_cli_raster_encode(const char *cmd, const struct vt_cli_raster_out *ro, const vt_decoder *d,
                         size_t level, const double *z, struct vt_cli_buf *bytes)
{
    size_t n = (size_t)ro->w * ro->h, i, nch = 0;
    float *zf = NULL, *err_ch = NULL, *tile_ch = NULL;
    struct vt_stream_info in;
    struct vt_stream_level lv;
    char msg[1024];
    uint8_t *out = NULL;
    size_t len = 0;
    int code = VT_EXIT_OK, st;

    if (vt_decoder_info(d, &in) != VT_OK || vt_decoder_level_info(d, level, &lv) != VT_OK)
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s: no header", ro->stream);
    zf = malloc(n * sizeof *zf + 1);
    if (ro->error_channel)
        err_ch = malloc(n * sizeof *err_ch + 1);
    if (ro->tile_channel)
        tile_ch = malloc(n * sizeof *tile_ch + 1);
    if (!zf || (ro->error_channel && !err_ch) || (ro->tile_channel && !tile_ch)) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory for a %ux%u raster", ro->w, ro->h);
        goto out;
    }
    for (i = 0; i < n; i++) /* as the .f32 output stores them */
        zf[i] = (float)z[i];
    if (vt_cli_ends_with(ro->path, ".asc")) {
        struct vt_grid g;
        char *text;
        memset(&g, 0, sizeof g);
        g.z = zf, g.w = ro->w, g.h = ro->h;
        g.x0 = ro->x0, g.y0 = ro->y0, g.dx = ro->dx, g.dy = ro->dy;
        if ((st = vt_io_format_asc(&g, &text, &len, msg, sizeof msg)) != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %s", ro->path, msg);
            goto out;
        }
        bytes->p = text, bytes->len = len, bytes->cap = len + 1;
        goto out;
    }
    if (ro->error_channel && (code = error_values(cmd, ro, z, err_ch)) != VT_EXIT_OK)
        goto out;
    if (ro->tile_channel && (code = tile_ids(cmd, ro, d, z, tile_ch)) != VT_EXIT_OK)
        goto out;
    {
        const char *names[3];
        const float *chans[3];
        struct vt_exr_attr attrs[24];
        struct vt_exr_image img;
        char source[1024];
        names[nch] = "Z", chans[nch++] = zf;
        if (err_ch)
            names[nch] = "error", chans[nch++] = err_ch;
        if (tile_ch)
            names[nch] = "tile", chans[nch++] = tile_ch;
        memset(&img, 0, sizeof img);
        img.w = ro->w, img.h = ro->h;
        /* pixel geometry (what an .exr input without our attributes gets): keep the data
         * window where it was */
        if (!ro->resampled && ro->dx == 1 && ro->dy == 1 && ro->x0 == floor(ro->x0) &&
            ro->y0 == floor(ro->y0) && fabs(ro->x0) < 1e9 && fabs(ro->y0) < 1e9)
            img.x_min = (int32_t)ro->x0, img.y_min = (int32_t)-ro->y0;
        img.nchannels = nch, img.names = names, img.channels = chans;
        img.attrs = attrs;
        img.nattrs = exr_attrs(ro, d, level, &in, &lv, source, sizeof source, attrs);
        if ((st = vt_io_encode_exr(&img, &out, &len, msg, sizeof msg)) != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %s", ro->path, msg);
            goto out;
        }
        {
            uint8_t *nb = realloc(out, len + 1); /* a vt_cli_buf is NUL-terminated */
            if (!nb) {
                free(out);
                code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
                goto out;
            }
            nb[len] = 0;
            bytes->p = (char *)nb, bytes->len = len, bytes->cap = len + 1;
        }
    }
out:
    free(zf), free(err_ch), free(tile_ch);
    return code;
}
