// The view's state without a window: loading, the camera and its moves, picking, the pose, progressive passes, saving.
#include "tracer/view/viewer.h"

#include <algorithm>
#include <chrono>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <tbb/blocked_range.h>

#include "scene/parallel.h"
#include "skel/forward_kinematics.h"
#include "skel/text_lexer.h"
#include "tracer/sequence/frame_pattern.h"
#include "tracer/output/image_output.h"
#include "tracer/kernel/sampler.h"
#include "tracer/kernel/texture.h"

namespace tracer {
namespace {

constexpr double kPiD = 3.14159265358979323846;

// How long one pass of the progressive render may take, and the rows its
// bands come in (the renderer's tile height).
constexpr double kPassBudget = 0.012;
constexpr int kBandRows = 16;

std::string vec_text(const glm::dvec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g", v.x, v.y, v.z);
  return buf;
}

std::string number_text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The display transform as a table: linear values (after the exposure) to
// 8-bit sRGB through the tone curve, indexed by sqrt(v / kTableTop) so that
// the dark end, where the sRGB curve is steep, gets most entries.
constexpr int kTableSize = 4096;
constexpr float kTableTop = 64.0f;

std::vector<uint8_t> make_display_table(ToneMap tone) {
  std::vector<uint8_t> t(kTableSize);
  for (int i = 0; i < kTableSize; ++i) {
    const float s = float(i) / float(kTableSize - 1);
    t[size_t(i)] = uint8_t(std::lround(std::clamp(display_encode(s * s * kTableTop, tone), 0.0f, 1.0f) * 255.0f));
  }
  return t;
}

uint8_t to_display(const std::vector<uint8_t>& table, float linear) {
  if (!(linear > 0.0f)) return table[0];
  const float s = std::sqrt(std::min(linear, kTableTop) / kTableTop);
  return table[size_t(std::lround(s * float(kTableSize - 1)))];
}

// `moved`, or `c` where `moved` cannot be traced (beyond the coordinate
// bound, not finite, degenerate): no move takes a ray out of the bound.
scene::Camera usable_or(const scene::Camera& moved, const scene::Camera& c) {
  return scene::check_camera(moved).empty() ? moved : c;
}

}  // namespace

scene::Camera orbit_camera(const scene::Camera& c, double yaw_deg, double pitch_deg) {
  const glm::dvec3 offset = c.position - c.look_at;
  const double r = glm::length(offset);
  if (!(r > 0)) return c;
  // Spherical angles about world y: elevation from the ground plane.
  double elevation = std::asin(std::clamp(offset.y / r, -1.0, 1.0)) * 180.0 / kPiD;
  double azimuth = std::atan2(offset.x, offset.z) * 180.0 / kPiD;
  azimuth += yaw_deg;
  elevation = std::clamp(elevation + pitch_deg, -89.0, 89.0);
  scene::Camera out = c;
  out.position = c.look_at + r * scene::orbit_direction(azimuth, elevation);
  out.up = {0, 1, 0};
  return usable_or(out, c);
}

scene::Camera pan_camera(const scene::Camera& c, double dx, double dy) {
  const glm::dvec3 f = c.look_at - c.position;
  const double r = glm::length(f);
  if (!(r > 0)) return c;
  const glm::dvec3 fwd = f / r;
  glm::dvec3 right = glm::cross(fwd, c.up);
  if (glm::length(right) == 0) return c;
  right = glm::normalize(right);
  const glm::dvec3 up = glm::cross(right, fwd);
  const double span = 2.0 * r * std::tan(c.fov_y_deg * kPiD / 360.0);
  const glm::dvec3 move = span * (dx * right + dy * up);
  scene::Camera out = c;
  out.position += move;
  out.look_at += move;
  return usable_or(out, c);
}

scene::Camera zoom_camera(const scene::Camera& c, double factor) {
  if (!(factor > 0) || !std::isfinite(factor)) return c;
  scene::Camera out = c;
  out.position = c.look_at + (c.position - c.look_at) / factor;
  return usable_or(out, c);
}

std::string camera_options(const scene::Camera& c) {
  return "--camera-pos " + vec_text(c.position) + " --look-at " + vec_text(c.look_at) + " --up " + vec_text(c.up) +
         " --fov " + number_text(c.fov_y_deg);
}

ViewSession::ViewSession(const ViewSettings& settings)
    : settings_(settings), device_(std::make_unique<scene::EmbreeDevice>()) {
  settings_.preview_scale = std::max(1, settings_.preview_scale);
  display_.assign(size_t(settings_.width) * size_t(settings_.height) * 4, 0);
  // A wrong look leaves the defaults here; check_settings refuses it.
  look_error_ = make_look(settings_, look_);
  table_ = make_display_table(look_.tone);  // as `render` writes a PNG
  // An unknown name stays front here; check_settings refuses it.
  parse_view_option(settings_.view, standard_view_);
}

std::string ViewSession::check_settings() const {
  if (settings_.width < 16 || settings_.height < 16 || settings_.width > 8192 || settings_.height > 8192)
    return "--width and --height must be between 16 and 8192";
  if (settings_.spp < 1 || settings_.spp > 1 << 16) return "--spp must be between 1 and 65536";
  if (std::string err = check_threads(settings_.threads); !err.empty()) return err;
  scene::View view;
  if (std::string err = parse_view_option(settings_.view, view); !err.empty()) return err;
  skel::BvhImport import;
  if (std::string err = make_bvh_import(settings_.scale, settings_.up_axis, import); !err.empty()) return err;
  return look_error_;
}

RenderJob ViewSession::input_job(const std::string& path) const {
  RenderJob job;
  job.file = path;
  job.skin = settings_.skin;
  job.anim = settings_.anim;
  job.env = settings_.env;
  job.shape = settings_.shape;
  // Read as `render` reads them; a .skel file ignores them.
  if (skel::is_bvh_path(path)) make_bvh_import(settings_.scale, settings_.up_axis, job.bvh);
  job.strict = settings_.strict;
  // The memory guard `render` has: a file too large to parse is refused unread.
  job.max_memory = default_max_memory();
  job.width = settings_.width;
  job.height = settings_.height;
  return job;
}

bool ViewSession::load(const std::string& path) {
  std::error_code ec;
  const auto mtime = std::filesystem::last_write_time(path, ec);
  // The files are read as `render` reads them (skin texture and all).
  LoadReport report;
  std::optional<RenderInputs> loaded = load_render_inputs(input_job(path), report);
  warnings_ = report.warnings;
  if (!loaded) {
    error_ = report.error;
    // A file that fails is still the one watched: fixing it reloads it.
    watch_path_ = path;
    watch_mtime_ = mtime;
    return false;
  }
  const bool same_file = path == path_ && inputs_;
  inputs_ = std::move(loaded);
  base_pose_ = skel::rest_pose(inputs_->skeleton);
  if (inputs_->animation) {
    time_ = std::clamp(time_, inputs_->animation->range_start, inputs_->animation->range_end);
    skel::sample_animation(*inputs_->animation, time_, inputs_->skeleton, base_pose_);
  }
  pose_ = base_pose_;
  path_ = watch_path_ = path;
  watch_mtime_ = mtime;
  error_.clear();
  if (selected_ >= int(inputs_->skeleton.joints.size())) selected_ = -1;
  if (std::string err = rebuild(); !err.empty()) {
    error_ = path + ": error: " + err;
    return false;
  }
  // A reload of the same file keeps the camera (the person is editing it
  // from where they look); a new file is framed.
  if (!same_file) set_view(standard_view_);
  restart();
  return true;
}

bool ViewSession::reload_if_changed() {
  if (watch_path_.empty()) return false;
  std::error_code ec;
  const auto mtime = std::filesystem::last_write_time(watch_path_, ec);
  if (ec || mtime == watch_mtime_) return false;
  load(watch_path_);
  return true;
}

std::vector<glm::dvec3> ViewSession::visible_points() const {
  const std::vector<glm::dmat4> world = skel::world_from_joints(inputs_->skeleton, pose_);
  if (!inputs_->skin) return skel::all_box_corners(inputs_->skeleton, world);
  std::vector<glm::vec3> positions, normals;
  skel::skin_vertices(*inputs_->skin, world, positions, normals);
  std::vector<glm::dvec3> out(positions.begin(), positions.end());
  return out;
}

std::string ViewSession::rebuild() {
  // The scene is built as `skelray render` builds a still of this pose, so
  // the ground sits where the saved render puts it.
  scene::SceneOptions options;
  options.skin = inputs_->skin ? &*inputs_->skin : nullptr;
  options.boxes = !inputs_->skin;
  skel::Bounds bounds;
  for (const glm::dvec3& p : visible_points()) bounds.extend(p);
  options.fit_bounds = bounds;
  auto sc = std::make_unique<scene::SkeletonScene>();
  if (std::string err = scene::build_scene(*device_, inputs_->skeleton, skel::world_from_joints(inputs_->skeleton, pose_), options, *sc);
      !err.empty())
    return err;
  scene_ = std::move(sc);
  view_.scene = scene_.get();
  apply_look(look_, inputs_->skeleton, pose_, view_);
  view_.environment = inputs_->environment.get();
  view_.env_distribution = inputs_->env_distribution.get();
  view_.skin_texture = inputs_->skin_texture.get();
  scene_dirty_ = false;
  return {};
}

void ViewSession::set_camera(const scene::Camera& camera) {
  scene::CameraFrame frame;
  if (!scene::make_camera_frame(camera, settings_.width, settings_.height, frame).empty()) return;
  camera_ = camera;
  restart();
}

void ViewSession::set_view(scene::View view) {
  standard_view_ = view;
  if (!inputs_) return;
  scene::Camera c = scene::frame_points(visible_points(), view, settings_.width, settings_.height, camera_.fov_y_deg);
  set_camera(c);
}

void ViewSession::frame() {
  if (!inputs_) return;
  // From where the camera looks now, at the centre of the points (the
  // still's framing centre), from the nearest distance that has every
  // point inside the frame's margin: the fit stills and turntables use.
  const scene::Camera now = camera_;
  const std::vector<glm::dvec3> pts = visible_points();
  const scene::Camera fitted = scene::frame_points(pts, scene::View::kFront, settings_.width, settings_.height, now.fov_y_deg);
  const glm::dvec3 dir = glm::normalize(now.position - now.look_at);
  scene::Camera c = now;
  c.look_at = fitted.look_at;
  const double dist = scene::fit_orbit_distance(pts, c.look_at, {dir}, c.up, settings_.width, settings_.height,
                                                now.fov_y_deg, 0.0);
  c.position = c.look_at + dir * dist;
  set_camera(c);
}

void ViewSession::resize(int width, int height) {
  if (width < 1 || height < 1 || (width == settings_.width && height == settings_.height)) return;
  settings_.width = width;
  settings_.height = height;
  display_.assign(size_t(width) * size_t(height) * 4, 0);
  sum_.clear();
  denoise_.shown.clear();
  samples_ = 0;
  band_row_ = 0;
  restart();
}

int ViewSession::pick(double x, double y) const {
  if (!scene_) return -1;
  scene::CameraFrame f;
  if (!scene::make_camera_frame(camera_, settings_.width, settings_.height, f).empty()) return -1;
  return scene::pick_joint(*scene_, f.origin, f.direction(float(x), float(y)));
}

void ViewSession::select(int joint) {
  if (joint == selected_) return;
  selected_ = joint;
  update_display(0, settings_.height);
}

void ViewSession::pick_rows(const scene::CameraFrame& f, int row_begin, int row_end, std::vector<int>& ids) const {
  ids.resize(size_t(f.width) * size_t(f.height), -1);
  scene::parallel_for(tbb::blocked_range<int>(row_begin, row_end), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y)
      for (int x = 0; x < f.width; ++x)
        ids[size_t(y) * size_t(f.width) + size_t(x)] =
            scene::pick_joint(*scene_, f.origin, f.direction(float(x) + 0.5f, float(y) + 0.5f));
  });
}

