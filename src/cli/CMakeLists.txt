# The command-line front end: a thin layer over the libraries. Nothing else links it.
add_executable(screwflow_cli main.cpp common.cpp result_json.cpp cmd_solve.cpp)
set_target_properties(screwflow_cli PROPERTIES OUTPUT_NAME screwflow
                                               RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_include_directories(screwflow_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(screwflow_cli PRIVATE screwflow screwflow_warnings CLI11::CLI11
                                            nlohmann_json::nlohmann_json fmt::fmt OpenMP::OpenMP_CXX)
