#include "server/command_broker.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <optional>
#include <system_error>
#include <thread>

namespace hapfem::server {
namespace {

// An InjectStall argument: milliseconds in [1, 10000].
std::optional<int> StallMs(std::string_view text) {
  int ms = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), ms);
  if (error != std::errc() || end != text.data() + text.size() || ms < 1 || ms > 10'000)
    return std::nullopt;
  return ms;
}

}  // namespace

CommandBroker::CommandBroker(const DaemonConfig& config, SpscQueue<SimCommand, 64>* to_simulation,
                             uint32_t first_mesh_version, Answer answer, Log log,
                             NetCounters* counters)
    : config_(config),
      to_simulation_(to_simulation),
      answer_(std::move(answer)),
      log_(std::move(log)),
      counters_(counters),
      authority_(config.authority),
      loader_(config.scene_directory, config.contact, config.tick_rate_hz),
      next_mesh_version_(first_mesh_version) {}

void CommandBroker::OnCommand(uint64_t session_id, uint32_t granted, BucketLevel* rate,
                              const protocol::Command& m, const SceneModel& scene, int64_t now_ns) {
  if (const std::optional<CommandRefusal> refused =
          authority_.Check(granted, m.kind, rate, now_ns)) {
    ++(refused->code == wire::ErrorCode::NotAllowed ? counters_->commands_not_allowed
                                                    : counters_->commands_rate_limited);
    return answer_(session_id, m.command_id, refused->code,
                   std::string(wire::EnumNameCommandKind(m.kind)) + ": " + refused->detail, now_ns);
  }
  SimCommand c;
  switch (m.kind) {
    case wire::CommandKind::Reset:
      c.kind = SimCommand::Kind::kReset;
      break;
    case wire::CommandKind::Pause:
      c.kind = SimCommand::Kind::kPause;
      break;
    case wire::CommandKind::Resume:
      c.kind = SimCommand::Kind::kResume;
      break;
    case wire::CommandKind::LoadScene: {
      if (loader_.busy() || SwapPending()) {
        return answer_(session_id, m.command_id, wire::ErrorCode::Busy,
                       "another scene is being loaded", now_ns);
      }
      std::string error;
      if (!loader_.Start(std::string(m.argument.view()), next_mesh_version_, &error))
        return answer_(session_id, m.command_id, wire::ErrorCode::BadValue, error, now_ns);
      ++next_mesh_version_;
      load_session_id_ = session_id;
      load_command_id_ = m.command_id;
      log_(spdlog::level::info, "loading scene " + std::string(m.argument.view()) +
                                    " for session " + std::to_string(session_id));
      return;
    }
    case wire::CommandKind::StartRecording: {
      const auto [code, error] =
          StartRecording(std::string(m.argument.view()), session_id, m.command_id, scene, now_ns);
      if (code != wire::ErrorCode::None) answer_(session_id, m.command_id, code, error, now_ns);
      return;
    }
    case wire::CommandKind::StopRecording:
      if (!recorder_) {
        return answer_(session_id, m.command_id, wire::ErrorCode::BadValue, "not recording",
                       now_ns);
      }
      if (recording_owner_ != session_id) {
        return answer_(session_id, m.command_id, wire::ErrorCode::NotAllowed,
                       "the recording belongs to the session that started it", now_ns);
      }
      if (phase_ == Phase::kCreatingFile) {
        return answer_(session_id, m.command_id, wire::ErrorCode::Busy,
                       "the recording's file is still being created", now_ns);
      }
      if (!StopRecording(session_id, m.command_id, "stopped by its session")) {
        return answer_(session_id, m.command_id, wire::ErrorCode::Busy, "command queue full",
                       now_ns);
      }
      return;
    case wire::CommandKind::InjectStall:
    case wire::CommandKind::InjectNaN: {
      if (!config_.fault_injection) {
        return answer_(session_id, m.command_id, wire::ErrorCode::NotAllowed,
                       "fault injection is off (testing.fault_injection)", now_ns);
      }
      c.kind = SimCommand::Kind::kInjectNaN;
      if (m.kind == wire::CommandKind::InjectStall) {
        const std::optional<int> ms = StallMs(m.argument.view());
        if (!ms) {
          return answer_(session_id, m.command_id, wire::ErrorCode::BadValue,
                         "InjectStall: give the stall in ms, an integer in [1, 10000]", now_ns);
        }
        c.kind = SimCommand::Kind::kInjectStall;
        c.stall_ns = *ms * 1'000'000LL;
      }
      break;
    }
  }
  log_(spdlog::level::info, std::string("command ") + wire::EnumNameCommandKind(m.kind) +
                                " from session " + std::to_string(session_id));
  if (!PushCommand(std::move(c), {0, session_id, m.command_id}))
    answer_(session_id, m.command_id, wire::ErrorCode::Busy, "command queue full", now_ns);
}

