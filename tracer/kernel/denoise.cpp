// The edge-avoiding à-trous denoiser (Dammertz et al. 2010) with SVGF's variance-guided weights (Schied et al. 2017).
#include "tracer/kernel/denoise.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include <tbb/blocked_range.h>

#include "scene/parallel.h"
#include "tracer/kernel/flush_denormals.h"
#include "tracer/kernel/target_clones.h"

namespace tracer {
namespace {

// The B3-spline's taps; the 5×5 kernel is their outer product.
constexpr float kB3[5] = {1.0f / 16, 1.0f / 4, 3.0f / 8, 1.0f / 4, 1.0f / 16};
constexpr float kLumR = 0.2126f, kLumG = 0.7152f, kLumB = 0.0722f;
// The key of a pixel that covers nothing: equal to no joint ID.
constexpr float kEmptyKey = -std::numeric_limits<float>::infinity();
// The key of every mixed pixel (purity below min_purity): they mix only
// with each other, and the albedo weight keeps them to their own blend.
constexpr float kMixedKey = -std::numeric_limits<float>::max();
constexpr int kMaxLevels = 16;
constexpr float kExpCap = 80.0f;
constexpr int kMaxNormalPower = 1 << 16;
constexpr int kMaxSelectRadius = 16;

// exp(-e) for e >= 0 (beyond cap as cap; kExpCap = 80 gives about 1e-35),
// as 2^t, t = -e·log2(e), split into 2^i for the integer i nearest t and
// a degree-6 Taylor polynomial for the rest, 2^(t - i) with |t - i| <= 1/2
// (relative error below 2e-7). Only adds,
// multiplies and conversions, so the lane loops vectorise and every clone
// gives the same bits.
inline float exp_neg(float e, float cap) {
  e = e < cap ? e : cap;  // NaN as cap
  const float t = -e * 1.44269504f;
  const int i = int(t - 0.5f);  // t <= 0: truncating t - 1/2 rounds t
  const float f = (t - float(i)) * 0.693147181f;  // in [-ln2/2, ln2/2]
  float p = 1.0f / 720;
  p = p * f + 1.0f / 120;
  p = p * f + 1.0f / 24;
  p = p * f + 1.0f / 6;
  p = p * f + 0.5f;
  p = p * f + 1.0f;
  p = p * f + 1.0f;
  return p * std::bit_cast<float>(uint32_t(i + 127) << 23);
}

// One level's image: colour divided by its albedo (the irradiance) and the
// variance of its luminance, one plane each, so the lane loops read
// consecutive floats.
struct Planes {
  std::vector<float> r, g, b, var;
  void resize(size_t n) {
    r.resize(n);
    g.resize(n);
    b.resize(n);
    var.resize(n);
  }
};

// The guides as planes, made once: the key (joint ID, or 0, or kEmptyKey),
// the normal (and `lone` = 1 where it is 0, so two such pixels match), the
// depth (the input's own) with its slope per pixel.
struct Guides {
  bool normals = false;
  std::vector<float> key;
  std::vector<float> nx, ny, nz, lone;
  const float* z = nullptr;
  std::vector<float> zdx, zdy;
  std::vector<float> ar, ag, ab;  // the albedo (mean over samples), where given
};

// What pixel i's colour is divided by: its albedo, or its alpha without
// one, at least kAlbedoFloor.
inline glm::vec3 divisor(const DenoiseInput& in, size_t i) {
  const glm::vec3 a = in.albedo.empty() ? glm::vec3(in.rgba[i].a) : in.albedo[i];
  return glm::vec3(std::max(a.r, kAlbedoFloor), std::max(a.g, kAlbedoFloor), std::max(a.b, kAlbedoFloor));
}

// The slope of one row's (or column's) depth at i: the one-sided difference
// of smaller size, so a pixel at an occluding edge takes the slope of its
// own surface.
inline float one_sided_slope(const float* z, ptrdiff_t stride, int i, int n) {
  const bool has_prev = i > 0, has_next = i + 1 < n;
  if (!has_prev && !has_next) return 0.0f;
  const float prev = has_prev ? z[0] - z[-stride] : std::numeric_limits<float>::infinity();
  const float next = has_next ? z[stride] - z[0] : std::numeric_limits<float>::infinity();
  return std::abs(prev) <= std::abs(next) ? prev : next;
}

}  // namespace

// The planes of one call, kept in DenoiseBuffers (resized, not remade, when
// the next call has the same size).
struct DenoiseBuffers::Work {
  Guides guides;
  Planes ping, pong;
  // Choosing each pixel's level (DenoiseParams::select_radius): the
  // halves' planes, the error planes, and each pixel's colour at its level.
  Planes fa, fb, ta, tb, chosen;
  std::vector<float> err, least, tmp;
};

namespace {

// Fills `g` and the first level's planes from `in`.
void make_guides(const DenoiseInput& in, const DenoiseParams& params, Guides& g, Planes& level0) {
  const int w = in.width, h = in.height;
  const size_t n = size_t(w) * size_t(h);
  g.normals = !in.normal.empty();
  g.z = in.depth.empty() ? nullptr : in.depth.data();
  g.key.resize(n);
  if (g.normals) {
    g.nx.resize(n);
    g.ny.resize(n);
    g.nz.resize(n);
    g.lone.resize(n);
  }
  if (g.z) {
    g.zdx.resize(n);
    g.zdy.resize(n);
  }
  if (!in.albedo.empty()) {
    g.ar.resize(n);
    g.ag.resize(n);
    g.ab.resize(n);
  } else {
    g.ar.clear();
    g.ag.clear();
    g.ab.clear();
  }
  level0.resize(n);
  const bool ids = params.match_joint && !in.joint_id.empty();
  scene::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y) {
      for (int x = 0; x < w; ++x) {
        const size_t i = size_t(y) * size_t(w) + size_t(x);
        const glm::vec4 c = in.rgba[i];
        const bool mixed = !in.purity.empty() && in.purity[i] < params.min_purity;
        g.key[i] = !(c.a > 0.0f) ? kEmptyKey : mixed ? kMixedKey : ids ? in.joint_id[i] : 0.0f;
        if (!g.ar.empty()) {
          g.ar[i] = in.albedo[i].r;
          g.ag[i] = in.albedo[i].g;
          g.ab[i] = in.albedo[i].b;
        }
        const glm::vec3 a = divisor(in, i);
        level0.r[i] = c.r / a.r;
        level0.g[i] = c.g / a.g;
        level0.b[i] = c.b / a.b;
        // The variance of the irradiance's luminance, taking the albedo as
        // the grey of its luminance (the first-order error of a ratio).
        const float la = kLumR * a.r + kLumG * a.g + kLumB * a.b;
        // Empty pixels never lend colour, nor variance to the 3×3 blur.
        level0.var[i] = g.key[i] == kEmptyKey ? 0.0f : std::max(in.variance[i], 0.0f) / (la * la);
        if (g.normals) {
          const glm::vec3 nv = in.normal[i];
          const bool none = nv.x == 0.0f && nv.y == 0.0f && nv.z == 0.0f;
          g.nx[i] = nv.x;
          g.ny[i] = nv.y;
          g.nz[i] = nv.z;
          g.lone[i] = none ? 1.0f : 0.0f;
        }
        if (g.z) {
          g.zdx[i] = one_sided_slope(g.z + i, 1, x, w);
          g.zdy[i] = one_sided_slope(g.z + i, w, y, h);
        }
      }
    }
  });
}

