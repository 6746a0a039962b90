/* io_internal.h - helpers shared by the files of src/io (not public). */
#ifndef VT_IO_INTERNAL_H
#define VT_IO_INTERNAL_H

#include <stddef.h>

/* Format a one-line message into err[cap] (when err and cap) and return code. */
int vt__io_fail(char *err, size_t cap, int code, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* Read a whole file ("-" = stdin) into a malloc'd, NUL-terminated buffer; *len its size
 * without the NUL.  On failure NULL, *status = VT_E_IO or VT_E_NOMEM and a message
 * naming the file in err[cap] (err may be NULL). */
char *vt__io_slurp(const char *path, size_t *len, char *err, size_t cap, int *status);

#ifdef VT_HAVE_EXR
struct vt_grid;
/* vt_io_read_exr on the bytes data[len] (borrowed); name is used in messages.  The
 * grid's name is the file's voroterra.name attribute or "".  (For the tests: every
 * truncation and bit flip of a file without touching the disk.) */
int vt__io_read_exr_mem(const char *name, const unsigned char *data, size_t len,
                        const char *channel, struct vt_grid *g, char *err, size_t errcap);
#endif

#endif
