/*
 * test_hierarchy.c - the adaptive clustering encoder: after every insertion the
 * incremental state equals a from-scratch recomputation (values bit for bit, tiles
 * vs brute-force nearest sites, fixed-point sums, maxima, heaps), on grids with and
 * without no-data and on scattered samples, for both selection rules; linear data is
 * exact after L0; the reported global errors equal an independent recomputation;
 * identical runs give identical insertion sequences; a trimmed hierarchy reads out
 * exactly what an untrimmed twin does; a run next to other busy threads (batches
 * switching between helpers and one thread) equals the single-threaded one; bad
 * input.
 */
#include <pthread.h>
#include <stdatomic.h>

#include "voroterra/delaunay.h"
#include "voroterra/hierarchy.h"
#include "voroterra/sibson.h"
#include "voroterra/stream.h"
#include "test_util.h"

static double terrain(double x, double y)
{
    return 100 * sin(0.21 * x) * cos(0.17 * y) + 0.5 * x +
           30 * exp(-((x - 20) * (x - 20) + (y - 12) * (y - 12)) / 30);
}

static void check_every_step(const char *name, vt_hierarchy *h, int steps)
{
    int i, r;
    r = vt_hierarchy_verify(h);
    CHECK(r == VT_OK, "%s: initial state: %s", name, vt_hierarchy_errmsg(h));
    for (i = 0; i < steps; i++) {
        r = vt_hierarchy_step(h);
        if (r == VT_E_NOT_FOUND)
            break;
        CHECK(r == VT_OK, "%s: step %d: %s", name, i, vt_strerror(r));
        r = vt_hierarchy_verify(h);
        CHECK(r == VT_OK, "%s: after step %d: %s", name, i, vt_hierarchy_errmsg(h));
        if (r != VT_OK)
            break;
    }
}

/* E2 and Einf of the final site set, recomputed independently in plain doubles. */
static void check_global_errors(const char *name, vt_hierarchy *h, double quant)
{
    struct vt_hierarchy_info info;
    vt_delaunay *dt;
    vt_sibson *sb;
    size_t ns, i, k, n = 0, nslots;
    uint32_t *ss;
    double *vals, sum = 0, mx = 0, zlo = INFINITY, zhi = -INFINITY, tol;
    uint32_t gw, gh;
    int grid = vt_hierarchy_grid_size(h, &gw, &gh) != 0;
    vt_hierarchy_info(h, &info);
    vt_hierarchy_sites(h, NULL, 0, &ns);
    ss = malloc(ns * sizeof *ss);
    vals = malloc(ns * sizeof *vals);
    vt_hierarchy_sites(h, ss, ns, &ns);
    vt_delaunay_create(0, NULL, &dt);
    for (i = 0; i < ns; i++) {
        int32_t x, y;
        vt_hierarchy_sample(h, ss[i], &x, &y, &vals[i]);
        if (quant > 0) /* the decoder's reconstruction of a quantised height */
            vals[i] = quant * nearbyint(vals[i] / quant);
        vt_delaunay_insert(dt, x, y, VT_NO_SITE, NULL);
    }
    vt_sibson_create(dt, NULL, &sb);
    nslots = info.samples + info.nodata;
    for (k = 0; k < nslots; k++) {
        int32_t x, y;
        double z, a;
        vt_hierarchy_sample(h, k, &x, &y, &z);
        if (!isfinite(z))
            continue;
        CHECK(vt_sibson_value(sb, vals, 1, x, y, &a) == VT_OK, "%s: evaluation", name);
        sum += (z - a) * (z - a);
        zlo = z < zlo ? z : zlo, zhi = z > zhi ? z : zhi;
        if (fabs(z - a) > mx)
            mx = fabs(z - a);
        n++;
    }
    CHECK(n == info.samples, "%s: %zu samples evaluated, %zu reported", name, n, info.samples);
    tol = ldexp((fabs(zlo) > fabs(zhi) ? fabs(zlo) : fabs(zhi)) + (zhi - zlo) + quant, -36);
    /* grids: the encoder's values agree with the canonical ones to rounding (the
     * documented bound, 2^-36 of max |z| + amplitude); scattered: bit for bit */
    CHECK(grid ? fabs(mx - info.linf) <= tol : mx == info.linf, "%s: Einf %.17g, recomputed %.17g",
          name, info.linf, mx);
    CHECK(fabs(sqrt(sum / (double)n) - info.rms) <= (grid ? tol : 1e-12 * (info.rms + 1e-300)),
          "%s: E2 %.17g, recomputed %.17g", name, info.rms, sqrt(sum / (double)n));
    vt_sibson_destroy(sb);
    vt_delaunay_destroy(dt);
    free(ss), free(vals);
}

static uint32_t g_sx = 1, g_sy = 1;  /* grid lattice scale of the next grid_case */
static double g_ox, g_oy, g_terrace; /* the soak's field: shifted, cut into terraces */

/* Whether a grid's valid samples are fewer than 3 or all on one line (exact). */
/* Whether points (added one by one) are fewer than 3 or all on one line (exact). */
struct line_test {
    size_t n;
    int64_t ax, ay, bx, by;
    int off; /* a point off the line through the first two */
};

static void line_add(struct line_test *t, int64_t x, int64_t y)
{
    if (t->n == 0)
        t->ax = x, t->ay = y;
    else if (t->n == 1)
        t->bx = x, t->by = y;
    else if ((t->bx - t->ax) * (y - t->ay) != (t->by - t->ay) * (x - t->ax))
        t->off = 1;
    t->n++;
}

