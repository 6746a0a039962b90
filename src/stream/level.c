/*
 * level.c - coding one level of the stream, both ways (see level.h, docs/FORMAT.md).
 *
 * Positions: the level's new sites are a subset of the available cells of the
 * lattice box (grids: cells that are neither no-data nor sites yet).  The box is
 * halved recursively, always across its longer side, and for each half the number
 * of new sites in its first part is coded given the total: a fixed-odds bit
 * (odds = the halves' available cells) when the total is 1, else the deviation from
 * the proportional share with an adaptive model per bit length of the total; forced
 * splits cost nothing.  The set is thereby coded without any ordering cost, in the
 * order of the traversal, which becomes the stream order of the level.
 *
 * Values: in stream order, each site's integer height k (z^ = k q) is coded as its
 * difference from round(P / q), where P is the Sibson interpolant of the sites decoded
 * before it (earlier levels and the earlier sites of this level) at its position;
 * then the site is inserted.  The residual model is chosen by the bit length of a
 * running mean of recent |residuals| (an adaptive-Golomb-like context).
 */
#include "stream/level.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "stream/format.h"

/* ---- the two directions ------------------------------------------------------------- */

static uint32_t c_uint(struct vt__coder *c, struct vt__rc_uint_model *m, uint32_t v)
{
    if (c->e) {
        vt__rc_put_uint(c->e, m, v);
        return v;
    }
    return vt__rc_get_uint(c->d, m);
}

static int32_t c_sint(struct vt__coder *c, struct vt__rc_uint_model *m, int32_t v)
{
    if (c->e) {
        vt__rc_put_sint(c->e, m, v);
        return v;
    }
    return vt__rc_get_sint(c->d, m);
}

static int c_fixed(struct vt__coder *c, uint32_t p0, int bit)
{
    if (c->e) {
        vt__rc_put_fixed(c->e, p0, bit);
        return bit;
    }
    return vt__rc_get_fixed(c->d, p0);
}

static int c_overrun(const struct vt__coder *c)
{
    return c->d && c->d->overrun;
}

static double c_bits(const struct vt__coder *c)
{
    return c->e ? vt__rc_enc_bits(c->e) : 0.0;
}

static int bitlen(uint64_t v)
{
    int n = 0;
    while (v) {
        v >>= 1;
        n++;
    }
    return n;
}

static int fail(struct vt__level_state *L, struct vt__coder *c, const char *what)
{
    snprintf(L->msg, sizeof L->msg, "%s", what);
    return c->d ? VT_E_CORRUPT : VT_E_CHECK;
}

/* ---- state ------------------------------------------------------------------------ */

static int reserve(struct vt__level_state *L, size_t extra);

int vt__level_init(struct vt__level_state *L, const struct vt_allocator *al, int grid, uint32_t w,
                   uint32_t h, uint32_t sx, uint32_t sy, const int32_t box[4], double q,
                   const uint8_t *valid, size_t expected)
{
    size_t i;
    int r;
    memset(L, 0, sizeof *L);
    L->al = *al;
    L->grid = grid;
    L->w = w, L->h = h;
    L->sx = grid && sx ? sx : 1, L->sy = grid && sy ? sy : 1;
    memcpy(L->box, box, sizeof L->box);
    L->q = q;
    for (i = 0; i < VT__POS_CTX; i++)
        vt__rc_uint_model_init(&L->pos[i]);
    for (i = 0; i < VT__VAL_CTX; i++)
        vt__rc_uint_model_init(&L->val[i]);
    vt__rc_uint_model_init(&L->hull_n);
    vt__rc_uint_model_init(&L->hull_x);
    vt__rc_uint_model_init(&L->hull_y);
    vt__rc_uint_model_init(&L->hull_dx);
    vt__rc_uint_model_init(&L->hull_dy);
    vt__rc_uint_model_init(&L->hull_k);
    vt__rc_uint_model_init(&L->hull_dk);
    if (grid) {
        size_t n = (size_t)w * h;
        L->blocked = vt__alloc(&L->al, n);
        L->sat = vt__alloc(&L->al, ((size_t)w + 1) * ((size_t)h + 1) * sizeof *L->sat);
        if (!L->blocked || !L->sat) {
            vt__level_free(L);
            return VT_E_NOMEM;
        }
        for (i = 0; i < n; i++)
            L->blocked[i] = valid ? !valid[i] : 0;
    }
    if ((r = vt_delaunay_create(expected, &L->al, &L->dt)) != VT_OK ||
        (r = vt_sibson_create(L->dt, &L->al, &L->sb)) != VT_OK ||
        (r = reserve(L, expected)) != VT_OK) {
        vt__level_free(L);
        return r;
    }
    return VT_OK;
}

