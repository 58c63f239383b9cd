// Issue 9's lifetimes (docs/RELIABILITY.md), against the real hapfemd on 127.0.0.1:
// - the server killed (SIGKILL) or stopped (SIGTERM) under a haptic client pressing into the
//   beam through the device bridge, and started again on the same port: the force at the
//   device reaches zero within the renderer's hold (the model's validity) and ramp, the
//   client (ReconnectSettings) is back within a second of the new server being up, and its
//   force comes back through the arming ramp;
// - a device client (hapfem-device) killed mid-stream: its probe slot is freed by the session
//   timeout and another client gets it.
// Every wait is bounded.
#include <signal.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "clients/client.h"
#include "clients/device_bridge.h"
#include "clients/server_metrics.h"
#include "clients/simulated_device.h"
#include "daemon_process.h"
#include "short_sessions.h"
#include "spawned_device.h"

namespace hapfem::reliability {
namespace {

using client::Client;
using client::ClientSettings;
using client::ConnectionState;
using client::NowNs;
using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;

// The simulated Touch, with every commanded force kept (memory reserved up front).
class RecordingDevice final : public client::HapticDevice {
 public:
  RecordingDevice(client::SimulatedDevice* device, size_t capacity) : device_(device) {
    forces_.reserve(capacity);
  }
  client::DeviceInfo info() const override { return device_->info(); }
  client::DeviceState Read() override { return device_->Read(); }
  void Command(const Eigen::Vector3d& force_n) override {
    device_->Command(force_n);
    if (forces_.size() < forces_.capacity()) forces_.push_back({NowNs(), force_n.norm()});
  }
  struct Sample {
    int64_t t_ns;
    double force_n;
  };
  const std::vector<Sample>& forces() const { return forces_; }

