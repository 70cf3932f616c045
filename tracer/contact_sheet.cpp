#include "tracer/contact_sheet.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include "tracer/commands.h"
#include "tracer/image_output.h"

namespace tracer {

ContactSheetLayout contact_sheet_layout(size_t count, int frame_width, int frame_height, int thumb_size) {
  ContactSheetLayout l;
  const size_t n = std::max<size_t>(count, 1);
  l.columns = int(std::ceil(std::sqrt(double(n))));
  l.rows = int((n + size_t(l.columns) - 1) / size_t(l.columns));
  // The square each cell fits in: the thumbnail size, or less where the
  // sheet would pass its bound.
  const double square =
      std::max(1.0, std::min({double(thumb_size), double(kMaxSheetSide / l.columns), double(kMaxSheetSide / l.rows)}));
  const double w = std::max(frame_width, 1), h = std::max(frame_height, 1);
  const double scale = std::min(square / w, square / h);
  l.cell_width = std::max(1, int(std::lround(w * scale)));
  l.cell_height = std::max(1, int(std::lround(h * scale)));
  return l;
}

uint64_t contact_sheet_bytes(const ContactSheetLayout& l, int frame_width, int frame_height) {
  const uint64_t cell = uint64_t(l.cell_width) * uint64_t(l.cell_height);
  const uint64_t sheet = uint64_t(l.columns) * uint64_t(l.rows) * cell * 3;
  const uint64_t frame = uint64_t(std::max(frame_width, 1)) * uint64_t(std::max(frame_height, 1)) * 3 * sizeof(float);
  return sheet + frame + cell * 3 * sizeof(float);
}

std::string write_contact_sheet(const std::vector<std::string>& frames, const std::string& path, uint64_t max_memory,
                                const std::atomic<bool>* cancel, int thumb_size) {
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
  const ContactSheetLayout layout = contact_sheet_layout(frames.size(), first_width, first_height, thumb_size);
  if (const uint64_t need = contact_sheet_bytes(layout, widest, tallest); need > max_memory)
    return "the contact sheet " + path + ": " + memory_refusal(std::to_string(frames.size()) + " frames", need, max_memory);
  const int w = layout.cell_width, h = layout.cell_height, columns = layout.columns;
  OIIO::ImageBuf sheet(OIIO::ImageSpec(w * columns, h * layout.rows, 3, OIIO::TypeDesc::UINT8));
  OIIO::ImageBufAlgo::zero(sheet);
  for (size_t i = 0; i < frames.size(); ++i) {
    if (cancel && *cancel) return "interrupted before the contact sheet was complete";
    // Only the colour channels, as float (alpha and AOVs stay on disk).
    OIIO::ImageBuf frame(frames[i]);
    if (!frame.init_spec(frames[i], 0, 0)) return "cannot read " + frames[i] + ": " + frame.geterror();
    const int channels = std::min(frame.spec().nchannels, 3);
    if (!frame.read(0, 0, 0, channels, true, OIIO::TypeDesc::FLOAT))
      return "cannot read " + frames[i] + ": " + frame.geterror();
    const bool linear = image_kind_for(frames[i]) == ImageKind::kLinear;
    // A grey frame shows grey: its one channel in all three.
    const OIIO::ImageBuf rgb = channels == 3 ? std::move(frame) : OIIO::ImageBufAlgo::channels(frame, 3, {0, 0, 0});
    OIIO::ImageBuf thumb = OIIO::ImageBufAlgo::resize(rgb, "", 0, OIIO::ROI(0, w, 0, h, 0, 1, 0, 3));
    if (linear) {
      // Linear frames get the display transform the PNG path uses.
      for (OIIO::ImageBuf::Iterator<float> it(thumb); !it.done(); ++it)
        for (int c = 0; c < 3; ++c) it[c] = display_encode(it[c]);
    }
    const int x = int(i % size_t(columns)) * w, y = int(i / size_t(columns)) * h;
    OIIO::ImageBufAlgo::paste(sheet, x, y, 0, 0, thumb);
  }
  std::vector<uint8_t> pixels(size_t(w) * size_t(columns) * size_t(h) * size_t(layout.rows) * 3);
  if (!sheet.get_pixels(OIIO::ROI::All(), OIIO::TypeDesc::UINT8, pixels.data()))
    return "cannot lay out the contact sheet: " + sheet.geterror();
  return write_display_pixels(path, w * columns, h * layout.rows, pixels, 3);
}

}  // namespace tracer
