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

/* The sample grid site v lies on. */
static inline uint32_t vt__values_sample(const struct vt__values *vs, uint32_t v)
{
    struct vt__pt p = vs->dt->pts[v];
    if (vs->sx == 1 && vs->sy == 1)
        return (uint32_t)p.y * vs->w + (uint32_t)p.x;
    return (uint32_t)p.y / vs->sy * vs->w + (uint32_t)p.x / vs->sx;
}

/* The value of a height as a site carries it. */
static inline double vt__values_quantise(const struct vt__values *vs, double f)
{
    return vs->quant > 0 ? vs->quant * nearbyint(f / vs->quant) : f;
}

static inline double vt__value(const struct vt__values *vs, uint32_t v)
{
    if (vs->d)
        return vs->d[v];
    return vt__values_quantise(vs, (double)vs->fg[vt__values_sample(vs, v)]);
}

/* vt_sibson_value (one value per site) over a value source: the same sum in the same
 * order, so the same bits as over an array of the same values.  (sibson.c) */
int vt__sibson_value_src(vt_sibson *s, const struct vt__values *vs, double x, double y,
                         double *out);

#endif
