/*
 * hierarchy.c - the selection pass of the Voronoi hierarchy (see hierarchy.h).
 *
 * State per sample: its value f, its current error e = f - Sibson(q), and (scattered
 * samples) its links in the doubly linked list of its tile; a grid tile's samples are
 * found in the box of its Voronoi tile instead (titer).  Per site: the slot of its tile
 * record (fixed-point sum of squared errors, sample count, the index of the sample
 * with the largest |error|) while the tile holds more than its site; scattered sites
 * also their value and sample (a grid site's are those of the sample it lies on).
 * Tiles only lose samples to newer ones, so a tile down to its site stays so: its
 * record (count 1, its site's squared error, no maximum) is implied and its slot goes
 * back - most sites' late in a run (tile_free).  Two indexed max-heaps order the
 * tiles: heap 0 by the rule's squared-error key (mean for l2, sum for l2sum), heap 1
 * by max |error| (the linf rule and the global Einf).
 *
 * One step: the top tile of the rule's heap names the sample to insert;
 * the sample set (src/interp/samples.c) reports exactly the samples whose value can
 * change and those whose tile changed; we move the latter between tile lists and
 * re-evaluate the former (grids: by local terms, src/interp/nn_raster.c, in blocks of
 * rows on the pool's threads - for large tiles while the set is still being found,
 * src/encoder/feed.c; scattered samples and the few hull-edge samples: the canonical
 * Sibson interpolant), digesting the new values in order into tile sums and maxima
 * (kept lazily: a lowered maximum leaves a bound), and re-key the affected tiles in
 * both heaps.  Costs are proportional to what changed (the created circumcircles and
 * the affected tiles), never a full pass.
 */
#include "voroterra/hierarchy.h"
#include "voroterra/delaunay.h"
#include "voroterra/sibson.h"

#include <math.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "common/annotate.h"
#include "common/sort.h"
#include "delaunay/dt_internal.h"
#include "encoder/feed.h"
#include "encoder/pool.h"
#include "interp/nn_raster.h"
#include "interp/samples_internal.h"

#include <unistd.h>

#define NONE UINT32_MAX

#define FLAG_VALID 1u
#define FLAG_SITE 2u

#define STALE_BIT 0x80000000u /* a tile's argmax is unknown; the other bits: its bound */

/* A tile's largest |error| is kept lazily: a step that lowers the maximum (or moves
 * it away) only marks the tile stale with an upper bound - the old maximum, raised
 * by any larger new error - and the max-heap orders it by that bound.  The bound is
 * resolved by a rescan only when the tile is selected or reaches the top of the
 * max-heap while the exact top is asked for (the linf rule, Einf): as every other
 * key is at least its tile's true maximum, the first exact top is the true one, the
 * same tile an eager rescan of every lowered maximum would give.  (Under the l2 rule
 * most tiles are never rescanned at all.) */
struct tile {
    uint64_t sum[2]; /* sum of q(e^2) over the tile's samples: a 128-bit integer in two
                        words (8-byte alignment: a 24-byte record; tsum, tsum_add) */
    uint32_t count;  /* samples in the tile */
    uint32_t argmax; /* non-site sample with the largest |error| (ties: smallest index;
                        sample ids are below 2^31), NONE: there is none, or stale
                        (is_stale): STALE_BIT | the bits of a float no non-site sample's
                        |error| exceeds (tbound) */
};

/* A tile's list starts at its site's own sample, which never leaves it (it is nearest
 * to its site): no list head to keep.  The site's sample is linked first. */

static inline __int128 tsum(const struct tile *t)
{
    __int128 v;
    memcpy(&v, t->sum, sizeof v);
    return v;
}

static inline void tsum_add(struct tile *t, __int128 d)
{
    __int128 v = tsum(t) + d;
    memcpy(t->sum, &v, sizeof v);
}

static inline int is_stale(const struct tile *t)
{
    return t->argmax != NONE && (t->argmax & STALE_BIT);
}

static inline float tbound(const struct tile *t)
{
    uint32_t b = t->argmax & ~STALE_BIT;
    float f;
    memcpy(&f, &b, sizeof f);
    return f;
}

static inline void set_tbound(struct tile *t, float f)
{
    uint32_t b;
    memcpy(&b, &f, sizeof b); /* f >= 0, at most +inf: below 2^31 */
    t->argmax = STALE_BIT | b;
}

/* A heap entry carries its key: a sift compares neighbours in a[] without a
 * dependent load per comparison (with the keys in a per-site array, those loads were
 * most of the heaps' time late in a run). */
struct hent {
    double key; /* the key the member is placed by */
    uint32_t s; /* site id (ties go to the smaller) */
    uint32_t t; /* its tile record's slot (in the padding: still 16 bytes) */
};

struct heap {
    struct hent *a; /* [n] a[0] is the top */
    uint32_t *pos;  /* [slots] position in a, NONE if absent */
    size_t n;
};

struct vt_hierarchy {
    struct vt_allocator al;
    struct vt_hierarchy_params prm;
    size_t *want; /* explicit level list (copied) or NULL */
    size_t nwant, iwant;
    size_t next_default; /* next level of the default list */

    int grid;
    uint32_t w, h;
    uint32_t sx, sy;  /* grid lattice scale */
    size_t n;         /* sample slots */
    double *f;        /* [n] values, NaN = no data (scattered samples; NULL for grids) */
    float *fg;        /* [n] grids: the values as given (float: 4 bytes per sample less) */
    int32_t *pxy;     /* [2n] lattice positions of scattered samples (NULL for grids) */
    uint8_t *flag;    /* [n] FLAG_VALID (not no-data), FLAG_SITE (a site: its error -
                         quantisation only - is final); nonzero = valid, a no-data mask */
    double *e;        /* [n] current errors */
    double quant;     /* site value quantisation step, 0 = exact values */
    double site_linf; /* max |error| over the samples that are sites */
    uint32_t *next, *prev;
    size_t nvalid, nodata, nhull;
    double zmin, zmax, amp, scale;
    __int128 total;

    vt_delaunay *dt;
    vt_samples *S;
    const uint32_t *own; /* S's owner and class arrays (samples_internal.h) */
    const uint16_t *cls;
    struct vt__pool *pool; /* Sibson evaluation, possibly on several threads */
    double *qxy, *qval;    /* scratch: positions and new values of a change set */
    size_t cap_q;
    struct vt__nnr *nnr; /* grids: change sets evaluated by local terms (nn_raster.c) */
    uint32_t *rks, *oks; /* scratch: a chunk of a change set split for nnr / the pool */
    size_t cap_rks, cap_oks;
    size_t *cuts; /* scratch: rks's blocks for the pool's stream */
    size_t cap_cuts;
    void (*digest)(vt_hierarchy *, uint32_t, double); /* what the stream's values go to */
    const uint32_t *mv, *pv; /* this step's tile moves (sample, previous tile), */
    size_t nmv;
    uint32_t mvsite;       /* into this new tile, */
    int moves_pending;     /* not yet made: done before any new value is taken */
    struct vt__feed *feed; /* grids, large tiles: the change set evaluated as it is found */
    double *fval;          /* [n] the feed's values */
    uint32_t feed_site;
    int feeding;                /* helpers are on the feed */
    atomic_int begun, feed_err; /* the helpers' triangle search, their first failure */

    double *vals;          /* per site value: scattered samples (a grid's are its samples'
                              heights, site_value) */
    uint32_t *site_sample; /* per site sample: scattered samples, and grids once trimmed
                              (until then a grid site's sample is its position: sample_of) */
    uint32_t *slot;        /* per site: its tile record, NONE once its site is alone */
    struct tile *tiles;
    struct heap hp[2]; /* 0: mean squared error, 1: max |error| */
    size_t nsites, cap_sites;
    size_t nslots, cap_slots; /* tile record slots in use or freed; their room */
    uint32_t free_slot;       /* freed slots, chained through their count; NONE */
    size_t nfree;             /* how many */

    uint32_t *aff; /* this step's affected tiles, then sort scratch (twice the room) */
    size_t naff, cap_aff;
    size_t hw; /* the largest step of this period (1 + moves + changes): release_scratch */

    struct vt_level *lv;
    size_t nlv, cap_lv;
    int ran;
    int broken;       /* sticky status of a step that failed half way */
    int trimmed;      /* vt_hierarchy_trim: the refinement state is gone */
    double trim_linf; /* the global max |error| when it went */
    char errmsg[160];
};

/* Sample k's value (NaN = no data). */
static inline double fz(const vt_hierarchy *h, size_t k)
{
    return h->fg ? (double)h->fg[k] : h->f[k];
}

static inline int is_valid(const vt_hierarchy *h, size_t k)
{
    return h->flag[k] != 0;
}

static inline int is_site(const vt_hierarchy *h, size_t k)
{
    return (h->flag[k] & FLAG_SITE) != 0;
}

/* Site s's sample.  A grid's sites keep no list of them while their triangulation
 * says where they lie (4 bytes per site less). */
static inline uint32_t sample_of(const vt_hierarchy *h, uint32_t s)
{
    return h->site_sample ? h->site_sample[s] : vt__grid_sample(h->dt, s, h->w, h->sx, h->sy);
}

/* Where the evaluators read the site values (values.h): a grid's from its samples. */
static inline struct vt__values values_of(const vt_hierarchy *h)
{
    struct vt__values vs;
    vs.d = h->grid ? NULL : h->vals;
    vs.fg = h->fg, vs.dt = h->dt, vs.w = h->w, vs.sx = h->sx, vs.sy = h->sy;
    vs.quant = h->quant;
    return vs;
}

/* Site s's value: its sample's height, quantised (vt__quantise). */
static inline double site_value(const vt_hierarchy *h, uint32_t s)
{
    return h->grid ? vt__quantise(h->quant, fz(h, sample_of(h, s))) : h->vals[s];
}

static void set_err(vt_hierarchy *h, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(h->errmsg, sizeof h->errmsg, fmt, ap);
    va_end(ap);
}

void vt_hierarchy_params_default(struct vt_hierarchy_params *p)
{
    memset(p, 0, sizeof *p);
    p->select = VT_SELECT_L2;
}

const char *vt_hierarchy_errmsg(const vt_hierarchy *h)
{
    return h ? h->errmsg : "";
}

/* Free (and forget) what only refinement uses: the triangulation, the sample set, the
 * evaluators and their threads, the tiles with their lists and queues, scratch. */
