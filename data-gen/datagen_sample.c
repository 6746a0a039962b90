/*
 * datagen_sample.c - no-data holes in grids and scattered samplings.
 *
 * Every random choice comes from a SplitMix64 stream derived from the seed
 * and a per-purpose tag, and draws are consumed in a fixed order whatever the
 * outcome of a test, so results depend on the arguments only.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "datagen_internal.h"
#include "datagen_math.h"

/* ---- holes ---- */

/* Canonical quiet NaN, so that the output bytes do not depend on how the
 * platform spells NAN. */
static float nodata_value(void)
{
    uint32_t bits = UINT32_C(0x7fc00000);
    float f;
    memcpy(&f, &bits, sizeof f);
    return f;
}

int vt_datagen_holes(float *grid, uint32_t w, uint32_t h, double fraction, double radius,
                     uint64_t seed, size_t *nodata)
{
    struct vt__dg_rng rng;
    size_t n, target, holes = 0, k;
    const float nan = nodata_value();

    if (grid == NULL || w == 0 || h == 0 || w > SIZE_MAX / h)
        return VT_E_INVALID;
    if (!(fraction >= 0.0 && fraction <= 1.0) || !(radius >= 0.0 && radius <= 1e6))
        return VT_E_INVALID;
    n = (size_t)w * h;
    /* round(fraction * n) without overflow of the intermediate for huge n */
    target = (size_t)floor(fraction * (double)n + 0.5);
    if (target > n)
        target = n;
    for (k = 0; k < n; k++)
        if (grid[k] != grid[k])
            holes++;
    if (radius == 0.0) {
        radius = (double)(w < h ? w : h) / 20.0;
        if (radius < 1.0)
            radius = 1.0;
    }
    vt__dg_rng_init(&rng, seed, VT__DG_TAG_HOLES);
    while (holes < target) {
        /* Centre: a random cell, moved forward (wrapping) to the next cell
         * that is not a hole yet, so that every blob adds at least one. */
        size_t at = (size_t)vt__dg_rng_below(&rng, n);
        double rad = radius * (0.5 + vt__dg_rng_unit(&rng));
        double a2 = 0.3 * vt__dg_rng_unit(&rng) - 0.15, b2 = 0.3 * vt__dg_rng_unit(&rng) - 0.15;
        double a3 = 0.3 * vt__dg_rng_unit(&rng) - 0.15, b3 = 0.3 * vt__dg_rng_unit(&rng) - 0.15;
        double reach;
        int64_t cx, cy, x, y, x0, x1, y0, y1, ext;
        while (grid[at] != grid[at])
            at = at + 1 == n ? 0 : at + 1;
        cx = (int64_t)(at % w);
        cy = (int64_t)(at / w);
        /* The outline factor 1 + a2 cos2t + b2 sin2t + a3 cos3t + b3 sin3t lies
         * in [0.4, 1.6]. */
        reach = ceil(1.6 * rad);
        ext = (int64_t)reach;
        x0 = cx - ext < 0 ? 0 : cx - ext;
        y0 = cy - ext < 0 ? 0 : cy - ext;
        x1 = cx + ext >= (int64_t)w ? (int64_t)w - 1 : cx + ext;
        y1 = cy + ext >= (int64_t)h ? (int64_t)h - 1 : cy + ext;
        for (y = y0; y <= y1 && holes < target; y++)
            for (x = x0; x <= x1 && holes < target; x++) {
                float *cell = grid + (size_t)y * w + (size_t)x;
                double dx = (double)(x - cx), dy = (double)(y - cy);
                double d = sqrt(dx * dx + dy * dy);
                if (d > 0.0) {
                    double c = dx / d, s = dy / d;
                    double shape = 1.0 + a2 * (c * c - s * s) + b2 * (2.0 * c * s) +
                                   a3 * (c * (4.0 * c * c - 3.0)) + b3 * (s * (3.0 - 4.0 * s * s));
                    if (d > rad * shape)
                        continue;
                }
                if (*cell == *cell) {
                    *cell = nan;
                    holes++;
                }
            }
    }
    if (nodata != NULL)
        *nodata = holes;
    return VT_OK;
}

