// `skelray generate`: a generated skeleton written atomically.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <new>
#include <string>

#include "tracer/output/atomic_file.h"
#include "tracer/cli/commands.h"
#include "tracer/cli/generate.h"

namespace tracer {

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
  if (std::string why = write_file_atomically(c.output, text); !why.empty()) {
    std::fprintf(stderr, "skelray generate: error: %s\n", why.c_str());
    return kExitFailure;
  }
  std::printf("%s: %lld joints (%s, seed %u), %zu bytes\n", c.output.c_str(), c.joints, c.shape.c_str(),
              unsigned(c.seed), text.size());
  return kExitOk;
}

}  // namespace tracer
