/* spatial_sort3.c - BRIO rounds + 3-D Hilbert order (see spatial_sort3.h). */
#include "delaunay3/spatial_sort3.h"

#include <string.h>

#define HILBERT_BITS 10 /* 2^30 cells */
#define MAX_ROUND 15    /* the round lives in bits 30..33 of the sort key */

uint32_t vt3__hilbert_key(uint32_t x, uint32_t y, uint32_t z, int bits)
{
    uint32_t X[3], m = 1u << (bits - 1), q, t, key = 0;
    int i, b;
    X[0] = x, X[1] = y, X[2] = z;
    /* Undo the excess work of the coarser levels: at each level the lower bits are
     * inverted or exchanged with axis 0 so that every sub-cube is entered in curve
     * order. */
    for (q = m; q > 1; q >>= 1) {
        uint32_t p = q - 1;
        for (i = 0; i < 3; i++) {
            if (X[i] & q) {
                X[0] ^= p;
            } else {
                t = (X[0] ^ X[i]) & p;
                X[0] ^= t;
                X[i] ^= t;
            }
        }
    }
    /* Gray encode. */
    X[1] ^= X[0];
    X[2] ^= X[1];
    t = 0;
    for (q = m; q > 1; q >>= 1)
        if (X[2] & q)
            t ^= q - 1;
    for (i = 0; i < 3; i++)
        X[i] ^= t;
    /* The transposed index: bit b of X[0], X[1], X[2] from the top level down. */
    for (b = bits - 1; b >= 0; b--)
        for (i = 0; i < 3; i++)
            key = key << 1 | ((X[i] >> b) & 1u);
    return key;
}

static uint32_t mix3(int32_t x, int32_t y, int32_t z)
{
    uint64_t h = ((uint64_t)(uint32_t)x << 42 ^ (uint64_t)(uint32_t)y << 21 ^ (uint32_t)z) *
                 0x9E3779B97F4A7C15ull;
    h ^= h >> 29;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 32;
    return (uint32_t)h;
}

int vt3__spatial_sort(const struct vt_allocator *al, const int32_t *xyz, size_t n, uint32_t *order)
{
    uint64_t *key = NULL, *key2 = NULL;
    uint32_t *idx2 = NULL;
    int32_t lo[3], hi[3];
    uint32_t extent = 0;
    int shift = 0, max_round = 0, pass, k;
    size_t i, bytes8, bytes4;

    if (n == 0)
        return VT_OK;
    if (!vt__mul_ok(n, sizeof(uint64_t), &bytes8) || !vt__mul_ok(n, sizeof(uint32_t), &bytes4))
        return VT_E_NOMEM;
    key = vt__alloc(al, bytes8);
    key2 = vt__alloc(al, bytes8);
    idx2 = vt__alloc(al, bytes4);
    if (!key || !key2 || !idx2) {
        vt__free(al, key);
        vt__free(al, key2);
        vt__free(al, idx2);
        return VT_E_NOMEM;
    }
    for (k = 0; k < 3; k++)
        lo[k] = hi[k] = xyz[k];
    for (i = 1; i < n; i++)
        for (k = 0; k < 3; k++) {
            int32_t c = xyz[3 * i + (size_t)k];
            lo[k] = c < lo[k] ? c : lo[k];
            hi[k] = c > hi[k] ? c : hi[k];
        }
    for (k = 0; k < 3; k++)
        if ((uint32_t)(hi[k] - lo[k]) > extent)
            extent = (uint32_t)(hi[k] - lo[k]);
    while ((extent >> shift) >= (1u << HILBERT_BITS))
        shift++;
    /* Rounds of ratio 1/8: a point joins round ctz(hash) / 3, so round r holds 7/8^(r+1)
     * of the points and the last one 7/8 - more of them inserted in pure curve order
     * (local) than with ratio 1/2, which measured a few per cent faster in 3-D. */
    while (max_round < MAX_ROUND && (n >> (3 * (max_round + 1))) >= 64)
        max_round++;

    for (i = 0; i < n; i++) {
        const int32_t *p = xyz + 3 * i;
        uint32_t h = mix3(p[0], p[1], p[2]);
        int r = h ? __builtin_ctz(h) / 3 : max_round;
        if (r > max_round)
            r = max_round;
        /* Rounds with the fewest points (largest r) come first. */
        key[i] =
            (uint64_t)(max_round - r) << 30 |
            vt3__hilbert_key((uint32_t)(p[0] - lo[0]) >> shift, (uint32_t)(p[1] - lo[1]) >> shift,
                             (uint32_t)(p[2] - lo[2]) >> shift, HILBERT_BITS);
        order[i] = (uint32_t)i;
    }

    /* LSD radix sort of the 34-bit keys, 3 stable passes of 12/11/11 bits; keys and
     * indices ping-pong between the two buffers. */
    {
        static const int width[3] = { 12, 11, 11 };
        uint32_t *src = order, *dst = idx2;
        int sh = 0;
        for (pass = 0; pass < 3; pass++) {
            uint32_t mask = (1u << width[pass]) - 1u;
            size_t count[4096], sum = 0;
            uint64_t *tk;
            uint32_t *t;
            memset(count, 0, sizeof count);
            for (i = 0; i < n; i++)
                count[(key[i] >> sh) & mask]++;
            for (i = 0; i <= mask; i++) {
                size_t c = count[i];
                count[i] = sum;
                sum += c;
            }
            for (i = 0; i < n; i++) {
                size_t d = count[(key[i] >> sh) & mask]++;
                key2[d] = key[i];
                dst[d] = src[i];
            }
            tk = key, key = key2, key2 = tk;
            t = src, src = dst, dst = t;
            sh += width[pass];
        }
        if (src != order)
            memcpy(order, src, n * sizeof *order);
    }
    vt__free(al, key);
    vt__free(al, key2);
    vt__free(al, idx2);
    return VT_OK;
}
