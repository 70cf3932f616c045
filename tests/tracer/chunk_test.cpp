// Sequences for farms: --chunk parts, --assemble, JSON progress, the write pipeline and made folders.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/test_support.h"
#include "tracer/sequence/sequence.h"

namespace {

using test_support::data_file;
using test_support::file_bytes;
using test_support::run_skelray;
using test_support::RunResult;
using test_support::TempDir;
using tracer::chunk_of;
using tracer::FrameSpec;
using tracer::parse_chunk;

std::vector<FrameSpec> frames_numbered(int count, int first = 1) {
  std::vector<FrameSpec> out;
  for (int i = 0; i < count; ++i) out.push_back({i, first + i});
  return out;
}

// ---- parse_chunk / chunk_of ---------------------------------------------------

TEST(ParseChunk, ReadsKOfN) {
  int k = 0, n = 0;
  ASSERT_TRUE(parse_chunk("3/4", k, n));
  EXPECT_EQ(k, 3);
  EXPECT_EQ(n, 4);
  ASSERT_TRUE(parse_chunk("1000000/1000000", k, n));
  EXPECT_EQ(k, 1000000);
  ASSERT_TRUE(parse_chunk("01/2", k, n));
  EXPECT_EQ(k, 1);
}

TEST(ParseChunk, RefusesWhatIsNotAPartOfAWhole) {
  int k = 7, n = 7;
  for (const char* bad : {"0/3", "4/3", "1/0", "-1/2", "1/-2", "a/b", "1/", "/2", "3", "1/2/3", " 1/2", "1/2 ", "1.0/2",
                          "1/1000001", "99999999999/99999999999", "+1/2", ""})
    EXPECT_FALSE(parse_chunk(bad, k, n)) << bad;
  EXPECT_EQ(k, 7);  // untouched on failure
}

TEST(ChunkOf, PartsAreContiguousEvenAndCoverEveryFrameOnce) {
  for (int m : {1, 2, 7, 12, 48, 100}) {
    for (int n : {1, 2, 3, 4, 5, 12, 13, 64}) {
      const std::vector<FrameSpec> all = frames_numbered(m, 1001);
      std::vector<int> seen;
      size_t smallest = size_t(-1), largest = 0;
      for (int k = 1; k <= n; ++k) {
        const std::vector<FrameSpec> part = chunk_of(all, k, n);
        smallest = std::min(smallest, part.size());
        largest = std::max(largest, part.size());
        for (size_t i = 1; i < part.size(); ++i) EXPECT_EQ(part[i].index, part[i - 1].index + 1);
        for (const FrameSpec& f : part) seen.push_back(f.number);
      }
      ASSERT_EQ(int(seen.size()), m) << m << " frames in " << n;
      for (int i = 0; i < m; ++i) EXPECT_EQ(seen[i], 1001 + i);  // in order, each once
      EXPECT_LE(largest - smallest, 1u) << m << " frames in " << n;
    }
  }
}

TEST(ChunkOf, TwelveFramesInFourPartsAreThreeEach) {
  const std::vector<FrameSpec> all = frames_numbered(12, 0);
  const std::vector<FrameSpec> third = chunk_of(all, 3, 4);
  ASSERT_EQ(third.size(), 3u);
  EXPECT_EQ(third.front().number, 6);  // floor(2·12/4) = 6
  EXPECT_EQ(third.back().number, 8);
}

TEST(ChunkOf, MorePartsThanFramesLeavesSomeEmpty) {
  const std::vector<FrameSpec> all = frames_numbered(3, 1);
  // Part k holds [floor((k-1)·3/5), floor(k·3/5)): 0-0, 0-1, 1-1, 1-2, 2-3.
  const size_t sizes[] = {0, 1, 0, 1, 1};
  for (int k = 1; k <= 5; ++k) EXPECT_EQ(chunk_of(all, k, 5).size(), sizes[k - 1]) << k;
}

// ---- the program ------------------------------------------------------------------

std::vector<std::string> turntable_args(const std::string& out) {
  return {"render", data_file("test.skel"), "-o", out, "--turntable", "12", "--width", "48", "--height", "32", "--spp", "2",
          "-q"};
}

std::vector<std::string> with(std::vector<std::string> args, const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

std::string frame_name(const std::string& folder, int n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "/f.%04d.png", n);
  return folder + buf;
}

TEST(Chunk, FourChunksMakeTheSameFramesAsOneRun) {
  TempDir dir("skelray_chunk_");
  const std::string whole = dir.file("whole"), parts = dir.file("parts");
  std::filesystem::create_directories(whole);
  RunResult r = run_skelray(turntable_args(whole + "/f.####.png"), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The parts' folder does not exist: a sequence makes it.
  for (int k = 1; k <= 4; ++k) {
    r = run_skelray(with(turntable_args(parts + "/f.####.png"), {"--chunk", std::to_string(k) + "/4"}), dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // Chunk k renders frames 3(k-1) to 3k-1 and no other.
    for (int f = 0; f < 12; ++f)
      EXPECT_EQ(std::filesystem::exists(frame_name(parts, f)), f < 3 * k) << "after chunk " << k << ", frame " << f;
  }
  for (int f = 0; f < 12; ++f) {
    const std::string a = file_bytes(frame_name(whole, f)), b = file_bytes(frame_name(parts, f));
    ASSERT_FALSE(a.empty());
    EXPECT_TRUE(a == b) << "frame " << f << " differs between the whole run and its chunk";
  }
}

TEST(Chunk, AnAnimatedChunkIsFramedOnTheWholeSequence) {
  // The wasp walks: a chunk framed on its own frames would place the camera
  // elsewhere than the whole run does.
  TempDir dir("skelray_chunk_anim_");
  auto args = [&](const std::string& out) {
    return std::vector<std::string>{"render", data_file("wasp.skel"), "--anim", data_file("wasp_walk.anim"), "-o", out,
                                    "--fps", "6", "--width", "40", "--height", "30", "--spp", "1", "-q"};
  };
  RunResult r = run_skelray(args(dir.file("a/w.##.png")), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_skelray(with(args(dir.file("b/w.##.png")), {"--chunk", "2/2"}), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int compared = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.file("b"))) {
    const std::string name = e.path().filename().string();
    if (name.rfind("w.", 0) != 0) continue;
    EXPECT_TRUE(file_bytes(e.path().string()) == file_bytes(dir.file("a/" + name))) << name;
    ++compared;
  }
  EXPECT_GE(compared, 1);
  EXPECT_FALSE(std::filesystem::exists(dir.file("b/w.00.png")));  // frame 0 is chunk 1's
}

TEST(Chunk, AFramesSubsetOfAnAnimationIsFramedOnTheWholeSequence) {
  // --frames picks two frames of the walk: the camera and ground are the
  // whole sequence's, so they are the bytes the full run writes.
  TempDir dir("skelray_frames_subset_");
  auto args = [&](const std::string& out) {
    return std::vector<std::string>{"render", data_file("wasp.skel"), "--anim", data_file("wasp_walk.anim"), "-o", out,
                                    "--fps", "6", "--width", "40", "--height", "30", "--spp", "1", "-q"};
  };
  ASSERT_EQ(run_skelray(args(dir.file("a/w.##.png")), dir).exit_code, 0);
  ASSERT_EQ(run_skelray(with(args(dir.file("b/w.##.png")), {"--frames", "1-2"}), dir).exit_code, 0);
  for (const char* name : {"w.01.png", "w.02.png"})
    EXPECT_TRUE(file_bytes(dir.file(std::string("a/") + name)) == file_bytes(dir.file(std::string("b/") + name))) << name;
  EXPECT_FALSE(std::filesystem::exists(dir.file("b/w.00.png")));
}

TEST(Chunk, AnEmptyChunkRendersNothingAndSucceeds) {
  TempDir dir("skelray_chunk_empty_");
  const RunResult r = run_skelray({"render", data_file("test.skel"), "-o", dir.file("out/f.####.png"), "--turntable", "3",
                                   "--width", "16", "--height", "16", "--spp", "1", "--chunk", "3/5"},
                                  dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("chunk 3/5 has no frames"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("out/f.0000.png")));
}

TEST(Chunk, BadChunksAndStillsAreRefused) {
  TempDir dir("skelray_chunk_bad_");
  for (const char* bad : {"0/4", "5/4", "1/0", "x", "1/4/2"}) {
    const RunResult r = run_skelray(with(turntable_args(dir.file("f.####.png")), {"--chunk", bad}), dir);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.err.find("--chunk expects K/N"), std::string::npos) << r.err;
  }
  const RunResult still = run_skelray({"render", data_file("test.skel"), "-o", dir.file("still.png"), "--chunk", "1/2"}, dir);
  EXPECT_EQ(still.exit_code, 2);
  EXPECT_NE(still.err.find("this render is a still"), std::string::npos) << still.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("still.png")));
  const RunResult both = run_skelray(with(turntable_args(dir.file("f.####.png")), {"--chunk", "1/2", "--assemble"}), dir);
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_EQ(dir.entries().count("f.0000.png"), 0u);
}

