/*
 * poly3.c - convex polyhedron clipping (see poly3.h).
 *
 * Clipping by n . x <= k: vertices with d = n . x - k <= 0 stay; every face cycle is
 * clipped like a polygon (Sutherland & Hodgman 1974), with one intersection vertex per
 * edge whose ends lie strictly on opposite sides, shared by the edge's two faces through
 * a small memo keyed by the edge and computed from its ends in a fixed order, so both
 * faces get the same point.  The new face is the convex polygon of the vertices on the
 * plane, ordered by angle around their centroid.
 */
#include "delaunay3/poly3.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "voroterra/delaunay3.h"

void vt3__poly_free(const struct vt_allocator *al, struct vt3__poly *p)
{
    vt__free(al, p->v);
    vt__free(al, p->fv);
    vt__free(al, p->fs);
    vt__free(al, p->tag);
    vt__free(al, p->pl);
    vt__free(al, p->v2);
    vt__free(al, p->fv2);
    vt__free(al, p->fs2);
    vt__free(al, p->tag2);
    vt__free(al, p->pl2);
    vt__free(al, p->d);
    vt__free(al, p->map);
    vt__free(al, p->ek);
    vt__free(al, p->ev);
    vt__free(al, p->cap_list);
    vt__free(al, p->ang);
    memset(p, 0, sizeof *p);
}

/* Grow the face arrays (fs has one more entry) to hold nf faces. */
static int grow_faces(const struct vt_allocator *al, uint32_t **fs, uint32_t **tag, double **pl,
                      size_t *cap, size_t nf)
{
    size_t c1 = *cap, c2 = *cap, c3 = *cap;
    int r;
    if (nf + 1 <= *cap)
        return VT_OK;
    if ((r = vt__grow(al, (void **)fs, &c1, nf + 1, sizeof **fs)) != VT_OK ||
        (r = vt__grow(al, (void **)tag, &c2, nf + 1, sizeof **tag)) != VT_OK ||
        (r = vt__grow(al, (void **)pl, &c3, 4 * (nf + 1), sizeof **pl)) != VT_OK)
        return r;
    c3 /= 4;
    *cap = c1 < c2 ? (c1 < c3 ? c1 : c3) : (c2 < c3 ? c2 : c3);
    return VT_OK;
}

int vt3__poly_box(const struct vt_allocator *al, struct vt3__poly *p, const double lo[3],
                  const double hi[3], uint32_t tag)
{
    /* vertex i has x = hi if bit 0, y = hi if bit 1, z = hi if bit 2; faces CCW from
     * outside: -x, +x, -y, +y, -z, +z */
    static const uint32_t F[6][4] = { { 0, 4, 6, 2 }, { 1, 3, 7, 5 }, { 0, 1, 5, 4 },
                                      { 2, 6, 7, 3 }, { 0, 2, 3, 1 }, { 4, 5, 7, 6 } };
    size_t i;
    int r;
    if ((r = vt__grow(al, (void **)&p->v, &p->cap_v, 24, sizeof *p->v)) != VT_OK ||
        (r = vt__grow(al, (void **)&p->fv, &p->cap_fv, 24, sizeof *p->fv)) != VT_OK ||
        (r = grow_faces(al, &p->fs, &p->tag, &p->pl, &p->cap_f, 6)) != VT_OK)
        return r;
    for (i = 0; i < 8; i++) {
        p->v[3 * i] = (i & 1) ? hi[0] : lo[0];
        p->v[3 * i + 1] = (i & 2) ? hi[1] : lo[1];
        p->v[3 * i + 2] = (i & 4) ? hi[2] : lo[2];
    }
    p->nv = 8;
    for (i = 0; i < 6; i++) {
        int ax = (int)(i / 2), k;
        memcpy(p->fv + 4 * i, F[i], sizeof F[i]);
        p->fs[i] = (uint32_t)(4 * i);
        p->tag[i] = tag;
        for (k = 0; k < 3; k++)
            p->pl[4 * i + k] = 0.0;
        p->pl[4 * i + ax] = (i & 1) ? 1.0 : -1.0;
        p->pl[4 * i + 3] = (i & 1) ? hi[ax] : -lo[ax];
    }
    p->fs[6] = 24;
    p->nfv = 24;
    p->nf = 6;
    return VT_OK;
}

