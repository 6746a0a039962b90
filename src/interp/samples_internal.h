/* samples_internal.h - what the encoder may ask a sample set beyond the public API. */
#ifndef VT_INTERP_SAMPLES_INTERNAL_H
#define VT_INTERP_SAMPLES_INTERNAL_H

#include <stddef.h>

#include "voroterra/sibson.h"

/* Is sample k valid and strictly inside the hull (its value the 2-D interpolant, not
 * the 1-D limit along a hull edge)?  As of the last create or update. */
int vt__samples_interior(const vt_samples *S, size_t k);

#endif
