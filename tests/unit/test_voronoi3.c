/*
 * test_voronoi3.c - 3-D Voronoi cells and Sibson coordinates: the seed's example (the
 * centre of the cube: the octahedron |x-1|+|y-1|+|z-1| <= 3/2 unclipped, a truncated
 * octahedron of 8 hexagons and 6 squares and half the cube's volume clipped), lattice
 * cells exact, clipped volumes summing to the hull volume on random, clustered, lattice
 * and cospherical inputs, cells against a brute-force construction (clipping by every
 * other site), Voronoi vertices equidistant from their tetrahedra, and Sibson's
 * coordinates: partition of unity, linear precision, f(site) = f, agreement with a
 * brute force over all sites, canonical results, outside / boundary / NaN statuses;
 * on the hull boundary the 2-D coordinates of the facet's sites (against the 2-D
 * module), the 1-D ones on polytope edges, and the limit of the interior coordinates.
 */
#include "delaunay3/poly3.h"
#include "voroterra/delaunay.h"
#include "voroterra/delaunay3.h"
#include "voroterra/sibson.h"
#include "voroterra/sibson3.h"
#include "voroterra/voronoi3.h"
#include "test_util.h"

static vt_delaunay3 *build(const int32_t *xyz, size_t n)
{
    vt_delaunay3 *dt = NULL;
    int r = vt_delaunay3_create(n, NULL, &dt);
    CHECK(r == VT_OK, "create %d", r);
    r = vt_delaunay3_insert_batch(dt, n, xyz, NULL, NULL);
    CHECK(r == VT_OK && vt_delaunay3_is_3d(dt), "batch %d: %s", r, vt_delaunay3_errmsg(dt));
    return dt;
}

static uint32_t site_at(vt_delaunay3 *dt, int32_t x, int32_t y, int32_t z)
{
    size_t i;
    for (i = 0; i < vt_delaunay3_site_count(dt); i++) {
        int32_t p[3];
        vt_delaunay3_site(dt, (uint32_t)i, p);
        if (p[0] == x && p[1] == y && p[2] == z)
            return (uint32_t)i;
    }
    return VT_NO_SITE3;
}

static void count_faces(const struct vt_cell3 *c, size_t *hex, size_t *quad)
{
    size_t f;
    *hex = *quad = 0;
    for (f = 0; f < c->nfaces; f++) {
        size_t k = c->face_start[f + 1] - c->face_start[f];
        *hex += k == 6, *quad += k == 4;
    }
}

static void test_seed_example(void)
{
    static const int32_t c[27] = { 0, 0, 0, 2, 0, 0, 0, 2, 0, 2, 2, 0, 0, 0,
                                   2, 2, 0, 2, 0, 2, 2, 2, 2, 2, 1, 1, 1 };
    vt_delaunay3 *dt = build(c, 9);
    vt_voronoi3 *vor = NULL;
    struct vt_cell3 cell;
    uint32_t centre = site_at(dt, 1, 1, 1);
    size_t hex, quad, i, f;
    double sum = 0;
    CHECK(vt_voronoi3_create(dt, NULL, &vor) == VT_OK, "voronoi create");
    CHECK(vt_voronoi3_hull_volume(vor) == 8.0, "hull volume %g", vt_voronoi3_hull_volume(vor));
    /* unclipped: the octahedron |x-1|+|y-1|+|z-1| <= 3/2, volume (4/3)(3/2)^3 = 9/2
     * (9/16 of the unit cube, scaled by 2^3) */
    CHECK(vt_voronoi3_cell(vor, centre, VT_CELL3_UNCLIPPED, &cell) == VT_OK, "unclipped cell");
    CHECK(cell.nfaces == 8 && cell.nverts == 6, "octahedron: %zu faces, %zu vertices", cell.nfaces,
          cell.nverts);
    CHECK(fabs(cell.volume - 4.5) < 1e-12, "octahedron volume %.17g", cell.volume);
    for (i = 0; i < cell.nverts; i++) {
        const double *v = cell.xyz + 3 * i;
        CHECK(fabs(fabs(v[0] - 1) + fabs(v[1] - 1) + fabs(v[2] - 1) - 1.5) < 1e-12,
              "octahedron vertex (%g %g %g)", v[0], v[1], v[2]);
    }
    for (f = 0; f < cell.nfaces; f++)
        CHECK(cell.face_site[f] != VT_NO_SITE3 && cell.face_site[f] != centre,
              "octahedron face %zu site %u", f, cell.face_site[f]);
    /* clipped to the cube: the truncated octahedron, 8 hexagons and 6 squares, half the
     * cube */
    CHECK(vt_voronoi3_cell(vor, centre, VT_CELL3_HULL, &cell) == VT_OK, "clipped cell");
    count_faces(&cell, &hex, &quad);
    CHECK(cell.nfaces == 14 && hex == 8 && quad == 6,
          "truncated octahedron: %zu faces (%zu "
          "hexagons, %zu squares)",
          cell.nfaces, hex, quad);
    CHECK(cell.nverts == 24, "truncated octahedron: %zu vertices", cell.nverts);
    CHECK(fabs(cell.volume - 4.0) < 1e-12, "clipped centre volume %.17g", cell.volume);
    for (f = 0, hex = 0; f < cell.nfaces; f++)
        hex += cell.face_site[f] == VT_NO_SITE3;
    CHECK(hex == 6, "%zu faces on the hull (the squares)", hex);
    CHECK(vt_voronoi3_cell(vor, site_at(dt, 0, 0, 0), VT_CELL3_UNCLIPPED, &cell) == VT_E_OUTSIDE,
          "unclipped hull cell is unbounded");
    for (i = 0; i < 9; i++) {
        CHECK(vt_voronoi3_cell(vor, (uint32_t)i, VT_CELL3_HULL, &cell) == VT_OK, "cell %zu", i);
        if (i != centre)
            CHECK(fabs(cell.volume - 0.5) < 1e-12, "corner cell volume %.17g", cell.volume);
        sum += cell.volume;
    }
    CHECK(fabs(sum - 8.0) < 1e-12, "cells sum to %.17g", sum);
    CHECK(vt_voronoi3_cell(vor, 9, VT_CELL3_HULL, &cell) == VT_E_NOT_FOUND, "site 9");
    CHECK(vt_voronoi3_cell(vor, 0, 7, &cell) == VT_E_INVALID, "bad clip");
    vt_voronoi3_destroy(vor);
    vt_delaunay3_destroy(dt);
}

