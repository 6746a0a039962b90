/*
 * datagen_caldera.c - an analytic caldera with a crater lake and a cinder
 * cone: a synthetic Crater Lake (Oregon) at any size.
 *
 * The model is radial about the centre of the square, in coordinates where
 * the shorter side of the mapped area has length 1 (see the aspect
 * parameter).  With rho = r / R(theta), R the rim radius:
 *
 *       z
 *       |        rim crest H(theta)
 *       |           /\
 *       |          /  \__            outer flank
 *       |  cone   /      ``--..__    H_b + (H - H_b) exp(-2 (rho - 1))
 *       |   /\   /               ``--..___
 *  lake |~~/  \~/ <- inner wall: floor + (H - floor) t^2,
 *       | /    \|    t = (rho - 0.72) / 0.28
 *       +-------+------------------------------> rho
 *       0       1
 *
 * inside the rim every height below lake_level becomes exactly lake_level, so
 * the lake is perfectly flat, as in a real DEM.  The floor lies
 * 0.9 (rim_height - lake_level) below the lake, deep enough for the wall to
 * meet the water at rho ~ 0.93.  The cone (Wizard Island) sits at
 * (-0.42, +0.12) R from the centre: a truncated cone from cone_height at
 * 0.2 cone_radius down to lake_level at cone_radius (continuing below the
 * water), with a parabolic summit crater 0.1 (cone_height - lake_level) deep.
 *
 * Angular variation needs no trigonometry: with (c, s) the unit direction
 * from the centre, cos 2t = c^2 - s^2, sin 2t = 2cs, cos 3t = c(4c^2 - 3),
 * sin 3t = s(3 - 4s^2).  The seed picks the harmonic amplitudes of the rim
 * radius (+-2% each) and of the crest height (+-8% of the rim's height above
 * the lake each), and seeds fBm roughness (5 octaves, 8 cycles per unit)
 * added everywhere before the lake is levelled, plus, on the outer flank,
 * radial ridges and gullies of twice that amplitude (3-octave fBm on a
 * circle, so it varies with direction only, fading in over rho 1..1.25).
 */
#include <math.h>

#include "datagen_internal.h"
#include "datagen_math.h"

double vt__dg_caldera(const struct vt_datagen_field *f, double u, double v)
{
    const double *p = f->params;
    double rim_r = p[0], rim_h = p[1], lake = p[2], base = p[3];
    double cone_h = p[4], cone_r = p[5], rough = p[6], aspect = p[7];
    double x = u - 0.5, y = v - 0.5;
    double ka[4], kh[4];
    double r, c, s, c2, s2, c3, s3, rad, crest, rho, floor_h, z, t;
    uint64_t noise_seed, gully_seed;
    struct vt__dg_rng rng;
    int k;

    if (aspect >= 1.0)
        x *= aspect;
    else
        y /= aspect;

    vt__dg_rng_init(&rng, f->seed, VT__DG_TAG_CALDERA);
    for (k = 0; k < 4; k++)
        ka[k] = (2.0 * vt__dg_rng_unit(&rng) - 1.0) * 0.02;
    for (k = 0; k < 4; k++)
        kh[k] = (2.0 * vt__dg_rng_unit(&rng) - 1.0) * 0.08;
    noise_seed = vt__dg_rng_next(&rng);
    gully_seed = vt__dg_rng_next(&rng);

    r = sqrt(x * x + y * y);
    if (r > 0.0) {
        c = x / r;
        s = y / r;
    } else {
        c = 1.0;
        s = 0.0;
    }
    c2 = c * c - s * s;
    s2 = 2.0 * c * s;
    c3 = c * (4.0 * c * c - 3.0);
    s3 = s * (3.0 - 4.0 * s * s);
    rad = rim_r * (1.0 + ka[0] * c2 + ka[1] * s2 + ka[2] * c3 + ka[3] * s3);
    crest = rim_h + (rim_h - lake) * (kh[0] * c2 + kh[1] * s2 + kh[2] * c3 + kh[3] * s3);
    rho = r / rad;
    floor_h = lake - 0.9 * (rim_h - lake);

    if (rho >= 1.0) {
        double g = rho - 1.0, fade = g * 4.0 < 1.0 ? g * 4.0 : 1.0;
        z = base + (crest - base) * vt__dg_exp(-2.0 * g);
        /* Radial ridges and gullies: noise sampled along a circle of radius 3
         * varies with direction only; the 0.8 rho shear curves them. */
        if (rough > 0.0)
            z += 2.0 * rough * fade *
                 vt__dg_fbm(gully_seed, 3.0 * c + 0.8 * rho, 3.0 * s - 0.8 * rho, 3, 2.0, 0.5);
    } else {
        t = (rho - 0.72) / 0.28;
        z = t <= 0.0 ? floor_h : floor_h + (crest - floor_h) * t * t;
        if (cone_r > 0.0) {
            double dx = x + 0.42 * rim_r, dy = y - 0.12 * rim_r;
            double d = sqrt(dx * dx + dy * dy), top = 0.2 * cone_r, zc;
            if (d >= top)
                zc = cone_h - (cone_h - lake) * (d - top) / (cone_r - top);
            else
                zc = cone_h - 0.1 * (cone_h - lake) * (1.0 - (d / top) * (d / top));
            if (zc > z)
                z = zc;
        }
    }
    if (rough > 0.0)
        z += rough * vt__dg_fbm(noise_seed, 8.0 * x + 17.0, 8.0 * y + 29.0, 5, 2.0, 0.5);
    if (rho < 1.0 && z < lake)
        z = lake;
    return z;
}
