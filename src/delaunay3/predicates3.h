/*
 * predicates3.h - exact geometric predicates on the 3-D integer site lattice (internal).
 *
 * Sites: every coordinate an integer in [0, VT3__COORD_MAX] = [0, 2^20 - 1], so every
 * coordinate difference d satisfies |d| < 2^20.  Bit bounds:
 *   orient3d   : 2x2 minors < 2^41, three products < 2^61, sum < 3 * 2^61 < 2^63
 *                                                                    -> exact in int64
 *   insphere   : 2x2 minors < 2^41 (exact even in double), 3x3 minors < 2^63 (int64),
 *                lifts |d|^2 < 3 * 2^40, four products < 2^105, sum < 2^107
 *                                                                    -> exact in __int128
 *   in-plane incircle of coplanar points (hull facets), S . N with S = sum |u|^2 (v x w)
 *                components < 18 * 2^80 and N = (b - a) x (c - a) components < 2^41:
 *                < 108 * 2^120 < 2^127                                -> exact in __int128
 * so the exact paths can never overflow for accepted coordinates.
 *
 * insphere is first evaluated in double precision.  Its 2x2 minors and lifts are exact
 * there; every other monomial passes through at most 6 rounded operations, so the
 * computed value differs from the exact one by at most gamma_6 * permanent
 * (gamma_k = k eps / (1 - k eps), eps = 2^-53; Higham, "Accuracy and Stability of
 * Numerical Algorithms", 3.1).  We accept the double sign when |det| > 8 eps * perm
 * (perm evaluated in double too, which can only make it smaller by gamma_6) and
 * evaluate in integers otherwise.
 *
 * Queries (ownership, location, Sibson evaluation points) may be arbitrary doubles
 * with |q| <= 2^40; components below 2^-400 are flushed to 0, after which every
 * difference to a lattice point is a multiple of 2^-452 and no product formed by the
 * expansion arithmetic (Shewchuk 1997: Two-Sum, Two-Product, Grow-Expansion) can
 * underflow.  Their filters use error bounds derived the same way.
 *
 * Sign conventions:
 *   orient3d(a,b,c,d)   = det[b-a; c-a; d-a]: > 0 for a positively oriented
 *                         (right-handed) tetrahedron; 0 iff coplanar.
 *   insphere(a,b,c,d,e) > 0 iff e lies strictly inside the sphere through the
 *                         positively oriented tetrahedron a,b,c,d; 0 iff cospherical.
 *
 * Symbolic perturbation (vt3__insphere_sos, vt3__inf_conflict): the lift |p|^2 of every
 * site p is perturbed by eps^rank(p), the rank ordering sites lexicographically by
 * (x, y, z), a larger point getting a larger perturbation.  The perturbed determinant is
 * a polynomial in the eps whose coefficients are orientations; scanning the five points
 * in decreasing rank, the first non-zero coefficient decides (Edelsbrunner & Mücke 1990;
 * the scheme of Devillers & Teillaud 2011, "Perturbations for Delaunay and weighted
 * Delaunay 3D triangulations").  It depends only on positions, which makes the
 * tetrahedralisation canonical.
 */
#ifndef VT_DELAUNAY3_PREDICATES3_H
#define VT_DELAUNAY3_PREDICATES3_H

#include <float.h>
#include <math.h>
#include <stdint.h>

#define VT3__COORD_BITS 20
#define VT3__COORD_MAX ((int32_t)((1u << VT3__COORD_BITS) - 1u))

#define VT3__EPS (DBL_EPSILON / 2)

/* A lattice point. */
struct vt3__pt {
    int32_t x, y, z;
};

/* Exact orient3d of four lattice points (int64, see the bounds above). */
static inline int64_t vt3__orient3d_det(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c,
                                        struct vt3__pt d)
{
    int64_t bx = (int64_t)b.x - a.x, by = (int64_t)b.y - a.y, bz = (int64_t)b.z - a.z;
    int64_t cx = (int64_t)c.x - a.x, cy = (int64_t)c.y - a.y, cz = (int64_t)c.z - a.z;
    int64_t dx = (int64_t)d.x - a.x, dy = (int64_t)d.y - a.y, dz = (int64_t)d.z - a.z;
    return bx * (cy * dz - cz * dy) + by * (cz * dx - cx * dz) + bz * (cx * dy - cy * dx);
}