static size_t gen_boxed(int32_t *xyz, size_t n, int32_t E, int clustered, uint64_t seed)
{
    size_t i, k = 0;
    double cx[12], cy[12], cz[12], sd[12];
    for (i = 0; i < 12; i++) {
        cx[i] = 1 + t_unif(&seed) * (E - 3), cy[i] = 1 + t_unif(&seed) * (E - 3);
        cz[i] = 1 + t_unif(&seed) * (E - 3), sd[i] = E * (0.002 + 0.02 * t_unif(&seed));
    }
    for (i = 0; i < 8; i++, k++) {
        xyz[3 * k] = (i & 1) ? E - 1 : 0;
        xyz[3 * k + 1] = (i & 2) ? E - 1 : 0;
        xyz[3 * k + 2] = (i & 4) ? E - 1 : 0;
    }
    for (i = 0; i < n; i++, k++) {
        if (!clustered) {
            xyz[3 * k] = 1 + t_randint(&seed, E - 2);
            xyz[3 * k + 1] = 1 + t_randint(&seed, E - 2);
            xyz[3 * k + 2] = 1 + t_randint(&seed, E - 2);
        } else {
            size_t c = (size_t)(t_rand(&seed) % 12);
            double p[3] = { cx[c] + sd[c] * t_gauss(&seed), cy[c] + sd[c] * t_gauss(&seed),
                            cz[c] + sd[c] * t_gauss(&seed) };
            int a;
            for (a = 0; a < 3; a++)
                xyz[3 * k + (size_t)a] = (int32_t)fmin(fmax(p[a], 1.0), E - 2.0);
        }
    }
    return k;
}

/* Sum of the clipped cells against the hull volume (exact) and `expect` if > 0. */
static void volumes(const char *name, vt_delaunay3 *dt, double expect)
{
    vt_voronoi3 *vor = NULL;
    size_t i, n = vt_delaunay3_site_count(dt), bad = 0;
    double sum = 0, hv;
    CHECK(vt_voronoi3_create(dt, NULL, &vor) == VT_OK, "%s: voronoi create", name);
    hv = vt_voronoi3_hull_volume(vor);
    if (expect > 0)
        CHECK(hv == expect, "%s: hull volume %.17g, expected %.17g", name, hv, expect);
    for (i = 0; i < n; i++) {
        struct vt_cell3 c;
        int r = vt_voronoi3_cell(vor, (uint32_t)i, VT_CELL3_HULL, &c);
        bad += r != VT_OK || !(c.volume > 0);
        sum += c.volume;
    }
    CHECK(bad == 0, "%s: %zu cells failed or empty", name, bad);
    CHECK(fabs(sum - hv) <= 1e-9 * hv, "%s: cells sum to %.17g, hull %.17g (rel %.3g)", name, sum,
          hv, (sum - hv) / hv);
    vt_voronoi3_destroy(vor);
}

/* Brute force: the bounding box clipped by the bisectors of every other site (the hull
 * of a boxed set is the box). */
