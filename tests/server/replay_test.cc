#include "server/replay.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <flatbuffers/flatbuffers.h>
#include <gtest/gtest.h>

#include "server/recorder.h"
#include "server/simulation.h"
#include "test_scene.h"

namespace hapfem::server {
namespace {

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

ReplayOptions Options(const std::filesystem::path& recording,
                      const std::filesystem::path& forces_csv = {}) {
  ReplayOptions o;
  o.recording = recording;
  o.forces_csv = forces_csv;
  return o;
}

std::filesystem::path TempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         (name + "-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "-" +
          std::to_string(getpid()));
}

// The poke in tests/data was recorded by the daemon (scripts/record-poke.sh); the forces it
// sent are in the recording and, as text, in poke_beam_forces.csv.
TEST(ReplayTest, RecordedPokeOfTheDefaultBeamReplaysToTheSameForces) {
  const std::filesystem::path csv = TempPath("poke-forces.csv");
  const ReplayReport r = Replay(Options(HAPFEM_TEST_DATA "/poke_beam.hfrec", csv));
  EXPECT_GT(r.ticks, 2000);
  EXPECT_GT(r.forces, 2000);
  if (r.same_build) {
    EXPECT_EQ(r.mismatches, 0);
    EXPECT_TRUE(ReadFile(csv) == ReadFile(HAPFEM_TEST_DATA "/poke_beam_forces.csv"));
  } else {
    // Another compiler or instruction set rounds differently: close, not identical.
    EXPECT_LT(r.max_difference_n, 1e-3) << "recorded by " << r.recorded_build;
  }
  std::filesystem::remove(csv);
}

// Records a run of the simulation with probes, commands and an overrun, and replays it.
TEST(ReplayTest, RecordingThenReplayingIsBitExact) {
  const std::filesystem::path dir = TempPath("replay-test");
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "run.hfrec";
  // The recording's header carries a daemon config with the test scene.
  const std::string config_text =
      std::string("[probe]\nradius_m = 0.02\n") + testing::kSmallBeamScene;
  const DaemonConfig config = ParseDaemonConfig(config_text, (dir / "hapfemd.toml").string(), dir);
  LoopMetrics metrics;
  int64_t forces_sent = 0;
  {
    Simulation sim(SimulationSettingsFrom(config, -1),
                   std::make_unique<SceneRuntime>(io::BuildScene(config.scene), config.contact, 1),
                   &metrics);
    RecordingHeader header{config.source, config.text, config.scene.source, config.scene.text,
                           sim.current_scene()->model().num_groups()};
    Recorder recorder(file, header, 1ull << 30, dir / "scenes");
    while (recorder.state() == Recorder::State::kOpening)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ASSERT_EQ(recorder.state(), Recorder::State::kRecording) << recorder.error();
    ASSERT_TRUE(sim.commands().TryPush(
        {.kind = SimCommand::Kind::kStartRecording, .serial = 1, .recorder = &recorder}));
    int64_t t_ns = 1'000'000'000, index = 0;
    for (int step = 0; step < 600; ++step, ++index, t_ns += 1'000'000) {
      if (step == 200) {  // an overrun: three ticks skipped
        index += 3;
        t_ns += 3'000'000;
      }
      if (step == 300) sim.commands().TryPush({.kind = SimCommand::Kind::kPause, .serial = 2});
      if (step == 350) sim.commands().TryPush({.kind = SimCommand::Kind::kResume, .serial = 3});
      if (step == 450) sim.commands().TryPush({.kind = SimCommand::Kind::kReset, .serial = 4});
      if (step < 500) {  // then the pose goes stale: hold and ramp
        ProbeInput& in = sim.probe_slot(0).write_slot();
        in.session_id = 7;
        in.pose_sequence = static_cast<uint32_t>(step + 1);
        in.received_ns = t_ns;
        in.position_m = Vec3(0.35, 0.0, 0.072 - 0.01 * std::min(1.0, step / 200.0));
        in.guard = config.force;
        sim.probe_slot(0).Publish();
      }
      sim.RunTick({index, step == 200 ? 3 : 0, 0, false}, t_ns);
      sim.outputs().Update();
      forces_sent += sim.outputs().read_slot().probes[0].force_n.norm() > 0;
    }
    ASSERT_TRUE(sim.commands().TryPush({.kind = SimCommand::Kind::kStopRecording, .serial = 5}));
    sim.RunTick({index, 0, 0, false}, t_ns);
    recorder.RequestFinish();
    while (recorder.state() != Recorder::State::kFinished)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    EXPECT_EQ(recorder.ticks_written(), 600);
  }
  ASSERT_GT(forces_sent, 100);
  const ReplayReport r = Replay(Options(file));
  EXPECT_EQ(r.ticks, 600);
  EXPECT_EQ(r.forces, 600);
  EXPECT_EQ(r.mismatches, 0);
  EXPECT_EQ(r.max_difference_n, 0.0);
  EXPECT_TRUE(r.same_build);
  std::filesystem::remove_all(dir);
}

TEST(ReplayTest, DamagedRecordingIsRefusedNamingTheRecord) {
  // Cut inside the first record from the middle on (each is a 4-byte size, then the record):
  // a cut at a fixed fraction of the file can fall between two records.
  const std::string bytes = ReadFile(HAPFEM_TEST_DATA "/poke_beam.hfrec");
  size_t record = 0;
  while (record < bytes.size() / 2) {
    record += 4 + flatbuffers::ReadScalar<uint32_t>(bytes.data() + record);
  }
  ASSERT_LT(record + 2, bytes.size());
  const std::filesystem::path cut = TempPath("cut.hfrec");
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, record + 2);
  try {
    Replay(Options(cut));
    ADD_FAILURE() << "a truncated recording was replayed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated record"), std::string::npos) << e.what();
  }
  std::filesystem::remove(cut);
  EXPECT_THROW(Replay(Options("/nonexistent.hfrec")), std::runtime_error);
}

}  // namespace
}  // namespace hapfem::server
