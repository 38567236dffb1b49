# SPDX-License-Identifier: MIT
# wlgenConfig.cmake: the CMake kit as a package.
#
#   # CMAKE_PREFIX_PATH (or wlgen_DIR) names the folder `wlgen --cmake-dir` prints
#   find_package(wlgen 0.1 CONFIG REQUIRED)
#   wlgen_generate(TARGET rover_kinematics VEHICLES rover.yaml)
#
# It includes wlgen.cmake (wlgen_generate, documented there) and finds the wlgen that runs at this point, so a
# missing one stops find_package with one message (set WLGEN_EXECUTABLE). It sets wlgen_VERSION (from the
# version file beside it) and WLGEN_KIT_DIR (this folder: arm-none-eabi.cmake and wlgen.mk are here too).
include("${CMAKE_CURRENT_LIST_DIR}/wlgen.cmake")
set(WLGEN_KIT_DIR "${CMAKE_CURRENT_LIST_DIR}")
_wlgen_command(_wlgen_cmd _wlgen_deps)
unset(_wlgen_cmd)
unset(_wlgen_deps)
set(wlgen_FOUND TRUE)
