/*
 * test_stream.c - the level stream: closed loop (decoded reconstruction equals the
 * encoder's approximation bit for bit at every level), determinism, truncation at
 * every byte offset, bit flips in every byte, incremental feeding, points and grids
 * with no-data.
 */
#include "test_util.h"
#include "voroterra.h"

#define NLEV 4
static const size_t *LEVELS;
static const size_t GRID_LEVELS[NLEV] = { 12, 30, 70, 160 };
static const size_t POINT_LEVELS[NLEV] = { 40, 80, 160, 300 };

struct run {
    vt_hierarchy *h;
    double *snap[NLEV]; /* the encoder's errors at each level */
    double *f;          /* sample values */
    size_t n;
    uint8_t *stream;
    size_t len;
};

static void run_free(struct run *R)
{
    int i;
    vt_hierarchy_destroy(R->h);
    for (i = 0; i < NLEV; i++)
        free(R->snap[i]);
    free(R->stream);
    free(R->f);
}

/* Step the hierarchy level by level, snapshotting its approximation, then encode. */
static int build(struct run *R, const struct vt_stream_geometry *geo)
{
    size_t lv = 0, k;
    int r;
    R->n = vt_hierarchy_sample_count(R->h);
    R->f = malloc(R->n * sizeof *R->f);
    for (k = 0; k < R->n; k++) {
        int32_t x, y;
        vt_hierarchy_sample(R->h, k, &x, &y, &R->f[k]);
    }
    for (;;) {
        struct vt_hierarchy_info info;
        vt_hierarchy_info(R->h, &info);
        while (lv < NLEV && info.tiles == LEVELS[lv]) {
            R->snap[lv] = malloc(R->n * sizeof(double));
            for (k = 0; k < R->n; k++)
                R->snap[lv][k] = vt_hierarchy_error(R->h, k);
            lv++;
        }
        if (lv == NLEV)
            break;
        if ((r = vt_hierarchy_step(R->h)) != VT_OK)
            return r;
    }
    if ((r = vt_hierarchy_run(R->h, NULL, NULL)) != VT_OK) /* max_tiles reached: records */
        return r;
    return vt_stream_encode(R->h, geo, NULL, &R->stream, &R->len, NULL);
}

/* Equal, or both NaN; within tol (grids: the encoder evaluates change sets by local
 * terms, which agree with the decoder's canonical evaluation to rounding). */
static int same(double a, double b, double tol)
{
    return (isnan(a) && isnan(b)) || a == b || fabs(a - b) <= tol;
}

/* The documented bound of hierarchy.h: 2^-36 of (max |f| + amplitude). */
static double grid_tol(const struct run *R)
{
    double lo = INFINITY, hi = -INFINITY;
    size_t k;
    for (k = 0; k < R->n; k++)
        if (isfinite(R->f[k]))
            lo = R->f[k] < lo ? R->f[k] : lo, hi = R->f[k] > hi ? R->f[k] : hi;
    return ldexp((fabs(lo) > fabs(hi) ? fabs(lo) : fabs(hi)) + (hi - lo), -36);
}

struct cbdata {
    struct run *R;
    int grid;
    const double *xy; /* points: query positions in input coordinates */
    size_t bad, levels;
};

static int on_level(void *opaque, vt_decoder *d, size_t level)
{
    struct cbdata *c = opaque;
    struct run *R = c->R;
    double *out = malloc(R->n * sizeof *out);
    size_t k, nout = 0;
    double tol = c->grid ? grid_tol(R) : 0.0;
    int r = c->grid ? vt_decoder_eval_samples(d, out)
                    : vt_decoder_eval_points(d, R->n, c->xy, out, &nout);
    CHECK(r == VT_OK, "eval at level %zu: %d", level, r);
    CHECK(vt_decoder_site_count(d) == LEVELS[level], "level %zu: %zu sites", level,
          vt_decoder_site_count(d));
    /* the decoded reconstruction gives the encoder's error: bit for bit for points,
     * to rounding for grids */
    for (k = 0; k < R->n; k++)
        if (!same(R->f[k] - out[k], R->snap[level][k], tol) && c->bad++ < 3)
            fprintf(stderr, "  sample %zu: decoded error %.17g, encoder %.17g\n", k,
                    R->f[k] - out[k], R->snap[level][k]);
    CHECK(c->bad == 0, "level %zu: %zu samples differ from the encoder", level, c->bad);
    c->levels++;
    free(out);
    return 0;
}

