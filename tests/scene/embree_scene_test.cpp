// Tests of scene/embree_scene: the committed Embree scene of a posed skeleton
// must be exactly the oriented boxes the skeleton describes. Every expected
// hit comes from this file's own slab test, run in each joint's box frame
// (world ray taken through the inverse of the joint's world matrix) against
// every joint's [box_min, box_max]; Embree must agree on distance, joint and
// world normal. Ground, shadow rays and degenerate (flat, line, point) boxes
// are checked against plain geometry.
#include "scene/embree_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>
#include <glm/vec2.hpp>
#include <glm/vector_relational.hpp>

#include "skel/forward_kinematics.h"
#include "skel/skeleton.h"
#include "tests/embree_support.h"
#include "tests/test_support.h"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInfD = std::numeric_limits<double>::infinity();
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr double kRelDistanceTol = 1e-4;  // Embree distance vs slab distance
constexpr double kNormalTol = 1e-4;       // per component, unit normals
constexpr int kMaxReported = 12;          // failures printed per test

// ---------------------------------------------------------------------------
// Loading and building

using test_support::load_sample;

// Writes .skel text to a temporary file and loads it.
std::optional<skel::Skeleton> load_text(const std::string& text, const std::string& file_name) {
  const std::string path = ::testing::TempDir() + "/" + file_name;
  {
    std::ofstream out(path, std::ios::binary);
    out << text;
  }
  skel::Diagnostics diag;
  std::optional<skel::Skeleton> s = skel::load_skeleton(path, {}, diag);
  for (const skel::Diagnostic& d : diag.errors) ADD_FAILURE() << skel::format_diagnostic(d);
  return s;
}

// A one-joint skeleton built directly: a ball joint at `offset`, rotated in
// its rest pose by `rotation` (radians about x, then y, then z), with box [lo, hi].
skel::Skeleton one_box(const glm::dvec3& offset, const glm::dvec3& rotation, const glm::dvec3& lo,
                       const glm::dvec3& hi) {
  skel::Joint j;
  j.name = "box";
  j.offset = offset;
  j.box_min = lo;
  j.box_max = hi;
  for (int a = 0; a < 3; ++a) {
    j.dofs[a].active = true;
    j.dofs[a].written = rotation[a];
  }
  skel::Skeleton s;
  s.source = "one_box";
  s.joints.push_back(j);
  return s;
}

// A device, the posed skeleton's world matrices and its committed scene.
struct TestScene {
  TestScene(const skel::Skeleton& s, const scene::SceneOptions& options) : skeleton(s) {
    world = skel::world_from_joints(skeleton, skel::rest_pose(skeleton));
    build_error = scene::build_scene(device, skeleton, world, options, sc);
  }
  scene::EmbreeDevice device;
  skel::Skeleton skeleton;
  std::vector<glm::dmat4> world;
  scene::SkeletonScene sc;
  std::string build_error;
};

// ---------------------------------------------------------------------------
// Embree queries

using EmbreeHit = test_support::RayHit;

EmbreeHit intersect(RTCScene s, const glm::dvec3& o, const glm::dvec3& d, float tnear = 0.0f) {
  return test_support::cast_ray(s, glm::vec3(o), glm::vec3(d), tnear);
}

// True if anything lies on the ray between tnear and tfar.
bool occluded(RTCScene s, const glm::dvec3& o, const glm::dvec3& d, float tnear, float tfar = kInf) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r{};
  r.org_x = float(o.x);
  r.org_y = float(o.y);
  r.org_z = float(o.z);
  r.dir_x = float(d.x);
  r.dir_y = float(d.y);
  r.dir_z = float(d.z);
  r.tnear = tnear;
  r.tfar = tfar;
  r.mask = ~0u;
  r.flags = 0;
  rtcOccluded1(s, &ctx, &r);
  return r.tfar == -kInf;
}

// ---------------------------------------------------------------------------
// The independent reference: oriented boxes and a slab test

struct OrientedBox {
  glm::dmat4 world_from_joint{1.0};
  glm::dmat4 joint_from_world{1.0};
  glm::dvec3 lo{0}, hi{0};

  glm::dvec3 to_world(const glm::dvec3& p) const { return glm::dvec3(world_from_joint * glm::dvec4(p, 1.0)); }
  glm::dvec3 centre_local() const { return 0.5 * (lo + hi); }
  // World unit normal of the face (axis, side), side 0 the box_min face.
  glm::dvec3 face_normal(int axis, int side) const {
    glm::dvec3 n(0);
    n[axis] = side ? 1.0 : -1.0;
    // W is a rigid motion, so its 3×3 part maps normals as it maps directions.
    return glm::normalize(glm::dmat3(world_from_joint) * n);
  }
  glm::dvec3 face_centre_local(int axis, int side) const {
    glm::dvec3 c = centre_local();
    c[axis] = side ? hi[axis] : lo[axis];
    return c;
  }
  double longest_edge() const {
    const glm::dvec3 e = hi - lo;
    return std::max({e.x, e.y, e.z});
  }
};

