screwflow_add_test(liggghts SOURCES test_mesh.cpp test_export_import.cpp LINKS screwflow::liggghts)
