#include <atomic>
#include <chrono>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <set>
#include <filesystem>
#include <memory>

#include <glm/geometric.hpp>

#include "scene/materials.h"
#include "skel/animation.h"
#include "skel/drawn_shape.h"
#include "tracer/atomic_file.h"
#include "tracer/camera_path.h"
#include "tracer/contact_sheet.h"
#include "tracer/frame_pattern.h"
#include "tracer/sequence.h"
#include "tracer/commands.h"
#include "tracer/cryptomatte.h"
#include "tracer/exr_camera.h"
#include "tracer/follow_camera.h"
#include "tracer/image_output.h"
#include "tracer/look.h"
#include "tracer/progress.h"
#include "tracer/render.h"
#include "tracer/texture.h"

namespace tracer {
namespace {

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
void add_exr_header(const RenderOptions& o, const skel::Skeleton& skeleton, const skel::SkinMesh* skin,
                    const scene::Camera& camera, const scene::CameraFrame& frame, const RenderStats& stats,
                    ExrOptions& exr) {
  const ExrCamera m = exr_camera(frame);
  exr.matrices.push_back({"worldToCamera", m.world_to_camera});
  exr.matrices.push_back({"worldToNDC", m.world_to_ndc});
  // The screen window lies on camera space's z = 1 plane.
  exr.floats.push_back({"screenWindowWidth", 2.0f * frame.tan_half_fov_y * frame.aspect});
  exr.floats.push_back({"pixelAspectRatio", 1.0f});
  exr.floats.push_back({"skelray/fovY", float(camera.fov_y_deg)});
  exr.floats.push_back({"renderTime", float(stats.seconds)});
  exr.strings.push_back({"skelray/version", "0.1.0"});
  exr.strings.push_back({"skelray/input", o.file});
  exr.strings.push_back({"skelray/inputHash", hash_text(skeleton.source_hash)});
  if (skin) {
    exr.strings.push_back({"skelray/skin", o.skin});
    exr.strings.push_back({"skelray/skinHash", hash_text(skin->source_hash)});
  }
  exr.strings.push_back({"skelray/spp", std::to_string(o.spp)});
  exr.strings.push_back({"skelray/seed", std::to_string(o.seed)});
  exr.strings.push_back({"skelray/commandLine", o.command_line});
  exr.strings.push_back({"skelray/depth", "planar: distance along the camera's view axis; 1e10 where nothing is hit"});
  exr.strings.push_back({"skelray/jointId", "jointId.X: joint index in file order; -1 background, -2 ground"});
  // When this frame was made (OpenImageIO writes DateTime as capDate).
  const ExrDate date = exr_date(std::time(nullptr));
  exr.strings.push_back({"DateTime", date.cap_date});
  exr.floats.push_back({"utcOffset", date.utc_offset});
}

// Memory, measured on a 2-core Debian 12 machine and rounded up: per pixel,
// the film (RGBA 16 B) and the 8-bit/16-bit image buffer (8 B); with EXR
// AOVs the film's layers (~150 B) and the interleaved float channels plus
// OpenImageIO's conversion copy (~330 B). Per joint: the parsed and flat
// skeleton, world matrices, box corners for framing and Embree's instance
// and BVH share (~1.5 KB, per motion step).
constexpr uint64_t kBytesPerPixel = 64;
constexpr uint64_t kBytesPerPixelExr = 520;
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

// Transform steps over the shutter for motion blur (quaternion-interpolated,
// so three follow a rotating joint closely over a fraction of a frame).
constexpr int kMotionSteps = 3;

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

// What stopped the render, for its last line.
const char* stop_text(int sig) { return sig == SIGINT ? "interrupted" : sig == SIGHUP ? "hung up" : "terminated"; }

int bad_option(const std::string& message) {
  std::fprintf(stderr, "skelray render: error: %s\n", message.c_str());
  return kExitBadInput;
}

}  // namespace

int run_render(const RenderOptions& o) {
  const int64_t run_began = int64_t(std::time(nullptr));
  // Check every option before loading or writing anything.
  if (o.width < 1 || o.height < 1 || o.width > 32768 || o.height > 32768)
    return bad_option("--width and --height must be between 1 and 32768");
  if (o.spp < 1 || o.spp > 1 << 20) return bad_option("--spp must be between 1 and 1048576");
  if (std::string err = check_threads(o.threads); !err.empty()) return bad_option(err);
  if (image_kind_for(o.output) == ImageKind::kUnknown)
    return bad_option("cannot tell the image format of '" + o.output + "': expected .exr, .hdr, .png, .jpg or .tif");
  {
    // Fail before a long render, not after it.
    const std::filesystem::path dir = std::filesystem::path(o.output).parent_path();
    std::error_code ec;
    if (!dir.empty() && !std::filesystem::is_directory(dir, ec))
      return bad_option("cannot write '" + o.output + "': folder '" + dir.string() + "' does not exist");
    if (std::filesystem::is_directory(o.output, ec)) return bad_option("'" + o.output + "' is a folder");
  }
  if (o.ground != "visible" && o.ground != "catcher" && o.ground != "none")
    return bad_option("--ground expects visible, catcher or none, found '" + o.ground + "'");
  const bool ground = !o.no_ground && o.ground != "none";
  const bool catcher = ground && o.ground == "catcher";
  if (o.png_bits != 8 && o.png_bits != 16) return bad_option("--png-bits must be 8 or 16");
  Look look;
  if (std::string err = make_look(o, look); !err.empty()) return bad_option(err);
  if (!(o.noise >= 0 && o.noise < 10)) return bad_option("--noise must be between 0 (off) and 10");
  if (!(o.time_limit >= 0 && o.time_limit < 1e7)) return bad_option("--time-limit must be 0 (none) or a number of seconds");
  const bool exr = std::filesystem::path(o.output).extension() == ".exr" ||
                   std::filesystem::path(o.output).extension() == ".EXR";
  ImageOptions image_options;
  image_options.with_alpha = o.transparent || catcher;
  image_options.png_bits = o.png_bits;
  image_options.tone = look.tone;
  image_options.exposure = look.exposure;
  ExrOptions& exr_options = image_options.exr;
  if (std::string err = parse_aov_list(o.aov, exr_options.aovs); !err.empty()) return bad_option(err);
  exr_options.full_float = o.exr_float;
  exr_options.compression = o.exr_compression;
  if (!is_exr_compression(o.exr_compression))
    return bad_option("--exr-compression expects none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa or dwab, found '" +
                      o.exr_compression + "'");
  if (exr && !exr_options.aovs.empty() && !is_lossless_exr_compression(o.exr_compression))
    return bad_option("--exr-compression " + o.exr_compression +
                      " is lossy and would corrupt the ID and data layers; use a lossless one or --aov none");
  scene::View view;
  if (std::string err = parse_view_option(o.view, view); !err.empty()) return bad_option(err);
  std::unique_ptr<Texture> environment;
  if (!o.env.empty()) {
    std::string why;
    // Decoding is checked against --max-memory from the header, before any texel is read.
    environment = Texture::load(o.env, o.max_memory_bytes, why);
    if (!environment) {
      std::fprintf(stderr, "%s: error: --env: %s\n", o.env.c_str(), why.c_str());
      return kExitBadInput;
    }
  }
  scene::Camera camera;
  const bool explicit_camera = !o.camera_pos.empty();
  if (explicit_camera) {
    if (std::string err = check_point_option("--camera-pos", o.camera_pos, camera.position); !err.empty())
      return bad_option(err);
    if (!o.look_at.empty())
      if (std::string err = check_point_option("--look-at", o.look_at, camera.look_at); !err.empty())
        return bad_option(err);
    if (!parse_vec3(o.up, camera.up)) return bad_option("--up expects X,Y,Z, found '" + o.up + "'");
    camera.fov_y_deg = o.fov;
  } else if (!o.look_at.empty()) {
    return bad_option("--look-at needs --camera-pos");
  }
  if (!(o.fov >= scene::kMinFovDeg && o.fov <= scene::kMaxFovDeg)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "--fov must be between %g and %g degrees", scene::kMinFovDeg, scene::kMaxFovDeg);
    return bad_option(buf);
  }

