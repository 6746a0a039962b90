/*
 * sibson3.c - 3-D natural-neighbour (Sibson 1981) coordinates by stolen volumes.
 *
 * For q strictly inside the hull:
 *   1. locate q (visibility walk from the previous query);
 *   2. the conflict region: the tetrahedra whose circumsphere strictly contains q
 *      (exact insphere with a double query), breadth first; it is connected and
 *      star-shaped from q, and its vertices are the natural neighbours N(q).  An
 *      infinite tetrahedron seen by q means q is on the hull boundary;
 *   3. q's cell: the box around the circumcentres of the tetrahedra (q, boundary
 *      triangle) - exactly the cell's vertices - clipped by the bisectors of q and every
 *      natural neighbour;
 *   4. the part stolen from neighbour i: q's cell clipped by the bisectors of i and every
 *      other natural neighbour (almost every point of q's cell has its old nearest site
 *      in N(q)); lambda_i is its volume over the sum of all parts.
 * Natural neighbours are taken in lattice order, which makes the result canonical.
 */
#include "delaunay3/dt3_internal.h"
#include "delaunay3/poly3.h"
#include "voroterra/sibson3.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct vt_sibson3 {
    struct vt_allocator al;
    const vt_delaunay3 *dt;
    uint32_t last; /* tetrahedron of the last query (a walk start; validated) */

    uint32_t *list; /* conflict region */
    size_t cap_list;
    uint64_t *set; /* visited tetrahedra: stamp << 32 | tet */
    size_t cap_set;
    uint32_t stamp;
    uint32_t *nn; /* natural neighbours */
    size_t cap_nn;
    double *wt;
    size_t cap_wt;
    struct vt3__poly cell, part;
};

int vt_sibson3_create(const vt_delaunay3 *dt, const struct vt_allocator *alloc, vt_sibson3 **out)
{
    struct vt_allocator al;
    vt_sibson3 *s;
    if (!dt || !out)
        return VT_E_INVALID;
    *out = NULL;
    vt__allocator_init(&al, alloc);
    s = vt__alloc(&al, sizeof *s);
    if (!s)
        return VT_E_NOMEM;
    memset(s, 0, sizeof *s);
    s->al = al;
    s->dt = dt;
    s->last = VT3__NONE;
    *out = s;
    return VT_OK;
}

void vt_sibson3_destroy(vt_sibson3 *s)
{
    struct vt_allocator al;
    if (!s)
        return;
    al = s->al;
    vt__free(&al, s->list);
    vt__free(&al, s->set);
    vt__free(&al, s->nn);
    vt__free(&al, s->wt);
    vt3__poly_free(&al, &s->cell);
    vt3__poly_free(&al, &s->part);
    vt__free(&al, s);
}

/* The region's bookkeeping: a stamped open-addressing map from tetrahedra to their
 * state, 1 = in the conflict region, 2 = tested and outside; 0 = not seen. */
static int state_get(const vt_sibson3 *s, uint32_t t)
{
    size_t mask = s->cap_set - 1, h;
    for (h = (size_t)(t * 0x9E3779B1u) & mask;; h = (h + 1) & mask) {
        uint64_t e = s->set[h];
        if ((uint32_t)(e >> 32) != s->stamp)
            return 0;
        if ((uint32_t)e >> 2 == t)
            return (int)(e & 3);
    }
}

static void state_put(vt_sibson3 *s, uint32_t t, int st)
{
    size_t mask = s->cap_set - 1, h;
    for (h = (size_t)(t * 0x9E3779B1u) & mask;; h = (h + 1) & mask) {
        uint64_t e = s->set[h];
        if ((uint32_t)(e >> 32) != s->stamp || (uint32_t)e >> 2 == t) {
            s->set[h] = (uint64_t)s->stamp << 32 | (uint64_t)t << 2 | (uint64_t)st;
            return;
        }
    }
}

/* Make room for `need` entries at load <= 1/2, keeping what is there. */
static int state_reserve(vt_sibson3 *s, size_t need)
{
    size_t cap, i;
    uint64_t *old = s->set, *p;
    size_t ocap = s->cap_set;
    uint32_t ost = s->stamp;
    if (2 * need <= s->cap_set)
        return VT_OK;
    cap = s->cap_set ? s->cap_set : 256;
    while (cap < 2 * need)
        cap *= 2;
    p = vt__alloc(&s->al, cap * sizeof *p);
    if (!p)
        return VT_E_NOMEM;
    memset(p, 0, cap * sizeof *p);
    s->set = p, s->cap_set = cap, s->stamp = 1;
    for (i = 0; i < ocap; i++)
        if ((uint32_t)(old[i] >> 32) == ost)
            state_put(s, (uint32_t)old[i] >> 2, (int)(old[i] & 3));
    vt__free(&s->al, old);
    return VT_OK;
}

