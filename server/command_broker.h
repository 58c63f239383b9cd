#pragma once
// The commands of the sessions (docs/OPERATIONS.md "Authority", "Recording and replay"): who
// may send which and how often, the commands queued to the simulation until it reports them
// applied (then each is answered), scene loads (built on the loader's thread, swapped in by the
// simulation, one at a time) and the recording (its file created and closed on the recorder's
// thread; it belongs to the session that started it and is bounded in size and time). No disk
// work here. Answers and log lines go out through the owner's callbacks.
// Network thread only; times are the caller's.

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include "protocol/messages.h"
#include "server/command_authority.h"
#include "server/daemon_config.h"
#include "server/net_counters.h"
#include "server/rate_limiter.h"
#include "server/recorder.h"
#include "server/scene_loader.h"
#include "server/scene_runtime.h"
#include "server/sim_types.h"
#include "server/spsc_queue.h"

namespace hapfem::server {

class CommandBroker {
 public:
  /// Sends a CommandResult to a session (0: nobody to answer; it does nothing then).
  using Answer = std::function<void(uint64_t session_id, uint32_t command_id, wire::ErrorCode error,
                                    const std::string& detail, int64_t now_ns)>;
  /// A line for the log (spdlog::level::level_enum values).
  using Log = std::function<void(int level, std::string text)>;

  /// @param to_simulation the simulation's command queue (this is its only producer).
  /// @param first_mesh_version the mesh version the first loaded scene gets.
  CommandBroker(const DaemonConfig& config, SpscQueue<SimCommand, 64>* to_simulation,
                uint32_t first_mesh_version, Answer answer, Log log, NetCounters* counters);

  /// A Command of session `session_id`, which may send the commands `granted` (AuthoritySettings
  /// bits) at its rate `rate`; `scene` is the one being simulated. Answered now if refused,
  /// otherwise once it took effect.
  void OnCommand(uint64_t session_id, uint32_t granted, BucketLevel* rate,
                 const protocol::Command& m, const SceneModel& scene, int64_t now_ns);
  /// Starts recording into `file_name` in the recording directory, for session `session_id`
  /// (0: nobody; record_at_start), answering its `command_id` once it started or its file
  /// could not be created. @returns None, or what is wrong with the request itself.
  std::pair<wire::ErrorCode, std::string> StartRecording(const std::string& file_name,
                                                         uint64_t session_id, uint32_t command_id,
                                                         const SceneModel& scene, int64_t now_ns);
  /// Before the network thread runs (recording.record_at_start): waits until the recording's
  /// file is created and starts the recording. @returns false with *error set if it could not.
  bool AwaitRecordingStart(const std::function<int64_t()>& now_ns, std::string* error);
  /// The simulation applied every command up to serial `commands_applied`: answers them.
  void Applied(uint64_t commands_applied, int64_t now_ns);
  /// Housekeeping: starts a recording whose file is there, stops one at its limits or whose
  /// session is gone (`session_open` says which are open), answers a stop once the file is
  /// closed, hands a loaded scene to the simulation.
  void Service(int64_t now_ns, const std::function<bool(uint64_t)>& session_open);
  /// Queues the shutdown (forces ramp to zero). False if the queue is full.
  bool BeginShutdown();

  /// Granted commands by role, for sessions without a credential of their own.
  uint32_t GrantedTo(wire::Role role) const { return authority_.GrantedTo(role); }

 private:
  struct PendingCommand {
    uint64_t serial = 0;      // set by PushCommand
    uint64_t session_id = 0;  // 0: no session to answer
    uint32_t command_id = 0;
    SimCommand::Kind kind = SimCommand::Kind::kReset;  // set by PushCommand
  };
  // The one way commands reach the simulation: numbered, queued, and remembered until the
  // simulation reports them applied. False if the queue is full (nothing is remembered).
  bool PushCommand(SimCommand command, PendingCommand pending);
  // A scene swap waits for the simulation: one scene is loaded and swapped in at a time.
  bool SwapPending() const;
  // Queues the recording's stop (answered to session_id's command_id once the file is closed;
  // 0: nobody). False if the command queue is full (then it is tried again by Service).
  bool StopRecording(uint64_t session_id, uint32_t command_id, const char* why);
  // The recording's file was created: queue its start (or answer why not).
  void StartRecordingWhenOpen(int64_t now_ns);
  // The writer closed the file after a stop: answer the stop.
  void EndRecordingWhenFinished(int64_t now_ns);
  void PollSceneLoad(int64_t now_ns);

  const DaemonConfig& config_;
  SpscQueue<SimCommand, 64>* to_simulation_;
  Answer answer_;
  Log log_;
  NetCounters* counters_;
  CommandAuthority authority_;
  std::deque<PendingCommand> pending_;
  uint64_t next_serial_ = 1;

  SceneLoader loader_;
  uint32_t next_mesh_version_;
  uint64_t load_session_id_ = 0;
  uint32_t load_command_id_ = 0;

  // A recording, from its StartRecording until its file is closed (recorder_ set).
  enum class Phase {
    kCreatingFile,  // the recorder's thread creates the file
    kRecording,     // its kStartRecording is queued: the simulation records
    kStopping,      // its kStopRecording is queued; then the writer closes the file
  };
  std::unique_ptr<Recorder> recorder_;
  Phase phase_ = Phase::kCreatingFile;
  uint64_t recording_owner_ = 0;       // the session that started it; 0: record_at_start
  uint32_t recording_command_id_ = 0;  // its StartRecording, answered once it starts
  int64_t recording_started_ns_ = 0;
  uint64_t stop_session_id_ = 0;  // whom to answer once the file is closed (0: nobody)
  uint32_t stop_command_id_ = 0;
};

}  // namespace hapfem::server
