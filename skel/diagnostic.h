// Located messages: what the loaders report instead of throwing.
#pragma once

#include <string>
#include <vector>

namespace skel {

// A position in a source file; line and column count from 1 (column in code points).
struct SourceLoc {
  int line = 1;
  int column = 1;
};

// The place of a message about a file as a whole (it cannot be opened, it
// is a folder, it is empty): no line or column is printed for it.
constexpr SourceLoc kWholeFile{0, 0};

enum class Severity { kWarning, kError };

// One message about one place in one file.
struct Diagnostic {
  Severity severity = Severity::kError;
  std::string file = {};
  SourceLoc loc = {};
  std::string message = {};
};

// Formats as "FILE:LINE:COL: error: message" (or "warning:"), the form
// compilers use, so editors and terminals can jump to the place; a message
// at kWholeFile as "FILE: error: message".
std::string format_diagnostic(const Diagnostic& d);

// Collects the warnings and errors of one load. Only the first
// kMaxWarnings warnings are kept (a hostile file could hold millions); the
// rest are counted.
struct Diagnostics {
  static constexpr size_t kMaxWarnings = 100;
  std::vector<Diagnostic> warnings = {};
  std::vector<Diagnostic> errors = {};
  size_t dropped_warnings = 0;

  bool ok() const { return errors.empty(); }
  void warn(const std::string& file, SourceLoc loc, std::string message);
  void error(const std::string& file, SourceLoc loc, std::string message);
  // In strict mode every warning is an error: moves them over.
  void promote_warnings();
};

}  // namespace skel
