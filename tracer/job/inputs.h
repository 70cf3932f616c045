// The input files' loaders, shared by every command and the view: each message kept for the caller to show.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "skel/animation.h"
#include "skel/bvh_import.h"
#include "skel/diagnostic.h"
#include "skel/skeleton.h"
#include "skel/skin.h"

namespace tracer {

// What a load said: its warnings, in order, and the one error that stopped
// it (a whole line each, FILE:LINE:COL where there is a place).
struct LoadReport {
  std::vector<std::string> warnings = {};
  std::string error = {};
};

// Adds a parse's warnings (and how many were dropped) and its first error to `report`.
void add_diagnostics(const skel::Diagnostics& diag, const std::string& path, LoadReport& report);

// Prints a report to stderr: the warnings, then the error.
void print_report(const LoadReport& report);

// "FILE: error: ..." if `path` is too large to parse within
// `max_memory` (about 48 bytes per byte of text), else "".
std::string too_large_to_parse(const std::string& path, uint64_t max_memory);

// Loads a skeleton. A file whose parse would need more than `max_memory`
// (about 48 bytes per byte of text: the text, its tokens, the tree) is
// refused before it is read. `shape` chooses what is drawn of each joint
// (kAuto: what the file implies).
std::optional<skel::Skeleton> load_skeleton_file(const std::string& path, bool strict, uint64_t max_memory,
                                                 skel::JointShape shape, LoadReport& report);

// Loads a .bvh file: its skeleton and its motion, read as `import` says;
// refused unread where it would not fit `max_memory`, as a skeleton is.
std::optional<skel::MotionCapture> load_motion_capture_file(const std::string& path, bool strict, uint64_t max_memory,
                                                            skel::JointShape shape, const skel::BvhImport& import,
                                                            LoadReport& report);

// Loads a .skin file and checks it fits `skeleton`; too large for
// `max_memory`, it is refused unread.
std::optional<skel::SkinMesh> load_skin_file(const std::string& path, bool strict, const skel::Skeleton& skeleton,
                                             uint64_t max_memory, LoadReport& report);

// Loads a .anim file and checks it against `skeleton`.
std::optional<skel::Animation> load_animation_file(const std::string& path, bool strict,
                                                   const skel::Skeleton& skeleton, LoadReport& report);

}  // namespace tracer
