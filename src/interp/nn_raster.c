/*
 * nn_raster.c - Sibson values of a whole change set by local terms.
 *
 * The canonical evaluation (sibson.c) finds each query's cavity and walks it; after
 * an insertion the encoder re-evaluates every sample inside the new site's
 * circumcircles that way, ~30 times per sample on the way to 1000 tiles.  Here the
 * same areas are regrouped so that every term belongs to one triangle or one edge of
 * the triangulation and can be added to all the samples it concerns, row by row,
 * without any per-sample search.
 *
 * Decomposition.  Let C(q) be q's conflict triangles (circumcircle strictly contains
 * q).  The area q's new cell takes from site k is the polygon
 *     g_first, o_1, ..., o_m, g_last
 * (sibson.c): o_j the circumcentres of the conflict triangles around k, g the
 * circumcentres of q with the two cavity boundary edges at k.  Consecutive vertices
 * o_j, o_(j+1) lie on the bisector of k and the neighbour u_j they share, and so does
 * the edge midpoint M(k, u_j); g_first, o_1 and M(k, u_0) lie on one bisector too, as
 * do o_m, g_last, M(k, u_m), and g_last, g_first and the midpoint F of q and k lie on
 * the bisector of q and k.  Inserting those collinear points changes no signed area;
 * with the shoelace formula taken around k, the polygon's area splits into
 *   - per conflict triangle t = (v0, v1, v2) and vertex k = v_i: the signed "kite"
 *     (v_i, M(v_i, v_(i+1)), o_t, M(v_i, v_(i+2))), = (o_t - v_i) x (v_(i+2) - v_(i+1)) / 4,
 *     independent of q;
 *   - per cavity boundary edge a -> b (its conflict triangle on the left, the
 *     neighbour across it not in conflict) with A = a - q, B = b - q, X = A x B > 0:
 *     to a:  (|B|^2 A.(A - B) / 2X - X) / 4,   to b:  (|A|^2 B.(B - A) / 2X - X) / 4.
 * So Sibson's value is N/D with D = sum of all terms (q's cell area) and N the same
 * sum weighted by the site values.  An edge a -> b of triangle t is a boundary edge
 * for exactly the q in disk(t) minus disk(t's neighbour), the neighbour's disk being
 * empty for a hull edge (q is inside the hull).  Unlike Watson's formula no term ever
 * involves an interior edge, so q on a triangulation edge - the normal case on grids
 * - divides by nothing small.
 *
 * The rows.  The triangles whose circles can meet the change set are collected by a
 * search from the new site's star (each sample's conflict set is connected, holds a
 * star triangle and only triangles whose circle contains the sample).  On each row,
 * a circle covers a contiguous range of columns: found in double precision with a
 * margin far above the rounding, the few columns inside the margin decided by the
 * exact integer incircle test.  Terms are added triangle by triangle in the order of
 * their slots in the triangulation (the collected set is a superset of the triangles
 * that matter, whose shape depends on the search's filter; sorted, the triangles that
 * matter to a sample keep the same relative order whatever else was collected), so a
 * value is a deterministic function of the triangulation, the inserted site and the
 * sample - not of the filter, nor of how the rows are split.
 */
#include "interp/nn_raster.h"

#include <math.h>
#include <string.h>

#include "common/alloc.h"
#include "common/sort.h"
#include "delaunay/dt_internal.h"
#include "interp/disk.h"

/* The two innermost loops are compiled twice, for AVX2 (4 lanes) and the baseline
 * (SSE2, 2 lanes), and picked at load time.  Same IEEE operations in the same order
 * (no FMA: -ffp-contract=off and no "fma" target), so the same bits either way. */
#if defined(__x86_64__) && defined(__linux__) && defined(__has_attribute)
#if __has_attribute(target_clones)
#define VT__VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#endif
#endif
#ifndef VT__VECTOR_CLONES
#define VT__VECTOR_CLONES
#endif

struct ent {
    int32_t t;
    int32_t nb[3]; /* entry across edge i (v[i] -> v[i+1]), or -1: no circle to subtract */
    uint32_t v[3]; /* CCW vertices (their positions: d.v) */
    double f[3];   /* their values relative to fref */
    struct vt__disk d;
    double wn, wd;    /* the triangle's kites: value-weighted (relative to fref), plain */
    int64_t rlo, rhi; /* rows the circle can touch */
    double xlo, xhi;  /* lattice x it can touch (padded far beyond rounding) */
};

