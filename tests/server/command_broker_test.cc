#include "server/command_broker.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>
#include <vector>

#include "test_scene.h"

namespace hapfem::server {
namespace {

constexpr int64_t kMs = 1'000'000;

struct Answered {
  uint64_t session_id;
  uint32_t command_id;
  wire::ErrorCode error;
  std::string detail;
};

// The broker between a fake network thread (these tests) and a fake simulation (the command
// queue, popped here, and the applied serials reported back), on simulated time.
class CommandBrokerTest : public ::testing::Test {
 protected:
  CommandBrokerTest() {
    char pattern[] = "/tmp/hapfem-broker-XXXXXX";
    dir_ = mkdtemp(pattern);
    std::ofstream(dir_ / "beam.toml") << testing::kSmallBeamScene;
    config_ = ParseDaemonConfig(testing::kSmallBeamScene, (dir_ / "hapfemd.toml").string(), dir_);
    scene_ = testing::SmallBeam();
    broker_ = std::make_unique<CommandBroker>(
        config_, &queue_, 2,
        [this](uint64_t session_id, uint32_t command_id, wire::ErrorCode error,
               const std::string& detail, int64_t) {
          answers_.push_back({session_id, command_id, error, detail});
        },
        [](int, std::string) {}, &counters_);
  }
  ~CommandBrokerTest() override {
    broker_.reset();
    std::filesystem::remove_all(dir_);
  }

