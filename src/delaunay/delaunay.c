/*
 * delaunay.c - dynamic Delaunay triangulation by Bowyer-Watson cavity insertion
 * (Bowyer 1981, Watson 1981) on an exact, symbolically perturbed lattice.
 *
 * Insertion of p:
 *   1. locate p by a remembering visibility walk from a hint triangle (acyclic in a
 *      Delaunay - more generally a regular - triangulation: Edelsbrunner 1990);
 *   2. grow the cavity, the triangles in conflict with p (perturbed circumcircle
 *      strictly containing p; for an infinite triangle: p strictly outside its hull
 *      edge, or on the open hull segment), depth first, visiting each triangle's
 *      edges counter-clockwise from the edge it was entered by.  The cavity is a
 *      topological disk without interior vertices, so this emits its boundary edges
 *      in CCW order, each one starting where the previous one ends;
 *   3. connect p to every boundary edge, reusing the cavity's slots (a cavity of k
 *      triangles has k + 2 boundary edges: two more slots).
 * The perturbation makes the triangulation the unique regular triangulation of the
 * perturbed lift, hence independent of insertion order.
 */
#include "delaunay/dt_internal.h"
#include "delaunay/spatial_sort.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void set_err(vt_delaunay *dt, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(dt->errmsg, sizeof dt->errmsg, fmt, ap);
    va_end(ap);
}

/* ---- creation ----------------------------------------------------------------- */

static int reserve_tris(vt_delaunay *dt, size_t extra);
static int reserve_pts(vt_delaunay *dt, size_t n);

int vt_delaunay_create(size_t expected_sites, const struct vt_allocator *alloc, vt_delaunay **out)
{
    struct vt_allocator al;
    vt_delaunay *dt;

    if (!out)
        return VT_E_INVALID;
    *out = NULL;
    vt__allocator_init(&al, alloc);
    dt = vt__alloc(&al, sizeof *dt);
    if (!dt)
        return VT_E_NOMEM;
    memset(dt, 0, sizeof *dt);
    dt->al = al;
    dt->last_tri = -1;
    dt->hull_tri = -1;
    if (expected_sites) {
        int r = reserve_pts(dt, expected_sites);
        if (r == VT_OK && expected_sites < (size_t)INT32_MAX / 6)
            r = reserve_tris(dt, 2 * expected_sites + 8);
        if (r != VT_OK) {
            vt_delaunay_destroy(dt);
            return r;
        }
    }
    *out = dt;
    return VT_OK;
}

void vt_delaunay_destroy(vt_delaunay *dt)
{
    const struct vt_allocator *al;
    if (!dt)
        return;
    al = &dt->al;
    vt__free(al, dt->pts);
    vt__free(al, dt->vedge);
    vt__free(al, dt->tri);
    vt__free(al, dt->pending);
    vt__free(al, dt->phash);
    vt__free(al, dt->bnd);
    vt__cavity_free(al, &dt->cv);
    {
        struct vt_allocator a = *al;
        vt__free(&a, dt);
    }
}

/* Make room for `extra` more triangle slots.  Insertions never free slots (a cavity
 * of k triangles is replaced by k + 2 in the same slots plus two new ones), so there
 * is no free list. */
static int reserve_tris(vt_delaunay *dt, size_t extra)
{
    size_t need = dt->ntri + extra;
    if (need <= dt->cap_tri)
        return VT_OK;
    if (need > (size_t)INT32_MAX / 4)
        return VT_E_NOMEM;
    return vt__grow(&dt->al, (void **)&dt->tri, &dt->cap_tri, need, sizeof *dt->tri);
}

static int32_t new_tri(vt_delaunay *dt)
{
    return (int32_t)dt->ntri++;
}

static int reserve_pts(vt_delaunay *dt, size_t n)
{
    int r = vt__grow(&dt->al, (void **)&dt->pts, &dt->cap_pts, n, sizeof *dt->pts);
    if (r == VT_OK)
        r = vt__grow(&dt->al, (void **)&dt->vedge, &dt->cap_vedge, n, sizeof *dt->vedge);
    return r;
}

static inline struct vt__pt site_pt(const vt_delaunay *dt, uint32_t v)
{
    return dt->pts[v];
}

/* ---- the first triangle --------------------------------------------------------- */

static void set_tri(vt_delaunay *dt, int32_t t, uint32_t a, uint32_t b, uint32_t c)
{
    struct vt__tri *r = &dt->tri[t];
    r->v[0] = a, r->v[1] = b, r->v[2] = c;
}

static void link(vt_delaunay *dt, int32_t e, int32_t f)
{
    dt->tri[e >> 2].n[e & 3] = f;
    dt->tri[f >> 2].n[f & 3] = e;
}

/* Build the mesh of one CCW triangle (a, b, c) and its three infinite neighbours.
 * Capacity for 4 slots must be reserved. */
