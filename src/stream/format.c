/* format.c - byte layout of the level stream (see format.h, docs/FORMAT.md). */
#include "stream/format.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "common/crc32.h"
#include "voroterra/delaunay.h"

void vt__wbuf_init(struct vt__wbuf *b, const struct vt_allocator *al)
{
    memset(b, 0, sizeof *b);
    b->al = al;
}

void vt__wbuf_bytes(struct vt__wbuf *b, const void *src, size_t n)
{
    if (b->failed || n == 0)
        return;
    if (b->len + n > b->cap && vt__grow(b->al, (void **)&b->p, &b->cap, b->len + n, 1) != VT_OK) {
        b->failed = 1;
        return;
    }
    memcpy(b->p + b->len, src, n);
    b->len += n;
}

static void put_le(struct vt__wbuf *b, uint64_t v, int n)
{
    uint8_t t[8];
    int i;
    for (i = 0; i < n; i++)
        t[i] = (uint8_t)(v >> (8 * i));
    vt__wbuf_bytes(b, t, (size_t)n);
}

void vt__wbuf_u8(struct vt__wbuf *b, uint32_t v)
{
    put_le(b, v, 1);
}
void vt__wbuf_u16(struct vt__wbuf *b, uint32_t v)
{
    put_le(b, v, 2);
}
void vt__wbuf_u32(struct vt__wbuf *b, uint32_t v)
{
    put_le(b, v, 4);
}
void vt__wbuf_u64(struct vt__wbuf *b, uint64_t v)
{
    put_le(b, v, 8);
}
void vt__wbuf_f64(struct vt__wbuf *b, double v)
{
    uint64_t u;
    memcpy(&u, &v, 8); /* IEEE 754 binary64, stored little-endian */
    put_le(b, u, 8);
}

void vt__wbuf_f32(struct vt__wbuf *b, float v)
{
    uint32_t u;
    memcpy(&u, &v, 4);
    put_le(b, u, 4);
}

void vt__wbuf_varint(struct vt__wbuf *b, uint64_t v)
{
    uint8_t t[10];
    int n = 0;
    do {
        t[n] = (uint8_t)(v & 0x7F);
        v >>= 7;
        if (v)
            t[n] |= 0x80;
        n++;
    } while (v);
    vt__wbuf_bytes(b, t, (size_t)n);
}

void vt__wbuf_chunk(struct vt__wbuf *b, const char *tag, const void *payload, size_t n)
{
    size_t at = b->len;
    uint32_t crc;
    vt__wbuf_bytes(b, tag, 4);
    vt__wbuf_u32(b, (uint32_t)n);
    vt__wbuf_bytes(b, payload, n);
    if (b->failed)
        return;
    crc = vt__crc32(0, b->p + at, 8 + n);
    vt__wbuf_u32(b, crc);
}

static uint64_t get_le(struct vt__rbuf *r, int n)
{
    uint64_t v = 0;
    int i;
    if (r->bad || r->len - r->pos < (size_t)n) {
        r->bad = 1;
        return 0;
    }
    for (i = 0; i < n; i++)
        v |= (uint64_t)r->p[r->pos + (size_t)i] << (8 * i);
    r->pos += (size_t)n;
    return v;
}

uint32_t vt__rbuf_u8(struct vt__rbuf *r)
{
    return (uint32_t)get_le(r, 1);
}
uint32_t vt__rbuf_u16(struct vt__rbuf *r)
{
    return (uint32_t)get_le(r, 2);
}
uint32_t vt__rbuf_u32(struct vt__rbuf *r)
{
    return (uint32_t)get_le(r, 4);
}
uint64_t vt__rbuf_u64(struct vt__rbuf *r)
{
    return get_le(r, 8);
}
double vt__rbuf_f64(struct vt__rbuf *r)
{
    uint64_t u = get_le(r, 8);
    double v;
    memcpy(&v, &u, 8);
    return v;
}
float vt__rbuf_f32(struct vt__rbuf *r)
{
    uint32_t u = (uint32_t)get_le(r, 4);
    float v;
    memcpy(&v, &u, 4);
    return v;
}

