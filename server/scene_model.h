#pragma once
// What a loaded scene is, fixed when it is built: its config and FEM model, what viewers are
// sent (the frames' layout and vertices, the mesh parts, the object summary), its group count
// and a line for the log. Immutable: any thread reads it; the network thread
// does while the simulation thread steps the scene's state (SceneRuntime).

#include <cstdint>
#include <string>
#include <vector>

#include "protocol/messages.h"
#include "server/frame_layout.h"
#include "solver/fem_model.h"
#include "solver/io/scene.h"

namespace hapfem::server {

class SceneModel {
 public:
  /// @param num_groups the group count its solver was built with; @param group_choice how
  /// "auto" chose it (empty for a count set in the config). @param mesh_version distinguishes
  /// this scene's mesh from earlier ones.
  SceneModel(io::Scene scene, int num_groups, const GroupCountChoice& group_choice,
             uint32_t mesh_version);

  const io::Scene& scene() const { return scene_; }
  const FemModel& fem() const { return *scene_.model; }
  const protocol::ObjectSummary& summary() const { return summary_; }
  /// What the frames' vertices are and the mesh parts viewers are sent (frame_layout.h).
  const FrameLayoutPlan& frames() const { return frames_; }
  int num_groups() const { return num_groups_; }
  /// A line for the log: size, groups, and how the group count was chosen.
  const std::string& description() const { return description_; }

 private:
  io::Scene scene_;
  int num_groups_;
  FrameLayoutPlan frames_;
  protocol::ObjectSummary summary_;
  std::string description_;
};

}  // namespace hapfem::server