TEST(Chunk, AChunkLeavesTheContactSheetToTheAssembly) {
  TempDir dir("skelray_chunk_sheet_");
  const std::string pattern = dir.file("f.####.png"), sheet = dir.file("sheet.png");
  for (int k = 1; k <= 2; ++k) {
    const RunResult r =
        run_skelray(with(turntable_args(pattern), {"--chunk", std::to_string(k) + "/2", "--contact-sheet", sheet}), dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_FALSE(std::filesystem::exists(sheet)) << "chunk " << k << " wrote the sheet";
  }
  std::vector<std::string> assemble = with(turntable_args(pattern), {"--assemble", "--contact-sheet", sheet});
  assemble.erase(std::find(assemble.begin(), assemble.end(), "-q"));
  const RunResult r = run_skelray(assemble, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("all 12 frames read whole"), std::string::npos) << r.err;
  const test_support::Image img = test_support::read_image(sheet);
  // 12 frames: ceil(sqrt(12)) = 4 columns and 3 rows of cells, each a
  // 48×32 frame scaled to fit a 240 square: 240×160.
  EXPECT_EQ(img.width, 4 * 240);
  EXPECT_EQ(img.height, 3 * 160);
}

TEST(Assemble, AMissingOrBrokenFrameFailsAndNamesItWithoutRendering) {
  TempDir dir("skelray_assemble_");
  const std::string pattern = dir.file("f.####.png");
  ASSERT_EQ(run_skelray(turntable_args(pattern), dir).exit_code, 0);
  std::filesystem::remove(frame_name(dir.path().string(), 4));
  test_support::write_bytes(frame_name(dir.path().string(), 9), file_bytes(frame_name(dir.path().string(), 9)).substr(0, 40));
  const RunResult r = run_skelray(with(turntable_args(pattern), {"--assemble", "--contact-sheet", dir.file("sheet.png")}), dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("2 of 12 frames cannot be assembled"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("frame 4 is missing"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("frame 9 does not read whole"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(frame_name(dir.path().string(), 4)));  // nothing rendered
  EXPECT_FALSE(std::filesystem::exists(dir.file("sheet.png")));
}

// ---- --progress-format json ---------------------------------------------------

std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    EXPECT_TRUE(nlohmann::json::accept(line)) << "not one JSON object: " << line;
    if (nlohmann::json::accept(line)) out.push_back(nlohmann::json::parse(line));
  }
  return out;
}

TEST(JsonProgress, EveryFrameStartsProgressesAndIsWrittenInOrder) {
  TempDir dir("skelray_json_");
  const std::string pattern = dir.file("f.####.png");
  RunResult r = run_skelray(with(turntable_args(pattern), {"--chunk", "2/3", "--progress-format", "json"}), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<nlohmann::json> events = json_lines(r.out);
  ASSERT_GE(events.size(), 2u);
  EXPECT_EQ(events.front()["event"], "start");
  EXPECT_EQ(events.front()["frames"], 4);  // chunk 2 of 3 of 12: frames 4-7
  EXPECT_EQ(events.front()["sequence_frames"], 12);
  EXPECT_EQ(events.front()["chunk"], 2);
  EXPECT_EQ(events.back()["event"], "done");
  EXPECT_EQ(events.back()["rendered"], 4);
  EXPECT_EQ(events.back()["exit"], 0);
  std::vector<int> started, written;
  int last_started = -1;
  for (const nlohmann::json& e : events) {
    if (e["event"] == "frame") started.push_back(last_started = e["frame"].get<int>());
    if (e["event"] == "progress") {
      EXPECT_EQ(e["frame"], last_started);
      EXPECT_GE(e["percent"].get<double>(), 0.0);
      EXPECT_LE(e["percent"].get<double>(), 100.0);
    }
    if (e["event"] == "written") {
      written.push_back(e["frame"].get<int>());
      EXPECT_EQ(e["path"], frame_name(dir.path().string(), e["frame"].get<int>()));
      EXPECT_GT(e["render_seconds"].get<double>(), 0.0);
      EXPECT_TRUE(std::filesystem::exists(e["path"].get<std::string>()));
    }
  }
  EXPECT_EQ(started, (std::vector<int>{4, 5, 6, 7}));
  EXPECT_EQ(written, (std::vector<int>{4, 5, 6, 7}));
  // Again: every frame exists, so every one is skipped.
  r = run_skelray(with(turntable_args(pattern), {"--chunk", "2/3", "--progress-format", "json"}), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int skipped = 0;
  for (const nlohmann::json& e : json_lines(r.out))
    if (e["event"] == "skipped") {
      ++skipped;
      EXPECT_EQ(e["reason"], "exists");
    }
  EXPECT_EQ(skipped, 4);
}

TEST(JsonProgress, AnUnknownFormatIsRefused) {
  TempDir dir("skelray_json_bad_");
  const RunResult r = run_skelray(with(turntable_args(dir.file("f.####.png")), {"--progress-format", "xml"}), dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--progress-format expects text or json"), std::string::npos) << r.err;
}

// ---- the write pipeline -------------------------------------------------------------

TEST(Pipeline, FramesWrittenBesideTheNextRenderAreTheFramesWrittenInTurn) {
  TempDir dir("skelray_pipeline_");
  for (const char* ext : {"png", "exr"}) {
    const std::string a = dir.file(std::string("a/f.####.") + ext), b = dir.file(std::string("b/f.####.") + ext);
    ASSERT_EQ(run_skelray(turntable_args(a), dir).exit_code, 0);
    ASSERT_EQ(run_skelray(with(turntable_args(b), {"--no-pipeline"}), dir).exit_code, 0);
    for (int f = 0; f < 12; ++f) {
      char name[32];
      std::snprintf(name, sizeof name, "/f.%04d.%s", f, ext);
      if (std::string(ext) == "png") {
        EXPECT_TRUE(file_bytes(dir.file("a") + name) == file_bytes(dir.file("b") + name)) << name;
      } else {
        // The EXR header holds the date: compare the pixels of every layer.
        const test_support::Exr x = test_support::read_exr(dir.file("a") + name), y = test_support::read_exr(dir.file("b") + name);
        ASSERT_TRUE(x.ok && y.ok) << name;
        EXPECT_EQ(x.index, y.index) << name;
        EXPECT_GT(x.index.size(), 4u) << name;  // every layer, not RGBA alone
        EXPECT_TRUE(x.pixels == y.pixels) << name;
      }
    }
  }
}

// ---- output folders --------------------------------------------------------------------

TEST(OutputFolder, ASequenceMakesItsFolderAStillDoesNot) {
  TempDir dir("skelray_folder_");
  RunResult r = run_skelray({"render", data_file("test.skel"), "-o", dir.file("x/y/f.####.png"), "--turntable", "2",
                             "--width", "16", "--height", "16", "--spp", "1", "-q"},
                            dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir.file("x/y/f.0001.png")));
  r = run_skelray({"render", data_file("test.skel"), "-o", dir.file("no/such/still.png"), "--width", "16", "--height", "16"},
                  dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("no")));
  // A file where the folder would go: a located failure, nothing rendered.
  test_support::write_bytes(dir.file("file"), "x");
  r = run_skelray({"render", data_file("test.skel"), "-o", dir.file("file/f.####.png"), "--turntable", "2", "--width",
                   "16", "--height", "16", "--spp", "1", "-q"},
                  dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("cannot make the folder"), std::string::npos) << r.err;
}

}  // namespace
