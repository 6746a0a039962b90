/*
 * exr.c - OpenEXR height rasters through the OpenEXRCore C API (OpenEXR >= 3.1).
 *
 * Both directions go through memory: a file is read whole and handed to OpenEXR with a
 * custom read function (so "-" works, a truncated file is seen as exactly what it is,
 * and nothing else touches the file system), and a file is encoded into a growing
 * buffer with a custom write function, then written by the caller atomically (temporary
 * + rename) - never a half-written file, even when encoding fails half way.
 *
 * OpenEXR's default error handler prints to stderr; the library must not, so every
 * context gets a handler that keeps the first message for our one-line error.
 */
#define _POSIX_C_SOURCE 200809L
#include "voroterra/io.h"
#include "voroterra/delaunay.h"
#include "io/io_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <openexr.h>

#define EXR_MAX_SAMPLES ((uint64_t)1 << 31)

/* Decompression bombs: a few hundred bytes of header can declare a chunk (or a raster)
 * of gigabytes, which OpenEXR (or we) would allocate before finding the data missing.
 * No lossless EXR codec inflates height data anywhere near 4096:1 (deflate's ceiling is
 * about 1032:1, RLE's 64:1), so a chunk or a raster beyond that ratio - past a free
 * allowance of 64 MiB that keeps every ordinary file clear of the rule - is refused as
 * implausible before anything is allocated. */
#define EXR_MAX_RATIO 4096u
#define EXR_FREE_BYTES ((uint64_t)64 << 20)

static int implausible(uint64_t packed, uint64_t unpacked)
{
    return unpacked > EXR_FREE_BYTES && unpacked / EXR_MAX_RATIO > packed;
}

/* After the chunk table passed: the whole file must be able to hold g's n samples
 * (a bomb check before the allocation), then their buffer. */
static int alloc_samples(struct vt_grid *g, size_t n, size_t len, const char *name, char *err,
                         size_t errcap)
{
    if (implausible(len, (uint64_t)n * sizeof(float)))
        return vt__io_fail(err, errcap, VT_E_CORRUPT,
                           "%s: implausible OpenEXR file: %ux%u samples in %zu bytes", name, g->w,
                           g->h, len);
    if (!(g->z = malloc(n * sizeof *g->z + 1)))
        return vt__io_fail(err, errcap, VT_E_NOMEM, "%s: out of memory for %ux%u samples", name,
                           g->w, g->h);
    return VT_OK;
}

/* Per-context state: the input bytes or the output buffer, and the first message. */
struct exr_io {
    const uint8_t *src;
    size_t src_len;
    uint8_t *dst;
    size_t dst_len, dst_cap;
    int dst_failed; /* an allocation for the output failed */
    char msg[256];
};

static void on_error(exr_const_context_t ctx, exr_result_t code, const char *msg)
{
    void *ud = NULL;
    struct exr_io *io;
    size_t i;
    if (!ctx || exr_get_user_data(ctx, &ud) != EXR_ERR_SUCCESS || !ud)
        return;
    io = ud;
    if (io->msg[0])
        return; /* the first message is the cause; later ones follow from it */
    snprintf(io->msg, sizeof io->msg, "%s", msg ? msg : exr_get_default_error_message(code));
    for (i = 0; io->msg[i]; i++) /* one line */
        if (io->msg[i] == '\n' || io->msg[i] == '\r' || io->msg[i] == '\t')
            io->msg[i] = ' ';
    while (i > 0 && io->msg[i - 1] == ' ')
        io->msg[--i] = 0;
}

static int64_t mem_read(exr_const_context_t ctx, void *ud, void *buf, uint64_t sz, uint64_t off,
                        exr_stream_error_func_ptr_t ecb)
{
    const struct exr_io *io = ud;
    uint64_t n;
    if (off >= io->src_len)
        return 0;
    n = io->src_len - off < sz ? io->src_len - off : sz;
    memcpy(buf, io->src + off, (size_t)n);
    return (int64_t)n;
}

static int64_t mem_size(exr_const_context_t ctx, void *ud)
{
    const struct exr_io *io = ud;
    return (int64_t)io->src_len;
}

