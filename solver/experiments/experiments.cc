#include "solver/experiments/experiments.h"

#include <cmath>

#include "solver/box_mesh.h"
#include "solver/experiments/elastica.h"

namespace hapfem::experiments {
namespace {
constexpr double kGravity = 9.81;  // m/s^2
}

FemModel MakeBeam(const BeamSpec& spec) {
  TetMesh mesh =
      GenerateBoxMesh({spec.cells, spec.size_m, Vec3(0, -spec.size_m.y() / 2, -spec.size_m.z() / 2),
                       spec.tets_per_cell});
  BoundaryConditions bc;
  bc.gravity_m_per_s2 = Vec3(0, 0, -spec.load_factor * kGravity);
  const double slack = 1e-9 * spec.size_m.norm();
  bc.fixed_nodes = NodesInBox(mesh, {Vec3(-slack, -1e9, -1e9), Vec3(slack, 1e9, 1e9)});
  return FemModel(std::move(mesh), spec.material, {spec.alpha_per_s, 0.0}, bc);
}

BeamSpec PerformanceBeam(int k) {
  BeamSpec spec;
  spec.cells = {4 * k, k, k};
  spec.material = {5e5, 0.3, 1000.0};
  spec.load_factor = 1.0;
  spec.alpha_per_s = 2.0;
  spec.tets_per_cell = 6;
  return spec;
}

BeamSpec SlenderBeam(double load_parameter, const std::array<int, 3>& cells) {
  BeamSpec spec;
  spec.cells = cells;
  spec.size_m = Vec3(1.0, 0.05, 0.05);
  spec.load_factor = 1.0;
  const double length = spec.size_m.x(), h = spec.size_m.z();
  const double weight_per_length = spec.material.density_kg_per_m3 * kGravity * h * h;  // N/m
  const double second_moment = std::pow(h, 4) / 12.0;                                   // m^4
  spec.material.youngs_modulus_pa =
      weight_per_length * std::pow(length, 3) / (load_parameter * second_moment);
  return spec;
}

SlenderBeamStatic SolveSlenderBeamStatic(double load_parameter, const std::array<int, 3>& cells) {
  const BeamSpec spec = SlenderBeam(load_parameter, cells);
  const FemModel model = MakeBeam(spec);
  BodyState state = RestState(model);
  SlenderBeamStatic result;
  result.report = ReferenceSolver(&model, {}).SolveStatic(&state);
  result.tip_deflection_m = -TipDisplacement(model, state).z();
  result.elastica_m = SolveCantileverElastica(load_parameter).across * spec.size_m.x();
  return result;
}

FemModel MakeSoftDome(const SoftDomeSpec& spec) {
  const Vec3 semi_axes(0.1, 0.1, 0.15);
  const TetMesh box = GenerateBoxMesh({{10, 10, 6},
                                       Vec3(2 * semi_axes.x(), 2 * semi_axes.y(), semi_axes.z()),
                                       Vec3(-semi_axes.x(), -semi_axes.y(), 0.0),
                                       5});
  // Keep the tets whose centroid is inside the ellipsoid; renumber the nodes they use.
  std::vector<int> new_index(box.num_nodes(), -1);
  std::vector<Vec3> positions;
  std::vector<Tet> tets;
  for (int t = 0; t < box.num_tets(); ++t) {
    const Tet& tet = box.tets()[t];
    Vec3 centroid = Vec3::Zero();
    for (int v : tet) centroid += 0.25 * box.rest_positions()[v];
    if (centroid.cwiseQuotient(semi_axes).squaredNorm() > 1.0) continue;
    Tet kept;
    for (int k = 0; k < 4; ++k) {
      int& index = new_index[tet[k]];
      if (index < 0) {
        index = static_cast<int>(positions.size());
        positions.push_back(box.rest_positions()[tet[k]]);
      }
      kept[k] = index;
    }
    tets.push_back(kept);
  }
  TetMesh mesh = TetMesh::Build(std::move(positions), std::move(tets));
  BoundaryConditions bc;
  bc.gravity_m_per_s2 = Vec3(0, 0, -kGravity);
  bc.fixed_nodes = NodesInBox(mesh, {Vec3(-1, -1, -1e-9), Vec3(1, 1, 1e-9)});
  return FemModel(std::move(mesh), {spec.youngs_modulus_pa, 0.3, 1000.0}, {spec.alpha_per_s, 0.0},
                  bc);
}

FemModel MakeCube(const CubeSpec& spec) {
  const double h = spec.edge_m;
  TetMesh mesh = GenerateBoxMesh(
      {{spec.cells, spec.cells, spec.cells}, Vec3::Constant(h), Vec3(-h / 2, -h / 2, -h), 5});
  BoundaryConditions bc;
  bc.gravity_m_per_s2 = Vec3(0, 0, -spec.load_factor * kGravity);
  bc.fixed_nodes = NodesInBox(mesh, {Vec3(-1, -1, -1e-9 * h), Vec3(1, 1, 1)});
  return FemModel(std::move(mesh), spec.material, {spec.alpha_per_s, 0.0}, bc);
}

RestRun RunToRest(const std::function<void(BodyState*)>& step, BodyState* state,
                  const RestCriterion& criterion) {
  RestRun run;
  Eigen::VectorXd window_start = state->positions_m;
  int window_steps = 0;
  while (run.steps < criterion.max_steps) {
    step(state);
    ++run.steps;
    double moved = 0.0;
    for (Eigen::Index i = 0; i < state->positions_m.size(); i += 3) {
      moved =
          std::max(moved, (state->positions_m.segment<3>(i) - window_start.segment<3>(i)).norm());
    }
    if (moved > criterion.drift_m) {
      window_start = state->positions_m;
      window_steps = 0;
    } else if (++window_steps >= criterion.window_steps) {
      run.settled = true;
      break;
    }
  }
  return run;
}

std::vector<int> TipNodes(const TetMesh& mesh) {
  const Vec3 lo = mesh.bounds_min(), hi = mesh.bounds_max();
  const double slack = 1e-9 * (hi - lo).norm();
  return NodesInBox(
      mesh, {Vec3(hi.x() - slack, lo.y() - slack, lo.z() - slack), hi + Vec3::Constant(slack)});
}

Vec3 MeanDisplacement(const FemModel& model, const BodyState& state,
                      const std::vector<int>& nodes) {
  Vec3 sum = Vec3::Zero();
  for (int i : nodes) sum += NodeOf(state.positions_m, i) - NodeOf(model.rest_positions_m(), i);
  return sum / static_cast<double>(nodes.size());
}

Vec3 TipDisplacement(const FemModel& model, const BodyState& state) {
  return MeanDisplacement(model, state, TipNodes(model.mesh()));
}

double MaxDistanceFromRest(const FemModel& model, const BodyState& state) {
  double worst = 0.0;
  for (int i = 0; i < model.num_nodes(); ++i) {
    worst = std::max(worst,
                     (NodeOf(state.positions_m, i) - NodeOf(model.rest_positions_m(), i)).norm());
  }
  return worst;
}

NodeErrors CompareNodes(const BodyState& state, const BodyState& reference) {
  NodeErrors e;
  const Eigen::Index n = state.positions_m.size() / 3;
  double sum_sq = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double d =
        (state.positions_m.segment<3>(3 * i) - reference.positions_m.segment<3>(3 * i)).norm();
    e.max_m = std::max(e.max_m, d);
    sum_sq += d * d;
  }
  e.rms_m = std::sqrt(sum_sq / n);
  return e;
}

}  // namespace hapfem::experiments