  if (o.turntable < 0) return bad_option("--turntable must be 0 (off) or a number of frames");
  if (o.turntable > 0 && !o.camera_path.empty()) return bad_option("--turntable and --camera-path exclude each other");
  if (o.turntable > 0 && explicit_camera) return bad_option("--turntable and --camera-pos exclude each other");
  if (o.follow && o.anim.empty()) return bad_option("--follow needs --anim");
  if (o.follow && (o.turntable > 0 || !o.camera_path.empty() || explicit_camera))
    return bad_option("--follow excludes --turntable, --camera-path and --camera-pos");
  if (std::string err = check_follow_smooth(o.follow_smooth); !err.empty()) return bad_option(err);
  if (!(o.elevation > -90 && o.elevation < 90)) return bad_option("--elevation must be between -90 and 90 degrees");
  if (!(std::abs(o.start_angle) <= kMaxTurntableDegrees))
    return bad_option("--start-angle must be a finite number of degrees, at most 1e6 either way");
  if (!(std::abs(o.degrees) <= kMaxTurntableDegrees))
    return bad_option("--degrees must be a finite number of degrees, at most 1e6 either way");
  if (!(o.distance >= 0 && o.distance <= scene::kMaxCoordinate))
    return bad_option("--distance must be 0 (fitted) or a length up to 1e15");
  if (!(o.fps > 0 && o.fps <= 10000)) return bad_option("--fps must be positive");
  if (!(o.shutter >= 0 && o.shutter <= 1)) return bad_option("--shutter must be between 0 and 1 (a fraction of a frame)");
  if (!o.contact_sheet.empty() && image_kind_for(o.contact_sheet) != ImageKind::kDisplay)
    return bad_option("--contact-sheet expects a .png, .jpg or .tif file, found '" + o.contact_sheet + "'");
  if (o.shutter > 0 && o.anim.empty()) return bad_option("--shutter needs --anim (nothing else moves)");
  if (o.boxes && o.skin.empty()) return bad_option("--boxes needs --skin (without a mesh the boxes are drawn anyway)");

