/*
 * bench_stream.c - `vt-bench stream`: the level stream on Crater Lake.
 *
 *   sizes   the Table-1 stream (100, 200, 300, 400, 500, 1000 tiles): per level its
 *           errors, the prefix bytes that decode it, and the coded bits per new site
 *           for positions and for values (and cumulatively);
 *   haar    the smallest streams with E2 <= 4.01 % and <= 0.89 % (the paper's Haar
 *           wavelet errors at 1:100 and 1:10) against 1/100 and 1/10 of the 16-bit raw
 *           size;
 *   decode  time to decode the Table-1 stream, and the default (near-lossless) stream,
 *           at their finest level back to the full grid (median of --reps runs, each
 *           in a fresh process; reading the file included, writing excluded).
 * --symbols DIR also writes the Table-1 stream's symbols in a plain byte form
 * (positions as raster-order gaps, values as the same residuals, both LEB128
 * varints), so a general-purpose compressor can be measured on the same information:
 *   zstd -19 DIR/crater-1000.positions DIR/crater-1000.values
 */
#define _GNU_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#include "bench.h"
#include "voroterra.h"
#include "voroterra/io.h"

static const size_t TABLE1[] = { 100, 200, 300, 400, 500, 1000 };

double vt_bench_half_step_pct(const struct vt_grid *g, double q)
{
    size_t i;
    float lo = INFINITY, hi = -INFINITY;
    for (i = 0; i < (size_t)g->w * g->h; i++)
        if (isfinite(g->z[i]))
            lo = g->z[i] < lo ? g->z[i] : lo, hi = g->z[i] > hi ? g->z[i] : hi;
    return 50.0 * q / ((double)hi - lo);
}

/* Compress crater with the given stop; the stream and per-level stats are returned. */
static int compress(const struct vt_grid *g, size_t tiles, double rms_pct, int table1,
                    uint8_t **out, size_t *len, vt_hierarchy **ph,
                    struct vt_stream_level_stats **pst)
{
    struct vt_hierarchy_params p;
    struct vt_stream_geometry geo = { 0, 0, 1, 1, -100, "crater", NULL };
    vt_hierarchy *h = NULL;
    struct vt_stream_level_stats *st;
    int r;
    vt_hierarchy_params_default(&p);
    p.quant_step = vt_stream_default_quant(g->z, NULL, (size_t)g->w * g->h);
    p.max_tiles = tiles;
    p.max_rms_pct = rms_pct;
    if (table1)
        p.levels = TABLE1, p.nlevels = sizeof TABLE1 / sizeof *TABLE1;
    if (!tiles && !(rms_pct > 0)) /* the CLI's default stop: every error <= q/2 */
        p.max_err_pct = vt_bench_half_step_pct(g, p.quant_step);
    if ((r = vt_hierarchy_create_grid(g->z, g->w, g->h, &p, NULL, &h)) != VT_OK)
        return r;
    if ((r = vt_hierarchy_run(h, NULL, NULL)) != VT_OK) {
        vt_hierarchy_destroy(h);
        return r;
    }
    st = calloc(vt_hierarchy_level_count(h), sizeof *st);
    r = st ? vt_stream_encode(h, &geo, NULL, out, len, st) : VT_E_NOMEM;
    if (pst)
        *pst = st;
    else
        free(st);
    if (ph)
        *ph = h;
    else
        vt_hierarchy_destroy(h);
    return r;
}

static int write_file(const char *path, const void *p, size_t n)
{
    FILE *f = fopen(path, "wb");
    int ok = f && fwrite(p, 1, n, f) == n;
    if (f)
        ok &= fclose(f) == 0;
    return ok ? 0 : -1;
}

static void varint(FILE *f, uint64_t v)
{
    do {
        int b = (int)(v & 0x7F);
        v >>= 7;
        fputc(v ? b | 0x80 : b, f);
    } while (v);
}

static int cmp_raster(const void *a, const void *b)
{
    const uint64_t *p = a, *q = b;
    return *p < *q ? -1 : *p > *q;
}

/* Symbols of a stream, recomputed through the public API: decoded sites in stream
 * order, predicted from the sites before them exactly as the format does. */