int vt3__poly_copy(const struct vt_allocator *al, struct vt3__poly *dst,
                   const struct vt3__poly *src)
{
    int r;
    if ((r = vt__grow(al, (void **)&dst->v, &dst->cap_v, 3 * src->nv + 3, sizeof *dst->v)) ||
        (r = vt__grow(al, (void **)&dst->fv, &dst->cap_fv, src->nfv + 1, sizeof *dst->fv)) ||
        (r = grow_faces(al, &dst->fs, &dst->tag, &dst->pl, &dst->cap_f, src->nf)))
        return r;
    memcpy(dst->v, src->v, 3 * src->nv * sizeof *dst->v);
    memcpy(dst->fv, src->fv, src->nfv * sizeof *dst->fv);
    memcpy(dst->fs, src->fs, (src->nf + 1) * sizeof *dst->fs);
    memcpy(dst->tag, src->tag, src->nf * sizeof *dst->tag);
    memcpy(dst->pl, src->pl, 4 * src->nf * sizeof *dst->pl);
    dst->nv = src->nv, dst->nfv = src->nfv, dst->nf = src->nf;
    return VT_OK;
}

/* The intersection vertex on edge (a, b), created once. */
static uint32_t edge_vertex(struct vt3__poly *p, uint32_t a, uint32_t b, size_t *nv2)
{
    uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
    uint64_t key = (uint64_t)lo << 32 | hi;
    size_t mask = p->cap_e - 1, h = (size_t)((key * 0x9E3779B97F4A7C15ull) >> 32) & mask;
    for (;; h = (h + 1) & mask) {
        if (p->ek[h] == UINT64_MAX) {
            /* A coordinate on which u and w agree is copied; the others are
             * (d_w u - d_u w) / (d_w - d_u), one quotient of two sums, so whenever
             * those are exact (lattice cells: small halves and integers) a
             * representable intersection comes out exactly. */
            const double *u = p->v + 3 * lo, *w = p->v + 3 * hi;
            double du = p->d[lo], dw = p->d[hi], den = dw - du;
            double *o = p->v2 + 3 * *nv2;
            int c;
            for (c = 0; c < 3; c++)
                o[c] = u[c] == w[c] ? u[c] : (dw * u[c] - du * w[c]) / den;
            p->ek[h] = key;
            p->ev[h] = (uint32_t)*nv2;
            return (uint32_t)(*nv2)++;
        }
        if (p->ek[h] == key)
            return p->ev[h];
    }
}

struct angled {
    double a;
    uint32_t v;
};

static int cmp_angled(const void *x, const void *y)
{
    double a = ((const struct angled *)x)->a, b = ((const struct angled *)y)->a;
    return (a > b) - (a < b);
}

