/*
 * cmd_tetra.c - `voroterra tetra`: the exact 3-D Delaunay tetrahedralisation of an
 * x y z point file and its Voronoi cells clipped to the convex hull, written as VTK
 * XML files for ParaView: an unstructured grid of tetrahedra (.vtu) and the cells'
 * polygons as polydata (.vtp).
 *
 * Both data sets are described once, as struct vt_vtk_mesh (voroterra/vtk.h), and
 * handed to one of two writers: the built-in VTK XML serialiser below (ASCII or inline
 * base64 binary; both files renamed into place together through vt_io_write_atomic_n),
 * or VTK's own writers through the I/O module's shim (--format vtk: appended,
 * zlib-compressed; needs a build with VTK).
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/cli.h"
#include "voroterra/delaunay3.h"
#include "voroterra/io.h"
#include "voroterra/sibson3.h"
#include "voroterra/voronoi3.h"
#include "voroterra/vtk.h"

static const char *cmd = "tetra";

static void tetra_usage(FILE *f)
{
    fprintf(f, "usage: voroterra tetra INPUT.xyz [--tets FILE.vtu] [--cells FILE.vtp]\n"
               "                       [--format ascii|binary|vtk] [--no-check] [--quiet]\n"
               "       voroterra tetra INPUT.xyzv --at QUERIES.xyz [-o OUT.xyzv] [...]\n"
               "\n"
               "Build the exact, canonical 3-D Delaunay tetrahedralisation of the points of\n"
               "INPUT.xyz ('x y z' per line, blank- or comma-separated, '#' comments; '-' reads\n"
               "stdin), self-check it, and write it and its Voronoi cells for ParaView.\n"
               "\n"
               "The points are mapped onto an integer lattice of at most 2^20 steps per axis,\n"
               "the same step on every axis: the coarsest power of ten on which every\n"
               "coordinate lies (within 1e-6 of a step), else the extent / (2^20 - 1).  Points\n"
               "that fall on the same lattice point are merged (the first one stays) and\n"
               "counted on stderr.\n"
               "\n"
               "  --tets FILE.vtu    the tetrahedra as a VTK unstructured grid; point data:\n"
               "                     site (site id), input_index (0-based index of the site's\n"
               "                     first input point)\n"
               "  --cells FILE.vtp   every site's Voronoi cell clipped to the convex hull, one\n"
               "                     polygon per cell face; cell data: site, neighbor (the\n"
               "                     site across the face, -1 on the hull), volume (of the\n"
               "                     whole cell, in input units cubed)\n"
               "  --format F         ascii (default): VTK XML with ASCII arrays; binary: inline\n"
               "                     base64 arrays; vtk: VTK's own writer (appended zlib data,\n"
               "                     needs a build with VTK)\n"
               "  --at QUERIES.xyz   interpolate: INPUT has a value per point ('x y z value'),\n"
               "                     and each query point ('x y z') gets the 3-D Sibson\n"
               "                     (natural-neighbour) interpolant of those values; points\n"
               "                     outside the hull get nan (counted on stderr), points on\n"
               "                     its boundary the limit from inside\n"
               "  -o FILE            where --at writes 'x y z value' lines, in the queries'\n"
               "                     order ('-' = stdout, the default)\n"
               "  --no-check         skip the self-check\n"
               "  --quiet            no summary line on stderr\n"
               "\n"
               "Coordinates are written back in input units.  The files are written together:\n"
               "on failure neither is.  Exit status: 0 ok, 1 usage, 2 data or I/O error.\n");
}

/* ---- lattice ------------------------------------------------------------------------- */

struct lattice3 {
    double x0[3], step;
};

static int on_step3(const struct vt_points *p, const double *x0, double step)
{
    size_t i;
    for (i = 0; i < p->n; i++) {
        double u = (p->x[i] - x0[0]) / step, v = (p->y[i] - x0[1]) / step,
               w = (p->z[i] - x0[2]) / step;
        if (fabs(u - nearbyint(u)) > 1e-6 || fabs(v - nearbyint(v)) > 1e-6 ||
            fabs(w - nearbyint(w)) > 1e-6)
            return 0;
    }
    return 1;
}

/* Map the points onto the 3-D site lattice: X = round((x - x0) / step), one step for
 * all three axes (Delaunay is not invariant under anisotropic scaling).  The step is
 * the largest power of ten 10^-9 .. 10^6 on which every coordinate lies within 1e-6 of
 * a step while the extent fits in 2^20 - 1 steps; otherwise extent / (2^20 - 1). */
