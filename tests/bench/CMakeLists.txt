# vt-bench: benchmarks are never registered with ctest.
find_package(Git QUIET)
set(VT_COMMIT "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short HEAD
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE VT_COMMIT
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
add_executable(vt_bench vt_bench.c bench_stream.c bench_delaunay3.c)
set_target_properties(vt_bench PROPERTIES OUTPUT_NAME vt-bench)
target_link_libraries(vt_bench PRIVATE voroterra vt_datagen)
target_compile_options(vt_bench PRIVATE ${VT_WARNINGS})
string(TOUPPER "${CMAKE_BUILD_TYPE}" VT_BT)
target_compile_definitions(vt_bench PRIVATE VT_BENCH_COMMIT="${VT_COMMIT}"
  VT_BENCH_SRCDIR="${PROJECT_SOURCE_DIR}"
  VT_BENCH_FLAGS="${CMAKE_BUILD_TYPE} ${CMAKE_C_FLAGS_${VT_BT}} -ffp-contract=off")
# vt-haar: the Haar-wavelet baseline of docs/RESULTS.md (tests/bench/results.sh).
add_executable(vt_haar haar_baseline.c)
set_target_properties(vt_haar PROPERTIES OUTPUT_NAME vt-haar)
target_link_libraries(vt_haar PRIVATE m)
target_compile_options(vt_haar PRIVATE ${VT_WARNINGS})
find_package(zstd CONFIG QUIET)
if(TARGET zstd::libzstd_shared)
  target_link_libraries(vt_haar PRIVATE zstd::libzstd_shared)
  target_compile_definitions(vt_haar PRIVATE VT_HAAR_ZSTD)
elseif(TARGET zstd::libzstd_static)
  target_link_libraries(vt_haar PRIVATE zstd::libzstd_static)
  target_compile_definitions(vt_haar PRIVATE VT_HAAR_ZSTD)
else()
  message(STATUS "voroterra: libzstd not found, vt-haar without --coder zstd")
endif()
