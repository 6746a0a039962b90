/*
 * cli_util.c - helpers shared by the commands: growing buffers, reading a whole file
 * or stdin, round-trip number formatting, xyz lines, the per-level table of
 * `compress` and `report`, decoding, and the originals that `report` and `export`
 * compare a stream with.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "voroterra/status.h"

int vt_cli_ends_with(const char *s, const char *suf)
{
    size_t a = strlen(s), b = strlen(suf);
    return a >= b && !strcmp(s + a - b, suf);
}

static int buf_reserve(struct vt_cli_buf *b, size_t extra)
{
    size_t nc;
    char *np;
    if (extra >= SIZE_MAX - b->len)
        return -1;
    if (b->len + extra + 1 <= b->cap)
        return 0;
    nc = b->cap ? b->cap : 4096;
    while (nc < b->len + extra + 1) {
        if (nc > SIZE_MAX / 2)
            return -1;
        nc *= 2;
    }
    np = realloc(b->p, nc);
    if (!np)
        return -1;
    b->p = np, b->cap = nc;
    return 0;
}

int vt_cli_buf_printf(struct vt_cli_buf *b, const char *fmt, ...)
{
    va_list ap;
    int n;
    char small[256];
    va_start(ap, fmt);
    n = vsnprintf(small, sizeof small, fmt, ap);
    va_end(ap);
    if (n < 0 || buf_reserve(b, (size_t)n))
        return -1;
    if ((size_t)n < sizeof small) {
        memcpy(b->p + b->len, small, (size_t)n + 1);
    } else {
        va_start(ap, fmt);
        vsnprintf(b->p + b->len, (size_t)n + 1, fmt, ap);
        va_end(ap);
    }
    b->len += (size_t)n;
    return 0;
}

int vt_cli_buf_append(struct vt_cli_buf *b, const void *data, size_t len)
{
    if (buf_reserve(b, len))
        return -1;
    if (len)
        memcpy(b->p + b->len, data, len);
    b->len += len;
    b->p[b->len] = 0;
    return 0;
}

void vt_cli_buf_free(struct vt_cli_buf *b)
{
    free(b->p);
    b->p = NULL, b->len = b->cap = 0;
}

int vt_cli_read_file(const char *path, uint8_t **data, size_t *len, char *err, size_t errcap)
{
    int is_stdin = !strcmp(path, "-");
    FILE *f = is_stdin ? stdin : fopen(path, "rb");
    struct vt_cli_buf b = { NULL, 0, 0 };
    const char *name = is_stdin ? "stdin" : path;
    int code = VT_OK;
    *data = NULL, *len = 0;
    if (!f) {
        snprintf(err, errcap, "%s: cannot open: %s", name, strerror(errno));
        return VT_E_IO;
    }
    for (;;) {
        size_t got;
        if (buf_reserve(&b, 65536)) {
            snprintf(err, errcap, "%s: out of memory", name);
            code = VT_E_NOMEM;
            goto out;
        }
        got = fread(b.p + b.len, 1, 65536, f);
        b.len += got;
        b.p[b.len] = 0;
        if (got < 65536)
            break;
    }
    if (ferror(f)) {
        snprintf(err, errcap, "%s: read error: %s", name, strerror(errno));
        code = VT_E_IO;
        goto out;
    }
    *data = (uint8_t *)b.p, *len = b.len;
    b.p = NULL;
out:
    if (!is_stdin)
        fclose(f);
    vt_cli_buf_free(&b);
    return code;
}

void vt_cli_format_double(char *buf, size_t cap, double v, int decimals)
{
    int prec;
    if (isnan(v)) {
        snprintf(buf, cap, "nan");
        return;
    }
    if (isinf(v)) {
        snprintf(buf, cap, "%s", v > 0 ? "inf" : "-inf");
        return;
    }
    if (decimals >= 0 && decimals <= 12) {
        snprintf(buf, cap, "%.*f", decimals, v);
        return;
    }
    for (prec = 15; prec <= 17; prec++) {
        snprintf(buf, cap, "%.*g", prec, v);
        if (strtod(buf, NULL) == v)
            return;
    }
}

int vt_cli_buf_xyz(struct vt_cli_buf *b, double x, double y, double z, int decimals)
{
    char sx[64], sy[64], sz[64];
    vt_cli_format_double(sx, sizeof sx, x, decimals);
    vt_cli_format_double(sy, sizeof sy, y, decimals);
    vt_cli_format_double(sz, sizeof sz, z, -1);
    return vt_cli_buf_printf(b, "%s %s %s\n", sx, sy, sz);
}

int vt_cli_buf_json_string(struct vt_cli_buf *b, const char *s)
{
    if (vt_cli_buf_append(b, "\"", 1))
        return -1;
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        int r;
        if (c == '"' || c == '\\')
            r = vt_cli_buf_printf(b, "\\%c", c);
        else if (c < 0x20)
            r = vt_cli_buf_printf(b, "\\u%04x", c);
        else
            r = vt_cli_buf_append(b, s, 1);
        if (r)
            return -1;
    }
    return vt_cli_buf_append(b, "\"", 1);
}

enum vt_report_format vt_cli_report_format(const char *path)
{
    if (vt_cli_ends_with(path, ".csv"))
        return VT_REPORT_CSV;
    if (vt_cli_ends_with(path, ".json"))
        return VT_REPORT_JSON;
    return VT_REPORT_MD;
}

int vt_cli_report_path_ok(const char *path)
{
    return !strcmp(path, "-") || vt_cli_ends_with(path, ".md") || vt_cli_ends_with(path, ".csv") ||
           vt_cli_ends_with(path, ".json");
}

/* The derived columns, as text ("" when undefined; the caller picks the placeholder). */
static void derived(const struct vt_cli_level_row *r, char *bps, char *ratio, size_t cap)
{
    bps[0] = ratio[0] = 0;
    if (r->samples)
        snprintf(bps, cap, "%.3f", 8.0 * (double)r->bytes / (double)r->samples);
    if (r->bytes)
        snprintf(ratio, cap, "%.1f", 2.0 * (double)r->samples / (double)r->bytes);
}

