/* spatial_sort.c - BRIO rounds + Hilbert order (see spatial_sort.h). */
#include "delaunay/spatial_sort.h"

#include <string.h>

#define HILBERT_BITS 14 /* 2^28 cells: far finer than any point density we meet */
#define MAX_ROUND 15    /* the round index lives in the top 4 bits of the sort key */

uint32_t vt__hilbert_key(uint32_t x, uint32_t y, int bits)
{
    /* Walk the quadrants from the coarsest level down, rotating/reflecting the
     * frame so that each sub-square is traversed in curve order. */
    uint32_t n = 1u << bits, d = 0, s;
    for (s = n >> 1; s > 0; s >>= 1) {
        uint32_t rx = (x & s) ? 1u : 0u;
        uint32_t ry = (y & s) ? 1u : 0u;
        d += s * s * ((3u * rx) ^ ry);
        if (ry == 0) {
            uint32_t t;
            if (rx == 1) {
                x = n - 1 - x;
                y = n - 1 - y;
            }
            t = x, x = y, y = t;
        }
    }
    return d;
}

static uint32_t mix32(uint32_t x, uint32_t y)
{
    uint64_t h = ((uint64_t)(uint32_t)x << 32 | (uint32_t)y) * 0x9E3779B97F4A7C15ull;
    h ^= h >> 29;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 32;
    return (uint32_t)h;
}

int vt__spatial_sort(const struct vt_allocator *al, const int32_t *xy, size_t n, uint32_t *order)
{
    uint32_t *key = NULL, *key2 = NULL, *idx2 = NULL;
    int32_t minx, miny, maxx, maxy;
    uint32_t extent;
    int shift = 0, max_round = 0, pass;
    size_t i, bytes;

    if (n == 0)
        return VT_OK;
    if (!vt__mul_ok(n, sizeof(uint32_t), &bytes))
        return VT_E_NOMEM;
    key = vt__alloc(al, bytes);
    key2 = vt__alloc(al, bytes);
    idx2 = vt__alloc(al, bytes);
    if (!key || !key2 || !idx2) {
        vt__free(al, key);
        vt__free(al, key2);
        vt__free(al, idx2);
        return VT_E_NOMEM;
    }

    minx = maxx = xy[0];
    miny = maxy = xy[1];
    for (i = 1; i < n; i++) {
        if (xy[2 * i] < minx)
            minx = xy[2 * i];
        if (xy[2 * i] > maxx)
            maxx = xy[2 * i];
        if (xy[2 * i + 1] < miny)
            miny = xy[2 * i + 1];
        if (xy[2 * i + 1] > maxy)
            maxy = xy[2 * i + 1];
    }
    extent = (uint32_t)(maxx - minx) > (uint32_t)(maxy - miny) ? (uint32_t)(maxx - minx)
                                                               : (uint32_t)(maxy - miny);
    while ((extent >> shift) >= (1u << HILBERT_BITS))
        shift++;
    /* Rounds: the first round should still hold a few dozen points. */
    while (max_round < MAX_ROUND && (n >> (max_round + 1)) >= 64)
        max_round++;

    for (i = 0; i < n; i++) {
        uint32_t hx = (uint32_t)(xy[2 * i] - minx) >> shift;
        uint32_t hy = (uint32_t)(xy[2 * i + 1] - miny) >> shift;
        uint32_t h = mix32((uint32_t)xy[2 * i], (uint32_t)xy[2 * i + 1]);
        int r = h ? __builtin_ctz(h) : max_round;
        if (r > max_round)
            r = max_round;
        /* Rounds with the fewest points (largest r) come first. */
        key[i] = (uint32_t)(max_round - r) << 28 | vt__hilbert_key(hx, hy, HILBERT_BITS);
        order[i] = (uint32_t)i;
    }

    /* LSD radix sort, 3 passes of 11/11/10 bits, stable; keys and indices ping-pong
     * between the two buffers, one copy at the end. */
    {
        uint32_t *src = order, *dst = idx2;
        for (pass = 0; pass < 3; pass++) {
            int sh = pass * 11;
            uint32_t mask = pass < 2 ? 0x7FFu : 0x3FFu;
            size_t count[2048];
            size_t sum = 0;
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
            t = key, key = key2, key2 = t;
            t = src, src = dst, dst = t;
        }
        if (src != order)
            memcpy(order, src, n * sizeof *order);
    }
    vt__free(al, key);
    vt__free(al, key2);
    vt__free(al, idx2);
    return VT_OK;
}
