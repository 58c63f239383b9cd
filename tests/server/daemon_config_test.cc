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

}  // namespace
}  // namespace hapfem::server
