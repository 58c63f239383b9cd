# hapfem-device: the haptic device bridge, with a simulated device (docs/CLIENTS.md).
add_executable(hapfem-device main.cc)
target_link_libraries(hapfem-device PRIVATE hapfem_client CLI11::CLI11 hapfem_warnings)
