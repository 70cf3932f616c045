// Tests of `skelray submit`: the chunks and sbatch scripts in process (run
// through /bin/sh, never compared with earlier output), the refusals, and
// sequences rendered on a real single-node Slurm (scripts/slurm_cluster.sh,
// started by the slurm_cluster CTest fixture) compared bit for bit with a
// local render. The Slurm tests skip only where Slurm is not installed
// (the fixture says so in DIR/unavailable), and fail instead under
// SKELRAY_REQUIRE_SLURM=1, as in CI.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <sys/stat.h>

#include "tests/test_support.h"
#include "tracer/output/atomic_file.h"
#include "tracer/sequence/farm.h"
#include "tracer/sequence/frame_pattern.h"
#include "tracer/sequence/sequence.h"

namespace {

namespace fs = std::filesystem;

using test_support::file_bytes;
using test_support::quote;
using test_support::read_image;
using test_support::run_program;
using test_support::run_skelray;
using test_support::RunResult;
using test_support::write_bytes;

const std::string kTestSkel = std::string(SKELRAY_DATA_DIR) + "/test.skel";

struct TempDir : test_support::TempDir {
  TempDir() : test_support::TempDir("skelray_farm_test_") {}
};

// What /bin/sh prints for `script` (stdout), run with `env` before it.
std::string run_shell(const std::string& script, const TempDir& dir, const std::string& env = "") {
  const std::string path = dir.file("script.sh");
  write_bytes(path, script);
  const RunResult r = run_program("/bin/sh", {"-c", env + " /bin/sh " + quote(path)}, dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.out;
}

// A stand-in for skelray that prints each argument it gets on a line of its own.
std::string argument_printer(const TempDir& dir) {
  const std::string path = dir.file("print-args");
  write_bytes(path, "#!/bin/sh\nfor a in \"$@\"; do printf '%s\\n' \"$a\"; done\n");
  ::chmod(path.c_str(), 0755);
  return path;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// Whether `text` holds `line` as a whole line.
bool has_line(const std::string& text, const std::string& line) {
  const std::vector<std::string> lines = lines_of(text);
  return std::find(lines.begin(), lines.end(), line) != lines.end();
}

// ---- chunks ------------------------------------------------------------------

TEST(FarmChunks, TasksAreTheCeilingOfFramesOverFramesPerTask) {
  EXPECT_EQ(tracer::farm_task_count(12, 3), 4);
  EXPECT_EQ(tracer::farm_task_count(12, 5), 3);   // 5 + 5 + 2
  EXPECT_EQ(tracer::farm_task_count(12, 12), 1);
  EXPECT_EQ(tracer::farm_task_count(12, 100), 1);
  EXPECT_EQ(tracer::farm_task_count(11, 10), 2);
  EXPECT_EQ(tracer::farm_task_count(1, 1), 1);
  EXPECT_EQ(tracer::farm_task_count(2147483647, 1), 2147483647);  // no overflow in the sum
}

TEST(FarmChunks, EveryTaskGetsFramesAndNoneMoreThanAsked) {
  // Task K renders render's --chunk K/N of the frames: together all of
  // them, in order, none empty, none larger than the frames per task.
  for (int frames = 1; frames <= 60; ++frames) {
    std::vector<tracer::FrameSpec> all;
    for (int i = 0; i < frames; ++i) all.push_back({i, 1001 + i});
    for (int per_task = 1; per_task <= frames + 1; ++per_task) {
      const int n = tracer::farm_task_count(frames, per_task);
      int next = 0;
      for (int k = 1; k <= n; ++k) {
        const std::vector<tracer::FrameSpec> chunk = tracer::chunk_of(all, k, n);
        ASSERT_FALSE(chunk.empty()) << frames << " " << per_task << " " << k;
        ASSERT_LE(int(chunk.size()), per_task) << frames << " " << per_task << " " << k;
        for (const tracer::FrameSpec& f : chunk) ASSERT_EQ(f.index, next++);
      }
      ASSERT_EQ(next, frames);
    }
  }
}

// ---- scripts -----------------------------------------------------------------

TEST(FarmScripts, QuotedWordsReachTheProgramUnchanged) {
  TempDir dir;
  const std::vector<std::string> words = {"plain", "with space", "it's", "$HOME", "`date`", "a\"b", "back\\slash",
                                          "new\nline", "", "*", "-o", "x;y", "%a", "#comment", "~", "a#b"};
  std::string script = "exec " + argument_printer(dir);
  for (const std::string& w : words) script += " " + tracer::shell_quote(w);
  std::string expected;
  for (const std::string& w : words) expected += w + "\n";
  EXPECT_EQ(run_shell(script + "\n", dir), expected);
  EXPECT_EQ(tracer::shell_quote("turn/h.####.png"), "turn/h.####.png");  // safe words stay readable
}

tracer::FarmJob sample_job(const TempDir& dir) {
  tracer::FarmJob job;
  job.binary = argument_printer(dir);
  job.workdir = dir.path().string();
  job.render_args = {"render", "my skel.skel", "--turntable", "12", "-o", "turn/h.####.png"};
  job.folder = dir.file("out dir/.skelray-farm/h-0001");
  job.name = "h";
  job.frames = 12;
  job.tasks = 4;
  return job;
}

TEST(FarmScripts, TheArrayRunsOneChunkPerTaskAndIsRequeued) {
  TempDir dir;
  tracer::FarmJob job = sample_job(dir);
  job.partition = "render";
  job.time = "2:00:00";
  job.cpus_per_task = 8;
  const std::string script = tracer::farm_array_script(job);
  const std::vector<std::string> lines = lines_of(script);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.front(), "#!/bin/sh");
  EXPECT_TRUE(has_line(script, "#SBATCH --array=1-4")) << script;
  EXPECT_TRUE(has_line(script, "#SBATCH --requeue")) << script;
  EXPECT_TRUE(has_line(script, "#SBATCH --job-name=h")) << script;
  EXPECT_TRUE(has_line(script, "#SBATCH --partition=render")) << script;
  EXPECT_TRUE(has_line(script, "#SBATCH --time=2:00:00")) << script;
  EXPECT_TRUE(has_line(script, "#SBATCH --cpus-per-task=8")) << script;
  EXPECT_TRUE(has_line(script, "#SBATCH --chdir=" + tracer::shell_quote(job.workdir))) << script;
  EXPECT_TRUE(has_line(script, "#SBATCH --output=" + tracer::shell_quote(job.folder + "/task-%a.log"))) << script;
  // sbatch reads #SBATCH lines only before the first command.
  bool command_seen = false;
  for (const std::string& l : lines) {
    if (l.rfind("#SBATCH", 0) == 0) EXPECT_FALSE(command_seen) << l;
    else if (!l.empty() && l[0] != '#') command_seen = true;
  }
  // What task 3 runs, as the shell hands it over.
  const std::string args = run_shell(script, dir, "SLURM_ARRAY_TASK_ID=3 SLURM_ARRAY_JOB_ID=41");
  EXPECT_EQ(args, "render\nmy skel.skel\n--turntable\n12\n-o\nturn/h.####.png\n--chunk\n3/4\n--progress-format\njson\n");
}

TEST(FarmScripts, TheAssemblyWaitsForTheWholeArrayAndChecksEveryFrame) {
  TempDir dir;
  const tracer::FarmJob job = sample_job(dir);
  const std::string script = tracer::farm_assembly_script(job, "41");
  EXPECT_TRUE(has_line(script, "#SBATCH --dependency=afterok:41")) << script;
  EXPECT_TRUE(has_line(script, "#SBATCH --kill-on-invalid-dep=yes")) << script;
  EXPECT_TRUE(has_line(script, "#SBATCH --job-name=h-assemble")) << script;
  EXPECT_TRUE(has_line(script, "#SBATCH --output=" + tracer::shell_quote(job.folder + "/assemble.log"))) << script;
  EXPECT_EQ(script.find("--array"), std::string::npos);
  EXPECT_EQ(run_shell(script, dir), "render\nmy skel.skel\n--turntable\n12\n-o\nturn/h.####.png\n--assemble\n");
}

TEST(FarmScripts, APercentInTheFolderIsNoLogPattern) {
  TempDir dir;
  tracer::FarmJob job = sample_job(dir);
  job.folder = "/shots/100%/.skelray-farm/h-0001";
  EXPECT_TRUE(has_line(tracer::farm_array_script(job), "#SBATCH --output=/shots/100%%/.skelray-farm/h-0001/task-%a.log"));
  EXPECT_TRUE(has_line(tracer::farm_assembly_script(job, "7"), "#SBATCH --output=/shots/100%%/.skelray-farm/h-0001/assemble.log"));
  EXPECT_NE(tracer::check_farm_path("the output folder", "/shots/a\\b"), "");
  EXPECT_NE(tracer::check_farm_path("the output folder", "/shots/a\nb"), "");
  EXPECT_EQ(tracer::check_farm_path("the output folder", "/shots/it's here"), "");
}

TEST(FarmScripts, TimeLimitsAreSlurmsSyntax) {
  for (const char* ok : {"30", "30:00", "1:00:00", "2-12", "2-12:30", "2-12:30:00", "UNLIMITED", "INFINITE"})
    EXPECT_EQ(tracer::check_slurm_time(ok), "") << ok;
  for (const char* bad : {"", "1h", "1:2:3:4", "-5", "1-", "a", "1:", "1 2", "12\n#SBATCH --x"})
    EXPECT_NE(tracer::check_slurm_time(bad), "") << bad;
  EXPECT_EQ(tracer::check_slurm_word("--partition", "gpu-a100_x"), "");
  EXPECT_NE(tracer::check_slurm_word("--partition", "a b"), "");
  EXPECT_NE(tracer::check_slurm_word("--partition", "a\n#SBATCH --x"), "");
}

// ---- what Slurm answers -------------------------------------------------------

TEST(FarmSlurmText, SbatchParsableGivesTheJobId) {
  EXPECT_EQ(tracer::parse_sbatch_job_id("1234\n"), "1234");
  EXPECT_EQ(tracer::parse_sbatch_job_id("1234;farm\n"), "1234");  // on a multi-cluster setup
  EXPECT_EQ(tracer::parse_sbatch_job_id("sbatch: error: invalid partition specified: x\n"), "");
  EXPECT_EQ(tracer::parse_sbatch_job_id(""), "");
}

TEST(FarmSlurmText, ScontrolRecordsGiveStateTaskAndReason) {
  // `scontrol show job -o` of an array with one task done, one failed and two pending, then an assembly.
  const std::string text =
      "JobId=42 ArrayJobId=41 ArrayTaskId=1 JobName=h UserId=root(0) JobState=COMPLETED Reason=None "
      "Dependency=(null) ExitCode=0:0 WorkDir=/shots/a b/c JobState=FAILED\n"
      "JobId=43 ArrayJobId=41 ArrayTaskId=2 JobName=h JobState=FAILED Reason=NonZeroExitCode ExitCode=2:0\n"
      "JobId=41 ArrayJobId=41 ArrayTaskId=3-4 JobName=h JobState=PENDING Reason=Resources ExitCode=0:0\n"
      "\n"
      "JobId=45 JobName=h-assemble JobState=CANCELLED Reason=DependencyNeverSatisfied ExitCode=0:0\n";
  const std::vector<tracer::SlurmJobRecord> r = tracer::parse_scontrol_jobs(text);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].job_id, "42");
  EXPECT_EQ(r[0].task, "1");
  EXPECT_EQ(r[0].state, "COMPLETED");  // the first JobState, not a word of the path after it
  EXPECT_EQ(r[1].task, "2");
  EXPECT_EQ(r[1].state, "FAILED");
  EXPECT_EQ(r[1].reason, "NonZeroExitCode");
  EXPECT_EQ(r[1].exit_code, "2:0");
  EXPECT_EQ(r[2].task, "3-4");
  EXPECT_EQ(r[2].state, "PENDING");
  EXPECT_EQ(r[3].task, "");
  EXPECT_EQ(r[3].reason, "DependencyNeverSatisfied");
  for (const char* s : {"COMPLETED", "FAILED", "CANCELLED", "TIMEOUT", "NODE_FAIL", "OUT_OF_MEMORY"})
    EXPECT_TRUE(tracer::slurm_state_final(s)) << s;
  for (const char* s : {"PENDING", "RUNNING", "REQUEUED", "COMPLETING", "SUSPENDED", "CONFIGURING"})
    EXPECT_FALSE(tracer::slurm_state_final(s)) << s;
}

