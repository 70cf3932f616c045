// The glTF document export_gltf makes, read back with tinygltf's loader: its
// structure (accessors inside their views, 4-byte alignment, POSITION bounds),
// node transforms against forward kinematics, the skin's matrices and
// weights, the animation's keys; and the command's refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "skel/animation.h"
#include "skel/forward_kinematics.h"
#include "skel/pose.h"
#include "skel/skin.h"
#include "scene/materials.h"
#include "tests/test_support.h"
#include "tracer/output/gltf_export.h"
#include "tracer/output/gltf_library.h"

namespace {

using tracer::export_gltf;
using tracer::GltfExport;
using tracer::GltfExportStats;

// An exported document and the model tinygltf reads from its bytes.
struct Exported {
  std::string bytes;
  GltfExportStats stats;
  tinygltf::Model model;
};

Exported export_and_load(const GltfExport& in, bool binary) {
  Exported e;
  const std::string err = export_gltf(in, binary, e.bytes, e.stats);
  EXPECT_EQ(err, "");
  tinygltf::TinyGLTF loader;
  std::string error, warning;
  const bool ok =
      binary ? loader.LoadBinaryFromMemory(&e.model, &error, &warning,
                                           reinterpret_cast<const unsigned char*>(e.bytes.data()),
                                           unsigned(e.bytes.size()))
             : loader.LoadASCIIFromString(&e.model, &error, &warning, e.bytes.data(), unsigned(e.bytes.size()), "");
  EXPECT_TRUE(ok) << error;
  EXPECT_EQ(warning, "");
  return e;
}

// Element `i` of a float accessor, `n` components.
std::vector<float> floats(const tinygltf::Model& m, int accessor, size_t i) {
  const tinygltf::Accessor& a = m.accessors[size_t(accessor)];
  const tinygltf::BufferView& v = m.bufferViews[size_t(a.bufferView)];
  const int n = tinygltf::GetNumComponentsInType(uint32_t(a.type));
  std::vector<float> out(static_cast<size_t>(n));
  std::memcpy(out.data(), m.buffers[size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset + i * n * 4, n * 4);
  return out;
}

// Every accessor inside its view, every view inside the buffer and on a
// 4-byte boundary, POSITION's min and max its data's.
void check_structure(const tinygltf::Model& m) {
  ASSERT_EQ(m.buffers.size(), 1u);
  const size_t buffer_size = m.buffers[0].data.size();
  EXPECT_EQ(buffer_size % 4, 0u);
  for (const tinygltf::BufferView& v : m.bufferViews) {
    EXPECT_EQ(v.byteOffset % 4, 0u);
    EXPECT_LE(v.byteOffset + v.byteLength, buffer_size);
  }
  for (const tinygltf::Accessor& a : m.accessors) {
    ASSERT_GE(a.bufferView, 0);
    const tinygltf::BufferView& v = m.bufferViews[size_t(a.bufferView)];
    const size_t element = size_t(tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType)) *
                                  tinygltf::GetNumComponentsInType(uint32_t(a.type)));
    EXPECT_GT(a.count, 0u);
    EXPECT_EQ(a.byteOffset + a.count * element, v.byteLength);
  }
  for (const tinygltf::Mesh& mesh : m.meshes)
    for (const tinygltf::Primitive& p : mesh.primitives) {
      const int pos = p.attributes.at("POSITION");
      const tinygltf::Accessor& a = m.accessors[size_t(pos)];
      ASSERT_EQ(a.minValues.size(), 3u);
      ASSERT_EQ(a.maxValues.size(), 3u);
      std::vector<double> lo(3, 1e300), hi(3, -1e300);
      for (size_t i = 0; i < a.count; ++i) {
        const std::vector<float> v = floats(m, pos, i);
        for (int k = 0; k < 3; ++k) lo[size_t(k)] = std::min(lo[size_t(k)], double(v[size_t(k)])),
                                    hi[size_t(k)] = std::max(hi[size_t(k)], double(v[size_t(k)]));
      }
      EXPECT_EQ(a.minValues, lo);
      EXPECT_EQ(a.maxValues, hi);
      for (const auto& [name, index] : p.attributes) EXPECT_EQ(m.accessors[size_t(index)].count, a.count) << name;
      const tinygltf::Accessor& ix = m.accessors[size_t(p.indices)];
      EXPECT_EQ(ix.count % 3, 0u);
    }
}

