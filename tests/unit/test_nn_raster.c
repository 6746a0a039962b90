/*
 * test_nn_raster.c - the grid paths of the interpolation module: circumdisks row by
 * row (interp/disk.c) against the exact incircle test of every column, and the
 * local-term evaluator (interp/nn_raster.c) against the canonical Sibson evaluation
 * of every changed sample after each insertion - random and cocircular sites, scaled
 * lattices, a huge sliver circle - and over the whole grid at once, plus linear
 * precision and independence of the split into calls and workers, row by row or
 * sample by sample, and with or without the change set narrowing the search (bit for
 * bit).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "delaunay/dt_internal.h"
#include "interp/disk.h"
#include "interp/nn_raster.h"
#include "interp/samples_internal.h"
#include "voroterra/sibson.h"
#include "test_util.h"

/* ---- disk.c --------------------------------------------------------------------- */

static int pt_ccw(struct vt__pt a, struct vt__pt b, struct vt__pt c)
{
    return vt__orient2d_i(a, b, c) > 0;
}

/* Columns of rows around the circle against vt__incircle_i one by one. */
static void check_disk(const char *name, struct vt__pt a, struct vt__pt b, struct vt__pt c,
                       uint32_t sx, uint32_t sy, int64_t span, uint64_t *seed)
{
    struct vt__disk d;
    int64_t r0, r1, k;
    size_t bad = 0;
    if (!pt_ccw(a, b, c)) {
        struct vt__pt t = b;
        b = c, c = t;
    }
    vt__disk_init(&d, a, b, c);
    vt__disk_rows(&d, sy, &r0, &r1);
    for (k = 0; k < 40; k++) {
        /* rows near the top and bottom (tangent rows), through the centre, random */
        int64_t row = k < 6    ? r0 + k
                      : k < 12 ? r1 - (k - 6)
                      : k < 14 ? (int64_t)floor(d.cy / sy) + (k - 12)
                               : r0 + (int64_t)(t_unif(seed) * (double)(r1 - r0 + 1));
        int64_t cmid = (int64_t)floor(d.cx / sx), cmin = cmid - span, cmax = cmid + span, lo, hi,
                col;
        if (row < 0 || row * sy > VT_COORD_MAX)
            continue;
        if (cmin < 0)
            cmin = 0;
        if (cmax * sx > VT_COORD_MAX)
            cmax = VT_COORD_MAX / sx;
        vt__disk_cols(&d, row * sy, sx, cmin, cmax, &lo, &hi);
        for (col = cmin; col <= cmax; col++) {
            struct vt__pt q;
            int in;
            q.x = (int32_t)(col * sx), q.y = (int32_t)(row * sy);
            in = vt__incircle_i(a, b, c, q) > 0;
            if (in != (col >= lo && col <= hi) && bad++ < 3)
                CHECK(0, "%s: row %lld column %lld: %s the circle, range %lld..%lld", name,
                      (long long)row, (long long)col, in ? "inside" : "not inside", (long long)lo,
                      (long long)hi);
        }
        t_checks++;
    }
    /* rows outside the superset of rows are empty */
    {
        int64_t lo, hi;
        if (r0 - 1 >= 0) {
            vt__disk_cols(&d, (r0 - 1) * sy, sx, 0, VT_COORD_MAX / sx, &lo, &hi);
            CHECK(lo > hi, "%s: row above the rows superset not empty", name);
        }
        if ((r1 + 1) * sy <= VT_COORD_MAX) {
            vt__disk_cols(&d, (r1 + 1) * sy, sx, 0, VT_COORD_MAX / sx, &lo, &hi);
            CHECK(lo > hi, "%s: row below the rows superset not empty", name);
        }
    }
}

