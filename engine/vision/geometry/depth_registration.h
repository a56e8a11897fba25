#pragma once
// Registration of a depth image to a colour camera: for sensors whose depth
// and colour cameras differ (Kinect v1 raw frames, e.g. Microsoft 7-Scenes),
// every depth pixel is lifted with the depth camera's intrinsics, moved into
// the colour camera's frame and projected with the colour intrinsics. The
// result is a depth image of the colour camera's size whose pixel (u, v)
// holds the z (colour frame, metres) of the surface the colour pixel sees,
// so that RgbdImage's contract (depth registered to colour) holds.
//
//   RIR_ASSIGN_OR_RETURN(cv::Mat d, RegisterDepthToColor(ir, raw_m, rgb,
//                                                        rgb_from_ir));

#include <opencv2/core.hpp>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir {

// depth_m: CV_32FC1 metres (0 = invalid) of depth_camera's size. This is
// the forward warp of the depth view into the colour camera (WarpView,
// warp.h, with default WarpOptions): each depth pixel covers the colour
// pixels of its footprint, overlaps keep the nearest surface (z-buffer), and
// one-pixel holes are filled only between agreeing neighbours, so depth
// edges are not grown. Colour pixels no depth pixel reaches are 0. Errors
// name the mismatching size or type.
StatusOr<cv::Mat> RegisterDepthToColor(const Camera& depth_camera,
                                       const cv::Mat& depth_m,
                                       const Camera& color_camera,
                                       const Rigid3d& color_from_depth);

}  // namespace rir
