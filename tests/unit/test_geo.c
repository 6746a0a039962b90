/*
 * test_geo.c - voroterra/geo.h: projections against GeographicLib's own command-line
 * tools (values hard-coded below with the commands that made them), round trips over a
 * whole UTM zone and across zone boundaries, clear errors for impossible coordinates
 * (no C++ exception may escape: one would abort this C program), ground spacing against
 * closed-form ellipsoid formulas, the grid ratio against a brute-force search, and the
 * georeference record.  Without GeographicLib (VT_HAVE_GEO undefined) the projection
 * checks are skipped with a message and the stubs must say which library is missing.
 */
#include "voroterra/geo.h"
#include "voroterra/delaunay.h"
#include "test_util.h"

#define DEG (3.14159265358979323846 / 180.0)
#define WGS84_A 6378137.0
#define WGS84_F (1.0 / 298.257223563)

static void test_decimals_and_step(void)
{
    double lon[3] = { -123.123456, -123.5, -122.000001 }, lat[3] = { 45.5, 45.25, 45.123 };
    double flon[2] = { -123.13947496993458, -123.4 }, flat[2] = { 45.29498615822965, 45.6 };
    double ilon[2] = { 10, 11 }, ilat[2] = { 40, 41 };
    int exact;
    double s;
    CHECK(vt_geo_decimals(3, lon, lat) == 6, "6 decimals: %d", vt_geo_decimals(3, lon, lat));
    CHECK(vt_geo_decimals(2, flon, flat) == -1, "full doubles: %d", vt_geo_decimals(2, flon, flat));
    CHECK(vt_geo_decimals(2, ilon, ilat) == 0, "integers");
    /* 1e-6 degree at 45 N: 0.078 m along the parallel at the smallest radius -> 1 mm */
    s = vt_geo_lattice_step(6, 45.5, 1e4, &exact);
    CHECK(s == 1e-3 && exact, "6 decimals at 45N: %g", s);
    s = vt_geo_lattice_step(2, 45.5, 1e4, &exact); /* 78 m / 10 -> capped at 1 m */
    CHECK(s == 1.0 && exact, "2 decimals: %g", s);
    s = vt_geo_lattice_step(6, 89.9, 1e3, &exact); /* 1.9e-4 m / 10 -> 1e-5 */
    CHECK(fabs(s - 1e-5) < 1e-20 && exact, "6 decimals at 89.9N: %g", s);
    s = vt_geo_lattice_step(-1, 0, 1e5, &exact);
    CHECK(s == 1e-3 && !exact, "no decimals: 1 mm, got %g", s);
    s = vt_geo_lattice_step(-1, 0, 2e6, &exact); /* 2e9 steps of 1 mm do not fit */
    CHECK(fabs(s - 1e-2) < 1e-18 && 2e6 / s <= VT_COORD_MAX, "2000 km: %g", s);
    s = vt_geo_lattice_step(8, 10, 5e6, &exact);
    CHECK(5e6 / s <= VT_COORD_MAX && !exact, "coarsened step loses exactness: %g %d", s, exact);
}

