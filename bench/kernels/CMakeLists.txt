# hapfem-kernels: Google Benchmark timings of the step's kernels against their alternatives.
find_package(benchmark REQUIRED)
add_executable(hapfem-kernels main.cc)
target_include_directories(hapfem-kernels SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(hapfem-kernels PRIVATE hapfem_experiments ${CHOLMOD_LIBRARY} benchmark::benchmark
                      hapfem_warnings)
