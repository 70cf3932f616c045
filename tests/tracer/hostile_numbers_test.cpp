// Hostile numbers (issue 14, points 4, 7, 8 and 9): frame patterns wider
// than any buffer, cameras beyond the coordinate bound, absurd thread
// counts and contact sheets of tall thin frames. The functions that decide
// are checked against hand-worked values; where the program used to crash
// (a signal) it is run and must exit 2, writing nothing.
#include <gtest/gtest.h>

#include <climits>
#include <set>
#include <string>
#include <vector>

#include "scene/camera.h"
#include "tests/test_support.h"
#include "tracer/cli/commands.h"
#include "tracer/output/contact_sheet.h"
#include "tracer/sequence/frame_pattern.h"
#include "tracer/kernel/render.h"
#include "tracer/view/viewer.h"

namespace {

using test_support::data_file;
using test_support::read_image;
using test_support::RunResult;
using test_support::TempDir;
using test_support::write_bytes;

// skelray ARGS, stopped after `seconds` (`timeout` exits 124 then; SIGKILL
// 5 s later, as SIGTERM waits for a render's tile), so a regression that
// hangs fails instead of stalling the suite.
RunResult run_bounded(const std::vector<std::string>& args, const TempDir& logs, int seconds = 60) {
  std::vector<std::string> a = {"-k", "5", std::to_string(seconds), SKELRAY_BINARY};
  a.insert(a.end(), args.begin(), args.end());
  return test_support::run_program("timeout", a, logs);
}

bool have_xvfb() { return std::system("command -v xvfb-run > /dev/null 2>&1") == 0; }

// skelray view ARGS in a virtual screen, as tests/tracer/view_test.cpp runs it.
RunResult run_view(const std::vector<std::string>& args, const TempDir& logs) {
  std::vector<std::string> a = {"-k", "5", "120", "xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", SKELRAY_BINARY, "view"};
  a.insert(a.end(), args.begin(), args.end());
  return test_support::run_program("timeout", a, logs);
}

const std::vector<std::string> kTiny = {"--width", "16", "--height", "9", "--spp", "1", "-q"};

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// A refused run: exit 2 (not a signal: 128 + N), one error line naming
// the command, and nothing left in `dir`.
void expect_refused(const RunResult& r, const TempDir& dir, const std::string& command = "render") {
  EXPECT_EQ(r.exit_code, 2) << (r.exit_code > 128 ? "killed by signal " + std::to_string(r.exit_code - 128) : "")
                            << "; stderr: " << r.err.substr(0, 800);
  EXPECT_EQ(r.err.rfind("skelray " + command + ": error: ", 0), 0u) << r.err.substr(0, 800);
  EXPECT_TRUE(dir.entries().empty()) << "a refused run wrote " << *dir.entries().begin();
}

// ---- 4. frame patterns of any width -------------------------------------------------

TEST(WideFramePattern, FortyHashesGiveFortyDigits) {
  // Forty '#' are forty digits: 39 zeros and the 7.
  const std::string hashes(40, '#');
  EXPECT_EQ(tracer::frame_path("t." + hashes + ".png", 7), "t." + std::string(39, '0') + "7.png");
  EXPECT_NE(tracer::frame_path("t." + hashes + ".png", 1), tracer::frame_path("t." + hashes + ".png", 2));
  // printf's spelling: %040d is the same width.
  EXPECT_EQ(tracer::frame_path("t.%040d.png", 123), "t." + std::string(37, '0') + "123.png");
}

TEST(WideFramePattern, TheSignCountsInTheWidth) {
  // As printf's %032d: '-', 30 zeros and the 5 make 32 characters.
  EXPECT_EQ(tracer::frame_path("t." + std::string(32, '#') + ".exr", -5), "t.-" + std::string(30, '0') + "5.exr");
  EXPECT_EQ(tracer::frame_path("t.#.exr", INT_MIN), "t.-2147483648.exr");
  EXPECT_EQ(tracer::frame_path("t.####.exr", -5), "t.-005.exr");
}

TEST(WideFramePattern, FileNamesPastNameMaxAreRefused) {
  // "t." + N digits + ".png" is N + 6 bytes: N = 249 is 255, the most a name may have.
  EXPECT_EQ(tracer::check_frame_names("out/t." + std::string(249, '#') + ".png", 0, 10), "");
  const std::string err = tracer::check_frame_names("out/t." + std::string(250, '#') + ".png", 0, 10);
  EXPECT_NE(err.find("at most 255 bytes, found 256"), std::string::npos) << err;
  // A number wider than its pattern: frame 1000000 in "t.#.png" is 13 bytes, fine.
  EXPECT_EQ(tracer::check_frame_names("t.#.png", 0, 1000000), "");
}

TEST(WideFramePattern, ATurntableOfFortyHashesWritesEveryFrame) {
  TempDir dir("hostile_pattern"), logs("hostile_logs");
  const std::string hashes(40, '#');
  const RunResult r = run_bounded(
      concat({"render", data_file("test.skel"), "--turntable", "2", "-o", dir.file("t." + hashes + ".png")}, kTiny), logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"t." + std::string(40, '0') + ".png",
                                                  "t." + std::string(39, '0') + "1.png"}));
}