int vt_cli_level_table(enum vt_report_format fmt, size_t n, const struct vt_cli_level_row *rows,
                       struct vt_cli_buf *out)
{
    size_t k;
    int r = 0;
    switch (fmt) {
    case VT_REPORT_MD:
        r = vt_cli_buf_printf(out, "| tiles | E∞ %% | E₂ %% | bytes | bits/sample | ratio |\n"
                                   "|---:|---:|---:|---:|---:|---:|\n");
        break;
    case VT_REPORT_CSV:
        r = vt_cli_buf_printf(out, "tiles,linf_pct,l2_pct,bytes,bits_per_sample,ratio\n");
        break;
    case VT_REPORT_JSON: r = vt_cli_buf_printf(out, "{\"levels\":["); break;
    default: return -1;
    }
    for (k = 0; k < n && !r; k++) {
        const struct vt_cli_level_row *l = &rows[k];
        char bps[64], ratio[64];
        derived(l, bps, ratio, sizeof bps);
        switch (fmt) {
        case VT_REPORT_MD:
            r = vt_cli_buf_printf(out, "| %zu | %.4f | %.4f | %llu | %s | %s |\n", l->tiles,
                                  l->linf_pct, l->l2_pct, (unsigned long long)l->bytes,
                                  *bps ? bps : "-", *ratio ? ratio : "-");
            break;
        case VT_REPORT_CSV:
            r = vt_cli_buf_printf(out, "%zu,%.4f,%.4f,%llu,%s,%s\n", l->tiles, l->linf_pct,
                                  l->l2_pct, (unsigned long long)l->bytes, bps, ratio);
            break;
        case VT_REPORT_JSON:
            r = vt_cli_buf_printf(out,
                                  "%s{\"tiles\":%zu,\"linf_pct\":%.4f,\"l2_pct\":%.4f,"
                                  "\"bytes\":%llu,\"bits_per_sample\":%s,\"ratio\":%s}",
                                  k ? "," : "", l->tiles, l->linf_pct, l->l2_pct,
                                  (unsigned long long)l->bytes, *bps ? bps : "null",
                                  *ratio ? ratio : "null");
            break;
        }
    }
    if (!r && fmt == VT_REPORT_JSON)
        r = vt_cli_buf_printf(out, "]}\n");
    return r ? -1 : 0;
}

/* ---- decoding helpers --------------------------------------------------------- */

