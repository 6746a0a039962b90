/*
 * cmd_compress.c - `voroterra compress`: build the Voronoi hierarchy of a height
 * field, write it as a progressive level stream (-o OUT.vtz) and print the paper's
 * error table per level with the stream's size.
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
#include "voroterra/stream.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void compress_usage(FILE *f)
{
    fprintf(f,
            "usage: voroterra compress INPUT [-o OUT.vtz] [options]\n"
            "\n"
            "Build the Voronoi hierarchy (adaptive clustering with Sibson interpolation) of a\n"
            "height field, write it as a progressive level stream, and print per level:\n"
            "  tiles | E∞ %% | E₂ %% | bytes | bits/sample | ratio\n"
            "E∞, E₂: max and RMS error of the decoded reconstruction against the input, in\n"
            "percent of the amplitude (the paper's Error p=inf, p=2); bytes: the stream prefix\n"
            "that decodes the level; ratio: 16-bit raw size (2 bytes per sample) / bytes.\n"
            "Without -o the table is computed the same way (the stream is made, not kept).\n"
            "\n"
            "INPUT:  NAME.f32 with NAME.json (the ../shared/data layout), NAME.f32 with\n"
            "        --size WxH, NAME.exr (OpenEXR: scanline or tiled, FLOAT/HALF/UINT; the\n"
            "        data window is the grid), NAME.asc (ESRI ASCII grid), or NAME.xyz text\n"
            "        ('x y z' per line, scattered points).\n"
            "        NaN heights (EXR: NaN and inf; ASC: NODATA_value) are no-data: skipped\n"
            "        and counted.\n"
            "\n"
            "  -o OUT.vtz         the stream ('-' = stdout)\n"
            "  --size WxH         grid size of a bare .f32 (overrides any .json)\n"
            "  --channel NAME     the .exr channel to read (default: Z, else Y, else the only\n"
            "                     channel)\n"
            "  --crs lonlat|utm:ZONE[n|s]|ups:n|s|tm[:LON0]  the input is geographic\n"
            "                     (WGS84, GeographicLib): .xyz 'lon lat z' points are projected\n"
            "                     to a plane - lonlat: UTM of the centroid's zone, UPS near the\n"
            "                     poles, or a transverse Mercator centred on sets that span\n"
            "                     zones; or the named one - and put on a metric lattice (from\n"
            "                     the input's decimals, 1 mm without); a lon/lat grid (--crs\n"
            "                     lonlat only) gets tiles in true ground proportions.  The\n"
            "                     projection is recorded in the stream (docs/IO.md)\n"
            "  --tiles N          stop at N tiles (sites)\n"
            "  --rms E[%%]         stop when E2 <= E percent of the amplitude\n"
            "  --max-error E[%%]   stop when Einf <= E percent of the amplitude\n"
            "                     (no stop option: stop when every error is <= Q/2, where\n"
            "                     rounding to the step Q gives the quantised input back)\n"
            "  --levels LIST|auto tile counts of the reported levels, e.g. 100,200,500;\n"
            "                     auto = 100,200,300,400,500,1000,2000,4000,... (default)\n"
            "  --select l2|linf|l2sum  refinement rule: l2 = the paper's (tile with the largest\n"
            "                     mean squared error, default), linf = the largest error\n"
            "                     anywhere (greedy insertion), l2sum = the tile with the\n"
            "                     largest total squared error (lowest E2 per tile count)\n"
            "  --report -|FILE.md|FILE.csv|FILE.json  where the table goes (default: stdout, md;\n"
            "                     stderr when -o is -)\n"
            "  --sites FILE.xyz   write the final level's sites as 'x y z' in input coordinates\n"
            "                     (z: the height each site carries, quantised with --quant)\n"
            "  --quant Q[%%]       heights are coded as multiples of Q (data units, or percent\n"
            "                     of the amplitude with %%); errors are measured against the\n"
            "                     input, so they include it.  Default: the data's own step\n"
            "                     when it is a power of ten >= amplitude/1000 (lossless),\n"
            "                     else the largest 1-2-5 number <= amplitude/1000 (adds at\n"
            "                     most 0.05 %% of the amplitude)\n"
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

/* Progress on a terminal: a bar when the stop is a tile count or an E2 bound (E2 falls
 * roughly geometrically, so its bar is on a log scale from the first report), else
 * the running counts. */
struct progress {
    size_t max_tiles;
    double rms_target, l2_first;
};