static void check_disks(void)
{
    uint64_t seed = 11;
    struct vt__pt a, b, c;
    int i;
    for (i = 0; i < 300; i++) { /* random small triangles on a small lattice */
        a.x = t_randint(&seed, 60), a.y = t_randint(&seed, 60);
        b.x = t_randint(&seed, 60), b.y = t_randint(&seed, 60);
        c.x = t_randint(&seed, 60), c.y = t_randint(&seed, 60);
        if (vt__orient2d_i(a, b, c) == 0)
            continue;
        check_disk("small", a, b, c, 1 + (uint32_t)(i % 3), 1 + (uint32_t)(i % 2), 80, &seed);
    }
    /* lattice squares: circles through lattice points (cocircular grids) */
    for (i = 1; i < 40; i++) {
        a.x = 100, a.y = 100, b.x = 100 + i, b.y = 100, c.x = 100 + i, c.y = 100 + i;
        check_disk("square", a, b, c, 1, 1, 2 * i + 4, &seed);
        a.x = 100, a.y = 100, b.x = 100 + 3 * i, b.y = 100 + i, c.x = 100 - i, c.y = 100 + 3 * i;
        check_disk("tilted-square", a, b, c, 1, 1, 4 * i + 4, &seed);
    }
    /* far from the origin, and a sliver with a huge circle */
    a.x = VT_COORD_MAX - 5000, a.y = VT_COORD_MAX - 7000;
    b.x = VT_COORD_MAX - 10, b.y = VT_COORD_MAX - 6990;
    c.x = VT_COORD_MAX - 2000, c.y = VT_COORD_MAX - 20;
    check_disk("far", a, b, c, 1, 1, 6000, &seed);
    a.x = 0, a.y = 0, b.x = 1 << 20, b.y = 1, c.x = 1 << 19, c.y = 1;
    check_disk("sliver", a, b, c, 1, 1, 3000, &seed);
}

/* ---- nn_raster.c ---------------------------------------------------------------- */

/* A W x H grid (lattice scale sx, sy) refined site by site; after each insertion the
 * interior changed samples are evaluated by local terms - in one call, and split in
 * uneven calls over two workers - and compared with the canonical evaluation.  The
 * site values come from an array and, the same heights, from the grid itself
 * (values.h: the encoder's form): the same bits. */