TEST(WideFramePattern, APatternNoFileSystemTakesIsRefusedBeforeRendering) {
  TempDir dir("hostile_pattern"), logs("hostile_logs");
  const RunResult r = run_bounded(
      concat({"render", data_file("test.skel"), "--turntable", "2", "-o", dir.file("t." + std::string(300, '#') + ".png")},
             kTiny),
      logs);
  expect_refused(r, dir);
  EXPECT_NE(r.err.find("at most 255 bytes"), std::string::npos) << r.err;
}

// ---- 7. cameras within the coordinate bound ----------------------------------------

// (The view's moves past the bound: viewer_test, beside the moves.)

TEST(CameraBound, RenderRefusesCamerasBeyondTheBound) {
  const std::string skel = data_file("test.skel");
  const std::vector<std::vector<std::string>> bad = {
      {"--camera-pos", "1e19,1,5"},
      {"--camera-pos", "0,1,5", "--look-at", "1e300,0,0"},
      {"--fov", "1e-30"},  // auto-framed from 1e30 away
      {"--fov", "nan"},
      {"--turntable", "2", "--degrees", "nan"},
      {"--turntable", "2", "--start-angle", "inf"},
      {"--turntable", "2", "--degrees", "1.7e308"},  // 1.7e308 · k / 360 overflows for k >= 2
      {"--turntable", "2", "--distance", "1e19"},
      {"--turntable", "2", "--distance", "inf"},
      {"--turntable", "2", "--elevation", "nan"},
  };
  for (const auto& opts : bad) {
    std::string label;
    for (const std::string& o : opts) label += o + " ";
    SCOPED_TRACE(label);
    TempDir dir("hostile_camera"), logs("hostile_logs");
    const bool turntable = opts[0] == "--turntable";
    expect_refused(run_bounded(concat(concat({"render", skel, "-o", dir.file(turntable ? "t.#.png" : "a.png")}, kTiny),
                                      opts),
                               logs),
                   dir);
  }
}

TEST(CameraBound, ACameraPathKeyAt1e30IsRefusedBeforeAnyFrame) {
  TempDir dir("hostile_camera"), files("hostile_files"), logs("hostile_logs");
  // The second key at x = 1e30; frame 0 sits on the first, and was written
  // before the abort at frame 1.
  write_bytes(files.file("p.json"), R"({"keys": [{"frame": 0, "position": [0, 1, 5], "look_at": [0, 0, 0]},
                                                 {"frame": 2, "position": [1e30, 1, 5], "look_at": [0, 0, 0]}]})");
  const RunResult r = run_bounded(
      concat({"render", data_file("test.skel"), "--camera-path", files.file("p.json"), "-o", dir.file("f.#.png")}, kTiny),
      logs);
  expect_refused(r, dir);
  EXPECT_NE(r.err.find("frame 1: expected a camera position within +-1e+15"), std::string::npos) << r.err;
}

TEST(CameraBound, ACameraWellInsideTheBoundStillRenders) {
  TempDir dir("hostile_camera"), logs("hostile_logs");
  const RunResult r =
      run_bounded(concat({"render", data_file("test.skel"), "--camera-pos", "9e14,1,5", "-o", dir.file("a.png")}, kTiny),
                  logs);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(read_image(dir.file("a.png")).ok);
}

