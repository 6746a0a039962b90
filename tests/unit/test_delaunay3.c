/*
 * test_delaunay3.c - the 3-D core: predicates against an independent exact reference,
 * the seed's example (cube + centre), random, clustered, lattice and cospherical
 * inputs checked for the empty-sphere property (brute force), Euler's characteristic of
 * the complex, tetrahedron volumes summing to the hull volume (known independently),
 * canonical output under any insertion order, nearest-site queries against brute
 * force, duplicates, degenerate starts and argument errors.
 */
#include "delaunay3/predicates3.h"
#include "delaunay3/spatial_sort3.h"
#include "voroterra/delaunay3.h"
#include "test_util.h"

/* ---- independent exact reference: Leibniz determinants of the raw coordinates ---- */

/* det of the n x n matrix m (n <= 5) by cofactor expansion along the first row, in
 * 128 bits: the plain textbook definition, sharing nothing with the library's
 * formulas.  For lattice coordinates below 2^22 (the quarter-lattice queries scaled by
 * 4) every product of the 5 x 5 lifted matrix is < 2^112 and every partial sum of the
 * expansion < 2^119. */
static __int128 laplace(const int64_t m[5][5], int n, unsigned cols)
{
    __int128 sum = 0;
    int c, sign = 1, row = 5 - n;
    if (n == 1) {
        for (c = 0; c < 5; c++)
            if (cols & (1u << c))
                return m[row][c];
        return 0;
    }
    for (c = 0; c < 5; c++) {
        if (!(cols & (1u << c)))
            continue;
        if (m[row][c])
            sum += sign * (__int128)m[row][c] * laplace(m, n - 1, cols & ~(1u << c));
        sign = -sign;
    }
    return sum;
}

/* det of the leading n x n block of m (its rows shifted down to 5 - n .. 4). */
static __int128 leibniz(const int64_t m[5][5], int n)
{
    int64_t w[5][5];
    int r, c;
    memset(w, 0, sizeof w);
    for (r = 0; r < n; r++)
        for (c = 0; c < n; c++)
            w[5 - n + r][c] = m[r][c];
    return laplace((const int64_t(*)[5])w, n, (1u << n) - 1);
}

static int sgn128(__int128 v)
{
    return (v > 0) - (v < 0);
}

/* orient3d = det[b-a; c-a; d-a] = -det[[x y z 1]] (the column cycle is odd) */
static int ref_orient3(const int64_t p[4][3])
{
    int64_t m[5][5];
    int r, k;
    for (r = 0; r < 4; r++) {
        for (k = 0; k < 3; k++)
            m[r][k] = p[r][k];
        m[r][3] = 1;
    }
    return -sgn128(leibniz(m, 4));
}

/* insphere = -det[[1 p |p|^2]] = -det[[x y z |p|^2 1]] (the column cycle is even) */
static int ref_insphere3(const int64_t p[5][3])
{
    int64_t m[5][5];
    int r, k;
    for (r = 0; r < 5; r++) {
        for (k = 0; k < 3; k++)
            m[r][k] = p[r][k];
        m[r][3] = p[r][0] * p[r][0] + p[r][1] * p[r][1] + p[r][2] * p[r][2];
        m[r][4] = 1;
    }
    return -sgn128(leibniz(m, 5));
}

static struct vt3__pt P3(const int64_t *c) {
    struct vt3__pt p = { (int32_t)c[0], (int32_t)c[1], (int32_t)c[2] };
    return p;
}

static void
rand_pt(uint64_t *s, int32_t ext, int64_t *c)
{
    c[0] = t_randint(s, ext), c[1] = t_randint(s, ext), c[2] = t_randint(s, ext);
}