static int quantise3(const struct vt_points *p, struct lattice3 *lat, int32_t *xyz)
{
    double lo[3] = { INFINITY, INFINITY, INFINITY }, hi[3] = { -INFINITY, -INFINITY, -INFINITY };
    double ext = 0, step = 0;
    size_t i;
    int k;
    for (i = 0; i < p->n; i++) {
        const double c[3] = { p->x[i], p->y[i], p->z[i] };
        for (k = 0; k < 3; k++)
            lo[k] = fmin(lo[k], c[k]), hi[k] = fmax(hi[k], c[k]);
    }
    for (k = 0; k < 3; k++)
        ext = fmax(ext, hi[k] - lo[k]);
    if (!isfinite(ext))
        return VT_E_RANGE;
    for (k = 6; k >= -9; k--) {
        double s = pow(10.0, k);
        if (ext / s > (double)VT_COORD3_MAX)
            break;
        /* wider than the extent, every point would sit within the tolerance of one
         * lattice point and be merged: only a flat set lies on such a step */
        if (s > ext && ext > 0)
            continue;
        if (on_step3(p, lo, s)) {
            step = s;
            break;
        }
    }
    if (step == 0)
        step = ext > 0 ? ext / (double)VT_COORD3_MAX : 1.0;
    for (k = 0; k < 3; k++)
        lat->x0[k] = lo[k];
    lat->step = step;
    for (i = 0; i < p->n; i++) {
        const double c[3] = { p->x[i], p->y[i], p->z[i] };
        for (k = 0; k < 3; k++) {
            double u = nearbyint((c[k] - lo[k]) / step);
            xyz[3 * i + (size_t)k] = (int32_t)fmax(0.0, fmin(u, (double)VT_COORD3_MAX));
        }
    }
    return VT_OK;
}

/* ---- the built-in VTK XML writer ------------------------------------------------------ */

static const char *xml_type(int t)
{
    switch (t) {
    case VT_VTK_FLOAT32: return "Float32";
    case VT_VTK_FLOAT64: return "Float64";
    case VT_VTK_INT32: return "Int32";
    case VT_VTK_INT64: return "Int64";
    default: return "UInt8";
    }
}

static size_t type_size(int t)
{
    return t == VT_VTK_FLOAT64 || t == VT_VTK_INT64 ? 8 : t == VT_VTK_UINT8 ? 1 : 4;
}

/* Append n elements of `type` from data as little-endian bytes. */
static int append_le(struct vt_cli_buf *b, int type, const void *data, size_t n)
{
    size_t sz = type_size(type), i, k;
    const unsigned char *src = data;
    unsigned char tmp[8];
    const uint16_t probe = 1;
    int little = *(const unsigned char *)&probe == 1;
    if (little)
        return vt_cli_buf_append(b, data, n * sz);
    for (i = 0; i < n; i++) {
        for (k = 0; k < sz; k++)
            tmp[k] = src[i * sz + sz - 1 - k];
        if (vt_cli_buf_append(b, tmp, sz))
            return -1;
    }
    return 0;
}

