/*
 * cmd_export.c - `voroterra export`: one level of a progressive stream as VTK XML files
 * for ParaView (voroterra/vtk.h): the triangulated surface of the level's sites, its
 * Voronoi tiles with their residuals against the original, the decoded raster as image
 * data, and the reconstruction at scattered points.
 *
 * Each file is written to a temporary next to it; only when all of them are complete
 * are they renamed into place, so a failure leaves no output (and every earlier file
 * of the same names untouched).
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
#include "voroterra/decoder.h"
#include "voroterra/io.h"
#include "voroterra/voronoi.h"
#include "voroterra/vtk.h"

/* --raster limits, as decode --grid */
#define RASTER_SIDE_MAX 1048576ul
#define RASTER_NODES_MAX ((uint64_t)1 << 28)

static const char *cmd = "export";

static void export_usage(FILE *f)
{
    fprintf(
        f,
        "usage: voroterra export IN.vtz [--level K] [--tin FILE.vtp] [--tiles FILE.vtp]\n"
        "                        [--grid FILE.vti [--raster WxH]] [--points FILE.vtp [--at "
        "P.xyz]]\n"
        "                        [--against ORIGINAL [--size WxH | --channel NAME]] [--quiet]\n"
        "\n"
        "Write one level of the progressive stream IN.vtz ('-' = stdin) as VTK XML files for\n"
        "ParaView (appended binary, zlib), in the input's coordinates.  At least one of:\n"
        "\n"
        "  --tin FILE.vtp     the Delaunay triangulation of the level's sites as a surface:\n"
        "                     point (x, y, quantised height), triangles counter-clockwise seen\n"
        "                     from above; point data height, rank (the site's index in the\n"
        "                     stream) and level (where the site first appears)\n"
        "  --tiles FILE.vtp   the Voronoi tiles of the sites, clipped to their convex hull, as\n"
        "                     polygons at z = 0, one per site in stream order; cell data site,\n"
        "                     level, height, area; samples (the original samples the tile\n"
        "                     owns: grids always, scattered streams with --against); e2, einf\n"
        "                     (RMS and largest |reconstruction - original| over those samples,\n"
        "                     data units; with --against)\n"
        "  --grid FILE.vti    the decoded raster as image data: point data height (float32,\n"
        "                     NaN = no data), and error = reconstruction - original with\n"
        "                     --against; south row first, so that spacing is positive\n"
        "  --points FILE.vtp  scattered streams: the reconstruction at points, as vertices\n"
        "                     (x, y, height) with point data height (and error with --against);\n"
        "                     the points of --at P.xyz (then also index = the point's number\n"
        "                     in P.xyz, 0-based), else those of --against ORIGINAL.xyz\n"
        "\n"
        "  --level K          the level to export, 0-based as in 'voroterra info' (default:\n"
        "                     the last)\n"
        "  --raster WxH       --grid on a W x H raster (W, H >= 2) spanning the data's extent\n"
        "                     (grids: corner samples; scattered: the bounding box); needed for\n"
        "                     scattered streams; nodes outside the sites' hull are NaN\n"
        "  --against ORIGINAL the input the stream was made from, read as compress reads it:\n"
        "                     grids NAME.f32 with NAME.json (or --size WxH), NAME.exr or\n"
        "                     NAME.asc; scattered streams NAME.xyz\n"
        "  --size WxH         grid size of a bare .f32 original\n"
        "  --channel NAME     the channel of an .exr original (default: Z, else Y, else the\n"
        "                     only channel)\n"
        "  --quiet            no summary line on stderr\n"
        "\n"
        "Tile ownership is the library's: a sample belongs to its nearest site, ties to the\n"
        "site with the smallest lattice (x, y).  Within a level the stream orders sites by\n"
        "position, so rank orders importance only from one level to the next.  Field data:\n"
        "level and tiles of the export; grid streams: lattice_scale = (sx, sy), column c,\n"
        "row r lie at lattice point (c*sx, r*sy); scattered: lattice = (x0, y0, step),\n"
        "lattice point (X, Y) at (x0 + X*step, y0 + Y*step).\n"
        "\n"
        "Exit status: 0 ok, 1 usage, 2 data or I/O error (also: a build without VTK); on\n"
        "failure no output file is written.\n");
}

struct opts {
    const char *input, *tin, *tiles, *grid, *points, *at, *against, *channel;
    long long level;      /* -1: the last */
    unsigned long rw, rh; /* --raster, 0 = none */
    unsigned long sw, sh; /* --size, 0 = none */
    int quiet;
};

struct ctx {
    const struct opts *o;
    struct vt_cli_original *orig; /* NULL without --against */
    int checked, stop, code;
    size_t target, nlevels;
};

