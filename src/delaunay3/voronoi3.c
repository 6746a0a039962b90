/*
 * voronoi3.c - 3-D Voronoi cells, clipped to the convex hull or not.
 *
 * cell(v) = { x : |x - v| <= |x - u| for every Delaunay neighbour u } (the Voronoi
 * neighbours are among them; cospherical extra edges add only redundant planes).  We
 * start from a box that contains the answer - the sites' bounding box for hull-clipped
 * cells, the bounding box of the circumcentres of v's tetrahedra (slightly enlarged) for
 * unclipped ones, whose vertices are exactly those circumcentres - and clip by the
 * bisectors, nearest first.  For hull-clipped cells we then clip by the planes of the
 * hull triangles whose bounding boxes meet the polyhedron's: if x in the polyhedron lies
 * outside the hull, the segment from v to x (inside the convex polyhedron) leaves the
 * hull through a triangle that meets the polyhedron, and x violates that triangle's
 * plane, so no other hull plane is needed.  The triangles are found through a uniform
 * bucket grid.
 */
#include "delaunay3/dt3_internal.h"
#include "delaunay3/poly3.h"
#include "voroterra/voronoi3.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct hull_face {
    int64_t n[3];  /* outward normal (b - a) x (c - a) */
    int32_t a[3];  /* a vertex of the triangle */
    int32_t lo[3]; /* bounding box */
    int32_t hi[3];
};

struct nbr {
    int64_t d2;
    uint32_t id;
};

struct vt_voronoi3 {
    struct vt_allocator al;
    const vt_delaunay3 *dt;
    struct hull_face *hull;
    size_t nh;
    int32_t lo[3], hi[3]; /* sites' bounding box */
    double volume;
    size_t g[3];     /* bucket grid */
    double cell[3];  /* bucket size per axis */
    size_t *start;   /* [g0*g1*g2 + 1] */
    uint32_t *items; /* hull face ids */
    uint32_t *stamp; /* [nh] */
    uint32_t epoch;

    struct vt3__star star;
    struct nbr *nb;
    size_t cap_nb;
    struct vt3__poly poly;
    /* the returned cell */
    double *xyz;
    size_t cap_xyz;
    uint32_t *fstart, *fverts, *fsite, *vmap;
    size_t cap_fstart, cap_fverts, cap_fsite, cap_vmap;
};

void vt_voronoi3_destroy(vt_voronoi3 *vor)
{
    struct vt_allocator al;
    if (!vor)
        return;
    al = vor->al;
    vt__free(&al, vor->hull);
    vt__free(&al, vor->start);
    vt__free(&al, vor->items);
    vt__free(&al, vor->stamp);
    vt3__star_free(&al, &vor->star);
    vt__free(&al, vor->nb);
    vt3__poly_free(&al, &vor->poly);
    vt__free(&al, vor->xyz);
    vt__free(&al, vor->fstart);
    vt__free(&al, vor->fverts);
    vt__free(&al, vor->fsite);
    vt__free(&al, vor->vmap);
    vt__free(&al, vor);
}

static size_t bucket_of(const vt_voronoi3 *vor, int k, double x)
{
    double f = floor((x - vor->lo[k]) / vor->cell[k]);
    if (!(f > 0))
        return 0;
    if (f > (double)(vor->g[k] - 1))
        return vor->g[k] - 1;
    return (size_t)f;
}

