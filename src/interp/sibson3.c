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
 * For q on the hull boundary (found exactly: a hull plane through q), the limit of these
 * coordinates from inside, in closed form (on_hull below).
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
    double *pg; /* the neighbours' frame positions, 3 per neighbour */
    size_t cap_pg;
    uint8_t *adj; /* [nn * nn] neighbours i, j share a conflict simplex */
    size_t cap_adj;
    uint32_t *nn2; /* a saved result (compute: its own cell's, while the limit is tried) */
    double *wt2;
    size_t cap_nn2, cap_wt2;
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
    vt__free(&al, s->pg);
    vt__free(&al, s->adj);
    vt__free(&al, s->nn2);
    vt__free(&al, s->wt2);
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

/* Start a region search at `first`: scratch ready, a fresh stamp, list = { first }. */
static int region_start(vt_sibson3 *s, uint32_t first)
{
    int r;
    if ((r = state_reserve(s, 64)) != VT_OK ||
        (r = vt__grow(&s->al, (void **)&s->list, &s->cap_list, 256, sizeof *s->list)) != VT_OK)
        return r;
    if (++s->stamp == 0) {
        memset(s->set, 0, s->cap_set * sizeof *s->set);
        s->stamp = 1;
    }
    state_put(s, first, 1);
    s->list[0] = first;
    return VT_OK;
}

/* Room for one more entry in `list`: nl region members at the front, nb boundary
 * entries at the back (growing downwards, moved along when the list grows). */
static int list_room(vt_sibson3 *s, size_t nl, size_t nb)
{
    size_t oc = s->cap_list;
    int r;
    if (nl + nb + 1 < s->cap_list)
        return VT_OK;
    if ((r = vt__grow(&s->al, (void **)&s->list, &s->cap_list, nl + nb + 2, sizeof *s->list)) !=
        VT_OK)
        return r;
    memmove(s->list + s->cap_list - nb, s->list + oc - nb, nb * sizeof *s->list);
    return VT_OK;
}

/* The natural neighbours: the distinct first `per` vertices of the region's list[0..nl)
 * (per = 4: tetrahedra; 3: hull triangles), in lattice order, into s->nn; s->wt sized;
 * s->adj[i * nn + j] = 1 where neighbours i and j are vertices of one region simplex.
 *
 * Only those pairs can bound a stolen part: a face of i's old Voronoi cell (dual to the
 * edge i j) that reaches into q's new cell contains a point closer to q than to i and
 * j, hence - being convex, and bounded for q strictly inside the hull - one of its
 * vertices is: the circumcentre of a simplex on the edge i j whose circumsphere
 * contains q, i.e. a region simplex.  Clipping part i by the other bisectors would be
 * a no-op, so stolen_parts skips them (k * degree clips instead of k^2). */