// A node's local matrix from its translation and rotation.
glm::dmat4 node_local(const tinygltf::Node& n) {
  glm::dmat4 t(1.0), r(1.0);
  if (!n.translation.empty()) t[3] = glm::dvec4(n.translation[0], n.translation[1], n.translation[2], 1);
  if (!n.rotation.empty()) r = glm::mat4_cast(glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
  EXPECT_TRUE(n.scale.empty() && n.matrix.empty());
  return t * r;
}

// World matrices of the first `count` nodes, their parents found through `children`.
std::vector<glm::dmat4> node_worlds(const tinygltf::Model& m, size_t count) {
  std::vector<int> parent(m.nodes.size(), -1);
  for (size_t i = 0; i < m.nodes.size(); ++i)
    for (int c : m.nodes[i].children) parent[size_t(c)] = int(i);
  std::vector<glm::dmat4> world(count);
  for (size_t i = 0; i < count; ++i) {
    glm::dmat4 w = node_local(m.nodes[i]);
    for (int p = parent[i]; p >= 0; p = parent[size_t(p)]) w = node_local(m.nodes[size_t(p)]) * w;
    world[i] = w;
  }
  return world;
}

double max_difference(const glm::dmat4& a, const glm::dmat4& b) {
  double d = 0;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) d = std::max(d, std::abs(a[c][r] - b[c][r]));
  return d;
}

TEST(gltf_export, StillTestSkelNodesAreForwardKinematics) {
  const skel::Skeleton s = *test_support::load_sample("test.skel");
  GltfExport in;
  in.skeleton = &s;
  in.joint_colours = scene::joint_albedos(s, scene::ColorMode::kSide);
  in.poses = {skel::rest_pose(s)};
  for (bool binary : {true, false}) {
    SCOPED_TRACE(binary ? "glb" : "gltf");
    const Exported e = export_and_load(in, binary);
    check_structure(e.model);
    if (binary) {
      // The GLB header: magic, version 2, the file's length.
      uint32_t head[3];
      std::memcpy(head, e.bytes.data(), 12);
      EXPECT_EQ(std::string(e.bytes.data(), 4), "glTF");
      EXPECT_EQ(head[1], 2u);
      EXPECT_EQ(head[2], e.bytes.size());
    } else {
      EXPECT_NE(e.bytes.find("\"uri\": \"data:application/octet-stream;base64,"), std::string::npos);
    }
    const tinygltf::Model& m = e.model;
    // Six joints, six box nodes; one root.
    ASSERT_EQ(m.nodes.size(), 12u);
    EXPECT_EQ(m.scenes[0].nodes, std::vector<int>{0});
    EXPECT_TRUE(m.animations.empty());
    const std::vector<glm::dmat4> fk = skel::world_from_joints(s, in.poses[0]);
    const std::vector<glm::dmat4> world = node_worlds(m, s.joints.size());
    for (size_t j = 0; j < s.joints.size(); ++j) {
      EXPECT_EQ(m.nodes[j].name, s.joints[j].name);
      EXPECT_LT(max_difference(world[j], fk[j]), 1e-12) << j;
      // The skin's inverse bind matrix undoes the joint's world matrix.
      const tinygltf::Accessor& a = m.accessors[size_t(m.skins[0].inverseBindMatrices)];
      ASSERT_EQ(a.count, s.joints.size());
      const std::vector<float> mat = floats(m, m.skins[0].inverseBindMatrices, j);
      EXPECT_LT(max_difference(glm::dmat4(glm::make_mat4(mat.data())) * fk[j], glm::dmat4(1.0)), 1e-6) << j;
    }
    // Joint colours: test.skel's side palette has a colour per chain;
    // each box's material is its joint's colour.
    for (size_t j = 0; j < s.joints.size(); ++j) {
      const tinygltf::Node& box = m.nodes[size_t(m.nodes[j].children.back())];
      const int mat = m.meshes[size_t(box.mesh)].primitives[0].material;
      const std::vector<double>& c = m.materials[size_t(mat)].pbrMetallicRoughness.baseColorFactor;
      EXPECT_EQ(c, (std::vector<double>{in.joint_colours[j].r, in.joint_colours[j].g, in.joint_colours[j].b, 1.0}));
    }
    // A box: 24 vertices, 12 triangles, and its corners root's box.
    const tinygltf::Primitive& p = m.meshes[0].primitives[0];
    EXPECT_EQ(m.accessors[size_t(p.attributes.at("POSITION"))].count, 24u);
    EXPECT_EQ(m.accessors[size_t(p.indices)].count, 36u);
    EXPECT_EQ(m.accessors[size_t(p.attributes.at("POSITION"))].minValues, (std::vector<double>{-0.2f, -0.3f, -0.15f}));
  }
}

