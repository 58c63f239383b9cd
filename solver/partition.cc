#include "solver/partition.h"

#include <metis.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <tuple>

#include "solver/validation.h"

namespace hapfem {
namespace {

// Slabs along `axis` by tet centroid. Each cut goes where, within kCutWindow slab widths of its
// equal-width position p, it leaves the fewest nodes shared, weighed against its distance: the
// score is shared nodes x (1 + |c - p| / slab width), least wins. On a mesh of layers a cut
// through a layer shares two planes of nodes and one between layers a single plane, so the cut
// goes between layers (each shared node is a row of F_j's products in every bind iteration);
// on any body it moves toward a thinner cross-section.
constexpr double kCutWindow = 0.4;

std::vector<int> SlabPartition(const TetMesh& mesh, int groups, int axis) {
  const double lo = mesh.bounds_min()[axis], hi = mesh.bounds_max()[axis];
  const double slab = (hi - lo) / groups;
  std::vector<double> centroid(mesh.num_tets(), 0.0);
  std::vector<double> low(mesh.num_nodes(), hi), high(mesh.num_nodes(), lo);
  for (int t = 0; t < mesh.num_tets(); ++t) {
    for (int v : mesh.tets()[t]) centroid[t] += 0.25 * mesh.rest_positions()[v][axis];
    for (int v : mesh.tets()[t]) {
      low[v] = std::min(low[v], centroid[t]);
      high[v] = std::max(high[v], centroid[t]);
    }
  }
  // A cut at c between two centroid values shares the nodes with low < c < high: those with
  // low < c less those with high < c (high >= low).
  std::sort(low.begin(), low.end());
  std::sort(high.begin(), high.end());
  const auto shared = [&](double c) {
    return (std::lower_bound(low.begin(), low.end(), c) - low.begin()) -
           (std::lower_bound(high.begin(), high.end(), c) - high.begin());
  };
  std::vector<double> values = centroid;
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  std::vector<double> cuts;
  for (int b = 1; b < groups; ++b) {
    const double p = lo + b * slab;
    double best = p, best_score = std::numeric_limits<double>::infinity();
    for (auto it = std::lower_bound(values.begin(), values.end(), p - kCutWindow * slab);
         it + 1 < values.end() && *it < p + kCutWindow * slab; ++it) {
      const double c = 0.5 * (it[0] + it[1]);
      if (std::abs(c - p) > kCutWindow * slab) continue;
      const double score = static_cast<double>(shared(c)) * (1.0 + std::abs(c - p) / slab);
      if (score < best_score) std::tie(best, best_score) = std::tie(c, score);
    }
    cuts.push_back(best);
  }
  std::vector<int> group_of_tet(mesh.num_tets());
  for (int t = 0; t < mesh.num_tets(); ++t)
    group_of_tet[t] =
        static_cast<int>(std::upper_bound(cuts.begin(), cuts.end(), centroid[t]) - cuts.begin());
  return group_of_tet;
}

std::vector<int> MetisPartition(const TetMesh& mesh, int groups) {
  std::vector<int> group_of_tet(mesh.num_tets(), 0);
  if (groups == 1) return group_of_tet;
  // Dual graph: tets are vertices, shared faces are edges.
  std::vector<idx_t> offsets(1, 0), adjacency;
  for (int t = 0; t < mesh.num_tets(); ++t) {
    for (int k = 0; k < 4; ++k)
      if (mesh.tet_neighbor(t, k) >= 0) adjacency.push_back(mesh.tet_neighbor(t, k));
    offsets.push_back(static_cast<idx_t>(adjacency.size()));
  }
  idx_t vertices = mesh.num_tets(), constraints = 1, parts = groups, cut = 0;
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_CONTIG] = 1;  // every part connected
  options[METIS_OPTION_SEED] = 1;    // reproducible
  std::vector<idx_t> part(mesh.num_tets());
  const int status =
      METIS_PartGraphKway(&vertices, &constraints, offsets.data(), adjacency.data(), nullptr,
                          nullptr, nullptr, &parts, nullptr, nullptr, options, &cut, part.data());
  if (status != METIS_OK) {
    throw ValidationError("groups.count", "groups.count = " + std::to_string(groups) +
                                              ": METIS could not partition the mesh (status " +
                                              std::to_string(status) + ")");
  }
  for (int t = 0; t < mesh.num_tets(); ++t) group_of_tet[t] = part[t];
  return group_of_tet;
}

}  // namespace

