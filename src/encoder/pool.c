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
#include "encoder/pool.h"
#include "voroterra/sibson.h"

#include <pthread.h>
#include <string.h>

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
    unsigned long gen; /* bumped per batch */
    unsigned active;   /* helpers taking part in this batch */
    unsigned pending;  /* of those, still working */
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

static void *helper_main(void *arg)
{
    struct helper *h = arg;
    struct vt__pool *p = h->p;
    unsigned long seen = 0;
    for (;;) {
        int take;
        pthread_mutex_lock(&p->mu);
        while (!p->quit && p->gen == seen)
            pthread_cond_wait(&p->go, &p->mu);
        if (p->quit) {
            pthread_mutex_unlock(&p->mu);
            return NULL;
        }
        seen = p->gen;
        take = h->k < p->active + 1; /* helper k serves job k when k <= active */
        pthread_mutex_unlock(&p->mu);
        if (!take)
            continue;
        p->jobs[h->k].status = run_job(&p->jobs[h->k], h->k);
        pthread_mutex_lock(&p->mu);
        if (--p->pending == 0)
            pthread_cond_signal(&p->done);
        pthread_mutex_unlock(&p->mu);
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
        p->pending = use - 1;
        p->gen++;
        pthread_cond_broadcast(&p->go);
        pthread_mutex_unlock(&p->mu);
    }
    r = run_job(&p->jobs[0], 0);
    if (use > 1) {
        pthread_mutex_lock(&p->mu);
        while (p->pending)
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
