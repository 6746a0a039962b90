/*
 * cmd_info.c - `voroterra info`: the header of a progressive stream and its level
 * table (the encoder's figures), and how many levels actually decode.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "voroterra/decoder.h"
#include "voroterra/geo.h"

static const char *cmd = "info";

static void info_usage(FILE *f)
{
    fprintf(f, "usage: voroterra info IN.vtz [--json]\n"
               "\n"
               "Print the header of the progressive stream IN.vtz ('-' = stdin): format version,\n"
               "kind, raster size or lattice, origin and spacing, samples, no-data, height range,\n"
               "quantisation step, the encoder's rule and stop options, the georeference record\n"
               "(its key=value lines, docs/IO.md: projection, input lon/lat, ground spacing),\n"
               "header sizes, and the level table with the encoder's errors (percent of the\n"
               "amplitude):\n"
               "  level | tiles | E∞ %% | E₂ %% | bytes | cumulative bytes\n"
               "(level: the 0-based index 'decode --level' takes; bytes: the level's chunk;\n"
               "cumulative bytes: the stream prefix that decodes it).  The whole stream is\n"
               "decoded to count the levels that are complete, so a truncated or damaged\n"
               "stream is described as long as its header is intact.\n"
               "\n"
               "  --json   one JSON object instead of text\n"
               "\n"
               "Exit status: 0 ok (also for a truncated stream with a complete header), 1 usage,\n"
               "2 data or I/O error (no readable header).\n");
}

static const char *select_name(int s)
{
    switch (s) {
    case VT_SELECT_L2: return "l2";
    case VT_SELECT_LINF: return "linf";
    case VT_SELECT_L2SUM: return "l2sum";
    default: return "unknown";
    }
}

static void num(char *buf, size_t cap, double v)
{
    vt_cli_format_double(buf, cap, v, -1);
}

static int stop_text(struct vt_cli_buf *b, const struct vt_stream_info *i)
{
    int r = 0, any = 0;
    char s[64];
    if (i->max_tiles)
        r |= vt_cli_buf_printf(b, "tiles %llu", (unsigned long long)i->max_tiles), any = 1;
    if (i->max_rms_pct > 0) {
        num(s, sizeof s, i->max_rms_pct);
        r |= vt_cli_buf_printf(b, "%srms %s %%", any ? ", " : "", s), any = 1;
    }
    if (i->max_err_pct > 0) {
        num(s, sizeof s, i->max_err_pct);
        r |= vt_cli_buf_printf(b, "%smax-error %s %%", any ? ", " : "", s), any = 1;
    }
    if (!any)
        r |= vt_cli_buf_printf(b, "none (until every error is zero)");
    return r;
}

/* The georeference record's key=value lines (docs/IO.md), one per line, indented. */
static int georef_text(struct vt_cli_buf *b, const char *rec)
{
    const char *pos = rec ? rec : "";
    char key[64], val[256];
    int r = 0, st;
    while ((st = vt_georef_next(&pos, key, sizeof key, val, sizeof val)) != VT_E_NOT_FOUND)
        r |= st == VT_OK ? vt_cli_buf_printf(b, "  %-16s%s\n", key, val)
                         : vt_cli_buf_printf(b, "  (a line that is not key=value)\n");
    return r;
}

/* The same as a JSON object of strings. */
static int georef_json(struct vt_cli_buf *b, const char *rec)
{
    const char *pos = rec ? rec : "";
    char key[64], val[256];
    int r = 0, st, first = 1;
    r |= vt_cli_buf_printf(b, "{");
    while ((st = vt_georef_next(&pos, key, sizeof key, val, sizeof val)) != VT_E_NOT_FOUND) {
        if (st != VT_OK)
            continue;
        r |= vt_cli_buf_printf(b, "%s", first ? "" : ",");
        r |= vt_cli_buf_json_string(b, key);
        r |= vt_cli_buf_printf(b, ":");
        r |= vt_cli_buf_json_string(b, val);
        first = 0;
    }
    return r | vt_cli_buf_printf(b, "}");
}

