#include "paced_poses.h"

#include <algorithm>
#include <chrono>
#include <thread>

namespace hapfem::reliability {

protocol::ProbePose PoseAt(float x, float y, float z) {
  protocol::ProbePose p;
  p.pose = wire::Pose(wire::Vec3(x, y, z), wire::Quat(1, 0, 0, 0));
  return p;
}

void PacedPoses::Send(int count, const std::function<protocol::ProbePose(int)>& pose,
                      const std::function<bool()>& done) {
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < count && !(done && done()); ++i) {
    client_->Send(wire::Channel::Probe, pose(i));
    next += std::chrono::milliseconds(1);
    while (std::optional<server::testing::Received> r = client_->Receive(0)) {
      const protocol::Message& m = r->datagram.message;
      if (const auto* model = std::get_if<protocol::ContactModel>(&m)) {
        ModelSeen seen;
        seen.tick = static_cast<int64_t>(model->sim_tick);
        seen.force_n = {model->force_n.x(), model->force_n.y(), model->force_n.z()};
        for (int k = 0; k < 9; ++k)
          seen.stiffness_n_per_m(k / 3, k % 3) = model->stiffness_n_per_m.m()->Get(k);
        seen.flags = model->flags;
        models_.push_back(seen);
      } else if (const auto* stats = std::get_if<protocol::Stats>(&m)) {
        stats_.push_back(*stats);
      } else if (const auto* result = std::get_if<protocol::CommandResult>(&m)) {
        results_.push_back(*result);
      }
    }
    std::this_thread::sleep_until(next);
  }
}

void PacedPoses::HoldForModels(size_t models, const protocol::ProbePose& pose, int max_poses) {
  const size_t until = models_.size() + models;
  Send(
      max_poses, [&](int) { return pose; }, [&] { return models_.size() >= until; });
}

double MaxChangePerTick(const std::vector<ModelSeen>& models) {
  double worst = 0;
  const ModelSeen* previous = nullptr;
  for (const ModelSeen& m : models) {
    if (previous != nullptr && m.tick > previous->tick) {
      worst = std::max(worst, (m.force_n - previous->force_n).norm() /
                                  static_cast<double>(m.tick - previous->tick));
    }
    if (previous == nullptr || m.tick > previous->tick) previous = &m;
  }
  return worst;
}

}  // namespace hapfem::reliability
