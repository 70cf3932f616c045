// Reads BVH motion capture text into its parse tree: the joints as written and the frames' numbers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "skel/diagnostic.h"

namespace skel {

// The six channel names of a CHANNELS line.
enum class BvhChannel : uint8_t { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

// The name of a channel as files write it ("Xrotation").
const char* bvh_channel_name(BvhChannel channel);

// One ROOT or JOINT as written. `parent` indexes the enclosing joint in the
// same vector (-1 for a ROOT); file order puts parents first, and is the
// order of the channels in each frame.
struct BvhJoint {
  std::string name = {};
  SourceLoc loc = {};  // of the ROOT or JOINT keyword
  int parent = -1;
  glm::dvec3 offset = {0, 0, 0};
  std::vector<BvhChannel> channels = {};  // in the order listed
  std::optional<glm::dvec3> end_site = {};  // the OFFSET of its End Site, if it has one
};

// A whole parsed file: numbers as written (degrees, the file's units).
struct BvhFile {
  std::string path = {};
  uint64_t source_hash = 0;  // FNV-1a 64 of the bytes parsed (set by parse_text_file)
  std::vector<BvhJoint> joints = {};
  size_t channel_count = 0;  // every joint's channels: the numbers of one frame
  size_t frame_count = 0;
  double frame_time = 0;       // seconds, positive
  std::vector<double> values = {};  // frame_count × channel_count, frame after frame
};

// Parses BVH text (HIERARCHY with ROOT/JOINT/End Site, OFFSET and CHANNELS
// of 0 to 6 channels in any order; MOTION with `Frames:`, `Frame Time:` and
// one line of numbers a frame) in a loop with a stack, never recursion. LF,
// CRLF and bare CR end lines; tabs and spaces separate words. Anything
// unreadable is one located error, `FILE:LINE:COL: error: expected ...,
// found ...`, and an empty result: a frame line with too few or too many
// numbers (at that line), fewer frame lines than `Frames:` says, an
// unknown channel name or one listed twice, a non-finite number, a joint
// without OFFSET. Counts are never trusted for allocation: the numbers are
// kept as they are read. More frame lines than `Frames:` says is a
// warning (the extra lines are ignored), as is `Frames: 0`.
std::optional<BvhFile> parse_bvh(std::string_view text, const std::string& path, Diagnostics& diag);

}  // namespace skel
