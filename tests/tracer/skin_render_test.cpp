// Renders of skinned meshes. Through the library: the silhouette must cover
// the projection of every skinned vertex (projected here with a pinhole
// camera worked out from the camera frame), the same pixels on 1 and 2
// threads, and each pixel attributed to the joint a vertex there is bound
// to. Through the program: --skin, --boxes, textures by colour, the
// located errors and warnings, and info --skin --json against vertices
// moved by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <glm/geometric.hpp>

#include "scene/camera.h"
#include "scene/embree_scene.h"
#include "scene/materials.h"
#include "skel/forward_kinematics.h"
#include "skel/skin.h"
#include "tests/embree_support.h"
#include "tests/test_support.h"
#include "tests/tracer/plate_fixture.h"
#include "tracer/output/cryptomatte.h"
#include "tracer/kernel/render.h"

namespace {

using test_support::data_file;
using test_support::RunResult;
using test_support::run_skelray;
using test_support::TempDir;

// A skeleton, its mesh and the scene of them posed as written.
struct Skinned {
  skel::Skeleton skeleton;
  skel::SkinMesh mesh;
  std::vector<glm::dmat4> world;
  std::vector<glm::vec3> p, n;  // skinned vertices and normals
  scene::EmbreeDevice device;
  scene::SkeletonScene scene;
  tracer::SceneView view;
};

std::unique_ptr<Skinned> make_skinned(const std::string& skel_name, const std::string& skin_name, int width,
                                      int height, bool ground = false) {
  auto out = std::make_unique<Skinned>();
  std::optional<skel::Skeleton> s = test_support::load_sample(skel_name);
  skel::Diagnostics diag;
  std::optional<skel::SkinMesh> m = skel::load_skin(data_file(skin_name), {}, diag);
  EXPECT_TRUE(m) << test_support::all_messages(diag);
  if (!s || !m) return nullptr;
  out->skeleton = std::move(*s);
  out->mesh = std::move(*m);
  out->world = skel::world_from_joints(out->skeleton, skel::rest_pose(out->skeleton));
  skel::skin_vertices(out->mesh, out->world, out->p, out->n);
  scene::SceneOptions o;
  o.ground = ground;
  o.boxes = false;
  o.skin = &out->mesh;
  EXPECT_EQ(scene::build_scene(out->device, out->skeleton, out->world, o, out->scene), "");
  std::vector<glm::dvec3> points(out->p.begin(), out->p.end());
  const scene::Camera cam = scene::frame_points(points, scene::View::kThreeQuarter, width, height);
  EXPECT_EQ(scene::make_camera_frame(cam, width, height, out->view.camera), "");
  out->view.scene = &out->scene;
  out->view.joint_albedo = scene::joint_albedos(out->skeleton, scene::ColorMode::kJoint);
  for (const skel::Joint& j : out->skeleton.joints) {
    out->view.crypto_joint_ids[0].push_back(tracer::crypto_id(j.name));
    out->view.crypto_joint_ids[1].push_back(tracer::crypto_id(j.name));
  }
  return out;
}

// The pixel a world point projects to through the pinhole the renderer's
// camera rays describe: direction = forward + sx·right + sy·up, with sx, sy
// spanning ±tan(fov/2)·(aspect, 1) across the image.
bool project(const scene::CameraFrame& c, const glm::vec3& p, int& x, int& y) {
  const glm::vec3 d = p - c.origin;
  const float z = glm::dot(d, c.forward);
  if (z <= 0) return false;
  const float sx = glm::dot(d, c.right) / z, sy = glm::dot(d, c.up) / z;
  const float fx = (sx / (c.tan_half_fov_y * c.aspect) + 1.0f) * 0.5f * float(c.width);
  const float fy = (1.0f - sy / c.tan_half_fov_y) * 0.5f * float(c.height);
  x = int(std::floor(fx));
  y = int(std::floor(fy));
  return x >= 0 && y >= 0 && x < c.width && y < c.height;
}

tracer::RenderSettings settings(int w, int h, int spp, int threads) {
  tracer::RenderSettings st;
  st.width = w;
  st.height = h;
  st.spp = spp;
  st.threads = threads;
  st.transparent = true;
  return st;
}

TEST(SkinRender, SilhouetteCoversEverySkinnedVertex) {
  auto s = make_skinned("wasp.skel", "wasp.skin", 480, 270);
  ASSERT_TRUE(s);
  tracer::RenderStats stats;
  const tracer::Film film = tracer::render(s->view, settings(480, 270, 16, 0), stats);
  int inside = 0;
  for (size_t v = 0; v < s->p.size(); ++v) {
    int x, y;
    ASSERT_TRUE(project(s->view.camera, s->p[v], x, y)) << "vertex " << v << " is framed";
    ++inside;
    EXPECT_GT(film.rgba[film.index(x, y)].a, 0.0f) << "vertex " << v << " at pixel " << x << "," << y;
  }
  EXPECT_EQ(inside, int(s->p.size()));
  // And the silhouette is the mesh, not the whole frame: the corners are empty.
  EXPECT_EQ(film.rgba[film.index(0, 0)].a, 0.0f);
  EXPECT_EQ(film.rgba[film.index(479, 269)].a, 0.0f);
}

TEST(SkinRender, OneAndTwoThreadsGiveTheSamePixels) {
  auto s = make_skinned("wasp.skel", "wasp.skin", 200, 120, true);
  ASSERT_TRUE(s);
  tracer::RenderStats a, b;
  tracer::RenderSettings st = settings(200, 120, 8, 1);
  st.aovs = true;
  const tracer::Film one = tracer::render(s->view, st, a);
  st.threads = 2;
  const tracer::Film two = tracer::render(s->view, st, b);
  ASSERT_EQ(one.rgba.size(), two.rgba.size());
  EXPECT_TRUE(std::equal(one.rgba.begin(), one.rgba.end(), two.rgba.begin()));
  EXPECT_TRUE(std::equal(one.joint_id.begin(), one.joint_id.end(), two.joint_id.begin()));
  EXPECT_TRUE(std::equal(one.normal.begin(), one.normal.end(), two.normal.begin()));
}

// The first hit along the camera ray toward `p`: its distance, or infinity.
float first_hit(const Skinned& s, const glm::vec3& p) {
  const glm::vec3 o = s.view.camera.origin;
  const test_support::RayHit h = test_support::cast_ray(s.scene.root.get(), o, glm::normalize(p - o));
  return h.hit ? float(h.t) : INFINITY;
}

// Vertices bound at least 90% to one joint, facing the camera and in plain
// sight (the camera's ray toward them meets nothing first), off the
// silhouette (their pixel's centre ray meets the mesh): the data layers
// at their pixels name that joint, and Cryptomatte's first rank is its name.
TEST(SkinRender, PixelsAreAttributedToTheJointThatWeighsMost) {
  auto s = make_skinned("wasp.skel", "wasp.skin", 640, 360);
  ASSERT_TRUE(s);
  tracer::RenderStats stats;
  tracer::RenderSettings st = settings(640, 360, 16, 0);
  st.aovs = true;
  const tracer::Film film = tracer::render(s->view, st, stats);
  int tried = 0, id_ok = 0, crypto_ok = 0;
  std::vector<int> seen(s->skeleton.joints.size(), 0);
  for (size_t v = 0; v < s->p.size(); ++v) {
    int joint = -1;
    for (int i = s->mesh.influence_begin[v]; i < s->mesh.influence_begin[v + 1]; ++i)
      if (s->mesh.influences[size_t(i)].weight >= 0.9f) joint = s->mesh.influences[size_t(i)].joint;
    if (joint < 0) continue;
    const glm::vec3 to_camera = s->view.camera.origin - s->p[v];
    if (glm::dot(s->n[v], glm::normalize(to_camera)) < 0.5f) continue;  // turned away, or grazing
    if (std::abs(first_hit(*s, s->p[v]) - glm::length(to_camera)) > 1e-3f) continue;  // hidden
    int x, y;
    if (!project(s->view.camera, s->p[v], x, y)) continue;
    const size_t i = film.index(x, y);
    if (film.joint_id[i] == tracer::kIdBackground) continue;  // on the silhouette: the pixel centre is off the mesh
    ++tried;
    ++seen[size_t(joint)];
    id_ok += film.joint_id[i] == float(joint);
    crypto_ok += film.crypto[0][i * tracer::kCryptoRanks].id == s->view.crypto_joint_ids[0][size_t(joint)];
  }
  EXPECT_GT(tried, 40);
  EXPECT_GE(std::count_if(seen.begin(), seen.end(), [](int n) { return n > 0; }), 6) << "several joints seen";
  EXPECT_GE(id_ok, tried * 95 / 100) << "jointId names the vertex's joint";
  EXPECT_GE(crypto_ok, tried * 90 / 100) << "CryptoJoint's first rank is the vertex's joint";
}

// ---------------------------------------------------------------- the program

// The line and column of the word `texture` in the plate's .skin.
std::string texture_location(const std::string& skin_path) {
  std::istringstream in(test_support::file_bytes(skin_path));
  std::string line;
  for (int n = 1; std::getline(in, line); ++n)
    if (size_t c = line.find("texture"); c != std::string::npos) return std::to_string(n) + ":" + std::to_string(c + 1);
  return "?";
}

TEST(SkinProgram, TextureColoursTheMesh) {
  Plate p;
  write_plate(p, true);
  const std::string out = p.dir.file("plate.exr");
  const RunResult r = run_skelray({"render", p.skel, "--skin", p.skin, "-o", out, "--width", "200", "--height", "200",
                                   "--spp", "4", "--no-ground", "--transparent", "-q", "--aov", "albedo"},
                                  p.dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  auto in = OIIO::ImageInput::open(out);
  ASSERT_TRUE(in);
  const OIIO::ImageSpec spec = in->spec();
  std::vector<float> px(size_t(spec.width) * spec.height * spec.nchannels);
  ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()));
  int ar = -1, ag = -1, ab = -1;
  for (int c = 0; c < spec.nchannels; ++c) {
    if (spec.channel_name(c) == "albedo.R") ar = c;
    if (spec.channel_name(c) == "albedo.G") ag = c;
    if (spec.channel_name(c) == "albedo.B") ab = c;
  }
  ASSERT_GE(ar, 0);
  // The plate fills the middle of the frame; a quarter of the way in from
  // each side of the centre lies well inside each half of the texture.
  const int y = spec.height / 2;
  auto at = [&](int x, int c) { return px[(size_t(y) * spec.width + x) * spec.nchannels + c]; };
  const int left = spec.width / 2 - spec.width / 8, right = spec.width / 2 + spec.width / 8;
  EXPECT_NEAR(at(left, ar), 1.0, 1e-3) << "left half: red";
  EXPECT_NEAR(at(left, ag), 0.0, 1e-3);
  EXPECT_NEAR(at(left, ab), 0.0, 1e-3);
  EXPECT_NEAR(at(right, ar), 0.0, 1e-3) << "right half: blue";
  EXPECT_NEAR(at(right, ab), 1.0, 1e-3);
}

