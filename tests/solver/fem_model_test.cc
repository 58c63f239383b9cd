#include "solver/fem_model.h"

#include <gtest/gtest.h>

#include "solver/box_mesh.h"
#include "solver/validation.h"

namespace hapfem {
namespace {

TetMesh Cube() { return GenerateBoxMesh({{2, 2, 2}, Vec3(1, 1, 1), Vec3::Zero(), 6}); }

std::string FieldOfError(const Material& m, const RayleighDamping& d, const BoundaryConditions& b) {
  try {
    FemModel model(Cube(), m, d, b);
  } catch (const ValidationError& e) {
    return e.field() + " | " + e.what();
  }
  return "no error";
}

TEST(FemModelTest, RejectsInvalidMaterialNamingTheField) {
  EXPECT_EQ(FieldOfError({-3, 0.3, 1000}, {}, {}),
            "material.youngs_modulus_pa | material.youngs_modulus_pa = -3: must be > 0");
  EXPECT_EQ(FieldOfError({1e5, 0.5, 1000}, {}, {}),
            "material.poisson_ratio | material.poisson_ratio = 0.5: must be in (-1, 0.5)");
  EXPECT_EQ(FieldOfError({1e5, 0.3, NAN}, {}, {}),
            "material.density_kg_per_m3 | material.density_kg_per_m3 = nan: must be > 0");
}

TEST(FemModelTest, RejectsNegativeDampingAndBadBoundary) {
  const Material ok{1e5, 0.3, 1000};
  EXPECT_EQ(FieldOfError(ok, {-1, 0}, {}).substr(0, 19), "damping.alpha_per_s");
  EXPECT_EQ(FieldOfError(ok, {0, -1}, {}).substr(0, 14), "damping.beta_s");
  BoundaryConditions b;
  b.fixed_nodes = {0, 27};
  EXPECT_EQ(
      FieldOfError(ok, {}, b),
      "boundary.fixed_nodes[1] | boundary.fixed_nodes[1] = 27: must be a node index in [0, 27)");
  b = {};
  b.nodal_forces = {{3, Vec3(0, NAN, 0)}};
  EXPECT_EQ(FieldOfError(ok, {}, b).substr(0, 33), "boundary.nodal_force[0].force_n |");
}

TEST(FemModelTest, ExternalForceIsWeightPlusNodalForces) {
  BoundaryConditions b;
  b.gravity_m_per_s2 = Vec3(0, 0, -9.81);
  b.nodal_forces = {{5, Vec3(1, 2, 3)}};
  const FemModel model(Cube(), {1e5, 0.3, 1000}, {}, b);
  Vec3 total = Vec3::Zero();
  for (int i = 0; i < model.num_nodes(); ++i) total += NodeOf(model.external_force_n(), i);
  EXPECT_TRUE(total.isApprox(Vec3(1, 2, 3 - 9.81 * 1000)));
}

TEST(FemModelTest, EachTetHasItsRegionsMaterial) {
  const Material soft{1e4, 0.3, 1000}, stiff{1e6, 0.3, 2000};
  const TetMesh cube = Cube();
  std::vector<int> material_of_tet(cube.num_tets(), 0);
  material_of_tet[0] = 1;
  const FemModel model(cube, MaterialRegions{{soft, stiff}, material_of_tet}, {}, {});
  const FemModel uniform(cube, soft, {}, {});
  // Stiffness scales with E, the nodes' mass with the density.
  EXPECT_TRUE(model.elements()[0].stiffness.isApprox(100 * uniform.elements()[0].stiffness));
  EXPECT_EQ(model.elements()[1].stiffness, uniform.elements()[1].stiffness);
  EXPECT_DOUBLE_EQ(model.element_node_mass_kg(0), 2 * uniform.element_node_mass_kg(0));
  EXPECT_DOUBLE_EQ(model.total_mass_kg(),
                   uniform.total_mass_kg() + 4 * uniform.element_node_mass_kg(0));
  EXPECT_EQ(model.material_of_tet(0).youngs_modulus_pa, 1e6);

  material_of_tet[1] = 2;
  EXPECT_THROW(FemModel(cube, MaterialRegions{{soft, stiff}, material_of_tet}, {}, {}),
               std::invalid_argument);
  material_of_tet.pop_back();
  EXPECT_THROW(FemModel(cube, MaterialRegions{{soft, stiff}, material_of_tet}, {}, {}),
               std::invalid_argument);
}

}  // namespace
}  // namespace hapfem
