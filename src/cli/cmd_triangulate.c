/*
 * cmd_triangulate.c - `voroterra triangulate` and `voroterra demo`: build the exact
 * Delaunay triangulation and Voronoi tiles of a point set, self-check them and print
 * statistics (text or one JSON line).
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdint.h>
#include <sys/stat.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli/cli.h"
#include "vt_datagen.h"
#include "voroterra.h"
#include "voroterra/io.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

struct stats {
    size_t points, sites, duplicates, triangles, hull;
    double build_s, check_s, tiles_s, tile_area_sum, hull_area;
    size_t memory;
    int checked, tiled;
};

static double rel_err(const struct stats *s)
{
    return s->hull_area > 0 ? (s->tile_area_sum - s->hull_area) / s->hull_area : 0.0;
}

static void print_stats(const char *what, const struct stats *s, int json)
{
    double bps = (double)s->memory / (double)(s->sites ? s->sites : 1);
    if (json) {
        printf("{\"input\":\"%s\",\"points\":%zu,\"sites\":%zu,\"duplicates_merged\":%zu,"
               "\"triangles\":%zu,\"hull_sites\":%zu,\"build_seconds\":%.6f,"
               "\"bytes_per_site\":%.1f,\"check\":\"%s\"",
               what, s->points, s->sites, s->duplicates, s->triangles, s->hull, s->build_s, bps,
               s->checked ? "ok" : "skipped");
        if (s->tiled)
            printf(",\"tile_area_sum\":%.17g,\"hull_area\":%.17g,\"tile_area_rel_error\":%.3g",
                   s->tile_area_sum, s->hull_area, rel_err(s));
        printf("}\n");
        return;
    }
    printf("input              %s\n", what);
    printf("points             %zu\n", s->points);
    printf("sites              %zu (duplicate points merged: %zu)\n", s->sites, s->duplicates);
    printf("triangles          %zu (2n-2-h = %zu)\n", s->triangles,
           s->sites >= 3 ? 2 * s->sites - 2 - s->hull : 0);
    printf("hull sites         %zu\n", s->hull);
    printf("build              %.3f s, %.1f bytes/site\n", s->build_s, bps);
    if (s->checked)
        printf("self-check         ok (%.3f s): twins, orientation, hull, Euler, empty circles\n",
               s->check_s);
    if (s->tiled)
        printf("voronoi tiles      area sum %.6f = hull area %.6f (rel. error %.2g), %.3f s\n",
               s->tile_area_sum, s->hull_area, rel_err(s), s->tiles_s);
}

/* Triangulate xy[2n]; returns an exit code. */
static int run(const char *cmd, const char *what, const int32_t *xy, size_t n, int incremental,
               int check, int tiles, int json)
{
    vt_delaunay *dt = NULL;
    struct stats s;
    double t0;
    int r, code = VT_EXIT_OK;
    size_t i;

    memset(&s, 0, sizeof s);
    s.points = n;
    r = vt_delaunay_create(n, NULL, &dt);
    if (r != VT_OK)
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s", vt_strerror(r));
    t0 = now();
    if (incremental) {
        uint32_t prev = VT_NO_SITE, id;
        for (i = 0; i < n; i++) {
            r = vt_delaunay_insert(dt, xy[2 * i], xy[2 * i + 1], prev, &id);
            if (r == VT_E_DUPLICATE) {
                s.duplicates++;
                r = VT_OK;
                continue;
            }
            if (r != VT_OK)
                break;
            prev = id;
        }
    } else {
        r = vt_delaunay_insert_batch(dt, n, xy, NULL, &s.duplicates);
    }
    s.build_s = now() - t0;
    if (r != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %s", vt_strerror(r), vt_delaunay_errmsg(dt));
        goto out;
    }
    if (!vt_delaunay_is_2d(dt)) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: all %zu distinct points are collinear",
                           vt_strerror(VT_E_DEGENERATE), vt_delaunay_site_count(dt));
        goto out;
    }
    s.sites = vt_delaunay_site_count(dt);
    s.triangles = vt_delaunay_triangle_count(dt);
    vt_delaunay_hull(dt, NULL, 0, &s.hull);
    s.memory = vt_delaunay_memory(dt);
    if (check) {
        t0 = now();
        r = vt_delaunay_check(dt);
        s.check_s = now() - t0;
        if (r != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "self-check failed: %s", vt_delaunay_errmsg(dt));
            goto out;
        }
        s.checked = 1;
    }
    if (tiles) {
        vt_voronoi *vor;
        t0 = now();
        r = vt_voronoi_create(dt, NULL, &vor);
        if (r != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "voronoi: %s", vt_strerror(r));
            goto out;
        }
        for (i = 0; i < s.sites; i++) {
            double a;
            size_t nv;
            vt_voronoi_cell(vor, (uint32_t)i, NULL, 0, &nv, &a);
            s.tile_area_sum += a;
        }
        s.hull_area = vt_voronoi_hull_area(vor);
        s.tiles_s = now() - t0;
        s.tiled = 1;
        vt_voronoi_destroy(vor);
    }
    print_stats(what, &s, json);
