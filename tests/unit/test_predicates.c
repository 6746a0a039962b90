/* test_predicates.c - exactness of the lattice and query predicates against
 * independent 128-bit references and analytically known near-degenerate cases. */
#include <float.h>

#include "delaunay/predicates.h"
#include "test_util.h"

static struct vt__pt pt(int64_t x, int64_t y)
{
    struct vt__pt p;
    p.x = (int32_t)x, p.y = (int32_t)y;
    return p;
}

static void test_integer_random(void)
{
    uint64_t s = 1;
    int i, exts[3] = { 8, 1 << 16, VT__COORD_MAX };
    for (i = 0; i < 300000; i++) {
        int32_t ext = exts[i % 3];
        int64_t c[8];
        int k, r1, r2;
        for (k = 0; k < 8; k++)
            c[k] = t_randint(&s, ext) + (ext == VT__COORD_MAX ? 1 : 0) - (ext == VT__COORD_MAX);
        r1 = vt__orient2d_i(pt(c[0], c[1]), pt(c[2], c[3]), pt(c[4], c[5]));
        r2 = ref_orient(c[0], c[1], c[2], c[3], c[4], c[5]);
        CHECK(r1 == r2, "orient2d %d vs ref %d", r1, r2);
        r1 = vt__incircle_i(pt(c[0], c[1]), pt(c[2], c[3]), pt(c[4], c[5]), pt(c[6], c[7]));
        r2 = ref_incircle(c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]);
        CHECK(r1 == r2, "incircle %d vs ref %d at ext %d", r1, r2, (int)ext);
    }
}

/* Cocircular quadruples near the top of the lattice, plus one-unit perturbations:
 * the double filter cannot decide these, the exact path must. */
static void test_integer_near_degenerate(void)
{
    static int32_t circ[2 * 400];
    size_t n = gen_cocircular(circ, 400), i;
    const int64_t shift = VT__COORD_MAX - 200000;
    uint64_t s = 7;
    CHECK(n == 324, "cocircular count %zu", n);
    for (i = 0; i < 20000; i++) {
        size_t a = t_rand(&s) % n, b = t_rand(&s) % n, c = t_rand(&s) % n, d = t_rand(&s) % n;
        int64_t ax = circ[2 * a] + shift, ay = circ[2 * a + 1] + shift;
        int64_t bx = circ[2 * b] + shift, by = circ[2 * b + 1] + shift;
        int64_t cx = circ[2 * c] + shift, cy = circ[2 * c + 1] + shift;
        int64_t dx = circ[2 * d] + shift + (int64_t)(t_rand(&s) % 3) - 1;
        int64_t dy = circ[2 * d + 1] + shift + (int64_t)(t_rand(&s) % 3) - 1;
        int r1 = vt__incircle_i(pt(ax, ay), pt(bx, by), pt(cx, cy), pt(dx, dy));
        int r2 = ref_incircle(ax, ay, bx, by, cx, cy, dx, dy);
        CHECK(r1 == r2, "near-degenerate incircle %d vs ref %d", r1, r2);
    }
}

/* Symbolic perturbation: never 0, invariant under rotation of the triangle, and for
 * four cocircular points in convex position exactly one diagonal is Delaunay. */
