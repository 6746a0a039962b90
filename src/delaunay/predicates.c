/*
 * predicates.c - exact orient2d / incircle on the site lattice, and exact predicates
 * for double-precision query points.  See predicates.h for the bit bounds and the
 * sign conventions.
 *
 * This translation unit must be compiled with plain IEEE double arithmetic:
 * -ffp-contract=off (no fused multiply-add, which would break Two-Product and the
 * filters' error bounds) and never -ffast-math.  The top-level CMakeLists.txt pins
 * both for the whole project; FLT_EVAL_METHOD == 0 (SSE2, not x87) is asserted
 * below at compile time.
 */
#include "delaunay/predicates.h"
#include "voroterra/status.h"

#include <float.h>
#include <math.h>

#if !defined(FLT_EVAL_METHOD) || FLT_EVAL_METHOD != 0
#error "predicates.c needs FLT_EVAL_METHOD == 0 (use SSE2 arithmetic, not x87)"
#endif

#if defined(__FAST_MATH__)
#error "predicates.c must not be compiled with -ffast-math"
#endif

/* ---- integer incircle ------------------------------------------------------- */

/* The incircle filter uses Shewchuk's static bound VT__ICC_BOUND = (10 + 96 eps) eps,
 * eps = 2^-53 (predicates.h); our differences are exact integers, so it is
 * conservative. */
#define TWO_POW_53 9007199254740992.0

static int incircle_exact128(struct vt__pt a, struct vt__pt b, struct vt__pt c, struct vt__pt d)
{
    int64_t adx = (int64_t)a.x - d.x, ady = (int64_t)a.y - d.y;
    int64_t bdx = (int64_t)b.x - d.x, bdy = (int64_t)b.y - d.y;
    int64_t cdx = (int64_t)c.x - d.x, cdy = (int64_t)c.y - d.y;
    int64_t bc = bdx * cdy - cdx * bdy;
    int64_t ca = cdx * ady - adx * cdy;
    int64_t ab = adx * bdy - bdx * ady;
    int64_t al = adx * adx + ady * ady;
    int64_t bl = bdx * bdx + bdy * bdy;
    int64_t cl = cdx * cdx + cdy * cdy;
    __int128 det = (__int128)al * bc + (__int128)bl * ca + (__int128)cl * ab;
    return (det > 0) - (det < 0);
}

int vt__incircle_i(struct vt__pt a, struct vt__pt b, struct vt__pt c, struct vt__pt d)
{
    double perm,
        det = vt__incircle_approx((double)a.x - d.x, (double)a.y - d.y, (double)b.x - d.x,
                                  (double)b.y - d.y, (double)c.x - d.x, (double)c.y - d.y, &perm);

    /* Below 2^53 every product and partial sum is an exactly representable integer,
     * so det is exact (this is the common case on grids, where det is often 0). */
    if (perm < TWO_POW_53)
        return (det > 0) - (det < 0);
    if (det > VT__ICC_BOUND * perm || -det > VT__ICC_BOUND * perm)
        return det > 0 ? 1 : -1;
    return incircle_exact128(a, b, c, d);
}

/*
 * Symbolic perturbation.  Lift every site p to z(p) = |p|^2 + eps_p with
 * eps_p = eps^(N - rank(p)) (larger (x, y) -> larger perturbation).  With lambda the
 * barycentric coordinates of d in the CCW triangle abc, d lies below the perturbed
 * lifted plane (conflict) iff
 *      [sum lambda_i |i|^2 - |d|^2] + lambda_a eps_a + lambda_b eps_b + lambda_c eps_c - eps_d > 0.
 * The bracket is the unperturbed incircle (up to a positive factor); when it is 0 the
 * four points are cocircular, hence no three are collinear and every lambda is
 * non-zero, so the largest perturbation decides:
 *      d largest -> -1;   a largest -> sign(lambda_a) = sign(orient2d(d, b, c));  etc.
 */
int vt__incircle_sos(struct vt__pt a, struct vt__pt b, struct vt__pt c, struct vt__pt d)
{
    int s = vt__incircle_i(a, b, c, d);
    struct vt__pt m;
    int which;

    if (s != 0)
        return s;
    m = a, which = 0;
    if (vt__pt_less(m, b))
        m = b, which = 1;
    if (vt__pt_less(m, c))
        m = c, which = 2;
    if (vt__pt_less(m, d))
        which = 3;
    switch (which) {
    case 0: return vt__orient2d_i(d, b, c);
    case 1: return vt__orient2d_i(a, d, c);
    case 2: return vt__orient2d_i(a, b, d);
    default: return -1;
    }
}

/* ---- floating-point expansions (Shewchuk 1997) ------------------------------ */

/* Expansions are arrays of non-overlapping doubles in increasing magnitude whose
 * exact sum is the represented value; zero components are eliminated. */
#define EXP_MAX 96

static inline void two_sum(double a, double b, double *x, double *y)
{
    double s = a + b;
    double bv = s - a;
    double av = s - bv;
    *y = (a - av) + (b - bv);
    *x = s;
}

static inline void two_diff(double a, double b, double *x, double *y)
{
    double s = a - b;
    double bv = a - s;
    double av = s + bv;
    *y = (a - av) + (bv - b);
    *x = s;
}