/* Triangle slot t was examined by the current search; idx: its entry, or UINT32_MAX
 * (filtered out).  A hash set instead of two arrays per triangle slot: 16 bytes per
 * site less, and a search's few dozen triangles stay in a few cache lines. */
struct mark {
    uint32_t t, idx, stamp;
};

/* One entry's columns on the row a worker is at. */
struct rowcols {
    int64_t lo, hi; /* inside columns, lo > hi when none */
    uint32_t stamp; /* the row they belong to */
};

struct run {
    int64_t c0, c1; /* columns c0..c1 */
    size_t p0;      /* position of column c0 in ks */
};

struct vt__nnr {
    struct vt_allocator al;
    const vt_delaunay *dt; /* set by vt__nnr_begin */
    struct vt__values values;
    double fref; /* the new site's value: terms are weighted by value - fref */
    uint32_t sx, sy, w;
    const uint32_t *ch; /* the whole change set, for the search's filter */
    size_t nch;
    double bx0, by0, bx1, by1; /* its bounding box, lattice units */
    double chxy[2 * 64];       /* small change sets: the samples' lattice positions */
    struct mark *mk;           /* the triangles this search examined: a hash set */
    uint32_t mk_bits, mk_n;    /* 2^bits buckets, members */
    uint32_t epoch;            /* a bucket is a member when its stamp is this */
    struct ent *e;             /* read only once collected: the workers share it */
    size_t ne, cap_e;
    struct ent *e2; /* scratch for the sort */
    size_t cap_e2;
    uint32_t *perm; /* [2 ne]: the slots and the sort's scratch */
    size_t cap_perm;
    unsigned nwork;
    struct work {
        struct rowcols *rc; /* [ne] */
        uint32_t *act;      /* [ne] the entries with columns on the current row */
        size_t cap_rc, cap_act;
        uint32_t rowstamp;
        double *acc; /* N[nacc] then D[nacc], per sample of the current call */
        size_t nacc, cap_acc;
        struct run *runs;
        size_t cap_runs;
    } wk[VT__NNR_MAX_WORKERS];
};

int vt__nnr_create(const struct vt_allocator *al, unsigned nworkers, struct vt__nnr **out)
{
    struct vt_allocator a;
    struct vt__nnr *r;
    vt__allocator_init(&a, al);
    *out = NULL;
    if (!(r = vt__alloc(&a, sizeof *r)))
        return VT_E_NOMEM;
    memset(r, 0, sizeof *r);
    r->al = a;
    r->nwork = nworkers < 1 ? 1 : nworkers > VT__NNR_MAX_WORKERS ? VT__NNR_MAX_WORKERS : nworkers;
    *out = r;
    return VT_OK;
}

void vt__nnr_destroy(struct vt__nnr *r)
{
    struct vt_allocator al;
    unsigned k;
    if (!r)
        return;
    al = r->al;
    vt__free(&al, r->mk);
    vt__free(&al, r->e);
    vt__free(&al, r->e2);
    vt__free(&al, r->perm);
    for (k = 0; k < VT__NNR_MAX_WORKERS; k++) {
        vt__free(&al, r->wk[k].rc);
        vt__free(&al, r->wk[k].act);
        vt__free(&al, r->wk[k].acc);
        vt__free(&al, r->wk[k].runs);
    }
    vt__free(&al, r);
}

/* Entry e of finite triangle t, whose disk is already in e->d: its kites, relative
 * values and rows. */
static void fill_rest(const struct vt__nnr *r, int32_t t, struct ent *e)
{
    const uint32_t *v = r->dt->tri[t].v;
    int k;
    e->t = t;
    e->wn = e->wd = 0;
    for (k = 0; k < 3; k++) {
        struct vt__pt pk = e->d.v[k], p1 = e->d.v[(k + 1) % 3], p2 = e->d.v[(k + 2) % 3];
        double cxk = ((double)e->d.a.x - pk.x) + e->d.ox, cyk = ((double)e->d.a.y - pk.y) + e->d.oy;
        double kite = 0.25 * (cxk * ((double)p2.y - p1.y) - cyk * ((double)p2.x - p1.x));
        e->v[k] = v[k];
        e->f[k] = vt__value(&r->values, v[k]) - r->fref;
        e->wd += kite;
        e->wn += e->f[k] * kite;
    }
    vt__disk_rows(&e->d, r->sy, &e->rlo, &e->rhi);
    e->xlo = e->d.cx - e->d.rad * (1 + 1e-9) - 1;
    e->xhi = e->d.cx + e->d.rad * (1 + 1e-9) + 1;
}

