// hapfem-visual-bench: for a scene and each visual surface given (the scene's own [visual] if
// none), what docs/MESHING.md "A visual surface" reports: the vertices, how far the surface is
// from the FEM surface at rest (the embedding error), the frame layout the server picks and the
// bytes of one frame against sending the visual vertices, and the client's time to rebuild the
// surface from a frame (clients/visual_surface.h), median and p99 over --frames frames.
//   build/release/bench/visual/hapfem-visual-bench configs/organ.toml /tmp/lobe_1000.obj ...
//   (scripts/make-organ.py --visual-vertices N FILE makes surfaces of N vertices)

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "clients/statistics.h"
#include "clients/visual_surface.h"
#include "protocol/chunking.h"
#include "protocol/codec.h"
#include "server/frame_layout.h"
#include "solver/io/scene.h"

namespace {

using namespace hapfem;

// The bytes of one frame of `positions` (3 floats per vertex) as the server sends it: every
// chunk encoded with an envelope of a running session.
size_t FrameBytes(std::span<const float> positions, wire::VertexEncoding encoding) {
  protocol::Encoder encoder;
  protocol::Envelope envelope;
  envelope.session_id = 0x1234567890abcdefULL;
  envelope.channel = wire::Channel::Frames;
  envelope.sequence = envelope.echo_sequence = 123456;
  envelope.send_time_ns = envelope.echo_send_time_ns = 1'700'000'000'000'000'000;
  envelope.echo_hold_ns = 250'000;
  const wire::Bounds bounds(wire::Vec3(-1, -1, -1), wire::Vec3(1, 1, 1));
  const int vertices = static_cast<int>(positions.size() / 3);
  size_t bytes = 0;
  for (int i = 0; i < protocol::ChunkCount(vertices, protocol::VerticesPerChunk(encoding)); ++i) {
    protocol::VertexFrameChunk c;
    c.object_id = 1;
    c.mesh_version = 1;
    c.frame_id = 1000;
    c.sim_tick = 100000;
    protocol::FillVertexFrameChunk(positions, encoding, bounds, i, &c);
    bytes += encoder.Encode({envelope, c}).size();
  }
  return bytes;
}

// The mesh as a client assembles it from the plan's parts.
client::SurfaceMesh ClientMesh(const server::FrameLayoutPlan& plan) {
  client::SurfaceMesh m;
  m.frame_layout = plan.layout;
  m.rest_positions_m = plan.rest_positions_m;
  m.triangles = plan.triangles;
  m.visual_triangles = plan.visual_triangles;
  m.binding_indices = plan.binding_indices;
  m.binding_weights = plan.binding_weights;
  m.visual_normals = plan.visual_normals;
  m.visual_tex_coords = plan.visual_tex_coords;
  return m;
}

// A frame of the body bent and squeezed smoothly, different for each k.
std::vector<float> DeformedFrame(const std::vector<float>& rest, int k) {
  std::vector<float> f(rest);
  const float a = 0.05f * std::sin(0.1f * k);
  for (size_t v = 0; v < f.size() / 3; ++v) {
    const float x = rest[3 * v], y = rest[3 * v + 1];
    f[3 * v + 2] += a * x * x + 0.5f * a * y;
    f[3 * v] *= 1.0f + 0.5f * a;
  }
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene_path;
  std::vector<std::string> visuals;
  int frames = 200;
  CLI::App app{"hapfem-visual-bench: a visual surface's embedding, frame bytes and rebuild time"};
  app.add_option("scene", scene_path, "scene file")->required();
  app.add_option("visual", visuals, "visual surfaces (.obj, .ply, .stl; m); default the scene's");
  app.add_option("--frames", frames, "frames rebuilt per surface (200)")
      ->check(CLI::Range(10, 100000));
  CLI11_PARSE(app, argc, argv);
  try {
    io::Scene scene = io::LoadScene(scene_path);
    const TetMesh& mesh = scene.model->mesh();
    std::vector<io::EmbeddedVisual> cases;
    if (visuals.empty()) {
      if (!scene.visual) throw std::runtime_error(scene_path + " has no [visual]: name a surface");
      cases.push_back(*scene.visual);
    }
    for (const std::string& path : visuals) {
      io::EmbeddedVisual v;
      v.surface = mesher::ReadVisualSurface(path);
      v.embedding = mesher::EmbedPoints(mesh, v.surface.positions_m);
      cases.push_back(std::move(v));
    }
    std::printf("%s: %d tets, %zu FEM surface vertices\n", scene_path.c_str(), mesh.num_tets(),
                SurfaceNodes(mesh).size());
    std::printf("%9s %8s %8s %9s %9s %-14s %9s %9s %9s %9s %9s %8s\n", "visual v", "outside",
                "bind ms", "max mm", "mean mm", "layout", "frame v", "B/frame", "B visual",
                "B/frame16", "rebuild us", "p99 us");
    for (const io::EmbeddedVisual& v : cases) {
      const auto t0 = std::chrono::steady_clock::now();
      const mesher::TetEmbedding again = mesher::EmbedPoints(mesh, v.surface.positions_m);
      const double bind_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      double max_m = 0, sum_m = 0;
      for (double d : again.surface_distance_m) {
        max_m = std::max(max_m, d);
        sum_m += d;
      }
      const server::FrameLayoutPlan plan = server::PlanFrames(mesh, v);
      std::vector<float> visual_rest;
      for (const Vec3& p : v.surface.positions_m)
        for (int k = 0; k < 3; ++k) visual_rest.push_back(static_cast<float>(p[k]));
      const client::SurfaceMesh client_mesh = ClientMesh(plan);
      std::optional<client::VisualSurface> surface = client::VisualSurface::FromMesh(client_mesh);
      if (!surface) throw std::runtime_error("the plan's parts do not make a visual surface");
      std::vector<std::vector<float>> deformed;
      for (int k = 0; k < 8; ++k) deformed.push_back(DeformedFrame(plan.rest_positions_m, k));
      std::vector<double> times_us;
      for (int i = 0; i < frames; ++i) {
        const auto s0 = std::chrono::steady_clock::now();
        surface->Update(deformed[i % deformed.size()]);
        times_us.push_back(
            std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - s0)
                .count());
      }
      std::printf("%9zu %8d %8.1f %9.3f %9.3f %-14s %9zu %9zu %9zu %9zu %9.0f %8.0f\n",
                  v.surface.positions_m.size(), again.outside_count, bind_ms, 1e3 * max_m,
                  1e3 * sum_m / std::max<size_t>(1, again.surface_distance_m.size()),
                  plan.layout == wire::FrameLayout::BoundNodes ? "bound nodes" : "visual vertices",
                  plan.frame_vertex_count(),
                  FrameBytes(plan.rest_positions_m, wire::VertexEncoding::Float32),
                  FrameBytes(visual_rest, wire::VertexEncoding::Float32),
                  FrameBytes(plan.rest_positions_m, wire::VertexEncoding::Quantized16),
                  client::Percentile(&times_us, 0.5), client::Percentile(&times_us, 0.99));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hapfem-visual-bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
