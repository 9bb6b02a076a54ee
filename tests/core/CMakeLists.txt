screwflow_add_test(core SOURCES test_geometry.cpp test_kinematics.cpp LINKS screwflow::core)
