/*
 * samples.c - sample sets with owners (tiles) and exact change sets.
 *
 * After site s is inserted, the Sibson value at q can only change if s becomes one
 * of q's natural neighbours or q loses one, i.e. if q lies strictly inside the
 * circumcircle of a triangle destroyed (recorded by the insertion) or created (the
 * star of s) - outside all of them q's cavity, and hence its canonical value, is
 * untouched.  A sample whose owner becomes s has s as a natural neighbour, so it is
 * among those samples too.
 *
 * Each circle is scanned through its bounding box: grid samples directly on the
 * lattice, scattered samples through a uniform bucket grid of about two samples per
 * bucket.  The bounding box comes from the exact circumcentre (128-bit numerators,
 * rounded once) padded by far more than its rounding error, and membership is decided
 * by the exact incircle predicate, so the set is exact.  Samples found inside one
 * circle are stamped so that overlapping circles report them once.
 */
#include "delaunay/dt_internal.h"
#include "voroterra/sibson.h"
#include "common/alloc.h"
#include "common/sort.h"
#include "interp/disk.h"
#include "interp/samples_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct vt_samples {
    struct vt_allocator al;
    size_t n;
    int grid;
    uint32_t w, h;       /* grid */
    uint32_t sx, sy;     /* grid: sample (c, r) lies at lattice (c*sx, r*sy) */
    double *xy;          /* scattered [2n] */
    double bx0, by0, bs; /* bucket grid origin and size */
    size_t gw, gh;
    uint32_t *bstart, *bidx;
    uint32_t *owner;
    uint16_t *mark; /* per sample: its class (bits 0-1, CLS_*: cls_of), and the */
    uint32_t epoch; /* update (bits 4-15, modulo MARK_EPOCHS) that owner-checked
                              (bit 2) or reported (bit 3) it */
    uint32_t *changed, *moved, *prev;
    size_t nchanged, nmoved, cap_changed, cap_moved, cap_prev;
    uint32_t *sortbuf; /* radix-sort scratch for `changed` */
    size_t cap_sortbuf;
    uint32_t *xtra; /* grids: this update's reports outside the star's rows */
    size_t nxtra, cap_xtra;
    void (*row_hook)(void *ctx, const uint32_t *ks, size_t n); /* vt__samples_set_row_hook */
    void *row_ctx;
    struct vt__disk *disks; /* grids: scratch of the star's circles */
    int64_t *spans;         /* and of their column ranges on one row */
    size_t cap_disks, cap_spans;
};

void vt_samples_destroy(vt_samples *S)
{
    struct vt_allocator al;
    if (!S)
        return;
    al = S->al;
    vt__free(&al, S->xy);
    vt__free(&al, S->bstart);
    vt__free(&al, S->bidx);
    vt__free(&al, S->owner);
    vt__free(&al, S->mark);
    vt__free(&al, S->changed);
    vt__free(&al, S->xtra);
    vt__free(&al, S->sortbuf);
    vt__free(&al, S->disks);
    vt__free(&al, S->spans);
    vt__free(&al, S->moved);
    vt__free(&al, S->prev);
    vt__free(&al, S);
}

size_t vt_samples_count(const vt_samples *S)
{
    return S ? S->n : 0;
}

uint32_t vt_samples_owner(const vt_samples *S, size_t i)
{
    return S && i < S->n ? S->owner[i] : VT_NO_SITE;
}

void vt_samples_position(const vt_samples *S, size_t i, double *x, double *y)
{
    if (S->grid) {
        *x = (double)(i % S->w) * S->sx;
        *y = (double)(i / S->w) * S->sy;
    } else {
        *x = S->xy[2 * i];
        *y = S->xy[2 * i + 1];
    }
}

static int alloc_common(const vt_delaunay *dt, size_t n, const uint8_t *valid,
                        const struct vt_allocator *alloc, vt_samples **out)
{
    struct vt_allocator al;
    vt_samples *S;
    size_t k;
    if (!dt || !out)
        return VT_E_INVALID;
    *out = NULL;
    if (!dt->is2d)
        return VT_E_DEGENERATE;
    if (n >= UINT32_MAX)
        return VT_E_INVALID;
    vt__allocator_init(&al, alloc);
    S = vt__alloc(&al, sizeof *S);
    if (!S)
        return VT_E_NOMEM;
    memset(S, 0, sizeof *S);
    S->al = al;
    S->n = n;
    S->owner = vt__alloc(&al, (n + 1) * sizeof *S->owner);
    S->mark = vt__alloc(&al, (n + 1) * sizeof *S->mark);
    if (!S->owner || !S->mark) {
        vt_samples_destroy(S);
        return VT_E_NOMEM;
    }
    vt__prefault(&al, S->owner, (n + 1) * sizeof *S->owner);
    vt__prefault(&al, S->mark, (n + 1) * sizeof *S->mark);
    memset(S->mark, 0, (n + 1) * sizeof *S->mark);
    for (k = 0; valid && k < n; k++) /* the no-data mask, kept as a class (no copy) */
        if (!valid[k])
            S->mark[k] = VT__CLS_NODATA;
    *out = S;
    return VT_OK;
}

