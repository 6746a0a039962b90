/*
 * test_pool.c - the encoder's thread pool: every item of a job is computed exactly
 * once whatever the thread count, the stream runs its prelude once before any
 * digest and hands its blocks to the consumer in ascending order, each once and only
 * after its results are complete, and a failing block stops the stream with its
 * status - also when batches switch between helpers and the caller alone (the
 * machine seen busy: vt__pool_usable).
 */
#define _POSIX_C_SOURCE 200809L /* nanosleep */
#include "encoder/pool.h"

#include <stdatomic.h>
#include <time.h>

#include "test_util.h"
#include "voroterra/delaunay.h"

#define MAXN 20000

struct job {
    long out[MAXN]; /* written by fn */
    atomic_int hits[MAXN];
    size_t consumed;      /* next item the consumer expects */
    size_t nconsume;      /* consume calls */
    int bad_order;        /* a block out of order or incomplete */
    size_t fail_at;       /* the block start at which fn fails (MAXN: never) */
    size_t consumed_fail; /* items of the failing block that were consumed */
    size_t nbefore;       /* calls of before() */
};

static long item(size_t i)
{
    return (long)(i * 2654435761u % 1000003u);
}

static int fn(void *ctx, unsigned worker, size_t begin, size_t end)
{
    struct job *j = ctx;
    size_t i;
    (void)worker;
    if (begin == j->fail_at)
        return VT_E_NOMEM;
    for (i = begin; i < end; i++) {
        volatile long spin = 0; /* some work, so that threads interleave */
        while (spin < (long)(i % 7) * 20)
            spin++;
        j->out[i] = item(i);
        atomic_fetch_add(&j->hits[i], 1);
    }
    return VT_OK;
}

static void consume(void *ctx, size_t begin, size_t end)
{
    struct job *j = ctx;
    size_t i;
    if (begin != j->consumed)
        j->bad_order = 1;
    for (i = begin; i < end; i++)
        if (j->out[i] != item(i))
            j->bad_order = 1;
    if (begin == j->fail_at)
        j->consumed_fail += end - begin;
    j->consumed = end;
    j->nconsume++;
}

static void before(void *ctx)
{
    struct job *j = ctx;
    if (j->consumed != 0 || j->nconsume != 0 || j->nbefore != 0)
        j->bad_order = 1;
    j->nbefore++;
}

static void reset(struct job *j, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        j->out[i] = -1, atomic_store(&j->hits[i], 0);
    j->consumed = j->nconsume = 0, j->bad_order = 0, j->fail_at = MAXN, j->consumed_fail = 0;
    j->nbefore = 0;
}

static struct job J;

int main(void)
{
    vt_delaunay *dt = NULL;
    unsigned threads[] = { 1, 2, 3, 5 };
    uint64_t seed = 7;
    size_t ti;
    CHECK(vt_delaunay_create(0, NULL, &dt) == VT_OK, "delaunay");
    for (ti = 0; ti < sizeof threads / sizeof *threads; ti++) {
        struct vt__pool *p = NULL;
        int rep;
        CHECK(vt__pool_create(dt, threads[ti], NULL, &p) == VT_OK, "pool of %u", threads[ti]);
        CHECK(vt__pool_threads(p) >= 1 && vt__pool_threads(p) <= threads[ti], "threads");
        {
            /* busy: the next batch runs alone; once the while is over (at most a
             * second, and no batch runs meanwhile whose waits could see the machine
             * busy again), helpers again */
            struct timespec ts = { 0, 20000000 };
            int tries = 0;
            vt__pool_note_busy(p);
            CHECK(vt__pool_usable(p) == 1, "usable right after the machine was busy");
            while (vt__pool_usable(p) != vt__pool_threads(p) && ++tries < 150)
                nanosleep(&ts, NULL);
            CHECK(tries < 150, "helpers still unused 3 s after the machine was busy");
        }
        for (rep = 0; rep < 60; rep++) {
            size_t cut[MAXN + 1], nb = 0, n = 0, i, bad = 0;
            int r;
            /* blocks of random sizes, some empty, some of one item */
            size_t want = rep < 3 ? (size_t)rep : 1 + (size_t)t_randint(&seed, 400);
            cut[0] = 0;
            while (nb < want) {
                size_t len = (size_t)t_randint(&seed, rep % 4 == 0 ? 3 : 60);
                if (n + len > MAXN)
                    break;
                n += len, cut[++nb] = n;
            }
            if (rep % 5 == 2) /* the batches of this rep alone, or a few of them */
                vt__pool_note_busy(p);
            reset(&J, n);
            r = vt__pool_stream(p, cut, nb, fn, consume, before, &J);
            CHECK(r == VT_OK, "stream status %d", r);
            CHECK(!J.bad_order, "blocks consumed in order and complete (%zu blocks)", nb);
            CHECK(J.consumed == n && J.nconsume == nb, "all %zu blocks consumed: %zu", nb,
                  J.nconsume);
            CHECK(J.nbefore == 1, "before() ran %zu times, once before any digest", J.nbefore);
            for (i = 0; i < n; i++)
                bad += atomic_load(&J.hits[i]) != 1;
            CHECK(bad == 0, "%zu of %zu items not computed exactly once", bad, n);

            /* a failing block: its status comes back, it is never consumed, and
             * nothing after it is consumed either */
            if (nb >= 2) {
                size_t fb = 1 + (size_t)t_randint(&seed, (int32_t)nb - 1);
                while (fb < nb && cut[fb] == cut[fb + 1])
                    fb++; /* an empty block has no item to fail on */
                if (fb < nb) {
                    reset(&J, n);
                    J.fail_at = cut[fb];
                    r = vt__pool_stream(p, cut, nb, fn, consume, before, &J);
                    CHECK(r == VT_E_NOMEM, "failing stream status %d", r);
                    CHECK(J.consumed_fail == 0 && J.consumed <= cut[fb],
                          "consumed up to %zu, failing block at %zu", J.consumed, cut[fb]);
                    CHECK(!J.bad_order, "order before the failure");
                }
            }

            /* the plain range job: [0, n) covered exactly once */
            reset(&J, n);
            r = vt__pool_run(p, n, 1 + (size_t)t_randint(&seed, 50), fn, &J);
            CHECK(r == VT_OK, "run status %d", r);
            for (i = 0, bad = 0; i < n; i++)
                bad += atomic_load(&J.hits[i]) != 1 || J.out[i] != item(i);
            CHECK(bad == 0, "run: %zu of %zu items not computed exactly once", bad, n);
        }
        vt__pool_destroy(p);
    }
    vt_delaunay_destroy(dt);
    return t_report("test_pool");
}
