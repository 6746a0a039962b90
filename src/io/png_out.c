/*
 * png_out.c - 8-bit RGB / RGBA PNG encoding with libpng's simplified API, into memory
 * and atomically to a file.  Without libpng in the build the functions fail with
 * VT_E_UNSUPPORTED and say so.
 *
 * The bytes depend only on the pixels (and the libpng/zlib build): the simplified
 * writer emits IHDR, the sRGB/gAMA colour chunks, IDAT and IEND - no tIME, no text -
 * so the same image always gives the same file.
 */
#define _POSIX_C_SOURCE 200809L
#include "voroterra/io.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef VT_HAVE_PNG
#include <png.h>
#endif

static int png_fail(char *err, size_t cap, int code, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

static int png_fail(char *err, size_t cap, int code, const char *fmt, ...)
{
    va_list ap;
    if (err && cap) {
        va_start(ap, fmt);
        vsnprintf(err, cap, fmt, ap);
        va_end(ap);
    }
    return code;
}

int vt_io_encode_png(uint32_t w, uint32_t h, unsigned channels, const uint8_t *pixels,
                     size_t stride, uint8_t **out, size_t *len, char *err, size_t errcap)
{
#ifdef VT_HAVE_PNG
    png_image im;
    png_alloc_size_t size = 0;
    uint8_t *buf;
#endif
    if (out)
        *out = NULL;
    if (len)
        *len = 0;
    if (!out || !len || !pixels || w == 0 || h == 0 || w > VT_PNG_SIDE_MAX || h > VT_PNG_SIDE_MAX ||
        (channels != 3 && channels != 4) || stride < (size_t)w * channels || stride > INT32_MAX)
        return png_fail(err, errcap, VT_E_INVALID, "png: invalid image (%ux%u, %u channels)", w, h,
                        channels);
#ifdef VT_HAVE_PNG
    /* The simplified API, in one pass into a buffer of its worst-case size (the
     * uncompressed image plus framing), trimmed afterwards.  It keeps libpng's setjmp
     * error handling inside libpng and reports through im.message. */
    if ((uint64_t)w * h * channels > (uint64_t)(SIZE_MAX / 2 - 65536))
        return png_fail(err, errcap, VT_E_NOMEM, "png: out of memory (%ux%u)", w, h);
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    im.width = w, im.height = h;
    im.format = channels == 4 ? PNG_FORMAT_RGBA : PNG_FORMAT_RGB;
    size = PNG_IMAGE_PNG_SIZE_MAX(im);
    buf = malloc(size);
    if (!buf)
        return png_fail(err, errcap, VT_E_NOMEM, "png: out of memory");
    if (!png_image_write_to_memory(&im, buf, &size, 0, pixels, (png_int_32)stride, NULL)) {
        int code = png_fail(err, errcap, VT_E_NOMEM, "png: cannot encode: %s", im.message);
        png_image_free(&im);
        free(buf);
        return code;
    }
    {
        uint8_t *trim = realloc(buf, size ? size : 1);
        if (trim)
            buf = trim;
    }
    png_image_free(&im);
    *out = buf, *len = (size_t)size;
    return VT_OK;
#else
    return png_fail(err, errcap, VT_E_UNSUPPORTED,
                    "png: this build has no PNG support (libpng-dev)");
#endif
}

int vt_io_write_png(const char *path, uint32_t w, uint32_t h, unsigned channels,
                    const uint8_t *pixels, size_t stride, char *err, size_t errcap)
{
    uint8_t *buf = NULL;
    size_t len = 0;
    int r = vt_io_encode_png(w, h, channels, pixels, stride, &buf, &len, err, errcap);
    if (r != VT_OK) {
        /* name the file: "out.png: this build has no PNG support (libpng-dev)" */
        char tmp[512];
        if (err && errcap) {
            const char *m = strncmp(err, "png: ", 5) ? err : err + 5;
            snprintf(tmp, sizeof tmp, "%s", m);
            snprintf(err, errcap, "%s: %s", path, tmp);
        }
        return r;
    }
    r = vt_io_write_atomic(path, buf, len, err, errcap);
    free(buf);
    return r;
}