void vt__level_free(struct vt__level_state *L)
{
    vt_sibson_destroy(L->sb);
    vt_delaunay_destroy(L->dt);
    vt__free(&L->al, L->blocked);
    vt__free(&L->al, L->sat);
    vt__free(&L->al, L->vals);
    vt__free(&L->al, L->sites);
    L->sb = NULL, L->dt = NULL, L->blocked = NULL, L->sat = NULL, L->vals = NULL;
    L->sites = NULL;
}

static int reserve(struct vt__level_state *L, size_t extra)
{
    size_t need = L->nsites + extra, cap = L->cap;
    int r;
    if (need <= L->cap)
        return VT_OK;
    if ((r = vt__grow(&L->al, (void **)&L->vals, &cap, need, sizeof *L->vals)) != VT_OK)
        return r;
    cap = L->cap;
    if ((r = vt__grow(&L->al, (void **)&L->sites, &cap, need, sizeof *L->sites)) != VT_OK)
        return r;
    L->cap = cap;
    return VT_OK;
}

/* Insert site s (its id is its stream index: ids are given in insertion order). */
static int insert(struct vt__level_state *L, struct vt__coder *c, const struct vt__site *s)
{
    uint32_t id, hint = L->nsites ? (uint32_t)(L->nsites - 1) : VT_NO_SITE;
    int r = vt_delaunay_insert(L->dt, (int32_t)((uint32_t)s->x * L->sx),
                               (int32_t)((uint32_t)s->y * L->sy), hint, &id);
    if (r == VT_E_DUPLICATE || r == VT_E_RANGE)
        return fail(L, c, "a site repeats an earlier site or lies off the lattice");
    if (r != VT_OK)
        return r;
    if (id != L->nsites)
        return fail(L, c, "triangulation ids out of step");
    L->vals[id] = (double)s->k * L->q;
    L->sites[id] = *s;
    L->nsites++;
    if (L->grid)
        L->blocked[(size_t)s->y * L->w + (size_t)s->x] = 1;
    return VT_OK;
}

/* ---- positions -------------------------------------------------------------------- */

static void build_sat(struct vt__level_state *L)
{
    size_t W = (size_t)L->w + 1, x, y;
    uint32_t *S = L->sat;
    memset(S, 0, W * sizeof *S);
    for (y = 0; y < L->h; y++) {
        const uint8_t *b = L->blocked + y * L->w;
        uint32_t row = 0;
        S[(y + 1) * W] = 0;
        for (x = 0; x < L->w; x++) {
            row += !b[x];
            S[(y + 1) * W + x + 1] = S[y * W + x + 1] + row;
        }
    }
}

/* Available cells in [x0, x1] x [y0, y1] (inclusive). */
static uint64_t avail(const struct vt__level_state *L, int32_t x0, int32_t y0, int32_t x1,
                      int32_t y1)
{
    if (L->grid) {
        size_t W = (size_t)L->w + 1;
        const uint32_t *S = L->sat;
        return (uint64_t)S[(size_t)(y1 + 1) * W + (size_t)(x1 + 1)] -
               S[(size_t)y0 * W + (size_t)(x1 + 1)] - S[(size_t)(y1 + 1) * W + (size_t)x0] +
               S[(size_t)y0 * W + (size_t)x0];
    }
    return (uint64_t)(x1 - x0 + 1) * (uint64_t)(y1 - y0 + 1);
}

static int raster_less(const void *a, const void *b)
{
    const struct vt__site *p = a, *q = b;
    if (p->y != q->y)
        return p->y < q->y ? -1 : 1;
    return p->x < q->x ? -1 : p->x > q->x;
}

struct setctx {
    struct vt__level_state *L;
    struct vt__coder *c;
    struct vt__site *s; /* the level's array: regions are contiguous slices */
};

/*
 * Code the k sites of s[at .. at + k) lying in [x0, x1] x [y0, y1].  Encoding: they are
 * reordered in place into traversal order; decoding: written in it.
 */
