#pragma once
// The one place a mesh file goes through the Open Asset Import Library: the size limit, the
// formats, the error messages. Used by the surface reader (surface_file.h) and the visual
// surface reader (visual_surface.h).

#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <filesystem>

namespace hapfem::mesher {

/// The file's scene, triangulated, every part placed (PreTransformVertices), after
/// `extra_steps` (assimp post-processing flags); owned by `importer`.
/// @param what names the file in errors ("surface file", "visual surface").
/// @throws io::InputError "file: what" for a missing, special, oversized (more than
///         io::kMaxMeshFileBytes) or unreadable file, or an unknown format.
const aiScene& ImportMeshFile(Assimp::Importer* importer, const std::filesystem::path& path,
                              const char* what, unsigned extra_steps);

}  // namespace hapfem::mesher
