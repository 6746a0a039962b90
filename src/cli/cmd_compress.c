/*
 * cmd_compress.c - `voroterra compress`: build the Voronoi hierarchy of a height
 * field and print the paper's error table per level.  (The progressive stream,
 * `-o OUT.vtz`, comes with the stream module.)
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli/cli.h"
#include "voroterra.h"
#include "voroterra/io.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void compress_usage(FILE *f)
{
    fprintf(f,
            "usage: voroterra compress INPUT [options]\n"
            "\n"
            "Build the Voronoi hierarchy (adaptive clustering with Sibson interpolation) of a\n"
            "height field and print, per level, the table of the paper:\n"
            "  Voronoi tiles | Error (p=inf) [%%] | Error (p=2) [%%]   (percent of amplitude)\n"
            "\n"
            "INPUT:  NAME.f32 with NAME.json (the ../shared/data layout), NAME.f32 with\n"
            "        --size WxH, or NAME.xyz text ('x y z' per line, scattered points).\n"
            "        NaN heights are no-data: skipped and counted.\n"
            "\n"
            "  --size WxH         grid size of a bare .f32 (overrides any .json)\n"
            "  --tiles N          stop at N tiles (sites)\n"
            "  --rms E[%%]         stop when E2 <= E percent of the amplitude\n"
            "  --max-error E[%%]   stop when Einf <= E percent of the amplitude\n"
            "                     (no stop option: refine until every error is zero)\n"
            "  --levels LIST|auto tile counts of the reported levels, e.g. 100,200,500;\n"
            "                     auto = 100,200,300,400,500,1000,2000,4000,... (default)\n"
            "  --select l2|linf|l2sum  refinement rule: l2 = the paper's (tile with the largest\n"
            "                     mean squared error, default), linf = the largest error\n"
            "                     anywhere (greedy insertion), l2sum = the tile with the\n"
            "                     largest total squared error (lowest E2 per tile count)\n"
            "  --report -|FILE.md|FILE.csv|FILE.json  where the table goes (default: stdout, md)\n"
            "  --sites FILE.xyz   write the final level's sites as 'x y z' in input coordinates\n"
            "                     (z: the height each site carries, quantised with --quant)\n"
            "  --quant Q[%%]       sites carry heights rounded to multiples of Q (data units,\n"
            "                     or percent of the amplitude with %%), as the quantised stream\n"
            "                     will; errors stay measured against the input (default: exact)\n"
            "  --threads N        threads for the Sibson re-evaluations, 1..16 (default: one\n"
            "                     per CPU); the output does not depend on it\n"
            "  --quiet            no summary line on stderr\n");
}

static int parse_pct(const char *s, double *out)
{
    char *end;
    double v;
    if (!s || !*s)
        return -1;
    v = strtod(s, &end);
    if (*end == '%')
        end++;
    if (*end || !(v > 0 && v <= 100))
        return -1;
    *out = v;
    return 0;
}

static int parse_levels(const char *s, size_t **out, size_t *n)
{
    size_t cap = 16, k = 0;
    size_t *v;
    const char *p = s;
    if (!strcmp(s, "auto")) {
        *out = NULL, *n = 0;
        return 0;
    }
    v = malloc(cap * sizeof *v);
    if (!v)
        return -1;
    while (*p) {
        char *end;
        unsigned long long x;
        if (*p < '0' || *p > '9')
            goto bad;
        x = strtoull(p, &end, 10);
        if (x < 1 || x > UINT32_MAX || (k && x <= v[k - 1]))
            goto bad;
        if (k == cap) {
            size_t *nv = realloc(v, 2 * cap * sizeof *v);
            if (!nv)
                goto bad;
            v = nv, cap *= 2;
        }
        v[k++] = (size_t)x;
        p = end;
        if (*p == ',')
            p++;
        else if (*p)
            goto bad;
    }
    if (k == 0)
        goto bad;
    *out = v, *n = k;
    return 0;
bad:
    free(v);
    return -1;
}

/* Shortest decimal that reads back to the same double; with decimals >= 0, exactly
 * that many digits after the point (positions of a decimal lattice). */
static void fmt_num(char *buf, size_t cap, double v, int decimals)
{
    int prec;
    if (decimals >= 0 && decimals <= 12) {
        snprintf(buf, cap, "%.*f", decimals, v);
        return;
    }
    for (prec = 15; prec <= 17; prec++) {
        snprintf(buf, cap, "%.*g", prec, v);
        if (strtod(buf, NULL) == v)
            return;
    }
}

