/*
 * fuzz_mesh3.c - libFuzzer target for the 3-D core (delaunay3, voronoi3, sibson3).
 *
 * Byte 0 chooses the lattice: tiny boxes (0..3 or 0..7 per axis: cospherical,
 * coplanar and collinear configurations everywhere), 16-bit or full 20-bit coordinates
 * (the exact 128-bit paths); byte 1 the insertion mode (batch or one at a time); then
 * triples of 16-bit coordinates.  After building, both tetrahedralisations (the input
 * order and the reversed order, one at a time) must pass the self-check and be the same
 * set of tetrahedra (the symbolic perturbation makes it a function of the positions);
 * the tetrahedra's volumes and the hull-clipped Voronoi cells' volumes must sum to the
 * hull volume; Sibson coordinates must give weight 1 at the sites and, wherever a query
 * between two sites is accepted (inside or on the hull boundary), weights >= 0 summing to
 * 1 that reproduce the query (linear precision).  Any failure aborts.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "voroterra/delaunay3.h"
#include "voroterra/sibson3.h"
#include "voroterra/voronoi3.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void fail(const char *what, vt_delaunay3 *dt)
{
    fprintf(stderr, "fuzz_mesh3: %s: %s\n", what, dt ? vt_delaunay3_errmsg(dt) : "");
    abort();
}

static int cmp_tet(const void *a, const void *b)
{
    return memcmp(a, b, 4 * sizeof(uint64_t));
}

/* Canonical list of tetrahedra by positions (vertex keys sorted within each). */
static uint64_t *canon(vt_delaunay3 *dt, size_t *nt)
{
    uint32_t *t;
    uint64_t *c;
    size_t i;
    vt_delaunay3_tets(dt, NULL, 0, nt);
    t = malloc(4 * *nt * sizeof *t + 4);
    c = malloc(4 * *nt * sizeof *c + 8);
    if (!t || !c)
        abort();
    vt_delaunay3_tets(dt, t, *nt, nt);
    for (i = 0; i < *nt; i++) {
        int j, k;
        for (j = 0; j < 4; j++) {
            int32_t p[3];
            vt_delaunay3_site(dt, t[4 * i + j], p);
            c[4 * i + j] = (uint64_t)p[0] << 42 | (uint64_t)p[1] << 21 | (uint64_t)p[2];
        }
        for (j = 1; j < 4; j++) /* insertion sort of four keys */
            for (k = j; k > 0 && c[4 * i + k - 1] > c[4 * i + k]; k--) {
                uint64_t x = c[4 * i + k];
                c[4 * i + k] = c[4 * i + k - 1], c[4 * i + k - 1] = x;
            }
    }
    qsort(c, *nt, 4 * sizeof *c, cmp_tet);
    free(t);
    return c;
}

static double tet_volume(vt_delaunay3 *dt, const uint32_t *v)
{
    int32_t a[3], b[3], c[3], d[3];
    double u[3], w[3], x[3];
    int k;
    vt_delaunay3_site(dt, v[0], a), vt_delaunay3_site(dt, v[1], b);
    vt_delaunay3_site(dt, v[2], c), vt_delaunay3_site(dt, v[3], d);
    for (k = 0; k < 3; k++)
        u[k] = (double)b[k] - a[k], w[k] = (double)c[k] - a[k], x[k] = (double)d[k] - a[k];
    return (u[0] * (w[1] * x[2] - w[2] * x[1]) - u[1] * (w[0] * x[2] - w[2] * x[0]) +
            u[2] * (w[0] * x[1] - w[1] * x[0])) /
           6.0;
}

