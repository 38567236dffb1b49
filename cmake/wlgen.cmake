# SPDX-License-Identifier: MIT
# wlgen.cmake: the C that wlgen generates for your vehicles, as a static library of your CMake build.
#
#   include(path/to/wlgen/cmake/wlgen.cmake)   # or find_package(wlgen CONFIG REQUIRED) (wlgenConfig.cmake)
#   wlgen_generate(TARGET rover_kinematics
#                  VEHICLES rover.yaml [more.yaml ...]
#                  [OUTPUT_DIR dir]            # default: ${CMAKE_CURRENT_BINARY_DIR}/<TARGET>
#                  [PRECISION float|double]    # default float (double: WL_DOUBLE, PUBLIC)
#                  [FEATURES all|position|velocity])  # default all; position: WL_NO_TWO_ARC, velocity:
#                                              # WL_NO_POSITION (PUBLIC; what each leaves out: docs/c-api.md)
#   (and, PUBLIC, the wheel-module macros the vehicles allow, from `wlgen generate --list-defines`:
#   WL_NO_OWN_RANGES when no wheel has its own steer range, WL_NO_STEER_OFFSETS when none has an offset)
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
# Which wlgen runs, found once per configure and checked with `--version`:
# * WLGEN_COMMAND if set (a list, e.g. "wlgen" or "python3;-m;wlgen.cli"), else WLGEN_EXECUTABLE if set (the
#   `wlgen` program, e.g. /path/to/venv/bin/wlgen);
# * a pip-installed kit (this file in site-packages/wlgen/cmake/): the wlgen of the environment it is installed
#   in, located from this file's own path (<prefix>/bin/wlgen, Scripts/wlgen.exe, or that environment's python),
#   so no virtual environment needs to be active;
# * a checkout's kit (../wlgen beside this folder): that checkout's wlgen, with PYTHONPATH set to it, run by
#   WLGEN_PYTHON if set, else the python of a .venv/ or venv/ in the checkout, else the Python 3 CMake finds;
# * otherwise `wlgen` on PATH.
# None of them works: configuring stops with one message saying to set WLGEN_EXECUTABLE.
include_guard(GLOBAL)