enum {
    CLS_INSIDE = VT__CLS_INSIDE,
    CLS_HULL = VT__CLS_HULL,
    CLS_OUTSIDE = VT__CLS_OUTSIDE,
    CLS_NODATA = VT__CLS_NODATA
};

static inline int cls_of(const vt_samples *S, size_t k)
{
    return S->mark[k] & VT__CLS_MASK;
}

static inline void set_cls(vt_samples *S, size_t k, int c)
{
    S->mark[k] = (uint16_t)((S->mark[k] & ~VT__CLS_MASK) | (unsigned)c);
}

static int is_valid(const vt_samples *S, size_t k)
{
    return cls_of(S, k) != CLS_NODATA;
}

/* Inside the hull, on its boundary (where Sibson is the 1-D limit along the hull
 * edge), or outside.  *t is the walk's start and receives its end. */
static int classify(const vt_delaunay *dt, double x, double y, int32_t *t)
{
    const uint32_t *v;
    int j;
    int32_t u = vt__locate_q(dt, x, y, *t);
    if (u < 0 || vt__tri_is_inf(dt, u))
        return CLS_OUTSIDE;
    *t = u;
    v = dt->tri[u].v;
    for (j = 0; j < 3; j++) /* at a site the value is the site's, whatever the walk found */
        if (dt->pts[v[j]].x == x && dt->pts[v[j]].y == y)
            return CLS_INSIDE;
    for (j = 0; j < 3; j++)
        if (vt__tri_is_inf(dt, vt__tri_of(vt__twin(dt, 4 * u + j))) &&
            vt__orient2d_q(dt->pts[v[j]], dt->pts[v[(j + 1) % 3]], x, y) == 0)
            return CLS_HULL;
    return CLS_INSIDE;
}

/* Few sites - a hierarchy's first level - owners and classes directly: every sample
 * against every site (nearest, ties to the smaller lattice key: the canonical owner of
 * vt_delaunay_nearest) and every hull edge (strictly right of one: outside; on one,
 * not at a site: on the hull), exact predicates, no walks. */
#define FEW_SITES 16

struct few {
    struct vt__pt he[2 * FEW_SITES + 2]; /* the hull edges, CCW */
    size_t nh;
};

static void few_hull(const vt_delaunay *dt, struct few *fw)
{
    size_t t;
    fw->nh = 0;
    for (t = 0; t < dt->ntri; t++) {
        const uint32_t *v = dt->tri[t].v;
        int j;
        if (vt__tri_is_inf(dt, (int32_t)t))
            continue;
        for (j = 0; j < 3 && fw->nh < FEW_SITES + 1; j++)
            if (vt__tri_is_inf(dt, vt__tri_of(vt__twin(dt, (int32_t)(4 * t) + j)))) {
                fw->he[2 * fw->nh] = dt->pts[v[j]];
                fw->he[2 * fw->nh + 1] = dt->pts[v[(j + 1) % 3]];
                fw->nh++;
            }
    }
}

static void few_sample(const vt_delaunay *dt, const struct few *fw, double x, double y,
                       uint32_t *owner, uint8_t *cls)
{
    uint32_t best = 0, k;
    int out = 0, on = 0, at = dt->pts[0].x == x && dt->pts[0].y == y;
    size_t j;
    for (k = 1; k < dt->npts; k++) {
        int c = vt__closer_q(dt->pts[k], dt->pts[best], x, y);
        if (c < 0 || (c == 0 && vt__pt_less(dt->pts[k], dt->pts[best])))
            best = k;
        at |= dt->pts[k].x == x && dt->pts[k].y == y;
    }
    for (j = 0; j < fw->nh && !out; j++) {
        int o = vt__orient2d_q(fw->he[2 * j], fw->he[2 * j + 1], x, y);
        out = o < 0, on |= o == 0;
    }
    *owner = best;
    *cls = (uint8_t)(out ? CLS_OUTSIDE : on && !at ? CLS_HULL : CLS_INSIDE);
}

