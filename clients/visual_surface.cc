#include "clients/visual_surface.h"

#include <cmath>

#include <Eigen/Dense>

namespace hapfem::client {
namespace {

using V3 = Eigen::Vector3f;
V3 At(std::span<const float> a, size_t v) { return {a[3 * v], a[3 * v + 1], a[3 * v + 2]}; }
void Put(std::span<float> a, size_t v, const V3& x) {
  a[3 * v] = x.x();
  a[3 * v + 1] = x.y();
  a[3 * v + 2] = x.z();
}

std::nullopt_t Fail(std::string* error, const std::string& what) {
  if (error) *error = what;
  return std::nullopt;
}

}  // namespace

void VertexNormals(std::span<const float> positions_m, std::span<const uint32_t> triangles,
                   std::span<float> normals) {
  std::fill(normals.begin(), normals.end(), 0.0f);
  for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
    const uint32_t a = triangles[t], b = triangles[t + 1], c = triangles[t + 2];
    // The cross product is twice the area along the normal: area-weighted sums.
    const V3 n =
        (At(positions_m, b) - At(positions_m, a)).cross(At(positions_m, c) - At(positions_m, a));
    for (uint32_t v : {a, b, c}) Put(normals, v, At(normals, v) + n);
  }
  for (size_t v = 0; v < normals.size() / 3; ++v) {
    const V3 n = At(normals, v);
    if (n.norm() > 0) Put(normals, v, n.normalized());
  }
}

std::optional<VisualSurface> VisualSurface::FromMesh(const SurfaceMesh& mesh, std::string* error) {
  if (mesh.frame_layout == wire::FrameLayout::Surface) return std::nullopt;
  VisualSurface s;
  s.bound_ = mesh.frame_layout == wire::FrameLayout::BoundNodes;
  s.frame_floats_ = mesh.rest_positions_m.size();
  const size_t frame_vertices = s.frame_floats_ / 3;
  size_t vertices = frame_vertices;
  if (s.bound_) {
    vertices = mesh.binding_indices.size() / 4;
    if (mesh.binding_weights.size() != 4 * vertices)
      return Fail(error, "the binding has " + std::to_string(mesh.binding_weights.size()) +
                             " weights for " + std::to_string(vertices) + " vertices");
    for (uint32_t i : mesh.binding_indices)
      if (i >= frame_vertices)
        return Fail(error, "the binding names frame vertex " + std::to_string(i) + " of " +
                               std::to_string(frame_vertices));
    s.binding_indices_ = mesh.binding_indices;
    s.binding_weights_ = mesh.binding_weights;
    s.triangles_ = mesh.visual_triangles;
  } else {
    s.triangles_ = mesh.triangles;
  }
  for (uint32_t i : s.triangles_)
    if (i >= vertices)
      return Fail(error, "a visual triangle names vertex " + std::to_string(i) + " of " +
                             std::to_string(vertices));
  if (mesh.visual_normals.size() != 3 * vertices)
    return Fail(error, "the normals are not 3 per vertex");
  if (!mesh.visual_tex_coords.empty() && mesh.visual_tex_coords.size() != 2 * vertices)
    return Fail(error, "the texture coordinates are not 2 per vertex");
  s.rest_normals_ = mesh.visual_normals;
  s.tex_coords_ = mesh.visual_tex_coords;
  s.positions_.assign(3 * vertices, 0.0f);
  s.normals_ = s.rest_normals_;
  if (!s.bound_) {
    s.face_normals_.assign(3 * vertices, 0.0f);
    s.rest_face_normals_.assign(3 * vertices, 0.0f);
  }
  s.Place(mesh.rest_positions_m);
  if (s.bound_) {
    for (size_t v = 0; v < vertices; ++v) {
      const uint32_t* n = &s.binding_indices_[4 * v];
      const V3 x0 = At(mesh.rest_positions_m, n[0]);
      Eigen::Matrix3f edges;
      edges << At(mesh.rest_positions_m, n[1]) - x0, At(mesh.rest_positions_m, n[2]) - x0,
          At(mesh.rest_positions_m, n[3]) - x0;
      // A flat tet (never one of a valid mesh) carries no normal: zero, the rest normal stays.
      s.rest_edges_inverse_.push_back(std::abs(edges.determinant()) > 0
                                          ? Eigen::Matrix3f(edges.inverse())
                                          : Eigen::Matrix3f::Zero());
    }
  } else {
    VertexNormals(s.positions_, s.triangles_, s.rest_face_normals_);
  }
  return s;
}

void VisualSurface::Place(std::span<const float> frame) {
  const size_t vertices = vertex_count();
  if (!bound_) {
    std::copy(frame.begin(), frame.end(), positions_.begin());
    return;
  }
  for (size_t v = 0; v < vertices; ++v) {
    V3 x = V3::Zero();
    for (int k = 0; k < 4; ++k)
      x += binding_weights_[4 * v + k] * At(frame, binding_indices_[4 * v + k]);
    Put(positions_, v, x);
  }
}

bool VisualSurface::Update(std::span<const float> frame_positions_m) {
  if (frame_positions_m.size() != frame_floats_) return false;
  Place(frame_positions_m);
  if (bound_) {
    CarryNormals(frame_positions_m);
  } else {
    TurnNormals();
  }
  return true;
}

void VisualSurface::CarryNormals(std::span<const float> frame) {
  for (size_t v = 0; v < vertex_count(); ++v) {
    const uint32_t* n = &binding_indices_[4 * v];
    const V3 x0 = At(frame, n[0]);
    Eigen::Matrix3f edges;
    edges << At(frame, n[1]) - x0, At(frame, n[2]) - x0, At(frame, n[3]) - x0;
    const Eigen::Matrix3f f = edges * rest_edges_inverse_[v];  // the deformation gradient
    // cof(F) = det(F) F^-T, column by column: how F carries normals (up to their length).
    Eigen::Matrix3f cofactor;
    cofactor << f.col(1).cross(f.col(2)), f.col(2).cross(f.col(0)), f.col(0).cross(f.col(1));
    const V3 normal = cofactor * At(rest_normals_, v);
    Put(normals_, v, normal.norm() > 0 ? V3(normal.normalized()) : At(rest_normals_, v));
  }
}

void VisualSurface::TurnNormals() {
  VertexNormals(positions_, triangles_, face_normals_);
  for (size_t v = 0; v < vertex_count(); ++v) {
    const V3 a = At(rest_face_normals_, v), b = At(face_normals_, v), n = At(rest_normals_, v);
    const float c = a.dot(b);
    if (a.isZero() || b.isZero() || c <= -0.999f) {  // no rotation defined: the rest normal
      Put(normals_, v, n);
      continue;
    }
    // Rodrigues' formula for the rotation taking unit a to unit b: axis and sine in a x b.
    const V3 axis = a.cross(b);
    Put(normals_, v, (n * c + axis.cross(n) + axis * (axis.dot(n) / (1.0f + c))).normalized());
  }
}

}  // namespace hapfem::client
