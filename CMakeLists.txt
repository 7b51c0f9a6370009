cmake_minimum_required(VERSION 3.25)
project(anydim VERSION 0.1.0 DESCRIPTION "Dimension-agnostic physics kernels for animation" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE) # CGAL and every benchmark want Release
endif()

set(ANYDIM_TOP_LEVEL OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(ANYDIM_TOP_LEVEL ON)
endif()
option(ANYDIM_BUILD_TESTS "Build the test suite" ${ANYDIM_TOP_LEVEL})
option(ANYDIM_BUILD_EXAMPLES "Build the examples" ${ANYDIM_TOP_LEVEL})
option(ANYDIM_BUILD_BENCH "Build the benchmarks" ${ANYDIM_TOP_LEVEL})
option(ANYDIM_INSTALL "Generate the install target" ${ANYDIM_TOP_LEVEL})
set(ANYDIM_SANITIZE "" CACHE STRING "Sanitizers for tests/examples, e.g. address,undefined")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---- dependencies -------------------------------------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(AnydimSuiteSparse QUIET)
find_package(CGAL QUIET)
find_package(TBB QUIET CONFIG)
find_package(nlohmann_json 3 QUIET CONFIG)
find_package(Boost 1.74 QUIET)
find_package(ZLIB QUIET)

# ---- the header-only library ----------------------------------------------------------------------
file(GLOB_RECURSE ANYDIM_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/include/anydim/*.hpp)
add_library(anydim INTERFACE)
add_library(anydim::anydim ALIAS anydim)
target_sources(anydim INTERFACE FILE_SET HEADERS BASE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/include FILES ${ANYDIM_HEADERS})
target_compile_features(anydim INTERFACE cxx_std_20)
target_link_libraries(anydim INTERFACE Eigen3::Eigen)
set(ANYDIM_EXPORTED anydim)

# Optional parts: small interface targets that switch features on (STYLE: CGAL_Eigen3_support).
macro(anydim_optional name)
  add_library(anydim_${name} INTERFACE)
  add_library(anydim::${name} ALIAS anydim_${name})
  set_target_properties(anydim_${name} PROPERTIES EXPORT_NAME ${name})
  list(APPEND ANYDIM_EXPORTED anydim_${name})
endmacro()

set(ANYDIM_HAS_SUITESPARSE ${AnydimSuiteSparse_FOUND})
if(ANYDIM_HAS_SUITESPARSE)
  anydim_optional(suitesparse)
  target_link_libraries(anydim_suitesparse INTERFACE anydim AnydimSuiteSparse::cholmod AnydimSuiteSparse::spqr
                                                     AnydimSuiteSparse::umfpack AnydimSuiteSparse::config)
  target_compile_definitions(anydim_suitesparse INTERFACE ANYDIM_HAS_SUITESPARSE)
endif()
set(ANYDIM_HAS_CGAL ${CGAL_FOUND})
if(ANYDIM_HAS_CGAL)
  anydim_optional(cgal)
  target_link_libraries(anydim_cgal INTERFACE anydim CGAL::CGAL)
  target_compile_definitions(anydim_cgal INTERFACE ANYDIM_HAS_CGAL)
endif()
set(ANYDIM_HAS_TBB ${TBB_FOUND})
if(ANYDIM_HAS_TBB)
  anydim_optional(tbb)
  target_link_libraries(anydim_tbb INTERFACE anydim TBB::tbb)
  target_compile_definitions(anydim_tbb INTERFACE ANYDIM_HAS_TBB)
endif()
set(ANYDIM_HAS_JSON ${nlohmann_json_FOUND})
if(ANYDIM_HAS_JSON)
  anydim_optional(json)
  target_link_libraries(anydim_json INTERFACE anydim nlohmann_json::nlohmann_json)
  target_compile_definitions(anydim_json INTERFACE ANYDIM_HAS_JSON)
endif()
set(ANYDIM_HAS_ZLIB ${ZLIB_FOUND})
if(ANYDIM_HAS_ZLIB)
  anydim_optional(zlib) # compressed binary VTU frames (mesh/io/vtu_appended.hpp)
  target_link_libraries(anydim_zlib INTERFACE anydim ZLIB::ZLIB)
  target_compile_definitions(anydim_zlib INTERFACE ANYDIM_HAS_ZLIB)
endif()

# Everything our own programs link: the library plus every optional part that was found.
add_library(anydim_all INTERFACE)
target_link_libraries(anydim_all INTERFACE ${ANYDIM_EXPORTED})
if(Boost_FOUND)
  target_link_libraries(anydim_all INTERFACE Boost::headers)
endif()

# Warnings are errors in our own code; third-party headers come in as SYSTEM (imported targets).
function(anydim_strict target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # g++ 12 reports false positives inside inlined Eigen/CGAL code at -O2+ (GCC bug 105562 family).
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized -Wno-array-bounds -Wno-stringop-overflow)
  endif()
  if(ANYDIM_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${ANYDIM_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE -fsanitize=${ANYDIM_SANITIZE})
    if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
      # third-party template code (CGAL, Boost) is not instrumented: cmake/sanitizer_ignorelist.txt
      target_compile_options(${target} PRIVATE -fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/cmake/sanitizer_ignorelist.txt)
    endif()
  endif()
endfunction()

# A program of ours (example or benchmark): strict warnings, links everything found.
# Programs that include anydim/precompiled.hpp or one of its halves (directly or through the connect
# scenes' headers)
# link anydim::precompiled; the others (the flagship demo among them) do not wait for it.
function(anydim_program target)
  add_executable(${target} ${ARGN})
  target_link_libraries(${target} PRIVATE anydim_all)
  if(TARGET anydim_precompiled)
    foreach(_src ${ARGN})
      file(STRINGS ${_src} _uses REGEX "#include [<\"](anydim/precompiled(/elastic|/fluid)?|connect_common|connect_toy_scene)\\.hpp")
      if(_uses)
        target_link_libraries(${target} PRIVATE anydim_precompiled)
        break()
      endif()
    endforeach()
  endif()
  anydim_strict(${target})
  anydim_use_pch(${target})
endfunction()

# ---- optional compiled mode: anydim::precompiled ---------------------------------------------------
# A static library with the common instantiations (include/anydim/precompiled.hpp); linking it defines
# ANYDIM_PRECOMPILED, which turns that header's instantiations into extern declarations. It carries
# every optional part that was found (PUBLIC), so its TUs and its consumers see the same definitions.
option(ANYDIM_BUILD_PRECOMPILED "Build the anydim::precompiled static library" ${ANYDIM_TOP_LEVEL})
if(ANYDIM_BUILD_PRECOMPILED)
  file(GLOB _precompiled_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/precompiled/*.cpp)
  add_library(anydim_precompiled STATIC ${_precompiled_srcs})
  add_library(anydim::precompiled ALIAS anydim_precompiled)
  set_target_properties(anydim_precompiled PROPERTIES EXPORT_NAME precompiled POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(anydim_precompiled PUBLIC ${ANYDIM_EXPORTED})
  target_compile_definitions(anydim_precompiled INTERFACE ANYDIM_PRECOMPILED)
  anydim_strict(anydim_precompiled)
  list(APPEND ANYDIM_EXPORTED anydim_precompiled)
endif()

# ---- precompiled headers for our own tests, examples and benchmarks ---------------------------------
# Every module umbrella header (anydim/<module>.hpp) compiled once per flavour -- with the compiled
# mode (ANYDIM_PRECOMPILED: the library's extern declarations) and header-only -- and reused by each
# program of that flavour (clang builds the PCH with -fpch-instantiate-templates, so the
# instantiations the headers' inline code needs are made once, too). Measured on a connect example
# (clang 14 -O3): 15.5 -> 6.1 s CPU. Users' TUs are unaffected; the header self-containment check and
# the must-not-compile cases do not use it.
option(ANYDIM_PCH "Compile anydim's own tests, examples and benchmarks with a precompiled header" ON)
file(GLOB _anydim_umbrellas CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/include/anydim/*.hpp)
set(_anydim_pch_headers)
foreach(_h ${_anydim_umbrellas})
  get_filename_component(_hn ${_h} NAME)
  if(_hn STREQUAL "scene.hpp")
    continue() # nlohmann/json.hpp: only the TUs that read scene files parse it
  endif()
  list(APPEND _anydim_pch_headers <anydim/${_hn}>)
endforeach()
function(anydim_pch_host name)
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/${name}.cpp CONTENT "// precompiled-header host\n")
  add_library(${name} OBJECT ${CMAKE_CURRENT_BINARY_DIR}/${name}.cpp)
  target_link_libraries(${name} PRIVATE anydim_all)
  target_compile_definitions(${name} PRIVATE ${ARGN}) # not a link: the PCH need not wait for the library
  anydim_strict(${name})
  target_precompile_headers(${name} PRIVATE ${_anydim_pch_headers})
endfunction()
# Sanitizer builds: the test executables of these modules compile at -O0. Their suites run in
# seconds unoptimised, so -O1 buys nothing at run time; measured ASan + UBSan, clang 14, one TU each
# (compile CPU s at -O1 -> -O0, run s -O1 -> -O0): mesh 109 -> 49, 0.9 -> 9.7; grid 33 -> 13,
# 0.3 -> 1.3; elastic 35 -> 19, 0.3 -> 1.1; core 20 -> 9, 0.7 -> 3.9; kernel 3.4 -> 1.4, 0.1 -> 0.1.
# Not the others: solver 69 -> 20 s to compile but 6.6 -> 80 s to run, particles 3.8 -> 54 s,
# baseline 2.7 -> 32 s, and connect, contact, curlflow, fluid, integrate run 25-84 s already at -O1.
set(ANYDIM_SANITIZE_O0_MODULES "core;grid;kernel;elastic;mesh" CACHE STRING
    "Sanitizer builds: modules whose test executables compile at -O0")
if(ANYDIM_PCH)
  anydim_pch_host(anydim_pch_header_only)
  if(TARGET anydim_precompiled)
    anydim_pch_host(anydim_pch_library ANYDIM_PRECOMPILED)
  endif()
  if(ANYDIM_SANITIZE AND ANYDIM_SANITIZE_O0_MODULES)
    anydim_pch_host(anydim_pch_header_only_O0) # a PCH must be built at its users' -O level
    target_compile_options(anydim_pch_header_only_O0 PRIVATE -O0)
  endif()
endif()
# Gives `target` the precompiled header of its flavour (whether it links anydim::precompiled).
function(anydim_use_pch target)
  if(NOT ANYDIM_PCH)
    return()
  endif()
  get_target_property(_libs ${target} LINK_LIBRARIES)
  get_target_property(_opts ${target} COMPILE_OPTIONS)
  if(TARGET anydim_pch_header_only_O0 AND "-O0" IN_LIST _opts)
    target_precompile_headers(${target} REUSE_FROM anydim_pch_header_only_O0)
  elseif(TARGET anydim_pch_library AND "anydim_precompiled" IN_LIST _libs)
    target_precompile_headers(${target} REUSE_FROM anydim_pch_library)
  else()
    target_precompile_headers(${target} REUSE_FROM anydim_pch_header_only)
  endif()
endfunction()

if(ANYDIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ANYDIM_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(ANYDIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
option(ANYDIM_BUILD_APPS "Build the scene runner `anydim` (apps/)" ${ANYDIM_TOP_LEVEL})
if(ANYDIM_BUILD_APPS)
  add_subdirectory(apps)
endif()

# ---- install + export -----------------------------------------------------------------------------
if(ANYDIM_INSTALL)
  set(ANYDIM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/anydim)
  install(TARGETS ${ANYDIM_EXPORTED} EXPORT anydimTargets FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT anydimTargets NAMESPACE anydim:: DESTINATION ${ANYDIM_CMAKE_DIR})
  configure_package_config_file(cmake/anydimConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/anydimConfig.cmake
                                INSTALL_DESTINATION ${ANYDIM_CMAKE_DIR})
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/anydimConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/anydimConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/anydimConfigVersion.cmake
                cmake/FindAnydimSuiteSparse.cmake DESTINATION ${ANYDIM_CMAKE_DIR})
endif()
