/*
 * rangecoder.h - adaptive binary range coder (internal to the stream module).
 *
 * Range coding (G. N. N. Martin 1979) of binary decisions, each with an adaptive
 * probability: a 12-bit estimate of P(bit = 0) that moves 1/32 of the way towards
 * each coded bit - the structure of the LZMA coder.  Everything the stream codes is
 * a sequence of such decisions (positions, residuals), so one small, exact, integer-
 * only coder serves all: the output is identical on every machine.
 *
 * Integers: vt__rc_put_uint codes n >= 0 as its bit length k = bitlen(n + 1) in unary
 * with one adaptive context per length, then the k - 1 bits below the leading one,
 * the top RC_MODEL_BITS of them with adaptive contexts (per length) and the rest as
 * raw bits.  vt__rc_put_sint maps signed values by zigzag first.
 */
#ifndef VT_STREAM_RANGECODER_H
#define VT_STREAM_RANGECODER_H

#include <stddef.h>
#include <stdint.h>

#include "common/alloc.h"

#define VT__RC_PROB_BITS 12
#define VT__RC_PROB_INIT (1u << (VT__RC_PROB_BITS - 1))
#define VT__RC_UINT_LEN 34  /* bit lengths 1..33 of n + 1 for n < 2^32 */
#define VT__RC_MODEL_BITS 3 /* modelled mantissa bits per length */

typedef uint16_t vt__prob;

/* Adaptive model of an unsigned integer: unary length contexts, mantissa contexts. */
struct vt__rc_uint_model {
    vt__prob len[VT__RC_UINT_LEN];
    vt__prob mant[VT__RC_UINT_LEN][1 << VT__RC_MODEL_BITS];
};

void vt__rc_uint_model_init(struct vt__rc_uint_model *m);

struct vt__rc_enc {
    const struct vt_allocator *al;
    uint8_t *buf;
    size_t len, cap;
    uint64_t low;
    uint32_t range;
    uint8_t cache;
    uint64_t pending; /* bytes waiting for a carry: cache then (pending - 1) x 0xFF */
    int failed;       /* an allocation failed: the output is unusable */
};

void vt__rc_enc_init(struct vt__rc_enc *e, const struct vt_allocator *al);
void vt__rc_put_bit(struct vt__rc_enc *e, vt__prob *p, int bit);
void vt__rc_put_raw(struct vt__rc_enc *e, uint32_t value, int nbits); /* p = 1/2 each */
/* A bit with a fixed probability p0 = P(bit = 0) in [1, 2^12 - 1] / 2^12 (no adaptation):
 * for decisions whose odds the coder can compute, e.g. from cell counts. */
void vt__rc_put_fixed(struct vt__rc_enc *e, uint32_t p0, int bit);
/* Information written so far, in bits (8 per output byte plus what the range still
 * holds, up to a constant): differences measure what a stretch of decisions cost. */
double vt__rc_enc_bits(const struct vt__rc_enc *e);
void vt__rc_put_uint(struct vt__rc_enc *e, struct vt__rc_uint_model *m, uint32_t n);
void vt__rc_put_sint(struct vt__rc_enc *e, struct vt__rc_uint_model *m, int32_t v);
/* Flush; returns VT_OK or VT_E_NOMEM.  The bytes stay in e->buf[0..e->len) and belong
 * to the caller (free with vt__free(al, buf)). */
int vt__rc_enc_finish(struct vt__rc_enc *e);

struct vt__rc_dec {
    const uint8_t *src;
    size_t len, pos;
    uint32_t range, code;
    int overrun; /* the coder read past the end: the input is truncated or corrupt */
};

void vt__rc_dec_init(struct vt__rc_dec *d, const uint8_t *src, size_t len);
int vt__rc_get_bit(struct vt__rc_dec *d, vt__prob *p);
uint32_t vt__rc_get_raw(struct vt__rc_dec *d, int nbits);
int vt__rc_get_fixed(struct vt__rc_dec *d, uint32_t p0);
/* Decoded values are bounded by construction; on corrupt input they are arbitrary
 * but never out of range (lengths beyond 33 set overrun). */
uint32_t vt__rc_get_uint(struct vt__rc_dec *d, struct vt__rc_uint_model *m);
int32_t vt__rc_get_sint(struct vt__rc_dec *d, struct vt__rc_uint_model *m);

#endif
