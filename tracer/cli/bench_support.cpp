// The benchmarks' shared measures: a film's RMSE and the two-seed reference.
#include "tracer/cli/bench_support.h"

#include <algorithm>
#include <cmath>

namespace tracer {

double rgb_rmse(const Film& a, const Film& b) {
  double sum = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double d = double(a.rgba[i][c]) - double(b.rgba[i][c]);
      sum += d * d;
    }
  return std::sqrt(sum / double(3 * a.rgba.size()));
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
