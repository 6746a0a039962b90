/*
 * delaunay3.c - dynamic 3-D Delaunay tetrahedralisation by Bowyer-Watson cavity
 * insertion (Bowyer 1981, Watson 1981) on an exact, symbolically perturbed lattice.
 *
 * Insertion of p:
 *   1. locate p by a remembering stochastic visibility walk (Devillers, Pion & Teillaud
 *      2002) from a start tetrahedron; in a Delaunay - more generally a regular -
 *      triangulation the walk cannot cycle (Edelsbrunner 1990);
 *   2. grow the cavity, the tetrahedra in conflict with p (perturbed circumsphere
 *      strictly containing p; for an infinite tetrahedron: p strictly outside its hull
 *      triangle, or coplanar and inside its perturbed circumcircle), breadth first from
 *      the located one, marking the tetrahedra tested;
 *   3. connect p to every boundary triangle: the new tetrahedron is the cavity
 *      tetrahedron with the vertex opposite the triangle replaced by p.  New tetrahedra
 *      sharing a boundary edge are neighbours; they are matched through a small hash
 *      table keyed by the edge, before anything is written, so that a broken cavity
 *      (which exact predicates cannot produce) is reported without damage.
 * The perturbation makes the result the unique regular triangulation of the perturbed
 * lift, hence independent of insertion order.
 */
#include "delaunay3/dt3_internal.h"

#include "delaunay3/spatial_sort3.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void set_err(vt_delaunay3 *dt, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(dt->errmsg, sizeof dt->errmsg, fmt, ap);
    va_end(ap);
}

static inline struct vt3__pt site_pt(const vt_delaunay3 *dt, uint32_t v)
{
    return dt->pts[v];
}

/* ---- creation ------------------------------------------------------------------- */

static int reserve_pts(vt_delaunay3 *dt, size_t n)
{
    int r = vt__grow(&dt->al, (void **)&dt->pts, &dt->cap_pts, n, sizeof *dt->pts);
    if (r == VT_OK)
        r = vt__grow(&dt->al, (void **)&dt->vtet, &dt->cap_vtet, n, sizeof *dt->vtet);
    return r;
}

/* Room for `extra` more tetrahedra beyond the free slots. */
static int reserve_tets(vt_delaunay3 *dt, size_t extra)
{
    size_t need = dt->ntet + (extra > dt->nfree ? extra - dt->nfree : 0);
    int r;
    if (need <= dt->cap_tet)
        return VT_OK;
    if (need > VT3__MAX_TETS)
        return VT_E_NOMEM;
    r = vt__grow(&dt->al, (void **)&dt->tet, &dt->cap_tet, need, sizeof *dt->tet);
    if (r == VT_OK) /* the tetrahedra are touched at random: huge pages pay */
        vt__advise_huge(&dt->al, dt->tet, dt->cap_tet * sizeof *dt->tet);
    return r;
}

int vt_delaunay3_create(size_t expected_sites, const struct vt_allocator *alloc, vt_delaunay3 **out)
{
    struct vt_allocator al;
    vt_delaunay3 *dt;

    if (!out)
        return VT_E_INVALID;
    *out = NULL;
    vt__allocator_init(&al, alloc);
    dt = vt__alloc(&al, sizeof *dt);
    if (!dt)
        return VT_E_NOMEM;
    memset(dt, 0, sizeof *dt);
    dt->al = al;
    dt->last_tet = VT3__NONE;
    dt->pc = SIZE_MAX;
    if (expected_sites) {
        int r = expected_sites < VT3__MAX_SITES ? reserve_pts(dt, expected_sites) : VT_E_NOMEM;
        if (r == VT_OK && expected_sites < VT3__MAX_TETS / 7)
            r = reserve_tets(dt, 7 * expected_sites + 16);
        if (r != VT_OK) {
            vt_delaunay3_destroy(dt);
            return r;
        }
    }
    *out = dt;
    return VT_OK;
}

void vt_delaunay3_destroy(vt_delaunay3 *dt)
{
    struct vt_allocator al;
    if (!dt)
        return;
    al = dt->al;
    vt__free(&al, dt->pts);
    vt__free(&al, dt->vtet);
    vt__free(&al, dt->tet);
    vt__free(&al, dt->pending);
    vt__free(&al, dt->phash);
    vt__free(&al, dt->cav);
    vt__free(&al, dt->outl);
    vt__free(&al, dt->bnd);
    vt__free(&al, dt->slot);
    vt__free(&al, dt->freel);
    vt__free(&al, dt->lvert);
    vt__free(&al, dt->lold);
    vt__free(&al, dt->ltab);
    vt__free(&al, dt);
}

/* ---- point location ----------------------------------------------------------------- */

uint32_t vt3__start_tet(const vt_delaunay3 *dt, uint32_t v)
{
    uint32_t t;
    if (!dt->is3d)
        return VT3__NONE;
    if (v == VT3__NONE || v >= dt->npts || dt->vtet[v] == VT3__NONE)
        return dt->last_tet;
    t = dt->vtet[v];
    if (vt3__is_inf(dt, t))
        t = dt->tet[t].n[3] >> 2; /* the finite tetrahedron under the hull triangle */
    return t;
}

/* Walk towards the lattice point p (remembering stochastic visibility walk): cross a
 * face that has p strictly on its far side, never back through the face just crossed,
 * trying the faces from a pseudo-random one. */
static uint32_t walk_i(const vt_delaunay3 *dt, uint32_t t, struct vt3__pt p)
{
    uint32_t came = 4, rnd = 0x9E3779B9u;
    size_t steps = 0, limit = dt->ntet + 64;
    if (vt3__is_inf(dt, t))
        t = dt->tet[t].n[3] >> 2;
    for (;;) {
        const struct vt3__tet *T = &dt->tet[t];
        struct vt3__pt q[4];
        uint32_t next = VT3__NONE, k, j0;
#if defined(__GNUC__)
        /* the next tetrahedron is one of these: fetch them while the tests run */
        __builtin_prefetch(&dt->tet[T->n[0] >> 2]);
        __builtin_prefetch(&dt->tet[T->n[1] >> 2]);
        __builtin_prefetch(&dt->tet[T->n[2] >> 2]);
        __builtin_prefetch(&dt->tet[T->n[3] >> 2]);
#endif
        q[0] = site_pt(dt, T->v[0]), q[1] = site_pt(dt, T->v[1]);
        q[2] = site_pt(dt, T->v[2]), q[3] = site_pt(dt, T->v[3]);
        rnd = rnd * 1664525u + 1013904223u;
        j0 = rnd >> 30;
        for (k = 0; k < 4; k++) {
            uint32_t i = (j0 + k) & 3;
            struct vt3__pt s;
            int o;
            if (i == came)
                continue;
            s = q[i];
            q[i] = p;
            o = vt3__orient3d(q[0], q[1], q[2], q[3]);
            q[i] = s;
            if (o < 0) {
                next = T->n[i];
                break;
            }
        }
        if (next == VT3__NONE)
            return t;
        t = next >> 2;
        came = next & 3;
        if (vt3__is_inf(dt, t))
            return t;
        if (++steps > limit)
            return VT3__NONE;
    }
}

