// hapfem-haptics: issue 7's proof of the haptic contact, as numbers (docs/HAPTICS.md).
//   static     the reported force, applied as an external load on the same nodes, gives the
//              same displacement; frictionless, it lies along the surface's normal
//   stiffness  the reported 3x3 stiffness predicts the force change of a small probe move
//   stroke     a stroke across the surface at 0.1 m/s: the largest tick-to-tick force change
//   onset      a sphere lowered at 1 cm/s: its distance to the surface when the force begins
//   grasp      the beam's top held and lifted 5 mm: the force as a load, its direction and
//              stiffness, its end when let go
//   passivity  a simulated device over a simulated network delay: passive and settled, per
//              device, delay, coupling stiffness and rendering (the force alone, the local
//              model, the local model with the passivity controller)
// Everything runs in process on the scene (configs/beam.toml by default, with its damping
// raised to --alpha so that the quasi-static checks settle in a second or two).
//   build/release/bench/haptics/hapfem-haptics [--json FILE] [--quick]

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench/haptics/device_run.h"
#include "bench/haptics/haptic_rig.h"

namespace hapfem::haptics {
namespace {

constexpr double kRadius = 0.01;      // m: a stylus ball
constexpr double kCoupling = 1000.0;  // N/m for the quasi-static checks
constexpr int kSettleTicks = 2000;
// The onset check's tool: the daemon's default probe (configs/default.toml [probe]).
constexpr double kOnsetRadius = 0.02, kOnsetCoupling = 2000.0;

struct Options {
  std::string scene = "configs/beam.toml";
  double alpha_per_s = 30.0;
  std::string json_path;
  bool quick = false;
};

io::SceneConfig LoadConfig(const Options& o) {
  std::ifstream in(o.scene);
  if (!in) throw std::runtime_error(o.scene + ": cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  io::SceneConfig config = io::ParseSceneConfig(text.str(), o.scene, "configs");
  config.damping.alpha_per_s = o.alpha_per_s;
  return config;
}

// The probe settled at `depth_m` below the (sagged) surface at (x, y): rig, drive and result.
struct Pressed {
  ProbeDrive drive;
  ProbeResult result;
};

// The body must have settled without a probe (HapticRig::Settle).
Pressed PressAndSettle(HapticRig* rig, double x, double y, double depth_m) {
  const double surface = rig->SurfaceZ(x, y);
  Pressed p;
  // From 2 mm above to the depth over 200 ticks, then held.
  for (int t = 0; t <= 200; ++t) {
    p.drive =
        SphereDrive(x, y, surface, -0.002 + (depth_m + 0.002) * t / 200.0, kRadius, kCoupling);
    p.result = rig->Step(p.drive);
  }
  for (int t = 0; t < kSettleTicks; ++t) p.result = rig->Step(p.drive);
  return p;
}

// The displacement the node forces give as a load on a body without a probe (with the scene's
// own loads), against the contact's, relative to the largest: the static check's measure.
double LoadDifference(const io::SceneConfig& config, HapticRig* rig) {
  const Eigen::VectorXd load = rig->contact().node_forces();
  io::Scene scene = io::BuildScene(config);
  std::unique_ptr<GroupedSolver> loaded = io::MakeGroupedSolver(scene);
  loaded->set_contact_forces(&load);
  BodyState state = RestState(*scene.model);
  for (int t = 0; t < 2 * kSettleTicks; ++t) loaded->Step(&state);
  HapticRig unloaded(config, {});
  unloaded.Settle(2 * kSettleTicks);
  const Eigen::VectorXd by_contact = rig->state().positions_m - unloaded.state().positions_m;
  const Eigen::VectorXd by_load = state.positions_m - unloaded.state().positions_m;
  return (by_contact - by_load).lpNorm<Eigen::Infinity>() / by_contact.lpNorm<Eigen::Infinity>();
}

struct StaticCheck {
  double force_n, displacement_difference_rel, normal_angle_rad;
  int contacts;
};

StaticCheck RunStatic(const io::SceneConfig& config) {
  HapticRig rig(config, {});
  rig.Settle(kSettleTicks);
  Pressed p = PressAndSettle(&rig, 0.2, 0.0, 0.005);
  StaticCheck c;
  c.force_n = p.result.force_n.norm();
  c.displacement_difference_rel = LoadDifference(config, &rig);
  // The surface's normal under the probe: the strongest contact's.
  const Vec3 normal = p.result.reported > 0 ? p.result.contacts[0].normal : Vec3::UnitZ();
  c.normal_angle_rad = std::acos(std::clamp(p.result.force_n.normalized().dot(normal), -1.0, 1.0));
  c.contacts = p.result.contact_count;
  return c;
}

struct StiffnessCheck {
  std::string direction;
  double move_m, predicted_n, measured_n, error_rel;
};

StiffnessCheck RunStiffness(const io::SceneConfig& config, const Vec3& move, std::string name) {
  HapticRig rig(config, {});
  rig.Settle(kSettleTicks);
  Pressed p = PressAndSettle(&rig, 0.2, 0.0, 0.005);
  const ProbeResult before = p.result;
  ProbeDrive moved = p.drive;
  moved.position_m += move;
  ProbeResult after;
  for (int t = 0; t < kSettleTicks; ++t) after = rig.Step(moved);
  const Vec3 predicted = before.stiffness_n_per_m * move;
  const Vec3 measured = after.force_n - before.force_n;
  return {std::move(name), move.norm(), predicted.norm(), measured.norm(),
          (predicted - measured).norm() / measured.norm()};
}

struct StrokeCheck {
  double speed_m_per_s, mean_force_n, max_change_n_per_tick;
};

StrokeCheck RunStroke(const io::SceneConfig& config) {
  // Along the beam at 3 mm below its sagged surface (its height sampled before the press).
  HapticRig rig(config, {});
  rig.Settle(kSettleTicks);
  const double speed = 0.1, dt = rig.timestep_s(), x0 = 0.1, depth = 0.003;
  const int ticks = static_cast<int>(0.2 / speed / dt);  // 20 cm along the beam
  std::vector<double> surface(ticks + 1);
  for (int t = 0; t <= ticks; ++t) surface[t] = rig.SurfaceZ(x0 + speed * dt * t, 0.0);
  Pressed p = PressAndSettle(&rig, x0, 0.0, depth);
  StrokeCheck c{speed, 0.0, 0.0};
  Vec3 last = p.result.force_n;
  for (int t = 1; t <= ticks; ++t) {
    ProbeDrive d = SphereDrive(x0 + speed * dt * t, 0.0, surface[t], depth, kRadius, kCoupling);
    d.velocity_m_per_s = Vec3(speed, 0, (surface[t] - surface[t - 1]) / dt);
    const ProbeResult r = rig.Step(d);
    c.max_change_n_per_tick = std::max(c.max_change_n_per_tick, (r.force_n - last).norm());
    c.mean_force_n += r.force_n.norm() / ticks;
    last = r.force_n;
  }
  return c;
}

struct GraspCheck {
  double lift_m, force_n, static_error_rel, stiffness_error_rel, stiffness_error_along_lift_rel;
  bool force_toward_body;
  int held_points, release_ticks;
};

// Grasping the beam's top at x = 0.3 m (the tool pressed 1 mm in, then the grasp held) and
// lifting it 5 mm: the force as a load, its direction, its stiffness for a further 0.5 mm lift,
// and the ticks until it is gone after the grasp is let up.
GraspCheck RunGrasp(const io::SceneConfig& config) {
  constexpr double kLift = 0.005, kMore = 0.0005;
  HapticRig rig(config, {});
  rig.Settle(kSettleTicks);
  Pressed p = PressAndSettle(&rig, 0.3, 0.0, 0.001);
  ProbeDrive d = p.drive;
  d.grasp = true;
  const Vec3 grasped = d.position_m;
  for (int t = 1; t <= 500; ++t) {
    d.position_m = grasped + Vec3(0, 0, kLift * t / 500.0);
    p.result = rig.Step(d);
  }
  for (int t = 0; t < kSettleTicks; ++t) p.result = rig.Step(d);
  GraspCheck c{};
  c.lift_m = kLift;
  c.force_n = p.result.force_n.norm();
  c.held_points = p.result.contact_count;
  c.force_toward_body = p.result.grasping && p.result.force_n.z() < 0;
  c.static_error_rel = LoadDifference(config, &rig);
  // A further 0.5 mm lift, settled: the change the stiffness predicted.
  const ProbeResult before = p.result;
  d.position_m.z() += kMore;
  ProbeResult after;
  for (int t = 0; t < kSettleTicks; ++t) after = rig.Step(d);
  const Vec3 predicted = before.stiffness_n_per_m * Vec3(0, 0, kMore);
  const Vec3 measured = after.force_n - before.force_n;
  c.stiffness_error_rel = (predicted - measured).norm() / measured.norm();
  c.stiffness_error_along_lift_rel =
      std::abs(predicted.z() - measured.z()) / std::abs(measured.z());
  // Let go: the ticks until no force is left.
  d.grasp = false;
  for (c.release_ticks = 1; c.release_ticks <= 1000; ++c.release_ticks)
    if (rig.Step(d).force_n.norm() < 1e-6) break;
  return c;
}

struct OnsetCheck {
  double speed_m_per_s, radius_m, gap_at_onset_m, force_at_onset_n;
};

// The tool's distance to the body's surface at this tick: the nearest point of any surface
// triangle to the sphere's centre, less the radius.
double SurfaceGap(const HapticRig& rig, const Vec3& centre, double radius_m) {
  double nearest = std::numeric_limits<double>::infinity();
  const BodyState& state = rig.state();
  for (const Triangle& t : rig.model().mesh().surface()) {
    double w[3];
    const Vec3 p =
        ClosestPointOnTriangle(centre, NodeOf(state.positions_m, t[0]),
                               NodeOf(state.positions_m, t[1]), NodeOf(state.positions_m, t[2]), w);
    nearest = std::min(nearest, (p - centre).norm());
  }
  return nearest - radius_m;
}

// A sphere lowered slowly onto the settled beam: the gap between it and the body's surface
// (the same tick's, as the frames show it) when its force first becomes nonzero.
OnsetCheck RunOnset(const io::SceneConfig& config, double radius_m, double coupling_n_per_m) {
  HapticRig rig(config, {});
  rig.Settle(kSettleTicks);
  const double speed = 0.01, dt = rig.timestep_s(), x = 0.2, y = 0.0;
  const double start = rig.SurfaceZ(x, y) + radius_m + 0.005;
  OnsetCheck c{speed, radius_m, 0, 0};
  for (int t = 0; t < 2000; ++t) {
    ProbeDrive d = SphereDrive(x, y, start - radius_m, speed * dt * t, radius_m, coupling_n_per_m);
    d.velocity_m_per_s = Vec3(0, 0, -speed);
    const ProbeResult r = rig.Step(d);
    if (r.force_n.norm() > 0) {
      c.gap_at_onset_m = SurfaceGap(rig, d.position_m, radius_m);
      c.force_at_onset_n = r.force_n.norm();
      break;
    }
  }
  return c;
}

struct StabilityCell {
  std::string device;
  int delay_ms;
  Rendering rendering;
  double coupling_n_per_m;
  DeviceRunResult run;
};

constexpr Rendering kRenderings[] = {Rendering::kModelPassivity, Rendering::kModel,
                                     Rendering::kForce};

std::vector<StabilityCell> RunStability(const io::SceneConfig& config, bool quick) {
  // The simulated Touch and omega.x of hapfem-device (clients/simulated_device.h).
  const std::vector<DeviceModel> devices = {{"touch", client::SimulatedDeviceSettings()},
                                            {"omega", client::SimulatedOmegaSettings()}};
  const std::vector<int> delays = {0, 1, 5, 20};
  std::vector<StabilityCell> cells;
  HapticRig settled(config, {});
  settled.Settle(kSettleTicks);
  for (const DeviceModel& device : devices) {
    std::vector<double> couplings;
    const double limit = device.device.info.max_stiffness_n_per_m;
    for (double k = 100; k < limit; k *= 2) couplings.push_back(k);
    couplings.push_back(limit);
    if (quick) couplings = {limit};
    for (int delay : delays) {
      for (Rendering rendering : kRenderings) {
        for (double k : couplings) {
          HapticRig rig(config, {});
          rig.state() = settled.state();
          DeviceRunSettings s;
          s.delay_ticks = delay;
          s.coupling_n_per_m = k;
          s.rendering = rendering;
          s.radius_m = kRadius;
          cells.push_back({device.name, delay, rendering, k, RunDevice(&rig, device, s)});
        }
      }
    }
  }
  return cells;
}

std::string Json(const StaticCheck& st, const std::vector<StiffnessCheck>& stiffness,
                 const StrokeCheck& stroke, const OnsetCheck& onset, const GraspCheck& grasp,
                 const std::vector<StabilityCell>& cells) {
  std::ostringstream o;
  o.precision(6);
  o << "{\n  \"static\": {\"force_n\": " << st.force_n
    << ", \"displacement_difference_rel\": " << st.displacement_difference_rel
    << ", \"normal_angle_rad\": " << st.normal_angle_rad << ", \"contacts\": " << st.contacts
    << ", \"bound_rel\": 0.02},\n  \"stiffness\": [";
  for (size_t i = 0; i < stiffness.size(); ++i) {
    const StiffnessCheck& s = stiffness[i];
    o << (i ? ", " : "") << "{\"direction\": \"" << s.direction << "\", \"move_m\": " << s.move_m
      << ", \"predicted_n\": " << s.predicted_n << ", \"measured_n\": " << s.measured_n
      << ", \"error_rel\": " << s.error_rel << ", \"bound_rel\": 0.05}";
  }
  o << "],\n  \"stroke\": {\"speed_m_per_s\": " << stroke.speed_m_per_s
    << ", \"mean_force_n\": " << stroke.mean_force_n
    << ", \"max_change_n_per_tick\": " << stroke.max_change_n_per_tick
    << ", \"clamp_n_per_tick\": 1.0},\n  \"onset\": {\"speed_m_per_s\": " << onset.speed_m_per_s
    << ", \"radius_m\": " << onset.radius_m << ", \"gap_at_onset_m\": " << onset.gap_at_onset_m
    << ", \"force_at_onset_n\": " << onset.force_at_onset_n
    << ", \"bound_m\": 1e-4},\n  \"grasp\": {\"lift_m\": " << grasp.lift_m
    << ", \"force_n\": " << grasp.force_n << ", \"held_points\": " << grasp.held_points
    << ", \"static_error_rel\": " << grasp.static_error_rel
    << ", \"stiffness_error_rel\": " << grasp.stiffness_error_rel
    << ", \"stiffness_error_along_lift_rel\": " << grasp.stiffness_error_along_lift_rel
    << ", \"force_toward_body\": " << (grasp.force_toward_body ? "true" : "false")
    << ", \"release_ticks\": " << grasp.release_ticks
    << ", \"static_bound_rel\": 0.02, \"stiffness_bound_rel\": 0.05},\n  \"passivity\": [\n";
  for (size_t i = 0; i < cells.size(); ++i) {
    const StabilityCell& c = cells[i];
    o << "    {\"device\": \"" << c.device << "\", \"delay_ms\": " << c.delay_ms
      << ", \"renderer\": \"" << ToString(c.rendering) << "\""
      << ", \"coupling_n_per_m\": " << c.coupling_n_per_m << ", \"energy_j\": " << c.run.energy_j
      << ", \"hold_swing_m\": " << c.run.hold_swing_m
      << ", \"hold_force_n\": " << c.run.hold_force_n << ", \"max_force_n\": " << c.run.max_force_n
      << ", \"dissipated_j\": " << c.run.dissipated_j
      << ", \"stable\": " << (c.run.stable() ? "true" : "false") << "}"
      << (i + 1 < cells.size() ? "," : "") << "\n";
  }
  o << "  ]\n}\n";
  return o.str();
}

void PrintSummary(const StaticCheck& st, const std::vector<StiffnessCheck>& stiffness,
                  const StrokeCheck& stroke, const OnsetCheck& onset, const GraspCheck& grasp,
                  const std::vector<StabilityCell>& cells) {
  std::fprintf(stderr,
               "static: force %.3f N, displacement differs by %.4f %% (bound 2 %%), "
               "force-normal angle %.2e rad, %d contacts\n",
               st.force_n, 100 * st.displacement_difference_rel, st.normal_angle_rad, st.contacts);
  for (const StiffnessCheck& s : stiffness)
    std::fprintf(stderr,
                 "stiffness, %s move of %.1f mm: predicted %.4f N, measured %.4f N, "
                 "off by %.2f %% (bound 5 %%)\n",
                 s.direction.c_str(), 1e3 * s.move_m, s.predicted_n, s.measured_n,
                 100 * s.error_rel);
  std::fprintf(stderr,
               "stroke at %.2f m/s: mean force %.3f N, largest change %.4f N per tick "
               "(clamp 1 N)\n",
               stroke.speed_m_per_s, stroke.mean_force_n, stroke.max_change_n_per_tick);
  std::fprintf(stderr,
               "onset: a %.0f mm sphere lowered at %.0f mm/s first feels %.4f N %.4f mm from the "
               "surface (bound 0.1 mm)\n",
               1e3 * onset.radius_m, 1e3 * onset.speed_m_per_s, onset.force_at_onset_n,
               1e3 * onset.gap_at_onset_m);
  std::fprintf(stderr,
               "grasp: lifted %.0f mm, %.3f N %s on %d held points; as a load the displacement "
               "differs by %.4f %% (bound 2 %%); a further 0.5 mm predicted within %.2f %% "
               "(bound 5 %%; along the lift %.2f %%); let go, no force after %d ticks\n",
               1e3 * grasp.lift_m, grasp.force_n,
               grasp.force_toward_body ? "toward the body" : "NOT toward the body",
               grasp.held_points, 100 * grasp.static_error_rel, 100 * grasp.stiffness_error_rel,
               100 * grasp.stiffness_error_along_lift_rel, grasp.release_ticks);
  std::fprintf(stderr, "passivity: highest stable coupling stiffness, N/m (passive and settled)\n");
  std::fprintf(stderr, "  %-6s %8s", "device", "delay");
  for (Rendering rendering : kRenderings) std::fprintf(stderr, " %16s", ToString(rendering));
  std::fprintf(stderr, "\n");
  for (size_t i = 0; i < cells.size();) {
    const StabilityCell& head = cells[i];
    double best[std::size(kRenderings)] = {};
    size_t j = i;
    for (; j < cells.size() && cells[j].device == head.device && cells[j].delay_ms == head.delay_ms;
         ++j) {
      const StabilityCell& c = cells[j];
      double& b = best[static_cast<size_t>(
          std::find(std::begin(kRenderings), std::end(kRenderings), c.rendering) -
          std::begin(kRenderings))];
      if (c.run.stable()) b = std::max(b, c.coupling_n_per_m);
    }
    std::fprintf(stderr, "  %-6s %5d ms", head.device.c_str(), head.delay_ms);
    for (double b : best) std::fprintf(stderr, " %16.0f", b);
    std::fprintf(stderr, "\n");
    i = j;
  }
}

}  // namespace
}  // namespace hapfem::haptics

int main(int argc, char** argv) {
  using namespace hapfem::haptics;
  Options o;
  CLI::App app{"hapfem-haptics: the haptic contact's checks as numbers (docs/HAPTICS.md)"};
  app.add_option("--scene", o.scene, "scene file (default configs/beam.toml)");
  app.add_option("--alpha", o.alpha_per_s, "mass damping for the runs, 1/s (default 30)");
  app.add_option("--json", o.json_path, "write JSON here instead of stdout");
  app.add_flag("--quick", o.quick, "the passivity sweep at each device's limit only (the test)");
  CLI11_PARSE(app, argc, argv);
  try {
    const hapfem::io::SceneConfig config = LoadConfig(o);
    const StaticCheck st = RunStatic(config);
    std::vector<StiffnessCheck> stiffness;
    for (double move : {0.0005, 0.0002}) {
      stiffness.push_back(RunStiffness(config, hapfem::Vec3(0, 0, -move), "normal"));
      stiffness.push_back(RunStiffness(config, hapfem::Vec3(move, 0, 0), "tangential"));
    }
    const StrokeCheck stroke = RunStroke(config);
    const OnsetCheck onset = RunOnset(config, kOnsetRadius, kOnsetCoupling);
    const GraspCheck grasp = RunGrasp(config);
    const std::vector<StabilityCell> cells = RunStability(config, o.quick);
    PrintSummary(st, stiffness, stroke, onset, grasp, cells);
    const std::string json = Json(st, stiffness, stroke, onset, grasp, cells);
    if (o.json_path.empty()) {
      std::fputs(json.c_str(), stdout);
    } else {
      std::ofstream(o.json_path) << json;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hapfem-haptics: %s\n", e.what());
    return 1;
  }
  return 0;
}
