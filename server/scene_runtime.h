#pragma once
// A loaded scene as the daemon runs it: the model, its solver and contact, the body's state,
// and what viewers are sent (the surface, its rest positions and triangles, and the snapshot
// buffer of its deformed surface). Built off the simulation thread (at start-up or for a scene
// reload), then owned by the simulation thread until it is retired.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "protocol/messages.h"
#include "server/triple_buffer.h"
#include "solver/io/scene.h"
#include "solver/proxy_contact.h"

namespace hapfem::server {

/// The deformed surface at one tick (simulation thread -> network thread).
struct SurfaceFrame {
  int64_t tick = -1;
  std::vector<float> positions_m;  // 3 per surface vertex, world
  wire::Bounds bounds;             // of positions_m
};

class SceneRuntime {
 public:
  /// Builds the solver (timing the group counts when the scene asks for "auto") and the
  /// contact. @param mesh_version distinguishes this scene's mesh from earlier ones.
  /// @throws io::InputError or ValidationError naming the key.
  SceneRuntime(io::Scene scene, const ContactSettings& contact, uint32_t mesh_version);
  ~SceneRuntime();

  // Immutable after construction: any thread.
  const io::Scene& scene() const { return scene_; }
  const FemModel& model() const { return *scene_.model; }
  const protocol::ObjectSummary& summary() const { return summary_; }
  /// Surface vertices (the nodes on the boundary) at rest, 3 floats each, m.
  const std::vector<float>& rest_positions_m() const { return rest_positions_; }
  /// Surface triangles in surface-vertex indices, 3 each, counter-clockwise seen from outside.
  const std::vector<uint32_t>& triangles() const { return triangles_; }
  int num_groups() const;
  /// A line for the log: size, groups, and how the group count was chosen.
  const std::string& description() const { return description_; }

  // Simulation thread only.
  GroupedSolver& solver() { return *solver_; }
  ProxyContact& contact() { return *contact_; }
  BodyState& state() { return state_; }
  /// Writes the surface of the current state into the snapshot buffer and publishes it.
  /// Realtime-safe.
  void PublishSurface(int64_t tick);

  /// Network thread only: the newest published surface frame (Update first).
  TripleBuffer<SurfaceFrame>& frames() { return frames_; }

 private:
  io::Scene scene_;
  std::unique_ptr<GroupedSolver> solver_;
  std::unique_ptr<ProxyContact> contact_;  // registered with solver_
  BodyState state_;
  std::vector<int> surface_nodes_;  // node of each surface vertex
  std::vector<float> rest_positions_;
  std::vector<uint32_t> triangles_;
  protocol::ObjectSummary summary_;
  std::string description_;
  TripleBuffer<SurfaceFrame> frames_;
};

}  // namespace hapfem::server
