/*
 * plot.c - charts: layout into drawing primitives, then SVG text or an RGB raster.
 *
 * Layout.  The canvas holds the title on top, the plot area with its frame, ticks,
 * tick labels and axis labels, and the legend to the right of the plot area (outside
 * it, so that it never hides data).  Linear axes get "nice" ticks (steps of 1, 2 or 5
 * times a power of ten, about five of them); logarithmic axes get a tick at every
 * decade, labelled (every n-th decade beyond eight), minor ticks at 2..9 times each
 * decade up to eight decades, and labels at 2 and 5 as well when the data spans a
 * single decade.  Axis-aligned lines lie on pixel centres so that they stay crisp.
 *
 * Rasterisation.  Every shape is drawn as a coverage mask - for each pixel, how much of
 * it the shape covers, from the distance of the pixel's centre to the shape (lines:
 * distance to the segment against half the width; discs: to the centre; convex
 * polygons: the largest signed distance to an edge line; rectangles: exact overlap) -
 * and the mask is blended into the image with the shape's colour.  Masks keep the
 * maximum over a shape's parts, so a polyline's joints are not blended twice.  Text
 * uses the bitmap font of plot_font.c at twice its size (capitals 14 pixels high);
 * digits written as sub- or superscripts are the plain digits at half that size.
 * The SVG renders the same primitives with a system sans-serif font of about the same
 * size, so its text is positioned, not measured, by the layout.
 */
#define _POSIX_C_SOURCE 200809L
#include <assert.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/plot.h"
#include "voroterra/io.h"

enum { P_LINE, P_RECT, P_MARK, P_TEXT, P_BEGIN, P_END };
enum { A_START, A_MIDDLE, A_END };
enum { M_CIRCLE, M_SQUARE, M_TRIANGLE, M_DIAMOND, M_TRIANGLE_DOWN, M_COUNT };

/* Text: font scale 2, so a glyph advances 12 pixels and capitals are 14 high. */
#define FONT_SCALE 2
#define ADVANCE (6 * FONT_SCALE)
#define CAP_H (7 * FONT_SCALE)
#define SVG_FONT "DejaVu Sans, Verdana, Arial, sans-serif"
#define SVG_FONT_PX 14

/* Series colours and the neutral greys of the frame, grid and text. */
static const uint32_t palette[] = { 0x1b5e9e, 0xc8413c, 0x2e8540, 0xd98c10,
                                    0x6a4c93, 0x3a3a3a, 0x0f8b8d, 0x9c6644 };
#define NPALETTE (sizeof palette / sizeof palette[0])
#define C_TEXT 0x202020u
#define C_FRAME 0x404040u
#define C_GRID 0xdcdcdcu
#define C_GRID_MINOR 0xefefefu
#define C_WHITE 0xffffffu

struct prim {
    int kind;
    uint32_t rgb;
    double width;             /* P_LINE, P_RECT: stroke width (P_RECT: 0 = filled) */
    size_t p0, np;            /* P_LINE: points pts[2*p0 .. 2*(p0 + np)) */
    double x, y, w, h;        /* P_RECT: corner, size; P_MARK: centre, w = radius; P_TEXT: anchor */
    int shape;                /* P_MARK: M_* */
    int anchor, rotate, bold; /* P_TEXT */
    char *text;               /* P_TEXT: UTF-8; P_BEGIN: data-name (or NULL); P_MARK: tooltip */
    double vx, vy;            /* P_MARK with a tooltip: the data values */
    const char *cls;          /* SVG class (NULL = none) */
};

struct drawing {
    uint32_t w, h;
    struct prim *p;
    size_t n, cap;
    double *pts;
    size_t npts, ptscap;
    int oom;
};

static struct prim *add(struct drawing *d, int kind)
{
    struct prim *p;
    if (d->oom)
        return NULL;
    if (d->n == d->cap) {
        size_t nc = d->cap ? 2 * d->cap : 256;
        struct prim *np = realloc(d->p, nc * sizeof *np);
        if (!np) {
            d->oom = 1;
            return NULL;
        }
        d->p = np, d->cap = nc;
    }
    p = &d->p[d->n++];
    memset(p, 0, sizeof *p);
    p->kind = kind;
    return p;
}

static int add_pt(struct drawing *d, double x, double y)
{
    if (d->oom)
        return -1;
    if (d->npts == d->ptscap) {
        size_t nc = d->ptscap ? 2 * d->ptscap : 1024;
        double *np = realloc(d->pts, 2 * nc * sizeof *np);
        if (!np) {
            d->oom = 1;
            return -1;
        }
        d->pts = np, d->ptscap = nc;
    }
    d->pts[2 * d->npts] = x, d->pts[2 * d->npts + 1] = y;
    d->npts++;
    return 0;
}

static char *dup_text(struct drawing *d, const char *s)
{
    size_t n = strlen(s);
    char *t = malloc(n + 1);
    if (!t) {
        d->oom = 1;
        return NULL;
    }
    memcpy(t, s, n + 1);
    return t;
}

static void drawing_free(struct drawing *d)
{
    size_t i;
    for (i = 0; i < d->n; i++)
        free(d->p[i].text);
    free(d->p), free(d->pts);
    memset(d, 0, sizeof *d);
}

/* Pixel-centre position of an axis-aligned line near v (keeps 1-pixel lines crisp). */
static double crisp(double v)
{
    return floor(v) + 0.5;
}

static void line(struct drawing *d, double x0, double y0, double x1, double y1, double width,
                 uint32_t rgb, const char *cls)
{
    struct prim *p = add(d, P_LINE);
    if (!p)
        return;
    p->rgb = rgb, p->width = width, p->cls = cls, p->p0 = d->npts, p->np = 2;
    add_pt(d, x0, y0);
    add_pt(d, x1, y1);
}

