screwflow_add_test(case SOURCES test_load_case.cpp test_readme_keys.cpp test_walls_csv.cpp test_rheology_lookup.cpp LINKS screwflow::case)
