// Integration tests: the real hapfemd, over UDP on 127.0.0.1 only. Loops are bounded in count
// and time; nothing asserts wall-clock speed.
#include <signal.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "clients/server_metrics.h"
#include "daemon_process.h"
#include "protocol/chunking.h"
#include "udp_test_client.h"

namespace hapfem::server::testing {
namespace {

using protocol::Datagram;

// The small beam's top face is at z = 0.05 m; its free end at x = 0.4 m. The probe (2 cm
// sphere) touches the top face above x = 0.35 m when its centre is at z = 0.07 m.
protocol::ProbePose PoseAtDepth(double depth_m) {
  protocol::ProbePose p;
  p.pose = wire::Pose(wire::Vec3(0.35f, 0.0f, static_cast<float>(0.07 - depth_m)),
                      wire::Quat(1, 0, 0, 0));
  return p;
}

using client::MetricValue;

TEST(DaemonTest, HandshakeGivesAWelcomeWithTheObject) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  UdpTestClient client(daemon.udp_port());
  const protocol::Hello hello =
      client.MakeHello(wire::Role::Viewer, {wire::StreamRate(wire::Stream::VertexFrames, 60)});
  const std::optional<Received> welcome = client.Handshake(hello);
  ASSERT_TRUE(welcome && Is<protocol::Welcome>(*welcome));
  const protocol::Welcome& w = As<protocol::Welcome>(*welcome);
  EXPECT_NE(w.session_id, 0u);
  EXPECT_EQ(w.tick_rate_hz, 1000.0f);
  EXPECT_EQ(w.object.tet_count, 8u * 2 * 2 * 5);
  EXPECT_GT(w.object.vertex_count, 0u);
  ASSERT_EQ(w.granted.size(), 1u);
  EXPECT_EQ(w.granted[0].stream(), wire::Stream::VertexFrames);
  EXPECT_EQ(w.granted[0].rate_hz(), 60.0f);
  EXPECT_EQ(w.ping_interval_ms, 1000u);
  EXPECT_EQ(w.server_name.view(), "hapfemd");
}

TEST(DaemonTest, HapticSessionGetsAForceEveryTickThatGrowsAsTheProbePushesIn) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  UdpTestClient client(daemon.udp_port());
  const std::optional<Received> welcome =
      client.Handshake(client.MakeHello(wire::Role::Haptic, {}));
  ASSERT_TRUE(welcome && Is<protocol::Welcome>(*welcome));

  // Push in slowly (quasi-static): from 2 mm above the surface to 8 mm into it over 1.6 s, one
  // pose per millisecond. Forces are binned by the depth of the pose they answer, to 1 mm.
  constexpr int kPoses = 1600;
  constexpr double kStartDepthM = -0.002, kEndDepthM = 0.008;
  std::vector<double> force_at_depth_mm(11, 0.0);  // -2 .. 8 mm
  std::vector<int> samples_at_depth_mm(11, 0);
  int64_t models = 0, previous_tick = -1, ticks_not_increasing = 0;
  bool clamped = false;
  uint32_t newest_sent = 0;
  double depth_m = 0;
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < kPoses; ++i) {
    depth_m = kStartDepthM + (kEndDepthM - kStartDepthM) * i / (kPoses - 1);
    client.Send(wire::Channel::Probe, PoseAtDepth(depth_m));
    newest_sent = static_cast<uint32_t>(i + 1);
    next += std::chrono::milliseconds(1);
    // Take every contact model that arrived until the next pose is due.
    while (std::optional<Received> r = client.Receive(0)) {
      if (!Is<protocol::ContactModel>(*r)) continue;
      const protocol::ContactModel& m = As<protocol::ContactModel>(*r);
      ++models;
      ticks_not_increasing += static_cast<int64_t>(m.sim_tick) <= previous_tick;
      previous_tick = static_cast<int64_t>(m.sim_tick);
      EXPECT_LE(m.pose_sequence, newest_sent);
      const double magnitude = std::hypot(m.force_n.x(), m.force_n.y(), m.force_n.z());
      EXPECT_LE(magnitude, 3.3 + 1e-6);  // the device's limit from its Hello
      clamped |= (m.flags & static_cast<uint32_t>(wire::ContactFlags::Clamped)) != 0;
      const long bin = std::lround(1000 * (0.07 - m.pose.position_m().z())) + 2;
      if (bin >= 0 && bin <= 10) {
        force_at_depth_mm[bin] += m.force_n.z();
        ++samples_at_depth_mm[bin];
      }
    }
    std::this_thread::sleep_until(next);
  }
  EXPECT_EQ(ticks_not_increasing, 0);
  // One model per tick once poses flow: at least half the poses' worth even on a busy machine
  // (the daemon runs at its own rate; this checks the stream, not the speed).
  EXPECT_GT(models, kPoses / 2);
  for (int bin = 0; bin <= 10; ++bin) {
    ASSERT_GT(samples_at_depth_mm[bin], 0) << bin - 2 << " mm";
    force_at_depth_mm[bin] /= samples_at_depth_mm[bin];
  }
  // No force above the surface (-2 mm: the surface is 2 mm away); then it grows with the
  // depth and pushes the probe out (+z).
  EXPECT_EQ(force_at_depth_mm[0], 0.0);
  EXPECT_GT(force_at_depth_mm[2 + 2], 0.0);
  EXPECT_GT(force_at_depth_mm[2 + 5], force_at_depth_mm[2 + 2]);
  EXPECT_GT(force_at_depth_mm[2 + 8], force_at_depth_mm[2 + 5]);
  std::printf("force at depth (mm: N): 2: %.3f  5: %.3f  8: %.3f; clamped: %d\n",
              force_at_depth_mm[4], force_at_depth_mm[7], force_at_depth_mm[10], clamped);
}