// At most this many images are filtered together, sharing their guides'
// weights: a frame and its two halves.
constexpr int kMaxImages = 3;

// One image's row scratch: its sums and its colour weight's scale.
struct ImageRow {
  std::vector<float> sw, sr, sg, sb, sv, inv_sigma;
  explicit ImageRow(int w) : sw(w), sr(w), sg(w), sb(w), sv(w), inv_sigma(w) {}
};

// Row scratch of one chunk of rows: each image's, and the guides' share of
// a tap's weight (computed once for all the images). Made once per chunk,
// never per pixel.
struct RowScratch {
  std::vector<ImageRow> image;
  std::vector<float> base, power, eg;
  RowScratch(int w, int images) : image(size_t(images), ImageRow(w)), base(w), power(w), eg(w) {}
};

// What one level reads and writes (the same level of 1 to kMaxImages
// images, under the same guides), and its settings.
struct LevelArgs {
  const Guides* g;
  int images;
  const Planes* src[kMaxImages];
  Planes* dst[kMaxImages];
  int width, height, step;
  float colour_sigma, depth_sigma, depth_epsilon, inv_albedo_sigma;
  int normal_power;
  // exp_neg's clamp, kExpCap, passed as a value the compiler cannot see:
  // against a constant it turns the clamp into a branch (the clamped lane's
  // weight is a constant) and the tap loop no longer vectorises.
  float exp_cap;
};

// The guides' pointers of one tap over one row: p's at p, q's at q = p + off.
struct GuideRow {
  const float *kp, *kq;
  const float *zp, *zq, *zdx, *zdy;
  const float *arp, *arq, *agp, *agq, *abp, *abq;
  float* power;  // in: max(0, n_p·n_q)^power; out: times h, 0 for another key
  float* eg;     // out: the depth's and the albedo's share of the exponent
};

