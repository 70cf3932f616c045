// The progress bar of a still, the JSON events of a render, and its summary lines.
#include "tracer/sequence/progress.h"

#include <algorithm>
#include <cstdio>

#include "tracer/output/json_text.h"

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

void JsonProgress::emit(const std::string& object) {
  // One write of the whole line, so lines from threads never interleave.
  const std::string line = object + "}\n";
  std::fwrite(line.data(), 1, line.size(), stdout);
  std::fflush(stdout);
}

void JsonProgress::start(size_t frames, size_t sequence_frames, int chunk, int chunks) {
  if (!enabled_) return;
  std::lock_guard lock(mutex_);
  emit("{\"event\":\"start\",\"frames\":" + std::to_string(frames) + ",\"sequence_frames\":" +
       std::to_string(sequence_frames) + ",\"chunk\":" + std::to_string(chunk) + ",\"chunks\":" + std::to_string(chunks));
}

void JsonProgress::frame(int number, const std::string& path) {
  if (!enabled_) return;
  std::lock_guard lock(mutex_);
  last_tenth_ = 0;
  last_ = std::chrono::steady_clock::now();
  emit("{\"event\":\"frame\",\"frame\":" + std::to_string(number) + ",\"path\":" + json_string(path));
}

void JsonProgress::progress(int number, double fraction) {
  if (!enabled_) return;
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;  // another thread is printing: skip, never wait
  const int tenth = int(std::clamp(fraction, 0.0, 1.0) * 10.0);
  const auto now = std::chrono::steady_clock::now();
  if (tenth <= last_tenth_ && now - last_ < std::chrono::seconds(1)) return;
  last_tenth_ = std::max(last_tenth_, tenth);
  last_ = now;
  char buf[96];
  std::snprintf(buf, sizeof buf, "{\"event\":\"progress\",\"frame\":%d,\"percent\":%.1f", number,
                std::clamp(fraction, 0.0, 1.0) * 100.0);
  emit(buf);
}

void JsonProgress::written(int number, const std::string& path, double render_seconds, double write_seconds) {
  if (!enabled_) return;
  std::lock_guard lock(mutex_);
  char buf[96];
  std::snprintf(buf, sizeof buf, ",\"render_seconds\":%.4f,\"write_seconds\":%.4f", render_seconds, write_seconds);
  emit("{\"event\":\"written\",\"frame\":" + std::to_string(number) + ",\"path\":" + json_string(path) + buf);
}

void JsonProgress::skipped(int number, const std::string& path, const char* reason) {
  if (!enabled_) return;
  std::lock_guard lock(mutex_);
  emit("{\"event\":\"skipped\",\"frame\":" + std::to_string(number) + ",\"path\":" + json_string(path) +
       ",\"reason\":" + json_string(reason));
}

void JsonProgress::done(int rendered, int skipped, int elsewhere, double seconds, int exit_code) {
  if (!enabled_) return;
  std::lock_guard lock(mutex_);
  char buf[64];
  std::snprintf(buf, sizeof buf, ",\"seconds\":%.3f,\"exit\":%d", seconds, exit_code);
  emit("{\"event\":\"done\",\"rendered\":" + std::to_string(rendered) + ",\"skipped\":" + std::to_string(skipped) +
       ",\"elsewhere\":" + std::to_string(elsewhere) + buf);
}

std::string rate_summary(double seconds, uint64_t rays) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.3f s, %.2f M rays, %.2f M rays/s", seconds, double(rays) * 1e-6,
                seconds > 0 ? double(rays) / seconds * 1e-6 : 0.0);
  return buf;
}

}  // namespace tracer
