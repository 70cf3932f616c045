// Malformed input, table-driven: each case writes a .skel (and maybe a .anim)
// into a fresh folder, runs the skelray program on it, and checks the exit
// code, the located first diagnostic on stderr, and that nothing was left
// behind: no output image when the run failed, a pre-existing image
// untouched, no temporary ('.'-prefixed) files. Then command-line mistakes
// and signals during a render.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/test_support.h"

namespace {

namespace fs = std::filesystem;
using test_support::file_bytes;
using test_support::write_bytes;
using Clock = std::chrono::steady_clock;

// ---- running the program ----------------------------------------------------

struct RunResult {
  int exit_code = -1;  // WEXITSTATUS, or 128 + signal if killed by one
  bool signaled = false;
  int signal = 0;
  bool timed_out = false;
  double seconds = 0;
  std::string out, err;
};

// Starts skelray with `args`, stdout and stderr to the given files; the
// child's address space is limited to `as_limit_bytes` when non-zero.
pid_t start_skelray(const std::vector<std::string>& args, const std::string& out_path, const std::string& err_path,
                    size_t as_limit_bytes = 0) {
  std::vector<std::string> all{SKELRAY_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int o = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o < 0 || e < 0) ::_exit(120);
    ::dup2(o, 1);
    ::dup2(e, 2);
    ::close(o);
    ::close(e);
    // ASan reserves terabytes of shadow address space: under it an address
    // limit would fail every run, so the limit applies to normal builds only.
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
    if (as_limit_bytes) {
      struct rlimit lim{as_limit_bytes, as_limit_bytes};
      ::setrlimit(RLIMIT_AS, &lim);
    }
#else
    (void)as_limit_bytes;
#endif
    ::execv(argv[0], argv.data());
    ::_exit(121);
  }
  return pid;
}

// Sanitized builds run several times slower: time bounds scale with them.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr double kSanitizerSlowdown = 6.0;
#else
constexpr double kSanitizerSlowdown = 1.0;
#endif

// Waits for `pid` at most `timeout_s` seconds (then kills it).
RunResult wait_skelray(pid_t pid, Clock::time_point started, double timeout_s) {
  RunResult r;
  int status = 0;
  while (true) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) return r;
    if (std::chrono::duration<double>(Clock::now() - started).count() > timeout_s) {
      r.timed_out = true;
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  r.seconds = std::chrono::duration<double>(Clock::now() - started).count();
  if (WIFEXITED(status)) {
    r.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    r.signaled = true;
    r.signal = WTERMSIG(status);
    r.exit_code = 128 + r.signal;
  }
  return r;
}

RunResult run_skelray(const std::vector<std::string>& args, const test_support::TempDir& logs, double timeout_s,
                      size_t as_limit_bytes = 0) {
  static std::atomic<int> counter{0};
  const int n = counter++;
  const std::string out = logs.file("stdout" + std::to_string(n)), err = logs.file("stderr" + std::to_string(n));
  const auto t0 = Clock::now();
  RunResult r = wait_skelray(start_skelray(args, out, err, as_limit_bytes), t0, timeout_s);
  r.out = file_bytes(out);
  r.err = file_bytes(err);
  return r;
}

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size()) s.replace(p, from.size(), to);
  return s;
}

// Everything in `dir` (names only).
std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.insert(e.path().filename().string());
  return names;
}

std::string join(const std::set<std::string>& s) {
  std::string out;
  for (const std::string& x : s) out += (out.empty() ? "" : ", ") + x;
  return out.empty() ? "(nothing)" : out;
}

// ---- the table -----------------------------------------------------------------

// Placeholders in args and expected text: {skel} {anim} {out} {dir}.
constexpr int kNoCrash = -100;  // exit 0, 1 or 2: any orderly outcome, no signal

struct Case {
  std::string name;
  std::string skel;  // bytes of {dir}/in.skel
  std::function<std::string()> gen = {};  // or these (big files: made only when the case runs)
  std::string anim = {};  // bytes of {dir}/in.anim, if not empty
  std::vector<std::string> args = {};  // empty: render {skel} -o {out}, small
  int exit = 0;
  // The first line of stderr starts with this (e.g. "{skel}:2:10: error: ")
  // and contains `message`; empty: stderr must be empty (exit 0) or anything.
  std::string first_prefix = {};
  std::string message = {};
  std::string stderr_has = {};  // anywhere on stderr
  std::string stdout_has = {};  // anywhere on stdout
  double max_seconds = 60;
  size_t as_limit_mb = 0;  // address-space limit for the child (0: none)
  // Makes extra files; a non-empty result skips the case with that reason.
  std::function<std::string(const fs::path& dir)> prepare = {};
};

const std::vector<std::string> kSmall = {"--width", "32", "--height", "24", "--spp", "1", "-q"};

