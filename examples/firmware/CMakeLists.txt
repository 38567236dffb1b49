# The example firmware, built with the wlgen kit (cmake/wlgen.cmake) for the host or, with the toolchain
# file cmake/arm-none-eabi.cmake, for a Cortex-M4F run on QEMU's mps2-an386 board:
#
#   cmake -S examples/firmware -B build/host && cmake --build build/host && build/host/firmware
#   cmake -S examples/firmware -B build/m4 -DCMAKE_TOOLCHAIN_FILE="$PWD/cmake/arm-none-eabi.cmake"
#   cmake --build build/m4 && cmake --build build/m4 --target run      # qemu-system-arm -M mps2-an386 ...
cmake_minimum_required(VERSION 3.16)
project(wlgen_firmware_example C)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE MinSizeRel CACHE STRING "Build type (firmware: optimised for size)" FORCE)
endif()

set(WLGEN_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../.." CACHE PATH "the wlgen checkout (cmake/, targets/)")
include("${WLGEN_DIR}/cmake/wlgen.cmake")

# The rover's kinematics and runtime: generated into the build folder, rebuilt when the file changes.
wlgen_generate(TARGET rover_kinematics VEHICLES "${WLGEN_DIR}/vehicles/rocky8.yaml")

add_executable(firmware main.c motors.c console.c)
target_link_libraries(firmware PRIVATE rover_kinematics)
set_target_properties(firmware PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(firmware PRIVATE -Wall -Wextra -Werror -Wdouble-promotion)
endif()

if(CMAKE_CROSSCOMPILING)
  # The board: QEMU's mps2-an386 (a Cortex-M4F), start-up code, linker script and semihosting console of
  # targets/ (on your board: the vendor's start-up file and linker script, a UART for the console).
  set(board "${WLGEN_DIR}/targets")
  target_sources(firmware PRIVATE "${board}/startup_m4.c" "${board}/semihost.c")
  target_include_directories(firmware PRIVATE "${board}")
  target_compile_definitions(firmware PRIVATE FIRMWARE_SEMIHOSTING)
  target_link_options(firmware PRIVATE -nostartfiles "-T${board}/mps2_an386.ld")
  set_target_properties(firmware PROPERTIES SUFFIX ".elf")
  find_program(QEMU_SYSTEM_ARM qemu-system-arm)
  add_custom_target(run
    COMMAND "${QEMU_SYSTEM_ARM}" -M mps2-an386 -cpu cortex-m4 -nographic -monitor none -serial none
            -semihosting-config enable=on,target=native -kernel "$<TARGET_FILE:firmware>"
    DEPENDS firmware USES_TERMINAL VERBATIM)
else()
  add_custom_target(run COMMAND "$<TARGET_FILE:firmware>" DEPENDS firmware USES_TERMINAL VERBATIM)
endif()
