/*
 * test_io_exr.c - OpenEXR rasters (src/io/exr.c) against files written and read here
 * with the OpenEXRCore C API itself: scanline and tiled storage, every lossless
 * compression, FLOAT/HALF/UINT channels, multi-channel files and the channel rules, a
 * data window away from (0, 0), NaN/inf as no-data, damaged and truncated files (a
 * clear error, never a crash or a success), and our writer's output read back with
 * OpenEXR (channels, types, ZIP, attributes, values).
 */
#define _POSIX_C_SOURCE 200809L
#include "test_util.h"
#include "voroterra/io.h"

#ifndef VT_HAVE_EXR
int main(void)
{
    printf("test_io_exr: skipped (this build has no OpenEXR)\n");
    return 0;
}
#else

#include <openexr.h>
#include <unistd.h>

#include "io/io_internal.h"

static char dir[64];

static const char *tpath(const char *name)
{
    static char buf[8][256];
    static int k;
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

/* float -> half bits for values a half holds exactly (the tests choose such values),
 * and the special values. */
static uint16_t to_half(double v)
{
    uint32_t u;
    float f = (float)v;
    int e;
    if (isnan(v))
        return 0x7e00;
    if (isinf(v))
        return v > 0 ? 0x7c00 : 0xfc00;
    memcpy(&u, &f, 4);
    if ((u & 0x7fffffffu) == 0)
        return (uint16_t)(u >> 16);
    e = (int)((u >> 23) & 0xff) - 127;
    if (e < -14 || e > 15 || (u & 0x1fff))
        return 0xffff; /* not exact: the test would be wrong */
    return (uint16_t)(((u >> 16) & 0x8000) | (uint32_t)(e + 15) << 10 | ((u >> 13) & 0x3ff));
}

struct tch {
    const char *name;
    exr_pixel_type_t type;
};

typedef double (*value_fn)(int ch, int x, int y);

static int bpe(exr_pixel_type_t t)
{
    return t == EXR_PIXEL_HALF ? 2 : 4;
}

/* Channel ch's values over a w x h area whose first pixel is (x0, y0), in its type. */
static uint8_t *make_plane(exr_pixel_type_t t, int ch, value_fn f, int x0, int y0, int w, int h)
{
    uint8_t *p = malloc((size_t)w * h * 4 + 1);
    int x, y;
    for (y = 0; y < h; y++)
        for (x = 0; x < w; x++) {
            double v = f(ch, x0 + x, y0 + y);
            size_t i = (size_t)y * w + x;
            if (t == EXR_PIXEL_FLOAT) {
                float fv = (float)v;
                memcpy(p + 4 * i, &fv, 4);
            } else if (t == EXR_PIXEL_HALF) {
                uint16_t hv = to_half(v);
                memcpy(p + 2 * i, &hv, 2);
            } else {
                uint32_t uv = (uint32_t)v;
                memcpy(p + 4 * i, &uv, 4);
            }
        }
    return p;
}

/* What our reader must return for a value written in type t. */
static float expect_value(exr_pixel_type_t t, double v)
{
    if (t == EXR_PIXEL_UINT)
        return (float)(uint32_t)v;
    if (!isfinite(v))
        return NAN;
    return (float)v;
}

/* Write a test file with the OpenEXR API: storage scanline or tiled (tile tw x th,
 * level mode lm), compression comp, data window dw, channels ch[nch]. */
static int write_file(const char *path, exr_storage_t storage, exr_compression_t comp,
                      exr_attr_box2i_t dw, int tw, int th, exr_tile_level_mode_t lm, int nch,
                      const struct tch *ch, value_fn f)
{
    exr_context_t ctx;
    exr_encode_pipeline_t enc;
    exr_attr_v2f_t centre = { { { 0.f, 0.f } } };
    int part, c, started = 0;
    int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    exr_result_t rv;
    memset(&enc, 0, sizeof enc);
    if ((rv = exr_start_write(&ctx, path, EXR_WRITE_FILE_DIRECTLY, NULL)) != EXR_ERR_SUCCESS)
        return rv;
    rv = exr_add_part(ctx, NULL, storage, &part);
    if (!rv)
        rv = exr_initialize_required_attr(ctx, part, &dw, &dw, 1.f, &centre, 1.f,
                                          EXR_LINEORDER_INCREASING_Y, comp);
    for (c = 0; c < nch && !rv; c++)
        rv = exr_add_channel(ctx, part, ch[c].name, ch[c].type, EXR_PERCEPTUALLY_LINEAR, 1, 1);
    if (!rv && storage == EXR_STORAGE_TILED)
        rv =
            exr_set_tile_descriptor(ctx, part, (uint32_t)tw, (uint32_t)th, lm, EXR_TILE_ROUND_DOWN);
    if (!rv)
        rv = exr_write_header(ctx);
    if (rv)
        goto out;
    if (storage == EXR_STORAGE_SCANLINE) {
        int32_t lpc;
        int y;
        uint8_t *planes[8];
        exr_get_scanlines_per_chunk(ctx, part, &lpc);
        for (c = 0; c < nch; c++)
            planes[c] = make_plane(ch[c].type, c, f, dw.min.x, dw.min.y, w, h);
        for (y = dw.min.y; y <= dw.max.y && !rv; y += lpc) {
            exr_chunk_info_t ci;
            rv = exr_write_scanline_chunk_info(ctx, part, y, &ci);
            if (!rv)
                rv = started ? exr_encoding_update(ctx, part, &ci, &enc)
                             : exr_encoding_initialize(ctx, part, &ci, &enc);
            started = 1;
            for (c = 0; c < enc.channel_count && !rv; c++) {
                int k;
                for (k = 0; k < nch; k++)
                    if (!strcmp(ch[k].name, enc.channels[c].channel_name))
                        break;
                enc.channels[c].encode_from_ptr =
                    planes[k] + (size_t)(ci.start_y - dw.min.y) * w * bpe(ch[k].type);
                enc.channels[c].user_pixel_stride = bpe(ch[k].type);
                enc.channels[c].user_line_stride = w * bpe(ch[k].type);
                enc.channels[c].user_data_type = (uint16_t)ch[k].type;
                enc.channels[c].user_bytes_per_element = (int16_t)bpe(ch[k].type);
            }
            if (!rv)
                rv = exr_encoding_choose_default_routines(ctx, part, &enc);
            if (!rv)
                rv = exr_encoding_run(ctx, part, &enc);
        }
        for (c = 0; c < nch; c++)
            free(planes[c]);
    } else {
        int32_t nlx, nly, lx, ly;
        exr_get_tile_levels(ctx, part, &nlx, &nly);
        for (ly = 0; ly < nly && !rv; ly++)
            for (lx = 0; lx < nlx && !rv; lx++) {
                int32_t lw, lh, tx, ty;
                uint8_t *planes[8];
                if (lm == EXR_TILE_MIPMAP_LEVELS && lx != ly)
                    continue;
                exr_get_level_sizes(ctx, part, lx, ly, &lw, &lh);
                for (c = 0; c < nch; c++) /* coarser levels: any values (not read) */
                    planes[c] = make_plane(ch[c].type, c, f, dw.min.x, dw.min.y, lw, lh);
                for (ty = 0; ty * th < lh && !rv; ty++)
                    for (tx = 0; tx * tw < lw && !rv; tx++) {
                        exr_chunk_info_t ci;
                        rv = exr_write_tile_chunk_info(ctx, part, tx, ty, lx, ly, &ci);
                        if (!rv)
                            rv = started ? exr_encoding_update(ctx, part, &ci, &enc)
                                         : exr_encoding_initialize(ctx, part, &ci, &enc);
                        started = 1;
                        for (c = 0; c < enc.channel_count && !rv; c++) {
                            int k;
                            for (k = 0; k < nch; k++)
                                if (!strcmp(ch[k].name, enc.channels[c].channel_name))
                                    break;
                            enc.channels[c].encode_from_ptr =
                                planes[k] +
                                ((size_t)ty * th * lw + (size_t)tx * tw) * bpe(ch[k].type);
                            enc.channels[c].user_pixel_stride = bpe(ch[k].type);
                            enc.channels[c].user_line_stride = lw * bpe(ch[k].type);
                            enc.channels[c].user_data_type = (uint16_t)ch[k].type;
                            enc.channels[c].user_bytes_per_element = (int16_t)bpe(ch[k].type);
                        }
                        if (!rv)
                            rv = exr_encoding_choose_default_routines(ctx, part, &enc);
                        if (!rv)
                            rv = exr_encoding_run(ctx, part, &enc);
                    }
                for (c = 0; c < nch; c++)
                    free(planes[c]);
            }
    }
out:
    if (started)
        exr_encoding_destroy(ctx, &enc);
    {
        exr_result_t r2 = exr_finish(&ctx);
        return rv ? rv : r2;
    }
}

/* Values: FLOAT channels get arbitrary floats, HALF ones quarter-integers below 2048,
 * UINT ones integers (some above 2^24, which round). */
static double v_smooth(int ch, int x, int y)
{
    return 100.0 * ch + 1000.0 * sin(0.1 * x) * cos(0.07 * y) + 0.001 * x * y;
}
static double v_half(int ch, int x, int y)
{
    return 0.25 * (double)(((x * 7 + y * 13 + ch * 5) % 4000) - 2000) / 2.0;
}
static double v_uint(int ch, int x, int y)
{
    return (x + y) % 5 == 0 ? 16777217.0 + x : (double)(x * 1000 + y);
}
static double v_holes(int ch, int x, int y)
{
    if ((x + 3 * y) % 11 == 0)
        return NAN;
    if ((x + 3 * y) % 17 == 0)
        return (x & 1) ? INFINITY : -INFINITY;
    return 0.5 * x - 0.25 * y;
}
/* per channel: the channel index is part of the value, so a wrong channel shows */
static double v_multi(int ch, int x, int y)
{
    return 100.0 * (ch + 1) + 0.5 * x + 0.25 * y;
}

/* Compare a grid with the values of f for channel ch of type t over window dw. */
static void check_grid(const char *what, const struct vt_grid *g, exr_attr_box2i_t dw, int ch,
                       exr_pixel_type_t t, value_fn f)
{
    uint32_t w = (uint32_t)(dw.max.x - dw.min.x + 1), h = (uint32_t)(dw.max.y - dw.min.y + 1);
    uint32_t r, c;
    size_t bad = 0, nan = 0;
    CHECK(g->w == w && g->h == h, "%s: size %ux%u, want %ux%u", what, g->w, g->h, w, h);
    if (g->w != w || g->h != h)
        return;
    for (r = 0; r < h; r++)
        for (c = 0; c < w; c++) {
            float want = expect_value(t, f(ch, dw.min.x + (int)c, dw.min.y + (int)r));
            float got = g->z[(size_t)r * w + c];
            if (isnan(want))
                nan++;
            if (!(got == want || (isnan(got) && isnan(want))))
                bad++;
        }
    CHECK(bad == 0, "%s: %zu of %u samples differ", what, bad, w * h);
    CHECK(g->nodata == nan, "%s: %zu no-data samples, want %zu", what, g->nodata, nan);
}

static exr_attr_box2i_t box(int x0, int y0, int x1, int y1)
{
    exr_attr_box2i_t b;
    b.min.x = x0, b.min.y = y0, b.max.x = x1, b.max.y = y1;
    return b;
}

static void test_scanline_types(void)
{
    static const exr_compression_t comps[] = { EXR_COMPRESSION_NONE, EXR_COMPRESSION_RLE,
                                               EXR_COMPRESSION_ZIPS, EXR_COMPRESSION_ZIP,
                                               EXR_COMPRESSION_PIZ };
    exr_attr_box2i_t dw = box(0, 0, 52, 70); /* 71 rows: the last ZIP/PIZ chunk is short */
    struct tch z = { "Z", EXR_PIXEL_FLOAT }, y = { "Y", EXR_PIXEL_HALF },
               u = { "height", EXR_PIXEL_UINT };
    struct vt_grid g;
    char err[512], what[64];
    size_t k;
    int r;
    for (k = 0; k < sizeof comps / sizeof *comps; k++) {
        const char *p = tpath("f.exr");
        snprintf(what, sizeof what, "FLOAT compression %d", (int)comps[k]);
        CHECK(write_file(p, EXR_STORAGE_SCANLINE, comps[k], dw, 0, 0, 0, 1, &z, v_smooth) == 0,
              "%s: write", what);
        r = vt_io_read_exr(p, NULL, &g, err, sizeof err);
        CHECK(r == VT_OK, "%s: %s", what, err);
        if (r == VT_OK) {
            check_grid(what, &g, dw, 0, EXR_PIXEL_FLOAT, v_smooth);
            CHECK(g.x0 == 0 && g.y0 == 0 && g.dx == 1 && g.dy == 1, "%s: geometry", what);
            CHECK(!signbit(g.y0), "%s: y0 is -0 (a stream would differ from the .f32's)", what);
            CHECK(!strcmp(g.name, "f"), "%s: name '%s'", what, g.name);
        }
        vt_io_grid_free(&g);

        snprintf(what, sizeof what, "HALF (Y) compression %d", (int)comps[k]);
        CHECK(write_file(p, EXR_STORAGE_SCANLINE, comps[k], dw, 0, 0, 0, 1, &y, v_half) == 0,
              "%s: write", what);
        r = vt_io_read_exr(p, NULL, &g, err, sizeof err);
        CHECK(r == VT_OK, "%s: %s", what, err);
        if (r == VT_OK)
            check_grid(what, &g, dw, 0, EXR_PIXEL_HALF, v_half);
        vt_io_grid_free(&g);

        snprintf(what, sizeof what, "UINT (only channel) compression %d", (int)comps[k]);
        CHECK(write_file(p, EXR_STORAGE_SCANLINE, comps[k], dw, 0, 0, 0, 1, &u, v_uint) == 0,
              "%s: write", what);
        r = vt_io_read_exr(p, NULL, &g, err, sizeof err);
        CHECK(r == VT_OK, "%s: %s", what, err);
        if (r == VT_OK)
            check_grid(what, &g, dw, 0, EXR_PIXEL_UINT, v_uint);
        vt_io_grid_free(&g);
    }
}

static void test_tiled(void)
{
    /* partial tiles on both sides; one level, and mipmaps (level 0 is read) */
    exr_attr_box2i_t dw = box(0, 0, 49, 29);
    struct tch z = { "Z", EXR_PIXEL_FLOAT }, y = { "Y", EXR_PIXEL_HALF };
    struct vt_grid g;
    char err[512];
    const char *p = tpath("t.exr");
    int r;
    CHECK(write_file(p, EXR_STORAGE_TILED, EXR_COMPRESSION_ZIP, dw, 16, 8, EXR_TILE_ONE_LEVEL, 1,
                     &z, v_smooth) == 0,
          "tiled write");
    r = vt_io_read_exr(p, NULL, &g, err, sizeof err);
    CHECK(r == VT_OK, "tiled: %s", err);
    if (r == VT_OK)
        check_grid("tiled FLOAT", &g, dw, 0, EXR_PIXEL_FLOAT, v_smooth);
    vt_io_grid_free(&g);

    CHECK(write_file(p, EXR_STORAGE_TILED, EXR_COMPRESSION_NONE, dw, 7, 5, EXR_TILE_MIPMAP_LEVELS,
                     1, &y, v_half) == 0,
          "mipmap write");
    r = vt_io_read_exr(p, NULL, &g, err, sizeof err);
    CHECK(r == VT_OK, "mipmap: %s", err);
    if (r == VT_OK)
        check_grid("tiled HALF mipmap", &g, dw, 0, EXR_PIXEL_HALF, v_half);
    vt_io_grid_free(&g);

    /* a tiled data window away from the origin */
    dw = box(-20, 33, 20, 60);
    CHECK(write_file(p, EXR_STORAGE_TILED, EXR_COMPRESSION_PIZ, dw, 32, 32, EXR_TILE_ONE_LEVEL, 1,
                     &z, v_smooth) == 0,
          "tiled offset write");
    r = vt_io_read_exr(p, NULL, &g, err, sizeof err);
    CHECK(r == VT_OK, "tiled offset: %s", err);
    if (r == VT_OK) {
        check_grid("tiled offset", &g, dw, 0, EXR_PIXEL_FLOAT, v_smooth);
        CHECK(g.x0 == -20 && g.y0 == -33, "tiled offset: origin %g %g", g.x0, g.y0);
    }
    vt_io_grid_free(&g);
}

static void test_channels(void)
{
    /* file order is alphabetical: A, Y, Z, other */
    struct tch all[4] = { { "other", EXR_PIXEL_UINT },
                          { "Z", EXR_PIXEL_FLOAT },
                          { "A", EXR_PIXEL_FLOAT },
                          { "Y", EXR_PIXEL_HALF } };
    struct tch ab[2] = { { "B", EXR_PIXEL_FLOAT }, { "A", EXR_PIXEL_FLOAT } };
    exr_attr_box2i_t dw = box(0, 0, 30, 20);
    const char *p = tpath("m.exr"), *q = tpath("ab.exr");
    struct vt_grid g;
    char err[512], names[128];
    size_t count;
    int r;
    CHECK(write_file(p, EXR_STORAGE_SCANLINE, EXR_COMPRESSION_ZIP, dw, 0, 0, 0, 4, all, v_multi) ==
              0,
          "multi write");
    r = vt_io_read_exr(p, NULL, &g, err, sizeof err);
    CHECK(r == VT_OK, "multi default: %s", err);
    if (r == VT_OK)
        check_grid("multi default = Z", &g, dw, 1, EXR_PIXEL_FLOAT, v_multi);
    vt_io_grid_free(&g);
    r = vt_io_read_exr(p, "Y", &g, err, sizeof err);
    CHECK(r == VT_OK, "multi Y: %s", err);
    if (r == VT_OK)
        check_grid("multi Y", &g, dw, 3, EXR_PIXEL_HALF, v_multi);
    vt_io_grid_free(&g);
    r = vt_io_read_exr(p, "other", &g, err, sizeof err);
    CHECK(r == VT_OK, "multi other: %s", err);
    if (r == VT_OK)
        check_grid("multi other (UINT)", &g, dw, 0, EXR_PIXEL_UINT, v_multi);
    vt_io_grid_free(&g);
    r = vt_io_read_exr(p, "A", &g, err, sizeof err);
    CHECK(r == VT_OK, "multi A: %s", err);
    if (r == VT_OK)
        check_grid("multi A", &g, dw, 2, EXR_PIXEL_FLOAT, v_multi);
    vt_io_grid_free(&g);
    r = vt_io_read_exr(p, "z", &g, err, sizeof err); /* names are case-sensitive */
    CHECK(r == VT_E_NOT_FOUND, "multi z: %d", r);
    CHECK(strstr(err, "no channel 'z'") && strstr(err, "A, Y, Z, other") && strstr(err, p),
          "message: %s", err);
    CHECK(g.z == NULL && g.w == 0, "grid left zeroed");
    r = vt_io_exr_channels(p, names, sizeof names, &count, err, sizeof err);
    CHECK(r == VT_OK && count == 4 && !strcmp(names, "A, Y, Z, other"), "channels: %d %zu '%s'", r,
          count, names);
    r = vt_io_exr_channels(p, names, 8, &count, err, sizeof err);
    CHECK(r == VT_OK && strlen(names) < 8, "channels truncated: '%s'", names);

    /* neither Z nor Y, two channels: no default */
    CHECK(write_file(q, EXR_STORAGE_SCANLINE, EXR_COMPRESSION_ZIP, dw, 0, 0, 0, 2, ab, v_multi) ==
              0,
          "ab write");
    r = vt_io_read_exr(q, NULL, &g, err, sizeof err);
    CHECK(r == VT_E_NOT_FOUND, "ab default: %d", r);
    CHECK(strstr(err, "no Z or Y channel") && strstr(err, "(A, B)") && strstr(err, "--channel"),
          "message: %s", err);
    CHECK(strchr(err, '\n') == NULL, "one line: %s", err);
    r = vt_io_read_exr(q, "B", &g, err, sizeof err);
    CHECK(r == VT_OK, "ab B: %s", err);
    if (r == VT_OK)
        check_grid("ab B", &g, dw, 0, EXR_PIXEL_FLOAT, v_multi);
    vt_io_grid_free(&g);
}

static void test_window_and_nodata(void)
{
    struct tch z = { "Z", EXR_PIXEL_FLOAT }, y = { "Y", EXR_PIXEL_HALF };
    exr_attr_box2i_t dw = box(10, -5, 47, 30);
    const char *p = tpath("w.exr");
    struct vt_grid g;
    char err[512];
    int r;
    CHECK(write_file(p, EXR_STORAGE_SCANLINE, EXR_COMPRESSION_ZIP, dw, 0, 0, 0, 1, &z, v_holes) ==
              0,
          "window write");
    r = vt_io_read_exr(p, NULL, &g, err, sizeof err);
    CHECK(r == VT_OK, "window: %s", err);
    if (r == VT_OK) {
        check_grid("window FLOAT NaN/inf", &g, dw, 0, EXR_PIXEL_FLOAT, v_holes);
        CHECK(g.nodata > 10, "no-data present: %zu", g.nodata);
        CHECK(g.x0 == 10 && g.y0 == 5 && g.dx == 1 && g.dy == 1, "origin %g %g", g.x0, g.y0);
    }
    vt_io_grid_free(&g);
    CHECK(write_file(p, EXR_STORAGE_SCANLINE, EXR_COMPRESSION_PIZ, dw, 0, 0, 0, 1, &y, v_holes) ==
              0,
          "half holes write");
    r = vt_io_read_exr(p, NULL, &g, err, sizeof err);
    CHECK(r == VT_OK, "half holes: %s", err);
    if (r == VT_OK)
        check_grid("window HALF NaN/inf", &g, dw, 0, EXR_PIXEL_HALF, v_holes);
    vt_io_grid_free(&g);
}

static uint8_t *read_bytes(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    uint8_t *b;
    long n;
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    b = malloc((size_t)n + 1);
    *len = fread(b, 1, (size_t)n, f);
    fclose(f);
    return b;
}

static void write_bytes(const char *path, const uint8_t *b, size_t len)
{
    FILE *f = fopen(path, "wb");
    fwrite(b, 1, len, f);
    fclose(f);
}

static int known_failure(int r)
{
    return r == VT_E_CORRUPT || r == VT_E_NOMEM || r == VT_E_UNSUPPORTED || r == VT_E_NOT_FOUND ||
           r == VT_E_INVALID;
}

static void test_damage(void)
{
    struct tch z[2] = { { "Z", EXR_PIXEL_FLOAT }, { "Y", EXR_PIXEL_HALF } };
    exr_attr_box2i_t dw = box(0, 0, 40, 40);
    const char *p = tpath("good.exr"), *q = tpath("bad.exr");
    uint8_t *b, *d;
    size_t len, cut, i, fails, ok, silent;
    struct vt_grid g;
    char err[512];
    int r, storage;
    for (storage = 0; storage < 2; storage++) {
        if (storage == 0)
            write_file(p, EXR_STORAGE_SCANLINE, EXR_COMPRESSION_ZIP, dw, 0, 0, 0, 2, z, v_half);
        else
            write_file(p, EXR_STORAGE_TILED, EXR_COMPRESSION_ZIP, dw, 16, 16, EXR_TILE_ONE_LEVEL, 2,
                       z, v_half);
        b = read_bytes(p, &len);
        CHECK(b && len > 100, "read back the file");
        if (!b)
            return;
        /* every truncation fails, with a one-line message that names the file (from
         * memory: the same code as from a file, without ten thousand file writes) */
        ok = fails = silent = 0;
        for (cut = 0; cut < len; cut++) {
            err[0] = 0;
            r = vt__io_read_exr_mem("cut.exr", b, cut, NULL, &g, err, sizeof err);
            if (r == VT_OK)
                ok++;
            else if (!known_failure(r) || strncmp(err, "cut.exr: ", 9) || strchr(err, '\n'))
                fails++;
            vt_io_grid_free(&g);
        }
        CHECK(ok == 0, "storage %d: %zu truncations read as complete", storage, ok);
        CHECK(fails == 0, "storage %d: %zu truncations gave a bad status or message", storage,
              fails);
        write_bytes(q, b, len / 2);
        r = vt_io_read_exr(q, NULL, &g, err, sizeof err);
        CHECK(r == VT_E_CORRUPT && strstr(err, "truncated") && !strncmp(err, q, strlen(q)),
              "half file: %d %s", r, err);
        /* flip each byte: never a crash; a failure always explains itself.  A flip in
         * the compressed data may still decode (zlib has no checksum per chunk for
         * OpenEXR's use), so successes are allowed, but not with a wrong size. */
        d = malloc(len);
        ok = fails = 0;
        for (i = 0; i < len; i++) {
            memcpy(d, b, len);
            d[i] ^= (uint8_t)(0x5a + i);
            err[0] = 0;
            r = vt__io_read_exr_mem("flip.exr", d, len, NULL, &g, err, sizeof err);
            if (r == VT_OK) {
                ok++;
                if (g.w * (size_t)g.h > 41 * 41 * 64)
                    silent++;
            } else if (!known_failure(r) || strncmp(err, "flip.exr: ", 10) || strchr(err, '\n')) {
                fails++;
            }
            vt_io_grid_free(&g);
        }
        CHECK(fails == 0, "storage %d: %zu flips gave a bad status or message", storage, fails);
        CHECK(silent == 0, "storage %d: %zu flips read as an absurd size", storage, silent);
        CHECK(ok < len / 2, "storage %d: most flips must fail (%zu of %zu read)", storage, ok, len);
        free(d);
        /* the magic number */
        b[0] ^= 1;
        write_bytes(q, b, len);
        r = vt_io_read_exr(q, NULL, &g, err, sizeof err);
        CHECK(r == VT_E_CORRUPT && strstr(err, "not an OpenEXR file"), "magic: %d %s", r, err);
        free(b);
    }
    /* not a file, not an EXR */
    r = vt_io_read_exr(tpath("missing.exr"), NULL, &g, err, sizeof err);
    CHECK(r == VT_E_IO && strstr(err, "missing.exr"), "missing: %d %s", r, err);
    write_bytes(q, (const uint8_t *)"hello\n", 6);
    r = vt_io_read_exr(q, NULL, &g, err, sizeof err);
    CHECK(r == VT_E_CORRUPT, "text: %d %s", r, err);
}

/* Patch the value of attribute name (type typ) in b[len] with val[n]. */
static int patch_attr(uint8_t *b, size_t len, const char *name, const char *typ, const void *val,
                      size_t n)
{
    size_t kl = strlen(name) + 1 + strlen(typ) + 1, i;
    for (i = 0; i + kl + 4 + n <= len; i++)
        if (!memcmp(b + i, name, strlen(name) + 1) &&
            !memcmp(b + i + strlen(name) + 1, typ, strlen(typ) + 1)) {
            memcpy(b + i + kl + 4, val, n);
            return 0;
        }
    return -1;
}

/* Decompression bombs: a few hundred bytes declaring a 2 GiB tile or a 256 MiB chunk are
 * refused before OpenEXR or the reader allocates anything (issue found by fuzz_raster:
 * a 7.5 GB malloc inside exr_decoding_run). */
static void test_bombs(void)
{
    struct tch y = { "Y", EXR_PIXEL_HALF }, z = { "Z", EXR_PIXEL_FLOAT };
    const char *p = tpath("bomb.exr");
    int32_t win[4] = { 0, 0, 32767, 32767 }, line[4] = { 0, 0, 4194303, 15 };
    uint32_t tile[2] = { 32768, 32768 };
    struct vt_grid g;
    uint8_t *b;
    size_t len;
    char err[512];
    int r;
    write_file(p, EXR_STORAGE_TILED, EXR_COMPRESSION_ZIP, box(0, 0, 8, 6), 4, 4, EXR_TILE_ONE_LEVEL,
               1, &y, v_half);
    b = read_bytes(p, &len);
    CHECK(b && !patch_attr(b, len, "dataWindow", "box2i", win, sizeof win) &&
              !patch_attr(b, len, "tiles", "tiledesc", tile, sizeof tile),
          "patch the tiled file");
    r = vt__io_read_exr_mem("bomb.exr", b, len, NULL, &g, err, sizeof err);
    CHECK(r == VT_E_CORRUPT && strstr(err, "implausible OpenEXR tile (0, 0)"), "tile bomb: %d %s",
          r, err);
    free(b);
    write_file(p, EXR_STORAGE_SCANLINE, EXR_COMPRESSION_ZIP, box(0, 0, 8, 15), 0, 0, 0, 1, &z,
               v_smooth);
    b = read_bytes(p, &len);
    CHECK(b && !patch_attr(b, len, "dataWindow", "box2i", line, sizeof line), "patch scanline");
    r = vt__io_read_exr_mem("bomb.exr", b, len, NULL, &g, err, sizeof err);
    CHECK(r == VT_E_CORRUPT && strstr(err, "implausible OpenEXR chunk at scanline 0"),
          "chunk bomb: %d %s", r, err);
    free(b);
}

/* ---- our writer, read back with OpenEXR ------------------------------------------- */

static void test_writer(void)
{
    const uint32_t W = 45, H = 37;
    float *z = malloc(W * H * sizeof *z), *e = malloc(W * H * sizeof *e),
          *t = malloc(W * H * sizeof *t);
    const char *names[3] = { "Z", "error", "tile" };
    const float *chans[3] = { z, e, t };
    struct vt_exr_attr attrs[6] = {
        { "voroterra.level", VT_EXR_ATTR_INT, 3, 0, NULL },
        { "voroterra.linf", VT_EXR_ATTR_DOUBLE, 0, 0.125, NULL },
        { "voroterra.georef", VT_EXR_ATTR_STRING, 0, 0, "crs=utm:33n\nk=v" },
        { "voroterra.x0", VT_EXR_ATTR_DOUBLE, 0, 500000.5, NULL },
        { "voroterra.y0", VT_EXR_ATTR_DOUBLE, 0, 4100000.25, NULL },
        { "voroterra.dx", VT_EXR_ATTR_DOUBLE, 0, 30, NULL },
    };
    struct vt_exr_attr dy = { "voroterra.dy", VT_EXR_ATTR_DOUBLE, 0, 0, NULL };
    struct vt_exr_attr all[7];
    struct vt_exr_image img;
    const char *p = tpath("ours.exr");
    exr_context_t ctx;
    const exr_attr_chlist_t *cl;
    exr_compression_t comp;
    exr_attr_box2i_t dw;
    exr_storage_t st;
    int32_t iv, slen, np;
    double dv;
    const char *sv;
    size_t i, bad = 0;
    struct vt_grid g;
    char err[512];
    int r, c;
    uint8_t *bytes;
    size_t blen;

    for (i = 0; i < W * H; i++) {
        z[i] = (float)(1000 + 0.1 * (double)i);
        e[i] = (float)((double)(i % 7) - 3.0) * 0.01f;
        t[i] = (float)(i / 50);
    }
    z[5] = NAN, e[5] = NAN, t[5] = NAN;
    memcpy(all, attrs, sizeof attrs);
    dy.d = 30;
    all[6] = dy;
    memset(&img, 0, sizeof img);
    img.w = W, img.h = H, img.x_min = 0, img.y_min = 0;
    img.nchannels = 3, img.names = names, img.channels = chans;
    img.nattrs = 7, img.attrs = all;
    r = vt_io_write_exr(p, &img, err, sizeof err);
    CHECK(r == VT_OK, "write: %s", err);
    if (r != VT_OK)
        goto out;
    CHECK(exr_start_read(&ctx, p, NULL) == EXR_ERR_SUCCESS, "OpenEXR opens our file");
    CHECK(exr_get_count(ctx, &np) == 0 && np == 1, "one part");
    CHECK(exr_get_storage(ctx, 0, &st) == 0 && st == EXR_STORAGE_SCANLINE, "scanline");
    CHECK(exr_get_compression(ctx, 0, &comp) == 0 && comp == EXR_COMPRESSION_ZIP, "ZIP");
    CHECK(exr_get_data_window(ctx, 0, &dw) == 0 && dw.min.x == 0 && dw.min.y == 0 &&
              dw.max.x == (int)W - 1 && dw.max.y == (int)H - 1,
          "data window");
    CHECK(exr_get_channels(ctx, 0, &cl) == 0 && cl->num_channels == 3, "3 channels");
    for (c = 0; c < cl->num_channels; c++)
        CHECK(cl->entries[c].pixel_type == EXR_PIXEL_FLOAT, "channel %s FLOAT",
              cl->entries[c].name.str);
    CHECK(!strcmp(cl->entries[0].name.str, "Z") && !strcmp(cl->entries[1].name.str, "error") &&
              !strcmp(cl->entries[2].name.str, "tile"),
          "channel names");
    CHECK(exr_attr_get_int(ctx, 0, "voroterra.level", &iv) == 0 && iv == 3, "int attribute");
    CHECK(exr_attr_get_double(ctx, 0, "voroterra.linf", &dv) == 0 && dv == 0.125,
          "double attribute");
    CHECK(exr_attr_get_string(ctx, 0, "voroterra.georef", &slen, &sv) == 0 &&
              slen == (int32_t)strlen("crs=utm:33n\nk=v") && !memcmp(sv, "crs=utm:33n\nk=v", slen),
          "string attribute");
    /* every channel's values, decoded by OpenEXR */
    {
        int32_t lpc, y;
        exr_decode_pipeline_t dec;
        float *outs[3];
        int started = 0;
        memset(&dec, 0, sizeof dec);
        for (c = 0; c < 3; c++)
            outs[c] = calloc(W * H, sizeof(float));
        exr_get_scanlines_per_chunk(ctx, 0, &lpc);
        CHECK(lpc == 16, "ZIP: 16 lines per chunk (%d)", lpc);
        for (y = 0; y < (int32_t)H; y += lpc) {
            exr_chunk_info_t ci;
            r = exr_read_scanline_chunk_info(ctx, 0, y, &ci);
            if (!r)
                r = started ? exr_decoding_update(ctx, 0, &ci, &dec)
                            : exr_decoding_initialize(ctx, 0, &ci, &dec);
            started = 1;
            for (c = 0; c < dec.channel_count && !r; c++) {
                dec.channels[c].decode_to_ptr = (uint8_t *)(outs[c] + (size_t)y * W);
                dec.channels[c].user_pixel_stride = 4;
                dec.channels[c].user_line_stride = (int32_t)(4 * W);
                dec.channels[c].user_data_type = EXR_PIXEL_FLOAT;
                dec.channels[c].user_bytes_per_element = 4;
            }
            if (!r)
                r = exr_decoding_choose_default_routines(ctx, 0, &dec);
            if (!r)
                r = exr_decoding_run(ctx, 0, &dec);
            CHECK(r == 0, "decode chunk at %d", y);
        }
        exr_decoding_destroy(ctx, &dec);
        for (c = 0; c < 3; c++) {
            for (i = 0; i < W * H; i++)
                if (!(outs[c][i] == chans[c][i] || (isnan(outs[c][i]) && isnan(chans[c][i]))))
                    bad++;
            free(outs[c]);
        }
        CHECK(bad == 0, "%zu values differ", bad);
    }
    exr_finish(&ctx);

    /* and with our reader: the voroterra.* geometry, channel choice */
    r = vt_io_read_exr(p, NULL, &g, err, sizeof err);
    CHECK(r == VT_OK && g.w == W && g.h == H, "read ours: %s", err);
    if (r == VT_OK) {
        CHECK(g.x0 == 500000.5 && g.y0 == 4100000.25 && g.dx == 30 && g.dy == 30,
              "geometry from attributes %g %g %g %g", g.x0, g.y0, g.dx, g.dy);
        CHECK(g.nodata == 1 && isnan(g.z[5]) && g.z[6] == z[6], "values");
    }
    vt_io_grid_free(&g);
    r = vt_io_read_exr(p, "tile", &g, err, sizeof err);
    CHECK(r == VT_OK && g.z[W * H - 1] == t[W * H - 1], "tile channel: %s", err);
    vt_io_grid_free(&g);

    /* a data window away from the origin, through our writer; deterministic bytes */
    img.x_min = -7, img.y_min = 12, img.nattrs = 0, img.attrs = NULL, img.nchannels = 1;
    r = vt_io_write_exr(p, &img, err, sizeof err);
    CHECK(r == VT_OK, "offset write: %s", err);
    r = vt_io_read_exr(p, NULL, &g, err, sizeof err);
    CHECK(r == VT_OK && g.x0 == -7 && g.y0 == -12 && g.w == W, "offset read back: %s", err);
    vt_io_grid_free(&g);
    {
        uint8_t *b2;
        size_t l2;
        r = vt_io_encode_exr(&img, &bytes, &blen, err, sizeof err);
        CHECK(r == VT_OK, "encode: %s", err);
        r = vt_io_encode_exr(&img, &b2, &l2, err, sizeof err);
        CHECK(r == VT_OK && l2 == blen && !memcmp(bytes, b2, blen), "encoding is deterministic");
        free(b2);
        free(bytes);
    }

    /* failures leave no file behind */
    {
        const char *dup[2] = { "Z", "Z" };
        const float *dd[2] = { z, z };
        const char *q = tpath("never.exr");
        img.nchannels = 2, img.names = dup, img.channels = dd;
        r = vt_io_write_exr(q, &img, err, sizeof err);
        CHECK(r == VT_E_INVALID && strstr(err, q), "duplicate channel: %d %s", r, err);
        CHECK(access(q, F_OK) != 0, "no file after a failed write");
        img.nchannels = 1, img.names = names, img.channels = chans;
        attrs[0].name = "a_name_that_is_far_too_long_for_exr";
        img.nattrs = 1, img.attrs = attrs;
        r = vt_io_write_exr(q, &img, err, sizeof err);
        CHECK(r == VT_E_INVALID && access(q, F_OK) != 0, "long attribute name: %d %s", r, err);
        img.nattrs = 0;
        r = vt_io_write_exr(tpath("no/such/dir.exr"), &img, err, sizeof err);
        CHECK(r == VT_E_IO, "unwritable: %d %s", r, err);
        img.w = 0;
        r = vt_io_write_exr(q, &img, err, sizeof err);
        CHECK(r == VT_E_INVALID && access(q, F_OK) != 0, "empty image: %d", r);
    }
out:
    free(z), free(e), free(t);
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/vt_test_exr_XXXXXX");
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    test_scanline_types();
    test_tiled();
    test_channels();
    test_window_and_nodata();
    test_damage();
    test_bombs();
    test_writer();
    {
        char cmd[128];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
        if (system(cmd) != 0)
            fprintf(stderr, "could not remove %s\n", dir);
    }
    return t_report("test_io_exr");
}
#endif
