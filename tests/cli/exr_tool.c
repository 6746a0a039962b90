/*
 * exr_tool.c - the CLI test's own OpenEXR files, written and read with the OpenEXRCore
 * C API directly (never through voroterra's reader or writer):
 *
 *   vt-exr-tool make IN.f32 W H OUT.exr [--type float|half|uint] [--tiled TW TH]
 *                    [--channels A,B,...] [--window X Y] [--comp none|zip|piz|rle]
 *       the .f32 values in every listed channel (default: Z), channel k offset by
 *       1000 k (the first one carries the values as they are); HALF and UINT round them
 *   vt-exr-tool dump IN.exr CHANNEL OUT.f32
 *       one channel of a scanline or tiled file as little-endian float32 (row-major
 *       over the data window), and "W H XMIN YMIN" on stdout
 *
 * Exit status 0 ok, 1 usage, 2 any failure (with OpenEXR's message).
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <openexr.h>

static int die(const char *what, exr_result_t rv)
{
    fprintf(stderr, "vt-exr-tool: %s: %s\n", what, exr_get_default_error_message(rv));
    return 2;
}

static int bpe(exr_pixel_type_t t)
{
    return t == EXR_PIXEL_HALF ? 2 : 4;
}

/* Round-to-nearest-even float -> half (beyond the half range: the largest half). */
static uint16_t to_half(float f)
{
    uint32_t u, sign, e, m;
    memcpy(&u, &f, 4);
    sign = (u >> 16) & 0x8000u;
    e = (u >> 23) & 0xffu;
    m = u & 0x7fffffu;
    if (e == 0xff) /* inf, NaN */
        return (uint16_t)(sign | 0x7c00u | (m ? 0x200u : 0));
    if ((int)e - 127 > 15)
        return (uint16_t)(sign | 0x7bffu);
    if ((int)e - 127 < -14) /* subnormal half (or zero): a multiple of 2^-24 */
        return (uint16_t)(sign | (uint32_t)nearbyint(fabs((double)f) * 16777216.0));
    {
        uint32_t hm = m >> 13, rest = m & 0x1fffu, hv = ((e - 112) << 10) | hm;
        if (rest > 0x1000u || (rest == 0x1000u && (hm & 1)))
            hv++; /* a carry moves into the exponent, as it should */
        return (uint16_t)(sign | hv);
    }
}

