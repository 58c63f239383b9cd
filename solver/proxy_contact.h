#pragma once
// Haptic contact (docs/HAPTICS.md): each probe is a rigid tool (sphere or capsule) held by a
// proxy, a massless copy of the tool tied to the device pose by a virtual coupling (spring k_c,
// damper b_c, both capped by the device's limits). The proxy never enters the body: proxy and
// surface meet through unilateral constraints solved within the step, with the body's own
// contact compliance, so there is no penalty stiffness to tune.
//
// One step:
// 1. The grouped solver steps with the last step's contact forces lambda_prev as node loads.
// 2. Contacts between each proxy and the surface (free surface nodes, surface edges and the
//    interior of surface triangles) are found within `margin_m`, with their gaps g1.
// 3. The contact forces that close them are found from the contact compliance
//    W = H C H^T + (1 / k_eff) per probe, with C the response of the nodes to forces within a
//    step: a force f on a copy in group j moves the group's copies by dt^2 R_j A_j^-1 R_j^T f
//    (the paper's eq. 9-10 with f in the right-hand side; A_j constant, so the columns of A_j^-1
//    are computed once per touched node and cached, ResponseCache, and only rotated by R_j).
//    Complementarity, with g0 the gaps once last step's forces f_prev are taken out again (-C
//    f_prev): g = g0 + W lambda >= 0, lambda_n >= 0, g lambda_n = 0 (an active-set solve, then
//    projected Gauss-Seidel, which also handles Coulomb friction |lambda_t| <= mu lambda_n).
// 4. The body takes the displacement C (H^T lambda - f_prev), the proxies move to
//    x_target + F / k_eff. Forces pass between contacts as they change (a node's to an edge's)
//    without a jump, since every node the last forces acted on takes part.
// The force on the device is the constraint reaction F = -sum lambda, in newtons; the torque
// is about the proxy's reference point. The reported stiffness dF/dx is the static one (what
// the hand feels when it moves slowly): the linearised statics of the pushing contacts with S
// the body's static compliance (columns of (K + M/T^2)^-1, cached the same way), the normals
// turning with the motion, in series with the coupling (StaticStiffness, proxy_contact_report).
//
// Grasping (docs/HAPTICS.md): while a probe's drive grasps, the surface points within the
// margin of its tool when the grasp began are held to the proxy by bilateral constraints —
// their 3D forces solved with the same compliance W, so the normal force may pull — until the
// drive lets go or the force exceeds `grasp_release_n`; the stiffness is then the held patch's,
// moving with the proxy, in series with the coupling.
//
// Realtime-safe after construction: nothing allocates in Step, Hold or Reset.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "solver/body_state.h"
#include "solver/fem_model.h"
#include "solver/grouped_solver.h"
#include "solver/probe_tool.h"
#include "solver/response_cache.h"

namespace hapfem {

struct ProbeCoupling {
  double stiffness_n_per_m = 1000.0;  // k_c, > 0
  double damping_n_s_per_m = 0.0;     // b_c, >= 0
};

/// One probe's input for a step.
struct ProbeDrive {
  bool active = false;  // false: no probe in this slot (its proxy is forgotten)
  ProbeTool tool;
  Vec3 position_m = Vec3::Zero();  // device pose, world
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Vec3 velocity_m_per_s = Vec3::Zero();
  ProbeCoupling coupling;
  bool grasp = false;  // hold the surface under the tool (the device's grasp button)
};

struct ContactReport {
  Vec3 point_m = Vec3::Zero();  // on the body's surface
  Vec3 normal = Vec3::Zero();   // unit, out of the surface towards the proxy
  double gap_m = 0.0;           // to the proxy's surface after the step (>= 0 up to tolerance)
  double force_n = 0.0;         // normal force on the body, N
  Mat3 compliance_m_per_n = Mat3::Zero();  // static compliance of the surface there, world
};

struct ProbeResult {
  Vec3 force_n = Vec3::Zero();     // on the device (the body's reaction on the proxy), N, world
  Vec3 torque_n_m = Vec3::Zero();  // on the proxy about its reference point, N m, world
  Mat3 stiffness_n_per_m = Mat3::Zero();  // dF/dx of the device position, static, N/m
  Vec3 proxy_position_m = Vec3::Zero();
  Eigen::Quaterniond proxy_orientation = Eigen::Quaterniond::Identity();  // the device's
  Vec3 proxy_velocity_m_per_s = Vec3::Zero();
  int contact_count = 0;  // contacts pushing (normal force > 0)
  // No proxy yet: the tool overlapped the body where it would have started (a probe that
  // connected, or was there when the body was reset, inside the body). Zero force until the
  // tool is clear of the body; the proxy starts there.
  bool waiting_for_clearance = false;
  bool grasping = false;  // the tool holds the surface points under it
  static constexpr int kMaxReported = 4;
  ContactReport contacts[kMaxReported];  // the strongest pushing contacts, strongest first
  int reported = 0;
};

struct ContactSettings {
  double friction = 0.0;          // Coulomb coefficient mu, >= 0 (0: frictionless)
  double margin_m = 0.005;        // contacts are tracked from this gap on, m, > 0
  double gap_tolerance_m = 1e-7;  // accepted penetration after the solve, m, > 0
  int max_contacts = 64;          // per step, over every probe (the smallest gaps kept)
  int solver_iterations = 30;     // Gauss-Seidel sweeps after the active-set solve, >= 1
  int fills_per_step = 4;         // nodes whose cached columns may be computed per step, >= 1
  int cache_nodes = 512;          // cached nodes per system, >= 1
  int max_probes = 8;             // probe slots, >= 1
  double grasp_release_n = 10.0;  // a grasp lets go past this force on the device, N, > 0
};

/// @throws ValidationError naming the key (contact.friction, ...).
void ValidateContactSettings(const ContactSettings& settings);

class ProxyContact {
 public:
  /// Registers its contact forces with `solver` (set_contact_forces) and factors the static
  /// system. @param model and @param solver must outlive it.
  ProxyContact(const FemModel* model, GroupedSolver* solver, const ContactSettings& settings);
  ~ProxyContact();

