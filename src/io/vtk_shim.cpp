/*
 * vtk_shim.cpp - the C interface of voroterra/vtk.h over VTK's XML writers.
 *
 * One of the two C++ files of the project (ARCHITECTURE.md): small, and nothing
 * escapes it - every entry point validates the caller's description in plain C++
 * first (so a bad index is VT_E_INVALID, never a VTK crash), builds the VTK objects,
 * and catches every exception.  VTK reports its own errors through vtkOutputWindow,
 * which would print them on stderr; an ErrorEvent/WarningEvent observer on the writer
 * keeps them instead, and the first one becomes the detail of the one-line message.
 *
 * Files are written to PATH.tmp.PID (created first with fopen, which gives an honest
 * errno for an unwritable folder), then renamed onto PATH: readers never see a partial
 * file, and a failed write leaves nothing behind.
 */
#include "voroterra/vtk.h"

#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <limits>
#include <new>
#include <string>
#include <vector>

#include <unistd.h>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkErrorCode.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkTypeFloat32Array.h>
#include <vtkTypeFloat64Array.h>
#include <vtkTypeInt32Array.h>
#include <vtkTypeInt64Array.h>
#include <vtkTypeUInt8Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>
#include <vtkXMLWriter.h>

namespace
{

int fail(char *err, size_t cap, int code, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

int fail(char *err, size_t cap, int code, const char *fmt, ...)
{
    if (err && cap) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, cap, fmt, ap);
        va_end(ap);
    }
    return code;
}

const vtkIdType ID_MAX = std::numeric_limits<vtkIdType>::max();

size_t type_size(int type)
{
    switch (type) {
    case VT_VTK_FLOAT32: return 4;
    case VT_VTK_FLOAT64: return 8;
    case VT_VTK_INT32: return 4;
    case VT_VTK_INT64: return 8;
    case VT_VTK_UINT8: return 1;
    default: return 0;
    }
}

/* Points a cell of this type needs: exactly `fixed`, or at least `min` when fixed is 0.
 * group: the vtkPolyData cell array that holds the type (0 verts, 1 lines, 2 polys,
 * 3 strips), -1 when polydata cannot hold it.  false for an unknown type. */
bool cell_shape(int type, uint32_t *fixed, uint32_t *min, int *group)
{
    static const struct {
        uint32_t fixed, min;
        int group;
    } t[] = {
        { 0, 0, -1 }, /* 0: VTK_EMPTY_CELL, not accepted */
        { 1, 1, 0 },  /* vertex */
        { 0, 1, 0 },  /* poly-vertex */
        { 2, 2, 1 },  /* line */
        { 0, 2, 1 },  /* poly-line */
        { 3, 3, 2 },  /* triangle */
        { 0, 3, 3 },  /* triangle strip */
        { 0, 3, 2 },  /* polygon */
        { 4, 4, -1 }, /* pixel */
        { 4, 4, 2 },  /* quad */
        { 4, 4, -1 }, /* tetra */
        { 8, 8, -1 }, /* voxel */
        { 8, 8, -1 }, /* hexahedron */
        { 6, 6, -1 }, /* wedge */
        { 5, 5, -1 }, /* pyramid */
    };
    if (type < VT_VTK_VERTEX || type > VT_VTK_PYRAMID)
        return false;
    *fixed = t[type].fixed, *min = t[type].min, *group = t[type].group;
    return true;
}

/* Validate an attribute set whose arrays hold `ntuples` tuples each (field data:
 * ntuples = SIZE_MAX, each array says its own). */
