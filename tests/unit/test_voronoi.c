/*
 * test_voronoi.c - clipped Voronoi tiles against a brute-force construction (hull
 * polygon clipped by the bisectors of every other site), tile areas summing to the
 * hull area, known grid tile areas, and ownership of tile centroids; the boxes of
 * vt__tile_box hold every lattice point of the hull that is nearest (ties: among the
 * nearest) to their site, by brute force.
 */
#include "voroterra/delaunay.h"
#include "voroterra/voronoi.h"
#include "delaunay/dt_internal.h"
#include "test_util.h"

/* Keep the part of polygon p (n vertices) with a*x + b*y <= c. */

static void run_case(const char *name, const int32_t *xy, size_t n, int brute)
{
    vt_delaunay *dt;
    vt_voronoi *vor;
    size_t i, nh, nverts, cap = 4096;
    uint32_t *hull;
    double *hp, *buf = malloc(2 * cap * sizeof *buf), *b1, *b2, sum = 0, hull_area, maxerr = 0;
    int r;

    vt_delaunay_create(0, NULL, &dt);
    CHECK(vt_delaunay_insert_batch(dt, n, xy, NULL, NULL) == VT_OK, "%s: batch", name);
    n = vt_delaunay_site_count(dt);
    r = vt_voronoi_create(dt, NULL, &vor);
    CHECK(r == VT_OK, "%s: voronoi create: %s", name, vt_strerror(r));
    vt_delaunay_hull(dt, NULL, 0, &nh);
    hull = malloc(nh * sizeof *hull);
    vt_delaunay_hull(dt, hull, nh, &nh);
    hp = malloc(2 * nh * sizeof *hp);
    for (i = 0; i < nh; i++) {
        int32_t x, y;
        vt_delaunay_site(dt, hull[i], &x, &y);
        hp[2 * i] = x, hp[2 * i + 1] = y;
    }
    hull_area = ref_area(hp, nh);
    CHECK(fabs(hull_area - vt_voronoi_hull_area(vor)) <= 1e-12 * hull_area,
          "%s: hull area %.17g vs %.17g", name, vt_voronoi_hull_area(vor), hull_area);
    b1 = malloc(2 * (nh + 8 * n + 16) * sizeof *b1);
    b2 = malloc(2 * (nh + 8 * n + 16) * sizeof *b2);

    for (i = 0; i < n; i++) {
        double area, cx = 0, cy = 0, ca = 0;
        size_t k;
        uint32_t owner;
        r = vt_voronoi_cell(vor, (uint32_t)i, buf, cap, &nverts, &area);
        CHECK(r == VT_OK, "%s: cell %zu: %s", name, i, vt_strerror(r));
        CHECK(area >= 0, "%s: negative tile area %g", name, area);
        CHECK(fabs(ref_area(buf, nverts) - area) <= 1e-9 * hull_area, "%s: area mismatch", name);
        sum += area;
        /* the centroid of a tile of positive area is owned by the tile's site */
        for (k = 0; k < nverts; k++) {
            const double *p = buf + 2 * k, *q = buf + 2 * ((k + 1) % nverts);
            double c = p[0] * q[1] - q[0] * p[1];
            ca += c, cx += (p[0] + q[0]) * c, cy += (p[1] + q[1]) * c;
        }
        if (area > 1e-6 * hull_area / (double)n) {
            int32_t sx, sy, ox, oy;
            cx /= 3 * ca, cy /= 3 * ca;
            CHECK(vt_voronoi_owner(dt, cx, cy, (uint32_t)i, &owner) == VT_OK, "%s: owner", name);
            vt_delaunay_site(dt, (uint32_t)i, &sx, &sy);
            vt_delaunay_site(dt, owner, &ox, &oy);
            /* an equidistant owner is possible only on a tile boundary */
            CHECK(owner == i || (double)(ox - cx) * (ox - cx) + (oy - cy) * (oy - cy) ==
                                    (double)(sx - cx) * (sx - cx) + (sy - cy) * (sy - cy),
                  "%s: centroid of tile %zu owned by %lu", name, i, (unsigned long)owner);
        }
        if (brute) {
            /* hull clipped by the bisector with every other site */
            size_t m = nh, j;
            int32_t sx, sy;
            double *src = b1, *dst = b2, *t;
            vt_delaunay_site(dt, (uint32_t)i, &sx, &sy);
            for (j = 0; j < nh; j++) /* in the frame of site i */
                src[2 * j] = hp[2 * j] - sx, src[2 * j + 1] = hp[2 * j + 1] - sy;
            for (j = 0; j < n && m; j++) {
                int32_t ux, uy;
                double dx, dy;
                if (j == i)
                    continue;
                vt_delaunay_site(dt, (uint32_t)j, &ux, &uy);
                dx = (double)ux - sx, dy = (double)uy - sy;
                /* keep x.d <= |d|^2/2 */
                m = ref_clip(src, m, dx, dy, 0.5 * (dx * dx + dy * dy), dst);
                t = src, src = dst, dst = t;
            }
            {
                double ra = ref_area(src, m), err = fabs(ra - area);
                if (err > maxerr)
                    maxerr = err;
                CHECK(err <= 1e-9 * hull_area, "%s: tile %zu area %.17g, brute force %.17g", name,
                      i, area, ra);
            }
        }
    }
    CHECK(fabs(sum - hull_area) <= 1e-9 * hull_area, "%s: tiles sum to %.17g, hull %.17g", name,
          sum, hull_area);
    printf("%s: n=%zu hull=%zu area=%g sum rel err %.3g brute max err %.3g\n", name, n, nh,
           hull_area, fabs(sum - hull_area) / hull_area, maxerr);
    free(hull), free(hp), free(buf), free(b1), free(b2);
    vt_voronoi_destroy(vor);
    vt_delaunay_destroy(dt);
}

