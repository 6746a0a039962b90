/*
 * bench_delaunay3.c - `vt-bench delaunay3`: the 3-D Delaunay tetrahedralisation.
 *
 *   vt-bench delaunay3 [--reps N] [--n N] [--seed S]
 *                      [--case uniform|lattice|clustered|sibson3|sibson3-random]
 *   vt-bench delaunay3 --dump FILE [--n N] [--seed S]
 *
 * Cases (inputs are pure functions of (case, n, seed)):
 *   uniform    n points uniform in the cube: the peer kit's `gen_points uniform3 N SEED`
 *              stream (SplitMix64 with state SEED, u = (next >> 11) 2^-53, x then y then
 *              z), on the 2^20 lattice: X = floor(u 2^20).  --dump FILE writes these
 *              points as X 1000 / 2^20 for cgal_dt3, which then triangulates exactly
 *              the same set up to a uniform scaling (same cell count);
 *   lattice    the cube lattice of round(n^(1/3))^3 points: every cube cospherical;
 *   clustered  n points in 64 Gaussian clusters.
 *   sibson3    3-D Sibson interpolation: n/5 uniform sites (the uniform stream), n/50
 *              uniform query points (doubles, the same SplitMix64 stream continued)
 *              evaluated in Morton order, as `voroterra tetra --at` does; timed: the
 *              evaluations only (vt_sibson3_value), count = queries;
 *   sibson3-random  the same queries in their generation (random) order.
 * Timed otherwise: vt_delaunay3_insert_batch (BRIO + Hilbert order, then insertion).  Every
 * repetition runs in a freshly exec'ed process (vt_bench_measure_args), so its peak RSS
 * is its own: the input array (12 bytes per point) plus the library's structures.  The
 * JSON line per case reports the median and minimum wall time and the peak RSS; each run
 * also prints a detail line on stderr with its CPU time (user + system: on the shared VM
 * the wall time follows the load), bytes per point (peak RSS incl. input), the library's
 * own bytes per point (capacities) and the tetrahedron count.
 */
#define _GNU_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "bench.h"
#include "voroterra/delaunay3.h"
#include "voroterra/sibson3.h"

