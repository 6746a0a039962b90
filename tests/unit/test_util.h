/*
 * test_util.h - tiny test harness and point-set generators shared by the unit tests.
 * Header-only on purpose: each test program is one translation unit.
 */
#ifndef VT_TEST_UTIL_H
#define VT_TEST_UTIL_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int t_failures = 0;
static int t_checks = 0;

#define CHECK(cond, ...)                                                                           \
    do {                                                                                           \
        t_checks++;                                                                                \
        if (!(cond)) {                                                                             \
            t_failures++;                                                                          \
            fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond);               \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fputc('\n', stderr);                                                                   \
            if (t_failures > 20) {                                                                 \
                fprintf(stderr, "too many failures\n");                                            \
                exit(1);                                                                           \
            }                                                                                      \
        }                                                                                          \
    } while (0)

static inline int t_report(const char *name)
{
    printf("%s: %d checks, %d failures\n", name, t_checks, t_failures);
    return t_failures ? 1 : 0;
}

/* SplitMix64 (Steele, Lea, Flood 2014). */
static inline uint64_t t_rand(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static inline double t_unif(uint64_t *s)
{
    return (double)(t_rand(s) >> 11) * 0x1p-53;
}

static inline int32_t t_randint(uint64_t *s, int32_t n) /* [0, n) */
{
    return (int32_t)(t_rand(s) % (uint64_t)n);
}

static inline double t_gauss(uint64_t *s)
{
    double u = t_unif(s), v = t_unif(s);
    if (u < 1e-300)
        u = 1e-300;
    return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * v);
}

/* Point sets as xy[2n] int32 lattice coordinates; return the count written. */
static inline size_t gen_uniform(int32_t *xy, size_t n, int32_t extent, uint64_t seed)
{
    size_t i;
    for (i = 0; i < n; i++) {
        xy[2 * i] = t_randint(&seed, extent);
        xy[2 * i + 1] = t_randint(&seed, extent);
    }
    return n;
}

static inline size_t gen_clustered(int32_t *xy, size_t n, int32_t extent, uint64_t seed)
{
    size_t i, nc = 20;
    double cx[20], cy[20], sd[20];
    for (i = 0; i < nc; i++) {
        cx[i] = t_unif(&seed) * extent;
        cy[i] = t_unif(&seed) * extent;
        sd[i] = extent * (0.001 + 0.02 * t_unif(&seed));
    }
    for (i = 0; i < n; i++) {
        size_t c = (size_t)(t_rand(&seed) % nc);
        double x = cx[c] + sd[c] * t_gauss(&seed), y = cy[c] + sd[c] * t_gauss(&seed);
        if (x < 0)
            x = 0;
        if (y < 0)
            y = 0;
        if (x > extent - 1)
            x = extent - 1;
        if (y > extent - 1)
            y = extent - 1;
        xy[2 * i] = (int32_t)x;
        xy[2 * i + 1] = (int32_t)y;
    }
    return n;
}

static inline size_t gen_grid(int32_t *xy, int32_t w, int32_t h, int32_t step)
{
    size_t k = 0;
    int32_t r, c;
    for (r = 0; r < h; r++)
        for (c = 0; c < w; c++) {
            xy[2 * k] = c * step;
            xy[2 * k + 1] = r * step;
            k++;
        }
    return k;
}

/* All lattice points on the circle of radius R = 5*13*17*29 (324 points) around
 * (C, C): R^2 has 4 * 3^4 representations as a sum of two squares. */
static inline size_t gen_cocircular(int32_t *xy, size_t cap)
{
    const int64_t R = 5 * 13 * 17 * 29, C = 40000;
    size_t k = 0;
    int64_t x;
    for (x = -R; x <= R; x++) {
        int64_t yy = R * R - x * x, y = (int64_t)sqrt((double)yy);
        while (y * y > yy)
            y--;
        while ((y + 1) * (y + 1) <= yy)
            y++;
        if (y * y != yy)
            continue;
        if (k < cap) {
            xy[2 * k] = (int32_t)(C + x);
            xy[2 * k + 1] = (int32_t)(C + y);
        }
        k++;
        if (y != 0) {
            if (k < cap) {
                xy[2 * k] = (int32_t)(C + x);
                xy[2 * k + 1] = (int32_t)(C - y);
            }
            k++;
        }
    }
    return k;
}

/* Shuffle points (pairs) in place. */
static inline void shuffle_pts(int32_t *xy, size_t n, uint64_t seed)
{
    size_t i;
    for (i = n; i > 1; i--) {
        size_t j = (size_t)(t_rand(&seed) % i);
        int32_t tx = xy[2 * (i - 1)], ty = xy[2 * (i - 1) + 1];
        xy[2 * (i - 1)] = xy[2 * j], xy[2 * (i - 1) + 1] = xy[2 * j + 1];
        xy[2 * j] = tx, xy[2 * j + 1] = ty;
    }
}

/* Independent exact predicates for the references (not the library's code). */
static inline int ref_orient(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t cx, int64_t cy)
{
    __int128 d = (__int128)(bx - ax) * (cy - ay) - (__int128)(by - ay) * (cx - ax);
    return (d > 0) - (d < 0);
}

static inline int ref_incircle(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t cx,
                               int64_t cy, int64_t dx, int64_t dy)
{
    /* 3x3 determinant of the lifted differences, cofactor expansion along the lift
     * column, in 128 bits (valid for coordinates below 2^30). */
    int64_t adx = ax - dx, ady = ay - dy, bdx = bx - dx, bdy = by - dy, cdx = cx - dx,
            cdy = cy - dy;
    __int128 al = (__int128)adx * adx + (__int128)ady * ady;
    __int128 bl = (__int128)bdx * bdx + (__int128)bdy * bdy;
    __int128 cl = (__int128)cdx * cdx + (__int128)cdy * cdy;
    __int128 det = al * ((__int128)bdx * cdy - (__int128)cdx * bdy) -
                   bl * ((__int128)adx * cdy - (__int128)cdx * ady) +
                   cl * ((__int128)adx * bdy - (__int128)bdx * ady);
    return (det > 0) - (det < 0);
}

/* Keep the part of polygon p (n vertices, xy pairs) where a*x + b*y <= c
 * (Sutherland-Hodgman against one half-plane); returns the new vertex count. */
static inline size_t ref_clip(const double *p, size_t n, double a, double b, double c, double *out)
{
    size_t i, k = 0;
    for (i = 0; i < n; i++) {
        const double *u = p + 2 * i, *v = p + 2 * ((i + 1) % n);
        double fu = a * u[0] + b * u[1] - c, fv = a * v[0] + b * v[1] - c;
        if (fu <= 0)
            out[2 * k] = u[0], out[2 * k + 1] = u[1], k++;
        if ((fu < 0 && fv > 0) || (fu > 0 && fv < 0)) {
            double t = fu / (fu - fv);
            out[2 * k] = u[0] + t * (v[0] - u[0]);
            out[2 * k + 1] = u[1] + t * (v[1] - u[1]);
            k++;
        }
    }
    return k;
}

/* Signed area of a polygon (positive when CCW). */
static inline double ref_area(const double *p, size_t n)
{
    double a = 0;
    size_t i;
    for (i = 0; i < n; i++)
        a += p[2 * i] * p[2 * ((i + 1) % n) + 1] - p[2 * ((i + 1) % n)] * p[2 * i + 1];
    return 0.5 * a;
}

#endif
