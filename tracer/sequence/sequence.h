// Image sequences: which frames, and the turntable camera.
#pragma once

#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "scene/camera.h"

namespace tracer {

// One frame to render: its index in the sequence (0-based: time, angle) and
// its number in file names.
struct FrameSpec {
  int index = 0;
  int number = 0;
};

// The frames of a sequence of `count` frames numbered from `start_number`,
// every `step`-th, keeping only numbers in `range` ("A-B", inclusive; empty
// for all). Empty string or what was wrong with the range.
std::string select_frames(int count, int start_number, int step, const std::string& range, std::vector<FrameSpec>& out);

// The most parts --chunk may split a sequence into.
constexpr int kMaxChunks = 1000000;

// Parses "K/N" (decimal digits only) with 1 <= K <= N <= kMaxChunks; false otherwise.
bool parse_chunk(const std::string& text, int& k, int& n);

// Part `k` (1-based) of `n` contiguous parts of `frames`, as even as can be:
// frames [floor((k-1)·M/n), floor(k·M/n)) of the M given. Parts are empty
// where n > M; together they are `frames`, each frame in one part.
std::vector<FrameSpec> chunk_of(const std::vector<FrameSpec>& frames, int k, int n);

// Parses "T0-T1" (seconds, either may be negative: "-1--0.5"); false if not two
// finite numbers with T0 <= T1.
bool parse_time_range(const std::string& text, double& t0, double& t1);

// A turntable orbit about the vertical axis through `centre`.
struct Turntable {
  int frames = 0;
  double elevation_deg = 15;
  double distance = 0;  // 0: fitted (see fit_turntable_distance)
  double start_angle_deg = 0;
  double degrees = 360;  // a full loop: frame i at start + 360·i/N, never repeating frame 0
};

// The camera of turntable frame `index`: at azimuth start + degrees·index/N
// (0 looks down -z like the front view), raised by the elevation, looking at
// `centre`.
scene::Camera turntable_camera(const Turntable& t, const glm::dvec3& centre, int index, double fov_y_deg);

// The smallest distance at which every point stays in a width×height frame
// at every angle of the orbit (sampled finely, and at every frame's angle).
double fit_turntable_distance(const Turntable& t, const glm::dvec3& centre, const std::vector<glm::dvec3>& points,
                              int width, int height, double fov_y_deg);

}  // namespace tracer
