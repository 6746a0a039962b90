/* status.c - status strings and version (see voroterra/status.h). */
#include "voroterra/status.h"

const char *vt_strerror(int status)
{
    switch (status) {
    case VT_OK: return "ok";
    case VT_E_NOMEM: return "out of memory";
    case VT_E_INVALID: return "invalid argument";
    case VT_E_RANGE: return "coordinate outside the accepted lattice range";
    case VT_E_NONFINITE: return "coordinate or value is not finite";
    case VT_E_DUPLICATE: return "duplicate point";
    case VT_E_DEGENERATE: return "fewer than 3 non-collinear points";
    case VT_E_OUTSIDE: return "point outside the convex hull of the sites";
    case VT_E_CORRUPT: return "corrupt input";
    case VT_E_UNSUPPORTED: return "unsupported feature";
    case VT_E_DST_TOO_SMALL: return "destination buffer too small";
    case VT_E_IO: return "input/output error";
    case VT_E_CHECK: return "self-check failed";
    case VT_E_NOT_FOUND: return "not found";
    case VT_E_TRUNCATED: return "truncated stream";
    default: return "unknown status";
    }
}

#ifndef VT_VERSION_STRING_
#define VT_VERSION_STRING_ "0.1.0"
#endif

unsigned vt_version_number(void)
{
    return VT_VERSION_NUMBER;
}
const char *vt_version_string(void)
{
    return VT_VERSION_STRING_;
}
