// The follow camera: the smoothed centre against motions worked by hand
// (steady motion followed exactly up to the ends, a frame-to-frame zigzag
// averaged away, the same centre whichever frames were asked for), and the
// program's --follow on a figure the animation carries 10 m along x.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "tests/test_support.h"
#include "tracer/sequence/follow_camera.h"

namespace {

using test_support::RunResult;
using test_support::run_skelray;
using test_support::TempDir;
using tracer::FollowPath;

constexpr double kFps = 24;

glm::dvec3 steady(double t) { return {2.5 * t, 1.0 - 0.25 * t, -t}; }

TEST(FollowPath, SteadyMotionIsFollowedExactlyToTheEnds) {
  // Hann weights are symmetric, and past the range the centre is reflected
  // oddly about the end, which continues a straight line: no lag anywhere.
  FollowPath f(steady, 0.0, 4.0, kFps, 1.0);
  EXPECT_EQ(f.half_taps(), 12);
  for (int i = 0; i <= 96; ++i) {
    const glm::dvec3 want = steady(double(i) / kFps), got = f.at_frame(0.0, i);
    EXPECT_NEAR(got.x, want.x, 1e-9) << "frame " << i;
    EXPECT_NEAR(got.y, want.y, 1e-9) << "frame " << i;
    EXPECT_NEAR(got.z, want.z, 1e-9) << "frame " << i;
  }
}

TEST(FollowPath, NoSmoothingIsTheCentreItself) {
  FollowPath f([](double t) { return glm::dvec3(std::sin(7 * t), t * t, 3); }, 0.0, 2.0, kFps, 0.0);
  EXPECT_EQ(f.half_taps(), 0);
  for (int i = 0; i < 48; ++i) {
    const double t = double(i) / kFps;
    EXPECT_EQ(f.at_frame(0.0, i), glm::dvec3(std::sin(7 * t), t * t, 3));
  }
}

// A figure that walks at 2.5 m/s and jumps 0.1 m to and fro every frame:
// the raw centre's frame-to-frame acceleration (second difference) is
// 0.4 m, the followed centre's a small fraction of it.
TEST(FollowPath, SmoothingBoundsTheFrameToFrameAcceleration) {
  auto jittery = [](double t) {
    const long frame = std::lround(t * kFps);
    return glm::dvec3(2.5 * t + (frame % 2 == 0 ? 0.1 : -0.1), 0, 0);
  };
  FollowPath f(jittery, 0.0, 4.0, kFps, 1.0);
  std::vector<double> x;
  for (int i = 0; i <= 96; ++i) x.push_back(f.at_frame(0.0, i).x);
  double worst = 0;
  for (size_t i = 1; i + 1 < x.size(); ++i) worst = std::max(worst, std::abs(x[i - 1] - 2 * x[i] + x[i + 1]));
  EXPECT_LT(worst, 0.05 * 0.4) << "the followed centre's largest second difference";
  // And it still keeps up: within the jitter's amplitude of the walk inside
  // the range. Near the ends the reflection about the last frame doubles
  // that frame's jitter (0.2) for the reflected taps, less than half the
  // weight: within 0.1 more there.
  for (size_t i = 0; i < x.size(); ++i) {
    const bool inside = i >= 12 && i + 12 < x.size();
    EXPECT_NEAR(x[i], 2.5 * double(i) / kFps, inside ? 0.1 : 0.2) << "frame " << i;
  }
}

TEST(FollowPath, AFrameAloneGetsTheCentreItGetsInTheSequence) {
  auto wobble = [](double t) { return glm::dvec3(std::sin(3 * t) + t, std::cos(5 * t), 0.5 * t); };
  FollowPath all(wobble, 0.0, 4.0, kFps, 1.0);
  std::vector<glm::dvec3> sequence;
  for (int i = 0; i <= 96; ++i) sequence.push_back(all.at_frame(0.5, i));
  for (int i : {0, 3, 50, 96}) {
    FollowPath alone(wobble, 0.0, 4.0, kFps, 1.0);
    EXPECT_EQ(alone.at_frame(0.5, i), sequence[size_t(i)]) << "frame " << i;
  }
}

TEST(FollowPath, SmoothingWindowIsChecked) {
  EXPECT_EQ(tracer::check_follow_smooth(0), "");
  EXPECT_EQ(tracer::check_follow_smooth(1.5), "");
  EXPECT_NE(tracer::check_follow_smooth(-1), "");
  EXPECT_NE(tracer::check_follow_smooth(NAN), "");
  EXPECT_NE(tracer::check_follow_smooth(1e9), "");
}

// ---------------------------------------------------------------- the program

// A two-box figure (torso and head, 0.85 m tall) that the animation carries
// from x = 0 to x = 10 in 2 s, rendered at 4 fps: frames 0 to 8.
struct Walker {
  TempDir dir{"skelray_follow"};
  std::string skel = dir.file("walker.skel"), anim = dir.file("walker.anim");
  // `x_channel`: the root's x channel, keys and extrapolation.
  explicit Walker(const std::string& x_channel = "extrapolate constant constant\n    keys 2 {\n      0 0 linear linear\n"
                                                 "      2 10 linear linear\n    }") {
    test_support::write_bytes(skel,
                              "balljoint root {\n  offset 0 1 0\n  boxmin -0.2 -0.3 -0.15\n  boxmax 0.2 0.3 0.15\n"
                              "  balljoint head {\n    offset 0 0.3 0\n    boxmin -0.1 0 -0.1\n    boxmax 0.1 0.25 0.1\n"
                              "  }\n}\n");
    std::string a = "animation {\n  range 0 2\n  numchannels 9\n";
    a += "  channel {\n    " + x_channel + "\n  }\n";
    for (int c = 1; c < 9; ++c)
      a += "  channel {\n    extrapolate constant constant\n    keys 1 {\n      0 " + std::string(c == 1 ? "1" : "0") +
           " flat flat\n    }\n  }\n";
    test_support::write_bytes(anim, a + "}\n");
  }
};

// The box of a frame's pixels that are not transparent.
struct PixelBox {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  int width() const { return x1 - x0 + 1; }
  int height() const { return y1 - y0 + 1; }
  double centre_x() const { return 0.5 * (x0 + x1 + 1); }
  double centre_y() const { return 0.5 * (y0 + y1 + 1); }
};

PixelBox figure_box(const std::string& path) {
  const test_support::Image img = test_support::read_image(path);
  EXPECT_TRUE(img.ok) << path;
  PixelBox b;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (img.at(x, y, 3) > 0.5f) b.x0 = std::min(b.x0, x), b.y0 = std::min(b.y0, y), b.x1 = std::max(b.x1, x),
                                  b.y1 = std::max(b.y1, y);
  return b;
}

std::vector<std::string> walker_args(const Walker& w, const std::string& out, std::vector<std::string> extra) {
  std::vector<std::string> args = {"render", w.skel, "--anim", w.anim, "--fps", "4", "-o", out, "--width", "160",
                                   "--height", "120", "--spp", "2", "--no-ground", "--transparent", "-q"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

TEST(ProgramFollow, TheFigureStaysCentredAndKeepsItsSize) {
  Walker w;
  const std::string followed = w.dir.file("f_####.png"), fixed = w.dir.file("n_####.png");
  const RunResult a = run_skelray(walker_args(w, followed, {"--follow"}), w.dir);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const RunResult b = run_skelray(walker_args(w, fixed, {}), w.dir);
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const PixelBox first = figure_box(w.dir.file("f_0000.png"));
  for (int i = 0; i <= 8; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    const PixelBox f = figure_box(w.dir.file("f_000" + std::to_string(i) + ".png"));
    ASSERT_GE(f.x1, 0) << "the figure is in the frame";
    // A rigid figure in steady motion, followed without lag: the same picture
    // moved by nothing. Framed on the figure alone (0.92 of the half-frame
    // for its 0.85 m height), its box fills most of the frame's height.
    EXPECT_NEAR(f.centre_x(), 80, 0.05 * 160);
    EXPECT_NEAR(f.centre_y(), 60, 0.05 * 120);
    EXPECT_NEAR(f.width(), first.width(), 0.03 * first.width() + 1);
    EXPECT_NEAR(f.height(), first.height(), 0.03 * first.height() + 1);
    EXPECT_GT(f.height(), 0.8 * 120);
    // Framed over the whole 10 m path instead, the figure is small.
    const PixelBox n = figure_box(w.dir.file("n_000" + std::to_string(i) + ".png"));
    EXPECT_LT(n.width(), f.width() / 3);
  }
}

// A --time-range past the file's range follows the motion the animation
// extrapolates there: strides of 10 m every 2 s (flat at each key, so not
// steady), six seconds of them at 4 fps, followed unsmoothed so the figure
// sits in the middle of every frame. Reflecting about the file's range end
// (2 s) would have held the camera at 20 m while the figure went on to 30.
TEST(ProgramFollow, ATimeRangePastTheFilesRangeIsFollowed) {
  Walker w("extrapolate cycle_offset cycle_offset\n    keys 2 {\n      0 0 flat flat\n      2 10 flat flat\n    }");
  const RunResult a = run_skelray(walker_args(w, w.dir.file("f_##.png"), {"--follow", "--follow-smooth", "0", "--time-range", "0-6"}), w.dir);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  for (int i = 0; i <= 24; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "f_%02d.png", i);
    const PixelBox f = figure_box(w.dir.file(name));
    ASSERT_GE(f.x1, 0) << name;
    EXPECT_NEAR(f.centre_x(), 80, 0.05 * 160) << name;
  }
}

TEST(ProgramFollow, AFrameRenderedAloneIsTheFrameOfTheSequence) {
  Walker w;
  const RunResult a = run_skelray(walker_args(w, w.dir.file("all_####.png"), {"--follow"}), w.dir);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  for (const char* frame : {"0", "5", "8"}) {
    const RunResult b =
        run_skelray(walker_args(w, w.dir.file("one_####.png"), {"--follow", "--frames", std::string(frame) + "-" + frame}),
                    w.dir);
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_TRUE(test_support::file_bytes(w.dir.file(std::string("one_000") + frame + ".png")) ==
                test_support::file_bytes(w.dir.file(std::string("all_000") + frame + ".png")))
        << "frame " << frame << " differs";
  }
}

TEST(ProgramFollow, AStillAtATimeIsFollowedToo) {
  Walker w;
  const RunResult a = run_skelray(walker_args(w, w.dir.file("still.png"), {"--follow", "--time", "1.5"}), w.dir);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const PixelBox f = figure_box(w.dir.file("still.png"));
  EXPECT_NEAR(f.centre_x(), 80, 0.05 * 160);
  EXPECT_GT(f.height(), 0.8 * 120);
}

TEST(ProgramFollow, BadCombinationsAreRefused) {
  Walker w;
  const std::string out = w.dir.file("x.png");
  const RunResult no_anim = run_skelray({"render", w.skel, "--follow", "-o", out}, w.dir);
  EXPECT_EQ(no_anim.exit_code, 2);
  EXPECT_NE(no_anim.err.find("--follow needs --anim"), std::string::npos) << no_anim.err;
  const RunResult turntable = run_skelray(walker_args(w, w.dir.file("t_####.png"), {"--follow", "--turntable", "4"}), w.dir);
  EXPECT_EQ(turntable.exit_code, 2);
  EXPECT_NE(turntable.err.find("--follow excludes"), std::string::npos) << turntable.err;
  const RunResult smooth = run_skelray(walker_args(w, out, {"--follow", "--follow-smooth", "-1", "--time", "1"}), w.dir);
  EXPECT_EQ(smooth.exit_code, 2);
  EXPECT_NE(smooth.err.find("--follow-smooth"), std::string::npos) << smooth.err;
}

}  // namespace