/* ---- sampling parameters ---- */

struct sampling_desc {
    const char *name;
    unsigned nparams;
    struct vt_datagen_param_info param[VT_DATAGEN_MAX_SAMPLING_PARAMS];
};

static const struct sampling_desc SAMPLINGS[VT_DATAGEN_SAMPLING_COUNT] = {
    { "uniform", 0, { { NULL, NULL, 0, 0, 0, false } } },
    { "poisson",
      1,
      { { "min_dist", "minimum distance between points (0 = sqrt(0.45 area / count))", 0, 0, 1e300,
          false } } },
    { "clustered",
      3,
      { { "clusters", "number of cluster centres", 16, 1, 1e6, true },
        { "sigma", "standard deviation of a cluster, fraction of the shorter box side", 0.03, 1e-6,
          1, false },
        { "background", "fraction of points placed uniformly", 0.1, 0, 1, false } } },
    { "scanlines",
      3,
      { { "heading", "direction of the scan lines, degrees counter-clockwise from east", 30, -360,
          360, false },
        { "ratio", "line spacing / point spacing along a line", 4, 1, 100, false },
        { "jitter", "random displacement, fraction of the spacing", 0.1, 0, 0.5, false } } },
};

static const struct vt_datagen_param_info COMMON_PARAMS[3] = {
    { "duplicates", "fraction of points that copy the (x, y) of an earlier point", 0, 0, 0.9,
      false },
    { "collinear", "fraction of points replaced by exactly collinear runs", 0, 0, 1, false },
    { "run_length", "points per collinear run", 8, 3, 1e6, true },
};

const char *vt_datagen_sampling_name(enum vt_datagen_sampling kind)
{
    if ((unsigned)kind >= VT_DATAGEN_SAMPLING_COUNT)
        return NULL;
    return SAMPLINGS[kind].name;
}

int vt_datagen_sampling_from_name(const char *name, enum vt_datagen_sampling *kind)
{
    unsigned k;
    if (name == NULL || kind == NULL)
        return VT_E_INVALID;
    for (k = 0; k < VT_DATAGEN_SAMPLING_COUNT; k++)
        if (strcmp(name, SAMPLINGS[k].name) == 0) {
            *kind = (enum vt_datagen_sampling)k;
            return VT_OK;
        }
    if (strcmp(name, "poisson-disk") == 0) {
        *kind = VT_DATAGEN_SAMPLING_POISSON;
        return VT_OK;
    }
    if (strcmp(name, "lidar") == 0) {
        *kind = VT_DATAGEN_SAMPLING_SCANLINES;
        return VT_OK;
    }
    return VT_E_NOT_FOUND;
}

unsigned vt_datagen_sampling_param_count(enum vt_datagen_sampling kind)
{
    if ((unsigned)kind >= VT_DATAGEN_SAMPLING_COUNT)
        return 0;
    return SAMPLINGS[kind].nparams;
}

int vt_datagen_sampling_param_info(enum vt_datagen_sampling kind, unsigned index,
                                   struct vt_datagen_param_info *info)
{
    if ((unsigned)kind >= VT_DATAGEN_SAMPLING_COUNT || info == NULL)
        return VT_E_INVALID;
    if (index >= SAMPLINGS[kind].nparams)
        return VT_E_NOT_FOUND;
    *info = SAMPLINGS[kind].param[index];
    return VT_OK;
}

int vt_datagen_sampling_param_lookup(enum vt_datagen_sampling kind, const char *name,
                                     struct vt_datagen_param_info *info)
{
    unsigned k;
    if ((unsigned)kind >= VT_DATAGEN_SAMPLING_COUNT || name == NULL || info == NULL)
        return VT_E_INVALID;
    for (k = 0; k < SAMPLINGS[kind].nparams; k++)
        if (strcmp(name, SAMPLINGS[kind].param[k].name) == 0) {
            *info = SAMPLINGS[kind].param[k];
            return VT_OK;
        }
    for (k = 0; k < 3; k++)
        if (strcmp(name, COMMON_PARAMS[k].name) == 0) {
            *info = COMMON_PARAMS[k];
            return VT_OK;
        }
    return VT_E_NOT_FOUND;
}

