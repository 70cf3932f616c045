// Tests of the sample patterns: stratification, determinism, the tent filter's distribution.
#include "tracer/kernel/sampler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <set>
#include <utility>
#include <vector>

namespace {

using tracer::hash_words;
using tracer::sample_2d;
using tracer::Scramble;
using tracer::scramble_for;
using tracer::SobolTable;
using tracer::tent_offset;

// Points of one scrambled pattern of `count` samples.
std::vector<glm::vec2> pattern(const SobolTable& table, const Scramble& s) {
  std::vector<glm::vec2> out;
  for (uint32_t i = 0; i < table.count; ++i) out.push_back(sample_2d(table, s, i));
  return out;
}

// Some scrambles, as pixels of different renders would draw them.
std::vector<Scramble> some_scrambles(uint32_t count) {
  std::vector<Scramble> out = {Scramble{}};
  for (uint32_t pixel : {0u, 1u, 77u, 123456u})
    for (uint32_t dim = 0; dim < tracer::kDimCount; ++dim) out.push_back(scramble_for(9, pixel, dim, count));
  return out;
}

// The first points of the sequence, worked out by hand: x is the bit
// reversal of the index (0, 1/2, 1/4, 3/4, ...); y's generator has direction
// numbers 1/2, 3/4, 5/8, 15/16, so y[2] = 3/4, y[3] = 1/2 ^ 3/4 = 1/4,
// y[4] = 5/8, y[5] = 5/8 ^ 1/2 = 1/8.
TEST(sampler_sobol, FirstPointsMatchHandValues) {
  const SobolTable t(8);
  const double kTwo32 = 4294967296.0;
  const double xs[] = {0, 0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875};
  const double ys[] = {0, 0.5, 0.75, 0.25, 0.625, 0.125, 0.375, 0.875};
  for (int i = 0; i < 8; ++i) {
    EXPECT_DOUBLE_EQ(t.x[i] / kTwo32, xs[i]) << "x of point " << i;
    EXPECT_DOUBLE_EQ(t.y[i] / kTwo32, ys[i]) << "y of point " << i;
  }
}

// For a power-of-two count n = 2^m, every elementary interval of area 1/n
// (2^a columns by 2^(m-a) rows, for every a) holds exactly one point, and
// the Owen scramble keeps that: the (0,m,2)-net property.
TEST(sampler_sobol, PowerOfTwoCountsAreNetsUnderEveryScramble) {
  for (uint32_t m : {0u, 2u, 4u, 6u, 8u}) {
    const uint32_t n = 1u << m;
    const SobolTable table(n);
    for (const Scramble& s : some_scrambles(n)) {
      const std::vector<glm::vec2> pts = pattern(table, s);
      for (uint32_t a = 0; a <= m; ++a) {
        const uint32_t cols = 1u << a, rows = 1u << (m - a);
        std::vector<int> cells(n, 0);
        for (const glm::vec2& p : pts) {
          ASSERT_GE(p.x, 0.0f);
          ASSERT_LT(p.x, 1.0f);
          ASSERT_GE(p.y, 0.0f);
          ASSERT_LT(p.y, 1.0f);
          ++cells[uint32_t(p.y * rows) * cols + uint32_t(p.x * cols)];
        }
        for (uint32_t c = 0; c < n; ++c)
          EXPECT_EQ(cells[c], 1) << n << " points, " << cols << "x" << rows << " grid, cell " << c;
      }
    }
  }
}

// The index rotation only reorders a pixel's points: the set stays the same,
// for any count.
TEST(sampler_sobol, OffsetPermutesThePoints) {
  for (uint32_t n : {12u, 16u, 7u}) {
    const SobolTable table(n);
    Scramble s = scramble_for(3, 5, 1, n);
    EXPECT_LT(s.offset, n);
    std::vector<glm::vec2> rotated = pattern(table, s);
    s.offset = 0;
    std::vector<glm::vec2> plain = pattern(table, s);
    auto less = [](glm::vec2 a, glm::vec2 b) { return a.x != b.x ? a.x < b.x : a.y < b.y; };
    std::sort(rotated.begin(), rotated.end(), less);
    std::sort(plain.begin(), plain.end(), less);
    EXPECT_EQ(rotated, plain) << n << " points";
  }
}

TEST(sampler_sobol, AFirstBlockWrapsAsItsOwnTableAndTheRestMakeTheWholeSequence) {
  // Edge refinement (SobolTable::first): a pixel's first 16 samples of a
  // 128-point table are those of a 16-point table under the same scramble,
  // and its 128 samples together are the 128 points, each once.
  const SobolTable short_table(16);
  SobolTable table(128);
  table.first = 16;
  for (uint32_t pixel : {0u, 7u, 1234u}) {
    const Scramble s = scramble_for(9, pixel, 1, 16);
    ASSERT_LT(s.offset, 16u);
    std::vector<glm::vec2> all;
    for (uint32_t i = 0; i < 128; ++i) {
      const glm::vec2 p = sample_2d(table, s, i);
      if (i < 16) {
        ASSERT_EQ(p, sample_2d(short_table, s, i)) << "pixel " << pixel << " sample " << i;
      }
      all.push_back(p);
    }
    Scramble plain = s;
    plain.offset = 0;
    SobolTable whole(128);  // first == count: one window, unrotated
    std::vector<glm::vec2> expected;
    for (uint32_t i = 0; i < 128; ++i) expected.push_back(sample_2d(whole, plain, i));
    auto less = [](glm::vec2 a, glm::vec2 b) { return a.x != b.x ? a.x < b.x : a.y < b.y; };
    std::sort(all.begin(), all.end(), less);
    std::sort(expected.begin(), expected.end(), less);
    EXPECT_EQ(all, expected) << "pixel " << pixel;
  }
}

// Other counts are prefixes of the sequence: with 2^k <= n < 2^(k+1),
// each of the 2^k dyadic strata of x (and of y) holds one or two points (a
// (0,1)-sequence's prefix, which the Owen scramble keeps: it permutes
// dyadic intervals within their parents).
TEST(sampler_sobol, OtherCountsStayWellSpread) {
  for (uint32_t n : {3u, 7u, 12u, 24u, 100u}) {
    const SobolTable table(n);
    uint32_t strata = 1;
    while (strata * 2 <= n) strata *= 2;
    for (const Scramble& s : some_scrambles(n)) {
      std::vector<int> in_x(strata, 0), in_y(strata, 0);
      for (const glm::vec2& p : pattern(table, s)) {
        ++in_x[uint32_t(p.x * float(strata))];
        ++in_y[uint32_t(p.y * float(strata))];
      }
      for (uint32_t k = 0; k < strata; ++k) {
        EXPECT_TRUE(in_x[k] == 1 || in_x[k] == 2) << n << " points, x stratum " << k << ": " << in_x[k];
        EXPECT_TRUE(in_y[k] == 1 || in_y[k] == 2) << n << " points, y stratum " << k << ": " << in_y[k];
      }
    }
  }
}

// Owen scrambling is nested: the top k bits of the result depend only on
// the top k bits of the input (so it permutes each level of dyadic
// intervals), it is a bijection, and, unlike a digital shift (XOR), it
// does not move every interval by the same amount.
TEST(sampler_owen, IsANestedPermutationAndNotAShift) {
  for (uint32_t seed : {0u, 1u, 0x9e3779b9u, 12345u}) {
    for (int k = 1; k <= 8; ++k) {
      const uint32_t n = 1u << k;
      std::vector<int> hit(n, 0);
      for (uint32_t top = 0; top < n; ++top) {
        const uint32_t base = top << (32 - k);
        const uint32_t image = tracer::owen_scramble(base, seed) >> (32 - k);
        for (uint32_t low : {1u, 0x12345u, (1u << (32 - k)) - 1}) {
          EXPECT_EQ(tracer::owen_scramble(base | low, seed) >> (32 - k), image) << "seed " << seed << ", " << k << " bits";
        }
        ++hit[image];
      }
      for (uint32_t i = 0; i < n; ++i) EXPECT_EQ(hit[i], 1) << "a permutation of the " << n << " intervals";
    }
  }
  int differs = 0;
  for (uint32_t seed = 0; seed < 16; ++seed) {
    const uint32_t a = tracer::owen_scramble(0u, seed) ^ tracer::owen_scramble(1u << 30, seed);
    const uint32_t b = tracer::owen_scramble(1u << 31, seed) ^ tracer::owen_scramble((1u << 31) | (1u << 30), seed);
    differs += (a >> 30) != (b >> 30) || (a != b);
  }
  EXPECT_GT(differs, 0) << "a shift would flip the second digit alike in both halves for every seed";
}

TEST(sampler_sobol, ScramblesDifferBetweenPixelsDimensionsAndSeeds) {
  const Scramble a = scramble_for(0, 10, 0, 16), b = scramble_for(0, 11, 0, 16), c = scramble_for(0, 10, 1, 16),
                 d = scramble_for(1, 10, 0, 16);
  EXPECT_NE(a.x_mask, b.x_mask);
  EXPECT_NE(a.x_mask, c.x_mask);
  EXPECT_NE(a.x_mask, d.x_mask);
  EXPECT_NE(a.x_mask, a.y_mask);
  const Scramble again = scramble_for(0, 10, 0, 16);
  EXPECT_EQ(a.x_mask, again.x_mask);
  EXPECT_EQ(a.y_mask, again.y_mask);
  EXPECT_EQ(a.offset, again.offset);
}

TEST(sampler_tent_offset, CentreMapsToZeroAndEndsToPlusMinusOne) {
  EXPECT_NEAR(tent_offset(0.5f), 0.0f, 1e-6f);
  EXPECT_NEAR(tent_offset(0.0f), -1.0f, 1e-6f);
  EXPECT_NEAR(tent_offset(0x1.fffffep-1f), 1.0f, 1e-3f);
}

TEST(sampler_tent_offset, StaysInRangeAndIsMonotonic) {
  float previous = -2.0f;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const float u = (float(i) + 0.5f) / float(n);
    const float x = tent_offset(u);
    ASSERT_GE(x, -1.0f) << "u = " << u;
    ASSERT_LE(x, 1.0f) << "u = " << u;
    ASSERT_GE(x, previous) << "u = " << u;
    previous = x;
  }
}

