// The C API (clients/c_api/include/hapfem/hapfem_client.h): bad arguments, a silent server and
// the real daemon (127.0.0.1 only), through the shared library.
#include <hapfem/hapfem_client.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "daemon_process.h"

namespace hapfem::client {
namespace {

using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;

// A viewer session with the mesh and 30 Hz frames; null (hapfem_last_error says why) if refused.
hapfem_session* OpenViewer(uint16_t port) {
  hapfem_config config;
  hapfem_config_default(&config);
  config.port = port;
  config.role = HAPFEM_ROLE_VIEWER;
  config.vertex_frames_hz = 30;
  config.fetch_mesh = 1;
  hapfem_session* session = nullptr;
  return hapfem_open(&config, 6000, &session) == HAPFEM_OK ? session : nullptr;
}

TEST(CApiTest, BadArgumentsAreRefusedWithAnError) {
  hapfem_session* session = reinterpret_cast<hapfem_session*>(1);
  EXPECT_EQ(hapfem_open(nullptr, 100, &session), HAPFEM_E_ARGUMENT);
  EXPECT_EQ(session, nullptr);
  EXPECT_NE(std::string(hapfem_last_error()), "");
  hapfem_config config;
  hapfem_config_default(&config);
  config.role = 9;
  EXPECT_EQ(hapfem_open(&config, 100, &session), HAPFEM_E_ARGUMENT);
  EXPECT_EQ(hapfem_send_pose(nullptr, nullptr, nullptr, nullptr, nullptr), HAPFEM_E_ARGUMENT);
  hapfem_contact_model model;
  EXPECT_EQ(hapfem_get_contact_model(nullptr, &model), HAPFEM_E_ARGUMENT);
  EXPECT_EQ(hapfem_renderer_render(nullptr, nullptr, 0, nullptr), HAPFEM_E_ARGUMENT);
  EXPECT_EQ(hapfem_set_grasp(nullptr, 1), HAPFEM_E_ARGUMENT);
  hapfem_close(nullptr);  // allowed
  EXPECT_NE(std::string(hapfem_version()).find("protocol 1"), std::string::npos);
  hapfem_event event;
  EXPECT_EQ(hapfem_next_event(nullptr, &event), HAPFEM_E_ARGUMENT);
  uint32_t id = 0;
  EXPECT_EQ(hapfem_send_command(nullptr, HAPFEM_COMMAND_RESET, nullptr, &id), HAPFEM_E_ARGUMENT);
  int state = -1;
  EXPECT_EQ(hapfem_get_state(nullptr, &state), HAPFEM_E_ARGUMENT);
}

TEST(CApiTest, TheRenderersPassivityControllerIsOnByDefaultAndCanBeSet) {
  // 2 N up at z = 10 mm, found with the device already there: nothing stored, so the
  // controller renders nothing until the hand pushes; without it, F0 at once.
  hapfem_contact_model model{};
  model.pose_position_m[2] = 0.01;
  model.force_n[2] = 2.0;
  model.stiffness_n_per_m[8] = -400.0;
  model.validity_radius_m = 0.005;
  model.expires_ns = 1'000'000'000;
  const double x[3] = {0, 0, 0.01};
  double f[3] = {1, 1, 1};
  hapfem_renderer* r = hapfem_renderer_create(3.3, 400.0);
  ASSERT_NE(r, nullptr);
  ASSERT_EQ(hapfem_renderer_set_model(r, &model), HAPFEM_OK);
  ASSERT_EQ(hapfem_renderer_render(r, x, 0, f), HAPFEM_OK);
  EXPECT_EQ(f[2], 0.0);
  EXPECT_EQ(hapfem_renderer_dissipated_energy_j(r), 0.0);
  EXPECT_EQ(hapfem_renderer_set_passivity(r, 1, 0.0), HAPFEM_E_ARGUMENT);
  EXPECT_NE(std::string(hapfem_last_error()).find("max_damping_n_s_per_m"), std::string::npos);
  ASSERT_EQ(hapfem_renderer_set_passivity(r, 0, 20.0), HAPFEM_OK);
  ASSERT_EQ(hapfem_renderer_set_model(r, &model), HAPFEM_OK);
  ASSERT_EQ(hapfem_renderer_render(r, x, 0, f), HAPFEM_OK);
  EXPECT_NEAR(f[2], 1.0, 1e-12);  // from zero by the 1 N per tick slew clamp
  EXPECT_EQ(hapfem_renderer_set_passivity(nullptr, 1, 2.0), HAPFEM_E_ARGUMENT);
  EXPECT_EQ(hapfem_renderer_dissipated_energy_j(nullptr), 0.0);
  hapfem_renderer_destroy(r);
}

TEST(CApiTest, TheLibrarysAbiIsTheHeadersAndAShortConfigIsRefused) {
  EXPECT_EQ(hapfem_abi_version(), static_cast<uint32_t>(HAPFEM_ABI_VERSION));
  hapfem_config config;
  hapfem_config_default(&config);
  EXPECT_EQ(config.struct_size, sizeof(hapfem_config));
  EXPECT_EQ(config.event_mask, HAPFEM_EVENTS_ALL);
  config.struct_size = sizeof(hapfem_config) - 8;  // a caller built against an older header
  hapfem_session* session = nullptr;
  EXPECT_EQ(hapfem_connect(&config, &session), HAPFEM_E_ARGUMENT);
  EXPECT_EQ(session, nullptr);
  EXPECT_NE(std::string(hapfem_last_error()).find("struct_size"), std::string::npos)
      << hapfem_last_error();
}

TEST(CApiTest, ASilentServerIsNoAnswerWithinTheTimeout) {
  uint16_t silent_port = 0;
  const int silent = server::testing::BindLoopbackUdp(&silent_port);
  ASSERT_GE(silent, 0);
  hapfem_config config;
  hapfem_config_default(&config);
  config.port = silent_port;
  hapfem_session* session = nullptr;
  EXPECT_EQ(hapfem_open(&config, 300, &session), HAPFEM_E_NO_ANSWER);
  EXPECT_EQ(session, nullptr);
  close(silent);
}

TEST(CApiTest, AConnectReturnsAtOnceAndAnUnansweredOneClosesThroughAnEvent) {
  uint16_t silent_port = 0;
  const int silent = server::testing::BindLoopbackUdp(&silent_port);
  ASSERT_GE(silent, 0);
  hapfem_config config;
  hapfem_config_default(&config);
  config.port = silent_port;
  hapfem_session* session = nullptr;
  ASSERT_EQ(hapfem_connect(&config, &session), HAPFEM_OK) << hapfem_last_error();
  int state = -1;
  EXPECT_EQ(hapfem_get_state(session, &state), HAPFEM_OK);
  EXPECT_EQ(state, HAPFEM_STATE_CONNECTING);  // the server never answers
  // The Hellos run out (20 of them, 250 ms apart): a STATE event says closed, no answer.
  hapfem_event event{};
  bool closed = false;
  for (int i = 0; i < 1000 && !closed; ++i) {
    while (!closed && hapfem_next_event(session, &event) == HAPFEM_OK)
      closed = event.kind == HAPFEM_EVENT_STATE && event.state == HAPFEM_STATE_CLOSED;
    if (!closed) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(closed);
  EXPECT_EQ(event.status, HAPFEM_E_NO_ANSWER);
  EXPECT_EQ(hapfem_get_state(session, &state), HAPFEM_E_NO_ANSWER);
  EXPECT_EQ(state, HAPFEM_STATE_CLOSED);
  hapfem_close(session);
  close(silent);
}

// Drains the session's events for up to timeout_ms, into *events; stops early once `done`
// says so of the events so far.
template <typename Done>
void DrainEvents(hapfem_session* session, int timeout_ms, std::vector<hapfem_event>* events,
                 Done done) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < until && !done(*events)) {
    hapfem_event event;
    while (hapfem_next_event(session, &event) == HAPFEM_OK) events->push_back(event);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

size_t CountKind(const std::vector<hapfem_event>& events, int kind) {
  return static_cast<size_t>(std::count_if(
      events.begin(), events.end(), [kind](const hapfem_event& e) { return e.kind == kind; }));
}

TEST(CApiTest, AGameLoopDrainsStateModelsStatsMeshAndCommandResultsWithoutWaiting) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  hapfem_config config;
  hapfem_config_default(&config);
  config.port = daemon.udp_port();
  config.stats_hz = 20;
  config.fetch_mesh = 1;
  hapfem_session* session = nullptr;
  ASSERT_EQ(hapfem_connect(&config, &session), HAPFEM_OK) << hapfem_last_error();
  std::vector<hapfem_event> events;
  DrainEvents(session, 5000, &events, [](const std::vector<hapfem_event>& e) {
    return CountKind(e, HAPFEM_EVENT_STATE) > 0;
  });
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.front().kind, HAPFEM_EVENT_STATE);
  EXPECT_EQ(events.front().state, HAPFEM_STATE_CONNECTED);

