// What the benchmarks share: the error of a film against another, and a reference made of two renders.
#pragma once

#include <vector>

#include "tracer/kernel/film.h"
#include "tracer/kernel/render.h"

namespace tracer {

// Root-mean-square difference of two films' RGB, over the pixels `keep`
// marks (every pixel where it is empty).
double rgb_rmse(const Film& a, const Film& b, const std::vector<bool>& keep = {});

// The pixels within `radius` pixels (Chebyshev distance) of a change of
// the joint ID, in a film with AOVs: where blurring would show first.
std::vector<bool> joint_edge_pixels(const Film& film, int radius);

// A converged image to measure against: the mean of two renders of
// `settings` at seeds 1000 and 2000 (other seeds than the ones measured).
struct BenchReference {
  Film film;
  // The variance of the mean's own error per channel (their RMS difference
  // squared over 4): independent errors add in variance, so it is taken
  // out of every error measured against the reference (error()).
  double variance = 0;
  double seconds = 0;  // the two renders' time

  // The RMSE of `f` against the true image: against the reference, less its own noise.
  double error(const Film& f) const;
};
BenchReference make_reference(const SceneView& view, RenderSettings settings);

}  // namespace tracer
