// Tests of movies: frame rates as fractions, frames found on disk, and
// `skelray movie` checked with FFmpeg's own tools: ffprobe for the codec,
// pixel format, size, frame count and rate; ffmpeg decoding the movie back
// to raw pixels compared with the frames it was made from; the GIF's
// blocks read as the GIF89a specification lays them out. The tests that
// need ffprobe and ffmpeg skip, saying so, only where they are missing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

#include "tests/test_support.h"
#include "tracer/output/image_output.h"
#include "tracer/output/movie.h"
#include "tracer/sequence/frame_pattern.h"

namespace {

namespace fs = std::filesystem;

using test_support::data_file;
using test_support::file_bytes;
using test_support::quote;
using test_support::read_image;
using test_support::RunResult;
using test_support::run_program;
using test_support::run_skelray;
using test_support::TempDir;

// ---- FFmpeg's tools ------------------------------------------------------------

bool have_program(const std::string& name) {
  return std::system(("command -v " + name + " > /dev/null 2>&1").c_str()) == 0;
}

#define REQUIRE_FFMPEG_TOOLS()                                                                           \
  if (!have_program("ffprobe") || !have_program("ffmpeg"))                                               \
  GTEST_SKIP() << "ffprobe or ffmpeg is not on the PATH: the movie checks need FFmpeg's tools (Debian's " \
                  "ffmpeg package)"

// The first video stream's fields and the format's, as ffprobe reports them
// ("codec_name" -> "h264", "TAG:alpha_mode" -> "1", "duration" -> ...),
// the frames counted by decoding (nb_read_frames).
std::map<std::string, std::string> probe(const std::string& movie, const TempDir& logs) {
  const RunResult r = run_program("ffprobe", {"-v", "error", "-select_streams", "v:0", "-count_frames", "-show_entries",
                                              "stream=codec_name,pix_fmt,width,height,r_frame_rate,avg_frame_rate,"
                                              "nb_frames,nb_read_frames,color_space:stream_tags:format=duration",
                                              "-of", "default=noprint_wrappers=1", movie},
                                  logs);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::map<std::string, std::string> fields;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);)
    if (const size_t eq = line.find('='); eq != std::string::npos) fields[line.substr(0, eq)] = line.substr(eq + 1);
  return fields;
}

// Every frame of `movie` decoded by ffmpeg as raw 8-bit `pix_fmt` (rgb24 or
// rgba), the decoder named by `decoder` if not empty (libvpx-vp9 reads
// WebM's alpha; FFmpeg's own VP9 decoder leaves it out).
std::string decode(const std::string& movie, const std::string& pix_fmt, const TempDir& logs,
                   const std::string& decoder = "") {
  static int counter = 0;
  const std::string raw = logs.file("decoded" + std::to_string(counter++) + ".raw");
  std::vector<std::string> args = {"-v", "error", "-y"};
  if (!decoder.empty()) args.insert(args.end(), {"-c:v", decoder});
  args.insert(args.end(), {"-i", movie, "-f", "rawvideo", "-pix_fmt", pix_fmt, raw});
  const RunResult r = run_program("ffmpeg", args, logs);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return file_bytes(raw);
}

// ---- the frames ------------------------------------------------------------------

constexpr int kWidth = 96, kHeight = 64, kFrames = 6;

// A 6-frame turntable of test.skel at 96x64, rendered once per test
// program: with the ground and sky, and transparent without the ground.
struct Frames {
  TempDir dir{"skelray_movie_frames_"};
  std::string opaque, transparent;  // patterns
  bool ok = false;
};

const Frames& frames() {
  static Frames* f = [] {
    auto* r = new Frames;
    r->opaque = r->dir.file("o.####.png");
    r->transparent = r->dir.file("t.####.png");
    const std::vector<std::string> common = {"render", data_file("test.skel"), "--turntable", std::to_string(kFrames),
                                             "--width", std::to_string(kWidth), "--height", std::to_string(kHeight),
                                             "--spp", "16", "-q"};
    std::vector<std::string> opaque = common, transparent = common;
    opaque.insert(opaque.end(), {"-o", r->opaque});
    transparent.insert(transparent.end(), {"--transparent", "--no-ground", "-o", r->transparent});
    r->ok = run_skelray(opaque, r->dir).exit_code == 0 && run_skelray(transparent, r->dir).exit_code == 0;
    return r;
  }();
  return *f;
}

// Frame `i` of `pattern` as 8-bit RGBA (alpha 255 where the file has none).
std::vector<int> frame_rgba(const std::string& pattern, int i, int& width, int& height) {
  const test_support::Image im = read_image(tracer::frame_path(pattern, i));
  EXPECT_TRUE(im.ok) << tracer::frame_path(pattern, i);
  width = im.width;
  height = im.height;
  std::vector<int> out(size_t(im.width) * im.height * 4, 255);
  for (size_t p = 0; p < size_t(im.width) * im.height; ++p)
    for (int c = 0; c < std::min(im.channels, 4); ++c) out[p * 4 + c] = int(std::lround(im.pixels[p * im.channels + c] * 255));
  return out;
}

