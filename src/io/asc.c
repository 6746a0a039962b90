/*
 * asc.c - ESRI ASCII grids (.asc, "Arc/Info ASCII Grid"): a small header of key/value
 * lines, then nrows x ncols numbers, north row first.  The format has no formal
 * specification; this follows the common reading of it (as GDAL's AAIGrid driver does):
 * keys in any order and any case, xll/yll given for the corner or for the centre of
 * the lower-left cell, cellsize or separate dx/dy, values separated by any white space.
 */
#define _POSIX_C_SOURCE 200809L
#include "voroterra/io.h"
#include "voroterra/delaunay.h"
#include "io/io_internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* The largest grid accepted, as for .f32 (the hierarchy's sample index is 32-bit). */
#define ASC_MAX_SAMPLES ((uint64_t)1 << 31)

enum {
    K_NCOLS,
    K_NROWS,
    K_XLLCORNER,
    K_XLLCENTER,
    K_YLLCORNER,
    K_YLLCENTER,
    K_CELLSIZE,
    K_DX,
    K_DY,
    K_NODATA,
    K_COUNT
};
static const char *const key_names[K_COUNT] = { "ncols",       "nrows",     "xllcorner",
                                                "xllcenter",   "yllcorner", "yllcenter",
                                                "cellsize",    "dx",        "dy",
                                                "nodata_value" };

/* A cursor over the text that knows its line number. */
struct cursor {
    const char *p;
    size_t line;
};

static void skip_space(struct cursor *c)
{
    while (*c->p == ' ' || *c->p == '\t' || *c->p == '\r' || *c->p == '\n' || *c->p == '\f' ||
           *c->p == '\v') {
        if (*c->p == '\n')
            c->line++;
        c->p++;
    }
}

/* Length of the token at p (up to white space or the end). */
static size_t token_len(const char *p)
{
    size_t n = 0;
    while (p[n] && !strchr(" \t\r\n\f\v", p[n]))
        n++;
    return n;
}

/* The token as printable text for a message (at most 24 bytes, non-printables as '?'). */
static void show_token(char *buf, size_t cap, const char *p, size_t n)
{
    size_t i, k = 0;
    for (i = 0; i < n && k + 4 < cap && i < 24; i++)
        buf[k++] = (p[i] >= 0x20 && p[i] < 0x7f) ? p[i] : '?';
    if (i < n && k + 4 < cap)
        buf[k++] = '.', buf[k++] = '.', buf[k++] = '.';
    buf[k] = 0;
}

/* A number that fills the whole token; 0 on success.  A number beyond the double
 * range (1e400) reads as an infinity like 'inf' text does: *big (may be NULL) tells
 * the two apart. */
static int parse_number(const char *p, size_t n, double *v, int *big)
{
    char *end;
    if (n == 0)
        return -1;
    errno = 0;
    *v = strtod(p, &end);
    if (big)
        *big = errno == ERANGE && isinf(*v);
    return end == p + n ? 0 : -1;
}

static int starts_number(const char *p)
{
    return (*p >= '0' && *p <= '9') || *p == '-' || *p == '+' || *p == '.';
}

static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

