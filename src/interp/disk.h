/*
 * disk.h - circumdisks of lattice triangles, row by row (internal).
 *
 * The grid paths of the change sets (samples.c) and of the local-term evaluator
 * (nn_raster.c) both need "which samples of this row lie strictly inside this
 * circumcircle": a contiguous range of columns, found here in double precision with
 * a margin a million times the rounding, the columns inside the margin decided by
 * the exact integer incircle test - so the range is exact.
 */
#ifndef VT_INTERP_DISK_H
#define VT_INTERP_DISK_H

#include <stdint.h>

#include "delaunay/predicates.h"

struct vt__disk {
    struct vt__pt v[3]; /* the triangle, CCW */
    struct vt__pt a;    /* its smallest vertex (vt__pt_less) */
    double ox, oy;      /* centre relative to a, from exact numerators rounded once */
    double cx, cy;      /* centre */
    double r2, rad;     /* squared radius, radius */
};

/* The circumdisk of CCW lattice triangle (p0, p1, p2). */
void vt__disk_init(struct vt__disk *d, struct vt__pt p0, struct vt__pt p1, struct vt__pt p2);

/* Rows r (lattice y = r sy) the disk can touch: a superset, *lo > *hi never. */
void vt__disk_rows(const struct vt__disk *d, uint32_t sy, int64_t *lo, int64_t *hi);

/* The columns c in [cmin, cmax] whose lattice point (c sx, y) lies strictly inside
 * the circumcircle: exactly lo..hi, lo > hi when none. */
void vt__disk_cols(const struct vt__disk *d, int64_t y, uint32_t sx, int64_t cmin, int64_t cmax,
                   int64_t *lo, int64_t *hi);

#endif