std::vector<OrientedBox> oriented_boxes(const skel::Skeleton& s, const std::vector<glm::dmat4>& world) {
  std::vector<OrientedBox> out;
  for (size_t i = 0; i < s.joints.size(); ++i) {
    OrientedBox b;
    b.world_from_joint = world[i];
    b.joint_from_world = glm::inverse(world[i]);
    b.lo = s.joints[i].box_min;
    b.hi = s.joints[i].box_max;
    out.push_back(b);
  }
  return out;
}

// Where a ray enters the axis-aligned box [lo, hi]: parameter t and the
// entry face (axis, side 0 = lo face, 1 = hi face). Empty on a miss or when
// the box lies behind the origin.
struct SlabEntry {
  double t = 0;
  int axis = -1;
  int side = 0;
};

std::optional<SlabEntry> slab(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& lo, const glm::dvec3& hi) {
  double t_in = -kInfD, t_out = kInfD;
  SlabEntry e;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (o[a] < lo[a] || o[a] > hi[a]) return std::nullopt;
      continue;
    }
    double t0 = (lo[a] - o[a]) / d[a], t1 = (hi[a] - o[a]) / d[a];
    int side = 0;  // moving up the axis, the ray enters through the lo face
    if (t0 > t1) {
      std::swap(t0, t1);
      side = 1;
    }
    if (t0 > t_in) {
      t_in = t0;
      e.axis = a;
      e.side = side;
    }
    t_out = std::min(t_out, t1);
  }
  if (e.axis < 0 || t_in > t_out || t_out < 0) return std::nullopt;
  e.t = t_in;
  return e;
}

// One joint the reference expects a ray to hit first.
struct Candidate {
  int joint = -1;
  double t = 0;
  glm::dvec3 normal{0};
};

// The reference's answer for one ray. `first` lists the joints the ray
// clearly hits first (several where their distances tie within the distance
// tolerance); empty means a clear miss. `grazed` lists joints whose boxes the
// ray passes within `eps` of an edge or corner of, no farther than the first
// clear hit: float rounding decides whether Embree hits those, so such a hit
// is skipped and counted, not judged.
struct Expected {
  std::vector<Candidate> first;
  std::vector<int> grazed;
};

Expected expected_first_hit(const std::vector<OrientedBox>& boxes, const glm::dvec3& o, const glm::dvec3& d,
                            double eps) {
  std::vector<Candidate> clear;
  std::vector<std::pair<int, double>> grazed;  // joint, distance to its grown box
  for (size_t j = 0; j < boxes.size(); ++j) {
    const OrientedBox& b = boxes[j];
    const glm::dvec3 ol(b.joint_from_world * glm::dvec4(o, 1.0));
    const glm::dvec3 dl(b.joint_from_world * glm::dvec4(d, 0.0));
    const glm::dvec3 grow(eps);
    const std::optional<SlabEntry> grown = slab(ol, dl, b.lo - grow, b.hi + grow);
    if (!grown) continue;  // misses by more than eps
    const bool can_shrink = glm::all(glm::lessThanEqual(b.lo + grow, b.hi - grow));
    const std::optional<SlabEntry> shrunk = can_shrink ? slab(ol, dl, b.lo + grow, b.hi - grow) : std::nullopt;
    const std::optional<SlabEntry> exact = slab(ol, dl, b.lo, b.hi);
    bool is_grazed = !shrunk || !exact;
    if (!is_grazed) {
      // Which face is hit is only clear away from the entry face's edges.
      const glm::dvec3 p = ol + exact->t * dl;
      for (int a = 0; a < 3; ++a) {
        if (a != exact->axis && std::min(p[a] - b.lo[a], b.hi[a] - p[a]) < eps) is_grazed = true;
      }
    }
    if (is_grazed) {
      grazed.push_back({int(j), grown->t});
    } else {
      clear.push_back({int(j), exact->t, b.face_normal(exact->axis, exact->side)});
    }
  }
  Expected e;
  double t_min = kInfD;
  for (const Candidate& c : clear) t_min = std::min(t_min, c.t);
  const double tie = std::isfinite(t_min) ? kRelDistanceTol * t_min : 0.0;
  for (const Candidate& c : clear) {
    if (c.t <= t_min + tie) e.first.push_back(c);
  }
  for (const auto& [j, t] : grazed) {
    if (t <= t_min + tie) e.grazed.push_back(j);
  }
  return e;
}

double max_abs_diff(const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 d = glm::abs(a - b);
  return std::max({d.x, d.y, d.z});
}

std::string str(const glm::dvec3& v) {
  return "(" + std::to_string(v.x) + ", " + std::to_string(v.y) + ", " + std::to_string(v.z) + ")";
}

enum class Verdict { kAgree, kSkip, kFail };