static void release_work(vt_hierarchy *h)
{
    const struct vt_allocator *al = &h->al;
    int k;
    vt__pool_destroy(h->pool), h->pool = NULL;
    vt__feed_destroy(h->feed), h->feed = NULL;
    vt__nnr_destroy(h->nnr), h->nnr = NULL;
    vt_samples_destroy(h->S), h->S = NULL;
    vt_delaunay_destroy(h->dt), h->dt = NULL;
    h->own = NULL, h->cls = NULL;
    vt__free(al, h->fval), h->fval = NULL;
    vt__free(al, h->cuts), h->cuts = NULL, h->cap_cuts = 0;
    vt__free(al, h->rks), h->rks = NULL, h->cap_rks = 0;
    vt__free(al, h->oks), h->oks = NULL, h->cap_oks = 0;
    vt__free(al, h->qxy), h->qxy = NULL;
    vt__free(al, h->qval), h->qval = NULL, h->cap_q = 0;
    vt__free(al, h->next), h->next = NULL;
    vt__free(al, h->prev), h->prev = NULL;
    vt__free(al, h->tiles), h->tiles = NULL;
    vt__free(al, h->slot), h->slot = NULL;
    h->nslots = h->cap_slots = h->nfree = 0, h->free_slot = NONE;
    for (k = 0; k < 2; k++) {
        vt__free(al, h->hp[k].a), h->hp[k].a = NULL;
        vt__free(al, h->hp[k].pos), h->hp[k].pos = NULL;
        h->hp[k].n = 0;
    }
    vt__free(al, h->aff), h->aff = NULL, h->cap_aff = 0;
}

void vt_hierarchy_destroy(vt_hierarchy *h)
{
    struct vt_allocator al;
    if (!h)
        return;
    al = h->al;
    release_work(h);
    vt__free(&al, h->want);
    vt__free(&al, h->f);
    vt__free(&al, h->fg);
    vt__free(&al, h->pxy);
    vt__free(&al, h->flag);
    vt__free(&al, h->e);
    vt__free(&al, h->vals);
    vt__free(&al, h->site_sample);
    vt__free(&al, h->lv);
    vt__free(&al, h);
}

/* ---- small helpers ---------------------------------------------------------------- */

static void position(const vt_hierarchy *h, size_t k, int32_t *x, int32_t *y)
{
    if (h->grid) {
        *x = (int32_t)(k % h->w * h->sx);
        *y = (int32_t)(k / h->w * h->sy);
    } else {
        *x = h->pxy[2 * k];
        *y = h->pxy[2 * k + 1];
    }
}

/* Fixed-point squared error: exact to reproduce, so incremental sums never drift. */
static inline int64_t qsq(const vt_hierarchy *h, double e)
{
    /* llround for 0 <= x < 2^62, inline: truncate, then round half away from zero
     * (x - i is exact: below 2^52 by Sterbenz, above it x has at most one fraction bit) */
    double x = e * e * h->scale;
    int64_t i = (int64_t)x;
    return i + (x - (double)i >= 0.5);
}

/* The record of tile s, which holds more than its site (slot[s] != NONE). */
static inline struct tile *tile_of(const vt_hierarchy *h, uint32_t s)
{
    return &h->tiles[h->slot[s]];
}

static double tile_key(const vt_hierarchy *h, int which, uint32_t s)
{
    const struct tile *t;
    if (h->slot[s] == NONE) /* its site alone: nothing to select */
        return 0.0;
    t = tile_of(h, s);
    if (which == 0) {
        /* The tile's own site keeps its quantisation error (0 without quantisation):
         * it counts in the reported errors but not in the selection, which could not
         * reduce it.  The mean stays over all the tile's samples, as in the paper. */
        __int128 sum = tsum(t) - (h->quant > 0 ? qsq(h, h->e[sample_of(h, s)]) : 0);
        /* the same rounding either way; the 64-bit conversion is a single instruction,
         * the 128-bit one a library call, and heap sifts ask for many keys */
        double ds = (sum >> 63) == 0 ? (double)(int64_t)sum : (double)sum;
        return h->prm.select == VT_SELECT_L2SUM ? ds : t->count ? ds / (double)t->count : 0.0;
    }
    return t->argmax == NONE ? 0.0 : is_stale(t) ? (double)tbound(t) : fabs(h->e[t->argmax]);
}

/* a ranks above b: larger key, ties to the smaller site id. */
static int above(const struct hent *a, const struct hent *b)
{
    return a->key > b->key || (a->key == b->key && a->s < b->s);
}

/* Place entry x at position i or wherever it belongs from there (a hole at i). */
static void heap_place(struct heap *hp, size_t i, struct hent x)
{
    while (i > 0 && above(&x, &hp->a[(i - 1) / 2])) {
        hp->a[i] = hp->a[(i - 1) / 2];
        hp->pos[hp->a[i].t] = (uint32_t)i;
        i = (i - 1) / 2;
    }
    for (;;) {
        size_t l = 2 * i + 1, m;
        if (l >= hp->n)
            break;
        m = l + 1 < hp->n && above(&hp->a[l + 1], &hp->a[l]) ? l + 1 : l;
        if (!above(&hp->a[m], &x))
            break;
        hp->a[i] = hp->a[m];
        hp->pos[hp->a[i].t] = (uint32_t)i;
        i = m;
    }
    hp->a[i] = x;
    hp->pos[x.t] = (uint32_t)i;
}

/* Take the tile in slot t out of the heap (if there). */
static void heap_remove(struct heap *hp, uint32_t t)
{
    uint32_t i = hp->pos[t];
    hp->pos[t] = NONE;
    if (i != NONE && i != --hp->n)
        heap_place(hp, i, hp->a[hp->n]);
}

/* Re-key s and restore the heap.  Every other member keeps the key it was placed
 * by, so tiles whose data changed in one step can be fixed one after the other.
 * Only tiles with a positive key are members: the rest (most tiles, late in a run:
 * a site alone, or samples fitted exactly) could never be selected while a positive
 * key remains, and an empty heap says what a zero key on top said. */
static void heap_fix(vt_hierarchy *h, int which, uint32_t s)
{
    struct heap *hp = &h->hp[which];
    struct hent x;
    if (h->slot[s] == NONE) /* never a member */
        return;
    x.key = tile_key(h, which, s), x.s = s, x.t = h->slot[s];
    if (!(x.key > 0))
        heap_remove(hp, x.t);
    else
        heap_place(hp, hp->pos[x.t] == NONE ? hp->n++ : hp->pos[x.t], x);
}

/* Link sample k into tile s: its site's sample starts the list (an empty one), any
 * other comes right after it.  (Scattered samples only: see titer.) */
static void list_link(vt_hierarchy *h, uint32_t s, uint32_t k)
{
    uint32_t a;
    if (!h->next)
        return;
    a = sample_of(h, s);
    if (k == a) {
        h->prev[k] = h->next[k] = NONE;
        return;
    }
    h->prev[k] = a;
    h->next[k] = h->next[a];
    if (h->next[a] != NONE)
        h->prev[h->next[a]] = k;
    h->next[a] = k;
}

/* Unlink sample k, not its tile's site's (which always has a predecessor). */
static void list_unlink(vt_hierarchy *h, uint32_t k)
{
    if (!h->next)
        return;
    h->next[h->prev[k]] = h->next[k];
    if (h->next[k] != NONE)
        h->prev[h->next[k]] = h->prev[k];
}

/* The samples of tile s, in no particular order (what is asked of them - a maximum
 * with ties to the smallest index, a count - does not depend on it).  Scattered
 * samples: the tile's list.  Grids keep no lists (8 bytes per sample less, and no
 * list work per move): the tile's samples are those of the grid box that holds its
 * Voronoi tile (vt__tile_box; about 2-3 times the tile's size) that it owns.  The
 * owners are current between steps, when tiles are scanned. */
struct titer {
    uint32_t s, k;    /* the tile, the current sample */
    uint32_t end, r1; /* grids: the last sample of the current row, the last row */
    uint32_t span;    /* grids: columns per row - 1 */
};

static inline uint32_t titer_next(const vt_hierarchy *h, struct titer *it)
{
    if (h->next)
        return it->k = h->next[it->k];
    for (;;) {
        if (it->k++ == it->end) {
            if (it->end / h->w >= it->r1)
                return it->k = NONE;
            it->k += h->w - 1 - it->span;
            it->end += h->w;
        }
        if (h->own[it->k] == it->s)
            return it->k;
    }
}

/* floor(a / b), b > 0 */
static inline int64_t fdiv(int64_t a, int64_t b)
{
    return a >= 0 ? a / b : -((-a + b - 1) / b);
}

static inline uint32_t titer_first(const vt_hierarchy *h, uint32_t s, struct titer *it)
{
    int64_t box[4], c0, c1, r0, r1;
    it->s = s, it->end = it->r1 = it->span = 0;
    if (h->next)
        return it->k = sample_of(h, s);
    vt__tile_box(h->dt, s, box);
    /* the lattice columns c*sx in [box[0], box[2]], rows r*sy in [box[1], box[3]] */
    c0 = -fdiv(-box[0], h->sx), c1 = fdiv(box[2], h->sx);
    r0 = -fdiv(-box[1], h->sy), r1 = fdiv(box[3], h->sy);
    c0 = c0 < 0 ? 0 : c0, r0 = r0 < 0 ? 0 : r0;
    c1 = c1 > (int64_t)h->w - 1 ? (int64_t)h->w - 1 : c1;
    r1 = r1 > (int64_t)h->h - 1 ? (int64_t)h->h - 1 : r1;
    /* (never empty: the site's own sample is in it) */
    it->span = (uint32_t)(c1 - c0), it->r1 = (uint32_t)r1;
    it->k = (uint32_t)(r0 * h->w + c0);
    it->end = it->k + it->span;
    return h->own[it->k] == s ? it->k : titer_next(h, it);
}

/* The non-site sample of tile s with the largest |error|, ties to the smallest
 * index; NONE when there is none. */
static uint32_t scan_max(const vt_hierarchy *h, uint32_t s)
{
    uint32_t k, best = NONE;
    double bv = -1;
    struct titer it;
    for (k = titer_first(h, s, &it); k != NONE; k = titer_next(h, &it)) {
        double v = fabs(h->e[k]);
        if (is_site(h, k))
            continue; /* a site's (quantisation) error cannot be refined away */
        if (v > bv || (v == bv && k < best))
            bv = v, best = k;
    }
    return best;
}

static void rescan_max(vt_hierarchy *h, uint32_t s)
{
    tile_of(h, s)->argmax = scan_max(h, s);
}

/* Raise a stale tile's bound to cover |error| v (a float rounded up: still a bound). */
static void raise_bound(struct tile *t, double v)
{
    if (v > (double)tbound(t)) {
        float b = (float)v;
        set_tbound(t, (double)b < v ? nextafterf(b, INFINITY) : b);
    }
}

