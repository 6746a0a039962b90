/*
 * datagen_ds.c - diamond-square midpoint displacement.
 *
 * Fournier, Fussell & Carpenter, "Computer rendering of stochastic models",
 * CACM 25(6), 1982.  The lattice has (S+1)^2 nodes, S = 2^levels, node (i, j)
 * at u = i/S, v = j/S.  The four corners get a displacement of range 1; pass
 * p = 1..levels, with half-step h = S >> p, first sets every diamond centre
 * (i/h and j/h odd) to the mean of its four diagonal neighbours at distance h,
 * then every square mid-edge (exactly one of i/h, j/h odd) to the mean of its
 * two to four axis neighbours at distance h (three on the border), each plus
 * a displacement of range scale[p] = 2^(-roughness p).
 *
 * Unlike the classic sequential version, the displacement of a node is a
 * hash of (seed, i, j) rather than the next number of one stream.  That makes
 * every node a function of its coordinates only, so a single node, and so a
 * single point, can be evaluated without the whole lattice: a node depends on
 * at most eight nodes of the next coarser pass (square nodes through the
 * diamond centres next to them), and the set of nodes needed at each pass
 * stays within about two cells of the point, O(levels) nodes in all.
 * vt__dg_ds_eval() computes that set with a small memo; the lattice builder
 * computes every node.  Both combine neighbours through combine() in the
 * same order, so they agree bit for bit (tests/unit/test_datagen.c checks).
 */
#include <math.h>
#include <stdlib.h>

#include "datagen_internal.h"
#include "datagen_math.h"

#define MAX_LEVELS 16

struct ds {
    uint64_t seed;
    unsigned levels;
    uint32_t side;
    double scale[MAX_LEVELS + 1];
};

static void ds_setup(const struct vt_datagen_field *f, struct ds *d)
{
    double r;
    unsigned p;
    struct vt__dg_rng rng;
    vt__dg_rng_init(&rng, f->seed, VT__DG_TAG_DS);
    d->seed = vt__dg_rng_next(&rng);
    d->levels = (unsigned)f->params[0];
    d->side = UINT32_C(1) << d->levels;
    r = vt__dg_pow(2.0, -f->params[1]);
    d->scale[0] = 1.0;
    for (p = 1; p <= d->levels; p++)
        d->scale[p] = d->scale[p - 1] * r;
}

/* Displacement of node (i, j) created by pass `pass`. */
static double disp(const struct ds *d, uint32_t i, uint32_t j, unsigned pass)
{
    double unit = vt__dg_unit(vt__dg_hash2(d->seed, (int64_t)i, (int64_t)j));
    return (2.0 * unit - 1.0) * d->scale[pass];
}

/* Half-step h of the pass that creates node (i, j) and that pass's index;
 * h == side and pass 0 for the corners. */
static unsigned node_pass(const struct ds *d, uint32_t i, uint32_t j, uint32_t *step)
{
    uint32_t g = i | j;
    uint32_t h = g & (0u - g); /* lowest set bit, 0 if g == 0 */
    unsigned pass = d->levels;
    if (h == 0 || h >= d->side) {
        *step = d->side;
        return 0;
    }
    *step = h;
    while (h > 1) {
        h >>= 1;
        pass--;
    }
    return pass;
}

/* Mean of the neighbours, given in canonical order, plus the displacement. */
static double combine(const double *nb, unsigned n, double dsp)
{
    double s = nb[0];
    unsigned k;
    for (k = 1; k < n; k++)
        s += nb[k];
    return s / (double)n + dsp;
}

/*
 * Canonical neighbour lists.  Diamond centre: (i-h, j-h), (i+h, j-h),
 * (i-h, j+h), (i+h, j+h).  Square mid-edge: (i-h, j), (i+h, j), (i, j-h),
 * (i, j+h), skipping those outside the lattice.  Returns the count.
 */
static unsigned neighbours(const struct ds *d, uint32_t i, uint32_t j, uint32_t h, uint32_t ni[4],
                           uint32_t nj[4])
{
    unsigned n = 0;
    if (((i / h) & 1u) && ((j / h) & 1u)) {
        ni[0] = i - h, nj[0] = j - h;
        ni[1] = i + h, nj[1] = j - h;
        ni[2] = i - h, nj[2] = j + h;
        ni[3] = i + h, nj[3] = j + h;
        return 4;
    }
    if (i >= h)
        ni[n] = i - h, nj[n] = j, n++;
    if (i + h <= d->side)
        ni[n] = i + h, nj[n] = j, n++;
    if (j >= h)
        ni[n] = i, nj[n] = j - h, n++;
    if (j + h <= d->side)
        ni[n] = i, nj[n] = j + h, n++;
    return n;
}

/* ---- pointwise evaluation ---- */

/* A point needs at most about 14 nodes per level (measured: 201 at 16
 * levels), so a table of 1024 with at most 512 entries never fills. */
#define MEMO_SIZE 1024 /* power of two */
#define MEMO_LIMIT (MEMO_SIZE / 2)

struct memo {
    uint64_t key[MEMO_SIZE]; /* 0 = empty, else ((i << 32) | j) + 1 */
    double val[MEMO_SIZE];
    unsigned count;
};

