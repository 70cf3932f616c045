// The render job's stages: options to a job, files to inputs, inputs to planned frames, frames to files.
#include "tracer/job/render_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <future>
#include <memory>
#include <set>

#include "skel/drawn_shape.h"
#include "skel/forward_kinematics.h"
#include "tracer/output/atomic_file.h"
#include "tracer/job/options.h"
#include "tracer/output/contact_sheet.h"
#include "tracer/output/cryptomatte.h"
#include "tracer/output/exr_camera.h"
#include "tracer/output/camera_chan.h"
#include "tracer/output/movie.h"
#include "tracer/sequence/follow_camera.h"
#include "tracer/sequence/frame_pattern.h"
#include "tracer/job/inputs.h"
#include "tracer/sequence/progress.h"
#include "tracer/kernel/denoise.h"
#include "tracer/kernel/render.h"

namespace tracer {
namespace {

// Memory, measured on a 2-core Debian 12 machine and rounded up: per pixel,
// the film (RGBA 16 B) and the 8-bit/16-bit image buffer (8 B); with EXR
// AOVs the film's layers (~150 B) and the interleaved float channels plus
// OpenImageIO's conversion copy (~330 B). Per joint: the parsed and flat
// skeleton, world matrices, box corners for framing and Embree's instance
// and BVH share (~1.5 KB, per motion step).
constexpr uint64_t kBytesPerPixel = 64;
constexpr uint64_t kBytesPerPixelExr = 520;
// --denoise: the guides (the film's AOVs, ~150 B), the raw colour, the
// squared luminance, the first half's colour and the variance kept beside
// the result (32 B), the filter's planes (60 B), the two halves' means
// (28 B) and the planes for choosing each pixel's level (92 B), and its
// output before it replaces the colour (16 B).
constexpr uint64_t kBytesPerPixelDenoise = 400;
constexpr uint64_t kBytesPerJoint = 1536;
// Per vertex of a skinned mesh: the parsed mesh (~130 B), skinned positions
// and normals (24 B per motion step), the framing points and Embree's
// triangle BVH (two triangles per vertex). Checked against the peak
// resident size of a generated million-vertex mesh (see the README).
constexpr uint64_t kBytesPerSkinVertex = 640;
constexpr uint64_t kBytesPerSkinVertexStep = 192;

// The most frames a sequence may have.
constexpr double kMaxFrames = 1000000;

// The largest turntable angle, in degrees either way: beyond it the angle
// of frame i (start + degrees·i/N) loses its precision, and near 1e308 it
// overflows.
constexpr double kMaxTurntableDegrees = 1e6;

// Transform steps over the shutter for motion blur (quaternion-interpolated,
// so three follow a rotating joint closely over a fraction of a frame).
constexpr int kMotionSteps = 3;

// The framing keeps at most this many points; past it a pose gives its bounds' corners.
constexpr size_t kMaxFramingPoints = size_t{1} << 22;

// What the film and the image buffers of one frame take.
uint64_t image_bytes(const RenderJob& job) {
  return uint64_t(job.width) * uint64_t(job.height) *
         ((job.exr ? kBytesPerPixelExr : kBytesPerPixel) + (job.look.denoise ? kBytesPerPixelDenoise : 0));
}

// "" or the refusal of `what`, which with the image needs `need` bytes.
std::string over_memory(const std::string& what, uint64_t need, const RenderJob& job) {
  return need + image_bytes(job) > job.max_memory ? memory_refusal(what, need + image_bytes(job), job.max_memory)
                                                  : std::string();
}

// "X,Y,Z" finite and within kMaxCoordinate: "" or what --OPTION expected.
std::string check_point_option(const char* option, const std::string& text, glm::dvec3& out) {
  if (!parse_vec3(text, out)) return std::string(option) + " expects X,Y,Z, found '" + text + "'";
  if (std::max({std::abs(out.x), std::abs(out.y), std::abs(out.z)}) > scene::kMaxCoordinate) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", scene::kMaxCoordinate);
    return std::string(option) + " expects X,Y,Z within +-" + buf + " of the origin, found '" + text + "'";
  }
  return {};
}

}  // namespace

// Whether writing `a` would replace `b`: the same entry of the same folder.
// A write renames a finished file into place, which replaces the entry and
// never writes through it: a link named `a` to `b`, or a hard link, is
// replaced, and `b` keeps its bytes. So the names are compared, with their
// folders made absolute and normal (links among the folders followed);
// the folders only where the last parts agree, so a million frames cost no
// system call each.
bool same_file(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  if (fs::path(a).filename() != fs::path(b).filename()) return false;
  std::error_code ec;
  auto folder = [&](const std::string& p) { return fs::weakly_canonical(fs::absolute(fs::path(p), ec).parent_path(), ec); };
  return folder(a) == folder(b);
}

namespace {

// What stopped the render, for its last line.
const char* stop_text(int sig) { return sig == SIGINT ? "interrupted" : sig == SIGHUP ? "hung up" : "terminated"; }

int bad_option(const std::string& message) { return command_error("render", kExitBadInput, message); }

int failure(const std::string& message) { return command_error("render", kExitFailure, message); }

// A loaded file's hash as the header records it: "fnv1a64:" and 16 hex digits.
std::string hash_text(uint64_t fnv1a64) {
  char hex[32];
  std::snprintf(hex, sizeof hex, "fnv1a64:%016llx", static_cast<unsigned long long>(fnv1a64));
  return hex;
}

// The header of a compositing EXR: camera matrices in OpenEXR's
// conventions and the render recipe. The inputs' hashes are of the bytes
// loaded (skel::Skeleton::source_hash, skel::SkinMesh::source_hash), not of
// the files as they are now: one replaced during a sequence changes nothing.
void add_exr_header(const RenderJob& job, const RenderInputs& in, const scene::Camera& camera,
                    const scene::CameraFrame& frame, const RenderStats& stats, ExrOptions& exr) {
  const ExrCamera m = exr_camera(frame);
  exr.matrices.push_back({"worldToCamera", m.world_to_camera});
  exr.matrices.push_back({"worldToNDC", m.world_to_ndc});
  // The screen window lies on camera space's z = 1 plane.
  exr.floats.push_back({"screenWindowWidth", 2.0f * frame.tan_half_fov_y * frame.aspect});
  exr.floats.push_back({"pixelAspectRatio", 1.0f});
  exr.floats.push_back({"skelray/fovY", float(camera.fov_y_deg)});
  exr.floats.push_back({"renderTime", float(stats.seconds)});
  exr.strings.push_back({"skelray/version", "0.1.0"});
  exr.strings.push_back({"skelray/input", job.file});
  exr.strings.push_back({"skelray/inputHash", hash_text(in.skeleton.source_hash)});
  if (in.skin) {
    exr.strings.push_back({"skelray/skin", job.skin});
    exr.strings.push_back({"skelray/skinHash", hash_text(in.skin->source_hash)});
  }
  exr.strings.push_back({"skelray/spp", std::to_string(job.spp)});
  exr.strings.push_back({"skelray/seed", std::to_string(job.seed)});
  exr.strings.push_back({"skelray/commandLine", job.command_line});
  exr.strings.push_back({"skelray/depth", "planar: distance along the camera's view axis; 1e10 where nothing is hit"});
  exr.strings.push_back({"skelray/jointId", "jointId.X: joint index in file order; -1 background, -2 ground"});
  // When this frame was made (OpenImageIO writes DateTime as capDate).
  const ExrDate date = exr_date(std::time(nullptr));
  exr.strings.push_back({"DateTime", date.cap_date});
  exr.floats.push_back({"utcOffset", date.utc_offset});
}

}  // namespace