static int cmp_site(const vt_delaunay3 *dt, uint32_t a, uint32_t b)
{
    if (vt3__pt_less(dt->pts[a], dt->pts[b]))
        return -1;
    return vt3__pt_less(dt->pts[b], dt->pts[a]);
}

/* Insertion sort of the natural neighbours into lattice order (they are few). */
static void sort_sites(const vt_delaunay3 *dt, uint32_t *v, size_t n)
{
    size_t i, j;
    for (i = 1; i < n; i++) {
        uint32_t x = v[i];
        for (j = i; j > 0 && cmp_site(dt, v[j - 1], x) > 0; j--)
            v[j] = v[j - 1];
        v[j] = x;
    }
}

/* Circumcentre of (a, b, c, q) relative to the frame origin (all in frame coordinates);
 * 0 if degenerate. */
static int circumcentre_d(const double *a, const double *b, const double *c, const double *q,
                          double out[3])
{
    double bx = b[0] - a[0], by = b[1] - a[1], bz = b[2] - a[2];
    double cx = c[0] - a[0], cy = c[1] - a[1], cz = c[2] - a[2];
    double dx = q[0] - a[0], dy = q[1] - a[1], dz = q[2] - a[2];
    double lb = bx * bx + by * by + bz * bz, lc = cx * cx + cy * cy + cz * cz,
           ld = dx * dx + dy * dy + dz * dz;
    double cdx = cy * dz - cz * dy, cdy = cz * dx - cx * dz, cdz = cx * dy - cy * dx;
    double dbx = dy * bz - dz * by, dby = dz * bx - dx * bz, dbz = dx * by - dy * bx;
    double bcx = by * cz - bz * cy, bcy = bz * cx - bx * cz, bcz = bx * cy - by * cx;
    double den = 2.0 * (bx * cdx + by * cdy + bz * cdz);
    if (den == 0 || !isfinite(den))
        return 0;
    out[0] = a[0] + (lb * cdx + lc * dbx + ld * bcx) / den;
    out[1] = a[1] + (lb * cdy + lc * dby + ld * bcy) / den;
    out[2] = a[2] + (lb * cdz + lc * dbz + ld * bcz) / den;
    return isfinite(out[0]) && isfinite(out[1]) && isfinite(out[2]);
}

/* The bisector of frame points p (kept side) and s: |x - p| <= |x - s|, i.e.
 * 2 (s - p) . x <= |s|^2 - |p|^2, scaled by 1/2. */
static void bisector(const double *p, const double *s, double n[3], double *k)
{
    n[0] = s[0] - p[0], n[1] = s[1] - p[1], n[2] = s[2] - p[2];
    *k = 0.5 *
         ((s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) - (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]));
}

