/* pool.h - evaluate Sibson values of many queries on several threads (internal). */
#ifndef VT_ENCODER_POOL_H
#define VT_ENCODER_POOL_H

#include <stddef.h>
#include <stdint.h>

#include "interp/values.h"
#include "voroterra/delaunay.h"
#include "voroterra/status.h"

struct vt__pool;

/* A pool of nthreads - 1 helper threads (nthreads >= 1; 1 = no threads), each with
 * its own Sibson evaluator on dt.  dt must not change during vt__pool_eval. */
int vt__pool_create(const vt_delaunay *dt, unsigned nthreads, const struct vt_allocator *al,
                    struct vt__pool **out);
void vt__pool_destroy(struct vt__pool *p);

/* out[i] = Sibson value at (xy[2i], xy[2i+1]) over the site values (values.h), i < n.  The caller's
 * thread takes the first chunk, the helpers the others; every value is canonical, so
 * the result does not depend on the split.  Returns the first failing status. */
int vt__pool_eval(struct vt__pool *p, const struct vt__values *values, size_t n, const double *xy,
                  double *out);

/* Threads of the pool, the caller's included (workers are numbered 0 .. that - 1). */
unsigned vt__pool_threads(const struct vt__pool *p);

/* The threads the next batch should use: vt__pool_threads, or 1 for a while after the
 * machine was seen busy - more runnable threads than CPUs (other work), where a
 * batch's caller waits for helpers that wait for a CPU, and one thread is faster
 * (Crater Lake to 1000 tiles next to one busy process: 0.21 s on one thread, 0.30 s
 * on two).  Seen busy: a wait of the caller for a helper lasting over a millisecond,
 * or a yield of the caller's CPU that took 50 microseconds.  The while doubles (5 ms to 1 s)
 * as long as it recurs.  vt__pool_run and vt__pool_stream apply it themselves;
 * callers of vt__pool_launch ask first.  Results never depend on it. */
unsigned vt__pool_usable(struct vt__pool *p);
/* Count the machine as seen busy now (what the waits do; for tests). */
void vt__pool_note_busy(struct vt__pool *p);

/* Split [0, n) into one contiguous range per thread (fewer when a range would hold
 * less than min_per_thread) and call fn(ctx, worker, begin, end) on each, the
 * caller's thread taking worker 0 and the first range.  fn must not depend on the
 * split for its results.  Returns the first failing status. */
typedef int (*vt__pool_fn)(void *ctx, unsigned worker, size_t begin, size_t end);
int vt__pool_run(struct vt__pool *p, size_t n, size_t min_per_thread, vt__pool_fn fn, void *ctx);

/* Blocks b = [cut[b], cut[b + 1]) of a job, b < nb, in the order of b: every thread
 * takes the next untaken block and calls fn(ctx, worker, begin, end) on it, and the
 * caller's thread - between blocks of its own - hands each finished block to
 * consume(ctx, begin, end), in ascending order, each once.  So the caller digests
 * results while the helpers still compute (the serial digest no longer waits for the
 * whole job).  before(ctx), if not NULL, runs on the caller's thread once the
 * helpers have started and before anything is consumed (serial work that the first
 * blocks' evaluation can hide).  fn must not depend on which worker runs a block.  After a failing fn
 * no further block is started or consumed; returns the first failing status. */
typedef void (*vt__pool_consume_fn)(void *ctx, size_t begin, size_t end);
int vt__pool_stream(struct vt__pool *p, const size_t *cut, size_t nb, vt__pool_fn fn,
                    vt__pool_consume_fn consume, void (*before)(void *ctx), void *ctx);

/* Run task(ctx, worker) on helpers 1..nh (at most the pool's threads - 1) and return
 * at once: the caller does its own share meanwhile, then vt__pool_join waits for
 * them (it must, before the pool's next job).  Returns the helpers started. */
unsigned vt__pool_launch(struct vt__pool *p, unsigned nh, void (*task)(void *ctx, unsigned worker),
                         void *ctx);
void vt__pool_join(struct vt__pool *p);

/* A wait for another thread's progress, one vt__wait_turn per poll: a pause for the
 * first turns (tens of microseconds), a yield of the CPU at each turn after that.
 * With more runnable threads than CPUs - other work on the machine - the thread
 * waited for may be waiting for this one's CPU: a pure spin burnt whole time slices
 * (Crater Lake to 1000 tiles 0.13 s alone, 0.5-1.8 s next to one busy process).  The
 * waits tell the pool when the machine is busy (vt__pool_usable).  caller: the
 * thread that started the batch (only its long waits are a sign: a helper may
 * legitimately wait for the caller's serial work). */
struct vt__wait {
    unsigned turns;
    int caller;
    int64_t t0; /* ns, the first yield */
};
#define VT__WAIT_INIT(caller)                                                                      \
    {                                                                                              \
        0, (caller), 0                                                                             \
    }
void vt__wait_turn(struct vt__pool *p, struct vt__wait *w);

/* Pause between polls of a flag another thread is about to set (x86: the pause
 * instruction, which also leaves a sibling hyperthread its share of the core). */
static inline void vt__cpu_relax(void)
{
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
}

#endif