int vt_io_read_asc(const char *path, struct vt_grid *g, char *err, size_t errcap)
{
    size_t len, n, i, k, nvals, vline;
    double kv[K_COUNT];
    size_t kline[K_COUNT];
    int have[K_COUNT] = { 0 };
    char *text, tok[32];
    struct cursor c;
    double dx, dy, nodata = 0;
    uint32_t w, h;
    int st;

    memset(g, 0, sizeof *g);
    text = vt__io_slurp(path, &len, err, errcap, &st);
    if (!text)
        return st;
    if (strlen(text) != len) {
        free(text);
        return vt__io_fail(err, errcap, VT_E_CORRUPT, "%s: not an ESRI ASCII grid (binary data)",
                           path);
    }
    c.p = text, c.line = 1;
    /* header: "key value" lines until the first line that starts with a number */
    for (;;) {
        size_t kl, vl;
        const char *key;
        skip_space(&c);
        if (!*c.p || starts_number(c.p))
            break;
        key = c.p;
        kl = token_len(key);
        for (k = 0; k < K_COUNT; k++)
            if (strlen(key_names[k]) == kl && !strncasecmp(key, key_names[k], kl))
                break;
        if (k == K_COUNT) {
            show_token(tok, sizeof tok, key, kl);
            free(text);
            return vt__io_fail(err, errcap, VT_E_CORRUPT,
                               "%s:%zu: unknown header key '%s' (want ncols, nrows, xllcorner or "
                               "xllcenter, yllcorner or yllcenter, cellsize or dx and dy, "
                               "NODATA_value)",
                               path, c.line, tok);
        }
        if (have[k]) {
            free(text);
            return vt__io_fail(err, errcap, VT_E_CORRUPT, "%s:%zu: %s given twice (also line %zu)",
                               path, c.line, key_names[k], kline[k]);
        }
        c.p += kl;
        while (*c.p == ' ' || *c.p == '\t')
            c.p++;
        vl = token_len(c.p);
        if (parse_number(c.p, vl, &kv[k], NULL) || !isfinite(kv[k])) {
            show_token(tok, sizeof tok, c.p, vl);
            free(text);
            return vt__io_fail(err, errcap, VT_E_CORRUPT, "%s:%zu: %s needs a number, got '%s'",
                               path, c.line, key_names[k], tok);
        }
        have[k] = 1, kline[k] = c.line;
        c.p += vl;
        while (*c.p == ' ' || *c.p == '\t' || *c.p == '\r')
            c.p++;
        if (*c.p && *c.p != '\n') {
            show_token(tok, sizeof tok, c.p, token_len(c.p));
            free(text);
            return vt__io_fail(err, errcap, VT_E_CORRUPT,
                               "%s:%zu: unexpected '%s' after the value of %s", path, c.line, tok,
                               key_names[k]);
        }
    }
    /* the header is complete: every required key, consistent */
    {
        const char *missing = NULL;
        if (!have[K_NCOLS])
            missing = "ncols";
        else if (!have[K_NROWS])
            missing = "nrows";
        else if (!have[K_XLLCORNER] && !have[K_XLLCENTER])
            missing = "xllcorner (or xllcenter)";
        else if (!have[K_YLLCORNER] && !have[K_YLLCENTER])
            missing = "yllcorner (or yllcenter)";
        else if (!have[K_CELLSIZE] && !(have[K_DX] && have[K_DY]))
            missing = "cellsize (or dx and dy)";
        if (missing) {
            free(text);
            return vt__io_fail(err, errcap, VT_E_CORRUPT, "%s:%zu: the header has no %s", path,
                               c.line, missing);
        }
    }
    if ((have[K_XLLCORNER] && have[K_XLLCENTER]) || (have[K_YLLCORNER] && have[K_YLLCENTER]) ||
        (have[K_CELLSIZE] && (have[K_DX] || have[K_DY])) || have[K_DX] != have[K_DY]) {
        free(text);
        return vt__io_fail(err, errcap, VT_E_CORRUPT,
                           "%s: the header mixes xllcorner/xllcenter, yllcorner/yllcenter or "
                           "cellsize/dx/dy",
                           path);
    }
    for (k = K_NCOLS; k <= K_NROWS; k++)
        if (!(kv[k] >= 1 && kv[k] == floor(kv[k]))) {
            free(text);
            return vt__io_fail(err, errcap, VT_E_CORRUPT,
                               "%s:%zu: %s must be a positive integer, got %g", path, kline[k],
                               key_names[k], kv[k]);
        }
    if (kv[K_NCOLS] > VT_COORD_MAX || kv[K_NROWS] > VT_COORD_MAX ||
        kv[K_NCOLS] * kv[K_NROWS] > (double)ASC_MAX_SAMPLES) {
        free(text);
        return vt__io_fail(err, errcap, VT_E_INVALID, "%s: grid %.0fx%.0f is too large", path,
                           kv[K_NCOLS], kv[K_NROWS]);
    }
    w = (uint32_t)kv[K_NCOLS], h = (uint32_t)kv[K_NROWS];
    dx = have[K_CELLSIZE] ? kv[K_CELLSIZE] : kv[K_DX];
    dy = have[K_CELLSIZE] ? kv[K_CELLSIZE] : kv[K_DY];
    if (!(dx > 0) || !(dy > 0)) {
        size_t l = have[K_CELLSIZE] ? kline[K_CELLSIZE] : kline[!(dx > 0) ? K_DX : K_DY];
        free(text);
        return vt__io_fail(err, errcap, VT_E_CORRUPT, "%s:%zu: the cell size must be positive",
                           path, l);
    }
    if (have[K_NODATA])
        nodata = kv[K_NODATA];
    /* sample (r, c) is the centre of cell (r, c); row 0 is the north row */
    g->dx = dx, g->dy = dy;
    g->x0 = have[K_XLLCENTER] ? kv[K_XLLCENTER] : kv[K_XLLCORNER] + 0.5 * dx;
    g->y0 = have[K_YLLCENTER] ? kv[K_YLLCENTER] + (double)(h - 1) * dy
                              : kv[K_YLLCORNER] + ((double)h - 0.5) * dy;
    n = (size_t)w * h;
    /* every value takes at least two bytes (a digit and a separator): a header that
     * promises more than the file can hold fails before the allocation */
    if (n - 1 > (len - (size_t)(c.p - text)) / 2) {
        size_t rest = len - (size_t)(c.p - text);
        free(text);
        return vt__io_fail(err, errcap, VT_E_CORRUPT,
                           "%s:%zu: too few values: ncols x nrows = %zu, but only %zu bytes follow "
                           "the header",
                           path, c.line, n, rest);
    }
    g->z = malloc(n * sizeof *g->z + 1);
    if (!g->z) {
        free(text);
        return vt__io_fail(err, errcap, VT_E_NOMEM, "%s: out of memory for %ux%u values", path, w,
                           h);
    }
    nvals = 0;
    vline = c.line;
    for (i = 0; i < n; i++) {
        size_t tl;
        double v;
        int big;
        skip_space(&c);
        if (!*c.p) {
            free(text);
            vt_io_grid_free(g);
            memset(g, 0, sizeof *g);
            return vt__io_fail(err, errcap, VT_E_CORRUPT,
                               "%s:%zu: too few values: the file ends after %zu of %ux%u = %zu",
                               path, vline, nvals, w, h, n);
        }
        tl = token_len(c.p);
        if (parse_number(c.p, tl, &v, &big)) {
            show_token(tok, sizeof tok, c.p, tl);
            free(text);
            vt_io_grid_free(g);
            memset(g, 0, sizeof *g);
            return vt__io_fail(err, errcap, VT_E_CORRUPT,
                               "%s:%zu: expected a number (value %zu of %zu), got '%s'", path,
                               c.line, nvals + 1, n, tok);
        }
        if ((isfinite(v) || big) && isinf((float)v)) { /* a number no float can hold */
            show_token(tok, sizeof tok, c.p, tl);
            free(text);
            vt_io_grid_free(g);
            memset(g, 0, sizeof *g);
            return vt__io_fail(err, errcap, VT_E_CORRUPT,
                               "%s:%zu: value %zu of %zu, '%s', is beyond the float range (3.4e38)",
                               path, c.line, nvals + 1, n, tok);
        }
        c.p += tl;
        nvals++;
        vline = c.line;
        /* no-data: the marker (as written, or as the float it rounds to: files written
         * from float rasters often print it with fewer digits) or a non-finite value */
        if (!isfinite(v) || (have[K_NODATA] && (v == nodata || (float)v == (float)nodata))) {
            g->z[i] = NAN;
            g->nodata++;
        } else {
            g->z[i] = (float)v;
        }
    }
    skip_space(&c);
    if (*c.p) {
        show_token(tok, sizeof tok, c.p, token_len(c.p));
        free(text);
        vt_io_grid_free(g);
        memset(g, 0, sizeof *g);
        return vt__io_fail(err, errcap, VT_E_CORRUPT,
                           "%s:%zu: more than ncols x nrows = %zu values ('%s' follows)", path,
                           c.line, n, tok);
    }
    free(text);
    g->w = w, g->h = h;
    {
        const char *b = strcmp(path, "-") ? base_name(path) : "stdin";
        size_t bl = strlen(b);
        if (bl > 4 && !strcasecmp(b + bl - 4, ".asc"))
            bl -= 4;
        snprintf(g->name, sizeof g->name, "%.*s", (int)(bl < 63 ? bl : 63), b);
    }
    return VT_OK;
}

