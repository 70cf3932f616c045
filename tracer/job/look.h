// How a render looks: the options as typed, one table of them, and the typed Look they turn into once.
#pragma once

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <glm/vec3.hpp>

#include "scene/lights.h"
#include "scene/materials.h"
#include "skel/bvh_import.h"
#include "skel/pose.h"
#include "skel/skeleton.h"
#include "tracer/output/image_output.h"
#include "tracer/kernel/sampler.h"

namespace tracer {

struct RenderSettings;
struct SceneView;

// The options `render` and `view` share, as the command line gives them:
// the look, and the inputs beside the skeleton that change what is drawn
// (the skin, the environment, the joint shape). Registered once for both
// commands from look_options().
struct LookOptions {
  std::string material = "colour";  // colour | clay | normals | limits
  std::string colors = "side";
  std::string color = {};           // one colour R,G,B for every joint (and the skin)
  std::string lights = "sun";       // sun | three-point
  int bounces = 0;                  // diffuse bounces (0..4)
  std::string sun_dir = {};
  double sun_angle = 3.0;
  double sun_strength = 1;          // the sun's (and preset lights') multiplier
  std::string env = {};             // a latitude-longitude environment map (EXR/HDR) as the sky
  double env_strength = 1;          // its multiplier
  std::string tonemap = "aces";     // display images: aces | filmic | shoulder | none
  double exposure = 0;              // display images: EV (stops)
  std::string filter = "tent";      // box | tent | gaussian | blackman-harris
  double filter_width = 0;          // filter radius in pixels; 0: the filter's default
  std::string skin = {};            // a .skin mesh on the skeleton
  skel::JointShape shape = skel::JointShape::kAuto;  // --joint-shape: boxes, bones, or bones where the file has no boxes
  bool denoise = false;             // filter the colour, guided by the AOVs and each pixel's variance
  int edge_spp = -1;                // with --denoise: the edge band's samples (-1: kDefaultEdgeFactor x spp; 0: none)
  double scale = 1;              // a BVH file's lengths times this
  std::string up_axis = "y";     // a BVH file's up axis: y, or z (turned to y up)
};

// How a BVH file is read, from --scale and --up-axis: "" or what is wrong.
std::string make_bvh_import(double scale, const std::string& up_axis, skel::BvhImport& out);

// The help of --joint-shape, which info and bench take too.
constexpr const char* kJointShapeHelp =
    "What each joint draws: boxes (boxmin/boxmax, turned by orient) | bones (a bar to each child) | "
    "auto (bones where the file writes no box and has a bone to draw; default)";

// One option of LookOptions: its flag, its help, whether the help shows
// the default, and the member it sets. The CLI registers these (main.cpp)
// and the view prints them back (look_arguments): a new option is one row.
struct LookOption {
  const char* flag;
  const char* help;
  bool show_default;
  std::variant<std::string LookOptions::*, double LookOptions::*, int LookOptions::*, skel::JointShape LookOptions::*,
               bool LookOptions::*>
      member;  // a bool is a flag, taking no value
};
const std::vector<LookOption>& look_options();

// The options of `look` that differ from the defaults, as command-line
// words (" --material clay --exposure 0.5"), in the table's order, numbers
// printed to round-trip exactly and paths quoted for a shell.
std::string look_arguments(const LookOptions& look);

// `text` as one shell word: as it is if it is plain, else in single quotes.
std::string shell_word(const std::string& text);

// The lights: the sun with the sky, or the studio preset set from the camera.
enum class LightRig { kSun, kThreePoint };

// A look, every name read and every range checked once.
struct Look {
  scene::Material material = scene::Material::kColour;
  scene::ColorMode colors = scene::ColorMode::kSide;  // kSingle where --color is given
  std::optional<glm::vec3> color = {};                // --color: every joint and the skin
  LightRig lights = LightRig::kSun;
  scene::Lighting lighting = {};  // the sun as --sun-dir, --sun-angle and --sun-strength set it
  float light_strength = 1;       // --sun-strength, which also scales the preset's lights
  int bounces = 0;
  float env_strength = 1;
  ToneMap tone = ToneMap::kAces;  // of display images: kClip for the normals material, which is data
  float exposure = 1;             // of display images: the linear factor 2^EV
  FilterKind filter = FilterKind::kTent;
  float filter_radius = 0;  // pixels; 0: the filter's default
  bool denoise = false;     // --denoise: the render keeps its guides and variance, and its colour is filtered
  int edge_spp = -1;        // --edge-spp (with denoise): -1 for kDefaultEdgeFactor x spp, 0 for none
};

// --denoise refines the band along joints' edges (RenderSettings::edge_spp)
// to this many times the render's spp unless --edge-spp says otherwise:
// dragon.skel at 16 spp, 320×180, its band at 128 spp, errs 0.0056 there
// against 0.0073 for a plain 64-spp render, for 3.3× the 16-spp time;
// at most kDefaultEdgeMost samples, so a render of 128 spp or more gets a
// band of 1024 (none above 512: the band would not double the samples).
constexpr int kDefaultEdgeFactor = 8;
constexpr int kDefaultEdgeMost = 1024;

// The edge band's samples of a render of `spp` with `look` (0: none).
int edge_samples(const Look& look, int spp);

// Reads `options` into `out`: "" or what is wrong, naming the option (the
// first wrong one, in a fixed order). Files are not opened here.
std::string make_look(const LookOptions& options, Look& out);

// Sets what a look decides of the surfaces in `view`: the joints' albedos
// (the limits material reads `pose`), the ground's and the skin's, the
// normals material and the environment's strength.
void apply_look(const Look& look, const skel::Skeleton& skeleton, const skel::Pose& pose, SceneView& view);
// Sets what a look decides of the render: the pixel filter, the bounces,
// and with --denoise the AOVs and variance the filter reads and the edge
// band's samples (from settings.spp, set first).
void apply_look(const Look& look, RenderSettings& settings);
// The lighting for a camera looking along `forward`: the look's sun, or
// with the three-point rig the studio preset set from that camera.
scene::Lighting camera_lighting(const Look& look, const glm::vec3& forward);

}  // namespace tracer
