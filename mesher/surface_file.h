#pragma once
// Reading triangle surfaces: STL (binary and ASCII), OBJ and PLY, and whatever else the Open
// Asset Import Library reads (docs/MESHING.md says which formats are tested).

#include <filesystem>

#include "mesher/surface_mesh.h"

namespace hapfem::mesher {

/// The file's triangles (polygons split into triangles, every part of the file in its placed
/// position) with coincident vertices merged (an STL repeats each vertex in every facet).
/// @param length_unit_m metres per file unit (0.001 for millimetres), > 0.
/// @throws io::InputError "file: what" for a missing, special, oversized (more than
///         io::kMaxMeshFileBytes) or unreadable file, an unknown format, non-finite
///         coordinates, or a file without triangles.
SurfaceMesh ReadSurfaceFile(const std::filesystem::path& path, double length_unit_m = 1.0);

}  // namespace hapfem::mesher
