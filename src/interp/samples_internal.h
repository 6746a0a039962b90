/* samples_internal.h - what the encoder may ask a sample set beyond the public API. */
#ifndef VT_INTERP_SAMPLES_INTERNAL_H
#define VT_INTERP_SAMPLES_INTERNAL_H

#include <stddef.h>

#include "voroterra/sibson.h"

/* Sample classes: strictly inside the hull or at a site (the 2-D interpolant), on a
 * hull edge (its 1-D limit), outside, no data. */
enum { VT__CLS_INSIDE = 0, VT__CLS_HULL = 1, VT__CLS_OUTSIDE = 2, VT__CLS_NODATA = 3 };

/* The per-sample owner and class arrays [n], for loops that read millions of them:
 * owned by S, fixed for its lifetime, current as of the last create or update. */
const uint32_t *vt__samples_owners(const vt_samples *S);
const uint8_t *vt__samples_classes(const vt_samples *S);

#endif