// The guides' share of one tap's weight for p in [x0, x1); kDepth, kAlbedo:
// with those weights. Branch-free, so it vectorises.
template <bool kDepth, bool kAlbedo>
inline void guide_tap(const GuideRow& t, float h, float fdx, float fdy, float depth_sigma, float depth_epsilon,
                      float inv_albedo_sigma, ptrdiff_t x0, ptrdiff_t x1) {
  const float* __restrict kp = t.kp;
  const float* __restrict kq = t.kq;
  const float* __restrict zp = t.zp;
  const float* __restrict zq = t.zq;
  const float* __restrict zdx = t.zdx;
  const float* __restrict zdy = t.zdy;
  const float* __restrict arp = t.arp;
  const float* __restrict arq = t.arq;
  const float* __restrict agp = t.agp;
  const float* __restrict agq = t.agq;
  const float* __restrict abp = t.abp;
  const float* __restrict abq = t.abq;
  float* __restrict power = t.power;
  float* __restrict eg = t.eg;
#pragma GCC ivdep
  for (ptrdiff_t x = x0; x < x1; ++x) {
    float e = 0.0f;
    if constexpr (kDepth) {
      const float slope = std::abs(zdx[x] * fdx + zdy[x] * fdy);
      e += std::abs(zq[x] - zp[x]) / (depth_sigma * slope + depth_epsilon * std::abs(zp[x]) + 1e-20f);
    }
    if constexpr (kAlbedo)
      e += (std::abs(arq[x] - arp[x]) + std::abs(agq[x] - agp[x]) + std::abs(abq[x] - abp[x])) * inv_albedo_sigma;
    eg[x] = e;
    // Another joint: the weight's bits cleared (a select would be a branch).
    const uint32_t same = 0u - uint32_t(kq[x] == kp[x]);
    power[x] = std::bit_cast<float>(std::bit_cast<uint32_t>(h * power[x]) & same);
  }
}

// One image's pointers of one tap over one row.
struct ColourRow {
  const float *rp, *rq, *gp, *gq, *bp, *bq, *vq;
  const float *inv, *base, *eg;
  float *sw, *sr, *sg, *sb, *sv;
};

// One image's weights of one tap for p in [x0, x1) (the guides' share
// times the colour's), added to its sums.
inline void colour_tap(const ColourRow& t, float cap, ptrdiff_t x0, ptrdiff_t x1) {
  const float* __restrict rp = t.rp;
  const float* __restrict rq = t.rq;
  const float* __restrict gp = t.gp;
  const float* __restrict gq = t.gq;
  const float* __restrict bp = t.bp;
  const float* __restrict bq = t.bq;
  const float* __restrict vq = t.vq;
  const float* __restrict inv = t.inv;
  const float* __restrict base = t.base;
  const float* __restrict eg = t.eg;
  float* __restrict sw = t.sw;
  float* __restrict sr = t.sr;
  float* __restrict sg = t.sg;
  float* __restrict sb = t.sb;
  float* __restrict sv = t.sv;
#pragma GCC ivdep
  for (ptrdiff_t x = x0; x < x1; ++x) {
    const float qr = rq[x], qg = gq[x], qb = bq[x];
    const float d = kLumR * std::abs(qr - rp[x]) + kLumG * std::abs(qg - gp[x]) + kLumB * std::abs(qb - bp[x]);
    const float wt = base[x] * exp_neg(d * inv[x] + eg[x], cap);
    sw[x] += wt;
    sr[x] += wt * qr;
    sg[x] += wt * qg;
    sb[x] += wt * qb;
    sv[x] += wt * wt * vq[x];
  }
}

