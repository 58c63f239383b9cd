#pragma once
// Reading tetrahedral meshes from files: Gmsh .msh (ASCII 2.2 and 4.1) and TetGen .node/.ele.

#include <filesystem>
#include <string>
#include <vector>

#include "solver/tet_mesh.h"

namespace hapfem::io {

/// What a reader found, before validation, with the source line of every node and tet.
struct MeshFileData {
  std::vector<Vec3> positions;  // in file units
  std::vector<Tet> tets;
  std::vector<int> node_lines;  // line that defined node i
  std::vector<int> tet_lines;   // line that defined tet t (in the .ele file for TetGen)
  std::vector<int> tet_physical_groups;  // Gmsh: each tet's physical group, 0 for none; else empty
  std::string node_source;      // file the nodes came from
  std::string tet_source;       // file the tets came from
};

/// Reads a mesh file, chosen by extension: .msh (Gmsh) or .node / .ele (TetGen; the other
/// file of the pair is found beside it). Positions are multiplied by length_unit_m (1 for a
/// file in metres, 0.001 for millimetres). A mesh whose tets are all negatively oriented is
/// re-oriented (some writers use the opposite vertex order); see OrientIfUniformlyNegative.
/// @param warnings receives mesh warnings (non-manifold surface, disconnected parts).
/// @param tet_physical_groups if not null, receives each tet's physical group (Gmsh; the
///        first one a tet's volume belongs to, 0 for none; all 0 for TetGen).
/// @throws InputError "file:line: what" for unreadable, malformed or invalid meshes.
TetMesh ReadMeshFile(const std::filesystem::path& path, double length_unit_m = 1.0,
                     std::vector<std::string>* warnings = nullptr,
                     std::vector<int>* tet_physical_groups = nullptr);

/// Validates reader output into a mesh; MeshErrors are rethrown naming file and line.
TetMesh BuildMeshFromFile(MeshFileData data, double length_unit_m,
                          std::vector<std::string>* warnings);

MeshFileData ReadGmsh(const std::filesystem::path& path);
/// @param path the .node or the .ele file of the pair.
MeshFileData ReadTetgen(const std::filesystem::path& path);

}  // namespace hapfem::io
