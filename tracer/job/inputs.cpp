// The input files' loaders: memory checks before reading, the parsers' diagnostics, the files checked against each other.
#include "tracer/job/inputs.h"

#include <cstdio>
#include <filesystem>

namespace tracer {
namespace {

// Parsing takes about this many bytes of memory per byte of text (the
// text, its tokens, the tree or arrays), measured on .skel and .skin files.
constexpr uint64_t kParseBytesPerByte = 48;

// The error of a load that failed without saying why.
std::string first_error(const LoadReport& report, const std::string& path) {
  return report.error.empty() ? path + ": error: cannot load" : report.error;
}

}  // namespace

void add_diagnostics(const skel::Diagnostics& diag, const std::string& path, LoadReport& report) {
  for (const skel::Diagnostic& d : diag.warnings) report.warnings.push_back(skel::format_diagnostic(d));
  if (diag.dropped_warnings)
    report.warnings.push_back(path + ": ... and " + std::to_string(diag.dropped_warnings) + " more warnings");
  // The first error is the one that matters; later ones would be noise.
  if (!diag.errors.empty() && report.error.empty()) report.error = skel::format_diagnostic(diag.errors.front());
}

void print_report(const LoadReport& report) {
  for (const std::string& w : report.warnings) std::fprintf(stderr, "%s\n", w.c_str());
  if (!report.error.empty()) std::fprintf(stderr, "%s\n", report.error.c_str());
}

std::string too_large_to_parse(const std::string& path, uint64_t max_memory) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size <= max_memory / kParseBytesPerByte) return {};
  char buf[160];
  std::snprintf(buf, sizeof buf, ": error: expected a file of at most %llu MiB for --max-memory %llu MiB, found %llu MiB",
                static_cast<unsigned long long>((max_memory / kParseBytesPerByte) >> 20),
                static_cast<unsigned long long>(max_memory >> 20), static_cast<unsigned long long>(size >> 20));
  return path + buf;
}

std::optional<skel::Skeleton> load_skeleton_file(const std::string& path, bool strict, uint64_t max_memory,
                                                 skel::JointShape shape, LoadReport& report) {
  if (report.error = too_large_to_parse(path, max_memory); !report.error.empty()) return std::nullopt;
  skel::Diagnostics diag;
  std::optional<skel::Skeleton> s = skel::load_skeleton(path, {strict, shape}, diag);
  add_diagnostics(diag, path, report);
  if (!s) report.error = first_error(report, path);
  return s;
}

std::optional<skel::MotionCapture> load_motion_capture_file(const std::string& path, bool strict, uint64_t max_memory,
                                                            skel::JointShape shape, const skel::BvhImport& import,
                                                            LoadReport& report) {
  if (report.error = too_large_to_parse(path, max_memory); !report.error.empty()) return std::nullopt;
  skel::Diagnostics diag;
  std::optional<skel::MotionCapture> m = skel::load_motion_capture(path, {strict, shape}, import, diag);
  add_diagnostics(diag, path, report);
  if (!m) report.error = first_error(report, path);
  return m;
}

std::optional<skel::SkinMesh> load_skin_file(const std::string& path, bool strict, const skel::Skeleton& skeleton,
                                             uint64_t max_memory, LoadReport& report) {
  if (report.error = too_large_to_parse(path, max_memory); !report.error.empty()) return std::nullopt;
  skel::Diagnostics diag;
  std::optional<skel::SkinMesh> mesh = skel::load_skin(path, {strict}, diag);
  add_diagnostics(diag, path, report);
  if (!mesh) {
    report.error = first_error(report, path);
    return std::nullopt;
  }
  if (std::string err = skel::check_skin(*mesh, skeleton); !err.empty()) {
    // A parsed mesh is consistent in itself: what can disagree is its
    // bindings with the skeleton's joints.
    report.error = path + ":" + std::to_string(mesh->bindings_loc.line) + ":" + std::to_string(mesh->bindings_loc.column) +
                   ": error: " + err;
    return std::nullopt;
  }
  return mesh;
}

std::optional<skel::Animation> load_animation_file(const std::string& path, bool strict,
                                                   const skel::Skeleton& skeleton, LoadReport& report) {
  skel::Diagnostics diag;
  std::optional<skel::Animation> anim = skel::load_animation(path, {strict}, diag);
  add_diagnostics(diag, path, report);
  if (!anim) {
    report.error = first_error(report, path);
    return std::nullopt;
  }
  if (std::string err = skel::check_animation(*anim, skeleton); !err.empty()) {
    report.error = path + ": error: " + err;
    return std::nullopt;
  }
  return anim;
}

}  // namespace tracer
