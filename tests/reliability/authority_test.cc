// Issue 19's authority attack (docs/RELIABILITY.md "Authority"), against the real hapfemd on
// 127.0.0.1: a viewer repeating Reset, Pause, LoadScene and StartRecording beside a haptic user
// pressing the beam. By default a viewer may send no command ([authority]): the haptic force is
// never zeroed by it, every command is answered NotAllowed and counted, and nothing is recorded.
// Bounded: 2.5 s of poses, one command every 5 ms.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "clients/server_metrics.h"
#include "daemon_process.h"
#include "paced_poses.h"
#include "udp_test_client.h"

namespace hapfem::reliability {
namespace {

using server::testing::Command;
using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;
using server::testing::Received;
using server::testing::UdpTestClient;

TEST(AuthorityTest, AViewersCommandsNeverChangeWhatAHapticUserFeels) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  std::ofstream(daemon.directory() / "other.toml") << "";  // a name LoadScene could give
  UdpTestClient haptic(daemon.udp_port(), 1), viewer(daemon.udp_port(), 1);
  ASSERT_TRUE(haptic.Handshake(haptic.MakeHello(wire::Role::Haptic, {})));
  ASSERT_TRUE(viewer.Handshake(viewer.MakeHello(wire::Role::Viewer, {})));

  PacedPoses poses(&haptic);
  poses.Hold(100, Away());            // the force arms outside the body
  poses.HoldForModels(500, Press());  // pressed and settled
  const size_t settled_models = poses.models().size();
  const double settled_n = poses.models().back().force_n.norm();
  ASSERT_GT(settled_n, 0.1);

  std::atomic<bool> pressing{true};
  int commands_sent = 0, refused = 0, other_answers = 0;
  std::thread attacker([&] {
    constexpr wire::CommandKind kKinds[] = {wire::CommandKind::Reset, wire::CommandKind::Pause,
                                            wire::CommandKind::LoadScene,
                                            wire::CommandKind::StartRecording};
    const auto take = [&](int timeout_ms) {
      while (const std::optional<Received> r = viewer.Receive(timeout_ms)) {
        if (const auto* result = std::get_if<protocol::CommandResult>(&r->datagram.message))
          ++(result->error == wire::ErrorCode::NotAllowed ? refused : other_answers);
        timeout_ms = 0;
      }
    };
    for (; pressing && commands_sent < 1000; ++commands_sent) {
      protocol::Command c;
      c.command_id = static_cast<uint32_t>(commands_sent + 1);
      c.kind = kKinds[commands_sent % 4];
      if (c.kind == wire::CommandKind::LoadScene) c.argument.Assign("other.toml");
      if (c.kind == wire::CommandKind::StartRecording) c.argument.Assign("beam.toml");
      viewer.Send(wire::Channel::Control, c);
      take(5);
    }
    for (int i = 0; i < 20 && refused + other_answers < commands_sent; ++i) take(50);
  });
  poses.Hold(2500, Press());
  pressing = false;
  attacker.join();

