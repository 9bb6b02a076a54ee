screwflow_add_module(model
  SOURCES solve.cpp closed_form.cpp
  PUBLIC screwflow::core screwflow::case)
