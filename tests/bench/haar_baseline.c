/*
 * haar_baseline.c - vt-haar: the Haar-wavelet baseline of docs/RESULTS.md.
 *
 * "Terrain Modeling using Voronoi Hierarchies" compares its stream with a Haar wavelet
 * at 1:10 and 1:100 of the 16-bit raw size.  This program is that comparison's other
 * side, written here so that it runs on the same data: a textbook transform coder.
 *
 *   1. Full 2-D Haar pyramid (Mallat 1989): rows then columns of the current low band,
 *      repeated until the low band is 1 x 1.  The orthonormal filters
 *      (a + b)/sqrt 2, (a - b)/sqrt 2 are used, and an odd band length passes its last
 *      sample to the low half unchanged, so every step is an orthogonal map and the
 *      squared error of the coefficients is the squared error of the heights (Parseval):
 *      one quantiser step serves every subband.
 *   2. Uniform scalar quantisation q = round(c / step), reconstruction q * step.
 *   3. Entropy coding, either
 *      - `range` (default): an adaptive binary range coder (the carry-propagating
 *        byte-wise coder of Martin 1979 / Subbotin, 12-bit probabilities with
 *        exponential-decay updates) over a CABAC-like binarisation: significance,
 *        sign, unary magnitude and an Exp-Golomb escape, with contexts from the
 *        decomposition level, the orientation and the two causal neighbours;
 *      - `zstd`: the quantised coefficients as zigzag LEB128 varints, zstd -19
 *        (a general-purpose coder; only when built with libzstd).
 *   The step is chosen by bisection (in log space) as the smallest step whose stream
 *   fits the byte budget (`--bytes N`, or `--ratio R`: N = 2 * samples / R, the
 *   16-bit raw size over R), or given (`--step D`).
 *
 * No-data (NaN) samples are filled before the transform (each row extends its nearest
 * valid sample, rows without any take the nearest such row) and their positions are
 * coded as a validity mask (one adaptive binary symbol per sample, left/up context),
 * so the decoder puts the NaN back; errors are measured over the valid samples only.
 *
 * The stream is decoded again and the errors are those of the decoded float32 grid
 * against the input: E2 = 100 sqrt(mean e^2) / amplitude, Einf = 100 max|e| /
 * amplitude, amplitude = max - min of the valid samples (the convention of voroterra
 * and of ../shared/bench/gridtool).  Times are in-process (transform, quantisation and
 * coding; decoding and the inverse transform), medians of --reps runs, file reading
 * excluded.  One JSON line on stdout:
 *   {"codec":"haar","coder","param","step","bytes","bits_per_sample","rms_pct",
 *    "max_pct","enc_s","dec_s","samples","nan","budget"}
 *
 *   vt-haar GRID.f32 W H (--bytes N | --ratio R | --step D) [--coder range|zstd]
 *           [--reps N] [--recon OUT.f32]
 *
 * Exit status: 0 ok, 1 usage, 2 data or I/O error, 3 the budget is below the smallest
 * stream (every coefficient zero).  Deterministic: the transform uses only + - * and a
 * constant, compiled with -ffp-contract=off, so every machine writes the same bytes.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#ifdef VT_HAAR_ZSTD
#include <zstd.h>
#endif

#define HDR_BYTES 17 /* w u32, h u32, step f64, flags u8 (bit 0: mask, bit 1: zstd) */
#define MAG_UNARY 14 /* magnitudes 1..MAG_UNARY in unary, the rest Exp-Golomb */
#define MAX_CLASS 48 /* (level, orientation) classes: 15 levels x 3 + the low band */

static const double RSQRT2 = 0.70710678118654752440;

/* ---- subbands ------------------------------------------------------------------ */

struct band {
    uint32_t x0, y0, w, h;
    int cls; /* context class: 3 * min(level, 14) + orientation, or MAX_CLASS - 1 (low) */
};

struct layout {
    struct band *b;
    size_t nb;
};

/* The pyramid's subbands in coding order: the final low band, then every step's
 * detail bands from the coarsest step to the finest (HL, LH, HH). */
