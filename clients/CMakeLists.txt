# hapfem_client: what client programs link (docs/CLIENTS.md): the protocol session
# (connection), its network thread over UDP (client), and the device-side contact renderer.
# Uses the protocol library only, never server or solver code. Position-independent, so that
# the C API (clients/c_api) can put it in a shared library.
find_package(Threads REQUIRED)
add_library(hapfem_client STATIC
  client.cc
  connection.cc
  contact_renderer.cc
  device_bridge.cc
  probe_motion.cc
  server_metrics.cc
  simulated_device.cc
  udp_socket.cc
)
set_target_properties(hapfem_client PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(hapfem_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hapfem_client PUBLIC hapfem_protocol Eigen3::Eigen Threads::Threads
                      PRIVATE hapfem_warnings)
