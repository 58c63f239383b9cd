# hapfem-device: the haptic device bridge, on device plugins (docs/CLIENTS.md).
add_executable(hapfem-device main.cc plugin_device.cc)
# Installed, the plugins are in the library folder's hapfem/devices; the program finds them
# relative to itself (and beside itself in the build tree, where the plugins are built).
file(RELATIVE_PATH HAPFEM_DEVICE_PLUGINS_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/hapfem/devices)
target_compile_definitions(hapfem-device PRIVATE
  HAPFEM_DEVICE_PLUGINS_FROM_BIN="${HAPFEM_DEVICE_PLUGINS_FROM_BIN}")
find_package(nlohmann_json 3 REQUIRED)
target_include_directories(hapfem-device PRIVATE ${PROJECT_SOURCE_DIR}/clients/device_plugins/include)
target_link_libraries(hapfem-device PRIVATE hapfem_client CLI11::CLI11 nlohmann_json::nlohmann_json
                      ${CMAKE_DL_LIBS} hapfem_warnings)
