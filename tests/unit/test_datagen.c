/*
 * test_datagen.c - unit tests of data-gen (the vt_datagen library).
 *
 * Determinism: every generator's output is hashed (FNV-1a 64 over its
 * little-endian bytes) and compared with a hash fixed below, computed once on
 * x86-64 and valid on every IEEE machine with FLT_EVAL_METHOD == 0; each
 * output is also generated twice and compared byte for byte.
 * Properties: Franke's range and values, exact planarity, step values,
 * diamond-square lattice = pointwise evaluation, the caldera's flat lake,
 * the requested hole fraction, points inside their box, the Poisson-disk
 * distance, requested duplicates and collinear runs, and the private
 * elementary functions against libm.
 *
 * Exits non-zero on failure; each failed check prints a line naming it.
 * If a change to a generator is intended, rerun with VT_DATAGEN_PRINT_HASHES=1
 * to print the new hashes, and say in the commit why the output changed.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vt_datagen.h"
#include "datagen_math.h"

static int failures = 0;
static int checks = 0;
static int print_hashes = 0;

#define CHECK(cond, ...)                                                                           \
    do {                                                                                           \
        checks++;                                                                                  \
        if (!(cond)) {                                                                             \
            failures++;                                                                            \
            fprintf(stderr, "%s:%d: check failed: ", __FILE__, __LINE__);                          \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fputc('\n', stderr);                                                                   \
        }                                                                                          \
    } while (0)

/* ---- hashing ---- */

#define FNV_OFFSET UINT64_C(0xcbf29ce484222325)

static uint64_t fnv_byte(uint64_t h, unsigned char b)
{
    return (h ^ b) * UINT64_C(0x100000001b3);
}

static uint64_t hash_floats(const float *v, size_t n)
{
    uint64_t h = FNV_OFFSET;
    size_t i;
    for (i = 0; i < n; i++) {
        uint32_t b;
        int k;
        memcpy(&b, &v[i], sizeof b);
        for (k = 0; k < 4; k++)
            h = fnv_byte(h, (unsigned char)(b >> (8 * k)));
    }
    return h;
}

static uint64_t hash_doubles(const double *v, size_t n)
{
    uint64_t h = FNV_OFFSET;
    size_t i;
    for (i = 0; i < n; i++) {
        uint64_t b;
        int k;
        memcpy(&b, &v[i], sizeof b);
        for (k = 0; k < 8; k++)
            h = fnv_byte(h, (unsigned char)(b >> (8 * k)));
    }
    return h;
}

static void check_hash(const char *what, uint64_t got, uint64_t want)
{
    if (print_hashes)
        printf("    UINT64_C(0x%016llx), /* %s */\n", (unsigned long long)got, what);
    else
        CHECK(got == want, "determinism: hash of %s is 0x%016llx, expected 0x%016llx", what,
              (unsigned long long)got, (unsigned long long)want);
}

static uint32_t float_bits(float f)
{
    uint32_t b;
    memcpy(&b, &f, sizeof b);
    return b;
}

/* ---- elementary functions ---- */

static double rel_err(double got, double want)
{
    if (got == want)
        return 0.0;
    return fabs(got - want) / fabs(want);
}