/* Owners and classes of all samples, in index order: directly over few sites, else by
 * walks each starting where the previous one ended. */
static int init_all(vt_samples *S, const vt_delaunay *dt)
{
    uint32_t hint = VT_NO_SITE;
    int32_t t = -1;
    size_t i;
    struct few fw;
    int few = dt->npts <= FEW_SITES;
    if (few)
        few_hull(dt, &fw);
    for (i = 0; i < S->n; i++) {
        double x, y;
        int r;
        S->owner[i] = VT_NO_SITE;
        if (!is_valid(S, i))
            continue;
        vt_samples_position(S, i, &x, &y);
        if (few) {
            uint8_t c;
            few_sample(dt, &fw, x, y, &S->owner[i], &c);
            set_cls(S, i, c);
            continue;
        }
        if ((r = vt_delaunay_nearest(dt, x, y, hint, &S->owner[i])) != VT_OK)
            return r;
        hint = S->owner[i];
        set_cls(S, i, classify(dt, x, y, &t));
    }
    return VT_OK;
}

int vt_samples_create_grid(const vt_delaunay *dt, uint32_t w, uint32_t h, const uint8_t *valid,
                           const struct vt_allocator *alloc, vt_samples **out)
{
    return vt_samples_create_grid_scaled(dt, w, h, 1, 1, valid, alloc, out);
}

int vt_samples_create_grid_scaled(const vt_delaunay *dt, uint32_t w, uint32_t h, uint32_t sx,
                                  uint32_t sy, const uint8_t *valid,
                                  const struct vt_allocator *alloc, vt_samples **out)
{
    vt_samples *S;
    int r;
    if (w == 0 || h == 0 || sx == 0 || sy == 0 || (uint64_t)w * h >= UINT32_MAX ||
        (uint64_t)(w - 1) * sx > VT_COORD_MAX || (uint64_t)(h - 1) * sy > VT_COORD_MAX)
        return VT_E_INVALID;
    if ((r = alloc_common(dt, (size_t)w * h, valid, alloc, &S)) != VT_OK)
        return r;
    S->grid = 1, S->w = w, S->h = h, S->sx = sx, S->sy = sy;
    if ((r = init_all(S, dt)) != VT_OK) {
        vt_samples_destroy(S);
        return r;
    }
    *out = S;
    return VT_OK;
}

int vt_samples_create(const vt_delaunay *dt, size_t n, const double *xy, const uint8_t *valid,
                      const struct vt_allocator *alloc, vt_samples **out)
{
    vt_samples *S;
    double minx, miny, maxx, maxy, area;
    size_t i, nb, pass;
    int r;
    if (!xy && n)
        return VT_E_INVALID;
    for (i = 0; i < n; i++) {
        double x = xy[2 * i], y = xy[2 * i + 1];
        if ((r = vt__query_check(&x, &y)) != VT_OK)
            return r;
    }
    if ((r = alloc_common(dt, n, valid, alloc, &S)) != VT_OK)
        return r;
    S->xy = vt__alloc(&S->al, (2 * n + 1) * sizeof *S->xy);
    if (!S->xy)
        goto nomem;
    for (i = 0; i < 2 * n; i++)
        S->xy[i] = vt__query_coord(xy[i]);
    minx = maxx = n ? S->xy[0] : 0;
    miny = maxy = n ? S->xy[1] : 0;
    for (i = 1; i < n; i++) {
        minx = fmin(minx, S->xy[2 * i]), maxx = fmax(maxx, S->xy[2 * i]);
        miny = fmin(miny, S->xy[2 * i + 1]), maxy = fmax(maxy, S->xy[2 * i + 1]);
    }
    /* about two samples per bucket, at most ~4M buckets */
    area = (maxx - minx) * (maxy - miny);
    S->bs = sqrt(2.0 * (area > 0 ? area : 1.0) / (double)(n ? n : 1));
    if (!(S->bs > 0))
        S->bs = 1;
    while (((maxx - minx) / S->bs + 1) * ((maxy - miny) / S->bs + 1) > 4e6)
        S->bs *= 2;
    S->bx0 = minx, S->by0 = miny;
    S->gw = (size_t)((maxx - minx) / S->bs) + 1;
    S->gh = (size_t)((maxy - miny) / S->bs) + 1;
    nb = S->gw * S->gh;
    S->bstart = vt__alloc(&S->al, (nb + 1) * sizeof *S->bstart);
    S->bidx = vt__alloc(&S->al, (n + 1) * sizeof *S->bidx);
    if (!S->bstart || !S->bidx)
        goto nomem;
    memset(S->bstart, 0, (nb + 1) * sizeof *S->bstart);
    for (pass = 0; pass < 2; pass++) {
        for (i = 0; i < n; i++) {
            size_t bx, by, b;
            if (!is_valid(S, i))
                continue; /* no-data samples are never reported */
            bx = (size_t)((S->xy[2 * i] - minx) / S->bs);
            by = (size_t)((S->xy[2 * i + 1] - miny) / S->bs);
            b = (by < S->gh ? by : S->gh - 1) * S->gw + (bx < S->gw ? bx : S->gw - 1);
            if (pass == 0)
                S->bstart[b + 1]++;
            else
                S->bidx[S->bstart[b]++] = (uint32_t)i;
        }
        if (pass == 0) {
            for (i = 0; i < nb; i++)
                S->bstart[i + 1] += S->bstart[i];
        } else {
            for (i = nb; i > 0; i--)
                S->bstart[i] = S->bstart[i - 1];
            S->bstart[0] = 0;
        }
    }
    if ((r = init_all(S, dt)) != VT_OK) {
        vt_samples_destroy(S);
        return r;
    }
    *out = S;
    return VT_OK;
nomem:
    vt_samples_destroy(S);
    return VT_E_NOMEM;
}

