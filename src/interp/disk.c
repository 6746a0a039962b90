/* disk.c - circumdisks of lattice triangles, row by row (see disk.h). */
#include "interp/disk.h"

#include <math.h>
#include <stdlib.h>

void vt__disk_init(struct vt__disk *d, struct vt__pt p0, struct vt__pt p1, struct vt__pt p2)
{
    struct vt__pt b, e;
    int64_t bx, by, ex, ey;
    int m = 0, k;
    d->v[0] = p0, d->v[1] = p1, d->v[2] = p2;
    for (k = 1; k < 3; k++)
        if (vt__pt_less(d->v[k], d->v[m]))
            m = k;
    d->a = d->v[m], b = d->v[(m + 1) % 3], e = d->v[(m + 2) % 3];
    bx = (int64_t)b.x - d->a.x, by = (int64_t)b.y - d->a.y;
    ex = (int64_t)e.x - d->a.x, ey = (int64_t)e.y - d->a.y;
    if (llabs(bx) < (1 << 20) && llabs(by) < (1 << 20) && llabs(ex) < (1 << 20) &&
        llabs(ey) < (1 << 20)) {
        /* the exact numerators fit 64 bits (< 2^62), which convert much faster */
        int64_t sb = bx * bx + by * by, se = ex * ex + ey * ey;
        double den = (double)(2 * (bx * ey - by * ex));
        d->ox = (double)(ey * sb - by * se) / den;
        d->oy = (double)(bx * se - ex * sb) / den;
    } else {
        __int128 b2 = (__int128)bx * bx + (__int128)by * by;
        __int128 e2 = (__int128)ex * ex + (__int128)ey * ey;
        __int128 den = 2 * ((__int128)bx * ey - (__int128)by * ex);
        d->ox = (double)((__int128)ey * b2 - (__int128)by * e2) / (double)den;
        d->oy = (double)((__int128)bx * e2 - (__int128)ex * b2) / (double)den;
    }
    d->cx = d->a.x + d->ox, d->cy = d->a.y + d->oy;
    d->r2 = d->ox * d->ox + d->oy * d->oy;
    d->rad = sqrt(d->r2);
}

void vt__disk_rows(const struct vt__disk *d, uint32_t sy, int64_t *lo, int64_t *hi)
{
    *lo = (int64_t)floor((d->cy - d->rad) / sy) - 1;
    *hi = (int64_t)ceil((d->cy + d->rad) / sy) + 1;
}

void vt__disk_cols(const struct vt__disk *d, int64_t y, uint32_t sx, int64_t cmin, int64_t cmax,
                   int64_t *lo, int64_t *hi)
{
    /* w2 = half chord squared; del bounds its error (centre rounded once, squares
     * and differences a few ulps each) with a factor of about 10^6 to spare, dc the
     * centre's absolute error likewise */
    double dy = (double)y - d->cy, w2 = d->r2 - dy * dy;
    double del = 1e-9 * (d->r2 + dy * dy + (fabs(d->cy) + 1) * (fabs(dy) + 1));
    double dc = 1e-9 * (fabs(d->cx) + fabs(d->cy) + d->rad + 1);
    double hh, hl, fl, fr;
    int64_t c, l, h;
    struct vt__pt q;
    *lo = 1, *hi = 0;
    if (w2 + del < 0)
        return;
    hh = sqrt(w2 + del) + dc;                     /* beyond: surely outside */
    hl = w2 - del > 0 ? sqrt(w2 - del) - dc : -1; /* within: surely inside */
    if (sx == 1)                                  /* the common case: no divisions */
        fl = ceil(d->cx - hh), fr = floor(d->cx + hh);
    else
        fl = ceil((d->cx - hh) / sx), fr = floor((d->cx + hh) / sx);
    if (fl > (double)cmax || fr < (double)cmin)
        return;
    l = fl < (double)cmin ? cmin : (int64_t)fl;
    h = fr > (double)cmax ? cmax : (int64_t)fr;
    q.y = (int32_t)y;
    for (c = l; c <= h; c++) {
        if (fabs((double)(c * sx) - d->cx) < hl)
            break;
        q.x = (int32_t)(c * sx);
        if (vt__incircle_i(d->v[0], d->v[1], d->v[2], q) > 0)
            break;
    }
    if (c > h)
        return;
    l = c;
    for (c = h; c > l; c--) {
        if (fabs((double)(c * sx) - d->cx) < hl)
            break;
        q.x = (int32_t)(c * sx);
        if (vt__incircle_i(d->v[0], d->v[1], d->v[2], q) > 0)
            break;
    }
    *lo = l, *hi = c;
}
