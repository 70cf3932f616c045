// Loading the media module (dlopen, once, on first use) and the program's forwarding definitions of its functions.
#include "tracer/output/media.h"

#include <dlfcn.h>

#include <filesystem>
#include <utility>

namespace tracer {
namespace {

struct Loaded {
  const MediaCodecs* codecs = nullptr;
  std::string error = {};
};

// Beside the running program first (an installed or copied skelray and
// its module), then the build's own (tests run from other folders).
std::vector<std::string> module_candidates() {
  std::vector<std::string> out;
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) out.push_back((self.parent_path() / kMediaModuleName).string());
#ifdef SKELRAY_MEDIA_MODULE
  if (out.empty() || out.front() != SKELRAY_MEDIA_MODULE) out.push_back(SKELRAY_MEDIA_MODULE);
#endif
  return out;
}

Loaded load_module() {
  Loaded loaded;
  std::string tried;
  for (const std::string& path : module_candidates()) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      tried += (tried.empty() ? "" : ", ") + path;
      continue;
    }
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = ::dlerror();
      loaded.error = "cannot load the image codecs (" + path + "): " + (why ? why : "dlopen failed");
      return loaded;
    }
    using Entry = const MediaCodecs* (*)();
    const auto entry = reinterpret_cast<Entry>(::dlsym(handle, "skelray_media_codecs"));
    const MediaCodecs* codecs = entry ? entry() : nullptr;
    if (!codecs || codecs->abi != kMediaAbi) {
      loaded.error = "cannot use the image codecs in " + path + ": it is from another build of skelray";
      return loaded;  // the handle stays open: nothing of it is called
    }
    loaded.codecs = codecs;  // never closed: its functions are used until exit
    return loaded;
  }
  loaded.error = std::string("cannot find the image codecs ") + kMediaModuleName + " (looked for " + tried +
                 "); install it beside the skelray program";
  return loaded;
}

}  // namespace

const MediaCodecs* media_codecs(std::string& error) {
  static const Loaded loaded = load_module();  // once, whichever thread asks first
  if (!loaded.codecs) error = loaded.error;
  return loaded.codecs;
}

// ---- the forwarding definitions ------------------------------------------------

namespace {

// Calls the module's `member` with `args`, or gives why the module cannot
// be loaded: the forwarding of every function that answers "" or an error.
template <auto member, typename... Args>
std::string call_module(Args&&... args) {
  std::string error;
  const MediaCodecs* m = media_codecs(error);
  return m ? (m->*member)(std::forward<Args>(args)...) : error;
}

}  // namespace

std::string write_image(const Film& film, const std::string& path, const ImageOptions& options) {
  return call_module<&MediaCodecs::write_image>(film, path, options);
}

std::string write_display_pixels(const std::string& path, int width, int height, const std::vector<uint8_t>& pixels,
                                 int channels) {
  return call_module<&MediaCodecs::write_display_pixels>(path, width, height, pixels, channels);
}

std::string check_image_whole(const std::string& path) {
  return call_module<&MediaCodecs::check_image_whole>(path);
}

std::string write_contact_sheet(const std::vector<std::string>& frames, const std::string& path,
                                const ContactSheetOptions& options) {
  return call_module<&MediaCodecs::write_contact_sheet>(frames, path, options);
}

std::unique_ptr<Texture> Texture::load(const std::string& path, uint64_t max_memory, std::string& error) {
  const MediaCodecs* m = media_codecs(error);
  return m ? m->load_texture(path, max_memory, error) : nullptr;
}

std::string read_frame_header(const std::string& path, FrameHeader& out) {
  return call_module<&MediaCodecs::read_frame_header>(path, out);
}

std::string read_frame_rgba(const std::string& path, FrameRgba& out) {
  return call_module<&MediaCodecs::read_frame_rgba>(path, out);
}

// The pure ones below need the module only because they live beside its
// codecs; without it they answer as a movie that cannot be made would.
uint64_t frame_rgba_bytes(int width, int height) {
  std::string error;
  const MediaCodecs* m = media_codecs(error);
  return m ? m->frame_rgba_bytes(width, height) : ~uint64_t{0};
}

FrameRate movie_frame_rate(double fps) {
  std::string error;
  const MediaCodecs* m = media_codecs(error);
  return m ? m->movie_frame_rate(fps) : FrameRate{};
}

std::string check_movie_path(const std::string& path) {
  return call_module<&MediaCodecs::check_movie_path>(path);
}

uint64_t movie_bytes(const std::string& path, int width, int height) {
  std::string error;
  const MediaCodecs* m = media_codecs(error);
  return m ? m->movie_bytes(path, width, height) : ~uint64_t{0};
}

std::string check_movie(const std::vector<std::string>& frames, const std::string& path, const MovieOptions& options) {
  return call_module<&MediaCodecs::check_movie>(frames, path, options);
}

std::string write_movie(const std::vector<std::string>& frames, const std::string& path, const MovieOptions& options) {
  return call_module<&MediaCodecs::write_movie>(frames, path, options);
}

}  // namespace tracer
