/*
 * cli_util.c - helpers shared by the commands: growing buffers, reading a whole file
 * or stdin, round-trip number formatting, xyz lines, and the per-level table of
 * `compress` and `report`.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "voroterra/status.h"

int vt_cli_ends_with(const char *s, const char *suf)
{
    size_t a = strlen(s), b = strlen(suf);
    return a >= b && !strcmp(s + a - b, suf);
}

static int buf_reserve(struct vt_cli_buf *b, size_t extra)
{
    size_t nc;
    char *np;
    if (extra >= SIZE_MAX - b->len)
        return -1;
    if (b->len + extra + 1 <= b->cap)
        return 0;
    nc = b->cap ? b->cap : 4096;
    while (nc < b->len + extra + 1) {
        if (nc > SIZE_MAX / 2)
            return -1;
        nc *= 2;
    }
    np = realloc(b->p, nc);
    if (!np)
        return -1;
    b->p = np, b->cap = nc;
    return 0;
}

int vt_cli_buf_printf(struct vt_cli_buf *b, const char *fmt, ...)
{
    va_list ap;
    int n;
    char small[256];
    va_start(ap, fmt);
    n = vsnprintf(small, sizeof small, fmt, ap);
    va_end(ap);
    if (n < 0 || buf_reserve(b, (size_t)n))
        return -1;
    if ((size_t)n < sizeof small) {
        memcpy(b->p + b->len, small, (size_t)n + 1);
    } else {
        va_start(ap, fmt);
        vsnprintf(b->p + b->len, (size_t)n + 1, fmt, ap);
        va_end(ap);
    }
    b->len += (size_t)n;
    return 0;
}

int vt_cli_buf_append(struct vt_cli_buf *b, const void *data, size_t len)
{
    if (buf_reserve(b, len))
        return -1;
    if (len)
        memcpy(b->p + b->len, data, len);
    b->len += len;
    b->p[b->len] = 0;
    return 0;
}

void vt_cli_buf_free(struct vt_cli_buf *b)
{
    free(b->p);
    b->p = NULL, b->len = b->cap = 0;
}

int vt_cli_read_file(const char *path, uint8_t **data, size_t *len, char *err, size_t errcap)
{
    int is_stdin = !strcmp(path, "-");
    FILE *f = is_stdin ? stdin : fopen(path, "rb");
    struct vt_cli_buf b = { NULL, 0, 0 };
    const char *name = is_stdin ? "stdin" : path;
    int code = VT_OK;
    *data = NULL, *len = 0;
    if (!f) {
        snprintf(err, errcap, "%s: cannot open: %s", name, strerror(errno));
        return VT_E_IO;
    }
    for (;;) {
        size_t got;
        if (buf_reserve(&b, 65536)) {
            snprintf(err, errcap, "%s: out of memory", name);
            code = VT_E_NOMEM;
            goto out;
        }
        got = fread(b.p + b.len, 1, 65536, f);
        b.len += got;
        b.p[b.len] = 0;
        if (got < 65536)
            break;
    }
    if (ferror(f)) {
        snprintf(err, errcap, "%s: read error: %s", name, strerror(errno));
        code = VT_E_IO;
        goto out;
    }
    *data = (uint8_t *)b.p, *len = b.len;
    b.p = NULL;
out:
    if (!is_stdin)
        fclose(f);
    vt_cli_buf_free(&b);
    return code;
}

void vt_cli_format_double(char *buf, size_t cap, double v, int decimals)
{
    int prec;
    if (isnan(v)) {
        snprintf(buf, cap, "nan");
        return;
    }
    if (isinf(v)) {
        snprintf(buf, cap, "%s", v > 0 ? "inf" : "-inf");
        return;
    }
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

int vt_cli_buf_xyz(struct vt_cli_buf *b, double x, double y, double z, int decimals)
{
    char sx[64], sy[64], sz[64];
    vt_cli_format_double(sx, sizeof sx, x, decimals);
    vt_cli_format_double(sy, sizeof sy, y, decimals);
    vt_cli_format_double(sz, sizeof sz, z, -1);
    return vt_cli_buf_printf(b, "%s %s %s\n", sx, sy, sz);
}

int vt_cli_buf_json_string(struct vt_cli_buf *b, const char *s)
{
    if (vt_cli_buf_append(b, "\"", 1))
        return -1;
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        int r;
        if (c == '"' || c == '\\')
            r = vt_cli_buf_printf(b, "\\%c", c);
        else if (c < 0x20)
            r = vt_cli_buf_printf(b, "\\u%04x", c);
        else
            r = vt_cli_buf_append(b, s, 1);
        if (r)
            return -1;
    }
    return vt_cli_buf_append(b, "\"", 1);
}

enum vt_report_format vt_cli_report_format(const char *path)
{
    if (vt_cli_ends_with(path, ".csv"))
        return VT_REPORT_CSV;
    if (vt_cli_ends_with(path, ".json"))
        return VT_REPORT_JSON;
    return VT_REPORT_MD;
}

int vt_cli_report_path_ok(const char *path)
{
    return !strcmp(path, "-") || vt_cli_ends_with(path, ".md") || vt_cli_ends_with(path, ".csv") ||
           vt_cli_ends_with(path, ".json");
}

/* The derived columns, as text ("" when undefined; the caller picks the placeholder). */
static void derived(const struct vt_cli_level_row *r, char *bps, char *ratio, size_t cap)
{
    bps[0] = ratio[0] = 0;
    if (r->samples)
        snprintf(bps, cap, "%.3f", 8.0 * (double)r->bytes / (double)r->samples);
    if (r->bytes)
        snprintf(ratio, cap, "%.1f", 2.0 * (double)r->samples / (double)r->bytes);
}

