// The client examples (C, Python) and tools against the real hapfemd on 127.0.0.1: each runs
// as its own process, bounded in time, and must exit 0 having felt a force or got its data.
#include <gtest/gtest.h>

#include <png.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <vector>

#include "daemon_process.h"

namespace hapfem::client {
namespace {

using server::testing::DaemonConfigText;
using server::testing::DaemonProcess;
using server::testing::RunProgram;

TEST(ExamplesTest, TheCExampleConnectsAndFeelsAForce) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  std::string output;
  const int status = RunProgram(HAPFEM_C_EXAMPLE, {"127.0.0.1", std::to_string(daemon.udp_port())},
                                30000, &output);
  EXPECT_EQ(status, 0) << output;
  EXPECT_NE(output.find("connected: 1000 Hz"), std::string::npos) << output;
  EXPECT_NE(output.find("largest"), std::string::npos) << output;
}

TEST(ExamplesTest, ThePythonExampleFeelsAForceAndGetsTheMeshAndAFrame) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  std::string output;
  const int status =
      RunProgram("/usr/bin/env",
                 {"PYTHONPATH=" HAPFEM_PYTHON_CLIENT, "/usr/bin/python3",
                  HAPFEM_PYTHON_CLIENT "/example.py", "--port", std::to_string(daemon.udp_port())},
                 60000, &output);
  EXPECT_EQ(status, 0) << output;
  EXPECT_NE(output.find("haptic: connected, 1000 Hz"), std::string::npos) << output;
  EXPECT_NE(output.find("viewer: mesh of"), std::string::npos) << output;
}

// The load tester's short run passes its thresholds (the exit status 3 of a missed one is the
// next test's). They are loose enough for a shared 2-core VM held up by other work (with four
// busy processes beside the ASan build, 62 % of the ticks were missed) and still catch a broken
// stream: no loss above 20 %, the p99 latency within 250 ms, a fifth of the frames complete, a
// tenth of the run's ticks run. Speed is bench/'s business.
TEST(ExamplesTest, TheLoadTestersShortRunPassesItsThresholds) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  const std::string json = (daemon.directory() / "load.json").string();
  std::string output;
  const int status = RunProgram(HAPFEM_LOAD,
                                {"--port",
                                 std::to_string(daemon.udp_port()),
                                 "--http-port",
                                 std::to_string(daemon.http_port()),
                                 "--haptic",
                                 "2",
                                 "--viewers",
                                 "1",
                                 "--observers",
                                 "1",
                                 "--duration",
                                 "2",
                                 "--motion",
                                 "poke",
                                 "--centre",
                                 "0.3,0,0.07",
                                 "--depth",
                                 "0.006",
                                 "--json",
                                 json,
                                 "--max-loss",
                                 "0.2",
                                 "--max-latency-p99-ms",
                                 "250",
                                 "--min-frame-completeness",
                                 "0.2",
                                 "--max-missed-ticks",
                                 "0.9"},
                                30000, &output);
  EXPECT_EQ(status, 0) << output;
  EXPECT_NE(output.find("4 connected"), std::string::npos) << output;
  // Its output is a pipe, not a terminal: no progress lines.
  EXPECT_EQ(output.find(" sessions up, "), std::string::npos) << output;
  std::ifstream in(json);
  const nlohmann::json figures = nlohmann::json::parse(in);  // throws if it is not JSON
  EXPECT_EQ(figures.at("passed"), true) << figures.dump(2);
  EXPECT_EQ(figures.at("sessions").size(), 4u);
  EXPECT_GE(figures.at("windows").size(), 19u);  // 2 s in windows of 0.1 s
  EXPECT_TRUE(figures.at("totals").at("latency_ms").at("p99").is_number());
}