/* The coordinates of the normalised query q into s->nn[0..*n) and s->wt[0..*n). */
static int compute(vt_sibson3 *s, struct vt3__q q, size_t *n)
{
    const vt_delaunay3 *dt = s->dt;
    const struct vt_allocator *al = &s->al;
    uint32_t t, start;
    size_t nl = 0, nb = 0, nn = 0, i, j, seen = 1;
    double org[3], qf[3], lo[3], hi[3], total = 0;
    int r, k;

    *n = 0;
    if (!dt->is3d)
        return VT_E_DEGENERATE;
    start = s->last;
    if (start >= dt->ntet || dt->tet[start].v[0] == VT3__FREE)
        start = VT3__NONE;
    t = vt3__locate_q(dt, q, start);
    if (t == VT3__NONE)
        return VT_E_CHECK;
    s->last = t;
    if (vt3__is_inf(dt, t))
        return VT_E_OUTSIDE;
    if ((r = vt__grow(al, (void **)&s->nn, &s->cap_nn, 64, sizeof *s->nn)) != VT_OK ||
        (r = vt__grow(al, (void **)&s->wt, &s->cap_wt, 64, sizeof *s->wt)) != VT_OK)
        return r;
    for (k = 0; k < 4; k++) {
        struct vt3__pt p = dt->pts[dt->tet[t].v[k]];
        if (p.x == q.x && p.y == q.y && p.z == q.z) {
            s->nn[0] = dt->tet[t].v[k], s->wt[0] = 1.0;
            *n = 1;
            return VT_OK;
        }
    }

    /* The conflict region, breadth first; its boundary faces go to the end of `list`
     * as 4 * tet + face, growing downwards. */
    if ((r = state_reserve(s, 64)) != VT_OK ||
        (r = vt__grow(al, (void **)&s->list, &s->cap_list, 256, sizeof *s->list)) != VT_OK)
        return r;
    if (++s->stamp == 0) {
        memset(s->set, 0, s->cap_set * sizeof *s->set);
        s->stamp = 1;
    }
    state_put(s, t, 1);
    s->list[nl++] = t;
    for (i = 0; i < nl; i++) {
        uint32_t ti = s->list[i];
        for (k = 0; k < 4; k++) {
            uint32_t u = dt->tet[ti].n[k] >> 2;
            const uint32_t *v = dt->tet[u].v;
            int st = state_get(s, u);
            if (st == 0) {
                if (v[3] == VT3__INF) {
                    /* q strictly inside the hull is strictly inside every hull plane */
                    if (vt3__orient3d_q(dt->pts[v[0]], dt->pts[v[1]], dt->pts[v[2]], q) >= 0)
                        return VT_E_OUTSIDE;
                    st = 2;
                } else {
                    st = vt3__insphere_q(dt->pts[v[0]], dt->pts[v[1]], dt->pts[v[2]], dt->pts[v[3]],
                                         q) > 0
                             ? 1
                             : 2;
                }
                if ((r = state_reserve(s, ++seen)) != VT_OK)
                    return r;
                state_put(s, u, st);
                if (st == 1) {
                    if (nl + nb + 1 >= s->cap_list) {
                        size_t oc = s->cap_list;
                        if ((r = vt__grow(al, (void **)&s->list, &s->cap_list, nl + nb + 2,
                                          sizeof *s->list)) != VT_OK)
                            return r;
                        memmove(s->list + s->cap_list - nb, s->list + oc - nb,
                                nb * sizeof *s->list);
                    }
                    s->list[nl++] = u;
                    continue;
                }
            }
            if (st == 2) {
                if (nl + nb + 1 >= s->cap_list) {
                    size_t oc = s->cap_list;
                    if ((r = vt__grow(al, (void **)&s->list, &s->cap_list, nl + nb + 2,
                                      sizeof *s->list)) != VT_OK)
                        return r;
                    memmove(s->list + s->cap_list - nb, s->list + oc - nb, nb * sizeof *s->list);
                }
                s->list[s->cap_list - 1 - nb++] = 4 * ti + (uint32_t)k;
            }
        }
    }
    /* Natural neighbours: the region's vertices, in lattice order. */
    if ((r = vt__grow(al, (void **)&s->nn, &s->cap_nn, 4 * nl, sizeof *s->nn)) != VT_OK)
        return r;
    for (i = 0; i < nl; i++)
        for (k = 0; k < 4; k++)
            s->nn[nn++] = dt->tet[s->list[i]].v[k];
    sort_sites(dt, s->nn, nn);
    for (i = 0, j = 0; i < nn; i++)
        if (j == 0 || s->nn[i] != s->nn[j - 1])
            s->nn[j++] = s->nn[i];
    nn = j;
    if ((r = vt__grow(al, (void **)&s->wt, &s->cap_wt, nn, sizeof *s->wt)) != VT_OK)
        return r;

    /* Frame: the lattice point nearest q, so that site coordinates are exact and so is
     * q - round(q). */
    org[0] = nearbyint(q.x), org[1] = nearbyint(q.y), org[2] = nearbyint(q.z);
    qf[0] = q.x - org[0], qf[1] = q.y - org[1], qf[2] = q.z - org[2];
    /* Box around the circumcentres of (boundary triangle, q): the vertices of q's cell.
     * No boundary triangle is coplanar with q (its far tetrahedron would share the
     * circle in that plane, hence contain q too). */
    for (k = 0; k < 3; k++)
        lo[k] = INFINITY, hi[k] = -INFINITY;
    for (i = 0; i < nb; i++) {
        uint32_t e = s->list[s->cap_list - 1 - i];
        const struct vt3__tet *T = &dt->tet[e >> 2];
        double P[3][3], c[3];
        int j2, m = 0, a;
        for (j2 = 0; j2 < 4; j2++) {
            struct vt3__pt p;
            if (j2 == (int)(e & 3))
                continue;
            p = dt->pts[T->v[j2]];
            P[m][0] = p.x - org[0], P[m][1] = p.y - org[1], P[m][2] = p.z - org[2];
            m++;
        }
        if (!circumcentre_d(P[0], P[1], P[2], qf, c))
            return VT_E_CHECK;
        for (a = 0; a < 3; a++) {
            lo[a] = c[a] < lo[a] ? c[a] : lo[a];
            hi[a] = c[a] > hi[a] ? c[a] : hi[a];
        }
    }
    {
        double span = 0;
        for (k = 0; k < 3; k++)
            span = hi[k] - lo[k] > span ? hi[k] - lo[k] : span;
        for (k = 0; k < 3; k++)
            lo[k] -= 1e-6 * span + 1e-9, hi[k] += 1e-6 * span + 1e-9;
    }
    if ((r = vt3__poly_box(al, &s->cell, lo, hi, VT_NO_SITE3)) != VT_OK)
        return r;
    for (i = 0; i < nn; i++) {
        struct vt3__pt p = dt->pts[s->nn[i]];
        double sp[3] = { p.x - org[0], p.y - org[1], p.z - org[2] }, nv[3], kk;
        bisector(qf, sp, nv, &kk);
        if ((r = vt3__poly_clip(al, &s->cell, nv, kk, s->nn[i])) != VT_OK)
            return r;
    }
    for (i = 0; i < nn; i++) {
        struct vt3__pt pi = dt->pts[s->nn[i]];
        double si[3] = { pi.x - org[0], pi.y - org[1], pi.z - org[2] }, v;
        if ((r = vt3__poly_copy(al, &s->part, &s->cell)) != VT_OK)
            return r;
        for (j = 0; j < nn && s->part.nf; j++) {
            struct vt3__pt pj;
            double sj[3], nv[3], kk;
            if (j == i)
                continue;
            pj = dt->pts[s->nn[j]];
            sj[0] = pj.x - org[0], sj[1] = pj.y - org[1], sj[2] = pj.z - org[2];
            bisector(si, sj, nv, &kk);
            if ((r = vt3__poly_clip(al, &s->part, nv, kk, s->nn[j])) != VT_OK)
                return r;
        }
        v = s->part.nf ? vt3__poly_volume(&s->part) : 0.0;
        s->wt[i] = v > 0 ? v : 0.0;
        total += s->wt[i];
    }
    if (!(total > 0))
        return VT_E_CHECK;
    for (i = 0; i < nn; i++)
        s->wt[i] /= total;
    *n = nn;
    return VT_OK;
}