// One row of one tap: neighbours q = p + (dx, dy) for p in [x0, x1) of row
// y, weighed by h and the guides (once), then by each image's colour,
// added to that image's sums.
SKELRAY_TARGET_CLONES("arch=x86-64-v4", "avx2", "default")
void add_tap(const LevelArgs& a, RowScratch& s, int y, int dx, int dy, float h, int x0, int x1) {
  const size_t p0 = size_t(y) * size_t(a.width);
  const ptrdiff_t off = ptrdiff_t(dy) * a.width + dx;
  const Guides& g = *a.g;
  float* __restrict power = s.power.data();
  const ptrdiff_t b0 = x0, b1 = x1;

  if (g.normals) {
    // max(0, n_p · n_q)^normal_power by squaring, a pass over the row per bit.
    const float* __restrict nxp = g.nx.data() + p0;
    const float* __restrict nyp = g.ny.data() + p0;
    const float* __restrict nzp = g.nz.data() + p0;
    const float* __restrict lp = g.lone.data() + p0;
    const float* __restrict nxq = nxp + off;
    const float* __restrict nyq = nyp + off;
    const float* __restrict nzq = nzp + off;
    const float* __restrict lq = lp + off;
    float* __restrict base = s.base.data();
#pragma GCC ivdep
    for (ptrdiff_t x = b0; x < b1; ++x) {
      const float d = nxp[x] * nxq[x] + nyp[x] * nyq[x] + nzp[x] * nzq[x] + lp[x] * lq[x];
      const float clamped = d < 1.0f ? d : 1.0f;
      base[x] = clamped > 0.0f ? clamped : 0.0f;
      power[x] = 1.0f;
    }
    for (int e = a.normal_power; e > 0; e >>= 1) {
      if (e & 1)
        for (ptrdiff_t x = b0; x < b1; ++x) power[x] *= base[x];
      if (e > 1)
        for (ptrdiff_t x = b0; x < b1; ++x) base[x] *= base[x];
    }
  } else {
    for (ptrdiff_t x = b0; x < b1; ++x) power[x] = 1.0f;
  }

  // A plane's row at p and at q = p + off.
  auto at_p_and_q = [&](const float* plane, const float*& p, const float*& q) {
    p = plane + p0;
    q = p + off;
  };
  GuideRow t;
  at_p_and_q(g.key.data(), t.kp, t.kq);
  const bool albedo = !g.ar.empty() && a.inv_albedo_sigma > 0.0f;
  t.arp = t.arq = t.agp = t.agq = t.abp = t.abq = nullptr;
  if (albedo) {
    at_p_and_q(g.ar.data(), t.arp, t.arq);
    at_p_and_q(g.ag.data(), t.agp, t.agq);
    at_p_and_q(g.ab.data(), t.abp, t.abq);
  }
  t.zp = t.zq = t.zdx = t.zdy = nullptr;
  if (g.z) {
    at_p_and_q(g.z, t.zp, t.zq);
    t.zdx = g.zdx.data() + p0;
    t.zdy = g.zdy.data() + p0;
  }
  t.power = power;
  t.eg = s.eg.data();
  const float fdx = float(dx), fdy = float(dy);
  if (g.z && albedo)
    guide_tap<true, true>(t, h, fdx, fdy, a.depth_sigma, a.depth_epsilon, a.inv_albedo_sigma, b0, b1);
  else if (g.z)
    guide_tap<true, false>(t, h, fdx, fdy, a.depth_sigma, a.depth_epsilon, 0.0f, b0, b1);
  else if (albedo)
    guide_tap<false, true>(t, h, fdx, fdy, a.depth_sigma, a.depth_epsilon, a.inv_albedo_sigma, b0, b1);
  else
    guide_tap<false, false>(t, h, fdx, fdy, a.depth_sigma, a.depth_epsilon, 0.0f, b0, b1);

  for (int k = 0; k < a.images; ++k) {
    const Planes& src = *a.src[k];
    ImageRow& row = s.image[size_t(k)];
    ColourRow c;
    at_p_and_q(src.r.data(), c.rp, c.rq);
    at_p_and_q(src.g.data(), c.gp, c.gq);
    at_p_and_q(src.b.data(), c.bp, c.bq);
    c.vq = src.var.data() + p0 + off;
    c.inv = row.inv_sigma.data();
    c.base = power;
    c.eg = s.eg.data();
    c.sw = row.sw.data();
    c.sr = row.sr.data();
    c.sg = row.sg.data();
    c.sb = row.sb.data();
    c.sv = row.sv.data();
    colour_tap(c, a.exp_cap, b0, b1);
  }
}

