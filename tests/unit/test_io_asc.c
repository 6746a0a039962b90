/*
 * test_io_asc.c - ESRI ASCII grids (src/io/asc.c): write -> read round trips (values
 * bit for bit, geometry, no-data), the corner and centre georeferences against values
 * worked out by hand, header variants (any order and case, dx/dy, wrapped rows), and
 * malformed files, each with the line-numbered error it must give.
 */
#define _POSIX_C_SOURCE 200809L
#include "test_util.h"
#include "voroterra/io.h"

#include <unistd.h>

static char dir[64];

static const char *tpath(const char *name)
{
    static char buf[4][256];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

static void put_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    fputs(text, f);
    fclose(f);
}

static int read_text(const char *text, struct vt_grid *g, char *err, size_t cap)
{
    const char *p = tpath("in.asc");
    put_file(p, text);
    return vt_io_read_asc(p, g, err, cap);
}

static void test_round_trip(void)
{
    uint64_t seed = 42;
    struct vt_grid g, b;
    char err[512], *text;
    size_t len, i, n, bad = 0;
    int r, pass;
    for (pass = 0; pass < 4; pass++) {
        memset(&g, 0, sizeof g);
        g.w = pass == 3 ? 1 : 23 + (uint32_t)pass, g.h = pass == 3 ? 1 : 17;
        g.dx = pass == 1 ? 0.1 : 30, g.dy = pass == 1 ? 0.3 : 30;
        g.x0 = pass == 2 ? -123.456789012345 : 500015, g.y0 = pass == 2 ? 44.1 : 4199985;
        n = (size_t)g.w * g.h;
        g.z = malloc(n * sizeof *g.z);
        for (i = 0; i < n; i++) {
            double u = t_unif(&seed);
            g.z[i] = u < 0.1 ? NAN : (float)(1e4 * (u - 0.5) * pow(10, (int)(u * 7) - 3));
        }
        if (pass == 0) {
            g.z[0] = -9999.0f; /* a value equal to the usual marker: another is chosen */
            g.z[1] = 1e-30f, g.z[2] = 3.4028235e38f, g.z[3] = -0.0f;
        }
        r = vt_io_format_asc(&g, &text, &len, err, sizeof err);
        CHECK(r == VT_OK && len == strlen(text), "pass %d: format: %s", pass, err);
        if (pass == 0)
            CHECK(strstr(text, "NODATA_value  -99999\n") != NULL, "marker avoids -9999:\n%.200s",
                  text);
        if (pass == 1)
            CHECK(strstr(text, "\ndx ") && strstr(text, "\ndy "), "dx/dy when they differ");
        free(text);
        r = vt_io_write_asc(tpath("rt.asc"), &g, err, sizeof err);
        CHECK(r == VT_OK, "pass %d: write: %s", pass, err);
        r = vt_io_read_asc(tpath("rt.asc"), &b, err, sizeof err);
        CHECK(r == VT_OK, "pass %d: read: %s", pass, err);
        if (r == VT_OK) {
            size_t nan = 0;
            CHECK(b.w == g.w && b.h == g.h, "pass %d: size", pass);
            CHECK(b.dx == g.dx && b.dy == g.dy, "pass %d: spacing %.17g %.17g", pass, b.dx, b.dy);
            CHECK(fabs(b.x0 - g.x0) <= 1e-9 * fmax(1, fabs(g.x0)) &&
                      fabs(b.y0 - g.y0) <= 1e-9 * fmax(1, fabs(g.y0)),
                  "pass %d: origin %.17g %.17g vs %.17g %.17g", pass, b.x0, b.y0, g.x0, g.y0);
            for (i = 0; i < n; i++) {
                nan += isnan(g.z[i]);
                if (!(b.z[i] == g.z[i] || (isnan(b.z[i]) && isnan(g.z[i]))) ||
                    signbit(b.z[i]) != signbit(g.z[i]))
                    bad++;
            }
            CHECK(bad == 0, "pass %d: %zu values differ", pass, bad);
            CHECK(b.nodata == nan, "pass %d: no-data %zu, want %zu", pass, b.nodata, nan);
            CHECK(!strcmp(b.name, "rt"), "name '%s'", b.name);
        }
        vt_io_grid_free(&b);
        vt_io_grid_free(&g);
    }
    /* the origin survives exactly when the numbers are round */
    memset(&g, 0, sizeof g);
    g.w = 3, g.h = 2, g.dx = g.dy = 10, g.x0 = 105, g.y0 = 215;
    g.z = calloc(6, sizeof *g.z);
    vt_io_write_asc(tpath("o.asc"), &g, err, sizeof err);
    r = vt_io_read_asc(tpath("o.asc"), &b, err, sizeof err);
    CHECK(r == VT_OK && b.x0 == 105 && b.y0 == 215, "exact origin %.17g %.17g", b.x0, b.y0);
    vt_io_grid_free(&b);
    r = vt_io_format_asc(&g, &text, &len, err, sizeof err);
    CHECK(r == VT_OK && strstr(text, "xllcorner     100\n") && strstr(text, "yllcorner     200\n"),
          "corner form:\n%s", text);
    free(text);
    vt_io_grid_free(&g);
}

