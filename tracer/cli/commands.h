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
#include "tracer/output/image_output.h"
#include "tracer/job/options.h"
#include "tracer/job/render_job.h"
#include "skel/animation.h"
#include "skel/pose.h"
#include "skel/skeleton.h"
#include "skel/skin.h"

namespace tracer {

struct InfoOptions {
  std::string file = {};
  bool json = false;
  bool strict = false;
  std::string anim = {};  // pose the skeleton with this animation...
  double time = 0;        // ...at this time (seconds)
  std::string skin = {};  // and skin this mesh on it (the JSON gets its vertices)
  skel::JointShape shape = skel::JointShape::kAuto;  // --joint-shape: what `corners` describes
  double scale = 1;           // a BVH file's lengths times this
  std::string up_axis = "y";  // a BVH file's up axis (z: turned to y up)
};

// `skelray info`: the joint tree, or its JSON form, on stdout.
int run_info(const InfoOptions& options);

// `skelray render`: ray-traces the skeleton to an image file.
int run_render(const RenderOptions& options);

// `skelray submit`'s own options; the render's are parsed by `render`'s.
struct SubmitOptions {
  std::string engine = "slurm";
  int frames_per_task = 10;
  std::string partition = {};  // "" : the cluster's default
  std::string time = {};       // each job's time limit; "" : the partition's
  int cpus_per_task = 0;       // 0: Slurm's default
  std::string job_name = {};   // "" : from the output's name
  bool dry_run = false;        // print the scripts, submit nothing
  bool wait = false;           // block until the assembly ends
  std::vector<std::string> render_args = {};  // "render", FILE, options (the words after --)
};

// `skelray submit`: checks the render as `render` would (`render` holds
// the parsed render_args), then submits a Slurm job array of its chunks
// and a dependent assembly job; prints the job ids. Bad input exits
// kExitBadInput before anything is written or submitted; a refused
// submission or, with --wait, a failed task or assembly kExitFailure.
int run_submit(const SubmitOptions& options, const RenderOptions& render);

struct BenchOptions {
  std::string file = {};
  int width = 1280;
  int height = 720;
  int spp = 16;
  int threads = 0;
  int repeats = 2;
  bool convergence = false;    // instead: RMSE against a 4096-spp reference, Sobol vs random points
  bool denoise = false;        // with convergence: raw against --denoise, overall and at joints' edges
  std::string skin = {};       // also the skinned mesh: render and per-frame skinning/refit
  long long skin_vertices = 0; // and a generated mesh of about this many vertices
  bool scale = false;          // instead: load and scene-build times of generated skeletons (run_scale_bench)
  bool env_sun = false;        // instead: an environment map with a sun, cosine sky rays vs MIS (run_env_bench)
  float noise = 0;             // > 0: the render alone with adaptive sampling (--noise), its rays per second
  skel::JointShape shape = skel::JointShape::kAuto;  // --joint-shape
};

// `skelray bench`: renders and traces the same rays with plain Embree, prints both rates and their ratio.
int run_bench(const BenchOptions& options);

// `skelray bench --env-sun`: a generated environment map with a small
// bright sun lighting `file`: RMSE against a 2×1024-spp reference and time
// at 16, 64 and 256 spp, cosine sky rays alone against the map's importance
// sampling with MIS (RenderSettings::env_importance). Exit code as run_bench.
int run_env_bench(const BenchOptions& options);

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

struct MovieCommandOptions {
  std::string pattern = {};     // frames on disk: out.####.png, out.%04d.exr
  std::string output = {};      // .mp4, .webm or .gif
  double fps = 24;
  double exposure = 0;          // linear frames: stops, as render's --exposure
  std::string tonemap = LookOptions{}.tonemap;  // linear frames: as render's --tonemap, its default too
  std::string frames = {};      // FIRST-LAST: only these, each of them on disk
  std::string max_memory = {};  // as render's --max-memory ("" : its default)
  bool quiet = false;
};

// `skelray movie`: the frames of a pattern found on disk, in number order,
// encoded with write_movie. Bad input (no frame, a gap, frames of two
// sizes, an unknown format) exits kExitBadInput and writes nothing; a
// failed encode or write kExitFailure, any existing movie untouched.
int run_movie(const MovieCommandOptions& options);

struct ExportOptions {
  std::string file = {};
  std::string anim = {};    // its frames become the file's animation
  std::string skin = {};    // a skinned mesh too
  std::string output = {};  // .glb or .gltf
  skel::JointShape shape = skel::JointShape::kAuto;  // --joint-shape: what each joint's mesh is
  std::string colors = "side";  // as render's --colors
  double fps = NAN;             // frames sampled per second of the animation; NaN (not given): a BVH file's own rate, else 24
  bool strict = false;
  bool quiet = false;
};

// `skelray export`: the skeleton (posed by --anim's frames, sampled as the
// render samples them) and its skin as one glTF 2.0 file, written
// atomically. Bad input exits kExitBadInput with nothing written; a failed
// write kExitFailure, any existing file untouched.
int run_export(const ExportOptions& options);

}  // namespace tracer
