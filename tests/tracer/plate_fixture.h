// A textured plate for the skin tests: a one-joint skeleton, a square mesh and an 8x1 red|blue texture.
#ifndef SKELRAY_TESTS_TRACER_PLATE_FIXTURE_H_
#define SKELRAY_TESTS_TRACER_PLATE_FIXTURE_H_

#include <gtest/gtest.h>

#include <string>

#include <OpenImageIO/imageio.h>

#include "tests/test_support.h"

// A one-joint skeleton holding a unit square in the plane z = 0, facing
// the front camera (+z), textured red on its left half (x < 0) and blue on
// its right, through an 8×1 texture.
struct Plate {
  test_support::TempDir dir{"skelray_plate"};
  std::string skel, skin, texture;
};

inline void write_plate(Plate& p, bool with_texture_file, bool with_texcoords = true) {
  p.skel = p.dir.file("plate.skel");
  p.skin = p.dir.file("plate.skin");
  p.texture = p.dir.file("plate.png");
  test_support::write_bytes(p.skel, "balljoint root {\n  offset 0 1 0\n  boxmin -0.5 -0.5 -0.01\n  boxmax 0.5 0.5 0.01\n}\n");
  std::string skin =
      "positions 4 {\n -0.5 0.5 0\n 0.5 0.5 0\n 0.5 1.5 0\n -0.5 1.5 0\n}\n"
      "normals 4 {\n 0 0 1\n 0 0 1\n 0 0 1\n 0 0 1\n}\n";
  if (with_texcoords) skin += "texcoords 4 {\n 0 0\n 1 0\n 1 1\n 0 1\n}\n";
  skin +=
      "skinweights 4 {\n 1 0 1\n 1 0 1\n 1 0 1\n 1 0 1\n}\n"
      "triangles 2 {\n 0 1 2\n 0 2 3\n}\n"
      "bindings 1 {\n matrix {\n  1 0 0\n  0 1 0\n  0 0 1\n  0 1 0\n }\n}\n"
      "material plate {\n  texture plate.png\n}\n";
  test_support::write_bytes(p.skin, skin);
  if (!with_texture_file) return;
  // Eight texels, so that bilinear blending stays within an eighth of each edge.
  unsigned char px[8 * 3] = {};
  for (int i = 0; i < 8; ++i) px[3 * i + (i < 4 ? 0 : 2)] = 255;
  auto out = OIIO::ImageOutput::create(p.texture);
  ASSERT_TRUE(out && out->open(p.texture, OIIO::ImageSpec(8, 1, 3, OIIO::TypeDesc::UINT8)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px));
  out->close();
}

#endif  // SKELRAY_TESTS_TRACER_PLATE_FIXTURE_H_
