#pragma once
// The server tests' scene: the default beam, coarser (8 x 2 x 2 cells, 80 tets), clamped at
// x = 0, without gravity so that it rests at its rest shape, well damped so that a push settles
// within a fraction of a second.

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
alpha_per_s = 30.0
[[boundary.fixed_box]]
min_m = [-0.001, -1.0, -1.0]
max_m = [0.001, 1.0, 1.0]
[groups]
count = 2
)";

}  // namespace hapfem::server::testing