static void make_first(vt_delaunay *dt, uint32_t a, uint32_t b, uint32_t c)
{
    int32_t t0 = new_tri(dt), tab = new_tri(dt), tbc = new_tri(dt), tca = new_tri(dt);
    set_tri(dt, t0, a, b, c);
    set_tri(dt, tab, b, a, VT__INF);
    set_tri(dt, tbc, c, b, VT__INF);
    set_tri(dt, tca, a, c, VT__INF);
    link(dt, 4 * t0 + 0, 4 * tab + 0);
    link(dt, 4 * t0 + 1, 4 * tbc + 0);
    link(dt, 4 * t0 + 2, 4 * tca + 0);
    /* a->INF (tab, he 1) with INF->a (tca, he 2), and so on around. */
    link(dt, 4 * tab + 1, 4 * tca + 2);
    link(dt, 4 * tbc + 1, 4 * tab + 2);
    link(dt, 4 * tca + 1, 4 * tbc + 2);
    dt->vedge[a] = 4 * t0 + 0;
    dt->vedge[b] = 4 * t0 + 1;
    dt->vedge[c] = 4 * t0 + 2;
    dt->nfinite = 1;
    dt->last_tri = t0;
    dt->hull_tri = tab;
    dt->is2d = 1;
}

/* ---- point location ------------------------------------------------------------- */

int32_t vt__start_tri(const vt_delaunay *dt, uint32_t v)
{
    int32_t e0, e;
    if (!dt->is2d)
        return -1;
    if (v == VT_NO_SITE || v >= dt->npts || dt->vedge[v] < 0)
        return dt->last_tri;
    e0 = e = dt->vedge[v];
    do {
        if (!vt__tri_is_inf(dt, vt__tri_of(e)))
            return vt__tri_of(e);
        e = vt__he_rot_ccw(dt, e);
    } while (e != e0);
    return dt->last_tri; /* unreachable in a valid 2-D mesh */
}

static int side_i(const vt_delaunay *dt, uint32_t a, uint32_t b, const void *q)
{
    return vt__orient2d_i(dt->pts[a], dt->pts[b], *(const struct vt__pt *)q);
}

static int side_q(const vt_delaunay *dt, uint32_t a, uint32_t b, const void *q)
{
    const double *xy = q;
    return vt__orient2d_q(dt->pts[a], dt->pts[b], xy[0], xy[1]);
}

/* Locate a lattice point: vt__walk, plus *dup set to a vertex equal to p if the
 * containing triangle has one. */
static int32_t locate_i(const vt_delaunay *dt, struct vt__pt p, int32_t t, uint32_t *dup)
{
    int j;
    t = vt__walk(dt, t, side_i, &p);
    if (t >= 0 && !vt__tri_is_inf(dt, t))
        for (j = 0; j < 3; j++)
            if (vt__pt_eq(site_pt(dt, dt->tri[t].v[j]), p))
                *dup = dt->tri[t].v[j];
    return t;
}

int32_t vt__locate_q(const vt_delaunay *dt, double qx, double qy, int32_t t)
{
    double q[2];
    if (!dt->is2d)
        return -1;
    if (t < 0 || vt__tri_is_inf(dt, t))
        t = dt->last_tri;
    q[0] = qx, q[1] = qy;
    return vt__walk(dt, t, side_q, q);
}

/* ---- conflict test ---------------------------------------------------------------- */

/* p strictly between a and b, all three collinear. */
static int strictly_between(struct vt__pt a, struct vt__pt b, struct vt__pt p)
{
    int64_t dx = (int64_t)b.x - a.x, dy = (int64_t)b.y - a.y;
    int64_t t1 = ((int64_t)p.x - a.x) * dx + ((int64_t)p.y - a.y) * dy;
    int64_t t2 = ((int64_t)b.x - p.x) * dx + ((int64_t)b.y - p.y) * dy;
    return t1 > 0 && t2 > 0;
}

static int in_conflict(const vt_delaunay *dt, int32_t t, const void *q)
{
    const uint32_t *v = dt->tri[t].v;
    struct vt__pt p = *(const struct vt__pt *)q;
    int k, o;
    if (v[0] != VT__INF && v[1] != VT__INF && v[2] != VT__INF)
        return vt__incircle_sos(site_pt(dt, v[0]), site_pt(dt, v[1]), site_pt(dt, v[2]), p) > 0;
    k = v[0] == VT__INF ? 0 : v[1] == VT__INF ? 1 : 2;
    {
        struct vt__pt u = site_pt(dt, v[(k + 1) % 3]), w = site_pt(dt, v[(k + 2) % 3]);
        o = vt__orient2d_i(u, w, p);
        if (o != 0)
            return o > 0;
        return strictly_between(u, w, p);
    }
}

/* ---- insertion ------------------------------------------------------------------- */

