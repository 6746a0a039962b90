/* sort.c - sorting unsigned 32-bit keys (see sort.h).  The change sets of the sample
 * sets and the evaluator's collected triangles are sorted by index: keys below a known
 * bound, thousands at a time early in a run, a handful late. */
#include "common/sort.h"

#include <string.h>

#define SHORT 48 /* below this, insertion beats the passes' 2048 counters */

uint32_t *vt__sort_u32(uint32_t *a, uint32_t *tmp, size_t n, uint64_t bound)
{
    unsigned bits = 0, pass;
    size_t i;
    if (n < SHORT) {
        for (i = 1; i < n; i++) {
            uint32_t x = a[i];
            size_t j = i;
            for (; j > 0 && a[j - 1] > x; j--)
                a[j] = a[j - 1];
            a[j] = x;
        }
        return a;
    }
    while (bound > 1 && bits < 32 && (bound - 1) >> bits > 0)
        bits += 11;
    for (pass = 0; pass * 11 < bits; pass++) {
        size_t cnt[2048], sh = 11 * pass, sum = 0;
        uint32_t *t;
        memset(cnt, 0, sizeof cnt);
        for (i = 0; i < n; i++)
            cnt[(a[i] >> sh) & 2047]++;
        for (i = 0; i < 2048; i++) {
            size_t c = cnt[i];
            cnt[i] = sum, sum += c;
        }
        for (i = 0; i < n; i++)
            tmp[cnt[(a[i] >> sh) & 2047]++] = a[i];
        t = a, a = tmp, tmp = t;
    }
    return a;
}