static void test_corner_centre(void)
{
    struct vt_grid g;
    char err[512];
    int r;
    /* 3 columns, 2 rows of 10 m cells whose lower-left corner is (100, 200): the cell
     * centres are x = 105, 115, 125 and y = 215 (north row), 205 */
    r = read_text("ncols 3\nnrows 2\nxllcorner 100\nyllcorner 200\ncellsize 10\n"
                  "NODATA_value -9999\n1 2 3\n4 -9999 6\n",
                  &g, err, sizeof err);
    CHECK(r == VT_OK, "corner: %s", err);
    if (r == VT_OK) {
        CHECK(g.w == 3 && g.h == 2 && g.x0 == 105 && g.y0 == 215 && g.dx == 10 && g.dy == 10,
              "corner geometry %g %g", g.x0, g.y0);
        CHECK(g.z[0] == 1 && g.z[2] == 3 && g.z[3] == 4 && isnan(g.z[4]) && g.z[5] == 6,
              "corner values");
        CHECK(g.nodata == 1, "corner no-data %zu", g.nodata);
    }
    vt_io_grid_free(&g);
    /* the same grid by its lower-left centre (105, 205), keys in another order and case */
    r = read_text("NCOLS 3\ncellsize 10\nNRows 2\nXLLCENTER 105\nyllcenter 205\n1 2 3 4 5 6\n", &g,
                  err, sizeof err);
    CHECK(r == VT_OK, "centre: %s", err);
    if (r == VT_OK)
        CHECK(g.x0 == 105 && g.y0 == 215 && g.nodata == 0 && g.z[4] == 5, "centre geometry %g %g",
              g.x0, g.y0);
    vt_io_grid_free(&g);
    /* dx/dy, CRLF, values wrapped over lines, a float marker printed with fewer digits */
    r = read_text("ncols 4\r\nnrows 2\r\nxllcorner 0\r\nyllcorner 0\r\ndx 2\r\ndy 0.5\r\n"
                  "nodata_value -3.4028234663852886e+38\r\n1 2\r\n3 4 5\r\n6 7 -3.4028235e+38\r\n",
                  &g, err, sizeof err);
    CHECK(r == VT_OK, "dx/dy: %s", err);
    if (r == VT_OK)
        CHECK(g.dx == 2 && g.dy == 0.5 && g.x0 == 1 && g.y0 == 0.75 && g.nodata == 1 &&
                  isnan(g.z[7]) && g.z[6] == 7,
              "dx/dy geometry %g %g, nodata %zu", g.x0, g.y0, g.nodata);
    vt_io_grid_free(&g);
    /* no NODATA_value: every number is data; nan text is no-data */
    r = read_text("ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n-9999 nan\n", &g, err,
                  sizeof err);
    CHECK(r == VT_OK && g.z[0] == -9999 && isnan(g.z[1]) && g.nodata == 1, "no marker: %s", err);
    vt_io_grid_free(&g);
}

