/*
 * pool.c - parallel Sibson evaluation for the encoder's change sets.
 *
 * An insertion re-evaluates every sample inside its created circumcircles, thousands
 * at a time early on; those evaluations only read the triangulation and are
 * independent, so they split across cores.  Chunks are contiguous ranges of the
 * change list (ascending sample indices), which keeps each thread's walks short.
 * Because each value is a function of the site set and the query alone, the split
 * changes no bit of the result.  Small batches stay on the caller's thread: a
 * hand-off costs a few microseconds.  Three kinds of job: ranges split once
 * (vt__pool_run), a stream of blocks taken in turn whose results the caller digests in
 * order meanwhile (vt__pool_stream), and tasks the helpers run while the caller does
 * something else (vt__pool_launch / vt__pool_join: the encoder's feed).
 */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include "encoder/pool.h"
#include "voroterra/sibson.h"

#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <string.h>
#include <time.h>

#include "common/alloc.h"
#include "common/annotate.h"

#define MAX_THREADS 16
#define MIN_PER_THREAD 256 /* queries below which a helper is not worth waking */

struct job {
    vt__pool_fn fn;
    void *ctx;
    size_t begin, end;
    int status;
    int stream;                          /* take blocks of the pool's stream instead */
    void (*task)(void *ctx, unsigned w); /* or run this (vt__pool_launch) */
};

/* The job of vt__pool_stream, shared by its workers. */
struct stream {
    const size_t *cut;
    size_t nb;
    vt__pool_fn fn;
    void *ctx;
    atomic_size_t next; /* the next block nobody took */
    atomic_int failed;  /* the first failing status, 0 while none */
    atomic_uint *done;  /* [cap_done] block b finished when done[b] == stamp */
    size_t cap_done;
    unsigned stamp;
};

/* The Sibson batch of vt__pool_eval as a range function. */
struct sibson_batch {
    struct vt__pool *p;
    const struct vt__values *values;
    const double *xy;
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
    unsigned launched; /* helpers of a vt__pool_launch not yet joined */
    struct stream st;
    atomic_int busy;    /* a wait saw the machine busy (vt__pool_usable) */
    int64_t solo_until; /* ns: batches run on the caller alone until then, 0 = no */
    int64_t backoff;    /* ns: the next such while */
    unsigned quiet;     /* batches since the machine was last seen busy */
};

/* Run the stream's block b on this worker and publish it (release: the consumer
 * reads what fn wrote once it sees the stamp). */
static void stream_block(struct stream *s, unsigned worker, size_t b)
{
    int r = VT_OK, none = 0;
    if (atomic_load_explicit(&s->failed, memory_order_relaxed) == 0)
        r = s->fn(s->ctx, worker, s->cut[b], s->cut[b + 1]);
    if (r != VT_OK)
        atomic_compare_exchange_strong(&s->failed, &none, r);
    VT__HAPPENS_BEFORE(&s->done[b]);
    atomic_store_explicit(&s->done[b], s->stamp, memory_order_release);
}

/* A helper's share of a stream: blocks until none is left. */
static int stream_work(struct stream *s, unsigned worker)
{
    for (;;) {
        size_t b = atomic_fetch_add_explicit(&s->next, 1, memory_order_relaxed);
        if (b >= s->nb)
            return VT_OK;
        stream_block(s, worker, b);
    }
}

static int run_job(struct vt__pool *p, struct job *j, unsigned worker)
{
    if (j->task) {
        j->task(j->ctx, worker);
        return VT_OK;
    }
    if (j->stream)
        return stream_work(&p->st, worker);
    return j->fn(j->ctx, worker, j->begin, j->end);
}

static int sibson_range(void *ctx, unsigned worker, size_t begin, size_t end)
{
    struct sibson_batch *b = ctx;
    vt_sibson *sb = b->p->sb[worker];
    size_t i;
    for (i = begin; i < end; i++) {
        int r =
            b->values->d
                ? vt_sibson_value(sb, b->values->d, 1, b->xy[2 * i], b->xy[2 * i + 1], &b->out[i])
                : vt__sibson_value_src(sb, b->values, b->xy[2 * i], b->xy[2 * i + 1], &b->out[i]);
        if (r != VT_OK)
            return r;
    }
    return VT_OK;
}