/* Every lattice point q of the hull (all of them when the hull's box is small, else
 * nq random ones) lies in the box of each site nearest to it. */
static void check_boxes(const char *name, const int32_t *xy, size_t n, size_t nq, uint64_t seed)
{
    vt_delaunay *dt;
    size_t i, nh, q, tested = 0;
    uint32_t *hull;
    int64_t(*box)[4], bx0 = INT64_MAX, by0 = INT64_MAX, bx1 = INT64_MIN, by1 = INT64_MIN;
    int32_t *hp;
    double boxes = 0;
    int all;
    vt_delaunay_create(0, NULL, &dt);
    CHECK(vt_delaunay_insert_batch(dt, n, xy, NULL, NULL) == VT_OK, "%s: batch", name);
    n = vt_delaunay_site_count(dt);
    vt_delaunay_hull(dt, NULL, 0, &nh);
    hull = malloc(nh * sizeof *hull);
    hp = malloc(2 * nh * sizeof *hp);
    vt_delaunay_hull(dt, hull, nh, &nh);
    for (i = 0; i < nh; i++) {
        vt_delaunay_site(dt, hull[i], &hp[2 * i], &hp[2 * i + 1]);
        bx0 = hp[2 * i] < bx0 ? hp[2 * i] : bx0, bx1 = hp[2 * i] > bx1 ? hp[2 * i] : bx1;
        by0 = hp[2 * i + 1] < by0 ? hp[2 * i + 1] : by0;
        by1 = hp[2 * i + 1] > by1 ? hp[2 * i + 1] : by1;
    }
    box = malloc(n * sizeof *box);
    for (i = 0; i < n; i++) { /* (their sizes within the hull's box, for the record) */
        int64_t x0, y0, x1, y1;
        vt__tile_box(dt, (uint32_t)i, box[i]);
        x0 = box[i][0] > bx0 ? box[i][0] : bx0, x1 = box[i][2] < bx1 ? box[i][2] : bx1;
        y0 = box[i][1] > by0 ? box[i][1] : by0, y1 = box[i][3] < by1 ? box[i][3] : by1;
        boxes += (double)(x1 - x0 + 1) * (double)(y1 - y0 + 1);
    }
    all = (double)(bx1 - bx0 + 1) * (double)(by1 - by0 + 1) <= (double)nq;
    for (q = 0;; q++) {
        int64_t x, y;
        __int128 best = -1;
        size_t j;
        int inside = 1;
        if (all) {
            if (q >= (size_t)((bx1 - bx0 + 1) * (by1 - by0 + 1)))
                break;
            x = bx0 + (int64_t)(q % (size_t)(bx1 - bx0 + 1)),
            y = by0 + (int64_t)(q / (size_t)(bx1 - bx0 + 1));
        } else {
            if (q >= nq)
                break;
            x = bx0 + (int64_t)(t_rand(&seed) % (uint64_t)(bx1 - bx0 + 1));
            y = by0 + (int64_t)(t_rand(&seed) % (uint64_t)(by1 - by0 + 1));
        }
        for (j = 0; j < nh && inside; j++) /* CCW hull: q on no edge's right */
            inside = ref_orient(hp[2 * j], hp[2 * j + 1], hp[2 * ((j + 1) % nh)],
                                hp[2 * ((j + 1) % nh) + 1], x, y) >= 0;
        if (!inside)
            continue;
        tested++;
        for (j = 0; j < n; j++) {
            int32_t sx, sy;
            __int128 d;
            vt_delaunay_site(dt, (uint32_t)j, &sx, &sy);
            d = (__int128)(x - sx) * (x - sx) + (__int128)(y - sy) * (y - sy);
            if (best < 0 || d < best)
                best = d;
        }
        for (j = 0; j < n; j++) {
            int32_t sx, sy;
            vt_delaunay_site(dt, (uint32_t)j, &sx, &sy);
            if ((__int128)(x - sx) * (x - sx) + (__int128)(y - sy) * (y - sy) != best)
                continue;
            CHECK(x >= box[j][0] && x <= box[j][2] && y >= box[j][1] && y <= box[j][3],
                  "%s: (%lld,%lld) nearest to site %zu, outside its box [%lld,%lld]x[%lld,%lld]",
                  name, (long long)x, (long long)y, j, (long long)box[j][0], (long long)box[j][2],
                  (long long)box[j][1], (long long)box[j][3]);
        }
    }
    printf("%s: tile boxes hold their %zu lattice points; boxes / hull box %.3g\n", name, tested,
           boxes / ((double)(bx1 - bx0 + 1) * (double)(by1 - by0 + 1)));
    free(hull), free(hp), free(box);
    vt_delaunay_destroy(dt);
}