// Compares Embree's hit with the reference: agree, skip (Embree hit a box
// the ray grazes), or fail with the reason in `why`.
Verdict compare(const Expected& e, const EmbreeHit& h, const scene::SkeletonScene& sc, std::string& why) {
  std::string wanted;
  for (const Candidate& c : e.first) wanted += " joint " + std::to_string(c.joint) + " at t=" + std::to_string(c.t);
  if (!h.hit) {
    if (e.first.empty()) return Verdict::kAgree;
    why = "expected" + wanted + ", Embree missed";
    return Verdict::kFail;
  }
  if (!std::isfinite(h.t)) {
    why = "Embree hit distance is not finite";
    return Verdict::kFail;
  }
  for (const Candidate& c : e.first) {
    if (h.inst != unsigned(c.joint)) continue;
    if (std::abs(h.t - c.t) > kRelDistanceTol * c.t) {
      why = "joint " + std::to_string(c.joint) + ": expected t=" + std::to_string(c.t) + ", Embree t=" + std::to_string(h.t);
      return Verdict::kFail;
    }
    if (h.prim >= 6) {
      why = "joint " + std::to_string(c.joint) + ": primID " + std::to_string(h.prim) + " out of range";
      return Verdict::kFail;
    }
    const glm::dvec3 n(sc.joint_normal(h.inst, h.prim));
    if (max_abs_diff(n, c.normal) > kNormalTol) {
      why = "joint " + std::to_string(c.joint) + " primID " + std::to_string(h.prim) + ": expected normal " +
            str(c.normal) + ", joint_normal gives " + str(n);
      return Verdict::kFail;
    }
    return Verdict::kAgree;
  }
  for (int j : e.grazed) {
    if (h.inst == unsigned(j)) return Verdict::kSkip;
  }
  why = (e.first.empty() ? std::string("expected a miss") : "expected" + wanted) + ", Embree hit instID " +
        std::to_string(int(h.inst)) + " at t=" + std::to_string(h.t);
  return Verdict::kFail;
}

// Counts of one batch of rays checked against the reference.
struct Tally {
  int rays = 0;
  int skipped = 0;
  int failed = 0;

  void check(const Expected& e, const EmbreeHit& h, const scene::SkeletonScene& sc, const std::string& what) {
    ++rays;
    std::string why;
    switch (compare(e, h, sc, why)) {
      case Verdict::kAgree: break;
      case Verdict::kSkip: ++skipped; break;
      case Verdict::kFail:
        if (++failed <= kMaxReported) ADD_FAILURE() << what << ": " << why;
        break;
    }
  }
};

// The tolerance below which the reference calls a ray grazing: a few float
// rounding steps at the scene's coordinates.
double graze_eps(const scene::SkeletonScene& sc) { return 4e-6 * sc.scale; }

// ---------------------------------------------------------------------------
// 1. Face-centre rays against every joint

// For every joint and each of its six faces, a ray from outside straight at
// the face centre must hit what the slab test says is first.
void check_face_centre_rays(const std::string& sample) {
  const std::optional<skel::Skeleton> skeleton = load_sample(sample);
  ASSERT_TRUE(skeleton);
  TestScene ts(*skeleton, scene::SceneOptions{false});
  ASSERT_EQ(ts.build_error, "");
  ASSERT_EQ(ts.sc.joint_count, int(skeleton->joints.size()));
  const std::vector<OrientedBox> boxes = oriented_boxes(*skeleton, ts.world);
  const double away = 2.0 * ts.sc.scale + 1.0;  // outside every box
  Tally tally;
  int own_face_hits = 0;
  for (size_t i = 0; i < boxes.size(); ++i) {
    for (int f = 0; f < 6; ++f) {
      const int axis = f / 2, side = f % 2;
      const glm::dvec3 n = boxes[i].face_normal(axis, side);
      const glm::dvec3 o = boxes[i].to_world(boxes[i].face_centre_local(axis, side)) + n * away;
      const Expected e = expected_first_hit(boxes, o, -n, graze_eps(ts.sc));
      if (!e.first.empty() && e.first[0].joint == int(i)) ++own_face_hits;
      tally.check(e, intersect(ts.sc.root.get(), o, -n), ts.sc,
                  sample + " joint " + std::to_string(i) + " '" + skeleton->joints[i].name + "' face " +
                      std::to_string(f));
    }
  }
  ::testing::Test::RecordProperty("rays", tally.rays);
  ::testing::Test::RecordProperty("skipped", tally.skipped);
  EXPECT_EQ(tally.rays, 6 * int(boxes.size()));
  EXPECT_EQ(tally.failed, 0) << "of " << tally.rays << " rays";
  EXPECT_LT(20 * tally.skipped, tally.rays) << tally.skipped << " grazing rays skipped: 5 % at most";
  // Most faces are visible from outside: the test exercises the boxes themselves.
  EXPECT_GT(own_face_hits, tally.rays / 3);
  EXPECT_EQ(ts.device.error(), "");
}

TEST(EmbreeScene, FaceCentreRaysAgreeWithSlabTestOnTestSkel) { check_face_centre_rays("test.skel"); }

TEST(EmbreeScene, FaceCentreRaysAgreeWithSlabTestOnDragon) { check_face_centre_rays("dragon.skel"); }

// ---------------------------------------------------------------------------
// 2. Rays just beyond (and just within) a face's edges

