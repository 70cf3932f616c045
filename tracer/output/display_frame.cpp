// Frames read back through OpenImageIO as float RGBA, straight alpha for display images.
#include "tracer/output/display_frame.h"

#include <memory>

#include <OpenImageIO/imageio.h>

namespace tracer {
namespace {

// OpenImageIO multiplies a PNG's or TIFF's alpha into its colour on
// reading unless told not to; display frames are kept as stored.
std::unique_ptr<OIIO::ImageInput> open_frame(const std::string& path) {
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  return OIIO::ImageInput::open(path, &config);
}

// The alpha channel (-1 if none) and how many colour channels precede it
// (1 to 3): RGBA, RGB, grey and alpha, grey.
void channel_layout(const OIIO::ImageSpec& spec, int& colours, int& alpha) {
  alpha = spec.alpha_channel >= 1 && spec.alpha_channel < 4 ? spec.alpha_channel : -1;
  colours = std::min(3, alpha >= 0 ? alpha : spec.nchannels);
}

// Opens the frame and reads its header into `out`, with its channel
// layout: "" or why it cannot be used.
std::string open_with_header(const std::string& path, std::unique_ptr<OIIO::ImageInput>& in, FrameHeader& out,
                             int& colours, int& alpha) {
  in = open_frame(path);
  if (!in) return "cannot read " + path + ": " + OIIO::geterror();
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1) return "cannot read " + path + ": it has no pixels";
  channel_layout(spec, colours, alpha);
  out.width = spec.width;
  out.height = spec.height;
  out.has_alpha = alpha >= 0;
  out.linear = image_kind_for(path) == ImageKind::kLinear;
  return {};
}

}  // namespace

std::string read_frame_header(const std::string& path, FrameHeader& out) {
  std::unique_ptr<OIIO::ImageInput> in;
  int colours = 0, alpha = -1;
  return open_with_header(path, in, out, colours, alpha);
}

uint64_t frame_rgba_bytes(int width, int height) {
  return uint64_t(std::max(width, 1)) * uint64_t(std::max(height, 1)) * 2 * 4 * sizeof(float);
}

std::string read_frame_rgba(const std::string& path, FrameRgba& out) {
  std::unique_ptr<OIIO::ImageInput> in;
  int colours = 0, alpha = -1;
  FrameHeader header;
  if (std::string why = open_with_header(path, in, header, colours, alpha); !why.empty()) return why;
  const OIIO::ImageSpec& spec = in->spec();
  // The colour channels and alpha, as float; AOVs stay on disk.
  const int read = alpha >= 0 ? alpha + 1 : colours;
  const size_t n = size_t(spec.width) * size_t(spec.height);
  std::vector<float> pixels(n * size_t(read));
  if (!in->read_image(0, 0, 0, read, OIIO::TypeDesc::FLOAT, pixels.data()))
    return "cannot read " + path + ": " + in->geterror();
  out.header = header;
  // A grey frame shows grey: its one channel in all three.
  const int order[3] = {0, colours > 1 ? 1 : 0, colours > 2 ? 2 : 0};
  out.rgba.assign(n * 4, 1.0f);
  for (size_t i = 0; i < n; ++i) {
    const float* p = &pixels[i * size_t(read)];
    float* q = &out.rgba[i * 4];
    for (int c = 0; c < 3; ++c) q[c] = p[order[c]];
    if (alpha >= 0) q[3] = p[alpha];
  }
  return {};
}

}  // namespace tracer