static inline void split(double a, double *hi, double *lo)
{
    double c = 134217729.0 * a; /* 2^27 + 1 */
    double abig = c - a;
    *hi = c - abig;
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
    if (n == 0)
        return 0;
    return e[n - 1] > 0 ? 1 : -1;
}

/* Split a 128-bit integer (|v| < 2^126) into three exactly representable doubles. */
static void split128(__int128 v, double out[3])
{
    const __int128 mask = ((__int128)1 << 48) - 1;
    out[0] = (double)(int64_t)(v & mask);
    out[1] = ldexp((double)(int64_t)((v >> 48) & mask), 48);
    out[2] = ldexp((double)(int64_t)(v >> 96), 96);
}

double vt__query_coord(double v)
{
    return fabs(v) < 0x1p-400 ? 0.0 : v;
}

int vt__query_check(double *x, double *y)
{
    if (!isfinite(*x) || !isfinite(*y))
        return VT_E_NONFINITE;
    if (fabs(*x) > 0x1p40 || fabs(*y) > 0x1p40)
        return VT_E_RANGE;
    *x = vt__query_coord(*x);
    *y = vt__query_coord(*y);
    return VT_OK;
}

/* ---- query predicates -------------------------------------------------------- */

int vt__orient2d_q_exact(struct vt__pt a, struct vt__pt b, double qx, double qy)
{
    double bx = (double)b.x - a.x, by = (double)b.y - a.y; /* exact: |.| < 2^31 */
    double e[EXP_MAX], hi, lo;
    int n = 0;

    /* det = bx*(qy - ay) - by*(qx - ax) with each difference as an exact pair. */
    two_diff(qy, (double)a.y, &hi, &lo);
    n = grow_prod(e, n, bx, hi);
    n = grow_prod(e, n, bx, lo);
    two_diff(qx, (double)a.x, &hi, &lo);
    n = grow_prod(e, n, -by, hi);
    n = grow_prod(e, n, -by, lo);
    return exp_sign(e, n);
}

int vt__incircle_q_exact(struct vt__pt a, struct vt__pt b, struct vt__pt c, double qx, double qy)
{
    int64_t b1x, b1y, c1x, c1y, o, bl, cl;
    __int128 p, qc;
    double x1, x2, y1, y2, lsum[EXP_MAX], d[EXP_MAX], parts[3];
    int nl = 0, nd = 0, i, k;

    /* Translate a to the origin: incircle(a,b,c,q) = -D with
     *   D = O |q'|^2 + P q'y + Qc q'x,   O  = b'x c'y - b'y c'x,
     *   P = |b'|^2 c'x - b'x |c'|^2,      Qc = b'y |c'|^2 - |b'|^2 c'y.
     * O, P and Qc are exact integers; q' = q - a is an exact pair per coordinate. */
    b1x = (int64_t)b.x - a.x, b1y = (int64_t)b.y - a.y;
    c1x = (int64_t)c.x - a.x, c1y = (int64_t)c.y - a.y;
    o = b1x * c1y - b1y * c1x;
    bl = b1x * b1x + b1y * b1y;
    cl = c1x * c1x + c1y * c1y;
    p = (__int128)bl * c1x - (__int128)b1x * cl;
    qc = (__int128)b1y * cl - (__int128)bl * c1y;
    two_diff(qx, (double)a.x, &x1, &x2);
    two_diff(qy, (double)a.y, &y1, &y2);

    /* lsum = |q'|^2 exactly. */
    nl = grow_prod(lsum, nl, x1, x1);
    nl = grow_prod(lsum, nl, 2.0 * x1, x2);
    nl = grow_prod(lsum, nl, x2, x2);
    nl = grow_prod(lsum, nl, y1, y1);
    nl = grow_prod(lsum, nl, 2.0 * y1, y2);
    nl = grow_prod(lsum, nl, y2, y2);

    split128((__int128)o, parts);
    for (k = 0; k < 3; k++)
        if (parts[k] != 0.0)
            for (i = 0; i < nl; i++)
                nd = grow_prod(d, nd, parts[k], lsum[i]);
    split128(p, parts);
    for (k = 0; k < 3; k++) {
        nd = grow_prod(d, nd, parts[k], y1);
        nd = grow_prod(d, nd, parts[k], y2);
    }
    split128(qc, parts);
    for (k = 0; k < 3; k++) {
        nd = grow_prod(d, nd, parts[k], x1);
        nd = grow_prod(d, nd, parts[k], x2);
    }
    return -exp_sign(d, nd);
}

int vt__closer_q_exact(struct vt__pt a, struct vt__pt b, double qx, double qy)
{
    double e[EXP_MAX], parts[3];
    int64_t ka, kb;
    int n = 0, k;

    /* |q-a|^2 - |q-b|^2 = (|a|^2 - |b|^2) - 2 qx (ax - bx) - 2 qy (ay - by). */
    ka = (int64_t)a.x * a.x + (int64_t)a.y * a.y;
    kb = (int64_t)b.x * b.x + (int64_t)b.y * b.y;
    split128((__int128)ka - kb, parts);
    for (k = 0; k < 3; k++)
        n = grow(e, n, parts[k]);
    n = grow_prod(e, n, -2.0 * qx, (double)((int64_t)a.x - b.x));
    n = grow_prod(e, n, -2.0 * qy, (double)((int64_t)a.y - b.y));
    return exp_sign(e, n);
}
