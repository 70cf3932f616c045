// The interactive view's state apart from any window: the loaded skeleton
// and its scene, an orbiting camera, the pose, picking, the progressive
// render. Scripts (tracer/view_script.h) drive it; `skelray view`
// (view_app.cpp) shows it in a window; tests drive it directly.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "scene/camera.h"
#include "scene/embree_scene.h"
#include "skel/animation.h"
#include "skel/diagnostic.h"
#include "skel/pose.h"
#include "skel/skeleton.h"
#include "skel/skin.h"
#include "tracer/job/look.h"
#include "tracer/job/options.h"
#include "tracer/job/render_job.h"
#include "tracer/kernel/denoise.h"
#include "tracer/kernel/film.h"
#include "tracer/kernel/render.h"
#include "tracer/kernel/texture.h"
#include "tracer/view/view_script.h"

namespace tracer {

// Camera moves of the view, all about the camera's look-at point. A move
// whose result scene::check_camera refuses (beyond scene::kMaxCoordinate,
// not finite) returns the camera unmoved.
// Turns the camera `yaw_deg` about the world's y axis and `pitch_deg` about
// its own right axis (positive: up), keeping its distance; the pitch stops
// 1° short of straight up or down, where the up vector would be lost.
scene::Camera orbit_camera(const scene::Camera& camera, double yaw_deg, double pitch_deg);
// Moves camera and look-at point together by (dx, dy) times the height the
// view spans at the look-at distance, along the camera's right and up.
scene::Camera pan_camera(const scene::Camera& camera, double dx, double dy);
// Divides the distance to the look-at point by `factor` (2: twice as close).
scene::Camera zoom_camera(const scene::Camera& camera, double factor);

// The `skelray render` options that give `camera`, printed to round-trip
// exactly: "--camera-pos X,Y,Z --look-at X,Y,Z --up X,Y,Z --fov F".
std::string camera_options(const scene::Camera& camera);

// What the view shows and how it renders: the look as `render` takes it
// (LookOptions, the same command-line options), and the window's own.
struct ViewSettings : LookOptions {
  int width = 960;
  int height = 540;
  int spp = 64;  // the progressive render stops there; saving renders this many
  uint32_t seed = 0;
  int threads = 0;
  std::string view = "front";  // the standard view a file opens in (--view, as render takes it)
  std::string anim = {};   // a .anim to play
  int preview_scale = 4;   // after a change, a first image at 1/4 of the size
  bool strict = false;
};

// The colour the view marks the selected joint with (its pixels, outline
// and label), 8-bit sRGB.
constexpr uint8_t kHighlight[3] = {255, 220, 80};
// How far the selected joint's pixels are moved toward kHighlight (in
// display values): shown = seen + kHighlightTint * (kHighlight - seen).
constexpr float kHighlightTint = 0.4f;

// Where the window's panel goes and how large it may grow, in window pixels.
struct PanelLayout {
  float x = 8;
  float y = 8;
  float width = 0;       // the panel is this wide
  float max_height = 0;  // and at most this high (it scrolls beyond)
};

// The panel's layout for a width×height window and a font `font_px` high:
// 30 % of the width, kept between 16 and 26 font heights (a line of its
// text) but at most half the window; as high as the window allows less a
// margin, but never over a third of the window's area, so the image stays
// visible however small the window is made.
PanelLayout panel_layout(int width, int height, float font_px);

// A joint's name where the view draws it, in window pixels.
struct JointLabel {
  int joint = -1;
  glm::vec2 pixel = {0, 0};
  float depth = 0;  // the pivot's distance along the view axis
};

// The rectangle a label covers on screen (window pixels, min inclusive,
// max exclusive), and how near its joint is.
struct LabelBox {
  int joint = -1;
  glm::vec2 min = {0, 0};
  glm::vec2 max = {0, 0};
  float depth = 0;
};

// Thins labels that would pile up: the indices into `boxes` of those to
// draw, none overlapping another. The selected joint's label comes first
// and is always drawn; then the nearer ones (smaller depth; ties by joint
// index), each drawn unless it overlaps one already drawn.
std::vector<int> place_labels(const std::vector<LabelBox>& boxes, int selected);

class ViewSession {
 public:
  explicit ViewSession(const ViewSettings& settings);