/* The tile's maximum, of |error| v, is lowered or leaves: from now on only bounded. */
static void make_stale(struct tile *t, double v)
{
    set_tbound(t, 0.0f);
    raise_bound(t, v);
}

/* Tile s with its maximum known (rescanned and re-keyed in the max-heap if stale). */
static void resolve(vt_hierarchy *h, uint32_t s)
{
    if (h->slot[s] != NONE && is_stale(tile_of(h, s))) {
        rescan_max(h, s);
        heap_fix(h, 1, s);
    }
}

/* The tile of the largest non-site |error| (exact), NONE without tiles. */
static uint32_t linf_top(vt_hierarchy *h)
{
    while (h->hp[1].n && is_stale(&h->tiles[h->hp[1].a[0].t]))
        resolve(h, h->hp[1].a[0].s);
    return h->hp[1].n ? h->hp[1].a[0].s : NONE;
}

/* Grow arrays arr[0..n) of element sizes size[] to room for `need` (by half at
 * least), keeping one common capacity *cap: the smallest that every array reached. */
static int grow_common(vt_hierarchy *h, void **const *arr, const size_t *size, size_t n,
                       size_t *cap, size_t need)
{
    size_t j, got = SIZE_MAX;
    int r = VT_OK;
    if (need <= *cap)
        return VT_OK;
    need = need < *cap + *cap / 2 ? *cap + *cap / 2 : need;
    for (j = 0; j < n; j++) {
        size_t c = *cap;
        if (r == VT_OK)
            r = vt__grow(&h->al, arr[j], &c, need, size[j]);
        if (c < got)
            got = c;
    }
    *cap = got;
    return r;
}

/* Room for `need` sites, and for one more tile record than is in use. */
static int grow_sites(vt_hierarchy *h, size_t need)
{
    void **arr[] = { (void **)&h->slot, (void **)&h->vals, (void **)&h->site_sample };
    const size_t size[] = { sizeof *h->slot, sizeof *h->vals, sizeof *h->site_sample };
    void **tarr[] = { (void **)&h->tiles, (void **)&h->hp[0].a, (void **)&h->hp[0].pos,
                      (void **)&h->hp[1].a, (void **)&h->hp[1].pos };
    const size_t tsize[] = { sizeof *h->tiles, sizeof *h->hp[0].a, sizeof *h->hp[0].pos,
                             sizeof *h->hp[1].a, sizeof *h->hp[1].pos };
    int r = grow_common(h, arr, size, h->grid ? 1 : 3, &h->cap_sites, need);
    if (r == VT_OK && h->free_slot == NONE)
        r = grow_common(h, tarr, tsize, 5, &h->cap_slots, h->nslots + 1);
    return r;
}

/* A fresh tile record for site s (room: grow_sites). */
static void tile_new(vt_hierarchy *h, uint32_t s)
{
    uint32_t t = h->free_slot;
    if (t != NONE)
        h->free_slot = h->tiles[t].count, h->nfree--;
    else
        t = (uint32_t)h->nslots++;
    h->slot[s] = t;
    memset(&h->tiles[t], 0, sizeof h->tiles[t]);
    h->tiles[t].argmax = NONE;
    h->hp[0].pos[t] = h->hp[1].pos[t] = NONE;
}

/* Tile s is down to its site for good (tiles only lose samples, to newer tiles): its
 * record is implied from now on (tile_view), and its slot - out of both heaps, its
 * keys being 0 - is reused. */
static void tile_free(vt_hierarchy *h, uint32_t s)
{
    uint32_t t = h->slot[s];
    if (t == NONE || h->tiles[t].count != 1)
        return;
    h->tiles[t].count = h->free_slot;
    h->free_slot = t;
    h->nfree++;
    h->slot[s] = NONE;
}

/* The live tile records into slots [0, live), the pages past them given back: freed
 * slots would otherwise keep the high-water mark (Crater Lake to zero error: 38k
 * records at most, 20k at the end).  Slot numbers decide nothing - heap ties go by
 * site id - so this changes no result. */
static void compact_slots(vt_hierarchy *h)
{
    size_t live = h->nslots - h->nfree, s;
    uint32_t t, next, holes = NONE;
    int k;
    if (h->nfree < h->nslots / 4) /* not worth a pass over the sites yet */
        return;
    for (t = h->free_slot; t != NONE; t = next) { /* the holes below live */
        next = h->tiles[t].count;
        if (t < live)
            h->tiles[t].count = holes, holes = t;
    }
    for (s = 0; s < h->nsites; s++) {
        uint32_t u = h->slot[s];
        if (u == NONE || u < live)
            continue;
        t = holes, holes = h->tiles[t].count; /* as many holes as records above live */
        h->tiles[t] = h->tiles[u];
        for (k = 0; k < 2; k++)
            if ((h->hp[k].pos[t] = h->hp[k].pos[u]) != NONE)
                h->hp[k].a[h->hp[k].pos[t]].t = t;
        h->slot[s] = t;
    }
    h->nslots = live, h->free_slot = NONE, h->nfree = 0;
    vt__release(&h->al, h->tiles, live * sizeof *h->tiles, h->cap_slots * sizeof *h->tiles);
    for (k = 0; k < 2; k++)
        vt__release(&h->al, h->hp[k].pos, live * sizeof *h->hp[k].pos,
                    h->cap_slots * sizeof *h->hp[k].pos);
}

/* Tile s's record, also when it is implied (its site alone). */
static struct tile tile_view(const vt_hierarchy *h, uint32_t s)
{
    struct tile t;
    int64_t q;
    if (h->slot[s] != NONE)
        return *tile_of(h, s);
    q = qsq(h, h->e[sample_of(h, s)]);
    memset(&t, 0, sizeof t);
    t.count = 1;
    t.argmax = NONE;
    tsum_add(&t, q);
    return t;
}

/* Register a new site (already in dt with id s == h->nsites) for sample k. */
static int add_site(vt_hierarchy *h, uint32_t s, uint32_t k)
{
    int r;
    if ((r = grow_sites(h, (size_t)s + 1)) != VT_OK)
        return r;
    if (!h->grid) { /* (a grid's are where the site lies: sample_of, site_value) */
        h->vals[s] = vt__quantise(h->quant, fz(h, k));
        h->site_sample[s] = k;
    }
    h->flag[k] |= FLAG_SITE;
    tile_new(h, s);
    h->nsites = (size_t)s + 1;
    return VT_OK;
}

/* Scratch sized by the largest step so far - the first ones change most samples,
 * later ones a few - keeps pages it will not need again (tens of bytes per sample at
 * the end of a zero-error run).  Every RELEASE_PERIOD sites: whatever lies past twice
 * the period's largest step is given back (vt__release: capacities and contents that
 * matter stay; a later large step just faults pages in again), and so is whatever
 * lies past the heaps' members. */
#define RELEASE_PERIOD 4096

static void release_scratch(vt_hierarchy *h)
{
    size_t keep = 2 * h->hw, k;
    vt__release(&h->al, h->aff, keep * sizeof *h->aff, h->cap_aff * sizeof *h->aff);
    vt__release(&h->al, h->rks, keep * sizeof *h->rks, h->cap_rks * sizeof *h->rks);
    vt__release(&h->al, h->oks, keep * sizeof *h->oks, h->cap_oks * sizeof *h->oks);
    vt__release(&h->al, h->qval, keep * sizeof *h->qval, h->cap_q * sizeof *h->qval);
    vt__release(&h->al, h->qxy, 2 * keep * sizeof *h->qxy, 2 * h->cap_q * sizeof *h->qxy);
    for (k = 0; k < 2; k++)
        vt__release(&h->al, h->hp[k].a, h->hp[k].n * sizeof *h->hp[k].a,
                    h->cap_slots * sizeof *h->hp[k].a);
    vt__samples_release_scratch(h->S, keep);
    compact_slots(h);
    vt__release_heap(&h->al);
    h->hw = 0;
}

/* Tile s changed in this step (h->aff has room: reserved per step).  Repeats are
 * dropped at the end (affected_unique): consecutive ones here already - a change set's
 * samples come tile after tile. */
static void affect(vt_hierarchy *h, uint32_t s)
{
    if (h->naff == 0 || h->aff[h->naff - 1] != s)
        h->aff[h->naff++] = s;
}

/* The step's affected tiles, each once (ascending; the order of the heap fixes
 * changes no key, so no result). */
static void affected_unique(vt_hierarchy *h)
{
    uint32_t *a = vt__sort_u32(h->aff, h->aff + h->naff, h->naff, h->nsites);
    size_t i, n = 0;
    for (i = 0; i < h->naff; i++)
        if (n == 0 || a[i] != h->aff[n - 1])
            h->aff[n++] = a[i];
    h->naff = n;
}

/* Global Einf, resolving the max-heap's top. */
static double global_linf(vt_hierarchy *h)
{
    uint32_t m = linf_top(h);
    double v = m != NONE ? tile_key(h, 1, m) : 0.0;
    return v > h->site_linf ? v : h->site_linf;
}

/* The same without changing anything (for the const queries): a search of the heap
 * from the top that prunes every subtree whose placed key - at least the true maximum
 * of every tile below it - cannot beat the best exact maximum found so far. */
static double global_linf_const(const vt_hierarchy *h)
{
    const struct heap *hp = &h->hp[1];
    double best = h->site_linf;
    size_t *stack, n = 0;
    if (h->trimmed)
        return h->trim_linf;
    if (hp->n == 0)
        return best;
    if (!is_stale(&h->tiles[hp->a[0].t])) /* the usual case */
        return hp->a[0].key > best ? hp->a[0].key : best;
    stack = vt__alloc((struct vt_allocator *)&h->al, hp->n * sizeof *stack);
    if (!stack) { /* no memory for the search: every non-site error, directly */
        size_t k;
        for (k = 0; k < h->n; k++)
            if (is_valid(h, k) && !is_site(h, k) && fabs(h->e[k]) > best)
                best = fabs(h->e[k]);
        return best;
    }
    stack[n++] = 0;
    while (n) {
        size_t i = stack[--n];
        uint32_t s = hp->a[i].s, k;
        const struct tile *t = &h->tiles[hp->a[i].t];
        if (hp->a[i].key <= best)
            continue;
        k = is_stale(t) ? scan_max(h, s) : t->argmax;
        if (k != NONE && fabs(h->e[k]) > best)
            best = fabs(h->e[k]);
        if (2 * i + 1 < hp->n)
            stack[n++] = 2 * i + 1;
        if (2 * i + 2 < hp->n)
            stack[n++] = 2 * i + 2;
    }
    vt__free((struct vt_allocator *)&h->al, stack);
    return best;
}

