#include "skel/diagnostic.h"

#include <algorithm>

namespace skel {

std::string format_diagnostic(const Diagnostic& d) {
  const std::string place =
      d.loc.line > 0 ? ":" + std::to_string(d.loc.line) + ":" + std::to_string(d.loc.column) : std::string();
  return d.file + place + (d.severity == Severity::kError ? ": error: " : ": warning: ") + d.message;
}

void Diagnostics::warn(const std::string& file, SourceLoc loc, std::string message) {
  if (warnings.size() >= kMaxWarnings) {
    ++dropped_warnings;
    return;
  }
  warnings.push_back({Severity::kWarning, file, loc, std::move(message)});
}

void Diagnostics::error(const std::string& file, SourceLoc loc, std::string message) {
  errors.push_back({Severity::kError, file, loc, std::move(message)});
}

void Diagnostics::promote_warnings() {
  for (auto& w : warnings) w.severity = Severity::kError;
  warnings.insert(warnings.end(), errors.begin(), errors.end());
  errors = std::move(warnings);
  warnings.clear();
  // The first message a user sees must be the first problem in the file.
  std::stable_sort(errors.begin(), errors.end(), [](const Diagnostic& a, const Diagnostic& b) {
    return a.loc.line != b.loc.line ? a.loc.line < b.loc.line : a.loc.column < b.loc.column;
  });
}

}  // namespace skel
