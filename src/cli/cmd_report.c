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
#include "cli/plot.h"
#include "voroterra/decoder.h"
#include "voroterra/delaunay.h"
#include "voroterra/io.h"

static const char *cmd = "report";

static void report_usage(FILE *f)
{
    fprintf(
        f, "usage: voroterra report IN.vtz --against ORIGINAL [--size WxH | --channel NAME]\n"
           "                        [--report -|FILE.md|FILE.csv|FILE.json]\n"
           "                        [--plot FILE.svg|FILE.png] [--quiet]\n"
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
           "                      --size WxH, NAME.exr or NAME.asc, read as compress reads it\n"
           "                      (its size and no-data must match the stream);\n"
           "                      scattered streams: the input NAME.xyz (points with a\n"
           "                      non-finite z are skipped and counted)\n"
           "  --size WxH          grid size of a bare .f32 (overrides any .json)\n"
           "  --channel NAME      the channel of an .exr original (default: Z, else Y, else\n"
           "                      the only channel)\n"
           "  --report -|FILE.md|FILE.csv|FILE.json  where the table goes (default: stdout, md)\n"
           "  --plot FILE.svg|FILE.png  also draw the table: E₂ %% and E∞ %% against tiles on\n"
           "                      log-log axes, titled with the data set's name (zero errors\n"
           "                      cannot be drawn on a log axis and are left out, with a note)\n"
           "  --quiet             no comparison line on stderr\n"
           "\n"
           "Exit status: 0 ok, 1 usage, 2 data or I/O error (a stream that does not decode\n"
           "completely included; 'voroterra info' describes it); on failure nothing is written.\n");
}

