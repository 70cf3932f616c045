// Every input the fuzzers ever broke the loaders with (tests/data/fuzz_regressions)
// goes through the same pipeline as the harness and must keep its promises.
// The camera-path and view-script parsers live in tracer/, but their
// findings are replayed here too: one place for every past finding.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "skel/animation.h"
#include "skel/forward_kinematics.h"
#include "skel/input_file.h"
#include "tracer/sequence/camera_path.h"
#include "tracer/view/view_script.h"

namespace {

std::vector<std::filesystem::path> regressions(const std::string& ext) {
  std::vector<std::filesystem::path> out;
  for (const auto& e : std::filesystem::directory_iterator(std::string(SKELRAY_TEST_DATA) + "/fuzz_regressions"))
    if (e.path().extension() == ext) out.push_back(e.path());
  return out;
}

TEST(FuzzRegressions, AnimChannelsStayFiniteEverywhere) {
  const auto files = regressions(".anim");
  ASSERT_FALSE(files.empty());
  for (const auto& f : files) {
    std::string text;
    skel::Diagnostics diag;
    ASSERT_TRUE(skel::read_text_file(f.string(), text, diag));
    const std::optional<skel::Animation> anim = skel::parse_anim(text, f.string(), diag);
    if (!anim) continue;  // an error is a fine outcome; a crash is not
    for (const skel::Channel& c : anim->channels) {
      std::vector<double> times = {0.0, -1e300, 1e300, 1e9, -1e9};
      for (size_t k = 0; k < c.keys.size(); ++k) {
        times.push_back(c.keys[k].time);
        if (k + 1 < c.keys.size()) times.push_back(0.5 * (c.keys[k].time + c.keys[k + 1].time));
      }
      for (double t : times)
        EXPECT_TRUE(std::isfinite(skel::evaluate_channel(c, t))) << f.filename() << " at t = " << t;
    }
  }
}

TEST(FuzzRegressions, SkelFilesLoadOrFailCleanly) {
  for (const auto& f : regressions(".skel")) {
    skel::Diagnostics diag;
    const std::optional<skel::Skeleton> s = skel::load_skeleton(f.string(), {}, diag);
    EXPECT_EQ(s.has_value(), diag.ok()) << f.filename();
    if (!s) continue;
    EXPECT_EQ(skel::validate(*s), "") << f.filename();
    for (const glm::dmat4& w : skel::world_from_joints(*s, skel::rest_pose(*s)))
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) EXPECT_TRUE(std::isfinite(w[c][r])) << f.filename();
  }
}

// A file that fails is one error, located inside the text, and no exception.
::testing::AssertionResult fails_cleanly(bool parsed, const skel::Diagnostics& diag, const std::string& text) {
  if (parsed != diag.ok()) return ::testing::AssertionFailure() << "result and diagnostics disagree";
  if (parsed) return ::testing::AssertionSuccess();
  if (diag.errors.size() != 1) return ::testing::AssertionFailure() << diag.errors.size() << " errors";
  const skel::Diagnostic& d = diag.errors[0];
  int lines = 1;
  for (char c : text) lines += c == '\n';
  if (d.loc.line < 1 || d.loc.line > lines || d.loc.column < 1)
    return ::testing::AssertionFailure() << "outside the text: " << skel::format_diagnostic(d);
  return ::testing::AssertionSuccess() << skel::format_diagnostic(d);
}

TEST(FuzzRegressions, CameraPathsLoadOrFailCleanly) {
  const auto files = regressions(".json");
  ASSERT_FALSE(files.empty());
  for (const auto& f : files) {
    std::string text;
    skel::Diagnostics read;
    ASSERT_TRUE(skel::read_text_file(f.string(), text, read));
    for (double fps : {24.0, 10000.0}) {
      skel::Diagnostics diag;
      const std::optional<tracer::CameraPath> p = tracer::parse_camera_path(text, f.string(), fps, diag);
      EXPECT_TRUE(fails_cleanly(p.has_value(), diag, text)) << f.filename();
      if (!p) continue;
      for (size_t i = 0; i < p->keys.size(); ++i) {
        EXPECT_LE(std::abs(p->keys[i].frame), tracer::kMaxCameraFrame) << f.filename();
        if (i > 0) {
          EXPECT_GT(p->keys[i].frame, p->keys[i - 1].frame) << f.filename();
        }
      }
    }
  }
}

TEST(FuzzRegressions, ViewScriptsParseOrFailCleanly) {
  const auto files = regressions(".script");
  ASSERT_FALSE(files.empty());
  for (const auto& f : files) {
    std::string text;
    skel::Diagnostics read;
    ASSERT_TRUE(skel::read_text_file(f.string(), text, read));
    skel::Diagnostics diag;
    const auto script = tracer::parse_view_script(text, f.string(), diag);
    EXPECT_TRUE(fails_cleanly(script.has_value(), diag, text)) << f.filename();
    if (!script) continue;
    for (const tracer::ScriptCommand& c : *script) {
      ASSERT_EQ(c.arg_locs.size(), c.args.size()) << f.filename();
      EXPECT_TRUE(std::isfinite(c.amount.x) && std::isfinite(c.amount.y) && std::isfinite(c.value)) << f.filename();
    }
  }
}

}  // namespace