/* RFC 4648 base64 of raw[n]. */
static int append_base64(struct vt_cli_buf *b, const unsigned char *raw, size_t n)
{
    static const char A[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    char out[4];
    size_t i;
    for (i = 0; i + 2 < n; i += 3) {
        uint32_t v = (uint32_t)raw[i] << 16 | (uint32_t)raw[i + 1] << 8 | raw[i + 2];
        out[0] = A[v >> 18], out[1] = A[(v >> 12) & 63], out[2] = A[(v >> 6) & 63],
        out[3] = A[v & 63];
        if (vt_cli_buf_append(b, out, 4))
            return -1;
    }
    if (i < n) {
        uint32_t v = (uint32_t)raw[i] << 16 | (i + 1 < n ? (uint32_t)raw[i + 1] << 8 : 0);
        out[0] = A[v >> 18], out[1] = A[(v >> 12) & 63];
        out[2] = i + 1 < n ? A[(v >> 6) & 63] : '=';
        out[3] = '=';
        if (vt_cli_buf_append(b, out, 4))
            return -1;
    }
    return 0;
}

/* One <DataArray> of n elements (ncomp components each) of `type`. */
static int data_array(struct vt_cli_buf *b, const char *name, int type, uint32_t ncomp,
                      const void *data, size_t n, int binary)
{
    size_t i, total = n * ncomp;
    int r = vt_cli_buf_printf(b, "        <DataArray type=\"%s\"", xml_type(type));
    if (name)
        r |= vt_cli_buf_printf(b, " Name=\"%s\"", name);
    if (ncomp != 1)
        r |= vt_cli_buf_printf(b, " NumberOfComponents=\"%u\"", (unsigned)ncomp);
    r |= vt_cli_buf_printf(b, " format=\"%s\">\n          ", binary ? "binary" : "ascii");
    if (r)
        return -1;
    if (binary) {
        /* inline binary: base64 of a UInt64 byte count followed by the data */
        struct vt_cli_buf raw = { NULL, 0, 0 };
        uint64_t bytes = (uint64_t)total * type_size(type);
        int rr = append_le(&raw, VT_VTK_INT64, &bytes, 1) || append_le(&raw, type, data, total) ||
                 append_base64(b, (const unsigned char *)raw.p, raw.len);
        vt_cli_buf_free(&raw);
        if (rr)
            return -1;
    } else {
        for (i = 0; i < total; i++) {
            char num[40];
            const char *sep = i == 0 ? "" : (i % 12 == 0 ? "\n          " : " ");
            switch (type) {
            case VT_VTK_FLOAT64:
                vt_cli_format_double(num, sizeof num, ((const double *)data)[i], -1);
                break;
            case VT_VTK_FLOAT32:
                vt_cli_format_double(num, sizeof num, (double)((const float *)data)[i], -1);
                break;
            case VT_VTK_INT32:
                snprintf(num, sizeof num, "%ld", (long)((const int32_t *)data)[i]);
                break;
            case VT_VTK_INT64:
                snprintf(num, sizeof num, "%lld", (long long)((const int64_t *)data)[i]);
                break;
            default: snprintf(num, sizeof num, "%u", (unsigned)((const uint8_t *)data)[i]); break;
            }
            if (vt_cli_buf_printf(b, "%s%s", sep, num))
                return -1;
        }
    }
    return vt_cli_buf_printf(b, "\n        </DataArray>\n");
}

static int attributes(struct vt_cli_buf *b, const char *tag, const struct vt_vtk_attributes *a,
                      size_t n, int binary)
{
    size_t i;
    if (a->n == 0)
        return 0;
    if (vt_cli_buf_printf(b, "      <%s>\n", tag))
        return -1;
    for (i = 0; i < a->n; i++)
        if (data_array(b, a->arrays[i].name, a->arrays[i].type, a->arrays[i].ncomp,
                       a->arrays[i].data, n, binary))
            return -1;
    return vt_cli_buf_printf(b, "      </%s>\n", tag);
}

/* The cells' connectivity as Int64 arrays (connectivity, end offsets, types). */
static int cell_arrays(struct vt_cli_buf *b, const struct vt_vtk_mesh *m, int with_types,
                       int binary)
{
    size_t nconn = m->offsets ? m->offsets[m->ncells] : m->ncells * m->cell_size, i;
    int64_t *conn = malloc((nconn ? nconn : 1) * sizeof *conn);
    int64_t *off = malloc((m->ncells ? m->ncells : 1) * sizeof *off);
    uint8_t *types = malloc(m->ncells ? m->ncells : 1);
    int r = -1;
    if (!conn || !off || !types)
        goto out;
    for (i = 0; i < nconn; i++)
        conn[i] = m->conn[i];
    for (i = 0; i < m->ncells; i++) {
        off[i] = (int64_t)(m->offsets ? m->offsets[i + 1] : (i + 1) * m->cell_size);
        types[i] = (uint8_t)(m->types ? m->types[i] : m->cell_type);
    }
    r = data_array(b, "connectivity", VT_VTK_INT64, 1, conn, nconn, binary) ||
        data_array(b, "offsets", VT_VTK_INT64, 1, off, m->ncells, binary) ||
        (with_types && data_array(b, "types", VT_VTK_UINT8, 1, types, m->ncells, binary));
out:
    free(conn);
    free(off);
    free(types);
    return r ? -1 : 0;
}

/* Serialise an unstructured grid (.vtu) or polydata of polygons (.vtp). */
static int vtk_xml(struct vt_cli_buf *b, const struct vt_vtk_mesh *m, int polydata, int binary)
{
    const char *kind = polydata ? "PolyData" : "UnstructuredGrid";
    int r = vt_cli_buf_printf(b,
                              "<?xml version=\"1.0\"?>\n"
                              "<VTKFile type=\"%s\" version=\"1.0\" byte_order=\"LittleEndian\" "
                              "header_type=\"UInt64\">\n"
                              "  <%s>\n",
                              kind, kind);
    if (polydata)
        r |= vt_cli_buf_printf(b, "    <Piece NumberOfPoints=\"%zu\" NumberOfPolys=\"%zu\">\n",
                               m->npoints, m->ncells);
    else
        r |= vt_cli_buf_printf(b, "    <Piece NumberOfPoints=\"%zu\" NumberOfCells=\"%zu\">\n",
                               m->npoints, m->ncells);
    if (r || attributes(b, "PointData", &m->point_data, m->npoints, binary) ||
        attributes(b, "CellData", &m->cell_data, m->ncells, binary) ||
        vt_cli_buf_printf(b, "      <Points>\n") ||
        data_array(b, NULL, VT_VTK_FLOAT64, 3, m->xyz, m->npoints, binary) ||
        vt_cli_buf_printf(b, "      </Points>\n      <%s>\n", polydata ? "Polys" : "Cells") ||
        cell_arrays(b, m, !polydata, binary) ||
        vt_cli_buf_printf(b, "      </%s>\n    </Piece>\n  </%s>\n</VTKFile>\n",
                          polydata ? "Polys" : "Cells", kind))
        return -1;
    return 0;
}

/*
 * Write the data sets: mesh[i] to paths[i] (polydata[i] says which kind), n <= 2.
 * format 0 ascii, 1 binary: the built-in serialiser, all files together via
 * vt_io_write_atomic_n; 2: VTK's writers, each to a temporary, renamed at the end.
 * @return 0 or the exit code (message printed).
 */
static int write_all(size_t n, const char *const *paths, const struct vt_vtk_mesh *const *mesh,
                     const int *polydata, int format)
{
    char err[512];
    size_t i;
    int code = VT_EXIT_OK;
    if (format < 2) {
        struct vt_cli_buf b[2] = { { NULL, 0, 0 }, { NULL, 0, 0 } };
        const void *data[2];
        size_t lens[2];
        for (i = 0; i < n; i++) {
            if (vtk_xml(&b[i], mesh[i], polydata[i], format == 1)) {
                code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: out of memory", paths[i]);
                goto out_bufs;
            }
            data[i] = b[i].p, lens[i] = b[i].len;
        }
        if (n && vt_io_write_atomic_n(n, paths, data, lens, err, sizeof err) != VT_OK)
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
    out_bufs:
        for (i = 0; i < 2; i++)
            vt_cli_buf_free(&b[i]);
        return code;
    }
    {
        char *tmp[2] = { NULL, NULL };
        for (i = 0; i < n && code == VT_EXIT_OK; i++) {
            size_t len = strlen(paths[i]) + 32;
            int st;
            if (!strcmp(paths[i], "-")) {
                code = vt_cli_fail(VT_EXIT_USAGE, cmd, "--format vtk cannot write to stdout");
                break;
            }
            if (!(tmp[i] = malloc(len))) {
                code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
                break;
            }
            snprintf(tmp[i], len, "%s.part.%ld", paths[i], (long)getpid());
            st = polydata[i] ? vt_vtk_write_polydata(tmp[i], mesh[i], err, sizeof err)
                             : vt_vtk_write_unstructured(tmp[i], mesh[i], err, sizeof err);
            if (st != VT_OK)
                code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %s", paths[i],
                                   st == VT_E_UNSUPPORTED ? "this build has no VTK "
                                                            "(--format ascii or binary "
                                                            "work without it)"
                                                          : err);
        }
        for (i = 0; i < n; i++) {
            if (!tmp[i])
                continue;
            if (code == VT_EXIT_OK && rename(tmp[i], paths[i]) != 0)
                code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: cannot rename into place: %s", paths[i],
                                   strerror(errno));
            if (code != VT_EXIT_OK)
                remove(tmp[i]);
            free(tmp[i]);
        }
        return code;
    }
}

