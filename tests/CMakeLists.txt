add_subdirectory(unit)
add_subdirectory(fuzz)
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:voroterra_cli>
  $<TARGET_FILE:vt_datagen_cli>)
if(VT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
