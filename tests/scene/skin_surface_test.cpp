// Tests of scene/skin_surface and the skinned mesh in the Embree scene: rays
// aimed at skinned vertices must meet the mesh there, from the outside,
// after refits and across the shutter. Expected points come from the mesh's
// own vertices moved by hand (a rigid shift of the root moves every vertex
// by that shift); orientation from the file's counter-clockwise winding.
#include "scene/skin_surface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/geometric.hpp>

#include "scene/embree_scene.h"
#include "skel/forward_kinematics.h"
#include "skel/skin.h"
#include "tests/embree_support.h"
#include "tests/test_support.h"

namespace {

using test_support::data_file;

struct Wasp {
  skel::Skeleton skeleton;
  skel::SkinMesh mesh;
};

std::optional<Wasp> load_wasp() {
  std::optional<skel::Skeleton> s = test_support::load_sample("wasp.skel");
  skel::Diagnostics diag;
  std::optional<skel::SkinMesh> m = skel::load_skin(data_file("wasp.skin"), {}, diag);
  EXPECT_TRUE(m) << test_support::all_messages(diag);
  if (!s || !m) return std::nullopt;
  EXPECT_EQ(skel::check_skin(*m, *s), "");
  return Wasp{std::move(*s), std::move(*m)};
}

// Only the mesh: no boxes, no ground in the way.
scene::SceneOptions mesh_only(const skel::SkinMesh& mesh, bool dynamic = false) {
  scene::SceneOptions o;
  o.ground = false;
  o.boxes = false;
  o.skin = &mesh;
  o.dynamic = dynamic;
  return o;
}

using Hit = test_support::RayHit;

Hit trace(RTCScene s, const glm::vec3& org, const glm::vec3& dir, float time = 0, unsigned mask = scene::kMaskAll) {
  return test_support::cast_ray(s, org, dir, 0.0f, time, mask);
}

// The bind-pose normal of vertex v, skinned: what skin_vertices gives (its
// maths is checked by hand in skin_test).
struct Posed {
  std::vector<glm::vec3> p, n;
};

Posed pose(const skel::SkinMesh& mesh, const std::vector<glm::dmat4>& world) {
  Posed out;
  skel::skin_vertices(mesh, world, out.p, out.n);
  return out;
}

// Vertices of two-sided sheets (the wasp's wings): another vertex at the
// same place with the opposite normal. A ray cannot tell which of two
// coincident triangles it met, so these are left out of the aiming tests.
std::vector<bool> sheet_vertices(const std::vector<glm::vec3>& p, const std::vector<glm::vec3>& n) {
  std::vector<bool> out(p.size(), false);
  for (size_t a = 0; a < p.size(); ++a)
    for (size_t b = 0; b < p.size(); ++b)
      if (a != b && glm::length(p[a] - p[b]) < 1e-5f && glm::dot(n[a], n[b]) < -0.99f) out[a] = true;
  return out;
}

// Rays from `standoff` outside sampled vertices, along minus the vertex
// normal, aimed at a point 1% of the way from the vertex toward the centre
// of one of its triangles (inside that triangle, not on an edge, where a
// ray's hit is ambiguous): how many meet the mesh within `tol` of that
// point, and how many of those on a triangle seen from outside (its
// counter-clockwise normal facing the ray).
struct Aimed {
  int tried = 0, at_target = 0, front = 0;
};

Aimed aim_at_vertices(RTCScene s, const skel::SkinMesh& mesh, const std::vector<glm::vec3>& p,
                      const std::vector<glm::vec3>& n, const glm::vec3& shift, float time, float standoff, float tol) {
  const std::vector<bool> sheet = sheet_vertices(p, n);
  std::vector<int> first_triangle(p.size(), -1);
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int v : mesh.triangles[t])
      if (first_triangle[size_t(v)] < 0) first_triangle[size_t(v)] = int(t);
  Aimed a;
  for (size_t v = 0; v < p.size(); v += 7) {
    if (sheet[v] || first_triangle[v] < 0) continue;
    const auto& tri = mesh.triangles[size_t(first_triangle[v])];
    const glm::vec3 centre = (p[size_t(tri[0])] + p[size_t(tri[1])] + p[size_t(tri[2])]) / 3.0f;
    const glm::vec3 target = p[v] + 0.01f * (centre - p[v]) + shift;
    const glm::vec3 dir = -n[v];
    const Hit h = trace(s, target - dir * standoff, dir, time);
    ++a.tried;
    if (!h.hit || glm::length(target - dir * standoff + dir * float(h.t) - target) > tol) continue;
    ++a.at_target;
    const auto& hit_tri = mesh.triangles[h.prim];
    const glm::vec3 outward =
        glm::cross(p[size_t(hit_tri[1])] - p[size_t(hit_tri[0])], p[size_t(hit_tri[2])] - p[size_t(hit_tri[0])]);
    if (glm::dot(outward, dir) < 0) ++a.front;
  }
  return a;
}

