// A BVH file made a skeleton and its motion: channels as DOFs, per-joint rotation orders, units and up axis.
#include "skel/bvh_import.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "skel/parser_support.h"

namespace skel {
namespace {

constexpr double kRadiansPerDegree = 3.14159265358979323846 / 180.0;

// Where a file axis goes in the skeleton's frame, and with which sign.
struct AxisMap {
  int axis = 0;
  double sign = 1;
};

AxisMap map_axis(int file_axis, UpAxis up) {
  if (up == UpAxis::kY) return {file_axis, 1.0};
  // Z up to Y up: (x, y, z) -> (x, z, -y).
  static constexpr AxisMap kZUp[3] = {{0, 1.0}, {2, -1.0}, {1, 1.0}};
  return kZUp[file_axis];
}

glm::dvec3 map_point(const glm::dvec3& p, const BvhImport& import) {
  glm::dvec3 out(0.0);
  for (int a = 0; a < 3; ++a) {
    const AxisMap m = map_axis(a, import.up);
    out[m.axis] = m.sign * import.scale * p[a];
  }
  return out;
}

bool is_rotation(BvhChannel c) { return c >= BvhChannel::kXrotation; }
int channel_axis(BvhChannel c) { return int(c) % 3; }

// The rotation order whose axes, left to right, begin with `listed` (the
// rest follow in any order: their DOFs are locked at 0).
RotationOrder order_of(const std::vector<int>& listed) {
  std::array<int, 3> axes{};
  size_t n = 0;
  for (int a : listed) axes[n++] = a;
  for (int a = 2; a >= 0 && n < 3; --a)
    if (std::find(listed.begin(), listed.end(), a) == listed.end()) axes[n++] = a;
  for (RotationOrder o : {RotationOrder::kZYX, RotationOrder::kZXY, RotationOrder::kYZX, RotationOrder::kYXZ,
                          RotationOrder::kXZY, RotationOrder::kXYZ})
    if (rotation_axes(o) == axes) return o;
  return RotationOrder::kZYX;
}

}  // namespace

MotionCapture build_motion_capture(const BvhFile& file, const BvhImport& import) {
  MotionCapture out;
  Skeleton& skel = out.skeleton;
  skel.source = file.path;
  skel.source_hash = file.source_hash;
  skel.joints.reserve(file.joints.size());
  SampledMotion motion;
  motion.frame_time = file.frame_time;
  motion.frame_count = file.frame_count;
  // Each channel's DOF and the factor from the file's number to its value.
  std::vector<double> factors;
  bool any_bone = false;
  for (size_t i = 0; i < file.joints.size(); ++i) {
    const BvhJoint& node = file.joints[i];
    Joint j;
    j.name = node.name;
    j.loc = node.loc;
    j.parent = node.parent;
    j.depth = node.parent < 0 ? 0 : skel.joints[size_t(node.parent)].depth + 1;
    j.offset = map_point(node.offset, import);
    if (node.end_site) j.end_site = map_point(*node.end_site, import);
    any_bone |= (node.parent >= 0 && j.offset != glm::dvec3(0.0)) || (j.end_site && *j.end_site != glm::dvec3(0.0));
    std::vector<int> rotation_axes_listed;
    int rotations = 0, positions = 0;
    for (BvhChannel c : node.channels) {
      const AxisMap m = map_axis(channel_axis(c), import.up);
      const Dof dof = Dof((is_rotation(c) ? kRotX : kTransX) + m.axis);
      DofState& d = j.dofs[size_t(dof)];
      d.active = true;
      d.min = -std::numeric_limits<double>::infinity();
      d.max = std::numeric_limits<double>::infinity();
      motion.targets.push_back({int(i), dof});
      factors.push_back(m.sign * (is_rotation(c) ? kRadiansPerDegree : import.scale));
      if (is_rotation(c)) {
        rotation_axes_listed.push_back(m.axis);
        ++rotations;
      } else {
        j.offset_replaced[size_t(m.axis)] = true;
        ++positions;
      }
    }
    j.rotation_order = order_of(rotation_axes_listed);
    j.type = positions ? JointType::kFree
             : rotations == 3 ? JointType::kBall
             : rotations ? JointType::kHinge
                         : JointType::kFixed;
    skel.joints.push_back(std::move(j));
  }
  skel.shape = any_bone ? JointShape::kBones : JointShape::kBoxes;
  const size_t n = motion.targets.size();
  motion.values.resize(file.values.size());
  for (size_t v = 0; v < file.values.size(); ++v) motion.values[v] = file.values[v] * factors[v % n];
  if (n == 0) motion.frame_count = 0;
  Animation& anim = out.animation;
  anim.path = file.path;
  anim.source_hash = file.source_hash;
  anim.range_start = 0;
  anim.range_end = motion.frame_count > 1 ? double(motion.frame_count - 1) * motion.frame_time : 0.0;
  anim.sampled = std::move(motion);
  return out;
}

std::optional<MotionCapture> load_motion_capture(const std::string& path, const LoadOptions& options,
                                                 const BvhImport& import, Diagnostics& diag) {
  std::optional<BvhFile> file = load_text_file(path, options.strict, diag, parse_bvh);
  if (!file) return std::nullopt;
  MotionCapture capture = build_motion_capture(*file, import);
  if (options.shape != JointShape::kAuto) capture.skeleton.shape = options.shape;
  return capture;
}

bool is_bvh_path(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".bvh";
}

}  // namespace skel
