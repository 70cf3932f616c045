// The skelray subcommands, each a function from parsed options to an exit code.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "scene/camera.h"
#include "scene/lights.h"
#include "tracer/image_output.h"
#include "tracer/look.h"
#include "skel/animation.h"
#include "skel/pose.h"
#include "skel/skeleton.h"
#include "skel/skin.h"

namespace tracer {

struct RenderSettings;
struct SceneView;

// Exit codes of the program.
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;   // a write failed, Embree failed
constexpr int kExitBadInput = 2;  // input (file or option) cannot be read
constexpr int kExitInterrupted = 130;  // Ctrl-C (128 + SIGINT), only whole frames written

// Loads a skeleton, printing its warnings (and errors) to stderr. A file
// whose parse would need more than `max_memory` (about 48 bytes per byte of
// text: the text, its tokens, the tree) is refused before it is read.
// `shape` chooses what is drawn of each joint (kAuto: what the file implies).
std::optional<skel::Skeleton> load_or_report(const std::string& path, bool strict, uint64_t max_memory = ~uint64_t{0},
                                             skel::JointShape shape = skel::JointShape::kAuto);

// "N joints", with ", drawn as bones" where the skeleton draws bones: the
// summary lines' count of joints.
std::string joints_summary(const skel::Skeleton& skeleton);

// "FILE: error: ..." if `path` is too large to parse within
// `max_memory` (about 48 bytes per byte of text), else "".
std::string too_large_to_parse(const std::string& path, uint64_t max_memory);

// Prints a load's warnings (and how many were dropped) and its first error to stderr.
void report_diagnostics(const skel::Diagnostics& diag, const std::string& path);

// Loads a .anim file and checks it against `skeleton`, printing what goes wrong.
std::optional<skel::Animation> load_animation_or_report(const std::string& path, bool strict,
                                                        const skel::Skeleton& skeleton);

// Loads a .skin file and checks it fits `skeleton`, printing what goes wrong.
// A file whose parse would need more than `max_memory` is refused unread.
std::optional<skel::SkinMesh> load_skin_or_report(const std::string& path, bool strict, const skel::Skeleton& skeleton,
                                                  uint64_t max_memory = ~uint64_t{0});

// The default --max-memory: three quarters of the physical memory.
uint64_t default_max_memory();

// Parses "512M", "8G", "1.5G", "1000000" (bytes); false if not a positive size.
bool parse_memory_size(const std::string& text, uint64_t& out);

// `bytes` for people: "512 B", "48 KiB", "1.5 MiB", "8 GiB" (one decimal
// under 10, else whole units).
std::string memory_text(uint64_t bytes);

// "WHAT needs about NEED, more than --max-memory MAX": the refusal of a job
// too large, with exact byte counts where the rounded sizes would read alike.
std::string memory_refusal(const std::string& what, uint64_t need, uint64_t max_memory);

// "" or why `--threads N` is refused: it must be 0 (all cores) to kMaxThreads.
std::string check_threads(int threads);

// `--view NAME` (render and view, one list of names) as a standard view:
// "" or why it is refused.
std::string parse_view_option(const std::string& name, scene::View& out);

// Parses "X,Y,Z" into `out`; false if it is not three finite numbers.
bool parse_vec3(const std::string& text, glm::dvec3& out);

// One DOF set on the command line (`--pose JOINT.DOF=VALUE`).
struct PoseSetting {
  int joint = -1;
  skel::Dof dof = skel::kRotX;
  double value = 0;
};

// The DOF named rotx, roty, rotz, transx, transy or transz (any case); false if none.
bool parse_dof_name(const std::string& name, skel::Dof& out);
// Its name as parse_dof_name reads it.
const char* dof_name(skel::Dof dof);

// The joint JOINT names: #N is the joint at index N in file order (names
// need not be unique), anything else the first joint of that name; -1 if none.
int find_joint(const skel::Skeleton& skeleton, const std::string& name);

// Parses "JOINT.DOF=VALUE" against `skeleton`: DOF is rotx, roty, rotz,
// transx, transy or transz (any case), VALUE in the file's units (radians,
// lengths); JOINT is a name (the first joint of that name; it may itself
// hold dots) or #N, the joint at index N in file order. Returns "" or what
// is wrong.
std::string parse_pose_setting(const std::string& text, const skel::Skeleton& skeleton, PoseSetting& out);

// The "JOINT.DOF=VALUE" settings (values printed to round-trip exactly)
// that turn pose `from` of `skeleton` into `to`: one per active DOF whose
// value differs, naming the joint by #index where its name is not unique.
// Both poses must fit `skeleton`.
std::vector<std::string> pose_settings_between(const skel::Skeleton& skeleton, const skel::Pose& from,
                                               const skel::Pose& to);

struct InfoOptions {
  std::string file = {};
  bool json = false;
  bool strict = false;
  std::string anim = {};  // pose the skeleton with this animation...
  double time = 0;        // ...at this time (seconds)
  std::string skin = {};  // and skin this mesh on it (the JSON gets its vertices)
  skel::JointShape shape = skel::JointShape::kAuto;  // --joint-shape: what `corners` describes
};

// `skelray info`: the joint tree, or its JSON form, on stdout.
int run_info(const InfoOptions& options);

struct RenderOptions : LookOptions {
  std::string file = {};
  std::string output = {};
  int width = 960;
  int height = 540;
  int spp = 16;
  unsigned seed = 0;
  int threads = 0;
  bool quiet = false;
  bool strict = false;
  bool no_ground = false;
  std::string ground = "visible";  // visible | catcher | none
  bool transparent = false;
  std::string aov = "all";
  bool exr_float = false;
  std::string exr_compression = "zip";
  int png_bits = 8;
  std::string command_line = {};  // for the EXR header
  // Sequences.
  int turntable = 0;
  double elevation = 15;
  double distance = 0;
  double start_angle = 0;
  double degrees = 360;
  std::string camera_path = {};
  bool follow = false;        // the camera follows the animated figure
  double follow_smooth = 1.0;  // seconds of the smoothing window
  std::string frames = {};
  int frame_step = 1;
  int start_frame = 0;
  bool force = false;
  std::string anim = {};
  double fps = 24;
  std::string time_range = {};
  double shutter = 0;
  std::string contact_sheet = {};
  uint64_t max_memory_bytes = ~uint64_t{0};
  std::string view = "front";
  std::string camera_pos = {};
  std::string look_at = {};
  std::string up = "0,1,0";
  double fov = 35.0;
  bool boxes = false;     // with --skin: the joint boxes too, seen through the skin
  double noise = 0;       // adaptive sampling threshold (relative error); 0: off
  double time_limit = 0;  // seconds; 0: none
  std::vector<std::string> pose = {};  // JOINT.DOF=VALUE settings applied over the file's (and --anim's) pose
  double time = std::nan("");          // with --anim: a still of the animation at this time (seconds)
};

// `skelray render`: ray-traces the skeleton to an image file.
int run_render(const RenderOptions& options);

struct BenchOptions {
  std::string file = {};
  int width = 1280;
  int height = 720;
  int spp = 16;
  int threads = 0;
  int repeats = 2;
  bool convergence = false;    // instead: RMSE against a 4096-spp reference, Sobol vs random points
  std::string skin = {};       // also the skinned mesh: render and per-frame skinning/refit
  long long skin_vertices = 0; // and a generated mesh of about this many vertices
  bool scale = false;          // instead: load and scene-build times of generated skeletons (run_scale_bench)
  skel::JointShape shape = skel::JointShape::kAuto;  // --joint-shape
};

// `skelray bench`: renders and traces the same rays with plain Embree, prints both rates and their ratio.
int run_bench(const BenchOptions& options);

struct GenerateCommandOptions {
  long long joints = 100;
  std::string shape = "tree";  // tree | chain | star
  uint32_t seed = 1;
  std::string output = {};
};

// `skelray generate`: writes a generated .skel file atomically (temporary
// file, then rename); bad options exit kExitBadInput, a failed write
// kExitFailure with the temporary file removed.
int run_generate(const GenerateCommandOptions& options);

}  // namespace tracer
