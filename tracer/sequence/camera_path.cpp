// Camera paths: the JSON reader with located errors, and Catmull-Rom interpolation per frame.
#include "tracer/sequence/camera_path.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iterator>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "skel/input_file.h"

namespace tracer {
namespace {

skel::SourceLoc loc_of_offset(std::string_view text, size_t offset) {
  skel::SourceLoc loc{1, 1};
  for (size_t i = 0; i < std::min(offset, text.size()); ++i) {
    if (text[i] == '\n' || (text[i] == '\r' && (i + 1 >= text.size() || text[i + 1] != '\n'))) {
      loc = {loc.line + 1, 1};
    } else if (text[i] != '\r' && (static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) {
      ++loc.column;
    }
  }
  return loc;
}

// The shortest of %.15g and %.17g that reads back as `v` (1e+300, not
// 1.0000000000000001e+300).
std::string number_text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  if (std::strtod(buf, nullptr) != v && !std::isnan(v)) std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// An iterator over the text that counts the characters the JSON lexer has
// taken, so the event handler knows where in the text each event is.
struct CountingIterator {
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  const char* at = nullptr;
  size_t* taken = nullptr;

  reference operator*() const { return *at; }
  CountingIterator& operator++() {
    ++at;
    ++*taken;
    return *this;
  }
  CountingIterator operator++(int) {
    CountingIterator old = *this;
    ++*this;
    return old;
  }
  bool operator==(const CountingIterator& o) const { return at == o.at; }
  bool operator!=(const CountingIterator& o) const { return at != o.at; }
};

// Builds the keys straight from nlohmann-json's SAX events: no document is
// made, members the format does not know are skipped as they stream by.
//
// Where a value starts: every token but ',' and ':' raises an event, and the
// lexer has read a token (and, after a number, at most one character of
// whitespace or punctuation more) when its event comes. So the value of an
// event starts at the first character after the previous event's end that
// is neither whitespace nor ',' nor ':'.
class PathReader final : public nlohmann::json_sax<nlohmann::json> {
 public:
  PathReader(std::string_view text, const std::string& path, double fps, skel::Diagnostics& diag)
      : text_(text), path_(path), fps_(fps), diag_(diag) {}

  size_t taken = 0;  // characters the lexer has read (CountingIterator)
  CameraPath out;

  // After the parse: whether a non-empty keys array was read.
  bool finish() {
    if (failed_) return false;
    if (!keys_done_) return fail(0, "expected a non-empty array of camera keys (or {\"keys\": [...]})");
    return true;
  }

  bool null() override { return scalar("null"); }
  bool boolean(bool) override { return scalar("true or false"); }
  bool number_integer(number_integer_t v) override { return number(double(v)); }
  bool number_unsigned(number_unsigned_t v) override { return number(double(v)); }
  bool number_float(number_float_t v, const string_t&) override { return number(v); }
  bool string(string_t&) override { return scalar("a string"); }
  bool binary(binary_t&) override { return scalar("binary data"); }

  bool start_object(std::size_t) override { return open(true); }
  bool start_array(std::size_t) override { return open(false); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }

  bool key(string_t& name) override {
    event_start();
    if (skip_ == 0) member_ = name;
    return true;
  }

  bool parse_error(std::size_t position, const std::string&, const nlohmann::json::exception& ex) override {
    // `position` counts the characters read up to the last one of the bad token.
    size_t at = position > 0 ? position - 1 : 0;
    if (ex.id == 406) {
      // A number beyond a double (1e400): point at its first character.
      while (at > 0 && std::string_view("0123456789+-.eE").find(text_[at - 1]) != std::string_view::npos) --at;
      size_t end = at;
      while (end < text_.size() && std::string_view("0123456789+-.eE").find(text_[end]) != std::string_view::npos)
        ++end;
      return fail(at, "expected a number a double can hold, found '" + std::string(text_.substr(at, end - at)) + "'");
    }
    // The library's message starts with its own prefix and place; keep what follows.
    const std::string what = ex.what();
    const size_t colon = what.rfind(": ");
    return fail(at, "expected JSON: " + (colon != std::string::npos ? what.substr(colon + 2) : what));
  }

 private:
  // What the open container is.
  enum class Level { kRootObject, kKeys, kKey, kVector };
  // Which member of a key a value is for.
  enum Field { kFrame, kTime, kPosition, kLookAt, kUp, kFov, kFieldCount };

  static int field_of(const std::string& name) {
    static const char* const kNames[kFieldCount] = {"frame", "time", "position", "look_at", "up", "fov"};
    for (int f = 0; f < kFieldCount; ++f)
      if (name == kNames[f]) return f;
    return -1;
  }

  // Records where this event's value starts; returns that offset.
  size_t event_start() {
    size_t at = end_;
    while (at < text_.size() && std::string_view(" \t\r\n,:").find(text_[at]) != std::string_view::npos) ++at;
    end_ = taken;
    return at;
  }

  bool fail(size_t offset, const std::string& what) {
    if (!failed_) diag_.error(path_, loc_of_offset(text_, offset), what);
    failed_ = true;
    return false;
  }
  std::string key_prefix() const { return "camera key " + std::to_string(out.keys.size()) + ": "; }
  // An [x, y, z] that is not three numbers, at its '['.
  bool vector_error(const std::string& found) {
    return fail(vector_start_, key_prefix() + "expected " + field_usage(vector_field_) + ", found " + found);
  }
  static const char* field_usage(int f) {
    switch (f) {
      case kPosition: return "\"position\" as [x, y, z] of numbers";
      case kLookAt: return "\"look_at\" as [x, y, z] of numbers";
      case kUp: return "\"up\" as [x, y, z] of numbers";
      case kFov: return "\"fov\" as a number of degrees between 0 and 180";
      case kTime: return "\"time\" as a number of seconds";
      default: return "\"frame\" as a number";
    }
  }

  // A value that is not a container (`v`: its value if a number): stored
  // where the format wants it, skipped where it knows no such member, an
  // error anywhere else.
  bool scalar(const char* found, const double* v = nullptr) {
    const size_t at = event_start();
    if (skip_ > 0) return true;
    if (levels_.empty())
      return fail(at, std::string("expected an array of camera keys (or {\"keys\": [...]}), found ") + found);
    switch (levels_.back()) {
      case Level::kRootObject:
        return member_ != "keys" ||
               fail(at, std::string("expected \"keys\" as an array of camera keys, found ") + found);
      case Level::kKeys: return fail(at, key_prefix() + "expected an object, found " + found);
      case Level::kVector:
        if (!v) return vector_error(std::string(found) + " in it");
        if (vector_count_ == 3) return vector_error("more than 3 numbers");
        vector_[vector_count_++] = *v;
        return true;
      case Level::kKey: {
        const int f = field_of(member_);
        if (f < 0) return true;
        if (!v || f == kPosition || f == kLookAt || f == kUp)
          return fail(at, key_prefix() + "expected " + field_usage(f) + ", found " + found);
        if (f == kFov && !(*v > 0 && *v < 180))
          return fail(at, key_prefix() + "expected " + field_usage(f) + ", found " + number_text(*v));
        number_[f] = *v;
        seen_[f] = true;
        loc_[f] = at;
        return true;
      }
    }
    return true;
  }
  bool number(double v) { return scalar("a number", &v); }

  bool open(bool object) {
    const size_t at = event_start();
    if (skip_ > 0) {
      ++skip_;
      return true;
    }
    const char* found = object ? "an object" : "an array";
    if (levels_.empty()) {
      levels_.push_back(object ? Level::kRootObject : Level::kKeys);
      if (!object) keys_start_ = at;
      return true;
    }
    switch (levels_.back()) {
      case Level::kRootObject:
        if (member_ != "keys") break;
        if (object) return fail(at, std::string("expected \"keys\" as an array of camera keys, found ") + found);
        if (keys_start_ != kNone) return fail(at, "expected one \"keys\" member, found a second");
        keys_start_ = at;
        levels_.push_back(Level::kKeys);
        return true;
      case Level::kKeys:
        if (!object) return fail(at, key_prefix() + "expected an object, found an array");
        if (out.keys.size() == kMaxCameraKeys)
          return fail(at, "expected at most " + std::to_string(kMaxCameraKeys) + " camera keys, found more");
        key_start_ = at;
        std::fill(std::begin(seen_), std::end(seen_), false);
        levels_.push_back(Level::kKey);
        return true;
      case Level::kKey: {
        const int f = field_of(member_);
        if (f < 0) break;
        if (object || !(f == kPosition || f == kLookAt || f == kUp))
          return fail(at, key_prefix() + "expected " + field_usage(f) + ", found " + found);
        vector_field_ = f;
        vector_start_ = at;
        vector_count_ = 0;
        levels_.push_back(Level::kVector);
        return true;
      }
      case Level::kVector: return vector_error(std::string(found) + " in it");
    }
    skip_ = 1;  // a member the format does not know: skip its value
    return true;
  }

  bool close() {
    event_start();
    if (skip_ > 0) {
      --skip_;
      return true;
    }
    const Level level = levels_.back();
    levels_.pop_back();
    switch (level) {
      case Level::kRootObject: return true;  // finish() says if the keys were missing
      case Level::kKeys:
        if (out.keys.empty()) return fail(keys_start_, "expected a non-empty array of camera keys, found []");
        keys_done_ = true;
        member_.clear();
        return true;
      case Level::kVector: {
        if (vector_count_ != 3)
          return vector_error(std::to_string(vector_count_) + " number" + (vector_count_ == 1 ? "" : "s"));
        seen_[vector_field_] = true;
        loc_[vector_field_] = vector_start_;
        vec_[vector_field_] = glm::dvec3(vector_[0], vector_[1], vector_[2]);
        member_.clear();
        return true;
      }
      case Level::kKey: member_.clear(); return finish_key();
    }
    return true;
  }

  bool finish_key() {
    CameraKey key;
    size_t frame_at = key_start_;
    if (seen_[kFrame]) {
      key.frame = number_[kFrame];
      frame_at = loc_[kFrame];
    } else if (seen_[kTime]) {
      key.frame = number_[kTime] * fps_;
      frame_at = loc_[kTime];
    } else {
      return fail(key_start_, key_prefix() + "expected a number \"frame\" or \"time\"");
    }
    if (!(std::abs(key.frame) <= kMaxCameraFrame)) {
      const std::string found = seen_[kFrame] ? number_text(key.frame)
                                              : number_text(number_[kTime]) + " s at " + number_text(fps_) +
                                                    " fps, frame " + number_text(key.frame);
      return fail(frame_at, key_prefix() + "expected a frame from -1000000 to 1000000, found " + found);
    }
    if (!seen_[kPosition] || !seen_[kLookAt])
      return fail(key_start_, key_prefix() + "expected \"position\" and \"look_at\" as [x, y, z]");
    key.camera.position = vec_[kPosition];
    key.camera.look_at = vec_[kLookAt];
    if (seen_[kUp]) key.camera.up = vec_[kUp];
    if (seen_[kFov]) key.camera.fov_y_deg = number_[kFov];
    if (!out.keys.empty() && !(key.frame > out.keys.back().frame))
      return fail(frame_at, key_prefix() + "expected frames in increasing order, found " + number_text(key.frame) +
                                " after " + number_text(out.keys.back().frame));
    out.keys.push_back(key);
    return true;
  }

  static constexpr size_t kNone = ~size_t{0};

  std::string_view text_;
  const std::string& path_;
  double fps_;
  skel::Diagnostics& diag_;
  bool failed_ = false;
  bool keys_done_ = false;
  size_t end_ = 0;  // where the previous event's token ended
  std::vector<Level> levels_;  // at most 4 deep: root object, keys, key, vector
  size_t skip_ = 0;            // depth inside a skipped value
  std::string member_;         // the last member name at the current level
  size_t keys_start_ = kNone;
  // The key being read.
  size_t key_start_ = 0;
  bool seen_[kFieldCount] = {};
  double number_[kFieldCount] = {};
  glm::dvec3 vec_[kFieldCount] = {};
  size_t loc_[kFieldCount] = {};
  // The [x, y, z] being read.
  int vector_field_ = kPosition;
  size_t vector_start_ = 0;
  int vector_count_ = 0;
  double vector_[3] = {};
};

// Catmull-Rom tangent at key i (per frame), one-sided at the ends.
glm::dvec3 tangent(const std::vector<CameraKey>& k, size_t i, glm::dvec3 scene::Camera::*field) {
  const size_t lo = i == 0 ? 0 : i - 1, hi = std::min(i + 1, k.size() - 1);
  if (lo == hi) return glm::dvec3(0);
  return (k[hi].camera.*field - k[lo].camera.*field) / (k[hi].frame - k[lo].frame);
}

}  // namespace

std::optional<CameraPath> parse_camera_path(std::string_view text, const std::string& path, double fps,
                                            skel::Diagnostics& diag) {
  PathReader reader(text, path, fps, diag);
  const CountingIterator first{text.data(), &reader.taken}, last{text.data() + text.size(), &reader.taken};
  bool ok = false;
  try {
    ok = nlohmann::json::sax_parse(first, last, &reader);
  } catch (const std::exception& e) {
    // The library reports through PathReader::parse_error; this is for
    // anything else it might throw (std::bad_alloc among them).
    if (diag.ok()) diag.error(path, skel::kWholeFile, std::string("cannot read the camera path: ") + e.what());
    return std::nullopt;
  }
  if (!ok || !reader.finish()) {
    if (diag.ok()) diag.error(path, skel::kWholeFile, "expected a camera path");
    return std::nullopt;
  }
  return std::move(reader.out);
}

std::optional<CameraPath> load_camera_path(const std::string& path, double fps, skel::Diagnostics& diag,
                                           uint64_t max_memory) {
  constexpr size_t kMaxFileBytes = size_t{64} << 20;
  std::error_code ec;
  const uint64_t size = std::filesystem::file_size(path, ec);
  if (!ec && size <= kMaxFileBytes && size > max_memory / kCameraPathBytesPerByte) {
    const uint64_t room = max_memory / kCameraPathBytesPerByte;
    diag.error(path, skel::kWholeFile, "expected a camera path of at most " + std::to_string(room >> 10) +
                                 " KiB for --max-memory " + std::to_string(max_memory >> 20) + " MiB, found " +
                                 std::to_string(size >> 10) + " KiB");
    return std::nullopt;
  }
  std::string text;
  if (!skel::read_text_file(path, text, diag, kMaxFileBytes)) return std::nullopt;
  return parse_camera_path(text, path, fps, diag);
}

scene::Camera camera_at(const CameraPath& path, double frame) {
  const std::vector<CameraKey>& k = path.keys;
  if (!(frame > k.front().frame)) return k.front().camera;  // also NaN
  if (frame >= k.back().frame) return k.back().camera;
  // The span [k[i], k[i + 1]] holding the frame: a binary search, so a path
  // of many keys costs no more per frame than a short one.
  const auto next = std::lower_bound(k.begin(), k.end(), frame,
                                     [](const CameraKey& key, double f) { return key.frame < f; });
  const size_t i = size_t(next - k.begin()) - 1;
  const double span = k[i + 1].frame - k[i].frame;
  const double t = (frame - k[i].frame) / span, t2 = t * t, t3 = t2 * t;
  const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
  auto hermite = [&](glm::dvec3 scene::Camera::*field) {
    return h00 * (k[i].camera.*field) + h10 * span * tangent(k, i, field) + h01 * (k[i + 1].camera.*field) +
           h11 * span * tangent(k, i + 1, field);
  };
  scene::Camera c;
  c.position = hermite(&scene::Camera::position);
  c.look_at = hermite(&scene::Camera::look_at);
  c.up = glm::mix(k[i].camera.up, k[i + 1].camera.up, t);
  c.fov_y_deg = k[i].camera.fov_y_deg + (k[i + 1].camera.fov_y_deg - k[i].camera.fov_y_deg) * t;
  return c;
}

}  // namespace tracer
