/*
 * vt_bench.c - the benchmark driver, build/bin/vt-bench (never run by ctest).
 *
 *   vt-bench delaunay [--reps N] [--n N] [--grid W] [--case NAME]
 *
 * Prints one JSON line per case: {"bench","case","n","seconds" (median),
 * "min_seconds","runs","peak_rss_mb","struct_bytes_per_site", ...}, preceded by a
 * "meta" line with machine, compiler, flags and commit.  Every repetition runs in a
 * freshly exec'ed child process so that peak_rss_mb is that repetition's own
 * high-water mark (it includes the input arrays the case needs).  Inputs are pure functions of
 * (case, n, seed).
 */
#define _GNU_SOURCE
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "voroterra.h"
#include "voroterra/io.h"
#include "vt_datagen.h"
#include "bench.h"

#ifndef VT_BENCH_COMMIT
#define VT_BENCH_COMMIT "unknown"
#endif
#ifndef VT_BENCH_FLAGS
#define VT_BENCH_FLAGS "unknown"
#endif

double vt_bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static uint64_t splitmix(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

struct result {
    double seconds;
    long maxrss_kb;
    double struct_bytes; /* delaunay: bytes per site; sibson: checksum of the values */
    double count;        /* delaunay: finite triangles; sibson: sites */
    int status;
};

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* ---- delaunay cases ----------------------------------------------------------------- */

struct dcase {
    const char *name;
    size_t n;
    int32_t *xy;    /* [2n] */
    uint32_t *hint; /* [n] for the incremental case */
    int incremental;
};

static int run_delaunay(const struct dcase *c, struct result *res)
{
    vt_delaunay *dt;
    double t0, t1;
    size_t i;
    int r = vt_delaunay_create(c->n, NULL, &dt);
    if (r != VT_OK)
        return r;
    t0 = vt_bench_now();
    if (c->incremental) {
        for (i = 0; i < c->n && r == VT_OK; i++)
            r = vt_delaunay_insert(dt, c->xy[2 * i], c->xy[2 * i + 1], c->hint[i], NULL);
    } else {
        r = vt_delaunay_insert_batch(dt, c->n, c->xy, NULL, NULL);
    }
    t1 = vt_bench_now();
    res->seconds = t1 - t0;
    res->struct_bytes = (double)vt_delaunay_memory(dt) / (double)c->n;
    res->count = (double)vt_delaunay_triangle_count(dt);
    if (r == VT_OK && vt_delaunay_triangle_count(dt) + 2 < c->n)
        r = VT_E_CHECK;
    vt_delaunay_destroy(dt);
    return r;
}

/* Hints for the encoder's access pattern: the nearest current site of each point at
 * the time it is inserted.  Found once, untimed, with a coarse bucket grid giving a
 * nearby site as the start of an exact nearest-site query. */
static int compute_hints(struct dcase *c, int32_t extent)
{
    const int G = 1024;
    uint32_t *bucket = malloc((size_t)G * G * sizeof *bucket);
    vt_delaunay *dt;
    size_t i;
    int r;
    if (!bucket)
        return VT_E_NOMEM;
    for (i = 0; i < (size_t)G * G; i++)
        bucket[i] = VT_NO_SITE;
    r = vt_delaunay_create(c->n, NULL, &dt);
    for (i = 0; i < c->n && r == VT_OK; i++) {
        int32_t x = c->xy[2 * i], y = c->xy[2 * i + 1];
        int bx = (int)((int64_t)x * G / ((int64_t)extent + 1));
        int by = (int)((int64_t)y * G / ((int64_t)extent + 1));
        uint32_t start = VT_NO_SITE, id;
        int rad;
        for (rad = 0; rad < G && start == VT_NO_SITE; rad++) {
            int dx, dy;
            for (dy = -rad; dy <= rad && start == VT_NO_SITE; dy++)
                for (dx = -rad; dx <= rad && start == VT_NO_SITE; dx++) {
                    int X = bx + dx, Y = by + dy;
                    if ((dx == -rad || dx == rad || dy == -rad || dy == rad) && X >= 0 && Y >= 0 &&
                        X < G && Y < G)
                        start = bucket[(size_t)Y * G + X];
                }
        }
        c->hint[i] = VT_NO_SITE;
        if (vt_delaunay_is_2d(dt) && start != VT_NO_SITE)
            vt_delaunay_nearest(dt, x, y, start, &c->hint[i]);
        else
            c->hint[i] = start;
        r = vt_delaunay_insert(dt, x, y, c->hint[i], &id);
        bucket[(size_t)by * G + bx] = id;
    }
    vt_delaunay_destroy(dt);
    free(bucket);
    return r;
}

/* Each repetition runs in a freshly exec'ed copy of this program which reads the case
 * from a file (untimed): its peak RSS is then the case's own (input arrays plus the
 * library's structures), not inherited from the parent. */
static int write_case(const char *path, const struct dcase *c)
{
    FILE *f = fopen(path, "wb");
    uint64_t hdr[2];
    int ok;
    if (!f)
        return 0;
    hdr[0] = c->n, hdr[1] = (uint64_t)c->incremental;
    ok =
        fwrite(hdr, sizeof hdr, 1, f) == 1 && fwrite(c->xy, sizeof *c->xy, 2 * c->n, f) == 2 * c->n;
    if (ok && c->incremental)
        ok = fwrite(c->hint, sizeof *c->hint, c->n, f) == c->n;
    return fclose(f) == 0 && ok;
}

static int child_main(const char *path)
{
    FILE *f = fopen(path, "rb");
    uint64_t hdr[2];
    struct dcase c;
    struct result res;
    struct rusage ru;
    memset(&c, 0, sizeof c);
    memset(&res, 0, sizeof res);
    if (!f || fread(hdr, sizeof hdr, 1, f) != 1)
        return 2;
    c.n = (size_t)hdr[0], c.incremental = (int)hdr[1];
    c.xy = malloc(2 * c.n * sizeof *c.xy);
    c.hint = c.incremental ? malloc(c.n * sizeof *c.hint) : NULL;
    if (!c.xy || fread(c.xy, sizeof *c.xy, 2 * c.n, f) != 2 * c.n ||
        (c.incremental && (!c.hint || fread(c.hint, sizeof *c.hint, c.n, f) != c.n)))
        return 2;
    fclose(f);
    res.status = run_delaunay(&c, &res);
    getrusage(RUSAGE_SELF, &ru);
    printf("%.9f %ld %.17g %.17g %d\n", res.seconds, ru.ru_maxrss, res.struct_bytes, res.count,
           res.status);
    return 0;
}

/* Run `reps` repetitions of `args` (an exec'ed vt-bench --child... command line),
 * each in its own process; print one JSON line. */
int vt_bench_measure_args(const char *bench, const char *name, size_t n, char *const *args,
                          int reps)
{
    double secs[64], count = 0, extra = 0;
    long rss = 0;
    int k, nok = 0;
    if (reps > 64)
        reps = 64;
    for (k = 0; k < reps; k++) {
        int fd[2];
        pid_t pid;
        struct result res;
        FILE *in;
        memset(&res, 0, sizeof res);
        res.status = -100;
        if (pipe(fd) != 0)
            return 1;
        fflush(stdout);
        pid = fork();
        if (pid == 0) {
            close(fd[0]);
            dup2(fd[1], 1);
            execv("/proc/self/exe", args);
            _exit(127);
        }
        close(fd[1]);
        in = fdopen(fd[0], "r");
        if (!in || fscanf(in, "%lf %ld %lf %lf %d", &res.seconds, &res.maxrss_kb, &res.struct_bytes,
                          &res.count, &res.status) != 5)
            res.status = -100;
        if (in)
            fclose(in);
        waitpid(pid, NULL, 0);
        if (res.status != VT_OK) {
            fprintf(stderr, "vt-bench: case %s failed: %s\n", name, vt_strerror(res.status));
            return 1;
        }
        secs[nok++] = res.seconds;
        if (res.maxrss_kb > rss)
            rss = res.maxrss_kb;
        extra = res.struct_bytes;
        count = res.count;
    }
    {
        double sorted[64];
        int i;
        memcpy(sorted, secs, (size_t)nok * sizeof *secs);
        qsort(sorted, (size_t)nok, sizeof *sorted, cmp_double);
        printf("{\"bench\":\"%s\",\"case\":\"%s\",\"n\":%zu,\"seconds\":%.4f,"
               "\"min_seconds\":%.4f,\"peak_rss_mb\":%.1f,",
               bench, name, n, sorted[nok / 2], sorted[0], (double)rss / 1024.0);
        if (!strcmp(bench, "delaunay"))
            printf("\"peak_rss_bytes_per_site\":%.1f,\"struct_bytes_per_site\":%.1f,"
                   "\"triangles\":%.0f,",
                   (double)rss * 1024.0 / (double)n, extra, count);
        else if (!strcmp(bench, "encode"))
            printf("\"tiles\":%.0f,\"l2_pct\":%.6g,\"peak_rss_bytes_per_sample\":%.1f,", count,
                   extra, (double)rss * 1024.0 / (double)n);
        else
            printf("\"sites\":%.0f,\"checksum\":%.17g,", count, extra);
        printf("\"reps\":%d,\"runs\":[", nok);
        for (i = 0; i < nok; i++)
            printf("%s%.4f", i ? "," : "", secs[i]);
        printf("]}\n");
    }
    return 0;
}

/* Delaunay cases go through a file so that the child's RSS is its own. */
static int measure(const char *bench, const struct dcase *c, int reps)
{
    char path[] = "/tmp/vt-bench-XXXXXX";
    char *args[] = { "vt-bench", "--child", path, NULL };
    int tfd = mkstemp(path), rc;
    if (tfd < 0 || (close(tfd), !write_case(path, c))) {
        fprintf(stderr, "vt-bench: cannot write the case file %s\n", path);
        return 1;
    }
    rc = vt_bench_measure_args(bench, c->name, c->n, args, reps);
    unlink(path);
    return rc;
}

/* ---- sibson cases ------------------------------------------------------------------ */

/*
 *   random        10^5 uniform random sites (+ the 4 corners of their square), 10^6
 *                 queries on a 1000 x 1000 raster inside it, in raster order;
 *   grid          317 x 317 sites on the integer lattice, 10^6 queries on the 0.25-step
 *                 lattice (on sites, on edges, at the circumcentres of cocircular cells);
 *   random-order  the `random` queries in a random order.
 * Timed: the evaluation only (vt_sibson_value per query); site values are a smooth
 * function of position.
 */
#define SIBSON_EXT (1 << 24)

/* The site value of every Sibson case: a ramp plus a small bounded ripple. */
static double sibson_z(int32_t x, int32_t y)
{
    return 100.0 * (double)x / SIBSON_EXT + 0.001 * (double)(x % 97) * (double)(y % 89);
}

/* The inputs of a Sibson case (a pure function of its name); returns 0 if unknown. */
static int sibson_inputs(const char *name, int32_t **pxy, size_t *pns, double **pq, size_t *pnq)
{
    int grid = !strcmp(name, "grid"), shuffled = !strcmp(name, "random-order");
    size_t ns, i, nq = 1000000;
    int32_t *xy;
    double *q;
    uint64_t seed = 7;
    const int32_t ext = SIBSON_EXT;

    if (!grid && !shuffled && strcmp(name, "random"))
        return 0;
    ns = grid ? 317 * 317 : 100000 + 4;
    xy = malloc(2 * ns * sizeof *xy);
    q = malloc(2 * nq * sizeof *q);
    if (!xy || !q)
        return 0;
    if (grid) {
        for (i = 0; i < ns; i++)
            xy[2 * i] = (int32_t)(i % 317), xy[2 * i + 1] = (int32_t)(i / 317);
        for (i = 0; i < nq; i++)
            q[2 * i] = 20 + 0.25 * (double)(i % 1000),
                  q[2 * i + 1] = 20 + 0.25 * (double)(i / 1000);
    } else {
        for (i = 0; i < ns - 4; i++) {
            xy[2 * i] = (int32_t)(splitmix(&seed) % ext);
            xy[2 * i + 1] = (int32_t)(splitmix(&seed) % ext);
        }
        xy[2 * i] = 0, xy[2 * i + 1] = 0, i++;
        xy[2 * i] = ext - 1, xy[2 * i + 1] = 0, i++;
        xy[2 * i] = ext - 1, xy[2 * i + 1] = ext - 1, i++;
        xy[2 * i] = 0, xy[2 * i + 1] = ext - 1;
        for (i = 0; i < nq; i++) {
            q[2 * i] = (0.5 + (double)(i % 1000)) * (ext - 1) / 1000.0;
            q[2 * i + 1] = (0.5 + (double)(i / 1000)) * (ext - 1) / 1000.0;
        }
        if (shuffled)
            for (i = nq; i > 1; i--) {
                size_t j = (size_t)(splitmix(&seed) % i);
                double tx = q[2 * (i - 1)], ty = q[2 * (i - 1) + 1];
                q[2 * (i - 1)] = q[2 * j], q[2 * (i - 1) + 1] = q[2 * j + 1];
                q[2 * j] = tx, q[2 * j + 1] = ty;
            }
    }
    *pxy = xy, *pns = ns, *pq = q, *pnq = nq;
    return 1;
}

/* --dump DIR: write each case's sites (x y z) and queries (x y) as raw little-endian
 * float64 records - the peer kit's formats - so that peers_sibson.sh gives other tools
 * exactly our inputs: DIR/CASE.xyz and DIR/CASE_q.xy. */
static int sibson_dump(const char *dir)
{
    const char *cases[3] = { "random", "grid", "random-order" };
    int k;
    for (k = 0; k < 3; k++) {
        int32_t *xy;
        double *q;
        size_t ns, nq, i;
        char path[4096];
        FILE *f;
        int ok;
        if (!sibson_inputs(cases[k], &xy, &ns, &q, &nq))
            return 2;
        snprintf(path, sizeof path, "%s/%s.xyz", dir, cases[k]);
        ok = (f = fopen(path, "wb")) != NULL;
        for (i = 0; ok && i < ns; i++) {
            double r[3] = { xy[2 * i], xy[2 * i + 1], sibson_z(xy[2 * i], xy[2 * i + 1]) };
            ok = fwrite(r, sizeof r, 1, f) == 1;
        }
        ok = f && fclose(f) == 0 && ok;
        snprintf(path, sizeof path, "%s/%s_q.xy", dir, cases[k]);
        ok = ok && (f = fopen(path, "wb")) != NULL;
        ok = ok && fwrite(q, 2 * sizeof *q, nq, f) == nq;
        ok = ok && fclose(f) == 0;
        free(xy), free(q);
        if (!ok) {
            fprintf(stderr, "vt-bench: cannot write %s\n", path);
            return 2;
        }
    }
    return 0;
}

static int sibson_child(const char *name)
{
    vt_delaunay *dt;
    vt_sibson *sb;
    size_t ns, i, nq;
    int32_t *xy;
    double *q, *val, sum = 0, t0 = 0, t1 = 0;
    struct rusage ru;
    int r = VT_OK;

    if (!sibson_inputs(name, &xy, &ns, &q, &nq))
        return 2;
    if ((r = vt_delaunay_create(ns, NULL, &dt)) != VT_OK ||
        (r = vt_delaunay_insert_batch(dt, ns, xy, NULL, NULL)) != VT_OK)
        goto out;
    ns = vt_delaunay_site_count(dt);
    val = malloc(ns * sizeof *val);
    for (i = 0; i < ns; i++) {
        int32_t x, y;
        vt_delaunay_site(dt, (uint32_t)i, &x, &y);
        val[i] = sibson_z(x, y);
    }
    if ((r = vt_sibson_create(dt, NULL, &sb)) != VT_OK)
        goto out;
    t0 = vt_bench_now();
    for (i = 0; i < nq && r == VT_OK; i++) {
        double v;
        r = vt_sibson_value(sb, val, 1, q[2 * i], q[2 * i + 1], &v);
        sum += v;
    }
    t1 = vt_bench_now();
    vt_sibson_destroy(sb);
    free(val);
out:
    getrusage(RUSAGE_SELF, &ru);
    printf("%.9f %ld %.17g %.17g %d\n", t1 - t0, ru.ru_maxrss, sum, (double)ns, r);
    vt_delaunay_destroy(dt);
    free(xy), free(q);
    return 0;
}

static int bench_sibson(int argc, char **argv)
{
    const char *cases[3] = { "random", "grid", "random-order" };
    const char *only = NULL;
    int reps = 5, a, k, rc = 0;
    for (a = 0; a < argc; a++) {
        if (!strcmp(argv[a], "--reps") && a + 1 < argc)
            reps = atoi(argv[++a]);
        else if (!strcmp(argv[a], "--case") && a + 1 < argc)
            only = argv[++a];
        else if (!strcmp(argv[a], "--dump") && a + 1 < argc)
            return sibson_dump(argv[++a]);
        else {
            fprintf(stderr, "vt-bench sibson: unknown option '%s'\n", argv[a]);
            return 1;
        }
    }
    if (reps < 3) {
        fprintf(stderr, "vt-bench: --reps must be at least 3 (medians)\n");
        return 1;
    }
    for (k = 0; k < 3; k++) {
        char *args[] = { "vt-bench", "--child-sibson", (char *)cases[k], NULL };
        if (only && strcmp(only, cases[k]))
            continue;
        rc |= vt_bench_measure_args("sibson", cases[k], 1000000, args, reps);
    }
    return rc;
}

/* ---- encode cases -------------------------------------------------------------------
 *   crater-1000   ../shared/data/crater (336 x 459) to 1000 tiles
 *   crater-zero   the same until every error is zero
 *   crater-stream the CLI's default job on it, streamed: heights on the data's own step,
 *                 refined until every error is within half of it (lossless), the
 *                 refinement state freed (vt_hierarchy_trim), the stream encoded - the
 *                 whole job's time and peak memory, as `voroterra compress` has them
 *                 without its libraries (and with its fixed mmap threshold)
 *   westus-100    ../shared/data/westus (1024 x 1024) to 1:100 (10486 tiles)
 *   scale-K       a data-gen fBm grid of 2^K samples (K = 16..22) to 1:100
 * Timed: creation (L0, initial evaluation) plus the run.  The input grid is freed
 * once the hierarchy holds its own copy, as `voroterra compress` frees it: the peak is
 * the encoder's, not the encoder's plus a second copy the caller no longer needs.  The
 * reported "extra" is the final E2 in percent; "count" the number of tiles. */
static int encode_child(const char *name, const char *datadir)
{
    struct vt_grid g;
    struct vt_hierarchy_params prm;
    struct vt_hierarchy_info info;
    vt_hierarchy *h = NULL;
    struct rusage ru;
    char path[4096], err[256];
    double t0, t1 = 0;
    int r;
    memset(&g, 0, sizeof g);
    vt_hierarchy_params_default(&prm);
    if (!strncmp(name, "scale-", 6)) {
        int k = atoi(name + 6);
        struct vt_datagen_field f;
        if (k < 10 || k > 24)
            return 2;
        g.w = 1u << ((k + 1) / 2), g.h = 1u << (k / 2);
        g.z = malloc((size_t)g.w * g.h * sizeof *g.z);
        vt_datagen_field_default(VT_DATAGEN_FBM, &f);
        if (!g.z || vt_datagen_grid(&f, g.w, g.h, g.z) != VT_OK)
            return 2;
        prm.max_tiles = (size_t)g.w * g.h / 100;
    } else {
        const char *set = !strncmp(name, "crater", 6) ? "crater" : "westus";
        snprintf(path, sizeof path, "%s/%s/%s.f32", datadir, set, set);
        if ((r = vt_io_read_f32(path, 0, 0, &g, err, sizeof err)) != VT_OK) {
            fprintf(stderr, "vt-bench: %s\n", err);
            return 2;
        }
        if (!strcmp(name, "crater-stream")) {
#if defined(__GLIBC__)
            mallopt(M_MMAP_THRESHOLD, 128 * 1024); /* as the CLI (src/cli/main.c) */
#endif
            prm.quant_step = vt_stream_default_quant(g.z, NULL, (size_t)g.w * g.h);
            prm.max_err_pct = vt_bench_half_step_pct(&g, prm.quant_step);
        } else if (!strcmp(name, "crater-1000"))
            prm.max_tiles = 1000;
        else if (!strcmp(name, "westus-100"))
            prm.max_tiles = (size_t)g.w * g.h / 100;
        else if (strcmp(name, "crater-zero"))
            return 2;
    }
    t0 = vt_bench_now();
    r = vt_hierarchy_create_grid(g.z, g.w, g.h, &prm, NULL, &h);
    vt_io_grid_free(&g); /* (the scale cases' malloc'ed grid too) */
    if (r == VT_OK)
        r = vt_hierarchy_run(h, NULL, NULL);
    if (r == VT_OK && !strcmp(name, "crater-stream")) {
        struct vt_stream_geometry geo = { 0, 0, 1, 1, -100, "crater", NULL };
        uint8_t *out = NULL;
        size_t len = 0;
        vt_hierarchy_trim(h);
        r = vt_stream_encode(h, &geo, NULL, &out, &len, NULL);
        free(out);
    }
    t1 = vt_bench_now();
    vt_hierarchy_info(h, &info);
    getrusage(RUSAGE_SELF, &ru);
    printf("%.9f %ld %.17g %.17g %d\n", t1 - t0, ru.ru_maxrss, info.l2_pct, (double)info.tiles, r);
    vt_hierarchy_destroy(h);
    return 0;
}

static int bench_encode(int argc, char **argv)
{
    const char *cases[] = { "crater-1000", "crater-zero", "crater-stream", "westus-100",
                            "scale-16",    "scale-17",    "scale-18",      "scale-19",
                            "scale-20",    "scale-21",    "scale-22" };
    const char *only = NULL, *data = "../shared/data";
    int reps = 3, a, k, rc = 0;
    char dir[4096];
    for (a = 0; a < argc; a++) {
        if (!strcmp(argv[a], "--reps") && a + 1 < argc)
            reps = atoi(argv[++a]);
        else if (!strcmp(argv[a], "--case") && a + 1 < argc)
            only = argv[++a];
        else if (!strcmp(argv[a], "--data") && a + 1 < argc)
            data = argv[++a];
        else {
            fprintf(stderr, "vt-bench encode: unknown option '%s'\n", argv[a]);
            return 1;
        }
    }
    if (reps < 3) {
        fprintf(stderr, "vt-bench: --reps must be at least 3 (medians)\n");
        return 1;
    }
    snprintf(dir, sizeof dir, "%s", data);
    for (k = 0; k < (int)(sizeof cases / sizeof *cases); k++) {
        char *args[] = { "vt-bench", "--child-encode", (char *)cases[k], dir, NULL };
        size_t n = 0;
        if (only && strcmp(only, cases[k]) &&
            !(!strcmp(only, "scaling") && !strncmp(cases[k], "scale-", 6)))
            continue;
        if (!strncmp(cases[k], "scale-", 6))
            n = (size_t)1 << atoi(cases[k] + 6);
        else if (!strncmp(cases[k], "crater", 6))
            n = 336 * 459;
        else
            n = 1024 * 1024;
        if (strncmp(cases[k], "scale-", 6)) {
            char probe[4200];
            FILE *f;
            snprintf(probe, sizeof probe, "%s/%s/%s.f32", dir,
                     !strncmp(cases[k], "crater", 6) ? "crater" : "westus",
                     !strncmp(cases[k], "crater", 6) ? "crater" : "westus");
            if (!(f = fopen(probe, "rb"))) {
                fprintf(stderr, "vt-bench encode: skipping %s: %s not found (use --data DIR)\n",
                        cases[k], probe);
                continue;
            }
            fclose(f);
        }
        rc |= vt_bench_measure_args("encode", cases[k], n, args, reps);
    }
    return rc;
}

/* The commit of the source tree, asked at run time ("+dirty" with local changes);
 * falls back to the one seen when CMake configured. */
static void source_commit(char *out, size_t cap)
{
#ifdef VT_BENCH_SRCDIR
    char cmd[4096];
    FILE *p;
    snprintf(cmd, sizeof cmd,
             "git -C '%s' rev-parse --short HEAD 2>/dev/null && "
             "git -C '%s' status --porcelain --untracked-files=no 2>/dev/null | head -1",
             VT_BENCH_SRCDIR, VT_BENCH_SRCDIR);
    p = popen(cmd, "r");
    if (p) {
        char line[256], dirty[256];
        if (fgets(line, sizeof line, p)) {
            line[strcspn(line, "\n")] = 0;
            snprintf(out, cap, "%s%s", line, fgets(dirty, sizeof dirty, p) ? "+dirty" : "");
            pclose(p);
            return;
        }
        pclose(p);
    }
#endif
    snprintf(out, cap, "%s", VT_BENCH_COMMIT);
}

void vt_bench_print_meta(void)
{
    char commit[300];
    struct utsname u;
    char model[256] = "unknown";
    FILE *f = fopen("/proc/cpuinfo", "r");
    if (f) {
        char line[512];
        while (fgets(line, sizeof line, f))
            if (strncmp(line, "model name", 10) == 0) {
                char *p = strchr(line, ':');
                if (p) {
                    snprintf(model, sizeof model, "%s", p + 2);
                    model[strcspn(model, "\n")] = 0;
                }
                break;
            }
        fclose(f);
    }
    uname(&u);
    source_commit(commit, sizeof commit);
    printf("{\"bench\":\"meta\",\"cpu\":\"%s\",\"cores\":%ld,\"kernel\":\"%s %s\","
           "\"compiler\":\"%s\",\"flags\":\"%s\",\"commit\":\"%s\",\"version\":\"%s\"}\n",
           model, sysconf(_SC_NPROCESSORS_ONLN), u.sysname, u.release,
#ifdef __clang__
           "clang " __clang_version__,
#elif defined(__GNUC__)
           "gcc " __VERSION__,
#else
           "unknown",
#endif
           VT_BENCH_FLAGS, commit, vt_version_string());
}

static int bench_delaunay(int argc, char **argv)
{
    size_t n = 1000000, gw = 1000, i;
    int reps = 5, a;
    const char *only = NULL;
    struct dcase c;
    uint64_t seed = 1;
    const int32_t extent = VT_COORD_MAX;
    int rc = 0;

    for (a = 0; a < argc; a++) {
        if (!strcmp(argv[a], "--reps") && a + 1 < argc)
            reps = atoi(argv[++a]);
        else if (!strcmp(argv[a], "--n") && a + 1 < argc)
            n = (size_t)strtoull(argv[++a], NULL, 10);
        else if (!strcmp(argv[a], "--grid") && a + 1 < argc)
            gw = (size_t)strtoull(argv[++a], NULL, 10);
        else if (!strcmp(argv[a], "--case") && a + 1 < argc)
            only = argv[++a];
        else {
            fprintf(stderr, "vt-bench delaunay: unknown option '%s'\n", argv[a]);
            return 1;
        }
    }
    if (reps < 3) {
        fprintf(stderr, "vt-bench: --reps must be at least 3 (medians)\n");
        return 1;
    }
    memset(&c, 0, sizeof c);
    c.xy = malloc(2 * (n > gw * gw ? n : gw * gw) * sizeof *c.xy);
    c.hint = malloc(n * sizeof *c.hint);
    if (!c.xy || !c.hint)
        return 2;

    /* uniform random points on the full 30-bit lattice */
    for (i = 0; i < n; i++) {
        c.xy[2 * i] = (int32_t)(splitmix(&seed) % ((uint64_t)extent + 1));
        c.xy[2 * i + 1] = (int32_t)(splitmix(&seed) % ((uint64_t)extent + 1));
    }
    c.n = n;
    if (!only || !strcmp(only, "random-batch")) {
        c.name = "random-batch";
        rc |= measure("delaunay", &c, reps);
    }
    if (!only || !strcmp(only, "random-incremental-hint")) {
        c.name = "random-incremental-hint";
        c.incremental = 1;
        if (compute_hints(&c, extent) != VT_OK)
            return 2;
        rc |= measure("delaunay", &c, reps);
        c.incremental = 0;
    }
    if (!only || !strcmp(only, "grid-batch")) {
        size_t r, k = 0;
        for (r = 0; r < gw; r++)
            for (i = 0; i < gw; i++) {
                c.xy[2 * k] = (int32_t)i, c.xy[2 * k + 1] = (int32_t)r;
                k++;
            }
        c.n = k;
        c.name = "grid-batch";
        rc |= measure("delaunay", &c, reps);
    }
    free(c.xy);
    free(c.hint);
    return rc;
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: vt-bench BENCH [options]\n"
            "  delaunay [--reps N] [--n N] [--grid W] [--case "
            "random-batch|random-incremental-hint|grid-batch]\n"
            "  sibson [--reps N] [--case NAME] [--dump DIR]\n"
            "  delaunay3 [--reps N] [--n N] [--seed S] [--case uniform|lattice|clustered]\n"
            "  encode [--reps N] [--case NAME|scaling] [--data DIR]\n"
            "  stream [--reps N] [--case sizes|haar|decode] [--data DIR] [--symbols DIR]\n"
            "One JSON line per case (median and min of N >= 3 runs, each in its own process).\n");
}

