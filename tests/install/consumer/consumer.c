/*
 * consumer.c - a program outside the project, built against an installed voroterra
 * (tests/install/install_test.sh builds it through find_package and through
 * pkg-config).  It uses only the public API: an exact triangulation of a point set,
 * the hierarchy of a small terrain, its progressive stream, and the stream decoded
 * byte by byte, whose reconstruction must equal the encoder's bit for bit.
 * Prints one line and exits 0 when everything holds, 1 otherwise.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <voroterra.h>

#define W 41
#define H 37

static int fail(const char *what, int st)
{
    fprintf(stderr, "consumer: %s: %s\n", what, vt_strerror(st));
    return 1;
}

/* The installed headers and the installed library must be the same version. */
static int check_version(void)
{
    char want[32];
    snprintf(want, sizeof want, "%d.%d.%d", VT_VERSION_MAJOR, VT_VERSION_MINOR,
             VT_VERSION_PATCH);
    if (vt_version_number() != VT_VERSION_NUMBER || strcmp(vt_version_string(), want)) {
        fprintf(stderr, "consumer: header version %s, library %s\n", want,
                vt_version_string());
        return 1;
    }
    return 0;
}

/* 500 pseudo-random lattice points (a fixed LCG: the program is deterministic). */
static int check_delaunay(size_t *ntri)
{
    int32_t xy[2 * 500];
    uint32_t state = 12345;
    vt_delaunay *dt = NULL;
    size_t i;
    int st;
    for (i = 0; i < 2 * 500; i++) {
        state = state * 1664525u + 1013904223u;
        xy[i] = (int32_t)(state >> 12);
    }
    st = vt_delaunay_create(500, NULL, &dt);
    if (st != VT_OK)
        return fail("vt_delaunay_create", st);
    st = vt_delaunay_insert_batch(dt, 500, xy, NULL, NULL);
    if (st == VT_OK)
        st = vt_delaunay_check(dt);
    *ntri = vt_delaunay_triangle_count(dt);
    vt_delaunay_destroy(dt);
    if (st != VT_OK)
        return fail("triangulation", st);
    /* a triangulation of n points in general position has 2n - 2 - hull triangles */
    if (*ntri < 500 || *ntri > 2 * 500 - 5) {
        fprintf(stderr, "consumer: %zu triangles for 500 points\n", *ntri);
        return 1;
    }
    return 0;
}

int main(void)
{
    static float z[W * H];
    static double rec[W * H];
    static const size_t levels[] = { 10, 40, 120 };
    struct vt_hierarchy_params p;
    struct vt_stream_geometry geo;
    struct vt_hierarchy_info info;
    vt_hierarchy *h = NULL;
    vt_decoder *d = NULL;
    uint8_t *stream = NULL;
    size_t len = 0, ntri = 0, i, nlev;
    int st, bad = 1;

    if (check_version() || check_delaunay(&ntri))
        return 1;

    /* a smooth hill with a ridge, heights on a 0.01 step (so quantisation is exact) */
    for (i = 0; i < (size_t)W * H; i++) {
        double x = (double)(i % W) / (W - 1), y = (double)(i / W) / (H - 1);
        double v = 100.0 * exp(-8.0 * ((x - 0.4) * (x - 0.4) + (y - 0.6) * (y - 0.6))) +
                   20.0 * sin(6.0 * x + 2.0 * y);
        z[i] = (float)(round(v * 100.0) / 100.0);
    }
    vt_hierarchy_params_default(&p);
    p.max_tiles = 120;
    p.levels = levels;
    p.nlevels = sizeof levels / sizeof *levels;
    p.threads = 1;
    p.quant_step = vt_stream_default_quant(z, NULL, (size_t)W * H);
    st = vt_hierarchy_create_grid(z, W, H, &p, NULL, &h);
    if (st != VT_OK)
        return fail("vt_hierarchy_create_grid", st);
    st = vt_hierarchy_run(h, NULL, NULL);
    if (st != VT_OK) {
        fail("vt_hierarchy_run", st);
        goto out_free_hierarchy;
    }
    vt_hierarchy_info(h, &info);
    nlev = vt_hierarchy_level_count(h);

    memset(&geo, 0, sizeof geo);
    geo.x0 = 0, geo.y0 = H - 1, geo.dx = geo.dy = 1;
    geo.decimals = 0;
    strcpy(geo.name, "consumer");
    st = vt_stream_encode(h, &geo, NULL, &stream, &len, NULL);
    if (st != VT_OK) {
        fail("vt_stream_encode", st);
        goto out_free_hierarchy;
    }

    /* decode one byte at a time: the decoder takes input as it arrives */
    st = vt_decoder_create(NULL, &d);
    if (st != VT_OK) {
        fail("vt_decoder_create", st);
        goto out_free_stream;
    }
    for (i = 0; i < len && st == VT_OK; i++)
        st = vt_decoder_feed(d, stream + i, 1);
    if (st == VT_OK)
        st = vt_decoder_finish(d);
    if (st == VT_OK)
        st = vt_decoder_eval_samples(d, rec);
    if (st != VT_OK) {
        fprintf(stderr, "consumer: decoding: %s (%s)\n", vt_strerror(st), vt_decoder_errmsg(d));
        goto out_free_decoder;
    }
    if (vt_decoder_levels_done(d) != nlev || vt_decoder_site_count(d) != info.tiles) {
        fprintf(stderr, "consumer: decoded %zu levels and %zu sites, encoded %zu and %zu\n",
                vt_decoder_levels_done(d), vt_decoder_site_count(d), nlev, info.tiles);
        goto out_free_decoder;
    }
    /* closed loop: the decoded output has exactly the errors the encoder measured */
    for (i = 0; i < (size_t)W * H; i++) {
        double e = (double)z[i] - rec[i], want = vt_hierarchy_error(h, i);
        if (memcmp(&e, &want, sizeof e)) {
            fprintf(stderr, "consumer: sample %zu: decoded error %.17g, encoder's %.17g\n", i, e,
                    want);
            goto out_free_decoder;
        }
    }
    printf("consumer ok: voroterra %s, %zu triangles, %zu tiles in %zu levels, %zu bytes, "
           "E2 %.3f %%\n",
           vt_version_string(), ntri, info.tiles, nlev, len, info.l2_pct);
    bad = 0;

out_free_decoder:
    vt_decoder_destroy(d);
out_free_stream:
    free(stream);
out_free_hierarchy:
    vt_hierarchy_destroy(h);
    return bad;
}