int ViewSession::shown_joint(int x, int y) const {
  const int w = settings_.width;
  const bool full = samples_ > 0 || y < band_row_;
  if (full) return ids_.empty() ? -1 : ids_[size_t(y) * size_t(w) + size_t(x)];
  if (preview_ids_.empty()) return -1;
  const int s = settings_.preview_scale;
  const int px = std::min(x / s, preview_.width - 1), py = std::min(y / s, preview_.height - 1);
  return preview_ids_[size_t(py) * size_t(preview_.width) + size_t(px)];
}

int ViewSession::find_joint(const std::string& name) const { return inputs_ ? tracer::find_joint(inputs_->skeleton, name) : -1; }

void ViewSession::set_dof(int joint, skel::Dof dof, double value) {
  if (!inputs_ || joint < 0 || joint >= int(inputs_->skeleton.joints.size())) return;
  const double before = pose_.dofs[size_t(joint)][dof];
  skel::set_dof(pose_, inputs_->skeleton, joint, dof, value);
  if (pose_.dofs[size_t(joint)][dof] == before) return;
  scene_dirty_ = true;
  restart();
}

PanelLayout panel_layout(int width, int height, float font_px) {
  PanelLayout p;
  const float w = float(std::max(width, 1)), h = float(std::max(height, 1));
  p.width = std::min(std::clamp(0.3f * w, 16.0f * font_px, 26.0f * font_px), 0.5f * w);
  p.max_height = std::max(1.0f, std::min(h - 2.0f * p.y, w * h / (3.0f * p.width)));
  return p;
}

