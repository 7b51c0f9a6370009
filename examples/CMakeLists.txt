# Each examples/*.cpp is one runnable program (one scene or experiment).
file(GLOB _examples CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(_e ${_examples})
  get_filename_component(_n ${_e} NAME_WE)
  anydim_program(${_n} ${_e})
  target_include_directories(${_n} PRIVATE ${PROJECT_SOURCE_DIR}/bench)
endforeach()