int vt__cavity_reserve(const struct vt_allocator *al, struct vt__cavity *cv, size_t n)
{
    size_t c1 = cv->cap, c2 = cv->cap;
    int r;
    if (n <= cv->cap && n + 2 <= cv->cap_bnd)
        return VT_OK;
    if ((r = vt__grow(al, (void **)&cv->tri, &c1, n, sizeof *cv->tri)) != VT_OK ||
        (r = vt__grow(al, (void **)&cv->stack, &c2, n, sizeof *cv->stack)) != VT_OK ||
        (r = vt__grow(al, (void **)&cv->bnd, &cv->cap_bnd, n + 2, sizeof *cv->bnd)) != VT_OK)
        return r;
    cv->cap = c1 < c2 ? c1 : c2;
    return VT_OK;
}

void vt__cavity_free(const struct vt_allocator *al, struct vt__cavity *cv)
{
    vt__free(al, cv->tri);
    vt__free(al, cv->stack);
    vt__free(al, cv->bnd);
    memset(cv, 0, sizeof *cv);
}

static int grow_scratch(vt_delaunay *dt, size_t n)
{
    int r = vt__cavity_reserve(&dt->al, &dt->cv, n);
    if (r == VT_OK)
        r = vt__grow(&dt->al, (void **)&dt->bnd, &dt->cap_bnd, n + 2, sizeof *dt->bnd);
    return r;
}

/* Insert site `id` (position already in pts) into the 2-D mesh. */
static int insert_site(vt_delaunay *dt, uint32_t id, int32_t start, uint32_t *dup)
{
    struct vt__pt p = dt->pts[id];
    struct vt__cavity *cv = &dt->cv;
    uint32_t d = VT__INF;
    size_t ncav, nb, i;
    int32_t t;
    int r;

    if ((r = reserve_tris(dt, 2)) != VT_OK)
        return r;
    if (start < 0 || vt__tri_is_inf(dt, start))
        start = dt->last_tri;
    t = locate_i(dt, p, start, &d);
    if (t < 0) {
        set_err(dt, "point location did not terminate (broken mesh)");
        return VT_E_CHECK;
    }
    if (d != VT__INF) {
        *dup = d;
        return VT_E_DUPLICATE;
    }
    if ((r = vt__cavity(dt, &dt->al, t, in_conflict, &p, cv)) != VT_OK) {
        if (r == VT_E_CHECK)
            set_err(dt, "cavity of %zu triangles has %zu boundary edges (broken mesh)", cv->ntri,
                    cv->nb);
        return r;
    }
    ncav = cv->ntri, nb = cv->nb;
    /* Read the boundary before its triangles' slots are rewritten; this is the last
     * step that can fail, and nothing has been modified yet. */
    if ((r = grow_scratch(dt, ncav)) != VT_OK)
        return r;
    for (i = 0; i < nb; i++) {
        int32_t e = cv->bnd[i];
        dt->bnd[i].org = vt__org(dt, e);
        dt->bnd[i].dst = vt__org(dt, vt__he_next(e));
        dt->bnd[i].out = vt__twin(dt, e);
    }

    /* Retriangulate: slot i gets the triangle (org_i, dst_i, p). */
    dt->last_kind = vt__tri_is_inf(dt, t) ? 2 : 0;
    for (i = 0; i < ncav; i++) {
        if (!vt__tri_is_inf(dt, (int32_t)cv->tri[i]))
            dt->nfinite--;
        else if (dt->last_kind == 0)
            dt->last_kind = 1; /* an infinite triangle in conflict: p is on a hull edge */
    }
    cv->tri[ncav] = (uint32_t)new_tri(dt);
    cv->tri[ncav + 1] = (uint32_t)new_tri(dt);
    for (i = 0; i < nb; i++) {
        int32_t s = (int32_t)cv->tri[i];
        const struct vt__boundary *b = &dt->bnd[i];
        set_tri(dt, s, b->org, b->dst, id);
        link(dt, 4 * s, b->out);
        if (b->org != VT__INF && b->dst != VT__INF) {
            dt->nfinite++;
            dt->last_tri = s;
        } else {
            dt->hull_tri = s;
        }
    }
    /* Link the fan and refresh vedge, preferring half-edges of finite triangles so
     * that vt__start_tri() rarely has to rotate: org_i is the origin of edge 0 of
     * triangle i and of edge 1 of triangle i-1. */
    dt->vedge[id] = 4 * (int32_t)cv->tri[0] + 2;
    for (i = 0; i < nb; i++) {
        int32_t s = (int32_t)cv->tri[i], s2 = (int32_t)cv->tri[(i + 1) % nb];
        uint32_t o2 = dt->bnd[(i + 1) % nb].org;
        link(dt, 4 * s + 1, 4 * s2 + 2);
        if (dt->bnd[i].org != VT__INF && dt->bnd[i].dst != VT__INF)
            dt->vedge[id] = 4 * s + 2;
        if (o2 != VT__INF) /* o2 == dst_i */
            dt->vedge[o2] = dt->bnd[(i + 1) % nb].dst != VT__INF ? 4 * s2 : 4 * s + 1;
    }
    return VT_OK;
}

