# SPDX-License-Identifier: MIT
# wlgen.cmake: the C that wlgen generates for your vehicles, as a static library of your CMake build.
#
#   include(path/to/wlgen/cmake/wlgen.cmake)
#   wlgen_generate(TARGET rover_kinematics
#                  VEHICLES rover.yaml [more.yaml ...]
#                  [OUTPUT_DIR dir]            # default: ${CMAKE_CURRENT_BINARY_DIR}/<TARGET>
#                  [PRECISION float|double])   # default float (double: WL_DOUBLE, PUBLIC)
#   target_link_libraries(firmware PRIVATE rover_kinematics)
#
# What it does:
# * at configure time, `wlgen generate --list-outputs` names the files (a vehicle's `name:` decides them;
#   a change to a vehicle file re-runs the configure step, so a renamed vehicle is picked up);
# * at build time, `wlgen generate` runs when a vehicle file or wlgen itself (its Python, templates and
#   C library sources) changed; it rewrites only files whose contents change, so only those recompile;
# * builds every .c of OUTPUT_DIR/wl/ and OUTPUT_DIR/<name>/ into a static library with the include
#   folders PUBLIC, C99, and the math library linked PUBLIC: `m` on every toolchain but MSVC, also when
#   cross-compiling (find_library(m) finds nothing there; newlib and picolibc ship libm). Set
#   WLGEN_MATH_LIBRARY to override (empty: link none).
#
# Which wlgen runs: WLGEN_COMMAND if set (a list, e.g. "wlgen" or "python3;-m;wlgen.cli"); otherwise the
# wlgen checkout this file belongs to (../wlgen beside this folder), run by the Python 3 interpreter
# CMake finds (WLGEN_PYTHON to choose one); otherwise `python3 -m wlgen.cli` (an installed wlgen).
include_guard(GLOBAL)

set(_WLGEN_KIT_DIR "${CMAKE_CURRENT_LIST_DIR}")
get_filename_component(_WLGEN_ROOT "${_WLGEN_KIT_DIR}/.." ABSOLUTE)

