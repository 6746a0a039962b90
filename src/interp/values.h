/*
 * values.h - where the evaluators read site values from (internal).
 *
 * Either an array of one double per site, or - a grid's sites being its samples - the
 * grid itself: site v's value is that of the sample it lies on, rounded to a multiple
 * of the quantisation step when there is one (round half to even, as the decoder
 * does).  The grid form keeps no per-site copy (8 bytes per site less); both give the
 * same bits for the same heights.  The evaluators read values per triangle or per
 * natural neighbour, not per sample.
 */
#ifndef VT_INTERP_VALUES_H
#define VT_INTERP_VALUES_H

#include <math.h>
#include <stdint.h>

#include "delaunay/dt_internal.h"
#include "voroterra/sibson.h"

struct vt__values {
    const double *d;       /* [sites], or NULL: the grid below */
    const float *fg;       /* [w*h] the grid's heights */
    const vt_delaunay *dt; /* where its sites lie */
    uint32_t w, sx, sy;    /* sample (c, r) at lattice point (c*sx, r*sy) */
    double quant;          /* > 0: heights rounded to multiples of this */
};

/* The sample of a w-column grid (sample (c, r) at lattice point (c*sx, r*sy)) that
 * site v of dt lies on. */
static inline uint32_t vt__grid_sample(const vt_delaunay *dt, uint32_t v, uint32_t w, uint32_t sx,
                                       uint32_t sy)
{
    struct vt__pt p = dt->pts[v];
    if (sx == 1 && sy == 1)
        return (uint32_t)p.y * w + (uint32_t)p.x;
    return (uint32_t)p.y / sy * w + (uint32_t)p.x / sx;
}

/* Height f as a site carries it: rounded to a multiple of step quant > 0 (round half
 * to even: nearbyint in the default rounding mode, which the decoder reproduces), or
 * as it is (quant 0).  The one definition: the encoder's site values and the value
 * source must agree bit for bit. */
static inline double vt__quantise(double quant, double f)
{
    return quant > 0 ? quant * nearbyint(f / quant) : f;
}

static inline double vt__value(const struct vt__values *vs, uint32_t v)
{
    if (vs->d)
        return vs->d[v];
    return vt__quantise(vs->quant,
                        (double)vs->fg[vt__grid_sample(vs->dt, v, vs->w, vs->sx, vs->sy)]);
}

/* vt_sibson_value (one value per site) over a value source: the same sum in the same
 * order, so the same bits as over an array of the same values.  (sibson.c) */
int vt__sibson_value_src(vt_sibson *s, const struct vt__values *vs, double x, double y,
                         double *out);

#endif
