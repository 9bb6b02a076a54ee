screwflow_add_test(cli SOURCES test_cli_solve.cpp
  LINKS nlohmann_json::nlohmann_json screwflow::core)
