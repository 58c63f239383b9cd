#include "server/recorder.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

namespace hapfem::server {
namespace {

Recorder::State Settled(const Recorder& r) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (r.state() == Recorder::State::kOpening && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return r.state();
}

class RecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/hapfem-recorder-XXXXXX";
    dir_ = mkdtemp(pattern);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
  const RecordingHeader header_{"hapfemd.toml", "[probe]\n", "hapfemd.toml", "[probe]\n", 1};
};

TEST_F(RecorderTest, TheWriterCreatesTheFileAndItsFolderAndClosesItWhenAsked) {
  const std::filesystem::path file = dir_ / "new" / "folder" / "run.hfrec";
  Recorder r(file, header_, 1 << 20, dir_ / "scenes");
  ASSERT_EQ(Settled(r), Recorder::State::kRecording) << r.error();
  EXPECT_TRUE(std::filesystem::is_regular_file(file));
  r.RequestFinish();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (r.state() != Recorder::State::kFinished && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_EQ(r.state(), Recorder::State::kFinished);
  EXPECT_GT(std::filesystem::file_size(file), 0u);  // the header
}

TEST_F(RecorderTest, AnExistingFileIsNeverReplaced) {
  const std::filesystem::path file = dir_ / "beam.toml";
  std::ofstream(file) << "precious\n";
  Recorder r(file, header_, 1 << 20, dir_ / "scenes");
  ASSERT_EQ(Settled(r), Recorder::State::kFailed);
  EXPECT_EQ(r.error(), "beam.toml: cannot create the recording (a file of that name exists)");
  EXPECT_FALSE(r.refused_folder());
  std::ifstream in(file);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "precious");
}

TEST_F(RecorderTest, TheSceneFolderIsRefusedWhateverItsSpelling) {
  std::filesystem::create_directories(dir_ / "scenes");
  Recorder r(dir_ / "scenes" / "." / "run.hfrec", header_, 1 << 20, dir_ / "x" / ".." / "scenes");
  ASSERT_EQ(Settled(r), Recorder::State::kFailed);
  EXPECT_TRUE(r.refused_folder());
  EXPECT_EQ(r.error().find(dir_.string()), std::string::npos) << "no server path: " << r.error();
  EXPECT_FALSE(std::filesystem::exists(dir_ / "scenes" / "run.hfrec"));
}

TEST_F(RecorderTest, ADanglingLinkIsNotFollowed) {
  std::filesystem::create_symlink(dir_ / "elsewhere", dir_ / "run.hfrec");
  Recorder r(dir_ / "run.hfrec", header_, 1 << 20, dir_ / "scenes");
  EXPECT_EQ(Settled(r), Recorder::State::kFailed);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "elsewhere"));
}

}  // namespace
}  // namespace hapfem::server