std::string make_render_job(const RenderOptions& o, RenderJob& job) {
  RenderJob j;
  if (o.width < 1 || o.height < 1 || o.width > 32768 || o.height > 32768)
    return "--width and --height must be between 1 and 32768";
  j.width = o.width;
  j.height = o.height;
  if (o.spp < 1 || o.spp > 1 << 20) return "--spp must be between 1 and 1048576";
  if (std::string err = check_threads(o.threads); !err.empty()) return err;
  if (image_kind_for(o.output) == ImageKind::kUnknown)
    return "cannot tell the image format of '" + o.output + "': expected .exr, .hdr, .png, .jpg or .tif";
  {
    // Fail before a long render, not after it. A missing folder is made
    // for a sequence once its frames are planned (plan_frames).
    std::error_code ec;
    if (std::filesystem::is_directory(o.output, ec)) return "'" + o.output + "' is a folder";
  }
  if (o.ground != "visible" && o.ground != "catcher" && o.ground != "none")
    return "--ground expects visible, catcher or none, found '" + o.ground + "'";
  j.ground = !o.no_ground && o.ground != "none";
  j.catcher = j.ground && o.ground == "catcher";
  if (o.png_bits != 8 && o.png_bits != 16) return "--png-bits must be 8 or 16";
  if (std::string err = make_look(o, j.look); !err.empty()) return err;
  // A band of fewer than twice the samples would not be refined at all.
  if (j.look.denoise && j.look.edge_spp > 0 && j.look.edge_spp < 2 * o.spp)
    return "--edge-spp must be 0 (none) or at least twice --spp (" + std::to_string(2 * o.spp) + "), found " +
           std::to_string(j.look.edge_spp);
  if (!(o.noise >= 0 && o.noise < 10)) return "--noise must be between 0 (off) and 10";
  if (!(o.time_limit >= 0 && o.time_limit < 1e7)) return "--time-limit must be 0 (none) or a number of seconds";
  const std::filesystem::path extension = std::filesystem::path(o.output).extension();
  j.exr = extension == ".exr" || extension == ".EXR";
  j.image.with_alpha = o.transparent || j.catcher;
  j.image.png_bits = o.png_bits;
  j.image.tone = j.look.tone;
  j.image.exposure = j.look.exposure;
  ExrOptions& exr = j.image.exr;
  if (std::string err = parse_aov_list(o.aov, exr.aovs); !err.empty()) return err;
  exr.full_float = o.exr_float;
  exr.compression = o.exr_compression;
  if (!is_exr_compression(o.exr_compression))
    return "--exr-compression expects none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa or dwab, found '" +
           o.exr_compression + "'";
  if (j.exr && !exr.aovs.empty() && !is_lossless_exr_compression(o.exr_compression))
    return "--exr-compression " + o.exr_compression +
           " is lossy and would corrupt the ID and data layers; use a lossless one or --aov none";
  if (std::string err = parse_view_option(o.view, j.view); !err.empty()) return err;
  if (!o.camera_pos.empty()) {
    scene::Camera camera;
    if (std::string err = check_point_option("--camera-pos", o.camera_pos, camera.position); !err.empty()) return err;
    if (!o.look_at.empty())
      if (std::string err = check_point_option("--look-at", o.look_at, camera.look_at); !err.empty()) return err;
    if (!parse_vec3(o.up, camera.up)) return "--up expects X,Y,Z, found '" + o.up + "'";
    camera.fov_y_deg = o.fov;
    j.camera = camera;
    j.look_at_given = !o.look_at.empty();
  } else if (!o.look_at.empty()) {
    return "--look-at needs --camera-pos";
  }
  if (!(o.fov >= scene::kMinFovDeg && o.fov <= scene::kMaxFovDeg)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "--fov must be between %g and %g degrees", scene::kMinFovDeg, scene::kMaxFovDeg);
    return buf;
  }
  j.fov = o.fov;

  if (o.turntable < 0) return "--turntable must be 0 (off) or a number of frames";
  if (o.turntable > 0 && !o.camera_path.empty()) return "--turntable and --camera-path exclude each other";
  if (o.turntable > 0 && j.camera) return "--turntable and --camera-pos exclude each other";
  // A BVH file is a skeleton with its motion: it animates as --anim does.
  const bool motion_file = skel::is_bvh_path(o.file);
  const bool animated = !o.anim.empty() || motion_file;
  if (motion_file && !o.anim.empty()) return "--anim: '" + o.file + "' is a BVH file, which carries its own motion";
  if (std::string err = make_bvh_import(o.scale, o.up_axis, j.bvh); !err.empty()) return err;
  if (!motion_file && (o.scale != 1 || o.up_axis != "y"))
    return "--scale and --up-axis read BVH files; '" + o.file + "' is not one";
  if (o.follow && !animated) return "--follow needs --anim (or a BVH file)";
  if (o.follow && (o.turntable > 0 || !o.camera_path.empty() || j.camera))
    return "--follow excludes --turntable, --camera-path and --camera-pos";
  if (std::string err = check_follow_smooth(o.follow_smooth); !err.empty()) return err;
  if (!(o.elevation > -90 && o.elevation < 90)) return "--elevation must be between -90 and 90 degrees";
  if (!(std::abs(o.start_angle) <= kMaxTurntableDegrees))
    return "--start-angle must be a finite number of degrees, at most 1e6 either way";
  if (!(std::abs(o.degrees) <= kMaxTurntableDegrees))
    return "--degrees must be a finite number of degrees, at most 1e6 either way";
  if (!(o.distance >= 0 && o.distance <= scene::kMaxCoordinate)) return "--distance must be 0 (fitted) or a length up to 1e15";
  if (!std::isnan(o.fps) && !(o.fps > 0 && o.fps <= 10000)) return "--fps must be positive";
  if (!(o.shutter >= 0 && o.shutter <= 1)) return "--shutter must be between 0 and 1 (a fraction of a frame)";
  if (!o.contact_sheet.empty() && image_kind_for(o.contact_sheet) != ImageKind::kDisplay)
    return "--contact-sheet expects a .png, .jpg or .tif file, found '" + o.contact_sheet + "'";
  if (!o.movie.empty())
    if (std::string err = check_movie_path(o.movie); !err.empty()) return "--movie: " + err;
  if (o.shutter > 0 && !animated) return "--shutter needs --anim or a BVH file (nothing else moves)";
  if (o.boxes && o.skin.empty()) return "--boxes needs --skin (without a mesh the boxes are drawn anyway)";
  // --time: one still of the animation at that time, not a sequence.
  if (!std::isnan(o.time)) {
    if (!animated) return "--time needs --anim (or a BVH file)";
    if (!std::isfinite(o.time)) return "--time must be a finite number of seconds";
    if (!o.time_range.empty()) return "--time and --time-range exclude each other";
    j.time = o.time;
  }
  if (animated && !o.time_range.empty()) {
    if (!parse_time_range(o.time_range, j.time_range[0], j.time_range[1]))
      return "--time-range expects T0-T1 in seconds, found '" + o.time_range + "'";
    j.time_range_given = true;
  }
  if (!o.chunk.empty()) {
    if (!parse_chunk(o.chunk, j.chunk, j.chunks))
      return "--chunk expects K/N with 1 <= K <= N <= 1000000 (the K-th of N parts), found '" + o.chunk + "'";
  }
  if (o.assemble && j.chunks) return "--assemble checks every frame; it excludes --chunk";
  if (o.assemble && o.force) return "--assemble renders nothing; it excludes --force";
  if (o.progress_format != "text" && o.progress_format != "json")
    return "--progress-format expects text or json, found '" + o.progress_format + "'";
  j.json_progress = o.progress_format == "json";
  j.no_pipeline = o.no_pipeline;
  j.assemble = o.assemble;
  j.max_memory = o.max_memory_bytes;
  if (image_bytes(j) > j.max_memory)
    // Refuse what would not fit before allocating it: the film and the
    // image buffers grow with the pixels.
    return memory_refusal("a " + std::to_string(o.width) + "x" + std::to_string(o.height) + " image", image_bytes(j),
                          j.max_memory);

  j.turntable.frames = o.turntable;
  j.turntable.elevation_deg = o.elevation;
  j.turntable.start_angle_deg = o.start_angle;
  j.turntable.degrees = o.degrees;
  j.turntable.distance = o.distance;
  j.follow = o.follow;
  j.follow_smooth = o.follow_smooth;
  j.fps_given = !std::isnan(o.fps);
  j.fps = j.fps_given ? o.fps : 24;
  j.shutter = o.shutter;
  j.frames = o.frames;
  j.frame_step = o.frame_step;
  j.start_frame = o.start_frame;
  j.file = o.file;
  j.skin = o.skin;
  j.anim = o.anim;
  j.env = o.env;
  j.camera_path = o.camera_path;
  j.shape = o.shape;
  j.strict = o.strict;
  j.pose = o.pose;
  j.spp = o.spp;
  j.seed = o.seed;
  j.threads = o.threads;
  j.transparent = o.transparent;
  j.boxes = o.boxes;
  j.noise = o.noise;
  j.time_limit = o.time_limit;
  j.output = o.output;
  j.contact_sheet = o.contact_sheet;
  j.movie = o.movie;
  j.camera_chan = o.camera_chan;
  if (!o.camera_chan.empty())
    if (std::string err = check_chan_output(o.camera_chan); !err.empty()) return err;
  j.force = o.force;
  j.quiet = o.quiet;
  j.command_line = o.command_line;
  job = std::move(j);
  return {};
}

