// Pinhole cameras, and the one place cameras are fitted to points: stills, turntables and the view's frame.
#pragma once

#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "skel/forward_kinematics.h"

namespace scene {

// The largest coordinate rendered, for box corners, skinned vertices and
// cameras alike: Embree traces in float, and beyond this rays lose all
// precision (Embree 3 asserts on ray origins past about 1.8e18, and float
// overflows at 3.4e38).
constexpr double kMaxCoordinate = 1e15;

// The field of view a camera may have, in degrees: narrower puts an
// auto-framed camera far beyond kMaxCoordinate, wider is all distortion.
constexpr double kMinFovDeg = 0.001;
constexpr double kMaxFovDeg = 179.0;

// A pinhole camera; `fov_y_deg` is the vertical field of view.
struct Camera {
  glm::dvec3 position = {0, 0, 5};
  glm::dvec3 look_at = {0, 0, 0};
  glm::dvec3 up = {0, 1, 0};
  double fov_y_deg = 35.0;
};

// An orthonormal camera basis ready for ray generation over a W×H film.
struct CameraFrame {
  glm::vec3 origin = {0, 0, 0};
  glm::vec3 forward = {0, 0, -1};
  glm::vec3 right = {1, 0, 0};
  glm::vec3 up = {0, 1, 0};
  float tan_half_fov_y = 0.3f;
  float aspect = 1.0f;
  int width = 1;
  int height = 1;

  // Unit direction through film point (x, y) in pixels, (0, 0) the top-left
  // corner of the image and (width, height) the bottom-right.
  glm::vec3 direction(float x, float y) const;
};

// Whether `camera` can be traced: "" or why not (a position or look-at point
// not finite or beyond kMaxCoordinate, the two the same, an up vector not
// finite, zero or parallel to the view, a field of view outside
// [kMinFovDeg, kMaxFovDeg]).
std::string check_camera(const Camera& camera);

// The basis of `camera` for a film of `width`×`height` pixels; empty string
// on success, otherwise why the camera is unusable (check_camera, or an
// empty film); `out` is left as it was then.
std::string make_camera_frame(const Camera& camera, int width, int height, CameraFrame& out);

// The standard views auto-framing offers.
enum class View { kFront, kBack, kLeft, kRight, kTop, kThreeQuarter };

// Parses "front", "back", "left", "right", "top", "three-quarter"; false if unknown.
bool parse_view(const std::string& name, View& out);

// The fraction of the half-frame fitted points may fill: every fit leaves
// an 8 % margin on each side of the picture.
constexpr double kFrameMargin = 0.92;

// The unit direction from a target toward a camera orbiting it: azimuth 0
// on +z (the front view), 90 on +x, raised by `elevation_deg` toward +y.
glm::dvec3 orbit_direction(double azimuth_deg, double elevation_deg);

// A camera looking at `points` (say every box corner) from `view` (front
// looks down -z, slightly raised), placed so every point is inside the frame
// within kFrameMargin and the picture is centred on them. Its cost grows
// with the points near the set's outline, not with every point times every
// step of the search: runs of points whose bounds show they cannot be
// extreme are skipped, which gives the camera a search of all would, bit
// for bit.
Camera frame_points(const std::vector<glm::dvec3>& points, View view, int width, int height, double fov_y_deg = 35.0);

// The smallest distance from `centre` at which a camera looking at it from
// each of `backs` (unit directions from the centre toward the camera, with
// `up`) has every point inside kFrameMargin of a width×height frame; never
// less than `nearest`, which is returned when there are no points. Skips
// points as frame_points does.
double fit_orbit_distance(const std::vector<glm::dvec3>& points, const glm::dvec3& centre,
                          const std::vector<glm::dvec3>& backs, const glm::dvec3& up, int width, int height,
                          double fov_y_deg, double nearest);

}  // namespace scene