static void test_tile_boxes(void)
{
    int32_t *xy = malloc(2 * 4000 * sizeof *xy);
    size_t n, i, m;
    uint64_t seed = 5;
    n = gen_uniform(xy, 800, 300, 41);
    check_boxes("boxes-uniform", xy, n, 100000, 1);
    n = gen_uniform(xy, 600, VT_COORD_MAX, 42); /* the 128-bit circumcentres */
    check_boxes("boxes-uniform-large", xy, n, 20000, 2);
    n = gen_clustered(xy, 600, 400, 43);
    check_boxes("boxes-clustered", xy, n, 200000, 3);
    n = gen_grid(xy, 25, 20, 3);
    check_boxes("boxes-grid", xy, n, 100000, 4);
    n = gen_cocircular(xy, 300);
    check_boxes("boxes-cocircular", xy, n, 30000, 5);
    /* an encoder's sites: the corners of a grid, then random lattice points of it -
     * long, thin boundary tiles, flat triangles along the hull's sides */
    for (m = 0; m < 3; m++) {
        int32_t w = m == 2 ? 400 : 90, hh = m == 1 ? 7 : 60;
        n = 0;
        xy[n++] = 0, xy[n++] = 0, xy[n++] = w - 1, xy[n++] = 0;
        xy[n++] = w - 1, xy[n++] = hh - 1, xy[n++] = 0, xy[n++] = hh - 1;
        for (i = 0; i < (m == 2 ? 40u : 300u); i++) {
            int32_t side = t_randint(&seed, 3); /* a third on the boundary */
            xy[n++] = side == 0 ? 0 : t_randint(&seed, w);
            xy[n++] = side == 1 ? hh - 1 : t_randint(&seed, hh);
        }
        check_boxes(m == 0   ? "boxes-grid-subset"
                    : m == 1 ? "boxes-strip"
                             : "boxes-wide-few",
                    xy, n / 2, 100000, 6 + m);
    }
    {
        int32_t k = 0; /* collinear hull sides, one interior point */
        for (i = 0; i < 200; i++)
            xy[k++] = (int32_t)i, xy[k++] = 0;
        for (i = 0; i < 200; i++)
            xy[k++] = 0, xy[k++] = (int32_t)(i + 1);
        xy[k++] = 150, xy[k++] = 150;
        check_boxes("boxes-collinear-hull", xy, (size_t)k / 2, 100000, 9);
    }
    free(xy);
}