static uint32_t mark_hash(const struct vt__nnr *r, int32_t t)
{
    return ((uint32_t)t * 0x9E3779B1u) >> (32 - r->mk_bits);
}

/* The bucket of slot t if the current search examined it, else NULL. */
static struct mark *mark_find(const struct vt__nnr *r, int32_t t)
{
    uint32_t m = (1u << r->mk_bits) - 1, i = mark_hash(r, t);
    for (;; i = (i + 1) & m) {
        struct mark *b = &r->mk[i];
        if (b->stamp != r->epoch)
            return NULL;
        if (b->t == (uint32_t)t)
            return b;
    }
}

/* A table of 2^bits buckets holding the current members (bits > the old ones). */
static int mark_rehash(struct vt__nnr *r, uint32_t bits)
{
    struct mark *old = r->mk;
    uint32_t n = r->mk ? 1u << r->mk_bits : 0, i;
    struct mark *mk = vt__alloc(&r->al, ((size_t)1 << bits) * sizeof *mk);
    if (!mk)
        return VT_E_NOMEM;
    memset(mk, 0, ((size_t)1 << bits) * sizeof *mk);
    r->mk = mk, r->mk_bits = bits;
    if (r->epoch == 0)
        r->epoch = 1; /* a fresh table: stamp 0 is no member */
    for (i = 0; i < n; i++)
        if (old[i].stamp == r->epoch) {
            uint32_t m = (1u << bits) - 1, j = mark_hash(r, (int32_t)old[i].t);
            while (mk[j].stamp == r->epoch)
                j = (j + 1) & m;
            mk[j] = old[i];
        }
    vt__free(&r->al, old);
    return VT_OK;
}

/* Mark slot t examined (it is not yet), with entry idx. */
static int mark_add(struct vt__nnr *r, int32_t t, uint32_t idx)
{
    uint32_t m, i;
    int st;
    if (2 * (r->mk_n + 1) > (1u << r->mk_bits) && (st = mark_rehash(r, r->mk_bits + 1)) != VT_OK)
        return st;
    m = (1u << r->mk_bits) - 1, i = mark_hash(r, t);
    while (r->mk[i].stamp == r->epoch)
        i = (i + 1) & m;
    r->mk[i].t = (uint32_t)t, r->mk[i].idx = idx, r->mk[i].stamp = r->epoch;
    r->mk_n++;
    return VT_OK;
}

static int may_contain(const struct vt__nnr *r, size_t nstar, const struct ent *e);

/* Collect finite triangle t as the next entry; with nstar > 0 only if its circle can
 * contain a changed sample (the disk first: kites and rows only for kept ones). */
static int add_entry(struct vt__nnr *r, int32_t t, size_t nstar)
{
    const uint32_t *v = r->dt->tri[t].v;
    struct ent *e;
    int st;
    if ((st = vt__grow(&r->al, (void **)&r->e, &r->cap_e, r->ne + 1, sizeof *r->e)) != VT_OK)
        return st;
    e = &r->e[r->ne];
    vt__disk_init(&e->d, r->dt->pts[v[0]], r->dt->pts[v[1]], r->dt->pts[v[2]]);
    if (nstar > 0 && !may_contain(r, nstar, e))
        return mark_add(r, t, UINT32_MAX); /* examined, filtered out */
    fill_rest(r, t, e);
    return mark_add(r, t, (uint32_t)r->ne++);
}

/* A new search: every triangle unmarked. */
static int new_search(struct vt__nnr *r)
{
    r->ne = 0, r->mk_n = 0;
    if (!r->mk)
        return mark_rehash(r, 7);
    if (++r->epoch == 0) {
        memset(r->mk, 0, ((size_t)1 << r->mk_bits) * sizeof *r->mk);
        r->epoch = 1;
    }
    return VT_OK;
}

