/*
 * feed.h - a change set evaluated while it is still being found (internal).
 *
 * The grid change set of an insertion comes out of the sample set row by row
 * (samples.c); evaluating it (nn_raster.c) costs several times more per sample than
 * finding it.  A feed lets helper threads evaluate the first rows while the caller is
 * still finding the last ones: the producer appends rows and publishes them, workers
 * claim blocks of whole published rows in order, and the caller later digests the
 * finished blocks in that order.  Items never move once appended (the buffer holds
 * the largest change set, every sample), so a worker reads them without a lock.
 */
#ifndef VT_ENCODER_FEED_H
#define VT_ENCODER_FEED_H

#include <stddef.h>
#include <stdint.h>

#include "voroterra/status.h"

struct vt__feed;

/* A feed of at most cap items (sample indices of a grid w wide), in blocks of about
 * `block` items cut at row ends. */
int vt__feed_create(const struct vt_allocator *al, size_t cap, uint32_t w, size_t block,
                    struct vt__feed **out);
void vt__feed_destroy(struct vt__feed *f);

/* Producer (one thread): empty the feed for a new change set (no worker may be on the
 * previous one), append items in ascending order (the caller guarantees the room),
 * and say there are no more. */
void vt__feed_reset(struct vt__feed *f);
void vt__feed_append(struct vt__feed *f, const uint32_t *ks, size_t n);
void vt__feed_close(struct vt__feed *f);

/* Any thread: stop handing out blocks (claims return -1 from now on). */
void vt__feed_cancel(struct vt__feed *f);

/* Claim the next block: 1 and its index in *b (blocks are numbered in item order),
 * 0 when none is published yet (try again), -1 when none will come. */
int vt__feed_claim(struct vt__feed *f, size_t *b);

/* Block b's items [*begin, *end) of vt__feed_items; blocks claimed so far. */
void vt__feed_range(const struct vt__feed *f, size_t b, size_t *begin, size_t *end);
const uint32_t *vt__feed_items(const struct vt__feed *f);
size_t vt__feed_blocks(struct vt__feed *f);
size_t vt__feed_count(struct vt__feed *f); /* items appended so far */

/* The end of a block of ascending grid samples ks[start..n) (a grid w wide): the first
 * row end at or after start + block, or n when fewer remain.  Shared with the
 * encoder's batch blocks. */
size_t vt__rows_cut(const uint32_t *ks, size_t start, size_t n, uint32_t w, size_t block);

/* Block b is evaluated (its results visible to whoever sees it done). */
void vt__feed_done(struct vt__feed *f, size_t b);
int vt__feed_is_done(const struct vt__feed *f, size_t b);

#endif
