// Issue 19's credentials per client (docs/OPERATIONS.md "Credentials"), against the real
// hapfemd on 127.0.0.1 in the sealed mode: each [[security.client]] key grants its client the
// roles and commands it names, whatever [authority] grants the role; the shared key keeps
// [authority]'s grants; a handshake naming a client's key id but sealed with another key gets
// no reply. Bounded in count and time.
#include <gtest/gtest.h>

#include <chrono>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "clients/client.h"
#include "daemon_process.h"
#include "test_key.h"
#include "udp_test_client.h"

namespace hapfem::reliability {
namespace {

using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;
using server::testing::UdpTestClient;

std::string ClientSection(const std::string& name, const TestKeyFile& key, const std::string& roles,
                          const std::string& commands) {
  return "[[security.client]]\nname = \"" + name + "\"\nkey_file = \"" + key.path().string() +
         "\"\nroles = [" + roles + "]\n" +
         (commands.empty() ? "" : "commands = [" + commands + "]\n");
}

client::ClientSettings Settings(uint16_t port, const protocol::Key& key, wire::Role role) {
  client::ClientSettings s;
  s.port = port;
  s.connection.role = role;
  s.connection.client_name = "credentials-test";
  s.connection.key = key;
  return s;
}

// The error of a command's result, or nullopt if none came within 3 s.
std::optional<wire::ErrorCode> Commanded(client::Client* c, wire::CommandKind kind) {
  const uint32_t id = c->SendCommand(kind);
  if (id == 0) return std::nullopt;
  for (int i = 0; i < 300; ++i) {
    if (const std::optional<protocol::CommandResult> r = c->command_result(id)) return r->error;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return std::nullopt;
}

TEST(CredentialsTest, EachClientsKeyGrantsItsOwnRolesAndCommands) {
  const TestKeyFile shared, viewer_key, haptic_key;
  DaemonProcess daemon(DaemonConfigText(
      shared.ConfigSection() +
      ClientSection("lab-viewer", viewer_key, "\"viewer\"", "\"Pause\", \"Resume\"") +
      ClientSection("lab-haptic", haptic_key, "\"haptic\"", "")));
  ASSERT_TRUE(daemon.running());
  const uint16_t port = daemon.udp_port();

  // The viewer's own key: a viewer that may pause and resume ([authority] grants viewers none).
  client::Client viewer(Settings(port, viewer_key.key(), wire::Role::Viewer));
  ASSERT_TRUE(viewer.Connect(3000));
  EXPECT_EQ(Commanded(&viewer, wire::CommandKind::Pause), wire::ErrorCode::None);
  EXPECT_EQ(Commanded(&viewer, wire::CommandKind::Resume), wire::ErrorCode::None);
  EXPECT_EQ(Commanded(&viewer, wire::CommandKind::Reset), wire::ErrorCode::NotAllowed);

  // The same key as a haptic client: its credential does not grant the role.
  client::Client posing(Settings(port, viewer_key.key(), wire::Role::Haptic));
  EXPECT_FALSE(posing.Connect(3000));
  const client::ClientStatus refused = posing.status();
  ASSERT_TRUE(refused.reject);
  EXPECT_EQ(refused.reject->reason, wire::RejectReason::RoleUnavailable);

  // The haptic client's key grants no command ([authority] grants haptic sessions all).
  client::Client haptic(Settings(port, haptic_key.key(), wire::Role::Haptic));
  ASSERT_TRUE(haptic.Connect(3000));
  EXPECT_EQ(Commanded(&haptic, wire::CommandKind::Reset), wire::ErrorCode::NotAllowed);

  // The shared key: [authority] by role (a viewer none, a haptic session all).
  client::Client shared_viewer(Settings(port, shared.key(), wire::Role::Viewer));
  ASSERT_TRUE(shared_viewer.Connect(3000));
  EXPECT_EQ(Commanded(&shared_viewer, wire::CommandKind::Pause), wire::ErrorCode::NotAllowed);
  haptic.Close();  // its probe for the next
  client::Client shared_haptic(Settings(port, shared.key(), wire::Role::Haptic));
  ASSERT_TRUE(shared_haptic.Connect(3000));
  EXPECT_EQ(Commanded(&shared_haptic, wire::CommandKind::Reset), wire::ErrorCode::None);

  // A Hello whose header names the viewer's key id, sealed with another key: no reply.
  UdpTestClient stranger(port);
  const std::vector<uint8_t> hello = stranger.EncodedHello(wire::Role::Viewer);
  protocol::Key other = viewer_key.key();
  other[0] ^= 1;
  std::vector<uint8_t> box(hello.size() + protocol::kHandshakeOverhead);
  const size_t sealed = protocol::HandshakeSealer(other).Seal(hello, box).size();
  box.resize(sealed);
  const uint64_t viewer_id = protocol::KeyId(viewer_key.key());
  for (int i = 0; i < 8; ++i) box[5 + i] = static_cast<uint8_t>(viewer_id >> (8 * i));
  stranger.SendRaw(box);
  EXPECT_FALSE(stranger.Receive(500)) << "a Hello sealed with another key got an answer";
  EXPECT_EQ(stranger.bytes_received(), 0u);
  std::printf(
      "credentials: lab-viewer paused and resumed, was refused Reset and the haptic role; "
      "lab-haptic refused Reset; the shared key's viewer refused Pause, its haptic session "
      "reset; a Hello naming lab-viewer's key id under another key got %llu bytes\n",
      static_cast<unsigned long long>(stranger.bytes_received()));
}

}  // namespace
}  // namespace hapfem::reliability