  const uint64_t max_memory = o.max_memory_bytes;
  {
    // Refuse what would not fit before allocating it: the film and the
    // image buffers grow with the pixels.
    const uint64_t pixels = uint64_t(o.width) * uint64_t(o.height);
    const uint64_t need = pixels * (exr ? kBytesPerPixelExr : kBytesPerPixel);
    if (need > max_memory)
      return bad_option(memory_refusal("a " + std::to_string(o.width) + "x" + std::to_string(o.height) + " image", need,
                                       max_memory));
  }
  std::optional<skel::Skeleton> skeleton = load_or_report(o.file, o.strict, max_memory, o.shape);
  if (!skeleton) return kExitBadInput;
  // Bones draw up to two pieces a joint (one per child, a cube at a leaf),
  // each an instance with its matrices: counted as a joint each.
  const size_t drawn = std::max(skeleton->joints.size(), skel::DrawnShape(*skeleton).piece_count());
  if (const uint64_t need = uint64_t(drawn) * kBytesPerJoint * uint64_t(o.shutter > 0 ? kMotionSteps : 1) +
                            uint64_t(o.width) * uint64_t(o.height) * (exr ? kBytesPerPixelExr : kBytesPerPixel);
      need > max_memory) {
    const std::string what = drawn > skeleton->joints.size()
                                 ? std::to_string(skeleton->joints.size()) + " joints (" + std::to_string(drawn) +
                                       " bones and tips) at this size"
                                 : std::to_string(skeleton->joints.size()) + " joints at this size";
    return bad_option(memory_refusal(what, need, max_memory));
  }
  std::vector<PoseSetting> pose_settings(o.pose.size());
  for (size_t i = 0; i < o.pose.size(); ++i)
    if (std::string err = parse_pose_setting(o.pose[i], *skeleton, pose_settings[i]); !err.empty()) return bad_option(err);
  // The pose last sampled (the limits material reads it): the file's, the
  // --pose settings over it, and over each animation sample.
  skel::Pose pose = skel::rest_pose(*skeleton);
  auto apply_pose_settings = [&] {
    for (const PoseSetting& p : pose_settings) skel::set_dof(pose, *skeleton, p.joint, p.dof, p.value);
  };
  apply_pose_settings();
  const int steps = o.shutter > 0 ? kMotionSteps : 1;
  std::optional<skel::SkinMesh> skin;
  std::unique_ptr<Texture> texture;
  if (!o.skin.empty()) {
    skin = load_skin_or_report(o.skin, o.strict, *skeleton, max_memory);
    if (!skin) return kExitBadInput;
    const uint64_t need = uint64_t(skin->positions.size()) * (kBytesPerSkinVertex + kBytesPerSkinVertexStep * uint64_t(steps)) +
                          uint64_t(o.width) * uint64_t(o.height) * (exr ? kBytesPerPixelExr : kBytesPerPixel);
    if (need > max_memory)
      return bad_option(memory_refusal(
          "a mesh of " + std::to_string(skin->positions.size()) + " vertices at this size", need, max_memory));
    if (!skin->texture.empty()) {
      // A texture that cannot be used is a warning: the mesh renders in its plain colour.
      std::string problem;
      if (skin->texcoords.empty()) problem = "the mesh has no texcoords block to map it with";
      else if (texture = Texture::load(skin->texture, max_memory, problem); !texture && problem.empty()) problem = "unreadable";
      if (!problem.empty()) {
        std::fprintf(stderr, "%s:%d:%d: %s: cannot use texture '%s': %s; the mesh renders untextured\n", o.skin.c_str(),
                     skin->texture_loc.line, skin->texture_loc.column, o.strict ? "error" : "warning",
                     skin->texture.c_str(), problem.c_str());
        if (o.strict) return kExitBadInput;
      }
    }
  }
  std::optional<skel::Animation> anim;
  double t0 = 0, t1 = 0;
  // --time: one still of the animation at that time, not a sequence.
  const bool still_time = !std::isnan(o.time);
  if (still_time && o.anim.empty()) return bad_option("--time needs --anim");
  if (still_time && !std::isfinite(o.time)) return bad_option("--time must be a finite number of seconds");
  if (still_time && !o.time_range.empty()) return bad_option("--time and --time-range exclude each other");
  if (!o.anim.empty()) {
    anim = load_animation_or_report(o.anim, o.strict, *skeleton);
    if (!anim) return kExitBadInput;
    t0 = anim->range_start;
    t1 = anim->range_end;
    if (!o.time_range.empty() && !parse_time_range(o.time_range, t0, t1))
      return bad_option("--time-range expects T0-T1 in seconds, found '" + o.time_range + "'");
    if (still_time) t0 = t1 = o.time;
  }
  std::optional<CameraPath> path;
  if (!o.camera_path.empty()) {
    skel::Diagnostics diag;
    path = load_camera_path(o.camera_path, o.fps, diag, max_memory);
    report_diagnostics(diag, o.camera_path);
    if (!path) return kExitBadInput;
  }

