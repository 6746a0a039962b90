/*
 * encode.c - the emission pass: a finished hierarchy to a level stream (stream.h).
 *
 * The hierarchy has chosen the sites and measured the errors against sites that carry
 * quantised heights; this pass only writes them down.  It runs the decoder's level
 * code (level.c) on a fresh state, level by level, so every prediction it codes a
 * residual against is the one the decoder will form, and it checks that each site's
 * height as the decoder will rebuild it equals the hierarchy's.
 */
#include <math.h>
#include <string.h>

#include "common/alloc.h"
#include "stream/format.h"
#include "stream/level.h"
#include "voroterra/stream.h"

static int code_mask(const struct vt_allocator *al, uint32_t w, uint32_t h, uint8_t *valid,
                     uint64_t nodata, struct vt__wbuf *out)
{
    struct vt__rc_enc e;
    struct vt__coder c = { &e, NULL };
    int r;
    vt__rc_enc_init(&e, al);
    r = vt__mask_code(&c, w, h, valid, nodata);
    if (r == VT_OK)
        r = vt__rc_enc_finish(&e);
    if (r == VT_OK)
        vt__wbuf_chunk(out, VT__TAG_MASK, e.buf, e.len);
    vt__free(al, e.buf);
    return r;
}

int vt_stream_encode(const vt_hierarchy *h, const struct vt_stream_geometry *geo,
                     const struct vt_allocator *alloc, uint8_t **out, size_t *len,
                     struct vt_stream_level_stats *stats)
{
    struct vt_allocator al;
    struct vt_hierarchy_params prm;
    struct vt_hierarchy_info hi;
    struct vt__header hd;
    struct vt__level_state L;
    struct vt__wbuf head, body, file;
    struct vt__site *s = NULL;
    uint32_t *ss = NULL, w = 0, hh = 0, sx, sy;
    uint8_t *valid = NULL;
    size_t nlev, ns, n, k, lvl, prev = 0;
    int grid, r, have_L = 0;
    int32_t box[4];

    if (!h || !geo || !out || !len)
        return VT_E_INVALID;
    *out = NULL, *len = 0;
    vt__allocator_init(&al, alloc);
    vt_hierarchy_params_get(h, &prm);
    vt_hierarchy_info(h, &hi);
    nlev = vt_hierarchy_level_count(h);
    if (!(prm.quant_step > 0) || !(prm.quant_step < VT__MAX_QUANT) || nlev == 0 ||
        nlev > VT__MAX_LEVELS || !(geo->dx > 0) || !(geo->dy > 0) || !isfinite(geo->x0) ||
        !isfinite(geo->y0))
        return VT_E_INVALID;
    grid = vt_hierarchy_grid_size(h, &w, &hh);
    sx = grid && prm.grid_sx ? prm.grid_sx : 1;
    sy = grid && prm.grid_sy ? prm.grid_sy : 1;
    n = vt_hierarchy_sample_count(h);

    memset(&hd, 0, sizeof hd);
    vt__wbuf_init(&head, &al);
    vt__wbuf_init(&body, &al);
    vt__wbuf_init(&file, &al);
    hd.lv = vt__alloc(&al, nlev * sizeof *hd.lv);
    valid = vt__alloc(&al, n ? n : 1);
    vt_hierarchy_sites(h, NULL, 0, &ns);
    ss = vt__alloc(&al, (ns ? ns : 1) * sizeof *ss);
    s = vt__alloc(&al, (ns ? ns : 1) * sizeof *s);
    if (!hd.lv || !valid || !ss || !s) {
        r = VT_E_NOMEM;
        goto out;
    }
    vt_hierarchy_sites(h, ss, ns, &ns);

    /* the lattice box of the valid samples, and the no-data mask */
    box[0] = box[1] = INT32_MAX, box[2] = box[3] = -1;
    for (k = 0; k < n; k++) {
        int32_t x, y;
        double z;
        vt_hierarchy_sample(h, k, &x, &y, &z);
        valid[k] = isfinite(z) ? 1 : 0;
        if (!valid[k])
            continue;
        box[0] = x < box[0] ? x : box[0], box[1] = y < box[1] ? y : box[1];
        box[2] = x > box[2] ? x : box[2], box[3] = y > box[3] ? y : box[3];
    }
    if (grid)
        box[0] = box[1] = 0, box[2] = (int32_t)w - 1, box[3] = (int32_t)hh - 1;

