// End-to-end tests of what each joint draws (issue 15): `orient` turning
// a joint's box in `info --json` corners and in the rendered image, bones
// for a file without boxes (`--joint-shape auto|boxes|bones`, announced in
// the summary lines), and files with boxes rendering as they did.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <set>
#include <string>
#include <vector>

#include "tests/test_support.h"

namespace {

using test_support::RunResult;
using test_support::TempDir;
using test_support::data_file;
using test_support::file_bytes;
using test_support::read_image;
using test_support::run_skelray;
using test_support::write_bytes;

// A root at (1, 2, 3) turned a quarter about z; its child "arm" 0.5 up the
// root's y, a box 0.4 long on its own y turned a quarter about z by orient
// (x' = -y, y' = x), as exporters write it; a hand at the arm's end.
constexpr const char* kOrientRig =
    "balljoint root {\n"
    "  offset 1 2 3\n"
    "  pose 0 0 1.5707963267948966\n"
    "  boxmin -0.05 -0.05 -0.05 boxmax 0.05 0.05 0.05\n"
    "  orient 1 0 0 0 1 0 0 0 1\n"
    "  balljoint arm {\n"
    "    offset 0 0.5 0\n"
    "    boxmin -0.01 0 -0.01\n"
    "    boxmax 0.01 0.4 0.01\n"
    "    orient 0 -1 0 1 0 0 0 0 1\n"
    "    balljoint hand { offset 0 0.4 0 orient 1 0 0 0 1 0 0 0 1 }\n"
    "  }\n"
    "}\n";

class JointShape : public ::testing::Test {
 protected:
  TempDir dir_{"joint_shape_"};
  RunResult run(const std::vector<std::string>& args) { return run_skelray(args, dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = dir_.file(name);
    write_bytes(path, text);
    return path;
  }
  nlohmann::json info_json(const std::vector<std::string>& args) {
    std::vector<std::string> all = {"info", "--json"};
    all.insert(all.end(), args.begin(), args.end());
    const RunResult r = run(all);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  }
};

glm::dvec3 point(const nlohmann::json& p) { return {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()}; }

TEST_F(JointShape, InfoCornersAreTheBoxTurnedByOrient) {
  const std::string rig = write("rig.skel", kOrientRig);
  const RunResult quiet = run({"info", rig});
  EXPECT_EQ(quiet.exit_code, 0);
  EXPECT_EQ(quiet.err, "") << "orient is no unknown keyword";
  const nlohmann::json doc = info_json({rig});
  const nlohmann::json& corners = doc["joints"][1]["corners"];
  ASSERT_EQ(corners.size(), 8u);
  // Local p: orient gives (-y, x, z), the offset (-y, x + 0.5, z), the
  // root's quarter turn (-(x + 0.5), -y, z), its offset (0.5 - x, 2 - y, 3 + z).
  for (int k = 0; k < 8; ++k) {
    const glm::dvec3 local((k & 1) ? 0.01 : -0.01, (k & 2) ? 0.4 : 0.0, (k & 4) ? 0.01 : -0.01);
    const glm::dvec3 expected(0.5 - local.x, 2 - local.y, 3 + local.z);
    const glm::dvec3 got = point(corners[size_t(k)]);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(got[a], expected[a], 1e-12) << "corner " << k << " axis " << a;
  }
  EXPECT_EQ(doc["joint_shape"], "boxes");
  // The hand's pivot is not turned: the root's turn of (0, 0.9, 0).
  const nlohmann::json& w = doc["joints"][2]["world"];  // row-major 4x4
  EXPECT_NEAR(w[3].get<double>(), 0.1, 1e-12);
  EXPECT_NEAR(w[7].get<double>(), 2, 1e-12);
  // bounds cover the turned box: y reaches down to 1.6.
  EXPECT_NEAR(doc["bounds"]["min"][1].get<double>(), 1.6, 1e-12);
}

TEST_F(JointShape, ANonRotationIsOneLocatedWarning) {
  const std::string rig = write("bad.skel", "balljoint a {\n  orient 1 0 0 0 1 0 0 0 -1\n}\n");
  const RunResult r = run({"info", rig});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.err.find(rig + ":2:3: warning: orient of joint 'a' is not a rotation"), std::string::npos) << r.err;
  EXPECT_EQ(run({"info", rig, "--strict"}).exit_code, 2);
}

// A box-less file: a root with bones up 1 (a) and 2 along x (b); a's bone
// 0.5 along z to the leaf c.
constexpr const char* kBoxless =
    "balljoint root {\n"
    "  balljoint a { offset 0 1 0  balljoint c { offset 0 0 0.5 } }\n"
    "  balljoint b { offset 2 0 0 }\n"
    "}\n";

TEST_F(JointShape, InfoCornersOfABoxlessFileAreItsBones) {
  const std::string rig = write("boxless.skel", kBoxless);
  const nlohmann::json doc = info_json({rig});
  EXPECT_EQ(doc["joint_shape"], "bones");
  const nlohmann::json& joints = doc["joints"];
  // The root draws two bones, a one, the leaves c and b a tip each.
  ASSERT_EQ(joints[0]["corners"].size(), 16u);
  ASSERT_EQ(joints[1]["corners"].size(), 8u);
  ASSERT_EQ(joints[2]["corners"].size(), 8u);
  ASSERT_EQ(joints[3]["corners"].size(), 8u);
  // The root's second bone runs 2 along x, 0.05 · 2 thick each side.
  glm::dvec3 lo(1e300), hi(-1e300);
  for (size_t k = 8; k < 16; ++k) {
    lo = glm::min(lo, point(joints[0]["corners"][k]));
    hi = glm::max(hi, point(joints[0]["corners"][k]));
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(lo[a], a == 0 ? 0 : -0.1, 1e-12) << a;
    EXPECT_NEAR(hi[a], a == 0 ? 2 : 0.1, 1e-12) << a;
  }
  // b's tip: a cube of half side 0.1 · 2 about (2, 0, 0).
  EXPECT_NEAR(doc["bounds"]["max"][0].get<double>(), 2.2, 1e-12);
  const RunResult tree = run({"info", rig});
  EXPECT_NE(tree.out.find("4 joints, drawn as bones, 1 root"), std::string::npos) << tree.out;
  // --joint-shape boxes: the default cube on every joint, one each.
  const nlohmann::json boxes = info_json({rig, "--joint-shape", "boxes"});
  EXPECT_EQ(boxes["joints"][0]["corners"].size(), 8u);
  EXPECT_NEAR(boxes["bounds"]["max"][0].get<double>(), 2.1, 1e-12);
  EXPECT_EQ(run({"info", rig, "--joint-shape", "sticks"}).exit_code, 2);
}

// Which rows and columns of an image hold any pixel of alpha above one half.
struct Coverage {
  int x0 = 1 << 30, x1 = -1, y0 = 1 << 30, y1 = -1;
};
Coverage coverage(const test_support::Image& im) {
  Coverage c;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      if (im.at(x, y, 3) > 0.5f) {
        c.x0 = std::min(c.x0, x);
        c.x1 = std::max(c.x1, x);
        c.y0 = std::min(c.y0, y);
        c.y1 = std::max(c.y1, y);
      }
  return c;
}

TEST_F(JointShape, AnOrientedBoxRendersWhereItsGeometryIs) {
  // A thin box 1 long on the joint's y, which orient turns onto +x (rows
  // 0 1 0 / -1 0 0 / 0 0 1): seen from the front, a horizontal bar.
  const std::string rig = write("bar.skel",
                                "balljoint bar {\n  boxmin -0.03 0 -0.03\n  boxmax 0.03 1 0.03\n"
                                "  orient 0 1 0 -1 0 0 0 0 1\n}\n");
  const std::string png = dir_.file("bar.png");
  const RunResult r = run({"render", rig, "-o", png, "--width", "64", "--height", "64", "--spp", "1", "--no-ground",
                           "--transparent", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const test_support::Image im = read_image(png);
  ASSERT_TRUE(im.ok);
  const Coverage c = coverage(im);
  ASSERT_GE(c.x1, 0) << "nothing drawn";
  // The frame fits the bar's length across: 1 long, 0.06 thick, so the
  // strip is many times wider than high and lies across the middle row.
  EXPECT_GT(c.x1 - c.x0 + 1, 32) << c.x0 << ".." << c.x1;
  EXPECT_LT(c.y1 - c.y0 + 1, 12) << c.y0 << ".." << c.y1;
  EXPECT_LE(c.y0, 32);
  EXPECT_GE(c.y1, 31);
}

TEST_F(JointShape, ABoxlessFileRendersBonesAndSaysSo) {
  // A vertical bone 1 long and a horizontal one 2 long from the root: an L.
  const std::string rig = write("l.skel", "balljoint r {\n balljoint up { offset 0 1 0 }\n"
                                          " balljoint side { offset 2 0 0 }\n}\n");
  const std::string png = dir_.file("l.png");
  const RunResult r = run({"render", rig, "-o", png, "--width", "96", "--height", "96", "--spp", "1", "--no-ground",
                           "--transparent"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("3 joints, drawn as bones)"), std::string::npos) << r.err;
  const test_support::Image im = read_image(png);
  ASSERT_TRUE(im.ok);
  // Bounds: x from -0.1 (the up tip) to 2.2, y from -0.2 to 1.1: wider
  // than high, and the top-right quarter of the frame (away from both
  // bones) empty, which a swarm of cubes or the boxes mode would not give.
  const Coverage c = coverage(im);
  EXPECT_GT(c.x1 - c.x0, c.y1 - c.y0);
  int top_right = 0;
  for (int y = c.y0; y < (c.y0 + c.y1) / 2; ++y)
    for (int x = (c.x0 + 3 * c.x1) / 4; x <= c.x1; ++x) top_right += im.at(x, y, 3) > 0.5f;
  EXPECT_EQ(top_right, 0);
  // Forced boxes: three default cubes, and no announcement.
  const RunResult boxes = run({"render", rig, "-o", dir_.file("b.png"), "--width", "32", "--height", "32", "--spp", "1",
                               "--joint-shape", "boxes"});
  ASSERT_EQ(boxes.exit_code, 0) << boxes.err;
  EXPECT_EQ(boxes.err.find("bones"), std::string::npos) << boxes.err;
}

TEST_F(JointShape, EveryBoneCarriesItsJointsId) {
  // Pieces: the root's bones up and to the side (0, 1), the tips of up (2)
  // and side (3); joints: r 0, up 1, side 2. The jointId layer must name
  // joints, never pieces: exactly {0, 1, 2}, the two bones both 0.
  const std::string rig = write("l.skel", "balljoint r {\n balljoint up { offset 0 1 0 }\n"
                                          " balljoint side { offset 2 0 0 }\n}\n");
  const std::string exr = dir_.file("l.exr");
  const RunResult r = run({"render", rig, "-o", exr, "--width", "96", "--height", "96", "--spp", "1", "--no-ground",
                           "--transparent", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const test_support::Exr e = test_support::read_exr(exr);
  ASSERT_TRUE(e.ok);
  std::string channel;  // "jointId", or with a channel suffix
  for (const auto& [name, index] : e.index)
    if (name.rfind("jointId", 0) == 0) channel = name;
  ASSERT_FALSE(channel.empty());
  std::set<int> ids;
  for (int y = 0; y < e.height; ++y)
    for (int x = 0; x < e.width; ++x)
      if (e.at(x, y, "A") > 0.5f) ids.insert(int(e.at(x, y, channel)));
  ids.erase(-1);  // an edge pixel whose centre ray (the data layers' one) misses
  EXPECT_EQ(ids, (std::set<int>{0, 1, 2}));
}

TEST_F(JointShape, AFileWithBoxesRendersTheSameUnderAutoAndBoxes) {
  for (const char* name : {"test.skel", "dragon.skel"}) {
    const std::string a = dir_.file("auto.exr"), b = dir_.file("boxes.exr");
    ASSERT_EQ(run({"render", data_file(name), "-o", a, "--width", "48", "--height", "32", "--spp", "2", "-q"}).exit_code, 0);
    ASSERT_EQ(run({"render", data_file(name), "-o", b, "--width", "48", "--height", "32", "--spp", "2", "-q",
                   "--joint-shape", "boxes"})
                  .exit_code,
              0);
    const test_support::Exr ea = test_support::read_exr(a), eb = test_support::read_exr(b);
    ASSERT_TRUE(ea.ok && eb.ok);
    EXPECT_EQ(ea.pixels, eb.pixels) << name;
  }
}

TEST_F(JointShape, TheMemoryCheckCountsBonesAndTipsNotJoints) {
  // A box-less star: a root and 3999 children 1 off it. Bones: one per
  // child from the root, and a tip cube on each child, 7998 pieces. At
  // about 1.5 KB each (kBytesPerJoint) that is 12.3 MB against 6.1 MB
  // for the joints alone: --max-memory 9M lies between the two. (Parsing
  // the 96 KB file needs about 48 bytes a byte, 4.6 MB: it fits.)
  std::string text = "balljoint r {\n";
  for (int i = 0; i < 3999; ++i) text += "balljoint c { offset 1 0 0 }\n";
  const std::string star = write("star.skel", text + "}\n");
  const std::string png = dir_.file("star.png");
  const std::vector<std::string> small = {"--width", "16", "--height", "9", "--spp", "1", "-q", "--max-memory", "9M"};
  std::vector<std::string> bones = {"render", star, "-o", png}, boxes = bones;
  bones.insert(bones.end(), small.begin(), small.end());
  boxes.insert(boxes.end(), small.begin(), small.end());
  boxes.insert(boxes.end(), {"--joint-shape", "boxes"});
  const RunResult refused = run(bones);
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("4000 joints (7998 bones and tips) at this size"), std::string::npos) << refused.err;
  EXPECT_FALSE(std::filesystem::exists(png));
  // The same file as 4000 boxes fits.
  const RunResult fits = run(boxes);
  EXPECT_EQ(fits.exit_code, 0) << fits.err;
}

}  // namespace
