# Install rules, the exported CMake package, the pkg-config file and the Debian packages (CPack).
# Components, one Debian package each (docs/OPERATIONS.md "Packages"):
#   server   hapfem               the daemon, the tools, the systemd units, the configs, the docs
#   runtime  libhapfem-client0    libhapfem_client.so.0 (the C API)
#   dev      libhapfem-client-dev  headers, the static C++ client library, CMake package, .pc
#   python   python3-hapfem       the Python client with its generated protocol code (its pip
#                                 package is clients/python/pyproject.toml)
include(CMakePackageConfigHelpers)

set(HAPFEM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/hapfem)
set(HAPFEM_DATA_DIR ${CMAKE_INSTALL_DATADIR}/hapfem)
set(HAPFEM_DOC_DIR ${CMAKE_INSTALL_DATADIR}/doc/hapfem)
# Installs FILES into the system folder `system` (e.g. /etc/hapfem) when the prefix chosen at
# install time is /usr (a system install, the Debian packages), and into <prefix>/<local> for
# any other prefix (cmake --install --prefix P writes nothing outside P). Decided when
# installing, since --prefix overrides the configured prefix then.
function(hapfem_install_system_files component system local)
  set(rename)
  cmake_parse_arguments(ARG "" "RENAME" "FILES" ${ARGN})
  if(ARG_RENAME)
    set(rename "RENAME ${ARG_RENAME}")
  endif()
  install(CODE "
    if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
      set(_hapfem_destination \"${system}\")
    else()
      set(_hapfem_destination \"\${CMAKE_INSTALL_PREFIX}/${local}\")
    endif()
    file(INSTALL DESTINATION \"\${_hapfem_destination}\" TYPE FILE ${rename}
         FILES ${ARG_FILES})" COMPONENT ${component})
endfunction()

# ---- server: the daemon and the tools
install(TARGETS hapfemd hapfem-load hapfem-device hapfem-view hapfem-sim hapfem-mesh
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT server)
# hapfem-device's plugins, where it looks for them relative to itself (clients/device).
install(TARGETS hapfem-device-sim-touch hapfem-device-sim-omega hapfem-device-dhd
                hapfem-device-openhaptics
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/hapfem/devices COMPONENT server)
hapfem_install_system_files(server /etc/hapfem ${CMAKE_INSTALL_SYSCONFDIR}/hapfem
  RENAME hapfemd.toml FILES ${PROJECT_SOURCE_DIR}/configs/default.toml)
install(FILES configs/beam.toml configs/beam_fine.toml configs/cube.toml
        DESTINATION ${HAPFEM_DATA_DIR}/scenes COMPONENT server)
install(FILES configs/devices/touch.toml configs/devices/omega.toml
        DESTINATION ${HAPFEM_DATA_DIR}/devices COMPONENT server)
install(FILES clients/load/plot_load.py DESTINATION ${HAPFEM_DATA_DIR} COMPONENT server)
install(FILES configs/monitoring/hapfem-dashboard.json configs/monitoring/hapfem-alerts.yml
              configs/monitoring/hapfem-alerts-test.yml configs/monitoring/prometheus-scrape.yml
        DESTINATION ${HAPFEM_DATA_DIR}/monitoring COMPONENT server)
# The two units share their [Service] settings (the hardening) from one file.
file(READ configs/hapfemd-service-common.in HAPFEM_UNIT_COMMON)
foreach(unit hapfemd.service hapfemd@.service)
  configure_file(configs/${unit}.in ${PROJECT_BINARY_DIR}/packaging/${unit} @ONLY)
  # Debian keeps system units in /lib/systemd/system.
  hapfem_install_system_files(server /lib/systemd/system lib/systemd/system
    FILES ${PROJECT_BINARY_DIR}/packaging/${unit})
endforeach()
install(FILES README.md docs/OPERATIONS.md docs/CONFIG.md docs/PROTOCOL.md docs/CLIENTS.md
              docs/HAPTICS.md docs/SOLVER.md docs/PERFORMANCE.md docs/ACCURACY.md
              docs/RELIABILITY.md
        DESTINATION ${HAPFEM_DOC_DIR} COMPONENT server)

# ---- runtime and dev: the C API, the C++ client library, headers, CMake package, pkg-config
install(TARGETS hapfem_c EXPORT hapfemCApiTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime NAMELINK_COMPONENT dev
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES clients/c_api/include/hapfem/hapfem_client.h
              clients/device_plugins/include/hapfem/hapfem_device_plugin.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hapfem COMPONENT dev)
install(TARGETS hapfem_client_portable hapfem_protocol_portable EXPORT hapfemClientTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
install(FILES clients/client.h clients/connection.h clients/contact_renderer.h
              clients/device_bridge.h clients/haptic_device.h clients/mapped_device.h
              clients/probe_motion.h
              clients/server_metrics.h clients/simulated_device.h clients/statistics.h
              clients/udp_socket.h clients/visual_surface.h
        DESTINATION ${HAPFEM_INSTALL_INCLUDEDIR}/clients COMPONENT dev)
install(FILES protocol/chunking.h protocol/clock_sync.h protocol/codec.h
              protocol/control_channel.h protocol/datagram_gate.h protocol/messages.h
              protocol/sealing.h protocol/wire.h
              ${PROJECT_BINARY_DIR}/protocol/generated/protocol/hapfem_generated.h
        DESTINATION ${HAPFEM_INSTALL_INCLUDEDIR}/protocol COMPONENT dev)
install(EXPORT hapfemCApiTargets NAMESPACE hapfem:: DESTINATION ${HAPFEM_CMAKE_DIR}
        COMPONENT dev)
install(EXPORT hapfemClientTargets NAMESPACE hapfem:: DESTINATION ${HAPFEM_CMAKE_DIR}
        COMPONENT dev)
configure_package_config_file(cmake/hapfemConfig.cmake.in
  ${PROJECT_BINARY_DIR}/packaging/hapfemConfig.cmake INSTALL_DESTINATION ${HAPFEM_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/packaging/hapfemConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/packaging/hapfemConfig.cmake
              ${PROJECT_BINARY_DIR}/packaging/hapfemConfigVersion.cmake
        DESTINATION ${HAPFEM_CMAKE_DIR} COMPONENT dev)
# The Unity package (clients/unity): the C# binding and samples, with the Linux x86-64 library
# where Unity looks for a package's native plugins. Under the library folder, since it holds
# a binary for one architecture.
set(HAPFEM_UNITY_DIR ${CMAKE_INSTALL_LIBDIR}/hapfem/unity)
install(DIRECTORY clients/unity/com.hapfem.client DESTINATION ${HAPFEM_UNITY_DIR} COMPONENT dev)
set(HAPFEM_UNITY_PLUGIN_DIR ${HAPFEM_UNITY_DIR}/com.hapfem.client/Runtime/Plugins/x86_64)
install(FILES $<TARGET_FILE:hapfem_c> RENAME libhapfem_client.so
        DESTINATION ${HAPFEM_UNITY_PLUGIN_DIR} COMPONENT dev)
# A copied file is not stripped as an installed target is (CPACK_STRIP_FILES): strip it here.
install(CODE "execute_process(COMMAND ${CMAKE_STRIP} --strip-unneeded
  \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${HAPFEM_UNITY_PLUGIN_DIR}/libhapfem_client.so\"
  COMMAND_ERROR_IS_FATAL ANY)" COMPONENT dev)
# ---- python: the Python client and its generated protocol code, where Debian's python3 looks
install(DIRECTORY clients/python/hapfem_client clients/python/hapfem
        DESTINATION lib/python3/dist-packages COMPONENT python
        PATTERN __pycache__ EXCLUDE)

# The .pc file finds the prefix from where it lies, so that the tree installs under any prefix.
file(RELATIVE_PATH HAPFEM_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(cmake/hapfem_client.pc.in ${PROJECT_BINARY_DIR}/packaging/hapfem_client.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/packaging/hapfem_client.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)