// Mean absolute difference, in levels of 255, between the RGB of the
// decoded frames `raw` (`channels` a pixel, `width` wide) and the frames of
// `pattern` (their own size, which may be smaller), composited over black
// where they have alpha.
double mean_error(const std::string& raw, int channels, int width, const std::string& pattern, int count) {
  double sum = 0;
  size_t n = 0;
  size_t offset = 0;
  for (int i = 0; i < count; ++i) {
    int w = 0, h = 0;
    const std::vector<int> ref = frame_rgba(pattern, i, w, h);
    const int height = int(raw.size() / size_t(count) / size_t(width * channels));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 3; ++c, ++n) {
          const int want = int(std::lround(ref[(size_t(y) * w + x) * 4 + c] * ref[(size_t(y) * w + x) * 4 + 3] / 255.0));
          const int got = (unsigned char)raw[offset + (size_t(y) * width + x) * channels + c];
          sum += std::abs(want - got);
        }
    offset += size_t(width) * height * channels;
  }
  return n ? sum / double(n) : 1e9;
}

// A pixel of `rgba` (w × h) whose (2r+1)² neighbourhood all has alpha
// `alpha`, nearest the middle: inside the figure (255), on a face of one
// colour (every channel within 6 levels of the pixel's), or in the empty
// sky (0); away from edges, where codecs blur and ring.
bool find_flat_pixel(const std::vector<int>& rgba, int w, int h, int alpha, int r, int& px, int& py) {
  double best = 1e18;
  for (int y = r; y < h - r; ++y)
    for (int x = r; x < w - r; ++x) {
      const int* centre = &rgba[(size_t(y) * w + x) * 4];
      bool flat = true;
      for (int dy = -r; dy <= r && flat; ++dy)
        for (int dx = -r; dx <= r && flat; ++dx) {
          const int* p = &rgba[(size_t(y + dy) * w + (x + dx)) * 4];
          flat = p[3] == alpha;
          for (int c = 0; c < 3 && flat && alpha > 0; ++c) flat = std::abs(p[c] - centre[c]) <= 6;
        }
      const double d = std::hypot(x - w / 2.0, y - h / 2.0);
      if (flat && d < best) {
        best = d;
        px = x;
        py = y;
      }
    }
  return best < 1e18;
}

// The mean of channel `c` over the 3×3 pixels round (x, y) of 8-bit
// pixels `at(x, y, c)`: what a codec keeps of a region, not of one pixel's
// noise.
template <typename At>
double mean3x3(At at, int x, int y, int c) {
  double sum = 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) sum += at(x + dx, y + dy, c);
  return sum / 9;
}

// A figure pixel and a sky pixel of frame `i` of `pattern` (transparent):
// the figure's within `tolerance` levels of its colour (3×3 means), its
// alpha 255 and the sky's 0 where `channels` is 4; over black (RGB 0)
// where it is 3.
void check_figure_and_sky(const std::string& raw, int channels, const std::string& pattern, int i, int tolerance,
                          int alpha_tolerance) {
  int w = 0, h = 0, fx = 0, fy = 0, bx = 0, by = 0;
  const std::vector<int> ref = frame_rgba(pattern, i, w, h);
  ASSERT_TRUE(find_flat_pixel(ref, w, h, 255, 2, fx, fy)) << "no face of one colour in frame " << i;
  ASSERT_TRUE(find_flat_pixel(ref, w, h, 0, 10, bx, by)) << "no empty sky in frame " << i;
  const size_t frame_bytes = size_t(w) * h * channels;
  auto got = [&](int x, int y, int c) {
    return int((unsigned char)raw[i * frame_bytes + (size_t(y) * w + x) * channels + c]);
  };
  auto want = [&](int x, int y, int c) { return ref[(size_t(y) * w + x) * 4 + c]; };
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(mean3x3(got, fx, fy, c), mean3x3(want, fx, fy, c), tolerance)
        << "frame " << i << " figure pixel " << fx << "," << fy << " channel " << c;
  if (channels == 4) {
    EXPECT_NEAR(got(fx, fy, 3), 255, alpha_tolerance) << "frame " << i << " figure pixel " << fx << "," << fy;
    EXPECT_NEAR(got(bx, by, 3), 0, alpha_tolerance) << "frame " << i << " sky pixel " << bx << "," << by;
  } else {
    // Black: limited range's 16 decodes to 0 (and a little ringing).
    for (int c = 0; c < 3; ++c) EXPECT_LE(got(bx, by, c), 2) << "frame " << i << " sky pixel " << bx << "," << by;
  }
}

// ---- GIF's blocks ------------------------------------------------------------------

// What a GIF89a file holds, read block by block.
struct GifFile {
  bool ok = false;
  int width = 0, height = 0;
  bool global_palette = false;
  int loop = -1;                 // NETSCAPE2.0's loop count (0: forever); -1 if none
  std::vector<int> delays;       // each image's delay in hundredths of a second
  int images = 0;
  std::set<uint32_t> global_colours;
  std::vector<std::set<uint32_t>> local_colours;  // per image: its own table's colours (none: empty)
};

