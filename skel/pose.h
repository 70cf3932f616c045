// A pose: the values of every joint's DOFs, held beside an immutable skeleton.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "skel/skel_file.h"
#include "skel/skeleton.h"

namespace skel {

// What moves a skeleton: per joint its six DOF values (radians, lengths, in
// Dof order), and the first root's offset, which an animation's channels 0-2
// replace. The skeleton it belongs to never changes; FK takes both
// (world_from_joints). A pose from the functions below has one entry per
// joint, every active DOF inside its limits and every inactive one at 0.
struct Pose {
  glm::dvec3 root_offset = {0, 0, 0};
  std::vector<std::array<double, kDofCount>> dofs = {};

  bool operator==(const Pose&) const = default;
};

// The pose as the file writes it, before clamping: each DOF's `written`
// value (an inactive one too), and joint 0's offset. Only `skelray info`
// needs it, to say what was clamped; everything else starts from rest_pose.
Pose written_pose(const Skeleton& skeleton);

// Clamps every DOF of `pose` into its limits and sets the inactive ones to
// 0. `pose` must have one entry per joint.
void clamp_pose(const Skeleton& skeleton, Pose& pose);

// The pose the file gives: written_pose clamped.
Pose rest_pose(const Skeleton& skeleton);

// Sets DOF `dof` of joint `joint` to `value` clamped into its limits (an
// inactive DOF stays locked at 0). `joint` must be a joint of `skeleton`.
void set_dof(Pose& pose, const Skeleton& skeleton, int joint, Dof dof, double value);

// Checks that `pose` fits `skeleton`: one entry per joint, finite numbers,
// active DOFs inside their limits, inactive ones at 0. Returns a message for
// the first broken rule, empty if it fits.
std::string validate(const Skeleton& skeleton, const Pose& pose);

}  // namespace skel