double frame_rate(const RenderJob& job, const RenderInputs& in) {
  if (!job.fps_given && in.animation && in.animation->sampled) return 1.0 / in.animation->sampled->frame_time;
  return job.fps;
}

std::optional<RenderInputs> load_render_inputs(const RenderJob& job, LoadReport& report) {
  RenderInputs in;
  auto fail = [&](const std::string& error) -> std::optional<RenderInputs> {
    report.error = error;
    return std::nullopt;
  };
  if (!job.env.empty()) {
    std::string why;
    // Decoding is checked against --max-memory from the header, before any texel is read.
    in.environment = Texture::load(job.env, job.max_memory, why);
    if (!in.environment) return fail(job.env + ": error: --env: " + why);
    // The map (12 bytes a texel) and its sampling tables stay through the render.
    const int w = in.environment->width(), h = in.environment->height();
    if (std::string err = over_memory("an environment map of " + std::to_string(w) + "x" + std::to_string(h) +
                                          " texels with its sampling tables at this size",
                                      uint64_t(w) * uint64_t(h) * 12u + EnvDistribution::table_bytes(w, h), job);
        !err.empty())
      return fail(job.env + ": error: --env: " + err);
    in.env_distribution = std::make_shared<const EnvDistribution>(*in.environment);
  }
  if (skel::is_bvh_path(job.file)) {
    if (!job.anim.empty()) return fail(job.anim + ": error: --anim: '" + job.file + "' is a BVH file, which carries its own motion");
    std::optional<skel::MotionCapture> capture =
        load_motion_capture_file(job.file, job.strict, job.max_memory, job.shape, job.bvh, report);
    if (!capture) return std::nullopt;
    in.skeleton = std::move(capture->skeleton);
    in.animation = std::move(capture->animation);
  } else {
    std::optional<skel::Skeleton> skeleton = load_skeleton_file(job.file, job.strict, job.max_memory, job.shape, report);
    if (!skeleton) return std::nullopt;
    in.skeleton = std::move(*skeleton);
  }
  // Bones draw up to two pieces a joint (one per child, a cube at a leaf),
  // each an instance with its matrices: counted as a joint each.
  const size_t joints = in.skeleton.joints.size();
  const size_t drawn = std::max(joints, skel::DrawnShape(in.skeleton).piece_count());
  const std::string what = drawn > joints ? std::to_string(joints) + " joints (" + std::to_string(drawn) +
                                                " bones and tips) at this size"
                                          : std::to_string(joints) + " joints at this size";
  const int steps = job.shutter > 0 ? kMotionSteps : 1;
  if (std::string err = over_memory(what, uint64_t(drawn) * kBytesPerJoint * uint64_t(steps), job); !err.empty())
    return fail("skelray render: error: " + err);
  in.pose.resize(job.pose.size());
  for (size_t i = 0; i < job.pose.size(); ++i)
    if (std::string err = parse_pose_setting(job.pose[i], in.skeleton, in.pose[i]); !err.empty())
      return fail("skelray render: error: " + err);
  if (!job.skin.empty()) {
    in.skin = load_skin_file(job.skin, job.strict, in.skeleton, job.max_memory, report);
    if (!in.skin) return std::nullopt;
    const uint64_t need = uint64_t(in.skin->positions.size()) * (kBytesPerSkinVertex + kBytesPerSkinVertexStep * uint64_t(steps));
    if (std::string err = over_memory("a mesh of " + std::to_string(in.skin->positions.size()) + " vertices at this size",
                                      need, job);
        !err.empty())
      return fail("skelray render: error: " + err);
    if (!in.skin->texture.empty()) {
      // A texture that cannot be used is a warning: the mesh renders in its plain colour.
      std::string problem;
      if (in.skin->texcoords.empty()) problem = "the mesh has no texcoords block to map it with";
      else if (in.skin_texture = Texture::load(in.skin->texture, job.max_memory, problem); !in.skin_texture && problem.empty())
        problem = "unreadable";
      if (!problem.empty()) {
        const std::string message = job.skin + ":" + std::to_string(in.skin->texture_loc.line) + ":" +
                                    std::to_string(in.skin->texture_loc.column) + ": " +
                                    (job.strict ? "error" : "warning") + ": cannot use texture '" + in.skin->texture +
                                    "': " + problem + "; the mesh renders untextured";
        if (job.strict) return fail(message);
        report.warnings.push_back(message);
      }
    }
  }
  if (!job.anim.empty()) {
    in.animation = load_animation_file(job.anim, job.strict, in.skeleton, report);
    if (!in.animation) return std::nullopt;
  }
  if (!job.camera_path.empty()) {
    skel::Diagnostics diag;
    in.camera_path = load_camera_path(job.camera_path, frame_rate(job, in), diag, job.max_memory);
    add_diagnostics(diag, job.camera_path, report);
    if (!in.camera_path) return std::nullopt;
  }
  return in;
}

