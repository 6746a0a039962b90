/*
 * decoder.c - incremental decoder of the level stream (decoder.h, docs/FORMAT.md).
 *
 * Bytes are appended to a pending buffer; whenever it holds a complete chunk the chunk
 * is checked (CRC-32) and decoded, and its bytes dropped.  The level state is the
 * encoder's (level.c), so the reconstruction is the encoder's to the bit.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "common/alloc.h"
#include "common/crc32.h"
#include "stream/format.h"
#include "stream/level.h"
#include "voroterra/decoder.h"

enum stage { ST_MAGIC, ST_HEAD, ST_MASK, ST_LEVELS, ST_END, ST_STOPPED };

struct vt_decoder {
    struct vt_allocator al;
    int status;
    int dirty; /* a level failed half way: the state is not any level's */
    char msg[256];
    enum stage stage;
    uint8_t *buf; /* pending bytes, stream offset `offset` */
    size_t len, cap;
    uint64_t offset;

    struct vt__header hd;
    int have_header;
    uint8_t *valid; /* grids [w*h] */
    struct vt__level_state L;
    int have_L;
    struct vt__site *tmp;
    size_t cap_tmp;
    size_t done, max_level;
    vt_level_fn cb;
    void *cbo;
};

static int set_fail(vt_decoder *d, int status, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static int set_fail(vt_decoder *d, int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d->msg, sizeof d->msg, fmt, ap);
    va_end(ap);
    d->status = status;
    return status;
}

int vt_decoder_create(const struct vt_allocator *alloc, vt_decoder **out)
{
    struct vt_allocator al;
    vt_decoder *d;
    if (!out)
        return VT_E_INVALID;
    vt__allocator_init(&al, alloc);
    d = vt__alloc(&al, sizeof *d);
    if (!d)
        return VT_E_NOMEM;
    memset(d, 0, sizeof *d);
    d->al = al;
    d->max_level = SIZE_MAX;
    *out = d;
    return VT_OK;
}

void vt_decoder_destroy(vt_decoder *d)
{
    if (!d)
        return;
    if (d->have_L)
        vt__level_free(&d->L);
    vt__header_free(&d->hd, &d->al);
    vt__free(&d->al, d->buf);
    vt__free(&d->al, d->valid);
    vt__free(&d->al, d->tmp);
    vt__free(&d->al, d);
}

int vt_decoder_set_max_level(vt_decoder *d, size_t max_level)
{
    if (!d || d->done > 0)
        return VT_E_INVALID;
    d->max_level = max_level;
    return VT_OK;
}

int vt_decoder_set_callback(vt_decoder *d, vt_level_fn fn, void *opaque)
{
    if (!d)
        return VT_E_INVALID;
    d->cb = fn, d->cbo = opaque;
    return VT_OK;
}

/* ---- chunks ---------------------------------------------------------------------- */

static int start_levels(vt_decoder *d)
{
    const struct vt_stream_info *in = &d->hd.info;
    int grid = in->kind == VT_STREAM_GRID, r;
    /* arrays sized once for the last level this decoder will decode (capped: a header
     * is only trusted as far as its CRC, the arrays still grow when needed) */
    size_t last = d->max_level < in->nlevels ? d->max_level : in->nlevels - 1;
    size_t expect =
        d->hd.lv[last].tiles < ((size_t)1 << 24) ? d->hd.lv[last].tiles : (size_t)1 << 24;
    r = vt__level_init(&d->L, &d->al, grid, in->width, in->height, in->grid_sx, in->grid_sy,
                       in->bbox, in->quant, d->valid, expect);
    if (r != VT_OK)
        return set_fail(d, r, "cannot set up the level state: %s", vt_strerror(r));
    d->have_L = 1;
    d->stage = ST_LEVELS;
    return VT_OK;
}

