# Packaging (included by the top-level CMakeLists.txt once src/ has defined the
# targets): the shared library's ABI, the internal static copy the white-box tests
# link, the install rules (GNUInstallDirs places), the exported CMake package
# voroterra::voroterra and voroterra.pc.
#
# The library links its optional dependencies PRIVATEly.  A shared libvoroterra
# carries them itself; a static one leaves them to its consumers at link time, so the
# CMake package finds again, and voroterra.pc names, whatever this build linked - read
# from the target's link interface, so it follows whichever features are on.
include(CMakePackageConfigHelpers)

set(VT_CMAKE_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/voroterra")
get_target_property(VT_LIB_TYPE voroterra TYPE)

# C++ in the library (the GeographicLib and VTK shims): a static library then needs the
# C++ runtime from consumers that link with the C compiler.  The runtime is what the C++
# compiler links implicitly beyond what the C compiler does (libstdc++ with gcc).
set(VT_HAS_CXX OFF)
get_target_property(_vt_sources voroterra SOURCES)
foreach(_vt_s IN LISTS _vt_sources)
  if(_vt_s MATCHES "\\.(cpp|cc|cxx)$")
    set(VT_HAS_CXX ON)
  endif()
endforeach()
set(VT_CXX_RUNTIME "")
if(VT_HAS_CXX)
  set(VT_CXX_RUNTIME ${CMAKE_CXX_IMPLICIT_LINK_LIBRARIES})
  if(CMAKE_C_IMPLICIT_LINK_LIBRARIES)
    list(REMOVE_ITEM VT_CXX_RUNTIME ${CMAKE_C_IMPLICIT_LINK_LIBRARIES})
  endif()
  list(REMOVE_DUPLICATES VT_CXX_RUNTIME)
endif()
function(vt_link_cxx_runtime target)
  foreach(_lib IN LISTS VT_CXX_RUNTIME)
    target_link_libraries(${target} INTERFACE "$<$<NOT:$<LINK_LANGUAGE:CXX>>:${_lib}>")
  endforeach()
endfunction()

# ---- the shared library's ABI -----------------------------------------------------
if(VT_LIB_TYPE STREQUAL "SHARED_LIBRARY")
  set_target_properties(voroterra PROPERTIES
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}
    C_VISIBILITY_PRESET hidden
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(NOT APPLE AND NOT WIN32)
    # Visibility hides everything but VT_API; the version script also makes local
    # whatever a C++ dependency's headers instantiate with default visibility (inline
    # and template code of VTK, GeographicLib), so only vt_ symbols are exported.
    target_link_options(voroterra PRIVATE
      "LINKER:--version-script=${PROJECT_SOURCE_DIR}/cmake/voroterra.map")
    set_property(TARGET voroterra APPEND PROPERTY LINK_DEPENDS
      "${PROJECT_SOURCE_DIR}/cmake/voroterra.map")
    if(NOT VT_SANITIZE AND NOT VT_BUILD_FUZZ)
      # every dependency is recorded in the library itself (the sanitizer runtimes
      # are linked into executables only, so this check cannot hold there)
      target_link_options(voroterra PRIVATE "LINKER:--no-undefined")
    endif()
  endif()
  # The installed CLI finds the library next to it, wherever the prefix is.
  file(RELATIVE_PATH _vt_bin_to_lib "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_LIBDIR}")
  if(APPLE)
    set_target_properties(voroterra_cli PROPERTIES INSTALL_RPATH "@loader_path/${_vt_bin_to_lib}")
  elseif(NOT WIN32)
    set_target_properties(voroterra_cli PROPERTIES INSTALL_RPATH "$ORIGIN/${_vt_bin_to_lib}")
  endif()

  # White-box tests (tests/unit) call internal vt__ functions, which the shared
  # library does not export: they link a static archive of the same objects.
  add_library(voroterra_internal STATIC EXCLUDE_FROM_ALL $<TARGET_OBJECTS:voroterra>)
  target_include_directories(voroterra_internal
    PUBLIC $<TARGET_PROPERTY:voroterra,INTERFACE_INCLUDE_DIRECTORIES>)
  target_link_libraries(voroterra_internal PUBLIC $<TARGET_PROPERTY:voroterra,LINK_LIBRARIES>)
  vt_link_cxx_runtime(voroterra_internal)
else()
  add_library(voroterra_internal ALIAS voroterra)
endif()

# ---- what consumers need: walk the exported link interface --------------------------
# For each item: Threads, PkgConfig::NAME (pkg-config module), other imported targets
# (their package, and for the .pc their library files, recursively), plain libraries.
set(VT_CONFIG_DEPENDENCIES "")
set(_vt_vtk_components "")
set(_vt_packages "")
set_property(GLOBAL PROPERTY VT_PC_SEEN "")
set_property(GLOBAL PROPERTY VT_PC_LIBS "")
set_property(GLOBAL PROPERTY VT_PC_REQUIRES "")

# The pkg-config module behind an imported target PkgConfig::PREFIX.
function(vt_pc_module prefix out)
  set(_mod "${${prefix}_MODULE_NAME}")
  if(NOT _mod)
    string(TOLOWER "${prefix}" _mod)
  endif()
  set(${out} "${_mod}" PARENT_SCOPE)
endfunction()

# Append what linking `item` statically takes to VT_PC_LIBS / VT_PC_REQUIRES.
function(vt_pc_walk item)
  if(item MATCHES "^\\$<LINK_ONLY:(.*)>$")
    set(item "${CMAKE_MATCH_1}")
  endif()
  get_property(_seen GLOBAL PROPERTY VT_PC_SEEN)
  if(item MATCHES "^\\$<" OR item IN_LIST _seen)
    return()
  endif()
  set_property(GLOBAL APPEND PROPERTY VT_PC_SEEN "${item}")
  if(item STREQUAL "Threads::Threads")
    if(CMAKE_THREAD_LIBS_INIT)
      set_property(GLOBAL APPEND PROPERTY VT_PC_LIBS "${CMAKE_THREAD_LIBS_INIT}")
    endif()
  elseif(item MATCHES "^PkgConfig::(.+)$")
    vt_pc_module("${CMAKE_MATCH_1}" _mod)
    set_property(GLOBAL APPEND PROPERTY VT_PC_REQUIRES "${_mod}")
  elseif(item STREQUAL "PNG::PNG" OR item STREQUAL "ZLIB::ZLIB")
    # found with CMake's find modules, but they ship a pkg-config module too
    string(REPLACE "PNG::PNG" "libpng" _mod "${item}")
    string(REPLACE "ZLIB::ZLIB" "zlib" _mod "${_mod}")
    set_property(GLOBAL APPEND PROPERTY VT_PC_REQUIRES "${_mod}")
  elseif(TARGET "${item}")
    get_target_property(_type "${item}" TYPE)
    if(_type MATCHES "^(SHARED|STATIC|UNKNOWN)_LIBRARY$")
      set_property(GLOBAL APPEND PROPERTY VT_PC_LIBS "$<TARGET_LINKER_FILE:${item}>")
    endif()
    get_target_property(_deps "${item}" INTERFACE_LINK_LIBRARIES)
    if(_deps)
      foreach(_d IN LISTS _deps)
        vt_pc_walk("${_d}")
      endforeach()
    endif()
  elseif(IS_ABSOLUTE "${item}" OR item MATCHES "^-")
    set_property(GLOBAL APPEND PROPERTY VT_PC_LIBS "${item}")
  else()
    set_property(GLOBAL APPEND PROPERTY VT_PC_LIBS "-l${item}")
  endif()
endfunction()

get_target_property(_vt_iface voroterra INTERFACE_LINK_LIBRARIES)
if(NOT _vt_iface)
  set(_vt_iface "")
endif()
foreach(_vt_item IN LISTS _vt_iface)
  set(_vt_plain "${_vt_item}")
  if(_vt_plain MATCHES "^\\$<LINK_ONLY:(.*)>$")
    set(_vt_plain "${CMAKE_MATCH_1}")
  endif()
  # the package a consumer must find again for this item (CMake side)
  if(_vt_plain STREQUAL "Threads::Threads")
    list(APPEND _vt_packages Threads)
  elseif(_vt_plain MATCHES "^PkgConfig::(.+)$")
    set(_vt_prefix "${CMAKE_MATCH_1}")
    vt_pc_module("${_vt_prefix}" _vt_mod)
    string(APPEND VT_CONFIG_DEPENDENCIES
      "find_dependency(PkgConfig)\n"
      "if(NOT TARGET ${_vt_plain})\n"
      "  pkg_check_modules(${_vt_prefix} QUIET IMPORTED_TARGET ${_vt_mod})\n"
      "endif()\n"
      "if(NOT TARGET ${_vt_plain})\n"
      "  set(voroterra_FOUND FALSE)\n"
      "  set(voroterra_NOT_FOUND_MESSAGE \"voroterra (static) needs the pkg-config module "
      "${_vt_mod}, not found\")\n"
      "  return()\n"
      "endif()\n")
  elseif(_vt_plain MATCHES "^VTK::(.+)$")
    list(APPEND _vt_vtk_components "${CMAKE_MATCH_1}")
    list(APPEND _vt_packages VTK)
  elseif(_vt_plain MATCHES "^([A-Za-z0-9_]+)::")
    list(APPEND _vt_packages "${CMAKE_MATCH_1}")
  elseif(_vt_plain MATCHES "^\\$<")
    message(WARNING "voroterra packaging: link item ${_vt_item} is not exported to voroterra.pc")
  endif()
  vt_pc_walk("${_vt_item}")
endforeach()
if(NOT VT_LIB_TYPE STREQUAL "SHARED_LIBRARY")
  # after the walk: the C++ runtime goes to voroterra.pc by name, below
  vt_link_cxx_runtime(voroterra)
endif()
list(REMOVE_DUPLICATES _vt_packages)
foreach(_vt_pkg IN LISTS _vt_packages)
  if(_vt_pkg STREQUAL "VTK")
    list(REMOVE_DUPLICATES _vt_vtk_components)
    string(REPLACE ";" " " _vt_c "${_vt_vtk_components}")
    string(APPEND VT_CONFIG_DEPENDENCIES
      "find_dependency(VTK ${VTK_VERSION_MAJOR}.${VTK_VERSION_MINOR} COMPONENTS ${_vt_c})\n")
  elseif(_vt_pkg STREQUAL "OpenEXR")
    string(APPEND VT_CONFIG_DEPENDENCIES
      "find_dependency(OpenEXR ${OpenEXR_VERSION_MAJOR}.${OpenEXR_VERSION_MINOR} CONFIG)\n")
  else()
    string(APPEND VT_CONFIG_DEPENDENCIES "find_dependency(${_vt_pkg})\n")
  endif()
endforeach()
get_property(VT_PC_LIBS_PRIVATE GLOBAL PROPERTY VT_PC_LIBS)
get_property(VT_PC_REQUIRES_PRIVATE GLOBAL PROPERTY VT_PC_REQUIRES)
if(VT_CXX_RUNTIME AND NOT VT_LIB_TYPE STREQUAL "SHARED_LIBRARY")
  foreach(_vt_lib IN LISTS VT_CXX_RUNTIME)
    list(APPEND VT_PC_LIBS_PRIVATE "-l${_vt_lib}")
  endforeach()
endif()
list(REMOVE_DUPLICATES VT_PC_LIBS_PRIVATE)
list(REMOVE_DUPLICATES VT_PC_REQUIRES_PRIVATE)
string(REPLACE ";" " " VT_PC_LIBS_PRIVATE "${VT_PC_LIBS_PRIVATE}")
string(REPLACE ";" ", " VT_PC_REQUIRES_PRIVATE "${VT_PC_REQUIRES_PRIVATE}")
set(VT_PC_CFLAGS "")
set(VT_CONFIG_SHARED OFF)
if(VT_LIB_TYPE STREQUAL "SHARED_LIBRARY")
  set(VT_PC_CFLAGS " -DVT_SHARED")
  set(VT_CONFIG_SHARED ON)
endif()

# ---- install ----------------------------------------------------------------------
install(TARGETS voroterra EXPORT voroterraTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS voroterra_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/include/voroterra.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/voroterra DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_SOURCE_DIR}/docs/voroterra.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)