// Face-centre rays moved along the face past each of its four edges by
// `margin_fraction` of the box's longest edge (negative: moved to just
// inside the edge instead).
void check_edge_rays(const std::string& sample, double margin_fraction) {
  const std::optional<skel::Skeleton> skeleton = load_sample(sample);
  ASSERT_TRUE(skeleton);
  TestScene ts(*skeleton, scene::SceneOptions{false});
  ASSERT_EQ(ts.build_error, "");
  const std::vector<OrientedBox> boxes = oriented_boxes(*skeleton, ts.world);
  const double away = 2.0 * ts.sc.scale + 1.0;
  const double eps = graze_eps(ts.sc);
  Tally tally;
  int own_box_hits = 0;
  for (size_t i = 0; i < boxes.size(); ++i) {
    const OrientedBox& b = boxes[i];
    // The margin must stay clear of the grazing band, or nothing is tested.
    const double margin = std::copysign(std::max(std::abs(margin_fraction) * b.longest_edge(), 4 * eps), margin_fraction);
    for (int f = 0; f < 6; ++f) {
      const int axis = f / 2, side = f % 2;
      const glm::dvec3 n = b.face_normal(axis, side);
      for (int k = 0; k < 4; ++k) {
        const int edge_axis = (axis + 1 + k / 2) % 3, edge_side = k % 2;
        glm::dvec3 p = b.face_centre_local(axis, side);
        p[edge_axis] = edge_side ? b.hi[edge_axis] + margin : b.lo[edge_axis] - margin;
        const glm::dvec3 o = b.to_world(p) + n * away;
        const Expected e = expected_first_hit(boxes, o, -n, eps);
        const EmbreeHit h = intersect(ts.sc.root.get(), o, -n);
        const std::string what = sample + " joint " + std::to_string(i) + " face " + std::to_string(f) +
                                 " edge " + std::to_string(k);
        if (margin > 0) {
          // By construction the ray passes outside box i.
          EXPECT_TRUE(!h.hit || h.inst != unsigned(i)) << what << ": hit the box it passes outside";
        }
        if (h.hit && h.inst == unsigned(i)) ++own_box_hits;
        tally.check(e, h, ts.sc, what);
      }
    }
  }
  ::testing::Test::RecordProperty("rays", tally.rays);
  ::testing::Test::RecordProperty("skipped", tally.skipped);
  EXPECT_EQ(tally.failed, 0) << "of " << tally.rays << " rays";
  EXPECT_LT(20 * tally.skipped, tally.rays) << tally.skipped << " grazing rays skipped: 5 % at most";
  if (margin_fraction < 0) {
    EXPECT_GT(own_box_hits, tally.rays / 3);
  }
  EXPECT_EQ(ts.device.error(), "");
}

TEST(EmbreeScene, RaysJustOutsideFaceEdgesAgreeWithSlabTestOnTestSkel) { check_edge_rays("test.skel", 1e-3); }

TEST(EmbreeScene, RaysJustOutsideFaceEdgesAgreeWithSlabTestOnDragon) { check_edge_rays("dragon.skel", 1e-3); }

TEST(EmbreeScene, RaysJustInsideFaceEdgesAgreeWithSlabTestOnDragon) { check_edge_rays("dragon.skel", -1e-3); }

// An isolated, rotated box: rays 1e-3 of its size beyond any face edge miss,
// rays as far within it hit at the face's distance.
TEST(EmbreeScene, RaysJustOutsideAnIsolatedBoxMissItAndJustInsideHitIt) {
  const skel::Skeleton s = one_box({0.3, -0.2, 0.5}, {0.4, -0.7, 1.1}, {-0.5, -0.2, -0.1}, {0.5, 0.3, 0.1});
  TestScene ts(s, scene::SceneOptions{false});
  ASSERT_EQ(ts.build_error, "");
  const OrientedBox b = oriented_boxes(s, ts.world)[0];
  const double margin = 1e-3 * b.longest_edge();
  const double away = 3.0;
  int misses = 0, hits = 0;
  for (int f = 0; f < 6; ++f) {
    const int axis = f / 2, side = f % 2;
    const glm::dvec3 n = b.face_normal(axis, side);
    for (int k = 0; k < 4; ++k) {
      const int edge_axis = (axis + 1 + k / 2) % 3, edge_side = k % 2;
      for (double sign : {+1.0, -1.0}) {
        glm::dvec3 p = b.face_centre_local(axis, side);
        p[edge_axis] = edge_side ? b.hi[edge_axis] + sign * margin : b.lo[edge_axis] - sign * margin;
        const EmbreeHit h = intersect(ts.sc.root.get(), b.to_world(p) + n * away, -n);
        if (sign > 0) {
          EXPECT_FALSE(h.hit) << "face " << f << " edge " << k << ": hit at t=" << h.t;
          misses += !h.hit;
        } else {
          ASSERT_TRUE(h.hit) << "face " << f << " edge " << k;
          EXPECT_EQ(h.inst, 0u);
          EXPECT_NEAR(h.t, away, kRelDistanceTol * away) << "face " << f << " edge " << k;
          hits += h.hit;
        }
      }
    }
  }
  EXPECT_EQ(misses, 24);
  EXPECT_EQ(hits, 24);
}

