#include "solver/io/scene.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "solver/box_mesh.h"
#include "solver/io/input_error.h"
#include "solver/io/mesh_file.h"
#include "temp_file.h"

namespace hapfem::io {
namespace {

using ::testing::HasSubstr;

const std::string kConfigsDir = HAPFEM_CONFIGS_DIR;
const std::string kDataDir = HAPFEM_TEST_DATA_DIR;

// A valid scene; line numbers matter to the tests below.
const std::string kValid =
    "[mesh.box]\n"                            // 1
    "cells = [4, 1, 1]\n"                     // 2
    "size_m = [0.4, 0.1, 0.1]\n"              // 3
    "[material]\n"                            // 4
    "youngs_modulus_pa = 1.0e5\n"             // 5
    "poisson_ratio = 0.3\n"                   // 6
    "density_kg_per_m3 = 1000.0\n"            // 7
    "[boundary]\n"                            // 8
    "gravity_m_per_s2 = [0.0, 0.0, -9.81]\n"  // 9
    "fixed_nodes = [0, 5]\n"                  // 10
    "[[boundary.fixed_box]]\n"                // 11
    "min_m = [-0.01, -1.0, -1.0]\n"           // 12
    "max_m = [0.01, 1.0, 1.0]\n"              // 13
    "[[boundary.nodal_force]]\n"              // 14
    "node = 3\n"                              // 15
    "force_n = [0.0, 0.0, -1.0]\n"            // 16
    "[time]\n"                                // 17
    "timestep_s = 0.001\n"                    // 18
    "[reference_solver]\n"                    // 19
    "formulation = \"corotated\"\n"           // 20
    "pcg_max_iterations = 500\n"              // 21
    "[damping]\n"                             // 22
    "alpha_per_s = 1.0\n"                     // 23
    "[groups]\n"                              // 24
    "count = 2\n"                             // 25
    "[grouped_solver]\n"                      // 26
    "bind_mode = \"robust\"\n"                // 27
    "threads = 1\n";                          // 28

std::string WithLine(int line, const std::string& replacement) {
  std::string text = kValid;
  size_t start = 0;
  for (int i = 1; i < line; ++i) start = text.find('\n', start) + 1;
  text.replace(start, text.find('\n', start) - start, replacement);
  return text;
}

std::string LoadError(const std::string& text) {
  try {
    BuildScene(ParseSceneConfig(text, "scene.toml", "."));
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// Errors found when the solver is built (the partition) also name their line.
std::string SolverError(const std::string& text) {
  try {
    MakeGroupedSolver(BuildScene(ParseSceneConfig(text, "scene.toml", ".")));
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(SceneTest, ValidSceneBuildsItsModel) {
  const Scene scene = BuildScene(ParseSceneConfig(kValid, "scene.toml", "."));
  EXPECT_EQ(scene.config.method, SolverMethod::kGrouped);
  EXPECT_EQ(MakeGroupedSolver(scene)->num_groups(), 2);
  const FemModel& model = *scene.model;
  EXPECT_EQ(model.mesh().num_tets(), 4 * 5);
  // Box nodes at x = 0 (4 nodes: 0, 5, 10, 15) plus node 5 from the list, merged.
  EXPECT_EQ(model.boundary().fixed_nodes, (std::vector<int>{0, 5, 10, 15}));
  EXPECT_EQ(scene.config.reference.pcg.max_iterations, 500);
  EXPECT_DOUBLE_EQ(model.damping().alpha_per_s, 1.0);
  EXPECT_NEAR(model.total_mass_kg(), 4.0, 1e-12);
}

TEST(SceneTest, ShippedScenesLoad) {
  for (const char* name : {"beam.toml", "cube.toml", "beam_fine.toml", "organ.toml"}) {
    EXPECT_NO_THROW(LoadScene(kConfigsDir + "/" + name)) << name;
  }
}

TEST(SceneTest, MaterialRegionsTakeTheirPhysicalGroupsTets) {
  // The organ: tissue (group 1) at 8 kPa, the tumour (group 2) at 60 kPa, same density.
  const Scene scene = LoadScene(kConfigsDir + "/organ.toml");
  std::vector<int> groups;
  ReadMeshFile(kConfigsDir + "/organ/organ.msh", 1.0, nullptr, &groups);
  const FemModel& model = *scene.model;
  int tumour = 0;
  for (int t = 0; t < model.mesh().num_tets(); ++t) {
    const Material& m = model.material_of_tet(t);
    EXPECT_EQ(m.youngs_modulus_pa, groups[t] == 2 ? 6e4 : 8e3) << t;
    EXPECT_EQ(m.density_kg_per_m3, 1050.0);
    EXPECT_EQ(m.poisson_ratio, 0.4);
    tumour += groups[t] == 2;
  }
  EXPECT_GT(tumour, 0);
}

TEST(SceneTest, MaterialRegionsMustHoldTetsAndNotOverlap) {
  const testing::TempDir dir;
  std::filesystem::copy_file(kConfigsDir + "/organ/organ.msh", dir.path() / "organ.msh");
  const std::string head =
      "[mesh]\nfile = \"organ.msh\"\n[material]\nyoungs_modulus_pa = 8e3\npoisson_ratio = 0.4\n"
      "density_kg_per_m3 = 1050.0\n";
  const auto error = [&](const std::string& regions) {
    try {
      LoadScene(dir.Write("s.toml", head + regions));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("[[material.region]]\nphysical_group = 5\nyoungs_modulus_pa = 6e4\n"),
            (dir.path() / "s.toml").string() +
                ":8: material.region[0].physical_group = 5: no tet of the mesh is in it");
  EXPECT_EQ(error("[[material.region]]\nphysical_group = 2\nyoungs_modulus_pa = 6e4\n"
                  "[[material.region]]\nphysical_group = 2\nyoungs_modulus_pa = 7e4\n"),
            (dir.path() / "s.toml").string() +
                ":11: material.region[1].physical_group: physical group 2 is already a region "
                "(regions may not overlap)");
  EXPECT_EQ(error("[[material.region]]\nphysical_group = 2\nyoungs_modulus_pa = -1.0\n"),
            (dir.path() / "s.toml").string() +
                ":9: material.region[0].youngs_modulus_pa = -1: must be > 0");
  EXPECT_EQ(error("[[material.region]]\nphysical_group = 0\nyoungs_modulus_pa = 6e4\n"),
            (dir.path() / "s.toml").string() +
                ":8: material.region[0].physical_group: must be >= 1 (a Gmsh physical group)");
}

TEST(SceneTest, ASurfaceIsMeshedAtLoadAndThenComesFromTheCache) {
  const testing::TempDir dir;
  ASSERT_EQ(setenv("HAPFEM_CACHE_DIR", (dir.path() / "cache").c_str(), 1), 0);
  const std::string organ = kConfigsDir + "/organ/";
  const auto scene = [&](const std::string& sizing) {
    return dir.Write("s.toml", "[mesh]\nsurface = \"" + organ +
                                   "organ.obj\"\nsurface_regions = [\"" + organ +
                                   "tumour.obj\"]\n" + sizing +
                                   "\n[material]\nyoungs_modulus_pa = 8e3\npoisson_ratio = 0.4\n"
                                   "density_kg_per_m3 = 1050.0\n[[material.region]]\n"
                                   "physical_group = 2\nyoungs_modulus_pa = 6e4\n");
  };
  const Scene first = LoadScene(scene("surface_tets = 1500"));
  EXPECT_THAT(first.notes, ::testing::Contains(HasSubstr("organ.obj: meshed and cached, ")));
  const Scene second = LoadScene(scene("surface_tets = 1500"));
  EXPECT_THAT(second.notes, ::testing::Contains(HasSubstr("organ.obj: from the cache, ")));
  EXPECT_EQ(first.model->mesh().tets(), second.model->mesh().tets());
  EXPECT_NEAR(first.model->mesh().num_tets(), 1500, 150);
  EXPECT_EQ(second.model->material_of_tet(0).youngs_modulus_pa == 6e4 ||
                second.model->material_of_tet(0).youngs_modulus_pa == 8e3,
            true);
  // Another option is another mesh.
  const Scene coarser = LoadScene(scene("surface_edge_m = 0.02"));
  EXPECT_THAT(coarser.notes, ::testing::Contains(HasSubstr("meshed and cached")));
  EXPECT_LT(coarser.model->mesh().num_tets(), first.model->mesh().num_tets());
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path() / "cache"))
    files += entry.path().extension() == ".msh";
  EXPECT_EQ(files, 2);
  // A bad surface is named, as hapfem-mesh names it.
  const std::filesystem::path open =
      dir.Write("open.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\n");
  EXPECT_THAT(LoadError("[mesh]\nsurface = \"" + open.string() +
                        "\"\n[material]\nyoungs_modulus_pa = 8e3\npoisson_ratio = 0.4\n"
                        "density_kg_per_m3 = 1.0\n"),
              HasSubstr("open.obj: is not closed: 3 edges border one triangle only"));
  unsetenv("HAPFEM_CACHE_DIR");
}

TEST(SceneTest, TheOrgansVisualSurfaceIsBoundToItsTets) {
  const Scene scene = LoadScene(kConfigsDir + "/organ.toml");
  ASSERT_TRUE(scene.visual);
  const EmbeddedVisual& v = *scene.visual;
  // configs/organ/organ_visual.obj: a 5,120-triangle sphere-like surface with normals and UVs.
  EXPECT_EQ(v.surface.triangles.size(), 5120u);
  EXPECT_EQ(v.surface.positions_m.size(), 2562u);
  EXPECT_EQ(v.surface.tex_coords.size(), 2562u);
  ASSERT_EQ(v.embedding.bindings.size(), 2562u);
  // The fine surface bulges past the coarse one's flat triangles: most of it is outside the
  // tets, and none of it farther from the FEM surface than a few mm (docs/MESHING.md).
  EXPECT_GT(v.embedding.outside_count, 0);
  for (double d : v.embedding.surface_distance_m) EXPECT_LT(d, 0.004);
  EXPECT_THAT(scene.notes,
              ::testing::Contains(HasSubstr("organ_visual.obj: 2562 vertices, 5120 triangles, ")));
}

TEST(SceneTest, AVisualSurfaceNeedsAFileItCanRead) {
  const std::string base = kValid + "[visual]\n";
  EXPECT_THAT(LoadError(base), HasSubstr("visual.surface: missing"));
  EXPECT_THAT(LoadError(base + "surface = \"x.obj\"\nlength_unit_m = 0.0\n"),
              HasSubstr("visual.length_unit_m: must be > 0"));
  EXPECT_THAT(LoadError(base + "surface = \"x.obj\"\ncolour = 1\n"), HasSubstr("colour"));
  EXPECT_THAT(LoadError(base + "surface = \"no_such.obj\"\n"), HasSubstr("no_such.obj"));
  // The organ's surface given in mm as if in m: 1000 times too large, far off the body.
  const hapfem::testing::TempDir dir;
  std::filesystem::copy_file(kConfigsDir + "/organ/organ_visual.obj", dir.path() / "v.obj");
  EXPECT_THAT(LoadError(base + "surface = \"" + (dir.path() / "v.obj").string() +
                        "\"\nlength_unit_m = 1000.0\n"),
              HasSubstr("m from the FEM surface, more than a tenth of the body's size (0.4243 m "
                        "across): is visual.length_unit_m right?"));
}

// The 0.4 x 0.1 x 0.1 m box of kValid's mesh (4 x 1 x 1 cells: nodes at x = 0, 0.1, ... 0.4
// and y, z = 0, 0.1) with the given [boundary] tables.
std::vector<int> FixedNodes(const std::string& boundary) {
  const Scene scene = BuildScene(ParseSceneConfig(
      "[mesh.box]\ncells = [4, 1, 1]\nsize_m = [0.4, 0.1, 0.1]\n[material]\n"
      "youngs_modulus_pa = 1e5\npoisson_ratio = 0.3\ndensity_kg_per_m3 = 1000.0\n" +
          boundary,
      "scene.toml", "/"));
  return scene.model->boundary().fixed_nodes;
}

TEST(SceneTest, PlanesSpheresAndClosedSurfacesFixTheNodesTheyHold) {
  const TetMesh box = GenerateBoxMesh({{4, 1, 1}, Vec3(0.4, 0.1, 0.1), Vec3::Zero(), 5});
  const auto at_x = [&](std::initializer_list<double> xs) {
    std::vector<int> nodes;
    for (int i = 0; i < box.num_nodes(); ++i)
      for (double x : xs)
        if (std::abs(box.rest_positions()[i].x() - x) < 1e-12) nodes.push_back(i);
    std::sort(nodes.begin(), nodes.end());
    return nodes;
  };
  // Behind x = 0.1 (the normal points away from the fixed side); the nodes on it count.
  EXPECT_EQ(FixedNodes("[[boundary.fixed_plane]]\npoint_m = [0.1, 0, 0]\nnormal = [2, 0, 0]\n"),
            at_x({0.0, 0.1}));
  // The ball around the far end's top corner holds that node alone.
  EXPECT_EQ(FixedNodes("[[boundary.fixed_sphere]]\ncenter_m = [0.4, 0.1, 0.1]\n"
                       "radius_m = 0.01\n"),
            std::vector<int>{box.num_nodes() - 1});
  // A closed surface, a cube around the nodes at x = 0.3 and 0.4 (none on its faces).
  const hapfem::testing::TempDir dir;
  const std::filesystem::path cube =
      dir.Write("cube.obj",
                "v 0.25 -0.05 -0.05\nv 0.45 -0.05 -0.05\nv 0.45 0.15 -0.05\nv 0.25 0.15 -0.05\n"
                "v 0.25 -0.05 0.15\nv 0.45 -0.05 0.15\nv 0.45 0.15 0.15\nv 0.25 0.15 0.15\n"
                "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n");
  EXPECT_EQ(FixedNodes("[[boundary.fixed_surface]]\nsurface = \"" + cube.string() + "\"\n"),
            at_x({0.3, 0.4}));
  // Regions may overlap: a node in two is fixed once.
  EXPECT_EQ(FixedNodes("[[boundary.fixed_plane]]\npoint_m = [0.1, 0, 0]\nnormal = [1, 0, 0]\n"
                       "[[boundary.fixed_box]]\nmin_m = [-1, -1, -1]\nmax_m = [0.0, 1, 1]\n"),
            at_x({0.0, 0.1}));
}

TEST(SceneTest, AFixedRegionMustHoldANodeAndBeWellFormed) {
  const std::string head =
      "[mesh.box]\ncells = [4, 1, 1]\nsize_m = [0.4, 0.1, 0.1]\n"
      "[material]\nyoungs_modulus_pa = 1e5\npoisson_ratio = 0.3\n"
      "density_kg_per_m3 = 1000.0\n";  // 7 lines
  EXPECT_EQ(
      LoadError(head + "[[boundary.fixed_plane]]\npoint_m = [-1, 0, 0]\nnormal = [1, 0, 0]\n"),
      "scene.toml:9: boundary.fixed_plane[0] selects no node of the mesh");
  EXPECT_EQ(LoadError(head + "[[boundary.fixed_plane]]\npoint_m = [0, 0, 0]\nnormal = [0, 0, 0]\n"),
            "scene.toml:10: boundary.fixed_plane[0].normal: must not be zero");
  EXPECT_EQ(LoadError(head + "[[boundary.fixed_sphere]]\ncenter_m = [2, 0, 0]\nradius_m = 0.5\n"),
            "scene.toml:9: boundary.fixed_sphere[0] selects no node of the mesh");
  EXPECT_EQ(LoadError(head + "[[boundary.fixed_sphere]]\ncenter_m = [0, 0, 0]\nradius_m = 0\n"),
            "scene.toml:10: boundary.fixed_sphere[0].radius_m: must be > 0");
  EXPECT_THAT(LoadError(head + "[[boundary.fixed_surface]]\n"),
              HasSubstr("boundary.fixed_surface[0].surface: missing"));
  // An open surface has no inside: refused as hapfem-mesh refuses it.
  EXPECT_THAT(LoadError(head + "[[boundary.fixed_surface]]\nsurface = \"" + kDataDir +
                        "/cube_open.obj\"\n"),
              HasSubstr("cube_open.obj: is not closed"));
}

TEST(SceneTest, MeshFileIsResolvedBesideTheScene) {
  const testing::TempDir dir;
  std::string text =
      WithLine(1, "[mesh]\nfile = \"" + kDataDir + "/cube_v22.msh\"\nlength_unit_m = 0.1");
  text = text.substr(0, text.find("cells")) + text.substr(text.find("[material]"));
  const auto path = dir.Write("s.toml", text);
  const Scene scene = LoadScene(path);
  EXPECT_EQ(scene.model->mesh().num_tets(), 5);
  EXPECT_NEAR(scene.model->mesh().total_rest_volume(), 1e-3, 1e-15);
}

struct ErrorCase {
  int line;
  std::string replacement;
  std::string message;
};

class SceneErrorTest : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(SceneErrorTest, NamesTheKeyTheLineAndWhatIsAllowed) {
  const ErrorCase& c = GetParam();
  EXPECT_EQ(LoadError(WithLine(c.line, c.replacement)), c.message);
}

// Every error documented in docs/CONFIG.md.
INSTANTIATE_TEST_SUITE_P(
    DocumentedErrors, SceneErrorTest,
    ::testing::Values(
        ErrorCase{5, "youngs_modulus_pa = ",
                  "scene.toml:5: TOML syntax error: Error while parsing key-value pair: expected "
                  "value, saw '\\n'"},
        ErrorCase{5, "youngs_modulus = 1e5",
                  "scene.toml:5: unknown key 'material.youngs_modulus'; allowed in [material]: "
                  "density_kg_per_m3, poisson_ratio, region, youngs_modulus_pa"},
        ErrorCase{22, "[solver]",
                  "scene.toml:23: unknown key 'solver.alpha_per_s'; allowed in [solver]: method"},
        ErrorCase{6, "poisson_ratio = \"0.3\"",
                  "scene.toml:6: material.poisson_ratio: expected a number, got a string"},
        ErrorCase{7, "", "scene.toml: material.density_kg_per_m3: missing (kg/m^3)"},
        ErrorCase{5, "youngs_modulus_pa = -3.0",
                  "scene.toml:5: material.youngs_modulus_pa = -3: must be > 0"},
        ErrorCase{6, "poisson_ratio = 0.5",
                  "scene.toml:6: material.poisson_ratio = 0.5: must be in (-1, 0.5)"},
        ErrorCase{6, "poisson_ratio = nan", "scene.toml:6: material.poisson_ratio: must be finite"},
        ErrorCase{2, "cells = [4, 1]",
                  "scene.toml:2: mesh.box.cells: expected an array of 3 integers"},
        ErrorCase{2, "cells = [4, 0, 1]", "scene.toml:2: mesh.box.cells[1] = 0: must be >= 1"},
        ErrorCase{3, "tets_per_cell = 4",
                  "scene.toml:3: mesh.box.tets_per_cell = 4: must be 5 or 6"},
        ErrorCase{1, "[mesh]\nfile = \"x.msh\"\n[mesh.box]",
                  "scene.toml:2: mesh.file: give exactly one of [mesh.box], mesh.file and "
                  "mesh.surface"},
        ErrorCase{1, "[mesh]\nsurface = \"x.stl\"\nsurface_tets = 0\n[mesh.box]",
                  "scene.toml:2: mesh.surface: give exactly one of [mesh.box], mesh.file and "
                  "mesh.surface"},
        ErrorCase{9, "gravity_m_per_s2 = [0.0, -9.81]",
                  "scene.toml:9: boundary.gravity_m_per_s2: expected an array of 3 numbers"},
        ErrorCase{10, "fixed_nodes = [0, 99]",
                  "scene.toml:10: boundary.fixed_nodes[1] = 99: must be a node index in [0, 20)"},
        ErrorCase{10, "fixed_nodes = [0, 99999999999]",
                  "scene.toml:10: boundary.fixed_nodes: integer out of range"},
        ErrorCase{
            12, "min_m = [5.0, 5.0, 5.0]",
            "scene.toml:13: boundary.fixed_box[0].max_m: must be >= min_m in every coordinate"},
        ErrorCase{13, "max_m = [-0.005, 1.0, 1.0]",
                  "scene.toml:12: boundary.fixed_box[0] selects no node of the mesh"},
        ErrorCase{15, "nod = 3",
                  "scene.toml:15: unknown key 'boundary.nodal_force[0].nod'; allowed in "
                  "[boundary.nodal_force[0]]: force_n, node"},
        ErrorCase{15, "", "scene.toml: boundary.nodal_force[0].node: missing (node index)"},
        ErrorCase{
            15, "node = 20",
            "scene.toml:15: boundary.nodal_force[0].node = 20: must be a node index in [0, 20)"},
        ErrorCase{18, "timestep_s = 0", "scene.toml:18: time.timestep_s = 0: must be > 0"},
        ErrorCase{20, "formulation = \"grouped\"",
                  "scene.toml:20: reference_solver.formulation: 'grouped': must be \"corotated\" "
                  "or \"linear\""},
        ErrorCase{21, "pcg_max_iterations = 0",
                  "scene.toml:21: reference_solver.pcg_max_iterations = 0: must be >= 1"},
        ErrorCase{21, "pcg_relative_tolerance = 2.0",
                  "scene.toml:21: reference_solver.pcg_relative_tolerance = 2: must be in (0, 1)"},
        ErrorCase{23, "alpha_per_s = -1.0",
                  "scene.toml:23: damping.alpha_per_s = -1: must be >= 0"},
        ErrorCase{25, "count = \"many\"",
                  "scene.toml:25: groups.count: expected an integer or \"auto\", got \"many\""},
        ErrorCase{25, "count = 2.5",
                  "scene.toml:25: groups.count: expected an integer or \"auto\", got a number"},
        ErrorCase{25, "rotation_tolerance_rad = 0.0",
                  "scene.toml:25: groups.rotation_tolerance_rad = 0: must be in (0, pi/2]"},
        ErrorCase{25, "rotation_fit = \"average\"",
                  "scene.toml:25: groups.rotation_fit: 'average': must be \"shape_matching\" or "
                  "\"deformation_gradient\""},
        ErrorCase{25, "partition = \"kway\"",
                  "scene.toml:25: groups.partition: 'kway': must be \"slabs\" or \"metis\""},
        ErrorCase{25, "partition = \"k\\nway\"",
                  "scene.toml:25: groups.partition: 'k\\x0away': must be \"slabs\" or \"metis\""},
        ErrorCase{27, "bind_mode = \"faithful\"",
                  "scene.toml: grouped_solver.bind_coefficient_n_per_m = 0: must be > 0 in "
                  "faithful mode"},
        ErrorCase{28, "threads = 0",
                  "scene.toml:28: grouped_solver.threads = 0: must be in [1, 256]"},
        ErrorCase{
            23, "beta_s = 0.01",
            "scene.toml:23: damping.beta_s = 0.01: must be 0 for the grouped solver (C = alpha M "
            "keeps A_j constant)"},
        ErrorCase{4, "[materials]",
                  "scene.toml:4: unknown key 'materials'; allowed at top level: boundary, damping, "
                  "grouped_solver, groups, material, mesh, reference_solver, solver, time, visual"}));

TEST(SceneTest, ImpossiblePartitionsNameTheirLine) {
  EXPECT_EQ(SolverError(WithLine(25, "count = 99")),
            "scene.toml:25: groups.count = 99: must be in [1, 20] (the number of tets)");
  EXPECT_EQ(SolverError(WithLine(25, "count = 0")),
            "scene.toml:25: groups.count = 0: must be in [1, 20] (the number of tets)");
  // Slabs narrower than a cell: some tets of a cell land in a neighbour's slab.
  EXPECT_EQ(
      SolverError(WithLine(25, "count = 6")),
      "scene.toml:25: groups.count = 6: group 1 falls into 2 parts not connected through faces");
  EXPECT_THAT(SolverError(WithLine(25, "count = 20")),
              HasSubstr("would be empty (use fewer groups)"));
  EXPECT_EQ(SolverError(WithLine(25, "count = \"auto\"")),
            "scene.toml:25: groups.count = \"auto\": no count of 2 or more groups can partition "
            "this mesh (it needs at least 40 tets); set a count");
}

TEST(SceneTest, MissingSectionsAndFilesAreNamed) {
  EXPECT_EQ(LoadError("[mesh.box]\n"),
            "scene.toml: material: missing section [material] (the body's material)");
  EXPECT_EQ(LoadError(kValid.substr(kValid.find("[material]"))),
            "scene.toml: mesh: missing section [mesh] (a [mesh.box] or a mesh file)");
  std::string with_file = WithLine(1, "[mesh]\nfile = \"no/such.msh\"\nlength_unit_m = 0.0");
  with_file =
      with_file.substr(0, with_file.find("cells")) + with_file.substr(with_file.find("[material]"));
  EXPECT_EQ(LoadError(with_file), "scene.toml:3: mesh.length_unit_m = 0: must be > 0");
  with_file.replace(with_file.find("0.0"), 3, "1.0");
  EXPECT_EQ(LoadError(with_file),
            "./no/such.msh: cannot open mesh file (No such file or directory)");
  EXPECT_THAT(
      [] {
        try {
          LoadScene("/no/such/scene.toml");
        } catch (const InputError& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr("/no/such/scene.toml: cannot open scene file"));
}

}  // namespace
}  // namespace hapfem::io

namespace hapfem::io {
namespace {

// The robust bind's promise on every shipped scene: gaps between copies of shared nodes stay
// <= 1e-4 of the object size in motion and <= 1e-6 of it at rest.
class ShippedSceneGapTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedSceneGapTest, RobustBindKeepsCopiesTogether) {
  const Scene scene = LoadScene(kConfigsDir + "/" + GetParam());
  std::unique_ptr<GroupedSolver> solver = MakeGroupedSolver(scene);
  ASSERT_EQ(solver->settings().bind_mode, BindMode::kRobust);
  BodyState state = RestState(*scene.model);
  const double size = solver->object_size_m();
  // In motion: released from rest under gravity (the beam_fine scene costs ~8 ms a step).
  const int motion_steps = GetParam() == "beam_fine.toml" ? 60 : 300;
  double motion_gap = 0.0;
  for (int s = 0; s < motion_steps; ++s)
    motion_gap = std::max(motion_gap, solver->Step(&state).gap_m);
  EXPECT_LE(motion_gap, 1e-4 * size);
  EXPECT_EQ(solver->resets(), 0);
  if (GetParam() == "beam_fine.toml") return;  // at rest: measured by hapfem-accuracy
  // At rest: start from the reference solver's equilibrium and let the grouped solver settle.
  ASSERT_TRUE(MakeReferenceSolver(scene)->SolveStatic(&state).converged);
  double rest_gap = 0.0;
  for (int s = 0; s < 200; ++s) rest_gap = solver->Step(&state).gap_m;
  EXPECT_LE(rest_gap, 1e-6 * size);
}

INSTANTIATE_TEST_SUITE_P(Configs, ShippedSceneGapTest,
                         ::testing::Values("beam.toml", "cube.toml", "beam_fine.toml"));

}  // namespace
}  // namespace hapfem::io