static int on_head(vt_decoder *d, const uint8_t *p, size_t n)
{
    char m[160];
    int r = vt__header_parse(p, n, &d->al, &d->hd, m, sizeof m);
    const struct vt_stream_info *in = &d->hd.info;
    size_t i;
    uint64_t end;
    if (r != VT_OK)
        return set_fail(d, r, "%s", m);
    d->have_header = 1;
    d->hd.info.header_bytes = (size_t)(d->offset + VT__CHUNK_OVERHEAD + n);
    if (in->kind == VT_STREAM_GRID) {
        size_t wh = (size_t)in->width * in->height;
        d->valid = vt__alloc(&d->al, wh);
        if (!d->valid)
            return set_fail(d, VT_E_NOMEM, "out of memory for a %ux%u mask", in->width, in->height);
        memset(d->valid, 1, wh);
    }
    if (in->kind == VT_STREAM_GRID && in->nodata) {
        d->stage = ST_MASK;
        return VT_OK;
    }
    end = d->hd.info.header_bytes;
    for (i = 0; i < in->nlevels; i++)
        d->hd.lv[i].end_offset = (end += d->hd.lv[i].chunk_bytes);
    return start_levels(d);
}

static int on_mask(vt_decoder *d, const uint8_t *p, size_t n)
{
    struct vt__rc_dec rd;
    struct vt__coder c = { NULL, &rd };
    const struct vt_stream_info *in = &d->hd.info;
    uint64_t end;
    size_t i;
    vt__rc_dec_init(&rd, p, n);
    if (vt__mask_code(&c, in->width, in->height, d->valid, in->nodata) != VT_OK)
        return set_fail(d, VT_E_CORRUPT, "no-data mask chunk: runs do not match the header");
    d->hd.info.header_bytes = (size_t)(d->offset + VT__CHUNK_OVERHEAD + n);
    end = d->hd.info.header_bytes;
    for (i = 0; i < in->nlevels; i++)
        d->hd.lv[i].end_offset = (end += d->hd.lv[i].chunk_bytes);
    return start_levels(d);
}

static int on_level(vt_decoder *d, const uint8_t *p, size_t n)
{
    const struct vt_stream_info *in = &d->hd.info;
    size_t k = d->done, prev = k ? d->hd.lv[k - 1].tiles : 0, m;
    struct vt__rbuf rb = { p, n, 0, 0 };
    struct vt__rc_dec rd;
    struct vt__coder c = { NULL, &rd };
    uint32_t idx, cnt;
    int r;
    if (k >= in->nlevels)
        return set_fail(d, VT_E_CORRUPT, "level chunk beyond the %zu levels of the header",
                        in->nlevels);
    if (n + VT__CHUNK_OVERHEAD != d->hd.lv[k].chunk_bytes)
        return set_fail(d, VT_E_CORRUPT, "level %zu: chunk of %zu bytes, the header says %llu", k,
                        n + VT__CHUNK_OVERHEAD, (unsigned long long)d->hd.lv[k].chunk_bytes);
    idx = vt__rbuf_u32(&rb);
    cnt = vt__rbuf_u32(&rb);
    m = d->hd.lv[k].tiles - prev;
    if (rb.bad || idx != k || cnt != m)
        return set_fail(d, VT_E_CORRUPT, "level %zu: chunk for level %u with %u sites", k, idx,
                        cnt);
    if (m > d->cap_tmp) {
        size_t cap = d->cap_tmp;
        if (vt__grow(&d->al, (void **)&d->tmp, &cap, m, sizeof *d->tmp) != VT_OK)
            return set_fail(d, VT_E_NOMEM, "level %zu: out of memory for %zu sites", k, m);
        d->cap_tmp = cap;
    }
    memset(d->tmp, 0, m * sizeof *d->tmp);
    vt__rc_dec_init(&rd, p + rb.pos, n - rb.pos);
    r = vt__level_code(&d->L, &c, k, m, 0, d->tmp, NULL, NULL);
    if (r != VT_OK) {
        d->dirty = 1;
        if (r == VT_E_CORRUPT)
            return set_fail(d, r, "level %zu: %s", k, d->L.msg);
        return set_fail(d, r, "level %zu: %s", k, vt_strerror(r));
    }
    d->done++;
    if (d->cb && d->cb(d->cbo, d, k))
        d->stage = ST_STOPPED;
    if (k >= d->max_level)
        d->stage = ST_STOPPED;
    return VT_OK;
}

static const char *chunk_name(const vt_decoder *d)
{
    static const char *names[] = { "magic", "header", "no-data mask", "level", "end", "end" };
    return names[d->stage];
}

