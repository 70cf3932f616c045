// Contact sheets: the frames read back, scaled into a grid with their numbers, written atomically (in the media module).
#include "tracer/output/contact_sheet.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include "tracer/kernel/memory_size.h"
#include "tracer/output/image_output.h"

namespace tracer {

std::string write_contact_sheet(const std::vector<std::string>& frames, const std::string& path,
                                const ContactSheetOptions& options) {
  if (frames.empty()) return "no frames for the contact sheet";
  // Headers first: the sizes decide the layout and the memory, before any
  // pixel is read (a frame already on disk may be of any size).
  int first_width = 0, first_height = 0, widest = 1, tallest = 1;
  for (const std::string& f : frames) {
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(f);
    if (!in) return "cannot read " + f + ": " + OIIO::geterror();
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width < 1 || spec.height < 1) return "cannot read " + f + ": it has no pixels";
    if (first_width == 0) {
      first_width = spec.width;
      first_height = spec.height;
    }
    widest = std::max(widest, spec.width);
    tallest = std::max(tallest, spec.height);
  }
  const ContactSheetLayout layout =
      contact_sheet_layout(frames.size(), first_width, first_height, options.thumb_size);
  if (const uint64_t need = contact_sheet_bytes(layout, widest, tallest); need > options.max_memory)
    return "the contact sheet " + path + ": " +
           memory_refusal(std::to_string(frames.size()) + " frames", need, options.max_memory);
  const int w = layout.cell_width, h = layout.cell_height, columns = layout.columns;
  const int sheet_w = w * columns, sheet_h = h * layout.rows;
  // Cells no frame fills stay grey, told apart from a frame that is black.
  std::vector<uint8_t> sheet(size_t(sheet_w) * size_t(sheet_h) * 3, kSheetBackground);
  const int label_scale = std::max(1, h / 40);
  for (size_t i = 0; i < frames.size(); ++i) {
    if (options.cancel && *options.cancel) return "interrupted before the contact sheet was complete";
    // The colour channels and alpha, as float (AOVs stay on disk).
    OIIO::ImageBuf frame(frames[i]);
    if (!frame.init_spec(frames[i], 0, 0)) return "cannot read " + frames[i] + ": " + frame.geterror();
    const OIIO::ImageSpec& spec = frame.spec();
    const int channels = std::min(spec.nchannels, 3);
    const int alpha = spec.alpha_channel >= 0 && spec.alpha_channel < 4 ? spec.alpha_channel : -1;
    const int read = alpha > channels - 1 ? alpha + 1 : channels;
    if (!frame.read(0, 0, 0, read, true, OIIO::TypeDesc::FLOAT))
      return "cannot read " + frames[i] + ": " + frame.geterror();
    const bool linear = image_kind_for(frames[i]) == ImageKind::kLinear;
    // A grey frame shows grey: its one channel in all three; alpha last.
    std::vector<int> order = {0, channels > 1 ? 1 : 0, channels > 2 ? 2 : 0};
    if (alpha >= 0) order.push_back(alpha);
    const OIIO::ImageBuf rgba = OIIO::ImageBufAlgo::channels(frame, int(order.size()), order);
    const int n = int(order.size());
    const OIIO::ImageBuf thumb = OIIO::ImageBufAlgo::resize(rgba, "", 0, OIIO::ROI(0, w, 0, h, 0, 1, 0, n));
    const int cx = int(i % size_t(columns)) * w, cy = int(i / size_t(columns)) * h;
    std::vector<float> px(size_t(w) * size_t(h) * size_t(n));
    if (!thumb.get_pixels(OIIO::ROI(0, w, 0, h, 0, 1, 0, n), OIIO::TypeDesc::FLOAT, px.data()))
      return "cannot scale " + frames[i] + ": " + thumb.geterror();
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const float* p = &px[(size_t(y) * size_t(w) + size_t(x)) * size_t(n)];
        const float a = alpha >= 0 ? std::clamp(p[3], 0.0f, 1.0f) : 1.0f;
        uint8_t* out = &sheet[((size_t(cy + y) * size_t(sheet_w)) + size_t(cx + x)) * 3];
        for (int c = 0; c < 3; ++c) {
          // Linear frames are premultiplied: the colour is p / a, then the
          // PNG path's exposure and curve. Display frames hold straight
          // colour already encoded.
          float v = p[c];
          if (linear) v = a > 0 ? display_encode(v / a * options.exposure, options.tone) : 0.0f;
          v = std::clamp(v, 0.0f, 1.0f) * a + (kSheetBackground / 255.0f) * (1 - a);
          out[c] = uint8_t(std::lround(v * 255.0f));
        }
      }
    }
    if (i < options.labels.size())
      draw_label(sheet, sheet_w, sheet_h, cx + label_scale, cy + h - label_scale, options.labels[i], label_scale);
  }
  return write_display_pixels(path, sheet_w, sheet_h, sheet, 3);
}

}  // namespace tracer