out:
    vt_delaunay_destroy(dt);
    return code;
}

static uint64_t splitmix(uint64_t *st)
{
    uint64_t z = (*st += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static void triangulate_usage(FILE *f)
{
    fprintf(f, "usage: voroterra triangulate (--random N | --grid WxH) [options]\n"
               "\n"
               "Build the exact, canonical Delaunay triangulation of a generated point set on\n"
               "the integer lattice, run the self-check and print statistics.\n"
               "\n"
               "  --random N      N uniform random lattice points (N in [3, 100000000])\n"
               "  --grid WxH      the W x H grid of lattice points (cocircular everywhere)\n"
               "  --seed S        random seed (default 1)\n"
               "  --extent E      random points lie in [0, E)^2 (default 1073741824 = 2^30)\n"
               "  --incremental   insert one point at a time in input order, each with the\n"
               "                  previous site as hint (default: batch, BRIO/Hilbert order)\n"
               "  --no-check      skip the self-check\n"
               "  --tiles         also build every Voronoi tile clipped to the hull and\n"
               "                  compare the sum of their areas with the hull area\n"
               "  --json          one JSON line instead of text\n");
}

int vt_cmd_triangulate(int argc, char **argv)
{
    const char *cmd = "triangulate";
    unsigned long long n = 0, seed = 1, extent = 1ull << 30;
    unsigned long w = 0, h = 0;
    int incremental = 0, check = 1, tiles = 0, json = 0, a, code;
    int32_t *xy;
    char what[96];
    size_t i;

    for (a = 1; a < argc; a++) {
        const char *o = argv[a], *v = a + 1 < argc ? argv[a + 1] : NULL;
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) {
            triangulate_usage(stdout);
            return VT_EXIT_OK;
        } else if (!strcmp(o, "--random")) {
            if (vt_cli_parse_size(v, 3, 100000000, &n))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--random needs a count in [3, 100000000]");
            a++;
        } else if (!strcmp(o, "--grid")) {
            if (vt_cli_parse_wxh(v, 20000, &w, &h) || w * h < 3)
                return vt_cli_fail(VT_EXIT_USAGE, cmd,
                                   "--grid needs WxH with W, H in [1, 20000] and W*H >= 3");
            a++;
        } else if (!strcmp(o, "--seed")) {
            if (vt_cli_parse_size(v, 0, UINT64_MAX, &seed))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--seed needs a non-negative integer");
            a++;
        } else if (!strcmp(o, "--extent")) {
            if (vt_cli_parse_size(v, 2, 1ull << 30, &extent))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--extent needs an integer in [2, 2^30]");
            a++;
        } else if (!strcmp(o, "--incremental")) {
            incremental = 1;
        } else if (!strcmp(o, "--no-check")) {
            check = 0;
        } else if (!strcmp(o, "--tiles")) {
            tiles = 1;
        } else if (!strcmp(o, "--json")) {
            json = 1;
        } else {
            vt_cli_fail(VT_EXIT_USAGE, cmd, "unknown option '%s'", o);
            triangulate_usage(stderr);
            return VT_EXIT_USAGE;
        }
    }
    if ((n == 0) == (w == 0))
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "give exactly one of --random N and --grid WxH");
    if (w)
        n = (unsigned long long)w * h;
    xy = malloc(2 * (size_t)n * sizeof *xy);
    if (!xy)
        return vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory for %llu points", n);
    if (w) {
        size_t k = 0, r, c;
        for (r = 0; r < h; r++)
            for (c = 0; c < w; c++, k++)
                xy[2 * k] = (int32_t)c, xy[2 * k + 1] = (int32_t)r;
        snprintf(what, sizeof what, "grid %lux%lu", w, h);
    } else {
        uint64_t st = seed;
        for (i = 0; i < n; i++) {
            xy[2 * i] = (int32_t)(splitmix(&st) % extent);
            xy[2 * i + 1] = (int32_t)(splitmix(&st) % extent);
        }
        snprintf(what, sizeof what, "random %llu seed %llu", n, seed);
    }
    code = run(cmd, what, xy, (size_t)n, incremental, check, tiles, json);
    free(xy);
    return code;
}