bool CommandBroker::PushCommand(SimCommand command, PendingCommand pending) {
  command.serial = next_serial_;
  pending.serial = command.serial;
  pending.kind = command.kind;
  if (!to_simulation_->TryPush(std::move(command))) return false;
  ++next_serial_;
  pending_.push_back(pending);
  return true;
}

bool CommandBroker::SwapPending() const {
  return std::any_of(pending_.begin(), pending_.end(), [](const PendingCommand& p) {
    return p.kind == SimCommand::Kind::kSwapScene;
  });
}

std::pair<wire::ErrorCode, std::string> CommandBroker::StartRecording(const std::string& file_name,
                                                                      uint64_t session_id,
                                                                      uint32_t command_id,
                                                                      const SceneModel& scene,
                                                                      int64_t now_ns) {
  if (recorder_) {
    return {wire::ErrorCode::BadValue,
            "already recording to " + recorder_->path().filename().string()};
  }
  if (std::optional<std::string> problem = FileNameProblem(file_name, "recording"))
    return {wire::ErrorCode::BadValue, *problem};
  RecordingHeader header;
  header.config_source = config_.source;
  header.config_text = config_.text;
  header.scene_source = scene.scene().config.source;
  header.scene_text = scene.scene().config.text;
  header.group_count = scene.num_groups();
  try {
    recorder_ = std::make_unique<Recorder>(config_.recording.directory / file_name, header,
                                           config_.recording.max_bytes, config_.scene_directory);
  } catch (const std::system_error& e) {  // no thread for the writer
    return {wire::ErrorCode::Busy, std::string("cannot start the recording's writer: ") + e.what()};
  }
  recording_owner_ = session_id;
  recording_command_id_ = command_id;
  phase_ = Phase::kCreatingFile;
  StartRecordingWhenOpen(now_ns);  // usually still being created: the next services see it
  return {wire::ErrorCode::None, ""};
}

void CommandBroker::StartRecordingWhenOpen(int64_t now_ns) {
  if (!recorder_ || phase_ != Phase::kCreatingFile) return;
  switch (recorder_->state()) {
    case Recorder::State::kOpening:
      return;
    case Recorder::State::kRecording:
      break;
    case Recorder::State::kFailed:
    case Recorder::State::kFinished:
      log_(spdlog::level::err, "recording not started: " + recorder_->error());
      answer_(recording_owner_, recording_command_id_,
              recorder_->refused_folder() ? wire::ErrorCode::NotAllowed : wire::ErrorCode::BadValue,
              recorder_->error(), now_ns);
      recorder_.reset();
      return;
  }
  SimCommand c;
  c.kind = SimCommand::Kind::kStartRecording;
  c.recorder = recorder_.get();
  if (!PushCommand(std::move(c), {0, recording_owner_, recording_command_id_})) {
    answer_(recording_owner_, recording_command_id_, wire::ErrorCode::Busy, "command queue full",
            now_ns);
    recorder_.reset();  // nothing was pushed to it: the writer ends at once
    return;
  }
  phase_ = Phase::kRecording;
  recording_started_ns_ = now_ns;
  log_(spdlog::level::info, "recording to " + recorder_->path().string());
}

