// The media codecs (OpenImageIO; FFmpeg for movies) in a module loaded on first use, so a process that reads and renders does not pay for them at start-up.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tracer/kernel/film.h"
#include "tracer/kernel/texture.h"
#include "tracer/output/contact_sheet.h"
#include "tracer/output/display_frame.h"
#include "tracer/output/image_output.h"
#include "tracer/output/movie.h"

namespace tracer {

// Linking OpenImageIO loads some 250 shared libraries (its plugins' GDAL,
// OpenCV, DCMTK, OpenVDB, ...): about 0.3 s of CPU before main, for
// every `skelray` process, whether it writes an image or not; FFmpeg's
// codecs add their own. The functions that read and write image and movie
// files therefore live in libskelray_media.so (tracer/CMakeLists.txt),
// built from image_files.cpp, exr_write.cpp, contact_sheet_write.cpp,
// display_frame.cpp, movie.cpp and texture_load.cpp. Their declarations
// stay where they belong (image_output.h, contact_sheet.h, display_frame.h,
// movie.h, texture.h); the program's definitions of them (media.cpp)
// forward through this table.
struct MediaCodecs {
  unsigned abi = 0;  // kMediaAbi of the module's build
  std::string (*write_image)(const Film&, const std::string&, const ImageOptions&) = nullptr;
  std::string (*write_display_pixels)(const std::string&, int, int, const std::vector<uint8_t>&, int) = nullptr;
  std::string (*check_image_whole)(const std::string&) = nullptr;
  std::string (*write_contact_sheet)(const std::vector<std::string>&, const std::string&,
                                     const ContactSheetOptions&) = nullptr;
  std::unique_ptr<Texture> (*load_texture)(const std::string&, uint64_t, std::string&) = nullptr;
  std::string (*read_frame_header)(const std::string&, FrameHeader&) = nullptr;
  std::string (*read_frame_rgba)(const std::string&, FrameRgba&) = nullptr;
  uint64_t (*frame_rgba_bytes)(int, int) = nullptr;
  FrameRate (*movie_frame_rate)(double) = nullptr;
  std::string (*check_movie_path)(const std::string&) = nullptr;
  uint64_t (*movie_bytes)(const std::string&, int, int) = nullptr;
  std::string (*check_movie)(const std::vector<std::string>&, const std::string&, const MovieOptions&) = nullptr;
  std::string (*write_movie)(const std::vector<std::string>&, const std::string&, const MovieOptions&) = nullptr;
};

// Bumped whenever MediaCodecs or a type it passes changes; with the sizes
// of those types, a module from another build is refused, not called.
constexpr unsigned kMediaAbi =
    2u * 1000003u + unsigned(sizeof(MediaCodecs) + sizeof(ImageOptions) * 7 + sizeof(ContactSheetOptions) * 13 +
                             sizeof(Film) * 17 + sizeof(ExrOptions) * 19 + sizeof(MovieOptions) * 23 +
                             sizeof(FrameRgba) * 29);

// The module's file name; it is looked for beside the running program,
// then where the build put it.
constexpr const char* kMediaModuleName = "libskelray_media.so";

// The module's functions, loading it on first use (thread-safe: one load);
// null, with `error` naming the module and why, if it cannot be loaded.
// Not loaded ahead on a thread: dlopen holds the loader's lock while it
// maps the 250 libraries, and the render's own start (TBB, Embree) waits
// on that lock, so a head start delayed the first tile from 0.06 s to
// 0.4 s. A sequence's first write runs beside its second frame's render
// anyway (the write pipeline), so the load overlaps the render there.
const MediaCodecs* media_codecs(std::string& error);

}  // namespace tracer
