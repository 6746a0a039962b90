/*
 * predicates3.c - exact insphere, in-plane incircle and their perturbed forms on the
 * 3-D site lattice, and exact predicates for double-precision query points.  See
 * predicates3.h for the bit bounds, error bounds and sign conventions.
 *
 * This translation unit must be compiled with plain IEEE double arithmetic:
 * -ffp-contract=off (no fused multiply-add, which would break Two-Product and the
 * filters' error bounds) and never -ffast-math.  The top-level CMakeLists.txt pins
 * both for the whole project; FLT_EVAL_METHOD == 0 (SSE2, not x87) is asserted below.
 */
#include "delaunay3/predicates3.h"
#include "voroterra/status.h"

#include <float.h>
#include <math.h>

#if !defined(FLT_EVAL_METHOD) || FLT_EVAL_METHOD != 0
#error "predicates3.c needs FLT_EVAL_METHOD == 0 (use SSE2 arithmetic, not x87)"
#endif

#if defined(__FAST_MATH__)
#error "predicates3.c must not be compiled with -ffast-math"
#endif

static inline int sign128(__int128 v)
{
    return (v > 0) - (v < 0);
}

/* ---- lattice insphere ---------------------------------------------------------- */

/*
 * With a' = a - e etc. (so e is the origin):
 *   insphere(a,b,c,d,e) = la D(b,c,d) - lb D(a,c,d) + lc D(a,b,d) - ld D(a,b,c)
 * where lp = |p'|^2 and D(p,q,r) = det[p'; q'; r'] = pz m(q,r) - qz m(p,r) + rz m(p,q)
 * with the xy-minors m(p,q) = px qy - qx py.  (Derived from the 5x5 lifted
 * determinant by subtracting row e and expanding along the lift column.)
 */
int vt3__insphere_exact(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__pt d,
                        struct vt3__pt e)
{
    int64_t ax = (int64_t)a.x - e.x, ay = (int64_t)a.y - e.y, az = (int64_t)a.z - e.z;
    int64_t bx = (int64_t)b.x - e.x, by = (int64_t)b.y - e.y, bz = (int64_t)b.z - e.z;
    int64_t cx = (int64_t)c.x - e.x, cy = (int64_t)c.y - e.y, cz = (int64_t)c.z - e.z;
    int64_t dx = (int64_t)d.x - e.x, dy = (int64_t)d.y - e.y, dz = (int64_t)d.z - e.z;
    int64_t mab = ax * by - bx * ay, mac = ax * cy - cx * ay, mad = ax * dy - dx * ay;
    int64_t mbc = bx * cy - cx * by, mbd = bx * dy - dx * by, mcd = cx * dy - dx * cy;
    int64_t dbcd = bz * mcd - cz * mbd + dz * mbc;
    int64_t dacd = az * mcd - cz * mad + dz * mac;
    int64_t dabd = az * mbd - bz * mad + dz * mab;
    int64_t dabc = az * mbc - bz * mac + cz * mab;
    int64_t la = ax * ax + ay * ay + az * az, lb = bx * bx + by * by + bz * bz;
    int64_t lc = cx * cx + cy * cy + cz * cz, ld = dx * dx + dy * dy + dz * dz;
    __int128 det =
        (__int128)la * dbcd - (__int128)lb * dacd + (__int128)lc * dabd - (__int128)ld * dabc;
    return sign128(det);
}

int vt3__insphere(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__pt d,
                  struct vt3__pt e)
{
    int s = vt3__insphere_filter(&a, &b, &c, &d, e);
    return s == 2 ? 0 : s ? s : vt3__insphere_exact(a, b, c, d, e);
}

/* Sort the indices 0..n-1 of pts by decreasing rank (insertion sort, n <= 5). */
static void rank_desc(const struct vt3__pt *pts, int n, int *idx)
{
    int i, j;
    for (i = 0; i < n; i++)
        idx[i] = i;
    for (i = 1; i < n; i++)
        for (j = i; j > 0 && vt3__pt_less(pts[idx[j - 1]], pts[idx[j]]); j--) {
            int t = idx[j];
            idx[j] = idx[j - 1];
            idx[j - 1] = t;
        }
}