bool CommandBroker::AwaitRecordingStart(const std::function<int64_t()>& now_ns,
                                        std::string* error) {
  while (recorder_ && recorder_->state() == Recorder::State::kOpening)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (recorder_ && recorder_->state() != Recorder::State::kRecording) *error = recorder_->error();
  StartRecordingWhenOpen(now_ns());
  return recorder_ && phase_ == Phase::kRecording;
}

void CommandBroker::EndRecordingWhenFinished(int64_t now_ns) {
  if (!recorder_ || phase_ != Phase::kStopping || recorder_->state() != Recorder::State::kFinished)
    return;
  const std::string detail = std::to_string(recorder_->ticks_written()) + " ticks in " +
                             recorder_->path().filename().string();
  log_(spdlog::level::info, "recording stopped: " + detail);
  if (stop_session_id_ != 0)
    answer_(stop_session_id_, stop_command_id_, wire::ErrorCode::None, detail, now_ns);
  recorder_.reset();
}

bool CommandBroker::StopRecording(uint64_t session_id, uint32_t command_id, const char* why) {
  if (!recorder_ || phase_ != Phase::kRecording) return true;
  if (!PushCommand({.kind = SimCommand::Kind::kStopRecording}, {0, session_id, command_id}))
    return false;
  phase_ = Phase::kStopping;
  log_(spdlog::level::info, std::string("recording ") + why);
  return true;
}

void CommandBroker::Applied(uint64_t commands_applied, int64_t now_ns) {
  while (!pending_.empty() && pending_.front().serial <= commands_applied) {
    const PendingCommand c = pending_.front();
    pending_.pop_front();
    if (c.kind == SimCommand::Kind::kStopRecording && recorder_) {
      // The simulation no longer pushes: the writer closes the file on its own thread, and
      // the stop is answered when it has (EndRecordingWhenFinished).
      recorder_->RequestFinish();
      stop_session_id_ = c.session_id;
      stop_command_id_ = c.command_id;
      continue;
    }
    if (c.session_id != 0) answer_(c.session_id, c.command_id, wire::ErrorCode::None, "", now_ns);
  }
}

void CommandBroker::Service(int64_t now_ns, const std::function<bool(uint64_t)>& session_open) {
  StartRecordingWhenOpen(now_ns);
  EndRecordingWhenFinished(now_ns);
  if (recorder_ && phase_ == Phase::kRecording) {
    if (recorder_->full()) {
      StopRecording(0, 0, "stopped at recording.max_bytes");
    } else if (now_ns - recording_started_ns_ > config_.recording.max_duration_s * 1e9) {
      StopRecording(0, 0, "stopped at recording.max_duration_s");
    } else if (recording_owner_ != 0 && !session_open(recording_owner_)) {
      StopRecording(0, 0, "stopped: the session that started it left");
    }
  }
  PollSceneLoad(now_ns);
}

void CommandBroker::PollSceneLoad(int64_t now_ns) {
  // A scene load that finished: hand the scene to the simulation, or report the error.
  std::unique_ptr<SceneRuntime> loaded;
  std::string error;
  if (loader_.Poll(&loaded, &error)) {
    if (!loaded) {
      log_(spdlog::level::err, "scene load failed: " + error);
      answer_(load_session_id_, load_command_id_, wire::ErrorCode::BadValue, error, now_ns);
    } else {
      log_(spdlog::level::info, "scene loaded: " + loaded->model().description());
      if (recorder_) {  // the recording keeps the scene's text for its replay
        recorder_->AddScene(next_serial_, loaded->model().scene().config.source,
                            loaded->model().scene().config.text, loaded->model().num_groups());
      }
      SimCommand c;
      c.kind = SimCommand::Kind::kSwapScene;
      c.scene = std::move(loaded);
      if (!PushCommand(std::move(c), {0, load_session_id_, load_command_id_})) {
        answer_(load_session_id_, load_command_id_, wire::ErrorCode::Busy, "command queue full",
                now_ns);
      }
    }
  }
}

bool CommandBroker::BeginShutdown() {
  return PushCommand({.kind = SimCommand::Kind::kShutDown}, {});
}

}  // namespace hapfem::server
