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
};

// What --denoise uses (the render job, the view, the benchmark): SVGF's
// defaults suit a variance that is right for independent noise (its 5
// levels and colour_sigma 4 pass the hand-made tests); on renders, whose
// variance comes from the two halves of Sobol samples, 4 levels and
// colour_sigma 2 measured best. dragon.skel at 16 spp, 192×108, against
// 1024 spp: 0.0115 against 0.0134 with SVGF's (raw 0.0131); within two
// pixels of a joint's edge 0.0174 against 0.0199 (raw 0.0177).
DenoiseParams render_denoise_params();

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
// halves of samples where the film keeps them (lum_half), which follows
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
