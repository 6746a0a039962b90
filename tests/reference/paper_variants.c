/*
 * paper_variants.c - the paper's refinement loop by brute force, independent of
 * voroterra's code: plain double-precision polygon clipping, no triangulation.  Two
 * uses:
 *   - the ctest `paper_loop` (tests/cli/paper_loop_test.sh) runs the `noclip` variant
 *     and checks that voroterra's encoder inserts the same sites in the same order and
 *     reports the same errors per level;
 *   - docs/RESULTS.md, section 1 ("Which other details move E2?"), runs the details
 *     that the text of "Terrain Modeling using Voronoi Hierarchies" leaves open as
 *     switches, to see which of them move E2 towards the paper's Table 1.
 *
 *   paper_variants GRID.f32 W H TILES [clip|noclip] [l2|l2sum] [exact|paper]
 *                  [ties=older|ties=newer] [global=tiles] [--seq]
 *
 * GRID.f32 is W x H little-endian float32 heights without NaN, row 0 north; sample
 * (row r, col c) lies at (c, -r), as in ../shared/data.  Default: clip l2 exact.
 * clip:   Sibson's areas over Voronoi cells clipped to the domain D = the grid's
 *         rectangle (the paper's section 4.4: "the Voronoi diagram is clipped against
 *         the boundary of the compact domain D ... the convex hull of the points").
 * noclip: the ordinary Sibson interpolant, as voroterra computes it.  Cells are
 *         clipped to the rectangle grown by 1e6 grid steps instead (interior cells
 *         near the hull are long needles: a smaller box changes their values), and
 *         samples on the hull take the 1-D limit, linear between the nearest sites on
 *         their side.  With this, the program reproduces voroterra's first 996
 *         insertions on Crater Lake site for site.
 * l2 / l2sum: the tile with the largest mean / sum of squared errors.
 * exact / paper: every tile's residual is current at selection (voroterra), or only
 *         the new tile's and its Voronoi neighbours' are refreshed (step (iv)).
 * ties=older / ties=newer: a sample equidistant from two sites belongs to the older /
 *         the newer one, instead of voroterra's rule (the smaller column, then row).
 * global=tiles: the E2 column is the root of the unweighted mean of the tiles'
 *         residuals (one reading of the paper's norm (2), whose formula is lost in the
 *         seed's text) instead of the RMS over all samples (the definition).
 * --seq:  print each inserted site as "site X Y Z".
 *
 * Values are never stale, whatever the update rule: a sample is re-evaluated whenever
 * the new site is within the bound given at sibson(), so the printed errors are those
 * of the site set each variant chose.  Ties follow voroterra's rules: nearest site ties to the
 * smaller column, then the smaller row; the largest |error| ties to the smaller
 * sample index; the largest residual ties to the older site.  Output: the table rows
 * "tiles | Einf % | E2 %" at 100, 200, 300, 400, 500, 1000, 2000, 5000 tiles.
 *
 * O(sites) per evaluation: Crater Lake to 1000 tiles takes about a minute (clip)
 * to four (noclip); a 72 x 56 grid to 400 tiles, under a second.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    double x, y;
} pt;

#define MAXV 512 /* polygon vertices; a cell has far fewer */

static int W, H, nsites;
static pt *site;
static double *site_z;
static double bx0, bx1, by0, by1; /* the clipping box */
static int clipped;
static int ties; /* nearest-site ties: 0 voroterra's (lattice order), 1 older, 2 newer */

/* Keep the part of convex polygon in[] with a*x + b*y <= c.  lab[i] names the
 * constraint of edge (in[i], in[i+1]) (a site id, or -1 for the box); the new edge
 * gets `label`. */
static int clip_half(const pt *in, const int *lin, int n, pt *out, int *lout, double a, double b,
                     double c, int label)
{
    int m = 0, i;
    for (i = 0; i < n; i++) {
        pt p = in[i], q = in[(i + 1) % n];
        double fp = a * p.x + b * p.y - c, fq = a * q.x + b * q.y - c;
        if (fp <= 0) {
            out[m] = p;
            lout[m++] = (fp == 0 && fq > 0) ? label : lin[i];
        }
        if ((fp < 0 && fq > 0) || (fp > 0 && fq < 0)) {
            double t = fp / (fp - fq);
            out[m].x = p.x + t * (q.x - p.x);
            out[m].y = p.y + t * (q.y - p.y);
            lout[m++] = fp < 0 ? label : lin[i];
        }
    }
    return m;
}