static void rect(struct drawing *d, double x, double y, double w, double h, double stroke,
                 uint32_t rgb, const char *cls)
{
    struct prim *p = add(d, P_RECT);
    if (!p)
        return;
    p->x = x, p->y = y, p->w = w, p->h = h, p->width = stroke, p->rgb = rgb, p->cls = cls;
}

static void text(struct drawing *d, double x, double y, const char *s, int anchor, int rotate,
                 int bold, uint32_t rgb, const char *cls)
{
    struct prim *p = add(d, P_TEXT);
    if (!p)
        return;
    p->x = x, p->y = y, p->anchor = anchor, p->rotate = rotate, p->bold = bold, p->rgb = rgb;
    p->cls = cls;
    p->text = dup_text(d, s);
}

static void group(struct drawing *d, const char *cls, const char *name)
{
    struct prim *p = add(d, P_BEGIN);
    if (!p)
        return;
    p->cls = cls;
    if (name)
        p->text = dup_text(d, name);
}

static void group_end(struct drawing *d)
{
    add(d, P_END);
}

/* ---- text metrics (the bitmap font's; the SVG uses them for placement only) ------- */

/* Digit of a sub- or superscript code point, or -1. */
static int script_digit(uint32_t c, int *sub)
{
    *sub = 0;
    if (c >= 0x2080 && c <= 0x2089) {
        *sub = 1;
        return (int)(c - 0x2080);
    }
    if (c == 0x2070)
        return 0;
    if (c == 0xb9)
        return 1;
    if (c == 0xb2 || c == 0xb3)
        return (int)(c - 0xb0);
    if (c >= 0x2074 && c <= 0x2079)
        return (int)(c - 0x2070);
    return -1;
}

static double text_width(const char *s)
{
    double w = 0;
    int sub;
    while (*s) {
        uint32_t c = vt_cli_utf8_next(&s);
        w += script_digit(c, &sub) >= 0 ? ADVANCE / 2 : ADVANCE;
    }
    return w > 0 ? w - FONT_SCALE : 0; /* no gap after the last glyph */
}

/* s cut (on a code point boundary) to at most maxw pixels, ".." marking a cut. */
static void fit_text(char *s, double maxw)
{
    size_t keep;
    const char *p;
    if (text_width(s) <= maxw)
        return;
    for (keep = strlen(s); keep > 0; keep--) {
        char buf[512];
        if ((s[keep] & 0xc0) == 0x80)
            continue; /* inside a code point */
        if (keep + 3 > sizeof buf)
            continue;
        memcpy(buf, s, keep);
        memcpy(buf + keep, "..", 3);
        p = buf;
        if (text_width(p) <= maxw) {
            memcpy(s, buf, keep + 3);
            return;
        }
    }
    strcpy(s, "..");
}

/* ---- axes ----------------------------------------------------------------------- */

#define MAX_TICKS 160

struct tick {
    double u;       /* position in axis units (log axes: log10 of the value) */
    int major;      /* 1 = major (grid line, longer tick), 0 = minor */
    char label[32]; /* "" = none */
};

struct axis {
    int log;
    double a0, a1;     /* range in axis units */
    double pix0, pix1; /* canvas positions of a0, a1 */
    struct tick t[MAX_TICKS];
    size_t nt;
};

/* The canvas position of axis unit u.  Halved first: a range from -1e308 to 1e308 has a
 * width beyond the double range (halving is exact above the subnormals). */
static double unit_pos(const struct axis *a, double u)
{
    return a->pix0 + (u / 2 - a->a0 / 2) / (a->a1 / 2 - a->a0 / 2) * (a->pix1 - a->pix0);
}

static double axis_pos(const struct axis *a, double v)
{
    return unit_pos(a, a->log ? log10(v) : v);
}

/* 10^k, correctly rounded. */
static double pow10i(int k)
{
    char b[16];
    snprintf(b, sizeof b, "1e%d", k);
    return strtod(b, NULL);
}

/* m * 10^k as a tick label: plain decimals from 10^-5 to 10^6, else "me-7". */
static void log_label(char *buf, size_t cap, int m, int k)
{
    if (k >= 0 && k <= 6)
        snprintf(buf, cap, "%.0f", m * pow10i(k));
    else if (k < 0 && k >= -5)
        snprintf(buf, cap, "%.*f", -k, m * pow10i(k));
    else
        snprintf(buf, cap, "%de%d", m, k);
}

static void add_tick(struct axis *a, double u, int major, const char *label)
{
    if (a->nt >= MAX_TICKS)
        return;
    a->t[a->nt].u = u, a->t[a->nt].major = major;
    snprintf(a->t[a->nt].label, sizeof a->t[a->nt].label, "%s", label ? label : "");
    a->nt++;
}

static void log_axis(struct axis *a, double lo, double hi)
{
    int d0 = (int)floor(log10(lo)), d1 = (int)ceil(log10(hi)), k, m, every;
    char lab[32];
    /* exact decade bounds: 10^d0 <= lo and hi <= 10^d1 */
    while (d0 > -330 && pow10i(d0) > lo)
        d0--;
    while (d0 < 330 && pow10i(d0 + 1) <= lo)
        d0++;
    while (d1 < 330 && pow10i(d1) < hi)
        d1++;
    while (d1 > d0 + 1 && pow10i(d1 - 1) >= hi)
        d1--;
    if (d1 <= d0)
        d1 = d0 + 1;
    a->log = 1, a->a0 = d0, a->a1 = d1, a->nt = 0;
    every = (d1 - d0 + 7) / 8;
    for (k = d0; k <= d1; k++) {
        log_label(lab, sizeof lab, 1, k);
        add_tick(a, k, 1, (k - d0) % every == 0 ? lab : NULL);
        if (k == d1 || d1 - d0 > 8)
            continue;
        for (m = 2; m <= 9; m++) {
            log_label(lab, sizeof lab, m, k);
            add_tick(a, k + log10(m), 0, d1 - d0 == 1 && (m == 2 || m == 5) ? lab : NULL);
        }
    }
}

