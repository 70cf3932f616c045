// Tests of view scripts (tracer/view_script.h) without a window: the verb
// table, parsing into typed values with located errors, and every command
// run on a ViewSession, checked against hand-worked geometry and the files
// a save writes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "scene/camera.h"
#include "skel/forward_kinematics.h"
#include "tests/test_support.h"
#include "tests/tracer/view_support.h"
#include "tracer/cli/commands.h"
#include "tracer/view/view_script.h"
#include "tracer/view/viewer.h"

namespace {

using view_support::project;

using test_support::data_file;
using test_support::TempDir;
using test_support::write_bytes;
using tracer::ScriptVerb;

// ---- the verbs and the parser -------------------------------------------------------

TEST(ViewScriptVerbs, EveryVerbParsesByItsNameIntoItself) {
  // One sample word per kind of argument.
  auto sample = [](tracer::ScriptArg kind) -> std::string {
    switch (kind) {
      case tracer::ScriptArg::kNumber: return "2";
      case tracer::ScriptArg::kWord: return "w";
      case tracer::ScriptArg::kDof: return "rotz";
      case tracer::ScriptArg::kView: return "top";
      case tracer::ScriptArg::kOnOff: return "on";
    }
    return "";
  };
  ASSERT_EQ(tracer::kScriptVerbs.size(), 19u);
  for (const tracer::ScriptVerbSpec& spec : tracer::kScriptVerbs) {
    std::string line = spec.name;
    for (int a = 0; a < spec.arg_count; ++a) line += " " + sample(spec.args[size_t(a)]);
    skel::Diagnostics diag;
    const auto script = tracer::parse_view_script(line + "\n", "s.txt", diag);
    ASSERT_TRUE(script) << line << ": " << test_support::all_messages(diag);
    ASSERT_EQ(script->size(), 1u);
    EXPECT_EQ((*script)[0].verb, spec.verb) << line;
    EXPECT_EQ(&tracer::script_verb_spec(spec.verb), &spec);
    EXPECT_EQ((*script)[0].args.size(), size_t(spec.arg_count)) << line;
    // One word too many is refused at that word.
    skel::Diagnostics more;
    EXPECT_TRUE(test_support::single_error_at(tracer::parse_view_script(line + " 1\n", "s.txt", more).has_value(),
                                              more, "s.txt", 1, int(line.size()) + 2, {spec.usage}))
        << line;
  }
}

TEST(ViewScript, ParsesCommandsIntoTypedValuesWithTheirPlaces) {
  skel::Diagnostics diag;
  const auto script = tracer::parse_view_script(
      "# a demo\norbit 30 -5\n\n  view three-quarter  # the usual\ndof knee_l RotX 0.5\nsave out/a\n"
      "select #3 #the knee\nlabels on\nui off\nwait 7\nclick 12.5 3\nquit\n",
      "s.txt", diag);
  ASSERT_TRUE(script) << test_support::all_messages(diag);
  ASSERT_EQ(script->size(), 10u);
  const auto& c = *script;
  EXPECT_EQ(c[0].verb, ScriptVerb::kOrbit);
  EXPECT_EQ(c[0].amount, glm::dvec2(30, -5));
  EXPECT_EQ(c[0].args, (std::vector<std::string>{"30", "-5"}));
  EXPECT_EQ(c[1].verb, ScriptVerb::kView);
  EXPECT_EQ(c[1].view, scene::View::kThreeQuarter);
  EXPECT_EQ(c[1].loc.line, 4);
  EXPECT_EQ(c[1].loc.column, 3);
  EXPECT_EQ(c[2].verb, ScriptVerb::kDof);
  EXPECT_EQ(c[2].joint, "knee_l");
  EXPECT_EQ(c[2].dof, skel::kRotX) << "DOF names in any case";
  EXPECT_EQ(c[2].value, 0.5);
  EXPECT_EQ(c[2].arg_locs[2].column, 17);
  EXPECT_EQ(c[3].verb, ScriptVerb::kSave);
  EXPECT_EQ(c[3].path, "out/a");
  EXPECT_EQ(c[4].joint, "#3") << "#N is a joint index, #word a comment";
  EXPECT_TRUE(c[5].on);
  EXPECT_FALSE(c[6].on);
  EXPECT_EQ(c[7].passes, 7);
  EXPECT_EQ(c[8].amount, glm::dvec2(12.5, 3));
  EXPECT_EQ(c[9].verb, ScriptVerb::kQuit);
  EXPECT_EQ(c[9].loc.line, 12);
}

// Every number is read once, by the checked parser, and handed over as a
// value: a subnormal time or angle is a number like any other.
TEST(ViewScript, NumbersAreReadOnceAsValues) {
  skel::Diagnostics diag;
  const auto script =
      tracer::parse_view_script("orbit 1e-320 -2.5\ntime 0.25\ndof #1 rotx -1e-310\nzoom 1e-6\n", "s.txt", diag);
  ASSERT_TRUE(script) << test_support::all_messages(diag);
  ASSERT_EQ(script->size(), 4u);
  EXPECT_EQ((*script)[0].amount, glm::dvec2(1e-320, -2.5));
  EXPECT_EQ((*script)[1].value, 0.25);
  EXPECT_EQ((*script)[2].value, -1e-310);
  EXPECT_EQ((*script)[3].value, 1e-6);
}

TEST(ViewScript, ErrorsNameLineAndColumn) {
  struct Case {
    const char* text;
    int line, column;
    const char* part;
  };
  const Case cases[] = {
      {"orbit 1 2\nspin 3\n", 2, 1,
       "expected a command (orbit, pan, zoom, view, frame, select, click, dof, time, play, pause, wait, load, labels, "
       "ui, camera, save, screenshot, quit), found 'spin'"},
      {"orbit 1\n", 1, 8, "orbit YAW PITCH"},
      {"orbit 1 2 3\n", 1, 11, "found 3 arguments"},
      {"zoom x2\n", 1, 6, "expected a number"},
      {"zoom 0\n", 1, 6, "positive"},
      {"view side\n", 1, 6, "three-quarter"},
      {"dof knee rot 1\n", 1, 10, "rotx"},
      {"dof knee rotx one\n", 1, 15, "expected a number in dof"},
      {"labels yes\n", 1, 8, "on or off"},
      {"wait -1\n", 1, 6, "count of passes"},
      // Numbers a double holds only as subnormals were read a second time
      // with std::stod, whose out_of_range escaped ("skelray: error: stod").
      {"orbit 0 0\nzoom 1e-320\n", 2, 6, "zoom factor from 0.000001 to 1000000"},
      {"zoom 2000000\n", 1, 6, "zoom factor"},
      {"wait 1e-320\n", 1, 6, "count of passes"},
      {"wait 2.5\n", 1, 6, "count of passes"},
      {"wait 1000001\n", 1, 6, "count of passes"},
      {"time 1e999\n", 1, 6, "expected a number"},
      {"quit\n  save a.%04d\n", 2, 8, "without a frame pattern"},
  };
  for (const Case& c : cases) {
    skel::Diagnostics diag;
    EXPECT_TRUE(test_support::single_error_at(tracer::parse_view_script(c.text, "s.txt", diag).has_value(), diag,
                                              "s.txt", c.line, c.column, {c.part}))
        << c.text;
  }
  // The largest wait is taken.
  skel::Diagnostics diag;
  const auto most = tracer::parse_view_script("wait 1000000\n", "s.txt", diag);
  ASSERT_TRUE(most);
  EXPECT_EQ((*most)[0].passes, 1000000);
}

// The program: a script number out of range is a located error, exit 2,
// before any window opens (so no display is needed).
TEST(ViewScript, TheProgramLocatesABadScriptNumber) {
  TempDir dir("skelray_view_script_test_");
  const std::string script = dir.file("z.txt");
  write_bytes(script, "orbit 10 5\nzoom 1e-320\n");
  const auto r = test_support::run_skelray({"view", data_file("test.skel"), "--script", script}, dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(script + ":2:6: error: expected a positive zoom factor"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("stod"), std::string::npos) << r.err;
}

// ---- the executor -------------------------------------------------------------------

tracer::ViewSettings small(int spp = 8) {
  tracer::ViewSettings s;
  s.width = 96;
  s.height = 64;
  s.spp = spp;
  s.threads = 2;
  return s;
}

// Three boxes side by side, well apart: a centre joint and one a unit to
// each side, so that every box centre is seen unoccluded from the front.
// `right` turns only about z, within [-0.5, 0.5].
constexpr const char* kThreeBoxes =
    "balljoint middle {\n"
    "  boxmin -0.2 -0.2 -0.2\n  boxmax 0.2 0.2 0.2\n"
    "  balljoint left { offset -1 0 0 boxmin -0.2 -0.2 -0.2 boxmax 0.2 0.2 0.2 }\n"
    "  balljoint right { offset 1 0 0 boxmin -0.2 -0.2 -0.2 boxmax 0.2 0.2 0.2 rotzlimit -0.5 0.5 }\n"
    "}\n";

scene::Camera looking_down_z() {
  scene::Camera c;
  c.position = {0, 0, 5};
  c.look_at = {0, 0, 0};
  c.up = {0, 1, 0};
  c.fov_y_deg = 90;
  return c;
}

void expect_near(const glm::dvec3& a, const glm::dvec3& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

// A session showing the three boxes, and the window state beside it.
struct Fixture {
  TempDir dir{"view_script_run"};
  tracer::ViewSession session{small()};
  tracer::ViewWindowState window;

  Fixture() {
    write_bytes(dir.file("three.skel"), kThreeBoxes);
    EXPECT_TRUE(session.load(dir.file("three.skel"))) << session.error();
  }
  std::string path() const { return dir.file("three.skel"); }

  // Parses `text` (it must parse) and runs its commands in order; the
  // report of each.
  std::vector<tracer::ScriptReport> run(const std::string& text) {
    skel::Diagnostics diag;
    const auto script = tracer::parse_view_script(text, "s.txt", diag);
    EXPECT_TRUE(script) << test_support::all_messages(diag);
    std::vector<tracer::ScriptReport> out;
    if (script)
      for (const tracer::ScriptCommand& c : *script) out.push_back(tracer::run_script_command(c, "s.txt", session, window));
    return out;
  }
  tracer::ScriptReport run_one(const std::string& line) {
    const std::vector<tracer::ScriptReport> r = run(line + "\n");
    return r.empty() ? tracer::ScriptReport{} : r[0];
  }
};

TEST(ViewScriptRun, CameraMovesByTheHandWorkedAmounts) {
  Fixture f;
  f.session.set_camera(looking_down_z());
  // From +z at distance 5, a quarter turn of yaw puts the camera on +x;
  // zoom 2 halves the distance.
  const auto r = f.run("orbit 90 0\nzoom 2\n");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_TRUE(r[0].input && r[1].input) << "a camera move is an input";
  expect_near(f.session.camera().position, {2.5, 0, 0});
  expect_near(f.session.camera().look_at, {0, 0, 0});
  // 30° of pitch raises it to y = 5 sin 30° = 2.5.
  f.session.set_camera(looking_down_z());
  f.run_one("orbit 0 30");
  expect_near(f.session.camera().position, {0, 2.5, 5 * std::cos(M_PI / 6)});
  // fov 90° at distance 5: the view spans 10 units, so half a view right
  // and a quarter down is (5, -2.5) for camera and target both.
  f.session.set_camera(looking_down_z());
  f.run_one("pan 0.5 -0.25");
  expect_near(f.session.camera().position, {5, -2.5, 5});
  expect_near(f.session.camera().look_at, {5, -2.5, 0});
  EXPECT_EQ(f.run_one("camera").camera, tracer::camera_options(f.session.camera()));
}

TEST(ViewScriptRun, ViewAndFrameTurnToTheStandardViewAndRefit) {
  Fixture f;
  EXPECT_TRUE(f.run_one("view left").input);
  // Left: from the -x side, 12° up.
  const glm::dvec3 back = glm::normalize(f.session.camera().position - f.session.camera().look_at);
  expect_near(back, {-std::cos(12 * M_PI / 180), std::sin(12 * M_PI / 180), 0}, 1e-9);
  // Far too close, then framed: the same direction, every corner in view.
  const double fitted = glm::length(f.session.camera().position - f.session.camera().look_at);
  f.run("zoom 50\nframe\n");
  const scene::Camera& c = f.session.camera();
  expect_near(glm::normalize(c.position - c.look_at), back, 1e-9);
  EXPECT_GT(glm::length(c.position - c.look_at), 0.5 * fitted);
  view_support::expect_every_corner_in_view(f.session, 96, 64);
}


TEST(ViewScriptRun, SelectAndClickNameTheJoint) {
  Fixture f;
  EXPECT_FALSE(f.run_one("select right").input) << "a selection does not restart the render";
  EXPECT_EQ(f.session.selected(), 2);
  f.run_one("select #1");
  EXPECT_EQ(f.session.selected(), 1);
  // A click at the right box's centre (its pivot, a unit along +x) picks it.
  const glm::dvec2 px = project(f.session.camera(), 96, 64, {1, 0, 0});
  char line[64];
  std::snprintf(line, sizeof line, "click %.6f %.6f", px.x, px.y);
  f.run_one("select middle");
  EXPECT_EQ(f.run_one(line).out, "selected right #2");
  EXPECT_EQ(f.session.selected(), 2);
  // The corner pixel sees only the sky.
  EXPECT_EQ(f.run_one("click 0.5 0.5").out, "selected nothing");
  EXPECT_EQ(f.session.selected(), -1);
}

TEST(ViewScriptRun, AJointTheFileLacksIsALocatedErrorThatStopsTheScript) {
  Fixture f;
  const tracer::ScriptReport r = f.run("orbit 1 0\n  select nobody\n")[1];
  EXPECT_EQ(r.error, "s.txt:2:10: error: expected a joint of " + f.path() + ", found 'nobody'");
  EXPECT_EQ(r.exit_code, tracer::kExitBadInput);
  EXPECT_TRUE(f.window.quit);
  EXPECT_EQ(f.session.selected(), -1);
  Fixture g;
  EXPECT_EQ(g.run_one("dof #3 rotz 1").error, "s.txt:1:5: error: expected a joint of " + g.path() + ", found '#3'");
}

TEST(ViewScriptRun, DofSetsTheValueClampedIntoItsLimitsAndSelects) {
  Fixture f;
  const tracer::ScriptReport r = f.run_one("dof right rotz 2");
  EXPECT_TRUE(r.input);
  EXPECT_EQ(r.error, "");
  EXPECT_EQ(f.session.pose().dofs[2][skel::kRotZ], 0.5) << "rotzlimit -0.5 0.5";
  EXPECT_EQ(f.session.selected(), 2);
  f.run_one("dof right RotZ -0.25");
  EXPECT_EQ(f.session.pose().dofs[2][skel::kRotZ], -0.25);
  // A ball joint does not slide: the DOF is locked, and the error quotes it
  // as written.
  const tracer::ScriptReport locked = f.run_one("dof right TransX 3");
  EXPECT_EQ(locked.error, "s.txt:1:11: error: expected a free DOF of joint 'right', found TransX (locked)");
  EXPECT_EQ(locked.exit_code, tracer::kExitBadInput);
  EXPECT_TRUE(f.window.quit);
  EXPECT_EQ(f.session.pose().dofs[2][skel::kTransX], 0.0);
}

TEST(ViewScriptRun, TimeIsClampedIntoTheAnimation) {
  tracer::ViewSettings settings = small();
  settings.anim = data_file("wasp_walk.anim");  // range 0 to 4 s
  tracer::ViewSession s(settings);
  ASSERT_TRUE(s.load(data_file("wasp.skel"))) << s.error();
  tracer::ViewWindowState window;
  skel::Diagnostics diag;
  const auto script = tracer::parse_view_script("time 1.5\ntime 9\ntime -1\n", "s.txt", diag);
  ASSERT_TRUE(script);
  const double want[] = {1.5, 4.0, 0.0};
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(tracer::run_script_command((*script)[i], "s.txt", s, window).input);
    EXPECT_EQ(s.time(), want[i]) << i;
  }
}

TEST(ViewScriptRun, WindowCommandsSetTheWindowsStateAndLeaveTheSession) {
  Fixture f;
  const scene::Camera before = f.session.camera();
  const auto r = f.run("play\nlabels on\nui off\nwait 3\nscreenshot shot.png\n");
  EXPECT_TRUE(f.window.playing);
  EXPECT_TRUE(f.window.labels);
  EXPECT_FALSE(f.window.ui);
  EXPECT_TRUE(f.window.wait_frame);
  EXPECT_EQ(f.window.wait_passes, 3);
  EXPECT_EQ(f.window.screenshot, "shot.png");
  EXPECT_FALSE(f.window.quit);
  for (const tracer::ScriptReport& x : r) EXPECT_FALSE(x.input);
  f.run("pause\nlabels off\nui on\nwait 0\n");
  EXPECT_FALSE(f.window.playing);
  EXPECT_FALSE(f.window.labels);
  EXPECT_TRUE(f.window.ui);
  EXPECT_EQ(f.window.wait_passes, 0);
  EXPECT_EQ(f.session.camera().position, before.position);
  f.run_one("quit");
  EXPECT_TRUE(f.window.quit);
}

TEST(ViewScriptRun, ABadLoadReportsAndKeepsTheShownFile) {
  Fixture f;
  write_bytes(f.dir.file("broken.skel"), "balljoint a {\n  offset 1 2\n}\n");
  const tracer::ScriptReport bad = f.run_one("load " + f.dir.file("broken.skel"));
  EXPECT_TRUE(bad.input);
  EXPECT_EQ(bad.message, "kept the last good skeleton");
  EXPECT_EQ(bad.loaded, "");
  EXPECT_EQ(bad.error.rfind(f.dir.file("broken.skel") + ":", 0), 0u) << bad.error;
  EXPECT_NE(bad.error.find("error"), std::string::npos) << bad.error;
  EXPECT_EQ(bad.exit_code, tracer::kExitOk) << "the view goes on";
  EXPECT_FALSE(f.window.quit);
  EXPECT_EQ(f.session.path(), f.path());
  EXPECT_EQ(f.session.skeleton().joints.size(), 3u);
  // A good one is shown.
  const tracer::ScriptReport good = f.run_one("load " + data_file("test.skel"));
  EXPECT_EQ(good.error, "");
  EXPECT_EQ(good.loaded, data_file("test.skel"));
  EXPECT_EQ(good.message, "loaded " + data_file("test.skel"));
  EXPECT_EQ(f.session.path(), data_file("test.skel"));
}

TEST(ViewScriptRun, SaveWritesThePngAndTheExr) {
  tracer::ViewSettings settings = small(2);
  tracer::ViewSession s(settings);
  TempDir dir("view_script_save");
  write_bytes(dir.file("three.skel"), kThreeBoxes);
  ASSERT_TRUE(s.load(dir.file("three.skel"))) << s.error();
  tracer::ViewWindowState window;
  tracer::ScriptCommand save;
  save.verb = ScriptVerb::kSave;
  save.path = dir.file("shot");
  const tracer::ScriptReport r = tracer::run_script_command(save, "s.txt", s, window);
  EXPECT_EQ(r.error, "");
  EXPECT_EQ(r.exit_code, tracer::kExitOk);
  EXPECT_FALSE(r.input);
  EXPECT_EQ(r.message, "saved " + save.path + ".png and " + save.path + ".exr");
  EXPECT_EQ(r.note.rfind("skelray view: " + r.message + " (", 0), 0u) << r.note;
  EXPECT_NE(r.note.find("\n  " + s.render_command(save.path + ".exr")), std::string::npos) << r.note;
  for (const char* ext : {".png", ".exr"}) {
    const test_support::Image img = test_support::read_image(save.path + ext);
    ASSERT_TRUE(img.ok) << ext;
    EXPECT_EQ(img.width, 96) << ext;
    EXPECT_EQ(img.height, 64) << ext;
  }
  // Into a folder that is not there: the error, exit 1, and the view goes on.
  save.path = dir.file("no/such/folder/shot");
  const tracer::ScriptReport failed = tracer::run_script_command(save, "s.txt", s, window);
  EXPECT_EQ(failed.error.rfind("skelray view: error: cannot write " + save.path + ".png", 0), 0u) << failed.error;
  EXPECT_EQ(failed.message, failed.error.substr(std::string("skelray view: error: ").size()));
  EXPECT_EQ(failed.exit_code, tracer::kExitFailure);
  EXPECT_EQ(failed.note, "");
  EXPECT_FALSE(window.quit);
  EXPECT_FALSE(std::filesystem::exists(save.path + ".png"));
}

}  // namespace
