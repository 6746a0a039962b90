/*
 * cmd_report.c - `voroterra report`: recompute the error table of a progressive
 * stream independently of the encoder: decode every level, evaluate the
 * reconstruction at the original samples, compare with the original values.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "voroterra/decoder.h"
#include "voroterra/delaunay.h"
#include "voroterra/io.h"

static const char *cmd = "report";

static void report_usage(FILE *f)
{
    fprintf(
        f, "usage: voroterra report IN.vtz --against ORIGINAL [--size WxH]\n"
           "                        [--report -|FILE.md|FILE.csv|FILE.json] [--quiet]\n"
           "\n"
           "Decode every level of the progressive stream IN.vtz ('-' = stdin), evaluate its\n"
           "reconstruction at the original samples and print, per level:\n"
           "  tiles | E∞ %% | E₂ %% | bytes | bits/sample | ratio\n"
           "with error = original - reconstruction, E∞ = 100 max|error| / amplitude,\n"
           "E₂ = 100 sqrt(mean error²) / amplitude (amplitude = zmax - zmin of the header),\n"
           "bytes = the stream prefix that decodes the level, bits/sample = 8 bytes / samples\n"
           "and ratio = 2 samples / bytes (against a 16-bit raw DEM).  The same table as\n"
           "'voroterra compress -o', recomputed from the stream alone; a line on stderr gives\n"
           "the largest difference from the encoder's figures recorded in the header.\n"
           "\n"
           "  --against ORIGINAL  grid streams: the input grid, NAME.f32 with NAME.json or\n"
           "                      --size WxH (its size and no-data must match the stream);\n"
           "                      scattered streams: the input NAME.xyz (points with a\n"
           "                      non-finite z are skipped and counted)\n"
           "  --size WxH          grid size of a bare .f32 (overrides any .json)\n"
           "  --report -|FILE.md|FILE.csv|FILE.json  where the table goes (default: stdout, md)\n"
           "  --quiet             no comparison line on stderr\n"
           "\n"
           "Exit status: 0 ok, 1 usage, 2 data or I/O error (a stream that does not decode\n"
           "completely included; 'voroterra info' describes it); on failure nothing is written.\n");
}

struct ctx {
    const char *input, *against;
    int grid; /* ORIGINAL is a grid (else points) */
    const struct vt_grid *g;
    double *xy, *z; /* points: [2n], [n] (finite z only) */
    size_t n, merged;
    double *rec; /* evaluation buffer */
    int started, code;
    struct vt_stream_info info;
    struct vt_cli_level_row *rows;
    size_t nrows;
    size_t compared, outside;
    double dlinf, dl2; /* largest difference from the header's figures */
};

static double pct(double amp, double v)
{
    return amp > 0 ? 100.0 * v / amp : 0.0;
}

struct lkey {
    double x, y;
    size_t i;
};

static int cmp_lkey(const void *a, const void *b)
{
    const struct lkey *p = a, *q = b;
    if (p->x != q->x)
        return p->x < q->x ? -1 : 1;
    if (p->y != q->y)
        return p->y < q->y ? -1 : 1;
    return (p->i > q->i) - (p->i < q->i);
}

/*
 * Put the original's points where the encoder measured them: on the stream's lattice,
 * X = round((x - x0) / step) as vt_io_quantise does, evaluated at x0 + X*step (which
 * the decoder maps back to X exactly), and drop every point that shares a lattice
 * position with an earlier one (the encoder kept the first).  On a decimal lattice
 * this only removes rounding noise; on a non-decimal one (step = extent / (2^30 - 1))
 * input positions lie up to half a step off the lattice, and evaluating there would
 * not be the encoder's sample.
 */
