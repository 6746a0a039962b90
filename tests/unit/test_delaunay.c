/*
 * test_delaunay.c - the triangulation against independent references: brute-force
 * hull and empty-circle tests, nearest-site queries by exhaustive search, Euler's
 * relation, canonical form under different insertion orders, bad input, allocation
 * failures.
 */
#include "voroterra/delaunay.h"
#include "test_util.h"

/* ---- references ----------------------------------------------------------------- */

static int cmp_xy(const void *a, const void *b)
{
    const int32_t *p = a, *q = b;
    if (p[0] != q[0])
        return p[0] < q[0] ? -1 : 1;
    if (p[1] != q[1])
        return p[1] < q[1] ? -1 : 1;
    return 0;
}

/* Distinct points, sorted lexicographically. */
static size_t dedupe(const int32_t *xy, size_t n, int32_t *out)
{
    size_t i, k = 0;
    memcpy(out, xy, 2 * n * sizeof *xy);
    qsort(out, n, 2 * sizeof *out, cmp_xy);
    for (i = 0; i < n; i++)
        if (k == 0 || cmp_xy(out + 2 * i, out + 2 * (k - 1)) != 0) {
            out[2 * k] = out[2 * i], out[2 * k + 1] = out[2 * i + 1];
            k++;
        }
    return k;
}

/* Andrew's monotone chain keeping collinear boundary points; input sorted, distinct,
 * not all collinear.  Output CCW starting at the lexicographically smallest point. */
static size_t ref_hull(const int32_t *s, size_t n, int32_t *h)
{
    size_t k = 0, i, lower;
    for (i = 0; i < n; i++) {
        while (k >= 2 && ref_orient(h[2 * (k - 2)], h[2 * (k - 2) + 1], h[2 * (k - 1)],
                                    h[2 * (k - 1) + 1], s[2 * i], s[2 * i + 1]) < 0)
            k--;
        h[2 * k] = s[2 * i], h[2 * k + 1] = s[2 * i + 1];
        k++;
    }
    lower = k;
    for (i = n - 1; i-- > 0;) {
        while (k > lower && ref_orient(h[2 * (k - 2)], h[2 * (k - 2) + 1], h[2 * (k - 1)],
                                       h[2 * (k - 1) + 1], s[2 * i], s[2 * i + 1]) < 0)
            k--;
        h[2 * k] = s[2 * i], h[2 * k + 1] = s[2 * i + 1];
        k++;
    }
    return k - 1; /* last point repeats the first */
}

struct edge {
    uint64_t a, b; /* position keys */
};

static int cmp_edge(const void *x, const void *y)
{
    const struct edge *p = x, *q = y;
    if (p->a != q->a)
        return p->a < q->a ? -1 : 1;
    if (p->b != q->b)
        return p->b < q->b ? -1 : 1;
    return 0;
}

static uint64_t key_of(int32_t x, int32_t y)
{
    return (uint64_t)(uint32_t)x << 32 | (uint32_t)y;
}

static int cmp_tri(const void *x, const void *y)
{
    const uint64_t *p = x, *q = y;
    int j;
    for (j = 0; j < 3; j++)
        if (p[j] != q[j])
            return p[j] < q[j] ? -1 : 1;
    return 0;
}

/* Canonical, order-independent description of a triangulation: every triangle as its
 * three position keys rotated to start at the smallest, then sorted. */
static uint64_t *canonical_tris(vt_delaunay *dt, size_t *nt)
{
    uint32_t *tri;
    uint64_t *c;
    size_t i;
    vt_delaunay_triangles(dt, NULL, 0, nt);
    tri = malloc(3 * *nt * sizeof *tri + 1);
    c = malloc(3 * *nt * sizeof *c + 1);
    vt_delaunay_triangles(dt, tri, *nt, nt);
    for (i = 0; i < *nt; i++) {
        uint64_t k[3];
        int j, m = 0;
        for (j = 0; j < 3; j++) {
            int32_t x, y;
            vt_delaunay_site(dt, tri[3 * i + j], &x, &y);
            k[j] = key_of(x, y);
        }
        for (j = 1; j < 3; j++)
            if (k[j] < k[m])
                m = j;
        for (j = 0; j < 3; j++)
            c[3 * i + j] = k[(m + j) % 3];
    }
    qsort(c, *nt, 3 * sizeof *c, cmp_tri);
    free(tri);
    return c;
}

