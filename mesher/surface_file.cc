#include "mesher/surface_file.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <cstring>
#include <string>
#include <unordered_map>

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
  const std::string text = io::ReadWholeFile(path, "surface file", io::kMaxMeshFileBytes);
  Assimp::Importer importer;
  const std::string extension = path.extension().string();
  if (extension.empty() || !importer.IsExtensionSupported(extension)) {
    io::ThrowInputError(source, 0,
                        "not a surface format this build reads (the name must end in .stl, "
                        ".obj or .ply, or another extension the Open Asset Import Library "
                        "knows)");
  }
  // PreTransformVertices places every part of the file and joins them into one list.
  const aiScene* scene = importer.ReadFileFromMemory(
      text.data(), text.size(),
      aiProcess_Triangulate | aiProcess_PreTransformVertices | aiProcess_ValidateDataStructure,
      extension.substr(1).c_str());
  if (!scene) {
    io::ThrowInputError(source, 0,
                        "cannot read the surface: " + std::string(importer.GetErrorString()));
  }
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
