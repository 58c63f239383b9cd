# hapfem-protocol-bench: Google Benchmark timings of the codec (docs/PROTOCOL.md "Costs").
find_package(benchmark REQUIRED)
add_executable(hapfem-protocol-bench main.cc)
target_link_libraries(hapfem-protocol-bench PRIVATE hapfem_protocol benchmark::benchmark
                      hapfem_warnings)