  // Checks the settings (material, colours); "" or what is wrong.
  std::string check_settings() const;

  // Loads a .skel file (and the settings' skin and animation against it),
  // frames it and restarts the render. On failure the last good skeleton
  // stays and error() holds the located diagnostic; returns whether it loaded.
  bool load(const std::string& path);
  // Reloads the current file if it changed on disk since it was loaded or
  // last checked; true if a reload was tried (error() tells how it went).
  bool reload_if_changed();

  bool loaded() const { return inputs_.has_value(); }
  // The file the skeleton shown came from, and the one last asked for
  // (they differ while a file that failed is shown by its diagnostic).
  const std::string& path() const { return path_; }
  const std::string& watched_path() const { return watch_path_; }
  const std::string& error() const { return error_; }
  const std::vector<std::string>& warnings() const { return warnings_; }
  const skel::Skeleton& skeleton() const { return inputs_->skeleton; }
  // The pose shown: the file's (or the animation's at time()) with the edits over it.
  const skel::Pose& pose() const { return pose_; }
  const ViewSettings& settings() const { return settings_; }

  // The camera.
  const scene::Camera& camera() const { return camera_; }
  void set_camera(const scene::Camera& camera);
  void orbit(double yaw_deg, double pitch_deg) { set_camera(orbit_camera(camera_, yaw_deg, pitch_deg)); }
  void pan(double dx, double dy) { set_camera(pan_camera(camera_, dx, dy)); }
  void zoom(double factor) { set_camera(zoom_camera(camera_, factor)); }
  // One of the standard views, framed on the skeleton as posed.
  void set_view(scene::View view);
  // Frames the skeleton from the current view direction.
  void frame();
  // A new image size (a resized window): the camera keeps its vertical
  // field of view, and the render restarts.
  void resize(int width, int height);

  // Joints.
  // The joint seen at window pixel (x, y) (centre of a pixel: +0.5), or -1.
  int pick(double x, double y) const;
  // The joint JOINT names (tracer::find_joint: a name or #N); -1 if none.
  int find_joint(const std::string& name) const;
  int selected() const { return selected_; }
  // Selects a joint (-1: none). The display marks its pixels, those whose
  // centre ray meets it (as pick() would), with kHighlight: tinted by
  // kHighlightTint, and a one-pixel outline of kHighlight just outside
  // them. The render itself does not restart.
  void select(int joint);
  // Sets a DOF of the pose shown, clamped into its limits (an inactive one
  // stays at 0); the skeleton itself never changes.
  void set_dof(int joint, skel::Dof dof, double value);
  // Where each joint's pivot is seen (joints behind the camera left out).
  std::vector<JointLabel> labels() const;

  // Animation.
  bool has_animation() const { return inputs_ && inputs_->animation; }
  double time() const { return time_; }
  double time_start() const { return has_animation() ? inputs_->animation->range_start : 0.0; }
  double time_end() const { return has_animation() ? inputs_->animation->range_end : 0.0; }
  // Poses the skeleton at time t (clamped into the animation's range): the
  // DOFs the animation drives take its values, edits of the others stay.
  void set_time(double t);

  // The progressive render. Renders the next pass: after any change a
  // preview at 1/preview_scale of the size and 1 sample, then passes of the
  // full image adding samples of the same spp-point sequence as `skelray
  // render`, until spp. With --denoise, each sweep's end filters the mean
  // of the samples so far and the display shows that until the next
  // sweep ends. Returns false when there is nothing left to do.
  bool step();
  int samples() const { return samples_; }   // samples every pixel has (0: the preview shows)
  bool converged() const { return !dirty_ && samples_ >= settings_.spp; }
  // Whether the next step() starts over with a preview (something changed).
  bool restarting() const { return dirty_; }
  double last_pass_seconds() const { return last_pass_seconds_; }
  // What the window shows: width×height 8-bit sRGB RGBA, top row first,
  // with the exposure and tone curve `skelray render` gives a PNG, the
  // preview enlarged by pixel repetition.
  const std::vector<uint8_t>& display() const { return display_; }
  // Counts the changes of display() (a pass, a selection): the window
  // uploads it again when this moves.
  uint64_t display_version() const { return display_version_; }
  // The mean of the samples so far, linear RGB (empty before the first full pass).
  std::vector<glm::vec3> linear() const;

