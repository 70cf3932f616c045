// Deterministic sample patterns: every number comes from (seed, pixel, sample, dimension).
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "tracer/kernel/hash.h"

namespace tracer {

// The first `count` points of the 2-D Sobol sequence (van der Corput in x,
// Sobol's second dimension in y) as 32-bit fixed point. It is a (0,2)-
// sequence: for a power-of-two count every elementary interval of that area
// (count strata in x, in y, and every 2^a × 2^b grid in between) holds
// exactly one point; other counts are a prefix of it.
struct SobolTable {
  explicit SobolTable(uint32_t count);
  // Instead, `count` independent uniform points (hashed from `seed`): the
  // baseline that convergence benchmarks compare the Sobol points with.
  static SobolTable random(uint32_t count, uint32_t seed);
  uint32_t count;
  // Sample indices below `first` (the render's spp) wrap, after their
  // scramble's offset, within [0, first); the rest (edge pixels' further
  // samples, RenderSettings::edge_spp) within [first, count). So the first
  // `first` samples are what a table of that length gives, and all
  // `count` together are the whole sequence. Equal to count unless set.
  uint32_t first;
  std::vector<uint32_t> x, y;
  std::vector<uint32_t> x_rev, y_rev;  // the same, bit-reversed (what the Owen scramble hashes)
  // True when x_rev[i] == i, as for the Sobol points (x is the index's bit
  // reversal): sample_block then skips that table.
  bool x_rev_is_index = false;
};

// How one pixel draws its points of one sample dimension: an Owen scramble
// of each fixed-point coordinate, seeded by x_mask / y_mask (a random
// permutation of every dyadic interval inside its parent, which keeps every
// elementary interval's point count and, unlike a plain XOR, randomizes the
// points inside the strata), and a rotation of the sample index (so the
// dimensions of one pixel are not paired alike).
struct Scramble {
  uint32_t x_mask = 0;
  uint32_t y_mask = 0;
  uint32_t offset = 0;
};

// The bits of x in reverse order, by shifts and masks only (no byte swap),
// so that lane loops calling it vectorise.
inline uint32_t reverse_bits(uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0F0F0F0Fu) | ((x & 0x0F0F0F0Fu) << 4);
  x = ((x >> 8) & 0x00FF00FFu) | ((x & 0x00FF00FFu) << 8);
  return (x >> 16) | (x << 16);
}

// The Laine-Karras permutation of bit-reversed coordinates (Burley 2020,
// "Practical Hash-based Owen Scrambling"): each output bit depends only on
// the input bits below it, so on reversed coordinates each digit is flipped
// by a function of the digits above it: an Owen scramble.
inline uint32_t laine_karras(uint32_t x, uint32_t seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}

// Owen scrambling of a 32-bit fixed-point coordinate.
inline uint32_t owen_scramble(uint32_t x, uint32_t seed) { return reverse_bits(laine_karras(reverse_bits(x), seed)); }

// The sample dimensions a camera path uses; each gets its own scramble.
// kDimTime is drawn only with motion blur, kDimLayer only where the skin is
// drawn over the boxes (which of the two a sample sees).
enum SampleDim : uint32_t { kDimPixel = 0, kDimSun = 1, kDimSky = 2, kDimTime = 3, kDimLayer = 4, kDimCount = 5 };

// Diffuse bounces (--bounces) draw three more dimensions each, after these.
constexpr int kMaxBounces = 4;
// The environment map's own sky ray (EnvDistribution) at path vertex
// `depth` (0: the camera ray's hit), after all of those, so that adding it
// changed no other dimension.
constexpr uint32_t kDimEnv = kDimCount + 3 * kMaxBounces;
constexpr uint32_t kDimTotal = kDimEnv + kMaxBounces + 1;
inline uint32_t env_dim(int depth) { return kDimEnv + uint32_t(depth); }
// The dimensions at the path vertex `depth` (0: the camera ray's hit) of
// the light's disc (which 0), the bounce direction (1) and, with several
// lights, the light's choice (2; at the first vertex the y of kDimLayer,
// whose x picks the ghost layer, elsewhere the x of its own dimension).
inline uint32_t light_dim(int depth, int which) {
  if (depth == 0) return which == 0 ? kDimSun : which == 1 ? kDimSky : kDimLayer;
  return kDimCount + 3 * uint32_t(depth - 1) + uint32_t(which);
}

// The scramble of dimension `dim` at `pixel` for a render seeded with `seed`.
Scramble scramble_for(uint32_t seed, uint32_t pixel, uint32_t dim, uint32_t count);