// One level over rows [y0, y1), for each image: every pixel the weighted
// mean of its 25 taps at spacing `step` in `src`, its variance the mean's
// (sum of squared weights times variances over the squared sum of weights).
void filter_rows(const LevelArgs& a, int y0, int y1) {
  const FlushDenormals flush;
  const int w = a.width, hgt = a.height;
  RowScratch s(w, a.images);
  for (int y = y0; y < y1; ++y) {
    const size_t p0 = size_t(y) * size_t(w);
    for (int k = 0; k < a.images; ++k) {
      const Planes& src = *a.src[k];
      ImageRow& row = s.image[size_t(k)];
      // The colour weight's scale from the variance blurred 3×3 (1 2 1 by
      // 1 2 1, edges repeated): one pixel's estimate is itself noisy.
      const float* vu = src.var.data() + size_t(std::max(y - 1, 0)) * size_t(w);
      const float* vc = src.var.data() + p0;
      const float* vd = src.var.data() + size_t(std::min(y + 1, hgt - 1)) * size_t(w);
      for (int x = 0; x < w; ++x) {
        const int xl = std::max(x - 1, 0), xr = std::min(x + 1, w - 1);
        const float col_l = vu[xl] + 2.0f * vc[xl] + vd[xl];
        const float col_c = vu[x] + 2.0f * vc[x] + vd[x];
        const float col_r = vu[xr] + 2.0f * vc[xr] + vd[xr];
        const float v = (col_l + 2.0f * col_c + col_r) * (1.0f / 16);
        row.inv_sigma[x] = 1.0f / (a.colour_sigma * std::sqrt(std::max(v, 0.0f)) + kColourEpsilon);
      }
      // The centre tap weighs kB3[2]² by every guide.
      const float hc = kB3[2] * kB3[2];
      for (int x = 0; x < w; ++x) {
        row.sw[x] = hc;
        row.sr[x] = hc * src.r[p0 + x];
        row.sg[x] = hc * src.g[p0 + x];
        row.sb[x] = hc * src.b[p0 + x];
        row.sv[x] = hc * hc * src.var[p0 + x];
      }
    }
    for (int ky = 0; ky < 5; ++ky) {
      const int dy = (ky - 2) * a.step;
      if (y + dy < 0 || y + dy >= hgt) continue;
      for (int kx = 0; kx < 5; ++kx) {
        if (ky == 2 && kx == 2) continue;
        const int dx = (kx - 2) * a.step;
        const int x0 = std::max(0, -dx), x1 = std::min(w, w - dx);
        if (x0 < x1) add_tap(a, s, y, dx, dy, kB3[ky] * kB3[kx], x0, x1);
      }
    }
    for (int k = 0; k < a.images; ++k) {
      const Planes& src = *a.src[k];
      Planes& dst = *a.dst[k];
      const ImageRow& row = s.image[size_t(k)];
      for (int x = 0; x < w; ++x) {
        const size_t i = p0 + size_t(x);
        if (a.g->key[i] == kEmptyKey) {  // nothing covered: kept as it is
          dst.r[i] = src.r[i];
          dst.g[i] = src.g[i];
          dst.b[i] = src.b[i];
          dst.var[i] = src.var[i];
          continue;
        }
        const float inv_w = 1.0f / row.sw[x];
        dst.r[i] = row.sr[x] * inv_w;
        dst.g[i] = row.sg[x] * inv_w;
        dst.b[i] = row.sb[x] * inv_w;
        dst.var[i] = row.sv[x] * inv_w * inv_w;
      }
    }
  }
}

// The first fault of a span's size, or "".
template <typename T>
std::string size_fault(const char* name, std::span<const T> s, size_t n, bool optional) {
  if (s.size() == n || (optional && s.empty())) return "";
  return std::string("denoise: ") + name + " holds " + std::to_string(s.size()) + " pixels, expected " +
         std::to_string(n) + (optional ? " (or none)" : "");
}

}  // namespace

std::string denoise_error(const DenoiseInput& in, const DenoiseParams& params) {
  if (in.width <= 0 || in.height <= 0)
    return "denoise: expected a positive width and height, found " + std::to_string(in.width) + "x" +
           std::to_string(in.height);
  const size_t n = size_t(in.width) * size_t(in.height);
  for (const std::string& fault :
       {size_fault("rgba", in.rgba, n, false), size_fault("variance", in.variance, n, false),
        size_fault("albedo", in.albedo, n, true), size_fault("normal", in.normal, n, true),
        size_fault("depth", in.depth, n, true), size_fault("joint_id", in.joint_id, n, true),
        size_fault("purity", in.purity, n, true), size_fault("samples", in.samples, n, true),
        size_fault("half_a", in.half_a, n, true), size_fault("half_b", in.half_b, n, true),
        size_fault("half_share", in.half_share, n, true)})
    if (!fault.empty()) return fault;
  if (params.levels < 0 || params.levels > kMaxLevels)
    return "denoise: expected levels in 0.." + std::to_string(kMaxLevels) + ", found " +
           std::to_string(params.levels);
  if (!(params.colour_sigma > 0.0f) || !std::isfinite(params.colour_sigma))
    return "denoise: expected a positive colour_sigma";
  if (params.normal_power < 0 || params.normal_power > kMaxNormalPower)
    return "denoise: expected normal_power in 0.." + std::to_string(kMaxNormalPower) + ", found " +
           std::to_string(params.normal_power);
  if (!(params.depth_sigma >= 0.0f) || !std::isfinite(params.depth_sigma))
    return "denoise: expected a depth_sigma of 0 or more";
  if (!(params.depth_epsilon > 0.0f) || !std::isfinite(params.depth_epsilon))
    return "denoise: expected a positive depth_epsilon";
  if (!(params.albedo_sigma >= 0.0f) || !std::isfinite(params.albedo_sigma))
    return "denoise: expected an albedo_sigma of 0 or more";
  if (!(params.min_purity >= 0.0f && params.min_purity <= 1.0f)) return "denoise: expected a min_purity in 0..1";
  if (in.half_a.empty() != in.half_b.empty() || in.half_a.empty() != in.half_share.empty())
    return "denoise: expected half_a, half_b and half_share together, or none of them";
  if (params.select_radius < 0 || params.select_radius > kMaxSelectRadius)
    return "denoise: expected select_radius in 0.." + std::to_string(kMaxSelectRadius) + ", found " +
           std::to_string(params.select_radius);
  if (!(params.base_samples >= 0.0f) || !std::isfinite(params.base_samples))
    return "denoise: expected a base_samples of 0 or more";
  return "";
}