static void test_sos(void)
{
    static int32_t circ[2 * 400];
    size_t n = gen_cocircular(circ, 400), i;
    uint64_t s = 11;
    for (i = 0; i < 20000; i++) {
        size_t idx[4], k, j;
        struct vt__pt p[4];
        double ang[4];
        /* four distinct circle points sorted by angle: CCW convex position */
        for (k = 0; k < 4; k++) {
            int again;
            do {
                idx[k] = t_rand(&s) % n;
                again = 0;
                for (j = 0; j < k; j++)
                    again |= idx[j] == idx[k];
            } while (again);
            p[k] = pt(circ[2 * idx[k]], circ[2 * idx[k] + 1]);
            ang[k] = atan2((double)p[k].y - 40000, (double)p[k].x - 40000);
        }
        for (k = 0; k < 4; k++)
            for (j = k + 1; j < 4; j++)
                if (ang[j] < ang[k]) {
                    double ta = ang[k];
                    struct vt__pt tp = p[k];
                    ang[k] = ang[j], ang[j] = ta;
                    p[k] = p[j], p[j] = tp;
                }
        {
            struct vt__pt a = p[0], b = p[1], c = p[2], d = p[3];
            int s1 = vt__incircle_sos(a, b, c, d), s2 = vt__incircle_sos(b, c, a, d);
            int ac = vt__incircle_sos(a, b, c, d) < 0 && vt__incircle_sos(a, c, d, b) < 0;
            int bd = vt__incircle_sos(a, b, d, c) < 0 && vt__incircle_sos(b, c, d, a) < 0;
            CHECK(vt__incircle_i(a, b, c, d) == 0, "points not cocircular");
            CHECK(s1 != 0, "perturbed incircle is 0");
            CHECK(s1 == s2, "perturbed incircle not rotation invariant");
            CHECK(ac != bd, "diagonals ac=%d bd=%d: not exactly one", ac, bd);
        }
    }
}

/* Queries on the quarter lattice against the 128-bit reference on 4x coordinates. */
static void test_query_quarter(void)
{
    uint64_t s = 3;
    int i;
    for (i = 0; i < 200000; i++) {
        int32_t ext = (i % 2) ? 16 : (1 << 26);
        int64_t c[6], q4x, q4y;
        double qx, qy;
        int k, r1, r2;
        for (k = 0; k < 6; k++)
            c[k] = t_randint(&s, ext);
        q4x = t_randint(&s, 4 * ext), q4y = t_randint(&s, 4 * ext);
        if (i % 5 == 0) /* on an edge's supporting line or at a vertex, often */
            q4x = 4 * c[0], q4y = 4 * c[1] + (t_rand(&s) % 2);
        qx = (double)q4x / 4, qy = (double)q4y / 4;
        r1 = vt__orient2d_q(pt(c[0], c[1]), pt(c[2], c[3]), qx, qy);
        r2 = ref_orient(4 * c[0], 4 * c[1], 4 * c[2], 4 * c[3], q4x, q4y);
        CHECK(r1 == r2, "orient2d_q %d vs ref %d", r1, r2);
        if (ref_orient(c[0], c[1], c[2], c[3], c[4], c[5]) > 0) {
            r1 = vt__incircle_q(pt(c[0], c[1]), pt(c[2], c[3]), pt(c[4], c[5]), qx, qy);
            r2 = ref_incircle(4 * c[0], 4 * c[1], 4 * c[2], 4 * c[3], 4 * c[4], 4 * c[5], q4x, q4y);
            CHECK(r1 == r2, "incircle_q %d vs ref %d", r1, r2);
        }
        {
            __int128 da = (__int128)(q4x - 4 * c[0]) * (q4x - 4 * c[0]) +
                          (__int128)(q4y - 4 * c[1]) * (q4y - 4 * c[1]);
            __int128 db = (__int128)(q4x - 4 * c[2]) * (q4x - 4 * c[2]) +
                          (__int128)(q4y - 4 * c[3]) * (q4y - 4 * c[3]);
            r1 = vt__closer_q(pt(c[0], c[1]), pt(c[2], c[3]), qx, qy);
            r2 = (da > db) - (da < db);
            CHECK(r1 == r2, "closer_q %d vs ref %d", r1, r2);
        }
    }
}

