// Hostile input around the parsers, through the program: a FIFO or a device
// named as any input is refused at once (never waited on or read forever),
// an image is measured against --max-memory from its header before it is
// decoded, and an EXR's input hashes are of the bytes that were loaded even
// when the files are replaced during a sequence.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/types.h>

#include "skel/input_file.h"
#include "tests/test_support.h"

namespace {

namespace fs = std::filesystem;
using test_support::RunResult;
using test_support::TempDir;
using test_support::write_bytes;

// Every run is bounded: a hang comes back as coreutils' timeout code 124
// (137 if it had to kill), a failure, never a stuck suite.
constexpr int kTimeoutSeconds = 60;

// Runs skelray under `timeout`; with `as_limit_mb` its address space is
// limited too, so a run that allocates what it was told not to fails.
RunResult run_bounded(const std::vector<std::string>& args, const TempDir& logs, int as_limit_mb = 0) {
  std::vector<std::string> all{"-c", "", "sh", SKELRAY_BINARY};
  // ASan reserves terabytes of shadow address space: the limit is for normal builds only.
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
  if (as_limit_mb > 0) all[1] = "ulimit -v " + std::to_string(as_limit_mb * 1024) + " && ";
#endif
  all[1] += "exec timeout -k 5 " + std::to_string(kTimeoutSeconds) + " \"$@\"";
  all.insert(all.end(), args.begin(), args.end());
  return test_support::run_program("sh", all, logs);
}

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

// A FIFO at `path` that nothing ever writes to.
void make_fifo(const std::string& path) { ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0) << path; }

// A one-joint skeleton holding a textured unit square facing the front
// camera, the texture named `texture` (relative to the .skin's folder).
struct Plate {
  std::string skel, skin;
};

Plate write_plate(const TempDir& dir, const std::string& texture) {
  Plate p{dir.file("plate.skel"), dir.file("plate.skin")};
  write_bytes(p.skel, "balljoint root {\n  offset 0 1 0\n  boxmin -0.5 -0.5 -0.01\n  boxmax 0.5 0.5 0.01\n}\n");
  write_bytes(p.skin,
              "positions 4 {\n -0.5 0.5 0\n 0.5 0.5 0\n 0.5 1.5 0\n -0.5 1.5 0\n}\n"
              "normals 4 {\n 0 0 1\n 0 0 1\n 0 0 1\n 0 0 1\n}\n"
              "texcoords 4 {\n 0 0\n 1 0\n 1 1\n 0 1\n}\n"
              "skinweights 4 {\n 1 0 1\n 1 0 1\n 1 0 1\n 1 0 1\n}\n"
              "triangles 2 {\n 0 1 2\n 0 2 3\n}\n"
              "bindings 1 {\n matrix {\n  1 0 0\n  0 1 0\n  0 0 1\n  0 1 0\n }\n}\n"
              "material plate {\n  texture " +
                  texture + "\n}\n");
  return p;
}

// Where write_plate's .skin names its texture: the word 'texture', two
// spaces into line 38 (6 lines for each of the four per-vertex blocks, 4
// for the triangles, 8 for the bindings, then the material's first line).
constexpr const char* kTextureLoc = ":38:3: ";

const std::vector<std::string> kSmall = {"--width", "16", "--height", "12", "--spp", "1", "-q"};

std::vector<std::string> with_small(std::vector<std::string> args) {
  args.insert(args.end(), kSmall.begin(), kSmall.end());
  return args;
}

// ---- point 10: FIFOs and devices -----------------------------------------------

// The parsers' reader itself: a FIFO is refused at 1:1 without waiting for a
// writer. Should it block, the test opens the FIFO for writing after a
// while (which lets the blocked open return) and fails instead of hanging.
TEST(HostileInput, ReadTextFileRefusesAFifoWithoutWaiting) {
  TempDir dir("skelray_hostile");
  const std::string fifo = dir.file("in.skel");
  make_fifo(fifo);
  std::atomic<bool> done{false};
  std::thread rescue([&] {
    for (int i = 0; i < 500 && !done; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (done) return;
    const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (fd >= 0) ::close(fd);
  });
  const auto t0 = std::chrono::steady_clock::now();
  std::string text;
  skel::Diagnostics diag;
  const bool read = skel::read_text_file(fifo, text, diag);
  done = true;
  rescue.join();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 4.0)
      << "read_text_file waited on the FIFO";
  EXPECT_TRUE(test_support::single_error_at(read, diag, fifo, 0, 0, {"expected a regular file, found a FIFO"}));
}