int check_attributes(const char *path, const vt_vtk_attributes &a, size_t ntuples, const char *what,
                     char *err, size_t cap)
{
    if (a.n && !a.arrays)
        return fail(err, cap, VT_E_INVALID, "%s: %s: %zu arrays but no array list", path, what,
                    a.n);
    for (size_t i = 0; i < a.n; i++) {
        const vt_vtk_array &x = a.arrays[i];
        size_t nt = ntuples == SIZE_MAX ? x.ntuples : ntuples, es = type_size(x.type);
        if (!x.name || !*x.name)
            return fail(err, cap, VT_E_INVALID, "%s: %s array %zu has no name", path, what, i);
        if (!es)
            return fail(err, cap, VT_E_INVALID, "%s: %s array '%s': unknown element type %d", path,
                        what, x.name, x.type);
        if (x.ncomp < 1 || x.ncomp > VT_VTK_MAX_COMPONENTS)
            return fail(err, cap, VT_E_INVALID, "%s: %s array '%s': %u components (want 1..%d)",
                        path, what, x.name, x.ncomp, VT_VTK_MAX_COMPONENTS);
        if (nt > (size_t)ID_MAX / x.ncomp || nt * x.ncomp > SIZE_MAX / es)
            return fail(err, cap, VT_E_INVALID, "%s: %s array '%s': too many values", path, what,
                        x.name);
        if (nt && !x.data)
            return fail(err, cap, VT_E_INVALID, "%s: %s array '%s' has no data", path, what,
                        x.name);
        for (size_t j = 0; j < i; j++)
            if (!strcmp(a.arrays[j].name, x.name))
                return fail(err, cap, VT_E_INVALID, "%s: two %s arrays are named '%s'", path, what,
                            x.name);
    }
    return VT_OK;
}

/* Validate points and cells; *conn_len = the number of connectivity entries. */
int check_mesh(const char *path, const vt_vtk_mesh *m, bool poly, size_t *conn_len, char *err,
               size_t cap)
{
    if (!m)
        return fail(err, cap, VT_E_INVALID, "%s: no data set given", path);
    if (m->npoints > (size_t)ID_MAX / 3 || m->npoints > (size_t)UINT32_MAX + 1)
        return fail(err, cap, VT_E_INVALID, "%s: %zu points is too many", path, m->npoints);
    if (m->npoints && !m->xyz)
        return fail(err, cap, VT_E_INVALID, "%s: %zu points but no coordinates", path, m->npoints);
    if (m->ncells > (size_t)ID_MAX - 1)
        return fail(err, cap, VT_E_INVALID, "%s: %zu cells is too many", path, m->ncells);
    size_t len;
    if (m->offsets) {
        if (m->offsets[0] != 0)
            return fail(err, cap, VT_E_INVALID, "%s: cell offsets do not start at 0", path);
        len = m->offsets[m->ncells];
    } else {
        if (m->ncells && m->cell_size == 0)
            return fail(err, cap, VT_E_INVALID, "%s: no cell offsets and a cell size of 0", path);
        if (m->cell_size && m->ncells > SIZE_MAX / m->cell_size)
            return fail(err, cap, VT_E_INVALID, "%s: too many cell points", path);
        len = m->ncells * m->cell_size;
    }
    if (len > (size_t)ID_MAX)
        return fail(err, cap, VT_E_INVALID, "%s: too many cell points", path);
    if (len && !m->conn)
        return fail(err, cap, VT_E_INVALID, "%s: cells but no connectivity", path);
    for (size_t i = 0; i < m->ncells; i++) {
        int type = m->types ? m->types[i] : m->cell_type;
        uint32_t fixed, min;
        int group;
        size_t a = m->offsets ? m->offsets[i] : i * m->cell_size;
        size_t b = m->offsets ? m->offsets[i + 1] : a + m->cell_size;
        if (!cell_shape(type, &fixed, &min, &group))
            return fail(err, cap, VT_E_INVALID, "%s: cell %zu has an unknown type %d", path, i,
                        type);
        if (poly && group < 0)
            return fail(err, cap, VT_E_INVALID,
                        "%s: cell %zu: type %d cannot be stored in polydata (use an "
                        "unstructured grid)",
                        path, i, type);
        if (b < a || b > len)
            return fail(err, cap, VT_E_INVALID, "%s: cell offsets decrease or overrun at cell %zu",
                        path, i);
        if ((fixed && b - a != fixed) || b - a < min)
            return fail(err, cap, VT_E_INVALID, "%s: cell %zu (type %d) has %zu points", path, i,
                        type, b - a);
        for (size_t k = a; k < b; k++)
            if (m->conn[k] >= m->npoints)
                return fail(err, cap, VT_E_INVALID,
                            "%s: cell %zu uses point %u, but there are %zu points", path, i,
                            m->conn[k], m->npoints);
    }
    int r;
    if ((r = check_attributes(path, m->point_data, m->npoints, "point", err, cap)) != VT_OK ||
        (r = check_attributes(path, m->cell_data, m->ncells, "cell", err, cap)) != VT_OK ||
        (r = check_attributes(path, m->field_data, SIZE_MAX, "field", err, cap)) != VT_OK)
        return r;
    *conn_len = len;
    return VT_OK;
}