static void test_math(void)
{
    double x, worst = 0.0, s, c;
    int k;

    CHECK(FLT_EVAL_METHOD == 0, "float evaluation: FLT_EVAL_METHOD is %d, expected 0",
          (int)FLT_EVAL_METHOD);
    CHECK(vt__dg_exp(0.0) == 1.0, "exp(0) == 1");
    CHECK(vt__dg_log(1.0) == 0.0, "log(1) == 0");
    CHECK(vt__dg_exp(800.0) == HUGE_VAL && vt__dg_exp(-800.0) == 0.0, "exp overflow/underflow");
    CHECK(isnan(vt__dg_log(-1.0)) && vt__dg_log(0.0) == -HUGE_VAL, "log(-1), log(0)");
    for (k = 0, x = -700.0; x <= 700.0; x += 0.37, k++)
        if (rel_err(vt__dg_exp(x), exp(x)) > worst)
            worst = rel_err(vt__dg_exp(x), exp(x));
    CHECK(worst < 4e-16 * 8, "exp accuracy: worst relative error %.3g", worst);
    worst = 0.0;
    for (x = 1e-300; x < 1e300; x *= 1.7)
        if (rel_err(vt__dg_log(x), log(x)) > worst)
            worst = rel_err(vt__dg_log(x), log(x));
    for (x = 0.5; x < 2.0; x += 0.001)
        if (x != 1.0 && fabs(vt__dg_log(x) - log(x)) > 4.0 * DBL_EPSILON * fabs(log(x)) + 1e-300)
            worst = 1.0;
    CHECK(worst < 4e-16 * 8, "log accuracy: worst relative error %.3g", worst);
    CHECK(rel_err(vt__dg_pow(2.0, -0.8), pow(2.0, -0.8)) < 1e-15, "pow(2, -0.8)");
    CHECK(vt__dg_log(5e-324) < -744.0 && vt__dg_log(5e-324) > -745.0, "log of a subnormal");
    worst = 0.0;
    for (x = -720.0; x <= 720.0; x += 0.173) {
        vt__dg_sincos_deg(x, &s, &c);
        /* long double reference: the double product x * pi/180 alone would
         * be off by up to 1e-15 rad at 720 degrees */
        long double xr = (long double)x * (3.14159265358979323846264338327950288L / 180.0L);
        if (fabs(s - (double)sinl(xr)) > worst)
            worst = fabs(s - (double)sinl(xr));
        if (fabs(c - (double)cosl(xr)) > worst)
            worst = fabs(c - (double)cosl(xr));
    }
    CHECK(worst < 1e-15, "sincos accuracy: worst absolute error %.3g", worst);
    for (k = -8; k <= 8; k++) {
        vt__dg_sincos_deg(90.0 * k, &s, &c);
        CHECK(fabs(s) == (k & 1 ? 1.0 : 0.0) && fabs(c) == (k & 1 ? 0.0 : 1.0),
              "sincos(%d degrees) exact", 90 * k);
    }
}

/* ---- fields ---- */

static void test_field_api(void)
{
    struct vt_datagen_field f;
    struct vt_datagen_param_info pi;
    enum vt_datagen_kind kind;
    unsigned k, i;

    for (k = 0; k < VT_DATAGEN_KIND_COUNT; k++) {
        const char *name = vt_datagen_kind_name((enum vt_datagen_kind)k);
        CHECK(name != NULL && vt_datagen_kind_from_name(name, &kind) == VT_OK && kind == k,
              "kind names: '%s' round-trips", name ? name : "(null)");
        CHECK(vt_datagen_field_default((enum vt_datagen_kind)k, &f) == VT_OK &&
                  vt_datagen_field_check(&f) == VT_OK,
              "defaults of '%s' are within their bounds", name);
        for (i = 0; vt_datagen_param_info((enum vt_datagen_kind)k, i, &pi) == VT_OK; i++) {
            CHECK(pi.min <= pi.def && pi.def <= pi.max, "param %s.%s bounds", name, pi.name);
            CHECK(vt_datagen_field_set(&f, pi.name, pi.max) == VT_OK, "set %s.%s to max", name,
                  pi.name);
            CHECK(vt_datagen_field_set(&f, pi.name, NAN) == VT_E_INVALID, "set %s.%s NaN", name,
                  pi.name);
            if (pi.max < 1e300)
                CHECK(vt_datagen_field_set(&f, pi.name, pi.max * 2 + 1) == VT_E_INVALID,
                      "set %s.%s above max", name, pi.name);
            if (pi.integer)
                CHECK(vt_datagen_field_set(&f, pi.name, pi.min + 0.5) == VT_E_INVALID,
                      "set %s.%s non-integer", name, pi.name);
        }
        CHECK(i == vt_datagen_param_count((enum vt_datagen_kind)k) && i <= VT_DATAGEN_MAX_PARAMS,
              "param count of %s", name);
        CHECK(vt_datagen_field_set(&f, "no_such_param", 1.0) == VT_E_NOT_FOUND,
              "unknown param of %s", name);
    }
    CHECK(vt_datagen_kind_from_name("ds", &kind) == VT_OK && kind == VT_DATAGEN_DIAMOND_SQUARE,
          "kind alias ds");
    CHECK(vt_datagen_kind_from_name("nope", &kind) == VT_E_NOT_FOUND, "unknown kind name");
    CHECK(vt_datagen_kind_name((enum vt_datagen_kind)99) == NULL, "kind name out of range");
    CHECK(vt_datagen_field_default((enum vt_datagen_kind)99, &f) == VT_E_INVALID,
          "default of an unknown kind");
    vt_datagen_field_default(VT_DATAGEN_FBM, &f);
    f.params[0] = 2.5;
    CHECK(vt_datagen_field_check(&f) == VT_E_INVALID && isnan(vt_datagen_eval(&f, 0.5, 0.5)),
          "a bad field evaluates to NaN");
    vt_datagen_field_default(VT_DATAGEN_FBM, &f);
    CHECK(isnan(vt_datagen_eval(&f, NAN, 0.5)) && isnan(vt_datagen_eval(&f, 0.5, 3.0)),
          "eval outside [-1, 2] is NaN");
    {
        float out[4];
        CHECK(vt_datagen_grid(&f, 0, 4, out) == VT_E_INVALID, "grid of width 0");
        CHECK(vt_datagen_grid(NULL, 2, 2, out) == VT_E_INVALID, "grid of a NULL field");
        CHECK(vt_datagen_grid(&f, 2, 2, NULL) == VT_E_INVALID, "grid into NULL");
    }
}

