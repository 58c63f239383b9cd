# hapfem-haptics: the haptic contact's checks as numbers (docs/HAPTICS.md).
add_executable(hapfem-haptics main.cc haptic_rig.cc device_run.cc)
target_link_libraries(hapfem-haptics PRIVATE hapfem_io hapfem_client CLI11::CLI11 hapfem_warnings)
