// Frame patterns: finding `####` or `%04d` in a name, and the names of frames.
#include "tracer/sequence/frame_pattern.h"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <filesystem>
#include <system_error>

namespace tracer {
namespace {

// Finds the pattern: [start, end) and its width; false if none.
bool find_pattern(const std::string& path, size_t& start, size_t& end, int& width) {
  const size_t name_start = path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1;
  const size_t hash = path.find('#', name_start);
  if (hash != std::string::npos) {
    start = hash;
    end = path.find_first_not_of('#', hash);
    if (end == std::string::npos) end = path.size();
    width = int(end - start);
    return true;
  }
  for (size_t p = path.find('%', name_start); p != std::string::npos; p = path.find('%', p + 1)) {
    size_t q = p + 1;
    int w = 0;
    while (q < path.size() && path[q] >= '0' && path[q] <= '9' && q - p < 4) w = w * 10 + (path[q++] - '0');
    if (q < path.size() && path[q] == 'd') {
      start = p;
      end = q + 1;
      width = w;
      return true;
    }
  }
  return false;
}

// `frame` in decimal, zero-padded to `width` characters (a '-' counted in
// them), as printf's "%0*d" writes it but without its buffer: any width.
std::string padded(int frame, int width) {
  std::string digits = std::to_string(frame < 0 ? -int64_t(frame) : int64_t(frame));
  const size_t sign = frame < 0 ? 1 : 0;
  if (width > 0 && digits.size() + sign < size_t(width)) digits.insert(0, size_t(width) - sign - digits.size(), '0');
  return sign ? "-" + digits : digits;
}

// The last component of `path`.
std::string file_name(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

bool has_frame_pattern(const std::string& path) {
  size_t s, e;
  int w;
  return find_pattern(path, s, e, w);
}

std::string frame_path(const std::string& path, int frame) {
  size_t s, e;
  int w;
  if (find_pattern(path, s, e, w)) return path.substr(0, s) + padded(frame, w) + path.substr(e);
  const std::filesystem::path p(path);
  const std::string ext = p.extension().string();
  return path.substr(0, path.size() - ext.size()) + "." + padded(frame, 4) + ext;
}

std::string check_frame_names(const std::string& path, int first, int last) {
  // The digits are most at one end of the range or the other.
  for (const int frame : {first, last}) {
    const std::string name = file_name(frame_path(path, frame));
    if (name.size() > kMaxFileNameBytes)
      return "expected frame file names of at most " + std::to_string(kMaxFileNameBytes) + " bytes, found " +
             std::to_string(name.size()) + " for frame " + std::to_string(frame) + " of '" + path +
             "': shorten the name or its frame pattern";
  }
  return {};
}

std::string frames_on_disk(const std::string& pattern, std::vector<int>& out) {
  out.clear();
  size_t start, end;
  int width;
  if (!find_pattern(pattern, start, end, width)) return "expected a frame pattern (#### or %04d) in '" + pattern + "'";
  const size_t slash = pattern.find_last_of('/');
  const size_t name_start = slash == std::string::npos ? 0 : slash + 1;
  const std::string folder = slash == std::string::npos ? "." : pattern.substr(0, std::max<size_t>(slash, 1));
  const std::string prefix = pattern.substr(name_start, start - name_start), suffix = pattern.substr(end);
  std::error_code ec;
  std::filesystem::directory_iterator it(folder, ec);
  if (ec) return "cannot list the frames of '" + pattern + "' in '" + folder + "': " + ec.message();
  for (const std::filesystem::directory_iterator done; it != done; it.increment(ec)) {
    if (ec) return "cannot list the frames of '" + pattern + "' in '" + folder + "': " + ec.message();
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    // The number between, as frame_path writes it (its padding, its sign).
    const std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    int frame = 0;
    const auto [last, err] = std::from_chars(digits.data(), digits.data() + digits.size(), frame);
    if (err != std::errc() || last != digits.data() + digits.size()) continue;
    if (file_name(frame_path(pattern, frame)) != name || !it->is_regular_file(ec)) continue;
    out.push_back(frame);
  }
  std::sort(out.begin(), out.end());
  return {};
}

}  // namespace tracer