static double franke_ref(double x, double y)
{
    return 0.75 * exp(-((9 * x - 2) * (9 * x - 2) + (9 * y - 2) * (9 * y - 2)) / 4) +
           0.75 * exp(-(9 * x + 1) * (9 * x + 1) / 49 - (9 * y + 1) / 10) +
           0.5 * exp(-((9 * x - 7) * (9 * x - 7) + (9 * y - 3) * (9 * y - 3)) / 4) -
           0.2 * exp(-(9 * x - 4) * (9 * x - 4) - (9 * y - 7) * (9 * y - 7));
}

static void test_franke(void)
{
    struct vt_datagen_field f;
    const uint32_t n = 513;
    float *g = malloc((size_t)n * n * sizeof *g);
    double lo = HUGE_VAL, hi = -HUGE_VAL, worst = 0.0;
    size_t k;
    int i, j;

    vt_datagen_field_default(VT_DATAGEN_FRANKE, &f);
    /* Franke's function at the corners and the centre (values from its
     * definition, checked against libm), and its extrema on the square */
    CHECK(fabs(vt_datagen_eval(&f, 0, 0) - 0.7664205912849231) < 1e-15, "franke(0, 0)");
    CHECK(fabs(vt_datagen_eval(&f, 1, 1) - 0.03586959238610449) < 1e-15, "franke(1, 1)");
    CHECK(fabs(vt_datagen_eval(&f, 0.5, 0.5) - 0.3257620892806842) < 1e-15, "franke(.5, .5)");
    CHECK(fabs(vt_datagen_eval(&f, 0.20599157, 0.20805014) - 1.2200325712) < 1e-9,
          "franke maximum 1.2200326 near (0.2060, 0.2081)");
    CHECK(fabs(vt_datagen_eval(&f, 0.45571038, 0.78419068) - 0.0011152824) < 1e-9,
          "franke minimum 0.0011153 near (0.4557, 0.7842)");
    for (i = 0; i <= 50; i++)
        for (j = 0; j <= 50; j++) {
            double e =
                fabs(vt_datagen_eval(&f, i / 50.0, j / 50.0) - franke_ref(i / 50.0, j / 50.0));
            if (e > worst)
                worst = e;
        }
    CHECK(worst < 1e-14, "franke agrees with a libm reference: worst error %.3g", worst);
    CHECK(g != NULL && vt_datagen_grid(&f, n, n, g) == VT_OK, "franke grid");
    if (g == NULL)
        return;
    for (k = 0; k < (size_t)n * n; k++) {
        lo = g[k] < lo ? g[k] : lo;
        hi = g[k] > hi ? g[k] : hi;
    }
    CHECK(lo >= 0.00111 && lo < 0.0012 && hi > 1.2195 && hi <= 1.22004,
          "franke range on a 513x513 grid is [%.7g, %.7g], expected within [0.00111, 1.22004]", lo,
          hi);
    /* row 0 is north: the top-left sample is F(0, 1), the bottom-left F(0, 0) */
    CHECK(g[0] == (float)vt_datagen_eval(&f, 0, 1) &&
              g[(size_t)(n - 1) * n] == (float)vt_datagen_eval(&f, 0, 0),
          "grid orientation: row 0 is v = 1");
    free(g);
}

