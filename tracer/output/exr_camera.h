// The camera as OpenEXR's standard attributes describe it.
#pragma once

#include <array>

#include "scene/camera.h"

namespace tracer {

// worldToCamera and worldToNDC (M44f, as stored: Imath multiplies row
// vectors, v' = v · M, so the translation is in the last row).
struct ExrCamera {
  std::array<float, 16> world_to_camera = {};
  std::array<float, 16> world_to_ndc = {};
};

// The matrices for a camera frame (see exr_camera.cpp for the conventions).
ExrCamera exr_camera(const scene::CameraFrame& frame);

}  // namespace tracer