/* ---- pending sites (fewer than three non-collinear) -------------------------------- */

/* Until the first non-collinear triple arrives, sites wait in `pending`; duplicates
 * among them are found with an open-addressing hash of positions (the triangulation
 * cannot answer yet).  The table holds ids; VT__INF marks an empty slot. */
static size_t pos_hash(struct vt__pt p)
{
    uint64_t h = ((uint64_t)(uint32_t)p.x << 32 | (uint32_t)p.y) * 0x9E3779B97F4A7C15ull;
    return (size_t)(h ^ (h >> 29));
}

static uint32_t pending_find(const vt_delaunay *dt, struct vt__pt p)
{
    size_t mask, i;
    if (!dt->cap_phash)
        return VT__INF;
    mask = dt->cap_phash - 1;
    for (i = pos_hash(p) & mask; dt->phash[i] != VT__INF; i = (i + 1) & mask)
        if (vt__pt_eq(dt->pts[dt->phash[i]], p))
            return dt->phash[i];
    return VT__INF;
}

static void phash_put(vt_delaunay *dt, uint32_t id)
{
    size_t mask = dt->cap_phash - 1, i;
    for (i = pos_hash(dt->pts[id]) & mask; dt->phash[i] != VT__INF; i = (i + 1) & mask)
        ;
    dt->phash[i] = id;
}

/* (Re)build the hash for the current pending list with room for `want` entries. */
static int phash_rebuild(vt_delaunay *dt, size_t want)
{
    size_t cap = 16, i;
    uint32_t *h;
    while (cap < 2 * want)
        cap *= 2;
    if (cap > SIZE_MAX / sizeof *h)
        return VT_E_NOMEM;
    h = vt__alloc(&dt->al, cap * sizeof *h);
    if (!h)
        return VT_E_NOMEM;
    vt__free(&dt->al, dt->phash);
    dt->phash = h;
    dt->cap_phash = cap;
    for (i = 0; i < cap; i++)
        h[i] = VT__INF;
    for (i = 0; i < dt->npending; i++)
        phash_put(dt, dt->pending[i]);
    return VT_OK;
}

struct keyed_id {
    int32_t x, y;
    uint32_t id;
};

static int cmp_keyed(const void *a, const void *b)
{
    const struct keyed_id *p = a, *q = b;
    if (p->x != q->x)
        return p->x < q->x ? -1 : 1;
    if (p->y != q->y)
        return p->y < q->y ? -1 : 1;
    return 0;
}

/* The first non-collinear site `id` arrived: build the first triangle and insert the
 * remaining pending sites (all collinear) in their order along the line, so that each
 * walk is short. */
static int promote(vt_delaunay *dt, uint32_t id)
{
    uint32_t a = dt->pending[0], b = dt->pending[1], c = id;
    size_t rest = dt->npending - 2, i;
    struct keyed_id *k = NULL;
    int r;

    if ((r = reserve_tris(dt, 4 + 2 * dt->npending)) != VT_OK)
        return r;
    if ((r = grow_scratch(dt, 64)) != VT_OK)
        return r;
    if (rest) {
        k = vt__alloc(&dt->al, rest * sizeof *k);
        if (!k)
            return VT_E_NOMEM;
        for (i = 0; i < rest; i++) {
            uint32_t v = dt->pending[2 + i];
            k[i].x = dt->pts[v].x, k[i].y = dt->pts[v].y, k[i].id = v;
        }
        qsort(k, rest, sizeof *k, cmp_keyed);
    }
    if (vt__orient2d_i(site_pt(dt, a), site_pt(dt, b), site_pt(dt, c)) < 0) {
        uint32_t t = a;
        a = b, b = t;
    }
    make_first(dt, a, b, c);
    for (i = 0; i < rest; i++) {
        uint32_t dup = VT__INF;
        r = insert_site(dt, k[i].id, -1, &dup);
        if (r != VT_OK)
            break; /* only VT_E_NOMEM/VT_E_CHECK: the sites are distinct */
    }
    vt__free(&dt->al, k);
    vt__free(&dt->al, dt->pending);
    vt__free(&dt->al, dt->phash);
    dt->pending = NULL, dt->phash = NULL;
    dt->npending = dt->cap_pending = dt->cap_phash = 0;
    return r;
}

