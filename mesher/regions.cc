#include "mesher/regions.h"

#include "solver/io/input_error.h"

namespace hapfem::mesher {

std::vector<int> TagRegions(const std::vector<RegionSurface>& regions, TetrahedralMesh* mesh) {
  std::vector<int> tets_in_region;
  for (size_t r = 0; r < regions.size(); ++r) {
    const int group = static_cast<int>(r) + 2;
    int tets = 0;
    for (size_t t = 0; t < mesh->tets.size(); ++t) {
      Vec3 centroid = Vec3::Zero();
      for (int v : mesh->tets[t]) centroid += mesh->positions_m[v] / 4;
      if (!Encloses(regions[r].surface, {}, centroid)) continue;
      if (mesh->physical_groups[t] != 1) {
        io::ThrowInputError(regions[r].source, 0,
                            "overlaps the region " + regions[mesh->physical_groups[t] - 2].source +
                                " (regions may not overlap)");
      }
      mesh->physical_groups[t] = group;
      ++tets;
    }
    if (tets == 0) {
      io::ThrowInputError(regions[r].source, 0,
                          "holds no tet of the body: it is outside it or smaller than its tets "
                          "(give a smaller --edge-m or more --tets)");
    }
    tets_in_region.push_back(tets);
  }
  return tets_in_region;
}

}  // namespace hapfem::mesher
