#pragma once
// Splitting the tets of a mesh into groups (the paper's "local volumes").

#include <string>
#include <vector>

#include "solver/tet_mesh.h"

namespace hapfem {

enum class PartitionMethod {
  kSlabs,  // equal-width slabs along an axis, by tet centroid (the paper's beam)
  kMetis,  // METIS k-way on the tet dual graph (faces), contiguous parts: any mesh
};

struct PartitionSettings {
  PartitionMethod method = PartitionMethod::kSlabs;
  int groups = 4;     // >= 1, <= number of tets
  int slab_axis = 0;  // 0, 1, 2 = x, y, z (slabs only)
};

/// Group index of every tet.
/// @throws ValidationError ("groups.count", "groups.slab_axis") for impossible requests, and
///         for a partition with an empty or face-disconnected group.
std::vector<int> PartitionTets(const TetMesh& mesh, const PartitionSettings& settings);

/// Errors unless every group 0..groups-1 has tets and is connected through faces.
void ValidatePartition(const TetMesh& mesh, const std::vector<int>& group_of_tet, int groups);

/// The groups that use each node (through its tets), ascending, one list per node.
std::vector<std::vector<int>> GroupsOfNodes(const TetMesh& mesh,
                                            const std::vector<int>& group_of_tet);

struct GroupSummary {
  int tets = 0;
  int nodes = 0;               // node copies the group holds
  int shared_nodes = 0;        // of which also used by another group
  std::vector<int> neighbors;  // groups it shares nodes with, ascending
};

std::vector<GroupSummary> SummarizeGroups(const TetMesh& mesh, const std::vector<int>& group_of_tet,
                                          int groups);

/// One line per group: "group 0: 320 tets, 105 nodes (25 shared), neighbours 1".
std::string DescribeGroups(const std::vector<GroupSummary>& summary);

}  // namespace hapfem
