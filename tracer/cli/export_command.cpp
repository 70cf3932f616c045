// `skelray export`: a skeleton, its animation and skin as one glTF 2.0 file (.glb or .gltf).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "scene/materials.h"
#include "tracer/cli/commands.h"
#include "tracer/kernel/memory_size.h"
#include "tracer/kernel/render.h"
#include "tracer/output/atomic_file.h"
#include "tracer/output/gltf_export.h"

namespace tracer {
namespace {

int bad_input(const std::string& message) { return command_error("export", kExitBadInput, message); }

// The most frames an export samples (as a sequence may have).
constexpr double kMaxExportFrames = 1000000;

// Bytes a frame costs per joint while the file is made: its pose (48), the
// sampled rotation and translation (28), their copies in the buffer (28)
// and the JSON of nothing more (channels are per joint, not per frame).
constexpr uint64_t kExportBytesPerJointFrame = 128;

}  // namespace

int run_export(const ExportOptions& o) {
  namespace fs = std::filesystem;
  std::string ext = fs::path(o.output).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext != ".glb" && ext != ".gltf")
    return bad_input("-o expects a .glb (binary glTF) or .gltf (JSON glTF) file, found '" + o.output + "'");
  if (!std::isnan(o.fps) && !(o.fps > 0 && o.fps <= 10000)) return bad_input("--fps must be positive, at most 10000");
  scene::ColorMode colours = scene::ColorMode::kSide;
  if (!scene::parse_color_mode(o.colors, colours))
    return bad_input("--colors expects side, joint, depth or single, found '" + o.colors + "'");
  {
    const fs::path dir = fs::path(o.output).parent_path();
    std::error_code ec;
    if (!dir.empty() && !fs::is_directory(dir, ec))
      return bad_input("cannot write '" + o.output + "': folder '" + dir.string() + "' does not exist");
  }
  for (const auto& [what, path] : {std::pair<const char*, const std::string&>{"the skeleton", o.file},
                                   {"--anim", o.anim}, {"--skin", o.skin}})
    if (!path.empty() && same_file(o.output, path))
      return bad_input("'" + o.output + "' is " + what + " ('" + path + "'); it would be overwritten");

  // The inputs as the render loads them, and its poses.
  RenderJob job;
  job.file = o.file;
  job.anim = o.anim;
  job.skin = o.skin;
  job.shape = o.shape;
  job.strict = o.strict;
  job.max_memory = default_max_memory();
  job.fps_given = !std::isnan(o.fps);
  job.fps = job.fps_given ? o.fps : 24;
  LoadReport report;
  std::optional<RenderInputs> in = load_render_inputs(job, report);
  print_report(report);
  if (!in) return kExitBadInput;
  const double fps = frame_rate(job, *in);  // the render's: a BVH file plays at its own rate
  const std::string& motion = o.anim.empty() ? o.file : o.anim;  // a BVH file is its own motion

  GltfExport ex;
  ex.skeleton = &in->skeleton;
  ex.joint_colours = scene::joint_albedos(in->skeleton, colours);
  ex.skin = in->skin ? &*in->skin : nullptr;
  ex.skin_colour = SceneView{}.skin_albedo;
  ex.fps = fps;
  ex.generator = "skelray 0.1.0";
  if (in->animation) {
    // The render's frames of the file's range: frame i at range start + i / fps.
    const double t0 = in->animation->range_start, t1 = in->animation->range_end;
    const double count = std::floor((t1 - t0) * fps + 1e-9) + 1;
    if (!(count >= 1 && count <= kMaxExportFrames)) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "%s: the animation would have %.6g frames at %g fps (expected 1 to %.0f)",
                    motion.c_str(), count, fps, kMaxExportFrames);
      return bad_input(buf);
    }
    const double need = count * double(in->skeleton.joints.size()) * double(kExportBytesPerJointFrame);
    if (need > double(job.max_memory)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%.0f frames of %zu joints need about %.3g GB to export, more than the %.3g GB allowed",
                    count, in->skeleton.joints.size(), need / 1e9, double(job.max_memory) / 1e9);
      return bad_input(buf);
    }
    ex.poses.reserve(size_t(count));
    for (size_t i = 0; i < size_t(count); ++i) ex.poses.push_back(pose_at(*in, t0 + double(i) / fps));
    ex.animated = true;
    ex.animation_name = fs::path(motion).stem().string();
  } else {
    ex.poses.push_back(pose_at(*in, 0));
  }

  std::string bytes;
  GltfExportStats stats;
  if (std::string err = export_gltf(ex, ext == ".glb", bytes, stats); !err.empty())
    return bad_input(o.file + ": " + err);
  if (std::string err = write_file_atomically(o.output, bytes); !err.empty())
    return command_error("export", kExitFailure, err);
  if (!o.quiet) {
    std::string what = std::to_string(in->skeleton.joints.size()) + " joints, " + std::to_string(stats.box_meshes) +
                       " meshes of " + skel::joint_shape_name(in->skeleton.shape);
    if (stats.frames) {
      char buf[96];
      std::snprintf(buf, sizeof buf, ", %zu frames at %g fps (%zu channels)", stats.frames, fps, stats.channels);
      what += buf;
    }
    if (ex.skin) what += ", skin of " + std::to_string(stats.skin_vertices) + " vertices";
    std::fprintf(stderr, "skelray: wrote %s (%s; %zu bytes)\n", o.output.c_str(), what.c_str(), stats.bytes);
  }
  if (stats.capped_vertices)
    std::fprintf(stderr, "skelray: warning: %zu skin vertices have more than 4 joints; glTF keeps their 4 largest weights\n",
                 stats.capped_vertices);
  return kExitOk;
}

}  // namespace tracer
