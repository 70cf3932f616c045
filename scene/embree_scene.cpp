#include "scene/embree_scene.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>
#include <glm/gtc/quaternion.hpp>

namespace scene {
namespace {

// The unit cube's corners (bit 0: x, bit 1: y, bit 2: z) and its six faces,
// in the order -x, +x, -y, +y, -z, +z, each wound counter-clockwise seen
// from outside.
constexpr unsigned kCubeQuads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                       {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
const glm::vec3 kCubeNormals[6] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};

RTCGeometry new_quads(RTCDevice device, const std::vector<glm::vec3>& vertices,
                      const std::vector<std::array<unsigned, 4>>& quads) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_QUAD);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), vertices.size()));
  for (size_t i = 0; i < vertices.size(); ++i) {
    v[3 * i] = vertices[i].x;
    v[3 * i + 1] = vertices[i].y;
    v[3 * i + 2] = vertices[i].z;
  }
  auto* q = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4,
                                                           4 * sizeof(unsigned), quads.size()));
  for (size_t i = 0; i < quads.size(); ++i) std::copy(quads[i].begin(), quads[i].end(), q + 4 * i);
  rtcCommitGeometry(g);
  return g;
}

// A committed scene holding one geometry.
SceneHandle prototype_scene(RTCDevice device, RTCGeometry g) {
  RTCScene s = rtcNewScene(device);
  rtcAttachGeometry(s, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(s);
  return SceneHandle(s);
}

SceneHandle unit_box(RTCDevice device) {
  std::vector<glm::vec3> corners(8);
  for (int k = 0; k < 8; ++k) corners[k] = {float(k & 1), float((k >> 1) & 1), float((k >> 2) & 1)};
  std::vector<std::array<unsigned, 4>> quads;
  for (const auto& f : kCubeQuads) quads.push_back({f[0], f[1], f[2], f[3]});
  return prototype_scene(device, new_quads(device, corners, quads));
}

// The unit square in the plane `axis` = 0.
SceneHandle unit_square(RTCDevice device, int axis) {
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  std::vector<glm::vec3> corners(4, glm::vec3(0));
  corners[1][u] = 1;
  corners[2][u] = 1;
  corners[2][v] = 1;
  corners[3][v] = 1;
  return prototype_scene(device, new_quads(device, corners, {{0, 1, 2, 3}}));
}

}  // namespace

EmbreeDevice::EmbreeDevice() {
  device_ = rtcNewDevice(nullptr);
  if (!device_) {
    error_ = "cannot create an Embree device";
    return;
  }
  rtcSetDeviceErrorFunction(device_, &EmbreeDevice::on_error, this);
}

EmbreeDevice::~EmbreeDevice() {
  if (device_) rtcReleaseDevice(device_);
}

void EmbreeDevice::on_error(void* self, RTCError code, const char* message) {
  auto* d = static_cast<EmbreeDevice*>(self);
  if (d->error_.empty()) d->error_ = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

SceneHandle& SceneHandle::operator=(SceneHandle&& o) noexcept {
  if (this != &o) {
    reset();
    scene_ = o.scene_;
    o.scene_ = nullptr;
  }
  return *this;
}

void SceneHandle::reset() {
  if (scene_) rtcReleaseScene(scene_);
  scene_ = nullptr;
}

glm::dmat4 instance_transform(const skel::BoxPiece& j, const glm::dmat4& w) {
  const glm::dmat4 wo = w * glm::dmat4(j.orient);
  glm::dmat4 m = wo;
  const glm::dvec3 size = j.box_max - j.box_min;
  // W · O · T(box_min) · S(size): translate column gets W · O · box_min.
  m[3] = wo * glm::dvec4(j.box_min, 1.0);
  for (int a = 0; a < 3; ++a) m[a] = wo[a] * (size[a] > 0.0 ? size[a] : 1.0);
  return m;
}

namespace {

// Sets a piece's instance transform at every step (`i` its joint), and its
// face normals (from the middle step: shading within a shutter uses one normal).
void place_instance(RTCGeometry inst, const skel::BoxPiece& j, const PoseSteps& world, size_t i, int flat_axis,
                    std::array<glm::vec3, 6>& normals) {
  const int steps = int(world.size());
  for (int step = 0; step < steps; ++step) {
    const glm::dmat4 m = instance_transform(j, world[size_t(step)][i]);
    if (steps == 1) {
      float xfm[12];
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 3; ++r) xfm[3 * c + r] = float(m[c][r]);
      rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
    } else {
      // M = T(t) · R · O · [S(size) + shift(box_min)]: Embree interpolates
      // the rotation R · O as a quaternion, the rest linearly.
      const glm::dmat4& w = world[size_t(step)][i];
      const glm::dvec3 size = j.box_max - j.box_min;
      const glm::dquat q = glm::quat_cast(glm::dmat3(w) * j.orient);
      RTCQuaternionDecomposition qd;
      rtcInitQuaternionDecomposition(&qd);
      qd.scale_x = float(size.x > 0 ? size.x : 1.0);
      qd.scale_y = float(size.y > 0 ? size.y : 1.0);
      qd.scale_z = float(size.z > 0 ? size.z : 1.0);
      qd.shift_x = float(j.box_min.x);
      qd.shift_y = float(j.box_min.y);
      qd.shift_z = float(j.box_min.z);
      qd.quaternion_r = float(q.w);
      qd.quaternion_i = float(q.x);
      qd.quaternion_j = float(q.y);
      qd.quaternion_k = float(q.z);
      qd.translation_x = float(w[3][0]);
      qd.translation_y = float(w[3][1]);
      qd.translation_z = float(w[3][2]);
      rtcSetGeometryTransformQuaternion(inst, unsigned(step), &qd);
    }
  }
  // Normals go through the inverse transpose: boxes scale non-uniformly.
  const glm::dmat4 m = instance_transform(j, world[world.size() / 2][i]);
  const glm::dmat3 normal_from_object = glm::transpose(glm::inverse(glm::dmat3(m)));
  if (flat_axis < 0) {
    for (int f = 0; f < 6; ++f)
      normals[f] = glm::vec3(glm::normalize(normal_from_object * glm::dvec3(kCubeNormals[f])));
  } else {
    glm::dvec3 n(0);
    n[flat_axis] = 1;
    normals[0] = glm::vec3(glm::normalize(normal_from_object * n));
  }
}

// -1 for a box with volume, the axis of a flat one, -2 for one with no area.
int flat_axis_of(const skel::BoxPiece& j) {
  const glm::dvec3 size = j.box_max - j.box_min;
  const int zero_axes = (size.x <= 0) + (size.y <= 0) + (size.z <= 0);
  if (zero_axes >= 2) return -2;
  for (int a = 0; a < 3; ++a)
    if (size[a] <= 0) return a;
  return -1;
}

}  // namespace