namespace {

// Stage 3's result: the frames to render, and what every frame's camera
// and the scene's ground need to know about all of them.
struct FramePlan {
  int count = 1;        // frames in the sequence (this run renders `frames` of them)
  bool sequence = false;
  std::vector<FrameSpec> frames = {};  // this run's: the selection, or --chunk's part of it
  size_t selected = 0;                 // the frames --frames and --frame-step select
  int steps = 1;        // poses over each frame's shutter
  double t0 = 0;        // the animation time of frame index 0
  skel::Bounds all = {};                // every drawn point of every frame
  std::vector<glm::dvec3> corners = {}; // the same, at most kMaxFramingPoints of them
  mutable std::optional<FollowPath> follow = {};  // memoizes the centres it is asked for
  scene::Camera follow_framing = {};
  Turntable turntable = {};
  scene::Camera still = {};
};

// The file frame `f` is written to: its name from the pattern in a
// sequence, the output itself for a still.
std::string output_file(const RenderJob& job, const FramePlan& plan, const FrameSpec& f) {
  return plan.sequence ? frame_path(job.output, f.number) : job.output;
}

}  // namespace

// The pose of frame time `t`: the animation's there (or the file's), with the job's settings over it.
skel::Pose pose_at(const RenderInputs& in, double t) {
  skel::Pose pose = skel::rest_pose(in.skeleton);
  if (in.animation) skel::sample_animation(*in.animation, t, in.skeleton, pose);
  for (const PoseSetting& p : in.pose) skel::set_dof(pose, in.skeleton, p.joint, p.dof, p.value);
  return pose;
}

namespace {

// The world matrices of frame `index` over its shutter (several steps for motion blur).
scene::PoseSteps pose_steps(const RenderJob& job, const RenderInputs& in, const FramePlan& plan, int index) {
  scene::PoseSteps out;
  for (int k = 0; k < plan.steps; ++k) {
    const double shutter_time = plan.steps > 1 ? job.shutter / job.fps * double(k) / double(plan.steps - 1) : 0.0;
    out.push_back(skel::world_from_joints(in.skeleton, pose_at(in, plan.t0 + double(index) / job.fps + shutter_time)));
  }
  return out;
}

// Calls `visit` with every point drawn in a pose: box corners, skinned vertices.
template <typename Visit>
void visit_drawn(const RenderJob& job, const RenderInputs& in, const std::vector<glm::dmat4>& world, Visit&& visit) {
  if (!in.skin || job.boxes)
    for (const glm::dvec3& c : skel::all_box_corners(in.skeleton, world)) visit(c);
  if (!in.skin) return;
  std::vector<glm::vec3> skinned, skinned_normals;
  skel::skin_vertices(*in.skin, world, skinned, skinned_normals);
  for (const glm::vec3& v : skinned) visit(glm::dvec3(v));
}

// The camera of frame `index`.
scene::Camera camera_for(const RenderJob& job, const RenderInputs& in, const FramePlan& plan, int index) {
  if (job.turntable.frames > 0) return turntable_camera(plan.turntable, plan.all.center(), index, job.fov);
  if (plan.follow) return follow_camera(plan.follow_framing, plan.follow->at_frame(plan.t0, index));
  if (in.camera_path) return camera_at(*in.camera_path, double(index));
  return plan.still;
}

// Stage 3: which frames, their bounds and cameras, every output checked.
// Messages go to stderr; nullopt with `exit` set if the job cannot run.
std::optional<FramePlan> plan_frames(const RenderJob& job, const RenderInputs& in, int& exit) {
  FramePlan plan;
  auto refuse = [&](const std::string& message) -> std::optional<FramePlan> {
    exit = bad_option(message);
    return std::nullopt;
  };
  plan.steps = job.shutter > 0 ? kMotionSteps : 1;
  double t1 = 0;
  if (in.animation) {
    plan.t0 = in.animation->range_start;
    t1 = in.animation->range_end;
    if (job.time_range_given) plan.t0 = job.time_range[0], t1 = job.time_range[1];
    if (job.time) plan.t0 = t1 = *job.time;
  }
  // The frames: a turntable's N, the animation's span at --fps, or the
  // camera path's keys; a still otherwise.
  // Counted in double: a key at frame 1e300 must be refused, not wrapped
  // round an int.
  double frame_count = 1;
  if (job.turntable.frames > 0) frame_count = job.turntable.frames;
  else if (in.animation) frame_count = std::floor((t1 - plan.t0) * job.fps + 1e-9) + 1;
  else if (in.camera_path) frame_count = std::ceil(in.camera_path->keys.back().frame - 1e-9) + 1;
  if (!(frame_count >= 1 && frame_count <= kMaxFrames)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "the sequence would have %.6g frames (expected 1 to %.0f)", frame_count, kMaxFrames);
    return refuse(buf);
  }
  plan.count = int(frame_count);
  plan.sequence = plan.count > 1 || has_frame_pattern(job.output) || job.turntable.frames > 0 ||
                  (in.animation && !job.time) || in.camera_path;
  if (std::string err = select_frames(plan.count, job.start_frame, job.frame_step, job.frames, plan.frames); !err.empty())
    return refuse(err);
  plan.selected = plan.frames.size();
  if (!plan.sequence && job.chunks) return refuse("--chunk splits a sequence's frames; this render is a still");
  if (!plan.sequence && job.assemble) return refuse("--assemble checks a sequence's frames; this render is a still");
  if (!plan.sequence && !job.movie.empty()) return refuse("--movie makes a movie of a sequence's frames; this render is a still");
  if (!job.movie.empty())
    if (std::string err = over_memory("a movie at this size", movie_bytes(job.movie, job.width, job.height), job);
        !err.empty())
      return refuse("--movie: " + err);
  if (!plan.sequence) {
    const std::filesystem::path dir = std::filesystem::path(job.output).parent_path();
    std::error_code ec;
    if (!dir.empty() && !std::filesystem::is_directory(dir, ec))
      return refuse("cannot write '" + job.output + "': folder '" + dir.string() + "' does not exist");
  }
  if (plan.sequence)
    if (std::string err = check_frame_names(job.output, plan.frames.front().number, plan.frames.back().number);
        !err.empty())
      return refuse(err);
  if (!job.contact_sheet.empty()) {
    // The sheet is made after the frames, with the film still held: refuse
    // it now rather than after the render.
    const ContactSheetLayout layout = contact_sheet_layout(plan.frames.size(), job.width, job.height);
    if (std::string err = over_memory("a contact sheet of " + std::to_string(plan.frames.size()) + " frames at this size",
                                      contact_sheet_bytes(layout, job.width, job.height), job);
        !err.empty())
      return refuse(err);
  }
  {
    // Nothing written may replace an input or another output of this run.
    std::vector<std::pair<std::string, std::string>> inputs = {{"the skeleton", job.file}, {"--anim", job.anim},
                                                               {"--skin", job.skin}, {"--env", job.env},
                                                               {"--camera-path", job.camera_path}};
    if (in.skin && !in.skin->texture.empty()) inputs.push_back({"the skin's texture", in.skin->texture});
    auto clash = [&](const std::string& out) -> std::string {
      for (const auto& [what, path] : inputs)
        if (!path.empty() && same_file(out, path))
          return "'" + out + "' is " + what + " ('" + path + "'); it would be overwritten";
      return {};
    };
    if (!job.contact_sheet.empty())
      if (std::string err = clash(job.contact_sheet); !err.empty()) return refuse("--contact-sheet " + err);
    if (!job.camera_chan.empty())
      if (std::string err = clash(job.camera_chan); !err.empty()) return refuse("--camera-chan " + err);
    if (!job.movie.empty()) {
      if (std::string err = clash(job.movie); !err.empty()) return refuse("--movie " + err);
      if (!job.contact_sheet.empty() && same_file(job.movie, job.contact_sheet))
        return refuse("--movie and --contact-sheet name the same file '" + job.movie + "'");
    }
    for (const FrameSpec& f : plan.frames) {
      const std::string p = output_file(job, plan, f);
      if (std::string err = clash(p); !err.empty()) return refuse(err);
      if (!job.camera_chan.empty() && same_file(job.camera_chan, p))
        return refuse("--camera-chan '" + job.camera_chan + "' is frame " + std::to_string(f.number) + " of the sequence; it would overwrite it");
      if (!job.movie.empty() && same_file(job.movie, p))
        return refuse("--movie '" + job.movie + "' is frame " + std::to_string(f.number) + " of the sequence; it would overwrite it");
      if (!job.contact_sheet.empty() && same_file(job.contact_sheet, p))
        return refuse("--contact-sheet '" + job.contact_sheet + "' is frame " + std::to_string(f.number) +
                      " of the sequence; it would overwrite it");
    }
  }