/* Process the complete chunks in the buffer. */
static int process(vt_decoder *d)
{
    size_t at = 0;
    int r = VT_OK;
    while (d->stage != ST_STOPPED && d->status == VT_OK) {
        const uint8_t *p = d->buf + at;
        size_t avail = d->len - at;
        uint32_t plen, crc;
        char tag[5];
        if (d->stage == ST_MAGIC) {
            if (avail < VT__MAGIC_LEN)
                break;
            if (memcmp(p, VT__MAGIC, VT__MAGIC_LEN))
                return set_fail(d, VT_E_CORRUPT, "not a voroterra stream (bad magic)");
            at += VT__MAGIC_LEN, d->offset += VT__MAGIC_LEN;
            d->stage = ST_HEAD;
            continue;
        }
        if (d->stage == ST_END) {
            /* nothing may follow the end chunk, however the bytes are split */
            if (avail == 0)
                break;
            return set_fail(d, VT_E_CORRUPT, "%zu byte(s) after the end chunk at byte %llu", avail,
                            (unsigned long long)d->offset);
        }
        if (avail < 8)
            break;
        memcpy(tag, p, 4);
        tag[4] = 0;
        plen = vt__le32(p + 4);
        if (plen > VT__CHUNK_MAX)
            return set_fail(d, VT_E_CORRUPT, "%s chunk at byte %llu: length %u out of bounds",
                            chunk_name(d), (unsigned long long)d->offset, plen);
        if (avail < (size_t)plen + VT__CHUNK_OVERHEAD)
            break;
        crc = vt__le32(p + 8 + plen);
        if (vt__crc32(0, p, 8 + (size_t)plen) != crc)
            return set_fail(d, VT_E_CORRUPT, "%s chunk at byte %llu: checksum mismatch",
                            d->stage == ST_LEVELS && d->done < d->hd.info.nlevels ? "level"
                                                                                  : chunk_name(d),
                            (unsigned long long)d->offset);
        if (tag[0] >= 'a' && tag[0] <= 'z') {
            /* ancillary chunk of a newer writer: skipped */
        } else if (d->stage == ST_HEAD) {
            if (memcmp(tag, VT__TAG_HEAD, 4))
                return set_fail(d, VT_E_CORRUPT, "expected the header chunk, found '%.4s'", tag);
            r = on_head(d, p + 8, plen);
        } else if (d->stage == ST_MASK) {
            if (memcmp(tag, VT__TAG_MASK, 4))
                return set_fail(d, VT_E_CORRUPT, "expected the no-data mask chunk, found '%.4s'",
                                tag);
            r = on_mask(d, p + 8, plen);
        } else if (d->stage == ST_LEVELS && !memcmp(tag, VT__TAG_LEVL, 4)) {
            r = on_level(d, p + 8, plen);
        } else if (d->stage == ST_LEVELS && !memcmp(tag, VT__TAG_END, 4)) {
            if (d->done != d->hd.info.nlevels)
                return set_fail(d, VT_E_CORRUPT, "end chunk after %zu of %zu levels", d->done,
                                d->hd.info.nlevels);
            d->stage = ST_END;
        } else if (d->stage == ST_END) {
            return set_fail(d, VT_E_CORRUPT, "data after the end chunk at byte %llu",
                            (unsigned long long)d->offset);
        } else {
            return set_fail(d, VT_E_UNSUPPORTED, "unknown chunk '%.4s' at byte %llu", tag,
                            (unsigned long long)d->offset);
        }
        if (r != VT_OK)
            return r;
        at += (size_t)plen + VT__CHUNK_OVERHEAD;
        d->offset += (uint64_t)plen + VT__CHUNK_OVERHEAD;
    }
    if (at) {
        memmove(d->buf, d->buf + at, d->len - at);
        d->len -= at;
    }
    return d->status;
}

int vt_decoder_feed(vt_decoder *d, const void *data, size_t len)
{
    if (!d || (!data && len))
        return VT_E_INVALID;
    if (d->status != VT_OK)
        return d->status;
    if (d->stage == ST_STOPPED || len == 0)
        return VT_OK;
    if (d->stage == ST_END)
        return set_fail(d, VT_E_CORRUPT, "%zu byte(s) after the end chunk at byte %llu",
                        d->len + len, (unsigned long long)d->offset);
    if (d->len + len > d->cap &&
        vt__grow(&d->al, (void **)&d->buf, &d->cap, d->len + len, 1) != VT_OK)
        return set_fail(d, VT_E_NOMEM, "out of memory buffering input");
    memcpy(d->buf + d->len, data, len);
    d->len += len;
    return process(d);
}