vtkSmartPointer<vtkDataArray> new_array(int type)
{
    switch (type) {
    case VT_VTK_FLOAT32: return vtkSmartPointer<vtkTypeFloat32Array>::New();
    case VT_VTK_FLOAT64: return vtkSmartPointer<vtkTypeFloat64Array>::New();
    case VT_VTK_INT32: return vtkSmartPointer<vtkTypeInt32Array>::New();
    case VT_VTK_INT64: return vtkSmartPointer<vtkTypeInt64Array>::New();
    default: return vtkSmartPointer<vtkTypeUInt8Array>::New();
    }
}

/* Copy an attribute set into VTK arrays; tuple i goes to perm[i] when perm is given. */
void add_arrays(vtkFieldData *fd, const vt_vtk_attributes &a, size_t ntuples,
                const std::vector<size_t> *perm)
{
    for (size_t i = 0; i < a.n; i++) {
        const vt_vtk_array &x = a.arrays[i];
        size_t nt = ntuples == SIZE_MAX ? x.ntuples : ntuples;
        size_t tuple = x.ncomp * type_size(x.type);
        vtkSmartPointer<vtkDataArray> arr = new_array(x.type);
        arr->SetName(x.name);
        arr->SetNumberOfComponents((int)x.ncomp);
        arr->SetNumberOfTuples((vtkIdType)nt);
        if (nt) {
            char *dst = static_cast<char *>(arr->GetVoidPointer(0));
            const char *src = static_cast<const char *>(x.data);
            if (perm)
                for (size_t t = 0; t < nt; t++)
                    memcpy(dst + (*perm)[t] * tuple, src + t * tuple, tuple);
            else
                memcpy(dst, src, nt * tuple);
        }
        fd->AddArray(arr);
    }
}

vtkSmartPointer<vtkPoints> make_points(const vt_vtk_mesh *m)
{
    vtkSmartPointer<vtkPoints> p = vtkSmartPointer<vtkPoints>::New();
    p->SetDataTypeToDouble();
    p->SetNumberOfPoints((vtkIdType)m->npoints);
    if (m->npoints)
        memcpy(p->GetData()->GetVoidPointer(0), m->xyz, 3 * m->npoints * sizeof(double));
    return p;
}

/* A cell array from the cells `ids` of the mesh (all cells when ids is NULL). */
vtkSmartPointer<vtkCellArray> make_cells(const vt_vtk_mesh *m, const std::vector<size_t> *ids)
{
    size_t n = ids ? ids->size() : m->ncells, total = 0;
    vtkNew<vtkIdTypeArray> off, conn;
    off->SetNumberOfTuples((vtkIdType)n + 1);
    for (size_t j = 0; j < n; j++) {
        size_t i = ids ? (*ids)[j] : j;
        total += m->offsets ? m->offsets[i + 1] - m->offsets[i] : m->cell_size;
    }
    conn->SetNumberOfTuples((vtkIdType)total);
    vtkIdType *o = off->GetPointer(0), *c = conn->GetPointer(0);
    size_t pos = 0;
    for (size_t j = 0; j < n; j++) {
        size_t i = ids ? (*ids)[j] : j;
        size_t a = m->offsets ? m->offsets[i] : i * m->cell_size;
        size_t b = m->offsets ? m->offsets[i + 1] : a + m->cell_size;
        o[j] = (vtkIdType)pos;
        for (size_t k = a; k < b; k++)
            c[pos++] = (vtkIdType)m->conn[k];
    }
    o[n] = (vtkIdType)pos;
    vtkSmartPointer<vtkCellArray> cells = vtkSmartPointer<vtkCellArray>::New();
    cells->SetData(off, conn);
    return cells;
}

/* Keeps VTK's error and warning messages off stderr; remembers the first error. */
class Catcher : public vtkCommand
{
  public:
    static Catcher *New() { return new Catcher; }
    void Execute(vtkObject *, unsigned long event, void *data) override
    {
        if (event != vtkCommand::ErrorEvent || !first.empty() || !data)
            return;
        /* "vtkXMLPolyDataWriter (0x...): message\n..." -> "message" */
        std::string s(static_cast<const char *>(data));
        size_t p = s.find("): ");
        if (p != std::string::npos)
            s = s.substr(p + 3);
        p = s.find('\n');
        if (p != std::string::npos)
            s = s.substr(0, p);
        first = s;
    }
    std::string first;
};

