// Progress on a terminal and the one-line summary of a render.
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace tracer {

// Prints "rendering  42%  31.2 Mrays/s  1.3 s left" on stderr at most a few
// times a second, only if stderr is a terminal and not silenced; thread-safe.
class ProgressMeter {
 public:
  explicit ProgressMeter(bool enabled);
  ~ProgressMeter();
  void update(double fraction, uint64_t rays);
  // Clears the progress line.
  void finish();

 private:
  bool enabled_;
  bool shown_ = false;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_, last_;
};

// "1.23 s, 24.9 M rays, 20.2 M rays/s"
std::string rate_summary(double seconds, uint64_t rays);

}  // namespace tracer