/* The best ratio by brute force over every pair, against vt_geo_grid_ratio. */
static void test_grid_ratio(void)
{
    uint32_t sx, sy, w, h;
    double e;
    uint64_t seed = 6;
    int k;
    CHECK(vt_geo_grid_ratio(2, 1, 100, 100, &sx, &sy, &e) == VT_OK && sx == 2 && sy == 1 && e == 0,
          "2:1 -> %u:%u", sx, sy);
    CHECK(vt_geo_grid_ratio(30, 30, 10, 10, &sx, &sy, &e) == VT_OK && sx == 1 && sy == 1 && e == 0,
          "1:1 -> %u:%u", sx, sy);
    /* pi: 355/113 is the best rational approximation with both terms <= 4096 */
    CHECK(vt_geo_grid_ratio(3.14159265358979323846, 1, 1000, 1000, &sx, &sy, &e) == VT_OK &&
              sx == 355 && sy == 113 && e < 1e-7,
          "pi -> %u:%u (%g)", sx, sy, e);
    CHECK(vt_geo_grid_ratio(0, 1, 10, 10, &sx, &sy, &e) == VT_E_INVALID, "zero spacing");
    CHECK(vt_geo_grid_ratio(NAN, 1, 10, 10, &sx, &sy, &e) == VT_E_INVALID, "nan spacing");
    CHECK(vt_geo_grid_ratio(1, 1, 0, 10, &sx, &sy, &e) == VT_E_INVALID, "empty grid");
    /* the lattice bound: (w - 1) sx <= 2^30 - 1 */
    w = 1u << 20, h = 3;
    CHECK(vt_geo_grid_ratio(7.3, 1, w, h, &sx, &sy, &e) == VT_OK &&
              (uint64_t)(w - 1) * sx <= VT_COORD_MAX && (uint64_t)(h - 1) * sy <= VT_COORD_MAX,
          "bounded: %u:%u", sx, sy);
    for (k = 0; k < 200; k++) {
        double r = exp(6 * t_unif(&seed) - 3), best = INFINITY;
        uint32_t p, q, bp = 0, bq = 0, xmax, ymax;
        w = 2 + (uint32_t)t_randint(&seed, 1 << 22), h = 2 + (uint32_t)t_randint(&seed, 1 << 22);
        xmax = VT_COORD_MAX / (w - 1), ymax = VT_COORD_MAX / (h - 1);
        xmax = xmax > 4096 ? 4096 : xmax, ymax = ymax > 4096 ? 4096 : ymax;
        if ((uint64_t)xmax * ymax > 4000000) /* keep the brute force small */
            continue;
        for (q = 1; q <= ymax; q++)
            for (p = 1; p <= xmax; p++) {
                double ee = fabs((double)p / q / r - 1.0);
                if (ee < best)
                    best = ee, bp = p, bq = q;
            }
        CHECK(vt_geo_grid_ratio(r, 1, w, h, &sx, &sy, &e) == VT_OK, "ratio %g", r);
        CHECK(fabs(e - best) <= 1e-15 * best + 1e-300 && sx <= xmax && sy <= ymax,
              "ratio %g, bounds %u, %u: got %u:%u (%.17g), brute force %u:%u (%.17g)", r, xmax,
              ymax, sx, sy, e, bp, bq, best);
        CHECK(fabs((double)sx / sy / r - 1.0) == e, "reported error matches the pair");
    }
}

