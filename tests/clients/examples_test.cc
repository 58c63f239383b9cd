// The client examples (C, Python) and tools against the real hapfemd on 127.0.0.1: each runs
// as its own process, bounded in time, and must exit 0 having felt a force or got its data.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace hapfem::client