static int progress_cb(void *opaque, size_t tiles, double l2)
{
    struct progress *p = opaque;
    double frac = -1;
    if (p->l2_first <= 0)
        p->l2_first = l2;
    if (p->max_tiles)
        frac = (double)tiles / (double)p->max_tiles;
    else if (p->rms_target > 0 && p->l2_first > p->rms_target && l2 > 0)
        frac = log(p->l2_first / l2) / log(p->l2_first / p->rms_target);
    if (frac >= 0) {
        char bar[31];
        int i, nb = (int)(30 * (frac > 1 ? 1 : frac));
        for (i = 0; i < 30; i++)
            bar[i] = i < nb ? '#' : '.';
        bar[30] = 0;
        fprintf(stderr, "\rcompress [%s] %3.0f%%  %zu tiles, E2 %.4f %%   ", bar,
                100 * (frac > 1 ? 1 : frac), tiles, l2);
    } else {
        fprintf(stderr, "\rcompress: %zu tiles, E2 %.4f %%   ", tiles, l2);
    }
    return 0;
}

/* Amplitude of the finite values of zd or zf (0 if fewer than two distinct). */
static double amplitude(const double *zd, const float *zf, size_t n)
{
    double lo = INFINITY, hi = -INFINITY;
    size_t i;
    for (i = 0; i < n; i++) {
        double v = zd ? zd[i] : (double)zf[i];
        if (!isfinite(v))
            continue;
        lo = v < lo ? v : lo;
        hi = v > hi ? v : hi;
    }
    return hi > lo ? hi - lo : 0.0;
}

/* The value step in data units: --quant Q (absolute, or percent of the amplitude), or
 * the stream's default.  With no stop option, also the default stop: every error within
 * half a step. */
static int set_quant(struct vt_hierarchy_params *prm, double q, int pct, int stop_given,
                     const double *zd, const float *zf, size_t n)
{
    double amp = amplitude(zd, zf, n);
    if (q > 0)
        prm->quant_step = pct ? q / 100.0 * amp : q;
    else
        prm->quant_step = vt_stream_default_quant(zf, zd, n);
    if (!(prm->quant_step > 0))
        return -1;
    if (!stop_given && amp > 0)
        prm->max_err_pct = fmin(100.0, 50.0 * prm->quant_step / amp);
    return 0;
}

