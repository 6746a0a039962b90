/*
 * consumer.c - a program outside the project, built against an installed voroterra
 * (tests/install/install_test.sh builds it through find_package and through
 * pkg-config).  It uses only the public API: an exact triangulation of a point set,
 * the hierarchy of a small terrain, its progressive stream, and the stream decoded
 * byte by byte, whose reconstruction must equal the encoder's bit for bit; then one
 * call into each optional format (OpenEXR, GeographicLib, VTK, libpng), which must work
 * when vt_io_features() lists it and fail with VT_E_UNSUPPORTED when it does not - so a
 * static library's dependencies are all linked and loaded.
 *   consumer DIR    (DIR: where the VTK call may write a file)
 * Prints one line and exits 0 when everything holds, 1 otherwise.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <voroterra.h>
#include <voroterra/geo.h>
#include <voroterra/vtk.h>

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
    snprintf(want, sizeof want, "%d.%d.%d", VT_VERSION_MAJOR, VT_VERSION_MINOR, VT_VERSION_PATCH);
    if (vt_version_number() != VT_VERSION_NUMBER || strcmp(vt_version_string(), want)) {
        fprintf(stderr, "consumer: header version %s, library %s\n", want, vt_version_string());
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

/* 1 when the space-separated feature list names `f` */
static int has_feature(const char *list, const char *f)
{
    size_t n = strlen(f);
    const char *p;
    for (p = strstr(list, f); p; p = strstr(p + 1, f))
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == 0))
            return 1;
    return 0;
}

/* st must be VT_OK with the feature, VT_E_UNSUPPORTED without it */
static int expect_feature(const char *f, int on, int st, int ok, const char *err)
{
    if (on ? st == VT_OK && ok : st == VT_E_UNSUPPORTED)
        return 0;
    fprintf(stderr, "consumer: %s (%s in this build): %s, %s\n", f, on ? "on" : "off",
            vt_strerror(st), err);
    return 1;
}

static int check_formats(const char *dir, const char *features)
{
    static const float z[4 * 3] = { 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12 };
    static const uint8_t rgb[2 * 2 * 3] = { 255, 0, 0, 0, 255, 0, 0, 0, 255, 9, 9, 9 };
    static const double xyz[3 * 3] = { 0, 0, 0, 1, 0, 0, 0, 1, 0 };
    static const uint32_t tri[3] = { 0, 1, 2 };
    const char *names[1] = { "Z" };
    const float *channels[1] = { z };
    struct vt_exr_image img;
    struct vt_vtk_mesh mesh;
    char err[256] = "", path[4096];
    uint8_t *bytes = NULL;
    size_t len = 0;
    double metres = 0;
    int st, on, bad = 0;
    FILE *f;

    memset(&img, 0, sizeof img);
    img.w = 4, img.h = 3, img.nchannels = 1, img.names = names, img.channels = channels;
    on = has_feature(features, "exr");
    st = vt_io_encode_exr(&img, &bytes, &len, err, sizeof err);
    bad |= expect_feature("exr", on, st, len > 4 && !memcmp(bytes, "\x76\x2f\x31\x01", 4), err);
    free(bytes), bytes = NULL, len = 0;

    on = has_feature(features, "png");
    st = vt_io_encode_png(2, 2, 3, rgb, 6, &bytes, &len, err, sizeof err);
    bad |= expect_feature("png", on, st, len > 8 && !memcmp(bytes, "\x89PNG", 4), err);
    free(bytes), bytes = NULL;

    /* one degree of the equator's meridian: 110574.389 m on WGS84 */
    on = has_feature(features, "geographiclib");
    st = vt_geo_distance(0, 0, 0, 1, &metres, err, sizeof err);
    bad |= expect_feature("geographiclib", on, st, fabs(metres - 110574.389) < 0.01, err);
    if (vt_geo_available() != on) {
        fprintf(stderr, "consumer: vt_geo_available() disagrees with vt_io_features()\n");
        bad = 1;
    }

    memset(&mesh, 0, sizeof mesh);
    mesh.npoints = 3, mesh.xyz = xyz, mesh.ncells = 1, mesh.cell_type = VT_VTK_TRIANGLE;
    mesh.cell_size = 3, mesh.conn = tri;
    on = has_feature(features, "vtk");
    snprintf(path, sizeof path, "%s/consumer.vtp", dir);
    st = vt_vtk_write_polydata(path, &mesh, err, sizeof err);
    f = fopen(path, "rb");
    bad |= expect_feature("vtk", on, st, f != NULL, err);
    if (f)
        fclose(f);
    remove(path);
    return bad;
}

int main(int argc, char **argv)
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

    if (argc != 2) {
        fprintf(stderr, "usage: consumer DIR\n");
        return 1;
    }
    if (check_version() || check_delaunay(&ntri) || check_formats(argv[1], vt_io_features()))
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
    /* closed loop: the decoded output has the errors the encoder measured, to the
     * documented rounding bound of grid encodings (hierarchy.h) */
    for (i = 0; i < (size_t)W * H; i++) {
        double e = (double)z[i] - rec[i], want = vt_hierarchy_error(h, i);
        double tol =
            ldexp(fabs(info.zmin) > fabs(info.zmax) ? fabs(info.zmin) : fabs(info.zmax), -36) +
            ldexp(info.amplitude, -36);
        if (!(fabs(e - want) <= tol)) {
            fprintf(stderr, "consumer: sample %zu: decoded error %.17g, encoder's %.17g\n", i, e,
                    want);
            goto out_free_decoder;
        }
    }
    printf("consumer ok: voroterra %s, %zu triangles, %zu tiles in %zu levels, %zu bytes, "
           "E2 %.3f %%; formats: %s\n",
           vt_version_string(), ntri, info.tiles, nlev, len, info.l2_pct,
           *vt_io_features() ? vt_io_features() : "none");
    bad = 0;

out_free_decoder:
    vt_decoder_destroy(d);
out_free_stream:
    free(stream);
out_free_hierarchy:
    vt_hierarchy_destroy(h);
    return bad;
}
