#include "clients/view/scene_view.h"

#include <GL/gl.h>

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "clients/view/bitmap_font.h"

namespace hapfem::client {
namespace {

std::vector<float> UnitSphere(int stacks, int slices) {
  std::vector<float> v;
  const auto point = [&](int i, int j) {
    const double theta = std::numbers::pi * i / stacks, phi = 2 * std::numbers::pi * j / slices;
    v.push_back(static_cast<float>(std::sin(theta) * std::cos(phi)));
    v.push_back(static_cast<float>(std::sin(theta) * std::sin(phi)));
    v.push_back(static_cast<float>(std::cos(theta)));
  };
  for (int i = 0; i < stacks; ++i) {
    for (int j = 0; j < slices; ++j) {
      point(i, j), point(i + 1, j), point(i + 1, j + 1);
      point(i, j), point(i + 1, j + 1), point(i, j + 1);
    }
  }
  return v;
}

}  // namespace

ViewCamera ViewCamera::Fit(const wire::Bounds& b) {
  const Eigen::Vector3d lo(b.min_m().x(), b.min_m().y(), b.min_m().z());
  const Eigen::Vector3d hi(b.max_m().x(), b.max_m().y(), b.max_m().z());
  ViewCamera c;
  c.target = 0.5 * (lo + hi);
  c.distance_m = std::max(0.05, 1.6 * (hi - lo).norm());
  return c;
}

SceneView::SceneView(const SurfaceMesh& mesh, bool fem_surface)
    : visual_(fem_surface ? std::nullopt : VisualSurface::FromMesh(mesh)),
      triangles_(mesh.triangles),
      frame_(mesh.rest_positions_m),
      positions_(mesh.rest_positions_m),
      normals_(mesh.rest_positions_m.size(), 0.0f),
      sphere_(UnitSphere(12, 24)) {
  if (visual_) triangles_.assign(visual_->triangles().begin(), visual_->triangles().end());
  SetPositions(frame_);
}

void SceneView::SetPositions(std::span<const float> p) {
  if (p.size() != frame_.size()) return;
  if (visual_) {
    visual_->Update(p);
    positions_.assign(visual_->positions_m().begin(), visual_->positions_m().end());
    normals_.assign(visual_->normals().begin(), visual_->normals().end());
    return;
  }
  positions_.assign(p.begin(), p.end());
  VertexNormals(positions_, triangles_, normals_);
}

void SceneView::Draw(int width, int height, const ViewCamera& camera,
                     const std::vector<ProxyDraw>& proxies,
                     const std::vector<std::string>& text) const {
  glViewport(0, 0, width, height);
  glClearColor(0.12f, 0.13f, 0.16f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);

  const double aspect = height > 0 ? static_cast<double>(width) / height : 1.0;
  const double near = 0.02 * camera.distance_m, far = 20.0 * camera.distance_m;
  const double top = near * std::tan(0.5 * 40.0 * std::numbers::pi / 180.0);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glFrustum(-top * aspect, top * aspect, -top, top, near, far);

  // A camera on a sphere about the target, z up.
  const Eigen::Vector3d eye =
      camera.target +
      camera.distance_m * Eigen::Vector3d(std::cos(camera.pitch_rad) * std::cos(camera.yaw_rad),
                                          std::cos(camera.pitch_rad) * std::sin(camera.yaw_rad),
                                          std::sin(camera.pitch_rad));
  const Eigen::Vector3d forward = (camera.target - eye).normalized();
  const Eigen::Vector3d side = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d up = side.cross(forward);
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  view.block<1, 3>(0, 0) = side.transpose();
  view.block<1, 3>(1, 0) = up.transpose();
  view.block<1, 3>(2, 0) = -forward.transpose();
  view.block<3, 1>(0, 3) = -view.block<3, 3>(0, 0) * eye;
  glMatrixMode(GL_MODELVIEW);
  glLoadMatrixd(view.data());  // Eigen is column-major, as OpenGL

  glEnable(GL_LIGHTING);
  glEnable(GL_LIGHT0);
  glEnable(GL_NORMALIZE);
  glEnable(GL_COLOR_MATERIAL);
  glShadeModel(GL_SMOOTH);
  glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
  const GLfloat light_direction[4] = {0.3f, -0.5f, 1.0f, 0.0f};  // a sun, world frame
  const GLfloat ambient[4] = {0.25f, 0.25f, 0.28f, 1.0f};
  glLightfv(GL_LIGHT0, GL_POSITION, light_direction);
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);

  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  glColor3f(0.85f, 0.62f, 0.35f);
  glVertexPointer(3, GL_FLOAT, 0, positions_.data());
  glNormalPointer(GL_FLOAT, 0, normals_.data());
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(triangles_.size()), GL_UNSIGNED_INT,
                 triangles_.data());

  glVertexPointer(3, GL_FLOAT, 0, sphere_.data());
  glNormalPointer(GL_FLOAT, 0, sphere_.data());
  for (const ProxyDraw& p : proxies) {
    glPushMatrix();
    glTranslated(p.position_m.x(), p.position_m.y(), p.position_m.z());
    glScaled(p.radius_m, p.radius_m, p.radius_m);
    if (p.in_contact) {
      glColor3f(0.9f, 0.2f, 0.2f);
    } else {
      glColor3f(0.3f, 0.6f, 0.95f);
    }
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(sphere_.size() / 3));
    glPopMatrix();
  }
  glDisableClientState(GL_NORMAL_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
  DrawText(width, height, text);
}

void SceneView::DrawText(int width, int height, const std::vector<std::string>& lines) const {
  glDisable(GL_LIGHTING);
  glDisable(GL_DEPTH_TEST);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(0, width, height, 0, -1, 1);  // pixels, y down
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  const int scale = 2, advance = 6 * scale, line_height = 10 * scale;
  glColor3f(0.92f, 0.92f, 0.92f);
  glBegin(GL_QUADS);
  for (size_t l = 0; l < lines.size(); ++l) {
    const int y0 = 10 + static_cast<int>(l) * line_height;
    for (size_t i = 0; i < lines[l].size(); ++i) {
      const uint8_t* rows = Glyph(lines[l][i]);
      const int x0 = 10 + static_cast<int>(i) * advance;
      for (int r = 0; r < 7; ++r)
        for (int c = 0; c < 5; ++c) {
          if (!(rows[r] & (0x10 >> c))) continue;
          const int x = x0 + c * scale, y = y0 + r * scale;
          glVertex2i(x, y);
          glVertex2i(x + scale, y);
          glVertex2i(x + scale, y + scale);
          glVertex2i(x, y + scale);
        }
    }
  }
  glEnd();
  glEnable(GL_DEPTH_TEST);
}

}  // namespace hapfem::client
