#include "solver/io/scene.h"

#include <algorithm>
#include <cstdio>

#include "mesher/surface_cache.h"
#include "mesher/surface_check.h"
#include "mesher/surface_file.h"
#include "solver/io/input_error.h"
#include "solver/io/mesh_file.h"
#include "solver/validation.h"

namespace hapfem::io {
namespace {

// Narrowing of TOML integers to int, with the key in the message.
int ToInt(ConfigSection& section, std::string_view key, long long value) {
  if (value < INT32_MIN || value > INT32_MAX) section.Fail(key, "integer out of range");
  return static_cast<int>(value);
}

void ReadMesh(ConfigSection& root, SceneConfig* scene, const std::filesystem::path& base_dir) {
  ConfigSection mesh = root.RequiredSection("mesh", "a [mesh.box] or a mesh file");
  if (!mesh.present()) return;  // reported by root.Finish()
  std::optional<ConfigSection> box = mesh.Section("box");
  const std::optional<std::string> file = mesh.String("file");
  const std::optional<std::string> surface = mesh.String("surface");
  if (box.has_value() + file.has_value() + surface.has_value() != 1) {
    mesh.Fail(surface && !file ? "surface" : "file",
              "give exactly one of [mesh.box], mesh.file and mesh.surface");
  }
  if (box) {
    BoxMeshSpec spec;
    if (auto cells = box->IntegerList("cells")) {
      if (cells->size() != 3) box->Fail("cells", "expected an array of 3 integers");
      for (int a = 0; a < 3; ++a) spec.cells[a] = ToInt(*box, "cells", (*cells)[a]);
    }
    if (auto size = box->Vector3("size_m")) spec.size_m = *size;
    if (auto origin = box->Vector3("origin_m")) spec.origin_m = *origin;
    if (auto split = box->Integer("tets_per_cell"))
      spec.tets_per_cell = ToInt(*box, "tets_per_cell", *split);
    box->Finish();
    scene->box = spec;
  } else if (surface) {
    mesher::SurfaceSource source;
    source.surface = base_dir / *surface;
    if (auto regions = mesh.StringList("surface_regions"))
      for (const std::string& r : *regions) source.regions.push_back(base_dir / r);
    if (auto tets = mesh.Integer("surface_tets")) {
      if (*tets < 1 || *tets > mesher::kMaxTets)
        mesh.Fail("surface_tets", "must be in [1, " + std::to_string(mesher::kMaxTets) + "]");
      source.sizing.tets = static_cast<int>(*tets);
    }
    if (auto edge = mesh.Real("surface_edge_m")) {
      if (!(*edge > 0)) mesh.Fail("surface_edge_m", "must be > 0");
      if (source.sizing.tets > 0)
        mesh.Fail("surface_edge_m", "give at most one of surface_tets and surface_edge_m");
      source.sizing.edge_m = *edge;
    }
    if (auto flip = mesh.Boolean("surface_flip_normals")) source.flip_normals = *flip;
    if (auto unit = mesh.Real("length_unit_m")) source.length_unit_m = *unit;
    scene->surface = source;
  } else {
    scene->mesh_file = base_dir / *file;
    if (auto unit = mesh.Real("length_unit_m")) scene->length_unit_m = *unit;
  }
  mesh.Finish();
}

// A table naming a surface file: `surface` (required, resolved against the scene's folder) and
// `length_unit_m` (> 0), its only keys ([visual], [[boundary.fixed_surface]]).
void ReadSurfaceFileKeys(ConfigSection& table, const std::filesystem::path& base_dir,
                         const std::string& meaning, std::filesystem::path* surface,
                         double* length_unit_m) {
  const std::optional<std::string> file = table.String("surface");
  if (auto unit = table.Real("length_unit_m")) {
    if (!(*unit > 0)) table.Fail("length_unit_m", "must be > 0");
    *length_unit_m = *unit;
  }
  table.Finish();
  if (!file) table.Fail("surface", "missing: " + meaning);
  *surface = base_dir / *file;
}

void ReadVisual(ConfigSection& root, SceneConfig* scene, const std::filesystem::path& base_dir) {
  std::optional<ConfigSection> visual = root.Section("visual");
  if (!visual) return;
  SceneConfig::VisualSource source;
  ReadSurfaceFileKeys(*visual, base_dir, "the render mesh (.obj, .ply, .stl) to draw",
                      &source.surface, &source.length_unit_m);
  scene->visual = source;
}

// The note a bound visual surface leaves: its size and how far it is from the FEM's surface.
std::string DescribeVisual(const SceneConfig::VisualSource& source, const EmbeddedVisual& v) {
  const std::vector<double>& d = v.embedding.surface_distance_m;
  double max_m = 0, sum_m = 0;
  for (double x : d) {
    max_m = std::max(max_m, x);
    sum_m += x;
  }
  char distances[96];
  std::snprintf(distances, sizeof distances, "%.3f mm at most, %.3f mm on average", 1e3 * max_m,
                d.empty() ? 0.0 : 1e3 * sum_m / d.size());
  return "visual.surface " + source.surface.string() + ": " +
         std::to_string(v.surface.positions_m.size()) + " vertices, " +
         std::to_string(v.surface.triangles.size()) + " triangles, " +
         std::to_string(v.embedding.outside_count) + " outside the tets; from the FEM surface " +
         distances;
}

// A visual surface farther than this from the FEM surface, as a fraction of the mesh's bounding
// box diagonal, is refused: a unit or file mistake, which would bind by extrapolating tets far
// away (and would make the nearest-face search visit the whole grid for every vertex).
constexpr double kMaxVisualDistanceFraction = 0.1;

EmbeddedVisual EmbedVisual(const SceneConfig& config, const TetMesh& mesh,
                           std::vector<std::string>* notes) {
  const SceneConfig::VisualSource& source = *config.visual;
  EmbeddedVisual v;
  v.surface = mesher::ReadVisualSurface(source.surface, source.length_unit_m);
  const double limit_m =
      kMaxVisualDistanceFraction * (mesh.bounds_max() - mesh.bounds_min()).norm();
  const auto refuse = [&](size_t vertex, double distance_m, bool at_least) {
    const Vec3& p = v.surface.positions_m[vertex];
    char what[256];
    std::snprintf(what, sizeof what,
                  "vertex %zu at (%.4g, %.4g, %.4g) m is %s%.4g m from the FEM surface, more "
                  "than a tenth of the body's size (%.4g m across): is visual.length_unit_m "
                  "right?",
                  vertex, p.x(), p.y(), p.z(), at_least ? "at least " : "", distance_m,
                  limit_m / kMaxVisualDistanceFraction);
    ThrowInputError(config.source, config.key_lines.LineOf("visual.surface"),
                    "visual.surface " + source.surface.string() + ": " + what);
  };
  // First by the distance to the mesh's box (a lower bound, cheap), then to its surface.
  for (size_t i = 0; i < v.surface.positions_m.size(); ++i) {
    const Vec3& p = v.surface.positions_m[i];
    const double outside_box_m =
        (mesh.bounds_min() - p).cwiseMax(p - mesh.bounds_max()).cwiseMax(0.0).norm();
    if (outside_box_m > limit_m) refuse(i, outside_box_m, true);
  }
  v.embedding = mesher::EmbedPoints(mesh, v.surface.positions_m);
  const std::vector<double>& d = v.embedding.surface_distance_m;
  const auto farthest = std::max_element(d.begin(), d.end());
  if (farthest != d.end() && *farthest > limit_m)
    refuse(farthest - d.begin(), *farthest, false);
  notes->push_back(DescribeVisual(source, v));
  return v;
}

void ReadMaterial(ConfigSection& root, SceneConfig* scene) {
  ConfigSection m = root.RequiredSection("material", "the body's material");
  scene->material.youngs_modulus_pa = m.RequiredReal("youngs_modulus_pa", "Young's modulus, Pa");
  scene->material.poisson_ratio = m.RequiredReal("poisson_ratio", "in (-1, 0.5)");
  scene->material.density_kg_per_m3 = m.RequiredReal("density_kg_per_m3", "kg/m^3");
  for (ConfigSection& r : m.SectionList("region")) {
    SceneConfig::MaterialRegion region;
    region.physical_group = ToInt(
        r, "physical_group", r.RequiredInteger("physical_group", "a physical group of the mesh"));
    if (region.physical_group < 1) r.Fail("physical_group", "must be >= 1 (a Gmsh physical group)");
    // Unset keys are those of [material]: a tumour differs in stiffness, not in density.
    region.material = scene->material;
    region.material.youngs_modulus_pa = r.RequiredReal("youngs_modulus_pa", "Young's modulus, Pa");
    if (auto nu = r.Real("poisson_ratio")) region.material.poisson_ratio = *nu;
    if (auto rho = r.Real("density_kg_per_m3")) region.material.density_kg_per_m3 = *rho;
    r.Finish();
    for (const SceneConfig::MaterialRegion& other : scene->material_regions) {
      if (other.physical_group == region.physical_group)
        r.Fail("physical_group", "physical group " + std::to_string(region.physical_group) +
                                     " is already a region (regions may not overlap)");
    }
    scene->material_regions.push_back(region);
  }
  m.Finish();
  if (auto d = root.Section("damping")) {
    if (auto alpha = d->Real("alpha_per_s")) scene->damping.alpha_per_s = *alpha;
    if (auto beta = d->Real("beta_s")) scene->damping.beta_s = *beta;
    d->Finish();
  }
}

void ReadBoundary(ConfigSection& root, SceneConfig* scene, const std::filesystem::path& base_dir) {
  std::optional<ConfigSection> b = root.Section("boundary");
  if (!b) return;
  if (auto g = b->Vector3("gravity_m_per_s2")) scene->boundary.gravity_m_per_s2 = *g;
  if (auto nodes = b->IntegerList("fixed_nodes")) {
    for (long long n : *nodes) scene->boundary.fixed_nodes.push_back(ToInt(*b, "fixed_nodes", n));
  }
  for (ConfigSection& box : b->SectionList("fixed_box")) {
    AxisAlignedBox aabb;
    aabb.min_m = box.RequiredVector3("min_m", "box corner, m");
    aabb.max_m = box.RequiredVector3("max_m", "box corner, m");
    box.Finish();
    if (!(aabb.min_m.array() <= aabb.max_m.array()).all()) {
      box.Fail("max_m", "must be >= min_m in every coordinate");
    }
    scene->fixed_boxes.push_back(aabb);
  }
  for (ConfigSection& plane : b->SectionList("fixed_plane")) {
    HalfSpace h;
    h.point_m = plane.RequiredVector3("point_m", "a point of the plane, m");
    const Vec3 normal = plane.RequiredVector3("normal", "out of the fixed side");
    plane.Finish();
    if (!(normal.norm() > 0)) plane.Fail("normal", "must not be zero");
    h.normal = normal.normalized();
    scene->fixed_planes.push_back(h);
  }
  for (ConfigSection& sphere : b->SectionList("fixed_sphere")) {
    Ball ball;
    ball.center_m = sphere.RequiredVector3("center_m", "the centre, m");
    ball.radius_m = sphere.RequiredReal("radius_m", "m");
    sphere.Finish();
    if (!(ball.radius_m > 0)) sphere.Fail("radius_m", "must be > 0");
    scene->fixed_spheres.push_back(ball);
  }
  for (ConfigSection& surface : b->SectionList("fixed_surface")) {
    SceneConfig::FixedSurface fixed;
    ReadSurfaceFileKeys(surface, base_dir, "a closed surface (.stl, .obj, .ply)", &fixed.surface,
                        &fixed.length_unit_m);
    scene->fixed_surfaces.push_back(fixed);
  }
  for (ConfigSection& f : b->SectionList("nodal_force")) {
    NodalForce force;
    force.node = ToInt(f, "node", f.RequiredInteger("node", "node index"));
    force.force_n = f.RequiredVector3("force_n", "force, N");
    f.Finish();
    scene->boundary.nodal_forces.push_back(force);
  }
  b->Finish();
}

template <typename Enum>
Enum Choice(ConfigSection& section, std::string_view key, Enum current,
            std::initializer_list<std::pair<const char*, Enum>> choices) {
  const std::optional<std::string> value = section.String(key);
  if (!value) return current;
  std::string allowed;
  for (const auto& [name, e] : choices) {
    if (*value == name) return e;
    allowed += std::string(allowed.empty() ? "" : " or ") + "\"" + name + "\"";
  }
  section.Fail(key, "'" + *value + "': must be " + allowed);
}

void ReadGrouped(ConfigSection& root, SceneConfig* scene) {
  GroupedSolverSettings& g = scene->grouped;
  if (auto groups = root.Section("groups")) {
    long long count = 0;
    if (groups->IntegerOrWord("count", "auto", &count, &scene->auto_group_count) &&
        !scene->auto_group_count) {
      g.partition.groups = ToInt(*groups, "count", count);
    }
    g.partition.method =
        Choice(*groups, "partition", g.partition.method,
               {{"slabs", PartitionMethod::kSlabs}, {"metis", PartitionMethod::kMetis}});
    g.partition.slab_axis =
        Choice(*groups, "slab_axis", g.partition.slab_axis, {{"x", 0}, {"y", 1}, {"z", 2}});
    g.rotation_fit = Choice(*groups, "rotation_fit", g.rotation_fit,
                            {{"shape_matching", RotationFit::kShapeMatching},
                             {"deformation_gradient", RotationFit::kDeformationGradient}});
    if (auto tol = groups->Real("rotation_tolerance_rad"))
      scene->group_rotation_tolerance_rad = *tol;
    groups->Finish();
  }
  std::optional<ConfigSection> s = root.Section("grouped_solver");
  if (!s) return;
  g.bind_mode = Choice(*s, "bind_mode", g.bind_mode,
                       {{"robust", BindMode::kRobust}, {"faithful", BindMode::kFaithful}});
  if (auto k = s->Real("bind_coefficient_n_per_m")) g.bind_coefficient_n_per_m = *k;
  g.factor_precision =
      Choice(*s, "factor_precision", g.factor_precision,
             {{"double", FactorPrecision::kDouble}, {"single", FactorPrecision::kSingle}});
  const auto read_int = [&](const char* key, int* out) {
    if (auto v = s->Integer(key)) *out = ToInt(*s, key, *v);
  };
  read_int("bind_iterations", &g.bind_iterations);
  read_int("robust_max_iterations", &g.robust_max_iterations);
  read_int("rotation_iterations", &g.rotation_iterations);
  read_int("threads", &g.threads);
  if (auto tol = s->Real("gap_tolerance_rel")) g.gap_tolerance_rel = *tol;
  if (auto v = s->Real("max_speed_m_per_s")) g.max_speed_m_per_s = *v;
  if (auto v = s->Boolean("pin_threads")) g.pin_threads = *v;
  s->Finish();
}

void ReadSolver(ConfigSection& root, SceneConfig* scene) {
  ReferenceSolverSettings& s = scene->reference;
  if (auto time = root.Section("time")) {
    if (auto dt = time->Real("timestep_s")) s.timestep_s = *dt;
    time->Finish();
  }
  scene->grouped.timestep_s = s.timestep_s;
  if (auto solver = root.Section("solver")) {
    scene->method =
        Choice(*solver, "method", scene->method,
               {{"grouped", SolverMethod::kGrouped}, {"reference", SolverMethod::kReference}});
    solver->Finish();
  }
  ReadGrouped(root, scene);
  std::optional<ConfigSection> r = root.Section("reference_solver");
  if (!r) return;
  s.formulation =
      Choice(*r, "formulation", s.formulation,
             {{"corotated", Formulation::kCorotated}, {"linear", Formulation::kLinear}});
  if (auto tol = r->Real("pcg_relative_tolerance")) s.pcg.relative_tolerance = *tol;
  if (auto it = r->Integer("pcg_max_iterations")) {
    s.pcg.max_iterations = ToInt(*r, "pcg_max_iterations", *it);
  }
  if (auto tol = r->Real("static_relative_tolerance")) s.static_relative_tolerance = *tol;
  if (auto it = r->Integer("static_max_iterations")) {
    s.static_max_iterations = ToInt(*r, "static_max_iterations", *it);
  }
  r->Finish();
}

// Runs a validation and reports a ValidationError at the line of the key it names.
template <typename Check>
void AtKeyLine(const SceneConfig& scene, Check check) {
  try {
    check();
  } catch (const ValidationError& e) {
    ThrowInputError(scene.source, scene.key_lines.LineOf(e.field()), e.what());
  }
}

// The nodes of every fixed region, each region's at least one (an empty region is an error at
// the line of its first key).
void AppendFixedRegions(const SceneConfig& config, const TetMesh& mesh, std::vector<int>* fixed) {
  const auto append = [&](const std::string& key, const char* first_key, std::vector<int> nodes) {
    if (nodes.empty()) {
      ThrowInputError(config.source, config.key_lines.LineOf(key + "." + first_key),
                      key + " selects no node of the mesh");
    }
    fixed->insert(fixed->end(), nodes.begin(), nodes.end());
  };
  const auto key = [](const char* table, size_t i) {
    return std::string("boundary.") + table + "[" + std::to_string(i) + "]";
  };
  for (size_t i = 0; i < config.fixed_boxes.size(); ++i)
    append(key("fixed_box", i), "min_m", NodesInBox(mesh, config.fixed_boxes[i]));
  for (size_t i = 0; i < config.fixed_planes.size(); ++i)
    append(key("fixed_plane", i), "point_m", NodesBehindPlane(mesh, config.fixed_planes[i]));
  for (size_t i = 0; i < config.fixed_spheres.size(); ++i)
    append(key("fixed_sphere", i), "center_m", NodesInBall(mesh, config.fixed_spheres[i]));
  for (size_t i = 0; i < config.fixed_surfaces.size(); ++i) {
    // The surface is checked as hapfem-mesh checks one (closed, manifold, outward, ...): the
    // inside of anything else is not defined.
    const SceneConfig::FixedSurface& f = config.fixed_surfaces[i];
    const mesher::SurfaceMesh surface = mesher::ReadSurfaceFile(f.surface, f.length_unit_m);
    mesher::CheckSurface(surface, f.surface.string());
    append(key("fixed_surface", i), "surface",
           NodesWhere(mesh, [&](const Vec3& p) { return mesher::Encloses(surface, {}, p); }));
  }
}

// Material 0 is [material]; region i is material i + 1, for the tets of its physical group.
MaterialRegions AssignMaterials(const SceneConfig& config,
                                const std::vector<int>& physical_groups) {
  MaterialRegions m{{config.material}, {}};
  if (config.material_regions.empty()) return m;
  m.material_of_tet.assign(physical_groups.size(), 0);
  for (size_t i = 0; i < config.material_regions.size(); ++i) {
    const SceneConfig::MaterialRegion& region = config.material_regions[i];
    const std::string key = "material.region[" + std::to_string(i) + "]";
    m.materials.push_back(region.material);
    int tets = 0;
    for (size_t t = 0; t < physical_groups.size(); ++t) {
      if (physical_groups[t] != region.physical_group) continue;
      m.material_of_tet[t] = static_cast<int>(i) + 1;
      ++tets;
    }
    if (tets == 0) {
      ThrowInputError(config.source, config.key_lines.LineOf(key + ".physical_group"),
                      key + ".physical_group = " + std::to_string(region.physical_group) +
                          ": no tet of the mesh is in it" +
                          (config.box ? " (a [mesh.box] has no physical groups: give a mesh "
                                        "file, e.g. from hapfem-mesh --region)"
                                      : ""));
    }
  }
  return m;
}

}  // namespace

SceneConfig ReadSceneSections(ConfigSection* root, const std::string& source,
                              const std::filesystem::path& base_dir) {
  SceneConfig scene;
  scene.source = source;
  ReadMesh(*root, &scene, base_dir);
  ReadVisual(*root, &scene, base_dir);
  ReadMaterial(*root, &scene);
  ReadBoundary(*root, &scene, base_dir);
  ReadSolver(*root, &scene);
  return scene;
}

void FinishSceneConfig(const ConfigDocument& document, SceneConfig* scene) {
  scene->key_lines = document.key_lines();
  // Values whose ranges the solver defines; checked here to report them at their line.
  AtKeyLine(*scene, [&] { ValidateMaterial(scene->material); });
  for (size_t i = 0; i < scene->material_regions.size(); ++i) {
    AtKeyLine(*scene, [&] {
      ValidateMaterial(scene->material_regions[i].material,
                       "material.region[" + std::to_string(i) + "]");
    });
  }
  AtKeyLine(*scene, [&] { ValidateDamping(scene->damping); });
  AtKeyLine(*scene, [&] { ValidateReferenceSolverSettings(scene->reference); });
  AtKeyLine(*scene, [&] {
    RequireValue(scene->length_unit_m > 0, "mesh.length_unit_m", scene->length_unit_m, "> 0");
  });
  AtKeyLine(*scene, [&] {
    const double tol = scene->group_rotation_tolerance_rad;
    RequireValue(tol > 0 && tol <= M_PI / 2, "groups.rotation_tolerance_rad", tol, "in (0, pi/2]");
  });
}

SceneConfig ParseSceneConfig(std::string_view toml_text, const std::string& source,
                             const std::filesystem::path& base_dir) {
  ConfigDocument document(toml_text, source);
  ConfigSection root(&document);
  SceneConfig scene = ReadSceneSections(&root, source, base_dir);
  root.Finish();
  FinishSceneConfig(document, &scene);
  scene.text = std::string(toml_text);
  return scene;
}

SceneConfig ReadSceneConfig(const std::filesystem::path& path) {
  return ParseSceneConfig(ReadWholeFile(path, "scene file", kMaxConfigFileBytes), path.string(),
                          path.parent_path());
}

Scene BuildScene(SceneConfig config) {
  Scene scene;
  std::optional<TetMesh> mesh;
  std::vector<int> physical_groups;  // of each tet, from the mesh file
  if (config.box) {
    AtKeyLine(config, [&] { mesh = GenerateBoxMesh(*config.box); });
  } else if (config.surface) {
    const mesher::CachedMesh cached =
        mesher::CachedSurfaceMesh(*config.surface, mesher::SurfaceCacheDir());
    scene.notes.push_back("mesh.surface " + config.surface->surface.string() +
                          (cached.from_cache ? ": from the cache, " : ": meshed and cached, ") +
                          cached.file.string());
    mesh = ReadMeshFile(cached.file, 1.0, &scene.warnings, &physical_groups);
  } else {
    mesh = ReadMeshFile(config.mesh_file, config.length_unit_m, &scene.warnings, &physical_groups);
  }
  const MaterialRegions materials = AssignMaterials(config, physical_groups);

  BoundaryConditions boundary = config.boundary;
  AppendFixedRegions(config, *mesh, &boundary.fixed_nodes);
  AtKeyLine(config, [&] { ValidateBoundary(boundary, *mesh); });
  std::sort(boundary.fixed_nodes.begin(), boundary.fixed_nodes.end());
  boundary.fixed_nodes.erase(std::unique(boundary.fixed_nodes.begin(), boundary.fixed_nodes.end()),
                             boundary.fixed_nodes.end());

  AtKeyLine(config, [&] {
    scene.model = std::make_unique<FemModel>(std::move(*mesh), materials, config.damping, boundary);
  });
  if (config.method == SolverMethod::kGrouped) {
    AtKeyLine(config, [&] { ValidateGroupedSolverSettings(config.grouped, *scene.model); });
  }
  if (config.visual) scene.visual = EmbedVisual(config, scene.model->mesh(), &scene.notes);
  scene.config = std::move(config);
  return scene;
}

std::unique_ptr<GroupedSolver> MakeGroupedSolver(const Scene& scene, GroupCountChoice* choice) {
  std::unique_ptr<GroupedSolver> solver;
  AtKeyLine(scene.config, [&] {
    GroupedSolverSettings settings = scene.config.grouped;
    if (scene.config.auto_group_count) {
      const GroupCountChoice chosen =
          ChooseGroupCount(*scene.model, settings.partition, settings.rotation_fit,
                           scene.config.group_rotation_tolerance_rad);
      settings.partition.groups = chosen.groups;
      if (choice) *choice = chosen;
    }
    solver = std::make_unique<GroupedSolver>(scene.model.get(), settings);
  });
  return solver;
}

std::unique_ptr<ReferenceSolver> MakeReferenceSolver(const Scene& scene) {
  std::unique_ptr<ReferenceSolver> solver;
  AtKeyLine(scene.config, [&] {
    solver = std::make_unique<ReferenceSolver>(scene.model.get(), scene.config.reference);
  });
  return solver;
}

Scene LoadScene(const std::filesystem::path& path) { return BuildScene(ReadSceneConfig(path)); }

}  // namespace hapfem::io
