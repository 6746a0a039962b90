/*
 * voronoi.c - clipped Voronoi tiles.
 *
 * tile(v) = hull  n  { x : |x - v| <= |x - u| for every Delaunay neighbour u }.
 * We start from the hull's bounding box, clip by the bisector of each Delaunay
 * neighbour (the Voronoi neighbours are among them; cocircular extra diagonals add
 * only redundant constraints), then by the hull edges whose bounding boxes meet the
 * polygon's: if x in the polygon lies outside the hull, the segment from v to x
 * leaves the hull through an edge (or a corner whose two edges) that meets the
 * polygon, and x violates that edge's half-plane, so no other hull edge is needed.
 * Hull edges are found through a uniform bucket grid, which keeps interior tiles
 * O(degree) and boundary tiles O(degree + nearby hull edges).
 */
#include "delaunay/dt_internal.h"
#include "voroterra/voronoi.h"

#include <math.h>
#include <string.h>

struct vt_voronoi {
    struct vt_allocator al;
    const vt_delaunay *dt;
    size_t nh;           /* hull vertices */
    struct vt__pt *hull; /* [nh] CCW */
    double area;
    int32_t bx0, by0; /* bucket grid origin (hull bbox corner) */
    double cell;      /* bucket size */
    int32_t bx1, by1; /* hull bbox far corner */
    size_t gw, gh;
    size_t *start;   /* [gw*gh+1] CSR offsets into edges */
    uint32_t *edges; /* hull edge indices (edge i: hull[i] -> hull[i+1]) */
    uint32_t *stamp; /* [nh] per-edge dedupe stamps */
    uint32_t epoch;
    double *poly, *tmp; /* scratch polygons */
    size_t cap_poly;
};

void vt_voronoi_destroy(vt_voronoi *vor)
{
    struct vt_allocator al;
    if (!vor)
        return;
    al = vor->al;
    vt__free(&al, vor->hull);
    vt__free(&al, vor->start);
    vt__free(&al, vor->edges);
    vt__free(&al, vor->stamp);
    vt__free(&al, vor->poly);
    vt__free(&al, vor->tmp);
    vt__free(&al, vor);
}

static void bucket_range(const vt_voronoi *vor, double lo, double hi, int32_t org, size_t n,
                         size_t *a, size_t *b)
{
    double fa = floor((lo - org) / vor->cell), fb = floor((hi - org) / vor->cell);
    if (fa < 0)
        fa = 0;
    if (fb < 0)
        fb = 0;
    if (fa > (double)(n - 1))
        fa = (double)(n - 1);
    if (fb > (double)(n - 1))
        fb = (double)(n - 1);
    *a = (size_t)fa;
    *b = (size_t)fb;
}

