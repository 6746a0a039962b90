/*
 * cli_geo.c - geographic input and output of the commands (voroterra/geo.h):
 * `compress --crs` for lon/lat points (projected to a conformal plane, then put on a
 * metric lattice) and lon/lat grids (true ground proportions through the lattice
 * ratio sx:sy), and the conversions `decode` and `report` need between a stream's
 * plane and the lon/lat of its input.  docs/IO.md describes the rules.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "voroterra/geo.h"

static const char crs_help[] = "--crs needs lonlat, utm:ZONE[n|s] (zone 1..60), ups:n|s, tm or "
                               "tm:LON0";

int vt_cli_parse_crs(const char *cmd, const char *spec, struct vt_cli_crs *out)
{
    char *end;
    memset(out, 0, sizeof *out);
    out->spec = spec;
    out->proj.north = -1;
    out->proj.lon0 = NAN;
    if (!spec || !*spec)
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "%s", crs_help);
    if (!strcmp(spec, "lonlat")) {
        out->given = 1;
    } else if (!strncmp(spec, "utm:", 4)) {
        long z;
        const char *s = spec + 4;
        if (*s < '0' || *s > '9')
            return vt_cli_fail(VT_EXIT_USAGE, cmd, "--crs %s: %s", spec, crs_help);
        z = strtol(s, &end, 10);
        if (z < 1 || z > 60)
            return vt_cli_fail(VT_EXIT_USAGE, cmd, "--crs %s: UTM zones are 1..60", spec);
        if (*end == 'n' || *end == 'N')
            out->proj.north = 1, end++;
        else if (*end == 's' || *end == 'S')
            out->proj.north = 0, end++;
        if (*end)
            return vt_cli_fail(VT_EXIT_USAGE, cmd, "--crs %s: %s", spec, crs_help);
        out->given = out->forced = 1;
        out->proj.kind = VT_GEO_UTM, out->proj.zone = (int)z;
    } else if (!strcmp(spec, "ups:n") || !strcmp(spec, "ups:s")) {
        out->given = out->forced = 1;
        out->proj.kind = VT_GEO_UPS, out->proj.north = spec[4] == 'n';
    } else if (!strcmp(spec, "tm") || !strncmp(spec, "tm:", 3)) {
        out->given = out->forced = 1;
        out->proj.kind = VT_GEO_TM, out->proj.k0 = 1.0;
        if (spec[2] == ':') {
            out->proj.lon0 = strtod(spec + 3, &end);
            if (end == spec + 3 || *end || !(out->proj.lon0 >= -180 && out->proj.lon0 <= 360))
                return vt_cli_fail(VT_EXIT_USAGE, cmd,
                                   "--crs %s: tm:LON0 needs a central meridian in [-180, 360]",
                                   spec);
        }
    } else {
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "--crs %s: %s", spec, crs_help);
    }
    if (!vt_geo_available())
        return vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "--crs needs GeographicLib, which this build does not include "
                           "(install libgeographiclib-dev and rebuild voroterra)");
    return VT_EXIT_OK;
}

static int format_record(const char *cmd, const char *input, struct vt_cli_geo *g)
{
    size_t len;
    if (vt_georef_format(&g->ref, g->text, sizeof g->text, &len) != VT_OK)
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s: cannot write the georeference record", input);
    return VT_EXIT_OK;
}

/* "UTM zone 10n", "UPS s", "transverse Mercator at lon0 -120.5" */
static void proj_text(char *buf, size_t cap, const struct vt_geo_proj *p)
{
    char s[64];
    switch (p->kind) {
    case VT_GEO_UTM: snprintf(buf, cap, "UTM zone %d%c", p->zone, p->north ? 'n' : 's'); break;
    case VT_GEO_UPS: snprintf(buf, cap, "UPS %c", p->north ? 'n' : 's'); break;
    default:
        vt_cli_format_double(s, sizeof s, p->lon0, -1);
        snprintf(buf, cap, "a transverse Mercator at lon0 %s (the points span UTM zones)", s);
        break;
    }
}