  // Every frame's visible points (box corners, skinned vertices): the
  // ground and the framing must suit them all (the ground stays put, the
  // camera does not jump).
  auto add_point = [&](const glm::dvec3& c) {
    plan.all.extend(c);
    if (plan.corners.size() < kMaxFramingPoints) plan.corners.push_back(c);
  };
  // All of the sequence's frames, not only those --frames, --frame-step or
  // --chunk select: a part of a sequence renders the bytes the whole does.
  for (int i = 0; i < (in.animation ? plan.count : 1); ++i)
    for (const auto& world : pose_steps(job, in, plan, in.animation ? i : plan.frames.front().index))
      visit_drawn(job, in, world, add_point);

  // --follow: the camera tracks the smoothed centre of what is drawn, and
  // is framed once on every frame of the sequence (not only those this run
  // renders) about that centre, so the figure keeps its size on screen.
  if (job.follow) {
    auto centre_at = [&](double time) {
      skel::Bounds b;
      visit_drawn(job, in, skel::world_from_joints(in.skeleton, pose_at(in, time)), [&](const glm::dvec3& p) { b.extend(p); });
      return b.empty() ? glm::dvec3(0) : b.center();
    };
    // Reflected past the file's range or the sequence's span, whichever reaches further: a
    // --time-range beyond the range follows the extrapolated motion, and a
    // --time still tracks the centre a sequence frame at that time tracks
    // (framed on its own pose, not on a sequence's).
    plan.follow.emplace(centre_at, std::min(in.animation->range_start, plan.t0), std::max(in.animation->range_end, t1),
                        job.fps, job.follow_smooth);
    std::vector<glm::dvec3> relative, pose_points;
    for (int i = 0; i < plan.count; ++i) {
      const glm::dvec3 centre = plan.follow->at_frame(plan.t0, i);  // every centre the frames' cameras need, now
      for (const auto& world : pose_steps(job, in, plan, i)) {
        pose_points.clear();
        visit_drawn(job, in, world, [&](const glm::dvec3& p) {
          plan.all.extend(p);  // the ground and the ray offsets too suit the whole sequence, whichever frames run
          pose_points.push_back(p - centre);
        });
        if (relative.size() + pose_points.size() <= kMaxFramingPoints) {
          relative.insert(relative.end(), pose_points.begin(), pose_points.end());
          continue;
        }
        // Past 4M points a pose gives its bounds' corners: a looser fit, never a figure cut off.
        skel::Bounds b;
        for (const glm::dvec3& p : pose_points) b.extend(p);
        for (int c = 0; c < 8 && !b.empty(); ++c)
          relative.push_back({c & 1 ? b.max.x : b.min.x, c & 2 ? b.max.y : b.min.y, c & 4 ? b.max.z : b.min.z});
      }
    }
    plan.follow_framing = scene::frame_points(relative, job.view, job.width, job.height, job.fov);
  }

  // Embree works in float: a skeleton reaching beyond it (a 1e39 offset
  // loads as a double) cannot be traced; say so instead of handing Embree
  // infinities.
  if (!plan.all.empty()) {
    const skel::Bounds& a = plan.all;
    const double reach = std::max({std::abs(a.min.x), std::abs(a.min.y), std::abs(a.min.z), std::abs(a.max.x),
                                   std::abs(a.max.y), std::abs(a.max.z)});
    if (!std::isfinite(reach) || reach > scene::kMaxCoordinate) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%g", reach);
      std::fprintf(stderr, "%s: error: expected box corners within +-%g of the origin to render, found %s\n",
                   job.file.c_str(), scene::kMaxCoordinate, buf);
      exit = kExitBadInput;
      return std::nullopt;
    }
  }
  plan.turntable = job.turntable;
  if (job.turntable.frames > 0 && job.turntable.distance == 0)
    plan.turntable.distance =
        fit_turntable_distance(plan.turntable, plan.all.center(), plan.corners, job.width, job.height, job.fov);
  if (job.camera) {
    plan.still = *job.camera;
    if (!job.look_at_given && !plan.all.empty()) plan.still.look_at = plan.all.center();
  } else if (!in.camera_path && job.turntable.frames == 0) {
    plan.still = scene::frame_points(plan.corners, job.view, job.width, job.height, job.fov);
  }
  // Every frame's camera is checked before the first frame is written (a
  // camera-path key at 1e30, a turntable fitted beyond the bound).
  for (const FrameSpec& f : plan.frames) {
    scene::CameraFrame frame;
    if (std::string err = scene::make_camera_frame(camera_for(job, in, plan, f.index), job.width, job.height, frame);
        !err.empty())
      return refuse(plan.sequence ? "frame " + std::to_string(f.number) + ": " + err : err);
  }
  // --chunk: this run's part of the frames, planned (framed, checked) as
  // the whole sequence is, so every part renders its frames as one run of
  // all of them would.
  if (job.chunks) plan.frames = chunk_of(plan.frames, job.chunk, job.chunks);
  return plan;
}