static int build_buckets(vt_voronoi3 *vor)
{
    size_t i, nb, total = 0, pass;
    int k;
    double side = 1;
    for (k = 0; k < 3; k++) {
        double ext = (double)vor->hi[k] - vor->lo[k];
        side = ext > side ? ext : side;
    }
    {
        /* about two triangles per non-empty bucket along the hull's surface */
        size_t g = (size_t)ceil(sqrt((double)vor->nh / 12.0));
        if (g < 1)
            g = 1;
        if (g > 128)
            g = 128;
        for (k = 0; k < 3; k++) {
            double ext = (double)vor->hi[k] - vor->lo[k];
            vor->g[k] = ext > 0 ? g : 1;
            vor->cell[k] = ext > 0 ? (ext + 1) / (double)g : 1.0;
        }
    }
    nb = vor->g[0] * vor->g[1] * vor->g[2];
    vor->start = vt__alloc(&vor->al, (nb + 1) * sizeof *vor->start);
    if (!vor->start)
        return VT_E_NOMEM;
    memset(vor->start, 0, (nb + 1) * sizeof *vor->start);
    for (pass = 0; pass < 2; pass++) {
        for (i = 0; i < vor->nh; i++) {
            const struct hull_face *h = &vor->hull[i];
            size_t a[3], b[3], x, y, z;
            for (k = 0; k < 3; k++) {
                a[k] = bucket_of(vor, k, h->lo[k]);
                b[k] = bucket_of(vor, k, h->hi[k]);
            }
            for (z = a[2]; z <= b[2]; z++)
                for (y = a[1]; y <= b[1]; y++)
                    for (x = a[0]; x <= b[0]; x++) {
                        size_t cell = (z * vor->g[1] + y) * vor->g[0] + x;
                        if (pass == 0)
                            vor->start[cell + 1]++;
                        else
                            vor->items[vor->start[cell]++] = (uint32_t)i;
                    }
        }
        if (pass == 0) {
            for (i = 0; i < nb; i++)
                vor->start[i + 1] += vor->start[i];
            total = vor->start[nb];
            vor->items = vt__alloc(&vor->al, (total ? total : 1) * sizeof *vor->items);
            if (!vor->items)
                return VT_E_NOMEM;
        } else {
            /* start[] was advanced to the next bucket's start: shift back */
            for (i = nb; i > 0; i--)
                vor->start[i] = vor->start[i - 1];
            vor->start[0] = 0;
        }
    }
    return VT_OK;
}

int vt_voronoi3_create(const vt_delaunay3 *dt, const struct vt_allocator *alloc, vt_voronoi3 **out)
{
    vt_voronoi3 *vor;
    struct vt_allocator al;
    size_t t, i, k = 0;
    __int128 vol6 = 0;
    int r, j;

    if (!dt || !out)
        return VT_E_INVALID;
    *out = NULL;
    if (!dt->is3d)
        return VT_E_DEGENERATE;
    vt__allocator_init(&al, alloc);
    vor = vt__alloc(&al, sizeof *vor);
    if (!vor)
        return VT_E_NOMEM;
    memset(vor, 0, sizeof *vor);
    vor->al = al;
    vor->dt = dt;
    vor->nh = dt->ninf;
    vor->hull = vt__alloc(&al, (vor->nh ? vor->nh : 1) * sizeof *vor->hull);
    vor->stamp = vt__alloc(&al, (vor->nh ? vor->nh : 1) * sizeof *vor->stamp);
    if (!vor->hull || !vor->stamp) {
        r = VT_E_NOMEM;
        goto fail;
    }
    memset(vor->stamp, 0, (vor->nh ? vor->nh : 1) * sizeof *vor->stamp);
    for (j = 0; j < 3; j++)
        vor->lo[j] = INT32_MAX, vor->hi[j] = INT32_MIN;
    for (i = 0; i < dt->npts; i++) {
        const int32_t c[3] = { dt->pts[i].x, dt->pts[i].y, dt->pts[i].z };
        for (j = 0; j < 3; j++) {
            vor->lo[j] = c[j] < vor->lo[j] ? c[j] : vor->lo[j];
            vor->hi[j] = c[j] > vor->hi[j] ? c[j] : vor->hi[j];
        }
    }
    for (t = 0; t < dt->ntet; t++) {
        const uint32_t *v = dt->tet[t].v;
        if (v[0] == VT3__FREE)
            continue;
        if (v[3] != VT3__INF) {
            vol6 += vt3__orient3d_det(dt->pts[v[0]], dt->pts[v[1]], dt->pts[v[2]], dt->pts[v[3]]);
            continue;
        }
        {
            struct vt3__pt a = dt->pts[v[0]], b = dt->pts[v[1]], c = dt->pts[v[2]];
            int64_t ux = (int64_t)b.x - a.x, uy = (int64_t)b.y - a.y, uz = (int64_t)b.z - a.z;
            int64_t wx = (int64_t)c.x - a.x, wy = (int64_t)c.y - a.y, wz = (int64_t)c.z - a.z;
            struct hull_face *h = &vor->hull[k++];
            h->n[0] = uy * wz - uz * wy;
            h->n[1] = uz * wx - ux * wz;
            h->n[2] = ux * wy - uy * wx;
            h->a[0] = a.x, h->a[1] = a.y, h->a[2] = a.z;
            h->lo[0] = a.x < b.x ? (a.x < c.x ? a.x : c.x) : (b.x < c.x ? b.x : c.x);
            h->lo[1] = a.y < b.y ? (a.y < c.y ? a.y : c.y) : (b.y < c.y ? b.y : c.y);
            h->lo[2] = a.z < b.z ? (a.z < c.z ? a.z : c.z) : (b.z < c.z ? b.z : c.z);
            h->hi[0] = a.x > b.x ? (a.x > c.x ? a.x : c.x) : (b.x > c.x ? b.x : c.x);
            h->hi[1] = a.y > b.y ? (a.y > c.y ? a.y : c.y) : (b.y > c.y ? b.y : c.y);
            h->hi[2] = a.z > b.z ? (a.z > c.z ? a.z : c.z) : (b.z > c.z ? b.z : c.z);
        }
    }
    vor->volume = (double)vol6 / 6.0;
    if ((r = build_buckets(vor)) != VT_OK)
        goto fail;
    *out = vor;
    return VT_OK;
fail:
    vt_voronoi3_destroy(vor);
    return r;
}

