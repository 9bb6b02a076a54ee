# cmake --install: libraries, public headers, the CLI and a CMake package so that
#   find_package(screwflow) ; target_link_libraries(app PRIVATE screwflow::screwflow)
# works from another project.
include(CMakePackageConfigHelpers)
get_property(_modules GLOBAL PROPERTY SCREWFLOW_MODULES)
install(TARGETS ${_modules} screwflow EXPORT screwflowTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS screwflow_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/screwflow DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT screwflowTargets NAMESPACE screwflow::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/screwflow)
configure_package_config_file(cmake/screwflowConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/screwflowConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/screwflow)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/screwflowConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/screwflowConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/screwflowConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/screwflow)
