/*
 * fuzz_text.c - libFuzzer target for the plain-data readers of src/io (voroterra/io.h):
 * scattered points as text (vt_io_read_xyz, vt_io_read_xyzv) with their lattice
 * quantisation (vt_io_quantise), and float32 grids with a JSON sidecar or a given size
 * (vt_io_read_f32).
 *
 * Input: one control byte, then the file(s).
 *   byte 0 % 4 = 0: `x y z` text; 1: `x y z value` text; 2: a .json sidecar, a NUL
 *   byte, then the .f32 bytes; 3: byte 1 = width, byte 2 = height (each taken as
 *   1 + b % 16), then the .f32 bytes, read with that size.
 * The files go through temporary files, as the CLI reads them (the readers take a
 * path).  Properties asserted (abort = what the fuzzer reports): memory safety
 * (ASan/UBSan); on failure a status the header lists, a one-line message naming a
 * file, and the output left zeroed; on success:
 *   - points: finite x and y (and z for `x y z value`); quantised, every lattice
 *     coordinate in [0, VT_COORD_MAX] and within half a step (plus rounding) of
 *     (coordinate - origin) / step, the kept points at distinct lattice positions,
 *     every merged point at the position of a kept one with a smaller index, and the
 *     merged count the number of points not kept;
 *   - grids: 4 w h bytes, the no-data count the number of NaN samples, no infinite
 *     sample, a positive finite spacing, a finite origin and last sample position.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "voroterra/delaunay.h"
#include "voroterra/io.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check(int cond, const char *what, const char *msg)
{
    if (!cond) {
        fprintf(stderr, "fuzz_text: %s (%s)\n", what, msg);
        abort();
    }
}

static int put(const char *path, const uint8_t *p, size_t n)
{
    FILE *f = fopen(path, "wb");
    int ok = f && fwrite(p, 1, n, f) == n;
    if (f && fclose(f) != 0)
        ok = 0;
    return ok;
}

struct pos {
    int32_t x, y;
    size_t i;
};

static int cmp_pos(const void *a, const void *b)
{
    const struct pos *p = a, *q = b;
    if (p->x != q->x)
        return p->x < q->x ? -1 : 1;
    if (p->y != q->y)
        return p->y < q->y ? -1 : 1;
    return p->i < q->i ? -1 : p->i > q->i;
}

static void points(const char *path, int with_value)
{
    struct vt_points p;
    struct vt_lattice lat;
    char err[1024];
    size_t i, merged = 0, kept = 0;
    int st;
    err[0] = 0;
    st = with_value ? vt_io_read_xyzv(path, &p, err, sizeof err)
                    : vt_io_read_xyz(path, &p, err, sizeof err);
    if (st != VT_OK) {
        check(st == VT_E_IO || st == VT_E_CORRUPT || st == VT_E_NONFINITE || st == VT_E_NOMEM,
              "status", err);
        check(!strncmp(err, path, strlen(path)) && !strchr(err, '\n'), "message", err);
        check(p.n == 0 && !p.x && !p.y && !p.z && !p.v, "points not zeroed", err);
        return;
    }
    check(p.n == 0 || (p.x && p.y && p.z && (!with_value || p.v)), "arrays", "");
    for (i = 0; i < p.n; i++)
        check(isfinite(p.x[i]) && isfinite(p.y[i]) && (!with_value || isfinite(p.z[i])),
              "a non-finite coordinate", "");
    if (p.n > 0) {
        int32_t *xy = malloc(2 * p.n * sizeof *xy);
        uint8_t *keep = malloc(p.n);
        struct pos *t = malloc(p.n * sizeof *t);
        if (xy && keep && t && (st = vt_io_quantise(&p, &lat, xy, keep, &merged)) == VT_OK) {
            check(lat.step > 0 && isfinite(lat.step) && isfinite(lat.x0) && isfinite(lat.y0),
                  "lattice", "");
            for (i = 0; i < p.n; i++) {
                double u = (p.x[i] - lat.x0) / lat.step, v = (p.y[i] - lat.y0) / lat.step;
                check(xy[2 * i] >= 0 && xy[2 * i] <= VT_COORD_MAX && xy[2 * i + 1] >= 0 &&
                          xy[2 * i + 1] <= VT_COORD_MAX,
                      "lattice coordinate out of range", "");
                check(fabs(u - xy[2 * i]) <= 0.5 + 1e-6 * (1 + fabs(u)) &&
                          fabs(v - xy[2 * i + 1]) <= 0.5 + 1e-6 * (1 + fabs(v)),
                      "lattice coordinate more than half a step off", "");
                t[i].x = xy[2 * i], t[i].y = xy[2 * i + 1], t[i].i = i;
                kept += keep[i] != 0;
            }
            check(merged == p.n - kept, "merged count", "");
            qsort(t, p.n, sizeof *t, cmp_pos);
            for (i = 0; i < p.n; i++) {
                int first = i == 0 || t[i].x != t[i - 1].x || t[i].y != t[i - 1].y;
                /* at each position, exactly the point of smallest index is kept */
                check(first == (keep[t[i].i] != 0), "kept points", "");
            }
        } else if (xy && keep && t) {
            check(st == VT_E_RANGE, "quantise status", "");
        }
        free(xy), free(keep), free(t);
    }
    vt_io_points_free(&p);
}