std::string build_scene(const EmbreeDevice& device, const skel::Skeleton& skeleton,
                        const std::vector<glm::dmat4>& world, const SceneOptions& options, SkeletonScene& out) {
  SceneOptions one = options;
  one.time_steps = 1;
  return build_scene(device, skeleton, PoseSteps{world}, one, out);
}

std::string build_scene(const EmbreeDevice& device, const skel::Skeleton& skeleton, const PoseSteps& world,
                        const SceneOptions& options, SkeletonScene& out) {
  RTCDevice dev = device.get();
  if (!dev) return device.error();
  if (world.empty() || int(world.size()) != std::max(1, options.time_steps)) return "internal: wrong number of pose steps";
  out = SkeletonScene{};
  out.prototypes[0] = unit_box(dev);
  for (int a = 0; a < 3; ++a) out.prototypes[1 + a] = unit_square(dev, a);
  out.root = SceneHandle(rtcNewScene(dev));
  RTCScene root = out.root.get();
  // Sequences rebuild the top level every frame: a fast, low-quality
  // dynamic build. A still is built once: the best tree Embree makes.
  if (options.dynamic) {
    rtcSetSceneFlags(root, RTC_SCENE_FLAG_DYNAMIC);
    rtcSetSceneBuildQuality(root, RTC_BUILD_QUALITY_LOW);
  } else {
    rtcSetSceneBuildQuality(root, RTC_BUILD_QUALITY_HIGH);
  }
  const skel::DrawnShape shape(skeleton);
  out.joint_count = static_cast<int>(skeleton.joints.size());
  out.piece_count = static_cast<int>(shape.piece_count());
  if (shape.shape() == skel::JointShape::kBones) {
    out.piece_joint.resize(shape.piece_count());
    for (size_t i = 0; i < shape.piece_count(); ++i) out.piece_joint[i] = int(shape.joint_of(i));
  }
  out.time_steps = int(world.size());
  out.face_normals.assign(shape.piece_count(), {});
  out.bounds = skel::skeleton_bounds(skeleton, world[0]);
  out.has_boxes = options.boxes;

  for (size_t i = 0; i < shape.piece_count() && options.boxes; ++i) {
    const skel::BoxPiece j = shape.piece(i);
    const int flat_axis = flat_axis_of(j);
    if (flat_axis == -2) continue;  // a line or a point: nothing to see
    RTCGeometry inst = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(inst, out.prototypes[flat_axis + 1].get());
    rtcSetGeometryTimeStepCount(inst, unsigned(out.time_steps));
    rtcSetGeometryMask(inst, kMaskBoxes);
    place_instance(inst, j, world, shape.joint_of(i), flat_axis, out.face_normals[i]);
    rtcCommitGeometry(inst);
    rtcAttachGeometryByID(root, inst, static_cast<unsigned>(i));
    rtcReleaseGeometry(inst);
  }
  if (options.skin) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    out.skin = std::make_unique<SkinSurface>(*options.skin, out.time_steps);
    out.skin->skin(world);
    out.skin_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    RTCGeometry mesh = out.skin->make_geometry(dev, options.dynamic);
    rtcSetGeometryMask(mesh, kMaskSkin);
    rtcCommitGeometry(mesh);
    rtcAttachGeometryByID(root, mesh, out.skin_geom_id());
    rtcReleaseGeometry(mesh);
  }

  const skel::Bounds fit = options.fit_bounds ? *options.fit_bounds : out.bounds;
  const glm::dvec3 extent = fit.empty() ? glm::dvec3(1) : fit.extent();
  const double size = std::max({extent.x, extent.y, extent.z, 1e-6});
  out.scale = float(size);
  if (options.ground && !fit.empty()) {
    out.has_ground = true;
    out.ground_y = float(fit.min.y - 0.004 * size);
    const glm::dvec3 c = fit.center();
    const float r = float(60.0 * size);
    const float y = out.ground_y;
    const float cx = float(c.x), cz = float(c.z);
    out.ground_x = cx;
    out.ground_z = cz;
    out.ground_half = r;
    std::vector<glm::vec3> v = {{cx - r, y, cz - r}, {cx - r, y, cz + r}, {cx + r, y, cz + r}, {cx + r, y, cz - r}};
    RTCGeometry ground = new_quads(dev, v, {{0, 1, 2, 3}});
    rtcSetGeometryMask(ground, kMaskGround);
    rtcCommitGeometry(ground);
    rtcAttachGeometryByID(root, ground, out.ground_geom_id());
    rtcReleaseGeometry(ground);
  }
  const auto c0 = std::chrono::steady_clock::now();
  rtcCommitScene(root);
  out.commit_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  return device.error();
}