  // Poses (as a servo thread would send them) while the game loop drains, and a command.
  const double p[3] = {0.2, 0.0, 0.2};  // above the beam: no contact
  for (int i = 0; i < 50; ++i) {
    ASSERT_EQ(hapfem_send_pose(session, p, nullptr, nullptr, nullptr), HAPFEM_OK);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  uint32_t command_id = 0;
  ASSERT_EQ(hapfem_send_command(session, HAPFEM_COMMAND_RESET, nullptr, &command_id), HAPFEM_OK);
  DrainEvents(session, 5000, &events, [](const std::vector<hapfem_event>& e) {
    return CountKind(e, HAPFEM_EVENT_COMMAND_RESULT) > 0 && CountKind(e, HAPFEM_EVENT_STATS) > 1 &&
           CountKind(e, HAPFEM_EVENT_MESH) > 0;
  });
  EXPECT_EQ(CountKind(events, HAPFEM_EVENT_MESH), 1u);
  EXPECT_GE(CountKind(events, HAPFEM_EVENT_STATS), 2u);
  ASSERT_EQ(CountKind(events, HAPFEM_EVENT_COMMAND_RESULT), 1u);
  uint64_t last_tick = 0;
  int64_t last_time_ns = 0;
  for (const hapfem_event& e : events) {
    EXPECT_GE(e.time_ns, last_time_ns);  // queued in order
    last_time_ns = e.time_ns;
    if (e.kind == HAPFEM_EVENT_COMMAND_RESULT) {
      EXPECT_EQ(e.command_id, command_id);
      EXPECT_EQ(e.status, HAPFEM_OK);
    }
    if (e.kind == HAPFEM_EVENT_CONTACT_MODEL) {
      EXPECT_GT(e.sim_tick, last_tick);  // newest-wins stream: ticks only go up
      EXPECT_EQ(e.contact_model.sim_tick, e.sim_tick);
      EXPECT_EQ(e.contact_model.force_n[2], 0.0);  // above the beam
      last_tick = e.sim_tick;
    }
    if (e.kind == HAPFEM_EVENT_STATS) {
      EXPECT_GT(e.stats.ticks_run, 0u);
    }
  }
  EXPECT_GT(CountKind(events, HAPFEM_EVENT_CONTACT_MODEL), 10u);
  hapfem_stats stats;
  EXPECT_EQ(hapfem_get_stats(session, &stats), HAPFEM_OK);
  hapfem_status status;
  ASSERT_EQ(hapfem_get_status(session, &status), HAPFEM_OK);
  EXPECT_EQ(status.events_dropped, 0u);
  hapfem_close(session);
}

// The welcome's tool and world reach the C API: a capsule tool and gravity along -y.
TEST(CApiTest, TheWorldSaysTheToolGravityAndUp) {
  DaemonProcess daemon(
      DaemonConfigText("[probe]\nshape = \"capsule\"\nradius_m = 0.005\nlength_m = 0.08\n"
                       "[boundary]\ngravity_m_per_s2 = [0.0, -9.81, 0.0]\n"));
  ASSERT_TRUE(daemon.running());
  hapfem_config config;
  hapfem_config_default(&config);
  config.port = daemon.udp_port();
  hapfem_session* session = nullptr;
  ASSERT_EQ(hapfem_open(&config, 5000, &session), HAPFEM_OK) << hapfem_last_error();
  hapfem_world world;
  ASSERT_EQ(hapfem_get_world(session, &world), HAPFEM_OK) << hapfem_last_error();
  EXPECT_EQ(world.tool_shape, HAPFEM_TOOL_CAPSULE);
  EXPECT_FLOAT_EQ(world.tool_radius_m, 0.005f);  // float on the wire
  EXPECT_FLOAT_EQ(world.tool_length_m, 0.08f);
  EXPECT_FLOAT_EQ(world.gravity_m_per_s2[1], -9.81f);
  EXPECT_EQ(world.gravity_m_per_s2[0], 0.0);
  EXPECT_EQ(world.gravity_m_per_s2[2], 0.0);
  EXPECT_EQ(world.up[0], 0.0);
  EXPECT_EQ(world.up[1], 1.0);
  EXPECT_EQ(world.up[2], 0.0);
  EXPECT_EQ(hapfem_get_world(session, nullptr), HAPFEM_E_ARGUMENT);
  hapfem_close(session);
}

TEST(CApiTest, TheEventMaskChoosesWhatIsQueuedAndAFullQueueCountsWhatItDrops) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  hapfem_config config;
  hapfem_config_default(&config);
  config.port = daemon.udp_port();
  config.event_mask = 1u << HAPFEM_EVENT_STATE;  // no contact models
  hapfem_session* quiet = nullptr;
  ASSERT_EQ(hapfem_open(&config, 6000, &quiet), HAPFEM_OK) << hapfem_last_error();
  config.event_mask = HAPFEM_EVENTS_ALL;
  hapfem_session* flooded = nullptr;
  ASSERT_EQ(hapfem_open(&config, 6000, &flooded), HAPFEM_OK) << hapfem_last_error();
  // Both probes send poses, nobody drains: a model a tick fills the second queue.
  const double p[3] = {0.1, 0.0, 0.2};
  hapfem_status status{};
  for (int i = 0; i < 5000 && status.events_dropped == 0; ++i) {
    hapfem_send_pose(quiet, p, nullptr, nullptr, nullptr);
    hapfem_send_pose(flooded, p, nullptr, nullptr, nullptr);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ASSERT_EQ(hapfem_get_status(flooded, &status), HAPFEM_OK);
  }
  EXPECT_GT(status.events_dropped, 0u);
  size_t drained = 0;
  hapfem_event event;
  while (hapfem_next_event(flooded, &event) == HAPFEM_OK && drained <= 2000) ++drained;
  EXPECT_GE(drained, 1024u);       // the queue's capacity, full when it dropped ...
  EXPECT_LT(drained, 1024u + 64);  // ... plus what came while it was drained
  std::vector<hapfem_event> quiet_events;
  while (hapfem_next_event(quiet, &event) == HAPFEM_OK) quiet_events.push_back(event);
  EXPECT_EQ(CountKind(quiet_events, HAPFEM_EVENT_CONTACT_MODEL), 0u);
  EXPECT_EQ(CountKind(quiet_events, HAPFEM_EVENT_STATE), quiet_events.size());
  ASSERT_EQ(hapfem_get_status(quiet, &status), HAPFEM_OK);
  EXPECT_GT(status.contact_models, 100u);  // they came, and were not queued
  EXPECT_EQ(status.events_dropped, 0u);
  hapfem_close(quiet);
  hapfem_close(flooded);
}

TEST(CApiTest, AViewerGetsTheMeshAFrameAndCommandResults) {
  // An operator's viewer: the config grants it commands (by default only haptic sessions may).
  DaemonProcess daemon(
      DaemonConfigText("[authority]\nviewer = [\"Pause\", \"Resume\", \"LoadScene\"]\n"));
  ASSERT_TRUE(daemon.running());
  hapfem_session* session = OpenViewer(daemon.udp_port());
  ASSERT_NE(session, nullptr) << hapfem_last_error();
  hapfem_status status;
  ASSERT_EQ(hapfem_get_status(session, &status), HAPFEM_OK);
  EXPECT_EQ(status.connected, 1);
  EXPECT_EQ(status.tick_rate_hz, 1000.0);
  hapfem_contact_model model;
  EXPECT_EQ(hapfem_get_contact_model(session, &model), HAPFEM_E_NONE_YET);

  size_t vertices = 0, triangles = 0;
  int result = HAPFEM_E_NONE_YET;
  for (int i = 0; i < 300 && result == HAPFEM_E_NONE_YET; ++i) {
    result = hapfem_get_mesh(session, nullptr, 0, nullptr, 0, &vertices, &triangles);
    if (result == HAPFEM_E_NONE_YET) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(result, HAPFEM_E_TOO_SMALL);  // the sizes, with no buffers
  EXPECT_EQ(vertices, status.vertex_count);
  EXPECT_EQ(triangles, status.triangle_count);
  std::vector<float> positions(3 * vertices);
  std::vector<uint32_t> indices(3 * triangles);
  EXPECT_EQ(hapfem_get_mesh(session, positions.data(), vertices, indices.data(), triangles,
                            &vertices, &triangles),
            HAPFEM_OK);
  uint32_t frame = 0;
  result = HAPFEM_E_NONE_YET;
  for (int i = 0; i < 300 && result == HAPFEM_E_NONE_YET; ++i) {
    result = hapfem_get_frame(session, positions.data(), vertices, &frame);
    if (result == HAPFEM_E_NONE_YET) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(result, HAPFEM_OK);
  EXPECT_GT(frame, 0u);
  EXPECT_EQ(hapfem_get_frame(session, positions.data(), vertices - 1, &frame), HAPFEM_E_TOO_SMALL);
  EXPECT_EQ(hapfem_command(session, HAPFEM_COMMAND_PAUSE, nullptr, 2000), HAPFEM_OK)
      << hapfem_last_error();
  EXPECT_EQ(hapfem_command(session, HAPFEM_COMMAND_RESUME, nullptr, 2000), HAPFEM_OK);
  EXPECT_EQ(hapfem_command(session, HAPFEM_COMMAND_LOAD_SCENE, "no_such_scene.toml", 2000),
            HAPFEM_E_REJECTED);
  EXPECT_NE(std::string(hapfem_last_error()).find("command refused"), std::string::npos)
      << hapfem_last_error();
  hapfem_close(session);
}

TEST(CApiTest, AViewerGetsTheVisualSurfaceRebuiltFromEachFrame) {
  DaemonProcess daemon(server::testing::OrganDaemonConfigText());
  ASSERT_TRUE(daemon.running());
  hapfem_session* session = OpenViewer(daemon.udp_port());
  ASSERT_NE(session, nullptr) << hapfem_last_error();
  size_t vertices = 0, triangles = 0;
  int has_tex_coords = 0;
  int result = HAPFEM_E_NONE_YET;
  for (int i = 0; i < 500 && result == HAPFEM_E_NONE_YET; ++i) {
    result = hapfem_get_visual_mesh(session, nullptr, 0, nullptr, 0, &vertices, &triangles,
                                    &has_tex_coords);
    if (result == HAPFEM_E_NONE_YET) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(result, HAPFEM_E_TOO_SMALL) << hapfem_last_error();  // the sizes, with no buffers
  EXPECT_EQ(vertices, 2562u);
  EXPECT_EQ(triangles, 5120u);
  EXPECT_EQ(has_tex_coords, 1);
  std::vector<uint32_t> indices(3 * triangles);
  std::vector<float> uv(2 * vertices), positions(3 * vertices), normals(3 * vertices);
  ASSERT_EQ(hapfem_get_visual_mesh(session, indices.data(), triangles, uv.data(), vertices,
                                   &vertices, &triangles, &has_tex_coords),
            HAPFEM_OK);
  EXPECT_LT(*std::max_element(indices.begin(), indices.end()), vertices);
  uint32_t frame = 0;
  result = HAPFEM_E_NONE_YET;
  for (int i = 0; i < 300 && result == HAPFEM_E_NONE_YET; ++i) {
    result = hapfem_get_visual_frame(session, positions.data(), normals.data(), vertices, &frame);
    if (result == HAPFEM_E_NONE_YET) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(result, HAPFEM_OK) << hapfem_last_error();
  EXPECT_GT(frame, 0u);
  // Where the body is: within 1 cm of the FEM mesh's rest box (the visual surface is within
  // 2.6 mm of the FEM surface, the body sags about 6 mm); the normals are unit.
  size_t frame_vertices = 0, fem_triangles = 0;
  hapfem_get_mesh(session, nullptr, 0, nullptr, 0, &frame_vertices, &fem_triangles);
  std::vector<float> rest(3 * frame_vertices);
  std::vector<uint32_t> fem_indices(3 * fem_triangles);
  ASSERT_EQ(hapfem_get_mesh(session, rest.data(), frame_vertices, fem_indices.data(), fem_triangles,
                            &frame_vertices, &fem_triangles),
            HAPFEM_OK);
  for (size_t v = 0; v < vertices; ++v) {
    for (int k = 0; k < 3; ++k) {
      float lo = rest[k], hi = rest[k];
      for (size_t f = 0; f < frame_vertices; ++f) {
        lo = std::min(lo, rest[3 * f + k]);
        hi = std::max(hi, rest[3 * f + k]);
      }
      EXPECT_GT(positions[3 * v + k], lo - 0.01f) << v;
      EXPECT_LT(positions[3 * v + k], hi + 0.01f) << v;
    }
    const float* n = &normals[3 * v];
    EXPECT_NEAR(std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1.0f, 1e-5f) << v;
  }
  EXPECT_EQ(
      hapfem_get_visual_frame(session, positions.data(), normals.data(), vertices - 1, &frame),
      HAPFEM_E_TOO_SMALL);
  hapfem_close(session);
}

TEST(CApiTest, AScenesWithoutAVisualSurfaceSayItHasNone) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  hapfem_session* session = OpenViewer(daemon.udp_port());
  ASSERT_NE(session, nullptr) << hapfem_last_error();
  size_t vertices = 0, triangles = 0;
  for (int i = 0; i < 300 && hapfem_get_mesh(session, nullptr, 0, nullptr, 0, &vertices,
                                             &triangles) == HAPFEM_E_NONE_YET;
       ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  int has_tex_coords = 0;
  EXPECT_EQ(hapfem_get_visual_mesh(session, nullptr, 0, nullptr, 0, &vertices, &triangles,
                                   &has_tex_coords),
            HAPFEM_E_NONE_YET);
  EXPECT_STREQ(hapfem_last_error(), "the scene has no visual surface");
  hapfem_close(session);
}

}  // namespace
}  // namespace hapfem::client
