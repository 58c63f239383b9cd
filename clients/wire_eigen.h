#pragma once
// Wire structs as the clients' Eigen vectors (float32 on the wire, double in their geometry).

#include <Eigen/Core>

#include "protocol/wire.h"

namespace hapfem::client {

inline Eigen::Vector3d FromWire(const wire::Vec3& v) {
  return Eigen::Vector3d(v.x(), v.y(), v.z());
}

}  // namespace hapfem::client
