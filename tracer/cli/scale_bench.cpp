// `skelray bench --scale`: load and scene-build times of generated skeletons, and their memory.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <malloc.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include "scene/embree_scene.h"
#include "skel/forward_kinematics.h"
#include "skel/skel_parser.h"
#include "skel/skeleton.h"
#include "skel/text_lexer.h"
#include "tracer/cli/commands.h"
#include "tracer/cli/generate.h"

namespace tracer {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// A field of /proc/self/status in kB ("VmRSS", "VmHWM"), -1 if unreadable.
long long status_kb(const char* field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const size_t n = std::strlen(field);
  while (std::getline(in, line)) {
    if (line.compare(0, n, field) == 0 && line.size() > n && line[n] == ':') return std::atoll(line.c_str() + n + 1);
  }
  return -1;
}

// Resets VmHWM to the current resident set (Linux: "5" to clear_refs), so
// the peak of each size is its own; false where the kernel does not allow it.
bool reset_peak_rss() {
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
  out.close();
  return bool(out);
}

// Minor page faults of the process so far (every thread's).
long long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

// Seconds the first touch of a fresh 4 KiB page costs (the page fault and
// the kernel zeroing it), from 64 MiB mapped and touched once; 0 if no mapping.
double first_touch_seconds_per_page() {
  constexpr size_t kBytes = size_t{64} << 20, kPage = 4096;
  void* m = mmap(nullptr, kBytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (m == MAP_FAILED) return 0;
  volatile char* p = static_cast<char*>(m);
  const auto t0 = Clock::now();
  for (size_t i = 0; i < kBytes; i += kPage) p[i] = 1;
  const double s = seconds_since(t0) / double(kBytes / kPage);
  munmap(m, kBytes);
  return s;
}

// Minor page faults of each stage in one run.
struct StageFaults {
  long long parse = 0, build = 0, fk = 0, scene = 0;
};

// Best (least) seconds of each stage over the runs of one size.
struct StageSeconds {
  double tokenize = 1e300;  // skel::tokenize alone, a part of parse
  double parse = 1e300;     // skel::parse_skel: tokens and parse tree
  double build = 1e300;     // skel::build_skeleton
  double fk = 1e300;        // skel::rest_pose and skel::world_from_joints
  double scene = 1e300;     // scene::build_scene, default options, committed
};

// One run of the loading pipeline on `text`, folding its times into `best`
// and counting its page faults into `faults`; an error message if a stage
// failed or the parser warned.
std::string run_stages(const std::string& text, const scene::EmbreeDevice& device, StageSeconds& best,
                       StageFaults& faults) {
  const std::string path = "generated.skel";
  skel::Diagnostics diag;
  auto t0 = Clock::now();
  {
    const std::vector<skel::Token> tokens = skel::tokenize(text, path, diag);
    best.tokenize = std::min(best.tokenize, seconds_since(t0));
  }
  long long f0 = minor_faults();
  t0 = Clock::now();
  std::optional<skel::SkelFile> file = skel::parse_skel(text, path, diag);
  best.parse = std::min(best.parse, seconds_since(t0));
  faults.parse = minor_faults() - f0;
  if (!file || !diag.errors.empty() || !diag.warnings.empty()) {
    return "the generated text does not load cleanly: " +
           skel::format_diagnostic(diag.errors.empty() ? diag.warnings.front() : diag.errors.front());
  }
  f0 = minor_faults();
  t0 = Clock::now();
  std::optional<skel::Skeleton> skeleton = skel::build_skeleton(*file, diag);
  best.build = std::min(best.build, seconds_since(t0));
  faults.build = minor_faults() - f0;
  if (!skeleton || !diag.warnings.empty()) return "the generated skeleton does not build cleanly";
  file.reset();  // as load_skeleton does: the tree is gone once the skeleton is built
  f0 = minor_faults();
  t0 = Clock::now();
  const skel::Pose pose = skel::rest_pose(*skeleton);
  const std::vector<glm::dmat4> world = skel::world_from_joints(*skeleton, pose);
  best.fk = std::min(best.fk, seconds_since(t0));
  faults.fk = minor_faults() - f0;
  f0 = minor_faults();
  t0 = Clock::now();
  scene::SkeletonScene sc;
  std::string err = scene::build_scene(device, *skeleton, world, {}, sc);
  best.scene = std::min(best.scene, seconds_since(t0));
  faults.scene = minor_faults() - f0;
  return err;
}

}  // namespace

int run_scale_bench(const BenchOptions& o) {
  std::unique_ptr<tbb::global_control> limit;
  if (o.threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, size_t(o.threads));
  const int threads = o.threads > 0 ? o.threads : tbb::info::default_concurrency();
  struct Case {
    const char* shape;
    long long joints;
    StageFaults faults = {};  // of the first run
    long long generate_faults = 0;
  };
  Case cases[] = {{"tree", 100}, {"tree", 10000}, {"tree", 1000000}, {"chain", 1000000}};
  const bool peak_resets = reset_peak_rss();
  const double fault_seconds = first_touch_seconds_per_page();
  std::printf("bench --scale: generated skeletons, %d threads; times are the best of max(--repeats, 2*10^5/joints, "
              "at most 1000) runs\n", threads);
  std::printf("  memory: growth of the peak resident set (VmHWM%s, /proc/self/status) over VmRSS before the first "
              "run, the text excluded\n", peak_resets ? " reset through /proc/self/clear_refs" : ", never reset");
  std::printf("  %-5s %8s %8s %7s | %8s %6s %6s | %8s %6s | %8s %6s | %8s %6s | %7s | %7s\n", "shape", "joints",
              "text MB", "MB/s", "parse ms", "ns/j", "lex", "build ms", "ns/j", "FK ms", "ns/j", "Embree", "ns/j",
              "B/joint", "gen ms");
  scene::EmbreeDevice device;
  for (Case& c : cases) {
    GenerateOptions g;
    g.joints = c.joints;
    g.shape = c.shape;
    std::string error;
    const long long f0 = minor_faults();
    auto t0 = Clock::now();
    std::string text = generate_skel(g, error);
    const double generate_seconds = seconds_since(t0);
    c.generate_faults = minor_faults() - f0;
    if (!error.empty()) {
      std::fprintf(stderr, "skelray bench: error: %s\n", error.c_str());
      return kExitFailure;
    }
    const long long runs = std::max<long long>(std::max(1, o.repeats), std::min<long long>(1000, 200000 / c.joints));
    StageSeconds best;
    double peak_bytes = -1;
    for (long long r = 0; r < runs; ++r) {
      long long rss_before = -1;
      if (r == 0) {
        malloc_trim(0);  // what earlier sizes freed is not this size's
        if (peak_resets) reset_peak_rss();
        rss_before = status_kb("VmRSS");
      }
      StageFaults faults;
      if (std::string err = run_stages(text, device, best, faults); !err.empty()) {
        std::fprintf(stderr, "skelray bench: error: %s (%s, %lld joints)\n", err.c_str(), c.shape, c.joints);
        return kExitFailure;
      }
      if (r == 0) c.faults = faults;
      if (r == 0 && rss_before >= 0) peak_bytes = double(status_kb("VmHWM") - rss_before) * 1024.0;
    }
    const double n = double(c.joints), ns = 1e9 / n;
    std::printf("  %-5s %8lld %8.2f %7.1f | %8.2f %6.0f %5.0f%% | %8.2f %6.0f | %8.2f %6.0f | %8.2f %6.0f | %7.0f | %7.1f\n",
                c.shape, c.joints, double(text.size()) * 1e-6, double(text.size()) * 1e-6 / best.parse,
                best.parse * 1e3, best.parse * ns, 100.0 * best.tokenize / best.parse, best.build * 1e3,
                best.build * ns, best.fk * 1e3, best.fk * ns, best.scene * 1e3, best.scene * ns, peak_bytes / n,
                generate_seconds * 1e3);
    std::fflush(stdout);
  }
  std::printf("  (lex: the share of parse spent in skel::tokenize; Embree: scene::build_scene with default options, "
              "committed; MB = 10^6 bytes)\n");
  // Fresh memory is paid for at its first touch, and large blocks go back to
  // the system when freed, so every run of a large size pays again. A page
  // the process freed a moment ago may come back cheaper: the cost is a bound.
  std::printf("  minor page faults per joint in the first run, and their cost at most (%.2f us per first touch of "
              "a fresh 4 KiB page, measured on 64 MiB):\n", fault_seconds * 1e6);
  std::printf("  %-5s %8s | %14s | %14s | %14s | %14s | %14s\n", "shape", "joints", "gen", "parse", "build", "FK",
              "Embree");
  for (const Case& c : cases) {
    const double n = double(c.joints);
    std::printf("  %-5s %8lld", c.shape, c.joints);
    for (long long faults : {c.generate_faults, c.faults.parse, c.faults.build, c.faults.fk, c.faults.scene})
      std::printf(" | %5.2f = %4.0f ns", double(faults) / n, double(faults) * fault_seconds * 1e9 / n);
    std::printf("\n");
  }
  return kExitOk;
}

}  // namespace tracer
