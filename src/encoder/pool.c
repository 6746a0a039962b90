/*
 * pool.c - parallel Sibson evaluation for the encoder's change sets.
 *
 * An insertion re-evaluates every sample inside its created circumcircles, thousands
 * at a time early on; those evaluations only read the triangulation and are
 * independent, so they split across cores.  Chunks are contiguous ranges of the
 * change list (ascending sample indices), which keeps each thread's walks short.
 * Because each value is a function of the site set and the query alone, the split
 * changes no bit of the result.  Small batches stay on the caller's thread: a
 * hand-off costs a few microseconds.
 */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include "encoder/pool.h"
#include "voroterra/sibson.h"

#include <pthread.h>
#include <stdatomic.h>
#include <string.h>
#include <time.h>

#include "common/alloc.h"

#define MAX_THREADS 16
#define MIN_PER_THREAD 256 /* queries below which a helper is not worth waking */

struct job {
    vt__pool_fn fn;
    void *ctx;
    size_t begin, end;
    int status;
};

/* The Sibson batch of vt__pool_eval as a range function. */
struct sibson_batch {
    struct vt__pool *p;
    const double *values, *xy;
    double *out;
};

struct vt__pool;

struct helper {
    struct vt__pool *p;
    unsigned k;
};

struct vt__pool {
    struct vt_allocator al;
    unsigned n, nstarted; /* threads including the caller's; helpers running */
    vt_sibson *sb[MAX_THREADS];
    pthread_t th[MAX_THREADS];
    struct helper hl[MAX_THREADS];
    struct job jobs[MAX_THREADS];
    pthread_mutex_t mu;
    pthread_cond_t go, done;
    atomic_ulong gen;    /* bumped per batch (under mu, read without it while spinning) */
    unsigned active;     /* helpers taking part in this batch */
    atomic_uint pending; /* of those, still working (read without mu while spinning) */
    int quit;
};

static int run_job(struct job *j, unsigned worker)
{
    return j->fn(j->ctx, worker, j->begin, j->end);
}

static int sibson_range(void *ctx, unsigned worker, size_t begin, size_t end)
{
    struct sibson_batch *b = ctx;
    vt_sibson *sb = b->p->sb[worker];
    size_t i;
    for (i = begin; i < end; i++) {
        int r = vt_sibson_value(sb, b->values, 1, b->xy[2 * i], b->xy[2 * i + 1], &b->out[i]);
        if (r != VT_OK)
            return r;
    }
    return VT_OK;
}

/* Helpers spin this long for the next batch before they sleep: the encoder hands out
 * a batch per insertion, a few hundred microseconds apart, and waking a sleeping
 * thread costs tens of microseconds (more in a VM) - a large share of a batch. */
#define SPIN_NS 300000L

static long elapsed_ns(const struct timespec *t0)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (t.tv_sec - t0->tv_sec) * 1000000000L + (t.tv_nsec - t0->tv_nsec);
}

/* Spin until *gen differs from seen or the budget is spent; 1 if it changed. */
static int spin_for(atomic_ulong *gen, unsigned long seen)
{
    struct timespec t0;
    unsigned i = 0;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (;;) {
        if (atomic_load_explicit(gen, memory_order_acquire) != seen)
            return 1;
        if ((++i & 255) == 0 && elapsed_ns(&t0) > SPIN_NS)
            return 0;
    }
}

/* Spin until *n is 0 or the budget is spent (the caller waiting for its helpers). */
static void spin_until_zero(atomic_uint *n)
{
    struct timespec t0;
    unsigned i = 0;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    while (atomic_load_explicit(n, memory_order_acquire) != 0)
        if ((++i & 255) == 0 && elapsed_ns(&t0) > SPIN_NS)
            return;
}

static void *helper_main(void *arg)
{
    struct helper *h = arg;
    struct vt__pool *p = h->p;
    unsigned long seen = 0;
    for (;;) {
        int take;
        spin_for(&p->gen, seen);
        pthread_mutex_lock(&p->mu);
        while (!p->quit && atomic_load(&p->gen) == seen)
            pthread_cond_wait(&p->go, &p->mu);
        if (p->quit) {
            pthread_mutex_unlock(&p->mu);
            return NULL;
        }
        seen = atomic_load(&p->gen);
        take = h->k < p->active + 1; /* helper k serves job k when k <= active */
        pthread_mutex_unlock(&p->mu);
        if (!take)
            continue;
        p->jobs[h->k].status = run_job(&p->jobs[h->k], h->k);
        /* the last one out signals under mu: the caller tests pending under mu before
         * it sleeps, so the wake-up cannot fall between its test and its wait */
        if (atomic_fetch_sub_explicit(&p->pending, 1, memory_order_acq_rel) == 1) {
            pthread_mutex_lock(&p->mu);
            pthread_cond_signal(&p->done);
            pthread_mutex_unlock(&p->mu);
        }
    }
}

