#pragma once
// Solver values <-> wire structs (float32 on the wire, double in the solver). server/ is the one
// place that translates between them (README.md "Layout").

#include <array>

#include <Eigen/Geometry>

#include "protocol/messages.h"
#include "protocol/wire.h"
#include "solver/probe_tool.h"
#include "solver/types.h"

namespace hapfem::server {

inline wire::Vec3 ToWire(const Vec3& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}
inline wire::Pose ToWire(const Vec3& position_m, const Eigen::Quaterniond& q) {
  return wire::Pose(ToWire(position_m),
                    wire::Quat(static_cast<float>(q.w()), static_cast<float>(q.x()),
                               static_cast<float>(q.y()), static_cast<float>(q.z())));
}
/// Row-major on the wire (protocol/hapfem.fbs Mat3).
inline wire::Mat3 ToWire(const Mat3& m) {
  std::array<float, 9> rows;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rows[3 * r + c] = static_cast<float>(m(r, c));
  return wire::Mat3(flatbuffers::span<const float, 9>(rows));
}
inline protocol::ToolGeometry ToWire(const ProbeTool& tool) {
  return {tool.shape == ToolShape::kCapsule ? wire::ToolShape::Capsule : wire::ToolShape::Sphere,
          static_cast<float>(tool.radius_m), static_cast<float>(tool.length_m)};
}
/// The world's up direction the Welcome states (protocol/hapfem.fbs): against gravity, or +z
/// in a scene without it.
inline wire::Vec3 UpFromGravity(const Vec3& gravity_m_per_s2) {
  const double g = gravity_m_per_s2.norm();
  return g > 0 ? ToWire(Vec3(-gravity_m_per_s2 / g)) : wire::Vec3(0, 0, 1);
}
inline Vec3 FromWire(const wire::Vec3& v) { return Vec3(v.x(), v.y(), v.z()); }
/// A unit quaternion (the decoder checked |q| within 1e-3 of 1; this normalises it).
inline Eigen::Quaterniond FromWire(const wire::Quat& q) {
  return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized();
}

}  // namespace hapfem::server