static int layout_make(uint32_t w, uint32_t h, struct layout *out)
{
    uint32_t ws[64], hs[64];
    int steps = 0;
    size_t nb = 1;
    ws[0] = w, hs[0] = h;
    while (ws[steps] > 1 || hs[steps] > 1) {
        uint32_t cw = ws[steps] > 1 ? (ws[steps] + 1) / 2 : 1;
        uint32_t ch = hs[steps] > 1 ? (hs[steps] + 1) / 2 : 1;
        steps++;
        ws[steps] = cw, hs[steps] = ch;
    }
    out->b = malloc(sizeof *out->b * (3 * (size_t)steps + 1));
    if (!out->b)
        return -1;
    out->b[0] = (struct band){ 0, 0, 1, 1, MAX_CLASS - 1 };
    for (int s = steps - 1; s >= 0; s--) {
        uint32_t cw = ws[s + 1], ch = hs[s + 1];
        int lev = s < 14 ? s : 14;
        if (ws[s] > 1)
            out->b[nb++] = (struct band){ cw, 0, ws[s] - cw, ch, 3 * lev };
        if (hs[s] > 1)
            out->b[nb++] = (struct band){ 0, ch, cw, hs[s] - ch, 3 * lev + 1 };
        if (ws[s] > 1 && hs[s] > 1)
            out->b[nb++] = (struct band){ cw, ch, ws[s] - cw, hs[s] - ch, 3 * lev + 2 };
    }
    out->nb = nb;
    return 0;
}

/* ---- the transform ------------------------------------------------------------- */

static void fwd1(double *x, size_t n, size_t stride, double *tmp)
{
    size_t half = n / 2, lo = (n + 1) / 2;
    for (size_t k = 0; k < half; k++) {
        double a = x[2 * k * stride], b = x[(2 * k + 1) * stride];
        tmp[k] = (a + b) * RSQRT2;
        tmp[lo + k] = (a - b) * RSQRT2;
    }
    if (n & 1)
        tmp[half] = x[(n - 1) * stride];
    for (size_t k = 0; k < n; k++)
        x[k * stride] = tmp[k];
}

static void inv1(double *x, size_t n, size_t stride, double *tmp)
{
    size_t half = n / 2, lo = (n + 1) / 2;
    for (size_t k = 0; k < half; k++) {
        double a = x[k * stride], d = x[(lo + k) * stride];
        tmp[2 * k] = (a + d) * RSQRT2;
        tmp[2 * k + 1] = (a - d) * RSQRT2;
    }
    if (n & 1)
        tmp[n - 1] = x[half * stride];
    for (size_t k = 0; k < n; k++)
        x[k * stride] = tmp[k];
}

static void haar_forward(double *z, uint32_t w, uint32_t h, double *tmp)
{
    uint32_t cw = w, ch = h;
    while (cw > 1 || ch > 1) {
        if (cw > 1)
            for (uint32_t r = 0; r < ch; r++)
                fwd1(z + (size_t)r * w, cw, 1, tmp);
        if (ch > 1)
            for (uint32_t c = 0; c < cw; c++)
                fwd1(z + c, ch, w, tmp);
        cw = cw > 1 ? (cw + 1) / 2 : 1;
        ch = ch > 1 ? (ch + 1) / 2 : 1;
    }
}

static void haar_inverse(double *z, uint32_t w, uint32_t h, double *tmp)
{
    uint32_t ws[64], hs[64];
    int steps = 0;
    ws[0] = w, hs[0] = h;
    while (ws[steps] > 1 || hs[steps] > 1) {
        ws[steps + 1] = ws[steps] > 1 ? (ws[steps] + 1) / 2 : 1;
        hs[steps + 1] = hs[steps] > 1 ? (hs[steps] + 1) / 2 : 1;
        steps++;
    }
    for (int s = steps - 1; s >= 0; s--) {
        if (hs[s] > 1)
            for (uint32_t c = 0; c < ws[s]; c++)
                inv1(z + c, hs[s], w, tmp);
        if (ws[s] > 1)
            for (uint32_t r = 0; r < hs[s]; r++)
                inv1(z + (size_t)r * w, ws[s], 1, tmp);
    }
}

/* ---- adaptive binary range coder ---------------------------------------------- */

#define PROB_BITS 12
#define PROB_INIT (1u << (PROB_BITS - 1))
#define ADAPT 5
#define TOP (1u << 24)

