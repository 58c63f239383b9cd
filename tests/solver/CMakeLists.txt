add_executable(hapfem_solver_tests
  allocation_counter.cc
  block_sparse_matrix_test.cc
  corotated_element_test.cc
  experiments_test.cc
  group_count_test.cc
  box_mesh_test.cc
  fem_model_test.cc
  grouped_solver_test.cc
  partition_test.cc
  packed_symmetric_matrix_test.cc
  pcg_test.cc
  polar_decomposition_test.cc
  reference_solver_test.cc
  sparse_cholesky_test.cc
  static_mode_test.cc
  proxy_contact_test.cc
  tet_element_test.cc
  tet_mesh_test.cc
  worker_pool_test.cc
)
target_link_libraries(hapfem_solver_tests PRIVATE hapfem_experiments GTest::gmock GTest::gtest_main hapfem_warnings)
gtest_discover_tests(hapfem_solver_tests DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES)