static double poly_area(const pt *v, int n)
{
    double s = 0;
    int i;
    for (i = 0; i < n; i++)
        s += v[i].x * v[(i + 1) % n].y - v[(i + 1) % n].x * v[i].y;
    return 0.5 * s;
}

/* The cell of q among the sites (and the box), with its edges' labels. */
static int cell_of(pt q, pt *A, int *la)
{
    pt B[MAXV];
    int lb[MAXV], n = 4, j, k;
    double r2;
    A[0] = (pt){ bx0, by0 }, A[1] = (pt){ bx1, by0 }, A[2] = (pt){ bx1, by1 },
    A[3] = (pt){ bx0, by1 };
    la[0] = la[1] = la[2] = la[3] = -1;
    r2 = (bx1 - bx0) * (bx1 - bx0) + (by1 - by0) * (by1 - by0);
    for (j = 0; j < nsites; j++) {
        double a = site[j].x - q.x, b = site[j].y - q.y, c;
        int cuts = 0;
        if (a * a + b * b > 4 * r2) /* its bisector is beyond every vertex */
            continue;
        c = 0.5 * ((site[j].x * site[j].x + site[j].y * site[j].y) - (q.x * q.x + q.y * q.y));
        for (k = 0; k < n && !cuts; k++)
            cuts = a * A[k].x + b * A[k].y > c;
        if (!cuts)
            continue;
        n = clip_half(A, la, n, B, lb, a, b, c, j);
        memcpy(A, B, sizeof(pt) * n);
        memcpy(la, lb, sizeof(int) * n);
        for (r2 = 0, k = 0; k < n; k++) {
            double d = (A[k].x - q.x) * (A[k].x - q.x) + (A[k].y - q.y) * (A[k].y - q.y);
            r2 = d > r2 ? d : r2;
        }
    }
    return n;
}

/* 1-D limit on a side of the rectangle: linear between the nearest sites on it. */
static double hull_value(pt q)
{
    int j, lo = -1, hi = -1, vertical = (q.x == 0 || q.x == W - 1);
    double t = vertical ? q.y : q.x, tl = -INFINITY, th = INFINITY;
    for (j = 0; j < nsites; j++) {
        double u;
        if (vertical ? site[j].x != q.x : site[j].y != q.y)
            continue;
        u = vertical ? site[j].y : site[j].x;
        if (u <= t && u > tl)
            tl = u, lo = j;
        if (u >= t && u < th)
            th = u, hi = j;
    }
    if (lo == hi)
        return site_z[lo];
    return site_z[lo] + (site_z[hi] - site_z[lo]) * (t - tl) / (th - tl);
}

/* Sibson's value at q (not a site); *reach = a distance beyond which a new site
 * cannot change it: a point x of q's cell is stolen by a new site s only if
 * |x - s| < |x - nearest old site| <= |x - q| + |q - nearest|, so |s - q| < 2R + d. */
static double sibson(pt q, double *reach)
{
    pt A[MAXV];
    int la[MAXV], nb[MAXV], n, nn = 0, k, t, u;
    double r = 0, dmin = INFINITY, val = 0, wsum = 0;
    n = cell_of(q, A, la);
    for (k = 0; k < n; k++) {
        double d = hypot(A[k].x - q.x, A[k].y - q.y);
        r = d > r ? d : r;
        if (la[k] >= 0) {
            for (t = 0; t < nn && nb[t] != la[k]; t++)
                ;
            if (t == nn)
                nb[nn++] = la[k];
        }
    }
    for (t = 0; t < nn; t++) {
        double d = hypot(site[nb[t]].x - q.x, site[nb[t]].y - q.y);
        dmin = d < dmin ? d : dmin;
    }
    *reach = 2 * r + dmin;
    if (!clipped && (q.x == 0 || q.y == 0 || q.x == W - 1 || q.y == -(H - 1)))
        return hull_value(q);
    /* the area q's cell takes from neighbour i: the part nearer to i than to the
     * other neighbours (a point of q's cell has its nearest old site among them) */
    for (t = 0; t < nn; t++) {
        pt C[MAXV], D[MAXV];
        int lc[MAXV], ld[MAXV], m = n, i = nb[t];
        memcpy(C, A, sizeof(pt) * n);
        memcpy(lc, la, sizeof(int) * n);
        for (u = 0; u < nn && m > 0; u++) {
            int j = nb[u];
            double a = site[j].x - site[i].x, b = site[j].y - site[i].y;
            double c = 0.5 * ((site[j].x * site[j].x + site[j].y * site[j].y) -
                              (site[i].x * site[i].x + site[i].y * site[i].y));
            if (j == i)
                continue;
            m = clip_half(C, lc, m, D, ld, a, b, c, j);
            memcpy(C, D, sizeof(pt) * m);
            memcpy(lc, ld, sizeof(int) * m);
        }
        if (m >= 3) {
            double ai = poly_area(C, m);
            val += ai * site_z[i];
            wsum += ai;
        }
    }
    return val / wsum;
}

