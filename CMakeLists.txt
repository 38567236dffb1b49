# SPDX-License-Identifier: MIT
# The wlgen repository as a CMake subproject (FetchContent, add_subdirectory): it gives wlgen_generate() and
# builds nothing by itself.
#
#   include(FetchContent)
#   FetchContent_Declare(wlgen GIT_REPOSITORY https://.../wlgen.git GIT_TAG <tag>)
#   FetchContent_MakeAvailable(wlgen)
#   wlgen_generate(TARGET rover_kinematics VEHICLES rover.yaml)
#
# The wlgen that runs is this checkout's, with the Python that has its dependencies (cmake/wlgen.cmake).
cmake_minimum_required(VERSION 3.16)
project(wlgen LANGUAGES NONE)
include("${CMAKE_CURRENT_SOURCE_DIR}/cmake/wlgen.cmake")
# The kit's folder, for the includer (the toolchain file and the Make fragment are beside wlgen.cmake).
set(WLGEN_KIT_DIR "${CMAKE_CURRENT_SOURCE_DIR}/cmake" CACHE INTERNAL "wlgen's CMake kit")
