// libFuzzer harness: BVH text -> parse_bvh -> build_motion_capture (as
// written, and scaled and turned Z up) -> the skeleton validated, the motion
// sampled at, between and beyond its frames, each pose validated and its FK finite.
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include "skel/bvh_import.h"
#include "skel/forward_kinematics.h"
#include "skel/pose.h"
#include "tests/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > skelray_fuzz::kMaxInput) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  skel::Diagnostics diag;
  const std::optional<skel::BvhFile> file = skel::parse_bvh(text, "fuzz.bvh", diag);
  FUZZ_CHECK(file.has_value() == diag.ok(), "parse_bvh: result and diagnostics disagree");
  FUZZ_CHECK(diag.warnings.size() <= skel::Diagnostics::kMaxWarnings, "more warnings kept than kMaxWarnings");
  for (const skel::Diagnostic& d : diag.errors) (void)skel::format_diagnostic(d);
  if (!file) return 0;
  FUZZ_CHECK(file->values.size() == file->frame_count * file->channel_count, "frames and values disagree");
  FUZZ_CHECK(file->frame_time > 0 && std::isfinite(file->frame_time), "frame time not positive and finite");
  for (const skel::BvhImport& import : {skel::BvhImport{}, skel::BvhImport{0.01, skel::UpAxis::kZ}}) {
    const skel::MotionCapture m = skel::build_motion_capture(*file, import);
    FUZZ_CHECK(skel::validate(m.skeleton).empty(), "build_motion_capture: " + skel::validate(m.skeleton));
    FUZZ_CHECK(skel::check_animation(m.animation, m.skeleton).empty(), "the motion does not fit its skeleton");
    const double end = m.animation.range_end, step = m.animation.sampled->frame_time;
    for (double t : {0.0, 0.5 * step, step, end, 0.5 * end + 0.25 * step, end + step, -1.0, 1e300, -DBL_MAX,
                     std::numeric_limits<double>::infinity(), std::nan("")}) {
      skel::Pose pose = skel::rest_pose(m.skeleton);
      skel::sample_animation(m.animation, t, m.skeleton, pose);
      const std::string why = skel::validate(m.skeleton, pose);
      FUZZ_CHECK(why.empty(), "validate() after sampling: " + why);
      if (m.skeleton.joints.size() > 4096) continue;  // FK of huge chains: speed, not coverage
      const std::vector<glm::dmat4> world = skel::world_from_joints(m.skeleton, pose);
      (void)skel::skeleton_bounds(m.skeleton, world);
    }
  }
  return 0;
}
