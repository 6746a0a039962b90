/*
 * predicates.h - exact geometric predicates on the integer site lattice (internal).
 *
 * Sites live on an integer lattice: every coordinate is an integer in
 * [0, VT_COORD_MAX] = [0, 2^30 - 1].  Bit bounds, for |d| <= 2^30 - 1 (any difference
 * of two coordinates):
 *   orient2d  : two products < 2^60, difference < 2^61            -> exact in int64
 *   incircle  : 2x2 minors < 2^61, lifts |d|^2 < 2^61, three
 *               products < 2^122 each, sum < 2^124                 -> exact in __int128
 * so the exact fallbacks below can never overflow for accepted coordinates.
 *
 * Queries (Sibson evaluation points, ownership queries) may be arbitrary doubles.
 * Predicates that involve a query point use a floating-point filter and fall back to
 * exact floating-point expansion arithmetic (Shewchuk 1997, "Adaptive precision
 * floating-point arithmetic and fast robust geometric predicates": Two-Sum,
 * Two-Product, Grow-Expansion).  They are exact provided no intermediate underflows,
 * which vt__query_coord() guarantees by flushing |q| < 2^-400 to 0 (every other
 * finite double in range is a multiple of 2^-452, so every product is a multiple of
 * 2^-904 > 2^-1074).
 *
 * Sign conventions (Shewchuk's):
 *   orient2d(a,b,c)   > 0  iff a,b,c are in counter-clockwise order; 0 iff collinear.
 *   incircle(a,b,c,d) > 0  iff d lies strictly inside the circle through the CCW
 *                          triangle a,b,c; 0 iff cocircular.
 *
 * Symbolic perturbation (vt__incircle_sos): the lift z = x^2 + y^2 of every site p is
 * perturbed by eps^rank(p), where the rank orders sites lexicographically by (x, y)
 * and a larger (x, y) gets a larger perturbation.  For four distinct cocircular sites
 * no three are collinear, so the perturbed sign is decided by the largest site alone
 * (see predicates.c).  The perturbation depends only on lattice positions, never on
 * insertion order or memory, which makes the Delaunay triangulation canonical.
 */
#ifndef VT_DELAUNAY_PREDICATES_H
#define VT_DELAUNAY_PREDICATES_H

#include <float.h>
#include <math.h>
#include <stdint.h>

#define VT__COORD_BITS 30
#define VT__COORD_MAX ((int32_t)((1u << VT__COORD_BITS) - 1u))

/* A lattice point. */
struct vt__pt {
    int32_t x, y;
};

/* Exact orientation of three lattice points: sign of the doubled signed area. */
static inline int vt__orient2d_i(struct vt__pt a, struct vt__pt b, struct vt__pt c)
{
    int64_t det =
        ((int64_t)a.x - c.x) * ((int64_t)b.y - c.y) - ((int64_t)a.y - c.y) * ((int64_t)b.x - c.x);
    return (det > 0) - (det < 0);
}

/* Lexicographic order on (x, y): the key of the symbolic perturbation. */
static inline int vt__pt_less(struct vt__pt a, struct vt__pt b)
{
    return a.x < b.x || (a.x == b.x && a.y < b.y);
}

static inline int vt__pt_eq(struct vt__pt a, struct vt__pt b)
{
    return a.x == b.x && a.y == b.y;
}

/* Exact sign of incircle(a,b,c,d) (no perturbation). */
int vt__incircle_i(struct vt__pt a, struct vt__pt b, struct vt__pt c, struct vt__pt d);

/* Perturbed incircle: requires a,b,c CCW (orient2d > 0) and d distinct from them.
 * Never returns 0.  > 0 means d is in conflict with triangle abc. */
int vt__incircle_sos(struct vt__pt a, struct vt__pt b, struct vt__pt c, struct vt__pt d);

/* Normalise a query coordinate: flushes |v| < 2^-400 to 0 (see above).  The caller
 * has already rejected non-finite values. */
double vt__query_coord(double v);