/* The geometric checks of a 3-D tetrahedralisation. */
static void check_geometry(vt_delaunay3 *a)
{
    size_t ns = vt_delaunay3_site_count(a), nt, i;
    uint32_t *t;
    vt_voronoi3 *vor;
    vt_sibson3 *s;
    double hull, sum = 0, cells = 0, scale = 0;

    vt_delaunay3_tets(a, NULL, 0, &nt);
    t = malloc(4 * nt * sizeof *t + 4);
    if (!t)
        abort();
    vt_delaunay3_tets(a, t, nt, &nt);
    for (i = 0; i < nt; i++) {
        double v = tet_volume(a, t + 4 * i);
        if (!(v > 0))
            fail("a tetrahedron without positive volume", a);
        sum += v;
    }
    free(t);
    if (vt_voronoi3_create(a, NULL, &vor) != VT_OK)
        fail("voronoi3_create", a);
    hull = vt_voronoi3_hull_volume(vor);
    if (fabs(sum - hull) > 1e-9 * hull)
        fail("tetrahedra do not fill the hull", a);
    for (i = 0; i < ns && ns <= 300; i++) {
        struct vt_cell3 cell;
        if (vt_voronoi3_cell(vor, (uint32_t)i, VT_CELL3_HULL, &cell) != VT_OK)
            fail("clipped cell", a);
        cells += cell.volume;
    }
    if (ns <= 300 && fabs(cells - hull) > 1e-7 * hull)
        fail("clipped cells do not fill the hull", a);
    vt_voronoi3_destroy(vor);

    if (vt_sibson3_create(a, NULL, &s) != VT_OK)
        abort();
    for (i = 0; i < ns; i++) {
        int32_t p[3];
        vt_delaunay3_site(a, (uint32_t)i, p);
        scale = fmax(scale, fmax(p[0], fmax(p[1], p[2])));
    }
    for (i = 0; i < ns && i < 64; i++) {
        int32_t p[3], p2[3];
        uint32_t ids[512];
        double w[512], q[3], su, l[3];
        size_t m, k, j;
        int r, e;
        vt_delaunay3_site(a, (uint32_t)i, p);
        if (vt_sibson3_coords(s, p[0], p[1], p[2], ids, w, 512, &m) != VT_OK || m != 1 ||
            ids[0] != i || w[0] != 1.0)
            fail("Sibson at a site", a);
        /* between this site and the next (inside, on a hull facet or edge, or outside for
         * a non-convex pair: every status is allowed but a failure) */
        vt_delaunay3_site(a, (uint32_t)((i + 1) % ns), p2);
        for (e = 0; e < 2; e++) {
            double f = e ? 0.25 : 0.5;
            for (k = 0; k < 3; k++)
                q[k] = (1 - f) * p[k] + f * p2[k];
            r = vt_sibson3_coords(s, q[0], q[1], q[2], ids, w, 512, &m);
            if (r == VT_E_OUTSIDE)
                continue;
            if (r != VT_OK)
                fail("Sibson between two sites", a);
            su = 0, l[0] = l[1] = l[2] = 0;
            for (j = 0; j < m; j++) {
                int32_t c[3];
                if (!(w[j] >= 0))
                    fail("negative Sibson weight", a);
                vt_delaunay3_site(a, ids[j], c);
                su += w[j];
                for (k = 0; k < 3; k++)
                    l[k] += w[j] * c[k];
            }
            if (fabs(su - 1) > 1e-9)
                fail("Sibson weights do not sum to 1", a);
            for (k = 0; k < 3; k++)
                if (fabs(l[k] - q[k]) > 1e-6 * (scale + 1)) {
                    fprintf(stderr,
                            "fuzz_mesh3: q = (%.17g, %.17g, %.17g), %zu neighbours, "
                            "reproduced with error %.3g\n",
                            q[0], q[1], q[2], m, l[k] - q[k]);
                    fail("Sibson coordinates lost linear precision", a);
                }
        }
    }
    vt_sibson3_destroy(s);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    vt_delaunay3 *a = NULL, *b = NULL;
    size_t n, i, na, nb;
    int32_t *xyz;
    int mode, lat;
    if (size < 2)
        return 0;
    lat = data[0] & 3; /* 0: 0..3, 1: 0..7, 2: 16 bits, 3: 20 bits (shifted) */
    mode = data[1] & 1;
    n = (size - 2) / 6;
    if (n > 1024)
        n = 1024;
    xyz = malloc(3 * n * sizeof *xyz + 12);
    if (!xyz)
        return 0;
    for (i = 0; i < n; i++) {
        const uint8_t *p = data + 2 + 6 * i;
        int k;
        for (k = 0; k < 3; k++) {
            uint32_t c = (uint32_t)p[2 * k] | (uint32_t)p[2 * k + 1] << 8;
            c = lat == 0 ? c & 3 : lat == 1 ? c & 7 : lat == 2 ? c : (c << 4 | (c >> 12));
            xyz[3 * i + (size_t)k] = (int32_t)(c & (uint32_t)VT_COORD3_MAX);
        }
    }
    if (vt_delaunay3_create(0, NULL, &a) != VT_OK || vt_delaunay3_create(0, NULL, &b) != VT_OK)
        abort();
    if (mode) {
        if (vt_delaunay3_insert_batch(a, n, xyz, NULL, NULL) != VT_OK)
            fail("batch", a);
    } else {
        for (i = 0; i < n; i++) {
            int r = vt_delaunay3_insert(a, xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2], VT_NO_SITE3,
                                        NULL);
            if (r != VT_OK && r != VT_E_DUPLICATE)
                fail("insert", a);
        }
    }
    for (i = n; i-- > 0;) {
        int r =
            vt_delaunay3_insert(b, xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2], VT_NO_SITE3, NULL);
        if (r != VT_OK && r != VT_E_DUPLICATE)
            fail("insert reversed", b);
    }
    if (vt_delaunay3_check(a) != VT_OK)
        fail("check", a);
    if (vt_delaunay3_check(b) != VT_OK)
        fail("check reversed", b);
    if (vt_delaunay3_site_count(a) != vt_delaunay3_site_count(b))
        fail("site counts differ", a);
    if (vt_delaunay3_is_3d(a) != vt_delaunay3_is_3d(b))
        fail("3-D in one order only", a);
    if (vt_delaunay3_is_3d(a)) {
        uint64_t *ca = canon(a, &na), *cb = canon(b, &nb);
        if (na != nb || memcmp(ca, cb, 4 * na * sizeof *ca) != 0)
            fail("insertion order changed the tetrahedralisation", a);
        free(ca), free(cb);
        check_geometry(a);
    }
    vt_delaunay3_destroy(a);
    vt_delaunay3_destroy(b);
    free(xyz);
    return 0;
}