// Triangles face outward: each one's normal (by winding) agrees with the
// NORMAL of its vertices.
TEST(gltf_export, BoxTrianglesWindCounterClockwiseFromOutside) {
  const skel::Skeleton s = *test_support::load_sample("test.skel");
  GltfExport in;
  in.skeleton = &s;
  in.joint_colours = scene::joint_albedos(s, scene::ColorMode::kSide);
  in.poses = {skel::rest_pose(s)};
  const Exported e = export_and_load(in, true);
  const tinygltf::Model& m = e.model;
  const tinygltf::Primitive& p = m.meshes[1].primitives[0];
  const tinygltf::Accessor& ix = m.accessors[size_t(p.indices)];
  ASSERT_EQ(ix.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  const tinygltf::BufferView& v = m.bufferViews[size_t(ix.bufferView)];
  std::vector<uint16_t> index(ix.count);
  std::memcpy(index.data(), m.buffers[0].data.data() + v.byteOffset, 2 * ix.count);
  for (size_t t = 0; t < index.size(); t += 3) {
    auto pos = [&](size_t k) {
      const auto f = floats(m, p.attributes.at("POSITION"), index[t + k]);
      return glm::dvec3(f[0], f[1], f[2]);
    };
    const glm::dvec3 n = glm::cross(pos(1) - pos(0), pos(2) - pos(0));
    const auto vn = floats(m, p.attributes.at("NORMAL"), index[t]);
    EXPECT_GT(glm::dot(n, glm::dvec3(vn[0], vn[1], vn[2])), 0) << "triangle " << t / 3;
  }
}

// The wasp walking with its skin: keys at every frame, quaternions of unit
// length and each on the side of the last, every key's nodes where FK puts
// the joints; weights four a vertex summing to 1 within glTF's tolerance.
TEST(gltf_export, WaspAnimationAndSkin) {
  const skel::Skeleton s = *test_support::load_sample("wasp.skel");
  skel::Diagnostics diag;
  const std::optional<skel::Animation> anim = skel::load_animation(test_support::data_file("wasp_walk.anim"), {}, diag);
  const std::optional<skel::SkinMesh> skin = skel::load_skin(test_support::data_file("wasp.skin"), {}, diag);
  ASSERT_TRUE(anim && skin);
  GltfExport in;
  in.skeleton = &s;
  in.joint_colours = scene::joint_albedos(s, scene::ColorMode::kSide);
  in.skin = &*skin;
  in.animated = true;
  in.fps = 12;
  for (int f = 0; f <= 48; ++f) {
    skel::Pose pose = skel::rest_pose(s);
    skel::sample_animation(*anim, f / 12.0, s, pose);
    in.poses.push_back(pose);
  }
  const Exported e = export_and_load(in, true);
  check_structure(e.model);
  const tinygltf::Model& m = e.model;
  EXPECT_EQ(e.stats.frames, 49u);
  ASSERT_EQ(m.animations.size(), 1u);
  const tinygltf::Animation& a = m.animations[0];
  EXPECT_GT(a.channels.size(), 0u);
  // Key times i / 12 from 0, min and max given.
  const tinygltf::Accessor& input = m.accessors[size_t(a.samplers[0].input)];
  ASSERT_EQ(input.count, 49u);
  EXPECT_EQ(input.minValues, std::vector<double>{0.0});
  EXPECT_EQ(input.maxValues, std::vector<double>{double(float(4.0))});
  for (size_t f = 0; f < 49; ++f) EXPECT_EQ(floats(m, a.samplers[0].input, f)[0], float(double(f) / 12.0));
  // Each key's nodes: node TRS replaced by the channels' values at that key.
  tinygltf::Model keyed = m;
  for (size_t f = 0; f < 49; f += 6) {
    for (const tinygltf::AnimationChannel& c : a.channels) {
      const tinygltf::AnimationSampler& sm = a.samplers[size_t(c.sampler)];
      EXPECT_EQ(sm.interpolation, "LINEAR");
      const std::vector<float> v = floats(m, sm.output, f);
      std::vector<double>& target = c.target_path == "rotation" ? keyed.nodes[size_t(c.target_node)].rotation
                                                                  : keyed.nodes[size_t(c.target_node)].translation;
      target.assign(v.begin(), v.end());
      if (c.target_path == "rotation") {
        EXPECT_NEAR(std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2] + double(v[3]) * v[3]), 1.0, 1e-6);
        if (f > 0) {
          const std::vector<float> prev = floats(m, sm.output, f - 1);
          EXPECT_GE(v[0] * prev[0] + v[1] * prev[1] + v[2] * prev[2] + v[3] * prev[3], 0.0f);
        }
      }
    }
    const std::vector<glm::dmat4> fk = skel::world_from_joints(s, in.poses[f]);
    const std::vector<glm::dmat4> world = node_worlds(keyed, s.joints.size());
    for (size_t j = 0; j < s.joints.size(); ++j) EXPECT_LT(max_difference(world[j], fk[j]), 1e-5) << f << " " << j;
  }
  // The skinned mesh: a root node, its inverse bind matrices the bindings'.
  const tinygltf::Node& node = m.nodes.back().mesh >= 0 ? m.nodes.back() : m.nodes[m.nodes.size() - 2];
  EXPECT_EQ(node.skin, 0);
  EXPECT_TRUE(node.translation.empty() && node.rotation.empty());
  const tinygltf::Primitive& p = m.meshes[size_t(node.mesh)].primitives[0];
  ASSERT_TRUE(p.attributes.count("JOINTS_0") && p.attributes.count("WEIGHTS_0"));
  EXPECT_EQ(m.accessors[size_t(p.attributes.at("POSITION"))].count, skin->positions.size());
  EXPECT_EQ(m.accessors[size_t(p.attributes.at("JOINTS_0"))].componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  for (size_t v = 0; v < skin->positions.size(); ++v) {
    const std::vector<float> w = floats(m, p.attributes.at("WEIGHTS_0"), v);
    const float sum = w[0] + w[1] + w[2] + w[3];
    EXPECT_LE(std::abs(sum - 1.0f), 2e-7f * 4) << v;
  }
  for (size_t j = 0; j < s.joints.size(); ++j) {
    const std::vector<float> mat = floats(m, m.skins[0].inverseBindMatrices, j);
    EXPECT_LT(max_difference(glm::dmat4(glm::make_mat4(mat.data())) * skin->bindings[j], glm::dmat4(1.0)), 1e-5);
  }
}

