/*
 * voroterra/geo.h - geographic coordinates: conformal projections to a plane (UTM/UPS
 * and a transverse Mercator centred on the data, through GeographicLib), ground
 * spacing of lon/lat grids, and the georeference record of the stream header.
 *
 * Part of the I/O layer (src/io).  The projections, the ground spacing and the
 * geodesic distance need GeographicLib (vt_geo_available(); vt_io_features() lists
 * "geographiclib"); without it they return VT_E_UNSUPPORTED with a message naming the
 * library.  The record, the grid ratio, the decimal-digit and lattice-step rules are
 * plain C and always present.  docs/IO.md ("GeographicLib projections", "Georeference
 * record") describes the rules and the record's keys.
 *
 * Every angle is in degrees, every length in metres, on the WGS84 ellipsoid.
 * Latitudes must lie in [-90, 90] and longitudes in [-180, 360] (both the -180..180
 * and the 0..360 conventions); anything else, and NaN or infinity, is an error naming
 * the point.  Errors are a status plus one line in err[errcap] (lowercase, no trailing
 * period); no C++ exception ever crosses this interface.
 *
 * Thread-safety: every function is reentrant (no shared mutable state).
 */
#ifndef VOROTERRA_GEO_H
#define VOROTERRA_GEO_H

#include <stddef.h>
#include <stdint.h>

#include "voroterra/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What the coordinates of a stream are. */
enum vt_geo_kind {
    VT_GEO_NONE = 0,  /* no georeference (plain x, y) */
    VT_GEO_UTM = 1,   /* UTM easting/northing in metres (zone, hemisphere) */
    VT_GEO_UPS = 2,   /* universal polar stereographic, metres (hemisphere) */
    VT_GEO_TM = 3,    /* transverse Mercator with central meridian lon0, metres */
    VT_GEO_LONLAT = 4 /* geographic longitude, latitude in degrees (lon/lat grids) */
};

/* A projection from lon/lat to the plane. */
struct vt_geo_proj {
    int kind;      /* VT_GEO_UTM, VT_GEO_UPS or VT_GEO_TM */
    int zone;      /* UTM: 1..60; else 0 */
    int north;     /* UTM, UPS: 1 = northern hemisphere, 0 = southern; for a forced UTM
                       zone given to vt_geo_choose, -1 = from the data's centroid */
    double lon0;   /* TM: central meridian; UTM: the zone's (6 zone - 183, informative) */
    double k0;     /* TM: scale on the central meridian (vt_geo_choose uses 1) */
    double fe, fn; /* TM: false easting and northing (vt_geo_choose uses 0, 0) */
};

/* 1 when this build has GeographicLib (the functions below marked "GeographicLib"
 * work), else 0. */
VT_API int vt_geo_available(void);

/*
 * Choose the projection of a lon/lat point set (GeographicLib).  Without `forced`:
 *   - the centroid is the mean latitude and the mean longitude (unwrapped around the
 *     first point, so that sets across the antimeridian work);
 *   - a centroid in the polar caps (UTMUPS standard zone 0: north of 84N, south of
 *     80S) gives UPS of that hemisphere;
 *   - else, when every point's standard UTM zone (UTMUPS::StandardZone, with the Norway
 *     and Svalbard exceptions) is the centroid's, UTM of that zone, hemisphere of the
 *     centroid (points across the equator keep continuous northings);
 *   - else the set spans zones: a transverse Mercator with k0 = 1, no false origin, and
 *     its central meridian in the middle of the longitude range (rounded to 0.001
 *     degree); every point must then lie within 35 degrees of longitude of it (the
 *     range where GeographicLib's series is accurate to 5 nm), else VT_E_RANGE.
 * With `forced` (a UTM zone, UPS or TM as the user gave it) that projection is used;
 * forced->north = -1 takes the hemisphere from the centroid, a TM with lon0 = NaN is
 * centred as above.  Points are checked by vt_geo_forward.
 *   lon, lat IN  [n] borrowed, n >= 1
 *   forced   IN  or NULL
 *   out      OUT the projection
 *   lon_ref  OUT (may be NULL) the centroid's longitude, in the input's convention:
 *                vt_geo_inverse wraps longitudes into [lon_ref - 180, lon_ref + 180)
 * @return VT_OK, VT_E_INVALID (n = 0, a bad forced projection), VT_E_NONFINITE,
 *         VT_E_RANGE (a coordinate out of range, a point too far from the projection),
 *         VT_E_UNSUPPORTED (no GeographicLib), VT_E_NOMEM.
 */
