// `skelray info`: the joint tree as text, or as JSON with world matrices, corners and skinned vertices.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

#include "skel/animation.h"
#include "skel/drawn_shape.h"
#include "skel/forward_kinematics.h"
#include "tracer/cli/commands.h"
#include "tracer/job/inputs.h"
#include "tracer/output/json_text.h"

namespace tracer {
namespace {

// Shortest text that reads back as the same double.
std::string num(double v) {
  if (v == 0) v = 0;  // no "-0"
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string json_vec(const glm::dvec3& v) { return "[" + num(v.x) + ", " + num(v.y) + ", " + num(v.z) + "]"; }

// Row-major 4×4 (glm stores columns).
std::string json_matrix(const glm::dmat4& m) {
  std::string out = "[";
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out += num(m[c][r]) + (r == 3 && c == 3 ? "]" : ", ");
  return out;
}

// Row-major 3×3, as `orient` is written.
std::string json_matrix(const glm::dmat3& m) {
  std::string out = "[";
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out += num(m[c][r]) + (r == 2 && c == 2 ? "]" : ", ");
  return out;
}

// The "skin" member: the mesh's file, counts and skinned vertices (posed
// positions and normals, in vertex order).
void append_skin_json(const skel::SkinMesh& mesh, const std::vector<glm::dmat4>& world, std::string& out) {
  std::vector<glm::vec3> p, n;
  skel::skin_vertices(mesh, world, p, n);
  out += ",\n  \"skin\": {\"file\": " + json_string(mesh.path) + ", \"vertex_count\": " + std::to_string(p.size()) +
         ", \"triangle_count\": " + std::to_string(mesh.triangles.size());
  if (!mesh.texture.empty()) out += ", \"texture\": " + json_string(mesh.texture);
  for (const auto* field : {&p, &n}) {
    out += field == &p ? ",\n    \"vertices\": [" : "],\n    \"normals\": [";
    for (size_t v = 0; v < field->size(); ++v) {
      out += (v ? ", " : "") + json_vec(glm::dvec3((*field)[v]));
      if (out.size() > (1u << 20)) {
        std::fwrite(out.data(), 1, out.size(), stdout);
        out.clear();
      }
    }
  }
  out += "]}";
}

void print_json(const skel::Skeleton& s, const skel::Pose& pose, const std::vector<glm::dmat4>& world,
                const skel::SkinMesh* skin) {
  const skel::Bounds b = skel::skeleton_bounds(s, world);
  const skel::DrawnShape shape(s);
  std::string out = "{\n  \"file\": " + json_string(s.source) +
                    ",\n  \"joint_shape\": " + json_string(skel::joint_shape_name(s.shape)) + ",\n  \"joints\": [";
  for (size_t i = 0; i < s.joints.size(); ++i) {
    const skel::Joint& j = s.joints[i];
    out += i ? ",\n    {" : "\n    {";
    out += "\"name\": " + json_string(j.name) + ", \"type\": " + json_string(skel::joint_type_keyword(j.type)) +
           ", \"parent\": " + std::to_string(j.parent);
    out += ", \"pose\": [" + num(pose.dofs[i][skel::kRotX]) + ", " + num(pose.dofs[i][skel::kRotY]) + ", " +
           num(pose.dofs[i][skel::kRotZ]) + "]";
    out += ", \"local\": " + json_matrix(skel::local_from_joint(s, pose, i)) + ", \"world\": " + json_matrix(world[i]);
    out += ", \"box_min\": " + json_vec(j.box_min) + ", \"box_max\": " + json_vec(j.box_max) +
           ", \"orient\": " + json_matrix(j.orient) + ", \"corners\": [";
    // Eight corners of each drawn piece, piece after piece (none for a joint that draws nothing).
    for (size_t p = shape.first_piece(i); p < shape.first_piece(i + 1); ++p) {
      const auto corners = skel::piece_corners_world(shape.piece(p), world[i]);
      for (int k = 0; k < 8; ++k) out += (p > shape.first_piece(i) || k ? ", " : "") + json_vec(corners[size_t(k)]);
    }
    out += "]}";
    if (out.size() > (1u << 20)) {
      std::fwrite(out.data(), 1, out.size(), stdout);
      out.clear();
    }
  }
  out += "\n  ],\n  \"bounds\": {\"min\": " + json_vec(b.min) + ", \"max\": " + json_vec(b.max) + "}";
  if (skin) append_skin_json(*skin, world, out);
  out += "\n}\n";
  std::fwrite(out.data(), 1, out.size(), stdout);
}

std::string dof_triplet(const std::array<double, skel::kDofCount>& dofs, int base) {
  auto v = [&](int d) { return num(dofs[size_t(base + d)]); };
  return "(" + v(0) + ", " + v(1) + ", " + v(2) + ")";
}

// The tree, one joint a line; `asked` is what the file or the animation
// asks of each DOF before clamping, so a clamp can be shown.
void print_tree(const skel::Skeleton& s, const skel::Pose& pose, const skel::Pose& asked,
                const std::vector<glm::dmat4>& world) {
  int roots = 0, depth = 0;
  for (const skel::Joint& j : s.joints) {
    roots += j.parent < 0;
    depth = std::max(depth, j.depth);
  }
  std::printf("%s: %s, %d root%s, depth %d\n", s.source.c_str(), joints_summary(s).c_str(), roots,
              roots == 1 ? "" : "s", depth);
  for (size_t i = 0; i < s.joints.size(); ++i) {
    const skel::Joint& j = s.joints[i];
    // Indentation shows depth up to a point; deeper joints say their depth,
    // so a 100,000-deep chain prints in linear, not quadratic, space.
    constexpr int kMaxIndent = 24;
    std::string line(size_t(2 * std::min(j.depth, kMaxIndent)), ' ');
    if (j.depth > kMaxIndent) line += "(depth " + std::to_string(j.depth) + ") ";
    line += "[" + std::to_string(i) + "] " + j.name + (j.name_generated ? " (unnamed)" : "");
    line += "  " + std::string(skel::joint_type_keyword(j.type));
    line += "  pivot " + json_vec(glm::dvec3(world[i][3]));
    for (int base : {int(skel::kRotX), int(skel::kTransX)}) {
      bool any_active = false, any_clamped = false;
      for (int d = 0; d < 3; ++d) {
        any_active |= j.dofs[size_t(base + d)].active;
        any_clamped |= pose.dofs[i][size_t(base + d)] != asked.dofs[i][size_t(base + d)];
      }
      if (!any_active) continue;
      line += base == skel::kRotX ? "  pose " : "  slide ";
      line += dof_triplet(pose.dofs[i], base);
      if (any_clamped) line += "* (clamped from " + dof_triplet(asked.dofs[i], base) + ")";
      for (int d = 0; d < 3; ++d) {
        const skel::DofState& dof = j.dofs[base + d];
        if (!dof.active) continue;
        if (dof.min > -skel::kUnlimited || dof.max < skel::kUnlimited)
          line += std::string("  ") + (base == skel::kRotX ? "rot" : "trans") + "xyz"[d] + " [" + num(dof.min) +
                  ", " + num(dof.max) + "]";
      }
    }
    std::puts(line.c_str());
  }
}

void print_skin_summary(const skel::SkinMesh& mesh, const std::vector<glm::dmat4>& world) {
  std::vector<glm::vec3> p, n;
  skel::skin_vertices(mesh, world, p, n);
  skel::Bounds b;
  for (const glm::vec3& v : p) b.extend(glm::dvec3(v));
  std::printf("%s: %zu vertices, %zu triangles%s%s, posed bounds %s to %s\n", mesh.path.c_str(), p.size(),
              mesh.triangles.size(), mesh.texture.empty() ? "" : ", texture ", mesh.texture.c_str(),
              json_vec(b.min).c_str(), json_vec(b.max).c_str());
}

}  // namespace

int run_info(const InfoOptions& o) {
  auto bad_input = [](const std::string& message) {
    std::fprintf(stderr, "%s\n", message.c_str());
    return kExitBadInput;
  };
  LoadReport skeleton_report;
  std::optional<skel::Skeleton> s;
  std::optional<skel::Animation> motion;  // a BVH file's own
  if (skel::is_bvh_path(o.file)) {
    skel::BvhImport import;
    if (std::string err = make_bvh_import(o.scale, o.up_axis, import); !err.empty())
      return bad_input("skelray info: error: " + err);
    if (!o.anim.empty())
      return bad_input("skelray info: error: --anim: '" + o.file + "' is a BVH file, which carries its own motion");
    std::optional<skel::MotionCapture> capture =
        load_motion_capture_file(o.file, o.strict, ~uint64_t{0}, o.shape, import, skeleton_report);
    if (capture) {
      s = std::move(capture->skeleton);
      motion = std::move(capture->animation);
    }
  } else {
    if (o.scale != 1 || o.up_axis != "y")
      return bad_input("skelray info: error: --scale and --up-axis read BVH files; '" + o.file + "' is not one");
    s = load_skeleton_file(o.file, o.strict, ~uint64_t{0}, o.shape, skeleton_report);
  }
  print_report(skeleton_report);
  if (!s) return kExitBadInput;
  // What the file (or the animation at --time) asks, and the pose it gives.
  skel::Pose asked = skel::written_pose(*s);
  if (motion) {
    if (!std::isfinite(o.time)) return bad_input("skelray info: error: --time must be a finite number of seconds");
    skel::sample_animation_unclamped(*motion, o.time, *s, asked);
  }
  if (!o.anim.empty()) {
    LoadReport anim_report;
    std::optional<skel::Animation> anim = load_animation_file(o.anim, o.strict, *s, anim_report);
    print_report(anim_report);
    if (!anim) return kExitBadInput;
    if (!std::isfinite(o.time)) {
      std::fprintf(stderr, "skelray info: error: --time must be a finite number of seconds\n");
      return kExitBadInput;
    }
    skel::sample_animation_unclamped(*anim, o.time, *s, asked);
  }
  skel::Pose pose = asked;
  skel::clamp_pose(*s, pose);
  std::optional<skel::SkinMesh> skin;
  if (!o.skin.empty()) {
    LoadReport skin_report;
    skin = load_skin_file(o.skin, o.strict, *s, ~uint64_t{0}, skin_report);
    print_report(skin_report);
    if (!skin) return kExitBadInput;
  }
  const std::vector<glm::dmat4> world = skel::world_from_joints(*s, pose);
  if (o.json) {
    print_json(*s, pose, world, skin ? &*skin : nullptr);
  } else {
    print_tree(*s, pose, asked, world);
    if (skin) print_skin_summary(*skin, world);
  }
  return kExitOk;
}

}  // namespace tracer
