// libFuzzer harness: view script text -> parse_view_script, and the
// promises the executor relies on when it runs the commands.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "tests/fuzz/fuzz_common.h"
#include "tracer/view/view_script.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > skelray_fuzz::kMaxInput) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  int lines = 1;
  for (char c : text) lines += c == '\n';

  skel::Diagnostics diag;
  const auto script = tracer::parse_view_script(text, "fuzz.script", diag);
  FUZZ_CHECK(script.has_value() == diag.ok(), "parse_view_script: result and diagnostics disagree");
  FUZZ_CHECK(diag.errors.size() <= 1, "more than one error");
  for (const skel::Diagnostic& d : diag.errors) {
    FUZZ_CHECK(d.loc.line >= 1 && d.loc.line <= lines && d.loc.column >= 1, "error outside the text: " +
                                                                              skel::format_diagnostic(d));
  }
  if (!script) return 0;
  using tracer::ScriptVerb;
  for (const tracer::ScriptCommand& c : *script) {
    const tracer::ScriptVerbSpec& spec = tracer::script_verb_spec(c.verb);
    FUZZ_CHECK(size_t(c.verb) < tracer::kScriptVerbCount, "a verb outside the table");
    FUZZ_CHECK(c.args.size() == size_t(spec.arg_count) && c.arg_locs.size() == c.args.size(),
               std::string("one word and one place per argument: ") + spec.name);
    FUZZ_CHECK(c.loc.line >= 1 && c.loc.line <= lines, "command outside the text");
    FUZZ_CHECK(std::isfinite(c.amount.x) && std::isfinite(c.amount.y) && std::isfinite(c.value),
               std::string("non-finite number in ") + spec.name);
    for (const std::string& a : c.args) FUZZ_CHECK(!a.empty(), std::string("empty argument in ") + spec.name);
    if (c.verb == ScriptVerb::kSelect || c.verb == ScriptVerb::kDof)
      FUZZ_CHECK(!c.joint.empty(), std::string("no joint in ") + spec.name);
    if (c.verb == ScriptVerb::kLoad || c.verb == ScriptVerb::kSave || c.verb == ScriptVerb::kScreenshot)
      FUZZ_CHECK(!c.path.empty(), std::string("no file in ") + spec.name);
    if (c.verb == ScriptVerb::kZoom)
      FUZZ_CHECK(c.value >= 1 / tracer::kMaxScriptZoom && c.value <= tracer::kMaxScriptZoom,
                 "zoom factor out of bounds");
    if (c.verb == ScriptVerb::kWait)
      FUZZ_CHECK(c.passes >= 0 && c.passes <= tracer::kMaxScriptWait, "wait count not from 0 to kMaxScriptWait");
  }
  return 0;
}
