#include "tracer/sampler.h"

#include <algorithm>
#include <cmath>

namespace tracer {

SobolTable::SobolTable(uint32_t n) : count(n), x(n), y(n) {
  // Direction numbers: x is the bit reversal of the index; y's generator is
  // v_1 = 2^31, v_k = v_{k-1} ^ (v_{k-1} >> 1) (primitive polynomial x + 1).
  uint32_t v[32];
  v[0] = 1u << 31;
  for (int k = 1; k < 32; ++k) v[k] = v[k - 1] ^ (v[k - 1] >> 1);
  for (uint32_t i = 0; i < n; ++i) {
    uint32_t rx = 0, ry = 0;
    for (int k = 0; k < 32 && (i >> k); ++k) {
      if ((i >> k) & 1u) {
        rx ^= 1u << (31 - k);
        ry ^= v[k];
      }
    }
    x[i] = rx;
    y[i] = ry;
  }
  x_rev.resize(n);
  y_rev.resize(n);
  for (uint32_t i = 0; i < n; ++i) {
    x_rev[i] = reverse_bits(x[i]);
    y_rev[i] = reverse_bits(y[i]);
  }
}

SobolTable SobolTable::random(uint32_t n, uint32_t seed) {
  SobolTable t(0);
  t.count = n;
  t.x.resize(n);
  t.y.resize(n);
  t.x_rev.resize(n);
  t.y_rev.resize(n);
  for (uint32_t i = 0; i < n; ++i) {
    t.x[i] = hash_words(seed, i, 0x7a4d0001u);
    t.y[i] = hash_words(seed, i, 0x7a4d0002u);
    t.x_rev[i] = reverse_bits(t.x[i]);
    t.y_rev[i] = reverse_bits(t.y[i]);
  }
  return t;
}

Scramble scramble_for(uint32_t seed, uint32_t pixel, uint32_t dim, uint32_t count) {
  Scramble s;
  s.x_mask = hash_words(seed, pixel, dim, 0x5eed0001u);
  s.y_mask = hash_words(seed, pixel, dim, 0x5eed0002u);
  s.offset = count ? hash_words(seed, pixel, dim, 0x5eed0003u) % count : 0;
  return s;
}

float tent_offset(float u) {
  return u < 0.5f ? std::sqrt(2.0f * u) - 1.0f : 1.0f - std::sqrt(2.0f - 2.0f * u);
}

bool parse_filter(const std::string& name, FilterKind& out) {
  if (name == "box") out = FilterKind::kBox;
  else if (name == "tent") out = FilterKind::kTent;
  else if (name == "gaussian") out = FilterKind::kGaussian;
  else if (name == "blackman-harris") out = FilterKind::kBlackmanHarris;
  else return false;
  return true;
}

float default_filter_radius(FilterKind kind) {
  switch (kind) {
    case FilterKind::kBox: return 0.5f;
    case FilterKind::kTent: return 1.0f;
    case FilterKind::kGaussian: return 1.5f;
    case FilterKind::kBlackmanHarris: return 2.0f;
  }
  return 1.0f;
}

double filter_profile(FilterKind kind, double r, double x) {
  if (!(std::abs(x) <= r)) return 0.0;
  switch (kind) {
    case FilterKind::kBox: return 1.0;
    case FilterKind::kTent: return 1.0 - std::abs(x) / r;
    case FilterKind::kGaussian: {
      const double sigma = r / 3.0;
      return std::exp(-x * x / (2 * sigma * sigma)) - std::exp(-r * r / (2 * sigma * sigma));
    }
    case FilterKind::kBlackmanHarris: {
      const double t = (x + r) / (2 * r);  // the window over [0, 1]
      constexpr double kTwoPi = 6.283185307179586;
      return 0.35875 - 0.48829 * std::cos(kTwoPi * t) + 0.14128 * std::cos(2 * kTwoPi * t) -
             0.01168 * std::cos(3 * kTwoPi * t);
    }
  }
  return 0.0;
}

PixelFilter::PixelFilter(FilterKind kind, float radius) : kind_(kind), radius_(radius), inverse_(kTable + 1) {
  // The CDF on a fine grid (trapezoids), then inverted at kTable + 1 levels.
  constexpr int kSteps = 16384;
  std::vector<double> cdf(kSteps + 1, 0.0);
  const double r = radius, dx = 2 * r / kSteps;
  for (int i = 1; i <= kSteps; ++i) {
    const double x0 = -r + dx * (i - 1), x1 = -r + dx * i;
    cdf[size_t(i)] = cdf[size_t(i) - 1] + 0.5 * dx * (filter_profile(kind, r, x0) + filter_profile(kind, r, x1));
  }
  const double total = cdf.back();
  int j = 0;
  for (int k = 0; k <= kTable; ++k) {
    const double target = total * k / kTable;
    while (j < kSteps && cdf[size_t(j) + 1] < target) ++j;
    const double span = cdf[size_t(j) + 1] - cdf[size_t(j)];
    const double a = span > 0 ? std::clamp((target - cdf[size_t(j)]) / span, 0.0, 1.0) : 0.0;
    inverse_[size_t(k)] = float(-r + dx * (j + a));
  }
}

}  // namespace tracer
