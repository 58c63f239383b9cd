#pragma once
// Meshed surfaces kept between loads: a scene's mesh.surface is filled once and read from the
// cache until a file or an option that decides its tets changes (docs/MESHING.md, "In a scene").

#include <filesystem>

#include "mesher/mesh_surface.h"

namespace hapfem::mesher {

/// The cache folder: $HAPFEM_CACHE_DIR, else $CACHE_DIRECTORY (systemd's CacheDirectory=), else
/// $XDG_CACHE_HOME/hapfem, else $HOME/.cache/hapfem, else hapfem-cache in the temporary folder.
std::filesystem::path SurfaceCacheDir();

struct CachedMesh {
  std::filesystem::path file;  // Gmsh 4.1, in metres
  bool from_cache = false;     // false: meshed now (and stored)
};

/// The mesh of `source`, as a file named by a BLAKE2b hash of everything that decides its tets
/// (the surface's and the regions' bytes, the unit, the sizing, the flip, Gmsh's version):
/// read from `cache_dir` when there, else meshed (MeshSurface) and written there atomically.
/// Not realtime. @throws io::InputError naming the surface file at fault, or the cache folder
/// when it cannot be written.
CachedMesh CachedSurfaceMesh(const SurfaceSource& source, const std::filesystem::path& cache_dir);

}  // namespace hapfem::mesher
