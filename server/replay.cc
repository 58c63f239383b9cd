#include "server/replay.h"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "server/clock.h"
#include "server/daemon_config.h"
#include "server/recorder.h"
#include "server/recording_generated.h"
#include "server/scene_loader.h"
#include "server/simulation.h"
#include "solver/io/vtu_writer.h"

namespace hapfem::server {
namespace {

namespace rec = hapfem::recording;

Vec3 FromRecord(const rec::Vec3d& v) { return Vec3(v.x(), v.y(), v.z()); }

// The records of a recording file, verified one by one.
class RecordReader {
 public:
  explicit RecordReader(const std::filesystem::path& path) : path_(path.string()) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path_ + ": cannot open the recording");
    std::ostringstream bytes;
    bytes << in.rdbuf();
    data_ = bytes.str();
  }
  /// The next record (valid until the next call), or null at the end.
  /// @throws std::runtime_error if it is damaged.
  const rec::Record* Next() {
    if (offset_ == data_.size()) return nullptr;
    const auto* at = reinterpret_cast<const uint8_t*>(data_.data()) + offset_;
    const size_t left = data_.size() - offset_;
    if (left < 4) Fail("truncated record");
    const uint32_t size = flatbuffers::ReadScalar<uint32_t>(at);
    if (size > left - 4) Fail("truncated record");
    // Records follow each other unaligned in the file: each is read from an 8-byte-aligned
    // copy (its structs hold doubles).
    aligned_.resize((size + 4 + 7) / 8);
    std::memcpy(aligned_.data(), at, size + 4);
    const auto* record = reinterpret_cast<const uint8_t*>(aligned_.data());
    flatbuffers::Verifier verifier(record, size + 4);
    if (!rec::VerifySizePrefixedRecordBuffer(verifier)) Fail("damaged record");
    offset_ += size + 4;
    ++index_;
    return rec::GetSizePrefixedRecord(record);
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw std::runtime_error(path_ + ": record " + std::to_string(index_) + ": " + what);
  }

 private:
  std::string path_;
  std::string data_;
  std::vector<uint64_t> aligned_;  // the current record
  size_t offset_ = 0;
  int64_t index_ = 0;
};

std::unique_ptr<SceneRuntime> BuildRecordedScene(io::SceneConfig scene, int group_count,
                                                 const DaemonConfig& config,
                                                 uint32_t mesh_version) {
  if (group_count > 0) {  // the count the recording ran with, not a new timing
    scene.auto_group_count = false;
    scene.grouped.partition.groups = group_count;
  }
  return SceneLoader::Build(std::move(scene), config.contact, config.tick_rate_hz, mesh_version);
}

std::filesystem::path FolderOf(const std::string& source) {
  return std::filesystem::path(source).parent_path();
}

SimCommand::Kind FromRecord(rec::CommandKind kind) {
  switch (kind) {
    case rec::CommandKind::Reset:
      return SimCommand::Kind::kReset;
    case rec::CommandKind::Pause:
      return SimCommand::Kind::kPause;
    case rec::CommandKind::Resume:
      return SimCommand::Kind::kResume;
    case rec::CommandKind::SwapScene:
      return SimCommand::Kind::kSwapScene;
    case rec::CommandKind::ShutDown:
      return SimCommand::Kind::kShutDown;
    case rec::CommandKind::InjectNaN:
      return SimCommand::Kind::kInjectNaN;
  }
  return SimCommand::Kind::kReset;
}

}  // namespace

