// glTF 2.0 export through tinygltf: the document built from a skeleton, its poses and skin, then serialised.
#include "tracer/output/gltf_export.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <tuple>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

#include "skel/drawn_shape.h"
#include "skel/forward_kinematics.h"
#include "tracer/output/cryptomatte.h"
#include "tracer/output/gltf_library.h"

namespace tracer {
namespace {

// Appends typed arrays to the one buffer, each in a buffer view of its own
// starting on a 4-byte boundary (glTF's alignment for every component type).
class BufferWriter {
 public:
  explicit BufferWriter(tinygltf::Model& model) : model_(model) {
    model_.buffers.resize(1);
  }

  // A buffer view over `size` bytes at `data`; target 0 for none.
  int view(const void* data, size_t size, int target) {
    std::vector<unsigned char>& bytes = model_.buffers[0].data;
    bytes.resize((bytes.size() + 3) / 4 * 4, 0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = bytes.size();
    v.byteLength = size;
    v.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    bytes.insert(bytes.end(), p, p + size);
    model_.bufferViews.push_back(std::move(v));
    return int(model_.bufferViews.size() - 1);
  }

  // An accessor over a view of its own: `count` elements of `type`
  // (TINYGLTF_TYPE_*) made of `component` (TINYGLTF_COMPONENT_TYPE_*).
  template <typename T>
  int accessor(const std::vector<T>& values, int component, int type, size_t count, int target,
               std::vector<double> min = {}, std::vector<double> max = {}) {
    tinygltf::Accessor a;
    a.bufferView = view(values.data(), values.size() * sizeof(T), target);
    a.byteOffset = 0;
    a.componentType = component;
    a.type = type;
    a.count = count;
    a.minValues = std::move(min);
    a.maxValues = std::move(max);
    model_.accessors.push_back(std::move(a));
    return int(model_.accessors.size() - 1);
  }

  // Vertex positions (x, y, z triples) with the min and max glTF requires of POSITION.
  int positions(const std::vector<float>& xyz) {
    std::vector<double> lo(3, 0), hi(3, 0);
    for (size_t i = 0; i < xyz.size(); ++i) {
      const double v = xyz[i];
      if (i < 3 || v < lo[i % 3]) lo[i % 3] = v;
      if (i < 3 || v > hi[i % 3]) hi[i % 3] = v;
    }
    return accessor(xyz, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, xyz.size() / 3,
                    TINYGLTF_TARGET_ARRAY_BUFFER, lo, hi);
  }

  // Triangle indices, as unsigned shorts where every vertex index fits.
  int indices(const std::vector<uint32_t>& index, size_t vertex_count) {
    if (vertex_count <= 65535) {
      std::vector<uint16_t> narrow(index.begin(), index.end());
      return accessor(narrow, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, narrow.size(),
                      TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    }
    return accessor(index, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, index.size(),
                    TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  }

 private:
  tinygltf::Model& model_;
};

void push_vec3(std::vector<float>& out, const glm::dvec3& v) {
  out.push_back(float(v.x));
  out.push_back(float(v.y));
  out.push_back(float(v.z));
}

// A joint's drawn pieces in its own space: 24 vertices (flat faces) and 12
// triangles a box, counter-clockwise seen from outside.
struct BoxGeometry {
  std::vector<float> positions, normals;
  std::vector<uint32_t> index;
};

void add_box(const skel::BoxPiece& piece, BoxGeometry& g) {
  const std::array<glm::dvec3, 8> corner = skel::piece_corners_world(piece, glm::dmat4(1.0));
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;  // (u, v, axis) is right-handed
    for (int side = 0; side < 2; ++side) {
      glm::dvec3 n(0);
      n[axis] = side ? 1 : -1;
      n = piece.orient * n;
      const auto base = uint32_t(g.positions.size() / 3);
      // The face's corners round its square in u then v: counter-clockwise
      // about +axis, so reversed on the minus side.
      const int round[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      for (const auto& [bu, bv] : round) {
        const int k = (side << axis) | (bu << u) | (bv << v);
        push_vec3(g.positions, corner[size_t(k)]);
        push_vec3(g.normals, n);
      }
      const uint32_t tri[2][3] = {{0, 1, 2}, {0, 2, 3}};
      for (const auto& t : tri)
        for (int c = 0; c < 3; ++c) g.index.push_back(base + (side ? t[c] : t[2 - c]));
    }
  }
}

// The upper 3×3 of a local matrix as a unit quaternion, glTF's (x, y, z, w).
std::array<double, 4> rotation_of(const glm::dmat4& local) {
  const glm::dquat q = glm::normalize(glm::quat_cast(glm::dmat3(local)));
  return {q.x, q.y, q.z, q.w};
}

std::array<double, 3> translation_of(const glm::dmat4& local) { return {local[3].x, local[3].y, local[3].z}; }

std::vector<double> column_major(const glm::dmat4& m) {
  std::vector<double> out;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) out.push_back(m[c][r]);
  return out;
}

tinygltf::Material material(const std::string& name, const glm::vec3& colour) {
  tinygltf::Material m;
  m.name = name;
  // Lambert albedos: a rough dielectric of that base colour.
  m.pbrMetallicRoughness.baseColorFactor = {colour.r, colour.g, colour.b, 1.0};
  m.pbrMetallicRoughness.metallicFactor = 0;
  m.pbrMetallicRoughness.roughnessFactor = 1;
  return m;
}

}  // namespace

FourInfluences four_influences(const skel::SkinMesh& mesh, size_t vertex) {
  // Repeated joints merged first: glTF names each joint once a vertex.
  std::map<int, double> by_joint;
  for (int i = mesh.influence_begin[vertex]; i < mesh.influence_begin[vertex + 1]; ++i) {
    const skel::SkinInfluence& inf = mesh.influences[size_t(i)];
    if (inf.weight > 0) by_joint[inf.joint] += double(inf.weight);
  }
  std::vector<std::pair<int, double>> order(by_joint.begin(), by_joint.end());
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  FourInfluences out;
  out.capped = order.size() > 4;
  order.resize(std::min<size_t>(order.size(), 4));
  double sum = 0;
  for (const auto& [joint, weight] : order) sum += weight;
  if (order.empty() || !(sum > 0)) return out;
  for (size_t k = 0; k < order.size(); ++k) {
    out.joints[k] = uint16_t(order[k].first);
    out.weights[k] = float(order[k].second / sum);
  }
  // The sum in float, as a reader adds them, put right on the largest.
  for (int pass = 0; pass < 2; ++pass) {
    const float s = out.weights[0] + out.weights[1] + out.weights[2] + out.weights[3];
    out.weights[0] += 1.0f - s;
  }
  return out;
}

std::string export_gltf(const GltfExport& in, bool binary, std::string& bytes, GltfExportStats& stats) {
  stats = {};
  const skel::Skeleton& s = *in.skeleton;
  const size_t joints = s.joints.size();
  if (in.poses.empty()) return "no pose to export";
  if (in.joint_colours.size() != joints) return "expected one colour per joint";
  if (in.skin && joints > kMaxGltfSkinJoints)
    return "a skinned mesh can name at most " + std::to_string(kMaxGltfSkinJoints) + " joints in glTF (JOINTS_0), found " +
           std::to_string(joints);

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = in.generator;
  BufferWriter buffer(model);

  // The joints: node j is joint j, with its local transform in poses[0].
  const std::vector<std::string> names = crypto_joint_names(s);
  model.nodes.resize(joints);
  std::vector<int> roots;
  for (size_t j = 0; j < joints; ++j) {
    tinygltf::Node& n = model.nodes[j];
    n.name = names[j];
    const glm::dmat4 local = skel::local_from_joint(s, in.poses[0], j);
    const auto t = translation_of(local);
    const auto r = rotation_of(local);
    if (t != std::array<double, 3>{0, 0, 0}) n.translation.assign(t.begin(), t.end());
    if (r != std::array<double, 4>{0, 0, 0, 1}) n.rotation.assign(r.begin(), r.end());
    if (s.joints[j].parent < 0) roots.push_back(int(j));
    else model.nodes[size_t(s.joints[j].parent)].children.push_back(int(j));
  }

  // One material per distinct joint colour, in the order joints first use them.
  std::map<std::tuple<float, float, float>, int> material_of;
  auto material_for = [&](const glm::vec3& c) {
    const auto key = std::make_tuple(c.r, c.g, c.b);
    auto [it, added] = material_of.emplace(key, int(model.materials.size()));
    if (added) model.materials.push_back(material("joint colour " + std::to_string(it->second), c));
    return it->second;
  };

  // What each joint draws, on a child node of its own (identity transform).
  const skel::DrawnShape shape(s);
  for (size_t j = 0; j < joints; ++j) {
    if (shape.first_piece(j) == shape.first_piece(j + 1)) continue;
    BoxGeometry g;
    for (size_t p = shape.first_piece(j); p < shape.first_piece(j + 1); ++p) add_box(shape.piece(p), g);
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = buffer.positions(g.positions);
    prim.attributes["NORMAL"] = buffer.accessor(g.normals, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3,
                                                g.normals.size() / 3, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.indices = buffer.indices(g.index, g.positions.size() / 3);
    prim.material = material_for(in.joint_colours[j]);
    tinygltf::Mesh mesh;
    mesh.name = names[j] + " " + skel::joint_shape_name(s.shape);
    mesh.primitives.push_back(std::move(prim));
    model.meshes.push_back(std::move(mesh));
    tinygltf::Node box;
    box.name = names[j] + " " + skel::joint_shape_name(s.shape);
    box.mesh = int(model.meshes.size() - 1);
    model.nodes.push_back(std::move(box));
    model.nodes[j].children.push_back(int(model.nodes.size() - 1));
    ++stats.box_meshes;
  }

  // The joints as a skin, so that importers make an armature of them.
  {
    tinygltf::Skin skin;
    skin.name = "skeleton";
    std::vector<float> inverse_bind;
    inverse_bind.reserve(16 * joints);
    const std::vector<glm::dmat4> world = in.skin ? std::vector<glm::dmat4>{} : skel::world_from_joints(s, in.poses[0]);
    for (size_t j = 0; j < joints; ++j) {
      glm::dmat4 ibm = glm::inverse(in.skin ? in.skin->bindings[j] : world[j]);
      ibm = glm::dmat4(glm::dvec4(ibm[0].x, ibm[0].y, ibm[0].z, 0), glm::dvec4(ibm[1].x, ibm[1].y, ibm[1].z, 0),
                       glm::dvec4(ibm[2].x, ibm[2].y, ibm[2].z, 0), glm::dvec4(ibm[3].x, ibm[3].y, ibm[3].z, 1));
      for (double v : column_major(ibm)) inverse_bind.push_back(float(v));
      skin.joints.push_back(int(j));
    }
    skin.inverseBindMatrices =
        buffer.accessor(inverse_bind, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, joints, 0);
    model.skins.push_back(std::move(skin));
  }

  // The skinned mesh: bind-pose (world) positions on a root node.
  int skinned_node = -1;
  if (in.skin) {
    const skel::SkinMesh& m = *in.skin;
    const size_t vertices = m.positions.size();
    std::vector<float> p, n, w;
    std::vector<uint16_t> jt;
    p.reserve(3 * vertices);
    n.reserve(3 * vertices);
    w.reserve(4 * vertices);
    jt.reserve(4 * vertices);
    for (size_t v = 0; v < vertices; ++v) {
      push_vec3(p, m.positions[v]);
      const double len = glm::length(m.normals[v]);
      push_vec3(n, len > 0 ? m.normals[v] / len : glm::dvec3(0, 1, 0));
      const FourInfluences f = four_influences(m, v);
      jt.insert(jt.end(), f.joints.begin(), f.joints.end());
      w.insert(w.end(), f.weights.begin(), f.weights.end());
      stats.capped_vertices += f.capped;
    }
    std::vector<uint32_t> index;
    index.reserve(3 * m.triangles.size());
    for (const auto& t : m.triangles)
      for (int c : t) index.push_back(uint32_t(c));
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = buffer.positions(p);
    prim.attributes["NORMAL"] =
        buffer.accessor(n, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, vertices, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["JOINTS_0"] = buffer.accessor(jt, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4,
                                                  vertices, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["WEIGHTS_0"] =
        buffer.accessor(w, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, vertices, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.indices = buffer.indices(index, vertices);
    model.materials.push_back(material("skin", in.skin_colour));
    prim.material = int(model.materials.size() - 1);
    tinygltf::Mesh mesh;
    mesh.name = "skin";
    mesh.primitives.push_back(std::move(prim));
    model.meshes.push_back(std::move(mesh));
    tinygltf::Node node;
    node.name = "skin";
    node.mesh = int(model.meshes.size() - 1);
    node.skin = 0;
    model.nodes.push_back(std::move(node));
    skinned_node = int(model.nodes.size() - 1);
    stats.skin_vertices = vertices;
  }

  // The animation: every frame a key of every joint whose value changes.
  if (in.animated) {
    const size_t frames = in.poses.size();
    std::vector<std::vector<float>> rotation(joints), translation(joints);
    std::vector<char> rotates(joints, 0), moves(joints, 0);
    std::vector<std::array<double, 4>> last(joints);
    std::vector<std::array<double, 3>> first_t(joints);
    for (size_t f = 0; f < frames; ++f) {
      for (size_t j = 0; j < joints; ++j) {
        const glm::dmat4 local = skel::local_from_joint(s, in.poses[f], j);
        std::array<double, 4> q = rotation_of(local);
        const std::array<double, 3> t = translation_of(local);
        if (f == 0) {
          first_t[j] = t;
        } else {
          // The sign nearest the last key's, so LINEAR takes the short way.
          const double dot = q[0] * last[j][0] + q[1] * last[j][1] + q[2] * last[j][2] + q[3] * last[j][3];
          if (dot < 0)
            for (double& c : q) c = -c;
          rotates[j] |= q != last[j];
          moves[j] |= t != first_t[j];
        }
        last[j] = q;
        for (double c : q) rotation[j].push_back(float(c));
        for (double c : t) translation[j].push_back(float(c));
      }
    }
    std::vector<float> times(frames);
    for (size_t f = 0; f < frames; ++f) times[f] = float(double(f) / in.fps);
    tinygltf::Animation anim;
    anim.name = in.animation_name;
    const int input = buffer.accessor(times, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, frames, 0,
                                      {double(times.front())}, {double(times.back())});
    auto add_channel = [&](size_t j, const std::vector<float>& values, int type, const char* path) {
      tinygltf::AnimationSampler sampler;
      sampler.input = input;
      sampler.output = buffer.accessor(values, TINYGLTF_COMPONENT_TYPE_FLOAT, type, frames, 0);
      sampler.interpolation = "LINEAR";
      anim.samplers.push_back(std::move(sampler));
      tinygltf::AnimationChannel channel;
      channel.sampler = int(anim.samplers.size() - 1);
      channel.target_node = int(j);
      channel.target_path = path;
      anim.channels.push_back(std::move(channel));
    };
    for (size_t j = 0; j < joints; ++j) {
      if (rotates[j]) add_channel(j, rotation[j], TINYGLTF_TYPE_VEC4, "rotation");
      if (moves[j]) add_channel(j, translation[j], TINYGLTF_TYPE_VEC3, "translation");
    }
    stats.frames = frames;
    stats.channels = anim.channels.size();
    if (!anim.channels.empty()) model.animations.push_back(std::move(anim));
  }

  // The scene: the skeleton under one root (glTF's skins need a common
  // root; a forest gets an identity node above its roots), the skinned mesh
  // beside it.
  tinygltf::Scene scene;
  scene.name = s.source.empty() ? "skeleton" : std::filesystem::path(s.source).stem().string();
  if (roots.size() > 1) {
    tinygltf::Node top;
    top.name = "skeleton";
    top.children = roots;
    model.nodes.push_back(std::move(top));
    roots = {int(model.nodes.size() - 1)};
  }
  scene.nodes = roots;
  if (skinned_node >= 0) scene.nodes.push_back(skinned_node);
  model.scenes.push_back(std::move(scene));
  model.defaultScene = 0;

  model.buffers[0].data.resize((model.buffers[0].data.size() + 3) / 4 * 4, 0);
  stats.nodes = model.nodes.size();
  stats.materials = model.materials.size();
  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, out, /*prettyPrint=*/!binary, binary)) return "tinygltf could not serialise the file";
  bytes = std::move(out).str();
  stats.bytes = bytes.size();
  return {};
}

}  // namespace tracer