static void test_record(void)
{
    struct vt_georef g, b;
    char buf[1024], err[256], key[32], val[64];
    size_t len;
    const char *pos;
    int n = 0;
    vt_georef_init(&g);
    CHECK(vt_georef_format(&g, buf, sizeof buf, &len) == VT_E_INVALID, "crs none");
    g.crs = VT_GEO_UTM;
    g.proj.kind = VT_GEO_UTM, g.proj.zone = 10, g.proj.north = 1;
    g.input_lonlat = 1, g.lon_ref = -123.25, g.decimals = 6, g.step_m = 1e-3;
    CHECK(vt_georef_format(&g, buf, sizeof buf, &len) == VT_OK && len == strlen(buf), "format");
    CHECK(strstr(buf, "crs=utm\ndatum=WGS84\nzone=10\nhemisphere=n\n") == buf &&
              strstr(buf, "input=lonlat\n") && strstr(buf, "step_m=0.001\n") &&
              strstr(buf, "decimals=6\n") && strstr(buf, "lon_ref=-123.25\n"),
          "utm record:\n%s", buf);
    CHECK(vt_georef_format(&g, buf, 10, &len) == VT_E_DST_TOO_SMALL && len > 10 && strlen(buf) == 9,
          "too small: truncated, NUL-terminated, length reported");
    vt_georef_format(&g, buf, sizeof buf, &len);
    CHECK(vt_georef_parse(buf, &b, err, sizeof err) == VT_OK, "parse: %s", err);
    CHECK(b.crs == VT_GEO_UTM && b.proj.kind == VT_GEO_UTM && b.proj.zone == 10 &&
              b.proj.north == 1 && b.input_lonlat && b.lon_ref == -123.25 && b.decimals == 6 &&
              b.step_m == 1e-3 && b.proj.k0 == 0.9996 && b.proj.fe == 500000,
          "utm round trip");
    for (pos = buf; vt_georef_next(&pos, key, sizeof key, val, sizeof val) == VT_OK;)
        n++;
    CHECK(n == 8, "8 keys, got %d", n);

    vt_georef_init(&g);
    g.crs = VT_GEO_TM, g.proj.kind = VT_GEO_TM, g.proj.lon0 = -120.123, g.proj.k0 = 1;
    g.proj.fn = 0.1, g.input_lonlat = 1, g.lon_ref = 0.1 + 0.2;
    vt_georef_format(&g, buf, sizeof buf, &len);
    CHECK(vt_georef_parse(buf, &b, err, sizeof err) == VT_OK && b.proj.kind == VT_GEO_TM &&
              b.proj.lon0 == -120.123 && b.proj.k0 == 1 && b.proj.fn == 0.1 &&
              b.lon_ref == 0.1 + 0.2,
          "tm round trip (shortest exact numbers):\n%s", buf);

    vt_georef_init(&g);
    g.crs = VT_GEO_LONLAT, g.input_lonlat = 1, g.center_lon = 235.98, g.center_lat = 49.0;
    g.dx_m = 2439.5, g.dy_m = 2431.25, g.sx = 3037, g.sy = 3027, g.ratio_error = 1.5e-7;
    vt_georef_format(&g, buf, sizeof buf, &len);
    CHECK(vt_georef_parse(buf, &b, err, sizeof err) == VT_OK && b.crs == VT_GEO_LONLAT &&
              b.sx == 3037 && b.sy == 3027 && b.dx_m == 2439.5 && b.dy_m == 2431.25 &&
              b.ratio_error == 1.5e-7 && b.center_lon == 235.98,
          "lonlat grid round trip:\n%s", buf);

    vt_georef_init(&g);
    g.crs = VT_GEO_UPS, g.proj.kind = VT_GEO_UPS, g.proj.north = 0;
    vt_georef_format(&g, buf, sizeof buf, &len);
    CHECK(vt_georef_parse(buf, &b, err, sizeof err) == VT_OK && b.proj.kind == VT_GEO_UPS &&
              b.proj.north == 0 && !b.input_lonlat,
          "ups round trip:\n%s", buf);

    CHECK(vt_georef_parse("", &b, err, sizeof err) == VT_OK && b.crs == VT_GEO_NONE, "empty");
    CHECK(vt_georef_parse("crs=utm\nzone=10\nhemisphere=n\nfuture_key=x y z\n", &b, err,
                          sizeof err) == VT_OK,
          "unknown keys are ignored: %s", err);
    CHECK(vt_georef_parse("crs=utm\nzone=10\nzone=11\nhemisphere=n\n", &b, err, sizeof err) ==
                  VT_E_CORRUPT &&
              strstr(err, "zone") && strstr(err, "twice"),
          "duplicate: %s", err);
    CHECK(vt_georef_parse("crs=utm\nhemisphere=n\n", &b, err, sizeof err) == VT_E_CORRUPT &&
              strstr(err, "zone"),
          "utm without zone: %s", err);
    CHECK(vt_georef_parse("crs=utm\nzone=61\nhemisphere=n\n", &b, err, sizeof err) == VT_E_CORRUPT,
          "zone 61");
    CHECK(vt_georef_parse("crs=utm\nzone=10\nhemisphere=x\n", &b, err, sizeof err) == VT_E_CORRUPT,
          "hemisphere x");
    CHECK(vt_georef_parse("crs=tm\nlon0=abc\n", &b, err, sizeof err) == VT_E_CORRUPT &&
              strstr(err, "lon0"),
          "bad number: %s", err);
    CHECK(vt_georef_parse("crs=utm\nno equals sign\n", &b, err, sizeof err) == VT_E_CORRUPT &&
              strstr(err, "entry 2"),
          "bad line: %s", err);
    CHECK(vt_georef_parse("Crs=utm\n", &b, err, sizeof err) == VT_E_CORRUPT, "key charset");
    CHECK(vt_georef_parse("units=m\n", &b, err, sizeof err) == VT_E_CORRUPT &&
              strstr(err, "no crs"),
          "no crs: %s", err);
    /* the golden ok_georef stream's record: another writer's crs */
    CHECK(vt_georef_parse("crs=EPSG:32610\nunits=m\n", &b, err, sizeof err) == VT_E_UNSUPPORTED &&
              strstr(err, "EPSG:32610"),
          "unknown crs: %s", err);
    CHECK(vt_georef_parse("crs=utm\nzone=10\nhemisphere=n\ndatum=NAD27\ninput=lonlat\n", &b, err,
                          sizeof err) == VT_E_UNSUPPORTED &&
              b.input_lonlat,
          "other datum: %s", err);
    pos = "a=1\n\nbad line\nb_2=x\n";
    CHECK(vt_georef_next(&pos, key, sizeof key, val, sizeof val) == VT_OK && !strcmp(key, "a") &&
              !strcmp(val, "1"),
          "next 1");
    CHECK(vt_georef_next(&pos, key, sizeof key, val, sizeof val) == VT_E_CORRUPT, "next bad");
    CHECK(vt_georef_next(&pos, key, sizeof key, val, sizeof val) == VT_OK && !strcmp(key, "b_2"),
          "next after bad");
    CHECK(vt_georef_next(&pos, key, sizeof key, val, sizeof val) == VT_E_NOT_FOUND, "end");

    /* The record is untrusted input from a stream header: mutated records (bytes
     * replaced, dropped, lines repeated) must parse to a documented status, never
     * crash or read out of bounds (ASan builds run this too). */
    {
        uint64_t seed = 61;
        char src[1024], m[1200];
        size_t sl, k;
        int i;
        vt_georef_init(&g);
        g.crs = VT_GEO_TM, g.proj.kind = VT_GEO_TM, g.proj.lon0 = 12.5, g.proj.k0 = 1;
        g.input_lonlat = 1, g.lon_ref = 12.25, g.decimals = 4, g.step_m = 0.1;
        g.sx = 3, g.sy = 2, g.dx_m = 30, g.dy_m = 20, g.ratio_error = 0;
        vt_georef_format(&g, src, sizeof src, &sl);
        for (i = 0; i < 5000; i++) {
            size_t ml = 0;
            int st, r2 = t_randint(&seed, 4);
            for (k = 0; k < sl && ml + 40 < sizeof m; k++) {
                int u = t_randint(&seed, 100);
                if (u < 2)
                    continue; /* drop a byte */
                if (u < 4)
                    m[ml++] = (char)(1 + t_randint(&seed, 255)); /* replace it */
                else
                    m[ml++] = src[k];
                if (r2 == 0 && src[k] == '\n' && u > 96) { /* repeat a line */
                    memcpy(m + ml, "zone=7\n", 7);
                    ml += 7;
                }
            }
            m[ml] = 0;
            st = vt_georef_parse(m, &b, err, sizeof err);
            CHECK(st == VT_OK || st == VT_E_CORRUPT || st == VT_E_UNSUPPORTED,
                  "mutated record: status %d", st);
            CHECK(st == VT_OK || strlen(err) > 0, "a failure has a message");
            for (pos = m;
                 (st = vt_georef_next(&pos, key, sizeof key, val, sizeof val)) != VT_E_NOT_FOUND;)
                CHECK(st == VT_OK || st == VT_E_CORRUPT, "next: %d", st);
        }
    }
}

