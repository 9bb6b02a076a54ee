screwflow_add_test(cli SOURCES test_cli_solve.cpp test_bad_input.cpp test_hostile.cpp test_messages.cpp test_cli_batch.cpp test_cli_stick.cpp test_cli_engineering.cpp test_cli_closures.cpp test_cli_characteristic.cpp test_cli_options.cpp
          test_cli_sweep.cpp test_result_json.cpp test_cli_validate.cpp
  LINKS screwflow_cli_json nlohmann_json::nlohmann_json fmt::fmt OpenMP::OpenMP_CXX)

# Every JSON output of the real commands, on the bundled cases, against docs/schemas (JSON Schema,
# Debian python3-jsonschema; the first python3 that has it, Debian's before one earlier on PATH).
find_program(SCREWFLOW_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(SCREWFLOW_PATH_PYTHON3 python3)
set(_jsonschema_python "")
foreach(_py ${SCREWFLOW_SYSTEM_PYTHON3} ${SCREWFLOW_PATH_PYTHON3})
  if(NOT _jsonschema_python)
    execute_process(COMMAND ${_py} -c "import jsonschema" RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
    if(_rc EQUAL 0)
      set(_jsonschema_python ${_py})
    endif()
  endif()
endforeach()
if(_jsonschema_python)
  add_test(NAME cli.json_schemas
           COMMAND ${_jsonschema_python} ${PROJECT_SOURCE_DIR}/tests/schemas/test_schemas.py
                   $<TARGET_FILE:screwflow_cli> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli.json_schemas PROPERTIES TIMEOUT 60)
else()
  message(WARNING "python3-jsonschema not found: the JSON Schema test of the outputs is not run")
endif()

# screwflow dem --replicas (through the executable) and the replica combination it writes.
screwflow_add_test(cli_dem_replicas SOURCES test_cli_dem_replicas.cpp test_dem_replicas.cpp
  LINKS screwflow::dem nlohmann_json::nlohmann_json)
