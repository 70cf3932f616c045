// Writing a film as PNG, JPEG, TIFF, HDR or EXR through OpenImageIO, and checking a frame reads whole (in the media module).
#include "tracer/output/image_output.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <functional>
#include <memory>

#include <OpenEXR/openexr.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "tracer/output/atomic_file.h"
#include "tracer/output/exr_write.h"
#include "tracer/kernel/sampler.h"

namespace tracer {
namespace {

// "YYYY:MM:DD HH:MM:SS" (TIFF/EXIF form) of SOURCE_DATE_EPOCH, or of the epoch.
std::string date_time_stamp() {
  std::time_t t = 0;
  if (const char* env = std::getenv("SOURCE_DATE_EPOCH")) t = static_cast<std::time_t>(std::strtoll(env, nullptr, 10));
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y:%m:%d %H:%M:%S", &tm);
  return buf;
}

// OpenImageIO's messages can span lines (libpng's, then its own): one line.
std::string one_line(std::string why) {
  while (!why.empty() && (why.back() == '\n' || why.back() == ' ')) why.pop_back();
  for (size_t i = 0; (i = why.find('\n', i)) != std::string::npos;) why.replace(i, 1, "; ");
  return why;
}

// Whether every chunk of a scanline EXR is on disk: the chunk table names
// it and its bytes end within the file. OpenEXR's core library reads the
// table and each chunk's small header, never a pixel: a 41-channel
// 1280x720 frame checks in a millisecond where decoding takes most of a
// second. "" or what is missing.
std::string check_exr_chunks(const std::string& path) {
  std::error_code ec;
  const uint64_t file_size = std::filesystem::file_size(path, ec);
  if (ec) return ec.message();
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.error_handler_fn = [](exr_const_context_t, exr_result_t, const char*) {};  // the result says enough
  exr_context_t ctx = nullptr;
  if (exr_start_read(&ctx, path.c_str(), &init) != EXR_ERR_SUCCESS) {
    exr_finish(&ctx);
    return "not a readable EXR header";
  }
  std::string why;
  int parts = 0;
  exr_get_count(ctx, &parts);
  for (int part = 0; part < parts && why.empty(); ++part) {
    exr_storage_t storage{};
    exr_attr_box2i_t window{};
    int32_t lines = 0;
    if (exr_get_storage(ctx, part, &storage) != EXR_ERR_SUCCESS || storage != EXR_STORAGE_SCANLINE ||
        exr_get_data_window(ctx, part, &window) != EXR_ERR_SUCCESS ||
        exr_get_scanlines_per_chunk(ctx, part, &lines) != EXR_ERR_SUCCESS || lines < 1) {
      why = "part " + std::to_string(part) + " is not a scanline image";
      break;
    }
    for (int64_t y = window.min.y; y <= window.max.y; y += lines) {
      exr_chunk_info_t chunk{};
      if (exr_read_scanline_chunk_info(ctx, part, int(y), &chunk) != EXR_ERR_SUCCESS) {
        why = "the block of row " + std::to_string(y) + " is missing";
        break;
      }
      if (chunk.data_offset + chunk.packed_size > file_size) {
        why = "the file ends inside the block of row " + std::to_string(y);
        break;
      }
    }
  }
  exr_finish(&ctx);
  return why;
}

// OpenImageIO's writers see the temporary file through this proxy, so that
// every byte they write is checked (the PNG and JPEG writers ignore short
// writes of their own files) and the file is ours, created exclusively.
class AtomicFileProxy final : public OIIO::Filesystem::IOProxy {
 public:
  explicit AtomicFileProxy(AtomicFile& file) : IOProxy(file.target(), Write), file_(file) {}
  const char* proxytype() const override { return "skelray-atomic"; }
  void close() override { m_mode = Closed; }
  bool seek(int64_t offset) override {
    m_pos = offset;
    return offset >= 0;
  }
  size_t write(const void* buf, size_t size) override {
    const size_t n = pwrite(buf, size, m_pos);
    m_pos += int64_t(n);
    return n;
  }
  size_t pwrite(const void* buf, size_t size, int64_t offset) override {
    return file_.write_at(buf, size, offset) ? size : 0;
  }
  size_t read(void* buf, size_t size) override {
    const size_t n = pread(buf, size, m_pos);
    m_pos += int64_t(n);
    return n;
  }
  size_t pread(void* buf, size_t size, int64_t offset) override { return file_.read_at(buf, size, offset); }
  size_t size() const override { return size_t(file_.size()); }

