// The rough edges a new user meets first: mistyped options, a file of the
// wrong format or an empty one, messages about a file as a whole, help
// texts, and contact sheets that say which frame is which.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <sstream>

#include "skel/animation.h"
#include "skel/skel_parser.h"
#include "skel/skin.h"
#include "tests/test_support.h"
#include "tracer/cli/cli_suggest.h"
#include "tracer/output/contact_sheet.h"

namespace {

using test_support::data_file;
using test_support::read_image;
using test_support::RunResult;
using test_support::run_skelray;
using test_support::TempDir;

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

class RoughEdges : public ::testing::Test {
 protected:
  TempDir dir_{"skelray_rough_"};
  RunResult run(const std::vector<std::string>& args) { return run_skelray(args, dir_); }
};

// --- mistyped options and commands ---

TEST(NearestName, PrefixEditsAndSwapsAreFoundFarNamesAreNot) {
  const std::vector<std::string> known = {"spp", "seed", "sun-dir", "sun-angle", "width", "height", "output"};
  EXPECT_EQ(tracer::nearest_name("sp", known), "spp");         // begins only spp
  EXPECT_EQ(tracer::nearest_name("widht", known), "width");    // two letters swapped: distance 1
  EXPECT_EQ(tracer::nearest_name("hieght", known), "height");  // swapped
  EXPECT_EQ(tracer::nearest_name("sed", known), "seed");       // one letter left out
  EXPECT_EQ(tracer::nearest_name("sun", known), "");           // begins two names, and is 4 edits from each
  EXPECT_EQ(tracer::nearest_name("zzzzzz", known), "");
  EXPECT_EQ(tracer::nearest_name("x", known), "");  // one letter is never a near miss of a word
  // Hand counts: kitten -> sitting is 3; ab -> ba one swap.
  EXPECT_EQ(tracer::edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(tracer::edit_distance("ab", "ba"), 1u);
  EXPECT_EQ(tracer::edit_distance("", "abc"), 3u);
}

TEST_F(RoughEdges, AMistypedOptionIsNamedWithTheOneMeant) {
  const std::string skel = data_file("test.skel"), out = dir_.file("o.png");
  RunResult r = run({"render", skel, "-o", out, "--sp", "8"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(first_line(r.err),
            "skelray render: error: unknown option '--sp'; did you mean '--spp'? (see skelray render --help)")
      << r.err;
  r = run({"render", skel, "-o", out, "--sun-dri=1,1,1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown option '--sun-dri'; did you mean '--sun-dir'?"), std::string::npos) << r.err;
  r = run({"view", "--widht", "100", skel});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("skelray view: error: unknown option '--widht'; did you mean '--width'?"), std::string::npos)
      << r.err;
  // Nothing near: no suggestion, still the option named.
  r = run({"info", skel, "--qqqqqq"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(first_line(r.err), "skelray info: error: unknown option '--qqqqqq' (see skelray info --help)") << r.err;
  // A stray word is named as such.
  r = run({"info", skel, "extra"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(first_line(r.err), "skelray info: error: unexpected argument 'extra' (see skelray info --help)") << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(RoughEdges, AMistypedCommandIsNamedWithTheOneMeant) {
  RunResult r = run({"rendr", data_file("test.skel")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(first_line(r.err), "skelray: error: unknown command 'rendr'; did you mean 'render'? (see skelray --help)")
      << r.err;
}

// --- files of another format, empty files, files that cannot be opened ---

struct WrongFile {
  std::vector<std::string> args;  // {FILE} is the file
  std::string file;               // in the data folder, or written (see below)
  std::string first_line;         // expected, {FILE} replaced
};

TEST_F(RoughEdges, AFileOfAnotherFormatIsRecognisedAndTheOptionThatTakesItNamed) {
  const std::string skel = data_file("wasp.skel"), out = dir_.file("o.png");
  const std::vector<WrongFile> cases = {
      {{"info", "{FILE}"}, data_file("wasp.skin"),
       "{FILE}:1:1: error: expected a .skel skeleton, found a .skin mesh ('positions' opens it); pass it with --skin"},
      {{"render", "{FILE}", "-o", out}, data_file("wasp_walk.anim"),
       "{FILE}:1:1: error: expected a .skel skeleton, found a .anim animation ('animation' opens it); pass it with "
       "--anim"},
      {{"render", skel, "-o", out, "--anim", "{FILE}"}, data_file("walk01.bvh"),
       "{FILE}:1:1: error: expected a .anim animation, found BVH motion capture ('HIERARCHY' opens it); pass it as "
       "the skeleton file, named with .bvh"},
      {{"render", skel, "-o", out, "--skin", "{FILE}"}, data_file("wasp_walk.anim"),
       "{FILE}:1:1: error: expected a .skin mesh, found a .anim animation ('animation' opens it); pass it with --anim"},
      {{"render", skel, "-o", out, "--anim", "{FILE}"}, data_file("wasp.skel"),
       "{FILE}:1:1: error: expected a .anim animation, found a .skel skeleton ('balljoint' opens it); pass it as the "
       "skeleton file"},
      {{"render", skel, "-o", out, "--anim", "{FILE}"}, data_file("wasp.skin"),
       "{FILE}:1:1: error: expected a .anim animation, found a .skin mesh ('positions' opens it); pass it with --skin"},
  };
  for (const WrongFile& c : cases) {
    std::vector<std::string> args = c.args;
    for (std::string& a : args)
      if (a == "{FILE}") a = c.file;
    const RunResult r = run(args);
    std::string want = c.first_line;
    want.replace(want.find("{FILE}"), 6, c.file);
    EXPECT_EQ(r.exit_code, 2) << c.file;
    EXPECT_EQ(first_line(r.err), want) << r.err;
    // One error, no warnings about the other format's keywords first.
    EXPECT_EQ(r.err.find("unknown keyword"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(RoughEdges, AnEmptyFileSaysSoWithoutAPosition) {
  const std::string empty = dir_.file("empty.skel"), blank = dir_.file("blank.anim"), bom = dir_.file("bom.skin");
  test_support::write_bytes(empty, "");
  test_support::write_bytes(blank, " \r\n\t\n");
  test_support::write_bytes(bom, "\xEF\xBB\xBF");
  const std::string skel = data_file("wasp.skel"), out = dir_.file("o.png");
  struct Case {
    std::vector<std::string> args;
    std::string line;
  };
  for (const Case& c : std::vector<Case>{
           {{"info", empty}, empty + ": error: file is empty"},
           {{"render", skel, "-o", out, "--anim", blank},
            blank + ": error: file is empty (nothing but white space); expected a .anim animation"},
           {{"render", skel, "-o", out, "--skin", bom}, bom + ": error: file is empty"},
       }) {
    const RunResult r = run(c.args);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(first_line(r.err), c.line) << r.err;
  }
  // The parsers themselves, as the fuzzers and the view call them.
  for (const char* text : {"", "   \n", "\xEF\xBB\xBF"}) {
    skel::Diagnostics d1, d2, d3;
    EXPECT_FALSE(skel::parse_skel(text, "a.skel", d1));
    EXPECT_FALSE(skel::parse_anim(text, "a.anim", d2));
    EXPECT_FALSE(skel::parse_skin(text, "a.skin", d3));
    for (const skel::Diagnostics* d : {&d1, &d2, &d3}) {
      ASSERT_EQ(d->errors.size(), 1u);
      EXPECT_EQ(d->errors[0].message.rfind("file is empty", 0), 0u) << d->errors[0].message;
      EXPECT_EQ(d->errors[0].loc.line, 0);
    }
  }
}

TEST_F(RoughEdges, AFileThatCannotBeOpenedHasNoLineAndColumn) {
  const std::string missing = dir_.file("missing.skel");
  RunResult r = run({"info", missing});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(first_line(r.err), missing + ": error: cannot open file: No such file or directory") << r.err;
  r = run({"info", dir_.path().string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(first_line(r.err), dir_.path().string() + ": error: expected a file, found a folder") << r.err;
  r = run({"render", data_file("wasp.skel"), "-o", dir_.file("o.png"), "--anim", missing});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(first_line(r.err), missing + ": error: cannot open file: No such file or directory") << r.err;
  // A message at a place still has its place.
  const std::string bad = dir_.file("bad.skel");
  test_support::write_bytes(bad, "balljoint a {\n  offset 1 2\n}\n");
  r = run({"info", bad});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(first_line(r.err).rfind(bad + ":3:1: error: ", 0), 0u) << r.err;
}

// --- help texts ---

TEST_F(RoughEdges, EveryOptionOfEveryCommandSaysWhatItIs) {
  for (const char* command : {"info", "render", "view", "bench", "generate"}) {
    const RunResult r = run({command, "--help"});
    ASSERT_EQ(r.exit_code, 0) << command;
    // CLI11 prints an option as "  --name TYPE=default   Description".
    std::istringstream lines(r.out);
    std::string line;
    int options = 0;
    const std::regex option_line(R"(^  (-\w, )?--?[\w-]+( [A-Z:\[\]]+(=\S*)?)?( +(.*))?$)");
    while (std::getline(lines, line)) {
      std::smatch m;
      if (line.rfind("  -", 0) != 0 || !std::regex_match(line, m, option_line)) continue;
      ++options;
      EXPECT_FALSE(m[5].str().empty()) << command << ": no help text: " << line;
    }
    EXPECT_GT(options, 2) << command << "\n" << r.out;
  }
  const RunResult r = run({"render", "--help"});
  EXPECT_NE(r.out.find("CryptoLimb,samples"), std::string::npos) << r.out;
}

// --- contact sheets ---

// Mean absolute difference of two images' RGB, 0..1.
double mean_difference(const test_support::Image& a, const test_support::Image& b) {
  double sum = 0;
  size_t n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < 3; ++c, ++n)
        sum += std::abs(a.pixels[(size_t(y) * a.width + x) * a.channels + c] -
                        b.pixels[(size_t(y) * b.width + x) * b.channels + c]);
  return sum / double(n);
}

TEST_F(RoughEdges, AContactSheetOfExrFramesLooksAsOneOfPngFramesOfTheSameRender) {
  const std::vector<std::string> common = {"render", data_file("wasp.skel"), "--anim", data_file("wasp_walk.anim"),
                                           "--time-range", "0-0.4", "--fps", "5", "--width", "96", "--height",
                                           "64", "--spp", "4", "-q", "--tonemap", "aces", "--exposure", "1"};
  std::vector<std::string> png = common, exr = common;
  png.insert(png.end(), {"-o", dir_.file("p####.png"), "--contact-sheet", dir_.file("png_sheet.png")});
  exr.insert(exr.end(), {"-o", dir_.file("e####.exr"), "--contact-sheet", dir_.file("exr_sheet.png")});
  ASSERT_EQ(run(png).exit_code, 0);
  ASSERT_EQ(run(exr).exit_code, 0);
  const auto a = read_image(dir_.file("png_sheet.png")), b = read_image(dir_.file("exr_sheet.png"));
  ASSERT_TRUE(a.ok && b.ok);
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  // The same pixels but for the 8-bit rounding and dither of the PNG
  // frames (and filtering before vs after the curve at edges): well under
  // two levels on average. Through a different curve (sRGB alone, as
  // before) the aces-exposed frames differ by about ten.
  EXPECT_LT(mean_difference(a, b), 2.0 / 255) << mean_difference(a, b) * 255 << " levels";
}

TEST_F(RoughEdges, AContactSheetLabelsEveryFrameAndGreysTheCellsNoFrameFills) {
  // Three black frames make a 2x2 sheet: cell 3 is empty.
  TempDir frames("skelray_sheet_");
  std::vector<std::string> files;
  for (int i = 0; i < 3; ++i) {
    files.push_back(frames.file("f" + std::to_string(i) + ".png"));
    ASSERT_EQ(tracer::write_display_pixels(files.back(), 120, 80, std::vector<uint8_t>(120 * 80 * 3, 0), 3), "");
  }
  tracer::ContactSheetOptions options;
  options.labels = {"1001", "1002", "1003"};
  const std::string sheet = frames.file("sheet.png");
  ASSERT_EQ(tracer::write_contact_sheet(files, sheet, options), "");
  const auto img = read_image(sheet);
  ASSERT_TRUE(img.ok);
  // 120x80 in a 240 square: 240x160 cells, 2x2.
  ASSERT_EQ(img.width, 480);
  ASSERT_EQ(img.height, 320);
  auto at = [&](int x, int y) { return std::lround(img.pixels[(size_t(y) * img.width + x) * img.channels] * 255); };
  // The empty cell is the background grey through and through.
  for (int y = 160; y < 320; y += 7)
    for (int x = 240; x < 480; x += 7) ASSERT_EQ(at(x, y), tracer::kSheetBackground) << x << "," << y;
  // Each filled cell: black, but for white label pixels in its bottom-left
  // corner (the font is 5 pixels tall at scale 160/40 = 4: 20 rows, within
  // the 28-row box that ends 4 rows above the cell's bottom).
  for (int cell = 0; cell < 3; ++cell) {
    const int cx = (cell % 2) * 240, cy = (cell / 2) * 160;
    int white_in_corner = 0, white_elsewhere = 0;
    for (int y = cy; y < cy + 160; ++y)
      for (int x = cx; x < cx + 240; ++x) {
        const bool corner = x < cx + 4 + 17 * 4 && y >= cy + 160 - 4 - 28;
        if (at(x, y) == 255) (corner ? white_in_corner : white_elsewhere)++;
      }
    EXPECT_GT(white_in_corner, 100) << cell;
    EXPECT_EQ(white_elsewhere, 0) << cell;
  }
  // The labels differ where the numbers do: the last digit's column.
  auto digit_block = [&](int cell) {
    const int cx = (cell % 2) * 240, cy = (cell / 2) * 160;
    int lit = 0;
    for (int y = cy + 160 - 28; y < cy + 160 - 4; ++y)
      for (int x = cx + 4 + 13 * 4; x < cx + 4 + 16 * 4; ++x) lit += at(x, y) == 255;
    return lit;
  };
  // '1' lights 8 font pixels, '2' and '3' 11 each (of 16 image pixels each).
  EXPECT_EQ(digit_block(0), 8 * 16);
  EXPECT_EQ(digit_block(1), 11 * 16);
  EXPECT_EQ(digit_block(2), 11 * 16);
}

}  // namespace
