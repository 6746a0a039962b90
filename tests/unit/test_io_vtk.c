/*
 * test_io_vtk.c - the VTK writers of voroterra/vtk.h: every kind of data set they can
 * write (a tetrahedral + hexahedral unstructured grid, polydata with interleaved cell
 * kinds, an image with point, cell and field arrays), and every rejected description
 * (bad indices, wrong cell sizes, types polydata cannot hold, array problems, image
 * geometry, an unwritable folder) with no file and no temporary left behind.
 *
 * test_io_vtk DIR leaves the good files in DIR for tests/cli/vtk_check.py, which reads
 * them back with VTK's own readers and checks every value written here; without DIR
 * they go to a temporary folder that is removed.  In a build without VTK the writers
 * must fail with VT_E_UNSUPPORTED and name libvtk9-dev.
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <unistd.h>

#include "voroterra/io.h"
#include "voroterra/vtk.h"
#include "test_util.h"

static char dir[4096];

static int have_vtk(void)
{
    return strstr(vt_io_features(), "vtk") != NULL;
}

/* Number of entries in dir other than . and .. */
static int dir_entries(void)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    int n = 0;
    if (!d)
        return -1;
    while ((e = readdir(d)) != NULL)
        n += strcmp(e->d_name, ".") && strcmp(e->d_name, "..");
    closedir(d);
    return n;
}

static const char *path_of(const char *name)
{
    static char p[8192];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return p;
}

static struct vt_vtk_array array(const char *name, int type, uint32_t ncomp, size_t nt,
                                 const void *data)
{
    struct vt_vtk_array a;
    a.name = name, a.type = type, a.ncomp = ncomp, a.ntuples = nt, a.data = data;
    return a;
}

/* ---- the unit cube as 6 positively oriented tetrahedra and 1 hexahedron ---------- */

static double cube[8 * 3];
static uint32_t ug_conn[6 * 4 + 8];
static size_t ug_off[8];
static uint8_t ug_types[7];
static int32_t ug_id[7];
static double ug_vec[8 * 3];

static double orient3(const double *a, const double *b, const double *c, const double *d)
{
    double u[3], v[3], w[3];
    int k;
    for (k = 0; k < 3; k++)
        u[k] = b[k] - a[k], v[k] = c[k] - a[k], w[k] = d[k] - a[k];
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
           u[2] * (v[0] * w[1] - v[1] * w[0]);
}

static void build_cube(struct vt_vtk_mesh *m)
{
    /* Kuhn's triangulation of the cube along the diagonal 0-7 (point i = x + 2y + 4z) */
    static const uint32_t tet[6][4] = { { 0, 1, 3, 7 }, { 0, 1, 5, 7 }, { 0, 2, 3, 7 },
                                        { 0, 2, 6, 7 }, { 0, 4, 5, 7 }, { 0, 4, 6, 7 } };
    static const uint32_t hex[8] = { 0, 1, 3, 2, 4, 5, 7, 6 };
    size_t i, k;
    for (i = 0; i < 8; i++) {
        cube[3 * i] = (double)(i & 1), cube[3 * i + 1] = (double)(i >> 1 & 1);
        cube[3 * i + 2] = (double)(i >> 2 & 1);
        ug_vec[3 * i] = (double)i, ug_vec[3 * i + 1] = -(double)i, ug_vec[3 * i + 2] = 0.5;
    }
    for (i = 0; i < 6; i++) {
        for (k = 0; k < 4; k++)
            ug_conn[4 * i + k] = tet[i][k];
        if (orient3(&cube[3 * tet[i][0]], &cube[3 * tet[i][1]], &cube[3 * tet[i][2]],
                    &cube[3 * tet[i][3]]) < 0) {
            uint32_t s = ug_conn[4 * i + 2];
            ug_conn[4 * i + 2] = ug_conn[4 * i + 3], ug_conn[4 * i + 3] = s;
        }
        ug_off[i] = 4 * i, ug_types[i] = VT_VTK_TETRA, ug_id[i] = (int32_t)i;
    }
    for (k = 0; k < 8; k++)
        ug_conn[24 + k] = hex[k];
    ug_off[6] = 24, ug_off[7] = 32, ug_types[6] = VT_VTK_HEXAHEDRON, ug_id[6] = 6;
    memset(m, 0, sizeof *m);
    m->npoints = 8, m->xyz = cube;
    m->ncells = 7, m->types = ug_types, m->offsets = ug_off, m->conn = ug_conn;
}