static int text_report(struct vt_cli_buf *b, const char *input, size_t len,
                       const struct vt_stream_info *i, const vt_decoder *d, size_t done, int st)
{
    char s1[64], s2[64], s3[64], s4[64], lt[128];
    size_t k;
    int r = 0;
    r |= vt_cli_buf_printf(b, "file              %s (%zu bytes)\n",
                           strcmp(input, "-") ? input : "stdin", len);
    r |= vt_cli_buf_printf(b, "format            %u.%u\n", i->version_major, i->version_minor);
    r |= vt_cli_buf_printf(b, "name              %s\n", i->geo.name[0] ? i->geo.name : "-");
    if (i->kind == VT_STREAM_GRID) {
        r |= vt_cli_buf_printf(b, "kind              grid\n");
        r |= vt_cli_buf_printf(b, "size              %u x %u (%llu samples)\n", i->width, i->height,
                               (unsigned long long)i->width * i->height);
        num(s1, sizeof s1, i->geo.x0), num(s2, sizeof s2, i->geo.y0);
        r |= vt_cli_buf_printf(b, "origin            x0 %s, y0 %s (sample row 0, column 0)\n", s1,
                               s2);
        num(s1, sizeof s1, i->geo.dx), num(s2, sizeof s2, i->geo.dy);
        r |= vt_cli_buf_printf(b, "spacing           dx %s, dy %s (x = x0 + c*dx, y = y0 - r*dy)\n",
                               s1, s2);
        if (i->grid_sx != 1 || i->grid_sy != 1)
            r |= vt_cli_buf_printf(b,
                                   "lattice scale     sx %u, sy %u (column c, row r at lattice "
                                   "point (c*sx, r*sy))\n",
                                   (unsigned)i->grid_sx, (unsigned)i->grid_sy);
    } else {
        r |= vt_cli_buf_printf(b, "kind              points (scattered)\n");
        num(s1, sizeof s1, i->geo.dx);
        if (i->geo.decimals > -100)
            r |= vt_cli_buf_printf(b, "lattice           step %s (10^%d)\n", s1, -i->geo.decimals);
        else
            r |= vt_cli_buf_printf(b, "lattice           step %s\n", s1);
        num(s1, sizeof s1, i->geo.x0), num(s2, sizeof s2, i->geo.y0);
        r |= vt_cli_buf_printf(
            b, "origin            x0 %s, y0 %s (x = x0 + X*step, y = y0 + Y*step)\n", s1, s2);
        /* on a decimal lattice, with the input's digits */
        vt_cli_format_double(s1, sizeof s1, i->geo.x0 + (double)i->bbox[0] * i->geo.dx,
                             i->geo.decimals);
        vt_cli_format_double(s2, sizeof s2, i->geo.x0 + (double)i->bbox[2] * i->geo.dx,
                             i->geo.decimals);
        vt_cli_format_double(s3, sizeof s3, i->geo.y0 + (double)i->bbox[1] * i->geo.dy,
                             i->geo.decimals);
        vt_cli_format_double(s4, sizeof s4, i->geo.y0 + (double)i->bbox[3] * i->geo.dy,
                             i->geo.decimals);
        r |= vt_cli_buf_printf(
            b, "bounding box      x %s .. %s, y %s .. %s (lattice %ld..%ld, %ld..%ld)\n", s1, s2,
            s3, s4, (long)i->bbox[0], (long)i->bbox[2], (long)i->bbox[1], (long)i->bbox[3]);
    }
    r |= vt_cli_buf_printf(b, "samples           %llu\n", (unsigned long long)i->samples);
    r |= vt_cli_buf_printf(b, "no-data           %llu\n", (unsigned long long)i->nodata);
    num(s1, sizeof s1, i->zmin), num(s2, sizeof s2, i->zmax), num(s3, sizeof s3, i->amplitude);
    r |= vt_cli_buf_printf(b, "heights           zmin %s, zmax %s, amplitude %s\n", s1, s2, s3);
    num(s1, sizeof s1, i->quant);
    r |= vt_cli_buf_printf(b, "quant step        %s\n", s1);
    r |= vt_cli_buf_printf(b, "encoder           select %s, stop: ", select_name(i->select));
    r |= stop_text(b, i);
    r |= vt_cli_buf_printf(b, "\ngeoreference      %zu bytes\n", i->georef_len);
    r |= georef_text(b, i->geo.georef);
    r |= vt_cli_buf_printf(b, "header            %zu bytes\n", i->header_bytes);
    r |= vt_cli_buf_printf(b, "levels            %zu\n\n", i->nlevels);
    r |= vt_cli_buf_printf(b, "| level | tiles | E∞ %% | E₂ %% | bytes | cumulative bytes |\n"
                              "|---:|---:|---:|---:|---:|---:|\n");
    for (k = 0; k < i->nlevels; k++) {
        struct vt_stream_level l;
        if (vt_decoder_level_info(d, k, &l) != VT_OK)
            break;
        r |= vt_cli_buf_printf(b, "| %zu | %zu | %.4f | %.4f | %llu | %llu |\n", k, l.tiles,
                               l.linf_pct, l.l2_pct, (unsigned long long)l.chunk_bytes,
                               (unsigned long long)l.end_offset);
    }
    if (st == VT_OK) {
        r |= vt_cli_buf_printf(b, "\ncomplete levels: %zu of %zu\n", done, i->nlevels);
    } else {
        vt_cli_levels_text(lt, sizeof lt, done, i->nlevels);
        r |= vt_cli_buf_printf(b, "\ncomplete levels: %zu of %zu (%s: %s)\n", done, i->nlevels,
                               st == VT_E_TRUNCATED ? "truncated" : "damaged",
                               vt_cli_decoder_problem(d, st));
    }
    return r;
}