TEST(HostileInput, ReadTextFileRefusesADevice) {
  std::string text;
  skel::Diagnostics diag;
  const bool read = skel::read_text_file("/dev/null", text, diag);
  EXPECT_TRUE(test_support::single_error_at(read, diag, "/dev/null", 0, 0,
                                            {"expected a regular file, found a character device"}));
}

// One FIFO per input the program reads: each refused at once with a
// located error, exit 2, and nothing written.
TEST(HostileInput, AFifoAsAnyInputIsRefused) {
  TempDir dir("skelray_hostile");
  const Plate plate = write_plate(dir, "missing.png");
  const std::string skel = test_support::data_file("test.skel");
  const std::string fifo = dir.file("fifo");
  make_fifo(fifo);
  const std::string out = dir.file("out.png");
  struct Case {
    const char* what;
    std::vector<std::string> args;
    std::string prefix;  // the first line of stderr
  };
  const std::string refusal = fifo + ": error: expected a regular file, found a FIFO";
  const std::vector<Case> cases = {
      {".skel", {"render", fifo, "-o", out}, refusal},
      {".anim", {"render", skel, "--anim", fifo, "-o", out}, refusal},
      {".skin", {"render", plate.skel, "--skin", fifo, "-o", out}, refusal},
      {"camera path", {"render", skel, "--camera-path", fifo, "-o", out}, refusal},
      {"--env", {"render", skel, "--env", fifo, "-o", out},
       fifo + ": error: --env: expected a regular file, found a FIFO"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const RunResult r = run_bounded(with_small(c.args), dir);
    EXPECT_EQ(r.exit_code, 2) << (r.exit_code == 124 || r.exit_code == 137 ? "hung on the FIFO\n" : "") << r.err;
    EXPECT_EQ(first_line(r.err), c.prefix) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  const RunResult info = run_bounded({"info", fifo}, dir);
  EXPECT_EQ(info.exit_code, 2) << info.err;
  EXPECT_EQ(first_line(info.err), refusal) << info.err;
}

// The view reads its script before opening a window: no display is needed.
TEST(HostileInput, AFifoAsTheViewScriptIsRefused) {
  TempDir dir("skelray_hostile");
  const std::string fifo = dir.file("script.txt");
  make_fifo(fifo);
  const RunResult r = run_bounded({"view", test_support::data_file("test.skel"), "--script", fifo}, dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(first_line(r.err), fifo + ": error: expected a regular file, found a FIFO") << r.err;
}

// A texture that cannot be used is a located warning (the mesh renders
// untextured), an error with --strict: a FIFO is one, not a hang.
TEST(HostileInput, AFifoAsATextureIsRefused) {
  TempDir dir("skelray_hostile");
  make_fifo(dir.file("tex.png"));
  const Plate plate = write_plate(dir, "tex.png");
  const std::string out = dir.file("out.png");
  const std::string where = plate.skin + kTextureLoc;
  const RunResult r = run_bounded(with_small({"render", plate.skel, "--skin", plate.skin, "-o", out}), dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(first_line(r.err), where + "warning: cannot use texture '" + dir.file("tex.png") +
                                   "': expected a regular file, found a FIFO; the mesh renders untextured")
      << r.err;
  EXPECT_TRUE(fs::exists(out));
  fs::remove(out);
  const RunResult s = run_bounded(with_small({"render", plate.skel, "--skin", plate.skin, "--strict", "-o", out}), dir);
  EXPECT_EQ(s.exit_code, 2) << s.err;
  EXPECT_EQ(first_line(s.err).rfind(where + "error: cannot use texture", 0), 0u) << s.err;
  EXPECT_FALSE(fs::exists(out));
}

// /dev/zero never ends: OpenImageIO's format probing would read it forever.
TEST(HostileInput, DevZeroAsAnImageIsRefused) {
  TempDir dir("skelray_hostile");
  const std::string out = dir.file("out.png");
  const RunResult r =
      run_bounded(with_small({"render", test_support::data_file("test.skel"), "--env", "/dev/zero", "-o", out}), dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(first_line(r.err), "/dev/zero: error: --env: expected a regular file, found a character device")
      << r.err;
  EXPECT_FALSE(fs::exists(out));
  const Plate plate = write_plate(dir, "/dev/zero");
  const RunResult s = run_bounded(with_small({"render", plate.skel, "--skin", plate.skin, "--strict", "-o", out}), dir);
  EXPECT_EQ(s.exit_code, 2) << s.err;
  EXPECT_EQ(first_line(s.err), plate.skin + kTextureLoc +
                                   "error: cannot use texture '/dev/zero': expected a regular file, found a character "
                                   "device; the mesh renders untextured")
      << s.err;
  EXPECT_FALSE(fs::exists(out));
}

// ---- point 11: images under --max-memory ---------------------------------------

// CRC-32 (ISO 3309, reflected polynomial 0xEDB88320), as PNG chunks carry it.
uint32_t crc32(const std::string& bytes) {
  uint32_t c = 0xffffffffu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return c ^ 0xffffffffu;
}

std::string be32(uint32_t v) {
  return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
}

std::string png_chunk(const std::string& type, const std::string& data) {
  return be32(uint32_t(data.size())) + type + data + be32(crc32(type + data));
}

// A 60-byte PNG whose header declares a `side`×`side` 8-bit RGB image; its
// one IDAT holds a single filter byte (a stored deflate block), far short of
// the rows declared: only a reader that decodes would notice.
std::string huge_png(uint32_t side) {
  const std::string ihdr = be32(side) + be32(side) + std::string("\x08\x02\x00\x00\x00", 5);
  // zlib header 78 01, stored final block of 1 byte (LEN 1, NLEN ~1), the
  // byte 0, then Adler-32 of it: a = 1, b = 1.
  const std::string idat("\x78\x01\x01\x01\x00\xfe\xff\x00\x00\x01\x00\x01", 12);
  return std::string("\x89PNG\r\n\x1a\n", 8) + png_chunk("IHDR", ihdr) + png_chunk("IDAT", idat) +
         png_chunk("IEND", "");
}

TEST(HostileInput, TheTestsPngChunksCarryTheRightCrc) {
  // Every PNG ends in the same IEND chunk: 00000000 'IEND' AE426082.
  EXPECT_EQ(png_chunk("IEND", ""), std::string("\0\0\0\0IEND\xae\x42\x60\x82", 12));
  EXPECT_EQ(huge_png(1).size(), 8u + 25u + 24u + 12u);
}

// A 16384×16384 RGB image: 268435456 texels. Decoding takes, per texel, 12
// bytes of floats read, 12 of linear RGB kept and 3 of the file's own
// format: 27 × 268435456 B = 6912 MiB, far over 256 MiB.
constexpr uint32_t kHugeSide = 16384;
constexpr const char* kHugeNeed = "needs about 6912 MiB to decode, more than the memory limit (--max-memory) of 256 MiB";

TEST(HostileInput, AnEnvironmentTooLargeForMaxMemoryIsRefusedBeforeDecoding) {
  TempDir dir("skelray_hostile");
  const std::string env = dir.file("huge.png");
  write_bytes(env, huge_png(kHugeSide));
  const std::string out = dir.file("out.png");
  // 1 GiB of address space: decoding (or just allocating the texels) would fail.
  const RunResult r = run_bounded(
      with_small({"render", test_support::data_file("test.skel"), "--env", env, "--max-memory", "256M", "-o", out}),
      dir, 1024);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(first_line(r.err).rfind(env + ": error: --env: the image is 16384x16384 texels and ", 0), 0u)
      << r.err;
  EXPECT_NE(r.err.find(kHugeNeed), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// An environment map stays through the render with its sampling tables:
// 12 bytes a texel of linear RGB, and (W + 1)·H + H + 1 floats and W·H + H
// guide words (env_sampling.h). A 2048×2048 8-bit grey PNG decodes within
// 80 MiB (17 bytes a texel: 4 of float read, 12 kept, 1 of the file's),
// but keeping it takes 50331648 + 33579012 bytes, over 83886080: refused,
// naming the map.
TEST(HostileInput, AnEnvironmentWhoseSamplingTablesDoNotFitIsRefused) {
  TempDir dir("skelray_hostile");
  const std::string env = dir.file("grey.png");
  {
    const std::vector<unsigned char> grey(size_t(2048) * 2048, 128);
    auto png = OIIO::ImageOutput::create(env);
    ASSERT_TRUE(png);
    ASSERT_TRUE(png->open(env, OIIO::ImageSpec(2048, 2048, 1, OIIO::TypeDesc::UINT8)));
    ASSERT_TRUE(png->write_image(OIIO::TypeDesc::UINT8, grey.data()));
    ASSERT_TRUE(png->close());
  }
  const std::string out = dir.file("out.png");
  const RunResult r =
      run_bounded(with_small({"render", test_support::data_file("test.skel"), "--env", env, "--max-memory", "80M", "-o", out}),
                  dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(first_line(r.err).rfind(env + ": error: --env: an environment map of 2048x2048 texels with its sampling tables", 0),
            0u)
      << r.err;
  EXPECT_NE(r.err.find("more than"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // With room for both it renders.
  const RunResult ok =
      run_bounded(with_small({"render", test_support::data_file("test.skel"), "--env", env, "--max-memory", "96M", "-o", out}),
                  dir);
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

TEST(HostileInput, ASkinTextureTooLargeForMaxMemoryIsRefusedBeforeDecoding) {
  TempDir dir("skelray_hostile");
  write_bytes(dir.file("huge.png"), huge_png(kHugeSide));
  const Plate plate = write_plate(dir, "huge.png");
  const std::string out = dir.file("out.png");
  const std::string where = plate.skin + kTextureLoc;
  const RunResult r = run_bounded(
      with_small({"render", plate.skel, "--skin", plate.skin, "--max-memory", "256M", "-o", out}), dir, 1024);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(first_line(r.err).rfind(where + "warning: cannot use texture", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(kHugeNeed), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(out));
  fs::remove(out);
  const RunResult s = run_bounded(
      with_small({"render", plate.skel, "--skin", plate.skin, "--max-memory", "256M", "--strict", "-o", out}), dir,
      1024);
  EXPECT_EQ(s.exit_code, 2) << s.err;
  EXPECT_NE(s.err.find(kHugeNeed), std::string::npos) << s.err;
  EXPECT_FALSE(fs::exists(out));
}

// ---- point 6: provenance --------------------------------------------------------

// FNV-1a 64, written out here from its definition (offset basis
// 14695981039346656037, prime 1099511628211), as "fnv1a64:" and 16 hex digits.
std::string fnv1a64_text(const std::string& bytes) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char b : bytes) {
    h ^= b;
    h *= 1099511628211ull;
  }
  char hex[32];
  std::snprintf(hex, sizeof hex, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return hex;
}

TEST(HostileInput, TheTestsFnvMatchesThePublishedVectors) {
  // From the FNV reference test suite (Noll): "" and "a".
  EXPECT_EQ(fnv1a64_text(""), "fnv1a64:cbf29ce484222325");
  EXPECT_EQ(fnv1a64_text("a"), "fnv1a64:af63dc4c8601ec8c");
}

// A sequence whose .skel and .skin are replaced (atomically, by rename) as
// soon as its first frame is written: every frame, before and after, was
// rendered from the bytes loaded at the start, and records their hash.
TEST(HostileInput, EveryFrameRecordsTheHashOfTheBytesLoaded) {
  TempDir dir("skelray_hostile");
  const Plate plate = write_plate(dir, "none.png");
  const std::string skel_bytes = test_support::file_bytes(plate.skel);
  const std::string skin_bytes = test_support::file_bytes(plate.skin);
  constexpr int kFrames = 48;
  fs::create_directory(dir.path() / "frames");
  const std::string pattern = dir.file("frames/f.####.exr");
  RunResult r;
  std::thread render([&] {
    r = run_bounded({"render", plate.skel, "--skin", plate.skin, "--turntable", std::to_string(kFrames), "-o", pattern,
                     "--width", "48", "--height", "36", "--spp", "4", "-q"},
                    dir);
  });
  auto frames_written = [&] {
    std::error_code ec;
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir.path() / "frames", ec))
      if (e.path().extension() == ".exr" && e.path().filename().string()[0] != '.') ++n;
    return n;
  };
  const auto t0 = std::chrono::steady_clock::now();
  while (frames_written() == 0 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(kTimeoutSeconds))
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  // The replacements differ in bytes (a blank line more), not in meaning.
  write_bytes(dir.file("new.skel"), skel_bytes + "\n");
  write_bytes(dir.file("new.skin"), skin_bytes + "\n");
  fs::rename(dir.file("new.skel"), plate.skel);
  fs::rename(dir.file("new.skin"), plate.skin);
  const int before_swap = frames_written();
  render.join();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(frames_written(), kFrames);
  if (before_swap >= kFrames) GTEST_SKIP() << "the whole sequence was written before the files were replaced";
  const std::string want_skel = fnv1a64_text(skel_bytes), want_skin = fnv1a64_text(skin_bytes);
  ASSERT_NE(want_skel, fnv1a64_text(skel_bytes + "\n"));
  std::string first_frame_hash;
  for (int f = 0; f < kFrames; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "frames/f.%04d.exr", f);
    auto in = OIIO::ImageInput::open(dir.file(name));
    ASSERT_TRUE(in) << name;
    const std::string input_hash = in->spec().get_string_attribute("skelray/inputHash");
    EXPECT_EQ(input_hash, want_skel) << name;
    EXPECT_EQ(in->spec().get_string_attribute("skelray/skinHash"), want_skin) << name;
    // Whatever the hash function: one sequence, one input.
    if (f == 0) first_frame_hash = input_hash;
    EXPECT_EQ(input_hash, first_frame_hash) << name << " (the files were replaced after frame " << before_swap << ")";
  }
}

}  // namespace
