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
    return c;
  }();
  return &codecs;
}