VT_API int vt_geo_choose(size_t n, const double *lon, const double *lat,
                         const struct vt_geo_proj *forced, struct vt_geo_proj *out, double *lon_ref,
                         char *err, size_t errcap);

/*
 * Project n points to the plane (GeographicLib UTMUPS, TransverseMercator): UTM and
 * UPS as GeoConvert gives them (points of the other hemisphere than p->north get the
 * northing continued across the equator, as UTMUPS::Transfer does); TM as
 * TransverseMercator(WGS84, k0) at lon0, plus fe, fn.  Accuracy about 5 nm.
 *   lon, lat IN  [n], x, y OUT [n] (may alias lon, lat: computed point by point)
 *   bad      OUT (may be NULL) index of the offending point on failure
 * @return VT_OK, VT_E_INVALID (p), VT_E_NONFINITE, VT_E_RANGE (a latitude outside
 *         [-90, 90], a longitude outside [-180, 360], a point outside the projection's
 *         legal range - e.g. far from a forced UTM zone - or more than 35 degrees from a
 *         TM's central meridian), VT_E_UNSUPPORTED, VT_E_NOMEM.
 */
VT_API int vt_geo_forward(const struct vt_geo_proj *p, size_t n, const double *lon,
                          const double *lat, double *x, double *y, size_t *bad, char *err,
                          size_t errcap);

/*
 * The inverse (GeographicLib): plane x, y to lon, lat, longitudes wrapped into
 * [lon_ref - 180, lon_ref + 180) (lon_ref NaN: GeographicLib's [-180, 180]).
 *   x, y IN [n], lon, lat OUT [n] (may alias x, y)
 * @return VT_OK, VT_E_INVALID, VT_E_NONFINITE, VT_E_RANGE (outside the projection's
 *         legal range), VT_E_UNSUPPORTED, VT_E_NOMEM.
 */
VT_API int vt_geo_inverse(const struct vt_geo_proj *p, double lon_ref, size_t n, const double *x,
                          const double *y, double *lon, double *lat, size_t *bad, char *err,
                          size_t errcap);

/*
 * Ground spacing of a lon/lat grid step (dlon, dlat > 0) at (lon, lat) (GeographicLib):
 *   dx_m = the arc of dlon along the parallel of lat (Ellipsoid::CircleRadius),
 *   dy_m = the arc of dlat along the meridian from lat - dlat/2 to lat + dlat/2 (the
 *          meridian is a geodesic: Geodesic::Inverse); both ends are clamped to
 *          [-90, 90].
 * @return VT_OK, VT_E_INVALID (dlon, dlat not > 0), VT_E_NONFINITE, VT_E_RANGE (lat out
 *         of range, or a pole: no east-west spacing), VT_E_UNSUPPORTED.
 */
VT_API int vt_geo_ground_spacing(double lon, double lat, double dlon, double dlat, double *dx_m,
                                 double *dy_m, char *err, size_t errcap);

/* Geodesic distance in metres between two points (GeographicLib Geodesic::WGS84()).
 * @return VT_OK, VT_E_NONFINITE, VT_E_RANGE, VT_E_UNSUPPORTED. */
VT_API int vt_geo_distance(double lon1, double lat1, double lon2, double lat2, double *metres,
                           char *err, size_t errcap);

/*
 * The integer lattice ratio sx:sy closest to dx_m:dy_m for a w x h grid: the pair with
 * the smallest relative error |(sx/sy) / (dx_m/dy_m) - 1| among 1 <= sx, sy <= 4096
 * with (w - 1) sx and (h - 1) sy <= 2^30 - 1 (ties: the smaller sy, then sx); it is
 * in lowest terms.  Column c, row r then lie at lattice point (c sx, r sy): the grid is
 * triangulated in ground proportions to within *rel_err.
 * @return VT_OK, VT_E_INVALID (dx_m, dy_m not positive and finite, w or h = 0).
 */