static void closed_loop(struct run *R, int grid, const double *xy, const char *what)
{
    vt_decoder *d;
    struct cbdata cb = { R, grid, xy, 0, 0 };
    size_t i;
    CHECK(vt_decoder_create(NULL, &d) == VT_OK, "create");
    vt_decoder_set_callback(d, on_level, &cb);
    /* feed in uneven pieces: progressive transmission */
    for (i = 0; i < R->len;) {
        size_t m = 1 + (i * 7919) % 97;
        m = m > R->len - i ? R->len - i : m;
        CHECK(vt_decoder_feed(d, R->stream + i, m) == VT_OK, "%s: feed at %zu: %s", what, i,
              vt_decoder_errmsg(d));
        i += m;
    }
    CHECK(vt_decoder_finish(d) == VT_OK, "%s: finish: %s", what, vt_decoder_errmsg(d));
    CHECK(cb.levels == NLEV, "%s: %zu levels decoded", what, cb.levels);
    {
        struct vt_stream_info in;
        struct vt_stream_level l;
        CHECK(vt_decoder_info(d, &in) == VT_OK && in.nlevels == NLEV, "%s: info", what);
        CHECK(!strcmp(vt_decoder_georef(d), grid ? "crs=test\nunits=m\n" : "") &&
                  !strcmp(in.geo.georef, vt_decoder_georef(d)),
              "%s: georeference record '%s'", what, vt_decoder_georef(d));
        CHECK(vt_decoder_level_info(d, NLEV - 1, &l) == VT_OK && l.end_offset == R->len - 12,
              "%s: last level ends before the end chunk", what);
    }
    vt_decoder_destroy(d);
}

/* Truncation at every offset and one flipped bit in every byte. */
static void damage(struct run *R, const char *what)
{
    vt_decoder *d;
    struct vt_stream_level lv[NLEV];
    size_t cut, i, k;
    uint8_t *copy = malloc(R->len);
    CHECK(vt_decoder_create(NULL, &d) == VT_OK, "create");
    vt_decoder_feed(d, R->stream, R->len);
    for (k = 0; k < NLEV; k++)
        vt_decoder_level_info(d, k, &lv[k]);
    vt_decoder_destroy(d);

    for (cut = 0; cut < R->len; cut++) {
        size_t expect = 0;
        int r;
        for (k = 0; k < NLEV; k++)
            expect += lv[k].end_offset <= cut;
        vt_decoder_create(NULL, &d);
        r = vt_decoder_feed(d, R->stream, cut);
        CHECK(r == VT_OK, "%s: cut %zu: feed %d", what, cut, r);
        r = vt_decoder_finish(d);
        CHECK(r == VT_E_TRUNCATED, "%s: cut %zu: finish %d", what, cut, r);
        CHECK(vt_decoder_levels_done(d) == expect, "%s: cut %zu: %zu levels, want %zu", what, cut,
              vt_decoder_levels_done(d), expect);
        vt_decoder_destroy(d);
    }
    for (i = 0; i < R->len; i++) {
        size_t before = 0;
        int r;
        memcpy(copy, R->stream, R->len);
        copy[i] ^= (uint8_t)(1u << (i % 8));
        for (k = 0; k < NLEV; k++)
            before += lv[k].end_offset <= i;
        vt_decoder_create(NULL, &d);
        vt_decoder_feed(d, copy, R->len);
        r = vt_decoder_finish(d);
        /* detected: a checksum, or a length that now points past the end */
        CHECK(r == VT_E_CORRUPT || r == VT_E_UNSUPPORTED || r == VT_E_TRUNCATED,
              "%s: flip in byte %zu: status %d", what, i, r);
        /* a flip inside the header's level table can change later chunk sizes only */
        CHECK(vt_decoder_levels_done(d) <= before, "%s: flip in byte %zu: %zu levels (> %zu)", what,
              i, vt_decoder_levels_done(d), before);
        vt_decoder_destroy(d);
    }
    free(copy);
}

static float field(double x, double y)
{
    return (float)nearbyint(100.0 * sin(0.21 * x) * cos(0.17 * y) + 0.5 * x +
                            40.0 * exp(-0.01 * ((x - 20) * (x - 20) + (y - 15) * (y - 15))));
}

