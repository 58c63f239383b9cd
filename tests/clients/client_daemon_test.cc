// The client library against the real hapfemd, over UDP on 127.0.0.1 only. Loops are bounded
// in count and time; nothing asserts wall-clock speed.
#include "clients/client.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "clients/server_metrics.h"
#include "clients/visual_surface.h"
#include "daemon_process.h"
#include "solver/probe_tool.h"

namespace hapfem::client {
namespace {

using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;

// The small test beam's top face is at z = 0.05 m; a 2 cm probe touches it at z = 0.07 m.
protocol::ProbePose PoseAtDepth(double depth_m) {
  protocol::ProbePose p;
  p.pose = wire::Pose(wire::Vec3(0.35f, 0.0f, static_cast<float>(0.07 - depth_m)),
                      wire::Quat(1, 0, 0, 0));
  return p;
}

ClientSettings SettingsFor(const DaemonProcess& daemon, wire::Role role) {
  ClientSettings s;
  s.port = daemon.udp_port();
  s.connection.role = role;
  s.connection.client_name = "client-library-test";
  return s;
}

TEST(ClientDaemonTest, HapticClientFeelsTheBeamAndMeasuresItsLatency) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  ClientSettings settings = SettingsFor(daemon, wire::Role::Haptic);
  std::atomic<int> answered{0}, models{0};
  settings.events.on_pose_answered = [&](uint32_t, int64_t latency_ns) {
    EXPECT_GT(latency_ns, 0);
    ++answered;
  };
  settings.events.on_contact_model = [&](const ContactSample&) { ++models; };
  Client client(settings);
  ASSERT_TRUE(client.Connect());
  const ClientStatus connected = client.status();
  ASSERT_TRUE(connected.welcome);
  EXPECT_EQ(connected.welcome->tick_rate_hz, 1000.0f);

