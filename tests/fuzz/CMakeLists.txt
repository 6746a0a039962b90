# libFuzzer targets.  Each one also links with replay.c, so that ctest replays its seed
# corpus in every build; with -DVT_BUILD_FUZZ=ON (clang) the real fuzzer is built too:
#   build/bin/fuzz_mesh_build SCRATCH_DIR tests/fuzz/corpus/fuzz_mesh_build
function(vt_fuzz_target name)
  add_executable(${name}_replay ${name}.c replay.c)
  target_link_libraries(${name}_replay PRIVATE voroterra)
  target_compile_options(${name}_replay PRIVATE ${VT_WARNINGS})
  add_test(NAME ${name}_replay
           COMMAND ${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(VT_BUILD_FUZZ)
    add_executable(${name} ${name}.c)
    target_link_libraries(${name} PRIVATE voroterra)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endif()
endfunction()

vt_fuzz_target(fuzz_mesh_build)
vt_fuzz_target(fuzz_decoder)
vt_fuzz_target(fuzz_raster) # .exr and .asc readers (voroterra/io.h)
vt_fuzz_target(fuzz_mesh3) # the 3-D core: tetrahedralisation, cells, Sibson
vt_fuzz_target(fuzz_text) # .xyz / .xyzv text, lattice quantisation, .f32 with sidecar or size
