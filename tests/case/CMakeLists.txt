screwflow_add_test(case SOURCES test_load_case.cpp LINKS screwflow::case)