static double global_rms(const vt_hierarchy *h)
{
    return sqrt((double)h->total / h->scale / (double)h->nvalid);
}

static double pct(const vt_hierarchy *h, double v)
{
    return h->amp > 0 ? 100.0 * v / h->amp : 0.0;
}

/* ---- levels ------------------------------------------------------------------------ */

static size_t default_level(size_t i)
{
    static const size_t first[6] = { 100, 200, 300, 400, 500, 1000 };
    size_t v = 1000;
    if (i < 6)
        return first[i];
    for (i -= 5; i > 0; i--)
        v *= 2;
    return v;
}

static size_t next_level(const vt_hierarchy *h)
{
    if (h->want)
        return h->iwant < h->nwant ? h->want[h->iwant] : SIZE_MAX;
    return default_level(h->next_default);
}

static void advance_level(vt_hierarchy *h)
{
    if (h->want)
        h->iwant++;
    else
        h->next_default++;
}

static int record_level(vt_hierarchy *h)
{
    struct vt_level *l;
    if (h->nlv && h->lv[h->nlv - 1].tiles == h->nsites)
        return VT_OK;
    if (h->nlv == h->cap_lv) {
        int r = vt__grow(&h->al, (void **)&h->lv, &h->cap_lv, h->nlv + 1, sizeof *h->lv);
        if (r != VT_OK)
            return r;
    }
    l = &h->lv[h->nlv++];
    l->tiles = h->nsites;
    l->linf = global_linf(h);
    l->rms = global_rms(h);
    l->linf_pct = pct(h, l->linf);
    l->l2_pct = pct(h, l->rms);
    return VT_OK;
}

/* Record the levels whose tile count has been reached; skip those below L0. */
static int levels_upto(vt_hierarchy *h)
{
    int r;
    while (next_level(h) <= h->nsites) {
        if (next_level(h) == h->nsites && (r = record_level(h)) != VT_OK)
            return r;
        advance_level(h);
    }
    return VT_OK;
}

/* ---- creation ----------------------------------------------------------------------- */

static int cmp_pt(const void *a, const void *b)
{
    const int32_t *p = a, *q = b;
    if (p[0] != q[0])
        return p[0] < q[0] ? -1 : 1;
    if (p[1] != q[1])
        return p[1] < q[1] ? -1 : 1;
    return p[2] < q[2] ? -1 : p[2] > q[2];
}

static int64_t cross(const int32_t *o, const int32_t *a, const int32_t *b)
{
    return ((int64_t)a[0] - o[0]) * ((int64_t)b[1] - o[1]) -
           ((int64_t)a[1] - o[1]) * ((int64_t)b[0] - o[0]);
}

/*
 * L0: the strict convex hull of the valid samples (Andrew's monotone chain, popping
 * on non-left turns, so collinear boundary samples stay samples).  Candidates: every
 * valid scattered sample, or each grid row's outermost valid samples.  Triples
 * (x, y, sample index).
 */
static int hull_sites(vt_hierarchy *h, int32_t **out, size_t *nout)
{
    int32_t *c, *hl;
    size_t nc = 0, i, k = 0, lower;
    size_t cap = h->grid ? 2 * (size_t)h->h : h->nvalid;
    c = vt__alloc(&h->al, 3 * (cap + 1) * sizeof *c);
    hl = vt__alloc(&h->al, 3 * (2 * cap + 2) * sizeof *hl);
    if (!c || !hl) {
        vt__free(&h->al, c);
        vt__free(&h->al, hl);
        return VT_E_NOMEM;
    }
    if (h->grid) {
        uint32_t r, col;
        for (r = 0; r < h->h; r++) {
            size_t first = NONE, last = NONE;
            for (col = 0; col < h->w; col++)
                if (is_valid(h, (size_t)r * h->w + col)) {
                    if (first == NONE)
                        first = col;
                    last = col;
                }
            if (first == NONE)
                continue;
            c[3 * nc] = (int32_t)first, c[3 * nc + 1] = (int32_t)r;
            c[3 * nc + 2] = (int32_t)((size_t)r * h->w + first), nc++;
            if (last != first) {
                c[3 * nc] = (int32_t)last, c[3 * nc + 1] = (int32_t)r;
                c[3 * nc + 2] = (int32_t)((size_t)r * h->w + last), nc++;
            }
        }
    } else {
        for (i = 0; i < h->n; i++)
            if (is_valid(h, i)) {
                c[3 * nc] = h->pxy[2 * i], c[3 * nc + 1] = h->pxy[2 * i + 1];
                c[3 * nc + 2] = (int32_t)i, nc++;
            }
    }
    qsort(c, nc, 3 * sizeof *c, cmp_pt);
    for (i = 0; i < nc; i++) {
        while (k >= 2 && cross(hl + 3 * (k - 2), hl + 3 * (k - 1), c + 3 * i) <= 0)
            k--;
        memcpy(hl + 3 * k++, c + 3 * i, 3 * sizeof *c);
    }
    lower = k + 1;
    for (i = nc - 1; i-- > 0;) {
        while (k >= lower && cross(hl + 3 * (k - 2), hl + 3 * (k - 1), c + 3 * i) <= 0)
            k--;
        memcpy(hl + 3 * k++, c + 3 * i, 3 * sizeof *c);
    }
    vt__free(&h->al, c);
    *out = hl;
    *nout = k > 0 ? k - 1 : 0; /* the last point repeats the first */
    return VT_OK;
}

static int grow_queries(vt_hierarchy *h, size_t n)
{
    size_t c1 = h->cap_q, c2 = 2 * h->cap_q;
    int r;
    if (n <= h->cap_q)
        return VT_OK;
    if ((r = vt__grow(&h->al, (void **)&h->qval, &c1, n, sizeof *h->qval)) != VT_OK ||
        (r = vt__grow(&h->al, (void **)&h->qxy, &c2, 2 * n, sizeof *h->qxy)) != VT_OK)
        return r;
    h->cap_q = c1 < c2 / 2 ? c1 : c2 / 2;
    return VT_OK;
}

/* A sample's first value: link it into its tile. */
static void first_value(vt_hierarchy *h, uint32_t k, double a)
{
    uint32_t o = h->own[k];
    h->e[k] = fz(h, k) - a;
    if (!is_site(h, k)) /* a site's own sample starts its list, empty from the start */
        list_link(h, o, k);
    tile_of(h, o)->count++;
    tsum_add(tile_of(h, o), qsq(h, h->e[k]));
    h->total += qsq(h, h->e[k]);
}

/* A changed sample's new value: update its tile's and the global sum, and its
 * maximum - in place while the maximum can only grow or move to this sample, by a
 * rescan at the end of the step once the maximum itself shrank. */
static void new_value(vt_hierarchy *h, uint32_t k, double a)
{
    uint32_t o = h->own[k];
    struct tile *t = tile_of(h, o);
    double en = fz(h, k) - a, v = fabs(en);
    int64_t d = qsq(h, en) - qsq(h, h->e[k]);
    affect(h, o);
    tsum_add(t, d);
    h->total += d;
    if (t->argmax == k) {
        if (v < fabs(h->e[k]))
            make_stale(t, fabs(h->e[k]));
    } else if (!is_site(h, k)) {
        if (is_stale(t)) {
            raise_bound(t, v);
        } else {
            double bv = t->argmax == NONE ? -1 : fabs(h->e[t->argmax]);
            if (v > bv || (v == bv && k < t->argmax))
                t->argmax = k;
        }
    }
    h->e[k] = en;
}

/* Sample k from tile o to new tile s, with the error it had before this step. */
static void move_sample(vt_hierarchy *h, uint32_t s, uint32_t k, uint32_t o)
{
    int64_t c = qsq(h, h->e[k]);
    struct tile *to = tile_of(h, o), *ts = tile_of(h, s);
    if (to->argmax == k)
        make_stale(to, fabs(h->e[k]));
    if (!is_site(h, k))
        raise_bound(ts, fabs(h->e[k]));
    list_unlink(h, k);
    tsum_add(to, -c);
    if (--to->count == 1) /* its site alone: no maximum left to bound (tile_free at the
                             end of the step) */
        to->argmax = NONE;
    list_link(h, s, k);
    tsum_add(ts, c);
    ts->count++;
}

/* The step's tile moves, with the errors the samples had before this step: the new
 * tile starts stale (bounded by what comes in), and so does every tile that loses its
 * maximum.  Run once the helpers evaluate the first blocks (the stream's prelude), or
 * before any evaluation that does not stream. */
static void flush_moves(vt_hierarchy *h)
{
    uint32_t s = h->mvsite;
    size_t j;
    if (!h->moves_pending)
        return;
    h->moves_pending = 0;
    make_stale(tile_of(h, s), 0);
    /* the new site's own sample first: it starts the new tile's list */
    uint32_t ks = sample_of(h, s);
    for (j = 0; j < h->nmv && h->mv[j] != ks; j++)
        ;
    if (j < h->nmv)
        move_sample(h, s, h->mv[j], h->pv[j]);
    for (j = 0; j < h->nmv; j++)
        if (h->mv[j] != ks)
            move_sample(h, s, h->mv[j], h->pv[j]);
}

static void stream_prelude(void *ctx)
{
    flush_moves(ctx);
}

#define EVAL_CHUNK 16384 /* bounds the scratch to 24 bytes x this, not x samples */

/* Evaluate the Sibson interpolant at samples ks[0..n) - on the pool's threads, in
 * chunks - and hand each value to fn in order. */
static int eval_samples(vt_hierarchy *h, const uint32_t *ks, size_t n,
                        void (*fn)(vt_hierarchy *, uint32_t, double))
{
    size_t at, j;
    int r;
    flush_moves(h);
    if ((r = grow_queries(h, n < EVAL_CHUNK ? n : EVAL_CHUNK)) != VT_OK)
        return r;
    for (at = 0; at < n; at += EVAL_CHUNK) {
        size_t m = n - at < EVAL_CHUNK ? n - at : EVAL_CHUNK;
        for (j = 0; j < m; j++) {
            int32_t x, y;
            position(h, ks[at + j], &x, &y);
            h->qxy[2 * j] = x, h->qxy[2 * j + 1] = y;
        }
        struct vt__values vs = values_of(h);
        if ((r = vt__pool_eval(h->pool, &vs, m, h->qxy, h->qval)) != VT_OK)
            return r;
        for (j = 0; j < m; j++)
            fn(h, ks[at + j], h->qval[j]);
    }
    return VT_OK;
}