static int64_t mem_write(exr_const_context_t ctx, void *ud, const void *buf, uint64_t sz,
                         uint64_t off, exr_stream_error_func_ptr_t ecb)
{
    struct exr_io *io = ud;
    uint64_t end = off + sz;
    if (end < off || end > (uint64_t)SIZE_MAX / 2) {
        io->dst_failed = 1;
        return -1;
    }
    if (end > io->dst_cap) {
        size_t nc = io->dst_cap ? io->dst_cap : 1 << 16;
        uint8_t *np;
        while (nc < end)
            nc *= 2;
        np = realloc(io->dst, nc);
        if (!np) {
            io->dst_failed = 1;
            return -1;
        }
        io->dst = np, io->dst_cap = nc;
    }
    if (off > io->dst_len) /* a gap (OpenEXR seeks past the offset table): zeros */
        memset(io->dst + io->dst_len, 0, (size_t)(off - io->dst_len));
    memcpy(io->dst + off, buf, (size_t)sz);
    if (end > io->dst_len)
        io->dst_len = (size_t)end;
    return (int64_t)sz;
}

/* OpenEXR's message for a failure: the handler's, else the code's default text. */
static const char *exr_problem(const struct exr_io *io, exr_result_t rv)
{
    return io->msg[0] ? io->msg : exr_get_default_error_message(rv);
}

static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* Start reading the bytes data[len] (borrowed; name for messages) into *ctx. */
static int open_mem(const char *name, const uint8_t *data, size_t len, struct exr_io *io,
                    exr_context_t *ctx, char *err, size_t errcap)
{
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    exr_result_t rv;
    int st;

    memset(io, 0, sizeof *io);
    *ctx = NULL;
    io->src = data, io->src_len = len;
    if (len < 4 || memcmp(data, "\x76\x2f\x31\x01", 4) != 0)
        return vt__io_fail(err, errcap, VT_E_CORRUPT,
                           "%s: not an OpenEXR file (no magic number 76 2f 31 01)", name);
    init.error_handler_fn = on_error;
    init.user_data = io;
    init.read_fn = mem_read;
    init.size_fn = mem_size;
    /* the library's own ceilings: no side beyond our lattice */
    init.max_image_width = init.max_image_height = VT_COORD_MAX;
    rv = exr_start_read(ctx, name, &init);
    if (rv != EXR_ERR_SUCCESS) {
        st = rv == EXR_ERR_OUT_OF_MEMORY ? VT_E_NOMEM : VT_E_CORRUPT;
        vt__io_fail(err, errcap, st, "%s: damaged OpenEXR header: %s", name, exr_problem(io, rv));
        exr_finish(ctx);
        return st;
    }
    return VT_OK;
}

/* Open path for reading: its bytes in *data (free()), the context in *ctx. */
static int open_read(const char *path, struct exr_io *io, uint8_t **data, exr_context_t *ctx,
                     char *err, size_t errcap)
{
    size_t len;
    int st;
    *ctx = NULL;
    *data = (uint8_t *)vt__io_slurp(path, &len, err, errcap, &st);
    if (!*data)
        return st;
    st = open_mem(strcmp(path, "-") ? path : "stdin", *data, len, io, ctx, err, errcap);
    if (st != VT_OK) {
        free(*data);
        *data = NULL;
    }
    return st;
}

/* "A, B, Z" into buf[cap]. */
static void list_channels(const exr_attr_chlist_t *cl, char *buf, size_t cap)
{
    size_t k = 0;
    int i;
    if (cap == 0)
        return;
    buf[0] = 0;
    for (i = 0; i < cl->num_channels; i++) {
        int n = snprintf(buf + k, cap - k, "%s%s", i ? ", " : "", cl->entries[i].name.str);
        if (n < 0 || (size_t)n >= cap - k) {
            if (cap > 4)
                memcpy(buf + cap - 4, "...", 4);
            return;
        }
        k += (size_t)n;
    }
}

