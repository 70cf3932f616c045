// A contact sheet: every frame of a sequence, small, on one image.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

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
// frame_height are read into it: the 8-bit sheet, one frame's RGB as float
// and its float thumbnail.
uint64_t contact_sheet_bytes(const ContactSheetLayout& layout, int frame_width, int frame_height);

// Reads the headers of `frames` (image files), refuses a sheet needing more
// than `max_memory` (contact_sheet_bytes for the largest frame), then reads
// each frame, scales it into its cell of contact_sheet_layout (from the
// first frame's size) and lays them out left to right, top to bottom,
// written atomically to `path` (display-encoded if linear). Stops between
// frames once `*cancel` is set, writing nothing. Empty string or the reason
// it failed.
std::string write_contact_sheet(const std::vector<std::string>& frames, const std::string& path,
                                uint64_t max_memory = ~uint64_t{0}, const std::atomic<bool>* cancel = nullptr,
                                int thumb_size = 240);

}  // namespace tracer