std::vector<int> place_labels(const std::vector<LabelBox>& boxes, int selected) {
  std::vector<int> order(boxes.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = int(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const LabelBox &p = boxes[size_t(a)], &q = boxes[size_t(b)];
    const bool ps = p.joint == selected, qs = q.joint == selected;
    if (ps != qs) return ps;
    if (p.depth != q.depth) return p.depth < q.depth;
    return p.joint < q.joint;
  });
  std::vector<int> out;
  for (int i : order) {
    const LabelBox& b = boxes[size_t(i)];
    bool free = true;
    for (int k : out) {
      const LabelBox& o = boxes[size_t(k)];
      if (b.min.x < o.max.x && o.min.x < b.max.x && b.min.y < o.max.y && o.min.y < b.max.y) {
        free = false;
        break;
      }
    }
    if (free || b.joint == selected) out.push_back(i);
  }
  return out;
}

std::vector<JointLabel> ViewSession::labels() const {
  std::vector<JointLabel> out;
  if (!inputs_) return out;
  scene::CameraFrame f;
  if (!scene::make_camera_frame(camera_, settings_.width, settings_.height, f).empty()) return out;
  const std::vector<glm::dmat4> world = skel::world_from_joints(inputs_->skeleton, pose_);
  for (size_t j = 0; j < world.size(); ++j) {
    const glm::vec3 d = glm::vec3(world[j][3]) - f.origin;
    const float z = glm::dot(d, f.forward);
    if (!(z > 0)) continue;
    const float sx = glm::dot(d, f.right) / (z * f.tan_half_fov_y * f.aspect);
    const float sy = glm::dot(d, f.up) / (z * f.tan_half_fov_y);
    out.push_back({int(j), {(sx + 1.0f) * 0.5f * float(f.width), (1.0f - sy) * 0.5f * float(f.height)}, z});
  }
  return out;
}

