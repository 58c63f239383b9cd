# hapfem-device: the haptic device bridge, on device plugins (docs/CLIENTS.md). Its device
# config (TOML) is read with the solver's checked config access (hapfem_io's config table).
add_library(hapfem_device_config STATIC device_config.cc)
target_link_libraries(hapfem_device_config PUBLIC hapfem_client PRIVATE hapfem_io hapfem_warnings)
add_executable(hapfem-device main.cc plugin_device.cc)
# Installed, the plugins are in the library folder's hapfem/devices; the program finds them
# relative to itself (and beside itself in the build tree, where the plugins are built).
file(RELATIVE_PATH HAPFEM_DEVICE_PLUGINS_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/hapfem/devices)
target_compile_definitions(hapfem-device PRIVATE
  HAPFEM_DEVICE_PLUGINS_FROM_BIN="${HAPFEM_DEVICE_PLUGINS_FROM_BIN}")
find_package(nlohmann_json 3 REQUIRED)
target_include_directories(hapfem-device PRIVATE ${PROJECT_SOURCE_DIR}/clients/device_plugins/include)
target_link_libraries(hapfem-device PRIVATE hapfem_client hapfem_device_config CLI11::CLI11
                      nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS} hapfem_warnings)
