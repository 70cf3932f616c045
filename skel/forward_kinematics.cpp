#include "skel/forward_kinematics.h"

#include <cmath>

#include "skel/drawn_shape.h"

namespace skel {

glm::dmat4 local_from_joint(const Joint& j) {
  const double cx = std::cos(j.dofs[kRotX].value), sx = std::sin(j.dofs[kRotX].value);
  const double cy = std::cos(j.dofs[kRotY].value), sy = std::sin(j.dofs[kRotY].value);
  const double cz = std::cos(j.dofs[kRotZ].value), sz = std::sin(j.dofs[kRotZ].value);
  // R = Rz · Ry · Rx written out; glm is column-major: m[col][row].
  glm::dmat4 m(1.0);
  m[0][0] = cz * cy;
  m[0][1] = sz * cy;
  m[0][2] = -sy;
  m[1][0] = cz * sy * sx - sz * cx;
  m[1][1] = sz * sy * sx + cz * cx;
  m[1][2] = cy * sx;
  m[2][0] = cz * sy * cx + sz * sx;
  m[2][1] = sz * sy * cx - cz * sx;
  m[2][2] = cy * cx;
  m[3][0] = j.offset.x + j.dofs[kTransX].value;
  m[3][1] = j.offset.y + j.dofs[kTransY].value;
  m[3][2] = j.offset.z + j.dofs[kTransZ].value;
  return m;
}

std::vector<glm::dmat4> world_from_joints(const Skeleton& skeleton) {
  std::vector<glm::dmat4> world(skeleton.joints.size());
  for (size_t i = 0; i < skeleton.joints.size(); ++i) {
    const Joint& j = skeleton.joints[i];
    const glm::dmat4 local = local_from_joint(j);
    world[i] = j.parent < 0 ? local : world[j.parent] * local;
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