void ViewSession::set_time(double t) {
  if (!has_animation()) return;
  time_ = std::clamp(t, inputs_->animation->range_start, inputs_->animation->range_end);
  skel::sample_animation(*inputs_->animation, time_, inputs_->skeleton, base_pose_);
  // The pose shown takes the animation's values where it drives a DOF and
  // keeps the edits of the DOFs it does not drive (a free joint's slides).
  skel::sample_animation(*inputs_->animation, time_, inputs_->skeleton, pose_);
  scene_dirty_ = true;
  restart();
}

bool ViewSession::step() {
  if (!inputs_) return false;
  if (!dirty_ && converged()) return false;
  const auto start = std::chrono::steady_clock::now();
  if (scene_dirty_) {
    if (std::string err = rebuild(); !err.empty()) {
      error_ = path_ + ": error: " + err;
      return false;
    }
  }
  RenderSettings st;
  st.seed = settings_.seed;
  st.threads = settings_.threads;
  apply_look(look_, st);
  RenderStats stats;
  const int w = settings_.width, h = settings_.height;
  scene::CameraFrame full;
  scene::make_camera_frame(camera_, w, h, full);
  view_.lighting = camera_lighting(look_, full.forward);  // the studio preset follows the camera
  if (dirty_) {
    // A small, one-sample picture first, so that dragging stays fluid.
    const int s = settings_.preview_scale;
    st.width = std::max(1, (w + s - 1) / s);
    st.height = std::max(1, (h + s - 1) / s);
    st.spp = 1;
    scene::make_camera_frame(camera_, st.width, st.height, view_.camera);
    preview_ = render(view_, st, stats);
    preview_ids_.clear();
    pick_rows(view_.camera, 0, st.height, preview_ids_);
    ids_.assign(size_t(w) * size_t(h), -1);
    sum_.assign(size_t(w) * size_t(h), glm::vec3(0));
    denoise_.shown.clear();
    if (look_.denoise) {
      const size_t pixels = size_t(w) * size_t(h);
      denoise_.alpha.assign(pixels, 0.0f);
      denoise_.lum_sq.assign(pixels, 0.0f);
      denoise_.albedo.assign(pixels, glm::vec3(0));
      denoise_.normal.assign(pixels, glm::vec3(0));
      denoise_.depth.assign(pixels, kDepthBackground);
      denoise_.joint_id.assign(pixels, kIdBackground);
    }
    samples_ = 0;
    band_row_ = 0;
    dirty_ = false;
    update_display(0, h);
  } else {
    // A band of rows at a time, sized from the last band's speed to take
    // about kPassBudget, so that input is answered between bands whatever
    // the image costs; a sweep over all rows adds `sweep_samples_` samples.
    // Sweeps grow from 1 sample to 8 as the picture settles (fewer passes).
    if (band_row_ == 0) sweep_samples_ = std::min({settings_.spp - samples_, 8, std::max(1, samples_ / 4)});
    const int n = sweep_samples_;
    int rows = h;
    if (row_seconds_ > 0) rows = int(kPassBudget / (row_seconds_ * n));
    rows = std::clamp((rows + kBandRows - 1) / kBandRows * kBandRows, kBandRows, h);
    st.width = w;
    st.height = h;
    st.spp = settings_.spp;
    st.first_sample = samples_;
    st.sample_count = n;
    st.row_begin = band_row_;
    st.row_end = std::min(h, band_row_ + rows);
    view_.camera = full;
    const auto t0 = std::chrono::steady_clock::now();
    const Film film = render(view_, st, stats);
    // The first sweep also finds the joint each pixel shows (one ray a
    // pixel), for the selection's marking.
    if (samples_ == 0) pick_rows(full, st.row_begin, st.row_end, ids_);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    row_seconds_ = sec / (double(st.row_end - st.row_begin) * n);
    const size_t first = size_t(st.row_begin) * size_t(w), last = size_t(st.row_end) * size_t(w);
    scene::parallel_for(tbb::blocked_range<size_t>(first, last), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) sum_[i] += glm::vec3(film.rgba[i]) * float(n);
      if (!look_.denoise) return;
      for (size_t i = r.begin(); i != r.end(); ++i) {
        denoise_.alpha[i] += film.rgba[i].a * float(n);
        denoise_.lum_sq[i] += film.lum_sq[i] * float(n);
        denoise_.albedo[i] += film.albedo[i] * float(n);
      }
      if (samples_ > 0) return;  // the centre rays are the same every sweep
      std::copy(film.normal.begin() + r.begin(), film.normal.begin() + r.end(), denoise_.normal.begin() + r.begin());
      std::copy(film.depth.begin() + r.begin(), film.depth.begin() + r.end(), denoise_.depth.begin() + r.begin());
      std::copy(film.joint_id.begin() + r.begin(), film.joint_id.begin() + r.end(),
                denoise_.joint_id.begin() + r.begin());
    });
    band_row_ = st.row_end;
    // A row either side too: the selection's ring there depends on these rows.
    update_display(std::max(0, st.row_begin - 1), std::min(h, st.row_end + 1));
    if (band_row_ >= h) {
      band_row_ = 0;
      samples_ += n;
      if (look_.denoise) {
        denoise_sweep();
        update_display(0, h);
      }
    }
  }
  last_pass_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return true;
}

