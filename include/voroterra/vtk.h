/*
 * voroterra/vtk.h - VTK XML files (.vtp, .vtu, .vti) for ParaView and other VTK tools.
 *
 * Part of the I/O module (src/io): a thin C interface to VTK's own XML writers
 * (vtkXMLPolyDataWriter, vtkXMLUnstructuredGridWriter, vtkXMLImageDataWriter),
 * implemented by the C++ shim src/io/vtk_shim.cpp.  The caller describes a data set
 * in plain arrays - points, cells of any linear type, point / cell / field arrays of
 * floats or integers - and the shim copies them into VTK objects and writes them:
 * appended binary data, zlib-compressed, 64-bit block headers.
 *
 * Every file is written to a temporary next to PATH and renamed into place only when
 * VTK reports success, so a failure never leaves a partial file (nor the temporary).
 * No C++ exception and no VTK error message crosses this interface: failures come
 * back as a status and a one-line "PATH: problem" message in err[errcap].
 *
 * Builds without VTK (libvtk9-dev absent at configure time) keep these functions;
 * they then return VT_E_UNSUPPORTED with a message saying so ("vtk" is missing from
 * vt_io_features()).
 *
 * Thread-safety: the functions share no state of their own; VTK's writers are used
 * one object per call.
 */
#ifndef VOROTERRA_VTK_H
#define VOROTERRA_VTK_H

#include <stddef.h>
#include <stdint.h>

#include "voroterra/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Cell types: the numeric values are VTK's own (vtkCellType.h), which the XML
 * formats store, so they never change. */
enum vt_vtk_cell {
    VT_VTK_VERTEX = 1,         /* 1 point */
    VT_VTK_POLY_VERTEX = 2,    /* >= 1 points */
    VT_VTK_LINE = 3,           /* 2 points */
    VT_VTK_POLY_LINE = 4,      /* >= 2 points */
    VT_VTK_TRIANGLE = 5,       /* 3 points */
    VT_VTK_TRIANGLE_STRIP = 6, /* >= 3 points */
    VT_VTK_POLYGON = 7,        /* >= 3 points, in order around the boundary */
    VT_VTK_PIXEL = 8,          /* 4 points (unstructured grids only) */
    VT_VTK_QUAD = 9,           /* 4 points */
    VT_VTK_TETRA = 10,         /* 4 points (unstructured grids only) */
    VT_VTK_VOXEL = 11,         /* 8 points (unstructured grids only) */
    VT_VTK_HEXAHEDRON = 12,    /* 8 points (unstructured grids only) */
    VT_VTK_WEDGE = 13,         /* 6 points (unstructured grids only) */
    VT_VTK_PYRAMID = 14        /* 5 points (unstructured grids only) */
};

/* Element types of data arrays (stored as the XML types of the same name). */
enum vt_vtk_type {
    VT_VTK_FLOAT32 = 0, /* float */
    VT_VTK_FLOAT64 = 1, /* double */
    VT_VTK_INT32 = 2,   /* int32_t */
    VT_VTK_INT64 = 3,   /* int64_t */
    VT_VTK_UINT8 = 4    /* uint8_t */
};

/* Largest number of components per tuple an array may have. */
#define VT_VTK_MAX_COMPONENTS 16

/* One named data array. */
struct vt_vtk_array {
    const char *name; /* non-empty, NUL-terminated, unique within its attribute set;
                         borrowed (valid for the call) */
    int type;         /* enum vt_vtk_type */
    uint32_t ncomp;   /* components per tuple, 1..VT_VTK_MAX_COMPONENTS */
    size_t ntuples;   /* field data only: the number of tuples.  Point and cell arrays
                         have exactly one tuple per point / cell; this field is ignored */
    const void *data; /* [ncomp * tuples] elements of `type`, tuple-major; borrowed
                         (copied by the call); may be NULL only when there are no tuples */
};

/* A set of arrays: arrays[n] (arrays may be NULL when n is 0). */
struct vt_vtk_attributes {
    const struct vt_vtk_array *arrays;
    size_t n;
};

/*
 * Points and cells (polydata or unstructured grid).  Cell i uses the point indices
 * conn[offsets[i] .. offsets[i+1]-1]; with offsets NULL every cell has cell_size points
 * and cell i uses conn[i*cell_size .. (i+1)*cell_size - 1].  Every pointer is borrowed.
 */