static int find_channel(const exr_attr_chlist_t *cl, const char *name)
{
    int i;
    for (i = 0; i < cl->num_channels; i++)
        if (!strcmp(cl->entries[i].name.str, name))
            return i;
    return -1;
}

static int check_part(exr_context_t ctx, const char *name, struct exr_io *io,
                      const exr_attr_chlist_t **cl, exr_storage_t *storage, char *err,
                      size_t errcap)
{
    exr_result_t rv = exr_get_storage(ctx, 0, storage);
    if (rv != EXR_ERR_SUCCESS)
        return vt__io_fail(err, errcap, VT_E_CORRUPT, "%s: damaged OpenEXR header: %s", name,
                           exr_problem(io, rv));
    if (*storage == EXR_STORAGE_DEEP_SCANLINE || *storage == EXR_STORAGE_DEEP_TILED)
        return vt__io_fail(err, errcap, VT_E_UNSUPPORTED,
                           "%s: deep OpenEXR data is not a height raster", name);
    if (*storage != EXR_STORAGE_SCANLINE && *storage != EXR_STORAGE_TILED)
        return vt__io_fail(err, errcap, VT_E_CORRUPT, "%s: unknown OpenEXR storage type %d", name,
                           (int)*storage);
    rv = exr_get_channels(ctx, 0, cl);
    if (rv != EXR_ERR_SUCCESS || !*cl || (*cl)->num_channels < 1)
        return vt__io_fail(err, errcap, VT_E_CORRUPT, "%s: the OpenEXR file has no channels", name);
    return VT_OK;
}

int vt_io_exr_channels(const char *path, char *names, size_t cap, size_t *count, char *err,
                       size_t errcap)
{
    struct exr_io io;
    uint8_t *data;
    exr_context_t ctx;
    const exr_attr_chlist_t *cl;
    exr_storage_t storage;
    const char *name = strcmp(path, "-") ? path : "stdin";
    int st = open_read(path, &io, &data, &ctx, err, errcap);
    if (cap)
        names[0] = 0;
    if (count)
        *count = 0;
    if (st != VT_OK)
        return st;
    st = check_part(ctx, name, &io, &cl, &storage, err, errcap);
    if (st == VT_OK) {
        list_channels(cl, names, cap);
        if (count)
            *count = (size_t)cl->num_channels;
    }
    exr_finish(&ctx);
    free(data);
    return st;
}

/* The double attribute name of part 0, if present and finite. */
static int get_double(exr_context_t ctx, const char *name, double *v)
{
    return exr_attr_get_double(ctx, 0, name, v) == EXR_ERR_SUCCESS && isfinite(*v);
}

/* Scratch space for the channels we do not keep (see decode_chunk). */
struct scratch {
    uint8_t *p;
    size_t cap;
};

/* Decode the chunk described by ci into g at (col0, row0) of the data window; channel
 * ch is unpacked (as float) into the grid.  The other channels go to scratch: OpenEXR
 * 3.1.5's generic unpacker writes through a NULL decode_to_ptr instead of skipping the
 * channel (a crash at address 0, e.g. keeping a HALF channel of a file whose other
 * channels are FLOAT), so every channel gets somewhere to go. */
