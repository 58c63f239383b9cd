#include "mesher/mesh_surface.h"

#include "mesher/regions.h"
#include "mesher/surface_file.h"

namespace hapfem::mesher {

MeshedSurface MeshSurface(const SurfaceSource& source) {
  const std::string name = source.surface.string();
  SurfaceMesh surface = ReadSurfaceFile(source.surface, source.length_unit_m);
  if (source.flip_normals) FlipNormals(&surface);
  MeshedSurface result;
  result.body = CheckSurface(surface, name);
  std::vector<RegionSurface> regions;
  for (const std::filesystem::path& path : source.regions) {
    RegionSurface region{ReadSurfaceFile(path, source.length_unit_m), path.string()};
    CheckSurface(region.surface, region.source);
    regions.push_back(std::move(region));
  }
  result.mesh = Tetrahedralize(surface, result.body, source.sizing, name);
  result.region_tets = TagRegions(regions, &result.mesh);
  return result;
}

}  // namespace hapfem::mesher