static int pending_add(vt_delaunay *dt, uint32_t id, uint32_t *dup)
{
    struct vt__pt p = dt->pts[id];
    uint32_t d = pending_find(dt, p);
    int r;

    if (d != VT__INF) {
        *dup = d;
        return VT_E_DUPLICATE;
    }
    if (dt->npending >= 2 &&
        vt__orient2d_i(site_pt(dt, dt->pending[0]), site_pt(dt, dt->pending[1]), p) != 0)
        return promote(dt, id);
    r = vt__grow(&dt->al, (void **)&dt->pending, &dt->cap_pending, dt->npending + 1,
                 sizeof *dt->pending);
    if (r != VT_OK)
        return r;
    if (2 * (dt->npending + 1) > dt->cap_phash && (r = phash_rebuild(dt, dt->npending + 1)))
        return r;
    dt->pending[dt->npending++] = id;
    phash_put(dt, id);
    return VT_OK;
}

/* ---- public insertion --------------------------------------------------------------- */

static int check_coord(vt_delaunay *dt, int32_t x, int32_t y, size_t index, int batch)
{
    if (x >= 0 && x <= VT__COORD_MAX && y >= 0 && y <= VT__COORD_MAX)
        return VT_OK;
    if (batch)
        set_err(dt, "point %zu at (%ld, %ld) is outside the lattice [0, %ld]^2", index, (long)x,
                (long)y, (long)VT__COORD_MAX);
    else
        set_err(dt, "point (%ld, %ld) is outside the lattice [0, %ld]^2", (long)x, (long)y,
                (long)VT__COORD_MAX);
    return VT_E_RANGE;
}

/* Insert the site whose position is already stored at `id` (== dt->npts or in a batch
 * beyond it) by the method the current dimension needs. */
static int insert_any(vt_delaunay *dt, uint32_t id, int32_t start, uint32_t *dup)
{
    if (!dt->is2d)
        return pending_add(dt, id, dup);
    return insert_site(dt, id, start, dup);
}

int vt_delaunay_insert(vt_delaunay *dt, int32_t x, int32_t y, uint32_t hint, uint32_t *id)
{
    uint32_t nid, dup = VT__INF;
    int r;

    if (!dt)
        return VT_E_INVALID;
    dt->errmsg[0] = 0;
    if ((r = check_coord(dt, x, y, 0, 0)) != VT_OK)
        return r;
    if (hint != VT_NO_SITE && hint >= dt->npts) {
        set_err(dt, "hint %lu is not a site", (unsigned long)hint);
        return VT_E_INVALID;
    }
    if (dt->npts >= (size_t)UINT32_MAX - 2)
        return VT_E_NOMEM;
    if ((r = reserve_pts(dt, dt->npts + 1)) != VT_OK)
        return r;
    nid = (uint32_t)dt->npts;
    dt->pts[nid].x = x, dt->pts[nid].y = y;
    dt->vedge[nid] = -1;
    r = insert_any(dt, nid, vt__start_tri(dt, hint), &dup);
    if (r == VT_OK) {
        dt->npts++;
        if (id)
            *id = nid;
    } else if (r == VT_E_DUPLICATE) {
        set_err(dt, "point (%ld, %ld) is already site %lu", (long)x, (long)y, (unsigned long)dup);
        if (id)
            *id = dup;
    }
    return r;
}

int vt_delaunay_insert_batch(vt_delaunay *dt, size_t n, const int32_t *xy, uint32_t *ids,
                             size_t *nduplicates)
{
    size_t i, ndup = 0;
    uint32_t *order = NULL;
    int r;

    if (nduplicates)
        *nduplicates = 0;
    if (!dt || (n && !xy))
        return VT_E_INVALID;
    dt->errmsg[0] = 0;
    if (n == 0)
        return VT_OK;
    if (n > (size_t)UINT32_MAX - 2 - dt->npts)
        return VT_E_NOMEM;
    for (i = 0; i < n; i++)
        if ((r = check_coord(dt, xy[2 * i], xy[2 * i + 1], i, 1)) != VT_OK)
            return r;
    if ((r = reserve_pts(dt, dt->npts + n)) != VT_OK)
        return r;
    order = vt__alloc(&dt->al, n * sizeof *order);
    if (!order)
        return VT_E_NOMEM;
    if ((r = vt__spatial_sort(&dt->al, xy, n, order)) != VT_OK)
        goto out;
    /* Triangles: 2(n+1) - 4 in all for n sites; reserve once. */
    if ((r = reserve_tris(dt, 2 * n + 8)) != VT_OK)
        goto out;
    if ((r = grow_scratch(dt, 64)) != VT_OK)
        goto out;
    if (ids)
        for (i = 0; i < n; i++)
            ids[i] = VT_NO_SITE;

    /* Sites are numbered in insertion order, so that the coordinates of mesh
     * neighbours - inserted close together in BRIO/Hilbert order - sit close together
     * in memory; numbering them in input order would make every coordinate read of
     * the cavity search a cache miss. */
    for (i = 0; i < n; i++) {
        uint32_t li = order[i], id = (uint32_t)dt->npts, dup = VT__INF;
        dt->pts[id].x = xy[2 * li];
        dt->pts[id].y = xy[2 * li + 1];
        dt->vedge[id] = -1;
        r = insert_any(dt, id, -1, &dup);
        if (r == VT_OK) {
            dt->npts++;
            if (ids)
                ids[li] = id;
        } else if (r == VT_E_DUPLICATE) {
            ndup++;
            if (ids)
                ids[li] = dup;
            r = VT_OK;
        } else {
            set_err(dt, "batch insertion stopped at point %lu: %s", (unsigned long)li,
                    vt_strerror(r));
            goto out;
        }
    }
out:
    if (nduplicates)
        *nduplicates = ndup;
    vt__free(&dt->al, order);
    return r;
}