static double brute_cell(const int32_t *xyz, size_t n, size_t v, const double lo[3],
                         const double hi[3])
{
    struct vt_allocator al;
    struct vt3__poly p;
    double blo[3], bhi[3], vol;
    size_t j;
    int k;
    memset(&p, 0, sizeof p);
    vt__allocator_init(&al, NULL);
    for (k = 0; k < 3; k++)
        blo[k] = lo[k] - xyz[3 * v + (size_t)k], bhi[k] = hi[k] - xyz[3 * v + (size_t)k];
    vt3__poly_box(&al, &p, blo, bhi, VT_NO_SITE3);
    for (j = 0; j < n; j++) {
        double nn[3], kk;
        if (j == v)
            continue;
        for (k = 0; k < 3; k++)
            nn[k] = (double)xyz[3 * j + (size_t)k] - xyz[3 * v + (size_t)k];
        kk = 0.5 * (nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
        if (kk == 0)
            continue;
        vt3__poly_clip(&al, &p, nn, kk, (uint32_t)j);
    }
    vol = p.nf ? vt3__poly_volume(&p) : 0;
    vt3__poly_free(&al, &p);
    return vol;
}

static void test_cells(void)
{
    int32_t *xyz = malloc(3 * 20000 * sizeof *xyz);
    size_t n, i;
    vt_delaunay3 *dt;
    int round;
    for (round = 0; round < 4; round++) {
        int32_t E = 1000;
        n = gen_boxed(xyz, round < 2 ? 200 : 6000, E, round % 2, 40 + (uint64_t)round);
        dt = build(xyz, n);
        volumes(round % 2 ? "clustered" : "uniform", dt, 999.0 * 999.0 * 999.0);
        if (round < 2) {
            /* every cell against brute force */
            vt_voronoi3 *vor = NULL;
            const double lo[3] = { 0, 0, 0 }, hi[3] = { E - 1, E - 1, E - 1 };
            size_t bad = 0;
            vt_voronoi3_create(dt, NULL, &vor);
            for (i = 0; i < vt_delaunay3_site_count(dt); i++) {
                struct vt_cell3 c;
                int32_t p[3];
                size_t j;
                vt_voronoi3_cell(vor, (uint32_t)i, VT_CELL3_HULL, &c);
                vt_delaunay3_site(dt, (uint32_t)i, p);
                for (j = 0; j < n && (xyz[3 * j] != p[0] || xyz[3 * j + 1] != p[1] ||
                                      xyz[3 * j + 2] != p[2]);
                     j++)
                    ;
                if (fabs(c.volume - brute_cell(xyz, n, j, lo, hi)) > 1e-9 * c.volume)
                    bad++;
                /* every vertex of the cell is inside the box and closer to the site
                 * than to any other (up to rounding) */
                for (j = 0; j < c.nverts; j++) {
                    const double *x = c.xyz + 3 * j;
                    double d0 = 0, dmin = INFINITY;
                    size_t w;
                    int k;
                    for (k = 0; k < 3; k++)
                        d0 += (x[k] - p[k]) * (x[k] - p[k]);
                    for (w = 0; w < n; w++) {
                        double d = 0;
                        for (k = 0; k < 3; k++)
                            d += (x[k] - xyz[3 * w + (size_t)k]) * (x[k] - xyz[3 * w + (size_t)k]);
                        dmin = d < dmin ? d : dmin;
                    }
                    bad += d0 > dmin + 1e-6 * (1 + d0);
                }
            }
            CHECK(bad == 0, "%zu cells differ from the brute-force construction", bad);
            vt_voronoi3_destroy(vor);
        }
        vt_delaunay3_destroy(dt);
    }
    /* the 20 x 20 x 20 lattice: exact cubes inside, halves / quarters / eighths on the
     * faces, edges and corners */
    {
        vt_voronoi3 *vor = NULL;
        size_t k = 0, bad = 0;
        int32_t x, y, z;
        for (z = 0; z < 20; z++)
            for (y = 0; y < 20; y++)
                for (x = 0; x < 20; x++, k++)
                    xyz[3 * k] = x, xyz[3 * k + 1] = y, xyz[3 * k + 2] = z;
        dt = build(xyz, k);
        volumes("20^3 lattice", dt, 19.0 * 19 * 19);
        vt_voronoi3_create(dt, NULL, &vor);
        for (i = 0; i < k; i++) {
            struct vt_cell3 c;
            int32_t p[3];
            int on = 0, a;
            vt_delaunay3_site(dt, (uint32_t)i, p);
            for (a = 0; a < 3; a++)
                on += p[a] == 0 || p[a] == 19;
            vt_voronoi3_cell(vor, (uint32_t)i, VT_CELL3_HULL, &c);
            bad += c.volume != ldexp(1.0, -on) || c.nfaces != 6 || c.nverts != 8;
            if (on == 0) {
                vt_voronoi3_cell(vor, (uint32_t)i, VT_CELL3_UNCLIPPED, &c);
                bad += c.volume != 1.0 || c.nfaces != 6;
            }
        }
        CHECK(bad == 0, "%zu lattice cells are not the exact (clipped) unit cubes", bad);
        vt_voronoi3_destroy(vor);
        /* Voronoi vertices: the cube centres */
        {
            size_t nt, bad2 = 0;
            double *cc;
            vt_voronoi3_vertices(dt, NULL, 0, &nt);
            cc = malloc(3 * nt * sizeof *cc);
            CHECK(vt_voronoi3_vertices(dt, cc, nt, &nt) == VT_OK, "vertices");
            for (i = 0; i < 3 * nt; i++)
                bad2 += cc[i] - floor(cc[i]) != 0.5;
            CHECK(bad2 == 0, "%zu lattice Voronoi vertices off the cube centres", bad2);
            free(cc);
        }
        vt_delaunay3_destroy(dt);
    }
    /* cospherical (all lattice points on one sphere) plus its centre */
    {
        const int64_t R = 65, C = 100;
        int64_t a, b;
        size_t k = 0;
        for (a = -R; a <= R; a++)
            for (b = -R; b <= R; b++) {
                int64_t zz = R * R - a * a - b * b, c;
                if (zz < 0)
                    continue;
                c = (int64_t)sqrt((double)zz);
                while (c * c > zz)
                    c--;
                while ((c + 1) * (c + 1) <= zz)
                    c++;
                if (c * c != zz)
                    continue;
                xyz[3 * k] = (int32_t)(C + a), xyz[3 * k + 1] = (int32_t)(C + b);
                xyz[3 * k + 2] = (int32_t)(C + c), k++;
                if (c) {
                    xyz[3 * k] = (int32_t)(C + a), xyz[3 * k + 1] = (int32_t)(C + b);
                    xyz[3 * k + 2] = (int32_t)(C - c), k++;
                }
            }
        dt = build(xyz, k);
        volumes("cospherical", dt, 0);
        vt_delaunay3_destroy(dt);
        xyz[3 * k] = (int32_t)C, xyz[3 * k + 1] = (int32_t)C, xyz[3 * k + 2] = (int32_t)C;
        dt = build(xyz, k + 1);
        volumes("cospherical + centre", dt, 0);
        vt_delaunay3_destroy(dt);
    }
    /* random Voronoi vertices: equidistant from the tetrahedron's four sites */
    {
        size_t nt, bad = 0;
        uint32_t *tet;
        double *cc;
        n = gen_boxed(xyz, 3000, 1 << 20, 0, 77);
        dt = build(xyz, n);
        vt_delaunay3_tets(dt, NULL, 0, &nt);
        tet = malloc(4 * nt * sizeof *tet);
        cc = malloc(3 * nt * sizeof *cc);
        vt_delaunay3_tets(dt, tet, nt, &nt);
        vt_voronoi3_vertices(dt, cc, nt, &nt);
        for (i = 0; i < nt; i++) {
            double d[4];
            int a, k;
            for (a = 0; a < 4; a++) {
                int32_t p[3];
                vt_delaunay3_site(dt, tet[4 * i + a], p);
                d[a] = 0;
                for (k = 0; k < 3; k++)
                    d[a] += (cc[3 * i + k] - p[k]) * (cc[3 * i + k] - p[k]);
            }
            for (a = 1; a < 4; a++)
                bad += fabs(sqrt(d[a]) - sqrt(d[0])) > 1e-9 * sqrt(d[0]) + 1e-9;
        }
        CHECK(bad == 0, "%zu circumcentres are not equidistant", bad);
        free(tet), free(cc);
        vt_delaunay3_destroy(dt);
    }
    free(xyz);
}

/* ---- Sibson ----------------------------------------------------------------------------- */

/* Brute-force Sibson weights: q's cell among all sites, and the part of it nearest each
 * site, by clipping a box with every bisector (independent of the natural-neighbour
 * search).  w[n] over all sites. */
static void brute_sibson(const int32_t *xyz, size_t n, const double *q, double *w)
{
    struct vt_allocator al;
    struct vt3__poly cell, part;
    double lo[3], hi[3], total = 0;
    size_t i, j;
    int k;
    memset(&cell, 0, sizeof cell);
    memset(&part, 0, sizeof part);
    vt__allocator_init(&al, NULL);
    for (k = 0; k < 3; k++)
        lo[k] = -1e8, hi[k] = 1e8;
    vt3__poly_box(&al, &cell, lo, hi, VT_NO_SITE3);
    for (i = 0; i < n; i++) {
        double nn[3], kk, s2 = 0, q2 = 0;
        for (k = 0; k < 3; k++) {
            nn[k] = xyz[3 * i + (size_t)k] - q[k];
            s2 += (double)xyz[3 * i + (size_t)k] * xyz[3 * i + (size_t)k];
            q2 += q[k] * q[k];
        }
        kk = 0.5 * (s2 - q2);
        vt3__poly_clip(&al, &cell, nn, kk, (uint32_t)i);
    }
    for (i = 0; i < n; i++) {
        w[i] = 0;
        vt3__poly_copy(&al, &part, &cell);
        for (j = 0; j < n && part.nf; j++) {
            double nn[3], kk, a2 = 0, b2 = 0;
            if (j == i)
                continue;
            for (k = 0; k < 3; k++) {
                double a = xyz[3 * i + (size_t)k], b = xyz[3 * j + (size_t)k];
                nn[k] = b - a, a2 += a * a, b2 += b * b;
            }
            kk = 0.5 * (b2 - a2);
            vt3__poly_clip(&al, &part, nn, kk, (uint32_t)j);
        }
        w[i] = part.nf ? vt3__poly_volume(&part) : 0;
        if (w[i] < 0)
            w[i] = 0;
        total += w[i];
    }
    for (i = 0; i < n; i++)
        w[i] /= total;
    vt3__poly_free(&al, &cell);
    vt3__poly_free(&al, &part);
}

static double lin(const int32_t *p)
{
    return 3.0 * p[0] - 2.0 * p[1] + 0.5 * p[2] + 7.0;
}

static void test_sibson(void)
{
    int32_t *xyz = malloc(3 * 3000 * sizeof *xyz);
    uint32_t ids[1024];
    double w[1024], *vals, *bw;
    size_t n, i, m, ns;
    uint64_t s = 123;
    vt_delaunay3 *dt;
    vt_sibson3 *sb = NULL;
    double maxpu = 0, maxlin = 0, maxbf = 0;
    int round, r;

    for (round = 0; round < 2; round++) {
        if (round == 0) {
            n = gen_boxed(xyz, 400, 1000, 0, 5);
        } else {
            int32_t x, y, z;
            n = 0;
            for (z = 0; z < 7; z++)
                for (y = 0; y < 7; y++)
                    for (x = 0; x < 7; x++, n++)
                        xyz[3 * n] = 100 * x, xyz[3 * n + 1] = 100 * y, xyz[3 * n + 2] = 100 * z;
        }
        dt = build(xyz, n);
        ns = vt_delaunay3_site_count(dt);
        vals = malloc(ns * sizeof *vals);
        for (i = 0; i < ns; i++) {
            int32_t p[3];
            vt_delaunay3_site(dt, (uint32_t)i, p);
            vals[i] = lin(p);
        }
        CHECK(vt_sibson3_create(dt, NULL, &sb) == VT_OK, "sibson create");
        bw = malloc(n * sizeof *bw);
        for (i = 0; i < 600; i++) {
            double q[3], su = 0, l[3] = { 0, 0, 0 }, v, want;
            size_t j;
            int a;
            for (a = 0; a < 3; a++) {
                q[a] = 1 + t_unif(&s) * (round ? 598 : 996);
                if (round && i % 3 == 0) /* the lattice's cube centres, face and edge midpoints */
                    q[a] = 50.0 * (1 + t_randint(&s, 11));
            }
            r = vt_sibson3_coords(sb, q[0], q[1], q[2], ids, w, 1024, &m);
            CHECK(r == VT_OK, "coords (%g %g %g): %d", q[0], q[1], q[2], r);
            if (r != VT_OK)
                continue;
            for (j = 0; j < m; j++) {
                int32_t p[3];
                vt_delaunay3_site(dt, ids[j], p);
                su += w[j];
                for (a = 0; a < 3; a++)
                    l[a] += w[j] * p[a];
                CHECK(w[j] >= 0, "negative weight");
            }
            maxpu = fmax(maxpu, fabs(su - 1));
            for (a = 0; a < 3; a++)
                maxlin = fmax(maxlin, fabs(l[a] - q[a]));
            CHECK(vt_sibson3_value(sb, vals, 1, q[0], q[1], q[2], &v) == VT_OK, "value");
            want = 3.0 * q[0] - 2.0 * q[1] + 0.5 * q[2] + 7.0;
            CHECK(fabs(v - want) < 1e-9 * 3000, "linear value %.17g, want %.17g", v, want);
            if (i < 60) {
                /* against brute force over every site */
                brute_sibson(xyz, n, q, bw);
                for (j = 0; j < n; j++) {
                    int32_t *p = xyz + 3 * j;
                    double got = 0;
                    size_t k;
                    for (k = 0; k < m; k++) {
                        int32_t c[3];
                        vt_delaunay3_site(dt, ids[k], c);
                        if (c[0] == p[0] && c[1] == p[1] && c[2] == p[2])
                            got = w[k];
                    }
                    maxbf = fmax(maxbf, fabs(got - bw[j]));
                }
            }
        }
        /* at the sites: weight 1 (hull sites included) */
        for (i = 0; i < ns; i++) {
            int32_t p[3];
            double v;
            vt_delaunay3_site(dt, (uint32_t)i, p);
            r = vt_sibson3_coords(sb, p[0], p[1], p[2], ids, w, 1024, &m);
            CHECK(r == VT_OK && m == 1 && ids[0] == i && w[0] == 1.0, "at site %zu: %d", i, r);
            CHECK(vt_sibson3_value(sb, vals, 1, p[0], p[1], p[2], &v) == VT_OK && v == vals[i],
                  "f(site) = f");
        }
        /* outside, on the boundary, not finite, range, too small */
        CHECK(vt_sibson3_coords(sb, -5, 10, 10, ids, w, 1024, &m) == VT_E_OUTSIDE, "outside");
        CHECK(vt_sibson3_coords(sb, 0, 10.5, 10.5, ids, w, 1024, &m) == VT_OK && m >= 2,
              "on the hull boundary");
        CHECK(vt_sibson3_coords(sb, 0, -0.5, 10.5, ids, w, 1024, &m) == VT_E_OUTSIDE,
              "in a hull plane, beyond the hull");
        CHECK(vt_sibson3_coords(sb, NAN, 1, 1, ids, w, 1024, &m) == VT_E_NONFINITE, "NaN");
        CHECK(vt_sibson3_coords(sb, 1e13, 1, 1, ids, w, 1024, &m) == VT_E_RANGE, "range");
        CHECK(vt_sibson3_coords(sb, 300.5, 300.25, 299.75, ids, w, 1, &m) == VT_E_DST_TOO_SMALL &&
                  m > 1,
              "cap");
        vt_sibson3_destroy(sb);
        free(vals), free(bw);
        vt_delaunay3_destroy(dt);
    }
    CHECK(maxpu < 1e-13, "partition of unity off by %.3g", maxpu);
    CHECK(maxlin < 1e-9, "linear precision off by %.3g", maxlin);
    CHECK(maxbf < 1e-9, "weights differ from brute force by %.3g", maxbf);

    /* canonical: the same site set inserted in another order gives the same bits */
    {
        vt_delaunay3 *a, *b = NULL;
        vt_sibson3 *sa = NULL, *sbb = NULL;
        size_t diff = 0;
        int32_t x, y, z;
        n = 0;
        for (z = 0; z < 6; z++)
            for (y = 0; y < 6; y++)
                for (x = 0; x < 6; x++, n++)
                    xyz[3 * n] = 2 * x, xyz[3 * n + 1] = 2 * y, xyz[3 * n + 2] = 2 * z;
        a = build(xyz, n);
        vt_delaunay3_create(0, NULL, &b);
        for (i = n; i-- > 0;)
            vt_delaunay3_insert(b, xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2], VT_NO_SITE3, NULL);
        vt_sibson3_create(a, NULL, &sa);
        vt_sibson3_create(b, NULL, &sbb);
        for (i = 0; i < 300; i++) {
            double q[3], w2[1024];
            uint32_t ids2[1024];
            size_t m2, j;
            int a2;
            for (a2 = 0; a2 < 3; a2++)
                q[a2] = 0.5 * (1 + t_randint(&s, 19));
            vt_sibson3_coords(sa, q[0], q[1], q[2], ids, w, 1024, &m);
            vt_sibson3_coords(sbb, q[0], q[1], q[2], ids2, w2, 1024, &m2);
            diff += m != m2;
            for (j = 0; j < m && j < m2; j++) {
                int32_t p1[3], p2[3];
                vt_delaunay3_site(a, ids[j], p1);
                vt_delaunay3_site(b, ids2[j], p2);
                diff += memcmp(p1, p2, sizeof p1) != 0 || w[j] != w2[j];
            }
        }
        CHECK(diff == 0, "%zu differences between two insertion orders", diff);
        vt_sibson3_destroy(sa), vt_sibson3_destroy(sbb);
        vt_delaunay3_destroy(a), vt_delaunay3_destroy(b);
    }
    /* degenerate */
    {
        int32_t flat[12] = { 0, 0, 0, 5, 0, 0, 0, 5, 0, 5, 5, 0 };
        vt_delaunay3_create(0, NULL, &dt);
        vt_delaunay3_insert_batch(dt, 4, flat, NULL, NULL);
        vt_sibson3_create(dt, NULL, &sb);
        CHECK(vt_sibson3_coords(sb, 1, 1, 0, ids, w, 16, &m) == VT_E_DEGENERATE, "degenerate");
        vt_sibson3_destroy(sb);
        vt_delaunay3_destroy(dt);
        vt_sibson3_destroy(NULL);
        CHECK(vt_sibson3_create(NULL, NULL, &sb) == VT_E_INVALID, "NULL dt");
    }
    free(xyz);
}

