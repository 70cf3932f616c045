#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <new>
#include <string>

#include <unistd.h>

#include "tracer/commands.h"
#include "tracer/generate.h"

namespace tracer {
namespace {

// Writes `text` to `tmp` and renames it over `path`; on failure the
// temporary file is gone and the message says what failed.
std::string write_atomically(const std::string& path, const std::string& tmp, const std::string& text) {
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) return "cannot create '" + tmp + "': " + std::strerror(errno);
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const int write_errno = errno;
  const bool closed = std::fclose(f) == 0;
  std::error_code ec;
  if (!written || !closed) {
    const std::string why = std::strerror(written ? errno : write_errno);
    std::filesystem::remove(tmp, ec);
    return "cannot write '" + tmp + "': " + why;
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return "cannot rename the finished file to '" + path + "': " + ec.message();
  }
  return {};
}

}  // namespace

int run_generate(const GenerateCommandOptions& c) {
  GenerateOptions o;
  o.joints = c.joints;
  o.shape = c.shape;
  o.seed = c.seed;
  std::string error = validate(o);
  if (error.empty() && c.output.empty()) error = "expected an output file (-o FILE.skel), found none";
  if (!error.empty()) {
    std::fprintf(stderr, "skelray generate: error: %s\n", error.c_str());
    return kExitBadInput;
  }
  std::string text;
  try {
    text = generate_skel(o, error);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "skelray generate: error: out of memory for the text of %lld joints\n", c.joints);
    return kExitFailure;
  }
  // Renaming over a folder, a device or a link would replace it: only a
  // regular file, or nothing, is replaced.
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::symlink_status(c.output, ec);
  if (!ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st)) {
    std::fprintf(stderr, "skelray generate: error: '%s' exists and is not a regular file; not replaced\n",
                 c.output.c_str());
    return kExitFailure;
  }
  const std::string tmp = c.output + ".tmp-" + std::to_string(::getpid());
  if (std::string why = write_atomically(c.output, tmp, text); !why.empty()) {
    std::fprintf(stderr, "skelray generate: error: %s\n", why.c_str());
    return kExitFailure;
  }
  std::printf("%s: %lld joints (%s, seed %u), %zu bytes\n", c.output.c_str(), c.joints, c.shape.c_str(),
              unsigned(c.seed), text.size());
  return kExitOk;
}

}  // namespace tracer