/* Validate the request against the header (called once it is read). */
static int check_request(struct ctx *c, const vt_decoder *d)
{
    const struct opts *o = c->o;
    struct vt_stream_info info;
    c->checked = 1;
    if (vt_decoder_info(d, &info) != VT_OK)
        return 0; /* no header: the caller reports the stream's problem */
    c->nlevels = info.nlevels;
    if (info.nlevels == 0)
        return c->code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: the stream lists no levels", o->input);
    if (o->level >= 0 && (unsigned long long)o->level >= info.nlevels)
        return c->code = vt_cli_fail(VT_EXIT_USAGE, cmd,
                                     "--level %lld is out of range: %s has %zu levels, 0..%zu",
                                     o->level, o->input, info.nlevels, info.nlevels - 1);
    c->target = o->level >= 0 ? (size_t)o->level : info.nlevels - 1;
    if (o->points && info.kind == VT_STREAM_GRID)
        return c->code = vt_cli_fail(VT_EXIT_USAGE, cmd,
                                     "--points is for scattered streams, and %s is a grid stream "
                                     "(its raster: --grid FILE.vti)",
                                     o->input);
    if (o->points && !o->at && !o->against)
        return c->code = vt_cli_fail(VT_EXIT_USAGE, cmd,
                                     "--points needs the positions: --at POINTS.xyz or --against "
                                     "ORIGINAL.xyz");
    if (o->grid && info.kind == VT_STREAM_POINTS && !o->rw)
        return c->code = vt_cli_fail(VT_EXIT_USAGE, cmd,
                                     "%s is a scattered stream, which holds no raster: give "
                                     "--raster WxH with --grid",
                                     o->input);
    if (c->orig && (c->code = vt_cli_original_match(cmd, c->orig, o->input, d)) != VT_EXIT_OK)
        return c->code;
    return 0;
}

static int on_level(void *opaque, vt_decoder *d, size_t level)
{
    struct ctx *c = opaque;
    if (!c->checked && check_request(c, d))
        return c->stop = 1;
    /* the last level is decoded through the end chunk, so that a damaged tail is noticed */
    if (level >= c->target && c->target + 1 < c->nlevels)
        c->stop = 1;
    return c->stop;
}

/* ---- the decoded level -------------------------------------------------------------- */

struct level {
    struct vt_stream_info info;
    size_t index, nsites;
    const vt_delaunay *dt; /* the decoder's triangulation (lattice units) */
    double *xyz;           /* [3 nsites] sites: x, y in input coordinates, quantised height */
    double *z;             /* [nsites] the heights alone */
    int32_t *lvl;          /* [nsites] level of first appearance */
    int32_t *rank;         /* [nsites] stream index */
    double sx, sy;         /* lattice units per column / row (grids); 1 for scattered */
    int flip;              /* grids: y = y0 - row*dy makes counter-clockwise clockwise */
};

static void level_free(struct level *L)
{
    free(L->xyz), free(L->z), free(L->lvl), free(L->rank);
}

static int level_load(struct level *L, const vt_decoder *d, const char *input)
{
    size_t j, k = 0;
    struct vt_stream_level lv;
    L->nsites = vt_decoder_site_count(d);
    L->dt = vt_decoder_triangulation(d);
    L->sx = L->info.kind == VT_STREAM_GRID ? (double)L->info.grid_sx : 1.0;
    L->sy = L->info.kind == VT_STREAM_GRID ? (double)L->info.grid_sy : 1.0;
    L->flip = L->info.kind == VT_STREAM_GRID;
    if (!L->dt || !vt_delaunay_is_2d(L->dt))
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s: level %zu has no 2-D triangulation", input,
                           L->index);
    L->xyz = malloc(3 * L->nsites * sizeof *L->xyz + 1);
    L->z = malloc(L->nsites * sizeof *L->z + 1);
    L->lvl = malloc(L->nsites * sizeof *L->lvl + 1);
    L->rank = malloc(L->nsites * sizeof *L->rank + 1);
    if (!L->xyz || !L->z || !L->lvl || !L->rank)
        return vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
    lv.tiles = 0;
    vt_decoder_level_info(d, 0, &lv);
    for (j = 0; j < L->nsites; j++) {
        int st = vt_decoder_site(d, j, NULL, NULL, &L->xyz[3 * j], &L->xyz[3 * j + 1],
                                 &L->xyz[3 * j + 2]);
        if (st != VT_OK)
            return vt_cli_fail(VT_EXIT_DATA, cmd, "%s: site %zu: %s", input, j, vt_strerror(st));
        /* level k holds the stream's sites tiles(k-1) .. tiles(k)-1 */
        while (j >= lv.tiles && k < L->index) {
            k++;
            if (vt_decoder_level_info(d, k, &lv) != VT_OK)
                lv.tiles = SIZE_MAX;
        }
        L->z[j] = L->xyz[3 * j + 2];
        L->lvl[j] = (int32_t)k;
        L->rank[j] = (int32_t)j;
    }
    return VT_EXIT_OK;
}

static void lattice_to_input(const struct level *L, double X, double Y, double *x, double *y)
{
    const struct vt_stream_geometry *g = &L->info.geo;
    *x = g->x0 + X / L->sx * g->dx;
    *y = L->flip ? g->y0 - Y / L->sy * g->dy : g->y0 + Y / L->sy * g->dy;
}

/* ---- output files: each to its temporary, all renamed at the end ------------------- */

struct out_file {
    const char *path;
    char *tmp;
    int written;
};

static int out_init(struct out_file *f, const char *path)
{
    size_t len = strlen(path) + 48;
    f->path = path, f->written = 0;
    if (!(f->tmp = malloc(len)))
        return vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
    snprintf(f->tmp, len, "%s.part.%ld", path, (long)getpid());
    return VT_EXIT_OK;
}

/* The writer's status as an exit code; its message names the user's file, not the
 * temporary. */
static int out_done(struct out_file *f, int st, const char *err)
{
    size_t k = strlen(f->tmp);
    if (st == VT_OK) {
        f->written = 1;
        return VT_EXIT_OK;
    }
    if (!strncmp(err, f->tmp, k) && err[k] == ':')
        return vt_cli_fail(VT_EXIT_DATA, cmd, "%s%s", f->path, err + k);
    return vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
}

static struct vt_vtk_array arr(const char *name, int type, uint32_t ncomp, size_t nt,
                               const void *data)
{
    struct vt_vtk_array a;
    a.name = name, a.type = type, a.ncomp = ncomp, a.ntuples = nt, a.data = data;
    return a;
}