// Six influences, one joint twice: merged, the four largest kept, the sum 1.
TEST(gltf_export, FourLargestInfluencesRenormalised) {
  skel::SkinMesh mesh;
  mesh.influence_begin = {0, 7};
  mesh.influences = {{1, 0.1f}, {2, 0.3f}, {3, 0.05f}, {4, 0.2f}, {5, 0.15f}, {2, 0.1f}, {6, 0.1f}};
  const tracer::FourInfluences f = tracer::four_influences(mesh, 0);
  EXPECT_TRUE(f.capped);
  // Joint 2: 0.4; then 4 (0.2), 5 (0.15), then 1 and 6 tie at 0.1: the lower index.
  EXPECT_EQ(f.joints, (std::array<uint16_t, 4>{2, 4, 5, 1}));
  const double kept = 0.4 + 0.2 + 0.15 + 0.1;
  EXPECT_NEAR(f.weights[1], 0.2 / kept, 1e-7);
  EXPECT_NEAR(f.weights[3], 0.1 / kept, 1e-7);
  EXPECT_LE(std::abs(f.weights[0] + f.weights[1] + f.weights[2] + f.weights[3] - 1.0f), 8e-7f);
  // Two influences: two empty slots, joint 0 and weight 0.
  mesh.influence_begin = {0, 2};
  mesh.influences = {{3, 0.25f}, {1, 0.75f}};
  const tracer::FourInfluences two = tracer::four_influences(mesh, 0);
  EXPECT_FALSE(two.capped);
  EXPECT_EQ(two.joints, (std::array<uint16_t, 4>{1, 3, 0, 0}));
  EXPECT_EQ(two.weights, (std::array<float, 4>{0.75f, 0.25f, 0, 0}));
}