 private:
  client::SimulatedDevice* device_;
  std::vector<Sample> forces_;
};

struct RestartCase {
  const char* name;
  int signal;
};

class ServerRestartTest : public ::testing::TestWithParam<RestartCase> {};

TEST_P(ServerRestartTest, TheForceRampsToZeroAndTheClientIsBackWithinASecond) {
  const RestartCase& c = GetParam();
  auto first = std::make_unique<DaemonProcess>(DaemonConfigText(kShortSessions));
  ASSERT_TRUE(first->running());
  const uint16_t port = first->udp_port();

  ClientSettings settings;
  settings.port = port;
  settings.connection.client_name = "restart-test";
  settings.reconnect.enabled = true;
  Client client(settings);
  ASSERT_TRUE(client.Connect(3000));
  const uint64_t first_session = client.status().welcome->session_id;

  // The hand: pressing 1 cm into the beam until 3 s, away until 3.5 s, pressing again to 5 s.
  const Eigen::Vector3d press(0.35, 0.0, 0.05), away(0.35, 0.0, 0.15);
  client::SimulatedDevice device({}, away);
  RecordingDevice recorded(&device, 6000);
  client::BridgeSettings bridge;
  bridge.duration_s = 5.0;
  const int64_t start_ns = NowNs();
  std::thread servo([&] {
    client::RunBridge(&recorded, &client, bridge, [&](double t) {
      device.set_hand_target(t < 0.3 || (t >= 3.0 && t < 3.5) ? away : press);
    });
  });

  // At 1.5 s the server goes, and a new one starts on the same port.
  std::this_thread::sleep_until(
      std::chrono::steady_clock::time_point(std::chrono::nanoseconds(start_ns + 1'500'000'000)));
  const int64_t signal_ns = NowNs();
  first->Signal(c.signal);
  const int exit_status = first->WaitForExit(3000);
  first.reset();
  DaemonProcess second(DaemonConfigText(kShortSessions), DaemonProcess::Start::kExpectRunning,
                       port);
  const int64_t ready_ns = NowNs();
  int64_t back_ns = 0;
  for (int i = 0; i < 600 && back_ns == 0; ++i) {
    const client::ClientStatus s = client.status();
    if (s.state == ConnectionState::kConnected && s.welcome->session_id != first_session)
      back_ns = NowNs();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  servo.join();
  const client::ClientStatus status = client.status();

  // The device's force: the servo ticks from the signal to the first zero, the largest in the
  // last 0.3 s (the second press).
  const auto& f = recorded.forces();
  size_t at_signal = 0;
  while (at_signal < f.size() && f[at_signal].t_ns < signal_ns) ++at_signal;
  ASSERT_LT(at_signal, f.size());
  const double force_at_signal = at_signal > 0 ? f[at_signal - 1].force_n : 0.0;
  size_t zero = at_signal;
  while (zero < f.size() && f[zero].force_n > 0.0) ++zero;
  ASSERT_LT(zero, f.size()) << "the force never reached zero";
  double second_press = 0;
  for (const auto& sample : f)
    if (sample.t_ns > start_ns + 4'700'000'000)
      second_press = std::max(second_press, sample.force_n);
  const std::string m = client::HttpGet("127.0.0.1", second.http_port(), "/metrics");
  // The renderer's hold is the last model's validity (probe.model_valid_for_ms: 5 ms, 5 servo
  // ticks), the model may be a tick or two in flight at the signal, then the ramp (50 servo
  // ticks). SIGTERM: the server's own ramp of 50 ticks comes first, and the renderer follows it.
  const int64_t stated_ticks = 5 + 2 + bridge.renderer.ramp_ticks + (c.signal == SIGTERM ? 50 : 0);
  std::printf(
      "%s: exit status %d; the device's force %.3f N at the signal, zero %zu servo ticks later "
      "(stated %lld); the new server up %.0f ms after the signal, the client back %.1f ms after "
      "that (%llu reconnects); the second press %.3f N; sessions on the new server %.0f\n",
      c.name, exit_status, force_at_signal, zero - at_signal, static_cast<long long>(stated_ticks),
      (ready_ns - signal_ns) * 1e-6, back_ns > 0 ? (back_ns - ready_ns) * 1e-6 : -1.0,
      static_cast<unsigned long long>(status.reconnects), second_press,
      client::MetricValue(m, "hapfem_sessions"));

  EXPECT_EQ(exit_status, c.signal == SIGKILL ? 128 + SIGKILL : 0);
  EXPECT_GT(force_at_signal, 0.5);
  EXPECT_LE(static_cast<int64_t>(zero - at_signal), stated_ticks);
  ASSERT_GT(back_ns, 0) << "the client did not come back";
  EXPECT_LT(back_ns - ready_ns, 1'000'000'000);
  EXPECT_EQ(client::MetricValue(m, "hapfem_sessions"), 1.0);
  EXPECT_GT(second_press, 0.5) << [&] {  // armed again after the hand left, and pressing
    const auto model = client.contact_model();
    const auto& contact = status.counters.channels[static_cast<size_t>(wire::Channel::Contact)];
    std::string timeline = "the last session: " + std::to_string(status.counters.poses_sent) +
                           " poses sent, " + std::to_string(contact.received) +
                           " contact models received, the newest's flags " +
                           std::to_string(model ? model->model.flags : 0u) + " and force " +
                           std::to_string(model ? model->model.force_n.z() : 0.0f) + "; " +
                           client::HttpGet("127.0.0.1", second.http_port(), "/metrics") +
                           "\nthe device's force every 100 ms:";
    for (size_t i = 0; i < f.size(); i += 100)
      timeline += " " + std::to_string((f[i].t_ns - start_ns) / 100'000'000) + ":" +
                  std::to_string(f[i].force_n).substr(0, 5);
    return timeline;
  }();
}

INSTANTIATE_TEST_SUITE_P(Signals, ServerRestartTest,
                         ::testing::Values(RestartCase{"SIGKILL and restart", SIGKILL},
                                           RestartCase{"SIGTERM and restart", SIGTERM}),
                         [](const auto& param_info) {
                           return std::string(param_info.param.signal == SIGKILL ? "Killed"
                                                                                 : "Stopped");
                         });

TEST(ClientKilledTest, TheProbeSlotIsFreedByTheTimeoutAndAnotherClientGetsIt) {
  DaemonProcess daemon(DaemonConfigText(std::string(kShortSessions) + "max_haptic_sessions = 1\n"));
  ASSERT_TRUE(daemon.running());
  SpawnedDevice device(daemon.udp_port(), {"--duration", "30", "--motion", "static"});
  ASSERT_TRUE(device.running());
  // Wait until its poses flow (bounded: 10 s).
  double poses = 0;
  for (int i = 0; i < 100 && poses < 200; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const std::string m = client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics");
    poses = client::MetricValue(m, "hapfem_datagrams_applied_total");
  }
  ASSERT_GE(poses, 200.0);
  device.Kill();
  const int64_t kill_ns = NowNs();

  ClientSettings settings;
  settings.port = daemon.udp_port();
  settings.connection.client_name = "the next device";
  settings.reconnect.enabled = true;  // retries the RoleUnavailable every 250 ms
  Client next(settings);
  next.Connect(0);
  int64_t in_ns = 0;
  for (int i = 0; i < 1000 && in_ns == 0; ++i) {
    if (next.status().state == ConnectionState::kConnected) in_ns = NowNs();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const std::string m = client::HttpGet("127.0.0.1", daemon.http_port(), "/metrics");
  const double timed_out = client::MetricValue(m, "hapfem_sessions_timed_out_total");
  std::printf(
      "client killed: the next client got the probe %.0f ms after the kill (sessions drop after "
      "1,000 ms of silence; %llu handshakes refused meanwhile); sessions timed out %.0f\n",
      in_ns > 0 ? (in_ns - kill_ns) * 1e-6 : -1.0,
      static_cast<unsigned long long>(next.status().reconnects), timed_out);
  ASSERT_GT(in_ns, 0);
  EXPECT_EQ(timed_out, 1.0);
  // The timeout, the housekeeping pass that notices it, and one retry of 250 ms.
  EXPECT_LT(in_ns - kill_ns, 1'000'000'000LL + 250'000'000LL + 250'000'000LL);
}

}  // namespace
}  // namespace hapfem::reliability
