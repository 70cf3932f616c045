#include "skel/skeleton.h"

#include <algorithm>
#include <cmath>

#include "skel/skel_parser.h"

namespace skel {
namespace {

constexpr const char* kAxis = "xyz";

// Which DOFs a joint of this type moves, given its activateDOF lines.
std::array<bool, kDofCount> active_dofs(const JointNode& node, const std::string& path, Diagnostics& diag) {
  std::array<bool, kDofCount> on{};
  auto any_of = [&](int first, int last) {
    bool any = false;
    for (const ActivatedDof& a : node.activated) any |= (a.dof >= first && a.dof <= last);
    return any;
  };
  auto activate = [&](int first, int last) {
    for (const ActivatedDof& a : node.activated) {
      if (a.dof >= first && a.dof <= last) {
        on[a.dof] = true;
      } else {
        diag.warn(path, a.loc, std::string("activateDOF of a ") + (a.dof < kTransX ? "rotation" : "translation") +
                                   " has no effect on a " + joint_type_keyword(node.type));
      }
    }
  };
  switch (node.type) {
    case JointType::kBall:
      on[kRotX] = on[kRotY] = on[kRotZ] = true;
      break;
    case JointType::kFree:
      on.fill(true);
      break;
    case JointType::kHinge:
      activate(kRotX, kRotZ);
      if (!any_of(kRotX, kRotZ)) on[kRotX] = true;  // a hinge turns about x by default
      break;
    case JointType::kPrismatic:
      activate(kTransX, kTransZ);
      if (!any_of(kTransX, kTransZ)) on[kTransX] = true;  // and a slider slides along x
      break;
    case JointType::kFixed:
      activate(kDofCount, kDofCount);
      break;
  }
  return on;
}

glm::dvec3 to_vec(const Vec3Field& f, glm::dvec3 fallback) {
  return f.given ? glm::dvec3(f.value[0], f.value[1], f.value[2]) : fallback;
}

// Why the matrix `m` is not a rotation (columns orthonormal to 1e-3 and a
// positive determinant), or "" if it is one.
std::string not_a_rotation(const glm::dmat3& m) {
  constexpr double kTolerance = 1e-3;
  for (int a = 0; a < 3; ++a) {
    for (int b = a; b < 3; ++b) {
      const double dot = m[a].x * m[b].x + m[a].y * m[b].y + m[a].z * m[b].z;
      if (std::abs(dot - (a == b ? 1.0 : 0.0)) > kTolerance) {
        return a == b ? "column " + std::to_string(a + 1) + " has length " + std::to_string(std::sqrt(dot)) + ", not 1"
                      : "columns " + std::to_string(a + 1) + " and " + std::to_string(b + 1) +
                            " are not perpendicular (dot product " + std::to_string(dot) + ")";
      }
    }
  }
  const double det = m[0].x * (m[1].y * m[2].z - m[2].y * m[1].z) - m[1].x * (m[0].y * m[2].z - m[2].y * m[0].z) +
                     m[2].x * (m[0].y * m[1].z - m[1].y * m[0].z);
  if (det < 0) return "it is a reflection (determinant " + std::to_string(det) + ")";
  return {};
}

}  // namespace

std::array<int, 3> rotation_axes(RotationOrder order) {
  switch (order) {
    case RotationOrder::kZYX: return {2, 1, 0};
    case RotationOrder::kZXY: return {2, 0, 1};
    case RotationOrder::kYZX: return {1, 2, 0};
    case RotationOrder::kYXZ: return {1, 0, 2};
    case RotationOrder::kXZY: return {0, 2, 1};
    case RotationOrder::kXYZ: return {0, 1, 2};
  }
  return {2, 1, 0};
}

std::optional<Skeleton> build_skeleton(const SkelFile& file, Diagnostics& diag) {
  if (file.joints.empty()) {
    diag.error(file.path, kWholeFile, "expected at least one joint, found none");
    return std::nullopt;
  }
  Skeleton skel;
  skel.source = file.path;
  skel.source_hash = file.source_hash;
  skel.joints.reserve(file.joints.size());
  bool any_box = false, any_bone = false;
  for (size_t i = 0; i < file.joints.size(); ++i) {
    const JointNode& node = file.joints[i];
    Joint j;
    j.type = node.type;
    j.loc = node.loc;
    j.parent = node.parent;
    j.depth = node.parent < 0 ? 0 : skel.joints[node.parent].depth + 1;
    j.name = node.name;
    if (j.name.empty()) {
      j.name = std::string(joint_type_keyword(node.type)) + "_" + std::to_string(i);
      j.name_generated = true;
    }
    j.offset = to_vec(node.offset, j.offset);
    j.box_min = to_vec(node.boxmin, j.box_min);
    j.box_max = to_vec(node.boxmax, j.box_max);
    for (int a = 0; a < 3; ++a) {
      if (j.box_min[a] > j.box_max[a]) {
        const SourceLoc loc = node.boxmax.given ? node.boxmax.loc : node.boxmin.loc;
        diag.warn(file.path, loc, std::string("box of joint '") + j.name + "' has boxmin." + kAxis[a] + " = " +
                                      std::to_string(j.box_min[a]) + " above boxmax." + kAxis[a] + " = " +
                                      std::to_string(j.box_max[a]) + "; using the box between them");
        std::swap(j.box_min[a], j.box_max[a]);
      }
    }
    if (node.orient.given) {
      glm::dmat3 m;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m[c][r] = node.orient.rows[size_t(3 * r + c)];  // written row by row
      if (std::string why = not_a_rotation(m); !why.empty()) {
        diag.warn(file.path, node.orient.loc,
                  "orient of joint '" + j.name + "' is not a rotation: " + why + "; drawing the box unturned");
      } else {
        j.orient = m;
      }
    }
    any_box |= node.boxmin.given || node.boxmax.given;
    any_bone |= node.parent >= 0 && j.offset != glm::dvec3(0.0);
    const std::array<bool, kDofCount> active = active_dofs(node, file.path, diag);
    for (int d = 0; d < kDofCount; ++d) {
      DofState& s = j.dofs[d];
      s.active = active[d];
      const RangeField& lim = node.limits[d];
      if (lim.given) {
        s.min = std::min(lim.first, lim.second);
        s.max = std::max(lim.first, lim.second);
        if (lim.first > lim.second) {
          diag.warn(file.path, lim.loc, "limit written max first (" + std::to_string(lim.first) + " " +
                                            std::to_string(lim.second) + "); using the interval between them");
        }
        if (!s.active) {
          diag.warn(file.path, lim.loc, "limit of a DOF that a " + std::string(joint_type_keyword(node.type)) +
                                            " does not have; ignored");
        }
      }
    }
    // `pose` drives rotations, except on a slider where it is a translation;
    // a free joint's translations start at 0 (animation drives them).
    const int pose_base = node.type == JointType::kPrismatic ? kTransX : kRotX;
    for (int a = 0; a < 3; ++a) j.dofs[size_t(pose_base + a)].written = node.pose.value[a];
    skel.joints.push_back(std::move(j));
  }
  // Bones need a file without boxes and a child off its parent's pivot:
  // with every offset zero there would be no bone to draw.
  skel.shape = !any_box && any_bone ? JointShape::kBones : JointShape::kBoxes;
  // The builder's own guarantee, checked once for everything downstream.
  if (std::string why = validate(skel); !why.empty()) {
    diag.error(file.path, kWholeFile, "internal: built an invalid skeleton: " + why);
    return std::nullopt;
  }
  return skel;
}

std::optional<Skeleton> load_skeleton(const std::string& path, const LoadOptions& options, Diagnostics& diag) {
  std::optional<SkelFile> file = parse_skel_file(path, diag);
  std::optional<Skeleton> skel;
  if (file) skel = build_skeleton(*file, diag);
  if (options.strict && !diag.warnings.empty()) diag.promote_warnings();
  if (!diag.ok()) return std::nullopt;
  if (options.shape != JointShape::kAuto) skel->shape = options.shape;
  return skel;
}

std::vector<int> limb_starts(const Skeleton& skeleton) {
  const size_t n = skeleton.joints.size();
  std::vector<int> children(n, 0);
  for (const Joint& j : skeleton.joints)
    if (j.parent >= 0) ++children[size_t(j.parent)];
  std::vector<int> start(n);
  for (size_t i = 0; i < n; ++i) {
    const int p = skeleton.joints[i].parent;
    // Parents come first, so the parent's limb is already known.
    start[i] = (p < 0 || children[size_t(p)] > 1) ? int(i) : start[size_t(p)];
  }
  return start;
}

std::string validate(const Skeleton& skeleton) {
  for (size_t i = 0; i < skeleton.joints.size(); ++i) {
    const Joint& j = skeleton.joints[i];
    if (j.parent >= static_cast<int>(i) || j.parent < -1) return "joint " + std::to_string(i) + " has a bad parent";
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(j.offset[a]) || !std::isfinite(j.box_min[a]) || !std::isfinite(j.box_max[a]))
        return "joint " + std::to_string(i) + " has a non-finite number";
      if (j.box_min[a] > j.box_max[a]) return "joint " + std::to_string(i) + " has boxmin above boxmax";
      if (j.end_site && !std::isfinite((*j.end_site)[a])) return "joint " + std::to_string(i) + " has a non-finite end site";
    }
    for (const DofState& d : j.dofs) {
      if (!(d.min <= d.max) || !std::isfinite(d.written)) return "joint " + std::to_string(i) + " has a bad DOF";
    }
  }
  return {};
}

}  // namespace skel
