#include "mesher/tetrahedralize.h"

#include <gmsh.h>

#include <cmath>
#include <map>
#include <mutex>

#include "solver/io/input_error.h"
#include "solver/tet_mesh.h"

namespace hapfem::mesher {
namespace {

// Gmsh's tets per (volume / edge^3) at a uniform target size, measured on a cube and a
// sphere (about 5 for both): the first guess of the edge length for a tet count.
constexpr double kTetsPerEdgeCubed = 5.0;
// A tet count within this fraction of the target is taken; the edge is corrected otherwise.
constexpr double kTetCountTolerance = 0.1;
constexpr int kMaxMeshings = 5;
// Dihedral angle above which classification starts a new surface patch (Gmsh's tutorial t13
// value): smooth organs stay one patch per shell where that parametrizes.
constexpr double kPatchAngleRad = 40.0 * M_PI / 180.0;

std::mutex gmsh_mutex;  // Gmsh keeps one global model

// gmsh::initialize / finalize around one use, quiet, throwing on error.
class GmshSession {
 public:
  GmshSession() {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.AbortOnError", 2);  // errors throw
  }
  ~GmshSession() { gmsh::finalize(); }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;
};

std::string LastGmshError() {
  std::string error;
  gmsh::logger::getLastError(error);
  return error.empty() ? "no message" : io::OneLine(error);
}

// One shell in a fresh Gmsh model, meshed; its nodes and tets appended to *out.
void MeshShell(const SurfaceMesh& s, const std::vector<int>& triangles, double edge_m,
               TetrahedralMesh* out) {
  gmsh::clear();
  gmsh::model::add("shell");
  std::map<int, size_t> tag_of;  // surface vertex -> Gmsh node tag (from 1)
  std::vector<size_t> tags, element_nodes;
  std::vector<double> coordinates;
  for (int t : triangles) {
    for (int v : s.triangles[t]) {
      const auto [it, added] = tag_of.try_emplace(v, tag_of.size() + 1);
      if (added) {
        tags.push_back(it->second);
        coordinates.insert(coordinates.end(), s.vertices_m[v].data(), s.vertices_m[v].data() + 3);
      }
      element_nodes.push_back(it->second);
    }
  }
  const int surface = gmsh::model::addDiscreteEntity(2);
  gmsh::model::mesh::addNodes(2, surface, tags, coordinates);
  gmsh::model::mesh::addElementsByType(surface, 2, {}, element_nodes);
  std::vector<int> surfaces = {surface};
  if (edge_m > 0) {
    // Remesh the surface to the edge length: patches that each map onto a plane.
    gmsh::model::mesh::classifySurfaces(kPatchAngleRad, true, true, M_PI);
    gmsh::model::mesh::createGeometry();
    gmsh::vectorpair patches;
    gmsh::model::getEntities(patches, 2);
    surfaces.clear();
    for (const auto& [dim, tag] : patches) surfaces.push_back(tag);
    gmsh::option::setNumber("Mesh.MeshSizeMin", edge_m);
    gmsh::option::setNumber("Mesh.MeshSizeMax", edge_m);
  }
  const int loop = gmsh::model::geo::addSurfaceLoop(surfaces);
  gmsh::model::geo::addVolume({loop});
  gmsh::model::geo::synchronize();
  gmsh::model::mesh::generate(3);

  std::vector<size_t> node_tags, tet_tags, tet_nodes;
  std::vector<double> xyz, parametric;
  gmsh::model::mesh::getNodes(node_tags, xyz, parametric);  // every node once
  gmsh::model::mesh::getElementsByType(4, tet_tags, tet_nodes);
  std::map<size_t, int> index_of;
  for (size_t k = 0; k < node_tags.size(); ++k) index_of[node_tags[k]] = -1;
  for (size_t node : tet_nodes) index_of[node] = 0;  // used by a tet
  for (size_t k = 0; k < node_tags.size(); ++k) {
    if (index_of[node_tags[k]] == -1) continue;  // on the surface only: not part of the body
    index_of[node_tags[k]] = static_cast<int>(out->positions_m.size());
    out->positions_m.emplace_back(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]);
  }
  for (size_t e = 0; e < tet_tags.size(); ++e) {
    Tet tet;
    for (int k = 0; k < 4; ++k) tet[k] = index_of.at(tet_nodes[4 * e + k]);
    const auto& x = out->positions_m;
    if (SignedTetVolume(x[tet[0]], x[tet[1]], x[tet[2]], x[tet[3]]) < 0) std::swap(tet[2], tet[3]);
    out->tets.push_back(tet);
    out->physical_groups.push_back(1);
  }
}

TetrahedralMesh MeshAll(const SurfaceMesh& s, const SurfaceSummary& checked, double edge_m,
                        const std::string& source) {
  std::vector<std::vector<int>> shells(checked.shells);
  for (size_t t = 0; t < checked.shell_of_triangle.size(); ++t)
    shells[checked.shell_of_triangle[t]].push_back(static_cast<int>(t));
  TetrahedralMesh mesh;
  mesh.edge_m = edge_m;
  try {
    for (const std::vector<int>& shell : shells) MeshShell(s, shell, edge_m, &mesh);
  } catch (...) {
    io::ThrowInputError(source, 0,
                        "Gmsh could not fill the surface with tetrahedra: " + LastGmshError());
  }
  if (mesh.tets.empty()) {
    io::ThrowInputError(source, 0,
                        "Gmsh made no tetrahedron (the surface encloses too little for the "
                        "edge length; give a smaller --edge-m or a larger --tets)");
  }
  return mesh;
}

}  // namespace