#ifdef VT_HAVE_GEO

/* ground distance of a small lon/lat difference at lat, in metres (a local flat-earth
 * conversion: plenty for differences of nanodegrees) */
static double ground(double dlon, double dlat, double lat)
{
    double dx = dlon * DEG * WGS84_A * cos(lat * DEG), dy = dlat * DEG * WGS84_A;
    return sqrt(dx * dx + dy * dy);
}

static double wrap360(double d)
{
    d = fmod(d, 360.0);
    if (d > 180)
        d -= 360;
    if (d < -180)
        d += 360;
    return d;
}

struct ref_point {
    double lat, lon;
    int zone, north; /* GeoConvert's standard zone (0 = UPS) */
    double x, y;
};

/* GeoConvert -u -p 6 (GeographicLib 2.1.2, geographiclib-tools), input "lat lon":
 *   echo "45.5 -123.1" | GeoConvert -u -p 6   ->  10n 492187.320015 5038501.367269
 * and likewise for each line. */
static const struct ref_point geoconvert[] = {
    { 45.5, -123.1, 10, 1, 492187.320015, 5038501.367269 },
    { -33.9, 151.2, 56, 0, 333568.941012, 6247473.336844 },
    { 0, -123, 10, 1, 500000.000000, 0.000000 },
    { 60, 5, 32, 1, 276979.926401, 6658157.202407 },      /* Norway: 32V, not 31 */
    { 78.2, 15.6, 33, 1, 513696.945417, 8680760.053196 }, /* Svalbard: 33X */
    { -79.9, 10, 32, 0, 519576.611014, 1129407.482634 },
    { 84, -123, 0, 1, 1440835.098086, 2363125.933152 }, /* UPS north */
    { 88, 40, 0, 1, 2142743.374560, 1829885.070550 },
    { 89.999, -1, 0, 1, 1999998.062367, 1999888.993094 },
    { -85, 40, 0, 0, 2357041.128890, 2425505.048058 }, /* UPS south */
};

