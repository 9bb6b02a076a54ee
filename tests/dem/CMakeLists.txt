screwflow_add_test(dem SOURCES test_measure.cpp test_walls.cpp test_contact.cpp test_run.cpp
  test_checkpoint.cpp test_determinism.cpp test_stress_map.cpp test_wall_skip.cpp
  test_measure_memo.cpp test_close_overlap.cpp
  LINKS screwflow::dem)
screwflow_add_test(dem_cli SOURCES test_cli_dem.cpp
  LINKS screwflow::dem)
# walls.csv read by the DEM and by the model's prior: one reader, one set of rules.
screwflow_add_test(dem_walls_csv SOURCES test_walls_csv.cpp
  LINKS screwflow::dem screwflow::model)
screwflow_add_test(dem_outputs SOURCES test_vtk_frames.cpp test_lammps_dump.cpp
  LINKS screwflow::dem)
# The VTK frames read back by VTK's own readers: Debian's python3-vtk9 is installed for Debian's
# python3 (/usr/bin/python3, which may not be the python3 first on PATH). Skipped (exit 77) with a
# message naming the package when it is missing.
find_program(SCREWFLOW_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SCREWFLOW_SYSTEM_PYTHON3)
  find_program(SCREWFLOW_SYSTEM_PYTHON3 python3)
endif()
if(SCREWFLOW_SYSTEM_PYTHON3)
  add_test(NAME "screwflow dem VTK frames read back by python3-vtk9"
    COMMAND ${SCREWFLOW_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_vtk_read.py
            $<TARGET_FILE:screwflow_cli> ${PROJECT_SOURCE_DIR}/tests/dem/data/small.toml)
  set_tests_properties("screwflow dem VTK frames read back by python3-vtk9" PROPERTIES
    SKIP_RETURN_CODE 77)
endif()
