// The Embree scene of a posed skeleton: one box prototype, one instance per drawn piece.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "scene/skin_surface.h"
#include "skel/drawn_shape.h"
#include "skel/forward_kinematics.h"

namespace scene {

// Owns an RTCDevice; Embree errors are recorded, never thrown.
class EmbreeDevice {
 public:
  EmbreeDevice();
  ~EmbreeDevice();
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;

  RTCDevice get() const { return device_; }
  // The first error Embree reported, empty if none.
  const std::string& error() const { return error_; }

 private:
  static void on_error(void* self, RTCError code, const char* message);
  RTCDevice device_ = nullptr;
  std::string error_;
};

// Owns an RTCScene reference.
class SceneHandle {
 public:
  SceneHandle() = default;
  explicit SceneHandle(RTCScene s) : scene_(s) {}
  ~SceneHandle() { reset(); }
  SceneHandle(SceneHandle&& o) noexcept : scene_(o.scene_) { o.scene_ = nullptr; }
  SceneHandle& operator=(SceneHandle&& o) noexcept;
  SceneHandle(const SceneHandle&) = delete;
  SceneHandle& operator=(const SceneHandle&) = delete;

  RTCScene get() const { return scene_; }
  void reset();

 private:
  RTCScene scene_ = nullptr;
};

// Geometry masks: which rays see which surfaces (Embree ray masks).
constexpr unsigned kMaskBoxes = 1;
constexpr unsigned kMaskGround = 2;
constexpr unsigned kMaskSkin = 4;
constexpr unsigned kMaskAll = 0xFFFFFFFFu;

// Options of build_scene.
struct SceneOptions {
  bool ground = true;   // a large ground plane just below the skeleton
  int time_steps = 1;   // instance transforms per frame; > 1 is motion blur over the shutter
  bool dynamic = false; // the transforms will be updated (sequences): a faster, refittable build
  // Bounds the ground (height, size) and ray offsets are fitted to; by default
  // the skeleton's own. A sequence passes the bounds over all its frames so
  // the ground stays put.
  std::optional<skel::Bounds> fit_bounds = std::nullopt;
  // A skinned mesh riding on the skeleton (must outlive the scene), and
  // whether the joint boxes are drawn as well.
  const skel::SkinMesh* skin = nullptr;
  bool boxes = true;
};

// The committed scene. Geometry ID i of the root scene is the instance of
// drawn piece i (skel::DrawnShape: joint i's box, or one of its bones), so a
// hit's instID[0] is the piece and joint_of() its joint; the ground, if any,
// is geometry `piece_count` of the root scene and the skinned mesh, if any,
// geometry `piece_count + 1` (instID[0] invalid on both). Boxes, ground and
// mesh carry the masks kMaskBoxes, kMaskGround and kMaskSkin.
struct SkeletonScene {
  SceneHandle root;
  std::array<SceneHandle, 4> prototypes;  // unit box; flat squares normal to x, y, z
  int joint_count = 0;
  int piece_count = 0;                // joint_count with boxes
  std::vector<int> piece_joint = {};  // the joint of each piece; empty with boxes (piece i is joint i)
  int time_steps = 1;
  bool has_ground = false;
  float ground_y = 0;
  // The ground is the square |x - ground_x|, |z - ground_z| < ground_half at
  // height ground_y (wide, but finite: rays that pass its edge see the sky).
  float ground_x = 0, ground_z = 0, ground_half = 0;
  skel::Bounds bounds = {};  // of the skeleton's boxes, world space
  float scale = 1;           // size of the scene, for ray offsets
  // World-space unit normal of each face of each piece's box (primID order
  // -x, +x, -y, +y, -z, +z), or of its one face if the box is flat.
  std::vector<std::array<glm::vec3, 6>> face_normals;
  bool has_boxes = true;
  std::unique_ptr<SkinSurface> skin;  // null without a mesh
  // Seconds the last build or update spent skinning, and in Embree's commits.
  double skin_seconds = 0;
  double commit_seconds = 0;

  unsigned ground_geom_id() const { return unsigned(piece_count); }
  unsigned skin_geom_id() const { return unsigned(piece_count) + 1; }

  // The joint whose piece is the instance `inst_id`.
  unsigned joint_of(unsigned inst_id) const { return piece_joint.empty() ? inst_id : unsigned(piece_joint[inst_id]); }
  // The world normal of a hit on the instance `inst_id` (a piece), primitive `prim_id`.
  glm::vec3 joint_normal(unsigned inst_id, unsigned prim_id) const { return face_normals[inst_id][prim_id]; }
};

// The transform placing the unit-box prototype over a drawn piece:
// W · orient · T(box_min) · S(box_max − box_min), with 1 in place of a zero
// extent (such a box uses a flat prototype instead, see build_scene).
glm::dmat4 instance_transform(const skel::BoxPiece& piece, const glm::dmat4& world_from_joint);

// World matrices of every joint at each transform time step (one step: a still).
using PoseSteps = std::vector<std::vector<glm::dmat4>>;

// Builds and commits the scene of `skeleton` posed with `world` matrices,
// one instance per piece skel::DrawnShape gives for its shape
// (options.time_steps of them for motion blur: each instance then moves
// through its steps by quaternion decomposition, so rotation never shrinks a
// box). A box of zero thickness on one axis becomes a flat rectangle; one with
// zero extent on two or more axes has no area and is left out. Returns an
// empty string on success, else Embree's error.
std::string build_scene(const EmbreeDevice& device, const skel::Skeleton& skeleton, const PoseSteps& world,
                        const SceneOptions& options, SkeletonScene& out);

// The same for a still (one time step).
std::string build_scene(const EmbreeDevice& device, const skel::Skeleton& skeleton,
                        const std::vector<glm::dmat4>& world, const SceneOptions& options, SkeletonScene& out);

// Moves every instance to a new pose (as many steps as the scene was built
// with), re-skins the mesh into its shared vertex buffers and refits it, and
// re-commits the top-level scene; prototypes, indices and the ground stay. Returns an empty string or Embree's error.
std::string update_scene(const EmbreeDevice& device, const skel::Skeleton& skeleton, const PoseSteps& world,
                         SkeletonScene& scene);

// The first hit of one ray: whether there is one, its distance, the
// geometry, primitive and instance (joint) hit and the barycentrics.
struct RayHit {
  bool hit = false;
  double t = 0;
  unsigned geom = RTC_INVALID_GEOMETRY_ID;
  unsigned inst = RTC_INVALID_GEOMETRY_ID;
  unsigned prim = RTC_INVALID_GEOMETRY_ID;
  float u = 0, v = 0;
};

// Intersects one ray (from `org` along `dir`, beyond `tnear`, at shutter
// `time`, seeing the geometries `mask` allows) with rtcIntersect1.
RayHit cast_ray(RTCScene s, const glm::vec3& org, const glm::vec3& dir, float tnear = 0.0f, float time = 0.0f,
                unsigned mask = ~0u);

// The joint a ray meets first: the joint of the box it hits, or on the
// skinned mesh the joint that weighs most there; -1 where it meets the
// ground or nothing (picking in the view).
int pick_joint(const SkeletonScene& scene, const glm::vec3& org, const glm::vec3& dir);

}  // namespace scene
