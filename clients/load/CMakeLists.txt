# hapfem-load: the scripted load-test client (docs/CLIENTS.md).
add_executable(hapfem-load
  load_report.cc
  load_run.cc
  main.cc
)
target_compile_definitions(hapfem-load PRIVATE
  HAPFEM_LOAD_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plot_load.py")
target_link_libraries(hapfem-load PRIVATE hapfem_client CLI11::CLI11 hapfem_warnings)
