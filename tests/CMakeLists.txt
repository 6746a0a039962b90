add_subdirectory(unit)
if(VT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
