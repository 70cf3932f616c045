// Importance sampling of a latitude-longitude environment map: a 2-D piecewise-constant distribution over its texels.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "tracer/kernel/texture.h"

namespace tracer {

// A direction drawn from an EnvDistribution and its density per steradian
// (0 where nothing can be drawn: a black map).
struct EnvSample {
  glm::vec3 direction = {0.0f, 1.0f, 0.0f};
  glm::vec2 uv = {0.5f, 1.0f};  // the map coordinate drawn (latlong_uv of the direction, but for rounding)
  float pdf = 0.0f;
};

// Where a lat-long map's light comes from, to draw sky directions in
// proportion to it: one cell per texel (column i covers u in [i, i+1)/W,
// row j, counted from the top, v in (1 − (j+1)/H, 1 − j/H]), each weighed
// by the integral over the cell of the luminance that Texture::sample
// returns there (its bilinear lookup, which wraps: the [1 6 1]/8 filter of
// the texels' luminance in both directions, negatives and non-finite
// values as 0) times sin θ at the row's centre. A row is drawn by its sum
// (the marginal), a column within it by its weight (the conditional), and
// the point is uniform in (u, v) inside the cell, so the density per
// steradian is p(cell)·W·H / (2π² sin θ). Directions follow latlong_uv
// exactly: u = 0.5 + atan2(x, −z)/2π, v = 0.5 + asin(y)/π, θ = π(1 − v)
// from the zenith. Built once per map (rows in parallel, the same bits on
// any thread count) and never changed: tiles share it.
class EnvDistribution {
 public:
  explicit EnvDistribution(const Texture& map);

  // The direction for the point `u` in [0, 1)² (x picks the column, y the
  // row, each by its inverse CDF, so strata of u stay strata of the map),
  // with its density; pdf 0 on a black map (or exactly at a pole).
  EnvSample sample(glm::vec2 u) const;

  // The density per steradian with which sample() draws unit `direction`.
  float pdf(const glm::vec3& direction) const { return pdf(direction, latlong_uv(direction)); }
  // The same where latlong_uv(direction) is known already (`uv`).
  float pdf(const glm::vec3& direction, glm::vec2 uv) const;

  // True when the map has no light to sample (every weight 0).
  bool empty() const { return empty_; }
  int width() const { return width_; }
  int height() const { return height_; }
  // The bytes its tables hold: 8 a texel and 8 a row.
  size_t bytes() const {
    return (conditional_.size() + marginal_.size()) * sizeof(float) +
           (conditional_guide_.size() + marginal_guide_.size()) * sizeof(uint32_t);
  }
  // What bytes() is for a width × height map, before it is built (the
  // --max-memory check).
  static uint64_t table_bytes(int width, int height) {
    const uint64_t w = uint64_t(width), h = uint64_t(height);
    return ((w + 1) * h + (h + 1)) * sizeof(float) + (w * h + h) * sizeof(uint32_t);
  }

 private:
  int width_ = 0;
  int height_ = 0;
  bool empty_ = true;
  std::vector<float> marginal_;     // height + 1 CDF values over rows, 0 first, 1 last
  std::vector<float> conditional_;  // per row, width + 1 CDF values over its columns
  // Guide tables (Chen and Asau 1974) beside each CDF of n intervals: n
  // entries, entry g the interval holding g/n, where the search for u
  // starts (at entry floor(u·n)) and goes up: about two steps on average
  // whatever the distribution, against log2(n) for a binary search.
  std::vector<uint32_t> marginal_guide_;
  std::vector<uint32_t> conditional_guide_;
};

}  // namespace tracer
