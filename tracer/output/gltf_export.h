// glTF 2.0 files of a skeleton: joint nodes, their drawn boxes, a skinned mesh and the poses as an animation.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "skel/pose.h"
#include "skel/skeleton.h"
#include "skel/skin.h"

namespace tracer {

// What goes into the file; the caller samples the poses (as the render
// does: the job's pose_at), so any source of motion exports alike.
struct GltfExport {
  const skel::Skeleton* skeleton = nullptr;
  std::vector<glm::vec3> joint_colours = {};  // one linear albedo per joint (scene::joint_albedos)
  // Frame i's pose, shown at i / fps seconds. poses[0] gives the nodes'
  // own translations and rotations; with `animated`, every frame is a key.
  std::vector<skel::Pose> poses = {};
  bool animated = false;
  double fps = 24;
  std::string animation_name = "animation";
  const skel::SkinMesh* skin = nullptr;        // a skinned mesh too, or none
  glm::vec3 skin_colour = {0.72f, 0.60f, 0.50f};
  std::string generator = "skelray";
};

// What was written, for the command's summary line.
struct GltfExportStats {
  size_t nodes = 0;
  size_t box_meshes = 0;       // joints that draw something
  size_t materials = 0;
  size_t frames = 0;           // keys per channel (0: no animation)
  size_t channels = 0;         // animated rotations and translations
  size_t skin_vertices = 0;
  size_t capped_vertices = 0;  // skin vertices with more than 4 influences (the 4 largest kept)
  size_t bytes = 0;            // of the whole file
};

// The most joints a skinned mesh can name: JOINTS_0 holds unsigned shorts.
constexpr size_t kMaxGltfSkinJoints = 65536;

// A vertex's influences as JOINTS_0 and WEIGHTS_0 hold them: repeated joints
// merged, the 4 largest weights kept (ties: the lower joint index first),
// renormalised in float so they sum to 1 within glTF's tolerance (2e-7 per
// weight); unused slots are joint 0 with weight 0. `capped` says whether
// more than 4 joints had a non-zero weight. `vertex` must be the mesh's.
struct FourInfluences {
  std::array<uint16_t, 4> joints = {0, 0, 0, 0};
  std::array<float, 4> weights = {0, 0, 0, 0};
  bool capped = false;
};
FourInfluences four_influences(const skel::SkinMesh& mesh, size_t vertex);

// Serialises `in` as glTF 2.0 into `bytes`: binary (.glb) with one buffer
// in its BIN chunk, or JSON (.gltf) with the buffer embedded as a base64
// data URI, so either is one self-contained file. Each joint is a node
// named by its Cryptomatte name (unique, tracer/output/cryptomatte.h),
// with its local translation and rotation in poses[0], so the nodes' world
// matrices are forward kinematics' (skel::world_from_joints); the joints
// are also a glTF skin (importers make an armature of them), its inverse
// bind matrices the skin's bindings or, without a skin, poses[0]'s world
// matrices inverted. What each joint draws (skel/drawn_shape.h) is a mesh
// on a child node of the joint's, one material per distinct colour. A
// skinned mesh is a root node of its own (glTF ignores its transform):
// bind-pose positions and normals, JOINTS_0/WEIGHTS_0 from four_influences.
// Animated rotations (unit quaternions, each the sign nearest the last) and
// translations, LINEAR, sampled at every frame, for the joints whose values
// change. Returns "" or why the file cannot be made (a skinned skeleton of
// more than kMaxGltfSkinJoints joints, no pose, colours not one per joint).
std::string export_gltf(const GltfExport& in, bool binary, std::string& bytes, GltfExportStats& stats);

}  // namespace tracer
