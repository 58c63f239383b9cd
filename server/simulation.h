#pragma once
// The body of every tick (the simulation thread's work, docs/OPERATIONS.md "The loop"): apply
// commands, take the newest pose of each probe, step the body with the probes' proxies in contact
// (ProxyContact), guard each probe's force (ForceGuard), publish the TickOutput and, at the
// frame rate, the surface.
//
// Threads: RunTick and everything it calls run on the simulation thread and are realtime-safe
// (no allocation, no lock, no logging, no I/O but one write to the notify eventfd). The
// probe_slot(), commands() and outputs() buffers are the only ways in and out; each says which
// side may touch it. Destroyed with the loop stopped.

#include <memory>

#include "server/daemon_config.h"
#include "server/fixed_rate_loop.h"
#include "server/scene_runtime.h"
#include "server/sim_types.h"
#include "server/spsc_queue.h"
#include "server/triple_buffer.h"

namespace hapfem::server {

struct SimulationSettings {
  ProbeTool tool{ToolShape::kSphere, 0.02, 0.0};  // every probe's
  int64_t pose_timeout_ns = 50'000'000;           // no newer pose for this long: hold, then ramp
  int frame_every_ticks = 8;                      // publish the surface every this many ticks
  int notify_fd = -1;                             // eventfd written after every tick; -1: none
};

/// The settings of a daemon config. @param notify_fd the eventfd to write after each tick (-1:
/// none).
SimulationSettings SimulationSettingsFrom(const DaemonConfig& config, int notify_fd);

class Simulation final : public TickBody {
 public:
  /// Takes ownership of the first scene.
  Simulation(const SimulationSettings& settings, std::unique_ptr<SceneRuntime> scene,
             LoopMetrics* metrics);
  ~Simulation() override;

  void RunTick(const TickSchedule::Tick& tick, int64_t start_ns) noexcept override;
  bool finished() const override { return finished_; }

  /// Network thread writes (the slot's newest pose), simulation thread reads.
  TripleBuffer<ProbeInput>& probe_slot(int i) { return slots_[i]; }
  /// Network thread pushes, simulation thread pops.
  SpscQueue<SimCommand, 64>& commands() { return commands_; }
  /// Simulation thread publishes, network thread reads.
  TripleBuffer<TickOutput>& outputs() { return outputs_; }
  /// Scenes replaced by kSwapScene, for the network thread to delete once no output it still
  /// reads refers to them. Simulation thread pushes, network thread pops.
  SpscQueue<std::unique_ptr<SceneRuntime>, 8>& retired() { return retired_; }
  /// The scene at construction; afterwards only the simulation thread may use current_scene.
  SceneRuntime* current_scene() const { return scene_.get(); }
  /// The loop's counters and histograms (any thread reads).
  const LoopMetrics& metrics() const { return *metrics_; }

 private:
  void ApplyCommands(bool* reset_happened) noexcept;
  void Record(const TickSchedule::Tick& tick, int64_t start_ns, const TickOutput& out) noexcept;
  void GuardForces(const TickSchedule::Tick& tick, int64_t start_ns, bool solver_reset,
                   bool reset_happened, TickOutput* out) noexcept;

  SimulationSettings settings_;
  LoopMetrics* metrics_;
  std::unique_ptr<SceneRuntime> scene_;
  TripleBuffer<ProbeInput> slots_[kMaxProbes];
  SpscQueue<SimCommand, 64> commands_;
  TripleBuffer<TickOutput> outputs_;
  SpscQueue<std::unique_ptr<SceneRuntime>, 8> retired_;

  // Simulation thread state.
  ProbeInput inputs_[kMaxProbes];
  ProbeDrive drives_[kMaxProbes];
  ProbeResult results_[kMaxProbes];
  ForceGuard guards_[kMaxProbes];
  uint64_t commands_applied_ = 0;
  int64_t ticks_run_ = 0, ticks_missed_ = 0;  // the loop's accounting, as the ticks arrive
  uint64_t body_resets_ = 0;                  // TickOutput::body_resets
  bool paused_ = false;
  bool shutting_down_ = false;
  bool finished_ = false;
  // A replaced scene the retired() queue had no room for (freed here only at destruction).
  std::unique_ptr<SceneRuntime> retiring_;
  Recorder* recorder_ = nullptr;  // while recording
  TickRecord record_;             // the tick being recorded
};

}  // namespace hapfem::server