/* ---- verification of one triangulation --------------------------------------------- */

static void verify(vt_delaunay *dt, const int32_t *distinct, size_t n, const char *name,
                   int brute_circle, size_t nqueries, uint64_t seed)
{
    int32_t *hull = malloc(2 * (n + 1) * sizeof *hull + 8);
    uint32_t *tri, *dh;
    size_t h = ref_hull(distinct, n, hull), nt, ndh, i, j;
    struct edge *edges;
    size_t ne, nundirected = 0, nhulledges = 0;
    int r;

    r = vt_delaunay_check(dt);
    CHECK(r == VT_OK, "%s: self-check: %s", name, vt_delaunay_errmsg(dt));
    CHECK(vt_delaunay_site_count(dt) == n, "%s: %zu sites, expected %zu", name,
          vt_delaunay_site_count(dt), n);

    /* hull vs brute force, same CCW cyclic order */
    vt_delaunay_hull(dt, NULL, 0, &ndh);
    dh = malloc(ndh * sizeof *dh + 4);
    vt_delaunay_hull(dt, dh, ndh, &ndh);
    CHECK(ndh == h, "%s: hull has %zu sites, brute force %zu", name, ndh, h);
    if (ndh == h) {
        size_t off = SIZE_MAX;
        for (i = 0; i < ndh; i++) {
            int32_t x, y;
            vt_delaunay_site(dt, dh[i], &x, &y);
            if (x == hull[0] && y == hull[1])
                off = i;
        }
        CHECK(off != SIZE_MAX, "%s: hull misses the leftmost point", name);
        for (i = 0; off != SIZE_MAX && i < h; i++) {
            int32_t x, y;
            vt_delaunay_site(dt, dh[(off + i) % ndh], &x, &y);
            CHECK(x == hull[2 * i] && y == hull[2 * i + 1], "%s: hull vertex %zu differs", name, i);
        }
    }

    /* triangles: count 2n-2-h, CCW, each directed edge once, Euler V - E + F = 1 */
    vt_delaunay_triangles(dt, NULL, 0, &nt);
    CHECK(nt == 2 * n - 2 - h, "%s: %zu triangles, expected 2n-2-h = %zu", name, nt, 2 * n - 2 - h);
    tri = malloc(3 * nt * sizeof *tri + 4);
    vt_delaunay_triangles(dt, tri, nt, &nt);
    edges = malloc(3 * nt * sizeof *edges + 16);
    ne = 0;
    for (i = 0; i < nt; i++) {
        int32_t p[3][2];
        for (j = 0; j < 3; j++)
            vt_delaunay_site(dt, tri[3 * i + j], &p[j][0], &p[j][1]);
        CHECK(ref_orient(p[0][0], p[0][1], p[1][0], p[1][1], p[2][0], p[2][1]) > 0,
              "%s: triangle %zu not CCW", name, i);
        for (j = 0; j < 3; j++) {
            edges[ne].a = key_of(p[j][0], p[j][1]);
            edges[ne].b = key_of(p[(j + 1) % 3][0], p[(j + 1) % 3][1]);
            ne++;
        }
    }
    qsort(edges, ne, sizeof *edges, cmp_edge);
    for (i = 0; i + 1 < ne; i++)
        CHECK(cmp_edge(&edges[i], &edges[i + 1]) != 0, "%s: directed edge repeated", name);
    for (i = 0; i < ne; i++) {
        struct edge rev = { edges[i].b, edges[i].a };
        int twin = bsearch(&rev, edges, ne, sizeof *edges, cmp_edge) != NULL;
        if (twin)
            nundirected++; /* counted twice */
        else
            nhulledges++;
    }
    CHECK(nhulledges == h, "%s: %zu edges without twin, hull has %zu", name, nhulledges, h);
    {
        long V = (long)n, E = (long)(nundirected / 2 + nhulledges), F = (long)nt;
        CHECK(V - E + F == 1, "%s: Euler V-E+F = %ld", name, V - E + F);
    }

    /* empty circumcircle with the independent exact predicate */
    for (i = 0; i < nt; i++) {
        int32_t p[3][2];
        size_t lo = 0, hi = n;
        if (!brute_circle) {
            if (i % 97 != 0)
                continue; /* a sample of triangles against every site */
        }
        for (j = 0; j < 3; j++)
            vt_delaunay_site(dt, tri[3 * i + j], &p[j][0], &p[j][1]);
        for (j = lo; j < hi; j++) {
            int s = ref_incircle(p[0][0], p[0][1], p[1][0], p[1][1], p[2][0], p[2][1],
                                 distinct[2 * j], distinct[2 * j + 1]);
            CHECK(s <= 0, "%s: site (%d,%d) strictly inside circumcircle of triangle %zu", name,
                  distinct[2 * j], distinct[2 * j + 1], i);
        }
    }

    /* nearest site on the quarter lattice, exhaustive and exact, ties to min (x, y) */
    {
        int32_t minx = distinct[0], maxx = distinct[2 * (n - 1)], miny = INT32_MAX, maxy = 0;
        uint32_t hint = VT_NO_SITE;
        for (i = 0; i < n; i++) {
            if (distinct[2 * i + 1] < miny)
                miny = distinct[2 * i + 1];
            if (distinct[2 * i + 1] > maxy)
                maxy = distinct[2 * i + 1];
        }
        for (i = 0; i < nqueries; i++) {
            int64_t qx4 = 4 * (int64_t)minx - 8 +
                          (int64_t)(t_rand(&seed) % (uint64_t)(4 * (int64_t)(maxx - minx) + 17));
            int64_t qy4 = 4 * (int64_t)miny - 8 +
                          (int64_t)(t_rand(&seed) % (uint64_t)(4 * (int64_t)(maxy - miny) + 17));
            __int128 best = -1;
            size_t bi = 0;
            uint32_t site;
            int32_t sx, sy;
            if (i % 4 == 0) { /* exactly at a site or a midpoint: ties */
                size_t a = t_rand(&seed) % n, b = t_rand(&seed) % n;
                qx4 = 2 * ((int64_t)distinct[2 * a] + distinct[2 * b]);
                qy4 = 2 * ((int64_t)distinct[2 * a + 1] + distinct[2 * b + 1]);
            }
            for (j = 0; j < n; j++) {
                __int128 dx = qx4 - 4 * (int64_t)distinct[2 * j],
                         dy = qy4 - 4 * (int64_t)distinct[2 * j + 1];
                __int128 d = dx * dx + dy * dy;
                if (best < 0 || d < best) /* sorted input: first minimum = smallest key */
                    best = d, bi = j;
            }
            r = vt_delaunay_nearest(dt, (double)qx4 / 4, (double)qy4 / 4, hint, &site);
            CHECK(r == VT_OK, "%s: nearest failed: %s", name, vt_strerror(r));
            vt_delaunay_site(dt, site, &sx, &sy);
            CHECK(sx == distinct[2 * bi] && sy == distinct[2 * bi + 1],
                  "%s: nearest of (%g,%g) is (%d,%d), brute force (%d,%d)", name, (double)qx4 / 4,
                  (double)qy4 / 4, sx, sy, distinct[2 * bi], distinct[2 * bi + 1]);
            if (i % 2)
                hint = site;
        }
    }
    free(hull);
    free(dh);
    free(tri);
    free(edges);
}

