screwflow_add_module(dem
  SOURCES parameters.cpp measure.cpp output.cpp system.cpp forces.cpp pair_kernel.cpp fill.cpp
    checkpoint.cpp run.cpp run_checkpoint.cpp run_output.cpp vtk.cpp lammps_dump.cpp replicas.cpp
  PUBLIC screwflow::core screwflow::case screwflow::report
  PRIVATE nlohmann_json::nlohmann_json fmt::fmt OpenMP::OpenMP_CXX)
# The pair kernel (pair_kernel.cpp) and the pair loop that fills its batches (forces.cpp)
# vectorise only if both sides of their selects may be evaluated and sqrt need not set errno;
# neither flag changes a result (no reassociation or contraction).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(forces.cpp pair_kernel.cpp PROPERTIES COMPILE_OPTIONS
    "-fno-math-errno;-fno-trapping-math")
endif()