int vt_cmd_compress(int argc, char **argv)
{
    const char *cmd = "compress", *input = NULL, *report = "-", *sites = NULL, *output = NULL;
    const char *channel = NULL; /* --channel of an .exr input */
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
    double t0, quant = 0;
    int quant_pct = 0, stop_given = 0;
    char *rep = NULL;
    uint8_t *stream = NULL;
    size_t slen = 0;
    struct vt_stream_level_stats *stats = NULL;
    struct vt_cli_crs crs;
    struct vt_cli_geo cg;

    memset(&crs, 0, sizeof crs);
    memset(&cg, 0, sizeof cg);
    memset(&g, 0, sizeof g);
    memset(&pts, 0, sizeof pts);
    vt_hierarchy_params_default(&prm);
    for (a = 1; a < argc; a++) {
        const char *o = argv[a], *v = a + 1 < argc ? argv[a + 1] : NULL;
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) {
            compress_usage(stdout);
            free(levels);
            return VT_EXIT_OK;
        } else if (!strcmp(o, "-o") || !strcmp(o, "--output")) {
            if (!v)
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "-o needs a file name (or -)");
            output = v;
            a++;
        } else if (!strcmp(o, "--channel")) {
            if (!v || !*v) {
                free(levels);
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--channel needs an .exr channel name");
            }
            channel = v;
            a++;
        } else if (!strcmp(o, "--size")) {
            if (vt_cli_parse_wxh(v, VT_COORD_MAX, &w, &hh))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--size needs WxH, e.g. 336x459");
            a++;
        } else if (!strcmp(o, "--crs")) {
            if ((r = vt_cli_parse_crs(cmd, v, &crs)) != VT_EXIT_OK) {
                free(levels);
                return r;
            }
            a++;
        } else if (!strcmp(o, "--tiles")) {
            unsigned long long n;
            if (vt_cli_parse_size(v, 3, UINT32_MAX, &n))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--tiles needs a count >= 3");
            prm.max_tiles = (size_t)n;
            stop_given = 1;
            a++;
        } else if (!strcmp(o, "--rms")) {
            if (parse_pct(v, &prm.max_rms_pct))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--rms needs a percentage in (0, 100]");
            stop_given = 1;
            a++;
        } else if (!strcmp(o, "--max-error")) {
            if (parse_pct(v, &prm.max_err_pct))
                return vt_cli_fail(VT_EXIT_USAGE, cmd,
                                   "--max-error needs a percentage in (0, 100]");
            stop_given = 1;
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
            if (!v || (strcmp(v, "-") && !vt_cli_ends_with(v, ".md") &&
                       !vt_cli_ends_with(v, ".csv") && !vt_cli_ends_with(v, ".json")))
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
                !(quant < 1e290))
                return vt_cli_fail(VT_EXIT_USAGE, cmd,
                                   "--quant needs a positive step below 1e290, e.g. 0.5 or "
                                   "0.05%%");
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
    scattered = vt_cli_ends_with(input, ".xyz");
    if (!scattered && !vt_cli_is_raster(input)) {
        free(levels);
        return vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "%s: unknown input format (want .f32, .exr, .asc or .xyz)", input);
    }
    {
        struct vt_cli_raster_opts ro = { w, hh, channel };
        if ((code = vt_cli_raster_opts_check(cmd, input, &ro)) != VT_EXIT_OK) {
            free(levels);
            return code;
        }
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
        /* lon/lat: every point (no-data ones too, so that "point N" counts file points) */
        if (crs.given && (code = vt_cli_geo_points(cmd, input, &crs, &pts, &cg, quiet)))
            goto out;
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
        if (set_quant(&prm, quant, quant_pct, stop_given, z, NULL, k)) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: no usable value step", input);
            goto out;
        }
        r = vt_hierarchy_create_points(k, xy, z, &prm, NULL, &h, &bad);
    } else {
        struct vt_cli_raster_opts ro = { w, hh, channel };
        if ((code = vt_cli_read_raster(cmd, input, &ro, &g)) != VT_EXIT_OK)
            goto out; /* .f32 (+ .json or --size), .exr (--channel), .asc */
        if (crs.given && (code = vt_cli_geo_grid(cmd, input, &crs, &g, &prm, &cg, quiet)))
            goto out;
        if (set_quant(&prm, quant, quant_pct, stop_given, NULL, g.z, (size_t)g.w * g.h)) {
            code =
                vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %s (%zu of %zu samples are valid, %zu no-data)",
                            input, vt_strerror(VT_E_DEGENERATE), (size_t)g.w * g.h - g.nodata,
                            (size_t)g.w * g.h, g.nodata);
            goto out;
        }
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
    /* the hierarchy holds its own copy: the input's arrays are not needed any more */
    vt_io_grid_free(&g);
    vt_io_points_free(&pts);
    free(xy), free(z), free(keep);
    xy = NULL, z = NULL, keep = NULL;
    {
        struct progress pr = { prm.max_tiles, prm.max_rms_pct, 0 };
        r = vt_hierarchy_run(h, (!quiet && isatty(2)) ? progress_cb : NULL, &pr);
    }
    if (!quiet && isatty(2))
        fputc('\n', stderr);
    if (r != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %s: %s", input, vt_strerror(r),
                           vt_hierarchy_errmsg(h));
        goto out;
    }
    /* the refinement state goes before the stream's own (decoder-side) state comes */
    vt_hierarchy_trim(h);
    /* the stream: always made, so the table's sizes are real; kept with -o */
    {
        struct vt_stream_geometry geo;
        const char *base = strrchr(input, '/');
        size_t nb;
        memset(&geo, 0, sizeof geo);
        if (scattered) {
            geo.x0 = lat.x0, geo.y0 = lat.y0, geo.dx = geo.dy = lat.step;
            geo.decimals = lat.decimals;
        } else {
            geo.x0 = g.x0, geo.y0 = g.y0, geo.dx = g.dx, geo.dy = g.dy, geo.decimals = -100;
        }
        base = base ? base + 1 : input;
        nb = strcspn(base, ".");
        if (!scattered && g.name[0])
            snprintf(geo.name, sizeof geo.name, "%s", g.name);
        else
            snprintf(geo.name, sizeof geo.name, "%.*s", (int)(nb < 63 ? nb : 63), base);
        vt_cli_geo_geometry(&cg, &geo); /* --crs: plane origin, georeference record */
        stats = calloc(vt_hierarchy_level_count(h) + 1, sizeof *stats);
        if (!stats) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
            goto out;
        }
        r = vt_stream_encode(h, &geo, NULL, &stream, &slen, stats);
        if (r != VT_OK) {
            code = vt_cli_fail(
                VT_EXIT_DATA, cmd, "%s: cannot encode the stream: %s%s", input, vt_strerror(r),
                r == VT_E_RANGE ? " (heights too many steps from 0: raise --quant)" : "");
            goto out;
        }
    }

    /* outputs: stream, report and sites, made in memory, then written together (all
     * temporaries first, renamed only when every one is complete) */
    {
        enum vt_report_format fmt = vt_cli_report_format(report);
        struct vt_cli_buf tab = { NULL, 0, 0 }, b = { NULL, 0, 0 };
        struct vt_hierarchy_info info;
        struct vt_cli_level_row *rows;
        const char *paths[3];
        const void *data[3];
        size_t lens[3], nout = 0, nl = vt_hierarchy_level_count(h), i;
        int report_to_stderr = output && !strcmp(output, "-") && !strcmp(report, "-");
        vt_hierarchy_info(h, &info);
        rows = calloc(nl ? nl : 1, sizeof *rows);
        if (!rows) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
            goto out;
        }
        for (i = 0; i < nl; i++) {
            struct vt_level lv;
            vt_hierarchy_level(h, i, &lv);
            rows[i].tiles = lv.tiles;
            rows[i].linf_pct = lv.linf_pct, rows[i].l2_pct = lv.l2_pct;
            rows[i].bytes = stats[i].end_offset;
            rows[i].samples = info.samples;
        }
        r = vt_cli_level_table(fmt, nl, rows, &tab);
        free(rows);
        if (r) {
            vt_cli_buf_free(&tab);
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
            goto out;
        }
        if (output)
            paths[nout] = output, data[nout] = stream, lens[nout++] = slen;
        if (!report_to_stderr)
            paths[nout] = report, data[nout] = tab.p, lens[nout++] = tab.len;
        if (sites) {
            size_t ns;
            uint32_t *ss;
            vt_hierarchy_sites(h, NULL, 0, &ns);
            ss = malloc(ns * sizeof *ss + 1);
            if (!ss) {
                vt_cli_buf_free(&tab);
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
                    px = lat.x0 + cg.ox + (double)x * lat.step,
                    py = lat.y0 + cg.oy + (double)y * lat.step;
                else /* lattice point -> column, row (grids may be scaled) */
                    px = g.x0 + (double)(x / (int32_t)(prm.grid_sx ? prm.grid_sx : 1)) * g.dx,
                    py = g.y0 - (double)(y / (int32_t)(prm.grid_sy ? prm.grid_sy : 1)) * g.dy;
                if (cg.project && (code = vt_cli_geo_to_lonlat(cmd, sites, &cg, 1, &px, &py))) {
                    free(ss), vt_cli_buf_free(&b), vt_cli_buf_free(&tab);
                    goto out;
                }
                if (vt_cli_buf_xyz(&b, px, py, zz,
                                   cg.project  ? cg.ref.decimals
                                   : scattered ? lat.decimals
                                               : -1)) {
                    free(ss), vt_cli_buf_free(&b), vt_cli_buf_free(&tab);
                    code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
                    goto out;
                }
            }
            free(ss);
            paths[nout] = sites, data[nout] = b.p ? b.p : "", lens[nout++] = b.len;
        }
        r = vt_io_write_atomic_n(nout, paths, data, lens, err, sizeof err);
        if (r == VT_OK && report_to_stderr)
            fwrite(tab.p, 1, tab.len, stderr);
        vt_cli_buf_free(&b);
        vt_cli_buf_free(&tab);
        if (r != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
            goto out;
        }
    }
    if (!quiet) {
        struct vt_hierarchy_info info;
        double pb = 0, vb = 0;
        size_t i, nl = vt_hierarchy_level_count(h);
        vt_hierarchy_info(h, &info);
        for (i = 0; i < nl; i++)
            pb += stats[i].position_bits, vb += stats[i].value_bits;
        fprintf(stderr,
                "voroterra compress: %s: %zu samples (%zu no-data skipped), L0 %zu sites, "
                "%zu tiles, E2 %.4f %%, Einf %.4f %% of amplitude %g, step %g; %zu bytes "
                "(%.3f bits/sample, 1:%.1f vs 16-bit; per site %.2f position + %.2f value "
                "bits), %.3f s\n",
                input, info.samples, info.nodata + nodata_pts, info.hull_sites, info.tiles,
                info.l2_pct, info.linf_pct, info.amplitude, prm.quant_step, slen,
                8.0 * (double)slen / (double)info.samples,
                2.0 * (double)info.samples / (double)slen, pb / (double)info.tiles,
                vb / (double)info.tiles, now() - t0);
    }
out:
    vt_hierarchy_destroy(h);
    vt_io_grid_free(&g);
    vt_io_points_free(&pts);
    free(xy), free(z), free(keep), free(levels), free(rep), free(stream), free(stats);
    return code;
}
