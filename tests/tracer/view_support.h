// Checks of what a ViewSession shows, written out independently of the camera code, for the view's tests.
#ifndef SKELRAY_TESTS_TRACER_VIEW_SUPPORT_H_
#define SKELRAY_TESTS_TRACER_VIEW_SUPPORT_H_

#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "scene/camera.h"
#include "skel/forward_kinematics.h"
#include "tracer/view/viewer.h"

namespace view_support {

// The pixel where a world point is seen, by the pinhole model written out
// here (not the camera code's).
inline glm::dvec2 project(const scene::Camera& c, int w, int h, const glm::dvec3& p) {
  const glm::dvec3 fwd = glm::normalize(c.look_at - c.position);
  const glm::dvec3 right = glm::normalize(glm::cross(fwd, c.up));
  const glm::dvec3 up = glm::cross(right, fwd);
  const glm::dvec3 d = p - c.position;
  const double t = std::tan(c.fov_y_deg * M_PI / 360.0);
  const double z = glm::dot(d, fwd);
  const double sx = glm::dot(d, right) / (z * t * double(w) / h), sy = glm::dot(d, up) / (z * t);
  return {(sx + 1) * 0.5 * w, (1 - sy) * 0.5 * h};
}

// Every box corner of the session's skeleton, as posed, is in front of its
// camera and inside a w×h frame.
inline void expect_every_corner_in_view(const tracer::ViewSession& s, int w, int h) {
  const scene::Camera& c = s.camera();
  for (const glm::dvec3& p : skel::all_box_corners(s.skeleton(), skel::world_from_joints(s.skeleton(), s.pose()))) {
    const glm::dvec3 fwd = glm::normalize(c.look_at - c.position);
    ASSERT_GT(glm::dot(p - c.position, fwd), 0);
    const glm::dvec2 px = project(c, w, h, p);
    EXPECT_TRUE(px.x >= 0 && px.x <= w && px.y >= 0 && px.y <= h) << px.x << "," << px.y;
  }
}

}  // namespace view_support

#endif  // SKELRAY_TESTS_TRACER_VIEW_SUPPORT_H_