function(_wlgen_command out_cmd out_deps)
  if(NOT WLGEN_PYTHON)
    find_package(Python3 3.9 COMPONENTS Interpreter QUIET)
    if(Python3_Interpreter_FOUND)
      set(WLGEN_PYTHON "${Python3_EXECUTABLE}" CACHE FILEPATH "Python 3 interpreter that runs wlgen")
    else()
      set(WLGEN_PYTHON python3)
    endif()
  endif()
  set(deps "")
  if(WLGEN_COMMAND)
    set(cmd ${WLGEN_COMMAND})
    execute_process(COMMAND ${WLGEN_PYTHON} -c
      "import os, wlgen; d = os.path.dirname(wlgen.__file__); print(';'.join(os.path.join(r, f) for r, _, fs in os.walk(d) for f in fs if f.endswith(('.py', '.jinja', '.c', '.h'))))"
      OUTPUT_VARIABLE deps OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  elseif(EXISTS "${_WLGEN_ROOT}/wlgen/cli.py")
    # The checkout this kit came with: its wlgen, whatever else is installed.
    set(cmd "${CMAKE_COMMAND}" -E env "PYTHONPATH=${_WLGEN_ROOT}" "${WLGEN_PYTHON}" -m wlgen.cli)
    file(GLOB_RECURSE deps "${_WLGEN_ROOT}/wlgen/*.py")  # the package and its subpackages
    file(GLOB data "${_WLGEN_ROOT}/templates/*.jinja" "${_WLGEN_ROOT}/csrc/*.c" "${_WLGEN_ROOT}/csrc/*.h")
    list(APPEND deps ${data})
  else()
    set(cmd "${WLGEN_PYTHON}" -m wlgen.cli)
    execute_process(COMMAND ${WLGEN_PYTHON} -c
      "import os, wlgen; d = os.path.dirname(wlgen.__file__); print(';'.join(os.path.join(r, f) for r, _, fs in os.walk(d) for f in fs if f.endswith(('.py', '.jinja', '.c', '.h'))))"
      OUTPUT_VARIABLE deps OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  endif()
  set(${out_cmd} "${cmd}" PARENT_SCOPE)
  set(${out_deps} "${deps}" PARENT_SCOPE)
endfunction()

function(wlgen_generate)
  cmake_parse_arguments(W "" "TARGET;OUTPUT_DIR;PRECISION" "VEHICLES" ${ARGN})
  if(W_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "wlgen_generate: unknown arguments: ${W_UNPARSED_ARGUMENTS} "
                        "(expected TARGET <lib> VEHICLES <yaml>... [OUTPUT_DIR dir] [PRECISION float|double])")
  endif()
  if(NOT W_TARGET)
    message(FATAL_ERROR "wlgen_generate: TARGET <library name> is required")
  endif()
  if(NOT W_VEHICLES)
    message(FATAL_ERROR "wlgen_generate(${W_TARGET}): VEHICLES <vehicle.yaml>... is required")
  endif()
  if(NOT W_PRECISION)
    set(W_PRECISION float)
  endif()
  if(NOT W_PRECISION MATCHES "^(float|double)$")
    message(FATAL_ERROR "wlgen_generate(${W_TARGET}): PRECISION must be float or double, not '${W_PRECISION}'")
  endif()
  if(NOT W_OUTPUT_DIR)
    set(W_OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/${W_TARGET}")
  endif()
  get_filename_component(outdir "${W_OUTPUT_DIR}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_BINARY_DIR}")
  # generate owns its folder (with --prune it removes the files it wrote that are no longer produced, a renamed
  # vehicle's old folder among them): one call a folder.
  get_property(used GLOBAL PROPERTY _WLGEN_OUTPUT_DIRS)
  if("${outdir}" IN_LIST used)
    message(FATAL_ERROR "wlgen_generate(${W_TARGET}): OUTPUT_DIR ${outdir} is already used by another "
                        "wlgen_generate; give each its own folder, or list all the vehicles in one call")
  endif()
  set_property(GLOBAL APPEND PROPERTY _WLGEN_OUTPUT_DIRS "${outdir}")

  set(vehicle_files "")
  foreach(v IN LISTS W_VEHICLES)
    get_filename_component(abs "${v}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    if(NOT EXISTS "${abs}")
      message(FATAL_ERROR "wlgen_generate(${W_TARGET}): vehicle file ${v} not found (looked for ${abs})")
    endif()
    list(APPEND vehicle_files "${abs}")
  endforeach()

  _wlgen_command(cmd wlgen_deps)
  # A vehicle's name decides its files: re-configure when a vehicle file or wlgen changes.
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${vehicle_files} ${wlgen_deps})
  execute_process(COMMAND ${cmd} generate --list-outputs ${W_VEHICLES} -o "${outdir}"
                  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE listed ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    string(STRIP "${err}" err)
    message(FATAL_ERROR "wlgen_generate(${W_TARGET}): `wlgen generate --list-outputs` failed (${rc}):\n${err}")
  endif()
  string(REPLACE "\n" ";" outputs "${listed}")
  list(FILTER outputs EXCLUDE REGEX "^$")
  set(sources ${outputs})
  list(FILTER sources INCLUDE REGEX "\\.c$")
  set(include_dirs "")
  foreach(f IN LISTS outputs)
    get_filename_component(d "${f}" DIRECTORY)
    list(APPEND include_dirs "${d}")
  endforeach()
  list(REMOVE_DUPLICATES include_dirs)

  # The stamp is the custom command's output: the generated files keep their mtime when unchanged, so
  # they cannot be; they are byproducts (Ninja then skips recompiling what did not change).
  set(stamp "${CMAKE_CURRENT_BINARY_DIR}/${W_TARGET}.wlgen-stamp")
  list(JOIN W_VEHICLES " " names)
  add_custom_command(
    OUTPUT "${stamp}"
    BYPRODUCTS ${outputs} "${outdir}/.wlgen-manifest"
    COMMAND ${cmd} generate --prune ${W_VEHICLES} -o "${outdir}"
    COMMAND "${CMAKE_COMMAND}" -E touch "${stamp}"
    DEPENDS ${vehicle_files} ${wlgen_deps}
    WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
    COMMENT "wlgen: generating ${W_TARGET} from ${names}"
    VERBATIM)
  add_custom_target(${W_TARGET}_generate DEPENDS "${stamp}")

  add_library(${W_TARGET} STATIC ${outputs})
  add_dependencies(${W_TARGET} ${W_TARGET}_generate)
  set_source_files_properties(${outputs} PROPERTIES GENERATED TRUE)
  set_target_properties(${W_TARGET} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                                               LINKER_LANGUAGE C)
  target_include_directories(${W_TARGET} PUBLIC ${include_dirs})
  if(W_PRECISION STREQUAL "double")
    target_compile_definitions(${W_TARGET} PUBLIC WL_DOUBLE)
  endif()
  if(DEFINED WLGEN_MATH_LIBRARY)
    set(libm "${WLGEN_MATH_LIBRARY}")
  elseif(MSVC)
    set(libm "")
  else()
    set(libm m)
  endif()
  if(libm)
    target_link_libraries(${W_TARGET} PUBLIC ${libm})
  endif()
  set_property(TARGET ${W_TARGET} PROPERTY WLGEN_OUTPUT_DIR "${outdir}")
endfunction()