  // From 2 mm above to 6 mm into the top face over 1.2 s, one pose per millisecond, then held.
  double largest_force = 0;
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < 1500; ++i) {
    const double depth = std::min(0.006, -0.002 + 0.008 * i / 1200.0);
    EXPECT_GT(client.SendPose(PoseAtDepth(depth)), 0u);
    if (const std::optional<ContactSample> m = client.contact_model()) {
      const wire::Vec3& f = m->model.force_n;
      largest_force = std::max<double>(largest_force, std::hypot(f.x(), f.y(), f.z()));
      // The expiry is the send time on our clock + valid_for_ns, never later than that after
      // receipt. A model may arrive already expired when a thread here or in the daemon was held
      // up (that is what the expiry is for), so the lower bound only catches a broken clock
      // mapping: one second is far beyond any scheduling delay on this machine.
      EXPECT_EQ(m->model.valid_for_ns, 5'000'000u);  // model_valid_for_ms's default
      EXPECT_LE(m->expires_ns, m->received_ns + m->model.valid_for_ns);
      EXPECT_GT(m->expires_ns, m->received_ns - 1'000'000'000);
    }
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  }
  const ClientStatus s = client.status();
  EXPECT_EQ(s.state, ConnectionState::kConnected);
  EXPECT_GT(largest_force, 0.3);  // 6 mm into the beam on a 400 N/m device coupling: ~1 N
  EXPECT_GT(models.load(), 500);  // a model every tick once poses flow (half, on a busy VM)
  EXPECT_GT(answered.load(), 500);
  EXPECT_EQ(s.counters.poses_sent, 1500u);
  EXPECT_TRUE(s.clock_valid);
  EXPECT_GT(s.smoothed_rtt_ns, 0);
  EXPECT_EQ(s.counters.undecodable, 0u);
  client.Close();
  EXPECT_EQ(client.status().close_reason, CloseReason::kClientGoodbye);
  // The daemon saw the goodbye: its session is gone from the metrics within a second.
  bool gone = false;
  for (int i = 0; i < 100 && !gone; ++i) {
    gone = HttpGet("127.0.0.1", daemon.http_port(), "/metrics").find("hapfem_sessions 0") !=
           std::string::npos;
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(gone);
}

// Grasping through the daemon: pressed 1 mm in, the pose's grasp held, lifted to 4 mm above
// the top: the models say Grasping and the force pulls the device back down; let go, the force
// is gone within the guard's ramp (force.ramp_ticks, 50 by default).
TEST(ClientDaemonTest, AGraspPullsTheDeviceBackAndLetsGo) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  Client client(SettingsFor(daemon, wire::Role::Haptic));
  ASSERT_TRUE(client.Connect());
  const auto flags_of = [](const ContactSample& m) { return m.model.flags; };
  const uint32_t grasping = static_cast<uint32_t>(wire::ContactFlags::Grasping);
  auto next = std::chrono::steady_clock::now();
  std::optional<ContactSample> held, let_go;
  int ticks_to_zero = -1;
  for (int i = 0; i < 2500; ++i) {
    // 1 mm in for 0.5 s, grasped from then on and lifted by 5 mm over 0.5 s, held 0.5 s, then
    // let go (and held where it is).
    const bool grasp = i >= 500 && i < 1500;
    const double depth = 0.001 - 0.005 * std::clamp((i - 500) / 500.0, 0.0, 1.0);
    protocol::ProbePose pose = PoseAtDepth(depth);
    pose.grasp = grasp;
    client.SendPose(pose);
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
    const std::optional<ContactSample> m = client.contact_model();
    if (!m) continue;
    if (i >= 1400 && i < 1500 && (flags_of(*m) & grasping)) held = m;
    if (i >= 1500 && ticks_to_zero < 0 && m->model.force_n.z() == 0.0f) ticks_to_zero = i - 1500;
    if (i >= 1500) let_go = m;
  }
  ASSERT_TRUE(held) << "no Grasping model at the end of the lift";
  EXPECT_LT(held->model.force_n.z(), -0.1f);  // pulls the device back toward the body
  ASSERT_TRUE(let_go);
  EXPECT_EQ(flags_of(*let_go) & grasping, 0u);
  EXPECT_GE(ticks_to_zero, 0);
  EXPECT_LE(ticks_to_zero, 50 + 20);  // the ramp, and the round trip on a busy VM
  std::cout << "grasped and lifted: " << held->model.force_n.z() << " N; let go, no force "
            << ticks_to_zero << " ms later\n";
}

TEST(ClientDaemonTest, ViewerGetsTheMeshAndCompleteFrames) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  ClientSettings settings = SettingsFor(daemon, wire::Role::Viewer);
  settings.connection.fetch_mesh = true;
  settings.connection.streams = {wire::StreamRate(wire::Stream::VertexFrames, 60.0f),
                                 wire::StreamRate(wire::Stream::Stats, 5.0f)};
  Client client(settings);
  ASSERT_TRUE(client.Connect());
  const protocol::ObjectSummary object = client.status().welcome->object;
  std::optional<SurfaceMesh> mesh;
  std::vector<float> frame;
  std::optional<FrameStamp> frame_id;
  for (int i = 0; i < 300 && (!mesh || !frame_id || !client.stats()); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    mesh = client.mesh();
    frame_id = client.CopyFrame(&frame);
  }
  ASSERT_TRUE(mesh);
  EXPECT_EQ(mesh->rest_positions_m.size(), 3u * object.vertex_count);
  EXPECT_EQ(mesh->triangles.size(), 3u * object.triangle_count);
  for (uint32_t index : mesh->triangles) EXPECT_LT(index, object.vertex_count);
  ASSERT_TRUE(frame_id);
  // Each frame says the tick it shows: a later frame, a later tick.
  std::optional<FrameStamp> later;
  std::vector<float> later_frame;
  for (int i = 0; i < 100 && (!later || later->frame_id == frame_id->frame_id); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    later = client.CopyFrame(&later_frame);
  }
  ASSERT_TRUE(later && later->frame_id != frame_id->frame_id);
  EXPECT_GT(later->sim_tick, frame_id->sim_tick);
  ASSERT_EQ(frame.size(), 3u * object.vertex_count);
  // At rest (no gravity in the test scene) every vertex is where the mesh says.
  double largest_difference = 0;
  for (size_t i = 0; i < frame.size(); ++i)
    largest_difference = std::max(
        largest_difference, std::abs(static_cast<double>(frame[i] - mesh->rest_positions_m[i])));
  EXPECT_LT(largest_difference, 1e-3);
  EXPECT_TRUE(client.stats());
  EXPECT_GT(client.status().counters.frames_completed, 0u);
}

