screwflow_add_module(report SOURCES atomic_file.cpp PUBLIC screwflow::core)