/* ---- the command ---------------------------------------------------------------------- */

struct topts {
    const char *input, *tets, *cells, *at, *out;
    int format, check, quiet;
};

static int parse(int argc, char **argv, struct topts *o, int *done)
{
    int a;
    memset(o, 0, sizeof *o);
    o->check = 1;
    *done = 0;
    for (a = 1; a < argc; a++) {
        const char *s = argv[a], *v = a + 1 < argc ? argv[a + 1] : NULL;
        if (!strcmp(s, "--help") || !strcmp(s, "-h")) {
            tetra_usage(stdout);
            *done = 1;
            return VT_EXIT_OK;
        } else if (!strcmp(s, "--tets") || !strcmp(s, "--cells")) {
            if (!v || !*v)
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "%s needs a file name", s);
            if (s[2] == 't')
                o->tets = v;
            else
                o->cells = v;
            a++;
        } else if (!strcmp(s, "--format")) {
            if (v && !strcmp(v, "ascii"))
                o->format = 0;
            else if (v && !strcmp(v, "binary"))
                o->format = 1;
            else if (v && !strcmp(v, "vtk"))
                o->format = 2;
            else
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--format needs ascii, binary or vtk");
            a++;
        } else if (!strcmp(s, "--at") || !strcmp(s, "-o") || !strcmp(s, "--output")) {
            if (!v || !*v)
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "%s needs a file name", s);
            if (!strcmp(s, "--at"))
                o->at = v;
            else
                o->out = v;
            a++;
        } else if (!strcmp(s, "--no-check")) {
            o->check = 0;
        } else if (!strcmp(s, "--quiet") || !strcmp(s, "-q")) {
            o->quiet = 1;
        } else if (s[0] == '-' && s[1] != 0) {
            return vt_cli_fail(VT_EXIT_USAGE, cmd,
                               "unknown option '%s' (see voroterra tetra --help)", s);
        } else if (o->input) {
            return vt_cli_fail(VT_EXIT_USAGE, cmd, "more than one input file ('%s', '%s')",
                               o->input, s);
        } else {
            o->input = s;
        }
    }
    if (!o->input)
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "give an input file (x y z per line)");
    if (o->out && !o->at)
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "-o goes with --at (the interpolated values)");
    if (o->at && !o->out)
        o->out = "-";
    if (o->at && !strcmp(o->at, "-") && !strcmp(o->input, "-"))
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "only one of INPUT and --at can be '-'");
    if (o->out) {
        const char *w[2] = { o->tets, o->cells };
        int k;
        for (k = 0; k < 2; k++)
            if (w[k] && !strcmp(w[k], o->out))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "-o and --%s name the same file",
                                   k ? "cells" : "tets");
    }
    if (o->tets && o->cells && !strcmp(o->tets, o->cells) && strcmp(o->tets, "-"))
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "--tets and --cells name the same file");
    if (o->tets && o->cells && !strcmp(o->tets, "-") && !strcmp(o->cells, "-"))
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "only one of --tets and --cells can be '-'");
    return VT_EXIT_OK;
}

