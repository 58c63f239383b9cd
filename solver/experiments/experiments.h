#pragma once
// The paper's experiments ([Local Volume FEM] section 4, docs/ACCURACY.md) as reusable
// pieces: the scenes, running a solver to rest, and the error measures. Used by the accuracy
// program (bench/accuracy) and by the tests, so both measure the same thing.

#include <functional>
#include <vector>

#include "solver/body_state.h"
#include "solver/fem_model.h"
#include "solver/reference_solver.h"

namespace hapfem::experiments {

/// Fig. 2: a cantilever beam along x clamped at x = 0, every node loaded by load_factor times
/// its weight (gravity along -z scaled). E is chosen so the reference tip deflects by about
/// 17% of the length under 5x weight: large rotation, where corotation matters.
struct BeamSpec {
  std::array<int, 3> cells = {16, 4, 4};
  Vec3 size_m = Vec3(0.4, 0.1, 0.1);
  Material material = {2.5e6, 0.3, 1000.0};
  double load_factor = 5.0;
  double alpha_per_s = 30.0;  // damping for bringing dynamic solvers to rest
  int tets_per_cell = 5;
};
FemModel MakeBeam(const BeamSpec& spec);

/// The performance issue's beam (the benchmarks' Fig. 1): the same 0.4 x 0.1 x 0.1 m bar at
/// resolution k (4k x k x k cells of 6 tets, 24 k^3 tets), E = 0.5 MPa, under its own weight,
/// alpha = 2/s.
BeamSpec PerformanceBeam(int k);

/// The large-deflection cantilever (docs/ACCURACY.md "Static mode"): 1 x 0.05 x 0.05 m, clamped at
/// x = 0, under its own weight, E chosen so that q L^3 / (E I) = load_parameter (q = rho g A, the
/// weight per length; 10 drops the tip by about 0.7 L). cells along x, y, z; 5 tets per cell.
BeamSpec SlenderBeam(double load_parameter, const std::array<int, 3>& cells);

/// The SlenderBeam's static equilibrium by the reference solver (default settings) against the
/// elastica (elastica.h).
struct SlenderBeamStatic {
  StaticReport report;
  double tip_deflection_m = 0.0;  // mean tip node displacement along the load
  double elastica_m = 0.0;        // the inextensible elastica's, L = 1 m
  double ratio() const { return tip_deflection_m / elastica_m; }
};
SlenderBeamStatic SolveSlenderBeamStatic(double load_parameter, const std::array<int, 3>& cells);

/// The large-strain soft body (docs/ACCURACY.md "Soft body"): a half ellipsoid (a dome) with
/// semi-axes 0.1, 0.1 and 0.15 m standing on its clamped flat base (z = 0) under gravity, cut
/// from a box mesh of 10 x 10 x 6 cells of 5 tets (the tets whose centroid is inside: 1,580),
/// nu = 0.3, rho = 1000 kg/m^3. At E = 5 kPa its weight over its height is rho g h / E = 0.29
/// (it sags 15 mm, a tenth of its height); at 50 kPa a tenth of that.
struct SoftDomeSpec {
  double youngs_modulus_pa = 5e3;
  double alpha_per_s = 30.0;
};
FemModel MakeSoftDome(const SoftDomeSpec& spec);

/// Fig. 3: a cube hanging from its clamped top face, to be loaded by load_factor times its
/// weight (downwards, stretching it) and then released with no load at all.
struct CubeSpec {
  int cells = 6;
  double edge_m = 0.1;
  Material material = {1e6, 0.3, 1000.0};
  double load_factor = 200.0;
  double alpha_per_s = 10.0;
};
/// The model carries load_factor x gravity; scale it to 0 to release.
FemModel MakeCube(const CubeSpec& spec);

/// When a damped dynamic run counts as at rest. A slow step is not enough: at the turning point
/// of a swing every node is momentarily slow (the Fig. 2 beam's tip at the top of its swing, 0.7 %
/// off its equilibrium), and the robust bind's jitter keeps nodes moving at up to 6e-5 m/s at rest
/// (the mean of the copies moves shared nodes by part of the gap left at the tolerance each step,
/// docs/SOLVER.md). Rest is every node staying within drift_m of where it was at the start of a
/// window longer than half the slowest swing: a swing wider than that, or a creep, starts a new
/// window; the jitter (about 1e-7 m) does not.
struct RestCriterion {
  /// 1/30,000 of the Fig. 2 tip deflection: the error left is about this much (a damped
  /// approach at alpha / 2 = 15/s closes all but e^-15 of the rest in one window).
  double drift_m = 2e-6;
  /// 1 s at the 1 ms step: longer than half the period of the slowest beam here (the 1 m
  /// cantilever's first mode, about 1.8 s).
  int window_steps = 1000;
  int max_steps = 40000;
};

struct RestRun {
  int steps = 0;         // steps taken
  bool settled = false;  // the criterion held (else max_steps ran out)
};

/// Steps until `criterion` holds or its max_steps have run.
RestRun RunToRest(const std::function<void(BodyState*)>& step, BodyState* state,
                  const RestCriterion& criterion = {});

/// The nodes on the mesh's +x face (where a beam clamped at its -x end is free).
std::vector<int> TipNodes(const TetMesh& mesh);
/// Mean displacement of the given nodes from rest, m.
Vec3 MeanDisplacement(const FemModel& model, const BodyState& state, const std::vector<int>& nodes);
/// MeanDisplacement of TipNodes.
Vec3 TipDisplacement(const FemModel& model, const BodyState& state);

/// Largest distance of any node from its rest position, m.
double MaxDistanceFromRest(const FemModel& model, const BodyState& state);

struct NodeErrors {
  double max_m = 0.0;
  double rms_m = 0.0;
};
/// Distance of every node from the same node in `reference`.
NodeErrors CompareNodes(const BodyState& state, const BodyState& reference);

}  // namespace hapfem::experiments
