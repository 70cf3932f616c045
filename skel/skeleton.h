// The flat, validated skeleton everything after the parser works on.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "skel/diagnostic.h"
#include "skel/skel_file.h"

namespace skel {

// The "unlimited" default of a DOF limit in the format.
constexpr double kUnlimited = 100000.0;

// One degree of freedom: whether the joint's type frees it, its limits, and
// the value the file's `pose` writes (before clamping; the value in use is a
// Pose's, skel/pose.h). An inactive DOF is locked at 0.
struct DofState {
  bool active = false;
  double min = -kUnlimited;
  double max = kUnlimited;
  double written = 0;
};

// What is drawn for each joint: its box (turned by `orient`), or a bone to
// each child; kAuto: bones where the file writes no boxmin/boxmax at all
// (and has a bone to draw).
enum class JointShape { kAuto, kBoxes, kBones };

// The order a joint's three rotations compose in, named after the product
// as written left to right: kZYX is R = Rz · Ry · Rx (the .skel format's:
// x turns first, in the joint's own frame), kZXY is R = Rz · Rx · Ry, and so
// on. A BVH joint's CHANNELS line lists its rotations in this order.
enum class RotationOrder : uint8_t { kZYX, kZXY, kYZX, kYXZ, kXZY, kXYZ };

// The axes (0 x, 1 y, 2 z) of `order` left to right: R = R_a[0] · R_a[1] · R_a[2].
std::array<int, 3> rotation_axes(RotationOrder order);

// One joint of the flat skeleton. `parent` < own index, or -1 for a root.
struct Joint {
  std::string name = {};
  bool name_generated = false;
  int parent = -1;
  int depth = 0;
  JointType type = JointType::kBall;
  SourceLoc loc = {};
  glm::dvec3 offset = {0, 0, 0};
  glm::dvec3 box_min = {-0.1, -0.1, -0.1};
  glm::dvec3 box_max = {0.1, 0.1, 0.1};
  glm::dmat3 orient = glm::dmat3(1.0);  // a rotation of the box about the pivot (identity if not written)
  std::array<DofState, kDofCount> dofs = {};
  RotationOrder rotation_order = RotationOrder::kZYX;  // a .skel joint's is always kZYX
  // Per axis: the translation DOF is the joint's position in its parent's
  // frame, replacing the offset (a BVH position channel), rather than
  // added to it. The offset still says where the joint rests (and its bone).
  std::array<bool, 3> offset_replaced = {false, false, false};
  // A BVH End Site: the point a leaf's bone reaches, in the joint's frame.
  std::optional<glm::dvec3> end_site = {};
};

// Joints stored parent-before-child, in file order; a file with several
// top-level joints is a forest with several roots.
struct Skeleton {
  std::string source = {};
  uint64_t source_hash = 0;  // FNV-1a 64 of the file's bytes as loaded (0 if not from a file)
  std::vector<Joint> joints = {};
  JointShape shape = JointShape::kBoxes;  // never kAuto: build_skeleton decides it from the file
};

// Turns a parse tree into a skeleton: defaults filled in, names generated
// where missing, box corners and limits given the wrong way round swapped
// (with a warning), DOFs activated per joint type, the pose kept as written
// (rest_pose clamps it), an `orient` that is not a rotation warned and left
// out; `shape` is kBones if no joint writes boxmin or boxmax and some child
// has a non-zero offset, else kBoxes.
// Only fails (error in `diag`) if the tree has no joint.
std::optional<Skeleton> build_skeleton(const SkelFile& file, Diagnostics& diag);

// Options of load_skeleton.
struct LoadOptions {
  bool strict = false;  // warnings become errors
  JointShape shape = JointShape::kAuto;  // what to draw; kAuto keeps build_skeleton's choice
};

// Parses and builds a .skel file; on failure `diag` holds the error(s).
std::optional<Skeleton> load_skeleton(const std::string& path, const LoadOptions& options, Diagnostics& diag);

// Checks the structural invariants (parent before child, finite numbers,
// min <= max); returns a message for the first broken one, empty if valid.
// A pose is checked against it by validate(skeleton, pose) (skel/pose.h).
std::string validate(const Skeleton& skeleton);

// The limbs: chains of joints between branch points. For each joint, the
// index of the first joint of its limb (a root, or a child of a joint with
// several children). Needs parents before children, as loaded.
std::vector<int> limb_starts(const Skeleton& skeleton);

}  // namespace skel