TetrahedralMesh Tetrahedralize(const SurfaceMesh& surface, const SurfaceSummary& checked,
                               const TetSizing& sizing, const std::string& source) {
  const auto refuse_count = [&](double tets, const std::string& why) {
    io::ThrowInputError(source, 0,
                        why + " about " + std::to_string(static_cast<long long>(tets)) +
                            " tets, more than the " + std::to_string(kMaxTets) +
                            " hapfem-mesh makes; give a larger edge or fewer tets");
  };
  if (sizing.edge_m != 0 && !(sizing.edge_m > 0 && std::isfinite(sizing.edge_m)))
    io::ThrowInputError(source, 0, "the edge length must be a positive number of metres");
  if (sizing.tets < 0) io::ThrowInputError(source, 0, "the tet count must be positive");
  if (sizing.tets > kMaxTets) refuse_count(sizing.tets, "asked for");
  if (sizing.edge_m > 0 &&
      kTetsPerEdgeCubed * checked.volume_m3 / std::pow(sizing.edge_m, 3) > 2.0 * kMaxTets) {
    refuse_count(kTetsPerEdgeCubed * checked.volume_m3 / std::pow(sizing.edge_m, 3),
                 "that edge length would make");
  }

  const std::lock_guard<std::mutex> lock(gmsh_mutex);
  const GmshSession session;
  if (sizing.tets == 0) {
    TetrahedralMesh mesh = MeshAll(surface, checked, sizing.edge_m, source);
    mesh.meshings = 1;
    return mesh;
  }
  // A tet count: guess the edge from the volume, then correct it by the count it gave.
  double edge_m = std::cbrt(kTetsPerEdgeCubed * checked.volume_m3 / sizing.tets);
  TetrahedralMesh mesh;
  for (int meshing = 1; meshing <= kMaxMeshings; ++meshing) {
    mesh = MeshAll(surface, checked, edge_m, source);
    mesh.meshings = meshing;
    const double ratio = static_cast<double>(mesh.tets.size()) / sizing.tets;
    if (std::abs(ratio - 1.0) <= kTetCountTolerance) break;
    edge_m *= std::cbrt(ratio);
  }
  return mesh;
}

void WriteGmsh41(const TetrahedralMesh& mesh, const std::filesystem::path& path) {
  const std::lock_guard<std::mutex> lock(gmsh_mutex);
  const GmshSession session;
  try {
    gmsh::model::add("body");
    // One discrete volume per physical group, the nodes on the first.
    std::map<int, std::vector<size_t>> nodes_of_group;
    for (size_t t = 0; t < mesh.tets.size(); ++t)
      for (int v : mesh.tets[t]) nodes_of_group[mesh.physical_groups[t]].push_back(v + size_t{1});
    std::vector<size_t> tags(mesh.positions_m.size());
    std::vector<double> coordinates;
    for (size_t i = 0; i < mesh.positions_m.size(); ++i) {
      tags[i] = i + 1;
      coordinates.insert(coordinates.end(), mesh.positions_m[i].data(),
                         mesh.positions_m[i].data() + 3);
    }
    bool first = true;
    for (const auto& [group, nodes] : nodes_of_group) {
      const int volume = gmsh::model::addDiscreteEntity(3);
      if (first) gmsh::model::mesh::addNodes(3, volume, tags, coordinates);
      first = false;
      gmsh::model::mesh::addElementsByType(volume, 4, {}, nodes);
      gmsh::model::addPhysicalGroup(3, {volume}, group);
    }
    gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
    gmsh::option::setNumber("Mesh.Binary", 0);
    gmsh::write(path.string());
  } catch (...) {
    io::ThrowInputError(path.string(), 0, "cannot write the mesh: " + LastGmshError());
  }
}

}  // namespace hapfem::mesher
