// hapfem-device: the haptic device bridge (docs/CLIENTS.md). A servo loop at 1 kHz or more
// renders hapfemd's contact models on a device, loaded as a device plugin by name
// (hapfem/hapfem_device_plugin.h): the simulated sim-touch and sim-omega (a point mass held by a
// scripted hand) run anywhere.
//   hapfem-device --port 47600 --device sim-touch --motion poke --centre 0.1,0,0.08 --depth 0.03
// Exit status: 0 it ran (and felt --expect-force if given), 1 it felt less, 2 bad flags, no
// device or no session, 3 the device went away during the run.

#include <cstdio>
#include <fstream>
#include <mutex>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "clients/device/device_config.h"
#include "clients/device/plugin_device.h"
#include "clients/device_bridge.h"
#include "clients/probe_motion.h"
#include "clients/statistics.h"

int main(int argc, char** argv) {
  using namespace hapfem::client;
  std::string host = "127.0.0.1", device_name = "touch", centre, json_path, record_path,
              device_config;
  uint16_t port = 47600;
  BridgeSettings bridge;
  MotionSettings hand = DeviceHandPoke();
  bool zero_order_hold = false;
  double expect_force_n = 0.0;
  CLI::App app{"hapfem-device: renders hapfemd's contact models on a haptic device"};
  app.add_option("--host", host, "server (default 127.0.0.1)");
  app.add_option("--port", port, "server UDP port (default 47600)");
  app.add_option("--device", device_name,
                 "the device plugin, NAME[:OPTIONS] (libhapfem-device-NAME.so): sim-touch "
                 "(3.3 N, 400 N/m), sim-omega (12 N, 5000 N/m); touch and omega are their "
                 "short names");
  app.add_option("--device-config", device_config,
                 "the device's workspace in the scene and its clutch button (TOML, "
                 "docs/CLIENTS.md); by default the device's frame is the world's");
  app.add_option("--servo-rate", bridge.servo_rate_hz, "servo loop rate, Hz (1000)")
      ->check(CLI::Range(100.0, 10000.0));
  app.add_option("--pose-rate", bridge.pose_rate_hz, "poses sent, Hz (1000)")
      ->check(CLI::Range(1.0, 10000.0));
  app.add_option("--duration", bridge.duration_s, "seconds (default 5, at most 3600)")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--motion", hand.kind, "the hand's script: static, poke, circle, walk, replay");
  app.add_option("--centre", centre, "x,y,z of the hand's script, m (0.1,0,0.08)");
  app.add_option("--depth", hand.depth_m, "how far below the centre the hand goes, m (0.03)");
  app.add_option("--radius", hand.radius_m, "circle / walk radius, m");
  app.add_option("--period", hand.period_s, "poke / circle period, s (3)");
  app.add_option("--replay", hand.replay_file, "pose file for --motion replay");
  app.add_flag("--zero-order-hold", zero_order_hold, "render the force alone, not F + K dx");
  bool no_passivity = false;
  app.add_flag("--no-passivity", no_passivity,
               "render the model without the time-domain passivity controller (docs/HAPTICS.md)");
  std::string key_file;
  app.add_option("--key-file", key_file,
                 "the server's pre-shared key (security.key_file): the sealed mode");
  bool no_reconnect = false;
  app.add_flag("--no-reconnect", no_reconnect,
               "end with the session instead of starting over (the default: a new handshake "
               "after 500 ms of silence or a lost session, e.g. a server restart)");
  app.add_option("--expect-force", expect_force_n, "exit 1 unless a force this large was felt, N");
  app.add_option("--json", json_path, "write the figures as JSON here");
  app.add_option("--record-poses", record_path,
                 "write the device's poses here (a pose file for hapfem-load --motion replay)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (!centre.empty()) {
    const std::optional<Eigen::Vector3d> point = ParsePoint(centre);
    if (!point) {
      std::fprintf(stderr, "hapfem-device: --centre %s: must be x,y,z in metres\n", centre.c_str());
      return 2;
    }
    hand.centre_m = *point;
  }
  // NAME[:OPTIONS]; the simulated devices also by their short names, and told the servo rate.
  const size_t colon = device_name.find(':');
  std::string plugin = device_name.substr(0, colon);
  std::string options = colon == std::string::npos ? "" : device_name.substr(colon + 1);
  if (plugin == "touch" || plugin == "omega") plugin = "sim-" + plugin;
  if (plugin.rfind("sim-", 0) == 0 && options.empty())
    options = "rate=" + std::to_string(bridge.servo_rate_hz);
  bridge.renderer.use_stiffness = !zero_order_hold;
  bridge.renderer.passivity_control = !no_passivity;

  try {
    ProbeMotion script(hand);
    const WorkspaceMapping mapping =
        device_config.empty() ? WorkspaceMapping() : LoadDeviceConfig(device_config);
    PluginDevice plugin_device(plugin, options);
    MappedDevice device(&plugin_device, mapping);
    bridge.grasp_button = mapping.grasp_button;
    const DeviceInfo device_info = device.info();
    if (!device_config.empty()) {
      const Eigen::AngleAxisd turn(mapping.rotation);
      const auto button = [](int b) { return b < 0 ? "none" : "button " + std::to_string(b); };
      const std::string clutch = button(mapping.clutch_button),
                        grasp = button(mapping.grasp_button);
      std::printf(
          "workspace (%s): scale %g, offset %g,%g,%g m, turned %g deg about %g,%g,%g, force "
          "scale %g, clutch %s, grasp %s\n",
          device_config.c_str(), mapping.scale, mapping.offset_m.x(), mapping.offset_m.y(),
          mapping.offset_m.z(), turn.angle() * 180.0 / std::numbers::pi, turn.axis().x(),
          turn.axis().y(), turn.axis().z(), mapping.force_scale, clutch.c_str(), grasp.c_str());
    }
    // A simulated device's hand follows the script in the world: it aims at the device point
    // that maps there.
    const bool simulated = plugin_device.SimulateHand(device.ToDevice(script.At(0.0)));
    ClientSettings cs;
    cs.host = host;
    cs.port = port;
    cs.connection.client_name = "hapfem-device (" + device_info.name + ")";
    cs.reconnect.enabled = !no_reconnect;
    if (std::string error; !UseKeyFile(key_file, &cs.connection.key, &error)) {
      std::fprintf(stderr, "hapfem-device: --key-file %s\n", error.c_str());
      return 2;
    }
    cs.connection.device_limits =
        hapfem::wire::DeviceLimits(static_cast<float>(device_info.max_force_n),
                                   static_cast<float>(device_info.max_stiffness_n_per_m),
                                   static_cast<float>(device_info.max_damping_n_s_per_m));
    std::mutex latency_mutex;
    std::vector<double> latencies_ms;
    cs.events.on_pose_answered = [&](uint32_t, int64_t ns) {
      std::lock_guard lock(latency_mutex);
      latencies_ms.push_back(ns * 1e-6);
    };
    Client client(cs);
    if (!client.Connect()) {
      std::fprintf(stderr, "hapfem-device: no session with %s:%u: %s\n", host.c_str(), port,
                   ToString(client.status().close_reason));
      return 2;
    }
    // The poses the servo loop sends, kept in memory reserved before the loop starts.
    std::vector<std::pair<double, Eigen::Vector3d>> poses;
    if (!record_path.empty())
      poses.reserve(static_cast<size_t>(bridge.duration_s * bridge.servo_rate_hz) + 1);
    const BridgeResult r = RunBridge(&device, &client, bridge, [&](double t) {
      if (simulated) plugin_device.SimulateHand(device.ToDevice(script.At(t)));
      if (!record_path.empty() && poses.size() < poses.capacity())
        poses.emplace_back(t, device.last_state().position_m);
    });
    const ClientStatus status = client.status();
    client.Close();
    std::vector<double> l;
    {
      std::lock_guard lock(latency_mutex);
      l = latencies_ms;
    }
    const double p50 = Percentile(&l, 0.5), p99 = Percentile(&l, 0.99);
    const auto& contact =
        status.counters.channels[static_cast<size_t>(hapfem::wire::Channel::Contact)];
    std::printf("hapfem-device: %s, %.0f Hz servo, %s for %.1f s\n", device_info.name.c_str(),
                bridge.servo_rate_hz, hand.kind.c_str(), bridge.duration_s);
    std::printf(
        "servo: %llu ticks, %llu late; %llu poses sent, %llu models rendered (%llu lost in the "
        "last session); %llu reconnects\n",
        static_cast<unsigned long long>(r.servo_ticks),
        static_cast<unsigned long long>(r.late_ticks),
        static_cast<unsigned long long>(r.poses_sent),
        static_cast<unsigned long long>(r.models_used),
        static_cast<unsigned long long>(contact.lost),
        static_cast<unsigned long long>(status.reconnects));
    // The verdict follows from the sign of the work the rendered force did on the device, in
    // its own frame: a simulated device's own count, else the servo loop's (each force times
    // the move it held for; in the world, so times force_scale / scale).
    const double work_j =
        plugin_device.work_j().value_or(r.measured_work_j * mapping.force_scale / mapping.scale);
    const bool passive = work_j <= 0.0;
    std::printf("force: largest %.3f N; work on the device %+.6f J: %s\n", r.max_force_n, work_j,
                passive ? "passive (no net energy put into the hand)"
                        : "ACTIVE (the rendered force put net energy into the hand)");
    std::printf("passivity controller: %s, %.6f J dissipated\n", no_passivity ? "off" : "on",
                r.dissipated_j);
    if (mapping.grasp_button >= 0)
      std::printf("grasp (button %d): %llu models held the surface\n", mapping.grasp_button,
                  static_cast<unsigned long long>(r.grasped_models));
    std::printf("pose -> model latency: p50 %.3f ms, p99 %.3f ms; round trip %.3f ms\n", p50, p99,
                status.smoothed_rtt_ns * 1e-6);
    if (!r.device_error.empty()) {
      std::fprintf(stderr, "hapfem-device: the device went away after %llu ticks: %s\n",
                   static_cast<unsigned long long>(r.servo_ticks), r.device_error.c_str());
      return 3;
    }
    if (!json_path.empty()) {
      const nlohmann::json figures = {{"device", device_info.name},
                                      {"servo_ticks", r.servo_ticks},
                                      {"late_ticks", r.late_ticks},
                                      {"poses_sent", r.poses_sent},
                                      {"models_used", r.models_used},
                                      {"grasped_models", r.grasped_models},
                                      {"max_force_n", r.max_force_n},
                                      {"work_j", work_j},
                                      {"passive", passive},
                                      {"passivity_control", !no_passivity},
                                      {"dissipated_j", r.dissipated_j},
                                      {"latency_p50_ms", p50},
                                      {"latency_p99_ms", p99}};
      std::ofstream(json_path) << figures.dump(2, ' ', false,
                                               nlohmann::json::error_handler_t::replace)
                               << "\n";
    }
    if (!record_path.empty()) {
      std::ofstream out(record_path);
      out << "# hapfem-device " << device_info.name
          << ": t_s x_m y_m z_m, one line per servo tick\n";
      out.precision(9);
      for (const auto& [t, p] : poses)
        out << t << ' ' << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
      if (!out) {
        std::fprintf(stderr, "hapfem-device: %s: cannot be written\n", record_path.c_str());
        return 2;
      }
    }
    if (r.max_force_n < expect_force_n) {
      std::printf("hapfem-device: felt %.3f N, less than --expect-force %.3f N\n", r.max_force_n,
                  expect_force_n);
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hapfem-device: %s\n", e.what());
    return 2;
  }
  return 0;
}