uint32_t vt3__locate_q(const vt_delaunay3 *dt, struct vt3__q p, uint32_t t)
{
    uint32_t came = 4, rnd = 0x9E3779B9u;
    size_t steps = 0, limit = dt->ntet + 64;
    if (!dt->is3d)
        return VT3__NONE;
    if (t == VT3__NONE)
        t = dt->last_tet;
    if (vt3__is_inf(dt, t))
        t = dt->tet[t].n[3] >> 2;
    for (;;) {
        const struct vt3__tet *T = &dt->tet[t];
        uint32_t next = VT3__NONE, k, j0;
        rnd = rnd * 1664525u + 1013904223u;
        j0 = rnd >> 30;
        for (k = 0; k < 4; k++) {
            uint32_t i = (j0 + k) & 3;
            struct vt3__pt f[3];
            int j, m = 0, o;
            if (i == came)
                continue;
            /* orient3d of the tetrahedron with v[i] replaced by q: with the other three
             * in slot order, moving q from slot i to slot 3 takes 3 - i transpositions */
            for (j = 0; j < 4; j++)
                if ((uint32_t)j != i)
                    f[m++] = site_pt(dt, T->v[j]);
            o = vt3__orient3d_q(f[0], f[1], f[2], p);
            if (i == 0 || i == 2)
                o = -o;
            if (o < 0) {
                next = T->n[i];
                break;
            }
        }
        if (next == VT3__NONE)
            return t;
        t = next >> 2;
        came = next & 3;
        if (vt3__is_inf(dt, t))
            return t;
        if (++steps > limit)
            return VT3__NONE;
    }
}

/* ---- insertion --------------------------------------------------------------------- */

static int grow_u32(vt_delaunay3 *dt, uint32_t **p, size_t *cap, size_t need)
{
    return vt__grow(&dt->al, (void **)p, cap, need, sizeof **p);
}

/*
 * The new tetrahedron built on face f (p in slot f) meets its new neighbours across
 * its faces k != f, each holding p and one edge of the boundary triangle.  CYCLE[f]
 * lists the triangle's slots so that (p, a, b), (p, b, c), (p, c, a) are the outward
 * orientations of the faces c, a and b: the two new tetrahedra sharing a face see it
 * with opposite orientations, hence its boundary edge in opposite directions.
 */
static const uint8_t CYCLE[4][3] = { { 1, 3, 2 }, { 0, 2, 3 }, { 0, 3, 1 }, { 0, 1, 2 } };

/* Put back the incident tetrahedra overwritten by local ids (failure paths only). */
static void restore_vtet(vt_delaunay3 *dt, size_t nl)
{
    size_t l;
    for (l = 1; l < nl; l++)
        dt->vtet[dt->lvert[l]] = dt->lold[l];
}

/* The local id of boundary vertex x, assigned on first sight and kept in vtet[x] (which
 * the write phase rewrites anyway); 0 is INF.  VT3__NONE when out of memory. */
static inline uint32_t local_id(vt_delaunay3 *dt, uint32_t x, size_t *nl)
{
    uint32_t w;
    if (x == VT3__INF)
        return 0;
    w = dt->vtet[x];
    if (w & VT3__LFLAG)
        return w & ~VT3__LFLAG;
    if (*nl >= dt->cap_lv) {
        size_t c1 = dt->cap_lv, c2 = dt->cap_lv;
        if (vt__grow(&dt->al, (void **)&dt->lvert, &c1, *nl + 1, sizeof *dt->lvert) ||
            vt__grow(&dt->al, (void **)&dt->lold, &c2, *nl + 1, sizeof *dt->lold))
            return VT3__NONE;
        dt->cap_lv = c1 < c2 ? c1 : c2;
    }
    dt->lvert[*nl] = x, dt->lold[*nl] = w;
    dt->vtet[x] = VT3__LFLAG | (uint32_t)*nl;
    return (uint32_t)(*nl)++;
}

/* One directed boundary edge a -> b on face k of new tetrahedron i: the second face of
 * an edge finds the first in the reverse entry and clears it.  0 on a directed edge
 * seen twice (not a sphere). */
static inline int link_edge(struct vt3__bface *bnd, const uint32_t *slot, uint32_t *tab, size_t L,
                            uint32_t a, uint32_t b, uint32_t i, uint32_t k, size_t *matched)
{
    uint32_t *rev = &tab[(size_t)b * L + a], e = *rev;
    if (e) {
        uint32_t o = e - 1;
        /* the final encodings: the slots are already chosen */
        bnd[i].link[k] = 4 * slot[o >> 2] + (o & 3);
        bnd[o >> 2].link[o & 3] = 4 * slot[i] + k;
        *rev = 0;
        (*matched)++;
        return 1;
    }
    if (tab[(size_t)a * L + b])
        return 0;
    tab[(size_t)a * L + b] = 4 * i + k + 1;
    return 1;
}

/*
 * Link the new tetrahedra across the boundary edges: directed edges between local ids
 * index an L x L table, which is all zero again after a successful insertion (every
 * edge is matched, and matching clears it) and so never needs clearing.  Every edge of
 * the boundary - a triangulated sphere - must come exactly once in each direction.
 * @return VT_OK, VT_E_NOMEM, VT_E_CHECK.
 */
static int link_boundary(vt_delaunay3 *dt, size_t nb, size_t nl)
{
    struct vt3__bface *bnd = dt->bnd;
    const uint32_t *slot = dt->slot;
    uint32_t *tab;
    size_t i, L = nl, matched = 0;
    if (L * L > dt->cap_ltab) {
        size_t cap = dt->cap_ltab ? dt->cap_ltab : 1024;
        uint32_t *t2;
        while (cap < L * L)
            cap *= 2;
        t2 = vt__alloc(&dt->al, cap * sizeof *t2);
        if (!t2)
            return VT_E_NOMEM;
        memset(t2, 0, cap * sizeof *t2);
        vt__free(&dt->al, dt->ltab);
        dt->ltab = t2, dt->cap_ltab = cap;
    }
    tab = dt->ltab;
    for (i = 0; i < nb; i++) {
        const struct vt3__bface *B = &bnd[i];
        const uint8_t *c = CYCLE[B->f];
        uint32_t la = B->lid[0], lb = B->lid[1], lc = B->lid[2], ii = (uint32_t)i;
        if (!link_edge(bnd, slot, tab, L, la, lb, ii, c[2], &matched) ||
            !link_edge(bnd, slot, tab, L, lb, lc, ii, c[0], &matched) ||
            !link_edge(bnd, slot, tab, L, lc, la, ii, c[1], &matched))
            break;
    }
    if (i < nb || 2 * matched != 3 * nb) {
        memset(tab, 0, L * L * sizeof *tab);
        return VT_E_CHECK;
    }
    return VT_OK;
}

static uint32_t pop_slot(vt_delaunay3 *dt)
{
    if (dt->nfree)
        return dt->freel[--dt->nfree];
    return (uint32_t)dt->ntet++;
}

/* Capacity must have been reserved (insert_site does before any write). */
static void push_slot(vt_delaunay3 *dt, uint32_t s)
{
    dt->tet[s].v[0] = VT3__FREE;
    dt->tet[s].v[1] = dt->tet[s].v[2] = dt->tet[s].v[3] = VT3__FREE;
    dt->freel[dt->nfree++] = s;
}

static inline void prefetch_w(const struct vt3__tet *T)
{
#if defined(__GNUC__)
    __builtin_prefetch(T, 1);
#else
    (void)T;
#endif
}

static inline void prefetch_tet(const struct vt3__tet *T)
{
#if defined(__GNUC__)
    __builtin_prefetch(T);
#else
    (void)T;
#endif
}

/* Undo an abandoned insertion's marks (nothing else was written). */
static void abandon(vt_delaunay3 *dt, size_t ncav, size_t nout)
{
    size_t i;
    for (i = 0; i < ncav; i++)
        dt->tet[dt->cav[i]].v[0] &= ~VT3__MARK;
    for (i = 0; i < nout; i++)
        dt->tet[dt->outl[i]].v[1] &= ~VT3__MARK;
}

/* Grow the boundary list by one (cold path). */
static int grow_bnd(vt_delaunay3 *dt, struct vt3__bface **bnd, size_t *cap)
{
    int r = vt__grow(&dt->al, (void **)&dt->bnd, &dt->cap_bnd, dt->cap_bnd + 1, sizeof *dt->bnd);
    *bnd = dt->bnd, *cap = dt->cap_bnd;
    return r;
}

/* Record boundary face f of cavity tetrahedron U: the new tetrahedron is U with v[f]
 * replaced by the new site. */