int vt_cli_decode_bytes(vt_decoder *d, const uint8_t *data, size_t len, const int *stop)
{
    size_t pos = 0;
    int st = VT_OK, fin;
    /* 64 KiB pieces: the decoder sees chunks split at arbitrary points, as from a pipe */
    while (pos < len && st == VT_OK && !(stop && *stop)) {
        size_t k = len - pos < VT_CLI_FEED_CHUNK ? len - pos : VT_CLI_FEED_CHUNK;
        st = vt_decoder_feed(d, data + pos, k);
        pos += k;
    }
    fin = vt_decoder_finish(d);
    return st != VT_OK ? st : fin;
}

const char *vt_cli_decoder_problem(const vt_decoder *d, int status)
{
    const char *m = d ? vt_decoder_errmsg(d) : NULL;
    return m && *m ? m : vt_strerror(status);
}

void vt_cli_levels_text(char *buf, size_t cap, size_t done, size_t total)
{
    if (done == 0)
        snprintf(buf, cap, "none of its %zu levels is complete", total);
    else if (done == 1)
        snprintf(buf, cap, "only level 0 of 0..%zu is complete", total ? total - 1 : 0);
    else
        snprintf(buf, cap, "levels 0..%zu of 0..%zu are complete", done - 1, total ? total - 1 : 0);
}

/* ---- originals -------------------------------------------------------------------- */

int vt_cli_original_read(const char *cmd, const char *path, unsigned long w, unsigned long h,
                         struct vt_cli_original *o)
{
    struct vt_cli_raster_opts ro = { w, h, NULL };
    return vt_cli_original_read_raster(cmd, path, &ro, o);
}

int vt_cli_original_read_raster(const char *cmd, const char *path,
                                const struct vt_cli_raster_opts *ro, struct vt_cli_original *o)
{
    struct vt_points pts;
    char err[1024];
    size_t k;
    int st;
    memset(o, 0, sizeof *o);
    o->path = path;
    o->grid = vt_cli_is_raster(path);
    if (!o->grid && !vt_cli_ends_with(path, ".xyz") && strcmp(path, "-"))
        return vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "%s: unknown original format (want .f32, .exr, .asc or .xyz)", path);
    if (o->grid) /* as compress reads its input (cli_raster.c) */
        return vt_cli_read_raster(cmd, path, ro, &o->g);
    if (ro->channel)
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "--channel applies to an .exr original, not %s",
                           path);
    memset(&pts, 0, sizeof pts);
    if ((st = vt_io_read_xyz(path, &pts, err, sizeof err)) != VT_OK)
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
    o->xy = malloc(2 * pts.n * sizeof *o->xy + 1);
    o->z = malloc(pts.n * sizeof *o->z + 1);
    o->lxy = malloc(2 * pts.n * sizeof *o->lxy + 1);
    if (!o->xy || !o->z || !o->lxy) {
        vt_io_points_free(&pts);
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s: out of memory", path);
    }
    for (k = 0; k < pts.n; k++) {
        if (!isfinite(pts.z[k])) {
            o->nonfinite++;
            continue;
        }
        o->xy[2 * o->n] = pts.x[k], o->xy[2 * o->n + 1] = pts.y[k], o->z[o->n++] = pts.z[k];
    }
    vt_io_points_free(&pts);
    return VT_EXIT_OK;
}

void vt_cli_original_free(struct vt_cli_original *o)
{
    vt_io_grid_free(&o->g);
    free(o->xy), free(o->z), free(o->lxy);
    o->xy = o->z = o->lxy = NULL;
    o->n = 0;
}

struct lkey {
    double x, y;
    size_t i;
};

static int cmp_lkey(const void *a, const void *b)
{
    const struct lkey *p = a, *q = b;
    if (p->x != q->x)
        return p->x < q->x ? -1 : 1;
    if (p->y != q->y)
        return p->y < q->y ? -1 : 1;
    return (p->i > q->i) - (p->i < q->i);
}

/*
 * Put the original's points where the encoder measured them: on the stream's lattice,
 * X = round((x - x0) / step) as vt_io_quantise does, evaluated at x0 + X*step (which
 * the decoder maps back to X exactly), and drop every point that shares a lattice
 * position with an earlier one (the encoder kept the first).  On a decimal lattice
 * this only removes rounding noise; on a non-decimal one (step = extent / (2^30 - 1))
 * input positions lie up to half a step off the lattice, and evaluating there would
 * not be the encoder's sample.
 */
