#pragma once
// A small scene for the server's tests: the default beam, coarser (8 x 2 x 2 cells), clamped at
// x = 0, without gravity so that it rests at its rest shape.

#include <memory>

#include "server/scene_runtime.h"

namespace hapfem::server::testing {

inline constexpr char kSmallBeamScene[] = R"(
[mesh.box]
cells = [8, 2, 2]
size_m = [0.4, 0.1, 0.1]
origin_m = [0.0, -0.05, -0.05]
[material]
youngs_modulus_pa = 5.0e5
poisson_ratio = 0.3
density_kg_per_m3 = 1000.0
[damping]
alpha_per_s = 5.0
[[boundary.fixed_box]]
min_m = [-0.001, -1.0, -1.0]
max_m = [0.001, 1.0, 1.0]
[groups]
count = 2
)";

inline std::unique_ptr<SceneRuntime> SmallBeam(uint32_t mesh_version = 1) {
  return std::make_unique<SceneRuntime>(
      io::BuildScene(io::ParseSceneConfig(kSmallBeamScene, "small-beam", ".")),
      SphereContactSettings{}, mesh_version);
}

}  // namespace hapfem::server::testing