static inline void new_face(struct vt3__bface *B, const struct vt3__tet *U, uint32_t f, uint32_t id)
{
    B->v[0] = U->v[0] & ~VT3__MARK;
    B->v[1] = U->v[1] & ~VT3__MARK;
    B->v[2] = U->v[2];
    B->v[3] = U->v[3];
    B->v[f] = id;
    B->f = f;
    B->out = U->n[f];
    B->link[f] = 0; /* read (harmlessly) by the unrolled write */
}

/* Insert site `id` (position already in pts) into the 3-D mesh, walking from `start`. */
static int insert_site(vt_delaunay3 *dt, uint32_t id, uint32_t start, uint32_t *dup)
{
    const struct vt3__pt *P = dt->pts;
    struct vt3__pt p = P[id];
    struct vt3__tet *tet;
    struct vt3__bface *bnd;
    uint32_t *cav, *outl;
    size_t ncav = 0, nout = 0, nb = 0, ninf_old = 0, nl = 1, i, cap_cav, cap_outl, cap_bnd;
    uint32_t t;
    int r;

    if (dt->cap_cav < 64 &&
        ((r = grow_u32(dt, &dt->cav, &dt->cap_cav, 256)) != VT_OK ||
         (r = grow_u32(dt, &dt->outl, &dt->cap_outl, 256)) != VT_OK ||
         (r = vt__grow(&dt->al, (void **)&dt->bnd, &dt->cap_bnd, 256, sizeof *dt->bnd)) != VT_OK))
        return r;
    if (start == VT3__NONE)
        start = dt->last_tet;
    t = walk_i(dt, start, p);
    if (t == VT3__NONE) {
        set_err(dt, "point location did not terminate (broken mesh)");
        return VT_E_CHECK;
    }
    tet = dt->tet;
    if (tet[t].v[3] != VT3__INF) {
        const uint32_t *v = tet[t].v;
        for (i = 0; i < 4; i++)
            if (vt3__pt_eq(P[v[i]], p)) {
                *dup = v[i];
                return VT_E_DUPLICATE;
            }
    }

    /* Cavity: breadth first over the conflict region.  The located tetrahedron holds p
     * (closed, not at a vertex), so p is strictly inside its circumsphere; an infinite
     * one sees p strictly.  Conflict: p strictly outside an infinite tetrahedron's hull
     * triangle or coplanar and inside its perturbed circumcircle; inside a finite one's
     * perturbed circumsphere.  Each member's untested neighbours are tested together,
     * finite ones in pairs through the 2-lane filter; each boundary face is recorded at
     * once (the new tetrahedron's vertices and the outside neighbour); the neighbours of
     * each new member are prefetched: they are tested next. */
    cav = dt->cav, outl = dt->outl, bnd = dt->bnd;
    cap_cav = dt->cap_cav, cap_outl = dt->cap_outl, cap_bnd = dt->cap_bnd;
    tet[t].v[0] |= VT3__MARK;
    cav[ncav++] = t;
    for (i = 0; i < ncav; i++) {
        uint32_t u = cav[i], f, cand[4], cf[4], nc = 0, j;
        struct vt3__tet *U = &tet[u];
        int res[4];
        ninf_old += U->v[3] == VT3__INF;
        for (f = 0; f < 4; f++) {
            uint32_t w = U->n[f] >> 2;
            const struct vt3__tet *W = &tet[w];
            if (W->v[0] & VT3__MARK)
                continue;
            if (!(W->v[1] & VT3__MARK)) {
                cand[nc] = w, cf[nc++] = f;
                continue;
            }
            if (nb == cap_bnd && (r = grow_bnd(dt, &bnd, &cap_bnd)) != VT_OK)
                goto fail;
            new_face(&bnd[nb++], U, f, id);
        }
        for (j = 0; j < nc;) {
            const uint32_t *va = tet[cand[j]].v;
            if (va[3] == VT3__INF) {
                res[j++] = vt3__inf_conflict(P[va[0]], P[va[1]], P[va[2]], p);
            } else if (j + 1 < nc && tet[cand[j + 1]].v[3] != VT3__INF) {
                const uint32_t *vb = tet[cand[j + 1]].v;
                const struct vt3__pt *ta[4] = { &P[va[0]], &P[va[1]], &P[va[2]], &P[va[3]] };
                const struct vt3__pt *tb[4] = { &P[vb[0]], &P[vb[1]], &P[vb[2]], &P[vb[3]] };
                int s2[2];
                vt3__insphere_filter2(ta, tb, p, s2);
                if (s2[0] == 0 || s2[0] == 2)
                    s2[0] = (s2[0] ? vt3__insphere_sos_zero
                                   : vt3__insphere_sos)(P[va[0]], P[va[1]], P[va[2]], P[va[3]], p);
                if (s2[1] == 0 || s2[1] == 2)
                    s2[1] = (s2[1] ? vt3__insphere_sos_zero
                                   : vt3__insphere_sos)(P[vb[0]], P[vb[1]], P[vb[2]], P[vb[3]], p);
                res[j] = s2[0] > 0, res[j + 1] = s2[1] > 0;
                j += 2;
            } else {
                int s1 = vt3__insphere_filter(&P[va[0]], &P[va[1]], &P[va[2]], &P[va[3]], p);
                if (s1 == 0 || s1 == 2)
                    s1 = (s1 ? vt3__insphere_sos_zero : vt3__insphere_sos)(P[va[0]], P[va[1]],
                                                                           P[va[2]], P[va[3]], p);
                res[j++] = s1 > 0;
            }
        }
        for (j = 0; j < nc; j++) {
            uint32_t w = cand[j];
            struct vt3__tet *W = &tet[w];
            if (res[j]) {
                if (ncav == cap_cav) {
                    if ((r = grow_u32(dt, &dt->cav, &dt->cap_cav, ncav + 1)) != VT_OK)
                        goto fail;
                    cav = dt->cav, cap_cav = dt->cap_cav;
                }
                if (ncav >= dt->ntet) {
                    r = VT_E_CHECK;
                    goto fail;
                }
                W->v[0] |= VT3__MARK;
                cav[ncav++] = w;
                prefetch_tet(&tet[W->n[0] >> 2]);
                prefetch_tet(&tet[W->n[1] >> 2]);
                prefetch_tet(&tet[W->n[2] >> 2]);
                prefetch_tet(&tet[W->n[3] >> 2]);
                continue;
            }
            if (nout == cap_outl) {
                if ((r = grow_u32(dt, &dt->outl, &dt->cap_outl, nout + 1)) != VT_OK)
                    goto fail;
                outl = dt->outl, cap_outl = dt->cap_outl;
            }
            W->v[1] |= VT3__MARK;
            outl[nout++] = w;
            if (nb == cap_bnd && (r = grow_bnd(dt, &bnd, &cap_bnd)) != VT_OK)
                goto fail;
            new_face(&bnd[nb++], U, cf[j], id);
        }
    }
    /* local ids of the boundary vertices (for link_boundary) */
    for (i = 0; i < nb; i++) {
        struct vt3__bface *B = &bnd[i];
        const uint8_t *c = CYCLE[B->f];
        uint32_t l0 = local_id(dt, B->v[c[0]], &nl), l1 = local_id(dt, B->v[c[1]], &nl),
                 l2 = local_id(dt, B->v[c[2]], &nl);
        if (l0 == VT3__NONE || l1 == VT3__NONE || l2 == VT3__NONE) {
            r = VT_E_NOMEM;
            goto fail;
        }
        B->lid[0] = l0, B->lid[1] = l1, B->lid[2] = l2;
    }

    /* Everything that can fail happens before the first write.  The new tetrahedra's
     * slots are chosen first (undone by restoring two counters) and prefetched for
     * writing: the fresh ones are cold, and linking takes long enough to hide that. */
    if ((nb > dt->cap_slot && (r = grow_u32(dt, &dt->slot, &dt->cap_slot, nb)) != VT_OK) ||
        (nb > ncav && (r = reserve_tets(dt, nb - ncav)) != VT_OK) ||
        (ncav > nb && dt->nfree + (ncav - nb) > dt->cap_free &&
         (r = grow_u32(dt, &dt->freel, &dt->cap_free, dt->nfree + (ncav - nb))) != VT_OK))
        goto fail;
    tet = dt->tet;
    {
        size_t ntet0 = dt->ntet, nfree0 = dt->nfree;
        uint32_t *slot = dt->slot;
        for (i = 0; i < nb; i++) {
            slot[i] = i < ncav ? cav[i] : pop_slot(dt);
            if (i >= ncav)
                prefetch_w(&tet[slot[i]]);
        }
        if ((r = link_boundary(dt, nb, nl)) != VT_OK) {
            dt->ntet = ntet0, dt->nfree = nfree0;
            if (r == VT_E_CHECK)
                set_err(dt,
                        "cavity of %zu tetrahedra with %zu boundary faces is not a ball "
                        "(broken mesh)",
                        ncav, nb);
            goto fail;
        }
    }

    /* Write: reuse the cavity's slots, then free or fresh ones.  Every boundary vertex
     * lies on a finite new tetrahedron (its faces around it on the cavity boundary form
     * a cycle, which cannot run through INF all the way), so the incident tetrahedra
     * are refreshed from the finite ones, gathered by local id (lold is free again),
     * then written once per vertex. */
    {
        uint32_t *slot = dt->slot, *vtet = dt->vtet, *lslot = dt->lold, last = VT3__NONE;
        size_t ninf_new = 0;
        for (i = nb; i < ncav; i++)
            push_slot(dt, cav[i]);
        for (i = 0; i < nb; i++) {
            const struct vt3__bface *B = &bnd[i];
            uint32_t s = slot[i], f = B->f;
            struct vt3__tet *S = &tet[s];
            S->v[0] = B->v[0], S->v[1] = B->v[1], S->v[2] = B->v[2], S->v[3] = B->v[3];
            S->n[0] = B->link[0], S->n[1] = B->link[1], S->n[2] = B->link[2];
            S->n[3] = B->link[3];
            S->n[f] = B->out;
            tet[B->out >> 2].n[B->out & 3] = 4 * s + f;
            if (B->v[3] == VT3__INF) {
                ninf_new++;
            } else {
                lslot[B->lid[0]] = s, lslot[B->lid[1]] = s, lslot[B->lid[2]] = s;
                last = s;
            }
        }
        vtet[id] = last;
        for (i = 1; i < nl; i++)
            vtet[dt->lvert[i]] = lslot[i];
        dt->ninf += ninf_new - ninf_old;
        dt->nfinite += (nb - ninf_new) - (ncav - ninf_old);
        dt->last_tet = last;
    }
    for (i = 0; i < nout; i++)
        tet[outl[i]].v[1] &= ~VT3__MARK;
    return VT_OK;

fail:
    restore_vtet(dt, nl);
    abandon(dt, ncav, nout);
    return r;
}

