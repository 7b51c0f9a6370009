# Examples and benchmarks as CTest entries (label `examples`): each test runs one program in its
# quick mode through examples/check_results.cmake, which fails on a crash / non-zero exit, on a
# non-finite number in the output or the JSON, and on any failed check of the figures it writes.
#
#   anydim_program_test(<target>
#     [ARGS <extra arguments>...]      # after --quick --out <dir> (--reps 1 for most benchmarks)
#     [NO_QUICK]                       # do not pass --quick
#     [JSON <name>]                    # the JSON file's name (default <target>.json)
#     [CHECKS "<key><op><value>"...]   # op: >= <= == != > <; value: a number or another key
#     [FILES <file>...]                # further outputs that must exist and be non-empty
#     [FIXTURES_SETUP <f>] [FIXTURES_REQUIRED <f>]
#     [TIMEOUT <seconds>])             # default 180 (x ANYDIM_PROGRAM_TEST_TIMEOUT_SCALE)
#
# The test is named examples.<target>; its outputs go to <binary dir>/program_tests/<target>.
include_guard(GLOBAL)

if(ANYDIM_SANITIZE)
  set(_anydim_timeout_scale 8) # sanitizer builds run several times slower
elseif(CMAKE_BUILD_TYPE STREQUAL "Debug")
  set(_anydim_timeout_scale 10) # examples at -O0 (the benchmarks are -O3 in every build type)
else()
  set(_anydim_timeout_scale 1)
endif()
set(ANYDIM_PROGRAM_TEST_TIMEOUT_SCALE ${_anydim_timeout_scale}
    CACHE STRING "Factor on the TIMEOUT of the examples.* tests (slow builds, loaded machines)")

function(anydim_program_test target)
  cmake_parse_arguments(T "NO_QUICK" "JSON;TIMEOUT;FIXTURES_SETUP;FIXTURES_REQUIRED" "ARGS;CHECKS;FILES"
                        ${ARGN})
  if(NOT TARGET ${target})
    message(FATAL_ERROR "anydim_program_test: no target ${target}")
  endif()
  # (the function's own directory: a variable set by this module would not reach sibling
  # directories that include it after the include guard)
  get_filename_component(checker ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/../examples/check_results.cmake ABSOLUTE)
  set(dir ${CMAKE_BINARY_DIR}/program_tests/${target})
  if(NOT T_JSON)
    set(T_JSON ${target}.json)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 180)
  endif()
  math(EXPR timeout "${T_TIMEOUT} * ${ANYDIM_PROGRAM_TEST_TIMEOUT_SCALE}")
  set(args --out ${dir} ${T_ARGS})
  if(NOT T_NO_QUICK)
    list(PREPEND args --quick)
  endif()
  # ';' would split add_test's arguments: the checker also takes '|' as the list separator.
  string(REPLACE ";" "|" args "${args}")
  string(REPLACE ";" "|" checks "${T_CHECKS}")
  string(REPLACE ";" "|" files "${T_FILES}")
  add_test(NAME examples.${target}
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:${target}> "-DARGS=${args}"
                   -DJSON=${dir}/${T_JSON} "-DCHECKS=${checks}" "-DFILES=${files}" -DWORKDIR=${dir}
                   -P ${checker})
  set_tests_properties(examples.${target} PROPERTIES LABELS examples TIMEOUT ${timeout})
  if(T_FIXTURES_SETUP)
    set_tests_properties(examples.${target} PROPERTIES FIXTURES_SETUP ${T_FIXTURES_SETUP})
  endif()
  if(T_FIXTURES_REQUIRED)
    set_tests_properties(examples.${target} PROPERTIES FIXTURES_REQUIRED ${T_FIXTURES_REQUIRED})
  endif()
endfunction()
