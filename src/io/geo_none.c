/*
 * geo_none.c - the GeographicLib half of voroterra/geo.h in a build without it: every
 * function says so.  (The real one is src/io/geo_shim.cpp, compiled when CMake finds
 * GeographicLib through pkg-config.)
 */
#include "voroterra/geo.h"

#include <stdio.h>

static int unsupported(char *err, size_t errcap)
{
    if (err && errcap)
        snprintf(err, errcap,
                 "this build has no GeographicLib support (install "
                 "libgeographiclib-dev and rebuild voroterra)");
    return VT_E_UNSUPPORTED;
}

int vt_geo_available(void)
{
    return 0;
}

int vt_geo_choose(size_t n, const double *lon, const double *lat, const struct vt_geo_proj *forced,
                  struct vt_geo_proj *out, double *lon_ref, char *err, size_t errcap)
{
    return unsupported(err, errcap);
}

int vt_geo_forward(const struct vt_geo_proj *p, size_t n, const double *lon, const double *lat,
                   double *x, double *y, size_t *bad, char *err, size_t errcap)
{
    return unsupported(err, errcap);
}

int vt_geo_inverse(const struct vt_geo_proj *p, double lon_ref, size_t n, const double *x,
                   const double *y, double *lon, double *lat, size_t *bad, char *err, size_t errcap)
{
    return unsupported(err, errcap);
}

int vt_geo_ground_spacing(double lon, double lat, double dlon, double dlat, double *dx_m,
                          double *dy_m, char *err, size_t errcap)
{
    return unsupported(err, errcap);
}

int vt_geo_distance(double lon1, double lat1, double lon2, double lat2, double *metres, char *err,
                    size_t errcap)
{
    return unsupported(err, errcap);
}