  // Every model during the attack still pushes back: none zeroed, none even halved.
  size_t weak = 0, during = 0;
  for (size_t i = settled_models; i < poses.models().size(); ++i, ++during)
    weak += poses.models()[i].force_n.norm() < 0.5 * settled_n;
  const std::string m = client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics");
  const double counted =
      client::MetricValue(m, "hapfem_commands_refused_total{reason=\"not_allowed\"}");
  std::printf(
      "authority: a viewer sent %d commands (Reset, Pause, LoadScene, StartRecording) beside a "
      "press of %.3f N: %d answered NotAllowed, %d otherwise, %.0f counted refused; %zu of %zu "
      "models during the attack below half the force (%.2f %%)\n",
      commands_sent, settled_n, refused, other_answers, counted, weak, during,
      during ? 100.0 * weak / during : 0.0);
  EXPECT_GT(commands_sent, 200);
  EXPECT_GT(during, 1500u);
  EXPECT_EQ(weak, 0u);
  EXPECT_EQ(refused, commands_sent);
  EXPECT_EQ(other_answers, 0);
  EXPECT_EQ(counted, commands_sent);
  EXPECT_FALSE(std::filesystem::exists(daemon.directory() / "recordings" / "beam.toml"));
}

// A recording belongs to the session that started it: another session may not stop it, it
// stops when its session leaves, and it never replaces a file.
TEST(AuthorityTest, ARecordingStopsWithItsSessionAndNeverReplacesAFile) {
  DaemonProcess daemon(
      DaemonConfigText("[authority]\nviewer = [\"StartRecording\", \"StopRecording\"]\n"));
  ASSERT_TRUE(daemon.running());
  const std::filesystem::path file = daemon.directory() / "recordings" / "mine.hfrec";
  {
    UdpTestClient owner(daemon.udp_port()), other(daemon.udp_port());
    ASSERT_TRUE(owner.Handshake(owner.MakeHello(wire::Role::Viewer, {})));
    ASSERT_TRUE(other.Handshake(other.MakeHello(wire::Role::Viewer, {})));
    const auto started = Command(&owner, wire::CommandKind::StartRecording, "mine.hfrec", 1);
    ASSERT_TRUE(started);
    ASSERT_EQ(started->error, wire::ErrorCode::None) << started->detail.view();
    const auto stolen = Command(&other, wire::CommandKind::StopRecording, "", 1);
    ASSERT_TRUE(stolen);
    EXPECT_EQ(stolen->error, wire::ErrorCode::NotAllowed) << stolen->detail.view();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    owner.Send(wire::Channel::Control, protocol::Goodbye{});
    // Once the owner's stop is applied, another recording may start.
    std::optional<protocol::CommandResult> next;
    for (uint32_t id = 2; id < 40; ++id) {
      next = Command(&other, wire::CommandKind::StartRecording, "next.hfrec", id);
      ASSERT_TRUE(next);
      if (next->error == wire::ErrorCode::None) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    EXPECT_EQ(next->error, wire::ErrorCode::None) << next->detail.view();
    const auto again = Command(&other, wire::CommandKind::StopRecording, "", 50);
    ASSERT_TRUE(again);
    EXPECT_EQ(again->error, wire::ErrorCode::None);
    // The same name again: the file stays as it is.
    const auto size = std::filesystem::file_size(file);
    const auto replaced = Command(&other, wire::CommandKind::StartRecording, "mine.hfrec", 51);
    ASSERT_TRUE(replaced);
    EXPECT_EQ(replaced->error, wire::ErrorCode::BadValue);
    EXPECT_NE(replaced->detail.view().find("exists"), std::string_view::npos)
        << replaced->detail.view();
    EXPECT_EQ(replaced->detail.view().find(daemon.directory().string()), std::string_view::npos)
        << "a server path went to the client: " << replaced->detail.view();
    EXPECT_EQ(std::filesystem::file_size(file), size);
  }
  std::string output;
  EXPECT_EQ(server::testing::RunHapfemd({"--replay", file.string()}, 60000, &output), 0) << output;
}

// A recording folder that is the scene folder: StartRecording is refused, and nothing is written
// where LoadScene reads scenes.
TEST(AuthorityTest, NoRecordingIsWrittenIntoTheSceneFolder) {
  DaemonProcess daemon(DaemonConfigText(
      "[authority]\nviewer = [\"StartRecording\"]\n[recording]\ndirectory = \".\"\n"));
  ASSERT_TRUE(daemon.running());
  UdpTestClient viewer(daemon.udp_port());
  ASSERT_TRUE(
      server::testing::Welcomed(viewer.Handshake(viewer.MakeHello(wire::Role::Viewer, {}))));
  const auto refused = Command(&viewer, wire::CommandKind::StartRecording, "run.toml", 1);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->error, wire::ErrorCode::NotAllowed) << refused->detail.view();
  EXPECT_FALSE(std::filesystem::exists(daemon.directory() / "run.toml"));
}

// recording.max_bytes bounds a recording: it stops there, and what was written replays.
TEST(AuthorityTest, ARecordingStopsAtItsSizeLimit) {
  DaemonProcess daemon(
      DaemonConfigText("[recording]\nmax_bytes = 60000\nrecord_at_start = "
                       "\"bounded.hfrec\"\n"));
  ASSERT_TRUE(daemon.running());
  const std::filesystem::path file = daemon.directory() / "recordings" / "bounded.hfrec";
  // An idle tick's record is about 100 bytes: the limit is reached within a second or so.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_TRUE(std::filesystem::exists(file));
  const auto size = std::filesystem::file_size(file);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::printf("a recording bounded at 60000 bytes: %ju bytes\n", static_cast<uintmax_t>(size));
  EXPECT_LE(size, 60000u);
  EXPECT_GT(size, 30000u);
  EXPECT_EQ(std::filesystem::file_size(file), size);  // it has stopped growing
  std::string output;
  EXPECT_EQ(server::testing::RunHapfemd({"--replay", file.string()}, 60000, &output), 0) << output;
}

}  // namespace
}  // namespace hapfem::reliability