/* A grid's valid samples are degenerate (line_test). */
static int degenerate(const float *z, uint32_t w, uint32_t hh)
{
    struct line_test t = { 0 };
    size_t k;
    for (k = 0; k < (size_t)w * hh; k++)
        if (!isnan(z[k]))
            line_add(&t, (int64_t)(k % w), (int64_t)(k / w));
    return t.n < 3 || !t.off;
}

static void grid_case(const char *name, uint32_t w, uint32_t hh, double holes, int select,
                      int steps, uint64_t seed, double quant)
{
    float *z = malloc((size_t)w * hh * sizeof *z);
    struct vt_hierarchy_params prm;
    vt_hierarchy *h;
    size_t k;
    int r;
    for (k = 0; k < (size_t)w * hh; k++) {
        double x = (double)(k % w), y = (double)(k / w);
        z[k] = (float)floor(terrain(x + g_ox, y + g_oy)); /* integer heights, like DEMs */
        if (g_terrace > 0)                                /* flat terraces: ties of every kind */
            z[k] = (float)(g_terrace * floor(z[k] / g_terrace));
        if (t_unif(&seed) < holes)
            z[k] = NAN;
    }
    vt_hierarchy_params_default(&prm);
    prm.select = select;
    prm.quant_step = quant;
    prm.grid_sx = g_sx, prm.grid_sy = g_sy;
    /* helper threads whatever the machine: the parallel paths (change sets found and
     * evaluated at once, streamed digests) are checked at every step too */
    prm.threads = seed % 2 ? 3 : 2;
    r = vt_hierarchy_create_grid(z, w, hh, &prm, NULL, &h);
    if (degenerate(z, w, hh)) { /* (the soak's tiny, holed grids) */
        CHECK(r == VT_E_DEGENERATE, "%s: a degenerate grid gave %s", name, vt_strerror(r));
        if (r == VT_OK)
            vt_hierarchy_destroy(h);
        free(z);
        return;
    }
    CHECK(r == VT_OK, "%s: create: %s", name, vt_strerror(r));
    if (r == VT_OK) {
        check_every_step(name, h, steps);
        check_global_errors(name, h, quant);
        vt_hierarchy_destroy(h);
    }
    free(z);
}

static void points_case(const char *name, size_t n, int select, int steps, uint64_t seed)
{
    int32_t *xy = malloc(2 * n * sizeof *xy);
    double *z = malloc(n * sizeof *z);
    struct vt_hierarchy_params prm;
    vt_hierarchy *h;
    size_t k, bad = 0;
    int r;
    /* distinct random lattice points (a permutation of a coarse lattice, jittered) */
    for (k = 0; k < n; k++) {
        xy[2 * k] = (int32_t)(k % 50) * 20 + t_randint(&seed, 20);
        xy[2 * k + 1] = (int32_t)(k / 50) * 20 + t_randint(&seed, 20);
        z[k] = terrain(xy[2 * k] / 20.0, xy[2 * k + 1] / 20.0);
        if (k % 13 == 5)
            z[k] = NAN; /* no-data points: skipped, never in a tile */
    }
    vt_hierarchy_params_default(&prm);
    prm.select = select;
    r = vt_hierarchy_create_points(n, xy, z, &prm, NULL, &h, &bad);
    CHECK(r == VT_OK, "%s: create: %s", name, vt_strerror(r));
    if (r == VT_OK) {
        check_every_step(name, h, steps);
        check_global_errors(name, h, 0);
        vt_hierarchy_destroy(h);
    }
    /* a duplicate position is refused and named */
    xy[2 * 17] = xy[2 * 3], xy[2 * 17 + 1] = xy[2 * 3 + 1];
    r = vt_hierarchy_create_points(n, xy, z, &prm, NULL, &h, &bad);
    CHECK(r == VT_E_DUPLICATE && (bad == 17 || bad == 3), "%s: duplicate: %d at %zu", name, r, bad);
    free(xy), free(z);
}

static void linear_exact_after_l0(void)
{
    uint32_t w = 60, hh = 45;
    float *z = malloc((size_t)w * hh * sizeof *z);
    vt_hierarchy *h;
    struct vt_hierarchy_info info;
    size_t k;
    for (k = 0; k < (size_t)w * hh; k++)
        z[k] = (float)(3.0 * (double)(k % w) - 2.0 * (double)(k / w) + 500.0);
    CHECK(vt_hierarchy_create_grid(z, w, hh, NULL, NULL, &h) == VT_OK, "linear: create");
    vt_hierarchy_info(h, &info);
    CHECK(info.hull_sites == 4, "linear: L0 has %zu sites, expected the 4 corners",
          info.hull_sites);
    CHECK(info.linf_pct < 1e-10, "linear: Einf after L0 is %g %%", info.linf_pct);
    vt_hierarchy_destroy(h);
    free(z);
}

/* Samples of a Sibson interpolant of k sites: the 4 corners (value 0) and k-4
 * interior peaks (values 100..150, so that each is the largest remaining error).
 * Greedy insertion of the largest error must find exactly those sites and reach zero
 * error, bit for bit, within k sites.  (With arbitrary site values the largest errors
 * are not at the generating sites, and no error-driven rule can promise that.)  The
 * tile-based rules must reach zero too, and are reported. */