static void test_plane(void)
{
    struct vt_datagen_field f;
    float g[65 * 65];
    static float g2[101 * 77];
    uint32_t r, c;
    double worst = 0.0;
    int exact = 1;

    /* 65 columns: u = c/64 and every product and sum is exact, so the
     * second differences are exactly 0 */
    vt_datagen_field_default(VT_DATAGEN_PLANE, &f);
    f.params[0] = 3.0;
    f.params[1] = -1.5;
    f.params[2] = 0.25;
    CHECK(vt_datagen_grid(&f, 65, 65, g) == VT_OK, "plane grid");
    for (r = 0; r < 65; r++)
        for (c = 1; c + 1 < 65; c++)
            if (g[r * 65 + c - 1] - 2.0f * g[r * 65 + c] + g[r * 65 + c + 1] != 0.0f)
                exact = 0;
    for (r = 1; r + 1 < 65; r++)
        for (c = 0; c < 65; c++)
            if (g[(r - 1) * 65 + c] - 2.0f * g[r * 65 + c] + g[(r + 1) * 65 + c] != 0.0f)
                exact = 0;
    CHECK(exact, "plane: second differences exactly 0 on a dyadic 65x65 grid");
    CHECK(g[64 * 65] == 3.0f && g[64] == 3.0f - 1.5f + 0.25f, "plane corner values");
    /* any size and slopes: within a few float ulps of the values */
    f.params[0] = 100.0;
    f.params[1] = 0.7;
    f.params[2] = -0.3;
    CHECK(vt_datagen_grid(&f, 101, 77, g2) == VT_OK, "plane grid 101x77");
    for (r = 0; r < 77; r++)
        for (c = 1; c + 1 < 101; c++) {
            double d2 = (double)g2[r * 101 + c - 1] - 2.0 * g2[r * 101 + c] + g2[r * 101 + c + 1];
            if (fabs(d2) > worst)
                worst = fabs(d2);
        }
    CHECK(worst <= 4.0 * 100.7 * FLT_EPSILON, "plane: second differences %.3g, float rounding only",
          worst);
    CHECK(fabs(vt_datagen_eval(&f, 0.3, 0.6) - (100.0 + 0.7 * 0.3 - 0.3 * 0.6)) < 1e-13,
          "plane: eval");
}

static void test_step(void)
{
    struct vt_datagen_field f;
    float g[40 * 30];
    uint32_t r, c;
    int ok = 1;
    vt_datagen_field_default(VT_DATAGEN_STEP, &f);
    f.params[2] = -2.0;
    f.params[3] = 5.0;
    CHECK(vt_datagen_grid(&f, 40, 30, g) == VT_OK, "step grid");
    for (r = 0; r < 30; r++)
        for (c = 0; c < 40; c++)
            if (g[r * 40 + c] != ((double)c / 39.0 >= 0.5 ? 5.0f : -2.0f))
                ok = 0;
    CHECK(ok, "step: angle 0 is a north-south cliff at u = 0.5, high to the east");
    f.params[0] = 90.0;
    f.params[1] = 0.25;
    CHECK(vt_datagen_eval(&f, 0.1, 0.76) == 5.0 && vt_datagen_eval(&f, 0.9, 0.74) == -2.0,
          "step: angle 90, offset 0.25 puts the cliff at v = 0.75");
}

static void test_diamond_square(void)
{
    struct vt_datagen_field f;
    const uint32_t n = 129; /* 2^7 + 1 */
    float *g = malloc((size_t)n * n * sizeof *g);
    double xyz[3 * 200];
    struct vt_datagen_points_params pp;
    uint32_t r, c;
    int ok = 1, k;

    vt_datagen_field_default(VT_DATAGEN_DIAMOND_SQUARE, &f);
    f.seed = 42;
    f.params[0] = 7;
    CHECK(g != NULL && vt_datagen_grid(&f, n, n, g) == VT_OK, "diamond-square grid");
    if (g == NULL)
        return;
    /* the grid (built from the whole lattice) equals pointwise evaluation */
    for (r = 0; r < n; r += 3)
        for (c = 0; c < n; c += 5)
            if (g[r * n + c] != (float)vt_datagen_eval(&f, c / 128.0, (n - 1 - r) / 128.0))
                ok = 0;
    CHECK(ok, "diamond-square: lattice grid == pointwise eval at the nodes");
    /* scattered points (lattice, batch) == pointwise eval, bit for bit */
    vt_datagen_points_default(VT_DATAGEN_SAMPLING_UNIFORM, &pp);
    pp.seed = 5;
    CHECK(vt_datagen_points(&f, &pp, 200, xyz) == VT_OK, "diamond-square points");
    ok = 1;
    for (k = 0; k < 200; k++)
        if (xyz[3 * k + 2] != vt_datagen_eval(&f, xyz[3 * k], xyz[3 * k + 1]))
            ok = 0;
    CHECK(ok, "diamond-square: batched points == pointwise eval");
    /* the deepest lattice is still cheap and finite pointwise */
    f.params[0] = 16;
    ok = 1;
    for (k = 0; k < 50; k++) {
        double z = vt_datagen_eval(&f, k / 49.0, 0.37);
        if (!(z > -10 && z < 10))
            ok = 0;
    }
    CHECK(ok, "diamond-square: levels 16 pointwise");
    free(g);
}

