# hapfem_experiments: the paper's experiment scenes and measures, shared by bench/, tests/ and
# hapfem-sim.
add_library(hapfem_experiments STATIC experiments.cc elastica.cc)
target_link_libraries(hapfem_experiments PUBLIC hapfem_solver PRIVATE hapfem_warnings)