int vt_cli_level_table(enum vt_report_format fmt, size_t n, const struct vt_cli_level_row *rows,
                       struct vt_cli_buf *out)
{
    size_t k;
    int r = 0;
    switch (fmt) {
    case VT_REPORT_MD:
        r = vt_cli_buf_printf(out, "| tiles | E∞ %% | E₂ %% | bytes | bits/sample | ratio |\n"
                                   "|---:|---:|---:|---:|---:|---:|\n");
        break;
    case VT_REPORT_CSV:
        r = vt_cli_buf_printf(out, "tiles,linf_pct,l2_pct,bytes,bits_per_sample,ratio\n");
        break;
    case VT_REPORT_JSON: r = vt_cli_buf_printf(out, "{\"levels\":["); break;
    default: return -1;
    }
    for (k = 0; k < n && !r; k++) {
        const struct vt_cli_level_row *l = &rows[k];
        char bps[64], ratio[64];
        derived(l, bps, ratio, sizeof bps);
        switch (fmt) {
        case VT_REPORT_MD:
            r = vt_cli_buf_printf(out, "| %zu | %.4f | %.4f | %llu | %s | %s |\n", l->tiles,
                                  l->linf_pct, l->l2_pct, (unsigned long long)l->bytes,
                                  *bps ? bps : "-", *ratio ? ratio : "-");
            break;
        case VT_REPORT_CSV:
            r = vt_cli_buf_printf(out, "%zu,%.4f,%.4f,%llu,%s,%s\n", l->tiles, l->linf_pct,
                                  l->l2_pct, (unsigned long long)l->bytes, bps, ratio);
            break;
        case VT_REPORT_JSON:
            r = vt_cli_buf_printf(out,
                                  "%s{\"tiles\":%zu,\"linf_pct\":%.4f,\"l2_pct\":%.4f,"
                                  "\"bytes\":%llu,\"bits_per_sample\":%s,\"ratio\":%s}",
                                  k ? "," : "", l->tiles, l->linf_pct, l->l2_pct,
                                  (unsigned long long)l->bytes, *bps ? bps : "null",
                                  *ratio ? ratio : "null");
            break;
        }
    }
    if (!r && fmt == VT_REPORT_JSON)
        r = vt_cli_buf_printf(out, "]}\n");
    return r ? -1 : 0;
}

/* ---- decoding helpers --------------------------------------------------------- */

int vt_cli_decode_bytes(vt_decoder *d, const uint8_t *data, size_t len, const int *stop)
{
    size_t pos = 0;
    int st = VT_OK, fin;
    /* 64 KiB pieces: the decoder sees chunks split at arbitrary points, as from a pipe */
    while (pos < len && st == VT_OK && !(stop && *stop)) {
        size_t k = len - pos < VT_CLI_FEED_CHUNK ? len - pos : VT_CLI_FEED_CHUNK;
        st = vt_decoder_feed(d, data + pos, k);
        pos += k;
    }
    fin = vt_decoder_finish(d);
    return st != VT_OK ? st : fin;
}

const char *vt_cli_decoder_problem(const vt_decoder *d, int status)
{
    const char *m = d ? vt_decoder_errmsg(d) : NULL;
    return m && *m ? m : vt_strerror(status);
}

void vt_cli_levels_text(char *buf, size_t cap, size_t done, size_t total)
{
    if (done == 0)
        snprintf(buf, cap, "none of its %zu levels is complete", total);
    else if (done == 1)
        snprintf(buf, cap, "only level 0 of 0..%zu is complete", total ? total - 1 : 0);
    else
        snprintf(buf, cap, "levels 0..%zu of 0..%zu are complete", done - 1, total ? total - 1 : 0);
}