int vt_decoder_finish(vt_decoder *d)
{
    if (!d)
        return VT_E_INVALID;
    if (d->status != VT_OK)
        return d->status;
    if (d->stage == ST_END || d->stage == ST_STOPPED)
        return VT_OK;
    if (!d->have_header)
        return set_fail(d, VT_E_TRUNCATED, "the stream ends inside its %s (byte %llu)",
                        d->stage == ST_MAGIC ? "magic" : "header",
                        (unsigned long long)(d->offset + d->len));
    if (d->stage == ST_MASK)
        return set_fail(d, VT_E_TRUNCATED,
                        "the stream ends inside its no-data mask chunk (byte %llu): no level "
                        "complete",
                        (unsigned long long)(d->offset + d->len));
    if (d->done < d->hd.info.nlevels)
        return set_fail(d, VT_E_TRUNCATED,
                        "the stream ends inside level %zu at byte %llu: %zu of %zu levels "
                        "complete",
                        d->done, (unsigned long long)(d->offset + d->len), d->done,
                        d->hd.info.nlevels);
    return set_fail(d, VT_E_TRUNCATED,
                    "the stream ends before its end chunk (all %zu levels "
                    "complete)",
                    d->done);
}

int vt_decoder_status(const vt_decoder *d)
{
    return d ? d->status : VT_E_INVALID;
}

const char *vt_decoder_errmsg(const vt_decoder *d)
{
    if (!d)
        return "no decoder";
    return d->status == VT_OK ? "ok" : d->msg;
}

/* ---- results ------------------------------------------------------------------- */

int vt_decoder_info(const vt_decoder *d, struct vt_stream_info *out)
{
    if (!d || !out)
        return VT_E_INVALID;
    if (!d->have_header)
        return VT_E_NOT_FOUND;
    *out = d->hd.info;
    out->geo.georef = vt_decoder_georef(d);
    return VT_OK;
}

int vt_decoder_level_info(const vt_decoder *d, size_t k, struct vt_stream_level *out)
{
    if (!d || !out)
        return VT_E_INVALID;
    if (!d->have_header || k >= d->hd.info.nlevels)
        return VT_E_NOT_FOUND;
    *out = d->hd.lv[k];
    return VT_OK;
}

const char *vt_decoder_georef(const vt_decoder *d)
{
    return d && d->have_header && d->hd.georef ? (const char *)d->hd.georef : "";
}

size_t vt_decoder_levels_done(const vt_decoder *d)
{
    return d ? d->done : 0;
}

size_t vt_decoder_site_count(const vt_decoder *d)
{
    return d && d->have_L ? d->L.nsites : 0;
}

/* lattice -> input coordinates */
static void to_input(const vt_decoder *d, double lx, double ly, double *x, double *y)
{
    const struct vt_stream_info *in = &d->hd.info;
    *x = in->geo.x0 + lx * in->geo.dx;
    *y = in->kind == VT_STREAM_GRID ? in->geo.y0 - ly * in->geo.dy : in->geo.y0 + ly * in->geo.dy;
}

int vt_decoder_site(const vt_decoder *d, size_t j, int32_t *lx, int32_t *ly, double *x, double *y,
                    double *z)
{
    const struct vt__site *s;
    double px, py;
    if (!d)
        return VT_E_INVALID;
    if (!d->have_L || j >= d->L.nsites)
        return VT_E_NOT_FOUND;
    s = &d->L.sites[j];
    to_input(d, s->x, s->y, &px, &py);
    if (lx)
        *lx = s->x;
    if (ly)
        *ly = s->y;
    if (x)
        *x = px;
    if (y)
        *y = py;
    if (z)
        *z = d->L.vals[j];
    return VT_OK;
}

const vt_delaunay *vt_decoder_triangulation(const vt_decoder *d)
{
    return d && d->have_L ? d->L.dt : NULL;
}

const uint8_t *vt_decoder_valid_mask(const vt_decoder *d)
{
    return d && d->have_L && d->hd.info.kind == VT_STREAM_GRID ? d->valid : NULL;
}

static int can_eval(const vt_decoder *d)
{
    if (!d)
        return VT_E_INVALID;
    if (d->dirty)
        return VT_E_CORRUPT;
    return d->done ? VT_OK : VT_E_NOT_FOUND;
}