int vt3__poly_clip(const struct vt_allocator *al, struct vt3__poly *p, const double n[3], double k,
                   uint32_t tag)
{
    size_t i, f, nv2 = 0, nfv2 = 0, nf2 = 0, ncl = 0, emax;
    double dmax = -INFINITY, dmin = INFINITY;
    int r;

    if (p->nf == 0)
        return VT_OK;
    if (p->nv > p->cap_d) {
        size_t c1 = p->cap_d, c2 = p->cap_d;
        if ((r = vt__grow(al, (void **)&p->d, &c1, p->nv, sizeof *p->d)) ||
            (r = vt__grow(al, (void **)&p->map, &c2, p->nv, sizeof *p->map)))
            return r;
        p->cap_d = c1 < c2 ? c1 : c2;
    }
    /* A vertex within rounding of the plane is taken to lie on it: where more than
     * three planes meet (every lattice cell's corner, every cospherical vertex) the
     * computed vertex is off the later planes by a few ulps, and splitting it would
     * leave slivers and a tangle of tiny faces.  The tolerance is 2^-46 of the terms of
     * n . x - k at that vertex (not of the whole frame: a cell with a far spike - a
     * nearly flat tetrahedron's circumcentre - must not blur the small features near
     * the frame's origin); this is construction, not a predicate (the Delaunay topology
     * is exact).  It was 2^-40: a Sibson cell bounded by the nearly parallel bisectors
     * of a 2-unit cluster 70,000 units away lost linear precision by 0.15 at a scale of
     * 65,535 (tests/fuzz/corpus/fuzz_mesh3/linear-precision-thin-cell, found by the CI
     * fuzz run); at 2^-46 the error there is 4e-5, lattice cells keep their exact
     * combinatorics (the tests), and queries cost the same (vt-bench delaunay3 --case
     * sibson3: 2.359 vs 2.364 s, equal checksums). */
    for (i = 0; i < p->nv; i++) {
        const double *x = p->v + 3 * i;
        double t0 = n[0] * x[0], t1 = n[1] * x[1], t2 = n[2] * x[2];
        double d = (t0 + t1 + t2) - k;
        if (fabs(d) <= 0x1p-46 * (fabs(t0) + fabs(t1) + fabs(t2) + fabs(k)))
            d = 0;
        p->d[i] = d;
        dmax = d > dmax ? d : dmax;
        dmin = d < dmin ? d : dmin;
    }
    if (!(dmax > 0))
        return VT_OK; /* nothing to cut (at most touching) */
    if (!(dmin < 0)) {
        p->nf = p->nv = p->nfv = 0; /* nothing left with volume */
        return VT_OK;
    }
    /* Worst case: every vertex kept, one new vertex per edge, each face one longer, one
     * new face as long as the number of edges. */
    emax = p->nfv; /* twice the number of edges */
    if ((r = vt__grow(al, (void **)&p->v2, &p->cap_v2, 3 * (p->nv + emax), sizeof *p->v2)) ||
        (r = vt__grow(al, (void **)&p->fv2, &p->cap_fv2, 2 * p->nfv + emax + 8, sizeof *p->fv2)) ||
        (r = grow_faces(al, &p->fs2, &p->tag2, &p->pl2, &p->cap_f2, p->nf + 1)) ||
        (r = vt__grow(al, (void **)&p->cap_list, &p->cap_cl, p->nv + emax, sizeof *p->cap_list)))
        return r;
    {
        size_t ce = 64;
        while (ce < 2 * emax)
            ce *= 2;
        if (ce > p->cap_e) {
            uint64_t *ek = vt__alloc(al, ce * sizeof *ek);
            uint32_t *ev = vt__alloc(al, ce * sizeof *ev);
            if (!ek || !ev) {
                vt__free(al, ek);
                vt__free(al, ev);
                return VT_E_NOMEM;
            }
            vt__free(al, p->ek);
            vt__free(al, p->ev);
            p->ek = ek, p->ev = ev, p->cap_e = ce;
        }
        for (i = 0; i < p->cap_e; i++)
            p->ek[i] = UINT64_MAX;
    }
    for (i = 0; i < p->nv; i++) {
        if (p->d[i] <= 0) {
            memcpy(p->v2 + 3 * nv2, p->v + 3 * i, 3 * sizeof *p->v2);
            if (p->d[i] == 0)
                p->cap_list[ncl++] = (uint32_t)nv2;
            p->map[i] = (uint32_t)nv2++;
        } else {
            p->map[i] = UINT32_MAX;
        }
    }
    for (f = 0; f < p->nf; f++) {
        uint32_t a0 = p->fs[f], a1 = p->fs[f + 1], j;
        size_t start = nfv2, on = 0;
        for (j = a0; j < a1; j++) {
            uint32_t a = p->fv[j], b = p->fv[j + 1 < a1 ? j + 1 : a0];
            double da = p->d[a], db = p->d[b];
            if (da <= 0) {
                p->fv2[nfv2++] = p->map[a];
                on += da == 0;
            }
            if ((da < 0 && db > 0) || (da > 0 && db < 0)) {
                size_t before = nv2;
                uint32_t w = edge_vertex(p, a, b, &nv2);
                if (nv2 != before)
                    p->cap_list[ncl++] = w;
                p->fv2[nfv2++] = w;
                on++;
            }
        }
        if (nfv2 - start < 3 || on == nfv2 - start) {
            nfv2 = start; /* cut away, or lying in the plane (the cap replaces it) */
            continue;
        }
        p->fs2[nf2] = (uint32_t)start;
        p->tag2[nf2] = p->tag[f];
        memcpy(p->pl2 + 4 * nf2, p->pl + 4 * f, 4 * sizeof *p->pl2);
        nf2++;
    }
    /* The cap: the vertices on the plane, by angle around their centroid, CCW seen
     * from +n (outside). */
    if (ncl >= 3) {
        double c[3] = { 0, 0, 0 }, e1[3], e2[3], len,
               nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        struct angled *ang;
        size_t m = 0;
        if ((r = vt__grow(al, &p->ang, &p->cap_ang, ncl, sizeof(struct angled))))
            return r;
        ang = p->ang;
        for (i = 0; i < ncl; i++) {
            const double *x = p->v2 + 3 * p->cap_list[i];
            c[0] += x[0], c[1] += x[1], c[2] += x[2];
        }
        c[0] /= (double)ncl, c[1] /= (double)ncl, c[2] /= (double)ncl;
        /* e1: the axis least aligned with n, made orthogonal to it */
        {
            double ax = fabs(n[0]), ay = fabs(n[1]), az = fabs(n[2]);
            double t[3] = { 0, 0, 0 };
            t[(ax <= ay && ax <= az) ? 0 : (ay <= az ? 1 : 2)] = 1.0;
            e1[0] = t[1] * n[2] - t[2] * n[1];
            e1[1] = t[2] * n[0] - t[0] * n[2];
            e1[2] = t[0] * n[1] - t[1] * n[0];
            len = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
            e1[0] /= len, e1[1] /= len, e1[2] /= len;
            e2[0] = (n[1] * e1[2] - n[2] * e1[1]) / nn;
            e2[1] = (n[2] * e1[0] - n[0] * e1[2]) / nn;
            e2[2] = (n[0] * e1[1] - n[1] * e1[0]) / nn;
        }
        for (i = 0; i < ncl; i++) {
            const double *x = p->v2 + 3 * p->cap_list[i];
            double dx = x[0] - c[0], dy = x[1] - c[1], dz = x[2] - c[2];
            ang[m].a =
                atan2(dx * e2[0] + dy * e2[1] + dz * e2[2], dx * e1[0] + dy * e1[1] + dz * e1[2]);
            ang[m].v = p->cap_list[i];
            m++;
        }
        qsort(ang, m, sizeof *ang, cmp_angled);
        p->fs2[nf2] = (uint32_t)nfv2;
        for (i = 0; i < m; i++)
            p->fv2[nfv2++] = ang[i].v;
        p->tag2[nf2] = tag;
        p->pl2[4 * nf2] = n[0], p->pl2[4 * nf2 + 1] = n[1], p->pl2[4 * nf2 + 2] = n[2];
        p->pl2[4 * nf2 + 3] = k;
        nf2++;
    }
    p->fs2[nf2] = (uint32_t)nfv2;
    /* swap in */
    {
        double *td;
        uint32_t *tu;
        size_t tc;
        td = p->v, p->v = p->v2, p->v2 = td;
        tc = p->cap_v, p->cap_v = p->cap_v2, p->cap_v2 = tc;
        tu = p->fv, p->fv = p->fv2, p->fv2 = tu;
        tc = p->cap_fv, p->cap_fv = p->cap_fv2, p->cap_fv2 = tc;
        tu = p->fs, p->fs = p->fs2, p->fs2 = tu;
        tu = p->tag, p->tag = p->tag2, p->tag2 = tu;
        td = p->pl, p->pl = p->pl2, p->pl2 = td;
        tc = p->cap_f, p->cap_f = p->cap_f2, p->cap_f2 = tc;
    }
    p->nv = nv2, p->nfv = nfv2, p->nf = nf2;
    return VT_OK;
}

