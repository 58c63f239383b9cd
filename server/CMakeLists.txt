# hapfem_server: the daemon's parts (loop, simulation, sessions, network, metrics, config);
# hapfemd: the daemon.
add_library(hapfem_server STATIC
  clock.cc
  daemon_config.cc
  fixed_rate_loop.cc
  force_guard.cc
  latency_histogram.cc
  scene_runtime.cc
  simulation.cc
  tick_schedule.cc
)
target_include_directories(hapfem_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hapfem_server PUBLIC hapfem_solver hapfem_io hapfem_protocol Eigen3::Eigen
                      PRIVATE hapfem_warnings)
