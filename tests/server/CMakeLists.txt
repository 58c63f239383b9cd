add_executable(hapfem_server_tests
  ../solver/allocation_counter.cc
  force_guard_test.cc
  latency_histogram_test.cc
  simulation_test.cc
  tick_schedule_test.cc
  triple_buffer_test.cc
)
target_link_libraries(hapfem_server_tests PRIVATE hapfem_server GTest::gtest_main hapfem_warnings)
gtest_discover_tests(hapfem_server_tests DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES)
