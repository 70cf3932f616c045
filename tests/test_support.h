// Helpers shared by the test programs: sample data paths, diagnostics as
// text, temporary folders, small disks that fill up, whole-file reads and
// writes, images read back.
#ifndef SKELRAY_TESTS_TEST_SUPPORT_H_
#define SKELRAY_TESTS_TEST_SUPPORT_H_

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <array>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <map>
#include <string_view>
#include <cstdlib>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <glm/vec3.hpp>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include "skel/diagnostic.h"
#include "skel/skeleton.h"

namespace test_support {

// The path of the sample file `name` in the project's data folder.
inline std::string data_file(const std::string& name) { return std::string(SKELRAY_DATA_DIR) + "/" + name; }

// Every error, then every warning, of `diag`, one formatted diagnostic a line.
inline std::string all_messages(const skel::Diagnostics& diag) {
  std::string s;
  for (const auto& d : diag.errors) s += skel::format_diagnostic(d) + "\n";
  for (const auto& d : diag.warnings) s += skel::format_diagnostic(d) + "\n";
  return s;
}

// Loads the sample file `name`, adding a test failure for each error it reports.
inline std::optional<skel::Skeleton> load_sample(const std::string& name) {
  skel::Diagnostics diag;
  std::optional<skel::Skeleton> s = skel::load_skeleton(data_file(name), {}, diag);
  for (const skel::Diagnostic& d : diag.errors) ADD_FAILURE() << skel::format_diagnostic(d);
  return s;
}

// A fresh, empty folder under the system temporary folder, named from `prefix`, removed with everything in it afterwards.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix) {
    static std::atomic<int> counter{0};
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    path_ = std::filesystem::temp_directory_path() /
            (prefix + std::to_string(::getpid()) + "_" + std::to_string(stamp) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  // Names of everything in the folder.
  std::set<std::string> entries() const {
    std::set<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(path_)) names.insert(e.path().filename().string());
    return names;
  }

 private:
  std::filesystem::path path_;
};

// A small tmpfs at `dir` for the length of a test: a disk that fills up.
// Mounting needs root (CI runs as root); elsewhere the test is skipped.
class SmallDisk {
 public:
  SmallDisk(const std::string& dir, size_t bytes) : dir_(dir) {
    const std::string options = "size=" + std::to_string(bytes);
    mounted_ = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, options.c_str()) == 0;
  }
  ~SmallDisk() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  SmallDisk(const SmallDisk&) = delete;
  SmallDisk& operator=(const SmallDisk&) = delete;
  bool mounted() const { return mounted_; }

 private:
  std::string dir_;
  bool mounted_ = false;
};

// The whole content of the file at `path` (empty if it cannot be read).
inline std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Writes `bytes` as the whole content of the file at `path`.
inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

// A skeleton read from .skel `text` through a file, as a user's is read;
// nullopt where it does not load.
inline std::optional<skel::Skeleton> skeleton_from_text(const std::string& text) {
  TempDir dir("skelray_skeleton_text_");
  const std::string path = dir.file("in.skel");
  write_bytes(path, text);
  skel::Diagnostics diag;
  return skel::load_skeleton(path, {}, diag);
}

// An image read back as float pixels, interleaved by channel, rows top first.
struct Image {
  int width = 0, height = 0, channels = 0;
  OIIO::TypeDesc format = OIIO::TypeDesc::UNKNOWN;
  std::vector<float> pixels;
  bool ok = false;

  float at(int x, int y, int ch) const { return pixels[(size_t(y) * width + x) * channels + ch]; }
};

// Reads an image as float, alpha left straight as stored (no association on read); ok is false if it cannot.
inline Image read_image(const std::string& path) {
  Image r;
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) return r;
  const OIIO::ImageSpec& spec = in->spec();
  r.width = spec.width;
  r.height = spec.height;
  r.channels = spec.nchannels;
  r.format = spec.format;
  r.pixels.resize(size_t(r.width) * r.height * r.channels);
  r.ok = in->read_image(0, 0, 0, r.channels, OIIO::TypeDesc::FLOAT, r.pixels.data());
  in->close();
  return r;
}

// An EXR read back by channel name: every channel as float, and the header.
struct Exr {
  bool ok = false;
  int width = 0, height = 0;
  OIIO::ImageSpec spec;
  std::vector<float> pixels;  // every channel as float, interleaved
  std::map<std::string, int> index;