/* Can circle e contain a sample of the change set?  Conservative (margins far above
 * the rounding): outside the change set's box no; small sets are tested sample by
 * sample, large ones against the star's circles (whose union holds the set). */
static int may_contain(const struct vt__nnr *r, size_t nstar, const struct ent *e)
{
    double m = 1e-9 * (e->d.rad + fabs(e->d.cx) + fabs(e->d.cy) + 1) + 1e-9, tol;
    size_t i;
    if (e->d.cx + e->d.rad + m < r->bx0 || e->d.cx - e->d.rad - m > r->bx1 ||
        e->d.cy + e->d.rad + m < r->by0 || e->d.cy - e->d.rad - m > r->by1)
        return 0;
    if (r->ch && r->nch <= 64) {
        tol = 1e-9 * (e->d.r2 + (fabs(e->d.cx) + fabs(e->d.cy) + 1) * (e->d.rad + 1));
        for (i = 0; i < r->nch; i++) {
            double dx = r->chxy[2 * i] - e->d.cx, dy = r->chxy[2 * i + 1] - e->d.cy;
            if (dx * dx + dy * dy < e->d.r2 + tol)
                return 1;
        }
        return 0;
    }
    for (i = 0; i < nstar; i++) {
        const struct ent *c = &r->e[i];
        double dx = e->d.cx - c->d.cx, dy = e->d.cy - c->d.cy,
               sr = (e->d.rad + c->d.rad) * (1 + 1e-9) + 1;
        if (dx * dx + dy * dy <= sr * sr)
            return 1;
    }
    return 0;
}

/* The triangles whose circles can contain a sample of the change set. */
static int collect(struct vt__nnr *r, uint32_t s)
{
    const vt_delaunay *dt = r->dt;
    int32_t e0, e;
    size_t nstar, i;
    int st;
    if ((st = new_search(r)) != VT_OK)
        return st;
    e0 = e = dt->vedge[s];
    do {
        int32_t t = vt__tri_of(e);
        if (!vt__tri_is_inf(dt, t) && (st = add_entry(r, t, 0)) != VT_OK)
            return st;
        e = vt__he_rot_ccw(dt, e);
    } while (e != e0);
    nstar = r->ne;
    if (!r->ch) { /* no change set given: the box of the star's circles, on the grid */
        r->bx0 = r->by0 = INFINITY, r->bx1 = r->by1 = -INFINITY;
        for (i = 0; i < nstar; i++) {
            const struct vt__disk *d = &r->e[i].d;
            r->bx0 = d->cx - d->rad < r->bx0 ? d->cx - d->rad : r->bx0;
            r->bx1 = d->cx + d->rad > r->bx1 ? d->cx + d->rad : r->bx1;
            r->by0 = d->cy - d->rad < r->by0 ? d->cy - d->rad : r->by0;
            r->by1 = d->cy + d->rad > r->by1 ? d->cy + d->rad : r->by1;
        }
        r->bx0 = r->bx0 < 0 ? 0 : r->bx0, r->by0 = r->by0 < 0 ? 0 : r->by0;
        r->bx1 = r->bx1 > (double)(r->w - 1) * r->sx ? (double)(r->w - 1) * r->sx : r->bx1;
    }
    for (i = 0; i < r->ne; i++) { /* breadth first; r->e grows behind i */
        int j;
        for (j = 0; j < 3; j++) {
            int32_t u = vt__tri_of(dt->tri[r->e[i].t].n[j]);
            if (!mark_find(r, u) && !vt__tri_is_inf(dt, u) &&
                (st = add_entry(r, u, nstar)) != VT_OK)
                return st;
        }
    }
    return VT_OK;
}

/* Every finite triangle (a whole-grid evaluation). */
static int collect_all(struct vt__nnr *r)
{
    size_t t;
    int st;
    if ((st = new_search(r)) != VT_OK)
        return st;
    for (t = 0; t < r->dt->ntri; t++)
        if (!vt__tri_is_inf(r->dt, (int32_t)t) && (st = add_entry(r, (int32_t)t, 0)) != VT_OK)
            return st;
    return VT_OK;
}

/* The collected entries in the order of their triangles' slots (the canonical order
 * of the terms), and each slot's entry index. */