std::vector<int> PartitionTets(const TetMesh& mesh, const PartitionSettings& settings) {
  RequireValue(settings.groups >= 1 && settings.groups <= mesh.num_tets(), "groups.count",
               settings.groups,
               "in [1, " + std::to_string(mesh.num_tets()) + "] (the number of tets)");
  RequireValue(settings.slab_axis >= 0 && settings.slab_axis <= 2, "groups.slab_axis",
               settings.slab_axis, "0, 1 or 2");
  std::vector<int> group_of_tet = settings.method == PartitionMethod::kSlabs
                                      ? SlabPartition(mesh, settings.groups, settings.slab_axis)
                                      : MetisPartition(mesh, settings.groups);
  ValidatePartition(mesh, group_of_tet, settings.groups);
  return group_of_tet;
}

void ValidatePartition(const TetMesh& mesh, const std::vector<int>& group_of_tet, int groups) {
  std::vector<int> count(groups, 0);
  for (int g : group_of_tet) ++count[g];
  for (int g = 0; g < groups; ++g) {
    if (count[g] == 0) {
      throw ValidationError("groups.count", "groups.count = " + std::to_string(groups) +
                                                ": group " + std::to_string(g) +
                                                " would be empty (use fewer groups)");
    }
  }
  // Connectivity of each group through faces.
  std::vector<char> seen(mesh.num_tets(), 0);
  std::vector<int> parts(groups, 0), stack;
  for (int start = 0; start < mesh.num_tets(); ++start) {
    if (seen[start]) continue;
    const int g = group_of_tet[start];
    ++parts[g];
    seen[start] = 1;
    stack.push_back(start);
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      for (int k = 0; k < 4; ++k) {
        const int nb = mesh.tet_neighbor(t, k);
        if (nb >= 0 && !seen[nb] && group_of_tet[nb] == g) {
          seen[nb] = 1;
          stack.push_back(nb);
        }
      }
    }
  }
  for (int g = 0; g < groups; ++g) {
    if (parts[g] > 1) {
      throw ValidationError("groups.count", "groups.count = " + std::to_string(groups) +
                                                ": group " + std::to_string(g) + " falls into " +
                                                std::to_string(parts[g]) +
                                                " parts not connected through faces");
    }
  }
}

std::vector<std::vector<int>> GroupsOfNodes(const TetMesh& mesh,
                                            const std::vector<int>& group_of_tet) {
  std::vector<std::vector<int>> groups_of(mesh.num_nodes());
  for (int i = 0; i < mesh.num_nodes(); ++i) {
    std::vector<int>& groups = groups_of[i];
    for (int t : mesh.node_tets(i)) groups.push_back(group_of_tet[t]);
    std::sort(groups.begin(), groups.end());
    groups.erase(std::unique(groups.begin(), groups.end()), groups.end());
  }
  return groups_of;
}

std::vector<GroupSummary> SummarizeGroups(const TetMesh& mesh, const std::vector<int>& group_of_tet,
                                          int groups) {
  std::vector<GroupSummary> summary(groups);
  for (int g : group_of_tet) ++summary[g].tets;
  for (const std::vector<int>& node_groups : GroupsOfNodes(mesh, group_of_tet)) {
    for (int g : node_groups) {
      ++summary[g].nodes;
      if (node_groups.size() > 1) ++summary[g].shared_nodes;
      for (int h : node_groups)
        if (h != g) summary[g].neighbors.push_back(h);
    }
  }
  for (GroupSummary& s : summary) {
    std::sort(s.neighbors.begin(), s.neighbors.end());
    s.neighbors.erase(std::unique(s.neighbors.begin(), s.neighbors.end()), s.neighbors.end());
  }
  return summary;
}

std::string DescribeGroups(const std::vector<GroupSummary>& summary) {
  std::ostringstream out;
  for (size_t g = 0; g < summary.size(); ++g) {
    const GroupSummary& s = summary[g];
    out << "group " << g << ": " << s.tets << " tets, " << s.nodes << " nodes (" << s.shared_nodes
        << " shared), neighbours";
    if (s.neighbors.empty()) out << " none";
    for (size_t k = 0; k < s.neighbors.size(); ++k) out << (k ? ", " : " ") << s.neighbors[k];
    out << '\n';
  }
  return out.str();
}

}  // namespace hapfem
