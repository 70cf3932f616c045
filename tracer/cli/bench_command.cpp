// `skelray bench`: the renderer against plain Embree on the same rays, and the convergence benchmark.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "scene/materials.h"
#include "tracer/cli/commands.h"
#include "tracer/job/inputs.h"
#include "tracer/job/look.h"
#include "tracer/cli/generate.h"
#include "tracer/cli/bench_support.h"
#include "tracer/kernel/denoise.h"
#include "tracer/kernel/render.h"

namespace tracer {
namespace {

// Builds a scene, printing Embree's error (if any) as the bench's; false on error.
bool build_or_report(const scene::EmbreeDevice& device, const skel::Skeleton& s, const std::vector<glm::dmat4>& world,
                     const scene::SceneOptions& options, scene::SkeletonScene& out) {
  const std::string err = scene::build_scene(device, s, world, options, out);
  if (!err.empty()) std::fprintf(stderr, "skelray bench: error: %s\n", err.c_str());
  return err.empty();
}

auto rate = [](const RenderStats& s) { return double(s.rays()) / s.seconds; };

// Log-log interpolation between two measured points: where `y` lies from
// y0 to y1 on a log scale (0 at y0, 1 at y1), and the value a fraction `a`
// of the way from x0 to x1 on one.
double log_fraction(double y0, double y1, double y) { return std::log(y0 / y) / std::log(y0 / y1); }
double log_lerp(double x0, double x1, double a) { return std::exp(std::log(x0) + a * std::log(x1 / x0)); }

// Renders the view and traces the same rays with plain Embree, alternating
// so both see the same machine state; keeps the best of each.
void render_and_trace(const SceneView& sv, const RenderSettings& st, int repeats, RenderStats& best_render,
                      RenderStats& best_plain) {
  best_render.seconds = best_plain.seconds = 1e300;
  for (int r = 0; r < std::max(1, repeats); ++r) {
    RenderStats s;
    render(sv, st, s);
    if (s.seconds < best_render.seconds) best_render = s;
    const RenderStats p = trace_only(sv, st);
    if (p.seconds < best_plain.seconds) best_plain = p;
  }
}

void print_rates(const char* label, const RenderStats& render_stats, const RenderStats& plain) {
  std::printf("  %-22s %8.3f s  %8.2f M rays/s;  plain Embree %8.3f s  %8.2f M rays/s;  ratio %.1f%%\n", label,
              render_stats.seconds, rate(render_stats) * 1e-6, plain.seconds, rate(plain) * 1e-6,
              100.0 * rate(render_stats) / rate(plain));
}

// A generated mesh of about `vertices` vertices wrapped around the
// skeleton: a closed tube along the longest axis of its bounds, each vertex
// bound to its two nearest joint pivots (weights by inverse distance), the
// bind pose being the current pose.
skel::SkinMesh generate_mesh(const skel::Skeleton& s, const std::vector<glm::dmat4>& world, size_t vertices) {
  const skel::Bounds b = skel::skeleton_bounds(s, world);
  const glm::dvec3 e = b.extent(), c = b.center();
  const int axis = e.x >= e.y && e.x >= e.z ? 0 : e.y >= e.z ? 1 : 2;
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  const int segments = std::max(8, int(std::sqrt(double(vertices))));
  const int rings = std::max(2, int(vertices / size_t(segments)));
  skel::SkinMesh m;
  m.path = "generated";
  m.bindings = world;
  m.influence_begin.push_back(0);
  for (int r = 0; r < rings; ++r) {
    for (int k = 0; k < segments; ++k) {
      const double a = 2.0 * M_PI * k / segments;
      glm::dvec3 n(0);
      n[u] = std::cos(a);
      n[v] = std::sin(a);
      glm::dvec3 p = c;
      p[axis] = b.min[axis] + e[axis] * r / (rings - 1);
      p[u] += 0.5 * e[u] * n[u];
      p[v] += 0.5 * e[v] * n[v];
      m.positions.push_back(p);
      m.normals.push_back(n);
      // The two nearest pivots.
      int j0 = 0, j1 = 0;
      double d0 = 1e300, d1 = 1e300;
      for (size_t j = 0; j < world.size(); ++j) {
        const double d = glm::length(glm::dvec3(world[j][3]) - p);
        if (d < d0) {
          d1 = d0, j1 = j0;
          d0 = d, j0 = int(j);
        } else if (d < d1) {
          d1 = d, j1 = int(j);
        }
      }
      const double w0 = 1.0 / (d0 + 1e-9), w1 = world.size() > 1 ? 1.0 / (d1 + 1e-9) : 0.0;
      m.influences.push_back({j0, float(w0 / (w0 + w1))});
      if (w1 > 0) m.influences.push_back({j1, float(w1 / (w0 + w1))});
      m.influence_begin.push_back(int(m.influences.size()));
    }
  }
  for (int r = 0; r + 1 < rings; ++r) {
    for (int k = 0; k < segments; ++k) {
      const int a0 = r * segments + k, a1 = r * segments + (k + 1) % segments;
      const int b0 = a0 + segments, b1 = a1 + segments;
      m.triangles.push_back({a0, a1, b1});
      m.triangles.push_back({a0, b1, b0});
    }
  }
  return m;
}

// Per-frame skinning and refit of `mesh`: a dynamic scene updated between
// two poses (the bind pose and the skeleton turned 10 degrees), and a full
// build of a still scene for comparison. False (reported) if Embree fails.
bool bench_skin_updates(const char* label, const skel::Skeleton& s, const std::vector<glm::dmat4>& world,
                        const skel::SkinMesh& mesh, int frames) {
  using Clock = std::chrono::steady_clock;
  std::vector<glm::dmat4> turned = world;
  const glm::dmat4 r = glm::rotate(glm::dmat4(1.0), 10.0 * M_PI / 180.0, glm::dvec3(0, 1, 0));
  for (glm::dmat4& w : turned) w = r * w;
  scene::EmbreeDevice device;
  scene::SceneOptions o;
  o.skin = &mesh;
  o.boxes = false;
  o.dynamic = true;
  scene::SkeletonScene sc;
  auto t0 = Clock::now();
  if (!build_or_report(device, s, world, o, sc)) return false;
  const double dynamic_build = std::chrono::duration<double>(Clock::now() - t0).count();
  double skin = 0, refit = 0;
  for (int f = 0; f < frames; ++f) {
    scene::update_scene(device, s, {f % 2 ? world : turned}, sc);
    skin += sc.skin_seconds;
    refit += sc.commit_seconds;
  }
  o.dynamic = false;
  scene::SkeletonScene still;
  t0 = Clock::now();
  if (!build_or_report(device, s, world, o, still)) return false;
  const double still_build = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("  %s: %zu vertices, %zu triangles; per frame (mean of %d): skinning %.3f ms, refit + commit %.3f ms; "
              "first build %.1f ms (refittable), %.1f ms (still, full quality)\n",
              label, mesh.positions.size(), mesh.triangles.size(), frames, skin / frames * 1e3, refit / frames * 1e3,
              dynamic_build * 1e3, still_build * 1e3);
  return true;
}

// RMSE against a 4096-spp reference at 4..1024 spp, for the Sobol sampler
// and for independent random points, with the fitted convergence rate and
// the time each needs to reach a common noise level.
int run_convergence_bench(const BenchOptions& o) {
  const int w = 320, h = 180, reference_spp = 4096;
  std::printf("bench --convergence: %dx%d, reference 2 x %d spp (other seeds), %s threads\n", w, h, reference_spp,
              o.threads ? std::to_string(o.threads).c_str() : "all");
  const std::string folder = o.file.substr(0, o.file.find_last_of('/') + 1);
  for (const std::string& file : {folder + "test.skel", o.file}) {
    LoadReport skeleton_report;
    std::optional<skel::Skeleton> s = load_skeleton_file(file, false, ~uint64_t{0}, o.shape, skeleton_report);
    print_report(skeleton_report);
    if (!s) return kExitBadInput;
    const std::vector<glm::dmat4> world = skel::world_from_joints(*s, skel::rest_pose(*s));
    scene::EmbreeDevice device;
    scene::SkeletonScene sc;
    if (!build_or_report(device, *s, world, {}, sc)) return kExitFailure;
    SceneView sv;
    sv.scene = &sc;
    scene::make_camera_frame(scene::frame_points(skel::all_box_corners(*s, world), scene::View::kThreeQuarter, w, h), w,
                             h, sv.camera);
    sv.joint_albedo = scene::joint_albedos(*s, scene::ColorMode::kSide);
    RenderSettings st;
    st.width = w;
    st.height = h;
    st.threads = o.threads;
    st.spp = reference_spp;
    st.seed = 1000;
    RenderStats stats;
    const BenchReference reference = make_reference(sv, st);
    std::printf("  %s: reference (2 x %d spp) in %.1f s, its own RMSE %.6f (removed below)\n", file.c_str(),
                reference_spp, reference.seconds, std::sqrt(reference.variance));
    std::printf("    %6s | %12s %9s | %12s %9s | %s\n", "spp", "Sobol RMSE", "seconds", "random RMSE", "seconds",
                "random/Sobol");
    const int counts[] = {4, 16, 64, 256, 1024};
    double e[2][5], t[2][5];
    for (int i = 0; i < 5; ++i) {
      for (int r = 0; r < 2; ++r) {
        st.spp = counts[i];
        st.seed = 7;
        st.random_sampling = r == 1;
        const Film f = render(sv, st, stats);
        e[r][i] = reference.error(f);
        t[r][i] = stats.seconds;
      }
      std::printf("    %6d | %12.6f %9.3f | %12.6f %9.3f | %.2f\n", counts[i], e[0][i], t[0][i], e[1][i], t[1][i],
                  e[1][i] / e[0][i]);
    }
    // Least-squares slope of log RMSE over log spp: RMSE ~ spp^-rate.
    for (int r = 0; r < 2; ++r) {
      double sx = 0, sy = 0, sxx = 0, sxy = 0;
      for (int i = 0; i < 5; ++i) {
        const double x = std::log(double(counts[i])), y = std::log(e[r][i]);
        sx += x, sy += y, sxx += x * x, sxy += x * y;
      }
      const double slope = (5 * sxy - sx * sy) / (5 * sxx - sx * sx);
      std::printf("    %s: RMSE falls as spp^-%.2f%s\n", r ? "random" : "Sobol ", -slope,
                  r ? " (independent sampling: 0.5)" : "");
    }
    // Time to the noise of random sampling at 256 spp, by log-log interpolation.
    const double target = e[1][3];
    for (int i = 0; i + 1 < 5; ++i) {
      if (e[0][i] >= target && e[0][i + 1] <= target) {
        const double a = log_fraction(e[0][i], e[0][i + 1], target);
        const double spp = log_lerp(counts[i], counts[i + 1], a), secs = log_lerp(t[0][i], t[0][i + 1], a);
        std::printf("    time to RMSE %.6f (random at 256 spp, %.3f s): Sobol %.0f spp, %.3f s (%.1fx faster)\n", target,
                    t[1][3], spp, secs, t[1][3] / secs);
        break;
      }
    }
  }
  return kExitOk;
}

// The scene of `file` (with `skin_file`, the skinned mesh instead of the
// boxes) seen from three-quarter at w × h, built in `sc`; false (reported)
// where it cannot be loaded or built.
struct BenchScene {
  std::optional<skel::Skeleton> skeleton;
  std::optional<skel::SkinMesh> skin;
  scene::EmbreeDevice device;
  scene::SkeletonScene sc;
  SceneView view;
};

bool load_bench_scene(const std::string& file, const std::string& skin_file, const BenchOptions& o, int w, int h,
                      BenchScene& out) {
  LoadReport report;
  out.skeleton = load_skeleton_file(file, false, ~uint64_t{0}, o.shape, report);
  if (out.skeleton && !skin_file.empty())
    out.skin = load_skin_file(skin_file, false, *out.skeleton, ~uint64_t{0}, report);
  print_report(report);
  if (!out.skeleton || (!skin_file.empty() && !out.skin)) return false;
  const skel::Skeleton& s = *out.skeleton;
  const std::vector<glm::dmat4> world = skel::world_from_joints(s, skel::rest_pose(s));
  scene::SceneOptions options;
  if (out.skin) {
    options.skin = &*out.skin;
    options.boxes = false;
  }
  if (!build_or_report(out.device, s, world, options, out.sc)) return false;
  out.view.scene = &out.sc;
  scene::make_camera_frame(scene::frame_points(skel::all_box_corners(s, world), scene::View::kThreeQuarter, w, h), w,
                           h, out.view.camera);
  out.view.joint_albedo = scene::joint_albedos(s, scene::ColorMode::kSide);
  return true;
}

// --convergence --denoise: raw and denoised RMSE against a 2 x 4096-spp
// reference at 4..256 spp, overall and within two pixels of a joint's
// edge, with the time of each (the denoised render as --denoise makes it:
// its edge band refined as edge_samples says, and the filter), and the
// fewest denoised samples and seconds that reach the raw 64- and 256-spp
// error.
int run_denoise_bench(const BenchOptions& o) {
  const int w = 320, h = 180, reference_spp = 4096;
  std::printf("bench --convergence --denoise: %dx%d, reference 2 x %d spp (other seeds), %s threads\n", w, h,
              reference_spp, o.threads ? std::to_string(o.threads).c_str() : "all");
  const std::string folder = o.file.substr(0, o.file.find_last_of('/') + 1);
  std::vector<std::pair<std::string, std::string>> cases = {{folder + "test.skel", ""}, {o.file, ""}};
  if (!o.skin.empty()) cases.push_back({o.file, o.skin});
  for (const auto& [file, skin] : cases) {
    BenchScene bs;
    if (!load_bench_scene(file, skin, o, w, h, bs)) return kExitBadInput;
    RenderSettings st;
    st.width = w;
    st.height = h;
    st.threads = o.threads;
    st.aovs = true;  // the edge map's joint IDs
    st.spp = reference_spp;
    st.seed = 1000;
    RenderStats stats;
    const BenchReference reference = make_reference(bs.view, st);
    const std::vector<bool> edge = joint_edge_pixels(reference.film, 2);
    size_t edge_pixels = 0;
    for (bool e : edge) edge_pixels += e;
    auto clean = [&](double e) { return std::sqrt(std::max(e * e - reference.variance, 1e-18)); };
    std::printf("  %s%s%s: reference RMSE %.6f (removed below); %zu of %d pixels within 2 px of a joint's edge\n",
                file.c_str(), skin.empty() ? "" : " with ", skin.c_str(), std::sqrt(reference.variance), edge_pixels, w * h);
    std::printf("    %5s | %10s %10s %8s | %10s %10s %8s %8s %8s\n", "spp", "raw RMSE", "at edges", "seconds",
                "denoised", "at edges", "seconds", "filter", "mean spp");
    const int counts[] = {4, 8, 16, 32, 64, 128, 256};
    constexpr int kCounts = 7;
    double raw[kCounts], denoised[kCounts], raw_seconds[kCounts], denoised_seconds[kCounts];
    DenoiseBuffers buffers;
    st.variance = true;
    for (int i = 0; i < kCounts; ++i) {
      st.spp = counts[i];
      st.seed = 7;
      st.edge_spp = 0;
      const Film f = render(bs.view, st, stats);
      raw[i] = reference.error(f);
      raw_seconds[i] = stats.seconds;
      const double raw_edge = clean(rgb_rmse(f, reference.film, edge));
      // --denoise's render: the same seed, the edge band refined.
      Look look;
      look.denoise = true;
      st.edge_spp = edge_samples(look, counts[i]);
      Film d = render(bs.view, st, stats);
      const auto t0 = std::chrono::steady_clock::now();
      std::string why;
      if (!denoise_film(d, render_denoise_params(), buffers, why)) {
        std::fprintf(stderr, "skelray bench: error: %s\n", why.c_str());
        return kExitFailure;
      }
      const double filter = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      denoised[i] = reference.error(d);
      denoised_seconds[i] = stats.seconds + filter;
      double taken = 0;
      for (float n : d.samples) taken += n;
      std::printf("    %5d | %10.6f %10.6f %8.3f | %10.6f %10.6f %8.3f %8.3f %8.1f\n", counts[i], raw[i], raw_edge,
                  raw_seconds[i], denoised[i], clean(rgb_rmse(d, reference.film, edge)), denoised_seconds[i], filter,
                  taken / double(d.samples.size()));
    }
    // The fewest denoised samples (of the base spp) and seconds reaching a
    // raw error, by log-log interpolation between the counts measured.
    for (int target_spp : {64, 256}) {
      const int t = target_spp == 64 ? 4 : 6;
      const double target = raw[t];
      double reach = 0, seconds = 0;
      for (int i = 0; i < kCounts && reach == 0; ++i) {
        if (denoised[i] > target) continue;
        if (i == 0) {
          reach = counts[0];
          seconds = denoised_seconds[0];
        } else {
          const double a = log_fraction(denoised[i - 1], denoised[i], target);
          reach = log_lerp(counts[i - 1], counts[i], a);
          seconds = log_lerp(denoised_seconds[i - 1], denoised_seconds[i], a);
        }
      }
      if (reach > 0)
        std::printf(
            "    denoised reaches the raw %d-spp RMSE %.6f at %.0f spp (%.1fx fewer), in %.3f s (raw %.3f s: %.1fx)\n",
            target_spp, target, reach, target_spp / reach, seconds, raw_seconds[t], raw_seconds[t] / seconds);
      else
        std::printf("    denoised does not reach the raw %d-spp RMSE %.6f within %d spp\n", target_spp, target,
                    counts[kCounts - 1]);
    }
  }
  return kExitOk;
}

}  // namespace

int run_bench(const BenchOptions& o) {
  // Figures of a run that cannot mean anything are not printed.
  auto bad_option = [](const std::string& message) {
    std::fprintf(stderr, "skelray bench: error: %s\n", message.c_str());
    return kExitBadInput;
  };
  if (o.width < 1 || o.height < 1 || o.width > 32768 || o.height > 32768)
    return bad_option("--width and --height must be between 1 and 32768");
  if (o.spp < 1 || o.spp > 1 << 20) return bad_option("--spp must be between 1 and 1048576");
  if (o.repeats < 1 || o.repeats > 1000) return bad_option("--repeats must be between 1 and 1000");
  if (std::string err = check_threads(o.threads); !err.empty()) return bad_option(err);
  if (!(o.noise >= 0) || o.noise > 1) return bad_option("--noise must be between 0 and 1");
  if (o.convergence && o.denoise) return run_denoise_bench(o);
  if (o.convergence) return run_convergence_bench(o);
  if (o.scale) return run_scale_bench(o);
  if (o.env_sun) return run_env_bench(o);
  LoadReport skeleton_report;
  std::optional<skel::Skeleton> skeleton = load_skeleton_file(o.file, false, ~uint64_t{0}, o.shape, skeleton_report);
  print_report(skeleton_report);
  if (!skeleton) return kExitBadInput;
  std::optional<skel::SkinMesh> skin;
  if (!o.skin.empty()) {
    LoadReport skin_report;
    skin = load_skin_file(o.skin, false, *skeleton, ~uint64_t{0}, skin_report);
    print_report(skin_report);
    if (!skin) return kExitBadInput;
  }
  const std::vector<glm::dmat4> world = skel::world_from_joints(*skeleton, skel::rest_pose(*skeleton));
  std::vector<glm::dvec3> points = skel::all_box_corners(*skeleton, world);
  if (skin) {
    std::vector<glm::vec3> p, n;
    skel::skin_vertices(*skin, world, p, n);
    points.insert(points.end(), p.begin(), p.end());
  }
  RenderSettings st;
  st.width = o.width;
  st.height = o.height;
  st.spp = o.spp;
  st.threads = o.threads;
  std::printf("bench: %s, %zu joints, %dx%d, %d spp, %s threads, best of %d\n", o.file.c_str(),
              skeleton->joints.size(), o.width, o.height, o.spp,
              o.threads ? std::to_string(o.threads).c_str() : "all", std::max(1, o.repeats));

  // The boxes, and the skinned mesh if any, under one camera.
  scene::EmbreeDevice device;
  scene::SkeletonScene boxes;
  if (!build_or_report(device, *skeleton, world, {}, boxes)) return kExitFailure;
  SceneView sv;
  sv.scene = &boxes;
  if (std::string err = scene::make_camera_frame(scene::frame_points(points, scene::View::kFront, o.width, o.height),
                                                o.width, o.height, sv.camera);
      !err.empty())
    return bad_option(err);
  sv.joint_albedo = scene::joint_albedos(*skeleton, scene::ColorMode::kJoint);
  if (o.noise > 0) {
    // Adaptive sampling: plain Embree would trace every sample, so only
    // the render's own rate means something.
    st.noise = o.noise;
    RenderStats best;
    best.seconds = 1e300;
    for (int r = 0; r < std::max(1, o.repeats); ++r) {
      RenderStats s;
      render(sv, st, s);
      if (s.seconds < best.seconds) best = s;
    }
    std::printf("  adaptive (--noise %g): %.3f s, %.2f M rays/s, %.1f samples a pixel of at most %d\n", double(o.noise),
                best.seconds, rate(best) * 1e-6, double(best.samples) / (double(o.width) * o.height), o.spp);
    return kExitOk;
  }
  RenderStats best_render, best_plain;
  render_and_trace(sv, st, o.repeats, best_render, best_plain);
  std::printf("  rays: %llu camera, %llu shadow, %llu sky (%.2f per sample)\n",
              static_cast<unsigned long long>(best_render.camera_rays),
              static_cast<unsigned long long>(best_render.shadow_rays),
              static_cast<unsigned long long>(best_render.sky_rays),
              double(best_render.rays()) / double(best_render.camera_rays));
  print_rates("boxes:", best_render, best_plain);
  {
    // Thread scaling: the same render on one thread and on all.
    RenderSettings one = st, all = st;
    one.threads = 1;
    RenderStats a, b;
    a.seconds = b.seconds = 1e300;
    for (int r = 0; r < std::max(1, o.repeats); ++r) {
      RenderStats s1, s2;
      render(sv, one, s1);
      render(sv, all, s2);
      if (s1.seconds < a.seconds) a = s1;
      if (s2.seconds < b.seconds) b = s2;
    }
    std::printf("  thread scaling: 1 thread %.3f s, %s threads %.3f s: %.2fx\n", a.seconds,
                o.threads ? std::to_string(o.threads).c_str() : "all", b.seconds, a.seconds / b.seconds);
  }
  {
    // The top level's build quality: high for stills (built once), low and
    // dynamic for sequences (rebuilt every frame): build, per-frame update
    // and render time of each, under the same camera and rays.
    using Clock = std::chrono::steady_clock;
    scene::SceneOptions dyn;
    dyn.dynamic = true;
    double build[2] = {1e300, 1e300}, update = 1e300, seconds[2] = {1e300, 1e300};
    for (int r = 0; r < std::max(1, o.repeats); ++r) {
      for (int q = 0; q < 2; ++q) {
        scene::SkeletonScene sc;
        const auto t0 = Clock::now();
        if (!build_or_report(device, *skeleton, world, q ? dyn : scene::SceneOptions{}, sc)) return kExitFailure;
        build[q] = std::min(build[q], std::chrono::duration<double>(Clock::now() - t0).count());
        if (q) {
          const auto t1 = Clock::now();
          scene::update_scene(device, *skeleton, {world}, sc);
          update = std::min(update, std::chrono::duration<double>(Clock::now() - t1).count());
        }
        SceneView v = sv;
        v.scene = &sc;
        RenderStats rs;
        render(v, st, rs);
        seconds[q] = std::min(seconds[q], rs.seconds);
      }
    }
    std::printf("  top level: high quality (stills) build %.2f ms, render %.3f s; low, dynamic (sequences) build "
                "%.2f ms, update %.2f ms a frame, render %.3f s\n",
                build[0] * 1e3, seconds[0], build[1] * 1e3, update * 1e3, seconds[1]);
  }
  if (!skin) return kExitOk;

  scene::SkeletonScene skinned;
  scene::SceneOptions so;
  so.skin = &*skin;
  so.boxes = false;
  if (!build_or_report(device, *skeleton, world, so, skinned)) return kExitFailure;
  sv.scene = &skinned;
  RenderStats skin_render, skin_plain;
  render_and_trace(sv, st, o.repeats, skin_render, skin_plain);
  print_rates("skinned mesh:", skin_render, skin_plain);
  std::printf("  skinned / boxes render time: %.2f\n", skin_render.seconds / best_render.seconds);
  if (!bench_skin_updates(o.skin.c_str(), *skeleton, world, *skin, 200)) return kExitFailure;
  if (o.skin_vertices > 0) {
    const skel::SkinMesh big = generate_mesh(*skeleton, world, size_t(o.skin_vertices));
    if (!bench_skin_updates("generated tube", *skeleton, world, big, 10)) return kExitFailure;
  }
  return kExitOk;
}

}  // namespace tracer