ReplayReport Replay(const ReplayOptions& options) {
  RecordReader reader(options.recording);
  const rec::Record* first = reader.Next();
  const rec::Header* header = first ? first->entry_as_Header() : nullptr;
  if (!header || !header->config_text() || !header->config_source()) {
    reader.Fail("the first record is not a header");
  }
  if (header->format_version() != kRecordingFormat) {
    reader.Fail("recording format " + std::to_string(header->format_version()) +
                ", this build replays format " + std::to_string(kRecordingFormat));
  }
  ReplayReport report;
  report.recorded_build = header->build() ? header->build()->str() : "";
  report.same_build = report.recorded_build == BuildFingerprint();

  // The daemon's settings and the scene as they were when recording started.
  const std::string source = header->config_source()->str();
  DaemonConfig config = ParseDaemonConfig(header->config_text()->str(), source, FolderOf(source));
  if (header->scene_text() && header->scene_text()->str() != config.text) {
    const std::string scene_source = header->scene_source() ? header->scene_source()->str() : "";
    config.scene =
        io::ParseSceneConfig(header->scene_text()->str(), scene_source, FolderOf(scene_source));
  }
  uint32_t mesh_version = 1;
  LoopMetrics metrics;
  Simulation sim(SimulationSettingsFrom(config, -1),
                 BuildRecordedScene(config.scene, header->group_count(), config, mesh_version++),
                 &metrics);

  std::unique_ptr<std::FILE, int (*)(std::FILE*)> csv(nullptr, &std::fclose);
  if (!options.forces_csv.empty()) {
    csv.reset(std::fopen(options.forces_csv.c_str(), "w"));
    if (!csv) throw std::runtime_error(options.forces_csv.string() + ": cannot create");
    std::fprintf(csv.get(), "tick,slot,fx_n,fy_n,fz_n\n");
  }
  if (!options.frames_dir.empty()) std::filesystem::create_directories(options.frames_dir);

  bool paused = false;
  int64_t first_start_ns = 0;
  SteadyClock clock;
  const int64_t wall_start_ns = clock.NowNs();
  while (const rec::Record* record = reader.Next()) {
    const rec::Tick* tick = record->entry_as_Tick();
    if (!tick) reader.Fail("not a tick");
    if (report.ticks == 0) first_start_ns = tick->start_ns();
    if (options.real_time) clock.SleepUntilNs(wall_start_ns + (tick->start_ns() - first_start_ns));

    // The tick's inputs: pause state, commands, and every probe slot as it was applied.
    if (tick->paused() != paused) {
      sim.commands().TryPush(
          {.kind = tick->paused() ? SimCommand::Kind::kPause : SimCommand::Kind::kResume});
      paused = tick->paused();
    }
    if (tick->commands()) {
      for (const rec::Command* c : *tick->commands()) {
        SimCommand command{.kind = FromRecord(c->kind())};
        if (command.kind == SimCommand::Kind::kSwapScene) {
          const rec::Scene* scene = c->scene();
          if (!scene || !scene->text()) reader.Fail("a scene swap without its scene");
          const std::string scene_source = scene->source() ? scene->source()->str() : "";
          command.scene = BuildRecordedScene(
              io::ParseSceneConfig(scene->text()->str(), scene_source, FolderOf(scene_source)),
              scene->group_count(), config, mesh_version++);
        }
        if (command.kind == SimCommand::Kind::kPause) paused = true;
        if (command.kind == SimCommand::Kind::kResume) paused = false;
        if (!sim.commands().TryPush(std::move(command)))
          reader.Fail("more commands in a tick than queued");
      }
    }
    ProbeInput inputs[kMaxProbes];
    if (tick->probes()) {
      for (const rec::Probe* p : *tick->probes()) {
        if (p->slot() >= kMaxProbes) reader.Fail("probe slot out of range");
        ProbeInput& in = inputs[p->slot()];
        in.session_id = p->session_id();
        in.pose_sequence = p->pose_sequence();
        in.received_ns = p->received_ns();
        in.position_m = FromRecord(p->position_m());
        in.orientation = Eigen::Quaterniond(p->orientation().w(), p->orientation().x(),
                                            p->orientation().y(), p->orientation().z());
        in.velocity_m_per_s = FromRecord(p->velocity_m_per_s());
        in.guard = {p->hold_ticks(),   p->ramp_ticks(),  p->max_force_n(),
                    p->max_change_n(), p->arm_below_n(), p->arm_ticks()};
        in.coupling = {p->coupling_stiffness_n_per_m(), p->coupling_damping_n_s_per_m()};
        in.max_stiffness_n_per_m = p->max_stiffness_n_per_m();
      }
    }
    for (int i = 0; i < kMaxProbes; ++i) {
      sim.probe_slot(i).write_slot() = inputs[i];
      sim.probe_slot(i).Publish();
    }

    sim.RunTick({tick->tick(), tick->missed(), 0, false}, tick->start_ns());
    ++report.ticks;
    while (sim.retired().TryPop()) continue;  // the replaced scenes, freed here
    sim.outputs().Update();
    const TickOutput& out = sim.outputs().read_slot();
    if (tick->probes()) {
      for (const rec::Probe* p : *tick->probes()) {
        const Vec3 recorded = FromRecord(p->force_n());
        const Vec3& replayed = out.probes[p->slot()].force_n;
        ++report.forces;
        if (replayed != recorded) ++report.mismatches;
        report.max_difference_n =
            std::max(report.max_difference_n, (replayed - recorded).cwiseAbs().maxCoeff());
        if (csv) {
          std::fprintf(csv.get(), "%lld,%d,%.17g,%.17g,%.17g\n",
                       static_cast<long long>(tick->tick()), p->slot(), replayed.x(), replayed.y(),
                       replayed.z());
        }
      }
    }
    if (!options.frames_dir.empty() && options.frames_every_ticks > 0 &&
        tick->tick() % options.frames_every_ticks == 0) {
      char name[64];
      std::snprintf(name, sizeof name, "tick_%09lld.vtu", static_cast<long long>(tick->tick()));
      SceneRuntime* scene = sim.current_scene();
      io::WriteVtu(options.frames_dir / name, scene->model().fem().mesh(),
                   scene->state().positions_m);
    }
  }
  return report;
}

}  // namespace hapfem::server
