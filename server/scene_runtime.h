#pragma once
// A loaded scene as the daemon runs it: its immutable model (SceneModel: what any thread may
// read), its solver and contact and the body's state (the simulation thread's alone), and the
// snapshot buffer of its deformed surface (simulation thread -> network thread). Built off the
// simulation thread (at start-up or for a scene reload), then owned by the simulation thread
// until it is retired.

#include <cstdint>
#include <memory>
#include <vector>

#include "protocol/messages.h"
#include "server/scene_model.h"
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

  /// Any thread: what the scene is (immutable).
  const SceneModel& model() const { return model_; }

  // Simulation thread only.
  GroupedSolver& solver() { return *solver_; }
  ProxyContact& contact() { return *contact_; }
  BodyState& state() { return state_; }
  /// Writes the surface of the current state into the snapshot buffer and publishes it.
  /// Realtime-safe.
  void PublishSurface(int64_t tick);

  /// Network thread only (the buffer's reader): the newest published surface frame (Update
  /// first).
  TripleBuffer<SurfaceFrame>& frames() { return frames_; }

 private:
  struct Built;  // the solver, built from the scene before the model takes the scene
  SceneRuntime(Built built, io::Scene&& scene, const ContactSettings& contact,
               uint32_t mesh_version);

  SceneModel model_;  // first: the solver and the contact refer to its FEM model
  std::unique_ptr<GroupedSolver> solver_;
  std::unique_ptr<ProxyContact> contact_;  // registered with solver_
  BodyState state_;
  TripleBuffer<SurfaceFrame> frames_;
};

}  // namespace hapfem::server