static inline int vt3__orient3d(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c,
                                struct vt3__pt d)
{
    int64_t det = vt3__orient3d_det(a, b, c, d);
    return (det > 0) - (det < 0);
}

/* Lexicographic order on (x, y, z): the key of the symbolic perturbation. */
static inline int vt3__pt_less(struct vt3__pt a, struct vt3__pt b)
{
    if (a.x != b.x)
        return a.x < b.x;
    if (a.y != b.y)
        return a.y < b.y;
    return a.z < b.z;
}

static inline int vt3__pt_eq(struct vt3__pt a, struct vt3__pt b)
{
    return a.x == b.x && a.y == b.y && a.z == b.z;
}

/*
 * The double-precision stage of insphere(a,b,c,d,e): +1 or -1 when decided, 2 when
 * the value is exactly 0 (cospherical: go straight to the perturbation,
 * vt3__insphere_sos_zero), 0 when undecided (then vt3__insphere / vt3__insphere_sos).
 * Inline: the cavity search runs it about 43 times per inserted site.  With e at the
 * origin the xy-minors and lifts are exact; the 3x3 minors and the final sum add 6
 * roundings per monomial, so |error| <= gamma_6 perm < 8 eps perm_computed (see above).
 * Below perm_computed = 2^52 every product and partial sum is an integer below 2^53 (a
 * monomial with a non-zero lift bounds its 3x3 minor; one with a zero lift is exactly
 * 0), so the value is exact - the common case on lattices, where it is often 0.
 */
/* The filter's verdict from the computed determinant and permanent: exact below 2^52
 * (2 = exactly zero), else its sign if clear of 8 eps perm, else 0 (undecided). */
static inline int vt3__filter_sign(double det, double perm)
{
    if (perm < 0x1p52)
        return det > 0 ? 1 : det < 0 ? -1 : 2;
    return det > 8.0 * VT3__EPS * perm ? 1 : -det > 8.0 * VT3__EPS * perm ? -1 : 0;
}

static inline int vt3__insphere_filter(const struct vt3__pt *a, const struct vt3__pt *b,
                                       const struct vt3__pt *c, const struct vt3__pt *d,
                                       struct vt3__pt e)
{
    double ex = e.x, ey = e.y, ez = e.z;
    double ax = a->x - ex, ay = a->y - ey, az = a->z - ez;
    double bx = b->x - ex, by = b->y - ey, bz = b->z - ez;
    double cx = c->x - ex, cy = c->y - ey, cz = c->z - ez;
    double dx = d->x - ex, dy = d->y - ey, dz = d->z - ez;
    double mab = ax * by - bx * ay, mac = ax * cy - cx * ay, mad = ax * dy - dx * ay;
    double mbc = bx * cy - cx * by, mbd = bx * dy - dx * by, mcd = cx * dy - dx * cy;
    double la = ax * ax + ay * ay + az * az, lb = bx * bx + by * by + bz * bz;
    double lc = cx * cx + cy * cy + cz * cz, ld = dx * dx + dy * dy + dz * dz;
    double dbcd = bz * mcd - cz * mbd + dz * mbc;
    double dacd = az * mcd - cz * mad + dz * mac;
    double dabd = az * mbd - bz * mad + dz * mab;
    double dabc = az * mbc - bz * mac + cz * mab;
    double det = (la * dbcd - lb * dacd) + (lc * dabd - ld * dabc);
    double aaz = fabs(az), abz = fabs(bz), acz = fabs(cz), adz = fabs(dz);
    double amab = fabs(mab), amac = fabs(mac), amad = fabs(mad);
    double ambc = fabs(mbc), ambd = fabs(mbd), amcd = fabs(mcd);
    double perm =
        (la * (abz * amcd + acz * ambd + adz * ambc) +
         lb * (aaz * amcd + acz * amad + adz * amac)) +
        (lc * (aaz * ambd + abz * amad + adz * amab) + ld * (aaz * ambc + abz * amac + acz * amab));
    return vt3__filter_sign(det, perm);
}

/*
 * The same filter for two tetrahedra at once, t0[4] and t1[4] against one e, one per
 * lane of a 2-wide vector (GCC / Clang vector extensions: SSE2 on x86-64, NEON on
 * arm64).  Lane-wise IEEE operations round exactly like the scalar ones, so the bound
 * is the same.  out[i] is +1, -1 or 0 (undecided) for tetrahedron i.
 */
