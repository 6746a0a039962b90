/*
 * exr_none.c - the OpenEXR entry points of a build without OpenEXR (libopenexr-dev was
 * not found, or VT_WITH_EXR=OFF): each says so, so that an .exr input or output is a
 * clear error and never a silent fallback to another format.
 */
#include "voroterra/io.h"
#include "io/io_internal.h"

#include <string.h>

static int no_exr(const char *path, char *err, size_t errcap)
{
    return vt__io_fail(err, errcap, VT_E_UNSUPPORTED,
                       "%s: this build has no OpenEXR support (libopenexr-dev)",
                       path && strcmp(path, "-") ? path : "stdin");
}

int vt_io_read_exr(const char *path, const char *channel, struct vt_grid *out, char *err,
                   size_t errcap)
{
    if (out)
        memset(out, 0, sizeof *out);
    return no_exr(path, err, errcap);
}

int vt_io_exr_channels(const char *path, char *names, size_t cap, size_t *count, char *err,
                       size_t errcap)
{
    if (names && cap)
        names[0] = 0;
    if (count)
        *count = 0;
    return no_exr(path, err, errcap);
}

int vt_io_encode_exr(const struct vt_exr_image *img, uint8_t **out, size_t *len, char *err,
                     size_t errcap)
{
    if (out)
        *out = NULL;
    if (len)
        *len = 0;
    return vt__io_fail(err, errcap, VT_E_UNSUPPORTED,
                       "this build has no OpenEXR support (libopenexr-dev)");
}

int vt_io_write_exr(const char *path, const struct vt_exr_image *img, char *err, size_t errcap)
{
    return no_exr(path, err, errcap);
}