TEST(sampler_tent_offset, IsOddAboutTheCentre) {
  // The tent is symmetric: offset(0.5 + d) = -offset(0.5 - d).
  for (float d : {0.01f, 0.1f, 0.25f, 0.4f, 0.49f}) EXPECT_NEAR(tent_offset(0.5f + d), -tent_offset(0.5f - d), 1e-5f);
}

// The tent density is 1 - |x| on [-1, 1], so E|x| = 2∫₀¹ x(1-x) dx = 1/3 and
// E[x²] = 2∫₀¹ x²(1-x) dx = 1/6.
TEST(sampler_tent_offset, MomentsMatchTheTentDistribution) {
  const int n = 200000;
  double abs_sum = 0, sq_sum = 0, sum = 0;
  for (int i = 0; i < n; ++i) {
    const double x = tent_offset((float(i) + 0.5f) / float(n));
    sum += x;
    abs_sum += std::abs(x);
    sq_sum += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 1e-4);
  EXPECT_NEAR(abs_sum / n, 1.0 / 3.0, 1e-4);
  EXPECT_NEAR(sq_sum / n, 1.0 / 6.0, 1e-4);
}

// A histogram over a fine uniform grid of u matches the tent's probability
// per bin, P(a < x < b) = F(b) - F(a) with F(x) = (1+x)²/2 for x < 0 and
// 1 - (1-x)²/2 for x >= 0.
TEST(sampler_tent_offset, HistogramMatchesTheAnalyticTriangle) {
  const int n = 400000, bins = 20;
  std::vector<int> hist(bins, 0);
  for (int i = 0; i < n; ++i) {
    const float x = tent_offset((float(i) + 0.5f) / float(n));
    int b = int(std::floor((double(x) + 1.0) * 0.5 * bins));
    if (b == bins) b = bins - 1;
    ++hist[b];
  }
  auto cdf = [](double x) { return x < 0 ? 0.5 * (1 + x) * (1 + x) : 1 - 0.5 * (1 - x) * (1 - x); };
  for (int b = 0; b < bins; ++b) {
    const double lo = -1.0 + 2.0 * b / bins, hi = -1.0 + 2.0 * (b + 1) / bins;
    const double expected = cdf(hi) - cdf(lo);
    EXPECT_NEAR(double(hist[b]) / n, expected, 2e-4) << "bin [" << lo << ", " << hi << ")";
  }
}

