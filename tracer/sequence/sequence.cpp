// Sequences: frame selection, time ranges, and the turntable's cameras and fitted distance.
#include "tracer/sequence/sequence.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <glm/geometric.hpp>

#include "skel/text_lexer.h"

namespace tracer {
namespace {

// Splits "A-B" where A and B may carry a leading '-'.
bool split_range(const std::string& text, std::string& a, std::string& b) {
  const size_t dash = text.find('-', 1);
  if (dash == std::string::npos) return false;
  a = text.substr(0, dash);
  b = text.substr(dash + 1);
  return !a.empty() && !b.empty();
}

}  // namespace

std::string select_frames(int count, int start_number, int step, const std::string& range, std::vector<FrameSpec>& out) {
  out.clear();
  if (step < 1) return "--frame-step must be 1 or more";
  double lo = -1e18, hi = 1e18;
  if (!range.empty()) {
    std::string a, b;
    if (!split_range(range, a, b) || skel::parse_number(a, lo) != skel::NumberParse::kOk ||
        skel::parse_number(b, hi) != skel::NumberParse::kOk || lo > hi)
      return "--frames expects FIRST-LAST (frame numbers, FIRST <= LAST), found '" + range + "'";
  }
  // Frame numbers are ints (in file names and EXR headers): the last must be one too.
  if (count > 0 && int64_t(start_number) + int64_t(count) - 1 > int64_t(std::numeric_limits<int>::max()))
    return "expected frame numbers up to " + std::to_string(std::numeric_limits<int>::max()) + ", found --start-frame " +
           std::to_string(start_number) + " with " + std::to_string(count) + " frames";
  for (int i = 0; i < count; i += step) {
    const int number = start_number + i;
    if (number >= lo && number <= hi) out.push_back({i, number});
  }
  if (out.empty()) return "no frame of the sequence (" + std::to_string(start_number) + "-" +
                          std::to_string(start_number + count - 1) + ") is in --frames " + range;
  return {};
}

bool parse_chunk(const std::string& text, int& k, int& n) {
  const size_t slash = text.find('/');
  if (slash == std::string::npos) return false;
  auto whole = [](const std::string& digits, int& out) {
    if (digits.empty() || digits.size() > 7) return false;  // 1000000 has 7 digits
    int64_t v = 0;
    for (char c : digits) {
      if (c < '0' || c > '9') return false;
      v = v * 10 + (c - '0');
    }
    out = int(v);
    return v >= 1 && v <= kMaxChunks;
  };
  int kk = 0, nn = 0;
  if (!whole(text.substr(0, slash), kk) || !whole(text.substr(slash + 1), nn) || kk > nn) return false;
  k = kk;
  n = nn;
  return true;
}

std::vector<FrameSpec> chunk_of(const std::vector<FrameSpec>& frames, int k, int n) {
  const int64_t m = int64_t(frames.size());
  const int64_t begin = (int64_t(k) - 1) * m / n, end = int64_t(k) * m / n;
  return {frames.begin() + begin, frames.begin() + end};
}

bool parse_time_range(const std::string& text, double& t0, double& t1) {
  std::string a, b;
  return split_range(text, a, b) && skel::parse_number(a, t0) == skel::NumberParse::kOk &&
         skel::parse_number(b, t1) == skel::NumberParse::kOk && t0 <= t1;
}

scene::Camera turntable_camera(const Turntable& t, const glm::dvec3& centre, int index, double fov_y_deg) {
  const double azimuth = t.start_angle_deg + t.degrees * double(index) / double(std::max(1, t.frames));
  scene::Camera c;
  c.look_at = centre;
  c.position = centre + scene::orbit_direction(azimuth, t.elevation_deg) * t.distance;
  c.up = {0, 1, 0};
  c.fov_y_deg = fov_y_deg;
  return c;
}

double fit_turntable_distance(const Turntable& t, const glm::dvec3& centre, const std::vector<glm::dvec3>& points,
                              int width, int height, double fov_y_deg) {
  double radius = 0;
  for (const glm::dvec3& p : points) radius = std::max(radius, glm::length(p - centre));
  std::vector<glm::dvec3> backs;
  for (int k = 0; k < 360; ++k) backs.push_back(scene::orbit_direction(t.start_angle_deg + t.degrees * k / 360.0, t.elevation_deg));
  for (int i = 0; i < t.frames; ++i)
    backs.push_back(scene::orbit_direction(t.start_angle_deg + t.degrees * i / std::max(1, t.frames), t.elevation_deg));
  // Never inside the skeleton.
  return scene::fit_orbit_distance(points, centre, backs, {0, 1, 0}, width, height, fov_y_deg, radius * 1.05 + 1e-9);
}

}  // namespace tracer
