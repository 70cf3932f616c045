// Tests that no write loses data: every write checked (full disks, file size
// limits), temporary files created exclusively under names nobody can plant
// and removed when a write or its rename fails (a contact sheet's included),
// resumed sequences that render broken frames again, frames claimed by one
// process at a time, and outputs refused where they would replace an input
// or another output.
#include "tracer/output/atomic_file.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <utime.h>

#include <algorithm>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "tests/test_support.h"
#include "tracer/cli/commands.h"
#include "tracer/sequence/frame_pattern.h"
#include "tracer/output/image_output.h"
#include "tracer/view/viewer.h"

namespace {

namespace fs = std::filesystem;
using test_support::file_bytes;
using test_support::quote;
using test_support::RunResult;
using test_support::run_skelray;
using test_support::SmallDisk;
using test_support::TempDir;
using test_support::write_bytes;
using tracer::kExitBadInput;
using tracer::kExitFailure;

const std::string kSkel = test_support::data_file("test.skel");

std::vector<std::string> render_args(const std::string& out, int w, int h, std::vector<std::string> more = {}) {
  std::vector<std::string> a = {"render", kSkel, "-o", out, "--width", std::to_string(w), "--height", std::to_string(h),
                                "--spp", "1", "-q"};
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

// Runs skelray with `args` but for -q, so that warnings and the summary show.
RunResult run_verbose(std::vector<std::string> args, const TempDir& logs) {
  args.erase(std::remove(args.begin(), args.end(), std::string("-q")), args.end());
  return run_skelray(args, logs);
}

// Whether the image at `path` reads back whole, as a user's tool would read it.
bool reads_whole(const std::string& path) { return test_support::read_image(path).ok; }

// The number in "N frames rendered" of a sequence's summary, or -1.
int frames_rendered(const std::string& err) {
  std::smatch m;
  return std::regex_search(err, m, std::regex("(\\d+) frames rendered")) ? std::stoi(m[1]) : -1;
}

// A child process that holds a write lock on `path` until killed; its pid.
pid_t hold_lock_in_child(const std::string& path) {
  int ready[2];
  if (::pipe(ready) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT, 0666);
    struct flock lk {};
    lk.l_type = F_WRLCK;
    lk.l_whence = SEEK_SET;
    const char ok = (fd >= 0 && ::fcntl(fd, F_SETLK, &lk) == 0) ? 'y' : 'n';
    (void)!::write(ready[1], &ok, 1);
    for (;;) ::pause();
  }
  char ok = 0;
  (void)!::read(ready[0], &ok, 1);
  ::close(ready[0]);
  ::close(ready[1]);
  return ok == 'y' ? pid : -1;
}

void kill_child(pid_t pid) {
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
}

void set_mtime(const std::string& path, time_t t) {
  struct utimbuf times {t, t};
  ::utime(path.c_str(), &times);
}

// ---------------------------------------------------------------------------
// The atomic writer and the frame claim on their own.

TEST(AtomicFile, NothingAppearsAtTheTargetUntilCommitThenTheWholeFile) {
  TempDir dir("hostile_out_");
  const std::string target = dir.file("a.bin");
  write_bytes(target, "old");
  {
    tracer::AtomicFile f(target);
    ASSERT_TRUE(f.ok()) << f.error();
    ASSERT_TRUE(f.write_at("new bytes", 9, 0));
    EXPECT_EQ(file_bytes(target), "old") << "the target changed before the commit";
    EXPECT_EQ(f.commit(), "");
  }
  EXPECT_EQ(file_bytes(target), "new bytes");
  EXPECT_EQ(dir.entries(), std::set<std::string>{"a.bin"});
}

TEST(AtomicFile, AnUncommittedFileLeavesNothingBehind) {
  TempDir dir("hostile_out_");
  const std::string target = dir.file("b.bin");
  {
    tracer::AtomicFile f(target);
    ASSERT_TRUE(f.ok()) << f.error();
    f.write_at("abandoned", 9, 0);
  }
  EXPECT_TRUE(dir.entries().empty());
}

// A folder at the target makes the last step, the rename, fail (for root
// too, who passes every permission check): commit says why, and has
// already removed the temporary file it named for the rename.
TEST(AtomicFile, ACommitWhoseRenameFailsHasRemovedItsTemporaryFile) {
  TempDir dir("hostile_out_");
  const std::string target = dir.file("c.bin");
  tracer::AtomicFile f(target);
  ASSERT_TRUE(f.ok()) << f.error();
  ASSERT_TRUE(f.write_at("lost", 4, 0));
  fs::create_directory(target);
  write_bytes(dir.file("c.bin/kept"), "kept");
  EXPECT_EQ(f.commit(), "cannot rename the finished file to '" + target + "': Is a directory");
  EXPECT_FALSE(f.ok());
  EXPECT_EQ(dir.entries(), std::set<std::string>{"c.bin"}) << "while the writer still exists";
  EXPECT_EQ(file_bytes(dir.file("c.bin/kept")), "kept");
}

// Under a file size limit every format's writer fails part-way; the old
// file must stay byte for byte and nothing else be left, in-process (the
// limit is set in a child, which ignores SIGXFSZ as the program does).
TEST(AtomicFile, EveryImageFormatFailsCleanlyUnderAFileSizeLimit) {
  for (const char* name : {"big.png", "big.jpg", "big.tif", "big.exr", "big.hdr"}) {
    TempDir dir("hostile_out_");
    const std::string path = dir.file(name);
    write_bytes(path, "precious");
    const pid_t pid = ::fork();
    if (pid == 0) {
      std::signal(SIGXFSZ, SIG_IGN);
      struct rlimit lim {4096, 4096};
      ::setrlimit(RLIMIT_FSIZE, &lim);
      tracer::Film film;
      film.width = film.height = 512;
      film.rgba.resize(512 * 512);
      for (size_t i = 0; i < film.rgba.size(); ++i)
        film.rgba[i] = glm::vec4(float(i % 7) / 7.0f, float(i % 13) / 13.0f, float(i % 31) / 31.0f, 1.0f);
      const std::string err = tracer::write_image(film, path, false);
      // 0: refused with a reason naming the file; 1: reported success; 2: a reason without the file.
      ::_exit(err.empty() ? 1 : err.find(name) == std::string::npos ? 2 : 0);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status)) << name;
    EXPECT_EQ(WEXITSTATUS(status), 0) << name << ": 1 = a failed write reported success, 2 = its reason names no file";
    EXPECT_EQ(file_bytes(path), "precious") << name;
    EXPECT_EQ(dir.entries(), std::set<std::string>{name}) << "temporary file left by " << name;
  }
}

