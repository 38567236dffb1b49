# SPDX-License-Identifier: MIT
# wlgenConfigVersion.cmake: the kit's version for find_package(wlgen <version>), read from the __version__ of the
# wlgen package it belongs to (wlgen/__init__.py: ../wlgen/ in a checkout, ../ when pip-installed), so it is
# always the version of the wlgen that runs. Compatible: the same major version and at least the one asked for
# (a 0.x release: the same minor version, as 0.x releases may change the C API).
set(_wlgen_init "${CMAKE_CURRENT_LIST_DIR}/../wlgen/__init__.py")
if(NOT EXISTS "${_wlgen_init}")
  set(_wlgen_init "${CMAKE_CURRENT_LIST_DIR}/../__init__.py")
endif()
set(PACKAGE_VERSION "")
if(EXISTS "${_wlgen_init}")
  file(STRINGS "${_wlgen_init}" _wlgen_line REGEX "^__version__ = \"[^\"]+\"" LIMIT_COUNT 1)
  string(REGEX REPLACE "^__version__ = \"([^\"]+)\".*" "\\1" PACKAGE_VERSION "${_wlgen_line}")
endif()
if(PACKAGE_VERSION STREQUAL "")
  set(PACKAGE_VERSION_UNSUITABLE TRUE)
  set(PACKAGE_VERSION "0")
  return()
endif()
set(PACKAGE_VERSION_COMPATIBLE FALSE)
set(PACKAGE_VERSION_EXACT FALSE)
if(NOT PACKAGE_FIND_VERSION)
  set(PACKAGE_VERSION_COMPATIBLE TRUE)
elseif(NOT PACKAGE_VERSION VERSION_LESS PACKAGE_FIND_VERSION)
  string(REGEX MATCH "^[0-9]+" _wlgen_major "${PACKAGE_VERSION}")
  string(REGEX MATCH "^[0-9]+\\.[0-9]+" _wlgen_minor "${PACKAGE_VERSION}")
  if(_wlgen_major STREQUAL PACKAGE_FIND_VERSION_MAJOR
     AND (NOT _wlgen_major STREQUAL "0" OR _wlgen_minor STREQUAL "${PACKAGE_FIND_VERSION_MAJOR}.${PACKAGE_FIND_VERSION_MINOR}"))
    set(PACKAGE_VERSION_COMPATIBLE TRUE)
  endif()
  if(PACKAGE_VERSION VERSION_EQUAL PACKAGE_FIND_VERSION)
    set(PACKAGE_VERSION_EXACT TRUE)
  endif()
endif()