/*
 * Perturbed lifts |p|^2 + eps_p.  The perturbed insphere is
 *     insphere + sum_{v in a..d} eps_v orient3d(tet with v replaced by e)
 *              - eps_e orient3d(a, b, c, d),
 * and the largest perturbation with a non-zero coefficient decides.  e's own
 * coefficient is -orient3d(a,b,c,d) < 0, so the scan always ends.
 */
int vt3__insphere_sos_zero(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__pt d,
                           struct vt3__pt e)
{
    int64_t key[5];
    int k;
    /* the rank as one integer: (x, y, z) < 2^20 each, so lexicographic order is the
     * order of x 2^40 + y 2^20 + z; points in decreasing rank, one at a time (the
     * first coefficient usually decides) */
    key[0] = (int64_t)a.x << 40 | (int64_t)a.y << 20 | (int64_t)a.z;
    key[1] = (int64_t)b.x << 40 | (int64_t)b.y << 20 | (int64_t)b.z;
    key[2] = (int64_t)c.x << 40 | (int64_t)c.y << 20 | (int64_t)c.z;
    key[3] = (int64_t)d.x << 40 | (int64_t)d.y << 20 | (int64_t)d.z;
    key[4] = (int64_t)e.x << 40 | (int64_t)e.y << 20 | (int64_t)e.z;
    for (k = 0; k < 5; k++) {
        struct vt3__pt t[4];
        int j, m = 0, o;
        for (j = 1; j < 5; j++)
            if (key[j] > key[m])
                m = j;
        if (m == 4)
            return -1;
        key[m] = -1; /* taken: below every key */
        t[0] = a, t[1] = b, t[2] = c, t[3] = d;
        t[m] = e;
        if ((o = vt3__orient3d(t[0], t[1], t[2], t[3])) != 0)
            return o;
    }
    return -1; /* unreachable: e is one of the five */
}

int vt3__insphere_sos(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__pt d,
                      struct vt3__pt e)
{
    int s = vt3__insphere(a, b, c, d, e);
    return s != 0 ? s : vt3__insphere_sos_zero(a, b, c, d, e);
}

/* ---- coplanar (hull facet) tests ------------------------------------------------- */

struct v3 {
    int64_t x, y, z;
};

static struct v3 sub3(struct vt3__pt p, struct vt3__pt a)
{
    struct v3 r = { (int64_t)p.x - a.x, (int64_t)p.y - a.y, (int64_t)p.z - a.z };
    return r;
}

static struct v3 cross3(struct v3 u, struct v3 v)
{
    struct v3 r = { u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x };
    return r;
}

/*
 * In-plane incircle.  With u = b - a, v = c - a, w = p - a (all in the plane) the 2-D
 * incircle determinant is -(|u|^2 v x w + |v|^2 w x u + |w|^2 u x v) in the frame whose
 * normal is N = u x v; in 3-D every cross product is parallel to N, so the sign of the
 * dot product with N is that of the 2-D value.  Bounds in predicates3.h (< 2^127).
 */
int vt3__incircle_plane(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__pt p)
{
    struct v3 u = sub3(b, a), v = sub3(c, a), w = sub3(p, a);
    struct v3 n = cross3(u, v), vw = cross3(v, w), wu = cross3(w, u);
    int64_t lu = u.x * u.x + u.y * u.y + u.z * u.z, lv = v.x * v.x + v.y * v.y + v.z * v.z;
    int64_t lw = w.x * w.x + w.y * w.y + w.z * w.z;
    __int128 sx = (__int128)lu * vw.x + (__int128)lv * wu.x + (__int128)lw * n.x;
    __int128 sy = (__int128)lu * vw.y + (__int128)lv * wu.y + (__int128)lw * n.y;
    __int128 sz = (__int128)lu * vw.z + (__int128)lv * wu.z + (__int128)lw * n.z;
    __int128 dot = sx * n.x + sy * n.y + sz * n.z;
    return -sign128(dot);
}

/* Sign of the orientation of the coplanar triangle (x, y, z) relative to the normal n. */
static int plane_orient(struct vt3__pt x, struct vt3__pt y, struct vt3__pt z, struct v3 n)
{
    struct v3 m = cross3(sub3(y, x), sub3(z, x));
    __int128 dot = (__int128)m.x * n.x + (__int128)m.y * n.y + (__int128)m.z * n.z;
    return sign128(dot);
}