TEST(FrameClaim, AClaimHeldByALiveProcessIsRefusedAndAKilledOnesIsNot) {
  TempDir dir("hostile_out_");
  const std::string frame = dir.file("f.0001.png");
  // The child claims the frame through the same class, then waits.
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    tracer::FrameClaim c;
    std::string why;
    const char ok = c.claim(frame, why) == tracer::FrameClaim::Result::kClaimed ? 'y' : 'n';
    (void)!::write(ready[1], &ok, 1);
    for (;;) ::pause();
  }
  char ok = 0;
  ASSERT_EQ(::read(ready[0], &ok, 1), 1);
  ASSERT_EQ(ok, 'y');
  tracer::FrameClaim mine;
  std::string why;
  EXPECT_EQ(mine.claim(frame, why), tracer::FrameClaim::Result::kHeldElsewhere);
  // Another frame of the same folder is free.
  tracer::FrameClaim other;
  EXPECT_EQ(other.claim(dir.file("f.0002.png"), why), tracer::FrameClaim::Result::kClaimed) << why;
  other.release();
  kill_child(pid);  // SIGKILL: no clean-up ran
  EXPECT_EQ(mine.claim(frame, why), tracer::FrameClaim::Result::kClaimed) << why;
  mine.release();
  EXPECT_TRUE(dir.entries().empty()) << "a released claim left its file";
  ::close(ready[0]);
  ::close(ready[1]);
}

TEST(RemoveStaleTemporaries, RemovesOnlyOldFilesOfItsPatternWhoseWriterIsGone) {
  TempDir dir("hostile_out_");
  const time_t now = ::time(nullptr), hour_ago = now - 3600;
  const std::string dead = dir.file(".skelray-0123456789abcdef.tmp");
  const std::string live = dir.file(".skelray-fedcba9876543210.tmp");
  const std::string fresh = dir.file(".skelray-00000000000000aa.tmp");
  const std::string other = dir.file(".skelray-notours.tmp");
  const std::string frame = dir.file("f.0001.png");
  for (const std::string& p : {dead, live, fresh, other, frame}) write_bytes(p, "x");
  const pid_t holder = hold_lock_in_child(live);
  ASSERT_GT(holder, 0);
  for (const std::string& p : {dead, live, other, frame}) set_mtime(p, hour_ago);
  EXPECT_EQ(tracer::remove_stale_temporaries(dir.path().string(), now - 60), 1);
  kill_child(holder);
  EXPECT_EQ(dir.entries(), (std::set<std::string>{".skelray-fedcba9876543210.tmp", ".skelray-00000000000000aa.tmp",
                                                  ".skelray-notours.tmp", "f.0001.png"}));
}