  bool has(const std::string& name) const { return index.count(name) != 0; }
  float at(int x, int y, const std::string& name) const {
    const auto it = index.find(name);
    if (it == index.end()) {
      ADD_FAILURE() << "no channel " << name;
      return NAN;
    }
    return pixels[(size_t(y) * width + x) * spec.nchannels + it->second];
  }
  OIIO::TypeDesc format(const std::string& name) const { return spec.channelformat(index.at(name)); }
  std::string string_attr(const std::string& name) const { return spec.get_string_attribute(name); }
  // A 4×4 matrix attribute as stored (row-major, Imath row vectors), or false if missing.
  bool matrix(const std::string& name, std::array<float, 16>& m) const {
    const OIIO::ParamValue* p = spec.find_attribute(name, OIIO::TypeMatrix44);
    if (!p) return false;
    std::memcpy(m.data(), p->data(), sizeof(float) * 16);
    return true;
  }
};

inline Exr read_exr(const std::string& path) {
  Exr r;
  auto in = OIIO::ImageInput::open(path);
  if (!in) return r;
  r.spec = in->spec();
  r.width = r.spec.width;
  r.height = r.spec.height;
  for (int c = 0; c < r.spec.nchannels; ++c) r.index[r.spec.channel_name(c)] = c;
  r.pixels.resize(size_t(r.width) * r.height * r.spec.nchannels);
  r.ok = in->read_image(0, 0, 0, r.spec.nchannels, OIIO::TypeDesc::FLOAT, r.pixels.data());
  in->close();
  return r;
}

// A load that must fail: no result (`parsed` false), exactly one error, an
// error, at line:column in `file`, its message containing every one of `parts`.
inline ::testing::AssertionResult single_error_at(bool parsed, const skel::Diagnostics& diag, const std::string& file,
                                                  int line, int column, std::initializer_list<std::string_view> parts) {
  if (parsed) return ::testing::AssertionFailure() << "parsed, expected an error";
  if (diag.errors.size() != 1) {
    return ::testing::AssertionFailure() << diag.errors.size() << " errors, want 1:\n" << all_messages(diag);
  }
  const skel::Diagnostic& d = diag.errors[0];
  if (d.severity != skel::Severity::kError || d.file != file || d.loc.line != line || d.loc.column != column) {
    return ::testing::AssertionFailure() << "got " << skel::format_diagnostic(d) << "\nwant it at " << line << ":"
                                         << column;
  }
  for (std::string_view p : parts) {
    if (d.message.find(p) == std::string::npos) {
      return ::testing::AssertionFailure() << "message lacks \"" << p << "\": " << d.message;
    }
  }
  return ::testing::AssertionSuccess();
}

// "%.17g" of a number: reads back exactly.
inline std::string str(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// "X,Y,Z" for a command-line option.
inline std::string vec_arg(const glm::dvec3& v) { return str(v.x) + "," + str(v.y) + "," + str(v.z); }

// Single-quotes an argument for /bin/sh.
inline std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// What a run of the skelray program gave.
struct RunResult {
  int exit_code = -1;  // 128 + signal if killed
  std::string out;
  std::string err;
};

// Runs `program` (a command name or path, quoted here) with `args`, stdout
// and stderr captured in files of `logs`.
inline RunResult run_program(const std::string& program, const std::vector<std::string>& args, const TempDir& logs) {
  static std::atomic<int> counter{0};
  const int n = counter++;
  const std::string out = logs.file("stdout" + std::to_string(n)), err = logs.file("stderr" + std::to_string(n));
  std::string cmd = quote(program);
  for (const std::string& a : args) cmd += " " + quote(a);
  cmd += " > " + quote(out) + " 2> " + quote(err);
  const int status = std::system(cmd.c_str());
  RunResult r;
  if (status != -1 && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  else if (status != -1 && WIFSIGNALED(status)) r.exit_code = 128 + WTERMSIG(status);
  r.out = file_bytes(out);
  r.err = file_bytes(err);
  return r;
}

#ifdef SKELRAY_BINARY
// Runs skelray with `args`, stdout and stderr captured in files of `logs`.
inline RunResult run_skelray(const std::vector<std::string>& args, const TempDir& logs) {
  return run_program(SKELRAY_BINARY, args, logs);
}

// A fixture for tests that run Debian's Blender: skipped, with the reason,
// only where `blender` is not installed; `logs_` holds the runs' output.
class BlenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const RunResult v = run_program("blender", {"--version"}, logs_);
    if (v.exit_code == 127)
      GTEST_SKIP() << "blender is not installed (Debian package blender; scripts/bootstrap.sh installs it)";
    ASSERT_EQ(v.exit_code, 0) << v.err;
  }
  TempDir logs_{"skelray_blender_logs_"};
};
#endif

}  // namespace test_support

#endif  // SKELRAY_TESTS_TEST_SUPPORT_H_
