# The library: one folder per module, dependencies point forward only
# (common -> delaunay -> interp -> encoder/decoder -> io -> cli).
add_library(voroterra
  common/status.c
  common/alloc.c
  common/crc32.c
  common/sort.c
  delaunay/predicates.c
  delaunay/spatial_sort.c
  delaunay/delaunay.c
  delaunay/voronoi.c
  delaunay3/predicates3.c
  delaunay3/spatial_sort3.c
  delaunay3/delaunay3.c
  delaunay3/poly3.c
  delaunay3/voronoi3.c
  interp/sibson.c
  interp/samples.c
  interp/sibson3.c
  interp/disk.c
  interp/nn_raster.c
  encoder/hierarchy.c
  encoder/report.c
  encoder/pool.c
  encoder/feed.c
  stream/rangecoder.c
  stream/format.c
  stream/level.c
  stream/encode.c
  stream/decoder.c
  io/io.c
  io/asc.c
)
add_library(voroterra::voroterra ALIAS voroterra)
target_include_directories(voroterra
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(voroterra PRIVATE ${VT_WARNINGS})
target_compile_definitions(voroterra PRIVATE VT_BUILDING_LIBRARY
  VT_VERSION_STRING_="${PROJECT_VERSION}")

# Optional file formats (src/io only; the dependencies are found in the top-level
# CMakeLists.txt).  Each block, when its code exists, adds its sources and library
# and a VT_HAVE_* definition (seen by src/io and src/cli): the definition means "this
# build has the feature", and vt_io_features() / voroterra --version report it.
set(VT_FEATURE_DEFS "")
if(VT_HAVE_EXR)
  # OpenEXRCore is the C API: it needs zlib and libc only, no C++ at link time.
  target_sources(voroterra PRIVATE io/exr.c)
  target_link_libraries(voroterra PRIVATE OpenEXR::OpenEXRCore)
  list(APPEND VT_FEATURE_DEFS VT_HAVE_EXR=1)
else()
  target_sources(voroterra PRIVATE io/exr_none.c) # .exr gives a clear "no OpenEXR" error
endif()
# GeographicLib projections (voroterra/geo.h): the C++ shim over UTMUPS,
# TransverseMercator, Geodesic and Ellipsoid; the record and ratio code is plain C
target_sources(voroterra PRIVATE io/geo.c)
if(VT_HAVE_GEO)
  target_sources(voroterra PRIVATE io/geo_shim.cpp)
  target_link_libraries(voroterra PRIVATE PkgConfig::GEOGRAPHICLIB)
  list(APPEND VT_FEATURE_DEFS VT_HAVE_GEO=1)
else()
  # the same API, failing with VT_E_UNSUPPORTED and a message naming libgeographiclib-dev
  target_sources(voroterra PRIVATE io/geo_none.c)
endif()
if(VT_HAVE_VTK)
  # VTK XML writers for ParaView (voroterra/vtk.h): the C++ shim
  target_sources(voroterra PRIVATE io/vtk_shim.cpp)
  target_link_libraries(voroterra PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
  list(APPEND VT_FEATURE_DEFS VT_HAVE_VTK=1)
else()
  # the same API, failing with VT_E_UNSUPPORTED and a message naming libvtk9-dev
  target_sources(voroterra PRIVATE io/vtk_none.c)
endif()
# PNG previews and plots (voroterra render, report --plot, plot): libpng's simplified
# API; without it the same functions fail with a message naming libpng-dev
target_sources(voroterra PRIVATE io/png_out.c)
if(VT_HAVE_PNG)
  target_link_libraries(voroterra PRIVATE PNG::PNG)
  list(APPEND VT_FEATURE_DEFS VT_HAVE_PNG=1)
endif()
target_compile_definitions(voroterra PRIVATE ${VT_FEATURE_DEFS})
if(BUILD_SHARED_LIBS)
  target_compile_definitions(voroterra PUBLIC VT_SHARED)
endif()
find_package(Threads REQUIRED)
target_link_libraries(voroterra PUBLIC Threads::Threads)
find_library(VT_LIBM m)
if(VT_LIBM)
  # by name, not the path found: the exported package and voroterra.pc stay portable
  target_link_libraries(voroterra PUBLIC m)
endif()

add_executable(voroterra_cli cli/main.c cli/cli_util.c cli/cmd_triangulate.c cli/cmd_compress.c
  cli/cmd_decode.c cli/cmd_info.c cli/cmd_report.c cli/cli_geo.c)
target_sources(voroterra_cli PRIVATE cli/cmd_export.c) # VTK files (voroterra/vtk.h)
target_sources(voroterra_cli PRIVATE cli/cmd_tetra.c) # 3-D tetrahedra and Voronoi cells
# previews and charts: render, plot, report --plot (the chart module and its font)
target_sources(voroterra_cli PRIVATE cli/cmd_render.c cli/cmd_plot.c cli/plot.c cli/plot_font.c)
target_include_directories(voroterra_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(voroterra_cli PROPERTIES OUTPUT_NAME voroterra)
target_link_libraries(voroterra_cli PRIVATE voroterra vt_datagen)
target_compile_options(voroterra_cli PRIVATE ${VT_WARNINGS})
target_compile_definitions(voroterra_cli PRIVATE ${VT_FEATURE_DEFS})
# height rasters in and out of the commands (.f32, .exr, .asc; compress, decode, report)
target_sources(voroterra_cli PRIVATE cli/cli_raster.c)