/* Validate and normalise a query point: VT_E_NONFINITE for NaN/inf, VT_E_RANGE beyond
 * |q| = 2^40 (where the exactness argument of the expansion arithmetic stops), else
 * VT_OK with both coordinates passed through vt__query_coord. */
int vt__query_check(double *x, double *y);

/*
 * Predicates with a double query q.  The floating-point filters are inline (they run
 * millions of times per second in interpolation); only undecided cases call the
 * exact expansion arithmetic of predicates.c.  The error bounds are Shewchuk's
 * ccwerrboundA / iccerrboundA; like everything in the project they assume plain IEEE
 * double arithmetic without fused multiply-add (-ffp-contract=off, set globally).
 */
#define VT__EPS (DBL_EPSILON / 2)
#define VT__CCW_BOUND ((3.0 + 16.0 * VT__EPS) * VT__EPS)
#define VT__ICC_BOUND ((10.0 + 96.0 * VT__EPS) * VT__EPS)

int vt__orient2d_q_exact(struct vt__pt a, struct vt__pt b, double qx, double qy);
int vt__incircle_q_exact(struct vt__pt a, struct vt__pt b, struct vt__pt c, double qx, double qy);
int vt__closer_q_exact(struct vt__pt a, struct vt__pt b, double qx, double qy);

/* Exact orient2d(a, b, q) for lattice a, b and a double query q. */
static inline int vt__orient2d_q(struct vt__pt a, struct vt__pt b, double qx, double qy)
{
    double bx = (double)b.x - a.x, by = (double)b.y - a.y; /* exact: |.| < 2^31 */
    double l = bx * (qy - a.y), r = by * (qx - a.x);
    double det = l - r, bound = VT__CCW_BOUND * (fabs(l) + fabs(r));
    if (det > bound || -det > bound)
        return det > 0 ? 1 : -1;
    return vt__orient2d_q_exact(a, b, qx, qy);
}

/* Shewchuk's incircle in double from the differences to the fourth point, and its
 * permanent (the same sum of absolute values) for the error bound. */
static inline double vt__incircle_approx(double adx, double ady, double bdx, double bdy, double cdx,
                                         double cdy, double *perm)
{
    double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
    double cdxady = cdx * ady, adxcdy = adx * cdy;
    double adxbdy = adx * bdy, bdxady = bdx * ady;
    double alift = adx * adx + ady * ady;
    double blift = bdx * bdx + bdy * bdy;
    double clift = cdx * cdx + cdy * cdy;
    *perm = (fabs(bdxcdy) + fabs(cdxbdy)) * alift + (fabs(cdxady) + fabs(adxcdy)) * blift +
            (fabs(adxbdy) + fabs(bdxady)) * clift;
    return alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady);
}

/* Exact incircle(a, b, c, q) for a lattice triangle and a double query q. */
static inline int vt__incircle_q(struct vt__pt a, struct vt__pt b, struct vt__pt c, double qx,
                                 double qy)
{
    double perm, det = vt__incircle_approx(a.x - qx, a.y - qy, b.x - qx, b.y - qy, c.x - qx,
                                           c.y - qy, &perm);
    double bound = VT__ICC_BOUND * perm;
    if (det > bound || -det > bound)
        return det > 0 ? 1 : -1;
    return vt__incircle_q_exact(a, b, c, qx, qy);
}

/* Exact sign of |q - a|^2 - |q - b|^2 (negative: q is closer to a). */
static inline int vt__closer_q(struct vt__pt a, struct vt__pt b, double qx, double qy)
{
    double ax = qx - a.x, ay = qy - a.y, bx = qx - b.x, by = qy - b.y;
    double da = ax * ax + ay * ay, db = bx * bx + by * by;
    double diff = da - db, bound = 10.0 * VT__EPS * (da + db);
    if (diff > bound || -diff > bound)
        return diff > 0 ? 1 : -1;
    return vt__closer_q_exact(a, b, qx, qy);
}

#endif
