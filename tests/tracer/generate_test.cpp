// Tests of tracer/generate and `skelray generate`: every shape loads with no
// warning and exactly the joints asked for (chain depth, star parents, tree
// fan-out and depth), seeds (same text, other poses), poses inside their
// limits, boxes with volume and children at their ends, a 200,000-joint chain
// (no recursion anywhere), invalid options one block each, and the command:
// a loadable file, bad options (exit 2, nothing written), a failed write
// (exit 1, no temporary file left: a missing folder, a folder in the way, a
// full disk, a file size limit).
#include "tracer/cli/generate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "skel/skel_parser.h"
#include "skel/skeleton.h"
#include "tests/test_support.h"

namespace tracer {
namespace {

using test_support::all_messages;
using test_support::run_skelray;
using test_support::RunResult;
using test_support::TempDir;

const char* const kShapes[] = {"tree", "chain", "star"};

std::string generate(const std::string& shape, long long joints, uint32_t seed = 1) {
  GenerateOptions o;
  o.shape = shape;
  o.joints = joints;
  o.seed = seed;
  std::string error = "not cleared";
  std::string text = generate_skel(o, error);
  EXPECT_EQ(error, "") << shape << " " << joints;
  return text;
}

// Parses and builds `text`, adding a failure for any error or warning.
skel::Skeleton load_clean(const std::string& text) {
  skel::Diagnostics diag;
  std::optional<skel::SkelFile> file = skel::parse_skel(text, "gen.skel", diag);
  std::optional<skel::Skeleton> s;
  if (file) s = skel::build_skeleton(*file, diag);
  EXPECT_TRUE(s.has_value());
  EXPECT_TRUE(diag.errors.empty() && diag.warnings.empty()) << all_messages(diag);
  return s ? *s : skel::Skeleton{};
}

std::vector<int> child_counts(const skel::Skeleton& s) {
  std::vector<int> n(s.joints.size(), 0);
  for (const skel::Joint& j : s.joints)
    if (j.parent >= 0) ++n[size_t(j.parent)];
  return n;
}

TEST(Generate, EveryShapeLoadsCleanlyWithExactlyTheJointsAskedFor) {
  for (const char* shape : kShapes) {
    for (long long n : {1, 2, 7, 1000}) {
      SCOPED_TRACE(std::string(shape) + " " + std::to_string(n));
      const skel::Skeleton s = load_clean(generate(shape, n));
      ASSERT_EQ(s.joints.size(), size_t(n));
      std::set<std::string> names;
      for (size_t i = 0; i < s.joints.size(); ++i) {
        const skel::Joint& j = s.joints[i];
        EXPECT_EQ(j.parent < 0, i == 0) << "one root, joint 0";
        EXPECT_EQ(j.type, skel::JointType::kBall);
        EXPECT_FALSE(j.name_generated);
        names.insert(j.name);
      }
      EXPECT_EQ(names.size(), size_t(n)) << "names are unique";
      EXPECT_EQ(skel::validate(s), "");
    }
  }
}

TEST(Generate, ChainIsOneChainOfDepthNMinusOne) {
  const skel::Skeleton s = load_clean(generate("chain", 1000));
  ASSERT_EQ(s.joints.size(), 1000u);
  for (size_t i = 1; i < s.joints.size(); ++i) {
    EXPECT_EQ(s.joints[i].parent, int(i) - 1);
    EXPECT_EQ(s.joints[i].depth, int(i));
  }
  EXPECT_EQ(s.joints.back().depth, 999);
}

TEST(Generate, StarHangsEveryOtherJointOnTheRoot) {
  const skel::Skeleton s = load_clean(generate("star", 1000));
  ASSERT_EQ(s.joints.size(), 1000u);
  int on_root = 0;
  for (size_t i = 1; i < s.joints.size(); ++i) {
    on_root += s.joints[i].parent == 0;
    EXPECT_EQ(s.joints[i].depth, 1);
  }
  EXPECT_EQ(on_root, 999);
}

TEST(Generate, TreeHasBoundedFanOutAndLogarithmicDepth) {
  for (long long n : {7, 1000, 100000}) {
    SCOPED_TRACE(n);
    const skel::Skeleton s = load_clean(generate("tree", n));
    ASSERT_EQ(s.joints.size(), size_t(n));
    const std::vector<int> children = child_counts(s);
    EXPECT_LE(*std::max_element(children.begin(), children.end()), 3);
    int depth = 0;
    for (const skel::Joint& j : s.joints) depth = std::max(depth, j.depth);
    // Fan-out 3 needs depth log3(n); a limb that never branched would need ~n.
    const double log2n = std::log2(double(n));
    EXPECT_GE(depth, int(std::log(double(n)) / std::log(3.0)) - 1);
    EXPECT_LE(depth, int(3 * log2n) + 2);
    // Branching, not a chain: many leaves.
    EXPECT_GT(std::count(children.begin(), children.end(), 0), n / 4);
  }
}

TEST(Generate, SameSeedSameTextOtherSeedOtherPoses) {
  for (const char* shape : kShapes) {
    SCOPED_TRACE(shape);
    const std::string a = generate(shape, 500, 7);
    EXPECT_EQ(a, generate(shape, 500, 7));
    const skel::Skeleton s = load_clean(a), t = load_clean(generate(shape, 500, 8));
    ASSERT_EQ(s.joints.size(), t.joints.size());
    int differing = 0;
    for (size_t i = 0; i < s.joints.size(); ++i) {
      EXPECT_EQ(s.joints[i].parent, t.joints[i].parent) << "the structure does not depend on the seed";
      for (int d = skel::kRotX; d <= skel::kRotZ; ++d) differing += s.joints[i].dofs[d].written != t.joints[i].dofs[d].written;
    }
    EXPECT_GT(differing, 3 * 500 * 9 / 10);
  }
}

TEST(Generate, EveryPoseLiesInsideItsLimits) {
  for (const char* shape : kShapes) {
    SCOPED_TRACE(shape);
    const skel::Skeleton s = load_clean(generate(shape, 1000, 12345));
    int nonzero = 0;
    for (const skel::Joint& j : s.joints) {
      for (int d = skel::kRotX; d <= skel::kRotZ; ++d) {
        const skel::DofState& dof = j.dofs[d];
        EXPECT_TRUE(dof.active);
        EXPECT_TRUE(dof.min <= dof.written && dof.written <= dof.max) << j.name << " dof " << d << ": " << dof.written << " in [" << dof.min << ", "
                                    << dof.max << "]";
        EXPECT_LT(dof.min, dof.max) << "limits are given, and not locked";
        EXPECT_GT(dof.min, -10.0) << "limits are given, not the unlimited default";
        EXPECT_LT(dof.max, 10.0);
        nonzero += dof.written != 0;
      }
    }
    EXPECT_GT(nonzero, 2000) << "poses are not all zero";
  }
}

TEST(Generate, BoxesHaveVolumeAndChildrenSitAtTheEndOfTheirParentsBox) {
  for (const char* shape : kShapes) {
    SCOPED_TRACE(shape);
    const skel::Skeleton s = load_clean(generate(shape, 1000));
    for (const skel::Joint& j : s.joints) {
      const glm::dvec3 e = j.box_max - j.box_min;
      EXPECT_GT(e.x * e.y * e.z, 0.0) << j.name;
      if (j.parent < 0) {
        EXPECT_EQ(j.offset, glm::dvec3(0));
        continue;
      }
      const skel::Joint& p = s.joints[size_t(j.parent)];
      EXPECT_EQ(j.offset, glm::dvec3(0, p.box_max.y, 0)) << j.name;
      EXPECT_GT(p.box_max.y, 0.0);
    }
  }
}

TEST(Generate, TwoHundredThousandJointChainGeneratesAndLoads) {
  const std::string text = generate("chain", 200000);
  const skel::Skeleton s = load_clean(text);
  ASSERT_EQ(s.joints.size(), 200000u);
  EXPECT_EQ(s.joints.back().depth, 199999);
  EXPECT_EQ(s.joints.back().name, "j199999");
}

// ---- invalid options, one block each ----------------------------------------

TEST(GenerateOptions, Validate) {
  GenerateOptions o;
  EXPECT_EQ(validate(o), "") << "the defaults are valid";
  {
    GenerateOptions z;
    z.joints = 0;
    EXPECT_NE(validate(z).find("found 0"), std::string::npos) << validate(z);
  }
  {
    GenerateOptions neg;
    neg.joints = -5;
    EXPECT_NE(validate(neg), "");
  }
  {
    GenerateOptions big;
    big.joints = kMaxGeneratedJoints;
    EXPECT_EQ(validate(big), "");
    big.joints = kMaxGeneratedJoints + 1;
    EXPECT_NE(validate(big), "");
  }
  {
    GenerateOptions ring;
    ring.shape = "ring";
    EXPECT_NE(validate(ring).find("'ring'"), std::string::npos) << validate(ring);
  }
  {
    GenerateOptions upper;
    upper.shape = "Tree";
    EXPECT_NE(validate(upper), "") << "shapes are lower case";
  }
}

TEST(GenerateOptions, InvalidOptionsGiveNoTextAndTheError) {
  GenerateOptions o;
  o.joints = 0;
  std::string error;
  EXPECT_EQ(generate_skel(o, error), "");
  EXPECT_EQ(error, validate(o));
  o.joints = 10;
  o.shape = "ring";
  EXPECT_EQ(generate_skel(o, error), "");
  EXPECT_EQ(error, validate(o));
}

// ---- the command -------------------------------------------------------------

TEST(GenerateCommand, WritesTheFileItDescribes) {
  TempDir out("generate_test_out_"), logs("generate_test_logs_");
  const std::string file = out.file("star.skel");
  const RunResult r =
      run_skelray({"generate", "--joints", "50", "--shape", "star", "--seed", "3", "-o", file}, logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(out.entries(), std::set<std::string>{"star.skel"}) << "no temporary file left";
  EXPECT_EQ(test_support::file_bytes(file), generate("star", 50, 3));
  skel::Diagnostics diag;
  const std::optional<skel::Skeleton> s = skel::load_skeleton(file, {true}, diag);
  ASSERT_TRUE(s.has_value()) << all_messages(diag);
  EXPECT_EQ(s->joints.size(), 50u);
}

TEST(GenerateCommand, DefaultsToATreeAndReplacesAnExistingFile) {
  TempDir out("generate_test_out_"), logs("generate_test_logs_");
  const std::string file = out.file("g.skel");
  test_support::write_bytes(file, "old");
  const RunResult r = run_skelray({"generate", "--joints", "20", "-o", file}, logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test_support::file_bytes(file), generate("tree", 20, 1));
  EXPECT_EQ(out.entries(), std::set<std::string>{"g.skel"});
}

TEST(GenerateCommand, BadOptionsExitTwoAndWriteNothing) {
  TempDir out("generate_test_out_"), logs("generate_test_logs_");
  const std::string file = out.file("g.skel");
  const std::vector<std::vector<std::string>> bad = {
      {"generate", "--joints", "0", "-o", file},
      {"generate", "--joints", "100000001", "-o", file},
      {"generate", "--joints", "10", "--shape", "ring", "-o", file},
      {"generate", "--joints", "ten", "-o", file},
      {"generate", "--joints", "10"},  // no output
  };
  for (const std::vector<std::string>& args : bad) {
    SCOPED_TRACE(args[2] + " " + args[args.size() - 1]);
    const RunResult r = run_skelray(args, logs);
    EXPECT_EQ(r.exit_code, kExitBadInput) << r.err;
    EXPECT_TRUE(out.entries().empty());
  }
  const RunResult zero = run_skelray(bad[0], logs);
  EXPECT_EQ(zero.err.rfind("skelray generate: error: ", 0), 0u) << zero.err;
  EXPECT_EQ(std::count(zero.err.begin(), zero.err.end(), '\n'), 1) << zero.err;
  const RunResult ring = run_skelray(bad[2], logs);
  EXPECT_NE(ring.err.find("'ring'"), std::string::npos) << ring.err;
}

TEST(GenerateCommand, AFailedWriteExitsOneAndLeavesNoTemporaryFile) {
  TempDir out("generate_test_out_"), logs("generate_test_logs_");
  {
    const RunResult r = run_skelray({"generate", "--joints", "10", "-o", out.file("missing/g.skel")}, logs);
    EXPECT_EQ(r.exit_code, kExitFailure) << r.err;
    EXPECT_EQ(r.err.rfind("skelray generate: error: ", 0), 0u) << r.err;
    EXPECT_TRUE(out.entries().empty());
  }
  {
    // A folder (or a device, or a link) is not replaced.
    std::filesystem::create_directory(out.file("folder.skel"));
    const RunResult r = run_skelray({"generate", "--joints", "10", "-o", out.file("folder.skel")}, logs);
    EXPECT_EQ(r.exit_code, kExitFailure) << r.err;
    EXPECT_EQ(r.err.rfind("skelray generate: error: ", 0), 0u) << r.err;
    EXPECT_EQ(out.entries(), std::set<std::string>{"folder.skel"});
    EXPECT_TRUE(std::filesystem::is_directory(out.file("folder.skel")));
  }
}

// A disk that fills while the text is written: the system's reason, the
// old file kept and no temporary file left.
TEST(GenerateCommand, AFullDiskKeepsTheOldFileAndLeavesNoTemporaryFile) {
  TempDir out("generate_test_out_"), logs("generate_test_logs_");
  constexpr size_t kDisk = 64 << 10;
  ASSERT_GT(generate("tree", 20000).size(), 2 * kDisk) << "the text must not fit";
  test_support::SmallDisk disk(out.path().string(), kDisk);
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const std::string file = out.file("g.skel");
  test_support::write_bytes(file, "old");
  const RunResult r = run_skelray({"generate", "--joints", "20000", "-o", file}, logs);
  EXPECT_EQ(r.exit_code, kExitFailure) << r.err;
  EXPECT_EQ(r.err, "skelray generate: error: cannot write '" + file + "': No space left on device\n");
  EXPECT_EQ(out.entries(), std::set<std::string>{"g.skel"});
  EXPECT_EQ(test_support::file_bytes(file), "old");
}

TEST(GenerateCommand, AWriteCutShortRemovesTheTemporaryFileAndKeepsTheOldOne) {
  TempDir out("generate_test_out_"), logs("generate_test_logs_");
  const std::string file = out.file("g.skel");
  test_support::write_bytes(file, "old");
  // A file-size limit of 8 blocks: the temporary file is created, then its
  // write fails (the program ignores SIGXFSZ).
  const std::string cmd = "ulimit -f 8; exec " + test_support::quote(SKELRAY_BINARY) +
                          " generate --joints 10000 -o " + test_support::quote(file) + " 2> " +
                          test_support::quote(logs.file("err"));
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), kExitFailure);
  const std::string err = test_support::file_bytes(logs.file("err"));
  EXPECT_EQ(err.rfind("skelray generate: error: cannot write", 0), 0u) << err;
  EXPECT_EQ(out.entries(), std::set<std::string>{"g.skel"});
  EXPECT_EQ(test_support::file_bytes(file), "old");
}

}  // namespace
}  // namespace tracer