TEST(SkinScene, RaysTowardSkinnedVerticesMeetTheMeshThereFromOutside) {
  auto w = load_wasp();
  ASSERT_TRUE(w);
  const auto world = skel::world_from_joints(w->skeleton, skel::rest_pose(w->skeleton));
  scene::EmbreeDevice device;
  scene::SkeletonScene sc;
  ASSERT_EQ(scene::build_scene(device, w->skeleton, world, mesh_only(w->mesh), sc), "");
  ASSERT_TRUE(sc.skin);
  const Posed posed = pose(w->mesh, world);
  // 5 mm outside the surface of a wasp about 3 units long: another part of
  // the mesh is rarely that close.
  const Aimed a = aim_at_vertices(sc.root.get(), w->mesh, posed.p, posed.n, glm::vec3(0), 0, 0.005f, 1e-4f);
  EXPECT_GT(a.tried, 60);
  EXPECT_GE(a.at_target, a.tried * 95 / 100) << "rays that met the mesh within 1e-4 of their target";
  EXPECT_EQ(a.front, a.at_target) << "every such hit is on a triangle facing the ray: normals point outward";
}

TEST(SkinScene, ShadingNormalIsTheVertexNormalAtACorner) {
  auto w = load_wasp();
  ASSERT_TRUE(w);
  const auto world = skel::world_from_joints(w->skeleton, skel::rest_pose(w->skeleton));
  scene::SkinSurface surface(w->mesh, 1);
  surface.skin({world});
  const Posed posed = pose(w->mesh, world);
  for (unsigned t : {0u, 100u, 1000u}) {
    const auto& tri = w->mesh.triangles[t];
    const glm::vec3 at0 = surface.normal_at(t, 0, 0, 0, glm::vec3(0));
    const glm::vec3 at1 = surface.normal_at(t, 1, 0, 0, glm::vec3(0));
    const glm::vec3 at2 = surface.normal_at(t, 0, 1, 0, glm::vec3(0));
    EXPECT_LT(glm::length(at0 - posed.n[size_t(tri[0])]), 1e-5f);
    EXPECT_LT(glm::length(at1 - posed.n[size_t(tri[1])]), 1e-5f);
    EXPECT_LT(glm::length(at2 - posed.n[size_t(tri[2])]), 1e-5f);
    const glm::vec3 mid = surface.normal_at(t, 0.5f, 0.5f, 0, glm::vec3(0));
    const glm::vec3 want = glm::normalize(posed.n[size_t(tri[1])] + posed.n[size_t(tri[2])]);
    EXPECT_LT(glm::length(mid - want), 1e-5f) << "halfway along edge 1-2: the normalized mean";
  }
}

// Moves the whole skeleton by `by` (the root's offset): every vertex must
// move by exactly that.
std::vector<glm::dmat4> shifted_world(skel::Skeleton s, const glm::dvec3& by) {
  for (skel::Joint& j : s.joints)
    if (j.parent < 0) j.offset += by;
  return skel::world_from_joints(s, skel::rest_pose(s));
}

