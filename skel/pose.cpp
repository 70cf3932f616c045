// The rest pose of a skeleton, DOF edits clamped into its limits, and a pose's check against it.
#include "skel/pose.h"

#include <algorithm>
#include <cmath>

namespace skel {
namespace {

// The value a DOF takes when `value` is asked of it: the one rule every
// pose follows, whether the value comes from the file, an animation or an edit.
double clamp_dof(const DofState& d, double value) { return d.active ? std::clamp(value, d.min, d.max) : 0.0; }

}  // namespace

Pose written_pose(const Skeleton& skeleton) {
  Pose pose;
  if (!skeleton.joints.empty()) pose.root_offset = skeleton.joints[0].offset;
  pose.dofs.resize(skeleton.joints.size());
  for (size_t i = 0; i < skeleton.joints.size(); ++i)
    for (int d = 0; d < kDofCount; ++d) pose.dofs[i][size_t(d)] = skeleton.joints[i].dofs[size_t(d)].written;
  return pose;
}

void clamp_pose(const Skeleton& skeleton, Pose& pose) {
  for (size_t i = 0; i < skeleton.joints.size(); ++i)
    for (int d = 0; d < kDofCount; ++d)
      pose.dofs[i][size_t(d)] = clamp_dof(skeleton.joints[i].dofs[size_t(d)], pose.dofs[i][size_t(d)]);
}

Pose rest_pose(const Skeleton& skeleton) {
  Pose pose = written_pose(skeleton);
  clamp_pose(skeleton, pose);
  return pose;
}

void set_dof(Pose& pose, const Skeleton& skeleton, int joint, Dof dof, double value) {
  pose.dofs[size_t(joint)][dof] = clamp_dof(skeleton.joints[size_t(joint)].dofs[dof], value);
}

std::string validate(const Skeleton& skeleton, const Pose& pose) {
  if (pose.dofs.size() != skeleton.joints.size())
    return "the pose has " + std::to_string(pose.dofs.size()) + " joints, the skeleton " +
           std::to_string(skeleton.joints.size());
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(pose.root_offset[a])) return "the pose's root offset is not finite";
  for (size_t i = 0; i < skeleton.joints.size(); ++i) {
    for (int k = 0; k < kDofCount; ++k) {
      const DofState& d = skeleton.joints[i].dofs[size_t(k)];
      const double v = pose.dofs[i][size_t(k)];
      if (!std::isfinite(v)) return "joint " + std::to_string(i) + " has a non-finite DOF";
      if (!d.active && v != 0) return "joint " + std::to_string(i) + " has an inactive DOF off zero";
      if (d.active && (v < d.min || v > d.max)) return "joint " + std::to_string(i) + " has a DOF outside its limits";
    }
  }
  return {};
}

}  // namespace skel
