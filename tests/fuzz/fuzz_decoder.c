/*
 * fuzz_decoder.c - libFuzzer target for the incremental stream decoder (decoder.h).
 *
 * Input: two control bytes, then the stream.
 *   byte 0  how the stream is cut into feed pieces: bits 0-1 pick the mode (one
 *           piece, 1-byte pieces, pieces of 1..2^k bytes, pieces of 1..4096 bytes),
 *           the whole byte seeds the piece-size generator;
 *   byte 1  bit 7: the level callback stops decoding at level (bits 0-2);
 *           bit 6: vt_decoder_set_max_level(bits 3-4) before feeding;
 *           bit 5: recompute every chunk's CRC-32 first, so that mutations reach the
 *           header parser, the mask and the level decoder instead of the checksum.
 * The decoder gets an allocator that refuses once 256 MiB are live, so that a damaged
 * header asking for a huge raster yields VT_E_NOMEM instead of exhausting the machine;
 * it tracks every block's size, which also proves that destroy frees everything.
 *
 * At every decoded level (from the callback) and at the end, everything a caller may
 * query is queried: info, level table, sites, triangulation, eval_samples (grids up
 * to 2^20 samples), a 16x16 raster and a few points.  Properties asserted (abort =
 * what the fuzzer reports): memory safety (ASan/UBSan), sites inside the header's
 * lattice box, site counts matching the level table, a valid triangulation,
 * reconstructions within the range of the site heights (Sibson's interpolant is a
 * convex combination), sticky failures with a message, no leaked block - and the
 * outcome (status, levels, sites) equal to that of the same bytes fed in one piece:
 * the API promises that any split decodes the same.
 *
 * -DFUZZ_DECODER_IGNORE_KNOWN tolerates the open findings whose reproducers are the
 * corpus's crash-* files, to fuzz past them until they are fixed.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "voroterra/decoder.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define CAP_BYTES ((size_t)256 << 20)
#define SAMPLES_EVAL_MAX ((size_t)1 << 20)  /* eval_samples at the end */
#define SAMPLES_LEVEL_MAX ((size_t)1 << 16) /* eval_samples in the level callback */
#define HDR 16                              /* size header before each block (alignment) */

/* r: the status that was wrong (0 if none) */
static void fail_st(const char *what, int r, const vt_decoder *d)
{
    fprintf(stderr, "fuzz_decoder: %s, status %d (decoder: %s)\n", what, r,
            d ? vt_decoder_errmsg(d) : "-");
    abort();
}

static void fail(const char *what, const vt_decoder *d)
{
    fail_st(what, 0, d);
}

