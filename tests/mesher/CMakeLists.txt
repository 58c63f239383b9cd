add_executable(hapfem_mesher_tests
  regions_test.cc
  surface_check_test.cc
  surface_file_test.cc
  tet_embedding_test.cc
  test_surfaces.cc
  tetrahedralize_test.cc
  visual_surface_test.cc
)
target_link_libraries(hapfem_mesher_tests PRIVATE hapfem_mesher hapfem_io hapfem_test_files GTest::gmock
                      GTest::gtest_main hapfem_warnings)
gtest_discover_tests(hapfem_mesher_tests DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES)

# The command: a surface meshed, and a bad one refused with one line naming the problem.
add_test(NAME hapfem_mesh_fills_a_cube
         COMMAND hapfem-mesh ${PROJECT_SOURCE_DIR}/tests/data/cube_mm.obj --length-unit-m 0.001
                 -o ${CMAKE_CURRENT_BINARY_DIR}/cube.msh --tets 500)
set_tests_properties(hapfem_mesh_fills_a_cube PROPERTIES
  PASS_REGULAR_EXPRESSION "cube.msh: [0-9]+ tets, [0-9]+ nodes at edge")
add_test(NAME hapfem_mesh_refuses_an_open_surface
         COMMAND hapfem-mesh ${PROJECT_SOURCE_DIR}/tests/data/cube_open.obj
                 -o ${CMAKE_CURRENT_BINARY_DIR}/open.msh)
set_tests_properties(hapfem_mesh_refuses_an_open_surface PROPERTIES
  PASS_REGULAR_EXPRESSION "cube_open.obj: is not closed: 4 edges border one triangle only")

# --budget-ms: a budget every count holds chooses the largest tried; one none holds is refused.
# (The counts chosen depend on this machine's speed: only that a choice is made is asserted.)
add_test(NAME hapfem_mesh_budget_chooses_a_count
         COMMAND hapfem-mesh ${PROJECT_SOURCE_DIR}/tests/data/cube_mm.obj --length-unit-m 0.001
                 -o ${CMAKE_CURRENT_BINARY_DIR}/budget.msh --budget-ms 1000 --budget-max-tets 2000)
set_tests_properties(hapfem_mesh_budget_chooses_a_count PROPERTIES
  PASS_REGULAR_EXPRESSION "chose [0-9]+ tets \\(p99 [0-9.]+ ms within 1000 ms")
add_test(NAME hapfem_mesh_budget_refuses_an_impossible_one
         COMMAND hapfem-mesh ${PROJECT_SOURCE_DIR}/tests/data/cube_mm.obj --length-unit-m 0.001
                 -o ${CMAKE_CURRENT_BINARY_DIR}/none.msh --budget-ms 0.000001)
set_tests_properties(hapfem_mesh_budget_refuses_an_impossible_one PROPERTIES
  PASS_REGULAR_EXPRESSION "hapfem-mesh: even [0-9]+ tets take a step of [0-9.]+ ms \\(p99\\), over --budget-ms 1e-06")
