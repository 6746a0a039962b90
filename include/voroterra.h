/* voroterra.h - umbrella header: the whole public API. */
#ifndef VOROTERRA_H
#define VOROTERRA_H

#include "voroterra/status.h"
#include "voroterra/delaunay.h"
#include "voroterra/voronoi.h"
#include "voroterra/sibson.h"
#include "voroterra/hierarchy.h"
#include "voroterra/stream.h"
#include "voroterra/decoder.h"
#include "voroterra/io.h"
#include "voroterra/geo.h"
#include "voroterra/vtk.h"

#endif