/* One boundary query: status OK, every neighbour in the plane n . p = k, partition of
 * unity, linear precision; returns the number of neighbours (0 on failure). */
static size_t hull_query(vt_sibson3 *sb, const vt_delaunay3 *dt, const double q[3],
                         const int64_t nrm[3], int64_t k, uint32_t *ids, double *w, double *maxpu,
                         double *maxlin)
{
    size_t m = 0, j;
    double su = 0, l[3] = { 0, 0, 0 };
    int a, r = vt_sibson3_coords(sb, q[0], q[1], q[2], ids, w, 1024, &m);
    CHECK(r == VT_OK, "boundary query (%.17g %.17g %.17g): %d", q[0], q[1], q[2], r);
    if (r != VT_OK)
        return 0;
    for (j = 0; j < m; j++) {
        int32_t p[3];
        vt_delaunay3_site(dt, ids[j], p);
        CHECK(nrm[0] * p[0] + nrm[1] * p[1] + nrm[2] * p[2] == k,
              "neighbour (%d %d %d) off the facet plane", p[0], p[1], p[2]);
        CHECK(w[j] >= 0, "negative weight");
        su += w[j];
        for (a = 0; a < 3; a++)
            l[a] += w[j] * p[a];
    }
    *maxpu = fmax(*maxpu, fabs(su - 1));
    for (a = 0; a < 3; a++)
        *maxlin = fmax(*maxlin, fabs(l[a] - q[a]));
    return m;
}