/* Growing arrays of the cells' polydata. */
struct polys {
    double *xyz;
    size_t nv, cap_v;
    uint32_t *conn;
    size_t nconn, cap_conn;
    size_t *off;
    int64_t *site, *nbr;
    double *vol;
    size_t np, cap_p;
};

static int polys_reserve(struct polys *P, size_t nv, size_t nconn, size_t np)
{
    void *p;
    if (P->nv + nv > P->cap_v) {
        size_t c = 2 * (P->nv + nv);
        if (!(p = realloc(P->xyz, 3 * c * sizeof *P->xyz)))
            return -1;
        P->xyz = p, P->cap_v = c;
    }
    if (P->nconn + nconn > P->cap_conn) {
        size_t c = 2 * (P->nconn + nconn);
        if (!(p = realloc(P->conn, c * sizeof *P->conn)))
            return -1;
        P->conn = p, P->cap_conn = c;
    }
    if (P->np + np + 1 > P->cap_p) {
        size_t c = 2 * (P->np + np + 1);
        if (!(p = realloc(P->off, c * sizeof *P->off)))
            return -1;
        P->off = p;
        if (!(p = realloc(P->site, c * sizeof *P->site)))
            return -1;
        P->site = p;
        if (!(p = realloc(P->nbr, c * sizeof *P->nbr)))
            return -1;
        P->nbr = p;
        if (!(p = realloc(P->vol, c * sizeof *P->vol)))
            return -1;
        P->vol = p, P->cap_p = c;
    }
    return 0;
}

static void polys_free(struct polys *P)
{
    free(P->xyz), free(P->conn), free(P->off), free(P->site), free(P->nbr), free(P->vol);
}

struct morton {
    uint64_t key;
    size_t i;
};

