#pragma once
// Basic numeric types shared by the solver. Units are SI throughout: m, kg, s, N, Pa.

#include <array>
#include <cstdint>

#include <Eigen/Dense>

namespace hapfem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

/// Node indices of one linear tetrahedron, ordered so that its signed volume is positive:
/// (x1 - x0) . ((x2 - x0) x (x3 - x0)) > 0.
using Tet = std::array<int32_t, 4>;

/// Node indices of one boundary triangle, counter-clockwise seen from outside.
using Triangle = std::array<int32_t, 3>;

/// Flat view of node i in a (3 * num_nodes) vector.
inline auto NodeOf(Eigen::VectorXd& v, int i) { return v.segment<3>(3 * i); }
inline auto NodeOf(const Eigen::VectorXd& v, int i) { return v.segment<3>(3 * i); }

}  // namespace hapfem