uint64_t vt__rbuf_varint(struct vt__rbuf *r)
{
    uint64_t v = 0;
    int shift = 0;
    for (;;) {
        uint32_t byte = (uint32_t)get_le(r, 1);
        if (r->bad)
            return 0;
        if (shift == 63 && byte > 1) {
            r->bad = 1; /* beyond 64 bits */
            return 0;
        }
        v |= (uint64_t)(byte & 0x7F) << shift;
        if (!(byte & 0x80))
            return v;
        shift += 7;
        if (shift > 63) {
            r->bad = 1;
            return 0;
        }
    }
}

const uint8_t *vt__rbuf_bytes(struct vt__rbuf *r, size_t n)
{
    const uint8_t *p;
    if (r->bad || r->len - r->pos < n) {
        r->bad = 1;
        return NULL;
    }
    p = r->p + r->pos;
    r->pos += n;
    return p;
}

/* ---- header ------------------------------------------------------------------------ */

void vt__header_write(struct vt__wbuf *b, const struct vt__header *h)
{
    const struct vt_stream_info *in = &h->info;
    size_t i, nl = strlen(in->geo.name);
    vt__wbuf_u16(b, VT_STREAM_VERSION_MAJOR);
    vt__wbuf_u16(b, VT_STREAM_VERSION_MINOR);
    vt__wbuf_u8(b, (uint32_t)in->kind);
    vt__wbuf_u8(b, (uint32_t)in->select);
    vt__wbuf_u16(b, 0); /* reserved */
    vt__wbuf_u32(b, in->width);
    vt__wbuf_u32(b, in->height);
    vt__wbuf_u32(b, in->grid_sx);
    vt__wbuf_u32(b, in->grid_sy);
    for (i = 0; i < 4; i++)
        vt__wbuf_u32(b, (uint32_t)in->bbox[i]);
    vt__wbuf_f64(b, in->geo.x0);
    vt__wbuf_f64(b, in->geo.y0);
    vt__wbuf_f64(b, in->geo.dx);
    vt__wbuf_f64(b, in->geo.dy);
    vt__wbuf_u32(b, (uint32_t)(int32_t)in->geo.decimals);
    vt__wbuf_u64(b, in->samples);
    vt__wbuf_u64(b, in->nodata);
    vt__wbuf_f64(b, in->zmin);
    vt__wbuf_f64(b, in->zmax);
    vt__wbuf_f64(b, in->quant);
    vt__wbuf_u64(b, in->max_tiles);
    vt__wbuf_f64(b, in->max_rms_pct);
    vt__wbuf_f64(b, in->max_err_pct);
    nl = nl > 63 ? 63 : nl;
    vt__wbuf_u8(b, (uint32_t)nl);
    vt__wbuf_bytes(b, in->geo.name, nl);
    vt__wbuf_u32(b, (uint32_t)in->georef_len);
    vt__wbuf_bytes(b, h->georef, in->georef_len);
    vt__wbuf_u32(b, (uint32_t)in->nlevels);
    for (i = 0; i < in->nlevels; i++) {
        const struct vt_stream_level *l = &h->lv[i];
        vt__wbuf_varint(b, l->tiles - (i ? h->lv[i - 1].tiles : 0));
        vt__wbuf_varint(b, l->chunk_bytes);
        vt__wbuf_f32(b, (float)l->linf);
        vt__wbuf_f32(b, (float)l->rms);
    }
}

void vt__header_free(struct vt__header *h, const struct vt_allocator *al)
{
    vt__free(al, h->lv);
    vt__free(al, h->georef);
    h->lv = NULL, h->georef = NULL;
}

#define BAD(...)                                                                                   \
    do {                                                                                           \
        snprintf(msg, cap, __VA_ARGS__);                                                           \
        r = VT_E_CORRUPT;                                                                          \
        goto fail;                                                                                 \
    } while (0)

