/* sort.h - sorting unsigned 32-bit keys (internal). */
#ifndef VT_COMMON_SORT_H
#define VT_COMMON_SORT_H

#include <stddef.h>
#include <stdint.h>

/* Sort a[0..n) ascending, every key < bound: insertion sort for short arrays, else an
 * LSD radix sort on 11-bit digits, as many passes as bound needs, through tmp[n].
 * Returns the buffer that holds the result: a, or tmp after an odd number of passes. */
uint32_t *vt__sort_u32(uint32_t *a, uint32_t *tmp, size_t n, uint64_t bound);

#endif