static int make(int argc, char **argv)
{
    const char *in, *out, *chans = "Z", *comp_s = "zip";
    exr_pixel_type_t type = EXR_PIXEL_FLOAT;
    int w, h, tw = 0, th = 0, x0 = 0, y0 = 0, a, part, nch = 0, c, started = 0;
    char names[16][64];
    float *z;
    uint8_t *planes[16];
    FILE *f;
    exr_context_t ctx;
    exr_encode_pipeline_t enc;
    exr_attr_box2i_t dw;
    exr_attr_v2f_t centre;
    exr_compression_t comp = EXR_COMPRESSION_ZIP;
    exr_result_t rv;
    size_t n, i;

    if (argc < 6)
        return 1;
    in = argv[2], w = atoi(argv[3]), h = atoi(argv[4]), out = argv[5];
    for (a = 6; a < argc; a++) {
        if (!strcmp(argv[a], "--type") && a + 1 < argc) {
            const char *t = argv[++a];
            type = !strcmp(t, "half")   ? EXR_PIXEL_HALF
                   : !strcmp(t, "uint") ? EXR_PIXEL_UINT
                                        : EXR_PIXEL_FLOAT;
        } else if (!strcmp(argv[a], "--tiled") && a + 2 < argc) {
            tw = atoi(argv[++a]), th = atoi(argv[++a]);
        } else if (!strcmp(argv[a], "--channels") && a + 1 < argc) {
            chans = argv[++a];
        } else if (!strcmp(argv[a], "--window") && a + 2 < argc) {
            x0 = atoi(argv[++a]), y0 = atoi(argv[++a]);
        } else if (!strcmp(argv[a], "--comp") && a + 1 < argc) {
            comp_s = argv[++a];
        } else {
            return 1;
        }
    }
    comp = !strcmp(comp_s, "none")  ? EXR_COMPRESSION_NONE
           : !strcmp(comp_s, "piz") ? EXR_COMPRESSION_PIZ
           : !strcmp(comp_s, "rle") ? EXR_COMPRESSION_RLE
                                    : EXR_COMPRESSION_ZIP;
    {
        const char *p = chans;
        while (*p && nch < 16) {
            size_t l = strcspn(p, ",");
            snprintf(names[nch++], sizeof names[0], "%.*s", (int)l, p);
            p += l + (p[l] == ',');
        }
    }
    n = (size_t)w * h;
    z = malloc(n * sizeof *z);
    f = fopen(in, "rb");
    if (!f || fread(z, sizeof *z, n, f) != n) {
        fprintf(stderr, "vt-exr-tool: %s: cannot read %dx%d floats\n", in, w, h);
        return 2;
    }
    fclose(f);
    for (c = 0; c < nch; c++) {
        planes[c] = malloc(n * 4);
        for (i = 0; i < n; i++) {
            float v = z[i] + (float)(1000 * c);
            if (type == EXR_PIXEL_FLOAT) {
                memcpy(planes[c] + 4 * i, &v, 4);
            } else if (type == EXR_PIXEL_HALF) {
                uint16_t hv = to_half(v);
                memcpy(planes[c] + 2 * i, &hv, 2);
            } else {
                uint32_t uv = isfinite(v) && v > 0 ? (uint32_t)nearbyintf(v) : 0;
                memcpy(planes[c] + 4 * i, &uv, 4);
            }
        }
    }
    memset(&enc, 0, sizeof enc);
    dw.min.x = x0, dw.min.y = y0, dw.max.x = x0 + w - 1, dw.max.y = y0 + h - 1;
    centre.x = centre.y = 0.f;
    if ((rv = exr_start_write(&ctx, out, EXR_WRITE_FILE_DIRECTLY, NULL)))
        return die("start_write", rv);
    if ((rv = exr_add_part(ctx, NULL, tw ? EXR_STORAGE_TILED : EXR_STORAGE_SCANLINE, &part)) ||
        (rv = exr_initialize_required_attr(ctx, part, &dw, &dw, 1.f, &centre, 1.f,
                                           EXR_LINEORDER_INCREASING_Y, comp)))
        return die("header", rv);
    for (c = 0; c < nch; c++)
        if ((rv = exr_add_channel(ctx, part, names[c], type, EXR_PERCEPTUALLY_LINEAR, 1, 1)))
            return die("add_channel", rv);
    if (tw && (rv = exr_set_tile_descriptor(ctx, part, (uint32_t)tw, (uint32_t)th,
                                            EXR_TILE_ONE_LEVEL, EXR_TILE_ROUND_DOWN)))
        return die("tile descriptor", rv);
    if ((rv = exr_write_header(ctx)))
        return die("write_header", rv);
    {
        int32_t lpc = 1, ntx = 1, nty, tx, ty;
        if (!tw)
            exr_get_scanlines_per_chunk(ctx, part, &lpc);
        nty = tw ? (h + th - 1) / th : (h + lpc - 1) / lpc;
        ntx = tw ? (w + tw - 1) / tw : 1;
        for (ty = 0; ty < nty; ty++)
            for (tx = 0; tx < ntx; tx++) {
                exr_chunk_info_t ci;
                size_t r0, c0;
                rv = tw ? exr_write_tile_chunk_info(ctx, part, tx, ty, 0, 0, &ci)
                        : exr_write_scanline_chunk_info(ctx, part, y0 + ty * lpc, &ci);
                if (!rv)
                    rv = started ? exr_encoding_update(ctx, part, &ci, &enc)
                                 : exr_encoding_initialize(ctx, part, &ci, &enc);
                if (rv)
                    return die("chunk", rv);
                started = 1;
                r0 = tw ? (size_t)ty * th : (size_t)(ci.start_y - y0);
                c0 = tw ? (size_t)tx * tw : 0;
                for (c = 0; c < enc.channel_count; c++) {
                    int k;
                    for (k = 0; k < nch; k++)
                        if (!strcmp(names[k], enc.channels[c].channel_name))
                            break;
                    enc.channels[c].encode_from_ptr = planes[k] + (r0 * w + c0) * bpe(type);
                    enc.channels[c].user_pixel_stride = bpe(type);
                    enc.channels[c].user_line_stride = w * bpe(type);
                    enc.channels[c].user_data_type = (uint16_t)type;
                    enc.channels[c].user_bytes_per_element = (int16_t)bpe(type);
                }
                if ((rv = exr_encoding_choose_default_routines(ctx, part, &enc)) ||
                    (rv = exr_encoding_run(ctx, part, &enc)))
                    return die("encode", rv);
            }
    }
    exr_encoding_destroy(ctx, &enc);
    if ((rv = exr_finish(&ctx)))
        return die("finish", rv);
    for (c = 0; c < nch; c++)
        free(planes[c]);
    free(z);
    return 0;
}

