screwflow_add_test(dem SOURCES test_measure.cpp
  LINKS screwflow::dem)
