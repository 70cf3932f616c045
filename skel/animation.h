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

// A whole .anim file.
struct Animation {
  std::string path = {};
  uint64_t source_hash = 0;  // FNV-1a 64 of the file's bytes as loaded
  double range_start = 0;
  double range_end = 0;
  std::vector<Channel> channels = {};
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

// Empty if `animation` fits `skeleton` (3 + 3·joints channels), else a
// message naming both numbers.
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