static void sibson_surface(int select, uint64_t seed)
{
    const int W = 41, H = 33, K = 12;
    int32_t gen[2 * 12], *xy = malloc(2 * (size_t)W * H * sizeof *xy);
    double gv[12], *z = malloc((size_t)W * H * sizeof *z);
    vt_delaunay *dt;
    vt_sibson *sb;
    vt_hierarchy *h;
    struct vt_hierarchy_params prm;
    struct vt_hierarchy_info info;
    int k, r, steps = 0;
    size_t i;
    gen[0] = 0, gen[1] = 0, gen[2] = W - 1, gen[3] = 0;
    gen[4] = W - 1, gen[5] = H - 1, gen[6] = 0, gen[7] = H - 1;
    for (k = 4; k < K; k++)
        gen[2 * k] = 3 + t_randint(&seed, W - 6), gen[2 * k + 1] = 3 + t_randint(&seed, H - 6);
    vt_delaunay_create(0, NULL, &dt);
    for (k = 0; k < K; k++) {
        uint32_t id;
        if (vt_delaunay_insert(dt, gen[2 * k], gen[2 * k + 1], VT_NO_SITE, &id) == VT_OK)
            gv[id] = k < 4 ? 0.0 : 100 + 50 * t_unif(&seed);
    }
    vt_sibson_create(dt, NULL, &sb);
    for (i = 0; i < (size_t)W * H; i++) {
        xy[2 * i] = (int32_t)(i % W), xy[2 * i + 1] = (int32_t)(i / W);
        vt_sibson_value(sb, gv, 1, xy[2 * i], xy[2 * i + 1], &z[i]);
    }
    vt_hierarchy_params_default(&prm);
    prm.select = select;
    r = vt_hierarchy_create_points((size_t)W * H, xy, z, &prm, NULL, &h, NULL);
    CHECK(r == VT_OK, "sibson surface: create");
    while ((r = vt_hierarchy_step(h)) == VT_OK)
        steps++;
    vt_hierarchy_info(h, &info);
    CHECK(r == VT_E_NOT_FOUND && info.linf == 0.0,
          "sibson surface (rule %d): stopped with %s at Einf %g", select, vt_strerror(r),
          info.linf);
    CHECK(select != VT_SELECT_LINF || info.tiles <= (size_t)vt_delaunay_site_count(dt),
          "sibson surface (rule %d): zero error only after %zu sites, the surface has %zu", select,
          info.tiles, vt_delaunay_site_count(dt));
    printf("sibson surface (rule %d): zero error with %zu sites (surface of %zu)\n", select,
           info.tiles, vt_delaunay_site_count(dt));
    vt_hierarchy_destroy(h);
    vt_sibson_destroy(sb);
    vt_delaunay_destroy(dt);
    free(xy), free(z);
}

/* Quantisation edge cases: a flat field (amplitude 0) and a step far above the
 * amplitude must give finite, exact errors; a tile whose only error is its site's
 * quantisation error must not end the refinement while other samples still differ. */
static void quant_edges(void)
{
    static float flat[10 * 8], tiny[9] = { 0, 0, 0, 0, 0.01f, 0, 0, 0, 0.49f };
    struct vt_hierarchy_params prm;
    struct vt_hierarchy_info info;
    vt_hierarchy *h;
    size_t k;
    int r;
    for (k = 0; k < 80; k++)
        flat[k] = 1003.0f;
    vt_hierarchy_params_default(&prm);
    prm.quant_step = 10;
    CHECK(vt_hierarchy_create_grid(flat, 10, 8, &prm, NULL, &h) == VT_OK, "flat: create");
    vt_hierarchy_info(h, &info);
    CHECK(isfinite(info.rms) && fabs(info.rms - 3.0) < 1e-9 && fabs(info.linf - 3.0) < 1e-9,
          "flat field, step 10: rms %g linf %g, expected 3", info.rms, info.linf);
    CHECK(vt_hierarchy_verify(h) == VT_OK, "flat: %s", vt_hierarchy_errmsg(h));
    vt_hierarchy_destroy(h);
    prm.quant_step = 3000;
    for (k = 0; k < 80; k++)
        flat[k] = (float)(1000 + k);
    CHECK(vt_hierarchy_create_grid(flat, 10, 8, &prm, NULL, &h) == VT_OK, "huge step: create");
    vt_hierarchy_info(h, &info);
    CHECK(isfinite(info.rms) && info.rms > 1000, "huge step: rms %g", info.rms);
    CHECK(vt_hierarchy_verify(h) == VT_OK, "huge step: %s", vt_hierarchy_errmsg(h));
    vt_hierarchy_destroy(h);
    for (prm.select = 0; prm.select <= 2; prm.select++) {
        prm.quant_step = 1;
        CHECK(vt_hierarchy_create_grid(tiny, 3, 3, &prm, NULL, &h) == VT_OK, "tiny: create");
        while ((r = vt_hierarchy_step(h)) == VT_OK)
            ;
        CHECK(r == VT_E_NOT_FOUND, "tiny: %s", vt_strerror(r));
        for (k = 0; k < 9; k++) {
            int32_t x, y;
            double zz;
            size_t j, ns;
            uint32_t ss[9];
            int site = 0;
            vt_hierarchy_sites(h, ss, 9, &ns);
            for (j = 0; j < ns; j++)
                site |= ss[j] == k;
            vt_hierarchy_sample(h, k, &x, &y, &zz);
            CHECK(site || vt_hierarchy_approx(h, k) == zz,
                  "rule %d: sample %zu still has error %g after the run", prm.select, k,
                  zz - vt_hierarchy_approx(h, k));
        }
        vt_hierarchy_destroy(h);
    }
}