/* Removes the temporary unless the write went through. */
struct TempFile {
    std::string path;
    bool keep = false;
    ~TempFile()
    {
        if (!keep && !path.empty())
            std::remove(path.c_str());
    }
};

/* vtkErrorCode's text, without linking vtkCommonMisc for it. */
const char *error_text(unsigned long code)
{
    switch (code) {
    case vtkErrorCode::NoError: return "the VTK writer failed";
    case vtkErrorCode::CannotOpenFileError: return "cannot open the file";
    case vtkErrorCode::OutOfDiskSpaceError: return "no space left on the device";
    case vtkErrorCode::NoFileNameError: return "no file name";
    default: return "VTK could not write the file";
    }
}

int write_with(vtkXMLWriter *w, vtkDataObject *data, const char *path, char *err, size_t cap)
{
    TempFile tmp;
    tmp.path = std::string(path) + ".tmp." + std::to_string((long)getpid());
    FILE *f = std::fopen(tmp.path.c_str(), "wb");
    if (!f) {
        tmp.path.clear(); /* nothing to remove */
        return fail(err, cap, VT_E_IO, "%s: cannot create: %s", path, strerror(errno));
    }
    std::fclose(f);

    vtkNew<Catcher> catcher;
    w->AddObserver(vtkCommand::ErrorEvent, catcher);
    w->AddObserver(vtkCommand::WarningEvent, catcher);
    w->SetInputDataObject(data);
    w->SetFileName(tmp.path.c_str());
    w->SetDataModeToAppended();
    w->EncodeAppendedDataOff();
    w->SetCompressorTypeToZLib();
    w->SetHeaderTypeToUInt64();
    int ok = w->Write();
    unsigned long code = w->GetErrorCode();
    if (ok != 1 || code != vtkErrorCode::NoError) {
        const char *what = error_text(code);
        if (!catcher->first.empty())
            return fail(err, cap, VT_E_IO, "%s: write error: %s (%s)", path, what,
                        catcher->first.c_str());
        return fail(err, cap, VT_E_IO, "%s: write error: %s", path, what);
    }
    if (std::rename(tmp.path.c_str(), path) != 0)
        return fail(err, cap, VT_E_IO, "%s: cannot write: %s", path, strerror(errno));
    tmp.keep = true;
    return VT_OK;
}

int write_mesh(const char *path, const vt_vtk_mesh *m, bool poly, char *err, size_t cap)
{
    size_t len = 0;
    int r;
    if (!path || !*path)
        return fail(err, cap, VT_E_INVALID, "no output path given");
    if ((r = check_mesh(path, m, poly, &len, err, cap)) != VT_OK)
        return r;
    if (poly) {
        /* group the cells as vtkPolyData stores them, stably; perm[i] = cell i's place */
        std::vector<size_t> group[4], perm(m->ncells);
        for (size_t i = 0; i < m->ncells; i++) {
            uint32_t fixed = 0, min = 0;
            int g = 0;
            cell_shape(m->types ? m->types[i] : m->cell_type, &fixed, &min, &g);
            group[g].push_back(i);
        }
        size_t base = 0;
        for (auto &g : group) {
            for (size_t j = 0; j < g.size(); j++)
                perm[g[j]] = base + j;
            base += g.size();
        }
        vtkNew<vtkPolyData> pd;
        pd->SetPoints(make_points(m));
        if (!group[0].empty())
            pd->SetVerts(make_cells(m, &group[0]));
        if (!group[1].empty())
            pd->SetLines(make_cells(m, &group[1]));
        if (!group[2].empty())
            pd->SetPolys(make_cells(m, &group[2]));
        if (!group[3].empty())
            pd->SetStrips(make_cells(m, &group[3]));
        add_arrays(pd->GetPointData(), m->point_data, m->npoints, nullptr);
        add_arrays(pd->GetCellData(), m->cell_data, m->ncells, &perm);
        add_arrays(pd->GetFieldData(), m->field_data, SIZE_MAX, nullptr);
        vtkNew<vtkXMLPolyDataWriter> w;
        return write_with(w, pd, path, err, cap);
    }
    vtkNew<vtkUnstructuredGrid> ug;
    vtkNew<vtkUnsignedCharArray> types;
    types->SetNumberOfTuples((vtkIdType)m->ncells);
    for (size_t i = 0; i < m->ncells; i++)
        types->SetValue((vtkIdType)i, (unsigned char)(m->types ? m->types[i] : m->cell_type));
    ug->SetPoints(make_points(m));
    ug->SetCells(types, make_cells(m, nullptr));
    add_arrays(ug->GetPointData(), m->point_data, m->npoints, nullptr);
    add_arrays(ug->GetCellData(), m->cell_data, m->ncells, nullptr);
    add_arrays(ug->GetFieldData(), m->field_data, SIZE_MAX, nullptr);
    vtkNew<vtkXMLUnstructuredGridWriter> w;
    return write_with(w, ug, path, err, cap);
}

