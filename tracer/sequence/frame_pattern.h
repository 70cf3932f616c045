// Output names of image sequences: "out.####.exr" or "out.%04d.exr".
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace tracer {

// Whether `path` holds a frame-number pattern: a run of '#' or a printf-style
// "%d" / "%0Nd".
bool has_frame_pattern(const std::string& path);

// `path` with its pattern replaced by `frame`, zero-padded to the pattern's
// width (a run of N '#' is N digits; "%04d" is 4; any width, and a wider
// number keeps all its digits). A path without a pattern gets ".FRAME"
// inserted before its extension (width 4).
std::string frame_path(const std::string& path, int frame);

// The longest file name a frame may get (NAME_MAX of Linux file systems).
constexpr size_t kMaxFileNameBytes = 255;

// "" if frames `first` to `last` of `path` all get file names (the last
// component) of at most kMaxFileNameBytes, else what is wrong: a pattern of
// 300 '#' fits no file system.
std::string check_frame_names(const std::string& path, int first, int last);

// The frames of `pattern` (which must hold a frame pattern) on disk: every
// number N for which frame_path(pattern, N) names an existing file, in
// increasing order; a file that only looks alike ("a.7.png" for
// "a.####.png") is no frame of it. "" or why the folder cannot be read.
std::string frames_on_disk(const std::string& pattern, std::vector<int>& out);

}  // namespace tracer