/* ---- queries -------------------------------------------------------------------------- */

size_t vt_delaunay_site_count(const vt_delaunay *dt)
{
    return dt ? dt->npts : 0;
}
size_t vt_delaunay_triangle_count(const vt_delaunay *dt)
{
    return dt ? dt->nfinite : 0;
}
bool vt_delaunay_is_2d(const vt_delaunay *dt)
{
    return dt && dt->is2d;
}
const char *vt_delaunay_errmsg(const vt_delaunay *dt)
{
    return dt ? dt->errmsg : "";
}

int vt_delaunay_site(const vt_delaunay *dt, uint32_t id, int32_t *x, int32_t *y)
{
    if (!dt || id >= dt->npts)
        return VT_E_NOT_FOUND;
    if (x)
        *x = dt->pts[id].x;
    if (y)
        *y = dt->pts[id].y;
    return VT_OK;
}

int vt_delaunay_triangles(const vt_delaunay *dt, uint32_t *tri, size_t cap, size_t *count)
{
    size_t t, k = 0;
    if (!dt || !count)
        return VT_E_INVALID;
    *count = dt->nfinite;
    if (cap < dt->nfinite)
        return VT_E_DST_TOO_SMALL;
    for (t = 0; t < dt->ntri; t++) {
        if (vt__tri_is_inf(dt, (int32_t)t))
            continue;
        memcpy(tri + 3 * k, dt->tri[t].v, 3 * sizeof *tri);
        k++;
    }
    return VT_OK;
}

int vt_delaunay_neighbors(const vt_delaunay *dt, uint32_t id, uint32_t *out, size_t cap,
                          size_t *count)
{
    int32_t e0, e;
    size_t k = 0;
    if (!dt || !count)
        return VT_E_INVALID;
    *count = 0;
    if (id >= dt->npts)
        return VT_E_NOT_FOUND;
    if (!dt->is2d)
        return VT_E_DEGENERATE;
    e0 = e = dt->vedge[id];
    do {
        uint32_t w = vt__org(dt, vt__he_next(e));
        if (w != VT__INF) {
            if (k < cap)
                out[k] = w;
            k++;
        }
        e = vt__he_rot_ccw(dt, e);
    } while (e != e0);
    *count = k;
    return k <= cap ? VT_OK : VT_E_DST_TOO_SMALL;
}

/* The finite edge u -> w of an infinite triangle (INF at position k). */
static void inf_edge(const vt_delaunay *dt, int32_t t, uint32_t *u, uint32_t *w, int *kinf)
{
    const uint32_t *v = dt->tri[t].v;
    int k = v[0] == VT__INF ? 0 : v[1] == VT__INF ? 1 : 2;
    *u = v[(k + 1) % 3];
    *w = v[(k + 2) % 3];
    *kinf = k;
}

int vt_delaunay_hull(const vt_delaunay *dt, uint32_t *out, size_t cap, size_t *count)
{
    int32_t t;
    size_t k = 0;
    if (!dt || !count)
        return VT_E_INVALID;
    *count = 0;
    if (!dt->is2d)
        return VT_E_DEGENERATE;
    /* Infinite triangle (u, w, INF) holds hull edge w -> u (CCW); the edge INF -> u
     * leads to the infinite triangle of the next hull edge u -> z. */
    t = dt->hull_tri;
    do {
        uint32_t u, w;
        int kinf;
        inf_edge(dt, t, &u, &w, &kinf);
        if (k < cap)
            out[k] = u;
        k++;
        t = vt__tri_of(vt__twin(dt, 4 * t + kinf));
    } while (t != dt->hull_tri && k <= dt->npts);
    *count = k;
    return k <= cap ? VT_OK : VT_E_DST_TOO_SMALL;
}

/* The common start of the public queries: validate the point, walk from the hint. */
static int locate_query(const vt_delaunay *dt, double *x, double *y, uint32_t hint, int32_t *t)
{
    int r = vt__query_check(x, y);
    if (r != VT_OK)
        return r;
    if (!dt->is2d)
        return VT_E_DEGENERATE;
    *t = vt__locate_q(dt, *x, *y, vt__start_tri(dt, hint));
    return *t < 0 ? VT_E_CHECK : VT_OK;
}