int vt_voronoi_create(const vt_delaunay *dt, const struct vt_allocator *alloc, vt_voronoi **out)
{
    vt_voronoi *vor;
    struct vt_allocator al;
    uint32_t *ids = NULL;
    size_t nh, i, pass;
    __int128 a2 = 0;
    int r;

    if (!dt || !out)
        return VT_E_INVALID;
    *out = NULL;
    if (!dt->is2d)
        return VT_E_DEGENERATE;
    vt__allocator_init(&al, alloc);
    vor = vt__alloc(&al, sizeof *vor);
    if (!vor)
        return VT_E_NOMEM;
    memset(vor, 0, sizeof *vor);
    vor->al = al;
    vor->dt = dt;

    vt_delaunay_hull(dt, NULL, 0, &nh);
    ids = vt__alloc(&al, nh * sizeof *ids);
    vor->hull = vt__alloc(&al, nh * sizeof *vor->hull);
    vor->stamp = vt__alloc(&al, nh * sizeof *vor->stamp);
    if (!ids || !vor->hull || !vor->stamp)
        goto nomem;
    vt_delaunay_hull(dt, ids, nh, &nh);
    vor->nh = nh;
    for (i = 0; i < nh; i++) {
        vor->hull[i] = dt->pts[ids[i]];
        vor->stamp[i] = 0;
    }
    vt__free(&al, ids);
    ids = NULL;
    for (i = 0; i < nh; i++) {
        struct vt__pt p = vor->hull[i], q = vor->hull[(i + 1) % nh];
        a2 += (__int128)((int64_t)p.x * q.y - (int64_t)q.x * p.y);
    }
    vor->area = (double)a2 / 2.0;

    vor->bx0 = vor->bx1 = vor->hull[0].x;
    vor->by0 = vor->by1 = vor->hull[0].y;
    for (i = 1; i < nh; i++) {
        if (vor->hull[i].x < vor->bx0)
            vor->bx0 = vor->hull[i].x;
        if (vor->hull[i].x > vor->bx1)
            vor->bx1 = vor->hull[i].x;
        if (vor->hull[i].y < vor->by0)
            vor->by0 = vor->hull[i].y;
        if (vor->hull[i].y > vor->by1)
            vor->by1 = vor->hull[i].y;
    }
    {
        double w = (double)vor->bx1 - vor->bx0, h = (double)vor->by1 - vor->by0;
        double side = sqrt((double)nh) + 1.0;
        if (side > 1024.0)
            side = 1024.0;
        vor->cell = (w > h ? w : h) / side;
        if (vor->cell < 1.0)
            vor->cell = 1.0;
        vor->gw = (size_t)(w / vor->cell) + 1;
        vor->gh = (size_t)(h / vor->cell) + 1;
    }
    vor->start = vt__alloc(&al, (vor->gw * vor->gh + 1) * sizeof *vor->start);
    if (!vor->start)
        goto nomem;
    memset(vor->start, 0, (vor->gw * vor->gh + 1) * sizeof *vor->start);
    /* Two passes over the edges: count per bucket, then fill (CSR). */
    for (pass = 0; pass < 2; pass++) {
        for (i = 0; i < nh; i++) {
            struct vt__pt p = vor->hull[i], q = vor->hull[(i + 1) % nh];
            size_t x0, x1, y0, y1, x, y;
            bucket_range(vor, p.x < q.x ? p.x : q.x, p.x < q.x ? q.x : p.x, vor->bx0, vor->gw, &x0,
                         &x1);
            bucket_range(vor, p.y < q.y ? p.y : q.y, p.y < q.y ? q.y : p.y, vor->by0, vor->gh, &y0,
                         &y1);
            for (y = y0; y <= y1; y++)
                for (x = x0; x <= x1; x++) {
                    if (pass == 0)
                        vor->start[y * vor->gw + x + 1]++;
                    else
                        vor->edges[vor->start[y * vor->gw + x]++] = (uint32_t)i;
                }
        }
        if (pass == 0) {
            size_t nb = vor->gw * vor->gh, b;
            for (b = 0; b < nb; b++)
                vor->start[b + 1] += vor->start[b];
            vor->edges = vt__alloc(&al, (vor->start[nb] + 1) * sizeof *vor->edges);
            if (!vor->edges)
                goto nomem;
        } else {
            /* the fill advanced each start to the next bucket's start: shift back */
            size_t nb = vor->gw * vor->gh, b;
            for (b = nb; b > 0; b--)
                vor->start[b] = vor->start[b - 1];
            vor->start[0] = 0;
        }
    }
    *out = vor;
    return VT_OK;
nomem:
    r = VT_E_NOMEM;
    vt__free(&al, ids);
    vt_voronoi_destroy(vor);
    return r;
}

double vt_voronoi_hull_area(const vt_voronoi *vor)
{
    return vor ? vor->area : 0.0;
}

int vt_voronoi_owner(const vt_delaunay *dt, double x, double y, uint32_t hint, uint32_t *site)
{
    return vt_delaunay_nearest(dt, x, y, hint, site);
}

/*
 * vt__tile_box.  tile(v) is convex; its vertices are of three kinds:
 *  - vertices of the Voronoi cell inside the hull: circumcentres of finite triangles
 *    around v;
 *  - crossings of cell edges with the hull boundary.  A finite Voronoi edge lies
 *    between two such circumcentres.  An unbounded one is dual to a hull edge v-w and
 *    leaves the hull where it crosses that edge, at its midpoint (beyond it, it runs
 *    outside): its part inside the hull lies between its circumcentre and that
 *    midpoint;
 *  - hull vertices inside the cell: v alone, every hull vertex being a site.
 * So the box of v, the finite circumcentres and the midpoints of the (two) hull edges
 * at v contains the tile.  A circumcentre relative to v is N / D with exact integer
 * N and D (64-bit while the offsets stay below 2^20, 128-bit beyond); N times the
 * reciprocal of D, all in doubles, is within 4 roundings, |c| 2^-51, of the true
 * value, and the margin below covers that and the shift back to v many times over.
 */
/* Widen the box b (relative to the site) to hold (rx, ry). */
static inline void box_add(double *b, double rx, double ry)
{
    b[0] = rx < b[0] ? rx : b[0], b[1] = ry < b[1] ? ry : b[1];
    b[2] = rx > b[2] ? rx : b[2], b[3] = ry > b[3] ? ry : b[3];
}