TEST(ClientDaemonTest, AViewerRebuildsTheOrgansVisualSurfaceAsItSettles) {
  DaemonProcess daemon(server::testing::OrganDaemonConfigText());
  ASSERT_TRUE(daemon.running());
  ClientSettings settings = SettingsFor(daemon, wire::Role::Viewer);
  settings.connection.fetch_mesh = true;
  settings.connection.streams = {wire::StreamRate(wire::Stream::VertexFrames, 60.0f)};
  Client client(settings);
  ASSERT_TRUE(client.Connect());
  // configs/organ/organ_visual.obj (2,562 vertices) on a 3,946-tet body: the frames carry its
  // 650 surface vertices and the interior nodes the visual surface is bound to, fewer.
  const protocol::ObjectSummary object = client.status().welcome->object;
  EXPECT_EQ(object.frame_layout, wire::FrameLayout::BoundNodes);
  EXPECT_EQ(object.visual_vertex_count, 2562u);
  EXPECT_EQ(object.visual_triangle_count, 5120u);
  EXPECT_TRUE(object.visual_tex_coords);
  EXPECT_LT(object.vertex_count, object.visual_vertex_count);
  // The daemon says what loading the scene did: the binding and its distance.
  EXPECT_NE(daemon.ReadLog().find("info scene: visual.surface "), std::string::npos)
      << daemon.ReadLog();
  std::optional<SurfaceMesh> mesh;
  for (int i = 0; i < 500 && !mesh; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    mesh = client.mesh();
  }
  ASSERT_TRUE(mesh);
  std::string error;
  std::optional<VisualSurface> visual = VisualSurface::FromMesh(*mesh, &error);
  ASSERT_TRUE(visual) << error;
  ASSERT_EQ(visual->vertex_count(), 2562u);
  const std::vector<float> rest(visual->positions_m().begin(), visual->positions_m().end());

  // Under gravity the soft body settles onto its attachment: wait 1.5 s of frames.
  std::vector<float> frame;
  std::optional<FrameStamp> stamp;
  for (int i = 0; i < 300 && (!stamp || stamp->sim_tick < 1500); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    stamp = client.CopyFrame(&frame);
  }
  ASSERT_TRUE(stamp && stamp->sim_tick >= 1500);
  ASSERT_TRUE(visual->Update(frame));
  // The visual surface moves with the FEM surface it is bound to: each visual vertex as the
  // FEM surface's vertex nearest to it at rest (a few mm away: measured 1.6 % of the largest
  // displacement on average, 25 % at worst, beside the attachment where the displacement goes
  // from zero to its full value within a tet).
  const auto at = [](std::span<const float> a, size_t v) {
    return Eigen::Vector3f(a[3 * v], a[3 * v + 1], a[3 * v + 2]);
  };
  std::vector<uint32_t> fem_vertices(mesh->triangles.begin(), mesh->triangles.end());
  std::sort(fem_vertices.begin(), fem_vertices.end());
  fem_vertices.erase(std::unique(fem_vertices.begin(), fem_vertices.end()), fem_vertices.end());
  double largest_m = 0, sum_m = 0, worst_m = 0;
  for (uint32_t f : fem_vertices)
    largest_m = std::max<double>(largest_m, (at(frame, f) - at(mesh->rest_positions_m, f)).norm());
  for (size_t v = 0; v < visual->vertex_count(); ++v) {
    uint32_t nearest = fem_vertices[0];
    for (uint32_t f : fem_vertices)
      if ((at(rest, v) - at(mesh->rest_positions_m, f)).squaredNorm() <
          (at(rest, v) - at(mesh->rest_positions_m, nearest)).squaredNorm())
        nearest = f;
    const double m = ((at(visual->positions_m(), v) - at(rest, v)) -
                      (at(frame, nearest) - at(mesh->rest_positions_m, nearest)))
                         .norm();
    sum_m += m;
    worst_m = std::max(worst_m, m);
  }
  const double mean_m = sum_m / visual->vertex_count();
  std::printf(
      "  tick %llu: largest displacement %.3f mm; visual vs nearest FEM vertex: mean %.3f, "
      "worst %.3f mm\n",
      static_cast<unsigned long long>(stamp->sim_tick), 1e3 * largest_m, 1e3 * mean_m,
      1e3 * worst_m);
  EXPECT_GT(largest_m, 1e-3);  // it sags
  EXPECT_LT(mean_m, 0.05 * largest_m);
  EXPECT_LT(worst_m, 0.40 * largest_m);
  for (size_t v = 0; v < visual->vertex_count(); ++v) {
    const Eigen::Map<const Eigen::Vector3f> n(&visual->normals()[3 * v]);
    EXPECT_NEAR(n.norm(), 1.0f, 1e-5f) << v;
  }
}