static int finite_all(const double *v, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

int vt__header_parse(const uint8_t *p, size_t n, const struct vt_allocator *al,
                     struct vt__header *h, char *msg, size_t cap)
{
    struct vt__rbuf rb = { p, n, 0, 0 };
    struct vt_stream_info *in = &h->info;
    const uint8_t *bytes;
    size_t i, nl;
    int r;
    uint64_t prev = 0;

    memset(h, 0, sizeof *h);
    in->version_major = vt__rbuf_u16(&rb);
    in->version_minor = vt__rbuf_u16(&rb);
    if (!rb.bad && in->version_major != VT_STREAM_VERSION_MAJOR) {
        snprintf(msg, cap, "format version %u.%u, this build reads %u.x", in->version_major,
                 in->version_minor, VT_STREAM_VERSION_MAJOR);
        return VT_E_UNSUPPORTED;
    }
    in->kind = (int)vt__rbuf_u8(&rb);
    in->select = (int)vt__rbuf_u8(&rb);
    (void)vt__rbuf_u16(&rb);
    in->width = vt__rbuf_u32(&rb);
    in->height = vt__rbuf_u32(&rb);
    in->grid_sx = vt__rbuf_u32(&rb);
    in->grid_sy = vt__rbuf_u32(&rb);
    for (i = 0; i < 4; i++)
        in->bbox[i] = (int32_t)vt__rbuf_u32(&rb);
    in->geo.x0 = vt__rbuf_f64(&rb);
    in->geo.y0 = vt__rbuf_f64(&rb);
    in->geo.dx = vt__rbuf_f64(&rb);
    in->geo.dy = vt__rbuf_f64(&rb);
    in->geo.decimals = (int32_t)vt__rbuf_u32(&rb);
    in->samples = vt__rbuf_u64(&rb);
    in->nodata = vt__rbuf_u64(&rb);
    in->zmin = vt__rbuf_f64(&rb);
    in->zmax = vt__rbuf_f64(&rb);
    in->quant = vt__rbuf_f64(&rb);
    in->max_tiles = vt__rbuf_u64(&rb);
    in->max_rms_pct = vt__rbuf_f64(&rb);
    in->max_err_pct = vt__rbuf_f64(&rb);
    nl = vt__rbuf_u8(&rb);
    bytes = vt__rbuf_bytes(&rb, nl);
    if (rb.bad)
        BAD("header ends early");
    if (nl > 63)
        BAD("header: data set name of %zu bytes (at most 63)", nl);
    memcpy(in->geo.name, bytes, nl);
    in->geo.name[nl] = 0;
    in->georef_len = vt__rbuf_u32(&rb);
    if (in->georef_len > VT__MAX_GEOREF)
        BAD("header: georeference record of %zu bytes", in->georef_len);
    bytes = vt__rbuf_bytes(&rb, in->georef_len);
    in->nlevels = vt__rbuf_u32(&rb);
    if (rb.bad)
        BAD("header ends early");

    /* field bounds */
    if (in->kind != VT_STREAM_GRID && in->kind != VT_STREAM_POINTS)
        BAD("header: unknown input kind %d", in->kind);
    if (in->select < 0 || in->select > VT_SELECT_L2SUM)
        BAD("header: unknown selection rule %d", in->select);
    {
        double f[] = { in->geo.x0, in->geo.y0, in->geo.dx,      in->geo.dy,     in->zmin,
                       in->zmax,   in->quant,  in->max_rms_pct, in->max_err_pct };
        if (!finite_all(f, sizeof f / sizeof *f))
            BAD("header: a non-finite number");
    }
    /* heights are k*q with |k| < 2^30: q must keep them (and their sums) finite */
    if (!(in->quant > 0) || !(in->quant < VT__MAX_QUANT) || !(in->zmax >= in->zmin) ||
        !(in->geo.dx > 0) || !(in->geo.dy > 0))
        BAD("header: value step, height range or spacing out of bounds");
    if (in->bbox[0] < 0 || in->bbox[1] < 0 || in->bbox[2] < in->bbox[0] ||
        in->bbox[3] < in->bbox[1] || in->bbox[2] > VT_COORD_MAX || in->bbox[3] > VT_COORD_MAX)
        BAD("header: lattice bounding box out of bounds");
    if (in->kind == VT_STREAM_GRID) {
        uint64_t wh = (uint64_t)in->width * in->height;
        if (in->width == 0 || in->height == 0 || wh > VT__MAX_GRID_SAMPLES ||
            in->samples + in->nodata != wh || in->bbox[0] != 0 || in->bbox[1] != 0 ||
            (uint32_t)in->bbox[2] != in->width - 1 || (uint32_t)in->bbox[3] != in->height - 1)
            BAD("header: grid %ux%u inconsistent with its sample counts or box", in->width,
                in->height);
        if (in->grid_sx == 0 || in->grid_sy == 0 ||
            (uint64_t)(in->width - 1) * in->grid_sx > VT_COORD_MAX ||
            (uint64_t)(in->height - 1) * in->grid_sy > VT_COORD_MAX)
            BAD("header: grid lattice scale %u x %u out of bounds", in->grid_sx, in->grid_sy);
    } else if (in->width || in->height || in->nodata || in->samples > VT__MAX_GRID_SAMPLES ||
               in->grid_sx != 1 || in->grid_sy != 1) {
        BAD("header: scattered input with grid fields");
    }
    if (in->samples < 3)
        BAD("header: %llu samples", (unsigned long long)in->samples);
    if (in->nlevels == 0 || in->nlevels > VT__MAX_LEVELS)
        BAD("header: %zu levels", in->nlevels);
    in->amplitude = in->zmax - in->zmin;

    if (in->georef_len) {
        /* kept NUL-terminated for vt_decoder_georef; the record itself holds no NUL */
        h->georef = vt__alloc(al, in->georef_len + 1);
        if (!h->georef) {
            r = VT_E_NOMEM;
            goto fail;
        }
        memcpy(h->georef, bytes, in->georef_len);
        h->georef[in->georef_len] = 0;
        if (memchr(h->georef, 0, in->georef_len))
            BAD("header: georeference record holds a NUL byte");
    }
    h->lv = vt__alloc(al, in->nlevels * sizeof *h->lv);
    if (!h->lv) {
        r = VT_E_NOMEM;
        goto fail;
    }
    for (i = 0; i < in->nlevels; i++) {
        struct vt_stream_level *l = &h->lv[i];
        uint64_t dt = vt__rbuf_varint(&rb);
        l->chunk_bytes = vt__rbuf_varint(&rb);
        l->linf = vt__rbuf_f32(&rb);
        l->rms = vt__rbuf_f32(&rb);
        if (rb.bad)
            BAD("header: level table ends early");
        if (dt == 0 || dt > in->samples - prev)
            BAD("header: level %zu adds %llu tiles to %llu", i, (unsigned long long)dt,
                (unsigned long long)prev);
        l->tiles = (size_t)(prev + dt);
        l->linf_pct = in->amplitude > 0 ? 100.0 * l->linf / in->amplitude : 0.0;
        l->l2_pct = in->amplitude > 0 ? 100.0 * l->rms / in->amplitude : 0.0;
        if (l->tiles > in->samples || l->tiles < 3)
            BAD("header: level %zu has %zu tiles after %llu", i, l->tiles,
                (unsigned long long)prev);
        if (l->chunk_bytes < VT__CHUNK_OVERHEAD || l->chunk_bytes > VT__CHUNK_MAX)
            BAD("header: level %zu chunk of %llu bytes", i, (unsigned long long)l->chunk_bytes);
        {
            double f[] = { l->linf, l->rms };
            if (!finite_all(f, 2) || l->linf < 0 || l->rms < 0)
                BAD("header: level %zu errors not finite", i);
        }
        prev = l->tiles;
    }
    /* bytes beyond the known fields: written by a newer minor version, ignored */
    return VT_OK;
fail:
    vt__header_free(h, al);
    return r;
}
