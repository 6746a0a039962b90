/*
 * test_sibson.c - natural-neighbour coordinates against an independent brute-force
 * construction (q's Voronoi cell and the old cells as half-plane intersections of all
 * bisectors), partition of unity, linear precision, continuity, invariance under a
 * reflection that makes the triangulation pick the other cocircular diagonals, and
 * exact change sets against evaluating every sample before and after each insertion.
 */
#include "voroterra/delaunay.h"
#include "voroterra/sibson.h"
#include "interp/samples_internal.h"
#include "test_util.h"

/* ---- brute-force reference ------------------------------------------------------ */

/* Half-plane of points closer to p than to o, in a frame centred on q:
 * (x - m).(o - p) <= 0 with m = (p + o)/2. */
static size_t clip_bisector(const double *poly, size_t n, double px, double py, double ox,
                            double oy, double *out)
{
    double dx = ox - px, dy = oy - py;
    double mx = 0.5 * (px + ox), my = 0.5 * (py + oy);
    return ref_clip(poly, n, dx, dy, dx * mx + dy * my, out);
}

/* Sibson weights of q by brute force; w[n] for all sites (0 for non-neighbours). */
static void ref_sibson(const double *sx, const double *sy, size_t n, double qx, double qy,
                       double *w)
{
    static double bufa[2 * 4096], bufb[2 * 4096], cell[2 * 4096], bufc[2 * 4096];
    double *src = bufa, *dst = bufb, *t, total = 0, box = 1e13;
    size_t m = 4, i, j, nc;
    /* q's cell: a box clipped by the bisectors of q with every site.  A first pass
     * with a huge box finds the cell's extent; the second pass uses a box just
     * larger than that, so that no precision is lost to huge box corners. */
    int pass;
    double ext = box;
    for (pass = 0; pass < 2; pass++) {
        src = bufa, dst = bufb, m = 4;
        src[0] = -ext, src[1] = -ext, src[2] = ext, src[3] = -ext;
        src[4] = ext, src[5] = ext, src[6] = -ext, src[7] = ext;
        for (i = 0; i < n && m; i++) {
            m = clip_bisector(src, m, 0, 0, sx[i] - qx, sy[i] - qy, dst);
            t = src, src = dst, dst = t;
        }
        ext = 0;
        for (i = 0; i < m; i++)
            ext = fmax(ext, fmax(fabs(src[2 * i]), fabs(src[2 * i + 1])));
        ext = 1.5 * ext + 1;
    }
    memcpy(cell, src, 2 * m * sizeof *cell);
    nc = m;
    for (i = 0; i < n; i++) {
        /* area of q's cell inside site i's old cell */
        double *s2 = bufc, *d2 = bufa, *t2;
        size_t mm = nc;
        w[i] = 0;
        /* quick reject: i's bisector with q must touch q's cell - skip sites farther
         * than twice the cell's radius */
        {
            double r2 = 0, di = (sx[i] - qx) * (sx[i] - qx) + (sy[i] - qy) * (sy[i] - qy);
            for (j = 0; j < nc; j++) {
                double d = cell[2 * j] * cell[2 * j] + cell[2 * j + 1] * cell[2 * j + 1];
                if (d > r2)
                    r2 = d;
            }
            if (di > 4 * r2 * 1.0000001 + 1e-9)
                continue;
        }
        memcpy(s2, cell, 2 * nc * sizeof *s2);
        for (j = 0; j < n && mm; j++) {
            if (j == i)
                continue;
            mm = clip_bisector(s2, mm, sx[i] - qx, sy[i] - qy, sx[j] - qx, sy[j] - qy, d2);
            t2 = s2, s2 = d2, d2 = t2;
        }
        w[i] = mm ? ref_area(s2, mm) : 0;
        if (w[i] < 0)
            w[i] = 0;
        total += w[i];
    }
    for (i = 0; i < n; i++)
        w[i] /= total;
}

/* ---- helpers ------------------------------------------------------------------------- */

static vt_delaunay *build(const int32_t *xy, size_t n, double **sx, double **sy)
{
    vt_delaunay *dt;
    size_t i, ns;
    vt_delaunay_create(0, NULL, &dt);
    vt_delaunay_insert_batch(dt, n, xy, NULL, NULL);
    ns = vt_delaunay_site_count(dt);
    *sx = malloc(ns * sizeof **sx);
    *sy = malloc(ns * sizeof **sy);
    for (i = 0; i < ns; i++) {
        int32_t x, y;
        vt_delaunay_site(dt, (uint32_t)i, &x, &y);
        (*sx)[i] = x, (*sy)[i] = y;
    }
    return dt;
}

