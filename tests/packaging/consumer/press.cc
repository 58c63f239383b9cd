// A C++ program on the installed client library (hapfem::client): lowers a probe onto the body
// at 2 cm/s, for at most 4 s, until the server's contact force reaches 0.5 N. Exit 0 when at
// least 0.3 N was felt, 1 if not, 2 if no session. Usage: press_cxx PORT
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "clients/client.h"

int main(int argc, char** argv) {
  namespace wire = hapfem::wire;
  hapfem::client::ClientSettings settings;
  if (argc > 1) settings.port = static_cast<uint16_t>(std::atoi(argv[1]));
  settings.connection.client_name = "press_cxx";
  settings.connection.streams.emplace_back(wire::Stream::ContactModels, 1000.0f);
  hapfem::client::Client client(settings);
  if (!client.Connect()) {
    std::fprintf(stderr, "press_cxx: no session: %s\n",
                 hapfem::client::ToString(client.status().close_reason));
    return 2;
  }
  float z_m = 0.11f;  // 4 cm over the top face at rest (z = 0.05 m), 2 cm probe
  double felt_n = 0.0;
  auto next = std::chrono::steady_clock::now();
  for (int tick = 0; tick < 4000 && felt_n < 0.5; ++tick) {
    z_m -= 0.02f * 1e-3f;
    hapfem::protocol::ProbePose pose;
    pose.pose = wire::Pose(wire::Vec3(0.2f, 0.0f, z_m), wire::Quat(1, 0, 0, 0));
    pose.linear_velocity_m_per_s = wire::Vec3(0, 0, -0.02f);
    client.SendPose(pose);
    if (const auto sample = client.contact_model()) {
      const wire::Vec3& f = sample->model.force_n;
      felt_n = std::max(
          felt_n, std::sqrt(double(f.x()) * f.x() + double(f.y()) * f.y() + double(f.z()) * f.z()));
    }
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  }
  std::printf("press_cxx: probe at z = %.4f m, largest force %.3f N\n", z_m, felt_n);
  client.Close();
  return felt_n >= 0.3 ? 0 : 1;
}