static double node_value(const struct ds *d, struct memo *m, uint32_t i, uint32_t j)
{
    uint64_t key = (((uint64_t)i << 32) | j) + 1;
    size_t slot = (size_t)(vt__dg_mix64(key) & (MEMO_SIZE - 1));
    uint32_t h, ni[4], nj[4];
    double nb[4], value;
    unsigned pass, n, k;

    while (m->key[slot] != 0) {
        if (m->key[slot] == key)
            return m->val[slot];
        slot = (slot + 1) & (MEMO_SIZE - 1);
    }
    pass = node_pass(d, i, j, &h);
    if (pass == 0) {
        value = disp(d, i, j, 0);
    } else {
        n = neighbours(d, i, j, h, ni, nj);
        for (k = 0; k < n; k++)
            nb[k] = node_value(d, m, ni[k], nj[k]);
        value = combine(nb, n, disp(d, i, j, pass));
    }
    /* The recursion may have filled slots; find a free one again.  The memo
     * only saves work, so when it is full the value is simply not kept. */
    if (m->count < MEMO_LIMIT) {
        slot = (size_t)(vt__dg_mix64(key) & (MEMO_SIZE - 1));
        while (m->key[slot] != 0)
            slot = (slot + 1) & (MEMO_SIZE - 1);
        m->key[slot] = key;
        m->val[slot] = value;
        m->count++;
    }
    return value;
}

/* Cell of the lattice containing (u, v), clamped to the square, and the
 * position inside it. */
static void locate(uint32_t side, double u, double v, uint32_t *i0, uint32_t *j0, double *tx,
                   double *ty)
{
    double fx, fy;
    if (!(u > 0.0))
        u = 0.0;
    if (u > 1.0)
        u = 1.0;
    if (!(v > 0.0))
        v = 0.0;
    if (v > 1.0)
        v = 1.0;
    fx = u * (double)side;
    fy = v * (double)side;
    *i0 = (uint32_t)fx;
    *j0 = (uint32_t)fy;
    if (*i0 >= side)
        *i0 = side - 1;
    if (*j0 >= side)
        *j0 = side - 1;
    *tx = fx - (double)*i0;
    *ty = fy - (double)*j0;
}

static double blend(const struct vt_datagen_field *f, double v00, double v10, double v01,
                    double v11, double tx, double ty)
{
    double a = v00 + tx * (v10 - v00);
    double b = v01 + tx * (v11 - v01);
    return f->params[3] + f->params[2] * (a + ty * (b - a));
}

double vt__dg_ds_eval(const struct vt_datagen_field *f, double u, double v)
{
    struct ds d;
    struct memo m;
    uint32_t i0, j0;
    double tx, ty, v00, v10, v01, v11;
    unsigned k;
    ds_setup(f, &d);
    for (k = 0; k < MEMO_SIZE; k++)
        m.key[k] = 0;
    m.count = 0;
    locate(d.side, u, v, &i0, &j0, &tx, &ty);
    v00 = node_value(&d, &m, i0, j0);
    v10 = node_value(&d, &m, i0 + 1, j0);
    v01 = node_value(&d, &m, i0, j0 + 1);
    v11 = node_value(&d, &m, i0 + 1, j0 + 1);
    return blend(f, v00, v10, v01, v11, tx, ty);
}

/* ---- the whole lattice ---- */

int vt__dg_ds_lattice_build(const struct vt_datagen_field *f, struct vt__dg_ds_lattice *lat)
{
    struct ds d;
    size_t n1;
    double *node;
    unsigned p, n, k;
    uint32_t i, j, h, ni[4], nj[4];
    double nb[4];

    ds_setup(f, &d);
    n1 = (size_t)d.side + 1;
    if (n1 > SIZE_MAX / sizeof(double) / n1)
        return VT_E_NOMEM;
    node = malloc(n1 * n1 * sizeof(double));
    if (node == NULL)
        return VT_E_NOMEM;
    node[0] = disp(&d, 0, 0, 0);
    node[d.side] = disp(&d, d.side, 0, 0);
    node[d.side * n1] = disp(&d, 0, d.side, 0);
    node[d.side * n1 + d.side] = disp(&d, d.side, d.side, 0);
    for (p = 1; p <= d.levels; p++) {
        h = d.side >> p;
        for (j = h; j < d.side; j += 2 * h) /* diamond centres */
            for (i = h; i < d.side; i += 2 * h) {
                n = neighbours(&d, i, j, h, ni, nj);
                for (k = 0; k < n; k++)
                    nb[k] = node[nj[k] * n1 + ni[k]];
                node[j * n1 + i] = combine(nb, n, disp(&d, i, j, p));
            }
        for (j = 0; j <= d.side; j += h) /* square mid-edges */
            for (i = ((j / h) & 1u) ? 0 : h; i <= d.side; i += 2 * h) {
                n = neighbours(&d, i, j, h, ni, nj);
                for (k = 0; k < n; k++)
                    nb[k] = node[nj[k] * n1 + ni[k]];
                node[j * n1 + i] = combine(nb, n, disp(&d, i, j, p));
            }
    }
    lat->node = node;
    lat->side = d.side;
    return VT_OK;
}

double vt__dg_ds_lattice_eval(const struct vt_datagen_field *f, const struct vt__dg_ds_lattice *lat,
                              double u, double v)
{
    size_t n1 = (size_t)lat->side + 1;
    uint32_t i0, j0;
    double tx, ty;
    const double *row0, *row1;
    locate(lat->side, u, v, &i0, &j0, &tx, &ty);
    row0 = lat->node + (size_t)j0 * n1;
    row1 = row0 + n1;
    return blend(f, row0[i0], row0[i0 + 1], row1[i0], row1[i0 + 1], tx, ty);
}

void vt__dg_ds_lattice_free(struct vt__dg_ds_lattice *lat)
{
    free(lat->node);
    lat->node = NULL;
    lat->side = 0;
}