/* Weights vs brute force, partition of unity, linear precision. */
static void check_against_reference(const char *name, const int32_t *xy, size_t n, size_t nq,
                                    int quarter, uint64_t seed)
{
    double *sx, *sy, *wref, w[512], *lin;
    uint32_t ids[512];
    vt_delaunay *dt = build(xy, n, &sx, &sy);
    vt_sibson *s;
    size_t ns = vt_delaunay_site_count(dt), i, k, nn, ninside = 0;
    int32_t minx = INT32_MAX, maxx = 0, miny = INT32_MAX, maxy = 0;
    double maxerr = 0;

    wref = malloc(ns * sizeof *wref);
    lin = malloc(ns * sizeof *lin);
    for (i = 0; i < ns; i++) {
        lin[i] = 3.0 * sx[i] - 2.0 * sy[i] + 7.0;
        if (sx[i] < minx)
            minx = (int32_t)sx[i];
        if (sx[i] > maxx)
            maxx = (int32_t)sx[i];
        if (sy[i] < miny)
            miny = (int32_t)sy[i];
        if (sy[i] > maxy)
            maxy = (int32_t)sy[i];
    }
    CHECK(vt_sibson_create(dt, NULL, &s) == VT_OK, "create");
    for (k = 0; k < nq; k++) {
        double qx, qy, sum = 0, mx = 0, my = 0, f, scale;
        int r;
        if (quarter) {
            qx = minx + 0.25 * (double)(t_rand(&seed) % (uint64_t)(4 * (maxx - minx) + 1));
            qy = miny + 0.25 * (double)(t_rand(&seed) % (uint64_t)(4 * (maxy - miny) + 1));
        } else {
            qx = minx + t_unif(&seed) * (maxx - minx);
            qy = miny + t_unif(&seed) * (maxy - miny);
        }
        r = vt_sibson_coords(s, qx, qy, ids, w, 512, &nn);
        if (r == VT_E_OUTSIDE)
            continue;
        CHECK(r == VT_OK, "%s: coords: %s", name, vt_strerror(r));
        if (r != VT_OK)
            continue;
        ninside++;
        for (i = 0; i < nn; i++) {
            sum += w[i];
            mx += w[i] * sx[ids[i]];
            my += w[i] * sy[ids[i]];
            CHECK(w[i] >= -1e-12, "%s: negative weight %g", name, w[i]);
        }
        scale = fabs(qx) + fabs(qy) + 1;
        CHECK(fabs(sum - 1) <= 1e-12, "%s: weights sum to 1 + %g", name, sum - 1);
        CHECK(fabs(mx - qx) <= 1e-12 * scale && fabs(my - qy) <= 1e-12 * scale,
              "%s: linear precision: (%.17g,%.17g) for q (%.17g,%.17g)", name, mx, my, qx, qy);
        CHECK(vt_sibson_value(s, lin, 1, qx, qy, &f) == VT_OK, "%s: value", name);
        CHECK(fabs(f - (3 * qx - 2 * qy + 7)) <= 1e-12 * (3 * scale + 7),
              "%s: linear function not reproduced: %.17g vs %.17g", name, f, 3 * qx - 2 * qy + 7);
        if (nn > 2) { /* 1 or 2 neighbours: at a site or on the hull (the 1-D limit) */
            ref_sibson(sx, sy, ns, qx, qy, wref);
            {
                double got = 0;
                for (i = 0; i < nn; i++) {
                    double e = fabs(w[i] - wref[ids[i]]);
                    got += wref[ids[i]];
                    if (e > maxerr)
                        maxerr = e;
                    CHECK(e <= 1e-9, "%s: weight of site %lu at (%.17g, %.17g): %.17g, brute %.17g",
                          name, (unsigned long)ids[i], qx, qy, w[i], wref[ids[i]]);
                }
                CHECK(fabs(got - 1) <= 1e-9, "%s: brute-force neighbours missing (%.3g)", name,
                      1 - got);
            }
        }
    }
    printf("%s: %zu sites, %zu queries inside, max weight error vs brute force %.3g\n", name, ns,
           ninside, maxerr);
    vt_sibson_destroy(s);
    vt_delaunay_destroy(dt);
    free(sx), free(sy), free(wref), free(lin);
}

/* Reflection x -> X - x changes the lexicographic perturbation and so the chosen
 * cocircular diagonals; the interpolant must not notice. */
