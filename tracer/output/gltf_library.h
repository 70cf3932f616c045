// tinygltf (Debian's libtinygltf-dev, header-only) as skelray builds it: no image code, no file access.
#pragma once

// No stb_image: skelray writes no textures into glTF files, and tinygltf's
// image code would pull in stb's decoders. No file system: files are
// written through tracer/output/atomic_file.h from the bytes tinygltf
// serialises into a stream, and a loaded file can name no other file.
// Every file that includes tinygltf includes it through this header, so
// every translation unit sees the same definitions.
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_NO_FS
// tinygltf 2.7.0 still compiles its file writers under TINYGLTF_NO_FS
// (std::ofstream without <fstream>); they are never called.
#include <fstream>

#include <tiny_gltf.h>