/* Build by batch, by one-at-a-time insertion in two random orders; verify the batch
 * build and require all three to be the same triangulation. */
static void run_case(const char *name, const int32_t *xy, size_t n, int brute_circle,
                     size_t nqueries)
{
    int32_t *distinct = malloc(2 * n * sizeof *distinct + 8), *sh;
    size_t nd = dedupe(xy, n, distinct), ndup = 0, i, nt0, nt1;
    uint32_t *ids = malloc(n * sizeof *ids + 4);
    vt_delaunay *dt, *dt2;
    uint64_t *c0, *c1;
    int r, pass;

    CHECK(vt_delaunay_create(0, NULL, &dt) == VT_OK, "create");
    r = vt_delaunay_insert_batch(dt, n, xy, ids, &ndup);
    CHECK(r == VT_OK, "%s: batch: %s (%s)", name, vt_strerror(r), vt_delaunay_errmsg(dt));
    CHECK(ndup == n - nd, "%s: %zu duplicates reported, %zu expected", name, ndup, n - nd);
    /* ids: every input point maps to the site at its position, and the ids used are
     * exactly 0..distinct-1 */
    {
        unsigned char *used = calloc(nd + 1, 1);
        size_t nused = 0;
        for (i = 0; i < n; i++) {
            int32_t x = -1, y = -1;
            CHECK(ids[i] < nd, "%s: id %lu out of range", name, (unsigned long)ids[i]);
            if (ids[i] >= nd)
                continue;
            vt_delaunay_site(dt, ids[i], &x, &y);
            CHECK(x == xy[2 * i] && y == xy[2 * i + 1], "%s: id of point %zu is wrong", name, i);
            nused += !used[ids[i]];
            used[ids[i]] = 1;
        }
        CHECK(nused == nd, "%s: %zu ids used for %zu distinct points", name, nused, nd);
        free(used);
    }
    verify(dt, distinct, nd, name, brute_circle, nqueries, 99);
    c0 = canonical_tris(dt, &nt0);

    sh = malloc(2 * n * sizeof *sh + 8);
    for (pass = 0; pass < 2; pass++) {
        uint32_t prev = VT_NO_SITE;
        size_t dups = 0;
        memcpy(sh, xy, 2 * n * sizeof *sh);
        shuffle_pts(sh, n, 1234 + (uint64_t)pass);
        vt_delaunay_create(n, NULL, &dt2);
        for (i = 0; i < n; i++) {
            uint32_t id;
            r = vt_delaunay_insert(dt2, sh[2 * i], sh[2 * i + 1], pass ? prev : VT_NO_SITE, &id);
            if (r == VT_E_DUPLICATE) {
                int32_t x, y;
                dups++;
                vt_delaunay_site(dt2, id, &x, &y);
                CHECK(x == sh[2 * i] && y == sh[2 * i + 1], "%s: duplicate id wrong", name);
                continue;
            }
            CHECK(r == VT_OK, "%s: insert %zu: %s", name, i, vt_strerror(r));
            prev = id;
        }
        CHECK(dups == n - nd, "%s: %zu duplicates refused, %zu expected", name, dups, n - nd);
        CHECK(vt_delaunay_check(dt2) == VT_OK, "%s: self-check (incremental): %s", name,
              vt_delaunay_errmsg(dt2));
        c1 = canonical_tris(dt2, &nt1);
        CHECK(nt1 == nt0 && memcmp(c0, c1, 3 * nt0 * sizeof *c0) == 0,
              "%s: insertion order %d gives a different triangulation", name, pass);
        free(c1);
        vt_delaunay_destroy(dt2);
    }
    printf("%s: n=%zu distinct=%zu triangles=%zu ok\n", name, n, nd, nt0);
    free(c0);
    free(sh);
    free(ids);
    free(distinct);
    vt_delaunay_destroy(dt);
}