TEST(CameraBound, ViewScriptZoomAndPanPastTheBoundLeaveTheCamera) {
  if (!have_xvfb()) GTEST_SKIP() << "xvfb-run is not installed";
  TempDir dir("hostile_view"), logs("hostile_logs");
  // One factor past 1e6 is a script error (ViewScript tests); steps within
  // it add up: two take the camera from about 5 to about 5e12 away, a third
  // would pass 1e15, and so would a pan of a million views from there.
  write_bytes(dir.file("s.txt"),
              "zoom 0.000001\nzoom 0.000001\nwait 1\ncamera\nzoom 0.000001\nwait 1\npan 1000000 0\nwait 1\ncamera\nquit\n");
  const RunResult r = run_view({data_file("test.skel"), "--no-ui", "--width", "64", "--height", "48", "--spp", "2",
                                "--script", dir.file("s.txt")},
                               logs);
  ASSERT_EQ(r.exit_code, 0) << (r.exit_code > 128 ? "killed by signal " + std::to_string(r.exit_code - 128) : "")
                            << "; stderr: " << r.err.substr(0, 800);
  // Both moves were refused: the camera printed after them is the one before.
  std::vector<std::string> cameras;
  for (size_t at = r.out.find("--camera-pos"); at != std::string::npos; at = r.out.find("--camera-pos", at + 1))
    cameras.push_back(r.out.substr(at, r.out.find('\n', at) - at));
  ASSERT_EQ(cameras.size(), 2u) << r.out;
  EXPECT_EQ(cameras[0], cameras[1]);
}

// ---- 8. thread counts ----------------------------------------------------------------

TEST(ThreadCount, ChecksTheDocumentedRange) {
  EXPECT_EQ(tracer::check_threads(0), "");
  EXPECT_EQ(tracer::check_threads(1), "");
  EXPECT_EQ(tracer::check_threads(tracer::kMaxThreads), "");
  EXPECT_EQ(tracer::kMaxThreads, 1024);  // as README's option table says
  EXPECT_NE(tracer::check_threads(1025), "");
  EXPECT_NE(tracer::check_threads(-1), "");
  EXPECT_NE(tracer::check_threads(100000).find("between 0 (all cores) and 1024"), std::string::npos);
}

TEST(ThreadCount, HundredThousandThreadsAreRefusedByRenderBenchAndView) {
  const std::string skel = data_file("test.skel");
  {
    TempDir dir("hostile_threads"), logs("hostile_logs");
    expect_refused(run_bounded(concat({"render", skel, "-o", dir.file("a.png"), "--threads", "100000"}, kTiny), logs),
                   dir);
  }
  {
    TempDir dir("hostile_threads"), logs("hostile_logs");
    expect_refused(run_bounded({"bench", skel, "--width", "16", "--height", "9", "--spp", "1", "--repeats", "1",
                                "--threads", "100000"},
                               logs),
                   dir, "bench");
  }
  if (have_xvfb()) {
    TempDir dir("hostile_threads"), logs("hostile_logs");
    write_bytes(logs.file("s.txt"), "quit\n");
    expect_refused(run_view({skel, "--width", "64", "--height", "48", "--threads", "100000", "--script",
                             logs.file("s.txt")},
                            logs),
                   dir, "view");
  }
}

TEST(ThreadCount, TheMaximumRenders) {
  TempDir dir("hostile_threads"), logs("hostile_logs");
  const RunResult r = run_bounded(
      concat({"render", data_file("test.skel"), "-o", dir.file("a.png"), "--threads", "1024"}, kTiny), logs);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(read_image(dir.file("a.png")).ok);
}

// ---- 9. contact sheets of bounded size ------------------------------------------------

void expect_layout(const tracer::ContactSheetLayout& l, int columns, int rows, int cell_width, int cell_height) {
  EXPECT_EQ(l.columns, columns);
  EXPECT_EQ(l.rows, rows);
  EXPECT_EQ(l.cell_width, cell_width);
  EXPECT_EQ(l.cell_height, cell_height);
}

TEST(ContactSheetSize, CellsFitASquareAndTheSheetABound) {
  // 4 frames of 64x48: 2x2, scaled by 240/64 to 240x180.
  expect_layout(tracer::contact_sheet_layout(4, 64, 48), 2, 2, 240, 180);
  // A 1x2000 frame fits the 240 square at 0.12: 0.12 rounds up to the 1-pixel floor.
  expect_layout(tracer::contact_sheet_layout(2, 1, 2000), 2, 1, 1, 240);
  // 10000 frames: 100x100 cells in 8192 pixels are at most 81 square;
  // 960x540 scaled by 81/960 is 81 x 45.5625, so 81x46.
  expect_layout(tracer::contact_sheet_layout(10000, 960, 540), 100, 100, 81, 46);
  // Hand count for 4 frames of 32x24 (cells 240x180): the sheet 480·360·3,
  // twice a frame's RGBA as float 32·24·16, twice the float RGBA thumbnail
  // 240·180·16.
  const tracer::ContactSheetLayout l = tracer::contact_sheet_layout(4, 32, 24);
  EXPECT_EQ(tracer::contact_sheet_bytes(l, 32, 24), 518400u + 2 * 12288u + 2 * 691200u);
}