static void test_geoconvert(void)
{
    size_t i;
    char err[256];
    for (i = 0; i < sizeof geoconvert / sizeof geoconvert[0]; i++) {
        const struct ref_point *q = &geoconvert[i];
        struct vt_geo_proj p;
        double x, y, lon, lat, lon_ref;
        int r = vt_geo_choose(1, &q->lon, &q->lat, NULL, &p, &lon_ref, err, sizeof err);
        CHECK(r == VT_OK, "choose %g %g: %s", q->lat, q->lon, err);
        CHECK(q->zone ? (p.kind == VT_GEO_UTM && p.zone == q->zone && p.north == q->north)
                      : (p.kind == VT_GEO_UPS && p.north == q->north),
              "%g %g: zone %d%s (kind %d north %d), GeoConvert %d%c", q->lat, q->lon, p.zone,
              p.north ? "n" : "s", p.kind, p.north, q->zone, q->north ? 'n' : 's');
        r = vt_geo_forward(&p, 1, &q->lon, &q->lat, &x, &y, NULL, err, sizeof err);
        CHECK(r == VT_OK && fabs(x - q->x) <= 1e-6 && fabs(y - q->y) <= 1e-6,
              "%g %g: %.6f %.6f, GeoConvert %.6f %.6f (%s)", q->lat, q->lon, x, y, q->x, q->y,
              r ? err : "");
        r = vt_geo_inverse(&p, lon_ref, 1, &x, &y, &lon, &lat, NULL, err, sizeof err);
        CHECK(r == VT_OK && ground(lon - q->lon, lat - q->lat, q->lat) < 1e-6, "inverse %g %g",
              q->lat, q->lon);
    }
    /* a forced zone continues the northing across the equator:
     *   echo "-0.5 -124.4" | GeoConvert -u -z 10n -p 6  ->  10n 344205.338141 -55281.649669 */
    {
        struct vt_geo_proj p = { VT_GEO_UTM, 10, 1, -123, 0.9996, 0, 0 };
        double lon = -124.4, lat = -0.5, x, y, lo, la;
        CHECK(vt_geo_forward(&p, 1, &lon, &lat, &x, &y, NULL, err, sizeof err) == VT_OK &&
                  fabs(x - 344205.338141) <= 1e-6 && fabs(y + 55281.649669) <= 1e-6,
              "10n across the equator: %.6f %.6f", x, y);
        CHECK(vt_geo_inverse(&p, NAN, 1, &x, &y, &lo, &la, NULL, err, sizeof err) == VT_OK &&
                  fabs(lo - lon) < 1e-11 && fabs(la - lat) < 1e-11,
              "and back: %s", err);
    }
    /* TransverseMercatorProj -s -l -121.5 -k 1 -p 6 (the 6th-order series), "lat lon":
     *   45.5 -123.1   -> -125052.642761 5041758.252045
     *   45.5 -119.8   ->  132868.397137 5041918.833372
     *   0 -126        -> -501456.996153 0.000000
     *   -12.25 -121.0 ->  54401.265298 -1354790.655855 */
    {
        static const double tmref[4][4] = { { 45.5, -123.1, -125052.642761, 5041758.252045 },
                                            { 45.5, -119.8, 132868.397137, 5041918.833372 },
                                            { 0, -126, -501456.996153, 0.0 },
                                            { -12.25, -121.0, 54401.265298, -1354790.655855 } };
        struct vt_geo_proj p = { VT_GEO_TM, 0, 0, -121.5, 1.0, 0, 0 };
        for (i = 0; i < 4; i++) {
            double x, y;
            CHECK(vt_geo_forward(&p, 1, &tmref[i][1], &tmref[i][0], &x, &y, NULL, err,
                                 sizeof err) == VT_OK &&
                      fabs(x - tmref[i][2]) <= 1e-6 && fabs(y - tmref[i][3]) <= 1e-6,
                  "tm %g %g: %.6f %.6f", tmref[i][0], tmref[i][1], x, y);
        }
    }
}

/* A grid over all of zone 10 (126W..120W, edges included, and beyond the equator in
 * both hemispheres): forward then inverse within 1 mm (GeographicLib: 5 nm). */
static void test_round_trip_zone(void)
{
    static double lon[4000], lat[4000], x[4000], y[4000], lo[4000], la[4000];
    size_t n = 0, i, bad = 0;
    int hemi;
    char err[256];
    double worst = 0;
    for (hemi = 1; hemi >= 0; hemi--) {
        struct vt_geo_proj p = { VT_GEO_UTM, 10, hemi, -123, 0.9996, 0, 0 };
        double a, b;
        n = 0;
        for (a = -126.0; a <= -120.0 + 1e-9; a += 0.25)
            for (b = hemi ? -1.0 : -80.0; b <= (hemi ? 84.0 : 1.0) + 1e-9; b += hemi ? 1.0 : 1.0) {
                lon[n] = a, lat[n] = b;
                n++;
            }
        CHECK(vt_geo_forward(&p, n, lon, lat, x, y, &bad, err, sizeof err) == VT_OK,
              "forward over zone 10%c: point %zu: %s", hemi ? 'n' : 's', bad, err);
        CHECK(vt_geo_inverse(&p, -123.0, n, x, y, lo, la, &bad, err, sizeof err) == VT_OK,
              "inverse: %s", err);
        for (i = 0; i < n; i++) {
            double d = ground(wrap360(lo[i] - lon[i]), la[i] - lat[i], lat[i]);
            worst = d > worst ? d : worst;
        }
        /* in place (the API allows x = lon) */
        memcpy(x, lon, n * sizeof *x), memcpy(y, lat, n * sizeof *y);
        CHECK(vt_geo_forward(&p, n, x, y, x, y, NULL, err, sizeof err) == VT_OK &&
                  vt_geo_inverse(&p, -123.0, n, x, y, x, y, NULL, err, sizeof err) == VT_OK &&
                  fabs(x[n / 2] - lon[n / 2]) < 1e-9 && fabs(y[n / 2] - lat[n / 2]) < 1e-9,
              "in place");
    }
    CHECK(worst < 1e-3, "worst round trip over the zone: %g m", worst);
    CHECK(worst < 1e-7, "GeographicLib is good to nanometres: %g m", worst);
}

