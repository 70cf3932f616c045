// .anim keyframe animations: the parsed channels, their evaluation, the pose they give a skeleton.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "skel/diagnostic.h"
#include "skel/pose.h"
#include "skel/skeleton.h"

namespace skel {

// What a channel does outside its keys.
enum class Extrapolation { kConstant, kLinear, kCycle, kCycleOffset, kBounce };

// How a key's slope on one side is found.
enum class TangentRule { kFlat, kLinear, kSmooth, kExplicit };

struct Tangent {
  TangentRule rule = TangentRule::kSmooth;
  double slope = 0;  // for kExplicit: value per second
};

struct Key {
  double time = 0;
  double value = 0;
  Tangent in = {};
  Tangent out = {};
};

// One animated value. Keys are in increasing time.
struct Channel {
  Extrapolation before = Extrapolation::kConstant;
  Extrapolation after = Extrapolation::kConstant;
  std::vector<Key> keys = {};
  SourceLoc loc = {};  // of the `channel` keyword
};

// The DOF one channel of a sampled motion drives.
struct ChannelTarget {
  int joint = 0;
  Dof dof = kRotX;
};

// Motion sampled every `frame_time` seconds, as a BVH file holds it: per
// frame one value per target (radians, lengths), frame after frame; frame
// i is at time i · frame_time.
struct SampledMotion {
  double frame_time = 1;
  size_t frame_count = 0;
  std::vector<ChannelTarget> targets = {};
  std::vector<double> values = {};  // frame_count × targets.size()
};

// Times within this fraction of a frame of a frame's time give that frame.
constexpr double kFrameSnap = 1e-6;

// A whole .anim file, or a BVH file's motion: where `sampled` is set,
// `channels` is empty and the range is its frames' span, 0 to
// (frame_count − 1) · frame_time.
struct Animation {
  std::string path = {};
  uint64_t source_hash = 0;  // FNV-1a 64 of the file's bytes as loaded
  double range_start = 0;
  double range_end = 0;
  std::vector<Channel> channels = {};
  std::optional<SampledMotion> sampled = {};
};

// Parses .anim text (ANIM_FORMAT.md) without recursion. Unreadable input is
// one error in `diag` (FILE:LINE:COL, what was expected and found) and an
// empty result; a `keys` count is never trusted for allocation before the
// keys are read. Warnings (unknown keywords, a numbered channel out of
// order, numchannels disagreeing with the blocks) go to `diag`.
std::optional<Animation> parse_anim(std::string_view text, const std::string& path, Diagnostics& diag);

// Reads and parses a file; with `options.strict` warnings are errors.
std::optional<Animation> load_animation(const std::string& path, const LoadOptions& options, Diagnostics& diag);

// The channel's value at time `t` (seconds): cubic Hermite between keys,
// the extrapolation modes outside them; a single key is constant; no key is 0.
// The keys' span [first, last] is the curve itself; outside it, repeat r of
// the repeating modes covers [first + r·P, first + (r+1)·P). Never fails:
// a NaN `t` gives the first key's value, and the result is always finite.
double evaluate_channel(const Channel& channel, double t);

// Writes what `motion` gives its DOFs at time `t` into `pose`, unclamped:
// at a frame's time (within kFrameSnap of a frame) exactly that frame's
// values; between two frames each value linearly between theirs, a
// rotation the shorter way round (its difference taken into [−π, π]);
// before the first frame the first, after the last the last (a NaN `t`:
// the first). DOFs no target names keep their values.
void sample_motion(const SampledMotion& motion, double t, Pose& pose);

// Empty if `animation` fits `skeleton` (3 + 3·joints channels; a sampled
// motion's targets all joints of it), else a message naming both numbers.
std::string check_animation(const Animation& animation, const Skeleton& skeleton);

// Writes into `pose` what `animation` gives `skeleton` at time `t`:
// channels 0-2 replace the root offset, then three channels per joint set
// its DOFs (clamped to the limits, set_dof; rotations for ball, hinge and
// free joints, translations for prismatic ones, nothing for fixed ones).
// DOFs no channel drives (a free joint's translations) keep their values,
// so start from rest_pose. The skeleton is not changed. `animation` must
// fit (check_animation) and `pose` have one entry per joint.
void sample_animation(const Animation& animation, double t, const Skeleton& skeleton, Pose& pose);

// The same, before clamping: every driven DOF (an inactive one too) holds
// its channel's value. What `skelray info` reports a clamp against; not a
// pose to draw (clamp_pose makes it one).
void sample_animation_unclamped(const Animation& animation, double t, const Skeleton& skeleton, Pose& pose);

}  // namespace skel