// What every frame renders with: the scene view (surfaces, environment,
// Cryptomatte IDs), the render settings and the image's Cryptomatte names.
void set_up_render(const RenderJob& job, const RenderInputs& in, const scene::SkeletonScene& sc, StopRequest& stop,
                   SceneView& sv, RenderSettings& st, ImageOptions& image) {
  sv.scene = &sc;
  sv.lighting = job.look.lighting;
  sv.environment = in.environment.get();
  sv.env_distribution = in.env_distribution.get();
  sv.skin_texture = in.skin_texture.get();
  st.width = job.width;
  st.height = job.height;
  st.spp = job.spp;
  st.seed = job.seed;
  st.threads = job.threads;
  st.transparent = job.transparent;
  st.shadow_catcher = job.catcher;
  apply_look(job.look, st);
  st.noise = float(job.noise);
  st.cancel = &stop.requested;
  st.aovs = st.aovs || (job.exr && !image.exr.aovs.empty());  // --denoise's guides are AOVs too
  if (!st.aovs) return;
  // Cryptomatte: joint names (made distinct), and the limb each joint belongs to.
  const std::vector<std::string> names = crypto_joint_names(in.skeleton);
  const std::vector<std::string> limbs = limb_names(in.skeleton);
  for (size_t i = 0; i < in.skeleton.joints.size(); ++i) {
    sv.crypto_joint_ids[0].push_back(crypto_id(names[i]));
    sv.crypto_joint_ids[1].push_back(crypto_id(limbs[i]));
  }
  image.exr.crypto_names[0] = names;
  image.exr.crypto_names[1] = limbs;
  if (job.ground && !job.catcher) {
    for (int key = 0; key < 2; ++key) {
      sv.crypto_ground_id[key] = crypto_id(kCryptoGroundName);
      image.exr.crypto_names[key].push_back(kCryptoGroundName);
    }
  }
}

// ", denoised in 0.042 s" where the frame was denoised, else "".
std::string denoise_text(double seconds) {
  if (!(seconds > 0)) return {};
  char buf[48];
  std::snprintf(buf, sizeof buf, ", denoised in %.3f s", seconds);
  return buf;
}

// --time-limit: a 16-spp pilot gives the rate; the frame is then rendered
// at the largest power-of-two spp (up to --spp) whose time fits what is left.
int spp_within_time_limit(const RenderJob& job, const SceneView& sv, const RenderSettings& st) {
  RenderSettings pilot = st;
  pilot.spp = std::min(16, st.spp);
  pilot.edge_spp = edge_samples(job.look, pilot.spp);
  RenderStats ps;
  render(sv, pilot, ps);
  const double per_sample = ps.seconds / pilot.spp, left = job.time_limit - ps.seconds;
  int spp = 1;
  while (spp * 2 <= st.spp && per_sample * (spp * 2) <= left) spp *= 2;
  if (!job.quiet)
    std::fprintf(stderr, "skelray: --time-limit %.3g s: %d spp (pilot %.3f s for %d)\n", job.time_limit, spp,
                 ps.seconds, pilot.spp);
  return spp;
}

// The contact sheet and the movie of a sequence's frames, once they are
// all on disk: the exit code, kExitOk when both (those asked for) are
// written. Linear frames get the PNG frames' display transform in both.
int write_sheet_and_movie(const RenderJob& job, const FramePlan& plan, const ImageOptions& image, StopRequest& stop,
                          int complete) {
  std::vector<std::string> files, labels;
  for (const FrameSpec& f : plan.frames) {
    files.push_back(output_file(job, plan, f));
    labels.push_back(std::to_string(f.number));
  }
  auto stopped = [&](const char* what) {
    std::fprintf(stderr, "skelray: %s; no %s written, %d frame%s complete\n", stop_text(stop.signal), what, complete,
                 complete == 1 ? "" : "s");
    return 128 + stop.signal;
  };
  if (!job.contact_sheet.empty()) {
    ContactSheetOptions sheet;
    sheet.exposure = image.exposure;
    sheet.tone = image.tone;
    sheet.max_memory = job.max_memory;
    sheet.cancel = &stop.requested;
    sheet.labels = labels;
    if (std::string err = write_contact_sheet(files, job.contact_sheet, sheet); !err.empty())
      return stop.requested ? stopped("contact sheet") : failure(err);
  }
  if (!job.movie.empty()) {
    MovieOptions movie;
    movie.fps = job.fps;
    movie.exposure = image.exposure;
    movie.tone = image.tone;
    movie.max_memory = job.max_memory;
    movie.cancel = &stop.requested;
    const auto t0 = std::chrono::steady_clock::now();
    if (std::string err = write_movie(files, job.movie, movie); !err.empty())
      return stop.requested ? stopped("movie") : failure(err);
    if (!job.quiet)
      std::fprintf(stderr, "skelray: wrote %s (%zu frames at %g fps) in %.2f s\n", job.movie.c_str(), files.size(),
                   job.fps, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return kExitOk;
}

// --assemble: every frame of the sequence must exist and read whole.
// Returns the exit code: kExitFailure naming what is missing or broken.
int check_frames_whole(const RenderJob& job, const FramePlan& plan) {
  std::vector<std::string> problems;
  for (const FrameSpec& f : plan.frames) {
    const std::string path = frame_path(job.output, f.number);
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) problems.push_back("frame " + std::to_string(f.number) + " is missing (" + path + ")");
    else if (std::string broken = check_image_whole(path); !broken.empty())
      problems.push_back("frame " + std::to_string(f.number) + " does not read whole (" + broken + ")");
  }
  if (problems.empty()) {
    if (!job.quiet) std::fprintf(stderr, "skelray: all %zu frames read whole\n", plan.frames.size());
    return kExitOk;
  }
  std::string listed;
  for (size_t i = 0; i < problems.size() && i < 5; ++i) listed += (i ? "; " : "") + problems[i];
  if (problems.size() > 5) listed += "; and " + std::to_string(problems.size() - 5) + " more";
  std::fprintf(stderr, "skelray: error: %zu of %zu frames cannot be assembled: %s\n", problems.size(), plan.frames.size(),
               listed.c_str());
  return kExitFailure;
}

// A frame written on a thread of its own while the next one renders (at
// most one at a time), and what to report once it is on disk.
struct WriteResult {
  std::string error = {};  // "" once written
  double seconds = 0;      // the write's own time
};
struct PendingWrite {
  std::future<WriteResult> result;
  int number = 0;
  std::string path = {};
  double render_seconds = 0;
  std::string line = {};  // the frame's line for stderr, printed once written
};

}  // namespace

std::optional<FrameList> list_frames(const RenderJob& job_given, const RenderInputs& in, int& exit) {
  RenderJob job = job_given;
  job.fps = frame_rate(job_given, in);
  exit = kExitOk;
  const std::optional<FramePlan> plan = plan_frames(job, in, exit);
  if (!plan) return std::nullopt;
  FrameList list;
  list.sequence = plan->sequence;
  for (const FrameSpec& f : plan->frames) {
    list.numbers.push_back(f.number);
    list.paths.push_back(output_file(job, *plan, f));
  }
  return list;
}

