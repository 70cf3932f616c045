// The lights of a skelray scene: a sun with an angular size and a sky dome.
#pragma once

#include <vector>

#include <glm/vec3.hpp>

namespace scene {

// A directional light of finite angular size, so its shadows are soft.
struct Sun {
  glm::vec3 direction = {-0.45f, 1.0f, 0.55f};  // toward the sun; normalised on use
  float angle_deg = 3.0f;                       // apparent diameter; 0 gives hard shadows
  glm::vec3 irradiance = {2.9f, 2.75f, 2.55f};  // on a surface facing the sun (warm white)
};

// A uniform sky: fills shadows through ambient occlusion, and is the
// background camera rays see (brighter toward the zenith).
struct Sky {
  glm::vec3 radiance = {0.30f, 0.34f, 0.40f};
  glm::vec3 horizon = {0.78f, 0.80f, 0.82f};
  glm::vec3 zenith = {0.42f, 0.52f, 0.68f};
};

// Everything that lights a scene: the sun (the key light) and up to two
// more distant lights (fill, rim), each with its own disc and shadows.
struct Lighting {
  Sun sun = {};
  std::vector<Sun> extra = {};
  Sky sky = {};
};

// The three-point studio preset for a camera looking along `forward` with
// world up +y: a key 45° to the camera's left and 40° up, a fill 60° to its
// right and 15° up at a quarter of the key, a rim behind the subject 50°
// up at 0.6 of the key (warm key and rim, cool fill), and 0.6 of the sky's
// ambient light. The key replaces `sun`.
Lighting three_point(const glm::vec3& forward, const Lighting& base);

// Background radiance seen along unit direction `d`: horizon to zenith,
// mixed by sqrt(max(d.y, 0)) (the tracer inlines the same formula).
glm::vec3 sky_background(const Sky& sky, const glm::vec3& d);

}  // namespace scene