struct buf {
    char *p;
    size_t len, cap;
};

static int buf_line(struct buf *b, double x, double y, double z, int decimals)
{
    char sx[64], sy[64], sz[32];
    size_t need;
    fmt_num(sx, sizeof sx, x, decimals), fmt_num(sy, sizeof sy, y, decimals);
    fmt_num(sz, sizeof sz, z, -1);
    need = strlen(sx) + strlen(sy) + strlen(sz) + 4;
    if (b->len + need > b->cap) {
        size_t nc = b->cap ? 2 * b->cap : 1 << 16;
        char *np;
        while (nc < b->len + need)
            nc *= 2;
        np = realloc(b->p, nc);
        if (!np)
            return -1;
        b->p = np, b->cap = nc;
    }
    b->len += (size_t)snprintf(b->p + b->len, b->cap - b->len, "%s %s %s\n", sx, sy, sz);
    return 0;
}

static int progress_cb(void *opaque, size_t tiles, double l2)
{
    (void)opaque;
    fprintf(stderr, "\rcompress: %zu tiles, E2 %.4f %%   ", tiles, l2);
    return 0;
}

/* The quantisation step in data units: absolute, or a percentage of the amplitude of
 * the finite values (of zd or zf). */
static double quant_step(double q, int pct, const double *zd, const float *zf, size_t n)
{
    double lo = INFINITY, hi = -INFINITY;
    size_t i;
    if (!pct || q <= 0)
        return q;
    for (i = 0; i < n; i++) {
        double v = zd ? zd[i] : (double)zf[i];
        if (!isfinite(v))
            continue;
        lo = v < lo ? v : lo;
        hi = v > hi ? v : hi;
    }
    return hi > lo ? q / 100.0 * (hi - lo) : 0.0;
}

static int ends_with(const char *s, const char *suf)
{
    size_t a = strlen(s), b = strlen(suf);
    return a >= b && !strcmp(s + a - b, suf);
}