/* is site a the owner of q rather than site b? */
static int nearer(pt q, int a, int b)
{
    double da = (site[a].x - q.x) * (site[a].x - q.x) + (site[a].y - q.y) * (site[a].y - q.y);
    double db = (site[b].x - q.x) * (site[b].x - q.x) + (site[b].y - q.y) * (site[b].y - q.y);
    if (da != db)
        return da < db;
    if (ties != 0) /* ties to the older (1) or the newer (2) site: ids are insertion order */
        return ties == 1 ? a < b : a > b;
    if (site[a].x != site[b].x)
        return site[a].x < site[b].x;
    return site[a].y > site[b].y; /* y = -row: the smaller row */
}

static pt pos(int i)
{
    return (pt){ i % W, -(i / W) };
}

int main(int argc, char **argv)
{
    static const int levels[] = { 100, 200, 300, 400, 500, 1000, 2000, 5000 };
    int ntiles, sum_rule = 0, paper = 0, seq = 0, tile_mean = 0, N, i, j, li = 0, a;
    float *g;
    double *val, *reach, *ssum, *key, mn = INFINITY, mx = -INFINITY, amp;
    int *own, *cnt;
    char *is_site, *adjacent;
    FILE *f;
    if (argc < 5) {
        fprintf(stderr,
                "usage: %s GRID.f32 W H TILES [clip|noclip] [l2|l2sum] "
                "[exact|paper] [ties=older|ties=newer] [global=tiles] [--seq]\n",
                argv[0]);
        return 2;
    }
    W = atoi(argv[2]), H = atoi(argv[3]), ntiles = atoi(argv[4]), clipped = 1;
    for (a = 5; a < argc; a++) {
        const char *o = argv[a];
        if (!strcmp(o, "clip") || !strcmp(o, "noclip"))
            clipped = !strcmp(o, "clip");
        else if (!strcmp(o, "l2") || !strcmp(o, "l2sum"))
            sum_rule = !strcmp(o, "l2sum");
        else if (!strcmp(o, "exact") || !strcmp(o, "paper"))
            paper = !strcmp(o, "paper");
        else if (!strcmp(o, "ties=older") || !strcmp(o, "ties=newer"))
            ties = !strcmp(o, "ties=older") ? 1 : 2;
        else if (!strcmp(o, "global=tiles"))
            tile_mean = 1;
        else if (!strcmp(o, "--seq"))
            seq = 1;
        else { /* a mistyped switch would silently measure the default variant */
            fprintf(stderr, "paper_variants: unknown switch '%s'\n", o);
            return 2;
        }
    }
    if (W < 2 || H < 2 || ntiles < 4 || (double)W * H > 1e8) {
        fprintf(stderr, "paper_variants: need W, H >= 2 and TILES >= 4\n");
        return 2;
    }
    N = W * H;
    g = malloc(sizeof(float) * N);
    site = malloc(sizeof(pt) * (ntiles + 4));
    site_z = malloc(sizeof(double) * (ntiles + 4));
    ssum = malloc(sizeof(double) * (ntiles + 4));
    key = malloc(sizeof(double) * (ntiles + 4));
    cnt = malloc(sizeof(int) * (ntiles + 4));
    adjacent = calloc(ntiles + 4, 1);
    val = malloc(sizeof(double) * N), reach = malloc(sizeof(double) * N);
    own = calloc(N, sizeof(int)), is_site = calloc(N, 1);
    if (!g || !site || !site_z || !ssum || !key || !cnt || !adjacent || !val || !reach || !own ||
        !is_site) {
        fprintf(stderr, "paper_variants: out of memory\n");
        return 1;
    }
    if (!(f = fopen(argv[1], "rb")) || fread(g, 4, N, f) != (size_t)N) {
        fprintf(stderr, "%s: cannot read %d floats\n", argv[1], N);
        return 1;
    }
    fclose(f);
    for (i = 0; i < N; i++)
        if (isnan(g[i])) {
            fprintf(stderr, "%s: sample %d is NaN (no-data is not supported here)\n", argv[1], i);
            return 1;
        }
    bx0 = 0, bx1 = W - 1, by0 = -(H - 1), by1 = 0;
    if (!clipped)
        bx0 -= 1e6, bx1 += 1e6, by0 -= 1e6, by1 += 1e6;
    for (i = 0; i < N; i++) {
        mn = g[i] < mn ? g[i] : mn;
        mx = g[i] > mx ? g[i] : mx;
    }
    amp = mx - mn;
    { /* L0: the rectangle's corners */
        int corner[4] = { 0, W - 1, N - 1, N - W };
        for (j = 0; j < 4; j++) {
            site[j] = pos(corner[j]), site_z[j] = g[corner[j]], is_site[corner[j]] = 1;
        }
        nsites = 4;
    }
    for (i = 0; i < N; i++) {
        for (j = 1; j < nsites; j++)
            if (nearer(pos(i), j, own[i]))
                own[i] = j;
        val[i] = is_site[i] ? g[i] : sibson(pos(i), &reach[i]);
    }
    for (;;) {
        double se = 0, emax = 0, best_r = -1, best_e = -1;
        int best = -1, bs = -1;
        pt s;
        memset(ssum, 0, sizeof(double) * nsites);
        memset(cnt, 0, sizeof(int) * nsites);
        for (i = 0; i < N; i++) {
            double e = val[i] - g[i];
            ssum[own[i]] += e * e, cnt[own[i]]++, se += e * e;
            emax = fabs(e) > emax ? fabs(e) : emax;
        }
        if (li < 8 && nsites == levels[li]) {
            double e2 = se / N;
            if (tile_mean) { /* every tile holds its site, so cnt[j] >= 1 */
                e2 = 0;
                for (j = 0; j < nsites; j++)
                    e2 += ssum[j] / cnt[j];
                e2 /= nsites;
            }
            printf("%d | %.4f | %.4f\n", nsites, 100 * emax / amp, 100 * sqrt(e2) / amp);
            fflush(stdout);
            li++;
        }
        if (nsites >= ntiles)
            break;
        for (j = 0; j < nsites; j++)
            if (!paper || nsites == 4 || adjacent[j] || j == nsites - 1)
                key[j] = sum_rule ? ssum[j] : ssum[j] / cnt[j];
        for (j = 0; j < nsites; j++)
            if (key[j] > best_r)
                best_r = key[j], best = j;
        for (i = 0; i < N; i++)
            if (own[i] == best && !is_site[i] && fabs(val[i] - g[i]) > best_e)
                best_e = fabs(val[i] - g[i]), bs = i;
        if (bs < 0)
            break;
        s = pos(bs);
        if (seq)
            printf("site %g %g %g\n", s.x, s.y, (double)g[bs]);
        if (paper) { /* the new site's Voronoi neighbours, before it joins */
            pt A[MAXV];
            int la[MAXV], n = cell_of(s, A, la), k;
            memset(adjacent, 0, ntiles + 4);
            for (k = 0; k < n; k++)
                if (la[k] >= 0)
                    adjacent[la[k]] = 1;
        }
        site[nsites] = s, site_z[nsites] = g[bs], nsites++;
        is_site[bs] = 1, val[bs] = g[bs];
        for (i = 0; i < N; i++) {
            pt q = pos(i);
            if (nearer(q, nsites - 1, own[i]))
                own[i] = nsites - 1;
            if (!is_site[i] && hypot(q.x - s.x, q.y - s.y) < reach[i] + 1e-9)
                val[i] = sibson(q, &reach[i]);
        }
    }
    free(g), free(site), free(site_z), free(ssum), free(key), free(cnt), free(adjacent);
    free(val), free(reach), free(own), free(is_site);
    return 0;
}