# In the cache, not the including directory's scope: wlgen_generate may be called from a parent directory (the
# repository added with FetchContent or add_subdirectory).
set(_WLGEN_KIT_DIR "${CMAKE_CURRENT_LIST_DIR}" CACHE INTERNAL "wlgen's CMake kit")
get_filename_component(_wlgen_root "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)
set(_WLGEN_ROOT "${_wlgen_root}" CACHE INTERNAL "the folder above wlgen's CMake kit")
set(WLGEN_EXECUTABLE "" CACHE FILEPATH "The wlgen program the CMake kit runs (empty: found from the kit's place)")

# The files of a wlgen package folder (its Python, templates and C library sources): what regeneration depends on.
function(_wlgen_package_files pkg out)
  file(GLOB_RECURSE files "${pkg}/*.py" "${pkg}/*.jinja" "${pkg}/*.c" "${pkg}/*.h")
  set(${out} "${files}" PARENT_SCOPE)
endfunction()

# Does this command run a wlgen (`--version` prints "wlgen ...")?
function(_wlgen_works out)
  execute_process(COMMAND ${ARGN} --version RESULT_VARIABLE rc OUTPUT_VARIABLE text ERROR_QUIET)
  if(rc EQUAL 0 AND text MATCHES "^wlgen ")
    set(${out} TRUE PARENT_SCOPE)
  else()
    set(${out} FALSE PARENT_SCOPE)
  endif()
endfunction()

function(_wlgen_command out_cmd out_deps)
  get_property(done GLOBAL PROPERTY _WLGEN_CMD_DONE)
  if(done)
    get_property(cmd GLOBAL PROPERTY _WLGEN_CMD)
    get_property(deps GLOBAL PROPERTY _WLGEN_DEPS)
    set(${out_cmd} "${cmd}" PARENT_SCOPE)
    set(${out_deps} "${deps}" PARENT_SCOPE)
    return()
  endif()
  set(cmd "")
  set(deps "")
  set(tried "")
  if(WLGEN_COMMAND OR WLGEN_EXECUTABLE)
    if(WLGEN_COMMAND)
      set(candidate ${WLGEN_COMMAND})
    else()
      set(candidate "${WLGEN_EXECUTABLE}")
    endif()
    _wlgen_works(ok ${candidate})
    if(ok)
      set(cmd ${candidate})
      execute_process(COMMAND ${candidate} --cmake-dir OUTPUT_VARIABLE its_kit OUTPUT_STRIP_TRAILING_WHITESPACE
                      ERROR_QUIET)
      if(its_kit AND EXISTS "${its_kit}/../cli.py")
        _wlgen_package_files("${its_kit}/.." deps)  # an installed wlgen: its package folder
      elseif(its_kit AND EXISTS "${its_kit}/../wlgen/cli.py")
        _wlgen_package_files("${its_kit}/../wlgen" deps)  # a checkout: the package, templates and C library
        _wlgen_package_files("${its_kit}/../templates" more)
        _wlgen_package_files("${its_kit}/../csrc" more2)
        list(APPEND deps ${more} ${more2})
      endif()
    else()
      list(APPEND tried "${candidate}")
    endif()
  elseif(EXISTS "${_WLGEN_KIT_DIR}/../cli.py")
    # Installed: this folder is site-packages/wlgen/cmake (POSIX: <prefix>/lib/pythonX.Y/site-packages; Windows:
    # <prefix>/Lib/site-packages). The scripts and the interpreter of that environment are in <prefix>.
    get_filename_component(site "${_WLGEN_KIT_DIR}/../.." ABSOLUTE)
    get_filename_component(prefix3 "${site}/../.." ABSOLUTE)
    get_filename_component(prefix4 "${site}/../../.." ABSOLUTE)
    set(candidates "")
    foreach(prefix IN ITEMS "${prefix4}" "${prefix3}")
      foreach(script IN ITEMS bin/wlgen Scripts/wlgen.exe)
        if(EXISTS "${prefix}/${script}")
          list(APPEND candidates "${prefix}/${script}")
        endif()
      endforeach()
    endforeach()
    foreach(candidate IN LISTS candidates)
      _wlgen_works(ok "${candidate}")
      if(ok)
        set(cmd "${candidate}")
        break()
      endif()
      list(APPEND tried "${candidate}")
    endforeach()
    if(NOT cmd)
      # No script (an install without one, a copied site-packages): an interpreter with that site-packages.
      set(pythons "")
      foreach(prefix IN ITEMS "${prefix4}" "${prefix3}")
        foreach(py IN ITEMS bin/python3 bin/python Scripts/python.exe)
          if(EXISTS "${prefix}/${py}")
            list(APPEND pythons "${prefix}/${py}")
          endif()
        endforeach()
      endforeach()
      foreach(py IN LISTS pythons)
        set(candidate "${CMAKE_COMMAND}" -E env "PYTHONPATH=${site}" "${py}" -m wlgen.cli)
        _wlgen_works(ok ${candidate})
        if(ok)
          set(cmd ${candidate})
          break()
        endif()
        list(APPEND tried "${py} -m wlgen.cli")
      endforeach()
    endif()
    if(cmd)
      _wlgen_package_files("${_WLGEN_KIT_DIR}/.." deps)
    endif()
  elseif(EXISTS "${_WLGEN_ROOT}/wlgen/cli.py")
    # The checkout this kit came with: its wlgen, whatever else is installed.
    set(pythons "")
    if(WLGEN_PYTHON)
      list(APPEND pythons "${WLGEN_PYTHON}")
    else()
      foreach(py IN ITEMS .venv/bin/python venv/bin/python .venv/Scripts/python.exe venv/Scripts/python.exe)
        if(EXISTS "${_WLGEN_ROOT}/${py}")
          list(APPEND pythons "${_WLGEN_ROOT}/${py}")
        endif()
      endforeach()
      find_package(Python3 3.9 COMPONENTS Interpreter QUIET)
      if(Python3_Interpreter_FOUND)
        list(APPEND pythons "${Python3_EXECUTABLE}")
      endif()
    endif()
    foreach(py IN LISTS pythons)
      set(candidate "${CMAKE_COMMAND}" -E env "PYTHONPATH=${_WLGEN_ROOT}" "${py}" -m wlgen.cli)
      _wlgen_works(ok ${candidate})
      if(ok)
        set(cmd ${candidate})
        set(WLGEN_PYTHON "${py}" CACHE FILEPATH "Python 3 interpreter that runs wlgen")
        break()
      endif()
      list(APPEND tried "${py} -m wlgen.cli (with PYTHONPATH=${_WLGEN_ROOT})")
    endforeach()
    if(cmd)
      _wlgen_package_files("${_WLGEN_ROOT}/wlgen" deps)
      file(GLOB data "${_WLGEN_ROOT}/templates/*.jinja" "${_WLGEN_ROOT}/csrc/*.c" "${_WLGEN_ROOT}/csrc/*.h")
      list(APPEND deps ${data})
    endif()
  endif()
  if(NOT cmd AND NOT WLGEN_COMMAND AND NOT WLGEN_EXECUTABLE)
    unset(_WLGEN_ON_PATH CACHE)
    find_program(_WLGEN_ON_PATH wlgen)
    if(_WLGEN_ON_PATH)
      _wlgen_works(ok "${_WLGEN_ON_PATH}")
      if(ok)
        set(cmd "${_WLGEN_ON_PATH}")
      else()
        list(APPEND tried "${_WLGEN_ON_PATH}")
      endif()
    else()
      list(APPEND tried "wlgen on PATH")
    endif()
  endif()
  if(NOT cmd)
    list(JOIN tried ", " tried)
    message(FATAL_ERROR "wlgen: no working wlgen for the CMake kit in ${_WLGEN_KIT_DIR} (tried: ${tried}); "
                        "set WLGEN_EXECUTABLE to the wlgen program, e.g. "
                        "cmake -DWLGEN_EXECUTABLE=/path/to/venv/bin/wlgen ... (with that environment active, "
                        "`command -v wlgen` prints the path)")
  endif()
  set_property(GLOBAL PROPERTY _WLGEN_CMD_DONE TRUE)
  set_property(GLOBAL PROPERTY _WLGEN_CMD "${cmd}")
  set_property(GLOBAL PROPERTY _WLGEN_DEPS "${deps}")
  set(${out_cmd} "${cmd}" PARENT_SCOPE)
  set(${out_deps} "${deps}" PARENT_SCOPE)
endfunction()

function(wlgen_generate)
  cmake_parse_arguments(W "" "TARGET;OUTPUT_DIR;PRECISION;FEATURES" "VEHICLES" ${ARGN})
  if(W_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "wlgen_generate: unknown arguments: ${W_UNPARSED_ARGUMENTS} "
                        "(expected TARGET <lib> VEHICLES <yaml>... [OUTPUT_DIR dir] [PRECISION float|double] "
                        "[FEATURES all|position|velocity])")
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
  if(NOT W_FEATURES)
    set(W_FEATURES all)
  endif()
  if(NOT W_FEATURES MATCHES "^(all|position|velocity)$")
    message(FATAL_ERROR "wlgen_generate(${W_TARGET}): FEATURES must be all, position (no 2-arc) or velocity "
                        "(velocity driving only), not '${W_FEATURES}'")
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
  # The wheel-module macros these vehicles allow (WL_NO_OWN_RANGES, WL_NO_STEER_OFFSETS): code none of them runs.
  execute_process(COMMAND ${cmd} generate --list-defines ${W_VEHICLES} -o "${outdir}"
                  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE leave_out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    string(STRIP "${err}" err)
    message(FATAL_ERROR "wlgen_generate(${W_TARGET}): `wlgen generate --list-defines` failed (${rc}):\n${err}")
  endif()
  string(REPLACE "\n" ";" leave_out "${leave_out}")
  list(FILTER leave_out EXCLUDE REGEX "^$")
  string(REPLACE "\n" ";" outputs "${listed}")
  list(FILTER outputs EXCLUDE REGEX "^$")
  set(sources ${outputs})
  list(FILTER sources INCLUDE REGEX "\\.c$")
  set(include_dirs "")
  set(c_files ${outputs})
  list(FILTER c_files INCLUDE REGEX "\\.[ch]$")  # not library.json (PlatformIO's), at the folder's top
  foreach(f IN LISTS c_files)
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
  if(leave_out)
    target_compile_definitions(${W_TARGET} PUBLIC ${leave_out})
  endif()
  if(W_FEATURES STREQUAL "position")
    target_compile_definitions(${W_TARGET} PUBLIC WL_NO_TWO_ARC)
  elseif(W_FEATURES STREQUAL "velocity")
    target_compile_definitions(${W_TARGET} PUBLIC WL_NO_POSITION)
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
