screwflow_add_test(liggghts SOURCES test_mesh.cpp LINKS screwflow::liggghts)