/* ---- pending sites (fewer than four non-coplanar) ------------------------------------ */

static size_t pos_hash(struct vt3__pt p)
{
    uint64_t h = ((uint64_t)(uint32_t)p.x << 42 ^ (uint64_t)(uint32_t)p.y << 21 ^ (uint32_t)p.z) *
                 0x9E3779B97F4A7C15ull;
    return (size_t)(h ^ (h >> 29));
}

static uint32_t pending_find(const vt_delaunay3 *dt, struct vt3__pt p)
{
    size_t mask, i;
    if (!dt->cap_phash)
        return VT3__NONE;
    mask = dt->cap_phash - 1;
    for (i = pos_hash(p) & mask; dt->phash[i] != VT3__NONE; i = (i + 1) & mask)
        if (vt3__pt_eq(dt->pts[dt->phash[i]], p))
            return dt->phash[i];
    return VT3__NONE;
}

static void phash_put(vt_delaunay3 *dt, uint32_t id)
{
    size_t mask = dt->cap_phash - 1, i;
    for (i = pos_hash(dt->pts[id]) & mask; dt->phash[i] != VT3__NONE; i = (i + 1) & mask)
        ;
    dt->phash[i] = id;
}

static int phash_rebuild(vt_delaunay3 *dt, size_t want)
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
        h[i] = VT3__NONE;
    for (i = 0; i < dt->npending; i++)
        phash_put(dt, dt->pending[i]);
    return VT_OK;
}

static int collinear(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c)
{
    int64_t ux = (int64_t)b.x - a.x, uy = (int64_t)b.y - a.y, uz = (int64_t)b.z - a.z;
    int64_t vx = (int64_t)c.x - a.x, vy = (int64_t)c.y - a.y, vz = (int64_t)c.z - a.z;
    return uy * vz - uz * vy == 0 && uz * vx - ux * vz == 0 && ux * vy - uy * vx == 0;
}

/* The face of tetrahedron v opposite slot i, as an unordered key (sorted triple). */
static void face_key(const uint32_t *v, int i, uint32_t out[3])
{
    int j, m = 0;
    for (j = 0; j < 4; j++)
        if (j != i)
            out[m++] = v[j];
    for (j = 0; j < 2; j++) {
        int k;
        for (k = 0; k < 2 - j; k++)
            if (out[k] > out[k + 1]) {
                uint32_t t = out[k];
                out[k] = out[k + 1];
                out[k + 1] = t;
            }
    }
}

/* The infinite tetrahedron over face i of the positively oriented tetrahedron v:
 * INF takes slot i (on v[i]'s side), a swap of two finite slots puts it outside, and
 * an even permutation moves it to slot 3. */
static void inf_tet(const uint32_t *v, int i, uint32_t *out)
{
    uint32_t w[4], t;
    int s1, s2;
    memcpy(w, v, sizeof w);
    w[i] = VT3__INF;
    s1 = i == 0 ? 1 : 0;
    s2 = (i == 0 || i == 1) ? 2 : 1;
    t = w[s1], w[s1] = w[s2], w[s2] = t;
    if (w[0] == VT3__INF) { /* (I,y,z,w) -> (w,z,y,I) */
        out[0] = w[3], out[1] = w[2], out[2] = w[1], out[3] = w[0];
    } else if (w[1] == VT3__INF) { /* (x,I,z,w) -> (x,z,w,I) */
        out[0] = w[0], out[1] = w[2], out[2] = w[3], out[3] = w[1];
    } else if (w[2] == VT3__INF) { /* (x,y,I,w) -> (x,w,y,I) */
        out[0] = w[0], out[1] = w[3], out[2] = w[1], out[3] = w[2];
    } else {
        memcpy(out, w, sizeof w);
    }
}

struct keyed_id {
    struct vt3__pt p;
    uint32_t id;
};

static int cmp_keyed(const void *a, const void *b)
{
    const struct keyed_id *p = a, *q = b;
    if (vt3__pt_less(p->p, q->p))
        return -1;
    return vt3__pt_less(q->p, p->p);
}

/* The first non-coplanar site `id` arrived: build the first tetrahedron and its four
 * infinite neighbours, then insert the other pending sites (all in one plane, which is
 * now a supporting plane of the hull) in lexicographic order. */