TEST(sampler_hash_words, DiffersForDifferentInputs) {
  EXPECT_NE(hash_words(0), hash_words(1));
  EXPECT_NE(hash_words(1, 0), hash_words(0, 1));  // order matters
  EXPECT_NE(hash_words(0, 0, 1), hash_words(0, 0, 0, 1));
  EXPECT_NE(hash_words(0, 0, 0, 0), hash_words(0, 0, 0, 1));
  EXPECT_EQ(hash_words(3, 1, 4, 1), hash_words(3, 1, 4, 1));
}

TEST(sampler_hash_words, NoCollisionsOverManyPixelsAndBitsWellMixed) {
  // Scramble masks of 65,536 pixels: a 32-bit hash should almost never collide
  // (expected collisions ≈ n²/2³³ ≈ 0.5).
  std::set<uint32_t> seen;
  int collisions = 0;
  const uint32_t n = 65536;
  uint64_t ones = 0;
  for (uint32_t px = 0; px < n; ++px) {
    const uint32_t h = scramble_for(0, px, tracer::kDimPixel, 16).x_mask;
    collisions += !seen.insert(h).second;
    ones += uint64_t(__builtin_popcount(h));
  }
  EXPECT_LE(collisions, 4);
  // About half of all bits set.
  EXPECT_NEAR(double(ones) / (32.0 * n), 0.5, 0.01);
}

}  // namespace

