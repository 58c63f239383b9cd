// The daemon config's security rules (docs/OPERATIONS.md "Security"): an address others can
// reach only with a key; the key file checked when the config is read. No socket is opened.
#include "server/daemon_config.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "solver/io/input_error.h"
#include "temp_file.h"
#include "test_scene_text.h"

namespace hapfem::server {
namespace {

std::string Error(const std::string& text) {
  try {
    ParseDaemonConfig(text + testing::kSmallBeamScene, "d.toml", "/tmp");
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(DaemonConfigTest, AnAddressOthersCanReachNeedsAKey) {
  const hapfem::testing::TempDir dir;
  const std::string path = dir.Write("key", std::string(64, '0') + "\n").string();
  chmod(path.c_str(), 0600);
  const std::string key = "[security]\nkey_file = \"" + path + "\"\n";
  EXPECT_EQ(Error("[network]\nbind_address = \"0.0.0.0\"\n"),
            "d.toml:2: network.bind_address = \"0.0.0.0\": must be loopback (127.0.0.1 or ::1) "
            "unless security.key_file is set: other addresses need the sealed mode");
  // With a key, in either order of the sections.
  EXPECT_EQ(Error(key + "[network]\nbind_address = \"0.0.0.0\"\n"), "no error");
  EXPECT_EQ(Error("[network]\nbind_address = \"192.168.1.20\"\n" + key), "no error");
  EXPECT_EQ(Error(key + "[network]\nbind_address = \"not an address\"\n"),
            "d.toml:4: network.bind_address = \"not an address\": must be an IPv4 or IPv6 address");
  const DaemonConfig c = ParseDaemonConfig(key + testing::kSmallBeamScene, "d.toml", "/tmp");
  ASSERT_TRUE(c.key);
  EXPECT_EQ((*c.key)[0], 0);
  chmod(path.c_str(), 0604);
  EXPECT_EQ(Error(key), "d.toml:2: security.key_file: " + path +
                            ": the key file may be read by others than its owner (chmod 600 it)");
}

TEST(DaemonConfigTest, AnErrorQuotingANewlineIsOneLine) {
  // A TOML string may hold a newline; the error quoting it (here the key file's path) may not.
  EXPECT_EQ(Error("[security]\nkey_file = \"a\\nb\"\n"),
            "d.toml:2: security.key_file: /tmp/a\\x0ab: cannot open key file");
}

TEST(DaemonConfigTest, EachClientNeedsANameAKeyOfItsOwnAndARole) {
  const hapfem::testing::TempDir dir;
  const auto key_file = [&](const std::string& name, char digit) {
    const std::string path = dir.Write(name, std::string(64, digit) + "\n").string();
    chmod(path.c_str(), 0600);
    return path;
  };
  const std::string a = key_file("a.key", '1'), b = key_file("b.key", '2');
  const auto client = [](const std::string& name, const std::string& key, const std::string& rest) {
    return "[[security.client]]\nname = \"" + name + "\"\nkey_file = \"" + key + "\"\n" + rest;
  };
  const std::string viewer = "roles = [\"viewer\"]\n";
  EXPECT_EQ(Error(client("lab", a, viewer + "commands = [\"Pause\"]\n") + client("rig", b, viewer)),
            "no error");
  EXPECT_EQ(Error(client("lab", a, viewer) + client("lab", b, viewer)),
            "d.toml:6: security.client[1].name: \"lab\" names another client too");
  EXPECT_EQ(Error(client("lab", a, viewer) + client("rig", a, viewer)),
            "d.toml:7: security.client[1].key_file: the same key as another client's or "
            "security.key_file: each client needs a key of its own");
  EXPECT_EQ(Error(client("lab", a, "")),
            "d.toml: security.client[0].roles: a client needs at least one role (haptic, "
            "viewer, observer, load_test)");
  EXPECT_EQ(Error(client("lab", a, "roles = [\"admin\"]\n")),
            "d.toml:4: security.client[0].roles = \"admin\": must be a list of haptic, viewer, "
            "observer, load_test");
  EXPECT_EQ(Error(client("lab", a, viewer + "commands = [\"Reboot\"]\n")),
            "d.toml:5: security.client[0].commands = \"Reboot\": must be a list of Reset, "
            "Pause, Resume, StartRecording, StopRecording, LoadScene, InjectStall, InjectNaN");
  // With clients only, the daemon is sealed: it may listen beyond loopback.
  EXPECT_EQ(Error(client("lab", a, viewer) + "[network]\nbind_address = \"0.0.0.0\"\n"),
            "no error");
  const DaemonConfig c = ParseDaemonConfig(
      client("lab", a, viewer + "commands = [\"Pause\"]\n") + testing::kSmallBeamScene, "d.toml",
      "/tmp");
  ASSERT_EQ(c.clients.size(), 1u);
  EXPECT_EQ(c.clients[0].name, "lab");
  EXPECT_EQ(c.clients[0].roles, 1u << static_cast<unsigned>(wire::Role::Viewer));
  EXPECT_EQ(c.clients[0].commands, AuthoritySettings::Bit(wire::CommandKind::Pause));
  EXPECT_TRUE(c.sealed());
}

}  // namespace
}  // namespace hapfem::server
