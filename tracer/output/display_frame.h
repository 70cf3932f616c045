// Frames read back from disk to be shown: their colour and alpha as float RGBA, and each pixel's display colour.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "tracer/output/image_output.h"

namespace tracer {

// What a frame's header says, before any pixel is read.
struct FrameHeader {
  int width = 0;
  int height = 0;
  bool has_alpha = false;  // an alpha channel among its first four
  bool linear = false;     // .exr, .hdr: linear, premultiplied (image_kind_for)
};

// Reads the header of the image at `path`. "" or why it cannot be used
// ("cannot read PATH: ...", or it has no pixels).
std::string read_frame_header(const std::string& path, FrameHeader& out);

// A frame's colour channels and alpha as read: `rgba` holds width × height
// pixels of 4 floats, top row first. A grey frame's one channel is in all
// three; alpha is 1 where the file has none. Linear frames are as stored
// (premultiplied); display frames hold their straight colour, still
// display-encoded, as PNG and TIFF store it (alpha never multiplied in on
// reading).
struct FrameRgba {
  FrameHeader header;
  std::vector<float> rgba;
};

// The bytes read_frame_rgba needs at most for a frame of `width` × `height`:
// the file's channels as float, then reordered into RGBA.
uint64_t frame_rgba_bytes(int width, int height);

// Reads the image at `path` into `out` (its AOVs and other channels stay
// on disk). "" or why not, naming the file.
std::string read_frame_rgba(const std::string& path, FrameRgba& out);

// How linear frames are shown: the display transform the PNG frames of the
// same render got, this exposure multiplier (2^EV) then this tone curve,
// then sRGB. Display frames are shown as stored.
struct DisplayTransform {
  float exposure = 1.0f;
  ToneMap tone = ToneMap::kShoulder;
};

// The straight display colour (RGB, sRGB-encoded) and alpha, each in
// [0, 1], of pixel `p` of a frame read by read_frame_rgba (`linear` from
// its header): a linear pixel's colour is divided by its alpha, then goes
// through `transform`, as write_image encodes a PNG with alpha; alpha 0
// (or NaN) shows black.
inline void display_pixel(const float* p, bool linear, const DisplayTransform& transform, float out[4]) {
  // Written so that NaN, failing every comparison, ends as 0.
  const float a = p[3] > 0 ? std::min(p[3], 1.0f) : 0.0f;
  for (int c = 0; c < 3; ++c) {
    if (linear) out[c] = a > 0 ? display_encode(p[c] / a * transform.exposure, transform.tone) : 0.0f;
    else out[c] = p[c] > 0 ? std::min(p[c], 1.0f) : 0.0f;
  }
  out[3] = a;
}

}  // namespace tracer