  void Send(uint64_t session, wire::Role role, wire::CommandKind kind, uint32_t id,
            const std::string& argument = "") {
    protocol::Command m;
    m.command_id = id;
    m.kind = kind;
    m.argument.Assign(argument);
    broker_->OnCommand(session, broker_->GrantedTo(role), &rates_[session], m, scene_->model(),
                       now_ns_);
  }
  // The simulation: takes every queued command and reports them applied.
  std::vector<SimCommand> Simulate() {
    std::vector<SimCommand> taken;
    while (std::optional<SimCommand> c = queue_.TryPop()) {
      applied_ = c->serial;
      taken.push_back(std::move(*c));
    }
    now_ns_ += kMs;
    broker_->Applied(applied_, now_ns_);
    return taken;
  }
  // Housekeeping every 5 ms until `done` or 10 s of real time (the loader's and the recorder's
  // threads work in real time).
  template <typename Done>
  void ServiceUntil(Done done) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!done() && std::chrono::steady_clock::now() < deadline) {
      now_ns_ += 5 * kMs;
      broker_->Service(now_ns_, [this](uint64_t id) { return id == open_session_; });
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

  // Housekeeping and simulating until the broker queues something: what it queued.
  std::vector<SimCommand> ServiceUntilQueued() {
    std::vector<SimCommand> taken;
    ServiceUntil([&] {
      for (SimCommand& c : Simulate()) taken.push_back(std::move(c));
      return !taken.empty();
    });
    return taken;
  }

  std::filesystem::path dir_;
  DaemonConfig config_;
  std::unique_ptr<SceneRuntime> scene_;
  SpscQueue<SimCommand, 64> queue_;
  NetCounters counters_;
  std::unique_ptr<CommandBroker> broker_;
  std::vector<Answered> answers_;
  std::map<uint64_t, BucketLevel> rates_;
  uint64_t applied_ = 0;
  uint64_t open_session_ = 7;
  int64_t now_ns_ = 1'000'000'000;
};

TEST_F(CommandBrokerTest, AViewersCommandsAreRefusedAndCountedAndNeverQueued) {
  for (const wire::CommandKind kind :
       {wire::CommandKind::Reset, wire::CommandKind::Pause, wire::CommandKind::LoadScene,
        wire::CommandKind::StartRecording}) {
    Send(3, wire::Role::Viewer, kind, 1, "x");
  }
  ASSERT_EQ(answers_.size(), 4u);
  for (const Answered& a : answers_) EXPECT_EQ(a.error, wire::ErrorCode::NotAllowed);
  EXPECT_EQ(counters_.commands_not_allowed, 4u);
  EXPECT_TRUE(Simulate().empty());
}

TEST_F(CommandBrokerTest, ACommandIsAnsweredOnceTheSimulationAppliedIt) {
  Send(7, wire::Role::Haptic, wire::CommandKind::Pause, 11);
  EXPECT_TRUE(answers_.empty());
  broker_->Applied(0, now_ns_);  // not yet
  EXPECT_TRUE(answers_.empty());
  const std::vector<SimCommand> taken = Simulate();
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_EQ(taken[0].kind, SimCommand::Kind::kPause);
  ASSERT_EQ(answers_.size(), 1u);
  EXPECT_EQ(answers_[0].command_id, 11u);
  EXPECT_EQ(answers_[0].error, wire::ErrorCode::None);
}

TEST_F(CommandBrokerTest, ASessionsCommandsAreHeldToItsRate) {
  // 20 at once: the burst (8) goes, the rest are refused Busy; 2 a second after that.
  for (uint32_t id = 1; id <= 20; ++id) Send(7, wire::Role::Haptic, wire::CommandKind::Pause, id);
  EXPECT_EQ(Simulate().size(), 8u);
  EXPECT_EQ(counters_.commands_rate_limited, 12u);
  now_ns_ += 1000 * kMs;
  for (uint32_t id = 21; id <= 24; ++id) Send(7, wire::Role::Haptic, wire::CommandKind::Pause, id);
  EXPECT_EQ(Simulate().size(), 2u);
}

TEST_F(CommandBrokerTest, AFullQueueIsAnsweredBusy) {
  config_.authority.commands_burst = 100;  // (read at construction: a broker of its own)
  CommandBroker broker(
      config_, &queue_, 2,
      [this](uint64_t s, uint32_t c, wire::ErrorCode e, const std::string& d, int64_t) {
        answers_.push_back({s, c, e, d});
      },
      [](int, std::string) {}, &counters_);
  protocol::Command m;
  m.kind = wire::CommandKind::Reset;
  BucketLevel rate;
  for (uint32_t id = 1; id <= 65; ++id) {
    m.command_id = id;
    broker.OnCommand(7, broker.GrantedTo(wire::Role::Haptic), &rate, m, scene_->model(), now_ns_);
  }
  ASSERT_EQ(answers_.size(), 1u);
  EXPECT_EQ(answers_[0].command_id, 65u);
  EXPECT_EQ(answers_[0].error, wire::ErrorCode::Busy);
  EXPECT_EQ(answers_[0].detail, "command queue full");
}

TEST_F(CommandBrokerTest, ASceneLoadsOffThisThreadOneAtATimeAndErrorsNameNoFolder) {
  Send(7, wire::Role::Haptic, wire::CommandKind::LoadScene, 1, "../etc/passwd");
  ASSERT_EQ(answers_.size(), 1u);
  EXPECT_EQ(answers_[0].error, wire::ErrorCode::BadValue);
  Send(7, wire::Role::Haptic, wire::CommandKind::LoadScene, 2, "missing.toml");
  ServiceUntil([&] { return answers_.size() == 2; });
  ASSERT_EQ(answers_.size(), 2u);
  EXPECT_EQ(answers_[1].error, wire::ErrorCode::BadValue);
  EXPECT_EQ(answers_[1].detail.find(dir_.string()), std::string::npos) << answers_[1].detail;

  Send(7, wire::Role::Haptic, wire::CommandKind::LoadScene, 3, "beam.toml");
  now_ns_ += 1000 * kMs;  // (the rate)
  Send(7, wire::Role::Haptic, wire::CommandKind::LoadScene, 4, "beam.toml");
  ASSERT_EQ(answers_.size(), 3u);
  EXPECT_EQ(answers_[2].command_id, 4u);
  EXPECT_EQ(answers_[2].error, wire::ErrorCode::Busy);  // one load at a time
  const std::vector<SimCommand> taken = ServiceUntilQueued();
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_EQ(taken[0].kind, SimCommand::Kind::kSwapScene);
  ASSERT_TRUE(taken[0].scene);
  EXPECT_EQ(taken[0].scene->model().summary().mesh_version, 3u);  // each load started takes one
  ASSERT_EQ(answers_.size(), 4u);
  EXPECT_EQ(answers_[3].command_id, 3u);
  EXPECT_EQ(answers_[3].error, wire::ErrorCode::None);
}

TEST_F(CommandBrokerTest, ARecordingStartsOnceItsFileIsThereAndOnlyItsSessionStopsIt) {
  Send(7, wire::Role::Haptic, wire::CommandKind::StartRecording, 1, "run.hfrec");
  const std::vector<SimCommand> taken = ServiceUntilQueued();
  ASSERT_EQ(taken.size(), 1u);
  EXPECT_EQ(taken[0].kind, SimCommand::Kind::kStartRecording);
  EXPECT_TRUE(std::filesystem::exists(config_.recording.directory / "run.hfrec"));
  ASSERT_EQ(answers_.size(), 1u);
  EXPECT_EQ(answers_[0].error, wire::ErrorCode::None);

  now_ns_ += 1000 * kMs;
  Send(8, wire::Role::Haptic, wire::CommandKind::StopRecording, 2);
  ASSERT_EQ(answers_.size(), 2u);
  EXPECT_EQ(answers_[1].error, wire::ErrorCode::NotAllowed);
  Send(7, wire::Role::Haptic, wire::CommandKind::StartRecording, 3, "other.hfrec");
  EXPECT_EQ(answers_.back().error, wire::ErrorCode::BadValue);  // already recording

  // Its session leaves: the recording stops, and the file is closed on the writer's thread.
  open_session_ = 0;
  ServiceUntil([&] {
    for (const SimCommand& c : Simulate())
      if (c.kind == SimCommand::Kind::kStopRecording) return true;
    return false;
  });
  // A new recording may start once the old file is closed (refused "already recording" until
  // then: the writer closes it on its own thread).
  bool accepted = false;
  ServiceUntil([&] {
    const size_t before = answers_.size();
    Send(9, wire::Role::Haptic, wire::CommandKind::StartRecording, 4, "next.hfrec");
    accepted = answers_.size() == before;  // no refusal: under way
    now_ns_ += 1000 * kMs;
    return accepted;
  });
  EXPECT_TRUE(accepted) << answers_.back().detail;
}

TEST_F(CommandBrokerTest, ARecordingIntoAnExistingFileIsAnsweredWithTheWritersError) {
  std::filesystem::create_directories(config_.recording.directory);
  std::ofstream(config_.recording.directory / "taken.hfrec") << "x";
  Send(7, wire::Role::Haptic, wire::CommandKind::StartRecording, 1, "taken.hfrec");
  ServiceUntil([&] { return !answers_.empty(); });
  ASSERT_EQ(answers_.size(), 1u);
  EXPECT_EQ(answers_[0].error, wire::ErrorCode::BadValue);
  EXPECT_EQ(answers_[0].detail,
            "taken.hfrec: cannot create the recording (a file of that name exists)");
  EXPECT_TRUE(Simulate().empty());
}

}  // namespace
}  // namespace hapfem::server
