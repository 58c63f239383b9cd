#include "mesher/visual_surface.h"

#include <assimp/postprocess.h>

#include <string>

#include "mesher/assimp_import.h"
#include "solver/io/input_error.h"

namespace hapfem::mesher {

VisualSurface ReadVisualSurface(const std::filesystem::path& path, double length_unit_m) {
  const std::string source = path.string();
  Assimp::Importer importer;
  // JoinIdenticalVertices shares a vertex between triangles only where position, normal and
  // texture coordinates all agree; GenSmoothNormals fills in normals the file does not have.
  const aiScene& scene =
      ImportMeshFile(&importer, path, "visual surface",
                     aiProcess_JoinIdenticalVertices | aiProcess_GenSmoothNormals);
  size_t vertices = 0;
  bool all_textured = true;
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    vertices += scene.mMeshes[m]->mNumVertices;
    all_textured = all_textured && scene.mMeshes[m]->HasTextureCoords(0);
  }
  if (vertices > kMaxVisualVertices) {
    io::ThrowInputError(source, 0,
                        "has " + std::to_string(vertices) + " vertices, more than the " +
                            std::to_string(kMaxVisualVertices) +
                            " a visual surface may have (decimate it)");
  }
  VisualSurface visual;
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[m];
    const int first = static_cast<int>(visual.positions_m.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& p = mesh.mVertices[v];
      const Vec3 x = Vec3(p.x, p.y, p.z) * length_unit_m;
      // A part of points or lines has no normals (and no triangle to draw).
      const Vec3 normal = mesh.HasNormals()
                              ? Vec3(mesh.mNormals[v].x, mesh.mNormals[v].y, mesh.mNormals[v].z)
                              : Vec3::UnitZ();
      if (!x.allFinite()) {
        io::ThrowInputError(source, 0,
                            "vertex " + std::to_string(first + static_cast<int>(v)) +
                                " has a coordinate that is not finite");
      }
      // A degenerate triangle leaves its corners' generated normals zero or NaN: those take
      // +z rather than fail (they are drawn, not simulated).
      visual.positions_m.push_back(x);
      visual.normals.push_back(normal.allFinite() && normal.norm() > 0 ? normal.normalized()
                                                                       : Vec3::UnitZ());
      if (all_textured) {
        const aiVector3D& uv = mesh.mTextureCoords[0][v];
        visual.tex_coords.emplace_back(uv.x, uv.y);
      }
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines are not drawn
      visual.triangles.push_back({first + static_cast<int>(face.mIndices[0]),
                                  first + static_cast<int>(face.mIndices[1]),
                                  first + static_cast<int>(face.mIndices[2])});
    }
  }
  if (visual.triangles.empty()) io::ThrowInputError(source, 0, "holds no triangle");
  return visual;
}

}  // namespace hapfem::mesher