/* Bounding box of the circumcircle of lattice triangle (a, b, c), padded. */
static void circle_box(struct vt__pt a, struct vt__pt b, struct vt__pt c, double box[4])
{
    struct vt__disk d;
    double pad;
    vt__disk_init(&d, a, b, c);
    pad = 1e-9 * (d.rad + fabs(d.ox) + fabs(d.oy)) + 1e-9;
    box[0] = d.cx - d.rad - pad, box[1] = d.cy - d.rad - pad;
    box[2] = d.cx + d.rad + pad, box[3] = d.cy + d.rad + pad;
}

static int push(const struct vt_allocator *al, uint32_t **arr, size_t *n, size_t *cap, uint32_t v)
{
    if (*n == *cap) {
        int r = vt__grow(al, (void **)arr, cap, *n + 1, sizeof **arr);
        if (r != VT_OK)
            return r;
    }
    (*arr)[(*n)++] = v;
    return VT_OK;
}

/* 12 bits of epoch in a sample's 2-byte word, beside its class: the marks are cleared
 * once every 4095 updates (one pass over 2 bytes per sample, the classes kept), 3 bytes
 * per sample less than a 4-byte stamp and a class byte. */
#define MARK_SEEN 4u
#define MARK_REP 8u
#define MARK_SHIFT 4
#define MARK_EPOCHS (1u << 12)

/* Flag f of sample k set in this update? */
static inline int marked(const vt_samples *S, uint32_t k, uint32_t f)
{
    return (S->mark[k] >> MARK_SHIFT) == S->epoch && (S->mark[k] & f);
}

static inline void set_mark(vt_samples *S, uint32_t k, uint32_t f)
{
    uint32_t m = S->mark[k];
    uint32_t base = (m >> MARK_SHIFT) == S->epoch ? m : (m & VT__CLS_MASK) | S->epoch << MARK_SHIFT;
    S->mark[k] = (uint16_t)(base | f);
}

/* Report sample k as changed (once per update). */
static int report(vt_samples *S, uint32_t k)
{
    int r;
    if (marked(S, k, MARK_REP))
        return VT_OK;
    set_mark(S, k, MARK_REP);
    if (S->grid && (r = push(&S->al, &S->xtra, &S->nxtra, &S->cap_xtra, k)) != VT_OK)
        return r; /* (grid_star reports inline: everything else is an extra) */
    return push(&S->al, &S->changed, &S->nchanged, &S->cap_changed, k);
}

/* Owner check of sample k against the new site: once per update when `stamp`
 * (the circle scans), unconditionally otherwise (the full pass after the hull grew,
 * which must not hide the samples from the circle scans that follow). */