struct renc {
    uint8_t *buf;
    size_t len, cap;
    uint64_t low;
    uint32_t range;
    uint8_t cache;
    size_t pending; /* bytes waiting for a possible carry: the cache and 0xff's */
    int oom;
};

static void put_byte(struct renc *e, uint8_t v)
{
    if (e->len == e->cap) {
        size_t cap = e->cap ? 2 * e->cap : 4096;
        uint8_t *nb = realloc(e->buf, cap);
        if (!nb) {
            e->oom = 1;
            return;
        }
        e->buf = nb, e->cap = cap;
    }
    e->buf[e->len++] = v;
}

/* Emit the top byte of low; a carry out of bit 32 goes into the cached bytes. */
static void shift_low(struct renc *e)
{
    if (e->low < 0xff000000u || e->low >= (1ull << 32)) {
        uint8_t carry = (uint8_t)(e->low >> 32);
        if (e->pending) {
            put_byte(e, (uint8_t)(e->cache + carry));
            for (; e->pending > 1; e->pending--)
                put_byte(e, (uint8_t)(0xff + carry));
            e->pending = 0;
        }
        e->cache = (uint8_t)(e->low >> 24);
    }
    e->pending++;
    e->low = (e->low & 0x00ffffffu) << 8;
}

static void renc_init(struct renc *e)
{
    memset(e, 0, sizeof *e);
    e->range = 0xffffffffu;
    e->pending = 1; /* a leading zero byte, which takes no carry and is dropped */
}

static void enc_bit(struct renc *e, uint16_t *p, int bit)
{
    uint32_t bound = (e->range >> PROB_BITS) * *p;
    if (!bit) {
        e->range = bound;
        *p += ((1u << PROB_BITS) - *p) >> ADAPT;
    } else {
        e->low += bound;
        e->range -= bound;
        *p -= *p >> ADAPT;
    }
    while (e->range < TOP) {
        e->range <<= 8;
        shift_low(e);
    }
}

static void enc_direct(struct renc *e, int bit)
{
    uint16_t p = PROB_INIT;
    enc_bit(e, &p, bit);
}

static void renc_finish(struct renc *e)
{
    for (int i = 0; i < 5; i++)
        shift_low(e);
}

struct rdec {
    const uint8_t *p, *end;
    uint32_t range, code;
};

static uint8_t next_byte(struct rdec *d)
{
    return d->p < d->end ? *d->p++ : 0;
}

static void rdec_init(struct rdec *d, const uint8_t *p, size_t n)
{
    d->p = p, d->end = p + n;
    d->range = 0xffffffffu, d->code = 0;
    for (int i = 0; i < 4; i++) /* the encoder's leading zero byte is not stored */
        d->code = (d->code << 8) | next_byte(d);
}

static int dec_bit(struct rdec *d, uint16_t *p)
{
    uint32_t bound = (d->range >> PROB_BITS) * *p;
    int bit;
    if (d->code < bound) {
        d->range = bound;
        *p += ((1u << PROB_BITS) - *p) >> ADAPT;
        bit = 0;
    } else {
        d->code -= bound;
        d->range -= bound;
        *p -= *p >> ADAPT;
        bit = 1;
    }
    while (d->range < TOP) {
        d->range <<= 8;
        d->code = (d->code << 8) | next_byte(d);
    }
    return bit;
}

static int dec_direct(struct rdec *d)
{
    uint16_t p = PROB_INIT;
    return dec_bit(d, &p);
}

/* ---- the coefficient model ---------------------------------------------------- */

struct model {
    uint16_t sig[MAX_CLASS][3];
    uint16_t sign[MAX_CLASS];
    uint16_t mag[MAX_CLASS][3][MAG_UNARY];
    uint16_t egexp[40];
    uint16_t mask[4];
};

static void model_init(struct model *m)
{
    uint16_t *p = (uint16_t *)m;
    for (size_t i = 0; i < sizeof *m / sizeof *p; i++)
        p[i] = PROB_INIT;
}

/* Neighbourhood class of a coefficient: how large its causal neighbours in the same
 * band (left and up) were. */
static int nctx(const int64_t *q, size_t w, const struct band *b, uint32_t x, uint32_t y)
{
    int64_t a = 0;
    if (x > b->x0)
        a += llabs(q[(size_t)y * w + x - 1]);
    if (y > b->y0)
        a += llabs(q[(size_t)(y - 1) * w + x]);
    return a == 0 ? 0 : a <= 2 ? 1 : 2;
}

