// The denoiser: an edge-avoiding à-trous wavelet filter of a film's noisy colour, guided by its noise-free layers.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "tracer/kernel/film.h"

namespace tracer {

// What the filter reads, pixels row by row from the top-left (as in Film).
// `rgba` and `variance` are required; every guide may be left empty, which
// turns its weight off. Spans only: nothing is copied or kept.
struct DenoiseInput {
  int width = 0;
  int height = 0;
  // Linear, premultiplied RGBA: the mean of each pixel's samples.
  std::span<const glm::vec4> rgba = {};
  // The variance of that mean's luminance (Rec. 709 weights), per pixel:
  // the samples' variance over their count (variance_of_mean below).
  std::span<const float> variance = {};
  // Guides, noise-free or nearly (Film's layers). `albedo` is premultiplied
  // like the colour (a filtered mean); colour is filtered divided by it and
  // multiplied back after, so texture and joint colours are not blurred.
  // Without it, colour is divided by alpha instead.
  std::span<const glm::vec3> albedo = {};
  std::span<const glm::vec3> normal = {};  // unit, or 0 where the centre ray missed
  std::span<const float> depth = {};       // planar depth (kDepthBackground on a miss)
  std::span<const float> joint_id = {};    // joint index, kIdGround or kIdBackground
  // The fraction of the pixel's samples that met its most frequent surface
  // (a joint, the ground, or nothing): 1 inside a surface, less on an edge,
  // where the centre ray's guides speak for only part of the colour.
  std::span<const float> purity = {};
  // Each pixel's sample count (DenoiseParams::base_samples), or none.
  std::span<const float> samples = {};
  // The mean colour (RGB) of each half of a pixel's samples, and the first
  // half's share of them: independent estimates of one pixel, from which
  // the filter measures its own error (DenoiseParams::select_radius). All
  // three or none.
  std::span<const glm::vec3> half_a = {};
  std::span<const glm::vec3> half_b = {};
  std::span<const float> half_share = {};
};

// How strongly each guide stops the filter (the names of SVGF, Schied et
// al. 2017), with the defaults of that paper where it has one.
struct DenoiseParams {
  // À-trous levels; level i spaces its 5×5 B3-spline taps 2^i pixels apart,
  // so 5 levels reach 2 * (1+2+4+8+16) = 62 pixels out on each side.
  int levels = 5;
  // Colour: a neighbour whose colour differs by d is weighed by
  // exp(-d / (colour_sigma * sqrt(variance) + kColourEpsilon)), the
  // variance blurred 3×3 first; larger lets more noise through as signal.
  // d is the luminance of the per-channel absolute difference (SVGF: of
  // the difference of luminances), so two colours of one luminance differ.
  float colour_sigma = 4.0f;
  // Normal: max(0, n_p · n_q)^normal_power (an integer: a few multiplications).
  int normal_power = 128;
  // Depth: exp(-|z_p - z_q| / (depth_sigma * |∇z_p · (q - p)| + depth_epsilon * z_p)),
  // with ∇z_p the depth's slope in pixels, so a slanted surface is one surface.
  float depth_sigma = 1.0f;
  float depth_epsilon = 1e-3f;
  // Joint: neighbours of another joint (or the ground, or a miss) get weight 0.
  bool match_joint = true;
  // Pixels of purity below this (edges, where samples met two surfaces)
  // are mixed: their colour blends surfaces whose pure neighbours each
  // show one, so they mix only with other mixed pixels (along the edge),
  // and the albedo weight keeps each to its own blend. 1 - 1e-6 takes any
  // mix; 0 treats no pixel as mixed.
  float min_purity = 1.0f - 1e-6f;
  // Albedo (mean over the samples, so it tells blends apart): a neighbour
  // whose albedo differs by a (summed over channels) is weighed by
  // exp(-a / albedo_sigma); 0 turns the weight off.
  float albedo_sigma = 0.02f;
  // With the input's sample counts: a pixel of more samples than this
  // (edge refinement, RenderSettings::edge_spp: the band along joints'
  // edges, where the shading changes fastest) is kept as it came; filtered,
  // it only gained bias (dragon.skel at 16 spp, its band at 128: 0.00557
  // raw, 0.00582 filtered). It still lends its colour to its neighbours.
  // 0: no pixel is told apart by its count.
  float base_samples = 0.0f;
  // With the input's halves: each half is filtered at every level, its
  // squared error at each against the other half as it came (whose noise
  // is independent of it) averaged over the pixels of the same key within
  // this many pixels, and each pixel takes the level (0: unfiltered) whose
  // error is least (Rousselle et al. 2012 select between filters by such a
  // dual-buffer estimate). Where the guides miss the shading (a shadow's
  // edge, a contact shadow) the error of blurring shows, so the filter
  // stops short there and goes on where the image is flat. 0: every pixel
  // takes the last level.
  int select_radius = 0;
};

// What --denoise uses on a render's film (the render job, the benchmark):
// 4 levels, SVGF's colour_sigma 4, each pixel's level chosen by the halves
// (select_radius 3). dragon.skel at 16 spp, 320×180, its edge band at 128,
// against 2 × 4096 spp: 0.0059 (raw 0.0095); without the choice, at the
// best settings for it (colour_sigma 2), 0.0070; 5 levels gained nothing.
DenoiseParams render_denoise_params();

// What the view uses on the sum of its passes, which keeps no halves (its
// variance is the samples' spread, which overstates a Sobol mean's error,
// so a narrower colour weight): 4 levels, colour_sigma 2.
DenoiseParams view_denoise_params();

// Added to the colour weight's scale so that a pixel of zero variance
// (a clean image) takes nothing from any neighbour of a different colour.
constexpr float kColourEpsilon = 1e-10f;
// Albedo below this (per channel) is taken as this when dividing and
// multiplying back, so dark or empty pixels are not amplified.
constexpr float kAlbedoFloor = 1e-3f;

// An empty string when `in` and `params` can be filtered; else what is
// wrong, in one line (a span whose size is not width * height, where an
// optional guide may also be empty; a parameter out of range).
std::string denoise_error(const DenoiseInput& in, const DenoiseParams& params);

// Filters `in` into `out` (resized to width * height): premultiplied RGBA,
// alpha passed through, pixels of alpha 0 (nothing covered: the sky or a
// transparent background) copied as they are and never mixed into others.
// Each level's every pixel is a weighted mean of the previous level's over
// its taps, in a fixed order, so the result is the same bits on any number
// of threads (rows in parallel with TBB; call inside a task_arena to limit
// them). Returns false, with `error` set and `out` untouched, where
// denoise_error finds fault.
bool denoise(const DenoiseInput& in, const DenoiseParams& params, std::vector<glm::vec4>& out, std::string& error);

// The planes the filter works in (60 bytes a pixel). One kept across
// calls (the view's passes, a sequence's frames) is allocated and first
// touched once: at 1280×720 that was a third of a call's time. Holds no
// result: the output depends on the input only.
class DenoiseBuffers {
 public:
  DenoiseBuffers();
  ~DenoiseBuffers();
  DenoiseBuffers(DenoiseBuffers&&) noexcept;
  DenoiseBuffers& operator=(DenoiseBuffers&&) noexcept;

