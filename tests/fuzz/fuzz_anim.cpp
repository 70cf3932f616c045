// libFuzzer harness: .anim text -> parse_anim -> evaluate_channel at many
// times -> sample_animation of small fixed skeletons when the channel count fits.
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "skel/animation.h"
#include "skel/fnv1a.h"
#include "skel/forward_kinematics.h"
#include "skel/pose.h"
#include "skel/skel_parser.h"
#include "skel/skeleton.h"
#include "tests/fuzz/fuzz_common.h"

namespace {

// Fixed skeletons to pose: 1 joint (6 channels), 2 joints (9), 5 joints (18),
// covering every joint type, limits and a locked DOF.
constexpr const char* kSkeletonTexts[] = {
    "freejoint root { offset 0 1 0 transylimit -1 1 }\n",
    "balljoint root { boxmin -1 -1 -1 boxmax 1 1 1\n"
    "  hingejoint knee { offset 0 -1 0 rotxlimit -2 0 activateDOF RotX } }\n",
    "balljoint hips { rotzlimit -0.5 0.5 pose 0 0.1 0\n"
    "  hingejoint elbow { offset 1 0 0 activateDOF RotZ rotzlimit 0 0 }\n"
    "  prismaticjoint slide { activateDOF TransY transylimit -0.25 0.75\n"
    "    fixedjoint tip { offset 0 0.5 0 } }\n"
    "  freejoint free { offset 0 0 1 rotylimit 3 -3 } }\n",
};

const std::vector<skel::Skeleton>& fixed_skeletons() {
  static const std::vector<skel::Skeleton> skeletons = [] {
    std::vector<skel::Skeleton> out;
    for (const char* text : kSkeletonTexts) {
      skel::Diagnostics diag;
      std::optional<skel::SkelFile> file = skel::parse_skel(text, "fixed.skel", diag);
      std::optional<skel::Skeleton> s = file ? skel::build_skeleton(*file, diag) : std::nullopt;
      if (!s) {
        std::fprintf(stderr, "fuzz_anim: fixed skeleton does not load: %s\n",
                     diag.errors.empty() ? "?" : skel::format_diagnostic(diag.errors[0]).c_str());
        std::abort();
      }
      out.push_back(std::move(*s));
    }
    return out;
  }();
  return skeletons;
}

std::string fmt(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A 64-bit FNV-1a hash of the input: turned into doubles it gives arbitrary
// bit patterns (NaNs, infinities, subnormals) as evaluation times.
uint64_t fnv1a(const uint8_t* data, size_t size) {
  return skel::fnv1a64(std::string_view(reinterpret_cast<const char*>(data), size));
}

double bits_to_double(uint64_t bits) {
  double d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}

// Times that exercise every branch: inside, at and next to each key, one and
// many periods out, and the extremes.
std::vector<double> times_for(const skel::Animation& anim, const skel::Channel& ch, uint64_t hash) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> t = {0.0,      -0.0,     0.5,      -0.5,     1.0,     -1.0,      1e9,     -1e9,
                           1e39,     -1e39,    1e300,    -1e300,   DBL_MAX, -DBL_MAX,  kInf,    -kInf,
                           DBL_MIN,  -DBL_MIN, 5e-324,   std::nan(""), -std::nan(""),
                           anim.range_start, anim.range_end, 0.5 * anim.range_start + 0.5 * anim.range_end};
  for (int i = 0; i < 4; ++i) {
    hash = hash * 6364136223846793005ull + 1442695040888963407ull;
    t.push_back(bits_to_double(hash));
  }
  if (!ch.keys.empty()) {
    const double first = ch.keys.front().time, last = ch.keys.back().time, period = last - first;
    for (double k : {1.0, 1.5, 2.0, 3.25, 1e6, 1e15, 1e300}) {
      t.push_back(last + k * period);
      t.push_back(first - k * period);
    }
    const size_t n = std::min<size_t>(ch.keys.size(), 64);
    for (size_t i = 0; i < n; ++i) {
      const double kt = ch.keys[i].time;
      t.push_back(kt);
      t.push_back(std::nextafter(kt, -kInf));
      t.push_back(std::nextafter(kt, kInf));
      if (i + 1 < ch.keys.size()) t.push_back(0.5 * kt + 0.5 * ch.keys[i + 1].time);
    }
  }
  return t;
}

void check_channel(const skel::Animation& anim, const skel::Channel& ch, size_t index, uint64_t hash) {
  const std::string which = "channel " + std::to_string(index);
  for (size_t i = 0; i < ch.keys.size(); ++i) {
    FUZZ_CHECK(std::isfinite(ch.keys[i].time) && std::isfinite(ch.keys[i].value), which + ": non-finite key");
    if (i > 0) FUZZ_CHECK(ch.keys[i].time > ch.keys[i - 1].time, which + ": key times not increasing");
  }
  for (double t : times_for(anim, ch, hash)) {
    const double v = skel::evaluate_channel(ch, t);
    FUZZ_CHECK(std::isfinite(v), which + ": evaluate_channel(t = " + fmt(t) + ") = " + fmt(v) +
                                     " (documented: always finite)");
    if (ch.keys.empty()) {
      FUZZ_CHECK(v == 0.0, which + ": no keys but value " + fmt(v));
      continue;
    }
    const skel::Key& first = ch.keys.front();
    if (std::isnan(t) || ch.keys.size() == 1) {
      FUZZ_CHECK(v == first.value, which + ": NaN time or single key must give the first key's value");
    } else if (t < first.time && ch.before == skel::Extrapolation::kConstant) {
      FUZZ_CHECK(v == first.value, which + ": constant extrapolation before the keys");
    } else if (t > ch.keys.back().time && ch.after == skel::Extrapolation::kConstant) {
      FUZZ_CHECK(v == ch.keys.back().value, which + ": constant extrapolation after the keys");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > skelray_fuzz::kMaxInput) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data), size);