static uint64_t splitmix(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* The case's points on the lattice; *n may shrink (lattice: a cube number). */
static int32_t *gen(const char *name, size_t *n, uint64_t seed)
{
    int32_t *xyz;
    size_t i;
    uint64_t s = seed;
    if (!strcmp(name, "lattice")) {
        size_t g = (size_t)llround(cbrt((double)*n)), k = 0, x, y, z;
        if (g < 2)
            g = 2;
        *n = g * g * g;
        if (!(xyz = malloc(3 * *n * sizeof *xyz)))
            return NULL;
        for (z = 0; z < g; z++)
            for (y = 0; y < g; y++)
                for (x = 0; x < g; x++, k++)
                    xyz[3 * k] = (int32_t)x, xyz[3 * k + 1] = (int32_t)y,
                            xyz[3 * k + 2] = (int32_t)z;
        return xyz;
    }
    if (!(xyz = malloc(3 * *n * sizeof *xyz)))
        return NULL;
    if (!strcmp(name, "uniform")) {
        /* u = (next >> 11) 2^-53, X = floor(u 2^20) = next >> 44 */
        for (i = 0; i < 3 * *n; i++)
            xyz[i] = (int32_t)(splitmix(&s) >> 44);
        return xyz;
    }
    if (!strcmp(name, "clustered")) {
        double c[64][4];
        for (i = 0; i < 64; i++) {
            int k;
            for (k = 0; k < 3; k++)
                c[i][k] = (double)(splitmix(&s) >> 11) * 0x1p-53 * VT_COORD3_MAX;
            c[i][3] = VT_COORD3_MAX * (0.002 + 0.03 * (double)(splitmix(&s) >> 11) * 0x1p-53);
        }
        for (i = 0; i < *n; i++) {
            const double *cc = c[splitmix(&s) % 64];
            int k;
            for (k = 0; k < 3; k++) {
                double u = ((double)(splitmix(&s) >> 11) + 1) * 0x1p-53,
                       v = (double)(splitmix(&s) >> 11) * 0x1p-53;
                double g = sqrt(-2.0 * log(u)) * cos(6.283185307179586 * v);
                double x = cc[k] + cc[3] * g;
                xyz[3 * i + (size_t)k] = (int32_t)fmin(fmax(x, 0.0), (double)VT_COORD3_MAX);
            }
        }
        return xyz;
    }
    free(xyz);
    return NULL;
}

static double cpu_seconds(const struct rusage *ru)
{
    return (double)ru->ru_utime.tv_sec + 1e-6 * (double)ru->ru_utime.tv_usec +
           (double)ru->ru_stime.tv_sec + 1e-6 * (double)ru->ru_stime.tv_usec;
}

struct mkey {
    uint64_t key;
    size_t i;
};

static int cmp_mkey(const void *a, const void *b)
{
    const struct mkey *x = a, *y = b;
    return x->key != y->key ? (x->key < y->key ? -1 : 1) : (x->i > y->i) - (x->i < y->i);
}

/* The sibson3 cases (see the top): seconds for all queries, as a child's result line. */
static int child_sibson3(const char *name, size_t n, uint64_t seed)
{
    size_t ns = n / 5, nq = n / 50, i, nout = 0;
    int32_t *xyz = gen("uniform", &ns, seed);
    double *q = malloc(3 * (nq ? nq : 1) * sizeof *q), *vals = malloc(ns * sizeof *vals), t0, t1;
    struct mkey *ord = malloc((nq ? nq : 1) * sizeof *ord);
    uint64_t s = seed ^ 0x5151u, check = 0;
    vt_delaunay3 *dt = NULL;
    vt_sibson3 *sb = NULL;
    struct rusage ru;
    int r;
    if (!xyz || !q || !vals || !ord)
        return 2;
    r = vt_delaunay3_create(ns, NULL, &dt);
    if (r == VT_OK)
        r = vt_delaunay3_insert_batch(dt, ns, xyz, NULL, NULL);
    if (r == VT_OK)
        r = vt_sibson3_create(dt, NULL, &sb);
    if (r != VT_OK)
        return 2;
    for (i = 0; i < vt_delaunay3_site_count(dt); i++) {
        int32_t p[3];
        vt_delaunay3_site(dt, (uint32_t)i, p);
        vals[i] = 3.0 * p[0] - 2.0 * p[1] + 0.5 * p[2];
    }
    for (i = 0; i < nq; i++) {
        uint64_t key = 0;
        int k, b;
        for (k = 0; k < 3; k++)
            q[3 * i + (size_t)k] = 1 + (double)(splitmix(&s) >> 11) * 0x1p-53 * (VT_COORD3_MAX - 2);
        for (k = 0; k < 3; k++) {
            uint32_t g = (uint32_t)(q[3 * i + (size_t)k] / (VT_COORD3_MAX + 1.0) * 1024.0);
            for (b = 0; b < 10; b++)
                key |= (uint64_t)((g >> b) & 1u) << (3 * b + k);
        }
        ord[i].key = key, ord[i].i = i;
    }
    if (!strcmp(name, "sibson3"))
        qsort(ord, nq, sizeof *ord, cmp_mkey);
    t0 = vt_bench_now();
    for (i = 0; i < nq; i++) {
        const double *x = q + 3 * ord[i].i;
        double v;
        r = vt_sibson3_value(sb, vals, 1, x[0], x[1], x[2], &v);
        if (r == VT_OK)
            check += (uint64_t)llround(v) & 0xFFFF;
        else if (r == VT_E_OUTSIDE)
            nout++;
        else
            return 2;
    }
    t1 = vt_bench_now();
    getrusage(RUSAGE_SELF, &ru);
    fprintf(stderr,
            "{\"bench\":\"delaunay3-run\",\"case\":\"%s\",\"sites\":%zu,\"queries\":%zu,"
            "\"outside\":%zu,\"seconds\":%.4f,\"us_per_query\":%.2f,\"checksum\":%llu}\n",
            name, ns, nq, nout, t1 - t0, 1e6 * (t1 - t0) / (double)(nq ? nq : 1),
            (unsigned long long)check);
    printf("%.9f %ld %.17g %.17g %d\n", t1 - t0, ru.ru_maxrss, 0.0, (double)nq, 0);
    vt_sibson3_destroy(sb);
    vt_delaunay3_destroy(dt);
    free(xyz), free(q), free(vals), free(ord);
    return 0;
}

static int child(const char *name, size_t n, uint64_t seed)
{
    if (!strncmp(name, "sibson3", 7))
        return child_sibson3(name, n, seed);
    vt_delaunay3 *dt = NULL;
    struct rusage ru, ru0;
    int32_t *xyz = gen(name, &n, seed);
    double t0, t1 = 0, mem = 0, tets = 0, cpu;
    int r;
    if (!xyz)
        return 2;
    getrusage(RUSAGE_SELF, &ru0);
    t0 = vt_bench_now();
    r = vt_delaunay3_create(n, NULL, &dt);
    if (r == VT_OK)
        r = vt_delaunay3_insert_batch(dt, n, xyz, NULL, NULL);
    t1 = vt_bench_now();
    if (r == VT_OK) {
        mem = (double)vt_delaunay3_memory(dt) / (double)n;
        tets = (double)vt_delaunay3_tet_count(dt);
    }
    getrusage(RUSAGE_SELF, &ru);
    cpu = cpu_seconds(&ru) - cpu_seconds(&ru0);
    fprintf(stderr,
            "{\"bench\":\"delaunay3-run\",\"case\":\"%s\",\"n\":%zu,\"seconds\":%.4f,"
            "\"cpu_seconds\":%.4f,\"peak_rss_bytes_per_point\":%.1f,"
            "\"struct_bytes_per_point\":%.1f,\"tetrahedra\":%.0f,\"tets_per_point\":%.4f}\n",
            name, n, t1 - t0, cpu, (double)ru.ru_maxrss * 1024.0 / (double)n, mem, tets,
            tets / (double)n);
    printf("%.9f %ld %.17g %.17g %d\n", t1 - t0, ru.ru_maxrss, mem, tets, r);
    vt_delaunay3_destroy(dt);
    free(xyz);
    return 0;
}

/* --dump: the uniform case's lattice points scaled back into [0, 1000)^3, X 1000 / 2^20
 * (exact in double), as the peer kit reads them (raw little-endian float64 x, y, z), so
 * that cgal_dt3 triangulates exactly the same set up to a uniform scaling - which the
 * Delaunay tetrahedralisation does not see: the cell counts must agree.  (gen_points
 * uniform3 N SEED writes the same stream unquantised, 1000 u.) */
static int dump(const char *path, size_t n, uint64_t seed)
{
    FILE *f = fopen(path, "wb");
    size_t i;
    int ok = f != NULL;
    for (i = 0; ok && i < 3 * n; i++) {
        double v = (double)(splitmix(&seed) >> 44) * (1000.0 / 1048576.0);
        ok = fwrite(&v, sizeof v, 1, f) == 1;
    }
    ok = f && fclose(f) == 0 && ok;
    if (!ok)
        fprintf(stderr, "vt-bench delaunay3: cannot write %s\n", path);
    return ok ? 0 : 2;
}

int vt_bench_delaunay3(int argc, char **argv)
{
    const char *cases[5] = { "uniform", "lattice", "clustered", "sibson3", "sibson3-random" };
    const char *only = NULL, *dump_to = NULL;
    unsigned long long n = 1000000, seed = 1;
    int reps = 3, a, k, rc = 0;
    if (argc == 4 && !strcmp(argv[0], "--child"))
        return child(argv[1], (size_t)strtoull(argv[2], NULL, 10), strtoull(argv[3], NULL, 10));
    for (a = 0; a < argc; a++) {
        if (!strcmp(argv[a], "--reps") && a + 1 < argc)
            reps = atoi(argv[++a]);
        else if (!strcmp(argv[a], "--n") && a + 1 < argc)
            n = strtoull(argv[++a], NULL, 10);
        else if (!strcmp(argv[a], "--seed") && a + 1 < argc)
            seed = strtoull(argv[++a], NULL, 10);
        else if (!strcmp(argv[a], "--case") && a + 1 < argc)
            only = argv[++a];
        else if (!strcmp(argv[a], "--dump") && a + 1 < argc)
            dump_to = argv[++a];
        else {
            fprintf(stderr, "vt-bench delaunay3: unknown option '%s'\n", argv[a]);
            return 1;
        }
    }
    if (n < 8 || n > 100000000) {
        fprintf(stderr, "vt-bench delaunay3: --n must be in [8, 10^8]\n");
        return 1;
    }
    if (dump_to)
        return dump(dump_to, (size_t)n, seed);
    if (reps < 3) {
        fprintf(stderr, "vt-bench: --reps must be at least 3 (medians)\n");
        return 1;
    }
    vt_bench_print_meta();
    for (k = 0; k < 5; k++) {
        char sn[32], ss[32];
        char *args[] = { "vt-bench", "delaunay3", "--child", (char *)cases[k], sn, ss, NULL };
        if (only ? strcmp(only, cases[k]) != 0 : k >= 2)
            continue; /* default: uniform and lattice */
        snprintf(sn, sizeof sn, "%llu", n);
        snprintf(ss, sizeof ss, "%llu", seed);
        rc |= vt_bench_measure_args("delaunay3", cases[k], (size_t)n, args, reps);
    }
    return rc;
}