static void test_unstructured(void)
{
    struct vt_vtk_mesh m;
    struct vt_vtk_array pd[1], cd[1], fd[1];
    static const double mass[2] = { 1.5, -2.25 };
    char err[1024];
    int r;
    build_cube(&m);
    pd[0] = array("velocity", VT_VTK_FLOAT64, 3, 0, ug_vec);
    cd[0] = array("id", VT_VTK_INT32, 1, 0, ug_id);
    fd[0] = array("mass", VT_VTK_FLOAT64, 1, 2, mass);
    m.point_data.arrays = pd, m.point_data.n = 1;
    m.cell_data.arrays = cd, m.cell_data.n = 1;
    m.field_data.arrays = fd, m.field_data.n = 1;
    r = vt_vtk_write_unstructured(path_of("cube.vtu"), &m, err, sizeof err);
    CHECK(r == VT_OK, "cube.vtu: %s", err);
    /* tetrahedra only, fixed size: no offsets or types needed */
    m.ncells = 6, m.types = NULL, m.cell_type = VT_VTK_TETRA, m.offsets = NULL, m.cell_size = 4;
    m.cell_data.n = 0;
    r = vt_vtk_write_unstructured(path_of("tets.vtu"), &m, err, sizeof err);
    CHECK(r == VT_OK, "tets.vtu: %s", err);
}

/* ---- polydata with interleaved cell kinds ----------------------------------------- */

static void test_polydata(void)
{
    /* cells in this order: triangle, vertex, line, quad, pentagon, strip, vertex */
    static const double xyz[] = { 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5, 1.5, 0, 2, 0.5, 0 };
    static const uint8_t types[7] = { VT_VTK_TRIANGLE, VT_VTK_VERTEX,  VT_VTK_LINE,
                                      VT_VTK_QUAD,     VT_VTK_POLYGON, VT_VTK_TRIANGLE_STRIP,
                                      VT_VTK_VERTEX };
    static const size_t off[8] = { 0, 3, 4, 6, 10, 15, 19, 20 };
    static const uint32_t conn[20] = { 0, 1, 2, 3, 0, 3, 0, 1, 2, 3, 0, 1, 5, 2, 4, 0, 1, 3, 2, 5 };
    static const int32_t order[7] = { 0, 1, 2, 3, 4, 5, 6 };
    static const float temp[6] = { 10, 11, 12, 13, 14, 15 };
    static const int64_t big[7] = { (int64_t)1 << 40, -1, 2, 3, 4, 5, 6 };
    struct vt_vtk_mesh m;
    struct vt_vtk_array pd[1], cd[2];
    char err[1024];
    int r;
    memset(&m, 0, sizeof m);
    m.npoints = 6, m.xyz = xyz;
    m.ncells = 7, m.types = types, m.offsets = off, m.conn = conn;
    pd[0] = array("temp", VT_VTK_FLOAT32, 1, 0, temp);
    cd[0] = array("order", VT_VTK_INT32, 1, 0, order);
    cd[1] = array("big", VT_VTK_INT64, 1, 0, big);
    m.point_data.arrays = pd, m.point_data.n = 1;
    m.cell_data.arrays = cd, m.cell_data.n = 2;
    r = vt_vtk_write_polydata(path_of("mixed.vtp"), &m, err, sizeof err);
    CHECK(r == VT_OK, "mixed.vtp: %s", err);
}

/* ---- image data ------------------------------------------------------------------ */

static void test_image(void)
{
    struct vt_vtk_image im;
    struct vt_vtk_array pd[1], cd[1], fd[1];
    float h[12];
    uint8_t c[6];
    static const int32_t note[6] = { 1, 2, 3, 4, 5, 6 };
    char err[1024];
    int i, j, r;
    for (j = 0; j < 3; j++)
        for (i = 0; i < 4; i++)
            h[i + 4 * j] = (float)(i + 10 * j) + 0.25f;
    for (i = 0; i < 6; i++)
        c[i] = (uint8_t)(200 + i);
    memset(&im, 0, sizeof im);
    im.dims[0] = 4, im.dims[1] = 3, im.dims[2] = 1;
    im.origin[0] = 10, im.origin[1] = 20, im.origin[2] = 0;
    im.spacing[0] = 0.5, im.spacing[1] = 2, im.spacing[2] = 1;
    pd[0] = array("h", VT_VTK_FLOAT32, 1, 0, h);
    cd[0] = array("c", VT_VTK_UINT8, 1, 0, c);
    fd[0] = array("note", VT_VTK_INT32, 3, 2, note);
    im.point_data.arrays = pd, im.point_data.n = 1;
    im.cell_data.arrays = cd, im.cell_data.n = 1;
    im.field_data.arrays = fd, im.field_data.n = 1;
    r = vt_vtk_write_image(path_of("image.vti"), &im, err, sizeof err);
    CHECK(r == VT_OK, "image.vti: %s", err);

    /* geometry the writer refuses */
    im.spacing[1] = -2;
    r = vt_vtk_write_image(path_of("bad.vti"), &im, err, sizeof err);
    CHECK(r == VT_E_INVALID, "negative spacing: %s", vt_strerror(r));
    im.spacing[1] = 2, im.dims[2] = 0;
    r = vt_vtk_write_image(path_of("bad.vti"), &im, err, sizeof err);
    CHECK(r == VT_E_INVALID, "zero dimension: %s", vt_strerror(r));
    im.dims[2] = 1, im.origin[0] = NAN;
    r = vt_vtk_write_image(path_of("bad.vti"), &im, err, sizeof err);
    CHECK(r == VT_E_INVALID, "NaN origin: %s", vt_strerror(r));
    im.origin[0] = 10, pd[0].data = NULL;
    r = vt_vtk_write_image(path_of("bad.vti"), &im, err, sizeof err);
    CHECK(r == VT_E_INVALID, "array without data: %s", vt_strerror(r));
    CHECK(access(path_of("bad.vti"), F_OK) != 0, "a rejected image left a file");
}

