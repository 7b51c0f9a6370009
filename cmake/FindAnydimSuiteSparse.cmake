# FindAnydimSuiteSparse: SuiteSparse 5.x (Debian 12 ships 5.12 with no CMake config and no pkg-config).
# Imported targets: AnydimSuiteSparse::cholmod, ::spqr, ::umfpack, ::config. Each library is found
# separately and a missing one fails the whole find (CGAL's module silently drops libraries).
include(FindPackageHandleStandardArgs)
find_path(AnydimSuiteSparse_INCLUDE_DIR NAMES cholmod.h PATH_SUFFIXES suitesparse)
set(_anydim_ss_vars AnydimSuiteSparse_INCLUDE_DIR)
foreach(_lib cholmod spqr umfpack suitesparseconfig)
  find_library(AnydimSuiteSparse_${_lib}_LIBRARY NAMES ${_lib})
  list(APPEND _anydim_ss_vars AnydimSuiteSparse_${_lib}_LIBRARY)
endforeach()
find_package_handle_standard_args(AnydimSuiteSparse REQUIRED_VARS ${_anydim_ss_vars})
if(AnydimSuiteSparse_FOUND)
  foreach(_lib cholmod spqr umfpack suitesparseconfig)
    set(_name ${_lib})
    if(_lib STREQUAL "suitesparseconfig")
      set(_name config)
    endif()
    if(NOT TARGET AnydimSuiteSparse::${_name})
      add_library(AnydimSuiteSparse::${_name} UNKNOWN IMPORTED)
      set_target_properties(AnydimSuiteSparse::${_name} PROPERTIES
        IMPORTED_LOCATION "${AnydimSuiteSparse_${_lib}_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${AnydimSuiteSparse_INCLUDE_DIR}")
    endif()
  endforeach()
endif()
mark_as_advanced(${_anydim_ss_vars})