static int snap_points(struct ctx *c)
{
    const struct vt_stream_geometry *g = &c->info.geo;
    struct lkey *t;
    uint8_t *drop;
    size_t i, k = 0;
    if (!(g->dx > 0) || !isfinite(g->dx) || !isfinite(g->x0) || !isfinite(g->y0) || c->n == 0)
        return 0;
    t = malloc(c->n * sizeof *t);
    drop = calloc(c->n, 1);
    if (!t || !drop) {
        free(t), free(drop);
        return -1;
    }
    for (i = 0; i < c->n; i++) {
        t[i].x = fmin(nearbyint((c->xy[2 * i] - g->x0) / g->dx), VT_COORD_MAX);
        t[i].y = fmin(nearbyint((c->xy[2 * i + 1] - g->y0) / g->dx), VT_COORD_MAX);
        t[i].i = i;
    }
    qsort(t, c->n, sizeof *t, cmp_lkey);
    for (i = 1; i < c->n; i++)
        if (t[i].x == t[i - 1].x && t[i].y == t[i - 1].y)
            drop[t[i].i] = 1;
    for (i = 0; i < c->n; i++)
        if (!drop[i]) {
            double u = nearbyint((c->xy[2 * i] - g->x0) / g->dx);
            double v = nearbyint((c->xy[2 * i + 1] - g->y0) / g->dx);
            c->xy[2 * k] = g->x0 + fmin(u, VT_COORD_MAX) * g->dx;
            c->xy[2 * k + 1] = g->y0 + fmin(v, VT_COORD_MAX) * g->dx;
            c->z[k++] = c->z[i];
        }
    c->merged = c->n - k;
    c->n = k;
    free(t), free(drop);
    return 0;
}

/* First level: the header is known - check that ORIGINAL belongs to this stream. */
static int start(struct ctx *c, vt_decoder *d)
{
    const struct vt_stream_info *i = &c->info;
    size_t n;
    c->started = 1;
    if (vt_decoder_info(d, &c->info) != VT_OK)
        return c->code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: header not available", c->input);
    if (i->kind == VT_STREAM_GRID && !c->grid)
        return c->code = vt_cli_fail(VT_EXIT_USAGE, cmd,
                                     "%s is a grid stream: --against needs the grid (.f32 with "
                                     ".json or --size), not %s",
                                     c->input, c->against);
    if (i->kind != VT_STREAM_GRID && c->grid)
        return c->code = vt_cli_fail(VT_EXIT_USAGE, cmd,
                                     "%s is a scattered stream: --against needs its points "
                                     "(.xyz), not %s",
                                     c->input, c->against);
    if (c->grid) {
        const uint8_t *mask = vt_decoder_valid_mask(d);
        size_t k, bad = 0, first = 0;
        if (c->g->w != i->width || c->g->h != i->height)
            return c->code =
                       vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %ux%u samples, but %s is a %ux%u grid",
                                   c->against, c->g->w, c->g->h, c->input, i->width, i->height);
        n = (size_t)c->g->w * c->g->h;
        /* the original's no-data must be the stream's (a NULL mask: every sample valid) */
        for (k = 0; k < n; k++) {
            int orig = !isnan(c->g->z[k]), strm = mask ? mask[k] != 0 : 1;
            if (orig != strm && bad++ == 0)
                first = k;
        }
        if (bad) {
            int orig = !isnan(c->g->z[first]);
            return c->code = vt_cli_fail(
                       VT_EXIT_DATA, cmd,
                       "%s: no-data differs from %s's mask at %zu samples, first at row %zu, "
                       "column %zu (%s in the original, %s in the stream)",
                       c->against, c->input, bad, first / c->g->w, first % c->g->w,
                       orig ? "data" : "no-data", orig ? "no-data" : "data");
        }
    } else {
        if (snap_points(c))
            return c->code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
        n = c->n;
    }
    c->rows = calloc(i->nlevels + 1, sizeof *c->rows);
    c->rec = malloc((n ? n : 1) * sizeof *c->rec);
    if (!c->rows || !c->rec)
        return c->code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
    return 0;
}