/* A range of the chunk of interior grid samples in h->rks, for a worker (ctx = h). */
static int nnr_range(void *ctx, unsigned worker, size_t begin, size_t end)
{
    vt_hierarchy *h = ctx;
    return vt__nnr_eval(h->nnr, worker, h->rks + begin, end - begin, h->qval + begin);
}

/* The values of a finished block of h->rks, to h->digest (ctx = h). */
static void digest_range(void *ctx, size_t begin, size_t end)
{
    vt_hierarchy *h = ctx;
    size_t j;
    for (j = begin; j < end; j++)
        h->digest(h, h->rks[j], h->qval[j]);
}

/* Samples per block of the evaluation stream: small enough that the serial digest
 * of one block overlaps the next block's evaluation on the helpers, large enough
 * that the per-row set-up (a pass over the collected triangles) is shared. */
#define NNR_BLOCK 384

/* Values at samples ks[0..n) after vt__nnr_begin(_all) succeeded: the interior
 * samples (not at a site) through the local-term evaluator on the pool's threads,
 * samples at sites get their site's value, the few on hull edges go through the
 * canonical evaluator; in chunks, each value handed to fn. */
static int eval_grid(vt_hierarchy *h, const uint32_t *ks, size_t n,
                     void (*fn)(vt_hierarchy *, uint32_t, double))
{
    size_t at, j, c = n < EVAL_CHUNK ? n : EVAL_CHUNK;
    int r;
    if ((r = grow_queries(h, c)) != VT_OK ||
        (r = vt__grow(&h->al, (void **)&h->rks, &h->cap_rks, c, sizeof *h->rks)) != VT_OK ||
        (r = vt__grow(&h->al, (void **)&h->oks, &h->cap_oks, c, sizeof *h->oks)) != VT_OK)
        return r;
    for (at = 0; at < n; at += EVAL_CHUNK) {
        size_t m = n - at < EVAL_CHUNK ? n - at : EVAL_CHUNK, nr = 0, no = 0, ns = 0, nb;
        for (j = 0; j < m; j++) {
            uint32_t k = ks[at + j];
            if (is_site(h, k)) /* at the end of oks, taken after the moves */
                h->oks[c - 1 - ns++] = k;
            else if ((h->cls[k] & VT__CLS_MASK) == VT__CLS_INSIDE)
                h->rks[nr++] = k;
            else
                h->oks[no++] = k;
        }
        /* blocks of whole rows (a row split in two would be set up twice) */
        if ((r = vt__grow(&h->al, (void **)&h->cuts, &h->cap_cuts, nr / NNR_BLOCK + 2,
                          sizeof *h->cuts)) != VT_OK)
            return r;
        for (nb = 0, h->cuts[0] = 0; h->cuts[nb] < nr; nb++) /* rks ascends */
            h->cuts[nb + 1] = vt__rows_cut(h->rks, h->cuts[nb], nr, h->w, NNR_BLOCK);
        h->digest = fn;
        if (nr > 0 && (r = vt__pool_stream(h->pool, h->cuts, nb, nnr_range, digest_range,
                                           stream_prelude, h)) != VT_OK)
            return r;
        flush_moves(h);
        for (j = 0; j < ns; j++) /* Sibson at a site is its value, exactly (weight 1) */
            fn(h, h->oks[c - 1 - j], site_value(h, h->own[h->oks[c - 1 - j]]));
        if ((r = eval_samples(h, h->oks, no, fn)) != VT_OK)
            return r;
    }
    return VT_OK;
}

/* The new values of change set ch[0..n) of site s: grids by local terms (a hull that
 * grew - never in the encoder - goes to the canonical evaluator), scattered samples
 * by the canonical evaluator. */
static int eval_changed(vt_hierarchy *h, uint32_t s, const uint32_t *ch, size_t n)
{
    int r;
    if (!h->nnr || n == 0)
        return eval_samples(h, ch, n, new_value);
    struct vt__values vs = values_of(h);
    r = vt__nnr_begin(h->nnr, h->dt, &vs, s, h->w, h->sx, h->sy, ch, n);
    if (r == VT_E_UNSUPPORTED)
        return eval_samples(h, ch, n, new_value);
    return r != VT_OK ? r : eval_grid(h, ch, n, new_value);
}

/* The first values of all valid samples ks[0..n), over level 0: grids by local terms
 * when level 0 has few triangles (each row visits all of them), else canonically. */
static int eval_first(vt_hierarchy *h, const uint32_t *ks, size_t n)
{
    int r;
    if (!h->nnr || h->nsites > 256)
        return eval_samples(h, ks, n, first_value);
    struct vt__values vs = values_of(h);
    r = vt__nnr_begin_all(h->nnr, h->dt, &vs, h->w, h->sx, h->sy);
    if (r == VT_E_UNSUPPORTED)
        return eval_samples(h, ks, n, first_value);
    return r != VT_OK ? r : eval_grid(h, ks, n, first_value);
}

static int init_common(vt_hierarchy *h)
{
    int32_t *hull = NULL;
    size_t nh, i, k;
    double *sxy = NULL;
    int r;

    /* amplitude and the fixed-point scale: amplitude^2 * scale < 2^62 */
    h->zmin = INFINITY, h->zmax = -INFINITY;
    for (k = 0; k < h->n; k++) {
        if (!is_valid(h, k))
            continue;
        if (fz(h, k) < h->zmin)
            h->zmin = fz(h, k);
        if (fz(h, k) > h->zmax)
            h->zmax = fz(h, k);
    }
    if (h->nvalid < 3) {
        set_err(h, "only %zu valid samples", h->nvalid);
        return VT_E_DEGENERATE;
    }
    h->amp = h->zmax - h->zmin;
    {
        /* Sibson values are convex combinations of site heights, which lie within
         * q/2 of the samples' range: |error| <= amplitude + q/2. */
        double emax = h->amp + 0.5 * h->quant;
        int ex;
        frexp(emax > 0 ? emax * emax : 1.0, &ex); /* emax^2 < 2^ex */
        h->scale = ldexp(1.0, 61 - ex);
    }

    if ((r = hull_sites(h, &hull, &nh)) != VT_OK)
        return r;
    if (nh < 3) {
        vt__free(&h->al, hull);
        set_err(h, "all %zu valid samples are collinear", h->nvalid);
        return VT_E_DEGENERATE;
    }
    if ((r = vt_delaunay_create(0, &h->al, &h->dt)) != VT_OK)
        goto out;
    for (i = 0; i < nh; i++) {
        uint32_t id;
        int32_t hx, hy;
        /* the hull of the scaled grid has the same vertices: scaling is affine */
        position(h, (size_t)hull[3 * i + 2], &hx, &hy);
        if ((r = vt_delaunay_insert(h->dt, hx, hy, VT_NO_SITE, &id)) != VT_OK)
            goto out;
        if ((r = add_site(h, id, (uint32_t)hull[3 * i + 2])) != VT_OK)
            goto out;
    }
    h->nhull = nh;
    if (h->grid) {
        r = vt_samples_create_grid_scaled(h->dt, h->w, h->h, h->sx, h->sy, h->flag, &h->al, &h->S);
    } else {
        sxy = vt__alloc(&h->al, 2 * h->n * sizeof *sxy + 1);
        if (!sxy) {
            r = VT_E_NOMEM;
            goto out;
        }
        for (i = 0; i < 2 * h->n; i++)
            sxy[i] = h->pxy[i];
        r = vt_samples_create(h->dt, h->n, sxy, h->flag, &h->al, &h->S);
    }
    if (r != VT_OK)
        goto out;
    h->own = vt__samples_owners(h->S), h->cls = vt__samples_classes(h->S);
    {
        unsigned nt = h->prm.threads;
        if (nt == 0) {
            long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
            nt = ncpu > 0 ? (unsigned)(ncpu < 16 ? ncpu : 16) : 1;
        }
        if ((r = vt__pool_create(h->dt, nt, &h->al, &h->pool)) != VT_OK)
            goto out;
    }
    if (h->grid && (r = vt__nnr_create(&h->al, vt__pool_threads(h->pool), &h->nnr)) != VT_OK)
        goto out;

    /* initial approximation, tiles, maxima, heaps */
    h->total = 0;
    {
        uint32_t *ks = vt__alloc(&h->al, (h->nvalid + 1) * sizeof *ks);
        if (!ks) {
            r = VT_E_NOMEM;
            goto out;
        }
        for (i = 0, k = 0; k < h->n; k++) {
            h->e[k] = 0;
            if (is_valid(h, k))
                ks[i++] = (uint32_t)k;
        }
        r = eval_first(h, ks, i);
        vt__free(&h->al, ks);
        if (r != VT_OK)
            goto out;
    }
    for (i = 0; i < h->nsites; i++)
        if (fabs(h->e[sample_of(h, (uint32_t)i)]) > h->site_linf)
            h->site_linf = fabs(h->e[sample_of(h, (uint32_t)i)]);
    for (i = 0; i < h->nsites; i++) {
        rescan_max(h, (uint32_t)i);
        heap_fix(h, 0, (uint32_t)i);
        heap_fix(h, 1, (uint32_t)i);
        tile_free(h, (uint32_t)i);
    }
    r = levels_upto(h);
out:
    vt__free(&h->al, hull);
    vt__free(&h->al, sxy);
    return r;
}

static int alloc_arrays(vt_hierarchy *h, size_t n)
{
    size_t k;
    h->n = n;
    if (h->grid)
        h->fg = vt__alloc(&h->al, (n + 1) * sizeof *h->fg);
    else
        h->f = vt__alloc(&h->al, (n + 1) * sizeof *h->f);
    h->flag = vt__alloc(&h->al, n + 1);
    h->e = vt__alloc(&h->al, (n + 1) * sizeof *h->e);
    if (h->flag)
        memset(h->flag, 0, n + 1);
    if (!h->grid) { /* tile lists (grids scan boxes instead: titer) */
        h->next = vt__alloc(&h->al, (n + 1) * sizeof *h->next);
        h->prev = vt__alloc(&h->al, (n + 1) * sizeof *h->prev);
        if (!h->next || !h->prev)
            return VT_E_NOMEM;
    }
    if (!((h->f || h->fg) && h->flag && h->e))
        return VT_E_NOMEM;
    if (h->fg)
        vt__prefault(&h->al, h->fg, (n + 1) * sizeof *h->fg);
    else
        vt__prefault(&h->al, h->f, (n + 1) * sizeof *h->f);
    vt__prefault(&h->al, h->e, (n + 1) * sizeof *h->e);
    vt__prefault(&h->al, h->flag, n + 1);
    if (h->next) {
        vt__prefault(&h->al, h->next, (n + 1) * sizeof *h->next);
        vt__prefault(&h->al, h->prev, (n + 1) * sizeof *h->prev);
        for (k = 0; k <= n; k++)
            h->next[k] = h->prev[k] = NONE;
    }
    return VT_OK;
}