// render {skel} -o {out}, small; an option in `extra` replaces the small
// default of the same name (an option given twice is a usage error).
std::vector<std::string> render_args(std::vector<std::string> extra = {}) {
  std::vector<std::string> a{"render", "{skel}", "-o", "{out}"};
  a.insert(a.end(), kSmall.begin(), kSmall.end());
  for (size_t i = 0; i < extra.size(); ++i) {
    const auto it = std::find(a.begin(), a.end(), extra[i]);
    if (it != a.end() && it + 1 != a.end() && i + 1 < extra.size() && extra[i].rfind("--", 0) == 0 &&
        (*(it + 1)).rfind("-", 0) != 0) {
      *(it + 1) = extra[++i];
    } else {
      a.push_back(extra[i]);
    }
  }
  return a;
}
std::vector<std::string> info_args(std::vector<std::string> extra = {}) {
  std::vector<std::string> a{"info", "{skel}"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}
const std::vector<std::string> kInfoAnim = {"info", "{skel}", "--anim", "{anim}", "--time", "0.5"};
const std::vector<std::string> kRenderAnim = {"render", "{skel}", "--anim", "{anim}", "-o", "{out}", "--width", "32",
                                              "--height", "24", "--spp", "1", "-q"};

std::string skel_error(const std::string& loc) { return "{skel}:" + loc + ": error: "; }
std::string skel_warning(const std::string& loc) { return "{skel}:" + loc + ": warning: "; }
std::string anim_error(const std::string& loc) { return "{anim}:" + loc + ": error: "; }
std::string anim_warning(const std::string& loc) { return "{anim}:" + loc + ": warning: "; }

// A small valid file; line and column numbers below refer to it.
const std::string kValid =
    "balljoint root {\n"            // 1
    "  offset 0 0 0\n"              // 2
    "  boxmin -0.2 -0.3 -0.15\n"    // 3
    "  boxmax 0.2 0.3 0.15\n"       // 4
    "  balljoint head {\n"          // 5
    "    offset 0 0.3 0\n"          // 6
    "  }\n"                         // 7
    "}\n";                          // 8

// The first `n` bytes of kValid, or up to (not including) the first `marker`
// after `from` (a way to cut it at a structural point).
std::string cut_before(const std::string& marker, size_t from = 0) { return kValid.substr(0, kValid.find(marker, from)); }

std::string joint(const std::string& body) { return "balljoint root {\n" + body + "}\n"; }

// One joint: 3 + 3 = 6 channels.
const std::string kOneJoint = "balljoint root {\n}\n";

const std::string kPlainChannel =
    "  channel {\n"
    "    extrapolate constant constant\n"
    "    keys 1 {\n"
    "      0 0 flat flat\n"
    "    }\n"
    "  }\n";

// An animation whose first channel is `first` (starting on line 4), then
// `more` plain channels, declared as `declared` channels.
std::string anim_file(const std::string& first, int more = 5, int declared = 6) {
  std::string s = "animation {\n  range 0 1\n  numchannels " + std::to_string(declared) + "\n" + first;
  for (int i = 0; i < more; ++i) s += kPlainChannel;
  return s + "}\n";
}

std::string repeat(const std::string& s, size_t n) {
  std::string out;
  out.reserve(s.size() * n);
  for (size_t i = 0; i < n; ++i) out += s;
  return out;
}

constexpr size_t k100MB = size_t{100} << 20;

std::vector<Case> cases() {
  using namespace std::string_literals;
  std::vector<Case> c;

  // -- control
  c.push_back({.name = "ValidFileRenders", .skel = kValid});
  c.push_back({.name = "ValidFileInfo", .skel = kValid, .args = info_args(), .stdout_has = "2 joints, 1 root"});

  // -- truncated at every structural point of kValid
  // An empty file is about the file as a whole: no line or column.
  c.push_back({.name = "EmptyFile", .skel = "", .exit = 2, .first_prefix = "{skel}: error: ",
               .message = "file is empty"});
  c.push_back({.name = "OnlyWhiteSpace", .skel = " \n\t\r\n", .exit = 2, .first_prefix = "{skel}: error: ",
               .message = "file is empty (nothing but white space); expected a .skel skeleton"});
  c.push_back({.name = "TruncatedAfterKeyword", .skel = "balljoint", .exit = 2, .first_prefix = skel_error("1:10"),
               .message = "expected '{' after 'balljoint', found end of file"});
  c.push_back({.name = "TruncatedAfterName", .skel = "balljoint root", .exit = 2, .first_prefix = skel_error("1:15"),
               .message = "expected '{' after 'balljoint root', found end of file"});
  c.push_back({.name = "TruncatedAfterOpenBrace", .skel = "balljoint root {", .exit = 2,
               .first_prefix = skel_error("1:17"),
               .message = "expected '}' to close joint 'root' opened at 1:1, found end of file"});
  c.push_back({.name = "TruncatedAfterPropertyKeyword", .skel = "balljoint root {\n  offset", .exit = 2,
               .first_prefix = skel_error("2:9"), .message = "number 1 missing: found end of file"});
  c.push_back({.name = "TruncatedAfterTwoNumbers", .skel = cut_before(" -0.15"), .exit = 2,
               .first_prefix = skel_error("3:19"), .message = "number 3 missing: found end of file"});
  c.push_back({.name = "TruncatedMidNumberSign", .skel = cut_before("0.15"), .exit = 2,
               .first_prefix = skel_error("3:20"),
               .message = "expected a number as the third value of 'boxmin', found '-'"});
  c.push_back({.name = "TruncatedMidNumberStillANumber", .skel = cut_before("5\n"), .exit = 2,
               .first_prefix = skel_error("3:24"),
               .message = "expected '}' to close joint 'root' opened at 1:1, found end of file"});
  c.push_back({.name = "TruncatedMidExponent", .skel = "balljoint root {\n  offset 0 0 1e", .exit = 2,
               .first_prefix = skel_error("2:14"),
               .message = "expected a number as the third value of 'offset', found '1e'"});
  c.push_back({.name = "TruncatedMidKeyword", .skel = cut_before("ax 0.2"), .exit = 2,
               .first_prefix = skel_warning("4:3"), .message = "unknown keyword 'boxm'",
               .stderr_has = "error: expected '}' to close joint 'root' opened at 1:1, found end of file"});
  c.push_back({.name = "TruncatedAfterChildName", .skel = cut_before(" {\n    offset"), .exit = 2,
               .first_prefix = skel_error("5:17"), .message = "expected '{' after 'balljoint head', found end of file"});
  c.push_back({.name = "TruncatedInsideChild", .skel = cut_before("  }\n}"), .exit = 2,
               .first_prefix = skel_error("7:1"),
               .message = "expected '}' to close joint 'head' opened at 5:3, found end of file"});
  c.push_back({.name = "TruncatedBeforeFinalBrace", .skel = kValid.substr(0, kValid.size() - 2), .exit = 2,
               .first_prefix = skel_error("8:1"),
               .message = "expected '}' to close joint 'root' opened at 1:1, found end of file"});
  c.push_back({.name = "TruncatedFinalNewlineOnly", .skel = kValid.substr(0, kValid.size() - 1)});

  // -- unbalanced braces
  c.push_back({.name = "ExtraCloseBraceAtEnd", .skel = kValid + "}\n", .exit = 2, .first_prefix = skel_error("9:1"),
               .message = "found '}' with no joint open"});
  c.push_back({.name = "CloseBraceFirst", .skel = "}\n" + kValid, .exit = 2, .first_prefix = skel_error("1:1"),
               .message = "found '}' with no joint open"});
  c.push_back({.name = "ExtraCloseBraceSameLine", .skel = "balljoint root { } }", .exit = 2,
               .first_prefix = skel_error("1:20"), .message = "found '}' with no joint open"});
  c.push_back({.name = "ExtraOpenBraceInJoint", .skel = "balljoint root {\n  {\n}\n", .exit = 2,
               .first_prefix = skel_error("2:3"), .message = "expected a keyword, a joint or '}', found '{'"});
  c.push_back({.name = "OpenBraceAtTopLevel", .skel = "{\n" + kValid, .exit = 2, .first_prefix = skel_error("1:1"),
               .message = "expected a joint keyword such as 'balljoint', found '{'"});
  c.push_back({.name = "InnerCloseBraceMissing", .skel = cut_before("  }\n}") + "}\n", .exit = 2,
               .first_prefix = skel_error("8:1"), .message = "to close joint 'root' opened at 1:1, found end of file"});

  // -- numbers missing, extra, or words in their place
  c.push_back({.name = "NumberMissingBeforeKeyword", .skel = joint("  offset 0 0\n  boxmin 0 0 0\n"), .exit = 2,
               .first_prefix = skel_error("3:3"),
               .message = "expected a number as the third value of 'offset', found 'boxmin'"});
  c.push_back({.name = "NumberMissingBeforeBrace", .skel = "balljoint root { offset 0 0 }", .exit = 2,
               .first_prefix = skel_error("1:29"), .message = "number 3 missing: found '}'"});
  c.push_back({.name = "LimitNumberMissing", .skel = joint("  rotxlimit -1\n"), .exit = 2,
               .first_prefix = skel_error("3:1"), .message = "number 2 missing: found '}'"});
  c.push_back({.name = "ExtraNumber", .skel = joint("  offset 0 0 0 0\n"), .exit = 2,
               .first_prefix = skel_error("2:16"), .message = "found number '0' (too many numbers"});
  c.push_back({.name = "NumberAtTopLevel", .skel = "1\n" + kValid, .exit = 2, .first_prefix = skel_error("1:1"),
               .message = "expected a joint keyword such as 'balljoint', found number '1'"});
  c.push_back({.name = "WordForNumber", .skel = joint("  offset 0 x 0\n"), .exit = 2,
               .first_prefix = skel_error("2:12"),
               .message = "expected a number as the second value of 'offset', found 'x'"});
  c.push_back({.name = "WordForPoseNumber", .skel = joint("  pose zero 0 0\n"), .exit = 2,
               .first_prefix = skel_error("2:8"), .message = "expected a number as the first value of 'pose'"});
  c.push_back({.name = "CommaSeparatedNumbers", .skel = joint("  offset 0,0,0\n"), .exit = 2,
               .first_prefix = skel_error("2:10"), .message = "found '0,0,0'"});
  c.push_back({.name = "NumberWithUnit", .skel = joint("  offset 1cm 0 0\n"), .exit = 2,
               .first_prefix = skel_error("2:10"), .message = "found '1cm'"});
  c.push_back({.name = "PropertyOutsideJoint", .skel = "offset 0 0 0\n" + kValid, .exit = 2,
               .first_prefix = skel_error("1:1"), .message = "outside any joint"});
  c.push_back({.name = "BadActivateDof", .skel = "hingejoint h {\n  activateDOF RotW\n}\n", .exit = 2,
               .first_prefix = skel_error("2:15"), .message = "expected RotX, RotY, RotZ"});

  // -- number spellings
  c.push_back({.name = "Huge1e39LoadsAsDouble", .skel = joint("  offset 1e39 0 0\n"), .args = info_args({"--json"}),
               .stdout_has = "\"local\": [1, 0, 0, 1e+39,"});
  // It loads, so a render must end in order: an image, or a clean refusal.
  c.push_back({.name = "Huge1e39RenderDoesNotCrash",
               .skel = joint("  offset 1e39 0 0\n") + "balljoint b {\n}\n", .exit = kNoCrash});
  c.push_back({.name = "Overflow1e999", .skel = joint("  offset 1e999 0 0\n"), .exit = 2,
               .first_prefix = skel_error("2:10"),
               .message = "expected a finite number as the first value of 'offset', found '1e999'"});
  c.push_back({.name = "Overflow2e308", .skel = joint("  boxmax 1 2e308 1\n"), .exit = 2,
               .first_prefix = skel_error("2:12"), .message = "expected a finite number as the second value"});
  c.push_back({.name = "NaN", .skel = joint("  pose nan 0 0\n"), .exit = 2, .first_prefix = skel_error("2:8"),
               .message = "found 'nan' (NaN, infinity"});
  c.push_back({.name = "Inf", .skel = joint("  offset 0 inf 0\n"), .exit = 2, .first_prefix = skel_error("2:12"),
               .message = "expected a finite number as the second value of 'offset', found 'inf'"});
  c.push_back({.name = "MinusInfinity", .skel = joint("  rotxlimit -infinity 0\n"), .exit = 2,
               .first_prefix = skel_error("2:13"), .message = "expected a finite number"});
  c.push_back({.name = "MinusZeroIsFine", .skel = joint("  offset -0 -0.0 0\n  pose -0 0 -0\n")});
  c.push_back({.name = "UnderflowReadsAsZero", .skel = joint("  offset 1e-400 0 0\n"), .args = info_args({"--json"}),
               .stdout_has = "\"local\": [1, 0, 0, 0,"});
  c.push_back({.name = "HexFloat", .skel = joint("  offset 0x1p3 0 0\n"), .exit = 2,
               .first_prefix = skel_error("2:10"),
               .message = "expected a number as the first value of 'offset', found '0x1p3'"});

  // -- bytes
  c.push_back({.name = "Utf8BomIsFine", .skel = "\xEF\xBB\xBF" + kValid});
  c.push_back({.name = "Utf8BomDoesNotShiftColumns", .skel = "\xEF\xBB\xBF" "balljoint root { offset 0 x 0 }",
               .exit = 2, .first_prefix = skel_error("1:27"), .message = "found 'x'"});
  c.push_back({.name = "Utf8NameIsFine", .skel = "balljoint caf\xC3\xA9 {\n}\n", .args = info_args(),
               .stdout_has = "caf\xC3\xA9"});
  c.push_back({.name = "ColumnsCountCodePoints", .skel = "balljoint h\xC3\xA9llo { offset 0 x 0 }", .exit = 2,
               .first_prefix = skel_error("1:28"), .message = "found 'x'"});
  c.push_back({.name = "Latin1Name", .skel = "balljoint caf\xE9 {\n}\n", .exit = 2, .first_prefix = skel_error("1:14"),
               .message = "expected UTF-8 text, found byte 0xE9"});
  c.push_back({.name = "Latin1OnLaterLine", .skel = joint("  offset 0 0 0 \xB0\n"), .exit = 2,
               .first_prefix = skel_error("2:16"), .message = "found byte 0xB0"});
  c.push_back({.name = "OverlongUtf8", .skel = "balljoint a\xC0\xAF {\n}\n", .exit = 2,
               .first_prefix = skel_error("1:12"), .message = "UTF-8"});
  c.push_back({.name = "Utf8Surrogate", .skel = "balljoint a\xED\xA0\x80 {\n}\n", .exit = 2,
               .first_prefix = skel_error("1:12"), .message = "UTF-8"});
  c.push_back({.name = "Utf8CutAtEndOfFile", .skel = kValid + "\xE2\x82", .exit = 2,
               .first_prefix = skel_error("9:1"), .message = "UTF-8"});
  c.push_back({.name = "BinaryPngHeader", .skel = "\x89PNG\r\n\x1A\n\0\0\0\rIHDR"s, .exit = 2,
               .first_prefix = skel_error("1:1"), .message = "found byte 0x89"});
  c.push_back({.name = "ControlByte", .skel = "balljoint root {\x01}", .exit = 2, .first_prefix = skel_error("1:17"),
               .message = "control byte 0x01"});
  c.push_back({.name = "DeleteByte", .skel = joint("  offset 0 0 0\x7F\n"), .exit = 2,
               .first_prefix = skel_error("2:15"), .message = "control byte 0x7F"});
  c.push_back({.name = "NulInName", .skel = "balljoint ro\0ot {\n}\n"s, .exit = 2, .first_prefix = skel_error("1:13"),
               .message = "control byte 0x00"});
  c.push_back({.name = "NulPaddingAfterFile", .skel = kValid + std::string(16, '\0'), .exit = 2,
               .first_prefix = skel_error("9:1"), .message = "control byte 0x00"});

  // -- size: 100 MB lines, deep nesting, many joints
  c.push_back({.name = "HundredMBNumberToken",
               .gen = [] { return "balljoint root {\n  offset " + std::string(k100MB, '1') + " 0 0\n}\n"; }, .exit = 2,
               .first_prefix = skel_error("2:10"), .message = "expected a finite number as the first value of 'offset'",
               .max_seconds = 30, .as_limit_mb = 4096});
  c.push_back({.name = "HundredMBWordToken",
               .gen = [] { return "balljoint root {\n  offset " + std::string(k100MB, 'x') + " 0 0\n}\n"; }, .exit = 2,
               .first_prefix = skel_error("2:10"), .message = "expected a number as the first value of 'offset'",
               .max_seconds = 30, .as_limit_mb = 4096});
  c.push_back({.name = "HundredMBOfSpacesThenJoint", .gen = [] { return std::string(k100MB, ' ') + "balljoint root { }\n"; },
               .args = info_args(), .stdout_has = "1 joints, 1 root", .max_seconds = 30, .as_limit_mb = 4096});
  c.push_back({.name = "HundredThousandDeep", .gen = [] { return repeat("balljoint j{\n", 100000) + repeat("}\n", 100000); },
               .args = info_args(), .stdout_has = "100000 joints, 1 root, depth 99999", .max_seconds = 30,
               .as_limit_mb = 4096});
  c.push_back({.name = "HundredThousandDeepUnclosed", .gen = [] { return repeat("balljoint j{\n", 100000) + repeat("}\n", 99999); },
               .args = info_args(), .exit = 2, .first_prefix = skel_error("200000:1"),
               .message = "to close joint 'j' opened at 1:1", .max_seconds = 30, .as_limit_mb = 4096});
  c.push_back({.name = "MillionFlatJoints", .gen = [] { return repeat("balljoint j{}\n", 1000000); }, .args = info_args(),
               .stdout_has = "1000000 joints, 1000000 roots", .max_seconds = 40, .as_limit_mb = 4096});

  // -- readable with a warning
  c.push_back({.name = "DuplicateKeywordLastWins", .skel = joint("  offset 1 0 0\n  offset 2 0 0\n"),
               .args = info_args({"--json"}), .first_prefix = skel_warning("3:3"),
               .message = "'offset' given twice in one joint (first at 2:3); keeping the last value",
               .stdout_has = "\"local\": [1, 0, 0, 2,"});
  c.push_back({.name = "DuplicateKeywordRenders", .skel = joint("  boxmax 1 1 1\n  boxmax 0.2 0.2 0.2\n"),
               .first_prefix = skel_warning("3:3"), .message = "'boxmax' given twice"});
  c.push_back({.name = "DuplicateKeywordStrictIsError", .skel = joint("  offset 1 0 0\n  offset 2 0 0\n"),
               .args = render_args({"--strict"}), .exit = 2, .first_prefix = skel_error("3:3"),
               .message = "'offset' given twice"});
  c.push_back({.name = "LimitMinAboveMax", .skel = joint("  rotxlimit 1 -1\n  pose 3 0 0\n"),
               .args = info_args({"--json"}), .first_prefix = skel_warning("2:3"),
               .message = "limit written max first", .stdout_has = "\"pose\": [1, 0, 0]"});
  c.push_back({.name = "LimitMinAboveMaxRenders", .skel = joint("  rotzlimit -0.4 -0.5\n"),
               .first_prefix = skel_warning("2:3"), .message = "limit written max first"});
  c.push_back({.name = "InvertedBox", .skel = joint("  boxmin 0.1 -0.1 -0.1\n  boxmax -0.1 0.1 0.1\n"),
               .first_prefix = skel_warning("3:3"), .message = "box of joint 'root' has boxmin.x"});
  c.push_back({.name = "ZeroSizeBoxRenders", .skel = joint("  boxmin 0 0 0\n  boxmax 0 0 0\n")});
  c.push_back({.name = "FlatBoxRenders", .skel = joint("  boxmin -0.1 0 -0.1\n  boxmax 0.1 0 0.1\n")});
  c.push_back({.name = "UnknownKeywordSkipped", .skel = joint("  preRotation 1 0 0 0 1 0 0 0 1\n"),
               .first_prefix = skel_warning("2:3"), .message = "unknown keyword 'preRotation' skipped with the 9 numbers"});
  c.push_back({.name = "UnknownBlockSkipped", .skel = joint("  material red {\n    color 1 0 0\n  }\n"),
               .first_prefix = skel_warning("2:3"), .message = "unknown keyword 'material' opens a block"});
  c.push_back({.name = "UnknownBlockNeverCloses", .skel = "balljoint root {\n  material red {\n    color 1 0 0\n",
               .exit = 2, .first_prefix = skel_error("4:1"),
               .message = "expected '}' to close block 'material' opened at 2:16, found end of file"});
  c.push_back({.name = "DuplicateNamesAreFine", .skel = "balljoint a {\n}\nballjoint a {\n}\n"});

  // -- .anim files (one joint: 3 + 3 = 6 channels)
  c.push_back({.name = "AnimValid", .skel = kOneJoint, .anim = anim_file(kPlainChannel), .args = kInfoAnim});
  c.push_back({.name = "AnimTooFewChannels", .skel = kOneJoint, .anim = anim_file(kPlainChannel, 3, 4),
               .args = kRenderAnim, .exit = 2, .first_prefix = "{anim}: error: ",
               .message = "animation has 4 channels", .stderr_has = "= 6"});
  c.push_back({.name = "AnimTooManyChannels", .skel = kOneJoint, .anim = anim_file(kPlainChannel, 6, 7),
               .args = kInfoAnim, .exit = 2, .first_prefix = "{anim}: error: ", .message = "animation has 7 channels",
               .stderr_has = "= 6"});
  c.push_back({.name = "AnimNumchannelsDisagreesWithBlocks", .skel = kOneJoint, .anim = anim_file(kPlainChannel, 4, 6),
               .args = kRenderAnim, .exit = 2, .first_prefix = anim_warning("3:3"),
               .message = "'numchannels 6' but the animation has 5 channel blocks",
               .stderr_has = "error: animation has 5 channels"});
  c.push_back({.name = "AnimKeysOutOfOrder", .skel = kOneJoint,
               .anim = anim_file("  channel {\n    extrapolate constant constant\n    keys 2 {\n      1 0 flat flat\n"
                                 "      0.5 0 flat flat\n    }\n  }\n"),
               .args = kRenderAnim, .exit = 2, .first_prefix = anim_error("8:7"),
               .message = "expected key times in increasing order"});
  c.push_back({.name = "AnimKeysSameTime", .skel = kOneJoint,
               .anim = anim_file("  channel {\n    keys 2 {\n      1 0 flat flat\n      1 2 flat flat\n    }\n  }\n"),
               .args = kInfoAnim, .exit = 2, .first_prefix = anim_error("7:7"),
               .message = "expected key times in increasing order"});
  c.push_back({.name = "AnimUnknownExtrapolation", .skel = kOneJoint,
               .anim = anim_file("  channel {\n    extrapolate constant wobble\n    keys 1 {\n      0 0 flat flat\n"
                                 "    }\n  }\n"),
               .args = kRenderAnim, .exit = 2, .first_prefix = anim_error("5:26"),
               .message = "expected an extrapolation mode"});
  c.push_back({.name = "AnimUnknownTangent", .skel = kOneJoint,
               .anim = anim_file("  channel {\n    keys 1 {\n      0 0 smooth bumpy\n    }\n  }\n"),
               .args = kInfoAnim, .exit = 2, .first_prefix = anim_error("6:18"), .message = "expected a tangent rule"});
  c.push_back({.name = "AnimFourBillionKeys", .skel = kOneJoint,
               .anim = anim_file("  channel {\n    keys 4000000000 {\n      0 0 flat flat\n    }\n  }\n"),
               .args = kInfoAnim, .exit = 2, .first_prefix = anim_error("7:5"), .message = "not 4000000000",
               .max_seconds = 5, .as_limit_mb = 1024});
  c.push_back({.name = "AnimNegativeKeyCount", .skel = kOneJoint,
               .anim = anim_file("  channel {\n    keys -1 {\n    }\n  }\n"), .args = kInfoAnim, .exit = 2,
               .first_prefix = anim_error("5:10"), .message = "whole number of keys"});
  c.push_back({.name = "AnimMoreKeysThanDeclared", .skel = kOneJoint,
               .anim = anim_file("  channel {\n    keys 1 {\n      0 0 flat flat\n      1 0 flat flat\n    }\n  }\n"),
               .args = kInfoAnim, .exit = 2, .first_prefix = anim_error("7:7"), .message = "holds 2 keys, not 1"});
  c.push_back({.name = "AnimNaNValue", .skel = kOneJoint,
               .anim = anim_file("  channel {\n    keys 1 {\n      0 nan flat flat\n    }\n  }\n"), .args = kInfoAnim,
               .exit = 2, .first_prefix = anim_error("6:9"), .message = "expected a finite number as the value of key 1"});
  c.push_back({.name = "AnimTruncated", .skel = kOneJoint, .anim = "animation {\n  range 0 1\n  channel {\n",
               .args = kRenderAnim, .exit = 2, .first_prefix = anim_error("4:1"),
               .message = "expected '}' to close the channel opened at 3:3, found end of file"});
  c.push_back({.name = "AnimNulByte", .skel = kOneJoint, .anim = "animation {\0}\n"s, .args = kInfoAnim, .exit = 2,
               .first_prefix = anim_error("1:12"), .message = "control byte 0x00"});
  c.push_back({.name = "AnimMissingFile", .skel = kOneJoint, .args = kRenderAnim, .exit = 2,
               .first_prefix = "{anim}: error: ", .message = "cannot open file"});

  // -- command lines
  c.push_back({.name = "InputIsDirectory", .skel = kValid,
               .args = {"render", "{dir}/sub.skel", "-o", "{out}", "--width", "32", "--height", "24", "--spp", "1", "-q"},
               .exit = 2, .first_prefix = "{dir}/sub.skel: error: ", .message = "expected a file, found a folder",
               .prepare = [](const fs::path& d) {
                 fs::create_directory(d / "sub.skel");
                 return std::string();
               }});
  c.push_back({.name = "InputMissing", .skel = kValid,
               .args = {"render", "{dir}/missing.skel", "-o", "{out}", "--width", "32", "--height", "24", "--spp", "1",
                        "-q"},
               .exit = 2, .first_prefix = "{dir}/missing.skel: error: ", .message = "cannot open file"});
  c.push_back({.name = "InfoInputMissing", .skel = kValid, .args = {"info", "{dir}/missing.skel"}, .exit = 2,
               .first_prefix = "{dir}/missing.skel: error: ", .message = "No such file"});
  c.push_back({.name = "InputUnreadable", .skel = kValid, .exit = 2, .first_prefix = skel_error("1:1"),
               .message = "cannot open file", .prepare = [](const fs::path& d) {
                 ::chmod((d / "in.skel").c_str(), 0);
                 if (::access((d / "in.skel").c_str(), R_OK) == 0)
                   return std::string("chmod 000 does not stop this user (root?) from reading");
                 return std::string();
               }});
  c.push_back({.name = "OutputIntoMissingFolder", .skel = kValid,
               .args = {"render", "{skel}", "-o", "{dir}/nope/out.png", "--width", "32", "--height", "24", "--spp",
                        "1", "-q"},
               .exit = 2, .first_prefix = "skelray render: error: ", .message = "folder '{dir}/nope' does not exist"});
  c.push_back({.name = "OutputIntoReadOnlyFolder", .skel = kValid,
               .args = {"render", "{skel}", "-o", "{dir}/ro/out.png", "--width", "32", "--height", "24", "--spp", "1",
                        "-q"},
               .exit = 1, .first_prefix = "skelray render: error: ", .prepare = [](const fs::path& d) {
                 fs::create_directory(d / "ro");
                 ::chmod((d / "ro").c_str(), 0555);
                 if (::access((d / "ro").c_str(), W_OK) == 0)
                   return std::string("a read-only folder is writable for this user (root?)");
                 return std::string();
               }});
  c.push_back({.name = "OutputIsFolder", .skel = kValid,
               .args = {"render", "{skel}", "-o", "{dir}/d.png", "--width", "32", "--height", "24", "--spp", "1", "-q"},
               .exit = 2, .first_prefix = "skelray render: error: ", .message = "is a folder",
               .prepare = [](const fs::path& d) {
                 fs::create_directory(d / "d.png");
                 return std::string();
               }});
  c.push_back({.name = "OutputUnknownExtension", .skel = kValid,
               .args = {"render", "{skel}", "-o", "{dir}/out.xyz", "--width", "32", "--height", "24", "-q"}, .exit = 2,
               .first_prefix = "skelray render: error: ", .message = "cannot tell the image format"});
  c.push_back({.name = "WidthZero", .skel = kValid, .args = render_args({"--width", "0"}), .exit = 2,
               .first_prefix = "skelray render: error: ", .message = "--width and --height must be between 1 and"});
  c.push_back({.name = "HeightNegative", .skel = kValid, .args = render_args({"--height", "-5"}), .exit = 2,
               .first_prefix = "skelray render: error: ", .message = "--width and --height must be between 1 and"});
  c.push_back({.name = "MillionByMillion", .skel = kValid,
               .args = render_args({"--width", "1000000", "--height", "1000000"}), .exit = 2,
               .first_prefix = "skelray render: error: ", .message = "--width and --height must be between 1 and",
               .max_seconds = 5, .as_limit_mb = 2048});
  c.push_back({.name = "WidthNotANumber", .skel = kValid, .args = render_args({"--width", "abc"}), .exit = 2,
               .stderr_has = "--width"});
  c.push_back({.name = "SppNegative", .skel = kValid, .args = render_args({"--spp", "-4"}), .exit = 2,
               .first_prefix = "skelray render: error: ", .message = "--spp must be between 1 and"});
  c.push_back({.name = "SppZero", .skel = kValid, .args = render_args({"--spp", "0"}), .exit = 2,
               .first_prefix = "skelray render: error: ", .message = "--spp must be between 1 and"});
  c.push_back({.name = "UnknownView", .skel = kValid, .args = render_args({"--view", "sideways"}), .exit = 2,
               .first_prefix = "skelray render: error: ", .message = "--view expects front, back"});
  c.push_back({.name = "OutputMissing", .skel = kValid, .args = {"render", "{skel}", "--width", "32"}, .exit = 2,
               .stderr_has = "--output"});

  // -- hostile numbers (issue 14, smaller points)
  // Frames 2147483647, 2147483648, ...: the second is no int (it was named t.-2147483648.png).
  c.push_back({.name = "StartFrameOverflowsInt", .skel = kValid,
               .args = {"render", "{skel}", "-o", "{dir}/t.#.png", "--width", "32", "--height", "24", "--spp", "1",
                        "-q", "--start-frame", "2147483647", "--turntable", "3"},
               .exit = 2, .first_prefix = "skelray render: error: ",
               .message = "expected frame numbers up to 2147483647, found --start-frame 2147483647 with 3 frames"});
  // A key at frame 1e300 (it said "0--2147483648"): refused where it stands,
  // column 80 being the '1' of 1e300, before a frame count is made of it.
  c.push_back({.name = "CameraPathFrame1e300", .skel = kValid,
               .args = {"render", "{skel}", "-o", "{dir}/f.#.png", "--width", "32", "--height", "24", "--spp", "1",
                        "-q", "--camera-path", "{dir}/path.json"},
               .exit = 2, .first_prefix = "{dir}/path.json:1:80: error: ",
               .message = "expected a frame from -1000000 to 1000000, found 1e+300",
               .prepare = [](const fs::path& d) {
                 write_bytes((d / "path.json").string(),
                             R"({"keys": [{"frame": 0, "position": [0, 1, 5], "look_at": [0, 0, 0]},)"
                             R"( {"frame": 1e300, "position": [1, 1, 5], "look_at": [0, 0, 0]}]})");
                 return std::string();
               }});
  // An animation's span at --fps, counted in double: 1e12 s at 24 fps is
  // 2.4e13 frames, refused (an int would have wrapped round).
  c.push_back({.name = "AnimSpanOfTrillionsOfFrames", .skel = kOneJoint, .anim = anim_file(kPlainChannel),
               .args = {"render", "{skel}", "--anim", "{anim}", "--time-range", "0-1e12", "-o", "{dir}/f.#.png", "-q"},
               .exit = 2, .first_prefix = "skelray render: error: ",
               .message = "the sequence would have 2.4e+13 frames (expected 1 to 1000000)"});
  // A direction whose length overflows is still a direction (hostile_numbers_test checks it is kept).
  c.push_back({.name = "SunDirectionOfHugeComponents", .skel = kValid,
               .args = render_args({"--sun-dir", "1e308,1e308,0"})});
  c.push_back({.name = "BenchWidthZero", .skel = kValid, .args = {"bench", "{skel}", "--width", "0"}, .exit = 2,
               .first_prefix = "skelray bench: error: ", .message = "--width and --height must be between 1 and 32768"});
  c.push_back({.name = "BenchSppZero", .skel = kValid,
               .args = {"bench", "{skel}", "--width", "32", "--height", "24", "--spp", "0"}, .exit = 2,
               .first_prefix = "skelray bench: error: ", .message = "--spp must be between 1 and 1048576"});
  c.push_back({.name = "BenchRepeatsNegative", .skel = kValid,
               .args = {"bench", "{skel}", "--width", "32", "--height", "24", "--spp", "1", "--repeats", "-1"},
               .exit = 2, .first_prefix = "skelray bench: error: ", .message = "--repeats must be between 1 and 1000"});
  // 32·24 pixels at 64 bytes: 49152 bytes, 48 KiB (it said "0 MiB, more than 0 MiB").
  c.push_back({.name = "MaxMemoryOneByte", .skel = kValid, .args = render_args({"--max-memory", "1"}), .exit = 2,
               .first_prefix = "skelray render: error: ",
               .message = "a 32x24 image needs about 48 KiB, more than --max-memory 1 B"});
  // One byte short: both round to 48 KiB, so the message gives bytes.
  c.push_back({.name = "MaxMemoryOneByteShort", .skel = kValid, .args = render_args({"--max-memory", "49151"}),
               .exit = 2, .first_prefix = "skelray render: error: ",
               .message = "a 32x24 image needs about 49152 bytes, more than --max-memory 49151 bytes"});
  return c;
}

// gtest prints a parameter of a failed test: its name says enough.
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class MalformedInput : public ::testing::TestWithParam<Case> {};

std::string expand(std::string s, const fs::path& dir) {
  s = replace_all(s, "{skel}", (dir / "in.skel").string());
  s = replace_all(s, "{anim}", (dir / "in.anim").string());
  s = replace_all(s, "{out}", (dir / "out.png").string());
  return replace_all(s, "{dir}", dir.string());
}

bool writes_image(const std::vector<std::string>& args) { return !args.empty() && args[0] == "render"; }

// One run of a case in the prepared folder `dir`, with or without an image
// already at {out}; checks everything the table says.
void run_case(const Case& c, const fs::path& dir, const test_support::TempDir& logs, bool existing_output) {
  SCOPED_TRACE(existing_output ? "with an existing output image" : "with no output image yet");
  const std::string out = (dir / "out.png").string();
  const std::string sentinel = "not an image, and must stay as it is\n";
  std::error_code ec;
  fs::remove(out, ec);
  if (existing_output) write_bytes(out, sentinel);
  const std::set<std::string> before = entries(dir);

  std::vector<std::string> args = c.args.empty() ? render_args() : c.args;
  for (std::string& a : args) a = expand(a, dir);
  const double max_seconds = c.max_seconds * kSanitizerSlowdown;
  const RunResult r = run_skelray(args, logs, std::max(max_seconds, 1.0) + 30, c.as_limit_mb << 20);
  const std::string err_head = first_line(r.err).substr(0, 600);

  ASSERT_FALSE(r.timed_out) << "killed after " << r.seconds << " s";
  EXPECT_LE(r.seconds, max_seconds) << "took " << r.seconds << " s";
  if (c.exit == kNoCrash) {
    EXPECT_FALSE(r.signaled) << "killed by signal " << r.signal << "; stderr: " << r.err.substr(0, 1500);
    EXPECT_TRUE(r.exit_code >= 0 && r.exit_code <= 2) << "exit " << r.exit_code << "; stderr: " << err_head;
  } else {
    EXPECT_EQ(r.exit_code, c.exit) << (r.signaled ? "killed by signal " + std::to_string(r.signal) : "")
                                   << "; stderr: " << r.err.substr(0, 1500);
  }
  if (!c.first_prefix.empty()) {
    const std::string prefix = expand(c.first_prefix, dir);
    EXPECT_EQ(err_head.substr(0, prefix.size()), prefix) << "first stderr line: " << err_head;
    if (!c.message.empty()) {
      EXPECT_NE(err_head.find(expand(c.message, dir)), std::string::npos)
          << "first stderr line: " << err_head << "\nexpected it to contain: " << expand(c.message, dir);
    }
  } else if (c.exit == 0 && c.stderr_has.empty()) {
    EXPECT_EQ(r.err.substr(0, 1500), "") << "expected a silent run";
  }
  if (!c.stderr_has.empty()) {
    EXPECT_NE(r.err.find(expand(c.stderr_has, dir)), std::string::npos) << "stderr: " << r.err.substr(0, 1500);
  }
  if (!c.stdout_has.empty()) {
    EXPECT_NE(r.out.find(c.stdout_has), std::string::npos) << "stdout starts: " << r.out.substr(0, 600);
  }
  // A warning is located: every warning line names the file and a place.
  if (c.first_prefix.find("warning") != std::string::npos) {
    EXPECT_NE(r.err.find(": warning: "), std::string::npos);
  }

  // What the run left in the folder.
  const std::set<std::string> after = entries(dir);
  for (const std::string& name : after) EXPECT_NE(name[0], '.') << "temporary file left behind: " << name;
  std::set<std::string> expected = before;
  const std::vector<std::string>& raw = c.args.empty() ? render_args() : c.args;
  const bool wrote = r.exit_code == 0 && writes_image(raw) && std::find(raw.begin(), raw.end(), "{out}") != raw.end();
  if (wrote) expected.insert("out.png");
  EXPECT_EQ(join(after), join(expected));
  if (r.exit_code != 0) {
    if (existing_output) {
      EXPECT_EQ(file_bytes(out), sentinel) << "the existing output was changed";
    } else {
      EXPECT_FALSE(fs::exists(out)) << "a failed run created " << out;
    }
    for (const char* sub : {"nope", "ro"}) {
      if (fs::is_directory(dir / sub)) {
        EXPECT_TRUE(entries(dir / sub).empty()) << sub << ": " << join(entries(dir / sub));
      }
    }
  } else if (wrote) {
    const test_support::Image img = test_support::read_image(out);
    EXPECT_TRUE(img.ok && img.width == 32 && img.height == 24) << "output not a 32x24 image";
  }
}

// The case's files in a fresh folder; a non-empty result: skip, and why.
std::string prepare_dir(const Case& c, const fs::path& dir) {
  write_bytes((dir / "in.skel").string(), c.gen ? c.gen() : c.skel);
  if (!c.anim.empty()) write_bytes((dir / "in.anim").string(), c.anim);
  return c.prepare ? c.prepare(dir) : std::string();
}

// Gives back whatever permissions a case took away, so TempDir can clean up.
void restore_permissions(const fs::path& dir) {
  std::error_code ec;
  fs::permissions(dir / "in.skel", fs::perms::owner_all, ec);
  fs::permissions(dir / "ro", fs::perms::owner_all, ec);
}

TEST_P(MalformedInput, Case) {
  const Case& c = GetParam();
  test_support::TempDir dir("skelray_malformed_"), logs("skelray_malformed_logs_");
  if (const std::string why = prepare_dir(c, dir.path()); !why.empty()) {
    restore_permissions(dir.path());
    GTEST_SKIP() << why;
  }
  const std::vector<std::string>& args = c.args.empty() ? render_args() : c.args;
  if (writes_image(args) && c.exit != 0) {
    // A failing render is checked both ways: nothing created, nothing
    // damaged; in two folders at once (each start of the program takes ~1 s).
    test_support::TempDir dir2("skelray_malformed_"), logs2("skelray_malformed_logs_");
    ASSERT_EQ(prepare_dir(c, dir2.path()), "");
    std::thread other([&] { run_case(c, dir2.path(), logs2, /*existing_output=*/true); });
    run_case(c, dir.path(), logs, /*existing_output=*/false);
    other.join();
    restore_permissions(dir2.path());
  } else {
    // A render that succeeds writes its image; info never writes, so an
    // image already there stays as it is.
    run_case(c, dir.path(), logs, /*existing_output=*/!writes_image(args));
  }
  restore_permissions(dir.path());
}

INSTANTIATE_TEST_SUITE_P(Table, MalformedInput, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& p) { return p.param.name; });

