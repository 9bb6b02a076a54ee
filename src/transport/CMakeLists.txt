# Along the screw (issue 6): back-pressure, feeding pressure, varying geometry; CVODE (SUNDIALS 6).
screwflow_add_module(transport
  SOURCES balance.cpp section.cpp integrate.cpp convey.cpp
  PUBLIC screwflow::model screwflow::case screwflow::core
  PRIVATE SUNDIALS::cvode fmt::fmt)