static int promote(vt_delaunay3 *dt, uint32_t id)
{
    uint32_t a = dt->pending[0], b = dt->pending[1], c = dt->pending[dt->pc], d = id;
    uint32_t v[5][4], t0;
    size_t rest = 0, i, j;
    struct keyed_id *k = NULL;
    int r, x, y;

    if ((r = reserve_tets(dt, 5 + 7 * dt->npending)) != VT_OK)
        return r;
    if (dt->npending > 3) {
        k = vt__alloc(&dt->al, (dt->npending - 3) * sizeof *k);
        if (!k)
            return VT_E_NOMEM;
        for (i = 0; i < dt->npending; i++) {
            uint32_t s = dt->pending[i];
            if (i == 0 || i == 1 || i == dt->pc)
                continue;
            k[rest].p = dt->pts[s], k[rest].id = s;
            rest++;
        }
        qsort(k, rest, sizeof *k, cmp_keyed);
    }
    if (vt3__orient3d(site_pt(dt, a), site_pt(dt, b), site_pt(dt, c), site_pt(dt, d)) < 0) {
        uint32_t s = a;
        a = b, b = s;
    }
    v[0][0] = a, v[0][1] = b, v[0][2] = c, v[0][3] = d;
    for (i = 0; i < 4; i++)
        inf_tet(v[0], (int)i, v[i + 1]);
    t0 = (uint32_t)dt->ntet;
    for (i = 0; i < 5; i++) {
        struct vt3__tet *T = &dt->tet[t0 + i];
        memcpy(T->v, v[i], sizeof T->v);
        for (x = 0; x < 4; x++)
            T->n[x] = VT3__NONE;
    }
    /* link by matching faces (5 tetrahedra, 20 faces) */
    for (i = 0; i < 5; i++)
        for (x = 0; x < 4; x++)
            for (j = i + 1; j < 5; j++)
                for (y = 0; y < 4; y++) {
                    uint32_t f1[3], f2[3];
                    face_key(v[i], x, f1);
                    face_key(v[j], y, f2);
                    if (!memcmp(f1, f2, sizeof f1)) {
                        dt->tet[t0 + i].n[x] = 4 * (t0 + (uint32_t)j) + (uint32_t)y;
                        dt->tet[t0 + j].n[y] = 4 * (t0 + (uint32_t)i) + (uint32_t)x;
                    }
                }
    dt->ntet += 5;
    dt->nfinite = 1, dt->ninf = 4;
    dt->last_tet = t0;
    dt->vtet[a] = dt->vtet[b] = dt->vtet[c] = dt->vtet[d] = t0;
    dt->is3d = 1;
    r = VT_OK;
    for (i = 0; i < rest && r == VT_OK; i++) {
        uint32_t dup = VT3__NONE;
        r = insert_site(dt, k[i].id, VT3__NONE, &dup); /* distinct: never a duplicate */
    }
    vt__free(&dt->al, k);
    if (r != VT_OK) {
        /* All or nothing: back to the pending state (the mesh held nothing before). */
        for (i = 0; i < dt->npending; i++)
            dt->vtet[dt->pending[i]] = VT3__NONE;
        dt->vtet[d] = VT3__NONE;
        dt->ntet = 0, dt->nfree = 0;
        dt->nfinite = dt->ninf = 0;
        dt->last_tet = VT3__NONE;
        dt->is3d = 0;
        return r;
    }
    vt__free(&dt->al, dt->pending);
    vt__free(&dt->al, dt->phash);
    dt->pending = NULL, dt->phash = NULL;
    dt->npending = dt->cap_pending = dt->cap_phash = 0;
    dt->pc = SIZE_MAX;
    return VT_OK;
}

static int pending_add(vt_delaunay3 *dt, uint32_t id, uint32_t *dup)
{
    struct vt3__pt p = dt->pts[id];
    uint32_t d = pending_find(dt, p);
    int r;

    if (d != VT3__NONE) {
        *dup = d;
        return VT_E_DUPLICATE;
    }
    if (dt->pc != SIZE_MAX &&
        vt3__orient3d(site_pt(dt, dt->pending[0]), site_pt(dt, dt->pending[1]),
                      site_pt(dt, dt->pending[dt->pc]), p) != 0)
        return promote(dt, id);
    r = vt__grow(&dt->al, (void **)&dt->pending, &dt->cap_pending, dt->npending + 1,
                 sizeof *dt->pending);
    if (r != VT_OK)
        return r;
    if (2 * (dt->npending + 1) > dt->cap_phash && (r = phash_rebuild(dt, dt->npending + 1)))
        return r;
    if (dt->pc == SIZE_MAX && dt->npending >= 2 &&
        !collinear(site_pt(dt, dt->pending[0]), site_pt(dt, dt->pending[1]), p))
        dt->pc = dt->npending;
    dt->pending[dt->npending++] = id;
    phash_put(dt, id);
    return VT_OK;
}
/* ---- public insertion ----------------------------------------------------------------- */

static int coord_ok(int32_t x, int32_t y, int32_t z)
{
    return x >= 0 && x <= VT3__COORD_MAX && y >= 0 && y <= VT3__COORD_MAX && z >= 0 &&
           z <= VT3__COORD_MAX;
}

static int insert_any(vt_delaunay3 *dt, uint32_t id, uint32_t start, uint32_t *dup)
{
    if (!dt->is3d)
        return pending_add(dt, id, dup);
    return insert_site(dt, id, start, dup);
}

int vt_delaunay3_insert(vt_delaunay3 *dt, int32_t x, int32_t y, int32_t z, uint32_t hint,
                        uint32_t *id)
{
    uint32_t nid, dup = VT3__NONE;
    int r;

    if (!dt)
        return VT_E_INVALID;
    dt->errmsg[0] = 0;
    if (!coord_ok(x, y, z)) {
        set_err(dt, "point (%ld, %ld, %ld) is outside the lattice [0, %ld]^3", (long)x, (long)y,
                (long)z, (long)VT3__COORD_MAX);
        return VT_E_RANGE;
    }
    if (hint != VT3__NONE && hint >= dt->npts) {
        set_err(dt, "hint %lu is not a site", (unsigned long)hint);
        return VT_E_INVALID;
    }
    if (dt->npts >= VT3__MAX_SITES)
        return VT_E_NOMEM;
    if ((r = reserve_pts(dt, dt->npts + 1)) != VT_OK)
        return r;
    nid = (uint32_t)dt->npts;
    dt->pts[nid].x = x, dt->pts[nid].y = y, dt->pts[nid].z = z;
    dt->vtet[nid] = VT3__NONE;
    r = insert_any(dt, nid, vt3__start_tet(dt, hint), &dup);
    if (r == VT_OK) {
        dt->npts++;
        if (id)
            *id = nid;
    } else if (r == VT_E_DUPLICATE) {
        set_err(dt, "point (%ld, %ld, %ld) is already site %lu", (long)x, (long)y, (long)z,
                (unsigned long)dup);
        if (id)
            *id = dup;
    }
    return r;
}