TEST(ExamplesTest, TheLoadTesterShowsItsProgressOnceASecond) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  std::string output;
  const int status = RunProgram(HAPFEM_LOAD,
                                {"--port", std::to_string(daemon.udp_port()), "--http-port", "0",
                                 "--duration", "3", "--progress", "on"},
                                30000, &output);
  EXPECT_EQ(status, 0) << output;
  // At 1 s and 2 s into the 3 s run; the summary follows at the end.
  EXPECT_NE(output.find("hapfem-load: 1/3 s, 1/1 sessions up, "), std::string::npos) << output;
  EXPECT_NE(output.find("hapfem-load: 2/3 s, 1/1 sessions up, "), std::string::npos) << output;
  size_t lines = 0;
  for (size_t at = output.find(" sessions up, "); at != std::string::npos;
       at = output.find(" sessions up, ", at + 1))
    ++lines;
  EXPECT_EQ(lines, 2u) << output;
}

TEST(ExamplesTest, TheLoadTesterExitsThreeWhenAThresholdIsMissed) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  std::string output;
  // No pose is answered within a nanosecond.
  const int status = RunProgram(HAPFEM_LOAD,
                                {"--port", std::to_string(daemon.udp_port()), "--http-port", "0",
                                 "--duration", "0.5", "--max-latency-p99-ms", "0.000001"},
                                30000, &output);
  EXPECT_EQ(status, 3) << output;
  EXPECT_NE(output.find("THRESHOLD NOT MET: pose->force latency p99"), std::string::npos) << output;
}

// The device bridge with its simulated Touch: the scripted hand pokes the beam and the device
// feels it. The rendered force does about 20 mJ of work each way over the poke (2 N over 1 cm).
// Its net work puts at most 1 mJ into the hand (exact passivity is bench/haptics' business, on
// simulated time: here the servo runs on the VM's wall clock, whose late ticks put the simulated
// device's time and the server's out of step), and takes out at most a quarter of the poke's:
// the body's damping and the passivity controller's damper dissipate, but the hand feels a
// spring, not a brake. (A CI run with 46 late ticks measured -2.2 mJ, 0.7 mJ of it the damper's.)
TEST(ExamplesTest, TheDeviceBridgeTouchesTheBeamAndFeelsAForce) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  const std::string json = (daemon.directory() / "device.json").string();
  std::string output;
  const int status = RunProgram(HAPFEM_DEVICE,
                                {"--port", std::to_string(daemon.udp_port()), "--duration", "3",
                                 "--expect-force", "0.3", "--json", json},
                                30000, &output);
  EXPECT_EQ(status, 0) << output;
  std::ifstream in(json);
  const nlohmann::json figures = nlohmann::json::parse(in);
  ASSERT_TRUE(figures.at("work_j").is_number()) << figures.dump(2);  // at() throws if absent
  const double work_j = figures.at("work_j");
  std::cout << "work of the rendered force on the device: " << work_j << " J\n";
  EXPECT_LE(work_j, 1e-3) << figures.dump(2);
  EXPECT_GE(work_j, -5e-3) << figures.dump(2);
  // The printed verdict is the sign of the work, whichever it is.
  EXPECT_EQ(figures.at("passive"), work_j <= 0.0);
  EXPECT_NE(output.find(work_j <= 0.0 ? ": passive (" : ": ACTIVE ("), std::string::npos) << output;
}

// LeakSanitizer's reports in a program's output, but those of the GL driver: Mesa's driver is
// loaded with dlopen (and unloaded) and built without frame pointers, so its blocks show as
// indirect leaks from calloc with one garbage frame (an address in whatever library happens to
// be mapped there: libubsan or libasan, run to run). A leak of hapfem's is direct, or has a
// frame of hapfem's. Returns the other reports.
std::string UnexplainedLeaks(const std::string& output) {
  std::string unexplained, block;
  bool ours = false;
  std::istringstream lines(output);
  const auto close = [&] {
    if (ours) unexplained += block;
    block.clear();
  };
  for (std::string line; std::getline(lines, line);) {
    if (line.find("leak of") != std::string::npos) {
      close();
      block = line + "\n";
      ours = line.find("Direct leak") != std::string::npos;
    } else if (!block.empty() && line.rfind("    #", 0) == 0) {
      block += line + "\n";
      ours |= line.find("hapfem") != std::string::npos;
    } else if (!block.empty()) {
      close();
    }
  }
  close();
  return unexplained;
}