static void lin_axis(struct axis *a, double lo, double hi)
{
    double span, raw, mag, step, t0, t1, k, big;
    int dec;
    if (!(hi > lo)) { /* one value: 10 % of it either side (not beyond the double range) */
        double v = lo, e = v != 0 ? fabs(v) * 0.1 : 1.0;
        lo = v - e, hi = v + e;
        lo = isfinite(lo) ? lo : v;
        hi = isfinite(hi) ? hi : v;
    }
    if (hi - lo < 1e-290) { /* (subnormal spans: a fifth of them would underflow) */
        double mid = lo / 2 + hi / 2;
        lo = mid - 1e-290, hi = mid + 1e-290;
    }
    span = hi - lo;
    if (!isfinite(span)) /* from beyond -DBL_MAX/2 to beyond DBL_MAX/2 */
        span = DBL_MAX;
    raw = span / 5;
    mag = pow10i((int)floor(log10(raw)));
    step = raw <= mag ? mag : raw <= 2 * mag ? 2 * mag : raw <= 5 * mag ? 5 * mag : 10 * mag;
    t0 = floor(lo / step), t1 = ceil(hi / step);
    if (t1 <= t0)
        t1 = t0 + 1;
    a->log = 0, a->a0 = t0 * step, a->a1 = t1 * step, a->nt = 0;
    /* a rounded end beyond the double range: the axis ends at the data's own extreme
     * (no tick there) */
    if (!isfinite(a->a0))
        a->a0 = lo, t0++;
    if (!isfinite(a->a1))
        a->a1 = hi, t1--;
    dec = step >= 1 ? 0 : (int)ceil(-log10(step) - 1e-9);
    big = fmax(fabs(a->a0), fabs(a->a1));
    for (k = t0; k <= t1 && a->nt < MAX_TICKS; k++) {
        char lab[32];
        double v = k * step;
        if (big >= 1e7 || (big > 0 && step < 1e-5))
            snprintf(lab, sizeof lab, "%.3g", v);
        else
            snprintf(lab, sizeof lab, "%.*f", dec, v);
        if (lab[0] == '-' && strtod(lab, NULL) == 0)
            memmove(lab, lab + 1, strlen(lab)); /* no "-0" */
        add_tick(a, v, 1, lab);
    }
}

/* Drop labels that would collide: keep every n-th labelled tick (n from 1 up). */
static void thin_labels(struct axis *a, int horizontal)
{
    size_t i, nlab = 0, every, seen;
    double need = 0, gap = INFINITY, prev = NAN;
    for (i = 0; i < a->nt; i++) {
        double p;
        if (!a->t[i].label[0])
            continue;
        p = unit_pos(a, a->t[i].u);
        if (!isnan(prev))
            gap = fmin(gap, fabs(p - prev));
        prev = p;
        need = fmax(need, horizontal ? text_width(a->t[i].label) + 12 : CAP_H + 6);
        nlab++;
    }
    if (nlab < 2 || gap >= need)
        return;
    /* (labels at one position - gap 0 - keep only the first) */
    every = gap > 0 && need / gap < (double)nlab ? (size_t)ceil(need / gap) : nlab;
    for (i = 0, seen = 0; i < a->nt; i++)
        if (a->t[i].label[0] && seen++ % every != 0)
            a->t[i].label[0] = 0;
}

/* ---- layout --------------------------------------------------------------------- */

static int drawable(const struct vt_cli_chart *c, double x, double y)
{
    return isfinite(x) && isfinite(y) && (!c->logx || x > 0) && (!c->logy || y > 0);
}

static void marker(struct drawing *d, double x, double y, int shape, uint32_t rgb, double r,
                   const char *cls, const char *tip, double vx, double vy)
{
    struct prim *p = add(d, P_MARK);
    if (!p)
        return;
    p->x = x, p->y = y, p->w = r, p->shape = shape, p->rgb = rgb, p->cls = cls;
    p->vx = vx, p->vy = vy;
    if (tip)
        p->text = dup_text(d, tip);
}

