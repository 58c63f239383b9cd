#include "solver/box_mesh.h"

#include <string>

#include "solver/validation.h"

namespace hapfem {
namespace {

// Cube corners are numbered by bits: corner c sits at (c & 1, (c >> 1) & 1, (c >> 2) & 1).
// Six tets around the main diagonal 0-7 (one per axis permutation); every cell uses the same
// split, so shared faces carry the same diagonal.
constexpr int kSixTets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7},
                                {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
// Five tets: four corner tets and a central one. Cells of odd parity use the mirrored split
// (the other four corners), which puts the same diagonal on every shared face.
constexpr int kFiveTetsEven[5][4] = {
    {0, 3, 5, 6}, {1, 0, 3, 5}, {2, 0, 3, 6}, {4, 0, 5, 6}, {7, 3, 5, 6}};
constexpr int kFiveTetsOdd[5][4] = {
    {1, 2, 4, 7}, {0, 1, 2, 4}, {3, 1, 2, 7}, {5, 1, 4, 7}, {6, 2, 4, 7}};

}  // namespace

TetMesh GenerateBoxMesh(const BoxMeshSpec& spec) {
  for (int a = 0; a < 3; ++a) {
    const std::string index = "[" + std::to_string(a) + "]";
    RequireValue(spec.cells[a] >= 1, "mesh.box.cells" + index, spec.cells[a], ">= 1");
    RequireValue(spec.size_m[a] > 0, "mesh.box.size_m" + index, spec.size_m[a], "> 0");
    RequireValue(true, "mesh.box.origin_m" + index, spec.origin_m[a], "finite");
  }
  RequireValue(spec.tets_per_cell == 5 || spec.tets_per_cell == 6, "mesh.box.tets_per_cell",
               spec.tets_per_cell, "5 or 6");

  const int nx = spec.cells[0], ny = spec.cells[1], nz = spec.cells[2];
  const auto node = [&](int i, int j, int k) { return i + (nx + 1) * (j + (ny + 1) * k); };
  std::vector<Vec3> positions;
  positions.reserve((nx + 1) * (ny + 1) * (nz + 1));
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i)
        positions.push_back(spec.origin_m + Vec3(spec.size_m[0] * i / nx, spec.size_m[1] * j / ny,
                                                 spec.size_m[2] * k / nz));

  std::vector<Tet> tets;
  tets.reserve(static_cast<size_t>(nx) * ny * nz * spec.tets_per_cell);
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        std::array<int32_t, 8> corner;
        for (int c = 0; c < 8; ++c) corner[c] = node(i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2));
        const bool odd = (i + j + k) % 2 == 1;
        const int count = spec.tets_per_cell;
        for (int t = 0; t < count; ++t) {
          const int* local = count == 6 ? kSixTets[t] : (odd ? kFiveTetsOdd[t] : kFiveTetsEven[t]);
          Tet tet = {corner[local[0]], corner[local[1]], corner[local[2]], corner[local[3]]};
          if (SignedTetVolume(positions[tet[0]], positions[tet[1]], positions[tet[2]],
                              positions[tet[3]]) < 0) {
            std::swap(tet[2], tet[3]);
          }
          tets.push_back(tet);
        }
      }
    }
  }
  return TetMesh::Build(std::move(positions), std::move(tets));
}

}  // namespace hapfem
