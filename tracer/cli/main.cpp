// The skelray program: info, render, view, bench, generate, movie and export subcommands.
#include <algorithm>
#include <cctype>
#include <csignal>
#include <cstdio>
#include <new>
#include <exception>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>

#include <CLI/CLI.hpp>

#include "skel/drawn_shape.h"
#include "tracer/cli/cli_suggest.h"
#include "tracer/cli/commands.h"
#include "tracer/output/exr_layers.h"
#include "tracer/view/view_app.h"

#ifndef SKELRAY_DATA_DIR
#define SKELRAY_DATA_DIR "../shared/data"
#endif

namespace {

// --joint-shape, the same for every command that draws or measures joints.
void add_joint_shape_option(CLI::App* cmd, skel::JointShape& shape) {
  cmd->add_option_function<std::string>(
         "--joint-shape", [&shape](const std::string& name) { skel::parse_joint_shape(name, shape); },
         tracer::kJointShapeHelp)
      ->type_name("boxes|bones|auto")
      ->check(CLI::IsMember({"auto", "boxes", "bones"}));
}

// The options of how a still looks, the same for `render` and `view`: the
// rows of tracer::look_options().
void add_look_options(CLI::App* cmd, tracer::LookOptions& look) {
  for (const tracer::LookOption& option : tracer::look_options()) {
    std::visit(
        [&](auto member) {
          if constexpr (std::is_same_v<decltype(member), skel::JointShape tracer::LookOptions::*>) {
            add_joint_shape_option(cmd, look.*member);
          } else if constexpr (std::is_same_v<decltype(member), bool tracer::LookOptions::*>) {
            cmd->add_flag(option.flag, look.*member, option.help);
          } else {
            CLI::Option* added = cmd->add_option(option.flag, look.*member, option.help);
            if (option.show_default) added->capture_default_str();
          }
        },
        option.member);
  }
}

// The command named in `argv` (or the program itself) and its words.
struct Invoked {
  const CLI::App* command;
  std::string label;  // "skelray render"
};

Invoked invoked_command(const CLI::App& app, int argc, char** argv) {
  if (argc > 1) {
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      if (sub->get_name() == argv[1]) return {sub, "skelray " + sub->get_name()};
  }
  return {&app, "skelray"};
}

// The message for words CLI11 could not place, in the order they were
// typed: the first unknown option with the known one nearest to it, an
// unknown command with the nearest command, or the first stray argument.
// Empty if there is nothing better to say than CLI11's own message.
std::string unexpected_argument_message(const CLI::App& app, const std::vector<std::string>& stray, int argc,
                                        char** argv) {
  const Invoked at = invoked_command(app, argc, argv);
  if (at.command == &app && argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> commands;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      commands.push_back(sub->get_name());
    const std::string near = tracer::nearest_name(argv[1], commands);
    return "skelray: error: unknown command '" + std::string(argv[1]) + "'" +
           (near.empty() ? "" : "; did you mean '" + near + "'?") + " (see skelray --help)";
  }
  std::vector<std::string> long_names, short_names;
  for (const CLI::App* cmd : {&app, at.command}) {
    for (const CLI::Option* opt : cmd->get_options()) {
      for (const std::string& n : opt->get_lnames()) long_names.push_back(n);
      for (const std::string& n : opt->get_snames()) short_names.push_back(n);
    }
  }
  auto known = [](const std::vector<std::string>& names, const std::string& n) {
    return std::find(names.begin(), names.end(), n) != names.end();
  };
  // CLI11 lists what it could not place; the first option-looking word
  // among them is the mistake (a number after it is that option's value).
  for (const std::string& word : stray) {
    if (word.size() > 2 && word.compare(0, 2, "--") == 0) {
      const std::string name = word.substr(2, word.find('=') - 2);
      if (known(long_names, name)) continue;
      const std::string near = tracer::nearest_name(name, long_names);
      return at.label + ": error: unknown option '--" + name + "'" +
             (near.empty() ? "" : "; did you mean '--" + near + "'?") + " (see " + at.label + " --help)";
    }
    if (word.size() >= 2 && word[0] == '-' && !std::isdigit(static_cast<unsigned char>(word[1])) && word[1] != '.') {
      const std::string name = word.substr(1, 1);
      if (known(short_names, name)) continue;
      const std::string near = tracer::nearest_name(word.substr(1), long_names);
      return at.label + ": error: unknown option '" + word + "'" +
             (near.empty() ? "" : "; did you mean '--" + near + "'?") + " (see " + at.label + " --help)";
    }
  }
  if (!stray.empty()) return at.label + ": error: unexpected argument '" + stray.front() + "' (see " + at.label + " --help)";
  return {};
}

// `--view`, the same for `render` and `view` (checked by parse_view_option).
void add_view_option(CLI::App* cmd, std::string& view) {
  cmd->add_option("--view", view, "front|back|left|right|top|three-quarter (auto-framed)")->capture_default_str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"skelray: ray-traced stills of character skeletons (.skel)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "skelray 0.1.0");

  tracer::InfoOptions info;
  CLI::App* info_cmd = app.add_subcommand("info", "Print the joint tree of a .skel file (or --json)");
  info_cmd->add_option("file", info.file, ".skel file, or .bvh motion capture")->required();
  info_cmd->add_flag("--json", info.json, "Machine-readable output: every joint's matrices and box corners");
  info_cmd->add_flag("--strict", info.strict, "Treat warnings as errors");
  info_cmd->add_option("--anim", info.anim, "Pose the skeleton with a .anim file");
  info_cmd->add_option("--time", info.time, "Time in seconds at which --anim (or a BVH file's motion) poses it")->capture_default_str();
  info_cmd->add_option("--scale", info.scale, "BVH files: multiply every length by this")->capture_default_str();
  info_cmd->add_option("--up-axis", info.up_axis, "BVH files: the axis the file holds up, y or z (turned to y up)")
      ->capture_default_str();
  info_cmd->add_option("--skin", info.skin, "Skin a .skin mesh on the posed skeleton (--json lists its vertices)");
  add_joint_shape_option(info_cmd, info.shape);

  tracer::RenderOptions r;
  CLI::App* render_cmd = app.add_subcommand("render", "Ray-trace a .skel file to an image");
  render_cmd->add_option("file", r.file, ".skel file, or .bvh motion capture (its skeleton and motion)")->required();
  render_cmd->add_option("-o,--output", r.output, "Output image: .png .jpg .tif (display) or .exr .hdr (linear)")
      ->required();
  render_cmd->add_option("--width", r.width, "Image width in pixels")->capture_default_str();
  render_cmd->add_option("--height", r.height, "Image height in pixels")->capture_default_str();
  render_cmd->add_option("--spp", r.spp, "Samples per pixel")->capture_default_str();
  render_cmd->add_option("--seed", r.seed, "Random seed")->capture_default_str();
  render_cmd->add_option("--threads", r.threads, "Worker threads (0: all cores)")->capture_default_str();
  render_cmd->add_flag("-q,--quiet", r.quiet, "No progress or summary on stderr");
  render_cmd->add_flag("--strict", r.strict, "Treat warnings in the .skel file as errors");
  render_cmd->add_flag("--no-ground", r.no_ground, "No ground plane (same as --ground none)");
  render_cmd->add_option("--ground", r.ground, "visible|catcher|none: a catcher is invisible but keeps its shadow in alpha")
      ->capture_default_str();
  std::string aov_names;
  for (const std::string& n : tracer::kAovNames) aov_names += (aov_names.empty() ? "" : ",") + n;
  render_cmd->add_option("--aov", r.aov, "EXR layers: all (every one but samples), none or a list of " + aov_names)
      ->capture_default_str();
  render_cmd->add_flag("--exr-float", r.exr_float, "EXR RGBA as float32 (default half)");
  render_cmd->add_option("--exr-compression", r.exr_compression, "none|rle|zips|zip|piz (lossless); pxr24|b44|b44a|dwaa|dwab")
      ->capture_default_str();
  render_cmd->add_option("--png-bits", r.png_bits, "PNG bit depth: 8 (dithered) or 16")->capture_default_str();
  render_cmd->add_option("--turntable", r.turntable, "Render N frames orbiting the skeleton (output needs a #### pattern)");
  render_cmd->add_option("--elevation", r.elevation, "Turntable camera height in degrees")->capture_default_str();
  render_cmd->add_option("--distance", r.distance, "Turntable distance (0: fitted to every angle)")->capture_default_str();
  render_cmd->add_option("--start-angle", r.start_angle, "Turntable azimuth of frame 0 (0: front)")->capture_default_str();
  render_cmd->add_option("--degrees", r.degrees, "Turntable sweep in degrees")->capture_default_str();
  render_cmd->add_option("--camera-path", r.camera_path, "Keyframed camera path (JSON, see README)");
  render_cmd->add_flag("--follow", r.follow, "With --anim: the camera follows the figure, framed on its size, not its path");
  render_cmd->add_option("--follow-smooth", r.follow_smooth, "--follow: seconds over which the followed centre is averaged")
      ->capture_default_str();
  render_cmd->add_option("--frames", r.frames, "Only frame numbers FIRST-LAST");
  render_cmd->add_option("--frame-step", r.frame_step, "Every Nth frame")->capture_default_str();
  render_cmd->add_option("--start-frame", r.start_frame, "Number of the first frame in file names (plates: 1001)")
      ->capture_default_str();
  render_cmd->add_flag("--force", r.force, "Re-render frames that exist (default: skip them)");
  render_cmd->add_option("--chunk", r.chunk, "Render only part K of N of the frames: K/N, 1-based (farm tasks: $SLURM_ARRAY_TASK_ID/N)");
  render_cmd->add_flag("--assemble", r.assemble, "Render nothing: check every frame reads whole, then write the contact sheet and movie");
  render_cmd->add_option("--progress-format", r.progress_format, "text, or json: one JSON event a line on stdout (see README)")
      ->capture_default_str();
  render_cmd->add_flag("--no-pipeline", r.no_pipeline, "Write each frame before rendering the next (one film in memory, not two)");
  render_cmd->add_option("--anim", r.anim, "Play a .anim keyframe animation");
  render_cmd->add_option("--fps", r.fps, "Frames per second (default 24; a BVH file's own rate)");
  render_cmd->add_option("--time-range", r.time_range, "Animation span T0-T1 in seconds (default: the file's range)");
  render_cmd->add_option("--time", r.time, "With --anim: one still of the animation at this time in seconds");
  std::string max_memory;
  render_cmd->add_option("--max-memory", max_memory, "Refuse jobs needing more memory than this (e.g. 8G; default 3/4 of RAM)");
  render_cmd->add_option("--contact-sheet", r.contact_sheet, "Also write every frame, small, on one image");
  render_cmd->add_option("--camera-chan", r.camera_chan, "Also write every frame's camera as Nuke .chan (frame, translation, ZXY rotation in degrees, vertical FOV)");
  render_cmd->add_option("--movie", r.movie, "Also make a movie of the frames: .mp4 (H.264), .webm (VP9, alpha with --transparent), .gif; at --fps");
  render_cmd->add_option("--shutter", r.shutter, "Motion blur: shutter open for this fraction of a frame")
      ->capture_default_str();
  render_cmd->add_flag("--transparent", r.transparent, "Alpha 0 where nothing is hit (no sky)");
  add_view_option(render_cmd, r.view);
  render_cmd->add_option("--camera-pos", r.camera_pos, "Explicit camera position X,Y,Z");
  render_cmd->add_option("--look-at", r.look_at, "Point the explicit camera looks at (default: bounds centre)");
  render_cmd->add_option("--up", r.up, "Up vector of the explicit camera")->capture_default_str();
  render_cmd->add_option("--fov", r.fov, "Vertical field of view in degrees")->capture_default_str();
  add_look_options(render_cmd, r);
  render_cmd->add_flag("--boxes", r.boxes, "With --skin: draw the joint boxes too, seen through a ghosted skin");
  render_cmd->add_option("--noise", r.noise, "Adaptive sampling: stop a pixel once its relative error is below this (e.g. 0.02); --spp is the most")
      ->capture_default_str();
  render_cmd->add_option("--time-limit", r.time_limit, "Seconds per frame: the largest power-of-two spp (up to --spp) that fits, after a 16-spp pilot")
      ->capture_default_str();
  render_cmd->add_option("--pose", r.pose, "Set a DOF over the file's pose: JOINT.DOF=VALUE (JOINT a name or #index; DOF rotx..transz; radians), repeatable; clamped to its limits");

  tracer::SubmitOptions s;
  CLI::App* submit_cmd = app.add_subcommand(
      "submit", "Render a sequence on a farm: a Slurm job array, one task per chunk, then a check of every frame");
  submit_cmd->add_option("--engine", s.engine, "The farm's scheduler")->required()->check(CLI::IsMember({"slurm"}));
  submit_cmd->add_option("--frames-per-task", s.frames_per_task, "The most frames one array task renders")
      ->capture_default_str();
  submit_cmd->add_option("--partition", s.partition, "Slurm partition of every job (default: the cluster's)");
  submit_cmd->add_option("--time", s.time, "Time limit of each task and of the assembly (Slurm's syntax: 30, 2:00:00, 1-12)");
  submit_cmd->add_option("--cpus-per-task", s.cpus_per_task, "CPUs Slurm gives each task (default: Slurm's)");
  submit_cmd->add_option("--job-name", s.job_name, "Slurm job name (default: from the output's name)");
  submit_cmd->add_flag("--dry-run", s.dry_run, "Print the sbatch scripts; write and submit nothing");
  submit_cmd->add_flag("--wait", s.wait, "Wait for the assembly; exit 1 if a task or the assembly failed");
  submit_cmd->add_option("render", s.render_args, "After --: render FILE.skel -o OUT.####.exr [render's options]")
      ->required();

  tracer::BenchOptions b;
  b.file = std::string(SKELRAY_DATA_DIR) + "/dragon.skel";
  CLI::App* bench_cmd = app.add_subcommand("bench", "Benchmark the renderer against plain Embree on the same rays");
  bench_cmd->add_option("file", b.file, ".skel file")->capture_default_str();
  bench_cmd->add_option("--width", b.width, "Image width in pixels of the benchmark's camera rays")->capture_default_str();
  bench_cmd->add_option("--height", b.height, "Image height in pixels of the benchmark's camera rays")->capture_default_str();
  bench_cmd->add_option("--spp", b.spp, "Samples (camera rays) per pixel")->capture_default_str();
  bench_cmd->add_option("--threads", b.threads, "Worker threads (0: all cores)")->capture_default_str();
  bench_cmd->add_option("--repeats", b.repeats, "Runs of each; the best is reported")->capture_default_str();
  bench_cmd->add_flag("--convergence", b.convergence, "Instead: RMSE vs a 4096-spp reference at 4..1024 spp, Sobol vs random");
  bench_cmd->add_flag("--denoise", b.denoise,
                      "With --convergence: raw vs --denoise RMSE at 4..256 spp, overall and near joints' edges (with "
                      "--skin: also the skinned mesh)");
  bench_cmd->add_option("--skin", b.skin, "Also a .skin mesh: skinned vs boxes, per-frame skinning and refit");
  bench_cmd->add_option("--skin-vertices", b.skin_vertices, "With --skin: also a generated mesh of N vertices");
  add_joint_shape_option(bench_cmd, b.shape);
  bench_cmd->add_option("--noise", b.noise, "Instead: the render alone with adaptive sampling at this noise (--spp the most), its rays/s");
  bench_cmd->add_flag("--env-sun", b.env_sun, "Instead: an environment map with a small sun, RMSE and time of cosine sky rays vs MIS");
  bench_cmd->add_flag("--scale", b.scale, "Instead: parse, build, FK and Embree times of generated 10^2..10^6-joint skeletons");

  tracer::GenerateCommandOptions g;
  CLI::App* generate_cmd = app.add_subcommand("generate", "Write a generated .skel skeleton of N joints (tests, benchmarks)");
  generate_cmd->add_option("--joints", g.joints, "Number of joints, 1 to 10^8")->required();
  generate_cmd->add_option("--shape", g.shape, "tree (a creature) | chain (one deep chain) | star (one root, N-1 children)")
      ->capture_default_str();
  generate_cmd->add_option("--seed", g.seed, "Seed of the limits and poses")->capture_default_str();
  generate_cmd->add_option("-o,--output", g.output, "Output .skel file (written atomically)")->required();

  tracer::MovieCommandOptions m;
  CLI::App* movie_cmd = app.add_subcommand("movie", "Encode the frames of a pattern on disk as an .mp4, .webm or .gif movie");
  movie_cmd->add_option("pattern", m.pattern, "Frames on disk: out.####.png, out.%04d.exr (every file of the pattern, in number order)")->required();
  movie_cmd->add_option("-o,--output", m.output, "The movie: .mp4 (H.264), .webm (VP9, with alpha) or .gif (written atomically)")->required();
  movie_cmd->add_option("--fps", m.fps, "Frames per second (23.976 is 24000/1001)")->capture_default_str();
  movie_cmd->add_option("--exposure", m.exposure, "EXR frames: exposure in stops, as render's")->capture_default_str();
  movie_cmd->add_option("--tonemap", m.tonemap, "EXR frames: aces|filmic|shoulder|none, as render's")->capture_default_str();
  movie_cmd->add_option("--frames", m.frames, "Only frame numbers FIRST-LAST (each must exist)");
  movie_cmd->add_option("--max-memory", m.max_memory, "Refuse movies needing more memory than this (e.g. 1G; default 3/4 of RAM)");
  movie_cmd->add_flag("-q,--quiet", m.quiet, "No summary on stderr");

  tracer::ExportOptions x;
  CLI::App* export_cmd = app.add_subcommand("export", "Write a skeleton, its animation and skin as glTF 2.0 (.glb or .gltf)");
  export_cmd->add_option("file", x.file, ".skel file")->required();
  export_cmd->add_option("-o,--output", x.output, "The file: .glb (binary) or .gltf (JSON, buffer embedded); written atomically")
      ->required();
  export_cmd->add_option("--anim", x.anim, "A .anim whose frames become the file's animation");
  export_cmd->add_option("--skin", x.skin, "A .skin mesh, exported as a skinned mesh");
  export_cmd->add_option("--fps", x.fps,
                         "Frames per second sampled from --anim or a BVH file (LINEAR keys; default: a BVH file's own "
                         "rate, 1 / Frame Time, else 24)");
  export_cmd->add_option("--colors", x.colors, "side|joint|depth|single: the joints' material colours, as render's")
      ->capture_default_str();
  add_joint_shape_option(export_cmd, x.shape);
  export_cmd->add_flag("--strict", x.strict, "Treat warnings as errors");
  export_cmd->add_flag("-q,--quiet", x.quiet, "No summary line on stderr");

  tracer::ViewOptions v;
  CLI::App* view_cmd = app.add_subcommand("view", "Show a .skel file in a window, ray-traced progressively; orbit, pose, save");
  view_cmd->add_option("files", v.files, ".skel files, shown one after another (N / P)")->required();
  view_cmd->add_option("--width", v.settings.width, "Window width in pixels")->capture_default_str();
  view_cmd->add_option("--height", v.settings.height, "Window height in pixels")->capture_default_str();
  view_cmd->add_option("--spp", v.settings.spp, "Samples per pixel the view refines to (and saves with)")->capture_default_str();
  view_cmd->add_option("--seed", v.settings.seed, "Random seed")->capture_default_str();
  view_cmd->add_option("--threads", v.settings.threads, "Worker threads (0: all cores)")->capture_default_str();
  add_look_options(view_cmd, v.settings);
  add_view_option(view_cmd, v.settings.view);
  view_cmd->add_option("--anim", v.settings.anim, "A .anim to play (Space), scrub in the panel");
  view_cmd->add_option("--preview-scale", v.settings.preview_scale, "After a change, first an image this many times smaller")
      ->capture_default_str();
  view_cmd->add_flag("--strict", v.settings.strict, "Treat warnings as errors");
  view_cmd->add_option("--screenshot", v.screenshot, "Save the window's pixels to this PNG after --after passes, then quit");
  view_cmd->add_option("--after", v.after, "Progressive passes before --screenshot")->capture_default_str();
  view_cmd->add_option("--script", v.script, "Run a view script (orbit, view, select, dof, save, screenshot, quit, ...)");
  view_cmd->add_flag("--no-ui", v.no_ui, "Start with the panel hidden (H shows it)");
  view_cmd->add_flag("-q,--quiet", v.quiet, "Nothing on stderr but errors");

  // A file-size limit (ulimit -f) must fail the write, not kill the
  // program before it can remove its temporary file.
  std::signal(SIGXFSZ, SIG_IGN);
  // Parses a command line, or says what is wrong with it and gives the exit code.
  auto parse = [&app](int count, char** words) -> std::optional<int> {
    try {
      app.parse(count, words);
    } catch (const CLI::ExtrasError& e) {
      const Invoked at = invoked_command(app, count, words);
      const std::string message = unexpected_argument_message(app, at.command->remaining(false), count, words);
      if (message.empty()) return app.exit(e) == 0 ? 0 : tracer::kExitBadInput;
      std::fprintf(stderr, "%s\n", message.c_str());
      return tracer::kExitBadInput;
    } catch (const CLI::ParseError& e) {
      // Usage errors are bad input too (exit 2); --help and --version exit 0.
      if (e.get_exit_code() != 0 && invoked_command(app, count, words).command == &app) {
        const std::string message = unexpected_argument_message(app, {}, count, words);
        if (!message.empty()) {
          std::fprintf(stderr, "%s\n", message.c_str());
          return tracer::kExitBadInput;
        }
      }
      const int code = app.exit(e);
      return code == 0 ? 0 : tracer::kExitBadInput;
    }
    return std::nullopt;
  };
  if (std::optional<int> code = parse(argc, argv)) return *code;
  // submit's render words are parsed by render's own options (into `r`),
  // so submit refuses what render would; the render branch then submits.
  const bool submitting = bool(*submit_cmd);
  if (submitting) {
    if (s.render_args.front() != "render") {
      std::fprintf(stderr, "skelray submit: error: expected 'render' and its arguments after --, found '%s'\n",
                   s.render_args.front().c_str());
      return tracer::kExitBadInput;
    }
    std::vector<char*> words = {argv[0]};
    for (std::string& w : s.render_args) words.push_back(w.data());
    if (std::optional<int> code = parse(int(words.size()), words.data())) return *code;
  }
  try {
    if (*info_cmd) return tracer::run_info(info);
    if (*render_cmd) {
      r.max_memory_bytes = tracer::default_max_memory();
      if (!max_memory.empty() && !tracer::parse_memory_size(max_memory, r.max_memory_bytes)) {
        std::fprintf(stderr, "skelray render: error: --max-memory expects a size such as 512M or 8G, found '%s'\n",
                     max_memory.c_str());
        return tracer::kExitBadInput;
      }
      for (int i = 0; i < argc; ++i) r.command_line += (i ? " " : "") + std::string(argv[i]);
      return submitting ? tracer::run_submit(s, r) : tracer::run_render(r);
    }
    if (*bench_cmd) return tracer::run_bench(b);
    if (*view_cmd) return tracer::run_view(v);
    if (*generate_cmd) return tracer::run_generate(g);
    if (*movie_cmd) return tracer::run_movie(m);
    if (*export_cmd) return tracer::run_export(x);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "skelray: error: out of memory (see --max-memory)\n");
    return tracer::kExitFailure;
  } catch (const std::exception& e) {
    // Third-party exceptions stop here, as a message.
    std::fprintf(stderr, "skelray: error: %s\n", e.what());
    return tracer::kExitFailure;
  }
  return tracer::kExitOk;
}