int vt_delaunay_locate(const vt_delaunay *dt, double x, double y, uint32_t hint, uint32_t tri[3],
                       int *where)
{
    int32_t t;
    int r, j, zeros = 0;
    if (!dt || !tri || !where)
        return VT_E_INVALID;
    if ((r = locate_query(dt, &x, &y, hint, &t)) != VT_OK)
        return r;
    if (vt__tri_is_inf(dt, t)) {
        int kinf;
        inf_edge(dt, t, &tri[1], &tri[0], &kinf);
        tri[2] = VT_NO_SITE;
        *where = VT_LOC_OUTSIDE;
        return VT_OK;
    }
    memcpy(tri, dt->tri[t].v, 3 * sizeof *tri);
    for (j = 0; j < 3; j++)
        zeros += vt__orient2d_q(site_pt(dt, tri[j]), site_pt(dt, tri[(j + 1) % 3]), x, y) == 0;
    *where = zeros == 0 ? VT_LOC_INSIDE : zeros == 1 ? VT_LOC_EDGE : VT_LOC_VERTEX;
    return VT_OK;
}

/* Is w preferred over v as the owner of q: strictly closer, or equally close and
 * lexicographically smaller? */
static int owner_better(const vt_delaunay *dt, uint32_t w, uint32_t v, double qx, double qy)
{
    int c = vt__closer_q(site_pt(dt, w), site_pt(dt, v), qx, qy);
    return c < 0 || (c == 0 && vt__pt_less(site_pt(dt, w), site_pt(dt, v)));
}

/*
 * Greedy descent on the Delaunay graph in the order (distance to q, lattice key).
 * A site that is not nearest always has a strictly closer Delaunay neighbour, so the
 * descent reaches the set S of nearest sites.  S lies on an empty circle centred at q
 * and angularly consecutive members of S are joined by strongly Delaunay edges
 * (present in every Delaunay triangulation).  Along that cycle the key (x, then y) is
 * unimodal - x = qx + r cos(theta) falls monotonically towards the leftmost point -
 * so a member of S that is not the key minimum has a cycle neighbour with a smaller
 * key, and the descent ends exactly at the canonical owner.
 */
uint32_t vt__nearest_from(const vt_delaunay *dt, double qx, double qy, uint32_t v)
{
    int moved;
    do {
        int32_t e0 = dt->vedge[v], e = e0;
        moved = 0;
        do {
            uint32_t w = vt__org(dt, vt__he_next(e));
            if (w != VT__INF && owner_better(dt, w, v, qx, qy)) {
                v = w;
                moved = 1;
                break;
            }
            e = vt__he_rot_ccw(dt, e);
        } while (e != e0);
    } while (moved);
    return v;
}

int vt_delaunay_nearest(const vt_delaunay *dt, double x, double y, uint32_t hint, uint32_t *site)
{
    int32_t t;
    int r;
    uint32_t v;
    if (!dt || !site)
        return VT_E_INVALID;
    if ((r = locate_query(dt, &x, &y, hint, &t)) != VT_OK)
        return r;
    v = dt->tri[t].v[0];
    if (v == VT__INF)
        v = dt->tri[t].v[1];
    *site = vt__nearest_from(dt, x, y, v);
    return VT_OK;
}

/* ---- self-check ------------------------------------------------------------------------ */