/* Field data of every file: the level exported and its number of tiles; grids: the
 * lattice scale (sx, sy) (column c, row r at lattice point (c*sx, r*sy)); scattered: the
 * lattice (x0, y0, step) (lattice point (X, Y) at x0 + X*step, y0 + Y*step). */
struct field_store {
    struct vt_vtk_array a[3];
    int64_t v[4];
    double lat[3];
};

static struct vt_vtk_attributes field_data(const struct level *L, struct field_store *s)
{
    struct vt_vtk_attributes at;
    size_t n = 0;
    s->v[0] = (int64_t)L->index, s->v[1] = (int64_t)L->nsites;
    s->v[2] = (int64_t)L->sx, s->v[3] = (int64_t)L->sy;
    s->lat[0] = L->info.geo.x0, s->lat[1] = L->info.geo.y0, s->lat[2] = L->info.geo.dx;
    s->a[n++] = arr("level", VT_VTK_INT64, 1, 1, &s->v[0]);
    s->a[n++] = arr("tiles", VT_VTK_INT64, 1, 1, &s->v[1]);
    if (L->info.kind == VT_STREAM_GRID)
        s->a[n++] = arr("lattice_scale", VT_VTK_INT64, 2, 1, &s->v[2]);
    else
        s->a[n++] = arr("lattice", VT_VTK_FLOAT64, 3, 1, s->lat);
    at.arrays = s->a, at.n = n;
    return at;
}

/* ---- --tin ---------------------------------------------------------------------------- */

static int write_tin(const struct level *L, struct out_file *f, size_t *ntri)
{
    struct vt_vtk_mesh m;
    struct vt_vtk_array pd[3];
    struct field_store fs;
    uint32_t *tri;
    size_t t;
    char err[1024];
    int st;
    vt_delaunay_triangles(L->dt, NULL, 0, ntri);
    if (!(tri = malloc(3 * *ntri * sizeof *tri + 1)))
        return vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
    vt_delaunay_triangles(L->dt, tri, *ntri, ntri);
    /* counter-clockwise seen from above in input coordinates (normals point up) */
    if (L->flip)
        for (t = 0; t < *ntri; t++) {
            uint32_t s = tri[3 * t + 1];
            tri[3 * t + 1] = tri[3 * t + 2], tri[3 * t + 2] = s;
        }
    memset(&m, 0, sizeof m);
    m.npoints = L->nsites, m.xyz = L->xyz;
    m.ncells = *ntri, m.cell_type = VT_VTK_TRIANGLE, m.cell_size = 3, m.conn = tri;
    pd[0] = arr("height", VT_VTK_FLOAT64, 1, 0, L->z);
    pd[1] = arr("rank", VT_VTK_INT32, 1, 0, L->rank);
    pd[2] = arr("level", VT_VTK_INT32, 1, 0, L->lvl);
    m.point_data.arrays = pd, m.point_data.n = 3;
    m.field_data = field_data(L, &fs);
    st = vt_vtk_write_polydata(f->tmp, &m, err, sizeof err);
    free(tri);
    return out_done(f, st, err);
}

/* ---- per-tile statistics over the original samples -------------------------------- */

struct tile_stats {
    int64_t *count;    /* samples owned (NULL: unknown - scattered without --against) */
    double *e2, *einf; /* NULL without --against */
    size_t compared, outside;
};

static void stats_free(struct tile_stats *s)
{
    free(s->count), free(s->e2), free(s->einf);
}

/*
 * Owner of every sample - its nearest site, ties to the smallest lattice (x, y), the
 * rule of vt_delaunay_nearest that the encoder's tiles follow - and, with the original,
 * the RMS and the largest |reconstruction - original| of each tile's samples.
 *   rec IN [samples] the reconstruction (grids: eval_samples order; points: orig's)
 */
static int tile_stats(const struct level *L, const vt_decoder *d,
                      const struct vt_cli_original *orig, const double *rec, const char *input,
                      struct tile_stats *s)
{
    size_t n = L->nsites, k, nsamp;
    uint32_t hint = VT_NO_SITE, site;
    int grid = L->info.kind == VT_STREAM_GRID;
    const uint8_t *mask = grid ? vt_decoder_valid_mask(d) : NULL;
    memset(s, 0, sizeof *s);
    if (!grid && !orig)
        return VT_EXIT_OK;
    s->count = calloc(n + 1, sizeof *s->count);
    if (!s->count)
        return vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
    if (orig) {
        s->e2 = calloc(n + 1, sizeof *s->e2);
        s->einf = calloc(n + 1, sizeof *s->einf);
        if (!s->e2 || !s->einf)
            return vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
    }
    nsamp = grid ? (size_t)L->info.width * L->info.height : orig->n;
    for (k = 0; k < nsamp; k++) {
        double X, Y, e = 0;
        int st;
        if (grid) {
            if (mask && !mask[k])
                continue;
            X = (double)(k % L->info.width) * L->sx, Y = (double)(k / L->info.width) * L->sy;
        } else {
            X = orig->lxy[2 * k], Y = orig->lxy[2 * k + 1];
        }
        if (orig) {
            if (isnan(rec[k])) {
                if (grid)
                    return vt_cli_fail(VT_EXIT_DATA, cmd,
                                       "%s: level %zu has no value at row %zu, column %zu, which "
                                       "holds data",
                                       input, L->index, k / L->info.width, k % L->info.width);
                s->outside++; /* outside the sites' hull: not one of the encoder's samples */
                continue;
            }
            e = rec[k] - (grid ? (double)orig->g.z[k] : orig->z[k]);
        }
        if ((st = vt_delaunay_nearest(L->dt, X, Y, hint, &site)) != VT_OK || site >= n)
            return vt_cli_fail(VT_EXIT_DATA, cmd, "%s: no tile owns sample %zu: %s", input, k,
                               vt_strerror(st));
        hint = site;
        s->count[site]++;
        if (orig) {
            s->e2[site] += e * e;
            s->einf[site] = fabs(e) > s->einf[site] ? fabs(e) : s->einf[site];
            s->compared++;
        }
    }
    if (orig)
        for (k = 0; k < n; k++) {
            s->e2[k] = s->count[k] ? sqrt(s->e2[k] / (double)s->count[k]) : NAN;
            s->einf[k] = s->count[k] ? s->einf[k] : NAN;
        }
    return VT_EXIT_OK;
}