TEST(ClientDaemonTest, CommandsAreAnsweredByTheirResults) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  Client client(SettingsFor(daemon, wire::Role::Observer));
  ASSERT_TRUE(client.Connect());
  const uint32_t id = client.SendCommand(wire::CommandKind::Pause);
  ASSERT_GT(id, 0u);
  std::optional<protocol::CommandResult> result;
  for (int i = 0; i < 200 && !result; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    result = client.command_result(id);
  }
  ASSERT_TRUE(result);
  EXPECT_EQ(result->error, wire::ErrorCode::NotAllowed);  // observers may not command

  // By default a viewer may not change what a haptic user feels ([authority]); the haptic
  // session itself may.
  for (const wire::Role role : {wire::Role::Viewer, wire::Role::Haptic}) {
    Client other(SettingsFor(daemon, role));
    ASSERT_TRUE(other.Connect());
    const uint32_t pause = other.SendCommand(wire::CommandKind::Pause);
    result.reset();
    for (int i = 0; i < 200 && !result; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      result = other.command_result(pause);
    }
    ASSERT_TRUE(result);
    EXPECT_EQ(result->error,
              role == wire::Role::Haptic ? wire::ErrorCode::None : wire::ErrorCode::NotAllowed);
  }
}

TEST(ClientDaemonTest, ASilentServerMeansNoAnswerAfterTheAttempts) {
  // A socket of our own on 127.0.0.1 that takes the Hellos and never answers.
  uint16_t silent_port = 0;
  const int silent = server::testing::BindLoopbackUdp(&silent_port);
  ASSERT_GE(silent, 0);
  ClientSettings settings;
  settings.port = silent_port;
  settings.connection.hello_attempts = 3;
  settings.connection.hello_interval_ms = 20;
  Client client(settings);
  EXPECT_FALSE(client.Connect(2000));
  const ClientStatus s = client.status();
  EXPECT_EQ(s.state, ConnectionState::kClosed);
  EXPECT_EQ(s.close_reason, CloseReason::kNoAnswer);
  EXPECT_EQ(s.counters.datagrams_sent, 3u);  // the three Hellos
  close(silent);
}