#if defined(__GNUC__)
typedef double vt3__v2d __attribute__((vector_size(16)));
typedef long long vt3__v2i __attribute__((vector_size(16)));
static inline vt3__v2d vt3__v2abs(vt3__v2d x)
{
    const vt3__v2i m = { 0x7FFFFFFFFFFFFFFFll, 0x7FFFFFFFFFFFFFFFll };
    return (vt3__v2d)((vt3__v2i)x & m);
}
static inline void vt3__insphere_filter2(const struct vt3__pt *const *t0,
                                         const struct vt3__pt *const *t1, struct vt3__pt e,
                                         int out[2])
{
    const vt3__v2d ex = { e.x, e.x }, ey = { e.y, e.y }, ez = { e.z, e.z };
    vt3__v2d ax = { t0[0]->x, t1[0]->x }, ay = { t0[0]->y, t1[0]->y }, az = { t0[0]->z, t1[0]->z };
    vt3__v2d bx = { t0[1]->x, t1[1]->x }, by = { t0[1]->y, t1[1]->y }, bz = { t0[1]->z, t1[1]->z };
    vt3__v2d cx = { t0[2]->x, t1[2]->x }, cy = { t0[2]->y, t1[2]->y }, cz = { t0[2]->z, t1[2]->z };
    vt3__v2d dx = { t0[3]->x, t1[3]->x }, dy = { t0[3]->y, t1[3]->y }, dz = { t0[3]->z, t1[3]->z };
    vt3__v2d mab, mac, mad, mbc, mbd, mcd, la, lb, lc, ld, dbcd, dacd, dabd, dabc, det, perm;
    ax -= ex, ay -= ey, az -= ez, bx -= ex, by -= ey, bz -= ez;
    cx -= ex, cy -= ey, cz -= ez, dx -= ex, dy -= ey, dz -= ez;
    mab = ax * by - bx * ay, mac = ax * cy - cx * ay, mad = ax * dy - dx * ay;
    mbc = bx * cy - cx * by, mbd = bx * dy - dx * by, mcd = cx * dy - dx * cy;
    la = ax * ax + ay * ay + az * az, lb = bx * bx + by * by + bz * bz;
    lc = cx * cx + cy * cy + cz * cz, ld = dx * dx + dy * dy + dz * dz;
    dbcd = bz * mcd - cz * mbd + dz * mbc;
    dacd = az * mcd - cz * mad + dz * mac;
    dabd = az * mbd - bz * mad + dz * mab;
    dabc = az * mbc - bz * mac + cz * mab;
    det = (la * dbcd - lb * dacd) + (lc * dabd - ld * dabc);
    az = vt3__v2abs(az), bz = vt3__v2abs(bz), cz = vt3__v2abs(cz), dz = vt3__v2abs(dz);
    mab = vt3__v2abs(mab), mac = vt3__v2abs(mac), mad = vt3__v2abs(mad);
    mbc = vt3__v2abs(mbc), mbd = vt3__v2abs(mbd), mcd = vt3__v2abs(mcd);
    perm = (la * (bz * mcd + cz * mbd + dz * mbc) + lb * (az * mcd + cz * mad + dz * mac)) +
           (lc * (az * mbd + bz * mad + dz * mab) + ld * (az * mbc + bz * mac + cz * mab));
    out[0] = vt3__filter_sign(det[0], perm[0]);
    out[1] = vt3__filter_sign(det[1], perm[1]);
}
#else
static inline void vt3__insphere_filter2(const struct vt3__pt *const *t0,
                                         const struct vt3__pt *const *t1, struct vt3__pt e,
                                         int out[2])
{
    out[0] = vt3__insphere_filter(t0[0], t0[1], t0[2], t0[3], e);
    out[1] = vt3__insphere_filter(t1[0], t1[1], t1[2], t1[3], e);
}
#endif

/* Exact sign of insphere(a,b,c,d,e), no perturbation; a,b,c,d need not be oriented
 * (the sign then follows orient3d(a,b,c,d)). */
int vt3__insphere(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__pt d,
                  struct vt3__pt e);