static int owner_check(vt_samples *S, const vt_delaunay *dt, uint32_t site, uint32_t k, int stamp)
{
    uint32_t o = S->owner[k];
    double qx, qy;
    int c, r;
    if (stamp) {
        if (marked(S, k, MARK_SEEN))
            return VT_OK;
        set_mark(S, k, MARK_SEEN);
    }
    if (o == site)
        return VT_OK;
    vt_samples_position(S, k, &qx, &qy);
    c = vt__closer_q(dt->pts[site], dt->pts[o], qx, qy);
    if (c < 0 || (c == 0 && vt__pt_less(dt->pts[site], dt->pts[o]))) {
        size_t n = S->nmoved;
        if ((r = push(&S->al, &S->moved, &n, &S->cap_moved, k)) != VT_OK)
            return r;
        n = S->nmoved;
        if ((r = push(&S->al, &S->prev, &n, &S->cap_prev, o)) != VT_OK)
            return r;
        S->nmoved = n;
        S->owner[k] = site;
    }
    return VT_OK;
}

/* Visit the samples whose positions lie in box[4] (xmin, ymin, xmax, ymax):
 * fn(S, dt, site, v, k) for each. */
typedef int (*visit_fn)(vt_samples *S, const vt_delaunay *dt, uint32_t site, const uint32_t v[3],
                        uint32_t k);

static int visit_box(vt_samples *S, const vt_delaunay *dt, uint32_t site, const uint32_t v[3],
                     const double box[4], visit_fn fn)
{
    int r;
    if (S->grid) {
        double x0 = ceil(box[0]), y0 = ceil(box[1]), x1 = floor(box[2]), y1 = floor(box[3]);
        if (S->sx != 1 || S->sy != 1) {
            /* box in columns and rows; one more on each side absorbs the divisions'
             * rounding (the visitor's exact test decides) */
            x0 = ceil(box[0] / S->sx) - 1, x1 = floor(box[2] / S->sx) + 1;
            y0 = ceil(box[1] / S->sy) - 1, y1 = floor(box[3] / S->sy) + 1;
        }
        size_t cx0, cx1, ry0, ry1, row, col;
        if (x1 < 0 || y1 < 0 || x0 > (double)(S->w - 1) || y0 > (double)(S->h - 1))
            return VT_OK;
        cx0 = x0 < 0 ? 0 : (size_t)x0, ry0 = y0 < 0 ? 0 : (size_t)y0;
        cx1 = x1 > (double)(S->w - 1) ? S->w - 1 : (size_t)x1;
        ry1 = y1 > (double)(S->h - 1) ? S->h - 1 : (size_t)y1;
        for (row = ry0; row <= ry1; row++)
            for (col = cx0; col <= cx1; col++) {
                size_t k = row * S->w + col;
                if (is_valid(S, k) && (r = fn(S, dt, site, v, (uint32_t)k)) != VT_OK)
                    return r;
            }
    } else {
        double fx0 = floor((box[0] - S->bx0) / S->bs), fy0 = floor((box[1] - S->by0) / S->bs);
        double fx1 = floor((box[2] - S->bx0) / S->bs), fy1 = floor((box[3] - S->by0) / S->bs);
        size_t bx0, bx1, by0, by1, bx, by;
        if (fx1 < 0 || fy1 < 0 || fx0 > (double)(S->gw - 1) || fy0 > (double)(S->gh - 1))
            return VT_OK;
        bx0 = fx0 < 0 ? 0 : (size_t)fx0, by0 = fy0 < 0 ? 0 : (size_t)fy0;
        bx1 = fx1 > (double)(S->gw - 1) ? S->gw - 1 : (size_t)fx1;
        by1 = fy1 > (double)(S->gh - 1) ? S->gh - 1 : (size_t)fy1;
        for (by = by0; by <= by1; by++)
            for (bx = bx0; bx <= bx1; bx++) {
                size_t bkt = by * S->gw + bx, j;
                for (j = S->bstart[bkt]; j < S->bstart[bkt + 1]; j++) {
                    uint32_t k = S->bidx[j];
                    double qx = S->xy[2 * k], qy = S->xy[2 * k + 1];
                    if (qx < box[0] || qx > box[2] || qy < box[1] || qy > box[3])
                        continue;
                    if ((r = fn(S, dt, site, v, k)) != VT_OK)
                        return r;
                }
            }
    }
    return VT_OK;
}

/* (a) strictly inside the circumcircle of created triangle v: the new site is a
 * natural neighbour, so an interior sample's value changes; any sample's owner may.
 * Scattered samples are tested one by one (in_circle_fn), grids row by row
 * (grid_star). */
static int check_owner(vt_samples *S, const vt_delaunay *dt, uint32_t site, uint32_t k)
{
    return owner_check(S, dt, site, k, 1);
}

