# Device plugins on stand-ins for the vendor SDKs, which cannot be installed here: fake
# libraries with the SDKs' names, symbols, units and calling pattern, simulating a device
# (docs/CLIENTS.md "Device plugins"). Not in sanitizer builds (the fakes are loaded by a
# plugin with dlopen, which a sanitizer's runtime does not follow into an unsanitized SDK).
if(HAPFEM_SANITIZE)
  return()
endif()
find_package(Threads REQUIRED)
add_library(fake_dhd SHARED fake_dhd.cc)
set_target_properties(fake_dhd PROPERTIES OUTPUT_NAME dhd
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fake_sdk
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(fake_dhd PRIVATE hapfem_client hapfem_warnings)
target_link_options(fake_dhd PRIVATE -Wl,--exclude-libs,ALL)

add_library(fake_hd SHARED fake_hd.cc)
set_target_properties(fake_hd PROPERTIES OUTPUT_NAME HD
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fake_sdk
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(fake_hd PRIVATE hapfem_client Threads::Threads hapfem_warnings)
target_link_options(fake_hd PRIVATE -Wl,--exclude-libs,ALL)
add_dependencies(fake_hd hapfem-device-openhaptics)
add_dependencies(fake_dhd hapfem-device-dhd)

foreach(plugin dhd openhaptics)
  add_test(NAME hapfem_device_plugin_${plugin}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/device_plugin.sh ${plugin} ${PROJECT_SOURCE_DIR}
                   $<TARGET_FILE:hapfemd> $<TARGET_FILE:hapfem-device>
                   ${CMAKE_CURRENT_BINARY_DIR}/fake_sdk ${CMAKE_CURRENT_BINARY_DIR}/work_${plugin})
  set_tests_properties(hapfem_device_plugin_${plugin} PROPERTIES TIMEOUT 300)
endforeach()