int vt_sibson3_coords(vt_sibson3 *s, double x, double y, double z, uint32_t *ids, double *w,
                      size_t cap, size_t *n)
{
    struct vt3__q q;
    size_t m = 0;
    int r;
    if (!s || !n || (cap && (!ids || !w)))
        return VT_E_INVALID;
    *n = 0;
    q.x = x, q.y = y, q.z = z;
    if ((r = vt3__query_check(&q)) != VT_OK)
        return r;
    if ((r = compute(s, q, &m)) != VT_OK)
        return r;
    *n = m;
    if (cap < m)
        return VT_E_DST_TOO_SMALL;
    memcpy(ids, s->nn, m * sizeof *ids);
    memcpy(w, s->wt, m * sizeof *w);
    return VT_OK;
}

int vt_sibson3_value(vt_sibson3 *s, const double *values, size_t t, double x, double y, double z,
                     double *out)
{
    struct vt3__q q;
    size_t m = 0, i, k;
    int r;
    if (!s || !values || !out || t == 0)
        return VT_E_INVALID;
    q.x = x, q.y = y, q.z = z;
    if ((r = vt3__query_check(&q)) != VT_OK)
        return r;
    if ((r = compute(s, q, &m)) != VT_OK)
        return r;
    for (k = 0; k < t; k++) {
        double acc = 0;
        for (i = 0; i < m; i++)
            acc += s->wt[i] * values[t * s->nn[i] + k];
        out[k] = acc;
    }
    return VT_OK;
}