int vt3__inf_conflict(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__pt p)
{
    struct vt3__pt q[4];
    struct v3 n;
    int o = vt3__orient3d(a, b, c, p), idx[4], k;
    if (o != 0)
        return o > 0;
    o = vt3__incircle_plane(a, b, c, p);
    if (o != 0)
        return o > 0;
    /* Cocircular: the 2-D perturbed incircle in the facet's plane, with the same
     * ranks.  The coefficient of eps_v (v in a, b, c) is the orientation of the
     * triangle with v replaced by p, relative to (a, b, c); p's own is negative. */
    n = cross3(sub3(b, a), sub3(c, a));
    q[0] = a, q[1] = b, q[2] = c, q[3] = p;
    rank_desc(q, 4, idx);
    for (k = 0; k < 4; k++) {
        struct vt3__pt t[3];
        if (idx[k] == 3)
            return 0;
        t[0] = a, t[1] = b, t[2] = c;
        t[idx[k]] = p;
        if ((o = plane_orient(t[0], t[1], t[2], n)) != 0)
            return o > 0;
    }
    return 0; /* unreachable */
}

/* ---- floating-point expansions (Shewchuk 1997) ------------------------------------ */

/* Expansions are arrays of non-overlapping doubles in increasing magnitude whose exact
 * sum is the represented value; zero components are eliminated. */
#define EXP_MAX 192

static inline void two_sum(double a, double b, double *x, double *y)
{
    double s = a + b, bv = s - a, av = s - bv;
    *y = (a - av) + (b - bv);
    *x = s;
}

static inline void two_diff(double a, double b, double *x, double *y)
{
    double s = a - b, bv = a - s, av = s + bv;
    *y = (a - av) + (bv - b);
    *x = s;
}

/* Dekker's split of a into two 26-bit halves. */
static inline void split(double a, double *hi, double *lo)
{
    double c = 134217729.0 * a; /* 2^27 + 1 */
    double big = c - a;
    *hi = c - big;
    *lo = a - *hi;
}

static inline void two_prod(double a, double b, double *x, double *y)
{
    double p = a * b, ahi, alo, bhi, blo, e1, e2, e3;
    split(a, &ahi, &alo);
    split(b, &bhi, &blo);
    e1 = p - ahi * bhi;
    e2 = e1 - alo * bhi;
    e3 = e2 - ahi * blo;
    *y = alo * blo - e3;
    *x = p;
}

/* e <- e + b (Grow-Expansion with zero elimination); returns the new length. */
static int grow(double *e, int n, double b)
{
    double q = b, h;
    int i, k = 0;
    for (i = 0; i < n; i++) {
        two_sum(q, e[i], &q, &h);
        if (h != 0.0)
            e[k++] = h;
    }
    if (q != 0.0)
        e[k++] = q;
    return k;
}

/* e <- e + a*b exactly. */
static int grow_prod(double *e, int n, double a, double b)
{
    double x, y;
    two_prod(a, b, &x, &y);
    n = grow(e, n, y);
    return grow(e, n, x);
}

static int exp_sign(const double *e, int n)
{
    return n == 0 ? 0 : e[n - 1] > 0 ? 1 : -1;
}

/* Split an integer (|v| < 2^126) into three exactly representable doubles. */
static void split128(__int128 v, double out[3])
{
    const __int128 mask = ((__int128)1 << 48) - 1;
    out[0] = (double)(int64_t)(v & mask);
    out[1] = ldexp((double)(int64_t)((v >> 48) & mask), 48);
    out[2] = ldexp((double)(int64_t)(v >> 96), 96);
}

/* e <- e + v * (h + l) for an integer v and an exact pair h + l. */
static int grow_int_pair(double *e, int n, __int128 v, double h, double l)
{
    double parts[3];
    int k;
    split128(v, parts);
    for (k = 0; k < 3; k++)
        if (parts[k] != 0.0) {
            n = grow_prod(e, n, parts[k], h);
            n = grow_prod(e, n, parts[k], l);
        }
    return n;
}

/* ---- query predicates -------------------------------------------------------------- */

