/* samples_internal.h - what the encoder may ask a sample set beyond the public API. */
#ifndef VT_INTERP_SAMPLES_INTERNAL_H
#define VT_INTERP_SAMPLES_INTERNAL_H

#include <stddef.h>

#include "voroterra/sibson.h"

/* Sample classes: strictly inside the hull or at a site (the 2-D interpolant), on a
 * hull edge (its 1-D limit), outside, no data. */
enum { VT__CLS_INSIDE = 0, VT__CLS_HULL = 1, VT__CLS_OUTSIDE = 2, VT__CLS_NODATA = 3 };
#define VT__CLS_MASK 3u

/* The per-sample owner and class arrays [n], for loops that read millions of them:
 * owned by S, fixed for its lifetime, current as of the last create or update.  A
 * sample's class is the low bits of its word: classes[k] & VT__CLS_MASK (the other
 * bits are the set's own). */
const uint32_t *vt__samples_owners(const vt_samples *S);
const uint16_t *vt__samples_classes(const vt_samples *S);

/* Grids: the change set of each later update is also handed out as it is found - the
 * samples strictly inside the new site's circumcircles and strictly inside the hull
 * (the interior part, in ascending order), row by row: hook(ctx, ks, n) after each
 * row with that row's samples (only for the duration of the call; ks may move).  The
 * other samples of the change set (on hull edges, at the new site, or all of it when
 * the hull grew) come from vt__samples_extras.  NULL: no hook. */
void vt__samples_set_row_hook(vt_samples *S, void (*hook)(void *ctx, const uint32_t *ks, size_t n),
                              void *ctx);

/* Grids: the samples of the last update's change set that no row hook saw, ascending
 * only within the parts they come from; [*n], valid until the next update. */
const uint32_t *vt__samples_extras(const vt_samples *S, size_t *n);

/* Between updates: the per-update lists (changes, moves, their sort scratch, the
 * extras) need room for about `keep` entries from now on; the pages past that are
 * given back (vt__release: capacities stay, nothing can fail).  The first update of
 * a hierarchy changes every sample, later ones a few. */
void vt__samples_release_scratch(vt_samples *S, size_t keep);

#endif