int vt_datagen_points_default(enum vt_datagen_sampling kind,
                              struct vt_datagen_points_params *params)
{
    unsigned k;
    if ((unsigned)kind >= VT_DATAGEN_SAMPLING_COUNT || params == NULL)
        return VT_E_INVALID;
    memset(params, 0, sizeof *params);
    params->kind = kind;
    params->seed = 0;
    params->xmin = 0.0;
    params->ymin = 0.0;
    params->xmax = 1.0;
    params->ymax = 1.0;
    params->duplicate_fraction = COMMON_PARAMS[0].def;
    params->collinear_fraction = COMMON_PARAMS[1].def;
    params->run_length = (uint32_t)COMMON_PARAMS[2].def;
    for (k = 0; k < VT_DATAGEN_MAX_SAMPLING_PARAMS; k++)
        params->params[k] = k < SAMPLINGS[kind].nparams ? SAMPLINGS[kind].param[k].def : 0.0;
    return VT_OK;
}

int vt_datagen_points_set(struct vt_datagen_points_params *params, const char *name, double value)
{
    const struct sampling_desc *sd;
    unsigned k;
    if (params == NULL || name == NULL || (unsigned)params->kind >= VT_DATAGEN_SAMPLING_COUNT)
        return VT_E_INVALID;
    sd = &SAMPLINGS[params->kind];
    for (k = 0; k < sd->nparams; k++)
        if (strcmp(name, sd->param[k].name) == 0) {
            if (!vt__dg_value_ok(&sd->param[k], value))
                return VT_E_INVALID;
            params->params[k] = value;
            return VT_OK;
        }
    for (k = 0; k < 3; k++)
        if (strcmp(name, COMMON_PARAMS[k].name) == 0) {
            if (!vt__dg_value_ok(&COMMON_PARAMS[k], value))
                return VT_E_INVALID;
            if (k == 0)
                params->duplicate_fraction = value;
            else if (k == 1)
                params->collinear_fraction = value;
            else
                params->run_length = (uint32_t)value;
            return VT_OK;
        }
    return VT_E_NOT_FOUND;
}

static bool is_finite(double x)
{
    return x - x == 0.0;
}

int vt_datagen_points_check(const struct vt_datagen_points_params *p)
{
    const struct sampling_desc *sd;
    unsigned k;
    if (p == NULL || (unsigned)p->kind >= VT_DATAGEN_SAMPLING_COUNT)
        return VT_E_INVALID;
    if (!is_finite(p->xmin) || !is_finite(p->xmax) || !is_finite(p->ymin) || !is_finite(p->ymax))
        return VT_E_INVALID;
    if (!(p->xmin < p->xmax && p->ymin < p->ymax))
        return VT_E_INVALID;
    if (!is_finite(p->xmax - p->xmin) || !is_finite(p->ymax - p->ymin))
        return VT_E_INVALID;
    if (!vt__dg_value_ok(&COMMON_PARAMS[0], p->duplicate_fraction) ||
        !vt__dg_value_ok(&COMMON_PARAMS[1], p->collinear_fraction) ||
        !vt__dg_value_ok(&COMMON_PARAMS[2], (double)p->run_length))
        return VT_E_INVALID;
    sd = &SAMPLINGS[p->kind];
    for (k = 0; k < sd->nparams; k++)
        if (!vt__dg_value_ok(&sd->param[k], p->params[k]))
            return VT_E_INVALID;
    return VT_OK;
}

/* ---- samplings ---- */

#define NONE SIZE_MAX

struct box {
    double xmin, ymin, xmax, ymax, w, h;
};

static void uniform_point(struct vt__dg_rng *rng, const struct box *b, double *x, double *y)
{
    double px = b->xmin + b->w * vt__dg_rng_unit(rng);
    double py = b->ymin + b->h * vt__dg_rng_unit(rng);
    *x = px > b->xmax ? b->xmax : px;
    *y = py > b->ymax ? b->ymax : py;
}

static bool inside(const struct box *b, double x, double y)
{
    return x >= b->xmin && x <= b->xmax && y >= b->ymin && y <= b->ymax;
}

