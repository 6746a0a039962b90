# data-gen: generators as pure functions of (parameters, seed), the static
# library vt_datagen that tests and benchmarks link, and the vt-datagen program.
# Uses only the public header voroterra/status.h (for the VT_OK / VT_E_* codes).

# Determinism needs plain IEEE rounding: no fused multiply-add, no fast-math.
# The top level adds these flags globally; repeating them keeps this folder
# deterministic when it is built on its own.
set(VT_DATAGEN_FP_FLAGS -ffp-contract=off -fno-fast-math)

add_library(vt_datagen STATIC
  datagen_math.c
  datagen_noise.c
  datagen_ds.c
  datagen_caldera.c
  datagen_field.c
  datagen_sample.c
)
target_include_directories(vt_datagen PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR}/../include)
target_compile_options(vt_datagen PRIVATE ${VT_WARNINGS} ${VT_DATAGEN_FP_FLAGS})
find_library(VT_DATAGEN_LIBM m)
if(VT_DATAGEN_LIBM)
  target_link_libraries(vt_datagen PUBLIC ${VT_DATAGEN_LIBM})
endif()

add_executable(vt_datagen_cli datagen_cli.c)
set_target_properties(vt_datagen_cli PROPERTIES OUTPUT_NAME vt-datagen)
target_link_libraries(vt_datagen_cli PRIVATE vt_datagen)
target_compile_options(vt_datagen_cli PRIVATE ${VT_WARNINGS} ${VT_DATAGEN_FP_FLAGS})

if(VT_BUILD_TESTS)
  add_executable(test_datagen ${PROJECT_SOURCE_DIR}/tests/unit/test_datagen.c)
  target_link_libraries(test_datagen PRIVATE vt_datagen)
  target_compile_options(test_datagen PRIVATE ${VT_WARNINGS} ${VT_DATAGEN_FP_FLAGS})
  add_test(NAME datagen COMMAND test_datagen)
endif()