static void test_predicates(void)
{
    uint64_t s = 11;
    int trial, mism = 0, zeros = 0;
    /* random full-range and tiny-lattice (degenerate) points */
    for (trial = 0; trial < 40000; trial++) {
        int32_t ext = trial % 3 == 0 ? VT3__COORD_MAX + 1 : trial % 3 == 1 ? 4 : 64;
        int64_t p[5][3];
        int k, o, refo, ins, refi;
        for (k = 0; k < 5; k++)
            rand_pt(&s, ext, p[k]);
        o = vt3__orient3d(P3(p[0]), P3(p[1]), P3(p[2]), P3(p[3]));
        refo = ref_orient3((const int64_t(*)[3])p);
        mism += o != refo;
        ins = vt3__insphere(P3(p[0]), P3(p[1]), P3(p[2]), P3(p[3]), P3(p[4]));
        refi = ref_insphere3((const int64_t(*)[3])p);
        mism += ins != refi;
        mism += vt3__insphere_exact(P3(p[0]), P3(p[1]), P3(p[2]), P3(p[3]), P3(p[4])) != refi;
        zeros += refi == 0;
        if (refo > 0) {
            /* perturbed: never 0, equal to the exact sign when that is not 0, and
             * invariant under the even permutations of the tetrahedron */
            int a = vt3__insphere_sos(P3(p[0]), P3(p[1]), P3(p[2]), P3(p[3]), P3(p[4]));
            int b = vt3__insphere_sos(P3(p[1]), P3(p[2]), P3(p[0]), P3(p[3]), P3(p[4]));
            int c = vt3__insphere_sos(P3(p[1]), P3(p[0]), P3(p[3]), P3(p[2]), P3(p[4]));
            int dup = 0;
            for (k = 0; k < 4; k++)
                dup |= p[k][0] == p[4][0] && p[k][1] == p[4][1] && p[k][2] == p[4][2];
            if (!dup) {
                CHECK(a != 0 && (refi == 0 || a == refi), "sos %d exact %d", a, refi);
                CHECK(a == b && a == c, "sos not permutation invariant: %d %d %d", a, b, c);
            }
        }
    }
    CHECK(mism == 0, "%d predicate mismatches", mism);
    CHECK(zeros > 100, "too few cospherical cases (%d)", zeros);

    /* near-degenerate at full range: lattice points on the sphere of radius N = 2^18 + 1
     * around C, from quaternions (a, b, c, d) of norm N (Euler's four-square identity:
     * (a^2+b^2-c^2-d^2, 2(ad+bc), 2(bd-ac)) has norm N^2), then the fifth point moved by
     * one step: the filter must defer to the exact evaluation, never misjudge */
    {
        const int64_t C = 1 << 19, N = (1 << 18) + 1;
        int64_t sp[64][3];
        int n = 0, tries;
        for (tries = 0; tries < 2000000 && n < 64; tries++) {
            int64_t a = t_randint(&s, 512), b = t_randint(&s, 512), c = t_randint(&s, 512);
            int64_t rem = N - a * a - b * b - c * c, d;
            if (rem < 0)
                continue;
            d = (int64_t)sqrt((double)rem);
            while (d * d > rem)
                d--;
            while ((d + 1) * (d + 1) <= rem)
                d++;
            if (d * d != rem)
                continue;
            sp[n][0] = C + a * a + b * b - c * c - d * d;
            sp[n][1] = C + 2 * (a * d + b * c);
            sp[n][2] = C + 2 * (b * d - a * c);
            n++;
        }
        CHECK(n >= 8, "only %d points on the test sphere", n);
        for (trial = 0; trial < 4000 && n >= 8; trial++) {
            int64_t p[5][3];
            int k, d;
            for (k = 0; k < 5; k++) {
                int j = t_randint(&s, n);
                p[k][0] = sp[j][0], p[k][1] = sp[j][1], p[k][2] = sp[j][2];
            }
            d = t_randint(&s, 3);
            p[4][d] += t_randint(&s, 3) - 1;
            CHECK(vt3__insphere(P3(p[0]), P3(p[1]), P3(p[2]), P3(p[3]), P3(p[4])) ==
                      ref_insphere3((const int64_t(*)[3])p),
                  "near-cospherical insphere wrong");
        }
    }

    /* double queries on the quarter lattice against integer references scaled by 4 */
    for (trial = 0; trial < 12000; trial++) {
        int32_t ext = trial % 2 ? 8 : 1 << 20;
        int64_t p[5][3], p4[5][3], qi[3];
        struct vt3__q q;
        struct vt3__pt a[4];
        int k, j;
        for (k = 0; k < 4; k++)
            rand_pt(&s, ext, p[k]);
        for (j = 0; j < 3; j++)
            qi[j] = t_randint(&s, 4 * (ext < 64 ? ext : 1 << 19));
        if (trial % 5 == 0) /* exactly at a vertex, or an edge midpoint */
            for (j = 0; j < 3; j++)
                qi[j] = trial % 10 == 0 ? 4 * p[0][j] : 2 * (p[0][j] + p[1][j]);
        q.x = qi[0] / 4.0, q.y = qi[1] / 4.0, q.z = qi[2] / 4.0;
        for (k = 0; k < 4; k++) {
            a[k] = P3(p[k]);
            for (j = 0; j < 3; j++)
                p4[k][j] = 4 * p[k][j];
        }
        for (j = 0; j < 3; j++)
            p4[4][j] = qi[j];
        {
            int64_t t[4][3];
            memcpy(t, p4, sizeof t);
            memcpy(t[3], p4[4], sizeof t[3]);
            CHECK(vt3__orient3d_q(a[0], a[1], a[2], q) == ref_orient3((const int64_t(*)[3])t),
                  "orient3d_q wrong");
        }
        CHECK(vt3__insphere_q(a[0], a[1], a[2], a[3], q) == ref_insphere3((const int64_t(*)[3])p4),
              "insphere_q wrong");
        {
            int64_t da = 0, db = 0;
            for (j = 0; j < 3; j++) {
                da += (qi[j] - p4[0][j]) * (qi[j] - p4[0][j]);
                db += (qi[j] - p4[1][j]) * (qi[j] - p4[1][j]);
            }
            CHECK(vt3__closer_q(a[0], a[1], q) == (da > db) - (da < db), "closer_q wrong");
        }
    }
    /* queries a hair off a plane: 2^-30 .. 2^-44 above z = 0 (sign known) */
    {
        struct vt3__pt a = { 0, 0, 0 }, b = { 1000, 0, 0 }, c = { 0, 1000, 0 };
        int e;
        for (e = 30; e <= 44; e++) {
            struct vt3__q q = { 123.5, 77.25, ldexp(1.0, -e) };
            CHECK(vt3__orient3d_q(a, b, c, q) == 1, "2^-%d above the plane", e);
            q.z = -q.z;
            CHECK(vt3__orient3d_q(a, b, c, q) == -1, "2^-%d below the plane", e);
        }
    }
    CHECK(FLT_EVAL_METHOD == 0, "FLT_EVAL_METHOD %d", (int)FLT_EVAL_METHOD);
}

