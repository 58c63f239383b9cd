#pragma once
// A haptic session of the reliability tests on the real hapfemd: poses sent one per
// millisecond from a script, and everything that comes back kept in order — contact models,
// stats and command results. Every loop is bounded by the script's length.

#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "protocol/messages.h"
#include "udp_test_client.h"

namespace hapfem::reliability {

// Poses of the tests' beam (tests/server/test_scene_text.h): its top face is at z = 0.05 m, so
// a 2 cm sphere centred at z = 0.06 m above x = 0.35 m presses 1 cm into it.
protocol::ProbePose PoseAt(float x, float y, float z);
inline protocol::ProbePose Press() { return PoseAt(0.35f, 0.0f, 0.06f); }
inline protocol::ProbePose Away() { return PoseAt(0.35f, 0.0f, 0.5f); }

struct ModelSeen {
  int64_t tick = 0;
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
  Eigen::Matrix3d stiffness_n_per_m = Eigen::Matrix3d::Zero();
  uint32_t flags = 0;
  bool Has(wire::ContactFlags f) const { return (flags & static_cast<uint32_t>(f)) != 0; }
};

class PacedPoses {
 public:
  explicit PacedPoses(server::testing::UdpTestClient* client) : client_(client) {}

  /// Sends pose(i) for i in [0, count), one per millisecond, taking what arrives meanwhile;
  /// stops early once `done` (if given) holds.
  void Send(int count, const std::function<protocol::ProbePose(int)>& pose,
            const std::function<bool()>& done = nullptr);
  /// Sends `count` copies of one pose.
  void Hold(int count, const protocol::ProbePose& pose) {
    Send(count, [&](int) { return pose; });
  }
  /// Holds one pose until `models` more contact models came, at most max_poses poses. The
  /// server sends one per tick it runs (fewer if its network thread skipped one), so what
  /// settles is counted in steps the body took: a server the machine holds up (ticks missed)
  /// gets the steps it needs, bounded in time.
  void HoldForModels(size_t models, const protocol::ProbePose& pose, int max_poses = 5000);

  const std::vector<ModelSeen>& models() const { return models_; }
  const std::vector<protocol::Stats>& stats() const { return stats_; }
  const std::vector<protocol::CommandResult>& results() const { return results_; }

 private:
  server::testing::UdpTestClient* client_;
  std::vector<ModelSeen> models_;
  std::vector<protocol::Stats> stats_;
  std::vector<protocol::CommandResult> results_;
};

/// The largest change of the force per tick between models of consecutive ticks seen (over a
/// gap of g ticks, the change divided by g).
double MaxChangePerTick(const std::vector<ModelSeen>& models);

}  // namespace hapfem::reliability