TEST(SkinProgram, AMissingTextureIsALocatedWarningAndThePlainColour) {
  Plate p;
  write_plate(p, false);
  const std::string out = p.dir.file("render.png");
  const RunResult r = run_skelray({"render", p.skel, "--skin", p.skin, "-o", out, "--width", "64", "--height", "64",
                                   "--spp", "1", "-q"},
                                  p.dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find(p.skin + ":" + texture_location(p.skin) + ": warning: cannot use texture"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("untextured"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::exists(out));

  const std::string strict_out = p.dir.file("strict.png");
  const RunResult s = run_skelray({"render", p.skel, "--skin", p.skin, "-o", strict_out, "--strict", "-q"}, p.dir);
  EXPECT_EQ(s.exit_code, 2);
  EXPECT_NE(s.err.find(": error: cannot use texture"), std::string::npos) << s.err;
  EXPECT_FALSE(std::filesystem::exists(strict_out));
}

// A texture OpenImageIO refuses in words that name the file (a JPEG that
// is not one): the warning names it once, where it says which texture, and
// OpenImageIO's mention reads "the file". So does --env's error.
TEST(SkinProgram, AnUnreadableTextureIsNamedOnce) {
  Plate p;
  write_plate(p, false);
  const std::string jpeg = p.dir.file("plate.jpg");
  std::string skin = test_support::file_bytes(p.skin);
  skin.replace(skin.find("plate.png"), 9, "plate.jpg");
  test_support::write_bytes(p.skin, skin);
  test_support::write_bytes(jpeg, "not a picture at all\n");
  auto count = [](const std::string& text, const std::string& word) {
    int n = 0;
    for (size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) ++n;
    return n;
  };
  const RunResult r = run_skelray({"render", p.skel, "--skin", p.skin, "-o", p.dir.file("o.png"), "--width", "32",
                                   "--height", "32", "--spp", "1", "-q"},
                                  p.dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: cannot use texture '" + jpeg + "': the file is not a JPEG file"), std::string::npos)
      << r.err;
  EXPECT_EQ(count(r.err, "plate.jpg"), 1) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;

  const RunResult e = run_skelray({"render", p.skel, "--env", jpeg, "-o", p.dir.file("e.png"), "-q"}, p.dir);
  EXPECT_EQ(e.exit_code, 2) << e.err;
  EXPECT_EQ(e.err.rfind(jpeg + ": error: --env: the file is not a JPEG file", 0), 0u) << e.err;
  EXPECT_EQ(count(e.err, "plate.jpg"), 1) << e.err;
}

TEST(SkinProgram, ATextureWithoutTexcoordsIsAWarning) {
  Plate p;
  write_plate(p, true, false);
  const RunResult r = run_skelray({"render", p.skel, "--skin", p.skin, "-o", p.dir.file("o.png"), "--width", "32",
                                   "--height", "32", "--spp", "1", "-q"},
                                  p.dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: cannot use texture"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no texcoords"), std::string::npos) << r.err;
}

TEST(SkinProgram, BindingsForAnotherSkeletonAreALocatedError) {
  TempDir dir("skelray_skin_cli");
  const std::string out = dir.file("o.png");
  // tube.skin binds 2 joints; wasp.skel has 23. Its 'bindings' keyword is
  // the first word of the line after the triangles block.
  const RunResult r = run_skelray({"render", data_file("wasp.skel"), "--skin", data_file("tube.skin"), "-o", out}, dir);
  EXPECT_EQ(r.exit_code, 2);
  std::istringstream in(test_support::file_bytes(data_file("tube.skin")));
  std::string line;
  int bindings_line = 0;
  for (int n = 1; std::getline(in, line); ++n)
    if (line.rfind("bindings", 0) == 0) bindings_line = n;
  ASSERT_GT(bindings_line, 0);
  EXPECT_NE(r.err.find(data_file("tube.skin") + ":" + std::to_string(bindings_line) +
                       ":1: error: expected one binding per joint"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("(23 joints), found 2 bindings"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(SkinProgram, BoxesNeedASkin) {
  TempDir dir("skelray_skin_cli");
  const RunResult r = run_skelray({"render", data_file("wasp.skel"), "--boxes", "-o", dir.file("o.png")}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--boxes needs --skin"), std::string::npos) << r.err;
}

// With --boxes the boxes show through the skin: the beauty changes where a
// box lies inside the mesh, while the data layers still describe the mesh.
TEST(SkinProgram, BoxesShowThroughTheSkinAndLeaveTheDataLayers) {
  TempDir dir("skelray_skin_cli");
  const std::string plain = dir.file("plain.exr"), boxes = dir.file("boxes.exr");
  // One camera for both: the framing would otherwise fit the boxes too.
  const std::vector<std::string> common = {"render", data_file("wasp.skel"), "--skin", data_file("wasp.skin"),
                                           "--width", "160", "--height", "90", "--spp", "8", "-q",
                                           "--camera-pos", "4,3,6", "--look-at", "0,0.8,0.3", "--no-ground"};
  std::vector<std::string> a = common, b = common;
  a.insert(a.end(), {"-o", plain});
  b.insert(b.end(), {"-o", boxes, "--boxes"});
  ASSERT_EQ(run_skelray(a, dir).exit_code, 0);
  ASSERT_EQ(run_skelray(b, dir).exit_code, 0);
  const test_support::Image pa = test_support::read_image(plain), pb = test_support::read_image(boxes);
  ASSERT_TRUE(pa.ok && pb.ok);
  ASSERT_EQ(pa.pixels.size(), pb.pixels.size());
  auto channel = [](const std::string& path, const std::string& name) {
    auto in = OIIO::ImageInput::open(path);
    const OIIO::ImageSpec spec = in->spec();
    std::vector<float> px(size_t(spec.width) * spec.height * spec.nchannels), out;
    in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data());
    for (int c = 0; c < spec.nchannels; ++c)
      if (spec.channel_name(c) == name)
        for (size_t i = 0; i < size_t(spec.width) * spec.height; ++i) out.push_back(px[i * spec.nchannels + c]);
    return out;
  };
  const auto za = channel(plain, "Z"), zb = channel(boxes, "Z");
  ASSERT_FALSE(za.empty());
  EXPECT_EQ(za, zb) << "Z describes the mesh either way";
  EXPECT_EQ(channel(plain, "jointId.X"), channel(boxes, "jointId.X"));
  const auto ra = channel(plain, "R"), rb = channel(boxes, "R");
  int changed_on_mesh = 0;
  for (size_t i = 0; i < ra.size(); ++i) changed_on_mesh += za[i] < 1e9f && std::abs(ra[i] - rb[i]) > 0.02f;
  EXPECT_GT(changed_on_mesh, int(ra.size()) / 50) << "boxes seen through the skin change the beauty";
}

// tube.skin's bindings place the shoulder at the origin; tube.skel puts it
// 0.5 up. A vertex bound wholly to the shoulder (an unrotated ball joint)
// therefore moves by exactly (0, 0.5, 0).
TEST(SkinProgram, InfoJsonListsTheSkinnedVertices) {
  TempDir dir("skelray_skin_info");
  const RunResult r = run_skelray({"info", data_file("tube.skel"), "--skin", data_file("tube.skin"), "--json"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  skel::Diagnostics diag;
  const std::optional<skel::SkinMesh> mesh = skel::load_skin(data_file("tube.skin"), {}, diag);
  ASSERT_TRUE(mesh);
  const size_t at = r.out.find("\"vertices\": [");
  ASSERT_NE(at, std::string::npos) << r.out.substr(0, 300);
  EXPECT_NE(r.out.find("\"vertex_count\": 240"), std::string::npos);
  // Parse the list of [x, y, z] triples.
  std::vector<glm::dvec3> got;
  size_t pos = at + 13;
  while (pos < r.out.size() && r.out[pos] == '[') {
    glm::dvec3 v;
    char* end = nullptr;
    const char* c = r.out.c_str() + pos + 1;
    for (int k = 0; k < 3; ++k) {
      v[k] = std::strtod(c, &end);
      c = end + (k < 2 ? 2 : 0);  // ", "
    }
    got.push_back(v);
    pos = size_t(end - r.out.c_str()) + 1;      // past ']'
    if (r.out.compare(pos, 2, ", ") == 0) pos += 2;
  }
  ASSERT_EQ(got.size(), mesh->positions.size());
  int shoulder_only = 0;
  for (size_t v = 0; v < got.size(); ++v) {
    const int b = mesh->influence_begin[v];
    if (mesh->influence_begin[v + 1] - b != 1 || mesh->influences[size_t(b)].joint != 0) continue;
    ++shoulder_only;
    const glm::dvec3 want = mesh->positions[v] + glm::dvec3(0, 0.5, 0);
    EXPECT_NEAR(got[v].x, want.x, 1e-6) << v;
    EXPECT_NEAR(got[v].y, want.y, 1e-6) << v;
    EXPECT_NEAR(got[v].z, want.z, 1e-6) << v;
  }
  EXPECT_GE(shoulder_only, 10);
}

TEST(SkinProgram, AnimatedSkinRendersEveryFrame) {
  TempDir dir("skelray_skin_anim");
  const std::string pattern = dir.file("w_####.png");
  const RunResult r = run_skelray({"render", data_file("wasp.skel"), "--skin", data_file("wasp.skin"), "--anim",
                                   data_file("wasp_walk.anim"), "--frames", "0-2", "--frame-step", "2", "--shutter",
                                   "0.5", "--width", "80", "--height", "45", "--spp", "2", "-o", pattern},
                                  dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("skinning"), std::string::npos) << "per-frame skinning time is reported: " << r.err;
  const test_support::Image a = test_support::read_image(dir.file("w_0000.png"));
  const test_support::Image b = test_support::read_image(dir.file("w_0002.png"));
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_NE(a.pixels, b.pixels) << "the walk moves the mesh";
}

// The .skin at `from` written to `to` with every triangle wound the other
// way (its second and third indices swapped); nothing else changes.
void write_reversed_winding(const std::string& from, const std::string& to) {
  std::string text = test_support::file_bytes(from);
  const size_t at = text.find("triangles");
  ASSERT_NE(at, std::string::npos) << from;
  const size_t open = text.find('{', at), close = text.find('}', at);
  ASSERT_TRUE(open != std::string::npos && close != std::string::npos && open < close) << from;
  std::istringstream in(text.substr(open + 1, close - open - 1));
  std::string body = "\n";
  int count = 0;
  for (long a, b, c; in >> a >> b >> c; ++count)
    body += " " + std::to_string(a) + " " + std::to_string(c) + " " + std::to_string(b) + "\n";
  ASSERT_GT(count, 0) << from;
  text.replace(open + 1, close - open - 1, body);
  test_support::write_bytes(to, text);
}

// Renders `skel` with the mesh `skin` to an EXR with the N and P layers.
test_support::Exr render_skin_exr(const TempDir& dir, const std::string& skel, const std::string& skin,
                                  const std::string& name, std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"render", skel, "--skin", skin, "-o", dir.file(name), "--width", "96",
                                   "--height", "72", "--spp", "8", "-q", "--aov", "N,P"};
  args.insert(args.end(), extra.begin(), extra.end());
  const RunResult r = run_skelray(args, dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return test_support::read_exr(dir.file(name));
}

// The file's vertex normals, not the triangles' winding, say which side of
// the mesh is out: wound the other way, tube and wasp render the same
// pixels, beauty and normals alike. (tube.skin is wound clockwise against
// its normals and rendered nearly black; wasp.skin did once reversed.)
TEST(SkinProgram, ReversingTheWindingLeavesTheRenderTheSame) {
  TempDir dir("skelray_winding");
  for (const std::string name : {"tube", "wasp"}) {
    SCOPED_TRACE(name);
    const std::string reversed = dir.file(name + "_reversed.skin");
    write_reversed_winding(data_file(name + ".skin"), reversed);
    const test_support::Exr a = render_skin_exr(dir, data_file(name + ".skel"), data_file(name + ".skin"), name + ".exr");
    const test_support::Exr b = render_skin_exr(dir, data_file(name + ".skel"), reversed, name + "_r.exr");
    ASSERT_TRUE(a.ok && b.ok);
    ASSERT_EQ(a.width, b.width);
    // The hits differ by at most the rounding of Embree's barycentrics, so
    // the light rays start from the same points: the samples agree.
    for (const char* ch : {"R", "G", "B", "A", "N.X", "N.Y", "N.Z"}) {
      float worst = 0;
      for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) worst = std::max(worst, std::abs(a.at(x, y, ch) - b.at(x, y, ch)));
      EXPECT_LE(worst, 1e-3f) << "channel " << ch;
    }
  }
}

// Tube with --skin is lit as its normals say: seen with no ground, every
// mesh pixel's N agrees with the skinned normal of the nearest vertex (the
// outside), and the mean red is at least 70 % of what the sky alone gives a
// surface it fully sees (albedo 0.72 × sky radiance 0.30; a bent tube hides
// little of its own sky). Before, the normals pointed in and the red was 0.015.
TEST(SkinProgram, TubeIsLitFromOutside) {
  TempDir dir("skelray_tube_lit");
  const test_support::Exr e =
      render_skin_exr(dir, data_file("tube.skel"), data_file("tube.skin"), "tube.exr", {"--no-ground", "--transparent"});
  ASSERT_TRUE(e.ok);
  auto s = make_skinned("tube.skel", "tube.skin", 8, 8);
  ASSERT_TRUE(s);
  int mesh = 0, outward = 0;
  double red = 0;
  for (int y = 0; y < e.height; ++y) {
    for (int x = 0; x < e.width; ++x) {
      if (e.at(x, y, "A") < 0.999f) continue;
      ++mesh;
      red += e.at(x, y, "R");
      const glm::vec3 p(e.at(x, y, "P.X"), e.at(x, y, "P.Y"), e.at(x, y, "P.Z"));
      const glm::vec3 n(e.at(x, y, "N.X"), e.at(x, y, "N.Y"), e.at(x, y, "N.Z"));
      size_t best = 0;
      for (size_t v = 1; v < s->p.size(); ++v)
        if (glm::distance(s->p[v], p) < glm::distance(s->p[best], p)) best = v;
      outward += glm::dot(n, s->n[best]) > 0;
    }
  }
  ASSERT_GT(mesh, 200) << "the tube fills part of the frame";
  EXPECT_GE(outward, mesh * 99 / 100) << outward << " of " << mesh << " mesh pixels face out";
  EXPECT_GE(red / mesh, 0.7 * 0.72 * 0.30) << "mean red of the mesh";
}

}  // namespace
