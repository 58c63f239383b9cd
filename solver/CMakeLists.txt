# hapfem_solver: the simulation core. Eigen only: no networking, no file parsing.
add_library(hapfem_solver STATIC
  block_sparse_matrix.cc
  body_state.cc
  boundary.cc
  box_mesh.cc
  corotated_element.cc
  energy.cc
  fem_model.cc
  material.cc
  pcg.cc
  polar_decomposition.cc
  validation.cc
  reference_solver.cc
  tet_element.cc
  tet_mesh.cc
)
target_include_directories(hapfem_solver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hapfem_solver PUBLIC Eigen3::Eigen PRIVATE hapfem_warnings)
