# hapfem_client: what client programs link (docs/CLIENTS.md): the protocol session
# (connection), its network thread over UDP (client), and the device-side contact renderer.
# Uses the protocol library only, never server or solver code. Position-independent, so that
# the C API (clients/c_api) can put it in a shared library.
# Built twice, like the protocol library: hapfem_client for the in-tree tools and tests,
# hapfem_client_portable (baseline x86-64) for the C API and for other programs (hapfem::client).
find_package(Threads REQUIRED)
function(hapfem_add_client_library name protocol)
  add_library(${name} STATIC
    client.cc
    connection.cc
    contact_renderer.cc
    device_bridge.cc
    mapped_device.cc
    probe_motion.cc
    server_metrics.cc
    simulated_device.cc
    udp_socket.cc
    visual_surface.cc
  )
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                             $<INSTALL_INTERFACE:${HAPFEM_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${name} PUBLIC ${protocol} Eigen3::Eigen Threads::Threads
                        PRIVATE $<BUILD_INTERFACE:hapfem_warnings> $<BUILD_INTERFACE:hapfem_asio>)
endfunction()
hapfem_add_client_library(hapfem_client hapfem_protocol)
hapfem_add_client_library(hapfem_client_portable hapfem_protocol_portable)
target_compile_options(hapfem_client_portable PRIVATE ${HAPFEM_PORTABLE_FLAGS})
# Installed as libhapfem_client_cxx.a, beside the C API's libhapfem_client.so.
set_target_properties(hapfem_client_portable PROPERTIES EXPORT_NAME client
                      OUTPUT_NAME hapfem_client_cxx ARCHIVE_OUTPUT_DIRECTORY portable)