double vt_voronoi3_hull_volume(const vt_voronoi3 *vor)
{
    return vor ? vor->volume : 0.0;
}

/* Circumcentre of (a, b, c, d) relative to a:
 *   x = (|b'|^2 c' x d' + |c'|^2 d' x b' + |d'|^2 b' x c') / (2 b' . (c' x d'))
 * with exact integer numerators (< 2^85) and denominator. */
static void circumcentre(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__pt d,
                         double out[3])
{
    int64_t bx = (int64_t)b.x - a.x, by = (int64_t)b.y - a.y, bz = (int64_t)b.z - a.z;
    int64_t cx = (int64_t)c.x - a.x, cy = (int64_t)c.y - a.y, cz = (int64_t)c.z - a.z;
    int64_t dx = (int64_t)d.x - a.x, dy = (int64_t)d.y - a.y, dz = (int64_t)d.z - a.z;
    int64_t lb = bx * bx + by * by + bz * bz, lc = cx * cx + cy * cy + cz * cz,
            ld = dx * dx + dy * dy + dz * dz;
    int64_t cdx = cy * dz - cz * dy, cdy = cz * dx - cx * dz, cdz = cx * dy - cy * dx;
    int64_t dbx = dy * bz - dz * by, dby = dz * bx - dx * bz, dbz = dx * by - dy * bx;
    int64_t bcx = by * cz - bz * cy, bcy = bz * cx - bx * cz, bcz = bx * cy - by * cx;
    __int128 nx = (__int128)lb * cdx + (__int128)lc * dbx + (__int128)ld * bcx;
    __int128 ny = (__int128)lb * cdy + (__int128)lc * dby + (__int128)ld * bcy;
    __int128 nz = (__int128)lb * cdz + (__int128)lc * dbz + (__int128)ld * bcz;
    double den = 2.0 * (double)(bx * cdx + by * cdy + bz * cdz);
    out[0] = (double)nx / den;
    out[1] = (double)ny / den;
    out[2] = (double)nz / den;
}

int vt_voronoi3_vertices(const vt_delaunay3 *dt, double *xyz, size_t cap, size_t *count)
{
    size_t t, k = 0;
    if (!dt || !count || (cap && !xyz))
        return VT_E_INVALID;
    *count = dt->nfinite;
    if (cap < dt->nfinite)
        return VT_E_DST_TOO_SMALL;
    for (t = 0; t < dt->ntet; t++) {
        const uint32_t *v = dt->tet[t].v;
        struct vt3__pt a;
        double c[3];
        if (v[0] == VT3__FREE || v[3] == VT3__INF)
            continue;
        a = dt->pts[v[0]];
        circumcentre(a, dt->pts[v[1]], dt->pts[v[2]], dt->pts[v[3]], c);
        xyz[3 * k] = a.x + c[0];
        xyz[3 * k + 1] = a.y + c[1];
        xyz[3 * k + 2] = a.z + c[2];
        k++;
    }
    return VT_OK;
}