/* ---- writing ---------------------------------------------------------------------- */

/* The shortest %.Ng (N = 6..9) that reads back as the same float. */
static void format_float(char *buf, size_t cap, float v)
{
    int prec;
    for (prec = 6; prec <= 9; prec++) {
        snprintf(buf, cap, "%.*g", prec, (double)v);
        if (strtof(buf, NULL) == v)
            return;
    }
}

/* The shortest %.Ng (N = 15..17) that reads back as the same double. */
static void format_double(char *buf, size_t cap, double v)
{
    int prec;
    for (prec = 15; prec <= 17; prec++) {
        snprintf(buf, cap, "%.*g", prec, v);
        if (strtod(buf, NULL) == v)
            return;
    }
}

/* Growing text buffer (local: the CLI's is not visible from src/io). */
struct text {
    char *p;
    size_t len, cap;
};

static int put(struct text *t, const char *s, size_t n)
{
    if (t->len + n + 1 > t->cap) {
        size_t nc = t->cap ? t->cap : 1 << 16;
        char *np;
        while (nc < t->len + n + 1)
            nc *= 2;
        np = realloc(t->p, nc);
        if (!np)
            return -1;
        t->p = np, t->cap = nc;
    }
    memcpy(t->p + t->len, s, n);
    t->len += n;
    t->p[t->len] = 0;
    return 0;
}

static int put_line(struct text *t, const char *key, const char *val)
{
    char line[128];
    int n = snprintf(line, sizeof line, "%-14s%s\n", key, val);
    return put(t, line, (size_t)n);
}

