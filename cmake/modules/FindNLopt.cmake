# SPDX-License-Identifier: Apache-2.0
# Finds NLopt's C library (nlopt.h, libnlopt) and defines NLopt::nlopt, the target name NLopt's
# own config uses. Used instead of a config search because Debian ships two NLoptConfig.cmake
# (cmake/nlopt and cmake/nlopt_cxx; the second defines only NLopt::nlopt_cxx), and which one
# find_package(NLopt CONFIG) meets first is up to the directory search. Installed beside
# mobidockConfig.cmake, which uses it the same way, so no path of this machine is exported.
include(FindPackageHandleStandardArgs)
find_path(NLopt_INCLUDE_DIR nlopt.h)
find_library(NLopt_LIBRARY NAMES nlopt)
find_package_handle_standard_args(NLopt REQUIRED_VARS NLopt_LIBRARY NLopt_INCLUDE_DIR)
mark_as_advanced(NLopt_INCLUDE_DIR NLopt_LIBRARY)
if(NLopt_FOUND AND NOT TARGET NLopt::nlopt)
  add_library(NLopt::nlopt UNKNOWN IMPORTED)
  set_target_properties(NLopt::nlopt PROPERTIES
    IMPORTED_LOCATION "${NLopt_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${NLopt_INCLUDE_DIR}")
endif()
