// The look options' table, their reading into a Look, and what a Look sets of a scene and a render.
#include "tracer/job/look.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <type_traits>

#include <glm/geometric.hpp>

#include "skel/drawn_shape.h"
#include "tracer/job/options.h"
#include "tracer/kernel/render.h"

namespace tracer {

const std::vector<LookOption>& look_options() {
  static const std::vector<LookOption> table = {
      {"--material", "colour (per-joint, by side)|clay|normals|limits (near a DOF limit: red)", true,
       &LookOptions::material},
      {"--colors", "Joint colours: side (left warm, right cool, centre grey)|joint|depth|single", true,
       &LookOptions::colors},
      {"--color", "One colour R,G,B (linear, 0..1) for every joint (and the skin)", false, &LookOptions::color},
      {"--lights", "sun (with the sky) | three-point (key, fill and rim set from the camera)", true,
       &LookOptions::lights},
      {"--bounces", "Diffuse bounces of global illumination, 0 to 4 (0: sun and sky only)", true,
       &LookOptions::bounces},
      {"--sun-angle", "Apparent diameter of the sun in degrees (0: hard shadows)", true, &LookOptions::sun_angle},
      {"--sun-dir", "Direction toward the sun X,Y,Z", false, &LookOptions::sun_dir},
      {"--sun-strength", "Multiplier of the sun (and the preset's lights); 0 with --env", true,
       &LookOptions::sun_strength},
      {"--env", "Environment map (latitude-longitude EXR/HDR, linear) as the sky and background", false,
       &LookOptions::env},
      {"--env-strength", "Multiplier of --env", true, &LookOptions::env_strength},
      {"--tonemap", "Tone curve of display images and the view's window: aces|filmic|shoulder|none", true,
       &LookOptions::tonemap},
      {"--exposure", "Exposure of display images and the view's window, in stops (EXR stays untouched)", true,
       &LookOptions::exposure},
      {"--filter", "Pixel filter: box|tent|gaussian|blackman-harris (importance-sampled)", true,
       &LookOptions::filter},
      {"--filter-width", "Filter radius in pixels (0: box 0.5, tent 1, gaussian 1.5, blackman-harris 2)", true,
       &LookOptions::filter_width},
      {"--skin", "Render this .skin mesh riding on the skeleton (instead of the boxes)", false, &LookOptions::skin},
      {"--joint-shape", kJointShapeHelp, false, &LookOptions::shape},
      {"--denoise",
       "Filter the colour guided by the albedo, normals, depth and joints, and each pixel's variance (EXR: raw "
       "colour kept as noisy.RGB, variance as variance.Y)",
       false, &LookOptions::denoise},
      {"--edge-spp",
       "With --denoise: samples of the pixels within 2 of a joint's edge, where no filter can tell the "
       "surfaces' split (-1: 8 x --spp, at most 1024; 0: none; else at least 2 x --spp)",
       false, &LookOptions::edge_spp},
      {"--scale", "BVH files: multiply every length by this (0.01: centimetres to metres)", true, &LookOptions::scale},
      {"--up-axis", "BVH files: the axis the file holds up, y or z (a z-up file is turned to y up)", true,
       &LookOptions::up_axis},
  };
  return table;
}

std::string shell_word(const std::string& text) {
  const bool plain = !text.empty() && text.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                             "0123456789_-+=.,/:@%") == std::string::npos;
  if (plain) return text;
  std::string out = "'";
  for (char ch : text) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return out + "'";
}

std::string look_arguments(const LookOptions& look) {
  const LookOptions defaults;
  std::string out;
  for (const LookOption& option : look_options()) {
    std::visit(
        [&](auto member) {
          const auto& value = look.*member;
          if (value == defaults.*member) return;
          using T = std::decay_t<decltype(value)>;
          std::string text;
          if constexpr (std::is_same_v<T, std::string>) {
            text = shell_word(value);
          } else if constexpr (std::is_same_v<T, double>) {
            char buf[40];
            std::snprintf(buf, sizeof buf, "%.17g", value);
            text = buf;
          } else if constexpr (std::is_same_v<T, int>) {
            text = std::to_string(value);
          } else if constexpr (std::is_same_v<T, bool>) {
            out += std::string(" ") + option.flag;  // a flag: no value
            return;
          } else {
            text = skel::joint_shape_name(value);
          }
          out += std::string(" ") + option.flag + " " + text;
        },
        option.member);
  }
  return out;
}

std::string make_bvh_import(double scale, const std::string& up_axis, skel::BvhImport& out) {
  if (!(scale > 0 && scale <= 1e6)) return "--scale must be above 0 and at most 1e6";
  if (up_axis != "y" && up_axis != "z") return "--up-axis expects y or z, found '" + up_axis + "'";
  out.scale = scale;
  out.up = up_axis == "z" ? skel::UpAxis::kZ : skel::UpAxis::kY;
  return {};
}