/* ---- --tiles -------------------------------------------------------------------------- */

static int write_tiles(const struct level *L, const struct tile_stats *ts, struct out_file *f,
                       double *area_sum)
{
    struct vt_vtk_mesh m;
    struct vt_vtk_array cd[7];
    struct field_store fs;
    vt_voronoi *vor = NULL;
    double *xyz = NULL, *area = NULL, *poly = NULL, scale;
    size_t *off = NULL, cap = 0, pcap = 64, total = 0, j, nv, ncd = 0;
    uint32_t *conn = NULL;
    char err[1024];
    int st, code = VT_EXIT_OK;
    const struct vt_stream_geometry *g = &L->info.geo;

    scale = fabs(g->dx / L->sx * g->dy / L->sy); /* lattice area -> input area */
    *area_sum = 0;
    if ((st = vt_voronoi_create(L->dt, NULL, &vor)) != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "tiles of level %zu: %s", L->index, vt_strerror(st));
        goto out;
    }
    off = malloc((L->nsites + 1) * sizeof *off);
    area = malloc(L->nsites * sizeof *area + 1);
    poly = malloc(2 * pcap * sizeof *poly);
    if (!off || !area || !poly)
        goto nomem;
    off[0] = 0;
    for (j = 0; j < L->nsites; j++) {
        double a;
        size_t v;
        st = vt_voronoi_cell(vor, (uint32_t)j, poly, pcap, &nv, &a);
        if (st == VT_E_DST_TOO_SMALL) {
            double *np = realloc(poly, 2 * nv * sizeof *poly);
            if (!np)
                goto nomem;
            poly = np, pcap = nv;
            st = vt_voronoi_cell(vor, (uint32_t)j, poly, pcap, &nv, &a);
        }
        if (st != VT_OK || nv < 3) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "the tile of site %zu of level %zu: %s", j,
                               L->index, st != VT_OK ? vt_strerror(st) : "fewer than 3 vertices");
            goto out;
        }
        if (total + nv > cap) {
            size_t nc = cap ? 2 * cap : 1024;
            double *nx;
            while (nc < total + nv)
                nc *= 2;
            if (!(nx = realloc(xyz, 3 * nc * sizeof *xyz)))
                goto nomem;
            xyz = nx, cap = nc;
        }
        /* counter-clockwise in input coordinates: reversed where y is flipped */
        for (v = 0; v < nv; v++) {
            size_t q = L->flip ? nv - 1 - v : v;
            double *p = &xyz[3 * (total + v)];
            lattice_to_input(L, poly[2 * q], poly[2 * q + 1], &p[0], &p[1]);
            p[2] = 0;
        }
        total += nv;
        off[j + 1] = total;
        area[j] = a * scale;
        *area_sum += area[j];
    }
    if (total > UINT32_MAX || !(conn = malloc(total * sizeof *conn + 1)))
        goto nomem;
    for (j = 0; j < total; j++)
        conn[j] = (uint32_t)j; /* every tile has its own vertices */
    memset(&m, 0, sizeof m);
    m.npoints = total, m.xyz = xyz;
    m.ncells = L->nsites, m.cell_type = VT_VTK_POLYGON, m.offsets = off, m.conn = conn;
    cd[ncd++] = arr("site", VT_VTK_INT32, 1, 0, L->rank);
    cd[ncd++] = arr("level", VT_VTK_INT32, 1, 0, L->lvl);
    cd[ncd++] = arr("height", VT_VTK_FLOAT64, 1, 0, L->z);
    cd[ncd++] = arr("area", VT_VTK_FLOAT64, 1, 0, area);
    if (ts->count)
        cd[ncd++] = arr("samples", VT_VTK_INT64, 1, 0, ts->count);
    if (ts->e2) {
        cd[ncd++] = arr("e2", VT_VTK_FLOAT64, 1, 0, ts->e2);
        cd[ncd++] = arr("einf", VT_VTK_FLOAT64, 1, 0, ts->einf);
    }
    m.cell_data.arrays = cd, m.cell_data.n = ncd;
    m.field_data = field_data(L, &fs);
    st = vt_vtk_write_polydata(f->tmp, &m, err, sizeof err);
    code = out_done(f, st, err);
    goto out;
nomem:
    code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
out:
    vt_voronoi_destroy(vor);
    free(xyz), free(area), free(poly), free(off), free(conn);
    return code;
}

/* ---- --grid --------------------------------------------------------------------------- */

struct raster {
    uint32_t w, h;
    double x0, y0, dx, dy; /* node (row r, column c) at x0 + c*dx, y0 - r*dy */
};