std::string update_scene(const EmbreeDevice& device, const skel::Skeleton& skeleton, const PoseSteps& world,
                         SkeletonScene& scene) {
  if (int(world.size()) != scene.time_steps) return "internal: wrong number of pose steps";
  RTCScene root = scene.root.get();
  const skel::DrawnShape shape(skeleton);
  if (int(shape.piece_count()) != scene.piece_count) return "internal: the skeleton's pieces changed";
  for (size_t i = 0; i < shape.piece_count() && scene.has_boxes; ++i) {
    const skel::BoxPiece piece = shape.piece(i);
    const int flat_axis = flat_axis_of(piece);
    if (flat_axis == -2) continue;
    RTCGeometry inst = rtcGetGeometry(root, unsigned(i));
    place_instance(inst, piece, world, shape.joint_of(i), flat_axis, scene.face_normals[i]);
    rtcCommitGeometry(inst);
  }
  using Clock = std::chrono::steady_clock;
  scene.commit_seconds = 0;
  if (scene.skin) {
    const auto t0 = Clock::now();
    scene.skin->skin(world);
    const auto t1 = Clock::now();
    scene.skin->update_geometry(rtcGetGeometry(root, scene.skin_geom_id()));
    scene.skin_seconds = std::chrono::duration<double>(t1 - t0).count();
    scene.commit_seconds = std::chrono::duration<double>(Clock::now() - t1).count();
  }
  scene.bounds = skel::skeleton_bounds(skeleton, world[0]);
  const auto c0 = Clock::now();
  rtcCommitScene(root);
  scene.commit_seconds += std::chrono::duration<double>(Clock::now() - c0).count();
  return device.error();
}

RayHit cast_ray(RTCScene s, const glm::vec3& org, const glm::vec3& dir, float tnear, float time, unsigned mask) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray.org_x = org.x;
  rh.ray.org_y = org.y;
  rh.ray.org_z = org.z;
  rh.ray.dir_x = dir.x;
  rh.ray.dir_y = dir.y;
  rh.ray.dir_z = dir.z;
  rh.ray.tnear = tnear;
  rh.ray.tfar = INFINITY;
  rh.ray.time = time;
  rh.ray.mask = mask;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(s, &ctx, &rh);
  RayHit h;
  h.hit = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
  h.t = rh.ray.tfar;
  h.geom = rh.hit.geomID;
  h.inst = rh.hit.instID[0];
  h.prim = rh.hit.primID;
  h.u = rh.hit.u;
  h.v = rh.hit.v;
  return h;
}

int pick_joint(const SkeletonScene& scene, const glm::vec3& org, const glm::vec3& dir) {
  const RayHit h = cast_ray(scene.root.get(), org, dir);
  if (!h.hit) return -1;
  if (h.inst != RTC_INVALID_GEOMETRY_ID && h.inst < unsigned(scene.piece_count)) return int(scene.joint_of(h.inst));
  if (scene.skin && h.geom == scene.skin_geom_id()) return scene.skin->dominant_joint(h.prim, h.u, h.v).joint;
  return -1;
}

}  // namespace scene
