#pragma once
// Writes a recording (server/recording.fbs; docs/OPERATIONS.md "Recording and replay"): the
// simulation thread pushes one TickRecord per tick into a lock-free queue (realtime-safe; a
// full queue drops the record and counts it), and a writer thread of the recorder's own creates
// the file, encodes the records and writes them: no disk work on the network thread. Scenes
// swapped in while recording are added by the network thread.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "server/sim_types.h"
#include "server/spsc_queue.h"

namespace hapfem::server {

/// The Probe layout of recording.fbs this build writes and replays.
inline constexpr uint32_t kRecordingFormat = 2;

struct RecordingHeader {
  std::string config_source;
  std::string config_text;   // the daemon config with its scene
  std::string scene_source;  // the scene being simulated: the config itself, or a scene file
  std::string scene_text;    // that scene's text (the config's text for the config's scene)
  int group_count = 0;
};

/// The build's fingerprint: compiler and instruction set, which bit-exact replay depends on.
std::string BuildFingerprint();

class Recorder {
 public:
  enum class State {
    kOpening,    // the writer thread is creating the file
    kRecording,  // the file is open with its header: the simulation may push
    kFailed,     // it could not be created (error() says why); nothing was written
    kFinished,   // after RequestFinish: everything queued is written and the file closed
  };

  /// Starts the writer thread, which creates the file (never over an existing one: O_EXCL)
  /// and its folder, unless the folder is `never_in` (the scene folder: a recording never
  /// becomes a scene file), and writes the header. No disk work on the calling thread: poll
  /// state(). It writes at most max_bytes; then it drops the ticks and says it is full.
  Recorder(const std::filesystem::path& path, const RecordingHeader& header, uint64_t max_bytes,
           const std::filesystem::path& never_in);
  ~Recorder();  // RequestFinish, then waits for the writer

  /// Any thread.
  State state() const { return state_.load(std::memory_order_acquire); }
  /// Why it failed, naming the file, not its folder (once state() is kFailed).
  const std::string& error() const { return error_; }
  /// It failed because its folder is the one it must never write into.
  bool refused_folder() const { return refused_folder_; }

  /// Simulation thread, while kRecording. @returns false if the queue was full (the record is
  /// lost; the caller counts it). Realtime-safe.
  bool Push(const TickRecord& record) { return queue_->TryPush(record); }

  /// Network thread: the text of the scene a kSwapScene command of this serial brings in
  /// (before the command is pushed to the simulation).
  void AddScene(uint64_t serial, std::string source, std::string text, int group_count);
  /// Network thread, once the simulation no longer pushes: the writer writes what is queued
  /// and closes the file, then state() is kFinished. Returns at once.
  void RequestFinish() { finishing_.store(true); }

  const std::filesystem::path& path() const { return path_; }
  int64_t ticks_written() const { return written_.load(); }
  /// Any thread: max_bytes was reached and ticks are no longer written (stop it).
  bool full() const { return full_.load(std::memory_order_relaxed); }

 private:
  struct SceneText {
    std::string source, text;
    int group_count;
  };
  // The writer thread's: creates the file and writes the header (false: error_ says why).
  bool Open(const RecordingHeader& header, const std::filesystem::path& never_in);
  void WriterLoop();
  void Write(const TickRecord& record);

  std::filesystem::path path_;
  std::ofstream out_;  // (the writer thread's)
  std::atomic<State> state_{State::kOpening};
  std::string error_;                                   // written before state_ becomes kFailed
  bool refused_folder_ = false;                         // likewise
  std::unique_ptr<SpscQueue<TickRecord, 2048>> queue_;  // 2 s at 1 kHz
  std::mutex scenes_mutex_;                             // network thread <-> writer thread only
  std::map<uint64_t, SceneText> scenes_;
  std::atomic<bool> finishing_{false};
  std::atomic<int64_t> written_{0};
  uint64_t max_bytes_, bytes_written_ = 0;  // (the writer thread's)
  std::atomic<bool> full_{false};
  std::thread writer_;
};

}  // namespace hapfem::server