/* ---- the Hilbert order ---------------------------------------------------------------- */

static void test_hilbert(void)
{
    enum { B = 3, N = 1 << B };
    static uint32_t at[N * N * N][3];
    static uint8_t seen[N * N * N];
    uint32_t x, y, z, k;
    int ok = 1;
    memset(seen, 0, sizeof seen);
    for (x = 0; x < N; x++)
        for (y = 0; y < N; y++)
            for (z = 0; z < N; z++) {
                uint32_t h = vt3__hilbert_key(x, y, z, B);
                if (h >= N * N * N || seen[h]++)
                    ok = 0;
                else
                    at[h][0] = x, at[h][1] = y, at[h][2] = z;
            }
    CHECK(ok, "hilbert key is not a bijection on the 8^3 cube");
    for (k = 1; ok && k < N * N * N; k++) {
        uint32_t d = 0, j;
        for (j = 0; j < 3; j++)
            d += at[k][j] > at[k - 1][j] ? at[k][j] - at[k - 1][j] : at[k - 1][j] - at[k][j];
        CHECK(d == 1, "cells %u and %u of the curve are not adjacent", k - 1, k);
    }
}

/* ---- mesh properties ------------------------------------------------------------------ */

struct mesh {
    size_t n, nt, nh;
    int32_t *pts;  /* [3n] */
    uint32_t *tet; /* [4nt] */
    uint32_t *tri; /* [3nh] */
};

static void mesh_get(vt_delaunay3 *dt, struct mesh *m)
{
    size_t i;
    m->n = vt_delaunay3_site_count(dt);
    m->pts = malloc(3 * m->n * sizeof *m->pts + 1);
    for (i = 0; i < m->n; i++)
        vt_delaunay3_site(dt, (uint32_t)i, m->pts + 3 * i);
    vt_delaunay3_tets(dt, NULL, 0, &m->nt);
    m->tet = malloc(4 * m->nt * sizeof *m->tet + 1);
    vt_delaunay3_tets(dt, m->tet, m->nt, &m->nt);
    vt_delaunay3_hull(dt, NULL, 0, &m->nh);
    m->tri = malloc(3 * m->nh * sizeof *m->tri + 1);
    vt_delaunay3_hull(dt, m->tri, m->nh, &m->nh);
}

static void mesh_free(struct mesh *m)
{
    free(m->pts), free(m->tet), free(m->tri);
}

