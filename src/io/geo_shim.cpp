/*
 * geo_shim.cpp - the GeographicLib half of voroterra/geo.h: UTM/UPS (UTMUPS), a
 * transverse Mercator centred on the data (TransverseMercator, Krueger's series to
 * 6th order: Karney, "Transverse Mercator with an accuracy of a few nanometers",
 * J. Geodesy 85 (2011)), meridian arcs (Geodesic) and parallel radii (Ellipsoid).
 *
 * One of the two C++ files of the project (ARCHITECTURE.md).  GeographicLib throws
 * GeographicErr on bad input (a latitude of 91, a point far from a forced zone), and
 * any C++ call may throw std::bad_alloc: every entry point validates what it can in
 * plain code first (non-finite values, the latitude and longitude ranges, which
 * GeographicLib would otherwise accept by reducing 400 to 40 degrees), then runs
 * inside one try block whose handlers turn every exception into a status and a
 * one-line message.  Nothing escapes into C.
 */
#include "voroterra/geo.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/Ellipsoid.hpp>
#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/TransverseMercator.hpp>
#include <GeographicLib/UTMUPS.hpp>

using GeographicLib::UTMUPS;

namespace
{

/* The accuracy region of the 6th-order series (TransverseMercator.hpp: 5 nm within
 * 35 degrees of the central meridian), and the easting that bounds it on the way back
 * (35 degrees of longitude on the equator are 3896 km). */
const double TM_MAX_DLON = 35.0;
const double TM_MAX_EASTING = 4.0e6;

int fail(char *err, size_t cap, int code, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

int fail(char *err, size_t cap, int code, const char *fmt, ...)
{
    if (err && cap) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, cap, fmt, ap);
        va_end(ap);
    }
    return code;
}

/* GeographicLib's messages start with a capital ("Latitude 91d not in [-90d, 90d]");
 * the house style wants lowercase. */
std::string lower_first(const char *what)
{
    std::string s(what ? what : "unknown error");
    if (!s.empty() && s[0] >= 'A' && s[0] <= 'Z')
        s[0] = (char)(s[0] - 'A' + 'a');
    return s;
}

/* Longitude difference b - a reduced to [-180, 180). */
double wrap180(double d)
{
    d = std::fmod(d, 360.0);
    if (d < -180.0)
        d += 360.0;
    else if (d >= 180.0)
        d -= 360.0;
    return d;
}

int check_lonlat(size_t i, double lon, double lat, char *err, size_t cap)
{
    if (!std::isfinite(lon) || !std::isfinite(lat))
        return fail(err, cap, VT_E_NONFINITE, "point %zu: %s is not finite", i + 1,
                    std::isfinite(lat) ? "longitude" : "latitude");
    if (!(lat >= -90.0 && lat <= 90.0))
        return fail(err, cap, VT_E_RANGE, "point %zu: latitude %.10g is outside [-90, 90]", i + 1,
                    lat);
    if (!(lon >= -180.0 && lon <= 360.0))
        return fail(err, cap, VT_E_RANGE, "point %zu: longitude %.10g is outside [-180, 360]",
                    i + 1, lon);
    return VT_OK;
}

int check_proj(const vt_geo_proj *p, char *err, size_t cap)
{
    if (!p)
        return fail(err, cap, VT_E_INVALID, "no projection");
    switch (p->kind) {
    case VT_GEO_UTM:
        if (p->zone < 1 || p->zone > 60 || (p->north != 0 && p->north != 1))
            return fail(err, cap, VT_E_INVALID, "utm zone %d%s is not a zone 1..60 n|s", p->zone,
                        p->north == 1   ? "n"
                        : p->north == 0 ? "s"
                                        : "");
        return VT_OK;
    case VT_GEO_UPS:
        if (p->north != 0 && p->north != 1)
            return fail(err, cap, VT_E_INVALID, "ups needs a hemisphere");
        return VT_OK;
    case VT_GEO_TM:
        if (!std::isfinite(p->lon0) || !(p->k0 > 0) || !std::isfinite(p->k0) ||
            !std::isfinite(p->fe) || !std::isfinite(p->fn))
            return fail(err, cap, VT_E_INVALID,
                        "transverse mercator needs a finite lon0, fe, fn and k0 > 0");
        return VT_OK;
    default: return fail(err, cap, VT_E_INVALID, "unknown projection kind %d", p->kind);
    }
}

