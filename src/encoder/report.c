/* report.c - the Crater Lake table of the paper (Table 1) as Markdown, CSV or JSON. */
#include "voroterra/hierarchy.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

struct out {
    char *dst;
    size_t cap, len;
};

static void put(struct out *o, const char *fmt, ...)
{
    va_list ap;
    int n;
    char *p = o->len < o->cap ? o->dst + o->len : NULL;
    size_t room = o->len < o->cap ? o->cap - o->len : 0;
    va_start(ap, fmt);
    n = vsnprintf(p, room, fmt, ap);
    va_end(ap);
    if (n > 0)
        o->len += (size_t)n;
}

int vt_hierarchy_report(const vt_hierarchy *h, enum vt_report_format fmt, char *dst, size_t cap,
                        size_t *len)
{
    struct out o;
    struct vt_hierarchy_info info;
    size_t k, nl = vt_hierarchy_level_count(h);
    if (!h || !len || (cap && !dst) ||
        (fmt != VT_REPORT_MD && fmt != VT_REPORT_CSV && fmt != VT_REPORT_JSON))
        return VT_E_INVALID;
    o.dst = dst, o.cap = cap, o.len = 0;
    if (cap)
        dst[0] = 0;
    vt_hierarchy_info(h, &info);
    switch (fmt) {
    case VT_REPORT_MD:
        put(&o, "| Voronoi tiles | Error (p=∞) [%%] | Error (p=2) [%%] |\n");
        put(&o, "|---:|---:|---:|\n");
        break;
    case VT_REPORT_CSV: put(&o, "Voronoi tiles,Error (p=inf) [%%],Error (p=2) [%%]\n"); break;
    case VT_REPORT_JSON:
        put(&o,
            "{\"samples\":%zu,\"nodata\":%zu,\"hull_sites\":%zu,\"zmin\":%.17g,\"zmax\":%.17g,"
            "\"amplitude\":%.17g,\"levels\":[",
            info.samples, info.nodata, info.hull_sites, info.zmin, info.zmax, info.amplitude);
        break;
    }
    for (k = 0; k < nl; k++) {
        struct vt_level l;
        vt_hierarchy_level(h, k, &l);
        switch (fmt) {
        case VT_REPORT_MD: put(&o, "| %zu | %.3f | %.3f |\n", l.tiles, l.linf_pct, l.l2_pct); break;
        case VT_REPORT_CSV: put(&o, "%zu,%.6f,%.6f\n", l.tiles, l.linf_pct, l.l2_pct); break;
        case VT_REPORT_JSON:
            put(&o,
                "%s{\"tiles\":%zu,\"linf_pct\":%.17g,\"l2_pct\":%.17g,\"linf\":%.17g,"
                "\"rms\":%.17g}",
                k ? "," : "", l.tiles, l.linf_pct, l.l2_pct, l.linf, l.rms);
            break;
        }
    }
    if (fmt == VT_REPORT_JSON)
        put(&o, "]}\n");
    *len = o.len;
    if (o.len >= cap) {
        if (cap)
            dst[0] = 0;
        return VT_E_DST_TOO_SMALL;
    }
    return VT_OK;
}
