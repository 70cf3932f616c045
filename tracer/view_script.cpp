#include "tracer/view_script.h"

#include <cctype>
#include <cmath>
#include <string_view>
#include <utility>

#include "scene/camera.h"
#include "skel/text_lexer.h"
#include "tracer/commands.h"
#include "tracer/frame_pattern.h"

namespace tracer {
namespace {

struct VerbSpec {
  const char* verb;
  int args;
  const char* kinds;  // per argument: n number, s word, d DOF name, v view name, o on/off
  const char* usage;
};

constexpr VerbSpec kVerbs[] = {
    {"orbit", 2, "nn", "orbit YAW PITCH (degrees)"},
    {"pan", 2, "nn", "pan DX DY (fractions of the view)"},
    {"zoom", 1, "n", "zoom FACTOR (2: twice as close)"},
    {"view", 1, "v", "view front|back|left|right|top|three-quarter"},
    {"frame", 0, "", "frame"},
    {"select", 1, "s", "select JOINT"},
    {"click", 2, "nn", "click X Y (window pixels)"},
    {"dof", 3, "sdn", "dof JOINT rotx|roty|rotz|transx|transy|transz VALUE"},
    {"time", 1, "n", "time SECONDS"},
    {"play", 0, "", "play"},
    {"pause", 0, "", "pause"},
    {"wait", 1, "n", "wait PASSES"},
    {"load", 1, "s", "load FILE"},
    {"labels", 1, "o", "labels on|off"},
    {"ui", 1, "o", "ui on|off"},
    {"camera", 0, "", "camera"},
    {"save", 1, "s", "save BASE (writes BASE.png and BASE.exr)"},
    {"screenshot", 1, "s", "screenshot FILE.png"},
    {"quit", 0, "", "quit"},
};

}  // namespace

std::optional<std::vector<ScriptCommand>> parse_view_script(const std::string& text, const std::string& path,
                                                            skel::Diagnostics& diag) {
  std::vector<ScriptCommand> out;
  int line = 1;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view row(text.data() + pos, end - pos);
    if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
    // Words and their columns (bytes; scripts are ASCII).
    std::vector<std::pair<std::string, int>> words;
    for (size_t i = 0; i < row.size();) {
      // A word starting with # begins a comment, but for #N (a joint index).
      if (row[i] == '#' && !(i + 1 < row.size() && std::isdigit(static_cast<unsigned char>(row[i + 1])))) break;
      if (row[i] == ' ' || row[i] == '\t') {
        ++i;
        continue;
      }
      size_t j = i;
      while (j < row.size() && row[j] != ' ' && row[j] != '\t') ++j;
      words.emplace_back(std::string(row.substr(i, j - i)), int(i) + 1);
      i = j;
    }
    if (!words.empty()) {
      ScriptCommand cmd;
      cmd.verb = words[0].first;
      cmd.loc = {line, words[0].second};
      const VerbSpec* spec = nullptr;
      for (const VerbSpec& v : kVerbs)
        if (cmd.verb == v.verb) spec = &v;
      if (!spec) {
        diag.error(path, cmd.loc, "expected a command (orbit, pan, zoom, view, frame, select, click, dof, time, play, "
                                  "pause, wait, load, labels, ui, camera, save, screenshot, quit), found '" + cmd.verb + "'");
        return std::nullopt;
      }
      if (int(words.size()) - 1 != spec->args) {
        const skel::SourceLoc at = int(words.size()) - 1 > spec->args
                                       ? skel::SourceLoc{line, words[size_t(spec->args) + 1].second}
                                       : skel::SourceLoc{line, int(row.size()) + 1};
        diag.error(path, at, std::string("expected ") + spec->usage + ", found " + std::to_string(words.size() - 1) +
                                 " argument" + (words.size() == 2 ? "" : "s"));
        return std::nullopt;
      }
      for (int a = 0; a < spec->args; ++a) {
        const std::string& w = words[size_t(a) + 1].first;
        const skel::SourceLoc at{line, words[size_t(a) + 1].second};
        const char kind = spec->kinds[a];
        double v = 0;
        skel::Dof dof;
        scene::View view;
        if (kind == 'n' && (skel::parse_number(w, v) != skel::NumberParse::kOk || !std::isfinite(v))) {
          diag.error(path, at, std::string("expected a number in ") + spec->usage + ", found '" + w + "'");
          return std::nullopt;
        }
        if (kind == 'd' && !parse_dof_name(w, dof)) {
          diag.error(path, at, "expected rotx, roty, rotz, transx, transy or transz, found '" + w + "'");
          return std::nullopt;
        }
        if (kind == 'v' && !scene::parse_view(w, view)) {
          diag.error(path, at, "expected front, back, left, right, top or three-quarter, found '" + w + "'");
          return std::nullopt;
        }
        if (kind == 'o' && w != "on" && w != "off") {
          diag.error(path, at, "expected on or off, found '" + w + "'");
          return std::nullopt;
        }
        cmd.args.push_back(w);
        cmd.arg_locs.push_back(at);
        cmd.numbers.push_back(kind == 'n' ? v : 0.0);
      }
      // The numbers were read once above (parse_number: the whole word,
      // finite); what follows checks their range, never re-reads them.
      const double first = cmd.numbers.empty() ? 0.0 : cmd.numbers[0];
      if (cmd.verb == "wait" && !(first >= 0 && first <= 1e6 && first == std::floor(first))) {
        diag.error(path, cmd.arg_locs[0], "expected a count of passes from 0 to 1000000, found '" + cmd.args[0] + "'");
        return std::nullopt;
      }
      if (cmd.verb == "zoom" && !(first >= 1 / kMaxScriptZoom && first <= kMaxScriptZoom)) {
        diag.error(path, cmd.arg_locs[0], "expected a positive zoom factor from 0.000001 to 1000000, found '" +
                                              cmd.args[0] + "'");
        return std::nullopt;
      }
      if ((cmd.verb == "save" || cmd.verb == "screenshot") && has_frame_pattern(cmd.args[0])) {
        // A save is one still: a pattern would be filled in with frame 0.
        diag.error(path, cmd.arg_locs[0], "expected a file name without a frame pattern ('#' or '%d'), found '" +
                                              cmd.args[0] + "'");
        return std::nullopt;
      }
      out.push_back(std::move(cmd));
    }
    if (end == text.size()) break;
    pos = end + 1;
    ++line;
  }
  return out;
}

}  // namespace tracer
