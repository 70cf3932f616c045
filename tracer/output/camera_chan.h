// Cameras as Nuke .chan lines: frame, translation, rotation in degrees (ZXY), vertical field of view.
#pragma once

#include <string>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "scene/camera.h"

namespace tracer {

// Euler angles (degrees) of a rotation `r` in Nuke's default ZXY order:
// r = Ry(y) · Rx(x) · Rz(z) on column vectors, the camera turned about z
// first, then x, then y (Blender's Euler order 'ZXY'). x is in [-90, 90];
// looking straight up or down (x = ±90) z is 0 and y takes the turn.
glm::dvec3 euler_zxy_degrees(const glm::dmat3& r);

// The camera-to-world rotation of a frame in Nuke's (and Blender's, and
// OpenGL's) camera axes: x right, y up, looking down -z; columns right,
// up, -forward.
glm::dmat3 chan_rotation(const scene::CameraFrame& frame);

// One .chan line: "FRAME tx ty tz rx ry rz vfov\n", the camera's position,
// euler_zxy_degrees of chan_rotation and the vertical field of view in
// degrees, each written so it reads back as the same float.
std::string chan_line(int frame, const scene::CameraFrame& camera, double fov_y_deg);

// "" if `path` can be written as --camera-chan (its folder exists), else why not.
std::string check_chan_output(const std::string& path);

}  // namespace tracer
