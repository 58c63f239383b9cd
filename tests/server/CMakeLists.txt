add_executable(hapfem_server_tests
  ../solver/allocation_counter.cc
  command_broker_test.cc
  cookie_jar_test.cc
  daemon_config_test.cc
  force_guard_test.cc
  frame_layout_test.cc
  handshake_gate_test.cc
  latency_histogram_test.cc
  mesh_transfer_test.cc
  recorder_test.cc
  replay_test.cc
  replay_cache_test.cc
  rotation_spread_watch_test.cc
  scene_model_test.cc
  session_table_test.cc
  simulation_test.cc
  stream_schedule_test.cc
  tick_schedule_test.cc
  triple_buffer_test.cc
)
target_compile_definitions(hapfem_server_tests PRIVATE HAPFEM_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
target_link_libraries(hapfem_server_tests PRIVATE hapfem_server hapfem_test_files GTest::gtest_main hapfem_warnings)
gtest_discover_tests(hapfem_server_tests DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES)

# Integration tests: the real daemon over 127.0.0.1.
add_library(hapfem_test_client STATIC poke_client.cc udp_test_client.cc)
target_link_libraries(hapfem_test_client PUBLIC hapfem_protocol GTest::gtest PRIVATE hapfem_warnings)
add_executable(hapfem-poke poke_main.cc)
target_link_libraries(hapfem-poke PRIVATE hapfem_test_client hapfem_warnings)

# The real daemon as a child process, for every integration test (server and clients).
add_library(hapfem_test_daemon STATIC daemon_process.cc)
target_compile_definitions(hapfem_test_daemon PRIVATE HAPFEMD_PATH="$<TARGET_FILE:hapfemd>"
                           HAPFEM_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
target_include_directories(hapfem_test_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hapfem_test_daemon PUBLIC GTest::gtest hapfem_client PRIVATE hapfem_warnings)
add_dependencies(hapfem_test_daemon hapfemd)

add_executable(hapfem_daemon_tests
  daemon_test.cc
  worked_session_test.cc
)
target_link_libraries(hapfem_daemon_tests PRIVATE hapfem_test_client hapfem_test_daemon
                      GTest::gtest_main hapfem_warnings)
target_compile_definitions(hapfem_daemon_tests PRIVATE HAPFEM_VERSION="${PROJECT_VERSION}"
                           HAPFEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(hapfem_daemon_tests DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES
                     PROPERTIES TIMEOUT 120)