void vt__pool_destroy(struct vt__pool *p)
{
    unsigned k;
    struct vt_allocator al;
    if (!p)
        return;
    if (p->nstarted) {
        pthread_mutex_lock(&p->mu);
        p->quit = 1;
        pthread_cond_broadcast(&p->go);
        pthread_mutex_unlock(&p->mu);
        for (k = 1; k <= p->nstarted; k++)
            pthread_join(p->th[k], NULL);
    }
    for (k = 0; k < p->n; k++)
        vt_sibson_destroy(p->sb[k]);
    pthread_mutex_destroy(&p->mu);
    pthread_cond_destroy(&p->go);
    pthread_cond_destroy(&p->done);
    al = p->al;
    vt__free(&al, p);
}

int vt__pool_create(const vt_delaunay *dt, unsigned nthreads, const struct vt_allocator *alloc,
                    struct vt__pool **out)
{
    struct vt_allocator al;
    struct vt__pool *p;
    unsigned k;
    int r;
    *out = NULL;
    if (nthreads < 1)
        nthreads = 1;
    if (nthreads > MAX_THREADS)
        nthreads = MAX_THREADS;
    vt__allocator_init(&al, alloc);
    p = vt__alloc(&al, sizeof *p);
    if (!p)
        return VT_E_NOMEM;
    memset(p, 0, sizeof *p);
    atomic_init(&p->gen, 0);
    atomic_init(&p->pending, 0);
    p->al = al;
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->go, NULL);
    pthread_cond_init(&p->done, NULL);
    for (k = 0; k < nthreads; k++) {
        if ((r = vt_sibson_create(dt, &al, &p->sb[k])) != VT_OK) {
            vt__pool_destroy(p);
            return r;
        }
        p->n = k + 1;
    }
    for (k = 1; k < nthreads; k++) {
        p->hl[k].p = p, p->hl[k].k = k;
        if (pthread_create(&p->th[k], NULL, helper_main, &p->hl[k]) != 0)
            break; /* fewer helpers: still correct, just slower */
        p->nstarted = k;
    }
    *out = p;
    return VT_OK;
}

unsigned vt__pool_threads(const struct vt__pool *p)
{
    return 1 + p->nstarted;
}

int vt__pool_run(struct vt__pool *p, size_t n, size_t min_per_thread, vt__pool_fn fn, void *ctx)
{
    unsigned use = 1 + p->nstarted, k;
    size_t chunk;
    int r = VT_OK;
    while (use > 1 && n / use < min_per_thread)
        use--;
    chunk = (n + use - 1) / use;
    for (k = 0; k < use; k++) {
        struct job *j = &p->jobs[k];
        j->fn = fn, j->ctx = ctx;
        j->begin = k * chunk < n ? k * chunk : n;
        j->end = (k + 1) * chunk < n ? (k + 1) * chunk : n;
        j->status = VT_OK;
    }
    if (use > 1) {
        pthread_mutex_lock(&p->mu);
        p->active = use - 1;
        atomic_store(&p->pending, use - 1);
        atomic_fetch_add_explicit(&p->gen, 1, memory_order_release);
        pthread_cond_broadcast(&p->go);
        pthread_mutex_unlock(&p->mu);
    }
    r = run_job(&p->jobs[0], 0);
    if (use > 1) {
        spin_until_zero(&p->pending);
        pthread_mutex_lock(&p->mu);
        while (atomic_load_explicit(&p->pending, memory_order_acquire))
            pthread_cond_wait(&p->done, &p->mu);
        pthread_mutex_unlock(&p->mu);
        for (k = 1; k < use && r == VT_OK; k++)
            r = p->jobs[k].status;
    }
    return r;
}

int vt__pool_eval(struct vt__pool *p, const double *values, size_t n, const double *xy, double *out)
{
    struct sibson_batch b;
    b.p = p, b.values = values, b.xy = xy, b.out = out;
    return vt__pool_run(p, n, MIN_PER_THREAD, sibson_range, &b);
}
