#include <cmath>
#include <filesystem>

#include <unistd.h>
#include <cstdio>
#include <sstream>

#include "skel/text_lexer.h"
#include "tracer/commands.h"

namespace tracer {

uint64_t default_max_memory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return uint64_t{8} << 30;
  return uint64_t(pages) * uint64_t(page) / 4 * 3;
}

bool parse_memory_size(const std::string& text, uint64_t& out) {
  if (text.empty()) return false;
  double scale = 1;
  std::string number = text;
  switch (text.back()) {
    case 'K': case 'k': scale = 1024.0; break;
    case 'M': case 'm': scale = 1024.0 * 1024; break;
    case 'G': case 'g': scale = 1024.0 * 1024 * 1024; break;
    case 'T': case 't': scale = 1024.0 * 1024 * 1024 * 1024; break;
    default: break;
  }
  if (scale != 1) number.pop_back();
  double v;
  if (skel::parse_number(number, v) != skel::NumberParse::kOk || !(v > 0) || v * scale > 1.8e19) return false;
  out = uint64_t(v * scale);
  return out > 0;
}

void report_diagnostics(const skel::Diagnostics& diag, const std::string& path) {
  for (const skel::Diagnostic& d : diag.warnings) std::fprintf(stderr, "%s\n", skel::format_diagnostic(d).c_str());
  if (diag.dropped_warnings)
    std::fprintf(stderr, "%s: ... and %zu more warnings\n", path.c_str(), diag.dropped_warnings);
  // The first error is the one that matters; later ones would be noise.
  if (!diag.errors.empty()) std::fprintf(stderr, "%s\n", skel::format_diagnostic(diag.errors.front()).c_str());
}

namespace {

// Parsing takes about this many bytes of memory per byte of text (the
// text, its tokens, the tree or arrays), measured on .skel and .skin files.
constexpr uint64_t kParseBytesPerByte = 48;

// False (and a located error) if `path` is too large to parse within `max_memory`.
bool fits_memory(const std::string& path, uint64_t max_memory) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size <= max_memory / kParseBytesPerByte) return true;
  std::fprintf(stderr, "%s:1:1: error: expected a file of at most %llu MiB for --max-memory %llu MiB, found %llu MiB\n",
               path.c_str(), static_cast<unsigned long long>((max_memory / kParseBytesPerByte) >> 20),
               static_cast<unsigned long long>(max_memory >> 20), static_cast<unsigned long long>(size >> 20));
  return false;
}

}  // namespace

std::optional<skel::Skeleton> load_or_report(const std::string& path, bool strict, uint64_t max_memory) {
  if (!fits_memory(path, max_memory)) return std::nullopt;
  skel::Diagnostics diag;
  std::optional<skel::Skeleton> s = skel::load_skeleton(path, {strict}, diag);
  report_diagnostics(diag, path);
  return s;
}

std::optional<skel::Animation> load_animation_or_report(const std::string& path, bool strict,
                                                        const skel::Skeleton& skeleton) {
  skel::Diagnostics diag;
  std::optional<skel::Animation> anim = skel::load_animation(path, {strict}, diag);
  report_diagnostics(diag, path);
  if (!anim) return std::nullopt;
  if (std::string err = skel::check_animation(*anim, skeleton); !err.empty()) {
    std::fprintf(stderr, "%s:1:1: error: %s\n", path.c_str(), err.c_str());
    return std::nullopt;
  }
  return anim;
}

std::optional<skel::SkinMesh> load_skin_or_report(const std::string& path, bool strict, const skel::Skeleton& skeleton,
                                                  uint64_t max_memory) {
  if (!fits_memory(path, max_memory)) return std::nullopt;
  skel::Diagnostics diag;
  std::optional<skel::SkinMesh> mesh = skel::load_skin(path, {strict}, diag);
  report_diagnostics(diag, path);
  if (!mesh) return std::nullopt;
  if (std::string err = skel::check_skin(*mesh, skeleton); !err.empty()) {
    // A parsed mesh is consistent in itself: what can disagree is its
    // bindings with the skeleton's joints.
    std::fprintf(stderr, "%s:%d:%d: error: %s\n", path.c_str(), mesh->bindings_loc.line, mesh->bindings_loc.column,
                 err.c_str());
    return std::nullopt;
  }
  return mesh;
}

bool parse_vec3(const std::string& text, glm::dvec3& out) {
  std::stringstream ss(text);
  std::string part;
  int n = 0;
  while (std::getline(ss, part, ',')) {
    if (n == 3) return false;
    double v;
    const size_t a = part.find_first_not_of(' '), b = part.find_last_not_of(' ');
    if (a == std::string::npos || skel::parse_number(part.substr(a, b - a + 1), v) != skel::NumberParse::kOk)
      return false;
    out[n++] = v;
  }
  return n == 3 && text.back() != ',';
}

}  // namespace tracer