static void determinism_and_report(void)
{
    uint32_t w = 80, hh = 70;
    float *z = malloc((size_t)w * hh * sizeof *z);
    struct vt_hierarchy_params prm;
    vt_hierarchy *a, *b;
    size_t k, na, nb, len;
    uint32_t *sa, *sb;
    size_t levels[3] = { 50, 100, 200 };
    char buf[4096];
    uint64_t seed = 3;
    for (k = 0; k < (size_t)w * hh; k++)
        z[k] = (float)floor(terrain((double)(k % w), (double)(k / w)) + 5 * t_unif(&seed));
    vt_hierarchy_params_default(&prm);
    prm.max_tiles = 300;
    prm.levels = levels, prm.nlevels = 3;
    prm.threads = 1;
    vt_hierarchy_create_grid(z, w, hh, &prm, NULL, &a);
    prm.threads = 4; /* a different split of the evaluations must change nothing */
    vt_hierarchy_create_grid(z, w, hh, &prm, NULL, &b);
    CHECK(vt_hierarchy_run(a, NULL, NULL) == VT_OK, "run a");
    CHECK(vt_hierarchy_run(b, NULL, NULL) == VT_OK, "run b");
    CHECK(vt_hierarchy_run(b, NULL, NULL) == VT_E_INVALID, "second run refused");
    vt_hierarchy_sites(a, NULL, 0, &na);
    vt_hierarchy_sites(b, NULL, 0, &nb);
    CHECK(na == 300 && nb == 300, "stopped at %zu / %zu tiles, expected 300", na, nb);
    sa = malloc(na * sizeof *sa), sb = malloc(nb * sizeof *sb);
    vt_hierarchy_sites(a, sa, na, &na);
    vt_hierarchy_sites(b, sb, nb, &nb);
    CHECK(na == nb && memcmp(sa, sb, na * sizeof *sa) == 0,
          "insertion sequences differ between 1 and 4 threads");
    {
        struct vt_hierarchy_info ia, ib;
        vt_hierarchy_info(a, &ia);
        vt_hierarchy_info(b, &ib);
        CHECK(ia.rms == ib.rms && ia.linf == ib.linf, "errors differ between thread counts");
    }
    CHECK(vt_hierarchy_level_count(a) == 4, "levels 50, 100, 200 and the final 300: %zu",
          vt_hierarchy_level_count(a));
    {
        struct vt_level l0, l3;
        vt_hierarchy_level(a, 0, &l0);
        vt_hierarchy_level(a, 3, &l3);
        CHECK(l0.tiles == 50 && l3.tiles == 300, "level tile counts %zu %zu", l0.tiles, l3.tiles);
        CHECK(l3.l2_pct < l0.l2_pct, "E2 falls from %g to %g", l0.l2_pct, l3.l2_pct);
    }
    CHECK(vt_hierarchy_report(a, VT_REPORT_MD, buf, sizeof buf, &len) == VT_OK &&
              strstr(buf, "| Voronoi tiles | Error (p=∞) [%] | Error (p=2) [%] |") &&
              strstr(buf, "\n| 300 | "),
          "markdown report:\n%s", buf);
    CHECK(vt_hierarchy_report(a, VT_REPORT_CSV, buf, sizeof buf, &len) == VT_OK &&
              strncmp(buf, "Voronoi tiles,Error (p=inf) [%],Error (p=2) [%]\n50,", 50) == 0,
          "csv report:\n%s", buf);
    CHECK(vt_hierarchy_report(a, VT_REPORT_JSON, buf, sizeof buf, &len) == VT_OK &&
              strstr(buf, "\"levels\":[{\"tiles\":50,"),
          "json report:\n%s", buf);
    CHECK(vt_hierarchy_report(a, VT_REPORT_JSON, buf, 10, &len) == VT_E_DST_TOO_SMALL && len > 10,
          "small buffer");
    vt_hierarchy_destroy(a);
    vt_hierarchy_destroy(b);
    free(z), free(sa), free(sb);
}

static void bad_input(void)
{
    float z[6] = { 1, 2, 3, 4, 5, 6 }, nanz[6] = { NAN, NAN, NAN, NAN, 1, 2 };
    struct vt_hierarchy_params prm;
    vt_hierarchy *h;
    CHECK(vt_hierarchy_create_grid(z, 6, 1, NULL, NULL, &h) == VT_E_DEGENERATE, "1-row grid");
    CHECK(vt_hierarchy_create_grid(nanz, 3, 2, NULL, NULL, &h) == VT_E_DEGENERATE,
          "2 valid samples");
    CHECK(vt_hierarchy_create_grid(z, 0, 2, NULL, NULL, &h) == VT_E_INVALID, "zero width");
    vt_hierarchy_params_default(&prm);
    prm.select = 7;
    CHECK(vt_hierarchy_create_grid(z, 3, 2, &prm, NULL, &h) == VT_E_INVALID, "bad rule");
    vt_hierarchy_params_default(&prm);
    prm.threads = 17;
    CHECK(vt_hierarchy_create_grid(z, 3, 2, &prm, NULL, &h) == VT_E_INVALID, "bad thread count");
    vt_hierarchy_params_default(&prm);
    prm.max_rms_pct = -1;
    CHECK(vt_hierarchy_create_grid(z, 3, 2, &prm, NULL, &h) == VT_E_INVALID, "bad bound");
    vt_hierarchy_destroy(NULL);
}