static exr_result_t decode_chunk(exr_context_t ctx, exr_decode_pipeline_t *dec, int *started,
                                 const exr_chunk_info_t *ci, int ch, struct vt_grid *g, size_t row0,
                                 size_t col0, struct scratch *sc)
{
    exr_result_t rv;
    int c;
    size_t need = 0;
    if (!*started) {
        rv = exr_decoding_initialize(ctx, 0, ci, dec);
        if (rv != EXR_ERR_SUCCESS)
            return rv;
        *started = 1;
    } else {
        rv = exr_decoding_update(ctx, 0, ci, dec);
        if (rv != EXR_ERR_SUCCESS)
            return rv;
    }
    if (ch >= dec->channel_count)
        return EXR_ERR_INCORRECT_CHUNK;
    for (c = 0; c < dec->channel_count; c++) {
        const exr_coding_channel_info_t *o = &dec->channels[c];
        size_t n;
        if (o->height < 0 || o->width < 0)
            return EXR_ERR_INCORRECT_CHUNK;
        n = (size_t)o->width * (size_t)o->height * sizeof(float);
        need = n > need ? n : need;
    }
    if (need > sc->cap) {
        uint8_t *np = realloc(sc->p, need);
        if (!np)
            return EXR_ERR_OUT_OF_MEMORY;
        sc->p = np, sc->cap = need;
    }
    for (c = 0; c < dec->channel_count; c++) {
        exr_coding_channel_info_t *o = &dec->channels[c];
        o->user_pixel_stride = (int32_t)sizeof(float);
        o->user_data_type = EXR_PIXEL_FLOAT; /* converts HALF and UINT */
        o->user_bytes_per_element = (int16_t)sizeof(float);
        if (c != ch) {
            o->decode_to_ptr = sc->p;
            o->user_line_stride = (int32_t)(sizeof(float) * (size_t)o->width);
            continue;
        }
        /* the chunk must lie inside the data window (OpenEXR checks it too) */
        if (row0 + (size_t)o->height > g->h || col0 + (size_t)o->width > g->w)
            return EXR_ERR_INCORRECT_CHUNK;
        o->decode_to_ptr = (uint8_t *)(g->z + row0 * g->w + col0);
        o->user_line_stride = (int32_t)(sizeof(float) * g->w);
    }
    /* the unpack routine depends on the pointers set; choose it for every chunk */
    rv = exr_decoding_choose_default_routines(ctx, 0, dec);
    if (rv != EXR_ERR_SUCCESS)
        return rv;
    return exr_decoding_run(ctx, 0, dec);
}

int vt_io_read_exr(const char *path, const char *channel, struct vt_grid *g, char *err,
                   size_t errcap)
{
    size_t len;
    int st;
    uint8_t *data;
    const char *b = strcmp(path, "-") ? base_name(path) : "stdin";
    size_t bl = strlen(b);
    memset(g, 0, sizeof *g);
    data = (uint8_t *)vt__io_slurp(path, &len, err, errcap, &st);
    if (!data)
        return st;
    st =
        vt__io_read_exr_mem(strcmp(path, "-") ? path : "stdin", data, len, channel, g, err, errcap);
    free(data);
    /* no name in the file: the file's base name */
    if (st == VT_OK && !g->name[0]) {
        if (bl > 4 && !strcmp(b + bl - 4, ".exr"))
            bl -= 4;
        snprintf(g->name, sizeof g->name, "%.*s", (int)(bl < 63 ? bl : 63), b);
    }
    return st;
}

int vt__io_read_exr_mem(const char *name, const uint8_t *data, size_t len, const char *channel,
                        struct vt_grid *g, char *err, size_t errcap)
{
    struct exr_io io;
    exr_context_t ctx;
    const exr_attr_chlist_t *cl;
    exr_storage_t storage;
    exr_attr_box2i_t dw;
    exr_decode_pipeline_t dec;
    exr_result_t rv;
    int st, ch = -1, started = 0;
    struct scratch sc = { NULL, 0 };
    uint64_t w, h;
    size_t i, n;
    char list[256];