static void sample_uniform(struct vt__dg_rng *rng, const struct box *b, size_t count, double *xyz)
{
    size_t i;
    for (i = 0; i < count; i++)
        uniform_point(rng, b, &xyz[3 * i], &xyz[3 * i + 1]);
}

/*
 * Poisson-disk sampling by dart throwing (Cook, "Stochastic sampling in
 * computer graphics", ACM TOG 5(1), 1986) over a background grid of cells
 * (Bridson, "Fast Poisson disk sampling in arbitrary dimensions", SIGGRAPH
 * 2007 sketch).  Bridson's front-growing method would be faster but fills the
 * box from one seed outward, so a prefix of its output covers only part of
 * the box; darts at uniform positions stop after exactly `count` points and
 * stay uniform.  Cells have side >= r/sqrt(2), doubled until there are at
 * most 4 count + 64 of them, and keep linked lists, so any r works.
 */
static int sample_poisson(struct vt__dg_rng *rng, const struct box *b, double min_dist,
                          size_t count, double *xyz)
{
    double r = min_dist, r2, cell, gwd, ghd, limit = 4.0 * (double)count + 64.0, reach;
    size_t gw, gh, k, c, n = 0, *head = NULL, *next = NULL;
    uint64_t attempts, max_attempts = 100 * (uint64_t)count + 10000;
    int rc = VT_OK;

    if (r == 0.0)
        r = sqrt(0.45 / (double)count) * sqrt(b->w) * sqrt(b->h);
    r2 = r * r;
    cell = r / sqrt(2.0);
    for (;;) {
        gwd = floor(b->w / cell) + 1.0;
        ghd = floor(b->h / cell) + 1.0;
        if (gwd * ghd <= limit)
            break;
        cell *= 2.0;
    }
    gw = (size_t)gwd;
    gh = (size_t)ghd;
    reach = ceil(r / cell);
    k = (size_t)reach;
    head = malloc(gw * gh * sizeof *head);
    next = malloc(count * sizeof *next);
    if (head == NULL || next == NULL) {
        rc = VT_E_NOMEM;
        goto out_free;
    }
    for (c = 0; c < gw * gh; c++)
        head[c] = NONE;
    for (attempts = 0; attempts < max_attempts && n < count; attempts++) {
        double x, y;
        size_t cx, cy, gx, gy, gx0, gx1, gy0, gy1, p;
        bool ok = true;
        uniform_point(rng, b, &x, &y);
        cx = (size_t)((x - b->xmin) / cell);
        cy = (size_t)((y - b->ymin) / cell);
        if (cx >= gw)
            cx = gw - 1;
        if (cy >= gh)
            cy = gh - 1;
        gx0 = cx > k ? cx - k : 0;
        gy0 = cy > k ? cy - k : 0;
        gx1 = cx + k < gw ? cx + k : gw - 1;
        gy1 = cy + k < gh ? cy + k : gh - 1;
        for (gy = gy0; gy <= gy1 && ok; gy++)
            for (gx = gx0; gx <= gx1 && ok; gx++)
                for (p = head[gy * gw + gx]; p != NONE; p = next[p]) {
                    double dx = x - xyz[3 * p], dy = y - xyz[3 * p + 1];
                    if (dx * dx + dy * dy < r2) {
                        ok = false;
                        break;
                    }
                }
        if (!ok)
            continue;
        xyz[3 * n] = x;
        xyz[3 * n + 1] = y;
        next[n] = head[cy * gw + cx];
        head[cy * gw + cx] = n;
        n++;
    }
    if (n < count)
        rc = VT_E_INVALID; /* min_dist too large for count points */
out_free:
    free(next);
    free(head);
    return rc;
}

/* A pair of independent standard normal deviates: Marsaglia & Bray's polar
 * method (SIAM Review 6(3), 1964), which needs a log and a sqrt only. */