    /* header fields */
    {
        struct vt_stream_info *in = &hd.info;
        in->kind = grid ? VT_STREAM_GRID : VT_STREAM_POINTS;
        in->width = w, in->height = hh;
        in->grid_sx = sx, in->grid_sy = sy;
        memcpy(in->bbox, box, sizeof box);
        in->geo = *geo;
        in->geo.name[sizeof in->geo.name - 1] = 0;
        if (grid)
            in->geo.decimals = -100;
        in->samples = hi.samples;
        in->nodata = grid ? hi.nodata : 0;
        in->zmin = hi.zmin, in->zmax = hi.zmax;
        in->quant = prm.quant_step;
        in->select = prm.select;
        in->max_tiles = prm.max_tiles;
        in->max_rms_pct = prm.max_rms_pct, in->max_err_pct = prm.max_err_pct;
        in->nlevels = nlev;
        in->geo.georef = NULL;
        if (geo->georef) {
            in->georef_len = strlen(geo->georef);
            hd.georef = (uint8_t *)(uintptr_t)geo->georef; /* borrowed: written, not freed */
            if (in->georef_len > VT__MAX_GEOREF) {
                r = VT_E_INVALID;
                goto out;
            }
        }
    }

    if ((r = vt__level_init(&L, &al, grid, w, hh, sx, sy, box, prm.quant_step, grid ? valid : NULL,
                            ns)) != VT_OK)
        goto out;
    have_L = 1;
    if (grid && hd.info.nodata &&
        (r = code_mask(&al, w, hh, valid, hd.info.nodata, &head)) != VT_OK)
        goto out;

    for (lvl = 0; lvl < nlev; lvl++) {
        struct vt_level lv;
        struct vt__rc_enc e;
        struct vt__coder c = { &e, NULL };
        struct vt__wbuf pay;
        size_t m, j, at = body.len;
        double pb = 0, vb = 0;
        vt_hierarchy_level(h, lvl, &lv);
        if (lv.tiles <= prev || lv.tiles > ns || (lvl == 0 && lv.tiles < hi.hull_sites)) {
            r = VT_E_INVALID;
            goto out;
        }
        m = lv.tiles - prev;
        for (j = 0; j < m; j++) {
            int32_t x, y;
            double z, kk;
            vt_hierarchy_sample(h, ss[prev + j], &x, &y, &z);
            x /= (int32_t)sx, y /= (int32_t)sy; /* grids: lattice point -> column, row */
            kk = nearbyint(z / prm.quant_step);
            if (!(fabs(kk) < (double)VT__MAX_HEIGHT_STEPS)) {
                r = VT_E_RANGE;
                goto out;
            }
            s[j].x = x, s[j].y = y, s[j].k = (int32_t)kk;
            /* the decoder rebuilds k * q: it must be the height the hierarchy used */
            if ((double)s[j].k * prm.quant_step != vt_hierarchy_site_value(h, prev + j)) {
                r = VT_E_CHECK;
                goto out;
            }
        }
        vt__rc_enc_init(&e, &al);
        r = vt__level_code(&L, &c, lvl, m, lvl == 0 ? hi.hull_sites : 0, s, &pb, &vb);
        if (r == VT_OK)
            r = vt__rc_enc_finish(&e);
        if (r != VT_OK) {
            vt__free(&al, e.buf);
            goto out;
        }
        vt__wbuf_init(&pay, &al);
        vt__wbuf_u32(&pay, (uint32_t)lvl);
        vt__wbuf_u32(&pay, (uint32_t)m);
        vt__wbuf_bytes(&pay, e.buf, e.len);
        vt__free(&al, e.buf);
        if (pay.failed || pay.len > VT__CHUNK_MAX) {
            vt__free(&al, pay.p);
            r = pay.failed ? VT_E_NOMEM : VT_E_RANGE;
            goto out;
        }
        vt__wbuf_chunk(&body, VT__TAG_LEVL, pay.p, pay.len);
        vt__free(&al, pay.p);
        hd.lv[lvl].tiles = lv.tiles;
        hd.lv[lvl].linf = lv.linf, hd.lv[lvl].rms = lv.rms;
        hd.lv[lvl].linf_pct = lv.linf_pct, hd.lv[lvl].l2_pct = lv.l2_pct;
        hd.lv[lvl].chunk_bytes = body.len - at;
        if (stats) {
            stats[lvl].new_sites = m;
            stats[lvl].position_bits = pb;
            stats[lvl].value_bits = vb;
            stats[lvl].chunk_bytes = body.len - at;
        }
        prev = lv.tiles;
    }
    vt__wbuf_chunk(&body, VT__TAG_END, NULL, 0);