static int json_report(struct vt_cli_buf *b, const char *input, size_t len,
                       const struct vt_stream_info *i, const vt_decoder *d, size_t done, int st)
{
    char s[8][64];
    size_t k;
    int r = 0;
    r |= vt_cli_buf_printf(b, "{\"file\":");
    r |= vt_cli_buf_json_string(b, strcmp(input, "-") ? input : "-");
    r |= vt_cli_buf_printf(b, ",\"file_bytes\":%zu,\"version\":\"%u.%u\",\"name\":", len,
                           i->version_major, i->version_minor);
    r |= vt_cli_buf_json_string(b, i->geo.name);
    num(s[0], 64, i->geo.x0), num(s[1], 64, i->geo.y0), num(s[2], 64, i->geo.dx);
    num(s[3], 64, i->geo.dy), num(s[4], 64, i->zmin), num(s[5], 64, i->zmax);
    num(s[6], 64, i->amplitude), num(s[7], 64, i->quant);
    r |= vt_cli_buf_printf(
        b,
        ",\"kind\":\"%s\",\"width\":%u,\"height\":%u,\"grid_sx\":%u,\"grid_sy\":%u,\"bbox\":[%ld,%"
        "ld,%ld,%ld],\"x0\":%s,"
        "\"y0\":%s,\"dx\":%s,\"dy\":%s,\"decimals\":%d,\"samples\":%llu,\"nodata\":%llu,"
        "\"zmin\":%s,\"zmax\":%s,\"amplitude\":%s,\"quant\":%s,\"select\":\"%s\","
        "\"max_tiles\":%llu,",
        i->kind == VT_STREAM_GRID ? "grid" : "points", i->width, i->height, (unsigned)i->grid_sx,
        (unsigned)i->grid_sy, (long)i->bbox[0], (long)i->bbox[1], (long)i->bbox[2],
        (long)i->bbox[3], s[0], s[1], s[2], s[3], i->geo.decimals, (unsigned long long)i->samples,
        (unsigned long long)i->nodata, s[4], s[5], s[6], s[7], select_name(i->select),
        (unsigned long long)i->max_tiles);
    num(s[0], 64, i->max_rms_pct), num(s[1], 64, i->max_err_pct);
    r |= vt_cli_buf_printf(b,
                           "\"max_rms_pct\":%s,\"max_err_pct\":%s,\"georef_bytes\":%zu,"
                           "\"georef\":",
                           s[0], s[1], i->georef_len);
    r |= georef_json(b, i->geo.georef);
    r |= vt_cli_buf_printf(b, ",\"header_bytes\":%zu,\"levels\":[", i->header_bytes);
    for (k = 0; k < i->nlevels; k++) {
        struct vt_stream_level l;
        if (vt_decoder_level_info(d, k, &l) != VT_OK)
            break;
        num(s[0], 64, l.linf_pct), num(s[1], 64, l.l2_pct);
        num(s[2], 64, l.linf), num(s[3], 64, l.rms);
        r |= vt_cli_buf_printf(b,
                               "%s{\"level\":%zu,\"tiles\":%zu,\"linf_pct\":%s,\"l2_pct\":%s,"
                               "\"linf\":%s,\"rms\":%s,\"bytes\":%llu,\"end_offset\":%llu}",
                               k ? "," : "", k, l.tiles, s[0], s[1], s[2], s[3],
                               (unsigned long long)l.chunk_bytes, (unsigned long long)l.end_offset);
    }
    r |= vt_cli_buf_printf(b, "],\"complete_levels\":%zu,\"status\":\"%s\",\"message\":", done,
                           st == VT_OK            ? "ok"
                           : st == VT_E_TRUNCATED ? "truncated"
                                                  : "damaged");
    r |= vt_cli_buf_json_string(b, st == VT_OK ? "" : vt_cli_decoder_problem(d, st));
    r |= vt_cli_buf_printf(b, "}\n");
    return r;
}

