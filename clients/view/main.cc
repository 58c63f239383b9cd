// hapfem-view: the VR-side client as a desktop viewer (docs/CLIENTS.md). Shows the deformed
// surface live, the probes' proxies, and rates and latency on screen; the keyboard moves a
// probe of its own (--probe). --screenshot renders headless (under xvfb-run) and writes a PNG.
//   hapfem-view --port 47600 --probe
//   xvfb-run -a hapfem-view --port 47600 --screenshot beam.png --frames 30 [--probe-at x,y,z]
// Exit status: 0 done, 1 no mesh / frame / contact in time, 2 bad flags, no display or session.

#include <GLFW/glfw3.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "clients/client.h"
#include "clients/probe_motion.h"
#include "clients/view/png_file.h"
#include "clients/view/scene_view.h"
#include "clients/wire_eigen.h"

namespace {

using namespace hapfem::client;
namespace wire = hapfem::wire;
namespace protocol = hapfem::protocol;

struct Options {
  std::string host = "127.0.0.1";
  uint16_t port = 47600;
  std::string key_file;  // the sealed mode
  std::string screenshot;
  int frames = 30;
  int width = 960, height = 640;
  bool probe = false;
  std::string probe_at;
  double probe_radius_m = 0;  // 0: the tool's radius from the server's Welcome
  double timeout_s = 10.0;
  double frame_rate_hz = 60.0;
  bool fem_surface = false;  // the FEM's surface even when the scene has a visual one
};

// Mouse: drag to orbit, wheel to zoom.
struct Input {
  ViewCamera* camera = nullptr;
  bool dragging = false;
  double last_x = 0, last_y = 0;
};

std::string Format(const char* format, auto... values) {
  char line[256];
  std::snprintf(line, sizeof line, format, values...);
  return line;
}

int Run(const Options& o) {
  const bool headless = !o.screenshot.empty();
  std::optional<Eigen::Vector3d> probe_position;
  if (!o.probe_at.empty()) {
    probe_position = ParsePoint(o.probe_at);
    if (!probe_position) {
      std::fprintf(stderr, "hapfem-view: --probe-at %s: must be x,y,z in metres\n",
                   o.probe_at.c_str());
      return 2;
    }
  }
  ClientSettings vs;
  vs.host = o.host;
  vs.port = o.port;
  vs.connection.role = wire::Role::Viewer;
  vs.connection.client_name = "hapfem-view";
  if (std::string error; !UseKeyFile(o.key_file, &vs.connection.key, &error)) {
    std::fprintf(stderr, "hapfem-view: --key-file %s\n", error.c_str());
    return 2;
  }
  vs.connection.fetch_mesh = true;
  vs.connection.streams = {
      wire::StreamRate(wire::Stream::VertexFrames, static_cast<float>(o.frame_rate_hz)),
      wire::StreamRate(wire::Stream::ProxyStates, static_cast<float>(o.frame_rate_hz)),
      wire::StreamRate(wire::Stream::Stats, 5.0f)};
  Client viewer(vs);
  if (!viewer.Connect()) {
    std::fprintf(stderr, "hapfem-view: no session with %s:%u: %s\n", o.host.c_str(), o.port,
                 ToString(viewer.status().close_reason));
    return 2;
  }
  const ClientStatus connected = viewer.status();
  // The tool the server simulates, and its up (an older server's Welcome says neither).
  const protocol::Welcome& welcome = *connected.welcome;
  const double probe_radius_m = o.probe_radius_m > 0 ? o.probe_radius_m
                                : welcome.tool       ? welcome.tool->radius_m
                                                     : 0.02;
  const Eigen::Vector3d up = welcome.up ? FromWire(*welcome.up) : Eigen::Vector3d::UnitZ();
  std::unique_ptr<Client> prober;
  // A probe held at a point comes down to it from 5 cm above at 5 cm/s: from outside the body,
  // so that its force is armed (docs/HAPTICS.md) before it touches.
  const std::optional<Eigen::Vector3d> probe_target = probe_position;
  if (probe_position) *probe_position += 0.05 * up;
  if (o.probe || probe_position) {
    ClientSettings ps = vs;
    ps.connection.role = wire::Role::Haptic;
    ps.connection.client_name = "hapfem-view probe";
    ps.connection.fetch_mesh = false;
    ps.connection.streams = {};
    prober = std::make_unique<Client>(ps);
    if (!prober->Connect()) {
      std::fprintf(stderr, "hapfem-view: no probe session: %s\n",
                   ToString(prober->status().close_reason));
      return 2;
    }
    if (!probe_position) {  // above the middle of the body (along up)
      const wire::Bounds& b = welcome.object.rest_bounds;
      const Eigen::Vector3d lo = FromWire(b.min_m()), hi = FromWire(b.max_m());
      const double half_height = 0.5 * (hi - lo).cwiseProduct(up).cwiseAbs().sum();
      probe_position = 0.5 * (lo + hi) + (half_height + 2 * probe_radius_m) * up;
    }
  }
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(o.timeout_s);
  std::optional<SurfaceMesh> mesh;
  while (!(mesh = viewer.mesh()) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  if (!mesh) {
    std::fprintf(stderr, "hapfem-view: no mesh within %.0f s\n", o.timeout_s);
    return 1;
  }

  if (!glfwInit()) {
    std::fprintf(stderr,
                 "hapfem-view: no display (GLFW could not start; headless: run under "
                 "xvfb-run -a)\n");
    return 2;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 2);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 1);
  GLFWwindow* window = glfwCreateWindow(o.width, o.height, "hapfem-view", nullptr, nullptr);
  if (window == nullptr) {
    std::fprintf(stderr, "hapfem-view: no OpenGL 2.1 window\n");
    glfwTerminate();
    return 2;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(headless ? 0 : 1);
  ViewCamera camera = ViewCamera::Fit(connected.welcome->object.rest_bounds);
  Input input{&camera};
  glfwSetWindowUserPointer(window, &input);
  glfwSetMouseButtonCallback(window, [](GLFWwindow* w, int button, int action, int) {
    auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
    if (button == GLFW_MOUSE_BUTTON_LEFT) in->dragging = action == GLFW_PRESS;
    glfwGetCursorPos(w, &in->last_x, &in->last_y);
  });
  glfwSetCursorPosCallback(window, [](GLFWwindow* w, double x, double y) {
    auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
    if (in->dragging) {
      in->camera->yaw_rad -= 0.01 * (x - in->last_x);
      in->camera->pitch_rad =
          std::clamp(in->camera->pitch_rad + 0.01 * (y - in->last_y), -1.5, 1.5);
    }
    in->last_x = x;
    in->last_y = y;
  });
  glfwSetScrollCallback(window, [](GLFWwindow* w, double, double dy) {
    auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
    in->camera->distance_m *= std::pow(0.9, dy);
  });

  SceneView view(*mesh, o.fem_surface);
  std::vector<float> positions;
  std::optional<uint32_t> shown_frame;
  std::vector<double> frame_times;  // seconds, the last second's frames
  int rendered_after_ready = 0, exit_status = 0;
  std::chrono::steady_clock::time_point first_ready;
  auto last = std::chrono::steady_clock::now();
  const auto started = last;
  while (!glfwWindowShouldClose(window)) {
    glfwPollEvents();
    const auto now = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    const double t = std::chrono::duration<double>(now - started).count();
    if (prober) {
      const double above_m = probe_target ? (*probe_position - *probe_target).dot(up) : 0.0;
      if (above_m > 0) *probe_position -= std::min(above_m, 0.05 * dt) * up;
      if (!headless) {  // W/S: y, A/D: x, Q/E: z, 5 cm/s
        const auto key = [&](int k) { return glfwGetKey(window, k) == GLFW_PRESS ? 1.0 : 0.0; };
        *probe_position +=
            0.05 * dt *
            Eigen::Vector3d(key(GLFW_KEY_D) - key(GLFW_KEY_A), key(GLFW_KEY_W) - key(GLFW_KEY_S),
                            key(GLFW_KEY_E) - key(GLFW_KEY_Q));
      }
      protocol::ProbePose pose;
      pose.pose = wire::Pose(wire::Vec3(static_cast<float>(probe_position->x()),
                                        static_cast<float>(probe_position->y()),
                                        static_cast<float>(probe_position->z())),
                             wire::Quat(1, 0, 0, 0));
      prober->SendPose(pose);
    }
    if (!headless && glfwGetKey(window, GLFW_KEY_ESCAPE) == GLFW_PRESS) break;
    if (!headless && glfwGetKey(window, GLFW_KEY_R) == GLFW_PRESS)
      viewer.SendCommand(wire::CommandKind::Reset);
    if (const std::optional<FrameStamp> frame = viewer.CopyFrame(&positions);
        frame && frame->frame_id != shown_frame) {
      shown_frame = frame->frame_id;
      view.SetPositions(positions);
      frame_times.push_back(t);
    }
    while (!frame_times.empty() && frame_times.front() < t - 1.0)
      frame_times.erase(frame_times.begin());

    std::vector<ProxyDraw> proxies;
    for (const protocol::ProxyState& p : viewer.proxy_states())
      proxies.push_back({FromWire(p.pose.position_m()), probe_radius_m, p.in_contact});
    const ClientStatus st = viewer.status();
    std::vector<std::string> text = {
        view.drawing_visual()
            ? Format("HAPFEMD %.0f HZ  VISUAL SURFACE %u VERTICES  %u TRIANGLES  FRAMES OF %u",
                     st.welcome->tick_rate_hz, st.welcome->object.visual_vertex_count,
                     st.welcome->object.visual_triangle_count, st.welcome->object.vertex_count)
            : Format("HAPFEMD %.0f HZ  SURFACE %u VERTICES  %zu TRIANGLES",
                     st.welcome->tick_rate_hz, st.welcome->object.vertex_count,
                     view.triangle_count()),
        Format("FRAMES %.0f HZ  FRAME %u  RTT %.2f MS", static_cast<double>(frame_times.size()),
               shown_frame.value_or(0), st.smoothed_rtt_ns * 1e-6)};
    if (const std::optional<protocol::Stats> s = viewer.stats())
      text.push_back(Format("STEP P50 %.3f MS  P99 %.3f MS  MISSED %llu", s->step_ms_median,
                            s->step_ms_p99, static_cast<unsigned long long>(s->ticks_missed)));
    bool probe_in_contact = false;
    if (prober) {
      std::string line = Format("PROBE (%.3f, %.3f, %.3f) M", probe_position->x(),
                                probe_position->y(), probe_position->z());
      if (const std::optional<ContactSample> m = prober->contact_model()) {
        const wire::Vec3& f = m->model.force_n;
        line += Format("  FORCE %.2f N", std::sqrt(f.x() * f.x() + f.y() * f.y() + f.z() * f.z()));
        probe_in_contact =
            (m->model.flags & static_cast<uint32_t>(wire::ContactFlags::InContact)) != 0;
      }
      text.push_back(line);
    }
    if (!headless) text.push_back("DRAG: TURN  WHEEL: ZOOM  WASD QE: PROBE  R: RESET  ESC: QUIT");

    int width, height;
    glfwGetFramebufferSize(window, &width, &height);
    view.Draw(width, height, camera, proxies, text);

    if (headless) {
      const bool arrived = !probe_target || (*probe_position - *probe_target).dot(up) <= 0;
      const bool ready = shown_frame && (!prober || (probe_in_contact && arrived));
      if (ready && ++rendered_after_ready == 1) first_ready = std::chrono::steady_clock::now();
      if (rendered_after_ready >= o.frames || std::chrono::steady_clock::now() > deadline) {
        if (rendered_after_ready < o.frames) {
          std::fprintf(
              stderr, "hapfem-view: %s within %.0f s; the screenshot shows what there was\n",
              shown_frame ? "the probe did not touch the body" : "no vertex frame", o.timeout_s);
          exit_status = 1;
        }
        std::vector<uint8_t> rgb(static_cast<size_t>(3) * width * height), flipped(rgb.size());
        glPixelStorei(GL_PACK_ALIGNMENT, 1);
        glReadBuffer(GL_BACK);
        glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, rgb.data());
        for (int y = 0; y < height; ++y)  // OpenGL's rows are bottom first
          std::copy_n(rgb.begin() + static_cast<size_t>(3) * width * (height - 1 - y), 3 * width,
                      flipped.begin() + static_cast<size_t>(3) * width * y);
        std::string error;
        if (!WritePng(o.screenshot, width, height, flipped, &error)) {
          std::fprintf(stderr, "hapfem-view: %s\n", error.c_str());
          exit_status = 2;
        } else {
          // What a display here keeps up with: frames drawn per second since the first ready one
          // (at most --frame-rate: headless, it waits a frame's time between draws), and new
          // vertex frames shown in the last second.
          const double drawing_s =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - first_ready).count();
          std::printf(
              "hapfem-view: wrote %s (%d x %d), frame %u%s; the %s surface, %zu "
              "triangles; drew %.1f frames/s, showed %zu new vertex frames/s\n",
              o.screenshot.c_str(), width, height, shown_frame.value_or(0),
              probe_in_contact ? ", probe in contact" : "",
              view.drawing_visual() ? "visual" : "FEM", view.triangle_count(),
              drawing_s > 0 ? (rendered_after_ready - 1) / drawing_s : 0.0, frame_times.size());
        }
        break;
      }
      std::this_thread::sleep_for(
          std::chrono::milliseconds(static_cast<int>(1000 / o.frame_rate_hz)));
    }
    glfwSwapBuffers(window);
  }
  glfwDestroyWindow(window);
  glfwTerminate();
  return exit_status;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"hapfem-view: the deformed surface live, with the probes (docs/CLIENTS.md)"};
  app.add_option("--host", o.host, "server (default 127.0.0.1)");
  app.add_option("--port", o.port, "server UDP port (default 47600)");
  app.add_option("--key-file", o.key_file,
                 "the server's pre-shared key (security.key_file): the sealed mode");
  app.add_option("--screenshot", o.screenshot, "render headless and write this PNG");
  app.add_option("--frames", o.frames, "frames rendered before the screenshot (30)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--width", o.width, "window width, px (960)")->check(CLI::Range(64, 8192));
  app.add_option("--height", o.height, "window height, px (640)")->check(CLI::Range(64, 8192));
  app.add_flag("--probe", o.probe, "a probe of its own, moved with W/A/S/D/Q/E");
  app.add_option("--probe-at", o.probe_at, "a probe of its own held at x,y,z, m");
  app.add_option("--probe-radius", o.probe_radius_m,
                 "drawn radius of the proxies, m (the server's tool)");
  app.add_option("--timeout", o.timeout_s, "seconds to wait for the mesh, frames, contact (10)");
  app.add_option("--frame-rate", o.frame_rate_hz, "vertex frames asked, Hz (60)")
      ->check(CLI::Range(1.0, 240.0));
  app.add_flag("--fem-surface", o.fem_surface,
               "draw the FEM's surface even when the scene has a visual surface");
  CLI11_PARSE(app, argc, argv);
  try {
    return Run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hapfem-view: %s\n", e.what());
    return 2;
  }
}
