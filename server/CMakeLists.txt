# hapfem_server: the daemon's parts (so far: the fixed-rate loop's schedule, force safety and
# latency histograms).
add_library(hapfem_server STATIC
  force_guard.cc
  latency_histogram.cc
  tick_schedule.cc
)
target_include_directories(hapfem_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hapfem_server PUBLIC Eigen3::Eigen PRIVATE hapfem_warnings)
