// View scripts: the parser, which reads each line against kScriptVerbs (the
// executor is view_script_run.cpp, kept apart so the parser's fuzzer links
// no renderer).
#include "tracer/view/view_script.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <string_view>
#include <utility>

#include "skel/text_lexer.h"
#include "tracer/job/options.h"
#include "tracer/sequence/frame_pattern.h"

namespace tracer {
namespace {

// "orbit, pan, ..., quit": the verbs an unknown one is told about.
std::string verb_list() {
  std::string out;
  for (const ScriptVerbSpec& v : kScriptVerbs) out += (out.empty() ? "" : ", ") + std::string(v.name);
  return out;
}

// Reads the words of one line into `cmd`'s values by its verb's spec; ""
// or the error, with `at` set to where it is.
std::string read_arguments(const ScriptVerbSpec& spec, ScriptCommand& cmd, skel::SourceLoc& at) {
  for (int a = 0; a < spec.arg_count; ++a) {
    const std::string& w = cmd.args[size_t(a)];
    at = cmd.arg_locs[size_t(a)];
    double v = 0;
    switch (spec.args[size_t(a)]) {
      case ScriptArg::kNumber:
        if (skel::parse_number(w, v) != skel::NumberParse::kOk || !std::isfinite(v))
          return std::string("expected a number in ") + spec.usage + ", found '" + w + "'";
        // The one number of zoom, time and wait, the last of dof, the
        // pair of orbit, pan and click.
        if (spec.arg_count == 2) cmd.amount[a] = v;
        else cmd.value = v;
        break;
      case ScriptArg::kWord:
        // A joint before a DOF or alone for select; a file otherwise.
        if (cmd.verb == ScriptVerb::kSelect || cmd.verb == ScriptVerb::kDof) cmd.joint = w;
        else cmd.path = w;
        break;
      case ScriptArg::kDof:
        if (!parse_dof_name(w, cmd.dof)) return "expected rotx, roty, rotz, transx, transy or transz, found '" + w + "'";
        break;
      case ScriptArg::kView:
        if (!scene::parse_view(w, cmd.view))
          return "expected front, back, left, right, top or three-quarter, found '" + w + "'";
        break;
      case ScriptArg::kOnOff:
        if (w != "on" && w != "off") return "expected on or off, found '" + w + "'";
        cmd.on = w == "on";
        break;
    }
  }
  // The numbers were read once above (parse_number: the whole word,
  // finite); what follows checks their range, never re-reads them.
  if (spec.arg_count > 0) at = cmd.arg_locs[0];
  if (cmd.verb == ScriptVerb::kWait) {
    if (!(cmd.value >= 0 && cmd.value <= kMaxScriptWait && cmd.value == std::floor(cmd.value)))
      return "expected a count of passes from 0 to 1000000, found '" + cmd.args[0] + "'";
    cmd.passes = int(cmd.value);
    cmd.value = 0;
  }
  if (cmd.verb == ScriptVerb::kZoom && !(cmd.value >= 1 / kMaxScriptZoom && cmd.value <= kMaxScriptZoom))
    return "expected a positive zoom factor from 0.000001 to 1000000, found '" + cmd.args[0] + "'";
  // A save is one still: a pattern would be filled in with frame 0.
  if ((cmd.verb == ScriptVerb::kSave || cmd.verb == ScriptVerb::kScreenshot) && has_frame_pattern(cmd.path))
    return "expected a file name without a frame pattern ('#' or '%d'), found '" + cmd.path + "'";
  return {};
}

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
      cmd.loc = {line, words[0].second};
      const ScriptVerbSpec* spec = nullptr;
      for (const ScriptVerbSpec& v : kScriptVerbs)
        if (words[0].first == v.name) spec = &v;
      if (!spec) {
        diag.error(path, cmd.loc, "expected a command (" + verb_list() + "), found '" + words[0].first + "'");
        return std::nullopt;
      }
      cmd.verb = spec->verb;
      if (int(words.size()) - 1 != spec->arg_count) {
        const skel::SourceLoc at = int(words.size()) - 1 > spec->arg_count
                                       ? skel::SourceLoc{line, words[size_t(spec->arg_count) + 1].second}
                                       : skel::SourceLoc{line, int(row.size()) + 1};
        diag.error(path, at, std::string("expected ") + spec->usage + ", found " + std::to_string(words.size() - 1) +
                                 " argument" + (words.size() == 2 ? "" : "s"));
        return std::nullopt;
      }
      for (size_t a = 1; a < words.size(); ++a) {
        cmd.args.push_back(std::move(words[a].first));
        cmd.arg_locs.push_back({line, words[a].second});
      }
      skel::SourceLoc at = cmd.loc;
      if (std::string err = read_arguments(*spec, cmd, at); !err.empty()) {
        diag.error(path, at, std::move(err));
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