GifFile read_gif(const std::string& bytes) {
  GifFile g;
  auto u8 = [&](size_t i) { return i < bytes.size() ? int((unsigned char)bytes[i]) : -1; };
  auto u16 = [&](size_t i) { return u8(i) + 256 * u8(i + 1); };
  if (bytes.compare(0, 6, "GIF89a") != 0) return g;
  g.width = u16(6);
  g.height = u16(8);
  size_t p = 13;
  auto colours = [&](size_t at, size_t count) {
    std::set<uint32_t> set;
    for (size_t i = 0; i < count; ++i) set.insert(uint32_t(u8(at + 3 * i)) << 16 | u8(at + 3 * i + 1) << 8 | u8(at + 3 * i + 2));
    return set;
  };
  if (u8(10) & 0x80) {
    g.global_palette = true;
    g.global_colours = colours(p, 2u << (u8(10) & 7));
    p += 3u << ((u8(10) & 7) + 1);
  }
  // Sub-blocks (a size byte, then that many) up to the zero one.
  auto skip_blocks = [&](size_t q) {
    while (q < bytes.size() && u8(q) > 0) q += size_t(u8(q)) + 1;
    return q + 1;
  };
  while (p < bytes.size()) {
    const int kind = u8(p);
    if (kind == 0x3B) {
      g.ok = true;
      break;
    }
    if (kind == 0x21) {
      const int label = u8(p + 1);
      if (label == 0xF9 && u8(p + 2) == 4) g.delays.push_back(u16(p + 4));
      if (label == 0xFF && u8(p + 2) == 11 && bytes.compare(p + 3, 11, "NETSCAPE2.0") == 0 && u8(p + 14) == 3 &&
          u8(p + 15) == 1)
        g.loop = u16(p + 16);
      p = skip_blocks(p + 2);
    } else if (kind == 0x2C) {
      ++g.images;
      const int packed = u8(p + 9);
      p += 10;
      g.local_colours.emplace_back();
      if (packed & 0x80) {
        g.local_colours.back() = colours(p, 2u << (packed & 7));
        p += 3u << ((packed & 7) + 1);
      }
      p = skip_blocks(p + 1);  // after the LZW code size
    } else {
      return g;  // not GIF
    }
  }
  return g;
}

// ---- frame rates and formats ----------------------------------------------------------

TEST(MovieFrameRate, WholeRatesNtscRatesAndFractions) {
  auto rate = [](double fps) {
    const tracer::FrameRate r = tracer::movie_frame_rate(fps);
    return std::to_string(r.num) + "/" + std::to_string(r.den);
  };
  EXPECT_EQ(rate(24), "24/1");
  EXPECT_EQ(rate(25), "25/1");
  EXPECT_EQ(rate(30), "30/1");
  // The NTSC rates are 1000/1001 of the whole ones.
  EXPECT_EQ(rate(23.976), "24000/1001");
  EXPECT_EQ(rate(29.97), "30000/1001");
  EXPECT_EQ(rate(59.94), "60000/1001");
  EXPECT_EQ(rate(24000.0 / 1001), "24000/1001");
  EXPECT_EQ(rate(12.5), "25/2");
  EXPECT_EQ(rate(7.5), "15/2");
  // 23.98 is 0.004 from 24000/1001: a fraction of its own, 1199/50.
  EXPECT_EQ(rate(23.98), "1199/50");
}

TEST(MoviePath, NamesTheFormatsSkelrayWrites) {
  for (const std::string ok : {"a.mp4", "a.webm", "a.gif", "dir/B.MP4", "x.GIF"})
    EXPECT_EQ(tracer::check_movie_path(ok), "") << ok;
  for (const std::string bad : {"a.avi", "a.png", "movie", "a.mp4.tmp", ""}) {
    const std::string why = tracer::check_movie_path(bad);
    EXPECT_NE(why.find(".mp4"), std::string::npos) << bad;
    EXPECT_NE(why.find("'" + bad + "'"), std::string::npos) << why;
  }
}

// ---- frames on disk ------------------------------------------------------------------

TEST(FramesOnDisk, EveryFileOfThePatternInNumberOrderAndNoLookAlikes) {
  TempDir dir("skelray_movie_disk_");
  for (const std::string name : {"a.0010.png", "a.0002.png", "a.0001.png", "a.-001.png", "a.12345.png"})
    test_support::write_bytes(dir.file(name), "x");
  // Not frames of a.####.png: other padding, another name or extension, a folder.
  for (const std::string name : {"a.7.png", "a.00003.png", "b.0004.png", "a.0005.exr", "a.0006.png~", "a.+007.png"})
    test_support::write_bytes(dir.file(name), "x");
  fs::create_directory(dir.file("a.0008.png"));
  std::vector<int> frames;
  ASSERT_EQ(tracer::frames_on_disk(dir.file("a.####.png"), frames), "");
  EXPECT_EQ(frames, (std::vector<int>{-1, 1, 2, 10, 12345}));
  // %04d is the same pattern.
  ASSERT_EQ(tracer::frames_on_disk(dir.file("a.%04d.png"), frames), "");
  EXPECT_EQ(frames, (std::vector<int>{-1, 1, 2, 10, 12345}));
  // A missing folder is an error naming it; no pattern is one too.
  EXPECT_NE(tracer::frames_on_disk(dir.file("none/a.####.png"), frames).find("none"), std::string::npos);
  EXPECT_NE(tracer::frames_on_disk(dir.file("a.png"), frames), "");
}

// ---- MP4 --------------------------------------------------------------------------------

// The top-level boxes of an ISO BMFF (MP4) file, in order.
std::vector<std::string> mp4_boxes(const std::string& bytes) {
  std::vector<std::string> boxes;
  size_t p = 0;
  while (p + 8 <= bytes.size()) {
    uint64_t size = 0;
    for (int i = 0; i < 4; ++i) size = size * 256 + (unsigned char)bytes[p + i];
    boxes.push_back(bytes.substr(p + 4, 4));
    if (size == 1 && p + 16 <= bytes.size()) {
      size = 0;
      for (int i = 8; i < 16; ++i) size = size * 256 + (unsigned char)bytes[p + i];
    }
    if (size < 8) break;
    p += size;
  }
  return boxes;
}

