// The EXR writer's side of the layers: a film's channels laid out for OpenImageIO (in the media module).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "tracer/kernel/film.h"
#include "tracer/output/exr_layers.h"

namespace tracer {

// One channel of the file: its name, its type, and where the film keeps it
// (the value of pixel i is the float at base + i * stride bytes).
struct ExrChannel {
  std::string name;
  bool half;
  const std::byte* base;
  size_t stride;
};

// Fills `spec` (channels, formats, header; its attributes are kept) and
// returns the channels, in the file's order, for `film`.
std::vector<ExrChannel> make_exr(const Film& film, const ExrOptions& options, OIIO::ImageSpec& spec);

// Gives `out`, opened with make_exr's spec, the channels' pixels: in bands
// of rows already in the file's own layout (half or float per channel),
// which OpenImageIO hands to OpenEXR without converting or copying them.
// False if a write failed (out's error says why).
bool write_exr_pixels(OIIO::ImageOutput& out, const OIIO::ImageSpec& spec, const std::vector<ExrChannel>& channels);

}  // namespace tracer