TEST(ClientDaemonTest, AFullServerRejectsWithItsReason) {
  DaemonProcess daemon(DaemonConfigText("[sessions]\nmax_sessions = 1\n"));
  ASSERT_TRUE(daemon.running());
  Client first(SettingsFor(daemon, wire::Role::Viewer));
  ASSERT_TRUE(first.Connect());
  Client second(SettingsFor(daemon, wire::Role::Viewer));
  EXPECT_FALSE(second.Connect());
  const ClientStatus s = second.status();
  EXPECT_EQ(s.close_reason, CloseReason::kRejected);
  ASSERT_TRUE(s.reject);
  EXPECT_EQ(s.reject->reason, wire::RejectReason::ServerFull);
}

// With reconnecting on, a refusal that a later handshake can get past (the server is full) is
// retried every retry_ms, and the client gets in once a session is free; one it cannot get past
// (a haptic client without device limits: a bad request) is not retried.
TEST(ClientDaemonTest, AReconnectingClientRetriesAFullServerAndGetsInButNotABadRequest) {
  DaemonProcess daemon(DaemonConfigText("[sessions]\nmax_sessions = 1\n"));
  ASSERT_TRUE(daemon.running());
  auto first = std::make_unique<Client>(SettingsFor(daemon, wire::Role::Viewer));
  ASSERT_TRUE(first->Connect());
  ClientSettings settings = SettingsFor(daemon, wire::Role::Viewer);
  settings.reconnect.enabled = true;
  settings.reconnect.retry_ms = 50;
  Client second(settings);
  EXPECT_FALSE(second.Connect());  // the first refusal
  ASSERT_TRUE(second.status().reject);
  EXPECT_EQ(second.status().reject->reason, wire::RejectReason::ServerFull);
  for (int i = 0; i < 200 && second.status().reconnects < 3; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_GE(second.status().reconnects, 3u);
  EXPECT_NE(second.status().state, ConnectionState::kConnected);

  first->Close();
  first.reset();
  for (int i = 0; i < 300 && second.status().state != ConnectionState::kConnected; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(second.status().state, ConnectionState::kConnected);
  second.Close();

  ClientSettings bad = SettingsFor(daemon, wire::Role::Haptic);
  bad.connection.device_limits = wire::DeviceLimits(0.0f, 0.0f, 0.0f);
  bad.reconnect = settings.reconnect;
  Client refused(bad);
  EXPECT_FALSE(refused.Connect());
  ASSERT_TRUE(refused.status().reject);
  EXPECT_EQ(refused.status().reject->reason, wire::RejectReason::BadRequest);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // four retry intervals
  EXPECT_EQ(refused.status().reconnects, 0u);
  EXPECT_EQ(refused.status().state, ConnectionState::kClosed);
}

}  // namespace
}  // namespace hapfem::client

namespace hapfem::client {
namespace {

// The distance from a sphere's centre to the surface of a frame, less the radius (negative:
// inside): the nearest point of any of its triangles.
double GapToFrame(const SurfaceMesh& mesh, const std::vector<float>& frame,
                  const Eigen::Vector3d& centre, double radius_m) {
  const auto vertex = [&](uint32_t i) {
    return Eigen::Vector3d(frame[3 * i], frame[3 * i + 1], frame[3 * i + 2]);
  };
  double nearest = std::numeric_limits<double>::infinity();
  for (size_t t = 0; t + 2 < mesh.triangles.size(); t += 3) {
    double w[3];
    const Eigen::Vector3d p =
        ClosestPointOnTriangle(centre, vertex(mesh.triangles[t]), vertex(mesh.triangles[t + 1]),
                               vertex(mesh.triangles[t + 2]), w);
    nearest = std::min(nearest, (p - centre).norm());
  }
  return nearest - radius_m;
}

// Issue 18's new user: the default scene's 2 cm sphere lowered at 1 cm/s onto the sagged beam
// at x = 0.2 m. The force begins when the sphere touches the surface of the frame of the same
// tick, within 0.1 mm (a tick's travel is 10 um). The frames come every tick here
// (frames.max_rate_hz = 1000); a client comparing a contact model with an older frame of a
// beam still settling (alpha = 2/s) sees it begin up to millimetres off. The sphere is lowered
// once the beam has settled, and every model up to the onset is held against its tick's frame.
TEST(ClientDaemonTest, TheForceBeginsWhereTheSameTicksFrameShowsTheSurface) {
  // The default config, with a free metrics port and a frame every tick.
  std::ifstream in(HAPFEM_DEFAULT_CONFIG);
  std::string config;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("http_port =", 0) == 0) line = "http_port = 0";
    if (line.rfind("max_rate_hz =", 0) == 0) line = "max_rate_hz = 1000.0";
    config += line + "\n";
  }
  DaemonProcess daemon(config);
  ASSERT_TRUE(daemon.running());
  constexpr double kRadius = 0.02, kX = 0.2, kSpeed = 0.01;  // the default [probe], m, m/s

