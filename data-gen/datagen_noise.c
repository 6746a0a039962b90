/*
 * datagen_noise.c - gradient noise, fBm and the ridged multifractal.
 *
 * Gradient noise after Perlin, "Improving noise" (SIGGRAPH 2002): a gradient
 * per integer lattice point, the quintic fade 6t^5 - 15t^4 + 10t^3, bilinear
 * blending of the four corner ramps.  Perlin's permutation table is replaced
 * by a hash of (seed, i, j), which gives an unbounded, seedable lattice, and
 * the gradients are the eight integer vectors (+-1, +-2), (+-2, +-1): their
 * dot products with the cell offsets are exact, and they are evenly spread
 * in angle to within 10 degrees.
 *
 * fBm and the ridged multifractal follow Musgrave's formulations in Ebert,
 * Musgrave, Peachey, Perlin & Worley, "Texturing and Modeling: A Procedural
 * Approach", 3rd ed. (2003), ch. 16.  Each octave is rotated by
 * atan(3/4) (cos 0.8, sin 0.6: exact decimal, a rotation up to rounding) so
 * that the lattices of successive octaves do not line up, and gets its own
 * seed.
 */
#include <math.h>

#include "datagen_internal.h"
#include "datagen_math.h"

static const double GX[8] = { 1, 2, 2, 1, -1, -2, -2, -1 };
static const double GY[8] = { 2, 1, -1, -2, -2, -1, 1, 2 };

/* The largest value of the noise with gradients of length sqrt(5) is
 * sqrt(5)*sqrt(2)/2; this maps it to 1. */
static const double NOISE_SCALE = 0.63245553203367588; /* sqrt(2/5) */

static double fade(double t)
{
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
}

static double corner(uint64_t seed, int64_t i, int64_t j, double dx, double dy)
{
    unsigned k = (unsigned)(vt__dg_hash2(seed, i, j) >> 61);
    return GX[k] * dx + GY[k] * dy;
}

double vt__dg_noise2(uint64_t seed, double x, double y)
{
    double fx = floor(x), fy = floor(y);
    int64_t i = (int64_t)fx, j = (int64_t)fy;
    double tx = x - fx, ty = y - fy; /* exact */
    double n00 = corner(seed, i, j, tx, ty);
    double n10 = corner(seed, i + 1, j, tx - 1.0, ty);
    double n01 = corner(seed, i, j + 1, tx, ty - 1.0);
    double n11 = corner(seed, i + 1, j + 1, tx - 1.0, ty - 1.0);
    double sx = fade(tx), sy = fade(ty);
    double a = n00 + sx * (n10 - n00);
    double b = n01 + sx * (n11 - n01);
    return (a + sy * (b - a)) * NOISE_SCALE;
}

/* Next octave's coordinates: rotate by atan(3/4), scale by lacunarity. */
static void next_octave(double *x, double *y, double lacunarity)
{
    double nx = 0.8 * *x - 0.6 * *y;
    double ny = 0.6 * *x + 0.8 * *y;
    *x = nx * lacunarity;
    *y = ny * lacunarity;
}

double vt__dg_fbm(uint64_t seed, double x, double y, int octaves, double lacunarity, double gain)
{
    double sum = 0.0, norm = 0.0, amp = 1.0;
    int i;
    for (i = 0; i < octaves; i++) {
        uint64_t s = vt__dg_mix64(seed + (uint64_t)i);
        sum += amp * vt__dg_noise2(s, x, y);
        norm += amp;
        amp *= gain;
        next_octave(&x, &y, lacunarity);
    }
    return sum / norm;
}

double vt__dg_ridged(uint64_t seed, double x, double y, int octaves, double lacunarity, double h,
                     double offset, double gain)
{
    /* Musgrave's RidgedMultifractal(): signal = (offset - |noise|)^2, each
     * octave weighted by lacunarity^(-h i) and damped by the previous signal
     * times gain, clamped to [0, 1], so ridges stay sharp and valleys smooth. */
    double wstep = vt__dg_pow(lacunarity, -h);
    double w = 1.0, norm = 1.0, signal, result, weight;
    int i;
    signal = offset - fabs(vt__dg_noise2(vt__dg_mix64(seed), x, y));
    signal *= signal;
    result = signal;
    for (i = 1; i < octaves; i++) {
        next_octave(&x, &y, lacunarity);
        w *= wstep;
        norm += w;
        weight = signal * gain;
        if (weight > 1.0)
            weight = 1.0;
        if (weight < 0.0)
            weight = 0.0;
        signal = offset - fabs(vt__dg_noise2(vt__dg_mix64(seed + (uint64_t)i), x, y));
        signal *= signal;
        signal *= weight;
        result += signal * w;
    }
    return result / norm;
}