  // The `skelray render` command that reproduces the view (file, size,
  // spp, seed, look, camera, the animation and its time, and the edited
  // pose as --pose settings) writing `output`, for people to run.
  std::string render_command(const std::string& output) const;
  // The edits: the pose's differences from what the file (and the
  // animation at the current time) gives.
  std::vector<PoseSetting> pose_edits() const;
  // Writes BASE.png and BASE.exr through `skelray render`'s own job
  // (run_render_job) with what the view has loaded, its camera and its
  // pose; "" or what went wrong.
  std::string save(const std::string& base) const;

 private:
  std::string rebuild();
  // A job naming the view's inputs with `path` as the skeleton: what load() reads.
  RenderJob input_job(const std::string& path) const;
  void restart() { dirty_ = true; }
  void update_display(int row_begin, int row_end);
  // The joint seen through each pixel centre of rows [row_begin, row_end)
  // of `frame`, into `ids` (frame.width per row).
  void pick_rows(const scene::CameraFrame& frame, int row_begin, int row_end, std::vector<int>& ids) const;
  // The joint the display shows at (x, y): the full image's where that row
  // has a sample, else the preview's.
  int shown_joint(int x, int y) const;
  std::vector<glm::dvec3> visible_points() const;

  ViewSettings settings_;
  std::string path_;        // the file the skeleton shown came from
  std::string watch_path_;  // the file last asked for (reloaded when it changes)
  std::filesystem::file_time_type watch_mtime_ = {};
  std::string error_;
  std::vector<std::string> warnings_;
  std::optional<RenderInputs> inputs_;  // the skeleton (never changed), skin, texture, animation, environment
  skel::Pose base_pose_;  // the file's, or the animation's at time_: what edits are told from
  skel::Pose pose_;       // shown: base_pose_ with the edits over it
  double time_ = 0;
  std::unique_ptr<scene::EmbreeDevice> device_;
  std::unique_ptr<scene::SkeletonScene> scene_;
  SceneView view_;
  std::vector<uint8_t> table_;  // linear to 8-bit display values (display_table)
  Look look_;                // the settings' look, read once
  std::string look_error_;   // why it could not be read ("" if it could)
  scene::Camera camera_;
  scene::View standard_view_ = scene::View::kFront;
  int selected_ = -1;
  bool dirty_ = true;
  bool scene_dirty_ = false;
  int samples_ = 0;        // samples every pixel has
  int band_row_ = 0;       // the current sweep has rendered the rows above this
  int sweep_samples_ = 1;  // samples the current sweep adds
  double row_seconds_ = 0; // the last band's time per row and sample
  double last_pass_seconds_ = 0;
  std::vector<glm::vec3> sum_;
  // --denoise: beside sum_, the sums the filter needs, the guides of the
  // first sweep's centre rays, and the last full sweep filtered.
  struct DenoiseState {
    std::vector<float> alpha, lum_sq;  // sums over samples, as sum_
    std::vector<glm::vec3> albedo;
    std::vector<glm::vec3> normal;
    std::vector<float> depth, joint_id;
    std::vector<glm::vec4> shown;  // empty until a sweep is filtered
    DenoiseBuffers buffers;
  };
  DenoiseState denoise_;
  void denoise_sweep();
  Film preview_;
  std::vector<int> ids_;          // per pixel of the full image: the joint its centre sees, -1 none
  std::vector<int> preview_ids_;  // the same for the preview
  std::vector<uint8_t> display_;
  uint64_t display_version_ = 0;
};

}  // namespace tracer
