// The media module's one exported symbol: the table of its image functions (see media.h).
#include "tracer/output/media.h"

extern "C" __attribute__((visibility("default"))) const tracer::MediaCodecs* skelray_media_codecs() {
  static const tracer::MediaCodecs codecs = [] {
    tracer::MediaCodecs c;
    c.abi = tracer::kMediaAbi;
    c.write_image = &tracer::write_image;
    c.write_display_pixels = &tracer::write_display_pixels;
    c.check_image_whole = &tracer::check_image_whole;
    c.write_contact_sheet = &tracer::write_contact_sheet;
    c.load_texture = &tracer::Texture::load;
    c.read_frame_header = &tracer::read_frame_header;
    c.read_frame_rgba = &tracer::read_frame_rgba;
    c.frame_rgba_bytes = &tracer::frame_rgba_bytes;
    c.movie_frame_rate = &tracer::movie_frame_rate;
    c.check_movie_path = &tracer::check_movie_path;
    c.movie_bytes = &tracer::movie_bytes;
    c.check_movie = &tracer::check_movie;
    c.write_movie = &tracer::write_movie;
    return c;
  }();
  return &codecs;
}
