# A project outside voroterra, built against an installed copy
# (tests/install/install_test.sh): C only, found through the exported CMake package.
cmake_minimum_required(VERSION 3.20)
project(voroterra_consumer LANGUAGES C)

# VT_CONSUMER_COMPONENTS: optional formats the installation must have (exr, vtk, ...)
find_package(voroterra 0.1 REQUIRED COMPONENTS ${VT_CONSUMER_COMPONENTS})

add_executable(consumer consumer.c)
set_target_properties(consumer PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_link_libraries(consumer PRIVATE voroterra::voroterra)
