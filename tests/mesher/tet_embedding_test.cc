// Points bound to the tets (mesher/tet_embedding.h): inside and outside alike they sit where they
// were at rest and follow any affine motion of the nodes exactly (linear tets reproduce it),
// and their distance to the surface is the box's, measured here by hand.
#include "mesher/tet_embedding.h"

#include <gtest/gtest.h>

#include <random>

#include "solver/box_mesh.h"

namespace hapfem::mesher {
namespace {

// The box mesh's defaults: 0.4 x 0.1 x 0.1 m from the origin, 8 x 2 x 2 cells of five tets.
TetMesh Box() { return GenerateBoxMesh(BoxMeshSpec{}); }

// The distance from p to the box's surface (inside: to the nearest face; outside: to the box).
double BoxSurfaceDistance(const Vec3& p, const Vec3& size) {
  const Vec3 outside = (p - size).cwiseMax(-p).cwiseMax(Vec3::Zero());
  if (outside.norm() > 0) return outside.norm();
  return p.cwiseMin(size - p).minCoeff();
}

Vec3 Bound(const TetMesh& mesh, const TetBinding& b, const std::vector<Vec3>& x) {
  Vec3 p = Vec3::Zero();
  for (int k = 0; k < 4; ++k) p += b.weights[k] * x[mesh.tets()[b.tet][k]];
  return p;
}

TEST(TetEmbeddingTest, PointsInsideAndOutsideFollowAnAffineMotionExactly) {
  const TetMesh mesh = Box();
  const Vec3 size(0.4, 0.1, 0.1);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.02, 1.02);
  std::vector<Vec3> points;
  for (int i = 0; i < 2000; ++i) points.push_back(Vec3(u(rng), u(rng), u(rng)).cwiseProduct(size));
  points.push_back(Vec3(0.2, 0.05, 0.05));   // the centre
  points.push_back(Vec3(0.1, 0.05, 0.1));    // on the top face
  points.push_back(Vec3(-0.3, 0.05, 0.05));  // far outside, beyond the grid

  const TetEmbedding e = EmbedPoints(mesh, points);
  ASSERT_EQ(e.bindings.size(), points.size());
  int outside = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const Vec3& p = points[i];
    const TetBinding& b = e.bindings[i];
    ASSERT_GE(b.tet, 0) << i;
    EXPECT_NEAR(b.weights[0] + b.weights[1] + b.weights[2] + b.weights[3], 1.0, 1e-12);
    const bool inside = (p.array() >= 0).all() && (p.array() <= size.array()).all();
    outside += !inside;
    // Inside, a tet that holds the point (weights >= 0); outside, some weight is negative.
    const double least = std::min({b.weights[0], b.weights[1], b.weights[2], b.weights[3]});
    if (inside) {
      EXPECT_GE(least, -1e-9) << i;
    }
    EXPECT_NEAR(e.surface_distance_m[i], BoxSurfaceDistance(p, size), 1e-12) << i;
    EXPECT_LT((Bound(mesh, b, mesh.rest_positions()) - p).norm(), 1e-12) << i;
  }
  EXPECT_EQ(e.outside_count, outside);
  EXPECT_GT(outside, 100);  // about 11 % of the box the points are drawn from

  // Any affine motion of the nodes moves every bound point the same way.
  Mat3 a;
  a << 1.1, 0.2, -0.1, 0.05, 0.9, 0.3, -0.2, 0.1, 1.3;
  const Vec3 shift(0.01, -0.02, 0.5);
  std::vector<Vec3> moved;
  for (const Vec3& x : mesh.rest_positions()) moved.push_back(a * x + shift);
  for (size_t i = 0; i < points.size(); ++i)
    EXPECT_LT((Bound(mesh, e.bindings[i], moved) - (a * points[i] + shift)).norm(), 1e-12) << i;
}

TEST(TetEmbeddingTest, AnOutsidePointIsBoundUnderItsNearestPointOfTheSurface) {
  const TetMesh mesh = Box();
  const std::vector<Vec3> points = {Vec3(0.35, 0.05, 0.103)};  // 3 mm above the top, near x's end
  const TetEmbedding e = EmbedPoints(mesh, points);
  ASSERT_EQ(e.outside_count, 1);
  EXPECT_NEAR(e.surface_distance_m[0], 0.003, 1e-12);
  // The tet holds the point's foot on the surface (its weights there are all >= 0).
  const Tet& tet = mesh.tets()[e.bindings[0].tet];
  const Vec3 foot(0.35, 0.05, 0.1);
  Mat3 edges;
  const std::vector<Vec3>& x = mesh.rest_positions();
  edges << x[tet[1]] - x[tet[0]], x[tet[2]] - x[tet[0]], x[tet[3]] - x[tet[0]];
  const Vec3 w = edges.inverse() * (foot - x[tet[0]]);
  EXPECT_GE(std::min(w.minCoeff(), 1.0 - w.sum()), -1e-9);
}

}  // namespace
}  // namespace hapfem::mesher