/* Larger grids refined until every error is zero, one thread and two: the change sets'
 * row walks at every stage (circles clipped at the borders, spans sharing a first
 * column - a row once got less room than its union needed, which only the sanitizers
 * saw), then the final state against a recomputation. */
static void to_zero(const char *name, uint32_t w, uint32_t hh, unsigned threads, uint64_t seed)
{
    float *z = malloc((size_t)w * hh * sizeof *z);
    struct vt_hierarchy_params prm;
    struct vt_hierarchy_info info;
    vt_hierarchy *h = NULL;
    size_t k;
    int r;
    for (k = 0; k < (size_t)w * hh; k++)
        z[k] =
            (float)floor(terrain((double)(k % w) * 0.7, (double)(k / w) * 0.9) + 8 * t_unif(&seed));
    vt_hierarchy_params_default(&prm);
    prm.threads = threads;
    r = vt_hierarchy_create_grid(z, w, hh, &prm, NULL, &h);
    CHECK(r == VT_OK, "%s: create: %s", name, vt_strerror(r));
    if (r == VT_OK) {
        r = vt_hierarchy_run(h, NULL, NULL);
        vt_hierarchy_info(h, &info);
        CHECK(r == VT_OK && info.linf == 0.0, "%s: run %s, Einf %g", name, vt_strerror(r),
              info.linf);
        r = vt_hierarchy_verify(h);
        CHECK(r == VT_OK, "%s: final state: %s", name, vt_hierarchy_errmsg(h));
        check_global_errors(name, h, 0);
        printf("%s: zero error with %zu sites\n", name, info.tiles);
    }
    vt_hierarchy_destroy(h);
    free(z);
}

/* Other work on the machine: threads that only spin while a run with helpers goes
 * on.  Its waits see the CPUs taken and run batches on one thread for a while
 * (vt__pool_usable), then try the helpers again; whatever the mix, the run must be
 * the single-threaded one: insertion sequence, errors, and its final state against a
 * recomputation. */
static atomic_int spin_stop;

static void *spinner(void *arg)
{
    volatile unsigned long x = 0;
    (void)arg;
    while (!atomic_load_explicit(&spin_stop, memory_order_relaxed))
        x++;
    return NULL;
}

static void busy_machine(void)
{
    uint32_t w = 97, hh = 61;
    float *z = malloc((size_t)w * hh * sizeof *z);
    struct vt_hierarchy_params prm;
    struct vt_hierarchy_info ia, ib;
    vt_hierarchy *a = NULL, *b = NULL;
    pthread_t th[3];
    size_t k, na = 0, nb = 0;
    uint32_t *sa, *sb;
    int nth = 0, r;
    uint64_t seed = 31;
    for (k = 0; k < (size_t)w * hh; k++)
        z[k] =
            (float)floor(terrain((double)(k % w) * 0.6, (double)(k / w) * 0.8) + 6 * t_unif(&seed));
    vt_hierarchy_params_default(&prm);
    prm.threads = 1;
    CHECK(vt_hierarchy_create_grid(z, w, hh, &prm, NULL, &a) == VT_OK &&
              vt_hierarchy_run(a, NULL, NULL) == VT_OK,
          "busy machine: the single-threaded run");
    atomic_store(&spin_stop, 0);
    for (k = 0; k < 3; k++)
        nth += pthread_create(&th[nth], NULL, spinner, NULL) == 0;
    prm.threads = 2;
    r = vt_hierarchy_create_grid(z, w, hh, &prm, NULL, &b);
    if (r == VT_OK)
        r = vt_hierarchy_run(b, NULL, NULL);
    atomic_store(&spin_stop, 1);
    while (nth > 0)
        pthread_join(th[--nth], NULL);
    CHECK(r == VT_OK, "busy machine: the run with helpers: %s", vt_strerror(r));
    if (r == VT_OK && a) {
        vt_hierarchy_sites(a, NULL, 0, &na);
        vt_hierarchy_sites(b, NULL, 0, &nb);
        sa = malloc((na + 1) * sizeof *sa), sb = malloc((nb + 1) * sizeof *sb);
        vt_hierarchy_sites(a, sa, na, &na);
        vt_hierarchy_sites(b, sb, nb, &nb);
        CHECK(na == nb && memcmp(sa, sb, na * sizeof *sa) == 0,
              "busy machine: insertion sequences differ (%zu and %zu sites)", na, nb);
        vt_hierarchy_info(a, &ia);
        vt_hierarchy_info(b, &ib);
        CHECK(ia.rms == ib.rms && ia.linf == ib.linf && ib.linf == 0.0,
              "busy machine: errors %g/%g and %g/%g", ia.rms, ia.linf, ib.rms, ib.linf);
        CHECK(vt_hierarchy_verify(b) == VT_OK, "busy machine: final state: %s",
              vt_hierarchy_errmsg(b));
        free(sa), free(sb);
    }
    vt_hierarchy_destroy(a);
    vt_hierarchy_destroy(b);
    free(z);
}

/* Two identical runs, one trimmed (vt_hierarchy_trim) after it: every read-out - info,
 * levels, report, sites and heights, samples, errors, approximations, the stream -
 * equals the untrimmed twin's; refinement and the tile list are refused with a reason.
 * Stopped at a tile count, so the global max |error| is taken from mid-run queues
 * (stale tile maxima included) before they go. */