void ViewSession::denoise_sweep() {
  const size_t pixels = sum_.size();
  const float inv = 1.0f / float(samples_);
  std::vector<glm::vec4> mean(pixels);
  std::vector<glm::vec3> albedo(pixels);
  std::vector<float> variance(pixels);
  const double count = samples_;
  scene::parallel_for(tbb::blocked_range<size_t>(0, pixels), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      mean[i] = glm::vec4(sum_[i], denoise_.alpha[i]) * inv;
      albedo[i] = denoise_.albedo[i] * inv;
      variance[i] = variance_of_mean(double(luminance(glm::vec4(sum_[i], 0.0f))), double(denoise_.lum_sq[i]), count);
    }
  });
  DenoiseInput in;
  in.width = settings_.width;
  in.height = settings_.height;
  in.rgba = mean;
  in.variance = variance;
  in.albedo = albedo;
  in.normal = denoise_.normal;
  in.depth = denoise_.depth;
  in.joint_id = denoise_.joint_id;
  std::string why;
  if (!denoise(in, view_denoise_params(), denoise_.shown, why, denoise_.buffers)) {
    denoise_.shown.clear();
    error_ = "cannot denoise: " + why;
  }
}

std::vector<glm::vec3> ViewSession::linear() const {
  std::vector<glm::vec3> out;
  if (samples_ == 0) return out;
  out.resize(sum_.size());
  const float inv = 1.0f / float(samples_);
  for (size_t i = 0; i < sum_.size(); ++i) out[i] = sum_[i] * inv;
  return out;
}