static int layout(const struct vt_cli_chart *c, struct drawing *d, size_t *skipped)
{
    double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
    double L, R, T, B, legw = 0, labw = 0, maxlegw;
    struct axis *ax = NULL, *ay = NULL;
    size_t s, i, nskip = 0, ndraw = 0;
    uint32_t W = c->width ? c->width : 800, H = c->height ? c->height : 500;
    int have_title = c->title && *c->title, have_xl = c->xlabel && *c->xlabel;
    int have_yl = c->ylabel && *c->ylabel, code = VT_CLI_CHART_OK;
    char(*names)[256] = NULL, title[512] = "";
    double legdy = 22;

    if (skipped)
        *skipped = 0;
    if (W < VT_CLI_CHART_MIN_W || H < VT_CLI_CHART_MIN_H || W > VT_CLI_CHART_MAX_SIDE ||
        H > VT_CLI_CHART_MAX_SIDE)
        return VT_CLI_CHART_SIZE;
    d->w = W, d->h = H;
    for (s = 0; s < c->nseries; s++)
        for (i = 0; i < c->series[s].n; i++) {
            double x = c->series[s].x[i], y = c->series[s].y[i];
            if (!drawable(c, x, y)) {
                nskip++;
                continue;
            }
            ndraw++;
            xlo = fmin(xlo, x), xhi = fmax(xhi, x), ylo = fmin(ylo, y), yhi = fmax(yhi, y);
        }
    if (skipped)
        *skipped = nskip;
    if (ndraw == 0)
        return VT_CLI_CHART_EMPTY;
    ax = calloc(1, sizeof *ax);
    ay = calloc(1, sizeof *ay);
    names = calloc(c->nseries ? c->nseries : 1, sizeof *names);
    if (!ax || !ay || !names) {
        code = VT_CLI_CHART_NOMEM;
        goto out;
    }
    if (c->logx)
        log_axis(ax, xlo, xhi);
    else
        lin_axis(ax, xlo, xhi);
    if (c->logy)
        log_axis(ay, ylo, yhi);
    else
        lin_axis(ay, ylo, yhi);

    /* margins: y tick labels and the y label on the left, the legend on the right */
    for (i = 0; i < ay->nt; i++)
        labw = fmax(labw, text_width(ay->t[i].label));
    maxlegw = 0.3 * W;
    for (s = 0; s < c->nseries; s++) {
        snprintf(names[s], sizeof names[s], "%s", c->series[s].name ? c->series[s].name : "");
        fit_text(names[s], maxlegw - 44);
        legw = fmax(legw, 44 + text_width(names[s]));
    }
    L = 12 + (have_yl ? CAP_H + 12 : 0) + labw + 10;
    R = W - 16 - (c->nseries ? legw + 14 : 0);
    T = have_title ? 48 : 20;
    B = H - 32 - (have_xl ? CAP_H + 14 : 0);
    L = crisp(L), R = crisp(R), T = crisp(T), B = crisp(B);
    /* legend rows: 22 pixels apart, closer (down to 16) when many must fit */
    if (c->nseries)
        legdy = fmax(16, fmin(22, floor((B - T - 8) / (double)c->nseries)));
    ax->pix0 = L, ax->pix1 = R;
    ay->pix0 = B, ay->pix1 = T;
    thin_labels(ax, 1);
    thin_labels(ay, 0);

    rect(d, 0, 0, W, H, 0, C_WHITE, NULL);
    /* grid (minor first, major over it), then the frame, ticks and labels */
    group(d, "axes", NULL);
    for (i = 0; i < ax->nt; i++) {
        double x = crisp(unit_pos(ax, ax->t[i].u));
        if (!ax->t[i].major)
            line(d, x, T, x, B, 1, C_GRID_MINOR, "grid");
    }
    for (i = 0; i < ay->nt; i++) {
        double y = crisp(unit_pos(ay, ay->t[i].u));
        if (!ay->t[i].major)
            line(d, L, y, R, y, 1, C_GRID_MINOR, "grid");
    }
    for (i = 0; i < ax->nt; i++) {
        double x = crisp(unit_pos(ax, ax->t[i].u));
        if (ax->t[i].major)
            line(d, x, T, x, B, 1, C_GRID, "grid");
    }
    for (i = 0; i < ay->nt; i++) {
        double y = crisp(unit_pos(ay, ay->t[i].u));
        if (ay->t[i].major)
            line(d, L, y, R, y, 1, C_GRID, "grid");
    }
    rect(d, L, T, R - L, B - T, 1, C_FRAME, "frame");
    for (i = 0; i < ax->nt; i++) {
        double x = crisp(unit_pos(ax, ax->t[i].u));
        line(d, x, B, x, B + (ax->t[i].major ? 6 : 3), 1, C_FRAME, "tick");
        if (ax->t[i].label[0])
            text(d, x, B + 10 + CAP_H, ax->t[i].label, A_MIDDLE, 0, 0, C_TEXT, "tick-label");
    }
    for (i = 0; i < ay->nt; i++) {
        double y = crisp(unit_pos(ay, ay->t[i].u));
        line(d, L - (ay->t[i].major ? 6 : 3), y, L, y, 1, C_FRAME, "tick");
        if (ay->t[i].label[0])
            text(d, L - 10, floor(y) + CAP_H / 2, ay->t[i].label, A_END, 0, 0, C_TEXT,
                 "tick-label");
    }
    if (have_xl)
        text(d, floor((L + R) / 2), H - 14, c->xlabel, A_MIDDLE, 0, 0, C_TEXT, "axis-label");
    if (have_yl)
        text(d, 12 + CAP_H, floor((T + B) / 2), c->ylabel, A_MIDDLE, 1, 0, C_TEXT, "axis-label");
    if (have_title) {
        snprintf(title, sizeof title, "%s", c->title);
        fit_text(title, W - 24.0);
        text(d, floor(W / 2.0), 30, title, A_MIDDLE, 0, 1, C_TEXT, "title");
    }
    group_end(d);

    /* the series: a line through the points in order, then the markers over it */
    for (s = 0; s < c->nseries; s++) {
        const struct vt_cli_series *se = &c->series[s];
        uint32_t rgb = palette[s % NPALETTE];
        int shape = (int)(s % M_COUNT);
        struct prim *pl;
        size_t first = d->npts, np = 0;
        group(d, "series", se->name ? se->name : "");
        for (i = 0; i < se->n; i++)
            if (drawable(c, se->x[i], se->y[i])) {
                add_pt(d, axis_pos(ax, se->x[i]), axis_pos(ay, se->y[i]));
                np++;
            }
        if (np >= 2 && (pl = add(d, P_LINE)) != NULL) {
            pl->rgb = rgb, pl->width = 2, pl->cls = "line", pl->p0 = first, pl->np = np;
        }
        for (i = 0; i < se->n; i++) {
            char tip[512], sx[40], sy[40];
            if (!drawable(c, se->x[i], se->y[i]))
                continue;
            vt_cli_format_double(sx, sizeof sx, se->x[i], -1);
            vt_cli_format_double(sy, sizeof sy, se->y[i], -1);
            snprintf(tip, sizeof tip, "%s: %s, %s", se->name ? se->name : "", sx, sy);
            marker(d, axis_pos(ax, se->x[i]), axis_pos(ay, se->y[i]), shape, rgb, 4.5, "point", tip,
                   se->x[i], se->y[i]);
        }
        group_end(d);
    }

    /* the legend, right of the plot area */
    if (c->nseries) {
        double lx = R + 14, ly = T;
        group(d, "legend", NULL);
        rect(d, crisp(lx), ly, floor(legw), floor(legdy * (double)c->nseries + 8), 1, C_GRID,
             "legend-box");
        for (s = 0; s < c->nseries; s++) {
            double y = ly + 4 + legdy * (double)s + legdy / 2;
            uint32_t rgb = palette[s % NPALETTE];
            line(d, lx + 8, y, lx + 34, y, 2, rgb, "legend-line");
            marker(d, lx + 21, y, (int)(s % M_COUNT), rgb, 4.5, "legend-mark", NULL, 0, 0);
            text(d, lx + 42, floor(y) + CAP_H / 2, names[s], A_START, 0, 0, C_TEXT, "legend-text");
        }
        group_end(d);
    }
    if (d->oom)
        code = VT_CLI_CHART_NOMEM;
out:
    free(ax), free(ay), free(names);
    return code;
}

