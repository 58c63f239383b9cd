#pragma once
// Filling a checked surface with tetrahedra, in process, with Gmsh's API (docs/MESHING.md).

#include <filesystem>
#include <string>
#include <vector>

#include "mesher/surface_check.h"
#include "mesher/surface_mesh.h"

namespace hapfem::mesher {

/// How fine the tetrahedra are. At most one of the two targets is set; with neither, the
/// surface's own triangles are kept as the boundary and the inside is filled to match them.
struct TetSizing {
  double edge_m = 0.0;  // target edge length, m: the surface is remeshed to it
  int tets = 0;         // target number of tets: the edge length found by a few meshings
};

/// The most tets hapfem-mesh makes: a body far beyond what any step holds at 1 kHz
/// (docs/PERFORMANCE.md), refused before Gmsh spends minutes on it.
inline constexpr int kMaxTets = 2'000'000;

struct TetrahedralMesh {
  std::vector<Vec3> positions_m;     // m
  std::vector<Tet> tets;             // positively oriented
  std::vector<int> physical_groups;  // of each tet: 1 the body, 2... regions (regions.h)
  double edge_m = 0.0;               // the edge length meshed at, m (0: the surface kept)
  int meshings = 0;                  // Gmsh runs it took (more than one to reach a tet count)
};

/// Tetrahedra filling `surface`, with `checked` what CheckSurface found; every shell becomes one
/// solid. @param source names the surface in errors. Not realtime; one call at a time per
/// process (Gmsh keeps one global model; calls are serialized).
/// @throws io::InputError for a target beyond kMaxTets or out of range, or when Gmsh fails.
TetrahedralMesh Tetrahedralize(const SurfaceMesh& surface, const SurfaceSummary& checked,
                               const TetSizing& sizing, const std::string& source);

/// Writes the tets as Gmsh 4.1 ASCII (through Gmsh), one physical volume per physical group.
/// @throws io::InputError naming the file when it cannot be written.
void WriteGmsh41(const TetrahedralMesh& mesh, const std::filesystem::path& path);

}  // namespace hapfem::mesher