static int cmp_nbr(const void *x, const void *y)
{
    const struct nbr *a = x, *b = y;
    if (a->d2 != b->d2)
        return a->d2 < b->d2 ? -1 : 1;
    return (a->id > b->id) - (a->id < b->id);
}

/* Copy the polyhedron out (compacting unreferenced vertices, shifting by the site). */
static int emit(vt_voronoi3 *vor, struct vt3__pt s, struct vt_cell3 *cell)
{
    const struct vt3__poly *p = &vor->poly;
    const struct vt_allocator *al = &vor->al;
    size_t i, nv = 0;
    int r;
    if ((r = vt__grow(al, (void **)&vor->vmap, &vor->cap_vmap, p->nv + 1, sizeof *vor->vmap)) ||
        (r = vt__grow(al, (void **)&vor->xyz, &vor->cap_xyz, 3 * p->nv + 3, sizeof *vor->xyz)) ||
        (r = vt__grow(al, (void **)&vor->fstart, &vor->cap_fstart, p->nf + 1,
                      sizeof *vor->fstart)) ||
        (r = vt__grow(al, (void **)&vor->fverts, &vor->cap_fverts, p->nfv + 1,
                      sizeof *vor->fverts)) ||
        (r = vt__grow(al, (void **)&vor->fsite, &vor->cap_fsite, p->nf + 1, sizeof *vor->fsite)))
        return r;
    for (i = 0; i < p->nv; i++)
        vor->vmap[i] = UINT32_MAX;
    for (i = 0; i < p->nfv; i++) {
        uint32_t v = p->fv[i];
        if (vor->vmap[v] == UINT32_MAX) {
            vor->xyz[3 * nv] = p->v[3 * v] + s.x;
            vor->xyz[3 * nv + 1] = p->v[3 * v + 1] + s.y;
            vor->xyz[3 * nv + 2] = p->v[3 * v + 2] + s.z;
            vor->vmap[v] = (uint32_t)nv++;
        }
        vor->fverts[i] = vor->vmap[v];
    }
    memcpy(vor->fstart, p->fs, (p->nf + 1) * sizeof *vor->fstart);
    memcpy(vor->fsite, p->tag, p->nf * sizeof *vor->fsite);
    cell->nverts = nv;
    cell->xyz = vor->xyz;
    cell->nfaces = p->nf;
    cell->face_start = vor->fstart;
    cell->face_verts = vor->fverts;
    cell->face_site = vor->fsite;
    cell->volume = vt3__poly_volume(p);
    return VT_OK;
}

