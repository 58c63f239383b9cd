# hapfem-bench: step time sweeps of the grouped solver (docs/PERFORMANCE.md).
add_executable(hapfem-bench main.cc interleaved.cc)
target_link_libraries(hapfem-bench PRIVATE hapfem_experiments CLI11::CLI11 hapfem_warnings)