int vt_cli_geo_points(const char *cmd, const char *input, const struct vt_cli_crs *crs,
                      struct vt_points *p, struct vt_cli_geo *g, int quiet)
{
    char err[512], ptxt[128], st[64];
    struct vt_geo_proj proj;
    double lon_ref = NAN, maxlat = 0, xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY,
           ymax = -INFINITY, step, kx0 = INFINITY, ky0 = INFINITY;
    size_t i, bad = 0;
    int r, dec, exact;
    memset(g, 0, sizeof *g);
    vt_georef_init(&g->ref);
    r = vt_geo_choose(p->n, p->x, p->y, crs->forced ? &crs->proj : NULL, &proj, &lon_ref, err,
                      sizeof err);
    if (r != VT_OK)
        return vt_cli_fail(r == VT_E_UNSUPPORTED ? VT_EXIT_USAGE : VT_EXIT_DATA, cmd, "%s: %s",
                           input, err);
    dec = vt_geo_decimals(p->n, p->x, p->y);
    for (i = 0; i < p->n; i++)
        maxlat = fmax(maxlat, fabs(p->y[i]));
    r = vt_geo_forward(&proj, p->n, p->x, p->y, p->x, p->y, &bad, err, sizeof err);
    if (r != VT_OK)
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s: --crs %s: %s", input, crs->spec, err);
    for (i = 0; i < p->n; i++) {
        xmin = fmin(xmin, p->x[i]), xmax = fmax(xmax, p->x[i]);
        ymin = fmin(ymin, p->y[i]), ymax = fmax(ymax, p->y[i]);
    }
    step = vt_geo_lattice_step(dec, maxlat, fmax(xmax - xmin, ymax - ymin), &exact);
    /* Round to the metric step in absolute terms, k = round(x / step), the way decode
     * and report do it for points given later; hand the lattice the offsets
     * (k - kmin) * step, small numbers that lie on the step to far better than its
     * 10^-6 test (x / step itself reaches 10^10 for northings in millimetres). */
    for (i = 0; i < p->n; i++) {
        p->x[i] = nearbyint(p->x[i] / step), p->y[i] = nearbyint(p->y[i] / step);
        kx0 = fmin(kx0, p->x[i]), ky0 = fmin(ky0, p->y[i]);
    }
    for (i = 0; i < p->n; i++)
        p->x[i] = (p->x[i] - kx0) * step, p->y[i] = (p->y[i] - ky0) * step;
    g->ox = kx0 * step, g->oy = ky0 * step;
    g->project = 1;
    g->ref.crs = proj.kind;
    g->ref.proj = proj;
    g->ref.input_lonlat = 1;
    g->ref.lon_ref = nearbyint(lon_ref * 1e9) / 1e9; /* a reference only: short text */
    g->ref.decimals = exact ? dec : -1;
    g->ref.step_m = step;
    if ((r = format_record(cmd, input, g)) != VT_EXIT_OK)
        return r;
    if (!quiet) {
        proj_text(ptxt, sizeof ptxt, &proj);
        vt_cli_format_double(st, sizeof st, step, -1);
        if (dec >= 0)
            vt_cli_fail(0, cmd,
                        "%s: lon/lat projected to %s (WGS84); positions on a %s m lattice "
                        "(input: %d decimals%s)",
                        input, ptxt, st, dec,
                        exact ? "" : ", finer than the lattice can hold: not restored exactly");
        else
            vt_cli_fail(0, cmd, "%s: lon/lat projected to %s (WGS84); positions on a %s m lattice",
                        input, ptxt, st);
    }
    return VT_EXIT_OK;
}

int vt_cli_geo_grid(const char *cmd, const char *input, const struct vt_cli_crs *crs,
                    const struct vt_grid *gr, struct vt_hierarchy_params *prm, struct vt_cli_geo *g,
                    int quiet)
{
    char err[512], a[64], b[64], c[64];
    double clon, clat, dxm, dym, rerr, lon1, lat1;
    uint32_t sx, sy;
    int r;
    memset(g, 0, sizeof *g);
    vt_georef_init(&g->ref);
    if (crs->forced)
        return vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "%s: --crs %s: a grid takes only --crs lonlat (its samples stay on "
                           "their lon/lat grid; projecting them would not keep it regular)",
                           input, crs->spec);
    lon1 = gr->x0 + (double)(gr->w - 1) * gr->dx;
    lat1 = gr->y0 - (double)(gr->h - 1) * gr->dy;
    if (!(gr->dx > 0) || !(gr->dy > 0))
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s: --crs lonlat: the spacing must be positive",
                           input);
    if (!(gr->x0 >= -180 && lon1 <= 360 && lon1 - gr->x0 <= 360))
        return vt_cli_fail(VT_EXIT_DATA, cmd,
                           "%s: --crs lonlat: longitudes %.10g .. %.10g are not within "
                           "[-180, 360] and one turn",
                           input, gr->x0, lon1);
    if (!(gr->y0 <= 90 && lat1 >= -90))
        return vt_cli_fail(VT_EXIT_DATA, cmd,
                           "%s: --crs lonlat: latitudes %.10g .. %.10g are not within [-90, 90]",
                           input, lat1, gr->y0);
    clon = 0.5 * (gr->x0 + lon1), clat = 0.5 * (gr->y0 + lat1);
    r = vt_geo_ground_spacing(clon, clat, gr->dx, gr->dy, &dxm, &dym, err, sizeof err);
    if (r != VT_OK)
        return vt_cli_fail(r == VT_E_UNSUPPORTED ? VT_EXIT_USAGE : VT_EXIT_DATA, cmd, "%s: %s",
                           input, err);
    if (vt_geo_grid_ratio(dxm, dym, gr->w, gr->h, &sx, &sy, &rerr) != VT_OK)
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s: no lattice ratio for %g m x %g m", input, dxm,
                           dym);
    prm->grid_sx = sx, prm->grid_sy = sy;
    g->ref.crs = VT_GEO_LONLAT;
    g->ref.input_lonlat = 1;
    /* informative figures, rounded so that the record stays short: nanodegrees,
     * micrometres, three digits of the error */
    g->ref.center_lon = nearbyint(clon * 1e9) / 1e9,
    g->ref.center_lat = nearbyint(clat * 1e9) / 1e9;
    g->ref.dx_m = nearbyint(dxm * 1e6) / 1e6, g->ref.dy_m = nearbyint(dym * 1e6) / 1e6;
    g->ref.sx = sx, g->ref.sy = sy;
    snprintf(a, sizeof a, "%.3g", rerr);
    g->ref.ratio_error = strtod(a, NULL);
    if ((r = format_record(cmd, input, g)) != VT_EXIT_OK)
        return r;
    if (!quiet) {
        snprintf(a, sizeof a, "%.6g", dxm), snprintf(b, sizeof b, "%.6g", dym);
        snprintf(c, sizeof c, "%.2g", rerr);
        vt_cli_fail(0, cmd,
                    "%s: lon/lat grid: ground spacing %s m x %s m at lon %.6g, lat %.6g (WGS84); "
                    "lattice ratio sx:sy = %u:%u (relative error %s)",
                    input, a, b, clon, clat, (unsigned)sx, (unsigned)sy, c);
    }
    return VT_EXIT_OK;
}

