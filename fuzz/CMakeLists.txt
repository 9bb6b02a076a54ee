# libFuzzer targets (clang only): configure with CXX=clang++ -DSCREWFLOW_FUZZ=ON.
# Every fuzz/fuzz_<name>.cpp defines LLVMFuzzerTestOneInput and links the whole library.
file(GLOB _fuzzers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(_f ${_fuzzers})
  get_filename_component(_n ${_f} NAME_WE)
  add_executable(${_n} ${_f})
  target_link_libraries(${_n} PRIVATE screwflow screwflow_warnings)
  target_include_directories(${_n} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_options(${_n} PRIVATE -fsanitize=fuzzer)
endforeach()
