// libFuzzer harness: camera-path JSON -> parse_camera_path (at two frame
// rates) -> camera_at at and between the keys, before and after them.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include "tests/fuzz/fuzz_common.h"
#include "tracer/sequence/camera_path.h"

namespace {

bool finite3(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Lines in the text (LF, CRLF or a bare CR each end one): an error's line
// is at most this.
int line_count(std::string_view text) {
  int lines = 1;
  for (size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n' || (text[i] == '\r' && (i + 1 >= text.size() || text[i + 1] != '\n'))) ++lines;
  return lines;
}

void check(std::string_view text, double fps) {
  skel::Diagnostics diag;
  const std::optional<tracer::CameraPath> path = tracer::parse_camera_path(text, "fuzz.json", fps, diag);
  FUZZ_CHECK(path.has_value() == diag.ok(), "parse_camera_path: result and diagnostics disagree");
  FUZZ_CHECK(diag.errors.size() <= 1, "more than one error");
  for (const skel::Diagnostic& d : diag.errors) {
    FUZZ_CHECK(d.loc.line >= 1 && d.loc.column >= 1 && d.loc.line <= line_count(text),
               "error outside the text: " + skel::format_diagnostic(d));
    (void)skel::format_diagnostic(d);
  }
  if (!path) return;
  const std::vector<tracer::CameraKey>& k = path->keys;
  FUZZ_CHECK(!k.empty() && k.size() <= tracer::kMaxCameraKeys, "key count out of bounds");
  bool all_small = true;
  for (size_t i = 0; i < k.size(); ++i) {
    FUZZ_CHECK(std::abs(k[i].frame) <= tracer::kMaxCameraFrame, "frame beyond the bound");
    if (i > 0) FUZZ_CHECK(k[i].frame > k[i - 1].frame, "frames not increasing");
    const scene::Camera& c = k[i].camera;
    FUZZ_CHECK(finite3(c.position) && finite3(c.look_at) && finite3(c.up), "non-finite vector");
    FUZZ_CHECK(c.fov_y_deg > 0 && c.fov_y_deg < 180, "fov out of (0, 180)");
    for (const glm::dvec3& v : {c.position, c.look_at, c.up})
      all_small &= std::abs(v.x) < 1e100 && std::abs(v.y) < 1e100 && std::abs(v.z) < 1e100;
    // Tangents are differences over frame gaps: keep them (and span ×
    // tangent) finite for the exactness checks below.
    if (i > 0) all_small &= k[i].frame - k[i - 1].frame > 1e-100;
  }
  // Bound the work per input.
  const size_t n = std::min<size_t>(k.size(), 256);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (double f : {-kInf, kInf, std::nan(""), -1e300, 1e300, k.front().frame - 1, k.back().frame + 1})
    (void)tracer::camera_at(*path, f);
  for (size_t i = 0; i < n; ++i) {
    const scene::Camera at = tracer::camera_at(*path, k[i].frame);
    // At a key's own frame the spline gives the key (exactly, while the
    // tangents are finite).
    if (all_small) FUZZ_CHECK(at.position == k[i].camera.position && at.look_at == k[i].camera.look_at,
                              "camera_at(key frame) is not the key, key " + std::to_string(i));
    if (i + 1 < k.size()) {
      const scene::Camera mid = tracer::camera_at(*path, 0.5 * k[i].frame + 0.5 * k[i + 1].frame);
      if (all_small) FUZZ_CHECK(finite3(mid.position) && finite3(mid.look_at) && std::isfinite(mid.fov_y_deg),
                                "non-finite camera between keys " + std::to_string(i));
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > skelray_fuzz::kMaxInput) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  check(text, 24);
  check(text, 10000);  // the largest --fps: time keys nearest the frame bound
  return 0;
}