static void grid(const char *path, uint32_t w, uint32_t h, size_t bytes)
{
    struct vt_grid g;
    char err[1024];
    size_t i, n, nan = 0;
    int st;
    err[0] = 0;
    st = vt_io_read_f32(path, w, h, &g, err, sizeof err);
    if (st != VT_OK) {
        check(st == VT_E_IO || st == VT_E_CORRUPT || st == VT_E_INVALID || st == VT_E_NOMEM,
              "status", err);
        /* the message names the .f32 or its sidecar: both start with the stem */
        check(!strncmp(err, path, strlen(path) - 4) && !strchr(err, '\n'), "message", err);
        check(g.z == NULL && g.w == 0 && g.h == 0, "grid not zeroed", err);
        return;
    }
    n = (size_t)g.w * g.h;
    check(g.z && g.w >= 1 && g.h >= 1 && 4 * n == bytes, "grid size", "");
    check(w == 0 || (g.w == w && g.h == h), "the given size", "");
    for (i = 0; i < n; i++) {
        if (isnan(g.z[i]))
            nan++;
        else
            check(isfinite(g.z[i]), "an infinite sample", "");
    }
    check(nan == g.nodata, "no-data count", "");
    check(g.dx > 0 && g.dy > 0 && isfinite(g.dx) && isfinite(g.dy) && isfinite(g.x0) &&
              isfinite(g.y0) && isfinite(g.x0 + (double)(g.w - 1) * g.dx) &&
              isfinite(g.y0 - (double)(g.h - 1) * g.dy),
          "geometry", "");
    check(memchr(g.name, 0, sizeof g.name) != NULL, "name", "");
    vt_io_grid_free(&g);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char dir[64], path[96], side[96];
    int mode;
    if (size < 1)
        return 0;
    mode = data[0] % 4;
    snprintf(dir, sizeof dir, "/tmp/fuzz_text_%ld_XXXXXX", (long)getpid());
    if (!mkdtemp(dir))
        return 0;
    snprintf(path, sizeof path, "%s/in.%s", dir, mode < 2 ? "xyz" : "f32");
    snprintf(side, sizeof side, "%s/in.json", dir);
    if (mode < 2) {
        if (put(path, data + 1, size - 1))
            points(path, mode == 1);
    } else if (mode == 2) {
        const uint8_t *nul = memchr(data + 1, 0, size - 1);
        size_t jl = nul ? (size_t)(nul - (data + 1)) : size - 1;
        const uint8_t *body = nul ? nul + 1 : data + size;
        size_t bl = (size_t)(data + size - body);
        if (put(side, data + 1, jl) && put(path, body, bl))
            grid(path, 0, 0, bl);
    } else if (size >= 3) {
        uint32_t w = 1 + data[1] % 16u, h = 1 + data[2] % 16u;
        if (put(path, data + 3, size - 3))
            grid(path, w, h, size - 3);
    }
    remove(path);
    remove(side);
    rmdir(dir);
    return 0;
}