int vt_voronoi3_cell(vt_voronoi3 *vor, uint32_t site, int clip, struct vt_cell3 *cell)
{
    const vt_delaunay3 *dt;
    const struct vt_allocator *al;
    struct vt3__pt s;
    size_t i, m = 0;
    int r, on_hull = 0;
    double lo[3], hi[3];

    if (!vor || !cell || (clip != VT_CELL3_HULL && clip != VT_CELL3_UNCLIPPED))
        return VT_E_INVALID;
    memset(cell, 0, sizeof *cell);
    dt = vor->dt;
    al = &vor->al;
    if (site >= dt->npts)
        return VT_E_NOT_FOUND;
    s = dt->pts[site];
    if ((r = vt3__star(dt, al, site, &vor->star)) != VT_OK)
        return r;
    if ((r = vt__grow(al, (void **)&vor->nb, &vor->cap_nb, 3 * vor->star.n, sizeof *vor->nb)))
        return r;
    for (i = 0; i < vor->star.n; i++) {
        const uint32_t *v = dt->tet[vor->star.tets[i]].v;
        int j;
        on_hull |= v[3] == VT3__INF;
        for (j = 0; j < 4; j++) {
            struct vt3__pt q;
            if (v[j] == site || v[j] == VT3__INF)
                continue;
            q = dt->pts[v[j]];
            vor->nb[m].id = v[j];
            vor->nb[m].d2 = ((int64_t)q.x - s.x) * ((int64_t)q.x - s.x) +
                            ((int64_t)q.y - s.y) * ((int64_t)q.y - s.y) +
                            ((int64_t)q.z - s.z) * ((int64_t)q.z - s.z);
            m++;
        }
    }
    qsort(vor->nb, m, sizeof *vor->nb, cmp_nbr);

    if (clip == VT_CELL3_HULL) {
        for (i = 0; i < 3; i++) {
            lo[i] = (double)vor->lo[i] - (&s.x)[i];
            hi[i] = (double)vor->hi[i] - (&s.x)[i];
        }
    } else {
        double span = 0;
        if (on_hull)
            return VT_E_OUTSIDE;
        for (i = 0; i < 3; i++)
            lo[i] = INFINITY, hi[i] = -INFINITY;
        for (i = 0; i < vor->star.n; i++) {
            const uint32_t *v = dt->tet[vor->star.tets[i]].v;
            struct vt3__pt a = dt->pts[v[0]];
            double c[3];
            int j;
            circumcentre(a, dt->pts[v[1]], dt->pts[v[2]], dt->pts[v[3]], c);
            c[0] += (double)a.x - s.x, c[1] += (double)a.y - s.y, c[2] += (double)a.z - s.z;
            for (j = 0; j < 3; j++) {
                lo[j] = c[j] < lo[j] ? c[j] : lo[j];
                hi[j] = c[j] > hi[j] ? c[j] : hi[j];
            }
        }
        for (i = 0; i < 3; i++)
            span = hi[i] - lo[i] > span ? hi[i] - lo[i] : span;
        for (i = 0; i < 3; i++) {
            lo[i] -= 1e-6 * span + 1e-9;
            hi[i] += 1e-6 * span + 1e-9;
        }
    }
    if ((r = vt3__poly_box(al, &vor->poly, lo, hi, VT_NO_SITE3)) != VT_OK)
        return r;
    for (i = 0; i < m; i++) {
        struct vt3__pt q;
        double n[3];
        if (i > 0 && vor->nb[i].id == vor->nb[i - 1].id)
            continue;
        q = dt->pts[vor->nb[i].id];
        n[0] = (double)q.x - s.x, n[1] = (double)q.y - s.y, n[2] = (double)q.z - s.z;
        if ((r = vt3__poly_clip(al, &vor->poly, n, 0.5 * (double)vor->nb[i].d2, vor->nb[i].id)) !=
            VT_OK)
            return r;
    }
    if (clip == VT_CELL3_HULL) {
        double blo[3], bhi[3];
        size_t a[3], b[3], x, y, z;
        int k;
        if (vt3__poly_bbox(&vor->poly, blo, bhi)) {
            if (++vor->epoch == 0) {
                memset(vor->stamp, 0, (vor->nh ? vor->nh : 1) * sizeof *vor->stamp);
                vor->epoch = 1;
            }
            for (k = 0; k < 3; k++) {
                a[k] = bucket_of(vor, k, blo[k] + (&s.x)[k]);
                b[k] = bucket_of(vor, k, bhi[k] + (&s.x)[k]);
            }
            for (z = a[2]; z <= b[2]; z++)
                for (y = a[1]; y <= b[1]; y++)
                    for (x = a[0]; x <= b[0]; x++) {
                        size_t c = (z * vor->g[1] + y) * vor->g[0] + x, e;
                        for (e = vor->start[c]; e < vor->start[c + 1]; e++) {
                            uint32_t h = vor->items[e];
                            const struct hull_face *H = &vor->hull[h];
                            double n[3], kk;
                            if (vor->stamp[h] == vor->epoch)
                                continue;
                            vor->stamp[h] = vor->epoch;
                            for (k = 0; k < 3; k++)
                                if ((double)H->hi[k] < blo[k] + (&s.x)[k] ||
                                    (double)H->lo[k] > bhi[k] + (&s.x)[k])
                                    break;
                            if (k < 3)
                                continue;
                            /* N . (x - a) <= 0 in the site's frame: N . x <= N . (a - s),
                             * exact in int64 (< 3 * 2^61), rounded once */
                            kk = (double)(H->n[0] * ((int64_t)H->a[0] - s.x) +
                                          H->n[1] * ((int64_t)H->a[1] - s.y) +
                                          H->n[2] * ((int64_t)H->a[2] - s.z));
                            n[0] = (double)H->n[0], n[1] = (double)H->n[1];
                            n[2] = (double)H->n[2];
                            if ((r = vt3__poly_clip(al, &vor->poly, n, kk, VT_NO_SITE3)))
                                return r;
                        }
                    }
        }
    }
    return emit(vor, s, cell);
}