static void trim_case(const char *name, vt_hierarchy *a, vt_hierarchy *b)
{
    struct vt_hierarchy_info ia, ib;
    struct vt_stream_geometry geo = { 0, 0, 1, 1, -100, "trim", NULL };
    struct vt_tile tile;
    size_t k, na, nb, la, lb, n;
    uint32_t *sa, *sb;
    uint8_t *pa = NULL, *pb = NULL;
    char ra[8192], rb[8192];
    int r;
    CHECK(vt_hierarchy_run(a, NULL, NULL) == VT_OK && vt_hierarchy_run(b, NULL, NULL) == VT_OK,
          "%s: runs", name);
    CHECK(vt_hierarchy_trim(b) == VT_OK && vt_hierarchy_trim(b) == VT_OK, "%s: trim (twice)", name);
    CHECK(vt_hierarchy_trim(NULL) == VT_E_INVALID, "%s: trim NULL", name);
    vt_hierarchy_info(a, &ia), vt_hierarchy_info(b, &ib);
    CHECK(memcmp(&ia, &ib, sizeof ia) == 0,
          "%s: info differs (Einf %.17g vs %.17g, E2 %.17g vs %.17g)", name, ia.linf, ib.linf,
          ia.rms, ib.rms);
    CHECK(ia.linf > 0, "%s: the case should stop before zero error", name);
    na = vt_hierarchy_level_count(a);
    CHECK(na == vt_hierarchy_level_count(b) && na > 1, "%s: level counts", name);
    for (k = 0; k < na; k++) {
        struct vt_level x, y;
        vt_hierarchy_level(a, k, &x), vt_hierarchy_level(b, k, &y);
        CHECK(memcmp(&x, &y, sizeof x) == 0, "%s: level %zu differs", name, k);
    }
    vt_hierarchy_sites(a, NULL, 0, &na), vt_hierarchy_sites(b, NULL, 0, &nb);
    sa = malloc(na * sizeof *sa), sb = malloc(nb * sizeof *sb);
    CHECK(na == nb && vt_hierarchy_sites(a, sa, na, &na) == VT_OK &&
              vt_hierarchy_sites(b, sb, nb, &nb) == VT_OK && !memcmp(sa, sb, na * sizeof *sa),
          "%s: insertion sequences differ", name);
    for (k = 0; k < na; k++)
        CHECK(vt_hierarchy_site_value(a, k) == vt_hierarchy_site_value(b, k), "%s: site %zu height",
              name, k);
    n = vt_hierarchy_sample_count(a);
    CHECK(n == vt_hierarchy_sample_count(b), "%s: sample counts", name);
    for (k = 0; k < n; k++) {
        int32_t xa, ya, xb, yb;
        double za, zb, ea = vt_hierarchy_error(a, k), eb = vt_hierarchy_error(b, k);
        double aa = vt_hierarchy_approx(a, k), ab = vt_hierarchy_approx(b, k);
        vt_hierarchy_sample(a, k, &xa, &ya, &za), vt_hierarchy_sample(b, k, &xb, &yb, &zb);
        CHECK(xa == xb && ya == yb && (za == zb || (isnan(za) && isnan(zb))),
              "%s: sample %zu differs", name, k);
        CHECK((ea == eb && aa == ab) || (isnan(ea) && isnan(eb) && isnan(aa) && isnan(ab)),
              "%s: sample %zu: error %.17g vs %.17g", name, k, ea, eb);
    }
    CHECK(vt_hierarchy_report(a, VT_REPORT_JSON, ra, sizeof ra, &la) == VT_OK &&
              vt_hierarchy_report(b, VT_REPORT_JSON, rb, sizeof rb, &lb) == VT_OK && la == lb &&
              !memcmp(ra, rb, la),
          "%s: reports differ", name);
    r = vt_stream_encode(a, &geo, NULL, &pa, &la, NULL);
    CHECK(r == VT_OK, "%s: stream of the untrimmed: %s", name, vt_strerror(r));
    r = vt_stream_encode(b, &geo, NULL, &pb, &lb, NULL);
    CHECK(r == VT_OK, "%s: stream of the trimmed: %s", name, vt_strerror(r));
    CHECK(pa && pb && la == lb && !memcmp(pa, pb, la), "%s: streams differ (%zu vs %zu bytes)",
          name, la, lb);
    /* what needed the refinement state is refused, with a reason */
    CHECK(vt_hierarchy_step(b) == VT_E_INVALID && strstr(vt_hierarchy_errmsg(b), "trimmed"),
          "%s: step after trim: '%s'", name, vt_hierarchy_errmsg(b));
    CHECK(vt_hierarchy_verify(b) == VT_E_INVALID, "%s: verify after trim", name);
    CHECK(vt_hierarchy_tiles(b, &tile, 1, &n) == VT_E_INVALID, "%s: tiles after trim", name);
    CHECK(vt_hierarchy_tiles(a, &tile, 1, &n) == VT_E_DST_TOO_SMALL && n == na,
          "%s: tiles of the untrimmed", name);
    /* the untrimmed twin refines on; the trimmed one is destroyed as it is */
    CHECK(vt_hierarchy_step(a) == VT_OK && vt_hierarchy_verify(a) == VT_OK, "%s: step after", name);
    free(pa), free(pb), free(sa), free(sb);
    vt_hierarchy_destroy(a), vt_hierarchy_destroy(b);
}