/* Whether lower-left values ll_x, ll_y read back (as the reader computes) to x0, y0. */
static int reads_back(const struct vt_grid *g, int centre, double *llx, double *lly)
{
    char bx[64], by[64];
    double x, y, rx, ry;
    if (centre) {
        x = g->x0, y = g->y0 - (double)(g->h - 1) * g->dy;
    } else {
        x = g->x0 - 0.5 * g->dx, y = g->y0 - ((double)g->h - 0.5) * g->dy;
    }
    format_double(bx, sizeof bx, x);
    format_double(by, sizeof by, y);
    x = strtod(bx, NULL), y = strtod(by, NULL);
    rx = centre ? x : x + 0.5 * g->dx;
    ry = centre ? y + (double)(g->h - 1) * g->dy : y + ((double)g->h - 0.5) * g->dy;
    *llx = x, *lly = y;
    return rx == g->x0 && ry == g->y0;
}

int vt_io_format_asc(const struct vt_grid *g, char **out, size_t *len, char *err, size_t errcap)
{
    struct text t = { NULL, 0, 0 };
    size_t i, n;
    char buf[64], bufy[64];
    double llx, lly, nodata = -9999;
    int centre = 0, clash = 1;
    uint32_t r, col;

    *out = NULL, *len = 0;
    if (!g || !g->z || g->w == 0 || g->h == 0)
        return vt__io_fail(err, errcap, VT_E_INVALID,
                           "an ESRI ASCII grid needs at least 1x1 samples");
    if (!(g->dx > 0) || !(g->dy > 0) || !isfinite(g->dx) || !isfinite(g->dy) || !isfinite(g->x0) ||
        !isfinite(g->y0))
        return vt__io_fail(err, errcap, VT_E_INVALID,
                           "an ESRI ASCII grid needs a finite origin and positive spacing");
    n = (size_t)g->w * g->h;
    /* a no-data marker that no sample equals */
    while (clash) {
        clash = 0;
        for (i = 0; i < n && !clash; i++)
            clash = g->z[i] == (float)nodata;
        if (clash)
            nodata = nodata * 10 - 9;
    }
    if (!reads_back(g, 0, &llx, &lly) && reads_back(g, 1, &llx, &lly))
        centre = 1;
    else
        reads_back(g, 0, &llx, &lly);
    snprintf(buf, sizeof buf, "%u", g->w);
    if (put_line(&t, "ncols", buf))
        goto nomem;
    snprintf(buf, sizeof buf, "%u", g->h);
    if (put_line(&t, "nrows", buf))
        goto nomem;
    format_double(buf, sizeof buf, llx);
    format_double(bufy, sizeof bufy, lly);
    if (put_line(&t, centre ? "xllcenter" : "xllcorner", buf) ||
        put_line(&t, centre ? "yllcenter" : "yllcorner", bufy))
        goto nomem;
    format_double(buf, sizeof buf, g->dx);
    if (g->dx == g->dy) {
        if (put_line(&t, "cellsize", buf))
            goto nomem;
    } else {
        format_double(bufy, sizeof bufy, g->dy);
        if (put_line(&t, "dx", buf) || put_line(&t, "dy", bufy))
            goto nomem;
    }
    format_double(buf, sizeof buf, nodata);
    if (put_line(&t, "NODATA_value", buf))
        goto nomem;
    for (r = 0; r < g->h; r++) {
        for (col = 0; col < g->w; col++) {
            float v = g->z[(size_t)r * g->w + col];
            if (isfinite(v))
                format_float(buf + 1, sizeof buf - 1, v);
            else
                format_double(buf + 1, sizeof buf - 1, nodata);
            buf[0] = ' ';
            if (put(&t, col ? buf : buf + 1, strlen(buf) - (col ? 0 : 1)))
                goto nomem;
        }
        if (put(&t, "\n", 1))
            goto nomem;
    }
    *out = t.p, *len = t.len;
    return VT_OK;
nomem:
    free(t.p);
    return vt__io_fail(err, errcap, VT_E_NOMEM, "out of memory formatting a %ux%u grid", g->w,
                       g->h);
}

int vt_io_write_asc(const char *path, const struct vt_grid *g, char *err, size_t errcap)
{
    char *text;
    size_t len;
    int r = vt_io_format_asc(g, &text, &len, err, errcap);
    if (r != VT_OK) {
        /* name the file the message is about */
        if (err && errcap) {
            char tmp[512];
            snprintf(tmp, sizeof tmp, "%s", err);
            snprintf(err, errcap, "%s: %s", path, tmp);
        }
        return r;
    }
    r = vt_io_write_atomic(path, text, len, err, errcap);
    free(text);
    return r;
}