static void site_c(const struct mesh *m, uint32_t v, int64_t *c)
{
    c[0] = m->pts[3 * v], c[1] = m->pts[3 * v + 1], c[2] = m->pts[3 * v + 2];
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

static size_t distinct(uint64_t *k, size_t n)
{
    size_t i, d = 0;
    qsort(k, n, sizeof *k, cmp_u64);
    for (i = 0; i < n; i++)
        d += i == 0 || k[i] != k[i - 1];
    return d;
}

static void sort3(uint32_t *a)
{
    uint32_t t;
    if (a[0] > a[1])
        t = a[0], a[0] = a[1], a[1] = t;
    if (a[1] > a[2])
        t = a[1], a[1] = a[2], a[2] = t;
    if (a[0] > a[1])
        t = a[0], a[0] = a[1], a[1] = t;
}

/*
 * Independent checks of a tetrahedralisation: positive orientation with the reference
 * determinant, Euler's characteristic of the finite complex (a 3-ball: V - E + F - T =
 * 1), faces shared by at most two tetrahedra and hull faces exactly those of one, the
 * tetrahedra's volumes summing to `vol6` (six times the hull volume, when known), and
 * the empty-sphere property: brute force against every site when the product is small,
 * else against `samples` random sites per tetrahedron sample.
 */
static void mesh_props(const char *name, vt_delaunay3 *dt, __int128 vol6, int known_vol)
{
    struct mesh m;
    uint64_t *ek, *fk, s = 5;
    size_t i, ne = 0, nf = 0, E, F, once = 0, twice = 0, bad = 0, inside = 0;
    __int128 sum6 = 0;
    int r = vt_delaunay3_check(dt);
    CHECK(r == VT_OK, "%s: check: %s", name, vt_delaunay3_errmsg(dt));
    mesh_get(dt, &m);
    ek = malloc(6 * m.nt * sizeof *ek + 8);
    fk = malloc(4 * m.nt * sizeof *fk + 8);
    for (i = 0; i < m.nt; i++) {
        const uint32_t *t = m.tet + 4 * i;
        int64_t p[4][3];
        int a, b;
        for (a = 0; a < 4; a++)
            site_c(&m, t[a], p[a]);
        bad += ref_orient3((const int64_t(*)[3])p) <= 0;
        {
            int64_t m3[5][5];
            for (a = 0; a < 4; a++) {
                for (b = 0; b < 3; b++)
                    m3[a][b] = p[a][b];
                m3[a][3] = 1;
            }
            sum6 -= leibniz(m3, 4);
        }
        for (a = 0; a < 4; a++)
            for (b = a + 1; b < 4; b++) {
                uint32_t x = t[a] < t[b] ? t[a] : t[b], y = t[a] < t[b] ? t[b] : t[a];
                ek[ne++] = (uint64_t)x << 32 | y;
            }
        for (a = 0; a < 4; a++) {
            uint32_t f[3];
            int j, q = 0;
            for (j = 0; j < 4; j++)
                if (j != a)
                    f[q++] = t[j];
            sort3(f);
            fk[nf++] = (uint64_t)f[0] << 42 | (uint64_t)f[1] << 21 | f[2];
        }
    }
    CHECK(bad == 0, "%s: %zu tetrahedra not positively oriented", name, bad);
    E = distinct(ek, ne);
    qsort(fk, nf, sizeof *fk, cmp_u64);
    for (i = 0; i < nf;) {
        size_t j = i;
        while (j < nf && fk[j] == fk[i])
            j++;
        once += j - i == 1, twice += j - i == 2;
        i = j;
    }
    F = once + twice;
    CHECK(once + 2 * twice == nf, "%s: a face shared by more than two tetrahedra", name);
    CHECK(once == m.nh, "%s: %zu faces of one tetrahedron, %zu hull triangles", name, once, m.nh);
    CHECK((int64_t)m.n - (int64_t)E + (int64_t)F - (int64_t)m.nt == 1,
          "%s: Euler characteristic V=%zu E=%zu F=%zu T=%zu", name, m.n, E, F, m.nt);
    if (known_vol)
        CHECK(sum6 == vol6, "%s: tetrahedra volumes %.17g, hull %.17g", name, (double)sum6 / 6,
              (double)vol6 / 6);
    {
        /* Empty spheres, with the independent reference: every tetrahedron against every
         * site for small meshes; else 1000 random tetrahedra, each against the sites
         * whose ids are within 10 of its vertices' (batch ids follow the Hilbert curve:
         * those are its spatial neighbours, the likeliest violators) and 20 random ones. */
        int full = (double)m.nt * (double)m.n <= 1e6;
        size_t nt_test = full ? m.nt : 1000, per = full ? m.n : 100;
        for (i = 0; i < nt_test; i++) {
            size_t ti = full ? i : (size_t)(t_rand(&s) % m.nt), k;
            const uint32_t *t = m.tet + 4 * ti;
            for (k = 0; k < per; k++) {
                size_t v;
                int64_t p[5][3];
                int a;
                if (full)
                    v = k;
                else if (k < 80)
                    v = (size_t)((int64_t)t[k / 20] + (int64_t)(k % 20) - 10 + (int64_t)m.n) % m.n;
                else
                    v = (size_t)(t_rand(&s) % m.n);
                for (a = 0; a < 4; a++)
                    site_c(&m, t[a], p[a]);
                site_c(&m, (uint32_t)v, p[4]);
                inside += ref_insphere3((const int64_t(*)[3])p) > 0;
            }
        }
        CHECK(inside == 0, "%s: %zu sites strictly inside circumspheres", name, inside);
    }
    free(ek), free(fk);
    mesh_free(&m);
}

static vt_delaunay3 *build(const int32_t *xyz, size_t n, size_t *ndup)
{
    vt_delaunay3 *dt = NULL;
    int r = vt_delaunay3_create(n, NULL, &dt);
    CHECK(r == VT_OK, "create %d", r);
    r = vt_delaunay3_insert_batch(dt, n, xyz, NULL, ndup);
    CHECK(r == VT_OK, "batch %d: %s", r, vt_delaunay3_errmsg(dt));
    return dt;
}

/* The tetrahedra as sorted position keys (canonical: independent of ids). */
static uint64_t *canon(vt_delaunay3 *dt, size_t *nt)
{
    struct mesh m;
    uint64_t *k;
    size_t i;
    mesh_get(dt, &m);
    k = malloc(2 * m.nt * sizeof *k + 8);
    for (i = 0; i < m.nt; i++) {
        uint64_t v[4], t;
        int a, b;
        for (a = 0; a < 4; a++) {
            const int32_t *p = m.pts + 3 * m.tet[4 * i + a];
            v[a] = (uint64_t)p[0] << 40 | (uint64_t)p[1] << 20 | (uint64_t)p[2];
        }
        for (a = 0; a < 4; a++)
            for (b = a + 1; b < 4; b++)
                if (v[b] < v[a])
                    t = v[a], v[a] = v[b], v[b] = t;
        /* 4 x 60 bits folded into two words: a hash good enough to compare sets */
        k[2 * i] = v[0] * 0x9E3779B97F4A7C15ull ^ v[1];
        k[2 * i + 1] = v[2] * 0xC2B2AE3D27D4EB4Full ^ v[3];
    }
    /* sort pairs by the first word, then the second */
    for (i = 0; i < m.nt; i++) {
        uint64_t a = k[2 * i], b = k[2 * i + 1];
        k[i] = a ^ (b * 0x165667B19E3779F9ull);
    }
    qsort(k, m.nt, sizeof *k, cmp_u64);
    *nt = m.nt;
    mesh_free(&m);
    return k;
}

static void same_mesh(const char *name, vt_delaunay3 *a, vt_delaunay3 *b)
{
    size_t na, nb;
    uint64_t *ka = canon(a, &na), *kb = canon(b, &nb);
    CHECK(na == nb && !memcmp(ka, kb, na * sizeof *ka), "%s: different tetrahedralisations", name);
    free(ka), free(kb);
}

static void test_cube(void)
{
    /* the seed's example on the lattice: the cube [0,2]^3 and its centre */
    static const int32_t c[27] = { 0, 0, 0, 2, 0, 0, 0, 2, 0, 2, 2, 0, 0, 0,
                                   2, 2, 0, 2, 0, 2, 2, 2, 2, 2, 1, 1, 1 };
    vt_delaunay3 *dt = build(c, 9, NULL);
    struct mesh m;
    size_t i, ncent = 0, nn;
    uint32_t centre = VT_NO_SITE3, nb[16];
    mesh_get(dt, &m);
    CHECK(m.nt == 12, "cube + centre: %zu tetrahedra, expected 12", m.nt);
    CHECK(m.nh == 12, "cube + centre: %zu hull triangles, expected 12", m.nh);
    for (i = 0; i < m.n; i++)
        if (m.pts[3 * i] == 1 && m.pts[3 * i + 1] == 1 && m.pts[3 * i + 2] == 1)
            centre = (uint32_t)i;
    for (i = 0; i < m.nt; i++) {
        int a, has = 0;
        for (a = 0; a < 4; a++)
            has |= m.tet[4 * i + a] == centre;
        ncent += has;
    }
    CHECK(ncent == 12, "%zu of 12 tetrahedra touch the centre", ncent);
    CHECK(vt_delaunay3_neighbors(dt, centre, nb, 16, &nn) == VT_OK && nn == 8,
          "the centre has %zu neighbours", nn);
    mesh_props("cube+centre", dt, 6 * 8, 1);
    mesh_free(&m);
    vt_delaunay3_destroy(dt);
}

/* n random points (uniform or clustered) inside [1, E-2]^3 plus the 8 corners of
 * [0, E-1]^3, so that the hull volume is known: (E-1)^3. */
static size_t gen_boxed(int32_t *xyz, size_t n, int32_t E, int clustered, uint64_t seed)
{
    size_t i, k = 0;
    double cx[12], cy[12], cz[12], sd[12];
    for (i = 0; i < 12; i++) {
        cx[i] = 1 + t_unif(&seed) * (E - 3), cy[i] = 1 + t_unif(&seed) * (E - 3);
        cz[i] = 1 + t_unif(&seed) * (E - 3), sd[i] = E * (0.001 + 0.02 * t_unif(&seed));
    }
    for (i = 0; i < 8; i++, k++) {
        xyz[3 * k] = (i & 1) ? E - 1 : 0;
        xyz[3 * k + 1] = (i & 2) ? E - 1 : 0;
        xyz[3 * k + 2] = (i & 4) ? E - 1 : 0;
    }
    for (i = 0; i < n; i++, k++) {
        if (!clustered) {
            xyz[3 * k] = 1 + t_randint(&seed, E - 2);
            xyz[3 * k + 1] = 1 + t_randint(&seed, E - 2);
            xyz[3 * k + 2] = 1 + t_randint(&seed, E - 2);
        } else {
            size_t c = (size_t)(t_rand(&seed) % 12);
            double p[3] = { cx[c] + sd[c] * t_gauss(&seed), cy[c] + sd[c] * t_gauss(&seed),
                            cz[c] + sd[c] * t_gauss(&seed) };
            int a;
            for (a = 0; a < 3; a++)
                xyz[3 * k + (size_t)a] = (int32_t)fmin(fmax(p[a], 1.0), E - 2.0);
        }
    }
    return k;
}

static __int128 cube6(int64_t e)
{
    return (__int128)6 * e * e * e;
}

static void test_inputs(void)
{
    size_t n, nd;
    int32_t *xyz = malloc(3 * 80000 * sizeof *xyz);
    vt_delaunay3 *dt;
    char name[64];
    int round;

    /* uniform and clustered, small (brute force) and larger (sampled) */
    for (round = 0; round < 6; round++) {
        size_t cnt = round < 2 ? 300 : round < 4 ? 5000 : 40000;
        int32_t E = round == 5 ? VT_COORD3_MAX + 1 : 1 << 16;
        int clustered = round % 2;
        n = gen_boxed(xyz, cnt, E, clustered, 100 + (uint64_t)round);
        dt = build(xyz, n, &nd);
        snprintf(name, sizeof name, "%s %zu in [0,%ld]^3", clustered ? "clustered" : "uniform", n,
                 (long)E - 1);
        mesh_props(name, dt, cube6(E - 1), 1);
        vt_delaunay3_destroy(dt);
    }
    /* the 20 x 20 x 20 lattice: every cube cospherical; 6 tetrahedra per cube */
    {
        size_t k = 0;
        int32_t x, y, z;
        for (z = 0; z < 20; z++)
            for (y = 0; y < 20; y++)
                for (x = 0; x < 20; x++, k++)
                    xyz[3 * k] = x, xyz[3 * k + 1] = y, xyz[3 * k + 2] = z;
        dt = build(xyz, k, &nd);
        mesh_props("20^3 lattice", dt, cube6(19), 1);
        CHECK(vt_delaunay3_tet_count(dt) == 6 * 19 * 19 * 19, "lattice: %zu tetrahedra",
              vt_delaunay3_tet_count(dt));
        /* the same set one point at a time, in a shuffled order: identical */
        {
            vt_delaunay3 *d2 = NULL;
            uint64_t s = 99;
            size_t i;
            for (i = k; i > 1; i--) {
                size_t j = (size_t)(t_rand(&s) % i), a;
                for (a = 0; a < 3; a++) {
                    int32_t t = xyz[3 * (i - 1) + a];
                    xyz[3 * (i - 1) + a] = xyz[3 * j + a], xyz[3 * j + a] = t;
                }
            }
            vt_delaunay3_create(0, NULL, &d2);
            for (i = 0; i < k; i++)
                CHECK(vt_delaunay3_insert(d2, xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2],
                                          VT_NO_SITE3, NULL) == VT_OK,
                      "lattice insert %zu", i);
            CHECK(vt_delaunay3_check(d2) == VT_OK, "shuffled lattice: %s", vt_delaunay3_errmsg(d2));
            same_mesh("lattice batch vs shuffled", dt, d2);
            vt_delaunay3_destroy(d2);
        }
        vt_delaunay3_destroy(dt);
    }
    /* cospherical: every lattice point on |p - C|^2 = 325^2 (hundreds, all on one
     * sphere; many coplanar circles), with and without the centre, in random orders */
    {
        const int64_t R = 325, C = 1000;
        int64_t x, y;
        size_t k = 0;
        for (x = -R; x <= R; x++)
            for (y = -R; y <= R; y++) {
                int64_t zz = R * R - x * x - y * y, z;
                if (zz < 0)
                    continue;
                z = (int64_t)sqrt((double)zz);
                while (z * z > zz)
                    z--;
                while ((z + 1) * (z + 1) <= zz)
                    z++;
                if (z * z != zz)
                    continue;
                xyz[3 * k] = (int32_t)(C + x), xyz[3 * k + 1] = (int32_t)(C + y);
                xyz[3 * k + 2] = (int32_t)(C + z), k++;
                if (z) {
                    xyz[3 * k] = (int32_t)(C + x), xyz[3 * k + 1] = (int32_t)(C + y);
                    xyz[3 * k + 2] = (int32_t)(C - z), k++;
                }
            }
        CHECK(k > 500, "only %zu cospherical points", k);
        dt = build(xyz, k, &nd);
        snprintf(name, sizeof name, "%zu cospherical", k);
        mesh_props(name, dt, 0, 0);
        {
            /* a different order (reversed, one at a time): the same tetrahedralisation */
            vt_delaunay3 *d2 = NULL;
            size_t i;
            vt_delaunay3_create(0, NULL, &d2);
            for (i = k; i-- > 0;)
                vt_delaunay3_insert(d2, xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2], VT_NO_SITE3,
                                    NULL);
            CHECK(vt_delaunay3_check(d2) == VT_OK, "cospherical reversed: %s",
                  vt_delaunay3_errmsg(d2));
            same_mesh("cospherical batch vs reversed", dt, d2);
            vt_delaunay3_destroy(d2);
        }
        vt_delaunay3_destroy(dt);
        xyz[3 * k] = (int32_t)C, xyz[3 * k + 1] = (int32_t)C, xyz[3 * k + 2] = (int32_t)C;
        dt = build(xyz, k + 1, &nd);
        mesh_props("cospherical + centre", dt, 0, 0);
        vt_delaunay3_destroy(dt);
    }
    free(xyz);
}