TEST(ContactSheetSize, TallThinFramesMakeASmallSheetQuickly) {
  // Two 1x2000 frames took 147 s and 2.16 GB (cells 240x480000); two of
  // 1x32768 aborted inside OpenImageIO. Each sheet is 2 cells of 1x240.
  for (const char* height : {"2000", "32768"}) {
    SCOPED_TRACE(std::string("1x") + height);
    TempDir dir("hostile_sheet"), logs("hostile_logs");
    const RunResult r = run_bounded({"render", data_file("test.skel"), "--width", "1", "--height", height, "--spp", "1",
                                     "-q", "--turntable", "2", "-o", dir.file("t.#.png"), "--contact-sheet",
                                     dir.file("sheet.png"), "--max-memory", "100M"},
                                    logs, 30);
    ASSERT_EQ(r.exit_code, 0) << (r.exit_code == 124 ? "still running after 30 s" : r.err.substr(0, 800));
    const test_support::Image sheet = read_image(dir.file("sheet.png"));
    ASSERT_TRUE(sheet.ok);
    EXPECT_EQ(sheet.width, 2);
    EXPECT_EQ(sheet.height, 240);
  }
}

TEST(ContactSheetSize, ASheetOverMaxMemoryIsRefusedBeforeRendering) {
  // 4 frames of 32x24: the sheet's 518400 + 24576 + 1382400 = 1925376
  // bytes (above) and the film's 32·24·64 = 49152 make 1974528, about
  // 1.9 MiB, past 512 KiB, though each frame fits.
  TempDir dir("hostile_sheet"), logs("hostile_logs");
  const RunResult r = run_bounded({"render", data_file("test.skel"), "--width", "32", "--height", "24", "--spp", "1",
                                   "-q", "--turntable", "4", "-o", dir.file("t.#.png"), "--contact-sheet",
                                   dir.file("sheet.png"), "--max-memory", "512K"},
                                  logs);
  expect_refused(r, dir);
  EXPECT_NE(r.err.find("a contact sheet of 4 frames at this size needs about 1.9 MiB, more than --max-memory 512 KiB"),
            std::string::npos)
      << r.err;
}

// ---- smaller: the sun's direction ----------------------------------------------------

TEST(SunDirection, HugeComponentsStillGiveTheirDirection) {
  // (1e308, 1e308, 0) has an infinite length in double, but is the
  // direction (1, 1, 0)/sqrt(2).
  tracer::LookOptions look;
  look.sun_dir = "1e308,1e308,0";
  tracer::Look typed;
  ASSERT_EQ(tracer::make_look(look, typed), "");
  const scene::Lighting& lighting = typed.lighting;
  EXPECT_NEAR(lighting.sun.direction.x, 0.70710678, 1e-6);
  EXPECT_NEAR(lighting.sun.direction.y, 0.70710678, 1e-6);
  EXPECT_EQ(lighting.sun.direction.z, 0.0f);
  // So does one too small to square.
  look.sun_dir = "0,1e-320,0";
  ASSERT_EQ(tracer::make_look(look, typed), "");
  EXPECT_EQ(lighting.sun.direction.y, 1.0f);
}

// ---- smaller: sizes people read -------------------------------------------------------

TEST(MemoryText, SizesReadAsBytesKibMibGib) {
  EXPECT_EQ(tracer::memory_text(1), "1 B");
  EXPECT_EQ(tracer::memory_text(1023), "1023 B");
  EXPECT_EQ(tracer::memory_text(49152), "48 KiB");
  EXPECT_EQ(tracer::memory_text(1536), "1.5 KiB");
  EXPECT_EQ(tracer::memory_text(uint64_t{100} << 20), "100 MiB");
  EXPECT_EQ(tracer::memory_text(uint64_t{8} << 30), "8 GiB");
  // Sizes that would read alike are given in bytes.
  EXPECT_EQ(tracer::memory_refusal("it", 49153, 49152), "it needs about 49153 bytes, more than --max-memory 49152 bytes");
  EXPECT_EQ(tracer::memory_refusal("it", 49152, 1), "it needs about 48 KiB, more than --max-memory 1 B");
}

}  // namespace
