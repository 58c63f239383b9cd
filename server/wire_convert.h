#pragma once
// Solver values <-> wire structs (float32 on the wire, double in the solver). server/ is the one
// place that translates between them (STYLE.md "Layout").

#include <Eigen/Geometry>

#include "protocol/wire.h"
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
inline Vec3 FromWire(const wire::Vec3& v) { return Vec3(v.x(), v.y(), v.z()); }
/// A unit quaternion (the decoder checked |q| within 1e-3 of 1; this normalises it).
inline Eigen::Quaterniond FromWire(const wire::Quat& q) {
  return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized();
}

}  // namespace hapfem::server
