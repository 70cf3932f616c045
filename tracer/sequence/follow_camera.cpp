// The follow camera: the drawn figure's centre over time, smoothed over a window, memoized.
#include "tracer/sequence/follow_camera.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace tracer {

FollowPath::FollowPath(CentreAt centre, double range_start, double range_end, double fps, double smooth_seconds)
    : centre_(std::move(centre)),
      start_(std::min(range_start, range_end)),
      end_(std::max(range_start, range_end)),
      fps_(fps),
      half_taps_(int(std::floor(std::max(smooth_seconds, 0.0) * fps / 2.0 + 1e-9))) {}

glm::dvec3 FollowPath::centre_at(double time) {
  if (auto it = memo_.find(time); it != memo_.end()) return it->second;
  const glm::dvec3 c = centre_(time);
  memo_.emplace(time, c);
  return c;
}

glm::dvec3 FollowPath::extended_at(double time) {
  if (end_ <= start_) return centre_at(start_);
  if (time < start_) return 2.0 * centre_at(start_) - centre_at(std::min(2.0 * start_ - time, end_));
  if (time > end_) return 2.0 * centre_at(end_) - centre_at(std::max(2.0 * end_ - time, start_));
  return centre_at(time);
}

glm::dvec3 FollowPath::at_frame(double start_time, int index) {
  // Hann weights over 2m+1 taps, none zero (the window reaches one tap
  // past each end): symmetric, so steady motion is followed exactly.
  const int m = half_taps_;
  glm::dvec3 sum(0);
  double weights = 0;
  for (int k = -m; k <= m; ++k) {
    const double w = 0.5 * (1.0 + std::cos(M_PI * double(k) / double(m + 1)));
    sum += w * extended_at(start_time + double(index + k) / fps_);  // as the frame's own time is written
    weights += w;
  }
  return sum / weights;
}

std::string check_follow_smooth(double smooth_seconds) {
  if (!(smooth_seconds >= 0 && smooth_seconds <= kMaxFollowSmoothSeconds))
    return "--follow-smooth must be 0 to " + std::to_string(int(kMaxFollowSmoothSeconds)) + " seconds";
  return {};
}

scene::Camera follow_camera(const scene::Camera& framing, const glm::dvec3& centre) {
  scene::Camera c = framing;
  c.position += centre;
  c.look_at += centre;
  return c;
}

}  // namespace tracer