DenoiseBuffers::DenoiseBuffers() = default;
DenoiseBuffers::~DenoiseBuffers() = default;
DenoiseBuffers::DenoiseBuffers(DenoiseBuffers&&) noexcept = default;
DenoiseBuffers& DenoiseBuffers::operator=(DenoiseBuffers&&) noexcept = default;

namespace {

// Level `level` of the filter for `images` images at once, src[k] into dst[k].
void filter_level(const Guides& g, int images, const Planes* const* src, Planes* const* dst, int w, int h, int level,
                  const DenoiseParams& params) {
  LevelArgs args{&g,
                 images,
                 {},
                 {},
                 w,
                 h,
                 1 << level,
                 params.colour_sigma,
                 params.depth_sigma,
                 params.depth_epsilon,
                 params.albedo_sigma > 0.0f ? 1.0f / params.albedo_sigma : 0.0f,
                 params.normal_power,
                 kExpCap};
  for (int k = 0; k < images; ++k) {
    args.src[k] = src[k];
    args.dst[k] = dst[k];
  }
  scene::parallel_for(tbb::blocked_range<int>(0, h),
                      [&](const tbb::blocked_range<int>& rows) { filter_rows(args, rows.begin(), rows.end()); });
}

// A half's first level: its colour over the divisor, its variance that of
// the whole over the half's share of the samples.
void half_level0(const DenoiseInput& in, const Guides& g, std::span<const glm::vec3> half, bool first, Planes& out) {
  const size_t n = half.size();
  out.resize(n);
  scene::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const glm::vec3 a = divisor(in, i);
      out.r[i] = half[i].r / a.r;
      out.g[i] = half[i].g / a.g;
      out.b[i] = half[i].b / a.b;
      const float la = kLumR * a.r + kLumG * a.g + kLumB * a.b;
      const float share = first ? in.half_share[i] : 1.0f - in.half_share[i];
      out.var[i] = g.key[i] == kEmptyKey || !(share > 0.0f) ? 0.0f
                                                            : std::max(in.variance[i], 0.0f) / (share * la * la);
    }
  });
}

// Adds to `err` each pixel's squared error of one half filtered (`f`)
// against the other half as it came (`other`), in colour (times the
// divisor), over RGB.
void add_cross_error(const DenoiseInput& in, const Planes& f, std::span<const glm::vec3> other,
                     std::vector<float>& err) {
  const size_t n = other.size();
  scene::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const glm::vec3 a = divisor(in, i);
      const float dr = f.r[i] * a.r - other[i].r, dg = f.g[i] * a.g - other[i].g, db = f.b[i] * a.b - other[i].b;
      err[i] += dr * dr + dg * dg + db * db;
    }
  });
}

// A box mean of radius `radius` over the pixels of the same key, by rows
// then columns (through `tmp`).
void key_box(const Guides& g, int w, int h, int radius, std::vector<float>& plane, std::vector<float>& tmp) {
  tmp.resize(plane.size());
  const float* key = g.key.data();
  // One direction's mean of `from` into `to`: along rows, or down columns.
  auto pass = [&](const std::vector<float>& from, std::vector<float>& to, bool along_rows) {
    scene::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
      for (int y = rows.begin(); y != rows.end(); ++y)
        for (int x = 0; x < w; ++x) {
          const size_t p = size_t(y) * size_t(w) + size_t(x);
          const int at = along_rows ? x : y, size = along_rows ? w : h;
          const size_t stride = along_rows ? 1 : size_t(w);
          float sum = 0, count = 0;
          for (int d = std::max(at - radius, 0) - at; d <= std::min(at + radius, size - 1) - at; ++d) {
            const size_t q = p + size_t(ptrdiff_t(d) * ptrdiff_t(stride));
            if (key[q] != key[p]) continue;
            sum += from[q];
            count += 1;
          }
          to[p] = sum / count;
        }
    });
  };
  pass(plane, tmp, true);
  pass(tmp, plane, false);
}

}  // namespace