/* Queries a tiny distance off a line, a bisector and a circle: signs known exactly. */
static void test_query_tiny_offsets(void)
{
    static int32_t circ[2 * 400];
    size_t n = gen_cocircular(circ, 400), i;
    uint64_t s = 5;
    const double deltas[4] = { 0x1p-30, -0x1p-30, 0x1p-44, -0x1p-44 };
    for (i = 0; i < 4000; i++) {
        /* keep t*bx + d representable: |t*bx| < 2^(52 - 1 + log2|d|) */
        int32_t ext = (i % 4) < 2 ? (1 << 21) : (1 << 7);
        int64_t bx = t_randint(&s, ext) + 1, by = t_randint(&s, 1 << 29) + 1;
        double t = (double)t_randint(&s, 1024) / 1024.0, d = deltas[i % 4];
        double qx = t * (double)bx + d, qy = t * (double)by; /* exact products */
        if (qx - d != t * (double)bx)
            continue;
        /* orient((0,0), b, q) = bx*qy - by*qx = -by*d */
        int r = vt__orient2d_q(pt(0, 0), pt(bx, by), qx, qy);
        CHECK(r == (d > 0 ? -1 : 1), "orient2d_q off-line sign %d (d=%g)", r, d);
        CHECK(vt__orient2d_q(pt(0, 0), pt(bx, by), t * (double)bx, t * (double)by) == 0,
              "orient2d_q on the line not 0");
    }
    for (i = 0; i < 4000; i++) {
        /* a=(ax,ay), b=(ax+2k, ay): bisector x = ax + k */
        int32_t ext = (i % 4) < 2 ? (1 << 20) : (1 << 6);
        int64_t ax = t_randint(&s, ext), ay = t_randint(&s, 1 << 28), k = t_randint(&s, 64) + 1;
        double d = deltas[i % 4], qy = ay + t_unif(&s) * 1000.0;
        if ((double)(ax + k) + d - d != (double)(ax + k))
            continue;
        int r = vt__closer_q(pt(ax, ay), pt(ax + 2 * k, ay), (double)(ax + k) + d, qy);
        CHECK(r == (d > 0 ? 1 : -1), "closer_q off-bisector sign %d", r);
        CHECK(vt__closer_q(pt(ax, ay), pt(ax + 2 * k, ay), (double)(ax + k), qy) == 0,
              "closer_q on bisector not 0");
    }
    for (i = 0; i < 4000; i++) {
        size_t a, b, c, q;
        struct vt__pt pa, pb, pc;
        double d = deltas[i % 4], qx, qy;
        int r, expect;
        do {
            a = t_rand(&s) % n, b = t_rand(&s) % n, c = t_rand(&s) % n;
        } while (a == b || b == c || a == c);
        pa = pt(circ[2 * a], circ[2 * a + 1]);
        pb = pt(circ[2 * b], circ[2 * b + 1]);
        pc = pt(circ[2 * c], circ[2 * c + 1]);
        if (vt__orient2d_i(pa, pb, pc) < 0) {
            struct vt__pt tmp = pa;
            pa = pb, pb = tmp;
        }
        q = t_rand(&s) % n;
        qx = circ[2 * q], qy = circ[2 * q + 1];
        CHECK(vt__incircle_q(pa, pb, pc, qx, qy) == 0, "incircle_q on circle not 0");
        if (circ[2 * q] == 40000)
            continue; /* moving along x is tangent there */
        /* moving away from the centre in x leaves the circle */
        d = ldexp(d > 0 ? 1.0 : -1.0, (i % 4) < 2 ? -30 : -35); /* representable at 2^17 */
        expect = ((qx - 40000) * d > 0) ? -1 : 1;
        r = vt__incircle_q(pa, pb, pc, qx + d, qy);
        CHECK(r == expect, "incircle_q off-circle sign %d, expected %d", r, expect);
    }
}

int main(void)
{
    CHECK(FLT_EVAL_METHOD == 0, "FLT_EVAL_METHOD is %d", (int)FLT_EVAL_METHOD);
    test_integer_random();
    test_integer_near_degenerate();
    test_sos();
    test_query_quarter();
    test_query_tiny_offsets();
    return t_report("test_predicates");
}