/* CRC-32 (IEEE, reflected, as zlib), bit by bit: independent of the library's table. */
static uint32_t crc32_ieee(const uint8_t *p, size_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    size_t i;
    int k;
    for (i = 0; i < n; i++) {
        c ^= p[i];
        for (k = 0; k < 8; k++)
            c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return ~c;
}

/* Rewrite the CRC of every complete chunk after the 8-byte magic. */
static void fix_crcs(uint8_t *p, size_t n)
{
    size_t at = 8;
    while (at + 12 <= n) {
        uint32_t len = (uint32_t)p[at + 4] | (uint32_t)p[at + 5] << 8 | (uint32_t)p[at + 6] << 16 |
                       (uint32_t)p[at + 7] << 24,
                 crc;
        if (len > n - at - 12)
            break;
        crc = crc32_ieee(p + at, 8 + (size_t)len);
        p[at + 8 + len] = (uint8_t)crc, p[at + 9 + len] = (uint8_t)(crc >> 8);
        p[at + 10 + len] = (uint8_t)(crc >> 16), p[at + 11 + len] = (uint8_t)(crc >> 24);
        at += 12 + (size_t)len;
    }
}

/* ---- the capped allocator ----------------------------------------------------------- */

struct cap {
    size_t live, limit;
    size_t blocks;
};

static void *cap_alloc(void *opaque, size_t size)
{
    struct cap *c = opaque;
    unsigned char *p;
    if (size > c->limit - c->live)
        return NULL;
    p = malloc(size + HDR);
    if (!p)
        return NULL;
    memcpy(p, &size, sizeof size);
    c->live += size;
    c->blocks++;
    return p + HDR;
}

static void cap_free(void *opaque, void *ptr)
{
    struct cap *c = opaque;
    unsigned char *p = ptr;
    size_t size;
    if (!p)
        return;
    p -= HDR;
    memcpy(&size, p, sizeof size);
    if (size > c->live || c->blocks == 0)
        fail("allocator: freeing more than is live", NULL);
    c->live -= size;
    c->blocks--;
    free(p);
}

static void *cap_realloc(void *opaque, void *ptr, size_t size)
{
    struct cap *c = opaque;
    unsigned char *p = ptr, *q;
    size_t old;
    if (!p)
        return cap_alloc(opaque, size);
    p -= HDR;
    memcpy(&old, p, sizeof old);
    if (size > old && size - old > c->limit - c->live)
        return NULL; /* the old block stays intact */
    q = realloc(p, size + HDR);
    if (!q)
        return NULL;
    memcpy(q, &size, sizeof size);
    c->live = c->live - old + size;
    return q + HDR;
}

/* ---- queries ---------------------------------------------------------------------- */

struct ctl {
    int stop_at;   /* level at which the callback stops, -1 = never */
    int max_level; /* -1 = not set */
    int evaluate;  /* run the queries (the reference decoder only counts) */
    const uint8_t *extra;
    size_t nextra;
    size_t calls;
};

static int within(double v, double lo, double hi)
{
    double tol = 1e-9 * fmax(1.0, fmax(fabs(lo), fabs(hi)));
    return v >= lo - tol && v <= hi + tol;
}

/* Everything a caller may ask of the decoder in its current state. */
static void query(vt_decoder *d, const struct ctl *c, int in_callback)
{
    struct vt_stream_info in;
    struct vt_stream_level lv;
    size_t done = vt_decoder_levels_done(d), ns = vt_decoder_site_count(d), j, k, nout;
    double zlo = INFINITY, zhi = -INFINITY, *out, xy[2 * 12], pv[12];
    int have_info = vt_decoder_info(d, &in) == VT_OK, healthy, r;

    if (!have_info) {
        if (vt_decoder_georef(d)[0])
            fail("a georeference record without a header", d);
        if (done || ns)
            fail("levels or sites without a header", d);
        return;
    }
    if (in.nlevels == 0 || done > in.nlevels)
        fail("levels done beyond the level table", d);
    if (!in.geo.georef || strcmp(in.geo.georef, vt_decoder_georef(d)) ||
        strlen(in.geo.georef) != in.georef_len)
        fail("the georeference record differs from its length", d);
    for (k = 0; k < in.nlevels; k++)
        if (vt_decoder_level_info(d, k, &lv) != VT_OK)
            fail("level_info within the table", d);
    if (vt_decoder_level_info(d, in.nlevels, &lv) != VT_E_NOT_FOUND)
        fail("level_info past the table", d);
    /* a level that failed half way leaves the decoder in no level's state; otherwise
     * the sites are exactly those of the last complete level */
    r = vt_decoder_status(d);
    healthy = r == VT_OK || r == VT_E_TRUNCATED || r == VT_E_UNSUPPORTED;
    if (healthy && done) {
        vt_decoder_level_info(d, done - 1, &lv);
        if (lv.tiles != ns)
            fail("site count differs from the level table", d);
    }
    for (j = 0; j < ns; j++) {
        int32_t lx, ly;
        double x, y, z;
        if (vt_decoder_site(d, j, &lx, &ly, &x, &y, &z) != VT_OK)
            fail("site j < count not found", d);
        if (lx < in.bbox[0] || lx > in.bbox[2] || ly < in.bbox[1] || ly > in.bbox[3])
            fail("a site outside the header's lattice box", d);
        if (!isfinite(z))
            fail("a non-finite site height", d);
        zlo = fmin(zlo, z), zhi = fmax(zhi, z);
        if (j < 6) /* evaluate at a few sites (input coordinates) */
            xy[2 * j] = x, xy[2 * j + 1] = y;
    }
    if (vt_decoder_site(d, ns, NULL, NULL, NULL, NULL, NULL) != VT_E_NOT_FOUND)
        fail("site past the count", d);
    if (done == 0) {
        r = vt_decoder_eval_raster(d, 4, 4, pv, NULL);
        /* NOT_FOUND; CORRUPT when level 0 failed half way */
        if (r != VT_E_NOT_FOUND && !(r == VT_E_CORRUPT && !healthy))
            fail_st("eval before any level", r, d);
        return;
    }
    if (healthy && !in_callback && ns <= 4096) {
        const vt_delaunay *dt = vt_decoder_triangulation(d);
        if (!dt || vt_delaunay_site_count(dt) != ns || vt_delaunay_check((vt_delaunay *)dt))
            fail("the triangulation fails its self-check", d);
    }

    /* grids: at every sample */
    if (in.kind == VT_STREAM_GRID &&
        (size_t)in.width * in.height <= (in_callback ? SAMPLES_LEVEL_MAX : SAMPLES_EVAL_MAX)) {
        size_t n = (size_t)in.width * in.height;
        out = malloc(n * sizeof *out + 8);
        if (!out)
            abort();
        r = vt_decoder_eval_samples(d, out);
#ifdef FUZZ_DECODER_IGNORE_KNOWN
        if (r == VT_E_OUTSIDE) /* crash-eval-samples-outside-hull */
            r = VT_E_NOMEM;
#endif
        if (healthy && r != VT_OK && r != VT_E_NOMEM)
            fail_st("eval_samples of a complete level", r, d);
        if (r == VT_OK)
            for (j = 0; j < n; j++)
                if (!isnan(out[j]) && !within(out[j], zlo, zhi))
                    fail("eval_samples beyond the site heights", d);
        free(out);
    } else if (in.kind != VT_STREAM_GRID) {
        r = vt_decoder_eval_samples(d, pv); /* CORRUPT first if a level failed half way */
        if (r != VT_E_INVALID && !(r == VT_E_CORRUPT && !healthy))
            fail_st("eval_samples on a scattered stream", r, d);
    }

    /* a raster over the extent */
    out = malloc(16 * 16 * sizeof *out);
    if (!out)
        abort();
    nout = 0;
    r = vt_decoder_eval_raster(d, 16, 16, out, &nout);
    if (healthy && r != VT_OK && r != VT_E_NOMEM)
        fail_st("eval_raster of a complete level", r, d);
    if (r == VT_OK) {
        size_t nan = 0;
        for (j = 0; j < 256; j++) {
            if (isnan(out[j]))
                nan++;
            else if (!within(out[j], zlo, zhi))
                fail("eval_raster beyond the site heights", d);
        }
        if (nan != nout)
            fail("eval_raster: NaN count differs from the outside count", d);
    }
    r = vt_decoder_eval_raster(d, 1, 1, out, NULL);
    if (healthy && r != VT_OK && r != VT_E_NOMEM)
        fail_st("eval_raster 1x1", r, d);
    free(out);

    /* points: some sites, points in the lattice box placed by input bytes, and
     * hostile values */
    k = ns < 6 ? ns : 6;
    for (j = 0; j < 4; j++, k++) {
        size_t b = c->nextra ? (j * 4) % c->nextra : 0;
        double fx = 0.5, fy = 0.5, lx, ly;
        if (c->nextra >= 4)
            fx = (c->extra[b] | c->extra[(b + 1) % c->nextra] << 8) / 65535.0,
            fy = (c->extra[(b + 2) % c->nextra] | c->extra[(b + 3) % c->nextra] << 8) / 65535.0;
        lx = in.bbox[0] + fx * (double)(in.bbox[2] - in.bbox[0]);
        ly = in.bbox[1] + fy * (double)(in.bbox[3] - in.bbox[1]);
        xy[2 * k] = in.geo.x0 + lx * in.geo.dx;
        xy[2 * k + 1] =
            in.kind == VT_STREAM_GRID ? in.geo.y0 - ly * in.geo.dy : in.geo.y0 + ly * in.geo.dy;
    }
    xy[2 * k] = NAN, xy[2 * k + 1] = 0;
    xy[2 * k + 2] = 1e300, xy[2 * k + 3] = -1e300;
    r = vt_decoder_eval_points(d, k, xy, pv, &nout);
    if (healthy && r != VT_OK && r != VT_E_NONFINITE && r != VT_E_RANGE && r != VT_E_NOMEM)
        fail_st("eval_points of a complete level", r, d);
    if (r == VT_OK)
        for (j = 0; j < k; j++)
            if (!isnan(pv[j]) && !within(pv[j], zlo, zhi))
                fail("eval_points beyond the site heights", d);
    r = vt_decoder_eval_points(d, 2, xy + 2 * k, pv, &nout);
    if (r == VT_OK && nout != 2)
        fail("eval_points accepted NaN / 1e300 as inside points", d);
    (void)vt_decoder_valid_mask(d);
}

static int on_level(void *opaque, vt_decoder *d, size_t level)
{
    struct ctl *c = opaque;
    if (vt_decoder_levels_done(d) != level + 1)
        fail("callback level differs from levels done", d);
    if (level != c->calls++)
        fail("callback levels out of order", d);
    if (c->evaluate)
        query(d, c, 1);
    return c->stop_at >= 0 && level >= (size_t)c->stop_at;
}

/* ---- one run ------------------------------------------------------------------------ */

struct outcome {
    int status;
    size_t levels, sites;
    double *site; /* [3*sites]: lx, ly, z */
};

static uint64_t next(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static void run(const uint8_t *p, size_t n, uint8_t split, struct ctl *c, struct outcome *o)
{
    struct cap cap = { 0, CAP_BYTES, 0 };
    struct vt_allocator al = { cap_alloc, cap_free, &cap, cap_realloc };
    vt_decoder *d = NULL;
    uint64_t seed = split;
    size_t pos = 0, j;
    int mode = split & 3, st = VT_OK, r;

    if (vt_decoder_create(&al, &d) != VT_OK)
        fail("create", NULL);
    if (c->max_level >= 0 && vt_decoder_set_max_level(d, (size_t)c->max_level) != VT_OK)
        fail("set_max_level before feeding", d);
    vt_decoder_set_callback(d, on_level, c);
    if (c->evaluate)
        query(d, c, 0); /* nothing fed yet */
    while (pos < n) {
        size_t m = n - pos;
        if (mode == 1)
            m = 1;
        else if (mode == 2)
            m = 1 + (size_t)(next(&seed) % ((uint64_t)1 << (1 + (split >> 2) % 10)));
        else if (mode == 3)
            m = 1 + (size_t)(next(&seed) % 4096);
        m = m > n - pos ? n - pos : m;
        r = vt_decoder_feed(d, p + pos, m);
        if (st != VT_OK && r != st)
            fail("a failure is not sticky", d);
        if (r != VT_OK && r != VT_E_CORRUPT && r != VT_E_UNSUPPORTED && r != VT_E_NOMEM)
            fail("feed returned an undocumented status", d);
        st = r;
        pos += m;
        if (st != VT_OK && (next(&seed) & 3) == 0)
            break; /* callers may stop at the first failure, or keep feeding */
    }
    r = vt_decoder_finish(d);
    if (st != VT_OK && r != st)
        fail("finish lost the sticky failure", d);
    if (r != VT_OK && r != VT_E_CORRUPT && r != VT_E_UNSUPPORTED && r != VT_E_NOMEM &&
        r != VT_E_TRUNCATED)
        fail("finish returned an undocumented status", d);
    if (r != vt_decoder_status(d))
        fail("finish and status disagree", d);
    if (r != VT_OK && (!vt_decoder_errmsg(d) || !vt_decoder_errmsg(d)[0]))
        fail("a failure without a message", d);
    if (r != VT_OK && vt_decoder_feed(d, "x", 1) != r)
        fail("feed after a failure forgot it", d);
    if (c->evaluate)
        query(d, c, 0);

    o->status = r;
    o->levels = vt_decoder_levels_done(d);
    o->sites = vt_decoder_site_count(d);
    o->site = malloc(3 * o->sites * sizeof *o->site + 8);
    if (!o->site)
        abort();
    for (j = 0; j < o->sites; j++) {
        int32_t lx = 0, ly = 0;
        double z = 0;
        vt_decoder_site(d, j, &lx, &ly, NULL, NULL, &z);
        o->site[3 * j] = lx, o->site[3 * j + 1] = ly, o->site[3 * j + 2] = z;
    }
    vt_decoder_destroy(d);
    if (cap.live || cap.blocks)
        fail("the decoder leaked allocator blocks", NULL);
}

#ifdef FUZZ_DECODER_IGNORE_KNOWN
/* crash-huge-value-step: heights k * q overflow when q >= 2^-30 DBL_MAX (the header
 * alone says so: decode just the header chunk) */
static int huge_step(const uint8_t *p, size_t n)
{
    struct cap cap = { 0, CAP_BYTES, 0 };
    struct vt_allocator al = { cap_alloc, cap_free, &cap, cap_realloc };
    struct vt_stream_info in;
    vt_decoder *d;
    size_t len;
    int huge = 0;
    if (n < 20)
        return 0;
    len = 20 + ((size_t)p[12] | (size_t)p[13] << 8 | (size_t)p[14] << 16 | (size_t)p[15] << 24);
    if (len > n || vt_decoder_create(&al, &d) != VT_OK)
        return 0;
    vt_decoder_feed(d, p, len);
    if (vt_decoder_info(d, &in) == VT_OK)
        huge = !(in.quant < 1e299);
    vt_decoder_destroy(d);
    return huge;
}
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct ctl c, ref;
    struct outcome a, b;
    uint8_t *copy = NULL;
    if (size < 2)
        return 0;
    if (data[1] & 0x20) {
        copy = malloc(size);
        if (!copy)
            abort();
        memcpy(copy, data, size);
        fix_crcs(copy + 2, size - 2);
        data = copy;
    }
#ifdef FUZZ_DECODER_IGNORE_KNOWN
    if (huge_step(data + 2, size - 2)) {
        free(copy);
        return 0;
    }
#endif
    memset(&c, 0, sizeof c);
    c.stop_at = (data[1] & 0x80) ? (int)(data[1] & 7) : -1;
    c.max_level = (data[1] & 0x40) ? (int)((data[1] >> 3) & 3) : -1;
    c.evaluate = 1;
    c.extra = size > 18 ? data + size - 16 : data;
    c.nextra = size > 18 ? 16 : size;
    ref = c;
    ref.evaluate = 0;
    run(data + 2, size - 2, data[0], &c, &a);
    /* the reference: the same bytes in one piece */
    run(data + 2, size - 2, 0, &ref, &b);
#ifndef FUZZ_DECODER_IGNORE_KNOWN
    if (a.status != VT_E_NOMEM && b.status != VT_E_NOMEM) {
        if (a.status != b.status)
            fail("the status depends on how the input was split", NULL);
        if (a.levels != b.levels || a.sites != b.sites ||
            memcmp(a.site, b.site, 3 * a.sites * sizeof *a.site))
            fail("the decoded levels depend on how the input was split", NULL);
    }
#endif
    free(a.site);
    free(b.site);
    free(copy);
    return 0;
}