  skel::Diagnostics diag;
  const std::optional<skel::Animation> anim = skel::parse_anim(text, "fuzz.anim", diag);
  FUZZ_CHECK(anim.has_value() == diag.ok(), "parse_anim: result and diagnostics disagree");
  FUZZ_CHECK(diag.warnings.size() <= skel::Diagnostics::kMaxWarnings, "more warnings kept than kMaxWarnings");
  for (const skel::Diagnostic& d : diag.warnings) (void)skel::format_diagnostic(d);
  for (const skel::Diagnostic& d : diag.errors) (void)skel::format_diagnostic(d);
  if (!anim) return 0;
  FUZZ_CHECK(std::isfinite(anim->range_start) && std::isfinite(anim->range_end), "non-finite range");

  const uint64_t hash = fnv1a(data, size);
  // Bound the work per input: the fuzzer's speed matters more than channel 10000.
  const size_t channels = std::min<size_t>(anim->channels.size(), 256);
  for (size_t c = 0; c < channels; ++c) check_channel(*anim, anim->channels[c], c, hash);

  for (const skel::Skeleton& fixed : fixed_skeletons()) {
    if (!skel::check_animation(*anim, fixed).empty()) continue;
    for (double t : {anim->range_start, anim->range_end, 0.0, -1.0, 1e300, -DBL_MAX, std::nan(""),
                     bits_to_double(hash)}) {
      skel::Pose pose = skel::rest_pose(fixed);
      skel::sample_animation(*anim, t, fixed, pose);
      const std::string why = skel::validate(fixed, pose);
      FUZZ_CHECK(why.empty(), "validate() after sample_animation(t = " + fmt(t) + "): " + why);
      const std::vector<glm::dmat4> world = skel::world_from_joints(fixed, pose);
      (void)skel::skeleton_bounds(fixed, world);
    }
  }
  return 0;
}
