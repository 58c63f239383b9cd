# hapfem_server: the daemon's parts (loop, simulation, sessions, network, metrics, config);
# hapfemd: the daemon.
# The recording format: C++ from server/recording.fbs at build time.
find_package(FlatBuffers 2 REQUIRED CONFIG)
set(HAPFEM_RECORDING_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${HAPFEM_RECORDING_GENERATED}/server/recording_generated.h
  COMMAND flatbuffers::flatc --cpp --scoped-enums -o ${HAPFEM_RECORDING_GENERATED}/server
          ${CMAKE_CURRENT_SOURCE_DIR}/recording.fbs
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/recording.fbs
  COMMENT "flatc: C++ code for server/recording.fbs")
add_custom_target(hapfem_recording_generated
                  DEPENDS ${HAPFEM_RECORDING_GENERATED}/server/recording_generated.h)

add_library(hapfem_server STATIC
  clock.cc
  command_authority.cc
  command_broker.cc
  key_ring.cc
  cookie_jar.cc
  daemon_config.cc
  fixed_rate_loop.cc
  frame_layout.cc
  force_guard.cc
  handshake_gate.cc
  http_server.cc
  latency_histogram.cc
  logging.cc
  mesh_transfer.cc
  metrics_page.cc
  process_metrics.cc
  net_counters.cc
  network.cc
  rate_limiter.cc
  realtime.cc
  recorder.cc
  rendered_page.cc
  replay.cc
  replay_cache.cc
  scene_loader.cc
  rotation_spread_watch.cc
  scene_model.cc
  scene_runtime.cc
  session_manager.cc
  session_streams.cc
  session_table.cc
  simulation.cc
  stream_schedule.cc
  tick_schedule.cc
)
add_dependencies(hapfem_server hapfem_recording_generated)
target_include_directories(hapfem_server PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(hapfem_server SYSTEM PUBLIC ${HAPFEM_RECORDING_GENERATED})
find_package(spdlog REQUIRED)
find_package(PkgConfig REQUIRED)
target_compile_definitions(hapfem_server PRIVATE HAPFEM_VERSION="${PROJECT_VERSION}"
                           HAPFEM_BUILD_TYPE="${CMAKE_BUILD_TYPE}" HAPFEM_SANITIZE="${HAPFEM_SANITIZE}")
target_link_libraries(hapfem_server PUBLIC hapfem_solver hapfem_io hapfem_protocol hapfem_asio Eigen3::Eigen
                      spdlog::spdlog PkgConfig::SODIUM PRIVATE hapfem_warnings)

find_package(CLI11 REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
add_executable(hapfemd main.cc)
target_compile_definitions(hapfemd PRIVATE HAPFEM_VERSION="${PROJECT_VERSION}")
target_link_libraries(hapfemd PRIVATE hapfem_server CLI11::CLI11 PkgConfig::SYSTEMD hapfem_warnings)
