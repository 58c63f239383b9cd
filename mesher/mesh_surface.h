#pragma once
// From surface files to tets, the way hapfem-mesh and a scene's mesh.surface both do it: the
// body and its regions read and checked, the body filled, the regions tagged (docs/MESHING.md).

#include <filesystem>
#include <string>
#include <vector>

#include "mesher/surface_check.h"
#include "mesher/tetrahedralize.h"

namespace hapfem::mesher {

struct SurfaceSource {
  std::filesystem::path surface;               // the body's closed surface
  std::vector<std::filesystem::path> regions;  // closed surfaces inside it: groups 2, 3, ...
  double length_unit_m = 1.0;                  // metres per file unit, for all of them
  TetSizing sizing;
  bool flip_normals = false;  // reverse the body's triangles first
};

struct MeshedSurface {
  SurfaceSummary body;
  TetrahedralMesh mesh;
  std::vector<int> region_tets;  // tets in each region
};

/// Not realtime (seconds for 1e5 tets). @throws io::InputError naming the file at fault.
MeshedSurface MeshSurface(const SurfaceSource& source);

}  // namespace hapfem::mesher