/* Whether two neighbour lists hold the same ids. */
static int same_set(const uint32_t *a, size_t na, const uint32_t *b, size_t nb)
{
    size_t i, j;
    if (na != nb)
        return 0;
    for (i = 0; i < na; i++) {
        for (j = 0; j < nb && b[j] != a[i]; j++)
            ;
        if (j == nb)
            return 0;
    }
    return 1;
}

/* Largest difference between the coordinates (ids, w)[m] and (ids2, w2)[m2], matched
 * by site id (a site missing on one side has weight 0 there). */
static double coord_diff(const uint32_t *ids, const double *w, size_t m, const uint32_t *ids2,
                         const double *w2, size_t m2)
{
    double d = 0;
    size_t i, j;
    for (i = 0; i < m; i++) {
        double o = 0;
        for (j = 0; j < m2; j++)
            if (ids2[j] == ids[i])
                o = w2[j];
        d = fmax(d, fabs(w[i] - o));
    }
    for (j = 0; j < m2; j++) {
        int found = 0;
        for (i = 0; i < m; i++)
            found |= ids[i] == ids2[j];
        if (!found)
            d = fmax(d, w2[j]);
    }
    return d;
}

static void test_sibson_hull(void)
{
    int32_t *xyz = malloc(3 * 4000 * sizeof *xyz);
    uint32_t ids[1024], ids2[1024];
    double w[1024], w2[1024];
    uint64_t s = 77;
    double maxpu = 0, maxlin = 0, maxlim = 0, maxedge = 0;
    size_t n, i, m, m2, nface = 0, nedge = 0, nbdiff = 0;
    int round;

    /* rounds 0, 1: the cube [0, 600]^3 as a 7^3 lattice (cocircular facets) and as random
     * interior points with random lattice points on its faces; queries on the face
     * x = 0 against the 2-D module on that face's sites */
    for (round = 0; round < 2; round++) {
        vt_delaunay3 *dt;
        vt_sibson3 *sb = NULL;
        vt_delaunay *d2 = NULL;
        vt_sibson *s2 = NULL;
        uint32_t map2[4000], bid[4000], inv2[4000];
        size_t nf = 0;
        int32_t fxy[2 * 4000];
        n = 0;
        if (round == 0) {
            int32_t x, y, z;
            for (z = 0; z <= 600; z += 100)
                for (y = 0; y <= 600; y += 100)
                    for (x = 0; x <= 600; x += 100, n++)
                        xyz[3 * n] = x, xyz[3 * n + 1] = y, xyz[3 * n + 2] = z;
        } else {
            for (i = 0; i < 8; i++, n++) {
                xyz[3 * n] = (i & 1) ? 600 : 0, xyz[3 * n + 1] = (i & 2) ? 600 : 0;
                xyz[3 * n + 2] = (i & 4) ? 600 : 0;
            }
            for (i = 0; i < 600; i++, n++) {
                int a, f = (int)(i % 8); /* 6 faces, and interior points */
                for (a = 0; a < 3; a++)
                    xyz[3 * n + (size_t)a] = 1 + t_randint(&s, 599);
                if (f < 6)
                    xyz[3 * n + (size_t)(f % 3)] = f < 3 ? 0 : 600;
            }
        }
        dt = build(xyz, n);
        CHECK(vt_sibson3_create(dt, NULL, &sb) == VT_OK, "create");
        /* the face x = 0 in 2-D: (y, z) */
        vt_delaunay_create(0, NULL, &d2);
        for (i = 0; i < vt_delaunay3_site_count(dt); i++) {
            int32_t p[3];
            vt_delaunay3_site(dt, (uint32_t)i, p);
            if (p[0] == 0)
                fxy[2 * nf] = p[1], fxy[2 * nf + 1] = p[2], map2[nf++] = (uint32_t)i;
        }
        CHECK(vt_delaunay_insert_batch(d2, nf, fxy, bid, NULL) == VT_OK, "2-D face");
        for (i = 0; i < nf; i++) /* 2-D site id -> 3-D site id */
            inv2[bid[i]] = map2[i];
        CHECK(vt_sibson_create(d2, NULL, &s2) == VT_OK, "2-D sibson");
        for (i = 0; i < 400; i++) {
            int64_t nx[3] = { 1, 0, 0 };
            double q[3] = { 0, 0.25 + t_unif(&s) * 599.5, 0.25 + t_unif(&s) * 599.5 };
            uint32_t i2[1024];
            size_t j, m3;
            int r;
            if (i % 4 == 0) /* lattice lines, cell centres, Voronoi vertices of the face */
                q[1] = 50.0 * (1 + t_randint(&s, 11)), q[2] = 25.0 * (1 + t_randint(&s, 23));
            m = hull_query(sb, dt, q, nx, 0, ids, w, &maxpu, &maxlin);
            if (!m)
                continue;
            nface++;
            /* the 2-D module on the face's sites: the same neighbours (the coordinates
             * differ: the limit weighs the shrinking power cells, not just the first) */
            r = vt_sibson_coords(s2, q[1], q[2], i2, w2, 1024, &m2);
            CHECK(r == VT_OK, "2-D reference %d", r);
            for (j = 0; j < m2; j++)
                ids2[j] = inv2[i2[j]];
            nbdiff += !same_set(ids, m, ids2, m2);
            /* the limit from inside: linear convergence to these coordinates */
            if (i % 4 == 1) {
                double d1, d3;
                CHECK(vt_sibson3_coords(sb, 1e-2, q[1], q[2], ids2, w2, 1024, &m3) == VT_OK,
                      "inside");
                d1 = coord_diff(ids, w, m, ids2, w2, m3);
                CHECK(vt_sibson3_coords(sb, 1e-4, q[1], q[2], ids2, w2, 1024, &m3) == VT_OK,
                      "just inside");
                d3 = coord_diff(ids, w, m, ids2, w2, m3);
                maxlim = fmax(maxlim, d3);
                CHECK(d3 < 0.03 * d1 + 1e-6,
                      "no convergence from inside: %.3g at 1e-2, %.3g at 1e-4", d1, d3);
            }
        }
        /* the edge x = y = 0 of the cube: linear between the two sites around q */
        for (i = 0; i < 50; i++) {
            int64_t nx[3] = { 1, 0, 0 };
            double q[3] = { 0, 0, 0.5 + t_unif(&s) * 599 }, lo = -1, hi = 1e9;
            size_t j;
            m = hull_query(sb, dt, q, nx, 0, ids, w, &maxpu, &maxlin);
            CHECK(m == 2, "edge query: %zu neighbours", m);
            for (j = 0; j < vt_delaunay3_site_count(dt); j++) {
                int32_t p[3];
                vt_delaunay3_site(dt, (uint32_t)j, p);
                if (p[0] == 0 && p[1] == 0) {
                    lo = p[2] <= q[2] && p[2] > lo ? p[2] : lo;
                    hi = p[2] >= q[2] && p[2] < hi ? p[2] : hi;
                }
            }
            if (m == 2) {
                int32_t pa[3], pb[3];
                size_t m3;
                CHECK(vt_sibson3_coords(sb, 1e-4, 1e-4, q[2], ids2, w2, 1024, &m3) == VT_OK,
                      "inside, near the edge");
                maxlim = fmax(maxlim, coord_diff(ids, w, m, ids2, w2, m3));
                vt_delaunay3_site(dt, ids[0], pa);
                vt_delaunay3_site(dt, ids[1], pb);
                CHECK(pa[2] == lo && pb[2] == hi, "edge neighbours %d %d, want %g %g", pa[2], pb[2],
                      lo, hi);
                maxedge = fmax(maxedge, fabs(w[1] - (q[2] - lo) / (hi - lo)));
            }
            nedge++;
        }
        CHECK(vt_sibson3_coords(sb, 0, 700, 10, ids, w, 1024, &m) == VT_E_OUTSIDE,
              "face plane beyond the face");
        vt_sibson_destroy(s2);
        vt_delaunay_destroy(d2);
        vt_sibson3_destroy(sb);
        vt_delaunay3_destroy(dt);
    }

    /* round 2: a slanted facet x + y + z = 600 (the corner tetrahedron) with lattice
     * points on it and random points inside */
    {
        vt_delaunay3 *dt;
        vt_sibson3 *sb = NULL;
        int32_t x, y;
        n = 0;
        xyz[0] = 0, xyz[1] = 0, xyz[2] = 0, n = 1;
        for (y = 0; y <= 600; y += 100)
            for (x = 0; x + y <= 600; x += 100, n++)
                xyz[3 * n] = x, xyz[3 * n + 1] = y, xyz[3 * n + 2] = 600 - x - y;
        for (i = 0; i < 300; i++) {
            int32_t p[3];
            do {
                p[0] = 1 + t_randint(&s, 400), p[1] = 1 + t_randint(&s, 400);
                p[2] = 1 + t_randint(&s, 400);
            } while (p[0] + p[1] + p[2] >= 600);
            memcpy(xyz + 3 * n++, p, sizeof p);
        }
        dt = build(xyz, n);
        vt_sibson3_create(dt, NULL, &sb);
        for (i = 0; i < 300; i++) {
            int64_t nx[3] = { 1, 1, 1 };
            double q[3], qi[3], e = 1e-4;
            size_t m3;
            do {
                q[0] = 0.25 * t_randint(&s, 2401), q[1] = 0.25 * t_randint(&s, 2401);
            } while (q[0] + q[1] > 600);
            q[2] = 600 - q[0] - q[1];
            m = hull_query(sb, dt, q, nx, 600, ids, w, &maxpu, &maxlin);
            if (!m)
                continue;
            nface++;
            qi[0] = q[0] - e, qi[1] = q[1] - e, qi[2] = q[2] - e;
            if (qi[0] > 0 && qi[1] > 0 && qi[2] > 0 &&
                vt_sibson3_coords(sb, qi[0], qi[1], qi[2], ids2, w2, 1024, &m3) == VT_OK)
                maxlim = fmax(maxlim, coord_diff(ids, w, m, ids2, w2, m3));
        }
        CHECK(vt_sibson3_coords(sb, -10, 300, 310, ids, w, 1024, &m) == VT_E_OUTSIDE,
              "slanted plane beyond the facet");
        vt_sibson3_destroy(sb);
        vt_delaunay3_destroy(dt);
    }
    printf("# hull boundary: %zu facet and %zu edge queries; PU %.2g, linear %.2g, "
           "limit from 1e-4 inside %.2g, edge %.2g\n",
           nface, nedge, maxpu, maxlin, maxlim, maxedge);
    CHECK(maxpu < 1e-13, "partition of unity off by %.3g", maxpu);
    CHECK(maxlin < 1e-9, "linear precision off by %.3g", maxlin);
    CHECK(nbdiff == 0, "%zu facet queries with other neighbours than the 2-D module's", nbdiff);
    CHECK(maxedge < 1e-12, "edge coordinates off by %.3g", maxedge);
    CHECK(maxlim < 1e-3, "coordinates 1e-4 inside differ from the boundary ones by %.3g", maxlim);
    free(xyz);
}

