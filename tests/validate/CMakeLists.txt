screwflow_add_test(validate SOURCES test_validate.cpp LINKS screwflow::validate)
