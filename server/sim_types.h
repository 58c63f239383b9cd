#pragma once
// What the network side and the simulation thread hand each other (docs/OPERATIONS.md "The loop"):
// probe inputs through one triple buffer per probe slot, commands through an SPSC queue, and one
// TickOutput per tick through a triple buffer. All plain values of fixed size: nothing here
// allocates when copied.

#include <atomic>
#include <cstdint>
#include <memory>

#include <Eigen/Geometry>

#include "server/force_guard.h"
#include "server/latency_histogram.h"
#include "server/scene_runtime.h"
#include "solver/proxy_contact.h"

namespace hapfem::server {

/// Probe slots of the simulation: the most haptic sessions a server can hold.
inline constexpr int kMaxProbes = 8;

class Recorder;

/// The newest pose of one probe (network thread -> simulation thread).
struct ProbeInput {
  uint64_t session_id = 0;         // the haptic session holding the slot; 0: the slot is free
  uint32_t pose_sequence = 0;      // Probe-channel sequence of the pose; 0: no pose yet
  int64_t received_ns = 0;         // steady clock when it arrived
  Vec3 position_m = Vec3::Zero();  // world
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Vec3 velocity_m_per_s = Vec3::Zero();
  bool grasp = false;                     // hold the surface under the tool
  ForceGuardSettings guard;               // the server's limits, clamped to the device's
  ProbeCoupling coupling;                 // the server's gains, clamped to the device's
  double max_stiffness_n_per_m = 1000.0;  // the device's limit on the stiffness it is sent
};

/// A command for the simulation thread (network thread -> simulation thread).
struct SimCommand {
  enum class Kind : uint8_t {
    kReset,  // the body back to rest
    kPause,  // stop stepping (contact forces are still computed)
    kResume,
    kSwapScene,       // switch to `scene` (built off the simulation thread; ownership passes)
    kShutDown,        // ramp every force to zero; the loop stops when they are
    kStartRecording,  // reset the body and the force guards, then record every tick
    kStopRecording,
    kInjectStall,  // test hook: the simulation thread sleeps `stall_ns` in this tick
    kInjectNaN,    // test hook: a node of the body becomes NaN before the step
  };
  Kind kind = Kind::kReset;
  uint64_t serial = 0;  // the caller's count; TickOutput.commands_applied reports progress
  std::unique_ptr<SceneRuntime> scene = nullptr;  // kSwapScene: the scene (ownership passes)
  Recorder* recorder = nullptr;  // kStartRecording: where to record (the caller owns it)
  int64_t stall_ns = 0;          // kInjectStall
};

/// One probe slot in a recorded tick.
struct ProbeRecord {
  uint8_t slot = 0;
  ProbeInput input;
  Vec3 force_n = Vec3::Zero();
  uint32_t flags = 0;
};

/// Everything a tick needs to be replayed, and the forces it sent (simulation thread ->
/// recorder's writer thread).
struct TickRecord {
  int64_t tick = 0, missed = 0, start_ns = 0;
  bool paused = false;  // before this tick's commands
  static constexpr int kMaxCommands = 16;
  int command_count = 0;
  struct Command {
    SimCommand::Kind kind = SimCommand::Kind::kReset;
    uint64_t serial = 0;
  };
  Command commands[kMaxCommands];  // applied at the start of the tick, in order
  int probe_count = 0;
  ProbeRecord probes[kMaxProbes];  // the slots held by a session
};

/// One probe's result in a tick.
struct ProbeOutput {
  uint64_t session_id = 0;  // the session whose pose it was computed from; 0: free slot
  uint32_t pose_sequence = 0;
  int64_t pose_received_ns = 0;    // when the network thread took that pose (its clock)
  Vec3 position_m = Vec3::Zero();  // the device pose it was computed at
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  // What the device is sent, after the force guard (scaled with the force, zero when the
  // guard sends no computed force), world.
  Vec3 force_n = Vec3::Zero();
  Vec3 torque_n_m = Vec3::Zero();
  Mat3 stiffness_n_per_m = Mat3::Zero();
  ProbeResult contact;  // the contact before the guard (proxy, contacts)
  uint32_t flags = 0;   // wire::ContactFlags bits
};

/// Everything a tick produced (simulation thread -> network thread).
struct TickOutput {
  int64_t tick = -1;
  // The scene the tick ran: what the network thread may read of it, its immutable model and
  // the reader side of its frames (the scene is freed only once no output names it).
  const SceneModel* scene = nullptr;
  TripleBuffer<SurfaceFrame>* frames = nullptr;
  uint64_t commands_applied = 0;  // serial of the newest command applied
  bool paused = false;
  bool shut_down = false;  // every force has ramped to zero after kShutDown
  // The loop's accounting as of this tick: ticks_run + ticks_missed = tick + 1.
  int64_t ticks_run = 0, ticks_missed = 0;
  // Body resets so far (commands, scene swaps, recordings' starts, the solver's own). A
  // reset's ResetHappened flag is on its tick's outputs only; the network thread, which may
  // skip outputs, flags the next contact model it sends after this count moved.
  uint64_t body_resets = 0;
  // The solver's rotation spread (GroupedSolver::rotation_spread_rad), rad.
  double rotation_spread_rad = 0.0;
  ProbeOutput probes[kMaxProbes];
};

/// Counters and histograms of the loop, written by the simulation thread only, read by any.
struct LoopMetrics {
  LatencyHistogram period_error;  // tick start minus the earliest deadline not yet run
  LatencyHistogram step_time;     // tick start to tick end
  std::atomic<int64_t> ticks_run{0}, ticks_missed{0}, ticks_late{0};
  std::atomic<int64_t> resets{0};             // solver resets (NaN, runaway)
  std::atomic<int64_t> solver_iterations{0};  // of the last tick
  std::atomic<int64_t> solver_iterations_max{0};
  std::atomic<double> interface_gap_m{0};      // of the last tick
  std::atomic<double> rotation_spread_rad{0};  // the solver's last complete pass
  std::atomic<int64_t> record_dropped{0};      // tick records (or their commands) not recorded
  static_assert(std::atomic<double>::is_always_lock_free);
};

}  // namespace hapfem::server