static void test_zone_boundary(void)
{
    /* points on both sides of 120W (zones 10 and 11) */
    double lon[6] = { -120.6, -120.2, -119.9, -119.4, -120.05, -119.95 };
    double lat[6] = { 45.1, 45.4, 45.2, 45.6, 45.3, 45.35 };
    double x[6], y[6], lo[6], la[6], lon_ref, worst = 0;
    struct vt_geo_proj p;
    char err[256];
    size_t i;
    CHECK(vt_geo_choose(6, lon, lat, NULL, &p, &lon_ref, err, sizeof err) == VT_OK, "%s", err);
    CHECK(p.kind == VT_GEO_TM && p.lon0 == -120.0 && p.k0 == 1.0,
          "spanning zones 10/11: centred tm, got kind %d lon0 %.17g", p.kind, p.lon0);
    CHECK(vt_geo_forward(&p, 6, lon, lat, x, y, NULL, err, sizeof err) == VT_OK, "%s", err);
    CHECK(vt_geo_inverse(&p, lon_ref, 6, x, y, lo, la, NULL, err, sizeof err) == VT_OK, "%s", err);
    for (i = 0; i < 6; i++) {
        double d = ground(lo[i] - lon[i], la[i] - lat[i], lat[i]);
        worst = d > worst ? d : worst;
    }
    CHECK(worst < 1e-3, "tm round trip: %g m", worst);
    /* the same points inside zone 10 only: utm */
    CHECK(vt_geo_choose(2, lon, lat, NULL, &p, NULL, err, sizeof err) == VT_OK &&
              p.kind == VT_GEO_UTM && p.zone == 10 && p.north == 1,
          "inside zone 10: utm 10n");
    /* across the antimeridian: centred at 180, longitudes back in the first point's
     * convention (within 180 degrees of the centroid) */
    {
        double alon[3] = { 179.5, -179.5, 179.9 }, alat[3] = { -17, -16.5, -16.8 };
        CHECK(vt_geo_choose(3, alon, alat, NULL, &p, &lon_ref, err, sizeof err) == VT_OK &&
                  p.kind == VT_GEO_TM && fabs(wrap360(p.lon0 - 180.0)) < 1e-9 &&
                  fabs(lon_ref - 179.96666666666667) < 1e-9,
              "antimeridian: kind %d lon0 %g lon_ref %.17g", p.kind, p.lon0, lon_ref);
        CHECK(vt_geo_forward(&p, 3, alon, alat, x, y, NULL, err, sizeof err) == VT_OK &&
                  vt_geo_inverse(&p, lon_ref, 3, x, y, lo, la, NULL, err, sizeof err) == VT_OK,
              "%s", err);
        CHECK(fabs(lo[0] - 179.5) < 1e-9 && fabs(lo[1] - 180.5) < 1e-9 && fabs(la[1] + 16.5) < 1e-9,
              "wrapped: %.12g %.12g", lo[0], lo[1]);
    }
    /* the 0..360 convention is kept (topobathy's longitudes) */
    {
        double blon[2] = { 234.5, 235.0 }, blat[2] = { 48.5, 48.7 };
        CHECK(vt_geo_choose(2, blon, blat, NULL, &p, &lon_ref, err, sizeof err) == VT_OK &&
                  p.kind == VT_GEO_UTM && p.zone == 10 &&
                  vt_geo_forward(&p, 2, blon, blat, x, y, NULL, err, sizeof err) == VT_OK &&
                  vt_geo_inverse(&p, lon_ref, 2, x, y, lo, la, NULL, err, sizeof err) == VT_OK &&
                  fabs(lo[0] - 234.5) < 1e-9 && fabs(lo[1] - 235.0) < 1e-9,
              "0..360: %.12g %.12g (%s)", lo[0], lo[1], err);
    }
    /* forced tm centred on the data, and a forced utm hemisphere from the data */
    {
        struct vt_geo_proj f = { VT_GEO_TM, 0, -1, NAN, 0, 0, 0 };
        CHECK(vt_geo_choose(6, lon, lat, &f, &p, NULL, err, sizeof err) == VT_OK &&
                  p.kind == VT_GEO_TM && p.lon0 == -120.0 && p.k0 == 1.0,
              "forced tm: lon0 %g k0 %g", p.lon0, p.k0);
        f.kind = VT_GEO_UTM, f.zone = 11;
        CHECK(vt_geo_choose(6, lon, lat, &f, &p, NULL, err, sizeof err) == VT_OK &&
                  p.kind == VT_GEO_UTM && p.zone == 11 && p.north == 1,
              "forced utm:11 gets n from the data");
    }
}