    memset(g, 0, sizeof *g);
    memset(&dec, 0, sizeof dec);
    st = open_mem(name, data, len, &io, &ctx, err, errcap);
    if (st != VT_OK)
        return st;
    if ((st = check_part(ctx, name, &io, &cl, &storage, err, errcap)) != VT_OK)
        goto out;
    list_channels(cl, list, sizeof list);
    /* the channel: as asked, else Z, else Y, else the only one */
    if (channel) {
        ch = find_channel(cl, channel);
        if (ch < 0) {
            st = vt__io_fail(err, errcap, VT_E_NOT_FOUND, "%s: no channel '%s' (channels: %s)",
                             name, channel, list);
            goto out;
        }
    } else {
        ch = find_channel(cl, "Z");
        if (ch < 0)
            ch = find_channel(cl, "Y");
        if (ch < 0 && cl->num_channels == 1)
            ch = 0;
        if (ch < 0) {
            st = vt__io_fail(err, errcap, VT_E_NOT_FOUND,
                             "%s: no Z or Y channel among %d channels (%s): choose one with "
                             "--channel NAME",
                             name, cl->num_channels, list);
            goto out;
        }
    }
    if (cl->entries[ch].x_sampling != 1 || cl->entries[ch].y_sampling != 1) {
        st = vt__io_fail(err, errcap, VT_E_UNSUPPORTED,
                         "%s: channel '%s' is subsampled (%d x %d), not a full raster", name,
                         cl->entries[ch].name.str, cl->entries[ch].x_sampling,
                         cl->entries[ch].y_sampling);
        goto out;
    }
    rv = exr_get_data_window(ctx, 0, &dw);
    if (rv != EXR_ERR_SUCCESS || dw.max.x < dw.min.x || dw.max.y < dw.min.y) {
        st = vt__io_fail(err, errcap, VT_E_CORRUPT, "%s: damaged OpenEXR data window", name);
        goto out;
    }
    w = (uint64_t)((int64_t)dw.max.x - dw.min.x + 1);
    h = (uint64_t)((int64_t)dw.max.y - dw.min.y + 1);
    if (w > VT_COORD_MAX || h > VT_COORD_MAX || w * h > EXR_MAX_SAMPLES) {
        st = vt__io_fail(err, errcap, VT_E_INVALID, "%s: raster %llux%llu is too large", name,
                         (unsigned long long)w, (unsigned long long)h);
        goto out;
    }
    g->w = (uint32_t)w, g->h = (uint32_t)h;
    n = (size_t)w * h;