int vt_cmd_info(int argc, char **argv)
{
    const char *input = NULL;
    int a, json = 0, code = VT_EXIT_OK, st;
    uint8_t *data = NULL;
    size_t len = 0;
    vt_decoder *d = NULL;
    struct vt_stream_info info;
    struct vt_cli_buf out = { NULL, 0, 0 };
    char err[1024];

    for (a = 1; a < argc; a++) {
        const char *o = argv[a];
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) {
            info_usage(stdout);
            return VT_EXIT_OK;
        } else if (!strcmp(o, "--json")) {
            json = 1;
        } else if (o[0] == '-' && o[1]) {
            vt_cli_fail(VT_EXIT_USAGE, cmd, "unknown option '%s'", o);
            info_usage(stderr);
            return VT_EXIT_USAGE;
        } else if (!input) {
            input = o;
        } else {
            return vt_cli_fail(VT_EXIT_USAGE, cmd, "more than one input ('%s', '%s')", input, o);
        }
    }
    if (!input) {
        vt_cli_fail(VT_EXIT_USAGE, cmd, "no input stream");
        info_usage(stderr);
        return VT_EXIT_USAGE;
    }
    if ((st = vt_cli_read_file(input, &data, &len, err, sizeof err)) != VT_OK)
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
    if ((st = vt_decoder_create(NULL, &d)) != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", vt_strerror(st));
        goto out;
    }
    /* the whole stream, so that the complete levels are known, not only the listed ones */
    st = vt_cli_decode_bytes(d, data, len, NULL);
    if (vt_decoder_info(d, &info) != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: no readable header: %s", input,
                           vt_cli_decoder_problem(d, st));
        goto out;
    }
    if ((json ? json_report : text_report)(&out, input, len, &info, d, vt_decoder_levels_done(d),
                                           st)) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
        goto out;
    }
    if (fwrite(out.p, 1, out.len, stdout) != out.len || fflush(stdout) != 0)
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "stdout: write error");
out:
    vt_decoder_destroy(d);
    vt_cli_buf_free(&out);
    free(data);
    return code;
}