int vt_delaunay_check(vt_delaunay *dt)
{
    size_t t, nfin = 0, ninf = 0, nverts = 0, h = 0, i;
    if (!dt)
        return VT_E_INVALID;
    dt->errmsg[0] = 0;
    if (!dt->is2d) {
        if (dt->ntri != 0 || dt->npending != dt->npts) {
            set_err(dt, "degenerate triangulation holds %zu triangles", dt->ntri);
            return VT_E_CHECK;
        }
        return VT_OK;
    }
    for (t = 0; t < dt->ntri; t++) {
        const uint32_t *v = dt->tri[t].v;
        int j, ninfv = 0;
        for (j = 0; j < 3; j++) {
            int32_t e = (int32_t)(4 * t + (size_t)j), f = vt__twin(dt, e);
            if (v[j] == VT__INF) {
                ninfv++;
            } else if (v[j] >= dt->npts) {
                set_err(dt, "triangle %zu references site %lu beyond %zu", t, (unsigned long)v[j],
                        dt->npts);
                return VT_E_CHECK;
            }
            if (f < 0 || (size_t)f >= 4 * dt->ntri || (f & 3) == 3 || vt__twin(dt, f) != e) {
                set_err(dt, "half-edge %ld has a broken twin", (long)e);
                return VT_E_CHECK;
            }
            if (vt__org(dt, f) != vt__org(dt, vt__he_next(e)) ||
                vt__org(dt, vt__he_next(f)) != v[j]) {
                set_err(dt, "half-edge %ld and its twin disagree on endpoints", (long)e);
                return VT_E_CHECK;
            }
        }
        if (ninfv > 1) {
            set_err(dt, "triangle %zu has %d infinite vertices", t, ninfv);
            return VT_E_CHECK;
        }
        if (ninfv == 1) {
            ninf++;
            continue;
        }
        nfin++;
        if (vt__orient2d_i(site_pt(dt, v[0]), site_pt(dt, v[1]), site_pt(dt, v[2])) <= 0) {
            set_err(dt, "triangle %zu (%lu %lu %lu) is not counter-clockwise", t,
                    (unsigned long)v[0], (unsigned long)v[1], (unsigned long)v[2]);
            return VT_E_CHECK;
        }
        /* Local Delaunay test of each edge against the opposite vertex.  For a hull
         * edge the "circle" of the infinite triangle is the outer half-plane. */
        for (j = 0; j < 3; j++) {
            int32_t f = vt__twin(dt, (int32_t)(4 * t + (size_t)j));
            uint32_t opp = vt__org(dt, vt__he_prev(f));
            if (opp == VT__INF)
                continue;
            if (vt__incircle_sos(site_pt(dt, v[0]), site_pt(dt, v[1]), site_pt(dt, v[2]),
                                 site_pt(dt, opp)) > 0) {
                set_err(dt, "edge %lu-%lu of triangle %zu is not locally Delaunay",
                        (unsigned long)v[j], (unsigned long)v[(j + 1) % 3], t);
                return VT_E_CHECK;
            }
        }
    }
    if (nfin != dt->nfinite) {
        set_err(dt, "finite triangle count %zu, expected %zu", nfin, dt->nfinite);
        return VT_E_CHECK;
    }
    for (i = 0; i < dt->npts; i++) {
        int32_t e = dt->vedge[i];
        if (e < 0)
            continue;
        nverts++;
        if ((size_t)e >= 4 * dt->ntri || (e & 3) == 3 || vt__org(dt, e) != i) {
            set_err(dt, "site %zu has a wrong incident half-edge", i);
            return VT_E_CHECK;
        }
    }
    if (nverts != dt->npts) {
        set_err(dt, "%zu of %zu sites are in the triangulation", nverts, dt->npts);
        return VT_E_CHECK;
    }
    /* Euler on the sphere (sites + the infinite vertex): V - E + F = 2, E = 3F/2. */
    if ((nverts + 1) + (nfin + ninf) - 3 * (nfin + ninf) / 2 != 2) {
        set_err(dt, "Euler's relation fails: V=%zu F=%zu", nverts + 1, nfin + ninf);
        return VT_E_CHECK;
    }
    /* Hull: convex (no right turns), no fold-backs on collinear runs, one loop. */
    {
        int32_t t0 = dt->hull_tri, c = t0;
        if (t0 < 0 || (size_t)t0 >= dt->ntri || !vt__tri_is_inf(dt, t0)) {
            set_err(dt, "no valid hull triangle");
            return VT_E_CHECK;
        }
        do {
            uint32_t u, w, u2, w2;
            int k, k2;
            int32_t n2;
            inf_edge(dt, c, &u, &w, &k);
            n2 = vt__tri_of(vt__twin(dt, 4 * c + k));
            inf_edge(dt, n2, &u2, &w2, &k2);
            /* CCW hull order: w -> u -> u2 */
            if (w2 != u) {
                set_err(dt, "hull chain broken at site %lu", (unsigned long)u);
                return VT_E_CHECK;
            }
            {
                int o = vt__orient2d_i(site_pt(dt, w), site_pt(dt, u), site_pt(dt, u2));
                if (o < 0 || (o == 0 &&
                              !strictly_between(site_pt(dt, w), site_pt(dt, u2), site_pt(dt, u)))) {
                    set_err(dt, "hull is not convex at site %lu", (unsigned long)u);
                    return VT_E_CHECK;
                }
            }
            h++;
            c = n2;
        } while (c != t0 && h <= ninf);
        if (h != ninf) {
            set_err(dt, "hull loop has %zu edges but there are %zu infinite triangles", h, ninf);
            return VT_E_CHECK;
        }
    }
    if (nfin != 2 * nverts - 2 - h) {
        set_err(dt, "%zu finite triangles, expected 2n-2-h = %zu", nfin, 2 * nverts - 2 - h);
        return VT_E_CHECK;
    }
    return VT_OK;
}

size_t vt_delaunay_memory(const vt_delaunay *dt)
{
    if (!dt)
        return 0;
    return sizeof *dt + dt->cap_pts * sizeof *dt->pts + dt->cap_vedge * sizeof *dt->vedge +
           dt->cap_tri * sizeof *dt->tri + dt->cap_pending * sizeof *dt->pending +
           dt->cap_phash * sizeof *dt->phash + dt->cap_bnd * sizeof *dt->bnd +
           dt->cv.cap * (sizeof *dt->cv.tri + sizeof *dt->cv.stack) +
           dt->cv.cap_bnd * sizeof *dt->cv.bnd;
}
