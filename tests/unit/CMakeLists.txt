# One test program per module; each asserts properties against independent references.
# They are white-box tests (internal headers, vt__ functions): voroterra_internal is the
# library itself, or in a shared build a static archive of its objects
# (cmake/voroterra_package.cmake).
function(vt_unit_test name)
  add_executable(${name} ${name}.c)
  target_link_libraries(${name} PRIVATE voroterra_internal m)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${VT_WARNINGS})
  add_test(NAME ${name} COMMAND ${name})
endfunction()

vt_unit_test(test_predicates)
vt_unit_test(test_delaunay)
vt_unit_test(test_voronoi)
vt_unit_test(test_sibson)
vt_unit_test(test_nn_raster)
vt_unit_test(test_pool)
vt_unit_test(test_hierarchy)
vt_unit_test(test_alloc)
vt_unit_test(test_rangecoder)
vt_unit_test(test_stream)
# the 3-D core: tetrahedralisation, Voronoi cells, Sibson; allocation failures
vt_unit_test(test_delaunay3)
vt_unit_test(test_voronoi3)
vt_unit_test(test_alloc3)
# OpenEXR rasters: the test writes and reads files with the OpenEXRCore API itself
vt_unit_test(test_io_exr)
if(VT_HAVE_EXR)
  target_link_libraries(test_io_exr PRIVATE OpenEXR::OpenEXRCore)
  target_compile_definitions(test_io_exr PRIVATE VT_HAVE_EXR=1)
endif()
vt_unit_test(test_io_asc)
vt_unit_test(test_geo)
# the projection checks need GeographicLib in the library; without it test_geo checks
# the plain-C parts and that the stubs name the missing library
if(VT_HAVE_GEO)
  target_compile_definitions(test_geo PRIVATE VT_HAVE_GEO=1)
endif()
# VTK writers (voroterra/vtk.h); tests/cli/vtk_test.sh reads its files back with VTK
vt_unit_test(test_io_vtk)
set_tests_properties(test_io_vtk PROPERTIES ENVIRONMENT VTK_SMP_BACKEND_IN_USE=Sequential)
