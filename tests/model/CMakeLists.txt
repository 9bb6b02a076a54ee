screwflow_add_test(model SOURCES test_frictionless.cpp LINKS screwflow::model)
