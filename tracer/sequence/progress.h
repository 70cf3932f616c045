// Progress on a terminal, as JSON lines for machines, and the one-line summary of a render.
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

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

// --progress-format json: one JSON object a line on stdout for each event
// of a render, flushed at once, so a farm's log or a pipe reads them as
// they happen. Every object has "event"; the events and their fields:
//   start     frames (this run's), sequence_frames, chunk, chunks (0: none)
//   frame     frame (number), path: a frame begins rendering
//   progress  frame, percent (0-100, at each 10 % and at most once a second)
//   written   frame, path, render_seconds, write_seconds
//   skipped   frame, path, reason ("exists", "elsewhere")
//   done      rendered, skipped, elsewhere, seconds, exit (the exit code)
// Does nothing when not enabled; thread-safe.
class JsonProgress {
 public:
  explicit JsonProgress(bool enabled) : enabled_(enabled) {}
  bool enabled() const { return enabled_; }
  void start(size_t frames, size_t sequence_frames, int chunk, int chunks);
  void frame(int number, const std::string& path);
  // From the render's progress callback: prints when a 10 % step is passed
  // or a second has gone by since the last line.
  void progress(int number, double fraction);
  void written(int number, const std::string& path, double render_seconds, double write_seconds);
  void skipped(int number, const std::string& path, const char* reason);
  void done(int rendered, int skipped, int elsewhere, double seconds, int exit_code);

 private:
  void emit(const std::string& object);
  bool enabled_;
  std::mutex mutex_;
  int last_tenth_ = -1;
  std::chrono::steady_clock::time_point last_ = {};
};

// "1.23 s, 24.9 M rays, 20.2 M rays/s"
std::string rate_summary(double seconds, uint64_t rays);

}  // namespace tracer
