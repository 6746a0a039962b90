/*
 * io.c - f32 grids with their json sidecars, xyz text, lattice quantisation of
 * scattered points, atomic writes.
 */
#define _POSIX_C_SOURCE 200809L
#include "voroterra/io.h"
#include "voroterra/delaunay.h"
#include "common/alloc.h"
#include "io/io_internal.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define fail vt__io_fail
#define slurp vt__io_slurp

int vt__io_fail(char *err, size_t cap, int code, const char *fmt, ...)
{
    va_list ap;
    size_t i;
    if (err && cap) {
        va_start(ap, fmt);
        vsnprintf(err, cap, fmt, ap);
        va_end(ap);
        /* One line of text whatever a file put in it (channel names, header text, a
         * path): control characters become '?' (UTF-8 bytes stay). */
        for (i = 0; err[i]; i++)
            if ((unsigned char)err[i] < 0x20 || err[i] == 0x7f)
                err[i] = '?';
    }
    return code;
}

char *vt__io_slurp(const char *path, size_t *len, char *err, size_t cap, int *status)
{
    FILE *f = strcmp(path, "-") ? fopen(path, "rb") : stdin;
    char *buf = NULL;
    size_t n = 0, c = 0, first = (size_t)64 << 10;
    long size;
    if (!f) {
        *status = fail(err, cap, VT_E_IO, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    /* a file's own size when it has one: one block of the right size (a fixed large
     * first block, freed after a small sidecar, would raise glibc's mmap threshold for
     * the rest of the process - see default_free in common/alloc.c) */
    if (f != stdin && fseek(f, 0, SEEK_END) == 0 && (size = ftell(f)) >= 0 &&
        fseek(f, 0, SEEK_SET) == 0 && (unsigned long)size < (size_t)-1 / 2)
        first = (size_t)size + 65536 + 2;
    for (;;) {
        size_t got;
        if (n + 65536 + 1 > c) {
            char *nb;
            c = c ? 2 * c : first;
            nb = realloc(buf, c);
            if (!nb) {
                free(buf);
                if (f != stdin)
                    fclose(f);
                *status = fail(err, cap, VT_E_NOMEM, "%s: out of memory", path);
                return NULL;
            }
            buf = nb;
        }
        got = fread(buf + n, 1, c - n - 1, f);
        n += got;
        if (got == 0)
            break;
    }
    if (ferror(f)) {
        free(buf);
        if (f != stdin)
            fclose(f);
        *status = fail(err, cap, VT_E_IO, "%s: read error", path);
        return NULL;
    }
    if (f != stdin)
        fclose(f);
    buf[n] = 0;
    *len = n;
    *status = VT_OK;
    return buf;
}

/* ---- a minimal reader for the flat json sidecars -------------------------------- */

/* Find top-level "key": and return a pointer to its value, or NULL.  Nested arrays
 * and objects are skipped as values; strings honour escapes. */
static const char *json_value(const char *s, const char *key)
{
    size_t kl = strlen(key);
    int depth = 0;
    const char *p = s;
    while (*p) {
        if (*p == '"') {
            const char *q = ++p;
            while (*p && *p != '"') {
                if (*p == '\\' && p[1])
                    p++;
                p++;
            }
            if (!*p)
                return NULL;
            if (depth == 1 && (size_t)(p - q) == kl && !strncmp(q, key, kl)) {
                const char *v = p + 1;
                while (isspace((unsigned char)*v))
                    v++;
                if (*v == ':') {
                    v++;
                    while (isspace((unsigned char)*v))
                        v++;
                    return v;
                }
            }
            p++;
            continue;
        }
        if (*p == '{' || *p == '[')
            depth++;
        else if (*p == '}' || *p == ']')
            depth--;
        p++;
    }
    return NULL;
}

/* A number field: 1 = read into *out, 0 = absent or null (*out untouched), -1 =
 * present but not a finite number (*out untouched). */
static int json_number(const char *s, const char *key, double *out)
{
    const char *v = json_value(s, key);
    char *end;
    double d;
    if (!v || !strncmp(v, "null", 4))
        return 0;
    d = strtod(v, &end);
    if (end == v || !isfinite(d))
        return -1;
    *out = d;
    return 1;
}

static void json_string(const char *s, const char *key, char *out, size_t cap)
{
    const char *v = json_value(s, key);
    size_t k = 0;
    if (!v || *v != '"' || cap == 0)
        return;
    for (v++; *v && *v != '"' && k + 1 < cap; v++)
        out[k++] = *v;
    out[k] = 0;
}

int vt_io_read_f32(const char *path, uint32_t w, uint32_t h, struct vt_grid *g, char *err,
                   size_t errcap)
{
    size_t len, i, n;
    char *data;
    int st;

    memset(g, 0, sizeof *g);
    g->dx = g->dy = 1.0;
    if (w == 0 || h == 0) {
        size_t pl = strlen(path), jl;
        char *jpath = malloc(pl + 8), *json;
        double dw, dh;
        if (!jpath)
            return fail(err, errcap, VT_E_NOMEM, "%s: out of memory", path);
        memcpy(jpath, path, pl + 1);
        if (pl > 4 && !strcmp(jpath + pl - 4, ".f32"))
            jpath[pl - 4] = 0;
        strcat(jpath, ".json");
        json = slurp(jpath, &jl, NULL, 0, &st);
        if (!json) {
            int code = fail(err, errcap, VT_E_INVALID,
                            "%s: no size given (--size WxH) and no sidecar %s", path, jpath);
            free(jpath);
            return code;
        }
        if (json_number(json, "width", &dw) < 1 || json_number(json, "height", &dh) < 1 ||
            !(dw >= 1 && dw <= 1e9 && dw == floor(dw)) ||
            !(dh >= 1 && dh <= 1e9 && dh == floor(dh))) {
            free(json);
            st = fail(err, errcap, VT_E_CORRUPT, "%s: no valid \"width\" and \"height\"", jpath);
            free(jpath);
            return st;
        }
        w = (uint32_t)dw, h = (uint32_t)dh;
        /* the geometry, optional; present means valid: a spacing that is not positive,
         * or a sample position beyond the double range, is no grid */
        {
            static const char *const keys[4] = { "dx", "dy", "x0", "y0" };
            double *dst[4] = { &g->dx, &g->dy, &g->x0, &g->y0 };
            const char *bad = NULL;
            int k;
            st = VT_OK;
            for (k = 0; k < 4 && !bad; k++)
                if (json_number(json, keys[k], dst[k]) < 0 || (k < 2 && !(*dst[k] > 0)))
                    bad = keys[k];
            if (bad)
                st = fail(err, errcap, VT_E_CORRUPT, "%s: \"%s\" is not a %sfinite number", jpath,
                          bad, bad[0] == 'd' ? "positive " : "");
            else if (!(isfinite(g->x0 + (double)(w - 1) * g->dx) &&
                       isfinite(g->y0 - (double)(h - 1) * g->dy)))
                st = fail(err, errcap, VT_E_CORRUPT,
                          "%s: the last sample's position (x0 + (width-1)*dx, y0 - "
                          "(height-1)*dy) is beyond the double range",
                          jpath);
            if (bad || st != VT_OK) {
                free(json);
                free(jpath);
                return st;
            }
        }
        json_string(json, "name", g->name, sizeof g->name);
        free(json);
        free(jpath);
    }
    if ((uint64_t)w * h > ((uint64_t)1 << 31))
        return fail(err, errcap, VT_E_INVALID, "%s: grid %ux%u is too large", path, w, h);
    data = slurp(path, &len, err, errcap, &st);
    if (!data)
        return st;
    n = (size_t)w * h;
    if (len != 4 * n) {
        free(data);
        return fail(err, errcap, VT_E_CORRUPT, "%s: %zu bytes, but %ux%u float32 samples need %zu",
                    path, len, w, h, 4 * n);
    }
    /* decoded in place: sample i is read from bytes 4i..4i+3 before it is written
     * there (no second buffer - and no large free, after which glibc would serve the
     * later growing arrays from its heap rather than from mmap, holes and all) */
    g->z = (float *)(void *)data;
    for (i = 0; i < n; i++) {
        const unsigned char *b = (const unsigned char *)data + 4 * i;
        uint32_t u =
            (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
        float v;
        memcpy(&v, &u, sizeof v);
        if (!isfinite(v)) {
            v = NAN;
            g->nodata++;
        }
        g->z[i] = v;
    }
    g->w = w, g->h = h;
    return VT_OK;
}

void vt_io_grid_free(struct vt_grid *g)
{
    if (g) {
        vt__free_block(g->z); /* a large free() would raise glibc's mmap threshold */
        g->z = NULL;
    }
}

/* `x y z` (ncol 3) or `x y z v` (ncol 4) text into p (v into p->v). */
static int read_points(const char *path, struct vt_points *p, int ncol, char *err, size_t errcap)
{
    static const char *const form[2] = { "'x y z'", "'x y z value'" };
    size_t len, cap = 0, line = 0;
    char *data, *s;
    int st;
    memset(p, 0, sizeof *p);
    data = slurp(path, &len, err, errcap, &st);
    if (!data)
        return st;
    for (s = data; *s;) {
        char *eol = strchr(s, '\n'), *q, *end;
        double v[4];
        int k;
        line++;
        if (eol)
            *eol = 0;
        for (q = s; *q == ' ' || *q == '\t' || *q == '\r'; q++)
            ;
        if (*q == 0 || *q == '#') {
            p->skipped_lines++;
            goto next;
        }
        for (k = 0; k < ncol; k++) {
            while (*q == ' ' || *q == '\t' || *q == ',')
                q++;
            errno = 0;
            v[k] = strtod(q, &end);
            if (end == q) {
                st = fail(err, errcap, VT_E_CORRUPT, "%s:%zu: expected %d numbers %s", path, line,
                          ncol, form[ncol - 3]);
                goto fail;
            }
            if (errno == ERANGE && isinf(v[k])) { /* 1e400, not 'inf' text (no-data) */
                st = fail(err, errcap, VT_E_CORRUPT, "%s:%zu: '%.*s' is beyond the double range",
                          path, line, (int)(end - q < 40 ? end - q : 40), q);
                goto fail;
            }
            q = end;
        }
        while (*q == ' ' || *q == '\t' || *q == ',' || *q == '\r')
            q++;
        if (*q && *q != '#') {
            st = fail(err, errcap, VT_E_CORRUPT, "%s:%zu: unexpected text after %s", path, line,
                      form[ncol - 3]);
            goto fail;
        }
        if (!isfinite(v[0]) || !isfinite(v[1]) || (ncol == 4 && !isfinite(v[2]))) {
            st = fail(err, errcap, VT_E_NONFINITE, "%s:%zu: coordinate is not finite", path, line);
            goto fail;
        }
        if (p->n == cap) {
            size_t nc = cap ? 2 * cap : 4096;
            double **arr[4] = { &p->x, &p->y, &p->z, &p->v };
            for (k = 0; k < ncol; k++) {
                double *na = realloc(*arr[k], nc * sizeof *na);
                if (!na) {
                    st = fail(err, errcap, VT_E_NOMEM, "%s: out of memory", path);
                    goto fail;
                }
                *arr[k] = na;
            }
            cap = nc;
        }
        p->x[p->n] = v[0], p->y[p->n] = v[1], p->z[p->n] = v[2];
        if (ncol == 4)
            p->v[p->n] = v[3];
        p->n++;
    next:
        if (!eol)
            break;
        s = eol + 1;
    }
    vt__free_block(data);
    return VT_OK;
fail:
    vt__free_block(data);
    vt_io_points_free(p);
    return st;
}

int vt_io_read_xyz(const char *path, struct vt_points *p, char *err, size_t errcap)
{
    return read_points(path, p, 3, err, errcap);
}

int vt_io_read_xyzv(const char *path, struct vt_points *p, char *err, size_t errcap)
{
    return read_points(path, p, 4, err, errcap);
}

void vt_io_points_free(struct vt_points *p)
{
    if (!p)
        return;
    vt__free_block(p->x), vt__free_block(p->y), vt__free_block(p->z), vt__free_block(p->v);
    p->x = p->y = p->z = p->v = NULL;
    p->n = 0;
}

struct keyed {
    int32_t x, y;
    size_t i;
};

static int cmp_keyed(const void *a, const void *b)
{
    const struct keyed *p = a, *q = b;
    if (p->x != q->x)
        return p->x < q->x ? -1 : 1;
    if (p->y != q->y)
        return p->y < q->y ? -1 : 1;
    return (p->i > q->i) - (p->i < q->i);
}

static int on_step(const struct vt_points *p, double x0, double y0, double step)
{
    size_t i;
    for (i = 0; i < p->n; i++) {
        double u = (p->x[i] - x0) / step, v = (p->y[i] - y0) / step;
        if (fabs(u - nearbyint(u)) > 1e-6 || fabs(v - nearbyint(v)) > 1e-6)
            return 0;
    }
    return 1;
}

int vt_io_quantise(const struct vt_points *p, struct vt_lattice *lat, int32_t *xy, uint8_t *keep,
                   size_t *merged)
{
    double minx = INFINITY, miny = INFINITY, maxx = -INFINITY, maxy = -INFINITY, ext, step = 0;
    size_t i;
    int k;
    struct keyed *t;
    if (!p || !lat || !xy || !keep || p->n == 0)
        return VT_E_INVALID;
    for (i = 0; i < p->n; i++) {
        minx = fmin(minx, p->x[i]), maxx = fmax(maxx, p->x[i]);
        miny = fmin(miny, p->y[i]), maxy = fmax(maxy, p->y[i]);
    }
    ext = fmax(maxx - minx, maxy - miny);
    if (!isfinite(ext))
        return VT_E_RANGE;
    /* the coarsest decimal step the data lies on keeps positions exact */
    lat->decimals = -100;
    for (k = 6; k >= -9; k--) {
        double s = pow(10.0, k);
        if (ext / s > (double)VT_COORD_MAX)
            break;
        /* a step wider than the extent would put every point within the tolerance
         * of one lattice point (and merge them): the data only lies on it if flat */
        if (s > ext && ext > 0)
            continue;
        if (on_step(p, minx, miny, s)) {
            step = s;
            lat->decimals = -k;
            break;
        }
    }
    if (step == 0)
        step = ext > 0 ? ext / (double)VT_COORD_MAX : 1.0;
    lat->x0 = minx, lat->y0 = miny, lat->step = step;
    for (i = 0; i < p->n; i++) {
        double u = nearbyint((p->x[i] - minx) / step), v = nearbyint((p->y[i] - miny) / step);
        xy[2 * i] = (int32_t)fmin(u, VT_COORD_MAX);
        xy[2 * i + 1] = (int32_t)fmin(v, VT_COORD_MAX);
        keep[i] = 1;
    }
    *merged = 0;
    t = malloc(p->n * sizeof *t);
    if (!t)
        return VT_E_NOMEM;
    for (i = 0; i < p->n; i++)
        t[i].x = xy[2 * i], t[i].y = xy[2 * i + 1], t[i].i = i;
    qsort(t, p->n, sizeof *t, cmp_keyed);
    for (i = 1; i < p->n; i++)
        if (t[i].x == t[i - 1].x && t[i].y == t[i - 1].y) {
            keep[t[i].i] = 0; /* the earlier point (smaller index) stays */
            (*merged)++;
        }
    free(t);
    return VT_OK;
}

int vt_io_write_atomic(const char *path, const void *data, size_t len, char *err, size_t errcap)
{
    return vt_io_write_atomic_n(1, &path, &data, &len, err, errcap);
}

static int write_temp(const char *path, const void *data, size_t len, char **tmp, char *err,
                      size_t errcap)
{
    size_t pl = strlen(path);
    FILE *f;
    *tmp = malloc(pl + 32);
    if (!*tmp)
        return fail(err, errcap, VT_E_NOMEM, "%s: out of memory", path);
    snprintf(*tmp, pl + 32, "%s.tmp.%ld", path, (long)getpid());
    f = fopen(*tmp, "wb");
    if (!f) {
        int code = fail(err, errcap, VT_E_IO, "%s: cannot create: %s", path, strerror(errno));
        free(*tmp);
        *tmp = NULL;
        return code;
    }
    if (fwrite(data, 1, len, f) != len || fflush(f) != 0 || ferror(f)) {
        int e = errno;
        fclose(f);
        remove(*tmp);
        free(*tmp);
        *tmp = NULL;
        return fail(err, errcap, VT_E_IO, "%s: write error: %s", path, strerror(e));
    }
    if (fclose(f) != 0) {
        int e = errno;
        remove(*tmp);
        free(*tmp);
        *tmp = NULL;
        return fail(err, errcap, VT_E_IO, "%s: write error: %s", path, strerror(e));
    }
    return VT_OK;
}

int vt_io_write_atomic_n(size_t n, const char *const *paths, const void *const *data,
                         const size_t *lens, char *err, size_t errcap)
{
    char **tmp = calloc(n + 1, sizeof *tmp);
    size_t i;
    int r = VT_OK;
    if (!tmp)
        return fail(err, errcap, VT_E_NOMEM, "out of memory");
    for (i = 0; i < n && r == VT_OK; i++)
        if (strcmp(paths[i], "-"))
            r = write_temp(paths[i], data[i], lens[i], &tmp[i], err, errcap);
    for (i = 0; i < n && r == VT_OK; i++)
        if (tmp[i] && rename(tmp[i], paths[i]) != 0)
            r = fail(err, errcap, VT_E_IO, "%s: cannot write: %s", paths[i], strerror(errno));
    for (i = 0; i < n; i++) {
        if (tmp[i]) {
            if (r != VT_OK)
                remove(tmp[i]);
            free(tmp[i]);
        }
    }
    free(tmp);
    for (i = 0; i < n && r == VT_OK; i++)
        if (!strcmp(paths[i], "-") &&
            (fwrite(data[i], 1, lens[i], stdout) != lens[i] || fflush(stdout) != 0))
            r = fail(err, errcap, VT_E_IO, "stdout: write error");
    return r;
}

/* Each optional format defines its VT_HAVE_* only when its code is compiled in. */
const char *vt_io_features(void)
{
    static const char all[] = ""
#ifdef VT_HAVE_EXR
                              " exr"
#endif
#ifdef VT_HAVE_GEO
                              " geographiclib"
#endif
#ifdef VT_HAVE_VTK
                              " vtk"
#endif
#ifdef VT_HAVE_PNG
                              " png"
#endif
        ;
    return all[0] ? all + 1 : all;
}