// ---------------------------------------------------------------------------
// 3. Ground and shadow rays

TEST(EmbreeScene, GroundIsGeometryJointCountJustBelowTheSkeleton) {
  const std::optional<skel::Skeleton> skeleton = load_sample("test.skel");
  ASSERT_TRUE(skeleton);
  TestScene ts(*skeleton, scene::SceneOptions{true});
  ASSERT_EQ(ts.build_error, "");
  const scene::SkeletonScene& sc = ts.sc;
  EXPECT_TRUE(sc.has_ground);
  const skel::Bounds b = skel::skeleton_bounds(*skeleton, ts.world);
  EXPECT_LT(sc.ground_y, b.min.y);
  EXPECT_GT(sc.ground_y, b.min.y - 0.01 * sc.scale);
  EXPECT_LT(sc.ground_y, sc.bounds.min.y);
  EXPECT_NE(rtcGetGeometry(sc.root.get(), unsigned(sc.joint_count)), nullptr);

  // Straight down, well outside the skeleton's footprint, on all four sides.
  const glm::dvec3 c = b.center();
  const double r = sc.scale;
  for (const glm::dvec3& xz : {glm::dvec3(b.max.x + r, 0, c.z), glm::dvec3(b.min.x - r, 0, c.z),
                               glm::dvec3(c.x, 0, b.max.z + r), glm::dvec3(c.x, 0, b.min.z - r)}) {
    const glm::dvec3 o(xz.x, b.max.y + r, xz.z);
    const EmbreeHit h = intersect(sc.root.get(), o, {0, -1, 0});
    ASSERT_TRUE(h.hit);
    EXPECT_EQ(h.geom, unsigned(sc.joint_count));
    EXPECT_EQ(h.inst, RTC_INVALID_GEOMETRY_ID);
    EXPECT_NEAR(o.y - h.t, sc.ground_y, 1e-5 * sc.scale);
  }
  EXPECT_EQ(ts.device.error(), "");
}

TEST(EmbreeScene, NoGroundWhenDisabled) {
  const std::optional<skel::Skeleton> skeleton = load_sample("test.skel");
  ASSERT_TRUE(skeleton);
  TestScene ts(*skeleton, scene::SceneOptions{false});
  ASSERT_EQ(ts.build_error, "");
  EXPECT_FALSE(ts.sc.has_ground);
  const skel::Bounds b = skel::skeleton_bounds(*skeleton, ts.world);
  const glm::dvec3 o(b.max.x + ts.sc.scale, b.max.y + ts.sc.scale, b.center().z);
  EXPECT_FALSE(intersect(ts.sc.root.get(), o, {0, -1, 0}).hit);
}

// With the sun straight overhead, the ground point under each box's centre
// is in shadow (the vertical through the centre crosses the box); ground
// points well outside the footprint are lit.
void check_overhead_shadows(const std::string& sample) {
  const std::optional<skel::Skeleton> skeleton = load_sample(sample);
  ASSERT_TRUE(skeleton);
  TestScene ts(*skeleton, scene::SceneOptions{true});
  ASSERT_EQ(ts.build_error, "");
  const scene::SkeletonScene& sc = ts.sc;
  const glm::dvec3 sun(0, 1, 0);
  const float tnear = 1e-4f * sc.scale;  // leave the ground the point lies on
  const std::vector<OrientedBox> boxes = oriented_boxes(*skeleton, ts.world);
  for (size_t i = 0; i < boxes.size(); ++i) {
    const glm::dvec3 c = boxes[i].to_world(boxes[i].centre_local());
    const glm::dvec3 ground_point(c.x, sc.ground_y, c.z);
    EXPECT_TRUE(occluded(sc.root.get(), ground_point, sun, tnear)) << sample << " joint " << i;
    // The first thing straight up is a box, never the ground itself.
    const EmbreeHit h = intersect(sc.root.get(), ground_point, sun, tnear);
    EXPECT_TRUE(h.hit && h.inst != RTC_INVALID_GEOMETRY_ID && h.inst < unsigned(sc.joint_count)) << sample << " joint " << i;
  }
  const skel::Bounds b = skel::skeleton_bounds(*skeleton, ts.world);
  const glm::dvec3 c = b.center();
  const double r = 0.5 * sc.scale;
  for (const glm::dvec3& p : {glm::dvec3(b.max.x + r, sc.ground_y, c.z), glm::dvec3(b.min.x - r, sc.ground_y, c.z),
                              glm::dvec3(c.x, sc.ground_y, b.max.z + r), glm::dvec3(c.x, sc.ground_y, b.min.z - r)}) {
    EXPECT_FALSE(occluded(sc.root.get(), p, sun, tnear)) << sample << " at " << str(p);
  }
  EXPECT_EQ(ts.device.error(), "");
}

TEST(EmbreeScene, OverheadSunShadowsGroundUnderEveryBoxOfTestSkel) { check_overhead_shadows("test.skel"); }