static int code_set(struct setctx *X, size_t at, uint64_t k, int32_t x0, int32_t y0, int32_t x1,
                    int32_t y1)
{
    struct vt__level_state *L = X->L;
    struct vt__coder *c = X->c;
    uint64_t n, nA, nB, lo, hi, kA;
    int32_t ax1 = x1, ay1 = y1, bx0 = x0, by0 = y0;
    int r;

    if (k == 0)
        return VT_OK;
    if (c_overrun(c))
        return fail(L, c, "level data ends early");
    n = avail(L, x0, y0, x1, y1);
    if (k > n)
        return fail(L, c, "more sites than free cells in a region");
    if (k == n) {
        /* every free cell is a site: nothing to code; raster order inside the region */
        if (c->e) {
            qsort(X->s + at, (size_t)k, sizeof *X->s, raster_less);
        } else {
            size_t i = at;
            int32_t x, y;
            for (y = y0; y <= y1; y++)
                for (x = x0; x <= x1; x++)
                    if (!L->grid || !L->blocked[(size_t)y * L->w + (size_t)x]) {
                        X->s[i].x = x, X->s[i].y = y, X->s[i].k = 0;
                        i++;
                    }
        }
        return VT_OK;
    }
    /* n > k >= 1, so the region has at least two cells: split across the longer side */
    if (x1 - x0 >= y1 - y0)
        ax1 = x0 + (x1 - x0) / 2, bx0 = ax1 + 1;
    else
        ay1 = y0 + (y1 - y0) / 2, by0 = ay1 + 1;
    nA = avail(L, x0, y0, ax1, ay1);
    nB = n - nA;
    lo = k > nB ? k - nB : 0;
    hi = k < nA ? k : nA;
    kA = 0;
    if (c->e) {
        /* partition: sites of A first */
        size_t i, j = at;
        for (i = at; i < at + k; i++)
            if (X->s[i].x <= ax1 && X->s[i].y <= ay1) {
                struct vt__site t = X->s[i];
                X->s[i] = X->s[j], X->s[j++] = t;
            }
        kA = j - at;
        if (kA < lo || kA > hi)
            return fail(L, c, "a site on a blocked cell or outside the box");
    }
    if (lo == hi) {
        kA = lo;
    } else if (k == 1) {
        /* P(the site is in B) = nB / n, on 12 bits, never 0 or 1 */
        uint64_t p0 = (uint64_t)(((unsigned __int128)nB << VT__RC_PROB_BITS) + n / 2) / n;
        p0 = p0 < 1 ? 1 : p0 > (1u << VT__RC_PROB_BITS) - 1 ? (1u << VT__RC_PROB_BITS) - 1 : p0;
        kA = (uint64_t)c_fixed(c, (uint32_t)p0, (int)kA);
    } else {
        uint64_t e = (uint64_t)(((unsigned __int128)k * nA + n / 2) / n);
        int ctx = bitlen(k);
        int64_t d;
        e = e < lo ? lo : e > hi ? hi : e;
        ctx = ctx >= VT__POS_CTX ? VT__POS_CTX - 1 : ctx;
        d = c_sint(c, &L->pos[ctx], (int32_t)((int64_t)kA - (int64_t)e));
        if ((int64_t)e + d < (int64_t)lo || (int64_t)e + d > (int64_t)hi)
            return fail(L, c, "a split count out of range");
        kA = (uint64_t)((int64_t)e + d);
    }
    if ((r = code_set(X, at, kA, x0, y0, ax1, ay1)) != VT_OK)
        return r;
    return code_set(X, at + (size_t)kA, k - kA, bx0, by0, x1, y1);
}

/* ---- level 0's hull ------------------------------------------------------------------ */

static int64_t cross(const struct vt__site *o, const struct vt__site *a, const struct vt__site *b)
{
    return ((int64_t)a->x - o->x) * ((int64_t)b->y - o->y) -
           ((int64_t)a->y - o->y) * ((int64_t)b->x - o->x);
}

static int xy_less(const void *a, const void *b)
{
    const struct vt__site *p = a, *q = b;
    if (p->x != q->x)
        return p->x < q->x ? -1 : 1;
    return p->y < q->y ? -1 : p->y > q->y;
}

/* Order the vertices of a strictly convex polygon counter-clockwise from the smallest
 * (x, y): the lower chain ascending, then the upper chain descending (x, y). */
