// worldToCamera and worldToNDC from a camera frame, in OpenEXR's conventions.
#include "tracer/output/exr_camera.h"

#include <glm/geometric.hpp>

namespace tracer {
namespace {

// Near and far planes for worldToNDC's z (OpenEXR discards NDC z; these
// follow RenderMan's convention: 0 at the near plane, 1 at the far plane).
constexpr float kNear = 0.01f;
constexpr float kFar = 100000.0f;

// Imath product a · b of row-major 4×4 matrices (a applied first to a row vector).
std::array<float, 16> multiply(const std::array<float, 16>& a, const std::array<float, 16>& b) {
  std::array<float, 16> m{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      for (int k = 0; k < 4; ++k) m[4 * r + c] += a[4 * r + k] * b[4 * k + c];
  return m;
}

}  // namespace

// OpenEXR's camera space is RenderMan's: left-handed, x right and y up in
// the image, +z the viewing direction. NDC is the image plane with (0, 0)
// the top-left and (1, 1) the bottom-right corner of the display window,
// y down. Imath multiplies row vectors, so each matrix is the transpose of
// the column-vector form and the translation is the last row.
ExrCamera exr_camera(const scene::CameraFrame& f) {
  const glm::vec3 r = f.right, u = f.up, d = f.forward, c = f.origin;
  ExrCamera out;
  out.world_to_camera = {r.x, u.x, d.x, 0,  //
                         r.y, u.y, d.y, 0,  //
                         r.z, u.z, d.z, 0,  //
                         -glm::dot(c, r), -glm::dot(c, u), -glm::dot(c, d), 1};
  const float t = f.tan_half_fov_y, a = f.aspect;
  // Camera to NDC: x/z from [-a·t, a·t] to [0, 1], y/z from [t, -t] to [0, 1].
  const std::array<float, 16> camera_to_ndc = {1.0f / (2.0f * a * t), 0, 0, 0,  //
                                               0, -1.0f / (2.0f * t), 0, 0,    //
                                               0.5f, 0.5f, kFar / (kFar - kNear), 1,  //
                                               0, 0, -kFar * kNear / (kFar - kNear), 0};
  out.world_to_ndc = multiply(out.world_to_camera, camera_to_ndc);
  return out;
}

}  // namespace tracer