install(EXPORT voroterraTargets NAMESPACE voroterra:: FILE voroterraTargets.cmake
  DESTINATION ${VT_CMAKE_INSTALL_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/voroterraConfig.cmake.in
  ${PROJECT_BINARY_DIR}/voroterraConfig.cmake INSTALL_DESTINATION ${VT_CMAKE_INSTALL_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/voroterraConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/voroterraConfig.cmake
  ${PROJECT_BINARY_DIR}/voroterraConfigVersion.cmake DESTINATION ${VT_CMAKE_INSTALL_DIR})

# voroterra.pc: the library files of imported dependencies are generator expressions
# (file(GENERATE)); the prefix is the one given at install time (cmake --install
# --prefix), so @VT_PC_PREFIX@ survives configure_file here and is filled in then.
set(VT_PC_PREFIX "@VT_PC_PREFIX@")
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(VT_PC_LIBDIR "${CMAKE_INSTALL_LIBDIR}")
else()
  set(VT_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
endif()
if(IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(VT_PC_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}")
else()
  set(VT_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
endif()
configure_file(${PROJECT_SOURCE_DIR}/cmake/voroterra.pc.in
  ${PROJECT_BINARY_DIR}/voroterra.pc.genex @ONLY)
file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/voroterra-$<CONFIG>.pc.stage
  INPUT ${PROJECT_BINARY_DIR}/voroterra.pc.genex)
install(CODE "
  set(VT_PC_PREFIX \"\${CMAKE_INSTALL_PREFIX}\")
  configure_file(\"${PROJECT_BINARY_DIR}/voroterra-\${CMAKE_INSTALL_CONFIG_NAME}.pc.stage\"
    \"${PROJECT_BINARY_DIR}/pkgconfig/voroterra.pc\" @ONLY)")
install(FILES ${PROJECT_BINARY_DIR}/pkgconfig/voroterra.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