int vt3__query_check(struct vt3__q *q)
{
    if (!isfinite(q->x) || !isfinite(q->y) || !isfinite(q->z))
        return VT_E_NONFINITE;
    if (fabs(q->x) > 0x1p40 || fabs(q->y) > 0x1p40 || fabs(q->z) > 0x1p40)
        return VT_E_RANGE;
    if (fabs(q->x) < 0x1p-400)
        q->x = 0.0;
    if (fabs(q->y) < 0x1p-400)
        q->y = 0.0;
    if (fabs(q->z) < 0x1p-400)
        q->z = 0.0;
    return VT_OK;
}

int vt3__orient3d_q_exact(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__q q)
{
    struct v3 n = cross3(sub3(b, a), sub3(c, a));
    double e[EXP_MAX], h, l;
    int k = 0;
    /* orient3d(a,b,c,q) = N . (q - a), each q_k - a_k an exact pair */
    two_diff(q.x, (double)a.x, &h, &l);
    k = grow_int_pair(e, k, n.x, h, l);
    two_diff(q.y, (double)a.y, &h, &l);
    k = grow_int_pair(e, k, n.y, h, l);
    two_diff(q.z, (double)a.z, &h, &l);
    k = grow_int_pair(e, k, n.z, h, l);
    return exp_sign(e, k);
}

int vt3__closer_q_exact(struct vt3__pt a, struct vt3__pt b, struct vt3__q q)
{
    double e[EXP_MAX], parts[3];
    int64_t ka = (int64_t)a.x * a.x + (int64_t)a.y * a.y + (int64_t)a.z * a.z;
    int64_t kb = (int64_t)b.x * b.x + (int64_t)b.y * b.y + (int64_t)b.z * b.z;
    int n = 0, k;
    /* |q-a|^2 - |q-b|^2 = (|a|^2 - |b|^2) - 2 q . (a - b) */
    split128((__int128)ka - kb, parts);
    for (k = 0; k < 3; k++)
        n = grow(e, n, parts[k]);
    n = grow_prod(e, n, -2.0 * q.x, (double)((int64_t)a.x - b.x));
    n = grow_prod(e, n, -2.0 * q.y, (double)((int64_t)a.y - b.y));
    n = grow_prod(e, n, -2.0 * q.z, (double)((int64_t)a.z - b.z));
    return exp_sign(e, n);
}

/* det of the 3x3 integer matrix with rows (p0 p1 p2), entries given column-wise. */
static __int128 det3_128(int64_t a0, int64_t a1, __int128 a2, int64_t b0, int64_t b1, __int128 b2,
                         int64_t c0, int64_t c1, __int128 c2)
{
    /* expansion along the third column: the 2x2 minors are < 2^41 */
    int64_t m_bc = b0 * c1 - c0 * b1, m_ac = a0 * c1 - c0 * a1, m_ab = a0 * b1 - b0 * a1;
    return a2 * m_bc - b2 * m_ac + c2 * m_ab;
}

/*
 * Translating a to the origin (b' = b - a, ..., q' = q - a):
 *   insphere(a,b,c,d,q) = q'x Ax - q'y Ay + q'z Az - |q'|^2 O
 * with O = det[b'; c'; d'] and Ax, Ay, Az the 3x3 determinants of the columns (y,z,l),
 * (x,z,l), (x,y,l) of the rows (b', |b'|^2), (c', |c'|^2), (d', |d'|^2) - exact integers
 * below 2^85.  q' is an exact pair per coordinate, |q'|^2 an expansion.
 */
int vt3__insphere_q_exact(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__pt d,
                          struct vt3__q q)
{
    struct v3 bb = sub3(b, a), cc = sub3(c, a), dd = sub3(d, a);
    __int128 lb = bb.x * bb.x + bb.y * bb.y + bb.z * bb.z;
    __int128 lc = cc.x * cc.x + cc.y * cc.y + cc.z * cc.z;
    __int128 ld = dd.x * dd.x + dd.y * dd.y + dd.z * dd.z;
    __int128 ax = det3_128(bb.y, bb.z, lb, cc.y, cc.z, lc, dd.y, dd.z, ld);
    __int128 ay = det3_128(bb.x, bb.z, lb, cc.x, cc.z, lc, dd.x, dd.z, ld);
    __int128 az = det3_128(bb.x, bb.y, lb, cc.x, cc.y, lc, dd.x, dd.y, ld);
    __int128 o = det3_128(bb.x, bb.y, bb.z, cc.x, cc.y, cc.z, dd.x, dd.y, dd.z);
    double xh, xl, yh, yl, zh, zl, lq[EXP_MAX], e[EXP_MAX], parts[3];
    int nl = 0, n = 0, i, k;

