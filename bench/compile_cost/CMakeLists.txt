# Compile-cost benchmark: a USER's project consuming the installed anydim package (find_package).
# Not part of anydim's own build (bench/CMakeLists.txt globs bench/*.cpp only); driven by ./run,
# which installs anydim into a temporary prefix and builds each TU's object target on its own.
#
# Every *.cpp here is one consumer translation unit, compiled into an OBJECT library of the same name
# (nothing is linked: only the compile is measured). Flags: the build type's (Release: -O3 -DNDEBUG)
# plus the strict warnings anydim's own programs use.
cmake_minimum_required(VERSION 3.25)
project(anydim_compile_cost LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ANYDIM_CC_PRECOMPILED "Link anydim::precompiled into every TU when the package provides it" OFF)
set(ANYDIM_CC_ONLY "" CACHE STRING "Configure this TU only (file name without .cpp); empty: all")

find_package(anydim CONFIG REQUIRED)

# What a user links: the library plus the optional parts the package was installed with.
set(_anydim_libs anydim::anydim)
foreach(_part suitesparse cgal tbb)
  if(TARGET anydim::${_part})
    list(APPEND _anydim_libs anydim::${_part})
  endif()
endforeach()

# --precompiled (reserved): a package that ships precompiled instantiations exports
# anydim::precompiled; the TUs then compile against it (its usage requirements, e.g. the macro that
# switches the headers to extern templates). Without it the benchmark stays header-only.
set(ANYDIM_CC_PRECOMPILED_USED OFF CACHE INTERNAL "anydim::precompiled linked")
if(ANYDIM_CC_PRECOMPILED)
  if(TARGET anydim::precompiled)
    list(APPEND _anydim_libs anydim::precompiled)
    set(ANYDIM_CC_PRECOMPILED_USED ON CACHE INTERNAL "anydim::precompiled linked")
  else()
    message(NOTICE "compile_cost: the installed anydim has no anydim::precompiled target; header-only")
  endif()
endif()
message(STATUS "compile_cost: linking ${_anydim_libs}")

file(GLOB _tus CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(_configured "")
foreach(_src ${_tus})
  get_filename_component(_tu ${_src} NAME_WE)
  if(ANYDIM_CC_ONLY AND NOT _tu STREQUAL ANYDIM_CC_ONLY)
    continue()
  endif()
  add_library(${_tu} OBJECT ${_src})
  target_link_libraries(${_tu} PRIVATE ${_anydim_libs})
  target_compile_options(${_tu} PRIVATE -Wall -Wextra -Wpedantic -Werror)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU") # as anydim_strict: g++ 12 false positives in inlined Eigen code
    target_compile_options(${_tu} PRIVATE -Wno-maybe-uninitialized -Wno-array-bounds -Wno-stringop-overflow)
  endif()
  list(APPEND _configured ${_tu})
endforeach()
if(NOT _configured)
  message(FATAL_ERROR "compile_cost: no TU named '${ANYDIM_CC_ONLY}' in ${CMAKE_CURRENT_SOURCE_DIR}")
endif()
# The TU list, in build order, for ./run.
file(WRITE ${CMAKE_BINARY_DIR}/compile_cost_tus.txt "")
foreach(_tu ${_configured})
  file(APPEND ${CMAKE_BINARY_DIR}/compile_cost_tus.txt "${_tu}\n")
endforeach()
