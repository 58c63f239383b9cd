# hapfem-accuracy: the paper's experiments as numbers (docs/ACCURACY.md).
add_executable(hapfem-accuracy main.cc)
target_link_libraries(hapfem-accuracy PRIVATE hapfem_experiments hapfem_io CLI11::CLI11 hapfem_warnings)
