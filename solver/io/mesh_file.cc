#include "solver/io/mesh_file.h"

#include <cmath>

#include "solver/io/input_error.h"

namespace hapfem::io {

TetMesh BuildMeshFromFile(MeshFileData data, double length_unit_m,
                          std::vector<std::string>* warnings) {
  if (!(length_unit_m > 0) || !std::isfinite(length_unit_m)) {
    ThrowInputError(data.node_source, 0, "length unit must be finite and > 0");
  }
  for (Vec3& p : data.positions) p *= length_unit_m;
  OrientIfUniformlyNegative(data.positions, &data.tets);
  try {
    return TetMesh::Build(std::move(data.positions), std::move(data.tets), warnings);
  } catch (const MeshError& e) {
    if (e.tet() >= 0 && e.tet() < static_cast<int>(data.tet_lines.size())) {
      ThrowInputError(data.tet_source, data.tet_lines[e.tet()], e.what());
    }
    if (e.node() >= 0 && e.node() < static_cast<int>(data.node_lines.size())) {
      ThrowInputError(data.node_source, data.node_lines[e.node()], e.what());
    }
    ThrowInputError(data.tet_source, 0, e.what());
  }
}

TetMesh ReadMeshFile(const std::filesystem::path& path, double length_unit_m,
                     std::vector<std::string>* warnings, std::vector<int>* tet_physical_groups) {
  const std::string ext = path.extension().string();
  MeshFileData data;
  if (ext == ".msh") {
    data = ReadGmsh(path);
  } else if (ext == ".node" || ext == ".ele") {
    data = ReadTetgen(path);
  } else {
    ThrowInputError(
        path.string(), 0,
        "unknown mesh format '" + ext + "': expected .msh (Gmsh) or .node/.ele (TetGen)");
  }
  if (tet_physical_groups) {
    *tet_physical_groups = data.tet_physical_groups;
    tet_physical_groups->resize(data.tets.size(), 0);
  }
  return BuildMeshFromFile(std::move(data), length_unit_m, warnings);
}

}  // namespace hapfem::io