/* ---- degenerate starts, duplicates, errors --------------------------------------------- */

static void test_degenerate(void)
{
    vt_delaunay3 *dt = NULL;
    int32_t xyz[3 * 200];
    uint32_t ids[200], id, tet[4];
    size_t k = 0, nd, i;
    int where, r;
    /* a 10 x 10 planar grid (coplanar, pending), then one point off the plane */
    for (i = 0; i < 100; i++, k++)
        xyz[3 * k] = (int32_t)(i % 10) * 3, xyz[3 * k + 1] = (int32_t)(i / 10) * 3,
                xyz[3 * k + 2] = 7;
    vt_delaunay3_create(0, NULL, &dt);
    r = vt_delaunay3_insert_batch(dt, k, xyz, ids, &nd);
    CHECK(r == VT_OK && nd == 0 && !vt_delaunay3_is_3d(dt), "planar grid: %d", r);
    CHECK(vt_delaunay3_locate(dt, 1, 1, 1, VT_NO_SITE3, tet, &where) == VT_E_DEGENERATE,
          "locate on a planar set");
    CHECK(vt_delaunay3_nearest(dt, 1, 1, 1, VT_NO_SITE3, &id) == VT_E_DEGENERATE,
          "nearest on a planar set");
    CHECK(vt_delaunay3_check(dt) == VT_OK, "pending check: %s", vt_delaunay3_errmsg(dt));
    r = vt_delaunay3_insert(dt, 0, 0, 7, VT_NO_SITE3, &id);
    CHECK(r == VT_E_DUPLICATE && id == ids[0], "pending duplicate: %d id %u", r, id);
    r = vt_delaunay3_insert(dt, 13, 14, 20, VT_NO_SITE3, &id);
    CHECK(r == VT_OK && vt_delaunay3_is_3d(dt), "promotion: %d", r);
    mesh_props("planar grid + apex", dt, 0, 0);
    r = vt_delaunay3_insert(dt, 27, 27, 7, 3, &id);
    CHECK(r == VT_E_DUPLICATE && id == ids[99], "duplicate: %d id %u (site %u)", r, id, ids[99]);
    CHECK(vt_delaunay3_site_count(dt) == 101, "%zu sites", vt_delaunay3_site_count(dt));
    /* more points in the base plane, outside its square: coplanar with the hull */
    for (i = 0; i < 20; i++)
        CHECK(vt_delaunay3_insert(dt, 30 + (int32_t)i, (int32_t)(i * 7 % 31), 7, VT_NO_SITE3,
                                  NULL) == VT_OK,
              "coplanar hull point %zu", i);
    mesh_props("planar grid + apex + coplanar hull points", dt, 0, 0);
    vt_delaunay3_destroy(dt);

    /* collinear, then coplanar, then 3-D; duplicates everywhere along the way */
    vt_delaunay3_create(0, NULL, &dt);
    for (i = 0; i < 30; i++)
        vt_delaunay3_insert(dt, (int32_t)i * 2, (int32_t)i * 2, 0, VT_NO_SITE3, NULL);
    CHECK(vt_delaunay3_insert(dt, 4, 4, 0, VT_NO_SITE3, &id) == VT_E_DUPLICATE && id == 2,
          "collinear duplicate");
    vt_delaunay3_insert(dt, 5, 0, 0, VT_NO_SITE3, NULL);
    CHECK(!vt_delaunay3_is_3d(dt), "coplanar is not 3-D");
    vt_delaunay3_insert(dt, 5, 0, 9, VT_NO_SITE3, NULL);
    CHECK(vt_delaunay3_is_3d(dt), "3-D after the apex");
    mesh_props("collinear + 2", dt, 0, 0);
    vt_delaunay3_destroy(dt);

    /* batch duplicates: ids map to one site, counted */
    {
        int32_t d[3 * 6] = { 1, 2, 3, 4, 5, 6, 1, 2, 3, 7, 1, 1, 9, 9, 0, 4, 5, 6 };
        vt_delaunay3_create(0, NULL, &dt);
        r = vt_delaunay3_insert_batch(dt, 6, d, ids, &nd);
        CHECK(r == VT_OK && nd == 2 && ids[0] == ids[2] && ids[1] == ids[5] &&
                  vt_delaunay3_site_count(dt) == 4,
              "batch duplicates: %d nd %zu", r, nd);
        vt_delaunay3_destroy(dt);
    }
    /* errors */
    vt_delaunay3_create(0, NULL, &dt);
    CHECK(vt_delaunay3_insert(dt, -1, 0, 0, VT_NO_SITE3, NULL) == VT_E_RANGE, "range -1");
    CHECK(vt_delaunay3_insert(dt, 0, VT_COORD3_MAX + 1, 0, VT_NO_SITE3, NULL) == VT_E_RANGE,
          "range 2^20");
    CHECK(vt_delaunay3_insert(dt, 0, 0, 0, 5, NULL) == VT_E_INVALID, "bad hint");
    {
        int32_t bad[6] = { 0, 0, 0, 1, 1, VT_COORD3_MAX + 1 };
        CHECK(vt_delaunay3_insert_batch(dt, 2, bad, NULL, NULL) == VT_E_RANGE &&
                  vt_delaunay3_site_count(dt) == 0,
              "batch range: nothing inserted");
    }
    CHECK(vt_delaunay3_insert_batch(NULL, 1, xyz, NULL, NULL) == VT_E_INVALID, "NULL dt");
    CHECK(vt_delaunay3_create(0, NULL, NULL) == VT_E_INVALID, "NULL out");
    vt_delaunay3_destroy(NULL);
    {
        int32_t t4[12] = { 0, 0, 0, 9, 0, 0, 0, 9, 0, 0, 0, 9 };
        vt_delaunay3_insert_batch(dt, 4, t4, NULL, NULL);
        CHECK(vt_delaunay3_locate(dt, NAN, 0, 0, VT_NO_SITE3, tet, &where) == VT_E_NONFINITE,
              "NaN");
        CHECK(vt_delaunay3_nearest(dt, 0, 0, 1e13, VT_NO_SITE3, &id) == VT_E_RANGE, "2^40");
        CHECK(vt_delaunay3_site(dt, 4, NULL) == VT_E_NOT_FOUND, "site 4");
        CHECK(vt_delaunay3_tets(dt, tet, 0, &k) == VT_E_DST_TOO_SMALL && k == 1, "tets cap");
    }
    vt_delaunay3_destroy(dt);
}