/* ---- rejected meshes --------------------------------------------------------------- */

static void expect_invalid(const char *what, const struct vt_vtk_mesh *m, int poly)
{
    char err[1024] = "";
    int r = poly ? vt_vtk_write_polydata(path_of("bad.vtp"), m, err, sizeof err)
                 : vt_vtk_write_unstructured(path_of("bad.vtu"), m, err, sizeof err);
    CHECK(r == VT_E_INVALID, "%s: %s (%s)", what, vt_strerror(r), err);
    CHECK(strstr(err, "bad.vt") != NULL && !strchr(err, '\n'), "%s: message '%s'", what, err);
}

static void test_rejected(void)
{
    struct vt_vtk_mesh m;
    struct vt_vtk_array a[2];
    uint32_t saved;
    char err[1024];
    int before = dir_entries(), r;
    static const int32_t v[8] = { 0 };

    build_cube(&m);
    saved = ug_conn[5];
    ug_conn[5] = 8; /* a point that does not exist */
    expect_invalid("point index out of range", &m, 0);
    ug_conn[5] = saved;
    expect_invalid("tetrahedra in polydata", &m, 1);
    ug_off[1] = 3; /* a tetrahedron of 3 points */
    expect_invalid("wrong cell size", &m, 0);
    ug_off[1] = 4, ug_types[0] = 99;
    expect_invalid("unknown cell type", &m, 0);
    ug_types[0] = VT_VTK_TETRA, ug_off[2] = 2;
    expect_invalid("decreasing offsets", &m, 0);
    ug_off[2] = 8;
    a[0] = array("x", VT_VTK_INT32, 1, 0, v);
    a[1] = array("x", VT_VTK_INT32, 1, 0, v);
    m.point_data.arrays = a, m.point_data.n = 2;
    expect_invalid("two arrays of one name", &m, 0);
    a[1].name = "";
    expect_invalid("an array without a name", &m, 0);
    a[1].name = "y", a[1].ncomp = 0;
    expect_invalid("zero components", &m, 0);
    a[1].ncomp = 1, a[1].type = 42;
    expect_invalid("unknown element type", &m, 0);
    m.point_data.n = 0;
    m.xyz = NULL;
    expect_invalid("points without coordinates", &m, 0);
    m.xyz = cube;
    CHECK(dir_entries() == before, "rejected meshes left files (%d entries, %d before)",
          dir_entries(), before);

    /* a folder that does not exist: an I/O error naming the file, nothing written */
    r = vt_vtk_write_unstructured(path_of("missing/cube.vtu"), &m, err, sizeof err);
    CHECK(r == VT_E_IO, "missing folder: %s", vt_strerror(r));
    CHECK(!strncmp(err, path_of("missing/cube.vtu"), strlen(path_of("missing/cube.vtu"))) &&
              strstr(err, "cannot create") && !strchr(err, '\n'),
          "missing folder: message '%s'", err);
    CHECK(dir_entries() == before, "a failed write left files");
}

static void test_unsupported(void)
{
    struct vt_vtk_mesh m;
    struct vt_vtk_image im;
    char err[1024];
    memset(&m, 0, sizeof m);
    memset(&im, 0, sizeof im);
    CHECK(vt_vtk_write_polydata(path_of("x.vtp"), &m, err, sizeof err) == VT_E_UNSUPPORTED,
          "polydata without VTK");
    CHECK(strstr(err, "libvtk9-dev") != NULL, "message '%s'", err);
    CHECK(vt_vtk_write_unstructured(path_of("x.vtu"), &m, err, sizeof err) == VT_E_UNSUPPORTED,
          "unstructured without VTK");
    CHECK(vt_vtk_write_image(path_of("x.vti"), &im, err, sizeof err) == VT_E_UNSUPPORTED,
          "image without VTK");
    CHECK(dir_entries() == 0, "files written without VTK");
}

static int remove_dir(void)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    if (!d)
        return -1;
    while ((e = readdir(d)) != NULL)
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            remove(path_of(e->d_name));
    closedir(d);
    return rmdir(dir);
}

int main(int argc, char **argv)
{
    int keep = argc > 1;
    if (keep) {
        snprintf(dir, sizeof dir, "%s", argv[1]);
    } else {
        const char *t = getenv("TMPDIR");
        snprintf(dir, sizeof dir, "%s/test_io_vtk.XXXXXX", t && *t ? t : "/tmp");
        if (!mkdtemp(dir)) {
            perror("mkdtemp");
            return 1;
        }
    }
    if (have_vtk()) {
        test_unstructured();
        test_polydata();
        test_image();
        test_rejected();
        CHECK(dir_entries() == 4, "%d files in %s, want 4 (no temporaries)", dir_entries(), dir);
    } else {
        test_unsupported();
    }
    if (!keep)
        remove_dir();
    return t_report("test_io_vtk");
}
