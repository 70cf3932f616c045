// Pinhole cameras: explicit, or framed automatically on a skeleton's bounds.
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

// A camera looking at `points` (say every box corner) from `view` (front
// looks down -z, slightly raised), placed so every point is inside the frame
// with a small margin and the picture is centred on them.
Camera frame_points(const std::vector<glm::dvec3>& points, View view, int width, int height, double fov_y_deg = 35.0);

}  // namespace scene
