// The environment map's sampling distribution: tables built from the texels, inverse-CDF draws and densities.
#include "tracer/kernel/env_sampling.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>

#include "scene/parallel.h"

namespace tracer {
namespace {

constexpr double kPiD = 3.14159265358979323846;
constexpr float kPi = 3.14159265358979f;
// The largest float below 1: where a remapped coordinate rounds up to 1.
constexpr float kBelowOne = 0x1.fffffep-1f;

// A texel's luminance, as sampling weighs it: negative and non-finite values light nothing.
double luminance(const glm::vec3& c) {
  const double l = 0.2126 * double(c.r) + 0.7152 * double(c.g) + 0.0722 * double(c.b);
  return std::isfinite(l) && l > 0 ? l : 0.0;
}

// Fills `guide` (n entries) for `cdf` (n + 1 values, 0 first, 1 last):
// entry g is the interval holding g/n, the last i < n with cdf[i] <= g/n.
void make_guide(const float* cdf, int n, uint32_t* guide) {
  int i = 0;
  for (int g = 0; g < n; ++g) {
    const float u = float(g) / float(n);
    while (i + 1 < n && cdf[i + 1] <= u) ++i;
    guide[g] = uint32_t(i);
  }
}

// The index of the interval of `cdf` (n + 1 values, 0 first) holding u in
// [0, 1), the last i < n with cdf[i] <= u, and u's place inside it in
// [0, 1); intervals of width 0 are never returned. From the guide's entry
// up (and down, where u·n rounded up past u's guide entry). std::
// upper_bound, 9 or 10 dependent loads and unpredictable branches a draw
// on a 512×256 map, took a tenth of such a render.
int find_interval(const float* cdf, const uint32_t* guide, int n, float u, float& inside) {
  int i = int(guide[std::clamp(int(u * float(n)), 0, n - 1)]);
  while (i + 1 < n && cdf[i + 1] <= u) ++i;
  while (i > 0 && cdf[i] > u) --i;
  const float width = cdf[i + 1] - cdf[i];
  inside = width > 0 ? std::clamp((u - cdf[i]) / width, 0.0f, kBelowOne) : 0.0f;
  return i;
}

}  // namespace

EnvDistribution::EnvDistribution(const Texture& map) : width_(map.width()), height_(map.height()) {
  const int w = width_, h = height_;
  if (w < 1 || h < 1) return;
  conditional_.assign(size_t(w + 1) * size_t(h), 0.0f);
  conditional_guide_.assign(size_t(w) * size_t(h), 0u);
  std::vector<double> row_sum(size_t(h), 0.0);
  auto wrap = [](int i, int n) { return i < 0 ? i + n : i >= n ? i - n : i; };  // for i in [-1, n]
  // Each row from the three texel rows its cells' bilinear lookups reach:
  // the cell's mean luminance is the [1 6 1]/8 filter across and down.
  // `filter_row`: the filter across one texel row into `out`.
  auto filter_row = [&](int y, std::vector<double>& lum, std::vector<double>& out) {
    for (int x = 0; x < w; ++x) lum[size_t(x)] = luminance(map.texel(x, y));
    for (int x = 0; x < w; ++x)
      out[size_t(x)] = (lum[size_t(wrap(x - 1, w))] + 6.0 * lum[size_t(x)] + lum[size_t(wrap(x + 1, w))]) / 8.0;
  };
  scene::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
    // Rows j - 1, j, j + 1 filtered across; each step down filters one more.
    const size_t n = size_t(w);
    std::vector<double> across[3] = {std::vector<double>(n), std::vector<double>(n), std::vector<double>(n)};
    std::vector<double> lum(n), running(n + 1);
    for (int r = 0; r < 2; ++r) filter_row(wrap(rows.begin() + r - 1, h), lum, across[r + 1]);
    for (int j = rows.begin(); j != rows.end(); ++j) {
      std::swap(across[0], across[1]);
      std::swap(across[1], across[2]);
      filter_row(wrap(j + 1, h), lum, across[2]);
      const double sin_theta = std::sin(kPiD * (j + 0.5) / h);
      float* cdf = &conditional_[size_t(j) * size_t(w + 1)];
      double sum = 0;
      running[0] = 0.0;
      for (int x = 0; x < w; ++x) {
        const size_t i = size_t(x);
        sum += (across[0][i] + 6.0 * across[1][i] + across[2][i]) / 8.0 * sin_theta;
        running[i + 1] = sum;
      }
      for (int x = 0; x <= w; ++x)
        cdf[x] = sum > 0 ? float(running[size_t(x)] / sum) : float(double(x) / w);  // a dark row: uniform (never drawn)
      cdf[w] = 1.0f;
      make_guide(cdf, w, &conditional_guide_[size_t(j) * size_t(w)]);
      row_sum[size_t(j)] = sum;
    }
  });
  double total = 0;
  for (double s : row_sum) total += s;
  marginal_.assign(size_t(h) + 1, 0.0f);
  empty_ = !(total > 0) || !std::isfinite(total);
  if (empty_) return;
  double running = 0;
  for (int j = 0; j < h; ++j) {
    running += row_sum[size_t(j)];
    marginal_[size_t(j) + 1] = float(running / total);
  }
  marginal_[size_t(h)] = 1.0f;
  marginal_guide_.resize(size_t(h));
  make_guide(marginal_.data(), h, marginal_guide_.data());
}

EnvSample EnvDistribution::sample(glm::vec2 u) const {
  if (empty_) return {};
  float dv = 0, du = 0;
  const int j = find_interval(marginal_.data(), marginal_guide_.data(), height_, u.y, dv);
  const float* row = &conditional_[size_t(j) * size_t(width_ + 1)];
  const int i = find_interval(row, &conditional_guide_[size_t(j) * size_t(width_)], width_, u.x, du);
  // The probabilities from the very tables drawn from, so pdf() gives the
  // draws' density (but for the rounding of sin θ, taken from the
  // direction there).
  const float p_cell = (marginal_[size_t(j) + 1] - marginal_[size_t(j)]) * (row[i + 1] - row[i]);
  EnvSample s;
  s.uv = {(float(i) + du) / float(width_), 1.0f - (float(j) + dv) / float(height_)};
  const float theta = kPi * (float(j) + dv) / float(height_);
  const float phi = 2.0f * kPi * (s.uv.x - 0.5f);
  const float sin_theta = std::sin(theta);
  s.direction = {sin_theta * std::sin(phi), std::cos(theta), -sin_theta * std::cos(phi)};
  s.pdf = sin_theta > 0 ? p_cell * float(width_) * float(height_) / (2.0f * kPi * kPi * sin_theta) : 0.0f;
  return s;
}

float EnvDistribution::pdf(const glm::vec3& d, glm::vec2 uv) const {
  if (empty_) return 0.0f;
  const int i = std::clamp(int(uv.x * float(width_)), 0, width_ - 1);
  const int j = std::clamp(int((1.0f - uv.y) * float(height_)), 0, height_ - 1);
  const float* row = &conditional_[size_t(j) * size_t(width_ + 1)];
  const float p_cell = (marginal_[size_t(j) + 1] - marginal_[size_t(j)]) * (row[i + 1] - row[i]);
  const float sin_theta = std::sqrt(d.x * d.x + d.z * d.z);
  return sin_theta > 0 ? p_cell * float(width_) * float(height_) / (2.0f * kPi * kPi * sin_theta) : 0.0f;
}

}  // namespace tracer