static int hull_order(const struct vt_allocator *al, struct vt__site *s, size_t nh)
{
    struct vt__site *t = vt__alloc(al, nh * sizeof *t);
    size_t i, k = 0;
    if (!t)
        return VT_E_NOMEM;
    qsort(s, nh, sizeof *s, xy_less);
    t[k++] = s[0];
    for (i = 1; i + 1 < nh; i++)
        if (cross(&s[0], &s[nh - 1], &s[i]) < 0)
            t[k++] = s[i];
    t[k++] = s[nh - 1];
    for (i = nh - 1; i-- > 1;)
        if (cross(&s[0], &s[nh - 1], &s[i]) > 0)
            t[k++] = s[i];
    memcpy(s, t, nh * sizeof *s);
    vt__free(al, t);
    return k == nh ? VT_OK : VT_E_CHECK; /* a point on the chord: not strictly convex */
}

static int in_box(const struct vt__level_state *L, int64_t x, int64_t y)
{
    return x >= L->box[0] && x <= L->box[2] && y >= L->box[1] && y <= L->box[3];
}

static int height_ok(int64_t k)
{
    return k > -VT__MAX_HEIGHT_STEPS && k < VT__MAX_HEIGHT_STEPS;
}

/* Grids: every data cell lies inside or on the polygon s[nh] (counter-clockwise):
 * each row's outermost data cells are left of or on every edge.  (A point left of
 * every edge of a closed chain is inside the chain's convex hull, so this also
 * rejects a damaged, non-convex or clockwise polygon that misses data.)  Guarantees
 * that every sample can be evaluated.  O(rows x nh). */
static int covers(const struct vt__level_state *L, const struct vt__site *s, size_t nh)
{
    size_t r, c, i;
    for (r = 0; r < L->h; r++) {
        const uint8_t *b = L->blocked + r * L->w;
        size_t c0 = L->w, c1 = 0;
        for (c = 0; c < L->w; c++)
            if (!b[c]) {
                c0 = c0 == L->w ? c : c0;
                c1 = c;
            }
        if (c0 == L->w)
            continue;
        for (i = 0; i < nh; i++) {
            struct vt__site p0 = { (int32_t)c0, (int32_t)r, 0 },
                            p1 = { (int32_t)c1, (int32_t)r, 0 };
            const struct vt__site *a = &s[i], *bb = &s[(i + 1) % nh];
            if (cross(a, bb, &p0) < 0 || cross(a, bb, &p1) < 0)
                return 0;
        }
    }
    return 1;
}

/* The hull's vertices counter-clockwise from the smallest (x, y), as deltas. */
static int code_hull(struct vt__level_state *L, struct vt__coder *c, struct vt__site *s,
                     size_t *nh_io, size_t n)
{
    size_t nh = *nh_io, i;
    int r;
    if (c->e && (r = hull_order(&L->al, s, nh)) != VT_OK)
        return r == VT_E_CHECK ? fail(L, c, "level 0: the hull sites are not strictly convex") : r;
    nh = 3 + c_uint(c, &L->hull_n, (uint32_t)(nh - 3));
    if (nh > n || c_overrun(c))
        return fail(L, c, "level 0: impossible hull size");
    *nh_io = nh;
    for (i = 0; i < nh; i++) {
        int64_t x, y, k;
        if (i == 0) {
            x = L->box[0] + (int64_t)c_uint(c, &L->hull_x, (uint32_t)(s[0].x - L->box[0]));
            y = L->box[1] + (int64_t)c_uint(c, &L->hull_y, (uint32_t)(s[0].y - L->box[1]));
            k = c_sint(c, &L->hull_k, s[0].k);
        } else {
            x = s[i - 1].x + (int64_t)c_sint(c, &L->hull_dx, s[i].x - s[i - 1].x);
            y = s[i - 1].y + (int64_t)c_sint(c, &L->hull_dy, s[i].y - s[i - 1].y);
            k = s[i - 1].k + (int64_t)c_sint(c, &L->hull_dk, s[i].k - s[i - 1].k);
        }
        if (c_overrun(c) || !in_box(L, x, y) || !height_ok(k))
            return fail(L, c, "level 0: hull vertex off the box or height out of range");
        if (L->grid && L->blocked[(size_t)y * L->w + (size_t)x])
            return fail(L, c, "level 0: hull vertex on a no-data cell");
        s[i].x = (int32_t)x, s[i].y = (int32_t)y, s[i].k = (int32_t)k;
    }
    if (L->grid && !covers(L, s, nh))
        return fail(L, c, "level 0: the hull leaves data samples outside");
    for (i = 0; i < nh; i++)
        if ((r = insert(L, c, &s[i])) != VT_OK)
            return r;
    return VT_OK;
}

