/*
 * geo.c - the plain-C half of voroterra/geo.h: the georeference record (writer,
 * parser, iterator), the grid lattice ratio, and the decimal-digit and lattice-step
 * rules of lon/lat input.  The projections are in geo_shim.cpp (GeographicLib) or, in a
 * build without it, geo_none.c.
 */
#include "voroterra/geo.h"
#include "voroterra/delaunay.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* WGS84 meridional radius of curvature at the equator, b^2/a = a (1 - e^2): the smallest
 * radius of curvature anywhere on the ellipsoid, so 1 degree of arc is never shorter than
 * this times pi/180 along a meridian, nor along a parallel at latitude phi divided by
 * cos(phi) (the parallel's radius is N cos(phi) with N >= a > b^2/a). */
#define WGS84_MIN_RADIUS 6335439.327292

#define RATIO_MAX 4096u
#define VT_DEG (3.14159265358979323846 / 180.0) /* radians per degree */

int vt_geo_grid_ratio(double dx_m, double dy_m, uint32_t w, uint32_t h, uint32_t *sx, uint32_t *sy,
                      double *rel_err)
{
    double r, best = INFINITY;
    uint32_t xmax, ymax, q, bx = 1, by = 1;
    if (!(dx_m > 0) || !(dy_m > 0) || !isfinite(dx_m) || !isfinite(dy_m) || w == 0 || h == 0 ||
        !sx || !sy)
        return VT_E_INVALID;
    r = dx_m / dy_m;
    if (!(r > 0) || !isfinite(r))
        return VT_E_INVALID;
    xmax = w > 1 ? (uint32_t)(VT_COORD_MAX / (w - 1)) : RATIO_MAX;
    ymax = h > 1 ? (uint32_t)(VT_COORD_MAX / (h - 1)) : RATIO_MAX;
    xmax = xmax < RATIO_MAX ? xmax : RATIO_MAX;
    ymax = ymax < RATIO_MAX ? ymax : RATIO_MAX;
    if (xmax == 0 || ymax == 0)
        return VT_E_INVALID; /* cannot happen for sides <= VT_COORD_MAX + 1 */
    /* Exhaustive over one side, the other rounded: with both bounds at most 4096 this is
     * at most 8192 candidates, and it is the optimum by construction (for a fixed sy the
     * best sx is the rounded one, clamped; the second pass covers a binding sx bound). */
    for (q = 1; q <= ymax; q++) {
        double p = nearbyint(r * q), e;
        if (p < 1)
            p = 1;
        if (p > xmax)
            p = xmax;
        e = fabs(p / q / r - 1.0);
        if (e < best)
            best = e, bx = (uint32_t)p, by = q;
    }
    for (q = 1; q <= xmax; q++) {
        double p = nearbyint(q / r), e;
        if (p < 1)
            p = 1;
        if (p > ymax)
            p = ymax;
        e = fabs(q / p / r - 1.0);
        if (e < best || (e == best && ((uint32_t)p < by || ((uint32_t)p == by && q < bx))))
            best = e, bx = q, by = (uint32_t)p;
    }
    /* lowest terms (the smallest pair with this error is found first, but a pair found
     * by the second pass may share a factor) */
    {
        uint32_t a = bx, b = by;
        while (b) {
            uint32_t t = a % b;
            a = b, b = t;
        }
        bx /= a, by /= a;
    }
    *sx = bx, *sy = by;
    if (rel_err)
        *rel_err = best;
    return VT_OK;
}

int vt_geo_decimals(size_t n, const double *lon, const double *lat)
{
    int d;
    for (d = 0; d <= 12; d++) {
        double s = pow(10.0, d); /* exact for d <= 22 */
        size_t i;
        for (i = 0; i < n; i++) {
            double u = lon[i] * s, v = lat[i] * s;
            if (fabs(u - nearbyint(u)) > 1e-6 || fabs(v - nearbyint(v)) > 1e-6)
                break;
        }
        if (i == n)
            return d;
    }
    return -1;
}

double vt_geo_lattice_step(int decimals, double max_abs_lat, double extent_m, int *exact)
{
    double step = 1e-3;
    int ok = 0;
    if (decimals >= 0) {
        double c = cos(fmin(fabs(max_abs_lat), 90.0) * VT_DEG);
        double digit = pow(10.0, -decimals) * WGS84_MIN_RADIUS * VT_DEG * c;
        double k = floor(log10(digit / 10.0));
        step = isfinite(k) ? pow(10.0, k) : 1e-12;
        if (step > 1.0)
            step = 1.0;
        /* guard the rounding of log10: the step must really be <= digit / 10 */
        while (step > digit / 10.0 && step > 1e-12)
            step /= 10.0;
        ok = 1;
    }
    if (isfinite(extent_m) && extent_m > 0)
        while (extent_m / step > (double)VT_COORD_MAX)
            step *= 10.0, ok = 0;
    if (exact)
        *exact = ok;
    return step;
}

/* ---- the record ----------------------------------------------------------------- */

void vt_georef_init(struct vt_georef *g)
{
    memset(g, 0, sizeof *g);
    g->crs = VT_GEO_NONE;
    g->decimals = -1;
    g->lon_ref = NAN;
    g->proj.k0 = 1.0;
}

/* the shortest of %.15g..%.17g that reads back to v */
static void shortest(char *buf, size_t cap, double v)
{
    int prec;
    for (prec = 15; prec <= 17; prec++) {
        snprintf(buf, cap, "%.*g", prec, v);
        if (strtod(buf, NULL) == v)
            return;
    }
}

struct out {
    char *p;
    size_t cap, len;
};

static void put(struct out *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static void put(struct out *o, const char *fmt, ...)
{
    va_list ap;
    int n;
    va_start(ap, fmt);
    n = vsnprintf(o->len < o->cap ? o->p + o->len : NULL, o->len < o->cap ? o->cap - o->len : 0,
                  fmt, ap);
    va_end(ap);
    if (n > 0)
        o->len += (size_t)n;
}

static void put_num(struct out *o, const char *key, double v)
{
    char s[64];
    shortest(s, sizeof s, v);
    put(o, "%s=%s\n", key, s);
}

int vt_georef_format(const struct vt_georef *g, char *dst, size_t cap, size_t *len)
{
    struct out o = { dst, cap, 0 };
    static const char *names[] = { "", "utm", "ups", "tm", "lonlat" };
    const struct vt_geo_proj *p = &g->proj;
    if (len)
        *len = 0;
    if (!g || g->crs < VT_GEO_UTM || g->crs > VT_GEO_LONLAT)
        return VT_E_INVALID;
    if (cap)
        dst[0] = 0;
    put(&o, "crs=%s\ndatum=WGS84\n", names[g->crs]);
    switch (g->crs) {
    case VT_GEO_UTM:
        if (p->zone < 1 || p->zone > 60)
            return VT_E_INVALID;
        /* the zone fixes the rest (central meridian, k0 = 0.9996, false origin) */
        put(&o, "zone=%d\nhemisphere=%c\n", p->zone, p->north ? 'n' : 's');
        break;
    case VT_GEO_UPS: put(&o, "hemisphere=%c\n", p->north ? 'n' : 's'); break;
    case VT_GEO_TM:
        if (!isfinite(p->lon0) || !(p->k0 > 0) || !isfinite(p->k0) || !isfinite(p->fe) ||
            !isfinite(p->fn))
            return VT_E_INVALID;
        put_num(&o, "lon0", p->lon0);
        put_num(&o, "k0", p->k0);
        put_num(&o, "false_easting", p->fe);
        put_num(&o, "false_northing", p->fn);
        break;
    default: break;
    }
    if (g->input_lonlat) {
        put(&o, "input=lonlat\n");
        if (isfinite(g->lon_ref))
            put_num(&o, "lon_ref", g->lon_ref);
    }
    if (g->decimals >= 0)
        put(&o, "decimals=%d\n", g->decimals);
    if (g->step_m > 0)
        put_num(&o, "step_m", g->step_m);
    if (g->sx && g->sy) {
        put_num(&o, "center_lon", g->center_lon);
        put_num(&o, "center_lat", g->center_lat);
        put_num(&o, "dx_m", g->dx_m);
        put_num(&o, "dy_m", g->dy_m);
        put(&o, "grid_sx=%u\ngrid_sy=%u\n", (unsigned)g->sx, (unsigned)g->sy);
        put_num(&o, "ratio_error", g->ratio_error);
    }
    if (len)
        *len = o.len;
    return o.len < cap ? VT_OK : VT_E_DST_TOO_SMALL;
}

int vt_georef_next(const char **pos, char *key, size_t kcap, char *val, size_t vcap)
{
    const char *s = *pos, *eol, *eq, *k;
    size_t kl, vl;
    while (*s == '\n' || *s == '\r')
        s++; /* empty lines */
    if (!*s) {
        *pos = s;
        return VT_E_NOT_FOUND;
    }
    eol = strchr(s, '\n');
    if (!eol)
        eol = s + strlen(s);
    *pos = *eol ? eol + 1 : eol;
    eq = memchr(s, '=', (size_t)(eol - s));
    if (!eq || eq == s)
        return VT_E_CORRUPT;
    for (k = s; k < eq; k++)
        if (!((*k >= 'a' && *k <= 'z') || (*k >= '0' && *k <= '9') || *k == '_'))
            return VT_E_CORRUPT;
    vl = (size_t)(eol - eq - 1);
    if (vl && eq[vl] == '\r')
        vl--;
    for (k = eq + 1; k < eq + 1 + vl; k++)
        if ((unsigned char)*k < 0x20 || *k == 0x7f)
            return VT_E_CORRUPT;
    kl = (size_t)(eq - s);
    if (kcap) {
        kl = kl < kcap - 1 ? kl : kcap - 1;
        memcpy(key, s, kl);
        key[kl] = 0;
    }
    if (vcap) {
        vl = vl < vcap - 1 ? vl : vcap - 1;
        memcpy(val, eq + 1, vl);
        val[vl] = 0;
    }
    return VT_OK;
}

static int bad(char *err, size_t cap, int code, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

static int bad(char *err, size_t cap, int code, const char *fmt, ...)
{
    va_list ap;
    if (err && cap) {
        va_start(ap, fmt);
        vsnprintf(err, cap, fmt, ap);
        va_end(ap);
    }
    return code;
}

static int num(const char *v, double *out)
{
    char *end;
    double d;
    if (!*v)
        return -1;
    d = strtod(v, &end);
    if (*end || !isfinite(d))
        return -1;
    *out = d;
    return 0;
}

/* keys the parser knows; a bit each, to catch repeats */
static const char *const known[] = { "crs",        "datum",      "zone",          "hemisphere",
                                     "lon0",       "k0",         "false_easting", "false_northing",
                                     "input",      "lon_ref",    "decimals",      "step_m",
                                     "center_lon", "center_lat", "dx_m",          "dy_m",
                                     "grid_sx",    "grid_sy",    "ratio_error" };
enum {
    K_CRS,
    K_DATUM,
    K_ZONE,
    K_HEMI,
    K_LON0,
    K_K0,
    K_FE,
    K_FN,
    K_INPUT,
    K_LONREF,
    K_DEC,
    K_STEP,
    K_CLON,
    K_CLAT,
    K_DX,
    K_DY,
    K_SX,
    K_SY,
    K_RERR,
    K_COUNT
};

int vt_georef_parse(const char *text, struct vt_georef *g, char *err, size_t errcap)
{
    const char *pos = text;
    char key[32], val[256], crs[32] = "";
    unsigned long seen = 0;
    int line = 0, r, unsupported = 0;
    double v;
    if (!text || !g)
        return VT_E_INVALID;
    vt_georef_init(g);
    if (err && errcap)
        err[0] = 0;
    while ((r = vt_georef_next(&pos, key, sizeof key, val, sizeof val)) != VT_E_NOT_FOUND) {
        int k;
        line++;
        if (r != VT_OK)
            return bad(err, errcap, VT_E_CORRUPT,
                       "georeference record: entry %d is not a key=value line", line);
        for (k = 0; k < K_COUNT && strcmp(key, known[k]); k++)
            ;
        if (k == K_COUNT)
            continue; /* a later writer's key */
        if (seen & (1ul << k))
            return bad(err, errcap, VT_E_CORRUPT, "georeference record: key '%s' given twice", key);
        seen |= 1ul << k;
        switch (k) {
        case K_CRS: snprintf(crs, sizeof crs, "%.31s", val); break;
        case K_DATUM:
            if (strcmp(val, "WGS84"))
                unsupported = 1;
            break;
        case K_ZONE:
            if (num(val, &v) || v != floor(v) || v < 1 || v > 60)
                goto badval;
            g->proj.zone = (int)v;
            break;
        case K_HEMI:
            if (strcmp(val, "n") && strcmp(val, "s"))
                goto badval;
            g->proj.north = val[0] == 'n';
            break;
        case K_INPUT:
            if (strcmp(val, "lonlat"))
                unsupported = 1;
            else
                g->input_lonlat = 1;
            break;
        case K_DEC:
            if (num(val, &v) || v != floor(v) || v < 0 || v > 12)
                goto badval;
            g->decimals = (int)v;
            break;
        case K_SX:
        case K_SY:
            if (num(val, &v) || v != floor(v) || v < 1 || v > VT_COORD_MAX)
                goto badval;
            *(k == K_SX ? &g->sx : &g->sy) = (uint32_t)v;
            break;
        default: {
            double *dst[K_COUNT] = { 0 };
            dst[K_LON0] = &g->proj.lon0, dst[K_K0] = &g->proj.k0, dst[K_FE] = &g->proj.fe;
            dst[K_FN] = &g->proj.fn, dst[K_LONREF] = &g->lon_ref, dst[K_STEP] = &g->step_m;
            dst[K_CLON] = &g->center_lon, dst[K_CLAT] = &g->center_lat, dst[K_DX] = &g->dx_m;
            dst[K_DY] = &g->dy_m, dst[K_RERR] = &g->ratio_error;
            if (num(val, &v) || !dst[k])
                goto badval;
            *dst[k] = v;
            break;
        }
        }
        continue;
    badval:
        return bad(err, errcap, VT_E_CORRUPT, "georeference record: bad %s '%s'", key, val);
    }
    if (line == 0)
        return VT_OK; /* an empty record: no georeference */
    if (!(seen & (1ul << K_CRS)))
        return bad(err, errcap, VT_E_CORRUPT, "georeference record: no crs");
    if (!strcmp(crs, "utm")) {
        g->crs = VT_GEO_UTM;
        if (!(seen & (1ul << K_ZONE)) || !(seen & (1ul << K_HEMI)))
            return bad(err, errcap, VT_E_CORRUPT,
                       "georeference record: crs utm needs zone and hemisphere");
        /* the rest of UTM is fixed by its definition; lon0, k0 and the false origin in
         * the record are informative */
        g->proj.kind = VT_GEO_UTM;
        g->proj.lon0 = 6.0 * g->proj.zone - 183.0, g->proj.k0 = 0.9996;
        g->proj.fe = 500000.0, g->proj.fn = g->proj.north ? 0.0 : 1e7;
    } else if (!strcmp(crs, "ups")) {
        g->crs = VT_GEO_UPS;
        if (!(seen & (1ul << K_HEMI)))
            return bad(err, errcap, VT_E_CORRUPT, "georeference record: crs ups needs hemisphere");
        g->proj.kind = VT_GEO_UPS, g->proj.zone = 0;
        g->proj.lon0 = 0, g->proj.k0 = 0.994, g->proj.fe = g->proj.fn = 2e6;
    } else if (!strcmp(crs, "tm")) {
        g->crs = VT_GEO_TM;
        if (!(seen & (1ul << K_LON0)))
            return bad(err, errcap, VT_E_CORRUPT, "georeference record: crs tm needs lon0");
        if (!(g->proj.k0 > 0))
            return bad(err, errcap, VT_E_CORRUPT, "georeference record: k0 must be > 0");
        g->proj.kind = VT_GEO_TM, g->proj.zone = 0;
    } else if (!strcmp(crs, "lonlat")) {
        g->crs = VT_GEO_LONLAT;
        g->proj.kind = VT_GEO_NONE;
    } else {
        return bad(err, errcap, VT_E_UNSUPPORTED,
                   "georeference record: crs '%s' is not one this version knows "
                   "(utm, ups, tm, lonlat)",
                   crs);
    }
    if (unsupported)
        return bad(err, errcap, VT_E_UNSUPPORTED,
                   "georeference record: only datum WGS84 and input lonlat are supported");
    return VT_OK;
}