TEST(gltf_export, RefusesWhatGltfCannotHold) {
  skel::Skeleton s;
  s.joints.resize(tracer::kMaxGltfSkinJoints + 1);
  for (size_t j = 1; j < s.joints.size(); ++j) s.joints[j].parent = 0;
  skel::SkinMesh mesh;
  GltfExport in;
  in.skeleton = &s;
  in.joint_colours.assign(s.joints.size(), glm::vec3(0.5f));
  in.poses = {skel::rest_pose(s)};
  in.skin = &mesh;
  std::string bytes;
  GltfExportStats stats;
  EXPECT_NE(export_gltf(in, true, bytes, stats).find("at most 65536 joints"), std::string::npos);
  EXPECT_TRUE(bytes.empty());
  in.skin = nullptr;
  in.poses.clear();
  EXPECT_EQ(export_gltf(in, true, bytes, stats), "no pose to export");
}

// The command: a bad extension, a missing folder, an input as the output,
// an unreadable skeleton: exit 2, nothing written; a good run writes a
// file that tinygltf reads.
TEST(gltf_export, CommandRefusesAndWritesNothing) {
  test_support::TempDir dir{"skelray_gltf_cli_"}, logs{"skelray_gltf_cli_logs_"};
  const std::string skel = test_support::data_file("test.skel");
  struct Case {
    std::vector<std::string> args;
    std::string said;
  };
  const std::string copy = dir.file("in.skel");
  std::filesystem::copy_file(skel, copy);
  const std::vector<Case> cases = {
      {{skel, "-o", dir.file("out.obj")}, "expects a .glb"},
      {{skel, "-o", dir.file("none/out.glb")}, "does not exist"},
      {{copy, "--anim", dir.file("x.glb"), "-o", dir.file("x.glb")}, "it would be overwritten"},
      {{dir.file("missing.skel"), "-o", dir.file("out.glb")}, "cannot open"},
      {{skel, "--fps", "0", "-o", dir.file("out.glb")}, "--fps"},
      {{skel, "--colors", "plaid", "-o", dir.file("out.glb")}, "plaid"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"export"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const test_support::RunResult r = test_support::run_skelray(args, logs);
    EXPECT_EQ(r.exit_code, 2) << c.said;
    EXPECT_NE(r.err.find(c.said), std::string::npos) << r.err;
  }
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) files += entry.path() != copy;
  EXPECT_EQ(files, 0u);
  const test_support::RunResult ok = test_support::run_skelray({"export", skel, "-o", dir.file("t.glb")}, logs);
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.err.find("wrote"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir.file("t.glb")));
}

}  // namespace

namespace {

TEST(gltf_export, ABvhClipExportsAtItsOwnFrameRate) {
  // bvh_test2.bvh: "Frames: 61", "Frame Time: 0.008333": without --fps its
  // 61 frames, keyed i * 0.008333 s apart, as the render plays them.
  test_support::TempDir dir("gltf_bvh"), logs("gltf_bvh_logs");
  const std::string out = dir.file("clip.glb");
  const test_support::RunResult r =
      test_support::run_skelray({"export", test_support::data_file("bvh_test2.bvh"), "-o", out}, logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g", 1.0 / 0.008333);
  EXPECT_NE(r.err.find(std::string("61 frames at ") + rate + " fps"), std::string::npos) << r.err;
  const std::string bytes = test_support::file_bytes(out);
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string error, warning;
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&m, &error, &warning, reinterpret_cast<const unsigned char*>(bytes.data()),
                                          unsigned(bytes.size())))
      << error;
  ASSERT_EQ(m.animations.size(), 1u);
  EXPECT_EQ(m.animations[0].name, "bvh_test2");
  const tinygltf::Accessor& input = m.accessors[size_t(m.animations[0].samplers[0].input)];
  EXPECT_EQ(input.count, 61u);
  ASSERT_EQ(input.maxValues.size(), 1u);
  EXPECT_NEAR(input.maxValues[0], 60 * 0.008333, 1e-6);
  // --fps still overrides it: the clip's 60 * 0.008333 = 0.49998 s at 10
  // fps holds frames 0, 0.1, ..., 0.4: 5 of them.
  const test_support::RunResult slow =
      test_support::run_skelray({"export", test_support::data_file("bvh_test2.bvh"), "--fps", "10", "-o", out}, logs);
  ASSERT_EQ(slow.exit_code, 0) << slow.err;
  EXPECT_NE(slow.err.find("5 frames at 10 fps"), std::string::npos) << slow.err;
}

}  // namespace