void ViewSession::update_display(int row_begin, int row_end) {
  const int w = settings_.width;
  if (preview_.width == 0) return;  // nothing rendered yet
  ++display_version_;
  display_.resize(size_t(w) * size_t(settings_.height) * 4);
  const int s = settings_.preview_scale;
  scene::parallel_for(tbb::blocked_range<int>(row_begin, row_end), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y) {
      // Rows the current sweep has passed hold its samples too.
      const int count = samples_ + (y < band_row_ ? sweep_samples_ : 0);
      const float inv = 1.0f / float(std::max(count, 1));
      for (int x = 0; x < w; ++x) {
        const size_t i = size_t(y) * size_t(w) + size_t(x);
        const glm::vec3 c = !denoise_.shown.empty() ? glm::vec3(denoise_.shown[i])
                            : count > 0            ? sum_[i] * inv
                                         : glm::vec3(preview_.at(std::min(x / s, preview_.width - 1),
                                                                 std::min(y / s, preview_.height - 1)));
        uint8_t* p = &display_[(size_t(y) * size_t(w) + size_t(x)) * 4];
        p[0] = to_display(table_, c.r * look_.exposure);
        p[1] = to_display(table_, c.g * look_.exposure);
        p[2] = to_display(table_, c.b * look_.exposure);
        p[3] = 255;
      }
      if (selected_ < 0) continue;
      // The selected joint: its pixels tinted, a ring of one pixel round them.
      for (int x = 0; x < w; ++x) {
        uint8_t* p = &display_[(size_t(y) * size_t(w) + size_t(x)) * 4];
        float amount = 0;
        if (shown_joint(x, y) == selected_) {
          amount = kHighlightTint;
        } else {
          for (int dy = -1; dy <= 1 && amount == 0; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int nx = x + dx, ny = y + dy;
              if (nx >= 0 && ny >= 0 && nx < w && ny < settings_.height && shown_joint(nx, ny) == selected_) {
                amount = 1;
                break;
              }
            }
        }
        if (amount == 0) continue;
        for (int c = 0; c < 3; ++c)
          p[c] = uint8_t(std::lround(float(p[c]) + amount * (float(kHighlight[c]) - float(p[c]))));
      }
    }
  });
}