/* ---- SVG -------------------------------------------------------------------------- */

/* Append s as XML character data or attribute text: escaped, valid UTF-8 only, control
 * characters (which XML 1.0 forbids) replaced by U+FFFD. */
static int xml_text(struct vt_cli_buf *b, const char *s)
{
    int r = 0;
    while (*s && !r) {
        const char *start = s;
        uint32_t c = vt_cli_utf8_next(&s);
        if (c == '&')
            r = vt_cli_buf_printf(b, "&amp;");
        else if (c == '<')
            r = vt_cli_buf_printf(b, "&lt;");
        else if (c == '>')
            r = vt_cli_buf_printf(b, "&gt;");
        else if (c == '"')
            r = vt_cli_buf_printf(b, "&quot;");
        else if (c == 0xfffd || c < 0x20 || c == 0xfffe || c == 0xffff)
            r = vt_cli_buf_printf(b, "\xef\xbf\xbd");
        else
            r = vt_cli_buf_append(b, start, (size_t)(s - start));
    }
    return r;
}

static void marker_polygon(int shape, double x, double y, double r, double *v, int *nv)
{
    double t = r * 1.25;
    switch (shape) {
    case M_TRIANGLE:
        v[0] = x, v[1] = y - t, v[2] = x - t * 0.866, v[3] = y + t * 0.5, v[4] = x + t * 0.866,
        v[5] = y + t * 0.5, *nv = 3;
        break;
    case M_TRIANGLE_DOWN:
        v[0] = x, v[1] = y + t, v[2] = x + t * 0.866, v[3] = y - t * 0.5, v[4] = x - t * 0.866,
        v[5] = y - t * 0.5, *nv = 3;
        break;
    default: /* M_DIAMOND */
        t = r * 1.2;
        v[0] = x, v[1] = y - t, v[2] = x - t, v[3] = y, v[4] = x, v[5] = y + t, v[6] = x + t,
        v[7] = y, *nv = 4;
        break;
    }
}

static int svg_prim(struct vt_cli_buf *b, const struct drawing *d, const struct prim *p)
{
    char cls[64] = "";
    int r = 0;
    size_t i;
    if (p->cls)
        snprintf(cls, sizeof cls, " class=\"%s\"", p->cls);
    switch (p->kind) {
    case P_RECT:
        if (p->width > 0)
            r = vt_cli_buf_printf(b,
                                  "<rect%s x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" "
                                  "fill=\"none\" stroke=\"#%06x\" stroke-width=\"%.2f\"/>\n",
                                  cls, p->x, p->y, p->w, p->h, p->rgb, p->width);
        else
            r = vt_cli_buf_printf(b,
                                  "<rect%s x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" "
                                  "fill=\"#%06x\"/>\n",
                                  cls, p->x, p->y, p->w, p->h, p->rgb);
        break;
    case P_LINE:
        if (p->np == 2) {
            const double *q = d->pts + 2 * p->p0;
            r = vt_cli_buf_printf(b,
                                  "<line%s x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" "
                                  "stroke=\"#%06x\" stroke-width=\"%.2f\"/>\n",
                                  cls, q[0], q[1], q[2], q[3], p->rgb, p->width);
            break;
        }
        r = vt_cli_buf_printf(b, "<polyline%s points=\"", cls);
        for (i = 0; i < p->np && !r; i++)
            r = vt_cli_buf_printf(b, "%s%.2f,%.2f", i ? " " : "", d->pts[2 * (p->p0 + i)],
                                  d->pts[2 * (p->p0 + i) + 1]);
        r |= vt_cli_buf_printf(b,
                               "\" fill=\"none\" stroke=\"#%06x\" stroke-width=\"%.2f\" "
                               "stroke-linejoin=\"round\" stroke-linecap=\"round\"/>\n",
                               p->rgb, p->width);
        break;
    case P_MARK: {
        char attrs[256], sx[40], sy[40];
        snprintf(attrs, sizeof attrs, " fill=\"#%06x\" stroke=\"#ffffff\" stroke-width=\"1.5\"",
                 p->rgb);
        if (p->text) {
            vt_cli_format_double(sx, sizeof sx, p->vx, -1);
            vt_cli_format_double(sy, sizeof sy, p->vy, -1);
            snprintf(attrs + strlen(attrs), sizeof attrs - strlen(attrs),
                     " data-x=\"%s\" data-y=\"%s\"", sx, sy);
        }
        if (p->shape == M_CIRCLE) {
            r = vt_cli_buf_printf(b, "<circle%s cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\"%s", cls, p->x,
                                  p->y, p->w, attrs);
        } else if (p->shape == M_SQUARE) {
            double h = p->w * 0.9;
            r = vt_cli_buf_printf(b,
                                  "<rect%s x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\"%s",
                                  cls, p->x - h, p->y - h, 2 * h, 2 * h, attrs);
        } else {
            double v[8];
            int nv, k;
            marker_polygon(p->shape, p->x, p->y, p->w, v, &nv);
            r = vt_cli_buf_printf(b, "<polygon%s points=\"", cls);
            for (k = 0; k < nv && !r; k++)
                r = vt_cli_buf_printf(b, "%s%.2f,%.2f", k ? " " : "", v[2 * k], v[2 * k + 1]);
            r |= vt_cli_buf_printf(b, "\"%s", attrs);
        }
        if (!r && p->text) {
            r = vt_cli_buf_printf(b, "><title>");
            r |= xml_text(b, p->text);
            r |= vt_cli_buf_printf(b, "</title></%s>\n",
                                   p->shape == M_CIRCLE   ? "circle"
                                   : p->shape == M_SQUARE ? "rect"
                                                          : "polygon");
        } else if (!r) {
            r = vt_cli_buf_printf(b, "/>\n");
        }
        break;
    }
    case P_TEXT: {
        static const char *const anchors[] = { "start", "middle", "end" };
        r = vt_cli_buf_printf(b, "<text%s x=\"%.2f\" y=\"%.2f\" text-anchor=\"%s\" fill=\"#%06x\"",
                              cls, p->x, p->y, anchors[p->anchor], p->rgb);
        if (p->rotate)
            r |= vt_cli_buf_printf(b, " transform=\"rotate(-90 %.2f %.2f)\"", p->x, p->y);
        if (p->bold)
            r |= vt_cli_buf_printf(b, " font-weight=\"bold\"");
        r |= vt_cli_buf_printf(b, ">");
        r |= xml_text(b, p->text ? p->text : "");
        r |= vt_cli_buf_printf(b, "</text>\n");
        break;
    }
    case P_BEGIN:
        r = vt_cli_buf_printf(b, "<g%s", cls);
        if (p->text) {
            r |= vt_cli_buf_printf(b, " data-name=\"");
            r |= xml_text(b, p->text);
            r |= vt_cli_buf_printf(b, "\"");
        }
        r |= vt_cli_buf_printf(b, ">\n");
        break;
    case P_END: r = vt_cli_buf_printf(b, "</g>\n"); break;
    }
    return r;
}

