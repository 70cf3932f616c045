// `skelray movie`: a movie of the frames of a pattern found on disk, with Ctrl-C watched.
#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "tracer/cli/commands.h"
#include "tracer/job/look.h"
#include "tracer/kernel/memory_size.h"
#include "tracer/output/image_output.h"
#include "tracer/output/movie.h"
#include "tracer/sequence/frame_pattern.h"

namespace tracer {
namespace {

// Set by SIGINT, SIGTERM and SIGHUP: the movie stops between frames and
// nothing is written.
std::atomic<bool> cancel_movie{false};
std::atomic<int> cancel_signal{0};

void on_signal(int sig) {
  cancel_signal = sig;
  cancel_movie = true;
}

// Parses "FIRST-LAST" (integers, either may be negative, FIRST <= LAST).
bool parse_frame_range(const std::string& text, int& first, int& last) {
  const size_t dash = text.find('-', 1);
  if (dash == std::string::npos) return false;
  const char* begin = text.data();
  const char* end = begin + text.size();
  const auto a = std::from_chars(begin, begin + dash, first);
  const auto b = std::from_chars(begin + dash + 1, end, last);
  return a.ec == std::errc() && a.ptr == begin + dash && b.ec == std::errc() && b.ptr == end && dash + 1 < text.size() &&
         first <= last;
}

// The movie's frames: the pattern's frames on disk (within `range` if
// given), which must run without a gap at one step, the smallest between
// two of them: a sequence of every frame, or of every Nth (`--frame-step`).
// "" or what is wrong.
std::string movie_frames(const MovieCommandOptions& o, std::vector<std::string>& out) {
  if (!has_frame_pattern(o.pattern))
    return "expected a frame pattern such as out.####.png or out.%04d.exr, found '" + o.pattern + "'";
  std::vector<int> numbers;
  if (std::string why = frames_on_disk(o.pattern, numbers); !why.empty()) return why;
  int first = 0, last = 0;
  if (!o.frames.empty()) {
    if (!parse_frame_range(o.frames, first, last))
      return "--frames expects FIRST-LAST (frame numbers, FIRST <= LAST), found '" + o.frames + "'";
    std::erase_if(numbers, [&](int n) { return n < first || n > last; });
    // The ends of the range are frames too, not only what lies between.
    for (const int end : {first, last})
      if (std::find(numbers.begin(), numbers.end(), end) == numbers.end())
        return "frame " + std::to_string(end) + " of --frames " + o.frames + " is missing (expected " +
               frame_path(o.pattern, end) + ")";
  }
  if (numbers.empty()) return "no frames of '" + o.pattern + "' on disk (expected " + frame_path(o.pattern, 0) + ", ...)";
  int64_t step = 0;
  for (size_t i = 1; i < numbers.size(); ++i) {
    const int64_t d = int64_t(numbers[i]) - numbers[i - 1];
    if (step == 0 || d < step) step = d;
  }
  for (size_t i = 1; i < numbers.size(); ++i) {
    if (int64_t(numbers[i]) - numbers[i - 1] == step) continue;
    const int missing = int(numbers[i - 1] + step);
    return "frame " + std::to_string(missing) + " is missing (expected " + frame_path(o.pattern, missing) +
           " between frames " + std::to_string(numbers[i - 1]) + " and " + std::to_string(numbers[i]) +
           (step > 1 ? ", the frames on disk being " + std::to_string(step) + " apart" : std::string()) + ")";
  }
  out.clear();
  for (const int n : numbers) out.push_back(frame_path(o.pattern, n));
  return {};
}

}  // namespace

int run_movie(const MovieCommandOptions& o) {
  auto bad_input = [](const std::string& why) {
    std::fprintf(stderr, "skelray movie: error: %s\n", why.c_str());
    return kExitBadInput;
  };
  if (o.output.empty()) return bad_input("expected an output movie (-o OUT.mp4, .webm or .gif), found none");
  if (std::string why = check_movie_path(o.output); !why.empty()) return bad_input(why);
  // The exposure and tone curve read as render reads them.
  LookOptions look_options;
  look_options.tonemap = o.tonemap;
  look_options.exposure = o.exposure;
  Look look;
  if (std::string why = make_look(look_options, look); !why.empty()) return bad_input(why);
  MovieOptions options;
  options.fps = o.fps;
  options.exposure = look.exposure;
  options.tone = look.tone;
  options.max_memory = default_max_memory();
  if (!o.max_memory.empty() && !parse_memory_size(o.max_memory, options.max_memory))
    return bad_input("--max-memory expects a size such as 512M or 8G, found '" + o.max_memory + "'");
  if (!(o.fps > 0 && o.fps <= kMaxMovieFps))
    return bad_input("--fps expects a rate above 0 and at most " + std::to_string(int(kMaxMovieFps)) + ", found " +
                     std::to_string(o.fps));
  std::vector<std::string> frames;
  if (std::string why = movie_frames(o, frames); !why.empty()) return bad_input(why);
  // A movie written over one of its own frames would lose it.
  for (const std::string& f : frames) {
    std::error_code ec;
    if (std::filesystem::equivalent(f, o.output, ec))
      return bad_input("the movie " + o.output + " would replace its own frame " + f);
  }
  if (std::string why = check_movie(frames, o.output, options); !why.empty()) return bad_input(why);
  // A frame cut short (a task killed while copying it) is bad input too,
  // found before the encoding starts.
  for (const std::string& f : frames)
    if (std::string why = check_image_whole(f); !why.empty()) return bad_input(f + ": " + why);

  cancel_movie = false;
  cancel_signal = 0;
  options.cancel = &cancel_movie;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGHUP, on_signal);
  const auto start = std::chrono::steady_clock::now();
  const std::string why = write_movie(frames, o.output, options);
  if (!why.empty()) {
    std::fprintf(stderr, "skelray movie: error: %s\n", why.c_str());
    return cancel_movie ? 128 + cancel_signal : kExitFailure;
  }
  if (!o.quiet) {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::error_code ec;
    const uint64_t bytes = std::filesystem::file_size(o.output, ec);
    const FrameRate rate = movie_frame_rate(o.fps);
    const std::string fps = std::to_string(rate.num) + (rate.den == 1 ? "" : "/" + std::to_string(rate.den));
    std::fprintf(stderr, "%s: %zu frames at %s fps, %s in %.1f s\n", o.output.c_str(), frames.size(), fps.c_str(),
                 memory_text(bytes).c_str(), seconds);
  }
  return kExitOk;
}

}  // namespace tracer
