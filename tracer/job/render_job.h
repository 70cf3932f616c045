// A render from checked settings to written frames, in stages that `render` and the view's save both call.
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scene/camera.h"
#include "skel/animation.h"
#include "skel/pose.h"
#include "skel/skeleton.h"
#include "skel/skin.h"
#include "tracer/sequence/camera_path.h"
#include "tracer/output/image_output.h"
#include "tracer/job/inputs.h"
#include "tracer/job/look.h"
#include "tracer/job/options.h"
#include "tracer/sequence/sequence.h"
#include "tracer/kernel/env_sampling.h"
#include "tracer/kernel/texture.h"

namespace tracer {

// `skelray render`'s options as the command line gives them (main.cpp
// registers them); make_render_job reads them.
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
  std::string chunk = {};  // "K/N": the K-th of N contiguous parts of the frames (farms)
  bool assemble = false;   // render nothing: check every frame, then the contact sheet and movie
  std::string progress_format = "text";  // text | json
  bool no_pipeline = false;  // write each frame before rendering the next (one film, not two)
  bool force = false;
  std::string anim = {};
  double fps = std::nan("");  // not given: 24, or a BVH file's own rate
  std::string time_range = {};
  double shutter = 0;
  std::string contact_sheet = {};
  std::string movie = {};  // .mp4 .webm .gif of the frames, at --fps
  std::string camera_chan = {};  // every frame's camera as Nuke .chan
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

// Stage 1: every option of a render read and checked; nothing loaded yet.
struct RenderJob {
  // What to load.
  std::string file = {};
  std::string skin = {};
  std::string anim = {};
  std::string env = {};
  std::string camera_path = {};
  skel::JointShape shape = skel::JointShape::kAuto;
  bool strict = false;
  uint64_t max_memory = ~uint64_t{0};
  std::vector<std::string> pose = {};  // JOINT.DOF=VALUE, read against the skeleton when it is loaded
  skel::BvhImport bvh = {};  // how a .bvh file (the skeleton with its motion) is read

  // The picture.
  int width = 960;
  int height = 540;
  int spp = 16;
  unsigned seed = 0;
  int threads = 0;
  Look look = {};
  bool ground = true;
  bool catcher = false;  // the ground only catches shadows, in alpha
  bool transparent = false;
  bool boxes = false;     // with a skin: the joints' boxes too
  double noise = 0;       // adaptive sampling threshold; 0: off
  double time_limit = 0;  // seconds per frame; 0: none

  // Where it goes.
  std::string output = {};
  bool exr = false;
  ImageOptions image = {};
  std::string contact_sheet = {};
  std::string movie = {};
  std::string camera_chan = {};  // Nuke .chan of every frame's camera (a plain run or the assembly writes it)
  bool force = false;
  bool quiet = false;
  bool json_progress = false;     // one JSON object a line on stdout per event
  bool no_pipeline = false;       // one film: each frame written before the next renders
  std::string command_line = {};  // for the EXR header

  // The camera: an explicit one, else a standard view fitted, a turntable,
  // a camera path or one following the figure.
  std::optional<scene::Camera> camera = {};
  bool look_at_given = false;  // with `camera`: else it looks at the figure's centre
  scene::View view = scene::View::kFront;
  double fov = 35;
  Turntable turntable = {};  // frames 0: none
  bool follow = false;
  double follow_smooth = 1;

  // Time and frames.
  double fps = 24;  // where not given, run_render_job and list_frames take a BVH file's own rate
  bool fps_given = false;
  std::optional<double> time = {};  // a still of the animation at this time
  bool time_range_given = false;
  double time_range[2] = {0, 0};
  double shutter = 0;  // a fraction of a frame
  std::string frames = {};
  int frame_step = 1;
  int start_frame = 0;
  int chunk = 0;   // with `chunks`: this run renders part `chunk` (1-based) of `chunks`
  int chunks = 0;  // 0: all the frames
  bool assemble = false;
};

// Reads `options` into `job`: "" or what is wrong with which option.
std::string make_render_job(const RenderOptions& options, RenderJob& job);

// Stage 2: what the job's files hold.
struct RenderInputs {
  skel::Skeleton skeleton = {};
  std::optional<skel::SkinMesh> skin = {};
  std::shared_ptr<const Texture> skin_texture = {};  // null where the skin has none that can be used
  std::optional<skel::Animation> animation = {};
  std::optional<CameraPath> camera_path = {};
  std::shared_ptr<const Texture> environment = {};
  std::shared_ptr<const EnvDistribution> env_distribution = {};  // where its light is, to sample it (with environment)
  std::vector<PoseSetting> pose = {};  // the job's --pose, read against the skeleton
};

// The frames per second of a job on its inputs: --fps, or where none was
// given a BVH file's own (1 / its frame time), else 24.
double frame_rate(const RenderJob& job, const RenderInputs& in);

// Loads the files `job` names and checks them against each other and the
// job's memory bound, `report` receiving every warning and the first error;
// nullopt if something cannot be used. A skin texture that cannot be used
// is a warning (an error with `strict`).
std::optional<RenderInputs> load_render_inputs(const RenderJob& job, LoadReport& report);

// The frames a job's run writes, in order (a still: one, named as the
// output is).
struct FrameList {
  bool sequence = false;
  std::vector<int> numbers = {};
  std::vector<std::string> paths = {};
};

// Plans the job's frames as run_render_job does (every check before the
// first frame), rendering nothing: for `submit`, which splits them into
// chunks. nullopt with `exit` set, and the reason on stderr, if the job
// cannot run.
std::optional<FrameList> list_frames(const RenderJob& job, const RenderInputs& inputs, int& exit);

// Why a render stopped early: set by whoever watches for it (the CLI's
// signal handlers), read between tiles.
struct StopRequest {
  std::atomic<bool> requested{false};
  std::atomic<int> signal{0};  // what the exit code reports (128 + it), and the last line names
};

// Stages 3 and 4: plans the frames (which ones, their poses and bounds,
// every camera, checked before the first is written), then renders and
// writes each, writing frame N while frame N+1 renders, and the contact
// sheet. With `assemble`, renders nothing and checks that every frame
// reads whole first. Messages go to stderr (--progress-format json: events
// on stdout); returns the exit code.
int run_render_job(const RenderJob& job, const RenderInputs& inputs, StopRequest& stop);

// The pose of animation time `t` (seconds) that the render draws: the rest
// pose, the animation sampled over it, the job's --pose settings over that.
// `skelray export` samples its frames through it too.
skel::Pose pose_at(const RenderInputs& inputs, double t);

// Whether writing `a` would replace `b`: the same name in the same folder
// (folders made absolute and normal), as a rename into place replaces it.
bool same_file(const std::string& a, const std::string& b);

}  // namespace tracer