static void test_caldera(void)
{
    struct vt_datagen_field f;
    float *g = NULL, *g2;
    uint32_t w = 0, h = 0;
    size_t k, n, lake = 0, above = 0;
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    int integral = 1;

    CHECK(vt_datagen_default_input(&g, &w, &h) == VT_OK && g != NULL, "default input");
    if (g == NULL)
        return;
    CHECK(w == 336 && h == 459, "default input is 336x459, got %ux%u", (unsigned)w, (unsigned)h);
    n = (size_t)w * h;
    vt_datagen_default_field(&f);
    for (k = 0; k < n; k++) {
        lo = g[k] < lo ? g[k] : lo;
        hi = g[k] > hi ? g[k] : hi;
        if (g[k] == (float)f.params[2])
            lake++;
        if (floorf(g[k]) != g[k])
            integral = 0;
    }
    CHECK(lo >= 1500 && hi <= 2500 && hi - lo > 600, "default input range [%g, %g] m", lo, hi);
    CHECK(integral, "default input heights are whole metres");
    CHECK(lake > n / 5, "caldera: the lake is flat (%zu samples at lake level)", lake);
    /* the cone is an island: samples above the lake inside the caldera */
    {
        double u = 0.5 - 0.42 * f.params[0], v = 0.5 + 0.12 * f.params[0] * f.params[7];
        CHECK(vt_datagen_eval(&f, u + 0.01, v) > f.params[2] + 100, "caldera: cone above the lake");
    }
    g2 = malloc(n * sizeof *g2);
    CHECK(g2 != NULL && vt_datagen_default_grid(g2) == VT_OK && memcmp(g, g2, n * 4) == 0,
          "default_grid == default_input");
    check_hash("default input 336x459", hash_floats(g, n), UINT64_C(0x4cfbd823b2c7ad39));
    for (k = 0; k < n; k++)
        if (g[k] > 2100)
            above++;
    CHECK(above > 0, "caldera: a rim above 2100 m");
    free(g2);
    vt_datagen_free(g);
    vt_datagen_free(NULL);
}

/* ---- holes ---- */

static void test_holes(void)
{
    static const double fractions[] = { 0.0, 0.01, 0.1, 0.35, 0.8, 1.0 };
    struct vt_datagen_field f;
    const uint32_t w = 120, h = 90;
    size_t n = (size_t)w * h, k, nodata, nan_count, with_nb, isolated;
    float *g = malloc(n * sizeof *g), *g2 = malloc(n * sizeof *g2);
    unsigned i;

    if (g == NULL || g2 == NULL) {
        CHECK(0, "holes: out of memory");
        return;
    }
    vt_datagen_field_default(VT_DATAGEN_FRANKE, &f);
    for (i = 0; i < sizeof fractions / sizeof fractions[0]; i++) {
        size_t want = (size_t)floor(fractions[i] * (double)n + 0.5);
        vt_datagen_grid(&f, w, h, g);
        CHECK(vt_datagen_holes(g, w, h, fractions[i], 0.0, 7, &nodata) == VT_OK, "holes %g",
              fractions[i]);
        nan_count = 0;
        with_nb = 0;
        isolated = 0;
        for (k = 0; k < n; k++)
            if (isnan(g[k])) {
                size_t r = k / w, c = k % w;
                int nb = (c > 0 && isnan(g[k - 1])) + (c + 1 < w && isnan(g[k + 1])) +
                         (r > 0 && isnan(g[k - w])) + (r + 1 < h && isnan(g[k + w]));
                nan_count++;
                with_nb += nb > 0;
                isolated += nb == 0;
                CHECK(float_bits(g[k]) == UINT32_C(0x7fc00000) || fractions[i] == 0,
                      "holes: canonical NaN bits");
            }
        CHECK(nodata == want && nan_count == want,
              "hole fraction %g: %zu NaN (reported %zu), expected %zu", fractions[i], nan_count,
              nodata, want);
        CHECK(nan_count == 0 || isolated * 50 <= nan_count,
              "holes are blobs: %zu of %zu NaN cells are isolated", isolated, nan_count);
        vt_datagen_grid(&f, w, h, g2);
        vt_datagen_holes(g2, w, h, fractions[i], 0.0, 7, NULL);
        CHECK(memcmp(g, g2, n * sizeof *g) == 0, "holes %g: identical twice", fractions[i]);
        (void)with_nb;
    }
    /* holes are cumulative: NaN already present count toward the target */
    vt_datagen_grid(&f, w, h, g);
    vt_datagen_holes(g, w, h, 0.1, 3.0, 1, NULL);
    vt_datagen_holes(g, w, h, 0.2, 3.0, 2, &nodata);
    CHECK(nodata == (size_t)floor(0.2 * (double)n + 0.5), "holes: cumulative target");
    CHECK(vt_datagen_holes(g, w, h, 1.5, 0.0, 1, NULL) == VT_E_INVALID, "holes: fraction > 1");
    vt_datagen_grid(&f, w, h, g);
    vt_datagen_holes(g, w, h, 0.1, 0.0, 3, NULL);
    check_hash("holes 0.1 in franke 120x90", hash_floats(g, n), UINT64_C(0x42ba47ff509fce68));
    free(g);
    free(g2);
}