static void test_errors(void)
{
    struct vt_geo_proj p = { VT_GEO_UTM, 10, 1, -123, 0.9996, 0, 0 }, q;
    double lon[3] = { -123, -123.2, -123.1 }, lat[3] = { 45, 91, 45 }, x[3], y[3];
    char err[256];
    size_t bad = 99;
    int r;
    r = vt_geo_forward(&p, 3, lon, lat, x, y, &bad, err, sizeof err);
    CHECK(r == VT_E_RANGE && bad == 1 && strstr(err, "point 2") && strstr(err, "latitude 91"),
          "latitude 91: %d %zu %s", r, bad, err);
    lat[1] = NAN;
    r = vt_geo_forward(&p, 3, lon, lat, x, y, &bad, err, sizeof err);
    CHECK(r == VT_E_NONFINITE && bad == 1 && strstr(err, "latitude is not finite"), "nan: %s", err);
    lat[1] = 45, lon[2] = 400;
    r = vt_geo_forward(&p, 3, lon, lat, x, y, &bad, err, sizeof err);
    CHECK(r == VT_E_RANGE && bad == 2 && strstr(err, "longitude 400"), "longitude 400: %s", err);
    r = vt_geo_choose(3, lon, lat, NULL, &q, NULL, err, sizeof err);
    CHECK(r == VT_E_RANGE && strstr(err, "longitude 400"), "choose, longitude 400: %s", err);
    lon[2] = -INFINITY;
    CHECK(vt_geo_choose(3, lon, lat, NULL, &q, NULL, err, sizeof err) == VT_E_NONFINITE,
          "choose, infinite longitude");
    /* a forced zone too far away: GeographicLib throws, the shim reports */
    lon[2] = -123.1;
    p.zone = 14;
    r = vt_geo_forward(&p, 3, lon, lat, x, y, &bad, err, sizeof err);
    CHECK(r == VT_E_RANGE && bad == 0 && strstr(err, "point 1") && strstr(err, "zone 14") &&
              err[0] >= 'a' && err[0] <= 'z',
          "zone 14 for 123W: %s", err);
    p.zone = 10;
    /* UPS for a point of the other hemisphere, and one too far from the pole */
    {
        struct vt_geo_proj u = { VT_GEO_UPS, 0, 1, 0, 0.994, 0, 0 };
        double a = 10, b = -85, c = 30;
        CHECK(vt_geo_forward(&u, 1, &a, &b, x, y, NULL, err, sizeof err) == VT_E_RANGE,
              "ups n for 85S: %s", err);
        CHECK(vt_geo_forward(&u, 1, &a, &c, x, y, NULL, err, sizeof err) == VT_E_RANGE &&
                  strstr(err, "point 1"),
              "ups n for 30N: %s", err);
    }
    /* a transverse Mercator beyond its 35-degree accuracy region */
    {
        struct vt_geo_proj t = { VT_GEO_TM, 0, 0, 0, 1, 0, 0 };
        double a[2] = { 10, 50 }, b[2] = { 0, 0 };
        r = vt_geo_forward(&t, 2, a, b, x, y, &bad, err, sizeof err);
        CHECK(r == VT_E_RANGE && bad == 1 && strstr(err, "central meridian"), "tm 50 deg: %s", err);
        r = vt_geo_choose(2, (double[]){ -11, 61 }, b, NULL, &q, NULL, err, sizeof err);
        CHECK(r == VT_OK && q.kind == VT_GEO_TM && q.lon0 == 25.0, "choose: wide set %d", r);
        r = vt_geo_forward(&q, 2, (double[]){ -11, 61 }, b, x, y, &bad, err, sizeof err);
        CHECK(r == VT_E_RANGE && bad == 0, "wide set fails in forward: %s", err);
    }
    /* inverse: non-finite and out-of-range plane coordinates */
    {
        double a = NAN, b = 5e6, lo, la;
        CHECK(vt_geo_inverse(&p, NAN, 1, &a, &b, &lo, &la, &bad, err, sizeof err) == VT_E_NONFINITE,
              "inverse nan");
        a = 5e7;
        r = vt_geo_inverse(&p, NAN, 1, &a, &b, &lo, &la, &bad, err, sizeof err);
        CHECK(r == VT_E_RANGE && strstr(err, "point 1"), "inverse easting 50000 km: %s", err);
    }
    /* bad projections */
    q = p, q.zone = 0;
    CHECK(vt_geo_forward(&q, 3, lon, lat, x, y, NULL, err, sizeof err) == VT_E_INVALID, "zone 0");
    q = p, q.kind = 17;
    CHECK(vt_geo_forward(&q, 3, lon, lat, x, y, NULL, err, sizeof err) == VT_E_INVALID, "kind 17");
    CHECK(vt_geo_choose(0, lon, lat, NULL, &q, NULL, err, sizeof err) == VT_E_INVALID, "n = 0");
    CHECK(vt_geo_distance(0, 91, 0, 0, x, err, sizeof err) == VT_E_RANGE, "distance lat 91");
    CHECK(vt_geo_ground_spacing(0, 90, 1, 1, x, y, err, sizeof err) == VT_E_RANGE, "pole");
    CHECK(vt_geo_ground_spacing(0, 10, 0, 1, x, y, err, sizeof err) == VT_E_INVALID, "dlon 0");
    CHECK(vt_geo_ground_spacing(0, NAN, 1, 1, x, y, err, sizeof err) == VT_E_NONFINITE, "nan lat");
}

