/* rangecoder.c - adaptive binary range coder (see rangecoder.h). */
#include "stream/rangecoder.h"

#include <math.h>
#include <string.h>

#define TOP (1u << 24)
#define ADAPT 5

void vt__rc_uint_model_init(struct vt__rc_uint_model *m)
{
    size_t i, j;
    for (i = 0; i < VT__RC_UINT_LEN; i++) {
        m->len[i] = VT__RC_PROB_INIT;
        for (j = 0; j < (1u << VT__RC_MODEL_BITS); j++)
            m->mant[i][j] = VT__RC_PROB_INIT;
    }
}

void vt__rc_enc_init(struct vt__rc_enc *e, const struct vt_allocator *al)
{
    memset(e, 0, sizeof *e);
    e->al = al;
    e->range = UINT32_MAX;
    e->pending = 1; /* the first "cache" byte is a placeholder 0 */
}

static void out_byte(struct vt__rc_enc *e, uint8_t b)
{
    if (e->failed)
        return;
    if (e->len == e->cap && vt__grow(e->al, (void **)&e->buf, &e->cap, e->len + 1, 1) != VT_OK) {
        e->failed = 1;
        return;
    }
    e->buf[e->len++] = b;
}

/* Emit the top byte of low, resolving a pending carry (low is 33 bits wide). */
static void shift_low(struct vt__rc_enc *e)
{
    if ((uint32_t)e->low < 0xFF000000u || (e->low >> 32) != 0) {
        uint8_t carry = (uint8_t)(e->low >> 32);
        uint8_t c = e->cache;
        do {
            out_byte(e, (uint8_t)(c + carry));
            c = 0xFF;
        } while (--e->pending != 0);
        e->cache = (uint8_t)(e->low >> 24);
    }
    e->pending++;
    e->low = (e->low & 0x00FFFFFFu) << 8;
}

void vt__rc_put_bit(struct vt__rc_enc *e, vt__prob *p, int bit)
{
    uint32_t bound = (e->range >> VT__RC_PROB_BITS) * *p;
    if (!bit) {
        e->range = bound;
        *p = (vt__prob)(*p + (((1u << VT__RC_PROB_BITS) - *p) >> ADAPT));
    } else {
        e->low += bound;
        e->range -= bound;
        *p = (vt__prob)(*p - (*p >> ADAPT));
    }
    while (e->range < TOP) {
        e->range <<= 8;
        shift_low(e);
    }
}

void vt__rc_put_raw(struct vt__rc_enc *e, uint32_t value, int nbits)
{
    while (nbits-- > 0) {
        e->range >>= 1;
        if ((value >> nbits) & 1)
            e->low += e->range;
        while (e->range < TOP) {
            e->range <<= 8;
            shift_low(e);
        }
    }
}

void vt__rc_put_fixed(struct vt__rc_enc *e, uint32_t p0, int bit)
{
    uint32_t bound = (e->range >> VT__RC_PROB_BITS) * p0;
    if (!bit) {
        e->range = bound;
    } else {
        e->low += bound;
        e->range -= bound;
    }
    while (e->range < TOP) {
        e->range <<= 8;
        shift_low(e);
    }
}

double vt__rc_enc_bits(const struct vt__rc_enc *e)
{
    return 8.0 * (double)(e->len + e->pending) + 32.0 - log2((double)e->range);
}

void vt__rc_put_uint(struct vt__rc_enc *e, struct vt__rc_uint_model *m, uint32_t n)
{
    uint64_t v = (uint64_t)n + 1;
    int k = 0, i, nm;
    while ((v >> k) > 1)
        k++; /* v has k + 1 bits */
    for (i = 0; i < k; i++)
        vt__rc_put_bit(e, &m->len[i], 1);
    vt__rc_put_bit(e, &m->len[k], 0);
    /* k bits below the leading one: the top ones modelled, in a binary tree */
    nm = k < VT__RC_MODEL_BITS ? k : VT__RC_MODEL_BITS;
    {
        unsigned node = 1;
        for (i = 0; i < nm; i++) {
            int bit = (int)((v >> (k - 1 - i)) & 1);
            vt__rc_put_bit(e, &m->mant[k][node & ((1u << VT__RC_MODEL_BITS) - 1)], bit);
            node = 2 * node + (unsigned)bit;
        }
    }
    if (k > nm)
        vt__rc_put_raw(e, (uint32_t)(v & ((1ull << (k - nm)) - 1)), k - nm);
}