static int dump(int argc, char **argv)
{
    exr_context_t ctx;
    exr_decode_pipeline_t dec;
    exr_attr_box2i_t dw;
    exr_storage_t st;
    exr_result_t rv;
    const exr_attr_chlist_t *cl;
    int w, h, c, want = -1, started = 0;
    float *all, *scratch;
    FILE *f;
    if (argc != 5)
        return 1;
    if ((rv = exr_start_read(&ctx, argv[2], NULL)))
        return die("start_read", rv);
    exr_get_storage(ctx, 0, &st);
    exr_get_data_window(ctx, 0, &dw);
    exr_get_channels(ctx, 0, &cl);
    for (c = 0; c < cl->num_channels; c++)
        if (!strcmp(cl->entries[c].name.str, argv[3]))
            want = c;
    if (want < 0) {
        fprintf(stderr, "vt-exr-tool: no channel %s\n", argv[3]);
        return 2;
    }
    w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    all = malloc((size_t)w * h * 4);
    scratch = malloc((size_t)w * h * 4); /* every other channel goes here */
    memset(&dec, 0, sizeof dec);
    {
        int32_t lpc = 1, ntx = 1, nty, tx, ty;
        uint32_t tw = 0, th = 0;
        if (st == EXR_STORAGE_TILED) {
            exr_tile_level_mode_t lm;
            exr_tile_round_mode_t rm;
            exr_get_tile_descriptor(ctx, 0, &tw, &th, &lm, &rm);
            ntx = (w + (int)tw - 1) / (int)tw, nty = (h + (int)th - 1) / (int)th;
        } else {
            exr_get_scanlines_per_chunk(ctx, 0, &lpc);
            nty = (h + lpc - 1) / lpc;
        }
        for (ty = 0; ty < nty; ty++)
            for (tx = 0; tx < ntx; tx++) {
                exr_chunk_info_t ci;
                size_t r0, c0;
                rv = st == EXR_STORAGE_TILED
                         ? exr_read_tile_chunk_info(ctx, 0, tx, ty, 0, 0, &ci)
                         : exr_read_scanline_chunk_info(ctx, 0, dw.min.y + ty * lpc, &ci);
                if (!rv)
                    rv = started ? exr_decoding_update(ctx, 0, &ci, &dec)
                                 : exr_decoding_initialize(ctx, 0, &ci, &dec);
                if (rv)
                    return die("chunk", rv);
                started = 1;
                r0 = st == EXR_STORAGE_TILED ? (size_t)ty * th : (size_t)(ci.start_y - dw.min.y);
                c0 = st == EXR_STORAGE_TILED ? (size_t)tx * tw : 0;
                for (c = 0; c < dec.channel_count; c++) {
                    dec.channels[c].decode_to_ptr =
                        c == want ? (uint8_t *)(all + r0 * w + c0) : (uint8_t *)scratch;
                    dec.channels[c].user_pixel_stride = 4;
                    dec.channels[c].user_line_stride = 4 * w;
                    dec.channels[c].user_data_type = EXR_PIXEL_FLOAT;
                    dec.channels[c].user_bytes_per_element = 4;
                }
                if ((rv = exr_decoding_choose_default_routines(ctx, 0, &dec)) ||
                    (rv = exr_decoding_run(ctx, 0, &dec)))
                    return die("decode", rv);
            }
    }
    exr_decoding_destroy(ctx, &dec);
    exr_finish(&ctx);
    f = fopen(argv[4], "wb");
    if (!f || fwrite(all, 4, (size_t)w * h, f) != (size_t)w * h || fclose(f))
        return 2;
    printf("%d %d %d %d\n", w, h, dw.min.x, dw.min.y);
    free(all), free(scratch);
    return 0;
}

int main(int argc, char **argv)
{
    int r = 1;
    if (argc > 1 && !strcmp(argv[1], "make"))
        r = make(argc, argv);
    else if (argc > 1 && !strcmp(argv[1], "dump"))
        r = dump(argc, argv);
    if (r == 1)
        fprintf(stderr, "usage: vt-exr-tool make IN.f32 W H OUT.exr [options] | dump IN.exr "
                        "CHANNEL OUT.f32\n");
    return r;
}