static void grid_case(int holes, uint32_t sx, uint32_t sy)
{
    const uint32_t W = 48, H = 37;
    float *z = malloc(W * H * sizeof *z);
    struct vt_hierarchy_params p;
    struct vt_stream_geometry geo = { 100.0, 2000.0, 30.0, 30.0, -100, "t", "crs=test\nunits=m\n" };
    struct run R, R2;
    uint32_t r, c;
    int st;
    LEVELS = GRID_LEVELS;
    for (r = 0; r < H; r++)
        for (c = 0; c < W; c++) {
            double dx = c - 30.0, dy = r - 10.0;
            z[r * W + c] = field(c, r);
            if (holes && (dx * dx + dy * dy < 30 || (r > 30 && c < 6)))
                z[r * W + c] = NAN;
        }
    vt_hierarchy_params_default(&p);
    p.levels = LEVELS, p.nlevels = NLEV, p.max_tiles = LEVELS[NLEV - 1], p.threads = 1;
    p.quant_step = vt_stream_default_quant(z, NULL, W * H);
    p.grid_sx = sx, p.grid_sy = sy;
    CHECK(p.quant_step == 1.0, "integer heights: step %g", p.quant_step);
    memset(&R, 0, sizeof R);
    memset(&R2, 0, sizeof R2);
    CHECK(vt_hierarchy_create_grid(z, W, H, &p, NULL, &R.h) == VT_OK, "create");
    st = build(&R, &geo);
    CHECK(st == VT_OK, "grid encode: %d", st);
    closed_loop(&R, 1, NULL, holes ? "grid with holes" : "grid");
    damage(&R, holes ? "grid with holes" : "grid");
    /* determinism */
    vt_hierarchy_create_grid(z, W, H, &p, NULL, &R2.h);
    CHECK(build(&R2, &geo) == VT_OK, "second encode");
    CHECK(R2.len == R.len && !memcmp(R.stream, R2.stream, R.len), "same input -> same bytes");
    run_free(&R);
    run_free(&R2);
    free(z);
}

static void points_case(void)
{
    const size_t N = 900;
    int32_t *xy = malloc(2 * N * sizeof *xy);
    double *z = malloc(N * sizeof *z), *q = malloc(2 * N * sizeof *q);
    struct vt_hierarchy_params p;
    struct vt_stream_geometry geo = { 500.0, -20.0, 0.01, 0.01, 2, "pts", NULL };
    struct run R;
    uint64_t seed = 7;
    size_t i;
    int st;
    LEVELS = POINT_LEVELS;
    for (i = 0; i < N; i++) {
        xy[2 * i] = t_randint(&seed, 5000);
        xy[2 * i + 1] = t_randint(&seed, 3000);
        if (i % 50 == 0 && i) /* some on a line, some clustered */
            xy[2 * i] = xy[2 * i - 2] + 1, xy[2 * i + 1] = xy[2 * i - 1];
        z[i] = 0.37 * field(xy[2 * i] / 100.0, xy[2 * i + 1] / 100.0) + 0.001 * (double)i;
    }
    /* distinct positions */
    for (i = 0; i < N; i++) {
        size_t j;
        for (j = 0; j < i; j++)
            if (xy[2 * i] == xy[2 * j] && xy[2 * i + 1] == xy[2 * j + 1])
                xy[2 * i] = (xy[2 * i] + 13 * (int32_t)i) % 5000, j = (size_t)-1;
        q[2 * i] = geo.x0 + xy[2 * i] * geo.dx;
        q[2 * i + 1] = geo.y0 + xy[2 * i + 1] * geo.dy;
    }
    vt_hierarchy_params_default(&p);
    p.levels = LEVELS, p.nlevels = NLEV, p.max_tiles = LEVELS[NLEV - 1], p.threads = 2;
    p.quant_step = 0.05;
    memset(&R, 0, sizeof R);
    CHECK(vt_hierarchy_create_points(N, xy, z, &p, NULL, &R.h, NULL) == VT_OK, "create");
    st = build(&R, &geo);
    CHECK(st == VT_OK, "points encode: %d", st);
    closed_loop(&R, 0, q, "points");
    damage(&R, "points");
    run_free(&R);
    free(xy), free(z), free(q);
}

static void quant_defaults(void)
{
    float a[4] = { 1533, 2478, NAN, 1900 };
    float b[3] = { 0.0f, 1.234f, 0.5f };
    double c[2] = { 7, 7 };
    CHECK(vt_stream_default_quant(a, NULL, 4) == 1.0, "integers: %g",
          vt_stream_default_quant(a, NULL, 4));
    CHECK(vt_stream_default_quant(b, NULL, 3) == 0.001, "0-1.234: %g",
          vt_stream_default_quant(b, NULL, 3));
    CHECK(vt_stream_default_quant(NULL, c, 2) > 0, "flat");
    {
        double d[2] = { 0, 945.5 }; /* amplitude 945.5 -> A/1000 = 0.9455 -> 0.5 */
        CHECK(vt_stream_default_quant(NULL, d, 2) == 0.5, "1-2-5: %g",
              vt_stream_default_quant(NULL, d, 2));
    }
}

int main(void)
{
    quant_defaults();
    grid_case(0, 1, 1);
    grid_case(1, 1, 1);
    grid_case(1, 3, 2); /* anisotropic lattice: cell (c, r) at (3c, 2r) */
    points_case();
    return t_report("test_stream");
}