// ---- the program, without a cluster --------------------------------------------

// A folder with a fake `sbatch`, `scontrol` and `scancel` that log their
// calls to CALLS and fail: a submit that reaches any of them has submitted.
struct FakeSlurm {
  explicit FakeSlurm(const TempDir& dir) : bin(dir.file("fake-bin")), calls(dir.file("fake-bin/CALLS")) {
    fs::create_directories(bin);
    for (const char* p : {"sbatch", "scontrol", "scancel"}) {
      const std::string path = bin + "/" + p;
      write_bytes(path, "#!/bin/sh\necho \"$0 $*\" >> " + quote(calls) + "\nexit 1\n");
      ::chmod(path.c_str(), 0755);
    }
  }
  bool called() const { return fs::exists(calls); }
  std::string bin, calls;
};

// Runs skelray with PATH set to `path` (and nothing else changed).
RunResult run_with_path(const std::string& path, const std::vector<std::string>& args, const TempDir& dir) {
  std::vector<std::string> all = {"PATH=" + path, SKELRAY_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  return run_program("/usr/bin/env", all, dir);
}

std::vector<std::string> submit_args(const std::vector<std::string>& submit, const std::vector<std::string>& render) {
  std::vector<std::string> a = {"submit", "--engine", "slurm"};
  a.insert(a.end(), submit.begin(), submit.end());
  a.push_back("--");
  a.push_back("render");
  a.insert(a.end(), render.begin(), render.end());
  return a;
}

TEST(FarmProgram, DryRunPrintsBothScriptsAndWritesNothing) {
  TempDir dir;
  const std::string out = dir.file("turn");
  fs::create_directories(out);
  // Frames 2..9 of 12, every second: 2, 4, 6, 8; three a task: 2 tasks.
  const RunResult r = run_skelray(
      submit_args({"--frames-per-task", "3", "--dry-run"},
                  {kTestSkel, "--turntable", "12", "--frames", "2-9", "--frame-step", "2", "-o", out + "/h.####.png"}),
      dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(has_line(r.out, "#SBATCH --array=1-2")) << r.out;
  EXPECT_NE(r.out.find("--chunk \"$SLURM_ARRAY_TASK_ID/2\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("#SBATCH --dependency=afterok:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" --assemble\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("4 frames (2 to 8)"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_empty(out));  // not even the farm folder
}

TEST(FarmProgram, NoSbatchOnThePathIsRefusedBeforeAnythingIsWritten) {
  TempDir dir;
  const std::string out = dir.file("turn");
  fs::create_directories(out);
  fs::create_directories(dir.file("empty-bin"));
  const RunResult r = run_with_path(dir.file("empty-bin"),
                                    submit_args({}, {kTestSkel, "--turntable", "12", "-o", out + "/h.####.png"}), dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("no 'sbatch' on the PATH"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(out));
}

TEST(FarmProgram, BadRenderArgumentsAreRefusedAsRenderRefusesThem) {
  TempDir dir;
  const FakeSlurm slurm(dir);
  const std::string out = dir.file("turn");
  fs::create_directories(out);
  const std::string frames = out + "/h.####.png";
  const std::string path = slurm.bin + ":" + std::string(std::getenv("PATH") ? std::getenv("PATH") : "/usr/bin:/bin");
  struct Case {
    std::vector<std::string> submit, render;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{}, {kTestSkel, "--turntable", "12", "-o", out + "/h.png"}, "has no frame pattern"},
      {{}, {kTestSkel, "--turntable", "12", "--sppp", "4", "-o", frames}, "did you mean '--spp'?"},
      {{}, {kTestSkel, "--turntable", "12", "--spp", "0", "-o", frames}, "--spp"},
      {{}, {dir.file("missing.skel"), "--turntable", "12", "-o", frames}, "missing.skel"},
      {{}, {kTestSkel, "--turntable", "12", "--frames", "20-30", "-o", frames}, "--frames"},
      {{}, {kTestSkel, "--turntable", "12", "--chunk", "1/2", "-o", frames}, "--chunk"},
      {{}, {kTestSkel, "--turntable", "12", "--assemble", "-o", frames}, "--assemble"},
      {{"--frames-per-task", "0"}, {kTestSkel, "--turntable", "12", "-o", frames}, "--frames-per-task"},
      {{"--time", "1h"}, {kTestSkel, "--turntable", "12", "-o", frames}, "--time"},
      {{"--partition", "a b"}, {kTestSkel, "--turntable", "12", "-o", frames}, "--partition"},
  };
  for (const Case& c : cases) {
    const RunResult r = run_with_path(path, submit_args(c.submit, c.render), dir);
    EXPECT_EQ(r.exit_code, 2) << c.message << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  }
  // Not "render" after --.
  const RunResult info = run_with_path(path, {"submit", "--engine", "slurm", "--", "info", kTestSkel}, dir);
  EXPECT_EQ(info.exit_code, 2);
  EXPECT_NE(info.err.find("expected 'render'"), std::string::npos) << info.err;
  EXPECT_FALSE(slurm.called()) << file_bytes(slurm.calls);
  EXPECT_TRUE(fs::is_empty(out));
}

TEST(FarmProgram, ASbatchThatRefusesLeavesNoSubmissionFolder) {
  TempDir dir;
  const FakeSlurm slurm(dir);
  const std::string out = dir.file("turn");
  fs::create_directories(out);
  const RunResult r = run_with_path(slurm.bin + ":/usr/bin:/bin",
                                    submit_args({}, {kTestSkel, "--turntable", "12", "-o", out + "/h.####.png"}), dir);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("sbatch refused the job array, nothing was submitted"), std::string::npos) << r.err;
  EXPECT_TRUE(slurm.called());
  EXPECT_TRUE(fs::is_empty(out + "/.skelray-farm")) << "the scripts of a refused submission are removed";
}

// ---- on a real single-node Slurm ----------------------------------------------

// The cluster the fixture started, its SLURM_CONF set in this process for
// the programs the test runs; false and `why` where there is none.
bool use_cluster(std::string& why) {
  const char* env = std::getenv("SKELRAY_SLURM_DIR");
  const std::string dir = env && *env ? env : SKELRAY_SLURM_DIR;
  if (fs::exists(dir + "/unavailable")) {
    why = file_bytes(dir + "/unavailable");
    return false;
  }
  const std::string line = file_bytes(dir + "/env.sh");
  const std::string prefix = "export SLURM_CONF=";
  if (line.rfind(prefix, 0) != 0) {
    why = "no single-node Slurm runs in " + dir +
          " (ctest starts one with the slurm_cluster fixture, or: scripts/slurm_cluster.sh start " + dir + ")";
    return false;
  }
  std::string conf = line.substr(prefix.size());
  while (!conf.empty() && conf.back() == '\n') conf.pop_back();
  ::setenv("SLURM_CONF", conf.c_str(), 1);
  return true;
}

// Skips where Slurm is not installed; fails there under SKELRAY_REQUIRE_SLURM=1.
#define REQUIRE_CLUSTER()                                                                \
  do {                                                                                   \
    std::string why_not;                                                                 \
    if (!use_cluster(why_not)) {                                                         \
      const char* require = std::getenv("SKELRAY_REQUIRE_SLURM");                        \
      if (require && std::string(require) == "1") FAIL() << "SKELRAY_REQUIRE_SLURM=1: " << why_not; \
      GTEST_SKIP() << why_not;                                                           \
    }                                                                                    \
  } while (0)

// The small turntable of these tests, into `pattern`.
std::vector<std::string> turntable(const std::string& pattern, int width, int height, int spp) {
  return {kTestSkel, "--turntable", "12", "--width", std::to_string(width), "--height", std::to_string(height), "--spp",
          std::to_string(spp), "-o", pattern};
}

// The job ids `skelray submit` printed: the array's, then the assembly's.
std::vector<std::string> job_ids(const std::string& out) {
  std::vector<std::string> ids;
  const std::regex job("skelray submit: job ([0-9]+) ");
  for (std::sregex_iterator it(out.begin(), out.end(), job), end; it != end; ++it) ids.push_back((*it)[1]);
  return ids;
}

// The JobState of every record `scontrol show job -o ID` gives (an array: one a task).
std::vector<std::string> job_states(const std::string& id, const TempDir& dir) {
  const RunResult r = run_program("scontrol", {"show", "job", "-o", id}, dir);
  std::vector<std::string> states;
  const std::regex state("JobState=([A-Z_]+)");
  for (std::sregex_iterator it(r.out.begin(), r.out.end(), state), end; it != end; ++it) states.push_back((*it)[1]);
  return states;
}

// Waits (at most `seconds`) until no record of job `id` is pending or running; its states then.
std::vector<std::string> wait_until_ended(const std::string& id, const TempDir& dir, int seconds = 300) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  for (;;) {
    const std::vector<std::string> states = job_states(id, dir);
    const bool ended = !states.empty() && std::all_of(states.begin(), states.end(), [](const std::string& s) {
      return s != "PENDING" && s != "RUNNING" && s != "CONFIGURING" && s != "COMPLETING" && s != "REQUEUED" &&
             s != "SUSPENDED";
    });
    if (ended || std::chrono::steady_clock::now() > deadline) return states;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
}

std::string frame(const std::string& folder, int n) { return tracer::frame_path(folder + "/t.####.png", n); }

// Renders the turntable here, the reference the farm's frames must equal byte for byte.
void render_locally(const std::string& folder, int width, int height, int spp, const TempDir& dir) {
  fs::create_directories(folder);
  std::vector<std::string> args = {"render"};
  for (const std::string& a : turntable(folder + "/t.####.png", width, height, spp)) args.push_back(a);
  args.push_back("-q");
  const RunResult r = run_skelray(args, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

ino_t inode(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? st.st_ino : 0;
}

TEST(FarmOnSlurm, TheArrayRendersTheTurntableBitForBitAsALocalRender) {
  REQUIRE_CLUSTER();
  TempDir dir;
  const std::string local = dir.file("local"), farm = dir.file("farm");
  render_locally(local, 64, 48, 4, dir);
  const RunResult r =
      run_skelray(submit_args({"--frames-per-task", "3", "--wait"}, turntable(farm + "/t.####.png", 64, 48, 4)), dir);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("renders 12 frames (0 to 11) in 4 tasks"), std::string::npos) << r.out;
  ASSERT_EQ(job_ids(r.out).size(), 2u) << r.out;
  for (int n = 0; n < 12; ++n) {
    const std::string bytes = file_bytes(frame(farm, n));
    EXPECT_FALSE(bytes.empty()) << frame(farm, n);
    EXPECT_TRUE(bytes == file_bytes(frame(local, n))) << "frame " << n << " differs from the local render";
  }
  // One log per task, each naming the frames of its chunk (3K-3 to 3K-1) and no other.
  const std::string folder = farm + "/.skelray-farm/t-0001";
  for (int k = 1; k <= 4; ++k) {
    const std::string log = file_bytes(folder + "/task-" + std::to_string(k) + ".log");
    for (int n = 0; n < 12; ++n) {
      const bool mine = n >= 3 * k - 3 && n < 3 * k;
      EXPECT_EQ(log.find(fs::path(frame(farm, n)).filename().string()) != std::string::npos, mine)
          << "task " << k << ", frame " << n << ":\n" << log;
    }
  }
  EXPECT_TRUE(fs::exists(folder + "/assemble.log"));
}

TEST(FarmOnSlurm, ACancelledTaskLeavesWholeFramesAndAResubmitRendersTheRest) {
  REQUIRE_CLUSTER();
  TempDir dir;
  const std::string local = dir.file("local"), farm = dir.file("farm");
  // Frames slow enough (about 0.3 s each) that task 1 is caught mid-chunk.
  const int width = 320, height = 240, spp = 32;
  render_locally(local, width, height, spp, dir);
  const std::vector<std::string> render = turntable(farm + "/t.####.png", width, height, spp);
  // Submitted with --wait on a thread; once task 1 (frames 0-5) has
  // written its first frame, it is cancelled.
  const std::string name = "cancel-" + std::to_string(::getpid());
  RunResult first, cancel;
  std::thread submit([&] {
    first = run_skelray(submit_args({"--frames-per-task", "6", "--job-name", name, "--wait"}, render), dir);
  });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (!fs::exists(frame(farm, 0)) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::string task;  // as squeue names it: ARRAY_1
  for (const std::string& id : lines_of(run_program("squeue", {"-h", "--name=" + name, "-o", "%i"}, dir).out))
    if (id.size() > 2 && id.compare(id.size() - 2, 2, "_1") == 0) task = id;
  if (!task.empty()) cancel = run_program("scancel", {task}, dir);
  submit.join();
  ASSERT_TRUE(fs::exists(frame(farm, 0))) << "task 1 never wrote frame 0";
  ASSERT_FALSE(task.empty()) << "task 1 is not in squeue";
  ASSERT_EQ(cancel.exit_code, 0) << cancel.err;
  EXPECT_EQ(first.exit_code, 1) << first.out << first.err;
  const std::vector<std::string> ids = job_ids(first.out);
  ASSERT_EQ(ids.size(), 2u) << first.out;
  EXPECT_NE(first.err.find("task 1/2 of job " + ids[0] + " CANCELLED"), std::string::npos) << first.err;
  EXPECT_NE(first.err.find("the assembly job " + ids[1] + " CANCELLED"), std::string::npos) << first.err;
  // --wait ends with the assembly; task 2 may still be rendering.
  const std::vector<std::string> tasks = wait_until_ended(ids[0], dir);
  const std::vector<std::string> assembly = wait_until_ended(ids[1], dir);
  EXPECT_EQ(std::count(tasks.begin(), tasks.end(), "CANCELLED"), 1);
  EXPECT_EQ(std::count(tasks.begin(), tasks.end(), "COMPLETED"), 1);
  ASSERT_EQ(assembly.size(), 1u);
  EXPECT_EQ(assembly[0], "CANCELLED") << "afterok can no longer hold";

  // Only whole frames, each the local render's; some of task 1's missing.
  std::map<int, ino_t> kept;
  for (int n = 0; n < 12; ++n) {
    if (!fs::exists(frame(farm, n))) continue;
    EXPECT_TRUE(read_image(frame(farm, n)).ok) << frame(farm, n);
    EXPECT_TRUE(file_bytes(frame(farm, n)) == file_bytes(frame(local, n))) << "frame " << n;
    kept[n] = inode(frame(farm, n));
  }
  int missing_of_task_1 = 0;
  for (int n = 0; n < 6; ++n) missing_of_task_1 += kept.count(n) ? 0 : 1;
  ASSERT_GT(missing_of_task_1, 0) << "task 1 finished before it was cancelled; the test needs slower frames";
  for (const auto& e : fs::directory_iterator(farm))
    EXPECT_EQ(e.path().extension() == ".tmp", false) << "left behind: " << e.path();

  // Submitting again renders what is missing, and nothing else.
  const RunResult again =
      run_skelray(submit_args({"--frames-per-task", "6", "--job-name", name, "--wait"}, render), dir);
  ASSERT_EQ(again.exit_code, 0) << again.out << again.err;
  for (int n = 0; n < 12; ++n) {
    EXPECT_TRUE(read_image(frame(farm, n)).ok) << frame(farm, n);
    EXPECT_TRUE(file_bytes(frame(farm, n)) == file_bytes(frame(local, n))) << "frame " << n;
    if (kept.count(n)) {
      EXPECT_EQ(inode(frame(farm, n)), kept[n]) << "frame " << n << " was rendered again";
    }
  }
  EXPECT_TRUE(fs::exists(farm + "/.skelray-farm/" + name + "-0002/render.sbatch")) << "each submission has its own folder";
}

TEST(FarmOnSlurm, TheAssemblyFailsWhenAFrameIsMissing) {
  REQUIRE_CLUSTER();
  TempDir dir;
  const std::string farm = dir.file("farm");
  fs::create_directories(farm);
  // Another render holds frame 5 (a claim, as a second render of the same
  // sequence would) and never writes it: its task skips it and succeeds,
  // and only the assembly can tell the sequence is not whole.
  tracer::FrameClaim held;
  std::string why;
  ASSERT_EQ(held.claim(frame(farm, 5), why), tracer::FrameClaim::Result::kClaimed) << why;
  const std::vector<std::string> render = turntable(farm + "/t.####.png", 64, 48, 4);
  const RunResult r = run_skelray(submit_args({"--frames-per-task", "4", "--wait"}, render), dir);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("the assembly job"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("FAILED"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(frame(farm, 5)));
  for (int n = 0; n < 12; ++n)
    if (n != 5) {
      EXPECT_TRUE(read_image(frame(farm, n)).ok) << frame(farm, n);
    }
  const std::string log = file_bytes(farm + "/.skelray-farm/t-0001/assemble.log");
  EXPECT_NE(log.find(fs::path(frame(farm, 5)).filename().string()), std::string::npos) << log;

  // Once the claim is gone, a resubmit completes it.
  held.release();
  const RunResult again = run_skelray(submit_args({"--frames-per-task", "4", "--wait"}, render), dir);
  EXPECT_EQ(again.exit_code, 0) << again.out << again.err;
  EXPECT_TRUE(read_image(frame(farm, 5)).ok);
}

}  // namespace