double vt3__poly_volume(const struct vt3__poly *p)
{
    double vol = 0;
    size_t f;
    for (f = 0; f < p->nf; f++) {
        uint32_t a0 = p->fs[f], a1 = p->fs[f + 1], j;
        const double *o = p->v + 3 * p->fv[a0];
        for (j = a0 + 1; j + 1 < a1; j++) {
            const double *b = p->v + 3 * p->fv[j], *c = p->v + 3 * p->fv[j + 1];
            vol += o[0] * (b[1] * c[2] - b[2] * c[1]) + o[1] * (b[2] * c[0] - b[0] * c[2]) +
                   o[2] * (b[0] * c[1] - b[1] * c[0]);
        }
    }
    return vol / 6.0;
}

int vt3__poly_bbox(const struct vt3__poly *p, double lo[3], double hi[3])
{
    size_t j;
    int k;
    if (p->nf == 0)
        return 0;
    for (k = 0; k < 3; k++)
        lo[k] = INFINITY, hi[k] = -INFINITY;
    for (j = 0; j < p->nfv; j++) {
        const double *x = p->v + 3 * p->fv[j];
        for (k = 0; k < 3; k++) {
            lo[k] = x[k] < lo[k] ? x[k] : lo[k];
            hi[k] = x[k] > hi[k] ? x[k] : hi[k];
        }
    }
    return 1;
}