static int64_t clamp32(double x)
{
    return x < (double)INT32_MIN ? INT32_MIN : x > (double)INT32_MAX ? INT32_MAX : (int64_t)x;
}

void vt__tile_box(const struct vt_delaunay *dt, uint32_t v, int64_t box[4])
{
    const struct vt__pt p = dt->pts[v];
    double b[4] = { 0, 0, 0, 0 }, m; /* relative to v */
    int32_t e0 = dt->vedge[v], e = e0;
    do {
        uint32_t a = vt__org(dt, vt__he_next(e)), c = vt__org(dt, vt__he_prev(e));
        if (a == VT__INF || c == VT__INF) { /* a hull edge v-w: its midpoint */
            struct vt__pt w = dt->pts[a == VT__INF ? c : a];
            box_add(b, 0.5 * ((double)w.x - p.x), 0.5 * ((double)w.y - p.y));
        } else {
            int64_t ux = (int64_t)dt->pts[a].x - p.x, uy = (int64_t)dt->pts[a].y - p.y;
            int64_t vx = (int64_t)dt->pts[c].x - p.x, vy = (int64_t)dt->pts[c].y - p.y;
            double nx, ny, inv;
            if (ux > -(1 << 20) && ux < (1 << 20) && uy > -(1 << 20) && uy < (1 << 20) &&
                vx > -(1 << 20) && vx < (1 << 20) && vy > -(1 << 20) && vy < (1 << 20)) {
                int64_t uu = ux * ux + uy * uy, vv = vx * vx + vy * vy;
                nx = (double)(vy * uu - uy * vv), ny = (double)(ux * vv - vx * uu);
                inv = 1.0 / (double)(2 * (ux * vy - uy * vx));
            } else {
                __int128 uu = (__int128)ux * ux + (__int128)uy * uy;
                __int128 vv = (__int128)vx * vx + (__int128)vy * vy;
                nx = (double)(vy * uu - uy * vv), ny = (double)(ux * vv - vx * uu);
                inv = 1.0 / (double)(2 * ((__int128)ux * vy - (__int128)uy * vx));
            }
            box_add(b, nx * inv, ny * inv); /* a CCW finite triangle: inv > 0 */
        }
        e = vt__he_rot_ccw(dt, e);
    } while (e != e0);
    /* each point within four roundings (2^-51 relative) of the truth, the shift back to
     * v one more: the margin is far wider */
    m = fabs(b[0]) > fabs(b[2]) ? fabs(b[0]) : fabs(b[2]);
    m = fabs(b[1]) > m ? fabs(b[1]) : m;
    m = fabs(b[3]) > m ? fabs(b[3]) : m;
    m = (m + fabs((double)p.x) + fabs((double)p.y) + 1.0) * 0x1p-44;
    box[0] = clamp32(floor(p.x + b[0] - m)), box[1] = clamp32(floor(p.y + b[1] - m));
    box[2] = clamp32(ceil(p.x + b[2] + m)), box[3] = clamp32(ceil(p.y + b[3] + m));
}

/* Keep the part of polygon `in` (n vertices) where a*x + b*y <= c; result in `out`. */
static size_t clip(const double *in, size_t n, double a, double b, double c, double *out)
{
    size_t i, k = 0;
    for (i = 0; i < n; i++) {
        const double *p = in + 2 * i, *q = in + 2 * ((i + 1) % n);
        double fp = a * p[0] + b * p[1] - c, fq = a * q[0] + b * q[1] - c;
        if (fp <= 0) {
            out[2 * k] = p[0], out[2 * k + 1] = p[1];
            k++;
        }
        if ((fp < 0 && fq > 0) || (fp > 0 && fq < 0)) {
            double t = fp / (fp - fq);
            out[2 * k] = p[0] + (q[0] - p[0]) * t;
            out[2 * k + 1] = p[1] + (q[1] - p[1]) * t;
            k++;
        }
    }
    return k;
}

static int ensure_poly(vt_voronoi *vor, size_t n)
{
    int r;
    size_t cap = 2 * vor->cap_poly; /* in doubles */
    if (n <= vor->cap_poly)
        return VT_OK;
    r = vt__grow(&vor->al, (void **)&vor->poly, &cap, 2 * n, sizeof(double));
    if (r != VT_OK)
        return r;
    cap = 2 * vor->cap_poly;
    r = vt__grow(&vor->al, (void **)&vor->tmp, &cap, 2 * n, sizeof(double));
    if (r != VT_OK)
        return r;
    vor->cap_poly = n;
    return VT_OK;
}