/* ---- points ---- */

static int cmp_xy(const void *a, const void *b)
{
    const double *p = a, *q = b;
    if (p[0] != q[0])
        return p[0] < q[0] ? -1 : 1;
    if (p[1] != q[1])
        return p[1] < q[1] ? -1 : 1;
    return 0;
}

static size_t distinct_xy(const double *xyz, size_t n)
{
    double *t = malloc(3 * n * sizeof *t);
    size_t k, d = 0;
    if (t == NULL)
        return 0;
    memcpy(t, xyz, 3 * n * sizeof *t);
    qsort(t, n, 3 * sizeof *t, cmp_xy);
    for (k = 0; k < n; k++)
        if (k == 0 || cmp_xy(&t[3 * k], &t[3 * (k - 1)]) != 0)
            d++;
    free(t);
    return d;
}

static void test_points(void)
{
    static const uint64_t sampling_want[VT_DATAGEN_SAMPLING_COUNT] = {
        UINT64_C(0xcb750852f58eaa62), /* uniform */
        UINT64_C(0xc984f382d74bf3e1), /* poisson */
        UINT64_C(0x696f8ad5c9ac9f57), /* clustered */
        UINT64_C(0x119f8bf832ec71d2), /* scanlines */
    };
    static const double boxes[][4] = { { 0, 0, 1, 1 },
                                       { -3.5, 10, 2, 11 },
                                       { 1e9, 1e9, 1e9 + 1000, 1e9 + 250 },
                                       { 0, 0, 1e-9, 2e-9 } };
    struct vt_datagen_field f;
    struct vt_datagen_points_params pp;
    const size_t n = 3000;
    double *a = malloc(3 * n * sizeof *a), *b = malloc(3 * n * sizeof *b);
    unsigned s, bi;
    size_t k;

    if (a == NULL || b == NULL) {
        CHECK(0, "points: out of memory");
        return;
    }
    vt_datagen_field_default(VT_DATAGEN_FRANKE, &f);
    for (s = 0; s < VT_DATAGEN_SAMPLING_COUNT; s++)
        for (bi = 0; bi < sizeof boxes / sizeof boxes[0]; bi++) {
            const char *name = vt_datagen_sampling_name((enum vt_datagen_sampling)s);
            int inside = 1, zok = 1;
            vt_datagen_points_default((enum vt_datagen_sampling)s, &pp);
            pp.seed = 100 + s;
            pp.xmin = boxes[bi][0];
            pp.ymin = boxes[bi][1];
            pp.xmax = boxes[bi][2];
            pp.ymax = boxes[bi][3];
            CHECK(vt_datagen_points(&f, &pp, n, a) == VT_OK, "points %s box %u", name, bi);
            CHECK(vt_datagen_points(&f, &pp, n, b) == VT_OK && memcmp(a, b, 3 * n * sizeof *a) == 0,
                  "points %s box %u: identical twice", name, bi);
            for (k = 0; k < n; k++) {
                double x = a[3 * k], y = a[3 * k + 1];
                if (!(x >= pp.xmin && x <= pp.xmax && y >= pp.ymin && y <= pp.ymax))
                    inside = 0;
                if (a[3 * k + 2] != vt_datagen_eval(&f, (x - pp.xmin) / (pp.xmax - pp.xmin),
                                                    (y - pp.ymin) / (pp.ymax - pp.ymin)))
                    zok = 0;
            }
            CHECK(inside, "points %s box %u: all inside the box", name, bi);
            CHECK(zok, "points %s box %u: z is the field at (u, v)", name, bi);
            CHECK(distinct_xy(a, n) == n, "points %s box %u: no accidental duplicates", name, bi);
            if (bi == 1) {
                char what[64];
                snprintf(what, sizeof what, "%s points, 3000 in box 1", name);
                check_hash(what, hash_doubles(a, 3 * n), sampling_want[s]);
            }
        }

    /* Poisson-disk: explicit and automatic radius, brute force */
    {
        double radii[2] = { 0.012, 0.0 };
        unsigned ri;
        for (ri = 0; ri < 2; ri++) {
            double r, dmin2 = HUGE_VAL;
            size_t i, j;
            vt_datagen_points_default(VT_DATAGEN_SAMPLING_POISSON, &pp);
            pp.seed = 9;
            pp.xmax = 1.5;
            pp.params[0] = radii[ri];
            r = radii[ri] > 0 ? radii[ri] : sqrt(0.45 / (double)n) * sqrt(1.5) * sqrt(1.0);
            CHECK(vt_datagen_points(NULL, &pp, n, a) == VT_OK, "poisson r=%g", radii[ri]);
            for (i = 0; i < n; i++)
                for (j = i + 1; j < n; j++) {
                    double dx = a[3 * i] - a[3 * j], dy = a[3 * i + 1] - a[3 * j + 1];
                    if (dx * dx + dy * dy < dmin2)
                        dmin2 = dx * dx + dy * dy;
                }
            CHECK(dmin2 >= r * r, "poisson: minimum distance %.6g, requested %.6g", sqrt(dmin2), r);
            CHECK(a[2] == 0.0, "points with a NULL field have z = 0");
        }
        pp.params[0] = 0.1; /* 3000 discs of radius 0.05 do not fit in 1.5 x 1 */
        CHECK(vt_datagen_points(NULL, &pp, n, a) == VT_E_INVALID, "poisson: too large min_dist");
    }

    /* duplicates and collinear runs on request */
    {
        size_t ndup = (size_t)floor(0.1 * (double)n + 0.5), runs = 0, d;
        vt_datagen_points_default(VT_DATAGEN_SAMPLING_UNIFORM, &pp);
        pp.seed = 11;
        pp.xmin = -20;
        pp.xmax = 30;
        pp.duplicate_fraction = 0.1;
        CHECK(vt_datagen_points(&f, &pp, n, a) == VT_OK, "duplicates");
        d = distinct_xy(a, n);
        CHECK(d <= n - ndup && d >= n - ndup - 5, "duplicates: %zu distinct of %zu, expected %zu",
              d, n, n - ndup);
        check_hash("uniform points with 10% duplicates", hash_doubles(a, 3 * n),
                   UINT64_C(0x93859a16ac634be7));

        pp.duplicate_fraction = 0.0;
        pp.collinear_fraction = 0.2;
        pp.run_length = 10;
        CHECK(vt_datagen_points(&f, &pp, n, a) == VT_OK, "collinear");
        for (k = 0; k + 10 <= n; k += 10) {
            /* the run's points on one line, exactly: cross products are exact
             * on the power-of-two lattice */
            const double *p0 = &a[3 * k], *p1 = &a[3 * (k + 1)];
            size_t m;
            int col = 1;
            for (m = 2; m < 10; m++) {
                const double *pm = &a[3 * (k + m)];
                double cr = (p1[0] - p0[0]) * (pm[1] - p0[1]) - (p1[1] - p0[1]) * (pm[0] - p0[0]);
                if (cr != 0.0)
                    col = 0;
            }
            runs += col;
        }
        CHECK(runs == n / 50, "collinear: %zu runs of 10, expected %zu", runs, n / 50);
        check_hash("uniform points with 20% collinear runs", hash_doubles(a, 3 * n),
                   UINT64_C(0x0380b879974a3bfc));
        for (k = 0; k < n; k++)
            if (!(a[3 * k] >= -20 && a[3 * k] <= 30 && a[3 * k + 1] >= 0 && a[3 * k + 1] <= 1))
                break;
        CHECK(k == n, "collinear: all points inside the box");
        CHECK(distinct_xy(a, n) == n, "collinear: runs add no duplicates");
        /* far from the origin the runs are still exact */
        pp.xmin = 1e9;
        pp.xmax = 1e9 + 1000;
        pp.ymin = -1e9 - 250;
        pp.ymax = -1e9;
        CHECK(vt_datagen_points(&f, &pp, n, a) == VT_OK, "collinear far from 0");
        for (k = 0, runs = 0; k + 10 <= n; k += 10) {
            const double *p0 = &a[3 * k], *p1 = &a[3 * (k + 1)], *p9 = &a[3 * (k + 9)];
            runs += (p1[0] - p0[0]) * (p9[1] - p0[1]) == (p1[1] - p0[1]) * (p9[0] - p0[0]) &&
                    (p1[0] != p0[0] || p1[1] != p0[1]);
        }
        CHECK(runs >= 60, "collinear far from 0: %zu runs", runs);
        CHECK(distinct_xy(a, n) == n, "collinear far from 0: no duplicates");
    }

    /* parameter API */
    {
        struct vt_datagen_param_info pi;
        enum vt_datagen_sampling kind;
        vt_datagen_points_default(VT_DATAGEN_SAMPLING_CLUSTERED, &pp);
        CHECK(vt_datagen_points_set(&pp, "clusters", 3.5) == VT_E_INVALID, "clusters integer");
        CHECK(vt_datagen_points_set(&pp, "clusters", 3) == VT_OK && pp.params[0] == 3,
              "set clusters");
        CHECK(vt_datagen_points_set(&pp, "run_length", 2) == VT_E_INVALID, "run_length >= 3");
        CHECK(vt_datagen_points_set(&pp, "heading", 1) == VT_E_NOT_FOUND, "not a clustered param");
        CHECK(vt_datagen_sampling_param_lookup(VT_DATAGEN_SAMPLING_CLUSTERED, "duplicates", &pi) ==
                      VT_OK &&
                  pi.max == 0.9,
              "lookup duplicates");
        CHECK(vt_datagen_sampling_from_name("lidar", &kind) == VT_OK &&
                  kind == VT_DATAGEN_SAMPLING_SCANLINES,
              "sampling alias lidar");
        pp.xmax = pp.xmin;
        CHECK(vt_datagen_points(&f, &pp, 10, a) == VT_E_INVALID, "empty box rejected");
        vt_datagen_points_default(VT_DATAGEN_SAMPLING_UNIFORM, &pp);
        CHECK(vt_datagen_points(&f, &pp, 0, NULL) == VT_OK, "zero points");
    }
    free(a);
    free(b);
}

