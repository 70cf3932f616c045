// Sample patterns: Owen-scrambled Sobol points, random points, and importance-sampled pixel filters.
#include "tracer/kernel/sampler.h"

#include <algorithm>
#include <cmath>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "tracer/kernel/target_clones.h"

namespace tracer {

SobolTable::SobolTable(uint32_t n) : count(n), first(n), x(n), y(n) {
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
  x_rev_is_index = true;
}

SobolTable SobolTable::random(uint32_t n, uint32_t seed) {
  SobolTable t(0);
  t.count = n;
  t.first = n;
  t.x_rev_is_index = false;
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

namespace {

// The hash behind one part of a scramble (scramble_for, scramble_lanes).
enum ScramblePart : uint32_t { kXMask = 0x5eed0001u, kYMask = 0x5eed0002u, kOffset = 0x5eed0003u };

constexpr uint32_t scramble_hash(uint32_t seed, uint32_t pixel, uint32_t dim, ScramblePart part) {
  return hash_words(seed, pixel, dim, part);
}

}  // namespace

Scramble scramble_for(uint32_t seed, uint32_t pixel, uint32_t dim, uint32_t count) {
  Scramble s;
  s.x_mask = scramble_hash(seed, pixel, dim, kXMask);
  s.y_mask = scramble_hash(seed, pixel, dim, kYMask);
  s.offset = count ? scramble_hash(seed, pixel, dim, kOffset) % count : 0;
  return s;
}

// The hashes vectorise (AVX-512 has rotates; AVX2 and SSE4.1 the 32-bit
// multiply); the remainders, which no x86 vector unit divides, stay a
// scalar loop of their own.
SKELRAY_TARGET_CLONES("arch=x86-64-v4", "avx2", "sse4.1", "default")
void scramble_lanes(uint32_t seed, const uint32_t* __restrict pixel, uint32_t dim, uint32_t count,
                    uint32_t* __restrict x_mask, uint32_t* __restrict y_mask, uint32_t* __restrict offset) {
  uint32_t h[kBlockLanes];
  for (int k = 0; k < kBlockLanes; ++k) {
    x_mask[k] = scramble_hash(seed, pixel[k], dim, kXMask);
    y_mask[k] = scramble_hash(seed, pixel[k], dim, kYMask);
    h[k] = scramble_hash(seed, pixel[k], dim, kOffset);
  }
  for (int k = 0; k < kBlockLanes; ++k) offset[k] = count ? h[k] % count : 0;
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

// Built for AVX2 and SSE4.1 as well as the x86-64 baseline and chosen at
// load time (GCC's target_clones): SSE2 has no 32-bit vector multiply, so
// the baseline clone stays scalar. The gathers are a loop of their own, so
// the hashing loop after them vectorises.
SKELRAY_TARGET_CLONES("avx2", "sse4.1", "default")
void sample_block_portable(const SobolTable& t, uint32_t index, const uint32_t* __restrict offset,
                           const uint32_t* __restrict sx, const uint32_t* __restrict sy, float* __restrict u,
                           float* __restrict v) {
  uint32_t rx[kBlockLanes], ry[kBlockLanes];
  const uint32_t* __restrict xr = t.x_rev.data();
  const uint32_t* __restrict yr = t.y_rev.data();
  const SampleWindow wrap = sample_window(t, index);
  for (int k = 0; k < kBlockLanes; ++k) {
    uint32_t i = index + offset[k];
    i -= i >= wrap.end ? wrap.length : 0u;
    rx[k] = xr[i];
    ry[k] = yr[i];
  }
  for (int k = 0; k < kBlockLanes; ++k) {
    const uint32_t a = reverse_bits(laine_karras(rx[k], sx[k])), q = reverse_bits(laine_karras(ry[k], sy[k]));
    u[k] = float(int32_t(a >> 8)) * kUnit24;  // a signed convert, which SSE2 has
    v[k] = float(int32_t(q >> 8)) * kUnit24;
  }
}

namespace {

#if defined(__x86_64__)
// GCC 12's AVX-512 headers trip its own -Wuninitialized on
// _mm512_undefined_epi32 (GCC bug 105593, fixed in 13).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#define SKELRAY_GFNI_TARGET __attribute__((target("avx512f,avx512bw,gfni")))

// laine_karras on 16 lanes.
SKELRAY_GFNI_TARGET inline __m512i laine_karras16(__m512i x, __m512i seed) {
  x = _mm512_add_epi32(x, seed);
  x = _mm512_xor_si512(x, _mm512_mullo_epi32(x, _mm512_set1_epi32(int(0x6c50b47cu))));
  x = _mm512_xor_si512(x, _mm512_mullo_epi32(x, _mm512_set1_epi32(int(0xb82f1e52u))));
  x = _mm512_xor_si512(x, _mm512_mullo_epi32(x, _mm512_set1_epi32(int(0xc7afe638u))));
  x = _mm512_xor_si512(x, _mm512_mullo_epi32(x, _mm512_set1_epi32(int(0x8d22f6e6u))));
  return x;
}

// reverse_bits on 16 lanes: each byte's bits reversed by the affine map
// whose matrix rows are single bits in reverse order, then the bytes of
// each 32-bit lane reversed by a shuffle.
SKELRAY_GFNI_TARGET inline __m512i reverse_bits16(__m512i x) {
  const __m512i flip = _mm512_set1_epi64(0x8040201008040201LL);
  x = _mm512_gf2p8affine_epi64_epi8(x, flip, 0);
  const __m512i bytes = _mm512_set4_epi32(0x0c0d0e0f, 0x08090a0b, 0x04050607, 0x00010203);
  return _mm512_shuffle_epi8(x, bytes);
}

SKELRAY_GFNI_TARGET void gfni_block(const SobolTable& t, uint32_t index, const uint32_t* offset,
                                    const uint32_t* sx, const uint32_t* sy, float* u, float* v) {
  const SampleWindow wrap = sample_window(t, index);
  const __m512i end = _mm512_set1_epi32(int(wrap.end)), length = _mm512_set1_epi32(int(wrap.length));
  __m512i i = _mm512_add_epi32(_mm512_set1_epi32(int(index)), _mm512_loadu_si512(offset));
  i = _mm512_mask_sub_epi32(i, _mm512_cmpge_epu32_mask(i, end), i, length);
  const __m512i rx = t.x_rev_is_index ? i : _mm512_i32gather_epi32(i, t.x_rev.data(), 4);
  const __m512i ry = _mm512_i32gather_epi32(i, t.y_rev.data(), 4);
  const __m512i a = reverse_bits16(laine_karras16(rx, _mm512_loadu_si512(sx)));
  const __m512i q = reverse_bits16(laine_karras16(ry, _mm512_loadu_si512(sy)));
  const __m512 scale = _mm512_set1_ps(kUnit24);
  _mm512_storeu_ps(u, _mm512_mul_ps(_mm512_cvtepi32_ps(_mm512_srli_epi32(a, 8)), scale));
  _mm512_storeu_ps(v, _mm512_mul_ps(_mm512_cvtepi32_ps(_mm512_srli_epi32(q, 8)), scale));
}

bool cpu_has_gfni512() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("gfni");
}
const bool kGfni512 = cpu_has_gfni512();
#pragma GCC diagnostic pop
#else
constexpr bool kGfni512 = false;
#endif

}  // namespace

void sample_block(const SobolTable& table, uint32_t index, const uint32_t* offset, const uint32_t* x_mask,
                  const uint32_t* y_mask, float* u, float* v) {
#if defined(__x86_64__)
  if (kGfni512) return gfni_block(table, index, offset, x_mask, y_mask, u, v);
#endif
  sample_block_portable(table, index, offset, x_mask, y_mask, u, v);
}

bool sample_block_vectorised() { return kGfni512; }

}  // namespace tracer
