screwflow_add_module(core SOURCES geometry.cpp kinematics.cpp)