static void gaussian_pair(struct vt__dg_rng *rng, double *g1, double *g2)
{
    double a, c, s, f;
    do {
        a = 2.0 * vt__dg_rng_unit(rng) - 1.0;
        c = 2.0 * vt__dg_rng_unit(rng) - 1.0;
        s = a * a + c * c;
    } while (s >= 1.0 || s == 0.0);
    f = sqrt(-2.0 * vt__dg_log(s) / s);
    *g1 = a * f;
    *g2 = c * f;
}

/* Thomas cluster process (Thomas, Biometrika 36, 1949). */
static int sample_clustered(struct vt__dg_rng *rng, const struct box *b, const double *prm,
                            size_t count, double *xyz)
{
    size_t nc = (size_t)prm[0], i, k;
    double sigma = prm[1] * (b->w < b->h ? b->w : b->h), background = prm[2];
    double *centre = malloc(2 * nc * sizeof *centre);
    if (centre == NULL)
        return VT_E_NOMEM;
    for (k = 0; k < nc; k++)
        uniform_point(rng, b, &centre[2 * k], &centre[2 * k + 1]);
    for (i = 0; i < count; i++) {
        double *pt = &xyz[3 * i];
        int tries;
        if (vt__dg_rng_unit(rng) < background) {
            uniform_point(rng, b, &pt[0], &pt[1]);
            continue;
        }
        k = (size_t)vt__dg_rng_below(rng, nc);
        for (tries = 0; tries < 64; tries++) {
            double g1, g2;
            gaussian_pair(rng, &g1, &g2);
            pt[0] = centre[2 * k] + sigma * g1;
            pt[1] = centre[2 * k + 1] + sigma * g2;
            if (inside(b, pt[0], pt[1]))
                break;
        }
        if (tries == 64) /* a centre in a corner with a huge sigma */
            uniform_point(rng, b, &pt[0], &pt[1]);
    }
    free(centre);
    return VT_OK;
}

/*
 * Scan lines: lines at `heading` through the box, spaced b apart, points on
 * them spaced a = b / ratio apart, laid out with density 1.15 count / area;
 * each line has a random phase, alternate lines run in opposite directions
 * (a zig-zag scanner), and exactly `count` of the candidates inside the box
 * are kept by Knuth's selection sampling (TAOCP 2, 3.4.2, Algorithm S),
 * which preserves scan order.  If too few candidates fall inside (tiny
 * counts), the density grows by 1.25 and the layout is redone.
 */
static int sample_scanlines(struct vt__dg_rng *rng, const struct box *b, const double *prm,
                            size_t count, double *xyz)
{
    double sn, cs, ratio = prm[1], jitter = prm[2], density = 1.15;
    double mx = b->xmin + 0.5 * b->w, my = b->ymin + 0.5 * b->h;
    double ed, en;
    double *cand = NULL;
    size_t cap = 0;

    vt__dg_sincos_deg(prm[0], &sn, &cs);
    /* half extents of the box along and across the lines */
    ed = 0.5 * b->w * fabs(cs) + 0.5 * b->h * fabs(sn);
    en = 0.5 * b->w * fabs(sn) + 0.5 * b->h * fabs(cs);
    for (;;) {
        double a = sqrt(b->w / (density * (double)count * ratio)) * sqrt(b->h);
        double sp = ratio * a, phase = vt__dg_rng_unit(rng);
        double nlines_d = floor(2.0 * en / sp) + 2.0, nper_d = floor(2.0 * ed / a) + 2.0;
        size_t nlines, nper, line, m = 0, i, needed, left;
        if (nlines_d * nper_d > 64.0 * (double)count + 4096.0 ||
            nlines_d * nper_d > (double)(SIZE_MAX / (2 * sizeof(double)))) {
            free(cand);
            return VT_E_INVALID; /* cannot happen for a finite box */
        }
        nlines = (size_t)nlines_d;
        nper = (size_t)nper_d;
        if (nlines * nper > cap) {
            double *grown = realloc(cand, nlines * nper * 2 * sizeof *cand);
            if (grown == NULL) {
                free(cand);
                return VT_E_NOMEM;
            }
            cand = grown;
            cap = nlines * nper;
        }
        for (line = 0; line < nlines; line++) {
            double t = -en + ((double)line + phase) * sp;
            double lphase = vt__dg_rng_unit(rng);
            size_t first = m, j;
            for (j = 0; j < nper; j++) {
                double s = -ed + ((double)j + lphase) * a +
                           jitter * a * (2.0 * vt__dg_rng_unit(rng) - 1.0);
                double tt = t + jitter * sp * (2.0 * vt__dg_rng_unit(rng) - 1.0);
                double x = mx + (s * cs - tt * sn);
                double y = my + (s * sn + tt * cs);
                if (inside(b, x, y)) {
                    cand[2 * m] = x;
                    cand[2 * m + 1] = y;
                    m++;
                }
            }
            if (line & 1) { /* the scanner sweeps back */
                size_t lo = first, hi = m;
                while (hi > lo + 1) {
                    double tx, ty;
                    hi--;
                    tx = cand[2 * lo], ty = cand[2 * lo + 1];
                    cand[2 * lo] = cand[2 * hi], cand[2 * lo + 1] = cand[2 * hi + 1];
                    cand[2 * hi] = tx, cand[2 * hi + 1] = ty;
                    lo++;
                }
            }
        }
        if (m < count) {
            density *= 1.25;
            continue;
        }
        needed = count;
        for (i = 0, left = m; i < m && needed > 0; i++, left--)
            if (vt__dg_rng_below(rng, left) < needed) {
                size_t o = count - needed;
                xyz[3 * o] = cand[2 * i];
                xyz[3 * o + 1] = cand[2 * i + 1];
                needed--;
            }
        free(cand);
        return VT_OK;
    }
}

