// View scripts (`skelray view --script FILE`): the verbs, the commands parsed
// into typed values with every error located, and the executor that runs
// them on a ViewSession with no window.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "scene/camera.h"
#include "skel/diagnostic.h"
#include "skel/skeleton.h"

namespace tracer {

class ViewSession;

// What a script can ask, one verb a line.
enum class ScriptVerb {
  kOrbit, kPan, kZoom, kView, kFrame, kSelect, kClick, kDof, kTime, kPlay,
  kPause, kWait, kLoad, kLabels, kUi, kCamera, kSave, kScreenshot, kQuit,
};

// What an argument must be: a finite decimal, a word (a joint or a file), a
// DOF name (rotx ... transz, any case), a standard view name, on or off.
enum class ScriptArg { kNumber, kWord, kDof, kView, kOnOff };

// A verb as written, its arguments and the usage its errors quote.
struct ScriptVerbSpec {
  ScriptVerb verb = ScriptVerb::kQuit;
  const char* name = "";
  int arg_count = 0;
  std::array<ScriptArg, 3> args = {};
  const char* usage = "";
};

constexpr size_t kScriptVerbCount = size_t(ScriptVerb::kQuit) + 1;

// Every verb, in the order of ScriptVerb: the one table the parser reads.
inline constexpr std::array<ScriptVerbSpec, kScriptVerbCount> kScriptVerbs = [] {
  using enum ScriptArg;
  return std::array<ScriptVerbSpec, kScriptVerbCount>{{
      {ScriptVerb::kOrbit, "orbit", 2, {kNumber, kNumber}, "orbit YAW PITCH (degrees)"},
      {ScriptVerb::kPan, "pan", 2, {kNumber, kNumber}, "pan DX DY (fractions of the view)"},
      {ScriptVerb::kZoom, "zoom", 1, {kNumber}, "zoom FACTOR (2: twice as close)"},
      {ScriptVerb::kView, "view", 1, {kView}, "view front|back|left|right|top|three-quarter"},
      {ScriptVerb::kFrame, "frame", 0, {}, "frame"},
      {ScriptVerb::kSelect, "select", 1, {kWord}, "select JOINT"},
      {ScriptVerb::kClick, "click", 2, {kNumber, kNumber}, "click X Y (window pixels)"},
      {ScriptVerb::kDof, "dof", 3, {kWord, kDof, kNumber}, "dof JOINT rotx|roty|rotz|transx|transy|transz VALUE"},
      {ScriptVerb::kTime, "time", 1, {kNumber}, "time SECONDS"},
      {ScriptVerb::kPlay, "play", 0, {}, "play"},
      {ScriptVerb::kPause, "pause", 0, {}, "pause"},
      {ScriptVerb::kWait, "wait", 1, {kNumber}, "wait PASSES"},
      {ScriptVerb::kLoad, "load", 1, {kWord}, "load FILE"},
      {ScriptVerb::kLabels, "labels", 1, {kOnOff}, "labels on|off"},
      {ScriptVerb::kUi, "ui", 1, {kOnOff}, "ui on|off"},
      {ScriptVerb::kCamera, "camera", 0, {}, "camera"},
      {ScriptVerb::kSave, "save", 1, {kWord}, "save BASE (writes BASE.png and BASE.exr)"},
      {ScriptVerb::kScreenshot, "screenshot", 1, {kWord}, "screenshot FILE.png"},
      {ScriptVerb::kQuit, "quit", 0, {}, "quit"},
  }};
}();
static_assert(
    [] {
      for (size_t i = 0; i < kScriptVerbCount; ++i)
        if (size_t(kScriptVerbs[i].verb) != i) return false;
      return true;
    }(),
    "kScriptVerbs lists the verbs in the order of ScriptVerb");

// The table's entry for `verb`.
constexpr const ScriptVerbSpec& script_verb_spec(ScriptVerb verb) { return kScriptVerbs[size_t(verb)]; }

// The most a single `zoom` may scale the distance by, either way: beyond
// it the camera leaves any scene a float can hold in a few commands.
constexpr double kMaxScriptZoom = 1e6;
// The most passes one `wait` may ask for.
constexpr int kMaxScriptWait = 1000000;

// One line of a view script, its arguments read into values once. Only the
// members its verb takes are set; the others keep their defaults.
struct ScriptCommand {
  ScriptVerb verb = ScriptVerb::kQuit;
  glm::dvec2 amount = {0, 0};  // orbit: yaw, pitch (degrees); pan: dx, dy (views); click: x, y (pixels)
  double value = 0;            // zoom: the factor; time: seconds; dof: the value
  int passes = 0;              // wait
  std::string joint = {};      // select, dof: a name or #N, looked up when the command runs
  skel::Dof dof = skel::kRotX;
  scene::View view = scene::View::kFront;
  bool on = false;             // labels, ui
  std::string path = {};       // load: the file; save: BASE; screenshot: the PNG
  // The arguments as written and where, for the messages that quote them.
  std::vector<std::string> args = {};
  std::vector<skel::SourceLoc> arg_locs = {};
  skel::SourceLoc loc = {};  // the verb's
};

// Parses a view script: one command per line, blank lines, and comments
// from a word starting with `#` (but for #N, a joint by index) to the end
// of the line; the verbs and their arguments are those of kScriptVerbs.
// A wrong verb, count or argument (a number that is not a finite decimal,
// a zoom factor outside [1/kMaxScriptZoom, kMaxScriptZoom], a count of
// passes that is not a whole number from 0 to kMaxScriptWait, a save or
// screenshot name with a frame pattern) is one located error in `diag`
// (SCRIPT:LINE:COL) and nothing is returned; it never throws.
std::optional<std::vector<ScriptCommand>> parse_view_script(const std::string& text, const std::string& path,
                                                            skel::Diagnostics& diag);

// The window's own state that commands set (the session holds the rest),
// and what they ask of its loop.
struct ViewWindowState {
  bool playing = false;
  bool labels = false;   // every joint's name drawn (the selected one's always is)
  bool ui = true;        // the panel shown
  std::string screenshot = {};  // a PNG to write of the next frame drawn from a full pass
  bool quit = false;
  // `wait`: the next command waits for a frame to be drawn, and for
  // wait_passes more full passes (the window counts them down, and ends
  // the wait early once the render converges).
  bool wait_frame = false;
  int wait_passes = 0;
};

// What one command did, for the window to show and print; the window needs
// no knowledge of the verb to act on it.
struct ScriptReport {
  bool input = false;        // the camera, pose, time or file changed: an input whose first image is timed
  std::string out = {};      // a line for stdout: "selected NAME #INDEX" or "selected nothing" (click)
  std::string camera = {};   // the camera's options (camera): for stdout and the panel
  std::string error = {};    // for stderr: a located script error, a file that failed to load, a failed save
  std::string note = {};     // for stderr unless quiet: what a save wrote and the command that renders it again
  std::string message = {};  // the panel's line: what was loaded or saved, or kept
  std::string loaded = {};   // the file now shown, after a load that succeeded
  int exit_code = 0;         // kExitBadInput after a script error (quit is set), kExitFailure after a failed save
};

// Runs one command on `session` and `window`: camera moves, views and
// frame, selection (click picks at the pixel), DOF edits (clamped; they
// select the joint), time, load, save (through ViewSession::save), the
// camera's options, and the window's own switches. A joint the skeleton
// does not have, or a locked DOF, is an error located in `script_path` at
// the argument, with window.quit set; a file that fails to load keeps the
// last good skeleton and reports its diagnostic. Never throws.
ScriptReport run_script_command(const ScriptCommand& command, const std::string& script_path, ViewSession& session,
                                ViewWindowState& window);

}  // namespace tracer
