// `skelray bench --env-sun`: an environment map with a small bright sun, cosine sky rays alone against the map's importance sampling.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "scene/materials.h"
#include "tracer/cli/commands.h"
#include "tracer/job/inputs.h"
#include "tracer/kernel/env_sampling.h"
#include "tracer/cli/bench_support.h"
#include "tracer/kernel/render.h"

namespace tracer {
namespace {

// A 512×256 lat-long sky made here: a blue gradient from the horizon to
// the zenith, a dim grey below, and a sun disc 1.5 texels in radius (about
// 1.6° across, 9 texels) at 10^4 times the zenith's radiance, toward the
// default --sun-dir.
Texture sun_map(glm::vec3& sun_dir) {
  const int w = 512, h = 256;
  const glm::vec3 zenith(0.25f, 0.35f, 0.6f), horizon(0.6f, 0.65f, 0.7f), below(0.08f);
  std::vector<glm::vec3> t(size_t(w) * size_t(h));
  for (int y = 0; y < h; ++y) {
    const float up = 1.0f - (float(y) + 0.5f) / float(h / 2);  // 1 at the zenith, 0 at the horizon
    for (int x = 0; x < w; ++x) t[size_t(y) * size_t(w) + size_t(x)] = up > 0 ? horizon + (zenith - horizon) * up : below;
  }
  sun_dir = glm::normalize(glm::vec3(-0.45f, 1.0f, 0.55f));
  const glm::vec2 uv = latlong_uv(sun_dir);
  const float cx = uv.x * float(w), cy = (1.0f - uv.y) * float(h);
  for (int y = int(cy) - 3; y <= int(cy) + 3; ++y)
    for (int x = int(cx) - 3; x <= int(cx) + 3; ++x)
      if (std::hypot(float(x) + 0.5f - cx, float(y) + 0.5f - cy) <= 1.5f)
        t[size_t(y) * size_t(w) + size_t(x)] = zenith * 1e4f;
  return Texture(w, h, std::move(t));
}

}  // namespace

int run_env_bench(const BenchOptions& o) {
  const int w = 320, h = 180, reference_spp = 1024;
  LoadReport report;
  std::optional<skel::Skeleton> s = load_skeleton_file(o.file, false, ~uint64_t{0}, o.shape, report);
  print_report(report);
  if (!s) return kExitBadInput;
  const std::vector<glm::dmat4> world = skel::world_from_joints(*s, skel::rest_pose(*s));
  scene::EmbreeDevice device;
  scene::SkeletonScene sc;
  if (const std::string err = scene::build_scene(device, *s, world, {}, sc); !err.empty()) {
    std::fprintf(stderr, "skelray bench: error: %s\n", err.c_str());
    return kExitFailure;
  }
  glm::vec3 sun_dir;
  const Texture map = sun_map(sun_dir);
  using Clock = std::chrono::steady_clock;
  auto t0 = Clock::now();
  const EnvDistribution env(map);
  const double build_ms = std::chrono::duration<double>(Clock::now() - t0).count() * 1e3;
  double big_ms = 0;
  {
    // What the tables of a large map cost to build (their texels do not
    // matter, only their count).
    const Texture big(4096, 2048, std::vector<glm::vec3>(size_t(4096) * 2048, glm::vec3(0.5f)));
    t0 = Clock::now();
    const EnvDistribution big_env(big);
    big_ms = std::chrono::duration<double>(Clock::now() - t0).count() * 1e3;
  }
  SceneView sv;
  sv.scene = &sc;
  scene::make_camera_frame(scene::frame_points(skel::all_box_corners(*s, world), scene::View::kThreeQuarter, w, h), w, h,
                           sv.camera);
  sv.joint_albedo = scene::joint_albedos(*s, scene::ColorMode::kSide);
  sv.lighting.sun.irradiance = glm::vec3(0);  // the map holds the sun (--sun-strength 0)
  sv.environment = &map;
  sv.env_distribution = &env;
  RenderSettings st;
  st.width = w;
  st.height = h;
  st.threads = o.threads;
  std::printf("bench --env-sun: %s, %dx%d, a %dx%d map with a 1.6-degree sun at 10^4 x the sky, reference 2 x %d spp "
              "MIS (other seeds), %s threads\n",
              o.file.c_str(), w, h, map.width(), map.height(), reference_spp,
              o.threads ? std::to_string(o.threads).c_str() : "all");
  RenderStats stats;
  st.spp = reference_spp;
  const BenchReference reference = make_reference(sv, st);
  std::printf("  sampling tables built in %.2f ms (%zu KiB; a 4096x2048 map's in %.0f ms)\n", build_ms, env.bytes() / 1024,
              big_ms);
  std::printf("  reference in %.1f s, its own RMSE %.5f (removed below)\n", reference.seconds,
              std::sqrt(reference.variance));
  std::printf("    %6s | %12s %9s | %12s %9s | %s\n", "spp", "cosine RMSE", "seconds", "MIS RMSE", "seconds",
              "cosine/MIS RMSE");
  const int counts[] = {16, 64, 256};
  double e[2][3], t[2][3];
  for (int i = 0; i < 3; ++i) {
    for (int m = 0; m < 2; ++m) {
      st.spp = counts[i];
      st.seed = 7;
      st.env_importance = m == 1;
      double best = 1e300;
      Film f;
      for (int r = 0; r < std::max(1, o.repeats); ++r) {
        render(sv, st, stats, f);
        best = std::min(best, stats.seconds);
      }
      e[m][i] = reference.error(f);
      t[m][i] = best;
    }
    std::printf("    %6d | %12.5f %9.3f | %12.5f %9.3f | %.1f\n", counts[i], e[0][i], t[0][i], e[1][i], t[1][i],
                e[0][i] / e[1][i]);
  }
  // Cosine rays' error falls as spp^-1/2 once the sun is found at all:
  // the samples they would need for MIS's 64-spp error, and that time.
  const double spp_needed = 256.0 * std::pow(e[0][2] / e[1][1], 2.0);
  std::printf("    MIS at 64 spp (%.3f s) = cosine rays alone at about %.0f spp (%.1f s, extrapolated as spp^-0.5 from "
              "256): %.0fx faster\n",
              t[1][1], spp_needed, t[0][2] * spp_needed / 256.0, t[0][2] * spp_needed / 256.0 / t[1][1]);
  return kExitOk;
}

}  // namespace tracer
