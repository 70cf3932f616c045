#include "skel/forward_kinematics.h"

#include <cmath>

#include "skel/drawn_shape.h"

namespace skel {

namespace {

// The rotation about axis `axis` (0 x, 1 y, 2 z) by `angle`, in a 4x4.
glm::dmat4 axis_rotation(int axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  const int a = (axis + 1) % 3, b = (axis + 2) % 3;  // the plane it turns: a toward b
  glm::dmat4 m(1.0);  // m[col][row]
  m[a][a] = c;
  m[a][b] = s;
  m[b][a] = -s;
  m[b][b] = c;
  return m;
}

}  // namespace

glm::dmat4 local_from_joint(const Skeleton& skeleton, const Pose& pose, size_t joint) {
  const std::array<double, kDofCount>& v = pose.dofs[joint];
  const Joint& j = skeleton.joints[joint];
  // Joints are stored parent-before-child, so joint 0 is the first root:
  // the one whose offset an animation moves.
  const glm::dvec3& offset = joint == 0 ? pose.root_offset : j.offset;
  glm::dmat4 m(1.0);
  if (j.rotation_order == RotationOrder::kZYX) {
    const double cx = std::cos(v[kRotX]), sx = std::sin(v[kRotX]);
    const double cy = std::cos(v[kRotY]), sy = std::sin(v[kRotY]);
    const double cz = std::cos(v[kRotZ]), sz = std::sin(v[kRotZ]);
    // R = Rz · Ry · Rx written out; glm is column-major: m[col][row].
    m[0][0] = cz * cy;
    m[0][1] = sz * cy;
    m[0][2] = -sy;
    m[1][0] = cz * sy * sx - sz * cx;
    m[1][1] = sz * sy * sx + cz * cx;
    m[1][2] = cy * sx;
    m[2][0] = cz * sy * cx + sz * sx;
    m[2][1] = sz * sy * cx - cz * sx;
    m[2][2] = cy * cx;
  } else {
    const std::array<int, 3> axes = rotation_axes(j.rotation_order);
    m = axis_rotation(axes[0], v[size_t(kRotX + axes[0])]) * axis_rotation(axes[1], v[size_t(kRotX + axes[1])]) *
        axis_rotation(axes[2], v[size_t(kRotX + axes[2])]);
  }
  for (int a = 0; a < 3; ++a) m[3][a] = (j.offset_replaced[size_t(a)] ? 0.0 : offset[a]) + v[size_t(kTransX + a)];
  return m;
}

std::vector<glm::dmat4> world_from_joints(const Skeleton& skeleton, const Pose& pose) {
  std::vector<glm::dmat4> world(skeleton.joints.size());
  for (size_t i = 0; i < skeleton.joints.size(); ++i) {
    const int parent = skeleton.joints[i].parent;
    const glm::dmat4 local = local_from_joint(skeleton, pose, i);
    world[i] = parent < 0 ? local : world[size_t(parent)] * local;
  }
  return world;
}

std::array<glm::dvec3, 8> box_corners_world(const Joint& joint, const glm::dmat4& w) {
  return piece_corners_world(joint_box(joint), w);
}

void Bounds::extend(const glm::dvec3& p) {
  min = glm::min(min, p);
  max = glm::max(max, p);
}

std::vector<glm::dvec3> all_box_corners(const Skeleton& skeleton, const std::vector<glm::dmat4>& world) {
  const DrawnShape shape(skeleton);
  std::vector<glm::dvec3> out;
  out.reserve(shape.piece_count() * 8);
  for (size_t i = 0; i < shape.piece_count(); ++i) {
    for (const glm::dvec3& c : piece_corners_world(shape.piece(i), world[shape.joint_of(i)])) out.push_back(c);
  }
  return out;
}

Bounds skeleton_bounds(const Skeleton& skeleton, const std::vector<glm::dmat4>& world) {
  const DrawnShape shape(skeleton);
  Bounds b;
  for (size_t i = 0; i < shape.piece_count(); ++i) {
    for (const glm::dvec3& c : piece_corners_world(shape.piece(i), world[shape.joint_of(i)])) b.extend(c);
  }
  return b;
}

}  // namespace skel