/* ---- bad input and degenerate states ---------------------------------------------- */

static void test_bad_input(void)
{
    vt_delaunay *dt;
    uint32_t id, tri[3], site;
    int where, r;
    int32_t bad[6] = { 0, 0, -1, 5, 3, 3 };

    CHECK(vt_delaunay_create(0, NULL, NULL) == VT_E_INVALID, "create(NULL)");
    vt_delaunay_destroy(NULL);
    vt_delaunay_create(0, NULL, &dt);
    CHECK(vt_delaunay_insert(dt, -1, 0, VT_NO_SITE, &id) == VT_E_RANGE, "negative x");
    CHECK(vt_delaunay_insert(dt, 0, VT_COORD_MAX + 1, VT_NO_SITE, &id) == VT_E_RANGE,
          "y too large");
    CHECK(strstr(vt_delaunay_errmsg(dt), "outside") != NULL, "range message: %s",
          vt_delaunay_errmsg(dt));
    CHECK(vt_delaunay_insert_batch(dt, 3, bad, NULL, NULL) == VT_E_RANGE, "batch range");
    CHECK(strstr(vt_delaunay_errmsg(dt), "point 1") != NULL, "batch message names index: %s",
          vt_delaunay_errmsg(dt));
    CHECK(vt_delaunay_site_count(dt) == 0, "nothing inserted after range errors");

    /* collinear sites only: degenerate queries, duplicates still refused */
    CHECK(vt_delaunay_insert(dt, 0, 0, VT_NO_SITE, &id) == VT_OK, "insert");
    CHECK(vt_delaunay_insert(dt, 10, 10, VT_NO_SITE, &id) == VT_OK, "insert");
    CHECK(vt_delaunay_insert(dt, 5, 5, VT_NO_SITE, &id) == VT_OK, "insert");
    CHECK(vt_delaunay_insert(dt, 5, 5, VT_NO_SITE, &id) == VT_E_DUPLICATE && id == 2,
          "duplicate while degenerate");
    CHECK(!vt_delaunay_is_2d(dt), "collinear set is not 2-D");
    CHECK(vt_delaunay_triangle_count(dt) == 0, "no triangles");
    r = vt_delaunay_nearest(dt, 1, 1, VT_NO_SITE, &site);
    CHECK(r == VT_E_DEGENERATE, "nearest on degenerate: %s", vt_strerror(r));
    CHECK(vt_delaunay_locate(dt, 1, 1, VT_NO_SITE, tri, &where) == VT_E_DEGENERATE,
          "locate on degenerate");
    CHECK(vt_delaunay_check(dt) == VT_OK, "degenerate self-check");
    CHECK(vt_delaunay_insert(dt, 0, 10, 7, &id) == VT_E_INVALID, "bad hint");
    CHECK(vt_delaunay_insert(dt, 0, 10, VT_NO_SITE, &id) == VT_OK, "off-line point");
    CHECK(vt_delaunay_is_2d(dt), "now 2-D");
    CHECK(vt_delaunay_triangle_count(dt) == 2, "4 sites, 4 on the hull: 2 triangles, got %zu",
          vt_delaunay_triangle_count(dt));
    CHECK(vt_delaunay_check(dt) == VT_OK, "self-check: %s", vt_delaunay_errmsg(dt));
    CHECK(vt_delaunay_nearest(dt, NAN, 1, VT_NO_SITE, &site) == VT_E_NONFINITE, "NaN query");
    CHECK(vt_delaunay_nearest(dt, 1, INFINITY, VT_NO_SITE, &site) == VT_E_NONFINITE, "inf query");
    CHECK(vt_delaunay_locate(dt, 100, 100, VT_NO_SITE, tri, &where) == VT_OK &&
              where == VT_LOC_OUTSIDE,
          "outside location");
    CHECK(vt_delaunay_locate(dt, 5, 5, VT_NO_SITE, tri, &where) == VT_OK && where == VT_LOC_VERTEX,
          "vertex location");
    CHECK(vt_delaunay_locate(dt, 2.5, 2.5, VT_NO_SITE, tri, &where) == VT_OK &&
              where == VT_LOC_EDGE,
          "edge location %d", where);
    CHECK(vt_delaunay_locate(dt, 1, 3, VT_NO_SITE, tri, &where) == VT_OK && where == VT_LOC_INSIDE,
          "inside location %d", where);
    vt_delaunay_destroy(dt);
}