/* Queries strictly inside the hull but very close to a facet of the cube: q's cell is
 * a needle about L^2 / dist long.  Here its volumes stay accurate, but next to a
 * nearly flat tetrahedron they do not (the corpus's near-boundary-needle inputs, which
 * the fuzz replay checks); there the boundary limit is taken when it reproduces q
 * better.  Linear precision must hold at every distance, and the coordinates must
 * approach the boundary ones. */
static void test_sibson_near_hull(void)
{
    const int32_t E = 65535;
    int32_t *xyz = malloc(3 * 400 * sizeof *xyz);
    uint32_t ids[1024], ids0[1024];
    double w[1024], w0[1024], maxlin[6] = { 0 }, maxdiff[6] = { 0 };
    static const double rel[6] = { 1e-3, 1e-5, 1e-7, 1e-9, 1e-11, 1e-13 };
    uint64_t s = 4242;
    size_t n = 0, i, m, m0, nq = 0;
    vt_delaunay3 *dt;
    vt_sibson3 *sb = NULL;
    int k, a;
    for (i = 0; i < 8; i++, n++) {
        xyz[3 * n] = (i & 1) ? E : 0, xyz[3 * n + 1] = (i & 2) ? E : 0;
        xyz[3 * n + 2] = (i & 4) ? E : 0;
    }
    for (i = 0; i < 240; i++, n++) { /* 40 on the face x = 0, the rest inside */
        for (a = 0; a < 3; a++)
            xyz[3 * n + (size_t)a] = 1 + t_randint(&s, (uint64_t)E - 1);
        if (i < 40)
            xyz[3 * n] = 0;
    }
    dt = build(xyz, n);
    CHECK(vt_sibson3_create(dt, NULL, &sb) == VT_OK, "create");
    for (i = 0; i < 200; i++) {
        double y = 1 + t_unif(&s) * (E - 2), z = 1 + t_unif(&s) * (E - 2);
        if (vt_sibson3_coords(sb, 0, y, z, ids0, w0, 1024, &m0) != VT_OK) {
            CHECK(0, "boundary query (0 %.17g %.17g)", y, z);
            continue;
        }
        nq++;
        for (k = 0; k < 6; k++) {
            double q[3] = { rel[k] * E, y, z }, l[3] = { 0, 0, 0 }, su = 0;
            size_t j;
            int r = vt_sibson3_coords(sb, q[0], q[1], q[2], ids, w, 1024, &m);
            CHECK(r == VT_OK, "near-facet query (%.17g %.17g %.17g): %d", q[0], q[1], q[2], r);
            if (r != VT_OK)
                continue;
            for (j = 0; j < m; j++) {
                int32_t p[3];
                CHECK(w[j] >= 0, "negative weight");
                vt_delaunay3_site(dt, ids[j], p);
                su += w[j];
                for (a = 0; a < 3; a++)
                    l[a] += w[j] * p[a];
            }
            CHECK(fabs(su - 1) < 1e-12, "near-facet weights sum to 1 + %.3g", su - 1);
            for (a = 0; a < 3; a++)
                maxlin[k] = fmax(maxlin[k], fabs(l[a] - q[a]) / E);
            maxdiff[k] = fmax(maxdiff[k], coord_diff(ids0, w0, m0, ids, w, m));
        }
    }
    printf("# near a facet (%zu queries), linear precision / scale and distance to the "
           "boundary coordinates at dist/E = 1e-3 .. 1e-13:",
           nq);
    for (k = 0; k < 6; k++)
        printf(" %.2g/%.2g", maxlin[k], maxdiff[k]);
    printf("\n");
    for (k = 0; k < 6; k++) {
        CHECK(maxlin[k] < 1e-7, "linear precision off by %.3g of the scale at dist/E = %g",
              maxlin[k], rel[k]);
        CHECK(k < 2 || maxdiff[k] < 2e-4,
              "coordinates at dist/E = %g differ from the boundary "
              "ones by %.3g",
              rel[k], maxdiff[k]);
    }
    vt_sibson3_destroy(sb);
    vt_delaunay3_destroy(dt);
    free(xyz);
}

int main(void)
{
    test_seed_example();
    test_cells();
    test_sibson();
    test_sibson_hull();
    test_sibson_near_hull();
    return t_report("test_voronoi3");
}