    /* file = magic + HEAD + MASK + levels + END */
    {
        struct vt__wbuf hp;
        vt__wbuf_init(&hp, &al);
        vt__header_write(&hp, &hd);
        vt__wbuf_bytes(&file, VT__MAGIC, VT__MAGIC_LEN);
        vt__wbuf_chunk(&file, VT__TAG_HEAD, hp.p, hp.len);
        r = hp.failed ? VT_E_NOMEM : VT_OK;
        vt__free(&al, hp.p);
        vt__wbuf_bytes(&file, head.p, head.len);
        vt__wbuf_bytes(&file, body.p, body.len);
        if (r == VT_OK && (file.failed || head.failed || body.failed))
            r = VT_E_NOMEM;
    }
    if (r == VT_OK && stats) {
        uint64_t end = VT__MAGIC_LEN + VT__CHUNK_OVERHEAD + head.len;
        struct vt__wbuf hp;
        vt__wbuf_init(&hp, &al);
        vt__header_write(&hp, &hd);
        end += hp.len;
        vt__free(&al, hp.p);
        for (lvl = 0; lvl < nlev; lvl++)
            stats[lvl].end_offset = (end += hd.lv[lvl].chunk_bytes);
    }
    if (r == VT_OK) {
        *out = file.p, *len = file.len;
        file.p = NULL;
    }
out:
    if (have_L)
        vt__level_free(&L);
    vt__free(&al, file.p);
    vt__free(&al, head.p);
    vt__free(&al, body.p);
    vt__free(&al, hd.lv);
    vt__free(&al, valid);
    vt__free(&al, ss);
    vt__free(&al, s);
    return r;
}

/* ---- default value step ---------------------------------------------------------- */

static int on_step(const float *zf, const double *zd, size_t n, double s)
{
    size_t i;
    for (i = 0; i < n; i++) {
        double v = zf ? (double)zf[i] : zd[i], k;
        if (!isfinite(v))
            continue;
        k = nearbyint(v / s);
        /* float inputs hold decimal steps only to their own precision */
        if (fabs(v - k * s) > (zf ? 0x1p-22 * fabs(v) : 1e-9 * fabs(v)) + 1e-300)
            return 0;
    }
    return 1;
}

double vt_stream_default_quant(const float *zf, const double *zd, size_t n)
{
    double lo = INFINITY, hi = -INFINITY, amp, q0, p, s;
    size_t i;
    int e;
    if ((!zf && !zd) || n == 0)
        return 0.0;
    for (i = 0; i < n; i++) {
        double v = zf ? (double)zf[i] : zd[i];
        if (!isfinite(v))
            continue;
        lo = v < lo ? v : lo;
        hi = v > hi ? v : hi;
    }
    if (!(hi >= lo))
        return 0.0;
    amp = hi - lo;
    q0 = amp > 0 ? amp / 1000.0 : 1.0;
    /* the data's own power-of-ten step, when it is at least q0: lossless */
    for (e = 6; e >= -9; e--) {
        s = pow(10.0, e);
        if (s < q0)
            break;
        if (on_step(zf, zd, n, s))
            return s;
    }
    if (amp == 0) {
        double m = fmax(1.0, fmax(fabs(lo), fabs(hi)));
        return ldexp(1.0, (int)floor(log2(m)) - 20);
    }
    /* the largest 1-2-5 number <= q0 */
    p = pow(10.0, floor(log10(q0)));
    if (5 * p <= q0)
        return 5 * p;
    if (2 * p <= q0)
        return 2 * p;
    return p;
}