static void test_malformed(void)
{
    static const struct {
        const char *text, *want;
    } cases[] = {
        { "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n4 5\n",
          "in.asc:7: too few values: the file ends after 5 of 3x2 = 6" },
        { "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n4 5 6 7\n",
          "in.asc:7: more than ncols x nrows = 6 values ('7' follows)" },
        { "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n4 x5 6\n",
          "in.asc:7: expected a number (value 5 of 6), got 'x5'" },
        { "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n4 5,6 7\n",
          "in.asc:7: expected a number (value 5 of 6), got '5,6'" },
        /* (a fuzz find: 1e40 became an infinite float sample) */
        { "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n4 -1e40 6\n",
          "in.asc:7: value 5 of 6, '-1e40', is beyond the float range (3.4e38)" },
        { "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\n1 2 3 4 5 6\n",
          "in.asc:5: the header has no cellsize (or dx and dy)" },
        { "ncols 3\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n",
          "in.asc:5: the header has no nrows" },
        { "ncols 3\nnrows 2\nyllcorner 0\ncellsize 1\n1 2 3 4 5 6\n",
          "in.asc:5: the header has no xllcorner (or xllcenter)" },
        { "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\nncols 4\n1 2 3 4 5 6\n",
          "in.asc:6: ncols given twice (also line 1)" },
        { "ncols 3.5\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3 4 5 6\n",
          "in.asc:1: ncols must be a positive integer, got 3.5" },
        { "ncols 3\nnrows 0\nxllcorner 0\nyllcorner 0\ncellsize 1\n",
          "in.asc:2: nrows must be a positive integer, got 0" },
        { "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize -1\n1 2 3 4 5 6\n",
          "in.asc:5: the cell size must be positive" },
        { "ncols 3\nnrows 2\nxllcorner abc\nyllcorner 0\ncellsize 1\n1 2 3 4 5 6\n",
          "in.asc:3: xllcorner needs a number, got 'abc'" },
        { "ncols 3\nnrows 2\nxllcorner 0 0\nyllcorner 0\ncellsize 1\n1 2 3 4 5 6\n",
          "in.asc:3: unexpected '0' after the value of xllcorner" },
        { "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\nbands 1\n1 2 3 4 5 6\n",
          "in.asc:6: unknown header key 'bands'" },
        { "ncols 3\nnrows 2\nxllcorner 0\nxllcenter 0\nyllcorner 0\ncellsize 1\n1 2 3 4 5 6\n",
          "in.asc: the header mixes" },
        { "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\ndx 1\ndy 1\n1 2 3 4 5 6\n",
          "in.asc: the header mixes" },
        { "ncols 40000\nnrows 40000\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n",
          "in.asc:6: too few values: ncols x nrows = 1600000000, but only 6 bytes" },
        { "ncols 2000000000\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n",
          "in.asc: grid 2000000000x2 is too large" },
        { "", "in.asc:1: the header has no ncols" },
        { "\x89PNG\r\n\x1a\n\0\0", "in.asc: not an ESRI ASCII grid (binary data)" },
    };
    size_t k;
    for (k = 0; k < sizeof cases / sizeof *cases; k++) {
        struct vt_grid g;
        char err[512];
        const char *p = tpath("in.asc");
        FILE *f = fopen(p, "wb");
        size_t len = strlen(cases[k].text);
        int r;
        if (cases[k].text[0] == '\x89')
            len = 10;
        fwrite(cases[k].text, 1, len, f);
        fclose(f);
        err[0] = 0;
        r = vt_io_read_asc(p, &g, err, sizeof err);
        CHECK(r == VT_E_CORRUPT || r == VT_E_INVALID, "case %zu: status %d", k, r);
        CHECK(strstr(err, cases[k].want) != NULL && !strncmp(err, p, strlen(p)) &&
                  !strchr(err, '\n'),
              "case %zu: message '%s', want '%s'", k, err, cases[k].want);
        CHECK(g.z == NULL && g.w == 0, "case %zu: grid left zeroed", k);
    }
    {
        struct vt_grid g;
        char err[512];
        int r = vt_io_read_asc(tpath("missing.asc"), &g, err, sizeof err);
        CHECK(r == VT_E_IO && strstr(err, "missing.asc: cannot open"), "missing: %s", err);
    }
}

static void test_write_failures(void)
{
    struct vt_grid g;
    char err[512];
    float z[4] = { 1, 2, 3, 4 };
    int r;
    memset(&g, 0, sizeof g);
    g.z = z, g.w = 2, g.h = 2, g.dx = 0, g.dy = 1;
    r = vt_io_write_asc(tpath("bad.asc"), &g, err, sizeof err);
    CHECK(r == VT_E_INVALID && strstr(err, "bad.asc") && access(tpath("bad.asc"), F_OK) != 0,
          "zero spacing: %d %s", r, err);
    g.dx = 1;
    r = vt_io_write_asc(tpath("no/dir/x.asc"), &g, err, sizeof err);
    CHECK(r == VT_E_IO, "unwritable: %d %s", r, err);
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/vt_test_asc_XXXXXX");
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    test_round_trip();
    test_corner_centre();
    test_malformed();
    test_write_failures();
    {
        char cmd[128];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
        if (system(cmd) != 0)
            fprintf(stderr, "could not remove %s\n", dir);
    }
    return t_report("test_io_asc");
}