std::string make_look(const LookOptions& o, Look& out) {
  Look look;
  if (!parse_tone_map(o.tonemap, look.tone))
    return "--tonemap expects aces, filmic, shoulder or none, found '" + o.tonemap + "'";
  if (!(std::abs(o.exposure) <= 32)) return "--exposure must be between -32 and 32 stops";
  look.exposure = float(std::exp2(o.exposure));
  if (o.bounces < 0 || o.bounces > kMaxBounces) return "--bounces must be between 0 and 4";
  look.bounces = o.bounces;
  if (!(o.env_strength >= 0 && o.env_strength < 1e6)) return "--env-strength must be 0 or more";
  look.env_strength = float(o.env_strength);
  if (!parse_filter(o.filter, look.filter))
    return "--filter expects box, tent, gaussian or blackman-harris, found '" + o.filter + "'";
  if (!(o.filter_width >= 0 && o.filter_width <= 16)) return "--filter-width must be between 0 and 16 pixels";
  look.filter_radius = float(o.filter_width);
  look.denoise = o.denoise;
  if (o.edge_spp < -1 || o.edge_spp > 1 << 20)
    return "--edge-spp must be -1 (8 x --spp), 0 (none) or a sample count up to 1048576 (as --spp)";
  look.edge_spp = o.edge_spp;
  if (!scene::parse_color_mode(o.colors, look.colors))
    return "--colors expects side, joint, depth or single, found '" + o.colors + "'";
  if (!scene::parse_material(o.material, look.material))
    return "--material expects colour, clay, normals or limits, found '" + o.material + "'";
  if (look.material == scene::Material::kNormals) look.tone = ToneMap::kClip;
  if (!o.color.empty()) {
    glm::dvec3 color;
    if (!parse_vec3(o.color, color)) return "--color expects R,G,B, found '" + o.color + "'";
    look.color = glm::vec3(color);
    look.colors = scene::ColorMode::kSingle;
  }
  if (!(o.sun_strength >= 0 && o.sun_strength < 1e6)) return "--sun-strength must be 0 or more";
  look.light_strength = float(o.sun_strength);
  if (o.lights == "three-point") look.lights = LightRig::kThreePoint;
  else if (o.lights != "sun") return "--lights expects sun or three-point, found '" + o.lights + "'";
  if (!(o.sun_angle >= 0 && o.sun_angle < 90)) return "--sun-angle must be in [0, 90) degrees";
  look.lighting.sun.angle_deg = float(o.sun_angle);
  if (!o.sun_dir.empty()) {
    glm::dvec3 d;
    // Scaled by its largest component before normalising: 1e308,1e308,0 is
    // a fine direction whose length overflows.
    const bool read = parse_vec3(o.sun_dir, d);
    const double size = read ? std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)}) : 0.0;
    if (!(size > 0)) return "--sun-dir expects a non-zero X,Y,Z, found '" + o.sun_dir + "'";
    look.lighting.sun.direction = glm::vec3(glm::normalize(d / size));
  }
  look.lighting.sun.irradiance *= look.light_strength;
  out = look;
  return {};
}

void apply_look(const Look& look, const skel::Skeleton& skeleton, const skel::Pose& pose, SceneView& view) {
  // The colour single mode paints when --color is not given.
  const glm::vec3 single = look.color.value_or(glm::vec3(glm::dvec3(0.70, 0.66, 0.60)));
  view.joint_albedo = scene::material_albedos(skeleton, pose, look.material, look.colors, single);
  view.ground_albedo = scene::kGroundAlbedo;
  view.normals_only = look.material == scene::Material::kNormals;
  view.env_strength = look.env_strength;
  if (look.color) view.skin_albedo = *look.color;
  else if (look.material == scene::Material::kClay) view.skin_albedo = glm::vec3(scene::kClayAlbedo);
}

void apply_look(const Look& look, RenderSettings& settings) {
  settings.filter = look.filter;
  settings.filter_radius = look.filter_radius;
  if (look.denoise) settings.aovs = settings.variance = true;
  settings.edge_spp = edge_samples(look, settings.spp);
  settings.bounces = look.bounces;
}

int edge_samples(const Look& look, int spp) {
  if (!look.denoise) return 0;
  return look.edge_spp < 0 ? std::min(kDefaultEdgeFactor * spp, kDefaultEdgeMost) : look.edge_spp;
}

scene::Lighting camera_lighting(const Look& look, const glm::vec3& forward) {
  if (look.lights != LightRig::kThreePoint) return look.lighting;
  // The preset sets its lights' irradiance itself: scale what it made.
  scene::Lighting l = scene::three_point(forward, look.lighting);
  l.sun.irradiance *= look.light_strength;
  for (scene::Sun& e : l.extra) e.irradiance *= look.light_strength;
  return l;
}

}  // namespace tracer
