// Generated .skel skeletons of any size, for scale tests and benchmarks.
#pragma once

#include <cstdint>
#include <string>

#include "tracer/cli/commands.h"

namespace tracer {

// The most joints generate_skel accepts.
constexpr long long kMaxGeneratedJoints = 100000000;

// What to generate. Shapes:
// - "tree": a creature: a spine of about log2(N) joints, each carrying a left
//   and a right limb; a limb is two bones, then up to three smaller limbs
//   (fan-out at most 3, depth about 2·log2(N));
// - "chain": one chain of N joints, each the child of the one before;
// - "star": one root with N−1 children.
struct GenerateOptions {
  long long joints = 100;
  std::string shape = "tree";
  uint32_t seed = 1;
};

// The first thing wrong with `o` (joints outside [1, kMaxGeneratedJoints], an
// unknown shape) as a message; empty if it can be generated.
std::string validate(const GenerateOptions& o);

// The .skel text of a skeleton of exactly `o.joints` ball joints named j0,
// j1, ... in file order. Every box runs along its joint's +y axis from the
// pivot, with positive extent on all three axes, and a child's offset puts it
// at the far end of its parent's box. Limits and poses are multiples of 0.001
// (so they read back exactly ordered), each pose inside its limits, all drawn
// from `o.seed` with splitmix64, so the text is the same on every platform;
// the tree's structure does not depend on the seed. Built without recursion
// in one pass. If `o` is invalid, returns "" and sets `error` (see validate);
// else clears `error`.
std::string generate_skel(const GenerateOptions& o, std::string& error);

// `skelray bench --scale`: generates trees of 10^2, 10^4 and 10^6 joints and a
// chain of 10^6 and prints, per size, the time and ns per joint of parsing,
// building the flat skeleton, FK and the Embree scene build, the parser's
// rate in MB/s, the peak memory growth per joint, and each stage's page
// faults per joint with what they cost at most. Exit code as run_bench.
int run_scale_bench(const BenchOptions& options);

}  // namespace tracer
