// Issue 9's table of bad configs and bad mesh files (docs/RELIABILITY.md): each case starts the
// real hapfemd on a folder holding the case's files and asserts a clear one-line error — one
// line, "hapfemd: ", naming the file (and the line where there is one) and what is wrong —
// and exit status 2, before any socket opens. A crash, a hang (30 s) or a second line fails.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "daemon_process.h"
#include "temp_file.h"
#include "udp_test_client.h"

namespace hapfem::reliability {
namespace {

using server::testing::RunHapfemd;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// A scene around a mesh file m.msh / m.node (the material and groups are fine).
std::string SceneWithMesh(const std::string& file) {
  return "[mesh]\nfile = \"" + file +
         "\"\n[material]\nyoungs_modulus_pa = 5.0e5\npoisson_ratio = 0.3\n"
         "density_kg_per_m3 = 1000.0\n[damping]\nalpha_per_s = 30.0\n[groups]\ncount = 1\n";
}

// A one-tet gmsh 2.2 file with line `line` (1-based) replaced.
std::string OneTetMsh(int line, const std::string& replacement) {
  std::vector<std::string> lines = {
      "$MeshFormat", "2.2 0 8", "$EndMeshFormat",    "$Nodes",      "4",
      "1 0 0 0",     "2 1 0 0", "3 0 1 0",           "4 0 0 1",     "$EndNodes",
      "$Elements",   "1",       "1 4 2 0 1 1 2 3 4", "$EndElements"};
  if (line > 0) lines[line - 1] = replacement;
  std::string text;
  for (const std::string& l : lines) text += l + "\n";
  return text;
}

std::string RandomBytes(size_t n, uint32_t seed) {
  std::mt19937 random(seed);
  std::string bytes(n, '\0');
  for (char& c : bytes) c = static_cast<char>(random() & 0xff);
  return bytes;
}

struct BadInput {
  const char* name;
  std::string config;                                      // hapfemd.toml ("": none)
  std::vector<std::pair<std::string, std::string>> files;  // more files: name, contents
  std::string expected;                                    // part of the message
};

const std::string kBeam = SceneWithMesh("m.msh");

std::string Replaced(std::string text, const std::string& from, const std::string& to) {
  text.replace(text.find(from), from.size(), to);
  return text;
}

std::vector<BadInput> Cases() {
  return {
      {"config file missing", "", {}, "hapfemd.toml: cannot open config file"},
      {"config is a folder", "", {{"hapfemd.toml/x", ""}}, "hapfemd.toml: is a folder"},
      {"empty config", " ", {}, "hapfemd.toml: mesh: missing section [mesh]"},
      {"TOML syntax", "[network\n", {}, "hapfemd.toml:1: TOML syntax error"},
      {"random bytes as config", RandomBytes(2000, 1), {}, "hapfemd.toml:1: TOML syntax error"},
      {"unknown key",
       "[network]\nprot = 5\n" + kBeam,
       {},
       "hapfemd.toml:2: unknown key 'network.prot'"},
      {"wrong type",
       "[network]\nport = \"x\"\n" + kBeam,
       {},
       "hapfemd.toml:2: network.port: expected"},
      {"port out of range",
       "[network]\nport = 70000\n" + kBeam,
       {},
       "hapfemd.toml:2: network.port = 70000"},
      {"tick rate out of range",
       "[loop]\ntick_rate_hz = -5.0\n" + kBeam,
       {},
       "hapfemd.toml:2: loop.tick_rate_hz = -5: must be in [10, 10000]"},
      {"NaN",
       "[force]\nmax_force_n = nan\n" + kBeam,
       {},
       "hapfemd.toml:2: force.max_force_n: must be finite"},
      {"too many probes",
       "[sessions]\nmax_haptic_sessions = 9\n" + kBeam,
       {},
       "hapfemd.toml:2: sessions.max_haptic_sessions = 9"},
      {"bind to a non-loopback address",
       "[network]\nbind_address = \"0.0.0.0\"\n" + kBeam,
       {},
       "hapfemd.toml:2: network.bind_address = \"0.0.0.0\": must be loopback"},
      {"a command that does not exist",
       "[authority]\nviewer = [\"Reset\", \"Explode\"]\n" + kBeam,
       {},
       "hapfemd.toml:2: authority.viewer = \"Explode\": must be a list of Reset, Pause,"},
      {"huge integer",
       "[sessions]\nmax_sessions = 99999999999999999999\n" + kBeam,
       {},
       "hapfemd.toml:2"},
      {"Poisson ratio 0.5",
       Replaced(kBeam, "poisson_ratio = 0.3", "poisson_ratio = 0.5"),
       {{"m.msh", OneTetMsh(0, "")}},
       "hapfemd.toml:5: material.poisson_ratio = 0.5"},
      {"mesh file missing", kBeam, {}, "m.msh: cannot open mesh file"},
      {"mesh file is a folder", kBeam, {{"m.msh/x", ""}}, "m.msh: is a folder, not a mesh file"},
      {"empty mesh file", kBeam, {{"m.msh", ""}}, "m.msh: expected $MeshFormat, got end of file"},
      {"random bytes as mesh",
       kBeam,
       {{"m.msh", RandomBytes(3000, 2)}},
       "m.msh:1: expected $MeshFormat"},
      {"truncated mesh", kBeam, {{"m.msh", OneTetMsh(0, "").substr(0, 60)}}, "m.msh:"},
      {"binary .msh",
       kBeam,
       {{"m.msh", OneTetMsh(2, "2.2 1 8")}},
       "m.msh:2: binary .msh is not supported"},
      {"NaN coordinate",
       kBeam,
       {{"m.msh", OneTetMsh(9, "4 0 0 nan")}},
       "m.msh:9: expected node z coordinate (a finite number), got 'nan'"},
      {"huge coordinate",
       kBeam,
       {{"m.msh", OneTetMsh(9, "4 0 0 1e300")}},
       "m.msh:9: node 3: coordinate 1e+300 m out of range"},
      {"node count beyond the file",
       kBeam,
       {{"m.msh", OneTetMsh(5, "99999999999999")}},
       "m.msh:10: expected a node line"},
      {"element count beyond the file",
       kBeam,
       {{"m.msh", OneTetMsh(12, "99999999999")}},
       "m.msh:14: expected an element line"},
      {"undefined node tag",
       kBeam,
       {{"m.msh", OneTetMsh(13, "1 4 2 0 1 1 2 3 -4")}},
       "m.msh:13: tetrahedron uses node tag -4, which $Nodes does not define"},
      {"degenerate tet",
       kBeam,
       {{"m.msh", OneTetMsh(9, "4 1 1 0")}},
       "m.msh:13: tet 0: degenerate"},
      {"no tetrahedra",
       kBeam,
       {{"m.msh", OneTetMsh(13, "1 2 2 0 1 1 2 3")}},
       "m.msh: no tetrahedra"},
      {"unknown mesh format",
       SceneWithMesh("m.obj"),
       {{"m.obj", "v 0 0 0\n"}},
       "unknown mesh format '.obj'"},
      {"tetgen node file cut short",
       SceneWithMesh("m.node"),
       {{"m.node", "4 3 0 0\n1 0 0 0\n"}, {"m.ele", "1 4 0\n1 1 2 3 4\n"}},
       "m.node:"},
  };
}

TEST(BadInputTableTest, EveryCaseIsOneClearLineAndExitStatus2) {
  std::printf("| case | hapfemd's message (exit status 2) |\n|---|---|\n");
  for (const BadInput& c : Cases()) {
    SCOPED_TRACE(c.name);
    const testing::TempDir folder;
    const std::filesystem::path& dir = folder.path();
    if (!c.config.empty()) folder.Write("hapfemd.toml", c.config);
    for (const auto& [name, text] : c.files) {
      std::filesystem::create_directories((dir / name).parent_path());
      if (!name.ends_with("/x")) folder.Write(name, text);
    }
    std::string output;
    const int status =
        RunHapfemd({"--config", (dir / "hapfemd.toml").string(), "--port", "0"}, 30'000, &output);
    EXPECT_EQ(status, 2) << output;  // -1: killed by a signal or still running after 30 s
    ASSERT_FALSE(output.empty());
    EXPECT_EQ(output.find('\n'), output.size() - 1) << "not one line: " << output;
    EXPECT_THAT(output, StartsWith("hapfemd: " + dir.string() + "/")) << output;
    EXPECT_THAT(output, HasSubstr(c.expected));
    std::string shown = output.substr(0, output.size() - 1);
    shown.replace(shown.find(dir.string() + "/"), dir.string().size() + 1, "");
    std::printf("| %s | `%s` |\n", c.name, shown.c_str());
  }
}

// Files that are not what they say (issue 19): each refused at once with one line, without
// reading them — a FIFO as the mesh (opening it used to hang the start), /dev/zero as the mesh
// (it used to grow to 2 GB), a 1 GiB (sparse) key file (it took 13 s and 1.9 GB to refuse) and
// a 1 GiB config file.
TEST(BadInputTableTest, SpecialAndHugeFilesAreRefusedAtOnceWithoutReadingThem) {
  const testing::TempDir folder;
  const std::filesystem::path& dir = folder.path();
  ASSERT_EQ(mkfifo((dir / "fifo.msh").c_str(), 0600), 0);
  std::filesystem::create_symlink("/dev/zero", dir / "zero.msh");
  const std::filesystem::path key = dir / "huge.key";
  {
    std::FILE* f = std::fopen(key.c_str(), "w");
    ASSERT_NE(f, nullptr);
    ASSERT_EQ(ftruncate(fileno(f), off_t{1} << 30), 0);
    std::fclose(f);
    std::filesystem::permissions(
        key, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  }
  {
    std::FILE* f = std::fopen((dir / "huge.toml").c_str(), "w");
    ASSERT_NE(f, nullptr);
    ASSERT_EQ(ftruncate(fileno(f), off_t{1} << 30), 0);
    std::fclose(f);
  }
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "huge.toml: is 1073741824 bytes, more than the 4194304 a config file may have"},
      {SceneWithMesh("fifo.msh"), "fifo.msh: is not a regular file"},
      {SceneWithMesh("zero.msh"), "zero.msh: is not a regular file"},
      {"[security]\nkey_file = \"huge.key\"\n" + kBeam, "a key file holds 64 hexadecimal"},
  };
  for (const auto& [config, expected] : cases) {
    SCOPED_TRACE(expected);
    const std::string file = config.empty() ? "huge.toml" : "hapfemd.toml";
    if (!config.empty()) folder.Write(file, config);
    std::string output;
    const auto start = std::chrono::steady_clock::now();
    const int status =
        RunHapfemd({"--config", (dir / file).string(), "--port", "0"}, 30000, &output);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    std::printf("refused in %.0f ms: %s", ms, output.c_str());
    EXPECT_EQ(status, 2) << output;
    EXPECT_EQ(output.find('\n'), output.size() - 1) << "not one line: " << output;
    EXPECT_THAT(output, HasSubstr(expected));
    EXPECT_LT(ms, 5000.0);  // nothing read: a start that fails on a config takes ~10 ms
  }
}

// A LoadScene of a FIFO in the scene folder (and of a link out of it to another file): refused
// at once, the answer names no server folder, and SIGTERM still stops the daemon (a loader
// blocked opening the FIFO used to keep it from exiting, and every later LoadScene was Busy).
TEST(BadInputTableTest, ALoadSceneOfAFifoIsRefusedAndTheDaemonStillStops) {
  server::testing::DaemonProcess daemon(server::testing::DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  ASSERT_EQ(mkfifo((daemon.directory() / "pipe.toml").c_str(), 0600), 0);
  std::filesystem::create_symlink("/etc/passwd", daemon.directory() / "passwd.toml");
  server::testing::UdpTestClient haptic(daemon.udp_port());  // haptic sessions may LoadScene
  ASSERT_TRUE(haptic.Handshake(haptic.MakeHello(wire::Role::Haptic, {})));
  for (const auto& [name, id] : {std::pair{"pipe.toml", 1u}, {"passwd.toml", 2u}}) {
    const auto result =
        server::testing::Command(&haptic, wire::CommandKind::LoadScene, name, id, 5000);
    ASSERT_TRUE(result) << name << ": no answer";
    std::printf("LoadScene %s: %s\n", name, std::string(result->detail.view()).c_str());
    EXPECT_EQ(result->error, wire::ErrorCode::BadValue);
    EXPECT_NE(result->detail.view().find(name), std::string_view::npos);
    EXPECT_EQ(result->detail.view().find(daemon.directory().string()), std::string_view::npos)
        << "a server folder went to the client";
  }
  daemon.Signal(SIGTERM);
  EXPECT_EQ(daemon.WaitForExit(5000), 0);
}

}  // namespace
}  // namespace hapfem::reliability