TEST(DaemonTest, ViewerReceivesTheMeshAndFramesThatChangeWhenTheProbeMoves) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  UdpTestClient viewer(daemon.udp_port());
  const std::optional<Received> welcome = viewer.Handshake(
      viewer.MakeHello(wire::Role::Viewer, {wire::StreamRate(wire::Stream::VertexFrames, 60)}));
  ASSERT_TRUE(welcome && Is<protocol::Welcome>(*welcome));
  const protocol::ObjectSummary object = As<protocol::Welcome>(*welcome).object;

  // The mesh: both parts, asking for missing chunks until complete (bounded rounds).
  protocol::MeshPartAssembler rest(object.vertex_count), triangles(object.triangle_count);
  for (wire::MeshPart part : {wire::MeshPart::RestPositions, wire::MeshPart::Triangles}) {
    protocol::MeshRequest request;
    request.object_id = object.object_id;
    request.part = part;
    viewer.Send(wire::Channel::Control, request);
  }
  protocol::VertexFrameAssembler frames(object.vertex_count);
  // The first time, every other chunk is "lost"; MissingChunks asks for what is missing when no
  // mesh chunk came for 50 ms (frames keep arriving meanwhile). Bounded: 10 s.
  int mesh_chunks = 0;
  int64_t last_chunk_ns = SteadyNowNs();
  const int64_t deadline_ns = SteadyNowNs() + 10'000'000'000;
  while (!(rest.complete() && triangles.complete()) && SteadyNowNs() < deadline_ns) {
    if (SteadyNowNs() - last_chunk_ns > 50'000'000) {
      for (auto [part, assembler] : {std::pair{wire::MeshPart::RestPositions, &rest},
                                     {wire::MeshPart::Triangles, &triangles}}) {
        if (assembler->complete()) continue;
        protocol::MissingChunks missing;
        missing.object_id = object.object_id;
        missing.mesh_version = object.mesh_version;
        missing.part = part;
        assembler->Missing(&missing.chunk_indices);
        viewer.Send(wire::Channel::Control, missing);
      }
      last_chunk_ns = SteadyNowNs();
    }
    std::optional<Received> r = viewer.Receive(10);
    if (!r) continue;
    if (const auto* chunk = std::get_if<protocol::MeshChunk>(&r->datagram.message)) {
      last_chunk_ns = SteadyNowNs();
      if (++mesh_chunks % 2 == 0 && mesh_chunks < 20) continue;  // lost
      (chunk->part == wire::MeshPart::RestPositions ? rest : triangles).Apply(*chunk);
    }
    if (const auto* f = std::get_if<protocol::VertexFrameChunk>(&r->datagram.message))
      frames.Apply(*f);
  }
  EXPECT_GT(mesh_chunks, 3);  // some came twice: the re-request worked
  ASSERT_TRUE(rest.complete());
  ASSERT_TRUE(triangles.complete());
  EXPECT_EQ(rest.mesh_version(), object.mesh_version);
  for (uint32_t index : triangles.indices()) EXPECT_LT(index, object.vertex_count);

  // A frame at rest (no gravity in the test scene: the surface is the rest shape).
  for (int i = 0; i < 300 && !frames.newest_complete(); ++i)
    if (std::optional<Received> r = viewer.Receive(20))
      if (const auto* f = std::get_if<protocol::VertexFrameChunk>(&r->datagram.message))
        frames.Apply(*f);
  ASSERT_TRUE(frames.newest_complete());
  const std::vector<float> at_rest(frames.positions().begin(), frames.positions().end());
  float rest_error = 0;
  for (size_t k = 0; k < at_rest.size(); ++k)
    rest_error = std::max(rest_error, std::abs(at_rest[k] - rest.positions()[k]));
  EXPECT_LT(rest_error, 1e-5f);  // within the 16-bit quantization of a 0.4 m box (6 um)

  // A haptic client presses 8 mm into the top face; the viewer's surface follows.
  UdpTestClient haptic(daemon.udp_port());
  ASSERT_TRUE(haptic.Handshake(haptic.MakeHello(wire::Role::Haptic, {})));
  float moved = 0;
  for (int i = 0; i < 600 && moved < 1e-3f; ++i) {
    haptic.Send(wire::Channel::Probe, PoseAtDepth(0.008));
    while (haptic.Receive(0)) {
    }
    while (std::optional<Received> r = viewer.Receive(0)) {
      if (const auto* f = std::get_if<protocol::VertexFrameChunk>(&r->datagram.message))
        frames.Apply(*f);
    }
    moved = 0;
    for (size_t k = 0; k < at_rest.size(); ++k)
      moved = std::max(moved, std::abs(frames.positions()[k] - at_rest[k]));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_GE(moved, 1e-3f);  // the pressed region moved by a millimetre or more
}