/* ---- queries ------------------------------------------------------------------------------ */

static int owner_before(const int32_t *a, const int32_t *b)
{
    int k;
    for (k = 0; k < 3; k++)
        if (a[k] != b[k])
            return a[k] < b[k];
    return 0;
}

static void test_queries(void)
{
    int32_t *xyz = malloc(3 * 4000 * sizeof *xyz);
    size_t n, nd, i, bad = 0, badloc = 0;
    uint64_t s = 31;
    int round;
    for (round = 0; round < 2; round++) {
        vt_delaunay3 *dt;
        struct mesh m;
        if (round == 0) {
            n = gen_boxed(xyz, 2000, 1000, 0, 7);
        } else {
            int32_t x, y, z;
            n = 0;
            for (z = 0; z < 8; z++)
                for (y = 0; y < 8; y++)
                    for (x = 0; x < 8; x++, n++)
                        xyz[3 * n] = 2 * x, xyz[3 * n + 1] = 2 * y, xyz[3 * n + 2] = 2 * z;
        }
        dt = build(xyz, n, &nd);
        mesh_get(dt, &m);
        for (i = 0; i < 5000; i++) {
            double q[3];
            uint32_t site, best = 0, tet[4];
            int64_t qq[3], bd = -1;
            size_t v;
            int a, where, r;
            /* quarter-lattice queries (ties, sites, edges, faces) inside and outside */
            for (a = 0; a < 3; a++) {
                int32_t ext = round == 0 ? 1100 : 18;
                qq[a] = (int64_t)t_randint(&s, 4 * ext) - 8 * (round == 0 ? 20 : 1);
                q[a] = qq[a] / 4.0;
            }
            for (v = 0; v < m.n; v++) {
                int64_t d = 0;
                for (a = 0; a < 3; a++) {
                    int64_t e = qq[a] - 4 * (int64_t)m.pts[3 * v + a];
                    d += e * e;
                }
                if (bd < 0 || d < bd ||
                    (d == bd && owner_before(m.pts + 3 * v, m.pts + 3 * (size_t)best)))
                    bd = d, best = (uint32_t)v;
            }
            r = vt_delaunay3_nearest(dt, q[0], q[1], q[2], (uint32_t)(i % m.n), &site);
            bad += r != VT_OK || site != best;
            /* locate: the reported tetrahedron contains the query (closed) */
            r = vt_delaunay3_locate(dt, q[0], q[1], q[2], VT_NO_SITE3, tet, &where);
            if (r != VT_OK) {
                badloc++;
            } else if (where != VT_LOC3_OUTSIDE) {
                int f, zeros = 0;
                for (f = 0; f < 4; f++) {
                    int64_t p[4][3];
                    int j, t = 0;
                    for (j = 0; j < 4; j++)
                        if (j != f) {
                            for (a = 0; a < 3; a++)
                                p[t][a] = 4 * (int64_t)m.pts[3 * tet[j] + a];
                            t++;
                        }
                    for (a = 0; a < 3; a++)
                        p[3][a] = qq[a];
                    /* q must be on v[f]'s side of the face opposite it */
                    {
                        int o = ref_orient3((const int64_t(*)[3])p) * (f % 2 ? 1 : -1);
                        badloc += o < 0;
                        zeros += o == 0;
                    }
                }
                badloc += (zeros == 0) != (where == VT_LOC3_INSIDE);
            } else {
                int64_t p[4][3];
                int j;
                for (j = 0; j < 3; j++)
                    for (a = 0; a < 3; a++)
                        p[j][a] = 4 * (int64_t)m.pts[3 * tet[j] + a];
                for (a = 0; a < 3; a++)
                    p[3][a] = qq[a];
                badloc += ref_orient3((const int64_t(*)[3])p) <= 0;
            }
        }
        mesh_free(&m);
        vt_delaunay3_destroy(dt);
    }
    CHECK(bad == 0, "%zu nearest-site answers differ from brute force", bad);
    CHECK(badloc == 0, "%zu wrong locations", badloc);
    free(xyz);
}

int main(void)
{
    test_predicates();
    test_hilbert();
    test_cube();
    test_inputs();
    test_degenerate();
    test_queries();
    return t_report("test_delaunay3");
}