struct vt_vtk_mesh {
    size_t npoints;
    const double *xyz; /* [3*npoints] x, y, z of each point */
    size_t ncells;
    const uint8_t *types;  /* [ncells] enum vt_vtk_cell per cell, or NULL: all cell_type */
    int cell_type;         /* enum vt_vtk_cell of every cell when types is NULL */
    const size_t *offsets; /* [ncells + 1], offsets[0] = 0, non-decreasing; or NULL */
    uint32_t cell_size;    /* points per cell when offsets is NULL */
    const uint32_t *conn;  /* [offsets[ncells]] or [ncells*cell_size] point indices */
    struct vt_vtk_attributes point_data; /* one tuple per point */
    struct vt_vtk_attributes cell_data;  /* one tuple per cell, in the order above */
    struct vt_vtk_attributes field_data; /* whole-data-set arrays of any length */
};

/*
 * A regular lattice of dims[0] x dims[1] x dims[2] points: point (i, j, k) lies at
 * origin + (i*spacing[0], j*spacing[1], k*spacing[2]), and point arrays are indexed
 * i + dims[0]*(j + dims[1]*k) (i fastest).  A 2-D raster has dims[2] = 1.  Cell arrays
 * have one tuple per cell: max(dims[0]-1, 1) * max(dims[1]-1, 1) * max(dims[2]-1, 1).
 * Spacings must be positive (what ParaView handles well): store a north-up raster
 * with its southern row first.
 */
struct vt_vtk_image {
    uint32_t dims[3];
    double origin[3], spacing[3];
    struct vt_vtk_attributes point_data, cell_data, field_data;
};

/*
 * Write a polydata file (.vtp, vtkXMLPolyDataWriter).  Accepted cell types: vertex,
 * poly-vertex, line, poly-line, triangle, triangle strip, polygon, quad.  VTK keeps
 * polydata cells grouped as vertices, lines, polygons (triangle, polygon, quad), strips:
 * cells given in another order are regrouped, stably, and their cell data with them,
 * so a reader sees cell i of the file in that grouped order (the same order as given
 * whenever the cells are already grouped, e.g. all of one kind).
 *   path  IN  the file to write (not "-"); its folder must exist
 *   mesh  IN  the data set (borrowed, copied into VTK objects)
 *   err   OUT [errcap] a one-line message on failure ("PATH: problem"); may be NULL
 * @return VT_OK, VT_E_INVALID (mesh inconsistent: a point index out of range, a cell
 *         type the format cannot hold, a cell with the wrong number of points, an array
 *         without data or name, a repeated name, sizes that overflow), VT_E_IO (cannot
 *         create or write PATH), VT_E_NOMEM, VT_E_UNSUPPORTED (built without VTK).
 */
VT_API int vt_vtk_write_polydata(const char *path, const struct vt_vtk_mesh *mesh, char *err,
                                 size_t errcap);

/*
 * Write an unstructured grid file (.vtu, vtkXMLUnstructuredGridWriter): every cell type
 * of enum vt_vtk_cell, mixed freely, kept in the given order (tetrahedral meshes: cell
 * type VT_VTK_TETRA, cell_size 4; VTK expects tetrahedra with positive orientation
 * (point 3 on the side of the face 0, 1, 2 from which it appears counter-clockwise)).
 * Same arguments and statuses as vt_vtk_write_polydata.
 */
VT_API int vt_vtk_write_unstructured(const char *path, const struct vt_vtk_mesh *mesh, char *err,
                                     size_t errcap);

/*
 * Write an image data file (.vti, vtkXMLImageDataWriter).
 * @return VT_OK, VT_E_INVALID (a zero dimension, a non-positive or non-finite spacing, a
 *         non-finite origin, more than 2^62 points, an array problem as above), VT_E_IO,
 *         VT_E_NOMEM, VT_E_UNSUPPORTED.
 */
VT_API int vt_vtk_write_image(const char *path, const struct vt_vtk_image *image, char *err,
                              size_t errcap);

#ifdef __cplusplus
}
#endif
#endif /* VOROTERRA_VTK_H */