/* One point, lon/lat -> plane; GeographicLib may throw. */
int forward1(const vt_geo_proj *p, const GeographicLib::TransverseMercator *tm, size_t i,
             double lon, double lat, double *x, double *y, char *err, size_t cap)
{
    int zone;
    bool northp;
    double gamma, k;
    int r = check_lonlat(i, lon, lat, err, cap);
    if (r != VT_OK)
        return r;
    switch (p->kind) {
    case VT_GEO_UTM:
        UTMUPS::Forward(lat, lon, zone, northp, *x, *y, gamma, k, p->zone);
        if (northp != (p->north == 1)) /* continue the northing across the equator */
            UTMUPS::Transfer(zone, northp, *x, *y, zone, p->north == 1, *x, *y, zone);
        return VT_OK;
    case VT_GEO_UPS:
        if ((lat >= 0) != (p->north == 1))
            return fail(err, cap, VT_E_RANGE,
                        "point %zu (lon %.10g, lat %.10g): not in the %s polar region of ups %c",
                        i + 1, lon, lat, p->north ? "north" : "south", p->north ? 'n' : 's');
        UTMUPS::Forward(lat, lon, zone, northp, *x, *y, gamma, k, UTMUPS::UPS);
        return VT_OK;
    default: {
        double d = wrap180(lon - p->lon0);
        if (std::fabs(d) > TM_MAX_DLON)
            return fail(err, cap, VT_E_RANGE,
                        "point %zu (lon %.10g, lat %.10g): %.6g degrees from the central meridian "
                        "%.10g of the transverse mercator (at most %g)",
                        i + 1, lon, lat, std::fabs(d), p->lon0, TM_MAX_DLON);
        tm->Forward(p->lon0, lat, lon, *x, *y, gamma, k);
        *x += p->fe, *y += p->fn;
        return VT_OK;
    }
    }
}

int inverse1(const vt_geo_proj *p, const GeographicLib::TransverseMercator *tm, double lon_ref,
             size_t i, double x, double y, double *lon, double *lat, char *err, size_t cap)
{
    double gamma, k, la = 0, lo = 0;
    if (!std::isfinite(x) || !std::isfinite(y))
        return fail(err, cap, VT_E_NONFINITE, "point %zu: %s is not finite", i + 1,
                    std::isfinite(x) ? "northing" : "easting");
    switch (p->kind) {
    case VT_GEO_UTM:
        /* UTMUPS::Reverse accepts northings continued across the equator */
        UTMUPS::Reverse(p->zone, p->north == 1, x, y, la, lo, gamma, k);
        break;
    case VT_GEO_UPS: UTMUPS::Reverse(UTMUPS::UPS, p->north == 1, x, y, la, lo, gamma, k); break;
    default:
        if (std::fabs(x - p->fe) > TM_MAX_EASTING * p->k0)
            return fail(err, cap, VT_E_RANGE,
                        "point %zu (x %.10g, y %.10g): more than %g km from the central meridian "
                        "of the transverse mercator",
                        i + 1, x, y, TM_MAX_EASTING / 1000.0);
        tm->Reverse(p->lon0, x - p->fe, y - p->fn, la, lo, gamma, k);
        break;
    }
    if (std::isfinite(lon_ref)) {
        /* shift by whole turns only, so a longitude already in range stays bit-exact */
        double turns = std::floor((lo - (lon_ref - 180.0)) / 360.0);
        lo -= 360.0 * turns;
    }
    *lon = lo, *lat = la;
    return VT_OK;
}