int vt_cli_chart_svg(const struct vt_cli_chart *c, struct vt_cli_buf *out, size_t *skipped)
{
    struct drawing d;
    size_t i;
    int code, r = 0;
    memset(&d, 0, sizeof d);
    code = layout(c, &d, skipped);
    if (code != VT_CLI_CHART_OK)
        goto out;
    r |= vt_cli_buf_printf(out,
                           "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                           "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" "
                           "width=\"%u\" height=\"%u\" viewBox=\"0 0 %u %u\" "
                           "font-family=\"%s\" font-size=\"%d\">\n",
                           d.w, d.h, d.w, d.h, SVG_FONT, SVG_FONT_PX);
    if (c->title && *c->title) {
        r |= vt_cli_buf_printf(out, "<title>");
        r |= xml_text(out, c->title);
        r |= vt_cli_buf_printf(out, "</title>\n");
    }
    for (i = 0; i < d.n && !r; i++)
        r = svg_prim(out, &d, &d.p[i]);
    r |= vt_cli_buf_printf(out, "</svg>\n");
    if (r)
        code = VT_CLI_CHART_NOMEM;
out:
    drawing_free(&d);
    return code;
}

/* ---- raster ----------------------------------------------------------------------- */

struct canvas {
    uint8_t *rgb;
    float *cov; /* coverage of the shape being drawn, 0..1 */
    int w, h;
    int bx0, by0, bx1, by1; /* touched region of cov, half-open */
};

static void cover(struct canvas *cv, int x, int y, double c)
{
    float *p;
    if (x < 0 || y < 0 || x >= cv->w || y >= cv->h || !(c > 0))
        return;
    p = &cv->cov[(size_t)y * (size_t)cv->w + (size_t)x];
    if (c > 1)
        c = 1;
    if (c > *p)
        *p = (float)c;
    if (x < cv->bx0)
        cv->bx0 = x;
    if (y < cv->by0)
        cv->by0 = y;
    if (x + 1 > cv->bx1)
        cv->bx1 = x + 1;
    if (y + 1 > cv->by1)
        cv->by1 = y + 1;
}

/* Blend the mask into the image with colour rgb, and clear it. */
static void composite(struct canvas *cv, uint32_t rgb)
{
    int x, y, k;
    int col[3] = { (int)(rgb >> 16 & 255), (int)(rgb >> 8 & 255), (int)(rgb & 255) };
    for (y = cv->by0; y < cv->by1; y++)
        for (x = cv->bx0; x < cv->bx1; x++) {
            size_t i = (size_t)y * (size_t)cv->w + (size_t)x;
            double c = cv->cov[i];
            if (c <= 0)
                continue;
            for (k = 0; k < 3; k++) {
                double v = cv->rgb[3 * i + k] + (col[k] - cv->rgb[3 * i + k]) * c;
                cv->rgb[3 * i + k] = (uint8_t)lrint(v < 0 ? 0 : v > 255 ? 255 : v);
            }
            cv->cov[i] = 0;
        }
    cv->bx0 = cv->w, cv->by0 = cv->h, cv->bx1 = cv->by1 = 0;
}

static int clampi(double v, int lo, int hi)
{
    return v < lo ? lo : v > hi ? hi : (int)v;
}