static void enc_coef(struct renc *e, struct model *m, int cls, int nc, int64_t v)
{
    uint64_t mag = (uint64_t)llabs(v);
    enc_bit(e, &m->sig[cls][nc], v != 0);
    if (!v)
        return;
    enc_bit(e, &m->sign[cls], v < 0);
    uint64_t r = mag - 1;
    for (int i = 0; i < MAG_UNARY; i++) {
        enc_bit(e, &m->mag[cls][nc][i], r > (uint64_t)i);
        if (r <= (uint64_t)i)
            return;
    }
    r -= MAG_UNARY; /* Exp-Golomb order 0: r + 1 = 1 xxx (nbits ones, a zero, mantissa) */
    int nbits = 0;
    while ((r + 1) >> (nbits + 1))
        nbits++;
    for (int i = 0; i < nbits; i++)
        enc_bit(e, &m->egexp[i < 39 ? i : 39], 1);
    enc_bit(e, &m->egexp[nbits < 39 ? nbits : 39], 0);
    for (int i = nbits - 1; i >= 0; i--)
        enc_direct(e, (int)(((r + 1) >> i) & 1));
}

static int64_t dec_coef(struct rdec *d, struct model *m, int cls, int nc)
{
    if (!dec_bit(d, &m->sig[cls][nc]))
        return 0;
    int neg = dec_bit(d, &m->sign[cls]);
    uint64_t r = 0;
    int i;
    for (i = 0; i < MAG_UNARY; i++) {
        if (!dec_bit(d, &m->mag[cls][nc][i]))
            break;
        r++;
    }
    if (i == MAG_UNARY) {
        int nbits = 0;
        while (nbits < 62 && dec_bit(d, &m->egexp[nbits < 39 ? nbits : 39]))
            nbits++;
        uint64_t v = 1;
        for (int k = 0; k < nbits; k++)
            v = (v << 1) | (uint64_t)dec_direct(d);
        r += v - 1;
    }
    int64_t mag = (int64_t)(r + 1);
    return neg ? -mag : mag;
}

/* ---- the codec ------------------------------------------------------------------ */

struct grid {
    uint32_t w, h;
    size_t n, nvalid;
    const float *z;
    uint8_t *valid; /* [n] 1 = a height, 0 = no data */
    double amp;
    double *coef; /* [n] the forward transform of the filled grid */
    int coder;    /* 0 range, 1 zstd */
};