static int in_circle_fn(vt_samples *S, const vt_delaunay *dt, uint32_t site, const uint32_t v[3],
                        uint32_t k)
{
    double qx, qy;
    int r;
    if (marked(S, k, MARK_SEEN))
        return VT_OK; /* already found inside an earlier created circle */
    vt_samples_position(S, k, &qx, &qy);
    if (vt__incircle_q(dt->pts[v[0]], dt->pts[v[1]], dt->pts[v[2]], qx, qy) <= 0)
        return VT_OK;
    if (cls_of(S, k) == CLS_INSIDE && (r = report(S, k)) != VT_OK)
        return r;
    return check_owner(S, dt, site, k);
}

/* (a) for grids, all the star's circles row by row: on each row the columns strictly
 * inside each circle come exact from disk.h, and their union is walked in ascending
 * order - no per-sample incircle test, each sample once, and the changed list comes
 * out sorted.  Owners can only change inside the new site's Voronoi cell, whose
 * vertices are the circumcentres of its triangles (unbounded for a hull site). */
static int grid_star(vt_samples *S, const vt_delaunay *dt, uint32_t site)
{
    int64_t r0 = INT64_MAX, r1 = INT64_MIN, row, lo, hi;
    double vx0 = INFINITY, vy0 = INFINITY, vx1 = -INFINITY, vy1 = -INFINITY;
    size_t nd = 0, i, j;
    int32_t e0, e;
    int r, hull = 0;
    e0 = e = dt->vedge[site];
    do {
        const uint32_t *v = dt->tri[vt__tri_of(e)].v;
        if (v[0] == VT__INF || v[1] == VT__INF || v[2] == VT__INF) {
            hull = 1;
        } else {
            struct vt__disk *d;
            int64_t a, b;
            if ((r = vt__grow(&S->al, (void **)&S->disks, &S->cap_disks, nd + 1,
                              sizeof *S->disks)) != VT_OK ||
                (r = vt__grow(&S->al, (void **)&S->spans, &S->cap_spans, 2 * (nd + 1),
                              sizeof *S->spans)) != VT_OK)
                return r;
            d = &S->disks[nd++];
            vt__disk_init(d, dt->pts[v[0]], dt->pts[v[1]], dt->pts[v[2]]);
            vt__disk_rows(d, S->sy, &a, &b);
            r0 = a < r0 ? a : r0, r1 = b > r1 ? b : r1;
            vx0 = d->cx < vx0 ? d->cx : vx0, vx1 = d->cx > vx1 ? d->cx : vx1;
            vy0 = d->cy < vy0 ? d->cy : vy0, vy1 = d->cy > vy1 ? d->cy : vy1;
        }
        e = vt__he_rot_ccw(dt, e);
    } while (e != e0);
    if (hull) {
        vx0 = vy0 = -INFINITY, vx1 = vy1 = INFINITY;
    } else { /* far more than the centres' rounding */
        double m = 1e-9 * (fabs(vx0) + fabs(vx1) + fabs(vy0) + fabs(vy1)) + 1;
        vx0 -= m, vy0 -= m, vx1 += m, vy1 += m;
    }
    r0 = r0 < 0 ? 0 : r0, r1 = r1 > (int64_t)S->h - 1 ? (int64_t)S->h - 1 : r1;
    for (row = r0; row <= r1; row++) {
        int64_t *sp = S->spans, next = 0;
        size_t ns = 0, first = S->nchanged;
        double y = (double)row * S->sy;
        int owners = y >= vy0 && y <= vy1;
        for (i = 0; i < nd; i++) {
            vt__disk_cols(&S->disks[i], row * S->sy, S->sx, 0, (int64_t)S->w - 1, &lo, &hi);
            if (lo > hi)
                continue;
            for (j = ns; j > 0 && sp[2 * (j - 1)] > lo; j--) /* insertion by lo */
                sp[2 * j] = sp[2 * (j - 1)], sp[2 * j + 1] = sp[2 * (j - 1) + 1];
            sp[2 * j] = lo, sp[2 * j + 1] = hi;
            ns++;
        }
        if (ns > 0) {          /* room for the whole row: reports below are plain stores */
            int64_t width = 0; /* the union spans sp[0] .. the largest hi of any span */
            for (i = 0; i < ns; i++)
                width = sp[2 * i + 1] - sp[0] + 1 > width ? sp[2 * i + 1] - sp[0] + 1 : width;
            if ((r = vt__grow(&S->al, (void **)&S->changed, &S->cap_changed,
                              S->nchanged + (size_t)width, sizeof *S->changed)) != VT_OK)
                return r;
        }
        for (i = 0; i < ns; i++) {
            int64_t c = sp[2 * i] > next ? sp[2 * i] : next;
            for (; c <= sp[2 * i + 1]; c++) {
                uint32_t k = (uint32_t)(row * S->w + c);
                if (cls_of(S, k) == CLS_INSIDE && !marked(S, k, MARK_REP)) { /* report(), inline */
                    set_mark(S, k, MARK_REP);
                    S->changed[S->nchanged++] = k;
                }
                if (owners && is_valid(S, k)) {
                    double x = (double)c * S->sx;
                    if (x >= vx0 && x <= vx1 && (r = check_owner(S, dt, site, k)) != VT_OK)
                        return r;
                }
            }
            next = c > next ? c : next;
        }
        if (S->row_hook && S->nchanged > first)
            S->row_hook(S->row_ctx, S->changed + first, S->nchanged - first);
    }
    return VT_OK;
}