static void check_raster(const char *name, uint32_t W, uint32_t H, uint32_t sx, uint32_t sy,
                         int cocircular, int linear, uint64_t seed)
{
    vt_delaunay *dt;
    vt_samples *S;
    vt_sibson *sb;
    struct vt__nnr *r;
    const uint16_t *cls; /* the class: & VT__CLS_MASK */
    double *vals = calloc(4096, sizeof *vals), *one = malloc(W * H * sizeof *one);
    double *two = malloc(W * H * sizeof *two), *three = malloc(W * H * sizeof *three);
    double worst = 0, scale = 0;
    float *zf = malloc(W * H * sizeof *zf); /* the grid's heights (non-linear cases) */
    uint32_t *ks = malloc(W * H * sizeof *ks);
    struct vt__values avs = { 0 }, gvs = { 0 };
    int32_t corners[8];
    size_t step, evaluated = 0;
    corners[0] = 0, corners[1] = 0, corners[2] = (int32_t)((W - 1) * sx), corners[3] = 0;
    corners[4] = (int32_t)((W - 1) * sx), corners[5] = (int32_t)((H - 1) * sy);
    corners[6] = 0, corners[7] = (int32_t)((H - 1) * sy);
    vt_delaunay_create(0, NULL, &dt);
    vt_delaunay_insert_batch(dt, 4, corners, NULL, NULL);
    vt_samples_create_grid_scaled(dt, W, H, sx, sy, NULL, NULL, &S);
    vt_sibson_create(dt, NULL, &sb);
    CHECK(vt__nnr_create(NULL, 2, &r) == VT_OK, "%s: create", name);
    cls = vt__samples_classes(S);
    for (step = 0; step < (size_t)W * H; step++)
        zf[step] = (float)(1000 + 100 * t_unif(&seed));
    avs.d = vals;
    gvs.fg = zf, gvs.dt = dt, gvs.w = W, gvs.sx = sx, gvs.sy = sy;
    for (step = 0; step < 4; step++) { /* the corners' values */
        int32_t x, y;
        vt_delaunay_site(dt, (uint32_t)step, &x, &y);
        vals[step] =
            linear ? 3.0 + 0.25 * x - 0.5 * y : zf[(uint32_t)y / sy * W + (uint32_t)x / sx];
    }
    for (step = 0; step < 150; step++) {
        uint32_t c = (uint32_t)t_randint(&seed, (int32_t)W),
                 rw = (uint32_t)t_randint(&seed, (int32_t)H);
        uint32_t id;
        const uint32_t *ch, *mv, *pv;
        size_t nch, nmv, n = 0, i, cut;
        int32_t x, y;
        if (cocircular) /* even lattice positions: squares of four cocircular sites */
            c &= ~1u, rw &= ~1u;
        if (vt_delaunay_insert(dt, (int32_t)(c * sx), (int32_t)(rw * sy), VT_NO_SITE, &id) != VT_OK)
            continue;
        vt_delaunay_site(dt, id, &x, &y);
        vals[id] = linear ? 3.0 + 0.25 * x - 0.5 * y : zf[rw * W + c];
        CHECK(vt_samples_update(S, dt, id, &ch, &nch, &mv, &pv, &nmv) == VT_OK, "%s: update", name);
        for (i = 0; i < nch; i++)
            if ((cls[ch[i]] & VT__CLS_MASK) == VT__CLS_INSIDE &&
                !(ch[i] % W * sx == (uint32_t)x && ch[i] / W * sy == (uint32_t)y))
                ks[n++] = ch[i];
        if (n == 0)
            continue;
        CHECK(vt__nnr_begin(r, dt, &avs, id, W, sx, sy, ch, nch) == VT_OK, "%s: begin", name);
        CHECK(vt__nnr_eval(r, 0, ks, n, one) == VT_OK, "%s: eval", name);
        if (!linear) { /* the heights read from the grid */
            CHECK(vt__nnr_begin(r, dt, &gvs, id, W, sx, sy, ch, nch) == VT_OK &&
                      vt__nnr_eval(r, 1, ks, n, two) == VT_OK,
                  "%s: grid values", name);
            for (i = 0; i < n; i++)
                CHECK(memcmp(&one[i], &two[i], sizeof one[i]) == 0,
                      "%s: step %zu sample %u: %.17g from the array, %.17g from the grid", name,
                      step, ks[i], one[i], two[i]);
            for (i = 0; i < n && i < 50; i++) { /* and the canonical evaluator */
                double qx = (double)(ks[i] % W * sx), qy = (double)(ks[i] / W * sy), va, vg;
                CHECK(vt_sibson_value(sb, vals, 1, qx, qy, &va) == VT_OK &&
                          vt__sibson_value_src(sb, &gvs, qx, qy, &vg) == VT_OK &&
                          memcmp(&va, &vg, sizeof va) == 0,
                      "%s: sample %u: canonical %.17g from the array, %.17g from the grid", name,
                      ks[i], va, vg);
            }
            CHECK(vt__nnr_begin(r, dt, &avs, id, W, sx, sy, ch, nch) == VT_OK, "%s: begin", name);
        }
        cut = n / 3;
        CHECK(vt__nnr_eval(r, 1, ks, cut, two) == VT_OK &&
                  vt__nnr_eval(r, 0, ks + cut, n - cut, two + cut) == VT_OK,
              "%s: split eval", name);
        /* chunks of 5: small calls go sample by sample instead of row by row - the
         * same bits */
        for (i = 0; i < n; i += 5) {
            size_t m = n - i < 5 ? n - i : 5, q;
            CHECK(vt__nnr_eval(r, (unsigned)(i / 5 % 2), ks + i, m, three + i) == VT_OK,
                  "%s: small eval", name);
            for (q = i; q < i + m; q++)
                CHECK(memcmp(&one[q], &three[q], sizeof one[q]) == 0,
                      "%s: step %zu sample %u: %.17g in one call, %.17g sample by sample", name,
                      step, ks[q], one[q], three[q]);
        }
        /* without the change set the search keeps more triangles (those meeting the
         * star's circles): the terms' canonical order gives the same bits */
        CHECK(vt__nnr_begin(r, dt, &avs, id, W, sx, sy, NULL, 0) == VT_OK, "%s: begin", name);
        CHECK(vt__nnr_eval(r, 1, ks, n, three) == VT_OK, "%s: eval", name);
        for (i = 0; i < n; i++)
            CHECK(memcmp(&one[i], &three[i], sizeof one[i]) == 0,
                  "%s: step %zu sample %u: %.17g with the change set, %.17g without", name, step,
                  ks[i], one[i], three[i]);
        for (i = 0; i < n; i++) {
            double ref, qx = (double)(ks[i] % W * sx), qy = (double)(ks[i] / W * sy), d;
            CHECK(memcmp(&one[i], &two[i], sizeof one[i]) == 0,
                  "%s: step %zu sample %u: %.17g in one call, %.17g split", name, step, ks[i],
                  one[i], two[i]);
            if (vt_sibson_value(sb, vals, 1, qx, qy, &ref) != VT_OK) {
                CHECK(0, "%s: canonical evaluation failed", name);
                continue;
            }
            if (linear) {
                double want = 3.0 + 0.25 * qx - 0.5 * qy;
                CHECK(fabs(one[i] - want) <= 1e-9 * (fabs(want) + 1),
                      "%s: linear precision at (%g, %g): %.17g, want %.17g", name, qx, qy, one[i],
                      want);
            }
            d = fabs(one[i] - ref);
            worst = d > worst ? d : worst;
            scale = fabs(ref) > scale ? fabs(ref) : scale;
            evaluated++;
        }
    }
    /* the whole grid at once (vt__nnr_begin_all), as for the first level */
    {
        size_t n = 0, i, k;
        for (k = 0; k < (size_t)W * H; k++) {
            int32_t x = (int32_t)(k % W * sx), y = (int32_t)(k / W * sy);
            uint32_t near;
            if ((cls[k] & VT__CLS_MASK) != VT__CLS_INSIDE)
                continue;
            vt_delaunay_nearest(dt, x, y, VT_NO_SITE, &near);
            vt_delaunay_site(dt, near, &corners[0], &corners[1]);
            if (corners[0] != x || corners[1] != y) /* not at a site */
                ks[n++] = (uint32_t)k;
        }
        CHECK(vt__nnr_begin_all(r, dt, &avs, W, sx, sy) == VT_OK &&
                  vt__nnr_eval(r, 1, ks, n, one) == VT_OK,
              "%s: whole-grid evaluation", name);
        for (i = 0; i < n; i++) {
            double ref, d;
            vt_sibson_value(sb, vals, 1, (double)(ks[i] % W * sx), (double)(ks[i] / W * sy), &ref);
            d = fabs(one[i] - ref);
            worst = d > worst ? d : worst;
        }
        CHECK(n > W * H / 2, "%s: whole grid: only %zu interior samples", name, n);
    }
    /* the documented agreement: 2^-36 of the values' scale, observed a few ulps */
    CHECK(worst <= ldexp(scale, -36), "%s: local terms differ from the canonical value by %g", name,
          worst);
    CHECK(evaluated > 1000, "%s: only %zu evaluations", name, evaluated);
    printf(
        "%s: %zu evaluations, largest difference to the canonical value %.3g (%.2g of the scale)\n",
        name, evaluated, worst, worst / scale);
    vt__nnr_destroy(r);
    vt_sibson_destroy(sb);
    vt_samples_destroy(S);
    vt_delaunay_destroy(dt);
    free(vals), free(zf), free(one), free(two), free(three), free(ks);
}

int main(void)
{
    check_disks();
    check_raster("random", 61, 47, 1, 1, 0, 0, 21);
    check_raster("cocircular", 61, 47, 1, 1, 1, 0, 22);
    check_raster("scaled-3x2", 41, 37, 3, 2, 0, 0, 23);
    check_raster("cocircular-scaled-1x5", 41, 37, 1, 5, 1, 0, 24);
    check_raster("linear", 61, 47, 1, 1, 0, 1, 25);
    check_raster("linear-cocircular", 61, 47, 1, 1, 1, 1, 26);
    return t_report("test_nn_raster");
}
