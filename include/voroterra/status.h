/*
 * voroterra/status.h - status codes, version, allocator and export macros.
 *
 * Every fallible function of the library returns an int status: VT_OK (0) on
 * success, a negative VT_E_* code on failure.  Positive values are reserved for
 * non-error progress (VT_NEED_INPUT, VT_LEVEL_DONE, ... in later modules).
 * The numeric values are part of the ABI: they are pinned and never renumbered.
 */
#ifndef VOROTERRA_STATUS_H
#define VOROTERRA_STATUS_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/*
 * VT_API marks the public functions.  The library is compiled with hidden visibility
 * and VT_BUILDING_LIBRARY; a shared build also defines VT_SHARED (for its users too:
 * the CMake target and voroterra.pc carry it), and then only VT_API functions are
 * exported (cmake/voroterra.map makes sure nothing else is).  For users, and in a
 * static library, VT_API is empty: ELF needs no import marking.
 */
#if defined(VT_SHARED) && defined(VT_BUILDING_LIBRARY) && (defined(__GNUC__) || defined(__clang__))
#define VT_API __attribute__((visibility("default")))
#else
#define VT_API
#endif

#define VT_VERSION_MAJOR 0
#define VT_VERSION_MINOR 1
#define VT_VERSION_PATCH 0
#define VT_VERSION_NUMBER (VT_VERSION_MAJOR * 10000 + VT_VERSION_MINOR * 100 + VT_VERSION_PATCH)

enum vt_status {
    VT_OK = 0,
    VT_E_NOMEM = -1,          /* an allocation failed */
    VT_E_INVALID = -2,        /* an argument is invalid (NULL, out of its documented bounds) */
    VT_E_RANGE = -3,          /* a coordinate lies outside the accepted lattice range */
    VT_E_NONFINITE = -4,      /* a coordinate or value is NaN or infinite */
    VT_E_DUPLICATE = -5,      /* the point is already a site */
    VT_E_DEGENERATE = -6,     /* fewer than 3 non-collinear sites: no 2-D triangulation yet */
    VT_E_OUTSIDE = -7,        /* the query point lies outside the convex hull of the sites */
    VT_E_CORRUPT = -8,        /* malformed or damaged input stream */
    VT_E_UNSUPPORTED = -9,    /* a feature this build or format version does not support */
    VT_E_DST_TOO_SMALL = -10, /* the caller's output buffer is too small */
    VT_E_IO = -11,            /* a file could not be read or written */
    VT_E_CHECK = -12,         /* a self-check found a broken invariant */
    VT_E_NOT_FOUND = -13,     /* the requested item (site, level, ...) does not exist */
    VT_E_TRUNCATED = -14      /* the input stream ends inside a chunk or before its end */
};

/* Static, lowercase description of a status code; never NULL, never to be freed.
 * Unknown codes give "unknown status".  Thread-safe. */
VT_API const char *vt_strerror(int status);

/* Library version as VT_VERSION_NUMBER and as "MAJOR.MINOR.PATCH".  Thread-safe. */
VT_API unsigned vt_version_number(void);
VT_API const char *vt_version_string(void);

/*
 * Optional custom allocator, given to every create function.  alloc(opaque, size)
 * returns NULL on failure; free(opaque, ptr) accepts NULL.  realloc may be NULL, in
 * which case growing arrays are moved with alloc + copy + free (which briefly holds
 * both blocks); with realloc(opaque, ptr, size) (NULL on failure, old block intact)
 * large arrays can grow in place.  Passing a NULL allocator pointer selects the C
 * library's malloc/realloc/free.  The struct is copied at create time.  A hierarchy
 * (voroterra/hierarchy.h) with more than one thread also calls it from its helper
 * threads, concurrently with the caller's: it must then be thread-safe (the C
 * library's is).
 */
struct vt_allocator {
    void *(*alloc)(void *opaque, size_t size);
    void (*free)(void *opaque, void *ptr);
    void *opaque;
    void *(*realloc)(void *opaque, void *ptr, size_t size);
};

#ifdef __cplusplus
}
#endif
#endif /* VOROTERRA_STATUS_H */
