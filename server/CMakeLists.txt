# hapfem_server: the daemon's parts (the fixed-rate loop's schedule and force safety so far).
add_library(hapfem_server STATIC
  force_guard.cc
  tick_schedule.cc
)
target_include_directories(hapfem_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hapfem_server PUBLIC Eigen3::Eigen PRIVATE hapfem_warnings)
