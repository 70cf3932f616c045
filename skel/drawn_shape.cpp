#include "skel/drawn_shape.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace skel {

bool parse_joint_shape(const std::string& text, JointShape& out) {
  for (JointShape s : {JointShape::kAuto, JointShape::kBoxes, JointShape::kBones}) {
    if (text != joint_shape_name(s)) continue;
    out = s;
    return true;
  }
  return false;
}

const char* joint_shape_name(JointShape shape) {
  switch (shape) {
    case JointShape::kBoxes: return "boxes";
    case JointShape::kBones: return "bones";
    case JointShape::kAuto: break;
  }
  return "auto";
}

BoxPiece joint_box(const Joint& joint) { return {joint.box_min, joint.box_max, joint.orient}; }

glm::dmat3 rotation_from_y(const glm::dvec3& d) {
  // Half a turn about x maps y to -y: a direction below the horizon is
  // turned from its mirror above it, where 1 + c stays far from 0.
  const glm::dmat3 half_turn_x(glm::dvec3(1, 0, 0), glm::dvec3(0, -1, 0), glm::dvec3(0, 0, -1));
  if (d.y < 0) return half_turn_x * rotation_from_y(half_turn_x * d);
  // Rodrigues with axis y × d (unnormalised, |v| = sin): R = I + [v]x + [v]x² / (1 + c).
  const double c = d.y;
  const glm::dvec3 v(d.z, 0.0, -d.x);
  glm::dmat3 k(0.0);  // k[column][row]
  k[1][0] = -v.z;
  k[2][0] = v.y;
  k[0][1] = v.z;
  k[2][1] = -v.x;
  k[0][2] = -v.y;
  k[1][2] = v.x;
  return glm::dmat3(1.0) + k + (k * k) * (1.0 / (1.0 + c));
}

std::array<glm::dvec3, 8> piece_corners_world(const BoxPiece& p, const glm::dmat4& w) {
  std::array<glm::dvec3, 8> out;
  for (int k = 0; k < 8; ++k) {
    const glm::dvec3 c((k & 1) ? p.box_max.x : p.box_min.x, (k & 2) ? p.box_max.y : p.box_min.y,
                       (k & 4) ? p.box_max.z : p.box_min.z);
    out[size_t(k)] = glm::dvec3(w * glm::dvec4(p.orient * c, 1.0));
  }
  return out;
}

DrawnShape::DrawnShape(const Skeleton& skeleton) : skeleton_(&skeleton) {
  if (!bones()) return;
  const std::vector<Joint>& joints = skeleton.joints;
  const size_t n = joints.size();
  // Count each joint's pieces (its bones, or its tip), then lay them out
  // joint after joint, children in file order.
  std::vector<size_t> children(n, 0), bones_of(n, 0);
  double length_sum = 0;
  size_t length_count = 0;
  for (size_t c = 0; c < n; ++c) {
    if (joints[c].parent < 0) continue;
    ++children[size_t(joints[c].parent)];
    const double length = glm::length(joints[c].offset);
    if (length > 0) {
      ++bones_of[size_t(joints[c].parent)];
      length_sum += length;
      ++length_count;
    }
  }
  // A BVH End Site is a bone of its joint too (a .skel joint has none).
  auto end_length = [&](size_t j) { return joints[j].end_site ? glm::length(*joints[j].end_site) : 0.0; };
  for (size_t j = 0; j < n; ++j) {
    if (const double length = end_length(j); length > 0) {
      ++bones_of[j];
      length_sum += length;
      ++length_count;
    }
  }
  const double mean_length = length_count ? length_sum / double(length_count) : 0.0;
  first_.assign(n + 1, 0);
  for (size_t j = 0; j < n; ++j) first_[j + 1] = first_[j] + (children[j] || bones_of[j] ? bones_of[j] : 1);
  pieces_.resize(first_[n]);
  joint_.resize(first_[n]);
  std::vector<size_t> next(first_.begin(), first_.end() - 1);
  auto bone = [&](const glm::dvec3& to, double length) {
    const double h = kBoneHalfWidth * std::min(length, kMaxSizingLength * mean_length);
    return BoxPiece{{-h, 0.0, -h}, {h, length, h}, rotation_from_y(to / length)};
  };
  for (size_t j = 0; j < n; ++j) {
    if (children[j] || bones_of[j]) continue;
    const double length = glm::length(joints[j].offset);
    const double h = kTipHalfSize * (length > 0 ? std::min(length, kMaxSizingLength * mean_length) : mean_length);
    BoxPiece tip = h > 0 ? BoxPiece{glm::dvec3(-h), glm::dvec3(h), glm::dmat3(1.0)}
                         : BoxPiece{joints[j].box_min, joints[j].box_max, glm::dmat3(1.0)};
    pieces_[next[j]] = tip;
    joint_[next[j]++] = int(j);
  }
  for (size_t c = 0; c < n; ++c) {
    const int p = joints[c].parent;
    const double length = glm::length(joints[c].offset);
    if (p < 0 || !(length > 0)) continue;
    pieces_[next[size_t(p)]] = bone(joints[c].offset, length);
    joint_[next[size_t(p)]++] = p;
  }
  for (size_t j = 0; j < n; ++j) {
    if (const double length = end_length(j); length > 0) {
      pieces_[next[j]] = bone(*joints[j].end_site, length);
      joint_[next[j]++] = int(j);
    }
  }
}

}  // namespace skel