void vt__rc_put_sint(struct vt__rc_enc *e, struct vt__rc_uint_model *m, int32_t v)
{
    uint32_t z = v >= 0 ? 2u * (uint32_t)v : 2u * (uint32_t)(-(v + 1)) + 1u;
    vt__rc_put_uint(e, m, z);
}

int vt__rc_enc_finish(struct vt__rc_enc *e)
{
    int i;
    for (i = 0; i < 5; i++)
        shift_low(e);
    return e->failed ? VT_E_NOMEM : VT_OK;
}

/* ---- decoder ------------------------------------------------------------------- */

static uint8_t in_byte(struct vt__rc_dec *d)
{
    if (d->pos < d->len)
        return d->src[d->pos++];
    d->overrun = 1;
    return 0;
}

void vt__rc_dec_init(struct vt__rc_dec *d, const uint8_t *src, size_t len)
{
    int i;
    d->src = src, d->len = len, d->pos = 0, d->overrun = 0;
    d->range = UINT32_MAX;
    d->code = 0;
    for (i = 0; i < 5; i++)
        d->code = (d->code << 8) | in_byte(d);
}

int vt__rc_get_bit(struct vt__rc_dec *d, vt__prob *p)
{
    uint32_t bound = (d->range >> VT__RC_PROB_BITS) * *p;
    int bit;
    if (d->code < bound) {
        d->range = bound;
        *p = (vt__prob)(*p + (((1u << VT__RC_PROB_BITS) - *p) >> ADAPT));
        bit = 0;
    } else {
        d->code -= bound;
        d->range -= bound;
        *p = (vt__prob)(*p - (*p >> ADAPT));
        bit = 1;
    }
    while (d->range < TOP) {
        d->range <<= 8;
        d->code = (d->code << 8) | in_byte(d);
    }
    return bit;
}

uint32_t vt__rc_get_raw(struct vt__rc_dec *d, int nbits)
{
    uint32_t v = 0;
    while (nbits-- > 0) {
        uint32_t bit;
        d->range >>= 1;
        bit = d->code >= d->range;
        if (bit)
            d->code -= d->range;
        v = (v << 1) | bit;
        while (d->range < TOP) {
            d->range <<= 8;
            d->code = (d->code << 8) | in_byte(d);
        }
    }
    return v;
}

int vt__rc_get_fixed(struct vt__rc_dec *d, uint32_t p0)
{
    uint32_t bound = (d->range >> VT__RC_PROB_BITS) * p0;
    int bit;
    if (d->code < bound) {
        d->range = bound;
        bit = 0;
    } else {
        d->code -= bound;
        d->range -= bound;
        bit = 1;
    }
    while (d->range < TOP) {
        d->range <<= 8;
        d->code = (d->code << 8) | in_byte(d);
    }
    return bit;
}

uint32_t vt__rc_get_uint(struct vt__rc_dec *d, struct vt__rc_uint_model *m)
{
    int k = 0, i, nm;
    uint64_t v = 1;
    while (k < VT__RC_UINT_LEN - 1 && vt__rc_get_bit(d, &m->len[k]))
        k++;
    if (k >= 33) { /* n + 1 < 2^33: a longer code only comes from corrupt input */
        d->overrun = 1;
        return 0;
    }
    nm = k < VT__RC_MODEL_BITS ? k : VT__RC_MODEL_BITS;
    {
        unsigned node = 1;
        for (i = 0; i < nm; i++) {
            int bit = vt__rc_get_bit(d, &m->mant[k][node & ((1u << VT__RC_MODEL_BITS) - 1)]);
            node = 2 * node + (unsigned)bit;
            v = 2 * v + (uint64_t)bit;
        }
    }
    if (k > nm)
        v = (v << (k - nm)) | vt__rc_get_raw(d, k - nm);
    if (v - 1 > UINT32_MAX) {
        d->overrun = 1;
        return 0;
    }
    return (uint32_t)(v - 1);
}

int32_t vt__rc_get_sint(struct vt__rc_dec *d, struct vt__rc_uint_model *m)
{
    uint32_t z = vt__rc_get_uint(d, m);
    return (z & 1) ? -(int32_t)(z >> 1) - 1 : (int32_t)(z >> 1);
}