/* (b) on the open segment v[0]-v[1] of a created hull edge: the 1-D value changes. */
static int on_segment_fn(vt_samples *S, const vt_delaunay *dt, uint32_t site, const uint32_t v[3],
                         uint32_t k)
{
    struct vt__pt a = dt->pts[v[0]], b = dt->pts[v[1]];
    double qx, qy;
    (void)site;
    vt_samples_position(S, k, &qx, &qy);
    if (vt__orient2d_q(a, b, qx, qy) != 0)
        return VT_OK;
    /* Collinear, so q = a + t (b - a): both terms of each dot product below have the
     * sign of t (resp. 1 - t), and rounding cannot flip the sign of a sum of terms of
     * one sign - the test is exact. */
    if (!((qx - a.x) * ((double)b.x - a.x) + (qy - a.y) * ((double)b.y - a.y) > 0 &&
          (b.x - qx) * ((double)b.x - a.x) + (b.y - qy) * ((double)b.y - a.y) > 0))
        return VT_OK;
    set_cls(S, k, CLS_HULL);
    return report(S, k);
}

/* (c) exactly at the new site: the value becomes the site's own. */
static int at_site_fn(vt_samples *S, const vt_delaunay *dt, uint32_t site, const uint32_t v[3],
                      uint32_t k)
{
    double qx, qy;
    int r;
    (void)v;
    vt_samples_position(S, k, &qx, &qy);
    if (qx != dt->pts[site].x || qy != dt->pts[site].y)
        return VT_OK;
    set_cls(S, k, CLS_INSIDE); /* at a site: the class classify() gives, whatever the walk */
    if ((r = report(S, k)) != VT_OK)
        return r;
    return check_owner(S, dt, site, k);
}

/* Sort the changed list ascending (sample order keeps the caller's evaluations
 * coherent, and makes its sums independent of the visiting order).  The keys are
 * distinct sample indices below S->n: an LSD radix sort on 11-bit digits, as many as
 * n needs (two up to 2^22 samples); insertion sort for short lists. */
static int sort_changed(vt_samples *S, size_t sorted)
{
    uint32_t *a = S->changed;
    size_t n = S->nchanged, i;
    int r;
    if (n - sorted <= 16) {
        /* a sorted prefix (the grid's rows) and a few more (hull edges, the site):
         * binary insertion of the few */
        for (i = sorted; i < n; i++) {
            uint32_t x = a[i];
            size_t lo = 0, hi = i;
            while (lo < hi) {
                size_t mid = (lo + hi) / 2;
                if (a[mid] < x)
                    lo = mid + 1;
                else
                    hi = mid;
            }
            memmove(a + lo + 1, a + lo, (i - lo) * sizeof *a);
            a[lo] = x;
        }
        return VT_OK;
    }
    if ((r = vt__grow(&S->al, (void **)&S->sortbuf, &S->cap_sortbuf, n, sizeof *S->sortbuf)) !=
        VT_OK)
        return r;
    a = vt__sort_u32(S->changed, S->sortbuf, n, S->n);
    if (a != S->changed) { /* an odd number of passes: the result is in the scratch */
        S->sortbuf = S->changed, S->changed = a;
        i = S->cap_sortbuf, S->cap_sortbuf = S->cap_changed, S->cap_changed = i;
    }
    return VT_OK;
}