static int gather_sites(vt_sibson3 *s, size_t nl, int per, size_t *nn)
{
    const vt_delaunay3 *dt = s->dt;
    size_t i, j, m = 0;
    int k, a, r;
    if ((r = vt__grow(&s->al, (void **)&s->nn, &s->cap_nn, (size_t)per * nl, sizeof *s->nn)) !=
        VT_OK)
        return r;
    for (i = 0; i < nl; i++)
        for (k = 0; k < per; k++)
            s->nn[m++] = dt->tet[s->list[i]].v[k];
    sort_sites(dt, s->nn, m);
    for (i = 0, j = 0; i < m; i++)
        if (j == 0 || s->nn[i] != s->nn[j - 1])
            s->nn[j++] = s->nn[i];
    *nn = m = j;
    if ((r = vt__grow(&s->al, (void **)&s->wt, &s->cap_wt, m, sizeof *s->wt)) != VT_OK ||
        (r = vt__grow(&s->al, (void **)&s->adj, &s->cap_adj, m * m, sizeof *s->adj)) != VT_OK)
        return r;
    memset(s->adj, 0, m * m);
    for (i = 0; i < nl; i++) {
        size_t x[4];
        for (k = 0; k < per; k++) { /* positions in nn: binary search in lattice order */
            uint32_t v = dt->tet[s->list[i]].v[k];
            size_t lo = 0, hi = m;
            while (lo < hi) {
                size_t mid = (lo + hi) / 2;
                if (cmp_site(dt, s->nn[mid], v) < 0)
                    lo = mid + 1;
                else
                    hi = mid;
            }
            x[k] = lo;
        }
        for (k = 0; k < per; k++)
            for (a = 0; a < per; a++)
                s->adj[x[k] * m + x[a]] = 1;
    }
    return VT_OK;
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

/* The parts of q's cell (in s->cell) stolen from each natural neighbour, at frame
 * positions pos[3 i ..]: the cell clipped by the bisectors of neighbour i and every
 * other one; lambda_i = its volume over the sum, into s->wt, *n = nn. */
static int stolen_parts(vt_sibson3 *s, const double *pos, size_t nn, size_t *n)
{
    double total = 0;
    size_t i, j;
    int r;
    for (i = 0; i < nn; i++) {
        const double *si = pos + 3 * i;
        double v;
        if ((r = vt3__poly_copy(&s->al, &s->part, &s->cell)) != VT_OK)
            return r;
        for (j = 0; j < nn && s->part.nf; j++) {
            double nv[3], kk;
            if (j == i || !s->adj[i * nn + j])
                continue;
            bisector(si, pos + 3 * j, nv, &kk);
            if ((r = vt3__poly_clip(&s->al, &s->part, nv, kk, s->nn[j])) != VT_OK)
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

/* ---- q on the hull boundary --------------------------------------------------------
 * The coordinates there are defined as their limit from inside (so the interpolant is
 * continuous up to the boundary), computed exactly in closed form rather than guessed:
 *   - on an edge of the hull polytope: the 1-D limit, linear interpolation between the
 *     edge's two sites around q (as in 2-D on a hull edge);
 *   - inside a planar face of the hull: supported on the face's natural neighbours of q
 *     (its 2-D Delaunay neighbours among the face's sites) with weights given by volumes
 *     of polyhedra in (plane, handicap) space - see step 6 of on_hull.  They are not the
 *     face's 2-D Sibson coordinates (those are only the handicap-0 slice); the unit test
 *     checks the limit against interior queries approaching the face.
 * The coplanar hull triangles form a 2-D Delaunay triangulation of the face's sites (a
 * facet's empty circumsphere cuts the plane in the triangle's circumcircle), so the 2-D
 * conflict region is found exactly on them: a hull triangle conflicts with q iff q (in
 * the plane) is strictly inside the circumsphere of the finite tetrahedron behind it.
 * Volumes are computed in double precision in an orthonormal frame of the plane chosen
 * from the natural neighbours in lattice order, so the result stays canonical. */

/* The finite tetrahedron behind hull triangle g (an infinite tetrahedron) and its vertex
 * off the triangle. */
static uint32_t behind(const vt_delaunay3 *dt, uint32_t g, uint32_t *apex)
{
    uint32_t nb = dt->tet[g].n[3];
    *apex = dt->tet[nb >> 2].v[nb & 3];
    return nb >> 2;
}

/* Side of q relative to the edge of hull triangle g opposite its vertex k, in the
 * triangle's plane (q in that plane): > 0 on the triangle's side, 0 on the edge's line.
 * The plane through the edge and the apex behind g cuts the facet plane in that line. */
static int edge_side(const vt_delaunay3 *dt, uint32_t g, int k, struct vt3__q q)
{
    const uint32_t *v = dt->tet[g].v;
    struct vt3__pt a = dt->pts[v[(k + 1) % 3]], b = dt->pts[v[(k + 2) % 3]];
    uint32_t d;
    int sq, sc;
    behind(dt, g, &d);
    sq = vt3__orient3d_q(a, b, dt->pts[d], q);
    sc = vt3__orient3d(a, b, dt->pts[d], dt->pts[v[k]]);
    return sq * sc;
}

/* The hull triangle across the edge of g opposite vertex k, and whether it lies in g's
 * plane (its vertex off the edge coplanar with g's triangle). */
static uint32_t across(const vt_delaunay3 *dt, uint32_t g, int k, int *coplanar)
{
    uint32_t e = dt->tet[g].n[k], h = e >> 2;
    const uint32_t *v = dt->tet[g].v;
    *coplanar = vt3__orient3d(dt->pts[v[0]], dt->pts[v[1]], dt->pts[v[2]],
                              dt->pts[dt->tet[h].v[e & 3]]) == 0;
    return h;
}

/* q strictly inside the hull but this close to a hull plane, relative to the hull
 * triangle's longest edge, may take the boundary limit instead of its own cell (compute,
 * below, says when and why); near an edge of the polytope, relative to the edge's
 * length, the edge's 1-D limit. */
#define NEAR_FACET 0x1p-20

/* The 1-D limit on edge k of hull triangle g (between its sites v[k+1], v[k+2]):
 * linear interpolation at q's projection on the edge, clamped to it. */
static int edge_limit(vt_sibson3 *s, uint32_t g, int k, struct vt3__q q, size_t *n)
{
    const vt_delaunay3 *dt = s->dt;
    uint32_t a = dt->tet[g].v[(k + 1) % 3], b = dt->tet[g].v[(k + 2) % 3];
    struct vt3__pt pa, pb;
    double org[3], qf[3], ab[3], aq[3], t;
    if (cmp_site(dt, b, a) < 0) {
        uint32_t x = a;
        a = b, b = x;
    }
    org[0] = nearbyint(q.x), org[1] = nearbyint(q.y), org[2] = nearbyint(q.z);
    qf[0] = q.x - org[0], qf[1] = q.y - org[1], qf[2] = q.z - org[2];
    pa = dt->pts[a], pb = dt->pts[b];
    ab[0] = (double)pb.x - pa.x, ab[1] = (double)pb.y - pa.y, ab[2] = (double)pb.z - pa.z;
    aq[0] = qf[0] - (pa.x - org[0]), aq[1] = qf[1] - (pa.y - org[1]),
    aq[2] = qf[2] - (pa.z - org[2]);
    t = (aq[0] * ab[0] + aq[1] * ab[1] + aq[2] * ab[2]) /
        (ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2]);
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    s->nn[0] = a, s->wt[0] = 1.0 - t;
    s->nn[1] = b, s->wt[1] = t;
    *n = 2;
    return VT_OK;
}

/* dist(q, line of edge k of hull triangle g) / the edge's length < NEAR_FACET? */
static int near_edge(const vt_delaunay3 *dt, uint32_t g, int k, struct vt3__q q)
{
    struct vt3__pt pa = dt->pts[dt->tet[g].v[(k + 1) % 3]], pb = dt->pts[dt->tet[g].v[(k + 2) % 3]];
    double ab[3] = { (double)pb.x - pa.x, (double)pb.y - pa.y, (double)pb.z - pa.z };
    double aq[3] = { q.x - pa.x, q.y - pa.y, q.z - pa.z };
    double c[3] = { ab[1] * aq[2] - ab[2] * aq[1], ab[2] * aq[0] - ab[0] * aq[2],
                    ab[0] * aq[1] - ab[1] * aq[0] };
    double l2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    return sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) / l2 < NEAR_FACET;
}

/* Coordinates of q on the hull boundary, in the plane of hull triangle g0 (q coplanar
 * with it and inside the closed hull). */
static int on_hull(vt_sibson3 *s, struct vt3__q q, uint32_t g0, int in_plane, size_t *n)
{
    const vt_delaunay3 *dt = s->dt;
    const struct vt_allocator *al = &s->al;
    uint32_t g = g0, ref[3];
    size_t steps, nl = 0, nb = 0, nn = 0, i, j;
    double org[3], qf[3], u[3], w[3], lo[2], hi[2], scale = 0;
    int k, r, cop;

    *n = 0;
    /* 1. walk in the plane to the hull triangle containing q (closed); q is in the face
     * polygon, so the walk never meets an edge of the polytope */
    for (steps = 0;; steps++) {
        if (steps > dt->ninf)
            return VT_E_CHECK;
        for (k = 0; k < 3; k++)
            if (edge_side(dt, g, k, q) < 0)
                break;
        if (k == 3)
            break;
        {
            uint32_t h = across(dt, g, k, &cop);
            if (!cop) /* q beyond an edge of the polytope: only near it, off the plane */
                return !in_plane && near_edge(dt, g, k, q) ? edge_limit(s, g, k, q, n) : VT_E_CHECK;
            g = h;
        }
    }
    memcpy(ref, dt->tet[g].v, sizeof ref);
    for (k = 0; k < 3; k++) {
        struct vt3__pt p = dt->pts[ref[k]];
        if (p.x == q.x && p.y == q.y && p.z == q.z) {
            s->nn[0] = ref[k], s->wt[0] = 1.0;
            *n = 1;
            return VT_OK;
        }
    }
    org[0] = nearbyint(q.x), org[1] = nearbyint(q.y), org[2] = nearbyint(q.z);
    qf[0] = q.x - org[0], qf[1] = q.y - org[1], qf[2] = q.z - org[2];

    /* 2. on an edge of the polytope: the 1-D limit between the edge's two sites.  Off
     * the plane (q just inside it), on the plane through such an edge and the apex
     * behind g: the 1-D limit only near the edge, else q's projection is inside the face
     * and the face's limit below applies. */
    for (k = 0; k < 3; k++) {
        if (edge_side(dt, g, k, q) != 0)
            continue;
        across(dt, g, k, &cop);
        if (!cop && (in_plane || near_edge(dt, g, k, q)))
            return edge_limit(s, g, k, q, n);
    }

    /* 3. the 2-D conflict region on the coplanar hull triangles, breadth first; boundary
     * edges at the end of `list` as 4 * triangle + k */
    if ((r = region_start(s, g)) != VT_OK)
        return r;
    nl = 1;
    for (i = 0; i < nl; i++) {
        uint32_t gi = s->list[i];
        for (k = 0; k < 3; k++) {
            uint32_t h = across(dt, gi, k, &cop);
            int st = cop ? state_get(s, h) : 2;
            if ((r = list_room(s, nl, nb)) != VT_OK)
                return r;
            if (st == 0) {
                uint32_t d, f = behind(dt, h, &d);
                const uint32_t *v = dt->tet[f].v;
                st = vt3__insphere_q(dt->pts[v[0]], dt->pts[v[1]], dt->pts[v[2]], dt->pts[v[3]],
                                     q) > 0
                         ? 1
                         : 2;
                if ((r = state_reserve(s, nl + nb + 2)) != VT_OK)
                    return r;
                state_put(s, h, st);
                if (st == 1) {
                    s->list[nl++] = h;
                    continue;
                }
            }
            if (st == 2)
                s->list[s->cap_list - 1 - nb++] = 4 * gi + (uint32_t)k;
        }
    }
    /* natural neighbours: the region's vertices, in lattice order */
    if ((r = gather_sites(s, nl, 3, &nn)) != VT_OK)
        return r;
    if (nn < 3)
        return VT_E_CHECK;

    /* 4. the frame: u along nn[0] -> nn[1], w in the plane perpendicular to it (the
     * plane's normal from the first neighbour not on that line); 2-D coordinates
     * relative to q */
    {
        struct vt3__pt p0 = dt->pts[s->nn[0]], p1 = dt->pts[s->nn[1]];
        double e1[3] = { (double)p1.x - p0.x, (double)p1.y - p0.y, (double)p1.z - p0.z };
        double nrm[3] = { 0, 0, 0 }, l;
        for (i = 2; i < nn; i++) {
            struct vt3__pt pk = dt->pts[s->nn[i]];
            double e2[3] = { (double)pk.x - p0.x, (double)pk.y - p0.y, (double)pk.z - p0.z };
            nrm[0] = e1[1] * e2[2] - e1[2] * e2[1]; /* exact: products < 2^41 */
            nrm[1] = e1[2] * e2[0] - e1[0] * e2[2];
            nrm[2] = e1[0] * e2[1] - e1[1] * e2[0];
            if (nrm[0] != 0 || nrm[1] != 0 || nrm[2] != 0)
                break;
        }
        if (i == nn)
            return VT_E_CHECK;
        l = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
        u[0] = e1[0] / l, u[1] = e1[1] / l, u[2] = e1[2] / l;
        w[0] = nrm[1] * u[2] - nrm[2] * u[1];
        w[1] = nrm[2] * u[0] - nrm[0] * u[2];
        w[2] = nrm[0] * u[1] - nrm[1] * u[0];
        l = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
        w[0] /= l, w[1] /= l, w[2] /= l;
    }
    /* the neighbours' 2-D coordinates, relative to q */
    if ((r = vt__grow(al, (void **)&s->pg, &s->cap_pg, 3 * nn, sizeof *s->pg)) != VT_OK)
        return r;
    for (i = 0; i < nn; i++) {
        struct vt3__pt p = dt->pts[s->nn[i]];
        double d[3] = { (p.x - org[0]) - qf[0], (p.y - org[1]) - qf[1], (p.z - org[2]) - qf[2] };
        s->pg[3 * i] = d[0] * u[0] + d[1] * u[1] + d[2] * u[2];
        s->pg[3 * i + 1] = d[0] * w[0] + d[1] * w[1] + d[2] * w[2];
        s->pg[3 * i + 2] = 0; /* the handicap coordinate of a site */
        scale = fmax(scale, fmax(fabs(s->pg[3 * i]), fabs(s->pg[3 * i + 1])));
    }

    /* 5. the box of q's 2-D cell: around the circumcentres of (q, boundary edge) */
    lo[0] = lo[1] = INFINITY, hi[0] = hi[1] = -INFINITY;
    for (i = 0; i < nb; i++) {
        uint32_t e = s->list[s->cap_list - 1 - i], gi = e >> 2, kk = e & 3;
        uint32_t ia = dt->tet[gi].v[(kk + 1) % 3], ib = dt->tet[gi].v[(kk + 2) % 3];
        double A[2], B[2], D, la, lb, c[2];
        size_t xa = nn, xb = nn;
        for (j = 0; j < nn; j++) {
            xa = s->nn[j] == ia ? j : xa;
            xb = s->nn[j] == ib ? j : xb;
        }
        if (xa == nn || xb == nn)
            return VT_E_CHECK;
        A[0] = s->pg[3 * xa], A[1] = s->pg[3 * xa + 1];
        B[0] = s->pg[3 * xb], B[1] = s->pg[3 * xb + 1];
        D = 2.0 * (A[0] * B[1] - A[1] * B[0]);
        la = A[0] * A[0] + A[1] * A[1], lb = B[0] * B[0] + B[1] * B[1];
        if (D == 0)
            return VT_E_CHECK;
        c[0] = (B[1] * la - A[1] * lb) / D, c[1] = (A[0] * lb - B[0] * la) / D;
        for (k = 0; k < 2; k++) {
            lo[k] = fmin(lo[k], c[k]);
            hi[k] = fmax(hi[k], c[k]);
        }
    }
    if (!(lo[0] <= hi[0] && lo[1] <= hi[1]))
        return VT_E_CHECK;

    /* 6. the limit.  At height h above the facet, q at depth e below it, a point (y, h)
     * is closer to q than to face site s iff |y - q|^2 + 2 h e + e^2 <= |y - s|^2: q's
     * cross-section is its 2-D cell with a handicap t = 2 h e, shrinking as h grows, and
     * the old cells' cross-sections far out are the face's 2-D cells (sites off the
     * plane lose at large h).  As e -> 0 the bounded part inside the hull becomes
     * negligible, and with t as the third coordinate (dh = dt / 2e for every part alike)
     *     lambda_i = vol(P_i) / sum_j vol(P_j),
     *     P_i = { (y, t) : t >= 0,  |y|^2 + t <= |y - s_j|^2 for every neighbour j,
     *                      |y - s_i| <= |y - s_k| for every neighbour k }
     * (q at the origin) - convex polyhedra, as the interior case's parts are. */
    {
        double bl[3], bh[3], T = 0, Y, tau;
        for (k = 0; k < 2; k++) {
            double span = hi[k] - lo[k];
            lo[k] -= 1e-6 * span + 1e-9 * scale, hi[k] += 1e-6 * span + 1e-9 * scale;
        }
        /* The handicap's range: t <= min_j (|y - s_j|^2 - |y|^2) <= sum_k b_k |s_k|^2 for
         * any convex weights b with sum b_k s_k = q = 0, e.g. the barycentric coordinates
         * in the triangle containing q, so T = the largest |s_k|^2 of that triangle
         * bounds it - a local bound, where the cell's extent may be huge (q near an
         * edge of the face).  t is then scaled to the cell's extent Y, so that the box
         * is about as high as it is wide and the clipper's relative tolerance applies
         * to both alike. */
        for (k = 0; k < 3; k++) {
            struct vt3__pt p = dt->pts[ref[k]];
            double d[3] = { (p.x - org[0]) - qf[0], (p.y - org[1]) - qf[1],
                            (p.z - org[2]) - qf[2] };
            T = fmax(T, d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        }
        Y = fmax(hi[0] - lo[0], hi[1] - lo[1]);
        if (!(T > 0) || !(Y > 0) || !isfinite(Y))
            return VT_E_CHECK;
        tau = 1.01 * T / Y; /* t = tau t', t' in [0, Y] */
        bl[0] = lo[0], bl[1] = lo[1], bl[2] = 0;
        bh[0] = hi[0], bh[1] = hi[1], bh[2] = Y;
        if ((r = vt3__poly_box(al, &s->cell, bl, bh, VT_NO_SITE3)) != VT_OK)
            return r;
        for (i = 0; i < nn && s->cell.nf; i++) {
            const double *si = s->pg + 3 * i;
            /* 2 s . y + tau t' <= |s|^2, halved */
            double nv[3] = { si[0], si[1], 0.5 * tau }, kk = 0.5 * (si[0] * si[0] + si[1] * si[1]);
            if ((r = vt3__poly_clip(al, &s->cell, nv, kk, s->nn[i])) != VT_OK)
                return r;
        }
        if (!s->cell.nf)
            return VT_E_CHECK;
    }
    return stolen_parts(s, s->pg, nn, n);
}

/* Near a hull facet q's cell is a needle reaching about L^2 / dist beyond it (the
 * circumcentre of q and the triangle), and its double-precision volumes can lose most
 * of their accuracy: 1.21 of linear precision at a 65,535 scale for dist / L = 5.7e-13
 * next to a nearly flat tetrahedron (the fuzz find of 2026-12-13), while on an
 * axis-aligned face dist = 1e-13 of the scale costs only 7e-10 of it.  The boundary
 * limit is off by about the distance itself.  So compute() measures rather than
 * guesses: when q is within NEAR_FACET of a hull plane and its own coordinates
 * reproduce q worse than LIN_TOL of the facet triangle's longest edge, the limit on
 * that facet is computed too, and whichever reproduces q better is returned (both are
 * canonical, so the choice is too). */
#define LIN_TOL 0x1p-40

/* max_axis |sum w_i p_i - q| of the coordinates in s->nn, s->wt [n]. */
static double lin_residual(const vt_sibson3 *s, struct vt3__q q, size_t n)
{
    double l[3] = { 0, 0, 0 };
    size_t i;
    for (i = 0; i < n; i++) {
        struct vt3__pt p = s->dt->pts[s->nn[i]];
        l[0] += s->wt[i] * p.x, l[1] += s->wt[i] * p.y, l[2] += s->wt[i] * p.z;
    }
    return fmax(fabs(l[0] - q.x), fmax(fabs(l[1] - q.y), fabs(l[2] - q.z)));
}

/* The hull triangles q is nearest to (below NEAR_FACET), nearest first. */
#define NEAR_MAX 4
struct near_facets {
    uint32_t g[NEAR_MAX];
    double d[NEAR_MAX], len[NEAR_MAX];
    int n;
};

/* Keep hull triangle g at nearness d (its longest edge len) if it is among the
 * NEAR_MAX nearest; ties keep the one found first. */
static void near_add(struct near_facets *nf, uint32_t g, double d, double len)
{
    int i;
    if (!(d < NEAR_FACET) || (nf->n == NEAR_MAX && !(d < nf->d[NEAR_MAX - 1])))
        return;
    i = nf->n < NEAR_MAX ? nf->n++ : NEAR_MAX - 1;
    for (; i > 0 && d < nf->d[i - 1]; i--)
        nf->g[i] = nf->g[i - 1], nf->d[i] = nf->d[i - 1], nf->len[i] = nf->len[i - 1];
    nf->g[i] = g, nf->d[i] = d, nf->len[i] = len;
}

/* q's own coordinates are in s->nn, s->wt [*n] (or failed with `st`), q is near the
 * hull facets nf: the limit on the nearest whose face holds q's projection instead, if
 * it reproduces q better (near an edge of the polytope, the face on the other side of
 * it may be the one). */
static int prefer_limit(vt_sibson3 *s, struct vt3__q q, const struct near_facets *nf, int st,
                        size_t *n)
{
    double own = st == VT_OK ? lin_residual(s, q, *n) : INFINITY;
    size_t m = *n, ml = 0;
    int r = VT_E_CHECK, i;
    if (st != VT_OK && st != VT_E_CHECK)
        return st;
    if (own <= LIN_TOL * nf->len[0])
        return VT_OK;
    if (st == VT_OK) { /* keep q's own result while the limit is tried */
        if ((r = vt__grow(&s->al, (void **)&s->nn2, &s->cap_nn2, m, sizeof *s->nn2)) != VT_OK ||
            (r = vt__grow(&s->al, (void **)&s->wt2, &s->cap_wt2, m, sizeof *s->wt2)) != VT_OK)
            return r;
        memcpy(s->nn2, s->nn, m * sizeof *s->nn), memcpy(s->wt2, s->wt, m * sizeof *s->wt);
    }
    for (i = 0; i < nf->n && (r = on_hull(s, q, nf->g[i], 0, &ml)) == VT_E_CHECK; i++)
        ;
    if (r == VT_OK && lin_residual(s, q, ml) < own) {
        *n = ml;
        return VT_OK;
    }
    if (r != VT_OK && r != VT_E_CHECK)
        return r;
    if (st != VT_OK)
        return st;
    memcpy(s->nn, s->nn2, m * sizeof *s->nn), memcpy(s->wt, s->wt2, m * sizeof *s->wt);
    *n = m;
    return VT_OK;
}

/* dist(q, plane of hull triangle a b c) / its longest edge, in double precision (an
 * estimate: the switch above needs no exactness). */
static double facet_nearness(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__q q,
                             double *len)
{
    double ab[3] = { (double)b.x - a.x, (double)b.y - a.y, (double)b.z - a.z };
    double ac[3] = { (double)c.x - a.x, (double)c.y - a.y, (double)c.z - a.z };
    double bc[3] = { ac[0] - ab[0], ac[1] - ab[1], ac[2] - ab[2] };
    double nv[3] = { ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2],
                     ab[0] * ac[1] - ab[1] * ac[0] };
    double dq = nv[0] * (q.x - a.x) + nv[1] * (q.y - a.y) + nv[2] * (q.z - a.z);
    double ln = sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
    double l2 = fmax(ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2],
                     fmax(ac[0] * ac[0] + ac[1] * ac[1] + ac[2] * ac[2],
                          bc[0] * bc[0] + bc[1] * bc[1] + bc[2] * bc[2]));
    *len = sqrt(l2);
    return fabs(dq) / ln / *len;
}

/* The coordinates of the normalised query q into s->nn[0..*n) and s->wt[0..*n). */
static int compute(vt_sibson3 *s, struct vt3__q q, size_t *n)
{
    const vt_delaunay3 *dt = s->dt;
    const struct vt_allocator *al = &s->al;
    uint32_t t, start;
    size_t nl = 0, nb = 0, nn = 0, i, seen = 1;
    double org[3], qf[3], lo[3], hi[3];
    struct near_facets nf;
    int r, k;

    *n = 0;
    nf.n = 0;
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
    if ((r = region_start(s, t)) != VT_OK)
        return r;
    nl = 1;
    for (i = 0; i < nl; i++) {
        uint32_t ti = s->list[i];
        for (k = 0; k < 4; k++) {
            uint32_t u = dt->tet[ti].n[k] >> 2;
            const uint32_t *v = dt->tet[u].v;
            int st = state_get(s, u);
            if (st == 0) {
                if (v[3] == VT3__INF) {
                    /* q strictly inside the hull is strictly inside every hull plane; q
                     * in a hull plane is on the boundary (t contains q), beyond one is
                     * outside */
                    int o = vt3__orient3d_q(dt->pts[v[0]], dt->pts[v[1]], dt->pts[v[2]], q);
                    if (o > 0)
                        return VT_E_OUTSIDE;
                    if (o == 0)
                        return on_hull(s, q, u, 1, n);
                    {
                        double len, d = facet_nearness(dt->pts[v[0]], dt->pts[v[1]], dt->pts[v[2]],
                                                       q, &len);
                        near_add(&nf, u, d, len); /* coplanar ones give the same limit */
                    }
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
                    if ((r = list_room(s, nl, nb)) != VT_OK)
                        return r;
                    s->list[nl++] = u;
                    continue;
                }
            }
            if (st == 2) {
                if ((r = list_room(s, nl, nb)) != VT_OK)
                    return r;
                s->list[s->cap_list - 1 - nb++] = 4 * ti + (uint32_t)k;
            }
        }
    }
    /* Natural neighbours: the region's vertices, in lattice order. */
    if ((r = gather_sites(s, nl, 4, &nn)) != VT_OK)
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
    if ((r = vt__grow(al, (void **)&s->pg, &s->cap_pg, 3 * nn, sizeof *s->pg)) != VT_OK)
        return r;
    for (i = 0; i < nn; i++) {
        struct vt3__pt p = dt->pts[s->nn[i]];
        s->pg[3 * i] = p.x - org[0], s->pg[3 * i + 1] = p.y - org[1],
                  s->pg[3 * i + 2] = p.z - org[2];
    }
    r = stolen_parts(s, s->pg, nn, n);
    return nf.n == 0 ? r : prefer_limit(s, q, &nf, r, n);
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
