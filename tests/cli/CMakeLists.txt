screwflow_add_test(cli SOURCES test_cli_solve.cpp test_bad_input.cpp
  LINKS nlohmann_json::nlohmann_json screwflow::core)
