// Writes a film to disk atomically (through the media module's OpenImageIO), and the display transform.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tracer/output/exr_layers.h"
#include "tracer/kernel/film.h"

namespace tracer {

// How pixel values are stored, chosen from the file extension.
enum class ImageKind {
  kLinear,   // .exr, .hdr: linear float, premultiplied RGBA
  kDisplay,  // .png, .jpg, .jpeg, .tif, .tiff: tone-mapped, sRGB-encoded
  kUnknown,
};

// The kind of image the extension of `path` asks for (case-insensitive).
ImageKind image_kind_for(const std::string& path);

// The extension of `path`, lower-cased, with its dot (".exr"); "" if none.
std::string lower_extension(const std::string& path);

// Tone curves from scene-linear to display-linear [0, 1], applied per channel.
enum class ToneMap {
  kAces,      // Narkowicz's fit of the ACES RRT+ODT: a filmic toe and shoulder, white near 27
  kFilmic,    // Hable's filmic curve (Uncharted 2), white point 11.2
  kShoulder,  // identity up to 0.8, then an exponential roll-off toward 1
  kClip,      // none: values above 1 clip
};

// Parses "aces", "filmic", "shoulder", "none"; false if unknown.
bool parse_tone_map(const std::string& name, ToneMap& out);

// The tone curve alone.
float tone_map(float linear, ToneMap curve);

// The display transform: the tone curve then the sRGB curve, in [0, 1].
float display_encode(float linear, ToneMap curve = ToneMap::kShoulder);

// How to write an image.
struct ImageOptions {
  bool with_alpha = false;  // PNG/TIFF: keep alpha (as straight alpha)
  int png_bits = 8;         // 8 (dithered) or 16
  // Display images only (EXR and HDR stay linear and untouched): the
  // exposure multiplier (2^EV) and the tone curve.
  float exposure = 1.0f;
  ToneMap tone = ToneMap::kShoulder;
  ExrOptions exr = {};      // layers and header of an .exr
};

// Writes `film` to `path` in the format its extension names. JPEG and HDR
// never have alpha; EXR is always RGBA plus the AOV layers `options.exr`
// names. 8-bit images are dithered (a deterministic ±1 LSB triangular noise
// per pixel) so gradients do not band. The image goes to a temporary file in
// the same folder (tracer/atomic_file.h) that is renamed over `path` only once
// complete, synced and closed, every write checked, so a failed write (a full
// disk, a file size limit) leaves any existing file untouched. Returns an empty string or the
// reason it failed.
std::string write_image(const Film& film, const std::string& path, const ImageOptions& options);

// Writes 8-bit pixels that are already display-encoded (top row first;
// `channels` 4: RGBA with straight alpha, as .png or .tif; 3: RGB, also as
// .jpg) atomically as write_image does: a window's pixels read back for a
// screenshot, a contact sheet.
std::string write_display_pixels(const std::string& path, int width, int height, const std::vector<uint8_t>& pixels,
                                 int channels = 4);

// Whether the image at `path` reads whole: every row of its pixels decodes.
// "" if so, or why not (a truncated PNG, an EXR missing blocks, an empty
// file, not an image at all). Reads in bands, so a large EXR needs little
// memory.
std::string check_image_whole(const std::string& path);

// The same with default options but for alpha.
inline std::string write_image(const Film& film, const std::string& path, bool with_alpha) {
  ImageOptions o;
  o.with_alpha = with_alpha;
  return write_image(film, path, o);
}

}  // namespace tracer