/*
 * Collinear runs: len points at spacing `step` (a power of two near
 * min(w, h) / (8 len), so a run spans about an eighth of the box) along a
 * horizontal, vertical, rising or falling 45-degree line, starting at a point
 * of the much finer lattice (step / 2^20) Z^2.  Every coordinate is then an
 * integer times a power of two, below 2^52 of them, so the coordinates are
 * exact and so are the differences and products of an orientation test; the
 * fine start lattice keeps separate runs from sharing points.
 */
static int make_collinear(const struct vt_datagen_points_params *p, const struct box *b,
                          size_t count, double *xyz)
{
    struct vt__dg_rng rng;
    size_t len = p->run_length, nblocks = count / len, ncol, nruns, blk, needed, left, k;
    double target = (b->w < b->h ? b->w : b->h) / (8.0 * (double)len), step = 1.0, fine;
    double lox, hix, loy, hiy;
    int64_t ratio = INT64_C(1) << 20, span;

    ncol = (size_t)floor(p->collinear_fraction * (double)count + 0.5);
    nruns = (ncol + len - 1) / len;
    if (nruns > nblocks)
        nruns = nblocks;
    if (nruns == 0)
        return VT_OK;
    while (step > target)
        step *= 0.5;
    while (step * 2.0 <= target)
        step *= 2.0;
    for (;;) {
        fine = step / (double)ratio;
        lox = ceil(b->xmin / fine);
        hix = floor(b->xmax / fine);
        loy = ceil(b->ymin / fine);
        hiy = floor(b->ymax / fine);
        if (fabs(lox) < 0x1p52 && fabs(hix) < 0x1p52 && fabs(loy) < 0x1p52 && fabs(hiy) < 0x1p52)
            break;
        if (ratio == 1)
            return VT_E_INVALID; /* the box is too narrow for its distance from 0 */
        ratio >>= 1;
    }
    span = ((int64_t)len - 1) * ratio; /* a run's extent in fine units */
    vt__dg_rng_init(&rng, p->seed, VT__DG_TAG_COLLINEAR);
    needed = nruns;
    for (blk = 0, left = nblocks; blk < nblocks && needed > 0; blk++, left--) {
        unsigned type; /* 0 horizontal, 1 vertical, 2 rising, 3 falling */
        int64_t mx, my, nx, ny, dir = 1;
        if (vt__dg_rng_below(&rng, left) >= needed)
            continue;
        needed--;
        type = (unsigned)vt__dg_rng_below(&rng, 4);
        nx = (int64_t)(hix - lox) + 1 - (type == 1 ? 0 : span);
        ny = (int64_t)(hiy - loy) + 1 - (type == 0 ? 0 : span);
        if (VT__DG_NEVER(nx < 1 || ny < 1))
            return VT_E_INVALID;
        mx = (int64_t)lox + (int64_t)vt__dg_rng_below(&rng, (uint64_t)nx);
        my = (int64_t)loy + (int64_t)vt__dg_rng_below(&rng, (uint64_t)ny);
        if (type == 3) { /* falling: start at the top */
            my += span;
            dir = -1;
        }
        for (k = 0; k < len; k++) {
            double *pt = &xyz[3 * (blk * len + k)];
            int64_t d = (int64_t)k * ratio;
            pt[0] = (double)(mx + (type == 1 ? 0 : d)) * fine;
            pt[1] = (double)(my + (type == 0 ? 0 : dir * d)) * fine;
        }
    }
    return VT_OK;
}