/* An allocator that fails the Nth allocation. */
struct failing {
    long countdown;
};

static void *fail_alloc(void *o, size_t n)
{
    struct failing *f = o;
    if (f->countdown-- == 0)
        return NULL;
    return malloc(n);
}

static void fail_free(void *o, void *p)
{
    (void)o;
    free(p);
}

static void test_alloc_failures(void)
{
    static int32_t xy[2 * 3000];
    long k;
    int succeeded = 0;
    gen_uniform(xy, 3000, 1 << 20, 5);
    for (k = 0; k < 200 && !succeeded; k++) {
        struct failing f = { k };
        struct vt_allocator al = { fail_alloc, fail_free, &f, NULL };
        vt_delaunay *dt = NULL;
        size_t i;
        int r = vt_delaunay_create(0, &al, &dt), ok = 1;
        if (r != VT_OK) {
            CHECK(r == VT_E_NOMEM && dt == NULL, "create under failure: %d", r);
            continue;
        }
        r = vt_delaunay_insert_batch(dt, 1000, xy, NULL, NULL);
        CHECK(r == VT_OK || r == VT_E_NOMEM, "batch under failure: %d", r);
        if (r != VT_OK)
            ok = 0;
        for (i = 1000; i < 3000 && ok; i++) {
            r = vt_delaunay_insert(dt, xy[2 * i], xy[2 * i + 1], VT_NO_SITE, NULL);
            CHECK(r == VT_OK || r == VT_E_NOMEM, "insert under failure: %d", r);
            if (r != VT_OK)
                ok = 0;
        }
        r = vt_delaunay_check(dt);
        CHECK(r == VT_OK, "self-check after allocation failure %ld: %s", k, vt_delaunay_errmsg(dt));
        if (ok)
            succeeded = 1;
        vt_delaunay_destroy(dt);
    }
    CHECK(succeeded, "never got past the allocation failures");
}

