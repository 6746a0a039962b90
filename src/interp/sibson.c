/*
 * sibson.c - natural-neighbour coordinates over the cavity boundary.
 *
 * For q strictly inside the hull, let C be the set of triangles whose circumcircle
 * strictly contains q (the cavity q would open; exact incircle).  Its boundary is a
 * CCW cycle of edges a_i -> a_(i+1) that q sees strictly from inside, so every
 * triangle (q, a_i, a_(i+1)) is proper and its circumcentre c_i is a vertex of q's new
 * cell.  The area q takes from a_i is the convex polygon
 *
 *     c_i, o_1, ..., o_m, c_(i-1)
 *
 * where o_1..o_m are the circumcentres of the cavity triangles around a_i, in CCW
 * order (old Voronoi vertices of a_i's cell that q's cell swallows).  Unlike Watson's
 * formula, which sums over triangles (q, a, b) for every cavity edge and divides by
 * zero when q lies on an edge, only boundary edges appear here, and q never lies on
 * one.  Cocircular triangles share their circumcentre, so the areas - and the value -
 * do not depend on which diagonal the triangulation picked.
 *
 * Canonical evaluation: circumcentres are computed from each triangle's vertices
 * rotated to start at its lexicographically smallest site, everything relative to q,
 * and the boundary cycle starts at its smallest site; the result is a function of the
 * site set and q only (the encoder/decoder closed loop relies on it).
 */
#include "delaunay/dt_internal.h"
#include "interp/disk.h"
#include "interp/values.h"
#include "voroterra/sibson.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct bedge {
    uint32_t org;  /* boundary edge org -> next org, cavity on its left */
    int32_t he;    /* the half-edge in its cavity triangle */
    double cx, cy; /* circumcentre of (q, org, dst), relative to q */
};

/* A cached circumcircle of the triangle in slot `slot` with vertices v (see
 * dt_internal.h; sites never move, so the three ids pin the circle): its smallest
 * vertex a, the centre relative to a (o), the squared radius, and the filter's error
 * scale.  Keeping the centre relative to a vertex
 * keeps q-relative centres, (a - q) + o, as precise as the cell is small - an
 * absolute centre would carry the rounding of the absolute coordinate. */
struct circ {
    uint32_t slot, v[3]; /* the slot and its vertices when cached (all 0: empty) */
    double ax, ay, ox, oy, r2, err;
};
#define CIRC_BITS 12

struct vt_sibson {
    struct vt_allocator al;
    const vt_delaunay *dt;
    struct circ *cache;  /* [1 << CIRC_BITS], direct mapped by slot */
    int32_t last;        /* triangle of the previous query */
    double lastx, lasty; /* the previous query */
    /* Jump-and-walk accelerator (Muecke, Saias, Zhu 1996) for incoherent query
     * orders: a coarse grid of one site per cell, rebuilt when the site count has
     * doubled.  A query far from the previous one starts at its cell's site. */
    uint32_t *jump;
    size_t jw, jh, jsites;
    double jx0, jy0, jcell;
    /* scratch */
    struct vt__cavity cv;
    double *cc; /* [2*ncav] circumcentres of cavity triangles, relative to q */
    size_t cap_cc;
    struct bedge *bnd;
    size_t cap_bnd;
    /* result */
    uint32_t *nid;
    double *nw;
    size_t nn, cap_nn;
    /* sorted (triangle, index) map for large cavities */
    uint64_t *cmap;
    size_t cap_cmap;
};

int vt_sibson_create(const vt_delaunay *dt, const struct vt_allocator *alloc, vt_sibson **out)
{
    struct vt_allocator al;
    vt_sibson *s;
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
    s->last = -1;
    *out = s;
    return VT_OK;
}

