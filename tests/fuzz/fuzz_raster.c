/*
 * fuzz_raster.c - libFuzzer target for the raster readers of src/io (voroterra/io.h):
 * OpenEXR (vt_io_read_exr, vt_io_exr_channels) and ESRI ASCII (vt_io_read_asc).
 *
 * Input: one control byte, then the file.
 *   byte 0  bit 0: read as ESRI ASCII (1) or OpenEXR (0); bits 1-2: the EXR channel
 *           asked for (default, "Z", "Y", "A").
 * The file goes through a temporary file, as the CLI reads it (the readers take a
 * path).  Properties asserted (abort = what the fuzzer reports): memory safety
 * (ASan/UBSan); on success a grid within the documented limits whose no-data count is
 * its number of NaN samples and whose other samples are finite; on failure a status
 * the header lists, a one-line message naming the file, and the grid left zeroed.
 * Without OpenEXR in the build the EXR side checks its VT_E_UNSUPPORTED message.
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
        fprintf(stderr, "fuzz_raster: %s (%s)\n", what, msg);
        abort();
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *const channels[4] = { NULL, "Z", "Y", "A" };
    char path[64], err[1024], names[256];
    struct vt_grid g;
    size_t i, n, nan = 0, count;
    FILE *f;
    int fd, asc, st;
    if (size < 1)
        return 0;
    asc = data[0] & 1;
    snprintf(path, sizeof path, "/tmp/fuzz_raster_%ld_XXXXXX", (long)getpid());
    fd = mkstemp(path);
    if (fd < 0)
        return 0;
    f = fdopen(fd, "wb");
    if (!f || fwrite(data + 1, 1, size - 1, f) != size - 1) {
        if (f)
            fclose(f);
        remove(path);
        return 0;
    }
    fclose(f);
    err[0] = 0;
    st = asc ? vt_io_read_asc(path, &g, err, sizeof err)
             : vt_io_read_exr(path, channels[(data[0] >> 1) & 3], &g, err, sizeof err);
    if (st == VT_OK) {
        check(g.z && g.w >= 1 && g.h >= 1 && g.w <= VT_COORD_MAX && g.h <= VT_COORD_MAX,
              "grid size", err);
        n = (size_t)g.w * g.h;
        check(n <= ((size_t)1 << 31), "sample count", err);
        for (i = 0; i < n; i++) {
            if (isnan(g.z[i]))
                nan++;
            else
                check(isfinite(g.z[i]), "an infinite sample", err);
        }
        check(nan == g.nodata, "no-data count", err);
        check(g.dx > 0 && g.dy > 0 && isfinite(g.x0) && isfinite(g.y0), "geometry", err);
        check(memchr(g.name, 0, sizeof g.name) != NULL, "name", err);
        vt_io_grid_free(&g);
    } else {
        check(st == VT_E_CORRUPT || st == VT_E_INVALID || st == VT_E_NOMEM ||
                  st == VT_E_NOT_FOUND || st == VT_E_UNSUPPORTED,
              "status", err);
        check(!strncmp(err, path, strlen(path)) && !strchr(err, '\n'), "message", err);
        check(g.z == NULL && g.w == 0 && g.h == 0, "grid not zeroed", err);
    }
    if (!asc) {
        st = vt_io_exr_channels(path, names, sizeof names, &count, err, sizeof err);
        check(st != VT_OK || (count >= 1 && strlen(names) < sizeof names), "channels", err);
    }
    remove(path);
    return 0;
}