// ---------------------------------------------------------------------------
// The program.

TEST(FullDisk, EveryFormatKeepsTheOldFileAndSaysWhy) {
  for (const char* name : {"out.png", "out.jpg", "out.tif", "out.exr", "out.hdr"}) {
    TempDir dir("hostile_out_"), logs("hostile_logs_");
    SmallDisk disk(dir.path().string(), 256 << 10);
    if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root): " << std::strerror(errno);
    const std::string out = dir.file(name);
    write_bytes(out, "an older image");
    const RunResult r = run_skelray(render_args(out, 1920, 1080), logs);
    EXPECT_EQ(r.exit_code, kExitFailure) << name << ": " << r.err;
    // The system's reason, or for TIFF (written by libtiff, which keeps
    // errno to itself) libtiff's, on one line.
    const std::string expected = std::string(name) == "out.tif" ? "skelray render: error: cannot write '" + out + "': TIFFWriteScanline failed"
                                                             : "skelray render: error: cannot write '" + out + "': No space left on device\n";
    EXPECT_EQ(r.err.substr(0, expected.size()), expected) << name;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << name << ": " << r.err;
    EXPECT_EQ(file_bytes(out), "an older image") << name;
    EXPECT_EQ(dir.entries(), std::set<std::string>{name}) << name;
  }
}

TEST(FileSizeLimit, PngAndJpegFailuresKeepTheOldFileAndLeaveNoTemporary) {
  for (const char* name : {"out.png", "out.jpg"}) {
    TempDir dir("hostile_out_"), logs("hostile_logs_");
    const std::string out = dir.file(name);
    write_bytes(out, "an older image");
    // 100 blocks (dash counts 512 bytes): far less than a 1920x1080 image.
    std::string cmd = "ulimit -f 100; exec " + quote(SKELRAY_BINARY);
    for (const std::string& a : render_args(out, 1920, 1080)) cmd += " " + quote(a);
    cmd += " 2> " + quote(logs.file("err"));
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << name << ": killed by signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), kExitFailure) << name;
    EXPECT_EQ(file_bytes(logs.file("err")), "skelray render: error: cannot write '" + out + "': File too large\n") << name;
    EXPECT_EQ(file_bytes(out), "an older image") << name;
    EXPECT_EQ(dir.entries(), std::set<std::string>{name}) << name;
  }
}

// A turntable onto a disk that fills after a few frames stops there with an
// error; every frame it leaves reads whole, and once there is room a rerun
// renders exactly the missing frames.
TEST(FullDisk, ASequenceStopsAtTheFrameThatDoesNotFitAndAResumeCompletesIt) {
  TempDir dir("hostile_out_"), logs("hostile_logs_"), probe("hostile_probe_");
  // One frame's size, measured off the disk.
  ASSERT_EQ(run_skelray(render_args(probe.file("one.png"), 320, 180), logs).exit_code, 0);
  const size_t frame_bytes = fs::file_size(probe.file("one.png"));
  SmallDisk disk(dir.path().string(), 1 << 20);
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  // Room for about two and a half frames (tmpfs counts whole 4 KiB pages).
  const size_t room = ((frame_bytes + 4095) / 4096 * 4096) * 5 / 2;
  const std::string filler = dir.file("filler");
  write_bytes(filler, std::string((1 << 20) - room, 'f'));
  const std::string pattern = dir.file("t.####.png");
  const RunResult first = run_skelray(render_args(pattern, 320, 180, {"--turntable", "6"}), logs);
  EXPECT_EQ(first.exit_code, kExitFailure) << first.err;
  EXPECT_NE(first.err.find("No space left on device"), std::string::npos) << first.err;
  int present = 0;
  for (int i = 0; i < 6; ++i) {
    const std::string f = tracer::frame_path(pattern, i);
    if (!fs::exists(f)) continue;
    ++present;
    EXPECT_TRUE(reads_whole(f)) << f << " was left truncated";
  }
  EXPECT_GE(present, 1);
  EXPECT_LT(present, 6);
  fs::remove(filler);
  const RunResult second = run_skelray(render_args(pattern, 320, 180, {"--turntable", "6"}), logs);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  for (int i = 0; i < 6; ++i) EXPECT_TRUE(reads_whole(tracer::frame_path(pattern, i))) << i;
  EXPECT_EQ(dir.entries().size(), 6u);
}