// An RGB image read back from a PNG (libpng), rows top first.
struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  // The body's colour when lit (orange: red over green over blue); the proxies are red or blue,
  // the background grey-blue, the text white.
  bool Body(int x, int y) const {
    const uint8_t* p = &rgb[3 * (static_cast<size_t>(y) * width + x)];
    return p[0] > 60 && p[1] > p[0] / 2 && p[2] < p[1] && p[0] - p[2] > 40;
  }
};

Image ReadPng(const std::string& path) {
  Image image;
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) return image;
  png.format = PNG_FORMAT_RGB;
  image.rgb.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, image.rgb.data(), 0, nullptr)) return Image();
  image.width = static_cast<int>(png.width);
  image.height = static_cast<int>(png.height);
  return image;
}

// hapfem-view headless under Xvfb (640 x 480) against the daemon, `frames` frames after the
// first; --screenshot and the rest are the caller's. Under the sanitizers LeakSanitizer reports
// without failing the viewer; the tests then fail on every leak but the GL driver's
// (UnexplainedLeaks).
std::vector<std::string> ViewerCommand(uint16_t port, int frames) {
  return {"LSAN_OPTIONS=exitcode=0",
          "/usr/bin/xvfb-run",
          "-a",
          "-s",
          "-screen 0 1024x768x24",
          HAPFEM_VIEW,
          "--port",
          std::to_string(port),
          "--width",
          "640",
          "--height",
          "480",
          "--frames",
          std::to_string(frames)};
}

// On a scene with a visual surface the viewer draws it, rebuilt from the frames; with
// --fem-surface the FEM's. Both show the same body: their silhouettes differ by the embedding
// error only (at most 2.7 mm on a 0.19 m organ: a few pixels along the outline).
TEST(ExamplesTest, TheViewerDrawsTheVisualSurfaceWhereTheFemSurfaceIs) {
  // Without gravity the organ stays at rest: the two screenshots, taken at different times,
  // show the same body, and differ by the surfaces alone.
  std::string config = server::testing::OrganDaemonConfigText();
  const std::string gravity = "gravity_m_per_s2 = [0.0, 0.0, -9.81]";
  ASSERT_NE(config.find(gravity), std::string::npos);
  config.replace(config.find(gravity), gravity.size(), "gravity_m_per_s2 = [0.0, 0.0, 0.0]");
  DaemonProcess daemon(config);
  ASSERT_TRUE(daemon.running());
  const std::string visual = (daemon.directory() / "visual.png").string();
  const std::string fem = (daemon.directory() / "fem.png").string();
  const std::vector<std::string> common = ViewerCommand(daemon.udp_port(), 10);
  std::vector<std::string> with_visual = common, with_fem = common;
  with_visual.insert(with_visual.end(), {"--screenshot", visual});
  with_fem.insert(with_fem.end(), {"--screenshot", fem, "--fem-surface"});
  std::string output;
  ASSERT_EQ(RunProgram("/usr/bin/env", with_visual, 60000, &output), 0) << output;
  EXPECT_NE(output.find("the visual surface, 5120 triangles"), std::string::npos) << output;
  EXPECT_EQ(UnexplainedLeaks(output), "") << output;
  ASSERT_EQ(RunProgram("/usr/bin/env", with_fem, 60000, &output), 0) << output;
  EXPECT_NE(output.find("the FEM surface, 1296 triangles"), std::string::npos) << output;
  EXPECT_EQ(UnexplainedLeaks(output), "") << output;
  const Image a = ReadPng(visual), b = ReadPng(fem);
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  int body_a = 0, body_b = 0, differ = 0;
  for (int y = 100; y < a.height; ++y)  // below the text
    for (int x = 0; x < a.width; ++x) {
      body_a += a.Body(x, y);
      body_b += b.Body(x, y);
      differ += a.Body(x, y) != b.Body(x, y);
    }
  std::cout << "visual surface " << body_a << " px, FEM surface " << body_b << " px, " << differ
            << " px differ\n";
  const int area = a.width * (a.height - 100);
  EXPECT_GT(body_a, area / 20);
  EXPECT_LT(differ, body_a / 20);
}