TEST(MalformedInputTable, HasAtLeastFortyCasesWithUniqueNames) {
  const std::vector<Case> all = cases();
  EXPECT_GE(all.size(), 40u);
  std::set<std::string> names;
  for (const Case& c : all) EXPECT_TRUE(names.insert(c.name).second) << "duplicate case " << c.name;
}

// ---- signals during a long render ------------------------------------------------

struct SignalResult {
  RunResult run;
  std::set<std::string> left;
  std::string out_bytes;
  bool out_exists = false;
};

// Whether process `pid` has a handler for `sig` (its SigCgt mask in /proc).
bool catches_signal(pid_t pid, int sig) {
  std::istringstream status(file_bytes("/proc/" + std::to_string(pid) + "/status"));
  for (std::string line; std::getline(status, line);)
    if (line.rfind("SigCgt:", 0) == 0) return (std::stoull(line.substr(7), nullptr, 16) >> (sig - 1)) & 1u;
  return false;
}

// Starts a render far too long to finish, sends `sig` once the program has
// set its handler (it does so just before rendering: start-up, which loads
// some 260 shared libraries, takes from 1 s to many on a loaded machine),
// and 0.3 s into the render.
SignalResult render_then_signal(int sig, const std::string& existing) {
  test_support::TempDir dir("skelray_malformed_sig_"), logs("skelray_malformed_logs_");
  const std::string skel = dir.file("in.skel"), out = dir.file("out.png");
  write_bytes(skel, kValid);
  if (!existing.empty()) write_bytes(out, existing);
  const auto t0 = Clock::now();
  const pid_t pid = start_skelray({"render", skel, "-o", out, "--width", "4000", "--height", "3000", "--spp", "4096", "-q"},
                                  logs.file("stdout"), logs.file("stderr"));
  while (!catches_signal(pid, sig) && Clock::now() - t0 < std::chrono::seconds(60) &&
         file_bytes("/proc/" + std::to_string(pid) + "/status").find("State:\tZ") == std::string::npos)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(pid, sig);
  SignalResult s;
  s.run = wait_skelray(pid, Clock::now(), 30 * kSanitizerSlowdown);
  s.run.err = file_bytes(logs.file("stderr"));
  s.left = entries(dir.path());
  s.out_exists = fs::exists(out);
  s.out_bytes = file_bytes(out);
  return s;
}