static void check_diagonal_invariance(void)
{
    static int32_t xy[2 * 30 * 30], xr[2 * 30 * 30];
    size_t n = gen_grid(xy, 30, 30, 2), i, k;
    double *sx, *sy, *rx, *ry, *fa, *fb;
    vt_delaunay *a, *b;
    vt_sibson *sa, *sb;
    uint64_t seed = 42;
    double maxd = 0;
    for (i = 0; i < n; i++)
        xr[2 * i] = 58 - xy[2 * i], xr[2 * i + 1] = xy[2 * i + 1];
    a = build(xy, n, &sx, &sy);
    b = build(xr, n, &rx, &ry);
    fa = malloc(n * sizeof *fa);
    fb = malloc(n * sizeof *fb);
    for (i = 0; i < n; i++) {
        fa[i] = sin(0.3 * sx[i]) * cos(0.2 * sy[i]) + 0.01 * sx[i] * sy[i];
        fb[i] = sin(0.3 * (58 - rx[i])) * cos(0.2 * ry[i]) + 0.01 * (58 - rx[i]) * ry[i];
    }
    vt_sibson_create(a, NULL, &sa);
    vt_sibson_create(b, NULL, &sb);
    for (k = 0; k < 20000; k++) {
        double qx = 0.25 * (double)(t_rand(&seed) % 233), qy = 0.25 * (double)(t_rand(&seed) % 233);
        double va, vb;
        int ra = vt_sibson_value(sa, fa, 1, qx, qy, &va);
        int rb = vt_sibson_value(sb, fb, 1, 58 - qx, qy, &vb);
        CHECK(ra == rb, "reflection changes the status");
        if (ra == VT_OK) {
            double d = fabs(va - vb) / (fabs(va) + 1e-300);
            if (d > maxd)
                maxd = d;
            CHECK(fabs(va - vb) <= 1e-12 * (fabs(va) + 1),
                  "diagonal choice changes f at (%g,%g): %.17g vs %.17g", qx, qy, va, vb);
        }
    }
    printf("grid reflection: max relative difference %.3g\n", maxd);
    vt_sibson_destroy(sa), vt_sibson_destroy(sb);
    vt_delaunay_destroy(a), vt_delaunay_destroy(b);
    free(sx), free(sy), free(rx), free(ry), free(fa), free(fb);
}

