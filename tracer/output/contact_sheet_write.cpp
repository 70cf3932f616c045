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
#include "tracer/output/display_frame.h"
#include "tracer/output/image_output.h"

namespace tracer {

std::string write_contact_sheet(const std::vector<std::string>& frames, const std::string& path,
                                const ContactSheetOptions& options) {
  if (frames.empty()) return "no frames for the contact sheet";
  // Headers first: the sizes decide the layout and the memory, before any
  // pixel is read (a frame already on disk may be of any size).
  int first_width = 0, first_height = 0, widest = 1, tallest = 1;
  for (const std::string& f : frames) {
    FrameHeader header;
    if (std::string why = read_frame_header(f, header); !why.empty()) return why;
    if (first_width == 0) {
      first_width = header.width;
      first_height = header.height;
    }
    widest = std::max(widest, header.width);
    tallest = std::max(tallest, header.height);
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
  const DisplayTransform transform{options.exposure, options.tone};
  const float background = kSheetBackground / 255.0f;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (options.cancel && *options.cancel) return "interrupted before the contact sheet was complete";
    FrameRgba frame;
    if (std::string why = read_frame_rgba(frames[i], frame); !why.empty()) return why;
    const bool linear = frame.header.linear;
    // Scaled premultiplied, so transparent pixels lend a thumbnail no
    // colour: linear frames are stored so, display frames hold straight
    // colour and are multiplied here.
    if (!linear && frame.header.has_alpha)
      for (size_t p = 0; p < frame.rgba.size(); p += 4)
        for (int c = 0; c < 3; ++c) frame.rgba[p + size_t(c)] *= frame.rgba[p + 3];
    const OIIO::ImageBuf rgba(OIIO::ImageSpec(frame.header.width, frame.header.height, 4, OIIO::TypeDesc::FLOAT),
                              frame.rgba.data());
    const OIIO::ImageBuf thumb = OIIO::ImageBufAlgo::resize(rgba, "", 0, OIIO::ROI(0, w, 0, h, 0, 1, 0, 4));
    const int cx = int(i % size_t(columns)) * w, cy = int(i / size_t(columns)) * h;
    std::vector<float> px(size_t(w) * size_t(h) * 4);
    if (!thumb.get_pixels(OIIO::ROI(0, w, 0, h, 0, 1, 0, 4), OIIO::TypeDesc::FLOAT, px.data()))
      return "cannot scale " + frames[i] + ": " + thumb.geterror();
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const float* p = &px[(size_t(y) * size_t(w) + size_t(x)) * 4];
        uint8_t* out = &sheet[((size_t(cy + y) * size_t(sheet_w)) + size_t(cx + x)) * 3];
        // Linear frames through the PNG path's display transform, then
        // over the grey; display frames are over it already premultiplied.
        float shown[4];
        if (linear) {
          display_pixel(p, true, transform, shown);
          for (int c = 0; c < 3; ++c) shown[c] *= shown[3];
        } else {
          display_pixel(p, false, transform, shown);
        }
        for (int c = 0; c < 3; ++c)
          out[c] = uint8_t(std::lround(std::clamp(shown[c] + background * (1 - shown[3]), 0.0f, 1.0f) * 255.0f));
      }
    }
    if (i < options.labels.size())
      draw_label(sheet, sheet_w, sheet_h, cx + label_scale, cy + h - label_scale, options.labels[i], label_scale);
  }
  return write_display_pixels(path, sheet_w, sheet_h, sheet, 3);
}

}  // namespace tracer
