# hapfem-sim: command-line demo of the solver on a scene file.
add_executable(hapfem-sim main.cc)
target_link_libraries(hapfem-sim PRIVATE hapfem_io hapfem_experiments CLI11::CLI11 hapfem_warnings)