static int sort_entries(struct vt__nnr *r)
{
    size_t i, n = r->ne;
    uint32_t *ts;
    struct ent *t;
    int st, sorted = 1;
    for (i = 1; i < n && sorted; i++)
        sorted = r->e[i - 1].t < r->e[i].t;
    if (sorted)
        return VT_OK;
    if ((st = vt__grow(&r->al, (void **)&r->perm, &r->cap_perm, 2 * n, sizeof *r->perm)) != VT_OK ||
        (st = vt__grow(&r->al, (void **)&r->e2, &r->cap_e2, n, sizeof *r->e2)) != VT_OK)
        return st;
    for (i = 0; i < n; i++) /* the slots (distinct, below ntri); the marks lead back */
        r->perm[i] = (uint32_t)r->e[i].t;
    ts = vt__sort_u32(r->perm, r->perm + n, n, r->dt->ntri);
    for (i = 0; i < n; i++) {
        struct mark *b = mark_find(r, (int32_t)ts[i]);
        r->e2[i] = r->e[b->idx];
        b->idx = (uint32_t)i;
    }
    t = r->e, r->e = r->e2, r->e2 = t;
    i = r->cap_e, r->cap_e = r->cap_e2, r->cap_e2 = i;
    return VT_OK;
}

/* Canonical order, neighbour links between the collected entries, and the workers'
 * row scratch. */
static int finish_begin(struct vt__nnr *r, const vt_delaunay *dt)
{
    size_t i;
    unsigned k;
    int st;
    if ((st = sort_entries(r)) != VT_OK)
        return st;
    for (i = 0; i < r->ne; i++) {
        int j;
        for (j = 0; j < 3; j++) {
            int32_t u = vt__tri_of(dt->tri[r->e[i].t].n[j]);
            const struct mark *b = mark_find(r, u);
            r->e[i].nb[j] = b && b->idx != UINT32_MAX ? (int32_t)b->idx : -1;
        }
    }
    for (k = 0; k < r->nwork; k++) {
        struct work *wk = &r->wk[k];
        if ((st = vt__grow(&r->al, (void **)&wk->rc, &wk->cap_rc, r->ne, sizeof *wk->rc)) !=
                VT_OK ||
            (st = vt__grow(&r->al, (void **)&wk->act, &wk->cap_act, r->ne, sizeof *wk->act)) !=
                VT_OK)
            return st;
        for (i = 0; i < r->ne; i++)
            wk->rc[i].stamp = 0;
        wk->rowstamp = 0;
    }
    return VT_OK;
}

/* Add the triangle's kites to the samples of columns lo..hi.  acc holds N[n] then
 * D[n] (two planes: unit strides, so the loops vectorise). */
VT__VECTOR_CLONES static void add_tri(double *restrict nacc, double *restrict dacc,
                                      const struct run *rn, size_t nr, int64_t lo, int64_t hi,
                                      double wn, double wd)
{
    size_t k;
    for (k = 0; k < nr; k++) {
        int64_t a = lo > rn[k].c0 ? lo : rn[k].c0, b = hi < rn[k].c1 ? hi : rn[k].c1, i;
        double *pn = nacc + rn[k].p0 + (a - rn[k].c0), *pd = dacc + rn[k].p0 + (a - rn[k].c0);
        for (i = 0; i <= b - a; i++)
            pn[i] += wn, pd[i] += wd;
    }
}

/* Boundary edge a -> b's terms at q: A = a - q = (ax, ay), B = b - q = (bx, by),
 * (abx, aby) = a - b; value-weighted (fa, fb relative values) into tn, plain into td,
 * all of type T: double, or a vector of doubles (the operators act lane by lane, a
 * scalar operand on every lane).  The one copy of the arithmetic, for the rows'
 * vector and scalar loops and the sample-by-sample path alike (their bits must
 * agree). */
#define EDGE_TERM(T, ax, ay, bx, by, abx, aby, fa, fb, tn, td)                                     \
    do {                                                                                           \
        T X_ = (ax) * (by) - (ay) * (bx);                                                          \
        T da_ = (ax) * (abx) + (ay) * (aby), db_ = -((bx) * (abx) + (by) * (aby));                 \
        T aa_ = (ax) * (ax) + (ay) * (ay), bb_ = (bx) * (bx) + (by) * (by), inv_ = 0.5 / X_;       \
        T ta_ = 0.25 * (bb_ * da_ * inv_ - X_), tb_ = 0.25 * (aa_ * db_ * inv_ - X_);              \
        (tn) = (fa)*ta_ + (fb)*tb_, (td) = ta_ + tb_;                                              \
    } while (0)