static int dump_symbols(const uint8_t *s, size_t len, const char *dir, const char *name)
{
    vt_decoder *d;
    vt_delaunay *dt = NULL;
    vt_sibson *sb = NULL;
    struct vt_stream_info in;
    double *vals;
    char path[4200];
    FILE *fp, *fv;
    size_t j, nl, lvl, at = 0;
    if (vt_decoder_create(NULL, &d) || vt_decoder_feed(d, s, len) || vt_decoder_finish(d) ||
        vt_decoder_info(d, &in))
        return -1;
    nl = in.nlevels;
    vals = malloc(vt_decoder_site_count(d) * sizeof *vals);
    vt_delaunay_create(0, NULL, &dt);
    vt_sibson_create(dt, NULL, &sb);
    snprintf(path, sizeof path, "%s/%s.positions", dir, name);
    fp = fopen(path, "wb");
    snprintf(path, sizeof path, "%s/%s.values", dir, name);
    fv = fopen(path, "wb");
    if (!vals || !dt || !sb || !fp || !fv)
        return -1;
    for (lvl = 0; lvl < nl; lvl++) {
        struct vt_stream_level l;
        uint64_t *cells, prev = 0;
        size_t m;
        vt_decoder_level_info(d, lvl, &l);
        m = l.tiles - at;
        cells = malloc(m * sizeof *cells);
        for (j = 0; j < m; j++) {
            int32_t x, y;
            double z, pred;
            uint32_t id;
            int64_t k, res;
            vt_decoder_site(d, at + j, &x, &y, NULL, NULL, &z);
            cells[j] = (uint64_t)y * in.width + (uint64_t)x;
            k = (int64_t)nearbyint(z / in.quant);
            if (vt_delaunay_is_2d(dt) && vt_sibson_value(sb, vals, 1, x, y, &pred) == VT_OK)
                res = k - (int64_t)nearbyint(pred / in.quant);
            else
                res = k; /* the hull of level 0 */
            varint(fv, res >= 0 ? 2 * (uint64_t)res : 2 * (uint64_t)(-res) - 1);
            vt_delaunay_insert(dt, x, y, VT_NO_SITE, &id);
            vals[id] = z;
        }
        qsort(cells, m, sizeof *cells, cmp_raster);
        for (j = 0; j < m; j++) {
            varint(fp, cells[j] - prev);
            prev = cells[j] + 1;
        }
        free(cells);
        at = l.tiles;
    }
    fclose(fp), fclose(fv);
    free(vals);
    vt_sibson_destroy(sb);
    vt_delaunay_destroy(dt);
    vt_decoder_destroy(d);
    return 0;
}

static int bench_sizes(const struct vt_grid *g, const char *symbols)
{
    uint8_t *s = NULL;
    size_t len, k, nl, prev = 0;
    vt_hierarchy *h;
    struct vt_stream_level_stats *st;
    double pb = 0, vb = 0;
    int r = compress(g, 1000, 0, 1, &s, &len, &h, &st);
    if (r != VT_OK) {
        fprintf(stderr, "vt-bench stream: crater: %s\n", vt_strerror(r));
        return 1;
    }
    nl = vt_hierarchy_level_count(h);
    for (k = 0; k < nl; k++) {
        struct vt_level lv;
        vt_hierarchy_level(h, k, &lv);
        pb += st[k].position_bits, vb += st[k].value_bits;
        printf("{\"bench\":\"stream\",\"case\":\"crater-level\",\"tiles\":%zu,\"linf_pct\":%.4f,"
               "\"l2_pct\":%.4f,\"bytes\":%llu,\"ratio_16bit\":%.1f,\"new_sites\":%zu,"
               "\"position_bits_per_site\":%.2f,\"value_bits_per_site\":%.2f,"
               "\"cum_position_bits_per_site\":%.2f,\"cum_value_bits_per_site\":%.2f,"
               "\"cum_bits_per_site\":%.2f,\"stream_bits_per_site\":%.2f}\n",
               lv.tiles, lv.linf_pct, lv.l2_pct, (unsigned long long)st[k].end_offset,
               2.0 * g->w * g->h / (double)st[k].end_offset, st[k].new_sites,
               st[k].position_bits / (double)st[k].new_sites,
               st[k].value_bits / (double)st[k].new_sites, pb / (double)lv.tiles,
               vb / (double)lv.tiles, (pb + vb) / (double)lv.tiles,
               8.0 * (double)st[k].end_offset / (double)lv.tiles);
        prev = lv.tiles;
    }
    (void)prev;
    if (symbols) {
        char path[4200];
        snprintf(path, sizeof path, "%s/crater-1000.vtz", symbols);
        if (write_file(path, s, len) || dump_symbols(s, len, symbols, "crater-1000")) {
            fprintf(stderr, "vt-bench stream: cannot write symbols to %s\n", symbols);
            r = 1;
        }
    }
    free(s), free(st);
    vt_hierarchy_destroy(h);
    return r ? 1 : 0;
}