namespace filter_tests {

using tracer::FilterKind;

// The filters' profiles, written out here from their definitions.
double profile(FilterKind k, double r, double x) {
  if (std::abs(x) > r) return 0;
  const double pi = 3.14159265358979323846;
  switch (k) {
    case FilterKind::kBox: return 1;
    case FilterKind::kTent: return 1 - std::abs(x) / r;
    case FilterKind::kGaussian: {
      const double s = r / 3;
      return std::exp(-x * x / (2 * s * s)) - std::exp(-4.5);
    }
    case FilterKind::kBlackmanHarris: {
      const double t = (x + r) / (2 * r);
      return 0.35875 - 0.48829 * std::cos(2 * pi * t) + 0.14128 * std::cos(4 * pi * t) - 0.01168 * std::cos(6 * pi * t);
    }
  }
  return 0;
}

// The profile's variance, by the midpoint rule on a fine grid.
double variance(FilterKind k, double r) {
  double w = 0, wx2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = -r + 2 * r * (i + 0.5) / n, p = profile(k, r, x);
    w += p;
    wx2 += p * x * x;
  }
  return wx2 / w;
}

TEST(sampler_pixel_filter, OffsetsFollowTheProfile) {
  for (FilterKind k : {FilterKind::kBox, FilterKind::kTent, FilterKind::kGaussian, FilterKind::kBlackmanHarris}) {
    for (float r : {0.5f, 1.0f, 1.5f, 2.0f}) {
      const tracer::PixelFilter f(k, r);
      // Offsets of a fine uniform grid of u are distributed as the filter.
      const int n = 100000;
      double sum = 0, sum2 = 0;
      std::vector<int> bins(20, 0);
      for (int i = 0; i < n; ++i) {
        const float u = (float(i) + 0.5f) / float(n);
        const float x = f.offset(u);
        ASSERT_GE(x, -r - 1e-6f);
        ASSERT_LE(x, r + 1e-6f);
        EXPECT_NEAR(x, -f.offset(1.0f - u), 2e-3 * r) << "odd about the centre";
        sum += x;
        sum2 += double(x) * x;
        ++bins[std::min(19, int((x + r) / (2 * r) * 20))];
      }
      EXPECT_NEAR(sum / n, 0.0, 1e-3 * r) << int(k) << " r " << r;
      EXPECT_NEAR(sum2 / n, variance(k, r), 2e-3 * r * r) << int(k) << " r " << r;
      // Each twentieth of the support holds its share of the profile's mass.
      double total = 0;
      std::vector<double> mass(20, 0);
      for (int b = 0; b < 20; ++b) {
        for (int j = 0; j < 1000; ++j) mass[size_t(b)] += profile(k, r, -r + 2 * r * (b + (j + 0.5) / 1000) / 20);
        total += mass[size_t(b)];
      }
      for (int b = 0; b < 20; ++b)
        EXPECT_NEAR(bins[size_t(b)] / double(n), mass[size_t(b)] / total, 2e-3) << int(k) << " r " << r << " bin " << b;
    }
  }
}