int vt_decoder_eval_samples(vt_decoder *d, double *out)
{
    const struct vt_stream_info *in;
    const uint8_t *blocked;
    size_t i, n, r, c, w;
    int st = VT_OK;
    if ((st = can_eval(d)) != VT_OK)
        return st;
    in = &d->hd.info;
    if (!out || in->kind != VT_STREAM_GRID)
        return VT_E_INVALID;
    /* Sites carry their own value (Sibson weight 1, so this is what the interpolant
     * gives there, bit for bit); only the other samples are evaluated, in a serpentine
     * raster order so that every walk is short. */
    n = (size_t)in->width * in->height;
    w = in->width;
    blocked = d->L.blocked;
    for (i = 0; i < n; i++)
        out[i] = NAN;
    for (i = 0; i < d->L.nsites; i++)
        out[(size_t)d->L.sites[i].y * w + (size_t)d->L.sites[i].x] = d->L.vals[i];
    for (r = 0; r < in->height && st == VT_OK; r++)
        for (c = 0; c < w && st == VT_OK; c++) {
            size_t cc = (r & 1) ? w - 1 - c : c, k = r * w + cc;
            if (!blocked[k])
                st = vt_sibson_value(d->L.sb, d->L.vals, 1, (double)cc * d->L.sx,
                                     (double)r * d->L.sy, &out[k]);
        }
    return st;
}

int vt_decoder_eval_raster(vt_decoder *d, uint32_t w, uint32_t h, double *out, size_t *noutside)
{
    const struct vt_stream_info *in;
    double x0, y0, sx, sy;
    int r;
    if ((r = can_eval(d)) != VT_OK)
        return r;
    if (!out || w == 0 || h == 0)
        return VT_E_INVALID;
    in = &d->hd.info;
    /* corners of the box map to the raster's corner samples; row 0 = north */
    sx = w > 1 ? (double)(in->bbox[2] - in->bbox[0]) / (double)(w - 1) : 0.0;
    sy = h > 1 ? (double)(in->bbox[3] - in->bbox[1]) / (double)(h - 1) : 0.0;
    x0 = w > 1 ? in->bbox[0] : 0.5 * (in->bbox[0] + in->bbox[2]);
    if (in->kind == VT_STREAM_GRID)
        y0 = h > 1 ? in->bbox[1] : 0.5 * (in->bbox[1] + in->bbox[3]);
    else
        y0 = h > 1 ? in->bbox[3] : 0.5 * (in->bbox[1] + in->bbox[3]), sy = -sy;
    /* grids: columns and rows to lattice points */
    x0 *= d->L.sx, sx *= d->L.sx, y0 *= d->L.sy, sy *= d->L.sy;
    return vt_sibson_raster(d->L.sb, d->L.vals, 1, x0, y0, sx, sy, w, h, out, noutside);
}

int vt_decoder_eval_points(vt_decoder *d, size_t n, const double *xy, double *out, size_t *noutside)
{
    const struct vt_stream_info *in;
    size_t i, nout = 0;
    int r;
    if ((r = can_eval(d)) != VT_OK)
        return r;
    if ((!xy || !out) && n)
        return VT_E_INVALID;
    in = &d->hd.info;
    for (i = 0; i < n; i++) {
        double lx = (xy[2 * i] - in->geo.x0) / in->geo.dx, ly;
        ly = in->kind == VT_STREAM_GRID ? (in->geo.y0 - xy[2 * i + 1]) / in->geo.dy
                                        : (xy[2 * i + 1] - in->geo.y0) / in->geo.dy;
        /* the encoder's positions are lattice points: snap what is one up to rounding */
        if (fabs(lx - nearbyint(lx)) <= 1e-6)
            lx = nearbyint(lx);
        if (fabs(ly - nearbyint(ly)) <= 1e-6)
            ly = nearbyint(ly);
        lx *= d->L.sx, ly *= d->L.sy; /* grids: columns and rows to lattice points */
        r = vt_sibson_value(d->L.sb, d->L.vals, 1, lx, ly, &out[i]);
        /* a finite point beyond the lattice's range (over 2^40 steps out, or so far
         * that the steps overflow) is far outside the sites, which lie on [0, 2^30) */
        if (r == VT_E_OUTSIDE || ((r == VT_E_RANGE || r == VT_E_NONFINITE) && isfinite(xy[2 * i]) &&
                                  isfinite(xy[2 * i + 1]))) {
            out[i] = NAN;
            nout++;
        } else if (r != VT_OK) {
            return r;
        }
    }
    if (noutside)
        *noutside = nout;
    return VT_OK;
}