TEST(EmbreeScene, OverheadSunShadowsGroundUnderEveryBoxOfDragon) { check_overhead_shadows("dragon.skel"); }

// ---------------------------------------------------------------------------
// 4. Degenerate boxes and the instance transform

// A joint whose box has zero thickness on `flat_axis`, written as .skel text.
std::string flat_box_text(int flat_axis) {
  double lo[3] = {-0.5, -0.2, -0.3}, hi[3] = {0.5, 0.2, 0.3};
  lo[flat_axis] = hi[flat_axis] = 0.25;  // a flat rectangle off the pivot
  auto v = [](const double* x) {
    return std::to_string(x[0]) + " " + std::to_string(x[1]) + " " + std::to_string(x[2]);
  };
  return "balljoint flat {\n  offset 1 2 -1\n  pose 0.3 -0.5 0.7\n  boxmin " + v(lo) + "\n  boxmax " + v(hi) + "\n}\n";
}

TEST(EmbreeScene, ZeroThicknessBoxIsHitAsAFlatRectangle) {
  for (int flat_axis = 0; flat_axis < 3; ++flat_axis) {
    SCOPED_TRACE("flat axis " + std::to_string(flat_axis));
    const std::optional<skel::Skeleton> s = load_text(flat_box_text(flat_axis), "flat.skel");
    ASSERT_TRUE(s);
    ASSERT_EQ(s->joints[0].box_min[flat_axis], s->joints[0].box_max[flat_axis]);
    TestScene ts(*s, scene::SceneOptions{false});
    ASSERT_EQ(ts.build_error, "");
    const OrientedBox b = oriented_boxes(*s, ts.world)[0];
    const glm::dvec3 n = b.face_normal(flat_axis, 1);
    const int u = (flat_axis + 1) % 3, v = (flat_axis + 2) % 3;
    // Points inside the rectangle, seen from both sides, straight on and slanted.
    for (const glm::dvec2 uv : {glm::dvec2(0.5, 0.5), glm::dvec2(0.1, 0.85), glm::dvec2(0.97, 0.03)}) {
      glm::dvec3 p = b.lo;
      p[u] = b.lo[u] + uv.x * (b.hi[u] - b.lo[u]);
      p[v] = b.lo[v] + uv.y * (b.hi[v] - b.lo[v]);
      const glm::dvec3 target = b.to_world(p);
      const glm::dvec3 tilt = b.face_normal(u, 1) * 0.4;
      for (const glm::dvec3& toward : {n, -n, glm::normalize(n + tilt), glm::normalize(-n - tilt)}) {
        const double away = 2.5;
        const EmbreeHit h = intersect(ts.sc.root.get(), target + toward * away, -toward);
        ASSERT_TRUE(h.hit) << "at " << str(target);
        EXPECT_TRUE(std::isfinite(h.t));
        EXPECT_EQ(h.inst, 0u);
        EXPECT_NEAR(h.t, away, kRelDistanceTol * away);
        ASSERT_EQ(h.prim, 0u);
        // One face, seen from either side: the normal is ±n, unit length.
        const glm::dvec3 hn(ts.sc.joint_normal(h.inst, h.prim));
        EXPECT_NEAR(glm::length(hn), 1.0, 1e-5);
        EXPECT_NEAR(std::abs(glm::dot(hn, n)), 1.0, 1e-5);
      }
    }
    // Points just outside each edge of the rectangle, in its plane.
    for (int k = 0; k < 4; ++k) {
      const int a = k < 2 ? u : v;
      glm::dvec3 p = b.centre_local();
      p[a] = (k % 2) ? b.hi[a] + 1e-3 : b.lo[a] - 1e-3;
      const glm::dvec3 target = b.to_world(p);
      EXPECT_FALSE(intersect(ts.sc.root.get(), target + n * 2.5, -n).hit) << "edge " << k;
      EXPECT_FALSE(intersect(ts.sc.root.get(), target - n * 2.5, n).hit) << "edge " << k;
    }
    EXPECT_EQ(ts.device.error(), "");
  }
}

