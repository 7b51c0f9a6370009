find_package(doctest 2.4 REQUIRED CONFIG)
option(ANYDIM_UNITY_TESTS "Compile each module's test files as one translation unit" ON)

add_library(anydim_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(anydim_doctest_main PUBLIC doctest::doctest anydim_all)
anydim_strict(anydim_doctest_main)

# One doctest executable per module folder: tests/<module>/*.cpp -> test_<module> (one CTest entry each).
file(GLOB _entries RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_m ${_entries})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${_m} AND NOT _m MATCHES "^(compile|package|data)$")
    file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${_m}/*.cpp)
    if(_srcs)
      add_executable(test_${_m} ${_srcs})
      # One TU per module (CMake unity build): a module's test files instantiate the same models,
      # solvers and integrators, which a TU per file compiled once per file (issue: compile cost).
      set_target_properties(test_${_m} PROPERTIES UNITY_BUILD ${ANYDIM_UNITY_TESTS} UNITY_BUILD_BATCH_SIZE 0)
      target_link_libraries(test_${_m} PRIVATE anydim_doctest_main)
      if(TARGET anydim_precompiled)
        target_link_libraries(test_${_m} PRIVATE anydim_precompiled)
      endif()
      target_compile_definitions(test_${_m} PRIVATE ANYDIM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
      anydim_strict(test_${_m})
      if(ANYDIM_SANITIZE AND _m IN_LIST ANYDIM_SANITIZE_O0_MODULES)
        target_compile_options(test_${_m} PRIVATE -O0) # after CMAKE_CXX_FLAGS_<CONFIG>: it wins
      endif()
      anydim_use_pch(test_${_m})
      add_test(NAME ${_m} COMMAND test_${_m} --no-intro=true)
    endif()
  endif()
endforeach()

# Static checks below (concept static_asserts, must-not-compile cases, header self-containment,
# concepts_doc examples, packaging) do not change under sanitizers: the ASan build switches them off.
option(ANYDIM_STATIC_CHECKS "Build the compile-time, header, documentation and packaging checks" ON)
if(NOT ANYDIM_STATIC_CHECKS)
  return()
endif()

# ---- compile-time tests: static_assert concept checks (compiling is passing) ----------------------
file(GLOB _compile_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/compile/*.cpp)
add_executable(test_compile ${_compile_srcs})
target_link_libraries(test_compile PRIVATE anydim_all)
anydim_strict(test_compile)
add_test(NAME compile.concepts COMMAND test_compile)

# Must-not-compile cases: tests/compile/fail/X.cpp starts with "// EXPECT: <regex>"; the test builds
# the excluded target and passes only when the compiler's diagnostic matches the regex.
file(GLOB _fail_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/compile/fail/*.cpp)
foreach(_f ${_fail_srcs})
  get_filename_component(_n ${_f} NAME_WE)
  file(STRINGS ${_f} _expect REGEX "^// EXPECT: ")
  string(REPLACE "// EXPECT: " "" _expect "${_expect}")
  add_library(fail_${_n} OBJECT EXCLUDE_FROM_ALL ${_f})
  target_link_libraries(fail_${_n} PRIVATE anydim_all)
  add_test(NAME compile.fail.${_n}
           COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target fail_${_n} --config $<CONFIG>)
  set_tests_properties(compile.fail.${_n} PROPERTIES PASS_REGULAR_EXPRESSION "${_expect}")
endforeach()

# ---- every public header compiles on its own ---------------------------------------------------
# ANYDIM_HEADER_CHECK=per_header: one TU per public header (each compiles alone, included twice for
# the guard); per_module (default): one TU per module folder including each of its headers twice --
# every header compiled and guard-checked in 13 TUs instead of ~120 (each re-parsed Eigen and the
# module's common headers), but a header that leans on an earlier header of its module for an include
# passes. Run per_header when adding or re-including headers.
set(ANYDIM_HEADER_CHECK per_module CACHE STRING "Header self-containment check: per_header or per_module")
set(_hdr_srcs)
foreach(_h ${ANYDIM_HEADERS})
  file(RELATIVE_PATH _rel ${PROJECT_SOURCE_DIR}/include ${_h})
  if(_rel MATCHES "/detail/")
    continue()
  endif()
  if(ANYDIM_HEADER_CHECK STREQUAL "per_header")
    string(REPLACE "/" "__" _stem ${_rel})
  else()
    string(REGEX REPLACE "^anydim/([^/]+)/.*$" "\\1" _stem ${_rel})
    if(_stem STREQUAL _rel)
      set(_stem umbrella) # anydim/<module>.hpp
    endif()
  endif()
  set(_tu ${CMAKE_CURRENT_BINARY_DIR}/headers/${_stem}.cpp)
  if(NOT DEFINED _hdr_text_${_stem})
    set(_hdr_text_${_stem} "")
    list(APPEND _hdr_stems ${_stem})
  endif()
  string(APPEND _hdr_text_${_stem} "#include <${_rel}>\n#include <${_rel}> // include guard check\n")
endforeach()
foreach(_stem ${_hdr_stems})
  set(_tu ${CMAKE_CURRENT_BINARY_DIR}/headers/${_stem}.cpp)
  file(CONFIGURE OUTPUT ${_tu} CONTENT "${_hdr_text_${_stem}}")
  list(APPEND _hdr_srcs ${_tu})
endforeach()
add_library(anydim_header_check OBJECT ${_hdr_srcs})
target_link_libraries(anydim_header_check PRIVATE anydim_all)
anydim_strict(anydim_header_check)

# ---- concepts_doc pages: the first ```cpp block of each page is compiled -----------------------
file(GLOB _pages CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/concepts_doc/*.md)
set(_doc_srcs)
foreach(_p ${_pages})
  get_filename_component(_n ${_p} NAME_WE)
  file(READ ${_p} _text)
  string(REGEX MATCH "```cpp\n(.*)" _rest "${_text}")
  if(NOT _rest)
    message(FATAL_ERROR "concepts_doc/${_n}.md has no ```cpp example block")
  endif()
  string(FIND "${CMAKE_MATCH_1}" "```" _end)
  string(SUBSTRING "${CMAKE_MATCH_1}" 0 ${_end} _code)
  set(_tu ${CMAKE_CURRENT_BINARY_DIR}/concepts_doc/${_n}.cpp)
  file(CONFIGURE OUTPUT ${_tu} CONTENT "${_code}" @ONLY)
  list(APPEND _doc_srcs ${_tu})
endforeach()
if(_doc_srcs)
  add_library(anydim_concepts_doc OBJECT ${_doc_srcs})
  target_link_libraries(anydim_concepts_doc PRIVATE anydim_all)
  anydim_strict(anydim_concepts_doc)
endif()

# ---- packaging: find_package from an installed prefix and add_subdirectory from the checkout ---------
set(_pkg ${CMAKE_CURRENT_BINARY_DIR}/package)
add_test(NAME package.install
         COMMAND ${CMAKE_COMMAND} --install ${CMAKE_BINARY_DIR} --prefix ${_pkg}/prefix)
add_test(NAME package.find_package
         COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/package/consumer
                 ${_pkg}/find_package --build-generator ${CMAKE_GENERATOR}
                 --build-options -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER} -DCMAKE_PREFIX_PATH=${_pkg}/prefix
                 -DCONSUMER_MODE=find_package --test-command consumer)
add_test(NAME package.add_subdirectory
         COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/package/consumer
                 ${_pkg}/add_subdirectory --build-generator ${CMAKE_GENERATOR}
                 --build-options -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER} -DCONSUMER_MODE=add_subdirectory
                 -DANYDIM_SOURCE_DIR=${PROJECT_SOURCE_DIR} --test-command consumer)
set_tests_properties(package.install PROPERTIES FIXTURES_SETUP anydim_installed)
set_tests_properties(package.find_package PROPERTIES FIXTURES_REQUIRED anydim_installed)
