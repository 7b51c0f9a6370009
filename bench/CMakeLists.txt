# Each bench/*.cpp is one benchmark program; always -O3 -DNDEBUG whatever the build type.
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(_b ${_benches})
  get_filename_component(_n ${_b} NAME_WE)
  anydim_program(${_n} ${_b})
  target_compile_options(${_n} PRIVATE -O3 -DNDEBUG)
  target_include_directories(${_n} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