static void trim_keeps_results(void)
{
    uint32_t w = 90, hh = 64;
    size_t k, n = 1500, bad = 0, levels[2] = { 100, 400 };
    float *z = malloc((size_t)w * hh * sizeof *z);
    int32_t *xy = malloc(2 * n * sizeof *xy);
    double *zp = malloc(n * sizeof *zp);
    struct vt_hierarchy_params prm;
    vt_hierarchy *a = NULL, *b = NULL;
    uint64_t seed = 31;
    int sel;
    for (k = 0; k < (size_t)w * hh; k++) {
        z[k] = (float)floor(terrain((double)(k % w), (double)(k / w)) + 6 * t_unif(&seed));
        if (t_unif(&seed) < 0.05)
            z[k] = NAN;
    }
    for (sel = 0; sel < 2; sel++) {
        vt_hierarchy_params_default(&prm);
        prm.select = sel ? VT_SELECT_LINF : VT_SELECT_L2;
        prm.max_tiles = 1200, prm.quant_step = 0.5, prm.threads = 2;
        prm.levels = levels, prm.nlevels = 2;
        CHECK(vt_hierarchy_create_grid(z, w, hh, &prm, NULL, &a) == VT_OK &&
                  vt_hierarchy_create_grid(z, w, hh, &prm, NULL, &b) == VT_OK,
              "trim grid: create");
        trim_case(sel ? "trim-grid-linf" : "trim-grid-l2", a, b);
    }
    for (k = 0; k < n; k++) {
        xy[2 * k] = (int32_t)(k % 40) * 16 + t_randint(&seed, 16);
        xy[2 * k + 1] = (int32_t)(k / 40) * 16 + t_randint(&seed, 16);
        zp[k] = k % 17 == 3 ? NAN : terrain(xy[2 * k] / 16.0, xy[2 * k + 1] / 16.0);
    }
    vt_hierarchy_params_default(&prm);
    prm.max_tiles = 500, prm.quant_step = 0.01;
    prm.levels = levels, prm.nlevels = 2;
    CHECK(vt_hierarchy_create_points(n, xy, zp, &prm, NULL, &a, &bad) == VT_OK &&
              vt_hierarchy_create_points(n, xy, zp, &prm, NULL, &b, &bad) == VT_OK,
          "trim points: create");
    trim_case("trim-points", a, b);
    free(z), free(xy), free(zp);
}

/* VT_SOAK=N: N more grid cases with random sizes, fields (shifted, terraced),
 * no-data, rules, value steps, lattice scales and thread counts, each to the end
 * with the full check at every step.  Not run by ctest (minutes per hundred cases);
 * a long run by hand looks for what the fixed cases miss.  Case i is reproducible:
 * VT_SOAK_FROM=i starts there. */
static void soak(unsigned n, unsigned from)
{
    static const double holes[] = { 0, 0, 0.1, 0.5, 0.9 }, quants[] = { 0, 0, 0.7, 5 };
    static const int rules[] = { VT_SELECT_L2, VT_SELECT_LINF, VT_SELECT_L2SUM };
    unsigned i;
    for (i = from; i < from + n; i++) {
        uint64_t seed = 0x50a4000 + i;
        uint32_t w = 2 + (uint32_t)t_randint(&seed, 60), hh = 2 + (uint32_t)t_randint(&seed, 45);
        double ho = holes[t_randint(&seed, 5)], q = quants[t_randint(&seed, 4)];
        int rule = rules[t_randint(&seed, 3)];
        char name[160];
        g_ox = t_randint(&seed, 1000), g_oy = t_randint(&seed, 1000);
        g_terrace = t_randint(&seed, 3) ? 0 : 1 + t_randint(&seed, 60);
        g_sx = t_randint(&seed, 2) ? 1 : 1 + (uint32_t)t_randint(&seed, 9);
        g_sy = t_randint(&seed, 2) ? g_sx : 1 + (uint32_t)t_randint(&seed, 9);
        snprintf(name, sizeof name,
                 "soak %u (%ux%u, no-data %.1f, rule %d, step %g, lattice %ux%u, terraces %g)", i,
                 w, hh, ho, rule, q, g_sx, g_sy, g_terrace);
        grid_case(name, w, hh, ho, rule, (int)(w * hh), seed, q);
    }
    g_sx = g_sy = 1, g_ox = g_oy = g_terrace = 0;
}

/* Scattered soak case i: n distinct cells of a side x side lattice, each point at
 * its cell's corner (cocircular lattice subsets) or jittered inside its cell, or a
 * dense unit lattice with three points a million steps away; heights from the shifted,
 * possibly terraced field, some no-data. */