static void cover_segment(struct canvas *cv, double x0, double y0, double x1, double y1, double hw)
{
    double dx = x1 - x0, dy = y1 - y0, l2 = dx * dx + dy * dy;
    int px, py, xa = clampi(floor(fmin(x0, x1) - hw - 1), 0, cv->w),
                xb = clampi(ceil(fmax(x0, x1) + hw + 1), 0, cv->w),
                ya = clampi(floor(fmin(y0, y1) - hw - 1), 0, cv->h),
                yb = clampi(ceil(fmax(y0, y1) + hw + 1), 0, cv->h);
    for (py = ya; py < yb; py++)
        for (px = xa; px < xb; px++) {
            double cx = px + 0.5, cy = py + 0.5, t, ex, ey;
            t = l2 > 0 ? ((cx - x0) * dx + (cy - y0) * dy) / l2 : 0;
            t = t < 0 ? 0 : t > 1 ? 1 : t;
            ex = cx - (x0 + t * dx), ey = cy - (y0 + t * dy);
            cover(cv, px, py, hw + 0.5 - sqrt(ex * ex + ey * ey));
        }
}

static void cover_rect(struct canvas *cv, double x0, double y0, double x1, double y1)
{
    int px, py, xa = clampi(floor(x0), 0, cv->w), xb = clampi(ceil(x1), 0, cv->w);
    int ya = clampi(floor(y0), 0, cv->h), yb = clampi(ceil(y1), 0, cv->h);
    for (py = ya; py < yb; py++)
        for (px = xa; px < xb; px++) {
            double ox = fmin(px + 1, x1) - fmax(px, x0), oy = fmin(py + 1, y1) - fmax(py, y0);
            if (ox > 0 && oy > 0)
                cover(cv, px, py, ox * oy);
        }
}

static void cover_disc(struct canvas *cv, double x, double y, double r)
{
    int px, py, xa = clampi(floor(x - r - 1), 0, cv->w), xb = clampi(ceil(x + r + 1), 0, cv->w);
    int ya = clampi(floor(y - r - 1), 0, cv->h), yb = clampi(ceil(y + r + 1), 0, cv->h);
    for (py = ya; py < yb; py++)
        for (px = xa; px < xb; px++) {
            double ex = px + 0.5 - x, ey = py + 0.5 - y;
            cover(cv, px, py, r + 0.5 - sqrt(ex * ex + ey * ey));
        }
}

/* Convex polygon v[2n], either orientation, grown by `grow` pixels. */
static void cover_polygon(struct canvas *cv, const double *v, int n, double grow)
{
    double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY, area = 0;
    int px, py, k, xa, xb, ya, yb;
    for (k = 0; k < n; k++) {
        int j = (k + 1) % n;
        xmin = fmin(xmin, v[2 * k]), xmax = fmax(xmax, v[2 * k]);
        ymin = fmin(ymin, v[2 * k + 1]), ymax = fmax(ymax, v[2 * k + 1]);
        area += v[2 * k] * v[2 * j + 1] - v[2 * j] * v[2 * k + 1];
    }
    xa = clampi(floor(xmin - grow - 1), 0, cv->w), xb = clampi(ceil(xmax + grow + 1), 0, cv->w);
    ya = clampi(floor(ymin - grow - 1), 0, cv->h), yb = clampi(ceil(ymax + grow + 1), 0, cv->h);
    for (py = ya; py < yb; py++)
        for (px = xa; px < xb; px++) {
            double cx = px + 0.5, cy = py + 0.5, dmax = -INFINITY;
            for (k = 0; k < n; k++) {
                int j = (k + 1) % n;
                double ex = v[2 * j] - v[2 * k], ey = v[2 * j + 1] - v[2 * k + 1];
                double len = sqrt(ex * ex + ey * ey), dist;
                if (len == 0)
                    continue;
                /* outward normal: right of the edge for positive (screen) area */
                dist = ((cx - v[2 * k]) * ey - (cy - v[2 * k + 1]) * ex) / len;
                if (area < 0)
                    dist = -dist;
                dmax = fmax(dmax, dist);
            }
            cover(cv, px, py, 0.5 + grow - dmax);
        }
}

static void raster_marker(struct canvas *cv, const struct prim *p)
{
    int pass;
    for (pass = 0; pass < 2; pass++) {
        double grow = pass == 0 ? 1.2 : 0; /* a white rim first, then the shape */
        if (p->shape == M_CIRCLE) {
            cover_disc(cv, p->x, p->y, p->w + grow);
        } else if (p->shape == M_SQUARE) {
            double h = p->w * 0.9 + grow;
            cover_rect(cv, p->x - h, p->y - h, p->x + h, p->y + h);
        } else {
            double v[8];
            int nv;
            marker_polygon(p->shape, p->x, p->y, p->w, v, &nv);
            cover_polygon(cv, v, nv, grow);
        }
        composite(cv, pass == 0 ? C_WHITE : p->rgb);
    }
}

/* One glyph block of `s` x `s` pixels at text-space (u, v) from the anchor. */
static void text_block(struct canvas *cv, int ax, int ay, int u, int v, int s, int rotate)
{
    int i, j;
    for (j = 0; j < s; j++)
        for (i = 0; i < s; i++) {
            if (rotate) /* 90 degrees counter-clockwise: (u, v) -> (v, -u) */
                cover(cv, ax + v + j, ay - u - i - 1, 1);
            else
                cover(cv, ax + u + i, ay + v + j, 1);
        }
}