/* rec[w*h] row 0 = north; orig (may be NULL) the original samples of the same raster. */
static int write_grid(const struct level *L, const struct raster *ra, const double *rec,
                      const float *orig, struct out_file *f)
{
    struct vt_vtk_image im;
    struct vt_vtk_array pd[2];
    struct field_store fs;
    size_t n = (size_t)ra->w * ra->h, r, c;
    float *hgt, *err_ = NULL;
    char err[1024];
    int st;
    if (!(ra->dx > 0) || !(ra->dy > 0) || !isfinite(ra->dx) || !isfinite(ra->dy) ||
        !isfinite(ra->x0) || !isfinite(ra->y0))
        return vt_cli_fail(VT_EXIT_DATA, cmd,
                           "%s: cannot place the raster: spacing dx %g, dy %g, origin %g, %g "
                           "(want positive spacings)",
                           f->path, ra->dx, ra->dy, ra->x0, ra->y0);
    hgt = malloc(n * sizeof *hgt + 1);
    if (orig)
        err_ = malloc(n * sizeof *err_ + 1);
    if (!hgt || (orig && !err_)) {
        free(hgt), free(err_);
        return vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
    }
    /* vtkImageData rows go north with j: image row j is raster row h-1-j */
    for (r = 0; r < ra->h; r++)
        for (c = 0; c < ra->w; c++) {
            size_t s = r * ra->w + c, t = (ra->h - 1 - r) * ra->w + c;
            hgt[t] = (float)rec[s];
            if (orig)
                err_[t] = isnan(orig[s]) ? NAN : (float)(rec[s] - (double)orig[s]);
        }
    memset(&im, 0, sizeof im);
    im.dims[0] = ra->w, im.dims[1] = ra->h, im.dims[2] = 1;
    im.origin[0] = ra->x0, im.origin[1] = ra->y0 - (double)(ra->h - 1) * ra->dy;
    im.spacing[0] = ra->dx, im.spacing[1] = ra->dy, im.spacing[2] = 1;
    pd[0] = arr("height", VT_VTK_FLOAT32, 1, 0, hgt);
    pd[1] = arr("error", VT_VTK_FLOAT32, 1, 0, err_);
    im.point_data.arrays = pd, im.point_data.n = orig ? 2 : 1;
    im.field_data = field_data(L, &fs);
    st = vt_vtk_write_image(f->tmp, &im, err, sizeof err);
    free(hgt), free(err_);
    return out_done(f, st, err);
}

/* ---- --points ------------------------------------------------------------------------- */

/* xy[2n] positions, rec[n] the reconstruction there (NaN outside: left out), zo[n] the
 * original heights or NULL, index: write each point's number. */
static int write_points(const struct level *L, size_t n, const double *xy, const double *rec,
                        const double *zo, int index, struct out_file *f, size_t *nwritten)
{
    struct vt_vtk_mesh m;
    struct vt_vtk_array pd[3];
    struct field_store fs;
    int64_t *idx;
    double *xyz, *h, *e;
    uint32_t *conn;
    size_t k, j = 0, npd = 0;
    char err[1024];
    int st;
    xyz = malloc(3 * n * sizeof *xyz + 1);
    h = malloc(n * sizeof *h + 1);
    e = malloc(n * sizeof *e + 1);
    idx = malloc(n * sizeof *idx + 1);
    conn = malloc(n * sizeof *conn + 1);
    if (!xyz || !h || !e || !idx || !conn || n > UINT32_MAX) {
        free(xyz), free(h), free(e), free(idx), free(conn);
        return vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
    }
    for (k = 0; k < n; k++) {
        if (isnan(rec[k]))
            continue; /* outside the sites' hull */
        xyz[3 * j] = xy[2 * k], xyz[3 * j + 1] = xy[2 * k + 1], xyz[3 * j + 2] = rec[k];
        h[j] = rec[k];
        e[j] = zo ? rec[k] - zo[k] : 0;
        idx[j] = (int64_t)k;
        conn[j] = (uint32_t)j;
        j++;
    }
    memset(&m, 0, sizeof m);
    m.npoints = j, m.xyz = xyz;
    m.ncells = j, m.cell_type = VT_VTK_VERTEX, m.cell_size = 1, m.conn = conn;
    pd[npd++] = arr("height", VT_VTK_FLOAT64, 1, 0, h);
    if (zo)
        pd[npd++] = arr("error", VT_VTK_FLOAT64, 1, 0, e);
    if (index)
        pd[npd++] = arr("index", VT_VTK_INT64, 1, 0, idx);
    m.point_data.arrays = pd, m.point_data.n = npd;
    m.field_data = field_data(L, &fs);
    st = vt_vtk_write_polydata(f->tmp, &m, err, sizeof err);
    free(xyz), free(h), free(e), free(idx), free(conn);
    *nwritten = j;
    return out_done(f, st, err);
}

/* ---- the command ---------------------------------------------------------------------- */

static int vtp_or_vti(const char *opt, const char *v, const char *ext, const char **out)
{
    if (!v || !*v || !strcmp(v, "-") || !vt_cli_ends_with(v, ext))
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "%s needs a FILE%s (not stdout)", opt, ext);
    *out = v;
    return VT_EXIT_OK;
}

