// The ray tracer: camera rays, sun and sky shadow rays, Lambert shading, tiles in parallel.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/vec3.hpp>

#include "scene/camera.h"
#include "scene/embree_scene.h"
#include "scene/lights.h"
#include "tracer/kernel/env_sampling.h"
#include "tracer/kernel/film.h"
#include "tracer/kernel/sampler.h"
#include "tracer/kernel/texture.h"

namespace tracer {

// The most worker threads a render takes. TBB crashes making an arena of
// 100,000 threads; 1024 is beyond any machine this runs on and well within
// what TBB handles. The commands refuse more (check_threads); render()
// clamps to it.
constexpr int kMaxThreads = 1024;

// How to render: size, sampling and threading.
struct RenderSettings {
  int width = 960;
  int height = 540;
  int spp = 16;           // samples per pixel: Owen-scrambled Sobol points (sampler.h)
  uint32_t seed = 0;      // with (pixel, sample, dimension) fixes every random number
  int threads = 0;        // 0: all cores; at most kMaxThreads
  bool transparent = false;  // alpha 0 where no geometry (else the sky shows)
  // The ground is a shadow catcher: invisible, its shadow goes to alpha (and
  // the background is transparent).
  bool shadow_catcher = false;
  bool aovs = false;  // fill the film's AOVs (data layers, albedo, AO, shadow, Cryptomatte)
  // Keep each pixel's mean squared luminance (Film::lum_sq) and sample
  // count, from which the variance of its mean follows (the denoiser's).
  bool variance = false;
  // Edge refinement, with AOVs (not adaptive, not a progressive pass): a
  // pixel whose first spp samples met more than one surface (joints by
  // name, the ground, nothing), or within 2 of a change of the centre ray's
  // joint ID, takes samples up to this many. An edge's error is mostly how
  // its samples split between the surfaces, which no filter can see (the
  // denoiser's). Below 2 * spp: off.
  int edge_spp = 0;
  FilterKind filter = FilterKind::kTent;  // pixel filter, importance-sampled
  float filter_radius = 0;                // in pixels; 0: the filter's default
  // Independent random points instead of Sobol's (benchmarks: the baseline
  // the sampler's convergence is measured against).
  bool random_sampling = false;
  // With an environment map, each shading point (every path vertex with
  // bounces) also draws a sky ray from the map's light (EnvDistribution),
  // weighed against the cosine ray by the balance heuristic. False: cosine rays alone (the
  // baseline benchmarks compare with).
  bool env_importance = true;
  // With adaptive sampling, the unconverged pixels of a tile packed into
  // full packets each round (the same image, bit for bit). False: each 4×4
  // block keeps its packet, converged lanes empty (tests, benchmarks).
  bool compact_packets = true;
  // Adaptive sampling: > 0 stops each pixel, at a power-of-two count of at
  // least 16 samples, once the standard error of its luminance is below
  // `noise` times its mean (floored at 0.01); `spp` is then the most a pixel
  // takes. Decided per pixel from its own samples, so still deterministic.
  float noise = 0;
  // Diffuse bounces (0..kMaxBounces): 0 lights each hit by the sun and the
  // sky it sees; N follows the sky ray N times, each vertex lit by the sun,
  // the last by the sky.
  int bounces = 0;
  // Progressive display: only samples [first_sample, first_sample +
  // sample_count) of the spp-point sequence (0: all of them; ignored with
  // adaptive sampling). The film holds their mean, so the count-weighted
  // mean of films covering 0..spp is the full render.
  int first_sample = 0;
  int sample_count = 0;
  // Only the tiles (16-pixel rows) meeting rows [row_begin, row_end) (both
  // 0: all); the rest of the film stays 0. The view renders in such bands
  // so that no pass keeps it from answering input.
  int row_begin = 0;
  int row_end = 0;
  // When set and true, tiles not yet started are skipped (the film is then
  // incomplete and must not be written).
  const std::atomic<bool>* cancel = nullptr;
};

// What is rendered: the committed scene, how it is seen and lit.
struct SceneView {
  const scene::SkeletonScene* scene = nullptr;
  scene::CameraFrame camera = {};
  scene::Lighting lighting = {};
  std::vector<glm::vec3> joint_albedo = {};  // one per joint
  float ground_albedo = 0.62f;
  // The skinned mesh's colour: its texture where it has one, else `skin_albedo`.
  glm::vec3 skin_albedo = {0.72f, 0.60f, 0.50f};
  const Texture* skin_texture = nullptr;
  // The normals material: unlit, every surface shows 0.5 + 0.5·(its world
  // normal, facing the camera); no light rays are traced.
  bool normals_only = false;
  // An environment map (latitude-longitude, linear): where set, it is the
  // sky, both what escaping light rays bring (times env_strength) and the
  // background camera rays see.
  const Texture* environment = nullptr;
  float env_strength = 1.0f;
  // The distribution of the environment's light (env_sampling.h), built
  // once beside the map; null: render() builds one for itself.
  const EnvDistribution* env_distribution = nullptr;
  // Cryptomatte IDs per key (0: joint names, 1: limbs): one per joint (a
  // key left empty gets no coverage), and the ground's (used where the
  // ground is visible).
  std::vector<float> crypto_joint_ids[2] = {};
  float crypto_ground_id[2] = {0.0f, 0.0f};
};

// Counts and time of one render.
struct RenderStats {
  double seconds = 0;
  uint64_t camera_rays = 0;
  uint64_t shadow_rays = 0;
  uint64_t sky_rays = 0;
  uint64_t nonfinite_samples = 0;  // NaN/Inf radiance, dropped (first one reported on stderr)
  uint64_t samples = 0;            // camera samples taken (pixels × spp unless adaptive)

  uint64_t rays() const { return camera_rays + shadow_rays + sky_rays; }
};

// Called now and then from a worker thread with the fraction of the image done
// and the rays traced so far; must be thread-safe.
using ProgressFn = std::function<void(double fraction, uint64_t rays)>;

// Renders the view. The result depends only on the inputs and the seed,
// never on the number of threads.
Film render(const SceneView& view, const RenderSettings& settings, RenderStats& stats,
            const ProgressFn& progress = {});

// The same into `film`, whose storage is kept where its size fits: a
// sequence's frames reuse one film instead of faulting in fresh pages (with
// every layer, 170 bytes a pixel) each frame.
void render(const SceneView& view, const RenderSettings& settings, RenderStats& stats, Film& film,
            const ProgressFn& progress = {});

// Traces exactly the rays render() traces (same packets, same origins and
// directions) with no shading and no film: the plain-Embree baseline for
// benchmarks. Rays are generated ahead of the Embree calls and only those are
// timed; `seconds` is their summed time divided by the number of threads.
RenderStats trace_only(const SceneView& view, const RenderSettings& settings);

}  // namespace tracer
