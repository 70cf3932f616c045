// libFuzzer harness: view script text -> parse_view_script, and the
// promises the program relies on when it runs the commands.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "tests/fuzz/fuzz_common.h"
#include "tracer/view_script.h"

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
  for (const tracer::ScriptCommand& c : *script) {
    FUZZ_CHECK(c.args.size() == c.arg_locs.size() && c.args.size() == c.numbers.size(),
               "one place and one number per argument: " + c.verb);
    FUZZ_CHECK(c.loc.line >= 1 && c.loc.line <= lines, "command outside the text");
    for (double v : c.numbers) FUZZ_CHECK(std::isfinite(v), "non-finite number in " + c.verb);
    for (const std::string& a : c.args) FUZZ_CHECK(!a.empty(), "empty argument in " + c.verb);
    if (c.verb == "zoom")
      FUZZ_CHECK(c.numbers[0] >= 1 / tracer::kMaxScriptZoom && c.numbers[0] <= tracer::kMaxScriptZoom,
                 "zoom factor out of bounds");
    if (c.verb == "wait")
      FUZZ_CHECK(c.numbers[0] >= 0 && c.numbers[0] <= 1e6 && c.numbers[0] == std::floor(c.numbers[0]),
                 "wait count not a whole number from 0 to 1e6");
  }
  return 0;
}
