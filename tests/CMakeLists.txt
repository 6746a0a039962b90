add_subdirectory(unit)
add_subdirectory(fuzz)
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:voroterra_cli>
  $<TARGET_FILE:vt_datagen_cli>)
# voroterra tetra: 3-D tetrahedra and Voronoi cells as VTK XML, parsed back with python3
add_test(NAME cli_tetra COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/tetra_test.sh
  $<TARGET_FILE:voroterra_cli>)
# Geographic coordinates (compress --crs, decode --to lonlat through GeographicLib,
# docs/IO.md); without GeographicLib in the build only its error message is checked
add_test(NAME geo COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/geo_test.sh
  $<TARGET_FILE:voroterra_cli> $<TARGET_FILE:vt_datagen_cli>)
# PNG previews and plots (render, plot, report --plot), checked with python3 (zlib, xml)
add_test(NAME render COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/render_test.sh
  $<TARGET_FILE:voroterra_cli> $<TARGET_FILE:vt_datagen_cli>)
# The whole encoder against the paper's loop by brute force (tests/reference/
# paper_variants.c: polygon clipping, no shared code): same insertions, same errors
add_executable(paper_variants reference/paper_variants.c)
target_link_libraries(paper_variants PRIVATE m)
target_compile_options(paper_variants PRIVATE ${VT_WARNINGS})
add_test(NAME paper_loop COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/paper_loop_test.sh
  $<TARGET_FILE:voroterra_cli> $<TARGET_FILE:vt_datagen_cli> $<TARGET_FILE:paper_variants>)
# Conformance streams (docs/FORMAT.md): valid goldens through the CLI (byte-identical
# re-encoding, decode, report), damaged ones through the library and the CLI.
add_executable(golden_errors golden/golden_errors.c)
target_link_libraries(golden_errors PRIVATE voroterra)
target_compile_options(golden_errors PRIVATE ${VT_WARNINGS})
add_test(NAME golden_errors COMMAND golden_errors ${CMAKE_CURRENT_SOURCE_DIR}/golden-errors)
add_test(NAME golden COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden/golden_test.sh
  $<TARGET_FILE:voroterra_cli>)
# Packaging: the manual page against the --help texts, and the installed tree used from
# outside (cmake --install into a temporary prefix, a consumer built with find_package
# and with pkg-config).  Consumers need the sanitizer flags the build uses everywhere.
add_test(NAME man_page COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/man_test.sh
  $<TARGET_FILE:voroterra_cli> ${PROJECT_SOURCE_DIR}/docs/voroterra.1)
set(VT_CONSUMER_FLAGS "")
if(VT_SANITIZE OR VT_BUILD_FUZZ)
  set(VT_CONSUMER_FLAGS "-fsanitize=address,undefined")
endif()
add_test(NAME install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh
  ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_COMMAND} ${CMAKE_C_COMPILER} $<CONFIG>
  "${VT_CONSUMER_FLAGS}")
set_tests_properties(install PROPERTIES TIMEOUT 120)
# VTK files (voroterra export, voroterra/vtk.h) read back with VTK's own readers through
# python3-vtk9; skipped (77) without VTK in the build or the python module
add_test(NAME vtk COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/vtk_test.sh
  $<TARGET_FILE:voroterra_cli> $<TARGET_FILE:vt_datagen_cli> $<TARGET_FILE:test_io_vtk>)
set_tests_properties(vtk PROPERTIES SKIP_RETURN_CODE 77
  ENVIRONMENT VTK_SMP_BACKEND_IN_USE=Sequential)
if(VT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# OpenEXR and ESRI ASCII rasters through the CLI (compress, decode, report); vt-exr-tool
# writes the test's EXR inputs and reads outputs back with the OpenEXRCore API itself.
# Without OpenEXR in the build the script checks the "no OpenEXR support" errors.
if(VT_HAVE_EXR)
  add_executable(vt_exr_tool cli/exr_tool.c)
  target_link_libraries(vt_exr_tool PRIVATE OpenEXR::OpenEXRCore m)
  target_compile_options(vt_exr_tool PRIVATE ${VT_WARNINGS})
  set(VT_EXR_TOOL $<TARGET_FILE:vt_exr_tool>)
else()
  set(VT_EXR_TOOL none)
endif()
add_test(NAME exr COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/exr_test.sh
  $<TARGET_FILE:voroterra_cli> $<TARGET_FILE:vt_datagen_cli> ${VT_EXR_TOOL})
# The comparison behind results_check (exact figures, timings within a factor)
add_test(NAME results_compare COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench/results_compare_test.sh)
# docs/RESULTS.md against a fresh run of its reduced set (the synthetic caldera, and
# Crater Lake when ../shared/data exists): errors and sizes exactly, timings within a
# factor 6.  Optimised builds only: under the sanitizers the encoder is ~10x slower and
# the check would take minutes; timings are compared in Release builds only.
if(NOT VT_SANITIZE AND NOT VT_BUILD_FUZZ AND CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo|MinSizeRel)$")
  set(VT_RESULTS_TIMINGS "")
  if(NOT CMAKE_BUILD_TYPE STREQUAL "Release")
    set(VT_RESULTS_TIMINGS --no-timings)
  endif()
  add_test(NAME results_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench/results.sh --check
    ${VT_RESULTS_TIMINGS})
  set_tests_properties(results_check PROPERTIES TIMEOUT 300
    ENVIRONMENT "VT_BIN=${CMAKE_BINARY_DIR}/bin")
endif()
