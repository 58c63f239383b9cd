#pragma once
// Material regions of a meshed body from closed surfaces inside it (a tumour in an organ):
// hapfem-mesh --region, read by a scene's [[material.region]] (docs/MESHING.md).

#include <string>
#include <vector>

#include "mesher/surface_mesh.h"
#include "mesher/tetrahedralize.h"

namespace hapfem::mesher {

struct RegionSurface {
  SurfaceMesh surface;  // closed (CheckSurface)
  std::string source;   // names it in errors
};

/// Puts each tet whose centroid the i-th region's surface encloses into physical group i + 2
/// (group 1 is the rest of the body). The region's boundary follows the tets: it is the
/// surface to within one tet. @return the tets in each region.
/// @throws io::InputError for a region that holds no tet or two regions that share one
///         (regions may not overlap).
std::vector<int> TagRegions(const std::vector<RegionSurface>& regions, TetrahedralMesh* mesh);

}  // namespace hapfem::mesher