/* The exception handlers shared by every entry point: a status and a message. */
int caught(char *err, size_t cap, const char *what_prefix)
{
    try {
        throw;
    } catch (const GeographicLib::GeographicErr &e) {
        return fail(err, cap, VT_E_RANGE, "%s%s", what_prefix, lower_first(e.what()).c_str());
    } catch (const std::bad_alloc &) {
        return fail(err, cap, VT_E_NOMEM, "%sout of memory", what_prefix);
    } catch (const std::exception &e) {
        return fail(err, cap, VT_E_INVALID, "%s%s", what_prefix, lower_first(e.what()).c_str());
    } catch (...) {
        return fail(err, cap, VT_E_INVALID, "%sunknown error in GeographicLib", what_prefix);
    }
}

} // namespace

extern "C" {

int vt_geo_available(void)
{
    return 1;
}

int vt_geo_choose(size_t n, const double *lon, const double *lat, const struct vt_geo_proj *forced,
                  struct vt_geo_proj *out, double *lon_ref, char *err, size_t errcap)
{
    if (!n || !lon || !lat || !out)
        return fail(err, errcap, VT_E_INVALID, "no points");
    try {
        double slon = 0, slat = 0, lo = 0, hi = 0, clon, clat;
        vt_geo_proj p = {};
        for (size_t i = 0; i < n; i++) {
            int r = check_lonlat(i, lon[i], lat[i], err, errcap);
            double u;
            if (r != VT_OK)
                return r;
            u = wrap180(lon[i] - lon[0]); /* unwrapped around the first point */
            slon += u, slat += lat[i];
            lo = i ? std::fmin(lo, u) : u, hi = i ? std::fmax(hi, u) : u;
        }
        clon = lon[0] + slon / (double)n;
        clat = slat / (double)n;
        if (lon_ref)
            *lon_ref = clon;
        if (forced) {
            p = *forced;
            if ((p.kind == VT_GEO_UTM || p.kind == VT_GEO_UPS) && p.north < 0)
                p.north = clat >= 0;
            if (p.kind == VT_GEO_UTM)
                p.lon0 = 6.0 * p.zone - 183.0, p.k0 = 0.9996;
            if (p.kind == VT_GEO_TM && std::isnan(p.lon0))
                p.lon0 = wrap180(std::nearbyint((lon[0] + 0.5 * (lo + hi)) * 1000.0) / 1000.0);
            if (p.kind == VT_GEO_TM && !(p.k0 > 0))
                p.k0 = 1.0;
        } else {
            int zone = UTMUPS::StandardZone(clat, wrap180(clon));
            if (zone == UTMUPS::UPS) {
                p.kind = VT_GEO_UPS, p.north = clat >= 0, p.k0 = 0.994;
            } else {
                size_t i;
                for (i = 0; i < n; i++)
                    if (UTMUPS::StandardZone(lat[i], lon[i]) != zone)
                        break;
                if (i == n) {
                    p.kind = VT_GEO_UTM, p.zone = zone, p.north = clat >= 0;
                    p.lon0 = 6.0 * zone - 183.0, p.k0 = 0.9996;
                } else { /* the set spans zones */
                    p.kind = VT_GEO_TM, p.k0 = 1.0, p.fe = p.fn = 0.0;
                    p.lon0 = wrap180(std::nearbyint((lon[0] + 0.5 * (lo + hi)) * 1000.0) / 1000.0);
                }
            }
        }
        int r = check_proj(&p, err, errcap);
        if (r != VT_OK)
            return r;
        *out = p;
        return VT_OK;
    } catch (...) {
        return caught(err, errcap, "");
    }
}

int vt_geo_forward(const struct vt_geo_proj *p, size_t n, const double *lon, const double *lat,
                   double *x, double *y, size_t *bad, char *err, size_t errcap)
{
    size_t i = 0;
    int r = check_proj(p, err, errcap);
    if (r != VT_OK)
        return r;
    if (n && (!lon || !lat || !x || !y))
        return fail(err, errcap, VT_E_INVALID, "no points");
    try {
        GeographicLib::TransverseMercator tm(GeographicLib::Constants::WGS84_a(),
                                             GeographicLib::Constants::WGS84_f(),
                                             p->kind == VT_GEO_TM ? p->k0 : 1.0);
        for (i = 0; i < n; i++) {
            double xi = 0, yi = 0;
            r = forward1(p, &tm, i, lon[i], lat[i], &xi, &yi, err, errcap);
            if (r != VT_OK) {
                if (bad)
                    *bad = i;
                return r;
            }
            x[i] = xi, y[i] = yi;
        }
        return VT_OK;
    } catch (...) {
        char pre[160];
        if (bad)
            *bad = i;
        if (i < n)
            snprintf(pre, sizeof pre, "point %zu (lon %.10g, lat %.10g): ", i + 1, lon[i], lat[i]);
        else
            pre[0] = 0;
        return caught(err, errcap, pre);
    }
}

int vt_geo_inverse(const struct vt_geo_proj *p, double lon_ref, size_t n, const double *x,
                   const double *y, double *lon, double *lat, size_t *bad, char *err, size_t errcap)
{
    size_t i = 0;
    int r = check_proj(p, err, errcap);
    if (r != VT_OK)
        return r;
    if (n && (!lon || !lat || !x || !y))
        return fail(err, errcap, VT_E_INVALID, "no points");
    try {
        GeographicLib::TransverseMercator tm(GeographicLib::Constants::WGS84_a(),
                                             GeographicLib::Constants::WGS84_f(),
                                             p->kind == VT_GEO_TM ? p->k0 : 1.0);
        for (i = 0; i < n; i++) {
            double lo = 0, la = 0;
            r = inverse1(p, &tm, lon_ref, i, x[i], y[i], &lo, &la, err, errcap);
            if (r != VT_OK) {
                if (bad)
                    *bad = i;
                return r;
            }
            lon[i] = lo, lat[i] = la;
        }
        return VT_OK;
    } catch (...) {
        char pre[160];
        if (bad)
            *bad = i;
        if (i < n)
            snprintf(pre, sizeof pre, "point %zu (x %.10g, y %.10g): ", i + 1, x[i], y[i]);
        else
            pre[0] = 0;
        return caught(err, errcap, pre);
    }
}

int vt_geo_ground_spacing(double lon, double lat, double dlon, double dlat, double *dx_m,
                          double *dy_m, char *err, size_t errcap)
{
    int r = check_lonlat(0, lon, lat, err, errcap);
    if (r != VT_OK)
        return fail(err, errcap, r, "grid centre (lon %.10g, lat %.10g) is not a valid position",
                    lon, lat);
    if (!(dlon > 0) || !(dlat > 0) || !std::isfinite(dlon) || !std::isfinite(dlat))
        return fail(err, errcap, VT_E_INVALID, "grid spacing %g x %g degrees is not positive", dlon,
                    dlat);
    try {
        const GeographicLib::Ellipsoid &el = GeographicLib::Ellipsoid::WGS84();
        double lat1 = std::fmax(-90.0, lat - 0.5 * dlat), lat2 = std::fmin(90.0, lat + 0.5 * dlat);
        double s12 = 0;
        double dx = el.CircleRadius(lat) * dlon * (GeographicLib::Math::pi() / 180.0);
        GeographicLib::Geodesic::WGS84().Inverse(lat1, lon, lat2, lon, s12);
        if (!(dx > 0) || !std::isfinite(dx))
            return fail(err, errcap, VT_E_RANGE,
                        "grid centre at latitude %.10g: a pole has no east-west spacing", lat);
        if (dx_m)
            *dx_m = dx;
        if (dy_m)
            *dy_m = s12;
        return VT_OK;
    } catch (...) {
        return caught(err, errcap, "ground spacing: ");
    }
}

int vt_geo_distance(double lon1, double lat1, double lon2, double lat2, double *metres, char *err,
                    size_t errcap)
{
    int r = check_lonlat(0, lon1, lat1, err, errcap);
    if (r == VT_OK)
        r = check_lonlat(1, lon2, lat2, err, errcap);
    if (r != VT_OK)
        return r;
    try {
        double s12 = 0;
        GeographicLib::Geodesic::WGS84().Inverse(lat1, lon1, lat2, lon2, s12);
        if (metres)
            *metres = s12;
        return VT_OK;
    } catch (...) {
        return caught(err, errcap, "geodesic: ");
    }
}

} // extern "C"