    /* Every chunk's table entry is validated (against the file size) before the raster
     * is allocated: a truncated file or a header promising a huge image fails here. */
    if (storage == EXR_STORAGE_SCANLINE) {
        int32_t lpc;
        int64_t y;
        exr_chunk_info_t ci;
        if ((rv = exr_get_scanlines_per_chunk(ctx, 0, &lpc)) != EXR_ERR_SUCCESS || lpc < 1) {
            st = vt__io_fail(err, errcap, VT_E_CORRUPT, "%s: damaged OpenEXR header: %s", name,
                             exr_problem(&io, rv));
            goto out;
        }
        for (y = dw.min.y; y <= dw.max.y; y += lpc) {
            if ((rv = exr_read_scanline_chunk_info(ctx, 0, (int)y, &ci)) != EXR_ERR_SUCCESS) {
                st = vt__io_fail(err, errcap, VT_E_CORRUPT,
                                 "%s: damaged or truncated OpenEXR file at scanline %lld: %s", name,
                                 (long long)y, exr_problem(&io, rv));
                goto out;
            }
            if (implausible(ci.packed_size, ci.unpacked_size)) {
                st = vt__io_fail(err, errcap, VT_E_CORRUPT,
                                 "%s: implausible OpenEXR chunk at scanline %lld: %llu bytes "
                                 "claim to unpack to %llu",
                                 name, (long long)y, (unsigned long long)ci.packed_size,
                                 (unsigned long long)ci.unpacked_size);
                goto out;
            }
        }
        if ((st = alloc_samples(g, n, len, name, err, errcap)) != VT_OK)
            goto out;
        for (y = dw.min.y; y <= dw.max.y; y += lpc) {
            rv = exr_read_scanline_chunk_info(ctx, 0, (int)y, &ci);
            if (rv == EXR_ERR_SUCCESS)
                rv = ci.start_y < dw.min.y ? EXR_ERR_INCORRECT_CHUNK
                                           : decode_chunk(ctx, &dec, &started, &ci, ch, g,
                                                          (size_t)(ci.start_y - dw.min.y), 0, &sc);
            if (rv != EXR_ERR_SUCCESS) {
                st = vt__io_fail(err, errcap,
                                 rv == EXR_ERR_OUT_OF_MEMORY ? VT_E_NOMEM : VT_E_CORRUPT,
                                 "%s: damaged OpenEXR data in the chunk at scanline %lld: %s", name,
                                 (long long)y, exr_problem(&io, rv));
                goto out;
            }
        }
    } else {
        uint32_t tw, th;
        exr_tile_level_mode_t lm;
        exr_tile_round_mode_t rm;
        uint64_t ntx, nty, tx, ty;
        exr_chunk_info_t ci;
        if ((rv = exr_get_tile_descriptor(ctx, 0, &tw, &th, &lm, &rm)) != EXR_ERR_SUCCESS ||
            tw < 1 || th < 1) {
            st = vt__io_fail(err, errcap, VT_E_CORRUPT, "%s: damaged OpenEXR tile description: %s",
                             name, exr_problem(&io, rv));
            goto out;
        }
        ntx = (w + tw - 1) / tw, nty = (h + th - 1) / th;
        for (ty = 0; ty < nty; ty++)
            for (tx = 0; tx < ntx; tx++)
                if ((rv = exr_read_tile_chunk_info(ctx, 0, (int)tx, (int)ty, 0, 0, &ci)) !=
                    EXR_ERR_SUCCESS) {
                    st = vt__io_fail(err, errcap, VT_E_CORRUPT,
                                     "%s: damaged or truncated OpenEXR file at tile (%llu, %llu): "
                                     "%s",
                                     name, (unsigned long long)tx, (unsigned long long)ty,
                                     exr_problem(&io, rv));
                    goto out;
                } else if (implausible(ci.packed_size, ci.unpacked_size)) {
                    st = vt__io_fail(err, errcap, VT_E_CORRUPT,
                                     "%s: implausible OpenEXR tile (%llu, %llu): %llu bytes claim "
                                     "to unpack to %llu",
                                     name, (unsigned long long)tx, (unsigned long long)ty,
                                     (unsigned long long)ci.packed_size,
                                     (unsigned long long)ci.unpacked_size);
                    goto out;
                }
        if ((st = alloc_samples(g, n, len, name, err, errcap)) != VT_OK)
            goto out;
        for (ty = 0; ty < nty; ty++)
            for (tx = 0; tx < ntx; tx++) {
                rv = exr_read_tile_chunk_info(ctx, 0, (int)tx, (int)ty, 0, 0, &ci);
                if (rv == EXR_ERR_SUCCESS)
                    rv = decode_chunk(ctx, &dec, &started, &ci, ch, g, (size_t)(ty * th),
                                      (size_t)(tx * tw), &sc);
                if (rv != EXR_ERR_SUCCESS) {
                    st = vt__io_fail(
                        err, errcap, rv == EXR_ERR_OUT_OF_MEMORY ? VT_E_NOMEM : VT_E_CORRUPT,
                        "%s: damaged OpenEXR data in tile (%llu, %llu): %s", name,
                        (unsigned long long)tx, (unsigned long long)ty, exr_problem(&io, rv));
                    goto out;
                }
            }
    }
    for (i = 0; i < n; i++)
        if (!isfinite(g->z[i])) {
            g->z[i] = NAN;
            g->nodata++;
        }
    /* geometry: our own attributes when complete, else pixel coordinates */
    {
        double x0, y0, dx, dy;
        const char *s = NULL;
        int32_t sl = 0;
        if (get_double(ctx, "voroterra.x0", &x0) && get_double(ctx, "voroterra.y0", &y0) &&
            get_double(ctx, "voroterra.dx", &dx) && get_double(ctx, "voroterra.dy", &dy) &&
            dx > 0 && dy > 0) {
            g->x0 = x0, g->y0 = y0, g->dx = dx, g->dy = dy;
        } else {
            /* negated as an integer: y = 0 must give +0 as a .f32 does, and gcc 12 -O2
             * folds 0.0 - (double)y into -(double)y, which is -0 */
            g->x0 = dw.min.x, g->y0 = (double)(-(int64_t)dw.min.y), g->dx = g->dy = 1.0;
        }
        if (exr_attr_get_string(ctx, 0, "voroterra.name", &sl, &s) == EXR_ERR_SUCCESS && s &&
            sl > 0) {
            snprintf(g->name, sizeof g->name, "%.*s", (int)(sl < 63 ? sl : 63), s);
        }
    }
    st = VT_OK;
out:
    if (started)
        exr_decoding_destroy(ctx, &dec);
    exr_finish(&ctx);
    free(sc.p);
    if (st != VT_OK) {
        free(g->z);
        memset(g, 0, sizeof *g);
    }
    return st;
}