// A box with zero extent on two axes (a segment) or three (a point) has no
// area: nothing hits it, even a ray straight through it, while the joints
// around it keep their geometry IDs.
TEST(EmbreeScene, BoxWithZeroExtentOnTwoAxesHasNoArea) {
  const std::optional<skel::Skeleton> s = load_text(
      "balljoint line {\n  boxmin 0 0 -0.5\n  boxmax 0 0 0.5\n"
      "  balljoint dot {\n    offset 0 1 0\n    boxmin 0 0 0\n    boxmax 0 0 0\n  }\n"
      "  balljoint cube {\n    offset 3 0 0\n  }\n}\n",
      "line.skel");
  ASSERT_TRUE(s);
  ASSERT_EQ(s->joints.size(), 3u);
  TestScene ts(*s, scene::SceneOptions{false});
  ASSERT_EQ(ts.build_error, "");
  RTCScene root = ts.sc.root.get();
  // The reference knows only the cube: the segment and the point add nothing.
  const std::vector<OrientedBox> cube_only = {oriented_boxes(*s, ts.world)[2]};
  Tally tally;
  int cube_hits = 0;
  // Through the segment's middle and end, and through the point.
  for (const glm::dvec3& p : {glm::dvec3(0, 0, 0), glm::dvec3(0, 0, 0.5), glm::dvec3(0, 1, 0)}) {
    for (const glm::dvec3& d : {glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, -1),
                                glm::normalize(glm::dvec3(1, 1, 1))}) {
      const glm::dvec3 o = p - d * 2.0;
      Expected e = expected_first_hit(cube_only, o, d, 1e-6);
      for (Candidate& c : e.first) c.joint = 2;
      const EmbreeHit h = intersect(root, o, d);
      EXPECT_TRUE(!h.hit || h.inst == 2u) << "ray through " << str(p) << " hit joint " << int(h.inst);
      cube_hits += h.hit;
      tally.check(e, h, ts.sc, "ray through " + str(p) + " along " + str(d));
    }
  }
  EXPECT_EQ(tally.failed, 0);
  EXPECT_EQ(tally.skipped, 0);
  EXPECT_EQ(cube_hits, 1);  // only +x through the segment's middle goes on to the cube
  // The default 0.2 cube at x = 3 is joint 2's instance.
  const EmbreeHit h = intersect(root, {3, 0, 5}, {0, 0, -1});
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.inst, 2u);
  EXPECT_NEAR(h.t, 4.9, kRelDistanceTol * 4.9);
  EXPECT_EQ(ts.device.error(), "");
}

// The instance transform takes the unit cube's corner (bit 0: x, bit 1: y,
// bit 2: z) to the joint's world box corner of the same index.
TEST(EmbreeScene, InstanceTransformMapsUnitCubeCornersToWorldBoxCorners) {
  for (const char* sample : {"test.skel", "dragon.skel"}) {
    const std::optional<skel::Skeleton> s = load_sample(sample);
    ASSERT_TRUE(s);
    const std::vector<glm::dmat4> world = skel::world_from_joints(*s, skel::rest_pose(*s));
    for (size_t i = 0; i < s->joints.size(); ++i) {
      const skel::Joint& j = s->joints[i];
      const glm::dmat4 m = scene::instance_transform(skel::joint_box(j), world[i]);
      const std::array<glm::dvec3, 8> corners = skel::box_corners_world(j, world[i]);
      for (int k = 0; k < 8; ++k) {
        const glm::dvec4 unit(k & 1, (k >> 1) & 1, (k >> 2) & 1, 1.0);
        const glm::dvec3 local((k & 1) ? j.box_max.x : j.box_min.x, (k & 2) ? j.box_max.y : j.box_min.y,
                               (k & 4) ? j.box_max.z : j.box_min.z);
        const glm::dvec3 mine(world[i] * glm::dvec4(local, 1.0));
        const glm::dvec3 mapped(m * unit);
        EXPECT_LT(max_abs_diff(mapped, corners[k]), 1e-9) << sample << " joint " << i << " corner " << k;
        EXPECT_LT(max_abs_diff(mapped, mine), 1e-9) << sample << " joint " << i << " corner " << k;
      }
    }
  }
}

// ---------------------------------------------------------------------------
// 5. Normals under non-uniform scale

// A long thin box on a joint turned 30° about z: the instance matrix scales
// it 40:1:2, yet every hit normal is unit length, perpendicular to the face's
// edges and pointing out of the box.
TEST(EmbreeScene, HitNormalsOfRotatedThinBoxAreUnitAndPerpendicularToTheFace) {
  const skel::Skeleton s = one_box({0.5, 1.0, 0.0}, {0, 0, kPi / 6}, {-2.0, -0.05, -0.1}, {2.0, 0.05, 0.1});
  TestScene ts(s, scene::SceneOptions{false});
  ASSERT_EQ(ts.build_error, "");
  const OrientedBox b = oriented_boxes(s, ts.world)[0];
  const std::array<glm::dvec3, 8> corners = skel::box_corners_world(s.joints[0], ts.world[0]);
  const glm::dvec3 centre = b.to_world(b.centre_local());
  // The turned long axis is (cos 30°, sin 30°, 0).
  EXPECT_LT(max_abs_diff(b.face_normal(0, 1), {std::cos(kPi / 6), std::sin(kPi / 6), 0}), 1e-12);
  for (int f = 0; f < 6; ++f) {
    SCOPED_TRACE("face " + std::to_string(f));
    const int axis = f / 2, side = f % 2;
    const glm::dvec3 n = b.face_normal(axis, side);
    const glm::dvec3 face_centre = b.to_world(b.face_centre_local(axis, side));
    const double away = 5.0;
    const EmbreeHit h = intersect(ts.sc.root.get(), face_centre + n * away, -n);
    ASSERT_TRUE(h.hit);
    EXPECT_EQ(h.inst, 0u);
    EXPECT_NEAR(h.t, away, kRelDistanceTol * away);
    ASSERT_LT(h.prim, 6u);
    const glm::dvec3 hn(ts.sc.joint_normal(h.inst, h.prim));
    EXPECT_NEAR(glm::length(hn), 1.0, 1e-6);
    EXPECT_GT(glm::dot(hn, face_centre - centre), 0.0);
    // The face's two edge directions, from the world corners on that face.
    const int base = side ? (1 << axis) : 0;
    for (int e = 1; e <= 2; ++e) {
      const int other = (axis + e) % 3;
      const glm::dvec3 edge = glm::normalize(corners[base | (1 << other)] - corners[base]);
      EXPECT_NEAR(glm::dot(hn, edge), 0.0, kNormalTol) << "edge along local axis " << other;
    }
    EXPECT_LT(max_abs_diff(hn, n), kNormalTol);
  }
}

}  // namespace

