#pragma once
// Scene files (TOML, configs/*.toml): mesh, material, damping, boundary, time step and solver
// settings. Every key carries its unit in its name; docs/CONFIG.md lists them all.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mesher/mesh_surface.h"
#include "mesher/tet_embedding.h"
#include "mesher/visual_surface.h"
#include "solver/box_mesh.h"
#include "solver/fem_model.h"
#include "solver/group_count.h"
#include "solver/grouped_solver.h"
#include "solver/io/config_table.h"
#include "solver/reference_solver.h"

namespace hapfem::io {

enum class SolverMethod {
  kGrouped,    // the paper's grouped corotated FEM (GroupedSolver)
  kReference,  // per-element corotated FEM (ReferenceSolver)
};

/// A scene as written in its file, checked for syntax, types and unknown keys.
struct SceneConfig {
  std::string source;               // file name (or label), for messages
  std::string text;                 // the TOML text it was parsed from
  std::optional<BoxMeshSpec> box;   // [mesh.box]; exclusive with mesh_file
  std::filesystem::path mesh_file;  // [mesh] file, resolved against the scene's folder
  // [mesh] surface (with surface_regions, surface_tets, surface_edge_m, surface_flip_normals,
  // length_unit_m): meshed at load, cached (mesher/surface_cache.h)
  std::optional<mesher::SurfaceSource> surface;
  double length_unit_m = 1.0;  // [mesh] length_unit_m: file length unit, m
  Material material;           // [material]: every tet outside the regions
  // [[material.region]]: the tets of a mesh file's physical group, of their own material.
  struct MaterialRegion {
    int physical_group = 0;
    Material material;
  };
  std::vector<MaterialRegion> material_regions;
  RayleighDamping damping;
  // Fixed regions: every node of the mesh inside one is fixed (they may overlap).
  std::vector<AxisAlignedBox> fixed_boxes;       // [[boundary.fixed_box]]
  std::vector<HalfSpace> fixed_planes;           // [[boundary.fixed_plane]]
  std::vector<Ball> fixed_spheres;               // [[boundary.fixed_sphere]]
  struct FixedSurface {                          // [[boundary.fixed_surface]]: a closed surface
    std::filesystem::path surface;               // resolved against the scene's folder
    double length_unit_m = 1.0;
  };
  std::vector<FixedSurface> fixed_surfaces;
  BoundaryConditions boundary;                   // fixed_nodes (list only), gravity, nodal forces
  SolverMethod method = SolverMethod::kGrouped;  // [solver] method
  ReferenceSolverSettings reference;             // [time] and [reference_solver]
  GroupedSolverSettings grouped;                 // [time], [groups] and [grouped_solver]
  bool auto_group_count = false;                 // [groups] count = "auto": chosen at load
  // [groups] rotation_tolerance_rad: the rotation spread "auto" chooses for and the daemon warns
  // above (group_count.h), rad.
  double group_rotation_tolerance_rad = kDefaultRotationToleranceRad;
  // [visual] surface, length_unit_m: the viewers' render mesh, bound to the tets at load.
  struct VisualSource {
    std::filesystem::path surface;  // resolved against the scene's folder
    double length_unit_m = 1.0;
  };
  std::optional<VisualSource> visual;
  KeyLines key_lines;  // where each key was set
};

/// Parses a scene. @param source names the text in errors; @param base_dir resolves a
/// relative mesh file. @throws InputError "source:line: key: what is wrong".
SceneConfig ParseSceneConfig(std::string_view toml_text, const std::string& source,
                             const std::filesystem::path& base_dir);
SceneConfig ReadSceneConfig(const std::filesystem::path& path);

/// The scene's sections of a document whose other sections the caller reads (a daemon config
/// with its scene inline). Then the caller calls root->Finish() (unknown keys of the whole
/// document) and FinishSceneConfig. @throws InputError.
SceneConfig ReadSceneSections(ConfigSection* root, const std::string& source,
                              const std::filesystem::path& base_dir);
/// Takes the document's key lines and checks the values whose ranges the solver defines, at
/// their line. @throws InputError.
void FinishSceneConfig(const ConfigDocument& document, SceneConfig* scene);

/// A render mesh carried by the tets (docs/MESHING.md, "A visual surface").
struct EmbeddedVisual {
  mesher::VisualSurface surface;
  mesher::TetEmbedding embedding;  // of surface.positions_m in the scene's mesh
};

/// A scene ready to simulate.
struct Scene {
  SceneConfig config;
  std::unique_ptr<FemModel> model;
  std::vector<std::string> warnings;  // mesh warnings, for the caller to log
  std::vector<std::string> notes;     // what loading did: a mesh.surface meshed or from the cache,
                                      // the visual surface bound
  std::optional<EmbeddedVisual> visual;  // [visual]
};

/// Builds the mesh and the model, and validates every value (material, boundary, solver
/// settings), reporting a bad one at the line that set it.
/// @throws InputError.
Scene BuildScene(SceneConfig config);
Scene LoadScene(const std::filesystem::path& path);

/// The scene's solvers, with settings errors (an impossible partition, say) reported at the
/// line of the key. With groups.count = "auto" the count is chosen by the rotation spread at the
/// equilibrium (ChooseGroupCount), reported in *choice when given. @throws InputError.
std::unique_ptr<GroupedSolver> MakeGroupedSolver(const Scene& scene,
                                                 GroupCountChoice* choice = nullptr);
std::unique_ptr<ReferenceSolver> MakeReferenceSolver(const Scene& scene);

}  // namespace hapfem::io
