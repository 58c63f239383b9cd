# hapfem_solver: the simulation core. Eigen only: no networking, no file parsing.
add_library(hapfem_solver STATIC
  block_sparse_matrix.cc
  body_state.cc
  boundary.cc
  box_mesh.cc
  corotated_element.cc
  energy.cc
  fem_model.cc
  group_count.cc
  group_system.cc
  grouped_solver.cc
  material.cc
  partition.cc
  packed_symmetric_matrix.cc
  pcg.cc
  polar_decomposition.cc
  validation.cc
  worker_pool.cc
  reference_solver.cc
  reference_solver_static.cc
  sparse_cholesky.cc
  probe_tool.cc
  dense_solve.cc
  proxy_contact.cc
  proxy_contact_clearance.cc
  proxy_contact_report.cc
  proxy_contact_grasp.cc
  proxy_contact_search.cc
  proxy_contact_solve.cc
  response_cache.cc
  rotation_spread.cc
  tet_element.cc
  tet_mesh.cc
)
target_include_directories(hapfem_solver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hapfem_solver PUBLIC Eigen3::Eigen PRIVATE hapfem_warnings)

# METIS (Debian's libmetis-dev ships no CMake config): k-way partitioning of the tet dual graph.
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
find_package(Threads REQUIRED)
target_include_directories(hapfem_solver SYSTEM PRIVATE ${METIS_INCLUDE_DIR})
target_link_libraries(hapfem_solver PRIVATE ${METIS_LIBRARY} PUBLIC Threads::Threads)

# CHOLMOD (SuiteSparse, Debian's libsuitesparse-dev): supernodal Cholesky of the group systems.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
target_include_directories(hapfem_solver SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(hapfem_solver PRIVATE ${CHOLMOD_LIBRARY})
