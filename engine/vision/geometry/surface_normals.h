#pragma once
// Per-pixel surface normals of a depth image, for tests that need to know
// which side of a surface a camera is on (label_lookup.h: a camera behind
// a surface cannot have seen it).
//
// Method: the pixels' 3D points are averaged over a window x window box
// (valid pixels only; at least a quarter of the box valid; a mean whose
// depth is more than 3 % off its pixel's own averaged two surfaces and is
// dropped), and the normal is
// the cross product of the two tangents from the averaged point to the
// averaged points `step` pixels away along the image axes. Averaging is
// what makes the sign reliable near the camera: depth is stored in whole
// millimetres, and at 0.5 m two pixels are 4 mm apart, so a raw two-pixel
// difference tilts a wall's normal by 15 degrees (meeting place, 320x240).
// Along each axis the tangent runs to the side whose averaged depth
// changes least, and only to a side within 15 % of the pixel's own depth:
// at a crease (a wall on the floor) the other side tilts the normal halfway
// to the other surface, and across a depth edge there is no surface.
//
// Contract: returns CV_32FC3 of the depth's size, per pixel the unit normal
// (x, y, z) in the camera frame oriented towards the camera (n . X < 0 for
// the pixel's point X), or (0, 0, 0) where the pixel has no valid depth or
// no usable neighbour along one of the axes. depth_m is CV_32FC1 metres of
// the camera's size, 0 or non-finite = invalid; window is odd >= 1, step >= 1.

#include <opencv2/core.hpp>

#include "engine/vision/types.h"

namespace rir {

// Neighbouring depths within this fraction of each other lie on one
// surface: the tangents here, and label_lookup.cc's bilinear depth.
constexpr double kOneSurfaceJump = 0.15;

cv::Mat SurfaceNormals(const Camera& camera, const cv::Mat& depth_m,
                       int window = 5, int step = 3);

}  // namespace rir
