# Reliability (issue 9, docs/RELIABILITY.md): the fault-injection proxy and what runs through it.
add_library(hapfem_fault_proxy STATIC fault_proxy.cc)
target_include_directories(hapfem_fault_proxy PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hapfem_fault_proxy PRIVATE hapfem_warnings)

add_executable(hapfem_reliability_tests
  authority_test.cc
  bad_input_test.cc
  budget_test.cc
  credentials_test.cc
  fault_matrix_test.cc
  fault_proxy_test.cc
  flood_test.cc
  hostile_values_test.cc
  http_flood_test.cc
  lifetime_test.cc
  paced_poses.cc
  protocol_conformance_test.cc
  sealed_mode_test.cc
  soak_test.cc
  spawned_device.cc
  step_faults_test.cc
  test_key.cc
  unread_log_test.cc
)
target_link_libraries(hapfem_reliability_tests PRIVATE hapfem_fault_proxy hapfem_client
                      hapfem_test_daemon hapfem_test_client hapfem_test_files PkgConfig::SODIUM GTest::gmock GTest::gtest_main hapfem_warnings)
# The soak: two minutes under the sanitizers (what it is for), 20 s in the release build.
if(HAPFEM_SANITIZE)
  set(HAPFEM_SOAK_SECONDS 120)
else()
  set(HAPFEM_SOAK_SECONDS 20)
endif()
target_compile_definitions(hapfem_reliability_tests PRIVATE
  HAPFEM_DEVICE="$<TARGET_FILE:hapfem-device>" HAPFEM_SOAK_SECONDS=${HAPFEM_SOAK_SECONDS})
add_dependencies(hapfem_reliability_tests hapfem-device)
gtest_discover_tests(hapfem_reliability_tests DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES
                     PROPERTIES TIMEOUT 300)
