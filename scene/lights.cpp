#include "scene/lights.h"

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>

#include <glm/common.hpp>

namespace scene {

glm::vec3 sky_background(const Sky& sky, const glm::vec3& d) {
  const float t = std::clamp(d.y, 0.0f, 1.0f);
  return glm::mix(sky.horizon, sky.zenith, std::sqrt(t));
}

Lighting three_point(const glm::vec3& forward, const Lighting& base) {
  // Azimuth measured round +y from the direction back toward the camera.
  glm::vec3 back = -forward;
  back.y = 0;
  if (glm::length(back) < 1e-6f) back = glm::vec3(0, 0, 1);  // looking straight down
  back = glm::normalize(back);
  const glm::vec3 side = glm::cross(glm::vec3(0, 1, 0), back);  // the camera's right, seen from the subject
  auto toward = [&](float azimuth_deg, float elevation_deg) {
    const float a = glm::radians(azimuth_deg), e = glm::radians(elevation_deg);
    return glm::normalize((back * std::cos(a) + side * std::sin(a)) * std::cos(e) + glm::vec3(0, 1, 0) * std::sin(e));
  };
  Lighting out = base;
  const float key = 2.2f;
  out.sun.direction = toward(-45.0f, 40.0f);
  out.sun.irradiance = key * glm::vec3(1.0f, 0.95f, 0.88f);
  Sun fill = base.sun;
  fill.direction = toward(60.0f, 15.0f);
  fill.irradiance = key / 4.0f * glm::vec3(0.85f, 0.92f, 1.0f);
  fill.angle_deg = std::max(base.sun.angle_deg, 12.0f);  // a broad source: soft shadows
  Sun rim = base.sun;
  rim.direction = toward(160.0f, 50.0f);
  rim.irradiance = 0.6f * key * glm::vec3(1.0f, 0.93f, 0.82f);
  out.extra = {fill, rim};
  out.sky.radiance = 0.6f * base.sky.radiance;  // less ambient: the lights model the form
  return out;
}

}  // namespace scene