static int snap_points(struct vt_cli_original *o, const struct vt_stream_geometry *g)
{
    struct lkey *t;
    uint8_t *drop;
    size_t i, k = 0;
    if (!(g->dx > 0) || !isfinite(g->dx) || !isfinite(g->x0) || !isfinite(g->y0) || o->n == 0) {
        for (i = 0; i < 2 * o->n; i++)
            o->lxy[i] = NAN; /* no lattice known: no positions */
        return 0;
    }
    t = malloc(o->n * sizeof *t);
    drop = calloc(o->n, 1);
    if (!t || !drop) {
        free(t), free(drop);
        return -1;
    }
    for (i = 0; i < o->n; i++) {
        t[i].x = fmin(nearbyint((o->xy[2 * i] - g->x0) / g->dx), VT_COORD_MAX);
        t[i].y = fmin(nearbyint((o->xy[2 * i + 1] - g->y0) / g->dx), VT_COORD_MAX);
        t[i].i = i;
    }
    qsort(t, o->n, sizeof *t, cmp_lkey);
    for (i = 1; i < o->n; i++)
        if (t[i].x == t[i - 1].x && t[i].y == t[i - 1].y)
            drop[t[i].i] = 1;
    for (i = 0; i < o->n; i++)
        if (!drop[i]) {
            double u = fmin(nearbyint((o->xy[2 * i] - g->x0) / g->dx), VT_COORD_MAX);
            double v = fmin(nearbyint((o->xy[2 * i + 1] - g->y0) / g->dx), VT_COORD_MAX);
            o->xy[2 * k] = g->x0 + u * g->dx;
            o->xy[2 * k + 1] = g->y0 + v * g->dx;
            o->lxy[2 * k] = u, o->lxy[2 * k + 1] = v;
            o->z[k++] = o->z[i];
        }
    o->merged = o->n - k;
    o->n = k;
    free(t), free(drop);
    return 0;
}

int vt_cli_original_match(const char *cmd, struct vt_cli_original *o, const char *input,
                          const vt_decoder *d)
{
    struct vt_stream_info info;
    if (vt_decoder_info(d, &info) != VT_OK)
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s: header not available", input);
    if (info.kind == VT_STREAM_GRID && !o->grid)
        return vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "%s is a grid stream: --against needs the grid (.f32 with .json or "
                           "--size), not %s",
                           input, o->path);
    if (info.kind != VT_STREAM_GRID && o->grid)
        return vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "%s is a scattered stream: --against needs its points (.xyz), not %s",
                           input, o->path);
    if (o->grid) {
        const uint8_t *mask = vt_decoder_valid_mask(d);
        size_t k, n, bad = 0, first = 0;
        if (o->g.w != info.width || o->g.h != info.height)
            return vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %ux%u samples, but %s is a %ux%u grid",
                               o->path, o->g.w, o->g.h, input, info.width, info.height);
        n = (size_t)o->g.w * o->g.h;
        /* the original's no-data must be the stream's (a NULL mask: every sample valid) */
        for (k = 0; k < n; k++) {
            int orig = !isnan(o->g.z[k]), strm = mask ? mask[k] != 0 : 1;
            if (orig != strm && bad++ == 0)
                first = k;
        }
        if (bad) {
            int orig = !isnan(o->g.z[first]);
            return vt_cli_fail(VT_EXIT_DATA, cmd,
                               "%s: no-data differs from %s's mask at %zu samples, first at row "
                               "%zu, column %zu (%s in the original, %s in the stream)",
                               o->path, input, bad, first / o->g.w, first % o->g.w,
                               orig ? "data" : "no-data", orig ? "no-data" : "data");
        }
        return VT_EXIT_OK;
    }
    {
        /* a stream of lon/lat points (compress --crs): its original is lon/lat too */
        struct vt_cli_geo g;
        int code = vt_cli_geo_stream(cmd, input, vt_decoder_georef(d), 0, &g);
        if (code == VT_EXIT_OK)
            code = vt_cli_geo_to_plane(cmd, o->path, &g, &info.geo, o->n, o->xy);
        if (code != VT_EXIT_OK)
            return code;
    }
    if (snap_points(o, &info.geo))
        return vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
    return VT_EXIT_OK;
}