static void check_sites_hull_continuity_status(void)
{
    static int32_t xy[2 * 400];
    size_t n = gen_uniform(xy, 300, 1000, 9), i, ns;
    double *sx, *sy, *f, v, prev = NAN, maxjump = 0;
    vt_delaunay *dt = build(xy, n, &sx, &sy);
    vt_sibson *s;
    uint32_t ids[64];
    double w[64];
    size_t nn;
    uint64_t seed = 5;

    ns = vt_delaunay_site_count(dt);
    f = malloc(3 * ns * sizeof *f);
    for (i = 0; i < ns; i++) {
        f[i] = t_unif(&seed);
        f[ns + 3 * 0] = 0; /* keep the compiler quiet about f's tail */
    }
    for (i = 0; i < ns; i++) {
        f[3 * i] = sx[i], f[3 * i + 1] = t_unif(&seed), f[3 * i + 2] = -2 * sy[i];
    }
    vt_sibson_create(dt, NULL, &s);
    /* at a site: weight 1 on it */
    for (i = 0; i < ns; i++) {
        int r = vt_sibson_coords(s, sx[i], sy[i], ids, w, 64, &nn);
        CHECK(r == VT_OK && nn == 1 && ids[0] == i && w[0] == 1.0, "site %zu not reproduced", i);
    }
    /* vector values: component-wise equal to scalar evaluation of each component */
    {
        double out[3], one, *comp = malloc(ns * sizeof *comp);
        int k;
        for (k = 0; k < 3; k++) {
            size_t q;
            for (i = 0; i < ns; i++)
                comp[i] = f[3 * i + k];
            for (q = 0; q < 200; q++) {
                double qx = 300 + 400 * t_unif(&seed), qy = 300 + 400 * t_unif(&seed);
                if (vt_sibson_value(s, f, 3, qx, qy, out) != VT_OK)
                    continue;
                vt_sibson_value(s, comp, 1, qx, qy, &one);
                CHECK(one == out[k], "vector component %d differs", k);
            }
        }
        free(comp);
    }
    /* continuity along a segment crossing many cells */
    for (i = 0; i < ns; i++)
        f[i] = t_unif(&seed);
    for (i = 0; i <= 100000; i++) {
        double qx = 200 + 600 * (double)i / 100000, qy = 300 + 400 * (double)i / 100000;
        if (vt_sibson_value(s, f, 1, qx, qy, &v) != VT_OK) {
            prev = NAN;
            continue;
        }
        if (!isnan(prev) && fabs(v - prev) > maxjump)
            maxjump = fabs(v - prev);
        prev = v;
    }
    CHECK(maxjump < 2e-3, "jump of %g along a segment with step 0.007", maxjump);
    printf("continuity: max jump %.3g over steps of 0.0072\n", maxjump);
    /* outside, bad input */
    CHECK(vt_sibson_value(s, f, 1, -5, 500, &v) == VT_E_OUTSIDE, "outside");
    CHECK(vt_sibson_value(s, f, 1, NAN, 500, &v) == VT_E_NONFINITE, "NaN");
    CHECK(vt_sibson_value(s, f, 1, 1e300, 500, &v) == VT_E_RANGE, "huge");
    {
        size_t nout = 99;
        double q[6] = { 500, 500, -1, -1, 501, 500.5 }, out[3];
        CHECK(vt_sibson_batch(s, f, 1, 3, q, out, &nout) == VT_OK && nout == 1 && isnan(out[1]),
              "batch with one outside point");
        vt_sibson_value(s, f, 1, 500, 500, &v);
        CHECK(out[0] == v, "batch equals single evaluation");
    }
    vt_sibson_destroy(s);
    vt_delaunay_destroy(dt);
    free(sx), free(sy), free(f);

    /* hull edges of a grid: linear along the edge */
    {
        static int32_t g[2 * 11 * 11];
        double *gx, *gy, *gf;
        size_t gn = gen_grid(g, 11, 11, 10);
        vt_delaunay *gd = build(g, gn, &gx, &gy);
        vt_sibson *gs;
        gf = malloc(gn * sizeof *gf);
        for (i = 0; i < gn; i++)
            gf[i] = gx[i] * gx[i] + gy[i];
        vt_sibson_create(gd, NULL, &gs);
        CHECK(vt_sibson_coords(gs, 37.5, 0, ids, w, 64, &nn) == VT_OK && nn == 2, "hull edge");
        CHECK(vt_sibson_value(gs, gf, 1, 37.5, 0, &v) == VT_OK &&
                  fabs(v - (0.25 * 900 + 0.75 * 1600)) < 1e-9,
              "hull edge interpolation %g", v);
        CHECK(vt_sibson_value(gs, gf, 1, 100, 55, &v) == VT_OK && fabs(v - (10000 + 55)) < 1e-9,
              "right hull edge %g", v);
        CHECK(vt_sibson_value(gs, gf, 1, 100.5, 55, &v) == VT_E_OUTSIDE, "just outside");
        /* raster = single evaluations */
        {
            double *ras = malloc(41 * 41 * sizeof *ras), one;
            size_t nout, r, c;
            CHECK(vt_sibson_raster(gs, gf, 1, -1, -1, 2.55, 2.55, 41, 41, ras, &nout) == VT_OK,
                  "raster");
            for (r = 0; r < 41; r++)
                for (c = 0; c < 41; c++) {
                    int st = vt_sibson_value(gs, gf, 1, -1 + c * 2.55, -1 + r * 2.55, &one);
                    CHECK((st == VT_E_OUTSIDE && isnan(ras[r * 41 + c])) ||
                              (st == VT_OK && one == ras[r * 41 + c]),
                          "raster (%zu,%zu) differs", r, c);
                }
            free(ras);
        }
        vt_sibson_destroy(gs);
        vt_delaunay_destroy(gd);
        free(gx), free(gy), free(gf);
    }
    /* degenerate triangulation */
    {
        vt_delaunay *d;
        vt_sibson *ds;
        vt_delaunay_create(0, NULL, &d);
        vt_delaunay_insert(d, 0, 0, VT_NO_SITE, NULL);
        vt_delaunay_insert(d, 5, 5, VT_NO_SITE, NULL);
        vt_sibson_create(d, NULL, &ds);
        CHECK(vt_sibson_coords(ds, 2, 2, ids, w, 64, &nn) == VT_E_DEGENERATE, "degenerate");
        vt_sibson_destroy(ds);
        vt_delaunay_destroy(d);
    }
}

/* ---- change sets ------------------------------------------------------------------- */