void vt_sibson_destroy(vt_sibson *s)
{
    struct vt_allocator al;
    if (!s)
        return;
    al = s->al;
    vt__cavity_free(&al, &s->cv);
    vt__free(&al, s->cc);
    vt__free(&al, s->bnd);
    vt__free(&al, s->nid);
    vt__free(&al, s->nw);
    vt__free(&al, s->cmap);
    vt__free(&al, s->jump);
    vt__free(&al, s->cache);
    vt__free(&al, s);
}

static int grow_result(vt_sibson *s, size_t need)
{
    size_t c1 = s->cap_nn, c2 = s->cap_nn;
    int r;
    if (need <= s->cap_nn)
        return VT_OK;
    need = need < 2 * s->cap_nn ? 2 * s->cap_nn : need;
    if ((r = vt__grow(&s->al, (void **)&s->nid, &c1, need, sizeof *s->nid)) != VT_OK)
        return r;
    if ((r = vt__grow(&s->al, (void **)&s->nw, &c2, need, sizeof *s->nw)) != VT_OK)
        return r;
    s->cap_nn = need;
    return VT_OK;
}

/* Circumcentre of the triangle with q-relative vertices a, b, c (a at the origin
 * of the formula): a + ((|b'|^2 c'y - |c'|^2 b'y), (|c'|^2 b'x - |b'|^2 c'x)) / 2 cross. */
static void circumcentre(double ax, double ay, double bx, double by, double cx, double cy,
                         double *ox, double *oy)
{
    double bxa = bx - ax, bya = by - ay, cxa = cx - ax, cya = cy - ay;
    double b2 = bxa * bxa + bya * bya, c2 = cxa * cxa + cya * cya;
    double inv = 0.5 / (bxa * cya - bya * cxa); /* one division for both coordinates */
    *ox = ax + (cya * b2 - bya * c2) * inv;
    *oy = ay + (bxa * c2 - cxa * b2) * inv;
}

/*
 * The circumcircle of triangle t, cached per slot and vertices.  Canonical: computed from
 * the vertices rotated to start at the smallest site a, as a + (nx, ny) / d with the
 * exact 128-bit numerators rounded once, so its bits depend on the triangle only -
 * never on which query asked first (the evaluation stays a function of site set and
 * query).  `err` bounds the rounding of centre and radius for the filter below.
 */
static const struct circ *circle_of(vt_sibson *s, int32_t t)
{
    const vt_delaunay *dt = s->dt;
    const uint32_t *v = dt->tri[t].v;
    struct circ *c = &s->cache[(uint32_t)t & ((1u << CIRC_BITS) - 1)];
    struct vt__disk d;
    if (c->slot == (uint32_t)t && c->v[0] == v[0] && c->v[1] == v[1] && c->v[2] == v[2])
        return c;
    vt__disk_init(&d, dt->pts[v[0]], dt->pts[v[1]], dt->pts[v[2]]);
    c->slot = (uint32_t)t, c->v[0] = v[0], c->v[1] = v[1], c->v[2] = v[2];
    c->ax = d.a.x, c->ay = d.a.y;
    c->ox = d.ox, c->oy = d.oy;
    c->r2 = d.r2;
    /* centre error <= 3 eps |o| (numerators, division); the query side adds the
     * rounding of (a - q) + o, covered in conflict_q's bound */
    c->err = 16 * VT__EPS * (fabs(d.ox) + fabs(d.oy) + c->r2 + 1.0);
    return c;
}

/* Circumcentre of cavity triangle t relative to q. */
static void tri_centre(vt_sibson *s, int32_t t, double qx, double qy, double *ox, double *oy)
{
    const struct circ *c = circle_of(s, t);
    *ox = (c->ax - qx) + c->ox;
    *oy = (c->ay - qy) + c->oy;
}

struct qctx {
    vt_sibson *s;
    double qx, qy;
    int lattice; /* q is a lattice point: exact integer predicates */
    struct vt__pt qi;
};