bool denoise(const DenoiseInput& in, const DenoiseParams& params, std::vector<glm::vec4>& out, std::string& error,
             DenoiseBuffers& buffers) {
  error = denoise_error(in, params);
  if (!error.empty()) return false;
  const int w = in.width, h = in.height;
  const size_t n = size_t(w) * size_t(h);
  if (!buffers.work_) buffers.work_ = std::make_unique<DenoiseBuffers::Work>();
  DenoiseBuffers::Work& work = *buffers.work_;
  make_guides(in, params, work.guides, work.ping);
  work.pong.resize(n);
  const bool select = params.select_radius > 0 && !in.half_a.empty();
  // Choosing each pixel's level: the two halves are filtered beside the
  // frame, level by level under the same guides' weights; each half's
  // error at each level is taken against the other half as it came
  // (independent samples), smoothed, and each pixel keeps the frame's
  // colour at the level of least error.
  std::vector<float>& err = work.err;
  std::vector<float>& least = work.least;
  Planes& chosen = work.chosen;
  Planes* fa = &work.fa;
  Planes* fb = &work.fb;
  Planes* ta = &work.ta;
  Planes* tb = &work.tb;
  auto level_error = [&](const Planes& a, const Planes& b) {
    err.assign(n, 0.0f);
    add_cross_error(in, a, in.half_b, err);
    add_cross_error(in, b, in.half_a, err);
    key_box(work.guides, w, h, params.select_radius, err, work.tmp);
  };
  if (select) {
    half_level0(in, work.guides, in.half_a, true, *fa);
    half_level0(in, work.guides, in.half_b, false, *fb);
    ta->resize(n);
    tb->resize(n);
    level_error(*fa, *fb);
    least = err;
    chosen = work.ping;
  }
  for (int level = 0; level < params.levels; ++level) {
    const Planes* src[kMaxImages] = {&work.ping, fa, fb};
    Planes* dst[kMaxImages] = {&work.pong, ta, tb};
    filter_level(work.guides, select ? 3 : 1, src, dst, w, h, level, params);
    std::swap(work.ping, work.pong);
    if (!select) continue;
    std::swap(fa, ta);
    std::swap(fb, tb);
    level_error(*fa, *fb);
    for (size_t i = 0; i < n; ++i) {
      if (!(err[i] < least[i])) continue;
      least[i] = err[i];
      chosen.r[i] = work.ping.r[i];
      chosen.g[i] = work.ping.g[i];
      chosen.b[i] = work.ping.b[i];
    }
  }
  out.resize(n);
  const Planes& last = select ? chosen : work.ping;
  const std::vector<float>& key = work.guides.key;
  scene::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const glm::vec4 c = in.rgba[i];
      const glm::vec3 a = divisor(in, i);
      const bool refined = params.base_samples > 0.0f && !in.samples.empty() && in.samples[i] > params.base_samples;
      if (key[i] == kEmptyKey || refined) {
        out[i] = c;
        continue;
      }
      out[i] = glm::vec4(last.r[i] * a.r, last.g[i] * a.g, last.b[i] * a.b, c.a);
    }
  });
  return true;
}

bool denoise(const DenoiseInput& in, const DenoiseParams& params, std::vector<glm::vec4>& out, std::string& error) {
  DenoiseBuffers buffers;
  return denoise(in, params, out, error, buffers);
}

float variance_of_mean(double sum, double sum_sq, double n) {
  if (!(n > 1.0)) return 0.0f;  // one sample (or none) has no spread
  const double mean = sum / n;
  const double v = (sum_sq / n - mean * mean) / std::max(n - 1.0, 1.0);
  return v > 0.0 ? float(v) : 0.0f;
}

void variance_of_mean(std::span<const float> sum, std::span<const float> sum_sq, std::span<const float> n,
                      std::span<float> out) {
  const size_t count = std::min({sum.size(), sum_sq.size(), n.size(), out.size()});
  for (size_t i = 0; i < count; ++i) out[i] = variance_of_mean(sum[i], sum_sq[i], n[i]);
}

DenoiseParams render_denoise_params() {
  DenoiseParams p;
  p.levels = 4;
  p.select_radius = 3;
  return p;
}

DenoiseParams view_denoise_params() {
  DenoiseParams p;
  p.levels = 4;
  p.colour_sigma = 2.0f;
  return p;
}