static void make_duplicates(const struct vt_datagen_points_params *p, size_t count, double *xyz)
{
    struct vt__dg_rng rng;
    size_t ndup = (size_t)floor(p->duplicate_fraction * (double)count + 0.5), i, left;
    if (ndup > count - 1)
        ndup = count - 1;
    vt__dg_rng_init(&rng, p->seed, VT__DG_TAG_DUPLICATES);
    for (i = 1, left = count - 1; i < count && ndup > 0; i++, left--)
        if (vt__dg_rng_below(&rng, left) < ndup) {
            size_t src = (size_t)vt__dg_rng_below(&rng, i);
            xyz[3 * i] = xyz[3 * src];
            xyz[3 * i + 1] = xyz[3 * src + 1];
            ndup--;
        }
}

int vt_datagen_points(const struct vt_datagen_field *field,
                      const struct vt_datagen_points_params *params, size_t count, double *xyz)
{
    struct vt__dg_rng rng;
    struct vt__dg_evaluator ev;
    struct box b;
    size_t i;
    int rc;

    if (params == NULL || (count > 0 && xyz == NULL) || count > SIZE_MAX / 24)
        return VT_E_INVALID;
    rc = vt_datagen_points_check(params);
    if (rc == VT_OK && field != NULL)
        rc = vt_datagen_field_check(field);
    if (rc != VT_OK || count == 0)
        return rc;
    b.xmin = params->xmin;
    b.ymin = params->ymin;
    b.xmax = params->xmax;
    b.ymax = params->ymax;
    b.w = b.xmax - b.xmin;
    b.h = b.ymax - b.ymin;
    vt__dg_rng_init(&rng, params->seed, VT__DG_TAG_POINTS + 16 * (uint64_t)params->kind);
    switch (params->kind) {
    case VT_DATAGEN_SAMPLING_UNIFORM: sample_uniform(&rng, &b, count, xyz); break;
    case VT_DATAGEN_SAMPLING_POISSON:
        rc = sample_poisson(&rng, &b, params->params[0], count, xyz);
        break;
    case VT_DATAGEN_SAMPLING_CLUSTERED:
        rc = sample_clustered(&rng, &b, params->params, count, xyz);
        break;
    case VT_DATAGEN_SAMPLING_SCANLINES:
        rc = sample_scanlines(&rng, &b, params->params, count, xyz);
        break;
    }
    if (rc == VT_OK && params->collinear_fraction > 0.0)
        rc = make_collinear(params, &b, count, xyz);
    if (rc != VT_OK)
        return rc;
    if (params->duplicate_fraction > 0.0)
        make_duplicates(params, count, xyz);
    if (field == NULL) {
        for (i = 0; i < count; i++)
            xyz[3 * i + 2] = 0.0;
        return VT_OK;
    }
    rc = vt__dg_evaluator_init(&ev, field, count);
    if (rc != VT_OK)
        return rc;
    for (i = 0; i < count; i++) {
        double u = (xyz[3 * i] - b.xmin) / b.w, v = (xyz[3 * i + 1] - b.ymin) / b.h;
        xyz[3 * i + 2] = vt__dg_evaluator_eval(&ev, u, v);
    }
    vt__dg_evaluator_fini(&ev);
    return VT_OK;
}
