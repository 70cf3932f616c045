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

// A fit skips a run of points only when bounds that overstate every point's
// value in the run by more than this fraction of the values' magnitudes still
// fall short of what the fit has found: rounding moves a value computed in
// double by some 1e-16 of the magnitudes that go into it, so a skipped point
// could never have been extreme, and the fit comes out bit for bit as a
// visit of every point would make it.
constexpr double kSlack = 1e-9;

// The largest value w·p takes over the box `b`.
double box_max(const skel::Bounds& b, const glm::dvec3& w) {
  return std::max(w.x * b.min.x, w.x * b.max.x) + std::max(w.y * b.min.y, w.y * b.max.y) +
         std::max(w.z * b.min.z, w.z * b.max.z);
}

// |w.x| + |w.y| + |w.z|: how much w·p can grow with each unit of |p|'s largest coordinate.
double abs_sum(const glm::dvec3& w) { return std::abs(w.x) + std::abs(w.y) + std::abs(w.z); }

// Points in runs of kRun consecutive points, and the runs in groups of kRun,
// each with its bounds. A skeleton's corners come joint by joint, so a run's
// box is small, and most boxes lie well inside the outline of the whole: a
// fit looks at a group's box, then at its runs' boxes, and visits the points
// of those runs only that may hold a point it needs. Its cost then follows the
// points near the outline, not all of them.
class PointRuns {
 public:
  static constexpr size_t kRun = 64;

  explicit PointRuns(const std::vector<glm::dvec3>& points) : points_(points) {
    runs_.resize((points.size() + kRun - 1) / kRun);
    groups_.resize((runs_.size() + kRun - 1) / kRun);
    for (size_t i = 0; i < points.size(); ++i) {
      runs_[i / kRun].extend(points[i]);
      groups_[i / (kRun * kRun)].extend(points[i]);
      magnitude_ = std::max(magnitude_, max_abs(points[i]));
    }
  }

  // The largest magnitude of any point's coordinates.
  double magnitude() const { return magnitude_; }

  // Calls visit(i) for every point i, in order, of every run whose box, and
  // its group's box, `may_matter` accepts: it must accept every box that
  // holds a point whose visit would change the fit.
  template <class MayMatter, class Visit>
  void visit(const MayMatter& may_matter, const Visit& visit) const {
    for (size_t g = 0; g < groups_.size(); ++g) {
      if (!may_matter(groups_[g])) continue;
      for (size_t r = g * kRun; r < std::min(runs_.size(), (g + 1) * kRun); ++r) {
        if (!may_matter(runs_[r])) continue;
        for (size_t i = r * kRun; i < std::min(points_.size(), (r + 1) * kRun); ++i) visit(i);
      }
    }
  }

 private:
  const std::vector<glm::dvec3>& points_;
  std::vector<skel::Bounds> runs_, groups_;
  double magnitude_ = 0;
};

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

glm::dvec3 orbit_direction(double azimuth_deg, double elevation_deg) {
  const double az = azimuth_deg * M_PI / 180.0, el = elevation_deg * M_PI / 180.0;
  return {std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el)};
}

Camera frame_points(const std::vector<glm::dvec3>& points, View view, int width, int height, double fov_y_deg) {
  // Direction from the target toward the camera, and the up vector.
  glm::dvec3 back(0, 0, 1);
  glm::dvec3 up(0, 1, 0);
  switch (view) {
    case View::kFront: back = orbit_direction(0, 12); break;
    case View::kBack: back = orbit_direction(180, 12); break;
    case View::kLeft: back = orbit_direction(-90, 12); break;
    case View::kRight: back = orbit_direction(90, 12); break;
    case View::kThreeQuarter: back = orbit_direction(40, 25); break;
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
  const double ty = std::tan(fov_y_deg * M_PI / 360.0) * kFrameMargin;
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
  const PointRuns runs(points);
  const double span = std::max(glm::length(b.extent()), 1e-9);
  auto centre_axis = [&](const glm::dvec3& axis, double& c_axis) {
    size_t lo_at = 0, hi_at = 0;  // the points last found extreme, whose values open each pass
    auto sum_of_extremes = [&](double c) {
      auto value = [&](size_t i) { return (glm::dot(points[i], axis) - c) / (glm::dot(points[i], fwd) - cf); };
      double lo = 1e300, hi = -1e300;
      const double lo_seen = value(lo_at), hi_seen = value(hi_at);
      // A point's value v = N/D with N = p.axis - c and D = p.f - cf: with D
      // positive on a box, every v in it is below t when N - t D is below
      // zero there (and above t when it is above zero), and N - t D is linear.
      const double d_slack = kSlack * (runs.magnitude() + std::abs(cf));
      auto may_matter = [&](const skel::Bounds& box) {
        if (!(box_max(box, -fwd) + cf < -d_slack)) return true;  // D not clearly positive
        const double t_hi = std::max(hi, hi_seen), t_lo = std::min(lo, lo_seen);
        auto slack = [&](double t) {
          return kSlack * (runs.magnitude() + std::abs(c) + (std::abs(t) + 1) * (runs.magnitude() + std::abs(cf)));
        };
        const bool above = box_max(box, axis - t_hi * fwd) - c + t_hi * cf >= -slack(t_hi);
        const bool below = box_max(box, t_lo * fwd - axis) + c - t_lo * cf >= -slack(t_lo);
        return above || below;
      };
      runs.visit(may_matter, [&](size_t i) {
        const double v = value(i);
        if (v < lo) lo = v, lo_at = i;
        if (hi < v) hi = v, hi_at = i;
      });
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

double fit_orbit_distance(const std::vector<glm::dvec3>& points, const glm::dvec3& centre,
                          const std::vector<glm::dvec3>& backs, const glm::dvec3& up, int width, int height,
                          double fov_y_deg, double nearest) {
  const double ty = std::tan(fov_y_deg * M_PI / 360.0) * kFrameMargin;
  const double tx = ty * double(width) / double(height);
  double dist = nearest;
  if (points.empty()) return dist;
  const PointRuns runs(points);
  const double magnitude = runs.magnitude() + max_abs(centre);
  for (const glm::dvec3& back : backs) {
    const glm::dvec3 fwd = -back;
    const glm::dvec3 right = glm::normalize(glm::cross(fwd, up));
    const glm::dvec3 cam_up = glm::cross(right, fwd);
    // A point d from the centre needs the camera |d.r| / tx - d.f away (and
    // likewise for u): four linear functions of the point, whose largest
    // values over a box bound every need in it.
    const glm::dvec3 needs[4] = {right / tx - fwd, -right / tx - fwd, cam_up / ty - fwd, -cam_up / ty - fwd};
    auto may_matter = [&](const skel::Bounds& box) {
      for (const glm::dvec3& w : needs)
        if (box_max(box, w) - glm::dot(w, centre) >= dist - kSlack * magnitude * (abs_sum(w) + 1)) return true;
      return false;
    };
    runs.visit(may_matter, [&](size_t i) {
      const glm::dvec3 d = points[i] - centre;
      const double z = glm::dot(d, fwd);
      dist = std::max(dist, std::abs(glm::dot(d, right)) / tx - z);
      dist = std::max(dist, std::abs(glm::dot(d, cam_up)) / ty - z);
    });
  }
  return dist;
}

}  // namespace scene