namespace {

// --camera-chan: the camera of every frame the plan holds, as Nuke .chan
// lines, written atomically once the frames are. A --chunk part holds
// only its frames, so the assembly run (--assemble) writes the file, as
// it makes the contact sheet and movie.
int write_camera_chan(const RenderJob& job, const RenderInputs& in, const FramePlan& plan) {
  if (job.camera_chan.empty()) return kExitOk;
  std::string text;
  for (const FrameSpec& f : plan.frames) {
    const scene::Camera cam = camera_for(job, in, plan, f.index);
    scene::CameraFrame frame;  // plan_frames made each one already
    if (std::string err = scene::make_camera_frame(cam, job.width, job.height, frame); !err.empty())
      return bad_option("frame " + std::to_string(f.number) + ": " + err);
    text += chan_line(f.number, frame, cam.fov_y_deg);
  }
  if (std::string err = write_file_atomically(job.camera_chan, text); !err.empty()) return failure(err);
  if (!job.quiet) std::fprintf(stderr, "skelray: wrote %s (%zu cameras)\n", job.camera_chan.c_str(), plan.frames.size());
  return kExitOk;
}

}  // namespace

int run_render_job(const RenderJob& job_given, const RenderInputs& in, StopRequest& stop) {
  RenderJob job = job_given;
  job.fps = frame_rate(job_given, in);
  const int64_t run_began = int64_t(std::time(nullptr));
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  int exit = kExitOk;
  const std::optional<FramePlan> planned = plan_frames(job, in, exit);
  if (!planned) return exit;
  const FramePlan& plan = *planned;
  const bool sequence = plan.sequence;
  JsonProgress events(job.json_progress);
  events.start(plan.frames.size(), plan.selected, job.chunk, job.chunks);
  int rendered = 0, skipped = 0, elsewhere = 0;
  auto done = [&](int code) {
    events.done(rendered, skipped, elsewhere, std::chrono::duration<double>(Clock::now() - start).count(), code);
    return code;
  };
  if (plan.frames.empty()) {  // only a chunk can be: more parts than frames
    if (!job.quiet)
      std::fprintf(stderr, "skelray: chunk %d/%d has no frames (the sequence has %zu); nothing to render\n", job.chunk,
                   job.chunks, plan.selected);
    return done(kExitOk);
  }
  ImageOptions image = job.image;
  // The contact sheet and movie of a chunked sequence wait for the
  // assembly run, which sees every part's frames.
  const bool assembles = !job.contact_sheet.empty() || !job.movie.empty();
  if (assembles && job.chunks && !job.quiet)
    std::fprintf(stderr, "skelray: --chunk: the contact sheet and movie are left to the assembly run (--assemble)\n");
  if (!job.camera_chan.empty() && job.chunks && !job.quiet)
    std::fprintf(stderr, "skelray: --chunk: --camera-chan is left to the assembly run (--assemble)\n");
  if (job.assemble) {
    if (int code = check_frames_whole(job, plan); code != kExitOk) return done(code);
    if (int code = write_camera_chan(job, in, plan); code != kExitOk) return done(code);
    return done(write_sheet_and_movie(job, plan, image, stop, 0));
  }

  scene::EmbreeDevice device;
  scene::SkeletonScene sc;
  scene::SceneOptions scene_options;
  scene_options.ground = job.ground;
  scene_options.time_steps = plan.steps;
  scene_options.dynamic = sequence;
  scene_options.fit_bounds = plan.all;
  scene_options.skin = in.skin ? &*in.skin : nullptr;
  scene_options.boxes = !in.skin || job.boxes;
  if (std::string err = scene::build_scene(device, in.skeleton, pose_steps(job, in, plan, plan.frames.front().index),
                                           scene_options, sc);
      !err.empty())
    return done(failure(err));

  SceneView sv;
  RenderSettings st;
  set_up_render(job, in, sc, stop, sv, st, image);

  std::set<std::string> cleaned_folders;  // folders already made and rid of stale temporary files
  double update_seconds = 0, render_seconds = 0, write_seconds = 0;
  uint64_t rays = 0;
  // Frame N is written while frame N+1 renders into the other film, where
  // the memory bound holds two; each film's storage is reused.
  const bool pipelined = !job.no_pipeline && plan.frames.size() > 1 && image_bytes(job) <= job.max_memory / 2;
  Film films[2];
  DenoiseBuffers denoise_buffers;  // one for every frame: allocated and first touched once
  int slot = 0;
  std::optional<PendingWrite> pending;
  // Waits for the frame in flight; "" or why it could not be written.
  auto finish_write = [&]() -> std::string {
    if (!pending) return {};
    PendingWrite w = std::move(*pending);
    pending.reset();
    const WriteResult r = w.result.get();
    if (!r.error.empty()) return r.error;
    write_seconds += r.seconds;
    ++rendered;
    events.written(w.number, w.path, w.render_seconds, r.seconds);
    if (!w.line.empty()) std::fputs(w.line.c_str(), stderr);
    return {};
  };
  for (size_t n = 0; n < plan.frames.size(); ++n) {
    const FrameSpec& f = plan.frames[n];
    const std::string out_path = output_file(job, plan, f);
    // A sequence's frame is claimed before it is rendered, so renders into
    // one folder share the frames; one that exists and reads whole is kept
    // (a truncated or empty one is rendered again).
    auto claim = std::make_shared<FrameClaim>();
    if (sequence) {
      const std::string folder = std::filesystem::path(out_path).parent_path().string();
      if (cleaned_folders.insert(folder).second) {
        std::error_code ec;
        if (!folder.empty() && !std::filesystem::is_directory(folder, ec)) {
          std::filesystem::create_directories(folder, ec);
          if (ec) return done(failure("cannot make the folder '" + folder + "' of '" + out_path + "': " + ec.message()));
        }
        const int stale = remove_stale_temporaries(folder, run_began);
        if (stale > 0 && !job.quiet)
          std::fprintf(stderr, "skelray: removed %d temporary file%s left by an interrupted render in '%s'\n", stale,
                       stale == 1 ? "" : "s", folder.empty() ? "." : folder.c_str());
      }
      std::string why;
      const FrameClaim::Result claimed = claim->claim(out_path, why);
      if (claimed == FrameClaim::Result::kFailed) return done(failure(why));
      if (claimed == FrameClaim::Result::kHeldElsewhere) {
        ++elsewhere;
        events.skipped(f.number, out_path, "elsewhere");
        if (!job.quiet)
          std::fprintf(stderr, "skelray: frame %d is being rendered by another process, skipped (%s)\n", f.number,
                       out_path.c_str());
        continue;
      }
      std::error_code ec;
      if (!job.force && std::filesystem::exists(out_path, ec)) {
        if (std::string broken = check_image_whole(out_path); broken.empty()) {
          ++skipped;
          events.skipped(f.number, out_path, "exists");
          if (!job.quiet)
            std::fprintf(stderr, "skelray: frame %d exists, skipped (%s); --force re-renders\n", f.number,
                         out_path.c_str());
          continue;
        } else {
          std::fprintf(stderr, "skelray: warning: frame %d exists but does not read whole (%s): rendering it again\n",
                       f.number, broken.c_str());
        }
      }
    }
    events.frame(f.number, out_path);
    // Only the transforms change between frames: refit and re-commit.
    const auto u0 = Clock::now();
    const scene::PoseSteps steps = pose_steps(job, in, plan, f.index);
    if (n > 0 || sequence)
      if (std::string err = scene::update_scene(device, in.skeleton, steps, sc); !err.empty()) {
        finish_write();
        return done(failure(err));
      }
    const double update = std::chrono::duration<double>(Clock::now() - u0).count();
    // The limits material colours each frame by its own pose (at its shutter's close).
    const double shut = plan.steps > 1 ? job.shutter / job.fps : 0.0;
    apply_look(job.look, in.skeleton, pose_at(in, plan.t0 + double(f.index) / job.fps + shut), sv);
    const scene::Camera cam = camera_for(job, in, plan, f.index);
    if (std::string err = scene::make_camera_frame(cam, job.width, job.height, sv.camera); !err.empty()) {
      finish_write();
      return done(bad_option("frame " + std::to_string(f.number) + ": " + err));
    }
    // The studio preset follows the camera (a turntable keeps its lighting).
    sv.lighting = camera_lighting(job.look, sv.camera.forward);

    RenderStats stats;
    RenderSettings frame_st = st;
    if (job.time_limit > 0) {
      frame_st.spp = spp_within_time_limit(job, sv, st);
      frame_st.edge_spp = edge_samples(job.look, frame_st.spp);
    }
    Film& film = films[slot];
    {
      ProgressMeter meter(!job.quiet && !sequence && !job.json_progress);
      render(sv, frame_st, stats, film, [&](double fr, uint64_t r) {
        meter.update(fr, r);
        events.progress(f.number, fr);
      });
    }
    // Per frame, from this frame's samples alone: no reuse across frames
    // that could smear motion, so farm chunks stay independent.
    double denoise_seconds = 0;
    if (job.look.denoise && !stop.requested) {
      const auto d0 = Clock::now();
      std::string why;
      if (!denoise_film(film, render_denoise_params(), denoise_buffers, why)) {
        finish_write();
        return done(failure("frame " + std::to_string(f.number) + ": cannot denoise: " + why));
      }
      denoise_seconds = std::chrono::duration<double>(Clock::now() - d0).count();
    }
    // The frame before this one is on disk (or failed) before this one is handed over.
    const std::string before = finish_write();
    if (stop.requested) {
      if (!before.empty()) std::fprintf(stderr, "skelray: error: %s\n", before.c_str());
      std::fprintf(stderr, "skelray: %s; frame %d not written, %d frame%s complete\n", stop_text(stop.signal),
                   f.number, rendered, rendered == 1 ? "" : "s");
      return done(128 + stop.signal);
    }
    if (!before.empty()) return done(failure(before));
    if (!device.error().empty()) return done(failure(device.error()));
    ImageOptions frame_options = image;
    if (job.exr) {
      add_exr_header(job, in, cam, sv.camera, stats, frame_options.exr);
      if (job.look.denoise) frame_options.exr.floats.push_back({"skelray/denoiseTime", float(denoise_seconds)});
      if (sequence) {
        frame_options.exr.floats.push_back({"skelray/frame", float(f.number)});
        frame_options.exr.floats.push_back({"skelray/time", float(plan.t0 + double(f.index) / job.fps)});
        frame_options.exr.floats.push_back({"framesPerSecond", float(job.fps)});
      } else if (job.time) {
        frame_options.exr.floats.push_back({"skelray/time", float(*job.time)});
      }
    }
    update_seconds += update;
    render_seconds += stats.seconds;
    rays += stats.rays();
    if (stats.nonfinite_samples)
      std::fprintf(stderr, "skelray: warning: %llu non-finite samples dropped\n",
                   static_cast<unsigned long long>(stats.nonfinite_samples));
    PendingWrite w;
    w.number = f.number;
    w.path = out_path;
    w.render_seconds = stats.seconds;
    if (!job.quiet && !sequence) {
      char spp_text[64];
      if (st.noise > 0)
        std::snprintf(spp_text, sizeof spp_text, "%.1f spp on average, at most %d",
                      double(stats.samples) / (double(job.width) * job.height), frame_st.spp);
      else
        std::snprintf(spp_text, sizeof spp_text, "%d spp", frame_st.spp);
      w.line = "skelray: wrote " + out_path + " (" + std::to_string(job.width) + "x" + std::to_string(job.height) + ", " +
               spp_text + ", " + joints_summary(in.skeleton) + "): " + rate_summary(stats.seconds, stats.rays()) +
               denoise_text(denoise_seconds) + "\n";
    } else if (!job.quiet) {
      const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
      const double left = elapsed / double(n + 1) * double(plan.frames.size() - n - 1);
      std::string skin_times;
      if (in.skin) {
        char buf[96];
        std::snprintf(buf, sizeof buf, " (skinning %.2f ms, Embree %.2f ms)", sc.skin_seconds * 1e3, sc.commit_seconds * 1e3);
        skin_times = buf;
      }
      char buf[512];
      std::snprintf(buf, sizeof buf, "skelray: frame %zu/%zu (%s): scene %.2f ms%s, render %.3f s%s, %.1f s left\n",
                    n + 1, plan.frames.size(), out_path.c_str(), update * 1e3, skin_times.c_str(), stats.seconds,
                    denoise_text(denoise_seconds).c_str(), left);
      w.line = buf;
    }
    // The claim travels with the write: another process must not take the
    // frame before it is on disk.
    w.result = std::async(pipelined ? std::launch::async : std::launch::deferred,
                          [&film, out_path, frame_options, claim] {
                            const auto t0 = Clock::now();
                            WriteResult r;
                            r.error = write_image(film, out_path, frame_options);
                            r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
                            return r;
                          });
    pending = std::move(w);
    if (!pipelined)
      if (std::string err = finish_write(); !err.empty()) return done(failure(err));
    slot = pipelined ? 1 - slot : slot;
  }
  if (std::string err = finish_write(); !err.empty()) return done(failure(err));
  if (!job.chunks)
    if (int code = write_camera_chan(job, in, plan); code != kExitOk) return done(code);
  if (assembles && !job.chunks && elsewhere > 0) {
    // Frames another process holds may not exist yet: whoever renders the
    // last of them (or a rerun, or --assemble) makes the sheet and movie.
    std::fprintf(stderr, "skelray: warning: no contact sheet or movie: %d frame%s still being rendered by another process\n",
                 elsewhere, elsewhere == 1 ? " is" : "s are");
  } else if (assembles && !job.chunks) {
    if (int code = write_sheet_and_movie(job, plan, image, stop, rendered); code != kExitOk) return done(code);
  }
  if (sequence && !job.quiet) {
    const double total = std::chrono::duration<double>(Clock::now() - start).count();
    std::fprintf(stderr,
                 "skelray: %d frames rendered, %d skipped%s in %.2f s (%s); per frame: scene update %.2f ms, render %.3f s, "
                 "write %.3f s%s; %s\n",
                 rendered, skipped, elsewhere ? (", " + std::to_string(elsewhere) + " left to other processes").c_str() : "",
                 total, joints_summary(in.skeleton).c_str(), rendered ? update_seconds / rendered * 1e3 : 0.0,
                 rendered ? render_seconds / rendered : 0.0, rendered ? write_seconds / rendered : 0.0,
                 pipelined ? " (beside the next render)" : "", rate_summary(render_seconds, rays).c_str());
  }
  return done(kExitOk);
}

}  // namespace tracer
