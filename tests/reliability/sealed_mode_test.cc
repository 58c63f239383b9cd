// Issue 9's sealed mode against the real hapfemd (docs/RELIABILITY.md, docs/PROTOCOL.md
// section 11): with a pre-shared key, strangers — a plain Hello, a Hello sealed with another
// key, bytes that only look sealed — get no reply at all, while the key's holder connects and
// feels the force; a Welcome the server repeats opens with the handshake key; the key file must
// be its owner's alone. 127.0.0.1 only; bounded.
#include <sys/stat.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "clients/client.h"
#include "clients/server_metrics.h"
#include "daemon_process.h"
#include "paced_poses.h"
#include "test_key.h"
#include "udp_test_client.h"

namespace hapfem::reliability {
namespace {

using server::testing::As;
using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;
using server::testing::Is;
using server::testing::Received;
using server::testing::UdpTestClient;
using server::testing::Welcomed;

TEST(SealedModeTest, StrangersGetNoReplyAndTheKeyHolderFeelsTheForce) {
  const TestKeyFile key;
  DaemonProcess daemon(DaemonConfigText(key.ConfigSection()));
  ASSERT_TRUE(daemon.running());

  // Three strangers: a plain Hello, one sealed with another key, and "HFSL" and noise.
  UdpTestClient stranger(daemon.udp_port());
  const std::vector<uint8_t> hello = stranger.EncodedHello(wire::Role::Haptic);
  stranger.SendRaw(hello);
  protocol::Key other = key.key();
  other[0] ^= 1;
  const protocol::HandshakeSealer wrong(other);
  std::vector<uint8_t> box(hello.size() + protocol::kHandshakeOverhead);
  stranger.SendRaw(wrong.Seal(hello, box));
  std::vector<uint8_t> noise(300, 0x5a);
  std::copy_n("HFSL\x01", 5, noise.begin());
  stranger.SendRaw(noise);
  EXPECT_FALSE(stranger.Receive(500)) << "a stranger got an answer";
  EXPECT_EQ(stranger.bytes_received(), 0u);

  // The key's holder.
  client::ClientSettings settings;
  settings.port = daemon.udp_port();
  settings.connection.client_name = "key holder";
  settings.connection.key = key.key();
  client::Client holder(settings);
  ASSERT_TRUE(holder.Connect(3000));
  double force = 0;
  const protocol::ProbePose away = Away(), press = Press();
  for (int i = 0; i < 1000; ++i) {
    holder.SendPose(i < 200 ? away : press);
    if (const auto m = holder.contact_model())
      force = std::hypot(m->model.force_n.x(), m->model.force_n.y(), m->model.force_n.z());
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const client::ClientStatus status = holder.status();
  const std::string m = client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics");
  const double unauthenticated =
      client::MetricValue(m, "hapfem_datagrams_dropped_total{reason=\"unauthenticated\"}");
  std::printf(
      "sealed mode: strangers sent 3 datagrams (%llu bytes) and received %llu bytes; the server "
      "counted %.0f unauthenticated and sent %.0f challenges; the key holder connected, pressed "
      "with %.3f N, %llu datagrams received, %llu did not open\n",
      static_cast<unsigned long long>(stranger.bytes_sent()),
      static_cast<unsigned long long>(stranger.bytes_received()), unauthenticated,
      client::MetricValue(m, "hapfem_challenges_total"), force,
      static_cast<unsigned long long>(status.counters.datagrams_received),
      static_cast<unsigned long long>(status.counters.unauthenticated));
  EXPECT_EQ(unauthenticated, 3.0);
  EXPECT_EQ(client::MetricValue(m, "hapfem_challenges_total"), 1.0);  // the holder's
  EXPECT_GT(force, 1.0);
  EXPECT_EQ(status.counters.unauthenticated, 0u);
}

// The Welcome is the one reliable datagram sealed as a handshake: a client whose Welcome was
// lost has no session keys yet. A client that does not acknowledge it gets it again from the
// retransmission timer (after 20, 40 and 80 ms), each time under the handshake key.
TEST(SealedModeTest, AWelcomeTheTimerRepeatsOpensWithTheHandshakeKey) {
  const TestKeyFile key;
  DaemonProcess daemon(DaemonConfigText(key.ConfigSection()));
  ASSERT_TRUE(daemon.running());
  UdpTestClient client(daemon.udp_port());
  client.SealHandshakes(key.key());
  ASSERT_TRUE(Welcomed(client.Handshake(client.MakeHello(wire::Role::Observer, {}))));
  const uint64_t session = client.session_id();
  int repeated = 0;
  for (; repeated < 3; ++repeated) {
    const std::optional<Received> again = client.ReceiveUntil(Is<protocol::Welcome>, 1000);
    if (!again) break;
    EXPECT_EQ(As<protocol::Welcome>(*again).session_id, session);
  }
  std::printf(
      "sealed mode: the Welcome came again %d times under the handshake key; %llu "
      "datagrams did not open, %llu session datagrams\n",
      repeated, static_cast<unsigned long long>(client.unopened()),
      static_cast<unsigned long long>(client.session_sealed()));
  EXPECT_EQ(repeated, 3);
  EXPECT_EQ(client.unopened(), 0u);
}

TEST(SealedModeTest, AKeyFileOthersMayReadIsRefusedAtStart) {
  const TestKeyFile key;
  chmod(key.path().c_str(), 0644);
  DaemonProcess daemon(DaemonConfigText(key.ConfigSection()), DaemonProcess::Start::kExpectFailure);
  EXPECT_EQ(daemon.exit_status(), 2);
  EXPECT_NE(daemon.ReadLog().find("security.key_file: " + key.path().string() +
                                  ": the key file may be read by others than its owner"),
            std::string::npos)
      << daemon.ReadLog();
}

// Issue 19: the sealed handshake does not replay. A captured sealed Hello, replayed by a
// stranger or by its own sender, gets 0 bytes; a Hello whose clock is a minute off gets 0
// bytes; a captured Connect replayed after its session left opens no session (it used to make
// a zombie that held a probe for seconds).
TEST(SealedModeTest, AReplayedHelloOrConnectGetsNothingAndOpensNothing) {
  const TestKeyFile key;
  DaemonProcess daemon(DaemonConfigText(key.ConfigSection() +
                                        "[sessions]\nwarn_after_ms = 100\ndrop_after_ms = 300\n"));
  ASSERT_TRUE(daemon.running());
  const auto metric = [&](const std::string& name) {
    return client::MetricValue(client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics"), name);
  };

  // A Hello answered once.
  UdpTestClient sender(daemon.udp_port());
  sender.SealHandshakes(key.key());
  sender.Send(wire::Channel::Control, sender.MakeHello(wire::Role::Haptic, {}));
  const std::vector<uint8_t> hello = sender.last_sent();
  ASSERT_TRUE(
      sender.ReceiveUntil([](const Received& r) { return Is<protocol::Challenge>(r); }, 2000));
  UdpTestClient stranger(daemon.udp_port(), 3);  // 127.0.0.3
  stranger.SendRaw(hello);
  sender.SendRaw(hello);
  EXPECT_FALSE(stranger.Receive(300)) << "a replayed Hello got an answer";
  EXPECT_FALSE(sender.Receive(0)) << "a replayed Hello got an answer";
  EXPECT_EQ(stranger.bytes_received(), 0u);

  // A Hello whose clock is a minute behind.
  UdpTestClient late(daemon.udp_port());
  late.SealHandshakes(key.key());
  protocol::Hello old_hello = late.MakeHello(wire::Role::Haptic, {});
  old_hello.sent_unix_ms -= 60'000;
  late.Send(wire::Channel::Control, old_hello);
  EXPECT_FALSE(late.Receive(300)) << "a stale Hello got an answer";

  // A Connect replayed after its session timed out.
  UdpTestClient holder(daemon.udp_port());
  holder.SealHandshakes(key.key());
  ASSERT_TRUE(Welcomed(holder.Handshake(holder.MakeHello(wire::Role::Haptic, {}))));
  const std::vector<uint8_t> connect = holder.last_sent();
  // (Its session's datagrams are sealed with keys this client does not derive: the server's
  // gauge says when the silent session is gone.)
  for (int i = 0; i < 60 && metric("hapfem_sessions") > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_EQ(metric("hapfem_sessions"), 0.0) << "the silent session was not dropped";
  while (holder.Receive(50)) {  // its goodbyes
  }
  const uint64_t before = holder.bytes_received();
  holder.SendRaw(connect);
  while (holder.Receive(300)) {
  }
  const double opened = metric("hapfem_sessions_opened_total");
  const double replayed = metric("hapfem_datagrams_dropped_total{reason=\"replayed\"}");
  const double stale = metric("hapfem_datagrams_dropped_total{reason=\"handshake_stale\"}");
  std::printf(
      "replays: a sealed Hello replayed twice: %llu bytes to the stranger; a Hello 60 s "
      "old: %llu bytes; a Connect replayed after its session left: %llu bytes, "
      "sessions opened %.0f; dropped %.0f replayed, %.0f handshake_stale\n",
      static_cast<unsigned long long>(stranger.bytes_received()),
      static_cast<unsigned long long>(late.bytes_received()),
      static_cast<unsigned long long>(holder.bytes_received() - before), opened, replayed, stale);
  EXPECT_EQ(holder.bytes_received(), before) << "a replayed Connect got an answer";
  EXPECT_EQ(late.bytes_received(), 0u);
  EXPECT_EQ(opened, 1.0);
  EXPECT_EQ(replayed, 3.0);  // two Hellos, one Connect
  EXPECT_EQ(stale, 1.0);
}

}  // namespace
}  // namespace hapfem::reliability
