# Export to and import from LIGGGHTS 3.8 (issue 7).
screwflow_add_module(liggghts
  SOURCES mesh.cpp contact.cpp packing.cpp deck.cpp
  PUBLIC screwflow::core screwflow::case
  PRIVATE screwflow::report fmt::fmt nlohmann_json::nlohmann_json)