TEST(sampler_pixel_filter, TheUnitTentTableMatchesTheClosedForm) {
  const tracer::PixelFilter f(FilterKind::kTent, 1.0f);
  for (int i = 0; i < 1000; ++i) {
    const float u = (float(i) + 0.5f) / 1000.0f;
    // The table interpolates linearly: close in the body, looser in the
    // first and last 1% where the exact inverse has a square-root end.
    EXPECT_NEAR(f.offset(u), tracer::tent_offset(u), (u > 0.01f && u < 0.99f) ? 1e-3 : 1e-2) << u;
  }
}

TEST(sampler_pixel_filter, NamesAndDefaults) {
  FilterKind k;
  EXPECT_TRUE(tracer::parse_filter("blackman-harris", k) && k == FilterKind::kBlackmanHarris);
  EXPECT_TRUE(tracer::parse_filter("gaussian", k) && k == FilterKind::kGaussian);
  EXPECT_FALSE(tracer::parse_filter("mitchell", k));
  EXPECT_EQ(tracer::default_filter_radius(FilterKind::kTent), 1.0f);
  EXPECT_EQ(tracer::default_filter_radius(FilterKind::kBlackmanHarris), 2.0f);
}

}  // namespace filter_tests

// sample_block gives, lane by lane, exactly sample_2d's numbers: by the
// AVX-512/GFNI path where this CPU has one, and by the portable loop
// always. Indices run over the whole table, so offsets wrap, in tables of
// one window and of two (SobolTable::first, edge refinement).
TEST(sampler_block, EveryLaneEqualsSample2dBitForBit) {
  if (!tracer::sample_block_vectorised())
    std::printf("note: this CPU has no AVX-512 with GFNI; only the portable path is compared\n");
  const std::pair<uint32_t, uint32_t> sizes[] = {{1, 1}, {5, 5}, {16, 16}, {64, 64}, {1000, 1000}, {128, 16}, {30, 10}};
  for (const auto& [count, first] : sizes) {
    for (const bool random : {false, true}) {
      tracer::SobolTable table = random ? tracer::SobolTable::random(count, 7) : tracer::SobolTable(count);
      table.first = first;
      for (uint32_t dim = 0; dim < 3; ++dim) {
        uint32_t offset[tracer::kBlockLanes], xm[tracer::kBlockLanes], ym[tracer::kBlockLanes];
        for (int k = 0; k < tracer::kBlockLanes; ++k) {
          const tracer::Scramble s = tracer::scramble_for(3, uint32_t(k * 977 + 11), dim, first);
          offset[k] = s.offset, xm[k] = s.x_mask, ym[k] = s.y_mask;
        }
        for (uint32_t index = 0; index < count; ++index) {
          float u[tracer::kBlockLanes], v[tracer::kBlockLanes], pu[tracer::kBlockLanes], pv[tracer::kBlockLanes];
          tracer::sample_block(table, index, offset, xm, ym, u, v);
          tracer::sample_block_portable(table, index, offset, xm, ym, pu, pv);
          for (int k = 0; k < tracer::kBlockLanes; ++k) {
            const glm::vec2 want = tracer::sample_2d(table, {xm[k], ym[k], offset[k]}, index);
            ASSERT_EQ(u[k], want.x) << "count " << count << " index " << index << " lane " << k;
            ASSERT_EQ(v[k], want.y) << "count " << count << " index " << index << " lane " << k;
            ASSERT_EQ(pu[k], want.x) << "portable, count " << count << " index " << index << " lane " << k;
            ASSERT_EQ(pv[k], want.y) << "portable, count " << count << " index " << index << " lane " << k;
          }
        }
      }
    }
  }
}