void expect_clean_interrupt(const SignalResult& s, int expected_exit, const std::string& existing) {
  ASSERT_FALSE(s.run.timed_out) << "the render did not stop within 30 s of the signal";
  EXPECT_TRUE(!s.run.signaled && s.run.exit_code == expected_exit)
      << "expected exit status " << expected_exit << ", got "
      << (s.run.signaled ? "death by signal " + std::to_string(s.run.signal)
                         : "exit status " + std::to_string(s.run.exit_code))
      << "; stderr: " << s.run.err.substr(0, 600);
  for (const std::string& name : s.left) EXPECT_NE(name[0], '.') << "temporary file left behind: " << name;
  if (existing.empty()) {
    EXPECT_FALSE(s.out_exists) << "an interrupted render left an output file";
    EXPECT_EQ(join(s.left), "in.skel");
  } else {
    EXPECT_EQ(s.out_bytes, existing) << "an interrupted render changed the existing output";
    EXPECT_EQ(join(s.left), "in.skel, out.png");
  }
}

TEST(MalformedInputSignals, SigtermDuringRenderExits143AndLeavesNothing) {
  expect_clean_interrupt(render_then_signal(SIGTERM, ""), 143, "");
}

TEST(MalformedInputSignals, SigtermDuringRenderKeepsExistingOutput) {
  const std::string existing = "an older image\n";
  expect_clean_interrupt(render_then_signal(SIGTERM, existing), 143, existing);
}

// The README's Ctrl-C behaviour, the same checks with SIGINT (exit 130).
TEST(MalformedInputSignals, SigintDuringRenderExits130AndLeavesNothing) {
  expect_clean_interrupt(render_then_signal(SIGINT, ""), 130, "");
}

// A closed terminal (SIGHUP) stops the render as SIGTERM does (exit 129),
// instead of killing it wherever it was, a write included.
TEST(MalformedInputSignals, SighupDuringRenderExits129AndKeepsExistingOutput) {
  const std::string existing = "an older image\n";
  expect_clean_interrupt(render_then_signal(SIGHUP, existing), 129, existing);
}

}  // namespace
