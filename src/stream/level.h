/*
 * level.h - the level code shared by the encoder and the decoder.
 *
 * One function codes a level in both directions: the encoder calls it with the
 * level's sites and an encoding range coder, the decoder with a decoding one, and
 * every modelling decision (split odds, predictions, contexts) is made by the same
 * lines of code on the same state.  The state is what a decoder holds after the
 * previous levels: the triangulation of the sites so far, their quantised heights,
 * the grid's availability (cells that are neither sites nor no-data) and the
 * adaptive models, which carry over from level to level.
 */
#ifndef VT_STREAM_LEVEL_H
#define VT_STREAM_LEVEL_H

#include <stddef.h>
#include <stdint.h>

#include "common/alloc.h"
#include "stream/rangecoder.h"
#include "voroterra/delaunay.h"
#include "voroterra/sibson.h"

/* Either side of a range coder: exactly one of e, d is set. */
struct vt__coder {
    struct vt__rc_enc *e;
    struct vt__rc_dec *d;
};

/* A site of a level: position (grids: column and row; scattered: lattice point) and
 * quantised height k (z^ = k * q). */
struct vt__site {
    int32_t x, y;
    int32_t k;
};

#define VT__POS_CTX 24 /* count-split models, by bit length of the count */
#define VT__VAL_CTX 24 /* residual models, by bit length of the recent mean |residual| */

struct vt__level_state {
    struct vt_allocator al;
    int grid;
    uint32_t w, h;    /* grids */
    uint32_t sx, sy;  /* grids: cell (c, r) is lattice point (c*sx, r*sy); scattered: 1 */
    int32_t box[4];   /* lattice bounding box xmin, ymin, xmax, ymax */
    double q;         /* value step */
    uint8_t *blocked; /* grids [w*h]: 1 = no-data or already a site */
    uint32_t *sat;    /* grids [(w+1)*(h+1)]: summed-area table of available cells */

    vt_delaunay *dt;
    vt_sibson *sb;
    double *vals;           /* [sites] z^ per site id */
    struct vt__site *sites; /* [sites] in stream order (ids are the same order) */
    size_t nsites, cap;

    struct vt__rc_uint_model pos[VT__POS_CTX], val[VT__VAL_CTX];
    struct vt__rc_uint_model hull_n, hull_x, hull_y, hull_dx, hull_dy, hull_k, hull_dk;
    uint32_t avg; /* 16 x running mean of |residual| */
    char msg[160];
};

/* valid: grids, the no-data mask [w*h] (1 = data) or NULL when none; copied.
 * expected: the number of sites the stream will hold (sizes the arrays once). */
int vt__level_init(struct vt__level_state *L, const struct vt_allocator *al, int grid, uint32_t w,
                   uint32_t h, uint32_t sx, uint32_t sy, const int32_t box[4], double q,
                   const uint8_t *valid, size_t expected);
void vt__level_free(struct vt__level_state *L);

/*
 * Code level `level` with n new sites.  Encoding: s[n] are the sites (the first
 * `hull` of them, for level 0, the convex hull's vertices in any order); they are
 * reordered into stream order.  Decoding: s[n] receives them.  *pos_bits, *val_bits
 * (encoding, may be NULL) receive the cost of the positions and of the values.
 * The sites are inserted into L.
 * @return VT_OK, VT_E_NOMEM, VT_E_CORRUPT (decoding: impossible data; L->msg says
 *         what), VT_E_CHECK (encoding: a site outside the hull / a duplicate).
 */
int vt__level_code(struct vt__level_state *L, struct vt__coder *c, size_t level, size_t n,
                   size_t hull, struct vt__site *s, double *pos_bits, double *val_bits);

/* The no-data mask of a w x h grid as alternating run lengths (data first), coded both
 * ways like vt__level_code.  valid [w*h]: encoding IN, decoding OUT (1 = data); nodata
 * the number of zeros.  @return VT_OK, VT_E_CORRUPT (decoding: runs do not add up). */
int vt__mask_code(struct vt__coder *c, uint32_t w, uint32_t h, uint8_t *valid, uint64_t nodata);

#endif