static void soak_points(unsigned i)
{
    static const int rules[] = { VT_SELECT_L2, VT_SELECT_LINF, VT_SELECT_L2SUM };
    uint64_t seed = 0x50b5000 + i;
    uint32_t side = 2 + (uint32_t)t_randint(&seed, 60), cells = side * side;
    uint32_t n = 3 + (uint32_t)t_randint(&seed, (int32_t)(cells - 2));
    int32_t spacing = 1 + t_randint(&seed, 4) * t_randint(&seed, 1000);
    int mode = t_randint(&seed, 3), rule = rules[t_randint(&seed, 3)];
    double nodata = t_randint(&seed, 2) ? 0 : 0.3 * t_unif(&seed);
    double ox = t_randint(&seed, 1000), oy = t_randint(&seed, 1000);
    double terrace = t_randint(&seed, 3) ? 0 : 1 + t_randint(&seed, 60);
    uint32_t *cell = malloc(cells * sizeof *cell), k;
    int32_t *xy = malloc(2 * (size_t)n * sizeof *xy);
    double *z = malloc(n * sizeof *z);
    struct vt_hierarchy_params prm;
    vt_hierarchy *h = NULL;
    size_t bad = 0;
    char name[160];
    struct line_test line = { 0 };
    int r, collinear;
    for (k = 0; k < cells; k++)
        cell[k] = k;
    for (k = 0; k < n; k++) { /* a random n-subset, in random order */
        uint32_t j = k + (uint32_t)t_randint(&seed, (int32_t)(cells - k)), c;
        c = cell[j], cell[j] = cell[k], cell[k] = c;
        xy[2 * k] = (int32_t)(c % side) * spacing, xy[2 * k + 1] = (int32_t)(c / side) * spacing;
        if (mode == 1 && spacing > 1)
            xy[2 * k] += t_randint(&seed, spacing), xy[2 * k + 1] += t_randint(&seed, spacing);
        if (mode == 2) { /* a dense unit lattice and three points far out: long thin tiles */
            static const int32_t far[3][2] = { { 0, 0 }, { 2000007, 3 }, { 1000005, 2000000 } };
            xy[2 * k] = k < 3 ? far[k][0] : 1000000 + (int32_t)(c % side);
            xy[2 * k + 1] = k < 3 ? far[k][1] : 1000000 + (int32_t)(c / side);
        }
        z[k] =
            floor(terrain(xy[2 * k] / (double)spacing + ox, xy[2 * k + 1] / (double)spacing + oy));
        if (terrace > 0)
            z[k] = terrace * floor(z[k] / terrace);
        if (t_unif(&seed) < nodata)
            z[k] = NAN;
    }
    for (k = 0; k < n; k++) /* degenerate: fewer than 3 valid points, or all on one line */
        if (!isnan(z[k]))
            line_add(&line, xy[2 * k], xy[2 * k + 1]);
    collinear = line.n < 3 || !line.off;
    snprintf(
        name, sizeof name,
        "soak points %u (%u of %ux%u, spacing %d, mode %d, rule %d, no-data %.2f, terraces %g)", i,
        n, side, side, (int)spacing, mode, rule, nodata, terrace);
    vt_hierarchy_params_default(&prm);
    prm.select = rule;
    prm.threads = 1 + i % 3;
    r = vt_hierarchy_create_points(n, xy, z, &prm, NULL, &h, &bad);
    if (collinear) {
        CHECK(r == VT_E_DEGENERATE, "%s: a degenerate set gave %s", name, vt_strerror(r));
    } else {
        CHECK(r == VT_OK, "%s: create: %s", name, vt_strerror(r));
    }
    if (r == VT_OK) {
        if (!collinear) {
            check_every_step(name, h, (int)n);
            check_global_errors(name, h, 0);
        }
        vt_hierarchy_destroy(h);
    }
    free(cell), free(xy), free(z);
}

int main(void)
{
    if (getenv("VT_SOAK")) {
        unsigned n = (unsigned)atoi(getenv("VT_SOAK")), i;
        unsigned from = getenv("VT_SOAK_FROM") ? (unsigned)atoi(getenv("VT_SOAK_FROM")) : 0;
        soak(n, from);
        for (i = from; i < from + n; i++)
            soak_points(i);
        return t_report("test_hierarchy soak");
    }
    bad_input();
    linear_exact_after_l0();
    grid_case("grid-l2", 40, 30, 0.0, VT_SELECT_L2, 400, 1, 0);
    grid_case("grid-linf", 40, 30, 0.0, VT_SELECT_LINF, 400, 2, 0);
    grid_case("grid-nodata-l2", 40, 30, 0.15, VT_SELECT_L2, 300, 3, 0);
    grid_case("grid-nodata-linf", 37, 29, 0.3, VT_SELECT_LINF, 300, 4, 0);
    grid_case("grid-to-zero", 14, 11, 0.0, VT_SELECT_L2, 1000, 5, 0);
    grid_case("grid-l2sum", 40, 30, 0.1, VT_SELECT_L2SUM, 300, 8, 0);
    /* quantised site heights (a step of 0.7 m on integer heights: every site carries a
     * quantisation error, which must never be "refined" by inserting the site again) */
    grid_case("grid-quant-l2", 40, 30, 0.1, VT_SELECT_L2, 600, 9, 0.7);
    grid_case("grid-quant-linf-to-end", 16, 12, 0.0, VT_SELECT_LINF, 1000, 10, 0.7);
    to_zero("to-zero-120x120-1-thread", 120, 120, 1, 21);
    to_zero("to-zero-97x61-2-threads", 97, 61, 2, 22);
    /* more than 16383 updates: the sample set's 14-bit marks wrap (samples.c) */
    to_zero("to-zero-150x125-2-threads", 150, 125, 2, 23);
    busy_machine();
    /* anisotropic grids (geographic spacing in true proportions): sample (c, r) at
     * lattice (c*sx, r*sy) */
    g_sx = 7, g_sy = 5;
    grid_case("grid-scaled-7x5", 40, 30, 0.1, VT_SELECT_L2, 300, 11, 0.5);
    g_sx = 1, g_sy = 3;
    grid_case("grid-scaled-1x3-linf", 25, 20, 0.0, VT_SELECT_LINF, 500, 12, 0);
    g_sx = g_sy = 1;
    points_case("points-l2", 1000, VT_SELECT_L2, 250, 6);
    points_case("points-linf", 1000, VT_SELECT_LINF, 250, 7);
    sibson_surface(VT_SELECT_L2, 21);
    sibson_surface(VT_SELECT_LINF, 22);
    sibson_surface(VT_SELECT_L2SUM, 23);
    quant_edges();
    determinism_and_report();
    trim_keeps_results();
    return t_report("test_hierarchy");
}