struct ctx {
    const char *input;
    struct vt_cli_original *o; /* ORIGINAL (vt_cli_original_match'ed in start) */
    double *rec;               /* evaluation buffer */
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

/* First level: the header is known - check that ORIGINAL belongs to this stream. */
static int start(struct ctx *c, vt_decoder *d)
{
    size_t n;
    int code;
    c->started = 1;
    if (vt_decoder_info(d, &c->info) != VT_OK)
        return c->code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: header not available", c->input);
    if ((code = vt_cli_original_match(cmd, c->o, c->input, d)) != VT_EXIT_OK)
        return c->code = code;
    n = c->o->grid ? (size_t)c->o->g.w * c->o->g.h : c->o->n;
    c->rows = calloc(c->info.nlevels + 1, sizeof *c->rows);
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
    st = c->o->grid
             ? vt_decoder_eval_samples(d, c->rec)
             : (c->o->n ? vt_decoder_eval_points(d, c->o->n, c->o->xy, c->rec, &nout) : VT_OK);
    if (st != VT_OK) {
        c->code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: cannot evaluate level %zu at %s: %s",
                              c->input, level, c->o->path, vt_cli_decoder_problem(d, st));
        return 1;
    }
    /* the definitions of the encoder (docs/HIERARCHY.md): error = original -
     * reconstruction in double, E∞ = max |error|, E₂ = sqrt(mean error²), both in percent
     * of the header's amplitude; samples in index order */
    if (c->o->grid) {
        const struct vt_grid *g = &c->o->g;
        size_t n = (size_t)g->w * g->h;
        for (k = 0; k < n; k++) {
            double e;
            if (isnan(g->z[k]))
                continue;
            if (!isfinite(c->rec[k])) {
                c->code = vt_cli_fail(VT_EXIT_DATA, cmd,
                                      "%s: level %zu has no value at row %zu, column %zu, which "
                                      "holds data",
                                      c->input, level, k / g->w, k % g->w);
                return 1;
            }
            e = (double)g->z[k] - c->rec[k];
            linf = fabs(e) > linf ? fabs(e) : linf;
            sum += e * e;
            m++;
        }
    } else {
        for (k = 0; k < c->o->n; k++) {
            double e;
            if (isnan(c->rec[k]))
                continue; /* outside the sites' hull: counted in nout */
            e = c->o->z[k] - c->rec[k];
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

/* The error-vs-tiles chart of the table (--plot): E₂ and E∞ in percent against tiles,
 * log-log, as the bytes of FILE.svg or FILE.png. */
static int error_plot(const struct ctx *c, const char *path, uint8_t **bytes, size_t *len)
{
    double *x = malloc((c->nrows + 1) * sizeof *x), *y2 = malloc((c->nrows + 1) * sizeof *y2);
    double *yi = malloc((c->nrows + 1) * sizeof *yi);
    struct vt_cli_series ser[2];
    struct vt_cli_chart ch;
    char title[160], name[96], err[1024];
    size_t k, skipped = 0;
    int st, code = VT_EXIT_OK;
    if (!x || !y2 || !yi) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: out of memory", path);
        goto out;
    }
    for (k = 0; k < c->nrows; k++)
        x[k] = (double)c->rows[k].tiles, y2[k] = c->rows[k].l2_pct, yi[k] = c->rows[k].linf_pct;
    if (c->info.geo.name[0]) {
        snprintf(name, sizeof name, "%s", c->info.geo.name);
    } else {
        const char *b = strcmp(c->input, "-") ? strrchr(c->input, '/') : NULL;
        snprintf(name, sizeof name, "%s", !strcmp(c->input, "-") ? "stdin" : b ? b + 1 : c->input);
        if (vt_cli_ends_with(name, ".vtz"))
            name[strlen(name) - 4] = 0;
    }
    snprintf(title, sizeof title, "%s: error vs tiles", name);
    ser[0].name = "E₂ %", ser[0].n = c->nrows, ser[0].x = x, ser[0].y = y2;
    ser[1].name = "E∞ %", ser[1].n = c->nrows, ser[1].x = x, ser[1].y = yi;
    memset(&ch, 0, sizeof ch);
    ch.title = title, ch.xlabel = "tiles", ch.ylabel = "error, % of amplitude";
    ch.logx = ch.logy = 1;
    ch.nseries = 2, ch.series = ser;
    st = vt_cli_chart_encode(&ch, path, bytes, len, &skipped, err, sizeof err);
    if (st != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
        goto out;
    }
    if (skipped)
        vt_cli_fail(0, cmd, "note: %s: %zu zero error(s) not drawn on the log axis", path, skipped);
out:
    free(x), free(y2), free(yi);
    return code;
}

int vt_cmd_report(int argc, char **argv)
{
    const char *input = NULL, *against = NULL, *report = "-", *plot = NULL;
    const char *channel = NULL; /* --channel of an .exr original */
    unsigned long w = 0, h = 0;
    int a, quiet = 0, code = VT_EXIT_OK, st;
    struct vt_cli_original orig;
    struct ctx c;
    size_t len = 0;
    uint8_t *data = NULL, *pbytes = NULL;
    size_t plen = 0;
    vt_decoder *d = NULL;
    struct vt_cli_buf out = { NULL, 0, 0 };
    char err[1024];

    memset(&orig, 0, sizeof orig);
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
        } else if (!strcmp(o, "--channel")) {
            if (!v || !*v)
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--channel needs an .exr channel name");
            channel = v;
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
        } else if (!strcmp(o, "--plot")) {
            if (!v || !vt_cli_chart_path_ok(v))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--plot needs FILE.svg or FILE.png");
            plot = v;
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
                           "no original: give --against ORIGINAL (.f32, .exr, .asc or .xyz)");
    if (!strcmp(input, "-") && !strcmp(against, "-"))
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "the stream and the original cannot both be stdin");
    c.input = input;
    /* the original */
    {
        struct vt_cli_raster_opts ro = { w, h, channel };
        if ((code = vt_cli_original_read_raster(cmd, against, &ro, &orig)) != VT_EXIT_OK)
            goto out;
    }
    c.o = &orig;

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
    if (plot) {
        /* the table and its plot are written together: both or neither */
        const char *paths[2] = { report, plot };
        const void *bufs[2];
        size_t lens[2];
        if ((code = error_plot(&c, plot, &pbytes, &plen)) != VT_EXIT_OK)
            goto out;
        bufs[0] = out.p, bufs[1] = pbytes, lens[0] = out.len, lens[1] = plen;
        st = vt_io_write_atomic_n(2, paths, bufs, lens, err, sizeof err);
    } else {
        st = vt_io_write_atomic(report, out.p, out.len, err, sizeof err);
    }
    if (st != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
        goto out;
    }
    if (orig.nonfinite)
        vt_cli_fail(0, cmd, "note: %s: skipped %zu point(s) with a non-finite z (no-data)", against,
                    orig.nonfinite);
    if (orig.merged)
        vt_cli_fail(0, cmd,
                    "note: %s: skipped %zu point(s) that share a lattice position with an earlier "
                    "point (as the encoder did)",
                    against, orig.merged);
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
    vt_cli_original_free(&orig);
    vt_cli_buf_free(&out);
    free(c.rows), free(c.rec), free(data), free(pbytes);
    return code;
}