// ---------------------------------------------------------------------------
// 6. What a joint draws: its box turned by orient, or bones

namespace {

// A box 1 long on the joint's y, orient turning y onto +x (x' = y, y' = -x).
skel::Skeleton turned_bar() {
  skel::Skeleton s = one_box({0, 0, 0}, {0, 0, 0}, {-0.03, 0, -0.03}, {0.03, 1, 0.03});
  s.joints[0].orient = glm::dmat3(glm::dvec3(0, -1, 0), glm::dvec3(1, 0, 0), glm::dvec3(0, 0, 1));
  return s;
}

}  // namespace

// The turned bar lies along x from 0 to 1 at y = 0: a ray down -z through
// (0.5, 0) meets its front face at z = 0.03, one through (0, 0.5) (the
// unturned bar) meets nothing; the same at mid-shutter with two time steps,
// which go through the quaternion path.
TEST(EmbreeScene, AnOrientedBoxIsHitWhereOrientTurnsIt) {
  const skel::Skeleton s = turned_bar();
  for (int steps : {1, 2}) {
    SCOPED_TRACE("time steps " + std::to_string(steps));
    scene::EmbreeDevice device;
    scene::SkeletonScene sc;
    scene::SceneOptions options{false};
    options.time_steps = steps;
    const scene::PoseSteps world(size_t(steps), skel::world_from_joints(s, skel::rest_pose(s)));
    ASSERT_EQ(scene::build_scene(device, s, world, options, sc), "");
    const scene::RayHit on = scene::cast_ray(sc.root.get(), {0.5f, 0.0f, 5.0f}, {0, 0, -1}, 0.0f, 0.5f);
    ASSERT_TRUE(on.hit);
    EXPECT_NEAR(on.t, 5 - 0.03, 1e-5);
    EXPECT_EQ(on.inst, 0u);
    // Its front face's normal is +z, turned or not.
    EXPECT_LT(max_abs_diff(glm::dvec3(sc.joint_normal(on.inst, on.prim)), {0, 0, 1}), 1e-6);
    EXPECT_FALSE(scene::cast_ray(sc.root.get(), {0.0f, 0.5f, 5.0f}, {0, 0, -1}, 0.0f, 0.5f).hit);
    EXPECT_NEAR(sc.bounds.max.x, 1, 1e-12);
    EXPECT_NEAR(sc.bounds.max.y, 0.03, 1e-12);
  }
}

// A box-less file draws bones: a ray through the root's bone to its child
// `b` picks the root; the ground comes after the pieces, not the joints.
TEST(EmbreeScene, BonesArePiecesOfTheirJointAndTheGroundFollowsThem) {
  const std::optional<skel::Skeleton> s = load_text(
      "balljoint root {\n balljoint a { offset 0 1 0 }\n balljoint b { offset 2 0 0 }\n}\n", "bones.skel");
  ASSERT_TRUE(s);
  ASSERT_EQ(s->shape, skel::JointShape::kBones);
  TestScene ts(*s, scene::SceneOptions{true});
  ASSERT_EQ(ts.build_error, "");
  // Pieces: root to a, root to b, a's tip, b's tip.
  ASSERT_EQ(ts.sc.piece_count, 4);
  EXPECT_EQ(ts.sc.joint_count, 3);
  EXPECT_EQ(ts.sc.ground_geom_id(), 4u);
  // The bone to b runs along x from 0 to 2, 0.1 thick each side.
  const EmbreeHit bone = intersect(ts.sc.root.get(), {1, 0, 5}, {0, 0, -1});
  ASSERT_TRUE(bone.hit);
  EXPECT_NEAR(bone.t, 5 - 0.1, 1e-5);
  EXPECT_EQ(ts.sc.joint_of(bone.inst), 0u);
  EXPECT_EQ(scene::pick_joint(ts.sc, {1, 0, 5}, {0, 0, -1}), 0);
  // b's tip cube (half side 0.2) is joint b's.
  EXPECT_EQ(scene::pick_joint(ts.sc, {2.15f, 0, 5}, {0, 0, -1}), 2);
  // Straight down beside the bones: the ground.
  const EmbreeHit ground = intersect(ts.sc.root.get(), {1, 0.5, 1}, {0, -1, 0});
  ASSERT_TRUE(ground.hit);
  EXPECT_EQ(ground.geom, ts.sc.ground_geom_id());
  EXPECT_EQ(ts.device.error(), "");
}
