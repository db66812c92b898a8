# SPDX-License-Identifier: Apache-2.0
# Finds GeographicLib and defines GeographicLib::GeographicLib (the name GeographicLib 2's own
# config uses). Debian 12 ships GeographicLib 1.52 with only a find module that sets variables
# (an absolute library path, which an exported static library would carry into downstream
# projects). Installed beside mobidockConfig.cmake, which uses it the same way.
include(FindPackageHandleStandardArgs)
find_path(GeographicLib_INCLUDE_DIR GeographicLib/LocalCartesian.hpp)
find_library(GeographicLib_LIBRARY NAMES GeographicLib Geographic)
find_package_handle_standard_args(GeographicLib REQUIRED_VARS GeographicLib_LIBRARY GeographicLib_INCLUDE_DIR)
mark_as_advanced(GeographicLib_INCLUDE_DIR GeographicLib_LIBRARY)
if(GeographicLib_FOUND AND NOT TARGET GeographicLib::GeographicLib)
  add_library(GeographicLib::GeographicLib UNKNOWN IMPORTED)
  set_target_properties(GeographicLib::GeographicLib PROPERTIES
    IMPORTED_LOCATION "${GeographicLib_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${GeographicLib_INCLUDE_DIR}")
endif()
