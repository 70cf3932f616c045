// The packet ray tracer: camera rays, sun and sky light, bounces, AOVs, tiles in parallel.
#include "tracer/kernel/render.h"

#include <algorithm>
#if defined(__x86_64__)
#include <immintrin.h>
#elif defined(__SSE__)
#include <xmmintrin.h>
#endif
#include <atomic>
#include <bit>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <optional>
#include <span>

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "scene/parallel.h"
#include "tracer/kernel/sampler.h"
#include "tracer/kernel/flush_denormals.h"
#include "tracer/kernel/target_clones.h"

namespace tracer {
namespace {

constexpr int kTile = 16;     // tile edge in pixels
// Edge refinement takes the pixels within this many of a change of the
// centre ray's joint ID (Chebyshev distance): the band where the shading
// changes fastest (contact shadows, silhouettes), as the benchmarks' edge map.
constexpr int kEdgeRadius = 2;
constexpr int kPacket = kBlockLanes;  // rays per Embree packet: a 4×4 pixel block
constexpr float kPi = 3.14159265358979f;

// sin and cos of 2π·u for u in [0, 1), branch-free so lane loops vectorise
// (|error| < 1e-6): reduce to a in [-π/2, π/2], then Taylor polynomials.
inline void sincos_turns(float u, float& s, float& c) {
  float a = 2.0f * kPi * (u - 0.5f);  // in [-π, π); sin(2πu) = -sin(a), cos(2πu) = -cos(a)
  // Fold |a| > π/2 back with sin(±π - a) = sin(a), cos(±π - a) = -cos(a);
  // written as arithmetic on a 0/1 flag, which GCC vectorises where it
  // would not if-convert the equivalent selects.
  const float fold = float(std::abs(a) > 0.5f * kPi);
  const float flip = 1.0f - 2.0f * fold;
  a += fold * (std::copysign(kPi, a) - 2.0f * a);
  const float a2 = a * a;
  const float sa = a * (1.0f + a2 * (-1.0f / 6 + a2 * (1.0f / 120 + a2 * (-1.0f / 5040 + a2 * (1.0f / 362880 + a2 * (-1.0f / 39916800))))));
  const float ca = 1.0f + a2 * (-0.5f + a2 * (1.0f / 24 + a2 * (-1.0f / 720 + a2 * (1.0f / 40320 + a2 * (-1.0f / 3628800 + a2 * (1.0f / 479001600))))));
  s = -sa;
  c = -flip * ca;
}


// The ground's square, for the lane loops.
struct GroundSquare {
  float y, x, z, half;

  // 1 if the ray from p along d surely ends on the ground (it goes down
  // from above the ground and lands inside the square), else 0. The flags
  // are combined as ints, which GCC vectorises where it turns && (or a
  // product of flags) into jumps (d.y = 0 lands at NaN or infinity, never
  // inside).
  float meets(float px, float py, float pz, float dx, float dy, float dz) const {
    const float t = (py - y) / -dy;
    const float hx = px + t * dx - x, hz = pz + t * dz - z;
    return float(int(dy < 0) & int(py > y) & int(std::abs(hx) < half) & int(std::abs(hz) < half));
  }
};

// Per-render constants shared by all tiles.
struct Context {
  const SceneView* view;
  const RenderSettings* settings;
  // With RenderSettings::variance: samples below this index are the first
  // half of the range (Film::rgb_half); 0 with adaptive sampling.
  uint32_t half_end = 0;
  // RenderSettings::edge_spp where it applies (AOVs, not adaptive, the
  // whole range, a table that long); else 0.
  uint32_t edge_end = 0;
  const SobolTable* table;
  const PixelFilter* filter;
  bool unit_tent;  // the default filter: offsets by a closed form instead of the table
  // The distant lights (the sun first): direction, a basis around it, the
  // cosine of the disc's half-angle, and irradiance / (π · the light's
  // selection probability). One light is chosen per sample, by power.
  static constexpr int kMaxLights = 3;
  int light_count;
  glm::vec3 light_dir[kMaxLights], light_t[kMaxLights], light_b[kMaxLights];
  float light_cos_max[kMaxLights];
  glm::vec3 light_weight[kMaxLights];
  float light_cdf[kMaxLights];
  float eps;
  // With a ground and no bounces, sky rays that would surely end on the
  // ground are mirrored above it (see ground_twin_weight); its square.
  bool mirror_sky;
  GroundSquare ground;
  int tiles_x;
  bool ghost;  // skin drawn over the boxes: camera rays trace both, and pick one
  // Where set (an environment map, settings.env_importance): each path
  // vertex also traces a sky ray drawn from the map (make_env_rays).
  const EnvDistribution* env = nullptr;
};

// With the boxes drawn over the skin: where the skin covers a box, the
// fraction of samples that show the skin; where a box is in front, the
// fraction that show the box.
constexpr float kGhostSkinOpacity = 0.45f;
constexpr float kGhostBoxOpacity = 0.5f;

// What a camera ray hit.
enum HitKind : int { kMiss = 0, kBox = 1, kGround = 2, kSkin = 3 };

struct TileCounts {
  uint64_t camera = 0, shadow = 0, sky = 0, nonfinite = 0;
};

// Adaptive sampling: the first check after this many samples, then at every
// doubling (Sobol points are balanced at powers of two).
constexpr uint32_t kAdaptiveFirst = 16;

// The scrambles of every pixel of a tile, made once per tile, stored by
// 4×4 block (block_lane): a packet's 16 lanes read 16 neighbouring words of
// each array, so the lane loops load them as vectors.
struct TileScrambles {
  uint32_t x_mask[kDimTotal][kTile * kTile];
  uint32_t y_mask[kDimTotal][kTile * kTile];
  uint32_t offset[kDimTotal][kTile * kTile];