static void put_le(uint8_t *p, uint64_t v, int nbytes)
{
    for (int i = 0; i < nbytes; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}

static uint64_t get_le(const uint8_t *p, int nbytes)
{
    uint64_t v = 0;
    for (int i = nbytes - 1; i >= 0; i--)
        v = (v << 8) | p[i];
    return v;
}

static int64_t quantise(double c, double step)
{
    return (int64_t)floor(c / step + 0.5);
}

#ifdef VT_HAAR_ZSTD
static void put_varint(uint8_t **p, uint64_t v)
{
    while (v >= 0x80) {
        *(*p)++ = (uint8_t)(v | 0x80);
        v >>= 7;
    }
    *(*p)++ = (uint8_t)v;
}

static uint64_t get_varint(const uint8_t **p, const uint8_t *end)
{
    uint64_t v = 0;
    for (int s = 0; *p < end && s < 64; s += 7) {
        uint8_t b = *(*p)++;
        v |= (uint64_t)(b & 0x7f) << s;
        if (!(b & 0x80))
            break;
    }
    return v;
}
#endif

/* Quantise with STEP and code: returns the stream (malloc'd) and its length, or NULL. */
static uint8_t *encode(const struct grid *g, const struct layout *lay, double step, int64_t *q,
                       size_t *len)
{
    uint8_t hdr[HDR_BYTES];
    int mask = g->nvalid < g->n;
    uint64_t bits;
    memcpy(&bits, &step, 8);
    put_le(hdr, g->w, 4);
    put_le(hdr + 4, g->h, 4);
    put_le(hdr + 8, bits, 8);
    hdr[16] = (uint8_t)(mask | (g->coder << 1));
    for (size_t i = 0; i < g->n; i++)
        q[i] = quantise(g->coef[i], step);
    if (g->coder == 0) {
        struct renc e;
        struct model *m = malloc(sizeof *m);
        if (!m)
            return NULL;
        model_init(m);
        renc_init(&e);
        for (size_t i = 0; i < HDR_BYTES; i++)
            put_byte(&e, hdr[i]);
        size_t base = e.len;
        if (mask)
            for (uint32_t y = 0; y < g->h; y++)
                for (uint32_t x = 0; x < g->w; x++) {
                    size_t i = (size_t)y * g->w + x;
                    int c = (x ? g->valid[i - 1] : 1) + 2 * (y ? g->valid[i - g->w] : 1);
                    enc_bit(&e, &m->mask[c], g->valid[i]);
                }
        for (size_t k = 0; k < lay->nb; k++) {
            const struct band *b = &lay->b[k];
            for (uint32_t y = b->y0; y < b->y0 + b->h; y++)
                for (uint32_t x = b->x0; x < b->x0 + b->w; x++)
                    enc_coef(&e, m, b->cls, nctx(q, g->w, b, x, y), q[(size_t)y * g->w + x]);
        }
        renc_finish(&e);
        free(m);
        if (e.oom) {
            free(e.buf);
            return NULL;
        }
        /* The first byte the coder emits is the leading zero: drop it. */
        memmove(e.buf + base, e.buf + base + 1, e.len - base - 1);
        *len = e.len - 1;
        return e.buf;
    }
#ifdef VT_HAAR_ZSTD
    size_t raw_cap = (g->n + 7) / 8 + 10 * g->n;
    uint8_t *raw = malloc(raw_cap), *p = raw;
    if (!raw)
        return NULL;
    if (mask) {
        memset(p, 0, (g->n + 7) / 8);
        for (size_t i = 0; i < g->n; i++)
            p[i / 8] |= (uint8_t)(g->valid[i] << (i % 8));
        p += (g->n + 7) / 8;
    }
    for (size_t k = 0; k < lay->nb; k++) {
        const struct band *b = &lay->b[k];
        for (uint32_t y = b->y0; y < b->y0 + b->h; y++)
            for (uint32_t x = b->x0; x < b->x0 + b->w; x++) {
                int64_t v = q[(size_t)y * g->w + x];
                put_varint(&p, v < 0 ? ((uint64_t)(-(v + 1)) << 1) | 1 : (uint64_t)v << 1);
            }
    }
    size_t cap = HDR_BYTES + ZSTD_compressBound((size_t)(p - raw));
    uint8_t *out = malloc(cap);
    if (!out) {
        free(raw);
        return NULL;
    }
    memcpy(out, hdr, HDR_BYTES);
    size_t zn = ZSTD_compress(out + HDR_BYTES, cap - HDR_BYTES, raw, (size_t)(p - raw), 19);
    free(raw);
    if (ZSTD_isError(zn)) {
        free(out);
        return NULL;
    }
    *len = HDR_BYTES + zn;
    return out;
#else
    return NULL;
#endif
}

/* Decode a stream of encode() into OUT[w*h] (float32, NaN = no data); returns 0 or -1. */
static int decode(const uint8_t *s, size_t len, const struct layout *lay, float *out, double *work,
                  int64_t *q, uint8_t *valid, double *tmp)
{
    if (len < HDR_BYTES)
        return -1;
    uint32_t w = (uint32_t)get_le(s, 4), h = (uint32_t)get_le(s + 4, 4);
    uint64_t bits = get_le(s + 8, 8);
    double step;
    int mask = s[16] & 1, coder = (s[16] >> 1) & 1;
    size_t n = (size_t)w * h;
    memcpy(&step, &bits, 8);
    if (coder == 0) {
        struct rdec d;
        struct model *m = malloc(sizeof *m);
        if (!m)
            return -1;
        model_init(m);
        rdec_init(&d, s + HDR_BYTES, len - HDR_BYTES);
        for (uint32_t y = 0; y < h; y++)
            for (uint32_t x = 0; x < w; x++) {
                size_t i = (size_t)y * w + x;
                if (!mask) {
                    valid[i] = 1;
                    continue;
                }
                int c = (x ? valid[i - 1] : 1) + 2 * (y ? valid[i - w] : 1);
                valid[i] = (uint8_t)dec_bit(&d, &m->mask[c]);
            }
        for (size_t k = 0; k < lay->nb; k++) {
            const struct band *b = &lay->b[k];
            for (uint32_t y = b->y0; y < b->y0 + b->h; y++)
                for (uint32_t x = b->x0; x < b->x0 + b->w; x++)
                    q[(size_t)y * w + x] = dec_coef(&d, m, b->cls, nctx(q, w, b, x, y));
        }
        free(m);
    } else {
#ifdef VT_HAAR_ZSTD
        unsigned long long rn = ZSTD_getFrameContentSize(s + HDR_BYTES, len - HDR_BYTES);
        if (rn == ZSTD_CONTENTSIZE_ERROR || rn == ZSTD_CONTENTSIZE_UNKNOWN)
            return -1;
        uint8_t *raw = malloc(rn ? rn : 1);
        if (!raw)
            return -1;
        if (ZSTD_decompress(raw, rn, s + HDR_BYTES, len - HDR_BYTES) != rn) {
            free(raw);
            return -1;
        }
        const uint8_t *p = raw, *end = raw + rn;
        for (size_t i = 0; i < n; i++)
            valid[i] = mask ? (uint8_t)((p[i / 8] >> (i % 8)) & 1) : 1;
        if (mask)
            p += (n + 7) / 8;
        for (size_t k = 0; k < lay->nb; k++) {
            const struct band *b = &lay->b[k];
            for (uint32_t y = b->y0; y < b->y0 + b->h; y++)
                for (uint32_t x = b->x0; x < b->x0 + b->w; x++) {
                    uint64_t u = get_varint(&p, end);
                    q[(size_t)y * w + x] = (u & 1) ? -(int64_t)(u >> 1) - 1 : (int64_t)(u >> 1);
                }
        }
        free(raw);
#else
        return -1;
#endif
    }
    for (size_t i = 0; i < n; i++)
        work[i] = (double)q[i] * step;
    haar_inverse(work, w, h, tmp);
    for (size_t i = 0; i < n; i++)
        out[i] = valid[i] ? (float)work[i] : NAN;
    return 0;
}

/* Fill no-data before the transform: each row extends its nearest valid sample (the
 * left one on a tie); a row without any copies the nearest row that has one. */
static void fill_nodata(const struct grid *g, double *z)
{
    uint32_t w = g->w, h = g->h;
    uint8_t *rowok = calloc(h, 1);
    if (!rowok)
        return;
    for (uint32_t r = 0; r < h; r++) {
        const uint8_t *v = g->valid + (size_t)r * w;
        double *row = z + (size_t)r * w;
        long last = -1;
        for (uint32_t c = 0; c < w; c++) {
            if (!v[c])
                continue;
            if (last < 0)
                for (uint32_t k = 0; k < c; k++)
                    row[k] = row[c];
            else
                for (uint32_t k = (uint32_t)last + 1; k < c; k++)
                    row[k] = (k - (uint32_t)last <= c - k) ? row[last] : row[c];
            last = (long)c;
        }
        if (last >= 0) {
            for (uint32_t k = (uint32_t)last + 1; k < w; k++)
                row[k] = row[last];
            rowok[r] = 1;
        }
    }
    for (uint32_t r = 0; r < h; r++) {
        if (rowok[r])
            continue;
        long best = -1;
        for (uint32_t d = 1; d < h && best < 0; d++) {
            if (r >= d && rowok[r - d])
                best = (long)(r - d);
            else if (r + d < h && rowok[r + d])
                best = (long)(r + d);
        }
        if (best >= 0)
            memcpy(z + (size_t)r * w, z + (size_t)best * w, sizeof *z * w);
        else
            for (uint32_t c = 0; c < w; c++)
                z[(size_t)r * w + c] = 0;
    }
    free(rowok);
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static int usage(void)
{
    fprintf(stderr, "usage: vt-haar GRID.f32 W H (--bytes N | --ratio R | --step D)\n"
                    "               [--coder range|zstd] [--reps N] [--recon OUT.f32]\n");
    return 1;
}

int main(int argc, char **argv)
{
    const char *path, *recon = NULL;
    double step = 0, ratio = 0;
    long long budget = 0;
    int reps = 3, coder = 0, status = 2;
    if (argc < 4)
        return usage();
    path = argv[1];
    char *end;
    unsigned long w = strtoul(argv[2], &end, 10);
    if (*end || w < 1 || w > 1u << 20)
        return usage();
    unsigned long h = strtoul(argv[3], &end, 10);
    if (*end || h < 1 || h > 1u << 20)
        return usage();
    for (int i = 4; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!v)
            return usage();
        i++;
        if (!strcmp(a, "--bytes"))
            budget = strtoll(v, &end, 10);
        else if (!strcmp(a, "--ratio"))
            ratio = strtod(v, &end);
        else if (!strcmp(a, "--step"))
            step = strtod(v, &end);
        else if (!strcmp(a, "--reps"))
            reps = (int)strtol(v, &end, 10);
        else if (!strcmp(a, "--recon"))
            recon = v, end = (char *)"";
        else if (!strcmp(a, "--coder")) {
            end = (char *)"";
            if (!strcmp(v, "range"))
                coder = 0;
            else if (!strcmp(v, "zstd"))
                coder = 1;
            else
                return usage();
        } else
            return usage();
        if (*end)
            return usage();
    }
    if ((budget > 0) + (ratio > 0) + (step > 0) != 1 || reps < 1 || reps > 99)
        return usage();
#ifndef VT_HAAR_ZSTD
    if (coder == 1) {
        fprintf(stderr, "vt-haar: built without libzstd: --coder zstd is not available\n");
        return 1;
    }
#endif

    struct grid g = { (uint32_t)w, (uint32_t)h, (size_t)w * h, 0, NULL, NULL, 0, NULL, coder };
    struct layout lay = { NULL, 0 };
    float *z = malloc(sizeof *z * g.n), *out = malloc(sizeof *out * g.n);
    double *tmp = malloc(sizeof *tmp * (w > h ? w : h));
    double *work = malloc(sizeof *work * g.n);
    int64_t *q = malloc(sizeof *q * g.n);
    uint8_t *dvalid = malloc(g.n), *stream = NULL;
    g.valid = malloc(g.n);
    g.coef = malloc(sizeof *g.coef * g.n);
    if (!z || !out || !tmp || !work || !q || !dvalid || !g.valid || !g.coef ||
        layout_make(g.w, g.h, &lay)) {
        fprintf(stderr, "vt-haar: out of memory\n");
        goto out_free;
    }
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "vt-haar: cannot open %s\n", path);
        goto out_free;
    }
    uint8_t *raw = (uint8_t *)z; /* little-endian float32, converted in place */
    size_t got = fread(raw, 4, g.n, f);
    int extra = fgetc(f);
    fclose(f);
    if (got != g.n || extra != EOF) {
        fprintf(stderr, "vt-haar: %s is not %lu x %lu float32 samples\n", path, w, h);
        goto out_free;
    }
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < g.n; i++) {
        uint32_t u = (uint32_t)get_le(raw + 4 * i, 4);
        memcpy(&z[i], &u, 4);
        g.valid[i] = !isnan(z[i]);
        if (g.valid[i] && !isfinite(z[i])) {
            fprintf(stderr, "vt-haar: %s: sample %zu is infinite\n", path, i);
            goto out_free;
        }
        if (g.valid[i]) {
            g.nvalid++;
            lo = z[i] < lo ? z[i] : lo;
            hi = z[i] > hi ? z[i] : hi;
        }
        g.coef[i] = g.valid[i] ? z[i] : 0;
    }
    if (!g.nvalid) {
        fprintf(stderr, "vt-haar: %s has no valid sample\n", path);
        goto out_free;
    }
    g.z = z;
    g.amp = hi - lo;
    fill_nodata(&g, g.coef);
    haar_forward(g.coef, g.w, g.h, tmp);

    size_t len = 0;
    if (ratio > 0)
        budget = (long long)floor(2.0 * (double)g.n / ratio);
    if (budget > 0) {
        /* Bytes fall as the step grows: find the smallest step that fits. */
        double scale = g.amp > 0 ? g.amp : 1;
        double zmax = fmax(fmax(fabs(lo), fabs(hi)), scale);
        /* |c| <= ||z||_2 <= zmax sqrt(n): at shi every coefficient quantises to zero. */
        double slo = scale * 1e-7, shi = 4 * zmax * sqrt((double)g.n) + 1;
        stream = encode(&g, &lay, shi, q, &len);
        if (!stream)
            goto out_nomem;
        free(stream);
        stream = NULL;
        if ((long long)len > budget) {
            printf("{\"codec\":\"haar\",\"error\":\"budget %lld below the smallest stream "
                   "(%zu bytes)\",\"min_bytes\":%zu}\n",
                   budget, len, len);
            status = 3;
            goto out_free;
        }
        stream = encode(&g, &lay, slo, q, &len);
        if (!stream)
            goto out_nomem;
        free(stream);
        stream = NULL;
        if ((long long)len <= budget)
            shi = slo;
        while (shi / slo > 1 + 1e-9) {
            double mid = sqrt(slo * shi);
            stream = encode(&g, &lay, mid, q, &len);
            if (!stream)
                goto out_nomem;
            free(stream);
            stream = NULL;
            if ((long long)len <= budget)
                shi = mid;
            else
                slo = mid;
        }
        step = shi;
    }

    double *te = malloc(sizeof *te * (size_t)reps), *td = malloc(sizeof *td * (size_t)reps);
    if (!te || !td) {
        free(te);
        free(td);
        goto out_nomem;
    }
    for (int r = 0; r < reps; r++) {
        double t0 = now_s();
        for (size_t i = 0; i < g.n; i++)
            work[i] = g.valid[i] ? z[i] : 0;
        fill_nodata(&g, work);
        haar_forward(work, g.w, g.h, tmp);
        double *keep = g.coef;
        g.coef = work;
        free(stream);
        stream = encode(&g, &lay, step, q, &len);
        g.coef = keep;
        te[r] = now_s() - t0;
        if (!stream)
            break;
        t0 = now_s();
        if (decode(stream, len, &lay, out, work, q, dvalid, tmp)) {
            fprintf(stderr, "vt-haar: the stream does not decode\n");
            free(te);
            free(td);
            goto out_free;
        }
        td[r] = now_s() - t0;
    }
    if (!stream) {
        free(te);
        free(td);
        goto out_nomem;
    }
    double enc_s = median(te, reps), dec_s = median(td, reps);
    free(te);
    free(td);

    double se = 0, emax = 0;
    for (size_t i = 0; i < g.n; i++) {
        if (dvalid[i] != g.valid[i]) {
            fprintf(stderr, "vt-haar: decoded no-data mask differs at sample %zu\n", i);
            goto out_free;
        }
        if (!g.valid[i])
            continue;
        double e = (double)out[i] - (double)z[i];
        se += e * e;
        emax = fabs(e) > emax ? fabs(e) : emax;
    }
    double amp = g.amp > 0 ? g.amp : 1;
    if (recon) {
        FILE *o = fopen(recon, "wb");
        int ok = o != NULL;
        for (size_t i = 0; ok && i < g.n; i++) {
            uint32_t u;
            uint8_t b[4];
            memcpy(&u, &out[i], 4);
            put_le(b, u, 4);
            ok = fwrite(b, 1, 4, o) == 4;
        }
        if (o && fclose(o))
            ok = 0;
        if (!ok) {
            fprintf(stderr, "vt-haar: cannot write %s\n", recon);
            goto out_free;
        }
    }
    printf("{\"codec\":\"haar\",\"coder\":\"%s\",\"param\":\"step %.6g\",\"step\":%.17g,"
           "\"bytes\":%zu,\"bits_per_sample\":%.6f,\"rms_pct\":%.6f,\"max_pct\":%.6f,"
           "\"enc_s\":%.6f,\"dec_s\":%.6f,\"samples\":%zu,\"nan\":%zu,\"budget\":%lld}\n",
           coder ? "zstd" : "range", step, step, len, 8.0 * (double)len / (double)g.n,
           100 * sqrt(se / (double)g.nvalid) / amp, 100 * emax / amp, enc_s, dec_s, g.nvalid,
           g.n - g.nvalid, budget);
    status = 0;
    goto out_free;
out_nomem:
    fprintf(stderr, "vt-haar: out of memory\n");
out_free:
    free(stream);
    free(lay.b);
    free(z);
    free(out);
    free(tmp);
    free(work);
    free(q);
    free(dvalid);
    free(g.valid);
    free(g.coef);
    return status;
}