static int cmp_morton(const void *a, const void *b)
{
    const struct morton *x = a, *y = b;
    if (x->key != y->key)
        return x->key < y->key ? -1 : 1;
    return (x->i > y->i) - (x->i < y->i);
}

/* --at: the 3-D Sibson interpolant of the input's values at every query point, written
 * as 'x y z value' lines to o->out in one piece.  A site's value is its first input
 * point's (the merge rule of the sites). */
static int interpolate(const struct topts *o, const struct vt_points *pts,
                       const struct vt_points *q, const vt_delaunay3 *dt, const uint32_t *ids,
                       const struct lattice3 *lat)
{
    struct vt_cli_buf b;
    vt_sibson3 *sb = NULL;
    double *vals = NULL, *res = NULL;
    struct morton *order = NULL;
    size_t ns = vt_delaunay3_site_count(dt), i, j, nout = 0;
    char err[512];
    int r, code = VT_EXIT_DATA;

    memset(&b, 0, sizeof b);
    vals = malloc((ns ? ns : 1) * sizeof *vals);
    if (!vals || vt_sibson3_create(dt, NULL, &sb) != VT_OK) {
        vt_cli_fail(0, cmd, "out of memory for %zu sites", ns);
        goto out;
    }
    for (i = pts->n; i-- > 0;) /* the first input point of each site wins */
        vals[ids[i]] = pts->v[i];
    /* Evaluate in Morton order (the walk from one query to the next stays short; the
     * values do not depend on the order), print in the queries' order. */
    order = malloc((q->n ? q->n : 1) * sizeof *order);
    res = malloc((q->n ? q->n : 1) * sizeof *res);
    if (!order || !res) {
        vt_cli_fail(0, cmd, "out of memory for %zu queries", q->n);
        goto out;
    }
    for (i = 0; i < q->n; i++) {
        double c[3] = { (q->x[i] - lat->x0[0]) / lat->step, (q->y[i] - lat->x0[1]) / lat->step,
                        (q->z[i] - lat->x0[2]) / lat->step };
        uint64_t key = 0;
        int k, bit;
        for (k = 0; k < 3; k++) {
            double u = fmin(fmax(c[k] / (double)VT_COORD3_MAX * 1024.0, 0.0), 1023.0);
            uint32_t g = (uint32_t)u;
            for (bit = 0; bit < 10; bit++)
                key |= (uint64_t)((g >> bit) & 1u) << (3 * bit + k);
        }
        order[i].key = key, order[i].i = i;
    }
    qsort(order, q->n, sizeof *order, cmp_morton);
    for (j = 0; j < q->n; j++) {
        double v = NAN;
        i = order[j].i;
        r = vt_sibson3_value(sb, vals, 1, (q->x[i] - lat->x0[0]) / lat->step,
                             (q->y[i] - lat->x0[1]) / lat->step, (q->z[i] - lat->x0[2]) / lat->step,
                             &v);
        if (r == VT_E_OUTSIDE || r == VT_E_RANGE) {
            v = NAN, nout++;
        } else if (r != VT_OK) {
            vt_cli_fail(0, cmd, "%s: query %zu: %s", o->at, i + 1, vt_strerror(r));
            goto out;
        }
        res[i] = v;
    }
    for (i = 0; i < q->n; i++)
        if (vt_cli_buf_printf(&b, "%.17g %.17g %.17g %.17g\n", q->x[i], q->y[i], q->z[i], res[i])) {
            vt_cli_fail(0, cmd, "out of memory for the output");
            goto out;
        }
    if ((r = vt_io_write_atomic(o->out, b.p, b.len, err, sizeof err)) != VT_OK) {
        vt_cli_fail(0, cmd, "%s", err);
        goto out;
    }
    if (nout)
        vt_cli_fail(0, cmd, "note: %s: %zu of %zu points lie outside the sites' hull (value nan)",
                    o->at, nout, q->n);
    code = VT_EXIT_OK;
out:
    vt_sibson3_destroy(sb);
    free(vals), free(order), free(res);
    vt_cli_buf_free(&b);
    return code;
}