static int parse_args(int argc, char **argv, struct opts *o, int *done)
{
    int a, code;
    memset(o, 0, sizeof *o);
    o->level = -1;
    *done = 0;
    for (a = 1; a < argc; a++) {
        const char *s = argv[a], *v = a + 1 < argc ? argv[a + 1] : NULL;
        if (!strcmp(s, "--help") || !strcmp(s, "-h")) {
            export_usage(stdout);
            *done = 1;
            return VT_EXIT_OK;
        } else if (!strcmp(s, "--level")) {
            unsigned long long k;
            if (vt_cli_parse_size(v, 0, UINT32_MAX, &k))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--level needs a level index (0-based)");
            o->level = (long long)k;
            a++;
        } else if (!strcmp(s, "--tin") || !strcmp(s, "--tiles") || !strcmp(s, "--points")) {
            const char **dst = s[2] == 'p' ? &o->points : s[4] == 'n' ? &o->tin : &o->tiles;
            if ((code = vtp_or_vti(s, v, ".vtp", dst)) != VT_EXIT_OK)
                return code;
            a++;
        } else if (!strcmp(s, "--grid")) {
            if ((code = vtp_or_vti(s, v, ".vti", &o->grid)) != VT_EXIT_OK)
                return code;
            a++;
        } else if (!strcmp(s, "--raster")) {
            if (vt_cli_parse_wxh(v, RASTER_SIDE_MAX, &o->rw, &o->rh) || o->rw < 2 || o->rh < 2 ||
                (uint64_t)o->rw * o->rh > RASTER_NODES_MAX)
                return vt_cli_fail(
                    VT_EXIT_USAGE, cmd,
                    "--raster needs WxH with W, H >= 2 and W*H <= 2^28, e.g. 512x512");
            a++;
        } else if (!strcmp(s, "--at")) {
            if (!v || !*v)
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--at needs a POINTS.xyz file");
            o->at = v;
            a++;
        } else if (!strcmp(s, "--against")) {
            if (!v || !*v)
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--against needs the original input file");
            o->against = v;
            a++;
        } else if (!strcmp(s, "--channel")) {
            if (!v || !*v)
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--channel needs an .exr channel name");
            o->channel = v;
            a++;
        } else if (!strcmp(s, "--size")) {
            if (vt_cli_parse_wxh(v, VT_COORD_MAX, &o->sw, &o->sh))
                return vt_cli_fail(VT_EXIT_USAGE, cmd, "--size needs WxH, e.g. 336x459");
            a++;
        } else if (!strcmp(s, "--quiet") || !strcmp(s, "-q")) {
            o->quiet = 1;
        } else if (s[0] == '-' && s[1]) {
            vt_cli_fail(VT_EXIT_USAGE, cmd, "unknown option '%s'", s);
            export_usage(stderr);
            return VT_EXIT_USAGE;
        } else if (!o->input) {
            o->input = s;
        } else {
            return vt_cli_fail(VT_EXIT_USAGE, cmd, "more than one input ('%s', '%s')", o->input, s);
        }
    }
    if (!o->input) {
        vt_cli_fail(VT_EXIT_USAGE, cmd, "no input stream");
        export_usage(stderr);
        return VT_EXIT_USAGE;
    }
    if (!o->tin && !o->tiles && !o->grid && !o->points)
        return vt_cli_fail(VT_EXIT_USAGE, cmd,
                           "no output: give --tin FILE.vtp, --tiles FILE.vtp, --grid FILE.vti "
                           "or --points FILE.vtp");
    {
        const char *p[4] = { o->tin, o->tiles, o->grid, o->points };
        int i, j;
        for (i = 0; i < 4; i++)
            for (j = i + 1; j < 4; j++)
                if (p[i] && p[j] && !strcmp(p[i], p[j]))
                    return vt_cli_fail(VT_EXIT_USAGE, cmd, "two outputs name the same file %s",
                                       p[i]);
    }
    if (o->at && !o->points)
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "--at gives the positions of --points");
    if (o->rw && !o->grid)
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "--raster sets the raster of --grid");
    if ((o->sw || o->channel) && !o->against)
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "%s describes --against ORIGINAL",
                           o->sw ? "--size" : "--channel");
    if (o->against && !strcmp(o->input, "-") && !strcmp(o->against, "-"))
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "the stream and the original cannot both be stdin");
    if (o->at && !strcmp(o->at, "-") &&
        (!strcmp(o->input, "-") || (o->against && !strcmp(o->against, "-"))))
        return vt_cli_fail(VT_EXIT_USAGE, cmd, "only one input can be stdin");
    return VT_EXIT_OK;
}

/* 1 when this build has the VTK writers (vt_io_features lists "vtk"). */
static int have_vtk(void)
{
    const char *f = vt_io_features(), *p = f;
    while ((p = strstr(p, "vtk")) != NULL) {
        if ((p == f || p[-1] == ' ') && (p[3] == 0 || p[3] == ' '))
            return 1;
        p += 3;
    }
    return 0;
}

