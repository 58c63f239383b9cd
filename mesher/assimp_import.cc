#include "mesher/assimp_import.h"

#include <assimp/postprocess.h>

#include <string>

#include "solver/io/input_error.h"

namespace hapfem::mesher {

const aiScene& ImportMeshFile(Assimp::Importer* importer, const std::filesystem::path& path,
                              const char* what, unsigned extra_steps) {
  const std::string source = path.string();
  const std::string text = io::ReadWholeFile(path, what, io::kMaxMeshFileBytes);
  const std::string extension = path.extension().string();
  if (extension.empty() || !importer->IsExtensionSupported(extension)) {
    io::ThrowInputError(source, 0,
                        "not a surface format this build reads (the name must end in .stl, "
                        ".obj or .ply, or another extension the Open Asset Import Library "
                        "knows)");
  }
  // PreTransformVertices places every part of the file and joins them into one list.
  const aiScene* scene =
      importer->ReadFileFromMemory(text.data(), text.size(),
                                   aiProcess_Triangulate | aiProcess_PreTransformVertices |
                                       aiProcess_ValidateDataStructure | extra_steps,
                                   extension.substr(1).c_str());
  if (!scene) {
    io::ThrowInputError(source, 0,
                        "cannot read the surface: " + std::string(importer->GetErrorString()));
  }
  return *scene;
}

}  // namespace hapfem::mesher
