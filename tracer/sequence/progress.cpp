// The progress bar of a still and the summary lines of a render.
#include "tracer/sequence/progress.h"

#include <cstdio>

#include <unistd.h>

namespace tracer {

ProgressMeter::ProgressMeter(bool enabled)
    : enabled_(enabled && ::isatty(STDERR_FILENO)), start_(std::chrono::steady_clock::now()), last_(start_) {}

ProgressMeter::~ProgressMeter() { finish(); }

void ProgressMeter::update(double fraction, uint64_t rays) {
  if (!enabled_) return;
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;  // another thread is printing: skip, never wait
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(200) && fraction < 1.0) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double left = fraction > 0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
  std::fprintf(stderr, "\rrendering %3d%%  %6.1f Mrays/s  %5.1f s left ", int(fraction * 100.0),
               elapsed > 0 ? double(rays) / elapsed * 1e-6 : 0.0, left);
  std::fflush(stderr);
  shown_ = true;
}

void ProgressMeter::finish() {
  std::lock_guard lock(mutex_);
  if (shown_) std::fprintf(stderr, "\r%60s\r", "");
  shown_ = false;
}

std::string rate_summary(double seconds, uint64_t rays) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.3f s, %.2f M rays, %.2f M rays/s", seconds, double(rays) * 1e-6,
                seconds > 0 ? double(rays) / seconds * 1e-6 : 0.0);
  return buf;
}

}  // namespace tracer