static void raster_text(struct canvas *cv, const struct prim *p)
{
    const char *s = p->text ? p->text : "";
    double tw = text_width(s);
    int ax = (int)lrint(p->x), ay = (int)lrint(p->y), pen;
    pen = p->anchor == A_START ? 0 : (int)lrint(p->anchor == A_MIDDLE ? -tw / 2 : -tw);
    while (*s) {
        uint32_t c = vt_cli_utf8_next(&s);
        uint8_t rows[VT_CLI_FONT_H];
        int sub, dig = script_digit(c, &sub), sc = FONT_SCALE, top = -CAP_H, r, k;
        if (dig >= 0) {
            c = (uint32_t)('0' + dig);
            sc = FONT_SCALE / 2 > 0 ? FONT_SCALE / 2 : 1;
            top = sub ? 2 * FONT_SCALE - 7 * sc : -CAP_H;
        }
        if (!vt_cli_font_glyph(c, rows))
            vt_cli_font_glyph(0xfffd, rows);
        for (r = 0; r < VT_CLI_FONT_H; r++)
            for (k = 0; k < VT_CLI_FONT_W; k++)
                if (rows[r] >> (VT_CLI_FONT_W - 1 - k) & 1) {
                    text_block(cv, ax, ay, pen + k * sc, top + r * sc, sc, p->rotate);
                    if (p->bold) /* one pixel wider strokes */
                        text_block(cv, ax, ay, pen + k * sc + 1, top + r * sc, sc, p->rotate);
                }
        pen += 6 * sc;
    }
    composite(cv, p->rgb);
}

int vt_cli_chart_rgb(const struct vt_cli_chart *c, uint8_t **rgb, uint32_t *w, uint32_t *h,
                     size_t *skipped)
{
    struct drawing d;
    struct canvas cv;
    size_t i, k;
    int code;
    *rgb = NULL, *w = *h = 0;
    memset(&d, 0, sizeof d);
    memset(&cv, 0, sizeof cv);
    code = layout(c, &d, skipped);
    if (code != VT_CLI_CHART_OK)
        goto out;
    cv.w = (int)d.w, cv.h = (int)d.h;
    cv.rgb = malloc((size_t)d.w * d.h * 3);
    cv.cov = calloc((size_t)d.w * d.h, sizeof *cv.cov);
    if (!cv.rgb || !cv.cov) {
        code = VT_CLI_CHART_NOMEM;
        goto out;
    }
    memset(cv.rgb, 255, (size_t)d.w * d.h * 3);
    cv.bx0 = cv.w, cv.by0 = cv.h;
    for (i = 0; i < d.n; i++) {
        const struct prim *p = &d.p[i];
        switch (p->kind) {
        case P_RECT:
            if (p->width > 0) {
                double x0 = p->x, y0 = p->y, x1 = p->x + p->w, y1 = p->y + p->h;
                double hw = p->width / 2;
                cover_segment(&cv, x0, y0, x1, y0, hw);
                cover_segment(&cv, x1, y0, x1, y1, hw);
                cover_segment(&cv, x1, y1, x0, y1, hw);
                cover_segment(&cv, x0, y1, x0, y0, hw);
            } else {
                cover_rect(&cv, p->x, p->y, p->x + p->w, p->y + p->h);
            }
            composite(&cv, p->rgb);
            break;
        case P_LINE:
            for (k = 0; k + 1 < p->np; k++) {
                const double *q = d.pts + 2 * (p->p0 + k);
                cover_segment(&cv, q[0], q[1], q[2], q[3], p->width / 2);
            }
            composite(&cv, p->rgb);
            break;
        case P_MARK: raster_marker(&cv, p); break;
        case P_TEXT: raster_text(&cv, p); break;
        default: break;
        }
    }
    *rgb = cv.rgb, *w = d.w, *h = d.h;
    cv.rgb = NULL;
out:
    free(cv.rgb), free(cv.cov);
    drawing_free(&d);
    return code;
}

/* ---- files ------------------------------------------------------------------------ */

int vt_cli_chart_path_ok(const char *path)
{
    return vt_cli_ends_with(path, ".svg") || vt_cli_ends_with(path, ".png");
}

int vt_cli_chart_encode(const struct vt_cli_chart *c, const char *path, uint8_t **out, size_t *len,
                        size_t *skipped, char *err, size_t errcap)
{
    int code;
    *out = NULL, *len = 0;
    if (vt_cli_ends_with(path, ".svg")) {
        struct vt_cli_buf b = { NULL, 0, 0 };
        code = vt_cli_chart_svg(c, &b, skipped);
        if (code == VT_CLI_CHART_OK) {
            *out = (uint8_t *)b.p, *len = b.len;
            return VT_OK;
        }
        vt_cli_buf_free(&b);
    } else if (vt_cli_ends_with(path, ".png")) {
        uint8_t *rgb = NULL;
        uint32_t w, h;
        int st;
        code = vt_cli_chart_rgb(c, &rgb, &w, &h, skipped);
        if (code == VT_CLI_CHART_OK) {
            char msg[512];
            st = vt_io_encode_png(w, h, 3, rgb, (size_t)w * 3, out, len, msg, sizeof msg);
            free(rgb);
            if (st != VT_OK)
                snprintf(err, errcap, "%s: %s", path, strncmp(msg, "png: ", 5) ? msg : msg + 5);
            return st;
        }
    } else {
        snprintf(err, errcap, "%s: unknown plot format (want .svg or .png)", path);
        return VT_E_INVALID;
    }
    if (code == VT_CLI_CHART_NOMEM) {
        snprintf(err, errcap, "%s: out of memory", path);
        return VT_E_NOMEM;
    }
    if (code == VT_CLI_CHART_SIZE)
        snprintf(err, errcap, "%s: the canvas must be %ux%u to %ux%u pixels", path,
                 VT_CLI_CHART_MIN_W, VT_CLI_CHART_MIN_H, VT_CLI_CHART_MAX_SIDE,
                 VT_CLI_CHART_MAX_SIDE);
    else
        snprintf(err, errcap, "%s: nothing to draw: no point has finite coordinates%s", path,
                 c->logx || c->logy ? " (positive on a log axis)" : "");
    return VT_E_INVALID;
}