// scramble_lanes gives each lane scramble_for's scramble, for counts that
// are and are not powers of two and for 0 (no offset); and hash_words is
// MurmurHash3_x86_32 of its four words' 16 little-endian bytes.
TEST(sampler_block, ScrambleLanesEqualsScrambleForEachLane) {
  for (const uint32_t count : {0u, 1u, 7u, 16u, 1000u, 4096u})
    for (const uint32_t dim : {0u, 3u, 17u}) {
      uint32_t pixel[tracer::kBlockLanes], xm[tracer::kBlockLanes], ym[tracer::kBlockLanes],
          offset[tracer::kBlockLanes];
      for (int k = 0; k < tracer::kBlockLanes; ++k) pixel[k] = uint32_t(k) * 104729u + count;
      tracer::scramble_lanes(11, pixel, dim, count, xm, ym, offset);
      for (int k = 0; k < tracer::kBlockLanes; ++k) {
        const tracer::Scramble want = tracer::scramble_for(11, pixel[k], dim, count);
        ASSERT_EQ(xm[k], want.x_mask) << k;
        ASSERT_EQ(ym[k], want.y_mask) << k;
        ASSERT_EQ(offset[k], want.offset) << k;
      }
    }
  for (const uint32_t w : {0u, 1u, 0xdeadbeefu}) {
    std::string bytes;
    for (const uint32_t word : {w, w + 1, 7u, 0x5eed0001u})
      for (int i = 0; i < 4; ++i) bytes += char((word >> (8 * i)) & 0xff);
    EXPECT_EQ(hash_words(w, w + 1, 7, 0x5eed0001u), tracer::murmur3_32(bytes, 0x9747b28cu));
  }
}

// The bit reversal both paths build on, against hand values.
TEST(sampler_block, ReverseBitsHandValues) {
  EXPECT_EQ(tracer::reverse_bits(1u), 0x80000000u);
  EXPECT_EQ(tracer::reverse_bits(0x80000000u), 1u);
  EXPECT_EQ(tracer::reverse_bits(0x0000000Fu), 0xF0000000u);
  EXPECT_EQ(tracer::reverse_bits(0x12345678u), 0x1E6A2C48u);
  EXPECT_EQ(tracer::reverse_bits(0xFFFF0000u), 0x0000FFFFu);
}

// The shortcut sample_block takes for Sobol tables holds: x is the index's
// bit reversal, so its reversal is the index itself; random tables say not.
TEST(sampler_block, SobolXReversedIsTheIndex) {
  const tracer::SobolTable t(256);
  ASSERT_TRUE(t.x_rev_is_index);
  for (uint32_t i = 0; i < t.count; ++i) ASSERT_EQ(t.x_rev[i], i) << i;
  EXPECT_FALSE(tracer::SobolTable::random(256, 1).x_rev_is_index);
}
