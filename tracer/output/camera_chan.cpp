// Nuke .chan camera lines from camera frames (see camera_chan.h for the conventions).
#include "tracer/output/camera_chan.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

namespace tracer {

glm::dvec3 euler_zxy_degrees(const glm::dmat3& r) {
  // Ry·Rx·Rz has row 1, column 2 equal to -sin x, and (with cos x > 0)
  // row 0 / row 2 of column 2 give y, column 0 / column 1 of row 1 give z.
  // glm indexes [column][row].
  constexpr double kDeg = 180.0 / std::numbers::pi;
  const double sx = std::clamp(-r[2][1], -1.0, 1.0);
  const double x = std::asin(sx);
  double y = 0, z = 0;
  if (std::abs(sx) < 1.0 - 1e-12) {
    y = std::atan2(r[2][0], r[2][2]);
    z = std::atan2(r[0][1], r[1][1]);
  } else {
    // Straight up or down: only y ± z is defined; z = 0.
    y = std::atan2(-r[0][2], r[0][0]);
  }
  return glm::dvec3(x, y, z) * kDeg;
}

glm::dmat3 chan_rotation(const scene::CameraFrame& f) {
  return glm::dmat3(glm::dvec3(f.right), glm::dvec3(f.up), -glm::dvec3(f.forward));
}

std::string chan_line(int frame, const scene::CameraFrame& camera, double fov_y_deg) {
  glm::dvec3 t(camera.origin);
  glm::dvec3 e = euler_zxy_degrees(chan_rotation(camera));
  for (int k = 0; k < 3; ++k) {  // no "-0"
    if (t[k] == 0) t[k] = 0;
    if (e[k] == 0) e[k] = 0;
  }
  char buf[256];
  std::snprintf(buf, sizeof buf, "%d %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", frame, t.x, t.y, t.z, e.x, e.y, e.z,
                fov_y_deg);
  return buf;
}

std::string check_chan_output(const std::string& path) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!dir.empty() && !std::filesystem::is_directory(dir, ec))
    return "--camera-chan: cannot write '" + path + "': folder '" + dir.string() + "' does not exist";
  return {};
}

}  // namespace tracer
