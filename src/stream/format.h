/*
 * format.h - the byte layout of the level stream (docs/FORMAT.md): file magic, chunk
 * framing with CRC-32, the header record, little-endian field helpers.  Shared by
 * the encoder and the decoder so the two cannot disagree on a byte.
 */
#ifndef VT_STREAM_FORMAT_H
#define VT_STREAM_FORMAT_H

#include <stddef.h>
#include <stdint.h>

#include "common/alloc.h"
#include "voroterra/stream.h"

/* PNG-style magic: a high byte and CR LF / ^Z / LF catch 7-bit and text-mode damage. */
#define VT__MAGIC "\x89VTZ\r\n\x1a\n"
#define VT__MAGIC_LEN 8

/* Chunk = tag[4] + u32 payload length + payload + u32 CRC-32 of everything before it. */
#define VT__CHUNK_OVERHEAD 12
#define VT__CHUNK_MAX (1u << 30) /* larger payloads are corrupt by definition */
#define VT__TAG_HEAD "HEAD"
#define VT__TAG_MASK "MASK"
#define VT__TAG_LEVL "LEVL"
#define VT__TAG_END "END "

/* Sanity bounds on header fields, so that a damaged header cannot ask for absurd
 * allocations before any chunk checks it. */
#define VT__MAX_GRID_SAMPLES ((uint64_t)INT32_MAX)
#define VT__MAX_LEVELS 4096u
#define VT__MAX_GEOREF (1u << 20)
#define VT__MAX_HEIGHT_STEPS ((int64_t)1 << 30) /* |height / q| bound */
#define VT__MAX_QUANT 1e290                     /* q * 2^30 stays far from overflow */

/* Growable output buffer. */
struct vt__wbuf {
    const struct vt_allocator *al;
    uint8_t *p;
    size_t len, cap;
    int failed;
};

void vt__wbuf_init(struct vt__wbuf *b, const struct vt_allocator *al);
void vt__wbuf_bytes(struct vt__wbuf *b, const void *src, size_t n);
void vt__wbuf_u8(struct vt__wbuf *b, uint32_t v);
void vt__wbuf_u16(struct vt__wbuf *b, uint32_t v);
void vt__wbuf_u32(struct vt__wbuf *b, uint32_t v);
void vt__wbuf_u64(struct vt__wbuf *b, uint64_t v);
void vt__wbuf_f64(struct vt__wbuf *b, double v);
void vt__wbuf_f32(struct vt__wbuf *b, float v);
void vt__wbuf_varint(struct vt__wbuf *b, uint64_t v); /* LEB128: 7 bits per byte */
/* Append a whole chunk (framing and CRC) with the given payload. */
void vt__wbuf_chunk(struct vt__wbuf *b, const char *tag, const void *payload, size_t n);

/* Bounds-checked little-endian reader; reading past the end sets bad. */
struct vt__rbuf {
    const uint8_t *p;
    size_t len, pos;
    int bad;
};

uint32_t vt__rbuf_u8(struct vt__rbuf *r);
uint32_t vt__rbuf_u16(struct vt__rbuf *r);
uint32_t vt__rbuf_u32(struct vt__rbuf *r);
uint64_t vt__rbuf_u64(struct vt__rbuf *r);
double vt__rbuf_f64(struct vt__rbuf *r);
float vt__rbuf_f32(struct vt__rbuf *r);
uint64_t vt__rbuf_varint(struct vt__rbuf *r);
const uint8_t *vt__rbuf_bytes(struct vt__rbuf *r, size_t n);

static inline uint32_t vt__le32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* The header record: the public info plus the level table and georeference. */
struct vt__header {
    struct vt_stream_info info;
    struct vt_stream_level *lv; /* [info.nlevels] */
    uint8_t *georef;            /* [info.georef_len] */
};

/* Serialise the header payload (without chunk framing). */
void vt__header_write(struct vt__wbuf *b, const struct vt__header *h);

/*
 * Parse a header payload; allocates lv and georef with al (vt__header_free).  Checks
 * every field against its documented bounds; msg[cap] says what is wrong.
 * @return VT_OK, VT_E_CORRUPT, VT_E_UNSUPPORTED (newer major version), VT_E_NOMEM.
 */
int vt__header_parse(const uint8_t *p, size_t n, const struct vt_allocator *al,
                     struct vt__header *h, char *msg, size_t cap);
void vt__header_free(struct vt__header *h, const struct vt_allocator *al);

#endif
