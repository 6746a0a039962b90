/*
 * crc32.c - table-driven CRC-32, one byte per step.  The table is generated at compile
 * time by the macros below rather than at run time, so there is no initialisation
 * race and no mutable global.
 */
#include "common/crc32.h"

#define P 0xEDB88320u
#define B1(c) (((c) >> 1) ^ (((c)&1u) ? P : 0u))
#define B8(c) B1(B1(B1(B1(B1(B1(B1(B1(c))))))))
#define R4(n) B8(n), B8(n + 1u), B8(n + 2u), B8(n + 3u)
#define R16(n) R4(n), R4(n + 4u), R4(n + 8u), R4(n + 12u)
#define R64(n) R16(n), R16(n + 16u), R16(n + 32u), R16(n + 48u)

static const uint32_t table[256] = { R64(0u), R64(64u), R64(128u), R64(192u) };

uint32_t vt__crc32(uint32_t crc, const void *data, size_t len)
{
    const unsigned char *p = data;
    crc = ~crc;
    while (len--)
        crc = table[(crc ^ *p++) & 0xFFu] ^ (crc >> 8);
    return ~crc;
}