/* Helpers spin this long for the next batch before they sleep: the encoder hands out
 * a batch per insertion, a few hundred microseconds apart, and waking a sleeping
 * thread costs tens of microseconds (more in a VM) - a large share of a batch. */
#define SPIN_NS 300000L

#define SPIN_TURNS 2048       /* about 40 us of pauses (18 ns each on the project machine) */
#define YIELD_BUSY_NS 50000L  /* a yield that took this long gave the CPU to another thread */
#define WAIT_BUSY_NS 1000000L /* a caller's wait this long: a helper waited for a CPU */
#define SOLO_MIN_NS 5000000L  /* the first while on one thread after the machine was busy */
#define SOLO_MAX_NS 1000000000L
#define QUIET_BATCHES 256 /* batches without a sign after which the while starts over */

static int64_t now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

/* A yield of the CPU; 1 if it was given away for long (other runnable threads). */
static int yield_busy(void)
{
    int64_t t = now_ns();
    sched_yield();
    return now_ns() - t > YIELD_BUSY_NS;
}

void vt__wait_turn(struct vt__pool *p, struct vt__wait *w)
{
    if (w->turns < SPIN_TURNS) {
        ++w->turns;
        vt__cpu_relax();
        return;
    }
    if (!w->caller) {
        sched_yield();
        return;
    }
    if (w->t0 == 0)
        w->t0 = now_ns();
    if (yield_busy() || now_ns() - w->t0 > WAIT_BUSY_NS)
        atomic_store_explicit(&p->busy, 1, memory_order_relaxed);
}

void vt__pool_note_busy(struct vt__pool *p)
{
    atomic_store_explicit(&p->busy, 1, memory_order_relaxed);
}

unsigned vt__pool_usable(struct vt__pool *p)
{
    int64_t t;
    if (p->nstarted == 0)
        return 1;
    if (atomic_exchange_explicit(&p->busy, 0, memory_order_relaxed)) {
        t = now_ns();
        if (p->backoff < SOLO_MIN_NS)
            p->backoff = SOLO_MIN_NS;
        p->solo_until = t + p->backoff;
        p->backoff = p->backoff < SOLO_MAX_NS / 2 ? 2 * p->backoff : SOLO_MAX_NS;
        p->quiet = 0;
        return 1;
    }
    if (p->solo_until) {
        if (now_ns() < p->solo_until)
            return 1;
        p->solo_until = 0; /* a batch with helpers again: it tells whether it is over */
    }
    if (++p->quiet >= QUIET_BATCHES)
        p->backoff = SOLO_MIN_NS, p->quiet = 0;
    return 1 + p->nstarted;
}

static long elapsed_ns(const struct timespec *t0)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (t.tv_sec - t0->tv_sec) * 1000000000L + (t.tv_nsec - t0->tv_nsec);
}

/* One turn of a spin that ends in a sleep: pauses, then yields of the CPU.  1 when
 * it is time to sleep instead: the budget is spent, or a yield gave the CPU away
 * for long - another thread needed it (perhaps the caller, placed on this CPU for a
 * moment), and spinning on would only take its time.  Not a sign of a busy machine
 * by itself: only the caller's waits decide that (vt__pool_usable). */
static int spin_turn(const struct timespec *t0, unsigned *turns)
{
    if (*turns < SPIN_TURNS) {
        ++*turns;
        vt__cpu_relax();
        return (*turns & 255) == 0 && elapsed_ns(t0) > SPIN_NS;
    }
    return yield_busy() || elapsed_ns(t0) > SPIN_NS;
}

/* Spin until *gen differs from seen or it is time to sleep; 1 if it changed. */
static int spin_for(struct vt__pool *p, unsigned long seen)
{
    struct timespec t0;
    unsigned turns = 0;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    while (atomic_load_explicit(&p->gen, memory_order_acquire) == seen)
        if (spin_turn(&t0, &turns))
            return 0;
    return 1;
}