// The viewer's headless screenshot (under Xvfb) shows the body, and the body's pixels change
// when a probe presses it (the test beam has no gravity: at rest it is straight).
TEST(ExamplesTest, TheViewersScreenshotShowsTheBodyAndChangesWhenAProbePressesIt) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  const std::string rest = (daemon.directory() / "rest.png").string();
  const std::string pressed = (daemon.directory() / "pressed.png").string();
  const std::vector<std::string> common = ViewerCommand(daemon.udp_port(), 20);
  std::vector<std::string> at_rest = common, pressing = common;
  at_rest.insert(at_rest.end(), {"--screenshot", rest});
  pressing.insert(pressing.end(), {"--screenshot", pressed, "--probe-at", "0.35,0,0.05"});
  std::string output;
  ASSERT_EQ(RunProgram("/usr/bin/env", at_rest, 60000, &output), 0) << output;
  ASSERT_EQ(RunProgram("/usr/bin/env", pressing, 60000, &output), 0) << output;
  EXPECT_EQ(UnexplainedLeaks(output), "") << output;
  EXPECT_NE(output.find("probe in contact"), std::string::npos) << output;
  const Image a = ReadPng(rest), b = ReadPng(pressed);
  ASSERT_EQ(a.width, 640);
  ASSERT_EQ(b.width, 640);
  ASSERT_EQ(a.height, b.height);
  int body = 0, changed = 0;
  for (int y = 100; y < a.height; ++y)  // below the text
    for (int x = 0; x < a.width; ++x) {
      body += a.Body(x, y);
      changed += a.Body(x, y) != b.Body(x, y);
    }
  const int area = a.width * (a.height - 100);
  std::cout << "body " << 100.0 * body / area << " % of the image, " << changed
            << " pixels changed by the press\n";
  EXPECT_GT(body, area / 20);  // the body fills a good part of the view
  EXPECT_GT(changed, 500);     // the tip bends and the proxy sits on it
}

// A recorded pose file: the device bridge records its poses, the load tester replays them.
TEST(ExamplesTest, TheLoadTesterReplaysThePosesTheDeviceBridgeRecorded) {
  DaemonProcess daemon(DaemonConfigText(""));
  ASSERT_TRUE(daemon.running());
  const std::string poses = (daemon.directory() / "poses.txt").string();
  std::string output;
  ASSERT_EQ(RunProgram(HAPFEM_DEVICE,
                       {"--port", std::to_string(daemon.udp_port()), "--duration", "1",
                        "--record-poses", poses},
                       30000, &output),
            0)
      << output;
  std::ifstream in(poses);
  int lines = 0;
  for (std::string line; std::getline(in, line);) lines += !line.empty() && line[0] != '#';
  EXPECT_EQ(lines, 1000);  // one per servo tick
  output.clear();
  EXPECT_EQ(
      RunProgram(HAPFEM_LOAD,
                 {"--port", std::to_string(daemon.udp_port()), "--http-port", "0", "--duration",
                  "1", "--motion", "replay", "--replay", poses, "--max-loss", "0.05"},
                 30000, &output),
      0)
      << output;
  EXPECT_NE(output.find("1 haptic (replay"), std::string::npos) << output;
}

TEST(ExamplesTest, TheLoadTesterRefusesAnAddressThatIsNotLoopback) {
  std::string output;
  const int status =
      RunProgram(HAPFEM_LOAD, {"--host", "192.0.2.1", "--duration", "0.1"}, 10000, &output);
  EXPECT_EQ(status, 2) << output;
  EXPECT_NE(output.find("loopback only"), std::string::npos) << output;
}

}  // namespace
}  // namespace hapfem::client