 private:
  struct Work;
  std::unique_ptr<Work> work_;
  friend bool denoise(const DenoiseInput&, const DenoiseParams&, std::vector<glm::vec4>&, std::string&,
                      DenoiseBuffers&);
};

// The same, working in `buffers`.
bool denoise(const DenoiseInput& in, const DenoiseParams& params, std::vector<glm::vec4>& out, std::string& error,
             DenoiseBuffers& buffers);

// The variance of a pixel's mean from the sums of its samples' luminance:
// with mean = sum / n, the samples' unbiased variance is
// n / (n - 1) * (sum_sq / n - mean²), and that of their mean is it over n:
// (sum_sq / n - mean²) / (n - 1). Computed in double (the two terms nearly
// cancel on smooth pixels), clamped at 0, and 0 where n <= 1 (one sample
// says nothing of its spread; the filter then goes by its neighbours'
// variance, blurred in, alone).
float variance_of_mean(double sum, double sum_sq, double n);

// The same for every pixel; the three spans must have out's size.
void variance_of_mean(std::span<const float> sum, std::span<const float> sum_sq, std::span<const float> n,
                      std::span<float> out);

// The luminance (Rec. 709 weights) of linear RGB: what the variance is of.
inline float luminance(const glm::vec4& c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

// The variance of each pixel's mean luminance in a film rendered with
// RenderSettings::variance: from the difference of the means of its two
// halves of samples where the film keeps them (rgb_half), which follows
// Sobol's error as it is; else from the samples' spread (lum_sq), which
// overstates a stratified mean's error.
void film_variance(const Film& film, std::vector<float>& out);

// The purity of each pixel of a film rendered with AOVs, from its
// Cryptomatte joint-name ranks (coverages are the fractions of its samples
// that met each joint or the ground; the rest met nothing), then the
// least of it over each pixel's 3×3 neighbourhood.
void film_purity(const Film& film, std::vector<float>& out);

// Denoises a film rendered with AOVs and RenderSettings::variance (the
// guides and the noise, the purity from its Cryptomatte): `noisy` takes the colour as rendered, `variance`
// the film's variance, and `rgba` the filtered colour. False, with `error`
// set and the film untouched, where the film lacks what the filter needs.
bool denoise_film(Film& film, const DenoiseParams& params, DenoiseBuffers& buffers, std::string& error);

}  // namespace tracer