TEST(SkinScene, UpdateRefitsTheMeshToTheNewPose) {
  auto w = load_wasp();
  ASSERT_TRUE(w);
  const auto world = skel::world_from_joints(w->skeleton, skel::rest_pose(w->skeleton));
  scene::EmbreeDevice device;
  scene::SkeletonScene sc;
  ASSERT_EQ(scene::build_scene(device, w->skeleton, world, mesh_only(w->mesh, true), sc), "");
  const Posed before = pose(w->mesh, world);
  const glm::dvec3 shift(0.5, 2.0, -1.0);
  ASSERT_EQ(scene::update_scene(device, w->skeleton, {shifted_world(w->skeleton, shift)}, sc), "");
  const Aimed moved = aim_at_vertices(sc.root.get(), w->mesh, before.p, before.n, glm::vec3(shift), 0, 0.005f, 1e-4f);
  EXPECT_GE(moved.at_target, moved.tried * 95 / 100) << "the mesh is where the shifted vertices are";
  const Aimed old = aim_at_vertices(sc.root.get(), w->mesh, before.p, before.n, glm::vec3(0), 0, 0.005f, 1e-4f);
  EXPECT_EQ(old.at_target, 0) << "and no longer where they were";
  for (size_t v = 0; v < before.p.size(); v += 50)
    EXPECT_LT(glm::length(sc.skin->positions(0)[v] - (before.p[v] + glm::vec3(shift))), 1e-5f) << v;
}

TEST(SkinScene, MotionBlurMovesTheMeshAcrossTheShutter) {
  auto w = load_wasp();
  ASSERT_TRUE(w);
  const auto world = skel::world_from_joints(w->skeleton, skel::rest_pose(w->skeleton));
  const glm::dvec3 shift(0, 0, 3.0);  // well clear of the wasp's own size along z
  scene::SceneOptions o = mesh_only(w->mesh);
  o.time_steps = 2;
  scene::EmbreeDevice device;
  scene::SkeletonScene sc;
  ASSERT_EQ(scene::build_scene(device, w->skeleton, scene::PoseSteps{world, shifted_world(w->skeleton, shift)}, o, sc),
            "");
  const Posed p = pose(w->mesh, world);
  const Aimed start = aim_at_vertices(sc.root.get(), w->mesh, p.p, p.n, glm::vec3(0), 0.0f, 0.005f, 1e-4f);
  const Aimed end = aim_at_vertices(sc.root.get(), w->mesh, p.p, p.n, glm::vec3(shift), 1.0f, 0.005f, 1e-4f);
  const Aimed mid = aim_at_vertices(sc.root.get(), w->mesh, p.p, p.n, glm::vec3(shift * 0.5), 0.5f, 0.005f, 1e-4f);
  EXPECT_GE(start.at_target, start.tried * 95 / 100) << "time 0: the first pose";
  EXPECT_GE(end.at_target, end.tried * 95 / 100) << "time 1: the second";
  EXPECT_GE(mid.at_target, mid.tried * 95 / 100) << "time 0.5: halfway (vertices move linearly)";
  EXPECT_EQ(aim_at_vertices(sc.root.get(), w->mesh, p.p, p.n, glm::vec3(0), 1.0f, 0.005f, 1e-4f).at_target, 0);
}

TEST(SkinScene, BoxesGroundAndSkinCarryTheirMasks) {
  auto w = load_wasp();
  ASSERT_TRUE(w);
  const auto world = skel::world_from_joints(w->skeleton, skel::rest_pose(w->skeleton));
  scene::SceneOptions o = mesh_only(w->mesh);
  o.ground = true;
  o.boxes = true;
  scene::EmbreeDevice device;
  scene::SkeletonScene sc;
  ASSERT_EQ(scene::build_scene(device, w->skeleton, world, o, sc), "");
  RTCScene root = sc.root.get();
  // Straight down through the middle of the wasp: the body's mesh, the
  // root's box and the ground all lie on the way.
  const skel::Bounds b = sc.bounds;
  const glm::vec3 top(b.center().x, b.max.y + 1.0, b.center().z), down(0, -1, 0);
  const Hit all = trace(root, top, down);
  const Hit skin = trace(root, top, down, 0, scene::kMaskSkin);
  const Hit boxes = trace(root, top, down, 0, scene::kMaskBoxes);
  const Hit ground = trace(root, top, down, 0, scene::kMaskGround);
  ASSERT_TRUE(skin.hit && boxes.hit && ground.hit && all.hit);
  EXPECT_EQ(skin.geom, sc.skin_geom_id());
  EXPECT_EQ(skin.inst, RTC_INVALID_GEOMETRY_ID);
  EXPECT_NE(boxes.inst, RTC_INVALID_GEOMETRY_ID) << "a joint's box instance";
  EXPECT_EQ(ground.geom, sc.ground_geom_id());
  EXPECT_NEAR(ground.t, top.y - sc.ground_y, 1e-4);
  EXPECT_FLOAT_EQ(all.t, std::min(skin.t, boxes.t)) << "unmasked rays see the nearest of them";
}

