/*
 * vtk_none.c - voroterra/vtk.h in a build without VTK: every writer says so.
 * (The real writers are src/io/vtk_shim.cpp, compiled when CMake finds VTK 9.)
 */
#include "voroterra/vtk.h"

#include <stdio.h>

static int unsupported(const char *path, char *err, size_t errcap)
{
    if (err && errcap)
        snprintf(err, errcap,
                 "%s: this build has no VTK support (install libvtk9-dev and rebuild voroterra)",
                 path ? path : "(no path)");
    return VT_E_UNSUPPORTED;
}

int vt_vtk_write_polydata(const char *path, const struct vt_vtk_mesh *mesh, char *err,
                          size_t errcap)
{
    (void)mesh;
    return unsupported(path, err, errcap);
}

int vt_vtk_write_unstructured(const char *path, const struct vt_vtk_mesh *mesh, char *err,
                              size_t errcap)
{
    (void)mesh;
    return unsupported(path, err, errcap);
}

int vt_vtk_write_image(const char *path, const struct vt_vtk_image *image, char *err, size_t errcap)
{
    (void)image;
    return unsupported(path, err, errcap);
}