/*
 * Is q strictly inside triangle t's circumcircle?  Filter: compare |q - c|^2 with r^2
 * using the cached circle; the margin covers the rounding of the centre (err, which
 * includes the absolute coordinate's ulp) and of both squares, with a factor 4 to
 * spare.  Undecided cases - q on or within rounding of the circle, common on grids -
 * go to the exact predicate: 128-bit integers for lattice queries, expansions
 * otherwise.
 */
static int conflict_q(const vt_delaunay *dt, int32_t t, const void *q)
{
    const struct qctx *x = q;
    const uint32_t *v = dt->tri[t].v;
    const struct circ *c;
    double dx, dy, d2, diff, bound;
    if (v[0] == VT__INF || v[1] == VT__INF || v[2] == VT__INF)
        return 0; /* q is strictly inside the hull here */
    c = circle_of(x->s, t);
    dx = (c->ax - x->qx) + c->ox, dy = (c->ay - x->qy) + c->oy; /* centre - q */
    d2 = dx * dx + dy * dy;
    diff = c->r2 - d2;
    /* + the rounding of a - q (relative to |a - q|) and of the sum with o */
    bound = (d2 + c->r2) * (16 * VT__EPS + c->err) + 4 * c->err +
            16 * VT__EPS * (fabs(c->ax - x->qx) + fabs(c->ay - x->qy)) * (fabs(dx) + fabs(dy) + 1);
    if (diff > bound)
        return 1;
    if (-diff > bound)
        return 0;
    if (x->lattice)
        return vt__incircle_i(dt->pts[v[0]], dt->pts[v[1]], dt->pts[v[2]], x->qi) > 0;
    return vt__incircle_q(dt->pts[v[0]], dt->pts[v[1]], dt->pts[v[2]], x->qx, x->qy) > 0;
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

/* Index of cavity triangle t in s->cv.tri. */
static size_t cav_index(const vt_sibson *s, size_t ncav, int32_t t)
{
    size_t i, lo, hi;
    if (ncav <= 24 || !s->cmap) {
        for (i = 0; i < ncav; i++)
            if (s->cv.tri[i] == (uint32_t)t)
                return i;
        return 0;
    }
    lo = 0, hi = ncav;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        uint32_t mt = (uint32_t)(s->cmap[mid] >> 32);
        if (mt < (uint32_t)t)
            lo = mid + 1;
        else
            hi = mid;
    }
    return (size_t)(uint32_t)s->cmap[lo];
}

/* The general case: q strictly inside the hull, not at a site, not on the hull,
 * t a finite triangle containing q. */
