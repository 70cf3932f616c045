// Contact sheets: their layout, memory and frame labels (the sheet is made in contact_sheet_write.cpp).
#include "tracer/output/contact_sheet.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>


#include "tracer/kernel/memory_size.h"
#include "tracer/output/image_output.h"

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
  // RGBA as float, twice each: a frame as read and its channels reordered,
  // a thumbnail and its pixels copied out.
  const uint64_t cell = uint64_t(l.cell_width) * uint64_t(l.cell_height);
  const uint64_t sheet = uint64_t(l.columns) * uint64_t(l.rows) * cell * 3;
  const uint64_t frame = uint64_t(std::max(frame_width, 1)) * uint64_t(std::max(frame_height, 1)) * 4 * sizeof(float);
  return sheet + 2 * frame + 2 * cell * 4 * sizeof(float);
}

namespace {

// A 3×5 pixel font of what frame numbers hold, one row of 3 bits a byte
// (bit 2 the left column), top row first.
struct Glyph {
  char c;
  uint8_t rows[5];
};
constexpr Glyph kGlyphs[] = {
    {'0', {7, 5, 5, 5, 7}}, {'1', {2, 6, 2, 2, 7}}, {'2', {7, 1, 7, 4, 7}}, {'3', {7, 1, 7, 1, 7}},
    {'4', {5, 5, 7, 1, 1}}, {'5', {7, 4, 7, 1, 7}}, {'6', {7, 4, 7, 5, 7}}, {'7', {7, 1, 1, 1, 1}},
    {'8', {7, 5, 7, 5, 7}}, {'9', {7, 5, 7, 1, 7}}, {'-', {0, 0, 7, 0, 0}}, {'+', {0, 2, 7, 2, 0}},
    {'.', {0, 0, 0, 0, 2}},
};

const Glyph* glyph(char c) {
  for (const Glyph& g : kGlyphs)
    if (g.c == c) return &g;
  return nullptr;
}

void fill(std::vector<uint8_t>& rgb, int width, int height, int x0, int y0, int x1, int y1, uint8_t value) {
  x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, width), y1 = std::min(y1, height);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      for (int c = 0; c < 3; ++c) rgb[(size_t(y) * size_t(width) + size_t(x)) * 3 + size_t(c)] = value;
}

}  // namespace

void draw_label(std::vector<uint8_t>& rgb, int width, int height, int x, int y_bottom, const std::string& text,
                int scale) {
  if (text.empty() || scale < 1) return;
  // Each glyph is 3 wide with 1 between; the box has 1 of margin round it.
  const int box_w = (int(text.size()) * 4 + 1) * scale, box_h = 7 * scale;
  fill(rgb, width, height, x, y_bottom - box_h, x + box_w, y_bottom, 0);
  for (size_t i = 0; i < text.size(); ++i) {
    const Glyph* g = glyph(text[i]);
    if (!g) continue;
    const int gx = x + (int(i) * 4 + 1) * scale, gy = y_bottom - box_h + scale;
    for (int row = 0; row < 5; ++row)
      for (int col = 0; col < 3; ++col)
        if (g->rows[row] & (4 >> col))
          fill(rgb, width, height, gx + col * scale, gy + row * scale, gx + (col + 1) * scale, gy + (row + 1) * scale,
               255);
  }
}

}  // namespace tracer
