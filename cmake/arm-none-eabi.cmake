# SPDX-License-Identifier: MIT
# arm-none-eabi.cmake: a CMake toolchain file for bare-metal Cortex-M with the GNU Arm toolchain and newlib
# (Debian: gcc-arm-none-eabi libnewlib-arm-none-eabi).
#
#   cmake -S . -B build-m4 -DCMAKE_TOOLCHAIN_FILE=path/to/wlgen/cmake/arm-none-eabi.cmake        # Cortex-M4F
#   cmake -S . -B build-m0 -DCMAKE_TOOLCHAIN_FILE=... -DWLGEN_ARM_CPU=cortex-m0plus              # Cortex-M0+
#
# WLGEN_ARM_CPU: cortex-m4f (default: -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16) or
# cortex-m0plus (-mcpu=cortex-m0plus -mthumb -mfloat-abi=soft), the flags `wlgen size` measures with.
# WLGEN_ARM_PREFIX: the tool prefix (default arm-none-eabi-, e.g. /opt/gcc-arm/bin/arm-none-eabi-).
# Linking an executable needs your start-up code and linker script (examples/firmware/ shows one);
# CMake's own compiler checks build a static library instead, so they need neither.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(WLGEN_ARM_CPU "cortex-m4f" CACHE STRING "Cortex-M core: cortex-m4f or cortex-m0plus")
set_property(CACHE WLGEN_ARM_CPU PROPERTY STRINGS cortex-m4f cortex-m0plus)
set(WLGEN_ARM_PREFIX "arm-none-eabi-" CACHE STRING "GNU Arm tool prefix")
# try_compile projects re-read this file: pass the choice on to them.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES WLGEN_ARM_CPU WLGEN_ARM_PREFIX)

if(WLGEN_ARM_CPU STREQUAL "cortex-m4f")
  set(_wlgen_arm_flags "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
elseif(WLGEN_ARM_CPU STREQUAL "cortex-m0plus")
  set(_wlgen_arm_flags "-mcpu=cortex-m0plus -mthumb -mfloat-abi=soft")
else()
  message(FATAL_ERROR "WLGEN_ARM_CPU must be cortex-m4f or cortex-m0plus, not '${WLGEN_ARM_CPU}'")
endif()

set(CMAKE_C_COMPILER "${WLGEN_ARM_PREFIX}gcc")
set(CMAKE_CXX_COMPILER "${WLGEN_ARM_PREFIX}g++")
set(CMAKE_ASM_COMPILER "${WLGEN_ARM_PREFIX}gcc")
set(CMAKE_AR "${WLGEN_ARM_PREFIX}ar" CACHE FILEPATH "")
set(CMAKE_RANLIB "${WLGEN_ARM_PREFIX}ranlib" CACHE FILEPATH "")
set(CMAKE_OBJCOPY "${WLGEN_ARM_PREFIX}objcopy" CACHE FILEPATH "")
set(CMAKE_SIZE "${WLGEN_ARM_PREFIX}size" CACHE FILEPATH "")

set(CMAKE_C_FLAGS_INIT "${_wlgen_arm_flags} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT "${_wlgen_arm_flags} -ffunction-sections -fdata-sections")
set(CMAKE_ASM_FLAGS_INIT "${_wlgen_arm_flags}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,--gc-sections")

# No executable can link without start-up code and a linker script: check the compilers on a library.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# Programs (python3, wlgen) from the host; libraries and headers from the target only.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
