# Benchmarks: programs that print numbers. Not run by ctest.
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(_b ${_benches})
  get_filename_component(_n ${_b} NAME_WE)
  add_executable(${_n} ${_b})
  target_link_libraries(${_n} PRIVATE screwflow screwflow_warnings fmt::fmt)
  target_include_directories(${_n} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${_n} PRIVATE SCREWFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