  /// One step of the body with contact (see the header). `probes.size()` and
  /// `results.size()` are at most max_probes and equal.
  GroupedStepReport Step(std::span<const ProbeDrive> probes, BodyState* state,
                         std::span<ProbeResult> results);
  /// The contact of a body that does not move (the simulation is paused): the proxies stop at
  /// its surface and the forces follow from the couplings alone.
  void Hold(std::span<const ProbeDrive> probes, const BodyState& state,
            std::span<ProbeResult> results);
  /// Forgets every proxy, force and cached column (after the body was reset to rest).
  void Reset();

  const ContactSettings& settings() const { return settings_; }
  /// The contact forces on the nodes after the last step, N, (3 * num_nodes), world: the
  /// solver applies them as loads in the next step.
  const Eigen::VectorXd& node_forces() const { return forces_; }
  /// Cached columns computed so far (a measure of the cache's work).
  int64_t fills() const { return fills_; }

 private:
  struct Copy {
    int group, local;
    double share;  // m_copy / m_node
  };
  struct Contact {
    int probe;
    int64_t key;  // >= 0: node; < 0: a triangle's interior or an edge (FindContacts)
    int count;    // body point = sum weight[i] x(node[i])
    int node[3];
    double weight[3];
    int unique[3];    // index of each node in unique_
    Vec3 normal;      // unit, from the tool's axis to the body point
    Vec3 edge;        // an edge contact's direction (unit; unset otherwise)
    Vec3 side[2];     // an edge: node 1 - node 0; a triangle: node 1 - node 0, node 2 - node 0
    Vec3 axis_point;  // on the tool's axis, at the proxy's position before the solve
    double gap;       // after the solve once solved
    Vec3 slip;        // tangential relative displacement in this step before the solve
    Vec3 unloaded;    // relative displacement if last step's forces were removed
    Vec3 lambda_prev, lambda;  // force on the body, N, world
    bool held;                 // a grasp's bilateral constraint: the point moves with the proxy
    Vec3 offset;               // held: the point's place relative to the proxy, world
    Vec3 hold_error;           // held: the point's place now, less where the proxy holds it
  };
  struct Proxy {
    bool active = false;
    bool waiting = false;  // inactive: its tool overlapped the body when it would have started
    Vec3 position = Vec3::Zero();       // after the last step
    Vec3 force_on_body = Vec3::Zero();  // sum of its contacts' lambda after the last step
    Vec3 start = Vec3::Zero(), target = Vec3::Zero();  // this step: before the solve, x_target
    double compliance = 0.0;                           // 1 / k_eff, m/N
    // Grasping: the held points (contacts as found when the grasp began, their offsets), and
    // whether the drive's grasp has let go (past the release force) until it is let up.
    int held_begin = 0, held_count = 0;
    bool released = false;
  };
  struct Unique {
    int node;
    bool fixed;       // no response at all
    bool resolved;    // every copy's columns are cached (else a lumped-mass fallback)
    int first_slot;   // into unique_slots_, one per copy of the node
    int static_slot;  // -1: no static columns yet (left out of the stiffness this step)
  };

