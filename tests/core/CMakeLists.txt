screwflow_add_test(core SOURCES test_geometry.cpp test_kinematics.cpp test_slip_limit_curve.cpp
  LINKS screwflow::core)
