// Forward kinematics: joint-local and world matrices of a skeleton in a pose.
#pragma once

#include <array>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "skel/pose.h"
#include "skel/skeleton.h"

namespace skel {

// Joint `joint`'s local matrix in `pose`, column vectors:
// L = T(offset + t) · Rz(z) · Ry(y) · Rx(x), with the pose's DOF values and
// the joint's offset (the pose's root_offset for joint 0); the rotations
// compose in the joint's rotation_order (kZYX as here for every .skel
// joint), and on an axis whose offset_replaced is set t replaces the offset. `pose` must fit
// `skeleton` (one entry per joint) and `joint` be one of its joints.
glm::dmat4 local_from_joint(const Skeleton& skeleton, const Pose& pose, size_t joint);

// World matrices of every joint in `pose`, W = W_parent · L, in one forward
// pass over the parent-before-child order (no recursion). `pose` must have
// one entry per joint.
std::vector<glm::dmat4> world_from_joints(const Skeleton& skeleton, const Pose& pose);

// The eight world-space corners of a joint's box turned by its orient
// (W · orient · corner), corner k having x from box_max if bit 0 of k is
// set, y if bit 1, z if bit 2. What is drawn may differ: see DrawnShape.
std::array<glm::dvec3, 8> box_corners_world(const Joint& joint, const glm::dmat4& world_from_joint);

// An axis-aligned box; empty when min > max.
struct Bounds {
  glm::dvec3 min = {1e300, 1e300, 1e300};
  glm::dvec3 max = {-1e300, -1e300, -1e300};

  bool empty() const { return min.x > max.x; }
  void extend(const glm::dvec3& p);
  glm::dvec3 center() const { return (min + max) * 0.5; }
  glm::dvec3 extent() const { return max - min; }
};

// The eight world-space corners of every drawn piece (skel/drawn_shape.h),
// joint by joint: the boxes, or the bones.
std::vector<glm::dvec3> all_box_corners(const Skeleton& skeleton, const std::vector<glm::dmat4>& world);

// Bounds of what is drawn of a posed skeleton (every piece's corners).
Bounds skeleton_bounds(const Skeleton& skeleton, const std::vector<glm::dmat4>& world);

}  // namespace skel