static inline void edge_term(double ax, double ay, double bx, double by, double abx, double aby,
                             double fa, double fb, double *tn, double *td)
{
    EDGE_TERM(double, ax, ay, bx, by, abx, aby, fa, fb, *tn, *td);
}

/* GCC's and clang's vector extension: four doubles, one ymm register in the AVX2
 * clone, two SSE2 registers in the baseline one.  The compilers do not vectorise the
 * row loop by themselves (the column offsets are integers converted per lane). */
#if defined(__GNUC__) || defined(__clang__)
typedef double v4d __attribute__((vector_size(32)));
#define VT__HAVE_V4D 1
#endif

/* Add boundary edge a -> b's terms to the samples of columns lo..hi on row y. */
VT__VECTOR_CLONES static void add_edge(double *restrict nacc, double *restrict dacc,
                                       const struct run *rn, size_t nr, int64_t lo, int64_t hi,
                                       struct vt__pt a, struct vt__pt b, double fa, double fb,
                                       double y, uint32_t sx)
{
    double ay = a.y - y, by = b.y - y, abx = (double)a.x - b.x, aby = (double)a.y - b.y;
    double step = sx;
    size_t k;
    for (k = 0; k < nr; k++) {
        int64_t c0 = lo > rn[k].c0 ? lo : rn[k].c0, c1 = hi < rn[k].c1 ? hi : rn[k].c1;
        double *pn = nacc + rn[k].p0 + (c0 - rn[k].c0), *pd = dacc + rn[k].p0 + (c0 - rn[k].c0);
        double ax0 = a.x - (double)(c0 * sx), bx0 = b.x - (double)(c0 * sx);
        int64_t i = 0, m = c1 - c0 + 1;
        /* a.x - x and b.x - x for x = (c0 + i) sx are integers below 2^53: exact,
         * however the offset i sx is formed */
#ifdef VT__HAVE_V4D
        const v4d lane = { 0, 1, 2, 3 };
        for (; i + 4 <= m; i += 4) {
            v4d off = ((double)i + lane) * step, vax = ax0 - off, vbx = bx0 - off, tn, td, vn, vd;
            EDGE_TERM(v4d, vax, ay, vbx, by, abx, aby, fa, fb, tn, td);
            memcpy(&vn, pn + i, sizeof vn), memcpy(&vd, pd + i, sizeof vd);
            vn += tn, vd += td;
            memcpy(pn + i, &vn, sizeof vn), memcpy(pd + i, &vd, sizeof vd);
        }
#endif
        for (; i < m; i++) {
            double tn, td;
            edge_term(ax0 - (double)i * step, ay, bx0 - (double)i * step, by, abx, aby, fa, fb, &tn,
                      &td);
            pn[i] += tn, pd[i] += td;
        }
    }
}

/* A fresh stamp for a worker's row (or sample); on wrap-around every entry's is reset. */
static uint32_t next_stamp(const struct vt__nnr *r, struct work *wk)
{
    size_t i;
    if (++wk->rowstamp == 0) {
        for (i = 0; i < r->ne; i++)
            wk->rc[i].stamp = 0;
        wk->rowstamp = 1;
    }
    return wk->rowstamp;
}