int vt_cmd_tetra(int argc, char **argv)
{
    struct topts o;
    struct vt_points pts, qp;
    struct lattice3 lat;
    struct polys P;
    vt_delaunay3 *dt = NULL;
    vt_voronoi3 *vor = NULL;
    int32_t *xyz = NULL;
    uint32_t *ids = NULL, *tets = NULL;
    int64_t *psite = NULL, *pinput = NULL;
    double *sxyz = NULL, cells_volume = 0, hull_volume = 0, step3;
    size_t nsites, ntets = 0, merged = 0, i;
    char err[512];
    int code, done, r;

    memset(&pts, 0, sizeof pts);
    memset(&qp, 0, sizeof qp);
    memset(&P, 0, sizeof P);
    if ((code = parse(argc, argv, &o, &done)) != VT_EXIT_OK || done)
        return code;
    if ((r = o.at ? vt_io_read_xyzv(o.input, &pts, err, sizeof err)
                  : vt_io_read_xyz(o.input, &pts, err, sizeof err)) != VT_OK)
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
    if (o.at) { /* the queries first: their errors before any work */
        if ((r = vt_io_read_xyz(o.at, &qp, err, sizeof err)) != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
            goto out;
        }
        for (i = 0; i < qp.n; i++)
            if (!isfinite(qp.z[i])) {
                code =
                    vt_cli_fail(VT_EXIT_DATA, cmd, "%s: query %zu: z is not finite", o.at, i + 1);
                goto out;
            }
    }
    if (pts.n == 0) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: no points", o.input);
        goto out;
    }
    xyz = malloc(3 * pts.n * sizeof *xyz);
    ids = malloc(pts.n * sizeof *ids);
    if (!xyz || !ids) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory for %zu points", pts.n);
        goto out;
    }
    if (quantise3(&pts, &lat, xyz) != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: the coordinates' extent is not finite", o.input);
        goto out;
    }
    if ((r = vt_delaunay3_create(pts.n, NULL, &dt)) != VT_OK ||
        (r = vt_delaunay3_insert_batch(dt, pts.n, xyz, ids, &merged)) != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %s", vt_strerror(r),
                           dt ? vt_delaunay3_errmsg(dt) : "");
        goto out;
    }
    nsites = vt_delaunay3_site_count(dt);
    if (merged && !o.quiet)
        fprintf(stderr,
                "voroterra tetra: %s: merged %zu point(s) that share a lattice position "
                "(step %.17g)\n",
                o.input, merged, lat.step);
    if (!vt_delaunay3_is_3d(dt)) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: all %zu distinct points are coplanar",
                           vt_strerror(VT_E_DEGENERATE), nsites);
        goto out;
    }
    if (o.check && vt_delaunay3_check(dt) != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "self-check failed: %s", vt_delaunay3_errmsg(dt));
        goto out;
    }
    ntets = vt_delaunay3_tet_count(dt);
    sxyz = malloc(3 * nsites * sizeof *sxyz);
    psite = malloc(nsites * sizeof *psite);
    pinput = malloc(nsites * sizeof *pinput);
    tets = malloc(4 * (ntets ? ntets : 1) * sizeof *tets);
    if (!sxyz || !psite || !pinput || !tets) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory for %zu sites", nsites);
        goto out;
    }
    for (i = 0; i < nsites; i++) {
        int32_t c[3];
        int k;
        vt_delaunay3_site(dt, (uint32_t)i, c);
        for (k = 0; k < 3; k++)
            sxyz[3 * i + (size_t)k] = lat.x0[k] + (double)c[k] * lat.step;
        psite[i] = (int64_t)i;
        pinput[i] = -1;
    }
    for (i = pts.n; i-- > 0;) /* the first input point of each site wins */
        pinput[ids[i]] = (int64_t)i;
    vt_delaunay3_tets(dt, tets, ntets, &ntets);
    if ((r = vt_voronoi3_create(dt, NULL, &vor)) != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "voronoi: %s", vt_strerror(r));
        goto out;
    }
    hull_volume = vt_voronoi3_hull_volume(vor);
    step3 = lat.step * lat.step * lat.step;
    /* every cell (for --cells, and for the summary's volume check); interpolation
     * alone does not need them */
    for (i = 0; i < nsites && (o.cells || !o.at); i++) {
        struct vt_cell3 c;
        size_t f, v;
        if ((r = vt_voronoi3_cell(vor, (uint32_t)i, VT_CELL3_HULL, &c)) != VT_OK) {
            code =
                vt_cli_fail(VT_EXIT_DATA, cmd, "voronoi cell of site %zu: %s", i, vt_strerror(r));
            goto out;
        }
        cells_volume += c.volume;
        if (!o.cells)
            continue;
        if (polys_reserve(&P, c.nverts, c.face_start[c.nfaces], c.nfaces)) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory for the cells");
            goto out;
        }
        for (v = 0; v < c.nverts; v++) {
            int k;
            for (k = 0; k < 3; k++)
                P.xyz[3 * (P.nv + v) + (size_t)k] = lat.x0[k] + c.xyz[3 * v + (size_t)k] * lat.step;
        }
        if (P.np == 0)
            P.off[0] = 0;
        for (f = 0; f < c.nfaces; f++) {
            uint32_t j;
            for (j = c.face_start[f]; j < c.face_start[f + 1]; j++)
                P.conn[P.nconn++] = (uint32_t)P.nv + c.face_verts[j];
            P.site[P.np] = (int64_t)i;
            P.nbr[P.np] = c.face_site[f] == VT_NO_SITE3 ? -1 : (int64_t)c.face_site[f];
            P.vol[P.np] = c.volume * step3;
            P.off[++P.np] = P.nconn;
        }
        P.nv += c.nverts;
    }
    {
        struct vt_vtk_array pa[2], ca[3];
        struct vt_vtk_mesh mt, mc;
        const char *paths[2];
        const struct vt_vtk_mesh *meshes[2];
        int kinds[2];
        size_t n = 0;
        memset(&mt, 0, sizeof mt);
        memset(&mc, 0, sizeof mc);
        pa[0].name = "site", pa[0].type = VT_VTK_INT64, pa[0].ncomp = 1, pa[0].data = psite;
        pa[1].name = "input_index", pa[1].type = VT_VTK_INT64, pa[1].ncomp = 1, pa[1].data = pinput;
        pa[0].ntuples = pa[1].ntuples = 0;
        mt.npoints = nsites, mt.xyz = sxyz, mt.ncells = ntets;
        mt.cell_type = VT_VTK_TETRA, mt.cell_size = 4, mt.conn = tets;
        mt.point_data.arrays = pa, mt.point_data.n = 2;
        ca[0].name = "site", ca[0].type = VT_VTK_INT64, ca[0].ncomp = 1, ca[0].data = P.site;
        ca[1].name = "neighbor", ca[1].type = VT_VTK_INT64, ca[1].ncomp = 1, ca[1].data = P.nbr;
        ca[2].name = "volume", ca[2].type = VT_VTK_FLOAT64, ca[2].ncomp = 1, ca[2].data = P.vol;
        ca[0].ntuples = ca[1].ntuples = ca[2].ntuples = 0;
        mc.npoints = P.nv, mc.xyz = P.xyz, mc.ncells = P.np;
        mc.cell_type = VT_VTK_POLYGON, mc.offsets = P.off, mc.conn = P.conn;
        mc.cell_data.arrays = ca, mc.cell_data.n = 3;
        if (o.tets)
            paths[n] = o.tets, meshes[n] = &mt, kinds[n++] = 0;
        if (o.cells)
            paths[n] = o.cells, meshes[n] = &mc, kinds[n++] = 1;
        if (n && (code = write_all(n, paths, meshes, kinds, o.format)) != VT_EXIT_OK)
            goto out;
    }
    if (o.at && (code = interpolate(&o, &pts, &qp, dt, ids, &lat)) != VT_EXIT_OK)
        goto out;
    if (!o.quiet && !o.cells && o.at)
        fprintf(stderr,
                "voroterra tetra: %zu points, %zu sites, %zu tetrahedra, %zu hull triangles; "
                "hull volume %.17g; %zu values interpolated\n",
                pts.n, nsites, ntets, vt_delaunay3_hull_count(dt), hull_volume * step3, qp.n);
    else if (!o.quiet)
        fprintf(stderr,
                "voroterra tetra: %zu points, %zu sites, %zu tetrahedra, %zu hull triangles; "
                "cell volumes %.17g of hull volume %.17g (rel. error %.2g)\n",
                pts.n, nsites, ntets, vt_delaunay3_hull_count(dt), cells_volume * step3,
                hull_volume * step3,
                hull_volume > 0 ? (cells_volume - hull_volume) / hull_volume : 0.0);
    code = VT_EXIT_OK;
out:
    vt_voronoi3_destroy(vor);
    vt_delaunay3_destroy(dt);
    vt_io_points_free(&pts);
    vt_io_points_free(&qp);
    polys_free(&P);
    free(xyz), free(ids), free(tets), free(psite), free(pinput), free(sxyz);
    return code;
}