void vt_cli_geo_geometry(const struct vt_cli_geo *g, struct vt_stream_geometry *geo)
{
    if (g->project)
        geo->x0 += g->ox, geo->y0 += g->oy;
    geo->georef = g->text[0] ? g->text : NULL;
}

int vt_cli_geo_stream(const char *cmd, const char *input, const char *text, int need,
                      struct vt_cli_geo *g)
{
    char err[512];
    int r;
    memset(g, 0, sizeof *g);
    r = vt_georef_parse(text ? text : "", &g->ref, err, sizeof err);
    if (r != VT_OK && (need || g->ref.input_lonlat))
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %s", input, err);
    if (r != VT_OK)
        vt_georef_init(&g->ref); /* a record of another writer: plain coordinates */
    g->project =
        (g->ref.crs == VT_GEO_UTM || g->ref.crs == VT_GEO_UPS || g->ref.crs == VT_GEO_TM) &&
        g->ref.input_lonlat;
    return VT_EXIT_OK;
}

int vt_cli_geo_to_plane(const char *cmd, const char *what, const struct vt_cli_geo *g,
                        const struct vt_stream_geometry *geo, size_t n, double *xy)
{
    char err[512];
    size_t i, bad = 0;
    double step = g->ref.step_m, kx0, ky0, *lon, *lat;
    int r;
    if (!g->project || n == 0)
        return VT_EXIT_OK;
    lon = malloc(2 * n * sizeof *lon);
    if (!lon)
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s: out of memory", what);
    lat = lon + n;
    for (i = 0; i < n; i++)
        lon[i] = xy[2 * i], lat[i] = xy[2 * i + 1];
    r = vt_geo_forward(&g->ref.proj, n, lon, lat, lon, lat, &bad, err, sizeof err);
    if (r != VT_OK) {
        free(lon);
        return vt_cli_fail(r == VT_E_UNSUPPORTED ? VT_EXIT_USAGE : VT_EXIT_DATA, cmd, "%s: %s",
                           what, err);
    }
    if (step > 0) {
        /* where compress put such a point: k = round(x / step), on the stream's lattice */
        kx0 = nearbyint(geo->x0 / step), ky0 = nearbyint(geo->y0 / step);
        for (i = 0; i < n; i++) {
            xy[2 * i] = geo->x0 + (nearbyint(lon[i] / step) - kx0) * step;
            xy[2 * i + 1] = geo->y0 + (nearbyint(lat[i] / step) - ky0) * step;
        }
    } else {
        for (i = 0; i < n; i++)
            xy[2 * i] = lon[i], xy[2 * i + 1] = lat[i];
    }
    free(lon);
    return VT_EXIT_OK;
}

int vt_cli_geo_to_lonlat(const char *cmd, const char *what, const struct vt_cli_geo *g, size_t n,
                         double *x, double *y)
{
    char err[512];
    size_t bad = 0;
    int r;
    if (!g->project || n == 0)
        return VT_EXIT_OK;
    r = vt_geo_inverse(&g->ref.proj, g->ref.lon_ref, n, x, y, x, y, &bad, err, sizeof err);
    if (r != VT_OK)
        return vt_cli_fail(r == VT_E_UNSUPPORTED ? VT_EXIT_USAGE : VT_EXIT_DATA, cmd, "%s: %s",
                           what, err);
    return VT_EXIT_OK;
}
