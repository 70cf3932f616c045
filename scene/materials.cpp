#include "scene/materials.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "skel/forward_kinematics.h"

namespace scene {
namespace {

// HSV to linear RGB, hue in turns.
glm::vec3 hsv(float h, float s, float v) {
  h = h - std::floor(h);
  const float c = v * s;
  const float hp = h * 6.0f;
  const float x = c * (1.0f - std::abs(std::fmod(hp, 2.0f) - 1.0f));
  glm::vec3 rgb;
  if (hp < 1) rgb = {c, x, 0};
  else if (hp < 2) rgb = {x, c, 0};
  else if (hp < 3) rgb = {0, c, x};
  else if (hp < 4) rgb = {0, x, c};
  else if (hp < 5) rgb = {x, 0, c};
  else rgb = {c, 0, x};
  const float m = v - c;
  // The HSV value is perceptual; the renderer wants linear albedo.
  auto lin = [](float u) { return std::pow(u + 0.0f, 2.2f); };
  return {lin(rgb.r + m), lin(rgb.g + m), lin(rgb.b + m)};
}

// The side a name states: its words (split at non-letters and at
// lower-to-upper case changes) include left/right or a lone l/r.
Side side_of_name(const std::string& name) {
  std::vector<std::string> words;
  std::string w;
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    const bool letter = std::isalpha(c) != 0;
    const bool camel = letter && std::isupper(c) && i > 0 && std::islower(static_cast<unsigned char>(name[i - 1]));
    if ((!letter || camel) && !w.empty()) {
      words.push_back(w);
      w.clear();
    }
    if (letter) w += char(std::tolower(c));
  }
  if (!w.empty()) words.push_back(w);
  for (const std::string& word : words) {
    if (word == "left" || word == "l" || word == "lft") return Side::kLeft;
    if (word == "right" || word == "r" || word == "rgt") return Side::kRight;
  }
  return Side::kCentre;
}

}  // namespace

std::vector<Side> joint_sides(const skel::Skeleton& skeleton) {
  const size_t n = skeleton.joints.size();
  std::vector<Side> side(n, Side::kCentre);
  if (n == 0) return side;
  // Placement is judged with every DOF at 0 (not even the file's pose), so
  // a tilted head or a twisted spine stays in the centre.
  skel::Pose zero;
  zero.root_offset = skeleton.joints[0].offset;
  zero.dofs.assign(n, {});
  const std::vector<glm::dmat4> world = skel::world_from_joints(skeleton, zero);
  const skel::Bounds b = skel::skeleton_bounds(skeleton, world);
  const glm::dvec3 e = b.empty() ? glm::dvec3(1) : b.extent();
  const double tol = 0.01 * std::max({e.x, e.y, e.z, 1e-9});
  for (size_t i = 0; i < n; ++i) {
    const skel::Joint& j = skeleton.joints[i];
    const Side named = j.name_generated ? Side::kCentre : side_of_name(j.name);
    if (named != Side::kCentre) {
      side[i] = named;
      continue;
    }
    if (j.parent >= 0 && side[size_t(j.parent)] != Side::kCentre) {
      side[i] = side[size_t(j.parent)];  // a hand under a left arm is left wherever it reaches
      continue;
    }
    // Placed by its pivot relative to its tree's root, in the root's frame.
    size_t root = i;
    while (skeleton.joints[root].parent >= 0) root = size_t(skeleton.joints[root].parent);
    const glm::dvec3 local = glm::dvec3(glm::inverse(world[root]) * world[i][3]);
    side[i] = local.x > tol ? Side::kLeft : local.x < -tol ? Side::kRight : Side::kCentre;
  }
  return side;
}

bool parse_material(const std::string& name, Material& out) {
  if (name == "colour" || name == "color") out = Material::kColour;
  else if (name == "clay") out = Material::kClay;
  else if (name == "normals") out = Material::kNormals;
  else if (name == "limits") out = Material::kLimits;
  else return false;
  return true;
}