  // The frames: a turntable's N, the animation's span at --fps, or the
  // camera path's keys; a still otherwise.
  // Counted in double: a key at frame 1e300 must be refused, not wrapped
  // round an int.
  double frame_count = 1;
  if (o.turntable > 0) frame_count = o.turntable;
  else if (anim) frame_count = std::floor((t1 - t0) * o.fps + 1e-9) + 1;
  else if (path) frame_count = std::ceil(path->keys.back().frame - 1e-9) + 1;
  if (!(frame_count >= 1 && frame_count <= kMaxFrames)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "the sequence would have %.6g frames (expected 1 to %.0f)", frame_count, kMaxFrames);
    return bad_option(buf);
  }
  const int count = int(frame_count);
  const bool sequence = count > 1 || has_frame_pattern(o.output) || o.turntable > 0 || (anim && !still_time) || path;
  std::vector<FrameSpec> frames;
  if (std::string err = select_frames(count, o.start_frame, o.frame_step, o.frames, frames); !err.empty())
    return bad_option(err);
  if (sequence)
    if (std::string err = check_frame_names(o.output, frames.front().number, frames.back().number); !err.empty())
      return bad_option(err);
  if (!o.contact_sheet.empty()) {
    // The sheet is made after the frames, with the film still held: refuse
    // it now rather than after the render.
    const ContactSheetLayout layout = contact_sheet_layout(frames.size(), o.width, o.height);
    const uint64_t need = contact_sheet_bytes(layout, o.width, o.height) +
                          uint64_t(o.width) * uint64_t(o.height) * (exr ? kBytesPerPixelExr : kBytesPerPixel);
    if (need > max_memory)
      return bad_option(memory_refusal("a contact sheet of " + std::to_string(frames.size()) + " frames at this size",
                                       need, max_memory));
  }
  {
    // Nothing written may replace an input or another output of this run.
    std::vector<std::pair<std::string, std::string>> inputs = {{"the skeleton", o.file}, {"--anim", o.anim},
                                                               {"--skin", o.skin}, {"--env", o.env},
                                                               {"--camera-path", o.camera_path}};
    if (skin && !skin->texture.empty()) inputs.push_back({"the skin's texture", skin->texture});
    auto clash = [&](const std::string& out) -> std::string {
      for (const auto& [what, in] : inputs)
        if (!in.empty() && same_file(out, in)) return "'" + out + "' is " + what + " ('" + in + "'); it would be overwritten";
      return {};
    };
    if (!o.contact_sheet.empty())
      if (std::string err = clash(o.contact_sheet); !err.empty()) return bad_option("--contact-sheet " + err);
    for (const FrameSpec& f : frames) {
      const std::string p = sequence ? frame_path(o.output, f.number) : o.output;
      if (std::string err = clash(p); !err.empty()) return bad_option(err);
      if (!o.contact_sheet.empty() && same_file(o.contact_sheet, p))
        return bad_option("--contact-sheet '" + o.contact_sheet + "' is frame " + std::to_string(f.number) +
                          " of the sequence; it would overwrite it");
    }
  }

  // Poses over the shutter of each frame (several steps for motion blur).
  auto pose_steps = [&](int index) {
    scene::PoseSteps out;
    for (int k = 0; k < steps; ++k) {
      if (anim) {
        const double shutter_time = steps > 1 ? o.shutter / o.fps * double(k) / double(steps - 1) : 0.0;
        skel::sample_animation(*anim, t0 + double(index) / o.fps + shutter_time, *skeleton, pose);
        apply_pose_settings();
      }
      out.push_back(skel::world_from_joints(*skeleton, pose));
    }
    return out;
  };
  // Every frame's visible points (box corners, skinned vertices): the
  // ground and the framing must suit them all (the ground stays put, the
  // camera does not jump).
  std::vector<glm::dvec3> corners;
  skel::Bounds all;
  auto add_point = [&](const glm::dvec3& c) {
    all.extend(c);
    if (corners.size() < (size_t{1} << 22)) corners.push_back(c);
  };
  std::vector<glm::vec3> skinned, skinned_normals;
  // What is drawn of a pose: box corners, skinned vertices.
  auto visit_drawn = [&](const std::vector<glm::dmat4>& world, const auto& visit) {
    if (!skin || o.boxes)
      for (const glm::dvec3& c : skel::all_box_corners(*skeleton, world)) visit(c);
    if (!skin) return;
    skel::skin_vertices(*skin, world, skinned, skinned_normals);
    for (const glm::vec3& v : skinned) visit(glm::dvec3(v));
  };
  for (const FrameSpec& f : anim ? frames : std::vector<FrameSpec>{frames.front()})
    for (const auto& world : pose_steps(f.index)) visit_drawn(world, add_point);

  // --follow: the camera tracks the smoothed centre of what is drawn, and
  // is framed once on every frame of the sequence (not only those this run
  // renders) about that centre, so the figure keeps its size on screen.
  std::optional<FollowPath> follow;
  scene::Camera follow_framing;
  if (o.follow) {
    auto centre_at = [&](double time) {
      skel::sample_animation(*anim, time, *skeleton, pose);
      apply_pose_settings();
      skel::Bounds b;
      visit_drawn(skel::world_from_joints(*skeleton, pose), [&](const glm::dvec3& p) { b.extend(p); });
      return b.empty() ? glm::dvec3(0) : b.center();
    };
    // Reflected past the file's range or the sequence's span, whichever reaches further: a
    // --time-range beyond the range follows the extrapolated motion, and a
    // --time still tracks the centre a sequence frame at that time tracks
    // (framed on its own pose, not on a sequence's).
    follow.emplace(centre_at, std::min(anim->range_start, t0), std::max(anim->range_end, t1), o.fps, o.follow_smooth);
    std::vector<glm::dvec3> relative, pose_points;
    for (int i = 0; i < count; ++i) {
      const glm::dvec3 centre = follow->at_frame(t0, i);  // every centre the frames' cameras need, now
      for (const auto& world : pose_steps(i)) {
        pose_points.clear();
        visit_drawn(world, [&](const glm::dvec3& p) {
          all.extend(p);  // the ground and the ray offsets too suit the whole sequence, whichever frames run
          pose_points.push_back(p - centre);
        });
        if (relative.size() + pose_points.size() <= (size_t{1} << 22)) {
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
    follow_framing = scene::frame_points(relative, view, o.width, o.height, o.fov);
  }

  // Embree works in float: a skeleton reaching beyond it (a 1e39 offset
  // loads as a double) cannot be traced; say so instead of handing Embree
  // infinities.
  if (!all.empty()) {
    const double reach = std::max({std::abs(all.min.x), std::abs(all.min.y), std::abs(all.min.z), std::abs(all.max.x),
                                   std::abs(all.max.y), std::abs(all.max.z)});
    if (!std::isfinite(reach) || reach > scene::kMaxCoordinate) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%g", reach);
      std::fprintf(stderr, "%s: error: expected box corners within +-%g of the origin to render, found %s\n",
                   o.file.c_str(), scene::kMaxCoordinate, buf);
      return kExitBadInput;
    }
  }
  scene::EmbreeDevice device;
  scene::SkeletonScene sc;
  scene::SceneOptions scene_options;
  scene_options.ground = ground;
  scene_options.time_steps = steps;
  scene_options.dynamic = sequence;
  scene_options.fit_bounds = all;
  scene_options.skin = skin ? &*skin : nullptr;
  scene_options.boxes = !skin || o.boxes;
  if (std::string err = scene::build_scene(device, *skeleton, pose_steps(frames.front().index), scene_options, sc);
      !err.empty()) {
    std::fprintf(stderr, "skelray render: error: %s\n", err.c_str());
    return kExitFailure;
  }
  Turntable turntable;
  turntable.frames = o.turntable;
  turntable.elevation_deg = o.elevation;
  turntable.start_angle_deg = o.start_angle;
  turntable.degrees = o.degrees;
  turntable.distance = o.distance > 0 || o.turntable == 0 ? o.distance
                                      : fit_turntable_distance(turntable, all.center(), corners, o.width, o.height, o.fov);
  if (!explicit_camera && !path && o.turntable == 0) {
    camera = scene::frame_points(corners, view, o.width, o.height, o.fov);
  } else if (explicit_camera && o.look_at.empty() && !all.empty()) {
    camera.look_at = all.center();
  }
  auto camera_for = [&](int index) {
    if (o.turntable > 0) return turntable_camera(turntable, all.center(), index, o.fov);
    if (follow) return follow_camera(follow_framing, follow->at_frame(t0, index));
    if (path) return camera_at(*path, double(index));
    return camera;
  };
  // Every frame's camera is checked before the first frame is written (a
  // camera-path key at 1e30, a turntable fitted beyond the bound).
  for (const FrameSpec& f : frames) {
    scene::CameraFrame frame;
    if (std::string err = scene::make_camera_frame(camera_for(f.index), o.width, o.height, frame); !err.empty())
      return bad_option(sequence ? "frame " + std::to_string(f.number) + ": " + err : err);
  }

  SceneView sv;
  sv.scene = &sc;
  sv.lighting = look.lighting;
  apply_look(look, *skeleton, pose, sv);
  sv.environment = environment.get();
  sv.skin_texture = texture.get();

  // SIGINT and SIGTERM stop the render at the next tile; the unfinished
  // frame is dropped and the exit code is 128 + the signal.
  static std::atomic<bool> interrupted{false};
  static std::atomic<int> stop_signal{0};
  interrupted = false;
  auto on_signal = [](int sig) {
    stop_signal = sig;
    interrupted = true;
  };
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGHUP, on_signal);  // a closed terminal: finish the file being written, then stop
  RenderSettings st;
  st.width = o.width;
  st.height = o.height;
  st.spp = o.spp;
  st.seed = o.seed;
  st.threads = o.threads;
  st.transparent = o.transparent;
  st.shadow_catcher = catcher;
  apply_look(look, st);
  st.noise = float(o.noise);
  st.cancel = &interrupted;
  st.aovs = exr && !exr_options.aovs.empty();
  if (st.aovs) {
    // Cryptomatte: joint names (made distinct), and the limb each joint belongs to.
    const std::vector<std::string> names = crypto_joint_names(*skeleton);
    const std::vector<std::string> limbs = limb_names(*skeleton);
    for (size_t i = 0; i < skeleton->joints.size(); ++i) {
      sv.crypto_joint_ids[0].push_back(crypto_id(names[i]));
      sv.crypto_joint_ids[1].push_back(crypto_id(limbs[i]));
    }
    exr_options.crypto_names[0] = names;
    exr_options.crypto_names[1] = limbs;
    if (ground && !catcher) {
      for (int key = 0; key < 2; ++key) {
        sv.crypto_ground_id[key] = crypto_id(kCryptoGroundName);
        exr_options.crypto_names[key].push_back(kCryptoGroundName);
      }
    }
  }

  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  int rendered = 0, skipped = 0, elsewhere = 0;
  std::set<std::string> cleaned_folders;  // folders already rid of stale temporary files
  double update_seconds = 0, render_seconds = 0, write_seconds = 0;
  uint64_t rays = 0;
  Film film;  // one for all frames: its storage is reused
  for (size_t n = 0; n < frames.size(); ++n) {
    const FrameSpec& f = frames[n];
    const std::string out_path = sequence ? frame_path(o.output, f.number) : o.output;
    // A sequence's frame is claimed before it is rendered, so renders into
    // one folder share the frames; one that exists and reads whole is kept
    // (a truncated or empty one is rendered again).
    FrameClaim claim;
    if (sequence) {
      const std::string folder = std::filesystem::path(out_path).parent_path().string();
      if (cleaned_folders.insert(folder).second) {
        const int stale = remove_stale_temporaries(folder, run_began);
        if (stale > 0 && !o.quiet)
          std::fprintf(stderr, "skelray: removed %d temporary file%s left by an interrupted render in '%s'\n", stale,
                       stale == 1 ? "" : "s", folder.empty() ? "." : folder.c_str());
      }
      std::string why;
      const FrameClaim::Result claimed = claim.claim(out_path, why);
      if (claimed == FrameClaim::Result::kFailed) {
        std::fprintf(stderr, "skelray render: error: %s\n", why.c_str());
        return kExitFailure;
      }
      if (claimed == FrameClaim::Result::kHeldElsewhere) {
        ++elsewhere;
        if (!o.quiet)
          std::fprintf(stderr, "skelray: frame %d is being rendered by another process, skipped (%s)\n", f.number,
                       out_path.c_str());
        continue;
      }
      std::error_code ec;
      if (!o.force && std::filesystem::exists(out_path, ec)) {
        if (std::string broken = check_image_whole(out_path); broken.empty()) {
          ++skipped;
          if (!o.quiet)
            std::fprintf(stderr, "skelray: frame %d exists, skipped (%s); --force re-renders\n", f.number,
                         out_path.c_str());
          continue;
        } else {
          std::fprintf(stderr, "skelray: warning: frame %d exists but does not read whole (%s): rendering it again\n",
                       f.number, broken.c_str());
        }
      }
    }
    // Only the transforms change between frames: refit and re-commit.
    const auto u0 = Clock::now();
    if (n > 0 || sequence) {
      if (std::string err = scene::update_scene(device, *skeleton, pose_steps(f.index), sc); !err.empty()) {
        std::fprintf(stderr, "skelray render: error: %s\n", err.c_str());
        return kExitFailure;
      }
    }
    const double update = std::chrono::duration<double>(Clock::now() - u0).count();
    const scene::Camera cam = camera_for(f.index);
    if (std::string err = scene::make_camera_frame(cam, o.width, o.height, sv.camera); !err.empty())
      return bad_option("frame " + std::to_string(f.number) + ": " + err);
    // The studio preset follows the camera (a turntable keeps its lighting).
    sv.lighting = camera_lighting(look, sv.camera.forward);

    RenderStats stats;
    RenderSettings frame_st = st;
    if (o.time_limit > 0) {
      // A 16-spp pilot gives the rate; the frame is then rendered at the
      // largest power-of-two spp (up to --spp) whose time fits what is left.
      RenderSettings pilot = st;
      pilot.spp = std::min(16, st.spp);
      RenderStats ps;
      render(sv, pilot, ps);
      const double per_sample = ps.seconds / pilot.spp, left = o.time_limit - ps.seconds;
      int spp = 1;
      while (spp * 2 <= st.spp && per_sample * (spp * 2) <= left) spp *= 2;
      frame_st.spp = spp;
      if (!o.quiet)
        std::fprintf(stderr, "skelray: --time-limit %.3g s: %d spp (pilot %.3f s for %d)\n", o.time_limit, spp,
                     ps.seconds, pilot.spp);
    }
    ProgressMeter meter(!o.quiet && !sequence);
    render(sv, frame_st, stats, film, [&](double fr, uint64_t r) { meter.update(fr, r); });
    meter.finish();
    if (interrupted) {
      std::fprintf(stderr, "skelray: %s; frame %d not written, %d frame%s complete\n",
                   stop_text(stop_signal), f.number, rendered, rendered == 1 ? "" : "s");
      return 128 + stop_signal;
    }
    if (!device.error().empty()) {
      std::fprintf(stderr, "skelray render: error: %s\n", device.error().c_str());
      return kExitFailure;
    }
    ImageOptions frame_options = image_options;
    if (exr) {
      add_exr_header(o, *skeleton, skin ? &*skin : nullptr, cam, sv.camera, stats, frame_options.exr);
      if (sequence) {
        frame_options.exr.floats.push_back({"skelray/frame", float(f.number)});
        frame_options.exr.floats.push_back({"skelray/time", float(t0 + double(f.index) / o.fps)});
        frame_options.exr.floats.push_back({"framesPerSecond", float(o.fps)});
      } else if (still_time) {
        frame_options.exr.floats.push_back({"skelray/time", float(o.time)});
      }
    }
    const auto write_start = Clock::now();
    if (std::string err = write_image(film, out_path, frame_options); !err.empty()) {
      std::fprintf(stderr, "skelray render: error: %s\n", err.c_str());
      return kExitFailure;
    }
    write_seconds += std::chrono::duration<double>(Clock::now() - write_start).count();
    ++rendered;
    update_seconds += update;
    render_seconds += stats.seconds;
    rays += stats.rays();
    if (stats.nonfinite_samples)
      std::fprintf(stderr, "skelray: warning: %llu non-finite samples dropped\n",
                   static_cast<unsigned long long>(stats.nonfinite_samples));
    if (o.quiet) continue;
    if (!sequence) {
      char spp_text[64];
      if (st.noise > 0)
        std::snprintf(spp_text, sizeof spp_text, "%.1f spp on average, at most %d", double(stats.samples) / (double(o.width) * o.height), frame_st.spp);
      else
        std::snprintf(spp_text, sizeof spp_text, "%d spp", frame_st.spp);
      std::fprintf(stderr, "skelray: wrote %s (%dx%d, %s, %s): %s\n", out_path.c_str(), o.width, o.height,
                   spp_text, joints_summary(*skeleton).c_str(), rate_summary(stats.seconds, stats.rays()).c_str());
    } else {
      const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
      const double left = elapsed / double(n + 1) * double(frames.size() - n - 1);
      std::string skin_times;
      if (skin) {
        char buf[96];
        std::snprintf(buf, sizeof buf, " (skinning %.2f ms, Embree %.2f ms)", sc.skin_seconds * 1e3, sc.commit_seconds * 1e3);
        skin_times = buf;
      }
      std::fprintf(stderr, "skelray: frame %zu/%zu (%s): scene %.2f ms%s, render %.3f s, %.1f s left\n", n + 1,
                   frames.size(), out_path.c_str(), update * 1e3, skin_times.c_str(), stats.seconds, left);
    }
  }
  if (!o.contact_sheet.empty() && elsewhere > 0) {
    // Frames another process holds may not exist yet: whoever renders the
    // last of them (or a rerun) makes the sheet.
    std::fprintf(stderr, "skelray: warning: no contact sheet: %d frame%s still being rendered by another process\n",
                 elsewhere, elsewhere == 1 ? " is" : "s are");
  } else if (!o.contact_sheet.empty()) {
    std::vector<std::string> files;
    ContactSheetOptions sheet;
    sheet.exposure = image_options.exposure;
    sheet.tone = image_options.tone;
    sheet.max_memory = max_memory;
    sheet.cancel = &interrupted;
    for (const FrameSpec& f : frames) {
      files.push_back(sequence ? frame_path(o.output, f.number) : o.output);
      sheet.labels.push_back(std::to_string(f.number));
    }
    if (std::string err = write_contact_sheet(files, o.contact_sheet, sheet); !err.empty()) {
      if (interrupted) {
        std::fprintf(stderr, "skelray: %s; no contact sheet written, %d frame%s complete\n",
                     stop_text(stop_signal), rendered,
                     rendered == 1 ? "" : "s");
        return 128 + stop_signal;
      }
      std::fprintf(stderr, "skelray render: error: %s\n", err.c_str());
      return kExitFailure;
    }
  }
  if (sequence && !o.quiet) {
    const double total = std::chrono::duration<double>(Clock::now() - start).count();
    std::fprintf(stderr,
                 "skelray: %d frames rendered, %d skipped%s in %.2f s (%s); per frame: scene update %.2f ms, render %.3f s, "
                 "write %.3f s; %s\n",
                 rendered, skipped,
                 elsewhere ? (", " + std::to_string(elsewhere) + " left to other processes").c_str() : "", total, joints_summary(*skeleton).c_str(), rendered ? update_seconds / rendered * 1e3 : 0.0,
                 rendered ? render_seconds / rendered : 0.0, rendered ? write_seconds / rendered : 0.0,
                 rate_summary(render_seconds, rays).c_str());
  }
  return kExitOk;
}

}  // namespace tracer
