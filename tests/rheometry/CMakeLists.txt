screwflow_add_test(rheometry SOURCES test_cell.cpp test_shear.cpp test_lateral.cpp
  LINKS screwflow::rheometry)
screwflow_add_test(rheometry_cli SOURCES test_cli_rheometry.cpp
  LINKS screwflow::rheometry)