int main(int argc, char **argv)
{
    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 1 : 0;
    }
    if (!strcmp(argv[1], "--child") && argc == 3)
        return child_main(argv[2]);
    if (!strcmp(argv[1], "--child-sibson") && argc == 3)
        return sibson_child(argv[2]);
    if (!strcmp(argv[1], "--child-encode") && argc == 4)
        return encode_child(argv[2], argv[3]);
    if (!strcmp(argv[1], "encode")) {
        vt_bench_print_meta();
        return bench_encode(argc - 2, argv + 2);
    }
    if (!strcmp(argv[1], "--child-stream") && argc == 3)
        return vt_bench_stream_child(argv[2]);
    if (!strcmp(argv[1], "stream")) {
        vt_bench_print_meta();
        return vt_bench_stream(argc - 2, argv + 2);
    }
    if (!strcmp(argv[1], "sibson")) {
        vt_bench_print_meta();
        return bench_sibson(argc - 2, argv + 2);
    }
    if (!strcmp(argv[1], "delaunay")) {
        vt_bench_print_meta();
        return bench_delaunay(argc - 2, argv + 2);
    }
    if (!strcmp(argv[1], "delaunay3"))
        return vt_bench_delaunay3(argc - 2, argv + 2);
    fprintf(stderr, "vt-bench: unknown benchmark '%s'\n", argv[1]);
    usage(stderr);
    return 1;
}