std::vector<PoseSetting> ViewSession::pose_edits() const {
  if (!inputs_) return {};
  // base_pose_ is what `skelray render` poses before the settings: the
  // file's pose, or the animation's at the current time.
  return tracer::pose_edits(inputs_->skeleton, base_pose_, pose_);
}

std::string ViewSession::render_command(const std::string& output) const {
  std::string cmd = "skelray render " + shell_word(path_) + " -o " + shell_word(output) + " --width " +
                    std::to_string(settings_.width) + " --height " + std::to_string(settings_.height) + " --spp " +
                    std::to_string(settings_.spp) + " --seed " + std::to_string(settings_.seed);
  cmd += look_arguments(settings_);
  if (has_animation() && !settings_.anim.empty()) cmd += " --anim " + shell_word(settings_.anim);
  if (has_animation()) cmd += " --time " + number_text(time_);
  cmd += " " + camera_options(camera_);
  if (inputs_)
    for (const std::string& p : pose_setting_texts(inputs_->skeleton, pose_edits())) cmd += " --pose " + shell_word(p);
  return cmd;
}

std::string ViewSession::save(const std::string& base) const {
  if (!inputs_) return "nothing loaded";
  if (has_frame_pattern(base)) return "cannot save to '" + base + "': a saved view is one still, without a frame pattern";
  // What is loaded, posed as shown: the animation's pose at the current
  // time and the edits over it, as `render --anim --time --pose` poses it.
  RenderInputs inputs = *inputs_;
  inputs.pose = pose_edits();
  for (const char* ext : {".png", ".exr"}) {
    // The options a still has by default, and the view's size, samples and
    // look; then its camera as it is.
    RenderOptions o;
    static_cast<LookOptions&>(o) = settings_;
    o.file = path_;
    o.output = base + ext;
    o.width = settings_.width;
    o.height = settings_.height;
    o.spp = settings_.spp;
    o.seed = settings_.seed;
    o.threads = settings_.threads;
    o.fov = camera_.fov_y_deg;
    o.max_memory_bytes = default_max_memory();
    RenderJob job;
    int rc = kExitBadInput;
    if (std::string err = make_render_job(o, job); !err.empty()) {
      std::fprintf(stderr, "skelray render: error: %s\n", err.c_str());
    } else {
      job.quiet = true;
      job.camera = camera_;
      job.look_at_given = true;
      if (has_animation()) job.time = time_;
      job.command_line = render_command(base + ext);
      StopRequest never;  // the view's own Ctrl-C handling stays in place
      rc = run_render_job(job, inputs, never);
    }
    if (rc != kExitOk) return "cannot write " + base + ext + " (skelray render exit " + std::to_string(rc) + ")";
  }
  return {};
}

}  // namespace tracer
