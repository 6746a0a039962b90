add_subdirectory(unit)
add_subdirectory(fuzz)
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:voroterra_cli>
  $<TARGET_FILE:vt_datagen_cli>)
# VTK files (voroterra export, voroterra/vtk.h) read back with VTK's own readers through
# python3-vtk9; skipped (77) without VTK in the build or the python module
add_test(NAME vtk COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/vtk_test.sh
  $<TARGET_FILE:voroterra_cli> $<TARGET_FILE:vt_datagen_cli> $<TARGET_FILE:test_io_vtk>)
set_tests_properties(vtk PROPERTIES SKIP_RETURN_CODE 77
  ENVIRONMENT VTK_SMP_BACKEND_IN_USE=Sequential)
if(VT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