    two_diff(q.x, (double)a.x, &xh, &xl);
    two_diff(q.y, (double)a.y, &yh, &yl);
    two_diff(q.z, (double)a.z, &zh, &zl);
    n = grow_int_pair(e, n, ax, xh, xl);
    n = grow_int_pair(e, n, -ay, yh, yl);
    n = grow_int_pair(e, n, az, zh, zl);
    /* lq = |q'|^2 exactly */
    nl = grow_prod(lq, nl, xh, xh);
    nl = grow_prod(lq, nl, 2.0 * xh, xl);
    nl = grow_prod(lq, nl, xl, xl);
    nl = grow_prod(lq, nl, yh, yh);
    nl = grow_prod(lq, nl, 2.0 * yh, yl);
    nl = grow_prod(lq, nl, yl, yl);
    nl = grow_prod(lq, nl, zh, zh);
    nl = grow_prod(lq, nl, 2.0 * zh, zl);
    nl = grow_prod(lq, nl, zl, zl);
    split128(-o, parts);
    for (k = 0; k < 3; k++)
        if (parts[k] != 0.0)
            for (i = 0; i < nl; i++)
                n = grow_prod(e, n, parts[k], lq[i]);
    return exp_sign(e, n);
}

/* Filter: the lattice formula with differences to q rounded; every monomial passes
 * through at most 16 rounded operations (Shewchuk's isperrboundA has the same 16),
 * so |error| <= gamma_16 perm <= 16.0001 eps perm_computed. */
int vt3__insphere_q(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__pt d,
                    struct vt3__q q)
{
    double ax = a.x - q.x, ay = a.y - q.y, az = a.z - q.z;
    double bx = b.x - q.x, by = b.y - q.y, bz = b.z - q.z;
    double cx = c.x - q.x, cy = c.y - q.y, cz = c.z - q.z;
    double dx = d.x - q.x, dy = d.y - q.y, dz = d.z - q.z;
    double mab = ax * by - bx * ay, mac = ax * cy - cx * ay, mad = ax * dy - dx * ay;
    double mbc = bx * cy - cx * by, mbd = bx * dy - dx * by, mcd = cx * dy - dx * cy;
    double pab = fabs(ax * by) + fabs(bx * ay), pac = fabs(ax * cy) + fabs(cx * ay);
    double pad = fabs(ax * dy) + fabs(dx * ay), pbc = fabs(bx * cy) + fabs(cx * by);
    double pbd = fabs(bx * dy) + fabs(dx * by), pcd = fabs(cx * dy) + fabs(dx * cy);
    double la = ax * ax + ay * ay + az * az, lb = bx * bx + by * by + bz * bz;
    double lc = cx * cx + cy * cy + cz * cz, ld = dx * dx + dy * dy + dz * dz;
    double dbcd = bz * mcd - cz * mbd + dz * mbc;
    double dacd = az * mcd - cz * mad + dz * mac;
    double dabd = az * mbd - bz * mad + dz * mab;
    double dabc = az * mbc - bz * mac + cz * mab;
    double det = (la * dbcd - lb * dacd) + (lc * dabd - ld * dabc);
    double aaz = fabs(az), abz = fabs(bz), acz = fabs(cz), adz = fabs(dz);
    double perm =
        (la * (abz * pcd + acz * pbd + adz * pbc) + lb * (aaz * pcd + acz * pad + adz * pac)) +
        (lc * (aaz * pbd + abz * pad + adz * pab) + ld * (aaz * pbc + abz * pac + acz * pab));
    double bound = 17.0 * VT3__EPS * perm;
    /* Below 2^-600 some monomials may have underflowed: decide exactly. */
    if (perm > 0x1p-600) {
        if (det > bound)
            return 1;
        if (-det > bound)
            return -1;
    }
    return vt3__insphere_q_exact(a, b, c, d, q);
}