int vt_samples_update(vt_samples *S, const vt_delaunay *dt, uint32_t site, const uint32_t **changed,
                      size_t *nchanged, const uint32_t **moved, const uint32_t **prev,
                      size_t *nmoved)
{
    int32_t e0, e;
    size_t k, sorted = 0;
    int r;
    double box[4];
    const uint32_t none[3] = { 0, 0, 0 };

    if (!S || !dt || site >= dt->npts || dt->vedge[site] < 0)
        return VT_E_INVALID;
    S->nchanged = S->nmoved = S->nxtra = 0;
    if (++S->epoch == MARK_EPOCHS) {
        for (k = 0; k <= S->n; k++)
            S->mark[k] &= VT__CLS_MASK;
        S->epoch = 1;
    }
    if (dt->last_kind == 2) {
        /* The hull grew: classes and owners may change anywhere outside the old
         * hull, which no bounded scan covers.  Re-examine every sample (the encoder
         * never inserts outside the hull of its first level). */
        int32_t t = -1;
        for (k = 0; k < S->n; k++) {
            double x, y;
            int c;
            if (!is_valid(S, k))
                continue;
            vt_samples_position(S, k, &x, &y);
            c = classify(dt, x, y, &t);
            if (c != cls_of(S, k) && c != CLS_OUTSIDE && (r = report(S, (uint32_t)k)) != VT_OK)
                return r;
            set_cls(S, k, c);
            if ((r = owner_check(S, dt, site, (uint32_t)k, 0)) != VT_OK)
                return r;
        }
    }
    /* Created triangles: the star of the new site. */
    if (S->grid) {
        size_t before = S->nchanged;
        if ((r = grid_star(S, dt, site)) != VT_OK)
            return r;
        if (before == 0)
            sorted = S->nchanged;
    }
    e0 = e = dt->vedge[site];
    do {
        const uint32_t *v = dt->tri[vt__tri_of(e)].v;
        if (v[0] != VT__INF && v[1] != VT__INF && v[2] != VT__INF) {
            if (!S->grid) {
                circle_box(dt->pts[v[0]], dt->pts[v[1]], dt->pts[v[2]], box);
                if ((r = visit_box(S, dt, site, v, box, in_circle_fn)) != VT_OK)
                    return r;
            }
        } else {
            /* a created hull edge: the finite edge of this infinite triangle */
            int j = v[0] == VT__INF ? 0 : v[1] == VT__INF ? 1 : 2;
            uint32_t seg[3];
            struct vt__pt a, b;
            seg[0] = v[(j + 1) % 3], seg[1] = v[(j + 2) % 3], seg[2] = VT__INF;
            a = dt->pts[seg[0]], b = dt->pts[seg[1]];
            box[0] = a.x < b.x ? a.x : b.x, box[2] = a.x < b.x ? b.x : a.x;
            box[1] = a.y < b.y ? a.y : b.y, box[3] = a.y < b.y ? b.y : a.y;
            if ((r = visit_box(S, dt, site, seg, box, on_segment_fn)) != VT_OK)
                return r;
        }
        e = vt__he_rot_ccw(dt, e);
    } while (e != e0);
    box[0] = box[2] = dt->pts[site].x;
    box[1] = box[3] = dt->pts[site].y;
    if ((r = visit_box(S, dt, site, none, box, at_site_fn)) != VT_OK)
        return r;

    if ((r = sort_changed(S, sorted)) != VT_OK)
        return r;
    if (changed)
        *changed = S->changed;
    if (nchanged)
        *nchanged = S->nchanged;
    if (moved)
        *moved = S->moved;
    if (prev)
        *prev = S->prev;
    if (nmoved)
        *nmoved = S->nmoved;
    return VT_OK;
}

const uint32_t *vt__samples_owners(const vt_samples *S)
{
    return S->owner;
}

const uint16_t *vt__samples_classes(const vt_samples *S)
{
    return S->mark;
}

void vt__samples_set_row_hook(vt_samples *S, void (*hook)(void *ctx, const uint32_t *ks, size_t n),
                              void *ctx)
{
    S->row_hook = hook, S->row_ctx = ctx;
}

void vt__samples_release_scratch(vt_samples *S, size_t keep)
{
    vt__release(&S->al, S->changed, keep * sizeof *S->changed, S->cap_changed * sizeof *S->changed);
    vt__release(&S->al, S->sortbuf, keep * sizeof *S->sortbuf, S->cap_sortbuf * sizeof *S->sortbuf);
    vt__release(&S->al, S->moved, keep * sizeof *S->moved, S->cap_moved * sizeof *S->moved);
    vt__release(&S->al, S->prev, keep * sizeof *S->prev, S->cap_prev * sizeof *S->prev);
    vt__release(&S->al, S->xtra, keep * sizeof *S->xtra, S->cap_xtra * sizeof *S->xtra);
}

const uint32_t *vt__samples_extras(const vt_samples *S, size_t *n)
{
    *n = S->nxtra;
    return S->xtra;
}