int vt_voronoi_cell(vt_voronoi *vor, uint32_t site, double *xy, size_t cap, size_t *nverts,
                    double *area)
{
    const vt_delaunay *dt;
    struct vt__pt v;
    size_t n, i, deg = 0;
    int32_t e0, e;
    double *poly, *tmp, minx, maxx, miny, maxy, a2;
    int r;

    if (!vor || !nverts)
        return VT_E_INVALID;
    dt = vor->dt;
    *nverts = 0;
    if (area)
        *area = 0.0;
    if (site >= dt->npts)
        return VT_E_NOT_FOUND;
    v = dt->pts[site];
    e0 = e = dt->vedge[site];
    do {
        deg++;
        e = vt__he_rot_ccw(dt, e);
    } while (e != e0);
    /* Every clip adds at most one vertex. */
    if ((r = ensure_poly(vor, 4 + deg + vor->nh + 8)) != VT_OK)
        return r;
    poly = vor->poly, tmp = vor->tmp;

    /* Local frame centred on the site: all inputs are exact integers there. */
    poly[0] = (double)vor->bx0 - v.x, poly[1] = (double)vor->by0 - v.y;
    poly[2] = (double)vor->bx1 - v.x, poly[3] = (double)vor->by0 - v.y;
    poly[4] = (double)vor->bx1 - v.x, poly[5] = (double)vor->by1 - v.y;
    poly[6] = (double)vor->bx0 - v.x, poly[7] = (double)vor->by1 - v.y;
    n = 4;
    do {
        uint32_t w = vt__org(dt, vt__he_next(e));
        if (w != VT__INF && n) {
            /* closer to v (the origin) than to u:  x.d <= |d|^2 / 2 */
            double dx = (double)dt->pts[w].x - v.x, dy = (double)dt->pts[w].y - v.y;
            double *t;
            n = clip(poly, n, dx, dy, 0.5 * (dx * dx + dy * dy), tmp);
            t = poly, poly = tmp, tmp = t;
        }
        e = vt__he_rot_ccw(dt, e);
    } while (e != e0);

    if (n) {
        size_t bx0, bx1, by0, by1, bx, by;
        minx = maxx = poly[0], miny = maxy = poly[1];
        for (i = 1; i < n; i++) {
            if (poly[2 * i] < minx)
                minx = poly[2 * i];
            if (poly[2 * i] > maxx)
                maxx = poly[2 * i];
            if (poly[2 * i + 1] < miny)
                miny = poly[2 * i + 1];
            if (poly[2 * i + 1] > maxy)
                maxy = poly[2 * i + 1];
        }
        bucket_range(vor, minx + v.x, maxx + v.x, vor->bx0, vor->gw, &bx0, &bx1);
        bucket_range(vor, miny + v.y, maxy + v.y, vor->by0, vor->gh, &by0, &by1);
        if (++vor->epoch == 0) {
            memset(vor->stamp, 0, vor->nh * sizeof *vor->stamp);
            vor->epoch = 1;
        }
        for (by = by0; by <= by1 && n; by++)
            for (bx = bx0; bx <= bx1 && n; bx++) {
                size_t b = by * vor->gw + bx, k;
                for (k = vor->start[b]; k < vor->start[b + 1] && n; k++) {
                    uint32_t h = vor->edges[k];
                    struct vt__pt p, q;
                    double ex, ey, px, py, *t;
                    if (vor->stamp[h] == vor->epoch)
                        continue;
                    vor->stamp[h] = vor->epoch;
                    p = vor->hull[h], q = vor->hull[(h + 1) % vor->nh];
                    ex = (double)q.x - p.x, ey = (double)q.y - p.y;
                    px = (double)p.x - v.x, py = (double)p.y - v.y;
                    /* inside: cross(e, x - p) >= 0  <=>  ey*x - ex*y <= ey*px - ex*py */
                    n = clip(poly, n, ey, -ex, ey * px - ex * py, tmp);
                    t = poly, poly = tmp, tmp = t;
                }
            }
    }

    a2 = 0.0;
    for (i = 0; i < n; i++) {
        const double *p = poly + 2 * i, *q = poly + 2 * ((i + 1) % n);
        a2 += p[0] * q[1] - q[0] * p[1];
    }
    if (area)
        *area = 0.5 * a2;
    *nverts = n;
    if (n > cap)
        return VT_E_DST_TOO_SMALL;
    for (i = 0; i < n; i++) {
        xy[2 * i] = poly[2 * i] + v.x;
        xy[2 * i + 1] = poly[2 * i + 1] + v.y;
    }
    return VT_OK;
}