static int coords_interior(vt_sibson *s, double qx, double qy, int32_t t)
{
    const vt_delaunay *dt = s->dt;
    size_t ncav, nb, i, first;
    double total = 0;
    struct qctx q;
    int r;
    if (!s->cache) { /* at the first interior query: the encoder's grid evaluators, which
                        see only hull-edge samples, never need its 256 kB */
        s->cache = vt__alloc(&s->al, ((size_t)1 << CIRC_BITS) * sizeof *s->cache);
        if (!s->cache)
            return VT_E_NOMEM;
        memset(s->cache, 0, ((size_t)1 << CIRC_BITS) * sizeof *s->cache);
    }

    q.s = s, q.qx = qx, q.qy = qy;
    q.lattice = qx == floor(qx) && qy == floor(qy) && qx >= 0 && qy >= 0 && qx <= VT_COORD_MAX &&
                qy <= VT_COORD_MAX;
    q.qi.x = q.lattice ? (int32_t)qx : 0, q.qi.y = q.lattice ? (int32_t)qy : 0;
    if ((r = vt__cavity(dt, &s->al, t, conflict_q, &q, &s->cv)) != VT_OK)
        return r;
    ncav = s->cv.ntri, nb = s->cv.nb;
    if ((r = vt__grow(&s->al, (void **)&s->bnd, &s->cap_bnd, nb, sizeof *s->bnd)) != VT_OK ||
        (r = vt__grow(&s->al, (void **)&s->cc, &s->cap_cc, 2 * ncav, sizeof *s->cc)) != VT_OK)
        return r;
    for (i = 0; i < nb; i++) {
        s->bnd[i].he = s->cv.bnd[i];
        s->bnd[i].org = vt__org(dt, s->cv.bnd[i]);
    }

    for (i = 0; i < ncav; i++)
        tri_centre(s, (int32_t)s->cv.tri[i], qx, qy, &s->cc[2 * i], &s->cc[2 * i + 1]);
    if (ncav > 24) {
        size_t cc = s->cap_cmap;
        if ((r = vt__grow(&s->al, (void **)&s->cmap, &cc, ncav, sizeof *s->cmap)) != VT_OK)
            return r;
        s->cap_cmap = cc;
        for (i = 0; i < ncav; i++)
            s->cmap[i] = (uint64_t)s->cv.tri[i] << 32 | i;
        qsort(s->cmap, ncav, sizeof *s->cmap, cmp_u64);
    }
    /* New circumcentres: c_i of (q, a_i, a_(i+1)), with q at the origin. */
    first = 0;
    for (i = 0; i < nb; i++) {
        struct vt__pt a = dt->pts[s->bnd[i].org], b = dt->pts[s->bnd[(i + 1) % nb].org];
        circumcentre(0.0, 0.0, a.x - qx, a.y - qy, b.x - qx, b.y - qy, &s->bnd[i].cx,
                     &s->bnd[i].cy);
        if (vt__pt_less(a, dt->pts[s->bnd[first].org]))
            first = i;
    }
    if ((r = grow_result(s, nb)) != VT_OK)
        return r;

    /* Stolen areas, in the canonical cycle order starting at the smallest site. */
    for (i = 0; i < nb; i++) {
        size_t bi = (first + i) % nb, bp = (bi + nb - 1) % nb;
        int32_t e = s->bnd[bi].he, stop = s->bnd[bp].he;
        double px = s->bnd[bi].cx, py = s->bnd[bi].cy, a2 = 0, x0 = px, y0 = py;
        size_t guard = 0;
        for (;;) {
            size_t ci = cav_index(s, ncav, vt__tri_of(e));
            double ox = s->cc[2 * ci], oy = s->cc[2 * ci + 1];
            int32_t f = vt__he_prev(e); /* edge into a_i in the same triangle */
            a2 += px * oy - ox * py;
            px = ox, py = oy;
            if (f == stop || ++guard > ncav)
                break;
            e = vt__twin(dt, f);
        }
        a2 += px * s->bnd[bp].cy - s->bnd[bp].cx * py;
        a2 += s->bnd[bp].cx * y0 - x0 * s->bnd[bp].cy;
        s->nid[i] = s->bnd[bi].org;
        s->nw[i] = 0.5 * a2;
        total += s->nw[i];
    }
    for (i = 0; i < nb; i++)
        s->nw[i] /= total;
    s->nn = nb;
    return VT_OK;
}

/* (Re)build the jump grid: about four sites per cell. */
static int build_jump(vt_sibson *s)
{
    const vt_delaunay *dt = s->dt;
    int32_t minx = INT32_MAX, miny = INT32_MAX, maxx = 0, maxy = 0;
    size_t i, g, n = dt->npts;
    double span;
    for (i = 0; i < n; i++) {
        if (dt->vedge[i] < 0)
            continue;
        if (dt->pts[i].x < minx)
            minx = dt->pts[i].x;
        if (dt->pts[i].x > maxx)
            maxx = dt->pts[i].x;
        if (dt->pts[i].y < miny)
            miny = dt->pts[i].y;
        if (dt->pts[i].y > maxy)
            maxy = dt->pts[i].y;
    }
    g = (size_t)sqrt((double)n / 4.0) + 1;
    if (g > 2048)
        g = 2048;
    vt__free(&s->al, s->jump);
    s->jump = vt__alloc(&s->al, g * g * sizeof *s->jump);
    if (!s->jump)
        return VT_E_NOMEM;
    span = (double)(maxx - minx > maxy - miny ? maxx - minx : maxy - miny) + 1.0;
    s->jw = s->jh = g;
    s->jx0 = minx, s->jy0 = miny, s->jcell = span / (double)g;
    for (i = 0; i < g * g; i++)
        s->jump[i] = VT_NO_SITE;
    for (i = 0; i < n; i++) {
        size_t cx, cy;
        if (dt->vedge[i] < 0)
            continue;
        cx = (size_t)((dt->pts[i].x - s->jx0) / s->jcell);
        cy = (size_t)((dt->pts[i].y - s->jy0) / s->jcell);
        s->jump[(cy < g ? cy : g - 1) * g + (cx < g ? cx : g - 1)] = (uint32_t)i;
    }
    s->jsites = n;
    return VT_OK;
}