/* ground spacing against the closed forms: parallel radius N cos(phi), meridian arc
 * ~ rho(phi) dphi (exact to O(dphi^3)); geodesic distance along the meridian too */
static void test_spacing(void)
{
    double e2 = WGS84_F * (2 - WGS84_F), lat, dx, dy, s;
    char err[256];
    for (lat = -85; lat <= 85; lat += 17) {
        double sn = sin(lat * DEG), w = sqrt(1 - e2 * sn * sn);
        double par = WGS84_A * cos(lat * DEG) / w, rho = WGS84_A * (1 - e2) / (w * w * w);
        double dlon = 1.0 / 30, dlat = 0.021864573160807293;
        CHECK(vt_geo_ground_spacing(236.0, lat, dlon, dlat, &dx, &dy, err, sizeof err) == VT_OK,
              "%s", err);
        CHECK(fabs(dx / (par * dlon * DEG) - 1) < 1e-12, "lat %g: dx %.9f vs %.9f", lat, dx,
              par * dlon * DEG);
        CHECK(fabs(dy / (rho * dlat * DEG) - 1) < 1e-8, "lat %g: dy %.9f vs %.9f", lat, dy,
              rho * dlat * DEG);
        CHECK(vt_geo_distance(-124, lat - dlat / 2, -124, lat + dlat / 2, &s, err, sizeof err) ==
                      VT_OK &&
                  fabs(s - dy) < 1e-6,
              "geodesic on the meridian %g vs %g", s, dy);
    }
    /* topobathy's centre: about 2439 m x 2431 m, nearly square (a Mercator grid) */
    CHECK(vt_geo_ground_spacing(235.98336, 49.00043, 1.0 / 30, 0.021864573160807293, &dx, &dy, err,
                                sizeof err) == VT_OK &&
              fabs(dx - 2436) < 10 && fabs(dy - 2431) < 10,
          "topobathy: %g x %g", dx, dy);
    /* one degree of longitude on the equator: a * pi / 180 */
    CHECK(vt_geo_ground_spacing(0, 0, 1, 1, &dx, &dy, err, sizeof err) == VT_OK &&
              fabs(dx - WGS84_A * DEG) < 1e-6,
          "equator %f", dx);
}

#endif /* VT_HAVE_GEO */

int main(void)
{
    test_decimals_and_step();
    test_grid_ratio();
    test_record();
#ifdef VT_HAVE_GEO
    CHECK(vt_geo_available() == 1, "geo available");
    test_geoconvert();
    test_round_trip_zone();
    test_zone_boundary();
    test_errors();
    test_spacing();
#else
    {
        char err[256];
        struct vt_geo_proj p;
        double a = 0, b = 0;
        CHECK(vt_geo_available() == 0, "geo not available");
        CHECK(vt_geo_choose(1, &a, &b, NULL, &p, NULL, err, sizeof err) == VT_E_UNSUPPORTED &&
                  strstr(err, "GeographicLib") && strstr(err, "libgeographiclib-dev"),
              "stub message: %s", err);
        printf("test_geo: GeographicLib not in this build: projection checks skipped\n");
    }
#endif
    return t_report("test_geo");
}