static int new_handle(const struct vt_hierarchy_params *params, const struct vt_allocator *alloc,
                      vt_hierarchy **out)
{
    struct vt_allocator al;
    vt_hierarchy *h;
    struct vt_hierarchy_params def;
    size_t i;
    if (!params) {
        vt_hierarchy_params_default(&def);
        params = &def;
    }
    if ((params->select != VT_SELECT_L2 && params->select != VT_SELECT_LINF &&
         params->select != VT_SELECT_L2SUM) ||
        !(params->max_rms_pct >= 0 && params->max_rms_pct <= 100) ||
        !(params->max_err_pct >= 0 && params->max_err_pct <= 100) ||
        (params->nlevels && !params->levels) || params->threads > 16 ||
        !(params->quant_step >= 0 && params->quant_step < 1e300))
        return VT_E_INVALID;
    for (i = 1; i < params->nlevels; i++)
        if (params->levels[i] <= params->levels[i - 1])
            return VT_E_INVALID;
    vt__allocator_init(&al, alloc);
    h = vt__alloc(&al, sizeof *h);
    if (!h)
        return VT_E_NOMEM;
    memset(h, 0, sizeof *h);
    h->al = al;
    h->free_slot = NONE;
    h->prm = *params;
    if (params->nlevels) {
        h->want = vt__alloc(&al, params->nlevels * sizeof *h->want);
        if (!h->want) {
            vt__free(&al, h);
            return VT_E_NOMEM;
        }
        memcpy(h->want, params->levels, params->nlevels * sizeof *h->want);
        h->nwant = params->nlevels;
    }
    h->prm.levels = h->want;
    h->quant = params->quant_step;
    *out = h;
    return VT_OK;
}

/* With the values in h->f or h->fg: mark no-data (non-finite), build everything,
 * hand over. */
static int finish_create(vt_hierarchy *h, vt_hierarchy **out)
{
    size_t k;
    int r;
    for (k = 0; k < h->n; k++) {
        h->flag[k] = isfinite(fz(h, k)) ? FLAG_VALID : 0;
        if (!is_valid(h, k) && h->fg)
            h->fg[k] = NAN;
        else if (!is_valid(h, k))
            h->f[k] = NAN;
        h->nvalid += is_valid(h, k);
    }
    h->nodata = h->n - h->nvalid;
    if ((r = init_common(h)) != VT_OK) {
        vt_hierarchy_destroy(h);
        return r;
    }
    *out = h;
    return VT_OK;
}

int vt_hierarchy_create_grid(const float *z, uint32_t w, uint32_t hh,
                             const struct vt_hierarchy_params *params,
                             const struct vt_allocator *alloc, vt_hierarchy **out)
{
    vt_hierarchy *h;
    size_t n;
    int r;
    if (!out)
        return VT_E_INVALID;
    *out = NULL;
    if (!z || w == 0 || hh == 0 || (uint64_t)w * hh > INT32_MAX || w > VT_COORD_MAX + 1u ||
        hh > VT_COORD_MAX + 1u)
        return VT_E_INVALID;
    if ((r = new_handle(params, alloc, &h)) != VT_OK)
        return r;
    n = (size_t)w * hh;
    h->grid = 1, h->w = w, h->h = hh;
    h->sx = h->prm.grid_sx ? h->prm.grid_sx : 1;
    h->sy = h->prm.grid_sy ? h->prm.grid_sy : 1;
    if ((uint64_t)(w - 1) * h->sx > VT_COORD_MAX || (uint64_t)(hh - 1) * h->sy > VT_COORD_MAX) {
        r = VT_E_INVALID;
        goto fail;
    }
    if ((r = alloc_arrays(h, n)) != VT_OK)
        goto fail;
    memcpy(h->fg, z, n * sizeof *z);
    return finish_create(h, out);
fail:
    vt_hierarchy_destroy(h);
    return r;
}

int vt_hierarchy_create_points(size_t n, const int32_t *xy, const double *z,
                               const struct vt_hierarchy_params *params,
                               const struct vt_allocator *alloc, vt_hierarchy **out, size_t *bad)
{
    vt_hierarchy *h;
    size_t k;
    int r;
    if (!out)
        return VT_E_INVALID;
    *out = NULL;
    if ((!xy || !z) && n)
        return VT_E_INVALID;
    if (n > INT32_MAX) /* sample indices travel as int32 in the hull and duplicate scans */
        return VT_E_INVALID;
    for (k = 0; k < n; k++)
        if (xy[2 * k] < 0 || xy[2 * k] > VT_COORD_MAX || xy[2 * k + 1] < 0 ||
            xy[2 * k + 1] > VT_COORD_MAX) {
            if (bad)
                *bad = k;
            return VT_E_RANGE;
        }
    if ((r = new_handle(params, alloc, &h)) != VT_OK)
        return r;
    if ((r = alloc_arrays(h, n)) != VT_OK)
        goto fail;
    h->pxy = vt__alloc(&h->al, (2 * n + 1) * sizeof *h->pxy);
    if (!h->pxy) {
        r = VT_E_NOMEM;
        goto fail;
    }
    memcpy(h->pxy, xy, 2 * n * sizeof *xy);
    /* distinct positions: sort (x, y, index) triples */
    {
        int32_t *t = vt__alloc(&h->al, 3 * (n + 1) * sizeof *t);
        if (!t) {
            r = VT_E_NOMEM;
            goto fail;
        }
        for (k = 0; k < n; k++)
            t[3 * k] = xy[2 * k], t[3 * k + 1] = xy[2 * k + 1], t[3 * k + 2] = (int32_t)k;
        qsort(t, n, 3 * sizeof *t, cmp_pt);
        for (k = 1; k < n; k++)
            if (t[3 * k] == t[3 * k - 3] && t[3 * k + 1] == t[3 * k - 2]) {
                if (bad)
                    *bad = (size_t)t[3 * k + 2];
                vt__free(&h->al, t);
                r = VT_E_DUPLICATE;
                goto fail;
            }
        vt__free(&h->al, t);
    }
    memcpy(h->f, z, n * sizeof *z);
    return finish_create(h, out);
fail:
    vt_hierarchy_destroy(h);
    return r;
}

/* ---- refinement ------------------------------------------------------------------- */

/* ---- the change set, found and evaluated at once ----------------------------------
 *
 * For grids with large tiles the change set is evaluated while it is being found: the
 * sample set hands out its interior rows as it walks them (a row hook) into a feed
 * (feed.c), a helper first collects the evaluator's triangles - without the change
 * set, which gives the same values - then evaluates the published rows block by
 * block; the caller finds the set, makes the tile moves, then evaluates and digests
 * the blocks in order.  The few other changed samples (at the new site, on hull edges)
 * come after.  Same values and order of digests as the plain path. */

/* Samples per tile from which the change set is found and evaluated at once: change
 * sets of a few hundred samples and more (below, the narrower triangle search that
 * waits for the set is cheaper). */
#define FEED_TILES 48

enum { BEGUN_NOT_YET = -1000 }; /* vt__nnr_begin has not returned */

static void feed_row(void *ctx, const uint32_t *ks, size_t n)
{
    vt__feed_append(((vt_hierarchy *)ctx)->feed, ks, n);
}

/* Evaluate feed block b on this worker; a failure cancels the feed. */
static void feed_eval(vt_hierarchy *h, unsigned worker, size_t b)
{
    size_t begin, end;
    int r, none = 0;
    vt__feed_range(h->feed, b, &begin, &end);
    r = vt__nnr_eval(h->nnr, worker, vt__feed_items(h->feed) + begin, end - begin, h->fval + begin);
    if (r != VT_OK) {
        atomic_compare_exchange_strong(&h->feed_err, &none, r);
        vt__feed_cancel(h->feed);
    }
    vt__feed_done(h->feed, b);
}

/* A helper: the triangle search (helper 1), then blocks until none will come. */
static void feed_task(void *ctx, unsigned worker)
{
    vt_hierarchy *h = ctx;
    size_t b;
    int c;
    struct vt__wait w = VT__WAIT_INIT(0);
    if (worker == 1) {
        struct vt__values vs = values_of(h);
        int r = vt__nnr_begin(h->nnr, h->dt, &vs, h->feed_site, h->w, h->sx, h->sy, NULL, 0);
        VT__HAPPENS_BEFORE(&h->begun); /* the collected triangles, for every worker */
        atomic_store_explicit(&h->begun, r, memory_order_release);
    } else {
        while (atomic_load_explicit(&h->begun, memory_order_acquire) == BEGUN_NOT_YET)
            vt__wait_turn(h->pool, &w);
    }
    if (atomic_load_explicit(&h->begun, memory_order_acquire) != VT_OK)
        return;
    VT__HAPPENS_AFTER(&h->begun);
    w.turns = 0;
    while ((c = vt__feed_claim(h->feed, &b)) >= 0) {
        if (c == 0)
            vt__wait_turn(h->pool, &w); /* the caller is still on the rows */
        else
            feed_eval(h, worker, b), w.turns = 0;
    }
}

/* The change set and the moves of new site s (samples.c).  With h->feeding set on
 * return, helpers are evaluating it (finish with feed_finish, or feed_stop). */
