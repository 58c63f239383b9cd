# hapfem-load: the scripted load-test client (docs/CLIENTS.md).
add_executable(hapfem-load
  load_report.cc
  load_run.cc
  main.cc
)
# plot_load.py beside the program in the build tree; installed, it is in the data folder, which
# the program finds relative to itself (no path of this machine compiled in).
configure_file(plot_load.py ${CMAKE_CURRENT_BINARY_DIR}/plot_load.py COPYONLY)
file(RELATIVE_PATH HAPFEM_LOAD_DATA_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/hapfem)
target_compile_definitions(hapfem-load PRIVATE
  HAPFEM_LOAD_DATA_FROM_BIN="${HAPFEM_LOAD_DATA_FROM_BIN}")
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(hapfem-load PRIVATE hapfem_client CLI11::CLI11 nlohmann_json::nlohmann_json
                      hapfem_warnings)
