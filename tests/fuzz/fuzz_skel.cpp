// libFuzzer harness: .skel text -> parse_skel -> build_skeleton -> forward kinematics.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "skel/drawn_shape.h"
#include "skel/forward_kinematics.h"
#include "skel/pose.h"
#include "skel/skel_parser.h"
#include "skel/skeleton.h"
#include "tests/fuzz/fuzz_common.h"

namespace {

std::string first_error(const skel::Diagnostics& diag) {
  return diag.errors.empty() ? std::string("(none)") : skel::format_diagnostic(diag.errors.front());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > skelray_fuzz::kMaxInput) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data), size);

  skel::Diagnostics diag;
  const std::optional<skel::SkelFile> file = skel::parse_skel(text, "fuzz.skel", diag);
  FUZZ_CHECK(file.has_value() == diag.ok(), "parse_skel: result and diagnostics disagree: " + first_error(diag));
  FUZZ_CHECK(diag.warnings.size() <= skel::Diagnostics::kMaxWarnings, "more warnings kept than kMaxWarnings");
  for (const skel::Diagnostic& d : diag.warnings) (void)skel::format_diagnostic(d);
  for (const skel::Diagnostic& d : diag.errors) (void)skel::format_diagnostic(d);
  if (!file) return 0;

  FUZZ_CHECK(!file->joints.empty(), "parse_skel succeeded with no joint");
  for (size_t i = 0; i < file->joints.size(); ++i) {
    const int parent = file->joints[i].parent;
    FUZZ_CHECK(parent >= -1 && parent < static_cast<int>(i), "parse tree joint " + std::to_string(i) + " has a bad parent");
  }

  const std::optional<skel::Skeleton> built = skel::build_skeleton(*file, diag);
  FUZZ_CHECK(built.has_value(), "build_skeleton failed on a parsed file: " + first_error(diag));
  if (!built) return 0;
  const skel::Skeleton& skeleton = *built;
  FUZZ_CHECK(skeleton.joints.size() == file->joints.size(), "build_skeleton changed the joint count");
  const std::string why = skel::validate(skeleton);
  FUZZ_CHECK(why.empty(), "validate() after build_skeleton: " + why);

  skel::Pose pose = skel::rest_pose(skeleton);
  const std::string why_rest = skel::validate(skeleton, pose);
  FUZZ_CHECK(why_rest.empty(), "validate() of the rest pose: " + why_rest);
  std::vector<glm::dmat4> world = skel::world_from_joints(skeleton, pose);
  FUZZ_CHECK(world.size() == skeleton.joints.size(), "world_from_joints size");
  skel::Bounds bounds = skel::skeleton_bounds(skeleton, world);
  (void)bounds.center();
  (void)bounds.extent();
  // What is drawn: eight corners a piece, every piece on its own joint,
  // the pieces of a joint contiguous and in joint order.
  const skel::DrawnShape shape(skeleton);
  const std::vector<glm::dvec3> corners = skel::all_box_corners(skeleton, world);
  FUZZ_CHECK(corners.size() == 8 * shape.piece_count(), "all_box_corners size");
  for (size_t p = 0; p < shape.piece_count(); ++p) {
    const size_t j = shape.joint_of(p);
    FUZZ_CHECK(j < skeleton.joints.size(), "piece " + std::to_string(p) + " on no joint");
    if (j >= skeleton.joints.size()) break;
    FUZZ_CHECK(shape.first_piece(j) <= p && p < shape.first_piece(j + 1),
               "piece " + std::to_string(p) + " outside its joint's range");
  }

  // Drive every DOF to both extremes: set_dof must clamp into the limits.
  for (double v : {1e300, -1e300, 0.0}) {
    for (size_t j = 0; j < skeleton.joints.size(); ++j) {
      for (int d = 0; d < skel::kDofCount; ++d) skel::set_dof(pose, skeleton, int(j), static_cast<skel::Dof>(d), v);
    }
    const std::string why_set = skel::validate(skeleton, pose);
    FUZZ_CHECK(why_set.empty(), "validate() after set_dof(" + std::to_string(v) + "): " + why_set);
    world = skel::world_from_joints(skeleton, pose);
    bounds = skel::skeleton_bounds(skeleton, world);
  }
  return 0;
}