int write_image(const char *path, const vt_vtk_image *im, char *err, size_t cap)
{
    if (!path || !*path)
        return fail(err, cap, VT_E_INVALID, "no output path given");
    if (!im)
        return fail(err, cap, VT_E_INVALID, "%s: no image given", path);
    size_t np = 1, nc = 1;
    for (int k = 0; k < 3; k++) {
        uint32_t d = im->dims[k];
        if (d == 0 || d > (uint32_t)std::numeric_limits<int>::max())
            return fail(err, cap, VT_E_INVALID, "%s: image dimension %d is %u", path, k, d);
        if (!(im->spacing[k] > 0) || !std::isfinite(im->spacing[k]) ||
            !std::isfinite(im->origin[k]))
            return fail(err, cap, VT_E_INVALID,
                        "%s: image axis %d needs a finite origin and a positive spacing", path, k);
        if (np > ((size_t)1 << 62) / d)
            return fail(err, cap, VT_E_INVALID, "%s: too many image points", path);
        np *= d;
        nc *= d > 1 ? d - 1 : 1;
    }
    int r;
    if ((r = check_attributes(path, im->point_data, np, "point", err, cap)) != VT_OK ||
        (r = check_attributes(path, im->cell_data, nc, "cell", err, cap)) != VT_OK ||
        (r = check_attributes(path, im->field_data, SIZE_MAX, "field", err, cap)) != VT_OK)
        return r;
    vtkNew<vtkImageData> img;
    img->SetDimensions((int)im->dims[0], (int)im->dims[1], (int)im->dims[2]);
    img->SetOrigin(im->origin[0], im->origin[1], im->origin[2]);
    img->SetSpacing(im->spacing[0], im->spacing[1], im->spacing[2]);
    add_arrays(img->GetPointData(), im->point_data, np, nullptr);
    add_arrays(img->GetCellData(), im->cell_data, nc, nullptr);
    add_arrays(img->GetFieldData(), im->field_data, SIZE_MAX, nullptr);
    vtkNew<vtkXMLImageDataWriter> w;
    return write_with(w, img, path, err, cap);
}

/* The exception barrier of every entry point. */
template <typename F> int guarded(const char *path, char *err, size_t cap, F body)
{
    const char *p = path ? path : "(no path)";
    try {
        return body();
    } catch (const std::bad_alloc &) {
        return fail(err, cap, VT_E_NOMEM, "%s: out of memory", p);
    } catch (const std::exception &e) {
        return fail(err, cap, VT_E_IO, "%s: VTK failed: %s", p, e.what());
    } catch (...) {
        return fail(err, cap, VT_E_IO, "%s: VTK failed", p);
    }
}

} // namespace

extern "C" int vt_vtk_write_polydata(const char *path, const struct vt_vtk_mesh *mesh, char *err,
                                     size_t errcap)
{
    return guarded(path, err, errcap, [&] { return write_mesh(path, mesh, true, err, errcap); });
}

extern "C" int vt_vtk_write_unstructured(const char *path, const struct vt_vtk_mesh *mesh,
                                         char *err, size_t errcap)
{
    return guarded(path, err, errcap, [&] { return write_mesh(path, mesh, false, err, errcap); });
}

extern "C" int vt_vtk_write_image(const char *path, const struct vt_vtk_image *image, char *err,
                                  size_t errcap)
{
    return guarded(path, err, errcap, [&] { return write_image(path, image, err, errcap); });
}
