// A camera that follows an animated skeleton: its centre over time, smoothed.
#pragma once

#include <functional>
#include <map>
#include <string>

#include <glm/vec3.hpp>

#include "scene/camera.h"

namespace tracer {

// The longest smoothing window --follow-smooth takes, in seconds.
constexpr double kMaxFollowSmoothSeconds = 60.0;

// The point a following camera tracks at each time: the figure's centre
// (`centre`, e.g. the bounds centre of what is drawn) averaged over a
// window of `smooth_seconds` about that time with Hann weights, sampled at
// the frames of the sequence, every 1/fps seconds. Before `range_start` and after
// `range_end` the centre is reflected oddly about that end (2·c(end) −
// c(2·end − t)), so a walk goes on at its speed and steady motion is
// followed with no lag up to the last frame. It depends on nothing but the
// time, the animation and these settings: a frame's camera is the same
// whichever frames a run renders. Centres are computed once per time.
class FollowPath {
 public:
  using CentreAt = std::function<glm::dvec3(double time)>;
  FollowPath(CentreAt centre, double range_start, double range_end, double fps, double smooth_seconds);

  // The smoothed centre at frame `index` of a sequence that starts at
  // `start_time` (at start_time + index / fps), from the centres at
  // neighbouring frames of the same sequence (shared between frames).
  glm::dvec3 at_frame(double start_time, int index);

  // The smoothed centre at `time` (a still: frame 0 of a sequence there).
  glm::dvec3 at(double time) { return at_frame(time, 0); }

  // The taps either side of the middle (0: no smoothing).
  int half_taps() const { return half_taps_; }

 private:
  glm::dvec3 centre_at(double time);       // memoized
  glm::dvec3 extended_at(double time);     // with the odd reflection past the range
  CentreAt centre_;
  double start_, end_, fps_;
  int half_taps_;
  std::map<double, glm::dvec3> memo_;
};

// "" if `smooth_seconds` is a usable --follow-smooth (finite, 0 to
// kMaxFollowSmoothSeconds), else what is wrong.
std::string check_follow_smooth(double smooth_seconds);

// `framing` (a camera framed on the figure's points relative to the tracked
// centre) moved so the tracked centre is `centre`.
scene::Camera follow_camera(const scene::Camera& framing, const glm::dvec3& centre);

}  // namespace tracer