/* ---- writing ---------------------------------------------------------------------- */

static int invalid(char *err, size_t errcap, const char *what)
{
    return vt__io_fail(err, errcap, VT_E_INVALID, "cannot write OpenEXR: %s", what);
}

int vt_io_encode_exr(const struct vt_exr_image *img, uint8_t **out, size_t *len, char *err,
                     size_t errcap)
{
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    struct exr_io io;
    exr_context_t ctx = NULL;
    exr_encode_pipeline_t enc;
    exr_attr_box2i_t win;
    exr_attr_v2f_t centre;
    exr_result_t rv;
    int part = 0, started = 0, st = VT_OK;
    int32_t lpc;
    int64_t y;
    size_t k, j;
    const char *stage = "";

    *out = NULL, *len = 0;
    memset(&io, 0, sizeof io);
    memset(&enc, 0, sizeof enc);
    if (!img || img->w < 1 || img->h < 1 || img->w > VT_COORD_MAX || img->h > VT_COORD_MAX)
        return invalid(err, errcap, "the image size must be 1..2^30-1 on each side");
    if ((int64_t)img->x_min + img->w - 1 > INT32_MAX ||
        (int64_t)img->y_min + img->h - 1 > INT32_MAX)
        return invalid(err, errcap, "the data window does not fit 32-bit pixel coordinates");
    if (img->nchannels < 1 || img->nchannels > 64 || !img->names || !img->channels)
        return invalid(err, errcap, "1..64 channels are needed");
    for (k = 0; k < img->nchannels; k++) {
        if (!img->names[k] || !img->names[k][0] || strlen(img->names[k]) > 255 || !img->channels[k])
            return invalid(err, errcap, "a channel has no name or no data");
        for (j = 0; j < k; j++)
            if (!strcmp(img->names[j], img->names[k]))
                return invalid(err, errcap, "two channels have the same name");
    }
    if (img->nattrs && !img->attrs)
        return invalid(err, errcap, "attributes missing");

    init.error_handler_fn = on_error;
    init.user_data = &io;
    init.write_fn = mem_write;
    rv = exr_start_write(&ctx, "memory", EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv != EXR_ERR_SUCCESS) {
        stage = "start";
        goto fail;
    }
    stage = "header";
    if ((rv = exr_add_part(ctx, NULL, EXR_STORAGE_SCANLINE, &part)) != EXR_ERR_SUCCESS)
        goto fail;
    win.min.x = img->x_min, win.min.y = img->y_min;
    win.max.x = (int32_t)((int64_t)img->x_min + img->w - 1);
    win.max.y = (int32_t)((int64_t)img->y_min + img->h - 1);
    centre.x = 0.f, centre.y = 0.f;
    rv = exr_initialize_required_attr(ctx, part, &win, &win, 1.f, &centre, 1.f,
                                      EXR_LINEORDER_INCREASING_Y, EXR_COMPRESSION_ZIP);
    if (rv != EXR_ERR_SUCCESS)
        goto fail;
    for (k = 0; k < img->nchannels; k++) {
        rv = exr_add_channel(ctx, part, img->names[k], EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LINEAR, 1,
                             1);
        if (rv != EXR_ERR_SUCCESS) {
            stage = "channel";
            goto fail;
        }
    }
    for (k = 0; k < img->nattrs; k++) {
        const struct vt_exr_attr *a = &img->attrs[k];
        stage = "attribute";
        if (!a->name || !a->name[0] || strlen(a->name) > 31) {
            rv = EXR_ERR_NAME_TOO_LONG;
            goto fail;
        }
        if (a->type == VT_EXR_ATTR_INT)
            rv = exr_attr_set_int(ctx, part, a->name, a->i);
        else if (a->type == VT_EXR_ATTR_DOUBLE)
            rv = exr_attr_set_double(ctx, part, a->name, a->d);
        else if (a->type == VT_EXR_ATTR_STRING && a->s)
            rv = exr_attr_set_string(ctx, part, a->name, a->s);
        else
            rv = EXR_ERR_INVALID_ARGUMENT;
        if (rv != EXR_ERR_SUCCESS) {
            if (!io.msg[0])
                snprintf(io.msg, sizeof io.msg, "attribute '%s': %s", a->name ? a->name : "",
                         exr_get_default_error_message(rv));
            goto fail;
        }
    }
    if ((rv = exr_write_header(ctx)) != EXR_ERR_SUCCESS)
        goto fail;
    stage = "data";
    if ((rv = exr_get_scanlines_per_chunk(ctx, part, &lpc)) != EXR_ERR_SUCCESS)
        goto fail;
    for (y = win.min.y; y <= win.max.y; y += lpc) {
        exr_chunk_info_t ci;
        int c;
        if ((rv = exr_write_scanline_chunk_info(ctx, part, (int)y, &ci)) != EXR_ERR_SUCCESS)
            goto fail;
        if (!started) {
            if ((rv = exr_encoding_initialize(ctx, part, &ci, &enc)) != EXR_ERR_SUCCESS)
                goto fail;
            started = 1;
        } else if ((rv = exr_encoding_update(ctx, part, &ci, &enc)) != EXR_ERR_SUCCESS) {
            goto fail;
        }
        /* the pipeline lists the channels in the file's (sorted) order */
        for (c = 0; c < enc.channel_count; c++) {
            exr_coding_channel_info_t *o = &enc.channels[c];
            const float *src = NULL;
            for (k = 0; k < img->nchannels && !src; k++)
                if (!strcmp(img->names[k], o->channel_name))
                    src = img->channels[k];
            if (!src) {
                rv = EXR_ERR_INVALID_ARGUMENT;
                goto fail;
            }
            o->encode_from_ptr = (const uint8_t *)(src + (size_t)(ci.start_y - win.min.y) * img->w);
            o->user_pixel_stride = (int32_t)sizeof(float);
            o->user_line_stride = (int32_t)(sizeof(float) * img->w);
            o->user_data_type = EXR_PIXEL_FLOAT;
            o->user_bytes_per_element = (int16_t)sizeof(float);
        }
        if ((rv = exr_encoding_choose_default_routines(ctx, part, &enc)) != EXR_ERR_SUCCESS)
            goto fail;
        if ((rv = exr_encoding_run(ctx, part, &enc)) != EXR_ERR_SUCCESS)
            goto fail;
    }
    if (started)
        exr_encoding_destroy(ctx, &enc);
    started = 0;
    stage = "finish";
    rv = exr_finish(&ctx);
    if (rv != EXR_ERR_SUCCESS || io.dst_failed)
        goto fail;
    *out = io.dst, *len = io.dst_len;
    return VT_OK;
fail:
    if (started)
        exr_encoding_destroy(ctx, &enc);
    if (ctx)
        exr_finish(&ctx);
    free(io.dst);
    if (io.dst_failed || rv == EXR_ERR_OUT_OF_MEMORY)
        st = vt__io_fail(err, errcap, VT_E_NOMEM, "cannot write OpenEXR: out of memory");
    else
        st = vt__io_fail(err, errcap, VT_E_INVALID, "cannot write OpenEXR (%s): %s", stage,
                         exr_problem(&io, rv));
    return st;
}

int vt_io_write_exr(const char *path, const struct vt_exr_image *img, char *err, size_t errcap)
{
    uint8_t *bytes;
    size_t len;
    int r = vt_io_encode_exr(img, &bytes, &len, err, errcap);
    if (r != VT_OK) {
        if (err && errcap) { /* name the file the message is about */
            char tmp[512];
            snprintf(tmp, sizeof tmp, "%s", err);
            snprintf(err, errcap, "%s: %s", path, tmp);
        }
        return r;
    }
    r = vt_io_write_atomic(path, bytes, len, err, errcap);
    free(bytes);
    return r;
}
