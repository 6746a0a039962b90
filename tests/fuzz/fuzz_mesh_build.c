/*
 * fuzz_mesh_build.c - libFuzzer target for the geometric core (mesh_build).
 *
 * The input picks the parameters and the points: byte 0 chooses the coordinate
 * scale (tiny lattices force cocircular and collinear configurations, large ones
 * exercise the 128-bit paths), byte 1 the insertion mode; then pairs of 16-bit
 * coordinates.  After building, the triangulation must pass its self-check, a
 * second build in another order must give the same triangles, and Sibson queries at
 * the sites must return the site values.  Any failure aborts, which is what a fuzzer
 * reports.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "voroterra/delaunay.h"
#include "voroterra/sibson.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void fail(const char *what, vt_delaunay *dt)
{
    fprintf(stderr, "fuzz_mesh_build: %s: %s\n", what, dt ? vt_delaunay_errmsg(dt) : "");
    abort();
}

static int cmp_tri(const void *a, const void *b)
{
    return memcmp(a, b, 3 * sizeof(int64_t));
}

/* Canonical list of triangles by positions, rotated to start at the smallest key. */
static int64_t *canon(vt_delaunay *dt, size_t *nt)
{
    uint32_t *t;
    int64_t *c;
    size_t i;
    vt_delaunay_triangles(dt, NULL, 0, nt);
    t = malloc(3 * *nt * sizeof *t + 4);
    c = malloc(3 * *nt * sizeof *c + 8);
    if (!t || !c)
        abort();
    vt_delaunay_triangles(dt, t, *nt, nt);
    for (i = 0; i < *nt; i++) {
        int64_t k[3];
        int j, m = 0;
        for (j = 0; j < 3; j++) {
            int32_t x, y;
            vt_delaunay_site(dt, t[3 * i + j], &x, &y);
            k[j] = (int64_t)x << 32 | (uint32_t)y;
        }
        for (j = 1; j < 3; j++)
            if (k[j] < k[m])
                m = j;
        for (j = 0; j < 3; j++)
            c[3 * i + j] = k[(m + j) % 3];
    }
    qsort(c, *nt, 3 * sizeof *c, cmp_tri);
    free(t);
    return c;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const int shifts[8] = { 0, 0, 1, 3, 8, 14, 16, 29 };
    vt_delaunay *a = NULL, *b = NULL;
    size_t n, i, na, nb;
    int32_t *xy;
    int shift, mode;
    if (size < 2)
        return 0;
    shift = shifts[data[0] & 7];
    mode = data[1] & 3;
    n = (size - 2) / 4;
    if (n > 4096)
        n = 4096;
    xy = malloc(2 * n * sizeof *xy + 8);
    if (!xy)
        return 0;
    for (i = 0; i < n; i++) {
        const uint8_t *p = data + 2 + 4 * i;
        uint32_t x = (uint32_t)p[0] | (uint32_t)p[1] << 8, y = (uint32_t)p[2] | (uint32_t)p[3] << 8;
        if ((data[0] & 8) && shift < 16) { /* tiny lattice: 0..15 */
            x &= 15, y &= 15;
        }
        xy[2 * i] = (int32_t)(((uint64_t)x << shift) % (VT_COORD_MAX + 1ull));
        xy[2 * i + 1] = (int32_t)(((uint64_t)y << shift) % (VT_COORD_MAX + 1ull));
    }
    if (vt_delaunay_create(0, NULL, &a) != VT_OK || vt_delaunay_create(0, NULL, &b) != VT_OK)
        abort();
    if (mode & 1) {
        if (vt_delaunay_insert_batch(a, n, xy, NULL, NULL) != VT_OK)
            fail("batch", a);
    } else {
        for (i = 0; i < n; i++) {
            int r = vt_delaunay_insert(a, xy[2 * i], xy[2 * i + 1], VT_NO_SITE, NULL);
            if (r != VT_OK && r != VT_E_DUPLICATE)
                fail("insert", a);
        }
    }
    for (i = n; i-- > 0;) { /* the other order, one at a time */
        int r = vt_delaunay_insert(b, xy[2 * i], xy[2 * i + 1], VT_NO_SITE, NULL);
        if (r != VT_OK && r != VT_E_DUPLICATE)
            fail("insert reversed", b);
    }
    if (vt_delaunay_check(a) != VT_OK)
        fail("check", a);
    if (vt_delaunay_check(b) != VT_OK)
        fail("check reversed", b);
    if (vt_delaunay_site_count(a) != vt_delaunay_site_count(b))
        fail("site counts differ", a);
    if (vt_delaunay_is_2d(a)) {
        int64_t *ca = canon(a, &na), *cb = canon(b, &nb);
        vt_sibson *s;
        double *vals;
        size_t ns = vt_delaunay_site_count(a);
        if (na != nb || memcmp(ca, cb, 3 * na * sizeof *ca) != 0)
            fail("insertion order changed the triangulation", a);
        free(ca), free(cb);
        vals = malloc(ns * sizeof *vals + 8);
        if (!vals || vt_sibson_create(a, NULL, &s) != VT_OK)
            abort();
        for (i = 0; i < ns; i++)
            vals[i] = (double)i;
        for (i = 0; i < ns && i < 64; i++) {
            int32_t x, y;
            double v;
            vt_delaunay_site(a, (uint32_t)i, &x, &y);
            if (vt_sibson_value(s, vals, 1, x, y, &v) != VT_OK || v != (double)i)
                fail("Sibson at a site", a);
            /* a point between two sites: any status but a crash; inside, weights sum 1 */
            if (i + 1 < ns) {
                int32_t x2, y2;
                uint32_t ids[256];
                double w[256], sum = 0;
                size_t nn, k;
                vt_delaunay_site(a, (uint32_t)i + 1, &x2, &y2);
                if (vt_sibson_coords(s, 0.5 * x + 0.5 * x2, 0.5 * y + 0.5 * y2, ids, w, 256, &nn) ==
                    VT_OK) {
                    for (k = 0; k < nn; k++)
                        sum += w[k];
                    if (sum < 1 - 1e-9 || sum > 1 + 1e-9)
                        fail("weights do not sum to 1", a);
                }
            }
        }
        vt_sibson_destroy(s);
        free(vals);
    }
    vt_delaunay_destroy(a);
    vt_delaunay_destroy(b);
    free(xy);
    return 0;
}