struct snap {
    size_t nn;
    uint32_t ids[64];
    double w[64];
};

static void eval_all(vt_sibson *s, vt_samples *S, struct snap *out)
{
    size_t i, n = vt_samples_count(S);
    for (i = 0; i < n; i++) {
        double x, y;
        vt_samples_position(S, i, &x, &y);
        out[i].nn = 0;
        if (vt_sibson_coords(s, x, y, out[i].ids, out[i].w, 64, &out[i].nn) != VT_OK)
            out[i].nn = (size_t)-1;
    }
}

static int snap_eq(const struct snap *a, const struct snap *b)
{
    return a->nn == b->nn &&
           (a->nn == (size_t)-1 || (memcmp(a->ids, b->ids, a->nn * sizeof a->ids[0]) == 0 &&
                                    memcmp(a->w, b->w, a->nn * sizeof a->w[0]) == 0));
}

static void check_change_sets(const char *name, int grid, uint64_t seed, int outside)
{
    const uint32_t W = 48, H = 40;
    size_t n = grid ? (size_t)W * H : 1500, i, step, total = 0;
    double *xy = malloc(2 * n * sizeof *xy);
    uint8_t *valid = malloc(n);
    struct snap *before = malloc(n * sizeof *before), *after = malloc(n * sizeof *after);
    vt_delaunay *dt;
    vt_samples *S;
    vt_sibson *s;
    int32_t corners[8];
    int r;

    vt_delaunay_create(0, NULL, &dt);
    if (grid) {
        corners[0] = 0, corners[1] = 0, corners[2] = (int32_t)W - 1, corners[3] = 0;
        corners[4] = (int32_t)W - 1, corners[5] = (int32_t)H - 1, corners[6] = 0,
        corners[7] = (int32_t)H - 1;
        for (i = 0; i < n; i++)
            valid[i] = (t_rand(&seed) % 10) != 0; /* 10% no-data */
    } else {
        corners[0] = 0, corners[1] = 0, corners[2] = 999, corners[3] = 0;
        corners[4] = 999, corners[5] = 999, corners[6] = 0, corners[7] = 999;
        for (i = 0; i < n; i++) {
            valid[i] = (t_rand(&seed) % 10) != 0; /* 10% no-data */
            /* half on the integer lattice (exactly on many circumcircles), half anywhere */
            xy[2 * i] = (i % 2) ? (double)t_randint(&seed, 1000) : 999 * t_unif(&seed);
            xy[2 * i + 1] = (i % 2) ? (double)t_randint(&seed, 1000) : 999 * t_unif(&seed);
        }
    }
    if (outside) { /* a small interior start: later insertions grow the hull */
        if (grid) {
            corners[0] = 20, corners[1] = 15, corners[2] = 26, corners[3] = 15;
            corners[4] = 23, corners[5] = 20;
        } else {
            corners[0] = 450, corners[1] = 450, corners[2] = 550, corners[3] = 450;
            corners[4] = 500, corners[5] = 540;
        }
        vt_delaunay_insert_batch(dt, 3, corners, NULL, NULL);
    } else {
        vt_delaunay_insert_batch(dt, 4, corners, NULL, NULL);
    }
    r = grid ? vt_samples_create_grid(dt, W, H, valid, NULL, &S)
             : vt_samples_create(dt, n, xy, valid, NULL, &S);
    CHECK(r == VT_OK, "%s: samples create: %s", name, vt_strerror(r));
    vt_sibson_create(dt, NULL, &s);
    eval_all(s, S, before);
    for (step = 0; step < 70; step++) {
        int32_t x = grid ? t_randint(&seed, (int32_t)W) : t_randint(&seed, 1000);
        int32_t y = grid ? t_randint(&seed, (int32_t)H) : t_randint(&seed, 1000);
        uint32_t id;
        const uint32_t *changed, *moved, *prev;
        size_t nchanged, nmoved, k = 0, j;
        if (grid && step % 3 == 0) { /* sometimes a cocircular configuration on purpose */
            x = (int32_t)(2 * (step % (W / 2))), y = (int32_t)(2 * ((step / 3) % (H / 2)));
        }
        if (vt_delaunay_insert(dt, x, y, VT_NO_SITE, &id) != VT_OK)
            continue;
        r = vt_samples_update(S, dt, id, &changed, &nchanged, &moved, &prev, &nmoved);
        CHECK(r == VT_OK, "%s: update: %s", name, vt_strerror(r));
        eval_all(s, S, after);
        for (i = 0; i < n; i++) {
            int differs = !snap_eq(&before[i], &after[i]);
            int listed = k < nchanged && changed[k] == i;
            if (!valid[i]) {
                CHECK(!listed, "%s: no-data sample listed", name);
                if (listed)
                    k++;
                continue;
            }
            if (listed)
                k++;
            CHECK(differs == listed, "%s: step %zu sample %zu: value %s but %s in the change set",
                  name, step, i, differs ? "changed" : "unchanged", listed ? "" : "not");
            if (getenv("VT_DEBUG_CS") && differs != listed) {
                size_t q;
                fprintf(stderr, "  inserted (%d,%d); before nn=%zu:", x, y, before[i].nn);
                for (q = 0; before[i].nn != (size_t)-1 && q < before[i].nn; q++)
                    fprintf(stderr, " %u:%.17g", before[i].ids[q], before[i].w[q]);
                fprintf(stderr, "\n  after nn=%zu:", after[i].nn);
                for (q = 0; after[i].nn != (size_t)-1 && q < after[i].nn; q++)
                    fprintf(stderr, " %u:%.17g", after[i].ids[q], after[i].w[q]);
                fprintf(stderr, "\n");
            }
        }
        /* owners: brute-force nearest with the tie rule */
        for (i = 0; i < n; i++) {
            double qx, qy, best = INFINITY;
            uint32_t bi = VT_NO_SITE, v;
            size_t ns = vt_delaunay_site_count(dt);
            if (!valid[i])
                continue;
            vt_samples_position(S, i, &qx, &qy);
            for (v = 0; v < ns; v++) {
                int32_t sx, sy;
                double d;
                vt_delaunay_site(dt, v, &sx, &sy);
                d = (sx - qx) * (sx - qx) + (sy - qy) * (sy - qy);
                if (d < best) {
                    best = d, bi = v;
                } else if (d == best) {
                    int32_t bx, by;
                    vt_delaunay_site(dt, bi, &bx, &by);
                    if (sx < bx || (sx == bx && sy < by))
                        bi = v;
                }
            }
            CHECK(vt_samples_owner(S, i) == bi, "%s: owner of sample %zu is %lu, brute force %lu",
                  name, i, (unsigned long)vt_samples_owner(S, i), (unsigned long)bi);
        }
        for (j = 0; j < nmoved; j++)
            CHECK(vt_samples_owner(S, moved[j]) == id && prev[j] != id, "%s: moved list", name);
        total += nchanged;
        memcpy(before, after, n * sizeof *before);
    }
    printf("%s: change sets exact over 70 insertions (%zu samples listed in all)\n", name, total);
    vt_sibson_destroy(s);
    vt_samples_destroy(S);
    vt_delaunay_destroy(dt);
    free(xy), free(valid), free(before), free(after);
}