  // The contacts at `positions_m`; `moving` (the state positions_m belongs to) takes the
  // correction, null for a body that does not move.
  void Solve(std::span<const ProbeDrive> probes, const Eigen::VectorXd& positions_m,
             BodyState* moving, std::span<ProbeResult> results);
  void StartProxies(std::span<const ProbeDrive> probes, const Eigen::VectorXd& x);
  // No surface within the tool's radius and its centre outside the body
  // (proxy_contact_clearance.cc).
  bool ToolClear(const PlacedTool& tool, const Eigen::VectorXd& x) const;
  void FindContacts(std::span<const ProbeDrive> probes, const Eigen::VectorXd& x);
  void AddContact(const Contact& contact);
  bool HasContact(int probe, int64_t key) const;
  void MatchPreviousForces();
  void ResolveNodes(bool body_moves);
  int AddUnique(int node, bool body_moves);
  int FillStep(int group, int local);
  int FillStatic(int node);
  Mat3 StepResponse(int a, int b) const;  // 3x3 world block of C between unique nodes
  void BuildCompliance(bool body_moves);
  void SolveNormal();
  void SolveWithFriction();
  void SolveHeld();  // the held contacts' forces, the others' fixed
  // Grasping (proxy_contact_grasp.cc): lets go of released grasps; adds a grasping probe's
  // held points in FindContacts; begins new grasps from the contacts found.
  void UpdateGrasps(std::span<const ProbeDrive> probes);
  void AddHeldContacts(int probe, const ProbeDrive& drive, const Eigen::VectorXd& x);
  void BeginGrasps(std::span<const ProbeDrive> probes, const Eigen::VectorXd& x);
  Mat3 GraspStiffness(int probe, double coupling_n_per_m);
  void ApplyCorrection(BodyState* state);
  void StoreForces();
  void Report(std::span<const ProbeDrive> probes, const Eigen::VectorXd& x,
              std::span<ProbeResult> results);
  Mat3 StaticResponse(int a, int b) const;
  Mat3 StaticBlock(const Contact& a, const Contact& b) const;  // S between two contacts
  Mat3 StaticStiffness(double coupling_n_per_m, double radius_m, const Eigen::VectorXd& x);
  Mat3 ToolTurn(const Contact& c, const Eigen::VectorXd& x, double radius_m) const;
  static void WeightGradients(const Contact& c, Vec3 gradient[3]);  // of the weights, per slide
  static Mat3 SurfaceTurn(const Contact& turned, const Mat3 node_motion[3]);
  Vec3 VertexNormal(int node, const Eigen::VectorXd& x) const;

  const FemModel* model_;
  GroupedSolver* solver_;
  ContactSettings settings_;
  double dt_;
  std::vector<int> surface_nodes_;                        // free surface nodes
  std::vector<Triangle> triangles_;                       // surface triangles
  double search_extra_m_ = 0.0;                           // 1.5 x the longest surface edge at rest
  std::vector<int> triangle_offsets_, triangle_indices_;  // triangles of each node (CSR)
  std::vector<int> copy_offsets_;                         // copies of each node (CSR into copies_)
  std::vector<Copy> copies_;
  std::vector<Eigen::VectorXd> ratio_;          // per group, m_copy / m_node of each local copy
  std::vector<ResponseCache> caches_;           // per group
  std::vector<GroupWork> scratch_;              // per group, for UnitResponse
  std::unique_ptr<GroupSystem> static_system_;  // K + M / T^2 of the whole body
  std::unique_ptr<ResponseCache> static_cache_;
  GroupWork static_scratch_;
  double static_scale_;  // T^2: (K + M/T^2)^-1 = T^2 A_T^-1

  // Per-step state, sized at construction.
  int64_t stamp_ = 0, fills_ = 0;
  int fills_left_ = 0;
  std::vector<Proxy> proxies_;
  std::vector<Contact> contacts_, previous_;
  static constexpr int kMaxHeld = 16;     // held points per probe
  static constexpr int kGraspRounds = 4;  // held and free contacts solved in turns
  std::vector<Contact> held_;             // per probe, kMaxHeld slots: its grasp's points
  Eigen::MatrixXd held_system_;           // scratch for the held forces and their stiffness
  Eigen::VectorXd held_rhs_;
  std::vector<Mat3> rotations_;         // R_j of every group this step
  std::vector<int> candidates_;         // a probe's candidate nodes
  std::vector<int64_t> triangle_mark_;  // dedupe within a step and probe
  std::vector<int> unique_of_;          // per node: index into unique_, or -1
  std::vector<Unique> unique_;
  std::vector<int> unique_slots_;  // per unique node's copy: its cache slot
  std::vector<Mat3> node_c_;       // unique x unique blocks of C
  std::vector<Mat3> w_;            // contact x contact blocks of W
  Eigen::MatrixXd d_;              // normal Delassus operator n_k^T W_kl n_l
  Eigen::MatrixXd dense_;          // scratch for the active-set and stiffness solves
  Eigen::VectorXd z_, h_, rhs_;
  static constexpr int kStiffnessContacts = 8;  // the strongest, for the stiffness
  // Tool-to-point distances below this have no direction of their own, m.
  static constexpr double kTinyDistanceM = 1e-12;
  // The tool's move over which the normal's turn is a secant (ToolTurn): about the device's
  // move between two contact models (0.1 m/s over a few milliseconds of delay).
  static constexpr double kTurnSecantM = 0.5e-3;
  Eigen::MatrixXd stiffness_system_, stiffness_rhs_;
  std::vector<int> stiffness_pivots_;
  Eigen::VectorXf response_;  // Y v of one copy, for the correction
  std::vector<int> active_;
  std::vector<uint8_t> in_active_;
  std::vector<Vec3> node_force_change_;  // per unique node
  std::vector<Vec3> previous_force_;     // per unique node: last step's force on it
  std::vector<int> forced_nodes_;        // nodes with a nonzero entry in forces_
  Eigen::VectorXd forces_;               // lambda on the nodes, applied in the next step
  Eigen::VectorXd positions_before_;
};

}  // namespace hapfem
