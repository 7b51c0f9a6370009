# The scene runner `anydim` (apps/anydim.cpp; docs/scene_format.md): CMake target anydim_cli,
# installed to bin/ with the shipped scenes in share/anydim/scenes. Needs CLI11 (Debian
# libcli11-dev) and nlohmann_json.
find_package(CLI11 2 QUIET CONFIG)
if(NOT CLI11_FOUND OR NOT ANYDIM_HAS_JSON)
  message(STATUS "anydim: the runner needs CLI11 (libcli11-dev) and nlohmann_json; anydim_cli is not built")
  return()
endif()
# tetmesh.cpp: the "tetmesh" generator (CGAL Mesh_3) in a TU of its own (scene/tetmesh.hpp)
anydim_program(anydim_cli anydim.cpp tetmesh.cpp)
set_target_properties(anydim_cli PROPERTIES OUTPUT_NAME anydim RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(anydim_cli PRIVATE CLI11::CLI11)
target_compile_definitions(anydim_cli PRIVATE ANYDIM_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
if(ANYDIM_INSTALL)
  install(TARGETS anydim_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/anydim/scenes)
endif()

# ---- tests: the runner (label `cli`) and every shipped scene with each variant (label `scenes`) ----
if(BUILD_TESTING OR ANYDIM_BUILD_TESTS)
  set(_expect ${CMAKE_COMMAND} -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/expect.cmake)
  set(_cli $<TARGET_FILE:anydim_cli>)
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/test_out)
  add_test(NAME cli.help COMMAND ${CMAKE_COMMAND} -DCMD=${_cli}$<SEMICOLON>--help -DEXPECT=0 "-DREGEX=run.*validate.*list"
                                 -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/expect.cmake)
  add_test(NAME cli.unknown_flag COMMAND ${CMAKE_COMMAND} "-DCMD=${_cli};run;toy_ball;--bogus" -DEXPECT=2
                                         "-DREGEX=--bogus" -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/expect.cmake)
  add_test(NAME cli.bad_scene_path COMMAND ${CMAKE_COMMAND} "-DCMD=${_cli};run;no/such/scene.json" -DEXPECT=2
                                           "-DREGEX=no scene file" -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/expect.cmake)
  add_test(NAME cli.bad_out COMMAND ${CMAKE_COMMAND} "-DCMD=${_cli};run;toy_ball;--quick;--out;/proc/anydim" -DEXPECT=2
                                    "-DREGEX=--out" -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/expect.cmake)
  add_test(NAME cli.scene_error COMMAND ${CMAKE_COMMAND} "-DCMD=${_cli};run;toy_ball;--set;/simulation/dt=-1" -DEXPECT=2
                                        "-DREGEX=/simulation/dt: must be > 0" -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/expect.cmake)
  add_test(NAME cli.list COMMAND ${CMAKE_COMMAND} -DCMD=${_cli}$<SEMICOLON>list -DEXPECT=0 "-DREGEX=toy_ball.*uncoupled"
                                 -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/expect.cmake)
  add_test(NAME cli.sigint COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/sigint.sh ${_cli} ${_out}/sigint)
  # --checkpoint-every / --resume: a resumed toy_ball run equals the straight one bit for bit (results'
  # state_hash, .pvd, every VTU frame); another scene's or a truncated checkpoint is exit 2
  add_test(NAME cli.resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/resume.sh ${_cli} ${_out}/resume)
  set_tests_properties(cli.help cli.unknown_flag cli.bad_scene_path cli.bad_out cli.scene_error cli.list cli.sigint
                       cli.resume PROPERTIES LABELS cli TIMEOUT 120)

  # Each scene file: `validate` (every variant), then each variant run --quick with --check (the
  # scene's own checks, with their reasons, are the assertions), output read back by `inspect`.
  file(GLOB _scenes CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/*.json)
  foreach(_s ${_scenes})
    get_filename_component(_n ${_s} NAME_WE)
    add_test(NAME scenes.${_n}.validate COMMAND anydim_cli validate ${_s})
    set_tests_properties(scenes.${_n}.validate PROPERTIES LABELS scenes)
    file(READ ${_s} _json)
    set(_variants "")
    string(JSON _vs ERROR_VARIABLE _err GET "${_json}" variants)
    if(NOT _err)
      string(JSON _nv LENGTH "${_vs}")
      if(_nv GREATER 0)
        math(EXPR _last "${_nv} - 1")
        foreach(_i RANGE ${_last})
          string(JSON _v MEMBER "${_vs}" ${_i})
          list(APPEND _variants ${_v})
        endforeach()
      endif()
    endif()
    foreach(_v "" ${_variants})
      set(_t scenes.${_n})
      set(_args)
      if(NOT "${_v}" STREQUAL "")
        set(_t scenes.${_n}.${_v})
        set(_args --variant ${_v})
      endif()
      add_test(NAME ${_t} COMMAND anydim_cli run ${_s} ${_args} --quick --check --out ${_out}/${_n}${_v})
      # the longest runs start first under ctest -j (the umbrella's 420 quick frames take about a minute)
      string(JSON _cost ERROR_VARIABLE _err GET "${_json}" simulation quick_frames)
      if(_err)
        set(_cost 10)
      endif()
      set_tests_properties(${_t} PROPERTIES LABELS scenes TIMEOUT 600 COST ${_cost})
    endforeach()
  endforeach()
endif()

# The JSON Schema (docs/scene_format.schema.json) accepts every shipped scene and variant, and rejects
# a scene with a misspelt key; skipped (77) without python3-jsonschema.
if((BUILD_TESTING OR ANYDIM_BUILD_TESTS))
  find_package(Python3 COMPONENTS Interpreter QUIET)
  if(Python3_FOUND)
    file(GLOB _scenes CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/*.json)
    add_test(NAME scenes.schema COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/tests/validate_schema.py
                                        ${PROJECT_SOURCE_DIR}/docs/scene_format.schema.json ${_scenes})
    add_test(NAME scenes.schema.rejects COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/tests/validate_schema.py
                                                ${PROJECT_SOURCE_DIR}/docs/scene_format.schema.json
                                                ${CMAKE_CURRENT_SOURCE_DIR}/tests/misspelt_key.json)
    set_tests_properties(scenes.schema scenes.schema.rejects PROPERTIES LABELS scenes SKIP_RETURN_CODE 77)
    set_tests_properties(scenes.schema.rejects PROPERTIES WILL_FAIL TRUE)
  endif()
endif()
