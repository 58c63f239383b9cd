// The client examples (C, Python) and tools against the real hapfemd on 127.0.0.1: each runs
// as its own process, bounded in time, and must exit 0 having felt a force or got its data.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "daemon_process.h"

namespace hapfem::client {
namespace {

using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;
using server::testing::RunProgram;

TEST(ExamplesTest, TheCExampleConnectsAndFeelsAForce) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  std::string output;
  const int status = RunProgram(HAPFEM_C_EXAMPLE, {"127.0.0.1", std::to_string(daemon.udp_port())},
                                30000, &output);
  EXPECT_EQ(status, 0) << output;
  EXPECT_NE(output.find("connected: 1000 Hz"), std::string::npos) << output;
  EXPECT_NE(output.find("largest"), std::string::npos) << output;
}

TEST(ExamplesTest, ThePythonExampleFeelsAForceAndGetsTheMeshAndAFrame) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  std::string output;
  const int status = RunProgram(
      "/usr/bin/env",
      {"PYTHONPATH=" HAPFEM_PYTHON_GENERATED ":" HAPFEM_PYTHON_CLIENT, "/usr/bin/python3",
       HAPFEM_PYTHON_CLIENT "/example.py", "--port", std::to_string(daemon.udp_port())},
      60000, &output);
  EXPECT_EQ(status, 0) << output;
  EXPECT_NE(output.find("haptic: connected, 1000 Hz"), std::string::npos) << output;
  EXPECT_NE(output.find("viewer: mesh of"), std::string::npos) << output;
}

// The load tester's short run passes its thresholds. They are loose enough for a shared 2-core
// VM (a 1 ms sleep can wake 4 ms late) and still catch a broken stream: no loss above 5 %, the
// p99 latency within 50 ms, half the frames complete, the run's ticks mostly run.
TEST(ExamplesTest, TheLoadTestersShortRunPassesItsThresholds) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  const std::string json = (daemon.directory() / "load.json").string();
  std::string output;
  const int status = RunProgram(HAPFEM_LOAD,
                                {"--port",
                                 std::to_string(daemon.udp_port()),
                                 "--http-port",
                                 std::to_string(daemon.http_port()),
                                 "--haptic",
                                 "2",
                                 "--viewers",
                                 "1",
                                 "--observers",
                                 "1",
                                 "--duration",
                                 "2",
                                 "--motion",
                                 "poke",
                                 "--centre",
                                 "0.3,0,0.07",
                                 "--depth",
                                 "0.006",
                                 "--json",
                                 json,
                                 "--max-loss",
                                 "0.05",
                                 "--max-latency-p99-ms",
                                 "50",
                                 "--min-frame-completeness",
                                 "0.5",
                                 "--max-missed-ticks",
                                 "0.5"},
                                30000, &output);
  EXPECT_EQ(status, 0) << output;
  EXPECT_NE(output.find("4 connected"), std::string::npos) << output;
  std::ifstream in(json);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"passed\": true"), std::string::npos) << text;
  EXPECT_NE(text.find("\"windows\": ["), std::string::npos);
}

TEST(ExamplesTest, TheLoadTesterExitsThreeWhenAThresholdIsMissed) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  std::string output;
  // No pose is answered within a nanosecond.
  const int status = RunProgram(HAPFEM_LOAD,
                                {"--port", std::to_string(daemon.udp_port()), "--http-port", "0",
                                 "--duration", "0.5", "--max-latency-p99-ms", "0.000001"},
                                30000, &output);
  EXPECT_EQ(status, 3) << output;
  EXPECT_NE(output.find("THRESHOLD NOT MET: pose->force latency p99"), std::string::npos) << output;
}

// The device bridge with its simulated Touch: the scripted hand pokes the beam, the device
// feels it, and the rendering does no net work on the device (passive).
TEST(ExamplesTest, TheDeviceBridgeTouchesTheBeamAndFeelsAForce) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  const std::string json = (daemon.directory() / "device.json").string();
  std::string output;
  const int status = RunProgram(HAPFEM_DEVICE,
                                {"--port", std::to_string(daemon.udp_port()), "--duration", "3",
                                 "--expect-force", "0.3", "--json", json},
                                30000, &output);
  EXPECT_EQ(status, 0) << output;
  std::ifstream in(json);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = text.find("\"work_j\": ");
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_LE(std::stod(text.substr(at + 10)), 1e-6) << text;  // passive: 1 uJ of rounding
}

TEST(ExamplesTest, TheLoadTesterRefusesAnAddressThatIsNotLoopback) {
  std::string output;
  const int status =
      RunProgram(HAPFEM_LOAD, {"--host", "192.0.2.1", "--duration", "0.1"}, 10000, &output);
  EXPECT_EQ(status, 2) << output;
  EXPECT_NE(output.find("loopback only"), std::string::npos) << output;
}

}  // namespace
}  // namespace hapfem::client