/* Every term of every collected triangle on row `row`, whose samples are the runs. */
static void do_row(const struct vt__nnr *r, struct work *wk, int64_t row, const struct run *rn,
                   size_t nr)
{
    int64_t y = row * r->sy, cmin = rn[0].c0, cmax = rn[nr - 1].c1;
    double xmin = (double)(cmin * r->sx), xmax = (double)(cmax * r->sx);
    double *nacc = wk->acc, *dacc = wk->acc + wk->nacc;
    uint32_t st = next_stamp(r, wk), sx = r->sx, *act = wk->act;
    struct rowcols *rc = wk->rc;
    size_t i, a, nact = 0;
    for (i = 0; i < r->ne; i++) {
        const struct ent *e = &r->e[i];
        double dx, dy;
        if (row < e->rlo || row > e->rhi || e->xhi < xmin || e->xlo > xmax)
            continue;
        /* the row's segment [xmin, xmax] far outside the circle: nothing to compute
         * (margin as in disk.c, with room to spare) */
        dx = e->d.cx < xmin ? xmin - e->d.cx : e->d.cx > xmax ? e->d.cx - xmax : 0.0;
        dy = (double)y - e->d.cy;
        if (dx * dx + dy * dy >
            e->d.r2 * (1 + 1e-6) + 1e-6 * (fabs(e->d.cx) + fabs(e->d.cy) + 1) * (e->d.rad + 1))
            continue;
        vt__disk_cols(&e->d, y, sx, cmin, cmax, &rc[i].lo, &rc[i].hi);
        rc[i].stamp = st;
        if (rc[i].lo <= rc[i].hi)
            act[nact++] = (uint32_t)i; /* ascending: the terms keep the entries' order */
    }
    for (a = 0; a < nact; a++) {
        size_t ei = act[a];
        const struct ent *e = &r->e[ei];
        int64_t lo = rc[ei].lo, hi = rc[ei].hi;
        int j;
        add_tri(nacc, dacc, rn, nr, lo, hi, e->wn, e->wd);
        for (j = 0; j < 3; j++) {
            struct vt__pt pa = e->d.v[j], pb = e->d.v[(j + 1) % 3];
            double fa = e->f[j], fb = e->f[(j + 1) % 3];
            const struct rowcols *n = e->nb[j] >= 0 ? &rc[e->nb[j]] : NULL;
            if (!n || n->stamp != st || n->lo > n->hi || n->hi < lo || n->lo > hi) {
                add_edge(nacc, dacc, rn, nr, lo, hi, pa, pb, fa, fb, (double)y, sx);
                continue;
            }
            /* disk(e) minus disk(n) on this row: the parts left and right of n's range */
            if (lo < n->lo)
                add_edge(nacc, dacc, rn, nr, lo, n->lo - 1, pa, pb, fa, fb, (double)y, sx);
            if (hi > n->hi)
                add_edge(nacc, dacc, rn, nr, n->hi + 1, hi, pa, pb, fa, fb, (double)y, sx);
        }
    }
}

int vt__nnr_begin(struct vt__nnr *r, const vt_delaunay *dt, const struct vt__values *values,
                  uint32_t s, uint32_t w, uint32_t sx, uint32_t sy, const uint32_t *ch, size_t nch)
{
    size_t i;
    uint32_t row, row0;
    int st;
    if (dt->last_kind == 2)
        return VT_E_UNSUPPORTED; /* the hull grew: samples outside the old one changed too */
    r->dt = dt, r->values = *values, r->w = w, r->sx = sx, r->sy = sy;
    r->fref = vt__value(values, s);
    r->ch = ch, r->nch = nch;
    r->bx0 = r->by0 = INFINITY, r->bx1 = r->by1 = -INFINITY;
    for (i = 0, row = 0, row0 = 0; i < nch; i++) {
        double x, y;
        if (ch[i] < row0 || ch[i] - row0 >= w) /* a new row: one division per row */
            row = ch[i] / w, row0 = row * w;
        x = (double)(ch[i] - row0) * sx, y = (double)row * sy;
        r->bx0 = x < r->bx0 ? x : r->bx0, r->bx1 = x > r->bx1 ? x : r->bx1;
        r->by0 = y < r->by0 ? y : r->by0, r->by1 = y > r->by1 ? y : r->by1;
        if (i < 64) /* the positions the search's filter tests, once */
            r->chxy[2 * i] = x, r->chxy[2 * i + 1] = y;
    }
    if ((st = collect(r, s)) != VT_OK)
        return st;
    return finish_begin(r, dt);
}

int vt__nnr_begin_all(struct vt__nnr *r, const vt_delaunay *dt, const struct vt__values *values,
                      uint32_t w, uint32_t sx, uint32_t sy)
{
    int st;
    if (!dt->is2d || dt->npts == 0)
        return VT_E_UNSUPPORTED;
    r->dt = dt, r->values = *values, r->w = w, r->sx = sx, r->sy = sy;
    r->fref = vt__value(values, 0);
    r->ch = NULL, r->nch = 0;
    if ((st = collect_all(r)) != VT_OK)
        return st;
    return finish_begin(r, dt);
}

