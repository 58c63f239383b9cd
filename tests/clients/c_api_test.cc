// The C API (clients/c_api/include/hapfem/hapfem_client.h): bad arguments, a silent server and
// the real daemon (127.0.0.1 only), through the shared library.
#include <hapfem/hapfem_client.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "daemon_process.h"

namespace hapfem::client {
namespace {

using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;

TEST(CApiTest, BadArgumentsAreRefusedWithAnError) {
  hapfem_session* session = reinterpret_cast<hapfem_session*>(1);
  EXPECT_EQ(hapfem_open(nullptr, 100, &session), HAPFEM_E_ARGUMENT);
  EXPECT_EQ(session, nullptr);
  EXPECT_NE(std::string(hapfem_last_error()), "");
  hapfem_config config;
  hapfem_config_default(&config);
  config.role = 9;
  EXPECT_EQ(hapfem_open(&config, 100, &session), HAPFEM_E_ARGUMENT);
  EXPECT_EQ(hapfem_send_pose(nullptr, nullptr, nullptr, nullptr, nullptr), HAPFEM_E_ARGUMENT);
  hapfem_contact_model model;
  EXPECT_EQ(hapfem_get_contact_model(nullptr, &model), HAPFEM_E_ARGUMENT);
  EXPECT_EQ(hapfem_renderer_render(nullptr, nullptr, 0, nullptr), HAPFEM_E_ARGUMENT);
  hapfem_close(nullptr);  // allowed
  EXPECT_NE(std::string(hapfem_version()).find("protocol 1"), std::string::npos);
}

TEST(CApiTest, ASilentServerIsNoAnswerWithinTheTimeout) {
  uint16_t silent_port = 0;
  const int silent = server::testing::BindLoopbackUdp(&silent_port);
  ASSERT_GE(silent, 0);
  hapfem_config config;
  hapfem_config_default(&config);
  config.port = silent_port;
  hapfem_session* session = nullptr;
  EXPECT_EQ(hapfem_open(&config, 300, &session), HAPFEM_E_NO_ANSWER);
  EXPECT_EQ(session, nullptr);
  close(silent);
}

TEST(CApiTest, AViewerGetsTheMeshAFrameAndCommandResults) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  hapfem_config config;
  hapfem_config_default(&config);
  config.port = daemon.udp_port();
  config.role = HAPFEM_ROLE_VIEWER;
  config.vertex_frames_hz = 30;
  config.fetch_mesh = 1;
  hapfem_session* session = nullptr;
  ASSERT_EQ(hapfem_open(&config, 6000, &session), HAPFEM_OK) << hapfem_last_error();
  hapfem_status status;
  ASSERT_EQ(hapfem_get_status(session, &status), HAPFEM_OK);
  EXPECT_EQ(status.connected, 1);
  EXPECT_EQ(status.tick_rate_hz, 1000.0);
  hapfem_contact_model model;
  EXPECT_EQ(hapfem_get_contact_model(session, &model), HAPFEM_E_NONE_YET);

  size_t vertices = 0, triangles = 0;
  int result = HAPFEM_E_NONE_YET;
  for (int i = 0; i < 300 && result == HAPFEM_E_NONE_YET; ++i) {
    result = hapfem_get_mesh(session, nullptr, 0, nullptr, 0, &vertices, &triangles);
    if (result == HAPFEM_E_NONE_YET) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(result, HAPFEM_E_TOO_SMALL);  // the sizes, with no buffers
  EXPECT_EQ(vertices, status.vertex_count);
  EXPECT_EQ(triangles, status.triangle_count);
  std::vector<float> positions(3 * vertices);
  std::vector<uint32_t> indices(3 * triangles);
  EXPECT_EQ(hapfem_get_mesh(session, positions.data(), vertices, indices.data(), triangles,
                            &vertices, &triangles),
            HAPFEM_OK);
  uint32_t frame = 0;
  result = HAPFEM_E_NONE_YET;
  for (int i = 0; i < 300 && result == HAPFEM_E_NONE_YET; ++i) {
    result = hapfem_get_frame(session, positions.data(), vertices, &frame);
    if (result == HAPFEM_E_NONE_YET) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(result, HAPFEM_OK);
  EXPECT_GT(frame, 0u);
  EXPECT_EQ(hapfem_get_frame(session, positions.data(), vertices - 1, &frame), HAPFEM_E_TOO_SMALL);
  EXPECT_EQ(hapfem_command(session, HAPFEM_COMMAND_PAUSE, nullptr, 2000), HAPFEM_OK)
      << hapfem_last_error();
  EXPECT_EQ(hapfem_command(session, HAPFEM_COMMAND_RESUME, nullptr, 2000), HAPFEM_OK);
  EXPECT_EQ(hapfem_command(session, HAPFEM_COMMAND_LOAD_SCENE, "no_such_scene.toml", 2000),
            HAPFEM_E_REJECTED);
  EXPECT_NE(std::string(hapfem_last_error()).find("command refused"), std::string::npos)
      << hapfem_last_error();
  hapfem_close(session);
}

}  // namespace
}  // namespace hapfem::client