/* ---- a level ------------------------------------------------------------------------ */

int vt__level_code(struct vt__level_state *L, struct vt__coder *c, size_t level, size_t n,
                   size_t hull, struct vt__site *s, double *pos_bits, double *val_bits)
{
    struct setctx X;
    size_t first = 0, i;
    double b0 = c_bits(c), b1;
    int r;

    if ((r = reserve(L, n)) != VT_OK)
        return r;
    if (level == 0) {
        if (n < 3)
            return fail(L, c, "level 0 has fewer than 3 sites");
        if ((r = code_hull(L, c, s, &hull, n)) != VT_OK)
            return r;
        first = hull;
    }
    if (!vt_delaunay_is_2d(L->dt))
        return fail(L, c, "the hull sites are collinear");
    if (L->grid)
        build_sat(L);
    X.L = L, X.c = c, X.s = s;
    if ((r = code_set(&X, first, n - first, L->box[0], L->box[1], L->box[2], L->box[3])) != VT_OK)
        return r;
    b1 = c_bits(c);

    for (i = first; i < n; i++) {
        double p;
        int64_t pk, k;
        int32_t res = 0;
        int ctx = bitlen(L->avg);
        uint32_t mag;
        if (c_overrun(c))
            return fail(L, c, "level data ends early");
        r = vt_sibson_value(L->sb, L->vals, 1, (double)s[i].x * L->sx, (double)s[i].y * L->sy, &p);
        if (r == VT_E_OUTSIDE)
            return fail(L, c, "a site outside the hull of level 0");
        if (r != VT_OK)
            return r;
        if (!(fabs(p / L->q) < (double)VT__MAX_HEIGHT_STEPS))
            return fail(L, c, "a prediction out of range"); /* only from damaged data */
        pk = (int64_t)nearbyint(p / L->q); /* |p / q| < 2^30: a convex combination */
        ctx = ctx >= VT__VAL_CTX ? VT__VAL_CTX - 1 : ctx;
        if (c->e)
            res = (int32_t)((int64_t)s[i].k - pk);
        res = c_sint(c, &L->val[ctx], res);
        k = pk + res;
        if (!height_ok(k))
            return fail(L, c, "a height out of range");
        s[i].k = (int32_t)k;
        mag = res < 0 ? (uint32_t)(-(int64_t)res) : (uint32_t)res;
        mag = mag > (1u << 20) ? 1u << 20 : mag;
        L->avg = L->avg - (L->avg >> 4) + mag;
        if ((r = insert(L, c, &s[i])) != VT_OK)
            return r;
    }
    if (c_overrun(c))
        return fail(L, c, "level data ends early");
    if (pos_bits)
        *pos_bits = b1 - b0;
    if (val_bits)
        *val_bits = c_bits(c) - b1;
    return VT_OK;
}

/* ---- no-data mask ---------------------------------------------------------------- */

int vt__mask_code(struct vt__coder *c, uint32_t w, uint32_t h, uint8_t *valid, uint64_t nodata)
{
    struct vt__rc_uint_model run[2];
    size_t n = (size_t)w * h, at = 0;
    uint64_t zeros = 0;
    int type = 1; /* runs alternate data (1), no-data (0), data, ... starting with data */
    vt__rc_uint_model_init(&run[0]);
    vt__rc_uint_model_init(&run[1]);
    while (at < n) {
        uint32_t len = 0, min = at ? 1 : 0; /* only the first run may be empty */
        if (c->e) {
            while (at + len < n && valid[at + len] == type)
                len++;
        }
        len = min + c_uint(c, &run[type], len - min);
        if (c_overrun(c) || len > n - at)
            return VT_E_CORRUPT;
        if (c->d)
            memset(valid + at, type, len);
        if (!type)
            zeros += len;
        at += len;
        type = !type;
    }
    return zeros == nodata ? VT_OK : VT_E_CORRUPT;
}
