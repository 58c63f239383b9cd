#include "server/recorder.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <vector>

#include "server/recording_generated.h"

namespace hapfem::server {
namespace {

namespace rec = hapfem::recording;

rec::Vec3d ToRecord(const Vec3& v) { return rec::Vec3d(v.x(), v.y(), v.z()); }

rec::CommandKind ToRecord(SimCommand::Kind kind) {
  switch (kind) {
    case SimCommand::Kind::kReset:
      return rec::CommandKind::Reset;
    case SimCommand::Kind::kPause:
      return rec::CommandKind::Pause;
    case SimCommand::Kind::kResume:
      return rec::CommandKind::Resume;
    case SimCommand::Kind::kSwapScene:
      return rec::CommandKind::SwapScene;
    case SimCommand::Kind::kInjectNaN:
      return rec::CommandKind::InjectNaN;
    default:
      return rec::CommandKind::ShutDown;
  }
}

void WriteRecord(std::ofstream* out, flatbuffers::FlatBufferBuilder* b) {
  out->write(reinterpret_cast<const char*>(b->GetBufferPointer()), b->GetSize());
}

// Creates the file only if nothing is at the path (not even a dangling link), so that a
// recording never replaces a file; the stream then opens the empty file that was made. Empty
// with *error set if it cannot.
std::ofstream CreateNew(const std::filesystem::path& path, std::string* error) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) {
    *error = path.filename().string() + ": cannot create the recording (" +
             (errno == EEXIST ? std::string("a file of that name exists")
                              : std::string(std::strerror(errno))) +
             ")";
    return {};
  }
  ::close(fd);
  return std::ofstream(path, std::ios::binary);
}

}  // namespace

std::string BuildFingerprint() {
  // Optimisation level and sanitizers change how floating-point expressions are contracted
  // (FMA) and scheduled, so they are part of it.
#ifdef __clang__
  std::string fingerprint = "clang " __clang_version__ ", " HAPFEM_BUILD_TYPE;
#else
  std::string fingerprint = "gcc " __VERSION__ ", " HAPFEM_BUILD_TYPE;
#endif
#if defined(__AVX2__) && defined(__FMA__)
  fingerprint += ", x86-64-v3";
#else
  fingerprint += ", baseline";
#endif
  if (*HAPFEM_SANITIZE) fingerprint += ", sanitize=" HAPFEM_SANITIZE;
  return fingerprint;
}

Recorder::Recorder(const std::filesystem::path& path, const RecordingHeader& header,
                   uint64_t max_bytes, const std::filesystem::path& never_in)
    : path_(path), queue_(std::make_unique<SpscQueue<TickRecord, 2048>>()), max_bytes_(max_bytes) {
  writer_ = std::thread([this, header, never_in] {
    if (!Open(header, never_in)) {
      state_.store(State::kFailed, std::memory_order_release);
      return;
    }
    state_.store(State::kRecording, std::memory_order_release);
    WriterLoop();
    out_.close();
    state_.store(State::kFinished, std::memory_order_release);
  });
}

Recorder::~Recorder() {
  RequestFinish();
  writer_.join();
}

bool Recorder::Open(const RecordingHeader& header, const std::filesystem::path& never_in) {
  const std::filesystem::path folder = path_.parent_path();
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) {
    error_ =
        path_.filename().string() + ": cannot create the recording folder (" + ec.message() + ")";
    return false;
  }
  std::error_code ignored;
  if (std::filesystem::weakly_canonical(folder, ignored) ==
      std::filesystem::weakly_canonical(never_in, ignored)) {
    refused_folder_ = true;
    error_ =
        "recording.directory is the scene directory: recordings are not written where scenes are "
        "loaded from";
    return false;
  }
  out_ = CreateNew(path_, &error_);
  if (!out_.is_open()) {
    if (error_.empty()) error_ = path_.filename().string() + ": cannot create the recording";
    return false;
  }
  flatbuffers::FlatBufferBuilder b;
  const auto h = rec::CreateHeaderDirect(b, kRecordingFormat, HAPFEM_VERSION,
                                         BuildFingerprint().c_str(), header.config_source.c_str(),
                                         header.config_text.c_str(), header.scene_source.c_str(),
                                         header.scene_text.c_str(), header.group_count);
  b.FinishSizePrefixed(rec::CreateRecord(b, rec::Entry::Header, h.Union()),
                       rec::RecordIdentifier());
  WriteRecord(&out_, &b);
  if (!out_) {
    error_ = path_.filename().string() + ": cannot write the recording";
    return false;
  }
  bytes_written_ = b.GetSize();
  return true;
}

void Recorder::AddScene(uint64_t serial, std::string source, std::string text, int group_count) {
  std::lock_guard<std::mutex> lock(scenes_mutex_);
  scenes_[serial] = {std::move(source), std::move(text), group_count};
}

void Recorder::WriterLoop() {
  for (;;) {
    bool any = false;
    while (std::optional<TickRecord> r = queue_->TryPop()) {
      Write(*r);
      any = true;
    }
    if (!any) {
      if (finishing_.load()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  out_.flush();
}

void Recorder::Write(const TickRecord& r) {
  flatbuffers::FlatBufferBuilder b(1024);
  std::vector<flatbuffers::Offset<rec::Command>> commands;
  for (int i = 0; i < r.command_count; ++i) {
    flatbuffers::Offset<rec::Scene> scene = 0;
    if (r.commands[i].kind == SimCommand::Kind::kSwapScene) {
      std::lock_guard<std::mutex> lock(scenes_mutex_);
      const auto it = scenes_.find(r.commands[i].serial);
      if (it != scenes_.end()) {
        scene = rec::CreateSceneDirect(b, it->second.source.c_str(), it->second.text.c_str(),
                                       it->second.group_count);
      }
    }
    commands.push_back(rec::CreateCommand(b, ToRecord(r.commands[i].kind), scene));
  }
  std::vector<rec::Probe> probes;
  for (int i = 0; i < r.probe_count; ++i) {
    const ProbeRecord& p = r.probes[i];
    const ProbeInput& in = p.input;
    probes.emplace_back(
        p.slot, in.session_id, in.pose_sequence, in.received_ns, ToRecord(in.position_m),
        rec::Quatd(in.orientation.w(), in.orientation.x(), in.orientation.y(), in.orientation.z()),
        ToRecord(in.velocity_m_per_s), in.guard.hold_ticks, in.guard.ramp_ticks,
        in.guard.max_force_n, in.guard.max_change_n, in.guard.arm_below_n, in.guard.arm_ticks,
        in.coupling.stiffness_n_per_m, in.coupling.damping_n_s_per_m, in.max_stiffness_n_per_m,
        ToRecord(p.force_n), p.flags);
  }
  const auto tick =
      rec::CreateTickDirect(b, r.tick, r.missed, r.start_ns, r.paused, &commands, &probes);
  b.FinishSizePrefixed(rec::CreateRecord(b, rec::Entry::Tick, tick.Union()),
                       rec::RecordIdentifier());
  if (bytes_written_ + b.GetSize() > max_bytes_) {
    full_.store(true, std::memory_order_relaxed);
    return;
  }
  bytes_written_ += b.GetSize();
  WriteRecord(&out_, &b);
  written_.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace hapfem::server