static void test_grid_areas(void)
{
    static int32_t xy[2 * 50 * 40];
    vt_delaunay *dt;
    vt_voronoi *vor;
    size_t n = gen_grid(xy, 50, 40, 3), i;
    vt_delaunay_create(0, NULL, &dt);
    vt_delaunay_insert_batch(dt, n, xy, NULL, NULL);
    vt_voronoi_create(dt, NULL, &vor);
    for (i = 0; i < n; i++) {
        double area, expect = 9.0;
        size_t nv;
        int32_t x, y;
        int edge;
        vt_delaunay_site(dt, (uint32_t)i, &x, &y);
        edge = (x == 0 || x == 49 * 3) + (y == 0 || y == 39 * 3);
        vt_voronoi_cell(vor, (uint32_t)i, NULL, 0, &nv, &area);
        if (edge == 1)
            expect = 4.5;
        if (edge == 2)
            expect = 2.25;
        CHECK(fabs(area - expect) <= 1e-12, "grid tile (%d,%d) area %.17g, expected %g", x, y, area,
              expect);
    }
    vt_voronoi_destroy(vor);
    vt_delaunay_destroy(dt);
}

int main(void)
{
    int32_t *xy = malloc(2 * 100000 * sizeof *xy);
    size_t n;
    vt_delaunay *dt;
    vt_voronoi *vor;

    vt_delaunay_create(0, NULL, &dt);
    CHECK(vt_voronoi_create(dt, NULL, &vor) == VT_E_DEGENERATE, "voronoi of empty set");
    CHECK(vt_voronoi_create(NULL, NULL, &vor) == VT_E_INVALID, "voronoi of NULL");
    vt_voronoi_destroy(NULL);
    vt_delaunay_destroy(dt);

    test_grid_areas();
    test_tile_boxes();
    n = gen_uniform(xy, 1500, 1 << 20, 21);
    run_case("uniform", xy, n, 1);
    n = gen_uniform(xy, 60000, VT_COORD_MAX, 22);
    run_case("uniform-large", xy, n, 0);
    n = gen_clustered(xy, 1500, 1 << 16, 23);
    run_case("clustered", xy, n, 1);
    n = gen_grid(xy, 30, 40, 1);
    run_case("grid", xy, n, 1);
    n = gen_grid(xy, 300, 300, 1);
    run_case("grid-300", xy, n, 0);
    n = gen_cocircular(xy, 400);
    run_case("cocircular", xy, n, 1);
    xy[2 * n] = 40000, xy[2 * n + 1] = 40000;
    run_case("cocircular-plus-centre", xy, n + 1, 1);
    {
        size_t i, m = 500; /* collinear hull sides */
        for (i = 0; i < m; i++)
            xy[2 * i] = (int32_t)i, xy[2 * i + 1] = 0;
        for (i = 0; i < m; i++)
            xy[2 * (m + i)] = 0, xy[2 * (m + i) + 1] = (int32_t)(i + 1);
        xy[4 * m] = 300, xy[4 * m + 1] = 300;
        run_case("collinear-hull", xy, 2 * m + 1, 1);
    }
    free(xy);
    return t_report("test_voronoi");
}
