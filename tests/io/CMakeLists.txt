# A test's temporary folder, removed with it (every test executable may link it).
add_library(hapfem_test_files STATIC temp_file.cc)
target_include_directories(hapfem_test_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hapfem_test_files PRIVATE hapfem_warnings)

add_executable(hapfem_io_tests
  gmsh_reader_test.cc
  scene_test.cc
  tetgen_reader_test.cc
  vtu_writer_test.cc
)
target_link_libraries(hapfem_io_tests PRIVATE hapfem_io hapfem_test_files GTest::gmock GTest::gtest_main hapfem_warnings)
target_compile_definitions(hapfem_io_tests PRIVATE
  HAPFEM_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
  HAPFEM_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
gtest_discover_tests(hapfem_io_tests DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES)

# The demo runs the default scene end to end (a smoke test of the main job).
add_test(NAME hapfem_sim_default_scene
         COMMAND hapfem-sim ${PROJECT_SOURCE_DIR}/configs/beam.toml --steps 50 --print-every 25
                 --vtk-dir ${CMAKE_CURRENT_BINARY_DIR}/sim_frames --vtk-every 25)
add_test(NAME hapfem_sim_rejects_bad_scene
         COMMAND hapfem-sim ${PROJECT_SOURCE_DIR}/tests/data/bad_scene.toml)
set_tests_properties(hapfem_sim_rejects_bad_scene PROPERTIES
  PASS_REGULAR_EXPRESSION "bad_scene.toml:5: material.poisson_ratio = 0.7: must be in \\(-1, 0.5\\)")