// scramble_for for the kBlockLanes pixels `pixel[k]` at once (vectorised),
// into x_mask[k], y_mask[k] and offset[k].
void scramble_lanes(uint32_t seed, const uint32_t* pixel, uint32_t dim, uint32_t count, uint32_t* x_mask,
                    uint32_t* y_mask, uint32_t* offset);

// A sample coordinate's top 24 bits times this: exact in a float, below 1.
constexpr float kUnit24 = 1.0f / 16777216.0f;

// Where sample `index` of `table` wraps (SobolTable::first): at `end`, back by `length`.
struct SampleWindow {
  uint32_t end, length;
};
inline SampleWindow sample_window(const SobolTable& table, uint32_t index) {
  return index < table.first ? SampleWindow{table.first, table.first}
                             : SampleWindow{table.count, table.count - table.first};
}

// Sample `index` (< table.count) of a scrambled pattern, in [0, 1)².
inline glm::vec2 sample_2d(const SobolTable& table, const Scramble& s, uint32_t index) {
  const SampleWindow wrap = sample_window(table, index);
  uint32_t i = index + s.offset;
  if (i >= wrap.end) i -= wrap.length;
  // The table holds the coordinates already reversed: one reversal each.
  return {float(reverse_bits(laine_karras(table.x_rev[i], s.x_mask)) >> 8) * kUnit24,
          float(reverse_bits(laine_karras(table.y_rev[i], s.y_mask)) >> 8) * kUnit24};
}

// The points of sample `index` for 16 pixels at once (one packet's lanes):
// for lane k, sample_2d with the scramble (x_mask[k], y_mask[k],
// offset[k]), as float32 into u[k], v[k]. Where the CPU has AVX-512 and
// GFNI it runs as one vector per step, reversing bits with two byte
// instructions (an affine transform over GF(2), then a byte shuffle);
// elsewhere as a loop the compiler vectorises. All integer arithmetic, so
// every path gives the same bits.
constexpr int kBlockLanes = 16;
void sample_block(const SobolTable& table, uint32_t index, const uint32_t* offset, const uint32_t* x_mask,
                  const uint32_t* y_mask, float* u, float* v);
// The same by the portable loop whatever the CPU (tests compare the two).
void sample_block_portable(const SobolTable& table, uint32_t index, const uint32_t* offset, const uint32_t* x_mask,
                           const uint32_t* y_mask, float* u, float* v);
// True where sample_block takes the AVX-512/GFNI path.
bool sample_block_vectorised();

// Maps u in [0,1) to an offset in [-1, 1] distributed as the tent filter of
// radius 1 pixel (filter importance sampling: every sample has weight 1).
float tent_offset(float u);

// Pixel reconstruction filters, separable in x and y.
enum class FilterKind { kBox, kTent, kGaussian, kBlackmanHarris };

// Parses "box", "tent", "gaussian", "blackman-harris"; false if unknown.
bool parse_filter(const std::string& name, FilterKind& out);

// The radius a filter has unless told otherwise, in pixels: box 0.5, tent
// 1, Gaussian 1.5 (σ = radius / 3), Blackman-Harris 2.
float default_filter_radius(FilterKind kind);

// The 1-D profile of a filter of radius r at offset x (unnormalized, 0
// beyond r): 1 (box); 1 − |x|/r (tent); exp(−x²/2σ²) − exp(−r²/2σ²) with
// σ = r/3 (Gaussian, shifted to reach 0 at r); the 4-term Blackman-Harris
// window over [−r, r].
double filter_profile(FilterKind kind, double radius, double x);

// Filter importance sampling: offset(u) maps u in [0, 1) to an offset in
// [−r, r] distributed as the normalized profile, so every sample keeps
// weight 1 (no negative lobes, no film weights). Tabulated inverse CDF,
// linearly interpolated.
class PixelFilter {
 public:
  PixelFilter(FilterKind kind, float radius);
  float offset(float u) const {
    const float f = u * float(kTable);
    const int i = std::min(int(f), kTable - 1);
    const float a = f - float(i);
    return inverse_[size_t(i)] + a * (inverse_[size_t(i) + 1] - inverse_[size_t(i)]);
  }
  FilterKind kind() const { return kind_; }
  float radius() const { return radius_; }

 private:
  static constexpr int kTable = 1024;
  FilterKind kind_;
  float radius_;
  std::vector<float> inverse_;  // kTable + 1 entries, offsets at u = i / kTable
};

}  // namespace tracer