/* Start triangle for a query: the previous one, unless the query is far from it. */
static int32_t start_for(vt_sibson *s, double x, double y)
{
    const vt_delaunay *dt = s->dt;
    double dx = x - s->lastx, dy = y - s->lasty;
    size_t cx, cy;
    uint32_t v;
    if ((!s->jump || dt->npts > 2 * s->jsites + 64) && build_jump(s) != VT_OK)
        return s->last;
    if (s->last >= 0 && fabs(dx) + fabs(dy) < 4 * s->jcell)
        return s->last;
    if (!(x >= s->jx0 && y >= s->jy0))
        return s->last;
    cx = (size_t)((x - s->jx0) / s->jcell);
    cy = (size_t)((y - s->jy0) / s->jcell);
    if (cx >= s->jw || cy >= s->jh)
        return s->last;
    v = s->jump[cy * s->jw + cx];
    return v == VT_NO_SITE ? s->last : vt__start_tri(dt, v);
}

/* Fill s->nid/nw/nn for (x, y). */
static int coords(vt_sibson *s, double x, double y)
{
    const vt_delaunay *dt = s->dt;
    const uint32_t *v;
    int32_t t;
    int r, j;

    if ((r = vt__query_check(&x, &y)) != VT_OK)
        return r;
    if (!dt->is2d)
        return VT_E_DEGENERATE;
    if (s->last < 0 || (size_t)s->last >= dt->ntri)
        s->last = -1;
    t = vt__locate_q(dt, x, y, start_for(s, x, y));
    s->lastx = x, s->lasty = y;
    if (t < 0)
        return VT_E_CHECK;
    if (vt__tri_is_inf(dt, t))
        return VT_E_OUTSIDE;
    s->last = t;
    v = dt->tri[t].v;
    for (j = 0; j < 3; j++) {
        struct vt__pt p = dt->pts[v[j]];
        if (p.x == x && p.y == y) {
            if ((r = grow_result(s, 1)) != VT_OK)
                return r;
            s->nid[0] = v[j], s->nw[0] = 1.0, s->nn = 1;
            return VT_OK;
        }
    }
    for (j = 0; j < 3; j++) {
        /* only hull edges need the orientation test (their neighbour records are
         * loaded by the cavity search anyway) */
        if (vt__tri_is_inf(dt, vt__tri_of(vt__twin(dt, 4 * t + j))) &&
            vt__orient2d_q(dt->pts[v[j]], dt->pts[v[(j + 1) % 3]], x, y) == 0) {
            /* On a hull edge: the 1-D limit, linear along the edge, measured from the
             * smaller endpoint so that the result is canonical. */
            uint32_t a = v[j], b = v[(j + 1) % 3];
            struct vt__pt pa, pb;
            double ex, ey, u;
            if (vt__pt_less(dt->pts[b], dt->pts[a])) {
                uint32_t tmp = a;
                a = b, b = tmp;
            }
            pa = dt->pts[a], pb = dt->pts[b];
            ex = (double)pb.x - pa.x, ey = (double)pb.y - pa.y;
            u = ((x - pa.x) * ex + (y - pa.y) * ey) / (ex * ex + ey * ey);
            if ((r = grow_result(s, 2)) != VT_OK)
                return r;
            s->nid[0] = a, s->nw[0] = 1.0 - u;
            s->nid[1] = b, s->nw[1] = u;
            s->nn = 2;
            return VT_OK;
        }
    }
    return coords_interior(s, x, y, t);
}

