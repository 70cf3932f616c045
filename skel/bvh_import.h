// A BVH file made a skeleton and its motion: channels as DOFs, per-joint rotation orders, units and up axis.
#pragma once

#include <optional>
#include <string>

#include "skel/animation.h"
#include "skel/bvh_parser.h"
#include "skel/diagnostic.h"
#include "skel/skeleton.h"

namespace skel {

// Which axis a BVH file holds up. kZ turns the file to y up, a change of
// basis (x, y, z) → (x, z, −y) of every offset, position and rotation.
enum class UpAxis { kY, kZ };

// How a BVH file's numbers are read: lengths times `scale`, and its up axis.
struct BvhImport {
  double scale = 1;
  UpAxis up = UpAxis::kY;
};

// A BVH file's skeleton and the motion that plays it.
struct MotionCapture {
  Skeleton skeleton = {};
  Animation animation = {};  // `sampled` set: the file's frames
};

// Turns a parsed BVH file into a skeleton and its motion. Every ROOT and
// JOINT is a joint (in file order, parents first); each channel activates
// one DOF (unlimited), rotations composing in the order the CHANNELS line
// lists them (R = R_c1 · R_c2 · R_c3) and position channels replacing the
// OFFSET on their axes (offset_replaced); an End Site is the leaf's
// end_site, not a joint. Angles become radians, lengths are multiplied by
// `import.scale`. Joints without channels are fixedjoint, with rotations
// only balljoint (three) or hingejoint, with a position channel freejoint.
// Drawn as bones where any offset or End Site is non-zero. Never fails for
// a parsed file.
MotionCapture build_motion_capture(const BvhFile& file, const BvhImport& import);

// Reads, parses and builds a .bvh file; with `options.strict` warnings are
// errors; `options.shape` other than kAuto sets what is drawn. Nothing,
// with the error in `diag`, if it cannot be read or parsed.
std::optional<MotionCapture> load_motion_capture(const std::string& path, const LoadOptions& options,
                                                 const BvhImport& import, Diagnostics& diag);

// Whether `path` names a BVH file (its extension is .bvh, in any case).
bool is_bvh_path(const std::string& path);

}  // namespace skel