// EXR frames are checked from their chunk table (no pixel decoded): a file
// cut short anywhere, even by a few bytes, or whose table lost an entry,
// is rendered again; a whole one is kept.
TEST(Resume, CutShortExrFramesAreRenderedAgain) {
  TempDir dir("hostile_out_"), logs("hostile_logs_");
  const std::string pattern = dir.file("t.####.exr");
  const auto args = render_args(pattern, 64, 40, {"--turntable", "3"});
  ASSERT_EQ(run_skelray(args, logs).exit_code, 0);
  const std::string f0 = tracer::frame_path(pattern, 0), f1 = tracer::frame_path(pattern, 1),
                    f2 = tracer::frame_path(pattern, 2);
  const std::string good0 = file_bytes(f0), good1 = file_bytes(f1);
  ASSERT_GT(good0.size(), 100u);
  const auto pixels0 = test_support::read_image(f0).pixels, pixels1 = test_support::read_image(f1).pixels;
  const auto before2 = fs::last_write_time(f2);
  write_bytes(f0, good0.substr(0, good0.size() - 3));
  write_bytes(f1, good1.substr(0, good1.size() * 2 / 3));
  const RunResult r = run_verbose(args, logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: frame 0 exists but does not read whole"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("warning: frame 1 exists but does not read whole"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("frame 2 exists, skipped"), std::string::npos) << r.err;
  // The same pixels again (the header's renderTime differs), and the whole
  // frame untouched.
  EXPECT_EQ(test_support::read_image(f0).pixels, pixels0);
  EXPECT_EQ(test_support::read_image(f1).pixels, pixels1);
  EXPECT_EQ(fs::last_write_time(f2), before2);
}

TEST(Resume, TruncatedEmptyAndForeignFramesAreRenderedAgain) {
  TempDir dir("hostile_out_"), logs("hostile_logs_");
  const std::string pattern = dir.file("t.####.png");
  const auto args = render_args(pattern, 96, 54, {"--turntable", "4"});
  ASSERT_EQ(run_skelray(args, logs).exit_code, 0);
  const std::string f1 = tracer::frame_path(pattern, 1), f2 = tracer::frame_path(pattern, 2),
                    f3 = tracer::frame_path(pattern, 3);
  const std::string good1 = file_bytes(f1);
  write_bytes(f1, good1.substr(0, good1.size() / 2));  // cut off mid-way, as a full disk did
  write_bytes(f2, "");                                  // an empty placeholder
  write_bytes(f3, "not an image at all\n");
  const std::string f0_before = file_bytes(tracer::frame_path(pattern, 0));
  const RunResult r = run_verbose(args, logs);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int n : {1, 2, 3})
    EXPECT_NE(r.err.find("warning: frame " + std::to_string(n) + " exists but does not read whole"), std::string::npos)
        << n << "\n" << r.err;
  EXPECT_EQ(frames_rendered(r.err), 3) << r.err;
  // The same inputs give the same pixels: the re-rendered frame is the lost one.
  EXPECT_EQ(file_bytes(f1), good1);
  EXPECT_EQ(file_bytes(tracer::frame_path(pattern, 0)), f0_before) << "a whole frame was rendered again";
  EXPECT_TRUE(reads_whole(f2));
  EXPECT_TRUE(reads_whole(f3));
}

// The old temporary name was ".NAME.tmpPID.EXT", opened by following links:
// a shell that plants a link there and then becomes skelray (exec keeps the
// PID) made the render write into any file. Now the write goes elsewhere.
TEST(TemporaryFile, ALinkPlantedAtThePredictableNameIsNotFollowed) {
  TempDir dir("hostile_out_"), logs("hostile_logs_");
  const std::string victim = dir.file("victim.txt"), out = dir.file("out.png");
  write_bytes(victim, "not yours\n");
  std::string cmd = "cd " + quote(dir.path().string()) + " && ln -s victim.txt .out.png.tmp$$.png && exec " +
                    quote(SKELRAY_BINARY);
  for (const std::string& a : render_args(out, 64, 36)) cmd += " " + quote(a);
  cmd += " 2> " + quote(logs.file("err"));
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << file_bytes(logs.file("err"));
  EXPECT_EQ(file_bytes(victim), "not yours\n");
  EXPECT_TRUE(reads_whole(out));
}

