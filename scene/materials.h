// Surface colours: one Lambert albedo per joint, and the ground's.
#pragma once

#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "skel/pose.h"
#include "skel/skeleton.h"

namespace scene {

// How joints are coloured.
enum class ColorMode {
  kSide,    // by side: left chains warm, right chains cool, centre muted; each chain its own hue
  kJoint,   // a distinct hue per joint, neighbours well apart
  kDepth,   // by depth in the tree: a gradient from root to leaves
  kSingle,  // every joint the same colour
};

// Parses "side", "joint", "depth", "single"; false if unknown.
bool parse_color_mode(const std::string& name, ColorMode& out);

// The albedo of every joint (linear RGB in [0, 1)).
std::vector<glm::vec3> joint_albedos(const skel::Skeleton& skeleton, ColorMode mode,
                                     const glm::vec3& single = {0.70f, 0.66f, 0.60f});

// The ground's albedo: a light neutral grey.
constexpr float kGroundAlbedo = 0.62f;

// Which side of the character a joint is on.
enum class Side { kRight = -1, kCentre = 0, kLeft = 1 };

// Each joint's side. Names first: a word "left"/"right" or a one-letter
// "l"/"r" part ("l_arm", "arm.R", "LeftHand", "lhand" is not one) decides.
// Unnamed or neutral joints take their parent's side; a root-level or
// centre-parented one is placed by its pivot in the rest pose (every DOF
// 0): +x of the root beyond 1% of the skeleton's size is its left (a
// character faces +z, so its left is +x), -x its right.
std::vector<Side> joint_sides(const skel::Skeleton& skeleton);

// Surface looks (--material).
enum class Material {
  kColour,   // per-joint colours (ColorMode)
  kClay,     // one neutral clay albedo for everything but the ground
  kNormals,  // unlit: the world normal as colour, 0.5 + 0.5·n
  kLimits,   // by how near each joint's pose is to its DOF limits: green free, red at a limit
};

// Parses "colour" (or "color"), "clay", "normals", "limits"; false if unknown.
bool parse_material(const std::string& name, Material& out);

// The clay albedo.
constexpr float kClayAlbedo = 0.6f;

// How near each joint is to a limit in `pose`, in [0, 1]: the largest over
// its active DOFs with both limits finite of |value − mid| / (half the
// range) (1 at a limit, 0 in the middle; a DOF locked by equal limits
// counts 1); -1 for a joint with no such DOF. `pose` must fit `skeleton`.
std::vector<double> limit_closeness(const skel::Skeleton& skeleton, const skel::Pose& pose);

// The limits material's albedos in `pose`: hue from green (0) through
// yellow to red (1); a neutral grey where a joint has no limits.
std::vector<glm::vec3> limit_albedos(const skel::Skeleton& skeleton, const skel::Pose& pose);

// Each joint's albedo under `material`: the colour mode's (colour), one
// clay tone, or the limit closeness in `pose` (limits); normals shows no albedo.
std::vector<glm::vec3> material_albedos(const skel::Skeleton& skeleton, const skel::Pose& pose, Material material,
                                        ColorMode mode, const glm::vec3& single);

}  // namespace scene
