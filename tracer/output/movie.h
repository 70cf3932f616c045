// Movies of a sequence's frames (MP4, WebM, GIF) through FFmpeg's libraries, written atomically.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "tracer/output/image_output.h"

namespace tracer {

// How a movie is made.
struct MovieOptions {
  double fps = 24;  // frames per second, (0, kMaxMovieFps]; NTSC rates as movie_frame_rate reads them
  // Linear frames (.exr, .hdr) get the display transform the PNG frames of
  // the same render got: this exposure multiplier (2^EV), then this curve.
  float exposure = 1;
  ToneMap tone = ToneMap::kShoulder;
  uint64_t max_memory = ~0ull;
  const std::atomic<bool>* cancel = nullptr;  // stops between frames, writing nothing
};

// The fastest frame rate a movie may have.
constexpr double kMaxMovieFps = 1000;

// A frame rate as the exact fraction num/den that goes into the movie's
// time base.
struct FrameRate {
  int num = 24;
  int den = 1;
};

// `fps` as a fraction: a whole number as itself; within 0.0015 of
// N·1000/1001 (23.976, 29.97, 59.94) as N·1000/1001; otherwise the nearest
// fraction with a denominator of at most 1000 (12.5 is 25/2).
FrameRate movie_frame_rate(double fps);

// "" if `path` names a movie format skelray writes (.mp4, .webm, .gif, any
// case), else the message saying which it expects.
std::string check_movie_path(const std::string& path);

// The memory write_movie needs for frames of `width` × `height` into
// `path` (its format from the extension): one frame read as float RGBA, its
// 8-bit and YUV copies, and what the encoder holds (the frames of H.264's
// and VP9's look-ahead).
uint64_t movie_bytes(const std::string& path, int width, int height);

// Checks what write_movie checks before it encodes a frame: `path` names a
// movie format and is a regular file or nothing, `options.fps` is in range,
// every frame's header reads and has the first frame's size, and the
// memory (movie_bytes) fits `options.max_memory`. "" or the message, one
// line naming the file: what a command reports as bad input.
std::string check_movie(const std::vector<std::string>& frames, const std::string& path,
                        const MovieOptions& options);

// Encodes `frames` (image files, in order, read with OpenImageIO) into
// `path`, its format from its extension:
//   .mp4   H.264 (libx264, CRF 18, preset medium) in yuv420p, BT.709, with
//          the index at the front (it plays while it downloads). H.264 in
//          4:2:0 needs even sizes: an odd width or height is padded by one
//          column or row repeating the last (no rendered pixel is lost).
//          Frames with alpha are shown over black.
//   .webm  VP9 (libvpx-vp9, CRF 30, constant quality) in yuv420p, or
//          yuva420p with the alpha as WebM stores it (ALPHA_MODE 1) where
//          any frame has alpha.
//   .gif   looping forever, one palette of 256 colours chosen from every
//          frame (libavfilter's palettegen; reading the frames twice keeps
//          one frame in memory), dithered (paletteuse, sierra2_4a); where
//          frames have alpha, pixels under half opaque are transparent.
//          GIF times are in hundredths of a second: each frame starts at
//          its time rounded to one.
// Display frames (.png, .tif, .jpg) are used as stored; linear frames
// (.exr, .hdr) go through `options`' exposure and tone curve as the PNG
// frames of the render did (display_pixel). Checked first as check_movie
// checks (a frame of another size than the first is an error naming it).
// The movie goes to a
// temporary file beside `path` (AtomicFile) renamed over it only once
// complete, so a failure leaves no file and any existing one untouched.
// Empty string or the reason, one line naming the file.
std::string write_movie(const std::vector<std::string>& frames, const std::string& path, const MovieOptions& options);

}  // namespace tracer