int main(int argc, char **argv)
{
    size_t n;
    int32_t *xy = malloc(2 * 200000 * sizeof *xy);
    int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;

    test_bad_input();
    test_alloc_failures();

    n = gen_uniform(xy, 20000, 1 << 24, 1);
    run_case("uniform", xy, n, 0, 10000);
    n = gen_uniform(xy, 2000, VT_COORD_MAX, 2);
    run_case("uniform-full-range", xy, n, 1, 10000);
    n = gen_uniform(xy, 3000, 60, 3); /* many duplicates, many cocircular */
    run_case("uniform-small-lattice", xy, n, 1, 10000);
    n = gen_clustered(xy, 20000, 1 << 20, 4);
    run_case("clustered", xy, n, 0, 10000);
    n = gen_grid(xy, quick ? 100 : 300, quick ? 100 : 300, 1);
    run_case("grid-300", xy, n, 0, 10000);
    n = gen_grid(xy, 40, 30, 7);
    run_case("grid-small", xy, n, 1, 10000);
    {
        /* collinear run, then one point off the line: inserted last, first, middle */
        size_t i, m = 1000;
        for (i = 0; i < m; i++)
            xy[2 * i] = (int32_t)(3 * i), xy[2 * i + 1] = (int32_t)(2 * i + 7);
        xy[2 * m] = 1500, xy[2 * m + 1] = 10;
        run_case("collinear-then-one-off", xy, m + 1, 1, 10000);
        xy[0] = 1500, xy[1] = 2000;
        run_case("one-off-first", xy, m + 1, 1, 10000);
        for (i = 0; i < m; i++) /* collinear on the hull: a triangle with dense edges */
            xy[2 * i] = (int32_t)i, xy[2 * i + 1] = 0;
        for (i = 0; i < m; i++)
            xy[2 * (m + i)] = 0, xy[2 * (m + i) + 1] = (int32_t)(i + 1);
        xy[4 * m] = 400, xy[4 * m + 1] = 400;
        run_case("collinear-hull", xy, 2 * m + 1, 1, 10000);
    }
    n = gen_cocircular(xy, 400);
    run_case("cocircular", xy, n, 1, 10000);
    xy[2 * n] = 40000, xy[2 * n + 1] = 40000;
    run_case("cocircular-plus-centre", xy, n + 1, 1, 10000);
    {
        /* duplicate-heavy: every point three times, shuffled */
        size_t i, m = 5000;
        gen_uniform(xy, m, 1 << 12, 8);
        for (i = 0; i < m; i++) {
            xy[2 * (m + i)] = xy[2 * i], xy[2 * (m + i) + 1] = xy[2 * i + 1];
            xy[2 * (2 * m + i)] = xy[2 * i], xy[2 * (2 * m + i) + 1] = xy[2 * i + 1];
        }
        shuffle_pts(xy, 3 * m, 77);
        run_case("duplicate-heavy", xy, 3 * m, 0, 10000);
    }
    free(xy);
    return t_report("test_delaunay");
}
