// Camera paths: keyframed cameras read from JSON, interpolated per frame.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scene/camera.h"
#include "skel/diagnostic.h"

namespace tracer {

// One keyframe; `frame` is fractional when the file gives a time.
struct CameraKey {
  double frame = 0;
  scene::Camera camera = {};
};

// Keys in increasing frame order.
struct CameraPath {
  std::vector<CameraKey> keys = {};
};

// Bounds on what a camera path may hold: key frames (also a time × fps)
// within ±kMaxCameraFrame (a sequence has at most 1000000 frames), and at
// most kMaxCameraKeys keys.
constexpr double kMaxCameraFrame = 1e6;
constexpr size_t kMaxCameraKeys = 1000000;
// Parsing takes at most about this many bytes of memory per byte of JSON:
// the text, the lexer's buffers for the longest token (twice it), the keys
// (88 bytes for each 48 or more of text, twice while their array grows).
// Measured peak (/usr/bin/time -v, above a run with a tiny path): 2.7x for a
// 60 MB string, 3.7x for 2^19+1 keys of 54 bytes, 1.8x for 20 million empty
// arrays; nlohmann-json's DOM took 26x on that last file. A file larger than
// max_memory / this is refused unread.
constexpr uint64_t kCameraPathBytesPerByte = 6;

// Parses a camera path: {"keys": [{"frame" | "time": N, "position": [x,y,z],
// "look_at": [x,y,z], "up": [x,y,z]?, "fov": deg?}, ...]} (or the bare
// array); other members are ignored. A time is turned into a frame with
// `fps`. The JSON is read as a stream of events, never as a document, so
// memory stays within kCameraPathBytesPerByte times the text. Every error
// (malformed JSON, a number beyond a double, a missing or wrong member, a
// frame out of order or beyond ±kMaxCameraFrame, too many keys) is one
// located error in `diag`, FILE:LINE:COL at the value concerned; never throws.
std::optional<CameraPath> parse_camera_path(std::string_view text, const std::string& path, double fps,
                                            skel::Diagnostics& diag);

// Reads the file `path` (refused unread when larger than 64 MiB or than
// `max_memory` allows, see kCameraPathBytesPerByte) and parses it.
std::optional<CameraPath> load_camera_path(const std::string& path, double fps, skel::Diagnostics& diag,
                                           uint64_t max_memory = ~uint64_t{0});

// The camera at `frame`: Catmull-Rom (non-uniform, by frame) through the
// keys' positions and look-at points, up and fov interpolated linearly,
// held at the ends (and for a NaN frame, the first key).
scene::Camera camera_at(const CameraPath& path, double frame);

}  // namespace tracer