// NAME_MAX is 255: the temporary name must not grow with the output's.
TEST(TemporaryFile, AnOutputNamedWithTwoHundredAndFiftyCharactersIsWritten) {
  TempDir dir("hostile_out_"), logs("hostile_logs_");
  const std::string name = std::string(246, 'a') + ".png";
  const RunResult r = run_skelray(render_args(dir.file(name), 64, 36), logs);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(reads_whole(dir.file(name)));
  // And a sequence of such names, whose frames are claimed.
  const std::string pattern = std::string(240, 'b') + ".####.png";
  const RunResult s = run_skelray(render_args(dir.file(pattern), 32, 18, {"--turntable", "2"}), logs);
  EXPECT_EQ(s.exit_code, 0) << s.err;
  EXPECT_TRUE(reads_whole(dir.file(std::string(240, 'b') + ".0001.png")));
}

TEST(ContactSheet, NamedLikeOneOfTheFramesIsRefusedBeforeRendering) {
  TempDir dir("hostile_out_"), logs("hostile_logs_");
  fs::create_directories(dir.path() / "sub");
  for (const std::string& sheet : {dir.file("f.0001.png"), dir.file("sub/../f.0002.png")}) {
    const RunResult r =
        run_skelray(render_args(dir.file("f.####.png"), 32, 18, {"--turntable", "3", "--contact-sheet", sheet}), logs);
    EXPECT_EQ(r.exit_code, kExitBadInput) << sheet << ": " << r.err;
    EXPECT_NE(r.err.find("--contact-sheet '" + sheet + "' is frame "), std::string::npos) << r.err;
    EXPECT_EQ(dir.entries(), std::set<std::string>{"sub"}) << "something was written for " << sheet;
  }
}

// A contact sheet whose rename fails (a folder where it goes, found only
// once the frames are rendered): an error, the frames and the folder kept,
// and no temporary file left beside them.
TEST(ContactSheet, ARenameThatFailsLeavesTheFramesAndNoTemporaryFile) {
  TempDir dir("hostile_out_"), logs("hostile_logs_");
  const std::string sheet = dir.file("sheet.png");
  fs::create_directory(sheet);
  write_bytes(dir.file("sheet.png/kept"), "kept");
  const RunResult r = run_skelray(
      render_args(dir.file("f.####.png"), 32, 18, {"--turntable", "2", "--contact-sheet", sheet}), logs);
  EXPECT_EQ(r.exit_code, kExitFailure) << r.err;
  EXPECT_EQ(r.err, "skelray render: error: cannot rename the finished file to '" + sheet + "': Is a directory\n");
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"f.0000.png", "f.0001.png", "sheet.png"}));
  EXPECT_EQ(file_bytes(dir.file("sheet.png/kept")), "kept");
  EXPECT_TRUE(reads_whole(dir.file("f.0001.png")));
}

TEST(Outputs, AnOutputThatWouldReplaceAnInputIsRefused) {
  TempDir dir("hostile_out_"), logs("hostile_logs_");
  const std::string env = dir.file("sky.hdr");
  tracer::Film sky;
  sky.width = 8;
  sky.height = 4;
  sky.rgba.resize(32);
  for (glm::vec4& p : sky.rgba) p = glm::vec4(0.5f, 0.6f, 0.9f, 1.0f);
  ASSERT_EQ(tracer::write_image(sky, env, false), "");
  const std::string env_bytes = file_bytes(env);
  const RunResult r = run_skelray(render_args(env, 32, 18, {"--env", env}), logs);
  EXPECT_EQ(r.exit_code, kExitBadInput) << r.err;
  EXPECT_NE(r.err.find("is --env"), std::string::npos) << r.err;
  EXPECT_EQ(file_bytes(env), env_bytes);
  // The contact sheet onto the input, through another spelling of the folder.
  const std::string png_env = dir.file("sky.png");
  ASSERT_EQ(tracer::write_image(sky, png_env, false), "");
  const std::string png_bytes = file_bytes(png_env);
  const RunResult c = run_skelray(
      render_args(dir.file("t.####.exr"), 32, 18, {"--turntable", "2", "--env", png_env, "--contact-sheet",
                                                   (dir.path() / "." / "sky.png").string()}),
      logs);
  EXPECT_EQ(c.exit_code, kExitBadInput) << c.err;
  EXPECT_EQ(file_bytes(png_env), png_bytes);
  EXPECT_EQ(dir.entries(), (std::set<std::string>{"sky.hdr", "sky.png"}));
}