static void demo_usage(FILE *f)
{
    fprintf(f, "usage: voroterra demo [--out DIR] [--json]\n"
               "\n"
               "The main job on the embedded default input (a synthetic Crater Lake analogue,\n"
               "336 x 459 grid, from data-gen; no files needed):\n"
               "  1. triangulate its sample positions with the exact Delaunay core, self-check\n"
               "     it and build every Voronoi tile;\n"
               "  2. write it to DIR/caldera.f32 + .json (default DIR: demo-out) and run\n"
               "       voroterra compress DIR/caldera.f32 -o DIR/caldera.vtz --tiles 2000\n"
               "       voroterra report DIR/caldera.vtz --against DIR/caldera.f32\n"
               "       voroterra decode DIR/caldera.vtz -o DIR/caldera-decoded.f32\n"
               "     printing the error table per level with the stream's sizes, its\n"
               "     independent re-check, and the decoded raster.\n"
               "--json prints only step 1, as JSON.\n");
}

/* Run one of the tool's own commands, showing its command line first. */
static int demo_step(int (*fn)(int, char **), int argc, char **argv)
{
    int i;
    printf("\n$ voroterra");
    for (i = 0; i < argc; i++)
        printf(" %s", argv[i]);
    printf("\n");
    fflush(stdout);
    return fn(argc, argv);
}