VT_API int vt_geo_grid_ratio(double dx_m, double dy_m, uint32_t w, uint32_t h, uint32_t *sx,
                             uint32_t *sy, double *rel_err);

/*
 * The decimal digits of lon/lat text: the smallest d in [0, 12] such that every value
 * is within 10^-6 of a multiple of 10^-d (in units of 10^-d), else -1.
 */
VT_API int vt_geo_decimals(size_t n, const double *lon, const double *lat);

/*
 * The metric step scattered lon/lat points are rounded to after projection:
 *   - input with d >= 0 decimals: the largest power of ten <= 1/10 of the smallest
 *     ground length of one digit, 10^-d degree x 6335439 m (the smallest radius of
 *     curvature of WGS84, at the equator's meridian) x pi/180 x cos(max |lat|), and
 *     at most 1 m - so distinct inputs stay distinct and rounding the inverse to d
 *     decimals gives the input's digits back;
 *   - otherwise (d < 0) 1 mm;
 *   - then coarsened by powers of ten until extent_m / step <= 2^30 - 1 (the lattice).
 * *exact OUT (may be NULL): 1 when the first rule's step survived (rounding to d
 * decimals restores the input), else 0.
 */
VT_API double vt_geo_lattice_step(int decimals, double max_abs_lat, double extent_m, int *exact);

/* ---- the georeference record ---------------------------------------------------------
 *
 * Text of "key=value\n" lines (keys [a-z0-9_]+, values without control characters),
 * stored in the stream header (vt_stream_geometry.georef).  docs/IO.md lists the keys.
 */

struct vt_georef {
    int crs;                 /* enum vt_geo_kind of the stream's coordinates */
    struct vt_geo_proj proj; /* crs UTM, UPS, TM: the projection */
    int input_lonlat;        /* 1: the input was lon/lat (decode --at reads lon/lat) */
    double lon_ref;          /* input_lonlat: inverse longitudes lie in [lon_ref - 180,
                                lon_ref + 180); NaN if not recorded */
    int decimals;            /* the input's lon/lat decimal digits, or -1 */
    double step_m;           /* scattered: metric step of the projected positions, or 0 */
    /* lon/lat grids (crs VT_GEO_LONLAT with a grid; 0 when absent) */
    double center_lon, center_lat;
    double dx_m, dy_m;  /* ground spacing at the centre */
    uint32_t sx, sy;    /* the lattice ratio (as the stream header's sx, sy) */
    double ratio_error; /* relative error of sx:sy against dx_m:dy_m */
};

/* A record with crs = VT_GEO_NONE, decimals = -1, lon_ref = NaN, the rest 0. */
VT_API void vt_georef_init(struct vt_georef *g);

/*
 * Write the record's text into dst[cap] (NUL-terminated), *len OUT its length without
 * the NUL (always set).  Numbers are the shortest text that reads back exactly.
 * @return VT_OK, VT_E_DST_TOO_SMALL, VT_E_INVALID (crs NONE or unknown).
 */
VT_API int vt_georef_format(const struct vt_georef *g, char *dst, size_t cap, size_t *len);

/*
 * Parse a record.  "" gives crs = VT_GEO_NONE.  Unknown keys are ignored (later
 * writers may add some); a key given twice, a line that is not key=value, a bad number
 * or a missing required key is VT_E_CORRUPT; a crs or datum this version does not know
 * is VT_E_UNSUPPORTED (out->input_lonlat is still set from its key).
 * @return VT_OK, VT_E_CORRUPT, VT_E_UNSUPPORTED, VT_E_INVALID (NULL).
 */
VT_API int vt_georef_parse(const char *text, struct vt_georef *out, char *err, size_t errcap);

/*
 * Iterate over the record's lines: *pos starts at the text, each call copies the next
 * key and value (truncated to kcap, vcap with a NUL) and advances *pos.
 * @return VT_OK (a pair), VT_E_NOT_FOUND (end), VT_E_CORRUPT (a line that is not
 *         key=value; *pos then skips it).
 */
VT_API int vt_georef_next(const char **pos, char *key, size_t kcap, char *val, size_t vcap);

#ifdef __cplusplus
}
#endif
#endif /* VOROTERRA_GEO_H */