// Two renders of one sequence into one folder, started together: the claims
// make them share the frames, so each frame is rendered once.
TEST(Claims, TwoRendersIntoOneFolderRenderEachFrameOnce) {
  TempDir dir("hostile_out_"), logs("hostile_logs_");
  const std::string pattern = dir.file("t.####.png");
  std::string one = quote(SKELRAY_BINARY);
  for (const std::string& a : {std::string("render"), kSkel, std::string("-o"), pattern, std::string("--turntable"),
                               std::string("8"), std::string("--width"), std::string("320"), std::string("--height"),
                               std::string("180"), std::string("--spp"), std::string("32")})
    one += " " + quote(a);
  const std::string cmd = one + " 2> " + quote(logs.file("a")) + " & " + one + " 2> " + quote(logs.file("b")) +
                          " & wait";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string a = file_bytes(logs.file("a")), b = file_bytes(logs.file("b"));
  EXPECT_EQ(frames_rendered(a) + frames_rendered(b), 8) << a << "\n" << b;
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(reads_whole(tracer::frame_path(pattern, i))) << i;
  EXPECT_EQ(dir.entries().size(), 8u) << "claim or temporary files left";
}

// Ctrl-C while the contact sheet is being made stops it (exit 130) and
// writes no sheet; it used to be ignored until the sheet was done.
TEST(ContactSheet, SigintWhileItIsMadeStopsWithoutWritingIt) {
  TempDir dir("hostile_out_"), logs("hostile_logs_");
  const std::string pattern = dir.file("f.####.png"), sheet = dir.file("sheet.png");
  // 160 frames that exist and read whole (copies of one), so the run goes
  // straight to the sheet, which reads and scales all of them.
  const std::string one = dir.file("one.png");
  ASSERT_EQ(run_skelray(render_args(one, 1920, 1080), logs).exit_code, 0);
  for (int i = 0; i < 160; ++i) fs::copy_file(one, tracer::frame_path(pattern, i));
  fs::remove(one);
  std::vector<std::string> args = {SKELRAY_BINARY};
  for (const std::string& a : render_args(pattern, 1920, 1080, {"--turntable", "160", "--contact-sheet", sheet}))
    args.push_back(a);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int err = ::open(logs.file("err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(err, 2);
    ::execv(argv[0], argv.data());
    ::_exit(121);
  }
  // Wait until the program catches SIGINT (its handler is set before the
  // first frame), then a little into the sheet.
  const auto t0 = std::chrono::steady_clock::now();
  auto catches = [&] {
    const std::string status = file_bytes("/proc/" + std::to_string(pid) + "/status");
    const size_t at = status.find("SigCgt:");
    return at != std::string::npos && (std::stoull(status.substr(at + 7, 20), nullptr, 16) >> (SIGINT - 1)) & 1u;
  };
  while (!catches() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130) << file_bytes(logs.file("err"));
  EXPECT_FALSE(fs::exists(sheet));
  for (const std::string& n : dir.entries()) EXPECT_NE(n[0], '.') << "temporary file left: " << n;
}

// A view that is saved is one still: `save sv.####` wrote sv.0000.* while
// saying it saved sv.####.png. A frame pattern is a located script error.
TEST(ViewScript, SaveOrScreenshotWithAFramePatternIsALocatedError) {
  for (const auto& [text, column] : std::vector<std::pair<std::string, int>>{
           {"save sv.####\n", 6}, {"orbit 10 0\n  screenshot shot.%04d.png\n", 14}}) {
    skel::Diagnostics diag;
    EXPECT_FALSE(tracer::parse_view_script(text, "s.txt", diag)) << text;
    ASSERT_EQ(diag.errors.size(), 1u) << text;
    const int line = text.rfind("save", 0) == 0 ? 1 : 2;
    EXPECT_EQ(diag.errors[0].loc.line, line) << text;
    EXPECT_EQ(diag.errors[0].loc.column, column) << text;
    EXPECT_NE(diag.errors[0].message.find("without a frame pattern"), std::string::npos) << text;
  }
}

}  // namespace
