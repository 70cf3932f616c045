// View scripts (`skelray view --script FILE`): the commands parsed and
// checked, every number read once, every error located.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "skel/diagnostic.h"

namespace tracer {

// One line of a view script: a verb and its arguments, where it was written.
struct ScriptCommand {
  std::string verb = {};
  std::vector<std::string> args = {};
  std::vector<skel::SourceLoc> arg_locs = {};
  // Per argument: its value where it is a number (checked, finite), else 0.
  std::vector<double> numbers = {};
  skel::SourceLoc loc = {};
};

// The most a single `zoom` may scale the distance by, either way: beyond
// it the camera leaves any scene a float can hold in a few commands.
constexpr double kMaxScriptZoom = 1e6;

// Parses a view script: one command per line, blank lines, and comments
// from a word starting with `#` (but for #N, a joint by index) to the end
// of the line.
// Commands: orbit YAW PITCH | pan DX DY | zoom FACTOR | view NAME | frame |
// select JOINT | click X Y | dof JOINT DOF VALUE (JOINT: a name or #N) | time T | play | pause |
// wait PASSES (0: the next frame) | load FILE | labels on|off | ui on|off | camera | save BASE |
// screenshot FILE.png | quit. (Run in the window, view_app.cpp: a pass is a
// sweep over the full image, counted while playing too; a screenshot
// waits for one of what is shown.) A wrong verb, count or number (not a finite
// decimal, a zoom factor outside [1/kMaxScriptZoom, kMaxScriptZoom], a
// count of passes that is not a whole number from 0 to 1000000) is one
// located error in `diag` (SCRIPT:LINE:COL) and nothing is returned; it
// never throws.
std::optional<std::vector<ScriptCommand>> parse_view_script(const std::string& text, const std::string& path,
                                                            skel::Diagnostics& diag);

}  // namespace tracer
