// A contact sheet: every frame of a sequence, small, on one image.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "tracer/output/image_output.h"

namespace tracer {

// The most pixels a contact sheet has on a side: its cells shrink to fit.
constexpr int kMaxSheetSide = 8192;

// A sheet's grid: `columns` × `rows` cells of cell_width × cell_height pixels.
struct ContactSheetLayout {
  int columns = 1;
  int rows = 1;
  int cell_width = 1;
  int cell_height = 1;
};

// The layout of `count` frames of frame_width × frame_height: a grid of
// about square shape (ceil(sqrt(count)) columns), each cell the frame scaled
// to fit a `thumb_size` square (aspect kept, at least 1 pixel a side), or a
// smaller square where the sheet would pass kMaxSheetSide.
ContactSheetLayout contact_sheet_layout(size_t count, int frame_width, int frame_height, int thumb_size = 240);

// The memory a sheet of `layout` takes while frames of frame_width ×
// frame_height are read into it: the 8-bit sheet, then twice one frame's
// RGBA as float and twice its float RGBA thumbnail.
uint64_t contact_sheet_bytes(const ContactSheetLayout& layout, int frame_width, int frame_height);

// How a sheet shows its frames.
struct ContactSheetOptions {
  // Linear frames (.exr, .hdr) get the display transform the PNG frames of
  // the same render got: this exposure multiplier, then this tone curve.
  float exposure = 1.0f;
  ToneMap tone = ToneMap::kShoulder;
  std::vector<std::string> labels = {};  // one per frame (its number), drawn in its cell's corner; none if empty
  uint64_t max_memory = ~uint64_t{0};
  const std::atomic<bool>* cancel = nullptr;
  int thumb_size = 240;
};

// The grey of the cells no frame fills and of what shows through a
// frame's alpha, 8-bit display-encoded.
constexpr uint8_t kSheetBackground = 51;

// Reads the headers of `frames` (image files), refuses a sheet needing more
// than `options.max_memory` (contact_sheet_bytes for the largest frame),
// then reads each frame, scales it into its cell of contact_sheet_layout
// (from the first frame's size), composites it over kSheetBackground by its
// alpha, labels it, and lays them out left to right, top to bottom, written
// atomically to `path`. Stops between frames once `*options.cancel` is set,
// writing nothing. Empty string or the reason it failed.
std::string write_contact_sheet(const std::vector<std::string>& frames, const std::string& path,
                                const ContactSheetOptions& options = {});

// Draws `text` (digits, '-', '+', '.'; other characters leave a gap) in
// white on a black box whose bottom-left corner is at (x, y_bottom) of an
// RGB image `width` pixels wide, each font pixel `scale` image pixels;
// clipped to the image. For frame labels.
void draw_label(std::vector<uint8_t>& rgb, int width, int height, int x, int y_bottom, const std::string& text,
                int scale);

}  // namespace tracer