static int on_level(void *opaque, vt_decoder *d, size_t level)
{
    struct ctx *c = opaque;
    struct vt_stream_level lv;
    struct vt_cli_level_row *row;
    double amp, linf = 0, sum = 0;
    size_t k, m = 0, nout = 0, ns;
    int st;
    if (!c->started && start(c, d))
        return 1;
    if (level >= c->info.nlevels || level != c->nrows ||
        vt_decoder_level_info(d, level, &lv) != VT_OK) {
        c->code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: level %zu is not in the level table",
                              c->input, level);
        return 1;
    }
    ns = vt_decoder_site_count(d);
    if (ns != lv.tiles) {
        c->code = vt_cli_fail(VT_EXIT_DATA, cmd,
                              "%s: level %zu decodes to %zu sites, but the header lists %zu tiles",
                              c->input, level, ns, lv.tiles);
        return 1;
    }
    st = c->grid ? vt_decoder_eval_samples(d, c->rec)
                 : (c->n ? vt_decoder_eval_points(d, c->n, c->xy, c->rec, &nout) : VT_OK);
    if (st != VT_OK) {
        c->code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: cannot evaluate level %zu at %s: %s",
                              c->input, level, c->against, vt_cli_decoder_problem(d, st));
        return 1;
    }
    /* the definitions of the encoder (docs/HIERARCHY.md): error = original -
     * reconstruction in double, E∞ = max |error|, E₂ = sqrt(mean error²), both in percent
     * of the header's amplitude; samples in index order */
    if (c->grid) {
        size_t n = (size_t)c->g->w * c->g->h;
        for (k = 0; k < n; k++) {
            double e;
            if (isnan(c->g->z[k]))
                continue;
            if (!isfinite(c->rec[k])) {
                c->code = vt_cli_fail(VT_EXIT_DATA, cmd,
                                      "%s: level %zu has no value at row %zu, column %zu, which "
                                      "holds data",
                                      c->input, level, k / c->g->w, k % c->g->w);
                return 1;
            }
            e = (double)c->g->z[k] - c->rec[k];
            linf = fabs(e) > linf ? fabs(e) : linf;
            sum += e * e;
            m++;
        }
    } else {
        for (k = 0; k < c->n; k++) {
            double e;
            if (isnan(c->rec[k]))
                continue; /* outside the sites' hull: counted in nout */
            e = c->z[k] - c->rec[k];
            linf = fabs(e) > linf ? fabs(e) : linf;
            sum += e * e;
            m++;
        }
    }
    amp = c->info.zmax - c->info.zmin;
    row = &c->rows[c->nrows++];
    row->tiles = lv.tiles;
    row->linf_pct = pct(amp, linf);
    row->l2_pct = pct(amp, m ? sqrt(sum / (double)m) : 0.0);
    row->bytes = lv.end_offset;
    row->samples = c->info.samples;
    c->compared = m, c->outside = nout;
    if (fabs(row->linf_pct - lv.linf_pct) > c->dlinf)
        c->dlinf = fabs(row->linf_pct - lv.linf_pct);
    if (fabs(row->l2_pct - lv.l2_pct) > c->dl2)
        c->dl2 = fabs(row->l2_pct - lv.l2_pct);
    return 0;
}