  Scramble at(uint32_t dim, int i) const { return {x_mask[dim][i], y_mask[dim][i], offset[dim][i]}; }
};

struct TileBounds {
  int x0, y0, x1, y1;
};

// The rays of one sample index over one 4×4 pixel block: the camera packet
// and, from its hits, the sun shadow and sky packets.
struct Packet {
  RTCRayHit16 primary;
  RTCRayHit16 boxes;  // ghost mode: the same camera rays against the boxes alone
  RTCRay16 shadow;
  RTCRay16 sky;
  // Per lane, from the camera hit (resolve_hits): what was hit, the shading
  // normal turned to face the ray, where light rays start, the albedo, the
  // joint (-1 for none) and the surfaces the light rays may hit.
  int kind[kPacket];
  float nx[kPacket], ny[kPacket], nz[kPacket];
  float ox[kPacket], oy[kPacket], oz[kPacket];
  float ar[kPacket], ag[kPacket], ab[kPacket];
  int joint[kPacket];
  int light[kPacket];  // the distant light each lane's shadow ray went to
  unsigned light_mask[kPacket];
  int valid[kPacket];
  int shadow_valid[kPacket];
  int sky_valid[kPacket];  // set exactly where the camera ray hit
  int sky_trace[kPacket];  // where a sky ray is traced: sky_valid, less lanes of sky_weight 0
  float sky_weight[kPacket];  // the sky ray's estimator weight (ground_twin_weight)
  float cos_sun[kPacket];
  // Context::env: the sky ray drawn from the map, where it is traced, its
  // estimator weight n·d / π(p_cosine + p_map), and the cosine sky ray's
  // balance-heuristic weight p_cosine / (p_cosine + p_map).
  // The map coordinates of both rays are kept for shading, which looks
  // the map up there (the cosine ray's is latlong_uv of its direction).
  RTCRay16 env;
  int env_trace[kPacket];
  float env_weight[kPacket];
  float sky_mis[kPacket];
  float sky_u[kPacket], sky_v[kPacket], env_u[kPacket], env_v[kPacket];
  // Which pixels the lanes are: one 4×4 block, the one at (bx, by), whose
  // lane k is the tile slot slot[0] + k (set_block); or, with adaptive
  // sampling, the first `lanes` of up to 16 unconverged pixels of the tile
  // packed together, the rest copies of the last, never traced
  // (set_compact). Per lane its tile slot (block_lane) and pixel.
  int bx, by;
  bool compact;
  int lanes;
  int slot[kPacket];
  int px[kPacket], py[kPacket];
  uint32_t sample;
};

// Where a tile keeps what belongs to lane k of the block at (bx, by)
// (TileScrambles, TileAccum): blocks in row order, 16 lanes each, so a
// packet's lanes are 16 neighbouring words that lane loops load and store
// as vectors.
inline int block_lane(const TileBounds& b, int bx, int by, int k) {
  return (((by - b.y0) >> 2) * (kTile >> 2) + ((bx - b.x0) >> 2)) * kPacket + k;
}

// The same slot for the pixel (x, y) of the tile: its block's lane.
inline int pixel_slot(const TileBounds& b, int x, int y) {
  const int dx = (x - b.x0) & 3, dy = (y - b.y0) & 3;
  return block_lane(b, x - dx, y - dy, (dy << 2) | dx);
}

// Makes `pk` the 4×4 block at (bx, by) (see Packet).
void set_block(const TileBounds& b, int bx, int by, Packet& pk) {
  pk.bx = bx;
  pk.by = by;
  pk.compact = false;
  pk.lanes = kPacket;
  const int first = block_lane(b, bx, by, 0);
  for (int k = 0; k < kPacket; ++k) {
    pk.slot[k] = first + k;
    pk.px[k] = bx + (k & 3);
    pk.py[k] = by + (k >> 2);
  }
}

// Makes `pk` the `count` (1..16) unconverged pixels whose tile slots are
// `slot` and pixels (x[i], y[i]) (see Packet).
void set_compact(const int* slot, const int* x, const int* y, int count, Packet& pk) {
  pk.bx = x[0] & ~3;
  pk.by = y[0] & ~3;
  pk.compact = true;
  pk.lanes = count;
  for (int k = 0; k < kPacket; ++k) {
    const int i = std::min(k, count - 1);
    pk.slot[k] = slot[i];
    pk.px[k] = x[i];
    pk.py[k] = y[i];
  }
}

// The 2-D samples of dimension `dim` for the 16 lanes of `pk`, its sample
// (lanes outside the image get numbers, unused): the same numbers as
// sample_2d, for all lanes at once (sample_block). A block's scrambles are
// 16 neighbouring words; a compact packet's are gathered first.
void sample_lanes(const Context& c, const TileScrambles& ts, uint32_t dim, const Packet& pk, float* u, float* v) {
  if (!pk.compact) {
    const int first = pk.slot[0];
    sample_block(*c.table, pk.sample, &ts.offset[dim][first], &ts.x_mask[dim][first], &ts.y_mask[dim][first], u, v);
    return;
  }
  uint32_t offset[kPacket], x_mask[kPacket], y_mask[kPacket];
  for (int k = 0; k < kPacket; ++k) {
    offset[k] = ts.offset[dim][pk.slot[k]];
    x_mask[k] = ts.x_mask[dim][pk.slot[k]];
    y_mask[k] = ts.y_mask[dim][pk.slot[k]];
  }
  sample_block(*c.table, pk.sample, offset, x_mask, y_mask, u, v);
}

// Camera rays of sample `s` through the pixels of `pk` (set_block,
// set_compact). The lane loops are kept free of calls and branches so the
// compiler vectorises them. With `centre`, every ray goes through its
// pixel's centre (the data layers' ray).
SKELRAY_TARGET_CLONES("arch=x86-64-v4", "avx2", "default")
void make_camera_rays(const Context& c, const TileBounds& b, const TileScrambles& ts, uint32_t s, Packet& pk,
                      TileCounts& n, bool centre = false, const uint8_t* done = nullptr) {
  const scene::CameraFrame& cam = c.view->camera;
  pk.sample = s;
  float ux[kPacket], uy[kPacket], ut[kPacket];
  const bool motion = c.view->scene->time_steps > 1;
  for (int k = 0; k < kPacket; ++k) {
    const int x = pk.px[k], y = pk.py[k];
    const bool inside = k < pk.lanes && x < b.x1 && y < b.y1 && !(done && done[pk.slot[k]]);
    pk.valid[k] = inside ? -1 : 0;
    pk.shadow_valid[k] = pk.sky_valid[k] = 0;
    n.camera += inside;
  }
  if (centre) {
    std::fill(ux, ux + kPacket, 0.5f);  // tent offset 0
    std::fill(uy, uy + kPacket, 0.5f);
  } else {
    sample_lanes(c, ts, kDimPixel, pk, ux, uy);
  }
  // Motion blur: each camera ray (and the light rays it spawns) at one
  // time in the shutter, stratified like the other dimensions; the data
  // layers show mid-shutter.
  if (!motion) {
    std::fill(ut, ut + kPacket, 0.0f);
  } else if (centre) {
    for (int k = 0; k < kPacket; ++k) ut[k] = pk.valid[k] ? 0.5f : 0.0f;
  } else {
    float unused[kPacket];
    sample_lanes(c, ts, kDimTime, pk, ut, unused);
    for (int k = 0; k < kPacket; ++k) ut[k] = pk.valid[k] ? ut[k] : 0.0f;
  }
  const float sx_scale = 2.0f / float(cam.width) * cam.tan_half_fov_y * cam.aspect;
  const float sy_scale = 2.0f / float(cam.height) * cam.tan_half_fov_y;
  RTCRay16& r = pk.primary.ray;
  float off_x[kPacket], off_y[kPacket];
  if (c.unit_tent) {
    for (int k = 0; k < kPacket; ++k) {
      // Tent filter offsets (see tent_offset), written branch-free.
      const float tx = std::min(ux[k], 1.0f - ux[k]), ty = std::min(uy[k], 1.0f - uy[k]);
      off_x[k] = (1.0f - std::sqrt(2.0f * tx)) * (ux[k] < 0.5f ? -1.0f : 1.0f);
      off_y[k] = (1.0f - std::sqrt(2.0f * ty)) * (uy[k] < 0.5f ? -1.0f : 1.0f);
    }
  } else {
    for (int k = 0; k < kPacket; ++k) {
      off_x[k] = centre ? 0.0f : c.filter->offset(ux[k]);
      off_y[k] = centre ? 0.0f : c.filter->offset(uy[k]);
    }
  }
  for (int k = 0; k < kPacket; ++k) {
    const float dx = off_x[k], dy = off_y[k];
    const float fx = float(pk.px[k]) + 0.5f + dx, fy = float(pk.py[k]) + 0.5f + dy;
    const float sx = fx * sx_scale - cam.tan_half_fov_y * cam.aspect;
    const float sy = cam.tan_half_fov_y - fy * sy_scale;
    float dxw = cam.forward.x + sx * cam.right.x + sy * cam.up.x;
    float dyw = cam.forward.y + sx * cam.right.y + sy * cam.up.y;
    float dzw = cam.forward.z + sx * cam.right.z + sy * cam.up.z;
    const float inv = 1.0f / std::sqrt(dxw * dxw + dyw * dyw + dzw * dzw);
    r.org_x[k] = cam.origin.x;
    r.org_y[k] = cam.origin.y;
    r.org_z[k] = cam.origin.z;
    r.dir_x[k] = dxw * inv;
    r.dir_y[k] = dyw * inv;
    r.dir_z[k] = dzw * inv;
    r.tnear[k] = 0.0f;
    r.tfar[k] = pk.valid[k] ? INFINITY : -1.0f;
    r.time[k] = ut[k];
    r.mask[k] = c.ghost ? (scene::kMaskSkin | scene::kMaskGround) : scene::kMaskAll;
    r.id[k] = unsigned(k);
    r.flags[k] = 0;
    pk.primary.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    pk.primary.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
  if (c.ghost) {
    pk.boxes = pk.primary;
    for (int k = 0; k < kPacket; ++k) pk.boxes.ray.mask[k] = scene::kMaskBoxes;
  }
}

// Ghost mode: per lane, keeps the skin's (or ground's) hit or takes the
// box's. Boxes are a translucent overlay: one in front of whatever else
// the ray meets shows in kGhostBoxOpacity of the samples, one inside the
// skin in 1 - kGhostSkinOpacity of them. With `centre` (the data layers)
// boxes are never taken: the layers describe the character.
void pick_layers(const TileScrambles& ts, Packet& pk, const SobolTable& table, bool centre) {
  RTCHit16& h = pk.primary.hit;
  const RTCHit16& bh = pk.boxes.hit;
  for (int k = 0; k < kPacket; ++k) {
    if (centre || !pk.valid[k] || bh.geomID[k] == RTC_INVALID_GEOMETRY_ID) continue;
    const bool nearer = h.geomID[k] == RTC_INVALID_GEOMETRY_ID || pk.boxes.ray.tfar[k] < pk.primary.ray.tfar[k];
    if (!nearer && pk.kind[k] != kSkin) continue;  // a box under the ground
    const float u = sample_2d(table, ts.at(kDimLayer, pk.slot[k]), pk.sample).x;
    const bool take = nearer ? u < kGhostBoxOpacity : u >= kGhostSkinOpacity;
    if (!take) continue;
    pk.primary.ray.tfar[k] = pk.boxes.ray.tfar[k];
    h.Ng_x[k] = bh.Ng_x[k];
    h.Ng_y[k] = bh.Ng_y[k];
    h.Ng_z[k] = bh.Ng_z[k];
    h.u[k] = bh.u[k];
    h.v[k] = bh.v[k];
    h.primID[k] = bh.primID[k];
    h.geomID[k] = bh.geomID[k];
    h.instID[0][k] = bh.instID[0][k];
    pk.kind[k] = kBox;
  }
}

// Interprets the camera hits of a traced packet (see Packet). Boxes and the
// ground have flat normals from tables; the skin's shading normal is its
// vertex normals interpolated, and its light rays start from the
// shading-normal-curved surface (Hanika 2021, "Hacking the shadow
// terminator") so that smooth shading shows no faceted shadow line.
SKELRAY_TARGET_CLONES("arch=x86-64-v4", "avx2", "default")
void resolve_hits(const Context& c, const TileScrambles& ts, Packet& pk, bool centre,
                  bool bounce = false) {
  const SceneView& view = *c.view;
  const scene::SkeletonScene& sc = *view.scene;
  const unsigned skin_id = sc.skin_geom_id();
  RTCHit16& h = pk.primary.hit;
  for (int k = 0; k < kPacket; ++k) {
    const unsigned geom = h.geomID[k], inst = h.instID[0][k];
    pk.kind[k] = !pk.valid[k] || geom == RTC_INVALID_GEOMETRY_ID ? kMiss
                 : inst != RTC_INVALID_GEOMETRY_ID                ? kBox
                 : geom == skin_id && sc.skin                     ? kSkin
                                                                  : kGround;
  }
  if (c.ghost && !bounce) pick_layers(ts, pk, *c.table, centre);  // bounce rays see the character only
  bool any_skin = false;
  for (int k = 0; k < kPacket; ++k) {  // gathers by kind
    glm::vec3 n(0, 1, 0), a(view.ground_albedo);
    int joint = -1;
    const unsigned inst = h.instID[0][k];
    if (pk.kind[k] == kBox) {
      n = sc.joint_normal(inst, h.primID[k]);
      joint = int(sc.joint_of(inst));  // a bone is one of its joint's pieces
      a = view.joint_albedo[size_t(joint)];
    }
    any_skin |= pk.kind[k] == kSkin;
    pk.nx[k] = n.x;
    pk.ny[k] = n.y;
    pk.nz[k] = n.z;
    pk.ar[k] = a.r;
    pk.ag[k] = a.g;
    pk.ab[k] = a.b;
    pk.joint[k] = joint;
    pk.light_mask[k] = !c.ghost ? scene::kMaskAll
                       : pk.kind[k] == kBox ? (scene::kMaskBoxes | scene::kMaskGround)
                                            : (scene::kMaskSkin | scene::kMaskGround);
  }
  const RTCRay16& r = pk.primary.ray;
  for (int k = 0; k < kPacket; ++k) {
    // Face the ray: flat boxes and the ground are two-sided.
    const float facing = (pk.nx[k] * r.dir_x[k] + pk.ny[k] * r.dir_y[k] + pk.nz[k] * r.dir_z[k]) > 0 ? -1.0f : 1.0f;
    pk.nx[k] *= facing;
    pk.ny[k] *= facing;
    pk.nz[k] *= facing;
    const float tfar = r.tfar[k];  // loaded unconditionally, so the select below needs no branch
    const float t = pk.kind[k] != kMiss ? tfar : 0.0f;
    pk.ox[k] = r.org_x[k] + r.dir_x[k] * t + pk.nx[k] * c.eps;
    pk.oy[k] = r.org_y[k] + r.dir_y[k] * t + pk.ny[k] * c.eps;
    pk.oz[k] = r.org_z[k] + r.dir_z[k] * t + pk.nz[k] * c.eps;
  }
  if (!any_skin) return;
  const scene::SkinSurface& skin = *sc.skin;
  for (int k = 0; k < kPacket; ++k) {
    if (pk.kind[k] != kSkin) continue;
    const glm::vec3 d(r.dir_x[k], r.dir_y[k], r.dir_z[k]);
    const float u = h.u[k], v = h.v[k];
    glm::vec3 p[3], vn[3];
    skin.triangle_at(h.primID[k], r.time[k], p, vn);
    glm::vec3 ns = vn[0] * (1.0f - u - v) + vn[1] * u + vn[2] * v;
    const float ns_len = glm::length(ns);
    // The file's vertex normals say which side is out, never the winding:
    // the face normal is turned to agree with them (exactly negated if the
    // triangle is wound the other way), and only then both face the ray.
    glm::vec3 ng(h.Ng_x[k], h.Ng_y[k], h.Ng_z[k]);
    const float len = glm::length(ng);
    ng = len > 0 ? ng / len : -d;
    if (ns_len > 1e-12f && glm::dot(ng, ns) < 0) ng = -ng;
    const float facing = glm::dot(ng, d) > 0 ? -1.0f : 1.0f;
    ng *= facing;
    ns = ns_len > 1e-12f ? ns * (facing / ns_len) : ng;
    // The hit point pushed out to the surface the vertex normals describe:
    // P' = P - sum_i b_i min(0, (P - p_i)·n_i) n_i.
    const glm::vec3 hit = glm::vec3(r.org_x[k], r.org_y[k], r.org_z[k]) + d * r.tfar[k];
    const float bary[3] = {1.0f - u - v, u, v};
    glm::vec3 lifted = hit;
    for (int i = 0; i < 3; ++i) {
      const glm::vec3 ni = vn[i] * facing;
      lifted -= bary[i] * std::min(0.0f, glm::dot(hit - p[i], ni)) * ni;
    }
    const glm::vec3 o = lifted + ng * c.eps;
    pk.nx[k] = ns.x;
    pk.ny[k] = ns.y;
    pk.nz[k] = ns.z;
    pk.ox[k] = o.x;
    pk.oy[k] = o.y;
    pk.oz[k] = o.z;
    const glm::vec3 a = view.skin_texture ? view.skin_texture->sample(skin.texcoord_at(h.primID[k], u, v))
                                          : view.skin_albedo;
    pk.ar[k] = a.r;
    pk.ag[k] = a.g;
    pk.ab[k] = a.b;
    // Only the data layers and Cryptomatte need the joint.
    pk.joint[k] = c.settings->aovs ? skin.dominant_joint(h.primID[k], u, v).joint : -1;
  }
}


// Sky rays (no bounces) only test visibility, and the ground hides every
// direction that meets it, so a cosine-sampled direction that would meet the
// ground is mirrored in the horizontal plane instead of traced into it. The
// mirrored direction d can then have been drawn two ways, as itself and as
// its mirror image m (when m meets the ground), so its density is
// (n.d + n.m)/pi and the estimator's weight is n.d / (n.d + n.m) in place
// of 1 (0 where d is behind the surface). The expectation is unchanged (the
// square's edge is honoured: a ray that passes it is traced as before), and
// an open vertical face, whose lower half-sky is all ground, gets weight 1/2
// on every sample instead of 1 on half of them: no noise. Returns the
// weight and mirrors dy in place.
inline float ground_twin_weight(const GroundSquare& g, float nx, float ny, float nz, float px, float py, float pz,
                                float dx, float& dy, float dz) {
  const float d_y = dy * (1.0f - 2.0f * g.meets(px, py, pz, dx, dy, dz));  // exact: dy or -dy
  const float cos_d = std::max(0.0f, nx * dx + ny * d_y + nz * dz);
  const float cos_m = std::max(0.0f, nx * dx - ny * d_y + nz * dz);
  const float sum = cos_d + cos_m;
  const float twin = g.meets(px, py, pz, dx, -d_y, dz);
  // Divided unconditionally, so the loop has no branch: a sum below
  // FLT_MIN is 0 under denormals-are-zero, and then so is cos_d.
  const float shared = cos_d / std::max(sum, FLT_MIN);
  dy = d_y;
  return shared * twin + (1.0f - twin);  // exact: shared or 1
}

// Shadow and sky rays from the camera packet's hits (after resolve_hits).
// `depth` is the path vertex (0: the camera ray's hit), which picks the sample dimensions.
SKELRAY_TARGET_CLONES("arch=x86-64-v4", "avx2", "default")
void make_light_rays(const Context& c, const TileScrambles& ts, Packet& pk, TileCounts& n,
                     int depth = 0) {
  float sun_u[kPacket], sun_v[kPacket], sky_u[kPacket], sky_v[kPacket];
  int hit[kPacket];
  for (int k = 0; k < kPacket; ++k) hit[k] = pk.kind[k] != kMiss;
  sample_lanes(c, ts, light_dim(depth, 0), pk, sun_u, sun_v);
  sample_lanes(c, ts, light_dim(depth, 1), pk, sky_u, sky_v);
  // Which light each lane samples (with several), and that light's frame.
  float ldx[kPacket], ldy[kPacket], ldz[kPacket], ltx[kPacket], lty[kPacket], ltz[kPacket], lbx[kPacket],
      lby[kPacket], lbz[kPacket], lcos[kPacket];
  if (c.light_count == 1) {  // the usual case: one light, broadcast
    for (int k = 0; k < kPacket; ++k) {
      pk.light[k] = 0;
      ldx[k] = c.light_dir[0].x, ldy[k] = c.light_dir[0].y, ldz[k] = c.light_dir[0].z;
      ltx[k] = c.light_t[0].x, lty[k] = c.light_t[0].y, ltz[k] = c.light_t[0].z;
      lbx[k] = c.light_b[0].x, lby[k] = c.light_b[0].y, lbz[k] = c.light_b[0].z;
      lcos[k] = c.light_cos_max[0];
    }
  }
  for (int k = 0; k < kPacket && c.light_count > 1; ++k) {
    int li = 0;
    if (hit[k]) {
      const glm::vec2 uv = sample_2d(*c.table, ts.at(light_dim(depth, 2), pk.slot[k]), pk.sample);
      const float u = depth == 0 ? uv.y : uv.x;
      while (li + 1 < c.light_count && u >= c.light_cdf[li]) ++li;
    }
    pk.light[k] = li;
    ldx[k] = c.light_dir[li].x, ldy[k] = c.light_dir[li].y, ldz[k] = c.light_dir[li].z;
    ltx[k] = c.light_t[li].x, lty[k] = c.light_t[li].y, ltz[k] = c.light_t[li].z;
    lbx[k] = c.light_b[li].x, lby[k] = c.light_b[li].y, lbz[k] = c.light_b[li].z;
    lcos[k] = c.light_cos_max[li];
  }
  for (int k = 0; k < kPacket; ++k) {
    const float ax = pk.nx[k], ay = pk.ny[k], az = pk.nz[k];
    const float px = pk.ox[k], py = pk.oy[k], pz = pk.oz[k];

    // Sun (or the chosen light): uniform in the cone of its disc.
    float sp, cp;
    sincos_turns(sun_v[k], sp, cp);
    const float cos_t = 1.0f - sun_u[k] * (1.0f - lcos[k]);
    const float sin_t = std::sqrt(std::max(0.0f, 1.0f - cos_t * cos_t));
    const float lx = ltx[k] * (sin_t * cp) + lbx[k] * (sin_t * sp) + ldx[k] * cos_t;
    const float ly = lty[k] * (sin_t * cp) + lby[k] * (sin_t * sp) + ldy[k] * cos_t;
    const float lz = ltz[k] * (sin_t * cp) + lbz[k] * (sin_t * sp) + ldz[k] * cos_t;
    pk.cos_sun[k] = ax * lx + ay * ly + az * lz;
    pk.shadow_valid[k] = -int((hit[k] != 0) & (pk.cos_sun[k] > 0));  // no &&: keeps the loop branch-free
    pk.shadow.org_x[k] = px;
    pk.shadow.org_y[k] = py;
    pk.shadow.org_z[k] = pz;
    pk.shadow.dir_x[k] = lx;
    pk.shadow.dir_y[k] = ly;
    pk.shadow.dir_z[k] = lz;

    // Sky: cosine-weighted about the normal, in the basis of Duff et al. 2017.
    float ss, cs;
    sincos_turns(sky_v[k], ss, cs);
    const float rr = std::sqrt(sky_u[k]), z = std::sqrt(std::max(0.0f, 1.0f - sky_u[k]));
    const float sg = az >= 0 ? 1.0f : -1.0f;
    const float aa = -1.0f / (sg + az);
    const float bb = ax * ay * aa;
    const float tx = 1.0f + sg * ax * ax * aa, ty = sg * bb, tz = -sg * ax;
    const float bx = bb, by = sg + ay * ay * aa, bz = -ay;
    pk.sky_valid[k] = hit[k] ? -1 : 0;
    pk.sky.org_x[k] = px;
    pk.sky.org_y[k] = py;
    pk.sky.org_z[k] = pz;
    pk.sky.dir_x[k] = tx * (rr * cs) + bx * (rr * ss) + ax * z;
    pk.sky.dir_y[k] = ty * (rr * cs) + by * (rr * ss) + ay * z;
    pk.sky.dir_z[k] = tz * (rr * cs) + bz * (rr * ss) + az * z;
    pk.sky_weight[k] = 1.0f;
  }
  if (depth == 0 && c.mirror_sky) {
    const GroundSquare g = c.ground;
    for (int k = 0; k < kPacket; ++k)
      pk.sky_weight[k] = ground_twin_weight(g, pk.nx[k], pk.ny[k], pk.nz[k], pk.ox[k], pk.oy[k], pk.oz[k],
                                            pk.sky.dir_x[k], pk.sky.dir_y[k], pk.sky.dir_z[k]);
  }
  for (int k = 0; k < kPacket; ++k) pk.sky_trace[k] = (pk.sky_weight[k] > 0) ? pk.sky_valid[k] : 0;
  for (RTCRay16* ray : {&pk.shadow, &pk.sky}) {
    for (int k = 0; k < kPacket; ++k) {
      ray->tnear[k] = 0.0f;
      ray->tfar[k] = INFINITY;
      ray->time[k] = pk.primary.ray.time[k];
      ray->mask[k] = pk.light_mask[k];
      ray->id[k] = unsigned(k);
      ray->flags[k] = 0;
    }
  }
  if (c.view->normals_only) return;  // made for the lanes' flags, never traced
  for (int k = 0; k < kPacket; ++k) {
    n.shadow += pk.shadow_valid[k] != 0;
    n.sky += pk.sky_trace[k] != 0;
  }
}

// π times the density with which make_light_rays draws the sky direction
// (dx, dy, dz) at a hit (normal n, light rays from p): n·d where that is
// positive, and, with mirror_sky, 0 where d surely meets the ground and
// n·d plus n·m where its mirror image m does (m is drawn and mirrored onto
// d: ground_twin_weight).
float cosine_density(const Context& c, float nx, float ny, float nz, float px, float py, float pz, float dx, float dy,
                     float dz) {
  const float cos_d = std::max(0.0f, nx * dx + ny * dy + nz * dz);
  if (!c.mirror_sky) return cos_d;
  if (c.ground.meets(px, py, pz, dx, dy, dz) != 0.0f) return 0.0f;
  const float cos_m = std::max(0.0f, nx * dx - ny * dy + nz * dz);
  return cos_d + c.ground.meets(px, py, pz, dx, -dy, dz) * cos_m;
}

// The environment map's sky rays (Context::env; after make_light_rays) at
// path vertex `depth`: one direction per hit drawn from the map's light,
// and both it and the cosine sky ray (with bounces: the ray followed,
// where it escapes) weighed by the balance heuristic (Veach 1995), so that a
// small bright sun, which the cosine rays rarely find, costs little noise
// and the broad sky keeps the cosine rays' low noise. Where the map ray
// surely meets the ground (mirror_sky) it is not traced: the ground hides
// it, and the cosine strategy, which never draws such a direction, needs
// no weight there. Scalar: the map's tables are looked up per lane.
void make_env_rays(const Context& c, const TileScrambles& ts, Packet& pk, TileCounts& n, int depth = 0) {
  const EnvDistribution& env = *c.env;
  float eu[kPacket], ev[kPacket];
  sample_lanes(c, ts, env_dim(depth), pk, eu, ev);
  for (int k = 0; k < kPacket; ++k) {
    const float nx = pk.nx[k], ny = pk.ny[k], nz = pk.nz[k];
    const float px = pk.ox[k], py = pk.oy[k], pz = pk.oz[k];
    pk.sky_mis[k] = 1.0f;
    pk.env_weight[k] = 0.0f;
    pk.env_trace[k] = 0;
    RTCRay16& r = pk.env;
    r.org_x[k] = px;
    r.org_y[k] = py;
    r.org_z[k] = pz;
    r.dir_x[k] = 0.0f;
    r.dir_y[k] = 1.0f;
    r.dir_z[k] = 0.0f;
    r.tnear[k] = 0.0f;
    r.tfar[k] = INFINITY;
    r.time[k] = pk.primary.ray.time[k];
    r.mask[k] = pk.light_mask[k];
    r.id[k] = unsigned(k);
    r.flags[k] = 0;
    if (!pk.sky_valid[k]) continue;
    if (pk.sky_trace[k]) {
      const glm::vec3 d(pk.sky.dir_x[k], pk.sky.dir_y[k], pk.sky.dir_z[k]);
      const glm::vec2 uv = latlong_uv(d);
      const float p_cos = cosine_density(c, nx, ny, nz, px, py, pz, d.x, d.y, d.z);
      const float p_map = kPi * env.pdf(d, uv);
      pk.sky_mis[k] = p_cos > 0 ? p_cos / (p_cos + p_map) : 0.0f;
      pk.sky_u[k] = uv.x;
      pk.sky_v[k] = uv.y;
    }
    const EnvSample e = env.sample({eu[k], ev[k]});
    pk.env_u[k] = e.uv.x;
    pk.env_v[k] = e.uv.y;
    const glm::vec3 d = e.direction;
    const float cos_e = nx * d.x + ny * d.y + nz * d.z;
    if (!(e.pdf > 0) || !(cos_e > 0)) continue;
    if (c.mirror_sky && c.ground.meets(px, py, pz, d.x, d.y, d.z) != 0.0f) continue;
    const float p_cos = cosine_density(c, nx, ny, nz, px, py, pz, d.x, d.y, d.z);
    pk.env_weight[k] = cos_e / (p_cos + kPi * e.pdf);
    pk.env_trace[k] = -1;
    r.dir_x[k] = d.x;
    r.dir_y[k] = d.y;
    r.dir_z[k] = d.z;
    n.sky += 1;
  }
}

// What lane k's map ray brings (Context::env): the map where the ray was
// traced and not occluded, times its weight.
glm::vec3 map_light(const Context& c, const Packet& pk, int k) {
  if (!pk.env_trace[k] || pk.env.tfar[k] < 0) return glm::vec3(0);
  return c.view->environment->sample({pk.env_u[k], pk.env_v[k]}) * (c.view->env_strength * pk.env_weight[k]);
}

// Embree contexts: camera packets coherent; occlusion packets incoherent,
// because Embree 3.13.5's rtcOccluded16 was seen never to return under the
// COHERENT flag.
struct Contexts {
  RTCIntersectContext coherent, incoherent;
  Contexts() {
    rtcInitIntersectContext(&coherent);
    coherent.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcInitIntersectContext(&incoherent);
  }
};

// The radiance the sky sends along direction (x, y, z): the environment map
// where there is one, else the uniform sky. What escaping light rays bring.
glm::vec3 sky_along(const SceneView& view, float x, float y, float z) {
  if (!view.environment) return view.lighting.sky.radiance;
  return view.environment->sample(latlong_uv(glm::vec3(x, y, z))) * view.env_strength;
}

// Up to this many distinct Cryptomatte IDs are counted per pixel; more
// (17 joints inside one pixel) are rare and lose the smallest share.
constexpr int kMaxIds = 16;

struct CryptoSlots {
  float id[kMaxIds];
  float count[kMaxIds];
  int n;
};

// A tile's sums over samples, by block_lane.
struct TileAccum {
  float beauty[4][kTile * kTile];  // RGBA, one array per channel
  uint32_t count[kTile * kTile];  // samples taken
  float lum2[kTile * kTile];      // sum of squared luminance (adaptive sampling, the film's lum_sq)
  glm::vec3 rgb_half[kTile * kTile];  // sum of colour over the first half of the samples (variance)
  uint8_t done[kTile * kTile];    // adaptive sampling: converged, or outside the image
  glm::vec3 albedo[kTile * kTile];
  float occlusion[kTile * kTile];
  float shadow[kTile * kTile];
  CryptoSlots crypto[2][kTile * kTile];
};

void add_crypto(CryptoSlots& slots, float id) {
  for (int i = 0; i < slots.n; ++i) {
    if (slots.id[i] == id) {
      slots.count[i] += 1.0f;
      return;
    }
  }
  if (slots.n < kMaxIds) {
    slots.id[slots.n] = id;
    slots.count[slots.n++] = 1.0f;
  }
}

// Adds the shaded samples of a traced packet to the tile's sums.
// `bounce`, with --bounces: the radiance each lane's sky ray brought back
// (sky where it escaped, the lit surface it met otherwise), replacing the
// sky term.
SKELRAY_TARGET_CLONES("arch=x86-64-v4", "avx2", "default")
void shade(const Context& c, const TileBounds& b, const Packet& pk, TileAccum& acc, TileCounts& n,
           const glm::vec3* bounce = nullptr) {
  const SceneView& view = *c.view;
  const RenderSettings& st = *c.settings;
  const scene::Lighting& light = view.lighting;
  const float* ar = pk.ar;
  const float* ag = pk.ag;
  const float* ab = pk.ab;
  const glm::vec3 sky = light.sky.radiance;
  const glm::vec3 horizon = light.sky.horizon, zenith = light.sky.zenith;
  const float background_alpha = (st.transparent || st.shadow_catcher) ? 0.0f : 1.0f;
  float out[4][kPacket], sun_w[kPacket], sky_w[kPacket];
  float sun_r[kPacket], sun_g[kPacket], sun_b[kPacket];
  for (int k = 0; k < kPacket; ++k) {  // gather the chosen lights' weights
    const glm::vec3 w = c.light_weight[pk.light[k]];
    sun_r[k] = w.r;
    sun_g[k] = w.g;
    sun_b[k] = w.b;
  }
  for (int k = 0; k < kPacket; ++k) {
    // Occluded rays come back with tfar = -inf.
    sun_w[k] = (pk.shadow_valid[k] && pk.shadow.tfar[k] >= 0) ? pk.cos_sun[k] : 0.0f;
    sky_w[k] = pk.sky.tfar[k] >= 0 ? pk.sky_weight[k] : 0.0f;
    // The background: sky_background() written out for the lane loop.
    const float up = std::sqrt(std::clamp(pk.primary.ray.dir_y[k], 0.0f, 1.0f));
    const bool hit = pk.sky_valid[k] != 0;
    out[0][k] = hit ? ar[k] * (sun_r[k] * sun_w[k] + sky.r * sky_w[k]) : background_alpha * (horizon.r + (zenith.r - horizon.r) * up);
    out[1][k] = hit ? ag[k] * (sun_g[k] * sun_w[k] + sky.g * sky_w[k]) : background_alpha * (horizon.g + (zenith.g - horizon.g) * up);
    out[2][k] = hit ? ab[k] * (sun_b[k] * sun_w[k] + sky.b * sky_w[k]) : background_alpha * (horizon.b + (zenith.b - horizon.b) * up);
    out[3][k] = hit ? 1.0f : background_alpha;
  }
  if (view.environment) {
    // The map replaces the uniform sky and the gradient background.
    for (int k = 0; k < kPacket; ++k) {
      if (!pk.valid[k]) continue;
      if (pk.sky_valid[k] == 0) {
        const glm::vec3 e = sky_along(view, pk.primary.ray.dir_x[k], pk.primary.ray.dir_y[k], pk.primary.ray.dir_z[k]);
        out[0][k] = background_alpha * e.r;
        out[1][k] = background_alpha * e.g;
        out[2][k] = background_alpha * e.b;
      } else if (!bounce) {
        // With the map's own rays, the cosine ray is weighed by its share
        // (sky_mis) and the map ray adds its own.
        glm::vec3 e(0);
        if (!c.env && sky_w[k] > 0) e = sky_along(view, pk.sky.dir_x[k], pk.sky.dir_y[k], pk.sky.dir_z[k]) * sky_w[k];
        if (c.env && sky_w[k] > 0)
          e = view.environment->sample({pk.sky_u[k], pk.sky_v[k]}) * (view.env_strength * sky_w[k] * pk.sky_mis[k]);
        if (c.env) e += map_light(c, pk, k);
        out[0][k] = ar[k] * (sun_r[k] * sun_w[k] + e.r);
        out[1][k] = ag[k] * (sun_g[k] * sun_w[k] + e.g);
        out[2][k] = ab[k] * (sun_b[k] * sun_w[k] + e.b);
      }
    }
  }
  if (bounce) {
    for (int k = 0; k < kPacket; ++k) {
      if (pk.sky_valid[k] == 0) continue;
      const glm::vec3 e = c.env ? bounce[k] + map_light(c, pk, k) : bounce[k];
      out[0][k] = ar[k] * (sun_r[k] * sun_w[k] + e.r);
      out[1][k] = ag[k] * (sun_g[k] * sun_w[k] + e.g);
      out[2][k] = ab[k] * (sun_b[k] * sun_w[k] + e.b);
    }
  }
  if (view.normals_only) {
    for (int k = 0; k < kPacket; ++k) {
      if (pk.sky_valid[k] == 0) continue;
      out[0][k] = 0.5f + 0.5f * pk.nx[k];
      out[1][k] = 0.5f + 0.5f * pk.ny[k];
      out[2][k] = 0.5f + 0.5f * pk.nz[k];
    }
  }
  // The common case (no data layers, adaptive sampling or shadow catcher,
  // every lane finite): add the lanes without branches, invalid ones as
  // zeros (their tile slots exist: blocks never leave the tile).
  if (!st.aovs && !(st.noise > 0) && !st.variance && !st.shadow_catcher) {
    // Finite: the exponent of the lanes' sum is not all ones (tested on
    // the bits, which vectorises where std::isfinite does not).
    uint32_t nonfinite = 0;
    float w[kPacket];
    for (int k = 0; k < kPacket; ++k) {
      const uint32_t bits = std::bit_cast<uint32_t>(out[0][k] + out[1][k] + out[2][k] + out[3][k]);
      nonfinite |= uint32_t((bits & 0x7f800000u) == 0x7f800000u);
      w[k] = pk.valid[k] ? 1.0f : 0.0f;
    }
    if (!nonfinite) {
      const int first = block_lane(b, pk.bx, pk.by, 0);
      for (int ch = 0; ch < 4; ++ch) {
        float* __restrict sum = &acc.beauty[ch][first];
        for (int k = 0; k < kPacket; ++k) sum[k] += out[ch][k] * w[k];
      }
      uint32_t* __restrict count = &acc.count[first];
      for (int k = 0; k < kPacket; ++k) count[k] += pk.valid[k] ? 1u : 0u;
      return;
    }
  }
  const float sky_y = (sky.r + sky.g + sky.b) / 3.0f;
  for (int k = 0; k < kPacket; ++k) {
    if (!pk.valid[k]) continue;
    const int ti = pk.slot[k];
    const bool hit = pk.sky_valid[k] != 0;
    const bool ground = pk.kind[k] == kGround;
    glm::vec4 sample(out[0][k], out[1][k], out[2][k], out[3][k]);
    ++acc.count[ti];
    float shadow = 0.0f;
    if (ground && (st.aovs || st.shadow_catcher)) {
      // The fraction of the light the ground would get that the skeleton
      // takes away (sun and sky, by luminance).
      const float sun_y = (sun_r[k] + sun_g[k] + sun_b[k]) / 3.0f;
      const float unblocked = sun_y * std::max(pk.cos_sun[k], 0.0f) + sky_y;
      shadow = unblocked > 0 ? std::clamp(1.0f - (sun_y * sun_w[k] + sky_y * sky_w[k]) / unblocked, 0.0f, 1.0f) : 0.0f;
      if (st.shadow_catcher) sample = glm::vec4(0.0f, 0.0f, 0.0f, shadow);  // premultiplied black: a shadow to lay over a plate
    }
    if (!std::isfinite(sample.r + sample.g + sample.b + sample.a)) {
      if (n.nonfinite++ == 0)
        std::fprintf(stderr, "skelray: warning: non-finite radiance at pixel (%d, %d) sample %u; dropped\n",
                     pk.px[k], pk.py[k], pk.sample);
      continue;
    }
    for (int ch = 0; ch < 4; ++ch) acc.beauty[ch][ti] += sample[ch];
    if (st.noise > 0 || st.variance) {
      const float l = 0.2126f * sample.r + 0.7152f * sample.g + 0.0722f * sample.b;
      acc.lum2[ti] += l * l;
      if (pk.sample < c.half_end) acc.rgb_half[ti] += glm::vec3(sample);
    }
    if (!st.aovs || !hit) continue;
    acc.shadow[ti] += shadow;
    if (ground && st.shadow_catcher) continue;  // the catcher is not an object
    acc.albedo[ti] += glm::vec3(ar[k], ag[k], ab[k]);
    acc.occlusion[ti] += sky_w[k];
    if (!ground && pk.joint[k] < 0) continue;  // a skin point bound to no joint
    for (int key = 0; key < 2; ++key) {
      const std::vector<float>& ids = view.crypto_joint_ids[key];
      if (ground) add_crypto(acc.crypto[key][ti], view.crypto_ground_id[key]);
      else if (size_t(pk.joint[k]) < ids.size()) add_crypto(acc.crypto[key][ti], ids[size_t(pk.joint[k])]);
    }
  }
}

// Camera rays of a packet through the scene (both layers in ghost mode).
void intersect_camera(const Context& c, RTCScene root, RTCIntersectContext& ctx, Packet& pk) {
  rtcIntersect16(pk.valid, root, &ctx, &pk.primary);
  if (c.ghost) rtcIntersect16(pk.valid, root, &ctx, &pk.boxes);
}

// The data layers of a tile: one ray through each pixel centre.
void trace_centres(const Context& c, const TileBounds& b, const TileScrambles& ts, RTCIntersectContext& ctx,
                   Film& film, TileCounts& n) {
  const scene::SkeletonScene& sc = *c.view->scene;
  const scene::CameraFrame& cam = c.view->camera;
  Packet pk;
  for (int by = b.y0; by < b.y1; by += 4) {
    for (int bx = b.x0; bx < b.x1; bx += 4) {
      set_block(b, bx, by, pk);
      make_camera_rays(c, b, ts, 0, pk, n, true);
      intersect_camera(c, sc.root.get(), ctx, pk);
      resolve_hits(c, ts, pk, true);
      for (int k = 0; k < kPacket; ++k) {
        if (!pk.valid[k]) continue;
        const size_t i = film.index(bx + (k & 3), by + (k >> 2));
        const bool ground = pk.kind[k] == kGround;
        if (pk.kind[k] == kMiss || (ground && c.settings->shadow_catcher)) {
          film.depth[i] = kDepthBackground;
          film.normal[i] = film.position[i] = glm::vec3(0);
          film.joint_id[i] = kIdBackground;
          continue;
        }
        const glm::vec3 d(pk.primary.ray.dir_x[k], pk.primary.ray.dir_y[k], pk.primary.ray.dir_z[k]);
        const float t = pk.primary.ray.tfar[k];
        film.depth[i] = t * glm::dot(d, cam.forward);
        film.normal[i] = glm::vec3(pk.nx[k], pk.ny[k], pk.nz[k]);
        film.position[i] = cam.origin + d * t;
        film.joint_id[i] = ground ? kIdGround : pk.joint[k] >= 0 ? float(pk.joint[k]) : kIdBackground;
      }
    }
  }
}

// Writes a tile's means into the film; Cryptomatte ranks sorted by
// coverage (ties by ID, so the order never depends on sample order).
void resolve_tile(const Context& c, const TileBounds& b, TileAccum& acc, Film& film) {
  for (int y = b.y0; y < b.y1; ++y) {
    for (int x = b.x0; x < b.x1; ++x) {
      const int ti = pixel_slot(b, x, y);
      const size_t i = film.index(x, y);
      const float inv = 1.0f / float(std::max(acc.count[ti], 1u));
      film.rgba[i] = glm::vec4(acc.beauty[0][ti], acc.beauty[1][ti], acc.beauty[2][ti], acc.beauty[3][ti]) * inv;
      if (!film.samples.empty()) film.samples[i] = float(acc.count[ti]);
      if (c.settings->variance) film.lum_sq[i] = acc.lum2[ti] * inv;
      if (!film.rgb_half.empty()) film.rgb_half[i] = acc.rgb_half[ti];
      if (!c.settings->aovs) continue;
      film.albedo[i] = acc.albedo[ti] * inv;
      film.occlusion[i] = acc.occlusion[ti] * inv;
      film.shadow[i] = acc.shadow[ti] * inv;
      for (int key = 0; key < 2; ++key) {
        CryptoSlots& slots = acc.crypto[key][ti];
        int order[kMaxIds];
        for (int r = 0; r < slots.n; ++r) order[r] = r;
        std::sort(order, order + slots.n, [&](int p, int q) {
          return slots.count[p] != slots.count[q] ? slots.count[p] > slots.count[q] : slots.id[p] < slots.id[q];
        });
        CryptoRank* ranks = &film.crypto[key][i * kCryptoRanks];
        for (int r = 0; r < kCryptoRanks; ++r)
          ranks[r] = r < slots.n ? CryptoRank{slots.id[order[r]], slots.count[order[r]] * inv} : CryptoRank{};
      }
    }
  }
}

TileBounds tile_bounds(const Context& c, int tile) {
  const int x0 = (tile % c.tiles_x) * kTile, y0 = (tile / c.tiles_x) * kTile;
  return {x0, y0, std::min(x0 + kTile, c.settings->width), std::min(y0 + kTile, c.settings->height)};
}

void make_scrambles(const Context& c, const TileBounds& b, TileScrambles& ts) {
  const RenderSettings& st = *c.settings;
  // Whole 4×4 blocks, lanes beyond the image's edge included (their rays
  // are never traced), so every lane a packet reads is set.
  const int y_end = b.y0 + ((b.y1 - b.y0 + 3) & ~3), x_end = b.x0 + ((b.x1 - b.x0 + 3) & ~3);
  for (uint32_t d = 0; d < kDimTotal; ++d) {
    if ((d == kDimTime && c.view->scene->time_steps == 1) || (d == kDimLayer && !c.ghost && c.light_count == 1) ||
        (d >= kDimCount + 3 * uint32_t(st.bounces) && d < kDimEnv) ||
        (d >= kDimEnv && (!c.env || d > env_dim(st.bounces))))
      continue;
    for (int by = b.y0; by < y_end; by += 4)
      for (int bx = b.x0; bx < x_end; bx += 4) {
        uint32_t pixel[kPacket];
        for (int k = 0; k < kPacket; ++k) pixel[k] = uint32_t((by + (k >> 2)) * st.width + bx + (k & 3));
        const int i = block_lane(b, bx, by, 0);
        scramble_lanes(st.seed, pixel, d, uint32_t(st.spp), &ts.x_mask[d][i], &ts.y_mask[d][i], &ts.offset[d][i]);
      }
  }
}

// Diffuse bounces: the radiance that comes back along each lane's sky ray
// of `pk` (already made), following it `left` more times. A ray that
// escapes brings the sky; one that meets a surface brings that surface's
// albedo times its sun light and, recursively, what its own sky ray brings
// (at the last vertex, the sky it sees).
void trace_bounce(const Context& c, const TileBounds& b, const TileScrambles& ts, RTCScene root,
                  RTCIntersectContext& incoherent, const Packet& pk, int depth, TileCounts& n, glm::vec3* radiance,
                  int* escaped = nullptr) {
  Packet q;
  q.bx = pk.bx;
  q.by = pk.by;
  q.compact = pk.compact;
  q.lanes = pk.lanes;
  std::copy(pk.slot, pk.slot + kPacket, q.slot);
  std::copy(pk.px, pk.px + kPacket, q.px);
  std::copy(pk.py, pk.py + kPacket, q.py);
  q.sample = pk.sample;
  RTCRay16& r = q.primary.ray;
  for (int k = 0; k < kPacket; ++k) {
    q.valid[k] = pk.sky_valid[k];
    q.shadow_valid[k] = q.sky_valid[k] = 0;
    r.org_x[k] = pk.sky.org_x[k];
    r.org_y[k] = pk.sky.org_y[k];
    r.org_z[k] = pk.sky.org_z[k];
    r.dir_x[k] = pk.sky.dir_x[k];
    r.dir_y[k] = pk.sky.dir_y[k];
    r.dir_z[k] = pk.sky.dir_z[k];
    r.tnear[k] = 0.0f;
    r.tfar[k] = q.valid[k] ? INFINITY : -1.0f;
    r.time[k] = pk.sky.time[k];
    r.mask[k] = pk.light_mask[k];
    r.id[k] = unsigned(k);
    r.flags[k] = 0;
    q.primary.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    q.primary.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect16(q.valid, root, &incoherent, &q.primary);
  resolve_hits(c, ts, q, false, true);
  make_light_rays(c, ts, q, n, depth);
  if (c.env) make_env_rays(c, ts, q, n, depth);
  rtcOccluded16(q.shadow_valid, root, &incoherent, &q.shadow);
  if (c.env) rtcOccluded16(q.env_trace, root, &incoherent, &q.env);
  glm::vec3 further[kPacket];
  if (depth < c.settings->bounces) {
    trace_bounce(c, b, ts, root, incoherent, q, depth + 1, n, further);
  } else {
    rtcOccluded16(q.sky_trace, root, &incoherent, &q.sky);
    for (int k = 0; k < kPacket; ++k)
      further[k] = q.sky.tfar[k] < 0 ? glm::vec3(0) : sky_along(*c.view, q.sky.dir_x[k], q.sky.dir_y[k], q.sky.dir_z[k]);
    if (c.env)
      for (int k = 0; k < kPacket; ++k) further[k] *= q.sky_mis[k];
  }
  // With the map's own rays, light that escapes along a sky ray is weighed
  // by that ray's share (sky_mis), and each vertex adds its map ray's.
  if (c.env)
    for (int k = 0; k < kPacket; ++k) further[k] += map_light(c, q, k);
  for (int k = 0; k < kPacket; ++k) {
    if (escaped) escaped[k] = q.valid[k] && q.kind[k] == kMiss;
    if (!q.valid[k]) {
      radiance[k] = glm::vec3(0);
    } else if (q.kind[k] == kMiss) {
      radiance[k] = sky_along(*c.view, r.dir_x[k], r.dir_y[k], r.dir_z[k]) * (c.env ? pk.sky_mis[k] : 1.0f);
    } else {
      const float sun_w = (q.shadow_valid[k] && q.shadow.tfar[k] >= 0) ? q.cos_sun[k] : 0.0f;
      radiance[k] = glm::vec3(q.ar[k], q.ag[k], q.ab[k]) * (c.light_weight[q.light[k]] * sun_w + further[k]);
    }
  }
}

// True when all pixels of the 4×4 block at (bx, by) are converged or outside.
bool block_done(const TileBounds& b, const TileAccum& acc, int bx, int by) {
  for (int k = 0; k < kPacket; ++k) {
    const int x = bx + (k & 3), y = by + (k >> 2);
    if (x < b.x1 && y < b.y1 && !acc.done[block_lane(b, bx, by, k)]) return false;
  }
  return true;
}

// Adaptive sampling: marks the pixels whose relative standard error of
// luminance is below the threshold; false once none is left to sample.
bool mark_converged(const Context& c, const TileBounds& b, TileAccum& acc) {
  bool any_left = false;
  for (int y = b.y0; y < b.y1; ++y) {
    for (int x = b.x0; x < b.x1; ++x) {
      const int ti = pixel_slot(b, x, y);
      if (acc.done[ti]) continue;
      const double n = double(acc.count[ti]);
      const double mean = (0.2126 * acc.beauty[0][ti] + 0.7152 * acc.beauty[1][ti] + 0.0722 * acc.beauty[2][ti]) / n;
      const double var = n > 1 ? std::max(0.0, (double(acc.lum2[ti]) / n - mean * mean) * n / (n - 1)) : 0.0;
      const double err = std::sqrt(var / n) / std::max(mean, 0.01);
      acc.done[ti] = err < double(c.settings->noise);
      any_left |= !acc.done[ti];
    }
  }
  return any_left;
}

// Edge refinement (RenderSettings::edge_spp): marks done the pixels whose
// samples all met one surface (a joint's name, the ground) or all met
// nothing, and whose centre ray's joint ID (the film's, traced for the
// whole image first) is that of every pixel within kEdgeRadius; false when
// no pixel is left to sample.
bool mark_edges(const TileBounds& b, const Film& film, TileAccum& acc) {
  bool any_left = false;
  for (int y = b.y0; y < b.y1; ++y) {
    for (int x = b.x0; x < b.x1; ++x) {
      const int ti = pixel_slot(b, x, y);
      const CryptoSlots& slots = acc.crypto[0][ti];
      bool done = slots.n == 0 || (slots.n == 1 && slots.count[0] == float(acc.count[ti]));
      const float id = film.joint_id[film.index(x, y)];
      for (int qy = std::max(y - kEdgeRadius, 0); done && qy <= std::min(y + kEdgeRadius, film.height - 1); ++qy)
        for (int qx = std::max(x - kEdgeRadius, 0); done && qx <= std::min(x + kEdgeRadius, film.width - 1); ++qx)
          done = film.joint_id[film.index(qx, qy)] == id;
      acc.done[ti] = done;
      any_left |= !done;
    }
  }
  return any_left;
}

// The samples a render takes of its `spp`-point sequence: all of them, or
// (progressive display, not adaptive) `sample_count` from `first_sample`.
struct SampleRange {
  uint32_t begin = 0;
  uint32_t end = 0;
};

SampleRange sample_range(const RenderSettings& st) {
  const uint32_t spp = uint32_t(st.spp);
  if (st.noise > 0 || st.sample_count <= 0) return {0, spp};
  const uint32_t begin = std::min(spp, uint32_t(std::max(0, st.first_sample)));
  return {begin, std::min(spp, begin + uint32_t(st.sample_count))};
}

// Renders one tile into the film: sample by sample over its blocks, so a
// packet holds 16 neighbouring pixels' same sample and a pixel's sums are
// added in sample order whatever the schedule. With
// adaptive sampling the samples come in rounds ending at 16, 32, 64, ...,
// and converged pixels (then whole blocks) drop out between rounds.
TileCounts render_tile(const Context& c, int tile, Film& film) {
  const TileBounds b = tile_bounds(c, tile);
  const RTCScene root = c.view->scene->root.get();
  static thread_local Contexts ctx;
  static thread_local TileScrambles ts;
  static thread_local TileAccum acc;
  make_scrambles(c, b, ts);
  for (float* channel : acc.beauty) std::fill(channel, channel + kTile * kTile, 0.0f);
  if (c.settings->aovs) {
    std::fill(std::begin(acc.albedo), std::end(acc.albedo), glm::vec3(0));
    std::fill(std::begin(acc.occlusion), std::end(acc.occlusion), 0.0f);
    std::fill(std::begin(acc.shadow), std::end(acc.shadow), 0.0f);
    for (auto& key : acc.crypto)
      for (CryptoSlots& slots : key) slots.n = 0;
  }
  std::fill(std::begin(acc.count), std::end(acc.count), 0u);
  const bool adaptive = c.settings->noise > 0;
  if (adaptive || c.settings->variance) std::fill(std::begin(acc.lum2), std::end(acc.lum2), 0.0f);
  if (c.half_end > 0) std::fill(std::begin(acc.rgb_half), std::end(acc.rgb_half), glm::vec3(0));
  if (adaptive || c.edge_end > 0) std::fill(std::begin(acc.done), std::end(acc.done), uint8_t(0));
  TileCounts n;
  static thread_local Packet packets[(kTile / 4) * (kTile / 4)];
  const uint32_t spp = uint32_t(c.settings->spp);
  const SampleRange range = sample_range(*c.settings);
  // Samples [first, end) of the pixels left to sample: all of them, or
  // (live_only) those not done. With live_only, the unconverged pixels are
  // packed 16 to a packet in block order (the first round's are the
  // blocks, but at the image's edge), so that converged pixels leave no
  // lane empty. Each pixel keeps its own numbers (pixel, sample,
  // dimension) and its samples' order: only which rays share a packet
  // changes, never a pixel.
  auto sample_round = [&](uint32_t first, uint32_t end, bool live_only) {
    int count = 0;
    if (live_only && c.settings->compact_packets) {
      int live = 0;
      static thread_local int slot[kTile * kTile], px[kTile * kTile], py[kTile * kTile];
      for (int by = b.y0; by < b.y1; by += 4)
        for (int bx = b.x0; bx < b.x1; bx += 4)
          for (int k = 0; k < kPacket; ++k) {
            const int x = bx + (k & 3), y = by + (k >> 2), i = block_lane(b, bx, by, k);
            if (x >= b.x1 || y >= b.y1 || acc.done[i]) continue;
            slot[live] = i;
            px[live] = x;
            py[live++] = y;
          }
      for (int f = 0; f < live; f += kPacket)
        set_compact(slot + f, px + f, py + f, std::min(kPacket, live - f), packets[count++]);
    } else {
      for (int by = b.y0; by < b.y1; by += 4) {
        for (int bx = b.x0; bx < b.x1; bx += 4) {
          if (live_only && block_done(b, acc, bx, by)) continue;
          set_block(b, bx, by, packets[count++]);
        }
      }
    }
    // Sample by sample, each step over all blocks before the next step, so
    // that Embree's calls, and each lane loop, run back to back (2-5 %
    // faster on test.skel than block by block). A pixel still gets its
    // samples in order, so the sums are the same.
    const std::span<Packet> pks(packets, size_t(count));
    for (uint32_t si = first; si < end; ++si) {
      for (Packet& pk : pks) make_camera_rays(c, b, ts, si, pk, n, false, live_only ? acc.done : nullptr);
      for (Packet& pk : pks) intersect_camera(c, root, ctx.coherent, pk);
      for (Packet& pk : pks) {
        resolve_hits(c, ts, pk, false);
        make_light_rays(c, ts, pk, n);
        if (c.env) make_env_rays(c, ts, pk, n);
      }
      if (c.view->normals_only) {
        for (Packet& pk : pks) shade(c, b, pk, acc, n);
      } else if (c.settings->bounces > 0) {
        for (Packet& pk : pks) {
          rtcOccluded16(pk.shadow_valid, root, &ctx.incoherent, &pk.shadow);
          if (c.env) rtcOccluded16(pk.env_trace, root, &ctx.incoherent, &pk.env);
          glm::vec3 bounce[kPacket];
          int escaped[kPacket];
          trace_bounce(c, b, ts, root, ctx.incoherent, pk, 1, n, bounce, escaped);
          // The AO and shadow layers still mean "the sky ray escaped".
          for (int k = 0; k < kPacket; ++k) pk.sky.tfar[k] = escaped[k] ? 0.0f : -INFINITY;
          shade(c, b, pk, acc, n, bounce);
        }
      } else {
        for (Packet& pk : pks) {
          rtcOccluded16(pk.shadow_valid, root, &ctx.incoherent, &pk.shadow);
          rtcOccluded16(pk.sky_trace, root, &ctx.incoherent, &pk.sky);
          if (c.env) rtcOccluded16(pk.env_trace, root, &ctx.incoherent, &pk.env);
        }
        for (Packet& pk : pks) shade(c, b, pk, acc, n);
      }
    }
  };
  // With adaptive sampling the samples come in rounds ending at 16, 32,
  // 64, ..., and converged pixels drop out between rounds.
  uint32_t check = adaptive ? std::min(spp, kAdaptiveFirst) : range.end;
  for (uint32_t s = range.begin; s < range.end;) {
    sample_round(s, check, adaptive);
    s = check;
    if (adaptive && s < spp && !mark_converged(c, b, acc)) break;  // every pixel converged
    check = std::min(spp, check * 2);
  }
  // The edge band (mark_edges: samples that met more than one surface, or
  // another centre-ray joint ID within kEdgeRadius) goes on to edge_spp.
  if (c.edge_end > range.end && mark_edges(b, film, acc)) sample_round(range.end, c.edge_end, true);
  if (c.settings->aovs && c.edge_end == 0) trace_centres(c, b, ts, ctx.coherent, film, n);
  resolve_tile(c, b, acc, film);
  return n;
}

// The data layers of one tile alone (edge refinement's first pass).
TileCounts centre_tile(const Context& c, int tile, Film& film) {
  const TileBounds b = tile_bounds(c, tile);
  static thread_local Contexts ctx;
  static thread_local TileScrambles ts;
  make_scrambles(c, b, ts);
  TileCounts n;
  trace_centres(c, b, ts, ctx.coherent, film, n);
  return n;
}

// The same rays as render_tile, but generated ahead of time so that only
// the Embree calls are timed; returns their duration in `embree_seconds`.
TileCounts trace_tile(const Context& c, int tile, double& embree_seconds) {
  const TileBounds b = tile_bounds(c, tile);
  const RTCScene root = c.view->scene->root.get();
  static thread_local Contexts ctx;
  static thread_local TileScrambles ts;
  static thread_local std::vector<Packet> packets;
  make_scrambles(c, b, ts);
  TileCounts n;
  packets.clear();
  for (uint32_t s = 0; s < uint32_t(c.settings->spp); ++s)
    for (int by = b.y0; by < b.y1; by += 4)
      for (int bx = b.x0; bx < b.x1; bx += 4) {
        Packet& pk = packets.emplace_back();
        set_block(b, bx, by, pk);
        make_camera_rays(c, b, ts, s, pk, n);
      }
  using Clock = std::chrono::steady_clock;
  auto t0 = Clock::now();
  for (Packet& pk : packets) intersect_camera(c, root, ctx.coherent, pk);
  embree_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  for (Packet& pk : packets) {
    resolve_hits(c, ts, pk, false);
    make_light_rays(c, ts, pk, n);
    if (c.env) make_env_rays(c, ts, pk, n);
  }
  t0 = Clock::now();
  for (Packet& pk : packets) {
    rtcOccluded16(pk.shadow_valid, root, &ctx.incoherent, &pk.shadow);
    rtcOccluded16(pk.sky_trace, root, &ctx.incoherent, &pk.sky);
    if (c.env) rtcOccluded16(pk.env_trace, root, &ctx.incoherent, &pk.env);
  }
  embree_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  return n;
}

// An orthonormal basis around unit n (Duff et al. 2017).
void basis(const glm::vec3& n, glm::vec3& t, glm::vec3& b) {
  const float s = std::copysign(1.0f, n.z);
  const float a = -1.0f / (s + n.z);
  const float c = n.x * n.y * a;
  t = {1.0f + s * n.x * n.x * a, s * c, -s * n.x};
  b = {c, s + n.y * n.y * a, -n.y};
}

Context make_context(const SceneView& view, const RenderSettings& st, const SobolTable& table,
                     const PixelFilter& filter) {
  Context c;
  c.table = &table;
  c.filter = &filter;
  c.unit_tent = filter.kind() == FilterKind::kTent && filter.radius() == 1.0f;
  c.view = &view;
  c.settings = &st;
  const SampleRange range = sample_range(st);
  if (st.variance && !(st.noise > 0)) c.half_end = range.begin + (range.end - range.begin) / 2;
  if (st.edge_spp >= 2 * st.spp && st.aovs && !(st.noise > 0) && range.begin == 0 && range.end == uint32_t(st.spp) &&
      table.count >= uint32_t(st.edge_spp) && table.first == uint32_t(st.spp))
    c.edge_end = uint32_t(st.edge_spp);
  std::vector<scene::Sun> lights = {view.lighting.sun};
  for (const scene::Sun& l : view.lighting.extra)
    if (int(lights.size()) < Context::kMaxLights) lights.push_back(l);
  c.light_count = int(lights.size());
  // Chosen in proportion to power (mean irradiance), so bright lights get
  // the samples; a light of no power is never chosen (unless all are dark).
  float total = 0;
  for (const scene::Sun& l : lights) total += std::max(0.0f, (l.irradiance.r + l.irradiance.g + l.irradiance.b) / 3.0f);
  float cdf = 0;
  for (int i = 0; i < c.light_count; ++i) {
    const scene::Sun& l = lights[size_t(i)];
    const float power = std::max(0.0f, (l.irradiance.r + l.irradiance.g + l.irradiance.b) / 3.0f);
    const float p = total > 0 ? power / total : 1.0f / float(c.light_count);
    cdf += p;
    c.light_cdf[i] = i + 1 == c.light_count ? 1.0f : cdf;
    c.light_dir[i] = glm::normalize(l.direction);
    basis(c.light_dir[i], c.light_t[i], c.light_b[i]);
    c.light_cos_max[i] = std::cos(0.5f * l.angle_deg * kPi / 180.0f);
    c.light_weight[i] = p > 0 ? l.irradiance / (kPi * p) : glm::vec3(0);
  }
  c.eps = 1e-4f * view.scene->scale;
  const scene::SkeletonScene& sc = *view.scene;
  c.mirror_sky = sc.has_ground && st.bounces == 0 && !view.normals_only;
  c.ground = {sc.ground_y, sc.ground_x, sc.ground_z, sc.ground_half};
  c.tiles_x = (st.width + kTile - 1) / kTile;
  c.ghost = view.scene->skin && view.scene->has_boxes;
  return c;
}

// Runs `tile_fn(tile)` -> TileCounts over all tiles on `threads` threads
// (1: the serial path) and sums the counts.
template <typename TileFn>
RenderStats for_each_tile(const Context& c, int threads, TileFn tile_fn, const ProgressFn& progress) {
  const int tiles = c.tiles_x * ((c.settings->height + kTile - 1) / kTile);
  std::atomic<uint64_t> camera{0}, shadow{0}, sky{0}, nonfinite{0};
  std::atomic<int> done{0};
  const auto start = std::chrono::steady_clock::now();
  auto body = [&](const tbb::blocked_range<int>& r) {
    const FlushDenormals flush;
    for (int t = r.begin(); t != r.end(); ++t) {
      if (c.settings->cancel && c.settings->cancel->load()) return;  // Ctrl-C: drop the rest
      const TileBounds b = tile_bounds(c, t);
      if (c.settings->row_end > c.settings->row_begin &&
          (b.y1 <= c.settings->row_begin || b.y0 >= c.settings->row_end))
        continue;  // outside the band asked for
      const TileCounts n = tile_fn(t);
      camera += n.camera;
      shadow += n.shadow;
      sky += n.sky;
      nonfinite += n.nonfinite;
      const int d = ++done;
      if (progress) progress(double(d) / tiles, camera + shadow + sky);
    }
  };
  if (threads == 1) {
    body(tbb::blocked_range<int>(0, tiles));
  } else {
    tbb::task_arena arena(threads);
    arena.execute([&] { scene::parallel_for(tbb::blocked_range<int>(0, tiles, 1), body); });
  }
  RenderStats stats;
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  stats.camera_rays = camera;
  stats.shadow_rays = shadow;
  stats.sky_rays = sky;
  stats.nonfinite_samples = nonfinite;
  return stats;
}

PixelFilter make_filter(const RenderSettings& st) {
  return PixelFilter(st.filter, st.filter_radius > 0 ? st.filter_radius : default_filter_radius(st.filter));
}

// The map distribution a render samples with (Context::env): the view's,
// or one built into `own` where the view has none; null where the map's
// rays are not drawn (no map, the normals material, a black map, or
// settings.env_importance off).
const EnvDistribution* env_for(const SceneView& view, const RenderSettings& st,
                               std::optional<EnvDistribution>& own) {
  if (!view.environment || !st.env_importance || view.normals_only) return nullptr;
  const EnvDistribution* env = view.env_distribution;
  if (!env) env = &own.emplace(*view.environment);
  return env->empty() ? nullptr : env;
}

int thread_count(const RenderSettings& st) {
  return st.threads > 0 ? std::min(st.threads, kMaxThreads) : tbb::info::default_concurrency();
}

}  // namespace

Film render(const SceneView& view, const RenderSettings& settings, RenderStats& stats, const ProgressFn& progress) {
  Film film;
  render(view, settings, stats, film, progress);
  return film;
}

void render(const SceneView& view, const RenderSettings& settings, RenderStats& stats, Film& film,
            const ProgressFn& progress) {
  film.width = settings.width;
  film.height = settings.height;
  const size_t pixels = size_t(settings.width) * size_t(settings.height);
  film.rgba.assign(pixels, glm::vec4(0));
  if (settings.aovs) {
    film.depth.assign(pixels, kDepthBackground);
    film.normal.assign(pixels, glm::vec3(0));
    film.position.assign(pixels, glm::vec3(0));
    film.joint_id.assign(pixels, kIdBackground);
    film.albedo.assign(pixels, glm::vec3(0));
    film.occlusion.assign(pixels, 0.0f);
    film.shadow.assign(pixels, 0.0f);
    for (auto& key : film.crypto) key.assign(pixels * kCryptoRanks, CryptoRank{});
  } else {
    for (auto* layer : {&film.depth, &film.joint_id, &film.occlusion, &film.shadow}) layer->clear();
    for (auto* layer : {&film.normal, &film.position, &film.albedo}) layer->clear();
    for (auto& key : film.crypto) key.clear();
  }
  if (settings.aovs || settings.noise > 0 || settings.variance) film.samples.assign(pixels, 0.0f);
  else film.samples.clear();
  if (settings.variance) film.lum_sq.assign(pixels, 0.0f);
  else film.lum_sq.clear();
  film.half_count = 0;
  if (settings.variance && !(settings.noise > 0)) {
    const SampleRange range = sample_range(settings);
    film.half_count = (range.end - range.begin) / 2;
  }
  if (film.half_count > 0) film.rgb_half.assign(pixels, glm::vec3(0));
  else film.rgb_half.clear();
  film.noisy.clear();
  film.variance.clear();
  // Long enough for the edge pixels' samples too (the points are a prefix
  // of one sequence, so the first spp are the same either way).
  const uint32_t points = uint32_t(std::max(settings.spp, settings.edge_spp));
  SobolTable table = settings.random_sampling ? SobolTable::random(points, settings.seed) : SobolTable(points);
  table.first = uint32_t(settings.spp);
  const PixelFilter filter = make_filter(settings);
  Context c = make_context(view, settings, table, filter);
  std::optional<EnvDistribution> own_env;
  c.env = env_for(view, settings, own_env);
  // Edge refinement reads the centre rays' joint IDs around each pixel,
  // across tiles: they are traced for the whole image first.
  RenderStats centres;
  if (c.edge_end > 0)
    centres = for_each_tile(c, thread_count(settings), [&](int t) { return centre_tile(c, t, film); }, nullptr);
  stats = for_each_tile(c, thread_count(settings), [&](int t) { return render_tile(c, t, film); }, progress);
  film.base_samples = c.edge_end > 0 ? uint32_t(settings.spp) : 0;
  stats.seconds += centres.seconds;
  stats.camera_rays += centres.camera_rays;
  const SampleRange range = sample_range(settings);
  stats.samples = uint64_t(pixels) * uint64_t(range.end - range.begin);
  if (!film.samples.empty()) {
    stats.samples = 0;
    for (float n : film.samples) stats.samples += uint64_t(n);
  }
}

RenderStats trace_only(const SceneView& view, const RenderSettings& settings) {
  const SobolTable table = settings.random_sampling ? SobolTable::random(uint32_t(settings.spp), settings.seed)
                                                     : SobolTable(uint32_t(settings.spp));
  const PixelFilter filter = make_filter(settings);
  Context c = make_context(view, settings, table, filter);
  std::optional<EnvDistribution> own_env;
  c.env = env_for(view, settings, own_env);
  const int threads = thread_count(settings);
  std::mutex mutex;
  double embree_seconds = 0;
  RenderStats stats = for_each_tile(
      c, threads,
      [&](int t) {
        double s = 0;
        const TileCounts n = trace_tile(c, t, s);
        std::lock_guard lock(mutex);
        embree_seconds += s;
        return n;
      },
      {});
  // Threads trace side by side, so the wall time of Embree alone is its
  // summed time over the number of threads.
  stats.seconds = embree_seconds / threads;
  return stats;
}

}  // namespace tracer
