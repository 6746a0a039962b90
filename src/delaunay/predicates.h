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

/* Exact orient2d(a, b, q) for lattice a, b and a double query q. */
int vt__orient2d_q(struct vt__pt a, struct vt__pt b, double qx, double qy);

/* Exact incircle(a, b, c, q) for a lattice triangle and a double query q. */
int vt__incircle_q(struct vt__pt a, struct vt__pt b, struct vt__pt c, double qx, double qy);

/* Exact sign of |q - a|^2 - |q - b|^2 (negative: q is closer to a). */
int vt__closer_q(struct vt__pt a, struct vt__pt b, double qx, double qy);

/* Statistics of how often the exact paths ran (for benchmarks and tests only;
 * per-thread counters are not worth it, so they are approximate under threads). */
struct vt__pred_stats {
    unsigned long long incircle_exact, incircle_sos, query_exact;
};
void vt__pred_stats_get(struct vt__pred_stats *out);

#endif
