# version.cpp is written at every build from the git commit (cmake/WriteVersion.cmake).
set(_version_cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
add_custom_target(screwflow_version_file
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${_version_cpp}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/WriteVersion.cmake
  BYPRODUCTS ${_version_cpp}
  COMMENT "" VERBATIM)
screwflow_add_module(core SOURCES geometry.cpp kinematics.cpp screw_mesh.cpp slip_limit_curve.cpp
                          ${_version_cpp})
add_dependencies(screwflow_core screwflow_version_file)