/* The integer evaluation alone (the reference for the filter's tests). */
int vt3__insphere_exact(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__pt d,
                        struct vt3__pt e);

/* Perturbed insphere: requires orient3d(a,b,c,d) > 0 and e distinct from a..d.
 * Never returns 0; > 0 means e is in conflict with the tetrahedron. */
int vt3__insphere_sos(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__pt d,
                      struct vt3__pt e);

/* The same when insphere(a,b,c,d,e) is known to be exactly 0: the perturbation alone. */
int vt3__insphere_sos_zero(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__pt d,
                           struct vt3__pt e);

/* Exact sign of the in-plane incircle of coplanar a, b, c, p (a, b, c not collinear):
 * > 0 iff p is strictly inside the circle through a, b, c. */
int vt3__incircle_plane(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__pt p);

/*
 * Conflict of point p with the infinite tetrahedron over the hull triangle (a, b, c)
 * whose outer side is orient3d(a, b, c, .) > 0: p strictly outside the triangle's
 * plane, or coplanar and inside its circumcircle under the same perturbation (the 2-D
 * limit of the perturbed sphere; Devillers & Teillaud 2011, section 4).  p distinct
 * from a, b, c.  Returns 1 (conflict) or 0.
 */
int vt3__inf_conflict(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__pt p);

/* ---- queries with a double point q ------------------------------------------------ */

/* A query point. */
struct vt3__q {
    double x, y, z;
};

/* Validate and normalise a query: VT_E_NONFINITE for NaN/inf, VT_E_RANGE beyond
 * |q| = 2^40, else VT_OK with components below 2^-400 flushed to 0. */
int vt3__query_check(struct vt3__q *q);

int vt3__orient3d_q_exact(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__q q);
int vt3__insphere_q_exact(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__pt d,
                          struct vt3__q q);
int vt3__closer_q_exact(struct vt3__pt a, struct vt3__pt b, struct vt3__q q);

/* Exact orient3d(a, b, c, q).  The normal N = (b-a) x (c-a) is exact (< 2^41 per
 * component); each term N_k (q_k - a_k) passes through 4 roundings. */
static inline int vt3__orient3d_q(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c,
                                  struct vt3__q q)
{
    int64_t bx = (int64_t)b.x - a.x, by = (int64_t)b.y - a.y, bz = (int64_t)b.z - a.z;
    int64_t cx = (int64_t)c.x - a.x, cy = (int64_t)c.y - a.y, cz = (int64_t)c.z - a.z;
    double nx = (double)(by * cz - bz * cy), ny = (double)(bz * cx - bx * cz),
           nz = (double)(bx * cy - by * cx);
    double tx = nx * (q.x - a.x), ty = ny * (q.y - a.y), tz = nz * (q.z - a.z);
    double det = (tx + ty) + tz, bound = 8.0 * VT3__EPS * (fabs(tx) + fabs(ty) + fabs(tz));
    if (det > bound || -det > bound)
        return det > 0 ? 1 : -1;
    return vt3__orient3d_q_exact(a, b, c, q);
}

/* Exact sign of |q - a|^2 - |q - b|^2 (negative: q is closer to a). */
static inline int vt3__closer_q(struct vt3__pt a, struct vt3__pt b, struct vt3__q q)
{
    double k = (double)(((int64_t)a.x * a.x + (int64_t)a.y * a.y + (int64_t)a.z * a.z) -
                        ((int64_t)b.x * b.x + (int64_t)b.y * b.y + (int64_t)b.z * b.z));
    double tx = 2.0 * q.x * (double)(a.x - b.x), ty = 2.0 * q.y * (double)(a.y - b.y),
           tz = 2.0 * q.z * (double)(a.z - b.z);
    double diff = ((k - tx) - ty) - tz;
    double bound = 8.0 * VT3__EPS * (fabs(k) + fabs(tx) + fabs(ty) + fabs(tz));
    if (diff > bound || -diff > bound)
        return diff > 0 ? 1 : -1;
    return vt3__closer_q_exact(a, b, q);
}

/* Exact insphere(a, b, c, d, q) for a lattice tetrahedron (any orientation; the sign
 * follows orient3d(a,b,c,d)) and a double query q. */
int vt3__insphere_q(struct vt3__pt a, struct vt3__pt b, struct vt3__pt c, struct vt3__pt d,
                    struct vt3__q q);

#endif