/* ---- determinism of every generator ---- */

static void test_field_hashes(void)
{
    static const uint64_t want[VT_DATAGEN_KIND_COUNT] = {
        UINT64_C(0x3125772fee3e9e68), /* plane */
        UINT64_C(0xe10421c50ef94155), /* step */
        UINT64_C(0x1d279ffe675da64b), /* franke */
        UINT64_C(0x5034025a7041b58e), /* fbm */
        UINT64_C(0xee9d350391dd863e), /* ridged */
        UINT64_C(0x004f2308db448157), /* diamond-square */
        UINT64_C(0xe14fb1198b11b4ab), /* caldera */
    };
    const uint32_t w = 97, h = 71;
    float *g = malloc((size_t)w * h * sizeof *g), *g2 = malloc((size_t)w * h * sizeof *g2);
    unsigned k;
    if (g == NULL || g2 == NULL) {
        CHECK(0, "hashes: out of memory");
        return;
    }
    for (k = 0; k < VT_DATAGEN_KIND_COUNT; k++) {
        struct vt_datagen_field f;
        char what[64];
        vt_datagen_field_default((enum vt_datagen_kind)k, &f);
        f.seed = 12345 + k;
        if (k == VT_DATAGEN_STEP)
            f.params[0] = 30.0;
        CHECK(vt_datagen_grid(&f, w, h, g) == VT_OK && vt_datagen_grid(&f, w, h, g2) == VT_OK,
              "grid of %s", vt_datagen_kind_name(f.kind));
        CHECK(memcmp(g, g2, (size_t)w * h * sizeof *g) == 0, "%s: identical twice",
              vt_datagen_kind_name(f.kind));
        snprintf(what, sizeof what, "%s 97x71 seed %u", vt_datagen_kind_name(f.kind), 12345 + k);
        check_hash(what, hash_floats(g, (size_t)w * h), want[k]);
    }
    free(g);
    free(g2);
}

int main(void)
{
    const char *env = getenv("VT_DATAGEN_PRINT_HASHES");
    print_hashes = env != NULL && env[0] == '1';
    test_math();
    test_field_api();
    test_franke();
    test_plane();
    test_step();
    test_diamond_square();
    test_caldera();
    test_holes();
    test_points();
    test_field_hashes();
    printf("test_datagen: %d checks, %d failures\n", checks, failures);
    return failures ? 1 : 0;
}