int vt_cmd_demo(int argc, char **argv)
{
    const char *cmd = "demo";
    float *z = NULL;
    uint32_t w, h, r, c;
    int32_t *xy;
    int json = 0, a, code;
    size_t k = 0;
    double zmin = 1e300, zmax = -1e300;
    char what[128];
    const char *dir = "demo-out";

    for (a = 1; a < argc; a++) {
        if (!strcmp(argv[a], "--help") || !strcmp(argv[a], "-h")) {
            demo_usage(stdout);
            return VT_EXIT_OK;
        } else if (!strcmp(argv[a], "--json")) {
            json = 1;
        } else if (!strcmp(argv[a], "--out") && a + 1 < argc) {
            dir = argv[++a];
        } else {
            vt_cli_fail(VT_EXIT_USAGE, cmd, "unknown option '%s'", argv[a]);
            demo_usage(stderr);
            return VT_EXIT_USAGE;
        }
    }
    if (vt_datagen_default_input(&z, &w, &h) != 0 || !z)
        return vt_cli_fail(VT_EXIT_DATA, cmd, "cannot generate the default input");
    xy = malloc(2 * (size_t)w * h * sizeof *xy);
    if (!xy) {
        vt_datagen_free(z);
        return vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
    }
    for (r = 0; r < h; r++)
        for (c = 0; c < w; c++, k++) {
            double v = z[(size_t)r * w + c];
            /* grid input: lattice x = column, y = row counted from the south edge */
            xy[2 * k] = (int32_t)c, xy[2 * k + 1] = (int32_t)(h - 1 - r);
            if (v < zmin)
                zmin = v;
            if (v > zmax)
                zmax = v;
        }
    snprintf(what, sizeof what, "default caldera grid %ux%u, heights %.1f..%.1f m", w, h, zmin,
             zmax);
    code = run(cmd, what, xy, k, 0, 1, 1, json);
    free(xy);
    if (code == VT_EXIT_OK && !json) {
        /* The main job: compress -> report -> decode, through the commands themselves. */
        char f32[4096], js[4096], vtz[4096], dec[4096], jsbuf[512], err[512];
        const char *paths[2];
        const void *data[2];
        size_t lens[2];
        int n;
        if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
            vt_datagen_free(z);
            return vt_cli_fail(VT_EXIT_DATA, cmd, "%s: cannot create: %s", dir, strerror(errno));
        }
        snprintf(f32, sizeof f32, "%s/caldera.f32", dir);
        snprintf(js, sizeof js, "%s/caldera.json", dir);
        snprintf(vtz, sizeof vtz, "%s/caldera.vtz", dir);
        snprintf(dec, sizeof dec, "%s/caldera-decoded.f32", dir);
        n = snprintf(jsbuf, sizeof jsbuf,
                     "{\n  \"name\": \"caldera\",\n  \"width\": %u,\n  \"height\": %u,\n"
                     "  \"dx\": 1.0,\n  \"dy\": 1.0,\n  \"x0\": 0.0,\n  \"y0\": 0.0,\n"
                     "  \"units\": \"metres\",\n  \"nodata\": \"NaN\",\n"
                     "  \"source\": \"voroterra data-gen: the embedded default input\"\n}\n",
                     w, h);
        /* little-endian float32 on disk, whatever the host order */
        {
            size_t i, nn = (size_t)w * h;
            uint8_t *b = malloc(4 * nn);
            if (!b) {
                vt_datagen_free(z);
                return vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
            }
            for (i = 0; i < nn; i++) {
                uint32_t u;
                memcpy(&u, &z[i], 4);
                b[4 * i] = (uint8_t)u, b[4 * i + 1] = (uint8_t)(u >> 8);
                b[4 * i + 2] = (uint8_t)(u >> 16), b[4 * i + 3] = (uint8_t)(u >> 24);
            }
            paths[0] = f32, data[0] = b, lens[0] = 4 * nn;
            paths[1] = js, data[1] = jsbuf, lens[1] = (size_t)n;
            n = vt_io_write_atomic_n(2, paths, data, lens, err, sizeof err);
            free(b);
            if (n != VT_OK) {
                vt_datagen_free(z);
                return vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
            }
        }
        {
            char *c1[] = { "compress", f32, "-o", vtz, "--tiles", "2000", NULL };
            char *c2[] = { "report", vtz, "--against", f32, NULL };
            char *c3[] = { "decode", vtz, "-o", dec, NULL };
            code = demo_step(vt_cmd_compress, 6, c1);
            if (code == VT_EXIT_OK)
                code = demo_step(vt_cmd_report, 4, c2);
            if (code == VT_EXIT_OK)
                code = demo_step(vt_cmd_decode, 4, c3);
            if (code == VT_EXIT_OK)
                printf("\nwrote %s (+ .json), %s, %s (+ .json)\n", f32, vtz, dec);
        }
    }
    vt_datagen_free(z);
    return code;
}