TEST(DaemonTest, TwoHapticClientsProbeTheBodyAtOnce) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  UdpTestClient a(daemon.udp_port()), b(daemon.udp_port());
  ASSERT_TRUE(a.Handshake(a.MakeHello(wire::Role::Haptic, {})));
  ASSERT_TRUE(b.Handshake(b.MakeHello(wire::Role::Haptic, {})));
  double force_a = 0, force_b = 0;
  std::set<int> probes;
  for (int i = 0; i < 500; ++i) {
    // From 2 mm above to 6 mm in (a probe that starts inside is not armed).
    const double depth = -0.002 + 0.008 * std::min(i, 200) / 200.0;
    protocol::ProbePose pa = PoseAtDepth(depth), pb = PoseAtDepth(depth);
    pb.pose = wire::Pose(wire::Vec3(0.2f, 0.0f, pa.pose.position_m().z()), wire::Quat(1, 0, 0, 0));
    a.Send(wire::Channel::Probe, pa);
    b.Send(wire::Channel::Probe, pb);
    for (auto [client, force] : {std::pair{&a, &force_a}, {&b, &force_b}}) {
      while (std::optional<Received> r = client->Receive(0)) {
        if (const auto* m = std::get_if<protocol::ContactModel>(&r->datagram.message)) {
          *force = std::max(*force, static_cast<double>(m->force_n.z()));
          probes.insert(m->probe_id);
        }
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(probes.size(), 2u);  // each has its own probe
  // (Each push bends the beam away from the other probe: the peak force of each is compared.)
  EXPECT_GT(force_a, 0.1);
  EXPECT_GT(force_b, 0.1);
}

TEST(DaemonTest, ObserverGetsStats) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  UdpTestClient observer(daemon.udp_port());
  ASSERT_TRUE(observer.Handshake(
      observer.MakeHello(wire::Role::Observer, {wire::StreamRate(wire::Stream::Stats, 10)})));
  std::vector<protocol::Stats> stats;
  for (int i = 0; i < 100 && stats.size() < 3; ++i) {
    if (std::optional<Received> r = observer.Receive(50))
      if (const auto* s = std::get_if<protocol::Stats>(&r->datagram.message)) stats.push_back(*s);
  }
  ASSERT_EQ(stats.size(), 3u);
  EXPECT_GT(stats[2].sim_tick, stats[0].sim_tick);
  EXPECT_EQ(stats[2].sessions, 1);
  EXPECT_GT(stats[2].step_ms_median, 0.0f);
  EXPECT_GE(stats[2].step_ms_p99, stats[2].step_ms_median);
  EXPECT_GE(stats[2].datagrams_received, 2u);  // its Hello and Connect
}

TEST(DaemonTest, SighupReopensTheLogFile) {
  DaemonProcess daemon(DaemonConfigText("[logging]\nfile = \"hapfemd.log\"\n"));
  ASSERT_TRUE(daemon.running());
  const std::filesystem::path log = daemon.directory() / "hapfemd.log";
  ASSERT_TRUE(std::filesystem::exists(log));
  std::filesystem::rename(log, daemon.directory() / "hapfemd.log.1");  // as logrotate does
  daemon.Signal(SIGHUP);
  for (int i = 0; i < 100 && !std::filesystem::exists(log); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(std::filesystem::exists(log));
  for (int i = 0; i < 100 && std::filesystem::file_size(log) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::ifstream in(log);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("log file reopened"), std::string::npos) << text;
}

TEST(DaemonTest, PortInUseIsAClearErrorAndExitCode2) {
  DaemonProcess first(DaemonConfigText(""));
  ASSERT_TRUE(first.running());
  std::ofstream(first.directory() / "second.toml") << DaemonConfigText("");
  std::string output;
  EXPECT_EQ(RunHapfemd({"--config", (first.directory() / "second.toml").string(), "--port",
                        std::to_string(first.udp_port())},
                       30000, &output),
            2);
  EXPECT_NE(output.find("cannot bind UDP 127.0.0.1:" + std::to_string(first.udp_port())),
            std::string::npos)
      << output;
}

TEST(DaemonTest, CheckConfigPassesBesideTheDaemonThatHoldsItsPorts) {
  DaemonProcess running(DaemonConfigText(""));
  ASSERT_TRUE(running.running());
  std::ofstream(running.directory() / "edited.toml") << DaemonConfigText("");
  const std::string port = std::to_string(running.udp_port());
  std::string output;
  EXPECT_EQ(RunHapfemd({"--config", (running.directory() / "edited.toml").string(), "--port", port,
                        "--check-config"},
                       30000, &output),
            0)
      << output;
  EXPECT_NE(output.find(": ok; "), std::string::npos) << output;
  EXPECT_NE(output.find("ports not bound (udp 127.0.0.1:" + port), std::string::npos) << output;
  EXPECT_TRUE(running.running());
}

TEST(DaemonTest, SilentSessionTimesOutAndFreesItsProbe) {
  DaemonProcess daemon(DaemonConfigText(
      "[sessions]\nmax_haptic_sessions = 1\nwarn_after_ms = 100\ndrop_after_ms = 300\n"));
  ASSERT_TRUE(daemon.running());
  UdpTestClient first(daemon.udp_port());
  ASSERT_TRUE(first.Handshake(first.MakeHello(wire::Role::Haptic, {})));
  UdpTestClient second(daemon.udp_port());
  std::optional<Received> refused = second.Handshake(second.MakeHello(wire::Role::Haptic, {}));
  ASSERT_TRUE(refused && Is<protocol::Reject>(*refused));
  EXPECT_EQ(As<protocol::Reject>(*refused).reason, wire::RejectReason::RoleUnavailable);

  // The first client goes silent: within a few seconds it gets Goodbye(Timeout).
  const std::optional<Received> bye =
      first.ReceiveUntil([](const Received& r) { return Is<protocol::Goodbye>(r); }, 5000);
  ASSERT_TRUE(bye);
  EXPECT_EQ(As<protocol::Goodbye>(*bye).reason, wire::GoodbyeReason::Timeout);
  // Its probe is free again.
  UdpTestClient third(daemon.udp_port());
  std::optional<Received> welcome;
  for (int attempt = 0; attempt < 20; ++attempt) {
    welcome = third.Handshake(third.MakeHello(wire::Role::Haptic, {}));
    if (welcome && Is<protocol::Welcome>(*welcome)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(welcome && Is<protocol::Welcome>(*welcome));
  const std::string metrics = HttpGet(daemon.http_port(), "/metrics");
  EXPECT_GE(MetricValue(metrics, "hapfem_sessions_timed_out_total"), 1.0);
}

TEST(DaemonTest, FullServerRejectsWithASmallReject) {
  DaemonProcess daemon(DaemonConfigText("[sessions]\nmax_sessions = 1\n"));
  ASSERT_TRUE(daemon.running());
  UdpTestClient first(daemon.udp_port());
  ASSERT_TRUE(first.Handshake(first.MakeHello(wire::Role::Observer, {})));
  UdpTestClient second(daemon.udp_port());
  const std::optional<Received> reject =
      second.Handshake(second.MakeHello(wire::Role::Observer, {}));
  ASSERT_TRUE(reject && Is<protocol::Reject>(*reject));
  EXPECT_EQ(As<protocol::Reject>(*reject).reason, wire::RejectReason::ServerFull);
  EXPECT_LE(reject->size, 208u);  // no larger than the Connect it answers
}

TEST(DaemonTest, UnvalidatedAddressesNeverGetMoreBytesThanTheySent) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  UdpTestClient stranger(daemon.udp_port());
  protocol::Encoder encoder;
  // Hellos of every size from far too small to padded, Connects with forged cookies, noise.
  for (int padding = 0; padding <= 200; padding += 20) {
    protocol::Hello hello = stranger.MakeHello(wire::Role::Haptic, {});
    hello.padding_bytes = static_cast<size_t>(padding);
    stranger.Send(wire::Channel::Control, hello);
  }
  protocol::Connect forged;
  forged.cookie.Assign(std::vector<uint8_t>(32, 0xAB));
  forged.hello = stranger.MakeHello(wire::Role::Haptic, {});
  forged.hello.padding_bytes = 0;
  for (int i = 0; i < 10; ++i) stranger.Send(wire::Channel::Control, forged);
  std::vector<uint8_t> noise(300);
  for (int i = 0; i < 10; ++i) {
    for (size_t k = 0; k < noise.size(); ++k) noise[k] = static_cast<uint8_t>(k * 31 + i);
    stranger.SendRaw({noise.data(), static_cast<size_t>(20 + 28 * i)});
  }
  while (stranger.Receive(300)) {
  }
  EXPECT_GT(stranger.bytes_received(), 0u);  // the padded Hellos got challenges
  EXPECT_LE(stranger.bytes_received(), stranger.bytes_sent());

  // The daemon's own ledger: every datagram applied or dropped for one reason.
  const std::string metrics = HttpGet(daemon.http_port(), "/metrics");
  const double received = MetricValue(metrics, "hapfem_datagrams_received_total");
  double dropped = 0;
  const std::string drop = "\nhapfem_datagrams_dropped_total{reason=\"";
  for (size_t at = metrics.find(drop); at != std::string::npos; at = metrics.find(drop, at + 1))
    dropped += std::stod(metrics.substr(metrics.find("} ", at) + 2));
  EXPECT_EQ(received, 31.0);
  EXPECT_EQ(MetricValue(metrics, "hapfem_datagrams_applied_total") + dropped, received);
  EXPECT_LE(MetricValue(metrics, "hapfem_unvalidated_bytes_sent_total"),
            MetricValue(metrics, "hapfem_unvalidated_bytes_received_total"));
}

TEST(DaemonTest, SigtermRampsDownAndSaysGoodbyeToEveryClient) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  UdpTestClient haptic(daemon.udp_port()), viewer(daemon.udp_port());
  ASSERT_TRUE(haptic.Handshake(haptic.MakeHello(wire::Role::Haptic, {})));
  ASSERT_TRUE(viewer.Handshake(viewer.MakeHello(wire::Role::Viewer, {})));
  for (int i = 0; i < 100; ++i) {
    haptic.Send(wire::Channel::Probe, PoseAtDepth(0.005));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  daemon.Signal(SIGTERM);
  bool ramping_seen = false;
  const std::optional<Received> bye_haptic = haptic.ReceiveUntil(
      [&](const Received& r) {
        if (const auto* m = std::get_if<protocol::ContactModel>(&r.datagram.message))
          ramping_seen |= (m->flags & static_cast<uint32_t>(wire::ContactFlags::RampingDown)) != 0;
        return Is<protocol::Goodbye>(r);
      },
      3000);
  const std::optional<Received> bye_viewer =
      viewer.ReceiveUntil([](const Received& r) { return Is<protocol::Goodbye>(r); }, 3000);
  ASSERT_TRUE(bye_haptic);
  ASSERT_TRUE(bye_viewer);
  EXPECT_EQ(As<protocol::Goodbye>(*bye_haptic).reason, wire::GoodbyeReason::ServerShutdown);
  EXPECT_EQ(As<protocol::Goodbye>(*bye_viewer).reason, wire::GoodbyeReason::ServerShutdown);
  EXPECT_TRUE(ramping_seen);
  EXPECT_EQ(daemon.WaitForExit(5000), 0) << daemon.ReadLog();
}

TEST(DaemonTest, MetricsAndHealthAnswerOverHttp) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  ASSERT_NE(daemon.http_port(), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const std::string metrics = HttpGet(daemon.http_port(), "/metrics");
  EXPECT_EQ(metrics.rfind("HTTP/1.0 200 OK", 0), 0u) << metrics;
  EXPECT_GT(MetricValue(metrics, "hapfem_ticks_run_total"), 0.0);
  EXPECT_FALSE(
      std::isnan(MetricValue(metrics, "hapfem_tick_step_quantile_seconds{quantile=\"0.99\"}")));
  const std::string health = HttpGet(daemon.http_port(), "/healthz");
  EXPECT_EQ(health.rfind("HTTP/1.0 200 OK", 0), 0u) << health;
  EXPECT_EQ(HttpGet(daemon.http_port(), "/nope").rfind("HTTP/1.0 404", 0), 0u);
}

TEST(DaemonTest, ExportsTheRotationSpreadAndSaysWhenItPassesTheTolerance) {
  // The test scene's [groups] section is last: a tolerance so small that an 8 mm press passes it.
  DaemonProcess daemon(DaemonConfigText("") + "rotation_tolerance_rad = 0.001\n");
  ASSERT_TRUE(daemon.running());
  UdpTestClient haptic(daemon.udp_port());
  ASSERT_TRUE(haptic.Handshake(
      haptic.MakeHello(wire::Role::Haptic, {wire::StreamRate(wire::Stream::Stats, 10.0f)})));
  float stats_spread_rad = 0;
  for (int i = 0; i < 300; ++i) {
    haptic.Send(wire::Channel::Probe, PoseAtDepth(0.008 * std::min(1.0, i / 200.0)));
    while (std::optional<Received> r = haptic.Receive(0)) {
      if (Is<protocol::Stats>(*r)) stats_spread_rad = As<protocol::Stats>(*r).rotation_spread_rad;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const std::string metrics = HttpGet(daemon.http_port(), "/metrics");
  EXPECT_EQ(MetricValue(metrics, "hapfem_group_rotation_tolerance_radians"), 0.001);
  const double spread_rad = MetricValue(metrics, "hapfem_group_rotation_spread_radians");
  EXPECT_GT(spread_rad, 0.001);
  EXPECT_LT(spread_rad, 0.1);  // an 8 mm press on a 0.4 m beam turns little
  EXPECT_GT(stats_spread_rad, 0.001f);
  // The warning reaches the log (its thread writes it within a moment).
  bool logged = false;
  for (int i = 0; i < 100 && !logged; ++i) {
    logged = daemon.ReadLog().find(
                 "exceeds groups.rotation_tolerance_rad = 0.001: the body "
                 "deforms beyond what its 2 groups represent") != std::string::npos;
    if (!logged) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(logged) << daemon.ReadLog();
}

// Another scene for the scene folder (the config's): a shorter beam, as short.toml.
void WriteShortBeamScene(const std::filesystem::path& directory) {
  std::ofstream(directory / "short.toml")
      << "[mesh.box]\ncells = [4, 2, 2]\nsize_m = [0.2, 0.1, 0.1]\norigin_m = [0.0, -0.05, -0.05]\n"
         "[material]\nyoungs_modulus_pa = 5.0e5\npoisson_ratio = 0.3\ndensity_kg_per_m3 = 1000.0\n"
         "[[boundary.fixed_box]]\nmin_m = [-0.001, -1.0, -1.0]\nmax_m = [0.001, 1.0, 1.0]\n"
         "[groups]\ncount = 2\n";
}

// A haptic client presses the probe in over `ticks` milliseconds, taking what comes back.
void Press(UdpTestClient* haptic, int ticks) {
  for (int i = 0; i < ticks; ++i) {
    haptic->Send(wire::Channel::Probe, PoseAtDepth(0.008 * std::min(1.0, i / 200.0)));
    while (haptic->Receive(0)) {
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

// The values of a histogram's buckets in the order /metrics lists them (le ascending, +Inf last).
std::vector<double> BucketCounts(const std::string& metrics, const std::string& histogram) {
  std::vector<double> counts;
  const std::string prefix = "\n" + histogram + "_bucket{le=\"";
  for (size_t at = metrics.find(prefix); at != std::string::npos;
       at = metrics.find(prefix, at + 1)) {
    const size_t value = metrics.find("} ", at);
    counts.push_back(std::strtod(metrics.c_str() + value + 2, nullptr));
  }
  return counts;
}

TEST(DaemonTest, MetricsPassPromtoolWithHistogramsBuildInfoAndPerProbeSeries) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  UdpTestClient haptic(daemon.udp_port());
  ASSERT_TRUE(haptic.Handshake(haptic.MakeHello(wire::Role::Haptic, {})));
  UdpTestClient viewer(daemon.udp_port(), 2);
  ASSERT_TRUE(viewer.Handshake(viewer.MakeHello(wire::Role::Viewer, {})));
  Press(&haptic, 300);
  const std::string page = HttpGet(daemon.http_port(), "/metrics");
  const std::string metrics = page.substr(page.find("\r\n\r\n") + 4);

  // The exposition format and its conventions, by Prometheus' own checker.
  const std::filesystem::path file = daemon.directory() / "metrics.txt";
  std::ofstream(file) << metrics;
  std::string output;
  EXPECT_EQ(
      RunProgram("/bin/sh", {"-c", "promtool check metrics < " + file.string()}, 30000, &output), 0)
      << output;

  for (const char* histogram : {"hapfem_tick_step_seconds", "hapfem_tick_period_error_seconds",
                                "hapfem_pose_to_force_seconds"}) {
    const std::vector<double> buckets = BucketCounts(metrics, histogram);
    ASSERT_GE(buckets.size(), 2u) << histogram;
    EXPECT_TRUE(std::is_sorted(buckets.begin(), buckets.end())) << histogram;  // cumulative
    EXPECT_EQ(buckets.back(), MetricValue(metrics, std::string(histogram) + "_count"));
    EXPECT_GT(buckets.back(), 0.0) << histogram;  // every tick, and every pose answered
  }
  // Poses are answered within a few ticks on an idle machine; this bounds only a broken clock.
  EXPECT_LE(MetricValue(metrics, "hapfem_pose_to_force_max_seconds"), 10.0);
  EXPECT_NE(metrics.find("hapfem_build_info{version=\"" HAPFEM_VERSION "\",protocol=\"1\""),
            std::string::npos);
  EXPECT_GT(MetricValue(metrics, "process_resident_memory_bytes"), 1e6);
  EXPECT_GT(MetricValue(metrics, "process_open_fds"), 3.0);
  // Series per probe (bounded by the probe slots), none per random session id.
  EXPECT_GE(MetricValue(metrics, "hapfem_probe_poses_total{probe=\"0\"}"), 250.0);
  EXPECT_EQ(MetricValue(metrics, "hapfem_role_sessions{role=\"Viewer\"}"), 1.0);
  EXPECT_EQ(metrics.find("session=\""), std::string::npos);
}

// Viewers that may operate the server: a lab's operator console ([authority] grants it; by
// default only haptic sessions may send commands).
constexpr const char* kOperatorViewers =
    "[authority]\nviewer = [\"Reset\", \"Pause\", \"Resume\", \"LoadScene\", "
    "\"StartRecording\", \"StopRecording\"]\n";

TEST(DaemonTest, RecordingAcrossASceneLoadReplaysToTheSameForces) {
  DaemonProcess daemon(DaemonConfigText(kOperatorViewers));
  ASSERT_TRUE(daemon.running());
  WriteShortBeamScene(daemon.directory());
  UdpTestClient operator_client(daemon.udp_port());
  ASSERT_TRUE(operator_client.Handshake(operator_client.MakeHello(wire::Role::Viewer, {})));
  ASSERT_EQ(Command(&operator_client, wire::CommandKind::StartRecording, "swap.hfrec", 1)->error,
            wire::ErrorCode::None);
  UdpTestClient haptic(daemon.udp_port());
  ASSERT_TRUE(haptic.Handshake(haptic.MakeHello(wire::Role::Haptic, {})));
  Press(&haptic, 150);
  const auto loaded =
      Command(&operator_client, wire::CommandKind::LoadScene, "short.toml", 2, 30000);
  ASSERT_TRUE(loaded);
  EXPECT_EQ(loaded->error, wire::ErrorCode::None) << loaded->detail.view();
  Press(&haptic, 150);
  ASSERT_EQ(Command(&operator_client, wire::CommandKind::StopRecording, "", 3)->error,
            wire::ErrorCode::None);
  std::string output;
  const std::string file = (daemon.directory() / "recordings" / "swap.hfrec").string();
  EXPECT_EQ(RunHapfemd({"--replay", file}, 60000, &output), 0) << output;
  EXPECT_NE(output.find(", 0 differ from the recording"), std::string::npos) << output;
}

TEST(DaemonTest, RecordingByCommandReplaysToTheSameForcesBitForBit) {
  DaemonProcess daemon(DaemonConfigText(kOperatorViewers));
  ASSERT_TRUE(daemon.running());
  UdpTestClient operator_client(daemon.udp_port());
  ASSERT_TRUE(operator_client.Handshake(operator_client.MakeHello(wire::Role::Viewer, {})));
  const auto started =
      Command(&operator_client, wire::CommandKind::StartRecording, "poke.hfrec", 1);
  ASSERT_TRUE(started);
  EXPECT_EQ(started->error, wire::ErrorCode::None) << started->detail.view();
  EXPECT_EQ(Command(&operator_client, wire::CommandKind::StartRecording, "again.hfrec", 2)->error,
            wire::ErrorCode::BadValue);  // one recording at a time

  UdpTestClient haptic(daemon.udp_port());
  ASSERT_TRUE(haptic.Handshake(haptic.MakeHello(wire::Role::Haptic, {})));
  Press(&haptic, 400);
  const auto stopped = Command(&operator_client, wire::CommandKind::StopRecording, "", 3);
  ASSERT_TRUE(stopped);
  EXPECT_EQ(stopped->error, wire::ErrorCode::None);
  EXPECT_NE(stopped->detail.view().find("ticks in"), std::string_view::npos);

  std::string output;
  const std::string file = (daemon.directory() / "recordings" / "poke.hfrec").string();
  EXPECT_EQ(RunHapfemd({"--replay", file}, 60000, &output), 0) << output;
  EXPECT_NE(output.find(", 0 differ from the recording"), std::string::npos) << output;
}

TEST(DaemonTest, CommandsResetPauseAndLoadAnotherSceneWhileTheLoopRuns) {
  DaemonProcess daemon(DaemonConfigText(kOperatorViewers));
  ASSERT_TRUE(daemon.running());
  WriteShortBeamScene(daemon.directory());
  UdpTestClient viewer(daemon.udp_port());
  const std::optional<Received> welcome = viewer.Handshake(
      viewer.MakeHello(wire::Role::Viewer, {wire::StreamRate(wire::Stream::VertexFrames, 30)}));
  ASSERT_TRUE(welcome && Is<protocol::Welcome>(*welcome));
  const uint32_t first_version = As<protocol::Welcome>(*welcome).object.mesh_version;

  for (auto [kind, id] : {std::pair{wire::CommandKind::Pause, 1u},
                          {wire::CommandKind::Resume, 2u},
                          {wire::CommandKind::Reset, 3u}}) {
    const auto result = Command(&viewer, kind, "", id);
    ASSERT_TRUE(result) << id;
    EXPECT_EQ(result->error, wire::ErrorCode::None) << id;
  }
  const auto missing = Command(&viewer, wire::CommandKind::LoadScene, "nope.toml", 4);
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->error, wire::ErrorCode::BadValue);
  EXPECT_NE(missing->detail.view().find("nope.toml"), std::string_view::npos);
  EXPECT_EQ(Command(&viewer, wire::CommandKind::LoadScene, "../etc/passwd", 5)->error,
            wire::ErrorCode::BadValue);

  const auto loaded = Command(&viewer, wire::CommandKind::LoadScene, "short.toml", 6, 30000);
  ASSERT_TRUE(loaded);
  EXPECT_EQ(loaded->error, wire::ErrorCode::None) << loaded->detail.view();
  // Frames now come from the new mesh (its own version and vertex count).
  const std::optional<Received> frame = viewer.ReceiveUntil(
      [&](const Received& r) {
        const auto* f = std::get_if<protocol::VertexFrameChunk>(&r.datagram.message);
        return f && f->mesh_version != first_version;
      },
      3000);
  ASSERT_TRUE(frame);
  const std::string metrics = HttpGet(daemon.http_port(), "/metrics");
  EXPECT_GT(MetricValue(metrics, "hapfem_ticks_run_total"), 0.0);
}

TEST(DaemonTest, ConfigErrorsExitBeforeAnySocketOpens) {
  DaemonProcess daemon(DaemonConfigText("[loop]\ntick_rate_hz = -5.0\n"),
                       DaemonProcess::Start::kExpectFailure);
  EXPECT_FALSE(daemon.running());
  EXPECT_EQ(daemon.exit_status(), 2);
  EXPECT_NE(daemon.ReadLog().find("loop.tick_rate_hz"), std::string::npos) << daemon.ReadLog();
}

}  // namespace
}  // namespace hapfem::server::testing