int vt_delaunay3_insert_batch(vt_delaunay3 *dt, size_t n, const int32_t *xyz, uint32_t *ids,
                              size_t *nduplicates)
{
    size_t i, ndup = 0, base;
    uint32_t *order = NULL;
    int r;

    if (nduplicates)
        *nduplicates = 0;
    if (!dt || (n && !xyz))
        return VT_E_INVALID;
    dt->errmsg[0] = 0;
    if (n == 0)
        return VT_OK;
    if (n > VT3__MAX_SITES - dt->npts)
        return VT_E_NOMEM;
    for (i = 0; i < n; i++)
        if (!coord_ok(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2])) {
            set_err(dt, "point %zu at (%ld, %ld, %ld) is outside the lattice [0, %ld]^3", i,
                    (long)xyz[3 * i], (long)xyz[3 * i + 1], (long)xyz[3 * i + 2],
                    (long)VT3__COORD_MAX);
            return VT_E_RANGE;
        }
    if ((r = reserve_pts(dt, dt->npts + n)) != VT_OK)
        return r;
    order = vt__alloc(&dt->al, n * sizeof *order);
    if (!order)
        return VT_E_NOMEM;
    if ((r = vt3__spatial_sort(&dt->al, xyz, n, order)) != VT_OK)
        goto out;
    /* About 6.8 tetrahedra per site for uniform points (fewer on lattices); reserving
     * once costs no memory until the slots are touched. */
    if (n < VT3__MAX_TETS / 7 && (r = reserve_tets(dt, 7 * n + 16)) != VT_OK)
        goto out;
    if (ids)
        for (i = 0; i < n; i++)
            ids[i] = VT3__NONE;
    /* Sites are numbered in insertion order, so that mesh neighbours - inserted close
     * together along the curve - sit close together in the coordinate array.  The
     * sorted positions go behind the current sites first; without `ids` the
     * permutation is not needed any more and its memory is returned at once. */
    base = dt->npts;
    for (i = 0; i < n; i++) {
        const int32_t *p = xyz + 3 * (size_t)order[i];
        dt->pts[base + i].x = p[0], dt->pts[base + i].y = p[1], dt->pts[base + i].z = p[2];
    }
    if (!ids) {
        vt__free(&dt->al, order);
        order = NULL;
    }
    for (i = 0; i < n; i++) {
        uint32_t id = (uint32_t)dt->npts, dup = VT3__NONE;
        dt->pts[id] = dt->pts[base + i]; /* id <= base + i: only consumed entries move */
        dt->vtet[id] = VT3__NONE;
        r = insert_any(dt, id, VT3__NONE, &dup);
        if (r == VT_OK) {
            dt->npts++;
            if (ids)
                ids[order[i]] = id;
        } else if (r == VT_E_DUPLICATE) {
            ndup++;
            if (ids)
                ids[order[i]] = dup;
            r = VT_OK;
        } else {
            if (ids)
                set_err(dt, "batch insertion stopped at point %lu: %s", (unsigned long)order[i],
                        vt_strerror(r));
            else
                set_err(dt, "batch insertion stopped after %zu of %zu points: %s", i, n,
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

/* ---- queries ---------------------------------------------------------------------------- */

size_t vt_delaunay3_site_count(const vt_delaunay3 *dt)
{
    return dt ? dt->npts : 0;
}
size_t vt_delaunay3_tet_count(const vt_delaunay3 *dt)
{
    return dt ? dt->nfinite : 0;
}
size_t vt_delaunay3_hull_count(const vt_delaunay3 *dt)
{
    return dt ? dt->ninf : 0;
}
bool vt_delaunay3_is_3d(const vt_delaunay3 *dt)
{
    return dt && dt->is3d;
}
const char *vt_delaunay3_errmsg(const vt_delaunay3 *dt)
{
    return dt ? dt->errmsg : "";
}

int vt_delaunay3_site(const vt_delaunay3 *dt, uint32_t id, int32_t xyz[3])
{
    if (!dt || id >= dt->npts)
        return VT_E_NOT_FOUND;
    if (xyz) {
        xyz[0] = dt->pts[id].x;
        xyz[1] = dt->pts[id].y;
        xyz[2] = dt->pts[id].z;
    }
    return VT_OK;
}

static int slot_live(const vt_delaunay3 *dt, size_t t)
{
    return dt->tet[t].v[0] != VT3__FREE;
}

int vt_delaunay3_tets(const vt_delaunay3 *dt, uint32_t *tet, size_t cap, size_t *count)
{
    size_t t, k = 0;
    if (!dt || !count || (cap && !tet))
        return VT_E_INVALID;
    *count = dt->nfinite;
    if (cap < dt->nfinite)
        return VT_E_DST_TOO_SMALL;
    for (t = 0; t < dt->ntet; t++) {
        if (!slot_live(dt, t) || vt3__is_inf(dt, (uint32_t)t))
            continue;
        memcpy(tet + 4 * k, dt->tet[t].v, 4 * sizeof *tet);
        k++;
    }
    return VT_OK;
}

int vt_delaunay3_hull(const vt_delaunay3 *dt, uint32_t *tri, size_t cap, size_t *count)
{
    size_t t, k = 0;
    if (!dt || !count || (cap && !tri))
        return VT_E_INVALID;
    *count = dt->ninf;
    if (cap < dt->ninf)
        return VT_E_DST_TOO_SMALL;
    for (t = 0; t < dt->ntet; t++) {
        if (!slot_live(dt, t) || !vt3__is_inf(dt, (uint32_t)t))
            continue;
        memcpy(tri + 3 * k, dt->tet[t].v, 3 * sizeof *tri);
        k++;
    }
    return VT_OK;
}

/* ---- stars -------------------------------------------------------------------------------- */

void vt3__star_free(const struct vt_allocator *al, struct vt3__star *s)
{
    vt__free(al, s->tets);
    vt__free(al, s->set);
    memset(s, 0, sizeof *s);
}

/* The visited set of a star traversal: open addressing over (stamp << 32 | tet), valid
 * when the stamp is the current one, so a traversal never clears the table. */
static int star_set_init(const struct vt_allocator *al, struct vt3__star *s, size_t cap)
{
    if (cap > s->cap_set) {
        uint64_t *p = vt__alloc(al, cap * sizeof *p);
        if (!p)
            return VT_E_NOMEM;
        memset(p, 0, cap * sizeof *p);
        vt__free(al, s->set);
        s->set = p, s->cap_set = cap, s->stamp = 0;
    }
    if (++s->stamp == 0) {
        memset(s->set, 0, s->cap_set * sizeof *s->set);
        s->stamp = 1;
    }
    return VT_OK;
}

/* Insert t into the set; 1 if it was new. */
static int star_set_add(struct vt3__star *s, uint32_t t)
{
    size_t mask = s->cap_set - 1, h = (size_t)(t * 0x9E3779B1u) & mask;
    uint64_t e = (uint64_t)s->stamp << 32 | t;
    for (;; h = (h + 1) & mask) {
        if (s->set[h] == e)
            return 0;
        if ((uint32_t)(s->set[h] >> 32) != s->stamp) {
            s->set[h] = e;
            return 1;
        }
    }
}

int vt3__star(const vt_delaunay3 *dt, const struct vt_allocator *al, uint32_t v,
              struct vt3__star *s)
{
    size_t i;
    int r;
    s->n = 0;
    if (s->cap < 64 && (r = vt__grow(al, (void **)&s->tets, &s->cap, 64, sizeof *s->tets)))
        return r;
    if ((r = star_set_init(al, s, 256)) != VT_OK)
        return r;
    s->tets[s->n++] = dt->vtet[v];
    star_set_add(s, dt->vtet[v]);
    for (i = 0; i < s->n; i++) {
        const struct vt3__tet *T = &dt->tet[s->tets[i]];
        int k;
        for (k = 0; k < 4; k++) {
            uint32_t u;
            if (T->v[k] == v)
                continue; /* the face opposite v does not contain it */
            u = T->n[k] >> 2;
            if (!star_set_add(s, u))
                continue;
            if (s->n >= dt->ntet)
                return VT_E_CHECK;
            if (s->n == s->cap &&
                (r = vt__grow(al, (void **)&s->tets, &s->cap, s->n + 1, sizeof *s->tets)))
                return r;
            s->tets[s->n++] = u;
            T = &dt->tet[s->tets[i]];
            if (2 * s->n > s->cap_set) { /* keep the load below 1/2: rebuild */
                size_t j;
                if ((r = star_set_init(al, s, 4 * s->cap_set)) != VT_OK)
                    return r;
                for (j = 0; j < s->n; j++)
                    star_set_add(s, s->tets[j]);
            }
        }
    }
    return VT_OK;
}

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return (x > y) - (x < y);
}

int vt_delaunay3_neighbors(const vt_delaunay3 *dt, uint32_t id, uint32_t *out, size_t cap,
                           size_t *count)
{
    struct vt3__star s;
    uint32_t *tmp = NULL;
    size_t i, k = 0, m = 0, cap_tmp = 0;
    int r;
    if (!dt || !count || (cap && !out))
        return VT_E_INVALID;
    *count = 0;
    if (id >= dt->npts)
        return VT_E_NOT_FOUND;
    if (!dt->is3d)
        return VT_E_DEGENERATE;
    memset(&s, 0, sizeof s);
    if ((r = vt3__star(dt, &dt->al, id, &s)) != VT_OK)
        goto out;
    if ((r = vt__grow(&dt->al, (void **)&tmp, &cap_tmp, 3 * s.n, sizeof *tmp)) != VT_OK)
        goto out;
    for (i = 0; i < s.n; i++) {
        const uint32_t *v = dt->tet[s.tets[i]].v;
        int j;
        for (j = 0; j < 4; j++)
            if (v[j] != id && v[j] != VT3__INF)
                tmp[m++] = v[j];
    }
    qsort(tmp, m, sizeof *tmp, cmp_u32);
    for (i = 0; i < m; i++) {
        if (i > 0 && tmp[i] == tmp[i - 1])
            continue;
        if (k < cap)
            out[k] = tmp[i];
        k++;
    }
    *count = k;
    r = k <= cap ? VT_OK : VT_E_DST_TOO_SMALL;
out:
    vt__free(&dt->al, tmp);
    vt3__star_free(&dt->al, &s);
    return r;
}

/* ---- location and nearest site ---------------------------------------------------------- */

int vt_delaunay3_locate(const vt_delaunay3 *dt, double x, double y, double z, uint32_t hint,
                        uint32_t tet[4], int *where)
{
    struct vt3__q q;
    uint32_t t;
    int r, j, zeros = 0;
    if (!dt || !tet || !where)
        return VT_E_INVALID;
    q.x = x, q.y = y, q.z = z;
    if ((r = vt3__query_check(&q)) != VT_OK)
        return r;
    if (!dt->is3d)
        return VT_E_DEGENERATE;
    if (hint != VT3__NONE && hint >= dt->npts)
        return VT_E_INVALID;
    t = vt3__locate_q(dt, q, vt3__start_tet(dt, hint));
    if (t == VT3__NONE)
        return VT_E_CHECK;
    memcpy(tet, dt->tet[t].v, 4 * sizeof *tet);
    if (vt3__is_inf(dt, t)) {
        tet[3] = VT_NO_SITE3;
        *where = VT_LOC3_OUTSIDE;
        return VT_OK;
    }
    for (j = 0; j < 4; j++) {
        struct vt3__pt f[3];
        int i, m = 0;
        for (i = 0; i < 4; i++)
            if (i != j)
                f[m++] = site_pt(dt, tet[i]);
        zeros += vt3__orient3d_q(f[0], f[1], f[2], q) == 0;
    }
    *where = zeros == 0   ? VT_LOC3_INSIDE
             : zeros == 1 ? VT_LOC3_FACE
             : zeros == 2 ? VT_LOC3_EDGE
                          : VT_LOC3_VERTEX;
    return VT_OK;
}

/* Is w preferred over v as the owner of q: strictly closer, or equally close and
 * lexicographically smaller? */
static int owner_better(const vt_delaunay3 *dt, uint32_t w, uint32_t v, struct vt3__q q)
{
    int c = vt3__closer_q(site_pt(dt, w), site_pt(dt, v), q);
    return c < 0 || (c == 0 && vt3__pt_less(site_pt(dt, w), site_pt(dt, v)));
}

/*
 * Greedy descent on the Delaunay graph in the order (distance to q, lattice key).  A
 * site that is not nearest has a strictly closer Delaunay neighbour, so the descent
 * reaches the set S of nearest sites.  S lies on an empty sphere centred at q, and the
 * edges of conv(S) are strongly Delaunay (a supporting plane of an edge bends the
 * sphere into one through its two ends with every other site strictly outside), so
 * they are in every Delaunay tetrahedralisation.  The lexicographic key is a generic
 * linear order on S, and on a polytope's edge graph every vertex but the minimum of a
 * linear function has a neighbour with a smaller value (the simplex method's
 * argument); so the descent stops exactly at the canonical owner.
 */
int vt3__nearest_from(const vt_delaunay3 *dt, const struct vt_allocator *al, struct vt3__star *s,
                      struct vt3__q q, uint32_t v, uint32_t *out)
{
    size_t guard = 0;
    int moved, r;
    do {
        size_t i;
        moved = 0;
        if ((r = vt3__star(dt, al, v, s)) != VT_OK)
            return r;
        for (i = 0; i < s->n && !moved; i++) {
            const uint32_t *tv = dt->tet[s->tets[i]].v;
            int j;
            for (j = 0; j < 4; j++) {
                uint32_t w = tv[j];
                if (w == v || w == VT3__INF || !owner_better(dt, w, v, q))
                    continue;
                v = w;
                moved = 1;
                break;
            }
        }
        if (++guard > dt->npts + 1)
            return VT_E_CHECK;
    } while (moved);
    *out = v;
    return VT_OK;
}

int vt_delaunay3_nearest(const vt_delaunay3 *dt, double x, double y, double z, uint32_t hint,
                         uint32_t *site)
{
    struct vt3__q q;
    struct vt3__star s;
    uint32_t t, v, best;
    int r, j;
    if (!dt || !site)
        return VT_E_INVALID;
    q.x = x, q.y = y, q.z = z;
    if ((r = vt3__query_check(&q)) != VT_OK)
        return r;
    if (!dt->is3d)
        return VT_E_DEGENERATE;
    if (hint != VT3__NONE && hint >= dt->npts)
        return VT_E_INVALID;
    t = vt3__locate_q(dt, q, vt3__start_tet(dt, hint));
    if (t == VT3__NONE)
        return VT_E_CHECK;
    /* start from the best vertex of the located tetrahedron */
    best = dt->tet[t].v[0];
    for (j = 1; j < 4; j++) {
        v = dt->tet[t].v[j];
        if (v != VT3__INF && owner_better(dt, v, best, q))
            best = v;
    }
    memset(&s, 0, sizeof s);
    r = vt3__nearest_from(dt, &dt->al, &s, q, best, site);
    vt3__star_free(&dt->al, &s);
    return r;
}

/* ---- self-check ------------------------------------------------------------------------ */

static int check_fail(vt_delaunay3 *dt, int *r, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(dt->errmsg, sizeof dt->errmsg, fmt, ap);
    va_end(ap);
    *r = VT_E_CHECK;
    return VT_E_CHECK;
}

/* The structural part: slots, links, orientation, local Delaunay, counts. */
static int check_tets(vt_delaunay3 *dt)
{
    size_t t, nfin = 0, ninf = 0, nfree = 0;
    int r = VT_OK;
    for (t = 0; t < dt->nfree; t++) {
        uint32_t f = dt->freel[t];
        if ((size_t)f >= dt->ntet || dt->tet[f].v[0] != VT3__FREE)
            return check_fail(dt, &r, "free slot %lu is not free", (unsigned long)f);
    }
    for (t = 0; t < dt->ntet; t++)
        nfree += dt->tet[t].v[0] == VT3__FREE;
    if (nfree != dt->nfree)
        return check_fail(dt, &r, "%zu free slots, %zu on the free stack", nfree, dt->nfree);
    for (t = 0; t < dt->ntet; t++) {
        const struct vt3__tet *T = &dt->tet[t];
        struct vt3__pt P[4];
        int i, j, inf = T->v[3] == VT3__INF;
        if (!slot_live(dt, t))
            continue;
        for (i = 0; i < 4; i++) {
            if (T->v[i] & VT3__MARK)
                return check_fail(dt, &r, "tetrahedron %zu carries a stale mark", t);
            if (i == 3 && inf)
                continue;
            if (T->v[i] >= dt->npts)
                return check_fail(dt, &r, "tetrahedron %zu references site %lu beyond %zu", t,
                                  (unsigned long)T->v[i], dt->npts);
            P[i] = site_pt(dt, T->v[i]);
            for (j = 0; j < i; j++)
                if (T->v[j] == T->v[i])
                    return check_fail(dt, &r, "tetrahedron %zu repeats site %lu", t,
                                      (unsigned long)T->v[i]);
        }
        if (inf)
            ninf++;
        else
            nfin++;
        for (i = 0; i < 4; i++) {
            uint32_t e = T->n[i], u = e >> 2, fu = e & 3, f1[3], f2[3], w;
            if (u >= dt->ntet || !slot_live(dt, u) || dt->tet[u].n[fu] != 4 * t + (uint32_t)i)
                return check_fail(dt, &r, "face %d of tetrahedron %zu has a broken link", i, t);
            face_key(T->v, i, f1);
            face_key(dt->tet[u].v, (int)fu, f2);
            if (memcmp(f1, f2, sizeof f1))
                return check_fail(dt, &r, "tetrahedra %zu and %lu disagree on their shared face", t,
                                  (unsigned long)u);
            w = dt->tet[u].v[fu]; /* the vertex beyond face i */
            if (w == VT3__INF)
                continue;
            if (inf) {
                /* hull: convex and locally Delaunay in the facet planes */
                if (vt3__inf_conflict(P[0], P[1], P[2], site_pt(dt, w)))
                    return check_fail(dt, &r,
                                      "hull triangle of tetrahedron %zu sees site %lu (not "
                                      "convex / not locally Delaunay)",
                                      t, (unsigned long)w);
            } else if (vt3__insphere_sos(P[0], P[1], P[2], P[3], site_pt(dt, w)) > 0) {
                return check_fail(dt, &r, "face %d of tetrahedron %zu is not locally Delaunay", i,
                                  t);
            }
        }
        if (!inf && vt3__orient3d(P[0], P[1], P[2], P[3]) <= 0)
            return check_fail(dt, &r,
                              "tetrahedron %zu (%lu %lu %lu %lu) is not positively oriented", t,
                              (unsigned long)T->v[0], (unsigned long)T->v[1],
                              (unsigned long)T->v[2], (unsigned long)T->v[3]);
    }
    if (nfin != dt->nfinite || ninf != dt->ninf)
        return check_fail(dt, &r, "%zu finite and %zu infinite tetrahedra, expected %zu and %zu",
                          nfin, ninf, dt->nfinite, dt->ninf);
    if (nfin + ninf + nfree != dt->ntet)
        return check_fail(dt, &r, "slot count %zu, expected %zu", nfin + ninf + nfree, dt->ntet);
    return r;
}

int vt_delaunay3_check(vt_delaunay3 *dt)
{
    struct vt3__star s;
    size_t i, sum_deg = 0, sum_star = 0, hull_sites = 0, total;
    uint32_t *mark = NULL;
    int r;
    if (!dt)
        return VT_E_INVALID;
    dt->errmsg[0] = 0;
    if (!dt->is3d) {
        if (dt->ntet != 0 || dt->npending != dt->npts)
            return check_fail(dt, &r, "degenerate tetrahedralisation holds %zu slots", dt->ntet);
        return VT_OK;
    }
    if (dt->npending != 0)
        return check_fail(dt, &r, "%zu pending sites in a 3-D mesh", dt->npending);
    if (dt->last_tet >= dt->ntet || !slot_live(dt, dt->last_tet) || vt3__is_inf(dt, dt->last_tet))
        return check_fail(dt, &r, "the default walk start is not a live finite tetrahedron");
    if ((r = check_tets(dt)) != VT_OK)
        return r;
    total = dt->nfinite + dt->ninf;
    /* Every site: a valid incident tetrahedron, and a link that is a 2-sphere
     * (V - E + F = 2 with E = 3F/2: degree = 2 + star/2). */
    memset(&s, 0, sizeof s);
    mark = vt__alloc(&dt->al, (dt->npts + 1) * sizeof *mark);
    if (!mark)
        return VT_E_NOMEM;
    for (i = 0; i <= dt->npts; i++)
        mark[i] = VT3__NONE;
    for (i = 0; i < dt->npts; i++) {
        uint32_t t = dt->vtet[i], deg = 0;
        size_t k;
        int j, has_inf = 0;
        if (t >= dt->ntet || !slot_live(dt, t) ||
            (dt->tet[t].v[0] != i && dt->tet[t].v[1] != i && dt->tet[t].v[2] != i &&
             dt->tet[t].v[3] != i)) {
            check_fail(dt, &r, "site %zu has a wrong incident tetrahedron", i);
            goto out;
        }
        if ((r = vt3__star(dt, &dt->al, (uint32_t)i, &s)) != VT_OK) {
            if (r == VT_E_CHECK)
                check_fail(dt, &r, "the star of site %zu does not close", i);
            goto out;
        }
        for (k = 0; k < s.n; k++) {
            const uint32_t *v = dt->tet[s.tets[k]].v;
            for (j = 0; j < 4; j++) {
                uint32_t w = v[j], slotw = w == VT3__INF ? (uint32_t)dt->npts : w;
                if (w == i || mark[slotw] == i)
                    continue;
                mark[slotw] = (uint32_t)i;
                deg++;
                has_inf |= w == VT3__INF;
            }
        }
        if (2 * (size_t)deg != 4 + s.n) {
            check_fail(dt, &r, "the link of site %zu is not a sphere (%lu neighbours, %zu tets)", i,
                       (unsigned long)deg, s.n);
            goto out;
        }
        sum_deg += deg;
        sum_star += s.n;
        hull_sites += (size_t)has_inf;
    }
    /* The vertex at infinity: its star is every infinite tetrahedron, its link the hull
     * (a sphere: h = 2 + ninf/2), and every tetrahedron has been counted 4 times. */
    if (2 * hull_sites != 4 + dt->ninf) {
        check_fail(dt, &r, "the hull is not a sphere (%zu sites, %zu triangles)", hull_sites,
                   dt->ninf);
        goto out;
    }
    if (sum_star + dt->ninf != 4 * total) {
        check_fail(dt, &r, "stars cover %zu tetrahedron corners, expected %zu", sum_star + dt->ninf,
                   4 * total);
        goto out;
    }
    /* Euler on the 3-sphere: V - E + F - T = 0, F = 2T. */
    {
        size_t V = dt->npts + 1, E2 = sum_deg + hull_sites; /* 2E */
        if (2 * V + 2 * total != E2) {
            check_fail(dt, &r, "Euler's relation fails: V=%zu E=%zu T=%zu", V, E2 / 2, total);
            goto out;
        }
    }
    /* Small meshes: the unperturbed empty-sphere property, every tetrahedron against
     * every site (the local test above already implies it). */
    if (dt->npts <= 256) {
        size_t t;
        for (t = 0; t < dt->ntet; t++) {
            const uint32_t *v = dt->tet[t].v;
            struct vt3__pt P[4];
            int j;
            if (!slot_live(dt, t) || v[3] == VT3__INF)
                continue;
            for (j = 0; j < 4; j++)
                P[j] = site_pt(dt, v[j]);
            for (i = 0; i < dt->npts; i++)
                if (vt3__insphere(P[0], P[1], P[2], P[3], dt->pts[i]) > 0) {
                    check_fail(dt, &r, "site %zu lies inside the sphere of tetrahedron %zu", i, t);
                    goto out;
                }
        }
    }
    r = VT_OK;
out:
    vt__free(&dt->al, mark);
    vt3__star_free(&dt->al, &s);
    return r;
}

size_t vt_delaunay3_memory(const vt_delaunay3 *dt)
{
    if (!dt)
        return 0;
    return sizeof *dt + dt->cap_pts * sizeof *dt->pts + dt->cap_vtet * sizeof *dt->vtet +
           dt->cap_tet * sizeof *dt->tet + dt->cap_pending * sizeof *dt->pending +
           dt->cap_free * sizeof *dt->freel + dt->cap_phash * sizeof *dt->phash +
           (dt->cap_cav + dt->cap_outl + dt->cap_slot + 2 * dt->cap_lv + dt->cap_ltab) *
               sizeof(uint32_t) +
           dt->cap_bnd * sizeof *dt->bnd;
}