static int step_update(vt_hierarchy *h, uint32_t s, const uint32_t **ch, size_t *nch,
                       const uint32_t **mv, const uint32_t **pv, size_t *nmv)
{
    int r, begun;
    struct vt__wait w = VT__WAIT_INIT(1);
    h->feeding = 0;
    if (!h->nnr || vt__pool_threads(h->pool) < 2 || h->nvalid < FEED_TILES * h->nsites) {
        if (h->feed) { /* tiles only get smaller: 12 bytes per sample back for the sites */
            vt__feed_destroy(h->feed), h->feed = NULL;
            vt__free(&h->al, h->fval), h->fval = NULL;
        }
        return vt_samples_update(h->S, h->dt, s, ch, nch, mv, pv, nmv);
    }
    if (vt__pool_usable(h->pool) < 2) /* the machine is busy: this step on one thread */
        return vt_samples_update(h->S, h->dt, s, ch, nch, mv, pv, nmv);
    if (!h->feed) {
        if ((r = vt__feed_create(&h->al, h->n, h->w, NNR_BLOCK, &h->feed)) != VT_OK)
            return r;
        VT__ATOMIC_VARIABLE(&h->begun, sizeof h->begun);
        VT__ATOMIC_VARIABLE(&h->feed_err, sizeof h->feed_err);
    }
    if (!h->fval && !(h->fval = vt__alloc(&h->al, (h->n + 1) * sizeof *h->fval)))
        return VT_E_NOMEM;
    vt__feed_reset(h->feed);
    atomic_store_explicit(&h->begun, BEGUN_NOT_YET, memory_order_relaxed);
    atomic_store_explicit(&h->feed_err, 0, memory_order_relaxed);
    h->feed_site = s;
    vt__samples_set_row_hook(h->S, feed_row, h);
    vt__pool_launch(h->pool, vt__pool_threads(h->pool) - 1, feed_task, h);
    r = vt_samples_update(h->S, h->dt, s, ch, nch, mv, pv, nmv);
    vt__samples_set_row_hook(h->S, NULL, NULL);
    vt__feed_close(h->feed);
    while ((begun = atomic_load_explicit(&h->begun, memory_order_acquire)) == BEGUN_NOT_YET)
        vt__wait_turn(h->pool, &w);
    VT__HAPPENS_AFTER(&h->begun);
    if (r != VT_OK || begun != VT_OK) {
        /* a failed search, or an insertion the evaluator does not cover (the hull
         * grew): the plain path takes over */
        vt__feed_cancel(h->feed);
        vt__pool_join(h->pool);
        return r != VT_OK ? r : begun == VT_E_UNSUPPORTED ? VT_OK : begun;
    }
    h->feeding = 1;
    return VT_OK;
}

/* Stop a running feed without its values (a failure in between). */
static void feed_stop(vt_hierarchy *h)
{
    if (h->feeding) {
        vt__feed_cancel(h->feed);
        vt__pool_join(h->pool);
        h->feeding = 0;
    }
}

/* The caller's part of a running feed: the moves, then blocks - digested in order as
 * they finish, evaluated here while none is finished - then the other changed
 * samples. */
static int feed_finish(vt_hierarchy *h)
{
    struct vt__feed *f = h->feed;
    const uint32_t *items = vt__feed_items(f), *xs;
    size_t c = 0, b, nx, j, no = 0;
    int r;
    struct vt__wait w = VT__WAIT_INIT(1);
    flush_moves(h);
    for (;;) {
        int got;
        if (c < vt__feed_blocks(f) && vt__feed_is_done(f, c)) {
            size_t begin, end;
            if (atomic_load_explicit(&h->feed_err, memory_order_relaxed) != 0)
                break;
            vt__feed_range(f, c, &begin, &end);
            for (j = begin; j < end; j++)
                new_value(h, items[j], h->fval[j]);
            c++;
            continue;
        }
        if ((got = vt__feed_claim(f, &b)) > 0)
            feed_eval(h, 0, b), w = (struct vt__wait)VT__WAIT_INIT(1);
        else if (got < 0 && c == vt__feed_blocks(f))
            break;
        else
            vt__wait_turn(h->pool, &w); /* a helper is on block c */
    }
    vt__pool_join(h->pool);
    h->feeding = 0;
    if ((r = atomic_load_explicit(&h->feed_err, memory_order_relaxed)) != 0)
        return r;
    /* the changed samples no row held: the new site's own, those on hull edges */
    xs = vt__samples_extras(h->S, &nx);
    if ((r = vt__grow(&h->al, (void **)&h->oks, &h->cap_oks, nx + 1, sizeof *h->oks)) != VT_OK)
        return r;
    for (j = 0; j < nx; j++) {
        if (is_site(h, xs[j])) /* Sibson at a site is its value, exactly (weight 1) */
            new_value(h, xs[j], site_value(h, h->own[xs[j]]));
        else
            h->oks[no++] = xs[j];
    }
    return eval_samples(h, h->oks, no, new_value);
}

static int step(vt_hierarchy *h, int *committed)
{
    const uint32_t *ch, *mv, *pv;
    size_t nch, nmv, j;
    uint32_t m, p, s;
    int32_t x, y;
    int r, which;

    which = h->prm.select == VT_SELECT_LINF ? 1 : 0;
    /* Squared errors below the fixed-point resolution (2^-61 amplitude^2) make a
     * tile's l2 key 0 while its errors are not: with no positive l2 key left, fall
     * back to the largest error, so that "every error is zero" is exact. */
    m = which == 0 && h->hp[0].n ? h->hp[0].a[0].s : linf_top(h);
    if (m == NONE)
        return VT_E_NOT_FOUND;
    resolve(h, m);
    if (tile_key(h, 1, m) == 0.0 || tile_of(h, m)->argmax == NONE)
        return VT_E_NOT_FOUND; /* every error is zero */
    p = tile_of(h, m)->argmax;
    position(h, p, &x, &y);
    /* everything that can fail before the triangulation changes, fails here */
    if ((r = grow_sites(h, h->nsites + 1)) != VT_OK)
        return r;
    r = vt_delaunay_insert(h->dt, x, y, m, &s);
    if (r != VT_OK) {
        set_err(h, "inserting sample %lu: %s", (unsigned long)p, vt_strerror(r));
        return r == VT_E_DUPLICATE ? VT_E_CHECK : r;
    }
    *committed = 1;
    if ((r = add_site(h, s, p)) != VT_OK)
        return r;
    if ((r = step_update(h, s, &ch, &nch, &mv, &pv, &nmv)) != VT_OK)
        return r;
    /* The affected tiles: their keys are fixed in both heaps once all their data is
     * new, one after the other (each heap compares by the keys its members were
     * placed with, so every fix starts from a valid heap). */
    /* (the changed samples' tiles: as their new values come in, new_value) */
    h->naff = 0;
    if ((r = vt__grow(&h->al, (void **)&h->aff, &h->cap_aff, 2 * (1 + nmv + nch),
                      sizeof *h->aff)) != VT_OK) {
        feed_stop(h);
        return r;
    }
    if (1 + nmv + nch > h->hw)
        h->hw = 1 + nmv + nch;
    affect(h, s);
    for (j = 0; j < nmv; j++)
        affect(h, pv[j]);
    /* tile moves first (flush_moves: hidden behind the first evaluations), then the
     * new values */
    h->mv = mv, h->pv = pv, h->nmv = nmv, h->mvsite = s, h->moves_pending = 1;
    if ((r = h->feeding ? feed_finish(h) : eval_changed(h, s, ch, nch)) != VT_OK)
        return r;
    flush_moves(h); /* (an empty change set) */
    if (fabs(h->e[p]) > h->site_linf)
        h->site_linf = fabs(h->e[p]);
    affected_unique(h);
    for (j = 0; j < h->naff; j++) {
        heap_fix(h, 0, h->aff[j]);
        heap_fix(h, 1, h->aff[j]);
        tile_free(h, h->aff[j]);
    }
    if (h->nsites % RELEASE_PERIOD == 0)
        release_scratch(h);
    return levels_upto(h);
}

/* The refinement state is gone (vt_hierarchy_trim): say so for what needed it. */
static int trimmed(vt_hierarchy *h)
{
    if (h->trimmed)
        set_err(h, "the hierarchy was trimmed (vt_hierarchy_trim): only its results remain");
    return h->trimmed;
}

/* A step that fails after the triangulation changed leaves the handle half updated:
 * the failure is sticky, every later step and run returns it. */
int vt_hierarchy_step(vt_hierarchy *h)
{
    int r, committed = 0;
    if (!h || trimmed(h))
        return VT_E_INVALID;
    if (h->broken)
        return h->broken;
    r = step(h, &committed);
    if (r != VT_OK && r != VT_E_NOT_FOUND && committed) {
        h->broken = r;
        set_err(h, "a refinement step failed half way (%s); the hierarchy is unusable",
                vt_strerror(r));
    }
    return r;
}

int vt_hierarchy_run(vt_hierarchy *h, vt_progress_fn progress, void *opaque)
{
    size_t steps = 0;
    int r = VT_OK;
    if (!h || h->ran || trimmed(h))
        return VT_E_INVALID;
    h->ran = 1;
    for (;;) {
        if (h->prm.max_tiles && h->nsites >= h->prm.max_tiles)
            break;
        if (h->prm.max_rms_pct > 0 && pct(h, global_rms(h)) <= h->prm.max_rms_pct)
            break;
        if (h->prm.max_err_pct > 0 && pct(h, global_linf(h)) <= h->prm.max_err_pct)
            break;
        r = vt_hierarchy_step(h);
        if (r == VT_E_NOT_FOUND) {
            r = VT_OK;
            break;
        }
        if (r != VT_OK)
            return r;
        if (progress && ++steps % 4096 == 0 && progress(opaque, h->nsites, pct(h, global_rms(h))))
            break;
    }
    return record_level(h);
}

int vt_hierarchy_trim(vt_hierarchy *h)
{
    if (!h)
        return VT_E_INVALID;
    if (h->trimmed)
        return VT_OK;
    if (!h->site_sample) { /* a grid's: its sites' positions go with the triangulation */
        size_t i;
        if (!(h->site_sample = vt__alloc(&h->al, (h->nsites + 1) * sizeof *h->site_sample)))
            return VT_E_NOMEM;
        for (i = 0; i < h->nsites; i++)
            h->site_sample[i] = vt__grid_sample(h->dt, (uint32_t)i, h->w, h->sx, h->sy);
    }
    h->trim_linf = global_linf_const(h); /* the queues it is found in go */
    release_work(h);
    h->trimmed = 1;
    return VT_OK;
}

/* ---- results -------------------------------------------------------------------- */

void vt_hierarchy_info(const vt_hierarchy *h, struct vt_hierarchy_info *o)
{
    memset(o, 0, sizeof *o);
    if (!h)
        return;
    o->samples = h->nvalid;
    o->nodata = h->nodata;
    o->hull_sites = h->nhull;
    o->tiles = h->nsites;
    o->zmin = h->zmin, o->zmax = h->zmax, o->amplitude = h->amp;
    o->rms = global_rms(h);
    o->linf = global_linf_const(h);
    o->l2_pct = pct(h, o->rms);
    o->linf_pct = pct(h, o->linf);
}

size_t vt_hierarchy_level_count(const vt_hierarchy *h)
{
    return h ? h->nlv : 0;
}

int vt_hierarchy_level(const vt_hierarchy *h, size_t k, struct vt_level *out)
{
    if (!h || !out)
        return VT_E_INVALID;
    if (k >= h->nlv)
        return VT_E_NOT_FOUND;
    *out = h->lv[k];
    return VT_OK;
}