// ------------------------------------------------------------ dominant joint

// One triangle: corner 0 all joint 0, corner 1 all joint 1, corner 2 split
// 0.6 joint 1 and 0.4 joint 2.
skel::SkinMesh one_triangle() {
  skel::SkinMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  m.influence_begin = {0, 1, 2, 4};
  m.influences = {{0, 1.0f}, {1, 1.0f}, {1, 0.6f}, {2, 0.4f}};
  m.triangles = {{0, 1, 2}};
  m.bindings.assign(3, glm::dmat4(1.0));
  return m;
}

TEST(SkinSurface, DominantJointIsTheLargestInterpolatedWeight) {
  const skel::SkinMesh m = one_triangle();
  scene::SkinSurface s(m, 1);
  // Barycentrics (1-u-v, u, v) weigh corners 0, 1, 2.
  EXPECT_EQ(s.dominant_joint(0, 0, 0).joint, 0);  // corner 0
  EXPECT_EQ(s.dominant_joint(0, 1, 0).joint, 1);  // corner 1
  EXPECT_EQ(s.dominant_joint(0, 0, 1).joint, 1);  // corner 2: 0.6 beats 0.4
  // Centre: joint 0 1/3, joint 1 1/3 + 0.2, joint 2 0.4/3.
  const scene::JointWeight c = s.dominant_joint(0, 1.0f / 3, 1.0f / 3);
  EXPECT_EQ(c.joint, 1);
  EXPECT_NEAR(c.weight, 1.0 / 3 + 0.6 / 3, 1e-6);
  // (0.6, 0.2, 0.2): joint 0 0.6, joint 1 0.2 + 0.12.
  EXPECT_EQ(s.dominant_joint(0, 0.2f, 0.2f).joint, 0);
  // (0.25, 0.25, 0.5): joint 0 0.25, joint 1 0.25 + 0.3, joint 2 0.2.
  EXPECT_EQ(s.dominant_joint(0, 0.25f, 0.5f).joint, 1);
}

TEST(SkinSurface, DominantJointTieGoesToTheLowerIndex) {
  skel::SkinMesh m = one_triangle();
  m.influences = {{0, 1.0f}, {1, 1.0f}, {2, 0.5f}, {1, 0.5f}};  // corner 2: joints 2 and 1, half each
  scene::SkinSurface s(m, 1);
  EXPECT_EQ(s.dominant_joint(0, 0, 1).joint, 1);
}

TEST(SkinSurface, TexcoordIsInterpolatedByBarycentrics) {
  skel::SkinMesh m = one_triangle();
  m.texcoords = {{0, 0}, {1, 0}, {0, 1}};
  scene::SkinSurface s(m, 1);
  const glm::vec2 t = s.texcoord_at(0, 0.25f, 0.5f);
  EXPECT_NEAR(t.x, 0.25, 1e-6);
  EXPECT_NEAR(t.y, 0.5, 1e-6);
  m.texcoords.clear();
  scene::SkinSurface bare(m, 1);
  EXPECT_EQ(bare.texcoord_at(0, 0.25f, 0.5f), glm::vec2(0));
}

TEST(SkinSurface, TriangleAtInterpolatesBetweenSteps) {
  const skel::SkinMesh m = one_triangle();
  scene::SkinSurface s(m, 3);
  glm::dmat4 up(1.0);
  up[3] = glm::dvec4(0, 0, 4, 1);  // every joint 4 up in z
  glm::dmat4 more(1.0);
  more[3] = glm::dvec4(0, 0, 12, 1);
  const std::vector<glm::dmat4> a(3, glm::dmat4(1.0)), b(3, up), c(3, more);
  s.skin({a, b, c});
  glm::vec3 p[3], n[3];
  s.triangle_at(0, 0.25f, p, n);  // halfway between steps 0 and 1
  EXPECT_NEAR(p[1].z, 2.0, 1e-6);
  EXPECT_NEAR(p[1].x, 1.0, 1e-6);
  s.triangle_at(0, 0.75f, p, n);  // halfway between steps 1 and 2
  EXPECT_NEAR(p[2].z, 8.0, 1e-6);
  s.triangle_at(0, 1.0f, p, n);
  EXPECT_NEAR(p[0].z, 12.0, 1e-6);
}

}  // namespace