void film_variance(const Film& film, std::vector<float>& out) {
  const size_t n = film.rgba.size();
  out.resize(n);
  if (film.lum_sq.size() != n || film.samples.size() != n) {
    std::fill(out.begin(), out.end(), 0.0f);
    return;
  }
  const bool halves = film.rgb_half.size() == n && film.half_count > 0;
  scene::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const double count = film.samples[i];
      const double total = double(luminance(film.rgba[i])) * count;
      // The samples' spread over their count where the halves are not kept
      // (adaptive sampling, the view's passes).
      const float iid = variance_of_mean(total, double(film.lum_sq[i]) * count, count);
      if (!halves || count <= film.half_count) {
        out[i] = iid;
        continue;
      }
      // Means a of the first h samples and b of the other n - h: with
      // var(a) = s²/h and var(b) = s²/(n-h) for the same spread s², the
      // mean's variance s²/n is E[(a-b)²]·h(n-h)/n².
      const double first = luminance(glm::vec4(film.rgb_half[i], 0.0f));
      const double h = film.half_count, a = first / h, b = (total - first) / (count - h);
      out[i] = float((a - b) * (a - b) * h * (count - h) / (count * count));
    }
  });
}

void film_purity(const Film& film, std::vector<float>& out) {
  const size_t n = film.rgba.size();
  out.assign(n, 1.0f);
  const std::vector<CryptoRank>& ranks = film.crypto[0];
  if (ranks.size() != n * kCryptoRanks) return;
  scene::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const CryptoRank* p = &ranks[i * kCryptoRanks];
      float covered = 0;
      for (int k = 0; k < kCryptoRanks; ++k) covered += p[k].coverage;
      // Ranks are sorted by coverage: the first is the most frequent surface.
      // Past kCryptoRanks surfaces a pixel is mixed whatever the rest.
      out[i] = std::max(p[0].coverage, 1.0f - covered);
    }
  });
  // A pixel beside a mixed one counts as mixed too: it holds one surface,
  // but where the shading changes fastest (contact shadows, the far side
  // of a silhouette), and its centre ray's guides cannot show that
  // (dragon.skel at 16 spp: the error within two pixels of a joint's edge
  // 0.0191 without this, 0.0167 with it).
  const std::vector<float> own = out;
  const int w = film.width, h = film.height;
  scene::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y)
      for (int x = 0; x < w; ++x) {
        float m = own[size_t(y) * size_t(w) + size_t(x)];
        for (int ny = std::max(y - 1, 0); ny <= std::min(y + 1, h - 1); ++ny)
          for (int nx = std::max(x - 1, 0); nx <= std::min(x + 1, w - 1); ++nx)
            m = std::min(m, own[size_t(ny) * size_t(w) + size_t(nx)]);
        out[size_t(y) * size_t(w) + size_t(x)] = m;
      }
  });
}

bool denoise_film(Film& film, const DenoiseParams& params, DenoiseBuffers& buffers, std::string& error) {
  const size_t n = film.rgba.size();
  if (!film.has_aovs() || film.albedo.size() != n)
    return error = "the film has no guides (it was rendered without AOVs)", false;
  if (film.lum_sq.size() != n || film.samples.size() != n)
    return error = "the film has no variance (it was rendered without RenderSettings::variance)", false;
  std::vector<float> variance;
  film_variance(film, variance);
  std::vector<float> purity;
  film_purity(film, purity);
  DenoiseInput in;
  in.purity = purity;
  in.width = film.width;
  in.height = film.height;
  in.rgba = film.rgba;
  in.variance = variance;
  in.albedo = film.albedo;
  in.normal = film.normal;
  in.depth = film.depth;
  in.joint_id = film.joint_id;
  // The two halves' means, where the film keeps them (not adaptive).
  std::vector<glm::vec3> half_a, half_b;
  std::vector<float> half_share;
  if (film.rgb_half.size() == n && film.half_count > 0) {
    half_a.resize(n);
    half_b.resize(n);
    half_share.resize(n);
    const float h = float(film.half_count);
    for (size_t i = 0; i < n; ++i) {
      const float count = film.samples[i];
      const bool split = count > h;  // else every sample is the first half's
      half_a[i] = film.rgb_half[i] / h;
      half_b[i] = split ? (glm::vec3(film.rgba[i]) * count - film.rgb_half[i]) / (count - h) : half_a[i];
      half_share[i] = split ? h / count : 0.5f;
    }
    in.half_a = half_a;
    in.half_b = half_b;
    in.half_share = half_share;
  }
  in.samples = film.samples;
  DenoiseParams p = params;
  if (film.base_samples > 0) p.base_samples = float(film.base_samples);
  std::vector<glm::vec4> out;
  if (!denoise(in, p, out, error, buffers)) return false;
  film.noisy = std::move(film.rgba);
  film.rgba = std::move(out);
  film.variance = std::move(variance);
  return true;
}

}  // namespace tracer