int vt_cmd_compress(int argc, char **argv)
{
    const char *cmd = "compress", *input = NULL, *report = "-", *sites = NULL;
    unsigned long w = 0, hh = 0;
    struct vt_hierarchy_params prm;
    size_t *levels = NULL, nlevels = 0;
    int a, r, code = VT_EXIT_OK, quiet = 0, scattered;
    char err[512];
    struct vt_grid g;
    struct vt_points pts;
    struct vt_lattice lat;
    int32_t *xy = NULL;
    double *z = NULL;
    uint8_t *keep = NULL;
    size_t merged = 0, bad = 0, nodata_pts = 0;
    vt_hierarchy *h = NULL;
    double t0, t1, quant = 0;
    int quant_pct = 0;
    char *rep = NULL;

    memset(&g, 0, sizeof g);
    memset(&pts, 0, sizeof pts);
    vt_hierarchy_params_default(&prm);
    for (a = 1; a < argc; a++) {
        const char *o = argv[a], *v = a + 1 < argc ? argv[a + 1] : NULL;
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) {
            compress_usage(stdout);
            free(levels);
            return VT_EXIT_OK;
        } else if (!strcmp(o, "--size")) {
            if (vt_cli_parse_wxh(v, VT_COORD_MAX, &w, &hh))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--size needs WxH, e.g. 336x459");
            a++;
        } else if (!strcmp(o, "--tiles")) {
            unsigned long long n;
            if (vt_cli_parse_size(v, 3, UINT32_MAX, &n))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--tiles needs a count >= 3");
            prm.max_tiles = (size_t)n;
            a++;
        } else if (!strcmp(o, "--rms")) {
            if (parse_pct(v, &prm.max_rms_pct))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--rms needs a percentage in (0, 100]");
            a++;
        } else if (!strcmp(o, "--max-error")) {
            if (parse_pct(v, &prm.max_err_pct))
                return vt_cli_fail(VT_EXIT_USAGE, cmd,
                                   "--max-error needs a percentage in (0, 100]");
            a++;
        } else if (!strcmp(o, "--levels")) {
            free(levels);
            if (!v || parse_levels(v, &levels, &nlevels))
                return vt_cli_fail(VT_EXIT_USAGE, cmd,
                                   "--levels needs ascending tile counts like 100,200,500 or auto");
            a++;
        } else if (!strcmp(o, "--select")) {
            if (v && !strcmp(v, "l2"))
                prm.select = VT_SELECT_L2;
            else if (v && !strcmp(v, "linf"))
                prm.select = VT_SELECT_LINF;
            else if (v && !strcmp(v, "l2sum"))
                prm.select = VT_SELECT_L2SUM;
            else
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--select needs l2, linf or l2sum");
            a++;
        } else if (!strcmp(o, "--report")) {
            if (!v || (strcmp(v, "-") && !ends_with(v, ".md") && !ends_with(v, ".csv") &&
                       !ends_with(v, ".json")))
                return vt_cli_fail(VT_EXIT_USAGE, cmd,
                                   "--report needs -, FILE.md, FILE.csv or FILE.json");
            report = v;
            a++;
        } else if (!strcmp(o, "--sites")) {
            if (!v)
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--sites needs a file name");
            sites = v;
            a++;
        } else if (!strcmp(o, "--quant")) {
            char *end;
            if (!v || !((quant = strtod(v, &end)) > 0) || (*end && strcmp(end, "%")) ||
                !(quant < 1e300))
                return vt_cli_fail(VT_EXIT_USAGE, cmd,
                                   "--quant needs a positive step, e.g. 0.5 or 0.05%%");
            quant_pct = *end == '%';
            a++;
        } else if (!strcmp(o, "--threads")) {
            unsigned long long n;
            if (vt_cli_parse_size(v, 1, 16, &n))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--threads needs a count in [1, 16]");
            prm.threads = (unsigned)n;
            a++;
        } else if (!strcmp(o, "--quiet")) {
            quiet = 1;
        } else if (o[0] == '-' && o[1]) {
            free(levels);
            vt_cli_fail(VT_EXIT_USAGE, cmd, "unknown option '%s'", o);
            compress_usage(stderr);
            return VT_EXIT_USAGE;
        } else if (!input) {
            input = o;
        } else {
            free(levels);
            return vt_cli_fail(VT_EXIT_USAGE, cmd, "more than one input ('%s', '%s')", input, o);
        }
    }
    if (!input) {
        free(levels);
        vt_cli_fail(VT_EXIT_USAGE, cmd, "no input file");
        compress_usage(stderr);
        return VT_EXIT_USAGE;
    }
    prm.levels = levels, prm.nlevels = nlevels;
    scattered = ends_with(input, ".xyz");
    if (!scattered && !ends_with(input, ".f32")) {
        free(levels);
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "%s: unknown input format (want .f32 or .xyz)",
                           input);
    }

    t0 = now();
    if (scattered) {
        size_t i, k = 0;
        if ((r = vt_io_read_xyz(input, &pts, err, sizeof err)) != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
            goto out;
        }
        if (pts.n < 3) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %zu points, need at least 3", input, pts.n);
            goto out;
        }
        /* no-data points (non-finite z) are skipped before the lattice is chosen, so
         * that they can neither shape it nor displace a valid point at their position */
        for (i = 0; i < pts.n; i++)
            if (isfinite(pts.z[i]))
                pts.x[k] = pts.x[i], pts.y[k] = pts.y[i], pts.z[k++] = pts.z[i];
        nodata_pts = pts.n - k;
        pts.n = k;
        k = 0;
        if (pts.n < 3) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd,
                               "%s: %zu points with a finite height (%zu no-data), need at least 3",
                               input, pts.n, nodata_pts);
            goto out;
        }
        xy = malloc(2 * pts.n * sizeof *xy);
        z = malloc(pts.n * sizeof *z);
        keep = malloc(pts.n);
        if (!xy || !z || !keep) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: out of memory", input);
            goto out;
        }
        if (vt_io_quantise(&pts, &lat, xy, keep, &merged) != VT_OK) {
            code =
                vt_cli_fail(VT_EXIT_DATA, cmd, "%s: cannot place the points on a lattice", input);
            goto out;
        }
        for (i = 0; i < pts.n; i++)
            if (keep[i]) {
                xy[2 * k] = xy[2 * i], xy[2 * k + 1] = xy[2 * i + 1];
                z[k++] = pts.z[i];
            }
        if (merged && !quiet)
            fprintf(stderr,
                    "voroterra compress: %s: merged %zu point(s) that share a lattice position "
                    "(step %g) with an earlier point; the earlier one is kept\n",
                    input, merged, lat.step);
        prm.quant_step = quant_step(quant, quant_pct, z, NULL, k);
        r = vt_hierarchy_create_points(k, xy, z, &prm, NULL, &h, &bad);
    } else {
        if ((r = vt_io_read_f32(input, (uint32_t)w, (uint32_t)hh, &g, err, sizeof err)) != VT_OK) {
            code = vt_cli_fail(r == VT_E_INVALID ? VT_EXIT_USAGE : VT_EXIT_DATA, cmd, "%s", err);
            goto out;
        }
        prm.quant_step = quant_step(quant, quant_pct, NULL, g.z, (size_t)g.w * g.h);
        r = vt_hierarchy_create_grid(g.z, g.w, g.h, &prm, NULL, &h);
    }
    if (r != VT_OK) {
        /* the handle does not exist after a failed create: say what the input held */
        if (r == VT_E_DUPLICATE || r == VT_E_RANGE)
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: point %zu: %s", input, bad, vt_strerror(r));
        else if (!scattered)
            code = vt_cli_fail(
                VT_EXIT_DATA, cmd, "%s: %s (%zu of %zu samples are valid, %zu no-data)", input,
                vt_strerror(r), (size_t)g.w * g.h - g.nodata, (size_t)g.w * g.h, g.nodata);
        else
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %s (%zu distinct points)", input,
                               vt_strerror(r), pts.n - merged);
        goto out;
    }
    r = vt_hierarchy_run(h, (!quiet && isatty(2)) ? progress_cb : NULL, NULL);
    if (!quiet && isatty(2))
        fputc('\n', stderr);
    if (r != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %s: %s", input, vt_strerror(r),
                           vt_hierarchy_errmsg(h));
        goto out;
    }
    t1 = now();

    /* outputs: the report and the sites, made in memory, then written together (all
     * temporaries first, renamed only when every one is complete) */
    {
        enum vt_report_format fmt = ends_with(report, ".csv")    ? VT_REPORT_CSV
                                    : ends_with(report, ".json") ? VT_REPORT_JSON
                                                                 : VT_REPORT_MD;
        struct buf b = { NULL, 0, 0 };
        const char *paths[2];
        const void *data[2];
        size_t lens[2], len, nout = 1;
        vt_hierarchy_report(h, fmt, NULL, 0, &len);
        rep = malloc(len + 1);
        if (!rep || vt_hierarchy_report(h, fmt, rep, len + 1, &len) != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
            goto out;
        }
        paths[0] = report, data[0] = rep, lens[0] = len;
        if (sites) {
            size_t ns, i;
            uint32_t *ss;
            vt_hierarchy_sites(h, NULL, 0, &ns);
            ss = malloc(ns * sizeof *ss + 1);
            if (!ss) {
                code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
                goto out;
            }
            vt_hierarchy_sites(h, ss, ns, &ns);
            for (i = 0; i < ns; i++) {
                int32_t x, y;
                double zz, px, py;
                vt_hierarchy_sample(h, ss[i], &x, &y, &zz);
                zz = vt_hierarchy_site_value(h, i); /* the (quantised) height the site carries */
                if (scattered)
                    px = lat.x0 + (double)x * lat.step, py = lat.y0 + (double)y * lat.step;
                else
                    px = g.x0 + (double)x * g.dx, py = g.y0 - (double)y * g.dy;
                if (buf_line(&b, px, py, zz, scattered ? lat.decimals : -1)) {
                    free(ss), free(b.p);
                    code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
                    goto out;
                }
            }
            free(ss);
            paths[1] = sites, data[1] = b.p ? b.p : "", lens[1] = b.len, nout = 2;
        }
        r = vt_io_write_atomic_n(nout, paths, data, lens, err, sizeof err);
        free(b.p);
        if (r != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
            goto out;
        }
    }
    if (!quiet) {
        struct vt_hierarchy_info info;
        vt_hierarchy_info(h, &info);
        fprintf(stderr,
                "voroterra compress: %s: %zu samples (%zu no-data skipped), L0 %zu sites, "
                "%zu tiles, E2 %.4f %%, Einf %.4f %% of amplitude %g, %.3f s\n",
                input, info.samples, info.nodata + nodata_pts, info.hull_sites, info.tiles,
                info.l2_pct, info.linf_pct, info.amplitude, t1 - t0);
    }
out:
    vt_hierarchy_destroy(h);
    vt_io_grid_free(&g);
    vt_io_points_free(&pts);
    free(xy), free(z), free(keep), free(levels), free(rep);
    return code;
}