/* Sample k alone, for small calls (the late stage of a zero-error run, where rows hold
 * a sample or two and a chord per row and circle costs more than a test per sample):
 * the same entries in the same order, the same terms computed the same way as by
 * do_row, so the same bits - only each circle's membership is decided per sample (a
 * distance filter far above the rounding, the exact incircle test inside it). */
static void eval_point(const struct vt__nnr *r, struct work *wk, uint32_t k, double *pn, double *pd)
{
    int64_t row = k / r->w, x = (int64_t)(k % r->w) * r->sx, y = row * r->sy;
    double xd = (double)x, yd = (double)y, nacc = 0, dacc = 0;
    uint32_t st = next_stamp(r, wk), *act = wk->act;
    struct rowcols *rc = wk->rc;
    struct vt__pt q;
    size_t i, a, nact = 0;
    q.x = (int32_t)x, q.y = (int32_t)y;
    for (i = 0; i < r->ne; i++) {
        const struct ent *e = &r->e[i];
        double dx, dy, d2, tol;
        if (row < e->rlo || row > e->rhi || xd < e->xlo || xd > e->xhi)
            continue;
        dx = xd - e->d.cx, dy = yd - e->d.cy, d2 = dx * dx + dy * dy;
        tol = 1e-9 * (e->d.r2 + (fabs(e->d.cx) + fabs(e->d.cy) + 1) * (e->d.rad + 1));
        if (d2 >= e->d.r2 + tol ||
            (d2 > e->d.r2 - tol && vt__incircle_i(e->d.v[0], e->d.v[1], e->d.v[2], q) <= 0))
            continue;
        rc[i].stamp = st;
        act[nact++] = (uint32_t)i;
    }
    for (a = 0; a < nact; a++) {
        const struct ent *e = &r->e[act[a]];
        int j;
        nacc += e->wn, dacc += e->wd;
        for (j = 0; j < 3; j++) {
            struct vt__pt pa = e->d.v[j], pb = e->d.v[(j + 1) % 3];
            double tn, td;
            if (e->nb[j] >= 0 && rc[e->nb[j]].stamp == st)
                continue; /* an interior edge of this sample's cavity */
            edge_term(pa.x - xd, pa.y - yd, pb.x - xd, pb.y - yd, (double)pa.x - pb.x,
                      (double)pa.y - pb.y, e->f[j], e->f[(j + 1) % 3], &tn, &td);
            nacc += tn, dacc += td;
        }
    }
    *pn = nacc, *pd = dacc;
}

#define SMALL_CALL 32 /* samples up to which a call goes sample by sample */

int vt__nnr_eval(struct vt__nnr *r, unsigned worker, const uint32_t *ks, size_t n, double *out)
{
    struct work *wk = &r->wk[worker];
    uint32_t w = r->w;
    size_t i, j;
    int st;
    if (n == 0)
        return VT_OK;
    if ((st = vt__grow(&r->al, (void **)&wk->acc, &wk->cap_acc, 2 * n, sizeof *wk->acc)) != VT_OK)
        return st;
    memset(wk->acc, 0, 2 * n * sizeof *wk->acc);
    wk->nacc = n;
    if (n <= SMALL_CALL) {
        for (i = 0; i < n; i++)
            eval_point(r, wk, ks[i], &wk->acc[i], &wk->acc[n + i]);
    } else {
        for (i = 0; i < n; i = j) {
            int64_t row = ks[i] / w;
            size_t nr = 0;
            for (j = i; j < n && ks[j] / w == (uint32_t)row; j++) {
                int64_t c = ks[j] % w;
                if (nr > 0 && wk->runs[nr - 1].c1 == c - 1) {
                    wk->runs[nr - 1].c1 = c;
                    continue;
                }
                if ((st = vt__grow(&r->al, (void **)&wk->runs, &wk->cap_runs, nr + 1,
                                   sizeof *wk->runs)) != VT_OK)
                    return st;
                wk->runs[nr].c0 = wk->runs[nr].c1 = c, wk->runs[nr].p0 = j;
                nr++;
            }
            do_row(r, wk, row, wk->runs, nr);
        }
    }
    for (i = 0; i < n; i++)
        out[i] = r->fref + wk->acc[i] / wk->acc[n + i];
    return VT_OK;
}