int vt_sibson_coords(vt_sibson *s, double x, double y, uint32_t *ids, double *w, size_t cap,
                     size_t *n)
{
    int r;
    if (!s || !n)
        return VT_E_INVALID;
    *n = 0;
    if ((r = coords(s, x, y)) != VT_OK)
        return r;
    *n = s->nn;
    if (s->nn > cap)
        return VT_E_DST_TOO_SMALL;
    if (ids)
        memcpy(ids, s->nid, s->nn * sizeof *ids);
    if (w)
        memcpy(w, s->nw, s->nn * sizeof *w);
    return VT_OK;
}

static void blend(const vt_sibson *s, const double *values, size_t t, double *out)
{
    size_t i, k;
    for (k = 0; k < t; k++)
        out[k] = 0.0;
    for (i = 0; i < s->nn; i++) {
        const double *f = values + t * (size_t)s->nid[i];
        for (k = 0; k < t; k++)
            out[k] += s->nw[i] * f[k];
    }
}

int vt_sibson_value(vt_sibson *s, const double *values, size_t t, double x, double y, double *out)
{
    int r;
    if (!s || !values || !out || t == 0)
        return VT_E_INVALID;
    if ((r = coords(s, x, y)) != VT_OK)
        return r;
    blend(s, values, t, out);
    return VT_OK;
}

int vt__sibson_value_src(vt_sibson *s, const struct vt__values *vs, double x, double y, double *out)
{
    size_t i;
    double v = 0.0;
    int r;
    if ((r = coords(s, x, y)) != VT_OK)
        return r;
    for (i = 0; i < s->nn; i++) /* as blend() with t = 1 */
        v += s->nw[i] * vt__value(vs, s->nid[i]);
    *out = v;
    return VT_OK;
}

/* One point of a batch: value, or NaN when outside. */
static int batch_point(vt_sibson *s, const double *values, size_t t, double x, double y,
                       double *out, size_t *nout)
{
    int r = coords(s, x, y);
    size_t k;
    if (r == VT_E_OUTSIDE) {
        for (k = 0; k < t; k++)
            out[k] = NAN;
        (*nout)++;
        return VT_OK;
    }
    if (r != VT_OK)
        return r;
    blend(s, values, t, out);
    return VT_OK;
}

int vt_sibson_batch(vt_sibson *s, const double *values, size_t t, size_t nq, const double *xy,
                    double *out, size_t *noutside)
{
    size_t i, nout = 0;
    int r = VT_OK;
    if (!s || !values || (nq && (!xy || !out)) || t == 0)
        return VT_E_INVALID;
    for (i = 0; i < nq && r == VT_OK; i++)
        r = batch_point(s, values, t, xy[2 * i], xy[2 * i + 1], out + t * i, &nout);
    if (noutside)
        *noutside = nout;
    return r;
}

int vt_sibson_raster(vt_sibson *s, const double *values, size_t t, double x0, double y0, double dx,
                     double dy, size_t w, size_t h, double *out, size_t *noutside)
{
    size_t r, c, nout = 0;
    int st = VT_OK;
    if (!s || !values || !out || t == 0)
        return VT_E_INVALID;
    for (r = 0; r < h && st == VT_OK; r++)
        for (c = 0; c < w && st == VT_OK; c++) {
            size_t cc = (r & 1) ? w - 1 - c : c; /* serpentine: each walk is one step */
            st = batch_point(s, values, t, x0 + (double)cc * dx, y0 + (double)r * dy,
                             out + t * (r * w + cc), &nout);
        }
    if (noutside)
        *noutside = nout;
    return st;
}