 private:
  AtomicFile& file_;
};

// Writes an image through an AtomicFile (`write_pixels` gives the opened
// image its pixels): it replaces `path` only once whole, synced and closed;
// any failure leaves `path` as it was and no temporary file behind.
std::string write_atomically(const std::string& path, const std::string& ext, const OIIO::ImageSpec& spec,
                             const std::function<bool(OIIO::ImageOutput&)>& write_pixels) {
  std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(ext.substr(1));
  if (!out) return "cannot write " + ext + " images: " + OIIO::geterror();
  AtomicFile file(path);
  if (!file.ok()) return file.error();
  AtomicFileProxy proxy(file);
  // OpenImageIO 2.4's TIFF writer cannot read back through a proxy, and
  // then links its Exif directory in place of the image's: TIFF is written
  // by name into the same temporary file (libtiff checks its own writes),
  // and read back whole before it counts.
  const bool by_name = ext == ".tif" || ext == ".tiff";
  const std::string name = by_name ? "/proc/self/fd/" + std::to_string(file.fd()) : path;
  if (!by_name && !out->set_ioproxy(&proxy)) return "cannot write " + ext + " images through a checked file";
  if (!out->open(name, spec)) {
    file.fail(one_line(out->geterror()));
    return file.error();
  }
  const bool ok = write_pixels(*out);
  const bool closed = out->close();
  if (!file.ok()) return file.error();  // the system's reason first (ENOSPC, EFBIG)
  if (!ok || !closed) {
    std::string why = one_line(out->geterror());
    file.fail(why.empty() ? "the image writer failed" : why);
    return file.error();
  }
  if (by_name)
    if (std::string broken = check_image_whole(name); !broken.empty()) file.fail("it does not read back whole: " + broken);
  return file.commit();
}

}  // namespace

std::string write_image(const Film& film, const std::string& path, const ImageOptions& options) {
  const ImageKind kind = image_kind_for(path);
  if (kind == ImageKind::kUnknown)
    return "cannot tell the image format of '" + path + "': expected .exr, .hdr, .png, .jpg, .tif";
  const std::string ext = lower_extension(path);
  const bool jpeg = ext == ".jpg" || ext == ".jpeg";
  const bool hdr = ext == ".hdr";
  const size_t n = size_t(film.width) * size_t(film.height);

  OIIO::ImageSpec spec;
  std::vector<float> linear;
  std::vector<uint16_t> display;
  std::vector<ExrChannel> exr;
  if (ext == ".exr") {
    exr = make_exr(film, options.exr, spec);
  } else if (kind == ImageKind::kLinear) {
    spec = OIIO::ImageSpec(film.width, film.height, 3, OIIO::TypeDesc::FLOAT);
    linear.resize(n * 3);
    for (size_t i = 0; i < n; ++i)
      for (int ch = 0; ch < 3; ++ch) linear[i * 3 + ch] = film.rgba[i][ch];
    spec.attribute("oiio:ColorSpace", "Linear");
  } else {
    const int channels = (options.with_alpha && !jpeg && !hdr) ? 4 : 3;
    const bool sixteen = ext == ".tif" || ext == ".tiff" || (ext == ".png" && options.png_bits == 16);
    spec = OIIO::ImageSpec(film.width, film.height, channels, sixteen ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8);
    display.resize(n * channels);
    const float levels = sixteen ? 65535.0f : 255.0f;
    for (size_t i = 0; i < n; ++i) {
      const glm::vec4 p = film.rgba[i];
      // Display images carry straight alpha: un-premultiply in linear, then
      // the tone curve.
      const float a = channels == 4 ? p.a : 1.0f;
      const float inv = (channels == 4 && a > 0) ? 1.0f / a : 1.0f;
      for (int ch = 0; ch < channels; ++ch) {
        const float v = ch < 3 ? display_encode(p[ch] * inv * options.exposure, options.tone) : std::clamp(a, 0.0f, 1.0f);
        // Triangular dither of ±1 level for 8 bits, from the pixel and channel;
        // not on alpha, nor on pure black or white (no speckle in flat ends).
        float dither = 0.0f;
        if (!sixteen && ch < 3 && v > 0.0f && v < 1.0f) {
          const uint32_t h = hash_words(uint32_t(i), uint32_t(ch), 0xd17e);
          dither = (float(h & 0xFFFF) + float(h >> 16)) / 65536.0f - 1.0f;
        }
        const float q = std::clamp(std::round(v * levels + dither), 0.0f, levels);
        display[i * channels + ch] = uint16_t(std::lround(q / levels * 65535.0f));
      }
    }
    spec.attribute("oiio:ColorSpace", "sRGB");
    if (channels == 4) {
      spec.alpha_channel = 3;
      spec.attribute("oiio:UnassociatedAlpha", 1);
    }
  }
  spec.attribute("Software", "skelray");
  // No wall-clock stamp (OpenImageIO would add one): the same render is the
  // same file. SOURCE_DATE_EPOCH, the reproducible-builds convention, sets one.
  // A compositing EXR's header brings its own (its capDate; render_command).
  if (!spec.find_attribute("DateTime")) spec.attribute("DateTime", date_time_stamp());

  if (ext == ".exr")
    return write_atomically(path, ext, spec,
                            [&](OIIO::ImageOutput& out) { return write_exr_pixels(out, spec, exr); });
  return write_atomically(path, ext, spec, [&](OIIO::ImageOutput& out) {
    return out.write_image(!linear.empty() ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT16,
                           !linear.empty() ? static_cast<const void*>(linear.data()) : display.data());
  });
}

std::string write_display_pixels(const std::string& path, int width, int height, const std::vector<uint8_t>& pixels,
                                 int channels) {
  if (width <= 0 || height <= 0 || (channels != 3 && channels != 4) ||
      pixels.size() != size_t(width) * size_t(height) * size_t(channels))
    return "no pixels to write";
  const std::string ext = lower_extension(path);
  if (image_kind_for(path) != ImageKind::kDisplay || (channels == 4 && (ext == ".jpg" || ext == ".jpeg")))
    return std::string("expected a .png or .tif file") + (channels == 3 ? ", or .jpg," : "") +
           " for display pixels, found '" + path + "'";
  OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  if (channels == 4) {
    spec.alpha_channel = 3;
    spec.attribute("oiio:UnassociatedAlpha", 1);
  }
  spec.attribute("Software", "skelray");
  spec.attribute("DateTime", date_time_stamp());
  return write_atomically(path, ext, spec,
                          [&](OIIO::ImageOutput& out) { return out.write_image(OIIO::TypeDesc::UINT8, pixels.data()); });
}

std::string check_image_whole(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return "not a regular file";
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
  if (!in) {
    std::string why = one_line(OIIO::geterror());
    return why.empty() ? "unreadable" : why;
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width < 1 || spec.height < 1) return "no pixels";
  if (std::string(in->format_name()) == "openexr" && spec.tile_width == 0) {
    in.reset();
    return check_exr_chunks(path);
  }
  if (spec.tile_width > 0) {
    // Not a layout skelray writes: read it whole.
    std::vector<char> all(spec.image_bytes(true));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UNKNOWN, all.data())) return one_line(in->geterror());
    return {};
  }
  // In bands of rows, in the file's own types: every block decoded, little memory.
  const int band = 32;
  std::vector<char> rows(size_t(spec.scanline_bytes(true)) * size_t(band));
  for (int y = spec.y; y < spec.y + spec.height; y += band) {
    const int y1 = std::min(y + band, spec.y + spec.height);
    if (!in->read_scanlines(0, 0, y, y1, 0, 0, spec.nchannels, OIIO::TypeDesc::UNKNOWN, rows.data())) {
      std::string why = one_line(in->geterror());
      return why.empty() ? "cannot read row " + std::to_string(y) : why;
    }
  }
  return {};
}

}  // namespace tracer
