/* crc32.h - CRC-32 (the IEEE 802.3 / zlib polynomial, reflected 0xEDB88320) used for
 * the stream's header and chunk checksums (internal). */
#ifndef VT_COMMON_CRC32_H
#define VT_COMMON_CRC32_H

#include <stddef.h>
#include <stdint.h>

/* Continue a CRC over data[len]; start with crc = 0.  Thread-safe (constant table). */
uint32_t vt__crc32(uint32_t crc, const void *data, size_t len);

#endif
