# Device plugins (include/hapfem/hapfem_device_plugin.h): shared modules that hapfem-device
# loads by name, built beside it (docs/CLIENTS.md "Device plugins").
function(hapfem_add_device_plugin name)
  add_library(hapfem-device-${name} MODULE ${ARGN})
  set_target_properties(hapfem-device-${name} PROPERTIES
    PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/clients/device
    C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_include_directories(hapfem-device-${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                             ${PROJECT_SOURCE_DIR})
  target_link_options(hapfem-device-${name} PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
  target_link_libraries(hapfem-device-${name} PRIVATE Eigen3::Eigen hapfem_warnings)
  add_dependencies(hapfem-device hapfem-device-${name})
endfunction()

find_package(Threads REQUIRED)

# The simulated Touch and omega.x, one source with the preset's name.
foreach(sim sim-touch sim-omega)
  hapfem_add_device_plugin(${sim} sim_device_plugin.cc)
  target_compile_definitions(hapfem-device-${sim} PRIVATE HAPFEM_SIM_DEVICE="${sim}")
  target_link_libraries(hapfem-device-${sim} PRIVATE hapfem_client)
endforeach()

# Force Dimension's devices through the DHD SDK, loaded at run time (no SDK at build time).
hapfem_add_device_plugin(dhd dhd_device_plugin.cc)
target_link_libraries(hapfem-device-dhd PRIVATE ${CMAKE_DL_LIBS})

# 3D Systems' devices through the OpenHaptics HD API, loaded at run time.
hapfem_add_device_plugin(openhaptics openhaptics_device_plugin.cc)
target_link_libraries(hapfem-device-openhaptics PRIVATE ${CMAKE_DL_LIBS} Threads::Threads)
