#include "scene/camera.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glm/geometric.hpp>

namespace scene {

glm::vec3 CameraFrame::direction(float x, float y) const {
  const float sx = (2.0f * x / float(width) - 1.0f) * tan_half_fov_y * aspect;
  const float sy = (1.0f - 2.0f * y / float(height)) * tan_half_fov_y;
  return glm::normalize(forward + sx * right + sy * up);
}

namespace {

// The largest magnitude of v's components (NaN if any is NaN).
double max_abs(const glm::dvec3& v) {
  if (std::isnan(v.x) || std::isnan(v.y) || std::isnan(v.z)) return std::nan("");
  return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
}

// v scaled to unit length without overflow or underflow: divided by its
// largest component first (1e308,1e308,0 is a fine direction). v non-zero, finite.
glm::dvec3 safe_normalize(const glm::dvec3& v) { return glm::normalize(v / max_abs(v)); }

std::string point_problem(const char* what, const glm::dvec3& p) {
  const double m = max_abs(p);
  if (std::isfinite(m) && m <= kMaxCoordinate) return {};
  char buf[160];
  std::snprintf(buf, sizeof buf, "expected a camera %s within +-%g of the origin, found (%g, %g, %g)", what,
                kMaxCoordinate, p.x, p.y, p.z);
  return buf;
}

}  // namespace

std::string check_camera(const Camera& c) {
  if (std::string err = point_problem("position", c.position); !err.empty()) return err;
  if (std::string err = point_problem("look-at point", c.look_at); !err.empty()) return err;
  if (!(c.fov_y_deg >= kMinFovDeg && c.fov_y_deg <= kMaxFovDeg)) {
    char buf[120];
    std::snprintf(buf, sizeof buf, "expected a field of view between %g and %g degrees, found %g", kMinFovDeg,
                  kMaxFovDeg, c.fov_y_deg);
    return buf;
  }
  const glm::dvec3 f = c.look_at - c.position;
  if (max_abs(f) == 0.0) return "camera position and look-at point are the same";
  const double up_size = max_abs(c.up);
  if (!std::isfinite(up_size) || up_size == 0.0) return "up vector is zero or parallel to the view direction";
  const glm::dvec3 r = glm::cross(safe_normalize(f), safe_normalize(c.up));
  if (!(glm::length(r) >= 1e-9)) return "up vector is zero or parallel to the view direction";
  return {};
}

std::string make_camera_frame(const Camera& c, int width, int height, CameraFrame& out) {
  if (width <= 0 || height <= 0) return "image size must be positive";
  if (std::string err = check_camera(c); !err.empty()) return err;
  const glm::dvec3 fwd = safe_normalize(c.look_at - c.position);
  const glm::dvec3 right = glm::normalize(glm::cross(fwd, safe_normalize(c.up)));
  out.origin = glm::vec3(c.position);
  out.forward = glm::vec3(fwd);
  out.right = glm::vec3(right);
  out.up = glm::vec3(glm::cross(right, fwd));
  out.tan_half_fov_y = float(std::tan(c.fov_y_deg * M_PI / 360.0));
  out.aspect = float(width) / float(height);
  out.width = width;
  out.height = height;
  return {};
}

bool parse_view(const std::string& name, View& out) {
  static const std::pair<const char*, View> kViews[] = {
      {"front", View::kFront}, {"back", View::kBack}, {"left", View::kLeft},
      {"right", View::kRight}, {"top", View::kTop},   {"three-quarter", View::kThreeQuarter}};
  for (const auto& [n, v] : kViews) {
    if (name == n) {
      out = v;
      return true;
    }
  }
  return false;
}

Camera frame_points(const std::vector<glm::dvec3>& points, View view, int width, int height, double fov_y_deg) {
  // Direction from the target toward the camera, and the up vector.
  auto from_angles = [](double azimuth_deg, double elevation_deg) {
    const double az = azimuth_deg * M_PI / 180.0, el = elevation_deg * M_PI / 180.0;
    return glm::dvec3(std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el));
  };
  glm::dvec3 back(0, 0, 1);
  glm::dvec3 up(0, 1, 0);
  switch (view) {
    case View::kFront: back = from_angles(0, 12); break;
    case View::kBack: back = from_angles(180, 12); break;
    case View::kLeft: back = from_angles(-90, 12); break;
    case View::kRight: back = from_angles(90, 12); break;
    case View::kThreeQuarter: back = from_angles(40, 25); break;
    case View::kTop:
      back = glm::dvec3(0, 1, 0);
      up = glm::dvec3(0, 0, -1);
      break;
  }
  Camera cam;
  cam.fov_y_deg = fov_y_deg;
  cam.up = up;
  skel::Bounds b;
  for (const glm::dvec3& p : points) b.extend(p);
  if (b.empty()) {
    cam.look_at = {0, 0, 0};
    cam.position = back * 5.0;
    return cam;
  }
  const glm::dvec3 fwd = -back;
  const glm::dvec3 right = glm::normalize(glm::cross(fwd, up));
  const glm::dvec3 cam_up = glm::cross(right, fwd);
  const double margin = 0.92;  // fraction of the half-frame the points may fill
  const double ty = std::tan(fov_y_deg * M_PI / 360.0) * margin;
  const double tx = ty * double(width) / double(height);

  // In the camera basis (r, u, f) a point p is inside the frustum of a camera
  // at c when |p.r - c.r| <= tx (p.f - c.f) and likewise for u. Making the
  // two side planes of each axis touch the points fixes c.r and c.f (and c.u
  // and c.f); the axis that needs the camera further back wins.
  double a1 = -1e300, a2 = -1e300, a3 = -1e300, a4 = -1e300;
  for (const glm::dvec3& p : points) {
    const double pr = glm::dot(p, right), pu = glm::dot(p, cam_up), pf = glm::dot(p, fwd);
    a1 = std::max(a1, pr - tx * pf);
    a2 = std::max(a2, -pr - tx * pf);
    a3 = std::max(a3, pu - ty * pf);
    a4 = std::max(a4, -pu - ty * pf);
  }
  const double cf = std::min(-(a1 + a2) / (2 * tx), -(a3 + a4) / (2 * ty));
  double c_r = (a1 - a2) / 2, c_u = (a3 - a4) / 2;

  // On the slack axis the projected extremes need not be symmetric: centre
  // them by bisection (their sum falls as the camera moves along the axis).
  const double span = std::max(glm::length(b.extent()), 1e-9);
  auto centre_axis = [&](const glm::dvec3& axis, double& c_axis) {
    auto sum_of_extremes = [&](double c) {
      double lo = 1e300, hi = -1e300;
      for (const glm::dvec3& p : points) {
        const double v = (glm::dot(p, axis) - c) / (glm::dot(p, fwd) - cf);
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      return lo + hi;
    };
    double lo = c_axis - span, hi = c_axis + span;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (sum_of_extremes(mid) > 0 ? lo : hi) = mid;
    }
    c_axis = 0.5 * (lo + hi);
  };
  centre_axis(right, c_r);
  centre_axis(cam_up, c_u);

  cam.position = right * c_r + cam_up * c_u + fwd * cf;
  cam.look_at = cam.position + fwd * std::max(glm::dot(b.center() - cam.position, fwd), 1e-9);
  return cam;
}

}  // namespace scene