  std::mutex mutex;
  std::map<uint64_t, std::vector<float>> frames;  // by tick, the newest 500
  ClientSettings vs = SettingsFor(daemon, wire::Role::Viewer);
  vs.connection.fetch_mesh = true;
  vs.connection.streams = {wire::StreamRate(wire::Stream::VertexFrames, 1000.0f)};
  vs.events.on_frame = [&](uint32_t, uint64_t tick, std::span<const float> p) {
    std::lock_guard lock(mutex);
    frames[tick].assign(p.begin(), p.end());
    if (frames.size() > 500) frames.erase(frames.begin());
  };
  struct Model {
    uint64_t tick;
    Eigen::Vector3d position_m;
    double force_n;
    uint32_t flags;
  };
  std::vector<Model> models;
  ClientSettings hs = SettingsFor(daemon, wire::Role::Haptic);
  hs.events.on_contact_model = [&](const ContactSample& m) {
    const wire::Vec3& p = m.model.pose.position_m();
    const wire::Vec3& f = m.model.force_n;
    std::lock_guard lock(mutex);
    models.push_back({m.model.sim_tick, Eigen::Vector3d(p.x(), p.y(), p.z()),
                      std::hypot(f.x(), f.y(), f.z()), m.model.flags});
  };
  Client viewer(vs), haptic(hs);
  ASSERT_TRUE(viewer.Connect());
  ASSERT_TRUE(haptic.Connect());
  std::optional<SurfaceMesh> mesh;
  std::vector<float> frame;
  for (int i = 0; i < 300 && !(mesh && viewer.CopyFrame(&frame)); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    mesh = viewer.mesh();
  }
  ASSERT_TRUE(mesh && !frame.empty());
  // One pose per millisecond, as a device sends them: first held 6 cm above the beam (the session
  // stays alive and the guard arms), then lowered.
  auto next = std::chrono::steady_clock::now();
  const auto send_pose_and_wait = [&](double z_m, double vz_m_per_s) {
    protocol::ProbePose pose;
    pose.pose = wire::Pose(wire::Vec3(static_cast<float>(kX), 0.0f, static_cast<float>(z_m)),
                           wire::Quat(1, 0, 0, 0));
    pose.linear_velocity_m_per_s = wire::Vec3(0, 0, static_cast<float>(vz_m_per_s));
    haptic.SendPose(pose);
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  };
  // The top of the beam under the sphere, as the newest frame shows it, every 50 ms, until the
  // sag's swings (from 13 mm, period 0.4 s) are below 0.2 mm over half a second: a beam still
  // swinging by millimetres rises into the sphere faster than it is lowered, deeper than the
  // guard arms at. About 5 s; longer on a loaded machine, whose loop runs behind the clock.
  const auto top_of_beam_m = [&] {
    viewer.CopyFrame(&frame);
    return 0.1 - kRadius - GapToFrame(*mesh, frame, Eigen::Vector3d(kX, 0, 0.1), kRadius);
  };
  std::deque<double> tops;
  const auto settle_by = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  for (;;) {
    for (int ms = 0; ms < 50; ++ms) send_pose_and_wait(0.1, 0.0);
    tops.push_back(top_of_beam_m());
    if (tops.size() > 10) tops.pop_front();
    const auto [low, high] = std::minmax_element(tops.begin(), tops.end());
    if (tops.size() == 10 && *high - *low < 2e-4) break;
    ASSERT_LT(std::chrono::steady_clock::now(), settle_by)
        << "the beam still swings by " << (*high - *low) * 1e3 << " mm";
  }
  // Lowered at 1 cm/s from 5 mm above the highest of them.
  const double start_z = *std::max_element(tops.begin(), tops.end()) + kRadius + 0.005;
  {
    std::lock_guard lock(mutex);
    models.clear();
  }
  std::optional<size_t> onset;  // index of the first model with a force
  size_t looked_at = 0;         // models already looked at: each is looked at once
  for (int i = 0; i < 3000 && !onset; ++i) {
    send_pose_and_wait(start_z - kSpeed * 1e-3 * i, -kSpeed);
    std::lock_guard lock(mutex);
    for (; looked_at < models.size() && !onset; ++looked_at)
      if (models[looked_at].force_n > 0) onset = looked_at;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the onset tick's frame
  std::lock_guard lock(mutex);
  if (!onset) {
    std::string flags;  // how many models said each flag
    for (const wire::ContactFlags f : wire::EnumValuesContactFlags()) {
      const auto said = std::count_if(models.begin(), models.end(), [&](const Model& m) {
        return (m.flags & static_cast<uint32_t>(f)) != 0;
      });
      flags += std::string(" ") + wire::EnumNameContactFlags(f) + " " + std::to_string(said);
    }
    FAIL() << "no force in 3 s of lowering: " << models.size() << " models, the last at "
           << (models.empty() ? 0.0 : models.back().position_m.z()) << " m, from " << start_z
           << " m; flags:" << flags;
  }
  // Each model against the same tick's frame (a frame may be lost on the way: then the nearest
  // within 2 ticks, the beam and the sphere moving by micrometres in between). No model before
  // the onset is more than 0.1 mm inside its surface, and the onset is not more than 0.1 mm
  // outside it. A loaded machine may deliver a burst of poses at once, so the server's pose can
  // jump by more than a tick's 10 um; the two bounds hold whatever the jump.
  const auto gap_at = [&](const Model& m) -> std::optional<double> {
    auto at = frames.find(m.tick);
    for (uint64_t off = 1; off <= 2 && at == frames.end(); ++off) {
      at = frames.find(m.tick - off);
      if (at == frames.end()) at = frames.find(m.tick + off);
    }
    if (at == frames.end()) return std::nullopt;
    return GapToFrame(*mesh, at->second, m.position_m, kRadius);
  };
  const Model& first = models[*onset];
  const std::optional<double> onset_gap = gap_at(first);
  ASSERT_TRUE(onset_gap) << "no frame within 2 ticks of tick " << first.tick;
  std::optional<double> last_free_gap;  // of the force-free model just before the onset
  for (size_t m = 0; m < *onset; ++m) {
    const std::optional<double> gap = gap_at(models[m]);
    if (!gap) continue;  // older than the frames kept
    EXPECT_GT(*gap, -1e-4) << "no force at tick " << models[m].tick << ", " << *gap * 1e3
                           << " mm into its surface";
    last_free_gap = gap;
  }
  std::cout << "force " << first.force_n << " N begins at tick " << first.tick << ", the sphere "
            << *onset_gap * 1e3 << " mm from its surface; the model before it "
            << (last_free_gap ? *last_free_gap * 1e3 : std::nan("")) << " mm\n";
  EXPECT_LT(*onset_gap, 1e-4);
  EXPECT_TRUE(last_free_gap) << "no force-free model with its frame before the onset";
}

}  // namespace
}  // namespace hapfem::client
