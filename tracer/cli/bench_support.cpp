// The benchmarks' shared measures: a film's RMSE and the two-seed reference.
#include "tracer/cli/bench_support.h"

#include <algorithm>
#include <cmath>

namespace tracer {

double rgb_rmse(const Film& a, const Film& b, const std::vector<bool>& keep) {
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) {
    if (!keep.empty() && !keep[i]) continue;
    for (int c = 0; c < 3; ++c) {
      const double d = double(a.rgba[i][c]) - double(b.rgba[i][c]);
      sum += d * d;
    }
    ++n;
  }
  return n ? std::sqrt(sum / double(3 * n)) : 0.0;
}

std::vector<bool> joint_edge_pixels(const Film& f, int radius) {
  std::vector<bool> edge(f.rgba.size(), false);
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      const float id = f.joint_id[f.index(x, y)];
      for (int ny = std::max(y - radius, 0); ny <= std::min(y + radius, f.height - 1) && !edge[f.index(x, y)]; ++ny)
        for (int nx = std::max(x - radius, 0); nx <= std::min(x + radius, f.width - 1); ++nx)
          if (f.joint_id[f.index(nx, ny)] != id) {
            edge[f.index(x, y)] = true;
            break;
          }
    }
  return edge;
}

double BenchReference::error(const Film& f) const {
  const double e = rgb_rmse(f, film);
  return std::sqrt(std::max(e * e - variance, 1e-18));
}

BenchReference make_reference(const SceneView& view, RenderSettings settings) {
  BenchReference r;
  RenderStats stats;
  settings.seed = 1000;
  render(view, settings, stats, r.film);
  r.seconds = stats.seconds;
  settings.seed = 2000;
  const Film second = render(view, settings, stats);
  r.seconds += stats.seconds;
  const double d = rgb_rmse(r.film, second);
  r.variance = d * d / 4.0;  // of the mean of two
  for (size_t i = 0; i < r.film.rgba.size(); ++i) r.film.rgba[i] = 0.5f * (r.film.rgba[i] + second.rgba[i]);
  return r;
}

}  // namespace tracer
