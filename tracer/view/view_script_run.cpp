// View scripts: the executor, which runs a parsed command on a ViewSession.
#include "tracer/view/view_script.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "tracer/job/options.h"
#include "tracer/sequence/frame_pattern.h"
#include "tracer/view/viewer.h"

namespace tracer {

ScriptReport run_script_command(const ScriptCommand& c, const std::string& script_path, ViewSession& session,
                                ViewWindowState& window) {
  ScriptReport r;
  // A command that cannot run stops the script, as a parse error would.
  auto fail = [&](size_t arg, const std::string& what) {
    const skel::SourceLoc at = arg < c.arg_locs.size() ? c.arg_locs[arg] : c.loc;
    r.error = skel::format_diagnostic({skel::Severity::kError, script_path, at, what});
    r.exit_code = kExitBadInput;
    window.quit = true;
  };
  // Joints are named against the file shown when the command runs.
  auto find_joint = [&] {
    const int j = session.find_joint(c.joint);
    if (j < 0) fail(0, "expected a joint of " + session.path() + ", found '" + c.joint + "'");
    return j;
  };
  switch (c.verb) {
    case ScriptVerb::kOrbit:
      session.orbit(c.amount.x, c.amount.y);
      r.input = true;
      break;
    case ScriptVerb::kPan:
      session.pan(c.amount.x, c.amount.y);
      r.input = true;
      break;
    case ScriptVerb::kZoom:
      session.zoom(c.value);
      r.input = true;
      break;
    case ScriptVerb::kView:
      session.set_view(c.view);
      r.input = true;
      break;
    case ScriptVerb::kFrame:
      session.frame();
      r.input = true;
      break;
    case ScriptVerb::kSelect:
      if (const int j = find_joint(); j >= 0) session.select(j);
      break;
    case ScriptVerb::kClick: {
      session.select(session.pick(c.amount.x, c.amount.y));
      const int j = session.selected();
      r.out = j < 0 ? "selected nothing"
                    : "selected " + session.skeleton().joints[size_t(j)].name + " #" + std::to_string(j);
      break;
    }
    case ScriptVerb::kDof:
      if (const int j = find_joint(); j >= 0) {
        if (!session.skeleton().joints[size_t(j)].dofs[c.dof].active) {
          fail(1, "expected a free DOF of joint '" + c.joint + "', found " + c.args[1] + " (locked)");
        } else {
          session.set_dof(j, c.dof, c.value);
          session.select(j);
          r.input = true;
        }
      }
      break;
    case ScriptVerb::kTime:
      session.set_time(c.value);
      r.input = true;
      break;
    case ScriptVerb::kPlay: window.playing = true; break;
    case ScriptVerb::kPause: window.playing = false; break;
    case ScriptVerb::kWait:
      window.wait_passes = c.passes;
      window.wait_frame = true;
      break;
    case ScriptVerb::kLoad:
      if (session.load(c.path)) {
        r.message = "loaded " + c.path;
        r.loaded = c.path;
      } else {
        r.message = "kept the last good skeleton";
        r.error = session.error();
      }
      r.input = true;
      break;
    case ScriptVerb::kLabels: window.labels = c.on; break;
    case ScriptVerb::kUi: window.ui = c.on; break;
    case ScriptVerb::kCamera: r.camera = camera_options(session.camera()); break;
    case ScriptVerb::kSave: {
      const auto t0 = std::chrono::steady_clock::now();
      if (std::string err = session.save(c.path); !err.empty()) {
        r.message = err;
        r.error = "skelray view: error: " + err;
        r.exit_code = kExitFailure;
        break;
      }
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      r.message = "saved " + c.path + ".png and " + c.path + ".exr";
      char seconds[32];
      std::snprintf(seconds, sizeof seconds, " (%.2f s)", s);
      r.note = "skelray view: " + r.message + seconds + "\n  " + session.render_command(c.path + ".exr");
      break;
    }
    case ScriptVerb::kScreenshot: window.screenshot = c.path; break;
    case ScriptVerb::kQuit: window.quit = true; break;
  }
  return r;
}

}  // namespace tracer
