#include "mesher/surface_file.h"

#include <cstring>
#include <string>
#include <unordered_map>

#include "mesher/assimp_import.h"
#include "solver/io/input_error.h"

namespace hapfem::mesher {
namespace {

// Exact positions as a key: an STL writes a shared vertex with the same digits in each facet.
struct PositionHash {
  size_t operator()(const Vec3& p) const {
    size_t h = 0;
    for (int k = 0; k < 3; ++k) {
      uint64_t bits;
      const double v = p[k] == 0.0 ? 0.0 : p[k];  // -0 and +0 alike
      std::memcpy(&bits, &v, sizeof bits);
      h = h * 1000003u ^ std::hash<uint64_t>{}(bits);
    }
    return h;
  }
};
struct PositionEqual {
  bool operator()(const Vec3& a, const Vec3& b) const { return a == b; }
};

}  // namespace

SurfaceMesh ReadSurfaceFile(const std::filesystem::path& path, double length_unit_m) {
  const std::string source = path.string();
  Assimp::Importer importer;
  const aiScene* scene = &ImportMeshFile(&importer, path, "surface file", 0);
  SurfaceMesh surface;
  std::unordered_map<Vec3, int, PositionHash, PositionEqual> index_of;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh& mesh = *scene->mMeshes[m];
    std::vector<int> merged(mesh.mNumVertices);
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& p = mesh.mVertices[v];
      const Vec3 x = Vec3(p.x, p.y, p.z) * length_unit_m;
      if (!x.allFinite()) {
        io::ThrowInputError(source, 0,
                            "vertex " + std::to_string(v) + " has a coordinate that is not finite");
      }
      const auto [it, added] = index_of.try_emplace(x, static_cast<int>(surface.vertices_m.size()));
      if (added) surface.vertices_m.push_back(x);
      merged[v] = it->second;
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines bound nothing
      surface.triangles.push_back(
          {merged[face.mIndices[0]], merged[face.mIndices[1]], merged[face.mIndices[2]]});
    }
  }
  if (surface.triangles.empty()) io::ThrowInputError(source, 0, "holds no triangle");
  return surface;
}

}  // namespace hapfem::mesher