int vt_cmd_report(int argc, char **argv)
{
    const char *input = NULL, *against = NULL, *report = "-";
    unsigned long w = 0, h = 0;
    int a, quiet = 0, code = VT_EXIT_OK, st;
    struct vt_grid g;
    struct vt_points pts;
    struct ctx c;
    double *xy = NULL, *z = NULL;
    size_t skipped = 0, len = 0, k;
    uint8_t *data = NULL;
    vt_decoder *d = NULL;
    struct vt_cli_buf out = { NULL, 0, 0 };
    char err[1024];

    memset(&g, 0, sizeof g);
    memset(&pts, 0, sizeof pts);
    memset(&c, 0, sizeof c);
    for (a = 1; a < argc; a++) {
        const char *o = argv[a], *v = a + 1 < argc ? argv[a + 1] : NULL;
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) {
            report_usage(stdout);
            return VT_EXIT_OK;
        } else if (!strcmp(o, "--against")) {
            if (!v || !*v)
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--against needs the original input file");
            against = v;
            a++;
        } else if (!strcmp(o, "--size")) {
            if (vt_cli_parse_wxh(v, VT_COORD_MAX, &w, &h))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--size needs WxH, e.g. 336x459");
            a++;
        } else if (!strcmp(o, "--report")) {
            if (!v || !vt_cli_report_path_ok(v))
                return vt_cli_fail(VT_EXIT_USAGE, cmd,
                                   "--report needs -, FILE.md, FILE.csv or FILE.json");
            report = v;
            a++;
        } else if (!strcmp(o, "--quiet") || !strcmp(o, "-q")) {
            quiet = 1;
        } else if (o[0] == '-' && o[1]) {
            vt_cli_fail(VT_EXIT_USAGE, cmd, "unknown option '%s'", o);
            report_usage(stderr);
            return VT_EXIT_USAGE;
        } else if (!input) {
            input = o;
        } else {
            return vt_cli_fail(VT_EXIT_USAGE, cmd, "more than one input ('%s', '%s')", input, o);
        }
    }
    if (!input) {
        vt_cli_fail(VT_EXIT_USAGE, cmd, "no input stream");
        report_usage(stderr);
        return VT_EXIT_USAGE;
    }
    if (!against)
        return vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "no original: give --against ORIGINAL.f32 or ORIGINAL.xyz");
    if (!strcmp(input, "-") && !strcmp(against, "-"))
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "the stream and the original cannot both be stdin");
    c.input = input, c.against = against;
    c.grid = vt_cli_ends_with(against, ".f32");
    if (!c.grid && !vt_cli_ends_with(against, ".xyz") && strcmp(against, "-"))
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "%s: unknown original format (want .f32 or .xyz)",
                           against);

    /* the original */
    if (c.grid) {
        if ((st = vt_io_read_f32(against, (uint32_t)w, (uint32_t)h, &g, err, sizeof err)) != VT_OK)
            return vt_cli_fail(st == VT_E_INVALID ? VT_EXIT_USAGE : VT_EXIT_DATA, cmd, "%s", err);
        c.g = &g;
    } else {
        if ((st = vt_io_read_xyz(against, &pts, err, sizeof err)) != VT_OK)
            return vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
        xy = malloc(2 * pts.n * sizeof *xy + 1);
        z = malloc(pts.n * sizeof *z + 1);
        if (!xy || !z) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: out of memory", against);
            goto out;
        }
        for (k = 0; k < pts.n; k++) {
            if (!isfinite(pts.z[k])) {
                skipped++;
                continue;
            }
            xy[2 * c.n] = pts.x[k], xy[2 * c.n + 1] = pts.y[k], z[c.n++] = pts.z[k];
        }
        c.xy = xy, c.z = z;
    }

    /* the stream, every level */
    if ((st = vt_cli_read_file(input, &data, &len, err, sizeof err)) != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
        goto out;
    }
    if ((st = vt_decoder_create(NULL, &d)) != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", vt_strerror(st));
        goto out;
    }
    vt_decoder_set_callback(d, on_level, &c);
    st = vt_cli_decode_bytes(d, data, len, &c.code);
    if (c.code) {
        code = c.code;
        goto out;
    }
    if (st != VT_OK || !c.started || c.nrows != c.info.nlevels) {
        struct vt_stream_info info;
        char lt[128];
        if (vt_decoder_info(d, &info) != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %s", input, vt_cli_decoder_problem(d, st));
        } else {
            vt_cli_levels_text(lt, sizeof lt, vt_decoder_levels_done(d), info.nlevels);
            code = vt_cli_fail(VT_EXIT_DATA, cmd,
                               "%s: the stream does not decode completely (%s): %s; no report "
                               "written",
                               input, vt_cli_decoder_problem(d, st), lt);
        }
        goto out;
    }

    if (vt_cli_level_table(vt_cli_report_format(report), c.nrows, c.rows, &out)) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
        goto out;
    }
    if ((st = vt_io_write_atomic(report, out.p, out.len, err, sizeof err)) != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
        goto out;
    }
    if (skipped)
        vt_cli_fail(0, cmd, "note: %s: skipped %zu point(s) with a non-finite z (no-data)", against,
                    skipped);
    if (c.merged)
        vt_cli_fail(0, cmd,
                    "note: %s: skipped %zu point(s) that share a lattice position with an earlier "
                    "point (as the encoder did)",
                    against, c.merged);
    if (c.outside)
        vt_cli_fail(0, cmd, "note: %s: %zu point(s) lie outside the stream's hull, not compared",
                    against, c.outside);
    if (c.compared != c.info.samples)
        vt_cli_fail(0, cmd,
                    "note: compared at %zu samples, but the encoder measured %llu (bits/sample "
                    "and ratio use the encoder's count)",
                    c.compared, (unsigned long long)c.info.samples);
    if (!quiet)
        fprintf(stderr,
                "voroterra report: %s against %s: %zu levels, %zu samples; largest difference "
                "from the encoder's figures in the header: E∞ %.3g %%, E₂ %.3g %% (of "
                "amplitude)\n",
                strcmp(input, "-") ? input : "stdin", against, c.nrows, c.compared, c.dlinf, c.dl2);
out:
    vt_decoder_destroy(d);
    vt_io_grid_free(&g);
    vt_io_points_free(&pts);
    vt_cli_buf_free(&out);
    free(c.rows), free(c.rec), free(xy), free(z), free(data);
    return code;
}