TEST(MovieMp4, H264InYuv420pAtTheFrameRateWithEveryFrameAndTheIndexFirst) {
  REQUIRE_FFMPEG_TOOLS();
  ASSERT_TRUE(frames().ok);
  TempDir dir("skelray_movie_");
  const std::string movie = dir.file("o.mp4");
  const RunResult r = run_skelray({"movie", frames().opaque, "-o", movie}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto p = probe(movie, dir);
  EXPECT_EQ(p["codec_name"], "h264");
  EXPECT_EQ(p["pix_fmt"], "yuv420p");
  EXPECT_EQ(p["width"], std::to_string(kWidth));
  EXPECT_EQ(p["height"], std::to_string(kHeight));
  EXPECT_EQ(p["r_frame_rate"], "24/1");
  EXPECT_EQ(p["avg_frame_rate"], "24/1");
  EXPECT_EQ(p["nb_frames"], std::to_string(kFrames));
  EXPECT_EQ(p["nb_read_frames"], std::to_string(kFrames));
  EXPECT_EQ(p["color_space"], "bt709");
  EXPECT_NEAR(std::stod(p["duration"]), kFrames / 24.0, 1e-3);
  // +faststart: the index (moov) before the frames (mdat).
  const std::vector<std::string> boxes = mp4_boxes(file_bytes(movie));
  ASSERT_GE(boxes.size(), 3u);
  EXPECT_EQ(boxes[0], "ftyp");
  const auto moov = std::find(boxes.begin(), boxes.end(), "moov"), mdat = std::find(boxes.begin(), boxes.end(), "mdat");
  EXPECT_TRUE(moov != boxes.end() && mdat != boxes.end() && moov < mdat);
  // Decoded back (ffmpeg reads the BT.709 tag): at CRF 18, within about
  // a level and a half of the frames on average; 4:2:0 costs most of it at
  // edges.
  const std::string raw = decode(movie, "rgb24", dir);
  ASSERT_EQ(raw.size(), size_t(kWidth) * kHeight * 3 * kFrames);
  EXPECT_LT(mean_error(raw, 3, kWidth, frames().opaque, kFrames), 3.0);
}

TEST(MovieMp4, NtscRateIsExactInTheTimeBase) {
  REQUIRE_FFMPEG_TOOLS();
  ASSERT_TRUE(frames().ok);
  TempDir dir("skelray_movie_");
  const std::string movie = dir.file("o.mp4");
  ASSERT_EQ(run_skelray({"movie", frames().opaque, "-o", movie, "--fps", "23.976", "-q"}, dir).exit_code, 0);
  auto p = probe(movie, dir);
  EXPECT_EQ(p["r_frame_rate"], "24000/1001");
  EXPECT_EQ(p["avg_frame_rate"], "24000/1001");
  EXPECT_EQ(p["nb_frames"], std::to_string(kFrames));
  EXPECT_NEAR(std::stod(p["duration"]), kFrames * 1001 / 24000.0, 1e-3);
}

TEST(MovieMp4, TransparentFramesAreShownOverBlack) {
  REQUIRE_FFMPEG_TOOLS();
  ASSERT_TRUE(frames().ok);
  TempDir dir("skelray_movie_");
  const std::string movie = dir.file("t.mp4");
  ASSERT_EQ(run_skelray({"movie", frames().transparent, "-o", movie, "-q"}, dir).exit_code, 0);
  const std::string raw = decode(movie, "rgb24", dir);
  ASSERT_EQ(raw.size(), size_t(kWidth) * kHeight * 3 * kFrames);
  EXPECT_LT(mean_error(raw, 3, kWidth, frames().transparent, kFrames), 3.0);
  // Inside the figure its colour, within what CRF 18 keeps of a face at
  // 96x64 (FFmpeg's own encode of these frames is as far); the empty sky
  // black.
  for (int i = 0; i < kFrames; ++i) check_figure_and_sky(raw, 3, frames().transparent, i, 6, 0);
}

TEST(MovieMp4, OddSizesArePaddedByRepeatingTheLastColumnAndRow) {
  REQUIRE_FFMPEG_TOOLS();
  TempDir dir("skelray_movie_");
  const std::string pattern = dir.file("odd.####.png");
  ASSERT_EQ(run_skelray({"render", data_file("test.skel"), "--turntable", "3", "--width", "95", "--height", "63",
                         "--spp", "4", "-q", "-o", pattern},
                        dir)
                .exit_code,
            0);
  const std::string movie = dir.file("odd.mp4");
  ASSERT_EQ(run_skelray({"movie", pattern, "-o", movie, "-q"}, dir).exit_code, 0);
  auto p = probe(movie, dir);
  EXPECT_EQ(p["width"], "96");
  EXPECT_EQ(p["height"], "64");
  EXPECT_EQ(p["nb_frames"], "3");
  const std::string raw = decode(movie, "rgb24", dir);
  ASSERT_EQ(raw.size(), size_t(96) * 64 * 3 * 3);
  // Every rendered pixel is in the movie, where it was.
  EXPECT_LT(mean_error(raw, 3, 96, pattern, 3), 3.0);
  // The added column and row repeat their neighbours (H.264 blurs them
  // together a little).
  double column = 0, row = 0;
  for (int y = 0; y < 64; ++y)
    for (int c = 0; c < 3; ++c)
      column += std::abs(int((unsigned char)raw[(size_t(y) * 96 + 95) * 3 + c]) -
                         int((unsigned char)raw[(size_t(y) * 96 + 94) * 3 + c]));
  for (int x = 0; x < 96; ++x)
    for (int c = 0; c < 3; ++c)
      row += std::abs(int((unsigned char)raw[(size_t(63) * 96 + x) * 3 + c]) -
                      int((unsigned char)raw[(size_t(62) * 96 + x) * 3 + c]));
  EXPECT_LT(column / (64 * 3), 3.0);
  EXPECT_LT(row / (96 * 3), 3.0);
}

// ---- WebM ----------------------------------------------------------------------------

TEST(MovieWebm, Vp9InYuv420pWithoutAlphaForOpaqueFrames) {
  REQUIRE_FFMPEG_TOOLS();
  ASSERT_TRUE(frames().ok);
  TempDir dir("skelray_movie_");
  const std::string movie = dir.file("o.webm");
  ASSERT_EQ(run_skelray({"movie", frames().opaque, "-o", movie, "-q", "--fps", "25"}, dir).exit_code, 0);
  auto p = probe(movie, dir);
  EXPECT_EQ(p["codec_name"], "vp9");
  EXPECT_EQ(p["pix_fmt"], "yuv420p");
  EXPECT_EQ(p["width"], std::to_string(kWidth));
  EXPECT_EQ(p["height"], std::to_string(kHeight));
  EXPECT_EQ(p["r_frame_rate"], "25/1");
  EXPECT_EQ(p["nb_read_frames"], std::to_string(kFrames));  // WebM has no frame count of its own
  EXPECT_EQ(p.count("TAG:alpha_mode"), 0u);
  EXPECT_NEAR(std::stod(p["duration"]), kFrames / 25.0, 1e-3);
  const std::string raw = decode(movie, "rgb24", dir);
  ASSERT_EQ(raw.size(), size_t(kWidth) * kHeight * 3 * kFrames);
  // CRF 30 is VP9's "good web quality": under about 3 levels at 1280x720,
  // more at 96x64 where edges are most of the image.
  EXPECT_LT(mean_error(raw, 3, kWidth, frames().opaque, kFrames), 5.0);
}

TEST(MovieWebm, TransparentFramesKeepTheirAlpha) {
  REQUIRE_FFMPEG_TOOLS();
  ASSERT_TRUE(frames().ok);
  TempDir dir("skelray_movie_");
  const std::string movie = dir.file("t.webm");
  ASSERT_EQ(run_skelray({"movie", frames().transparent, "-o", movie, "-q"}, dir).exit_code, 0);
  auto p = probe(movie, dir);
  EXPECT_EQ(p["codec_name"], "vp9");
  // WebM's alpha: a second VP9 stream in each block's additions, which
  // the track announces with ALPHA_MODE 1; libvpx's decoder reads it.
  EXPECT_EQ(p["TAG:alpha_mode"], "1");
  EXPECT_EQ(p["nb_read_frames"], std::to_string(kFrames));
  const std::string raw = decode(movie, "rgba", dir, "libvpx-vp9");
  ASSERT_EQ(raw.size(), size_t(kWidth) * kHeight * 4 * kFrames);
  // Alpha is a second picture coded at the same quality: exact where it
  // is flat, away from the figure's outline.
  for (int i = 0; i < kFrames; ++i) check_figure_and_sky(raw, 4, frames().transparent, i, 6, 0);
}

// ---- GIF ------------------------------------------------------------------------------

TEST(MovieGif, LoopsForeverWithOnePaletteAndFrameTimesInHundredths) {
  REQUIRE_FFMPEG_TOOLS();
  ASSERT_TRUE(frames().ok);
  TempDir dir("skelray_movie_");
  const std::string movie = dir.file("o.gif");
  ASSERT_EQ(run_skelray({"movie", frames().opaque, "-o", movie, "-q"}, dir).exit_code, 0);
  auto p = probe(movie, dir);
  EXPECT_EQ(p["codec_name"], "gif");
  EXPECT_EQ(p["width"], std::to_string(kWidth));
  EXPECT_EQ(p["height"], std::to_string(kHeight));
  EXPECT_EQ(p["nb_read_frames"], std::to_string(kFrames));
  const GifFile g = read_gif(file_bytes(movie));
  ASSERT_TRUE(g.ok);
  EXPECT_EQ(g.width, kWidth);
  EXPECT_EQ(g.height, kHeight);
  EXPECT_EQ(g.loop, 0);  // NETSCAPE2.0 loop count 0: forever
  EXPECT_TRUE(g.global_palette);
  EXPECT_EQ(g.images, kFrames);
  // One palette for the whole movie: the global table. FFmpeg's encoder
  // also gives the first image a table of its own, the same colours
  // without repeats (and white filling it to a power of two); every later
  // image has none.
  ASSERT_EQ(g.local_colours.size(), size_t(kFrames));
  for (const uint32_t c : g.local_colours[0])
    EXPECT_TRUE(g.global_colours.count(c) || c == 0xFFFFFF) << std::hex << c;
  for (int i = 1; i < kFrames; ++i) EXPECT_TRUE(g.local_colours[size_t(i)].empty()) << "image " << i;
  // Frame i starts at 100·i/24 hundredths, rounded: 0, 4, 8, 13, 17, 21, 25.
  ASSERT_EQ(g.delays.size(), size_t(kFrames));
  const std::vector<int> want = {4, 4, 5, 4, 4, 4};
  EXPECT_EQ(g.delays, want);
  const std::string raw = decode(movie, "rgb24", dir);
  ASSERT_EQ(raw.size(), size_t(kWidth) * kHeight * 3 * kFrames);
  // 256 colours dithered: under a level and a half on average.
  EXPECT_LT(mean_error(raw, 3, kWidth, frames().opaque, kFrames), 3.0);
}

TEST(MovieGif, TransparentFramesAreTransparentWhereEmpty) {
  REQUIRE_FFMPEG_TOOLS();
  ASSERT_TRUE(frames().ok);
  TempDir dir("skelray_movie_");
  const std::string movie = dir.file("t.gif");
  ASSERT_EQ(run_skelray({"movie", frames().transparent, "-o", movie, "-q"}, dir).exit_code, 0);
  const std::string raw = decode(movie, "rgba", dir);
  ASSERT_EQ(raw.size(), size_t(kWidth) * kHeight * 4 * kFrames);
  const size_t frame_bytes = size_t(kWidth) * kHeight * 4;
  for (int i = 0; i < kFrames; ++i) {
    // 256 colours, dithered: a region keeps its colour.
    check_figure_and_sky(raw, 4, frames().transparent, i, 4, 0);
    // Every pixel transparent where the frame's alpha is under half, and
    // only there: no earlier frame shows through.
    int w = 0, h = 0;
    const std::vector<int> ref = frame_rgba(frames().transparent, i, w, h);
    int wrong = 0;
    for (size_t q = 0; q < size_t(w) * h; ++q)
      wrong += (ref[q * 4 + 3] >= 128) != ((unsigned char)raw[i * frame_bytes + q * 4 + 3] >= 128);
    EXPECT_EQ(wrong, 0) << "frame " << i;
  }
}

// ---- EXR frames ------------------------------------------------------------------------

TEST(MovieExr, AMovieOfExrFramesLooksAsOneOfPngFramesOfTheSameRender) {
  REQUIRE_FFMPEG_TOOLS();
  TempDir dir("skelray_movie_");
  // The same render as PNG and EXR frames, through a curve and exposure
  // far from sRGB alone.
  const std::vector<std::string> common = {"render", data_file("wasp.skel"), "--anim", data_file("wasp_walk.anim"),
                                           "--time-range", "0-0.4", "--fps", "10", "--width", "96", "--height",
                                           "64", "--spp", "16", "-q", "--tonemap", "filmic", "--exposure", "1"};
  std::vector<std::string> png = common, exr = common;
  png.insert(png.end(), {"-o", dir.file("p.####.png")});
  exr.insert(exr.end(), {"-o", dir.file("e.####.exr"), "--aov", "Z,N"});
  ASSERT_EQ(run_skelray(png, dir).exit_code, 0);
  ASSERT_EQ(run_skelray(exr, dir).exit_code, 0);
  const std::string from_png = dir.file("p.mp4"), from_exr = dir.file("e.mp4"), plain = dir.file("plain.mp4");
  ASSERT_EQ(run_skelray({"movie", dir.file("p.####.png"), "-o", from_png, "-q"}, dir).exit_code, 0);
  RunResult r = run_skelray(
      {"movie", dir.file("e.####.exr"), "-o", from_exr, "-q", "--tonemap", "filmic", "--exposure", "1"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Without the render's look: the default curve and no exposure.
  ASSERT_EQ(run_skelray({"movie", dir.file("e.####.exr"), "-o", plain, "-q"}, dir).exit_code, 0);
  const std::string a = decode(from_png, "rgb24", dir), b = decode(from_exr, "rgb24", dir), c = decode(plain, "rgb24", dir);
  ASSERT_EQ(a.size(), size_t(kWidth) * kHeight * 3 * 5);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  // Against the PNG frames: the EXR frames' movie as close as the PNG
  // frames' own (but for the PNG frames' dither, and the encoder's
  // choices); without the render's look, far off.
  const std::string pngs = dir.file("p.####.png");
  const double own = mean_error(a, 3, kWidth, pngs, 5), exr_error = mean_error(b, 3, kWidth, pngs, 5),
               plain_error = mean_error(c, 3, kWidth, pngs, 5);
  EXPECT_LT(own, 4.0);
  EXPECT_LT(exr_error, own + 0.5) << own;
  EXPECT_GT(plain_error, own + 8) << own;
}

// ---- frame sequences on disk -------------------------------------------------------------

TEST(MovieCommand, AFrameStepSequenceIsAMovieAndAGapIsNamed) {
  REQUIRE_FFMPEG_TOOLS();
  ASSERT_TRUE(frames().ok);
  TempDir dir("skelray_movie_");
  // Frames 0, 2 and 4 of the turntable: every other frame, a movie of three.
  for (int i : {0, 2, 4}) fs::copy_file(tracer::frame_path(frames().opaque, i), tracer::frame_path(dir.file("s.####.png"), i));
  const std::string movie = dir.file("s.mp4");
  RunResult r = run_skelray({"movie", dir.file("s.####.png"), "-o", movie, "-q"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(probe(movie, dir)["nb_frames"], "3");
  // Frame 8 after 4: frame 6 is missing.
  fs::copy_file(tracer::frame_path(frames().opaque, 5), tracer::frame_path(dir.file("s.####.png"), 8));
  fs::remove(movie);
  r = run_skelray({"movie", dir.file("s.####.png"), "-o", movie}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("frame 6 is missing"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(tracer::frame_path(dir.file("s.####.png"), 6)), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(movie));
  // --frames picks a range, whose ends must be there.
  r = run_skelray({"movie", dir.file("s.####.png"), "-o", movie, "--frames", "0-4", "-q"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(probe(movie, dir)["nb_frames"], "3");
  fs::remove(movie);
  r = run_skelray({"movie", dir.file("s.####.png"), "-o", movie, "--frames", "0-5"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("frame 5 of --frames 0-5 is missing"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(movie));
}

TEST(MovieCommand, BadInputExitsTwoWithOneLineAndWritesNothing) {
  ASSERT_TRUE(frames().ok);
  TempDir dir("skelray_movie_");
  auto refused = [&](const std::vector<std::string>& args, const std::string& part) {
    const RunResult r = run_skelray(args, dir);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err.rfind("skelray movie: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(part), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  };
  const std::string o = frames().opaque;
  refused({"movie", o, "-o", dir.file("m.avi")}, "expected a movie file ending in .mp4");
  refused({"movie", o, "-o", dir.file("m.mp4"), "--fps", "0"}, "--fps");
  refused({"movie", o, "-o", dir.file("m.mp4"), "--fps", "nan"}, "--fps");
  refused({"movie", o, "-o", dir.file("m.mp4"), "--tonemap", "reinhard"}, "--tonemap");
  refused({"movie", o, "-o", dir.file("m.mp4"), "--max-memory", "lots"}, "--max-memory");
  refused({"movie", o, "-o", dir.file("m.mp4"), "--frames", "3"}, "--frames expects FIRST-LAST");
  refused({"movie", dir.file("none.####.png"), "-o", dir.file("m.mp4")}, "no frames of");
  refused({"movie", dir.file("plain.png"), "-o", dir.file("m.mp4")}, "expected a frame pattern");
  refused({"movie", o, "-o", dir.file("m.mp4"), "--max-memory", "1M"}, "--max-memory");
  // A folder where the movie would go is not replaced.
  fs::create_directory(dir.file("m.gif"));
  refused({"movie", o, "-o", dir.file("m.gif")}, "not a regular file");
  // Written by none of them.
  std::set<std::string> left;
  for (const auto& e : fs::directory_iterator(dir.path()))
    if (e.path().filename().string().rfind("std", 0) != 0) left.insert(e.path().filename().string());
  EXPECT_EQ(left, std::set<std::string>{"m.gif"});
}

TEST(MovieCommand, FramesOfAnotherSizeOrCutShortAreNamedAndTheOldMovieKept) {
  ASSERT_TRUE(frames().ok);
  TempDir dir("skelray_movie_"), logs("skelray_movie_logs_");
  const std::string pattern = dir.file("f.####.png");
  for (int i = 0; i < 3; ++i) fs::copy_file(tracer::frame_path(frames().opaque, i), tracer::frame_path(pattern, i));
  const std::string movie = dir.file("f.mp4");
  test_support::write_bytes(movie, "an older movie");
  // Frame 2 of another size.
  const std::string odd = tracer::frame_path(pattern, 2);
  fs::remove(odd);
  ASSERT_EQ(tracer::write_display_pixels(odd, 32, 32, std::vector<uint8_t>(32 * 32 * 3, 128), 3), "");
  RunResult r = run_skelray({"movie", pattern, "-o", movie}, logs);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(odd + ": expected a frame of 96x64"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("found 32x32"), std::string::npos) << r.err;
  EXPECT_EQ(file_bytes(movie), "an older movie");
  // Frame 1 cut short: a whole header, half its pixels.
  fs::remove(odd);
  fs::copy_file(tracer::frame_path(frames().opaque, 2), odd);
  const std::string one = tracer::frame_path(pattern, 1), bytes = file_bytes(one);
  test_support::write_bytes(one, bytes.substr(0, bytes.size() / 2));
  r = run_skelray({"movie", pattern, "-o", movie}, logs);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(one), std::string::npos) << r.err;
  EXPECT_EQ(file_bytes(movie), "an older movie");
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"f.0000.png", "f.0001.png", "f.0002.png", "f.mp4"}));
}

TEST(MovieCommand, AWriteCutShortKeepsTheOldMovieAndLeavesNoTemporaryFile) {
  ASSERT_TRUE(frames().ok);
  TempDir dir("skelray_movie_"), logs("skelray_movie_logs_");
  const std::string movie = dir.file("o.mp4");
  test_support::write_bytes(movie, "an older movie");
  // A file-size limit of 2 blocks (1 KiB, far less than six H.264 frames):
  // the temporary file is created, then a write fails (skelray ignores
  // SIGXFSZ).
  const std::string cmd = "ulimit -f 2; exec " + quote(SKELRAY_BINARY) + " movie " + quote(frames().opaque) + " -o " +
                          quote(movie) + " 2> " + quote(logs.file("err"));
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string err = file_bytes(logs.file("err"));
  EXPECT_EQ(err.rfind("skelray movie: error: cannot write '" + movie + "'", 0), 0u) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_EQ(file_bytes(movie), "an older movie");
  EXPECT_EQ(dir.entries(), std::set<std::string>{"o.mp4"});
}

// ---- the library ------------------------------------------------------------------------

TEST(WriteMovie, RefusesBeforeEncodingAndWritesNothing) {
  TempDir dir("skelray_movie_");
  const std::string a = dir.file("a.png"), b = dir.file("b.png");
  ASSERT_EQ(tracer::write_display_pixels(a, 8, 8, std::vector<uint8_t>(8 * 8 * 3, 10), 3), "");
  ASSERT_EQ(tracer::write_display_pixels(b, 8, 6, std::vector<uint8_t>(8 * 6 * 3, 10), 3), "");
  const std::string movie = dir.file("m.gif");
  tracer::MovieOptions options;
  EXPECT_EQ(tracer::write_movie({a, b}, movie, options), b + ": expected a frame of 8x8 as the first (" + a + "), found 8x6");
  EXPECT_EQ(tracer::write_movie({}, movie, options), "no frames for the movie " + movie);
  EXPECT_NE(tracer::write_movie({a, dir.file("missing.png")}, movie, options).find("missing.png"), std::string::npos);
  options.max_memory = 1000;
  EXPECT_NE(tracer::write_movie({a}, movie, options).find("--max-memory"), std::string::npos);
  options = {};
  options.fps = -1;
  EXPECT_NE(tracer::write_movie({a}, movie, options).find("frame rate"), std::string::npos);
  // Stopped before the first frame.
  std::atomic<bool> cancel{true};
  options = {};
  options.cancel = &cancel;
  EXPECT_EQ(tracer::write_movie({a}, movie, options),
            "cannot write the movie " + movie + ": interrupted before the movie was complete");
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"a.png", "b.png"}));
  // And made once nothing stops it: a GIF of one 8x8 frame.
  options.cancel = nullptr;
  ASSERT_EQ(tracer::write_movie({a}, movie, options), "");
  const GifFile g = read_gif(file_bytes(movie));
  EXPECT_TRUE(g.ok);
  EXPECT_EQ(g.images, 1);
  EXPECT_EQ(g.width, 8);
}

}  // namespace

// ---- render --movie ---------------------------------------------------------------

namespace {

std::vector<std::string> render_movie_args(const std::string& pattern, const std::string& movie) {
  return {"render", data_file("test.skel"), "-o", pattern, "--turntable", "8", "--width", "64", "--height", "48",
          "--spp", "2", "-q", "--fps", "12", "--movie", movie};
}

}  // namespace

TEST(RenderMovie, ASequenceMakesItsMovieAtItsFps) {
  REQUIRE_FFMPEG_TOOLS();
  TempDir dir("skelray_render_movie_");
  const std::string movie = dir.file("turn.mp4");
  const RunResult r = run_skelray(render_movie_args(dir.file("f/t.####.png"), movie), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto p = probe(movie, dir);
  EXPECT_EQ(p["codec_name"], "h264");
  EXPECT_EQ(p["pix_fmt"], "yuv420p");
  EXPECT_EQ(p["r_frame_rate"], "12/1");
  EXPECT_EQ(p["nb_read_frames"], "8");
  EXPECT_NEAR(std::stod(p["duration"]), 8 / 12.0, 1e-3);
  // The movie's frames are the sequence's: decoded back within a few levels.
  const std::string raw = decode(movie, "rgb24", dir);
  ASSERT_EQ(raw.size(), size_t(64) * 48 * 3 * 8);
  EXPECT_LT(mean_error(raw, 3, 64, dir.file("f/t.####.png"), 8), 3.0);
}

TEST(RenderMovie, ChunksLeaveTheMovieToTheAssembly) {
  REQUIRE_FFMPEG_TOOLS();
  TempDir dir("skelray_render_movie_chunks_");
  const std::string pattern = dir.file("t.####.png"), movie = dir.file("turn.gif");
  for (const char* part : {"1/2", "2/2"}) {
    std::vector<std::string> args = render_movie_args(pattern, movie);
    args.insert(args.end(), {"--chunk", part});
    const RunResult r = run_skelray(args, dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_FALSE(std::filesystem::exists(movie)) << "chunk " << part << " made the movie";
  }
  std::vector<std::string> args = render_movie_args(pattern, movie);
  args.push_back("--assemble");
  const RunResult r = run_skelray(args, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto p = probe(movie, dir);
  EXPECT_EQ(p["codec_name"], "gif");
  EXPECT_EQ(p["nb_read_frames"], "8");
}

TEST(RenderMovie, BadMoviesAreRefusedBeforeRendering) {
  TempDir dir("skelray_render_movie_bad_");
  struct Case {
    std::vector<std::string> args;
    const char* message;
  };
  const std::string pattern = dir.file("t.####.png");
  const std::vector<Case> cases = {
      {render_movie_args(pattern, dir.file("m.avi")), "--movie"},
      {render_movie_args(pattern, dir.file("t.0003.png")), "expected"},  // not a movie format either
      {{"render", data_file("test.skel"), "-o", dir.file("still.png"), "--movie", dir.file("m.mp4")}, "this render is a still"},
      {{"render", data_file("test.skel"), "-o", pattern, "--turntable", "4", "--movie", data_file("test.skel")}, "--movie"},
  };
  for (const Case& c : cases) {
    const RunResult r = run_skelray(c.args, dir);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir.file("t.0000.png")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("still.png")));
}