int vt_cmd_export(int argc, char **argv)
{
    struct opts o;
    struct ctx c;
    struct level L;
    struct tile_stats ts;
    struct vt_cli_original orig;
    struct vt_points at;
    struct out_file files[4];
    struct vt_stream_level lv;
    struct vt_cli_buf summary = { NULL, 0, 0 }, notes = { NULL, 0, 0 };
    vt_decoder *d = NULL;
    uint8_t *data = NULL;
    double *rec = NULL, *grid_rec = NULL, *pxy = NULL;
    size_t len = 0, done, nfiles = 0, i, noutside = 0;
    char err[1024];
    int code, st, finished, have_orig = 0;

    memset(&L, 0, sizeof L);
    memset(&ts, 0, sizeof ts);
    memset(&orig, 0, sizeof orig);
    memset(&at, 0, sizeof at);
    code = parse_args(argc, argv, &o, &finished);
    if (code != VT_EXIT_OK || finished)
        return code;
    if (!have_vtk())
        return vt_cli_fail(VT_EXIT_DATA, cmd,
                           "this build has no VTK support: install libvtk9-dev (Debian/Ubuntu) "
                           "and rebuild voroterra");
    memset(&c, 0, sizeof c);
    c.o = &o, c.target = SIZE_MAX;

    if (o.against) {
        struct vt_cli_raster_opts ro = { o.sw, o.sh, o.channel };
        if ((code = vt_cli_original_read_raster(cmd, o.against, &ro, &orig)) != VT_EXIT_OK)
            goto out;
        have_orig = 1;
        c.orig = &orig;
    }
    if (o.at && (st = vt_io_read_xyz(o.at, &at, err, sizeof err)) != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
        goto out;
    }
    if ((st = vt_cli_read_file(o.input, &data, &len, err, sizeof err)) != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", err);
        goto out;
    }
    if ((st = vt_decoder_create(NULL, &d)) != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s", vt_strerror(st));
        goto out;
    }
    if (o.level >= 0)
        vt_decoder_set_max_level(d, (size_t)o.level);
    vt_decoder_set_callback(d, on_level, &c);
    st = vt_cli_decode_bytes(d, data, len, &c.stop);
    if ((!c.checked && check_request(&c, d)) || c.code) {
        code = c.code;
        goto out;
    }
    if (vt_decoder_info(d, &L.info) != VT_OK) {
        code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: %s", o.input, vt_cli_decoder_problem(d, st));
        goto out;
    }
    /* the decoder's state is its last complete level: the requested one, or (truncated or
     * damaged stream, no --level) an earlier one */
    done = vt_decoder_levels_done(d);
    if (done == 0 || (o.level >= 0 && done <= c.target)) {
        char lt[128];
        vt_cli_levels_text(lt, sizeof lt, done, L.info.nlevels);
        if (done > 0)
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: level %zu is not available (%s): %s",
                               o.input, c.target, vt_cli_decoder_problem(d, st), lt);
        else
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: no level decodes (%s): %s", o.input,
                               vt_cli_decoder_problem(d, st), lt);
        goto out;
    }
    L.index = done - 1;
    memset(&lv, 0, sizeof lv);
    vt_decoder_level_info(d, L.index, &lv);
    if (st != VT_OK)
        vt_cli_fail(0, cmd,
                    "warning: %s: using level %zu (%zu tiles) of 0..%zu, the last complete one: %s",
                    o.input, L.index, lv.tiles, L.info.nlevels - 1, vt_cli_decoder_problem(d, st));
    if ((code = level_load(&L, d, o.input)) != VT_EXIT_OK)
        goto out;
    vt_cli_buf_printf(&summary, "voroterra export: %s: level %zu of 0..%zu, %zu tiles",
                      strcmp(o.input, "-") ? o.input : "stdin", L.index, L.info.nlevels - 1,
                      L.nsites);

    /* the reconstruction at the original samples, when they are known */
    if (have_orig) {
        size_t n = orig.grid ? (size_t)orig.g.w * orig.g.h : orig.n;
        if (!(rec = malloc(n * sizeof *rec + 1))) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
            goto out;
        }
        st = orig.grid ? vt_decoder_eval_samples(d, rec)
                       : (n ? vt_decoder_eval_points(d, n, orig.xy, rec, &noutside) : VT_OK);
        if (st != VT_OK) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: cannot evaluate level %zu at %s: %s",
                               o.input, L.index, o.against, vt_cli_decoder_problem(d, st));
            goto out;
        }
    }

    if (o.tin) {
        size_t ntri = 0;
        if ((code = out_init(&files[nfiles++], o.tin)) != VT_EXIT_OK ||
            (code = write_tin(&L, &files[nfiles - 1], &ntri)) != VT_EXIT_OK)
            goto out;
        vt_cli_buf_printf(&summary, "; TIN %zu points, %zu triangles -> %s", L.nsites, ntri, o.tin);
    }
    if (o.tiles) {
        double area = 0;
        if ((code = tile_stats(&L, d, have_orig ? &orig : NULL, rec, o.input, &ts)) != VT_EXIT_OK)
            goto out;
        if ((code = out_init(&files[nfiles++], o.tiles)) != VT_EXIT_OK ||
            (code = write_tiles(&L, &ts, &files[nfiles - 1], &area)) != VT_EXIT_OK)
            goto out;
        vt_cli_buf_printf(&summary, "; %zu tiles (area %.6g) -> %s", L.nsites, area, o.tiles);
        if (!have_orig)
            vt_cli_buf_printf(&notes,
                              "voroterra export: note: tile residuals (e2, einf)%s need --against "
                              "ORIGINAL; %s has "
                              "site, level, height, area%s\n",
                              L.info.kind == VT_STREAM_GRID ? "" : " and sample counts", o.tiles,
                              L.info.kind == VT_STREAM_GRID ? ", samples" : "");
    }
    if (o.grid) {
        struct raster ra;
        const float *og = NULL;
        size_t n;
        if (o.rw) {
            ra.w = (uint32_t)o.rw, ra.h = (uint32_t)o.rh;
            if (L.info.kind == VT_STREAM_GRID) {
                ra.x0 = L.info.geo.x0, ra.y0 = L.info.geo.y0;
                ra.dx = L.info.geo.dx * (double)(L.info.width - 1) / (double)(ra.w - 1);
                ra.dy = L.info.geo.dy * (double)(L.info.height - 1) / (double)(ra.h - 1);
            } else {
                double xmin, xmax, ymin, ymax;
                lattice_to_input(&L, L.info.bbox[0], L.info.bbox[1], &xmin, &ymin);
                lattice_to_input(&L, L.info.bbox[2], L.info.bbox[3], &xmax, &ymax);
                ra.x0 = xmin, ra.y0 = ymax;
                ra.dx = (xmax - xmin) / (double)(ra.w - 1);
                ra.dy = (ymax - ymin) / (double)(ra.h - 1);
            }
        } else {
            ra.w = L.info.width, ra.h = L.info.height;
            ra.x0 = L.info.geo.x0, ra.y0 = L.info.geo.y0;
            ra.dx = L.info.geo.dx, ra.dy = L.info.geo.dy;
        }
        n = (size_t)ra.w * ra.h;
        if (!o.rw && have_orig) {
            grid_rec = rec, og = orig.g.z; /* the same samples: reuse */
        } else {
            size_t nout = 0;
            if (!(grid_rec = malloc(n * sizeof *grid_rec + 1))) {
                code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
                goto out;
            }
            st = o.rw ? vt_decoder_eval_raster(d, ra.w, ra.h, grid_rec, &nout)
                      : vt_decoder_eval_samples(d, grid_rec);
            if (st != VT_OK) {
                code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: cannot evaluate level %zu: %s", o.input,
                                   L.index, vt_cli_decoder_problem(d, st));
                goto out;
            }
            if (nout)
                vt_cli_buf_printf(
                    &notes,
                    "voroterra export: note: %zu of %zu raster nodes lie outside the sites' hull "
                    "(NaN)\n",
                    nout, n);
            if (have_orig)
                vt_cli_buf_printf(&notes,
                                  "voroterra export: note: %s has no error array: it needs the "
                                  "original's own samples "
                                  "(no --raster)\n",
                                  o.grid);
        }
        if ((code = out_init(&files[nfiles++], o.grid)) != VT_EXIT_OK ||
            (code = write_grid(&L, &ra, grid_rec, og, &files[nfiles - 1])) != VT_EXIT_OK)
            goto out;
        vt_cli_buf_printf(&summary, "; grid %ux%u -> %s", ra.w, ra.h, o.grid);
    }
    if (o.points) {
        size_t n, nw = 0, nout = 0;
        double *pz;
        if (o.at) {
            n = at.n;
            pxy = malloc(2 * n * sizeof *pxy + 1);
            pz = malloc(n * sizeof *pz + 1);
            if (!pxy || !pz) {
                free(pz);
                code = vt_cli_fail(VT_EXIT_DATA, cmd, "out of memory");
                goto out;
            }
            for (i = 0; i < n; i++)
                pxy[2 * i] = at.x[i], pxy[2 * i + 1] = at.y[i];
            st = n ? vt_decoder_eval_points(d, n, pxy, pz, &nout) : VT_OK;
            if (st != VT_OK) {
                free(pz);
                code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: cannot evaluate at these points: %s",
                                   o.at, vt_strerror(st));
                goto out;
            }
            code = out_init(&files[nfiles++], o.points);
            if (code == VT_EXIT_OK)
                code = write_points(&L, n, pxy, pz, NULL, 1, &files[nfiles - 1], &nw);
            free(pz);
            if (code != VT_EXIT_OK)
                goto out;
            if (nout)
                vt_cli_buf_printf(&notes,
                                  "voroterra export: note: %s: %zu of %zu points lie outside the "
                                  "sites' hull, left out\n",
                                  o.at, nout, n);
        } else {
            if ((code = out_init(&files[nfiles++], o.points)) != VT_EXIT_OK ||
                (code = write_points(&L, orig.n, orig.xy, rec, orig.z, 0, &files[nfiles - 1],
                                     &nw)) != VT_EXIT_OK)
                goto out;
        }
        vt_cli_buf_printf(&summary, "; %zu points -> %s", nw, o.points);
    }
    if (have_orig && !orig.grid) {
        if (orig.nonfinite)
            vt_cli_buf_printf(
                &notes,
                "voroterra export: note: %s: skipped %zu point(s) with a non-finite z (no-data)\n",
                o.against, orig.nonfinite);
        if (orig.merged)
            vt_cli_buf_printf(&notes,
                              "voroterra export: note: %s: skipped %zu point(s) that share a "
                              "lattice position with an "
                              "earlier point (as the encoder did)\n",
                              o.against, orig.merged);
        if (noutside)
            vt_cli_buf_printf(&notes,
                              "voroterra export: note: %s: %zu point(s) lie outside the stream's "
                              "hull, left out\n",
                              o.against, noutside);
    }

    /* every file complete: into place together */
    for (i = 0; i < nfiles; i++)
        if (rename(files[i].tmp, files[i].path) != 0) {
            code = vt_cli_fail(VT_EXIT_DATA, cmd, "%s: cannot write: %s", files[i].path,
                               strerror(errno));
            goto out;
        } else {
            files[i].written = 0;
        }
    if (notes.p)
        fputs(notes.p, stderr);
    if (!o.quiet && summary.p)
        fprintf(stderr, "%s\n", summary.p);
out:
    for (i = 0; i < nfiles; i++) {
        if (files[i].written)
            remove(files[i].tmp);
        free(files[i].tmp);
    }
    if (grid_rec != rec)
        free(grid_rec);
    free(rec), free(pxy), free(data);
    stats_free(&ts);
    level_free(&L);
    vt_cli_original_free(&orig);
    vt_io_points_free(&at);
    vt_cli_buf_free(&summary), vt_cli_buf_free(&notes);
    vt_decoder_destroy(d);
    return code;
}