/* Spin until *n is 0 or it is time to sleep (the caller waiting for its helpers). */
static void spin_until_zero(struct vt__pool *p)
{
    struct timespec t0;
    unsigned turns = 0;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    while (atomic_load_explicit(&p->pending, memory_order_acquire) != 0)
        if (spin_turn(&t0, &turns))
            return;
}

static void *helper_main(void *arg)
{
    struct helper *h = arg;
    struct vt__pool *p = h->p;
    unsigned long seen = 0;
    for (;;) {
        int take;
        spin_for(p, seen);
        pthread_mutex_lock(&p->mu);
        while (!p->quit && atomic_load(&p->gen) == seen)
            pthread_cond_wait(&p->go, &p->mu);
        if (p->quit) {
            pthread_mutex_unlock(&p->mu);
            return NULL;
        }
        seen = atomic_load(&p->gen);
        VT__HAPPENS_AFTER(&p->gen);
        take = h->k < p->active + 1; /* helper k serves job k when k <= active */
        pthread_mutex_unlock(&p->mu);
        if (!take)
            continue;
        p->jobs[h->k].status = run_job(p, &p->jobs[h->k], h->k);
        /* the last one out signals under mu: the caller tests pending under mu before
         * it sleeps, so the wake-up cannot fall between its test and its wait */
        VT__HAPPENS_BEFORE(&p->pending);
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
    vt__free(&al, p->st.done);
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
    atomic_init(&p->busy, 0);
    VT__ATOMIC_VARIABLE(&p->busy, sizeof p->busy);
    VT__ATOMIC_VARIABLE(&p->gen, sizeof p->gen);
    VT__ATOMIC_VARIABLE(&p->pending, sizeof p->pending);
    VT__ATOMIC_VARIABLE(&p->st.next, sizeof p->st.next);
    VT__ATOMIC_VARIABLE(&p->st.failed, sizeof p->st.failed);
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

/* Wake helpers 1..nh for the jobs set up in p->jobs (and p->st). */
static void start_helpers(struct vt__pool *p, unsigned nh)
{
    pthread_mutex_lock(&p->mu);
    p->active = nh;
    atomic_store(&p->pending, nh);
    VT__HAPPENS_BEFORE(&p->gen);
    atomic_fetch_add_explicit(&p->gen, 1, memory_order_release);
    pthread_cond_broadcast(&p->go);
    pthread_mutex_unlock(&p->mu);
}

/* Until every helper of the batch is done: spin a while, then sleep. */
static void wait_helpers(struct vt__pool *p)
{
    spin_until_zero(p);
    pthread_mutex_lock(&p->mu);
    while (atomic_load_explicit(&p->pending, memory_order_acquire))
        pthread_cond_wait(&p->done, &p->mu);
    pthread_mutex_unlock(&p->mu);
    VT__HAPPENS_AFTER(&p->pending);
}

int vt__pool_run(struct vt__pool *p, size_t n, size_t min_per_thread, vt__pool_fn fn, void *ctx)
{
    unsigned use = vt__pool_usable(p), k;
    size_t chunk;
    int r = VT_OK;
    while (use > 1 && n / use < min_per_thread)
        use--;
    chunk = (n + use - 1) / use;
    for (k = 0; k < use; k++) {
        struct job *j = &p->jobs[k];
        j->fn = fn, j->ctx = ctx, j->stream = 0, j->task = NULL;
        j->begin = k * chunk < n ? k * chunk : n;
        j->end = (k + 1) * chunk < n ? (k + 1) * chunk : n;
        j->status = VT_OK;
    }
    if (use > 1)
        start_helpers(p, use - 1);
    r = run_job(p, &p->jobs[0], 0);
    if (use > 1) {
        wait_helpers(p);
        for (k = 1; k < use && r == VT_OK; k++)
            r = p->jobs[k].status;
    }
    return r;
}

int vt__pool_stream(struct vt__pool *p, const size_t *cut, size_t nb, vt__pool_fn fn,
                    vt__pool_consume_fn consume, void (*before)(void *ctx), void *ctx)
{
    struct stream *s = &p->st;
    unsigned use = vt__pool_usable(p), k;
    struct vt__wait w = VT__WAIT_INIT(1);
    size_t c = 0;
    int r;
    if (nb < 2 || use == 1) { /* nothing to overlap: block, digest, block, ... */
        if (before)
            before(ctx);
        for (c = 0; c < nb; c++) {
            if ((r = fn(ctx, 0, cut[c], cut[c + 1])) != VT_OK)
                return r;
            consume(ctx, cut[c], cut[c + 1]);
        }
        return VT_OK;
    }
    if (nb > s->cap_done) {
        size_t old = s->cap_done, i;
        if ((r = vt__grow(&p->al, (void **)&s->done, &s->cap_done, nb, sizeof *s->done)) != VT_OK)
            return r;
        for (i = old; i < s->cap_done; i++)
            atomic_init(&s->done[i], 0);
        VT__ATOMIC_VARIABLE(s->done, s->cap_done * sizeof *s->done);
    }
    if (++s->stamp == 0) { /* wrap-around: no block may look finished */
        for (c = 0; c < s->cap_done; c++)
            atomic_store_explicit(&s->done[c], 0, memory_order_relaxed);
        s->stamp = 1, c = 0;
    }
    s->cut = cut, s->nb = nb, s->fn = fn, s->ctx = ctx;
    atomic_store_explicit(&s->next, 0, memory_order_relaxed);
    atomic_store_explicit(&s->failed, 0, memory_order_relaxed);
    if (use - 1 > nb - 1)
        use = (unsigned)nb; /* a helper per block beyond the caller's first, at most */
    for (k = 1; k < use; k++)
        p->jobs[k].stream = 1, p->jobs[k].task = NULL, p->jobs[k].status = VT_OK;
    start_helpers(p, use - 1); /* publishes the stream (release) */
    if (before)
        before(ctx);
    while (c < nb) {
        size_t b;
        if (atomic_load_explicit(&s->done[c], memory_order_acquire) == s->stamp) {
            VT__HAPPENS_AFTER(&s->done[c]);
            if (atomic_load_explicit(&s->failed, memory_order_relaxed) != 0)
                break;
            consume(ctx, cut[c], cut[c + 1]);
            c++;
            continue;
        }
        b = atomic_fetch_add_explicit(&s->next, 1, memory_order_relaxed);
        if (b < nb) {
            stream_block(s, 0, b);
            continue;
        }
        w = (struct vt__wait)VT__WAIT_INIT(1);
        while (atomic_load_explicit(&s->done[c], memory_order_acquire) != s->stamp)
            vt__wait_turn(p, &w); /* a helper is on block c: a few microseconds; then
                                     the next turn consumes it */
    }
    /* after a failure: no block is started any more; let the running ones end */
    atomic_store_explicit(&s->next, nb, memory_order_relaxed);
    wait_helpers(p);
    return atomic_load_explicit(&s->failed, memory_order_relaxed);
}

int vt__pool_eval(struct vt__pool *p, const struct vt__values *values, size_t n, const double *xy,
                  double *out)
{
    struct sibson_batch b;
    b.p = p, b.values = values, b.xy = xy, b.out = out;
    return vt__pool_run(p, n, MIN_PER_THREAD, sibson_range, &b);
}

unsigned vt__pool_launch(struct vt__pool *p, unsigned nh, void (*task)(void *ctx, unsigned worker),
                         void *ctx)
{
    unsigned k;
    if (nh > p->nstarted)
        nh = p->nstarted;
    p->launched = nh;
    if (nh == 0)
        return 0;
    for (k = 1; k <= nh; k++)
        p->jobs[k].task = task, p->jobs[k].ctx = ctx, p->jobs[k].stream = 0,
        p->jobs[k].status = VT_OK;
    start_helpers(p, nh);
    return nh;
}

void vt__pool_join(struct vt__pool *p)
{
    unsigned k;
    if (p->launched == 0)
        return;
    wait_helpers(p);
    for (k = 1; k <= p->launched; k++)
        p->jobs[k].task = NULL;
    p->launched = 0;
}
