cmake_minimum_required(VERSION 3.20)
project(voroterra VERSION 0.1.0 LANGUAGES C)

# Options (STYLE.md rule 19).
option(VT_BUILD_TESTS "Build the unit and CLI tests (ctest)" ON)
option(VT_BUILD_BENCH "Build the benchmark driver vt-bench (never run by ctest)" ON)
option(VT_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(VT_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(VT_WERROR "Treat warnings as errors" OFF)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_C_VISIBILITY_PRESET hidden)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Every executable lands in build/bin (the README and the CI scripts rely on it).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

set(VT_WARNINGS -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes -Wno-unused-parameter)
if(VT_WERROR)
  list(APPEND VT_WARNINGS -Werror)
endif()
# Never let the compiler fuse multiply-adds: the floating-point filters of the exact
# predicates and the encoder/decoder closed loop depend on plain IEEE rounding.
add_compile_options(-ffp-contract=off -fno-fast-math)
if(VT_BUILD_FUZZ)
  # Coverage for libFuzzer in everything it reaches, not only in the target files.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(VT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(VT_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(src)
add_subdirectory(data-gen)

if(VT_BUILD_TESTS)
  add_subdirectory(tests)
elseif(VT_BUILD_BENCH)
  add_subdirectory(tests/bench)
endif()
