#pragma once
// What hapfem-view draws (OpenGL 2.1 fixed function, so it runs on any driver, Mesa's
// software one under Xvfb included): the deformed surface - the scene's visual surface when it
// has one (clients/visual_surface.h: the binding applied, its normals turned), else the FEM's,
// shaded with per-vertex normals recomputed every frame -, the probes' proxies as spheres (red
// while in contact) and lines of text in the corner.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "clients/connection.h"
#include "clients/visual_surface.h"

namespace hapfem::client {

struct ViewCamera {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double yaw_rad = -1.1, pitch_rad = 0.45, distance_m = 1.0;
  /// Looking at the middle of the box from far enough to see all of it.
  static ViewCamera Fit(const wire::Bounds& bounds);
};

struct ProxyDraw {
  Eigen::Vector3d position_m;
  double radius_m;
  bool in_contact;
};

class SceneView {
 public:
  /// @param fem_surface draw the FEM's surface even when the mesh has a visual one.
  explicit SceneView(const SurfaceMesh& mesh, bool fem_surface = false);
  /// Every frame vertex's position, 3 floats each (a vertex frame).
  void SetPositions(std::span<const float> positions_m);
  /// The triangles drawn, and whether they are the visual surface's.
  size_t triangle_count() const { return triangles_.size() / 3; }
  bool drawing_visual() const { return visual_.has_value(); }
  void Draw(int width, int height, const ViewCamera& camera, const std::vector<ProxyDraw>& proxies,
            const std::vector<std::string>& text) const;

 private:
  void DrawText(int width, int height, const std::vector<std::string>& lines) const;

  std::optional<VisualSurface> visual_;
  std::vector<uint32_t> triangles_;
  std::vector<float> frame_, positions_, normals_;
  std::vector<float> sphere_;  // unit sphere, triangles, 3 floats per vertex (also its normals)
};

}  // namespace hapfem::client