std::vector<double> limit_closeness(const skel::Skeleton& skeleton, const skel::Pose& pose) {
  std::vector<double> out(skeleton.joints.size(), -1.0);
  for (size_t i = 0; i < out.size(); ++i) {
    for (int k = 0; k < skel::kDofCount; ++k) {
      const skel::DofState& d = skeleton.joints[i].dofs[size_t(k)];
      if (!d.active || !(d.min > -skel::kUnlimited) || !(d.max < skel::kUnlimited)) continue;
      const double value = pose.dofs[i][size_t(k)];
      const double half = 0.5 * (d.max - d.min);
      const double t = half > 0 ? std::min(1.0, std::abs(value - 0.5 * (d.min + d.max)) / half) : 1.0;
      out[i] = std::max(out[i], t);
    }
  }
  return out;
}

std::vector<glm::vec3> limit_albedos(const skel::Skeleton& skeleton, const skel::Pose& pose) {
  const std::vector<double> t = limit_closeness(skeleton, pose);
  std::vector<glm::vec3> out(t.size());
  for (size_t i = 0; i < t.size(); ++i)
    out[i] = t[i] < 0 ? glm::vec3(0.35f) : hsv(0.33f * float(1.0 - t[i]), 0.8f, 0.9f);
  return out;
}

bool parse_color_mode(const std::string& name, ColorMode& out) {
  if (name == "side") out = ColorMode::kSide;
  else if (name == "joint") out = ColorMode::kJoint;
  else if (name == "depth") out = ColorMode::kDepth;
  else if (name == "single") out = ColorMode::kSingle;
  else return false;
  return true;
}

std::vector<glm::vec3> joint_albedos(const skel::Skeleton& skeleton, ColorMode mode, const glm::vec3& single) {
  std::vector<glm::vec3> out(skeleton.joints.size(), single);
  if (mode == ColorMode::kSingle) return out;
  int max_depth = 0;
  for (const skel::Joint& j : skeleton.joints) max_depth = std::max(max_depth, j.depth);
  if (mode == ColorMode::kSide) {
    // Each side a band of hues, each limb a hue in its band (golden-ratio
    // steps, so sibling limbs differ), joints along a limb alternating
    // lighter and darker so neighbours stay apart.
    const std::vector<Side> side = joint_sides(skeleton);
    const std::vector<int> start = skel::limb_starts(skeleton);
    std::vector<int> limb_index(out.size(), 0), position(out.size(), 0);
    int limbs[3] = {0, 0, 0};
    for (size_t i = 0; i < out.size(); ++i) {
      const int s = int(side[i]) + 1;
      if (start[i] == int(i)) limb_index[i] = limbs[s]++;
      else {
        limb_index[i] = limb_index[size_t(start[i])];
        position[i] = position[size_t(skeleton.joints[i].parent)] + 1;
      }
    }
    for (size_t i = 0; i < out.size(); ++i) {
      const float f = std::fmod(0.6180339887f * float(limb_index[i]), 1.0f);
      const float v = position[i] % 2 ? 0.74f : 0.9f;
      switch (side[i]) {
        case Side::kLeft: out[i] = hsv(-0.03f + 0.13f * f, 0.62f, v); break;   // reds to oranges
        case Side::kRight: out[i] = hsv(0.52f + 0.14f * f, 0.55f, v); break;   // teals to blues
        case Side::kCentre: out[i] = hsv(0.10f + 0.05f * f, 0.18f, v); break;  // warm greys
      }
    }
    return out;
  }
  for (size_t i = 0; i < out.size(); ++i) {
    if (mode == ColorMode::kJoint) {
      // Golden-ratio hue steps keep consecutive joints (a parent and its
      // first child) far apart on the colour wheel.
      out[i] = hsv(0.08f + 0.6180339887f * float(i), 0.55f, 0.88f);
    } else {
      const float t = max_depth ? float(skeleton.joints[i].depth) / float(max_depth) : 0.0f;
      out[i] = hsv(0.62f - 0.55f * t, 0.6f, 0.9f);
    }
  }
  return out;
}

std::vector<glm::vec3> material_albedos(const skel::Skeleton& skeleton, const skel::Pose& pose, Material material,
                                        ColorMode mode, const glm::vec3& single) {
  if (material == Material::kLimits) return limit_albedos(skeleton, pose);
  if (material == Material::kClay) return joint_albedos(skeleton, ColorMode::kSingle, glm::vec3(kClayAlbedo));
  return joint_albedos(skeleton, mode, single);
}

}  // namespace scene
