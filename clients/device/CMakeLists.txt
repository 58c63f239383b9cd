# hapfem-device: the haptic device bridge, with a simulated device (docs/CLIENTS.md).
add_executable(hapfem-device main.cc)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(hapfem-device PRIVATE hapfem_client CLI11::CLI11 nlohmann_json::nlohmann_json
                      hapfem_warnings)
