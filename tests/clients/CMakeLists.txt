add_executable(hapfem_client_tests
  connection_test.cc
  contact_renderer_test.cc
  device_config_test.cc
  mapped_device_test.cc
  probe_motion_test.cc
  visual_surface_test.cc
)
target_link_libraries(hapfem_client_tests PRIVATE hapfem_client hapfem_device_config
                      GTest::gtest_main hapfem_warnings)
target_compile_definitions(hapfem_client_tests PRIVATE
  HAPFEM_DEVICE_CONFIGS="${PROJECT_SOURCE_DIR}/configs/devices")
gtest_discover_tests(hapfem_client_tests DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES)

# The C API's engine conventions, through the shared library (no daemon).
add_executable(hapfem_c_api_tests engine_conventions_test.cc)
target_link_libraries(hapfem_c_api_tests PRIVATE hapfem_c Eigen3::Eigen GTest::gtest_main
                      hapfem_warnings)
gtest_discover_tests(hapfem_c_api_tests DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES)

# The client library against the real daemon (127.0.0.1 only).
add_executable(hapfem_client_daemon_tests
  c_api_test.cc
  client_daemon_test.cc
)
target_compile_definitions(hapfem_client_daemon_tests PRIVATE HAPFEM_DEFAULT_CONFIG="${PROJECT_SOURCE_DIR}/configs/default.toml")
target_link_libraries(hapfem_client_daemon_tests PRIVATE hapfem_client hapfem_c hapfem_test_daemon hapfem_solver
                      GTest::gtest_main hapfem_warnings)
gtest_discover_tests(hapfem_client_daemon_tests DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES
                     PROPERTIES TIMEOUT 120)

# The examples and tools as processes against the real daemon.
add_executable(hapfem_examples_tests
  examples_test.cc
)
target_compile_definitions(hapfem_examples_tests PRIVATE
  HAPFEM_C_EXAMPLE="$<TARGET_FILE:hapfem-c-example>"
  HAPFEM_LOAD="$<TARGET_FILE:hapfem-load>"
  HAPFEM_DEVICE="$<TARGET_FILE:hapfem-device>"
  HAPFEM_VIEW="$<TARGET_FILE:hapfem-view>"
  HAPFEM_PYTHON_CLIENT="${PROJECT_SOURCE_DIR}/clients/python")
find_package(PNG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(hapfem_examples_tests PRIVATE hapfem_test_daemon PNG::PNG GTest::gtest_main
                      nlohmann_json::nlohmann_json hapfem_warnings)
add_dependencies(hapfem_examples_tests hapfem-c-example hapfem-load hapfem-device hapfem-view)
gtest_discover_tests(hapfem_examples_tests DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES
                     PROPERTIES TIMEOUT 120)

# The Python package installed with pip into a venv, offline (Debian's setuptools, wheel,
# flatbuffers and numpy), against the real daemon.
add_test(NAME hapfem_python_package
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_package.sh ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:hapfemd> ${CMAKE_CURRENT_BINARY_DIR}/python_package)
set_tests_properties(hapfem_python_package PROPERTIES TIMEOUT 300)

# The Python client in the sealed mode against a sealed daemon (python3-nacl).
add_test(NAME hapfem_python_sealed_mode
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_sealed.sh ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:hapfemd> ${CMAKE_CURRENT_BINARY_DIR}/python_sealed)
set_tests_properties(hapfem_python_sealed_mode PROPERTIES TIMEOUT 300)

# The Python client rebuilds the organ's visual surface from the frames.
add_test(NAME hapfem_python_visual_surface
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_visual.sh ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:hapfemd> ${CMAKE_CURRENT_BINARY_DIR}/python_visual)
set_tests_properties(hapfem_python_visual_surface PROPERTIES TIMEOUT 300)