static int bench_haar(const struct vt_grid *g)
{
    static const double target[2] = { 4.01, 0.89 }, ratio[2] = { 100, 10 };
    double raw = 2.0 * g->w * g->h;
    int k;
    /* a missed target is a measured result ("pass":false), not a failure of the bench */
    for (k = 0; k < 2; k++) {
        uint8_t *s = NULL;
        size_t len;
        vt_hierarchy *h;
        struct vt_hierarchy_info info;
        int r = compress(g, 0, target[k], 0, &s, &len, &h, NULL);
        if (r != VT_OK) {
            fprintf(stderr, "vt-bench stream: crater: %s\n", vt_strerror(r));
            return 1;
        }
        vt_hierarchy_info(h, &info);
        printf("{\"bench\":\"stream\",\"case\":\"crater-haar-%g\",\"l2_pct\":%.4f,\"tiles\":%zu,"
               "\"bytes\":%zu,\"limit_bytes\":%.0f,\"ratio_16bit\":%.1f,\"haar_ratio\":%g,"
               "\"pass\":%s}\n",
               target[k], info.l2_pct, info.tiles, len, raw / ratio[k], raw / (double)len, ratio[k],
               (double)len < raw / ratio[k] ? "true" : "false");
        free(s);
        vt_hierarchy_destroy(h);
    }
    return 0;
}

/* Child: read the stream file, decode all of it, evaluate the full grid. */
int vt_bench_stream_child(const char *path)
{
    double t0 = vt_bench_now(), t1, sum = 0;
    FILE *f = fopen(path, "rb");
    uint8_t *buf = NULL;
    long n;
    vt_decoder *d = NULL;
    struct vt_stream_info in;
    struct rusage ru;
    double *out = NULL;
    size_t i;
    int r = VT_E_IO;
    if (f && fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) > 0 && fseek(f, 0, SEEK_SET) == 0 &&
        (buf = malloc((size_t)n)) && fread(buf, 1, (size_t)n, f) == (size_t)n) {
        if ((r = vt_decoder_create(NULL, &d)) == VT_OK &&
            (r = vt_decoder_feed(d, buf, (size_t)n)) == VT_OK &&
            (r = vt_decoder_finish(d)) == VT_OK && (r = vt_decoder_info(d, &in)) == VT_OK) {
            out = malloc((size_t)in.width * in.height * sizeof *out);
            r = out ? vt_decoder_eval_samples(d, out) : VT_E_NOMEM;
        }
    }
    t1 = vt_bench_now();
    if (r == VT_OK)
        for (i = 0; i < (size_t)in.width * in.height; i++)
            sum += isnan(out[i]) ? 0 : out[i];
    getrusage(RUSAGE_SELF, &ru);
    printf("%.9f %ld %.17g %.17g %d\n", t1 - t0, ru.ru_maxrss, sum,
           (double)vt_decoder_site_count(d), r);
    if (f)
        fclose(f);
    free(buf), free(out);
    vt_decoder_destroy(d);
    return 0;
}

static int bench_decode(const struct vt_grid *g, int reps)
{
    const char *names[2] = { "crater-decode-1000", "crater-decode-finest" };
    int k, rc = 0;
    for (k = 0; k < 2; k++) {
        char path[] = "/tmp/vt-bench-stream-XXXXXX";
        char *args[] = { "vt-bench", "--child-stream", path, NULL };
        uint8_t *s = NULL;
        size_t len;
        int fd = mkstemp(path), r;
        if (fd < 0)
            return 1;
        close(fd);
        r = compress(g, k ? 0 : 1000, 0, k == 0, &s, &len, NULL, NULL);
        if (r != VT_OK || write_file(path, s, len)) {
            free(s);
            remove(path);
            return 1;
        }
        free(s);
        rc |= vt_bench_measure_args("stream", names[k], (size_t)g->w * g->h, args, reps);
        remove(path);
    }
    return rc;
}

int vt_bench_stream(int argc, char **argv)
{
    const char *only = NULL, *data = "../shared/data", *symbols = NULL;
    char path[4200], err[512];
    struct vt_grid g;
    int reps = 5, a, rc = 0;
    for (a = 0; a < argc; a++) {
        if (!strcmp(argv[a], "--reps") && a + 1 < argc)
            reps = atoi(argv[++a]);
        else if (!strcmp(argv[a], "--case") && a + 1 < argc)
            only = argv[++a];
        else if (!strcmp(argv[a], "--data") && a + 1 < argc)
            data = argv[++a];
        else if (!strcmp(argv[a], "--symbols") && a + 1 < argc)
            symbols = argv[++a];
        else {
            fprintf(stderr, "vt-bench stream: unknown option '%s'\n", argv[a]);
            return 1;
        }
    }
    if (reps < 3) {
        fprintf(stderr, "vt-bench: --reps must be at least 3 (medians)\n");
        return 1;
    }
    snprintf(path, sizeof path, "%s/crater/crater.f32", data);
    memset(&g, 0, sizeof g);
    if (vt_io_read_f32(path, 0, 0, &g, err, sizeof err) != VT_OK) {
        fprintf(stderr, "vt-bench stream: skipping: %s (use --data DIR)\n", err);
        return 0;
    }
    if (!only || !strcmp(only, "sizes"))
        rc |= bench_sizes(&g, symbols);
    if (!only || !strcmp(only, "haar"))
        rc |= bench_haar(&g);
    if (!only || !strcmp(only, "decode"))
        rc |= bench_decode(&g, reps);
    vt_io_grid_free(&g);
    return rc;
}