int vt_hierarchy_sites(const vt_hierarchy *h, uint32_t *out, size_t cap, size_t *n)
{
    if (!h || !n)
        return VT_E_INVALID;
    *n = h->nsites;
    if (cap < h->nsites)
        return VT_E_DST_TOO_SMALL;
    for (size_t i = 0; i < h->nsites; i++)
        out[i] = sample_of(h, (uint32_t)i);
    return VT_OK;
}

void vt_hierarchy_sample(const vt_hierarchy *h, size_t k, int32_t *x, int32_t *y, double *z)
{
    position(h, k, x, y);
    *z = fz(h, k);
}

double vt_hierarchy_site_value(const vt_hierarchy *h, size_t j)
{
    return h && j < h->nsites ? site_value(h, (uint32_t)j) : NAN;
}

void vt_hierarchy_params_get(const vt_hierarchy *h, struct vt_hierarchy_params *out)
{
    *out = h->prm;
}

int vt_hierarchy_grid_size(const vt_hierarchy *h, uint32_t *w, uint32_t *hh)
{
    *w = h->grid ? h->w : 0;
    *hh = h->grid ? h->h : 0;
    return h->grid;
}

size_t vt_hierarchy_sample_count(const vt_hierarchy *h)
{
    return h->n;
}

double vt_hierarchy_error(const vt_hierarchy *h, size_t k)
{
    return is_valid(h, k) ? h->e[k] : NAN;
}

double vt_hierarchy_approx(const vt_hierarchy *h, size_t k)
{
    return is_valid(h, k) ? fz(h, k) - h->e[k] : NAN;
}

int vt_hierarchy_tiles(const vt_hierarchy *h, struct vt_tile *out, size_t cap, size_t *n)
{
    size_t i;
    if (!h || !n)
        return VT_E_INVALID;
    *n = h->nsites;
    if (h->trimmed) /* the tiles went with it */
        return VT_E_INVALID;
    if (cap < h->nsites)
        return VT_E_DST_TOO_SMALL;
    for (i = 0; i < h->nsites; i++) {
        const struct tile t = tile_view(h, (uint32_t)i);
        struct titer it;
        uint32_t k;
        out[i].site = (uint32_t)i;
        out[i].samples = t.count;
        out[i].rms = t.count ? sqrt((double)tsum(&t) / h->scale / t.count) : 0.0;
        out[i].linf = 0.0;
        for (k = titer_first(h, (uint32_t)i, &it); k != NONE; k = titer_next(h, &it))
            if (fabs(h->e[k]) > out[i].linf) /* sites included */
                out[i].linf = fabs(h->e[k]);
    }
    return VT_OK;
}

/* How far a stored value may be from a from-scratch canonical evaluation.  Grid
 * change sets are evaluated by local terms (nn_raster.c), which sum the same areas
 * grouped differently: the two agree to rounding, a few units in the last place of
 * the values' scale (test_nn_raster: at most 7e-16 of it, 5e-5 of this bound), far
 * below any height resolution (float32 input: 2^-24).  The scale counts the height
 * step: quantised site values can lie up to a step away from the samples.  Scattered
 * samples use the canonical evaluator itself and agree bit for bit. */
static double verify_tolerance(const vt_hierarchy *h)
{
    double m = fabs(h->zmin) > fabs(h->zmax) ? fabs(h->zmin) : fabs(h->zmax);
    return h->grid ? ldexp(m + h->amp + h->quant, -36) : 0.0;
}

int vt_hierarchy_verify(vt_hierarchy *h)
{
    double tol;
    vt_delaunay *dt = NULL;
    vt_sibson *sb = NULL;
    __int128 total = 0, *sums = NULL;
    double *vals = NULL; /* the site values as an array, for the canonical evaluator */
    uint32_t *counts = NULL;
    size_t i, k;
    int r;

    if (!h || trimmed(h))
        return VT_E_INVALID;
    sums = vt__alloc(&h->al, h->nsites * sizeof *sums);
    vals = vt__alloc(&h->al, (h->nsites + 1) * sizeof *vals);
    counts = vt__alloc(&h->al, h->nsites * sizeof *counts);
    if (!sums || !counts || !vals) {
        r = VT_E_NOMEM;
        goto out;
    }
    memset(sums, 0, h->nsites * sizeof *sums);
    memset(counts, 0, h->nsites * sizeof *counts);
    if ((r = vt_delaunay_create(h->nsites, &h->al, &dt)) != VT_OK)
        goto out;
    for (i = 0; i < h->nsites; i++) {
        int32_t x, y;
        uint32_t id;
        position(h, sample_of(h, (uint32_t)i), &x, &y);
        vals[i] = site_value(h, (uint32_t)i);
        if ((r = vt_delaunay_insert(dt, x, y, VT_NO_SITE, &id)) != VT_OK || id != i) {
            set_err(h, "rebuilding site %zu failed", i);
            r = VT_E_CHECK;
            goto out;
        }
    }
    if ((r = vt_sibson_create(dt, &h->al, &sb)) != VT_OK)
        goto out;
    tol = verify_tolerance(h);
    r = VT_E_CHECK;
    for (k = 0; k < h->n; k++) {
        int32_t x, y;
        double a;
        uint32_t o;
        if (!is_valid(h, k))
            continue;
        position(h, k, &x, &y);
        if (vt_sibson_value(sb, vals, 1, x, y, &a) != VT_OK)
            goto out;
        if (!(fabs(fz(h, k) - a - h->e[k]) <= tol)) {
            set_err(h, "sample %zu: stored error %.17g, from scratch %.17g", k, h->e[k],
                    fz(h, k) - a);
            goto out;
        }
        if (vt_delaunay_nearest(dt, x, y, VT_NO_SITE, &o) != VT_OK ||
            o != vt_samples_owner(h->S, k)) {
            set_err(h, "sample %zu: stored tile %lu, nearest site %lu", k,
                    (unsigned long)vt_samples_owner(h->S, k), (unsigned long)o);
            goto out;
        }
        sums[o] += qsq(h, h->e[k]);
        counts[o]++;
        total += qsq(h, h->e[k]);
    }
    if (total != h->total) {
        set_err(h, "global sum of squared errors differs from a recomputation");
        goto out;
    }
    for (i = 0; i < h->nsites; i++) {
        const struct tile tv = tile_view(h, (uint32_t)i);
        uint32_t best = scan_max(h, (uint32_t)i), am = tv.argmax, t = h->slot[i];
        if (sums[i] != tsum(&tv) || counts[i] != tv.count) {
            set_err(h, "tile %zu: sum or count differs from a recomputation", i);
            goto out;
        }
        if (t == NONE ? counts[i] != 1 : t >= h->nslots || counts[i] < 2) {
            set_err(h, "tile %zu: %s", i,
                    t == NONE ? "no record, but more than its site"
                              : "a record, for its site alone");
            goto out;
        }
        { /* its samples as scans find them: its list - from its site's sample, every
             * member its own, back links right - or its box's (every sample it owns) */
            uint32_t q, prv = NONE, len = 0;
            struct titer it;
            for (q = titer_first(h, (uint32_t)i, &it); q != NONE && len <= tv.count;
                 q = titer_next(h, &it)) {
                if ((h->prev && h->prev[q] != prv) || h->own[q] != i)
                    break;
                prv = q, len++;
            }
            if (q != NONE || len != tv.count) {
                set_err(h, "tile %zu: %s", i,
                        h->next ? "sample list broken" : "its box misses samples it owns");
                goto out;
            }
        }
        if (is_stale(&tv) ? best != NONE && !(fabs(h->e[best]) <= (double)tbound(&tv))
                          : am != best) {
            set_err(h, "tile %zu: %s maximum", i, is_stale(&tv) ? "unbounded" : "wrong");
            goto out;
        }
        for (k = 0; k < 2 && t != NONE; k++) {
            double key = tile_key(h, (int)k, (uint32_t)i);
            const struct heap *hp = &h->hp[k];
            if (key > 0 ? hp->pos[t] == NONE || hp->pos[t] >= hp->n || hp->a[hp->pos[t]].s != i ||
                              hp->a[hp->pos[t]].t != t || hp->a[hp->pos[t]].key != key
                        : hp->pos[t] != NONE) {
                set_err(h, "tile %zu: %s key out of date or membership wrong", i,
                        k ? "max-heap" : "l2 heap");
                goto out;
            }
        }
    }
    {
        double sl = 0;
        size_t nsite = 0;
        for (k = 0; k < h->n; k++)
            nsite += is_site(h, k);
        for (i = 0; i < h->nsites; i++) {
            uint32_t k2 = sample_of(h, (uint32_t)i);
            if (!is_site(h, k2)) {
                set_err(h, "site %zu's sample %lu is not marked", i, (unsigned long)k2);
                goto out;
            }
            if (fabs(h->e[k2]) > sl)
                sl = fabs(h->e[k2]);
        }
        if (nsite != h->nsites || sl != h->site_linf) {
            set_err(h, "site marks or the sites' max error differ from a recomputation");
            goto out;
        }
    }
    { /* every slot either one tile's or freed, once */
        uint8_t *seen = vt__alloc(&h->al, h->nslots + 1);
        uint32_t t;
        size_t nseen = 0, nfree = 0;
        if (!seen) {
            r = VT_E_NOMEM;
            goto out;
        }
        memset(seen, 0, h->nslots + 1);
        for (i = 0; i < h->nsites; i++)
            if ((t = h->slot[i]) != NONE && !seen[t])
                seen[t] = 1, nseen++;
        for (t = h->free_slot; t != NONE && t < h->nslots && !seen[t]; t = h->tiles[t].count)
            seen[t] = 1, nseen++, nfree++;
        vt__free(&h->al, seen);
        if (t != NONE || nseen != h->nslots || nfree != h->nfree) {
            set_err(h, "tile record slots: shared, lost or a broken free list");
            goto out;
        }
    }
    for (k = 0; k < 2; k++)
        for (i = 0; i < h->hp[k].n; i++)
            if (h->hp[k].a[i].t != h->slot[h->hp[k].a[i].s] ||
                h->hp[k].a[i].key != tile_key(h, (int)k, h->hp[k].a[i].s) ||
                (i > 0 && above(&h->hp[k].a[i], &h->hp[k].a[(i - 1) / 2]))) {
                set_err(h, "heap %zu out of order or with a stale key", k);
                goto out;
            }
    r = VT_OK;
out:
    vt_sibson_destroy(sb);
    vt_delaunay_destroy(dt);
    vt__free(&h->al, sums);
    vt__free(&h->al, vals);
    vt__free(&h->al, counts);
    return r;
}
