#pragma once
// VTK XML unstructured grid (.vtu) writer, ASCII, so any state opens in ParaView.

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/tet_mesh.h"

namespace hapfem::io {

struct VtuPointField {
  std::string name;               // e.g. "displacement_m"
  const Eigen::VectorXd* values;  // (3 * num_nodes), not owned
};

/// Writes the mesh's tets at the given positions (3 * num_nodes, m) with point fields.
/// @throws InputError if the file cannot be written.
void WriteVtu(const std::filesystem::path& path, const TetMesh& mesh,
              const Eigen::VectorXd& positions_m, const std::vector<VtuPointField>& fields = {});

}  // namespace hapfem::io
