// tinygltf's implementation, compiled once for the whole program (see gltf_library.h).
#define TINYGLTF_IMPLEMENTATION
#include "tracer/output/gltf_library.h"