/* ---- owners and classes of a new sample set ------------------------------------ */

static int64_t cross3(const int64_t *o, const int64_t *a, const int64_t *b)
{
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

static int cmp_xy(const void *a, const void *b)
{
    const int64_t *p = a, *q = b;
    return p[0] != q[0] ? (p[0] < q[0] ? -1 : 1) : p[1] != q[1] ? (p[1] < q[1] ? -1 : 1) : 0;
}

/* A grid sample set over 3..24 sites (at most 16 take the direct path, more the
 * walks): every owner is vt_delaunay_nearest's, every class the one an integer convex
 * hull (monotone chain, strict vertices) gives. */
static void check_initial_owners(void)
{
    uint64_t seed = 99;
    int rep;
    for (rep = 0; rep < 120; rep++) {
        const uint32_t W = 23 + (uint32_t)(rep % 5), H = 17 + (uint32_t)(rep % 3);
        uint32_t sx = rep % 4 == 3 ? 3 : 1, sy = rep % 6 == 5 ? 2 : 1, k;
        size_t nsite = 3 + (size_t)t_randint(&seed, 22), i, nh = 0, ns = 0, bad_o = 0, bad_c = 0;
        int64_t pts[2 * 32], hull[2 * 70];
        vt_delaunay *dt;
        vt_samples *S = NULL;
        const uint16_t *cls; /* the class: & VT__CLS_MASK */
        vt_delaunay_create(0, NULL, &dt);
        for (i = 0; i < nsite; i++) {
            int32_t x, y;
            uint32_t id;
            if (rep % 3 == 0) /* even lattice points: squares of cocircular sites */
                x = 2 * t_randint(&seed, (int32_t)W / 2), y = 2 * t_randint(&seed, (int32_t)H / 2);
            else if (rep % 3 == 1 && i < 4) /* the corners, then a few more */
                x = i % 2 ? (int32_t)W - 1 : 0, y = i / 2 ? (int32_t)H - 1 : 0;
            else
                x = t_randint(&seed, (int32_t)W), y = t_randint(&seed, (int32_t)H);
            if (vt_delaunay_insert(dt, x * (int32_t)sx, y * (int32_t)sy, VT_NO_SITE, &id) == VT_OK)
                pts[2 * ns] = x * (int64_t)sx, pts[2 * ns + 1] = y * (int64_t)sy, ns++;
        }
        if (vt_samples_create_grid_scaled(dt, W, H, sx, sy, NULL, NULL, &S) != VT_OK) {
            vt_delaunay_destroy(dt); /* collinear sites: no 2-D set */
            continue;
        }
        qsort(pts, ns, 2 * sizeof *pts, cmp_xy);
        for (i = 0; i < ns; i++) { /* lower hull */
            while (nh >= 2 && cross3(&hull[2 * (nh - 2)], &hull[2 * (nh - 1)], &pts[2 * i]) <= 0)
                nh--;
            hull[2 * nh] = pts[2 * i], hull[2 * nh + 1] = pts[2 * i + 1], nh++;
        }
        {
            size_t lower = nh + 1;
            for (i = ns - 1; i-- > 0;) { /* upper hull */
                while (nh >= lower &&
                       cross3(&hull[2 * (nh - 2)], &hull[2 * (nh - 1)], &pts[2 * i]) <= 0)
                    nh--;
                hull[2 * nh] = pts[2 * i], hull[2 * nh + 1] = pts[2 * i + 1], nh++;
            }
            nh--; /* the first point closes the cycle */
        }
        cls = vt__samples_classes(S);
        for (k = 0; k < W * H; k++) {
            int64_t q[2];
            uint32_t o = VT_NO_SITE;
            int out = 0, on = 0, at = 0, want;
            q[0] = (int64_t)(k % W) * sx, q[1] = (int64_t)(k / W) * sy;
            vt_delaunay_nearest(dt, (double)q[0], (double)q[1], VT_NO_SITE, &o);
            bad_o += o != vt_samples_owner(S, k);
            for (i = 0; i < nh; i++) {
                int64_t c = cross3(&hull[2 * i], &hull[2 * ((i + 1) % nh)], q);
                out |= c < 0, on |= c == 0;
            }
            for (i = 0; i < ns; i++)
                at |= pts[2 * i] == q[0] && pts[2 * i + 1] == q[1];
            want = out ? VT__CLS_OUTSIDE : on && !at ? VT__CLS_HULL : VT__CLS_INSIDE;
            bad_c += (int)(cls[k] & VT__CLS_MASK) != want;
        }
        CHECK(bad_o == 0, "initial owners, %zu sites, rep %d: %zu differ from the nearest site", ns,
              rep, bad_o);
        CHECK(bad_c == 0, "initial classes, %zu sites, rep %d: %zu differ from the hull's", ns, rep,
              bad_c);
        vt_samples_destroy(S);
        vt_delaunay_destroy(dt);
    }
}

/* Exact incircle of small lattice points: > 0 when d is strictly inside circle abc (CCW). */
static int incircle_small(const int32_t *a, const int32_t *b, const int32_t *c, int64_t dx,
                          int64_t dy)
{
    int64_t ax = a[0] - dx, ay = a[1] - dy, bx = b[0] - dx, by = b[1] - dy, cx = c[0] - dx,
            cy = c[1] - dy;
    __int128 det = (__int128)(ax * ax + ay * ay) * (bx * cy - by * cx) -
                   (__int128)(bx * bx + by * by) * (ax * cy - ay * cx) +
                   (__int128)(cx * cx + cy * cy) * (ax * by - ay * bx);
    return det > 0 ? 1 : det < 0 ? -1 : 0;
}

/* First insertions into fresh grid sample sets - anywhere, or on and next to each
 * border: the star's circles reach past the grid, so rows have spans clipped to
 * column 0
 * (a row once got less room than such a union needed; the sanitizer builds catch any
 * overrun), and the interior change set equals a brute force over the created circles. */
static void check_border_stars(void)
{
    uint64_t seed = 5;
    int rep;
    for (rep = 0; rep < 400; rep++) {
        uint32_t W = 16 + (uint32_t)(rep % 29), H = 12 + (uint32_t)(rep % 17), id, k;
        int32_t corners[8], x, y;
        uint32_t *tri = NULL;
        const uint32_t *ch, *mv, *pv;
        const uint16_t *cls; /* the class: & VT__CLS_MASK */
        size_t nch, nmv, nt = 0, i, bad = 0, want = 0, got = 0;
        uint8_t *in = calloc((size_t)W * H, 1);
        vt_delaunay *dt;
        vt_samples *S = NULL;
        corners[0] = 0, corners[1] = 0, corners[2] = (int32_t)W - 1, corners[3] = 0;
        corners[4] = (int32_t)W - 1, corners[5] = (int32_t)H - 1, corners[6] = 0;
        corners[7] = (int32_t)H - 1;
        vt_delaunay_create(0, NULL, &dt);
        vt_delaunay_insert_batch(dt, 4, corners, NULL, NULL);
        vt_samples_create_grid(dt, W, H, NULL, NULL, &S);
        x = 1 + t_randint(&seed, (int32_t)W - 2), y = 1 + t_randint(&seed, (int32_t)H - 2);
        switch (rep % 5) { /* on or next to a border, or anywhere */
        case 0: x = rep % 2; break;
        case 1: y = rep % 2; break;
        case 2: x = (int32_t)W - 1 - rep % 2; break;
        case 3: y = (int32_t)H - 1 - rep % 2; break;
        default: break;
        }
        if (vt_delaunay_insert(dt, x, y, VT_NO_SITE, &id) != VT_OK ||
            vt_samples_update(S, dt, id, &ch, &nch, &mv, &pv, &nmv) != VT_OK) {
            CHECK(0, "border star %d: insertion or update failed", rep);
            goto next;
        }
        vt_delaunay_triangles(dt, NULL, 0, &nt);
        tri = malloc(3 * nt * sizeof *tri + 1);
        vt_delaunay_triangles(dt, tri, nt, &nt);
        cls = vt__samples_classes(S);
        for (i = 0; i < nch; i++)
            in[ch[i]] = 1;
        for (k = 0; k < W * H; k++) {
            int64_t qx = k % W, qy = k / W;
            int inside = 0;
            size_t t;
            if ((cls[k] & VT__CLS_MASK) != VT__CLS_INSIDE || (qx == x && qy == y))
                continue; /* the interior part only: not at the site, not on the hull */
            for (t = 0; t < nt && !inside; t++) {
                int32_t p[3][2];
                int j, star = 0;
                for (j = 0; j < 3; j++) {
                    vt_delaunay_site(dt, tri[3 * t + j], &p[j][0], &p[j][1]);
                    star |= tri[3 * t + j] == id;
                }
                inside = star && incircle_small(p[0], p[1], p[2], qx, qy) > 0;
            }
            want += (size_t)inside, got += in[k];
            bad += (size_t)(inside != in[k]);
        }
        CHECK(bad == 0, "border star %d (%ux%u, site %d,%d): %zu of %zu interior samples wrong",
              rep, W, H, x, y, bad, want);
    next:
        free(tri);
        free(in);
        vt_samples_destroy(S);
        vt_delaunay_destroy(dt);
    }
}

int main(void)
{
    static int32_t xy[2 * 5000];
    size_t n;
    n = gen_uniform(xy, 300, 1 << 20, 1);
    check_against_reference("uniform", xy, n, 10000, 0, 2);
    n = gen_uniform(xy, 300, 40, 3); /* small lattice: cocircular, duplicates */
    check_against_reference("small-lattice-quarter-queries", xy, n, 10000, 1, 4);
    n = gen_grid(xy, 16, 16, 1);
    check_against_reference("grid-quarter-queries", xy, n, 10000, 1, 6);
    n = gen_clustered(xy, 300, 1 << 16, 7);
    check_against_reference("clustered", xy, n, 5000, 0, 8);
    n = gen_cocircular(xy, 400);
    xy[2 * n] = 40000, xy[2 * n + 1] = 40000;
    check_against_reference("cocircular-plus-centre", xy, n + 1, 2000, 0, 10);
    check_diagonal_invariance();
    check_sites_hull_continuity_status();
    check_initial_owners();
    check_border_stars();
    check_change_sets("change-set-grid", 1, 11, 0);
    check_change_sets("change-set-scattered", 0, 12, 0);
    check_change_sets("change-set-grid-hull-grows", 1, 13, 1);
    check_change_sets("change-set-scattered-hull-grows", 0, 14, 1);
    return t_report("test_sibson");
}
