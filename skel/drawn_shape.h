// What is drawn for each joint: a few oriented boxes ("pieces") in its frame.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "skel/skeleton.h"

namespace skel {

// One drawn box: [box_min, box_max] in the joint's space turned by `orient`
// about the pivot, so its world corners are W · orient · corner.
struct BoxPiece {
  glm::dvec3 box_min = {-0.1, -0.1, -0.1};
  glm::dvec3 box_max = {0.1, 0.1, 0.1};
  glm::dmat3 orient = glm::dmat3(1.0);
};

// A bone's half-thickness, as a fraction of its length.
constexpr double kBoneHalfWidth = 0.05;
// Half the side of the cube a joint without children draws in bones mode,
// as a fraction of its own offset's length.
constexpr double kTipHalfSize = 0.1;
// Both sizes follow a length of at most this many mean bone lengths, so
// that a few very long bones (wings, a root far from the origin) do not
// turn into beams and boulders beside the rest.
constexpr double kMaxSizingLength = 2.0;

// The "boxes" / "bones" / "auto" of the command line; false if none of them.
bool parse_joint_shape(const std::string& text, JointShape& out);
// Its name as parse_joint_shape reads it.
const char* joint_shape_name(JointShape shape);

// Joint `joint`'s box as the file writes it, turned by its orient.
BoxPiece joint_box(const Joint& joint);

// A rotation taking +y to the unit vector `dir`: the shortest turn for a
// `dir` at or above the horizon, else half a turn about x after the shortest
// turn to its mirror image (stable near -y).
glm::dmat3 rotation_from_y(const glm::dvec3& dir);

// The world corners of a piece on a joint with world matrix `world_from_joint`,
// corner k having x from box_max if bit 0 of k is set, y if bit 1, z if bit 2.
std::array<glm::dvec3, 8> piece_corners_world(const BoxPiece& piece, const glm::dmat4& world_from_joint);

// The pieces of every joint of a skeleton, for its `shape`. Boxes: one piece
// per joint, its box turned by its orient (nothing is stored). Bones: for
// each child with a non-zero offset, a box from the pivot to the child's
// pivot, its local y along the offset, kBoneHalfWidth · length thick on
// each side, and one to a BVH End Site (after the children's); a joint
// without children or End Site a cube of half side kTipHalfSize ·
// its offset's length (or of the mean bone length, if its offset is zero);
// both lengths at most kMaxSizingLength mean bone lengths.
// Keeps a reference to the skeleton, which must outlive it and keep its joints.
class DrawnShape {
 public:
  explicit DrawnShape(const Skeleton& skeleton);

  JointShape shape() const { return skeleton_->shape; }
  size_t piece_count() const { return bones() ? pieces_.size() : skeleton_->joints.size(); }
  // Joint j's pieces are first_piece(j) .. first_piece(j + 1) - 1.
  size_t first_piece(size_t joint) const { return bones() ? first_[joint] : joint; }
  size_t joint_of(size_t piece) const { return bones() ? size_t(joint_[piece]) : piece; }
  BoxPiece piece(size_t i) const { return bones() ? pieces_[i] : joint_box(skeleton_->joints[i]); }

 private:
  bool bones() const { return skeleton_->shape == JointShape::kBones; }
  const Skeleton* skeleton_;
  std::vector<size_t> first_ = {};  // bones only, joint count + 1 entries
  std::vector<BoxPiece> pieces_ = {};
  std::vector<int> joint_ = {};
};

}  // namespace skel
